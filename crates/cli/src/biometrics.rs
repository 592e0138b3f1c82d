//! `fewimu biometrics`: gender, height and age from single walking steps — evaluate every
//! task × sensor × feature set × validation on a dataset, export the step features with
//! the folds (for the scikit-learn oracle), train and save a model, predict one
//! recording, and time the forest on the anchor matrix.

// A native CLI: the clock exists.
#![allow(clippy::disallowed_methods)]

use crate::error::{read_file, Error};
use fewimu_biometrics::eval::{evaluate_with_fold_seed, task_folds, Evaluation, Level};
use fewimu_biometrics::features::{column_name, FEATURES, FEATURE_NAMES};
use fewimu_biometrics::gait::gait_features;
use fewimu_biometrics::gait::GAIT_FEATURES;
use fewimu_biometrics::model::{feature_set_name, parse_feature_set, MODEL_TASKS};
use fewimu_biometrics::split::{Method, Split, DISSERTATION, GAIT};
use fewimu_biometrics::{
    segment_steps, step_features, Demographics, FeatureSet, ForestParams, Gender, Model, Recording,
    SegmentParams, StepTable, Task, Validation,
};
use fewimu_motiondb::datasets::{sisfall, voisard};
use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Dataset layouts.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Layout {
    /// `voisard2023_ipol_gait_imu`: lower back, left and right foot, 100 Hz.
    Voisard,
    /// `sisfall_gait`: one waist unit at 200 Hz, walking D01 and D02.
    Sisfall,
}

impl Layout {
    /// `voisard` or `sisfall`.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Voisard => "voisard",
            Layout::Sisfall => "sisfall",
        }
    }

    /// The sensor placements of the layout.
    pub fn sensors(self) -> &'static [&'static str] {
        match self {
            Layout::Voisard => &SENSORS,
            Layout::Sisfall => &[sisfall::PLACEMENT],
        }
    }
}

/// The SisFall activities used: walking slowly and quickly, which every subject did.
/// Jogging (D03, D04) is left out: one over-60 subject has no D04, and jogging's steps
/// are another gait; the stairs (D05, D06) are not level walking (D06: one over-60).
pub const SISFALL_ACTIVITIES: [&str; 2] = ["D01", "D02"];

/// Sensor placements of the Voisard layout.
pub const SENSORS: [&str; 3] = ["lb", "lf", "rf"];

/// What the evaluation runs; empty lists mean everything.
#[derive(Debug, Default, Clone)]
pub struct Selection {
    /// Sensor placements.
    pub sensors: Vec<String>,
    /// Task names.
    pub tasks: Vec<String>,
    /// `all`, `acc`, `gyr`.
    pub features: Vec<String>,
    /// `10fold`, `subject`.
    pub validations: Vec<String>,
    /// `dissertation`, `gait`, `candidate` (empty: the first two).
    pub methods: Vec<String>,
    /// The candidate method's feature set and grouped bootstrap (`--candidate`).
    pub candidate: Option<(FeatureSet, bool)>,
    /// The subjects used ([`Split`]).
    pub split: Option<Split>,
    /// Train on the development subjects, test on the held-out ones.
    pub holdout_split: bool,
}

/// Forest options shared by the commands.
#[derive(Debug, Clone, Copy)]
pub struct ForestArgs {
    /// Trees.
    pub trees: usize,
    /// Seed.
    pub seed: u64,
    /// Seed of the 10-fold assignment, when not `seed`.
    pub fold_seed: Option<u64>,
    /// Bins per feature.
    pub max_bins: usize,
    /// Threads (0 = all cores).
    pub threads: usize,
    /// Largest depth, overriding the method's.
    pub max_depth: Option<usize>,
}

impl ForestArgs {
    fn params(self) -> ForestParams {
        let threads = if self.threads == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            self.threads
        };
        ForestParams {
            trees: self.trees,
            seed: self.seed,
            threads,
            max_bins: self.max_bins,
            max_depth: self.max_depth,
            ..ForestParams::default()
        }
    }
}

/// One recording's steps.
struct Recorded {
    subject: usize,
    trial: String,
    sensor: String,
    steps: Vec<(usize, usize)>,
    features: Vec<f64>,
    gait: Vec<f64>,
}

/// A dataset: its subjects and every recording's steps.
struct Steps {
    dataset: Layout,
    root: PathBuf,
    names: Vec<String>,
    demographics: Vec<Demographics>,
    recordings: Vec<Recorded>,
    skipped: Vec<String>,
    rate_hz: f64,
}

impl Steps {
    fn table(&self, sensor: &str) -> StepTable {
        self.table_without(sensor, &[])
    }

    /// The steps of `sensor`, leaving out the subjects named in `without`.
    fn table_without(&self, sensor: &str, without: &[String]) -> StepTable {
        let mut t = StepTable::default();
        for r in self
            .recordings
            .iter()
            .filter(|r| r.sensor == sensor && !without.contains(&self.names[r.subject]))
        {
            // Whole rows by construction (step_features, gait_features).
            let _ = t.push_gait(r.subject, &r.features, &r.gait);
        }
        t
    }

    /// Keeps only the subjects of `split` (renumbered).
    fn keep(mut self, split: Split) -> Result<Self, Error> {
        if split == Split::All {
            return Ok(self);
        }
        let ds = self.dataset.name();
        let kept: Vec<usize> = (0..self.names.len())
            .filter(|&i| split.contains(ds, &self.names[i]))
            .collect();
        if kept.is_empty() {
            return Err(Error::Usage(format!(
                "{}: no subject of the {split:?} split",
                self.root.display()
            )));
        }
        self.recordings.retain(|r| kept.contains(&r.subject));
        for r in &mut self.recordings {
            r.subject = kept.iter().position(|&k| k == r.subject).unwrap_or(0);
        }
        self.names = kept.iter().map(|&i| self.names[i].clone()).collect();
        self.demographics = kept.iter().map(|&i| self.demographics[i]).collect();
        Ok(self)
    }

    /// Appends another folder's subjects (same layout and rate; a subject already read
    /// is an error).
    fn merge(mut self, other: Steps) -> Result<Self, Error> {
        if let Some(n) = other.names.iter().find(|n| self.names.contains(n)) {
            return Err(Error::Usage(format!(
                "{}: subject {n} is also in {}",
                other.root.display(),
                self.root.display()
            )));
        }
        if (other.rate_hz - self.rate_hz).abs() > 1e-9 {
            return Err(Error::Usage(format!(
                "{}: {} Hz where {} is {} Hz",
                other.root.display(),
                other.rate_hz,
                self.root.display(),
                self.rate_hz
            )));
        }
        let offset = self.names.len();
        self.names.extend(other.names);
        self.demographics.extend(other.demographics);
        self.skipped.extend(other.skipped);
        self.recordings
            .extend(other.recordings.into_iter().map(|mut r| {
                r.subject += offset;
                r
            }));
        Ok(self)
    }
}

/// Rate, steps, the 56 features and the gait features of one recording.
type StepsOf = (f64, Vec<(usize, usize)>, Vec<f64>, Vec<f64>);

/// The steps and features of one recording, cropped to `[start, end)` when given.
fn recording_steps(
    path: &Path,
    crop: Option<(usize, usize)>,
    params: &SegmentParams,
) -> Result<StepsOf, Error> {
    let axes = crate::load::imu_axes(path, "the 56 features need both")?;
    let (rate, mut acc, mut gyr) = (axes.rate_hz, axes.acc, axes.gyr);
    if let Some((a, b)) = crop {
        let n = acc.len() / 3;
        let (a, b) = (a.min(n), b.min(n));
        if b > a {
            acc = acc[3 * a..3 * b].to_vec();
            gyr = gyr[3 * a..3 * b].to_vec();
        }
    }
    let fail = |e: fewimu_biometrics::Error| Error::Usage(format!("{}: {e}", path.display()));
    let rec = Recording::new(rate, &acc, &gyr).map_err(fail)?;
    let seg = segment_steps(&rec, params).map_err(fail)?;
    let features = step_features(&rec, &seg.steps).map_err(fail)?;
    let gait = gait_features(&rec, &seg.steps, seg.step_period_s).map_err(fail)?;
    Ok((rate, seg.steps, features, gait))
}

/// Demographics from `participants.csv` (`fewimu_motiondb::datasets::participants`:
/// strict, an error names the line); none without the file.
fn participants(root: &Path) -> Result<Vec<(String, Demographics)>, Error> {
    let path = root.join("participants.csv");
    if !path.is_file() {
        return Ok(Vec::new());
    }
    let text = String::from_utf8_lossy(&read_file(&path)?).to_string();
    let rows = voisard::participants(&text)
        .map_err(|e| Error::Usage(e.in_file(&path.display().to_string())))?;
    Ok(rows
        .into_iter()
        .map(|p| (p.subject, p.demographics))
        .collect())
}

/// Reads a folder of `layout`.
fn read_dataset(layout: Layout, root: &Path, sensors: &[String]) -> Result<Steps, Error> {
    match layout {
        Layout::Voisard => voisard(root, sensors),
        Layout::Sisfall => sisfall_folder(root),
    }
}

/// Reads several folders of one layout and keeps the subjects of `split`.
fn read_all(
    layout: Layout,
    roots: &[PathBuf],
    sensors: &[String],
    split: Split,
) -> Result<Steps, Error> {
    let mut out: Option<Steps> = None;
    for r in roots {
        let d = read_dataset(layout, r, sensors)?;
        out = Some(match out {
            None => d,
            Some(o) => o.merge(d)?,
        });
    }
    out.ok_or_else(|| Error::Usage("no dataset folder given".into()))?
        .keep(split)
}

/// Every file below `dir`, sorted.
fn files_below(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), Error> {
    let entries = std::fs::read_dir(dir).map_err(|source| Error::Io {
        path: dir.to_owned(),
        source,
    })?;
    let mut paths: Vec<PathBuf> = entries.flatten().map(|e| e.path()).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() {
            files_below(&p, out)?;
        } else {
            out.push(p);
        }
    }
    Ok(())
}

/// Reads the SisFall layout: `<subject>/<activity>_<subject>_R<trial>.txt` anywhere below
/// `root` (the activities of [`SISFALL_ACTIVITIES`]), demographics from the
/// `participants.csv` in `root` or its parent (through
/// `fewimu_motiondb::datasets::participants`).
fn sisfall_folder(root: &Path) -> Result<Steps, Error> {
    let mut table = participants(root)?;
    if table.is_empty() {
        if let Some(parent) = root.parent() {
            table = participants(parent)?;
        }
    }
    if table.is_empty() {
        return Err(Error::Usage(format!(
            "{}: no participants.csv here or in the parent folder (SisFall's demographics)",
            root.display()
        )));
    }
    let mut files = Vec::new();
    files_below(root, &mut files)?;
    let mut out = Steps {
        dataset: Layout::Sisfall,
        root: root.to_owned(),
        names: Vec::new(),
        demographics: Vec::new(),
        recordings: Vec::new(),
        skipped: Vec::new(),
        rate_hz: 0.0,
    };
    let params = SegmentParams::for_sensor(sisfall::PLACEMENT);
    for path in files {
        let Some(name) = sisfall::parse_name(&path.to_string_lossy()) else {
            continue;
        };
        if !SISFALL_ACTIVITIES.contains(&name.activity.as_str()) {
            continue;
        }
        let Some((_, demo)) = table
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(&name.subject))
        else {
            out.skipped.push(format!(
                "{}: subject {} is not in participants.csv",
                path.display(),
                name.subject
            ));
            continue;
        };
        let subject = match out.names.iter().position(|n| *n == name.subject) {
            Some(i) => i,
            None => {
                out.names.push(name.subject.clone());
                out.demographics.push(*demo);
                out.names.len() - 1
            }
        };
        match recording_steps(&path, None, &params) {
            Ok((rate, steps, features, gait)) => {
                if out.rate_hz == 0.0 {
                    out.rate_hz = rate;
                } else if (rate - out.rate_hz).abs() > 1e-9 {
                    return Err(Error::Usage(format!(
                        "{}: {rate} Hz where the others are {} Hz",
                        path.display(),
                        out.rate_hz
                    )));
                }
                // SisFall holds a few copies (SA01's D02 is its D01, byte for byte): a
                // copy would count the same steps twice.
                if let Some(twin) = out
                    .recordings
                    .iter()
                    .find(|r| r.subject == subject && r.features == features)
                {
                    out.skipped.push(format!(
                        "{}: the same samples as {}_{} (left out)",
                        path.display(),
                        twin.trial,
                        name.subject
                    ));
                    continue;
                }
                out.recordings.push(Recorded {
                    subject,
                    trial: format!("{}_R{:02}", name.activity, name.trial),
                    sensor: sisfall::PLACEMENT.to_owned(),
                    steps,
                    features,
                    gait,
                });
            }
            Err(e) => out.skipped.push(e.to_string()),
        }
    }
    if out.recordings.is_empty() {
        return Err(Error::Usage(format!(
            "{}: no SisFall walking recording ({}) gave steps{}",
            root.display(),
            SISFALL_ACTIVITIES.join(", "),
            if out.skipped.is_empty() {
                String::new()
            } else {
                format!(" ({})", out.skipped.join("; "))
            }
        )));
    }
    Ok(out)
}

/// Reads the Voisard layout: `GaitData/<s>-<t>_{lb,lf,rf}.txt` with `<s>-<t>.json`, the
/// subjects' demographics from `participants.csv` or else the trials' JSON labels; each
/// recording cropped to its `TrialBoundaries`.
fn voisard(root: &Path, sensors: &[String]) -> Result<Steps, Error> {
    let dir = if root.join("GaitData").is_dir() {
        root.join("GaitData")
    } else {
        root.to_owned()
    };
    let base = if dir == root {
        root.parent().unwrap_or(root)
    } else {
        root
    };
    let table = participants(root).or_else(|_| participants(base))?;
    let mut trials: Vec<(u32, u32)> = std::fs::read_dir(&dir)
        .map_err(|source| Error::Io {
            path: dir.clone(),
            source,
        })?
        .flatten()
        .filter_map(|e| {
            let n = e.file_name().to_string_lossy().to_string();
            let t = n.strip_suffix(".json")?;
            let (s, t) = t.split_once('-')?;
            Some((s.parse().ok()?, t.parse().ok()?))
        })
        .collect();
    trials.sort_unstable();
    if trials.is_empty() {
        return Err(Error::Usage(format!(
            "{}: no `<subject>-<trial>.json` (the Voisard layout)",
            dir.display()
        )));
    }
    let mut out = Steps {
        dataset: Layout::Voisard,
        root: root.to_owned(),
        names: Vec::new(),
        demographics: Vec::new(),
        recordings: Vec::new(),
        skipped: Vec::new(),
        rate_hz: 0.0,
    };
    for (s, t) in trials {
        let trial = format!("{s}-{t}");
        let labels = crate::load::lenient_json(&dir.join(format!("{trial}.json")))?;
        let name = s.to_string();
        let subject = match out.names.iter().position(|n| *n == name) {
            Some(i) => i,
            None => {
                let from_table = table.iter().find(|(n, _)| *n == name).map(|(_, d)| *d);
                let from_json = voisard::label_demographics(&labels);
                out.names.push(name);
                out.demographics.push(from_table.unwrap_or(from_json));
                out.names.len() - 1
            }
        };
        let crop = voisard::trial_boundaries(&labels);
        for sensor in sensors {
            let path = dir.join(format!("{trial}_{sensor}.txt"));
            if !path.is_file() {
                out.skipped.push(format!("{}: missing", path.display()));
                continue;
            }
            match recording_steps(&path, crop, &SegmentParams::for_sensor(sensor)) {
                Ok((rate, steps, features, gait)) => {
                    if out.rate_hz == 0.0 {
                        out.rate_hz = rate;
                    } else if (rate - out.rate_hz).abs() > 1e-9 {
                        return Err(Error::Usage(format!(
                            "{}: {rate} Hz where the others are {} Hz",
                            path.display(),
                            out.rate_hz
                        )));
                    }
                    out.recordings.push(Recorded {
                        subject,
                        trial: trial.clone(),
                        sensor: sensor.clone(),
                        steps,
                        features,
                        gait,
                    });
                }
                // A recording without steps is reported, not fatal.
                Err(e) => out.skipped.push(e.to_string()),
            }
        }
    }
    if out.recordings.is_empty() {
        return Err(Error::Usage(format!(
            "{}: no recording gave steps ({})",
            root.display(),
            out.skipped.join("; ")
        )));
    }
    Ok(out)
}

fn chosen<'a>(all: &[&'a str], picked: &[String], what: &str) -> Result<Vec<&'a str>, Error> {
    if picked.is_empty() {
        return Ok(all.to_vec());
    }
    picked
        .iter()
        .map(|p| {
            all.iter()
                .find(|a| **a == p.as_str())
                .copied()
                .ok_or_else(|| {
                    Error::Usage(format!("--{what} {p}: expected one of {}", all.join(", ")))
                })
        })
        .collect()
}

fn opt(v: Option<f64>) -> Value {
    v.filter(|x| x.is_finite()).map_or(Value::Null, Value::from)
}

/// How a row is run: its method's name, the feature set's name and columns, and the
/// grouped bootstrap.
struct RowMethod {
    method: &'static str,
    features: String,
    columns: Vec<usize>,
    group_bootstrap: bool,
    max_depth: Option<usize>,
}

/// The validation's name in the output: `10fold_steps`, `loso` or `holdout`.
fn validation_label(v: Validation) -> &'static str {
    match v {
        Validation::TenFold => "10fold_steps",
        Validation::Subject => "loso",
        Validation::Holdout => "holdout",
    }
}

fn pair(v: Option<(f64, f64)>) -> Value {
    v.map_or(Value::Null, |(a, b)| json!([a, b]))
}

/// The step and subject rows of one evaluation.
fn rows_json(
    e: &Evaluation,
    sensor: &str,
    m: &RowMethod,
    names: &[String],
    seconds: f64,
) -> Vec<Value> {
    let mut top: Vec<(usize, f64)> = e.importance_pct.iter().copied().enumerate().collect();
    top.sort_by(|a, b| b.1.total_cmp(&a.1));
    let c = e.classes.as_ref();
    let classes = e.task.classes();
    e.levels
        .iter()
        .map(|l| {
            let mut r = json!({
                "task": e.task.name(),
                "sensor": sensor,
                "method": m.method,
                "features": m.features,
                "group_bootstrap": m.group_bootstrap,
                "max_depth": m.max_depth,
                "validation": validation_label(e.validation),
                "level": l.level.name(),
                "classes": classes,
                "n_rows": e.test_rows,
                "n": l.n,
                "n_subjects": l.n_subjects,
                "excluded_rows": e.excluded_rows,
                "class_rate_pct": opt(l.class_rate_pct),
                "ci95_pct": pair(l.class_rate_ci95_pct),
                "baseline_class_rate_pct": opt(l.baseline_class_rate_pct),
                "rmse": opt(l.rmse),
                "rmse_ci95": pair(l.rmse_ci95),
                "mae": opt(l.mae),
                "baseline_rmse": opt(l.baseline_rmse),
                "rmse_unit": e.task.unit(),
                "train_seconds": seconds,
                "skipped_folds": e.skipped_folds,
                "skipped": Value::Null,
            });
            if l.level == Level::Step {
                r["sensitivity_pct"] = opt(c.and_then(|c| c.sensitivity_pct));
                r["specificity_pct"] = opt(c.and_then(|c| c.specificity_pct));
                r["ppv_pct"] = opt(c.and_then(|c| c.ppv_pct));
                r["confusion"] = c.map_or(Value::Null, |c| json!(c.confusion));
                r["chi2_p"] = opt(c.and_then(|c| c.chi2_p));
                r["subject_rate_pct"] = opt(e.subject_rate_pct);
                r["rmse_groups"] = e.rmse.iter().map(|g| json!({"group": g.group, "steps": g.steps, "rmse": g.rmse})).collect();
                r["importance_top"] = top.iter().take(10).map(|&(i, p)| json!({"feature": column_name(m.columns[i]), "pct": p})).collect();
            } else {
                r["subjects"] = e
                    .per_subject
                    .iter()
                    .map(|s| {
                        let name = names.get(s.subject).cloned().unwrap_or_default();
                        if e.task.is_regression() {
                            json!({"subject": name, "steps": s.steps, "truth": s.truth, "estimate": s.estimate, "sd": s.sd, "interval": [s.interval.0, s.interval.1], "baseline": s.baseline})
                        } else {
                            let k = s.estimate as usize;
                            json!({"subject": name, "steps": s.steps,
                                "truth": classes.get(s.truth as usize), "estimate": classes.get(k),
                                "probability": s.mean_probability.get(k), "agreement_ci95_pct": [s.interval.0, s.interval.1], "baseline": classes.get(s.baseline as usize)})
                        }
                    })
                    .collect();
            }
            r
        })
        .collect()
}

fn skipped_row(task: Task, sensor: &str, m: &RowMethod, v: &str, why: String) -> Value {
    json!({
        "task": task.name(), "sensor": sensor, "method": m.method, "features": m.features,
        "group_bootstrap": m.group_bootstrap, "validation": v, "level": Value::Null,
        "classes": task.classes(), "n_rows": 0, "n_subjects": 0, "class_rate_pct": null,
        "ci95_pct": null, "baseline_class_rate_pct": null, "sensitivity_pct": null,
        "specificity_pct": null, "ppv_pct": null, "confusion": null, "chi2_p": null,
        "rmse": null, "train_seconds": 0.0, "skipped": why,
    })
}

/// Trains on `train` and tests on `test` (the `--test` holdout).
fn holdout(
    train: &StepTable,
    test: &StepTable,
    demo_train: &[Demographics],
    demo_test: &[Demographics],
    columns: &[usize],
    task: Task,
    params: &ForestParams,
) -> Result<Evaluation, fewimu_biometrics::Error> {
    // One table with the test subjects after the training ones, and one fold: the test.
    let mut all = train.clone();
    let offset = demo_train.len();
    for (i, &s) in test.subject.iter().enumerate() {
        all.push_gait(
            s + offset,
            &test.features[i * FEATURES..(i + 1) * FEATURES],
            &test.gait[i * GAIT_FEATURES..(i + 1) * GAIT_FEATURES],
        )?;
    }
    let demo: Vec<Demographics> = demo_train.iter().chain(demo_test).copied().collect();
    fewimu_biometrics::eval::evaluate_split(&all, &demo, columns, task, params, &|s| s >= offset)
}

/// The methods a run compares.
fn row_methods(sel: &Selection) -> Result<Vec<RowMethod>, Error> {
    let feature_sets = chosen(&["all", "acc", "gyr"], &sel.features, "features")?;
    let methods = chosen(
        &["dissertation", "gait", "candidate"],
        &sel.methods,
        "method",
    )?;
    let methods: Vec<&str> = if sel.methods.is_empty() {
        let mut m = vec!["dissertation", "gait"];
        if sel.candidate.is_some() {
            m.push("candidate");
        }
        m
    } else {
        methods
    };
    let one = |m: Method| RowMethod {
        method: m.name,
        features: feature_set_name(m.features).to_owned(),
        columns: m.features.columns(),
        group_bootstrap: m.group_bootstrap,
        max_depth: m.max_depth,
    };
    let mut out = Vec::new();
    for m in methods {
        match m {
            "dissertation" => {
                for fs in &feature_sets {
                    let set = parse_feature_set(fs).unwrap_or(FeatureSet::All);
                    out.push(RowMethod {
                        features: (*fs).to_owned(),
                        columns: set.columns(),
                        ..one(DISSERTATION)
                    });
                }
            }
            "gait" => out.push(one(GAIT)),
            _ => {
                let (set, grouped) = sel.candidate.ok_or_else(|| {
                    Error::Usage("--method candidate needs --candidate FEATURES[:grouped]".into())
                })?;
                out.push(RowMethod {
                    method: "candidate",
                    features: feature_set_name(set).to_owned(),
                    columns: set.columns(),
                    group_bootstrap: grouped,
                    max_depth: None,
                });
            }
        }
    }
    Ok(out)
}

/// `fewimu biometrics eval`.
#[allow(clippy::too_many_arguments)]
pub fn eval(
    layout: Layout,
    paths: &[PathBuf],
    test: &[PathBuf],
    sel: &Selection,
    forest: ForestArgs,
    json_out: bool,
    out: &mut impl Write,
) -> Result<(), Error> {
    let sensors = chosen(layout.sensors(), &sel.sensors, "sensor")?;
    let sensor_names: Vec<String> = sensors.iter().map(|s| (*s).to_owned()).collect();
    let task_names: Vec<&str> = Task::ALL.iter().map(|t| t.name()).collect();
    let tasks: Vec<Task> = chosen(&task_names, &sel.tasks, "task")?
        .into_iter()
        .filter_map(Task::parse)
        .collect();
    let methods = row_methods(sel)?;
    let holdout_run = !test.is_empty() || sel.holdout_split;
    if !test.is_empty() && sel.holdout_split {
        return Err(Error::Usage(
            "--test and --holdout-split both name the test subjects: give one".into(),
        ));
    }
    let validations: Vec<&str> = if holdout_run {
        vec!["holdout"]
    } else if sel.validations.is_empty() {
        vec!["10fold", "subject"]
    } else {
        chosen(
            &["10fold", "subject", "10fold_steps", "loso"],
            &sel.validations,
            "validation",
        )?
    };
    let started = Instant::now();
    let split = sel.split.unwrap_or(if sel.holdout_split {
        Split::Dev
    } else {
        Split::All
    });
    let data = read_all(layout, paths, &sensor_names, split)?;
    let test_data = if sel.holdout_split {
        Some(read_all(layout, paths, &sensor_names, Split::Test)?)
    } else if test.is_empty() {
        None
    } else {
        Some(read_all(layout, test, &sensor_names, Split::All)?)
    };
    let path_list = |p: &[PathBuf]| {
        p.iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    if let Some(t) = &test_data {
        if t.names.iter().all(|n| data.names.contains(n)) {
            return Err(Error::Usage(format!(
                "--test {}: every one of its subjects is also in {}: nothing to test on",
                path_list(test),
                path_list(paths)
            )));
        }
    }
    let rows = eval_rows(
        &data,
        test_data.as_ref(),
        &sensors,
        &methods,
        &tasks,
        &validations,
        &forest,
    );
    let params = forest.params();
    let summary = json!({
        "dataset": layout.name(),
        "path": path_list(paths),
        "paths": paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        "split": format!("{split:?}").to_lowercase(),
        "activities": (layout == Layout::Sisfall).then_some(&SISFALL_ACTIVITIES[..]),
        "test_path": (!test.is_empty()).then(|| path_list(test)),
        "holdout_split": sel.holdout_split,
        "subjects": data.names.len(),
        "subject_names": data.names,
        "test_subjects": test_data
            .as_ref()
            .map(|t| t.names.iter().filter(|n| !data.names.contains(n)).count()),
        "test_subjects_also_in_training": test_data
            .as_ref()
            .map(|t| t.names.iter().filter(|n| data.names.contains(n)).cloned().collect::<Vec<_>>()),
        "steps": data.recordings.iter().map(|r| r.steps.len()).sum::<usize>(),
        "recordings_skipped": data.skipped,
        "trees": params.trees,
        "max_features": params.max_features,
        "seed": params.seed,
        "fold_seed": forest.fold_seed.unwrap_or(params.seed),
        "threads": params.threads,
        "seconds": started.elapsed().as_secs_f64(),
        "rows": rows,
    });
    if json_out {
        crate::error::print_json(out, &summary)?;
        return Ok(());
    }
    writeln!(
        out,
        "{} {}: {} subjects, {} steps ({} trees, {} features per split, seed {}){}",
        layout.name(),
        path_list(paths),
        data.names.len(),
        summary["steps"],
        params.trees,
        params.max_features,
        params.seed,
        test_data
            .as_ref()
            .map(|t| format!("; tested on {} other subjects", t.names.len()))
            .unwrap_or_default()
    )?;
    for s in &data.skipped {
        writeln!(out, "  skipped: {s}")?;
    }
    print_rows(out, &rows)?;
    writeln!(out, "\n{:.1} s", started.elapsed().as_secs_f64())?;
    Ok(())
}

/// The evaluation's rows: every sensor × method × task × validation (the held-out test
/// where there is one), a skipped row where a task cannot be evaluated.
#[allow(clippy::disallowed_methods)] // native CLI: the clock exists
fn eval_rows(
    data: &Steps,
    test_data: Option<&Steps>,
    sensors: &[&str],
    methods: &[RowMethod],
    tasks: &[Task],
    validations: &[&str],
    forest: &ForestArgs,
) -> Vec<Value> {
    let mut rows = Vec::new();
    for sensor in sensors {
        let table = data.table(sensor);
        // Subjects of the test folder that are also in PATH would be tested on their own
        // training steps: they are left out of the test.
        let test_table = test_data.map(|t| t.table_without(sensor, &data.names));
        let mut names = data.names.clone();
        if let Some(t) = test_data {
            names.extend(t.names.iter().cloned());
        }
        for m in methods {
            let params = ForestParams {
                group_bootstrap: m.group_bootstrap,
                max_depth: forest.max_depth.or(m.max_depth),
                ..forest.params()
            };
            for &task in tasks {
                for v in validations {
                    let t0 = Instant::now();
                    let val = match *v {
                        "10fold" | "10fold_steps" => Some(Validation::TenFold),
                        "subject" | "loso" => Some(Validation::Subject),
                        _ => None,
                    };
                    let result = match (&test_table, val) {
                        (Some(tt), _) => holdout(
                            &table,
                            tt,
                            &data.demographics,
                            test_data.map_or(&[][..], |d| &d.demographics[..]),
                            &m.columns,
                            task,
                            &params,
                        ),
                        (None, Some(val)) => evaluate_with_fold_seed(
                            &table,
                            &data.demographics,
                            &m.columns,
                            task,
                            val,
                            &params,
                            forest.fold_seed.unwrap_or(params.seed),
                        ),
                        (None, None) => continue,
                    };
                    let secs = t0.elapsed().as_secs_f64();
                    match result {
                        Ok(e) => rows.extend(rows_json(&e, sensor, m, &names, secs)),
                        Err(e) => rows.push(skipped_row(
                            task,
                            sensor,
                            m,
                            val.map_or("holdout", validation_label),
                            e.to_string(),
                        )),
                    }
                }
            }
        }
    }
    rows
}

/// The evaluation's rows as a text table.
fn print_rows(out: &mut impl Write, rows: &[Value]) -> Result<(), Error> {
    writeln!(
        out,
        "\n{:<5} {:<13} {:<12} {:<8} {:<12} {:<7} {:>5} {:>6} {:>15} {:>7} {:>16} {:>7}",
        "sens.",
        "task",
        "method",
        "feat",
        "validation",
        "level",
        "subj",
        "rate %",
        "95 % CI",
        "base %",
        "RMSE (95 % CI)",
        "base"
    )?;
    let f = |v: &Value| v.as_f64().map_or("—".to_owned(), |x| format!("{x:.1}"));
    let ci = |v: &Value| match (v[0].as_f64(), v[1].as_f64()) {
        (Some(a), Some(b)) => format!("{a:.1}–{b:.1}"),
        _ => "—".to_owned(),
    };
    let s = |r: &Value, k: &str| r[k].as_str().unwrap_or("").to_owned();
    for r in rows {
        if let Some(why) = r["skipped"].as_str() {
            writeln!(
                out,
                "{:<5} {:<13} {:<12} {:<8} {:<12} skipped: {why}",
                s(r, "sensor"),
                s(r, "task"),
                s(r, "method"),
                s(r, "features"),
                s(r, "validation")
            )?;
            continue;
        }
        let rmse = match r["rmse"].as_f64() {
            Some(x) => format!("{x:.1} ({})", ci(&r["rmse_ci95"])),
            None => "—".to_owned(),
        };
        writeln!(
            out,
            "{:<5} {:<13} {:<12} {:<8} {:<12} {:<7} {:>5} {:>6} {:>15} {:>7} {:>16} {:>7}",
            s(r, "sensor"),
            s(r, "task"),
            s(r, "method"),
            s(r, "features"),
            s(r, "validation"),
            s(r, "level"),
            r["n_subjects"],
            f(&r["class_rate_pct"]),
            ci(&r["ci95_pct"]),
            f(&r["baseline_class_rate_pct"]),
            rmse,
            f(&r["baseline_rmse"]),
        )?;
    }
    Ok(())
}

/// `fewimu biometrics features`: `DIR/steps.csv` with the folds of every task, then the
/// gait features.
pub fn features(
    layout: Layout,
    paths: &[PathBuf],
    dir: &Path,
    seed: u64,
    out: &mut impl Write,
) -> Result<(), Error> {
    let sensors: Vec<String> = layout.sensors().iter().map(|s| (*s).to_owned()).collect();
    let data = read_all(layout, paths, &sensors, Split::All)?;
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.to_owned(),
        source,
    })?;
    let mut csv = String::from("subject,trial,sensor,start,end,gender,height_cm,age_years");
    for n in FEATURE_NAMES.iter() {
        csv.push(',');
        csv.push_str(n);
    }
    for t in Task::ALL {
        csv.push_str(&format!(",fold_{}", t.name()));
    }
    for n in fewimu_biometrics::gait::gait_names() {
        csv.push(',');
        csv.push_str(n);
    }
    csv.push('\n');
    let mut rows = 0;
    for sensor in &sensors {
        let table = data.table(sensor);
        let folds: Vec<Vec<Option<usize>>> = Task::ALL
            .iter()
            .map(|&t| task_folds(&table, &data.demographics, t, Validation::TenFold, seed).0)
            .collect();
        let mut row = 0;
        for r in data.recordings.iter().filter(|r| r.sensor == *sensor) {
            let d = data.demographics[r.subject];
            for (j, &(a, b)) in r.steps.iter().enumerate() {
                let o = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
                csv.push_str(&format!(
                    "{},{},{},{a},{b},{},{},{}",
                    data.names[r.subject],
                    r.trial,
                    sensor,
                    d.gender
                        .map_or("", |g| if g == Gender::Female { "F" } else { "M" }),
                    o(d.height_cm),
                    o(d.age_years)
                ));
                for v in &r.features[j * FEATURES..(j + 1) * FEATURES] {
                    csv.push_str(&format!(",{v:?}"));
                }
                for f in &folds {
                    csv.push_str(&format!(",{}", f[row].map_or(-1, |x| x as i64)));
                }
                for v in &r.gait[j * GAIT_FEATURES..(j + 1) * GAIT_FEATURES] {
                    csv.push_str(&format!(",{v:?}"));
                }
                csv.push('\n');
                row += 1;
            }
        }
        rows += row;
    }
    let file = dir.join("steps.csv");
    std::fs::write(&file, csv).map_err(|source| Error::Io {
        path: file.clone(),
        source,
    })?;
    writeln!(
        out,
        "{}: {rows} steps of {} subjects ({})",
        file.display(),
        data.names.len(),
        layout.name()
    )?;
    Ok(())
}

/// `fewimu biometrics train`: `method` (`dissertation`, `gait`) sets the feature set and
/// the bootstrap unless `features` names a feature set.
#[allow(clippy::too_many_arguments)]
pub fn train(
    layout: Layout,
    paths: &[PathBuf],
    sensor: Option<&str>,
    method: &str,
    features: Option<&str>,
    forest: ForestArgs,
    model_path: &Path,
    out: &mut impl Write,
) -> Result<(), Error> {
    let m = match method {
        "dissertation" => DISSERTATION,
        "gait" => GAIT,
        _ => {
            return Err(Error::Usage(format!(
                "--method {method}: expected dissertation or gait"
            )))
        }
    };
    let set = match features {
        None => m.features,
        Some(f) => parse_feature_set(f).ok_or_else(|| {
            Error::Usage(format!(
                "--features {f}: expected all, acc, gyr, gait, gait-step or all+gait"
            ))
        })?,
    };
    let sensor = sensor.unwrap_or(layout.sensors()[0]);
    chosen(layout.sensors(), &[sensor.to_owned()], "sensor")?;
    let sensors = vec![sensor.to_owned()];
    let data = read_all(layout, paths, &sensors, Split::All)?;
    let path = paths.first().map_or(Path::new(""), PathBuf::as_path);
    let params = ForestParams {
        group_bootstrap: m.group_bootstrap,
        max_depth: forest.max_depth.or(m.max_depth),
        ..forest.params()
    };
    let t0 = Instant::now();
    let mut model = Model::train(
        &data.table(sensor),
        &data.demographics,
        sensor,
        set,
        data.rate_hz,
        &params,
    )
    .map_err(|e| Error::Usage(format!("{}: {e}", path.display())))?;
    // Under the names the database gives them, so the app can tell a subject it saw.
    model.subjects = match layout {
        Layout::Voisard => data
            .names
            .iter()
            .map(fewimu_motiondb::import::names::voisard_actor)
            .collect(),
        Layout::Sisfall => data.names.clone(),
    };
    let secs = t0.elapsed().as_secs_f64();
    let bytes = match model_path.extension().and_then(|e| e.to_str()) {
        Some("json") => serde_json::to_vec(&model.to_json()).unwrap_or_default(),
        Some("bin") => model.to_bytes(),
        _ => {
            return Err(Error::Usage(format!(
                "{}: the model file must end in .bin or .json",
                model_path.display()
            )))
        }
    };
    std::fs::write(model_path, &bytes).map_err(|source| Error::Io {
        path: model_path.to_owned(),
        source,
    })?;
    writeln!(
        out,
        "{}: {} steps of {} subjects, sensor {sensor}, features {}, {} trees per task, {:.1} s, {} KB",
        model_path.display(),
        model.trained_steps,
        model.trained_subjects,
        feature_set_name(set),
        forest.trees,
        secs,
        bytes.len() / 1024
    )?;
    for (t, f) in MODEL_TASKS.iter().zip(&model.forests) {
        if f.is_none() {
            writeln!(
                out,
                "  {}: not trained (the subjects hold one class or no values)",
                t.name()
            )?;
        }
    }
    Ok(())
}

fn load_model(path: &Path) -> Result<Model, Error> {
    let bytes = read_file(path)?;
    let fail = |e: fewimu_biometrics::Error| Error::Usage(format!("{}: {e}", path.display()));
    if bytes.first() == Some(&b'{') {
        let v: Value = serde_json::from_slice(&bytes)
            .map_err(|e| Error::Usage(format!("{}: not JSON: {e}", path.display())))?;
        Model::from_json(&v).map_err(fail)
    } else {
        Model::from_bytes(&bytes).map_err(fail)
    }
}

/// `fewimu biometrics predict`.
pub fn predict(
    file: &Path,
    model_path: &Path,
    json_out: bool,
    out: &mut impl Write,
) -> Result<(), Error> {
    let model = load_model(model_path)?;
    let (rate, steps, features, gait) = recording_steps(file, None, &model.segment_params())?;
    let rows: Vec<f64> = features
        .chunks_exact(FEATURES)
        .zip(gait.chunks_exact(GAIT_FEATURES))
        .flat_map(|(a, b)| a.iter().chain(b).copied())
        .collect();
    let p = model
        .predict_rows(&rows, rate)
        .map_err(|e| Error::Usage(format!("{}: {e}", file.display())))?;
    let mut tasks = Vec::new();
    let (mut ci, mut vi) = (0, 0);
    for (i, t) in MODEL_TASKS.iter().enumerate() {
        let per_step = p.per_step[i].clone();
        if t.is_regression() {
            let v = p.values[vi];
            vi += 1;
            tasks.push(json!({"task": t.name(), "unit": t.unit(), "mean": v.map(|v| v.mean), "sd": v.map(|v| v.sd), "per_step": per_step}));
        } else {
            let c = p.classes[ci].clone();
            ci += 1;
            tasks.push(json!({"task": t.name(), "classes": t.classes(), "class": c.as_ref().map(|c| c.name), "confidence": c.as_ref().map(|c| c.confidence), "agreement": c.as_ref().map(|c| c.agreement), "per_step_probabilities": per_step}));
        }
    }
    if json_out {
        let v = json!({
            "file": file.display().to_string(),
            "model": model_path.display().to_string(),
            "sensor": model.sensor,
            "rate_hz": rate,
            "steps": steps.iter().map(|&(a, b)| [a, b]).collect::<Vec<_>>(),
            "tasks": tasks,
        });
        crate::error::print_json(out, &v)?;
        return Ok(());
    }
    writeln!(
        out,
        "{}: {} steps ({} Hz), model {} ({} sensor)",
        file.display(),
        p.steps,
        rate,
        model_path.display(),
        model.sensor
    )?;
    for t in &tasks {
        if let Some(c) = t["class"].as_str() {
            writeln!(
                out,
                "  {:<10} {:<12} confidence {:.0} %, {:.0} % of steps agree",
                t["task"].as_str().unwrap_or(""),
                c,
                100.0 * t["confidence"].as_f64().unwrap_or(0.0),
                100.0 * t["agreement"].as_f64().unwrap_or(0.0)
            )?;
        } else if let Some(m) = t["mean"].as_f64() {
            writeln!(
                out,
                "  {:<10} {m:.1} ± {:.1} {}",
                t["task"].as_str().unwrap_or(""),
                t["sd"].as_f64().unwrap_or(0.0),
                t["unit"].as_str().unwrap_or("")
            )?;
        } else {
            writeln!(
                out,
                "  {:<10} not in the model",
                t["task"].as_str().unwrap_or("")
            )?;
        }
    }
    Ok(())
}

/// `fewimu biometrics bench`: the anchor, a random `rows × cols` matrix with
/// random binary labels, one thread.
pub fn bench(
    rows: usize,
    cols: usize,
    trees: usize,
    json_out: bool,
    out: &mut impl Write,
) -> Result<(), Error> {
    use linfa::traits::Fit;
    use rand::{Rng, SeedableRng};
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(0);
    let x = ndarray::Array2::from_shape_fn((rows, cols), |_| rng.gen::<f64>());
    let y: ndarray::Array1<usize> = (0..rows).map(|_| rng.gen_range(0..2)).collect();
    let ds = linfa::Dataset::new(x.clone(), y);
    let params = ForestParams {
        trees,
        ..ForestParams::default()
    };
    let t0 = Instant::now();
    let model = params
        .classifier()
        .fit(&ds)
        .map_err(|e| Error::Usage(format!("bench: {e}")))?;
    let fit_s = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let p = model
        .predict_classes(x.view())
        .map_err(|e| Error::Usage(format!("bench: {e}")))?;
    let predict_us = t0.elapsed().as_secs_f64() * 1e6 / rows as f64;
    let train_acc = p
        .iter()
        .zip(ds.targets.iter())
        .filter(|(a, b)| a == b)
        .count() as f64
        / rows as f64;
    let v = json!({"rows": rows, "cols": cols, "trees": trees, "max_features": params.max_features, "fit_s": fit_s, "predict_us_per_row": predict_us, "nodes": model.nodes.len(), "training_accuracy": train_acc});
    if json_out {
        writeln!(out, "{v}")?;
    } else {
        writeln!(out, "{rows} × {cols}, {trees} trees: fit {fit_s:.2} s, predict {predict_us:.1} µs/row, {} nodes", model.nodes.len())?;
    }
    Ok(())
}
