//! Ground contacts from one lower-trunk IMU (dissertation §3.3).
//!
//! * [`reassign`]: the reassigned spectrogram (Fitz & Fulop 2009) the dissertation's
//!   method rests on, checked against a naive DFT and signals of known instantaneous
//!   frequency and group delay.
//! * [`dissertation`]: the method of §3.3 — pre-processing, reassignment, clusters of
//!   frequencies, cycles of period T = 1/f, left/right from the angular velocity about
//!   the (estimated) vertical.
//! * [`gait`]: a step detector beside it — heel-strike transients and a voted sway cue —
//!   measured better on the shared data (see `docs/contacts.md`).
//! * [`stream`]: the step detector fed sample by sample, with bounded latency and the
//!   batch form's results.
//! * [`causal`]: a causal detector for live use — states final 0.24 s after the frame,
//!   final contacts (toe-off) detected, left/right from the steps before.
//! * [`eval`]: the metrics, defined once for the CLI and the benchmarks.
//!
//! Input is a [`TrunkImu`]: checked once (rate, shapes, NaNs, gyroscope present, gravity
//! in m/s²); output is [`Contacts`]: steps and per-frame states per foot.

pub mod baseline;
pub mod causal;
mod check;
pub mod dissertation;
mod error;
pub mod eval;
mod filters;
pub mod gait;
pub mod reassign;
pub mod states;
pub mod stream;
pub mod trunk;

pub use causal::{detect_causal, CausalDetector, CausalParams, FinalContact};
pub use error::{Error, Result};
pub use gait::{detect, GaitParams, ValidGaitParams};
pub use reassign::{ReassignParams, Reassigned, Reassigner, WindowKind};
pub use states::{Contacts, Foot, FootState, Step};
pub use trunk::TrunkImu;
