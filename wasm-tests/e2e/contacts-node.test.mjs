// The ground-contact exports of the wasm module (the npm package, here in Node) against
// the native CLI on real Voisard lower-back trials: two builds of the same Rust, compared
// state by state and metric by metric; and bad input, which must throw an Error naming
// the export and the cause.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync, mkdtempSync, symlinkSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { DATA, loadPackage, skipWithoutData, releaseCli as cli } from './harness.mjs';

const GAIT = join(DATA, 'voisard2023_ipol_gait_imu/GaitData');
const HAVE_DATA = existsSync(GAIT);
// 1-1 is clean; 6-1 loses packets (gaps the reader rebuilds and the binding fills).
const TRIALS = ['1-1', '6-1'];
const XSENS_LOWER_BACK = [0, 0, -1];
let fewimu;

before(async () => {
  fewimu = await loadPackage(HAVE_DATA, GAIT);
});

const skip = skipWithoutData(HAVE_DATA);

const STATE = ['U', 'C', 'S'];
const chars = (u8) => Array.from(u8, (s) => STATE[s]).join('');

function trunkOf(trial) {
  const rec = fewimu.readImu(readFileSync(join(GAIT, `${trial}_lb.txt`)));
  try {
    return fewimu.trunkOfImu(rec);
  } finally {
    rec.free();
  }
}

test('detectContacts in wasm gives the CLI’s states and steps on real trials, both methods', (t) => {
  if (skip(t)) return;
  for (const trial of TRIALS) {
    const trunk = trunkOf(trial);
    assert.equal(trunk.rateHz, 100);
    for (const method of ['gait', 'dissertation']) {
      const native = JSON.parse(cli('contacts', 'detect', join(GAIT, `${trial}_lb.txt`), '--method', method, '--forward', '0,0,-1', '--json'));
      const c = fewimu.detectContacts(trunk.rateHz, trunk.acc, trunk.gyr, method, new Float32Array(XSENS_LOWER_BACK));
      const what = `${trial} ${method}`;
      assert.equal(c.method, method);
      assert.equal(c.frames, native.frames, what);
      assert.equal(chars(c.left), native.left, `${what}: left states`);
      assert.equal(chars(c.right), native.right, `${what}: right states`);
      assert.equal(c.steps, native.steps.length, what);
      assert.ok(c.steps > 20, `${what}: ${c.steps} steps in a 2 × 10 m walk`);
      const ic = c.stepIc, end = c.stepEnd, foot = c.stepFoot;
      native.steps.forEach((s, k) => {
        assert.equal(ic[k] / c.rateHz, s.ic_s, `${what}: step ${k} contact`);
        assert.equal(end[k] / c.rateHz, s.end_s, `${what}: step ${k} end`);
        assert.equal(['left', 'right'][foot[k]], s.foot, `${what}: step ${k} foot`);
      });
      assert.equal(100 * c.reliableShare, native.reliable_frames_pct, what);
      assert.equal(c.vertical.length, c.frames);
      if (method === 'gait') {
        assert.equal(c.score.length, c.frames);
        assert.equal(c.reassignedTimesS.length, 0);
      } else {
        assert.equal(c.preprocessedRateHz, 25);
        assert.equal(c.preprocessed.length, fewimu.resampledLength(c.frames, 100, 25));
        assert.ok(c.reassignedTimesS.length > 1000);
        // The separate export is the same pre-processing and reassignment.
        const s = fewimu.reassignedSpectrogram(trunk.rateHz, trunk.acc);
        assert.deepEqual(s.timesS, c.reassignedTimesS);
        assert.deepEqual(s.freqsHz, c.reassignedFreqsHz);
        assert.deepEqual(s.intensitiesDb, c.reassignedIntensitiesDb);
        assert.deepEqual(s.preprocessed, c.preprocessed);
        s.free();
      }
      const cadence = c.cadenceStepsPerMin;
      assert.ok(cadence > 80 && cadence < 140, `${what}: cadence ${cadence} steps/min`);
      c.free();
    }
    trunk.free();
  }
});

test('evaluateContacts on the Voisard labels gives the CLI’s metrics', (t) => {
  if (skip(t)) return;
  const dir = mkdtempSync(join(tmpdir(), 'fewimu-contacts-'));
  for (const trial of TRIALS) for (const f of [`${trial}_lb.txt`, `${trial}.json`]) symlinkSync(join(GAIT, f), join(dir, f));
  for (const method of ['gait', 'dissertation']) {
    const native = JSON.parse(cli('contacts', 'eval', '--dataset', 'voisard', dir, '--method', method, '--json'));
    assert.deepEqual(native.forward_axis, XSENS_LOWER_BACK);
    for (const trial of TRIALS) {
      const want = native.trials.find((x) => x.trial === trial);
      const trunk = trunkOf(trial);
      const c = fewimu.detectContacts(trunk.rateHz, trunk.acc, trunk.gyr, method, new Float32Array(XSENS_LOWER_BACK));
      const ref = fewimu.voisardReference(readFileSync(join(GAIT, `${trial}.json`), 'utf8'), c.frames);
      assert.equal(ref.frames, c.frames);
      assert.equal(ref.icFrames.length, want.reference);
      const m = fewimu.evaluateContacts(c, ref);
      const what = `${trial} ${method}`;
      for (const [k, v] of Object.entries({
        steps_detected_pct: m.stepsDetectedPct, lr_classified_pct: m.lrClassifiedPct, left_frames_pct: m.leftFramesPct,
        right_frames_pct: m.rightFramesPct, ic_precision: m.icPrecision, ic_recall: m.icRecall, ic_f1_500ms: m.icF1_500ms,
        ic_precision_100ms: m.icPrecision_100ms, ic_recall_100ms: m.icRecall_100ms, ic_f1_100ms: m.icF1_100ms,
        median_timing_error_s: m.medianTimingErrorS, reliable_frames_pct: m.reliableFramesPct, detected: m.detected, reference: m.reference,
      })) {
        assert.equal(v, want[k] ?? NaN, `${what}: ${k}`);
      }
      // The reference's states: swing inside the trial where the labels say so.
      const labels = JSON.parse(readFileSync(join(GAIT, `${trial}.json`), 'utf8').replaceAll('NaN', 'null'));
      const [a, b] = labels.TrialBoundaries;
      const [s0, e0] = labels.LeftFootEvents[0];
      assert.deepEqual(Array.from(ref.regions), [a, Math.min(b, c.frames - 1)]);
      assert.equal(ref.left[a - 1] ?? 0, 0);
      assert.equal(ref.left[s0], 2);
      assert.equal(ref.left[e0], 1);
      ref.free();
      c.free();
      trunk.free();
    }
  }
});

test('the causal ContactStream is final within 0.25 s and gives the batch causal states', (t) => {
  if (skip(t)) return;
  const trunk = trunkOf('2-1');
  const acc = trunk.acc, gyr = trunk.gyr;
  const batch = fewimu.detectContacts(100, acc, gyr, 'causal', new Float32Array(XSENS_LOWER_BACK));
  assert.equal(batch.method, 'causal');
  const stream = new fewimu.ContactStream(100, new Float32Array(XSENS_LOWER_BACK));
  assert.ok(stream.latencyS > 0.1 && stream.latencyS <= 0.25, `latency ${stream.latencyS} s`);
  const left = new Uint8Array(batch.frames).fill(9);
  const ics = [];
  const fcs = [];
  let behind = 0;
  for (let i = 0; i < batch.frames; i += 13) {
    const j = Math.min(batch.frames, i + 13);
    const u = stream.push(acc.subarray(3 * i, 3 * j), gyr.subarray(3 * i, 3 * j));
    left.set(u.left, u.firstFrame);
    ics.push(...u.stepIc);
    fcs.push(...u.stepFc);
    if (j > 100) behind = Math.max(behind, j - stream.finalFrames);
  }
  const u = stream.finish();
  left.set(u.left, u.firstFrame);
  ics.push(...u.stepIc);
  fcs.push(...u.stepFc);
  assert.equal(chars(left), chars(batch.left));
  assert.deepEqual(ics, Array.from(batch.stepIc));
  assert.deepEqual(fcs, Array.from(batch.stepFc));
  assert.ok(fcs.filter((f) => f >= 0).length > 0.8 * fcs.length, 'toe-offs detected in most steps');
  // Never more than the latency (plus the chunk) behind the input.
  assert.ok(behind <= Math.round(stream.latencyS * 100) + 13, `${behind} samples behind`);
  assert.throws(() => new fewimu.ContactStream(100, undefined, 'later'), /^Error: ContactStream: mode must be 'causal' or 'offline', got 'later'/);
  stream.free();
  batch.free();
  trunk.free();
});

test('ContactStream pushed in chunks gives the batch states', (t) => {
  if (skip(t)) return;
  const trunk = trunkOf('1-1');
  const acc = trunk.acc, gyr = trunk.gyr;
  const batch = fewimu.detectContacts(100, acc, gyr, 'gait', new Float32Array(XSENS_LOWER_BACK));
  const stream = new fewimu.ContactStream(100, new Float32Array(XSENS_LOWER_BACK), 'offline');
  assert.ok(stream.latencyS > 1 && stream.latencyS < 20, `latency ${stream.latencyS} s`);
  const left = new Uint8Array(batch.frames).fill(9);
  const right = new Uint8Array(batch.frames).fill(9);
  const ics = [];
  const take = (u) => {
    left.set(u.left, u.firstFrame);
    right.set(u.right, u.firstFrame);
    ics.push(...u.stepIc);
  };
  const chunk = 37; // samples: not a divisor of anything the detector uses
  for (let i = 0; i < batch.frames; i += chunk) {
    const j = Math.min(batch.frames, i + chunk);
    take(stream.push(acc.subarray(3 * i, 3 * j), gyr.subarray(3 * i, 3 * j)));
  }
  take(stream.finish());
  assert.equal(stream.finalFrames, batch.frames);
  assert.equal(chars(left), chars(batch.left));
  assert.equal(chars(right), chars(batch.right));
  assert.deepEqual(ics, Array.from(batch.stepIc));
  assert.throws(() => stream.push(new Float32Array([1, 2, NaN]), new Float32Array(3)), /^Error: ContactStream\.push: acceleration sample 3037 \(axis 2\) is NaN/);
  assert.throws(() => new fewimu.ContactStream(5), /^Error: ContactStream: rate_hz = 5 is out of range/);
  stream.free();
  batch.free();
  trunk.free();
});

test('bad input throws an Error that names the export and the cause', (t) => {
  const n = 600; // 6 s at 100 Hz
  const acc = new Float32Array(3 * n);
  const gyr = new Float32Array(3 * n);
  for (let i = 0; i < n; i++) {
    acc[3 * i] = 9.81 + Math.sin(i / 9);
    gyr[3 * i + 2] = 0.2 * Math.sin(i / 18);
  }
  const fail = (f, re) => assert.throws(f, (e) => e instanceof Error && re.test(e.message), String(re));
  fail(() => fewimu.detectContacts(10, acc, gyr), /^detectContacts: rate_hz = 10 is out of range: 20 to 2000 Hz/);
  const nan = acc.slice();
  nan[3 * 250 + 1] = NaN;
  fail(() => fewimu.detectContacts(100, nan, gyr), /^detectContacts: acceleration sample 250 \(axis 1\) is NaN, not a finite number \(fill gaps first\)/);
  fail(() => fewimu.detectContacts(100, acc, new Float32Array(0)), /^detectContacts: the gyroscope is absent: left\/right needs the trunk's angular velocity/);
  fail(() => fewimu.detectContacts(100, acc, new Float32Array(3 * n)), /^detectContacts: the gyroscope is zero throughout/);
  fail(() => fewimu.detectContacts(100, acc, gyr.subarray(0, 3 * (n - 10))), /^detectContacts: the acceleration has 600 samples but the gyroscope 590/);
  fail(() => fewimu.detectContacts(100, acc.subarray(0, 3 * 200), gyr.subarray(0, 3 * 200)), /^detectContacts: 2\.00 s recorded \(200 samples at 100 Hz\): the detectors need at least 3 s/);
  fail(() => fewimu.detectContacts(100, acc.map((v) => v / 9.81), gyr), /^detectContacts: the mean acceleration magnitude is 1\.0\d\d m\/s², not gravity/);
  fail(() => fewimu.detectContacts(100, acc, gyr, 'wavelets'), /^detectContacts: method must be 'gait', 'causal' or 'dissertation', got 'wavelets'/);
  fail(() => fewimu.detectContacts(100, acc, gyr, 'gait', new Float32Array([0, 1])), /^detectContacts: forwardAxis must be 3 numbers/);
  fail(() => fewimu.detectContacts(100, acc, gyr, 'gait', new Float32Array([0, 0, 0])), /^detectContacts: forward_axis = 0 is out of range/);
  fail(() => fewimu.reassignedSpectrogram(100, acc.subarray(0, 4)), /^reassignedSpectrogram: /);
  fail(() => fewimu.voisardReference('{"TrialBoundaries": [1]}', 100), /^voisardReference: the labels have no TrialBoundaries \[start, end\]/);
  fail(() => fewimu.voisardReference('not json', 100), /^voisardReference: the labels are not JSON/);
  fail(() => new fewimu.TrunkRecording(100, new Float32Array([NaN, 1, 2]), new Float32Array([1, 2, 3])), /^TrunkRecording: the acceleration's x axis has no value at all \(every sample is NaN\)/);
  fail(() => new fewimu.TrunkRecording(100, acc, gyr.map((v, i) => (i % 3 === 2 ? NaN : v))), /^TrunkRecording: the gyroscope's z axis has no value at all/);
  fail(() => new fewimu.TrunkRecording(100, acc.map((v, i) => (i === 7 ? Infinity : v)), gyr), /^TrunkRecording: acceleration: /);
  // Gaps are filled by the TrunkRecording, not silently by the detector.
  const gappy = acc.slice();
  gappy.fill(NaN, 30, 60);
  const filled = new fewimu.TrunkRecording(100, gappy, gyr);
  assert.equal(filled.filledValues, 30);
  assert.ok(filled.acc.every(Number.isFinite));
  filled.free();
  const c = fewimu.detectContacts(100, acc, gyr);
  fail(() => fewimu.evaluateContacts(c, fewimu.voisardReference('{"TrialBoundaries": [0, 10], "LeftFootEvents": [], "RightFootEvents": []}', 50)), /^evaluateContacts: the reference has 50 frames but the contacts 600/);
  c.free();
  if (!HAVE_DATA) return t.diagnostic('real-file cases skipped: no shared data');
  // A real file without a gyroscope: the OpenSense MT Manager export has acceleration and
  // orientation only.
  const rec = fewimu.readImu(readFileSync(join(DATA, 'xsens_mt_opensense_example/MT_012005D6_009-001_00B42268.txt')));
  fail(() => fewimu.trunkOfImu(rec), /^trunkOfImu: the recording has no gyroscope channels: left\/right needs the trunk's angular velocity/);
  rec.free();
});
