//! Inertial recordings from text exports, in SI units on a rebuilt timeline.

/// What a channel measures; decides its SI unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Specific force, m/s².
    Acceleration,
    /// Angular velocity, rad/s.
    AngularVelocity,
    /// Magnetic field, in the file's unit (often arbitrary, normalised to Earth's field).
    MagneticField,
    /// Orientation component (quaternion or rotation-matrix entry), dimensionless.
    Orientation,
    /// Anything else (temperature, light, pressure, button…), in the file's unit.
    Other,
}

/// One channel of an [`ImuRecording`].
#[derive(Debug, Clone, PartialEq)]
pub struct ImuChannel {
    /// Name as the file gives it (`Acc_X`, `x`, `acc_x_g`, …).
    pub name: String,
    /// What it measures.
    pub quantity: Quantity,
    /// Unit of the values in [`ImuRecording::data`] after conversion (`m/s^2`, `rad/s`, or
    /// the file's own unit for `MagneticField` / `Other`).
    pub unit: String,
}

/// A gap in the timeline: samples the device counted but the file does not contain
/// (dropped wireless packets). Never silently skipped: the recording is rebuilt on the
/// counter and the gap's rows are NaN.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Gap {
    /// Index (0-based, on the rebuilt timeline) of the first missing sample.
    pub start: usize,
    /// Number of missing samples.
    pub missing: usize,
    /// 1-based line of the file after which the gap occurs.
    pub after_line: usize,
}

/// A recording of one IMU.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuRecording {
    /// Sensor identifier where the file gives one (Xsens device id, GENEActiv serial).
    pub sensor_id: Option<String>,
    /// Sampling rate, Hz (declared by the file or given by the caller).
    pub rate_hz: f64,
    /// The channels, in column order.
    pub channels: Vec<ImuChannel>,
    /// `samples × channels`, row-major, in each channel's `unit`; NaN in gaps.
    pub data: Vec<f32>,
    /// Time of each sample from the first, seconds (on the rebuilt timeline).
    pub time_s: Vec<f64>,
    /// The device's packet counter per sample, where the file has one (gaps included:
    /// the counter continues through them).
    pub packet_counter: Option<Vec<u64>>,
    /// Gaps found in the packet counter.
    pub gaps: Vec<Gap>,
    /// Header facts as key/value pairs, in file order (`Update Rate`, `Device Type`, …).
    pub metadata: Vec<(String, String)>,
    /// Things a user should know that did not stop the read (e.g. a wrapped counter).
    pub warnings: Vec<String>,
}

impl ImuRecording {
    /// Number of samples (including gap rows).
    pub fn samples(&self) -> usize {
        if self.channels.is_empty() {
            0
        } else {
            self.data.len() / self.channels.len()
        }
    }

    /// Index of the channel called `name`.
    pub fn channel(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c.name == name)
    }

    /// The three acceleration channels (x, y, z order as the file lists them), if present.
    pub fn acceleration_channels(&self) -> Option<[usize; 3]> {
        let idx: Vec<usize> = self
            .channels
            .iter()
            .enumerate()
            .filter(|(_, c)| c.quantity == Quantity::Acceleration)
            .map(|(i, _)| i)
            .collect();
        idx.try_into().ok()
    }

    /// The three angular-velocity channels, if present.
    pub fn gyroscope_channels(&self) -> Option<[usize; 3]> {
        let idx: Vec<usize> = self
            .channels
            .iter()
            .enumerate()
            .filter(|(_, c)| c.quantity == Quantity::AngularVelocity)
            .map(|(i, _)| i)
            .collect();
        idx.try_into().ok()
    }

    /// Interleaved `x, y, z` values of three channels, `samples × 3`.
    pub fn xyz(&self, channels: [usize; 3]) -> Vec<f32> {
        let n = self.channels.len();
        self.data
            .chunks_exact(n)
            .flat_map(|row| channels.map(|c| row[c]))
            .collect()
    }
}

/// Standard gravity, m/s², for files that give acceleration in g.
pub const G_MPS2: f64 = 9.806_65;
