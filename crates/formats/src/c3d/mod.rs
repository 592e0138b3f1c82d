//! C3D reader and writer (biomechanics binary: 3-D points, analog channels, events,
//! force platforms).
//!
//! [`read`] takes the bytes of a file and returns a [`C3d`]: the header, every
//! parameter (typed, multi-dimensional), the points as [`MarkerData`], camera masks,
//! analog channels scaled to physical units, events, force platforms with the ground
//! reaction computed per analog sample, and `warnings` for everything the file got wrong
//! but that could be read anyway. All three processor formats (Intel, DEC/VAX, MIPS/SGI)
//! and both storage formats (16-bit integer, float) are read. [`write`] writes Intel,
//! float storage.
//!
//! ```
//! use fewimu_formats::c3d;
//! use fewimu_formats::markers::MarkerData;
//!
//! let mut c = c3d::C3d::new(MarkerData {
//!     labels: vec!["HEEL".into()],
//!     rate_hz: 100.0,
//!     first_frame: 1,
//!     units: "mm".into(),
//!     positions: vec![1.0, 2.0, 3.0, f32::NAN, f32::NAN, f32::NAN],
//!     residuals: vec![0.5, -1.0],
//! });
//! c.analog = c3d::Analog::new(vec!["EMG".into()], vec!["V".into()], 2, vec![0.1, 0.2, 0.3, 0.4]);
//! let bytes = c3d::write(&c).unwrap();
//! let back = c3d::read(&bytes).unwrap();
//! assert_eq!(back.points.labels, ["HEEL"]);
//! assert_eq!(back.points.position(0, 0), [1.0, 2.0, 3.0]);
//! assert!(back.points.position(1, 0)[0].is_nan());
//! assert_eq!(back.analog.data, [0.1, 0.2, 0.3, 0.4]);
//! ```

mod bytes;
mod forces;
mod params;
mod read;
mod write;

pub use forces::ForcePlatform;
pub use params::{Group, ParamData, ParamType, Parameter, Parameters};

use crate::markers::MarkerData;
use crate::{Error, Format, Location};

/// Reads a C3D file.
///
/// Malformed input is an [`Error`] naming the byte offset (or parameter, or frame) and
/// the cause; inconsistencies that can be resolved (the header and the parameter
/// section disagreeing, a missing parameter with a sensible default) are resolved and
/// reported in [`C3d::warnings`].
pub fn read(bytes: &[u8]) -> crate::Result<C3d> {
    read::read(bytes)
}

/// Writes a C3D file: Intel processor, float storage. The parameters of
/// [`C3d::parameters`] are kept except those that describe the data, which are written
/// from the points, analog channels, events and force platforms (`POINT:USED`, `FRAMES`,
/// `SCALE`, `RATE`, `DATA_START`, `LABELS`, `UNITS`; `ANALOG:USED`, `LABELS`, `UNITS`,
/// `RATE`, `SCALE` (1), `OFFSET` (0), `GEN_SCALE` (1), `FORMAT`; `EVENT:*`;
/// `FORCE_PLATFORM:*`; `TRIAL:ACTUAL_START_FIELD`/`END_FIELD` when frame numbers exceed
/// 16 bits).
///
/// Residuals are stored as a byte in units of |`POINT:SCALE`| (taken from the
/// parameters if present, otherwise chosen so 255 steps cover the largest residual), so
/// they round-trip to within half a step; positions, analog values and event times
/// round-trip exactly (as `f32`).
pub fn write(c3d: &C3d) -> crate::Result<Vec<u8>> {
    write::write(c3d)
}

/// The processor (byte order and float format) a file was written for (parameter
/// section byte 4: 84, 85, 86).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Processor {
    /// 84: Intel (little-endian, IEEE floats).
    Intel,
    /// 85: DEC (little-endian 16-bit words, VAX F-floats).
    Dec,
    /// 86: MIPS / SGI (big-endian, IEEE floats).
    Mips,
}

/// An event stored in the header (up to 18, 4-character labels).
#[derive(Debug, Clone, PartialEq)]
pub struct HeaderEvent {
    /// Label (up to 4 characters, trimmed).
    pub label: String,
    /// Time, seconds from the start of the trial.
    pub time_s: f32,
    /// Display flag (true = show).
    pub display: bool,
}

/// The 512-byte header record, as stored (before any resolution against the
/// parameters; see [`C3d::warnings`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// Block number (1-based, 512-byte blocks) of the parameter section (byte 0).
    pub parameter_block: u8,
    /// Number of 3-D points (word 2).
    pub points: u16,
    /// Analog measurements per 3-D frame: channels × samples per frame (word 3).
    pub analog_per_frame: u16,
    /// First frame number (word 4; 16 bits).
    pub first_frame: u16,
    /// Last frame number (word 5; 16 bits, so it overflows beyond 65535).
    pub last_frame: u16,
    /// Maximum interpolation gap, frames (word 6).
    pub max_gap: u16,
    /// Point scale factor (words 7–8); negative means float storage.
    pub scale: f32,
    /// Block number where the data starts (word 9).
    pub data_start_block: u16,
    /// Analog samples per 3-D frame (word 10).
    pub analog_samples_per_frame: u16,
    /// 3-D frame rate, Hz (words 11–12).
    pub frame_rate_hz: f32,
    /// The header declares 4-character event labels (word 150 = 12345).
    pub long_event_labels: bool,
    /// Header events (word 151 gives the count, at most 18).
    pub events: Vec<HeaderEvent>,
}

/// Analog channels.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Analog {
    /// Channel labels (trimmed), one per channel.
    pub labels: Vec<String>,
    /// Channel units (e.g. `V`, `N`, `Nmm`), one per channel (empty when the file has none).
    pub units: Vec<String>,
    /// Sampling rate, Hz.
    pub rate_hz: f64,
    /// Analog samples per 3-D frame.
    pub samples_per_frame: usize,
    /// `samples × channels`, in physical units: (raw − `OFFSET`) · `SCALE` · `GEN_SCALE`.
    pub data: Vec<f32>,
}

impl Analog {
    /// Analog channels with the given labels, units and samples per frame; `data` is
    /// `samples × channels`. The rate is set from the point rate when written.
    pub fn new(
        labels: Vec<String>,
        units: Vec<String>,
        samples_per_frame: usize,
        data: Vec<f32>,
    ) -> Self {
        Analog {
            labels,
            units,
            rate_hz: 0.0,
            samples_per_frame,
            data,
        }
    }

    /// Number of channels.
    pub fn channels(&self) -> usize {
        self.labels.len()
    }

    /// Number of samples (per channel).
    pub fn samples(&self) -> usize {
        self.data.len().checked_div(self.labels.len()).unwrap_or(0)
    }

    /// The values of one channel (0-based), every sample.
    pub fn channel(&self, channel: usize) -> Vec<f32> {
        let n = self.labels.len();
        if channel >= n {
            return Vec::new();
        }
        self.data.iter().skip(channel).step_by(n).copied().collect()
    }

    /// Index of the channel labelled `label` (exact match after trimming).
    pub fn index_of(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }
}

/// An event of the `EVENT` group.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// `EVENT:LABELS` (e.g. `Foot Strike`).
    pub label: String,
    /// `EVENT:CONTEXTS` (e.g. `Left`), empty if absent.
    pub context: String,
    /// `EVENT:DESCRIPTIONS`, empty if absent.
    pub description: String,
    /// `EVENT:SUBJECTS`, empty if absent.
    pub subject: String,
    /// `EVENT:TIMES` as seconds (minutes · 60 + seconds).
    pub time_s: f64,
    /// The frame at that time, numbered as the file numbers frames: time 0 is frame 1
    /// (`round(time_s · rate) + 1`), so it compares with [`MarkerData::first_frame`].
    pub frame: i64,
}

/// A whole C3D file.
#[derive(Debug, Clone, PartialEq)]
pub struct C3d {
    /// Processor the file was written for.
    pub processor: Processor,
    /// The header record as stored.
    pub header: Header,
    /// Every parameter.
    pub parameters: Parameters,
    /// Number of frames read (also when there are no points to count them by).
    pub frames: usize,
    /// The 3-D points.
    pub points: MarkerData,
    /// `frames × markers` camera masks (bit `i` set = camera `i + 1` saw the point;
    /// 0 for invalid points).
    pub camera_masks: Vec<u8>,
    /// Analog channels.
    pub analog: Analog,
    /// `EVENT` group events, in file order.
    pub events: Vec<Event>,
    /// Force platforms (`FORCE_PLATFORM` group) with computed forces.
    pub force_platforms: Vec<ForcePlatform>,
    /// What was wrong with the file but could be read anyway, in words.
    pub warnings: Vec<String>,
}

impl C3d {
    /// A file with these points and nothing else (Intel, no analog, events or plates).
    pub fn new(points: MarkerData) -> Self {
        let frames = points.frames();
        let markers = points.labels.len();
        C3d {
            processor: Processor::Intel,
            header: Header {
                parameter_block: 2,
                points: 0,
                analog_per_frame: 0,
                first_frame: 1,
                last_frame: 0,
                max_gap: 0,
                scale: -1.0,
                data_start_block: 0,
                analog_samples_per_frame: 0,
                frame_rate_hz: points.rate_hz as f32,
                long_event_labels: false,
                events: Vec::new(),
            },
            parameters: Parameters::default(),
            frames,
            camera_masks: vec![0; frames * markers],
            points,
            analog: Analog::default(),
            events: Vec::new(),
            force_platforms: Vec::new(),
            warnings: Vec::new(),
        }
    }
}

pub(crate) fn err_syntax(at: Location, message: String) -> Error {
    Error::Syntax {
        format: Format::C3d,
        at,
        message,
    }
}

pub(crate) fn err_truncated(at: usize, what: &str, needed: usize, available: usize) -> Error {
    Error::Truncated {
        format: Format::C3d,
        at: Location::Byte(at as u64),
        what: what.to_string(),
        needed: needed as u64,
        available: available as u64,
    }
}

pub(crate) fn param_loc(group: &str, name: &str) -> Location {
    Location::Parameter {
        group: group.to_string(),
        name: name.to_string(),
    }
}
