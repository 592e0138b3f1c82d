/// Everything that can go wrong in this crate. Messages name the offending value and,
/// for sample data, the frame and channel, so a caller can point at the input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// The moving-average window must be odd (centred) and at least 1.
    #[error("moving-average window must be an odd number of samples ≥ 1, got {window}")]
    BadWindow {
        /// The window that was asked for.
        window: usize,
    },
    /// A sampling rate that is not a finite positive number.
    #[error("{name} must be a finite rate > 0 Hz, got {value}")]
    BadRate {
        /// Which rate (`rate_in_hz`, `rate_out_hz`).
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A parameter outside its allowed range.
    #[error("{name} = {value} is out of range: {expected}")]
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        expected: &'static str,
    },
    /// Multi-channel data needs at least one channel.
    #[error("channel count must be ≥ 1")]
    ZeroChannels,
    /// The data length is not a multiple of the channel count.
    #[error("{len} values do not make whole frames of {channels} channels")]
    PartialFrame {
        /// Number of values.
        len: usize,
        /// Channels per frame.
        channels: usize,
    },
    /// A NaN or infinite sample.
    #[error("sample at frame {frame}, channel {channel} is not finite ({value})")]
    NonFinite {
        /// Frame index (0-based).
        frame: usize,
        /// Channel index (0-based).
        channel: usize,
        /// The value found.
        value: f32,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
