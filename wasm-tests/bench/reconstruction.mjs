// Benchmark case for full-body reconstruction in wasm (dissertation ch. 3), run in Node
// and in headless Chromium by run.mjs, single thread, beside a plain-JavaScript baseline
// measured in the same run.
//
// Two bases: the real Bandai Namco base (every take of the unpacked dataset-2 but the
// test take, ≈ 2.7·10⁵ real frames, `tile: false`), and the one below.
//
// The base: every HDM05 motion of the shared data but the test motion (built in Node,
// its bytes handed to the page), **tiled to about 6·10⁵ frames for timing only**
// (`KnowledgeBase.tiled`: each copy's features jittered by 0.05 m/s² so the kd-tree sees
// distinct points; the poses repeat), the size of the dissertation's HDM05 base. Default
// parameters: K = default_k(N) = 4096 at that size, M = 13, I = 64, setup E, GCCMR.
// Reported: the kd-tree build (ms), then per frame the nearest-neighbour search, the
// graph update and the synthesis (ms) and frames/s; the baseline is a brute-force kNN in
// plain JavaScript over the same features (a linear scan of every frame's squared
// distance, then the K smallest by a typed-array select), for a few frames.

/** Frames of the timed base. */
export const TARGET_FRAMES = 600_000;
/** Frames the brute-force baseline queries. */
const JS_QUERIES = 5;

/** K smallest of `d` (indices into it), by quickselect on a copy: O(N). */
function kSmallest(d, k) {
  const idx = new Uint32Array(d.length);
  for (let i = 0; i < idx.length; i++) idx[i] = i;
  let lo = 0;
  let hi = idx.length - 1;
  while (lo < hi) {
    const pivot = d[idx[(lo + hi) >> 1]];
    let i = lo;
    let j = hi;
    while (i <= j) {
      while (d[idx[i]] < pivot) i++;
      while (d[idx[j]] > pivot) j--;
      if (i <= j) {
        const t = idx[i];
        idx[i++] = idx[j];
        idx[j--] = t;
      }
    }
    if (k - 1 <= j) hi = j;
    else if (k - 1 >= i) lo = i;
    else break;
  }
  return idx.subarray(0, k);
}

/** The brute-force kNN of one query over `features` (frames × dims). */
export function bruteKnn(features, dims, q, k, dist) {
  const n = features.length / dims;
  for (let i = 0, o = 0; i < n; i++, o += dims) {
    let s = 0;
    for (let c = 0; c < dims; c++) {
      const v = features[o + c] - q[c];
      s += v * v;
    }
    dist[i] = s;
  }
  return kSmallest(dist, k);
}

/**
 * @param {any} fewimu the module
 * @param {{base: Uint8Array, asf: Uint8Array, amc: Uint8Array}} files the base's bytes
 *   (the test motion left out) and the test motion's ASF/AMC
 * @param {() => number} now milliseconds
 * @param {{frames?: number}} [options] test frames timed (default: all of the motion)
 */
export function runReconstruction(fewimu, { base, asf, amc, bvh }, now, { frames, tile = true } = {}) {
  const small = fewimu.KnowledgeBase.fromBytes(base);
  const copies = tile ? Math.max(1, Math.round(TARGET_FRAMES / small.frames)) : 1;
  const t0 = now();
  const kb = tile ? small.tiled(copies, 0.05, 1) : small;
  const tileMs = now() - t0;
  if (tile) small.free();
  const motion = bvh ? fewimu.readBvh(bvh) : fewimu.readAsfAmc(asf, amc, 120);
  const input = fewimu.simulateInput(motion, 'E');
  const n = Math.min(frames ?? input.frames, input.frames);
  const acc = input.acc.subarray(0, n * 9);
  const contacts = input.contactsAnnotated.subarray(0, n * 2);
  const first = new fewimu.Reconstruction(kb, 'E', 'gccmr');
  const r = first.forMotion(motion, 'gccmr');
  const t1 = now();
  const out = r.reconstructMotion(acc, contacts);
  const wallMs = now() - t1;
  const times = r.stageTimes();
  const err = input.error(out);
  const k = r.k;

  // The baseline: brute force in plain JavaScript over the same features.
  const features = kb.setupFeatures('E');
  const dist = new Float32Array(kb.frames);
  const t2 = now();
  let check = 0;
  for (let f = 0; f < JS_QUERIES; f++) check += bruteKnn(features, 9, acc.subarray(f * 9, f * 9 + 9), k, dist)[0];
  const jsMs = (now() - t2) / JS_QUERIES;
  const rows = [
    { group: `kd-tree build, ${kb.frames.toLocaleString('en')} frames (${tile ? `base tiled ×${copies} for timing` : 'real frames, no tiling'})`, baseline: '(none: the scan needs no index)', baselineMs: NaN, fewimuMs: first.kdBuildMs, ratio: NaN },
    { group: `NN search per frame, K = ${k} (setup E, 9 dims)`, baseline: `JS brute-force kNN, ${JS_QUERIES} frames`, baselineMs: jsMs, fewimuMs: times.nnMs / times.frames, ratio: times.nnMs / times.frames / jsMs },
    { group: `graph update per frame (OLNG/GCCMR, M = ${times.window})`, baseline: '—', baselineMs: NaN, fewimuMs: times.graphMs / times.frames, ratio: NaN },
    { group: `synthesis per frame (I = ${times.candidates})`, baseline: '—', baselineMs: NaN, fewimuMs: times.synthMs / times.frames, ratio: NaN },
    { group: `whole frame, GCCMR (${n} frames; ${(1000 / (wallMs / n)).toFixed(1)} frames/s)`, baseline: 'JS NN alone', baselineMs: jsMs, fewimuMs: wallMs / n, ratio: wallMs / n / jsMs },
  ];
  const summary = { frames: kb.frames, copies, tileMs, k, kdBuildMs: first.kdBuildMs, nnMs: times.nnMs / times.frames, graphMs: times.graphMs / times.frames, synthMs: times.synthMs / times.frames, frameMs: wallMs / n, fps: 1000 / (wallMs / n), jsBruteMs: jsMs, rmsCm: err.rmsCm, testFrames: n, check };
  for (const o of [kb, motion, input, first, r]) o.free();
  return { rows, summary };
}
