// The Analysis view's side of the worker: ground contacts from one lower-trunk IMU.
// A recording comes from a file (any IMU text the Rust readers know: `readImu` →
// `trunkOfImu`, gaps filled) or from the open database (`xsens_data` / `imu_data` rows →
// `TrunkRecording`); an optional Voisard `<s>-<t>.json` gives the ground truth. The wasm
// detector runs here, and everything the page plots leaves as flat typed arrays
// (transferred): the input signal (decimated to an envelope for very long recordings),
// the reassigned spectrogram's points (strongest last, thinned to the strongest when
// there are very many), run-length contact states per foot, steps and the summary.

/** Forward axes of the two mountings the shared data uses (docs/contacts.md). */
export const FORWARD_AXES = {
  xsens: [0, 0, -1], // an Xsens MTw flat on the lower back: its z axis points backwards
  mobilised: [0, 0, 1], // Mobilise-D: x up, y medio-lateral, z forward
};
import { withImu } from './imu-source.js';
import { envelope } from './envelope.js';

/** Most points of the input plot; longer recordings become a min/max envelope. */
export const MAX_SIGNAL_POINTS = 200_000;
/** Most spectrogram points sent to the page; the strongest are kept. */
export const MAX_SPECTROGRAM_POINTS = 150_000;
/** The spectrogram plot's frequency range, Hz (steps and their first harmonics). */
export const MAX_PLOT_HZ = 6;

/** IMU recordings of the open database (the core's `imuFiles`), lower-back sensors
 * first: `{table, id, motion, actors, path, sensor, joint, frames, rateHz, gyroscope}`. */
export function sources(db, fewimu) {
  const order = (f) => [f.joint === 'lowerback' ? 0 : 1, f.table, f.shortPath];
  const cmp = (a, b) => { const x = order(a), y = order(b); for (let i = 0; i < 3; i++) if (x[i] !== y[i]) return x[i] < y[i] ? -1 : 1; return 0; };
  return fewimu.imuFiles(db).sort(cmp).map((f) => ({
    table: f.table, id: f.id, motion: f.motion, actors: f.actors, path: f.shortPath, sensor: f.sensor,
    joint: f.joint ?? '', frames: f.frameCount, rateHz: f.rateInHz, gyroscope: f.gyroscope,
  }));
}

/** Run-length states: `[start, end, state, …]` (end exclusive); runs of `skip` left out. */
export function runs(states, skip = -1) {
  const out = [];
  let start = 0;
  for (let i = 1; i <= states.length; i++) {
    if (i === states.length || states[i] !== states[start]) {
      if (states[start] !== skip) out.push(start, i, states[start]);
      start = i;
    }
  }
  return Uint32Array.from(out);
}

/**
 * The input plot: time, ‖a‖ − g and the dynamic vertical acceleration per sample, or
 * for more than `max` samples a min/max envelope per bucket (both curves keep every
 * peak, so steps still show).
 */
export function signalSeries(acc, vertical, rateHz, max = MAX_SIGNAL_POINTS) {
  const g = 9.80665;
  const norm = new Float32Array(vertical.length);
  for (let i = 0; i < norm.length; i++) norm[i] = Math.sqrt(acc[3 * i] ** 2 + acc[3 * i + 1] ** 2 + acc[3 * i + 2] ** 2) - g;
  const { t, curves: [a, v], decimated } = envelope([norm, vertical], rateHz, max);
  return { t, norm: a, vertical: v, decimated };
}

/**
 * Spectrogram points below `maxHz`, weakest first; the strongest `max` when more. A
 * counting sort on the intensity quantised to 1/64 dB (the plot's colours are far
 * coarser), so an hour of walking (≈ 2 M points) takes milliseconds, not a sort.
 */
export function spectrogramPoints(times, freqs, dbs, { maxHz = MAX_PLOT_HZ, max = MAX_SPECTROGRAM_POINTS } = {}) {
  let lo = 0;
  for (let i = 0; i < dbs.length; i++) if (freqs[i] <= maxHz && dbs[i] < lo) lo = dbs[i];
  const K = Math.max(1, Math.ceil(-lo * 64) + 1);
  const bucket = (i) => Math.min(K - 1, Math.max(0, Math.floor((dbs[i] - lo) * 64)));
  const counts = new Uint32Array(K);
  let inBand = 0;
  for (let i = 0; i < freqs.length; i++) {
    if (freqs[i] > maxHz) continue;
    counts[bucket(i)]++;
    inBand++;
  }
  // The weakest buckets that do not fit are dropped, and the weakest points of the
  // bucket on the edge (in the arrays' order).
  const keep = Math.min(inBand, max);
  let skip = inBand - keep;
  const start = new Uint32Array(K);
  const room = new Uint32Array(K);
  let at = 0;
  for (let k = 0; k < K; k++) {
    const drop = Math.min(skip, counts[k]);
    skip -= drop;
    room[k] = counts[k] - drop;
    start[k] = at;
    at += room[k];
  }
  const t = new Float32Array(keep);
  const f = new Float32Array(keep);
  const db = new Float32Array(keep);
  const skipped = new Uint32Array(K);
  for (let i = 0; i < freqs.length; i++) {
    if (freqs[i] > maxHz) continue;
    const k = bucket(i);
    if (skipped[k] < counts[k] - room[k]) {
      skipped[k]++;
      continue;
    }
    const j = start[k]++;
    t[j] = times[i];
    f[j] = freqs[i];
    db[j] = dbs[i];
  }
  return { t, f, db, total: freqs.length, inBand };
}

/**
 * Runs the detector. payload: `{source: {kind: 'file', bytes, name} | {kind: 'db', table,
 * id}, labels?: {text, name}, method: 'gait' | 'causal' | 'dissertation', forwardAxis: [x, y, z] |
 * 'auto', floorDb?}`. Returns `{result, buffers}`.
 */
export function analyse(db, fewimu, { source, labels, method = 'gait', forwardAxis = 'auto', floorDb = -20 }, ctx) {
  const got = withImu(db, fewimu, source, (rec) => fewimu.trunkOfImu(rec));
  if (!got) throw new Error('choose a recording: a file, or an IMU recording of the database');
  const trunk = got.value;
  got.mounting = /^Xsens/.test(got.format) ? 'xsens' : 'mobilised';
  let contacts, reference, spectrum;
  try {
    const axis = forwardAxis === 'auto' ? FORWARD_AXES[got.mounting] : forwardAxis;
    const rateHz = trunk.rateHz;
    const acc = trunk.acc;
    const gyr = trunk.gyr;
    contacts = fewimu.detectContacts(rateHz, acc, gyr, method, new Float32Array(axis));
    if (ctx?.isCancelled()) return null;
    const frames = contacts.frames;
    // The analysis view always shows the reassigned spectrogram (Fig. 3.3): the method's
    // own points, or computed for it when the step detector ran.
    let times, freqs, dbs;
    if (method === 'dissertation' && floorDb === -20) {
      times = contacts.reassignedTimesS;
      freqs = contacts.reassignedFreqsHz;
      dbs = contacts.reassignedIntensitiesDb;
    } else {
      spectrum = fewimu.reassignedSpectrogram(rateHz, acc, floorDb);
      times = spectrum.timesS;
      freqs = spectrum.freqsHz;
      dbs = spectrum.intensitiesDb;
    }
    const points = spectrogramPoints(times, freqs, dbs);
    const signal = signalSeries(acc, contacts.vertical, rateHz);
    const detected = { left: runs(contacts.left), right: runs(contacts.right) };
    const stepIc = contacts.stepIc;
    const stepFoot = contacts.stepFoot;
    const summary = {
      steps: contacts.steps,
      cadenceStepsPerMin: contacts.cadenceStepsPerMin,
      reliablePct: 100 * contacts.reliableShare,
    };
    let truth = null;
    if (labels) {
      try {
        reference = fewimu.voisardReference(labels.text, frames);
      } catch (err) {
        throw new Error(`${labels.name}: ${err.message}`);
      }
      summary.metrics = fewimu.evaluateContacts(contacts, reference);
      // 0 is "not labelled" in a reference: nothing to draw.
      truth = { name: labels.name, left: runs(reference.left, 0), right: runs(reference.right, 0), icFrames: reference.icFrames, icFoot: reference.icFoot, regions: reference.regions };
    }
    const result = {
      name: got.name,
      format: got.format,
      method,
      forwardAxis: Array.from(axis),
      rateHz,
      frames,
      durationS: frames / rateHz,
      filledValues: trunk.filledValues,
      missingSamples: got.missing ?? null,
      warnings: got.warnings,
      signal,
      points,
      floorDb,
      detected,
      stepIc,
      stepFoot,
      truth,
      summary,
    };
    const buffers = [signal.t, signal.norm, signal.vertical, points.t, points.f, points.db, detected.left, detected.right, stepIc, stepFoot];
    if (truth) buffers.push(truth.left, truth.right, truth.icFrames, truth.icFoot, truth.regions);
    return { result, buffers: buffers.map((b) => b.buffer) };
  } finally {
    trunk.free();
    contacts?.free();
    reference?.free();
    spectrum?.free();
  }
}
