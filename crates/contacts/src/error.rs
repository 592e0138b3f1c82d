/// Everything that can go wrong in this crate; messages name the parameter, the channel
/// or the sample.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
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
    /// Fewer samples than the analysis needs.
    #[error("{samples} samples are fewer than one analysis window of {window}")]
    TooShort {
        /// Samples given.
        samples: usize,
        /// Samples needed.
        window: usize,
    },
    /// A recording too short for the detectors.
    #[error(
        "{seconds:.2} s recorded ({samples} samples at {rate_hz} Hz): the detectors need at \
         least {needed_s} s"
    )]
    RecordingTooShort {
        /// Samples given.
        samples: usize,
        /// Their rate, Hz.
        rate_hz: f64,
        /// Their duration, s.
        seconds: f64,
        /// The shortest recording accepted, s.
        needed_s: f64,
    },
    /// A NaN or infinite sample.
    #[error("sample {index} is {value}, not a finite number")]
    NotFinite {
        /// 0-based sample index.
        index: usize,
        /// The value found.
        value: f32,
    },
    /// A NaN or infinite value in one channel of a trunk recording.
    #[error(
        "{channel} sample {sample} (axis {axis}) is {value}, not a finite number (fill gaps first)"
    )]
    NotFiniteChannel {
        /// `acceleration` or `gyroscope`.
        channel: &'static str,
        /// 0-based sample index.
        sample: usize,
        /// 0 = x, 1 = y, 2 = z.
        axis: usize,
        /// The value found.
        value: f32,
    },
    /// Interleaved `x, y, z` arrays of the wrong shape.
    #[error("{channel}: {values} values are not whole x, y, z triples")]
    NotXyz {
        /// `acceleration` or `gyroscope`.
        channel: &'static str,
        /// Number of values given.
        values: usize,
    },
    /// Acceleration and gyroscope of different lengths.
    #[error("the acceleration has {acc} samples but the gyroscope {gyr}")]
    LengthMismatch {
        /// Acceleration samples.
        acc: usize,
        /// Gyroscope samples.
        gyr: usize,
    },
    /// No gyroscope data (empty, or exactly zero throughout).
    #[error("the gyroscope is {0}: left/right needs the trunk's angular velocity")]
    MissingGyroscope(&'static str),
    /// The acceleration does not hold gravity in m/s².
    #[error(
        "the mean acceleration magnitude is {mean_mps2:.3} m/s², not gravity (≈ 9.81): \
         is it in g, or is gravity removed? The detector needs raw specific force in m/s²"
    )]
    NoGravity {
        /// Mean of ‖a‖ over the recording.
        mean_mps2: f64,
    },
    /// The pre-processing (resampling, smoothing) refused the input.
    #[error("pre-processing: {0}")]
    Signal(#[from] fewimu_signal::Error),
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
