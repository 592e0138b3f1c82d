// The soft-biometrics exports of the wasm module (the npm package, here in Node) on the
// real Voisard recordings (Xsens MTw on the lower back and both feet, 100 Hz, ten
// subjects with gender, height and age in participants.csv): steps found in every trial,
// features of the right shape, an evaluation whose confusion matrix holds every tested
// step, a model trained on nine subjects that predicts the tenth and survives its bytes;
// and bad input, which must throw an Error naming the export and the cause. (The crate is
// the oracle of the same exports in wasm-tests/tests/biometrics.rs.)
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { DATA, loadPackage, skipWithoutData } from './harness.mjs';

const VOISARD = join(DATA, 'voisard2023_ipol_gait_imu');
const GAIT = join(VOISARD, 'GaitData');
const HAVE_DATA = existsSync(join(VOISARD, 'participants.csv'));
// An Xsens export with acceleration but no angular velocity.
const NO_GYRO = join(DATA, 'xsens_mt_opensense_example/MT_012005D6_009-001_00B42268.txt');
let fewimu;

before(async () => {
  fewimu = await loadPackage(HAVE_DATA, VOISARD);
});

const skip = skipWithoutData(HAVE_DATA);

/** participants.csv as the three demographics arrays, subject s at index s − 1. */
function participants() {
  const rows = readFileSync(join(VOISARD, 'participants.csv'), 'utf8').trim().split('\n');
  const head = rows.shift().split(',');
  const col = (name) => head.indexOf(name);
  const cells = rows.map((r) => r.split(','));
  const num = (v) => (v === '' ? NaN : Number(v));
  return {
    subjects: cells.map((c) => Number(c[col('subject')])),
    gender: Int8Array.from(cells, (c) => ({ F: 0, M: 1 })[c[col('gender')]] ?? -1),
    heightCm: Float64Array.from(cells, (c) => num(c[col('height_cm')])),
    ageYears: Float64Array.from(cells, (c) => num(c[col('age_years')])),
  };
}

function axes(trial, sensor) {
  const rec = fewimu.readImu(readFileSync(join(GAIT, `${trial}_${sensor}.txt`)));
  try {
    return fewimu.sixAxesOfImu(rec);
  } finally {
    rec.free();
  }
}

/** Every trial of one placement through segmentSteps + stepFeatures, in one table. */
function tableOf(sensor, subjects) {
  const table = new fewimu.BiometricsTable();
  const perTrial = [];
  for (const s of subjects) {
    for (const t of [1, 2]) {
      const a = axes(`${s}-${t}`, sensor);
      const seg = fewimu.segmentSteps(a.rateHz, a.acc, a.gyr);
      const f = fewimu.stepFeatures(a.rateHz, a.acc, a.gyr, seg.steps);
      table.push(s - 1, f);
      perTrial.push({ trial: `${s}-${t}`, seg, rows: f.length / 56 });
    }
  }
  return { table, perTrial };
}

test('every Voisard trial is cut into steps of a walking period, 56 finite features each', (t) => {
  if (skip(t)) return;
  const { subjects } = participants();
  const names = fewimu.featureNames();
  assert.equal(names.length, 56);
  assert.deepEqual(names.slice(0, 3), ['step_length_frames', 'step_duration_s', 'acc_x_mean']);
  for (const sensor of ['lb', 'lf', 'rf']) {
    const { table, perTrial } = tableOf(sensor, subjects);
    for (const { trial, seg, rows } of perTrial) {
      const what = `${trial}_${sensor}`;
      assert.equal(seg.rateHz, 100, what);
      // A trial is 2 × 10 m with a U-turn: 25–40 steps on the trunk (a period of 0.45 to
      // 0.75 s); a foot sees its own strides (about 1.1 s, though the autocorrelation of a
      // few foot trials peaks first near 0.3 s), 10–30 of them.
      if (sensor === 'lb') {
        assert.ok(seg.stepCount >= 20 && seg.stepCount <= 45, `${what}: ${seg.stepCount} steps`);
        assert.ok(seg.stepPeriodS >= 0.45 && seg.stepPeriodS <= 0.75, `${what}: period ${seg.stepPeriodS} s`);
      } else {
        assert.ok(seg.stepCount >= 10 && seg.stepCount <= 30, `${what}: ${seg.stepCount} strides`);
        assert.ok(seg.stepPeriodS >= 0.3 && seg.stepPeriodS <= 1.2, `${what}: period ${seg.stepPeriodS} s`);
      }
      assert.equal(rows, seg.stepCount, what);
      assert.equal(seg.vertical.length, seg.samples, what);
      const steps = seg.steps;
      for (let k = 0; k < steps.length; k += 2) {
        assert.ok(steps[k] < steps[k + 1] && steps[k + 1] <= seg.samples, `${what}: step ${k / 2}`);
        if (k) assert.ok(steps[k] >= steps[k - 1], `${what}: steps in order`);
      }
      // Every step starts and ends on a valley.
      const valleys = new Set(seg.valleys);
      assert.ok(steps.every((s) => valleys.has(s)), `${what}: cuts on valleys`);
    }
    assert.equal(table.subjects, subjects.length);
    assert.ok(table.features.every(Number.isFinite), `${sensor}: finite features`);
    table.free();
  }
});

test('evaluateBiometrics on the lower-back steps: the confusion matrix holds every tested step', (t) => {
  if (skip(t)) return;
  const p = participants();
  const { table } = tableOf('lb', p.subjects);
  try {
    for (const validation of ['10fold', 'subject']) {
      const e = fewimu.evaluateBiometrics(table, p.gender, p.heightCm, p.ageYears, 'gender', validation, 'all', 60, 1);
      const total = e.confusion.flat().reduce((a, b) => a + b, 0);
      assert.equal(total, e.testRows, validation);
      assert.equal(e.testRows + e.excludedRows, table.rows, `${validation}: every subject has a gender`);
      assert.equal(e.subjects, 10);
      assert.deepEqual(e.classNames, ['female', 'male']);
      assert.equal(e.featureNames.length, 56);
      assert.equal(e.importancePct.length, 56);
      assert.ok(Math.abs(e.importancePct.reduce((a, b) => a + b, 0) - 100) < 1e-6);
      const correct = e.confusion[0][0] + e.confusion[1][1];
      assert.ok(Math.abs(e.classRatePct - (100 * correct) / total) < 1e-9);
      assert.ok(e.chi2P === null || (e.chi2P >= 0 && e.chi2P <= 1));
      assert.equal(e.predictions.length, table.rows);
      // Issue 22: the step and subject levels, each test subject once, and the warning's
      // threshold (ten subjects are fewer than a model needs).
      const [step, subject] = e.levels;
      assert.equal(step.level, 'step');
      assert.equal(subject.level, 'subject');
      assert.ok(Math.abs(step.classRatePct - e.classRatePct) < 1e-9);
      assert.equal(subject.n, 10);
      assert.ok(subject.ci95Pct[0] <= subject.classRatePct && subject.classRatePct <= subject.ci95Pct[1]);
      assert.equal(e.perSubject.length, 10);
      const right = e.perSubject.filter((s) => s.right).length;
      assert.ok(Math.abs(subject.classRatePct - (100 * right) / 10) < 1e-9);
      assert.ok(e.perSubject.every((s) => s.low <= s.high && ['female', 'male'].includes(s.estimate)));
      assert.equal(e.minTrainingSubjects, fewimu.biometricsMinSubjects());
      assert.equal(e.trainingSubjects, validation === 'subject' ? 9 : 10);
      assert.ok(e.trainingSubjects < e.minTrainingSubjects);
    }
    // Subject 10 has no height: the height task leaves its steps out and says so.
    const h = fewimu.evaluateBiometrics(table, p.gender, p.heightCm, p.ageYears, 'height', '10fold', 'acc', 40, 1);
    assert.equal(h.classNames.length, 3);
    assert.equal(h.featureNames.length, 29);
    assert.ok(h.excludedRows > 0, 'subject 10 lacks a height');
    assert.equal(h.confusion.flat().reduce((a, b) => a + b, 0), h.testRows);
    const r = fewimu.evaluateBiometrics(table, p.gender, p.heightCm, p.ageYears, 'height_cm', '10fold', 'all', 40, 1);
    assert.equal(r.confusion, null);
    assert.equal(r.unit, 'cm');
    assert.equal(r.rmse[0].group, 'all');
    assert.equal(r.rmse[0].steps, r.testRows);
    assert.ok(r.rmse[0].rmse > 0 && r.rmse[0].rmse < 20, `height RMSE ${r.rmse[0].rmse} cm`);
    // Within the women (subjects 1, 4, 10) heights 175, 176 and unknown: one class.
    assert.throws(
      () => fewimu.evaluateBiometrics(table, p.gender, p.heightCm, p.ageYears, 'height_female', '10fold', 'all', 10, 1),
      { message: 'evaluateBiometrics: height_female: every step is of one class (171–179 cm), nothing to tell apart' },
    );
  } finally {
    table.free();
  }
});

test('a model trained on nine subjects predicts the tenth, and its bytes give the same model', (t) => {
  if (skip(t)) return;
  const p = participants();
  const held = 4; // subject 4: female, 176 cm, 35 years
  const { table } = tableOf('lb', p.subjects.filter((s) => s !== held));
  const model = fewimu.BiometricsModel.train(table, p.gender, p.heightCm, p.ageYears, 'lb', 'all', 100, 120, 2);
  try {
    assert.equal(model.trainedSubjects, 9);
    assert.equal(model.trainedSteps, table.rows);
    assert.equal(model.rateHz, 100);
    assert.deepEqual(model.tasks.map((x) => [x.name, x.trained]), [['gender', true], ['height', true], ['age', true], ['height_cm', true], ['age_years', true]]);
    const a = axes(`${held}-1`, 'lb');
    const out = model.predict(a.rateHz, a.acc, a.gyr);
    const steps = out.predictedSteps;
    assert.equal(steps, out.stepCount);
    assert.equal(out.perStep.gender.length, 2 * steps);
    assert.equal(out.perStep.height.length, 3 * steps);
    assert.equal(out.perStep.age_years.length, steps);
    assert.equal(out.femaleProbability.length, steps);
    for (const task of ['gender', 'height', 'age']) {
      const g = out.aggregate[task];
      assert.ok(out.classNames[task].includes(g.name), `${task}: ${g.name}`);
      assert.ok(g.confidence > 0 && g.confidence <= 1 && g.agreement > 0 && g.agreement <= 1, `${task}: ${g.confidence} ${g.agreement}`);
      // The confidence is the mean probability of the class over the steps.
      const k = out.classNames[task].length;
      let mean = 0;
      for (let i = 0; i < steps; i++) mean += out.perStep[task][k * i + g.class] / steps;
      assert.ok(Math.abs(mean - g.confidence) < 1e-12, task);
    }
    const h = out.aggregate.height_cm;
    assert.ok(h.mean > 150 && h.mean < 195 && h.sd >= 0, `height ${h.mean} ± ${h.sd}`);
    assert.ok(out.aggregate.age_years.mean > 20 && out.aggregate.age_years.mean < 80);

    const bytes = model.toBytes();
    assert.deepEqual([...bytes.subarray(0, 6)].map((c) => String.fromCharCode(c)).join(''), 'FWBIOM');
    const again = fewimu.BiometricsModel.fromBytes(bytes);
    const out2 = again.predict(a.rateHz, a.acc, a.gyr);
    assert.deepEqual(out2.perStep, out.perStep);
    assert.deepEqual(out2.aggregate, out.aggregate);
    assert.deepEqual(again.importance('gender'), model.importance('gender'));
    again.free();
    // The feature route gives the same as the recording route.
    const f = fewimu.stepFeatures(a.rateHz, a.acc, a.gyr, out.steps);
    assert.deepEqual(model.predictFeatures(f, a.rateHz).aggregate, out.aggregate);
  } finally {
    model.free();
    table.free();
  }
});

test('the gait method trains from a table with the gait features, grouped or not, and predicts a recording', (t) => {
  if (skip(t)) return;
  const p = participants();
  const held = 4;
  const feats = [];
  const gait = [];
  const subject = [];
  for (const s of p.subjects.filter((x) => x !== held)) {
    for (const tr of [1, 2]) {
      const a = axes(`${s}-${tr}`, 'lb');
      const seg = fewimu.segmentSteps(a.rateHz, a.acc, a.gyr);
      const f = fewimu.stepFeatures(a.rateHz, a.acc, a.gyr, seg.steps);
      const g = fewimu.gaitFeatures(a.rateHz, a.acc, a.gyr, seg.steps, seg.stepPeriodS);
      feats.push(...f);
      gait.push(...g);
      for (let i = 0; i < f.length / 56; i++) subject.push(s - 1);
    }
  }
  const table = fewimu.BiometricsTable.fromArrays(Float64Array.from(feats), Uint32Array.from(subject), Float64Array.from(gait));
  const plain = fewimu.BiometricsModel.train(table, p.gender, p.heightCm, p.ageYears, 'lb', 'gait-step', 100, 60, 1);
  const grouped = fewimu.BiometricsModel.train(table, p.gender, p.heightCm, p.ageYears, 'lb', 'gait-step', 100, 60, 1, true);
  try {
    assert.equal(plain.featureSet, 'gait-step');
    assert.equal(plain.featureNames.length, 12);
    // The grouped bootstrap draws other rows: other trees, other importances.
    assert.notDeepEqual(Array.from(grouped.importance('gender')), Array.from(plain.importance('gender')));
    const a = axes(`${held}-1`, 'lb');
    const out = grouped.predict(a.rateHz, a.acc, a.gyr);
    assert.ok(out.predictedSteps > 10, `${out.predictedSteps} steps`);
    assert.ok(Number.isFinite(out.aggregate.height_cm.mean) && out.aggregate.height_cm.mean > 140 && out.aggregate.height_cm.mean < 200, JSON.stringify(out.aggregate.height_cm));
    // A model of the 56 cannot take a table without them being asked for the gait set.
    assert.throws(() => fewimu.BiometricsModel.train(fewimu.BiometricsTable.fromArrays(Float64Array.from(feats), Uint32Array.from(subject)), p.gender, p.heightCm, p.ageYears, 'lb', 'gait-step', 100, 10, 1), /gait/);
  } finally {
    plain.free();
    grouped.free();
    table.free();
  }
});

test('bad input throws an Error that names the export and the cause', (t) => {
  if (skip(t)) return;
  const a = axes('1-1', 'lb');
  const n = a.samples;
  const still = new Float32Array(3 * n).map((_, i) => (i % 3 === 0 ? 9.81 : 0));
  assert.throws(() => fewimu.segmentSteps(100, still, new Float32Array(3 * n)), {
    message: 'segmentSteps: the vertical acceleration is constant (range 0.00e0 m/s²): no steps to find',
  });
  assert.throws(() => fewimu.segmentSteps(100, a.acc.subarray(0, 3 * 150), a.gyr.subarray(0, 3 * 150)), /^Error: segmentSteps: no steps found: 1\.50 s recorded; at least 2\.42 s are needed/);
  assert.throws(() => fewimu.stepFeatures(100, a.acc, a.gyr, new Uint32Array([10, 5])), { message: `stepFeatures: step 0 is [10, 5): a step needs start < end ≤ ${n} (the samples)` });
  if (existsSync(NO_GYRO)) {
    const rec = fewimu.readImu(readFileSync(NO_GYRO));
    assert.throws(() => fewimu.sixAxesOfImu(rec), {
      message: "sixAxesOfImu: the recording has no gyroscope channels: half of the features of Table 4.4 are the angular velocity's",
    });
    rec.free();
  }
  assert.throws(() => fewimu.BiometricsModel.fromBytes(new TextEncoder().encode('not a model')), { message: 'BiometricsModel.fromBytes: model: not a fewimu biometrics model (no FWBIOM magic at byte 0)' });
  assert.throws(() => fewimu.BiometricsModel.fromBytes(new TextEncoder().encode('{"format": 1')), /^Error: BiometricsModel\.fromBytes: model: not JSON/);
  const table = new fewimu.BiometricsTable();
  assert.throws(() => table.push(0, new Float64Array(57)), { message: 'BiometricsTable.push: 57 feature values are not whole rows of 56' });
  table.free();
});

test('the gait method: gaitFeatures beside the 56, a gait-step evaluation per subject', (t) => {
  if (skip(t)) return;
  const p = participants();
  const names = fewimu.gaitFeatureNames();
  assert.equal(names.length, 21);
  const features = [];
  const gait = [];
  const subject = [];
  for (const s of p.subjects) {
    const a = axes(`${s}-1`, 'lb');
    const seg = fewimu.segmentSteps(a.rateHz, a.acc, a.gyr);
    const f = fewimu.stepFeatures(a.rateHz, a.acc, a.gyr, seg.steps);
    const g = fewimu.gaitFeatures(a.rateHz, a.acc, a.gyr, seg.steps, seg.stepPeriodS);
    assert.equal(g.length / names.length, f.length / 56);
    assert.ok(g.every(Number.isFinite));
    features.push(...f);
    gait.push(...g);
    for (let i = 0; i < f.length / 56; i++) subject.push(s - 1);
  }
  const table = fewimu.BiometricsTable.fromArrays(Float64Array.from(features), Uint32Array.from(subject), Float64Array.from(gait));
  const bare = fewimu.BiometricsTable.fromArrays(Float64Array.from(features), Uint32Array.from(subject));
  try {
    const e = fewimu.evaluateBiometrics(table, p.gender, p.heightCm, p.ageYears, 'height_cm', 'loso', 'gait-step', 30, 1, true);
    assert.equal(e.featureNames.length, 12);
    assert.equal(e.featureNames[0], 'vert_std');
    assert.equal(e.groupBootstrap, true);
    const subjectLevel = e.levels.find((l) => l.level === 'subject');
    assert.equal(subjectLevel.n, 9, 'subject 10 has no height');
    assert.ok(subjectLevel.rmseCi95[0] <= subjectLevel.rmse && subjectLevel.rmse <= subjectLevel.rmseCi95[1]);
    assert.ok(subjectLevel.baselineRmse > 0);
    assert.throws(() => fewimu.evaluateBiometrics(bare, p.gender, p.heightCm, p.ageYears, 'gender', 'loso', 'gait', 5, 1),
      /evaluateBiometrics: .*gait features/);
    assert.throws(() => fewimu.BiometricsTable.fromArrays(Float64Array.from(features), Uint32Array.from(subject), new Float64Array(3)),
      /BiometricsTable.fromArrays: 3 gait values/);
  } finally {
    table.free();
    bare.free();
  }
});
