use crate::{check_frames, Error, Result};

/// Settings of the band-limited resampler. Build one with [`ResampleParams::new`], adjust
/// the public fields if needed, then [`check`](ResampleParams::check) it into a
/// [`Resampler`].
#[derive(Debug, Clone, PartialEq)]
pub struct ResampleParams {
    /// Rate of the input samples, Hz.
    pub rate_in_hz: f64,
    /// Rate of the output samples, Hz.
    pub rate_out_hz: f64,
    /// Pass-band edge as a fraction of the lower of the two Nyquist frequencies
    /// (default 0.9: a 25 Hz output keeps 0–11.25 Hz, well above gait frequencies).
    pub rolloff: f64,
    /// Zero crossings of the windowed sinc on each side of its centre (default 16).
    pub zero_crossings: usize,
    /// Kaiser window β (default 8.6, about 90 dB of side-lobe rejection).
    pub kaiser_beta: f64,
}

impl ResampleParams {
    /// The defaults for a conversion from `rate_in_hz` to `rate_out_hz`.
    pub fn new(rate_in_hz: f64, rate_out_hz: f64) -> Self {
        Self {
            rate_in_hz,
            rate_out_hz,
            rolloff: 0.9,
            zero_crossings: 16,
            kaiser_beta: 8.6,
        }
    }

    /// Validates the settings and precomputes the interpolation kernel.
    pub fn check(self) -> Result<Resampler> {
        for (name, value) in [
            ("rate_in_hz", self.rate_in_hz),
            ("rate_out_hz", self.rate_out_hz),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::BadRate { name, value });
            }
        }
        if !(self.rolloff > 0.0 && self.rolloff <= 1.0) {
            return Err(Error::OutOfRange {
                name: "rolloff",
                value: self.rolloff,
                expected: "0 < rolloff ≤ 1",
            });
        }
        if !(1..=256).contains(&self.zero_crossings) {
            return Err(Error::OutOfRange {
                name: "zero_crossings",
                value: self.zero_crossings as f64,
                expected: "1 ≤ zero_crossings ≤ 256",
            });
        }
        if !(self.kaiser_beta.is_finite() && self.kaiser_beta >= 0.0) {
            return Err(Error::OutOfRange {
                name: "kaiser_beta",
                value: self.kaiser_beta,
                expected: "a finite β ≥ 0",
            });
        }
        Ok(Resampler::new(self))
    }
}

/// Kernel samples per input sample in the lookup table; linear interpolation between
/// them keeps the kernel error below 1e-6 of its peak.
const TABLE_OVERSAMPLING: usize = 512;

/// A checked, ready-to-run band-limited resampler (Kaiser-windowed sinc interpolation).
///
/// Output sample `k` lies at time `k / rate_out_hz`, the first output coincides with the
/// first input, and the output covers the input's time span. When down-sampling, the
/// kernel is a low-pass at `rolloff` × the output Nyquist frequency, so components that
/// would alias are removed first. Near the ends, where the kernel runs off the data, the
/// signal is continued by point reflection about the end sample (`x[−k] = 2x[0] − x[k]`),
/// so constants and linear trends — a walking subject's forward position — continue
/// exactly and their derivatives stay clean up to the last sample.
#[derive(Debug, Clone)]
pub struct Resampler {
    params: ResampleParams,
    /// Input samples per output sample.
    step: f64,
    /// Kernel half-width in input samples.
    half_width: f64,
    /// Kernel values at `d = i / TABLE_OVERSAMPLING` input samples, `i = 0..`.
    table: Vec<f64>,
}

impl Resampler {
    fn new(params: ResampleParams) -> Self {
        let step = params.rate_in_hz / params.rate_out_hz;
        // Cut-off relative to the input Nyquist frequency.
        let cutoff = params.rolloff * (params.rate_out_hz / params.rate_in_hz).min(1.0);
        let half_width = params.zero_crossings as f64 / cutoff;
        let len = (half_width * TABLE_OVERSAMPLING as f64).ceil() as usize + 2;
        let i0_beta = bessel_i0(params.kaiser_beta);
        let table = (0..len)
            .map(|i| {
                let d = i as f64 / TABLE_OVERSAMPLING as f64;
                if d >= half_width {
                    return 0.0;
                }
                let r = d / half_width;
                let window = bessel_i0(params.kaiser_beta * (1.0 - r * r).sqrt()) / i0_beta;
                cutoff * sinc(cutoff * d) * window
            })
            .collect();
        Self {
            params,
            step,
            half_width,
            table,
        }
    }

    /// The settings this resampler was built from.
    pub fn params(&self) -> &ResampleParams {
        &self.params
    }

    /// Number of output frames for `frames_in` input frames.
    pub fn output_len(&self, frames_in: usize) -> usize {
        resampled_len(frames_in, self.params.rate_in_hz, self.params.rate_out_hz)
    }

    fn kernel(&self, d: f64) -> f64 {
        let x = d.abs() * TABLE_OVERSAMPLING as f64;
        let i = x as usize;
        if i + 1 >= self.table.len() {
            return 0.0;
        }
        let f = x - i as f64;
        self.table[i] * (1.0 - f) + self.table[i + 1] * f
    }

    /// Resamples one channel.
    pub fn process(&self, x: &[f32]) -> Result<Vec<f32>> {
        self.process_channels(x, 1)
    }

    /// Resamples each channel of frames × channels row-major data.
    pub fn process_channels(&self, data: &[f32], channels: usize) -> Result<Vec<f32>> {
        let frames = check_frames(data, channels)?;
        if self.params.rate_in_hz == self.params.rate_out_hz {
            return Ok(data.to_vec());
        }
        let frames_out = self.output_len(frames);
        let mut out = vec![0.0f32; frames_out * channels];
        let mut acc = vec![0.0f64; channels];
        let last = frames - 1;
        for k in 0..frames_out {
            let t = k as f64 * self.step;
            let lo = (t - self.half_width).ceil() as i64;
            let hi = (t + self.half_width).floor() as i64;
            acc.fill(0.0);
            let mut weight_sum = 0.0;
            for j in lo..=hi {
                let w = self.kernel(t - j as f64);
                weight_sum += w;
                if (0..=last as i64).contains(&j) {
                    let row = &data[j as usize * channels..(j as usize + 1) * channels];
                    for (a, &v) in acc.iter_mut().zip(row) {
                        *a += w * f64::from(v);
                    }
                } else {
                    // Beyond an end: the point reflection 2·x[end] − x[mirror], which
                    // continues constants and linear trends exactly.
                    let (edge, mirror) = if j < 0 {
                        (0, (-j) as usize)
                    } else {
                        (last, (2 * last as i64 - j) as usize)
                    };
                    let mirror = mirror.min(last);
                    let (e, m) = (
                        &data[edge * channels..(edge + 1) * channels],
                        &data[mirror * channels..(mirror + 1) * channels],
                    );
                    for ((a, &ev), &mv) in acc.iter_mut().zip(e).zip(m) {
                        *a += w * (2.0 * f64::from(ev) - f64::from(mv));
                    }
                }
            }
            for (o, a) in out[k * channels..(k + 1) * channels].iter_mut().zip(&acc) {
                *o = (a / weight_sum) as f32;
            }
        }
        Ok(out)
    }
}

/// Number of frames [`resample`] returns: output times `k / rate_out_hz` that fall
/// within the input's span `[0, (frames_in − 1) / rate_in_hz]`.
pub fn resampled_len(frames_in: usize, rate_in_hz: f64, rate_out_hz: f64) -> usize {
    if frames_in == 0 {
        return 0;
    }
    if rate_in_hz == rate_out_hz {
        return frames_in;
    }
    let span_out = (frames_in - 1) as f64 * rate_out_hz / rate_in_hz;
    // The small tolerance keeps exact ratios (100 → 25 Hz) from losing their last sample
    // to rounding.
    (span_out + 1e-9).floor() as usize + 1
}

/// Resamples one channel from `rate_in_hz` to `rate_out_hz` with the default
/// [`ResampleParams`] (anti-aliased when down-sampling).
pub fn resample(x: &[f32], rate_in_hz: f64, rate_out_hz: f64) -> Result<Vec<f32>> {
    ResampleParams::new(rate_in_hz, rate_out_hz)
        .check()?
        .process(x)
}

/// [`resample`] for each channel of frames × channels row-major data.
pub fn resample_channels(
    data: &[f32],
    channels: usize,
    rate_in_hz: f64,
    rate_out_hz: f64,
) -> Result<Vec<f32>> {
    ResampleParams::new(rate_in_hz, rate_out_hz)
        .check()?
        .process_channels(data, channels)
}

fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-12 {
        1.0
    } else {
        let px = std::f64::consts::PI * x;
        px.sin() / px
    }
}

/// Modified Bessel function of the first kind, order 0 (power series; converges fast for
/// the β values of a Kaiser window).
fn bessel_i0(x: f64) -> f64 {
    let q = x * x / 4.0;
    let mut term = 1.0;
    let mut sum = 1.0;
    for k in 1..200 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < sum * 1e-17 {
            break;
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn sine(freq_hz: f64, rate_hz: f64, n: usize) -> Vec<f32> {
        (0..n)
            .map(|i| (2.0 * PI * freq_hz * i as f64 / rate_hz).sin() as f32)
            .collect()
    }

    /// Largest deviation from the analytic sine over output samples at least `margin_s`
    /// away from either end.
    fn max_interior_error(y: &[f32], freq_hz: f64, rate_hz: f64, margin_s: f64) -> f64 {
        let n = y.len();
        let skip = (margin_s * rate_hz).ceil() as usize;
        (skip..n - skip)
            .map(|k| (f64::from(y[k]) - (2.0 * PI * freq_hz * k as f64 / rate_hz).sin()).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn bessel_matches_reference_values() {
        // Abramowitz & Stegun table 9.8.
        assert!((bessel_i0(0.0) - 1.0).abs() < 1e-15);
        assert!((bessel_i0(1.0) - 1.266_065_877_752_008_4).abs() < 1e-13);
        // Oracle for other arguments: I0(x) = (1/π) ∫₀^π exp(x cos θ) dθ (midpoint rule).
        for x in [0.5, 3.0, 8.6, 14.0] {
            let n = 20_000;
            let integral = (0..n)
                .map(|i| (x * ((i as f64 + 0.5) * std::f64::consts::PI / n as f64).cos()).exp())
                .sum::<f64>()
                / n as f64;
            assert!((bessel_i0(x) - integral).abs() / integral < 1e-10, "x={x}");
        }
    }

    #[test]
    fn keeps_in_band_sines_for_integer_and_fractional_ratios() {
        for (fin, fout, f) in [
            (100.0, 25.0, 2.0),
            (120.0, 25.0, 3.0),
            (128.0, 25.0, 1.3),
            (25.0, 100.0, 4.0),
            (60.0, 120.0, 10.0),
        ] {
            let x = sine(f, fin, (fin * 10.0) as usize);
            let y = resample(&x, fin, fout).unwrap();
            assert_eq!(y.len(), resampled_len(x.len(), fin, fout));
            let err = max_interior_error(&y, f, fout, 1.0);
            assert!(err < 2e-3, "{fin}→{fout} Hz, {f} Hz sine: max error {err}");
        }
    }

    #[test]
    fn removes_what_would_alias() {
        // 20 Hz is above the 12.5 Hz Nyquist frequency of a 25 Hz output: without the
        // low-pass it would fold down to 5 Hz at full amplitude.
        let x = sine(20.0, 100.0, 2000);
        let y = resample(&x, 100.0, 25.0).unwrap();
        let skip = 25;
        let peak = y[skip..y.len() - skip]
            .iter()
            .fold(0.0f32, |m, v| m.max(v.abs()));
        assert!(peak < 1e-3, "aliased energy left: peak {peak}");
    }

    #[test]
    fn constant_stays_constant_up_to_the_edges() {
        let x = vec![3.5f32; 333];
        for (fin, fout) in [(100.0, 25.0), (120.0, 25.0), (25.0, 60.0)] {
            let y = resample(&x, fin, fout).unwrap();
            assert!(y.iter().all(|v| (v - 3.5).abs() < 1e-5), "{fin}→{fout}");
        }
    }

    #[test]
    fn linear_trends_continue_up_to_the_edges() {
        // 1.2 m/s forward at 120 Hz for 3 s: resampled to 25 Hz it must stay a ramp,
        // with no bend at either end (a bend is a spurious acceleration downstream).
        let x: Vec<f32> = (0..361).map(|i| 0.5 + 1.2 * i as f32 / 120.0).collect();
        let y = resample(&x, 120.0, 25.0).unwrap();
        for (k, v) in y.iter().enumerate() {
            let want = 0.5 + 1.2 * k as f64 / 25.0;
            assert!((f64::from(*v) - want).abs() < 2e-5, "k={k}: {v} vs {want}");
        }
    }

    #[test]
    fn lengths_cover_the_input_span() {
        assert_eq!(resampled_len(0, 100.0, 25.0), 0);
        assert_eq!(resampled_len(1, 100.0, 25.0), 1);
        assert_eq!(resampled_len(101, 100.0, 25.0), 26);
        assert_eq!(resampled_len(100, 100.0, 25.0), 25);
        assert_eq!(resampled_len(121, 120.0, 25.0), 26);
        assert_eq!(resampled_len(26, 25.0, 100.0), 101);
        assert_eq!(resampled_len(7, 50.0, 50.0), 7);
    }

    #[test]
    fn channels_match_single_channel_runs() {
        let a = sine(1.0, 100.0, 500);
        let b = sine(3.0, 100.0, 500);
        let interleaved: Vec<f32> = a.iter().zip(&b).flat_map(|(&p, &q)| [p, q]).collect();
        let r = ResampleParams::new(100.0, 30.0).check().unwrap();
        let both = r.process_channels(&interleaved, 2).unwrap();
        let ya = r.process(&a).unwrap();
        let yb = r.process(&b).unwrap();
        for k in 0..ya.len() {
            assert_eq!(both[2 * k], ya[k]);
            assert_eq!(both[2 * k + 1], yb[k]);
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(matches!(
            resample(&[1.0], 0.0, 25.0),
            Err(Error::BadRate {
                name: "rate_in_hz",
                ..
            })
        ));
        assert!(matches!(
            resample(&[1.0], 100.0, f64::NAN),
            Err(Error::BadRate {
                name: "rate_out_hz",
                ..
            })
        ));
        let mut p = ResampleParams::new(100.0, 25.0);
        p.rolloff = 1.5;
        assert!(matches!(
            p.check(),
            Err(Error::OutOfRange {
                name: "rolloff",
                ..
            })
        ));
        assert!(matches!(
            resample(&[1.0, f32::NAN], 100.0, 25.0),
            Err(Error::NonFinite {
                frame: 1,
                channel: 0,
                ..
            })
        ));
    }
}
