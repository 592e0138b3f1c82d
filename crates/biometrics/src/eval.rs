//! Validation (§4.3): stratified 10-fold over steps and leave one subject out, with the
//! metrics of the dissertation's tables.
//!
//! * **Folds.** `10fold`: each stratum's rows (the task's class; the height or age class
//!   for a regression) are shuffled with the seed and dealt to the folds in turn, the
//!   dealing carrying on from one stratum to the next, so folds differ in size by at most
//!   one row and every class is spread evenly. `subject`: one fold per subject.
//!   A fold whose training rows hold a single class cannot train a classifier; it is
//!   skipped and reported, its rows counted as not tested.
//! * **Class rate** = correctly classified test steps / test steps, pooled over folds.
//! * **Sensitivity, specificity, PPV** come from the pooled confusion matrix (rows: true
//!   class, columns: predicted). For two classes they are those of the first class taken
//!   as positive (female for gender). For three they are computed one class against the
//!   rest and averaged over the classes with test steps (sensitivity, specificity) or
//!   with predicted steps (PPV) — the macro average.
//! * **χ² p-value**: Pearson's test of independence of true and predicted class on the
//!   confusion matrix, empty rows and columns dropped, `(r − 1)(c − 1)` degrees of
//!   freedom; small p = the predictions carry information about the class.
//! * **Subject rate**: a subject is assigned the class of highest mean probability over
//!   its test steps; the share of subjects right.
//! * **RMSE** of a regression over the test steps, and per group of subjects (each gender,
//!   each class of the quantity).

use ndarray::Array2;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::error::{Error, Result};
use crate::features::{FEATURES, ROW_WIDTH};
use crate::forest::{argmax, ForestParams};
use crate::gait::GAIT_FEATURES;
use crate::tasks::{Demographics, Gender, Label, Task};

/// A validation scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Validation {
    /// Stratified 10-fold over steps.
    TenFold,
    /// Leave one subject out.
    Subject,
    /// Train on some subjects, test on the others ([`evaluate_split`]).
    Holdout,
}

impl Validation {
    /// `10fold` or `subject`.
    pub fn name(self) -> &'static str {
        match self {
            Validation::TenFold => "10fold",
            Validation::Subject => "subject",
            Validation::Holdout => "holdout",
        }
    }

    /// The scheme called `name`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "10fold" => Some(Validation::TenFold),
            "subject" => Some(Validation::Subject),
            _ => None,
        }
    }
}

/// Steps of many subjects: the features of each step and whose step it is.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepTable {
    /// `rows × 56`, row-major (see [`crate::features`]).
    pub features: Vec<f64>,
    /// Per row: the subject's index into the demographics.
    pub subject: Vec<usize>,
    /// `rows × GAIT_FEATURES` ([`crate::gait`]), row-major, when every row has them;
    /// empty otherwise (then only the 56 can be used).
    pub gait: Vec<f64>,
}

impl StepTable {
    /// Number of steps.
    pub fn rows(&self) -> usize {
        self.subject.len()
    }

    /// Appends the steps of one recording of `subject` (`steps × 56` features); returns
    /// the rows added.
    pub fn push(&mut self, subject: usize, features: &[f64]) -> Result<usize> {
        if features.len() % FEATURES != 0 {
            return Err(Error::Training(format!(
                "{} feature values are not whole rows of {FEATURES}",
                features.len()
            )));
        }
        let rows = features.len() / FEATURES;
        self.features.extend_from_slice(features);
        self.subject.extend(std::iter::repeat_n(subject, rows));
        Ok(rows)
    }

    /// Appends the steps of one recording with their gait features (`steps × 56` and
    /// `steps × GAIT_FEATURES`); returns the rows added. A table takes gait features for
    /// every row or for none.
    pub fn push_gait(&mut self, subject: usize, features: &[f64], gait: &[f64]) -> Result<usize> {
        if self.gait.len() != self.rows() * GAIT_FEATURES {
            return Err(Error::Training(
                "the table's earlier rows have no gait features".into(),
            ));
        }
        let rows = features.len() / FEATURES;
        if gait.len() != rows * GAIT_FEATURES {
            return Err(Error::Training(format!(
                "{} gait values for {rows} steps of {GAIT_FEATURES}",
                gait.len()
            )));
        }
        let added = self.push(subject, features)?;
        self.gait.extend_from_slice(gait);
        Ok(added)
    }

    /// Whether every row has its gait features.
    pub fn has_gait(&self) -> bool {
        self.gait.len() == self.rows() * GAIT_FEATURES && self.rows() > 0
    }

    /// Checks that `columns` exist in the table (the gait columns need [`Self::has_gait`]).
    pub fn check_columns(&self, columns: &[usize]) -> Result<()> {
        match columns.iter().find(|&&c| c >= ROW_WIDTH) {
            Some(c) => Err(Error::Training(format!(
                "column {c} does not exist (a row has {ROW_WIDTH})"
            ))),
            None if columns.iter().any(|&c| c >= FEATURES) && !self.has_gait() => {
                Err(Error::Training(
                    "the feature set needs the gait features, which the steps lack".into(),
                ))
            }
            None => Ok(()),
        }
    }

    /// The rows × `columns` matrix of `rows` (columns index a full row: the 56, then the
    /// gait features; check them first with [`Self::check_columns`]).
    pub fn matrix(&self, rows: &[usize], columns: &[usize]) -> Array2<f64> {
        Array2::from_shape_fn((rows.len(), columns.len()), |(i, j)| {
            let c = columns[j];
            if c < FEATURES {
                self.features[rows[i] * FEATURES + c]
            } else {
                self.gait[rows[i] * GAIT_FEATURES + c - FEATURES]
            }
        })
    }
}

/// Stratified `k`-fold assignment (see the [module docs](self)): `None` rows are in no
/// fold.
pub fn stratified_folds(strata: &[Option<usize>], k: usize, seed: u64) -> Vec<Option<usize>> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let classes = strata.iter().flatten().copied().max().map_or(0, |m| m + 1);
    let mut fold = vec![None; strata.len()];
    let mut next = 0;
    for c in 0..classes {
        let mut rows: Vec<usize> = (0..strata.len())
            .filter(|&i| strata[i] == Some(c))
            .collect();
        rows.shuffle(&mut rng);
        for r in rows {
            fold[r] = Some(next % k);
            next += 1;
        }
    }
    fold
}

/// The folds of a task on a table: per row, its fold or `None` when the row is not in the
/// task; and the number of folds.
pub fn task_folds(
    table: &StepTable,
    demographics: &[Demographics],
    task: Task,
    validation: Validation,
    seed: u64,
) -> (Vec<Option<usize>>, usize) {
    let in_task: Vec<bool> = table
        .subject
        .iter()
        .map(|&s| task.label(&demographics[s]).is_some())
        .collect();
    match validation {
        Validation::TenFold | Validation::Holdout => {
            let strata: Vec<Option<usize>> = table
                .subject
                .iter()
                .zip(&in_task)
                .map(
                    |(&s, &inside)| match task.strata().label(&demographics[s]) {
                        Some(Label::Class(c)) if inside => Some(c),
                        _ => None,
                    },
                )
                .collect();
            (stratified_folds(&strata, 10, seed), 10)
        }
        Validation::Subject => {
            let mut subjects: Vec<usize> = table
                .subject
                .iter()
                .zip(&in_task)
                .filter(|(_, &i)| i)
                .map(|(&s, _)| s)
                .collect();
            subjects.sort_unstable();
            subjects.dedup();
            let fold = table
                .subject
                .iter()
                .zip(&in_task)
                .map(|(s, &i)| i.then(|| subjects.binary_search(s).ok()).flatten())
                .collect();
            (fold, subjects.len())
        }
    }
}

/// Classification metrics of a pooled confusion matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassMetrics {
    /// `confusion[true][predicted]`, steps.
    pub confusion: Vec<Vec<usize>>,
    /// Correct / all, percent.
    pub class_rate_pct: f64,
    /// See the [module docs](self), percent (`None` when undefined).
    pub sensitivity_pct: Option<f64>,
    /// Percent.
    pub specificity_pct: Option<f64>,
    /// Percent.
    pub ppv_pct: Option<f64>,
    /// Pearson's χ² p-value (`None` when fewer than 2 rows or columns are filled).
    pub chi2_p: Option<f64>,
}

/// The metrics of a confusion matrix (see the [module docs](self)).
pub fn class_metrics(confusion: &[Vec<usize>]) -> ClassMetrics {
    let k = confusion.len();
    let total: usize = confusion.iter().flatten().sum();
    let correct: usize = (0..k).map(|i| confusion[i][i]).sum();
    let row = |i: usize| -> usize { confusion[i].iter().sum() };
    let col = |j: usize| -> usize { confusion.iter().map(|r| r[j]).sum() };
    let one_vs_rest = |c: usize| {
        let tp = confusion[c][c] as f64;
        let fn_ = row(c) as f64 - tp;
        let fp = col(c) as f64 - tp;
        let tn = total as f64 - tp - fn_ - fp;
        let ratio = |a: f64, b: f64| (a + b > 0.0).then(|| 100.0 * a / (a + b));
        (ratio(tp, fn_), ratio(tn, fp), ratio(tp, fp))
    };
    let (sens, spec, ppv) = if k == 2 {
        one_vs_rest(0)
    } else {
        let mean = |v: Vec<f64>| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
        let with_true: Vec<usize> = (0..k).filter(|&c| row(c) > 0).collect();
        let with_pred: Vec<usize> = (0..k).filter(|&c| col(c) > 0).collect();
        (
            mean(with_true.iter().filter_map(|&c| one_vs_rest(c).0).collect()),
            mean(with_true.iter().filter_map(|&c| one_vs_rest(c).1).collect()),
            mean(with_pred.iter().filter_map(|&c| one_vs_rest(c).2).collect()),
        )
    };
    ClassMetrics {
        confusion: confusion.to_vec(),
        class_rate_pct: if total > 0 {
            100.0 * correct as f64 / total as f64
        } else {
            0.0
        },
        sensitivity_pct: sens,
        specificity_pct: spec,
        ppv_pct: ppv,
        chi2_p: chi_square_p(confusion),
    }
}

/// Pearson's χ² test of independence on a contingency table: the p-value, or `None` when
/// fewer than two rows or columns hold counts.
pub fn chi_square_p(table: &[Vec<usize>]) -> Option<f64> {
    let rows: Vec<usize> = (0..table.len())
        .filter(|&i| table[i].iter().sum::<usize>() > 0)
        .collect();
    let cols: Vec<usize> = (0..table.first().map_or(0, Vec::len))
        .filter(|&j| table.iter().map(|r| r[j]).sum::<usize>() > 0)
        .collect();
    if rows.len() < 2 || cols.len() < 2 {
        return None;
    }
    let total: f64 = table.iter().flatten().sum::<usize>() as f64;
    let mut chi2 = 0.0;
    for &i in &rows {
        let ri: f64 = table[i].iter().sum::<usize>() as f64;
        for &j in &cols {
            let cj: f64 = table.iter().map(|r| r[j]).sum::<usize>() as f64;
            let e = ri * cj / total;
            chi2 += (table[i][j] as f64 - e).powi(2) / e;
        }
    }
    let df = ((rows.len() - 1) * (cols.len() - 1)) as f64;
    Some(chi_square_sf(chi2, df))
}

/// The survival function of the χ² distribution, `P(X > x)` for `df` degrees of freedom:
/// the regularised upper incomplete gamma function `Q(df/2, x/2)`.
pub fn chi_square_sf(x: f64, df: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    gamma_q(df / 2.0, x / 2.0)
}

/// `ln Γ(x)`, Lanczos (g = 7, 9 terms; ~1e-15 relative).
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Regularised upper incomplete gamma `Q(a, x)`: the series for `x < a + 1`, the continued
/// fraction (modified Lentz) otherwise.
fn gamma_q(a: f64, x: f64) -> f64 {
    let front = (-x + a * x.ln() - ln_gamma(a)).exp();
    if x < a + 1.0 {
        let (mut sum, mut term, mut n) = (1.0 / a, 1.0 / a, a);
        for _ in 0..1000 {
            n += 1.0;
            term *= x / n;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        (1.0 - sum * front).max(0.0)
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..1000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (front * h).clamp(0.0, 1.0)
    }
}

/// The RMSE of one group of subjects.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupError {
    /// `all`, `female`, `male`, or a class name of the quantity.
    pub group: String,
    /// Test steps in the group.
    pub steps: usize,
    /// RMSE, cm or years.
    pub rmse: f64,
}

/// What one task × feature set × validation gives.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The task.
    pub task: Task,
    /// The scheme.
    pub validation: Validation,
    /// Steps tested (pooled over the folds run).
    pub test_rows: usize,
    /// Steps of the table not in the task (subject without the value or of the other
    /// gender).
    pub excluded_rows: usize,
    /// Subjects in the task.
    pub subjects: usize,
    /// Folds that could not train, each with its reason.
    pub skipped_folds: Vec<String>,
    /// Per table row: its prediction (class index or value), `None` when not tested.
    pub predictions: Vec<Option<f64>>,
    /// A classification's metrics.
    pub classes: Option<ClassMetrics>,
    /// A classification's subject rate, percent.
    pub subject_rate_pct: Option<f64>,
    /// A regression's RMSE over all test steps, then per group.
    pub rmse: Vec<GroupError>,
    /// Mean importance over the folds' forests, percent, per column used.
    pub importance_pct: Vec<f64>,
    /// The same-run baseline: each fold's test steps given the class of most training
    /// subjects (classification rate, percent) or the training steps' mean value (RMSE).
    pub baseline: f64,
    /// Per table row: the forest's output (class probabilities, or the value as one
    /// number), `None` when not tested.
    pub outputs: Vec<Option<Vec<f64>>>,
    /// Per table row: the baseline's prediction in its fold (the training majority class
    /// or the training mean), `None` when not tested.
    pub baseline_predictions: Vec<Option<f64>>,
    /// The step and subject levels ([`Level`]).
    pub levels: Vec<LevelSummary>,
    /// Per tested subject: the estimate from all their steps.
    pub per_subject: Vec<SubjectResult>,
}

/// What a figure counts: single steps, or subjects (each from all their steps).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Every test step on its own.
    Step,
    /// Each test subject's estimate from all their test steps (soft vote / mean).
    Subject,
}

impl Level {
    /// `step` or `subject`.
    pub fn name(self) -> &'static str {
        match self {
            Level::Step => "step",
            Level::Subject => "subject",
        }
    }
}

/// The figures of one level.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelSummary {
    /// The level.
    pub level: Level,
    /// Units counted: test steps or test subjects.
    pub n: usize,
    /// Test subjects.
    pub n_subjects: usize,
    /// Classification: correct / counted, percent.
    pub class_rate_pct: Option<f64>,
    /// Its Wilson 95 % interval, percent (over the units counted: at the step level it
    /// is too narrow, steps of one person not being independent).
    pub class_rate_ci95_pct: Option<(f64, f64)>,
    /// The training-majority baseline at this level, percent.
    pub baseline_class_rate_pct: Option<f64>,
    /// Regression: RMSE (cm or years).
    pub rmse: Option<f64>,
    /// Its subject-bootstrap 95 % interval ([`crate::stats::bootstrap_rmse`]).
    pub rmse_ci95: Option<(f64, f64)>,
    /// Regression: the mean absolute error.
    pub mae: Option<f64>,
    /// The training-mean baseline's RMSE at this level.
    pub baseline_rmse: Option<f64>,
}

/// One test subject's estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct SubjectResult {
    /// The subject (index into the demographics).
    pub subject: usize,
    /// Test steps.
    pub steps: usize,
    /// The true class (as a number) or value.
    pub truth: f64,
    /// The estimate: class of highest mean probability, or mean value.
    pub estimate: f64,
    /// Classification: the mean probability per class; empty for a regression.
    pub mean_probability: Vec<f64>,
    /// Regression: the standard deviation of the steps' values.
    pub sd: f64,
    /// The baseline's prediction for the subject (majority over its steps' folds, or
    /// the mean of their training means).
    pub baseline: f64,
    /// The estimate's interval over the subject's steps
    /// ([`crate::stats::SubjectEstimate::interval`]).
    pub interval: (f64, f64),
}

/// Runs one task with one validation on the `columns` of a table.
///
/// Errors when the task cannot be evaluated at all (fewer than two classes or two
/// subjects in it); single folds that cannot train are skipped and listed.
pub fn evaluate(
    table: &StepTable,
    demographics: &[Demographics],
    columns: &[usize],
    task: Task,
    validation: Validation,
    params: &ForestParams,
) -> Result<Evaluation> {
    evaluate_with_fold_seed(
        table,
        demographics,
        columns,
        task,
        validation,
        params,
        params.seed,
    )
}

/// [`evaluate`] with the 10-fold assignment drawn from `fold_seed` rather than the
/// forests' seed (to vary the forests over fixed folds).
pub fn evaluate_with_fold_seed(
    table: &StepTable,
    demographics: &[Demographics],
    columns: &[usize],
    task: Task,
    validation: Validation,
    params: &ForestParams,
    fold_seed: u64,
) -> Result<Evaluation> {
    if validation == Validation::Holdout {
        return Err(Error::Evaluation(
            "a holdout needs the test subjects: use evaluate_split".into(),
        ));
    }
    let (fold, folds) = task_folds(table, demographics, task, validation, fold_seed);
    run(
        table,
        demographics,
        columns,
        task,
        validation,
        params,
        &fold,
        folds,
    )
}

/// Trains on the subjects for which `is_test` is false and tests on the others.
pub fn evaluate_split(
    table: &StepTable,
    demographics: &[Demographics],
    columns: &[usize],
    task: Task,
    params: &ForestParams,
    is_test: &dyn Fn(usize) -> bool,
) -> Result<Evaluation> {
    let fold: Vec<Option<usize>> = table
        .subject
        .iter()
        .map(|&s| Some(usize::from(!is_test(s))))
        .collect();
    if !fold.contains(&Some(0)) {
        return Err(Error::Evaluation("no test steps".into()));
    }
    run(
        table,
        demographics,
        columns,
        task,
        Validation::Holdout,
        params,
        &fold,
        1,
    )
}

/// The labels of a task's rows, the rows that have one, and their subjects; an error
/// when the task cannot be evaluated on them.
#[allow(clippy::type_complexity)]
fn task_rows(
    table: &StepTable,
    demographics: &[Demographics],
    task: Task,
    validation: Validation,
) -> Result<(Vec<Option<Label>>, Vec<usize>, Vec<usize>)> {
    let labels: Vec<Option<Label>> = table
        .subject
        .iter()
        .map(|&s| {
            demographics
                .get(s)
                .ok_or_else(|| {
                    Error::Evaluation(format!("row of subject {s}, who has no demographics"))
                })
                .map(|d| task.label(d))
        })
        .collect::<Result<_>>()?;
    let in_task: Vec<usize> = (0..labels.len()).filter(|&i| labels[i].is_some()).collect();
    let mut subjects: Vec<usize> = in_task.iter().map(|&i| table.subject[i]).collect();
    subjects.sort_unstable();
    subjects.dedup();
    let class_of = |i: usize| match labels[i] {
        Some(Label::Class(c)) => c,
        _ => 0,
    };
    if in_task.is_empty() {
        return Err(Error::Evaluation(format!(
            "{}: no step has the label (the subjects lack the value)",
            task.name()
        )));
    }
    if !task.is_regression() {
        let mut present: Vec<usize> = in_task.iter().map(|&i| class_of(i)).collect();
        present.sort_unstable();
        present.dedup();
        if present.len() < 2 {
            return Err(Error::Evaluation(format!(
                "{}: every step is of one class ({}), nothing to tell apart",
                task.name(),
                task.classes()[present[0]]
            )));
        }
    }
    if validation == Validation::Subject && subjects.len() < 2 {
        return Err(Error::Evaluation(format!(
            "{}: one subject only, no subject-wise validation",
            task.name()
        )));
    }
    Ok((labels, in_task, subjects))
}

/// The RMSE of a regression over all tested rows, per gender and per class of the task's
/// strata.
fn rmse_groups(
    table: &StepTable,
    demographics: &[Demographics],
    task: Task,
    predictions: &[Option<f64>],
    labels: &[Option<Label>],
    tested: &[usize],
) -> Vec<GroupError> {
    let value_of = |i: usize| match labels[i] {
        Some(Label::Value(v)) => v,
        _ => f64::NAN,
    };
    let rmse_of = |group: String, rows: Vec<usize>| GroupError {
        group,
        steps: rows.len(),
        rmse: (rows
            .iter()
            .map(|&i| (predictions[i].unwrap_or(f64::NAN) - value_of(i)).powi(2))
            .sum::<f64>()
            / rows.len().max(1) as f64)
            .sqrt(),
    };
    let mut groups = vec![rmse_of("all".into(), tested.to_vec())];
    for g in [Gender::Female, Gender::Male] {
        let rows: Vec<usize> = tested
            .iter()
            .copied()
            .filter(|&i| demographics[table.subject[i]].gender == Some(g))
            .collect();
        if !rows.is_empty() {
            groups.push(rmse_of(g.name().into(), rows));
        }
    }
    let strata = task.strata();
    for (c, name) in strata.classes().iter().enumerate() {
        let rows: Vec<usize> = tested
            .iter()
            .copied()
            .filter(|&i| strata.label(&demographics[table.subject[i]]) == Some(Label::Class(c)))
            .collect();
        if !rows.is_empty() {
            groups.push(rmse_of((*name).to_owned(), rows));
        }
    }
    groups
}

/// The share of subjects whose steps' mean probabilities pick their class, %; none
/// without a tested subject.
fn subject_rate(
    table: &StepTable,
    subjects: &[usize],
    tested: &[usize],
    probabilities: &[Option<Vec<f64>>],
    (k, class_of): (usize, &dyn Fn(usize) -> usize),
) -> Option<f64> {
    let mut right = 0;
    let mut counted = 0;
    for &s in subjects {
        let rows: Vec<usize> = tested
            .iter()
            .copied()
            .filter(|&i| table.subject[i] == s)
            .collect();
        if rows.is_empty() {
            continue;
        }
        let mut mean = vec![0.0; k];
        for &i in &rows {
            if let Some(p) = &probabilities[i] {
                mean.iter_mut().zip(p).for_each(|(m, v)| *m += v);
            }
        }
        counted += 1;
        if argmax(&mean) == class_of(rows[0]) {
            right += 1;
        }
    }
    (counted > 0).then(|| 100.0 * right as f64 / counted as f64)
}

/// The fold's baseline: the squared errors of the training mean (regression) or the test
/// steps of the training majority class; and that mean or class. The majority is the
/// class of most training **subjects** (ties: of most training steps, then the first):
/// counted by steps, subjects with longer recordings would decide it.
#[allow(clippy::type_complexity)]
fn baseline(
    regression: bool,
    train: &[usize],
    test: &[usize],
    (value_of, class_of, k): (&dyn Fn(usize) -> f64, &dyn Fn(usize) -> usize, usize),
    subject: &[usize],
) -> (f64, f64) {
    if regression {
        let mean = train.iter().map(|&i| value_of(i)).sum::<f64>() / train.len() as f64;
        let sum = test
            .iter()
            .map(|&i| (value_of(i) - mean).powi(2))
            .sum::<f64>();
        (sum, mean)
    } else {
        let mut count = vec![0usize; k];
        train.iter().for_each(|&i| count[class_of(i)] += 1);
        // Subjects per class, without sorting (a subject has one class).
        let mut counted = vec![false; subject.iter().max().map_or(0, |m| m + 1)];
        let mut subjects = vec![0usize; k];
        for &i in train {
            if !std::mem::replace(&mut counted[subject[i]], true) {
                subjects[class_of(i)] += 1;
            }
        }
        let majority = (0..k)
            .max_by_key(|&c| (subjects[c], count[c], std::cmp::Reverse(c)))
            .unwrap_or(0);
        (
            test.iter().filter(|&&i| class_of(i) == majority).count() as f64,
            majority as f64,
        )
    }
}

/// Tests folds `0 … folds−1` in turn, each on a forest trained on every other row.
#[allow(clippy::too_many_arguments)]
fn run(
    table: &StepTable,
    demographics: &[Demographics],
    columns: &[usize],
    task: Task,
    validation: Validation,
    params: &ForestParams,
    fold: &[Option<usize>],
    folds: usize,
) -> Result<Evaluation> {
    let (labels, in_task, subjects) = task_rows(table, demographics, task, validation)?;
    let k = task.classes().len();
    let class_of = |i: usize| match labels[i] {
        Some(Label::Class(c)) => c,
        _ => 0,
    };
    let value_of = |i: usize| match labels[i] {
        Some(Label::Value(v)) => v,
        _ => f64::NAN,
    };
    table.check_columns(columns)?;
    let mut predictions = vec![None; table.rows()];
    let mut probabilities: Vec<Option<Vec<f64>>> = vec![None; table.rows()];
    let mut baseline_predictions: Vec<Option<f64>> = vec![None; table.rows()];
    let mut importance = vec![0.0; columns.len()];
    let mut trained = 0;
    let mut skipped = Vec::new();
    // Baseline: right answers (classification) or squared errors (regression).
    let mut baseline_sum = 0.0;
    #[allow(clippy::needless_range_loop)] // a fold is a subject only for one scheme
    for f in 0..folds {
        let (train, test): (Vec<usize>, Vec<usize>) =
            in_task.iter().partition(|&&i| fold[i] != Some(f));
        if test.is_empty() {
            continue;
        }
        let name = match validation {
            Validation::TenFold => format!("fold {}", f + 1),
            Validation::Subject => format!("subject {}", subjects[f] + 1),
            Validation::Holdout => "the holdout".to_owned(),
        };
        let x = table.matrix(&train, columns);
        let xt = table.matrix(&test, columns);
        let groups: Vec<usize> = train.iter().map(|&i| table.subject[i]).collect();
        assert!(
            validation == Validation::TenFold
                || !test.iter().any(|&i| groups.contains(&table.subject[i])),
            "{name}: a test subject's steps are in the training rows"
        );
        let y = if task.is_regression() {
            Targets::Values(train.iter().map(|&i| value_of(i)).collect())
        } else {
            Targets::Classes(train.iter().map(|&i| class_of(i)).collect())
        };
        let model = match fit_fold(params, x.view(), y, &groups) {
            Ok(model) => model?,
            Err(FitError::OneClass) => {
                skipped.push(format!(
                    "{name}: the training steps are of one class only ({} test steps not tested)",
                    test.len()
                ));
                continue;
            }
        };
        let (fold_baseline, predicted) = baseline(
            task.is_regression(),
            &train,
            &test,
            (&value_of, &class_of, k),
            &table.subject,
        );
        baseline_sum += fold_baseline;
        for &i in &test {
            baseline_predictions[i] = Some(predicted);
        }
        let values = model.predict_values(xt.view())?;
        write_outputs(
            &model,
            &values,
            &test,
            k,
            task.is_regression(),
            (&mut predictions, &mut probabilities),
        );
        for (a, v) in importance.iter_mut().zip(&model.importance_pct) {
            *a += v;
        }
        trained += 1;
    }
    if trained == 0 {
        return Err(Error::Evaluation(format!(
            "{}: no fold could train ({})",
            task.name(),
            skipped.join("; ")
        )));
    }
    importance.iter_mut().for_each(|v| *v /= trained as f64);
    let tested: Vec<usize> = in_task
        .iter()
        .copied()
        .filter(|&i| predictions[i].is_some())
        .collect();
    let mut out = Evaluation {
        task,
        validation,
        test_rows: tested.len(),
        excluded_rows: table.rows() - in_task.len(),
        subjects: subjects.len(),
        skipped_folds: skipped,
        predictions,
        classes: None,
        subject_rate_pct: None,
        rmse: Vec::new(),
        importance_pct: importance,
        outputs: Vec::new(),
        baseline_predictions,
        levels: Vec::new(),
        per_subject: Vec::new(),
        baseline: if task.is_regression() {
            (baseline_sum / tested.len().max(1) as f64).sqrt()
        } else {
            100.0 * baseline_sum / tested.len().max(1) as f64
        },
    };
    if task.is_regression() {
        out.rmse = rmse_groups(
            table,
            demographics,
            task,
            &out.predictions,
            &labels,
            &tested,
        );
    } else {
        let confusion = confusion_matrix(&tested, &out.predictions, &class_of, k);
        out.classes = Some(class_metrics(&confusion));
        out.subject_rate_pct =
            subject_rate(table, &subjects, &tested, &probabilities, (k, &class_of));
    }
    out.outputs = probabilities;
    add_levels(&mut out, table, &labels, k, params.seed);
    Ok(out)
}

/// Fills in the step and subject levels of an evaluation whose outputs are in.
fn add_levels(
    out: &mut Evaluation,
    table: &StepTable,
    labels: &[Option<Label>],
    k: usize,
    seed: u64,
) {
    let truth: Vec<f64> = labels
        .iter()
        .map(|l| match l {
            Some(Label::Class(c)) => *c as f64,
            Some(Label::Value(v)) => *v,
            None => f64::NAN,
        })
        .collect();
    let (levels, per_subject) = levels(
        table,
        &truth,
        &out.outputs,
        &out.baseline_predictions,
        if out.task.is_regression() { 0 } else { k },
        seed,
    );
    out.levels = levels;
    out.per_subject = per_subject;
}

/// The confusion matrix of the tested rows: rows the true class, columns the predicted.
fn confusion_matrix(
    tested: &[usize],
    predictions: &[Option<f64>],
    class_of: &dyn Fn(usize) -> usize,
    k: usize,
) -> Vec<Vec<usize>> {
    let mut confusion = vec![vec![0usize; k]; k];
    for &i in tested {
        let p = predictions[i].unwrap_or(0.0) as usize;
        confusion[class_of(i)][p.min(k - 1)] += 1;
    }
    confusion
}

/// A fold's training targets.
enum Targets {
    Values(Vec<f64>),
    Classes(Vec<usize>),
}

/// Why a fold could not train.
enum FitError {
    /// Its training steps are of one class only.
    OneClass,
}

/// Fits a fold's forest (a regressor or a classifier, as the targets are), its trees'
/// bootstrap grouped by `groups` where the parameters say.
fn fit_fold(
    params: &ForestParams,
    x: ndarray::ArrayView2<f64>,
    y: Targets,
    groups: &[usize],
) -> std::result::Result<Result<crate::forest::RandomForest>, FitError> {
    match y {
        Targets::Values(y) => Ok(params.regressor().fit_grouped(x, &y, Some(groups))),
        Targets::Classes(y) => {
            let mut c = y.clone();
            c.sort_unstable();
            c.dedup();
            if c.len() < 2 {
                return Err(FitError::OneClass);
            }
            Ok(params.classifier().fit_grouped(x, &y, Some(groups)))
        }
    }
}

/// Writes a fold's outputs for its test rows: the value (regression) or the class and
/// the `k` probabilities.
fn write_outputs(
    model: &crate::forest::RandomForest,
    values: &[f64],
    test: &[usize],
    k: usize,
    regression: bool,
    (predictions, probabilities): (&mut [Option<f64>], &mut [Option<Vec<f64>>]),
) {
    let per = model.classes();
    for (j, &i) in test.iter().enumerate() {
        let v = &values[j * per..(j + 1) * per];
        if regression {
            predictions[i] = Some(v[0]);
            probabilities[i] = Some(vec![v[0]]);
        } else {
            predictions[i] = Some(argmax(v) as f64);
            let mut p = vec![0.0; k];
            p[..per.min(k)].copy_from_slice(&v[..per.min(k)]);
            probabilities[i] = Some(p);
        }
    }
}

/// The step and subject levels of tested rows: `truth` per row (class as a number, or
/// value), the forest's `outputs` (`k` probabilities, or one value when `k = 0`) and the
/// baseline's predictions; `seed` seeds the RMSE bootstrap.
pub fn levels(
    table: &StepTable,
    truth: &[f64],
    outputs: &[Option<Vec<f64>>],
    baseline_predictions: &[Option<f64>],
    k: usize,
    seed: u64,
) -> (Vec<LevelSummary>, Vec<SubjectResult>) {
    let estimates = crate::stats::aggregate_subjects(&table.subject, outputs, k);
    let tested: Vec<usize> = (0..table.rows())
        .filter(|&i| outputs[i].is_some())
        .collect();
    let per_subject: Vec<SubjectResult> = estimates
        .into_iter()
        .map(|e| {
            let rows: Vec<usize> = tested
                .iter()
                .copied()
                .filter(|&i| table.subject[i] == e.subject)
                .collect();
            let base: Vec<f64> = rows
                .iter()
                .filter_map(|&i| baseline_predictions[i])
                .collect();
            let baseline = if k == 0 {
                base.iter().sum::<f64>() / base.len().max(1) as f64
            } else {
                let mut votes = vec![0usize; k];
                base.iter()
                    .for_each(|&c| votes[(c as usize).min(k - 1)] += 1);
                (0..k)
                    .max_by_key(|&c| (votes[c], std::cmp::Reverse(c)))
                    .unwrap_or(0) as f64
            };
            SubjectResult {
                subject: e.subject,
                steps: e.steps,
                truth: rows.first().map_or(f64::NAN, |&i| truth[i]),
                estimate: e.estimate,
                mean_probability: e.mean_probability,
                sd: e.sd,
                baseline,
                interval: e.interval,
            }
        })
        .collect();
    let l = Levels {
        truth,
        outputs,
        baseline_predictions,
        tested: &tested,
        per_subject: &per_subject,
    };
    let out = if k > 0 {
        l.classes()
    } else {
        l.regression(table, seed)
    };
    (out, per_subject)
}

/// What the step and subject levels are computed from.
struct Levels<'a> {
    truth: &'a [f64],
    outputs: &'a [Option<Vec<f64>>],
    baseline_predictions: &'a [Option<f64>],
    tested: &'a [usize],
    per_subject: &'a [SubjectResult],
}

impl Levels<'_> {
    /// Class rates with Wilson intervals, beside the baseline's, per step and subject.
    fn classes(&self) -> Vec<LevelSummary> {
        use crate::stats::wilson;
        let Levels {
            truth,
            outputs,
            baseline_predictions,
            tested,
            per_subject,
        } = *self;
        let n_subjects = per_subject.len();
        let mut out = Vec::new();
        let step_pred = |i: usize| {
            outputs[i]
                .as_ref()
                .map_or(usize::MAX, |p| crate::forest::argmax(p))
        };
        let right = tested
            .iter()
            .filter(|&&i| step_pred(i) as f64 == truth[i])
            .count();
        let base = tested
            .iter()
            .filter(|&&i| baseline_predictions[i] == Some(truth[i]))
            .count();
        let pct = |a: usize, n: usize| (n > 0).then(|| 100.0 * a as f64 / n as f64);
        out.push(LevelSummary {
            level: Level::Step,
            n: tested.len(),
            n_subjects,
            class_rate_pct: pct(right, tested.len()),
            class_rate_ci95_pct: wilson(right, tested.len()),
            baseline_class_rate_pct: pct(base, tested.len()),
            rmse: None,
            rmse_ci95: None,
            mae: None,
            baseline_rmse: None,
        });
        let right = per_subject.iter().filter(|s| s.estimate == s.truth).count();
        let base = per_subject.iter().filter(|s| s.baseline == s.truth).count();
        out.push(LevelSummary {
            level: Level::Subject,
            n: n_subjects,
            n_subjects,
            class_rate_pct: pct(right, n_subjects),
            class_rate_ci95_pct: wilson(right, n_subjects),
            baseline_class_rate_pct: pct(base, n_subjects),
            rmse: None,
            rmse_ci95: None,
            mae: None,
            baseline_rmse: None,
        });
        out
    }

    /// RMSE with subject-bootstrap intervals and MAE, beside the baseline's, per step
    /// and subject.
    fn regression(&self, table: &StepTable, seed: u64) -> Vec<LevelSummary> {
        use crate::stats::bootstrap_rmse;
        let Levels {
            truth,
            outputs,
            baseline_predictions,
            tested,
            per_subject,
        } = *self;
        let n_subjects = per_subject.len();
        let mut out = Vec::new();
        let value = |i: usize| outputs[i].as_ref().and_then(|v| v.first()).copied();
        let by_subject = |err: &dyn Fn(usize) -> f64| -> Vec<Vec<f64>> {
            per_subject
                .iter()
                .map(|s| {
                    tested
                        .iter()
                        .filter(|&&i| table.subject[i] == s.subject)
                        .map(|&i| err(i))
                        .collect()
                })
                .collect()
        };
        let sq = by_subject(&|i| (value(i).unwrap_or(f64::NAN) - truth[i]).powi(2));
        let base_sq =
            by_subject(&|i| (baseline_predictions[i].unwrap_or(f64::NAN) - truth[i]).powi(2));
        let abs_step = tested
            .iter()
            .map(|&i| (value(i).unwrap_or(f64::NAN) - truth[i]).abs())
            .sum::<f64>()
            / tested.len().max(1) as f64;
        let step = bootstrap_rmse(&sq, seed);
        let base_step = bootstrap_rmse(&base_sq, seed);
        out.push(LevelSummary {
            level: Level::Step,
            n: tested.len(),
            n_subjects,
            class_rate_pct: None,
            class_rate_ci95_pct: None,
            baseline_class_rate_pct: None,
            rmse: step.map(|s| s.0),
            rmse_ci95: step.map(|s| (s.1, s.2)),
            mae: Some(abs_step),
            baseline_rmse: base_step.map(|s| s.0),
        });
        let subj_sq: Vec<Vec<f64>> = per_subject
            .iter()
            .map(|s| vec![(s.estimate - s.truth).powi(2)])
            .collect();
        let subj_base: Vec<Vec<f64>> = per_subject
            .iter()
            .map(|s| vec![(s.baseline - s.truth).powi(2)])
            .collect();
        let subj = bootstrap_rmse(&subj_sq, seed);
        out.push(LevelSummary {
            level: Level::Subject,
            n: n_subjects,
            n_subjects,
            class_rate_pct: None,
            class_rate_ci95_pct: None,
            baseline_class_rate_pct: None,
            rmse: subj.map(|s| s.0),
            rmse_ci95: subj.map(|s| (s.1, s.2)),
            mae: Some(
                per_subject
                    .iter()
                    .map(|s| (s.estimate - s.truth).abs())
                    .sum::<f64>()
                    / n_subjects.max(1) as f64,
            ),
            baseline_rmse: bootstrap_rmse(&subj_base, seed).map(|s| s.0),
        });
        out
    }
}
