//! The dissertation's method (§3.3): cycles from the clusters of the reassigned
//! spectrogram, left/right from the angular velocity about the vertical.
//!
//! 1. Pre-processing (Eq. 3.1–3.2): resample to 25 Hz (anti-aliased), moving average
//!    over 5 samples, `â = ‖a‖ − g` — `fewimu_signal::preprocess_acc`.
//! 2. The reassigned spectrogram of `â` ([`crate::reassign`]; 25-sample window, hop 1,
//!    FFT 512), points within `floor_db` of the strongest.
//! 3. Clusters of frequencies (§3.3.3): the points in the gait band (`band_hz`), in time
//!    order, are cut wherever two consecutive points lie more than `merge_gap_s`
//!    (50 ms) apart — so clusters closer than that are one; a cluster needs
//!    `min_points` (100). Its dominant frequency `f` is that of its most intense point,
//!    its period `T = 1/f`.
//! 4. Cycles: the dissertation gives the period, not the phase. Here the first cycle of a
//!    cluster starts at the largest `â` within the cluster's first period, and each next
//!    one at the largest `â` within ±T/4 of the previous start + T, until the cluster ends
//!    (this reading is the crate's; the dissertation's figures show cycles aligned on
//!    the peaks of `â`).
//! 5. Left/right (Eq. 3.6–3.7): the sign of the mean angular velocity about the vertical
//!    over the cycle; positive = left. The dissertation takes the sensor's x axis as the
//!    vertical; real sensors are tilted, so the vertical is estimated by a low-pass of the
//!    acceleration ([`crate::trunk`]). The sign convention (positive = left) is the one
//!    that holds for most of the shared Voisard subjects; it is a property of gait, and
//!    it flips for some people — the reason the [`crate::gait`] detector uses other cues.
//! 6. States: within a cycle, its foot is on the ground and the other in the air (Fig.
//!    3.5's black and white); frames outside every cycle are unreliable, frames standing
//!    still have both feet down.
//!
//! Batch only: the clusters are found over the whole recording.

use crate::error::Result;
use crate::reassign::{ReassignParams, Reassigned};
use crate::states::{states_from_steps, stationary_frames, Contacts, Foot, Step, StepFill};
use crate::trunk::{body_signals, TrunkImu};
use fewimu_signal::{preprocess_acc, PreprocessParams};

/// Parameters of the dissertation's method (defaults: the dissertation's values where it
/// gives them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DissertationParams {
    /// Analysis rate after resampling, Hz (25).
    pub analysis_rate_hz: f64,
    /// Moving-average window, analysis samples (5).
    pub smooth_window: usize,
    /// Reassignment window, analysis samples (25).
    pub window: usize,
    /// Reassignment hop, analysis samples (1).
    pub hop: usize,
    /// FFT length (512).
    pub fft_len: usize,
    /// Intensity floor, dB below the strongest cell (−20; the dissertation gives no value).
    pub floor_db: f32,
    /// Frequencies a step can have, Hz (0.6 to 3.0).
    pub band_hz: (f32, f32),
    /// Points closer than this in time belong to one cluster, s (0.05).
    pub merge_gap_s: f32,
    /// Points a cluster needs (100).
    pub min_points: usize,
    /// Sensor-frame forward axis (only used to set up the body frame).
    pub forward_axis: [f32; 3],
    /// Low-pass window that estimates the vertical, s (2).
    pub gravity_window_s: f64,
    /// Standing still: see [`crate::GaitParams::still_threshold_mps2`] (0.2 m/s²).
    pub still_threshold_mps2: f64,
    /// Window of the standing-still test, s (1).
    pub still_window_s: f64,
}

impl Default for DissertationParams {
    fn default() -> Self {
        Self {
            analysis_rate_hz: 25.0,
            smooth_window: 5,
            window: 25,
            hop: 1,
            fft_len: 512,
            floor_db: -20.0,
            band_hz: (0.6, 3.0),
            merge_gap_s: 0.05,
            min_points: 100,
            forward_axis: [0.0, 0.0, 1.0],
            gravity_window_s: 2.0,
            still_threshold_mps2: 0.2,
            still_window_s: 1.0,
        }
    }
}

/// One cluster of reassigned points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cluster {
    /// First and last reassigned time, s.
    pub start_s: f32,
    /// Last reassigned time, s.
    pub end_s: f32,
    /// Number of points.
    pub points: usize,
    /// Frequency of the most intense point, Hz.
    pub dominant_hz: f32,
}

/// The method's intermediate results, for plotting (Fig. 3.3) and inspection.
#[derive(Debug, Clone, Default)]
pub struct DissertationTrace {
    /// The pre-processed signal `â` at the analysis rate.
    pub preprocessed: Vec<f32>,
    /// The reassigned points.
    pub points: Reassigned,
    /// The clusters kept.
    pub clusters: Vec<Cluster>,
}

/// Runs the method.
pub fn detect(imu: &TrunkImu<'_>, p: &DissertationParams) -> Result<Contacts> {
    detect_traced(imu, p).map(|(c, _)| c)
}

/// [`detect`], also returning the intermediate results.
pub fn detect_traced(
    imu: &TrunkImu<'_>,
    p: &DissertationParams,
) -> Result<(Contacts, DissertationTrace)> {
    let pre = PreprocessParams {
        rate_out_hz: p.analysis_rate_hz,
        window: p.smooth_window,
        ..PreprocessParams::new(imu.rate_hz())
    };
    let a_hat = preprocess_acc(imu.acc_mps2(), pre)?;
    let reassigner = ReassignParams {
        window: p.window,
        hop: p.hop,
        fft_len: p.fft_len,
        floor_db: p.floor_db,
        ..ReassignParams::new(p.analysis_rate_hz)
    }
    .check()?;
    let points = reassigner.process(&a_hat)?;
    let clusters = clusters(&points, p);

    let body = body_signals(imu, p.forward_axis, p.gravity_window_s);
    let fs_in = imu.rate_hz();
    let n = imu.samples();
    let to_in = |t_s: f64| ((t_s * fs_in).round() as usize).min(n.saturating_sub(1));
    let fa = p.analysis_rate_hz;
    let argmax = |lo_s: f64, hi_s: f64| -> Option<f64> {
        let lo = (lo_s * fa).ceil().max(0.0) as usize;
        let hi = ((hi_s * fa).floor() as usize).min(a_hat.len().saturating_sub(1));
        (lo <= hi).then(|| {
            let k = (lo..=hi)
                .max_by(|&a, &b| a_hat[a].total_cmp(&a_hat[b]))
                .unwrap_or(lo);
            k as f64 / fa
        })
    };
    let mut steps = Vec::new();
    for c in &clusters {
        let period = 1.0 / f64::from(c.dominant_hz);
        let (t0, t1) = (f64::from(c.start_s), f64::from(c.end_s));
        let mut start = argmax(t0, t0 + period);
        while let Some(s) = start {
            if s + period > t1 + 1e-9 {
                break;
            }
            let (a, b) = (to_in(s), to_in(s + period));
            let yaw = body.yaw_radps[a..b.max(a + 1)].iter().sum::<f64>();
            steps.push(Step {
                ic: a,
                foot: if yaw > 0.0 { Foot::Left } else { Foot::Right },
                end: b,
                score: f64::from(c.dominant_hz),
                fc: None,
            });
            let next = s + period;
            start = argmax(next - period / 4.0, next + period / 4.0).filter(|&t| t > s);
        }
    }
    let norm: Vec<f64> = imu
        .acc_mps2()
        .chunks_exact(3)
        .map(|a| ((a[0] as f64).powi(2) + (a[1] as f64).powi(2) + (a[2] as f64).powi(2)).sqrt())
        .collect();
    let still = stationary_frames(&norm, fs_in, p.still_window_s, p.still_threshold_mps2);
    let contacts = states_from_steps(fs_in, n, steps, still, StepFill::Binary);
    Ok((
        contacts,
        DissertationTrace {
            preprocessed: a_hat,
            points,
            clusters,
        },
    ))
}

/// Clusters of frequencies (step 3 of the [module docs](self)).
pub fn clusters(points: &Reassigned, p: &DissertationParams) -> Vec<Cluster> {
    let mut idx: Vec<usize> = (0..points.len())
        .filter(|&i| (p.band_hz.0..=p.band_hz.1).contains(&points.freqs_hz[i]))
        .collect();
    idx.sort_by(|&a, &b| points.times_s[a].total_cmp(&points.times_s[b]));
    let mut out = Vec::new();
    let mut run: Vec<usize> = Vec::new();
    let mut flush = |run: &mut Vec<usize>| {
        if run.len() >= p.min_points {
            let best = run
                .iter()
                .copied()
                .max_by(|&a, &b| points.intensities_db[a].total_cmp(&points.intensities_db[b]))
                .unwrap_or(run[0]);
            out.push(Cluster {
                start_s: points.times_s[run[0]],
                end_s: points.times_s[run[run.len() - 1]],
                points: run.len(),
                dominant_hz: points.freqs_hz[best],
            });
        }
        run.clear();
    };
    for &i in &idx {
        if let Some(&last) = run.last() {
            if points.times_s[i] - points.times_s[last] > p.merge_gap_s {
                flush(&mut run);
            }
        }
        run.push(i);
    }
    flush(&mut run);
    out
}
