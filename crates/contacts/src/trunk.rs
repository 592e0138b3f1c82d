//! The input: one lower-trunk IMU, checked once, and the body-frame signals every
//! detector works on.
//!
//! # The body frame
//!
//! The dissertation assumes the sensor's x axis is vertical. Real sensors are tilted
//! (the Voisard lower-back unit splits gravity between X and Z), so the vertical is
//! *estimated*: `up(t)` is the direction of the acceleration averaged over a centred
//! window of `gravity_window_s` (2 s) — a low-pass that follows slow posture changes
//! but not the steps. Then, per sample,
//!
//! * `vertical = (a − ā)·up` — the dynamic vertical acceleration (m/s²),
//! * `forward` = the mounting's forward axis with its vertical part removed,
//!   `left = up × forward` (right-handed), and the projections of `a − ā` on them,
//! * `yaw`, `roll` = the angular velocity about `up` and about `forward` (rad/s).
//!
//! The forward axis is a property of how the sensor is worn, given by the caller:
//! `+z` in the Mobilise-D convention (x up, y medio-lateral, z antero-posterior), `−z`
//! for an Xsens MTw strapped flat on the lower back (its z axis leaves the case's top
//! face, which faces backwards). Only its horizontal direction matters.

use crate::error::{Error, Result};

/// A checked lower-trunk recording: interleaved `x, y, z` acceleration (m/s², specific
/// force including gravity) and angular velocity (rad/s), both in the sensor frame.
#[derive(Debug, Clone, Copy)]
pub struct TrunkImu<'a> {
    rate_hz: f64,
    acc: &'a [f32],
    gyr: &'a [f32],
}

/// The lowest sampling rate accepted: the detectors need the heel-strike transient,
/// which a 20 Hz recording still shows.
pub const MIN_RATE_HZ: f64 = 20.0;
/// The highest sampling rate accepted.
pub const MAX_RATE_HZ: f64 = 2000.0;
/// The shortest recording accepted, seconds: a few steps.
pub const MIN_DURATION_S: f64 = 3.0;

impl<'a> TrunkImu<'a> {
    /// Checks a recording: the rate, the shapes, every value finite, a gyroscope that is
    /// there, and gravity in m/s². Errors name the channel and the sample.
    pub fn new(rate_hz: f64, acc_xyz_mps2: &'a [f32], gyr_xyz_radps: &'a [f32]) -> Result<Self> {
        crate::check::rate(rate_hz)?;
        for (channel, v) in [("acceleration", acc_xyz_mps2), ("gyroscope", gyr_xyz_radps)] {
            if v.len() % 3 != 0 {
                return Err(Error::NotXyz {
                    channel,
                    values: v.len(),
                });
            }
        }
        if gyr_xyz_radps.is_empty() {
            return Err(Error::MissingGyroscope("absent"));
        }
        let (na, ng) = (acc_xyz_mps2.len() / 3, gyr_xyz_radps.len() / 3);
        if na != ng {
            return Err(Error::LengthMismatch { acc: na, gyr: ng });
        }
        let needed = (MIN_DURATION_S * rate_hz).ceil() as usize;
        if na < needed {
            return Err(Error::RecordingTooShort {
                samples: na,
                rate_hz,
                seconds: na as f64 / rate_hz,
                needed_s: MIN_DURATION_S,
            });
        }
        for (channel, v) in [("acceleration", acc_xyz_mps2), ("gyroscope", gyr_xyz_radps)] {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(Error::NotFiniteChannel {
                    channel,
                    sample: i / 3,
                    axis: i % 3,
                    value: v[i],
                });
            }
        }
        crate::check::gyroscope_and_gravity(acc_xyz_mps2, gyr_xyz_radps, "zero throughout")?;
        Ok(Self {
            rate_hz,
            acc: acc_xyz_mps2,
            gyr: gyr_xyz_radps,
        })
    }

    /// Sampling rate, Hz.
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// Number of samples.
    pub fn samples(&self) -> usize {
        self.acc.len() / 3
    }

    /// Interleaved acceleration, m/s².
    pub fn acc_mps2(&self) -> &'a [f32] {
        self.acc
    }

    /// Interleaved angular velocity, rad/s.
    pub fn gyr_radps(&self) -> &'a [f32] {
        self.gyr
    }

    /// Samples in `seconds`, at least 1.
    pub fn samples_in(&self, seconds: f64) -> usize {
        ((seconds * self.rate_hz).round() as usize).max(1)
    }
}

/// The body-frame signals of a recording (see the [module docs](self)), one value per
/// sample.
#[derive(Debug, Clone, Default)]
pub struct BodySignals {
    /// Dynamic vertical acceleration, m/s² (up positive).
    pub vertical_mps2: Vec<f64>,
    /// Dynamic forward acceleration, m/s².
    pub forward_mps2: Vec<f64>,
    /// Dynamic leftward acceleration, m/s².
    pub left_mps2: Vec<f64>,
    /// Angular velocity about the vertical (up), rad/s.
    pub yaw_radps: Vec<f64>,
    /// Angular velocity about the forward axis, rad/s.
    pub roll_radps: Vec<f64>,
    /// Magnitude of the low-passed acceleration (gravity), m/s².
    pub gravity_mps2: Vec<f64>,
}

/// Splits a recording into body-frame signals. `forward_axis` is the sensor-frame axis
/// that points roughly forward; `gravity_window_s` the low-pass that estimates up.
pub fn body_signals(
    imu: &TrunkImu<'_>,
    forward_axis: [f32; 3],
    gravity_window_s: f64,
) -> BodySignals {
    let n = imu.samples();
    let half = imu.samples_in(gravity_window_s / 2.0);
    let acc: Vec<[f64; 3]> = imu
        .acc
        .chunks_exact(3)
        .map(|a| [a[0] as f64, a[1] as f64, a[2] as f64])
        .collect();
    let mean = centred_mean3(&acc, half);
    let f0 = forward_axis.map(f64::from);
    let mut out = BodySignals {
        vertical_mps2: Vec::with_capacity(n),
        forward_mps2: Vec::with_capacity(n),
        left_mps2: Vec::with_capacity(n),
        yaw_radps: Vec::with_capacity(n),
        roll_radps: Vec::with_capacity(n),
        gravity_mps2: Vec::with_capacity(n),
    };
    for (i, (a, g)) in acc.iter().zip(&mean).enumerate() {
        let gn = norm3(*g);
        let [up, fwd, left] = body_axes(*g, f0);
        let d = [a[0] - g[0], a[1] - g[1], a[2] - g[2]];
        let w = &imu.gyr[3 * i..3 * i + 3];
        let w = [w[0] as f64, w[1] as f64, w[2] as f64];
        out.vertical_mps2.push(dot(d, up));
        out.forward_mps2.push(dot(d, fwd));
        out.left_mps2.push(dot(d, left));
        out.yaw_radps.push(dot(w, up));
        out.roll_radps.push(dot(w, fwd));
        out.gravity_mps2.push(gn);
    }
    out
}

/// The body frame of a sensor-frame gravity estimate `g` and a forward axis `f0`: up
/// (along `g`), forward (`f0` made horizontal), left (up × forward), unit vectors.
pub(crate) fn body_axes(g: [f64; 3], f0: [f64; 3]) -> [[f64; 3]; 3] {
    let gn = norm3(g).max(1e-9);
    let up = g.map(|c| c / gn);
    let along = dot(f0, up);
    let fwd = [
        f0[0] - along * up[0],
        f0[1] - along * up[1],
        f0[2] - along * up[2],
    ];
    let fnorm = norm3(fwd).max(1e-12);
    let fwd = fwd.map(|c| c / fnorm);
    [up, fwd, cross(up, fwd)]
}

/// The dot product.
pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The cross product.
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The Euclidean norm.
pub(crate) fn norm3(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// Centred moving mean of 3-vectors over `[i − half, i + half]`, the window shrunk at the
/// ends (so a sample's value depends only on its neighbours, never on where a buffer
/// starts — the property the streaming form rests on).
fn centred_mean3(x: &[[f64; 3]], half: usize) -> Vec<[f64; 3]> {
    let cols: Vec<Vec<f64>> = (0..3)
        .map(|c| {
            let col: Vec<f64> = x.iter().map(|v| v[c]).collect();
            crate::filters::window_mean(&col, half, half)
        })
        .collect();
    (0..x.len())
        .map(|i| [cols[0][i], cols[1][i], cols[2][i]])
        .collect()
}

impl<'a> TrunkImu<'a> {
    /// A recording already checked as a whole (the streaming form's buffer slices).
    pub(crate) fn trusted(rate_hz: f64, acc: &'a [f32], gyr: &'a [f32]) -> Self {
        Self { rate_hz, acc, gyr }
    }
}
