//! Marker trajectories (C3D points, TRC markers), in the file's units and axes.

/// A set of labelled 3-D marker trajectories.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerData {
    /// Marker labels, one per marker, in file order (trimmed).
    pub labels: Vec<String>,
    /// Frame rate, Hz.
    pub rate_hz: f64,
    /// Number of the first frame as the file counts it (C3D header word 4, TRC `Frame#`).
    pub first_frame: i64,
    /// Length unit of `positions` as declared by the file (`mm`, `m`, …).
    pub units: String,
    /// `frames × markers × 3` positions in `units`; NaN where a marker is invalid or
    /// missing in that frame.
    pub positions: Vec<f32>,
    /// `frames × markers`: residual (≥ 0) where the file gives one, −1 where the point is
    /// invalid; 0 where the format has no residuals.
    pub residuals: Vec<f32>,
}

impl MarkerData {
    /// Number of frames.
    pub fn frames(&self) -> usize {
        if self.labels.is_empty() {
            0
        } else {
            self.positions.len() / (3 * self.labels.len())
        }
    }

    /// Position of `marker` at `frame` (0-based), in `units`.
    pub fn position(&self, frame: usize, marker: usize) -> [f32; 3] {
        let i = (frame * self.labels.len() + marker) * 3;
        [
            self.positions[i],
            self.positions[i + 1],
            self.positions[i + 2],
        ]
    }

    /// Index of the marker labelled `label` (exact match after trimming).
    pub fn index_of(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }

    /// Factor that converts `units` to metres, if the unit is known.
    pub fn metres_per_unit(&self) -> Option<f64> {
        length_unit_m(&self.units)
    }
}

/// Metres per unit for the length units motion files use.
pub fn length_unit_m(unit: &str) -> Option<f64> {
    match unit.trim().to_ascii_lowercase().as_str() {
        "mm" | "millimeter" | "millimeters" | "millimetre" | "millimetres" => Some(0.001),
        "cm" | "centimeter" | "centimeters" | "centimetre" | "centimetres" => Some(0.01),
        "m" | "meter" | "meters" | "metre" | "metres" => Some(1.0),
        "in" | "inch" | "inches" => Some(0.0254),
        _ => None,
    }
}
