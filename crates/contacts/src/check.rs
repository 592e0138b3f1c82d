//! The checks the detectors' parameters and streamed chunks share.

use crate::error::{Error, Result};

/// A parameter out of its range.
pub(crate) fn out_of_range<T>(name: &'static str, value: f64, expected: &'static str) -> Result<T> {
    Err(Error::OutOfRange {
        name,
        value,
        expected,
    })
}

/// A sensor-frame forward axis: non-zero and finite.
pub(crate) fn forward_axis(axis: [f32; 3]) -> Result<()> {
    let f = axis.map(f64::from);
    let norm = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
    if !(norm.is_finite() && norm > 1e-6) {
        return out_of_range(
            "forward_axis",
            norm,
            "a non-zero, finite sensor-frame vector",
        );
    }
    Ok(())
}

/// Durations and thresholds: each finite, > 0 and ≤ 60.
pub(crate) fn positive(values: &[(&'static str, f64)]) -> Result<()> {
    for &(name, v) in values {
        if !(v.is_finite() && v > 0.0 && v <= 60.0) {
            return out_of_range(name, v, "a finite value > 0 and ≤ 60");
        }
    }
    Ok(())
}

/// A streamed chunk of interleaved x, y, z samples starting at stream sample `base`:
/// whole triples, as many gyroscope as acceleration samples, every value finite.
pub(crate) fn chunk(base: usize, acc: &[f32], gyr: &[f32]) -> Result<()> {
    for (channel, v) in [("acceleration", acc), ("gyroscope", gyr)] {
        if v.len() % 3 != 0 {
            return Err(Error::NotXyz {
                channel,
                values: v.len(),
            });
        }
    }
    if acc.len() != gyr.len() {
        return Err(Error::LengthMismatch {
            acc: acc.len() / 3,
            gyr: gyr.len() / 3,
        });
    }
    for (channel, v) in [("acceleration", acc), ("gyroscope", gyr)] {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(Error::NotFiniteChannel {
                channel,
                sample: base + i / 3,
                axis: i % 3,
                value: v[i],
            });
        }
    }
    Ok(())
}

/// A sampling rate the detectors take: 20 to 2000 Hz.
pub(crate) fn rate(rate_hz: f64) -> Result<()> {
    if !(rate_hz.is_finite()
        && (crate::trunk::MIN_RATE_HZ..=crate::trunk::MAX_RATE_HZ).contains(&rate_hz))
    {
        return out_of_range(
            "rate_hz",
            rate_hz,
            "20 to 2000 Hz (the rate the recording was made at)",
        );
    }
    Ok(())
}

/// A gyroscope that is there (`zero`: what "all zero" is called in the error) and
/// acceleration in m/s² with gravity: its mean magnitude from 6 to 14.
pub(crate) fn gyroscope_and_gravity(acc: &[f32], gyr: &[f32], zero: &'static str) -> Result<()> {
    if gyr.iter().all(|&x| x == 0.0) {
        return Err(Error::MissingGyroscope(zero));
    }
    let n = (acc.len() / 3).max(1);
    let mean_mps2 = acc
        .chunks_exact(3)
        .map(|a| crate::trunk::norm3([a[0] as f64, a[1] as f64, a[2] as f64]))
        .sum::<f64>()
        / n as f64;
    if !(6.0..=14.0).contains(&mean_mps2) {
        return Err(Error::NoGravity { mean_mps2 });
    }
    Ok(())
}
