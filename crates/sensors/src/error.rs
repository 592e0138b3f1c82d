/// What can go wrong outside the byte streams (which never fail: bad bytes are counted in
/// [`crate::Stats`]): parameters, encoder input, calibration, CSV files.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A parameter outside its allowed range or an unknown name.
    #[error("{0}")]
    Parameter(String),
    /// Samples the encoder cannot write (a sensor index without a sensor, a counter too
    /// large for the protocol, …).
    #[error("sample {index}: {reason}")]
    Sample {
        /// Index of the sample in the input.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// A still-pose calibration that cannot be trusted.
    #[error("calibration: {0}")]
    Calibration(String),
    /// A samples CSV file that cannot be read.
    #[error("line {line}: {reason}")]
    Csv {
        /// 1-based line.
        line: usize,
        /// What is wrong.
        reason: String,
    },
}

/// This crate's result.
pub type Result<T> = std::result::Result<T, Error>;
