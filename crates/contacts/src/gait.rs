//! The step detector beside the dissertation's method: initial contacts from the
//! heel-strike transient of the trunk, left/right from the trunk's sway, each step
//! voted on by its neighbours.
//!
//! # Initial contacts
//!
//! At heel strike the trunk's downward motion is stopped and its forward motion braked:
//! the vertical acceleration rises steeply and the forward acceleration falls steeply.
//! Both slopes are taken after Gaussian smoothing (σ = `smooth_sigma_s`), each divided by
//! its local RMS (over `norm_back_s` before and `norm_ahead_s` after the sample, so the
//! score is unit-free and adapts to walking speed), and added:
//!
//! ```text
//! score = v′ / max(rms(v′), floor) − f′ / max(rms(f′), floor)    v = vertical, f = forward
//! ```
//!
//! An initial contact is a sample where the score is at least `peak_threshold` and the
//! largest within ±`min_step_s`.
//!
//! # Left or right
//!
//! During the stance of the left foot the body's centre of mass, carried over the foot,
//! is pushed back towards the midline — a rightward acceleration — and the pelvis rolls
//! about the forward axis. Per step (from its contact to the next, at most 1 s), the cue
//!
//! ```text
//! cue = − mean(left acceleration) / rms + roll_weight · mean(roll rate) / rms
//! ```
//!
//! (both high-passed by removing a ±`sway_window_s` mean) is positive for a left step.
//! One step's cue is weak; steps alternate, so each step's foot is the sign of the
//! alternating sum of the cues of its neighbours (`vote_back` before, `vote_ahead`
//! after) in the same bout. A bout is a run of contacts less than `max_step_s` apart.
//!
//! # What was tuned, and on what
//!
//! The smoothing σ (0.07 s), the threshold (0.5), the two cues and their sign were chosen
//! on the shared Voisard subjects 1–10 and Mobilise-D HA_001 / MS_001 — the only data
//! here; see the crate's evaluation docs for the figures and for what was not tuned.

use crate::error::Result;
use crate::filters::{derivative, gaussian, window_mean, window_rms};
use crate::states::{states_from_steps, stationary_frames, Contacts, Foot, Step, StepFill};
use crate::trunk::{body_signals, BodySignals, TrunkImu};

/// Parameters of the step detector; the defaults are the tuned values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitParams {
    /// Sensor-frame axis pointing roughly forward (`[0, 0, 1]`, the Mobilise-D
    /// convention; `[0, 0, −1]` for an Xsens MTw flat on the lower back).
    pub forward_axis: [f32; 3],
    /// Low-pass window that estimates the vertical, s (2).
    pub gravity_window_s: f64,
    /// Gaussian smoothing of the accelerations before the slopes, s (0.07).
    pub smooth_sigma_s: f64,
    /// Local RMS normalisation: seconds before the sample (3).
    pub norm_back_s: f64,
    /// Local RMS normalisation: seconds after the sample (0.5).
    pub norm_ahead_s: f64,
    /// Score threshold of an initial contact (0.5).
    pub peak_threshold: f64,
    /// Floor of the local RMS of the slopes, m/s³ (2): below it the trunk is too still
    /// for a step (standing), so noise is not normalised up into contacts.
    pub min_rms_mps3: f64,
    /// Shortest step, s: a contact is the largest score within ± this (0.3).
    pub min_step_s: f64,
    /// Longest step, s: contacts further apart start a new bout (1.5).
    pub max_step_s: f64,
    /// High-pass of the sway cues: a ± this mean is removed, s (0.55).
    pub sway_window_s: f64,
    /// Weight of the roll rate against the lateral acceleration in the cue (1).
    pub roll_weight: f64,
    /// Steps before each step that vote on its foot (6).
    pub vote_back: usize,
    /// Steps after each step that vote on its foot (2).
    pub vote_ahead: usize,
    /// Share of a step both feet are on the ground after the strike (0.2).
    pub double_support: f64,
    /// Standing still: the acceleration magnitude's standard deviation over `still_window_s`
    /// below this, m/s² (0.2).
    pub still_threshold_mps2: f64,
    /// Window of the standing-still test, s (1).
    pub still_window_s: f64,
}

impl Default for GaitParams {
    fn default() -> Self {
        Self {
            forward_axis: [0.0, 0.0, 1.0],
            gravity_window_s: 2.0,
            smooth_sigma_s: 0.07,
            norm_back_s: 3.0,
            norm_ahead_s: 0.5,
            peak_threshold: 0.5,
            min_rms_mps3: 2.0,
            min_step_s: 0.3,
            max_step_s: 1.5,
            sway_window_s: 0.55,
            roll_weight: 1.0,
            vote_back: 6,
            vote_ahead: 2,
            double_support: 0.2,
            still_threshold_mps2: 0.2,
            still_window_s: 1.0,
        }
    }
}

impl GaitParams {
    /// Checks every parameter.
    pub fn check(&self) -> Result<ValidGaitParams> {
        let bad = crate::check::out_of_range;
        crate::check::forward_axis(self.forward_axis)?;
        crate::check::positive(&[
            ("gravity_window_s", self.gravity_window_s),
            ("smooth_sigma_s", self.smooth_sigma_s),
            ("norm_back_s", self.norm_back_s),
            ("min_step_s", self.min_step_s),
            ("max_step_s", self.max_step_s),
            ("sway_window_s", self.sway_window_s),
            ("still_window_s", self.still_window_s),
            ("still_threshold_mps2", self.still_threshold_mps2),
            ("min_rms_mps3", self.min_rms_mps3),
        ])?;
        if !(self.norm_ahead_s.is_finite() && (0.0..=60.0).contains(&self.norm_ahead_s)) {
            return bad("norm_ahead_s", self.norm_ahead_s, "0 to 60 s");
        }
        if self.max_step_s <= self.min_step_s {
            return bad("max_step_s", self.max_step_s, "longer than min_step_s");
        }
        if !self.peak_threshold.is_finite() {
            return bad("peak_threshold", self.peak_threshold, "a finite score");
        }
        if !(self.roll_weight.is_finite() && self.roll_weight >= 0.0) {
            return bad("roll_weight", self.roll_weight, "a finite weight ≥ 0");
        }
        if !(0.0..1.0).contains(&self.double_support) {
            return bad(
                "double_support",
                self.double_support,
                "a share from 0 to below 1",
            );
        }
        Ok(ValidGaitParams(*self))
    }

    /// How far ahead of a frame the detector looks, s: the frame's state is final once
    /// this much later input has arrived (the streaming form's latency). One longest step
    /// and the analysis windows: the vertical's low-pass, the smoothing, the normalisation,
    /// the peak test, and the steps ahead that vote.
    pub fn lookahead_s(&self) -> f64 {
        let score = self.gravity_window_s / 2.0
            + 4.0 * self.smooth_sigma_s
            + self.norm_ahead_s
            + self.min_step_s;
        score + (self.vote_ahead as f64 + 1.0) * self.max_step_s + self.sway_window_s + 0.1
    }

    /// How far back a frame's state depends on the input, s.
    pub fn lookback_s(&self) -> f64 {
        let score = self.gravity_window_s / 2.0
            + 4.0 * self.smooth_sigma_s
            + self.norm_back_s
            + self.min_step_s;
        score + (self.vote_back as f64 + 1.0) * self.max_step_s + self.sway_window_s + 0.1
    }
}

fewimu_signal::valid_params!(
    #[derive(Debug, Clone, Copy, PartialEq)]
    ValidGaitParams(GaitParams)
);

/// The detector's intermediate signals, for plotting and inspection.
#[derive(Debug, Clone, Default)]
pub struct GaitTrace {
    /// The body-frame signals.
    pub body: BodySignals,
    /// The initial-contact score per sample.
    pub score: Vec<f64>,
    /// Each step's left/right cue (positive = left), in step order.
    pub cues: Vec<f64>,
}

/// Detects steps and contact states.
pub fn detect(imu: &TrunkImu<'_>, params: &GaitParams) -> Result<Contacts> {
    detect_traced(imu, params).map(|(c, _)| c)
}

/// [`detect`], also returning the intermediate signals.
pub fn detect_traced(imu: &TrunkImu<'_>, p: &GaitParams) -> Result<(Contacts, GaitTrace)> {
    let p = &p.check()?;
    let n = imu.samples();
    let body = body_signals(imu, p.forward_axis, p.gravity_window_s);
    let sigma = p.smooth_sigma_s * imu.rate_hz();
    let per_s = |x: Vec<f64>| -> Vec<f64> { x.into_iter().map(|v| v * imu.rate_hz()).collect() };
    let dv = per_s(derivative(&gaussian(&body.vertical_mps2, sigma)));
    let df = per_s(derivative(&gaussian(&body.forward_mps2, sigma)));
    let (back, ahead) = (
        imu.samples_in(p.norm_back_s),
        (p.norm_ahead_s * imu.rate_hz()).round() as usize,
    );
    let rv = window_rms(&dv, back, ahead);
    let rf = window_rms(&df, back, ahead);
    let score: Vec<f64> = (0..n)
        .map(|i| dv[i] / rv[i].max(p.min_rms_mps3) - df[i] / rf[i].max(p.min_rms_mps3))
        .collect();
    let h = imu.samples_in(p.min_step_s);
    let ics: Vec<usize> = (1..n.saturating_sub(1))
        .filter(|&i| {
            score[i] >= p.peak_threshold && {
                let lo = i.saturating_sub(h);
                let hi = (i + h + 1).min(n);
                score[lo..hi].iter().all(|&s| s <= score[i])
            }
        })
        .collect();

    // Left/right cues per step.
    let sway = imu.samples_in(p.sway_window_s);
    let hp = |x: &[f64]| -> Vec<f64> {
        let m = window_mean(x, sway, sway);
        x.iter().zip(&m).map(|(a, b)| a - b).collect()
    };
    let lat = hp(&body.left_mps2);
    let roll = hp(&body.roll_radps);
    let rl = window_rms(&lat, back, ahead);
    let rr = window_rms(&roll, back, ahead);
    let max_gap = (p.max_step_s * imu.rate_hz()).round() as usize;
    let one_s = imu.samples_in(1.0);
    let half_s = imu.samples_in(0.5);
    let cues: Vec<f64> = ics
        .iter()
        .enumerate()
        .map(|(k, &i)| {
            let next = ics.get(k + 1).copied().unwrap_or(i + half_s);
            let end = next.min(i + one_s).min(n).max(i + 1);
            let m = (end - i) as f64;
            let l: f64 = lat[i..end].iter().sum::<f64>() / m;
            let r: f64 = roll[i..end].iter().sum::<f64>() / m;
            -l / (rl[i] + 1e-9) + p.roll_weight * r / (rr[i] + 1e-9)
        })
        .collect();
    let mut steps = Vec::with_capacity(ics.len());
    for (k, &i) in ics.iter().enumerate() {
        let mut vote = cues[k];
        // Walk outwards, stopping at a bout break.
        let mut sign = 1.0;
        for m in (k.saturating_sub(p.vote_back)..k).rev() {
            if ics[m + 1] - ics[m] > max_gap {
                break;
            }
            sign = -sign;
            vote += sign * cues[m];
        }
        sign = 1.0;
        for m in k + 1..(k + 1 + p.vote_ahead).min(ics.len()) {
            if ics[m] - ics[m - 1] > max_gap {
                break;
            }
            sign = -sign;
            vote += sign * cues[m];
        }
        let end = match ics.get(k + 1) {
            Some(&next) if next - i <= max_gap => next,
            _ => i,
        };
        steps.push(Step {
            ic: i,
            foot: if vote > 0.0 { Foot::Left } else { Foot::Right },
            end,
            score: score[i],
            fc: None,
        });
    }
    let norm: Vec<f64> = imu
        .acc_mps2()
        .chunks_exact(3)
        .map(|a| ((a[0] as f64).powi(2) + (a[1] as f64).powi(2) + (a[2] as f64).powi(2)).sqrt())
        .collect();
    let still = stationary_frames(
        &norm,
        imu.rate_hz(),
        p.still_window_s,
        p.still_threshold_mps2,
    );
    let contacts = states_from_steps(
        imu.rate_hz(),
        n,
        steps,
        still,
        StepFill::DoubleSupport(p.double_support),
    );
    Ok((contacts, GaitTrace { body, score, cues }))
}
