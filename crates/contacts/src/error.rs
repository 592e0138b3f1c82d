/// Everything that can go wrong in this crate; messages name the parameter or the sample.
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
    /// Fewer samples than one analysis window.
    #[error("{samples} samples are fewer than one analysis window of {window}")]
    TooShort {
        /// Samples given.
        samples: usize,
        /// Window length, samples.
        window: usize,
    },
    /// A NaN or infinite sample.
    #[error("sample {index} is {value}, not a finite number")]
    NotFinite {
        /// 0-based sample index.
        index: usize,
        /// The value found.
        value: f32,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
