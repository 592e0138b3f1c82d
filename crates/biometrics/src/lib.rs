//! Soft biometrics from single walking steps of one IMU (dissertation chapter 4).
//!
//! Pre-processing ([`preprocess`]), step segmentation on the vertical acceleration
//! ([`segment`]), the 56 per-step features of Table 4.4 ([`features`]), random forests on
//! linfa's traits ([`forest`]), the tasks ([`tasks`]), stratified 10-fold and
//! subject-wise validation with the dissertation's metrics ([`eval`]), and trained models
//! that predict and aggregate over a recording's steps ([`model`]).

mod error;
pub mod eval;
pub mod features;
pub mod forest;
pub mod gait;
pub mod model;
pub mod preprocess;
pub mod segment;
pub mod split;
pub mod stats;
pub mod tasks;

pub use error::{Error, Result};
pub use eval::{evaluate, Evaluation, StepTable, Validation};
pub use features::{step_features, FeatureSet, FEATURE_NAMES};
pub use forest::{ClassifierParams, ForestParams, RandomForest, RegressorParams};
pub use model::{Model, Prediction};
pub use preprocess::{smoothing_window, Recording};
pub use segment::{segment_steps, SegmentParams, Segmentation};
pub use tasks::{Demographics, Gender, Task};
