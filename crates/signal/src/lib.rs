//! Signal pre-processing shared by fewimu's algorithm crates.
//!
//! The dissertation pre-processes every inertial signal the same way before analysis
//! (§3.3.1, Eq. 3.1–3.2; §4.2.5): resample to the analysis rate, smooth with a moving
//! average, and reduce a 3-axis acceleration to its magnitude minus gravity,
//! `â = ‖a‖ − ‖g‖`. This crate implements those steps once, for slices of `f32`
//! samples, natively and in WASM alike. It knows nothing about files, browsers or SQL.
//!
//! Multi-channel data is always **frames × channels, row-major** (`data[frame * channels +
//! channel]`), the layout that crosses the wasm boundary as a flat `Float32Array`.
//!
//! ```
//! use fewimu_signal::{moving_average, norm_minus_g, resample, STANDARD_GRAVITY_MPS2};
//!
//! // A sensor lying still: 1 s of gravity on the z axis at 100 Hz.
//! let acc_xyz_mps2: Vec<f32> = (0..100).flat_map(|_| [0.0, 0.0, STANDARD_GRAVITY_MPS2]).collect();
//! let dyn_acc_mps2 = norm_minus_g(&acc_xyz_mps2, STANDARD_GRAVITY_MPS2)?;
//! assert!(dyn_acc_mps2.iter().all(|a| a.abs() < 1e-6));
//!
//! let at_25hz = resample(&dyn_acc_mps2, 100.0, 25.0)?;
//! assert_eq!(at_25hz.len(), 25);
//! let smooth = moving_average(&at_25hz, 5)?;
//! assert_eq!(smooth.len(), at_25hz.len());
//! # Ok::<(), fewimu_signal::Error>(())
//! ```

mod error;
mod gaps;
mod magnitude;
mod moving_average;
mod resample;
mod valid;

pub use error::{Error, Result};
pub use gaps::interpolate_gaps;
pub use magnitude::{norm_minus_g, STANDARD_GRAVITY_MPS2};
pub use moving_average::{moving_average, moving_average_channels};
pub use resample::{resample, resample_channels, resampled_len, ResampleParams, Resampler};

mod pipeline;
pub use pipeline::{preprocess_acc, PreprocessParams, ValidPreprocessParams};

/// Checks that `data` holds whole frames of `channels` values; returns the number of
/// frames.
pub(crate) fn check_shape(data: &[f32], channels: usize) -> Result<usize> {
    if channels == 0 {
        return Err(Error::ZeroChannels);
    }
    if data.len() % channels != 0 {
        return Err(Error::PartialFrame {
            len: data.len(),
            channels,
        });
    }
    Ok(data.len() / channels)
}

/// Like [`check_shape`], and every sample must be finite (for the first offending one,
/// `bad` says whether it counts).
fn check_values(data: &[f32], channels: usize, bad: impl Fn(f32) -> bool) -> Result<usize> {
    let frames = check_shape(data, channels)?;
    if let Some(index) = data.iter().position(|&v| bad(v)) {
        return Err(Error::NonFinite {
            frame: index / channels,
            channel: index % channels,
            value: data[index],
        });
    }
    Ok(frames)
}

/// Checks whole frames of finite samples; returns the number of frames.
pub(crate) fn check_frames(data: &[f32], channels: usize) -> Result<usize> {
    check_values(data, channels, |v| !v.is_finite())
}

/// Checks whole frames whose samples are finite or NaN (a gap); returns the frames.
pub(crate) fn check_frames_with_gaps(data: &[f32], channels: usize) -> Result<usize> {
    check_values(data, channels, f32::is_infinite)
}
