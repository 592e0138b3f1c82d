use crate::{
    moving_average_channels, norm_minus_g, Error, ResampleParams, Resampler, Result,
    STANDARD_GRAVITY_MPS2,
};

/// The dissertation's pre-processing of a 3-axis accelerometer (§3.3.1): resample to the
/// analysis rate (anti-aliased), smooth each axis with a centred moving average, then
/// take `‖a‖ − g` (Eq. 3.1–3.2).
#[derive(Debug, Clone, PartialEq)]
pub struct PreprocessParams {
    /// Rate of the recording, Hz.
    pub rate_in_hz: f64,
    /// Analysis rate, Hz (dissertation: 25 Hz).
    pub rate_out_hz: f64,
    /// Moving-average window in output samples, odd (dissertation: 5).
    pub window: usize,
    /// Magnitude of gravity removed, m/s² (default: standard gravity).
    pub g_mps2: f32,
}

impl PreprocessParams {
    /// The dissertation's defaults for a recording made at `rate_in_hz`.
    pub fn new(rate_in_hz: f64) -> Self {
        Self {
            rate_in_hz,
            rate_out_hz: 25.0,
            window: 5,
            g_mps2: STANDARD_GRAVITY_MPS2,
        }
    }

    /// Validates every parameter before anything runs.
    pub fn check(self) -> Result<ValidPreprocessParams> {
        if self.window == 0 || self.window % 2 == 0 {
            return Err(Error::BadWindow {
                window: self.window,
            });
        }
        if !(self.g_mps2.is_finite() && self.g_mps2 >= 0.0) {
            return Err(Error::OutOfRange {
                name: "g_mps2",
                value: f64::from(self.g_mps2),
                expected: "a finite magnitude ≥ 0",
            });
        }
        let resampler = ResampleParams::new(self.rate_in_hz, self.rate_out_hz).check()?;
        Ok(ValidPreprocessParams {
            params: self,
            resampler,
        })
    }
}

/// Checked [`PreprocessParams`] with the resampler built.
#[derive(Debug, Clone)]
pub struct ValidPreprocessParams {
    params: PreprocessParams,
    resampler: Resampler,
}

impl ValidPreprocessParams {
    /// The parameters.
    pub fn params(&self) -> &PreprocessParams {
        &self.params
    }

    /// Runs the pipeline on interleaved `x, y, z` accelerations (m/s²) and returns `â`
    /// at `rate_out_hz`.
    pub fn run(&self, acc_xyz_mps2: &[f32]) -> Result<Vec<f32>> {
        let resampled = self.resampler.process_channels(acc_xyz_mps2, 3)?;
        let smooth = moving_average_channels(&resampled, 3, self.params.window)?;
        norm_minus_g(&smooth, self.params.g_mps2)
    }
}

/// [`PreprocessParams`] checked and run in one call.
pub fn preprocess_acc(acc_xyz_mps2: &[f32], params: PreprocessParams) -> Result<Vec<f32>> {
    params.check()?.run(acc_xyz_mps2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn composes_the_three_steps_in_order() {
        let acc: Vec<f32> = (0..400)
            .flat_map(|i| {
                let t = i as f32 / 100.0;
                [0.3 * (6.0 * t).sin(), 0.1, 9.81 + (4.0 * t).cos()]
            })
            .collect();
        let got = preprocess_acc(&acc, PreprocessParams::new(100.0)).unwrap();
        let r = crate::resample_channels(&acc, 3, 100.0, 25.0).unwrap();
        let m = moving_average_channels(&r, 3, 5).unwrap();
        let want = norm_minus_g(&m, STANDARD_GRAVITY_MPS2).unwrap();
        assert_eq!(got, want);
        assert_eq!(got.len(), 100);
    }

    #[test]
    fn validates_before_running() {
        let mut p = PreprocessParams::new(100.0);
        p.window = 4;
        assert_eq!(p.check().unwrap_err(), Error::BadWindow { window: 4 });
        assert!(matches!(
            PreprocessParams::new(-1.0).check(),
            Err(Error::BadRate { .. })
        ));
    }
}
