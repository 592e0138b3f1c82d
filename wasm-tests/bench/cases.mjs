// Benchmark cases for the wasm build, run in Node and in Chromium by run.mjs. Each case
// times fewimu's wasm export against a baseline measured in the same run: a plain
// JavaScript port of the same algorithm (what a web developer would write instead) and
// the cost of copying the input (the floor for any call across the boundary).

export function movingAverageJs(x, window) {
  const n = x.length;
  const half = window >> 1;
  const prefix = new Float64Array(n + 1);
  for (let i = 0; i < n; i++) prefix[i + 1] = prefix[i] + x[i];
  const out = new Float32Array(n);
  for (let i = 0; i < n; i++) {
    const h = Math.min(half, i, n - 1 - i);
    out[i] = (prefix[i + h + 1] - prefix[i - h]) / (2 * h + 1);
  }
  return out;
}

export function movingAverageChannelsJs(data, channels, window) {
  const frames = data.length / channels;
  const out = new Float32Array(data.length);
  const column = new Float32Array(frames);
  for (let c = 0; c < channels; c++) {
    for (let i = 0; i < frames; i++) column[i] = data[i * channels + c];
    const smooth = movingAverageJs(column, window);
    for (let i = 0; i < frames; i++) out[i * channels + c] = smooth[i];
  }
  return out;
}

export function normMinusGJs(acc, g) {
  const out = new Float32Array(acc.length / 3);
  for (let i = 0; i < out.length; i++) out[i] = Math.hypot(acc[3 * i], acc[3 * i + 1], acc[3 * i + 2]) - g;
  return out;
}

function besselI0(x) {
  const q = (x * x) / 4;
  let term = 1;
  let sum = 1;
  for (let k = 1; k < 200; k++) {
    term *= q / (k * k);
    sum += term;
    if (term < sum * 1e-17) break;
  }
  return sum;
}

/** The same Kaiser-windowed sinc resampler as crates/signal, ported line by line. */
export function makeResamplerJs(rateInHz, rateOutHz, { rolloff = 0.9, zeroCrossings = 16, beta = 8.6 } = {}) {
  const OVERSAMPLING = 512;
  const step = rateInHz / rateOutHz;
  const cutoff = rolloff * Math.min(rateOutHz / rateInHz, 1);
  const halfWidth = zeroCrossings / cutoff;
  const len = Math.ceil(halfWidth * OVERSAMPLING) + 2;
  const table = new Float64Array(len);
  const i0b = besselI0(beta);
  for (let i = 0; i < len; i++) {
    const d = i / OVERSAMPLING;
    if (d >= halfWidth) continue;
    const r = d / halfWidth;
    const px = Math.PI * cutoff * d;
    const sinc = Math.abs(px) < 1e-12 ? 1 : Math.sin(px) / px;
    table[i] = cutoff * sinc * (besselI0(beta * Math.sqrt(1 - r * r)) / i0b);
  }
  return (data, channels) => {
    const frames = data.length / channels;
    const framesOut = Math.floor(((frames - 1) * rateOutHz) / rateInHz + 1e-9) + 1;
    const out = new Float32Array(framesOut * channels);
    const acc = new Float64Array(channels);
    for (let k = 0; k < framesOut; k++) {
      const t = k * step;
      const lo = Math.max(0, Math.ceil(t - halfWidth));
      const hi = Math.min(frames - 1, Math.floor(t + halfWidth));
      acc.fill(0);
      let wsum = 0;
      for (let j = lo; j <= hi; j++) {
        const x = Math.abs(t - j) * OVERSAMPLING;
        const i = x | 0;
        const w = i + 1 >= len ? 0 : table[i] * (1 - (x - i)) + table[i + 1] * (x - i);
        wsum += w;
        for (let c = 0; c < channels; c++) acc[c] += w * data[j * channels + c];
      }
      for (let c = 0; c < channels; c++) out[k * channels + c] = acc[c] / wsum;
    }
    return out;
  };
}

function signal(n) {
  const x = new Float32Array(n);
  for (let i = 0; i < n; i++) x[i] = Math.sin(i * 0.01) * 3 + Math.cos(i * 0.37);
  return x;
}

/** @param {any} fewimu the initialised module */
export function cases(fewimu) {
  const x = signal(100_000);
  const acc = signal(3 * 60_000); // 10 min of a 3-axis accelerometer at 100 Hz
  const resampleJs = makeResamplerJs(100, 25);
  return [
    {
      group: 'moving_average 100k samples, window 5',
      baselines: { 'js copy (floor)': () => x.slice(), 'js prefix sum': () => movingAverageJs(x, 5) },
      fewimu: () => fewimu.movingAverage(x, 5),
    },
    {
      group: 'resample 3 ch × 60k frames, 100 → 25 Hz',
      baselines: { 'js copy (floor)': () => acc.slice(), 'js same algorithm': () => resampleJs(acc, 3) },
      fewimu: () => fewimu.resampleChannels(acc, 3, 100, 25),
    },
    {
      group: 'preprocessAcc (resample + MA + ‖a‖−g), 10 min at 100 Hz',
      baselines: { 'js same algorithm': () => normMinusGJs(movingAverageChannelsJs(resampleJs(acc, 3), 3, 5), 9.80665) },
      fewimu: () => fewimu.preprocessAcc(acc, 100),
    },
    {
      group: 'demoWalk: forward kinematics, 600 frames × 21 joints',
      baselines: { 'js copy of the result (floor)': ((walk) => () => walk.slice())(fewimu.demoWalk(600, 60)) },
      fewimu: () => fewimu.demoWalk(600, 60),
    },
  ];
}

/** Median wall time of `fn` in ms over `runs` runs after `warmup` runs. */
export function time(fn, now, { runs = 15, warmup = 3 } = {}) {
  for (let i = 0; i < warmup; i++) fn();
  const t = [];
  for (let i = 0; i < runs; i++) {
    const t0 = now();
    fn();
    t.push(now() - t0);
  }
  t.sort((a, b) => a - b);
  return t[t.length >> 1];
}

/** Runs every case, interleaving baseline and fewimu runs so drifts hit both alike. */
export function runAll(fewimu, now) {
  const rows = [];
  for (const c of cases(fewimu)) {
    const fewimuMs = time(c.fewimu, now);
    for (const [name, fn] of Object.entries(c.baselines)) {
      const baselineMs = time(fn, now);
      rows.push({ group: c.group, baseline: name, baselineMs, fewimuMs, ratio: fewimuMs / baselineMs });
    }
  }
  return rows;
}

export function format(rows, title) {
  const lines = [`\n${title}`, `  ${'case'.padEnd(58)} ${'baseline'.padEnd(30)} ${'base ms'.padStart(9)} ${'wasm ms'.padStart(9)} ${'wasm/base'.padStart(9)}`];
  for (const r of rows) {
    const num = (v, d) => (Number.isFinite(v) ? v.toFixed(d) : '—');
    lines.push(`  ${r.group.padEnd(58)} ${r.baseline.padEnd(30)} ${num(r.baselineMs, 3).padStart(9)} ${num(r.fewimuMs, 3).padStart(9)} ${num(r.ratio, 2).padStart(9)}`);
  }
  return lines.join('\n');
}

/**
 * Parse throughput of the wasm readers on real files, beside baselines measured in the
 * same run: three.js's BVHLoader (given the text already decoded, which favours it),
 * splitting the same text into lines and tokens (a floor for any JS text parser), and a
 * copy of the bytes (the floor for a binary reader).
 * @param {{bvh: Uint8Array, asf: Uint8Array, amc: Uint8Array, c3d: Uint8Array, trc: Uint8Array, awinda: Uint8Array}} files
 */
export function parseCases(fewimu, files, BVHLoader) {
  const bvhText = new TextDecoder().decode(files.bvh);
  const amcText = new TextDecoder().decode(files.amc);
  const tokens = (text) => {
    let n = 0;
    for (const line of text.split('\n')) n += line.split(/\s+/).length;
    return n;
  };
  const free = (o) => o.free();
  return [
    {
      group: `BVH ${(files.bvh.length / 1e6).toFixed(2)} MB (dog, 66 channels)`,
      bytes: files.bvh.length,
      baselines: { 'three.js BVHLoader': () => new BVHLoader().parse(bvhText), 'js split lines+tokens': () => tokens(bvhText) },
      fewimu: () => free(fewimu.readBvh(files.bvh)),
    },
    {
      group: `ASF/AMC ${(files.amc.length / 1e6).toFixed(2)} MB (HDM05)`,
      bytes: files.amc.length,
      baselines: { 'js split lines+tokens': () => tokens(amcText) },
      fewimu: () => free(fewimu.readAsfAmc(files.asf, files.amc)),
    },
    {
      group: `TRC ${(files.trc.length / 1e6).toFixed(2)} MB (OpenSim, 41 markers)`,
      bytes: files.trc.length,
      baselines: { 'js split lines+tokens': () => tokens(new TextDecoder().decode(files.trc)) },
      fewimu: () => free(fewimu.readTrc(files.trc)),
    },
    {
      group: `Xsens Awinda ${(files.awinda.length / 1e6).toFixed(2)} MB (gaps rebuilt)`,
      bytes: files.awinda.length,
      baselines: { 'js split lines+tokens': () => tokens(new TextDecoder().decode(files.awinda)) },
      fewimu: () => free(fewimu.readImu(files.awinda)),
    },
    {
      group: `C3D ${(files.c3d.length / 1e6).toFixed(2)} MB (Vicon, 51 markers, 38 analog)`,
      bytes: files.c3d.length,
      baselines: { 'js copy of the bytes (floor)': () => files.c3d.slice() },
      fewimu: () => free(fewimu.readC3d(files.c3d)),
    },
  ];
}

export function runParse(fewimu, files, BVHLoader, now) {
  const rows = [];
  for (const c of parseCases(fewimu, files, BVHLoader)) {
    const fewimuMs = time(c.fewimu, now, { runs: 9, warmup: 2 });
    for (const [name, fn] of Object.entries(c.baselines)) {
      const baselineMs = time(fn, now, { runs: 9, warmup: 2 });
      rows.push({ group: `${c.group}: ${(c.bytes / 1e3 / fewimuMs).toFixed(0)} MB/s`, baseline: `${name} ${(c.bytes / 1e3 / baselineMs).toFixed(0)} MB/s`, baselineMs, fewimuMs, ratio: fewimuMs / baselineMs });
    }
  }
  return rows;
}
