//! Still-pose calibration: while the wearer stands still, each sensor's mean specific force
//! is gravity's direction ("up") in the sensor frame and its mean angular velocity is the
//! gyroscope's bias. With the direction the same segment's "up" has in the model (the
//! knowledge base's standing frames), that gives the sensor-to-segment rotation the
//! contacts and the reconstruction read their accelerations in.
//!
//! Gravity fixes two of the rotation's three angles; the heading about the vertical is
//! not observable from a still pose, and the shortest rotation is used (a sensor strapped
//! on with its axes roughly along the segment's keeps them).

use nalgebra::{Unit, UnitQuaternion, Vector3};

use crate::{Error, Result};

/// Limits of a still pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StillParams {
    /// Shortest still pose, s.
    pub min_duration_s: f64,
    /// Largest standard deviation of an acceleration axis, m/s² (standing sway is
    /// ~0.05; walking is 1–3).
    pub max_acc_sd_mps2: f64,
    /// Largest standard deviation of a gyroscope axis, rad/s.
    pub max_gyr_sd_rads: f64,
    /// The mean specific force's magnitude must be gravity within this, m/s².
    pub gravity_tolerance_mps2: f64,
}

impl Default for StillParams {
    fn default() -> Self {
        StillParams {
            min_duration_s: 1.0,
            max_acc_sd_mps2: 0.3,
            max_gyr_sd_rads: 0.1,
            gravity_tolerance_mps2: 1.0,
        }
    }
}

/// Standard gravity, m/s².
pub const G_MPS2: f64 = 9.80665;

/// One sensor's calibration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StillCalibration {
    /// Gravity's direction ("up": the direction of the specific force at rest), unit,
    /// sensor frame.
    pub gravity: [f64; 3],
    /// The mean specific force's magnitude, m/s².
    pub acc_norm_mps2: f64,
    /// The gyroscope's bias, rad/s (zero without a gyroscope).
    pub gyro_bias_rads: [f64; 3],
    /// Largest standard deviation of an acceleration axis, m/s².
    pub acc_sd_mps2: f64,
    /// Largest standard deviation of a gyroscope axis, rad/s (0 without a gyroscope).
    pub gyr_sd_rads: f64,
    /// Samples used.
    pub samples: usize,
    /// Sensor-to-segment rotation, row-major: `segment = rotation · sensor`.
    pub rotation: [[f64; 3]; 3],
}

fn mean_sd(v: &[f32], axis: usize) -> (f64, f64) {
    let n = (v.len() / 3) as f64;
    let m = v
        .iter()
        .skip(axis)
        .step_by(3)
        .map(|&x| x as f64)
        .sum::<f64>()
        / n;
    let var = v
        .iter()
        .skip(axis)
        .step_by(3)
        .map(|&x| (x as f64 - m).powi(2))
        .sum::<f64>()
        / n;
    (m, var.sqrt())
}

/// Calibrates one sensor from a still pose: `acc` (m/s²) and `gyr` (rad/s, or empty)
/// are `samples × 3` at `rate_hz`; `segment_up` is the segment's "up" in its own frame
/// (`None`: the rotation is the identity).
pub fn calibrate_still(
    acc: &[f32],
    gyr: &[f32],
    rate_hz: f64,
    segment_up: Option<[f64; 3]>,
    p: &StillParams,
) -> Result<StillCalibration> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(Error::Parameter(format!(
            "rate {rate_hz} Hz is not positive"
        )));
    }
    if acc.len() % 3 != 0 {
        return Err(Error::Parameter(format!(
            "{} acceleration values are not x, y, z triples",
            acc.len()
        )));
    }
    let n = acc.len() / 3;
    if !gyr.is_empty() && gyr.len() != acc.len() {
        return Err(Error::Parameter(format!(
            "{} gyroscope values for {n} samples",
            gyr.len()
        )));
    }
    let need = (p.min_duration_s * rate_hz).ceil() as usize;
    if n < need.max(2) {
        return Err(Error::Calibration(format!(
            "too short: {n} samples ({:.2} s at {rate_hz} Hz), need ≥ {} s",
            n as f64 / rate_hz,
            p.min_duration_s
        )));
    }
    if let Some(i) = acc.iter().chain(gyr).position(|x| !x.is_finite()) {
        return Err(Error::Calibration(format!(
            "value {i} is not a finite number"
        )));
    }
    let a: Vec<(f64, f64)> = (0..3).map(|k| mean_sd(acc, k)).collect();
    let acc_sd = a.iter().map(|x| x.1).fold(0.0, f64::max);
    if acc_sd > p.max_acc_sd_mps2 {
        return Err(Error::Calibration(format!(
            "moved during calibration: acceleration sd {acc_sd:.3} m/s² > {}",
            p.max_acc_sd_mps2
        )));
    }
    let (mut bias, mut gyr_sd) = ([0.0; 3], 0.0);
    if !gyr.is_empty() {
        for (k, b) in bias.iter_mut().enumerate() {
            let (m, sd) = mean_sd(gyr, k);
            *b = m;
            gyr_sd = f64::max(gyr_sd, sd);
        }
        if gyr_sd > p.max_gyr_sd_rads {
            return Err(Error::Calibration(format!(
                "moved during calibration: gyroscope sd {gyr_sd:.3} rad/s > {}",
                p.max_gyr_sd_rads
            )));
        }
    }
    let mean = Vector3::new(a[0].0, a[1].0, a[2].0);
    let norm = mean.norm();
    if (norm - G_MPS2).abs() > p.gravity_tolerance_mps2 {
        return Err(Error::Calibration(format!(
            "the mean specific force is {norm:.2} m/s², not gravity ({G_MPS2} ± {}): is the \
             accelerometer in m/s²?",
            p.gravity_tolerance_mps2
        )));
    }
    let up = mean / norm;
    let rotation = match segment_up {
        None => UnitQuaternion::identity(),
        Some(t) => {
            let t = Vector3::from(t);
            if !t.iter().all(|x| x.is_finite()) || t.norm() <= 1e-9 {
                return Err(Error::Parameter(format!(
                    "segment up {t:?} is not a direction"
                )));
            }
            shortest_rotation(&up, &(t / t.norm()))
        }
    };
    let m = rotation.to_rotation_matrix();
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = m[(i, j)];
        }
    }
    Ok(StillCalibration {
        gravity: [up.x, up.y, up.z],
        acc_norm_mps2: norm,
        gyro_bias_rads: bias,
        acc_sd_mps2: acc_sd,
        gyr_sd_rads: gyr_sd,
        samples: n,
        rotation: r,
    })
}

/// The smallest rotation taking unit `a` to unit `b` (half a turn about an axis normal
/// to `a` when they are opposite).
pub fn shortest_rotation(a: &Vector3<f64>, b: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(a, b).unwrap_or_else(|| {
        let helper = if a.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let axis = Unit::new_normalize(a.cross(&helper));
        UnitQuaternion::from_axis_angle(&axis, std::f64::consts::PI)
    })
}

impl StillCalibration {
    /// `acc` (`samples × 3`, sensor frame) in the segment frame.
    pub fn apply_acc(&self, acc: &mut [f32]) {
        for v in acc.chunks_exact_mut(3) {
            let x = [v[0] as f64, v[1] as f64, v[2] as f64];
            for (i, o) in v.iter_mut().enumerate() {
                let r = &self.rotation[i];
                *o = (r[0] * x[0] + r[1] * x[1] + r[2] * x[2]) as f32;
            }
        }
    }

    /// `gyr` (`samples × 3`, sensor frame) with the bias removed, in the segment frame.
    pub fn apply_gyr(&self, gyr: &mut [f32]) {
        for v in gyr.chunks_exact_mut(3) {
            let x = [
                v[0] as f64 - self.gyro_bias_rads[0],
                v[1] as f64 - self.gyro_bias_rads[1],
                v[2] as f64 - self.gyro_bias_rads[2],
            ];
            for (i, o) in v.iter_mut().enumerate() {
                let r = &self.rotation[i];
                *o = (r[0] * x[0] + r[1] * x[1] + r[2] * x[2]) as f32;
            }
        }
    }

    /// As JSON (`gravity`, `accNormMps2`, `gyroBiasRads`, `accSdMps2`, `gyrSdRads`,
    /// `samples`, `rotation` row-major).
    pub fn to_json(&self) -> String {
        serde_json::json!({
            "gravity": self.gravity,
            "accNormMps2": self.acc_norm_mps2,
            "gyroBiasRads": self.gyro_bias_rads,
            "accSdMps2": self.acc_sd_mps2,
            "gyrSdRads": self.gyr_sd_rads,
            "samples": self.samples,
            "rotation": self.rotation.iter().flatten().collect::<Vec<_>>(),
        })
        .to_string()
    }

    /// From [`StillCalibration::to_json`]'s JSON; the rotation must be orthonormal.
    pub fn from_json(s: &str) -> Result<StillCalibration> {
        let bad = |what: &str| Error::Parameter(format!("calibration JSON: {what}"));
        let v: serde_json::Value = serde_json::from_str(s).map_err(|e| bad(&e.to_string()))?;
        let arr = |k: &str, n: usize| -> Result<Vec<f64>> {
            let a = v[k]
                .as_array()
                .ok_or_else(|| bad(&format!("{k} is not an array")))?;
            let x: Vec<f64> = a.iter().filter_map(|x| x.as_f64()).collect();
            if x.len() != n {
                return Err(bad(&format!("{k} needs {n} numbers")));
            }
            Ok(x)
        };
        let num = |k: &str| {
            v[k].as_f64()
                .ok_or_else(|| bad(&format!("{k} is not a number")))
        };
        let g = arr("gravity", 3)?;
        let b = arr("gyroBiasRads", 3)?;
        let r = arr("rotation", 9)?;
        let m = nalgebra::Matrix3::from_row_slice(&r);
        if ((m * m.transpose()) - nalgebra::Matrix3::identity())
            .abs()
            .max()
            > 1e-6
        {
            return Err(bad("rotation is not orthonormal"));
        }
        Ok(StillCalibration {
            gravity: [g[0], g[1], g[2]],
            acc_norm_mps2: num("accNormMps2")?,
            gyro_bias_rads: [b[0], b[1], b[2]],
            acc_sd_mps2: num("accSdMps2")?,
            gyr_sd_rads: num("gyrSdRads")?,
            samples: v["samples"]
                .as_u64()
                .ok_or_else(|| bad("samples is not a count"))? as usize,
            rotation: [[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]],
        })
    }
}
