//! Pre-processing (§4.2.5): a centred moving average on every axis, and the vertical
//! acceleration the steps are cut on.
//!
//! The dissertation smooths over 9 samples at 128 Hz (70 ms). The window is scaled with
//! the rate and kept odd: `round(9 · rate / 128)`, rounded up to odd, at least 1 — 7 at
//! 100 Hz, 9 at 128 Hz, 3 at 40 Hz.
//!
//! The dissertation's sensor is worn with one axis vertical. A lower-back sensor is often
//! tilted (the Voisard unit splits gravity between X and Z), so the vertical used for the
//! segmentation is the projection on the mean direction of the acceleration over the
//! recording; the six axes themselves are kept in the sensor's frame, as the features of
//! Table 4.4 are.

use crate::error::{Error, Result};
use fewimu_signal::moving_average_channels;

/// The moving-average window at `rate_hz` (see the [module docs](self)).
pub fn smoothing_window(rate_hz: f64) -> usize {
    let w = (9.0 * rate_hz / 128.0).round().max(1.0) as usize;
    if w % 2 == 0 {
        w + 1
    } else {
        w
    }
}

/// A smoothed six-axis recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// Sampling rate, Hz.
    pub rate_hz: f64,
    /// Smoothed acceleration, interleaved x, y, z, m/s².
    pub acc_mps2: Vec<f32>,
    /// Smoothed angular velocity, interleaved x, y, z, rad/s.
    pub gyr_radps: Vec<f32>,
    /// Vertical acceleration (on the mean gravity direction), m/s², gravity included.
    pub vertical_mps2: Vec<f32>,
}

impl Recording {
    /// Checks and smooths a recording (interleaved x, y, z; acceleration in m/s²,
    /// angular velocity in rad/s).
    pub fn new(rate_hz: f64, acc_xyz_mps2: &[f32], gyr_xyz_radps: &[f32]) -> Result<Self> {
        if !(rate_hz.is_finite() && (10.0..=2000.0).contains(&rate_hz)) {
            return Err(Error::OutOfRange {
                name: "rate_hz",
                value: rate_hz,
                expected: "10 to 2000 Hz",
            });
        }
        for (channel, v) in [("acceleration", acc_xyz_mps2), ("gyroscope", gyr_xyz_radps)] {
            if v.len() % 3 != 0 {
                return Err(Error::NotXyz {
                    channel,
                    values: v.len(),
                });
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(Error::NotFinite {
                    channel,
                    sample: i / 3,
                    axis: i % 3,
                    value: v[i],
                });
            }
        }
        if acc_xyz_mps2.len() != gyr_xyz_radps.len() {
            return Err(Error::LengthMismatch {
                acc: acc_xyz_mps2.len() / 3,
                gyr: gyr_xyz_radps.len() / 3,
            });
        }
        let w = smoothing_window(rate_hz);
        let acc = moving_average_channels(acc_xyz_mps2, 3, w)?;
        let gyr = moving_average_channels(gyr_xyz_radps, 3, w)?;
        let n = acc.len() / 3;
        let mut g = [0.0f64; 3];
        for a in acc.chunks_exact(3) {
            for k in 0..3 {
                g[k] += f64::from(a[k]);
            }
        }
        let norm = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        let up = if norm > 0.0 {
            g.map(|c| c / norm)
        } else {
            [1.0, 0.0, 0.0]
        };
        let vertical = acc
            .chunks_exact(3)
            .map(|a| {
                (f64::from(a[0]) * up[0] + f64::from(a[1]) * up[1] + f64::from(a[2]) * up[2]) as f32
            })
            .collect();
        debug_assert_eq!(n * 3, gyr.len());
        Ok(Self {
            rate_hz,
            acc_mps2: acc,
            gyr_radps: gyr,
            vertical_mps2: vertical,
        })
    }

    /// Number of samples.
    pub fn samples(&self) -> usize {
        self.vertical_mps2.len()
    }
}
