//! Features beyond the dissertation's 56 (issue 22): per-step features in a
//! gravity-aligned frame, step time normalised by the recording's own step time, and
//! recording-level gait measures, so that a sensor's mounting and a walker's speed weigh
//! less than the walker.
//!
//! The frame: "up" is the mean direction of the (smoothed) acceleration over the
//! recording ([`Recording::vertical_mps2`]); the vertical acceleration is the projection
//! on it minus its mean over the recording (gravity), the horizontal acceleration is the
//! magnitude of what is left, and the angular velocity is taken as its magnitude. None of
//! the three depends on how the unit is turned about the vertical or tilted on the body.
//!
//! Per step (`[a, b)`):
//!
//! | feature | definition |
//! |---|---|
//! | `vert_std`, `vert_min`, `vert_max`, `vert_range` | of the vertical acceleration, m/s² |
//! | `horiz_mean`, `horiz_std`, `horiz_max` | of the horizontal acceleration's magnitude, m/s² |
//! | `gyr_mag_mean`, `gyr_mag_std`, `gyr_mag_max` | of the angular velocity's magnitude, rad/s |
//! | `step_time_rel` | the step's duration / the recording's median step duration |
//! | `vert_displacement_m` | the range of the vertical position over the step: the vertical acceleration integrated twice, each integral's mean over the step removed (the trunk's up-and-down excursion, Zijlstra & Hof's inverted pendulum input) |
//!
//! Per recording (the same for each of its steps):
//!
//! | feature | definition |
//! |---|---|
//! | `cadence_spm` | 60 / the median step duration, steps per minute |
//! | `step_regularity`, `stride_regularity` | the vertical acceleration's unbiased normalised autocorrelation at the step period and at the stride (its largest peak within ±25 % of twice the step period) — Moe-Nilssen & Helbostad 2004 |
//! | `step_symmetry` | step / stride regularity |
//! | `harmonic_ratio_vert` | per stride (two consecutive steps), Σ amplitudes of the even harmonics / Σ of the odd ones over the first 20 harmonics of the vertical acceleration (at most 1000); the median over strides (Menz et al. 2003) |
//! | `rec_vert_rms`, `rec_horiz_rms`, `rec_gyr_rms` | over the recording's steps |
//! | `rec_vert_displacement_m` | the median `vert_displacement_m` |
//!
//! Walking speed is not among them: from one trunk unit it needs the leg length (the
//! inverted pendulum `2 √(2 l h − h²)` per step), which is what the height task estimates;
//! `vert_displacement_m` and the step time are its inputs and go to the forest as they are.

use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;

use crate::error::{Error, Result};
use crate::preprocess::Recording;

/// The per-step names, in column order.
pub const STEP_NAMES: [&str; 12] = [
    "vert_std",
    "vert_min",
    "vert_max",
    "vert_range",
    "horiz_mean",
    "horiz_std",
    "horiz_max",
    "gyr_mag_mean",
    "gyr_mag_std",
    "gyr_mag_max",
    "step_time_rel",
    "vert_displacement_m",
];

/// The recording-level names, in column order (after [`STEP_NAMES`]).
pub const RECORDING_NAMES: [&str; 9] = [
    "cadence_spm",
    "step_regularity",
    "stride_regularity",
    "step_symmetry",
    "harmonic_ratio_vert",
    "rec_vert_rms",
    "rec_horiz_rms",
    "rec_gyr_rms",
    "rec_vert_displacement_m",
];

/// Number of gait features per step.
pub const GAIT_FEATURES: usize = STEP_NAMES.len() + RECORDING_NAMES.len();

/// The gait feature names, in column order.
pub fn gait_names() -> Vec<&'static str> {
    STEP_NAMES.iter().chain(&RECORDING_NAMES).copied().collect()
}

fn mean(s: &[f64]) -> f64 {
    s.iter().sum::<f64>() / s.len().max(1) as f64
}

fn sd(s: &[f64]) -> f64 {
    let m = mean(s);
    (s.iter().map(|v| (v - m).powi(2)).sum::<f64>() / s.len().max(1) as f64).sqrt()
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The unbiased autocorrelation of `d` (mean removed) at `lag`, over its value at 0.
fn autocorrelation(d: &[f64], lag: usize) -> f64 {
    let n = d.len();
    if lag >= n {
        return 0.0;
    }
    let var = d.iter().map(|x| x * x).sum::<f64>() / n as f64;
    if var <= 0.0 {
        return 0.0;
    }
    let c = d[..n - lag]
        .iter()
        .zip(&d[lag..])
        .map(|(a, b)| a * b)
        .sum::<f64>()
        / (n - lag) as f64;
    c / var
}

/// The range of the position from an acceleration sampled at `rate_hz`: integrated
/// twice, each integral's mean removed (the step is taken as periodic).
fn displacement_range(acc: &[f64], rate_hz: f64) -> f64 {
    let dt = 1.0 / rate_hz;
    let mut v = Vec::with_capacity(acc.len());
    let mut x = 0.0;
    for a in acc {
        x += a * dt;
        v.push(x);
    }
    let mv = mean(&v);
    let mut p = 0.0;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut pos = Vec::with_capacity(v.len());
    for w in &v {
        p += (w - mv) * dt;
        pos.push(p);
    }
    let mp = mean(&pos);
    for q in pos {
        lo = lo.min(q - mp);
        hi = hi.max(q - mp);
    }
    if hi >= lo {
        hi - lo
    } else {
        0.0
    }
}

/// The signals the features are taken from: the vertical acceleration without gravity,
/// the horizontal acceleration's magnitude (both in the frame of the mean acceleration's
/// direction, so a sensor's mounting does not matter), and the angular speed.
fn gravity_aligned(rec: &Recording) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = rec.samples();
    let g = rec.vertical_mps2.iter().map(|&x| f64::from(x)).sum::<f64>() / n.max(1) as f64;
    // The up direction, as the preprocessing found it (mean acceleration direction).
    let mut up = [0.0f64; 3];
    for a in rec.acc_mps2.chunks_exact(3) {
        for k in 0..3 {
            up[k] += f64::from(a[k]);
        }
    }
    let norm = (up[0] * up[0] + up[1] * up[1] + up[2] * up[2]).sqrt();
    let up = if norm > 0.0 {
        up.map(|c| c / norm)
    } else {
        [1.0, 0.0, 0.0]
    };
    let vert: Vec<f64> = rec
        .vertical_mps2
        .iter()
        .map(|&x| f64::from(x) - g)
        .collect();
    let horiz: Vec<f64> = rec
        .acc_mps2
        .chunks_exact(3)
        .map(|a| {
            let a = [f64::from(a[0]), f64::from(a[1]), f64::from(a[2])];
            let p = a[0] * up[0] + a[1] * up[1] + a[2] * up[2];
            let h = [a[0] - p * up[0], a[1] - p * up[1], a[2] - p * up[2]];
            (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt()
        })
        .collect();
    let gyr: Vec<f64> = rec
        .gyr_radps
        .chunks_exact(3)
        .map(|w| {
            let w = [f64::from(w[0]), f64::from(w[1]), f64::from(w[2])];
            (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()
        })
        .collect();
    (vert, horiz, gyr)
}

/// Per stride (two consecutive steps), the harmonic ratio of the vertical acceleration:
/// the even harmonics' amplitude over the odd ones' (the first 20), at most 1000.
fn harmonic_ratios(steps: &[(usize, usize)], vert: &[f64]) -> Vec<f64> {
    let mut planner = FftPlanner::<f64>::new();
    let mut ratios = Vec::new();
    for pair in steps.windows(2).filter(|p| p[0].1 == p[1].0) {
        let (a, b) = (pair[0].0, pair[1].1);
        let len = b - a;
        let fft = planner.plan_fft_forward(len);
        let mut buf: Vec<Complex64> = vert[a..b].iter().map(|&x| Complex64::new(x, 0.0)).collect();
        fft.process(&mut buf);
        let (mut even, mut odd) = (0.0, 0.0);
        for (k, c) in buf.iter().enumerate().take(21.min(len / 2 + 1)).skip(1) {
            if k % 2 == 0 {
                even += c.norm();
            } else {
                odd += c.norm();
            }
        }
        // A perfectly even stride has no odd harmonics: the ratio is capped at 1000.
        if even + odd > 0.0 {
            ratios.push(even / odd.max(1e-3 * even));
        }
    }
    ratios
}

/// The gait features of each step, `steps × GAIT_FEATURES` row-major (see the
/// [module docs](self)); `step_period_s` is the segmentation's step period. Every step
/// must be `[start, end)` with `start + 2 ≤ end ≤` the recording's samples.
pub fn gait_features(
    rec: &Recording,
    steps: &[(usize, usize)],
    step_period_s: f64,
) -> Result<Vec<f64>> {
    let n = rec.samples();
    if let Some((k, &(a, b))) = steps
        .iter()
        .enumerate()
        .find(|(_, &(a, b))| a + 2 > b || b > n)
    {
        return Err(Error::Training(format!(
            "step {k} is [{a}, {b}): a step needs at least 2 samples and to end by sample {n}"
        )));
    }
    if steps.is_empty() {
        return Ok(Vec::new());
    }
    let fs = rec.rate_hz;
    let (vert, horiz, gyr) = gravity_aligned(rec);
    let durations: Vec<f64> = steps.iter().map(|&(a, b)| (b - a) as f64 / fs).collect();
    let median_step = median(durations.clone()).max(1.0 / fs);

    let mut per_step = Vec::with_capacity(steps.len() * STEP_NAMES.len());
    let mut displacements = Vec::with_capacity(steps.len());
    for (&(a, b), &dur) in steps.iter().zip(&durations) {
        let v = &vert[a..b];
        let h = &horiz[a..b];
        let w = &gyr[a..b];
        let vmin = v.iter().copied().fold(f64::INFINITY, f64::min);
        let vmax = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let disp = displacement_range(v, fs);
        displacements.push(disp);
        per_step.extend([
            sd(v),
            vmin,
            vmax,
            vmax - vmin,
            mean(h),
            sd(h),
            h.iter().copied().fold(0.0, f64::max),
            mean(w),
            sd(w),
            w.iter().copied().fold(0.0, f64::max),
            dur / median_step,
            disp,
        ]);
    }

    // Recording level, over the span of the steps.
    let (first, last) = (steps[0].0, steps[steps.len() - 1].1);
    let span = &vert[first..last];
    let m = mean(span);
    let d: Vec<f64> = span.iter().map(|x| x - m).collect();
    let lag = ((step_period_s * fs).round() as usize).max(1);
    let step_reg = autocorrelation(&d, lag);
    let (lo, hi) = (
        ((2.0 * lag as f64) * 0.75).round() as usize,
        ((2.0 * lag as f64) * 1.25).round() as usize,
    );
    let stride_reg = (lo..=hi)
        .map(|l| autocorrelation(&d, l))
        .fold(f64::NEG_INFINITY, f64::max)
        .max(-1.0);
    let symmetry = if stride_reg.abs() > 1e-9 {
        (step_reg / stride_reg).clamp(-5.0, 5.0)
    } else {
        0.0
    };
    let ratios = harmonic_ratios(steps, &vert);
    let rms = |x: &[f64]| -> f64 {
        let s: f64 = steps
            .iter()
            .map(|&(a, b)| x[a..b].iter().map(|v| v * v).sum::<f64>())
            .sum();
        let n: usize = steps.iter().map(|&(a, b)| b - a).sum();
        (s / n.max(1) as f64).sqrt()
    };
    let h_mean = mean(&horiz);
    let horiz_dyn: Vec<f64> = horiz.iter().map(|v| v - h_mean).collect();
    let recording = [
        60.0 / median_step,
        step_reg,
        stride_reg,
        symmetry,
        median(ratios),
        rms(&vert),
        rms(&horiz_dyn),
        rms(&gyr),
        median(displacements),
    ];
    let mut out = Vec::with_capacity(steps.len() * GAIT_FEATURES);
    for row in per_step.chunks_exact(STEP_NAMES.len()) {
        out.extend_from_slice(row);
        out.extend_from_slice(&recording);
    }
    if let Some(i) = out.iter().position(|v| !v.is_finite()) {
        return Err(Error::Training(format!(
            "gait feature {} of step {} is not finite",
            gait_names()[i % GAIT_FEATURES],
            i / GAIT_FEATURES
        )));
    }
    Ok(out)
}
