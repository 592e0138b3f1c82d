//! Gender, height and age from single walking steps at the boundary
//! (`fewimu-biometrics`, dissertation ch. 4): typed arrays in, steps, features,
//! evaluations and per-step predictions out.
//!
//! Steps cross as `Uint32Array`s of `[start, end)` sample pairs, flattened; features as
//! `Float64Array`s of `steps × 56` (the order of `featureNames()`). Demographics cross as
//! three arrays indexed by a table's subject numbers: gender `Int8Array` (0 female,
//! 1 male, −1 unknown), height in cm and age in years `Float64Array` (NaN unknown).
//! Task names are the crate's (`gender`, `height`, `age`, `height_female`, …,
//! `height_cm`, `age_years`); feature sets `all`, `acc`, `gyr`; validations `10fold`,
//! `subject`. Every error is a JS `Error` whose message starts with the export's name.

use crate::db::{SqlJsDatabase, SqlJsEngine};
use crate::files::JsImu;
use crate::js::object;
use crate::js_error;
use fewimu_biometrics::features::column_name;
use fewimu_biometrics::gait::GAIT_FEATURES;
use fewimu_biometrics::model::{
    feature_set_name, female_probability, parse_feature_set, MODEL_TASKS,
};
use fewimu_biometrics::stats::MIN_TRAINING_SUBJECTS;
use fewimu_biometrics::{
    evaluate, step_features as crate_step_features, Demographics, FeatureSet, ForestParams, Gender,
    Model, Recording, SegmentParams, Segmentation, StepTable, Task, Validation, FEATURE_NAMES,
};
use js_sys::{Array, Float32Array, Float64Array, Uint32Array};
use wasm_bindgen::prelude::*;

/// Features per step.
const FEATURES: usize = 56;
/// Largest forest a caller may ask for (memory grows with it: about 20 kB per tree on a
/// thousand steps).
const MAX_TREES: usize = 5000;

fn opt(v: Option<f64>) -> JsValue {
    v.map_or(JsValue::NULL, JsValue::from)
}

fn strings<S: AsRef<str>>(v: &[S]) -> JsValue {
    v.iter()
        .map(|s| JsValue::from_str(s.as_ref()))
        .collect::<Array>()
        .into()
}

fn f64s(v: &[f64]) -> JsValue {
    Float64Array::from(v).into()
}

fn pairs_u32(steps: &[(usize, usize)]) -> Vec<u32> {
    steps
        .iter()
        .flat_map(|&(a, b)| [a as u32, b as u32])
        .collect()
}

fn feature_set(function: &str, name: Option<String>) -> Result<FeatureSet, JsError> {
    let name = name.unwrap_or_else(|| "all".into());
    parse_feature_set(&name).ok_or_else(|| {
        js_error(
            function,
            format!(
                "featureSet must be 'all', 'acc', 'gyr', 'gait', 'gait-step' or 'all+gait', got '{name}'"
            ),
        )
    })
}

fn forest_params(
    function: &str,
    trees: Option<usize>,
    seed: Option<u32>,
) -> Result<ForestParams, JsError> {
    let trees = trees.unwrap_or(ForestParams::default().trees);
    if !(1..=MAX_TREES).contains(&trees) {
        return Err(js_error(
            function,
            format!("trees = {trees} is out of range: 1 to {MAX_TREES}"),
        ));
    }
    Ok(ForestParams {
        trees,
        seed: u64::from(seed.unwrap_or(0)),
        ..ForestParams::default()
    })
}

fn recording(function: &str, rate_hz: f64, acc: &[f32], gyr: &[f32]) -> Result<Recording, JsError> {
    if gyr.is_empty() && !acc.is_empty() {
        return Err(js_error(
            function,
            "the gyroscope is absent: half of the features of Table 4.4 are the angular velocity's",
        ));
    }
    Recording::new(rate_hz, acc, gyr).map_err(|e| js_error(function, e))
}

fn segmentation_object(rec: &Recording, seg: &Segmentation) -> Vec<(&'static str, JsValue)> {
    let valleys: Vec<u32> = seg.valleys.iter().map(|&v| v as u32).collect();
    vec![
        ("rateHz", rec.rate_hz.into()),
        ("samples", (rec.samples() as f64).into()),
        (
            "steps",
            Uint32Array::from(&pairs_u32(&seg.steps)[..]).into(),
        ),
        ("stepCount", (seg.steps.len() as f64).into()),
        ("valleys", Uint32Array::from(&valleys[..]).into()),
        ("stepPeriodS", seg.step_period_s.into()),
        ("minDistance", (seg.min_distance as f64).into()),
        ("minHeightMps2", seg.min_height_mps2.into()),
        (
            "vertical",
            Float32Array::from(&rec.vertical_mps2[..]).into(),
        ),
    ]
}

#[wasm_bindgen(typescript_custom_section)]
const TS: &str = r#"
/** A recording cut into steps (§4.2.6): `steps` and `valleys` are sample indices (`steps` as [start, end) pairs). */
export interface Segmentation { rateHz: number; samples: number; steps: Uint32Array; stepCount: number; valleys: Uint32Array; stepPeriodS: number; minDistance: number; minHeightMps2: number; vertical: Float32Array }
/** A recording's six axes with their gaps filled. */
export interface SixAxes { rateHz: number; samples: number; acc: Float32Array; gyr: Float32Array; filledValues: number }
/** A biometrics task. */
export interface BiometricsTask { name: string; classes: string[]; regression: boolean; unit: string }
/** A model's task: trained or not, and its forest's size. */
export interface ModelTask extends BiometricsTask { trained: boolean; trees: number }
/** A classification's summary over the steps: confidence is the class's mean probability, agreement the share of steps whose best class it is. */
export interface ClassEstimate { class: number; name: string; confidence: number; agreement: number }
/** A regression's summary over the steps. */
export interface ValueEstimate { mean: number; sd: number }
/** Every task's estimate from a recording's steps. */
export interface Prediction {
  perStep: Record<string, Float64Array | null>; femaleProbability: Float64Array | null;
  aggregate: { gender: ClassEstimate | null; height: ClassEstimate | null; age: ClassEstimate | null; height_cm: ValueEstimate | null; age_years: ValueEstimate | null };
  classNames: Record<string, string[]>;
}
/** `predict`'s result: the segmentation and the prediction. */
export type RecordingPrediction = Segmentation & Prediction;
/** One task with one validation (§4.3); rates are `null` where undefined. */
export interface BiometricsEvaluation {
  task: string; validation: string; featureSet: string; regression: boolean; unit: string; classNames: string[];
  testRows: number; excludedRows: number; subjects: number; skippedFolds: string[];
  confusion: number[][] | null; classRatePct: number | null; sensitivityPct: number | null; specificityPct: number | null; ppvPct: number | null; chi2P: number | null; subjectRatePct: number | null;
  rmse: { group: string; steps: number; rmse: number }[]; featureNames: string[]; importancePct: Float64Array; predictions: Float64Array;
  groupBootstrap: boolean; levels: BiometricsLevel[]; perSubject: SubjectEstimate[]; trainingSubjects: number; minTrainingSubjects: number;
}
/** The figures of one level: `step` (every test step) or `subject` (each test subject from all their steps); intervals are 95 % (Wilson for rates, subject bootstrap for RMSE). */
export interface BiometricsLevel { level: 'step' | 'subject'; n: number; nSubjects: number; classRatePct: number | null; ci95Pct: [number, number] | null; baselineClassRatePct: number | null; rmse: number | null; rmseCi95: [number, number] | null; mae: number | null; baselineRmse: number | null }
/** One test subject's estimate from all their steps: a class name (with its mean probability and the Wilson interval of its step agreement, %, as low/high) or a value (with the 2.5–97.5 percentiles of the steps' values). */
export interface SubjectEstimate { subject: number; steps: number; truth: string | number | null; estimate: string | number | null; right: boolean; probability: number | null; low: number; high: number; baseline: string | number | null }
"#;

/// Steps of a walking recording (§4.2.6): `rateHz` 10–2000, interleaved x, y, z
/// acceleration (m/s², gravity included) and angular velocity (rad/s) of equal length,
/// every value finite (fill gaps first, e.g. with `sixAxes`). Returns `{rateHz, samples,
/// steps: Uint32Array ([start, end) pairs), stepCount, valleys: Uint32Array, stepPeriodS,
/// minDistance (Δd, samples), minHeightMps2 (Δh), vertical: Float32Array}` — `vertical` is
/// the smoothed acceleration on the mean gravity direction (gravity included), the signal
/// the steps are cut on. `placement` (optional: `lb`, `lf`, `rf`, a joint name) picks the
/// period range: a foot or ankle sensor is cut into its foot's strides.
#[wasm_bindgen(js_name = segmentSteps, unchecked_return_type = "Segmentation")]
pub fn segment_steps(
    #[wasm_bindgen(js_name = rateHz)] rate_hz: f64,
    #[wasm_bindgen(js_name = accXyzMps2)] acc_xyz_mps2: &[f32],
    #[wasm_bindgen(js_name = gyrXyzRadps)] gyr_xyz_radps: &[f32],
    placement: Option<String>,
) -> Result<JsValue, JsError> {
    const F: &str = "segmentSteps";
    let rec = recording(F, rate_hz, acc_xyz_mps2, gyr_xyz_radps)?;
    let params = placement
        .as_deref()
        .map_or_else(SegmentParams::default, SegmentParams::for_sensor);
    let seg = fewimu_biometrics::segment_steps(&rec, &params).map_err(|e| js_error(F, e))?;
    Ok(object(&segmentation_object(&rec, &seg)))
}

/// The 56 features of Table 4.4 for each step (`steps`: `[start, end)` sample pairs, as
/// `segmentSteps` gives them), `steps × 56` row-major in the order of `featureNames()`.
#[wasm_bindgen(js_name = stepFeatures)]
pub fn step_features(
    #[wasm_bindgen(js_name = rateHz)] rate_hz: f64,
    #[wasm_bindgen(js_name = accXyzMps2)] acc_xyz_mps2: &[f32],
    #[wasm_bindgen(js_name = gyrXyzRadps)] gyr_xyz_radps: &[f32],
    steps: &[u32],
) -> Result<Vec<f64>, JsError> {
    const F: &str = "stepFeatures";
    let rec = recording(F, rate_hz, acc_xyz_mps2, gyr_xyz_radps)?;
    if steps.len() % 2 != 0 {
        return Err(js_error(
            F,
            format!(
                "steps must be [start, end) pairs, got {} numbers",
                steps.len()
            ),
        ));
    }
    if steps.is_empty() {
        return Err(js_error(F, "no steps given"));
    }
    let n = rec.samples();
    let pairs: Vec<(usize, usize)> = steps
        .chunks_exact(2)
        .map(|p| (p[0] as usize, p[1] as usize))
        .collect();
    if let Some((k, &(a, b))) = pairs
        .iter()
        .enumerate()
        .find(|(_, &(a, b))| a >= b || b > n)
    {
        return Err(js_error(
            F,
            format!("step {k} is [{a}, {b}): a step needs start < end ≤ {n} (the samples)"),
        ));
    }
    crate_step_features(&rec, &pairs).map_err(|e| js_error(F, e))
}

/// The gait features of each step (issue 22, `fewimu_biometrics::gait`): the same
/// arguments as `stepFeatures` and the segmentation's `stepPeriodS`; `steps × 21`, in the
/// order of `gaitFeatureNames()` (gravity-aligned per step, the step time relative to the
/// recording's, recording-level cadence, regularity, symmetry and harmonic ratio).
#[wasm_bindgen(js_name = gaitFeatures)]
pub fn gait_features(
    #[wasm_bindgen(js_name = rateHz)] rate_hz: f64,
    #[wasm_bindgen(js_name = accXyzMps2)] acc_xyz_mps2: &[f32],
    #[wasm_bindgen(js_name = gyrXyzRadps)] gyr_xyz_radps: &[f32],
    steps: &[u32],
    #[wasm_bindgen(js_name = stepPeriodS)] step_period_s: f64,
) -> Result<Vec<f64>, JsError> {
    const F: &str = "gaitFeatures";
    if steps.len() % 2 != 0 {
        return Err(js_error(
            F,
            format!(
                "steps holds {} numbers: [start, end) pairs are needed",
                steps.len()
            ),
        ));
    }
    if !(step_period_s.is_finite() && step_period_s > 0.0) {
        return Err(js_error(
            F,
            format!("stepPeriodS = {step_period_s} is not a positive period"),
        ));
    }
    let rec = recording(F, rate_hz, acc_xyz_mps2, gyr_xyz_radps)?;
    let pairs: Vec<(usize, usize)> = steps
        .chunks_exact(2)
        .map(|p| (p[0] as usize, p[1] as usize))
        .collect();
    fewimu_biometrics::gait::gait_features(&rec, &pairs, step_period_s).map_err(|e| js_error(F, e))
}

/// The names of `gaitFeatures`' columns.
#[wasm_bindgen(js_name = gaitFeatureNames)]
pub fn gait_feature_names() -> Vec<String> {
    fewimu_biometrics::gait::gait_names()
        .iter()
        .map(|n| (*n).to_owned())
        .collect()
}

/// Fewer training subjects than this and a model is said not to generalise to people it
/// has not seen (`fewimu_biometrics::stats::MIN_TRAINING_SUBJECTS`).
#[wasm_bindgen(js_name = biometricsMinSubjects)]
pub fn biometrics_min_subjects() -> usize {
    MIN_TRAINING_SUBJECTS
}

/// The 56 feature names in column order: `step_length_frames`, `step_duration_s`, then
/// `<axis>_<statistic>` (`acc_x_mean`, …, `gyr_z_max_fft_amplitude`).
#[wasm_bindgen(js_name = featureNames)]
pub fn feature_names() -> Vec<String> {
    FEATURE_NAMES.clone()
}

/// The columns (into the 56) of the feature set `all`, `acc` or `gyr`.
#[wasm_bindgen(js_name = featureSetColumns)]
pub fn feature_set_columns(
    #[wasm_bindgen(js_name = featureSet)] name: &str,
) -> Result<Vec<u32>, JsError> {
    let set = feature_set("featureSetColumns", Some(name.to_owned()))?;
    Ok(set.columns().iter().map(|&c| c as u32).collect())
}

/// The tasks: `[{name, classes: [names], regression, unit}]` in table order.
#[wasm_bindgen(js_name = biometricsTasks, unchecked_return_type = "BiometricsTask[]")]
pub fn biometrics_tasks() -> JsValue {
    Task::ALL
        .iter()
        .map(|t| {
            object(&[
                ("name", t.name().into()),
                ("classes", strings(t.classes())),
                ("regression", t.is_regression().into()),
                ("unit", t.unit().into()),
            ])
        })
        .collect::<Array>()
        .into()
}

/// A recording's six axes ready for the other exports: NaN values (gaps) filled by
/// linear interpolation per channel (the nearest value held at the ends). Returns
/// `{rateHz, samples, acc: Float32Array, gyr: Float32Array, filledValues}`.
#[wasm_bindgen(js_name = sixAxes, unchecked_return_type = "SixAxes")]
pub fn six_axes(
    #[wasm_bindgen(js_name = rateHz)] rate_hz: f64,
    #[wasm_bindgen(js_name = accXyzMps2)] acc_xyz_mps2: Vec<f32>,
    #[wasm_bindgen(js_name = gyrXyzRadps)] gyr_xyz_radps: Vec<f32>,
) -> Result<JsValue, JsError> {
    filled_axes("sixAxes", rate_hz, acc_xyz_mps2, gyr_xyz_radps)
}

/// [`six_axes`] of a read IMU file (`readImu`).
#[wasm_bindgen(js_name = sixAxesOfImu, unchecked_return_type = "SixAxes")]
pub fn six_axes_of_imu(recording: &JsImu) -> Result<JsValue, JsError> {
    const F: &str = "sixAxesOfImu";
    let (acc, gyr) = recording.acc_gyr(
        F,
        "half of the features of Table 4.4 are the angular velocity's",
    )?;
    filled_axes(F, recording.0.rate_hz, acc, gyr)
}

fn filled_axes(
    function: &str,
    rate_hz: f64,
    mut acc: Vec<f32>,
    mut gyr: Vec<f32>,
) -> Result<JsValue, JsError> {
    if gyr.is_empty() && !acc.is_empty() {
        return Err(js_error(
            function,
            "the gyroscope is absent: half of the features of Table 4.4 are the angular velocity's",
        ));
    }
    if acc.len() != gyr.len() {
        return Err(js_error(
            function,
            format!(
                "the acceleration has {} values but the gyroscope {}",
                acc.len(),
                gyr.len()
            ),
        ));
    }
    let mut filled = 0;
    for (name, v) in [("acceleration", &mut acc), ("gyroscope", &mut gyr)] {
        crate::contacts::refuse_an_empty_axis(function, name, v)?;
        filled += crate::contacts::fill_gaps(function, name, v)?;
    }
    Ok(object(&[
        ("rateHz", rate_hz.into()),
        ("samples", ((acc.len() / 3) as f64).into()),
        ("acc", Float32Array::from(&acc[..]).into()),
        ("gyr", Float32Array::from(&gyr[..]).into()),
        ("filledValues", (filled as f64).into()),
    ]))
}

/// Steps of many subjects: the features of each step (`rows × 56`) and whose step it is
/// (an index into the demographics arrays).
#[wasm_bindgen(js_name = BiometricsTable)]
pub struct JsTable(StepTable);

fn whole_rows(function: &str, features: &[f64]) -> Result<usize, JsError> {
    if features.len() % FEATURES != 0 {
        return Err(js_error(
            function,
            format!(
                "{} feature values are not whole rows of {FEATURES}",
                features.len()
            ),
        ));
    }
    Ok(features.len() / FEATURES)
}

#[wasm_bindgen(js_class = BiometricsTable)]
impl JsTable {
    /// An empty table.
    #[wasm_bindgen(constructor)]
    #[allow(clippy::new_without_default)]
    pub fn new() -> JsTable {
        JsTable(StepTable::default())
    }

    /// A table from flat arrays: `features` (`rows × 56`), each row's subject, and
    /// optionally the rows' gait features (`rows × 21`, as `gaitFeatures` gives them),
    /// which the `gait`, `gait-step` and `all+gait` feature sets need.
    #[wasm_bindgen(js_name = fromArrays)]
    pub fn from_arrays(
        features: Vec<f64>,
        subject: &[u32],
        gait: Option<Vec<f64>>,
    ) -> Result<JsTable, JsError> {
        const F: &str = "BiometricsTable.fromArrays";
        let rows = whole_rows(F, &features)?;
        if rows != subject.len() {
            return Err(js_error(
                F,
                format!("{rows} feature rows but {} subject numbers", subject.len()),
            ));
        }
        let gait = gait.unwrap_or_default();
        if !gait.is_empty() && gait.len() != rows * GAIT_FEATURES {
            return Err(js_error(
                F,
                format!(
                    "{} gait values for {rows} rows: {GAIT_FEATURES} per row are needed",
                    gait.len()
                ),
            ));
        }
        Ok(JsTable(StepTable {
            features,
            subject: subject.iter().map(|&s| s as usize).collect(),
            gait,
        }))
    }

    /// Appends the steps of one recording of `subject` (`steps × 56` features, as
    /// `stepFeatures` gives them); returns the number of rows added.
    pub fn push(&mut self, subject: u32, features: &[f64]) -> Result<usize, JsError> {
        let rows = whole_rows("BiometricsTable.push", features)?;
        self.0
            .push(subject as usize, features)
            .map_err(|e| js_error("BiometricsTable.push", e))?;
        Ok(rows)
    }

    /// Number of steps.
    #[wasm_bindgen(getter)]
    pub fn rows(&self) -> usize {
        self.0.rows()
    }

    /// Number of distinct subjects.
    #[wasm_bindgen(getter)]
    pub fn subjects(&self) -> usize {
        let mut s = self.0.subject.clone();
        s.sort_unstable();
        s.dedup();
        s.len()
    }

    /// `rows × 56` features.
    #[wasm_bindgen(getter)]
    pub fn features(&self) -> Vec<f64> {
        self.0.features.clone()
    }

    /// Each row's subject.
    #[wasm_bindgen(getter)]
    pub fn subject(&self) -> Vec<u32> {
        self.0.subject.iter().map(|&s| s as u32).collect()
    }
}

/// The demographics from the three flat arrays, checked, and every row's subject checked
/// against them.
fn demographics(
    function: &str,
    table: &StepTable,
    gender: &[i8],
    height_cm: &[f64],
    age_years: &[f64],
) -> Result<Vec<Demographics>, JsError> {
    if gender.len() != height_cm.len() || gender.len() != age_years.len() {
        return Err(js_error(
            function,
            format!(
                "gender, heightCm and ageYears must have one entry per subject: got {}, {} and {}",
                gender.len(),
                height_cm.len(),
                age_years.len()
            ),
        ));
    }
    let value = |what: &str, s: usize, v: f64, range: (f64, f64)| -> Result<Option<f64>, JsError> {
        if v.is_nan() {
            Ok(None)
        } else if v.is_finite() && v >= range.0 && v <= range.1 {
            Ok(Some(v))
        } else {
            Err(js_error(
                function,
                format!(
                    "subject {s}: {what} {v} is not a number from {} to {} (NaN for unknown)",
                    range.0, range.1
                ),
            ))
        }
    };
    let out = (0..gender.len())
        .map(|s| {
            Ok(Demographics {
                gender: match gender[s] {
                    0 => Some(Gender::Female),
                    1 => Some(Gender::Male),
                    -1 => None,
                    g => {
                        return Err(js_error(
                            function,
                            format!(
                            "subject {s}: gender {g} is not 0 (female), 1 (male) or −1 (unknown)"
                        ),
                        ))
                    }
                },
                height_cm: value("height", s, height_cm[s], (30.0, 300.0))?,
                age_years: value("age", s, age_years[s], (0.0, 150.0))?,
            })
        })
        .collect::<Result<Vec<_>, JsError>>()?;
    if let Some((row, &s)) = table
        .subject
        .iter()
        .enumerate()
        .find(|(_, &s)| s >= out.len())
    {
        return Err(js_error(
            function,
            format!(
                "row {row} is a step of subject {s}, but the demographics hold {} subjects",
                out.len()
            ),
        ));
    }
    Ok(out)
}

/// One task with one validation on a table (§4.3), as `fewimu biometrics eval` runs it:
/// `task` a task name, `validation` `"10fold"` (stratified over steps) or `"subject"`
/// (leave one subject out), `featureSet` `all` (default), `acc` or `gyr`, `trees`
/// (default 400; 7 features per split), `seed` (default 0). Returns `{task, validation,
/// featureSet, regression, unit, classNames, testRows, excludedRows, subjects,
/// skippedFolds: [reasons], confusion: [[steps]] (rows true class, columns predicted;
/// `null` for a regression), classRatePct, sensitivityPct, specificityPct, ppvPct, chi2P,
/// subjectRatePct (each `null` when undefined), rmse: [{group, steps, rmse}],
/// featureNames (of the set), importancePct: Float64Array (per name), predictions:
/// Float64Array (per table row: class index or value, NaN when not tested)}`.
#[wasm_bindgen(js_name = evaluateBiometrics, unchecked_return_type = "BiometricsEvaluation")]
#[allow(clippy::too_many_arguments)]
pub fn evaluate_biometrics(
    table: &JsTable,
    gender: &[i8],
    #[wasm_bindgen(js_name = heightCm)] height_cm: &[f64],
    #[wasm_bindgen(js_name = ageYears)] age_years: &[f64],
    task: &str,
    validation: &str,
    #[wasm_bindgen(js_name = featureSet)] feature_set_name_js: Option<String>,
    trees: Option<usize>,
    seed: Option<u32>,
    #[wasm_bindgen(js_name = groupBootstrap)] group_bootstrap: Option<bool>,
) -> Result<JsValue, JsError> {
    const F: &str = "evaluateBiometrics";
    let task_v = Task::parse(task).ok_or_else(|| {
        let names: Vec<&str> = Task::ALL.iter().map(|t| t.name()).collect();
        js_error(
            F,
            format!("task must be one of {}, got '{task}'", names.join(", ")),
        )
    })?;
    let validation_v = match validation {
        "10fold_steps" => Some(Validation::TenFold),
        "loso" => Some(Validation::Subject),
        v => Validation::parse(v),
    }
    .ok_or_else(|| {
        js_error(
            F,
            format!(
                "validation must be '10fold' ('10fold_steps') or 'subject' ('loso'), got '{validation}'"
            ),
        )
    })?;
    let set = feature_set(F, feature_set_name_js)?;
    let params = ForestParams {
        group_bootstrap: group_bootstrap.unwrap_or(false),
        ..forest_params(F, trees, seed)?
    };
    let demo = demographics(F, &table.0, gender, height_cm, age_years)?;
    if table.0.rows() == 0 {
        return Err(js_error(F, "the table has no steps"));
    }
    let columns = set.columns();
    let e = evaluate(&table.0, &demo, &columns, task_v, validation_v, &params)
        .map_err(|e| js_error(F, e))?;
    let names: Vec<String> = columns.iter().map(|&c| column_name(c)).collect();
    let levels = levels_array(&e.levels);
    let per_subject = per_subject_array(&e.per_subject, task_v);
    // The fewest subjects any fold trained on: all but one for leave-one-out.
    let training_subjects = match validation_v {
        Validation::Subject => e.subjects.saturating_sub(1),
        _ => e.subjects,
    };
    let predictions: Vec<f64> = e
        .predictions
        .iter()
        .map(|p| p.unwrap_or(f64::NAN))
        .collect();
    let c = e.classes.as_ref();
    let confusion = c.map_or(JsValue::NULL, |c| {
        c.confusion
            .iter()
            .map(|row| {
                row.iter()
                    .map(|&n| JsValue::from(n as f64))
                    .collect::<Array>()
            })
            .collect::<Array>()
            .into()
    });
    let rmse: Array = e
        .rmse
        .iter()
        .map(|g| {
            object(&[
                ("group", g.group.as_str().into()),
                ("steps", (g.steps as f64).into()),
                ("rmse", g.rmse.into()),
            ])
        })
        .collect();
    Ok(object(&[
        ("task", task_v.name().into()),
        ("validation", validation_v.name().into()),
        ("featureSet", feature_set_name(set).into()),
        ("regression", task_v.is_regression().into()),
        ("unit", task_v.unit().into()),
        ("classNames", strings(task_v.classes())),
        ("testRows", (e.test_rows as f64).into()),
        ("excludedRows", (e.excluded_rows as f64).into()),
        ("subjects", (e.subjects as f64).into()),
        ("skippedFolds", strings(&e.skipped_folds)),
        ("confusion", confusion),
        ("classRatePct", opt(c.map(|c| c.class_rate_pct))),
        ("sensitivityPct", opt(c.and_then(|c| c.sensitivity_pct))),
        ("specificityPct", opt(c.and_then(|c| c.specificity_pct))),
        ("ppvPct", opt(c.and_then(|c| c.ppv_pct))),
        ("chi2P", opt(c.and_then(|c| c.chi2_p))),
        ("subjectRatePct", opt(e.subject_rate_pct)),
        ("rmse", rmse.into()),
        ("featureNames", strings(&names)),
        ("importancePct", f64s(&e.importance_pct)),
        ("predictions", f64s(&predictions)),
        ("groupBootstrap", params.group_bootstrap.into()),
        ("levels", levels.into()),
        ("perSubject", per_subject.into()),
        ("trainingSubjects", (training_subjects as f64).into()),
        ("minTrainingSubjects", (MIN_TRAINING_SUBJECTS as f64).into()),
    ]))
}

/// The evaluation's levels (steps, subjects) as JS objects.
fn levels_array(levels: &[fewimu_biometrics::eval::LevelSummary]) -> Array {
    levels
        .iter()
        .map(|l| {
            let pair = |p: Option<(f64, f64)>| {
                p.map_or(JsValue::NULL, |(a, b)| {
                    [a, b]
                        .iter()
                        .map(|&x| JsValue::from(x))
                        .collect::<Array>()
                        .into()
                })
            };
            object(&[
                ("level", l.level.name().into()),
                ("n", (l.n as f64).into()),
                ("nSubjects", (l.n_subjects as f64).into()),
                ("classRatePct", opt(l.class_rate_pct)),
                ("ci95Pct", pair(l.class_rate_ci95_pct)),
                ("baselineClassRatePct", opt(l.baseline_class_rate_pct)),
                ("rmse", opt(l.rmse)),
                ("rmseCi95", pair(l.rmse_ci95)),
                ("mae", opt(l.mae)),
                ("baselineRmse", opt(l.baseline_rmse)),
            ])
        })
        .collect()
}

/// The per-subject estimates (truth, estimate, interval, baseline) as JS objects.
fn per_subject_array(per_subject: &[fewimu_biometrics::eval::SubjectResult], task: Task) -> Array {
    let classes = task.classes();
    per_subject
        .iter()
        .map(|s| {
            let name = |c: f64| {
                classes
                    .get(c as usize)
                    .map_or(JsValue::NULL, |n| JsValue::from_str(n))
            };
            let regression = task.is_regression();
            object(&[
                ("subject", (s.subject as f64).into()),
                ("steps", (s.steps as f64).into()),
                (
                    "truth",
                    if regression {
                        s.truth.into()
                    } else {
                        name(s.truth)
                    },
                ),
                (
                    "estimate",
                    if regression {
                        s.estimate.into()
                    } else {
                        name(s.estimate)
                    },
                ),
                ("right", (!regression && s.estimate == s.truth).into()),
                (
                    "probability",
                    opt(s.mean_probability.get(s.estimate as usize).copied()),
                ),
                ("low", s.interval.0.into()),
                ("high", s.interval.1.into()),
                (
                    "baseline",
                    if regression {
                        s.baseline.into()
                    } else {
                        name(s.baseline)
                    },
                ),
            ])
        })
        .collect()
}

/// A trained estimator: the forests of gender, the height and age classes and the height
/// and age values, for one sensor placement, feature set and sampling rate.
#[wasm_bindgen(js_name = BiometricsModel)]
pub struct JsModel(Model);

#[wasm_bindgen(js_class = BiometricsModel)]
impl JsModel {
    /// Trains every task the table's labels allow (a task whose subjects are all of one
    /// class, or lack the value, is left untrained and says so in `tasks`), on all rows:
    /// `sensor` the placement the steps come from (`lb`, `lf`, `rf`, …), `featureSet`
    /// `all` (default: the dissertation's 56), `acc`, `gyr`, `gait-step` (the gait
    /// method, best on new people), `gait` or `all+gait` (the table must hold the gait
    /// features), `rateHz` the recordings' rate, `trees` (400), `seed` (0),
    /// `groupBootstrap` (each tree draws subjects, not steps; default false).
    #[allow(clippy::too_many_arguments)]
    pub fn train(
        table: &JsTable,
        gender: &[i8],
        #[wasm_bindgen(js_name = heightCm)] height_cm: &[f64],
        #[wasm_bindgen(js_name = ageYears)] age_years: &[f64],
        sensor: &str,
        #[wasm_bindgen(js_name = featureSet)] feature_set_js: Option<String>,
        #[wasm_bindgen(js_name = rateHz)] rate_hz: f64,
        trees: Option<usize>,
        seed: Option<u32>,
        #[wasm_bindgen(js_name = groupBootstrap)] group_bootstrap: Option<bool>,
    ) -> Result<JsModel, JsError> {
        const F: &str = "BiometricsModel.train";
        let set = feature_set(F, feature_set_js)?;
        let params = ForestParams {
            group_bootstrap: group_bootstrap.unwrap_or(false),
            ..forest_params(F, trees, seed)?
        };
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(js_error(
                F,
                format!("rateHz = {rate_hz} is not a positive rate"),
            ));
        }
        let demo = demographics(F, &table.0, gender, height_cm, age_years)?;
        Model::train(&table.0, &demo, sensor, set, rate_hz, &params)
            .map(JsModel)
            .map_err(|e| js_error(F, e))
    }

    /// A model saved by `toBytes` or `fewimu biometrics train --out model.bin` (binary),
    /// or its JSON form (`--out model.json`, `toJson`).
    #[wasm_bindgen(js_name = fromBytes)]
    pub fn from_bytes(bytes: &[u8]) -> Result<JsModel, JsError> {
        const F: &str = "BiometricsModel.fromBytes";
        let first = bytes.iter().find(|b| !b.is_ascii_whitespace());
        let model = if first == Some(&b'{') {
            let v: serde_json::Value = serde_json::from_slice(bytes)
                .map_err(|e| js_error(F, format!("model: not JSON: {e}")))?;
            Model::from_json(&v)
        } else {
            Model::from_bytes(bytes)
        };
        model.map(JsModel).map_err(|e| js_error(F, e))
    }

    /// The model as compact binary (what `fewimu biometrics predict --model` reads).
    #[wasm_bindgen(js_name = toBytes)]
    pub fn to_bytes(&self) -> Vec<u8> {
        self.0.to_bytes()
    }

    /// The model as one JSON document: the text of the `.json` model file `fewimu
    /// biometrics train --out model.json` writes (a file format, so text on purpose).
    #[wasm_bindgen(js_name = toJson)]
    pub fn to_json(&self) -> String {
        self.0.to_json().to_string()
    }

    /// The sensor placement it was trained on.
    #[wasm_bindgen(getter)]
    pub fn sensor(&self) -> String {
        self.0.sensor.clone()
    }

    /// `all`, `acc` or `gyr`.
    #[wasm_bindgen(getter, js_name = featureSet)]
    pub fn feature_set(&self) -> String {
        feature_set_name(self.0.feature_set).to_owned()
    }

    /// The names of the features the forests use (the set's columns).
    #[wasm_bindgen(getter, js_name = featureNames)]
    pub fn feature_names(&self) -> Vec<String> {
        self.0
            .feature_set
            .columns()
            .iter()
            .map(|&c| column_name(c))
            .collect()
    }

    /// Rate of the training recordings, Hz (a recording to predict must have it).
    #[wasm_bindgen(getter, js_name = rateHz)]
    pub fn rate_hz(&self) -> f64 {
        self.0.rate_hz
    }

    /// Steps trained on.
    #[wasm_bindgen(getter, js_name = trainedSteps)]
    pub fn trained_steps(&self) -> usize {
        self.0.trained_steps
    }

    /// Names of the subjects trained on, as the trainer gave them (`fewimu biometrics
    /// train` writes them; empty when unknown).
    #[wasm_bindgen(getter)]
    pub fn subjects(&self) -> Vec<String> {
        self.0.subjects.clone()
    }

    /// Records the names of the subjects trained on (saved with `toBytes`), so a model
    /// loaded later can tell whether a recording's subject was among them.
    #[wasm_bindgen(setter)]
    pub fn set_subjects(&mut self, names: Vec<String>) {
        self.0.subjects = names;
    }

    /// Subjects trained on.
    #[wasm_bindgen(getter, js_name = trainedSubjects)]
    pub fn trained_subjects(&self) -> usize {
        self.0.trained_subjects
    }

    /// `[{name, classes, regression, unit, trained, trees}]` for the model's five tasks.
    #[wasm_bindgen(getter, unchecked_return_type = "ModelTask[]")]
    pub fn tasks(&self) -> JsValue {
        MODEL_TASKS
            .iter()
            .map(|&t| {
                let f = self.0.forest(t);
                object(&[
                    ("name", t.name().into()),
                    ("classes", strings(t.classes())),
                    ("regression", t.is_regression().into()),
                    ("unit", t.unit().into()),
                    ("trained", f.is_some().into()),
                    ("trees", f.map_or(0.0, |f| f.trees() as f64).into()),
                ])
            })
            .collect::<Array>()
            .into()
    }

    /// The impurity importance of each feature (`featureNames`) in a task's forest,
    /// percent; empty when the task is not trained.
    pub fn importance(&self, task: &str) -> Result<Vec<f64>, JsError> {
        let t = MODEL_TASKS
            .iter()
            .find(|t| t.name() == task)
            .ok_or_else(|| {
                js_error(
                    "BiometricsModel.importance",
                    format!(
                        "a model holds gender, height, age, height_cm and age_years, not '{task}'"
                    ),
                )
            })?;
        Ok(self
            .0
            .forest(*t)
            .map(|f| f.importance_pct.clone())
            .unwrap_or_default())
    }

    /// Segments a recording (as `segmentSteps`), computes its steps' features and
    /// predicts every task. Returns `segmentSteps`' fields and `perStep: {task:
    /// Float64Array | null}` (a classification's class probabilities, `steps × classes`;
    /// a regression's value per step), `femaleProbability: Float64Array | null`,
    /// `aggregate: {gender, height, age: {class, name, confidence, agreement} | null,
    /// height_cm, age_years: {mean, sd} | null}` (confidence: the class's mean
    /// probability over the steps; agreement: the share of steps whose own best class it
    /// is), `classNames: {task: [names]}`.
    #[wasm_bindgen(unchecked_return_type = "RecordingPrediction")]
    pub fn predict(
        &self,
        #[wasm_bindgen(js_name = rateHz)] rate_hz: f64,
        #[wasm_bindgen(js_name = accXyzMps2)] acc_xyz_mps2: &[f32],
        #[wasm_bindgen(js_name = gyrXyzRadps)] gyr_xyz_radps: &[f32],
    ) -> Result<JsValue, JsError> {
        const F: &str = "BiometricsModel.predict";
        let rec = recording(F, rate_hz, acc_xyz_mps2, gyr_xyz_radps)?;
        let seg = fewimu_biometrics::segment_steps(&rec, &self.0.segment_params())
            .map_err(|e| js_error(F, e))?;
        let features = crate_step_features(&rec, &seg.steps).map_err(|e| js_error(F, e))?;
        let gait = fewimu_biometrics::gait::gait_features(&rec, &seg.steps, seg.step_period_s)
            .map_err(|e| js_error(F, e))?;
        let rows: Vec<f64> = features
            .chunks_exact(FEATURES)
            .zip(gait.chunks_exact(GAIT_FEATURES))
            .flat_map(|(a, b)| a.iter().chain(b).copied())
            .collect();
        let mut fields = segmentation_object(&rec, &seg);
        fields.extend(self.prediction(F, &rows, rate_hz, true)?);
        Ok(object(&fields))
    }

    /// Predicts every task from features already computed (`steps × 56`, as
    /// `stepFeatures` gives them) of a recording at `rateHz`; the fields of `predict`
    /// without the segmentation's.
    #[wasm_bindgen(js_name = predictFeatures, unchecked_return_type = "Prediction")]
    pub fn predict_features(
        &self,
        features: &[f64],
        #[wasm_bindgen(js_name = rateHz)] rate_hz: f64,
    ) -> Result<JsValue, JsError> {
        const F: &str = "BiometricsModel.predictFeatures";
        whole_rows(F, features)?;
        Ok(object(&self.prediction(F, features, rate_hz, false)?))
    }

    /// `rows`: whole rows of the 56 and the gait features when `full`, else the 56.
    fn prediction(
        &self,
        function: &str,
        rows: &[f64],
        rate_hz: f64,
        full: bool,
    ) -> Result<Vec<(&'static str, JsValue)>, JsError> {
        let p = if full {
            self.0.predict_rows(rows, rate_hz)
        } else {
            self.0.predict(rows, rate_hz)
        }
        .map_err(|e| js_error(function, e))?;
        let steps = p.steps;
        let per_step = js_sys::Object::new();
        let aggregate = js_sys::Object::new();
        let class_names = js_sys::Object::new();
        let (mut ci, mut vi) = (0, 0);
        let mut female = JsValue::NULL;
        for (i, &task) in MODEL_TASKS.iter().enumerate() {
            let key = JsValue::from_str(task.name());
            let values = p.per_step.get(i).and_then(Option::as_ref);
            let (step_values, summary) = if task.is_regression() {
                let v = p.values.get(vi).copied().flatten();
                vi += 1;
                (
                    values.map_or(JsValue::NULL, |v| f64s(v)),
                    v.map_or(JsValue::NULL, |v| {
                        object(&[("mean", v.mean.into()), ("sd", v.sd.into())])
                    }),
                )
            } else {
                let c = p.classes.get(ci).cloned().flatten();
                ci += 1;
                // A forest trained without a class (no subject of it) has fewer columns:
                // pad to the task's classes so every row has one probability per name.
                let k = task.classes().len();
                let padded = values.map(|v| {
                    let per = v.len() / steps.max(1);
                    let mut out = vec![0.0; steps * k];
                    for (row, src) in out.chunks_exact_mut(k).zip(v.chunks_exact(per.max(1))) {
                        row[..per.min(k)].copy_from_slice(&src[..per.min(k)]);
                    }
                    out
                });
                if task == Task::Gender {
                    if let Some(v) = &padded {
                        female = f64s(&female_probability(v));
                    }
                }
                let _ = js_sys::Reflect::set(&class_names, &key, &strings(task.classes()));
                (
                    padded.map_or(JsValue::NULL, |v| f64s(&v)),
                    c.map_or(JsValue::NULL, |c| {
                        object(&[
                            ("class", (c.class as f64).into()),
                            ("name", c.name.into()),
                            ("confidence", c.confidence.into()),
                            ("agreement", c.agreement.into()),
                        ])
                    }),
                )
            };
            let _ = js_sys::Reflect::set(&per_step, &key, &step_values);
            let _ = js_sys::Reflect::set(&aggregate, &key, &summary);
        }
        Ok(vec![
            ("predictedSteps", (steps as f64).into()),
            ("perStep", per_step.into()),
            ("femaleProbability", female),
            ("aggregate", aggregate.into()),
            ("classNames", class_names.into()),
            ("modelRateHz", self.0.rate_hz.into()),
        ])
    }
}

/// The biometrics models stored in the database (`schema/015_biometrics_model.sql`),
/// without their bytes: `[{name, placement, featureSet, rateHz, trainedSubjects,
/// trainedSteps, subjects, synthesized, created}]` by name; empty in a database made
/// before the table existed.
#[wasm_bindgen(js_name = storedBiometricsModels)]
pub fn stored_biometrics_models(db: &SqlJsDatabase) -> Result<Array, JsError> {
    let mut e = SqlJsEngine::new(db);
    let list = fewimu_motiondb::biometrics_models(&mut e)
        .map_err(|e| js_error("storedBiometricsModels", e))?;
    Ok(list
        .iter()
        .map(|m| {
            object(&[
                ("name", m.name.as_str().into()),
                ("placement", m.placement.as_str().into()),
                ("featureSet", m.feature_set.as_str().into()),
                ("rateHz", m.rate_hz.into()),
                ("trainedSubjects", (m.trained_subjects as f64).into()),
                ("trainedSteps", (m.trained_steps as f64).into()),
                ("subjects", strings(&m.subjects)),
                ("synthesized", m.synthesized.into()),
                ("created", m.created.as_str().into()),
            ])
        })
        .collect())
}

/// Stored biometrics model `name`, read from the database.
#[wasm_bindgen(js_name = loadBiometricsModel)]
pub fn load_biometrics_model(db: &SqlJsDatabase, name: &str) -> Result<JsModel, JsError> {
    const F: &str = "loadBiometricsModel";
    let mut e = SqlJsEngine::new(db);
    let bytes =
        fewimu_motiondb::biometrics_model_bytes(&mut e, name).map_err(|e| js_error(F, e))?;
    Model::from_bytes(&bytes)
        .map(JsModel)
        .map_err(|e| js_error(F, format!("{name}: {e}")))
}

/// The bytes of stored biometrics model `name` (for `BiometricsModel.fromBytes` in
/// another worker).
#[wasm_bindgen(js_name = storedBiometricsModelBytes)]
pub fn stored_biometrics_model_bytes(db: &SqlJsDatabase, name: &str) -> Result<Vec<u8>, JsError> {
    let mut e = SqlJsEngine::new(db);
    fewimu_motiondb::biometrics_model_bytes(&mut e, name)
        .map_err(|e| js_error("storedBiometricsModelBytes", e))
}
