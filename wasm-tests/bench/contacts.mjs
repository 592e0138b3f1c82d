// Benchmark case for the ground-contact detector in wasm, run in Node and in Chromium by
// run.mjs: a real Voisard lower-back trial (100 Hz Xsens MTw, read and gap-filled by the
// wasm readers) tiled to about a million samples, through `detectContacts` — beside
// baselines measured in the same run over the same samples: a plain JavaScript step
// counter (‖a‖, a centred moving average, peaks above a threshold at least 0.3 s apart:
// what a web developer would write in an afternoon) and the wasm `preprocessAcc` export
// (resample + moving average + ‖a‖ − g: the cheapest wasm pass over the same input).
import { time } from './cases.mjs';

export const CONTACTS_SAMPLES = 1_000_000;
const XSENS_LOWER_BACK = new Float32Array([0, 0, -1]);

/** `samples × 3` values: `xyz` repeated until `samples` frames. */
export function tile(xyz, samples) {
  const out = new Float32Array(3 * samples);
  for (let at = 0; at < out.length; at += xyz.length) out.set(xyz.subarray(0, Math.min(xyz.length, out.length - at)), at);
  return out;
}

/** The JavaScript baseline: initial contacts as peaks of the smoothed ‖a‖. */
export function peakStepsJs(acc, rateHz) {
  const n = acc.length / 3;
  const half = Math.max(1, Math.round(0.05 * rateHz));
  const prefix = new Float64Array(n + 1);
  for (let i = 0; i < n; i++) {
    const x = acc[3 * i], y = acc[3 * i + 1], z = acc[3 * i + 2];
    prefix[i + 1] = prefix[i] + Math.sqrt(x * x + y * y + z * z);
  }
  const smooth = new Float32Array(n);
  let sum = 0, sumSq = 0;
  for (let i = 0; i < n; i++) {
    const h = Math.min(half, i, n - 1 - i);
    const v = (prefix[i + h + 1] - prefix[i - h]) / (2 * h + 1);
    smooth[i] = v;
    sum += v;
    sumSq += v * v;
  }
  const mean = sum / n;
  const threshold = mean + 0.5 * Math.sqrt(Math.max(0, sumSq / n - mean * mean));
  const gap = Math.round(0.3 * rateHz);
  const peaks = [];
  for (let i = 1; i < n - 1; i++) {
    const v = smooth[i];
    if (v < threshold || v < smooth[i - 1] || v <= smooth[i + 1]) continue;
    const last = peaks.length - 1;
    if (last >= 0 && i - peaks[last] < gap) {
      if (v > smooth[peaks[last]]) peaks[last] = i;
    } else peaks.push(i);
  }
  return peaks;
}

/**
 * Rows for format() of cases.mjs: samples/s of each variant, the wasm detector against
 * each baseline. `lowerBack` is the bytes of a Voisard `<s>-<t>_lb.txt`.
 */
export function runContacts(fewimu, lowerBack, now, { samples = CONTACTS_SAMPLES, runs = 5 } = {}) {
  const rec = fewimu.readImu(lowerBack);
  const trunk = fewimu.trunkOfImu(rec);
  rec.free();
  const rateHz = trunk.rateHz;
  const acc = tile(trunk.acc, samples);
  const gyr = tile(trunk.gyr, samples);
  const trialSamples = trunk.samples;
  trunk.free();
  let steps = 0;
  const detect = () => {
    const c = fewimu.detectContacts(rateHz, acc, gyr, 'gait', XSENS_LOWER_BACK);
    steps = c.steps;
    c.free();
  };
  const detectMs = time(detect, now, { runs, warmup: 1 });
  const perS = (ms) => `${((samples / ms) * 1e3 / 1e6).toFixed(2)} M samples/s`;
  const group = `detectContacts gait, ${(samples / 1e6).toFixed(1)} M samples at ${rateHz} Hz (Voisard trial × ${Math.ceil(samples / trialSamples)}, ${steps} steps): ${perS(detectMs)}`;
  const jsPeaks = peakStepsJs(acc, rateHz).length;
  const baselines = {
    [`js ‖a‖ + moving average + peaks (${jsPeaks} peaks)`]: () => peakStepsJs(acc, rateHz),
    'wasm preprocessAcc (same input)': () => fewimu.preprocessAcc(acc, rateHz),
  };
  const rows = [];
  const baselineMs = {};
  for (const [name, fn] of Object.entries(baselines)) {
    baselineMs[name] = time(fn, now, { runs, warmup: 1 });
    rows.push({ group, baseline: `${name}: ${perS(baselineMs[name])}`, baselineMs: baselineMs[name], fewimuMs: detectMs, ratio: detectMs / baselineMs[name] });
  }
  // The causal (live) detector: batch, and as a live worker feeds it (10 samples, 0.1 s,
  // per push).
  const causalMs = time(() => fewimu.detectContacts(rateHz, acc, gyr, 'causal', XSENS_LOWER_BACK).free(), now, { runs, warmup: 1 });
  const streamMs = time(() => {
    const s = new fewimu.ContactStream(rateHz, XSENS_LOWER_BACK);
    for (let i = 0; i < samples; i += 10) s.push(acc.subarray(3 * i, 3 * Math.min(samples, i + 10)), gyr.subarray(3 * i, 3 * Math.min(samples, i + 10)));
    s.finish();
    s.free();
  }, now, { runs: Math.min(runs, 3), warmup: 0 });
  for (const [name, ms] of [[`detectContacts causal (final after 0.23 s): ${perS(causalMs)}`, causalMs], [`ContactStream causal, 10 samples per push: ${perS(streamMs)}`, streamMs]]) {
    for (const [b, bms] of Object.entries(baselineMs)) {
      rows.push({ group: name, baseline: `${b}: ${perS(bms)}`, baselineMs: bms, fewimuMs: ms, ratio: ms / bms });
    }
  }
  return rows;
}
