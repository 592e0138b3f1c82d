//! A trained estimator: the forests of the five tasks (gender; height and age classes;
//! height and age values) for one sensor placement, feature set and sampling rate, with
//! per-step predictions and a per-recording aggregate, saved as compact binary or JSON.
//!
//! The aggregate over a recording's steps is the soft vote: the class of highest mean
//! probability, with that mean as its **confidence** and the share of steps whose own
//! best class it is as its **agreement**; for the values, the mean of the steps'
//! estimates and their standard deviation.
//!
//! Binary layout (little-endian): `FWBIOM` magic, `u32` version (1), `u32` length and
//! the UTF-8 JSON header (sensor, features, rate, training summary, the forests' kinds),
//! then per forest `u32` counts and the arrays `roots: u32`, `nodes: (f64, u32, u32)`,
//! `leaf_values: f32`, `importance_pct: f64`. JSON holds the same with the arrays inline.

use ndarray::{Array1, ArrayView2};
use serde_json::{json, Value};

use crate::error::{Error, Result};
use crate::eval::StepTable;
use crate::features::{column_name, FeatureSet, FEATURES, ROW_WIDTH};
use crate::forest::{argmax, ForestParams, Kind, Node, RandomForest, LEAF};
use crate::tasks::{Demographics, Gender, Label, Task};

/// The tasks a model holds, in its order.
pub const MODEL_TASKS: [Task; 5] = [
    Task::Gender,
    Task::Height,
    Task::Age,
    Task::HeightCm,
    Task::AgeYears,
];

const MAGIC: &[u8; 6] = b"FWBIOM";
const VERSION: u32 = 1;

/// A trained model.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Sensor placement it was trained on (`lb`, `lf`, `rf`, …).
    pub sensor: String,
    /// Feature set.
    pub feature_set: FeatureSet,
    /// Sampling rate of the training recordings, Hz (features in frames depend on it).
    pub rate_hz: f64,
    /// Steps and subjects trained on.
    pub trained_steps: usize,
    /// Subjects trained on.
    pub trained_subjects: usize,
    /// Names of the subjects trained on, when the caller gives them (so a later
    /// prediction can say whether its subject was in the training data).
    pub subjects: Vec<String>,
    /// One forest per [`MODEL_TASKS`] entry, `None` when the training data could not
    /// train it (one class only, or no values).
    pub forests: Vec<Option<RandomForest>>,
}

/// One class estimate over a recording.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassEstimate {
    /// Class index.
    pub class: usize,
    /// Its name.
    pub name: &'static str,
    /// Mean probability of the class over the steps.
    pub confidence: f64,
    /// Share of steps whose best class it is.
    pub agreement: f64,
}

/// One value estimate over a recording.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValueEstimate {
    /// Mean of the steps' estimates.
    pub mean: f64,
    /// Their standard deviation.
    pub sd: f64,
}

/// A model's output on one recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Per [`MODEL_TASKS`] task with a forest: per step, the class probabilities (or the
    /// value, one number), `steps × classes` row-major.
    pub per_step: Vec<Option<Vec<f64>>>,
    /// Per classification task: the aggregate.
    pub classes: Vec<Option<ClassEstimate>>,
    /// Per regression task: the aggregate.
    pub values: Vec<Option<ValueEstimate>>,
    /// Steps predicted.
    pub steps: usize,
}

impl Model {
    /// Trains every task that the table can train, on all its rows.
    pub fn train(
        table: &StepTable,
        demographics: &[Demographics],
        sensor: &str,
        feature_set: FeatureSet,
        rate_hz: f64,
        params: &ForestParams,
    ) -> Result<Model> {
        if table.rows() == 0 {
            return Err(Error::Training("no steps to train on".into()));
        }
        let columns = feature_set.columns();
        table.check_columns(&columns)?;
        let mut forests = Vec::new();
        let mut subjects: Vec<usize> = table.subject.clone();
        subjects.sort_unstable();
        subjects.dedup();
        for task in MODEL_TASKS {
            let rows: Vec<usize> = (0..table.rows())
                .filter(|&i| {
                    demographics
                        .get(table.subject[i])
                        .is_some_and(|d| task.label(d).is_some())
                })
                .collect();
            let label = |i: usize| task.label(&demographics[table.subject[i]]);
            let x = table.matrix(&rows, &columns);
            let groups: Vec<usize> = rows.iter().map(|&i| table.subject[i]).collect();
            let forest = if task.is_regression() {
                let y: Array1<f64> = rows
                    .iter()
                    .map(|&i| match label(i) {
                        Some(Label::Value(v)) => v,
                        _ => f64::NAN,
                    })
                    .collect();
                (!rows.is_empty())
                    .then(|| {
                        params.regressor().fit_grouped(
                            x.view(),
                            y.as_slice().unwrap_or(&[]),
                            Some(&groups),
                        )
                    })
                    .transpose()?
            } else {
                let y: Array1<usize> = rows
                    .iter()
                    .map(|&i| match label(i) {
                        Some(Label::Class(c)) => c,
                        _ => 0,
                    })
                    .collect();
                let mut distinct = y.to_vec();
                distinct.sort_unstable();
                distinct.dedup();
                (distinct.len() >= 2)
                    .then(|| {
                        params.classifier().fit_grouped(
                            x.view(),
                            y.as_slice().unwrap_or(&[]),
                            Some(&groups),
                        )
                    })
                    .transpose()?
            };
            forests.push(forest);
        }
        if forests.iter().all(Option::is_none) {
            return Err(Error::Training(
                "the training subjects have no usable labels (gender, height or age)".into(),
            ));
        }
        Ok(Model {
            sensor: sensor.to_owned(),
            feature_set,
            rate_hz,
            trained_steps: table.rows(),
            trained_subjects: subjects.len(),
            subjects: Vec::new(),
            forests,
        })
    }

    /// How recordings are cut into steps for this model's sensor placement.
    pub fn segment_params(&self) -> crate::segment::SegmentParams {
        crate::segment::SegmentParams::for_sensor(&self.sensor)
    }

    /// Predicts every task from full rows of a recording's steps (`steps × ROW_WIDTH`:
    /// the 56, then the gait features), at the model's rate: what a model of any feature
    /// set takes.
    pub fn predict_rows(&self, rows: &[f64], rate_hz: f64) -> Result<Prediction> {
        if rows.len() % ROW_WIDTH != 0 {
            return Err(Error::Training(format!(
                "{} values are not whole rows of {ROW_WIDTH} (the 56 and the gait features)",
                rows.len()
            )));
        }
        self.predict_width(rows, ROW_WIDTH, rate_hz)
    }

    /// Predicts every task from the features of a recording's steps (`steps × 56`), at the
    /// model's rate. A model of a gait feature set needs [`Model::predict_rows`].
    pub fn predict(&self, features: &[f64], rate_hz: f64) -> Result<Prediction> {
        if self.feature_set.uses_gait() {
            return Err(Error::Training(format!(
                "the model uses the gait features ({}): give whole rows of {ROW_WIDTH}",
                feature_set_name(self.feature_set)
            )));
        }
        self.predict_width(features, FEATURES, rate_hz)
    }

    fn predict_width(&self, features: &[f64], width: usize, rate_hz: f64) -> Result<Prediction> {
        if (rate_hz - self.rate_hz).abs() > 1e-6 * self.rate_hz {
            return Err(Error::Training(format!(
                "the model was trained on {} Hz recordings and this one is {rate_hz} Hz: \
                 step lengths in frames differ; resample it to {} Hz",
                self.rate_hz, self.rate_hz
            )));
        }
        if features.len() % width != 0 {
            return Err(Error::Training(format!(
                "{} feature values are not whole rows of {width}",
                features.len()
            )));
        }
        let steps = features.len() / width;
        if steps == 0 {
            return Err(Error::NoSteps(
                "the recording has no steps to predict from".into(),
            ));
        }
        let columns = self.feature_set.columns();
        let all = ArrayView2::from_shape((steps, width), features)
            .map_err(|e| Error::Training(e.to_string()))?;
        let x = all.select(ndarray::Axis(1), &columns);
        let mut out = Prediction {
            per_step: Vec::new(),
            classes: Vec::new(),
            values: Vec::new(),
            steps,
        };
        for (task, forest) in MODEL_TASKS.iter().zip(&self.forests) {
            let Some(f) = forest else {
                out.per_step.push(None);
                if task.is_regression() {
                    out.values.push(None);
                } else {
                    out.classes.push(None);
                }
                continue;
            };
            let v = f.predict_values(x.view())?;
            if task.is_regression() {
                let mean = v.iter().sum::<f64>() / steps as f64;
                let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / steps as f64).sqrt();
                out.values.push(Some(ValueEstimate { mean, sd }));
            } else {
                let k = f.classes();
                let mut mean = vec![0.0; k];
                let mut votes = vec![0usize; k];
                for p in v.chunks_exact(k) {
                    mean.iter_mut()
                        .zip(p)
                        .for_each(|(m, x)| *m += x / steps as f64);
                    votes[argmax(p)] += 1;
                }
                let class = argmax(&mean);
                out.classes.push(Some(ClassEstimate {
                    class,
                    name: task.classes().get(class).copied().unwrap_or("?"),
                    confidence: mean[class],
                    agreement: votes[class] as f64 / steps as f64,
                }));
            }
            out.per_step.push(Some(v));
        }
        Ok(out)
    }

    /// The forest of a task, if trained.
    pub fn forest(&self, task: Task) -> Option<&RandomForest> {
        MODEL_TASKS
            .iter()
            .position(|&t| t == task)
            .and_then(|i| self.forests[i].as_ref())
    }

    fn header(&self) -> Value {
        json!({
            "format": "fewimu-biometrics-model",
            "version": VERSION,
            "sensor": self.sensor,
            "features": feature_set_name(self.feature_set),
            "feature_names": self.feature_set.columns().iter().map(|&c| column_name(c)).collect::<Vec<_>>(),
            "rate_hz": self.rate_hz,
            "trained_steps": self.trained_steps,
            "trained_subjects": self.trained_subjects,
            "subjects": self.subjects,
            "tasks": MODEL_TASKS.iter().zip(&self.forests).map(|(t, f)| json!({
                "task": t.name(),
                "classes": t.classes(),
                "trained": f.is_some(),
                "trees": f.as_ref().map(RandomForest::trees),
                "kind_classes": f.as_ref().map(|f| match f.kind { Kind::Classifier { classes } => classes, Kind::Regressor => 0 }),
                "features": f.as_ref().map(|f| f.features),
            })).collect::<Vec<_>>(),
        })
    }

    /// The model as compact binary (see the [module docs](self)).
    pub fn to_bytes(&self) -> Vec<u8> {
        let header = self.header().to_string();
        let mut b = Vec::new();
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&VERSION.to_le_bytes());
        b.extend_from_slice(&(header.len() as u32).to_le_bytes());
        b.extend_from_slice(header.as_bytes());
        for f in self.forests.iter().flatten() {
            let u32s = |b: &mut Vec<u8>, v: usize| b.extend_from_slice(&(v as u32).to_le_bytes());
            u32s(&mut b, f.roots.len());
            u32s(&mut b, f.nodes.len());
            u32s(&mut b, f.leaf_values.len());
            u32s(&mut b, f.importance_pct.len());
            for r in &f.roots {
                b.extend_from_slice(&r.to_le_bytes());
            }
            for n in &f.nodes {
                b.extend_from_slice(&n.threshold.to_le_bytes());
                b.extend_from_slice(&n.feature.to_le_bytes());
                b.extend_from_slice(&n.next.to_le_bytes());
            }
            for v in &f.leaf_values {
                b.extend_from_slice(&v.to_le_bytes());
            }
            for v in &f.importance_pct {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        b
    }

    /// Reads a model written by [`Model::to_bytes`]; errors name the byte offset.
    pub fn from_bytes(bytes: &[u8]) -> Result<Model> {
        let mut r = Reader { bytes, at: 0 };
        if r.take(6)? != MAGIC {
            return Err(Error::Model(
                "not a fewimu biometrics model (no FWBIOM magic at byte 0)".into(),
            ));
        }
        let version = r.u32()?;
        if version != VERSION {
            return Err(Error::Model(format!(
                "model version {version}; this build reads version {VERSION}"
            )));
        }
        let len = r.u32()? as usize;
        let at = r.at;
        let header: Value = serde_json::from_slice(r.take(len)?)
            .map_err(|e| Error::Model(format!("header at byte {at}: {e}")))?;
        let mut forests_bin = Vec::new();
        let tasks = header_tasks(&header)?;
        for t in &tasks {
            if !t.trained {
                forests_bin.push(None);
                continue;
            }
            let (roots, nodes, leaves, imp) = (r.u32()?, r.u32()?, r.u32()?, r.u32()?);
            let mut f = RandomForest {
                kind: t.kind,
                features: t.features,
                nodes: Vec::new(),
                roots: Vec::new(),
                leaf_values: Vec::new(),
                importance_pct: Vec::new(),
            };
            let size = [(roots, 4u64), (nodes, 16), (leaves, 4), (imp, 8)]
                .iter()
                .map(|&(n, b)| u64::from(n) * b)
                .sum::<u64>();
            r.need(usize::try_from(size).unwrap_or(usize::MAX))?;
            for _ in 0..roots {
                f.roots.push(r.u32()?);
            }
            for _ in 0..nodes {
                f.nodes.push(Node {
                    threshold: r.f64()?,
                    feature: r.u32()?,
                    next: r.u32()?,
                });
            }
            for _ in 0..leaves {
                f.leaf_values.push(f32::from_le_bytes(r.array()?));
            }
            for _ in 0..imp {
                f.importance_pct.push(r.f64()?);
            }
            forests_bin.push(Some(f));
        }
        if r.at != bytes.len() {
            return Err(Error::Model(format!(
                "{} bytes after the model's end at byte {}",
                bytes.len() - r.at,
                r.at
            )));
        }
        model_from(&header, forests_bin)
    }

    /// The model as one JSON document (see the [module docs](self)).
    pub fn to_json(&self) -> Value {
        let mut h = self.header();
        h["forests"] = Value::Array(
            self.forests
                .iter()
                .map(|f| match f {
                    None => Value::Null,
                    Some(f) => json!({
                        "roots": f.roots,
                        "threshold": f.nodes.iter().map(|n| n.threshold).collect::<Vec<_>>(),
                        "feature": f.nodes.iter().map(|n| if n.feature == LEAF { -1 } else { i64::from(n.feature) }).collect::<Vec<_>>(),
                        "next": f.nodes.iter().map(|n| n.next).collect::<Vec<_>>(),
                        "leaf_values": f.leaf_values,
                        "importance_pct": f.importance_pct,
                    }),
                })
                .collect(),
        );
        h
    }

    /// Reads a model written by [`Model::to_json`].
    pub fn from_json(v: &Value) -> Result<Model> {
        let tasks = header_tasks(v)?;
        let forests = v["forests"]
            .as_array()
            .ok_or_else(|| Error::Model("no \"forests\" list".into()))?;
        if forests.len() != tasks.len() {
            return Err(Error::Model(format!(
                "{} forests for {} tasks",
                forests.len(),
                tasks.len()
            )));
        }
        let mut out = Vec::new();
        for (i, (t, f)) in tasks.iter().zip(forests).enumerate() {
            if !t.trained {
                out.push(None);
                continue;
            }
            let arr = |k: &str| -> Result<&Vec<Value>> {
                f[k].as_array()
                    .ok_or_else(|| Error::Model(format!("forest {i}: no \"{k}\" list")))
            };
            let num = |k: &str, x: &Value| -> Result<f64> {
                x.as_f64().ok_or_else(|| {
                    Error::Model(format!("forest {i}: \"{k}\" holds {x}, not a number"))
                })
            };
            let (thr, feat, next) = (arr("threshold")?, arr("feature")?, arr("next")?);
            if thr.len() != feat.len() || thr.len() != next.len() {
                return Err(Error::Model(format!(
                    "forest {i}: node lists of different lengths"
                )));
            }
            let mut nodes = Vec::with_capacity(thr.len());
            for j in 0..thr.len() {
                let fe = num("feature", &feat[j])?;
                nodes.push(Node {
                    threshold: num("threshold", &thr[j])?,
                    feature: if fe < 0.0 { LEAF } else { fe as u32 },
                    next: num("next", &next[j])? as u32,
                });
            }
            out.push(Some(RandomForest {
                kind: t.kind,
                features: t.features,
                nodes,
                roots: arr("roots")?
                    .iter()
                    .map(|x| num("roots", x).map(|v| v as u32))
                    .collect::<Result<_>>()?,
                leaf_values: arr("leaf_values")?
                    .iter()
                    .map(|x| num("leaf_values", x).map(|v| v as f32))
                    .collect::<Result<_>>()?,
                importance_pct: arr("importance_pct")?
                    .iter()
                    .map(|x| num("importance_pct", x))
                    .collect::<Result<_>>()?,
            }));
        }
        model_from(v, out)
    }
}

/// `all`, `acc` or `gyr`.
pub fn feature_set_name(f: FeatureSet) -> &'static str {
    match f {
        FeatureSet::All => "all",
        FeatureSet::Acceleration => "acc",
        FeatureSet::Gyroscope => "gyr",
        FeatureSet::Gait => "gait",
        FeatureSet::GaitStep => "gait-step",
        FeatureSet::AllGait => "all+gait",
    }
}

/// The feature set called `all`, `acc`, `gyr`, `gait`, `gait-step` or `all+gait`.
pub fn parse_feature_set(s: &str) -> Option<FeatureSet> {
    match s {
        "all" => Some(FeatureSet::All),
        "acc" => Some(FeatureSet::Acceleration),
        "gyr" => Some(FeatureSet::Gyroscope),
        "gait" => Some(FeatureSet::Gait),
        "gait-step" => Some(FeatureSet::GaitStep),
        "all+gait" => Some(FeatureSet::AllGait),
        _ => None,
    }
}

struct HeaderTask {
    trained: bool,
    kind: Kind,
    features: usize,
}

fn header_tasks(h: &Value) -> Result<Vec<HeaderTask>> {
    if h["format"] != "fewimu-biometrics-model" {
        return Err(Error::Model(
            "not a fewimu biometrics model (format field)".into(),
        ));
    }
    let tasks = h["tasks"]
        .as_array()
        .ok_or_else(|| Error::Model("header: no \"tasks\" list".into()))?;
    if tasks.len() != MODEL_TASKS.len() {
        return Err(Error::Model(format!(
            "header: {} tasks, {} expected",
            tasks.len(),
            MODEL_TASKS.len()
        )));
    }
    tasks
        .iter()
        .zip(MODEL_TASKS)
        .map(|(t, task)| {
            if t["task"] != task.name() {
                return Err(Error::Model(format!(
                    "header: task {} where {} was expected",
                    t["task"],
                    task.name()
                )));
            }
            let trained = t["trained"].as_bool().unwrap_or(false);
            let classes = t["kind_classes"].as_u64().unwrap_or(0) as usize;
            if trained
                && !task.is_regression()
                && !(2..=crate::forest::MAX_CLASSES).contains(&classes)
            {
                return Err(Error::Model(format!(
                    "header: task {} has {classes} classes",
                    task.name()
                )));
            }
            Ok(HeaderTask {
                trained,
                kind: if task.is_regression() {
                    Kind::Regressor
                } else {
                    Kind::Classifier { classes }
                },
                features: t["features"].as_u64().unwrap_or(0) as usize,
            })
        })
        .collect()
}

fn model_from(h: &Value, forests: Vec<Option<RandomForest>>) -> Result<Model> {
    let feature_set = h["features"]
        .as_str()
        .and_then(parse_feature_set)
        .ok_or_else(|| {
            Error::Model(format!(
                "header: features {} is not all, acc, gyr, gait, gait-step or all+gait",
                h["features"]
            ))
        })?;
    let columns = feature_set.columns().len();
    for (i, f) in forests.iter().enumerate() {
        if let Some(f) = f {
            check_forest(f, columns)
                .map_err(|e| Error::Model(format!("{}: {e}", MODEL_TASKS[i].name())))?;
        }
    }
    Ok(Model {
        sensor: h["sensor"].as_str().unwrap_or("").to_owned(),
        feature_set,
        rate_hz: h["rate_hz"]
            .as_f64()
            .filter(|r| *r > 0.0)
            .ok_or_else(|| Error::Model("header: no rate_hz".into()))?,
        trained_steps: h["trained_steps"].as_u64().unwrap_or(0) as usize,
        trained_subjects: h["trained_subjects"].as_u64().unwrap_or(0) as usize,
        subjects: h["subjects"]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|s| s.as_str().map(str::to_owned))
                    .collect()
            })
            .unwrap_or_default(),
        forests,
    })
}

/// Every index in range, so prediction cannot run off an array.
fn check_forest(f: &RandomForest, columns: usize) -> std::result::Result<(), String> {
    if f.features != columns {
        return Err(format!("{} features, the set has {columns}", f.features));
    }
    let per = f.classes();
    let leaves = f.leaf_values.len() / per.max(1);
    if f.leaf_values.len() % per.max(1) != 0 {
        return Err("leaf values are not whole rows".into());
    }
    for &r in &f.roots {
        if r as usize >= f.nodes.len() {
            return Err(format!("root {r} beyond the {} nodes", f.nodes.len()));
        }
    }
    for (i, n) in f.nodes.iter().enumerate() {
        if n.feature == LEAF {
            if n.next as usize >= leaves {
                return Err(format!(
                    "node {i}: leaf {} beyond the {leaves} leaves",
                    n.next
                ));
            }
        } else if n.feature as usize >= columns
            || n.next as usize <= i + 1
            || n.next as usize >= f.nodes.len()
            || i + 1 >= f.nodes.len()
        {
            return Err(format!(
                "node {i}: feature {} or child {} out of range",
                n.feature, n.next
            ));
        }
    }
    if f.importance_pct.len() != columns {
        return Err("importance of the wrong length".into());
    }
    Ok(())
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn need(&self, n: usize) -> Result<()> {
        if self.bytes.len() - self.at < n {
            return Err(Error::Model(format!(
                "truncated: {n} bytes needed at byte {}, {} left",
                self.at,
                self.bytes.len() - self.at
            )));
        }
        Ok(())
    }

    fn take(&mut self, n: usize) -> Result<&[u8]> {
        self.need(n)?;
        let s = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N]> {
        let s = self.take(N)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }

    fn u32(&mut self) -> Result<u32> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_le_bytes(self.array()?))
    }
}

/// The subjects' gender as class probabilities' first column: P(female).
pub fn female_probability(per_step: &[f64]) -> Vec<f64> {
    per_step
        .chunks_exact(2)
        .map(|p| p[Gender::Female as usize])
        .collect()
}
