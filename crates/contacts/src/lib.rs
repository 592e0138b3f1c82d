//! Ground contacts from one lower-trunk IMU (dissertation §3.3).
//!
//! This first part is the time–frequency analysis the method rests on: the reassigned
//! spectrogram of the pre-processed trunk acceleration ([`reassign`]), checked against a
//! naive DFT and against signals whose instantaneous frequency and group delay are known.

mod error;
pub mod reassign;

pub use error::{Error, Result};
pub use reassign::{ReassignParams, Reassigned, Reassigner, WindowKind};
