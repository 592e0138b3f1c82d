//! The simple baseline the issue asks to compare against: peaks of the smoothed vertical
//! acceleration, feet alternating from the left.
//!
//! The vertical is estimated as in [`crate::trunk`]; the signal is smoothed (Gaussian,
//! σ = 0.05 s); an initial contact is a maximum within ±0.3 s at least half the
//! recording's standard deviation above zero. Feet simply alternate within a bout (a run
//! of contacts less than 1.5 s apart), each bout starting with the left. No cue decides
//! left from right: that is what the baseline measures against.

use crate::error::Result;
use crate::filters::gaussian;
use crate::states::{states_from_steps, stationary_frames, Contacts, Foot, Step, StepFill};
use crate::trunk::{body_signals, TrunkImu};

/// Runs the baseline.
pub fn detect_peaks(imu: &TrunkImu<'_>) -> Result<Contacts> {
    let fs = imu.rate_hz();
    let n = imu.samples();
    let body = body_signals(imu, [0.0, 0.0, 1.0], 2.0);
    let v = gaussian(&body.vertical_mps2, 0.05 * fs);
    let sd = (v.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt();
    let h = imu.samples_in(0.3);
    let max_gap = imu.samples_in(1.5);
    let ics: Vec<usize> = (1..n - 1)
        .filter(|&i| {
            v[i] >= 0.5 * sd && {
                let (lo, hi) = (i.saturating_sub(h), (i + h + 1).min(n));
                v[lo..hi].iter().all(|&x| x <= v[i])
            }
        })
        .collect();
    let mut steps = Vec::with_capacity(ics.len());
    let mut foot = Foot::Left;
    for (k, &i) in ics.iter().enumerate() {
        if k > 0 && i - ics[k - 1] > max_gap {
            foot = Foot::Left;
        }
        let end = match ics.get(k + 1) {
            Some(&next) if next - i <= max_gap => next,
            _ => i,
        };
        steps.push(Step {
            ic: i,
            foot,
            end,
            score: v[i],
            fc: None,
        });
        foot = foot.other();
    }
    let norm: Vec<f64> = imu
        .acc_mps2()
        .chunks_exact(3)
        .map(|a| ((a[0] as f64).powi(2) + (a[1] as f64).powi(2) + (a[2] as f64).powi(2)).sqrt())
        .collect();
    let still = stationary_frames(&norm, fs, 1.0, 0.2);
    Ok(states_from_steps(
        fs,
        n,
        steps,
        still,
        StepFill::DoubleSupport(0.2),
    ))
}
