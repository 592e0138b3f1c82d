//! Intervals and per-subject aggregation for the subject-wise evaluation (issue 22).
//!
//! * [`wilson`]: the Wilson score interval of a rate, `z = 1.959964` (95 %):
//!   `(p̂ + z²/2n ± z √(p̂(1−p̂)/n + z²/4n²)) / (1 + z²/n)`.
//! * [`bootstrap_rmse`]: a percentile interval of an RMSE from resampling **subjects**
//!   with replacement (each subject carrying all its squared errors), 2,000 resamples,
//!   a fixed seed: steps of one person are not independent, subjects are.
//! * [`aggregate_subjects`]: each test subject's estimate from all their steps — the
//!   class of highest mean probability (soft vote), or the mean of the values.

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// z of the two-sided 95 % normal interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// Fewer training subjects than this and a model is said not to generalise: with 20
/// subjects a subject-level rate's Wilson interval is still about ±20 points wide, and
/// with the 10–13 subjects of one dataset's development split no task was above its
/// baseline on leave-one-subject-out (docs/biometrics.md).
pub const MIN_TRAINING_SUBJECTS: usize = 20;

/// Resamples of [`bootstrap_rmse`].
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// The Wilson score 95 % interval of `successes` out of `n`, percent; `None` for `n = 0`.
pub fn wilson(successes: usize, n: usize) -> Option<(f64, f64)> {
    if n == 0 {
        return None;
    }
    let (k, n) = (successes.min(n) as f64, n as f64);
    let p = k / n;
    let z2 = Z95 * Z95;
    let centre = p + z2 / (2.0 * n);
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    let d = 1.0 + z2 / n;
    // At k = 0 and k = n the bounds are exactly 0 and 100 % (rounding would miss them).
    let lo = if k == 0.0 {
        0.0
    } else {
        (100.0 * (centre - half) / d).max(0.0)
    };
    let hi = if k == n {
        100.0
    } else {
        (100.0 * (centre + half) / d).min(100.0)
    };
    Some((lo, hi))
}

/// The RMSE of groups of squared errors pooled, and its 95 % subject-bootstrap
/// percentile interval (see the [module docs](self)); `None` without errors.
pub fn bootstrap_rmse(
    squared_errors_by_subject: &[Vec<f64>],
    seed: u64,
) -> Option<(f64, f64, f64)> {
    let groups: Vec<&Vec<f64>> = squared_errors_by_subject
        .iter()
        .filter(|g| !g.is_empty())
        .collect();
    if groups.is_empty() {
        return None;
    }
    let sums: Vec<(f64, usize)> = groups.iter().map(|g| (g.iter().sum(), g.len())).collect();
    let (s, n) = sums.iter().fold((0.0, 0), |(a, b), &(s, n)| (a + s, b + n));
    let rmse = (s / n as f64).sqrt();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let k = sums.len();
    let mut draws: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| {
            let (mut s, mut n) = (0.0, 0usize);
            for _ in 0..k {
                let (a, b) = sums[rng.gen_range(0..k)];
                s += a;
                n += b;
            }
            (s / n.max(1) as f64).sqrt()
        })
        .collect();
    draws.sort_by(f64::total_cmp);
    let at = |q: f64| draws[((q * (draws.len() - 1) as f64).round() as usize).min(draws.len() - 1)];
    Some((rmse, at(0.025), at(0.975)))
}

/// One subject's estimate over their tested steps.
#[derive(Debug, Clone, PartialEq)]
pub struct SubjectEstimate {
    /// The subject (index into the demographics).
    pub subject: usize,
    /// Steps tested.
    pub steps: usize,
    /// Classification: the mean probability per class over the steps (empty for a
    /// regression).
    pub mean_probability: Vec<f64>,
    /// The estimate: the class of highest mean probability (as a number), or the mean
    /// value.
    pub estimate: f64,
    /// Regression: the steps' standard deviation (0 for a class).
    pub sd: f64,
    /// The estimate's 95 % interval over the subject's steps: for a class, the Wilson
    /// interval of the share of steps whose own best class it is (percent); for a value,
    /// the 2.5 and 97.5 percentiles of the steps' values.
    pub interval: (f64, f64),
}

/// The `q` quantile of sorted values (nearest rank, linear between neighbours).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let x = q * (sorted.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] + f * (sorted[j] - sorted[i])
}

/// Each subject's estimate from their rows: `subject[i]` of every row and, per row, its
/// class probabilities (`k` values) or its value (`k = 0`, one number); rows with `None`
/// are not tested. Subjects in the order of first appearance.
pub fn aggregate_subjects(
    subject: &[usize],
    outputs: &[Option<Vec<f64>>],
    k: usize,
) -> Vec<SubjectEstimate> {
    let mut order: Vec<usize> = Vec::new();
    // Per subject: steps, summed probabilities, values, votes per class.
    type Sums = (usize, Vec<f64>, Vec<f64>, Vec<usize>);
    let mut acc: Vec<Sums> = Vec::new();
    for (&s, o) in subject.iter().zip(outputs) {
        let Some(o) = o else { continue };
        let i = match order.iter().position(|&x| x == s) {
            Some(i) => i,
            None => {
                order.push(s);
                acc.push((0, vec![0.0; k], Vec::new(), vec![0; k]));
                order.len() - 1
            }
        };
        let e = &mut acc[i];
        e.0 += 1;
        if k == 0 {
            e.2.push(o.first().copied().unwrap_or(f64::NAN));
        } else {
            e.1.iter_mut().zip(o).for_each(|(m, v)| *m += v);
            e.3[crate::forest::argmax(o).min(k - 1)] += 1;
        }
    }
    order
        .into_iter()
        .zip(acc)
        .map(|(subject, (steps, mut p, mut values, votes))| {
            if k == 0 {
                let m = values.iter().sum::<f64>() / steps as f64;
                let sd =
                    (values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / steps as f64).sqrt();
                values.sort_by(f64::total_cmp);
                SubjectEstimate {
                    subject,
                    steps,
                    mean_probability: Vec::new(),
                    estimate: m,
                    sd,
                    interval: (quantile(&values, 0.025), quantile(&values, 0.975)),
                }
            } else {
                p.iter_mut().for_each(|v| *v /= steps as f64);
                let best = crate::forest::argmax(&p);
                SubjectEstimate {
                    subject,
                    steps,
                    mean_probability: p,
                    estimate: best as f64,
                    sd: 0.0,
                    interval: wilson(votes[best], steps).unwrap_or((0.0, 100.0)),
                }
            }
        })
        .collect()
}
