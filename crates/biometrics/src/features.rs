//! The 56 per-step features of Table 4.4: the step's length (frames) and duration (s),
//! then for each of the six axes (acc x, y, z, gyro x, y, z) nine statistics of the
//! step's samples `x_1 … x_N`:
//!
//! | feature | definition |
//! |---|---|
//! | mean | Σ x / N |
//! | std | √(Σ (x − mean)² / N) (population) |
//! | min, max | |
//! | rms | √(Σ x² / N) |
//! | entropy | −Σ p log₂ p with p_i = (\|x_i\| / max \|x\|) / Σ_j (\|x_j\| / max \|x\|) (Table 4.4's normalisation, on magnitudes) |
//! | energy | Σ x² |
//! | energy_ratio | the step's energy / the whole recording's energy on that axis |
//! | max_fft_amplitude | max over k = 1 … ⌊N/2⌋ of 2 |X_k| / N (the amplitude of the strongest non-DC component) |
//!
//! Table 4.4 writes the entropy's p_i with the signed samples s_i; the angular velocity
//! and the horizontal accelerations change sign within a step, so magnitudes are used
//! (the max cancels: p is the share of Σ |x| each sample holds). The amplitude leaves out
//! the DC term, which would repeat the mean. The features are otherwise as listed there.
//! Acceleration-only and gyroscope-only sets keep the two step features and their three
//! axes: 29 each ([`FeatureSet`]).

use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;

use crate::error::{Error, Result};
use crate::preprocess::Recording;

/// The axes, in feature order.
pub const AXES: [&str; 6] = ["acc_x", "acc_y", "acc_z", "gyr_x", "gyr_y", "gyr_z"];
/// The statistics per axis, in feature order.
pub const STATISTICS: [&str; 9] = [
    "mean",
    "std",
    "min",
    "max",
    "rms",
    "entropy",
    "energy",
    "energy_ratio",
    "max_fft_amplitude",
];
/// Number of features.
pub const FEATURES: usize = 2 + AXES.len() * STATISTICS.len();

/// The 56 feature names, in column order: `step_length_frames`, `step_duration_s`, then
/// `<axis>_<statistic>` axis by axis.
pub static FEATURE_NAMES: std::sync::LazyLock<Vec<String>> = std::sync::LazyLock::new(|| {
    let mut v = vec![
        "step_length_frames".to_owned(),
        "step_duration_s".to_owned(),
    ];
    for a in AXES {
        for s in STATISTICS {
            v.push(format!("{a}_{s}"));
        }
    }
    v
});

/// Columns of a full row: the 56, then the [`crate::gait`] features.
pub const ROW_WIDTH: usize = FEATURES + crate::gait::GAIT_FEATURES;

/// The name of column `c` of a full row (the 56, then the gait features).
pub fn column_name(c: usize) -> String {
    if c < FEATURES {
        FEATURE_NAMES[c].clone()
    } else {
        crate::gait::gait_names()
            .get(c - FEATURES)
            .map_or_else(|| format!("column_{c}"), |n| (*n).to_owned())
    }
}

/// Which features a model uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeatureSet {
    /// All 56.
    All,
    /// The two step features and the acceleration's 27: 29.
    Acceleration,
    /// The two step features and the angular velocity's 27: 29.
    Gyroscope,
    /// The gait features only ([`crate::gait`]): gravity-aligned per step, step time
    /// relative to the recording's, recording-level measures.
    Gait,
    /// The gait features' per-step part only (no recording-level measures).
    GaitStep,
    /// The 56 and the gait features.
    AllGait,
}

impl FeatureSet {
    /// Whether the set needs the gait columns (rows of [`ROW_WIDTH`]).
    pub fn uses_gait(self) -> bool {
        matches!(
            self,
            FeatureSet::Gait | FeatureSet::GaitStep | FeatureSet::AllGait
        )
    }

    /// Column indices of the set into a full row (the 56, then the gait features).
    pub fn columns(self) -> Vec<usize> {
        let per = STATISTICS.len();
        let axes = match self {
            FeatureSet::All | FeatureSet::AllGait => 0..6,
            FeatureSet::Acceleration => 0..3,
            FeatureSet::Gyroscope => 3..6,
            FeatureSet::Gait => return (FEATURES..ROW_WIDTH).collect(),
            FeatureSet::GaitStep => {
                return (FEATURES..FEATURES + crate::gait::STEP_NAMES.len()).collect()
            }
        };
        let mut c = vec![0, 1];
        for a in axes {
            c.extend(2 + a * per..2 + (a + 1) * per);
        }
        if self == FeatureSet::AllGait {
            c.extend(FEATURES..ROW_WIDTH);
        }
        c
    }
}

/// The features of each step, `steps × 56` row-major. Every step must be `[start, end)`
/// with `start + 2 ≤ end ≤` the recording's samples.
pub fn step_features(rec: &Recording, steps: &[(usize, usize)]) -> Result<Vec<f64>> {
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
    let axis = |k: usize| -> Vec<f64> {
        let (src, c) = if k < 3 {
            (&rec.acc_mps2, k)
        } else {
            (&rec.gyr_radps, k - 3)
        };
        (0..n).map(|i| f64::from(src[3 * i + c])).collect()
    };
    let axes: Vec<Vec<f64>> = (0..6).map(axis).collect();
    let total: Vec<f64> = axes.iter().map(|x| x.iter().map(|v| v * v).sum()).collect();
    let mut planner = FftPlanner::<f64>::new();
    let mut out = Vec::with_capacity(steps.len() * FEATURES);
    for &(a, b) in steps {
        let len = b - a;
        out.push(len as f64);
        out.push(len as f64 / rec.rate_hz);
        let fft = planner.plan_fft_forward(len.max(1));
        for (k, x) in axes.iter().enumerate() {
            let s = &x[a..b];
            let m = len as f64;
            let mean = s.iter().sum::<f64>() / m;
            let var = s.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / m;
            let min = s.iter().copied().fold(f64::INFINITY, f64::min);
            let max = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let energy: f64 = s.iter().map(|v| v * v).sum();
            let magnitude: f64 = s.iter().map(|v| v.abs()).sum();
            let entropy = if magnitude > 0.0 {
                -s.iter()
                    .map(|v| v.abs() / magnitude)
                    .filter(|&p| p > 0.0)
                    .map(|p| p * p.log2())
                    .sum::<f64>()
            } else {
                0.0
            };
            let mut buf: Vec<Complex64> = s.iter().map(|&v| Complex64::new(v, 0.0)).collect();
            fft.process(&mut buf);
            let amp = (1..=len / 2)
                .map(|i| 2.0 * buf[i].norm() / m)
                .fold(0.0, f64::max);
            out.extend([
                mean,
                var.sqrt(),
                min,
                max,
                (energy / m).sqrt(),
                entropy,
                energy,
                if total[k] > 0.0 {
                    energy / total[k]
                } else {
                    0.0
                },
                amp,
            ]);
        }
    }
    Ok(out)
}
