//! Soft biometrics from single walking steps of one IMU (dissertation chapter 4).
//!
//! This first part is the data side: pre-processing ([`preprocess`]), step segmentation
//! on the vertical acceleration ([`segment`]), and the 56 per-step features of Table 4.4
//! ([`features`]). The random forests and the validation schemes build on it.

mod error;
pub mod features;
pub mod preprocess;
pub mod segment;

pub use error::{Error, Result};
pub use features::{step_features, FeatureSet, FEATURE_NAMES};
pub use preprocess::{smoothing_window, Recording};
pub use segment::{segment_steps, SegmentParams, Segmentation};
