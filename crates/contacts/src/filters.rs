//! The few filters the detectors use, written so that a sample's value depends only on
//! the samples within a fixed radius (the streaming form re-runs them on a trailing
//! buffer and must get the same numbers).

/// Samples between exact recomputations of a running window sum. The streaming form
/// starts its buffers on multiples of this, so both forms round identically.
pub const BLOCK: usize = 1024;

/// Mean of `x` over `[i − back, i + ahead]` ∩ the signal, for every `i`: a running sum,
/// recomputed exactly every [`BLOCK`] samples so that rounding depends only on the
/// samples since the last block boundary, never on where the signal starts.
pub fn window_mean(x: &[f64], back: usize, ahead: usize) -> Vec<f64> {
    let n = x.len();
    let mut out = Vec::with_capacity(n);
    let (mut lo, mut hi, mut sum) = (0usize, 0usize, 0.0f64);
    for i in 0..n {
        let new_lo = i.saturating_sub(back);
        let new_hi = (i + ahead + 1).min(n);
        if i % BLOCK == 0 {
            sum = x[new_lo..new_hi].iter().sum();
        } else {
            for v in &x[hi..new_hi] {
                sum += v;
            }
            for v in &x[lo..new_lo] {
                sum -= v;
            }
        }
        lo = new_lo;
        hi = new_hi;
        out.push(sum / (hi - lo) as f64);
    }
    out
}

/// Root mean square of `x` over `[i − back, i + ahead]` ∩ the signal.
pub fn window_rms(x: &[f64], back: usize, ahead: usize) -> Vec<f64> {
    let sq: Vec<f64> = x.iter().map(|v| v * v).collect();
    window_mean(&sq, back, ahead)
        .into_iter()
        .map(f64::sqrt)
        .collect()
}

/// Gaussian smoothing with standard deviation `sigma` samples (kernel radius
/// `⌊4σ⌋ + 1`), the signal extended by its end values.
pub fn gaussian(x: &[f64], sigma: f64) -> Vec<f64> {
    let r = (4.0 * sigma) as usize + 1;
    let mut k: Vec<f64> = (0..=2 * r)
        .map(|j| {
            let t = j as f64 - r as f64;
            (-0.5 * (t / sigma).powi(2)).exp()
        })
        .collect();
    let s: f64 = k.iter().sum();
    k.iter_mut().for_each(|v| *v /= s);
    let n = x.len();
    (0..n)
        .map(|i| {
            k.iter()
                .enumerate()
                .map(|(j, w)| {
                    let idx = (i + j).saturating_sub(r).min(n - 1);
                    w * x[idx]
                })
                .sum()
        })
        .collect()
}

/// Central difference (one-sided at the ends), per sample.
pub fn derivative(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|i| match (i, n) {
            (_, 0 | 1) => 0.0,
            (0, _) => x[1] - x[0],
            (i, n) if i == n - 1 => x[n - 1] - x[n - 2],
            _ => (x[i + 1] - x[i - 1]) / 2.0,
        })
        .collect()
}
