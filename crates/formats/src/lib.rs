//! Readers (and writers where users need them) for the motion files fewimu works with:
//! ASF/AMC, BVH, C3D, TRC and OpenSim `.mot`/`.sto`, and IMU text exports.
//!
//! Every reader takes bytes and returns a model; none touches the file system, so the
//! same code runs in the CLI and in the browser. Malformed input is an [`Error`] naming
//! the format, the place (line, byte offset, frame or C3D parameter) and the cause —
//! never a panic and never a silently shortened motion.

pub mod asf_amc;
pub mod bvh;
pub mod c3d;
pub mod csv_export;
mod error;
pub mod imu;
pub mod imu_text;
pub mod markers;
mod text;
pub mod trc;

pub use error::{Error, Format, Location, Result};
