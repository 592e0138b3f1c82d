use crate::{check_frames, Error, Result};

/// Standard gravity, m/s² (ISO 80000-3).
pub const STANDARD_GRAVITY_MPS2: f32 = 9.806_65;

/// Dynamic acceleration magnitude `â = ‖a‖ − g` (dissertation Eq. 3.2) for each frame of
/// interleaved `x, y, z` accelerations in m/s².
///
/// `g_mps2` is the magnitude of gravity to remove; use [`STANDARD_GRAVITY_MPS2`] or the
/// mean magnitude measured while the sensor was still (which also absorbs a scale error
/// of the accelerometer).
pub fn norm_minus_g(acc_xyz_mps2: &[f32], g_mps2: f32) -> Result<Vec<f32>> {
    if !g_mps2.is_finite() || g_mps2 < 0.0 {
        return Err(Error::OutOfRange {
            name: "g_mps2",
            value: f64::from(g_mps2),
            expected: "a finite magnitude ≥ 0",
        });
    }
    check_frames(acc_xyz_mps2, 3)?;
    Ok(acc_xyz_mps2
        .chunks_exact(3)
        .map(|a| {
            let (x, y, z) = (f64::from(a[0]), f64::from(a[1]), f64::from(a[2]));
            ((x * x + y * y + z * z).sqrt() - f64::from(g_mps2)) as f32
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn removes_gravity_whatever_the_orientation() {
        let g = STANDARD_GRAVITY_MPS2;
        let s = g / 3f32.sqrt();
        let acc = [0.0, 0.0, g, s, s, s, -g, 0.0, 0.0, 0.0, 3.0, 4.0];
        let out = norm_minus_g(&acc, g).unwrap();
        assert_eq!(out.len(), 4);
        for v in &out[..3] {
            assert!(v.abs() < 1e-5, "{v}");
        }
        assert!((out[3] - (5.0 - g)).abs() < 1e-6);
    }

    #[test]
    fn rejects_partial_frames_and_bad_gravity() {
        assert_eq!(
            norm_minus_g(&[1.0, 2.0], 9.8),
            Err(Error::PartialFrame {
                len: 2,
                channels: 3
            })
        );
        assert!(matches!(
            norm_minus_g(&[0.0; 3], f32::NAN),
            Err(Error::OutOfRange { .. })
        ));
        assert_eq!(
            norm_minus_g(&[0.0, 0.0, 1.0, 0.0, f32::INFINITY, 0.0], 9.8),
            Err(Error::NonFinite {
                frame: 1,
                channel: 1,
                value: f32::INFINITY
            })
        );
    }
}
