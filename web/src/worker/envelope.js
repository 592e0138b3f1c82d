// Plot series for long recordings: per sample while they fit, else a min/max envelope
// per bucket (every peak survives, so steps still show). One rule for every view's plot.

/**
 * `curves` (equal-length arrays) against time at `rateHz`: `{t, curves, decimated}`,
 * `decimated` the samples per bucket (1: every sample, `curves` as given).
 * @param {ArrayLike<number>[]} curves
 * @param {number} rateHz
 * @param {number} max the most points a curve may have
 */
export function envelope(curves, rateHz, max) {
  const n = curves[0]?.length ?? 0;
  if (n <= max) {
    const t = new Float64Array(n);
    for (let i = 0; i < n; i++) t[i] = i / rateHz;
    return { t, curves, decimated: 1 };
  }
  const per = Math.ceil((2 * n) / max);
  const buckets = Math.ceil(n / per);
  const t = new Float64Array(2 * buckets);
  const out = curves.map(() => new Float32Array(2 * buckets));
  for (let b = 0; b < buckets; b++) {
    const lo = b * per;
    const hi = Math.min(n, lo + per);
    t[2 * b] = lo / rateHz;
    t[2 * b + 1] = (hi - 1) / rateHz;
    curves.forEach((c, k) => {
      let a = Infinity, z = -Infinity;
      for (let i = lo; i < hi; i++) {
        if (c[i] < a) a = c[i];
        if (c[i] > z) z = c[i];
      }
      out[k][2 * b] = a;
      out[k][2 * b + 1] = z;
    });
  }
  return { t, curves: out, decimated: per };
}
