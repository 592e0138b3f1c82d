//! Ground contacts from one lower-trunk IMU at the boundary (`fewimu-contacts`): typed
//! arrays in, per-frame foot states, steps and the signals to plot out.
//!
//! Foot states cross as `Uint8Array`s of `FootState`'s `u8` values: 0 unreliable,
//! 1 contact (on the ground), 2 no contact (swing). A reference's states use the same
//! numbers, 0 meaning "not labelled". Feet are 0 left, 1 right. Sample indices are
//! frames of the input (`Uint32Array`).

use crate::files::JsImu;
use crate::js::object;
use crate::js_error;
use fewimu_contacts::causal::{detect_causal, CausalDetector, CausalParams};
use fewimu_contacts::dissertation::{self, DissertationParams};
use fewimu_contacts::eval::{self, Reference};
use fewimu_contacts::gait::{self, GaitParams};
use fewimu_contacts::stream::{StreamUpdate, StreamingDetector};
use fewimu_contacts::trunk::body_signals;
use fewimu_contacts::{Contacts, Foot, FootState, ReassignParams, Reassigned, TrunkImu};
use wasm_bindgen::prelude::*;

fn states_u8(v: &[FootState]) -> Vec<u8> {
    v.iter().map(|s| *s as u8).collect()
}

fn foot_u8(f: Foot) -> u8 {
    match f {
        Foot::Left => 0,
        Foot::Right => 1,
    }
}

fn to_f32(v: &[f64]) -> Vec<f32> {
    v.iter().map(|&x| x as f32).collect()
}

/// The sensor-frame forward axis from the caller's three numbers (default `+z`, the
/// Mobilise-D convention).
fn forward_axis(function: &str, axis: Option<Vec<f32>>) -> Result<[f32; 3], JsError> {
    match axis {
        None => Ok(GaitParams::default().forward_axis),
        Some(v) => <[f32; 3]>::try_from(v.as_slice()).map_err(|_| {
            js_error(
                function,
                format!(
                    "forwardAxis must be 3 numbers (x, y, z in the sensor frame), got {}",
                    v.len()
                ),
            )
        }),
    }
}

/// The two detectors.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Method {
    Gait,
    Causal,
    Dissertation,
}

impl Method {
    fn parse(function: &str, name: Option<String>) -> Result<Self, JsError> {
        match name.as_deref().unwrap_or("gait") {
            "gait" => Ok(Method::Gait),
            "causal" => Ok(Method::Causal),
            "dissertation" => Ok(Method::Dissertation),
            other => Err(js_error(
                function,
                format!("method must be 'gait', 'causal' or 'dissertation', got '{other}'"),
            )),
        }
    }

    fn name(self) -> &'static str {
        match self {
            Method::Gait => "gait",
            Method::Causal => "causal",
            Method::Dissertation => "dissertation",
        }
    }
}

#[wasm_bindgen(typescript_custom_section)]
const TS: &str = r#"
/** The frames that became final: per-frame foot states (0 unreliable, 1 ground, 2 air) from `firstFrame`, and the steps (initial contact, end, foot 0 left / 1 right / 2 unknown). */
export interface ContactUpdate { firstFrame: number; left: Uint8Array; right: Uint8Array; stepIc: Uint32Array; stepEnd: Uint32Array; stepFoot: Uint8Array; /** The other foot's final contact (toe-off) per step, −1 where assumed. */ stepFc: Int32Array }
/** Detected contacts scored against a reference (`fewimu contacts eval`); `medianTimingErrorS` is NaN without matches. */
export interface ContactMetrics { stepsDetectedPct: number; lrClassifiedPct: number; leftFramesPct: number; rightFramesPct: number; icPrecision: number; icRecall: number; icF1_500ms: number; icPrecision_100ms: number; icRecall_100ms: number; icF1_100ms: number; medianTimingErrorS: number; reliableFramesPct: number; detected: number; reference: number }
"#;

/// Refuses an interleaved x, y, z channel `v` (`name`) with an axis of no value at all: a
/// channel without a single value is no gap, and the error says so plainly.
pub(crate) fn refuse_an_empty_axis(function: &str, name: &str, v: &[f32]) -> Result<(), JsError> {
    match (0..3).find(|&k| v.len() >= 3 && v.iter().skip(k).step_by(3).all(|x| x.is_nan())) {
        Some(axis) => Err(js_error(
            function,
            format!(
                "the {name}'s {} axis has no value at all (every sample is NaN)",
                ["x", "y", "z"][axis]
            ),
        )),
        None => Ok(()),
    }
}

/// Fills the gaps (NaN) of an interleaved x, y, z channel (`name`) by linear
/// interpolation; how many values were filled.
pub(crate) fn fill_gaps(function: &str, name: &str, v: &mut [f32]) -> Result<usize, JsError> {
    fewimu_signal::interpolate_gaps(v, 3).map_err(|e| js_error(function, format!("{name}: {e}")))
}

/// A lower-trunk recording ready for the detectors: interleaved x, y, z acceleration
/// (m/s²) and angular velocity (rad/s), gaps filled by linear interpolation.
#[wasm_bindgen(js_name = TrunkRecording)]
pub struct JsTrunk {
    rate_hz: f64,
    acc: Vec<f32>,
    gyr: Vec<f32>,
    filled: usize,
}

#[wasm_bindgen(js_class = TrunkRecording)]
impl JsTrunk {
    /// A recording from your own arrays; NaN values (gaps) are filled by linear
    /// interpolation per channel (the nearest value held at the ends).
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(js_name = rateHz)] rate_hz: f64,
        #[wasm_bindgen(js_name = accXyzMps2)] acc_xyz_mps2: Vec<f32>,
        #[wasm_bindgen(js_name = gyrXyzRadps)] gyr_xyz_radps: Vec<f32>,
    ) -> Result<JsTrunk, JsError> {
        Self::filled("TrunkRecording", rate_hz, acc_xyz_mps2, gyr_xyz_radps)
    }

    fn filled(
        function: &str,
        rate_hz: f64,
        mut acc: Vec<f32>,
        mut gyr: Vec<f32>,
    ) -> Result<JsTrunk, JsError> {
        let mut filled = 0;
        for (name, v) in [("acceleration", &acc), ("gyroscope", &gyr)] {
            refuse_an_empty_axis(function, name, v)?;
        }
        for (name, v) in [("acceleration", &mut acc), ("gyroscope", &mut gyr)] {
            filled += fill_gaps(function, name, v)?;
        }
        Ok(JsTrunk {
            rate_hz,
            acc,
            gyr,
            filled,
        })
    }

    /// Sampling rate, Hz.
    #[wasm_bindgen(getter, js_name = rateHz)]
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }
    /// Number of samples.
    #[wasm_bindgen(getter)]
    pub fn samples(&self) -> usize {
        self.acc.len() / 3
    }
    /// Interleaved x, y, z acceleration, m/s² (`samples × 3`).
    #[wasm_bindgen(getter)]
    pub fn acc(&self) -> Vec<f32> {
        self.acc.clone()
    }
    /// Interleaved x, y, z angular velocity, rad/s (`samples × 3`).
    #[wasm_bindgen(getter)]
    pub fn gyr(&self) -> Vec<f32> {
        self.gyr.clone()
    }
    /// Values that were gaps (NaN) and are now interpolated.
    #[wasm_bindgen(getter, js_name = filledValues)]
    pub fn filled_values(&self) -> usize {
        self.filled
    }
}

/// The acceleration and gyroscope of a read IMU file (`readImu`), gaps filled — what
/// `fewimu contacts detect` feeds its detectors.
#[wasm_bindgen(js_name = trunkOfImu)]
pub fn trunk_of_imu(recording: &JsImu) -> Result<JsTrunk, JsError> {
    const F: &str = "trunkOfImu";
    let (acc, gyr) = recording.acc_gyr(F, "left/right needs the trunk's angular velocity")?;
    JsTrunk::filled(F, recording.0.rate_hz, acc, gyr)
}

/// Contacts detected in a trunk recording, with the signals behind them.
#[wasm_bindgen(js_name = Contacts)]
pub struct JsContacts {
    method: Method,
    contacts: Contacts,
    vertical: Vec<f32>,
    score: Vec<f32>,
    preprocessed: Vec<f32>,
    analysis_rate_hz: f64,
    points: Reassigned,
}

#[wasm_bindgen(js_class = Contacts)]
impl JsContacts {
    /// `"gait"` or `"dissertation"`.
    #[wasm_bindgen(getter)]
    pub fn method(&self) -> String {
        self.method.name().to_owned()
    }
    /// Rate of the frames, Hz (the input's).
    #[wasm_bindgen(getter, js_name = rateHz)]
    pub fn rate_hz(&self) -> f64 {
        self.contacts.rate_hz
    }
    /// Number of frames.
    #[wasm_bindgen(getter)]
    pub fn frames(&self) -> usize {
        self.contacts.frames()
    }
    /// Left-foot state per frame: 0 unreliable, 1 contact, 2 swing.
    #[wasm_bindgen(getter)]
    pub fn left(&self) -> Vec<u8> {
        states_u8(&self.contacts.left)
    }
    /// Right-foot state per frame: 0 unreliable, 1 contact, 2 swing.
    #[wasm_bindgen(getter)]
    pub fn right(&self) -> Vec<u8> {
        states_u8(&self.contacts.right)
    }
    /// 1 where the wearer stands still (both feet down), else 0.
    #[wasm_bindgen(getter)]
    pub fn stationary(&self) -> Vec<u8> {
        self.contacts
            .stationary
            .iter()
            .map(|&s| u8::from(s))
            .collect()
    }
    /// Number of steps.
    #[wasm_bindgen(getter)]
    pub fn steps(&self) -> usize {
        self.contacts.steps.len()
    }
    /// Frame of each step's initial contact.
    #[wasm_bindgen(getter, js_name = stepIc)]
    pub fn step_ic(&self) -> Vec<u32> {
        self.contacts.steps.iter().map(|s| s.ic as u32).collect()
    }
    /// Frame where each step ends (exclusive; equal to `stepIc` for a bout's last step).
    #[wasm_bindgen(getter, js_name = stepEnd)]
    pub fn step_end(&self) -> Vec<u32> {
        self.contacts.steps.iter().map(|s| s.end as u32).collect()
    }
    /// The striking foot of each step: 0 left, 1 right.
    #[wasm_bindgen(getter, js_name = stepFoot)]
    pub fn step_foot(&self) -> Vec<u8> {
        self.contacts
            .steps
            .iter()
            .map(|s| foot_u8(s.foot))
            .collect()
    }
    /// The other foot's final contact (toe-off) in each step, −1 where the method
    /// assumes it (all but `'causal'`).
    #[wasm_bindgen(getter, js_name = stepFc)]
    pub fn step_fc(&self) -> Vec<i32> {
        self.contacts
            .steps
            .iter()
            .map(|s| s.fc.map_or(-1, |f| f as i32))
            .collect()
    }
    /// Each step's detector score (larger is surer).
    #[wasm_bindgen(getter, js_name = stepScore)]
    pub fn step_score(&self) -> Vec<f32> {
        self.contacts.steps.iter().map(|s| s.score as f32).collect()
    }
    /// The initial contacts that open a reliable step.
    #[wasm_bindgen(getter, js_name = keyFrames)]
    pub fn key_frames(&self) -> Vec<u32> {
        self.contacts.key_frames.iter().map(|&k| k as u32).collect()
    }
    /// Share of frames where both feet are reliable, 0–1.
    #[wasm_bindgen(getter, js_name = reliableShare)]
    pub fn reliable_share(&self) -> f64 {
        self.contacts.reliable_share()
    }
    /// Steps per minute while walking: 60 × the reliable steps (those with a next
    /// contact in their bout) / their summed duration; NaN without one.
    #[wasm_bindgen(getter, js_name = cadenceStepsPerMin)]
    pub fn cadence_steps_per_min(&self) -> f64 {
        let reliable = self.contacts.steps.iter().filter(|s| s.end > s.ic);
        let (n, frames) = reliable.fold((0usize, 0usize), |(n, f), s| (n + 1, f + s.end - s.ic));
        if n == 0 {
            f64::NAN
        } else {
            60.0 * n as f64 / (frames as f64 / self.contacts.rate_hz)
        }
    }
    /// Dynamic vertical acceleration per frame, m/s² (up positive; the vertical is
    /// estimated from gravity, see the contacts crate's body frame).
    #[wasm_bindgen(getter)]
    pub fn vertical(&self) -> Vec<f32> {
        self.vertical.clone()
    }
    /// The step detector's initial-contact score per frame (`gait` only; else empty).
    #[wasm_bindgen(getter)]
    pub fn score(&self) -> Vec<f32> {
        self.score.clone()
    }
    /// The pre-processed `â = ‖a‖ − g` at `preprocessedRateHz` (`dissertation` only).
    #[wasm_bindgen(getter)]
    pub fn preprocessed(&self) -> Vec<f32> {
        self.preprocessed.clone()
    }
    /// Rate of `preprocessed`, Hz (25).
    #[wasm_bindgen(getter, js_name = preprocessedRateHz)]
    pub fn preprocessed_rate_hz(&self) -> f64 {
        self.analysis_rate_hz
    }
    /// Reassigned time of each spectrogram point, s (`dissertation` only; see
    /// `reassignedSpectrogram` for any method).
    #[wasm_bindgen(getter, js_name = reassignedTimesS)]
    pub fn reassigned_times_s(&self) -> Vec<f32> {
        self.points.times_s.clone()
    }
    /// Reassigned frequency of each point, Hz.
    #[wasm_bindgen(getter, js_name = reassignedFreqsHz)]
    pub fn reassigned_freqs_hz(&self) -> Vec<f32> {
        self.points.freqs_hz.clone()
    }
    /// Intensity of each point, dB relative to the strongest.
    #[wasm_bindgen(getter, js_name = reassignedIntensitiesDb)]
    pub fn reassigned_intensities_db(&self) -> Vec<f32> {
        self.points.intensities_db.clone()
    }
}

/// Detects ground contacts in a lower-trunk recording: `rateHz` 20–2000, interleaved x,
/// y, z acceleration in m/s² (gravity included) and angular velocity in rad/s of equal
/// length, at least 3 s, every value finite (fill gaps first, e.g. with
/// `TrunkRecording`); `method` `"gait"` (default) or `"dissertation"`; `forwardAxis`
/// the sensor-frame axis pointing forward (default `[0, 0, 1]`, Mobilise-D; `[0, 0, -1]`
/// for an Xsens MTw flat on the lower back).
#[wasm_bindgen(js_name = detectContacts)]
pub fn detect_contacts(
    #[wasm_bindgen(js_name = rateHz)] rate_hz: f64,
    #[wasm_bindgen(js_name = accXyzMps2)] acc_xyz_mps2: &[f32],
    #[wasm_bindgen(js_name = gyrXyzRadps)] gyr_xyz_radps: &[f32],
    method: Option<String>,
    #[wasm_bindgen(js_name = forwardAxis)] forward_axis_xyz: Option<Vec<f32>>,
) -> Result<JsContacts, JsError> {
    const F: &str = "detectContacts";
    let method = Method::parse(F, method)?;
    let forward = forward_axis(F, forward_axis_xyz)?;
    let fail = |e| js_error(F, e);
    let imu = TrunkImu::new(rate_hz, acc_xyz_mps2, gyr_xyz_radps).map_err(fail)?;
    match method {
        Method::Gait => {
            let p = GaitParams {
                forward_axis: forward,
                ..GaitParams::default()
            };
            p.check().map_err(fail)?;
            let (contacts, trace) = gait::detect_traced(&imu, &p).map_err(fail)?;
            Ok(JsContacts {
                method,
                contacts,
                vertical: to_f32(&trace.body.vertical_mps2),
                score: to_f32(&trace.score),
                preprocessed: Vec::new(),
                analysis_rate_hz: DissertationParams::default().analysis_rate_hz,
                points: Reassigned::default(),
            })
        }
        Method::Causal => {
            let p = CausalParams {
                forward_axis: forward,
                ..CausalParams::default()
            };
            let contacts = detect_causal(&imu, &p).map_err(fail)?;
            let body = body_signals(&imu, forward, GaitParams::default().gravity_window_s);
            Ok(JsContacts {
                method,
                contacts,
                vertical: to_f32(&body.vertical_mps2),
                score: Vec::new(),
                preprocessed: Vec::new(),
                analysis_rate_hz: DissertationParams::default().analysis_rate_hz,
                points: Reassigned::default(),
            })
        }
        Method::Dissertation => {
            let p = DissertationParams {
                forward_axis: forward,
                ..DissertationParams::default()
            };
            // The dissertation's method uses the forward axis only for the body frame:
            // the same check as the step detector's.
            GaitParams {
                forward_axis: forward,
                ..GaitParams::default()
            }
            .check()
            .map_err(fail)?;
            let (contacts, trace) = dissertation::detect_traced(&imu, &p).map_err(fail)?;
            let body = body_signals(&imu, forward, p.gravity_window_s);
            Ok(JsContacts {
                method,
                contacts,
                vertical: to_f32(&body.vertical_mps2),
                score: Vec::new(),
                preprocessed: trace.preprocessed,
                analysis_rate_hz: p.analysis_rate_hz,
                points: trace.points,
            })
        }
    }
}

/// The reassigned spectrogram of a recording's acceleration (Fig. 3.3 of the
/// dissertation), as the dissertation's method computes it.
#[wasm_bindgen(js_name = ReassignedSpectrogram)]
pub struct JsSpectrogram {
    preprocessed: Vec<f32>,
    rate_hz: f64,
    points: Reassigned,
}

#[wasm_bindgen(js_class = ReassignedSpectrogram)]
impl JsSpectrogram {
    /// The pre-processed `â = ‖a‖ − g`, m/s², at `rateHz`.
    #[wasm_bindgen(getter)]
    pub fn preprocessed(&self) -> Vec<f32> {
        self.preprocessed.clone()
    }
    /// Rate of `preprocessed` (the analysis rate, 25 Hz).
    #[wasm_bindgen(getter, js_name = rateHz)]
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }
    /// Number of STFT frames.
    #[wasm_bindgen(getter)]
    pub fn frames(&self) -> usize {
        self.points.frames
    }
    /// Number of points.
    #[wasm_bindgen(getter)]
    pub fn points(&self) -> usize {
        self.points.len()
    }
    /// Reassigned time of each point, s from the recording's start.
    #[wasm_bindgen(getter, js_name = timesS)]
    pub fn times_s(&self) -> Vec<f32> {
        self.points.times_s.clone()
    }
    /// Reassigned frequency of each point, Hz.
    #[wasm_bindgen(getter, js_name = freqsHz)]
    pub fn freqs_hz(&self) -> Vec<f32> {
        self.points.freqs_hz.clone()
    }
    /// Intensity of each point, dB relative to the strongest (≥ `floorDb`).
    #[wasm_bindgen(getter, js_name = intensitiesDb)]
    pub fn intensities_db(&self) -> Vec<f32> {
        self.points.intensities_db.clone()
    }
}

/// The reassigned spectrogram of interleaved x, y, z acceleration (m/s²) sampled at
/// `rateHz`: the dissertation's pre-processing (25 Hz, moving average over 5, ‖a‖ − g),
/// then the reassignment (25-sample Hann window, hop 1, FFT 512) keeping the points within
/// `floorDb` (default −20, the dissertation method's) of the strongest.
#[wasm_bindgen(js_name = reassignedSpectrogram)]
pub fn reassigned_spectrogram(
    #[wasm_bindgen(js_name = rateHz)] rate_hz: f64,
    #[wasm_bindgen(js_name = accXyzMps2)] acc_xyz_mps2: &[f32],
    #[wasm_bindgen(js_name = floorDb)] floor_db: Option<f32>,
) -> Result<JsSpectrogram, JsError> {
    const F: &str = "reassignedSpectrogram";
    let d = DissertationParams::default();
    let pre = fewimu_signal::PreprocessParams {
        rate_out_hz: d.analysis_rate_hz,
        window: d.smooth_window,
        ..fewimu_signal::PreprocessParams::new(rate_hz)
    };
    let preprocessed =
        fewimu_signal::preprocess_acc(acc_xyz_mps2, pre).map_err(|e| js_error(F, e))?;
    let reassigner = ReassignParams {
        window: d.window,
        hop: d.hop,
        fft_len: d.fft_len,
        floor_db: floor_db.unwrap_or(d.floor_db),
        ..ReassignParams::new(d.analysis_rate_hz)
    }
    .check()
    .map_err(|e| js_error(F, e))?;
    let points = reassigner
        .process(&preprocessed)
        .map_err(|e| js_error(F, e))?;
    Ok(JsSpectrogram {
        preprocessed,
        rate_hz: d.analysis_rate_hz,
        points,
    })
}

/// A trial's reference (ground truth) on the frames of its recording.
#[wasm_bindgen(js_name = ContactReference)]
pub struct JsReference(Reference);

fn reference_states(v: &[Option<bool>]) -> Vec<u8> {
    v.iter()
        .map(|s| match s {
            None => 0,
            Some(true) => FootState::Contact as u8,
            Some(false) => FootState::NoContact as u8,
        })
        .collect()
}

#[wasm_bindgen(js_class = ContactReference)]
impl JsReference {
    /// Number of frames.
    #[wasm_bindgen(getter)]
    pub fn frames(&self) -> usize {
        self.0.left.len()
    }
    /// Left-foot reference per frame: 0 not labelled, 1 contact, 2 swing.
    #[wasm_bindgen(getter)]
    pub fn left(&self) -> Vec<u8> {
        reference_states(&self.0.left)
    }
    /// Right-foot reference per frame: 0 not labelled, 1 contact, 2 swing.
    #[wasm_bindgen(getter)]
    pub fn right(&self) -> Vec<u8> {
        reference_states(&self.0.right)
    }
    /// Frame of each reference initial contact.
    #[wasm_bindgen(getter, js_name = icFrames)]
    pub fn ic_frames(&self) -> Vec<f64> {
        self.0.ics.iter().map(|r| r.0).collect()
    }
    /// Foot of each reference initial contact: 0 left, 1 right.
    #[wasm_bindgen(getter, js_name = icFoot)]
    pub fn ic_foot(&self) -> Vec<u8> {
        self.0.ics.iter().map(|r| foot_u8(r.1)).collect()
    }
    /// Evaluation regions as `[start, end]` frame pairs (inclusive), flattened.
    #[wasm_bindgen(getter)]
    pub fn regions(&self) -> Vec<u32> {
        self.0
            .regions
            .iter()
            .flat_map(|&(a, b)| [a as u32, b as u32])
            .collect()
    }
}

/// The reference of a Voisard et al. trial from its `<subject>-<trial>.json` labels
/// (`TrialBoundaries` and each foot's swing intervals; bare `NaN`s accepted) on a
/// recording of `frames` frames: as `fewimu contacts eval --dataset voisard` reads it.
/// `labelsJson` is the label file's text as it is on disk (so text on purpose).
#[wasm_bindgen(js_name = voisardReference)]
pub fn voisard_reference(
    #[wasm_bindgen(js_name = labelsJson)] labels_json: &str,
    frames: usize,
) -> Result<JsReference, JsError> {
    const F: &str = "voisardReference";
    // The one Voisard layout (`fewimu_motiondb::datasets::voisard`), its causes worded
    // as this export always said them.
    fewimu_motiondb::datasets::voisard::contacts_reference_of(labels_json.as_bytes(), frames)
        .map(JsReference)
        .map_err(|e| {
            let c = e.cause.as_str();
            let msg = match (c.strip_prefix("not JSON"), c.strip_prefix("no ")) {
                (Some(rest), _) => format!("the labels are not JSON{rest}"),
                (None, Some(rest)) => format!("the labels have no {rest}"),
                _ => c.to_owned(),
            };
            js_error(F, msg)
        })
}

/// Scores detected contacts against a reference with the metrics of
/// `fewimu contacts eval` (`fewimu_contacts::eval`): an object of `stepsDetectedPct`,
/// `lrClassifiedPct`, `leftFramesPct`, `rightFramesPct`, `icPrecision`, `icRecall`,
/// `icF1_500ms`, `icPrecision_100ms`, `icRecall_100ms`, `icF1_100ms`,
/// `medianTimingErrorS` (NaN without matches), `reliableFramesPct`, `detected`,
/// `reference`.
#[wasm_bindgen(js_name = evaluateContacts, unchecked_return_type = "ContactMetrics")]
pub fn evaluate_contacts(
    contacts: &JsContacts,
    reference: &JsReference,
) -> Result<JsValue, JsError> {
    if reference.frames() != contacts.frames() {
        return Err(js_error(
            "evaluateContacts",
            format!(
                "the reference has {} frames but the contacts {}: they must describe the same recording",
                reference.frames(),
                contacts.frames()
            ),
        ));
    }
    let m = eval::score(&contacts.contacts, &reference.0).metrics();
    Ok(object(&[
        ("stepsDetectedPct", m.steps_detected_pct.into()),
        ("lrClassifiedPct", m.lr_classified_pct.into()),
        ("leftFramesPct", m.left_frames_pct.into()),
        ("rightFramesPct", m.right_frames_pct.into()),
        ("icPrecision", m.ic_precision.into()),
        ("icRecall", m.ic_recall.into()),
        ("icF1_500ms", m.ic_f1_500ms.into()),
        ("icPrecision_100ms", m.ic_precision_100ms.into()),
        ("icRecall_100ms", m.ic_recall_100ms.into()),
        ("icF1_100ms", m.ic_f1_100ms.into()),
        ("medianTimingErrorS", m.median_timing_error_s.into()),
        ("reliableFramesPct", m.reliable_frames_pct.into()),
        ("detected", (m.detected as f64).into()),
        ("reference", (m.reference as f64).into()),
    ]))
}

/// The contact detector fed as samples arrive (live sensors): push chunks, get the
/// frames whose states are final. `'causal'` (the default): final `latencyS` (0.23 s at
/// 100 Hz) after each frame, final contacts detected — exactly
/// `detectContacts(…, 'causal', …)`; `'offline'`: the step detector's batch states
/// (`detectContacts(…, 'gait', …)`), final after 7.2 s.
#[wasm_bindgen(js_name = ContactStream)]
pub struct JsContactStream(Detector);

enum Detector {
    Offline(Box<StreamingDetector>),
    Causal(Box<CausalDetector>),
}

fn update_object(u: StreamUpdate) -> JsValue {
    let ic: Vec<u32> = u.steps.iter().map(|s| s.ic as u32).collect();
    let end: Vec<u32> = u.steps.iter().map(|s| s.end as u32).collect();
    let foot: Vec<u8> = u.steps.iter().map(|s| foot_u8(s.foot)).collect();
    let fc: Vec<i32> = u
        .steps
        .iter()
        .map(|s| s.fc.map_or(-1, |f| f as i32))
        .collect();
    object(&[
        ("firstFrame", (u.first_frame as f64).into()),
        (
            "left",
            js_sys::Uint8Array::from(&states_u8(&u.left)[..]).into(),
        ),
        (
            "right",
            js_sys::Uint8Array::from(&states_u8(&u.right)[..]).into(),
        ),
        ("stepIc", js_sys::Uint32Array::from(&ic[..]).into()),
        ("stepEnd", js_sys::Uint32Array::from(&end[..]).into()),
        ("stepFoot", js_sys::Uint8Array::from(&foot[..]).into()),
        ("stepFc", js_sys::Int32Array::from(&fc[..]).into()),
    ])
}

#[wasm_bindgen(js_class = ContactStream)]
impl JsContactStream {
    /// A streaming detector for a sensor sampled at `rateHz` (20–2000) worn with
    /// `forwardAxis` forward (default `[0, 0, 1]`); `mode` `'causal'` (default) or
    /// `'offline'`.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(js_name = rateHz)] rate_hz: f64,
        #[wasm_bindgen(js_name = forwardAxis)] forward_axis_xyz: Option<Vec<f32>>,
        mode: Option<String>,
    ) -> Result<JsContactStream, JsError> {
        const F: &str = "ContactStream";
        let forward = forward_axis(F, forward_axis_xyz)?;
        let fail = |e| js_error(F, e);
        match mode.as_deref().unwrap_or("causal") {
            "causal" => CausalDetector::new(
                rate_hz,
                CausalParams {
                    forward_axis: forward,
                    ..CausalParams::default()
                },
            )
            .map(|d| JsContactStream(Detector::Causal(Box::new(d))))
            .map_err(fail),
            "offline" => StreamingDetector::new(
                rate_hz,
                GaitParams {
                    forward_axis: forward,
                    ..GaitParams::default()
                },
            )
            .map(|d| JsContactStream(Detector::Offline(Box::new(d))))
            .map_err(fail),
            other => Err(js_error(
                F,
                format!("mode must be 'causal' or 'offline', got '{other}'"),
            )),
        }
    }

    /// Pushes interleaved x, y, z samples (acceleration m/s², angular velocity rad/s);
    /// returns `{firstFrame, left, right, stepIc, stepEnd, stepFoot, stepFc}` for the
    /// frames that became final (often none) and the steps completed. A bad chunk is
    /// refused whole.
    #[wasm_bindgen(unchecked_return_type = "ContactUpdate")]
    pub fn push(
        &mut self,
        #[wasm_bindgen(js_name = accXyzMps2)] acc_xyz_mps2: &[f32],
        #[wasm_bindgen(js_name = gyrXyzRadps)] gyr_xyz_radps: &[f32],
    ) -> Result<JsValue, JsError> {
        let fail = |e| js_error("ContactStream.push", e);
        match &mut self.0 {
            Detector::Offline(d) => d.push(acc_xyz_mps2, gyr_xyz_radps).map(update_object),
            Detector::Causal(d) => d.push(acc_xyz_mps2, gyr_xyz_radps).map(update_object),
        }
        .map_err(fail)
    }

    /// Ends the stream: every remaining frame becomes final.
    #[wasm_bindgen(unchecked_return_type = "ContactUpdate")]
    pub fn finish(&mut self) -> Result<JsValue, JsError> {
        let fail = |e| js_error("ContactStream.finish", e);
        match &mut self.0 {
            Detector::Offline(d) => d.finish().map(update_object),
            Detector::Causal(d) => d.finish().map(update_object),
        }
        .map_err(fail)
    }

    /// How much later input a frame waits for, s.
    #[wasm_bindgen(getter, js_name = latencyS)]
    pub fn latency_s(&self) -> f64 {
        match &self.0 {
            Detector::Offline(d) => d.latency_s(),
            Detector::Causal(d) => d.latency_s(),
        }
    }

    /// Samples pushed so far.
    #[wasm_bindgen(getter)]
    pub fn samples(&self) -> usize {
        match &self.0 {
            Detector::Offline(d) => d.samples(),
            Detector::Causal(d) => d.samples(),
        }
    }

    /// Frames handed out so far.
    #[wasm_bindgen(getter, js_name = finalFrames)]
    pub fn final_frames(&self) -> usize {
        match &self.0 {
            Detector::Offline(d) => d.final_frames(),
            Detector::Causal(d) => d.final_frames(),
        }
    }
}
