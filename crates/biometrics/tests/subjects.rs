//! The subject-wise evaluation of issue 22: the Wilson interval against hand-computed
//! values, the per-subject aggregation, the subject bootstrap, leave-one-subject-out
//! never training on the test subject, the levels' figures against direct counts, the
//! grouped bootstrap, and the gait features on a synthetic walk.

#![allow(clippy::unwrap_used)]

use fewimu_biometrics::eval::{task_folds, Level};
use fewimu_biometrics::features::{FEATURES, ROW_WIDTH};
use fewimu_biometrics::gait::{gait_features, gait_names, GAIT_FEATURES};
use fewimu_biometrics::split::{Split, SISFALL_DEV, SISFALL_TEST, VOISARD_DEV, VOISARD_TEST};
use fewimu_biometrics::stats::{aggregate_subjects, bootstrap_rmse, wilson};
use fewimu_biometrics::{
    evaluate, segment_steps, Demographics, FeatureSet, ForestParams, Gender, Recording,
    SegmentParams, StepTable, Task, Validation,
};
use linfa::traits::Fit;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

#[test]
fn wilson_matches_hand_computed_values() {
    // 8 of 10, z = 1.959964: (p + z²/2n ± z √(p(1−p)/n + z²/4n²)) / (1 + z²/n)
    // = (0.8 + 0.192073 ± 0.241794) / 1.384146 → 0.490162, 0.943520 (R's prop.test
    // without continuity correction gives 0.4901625 … 0.9433178 to 4 decimals).
    let (lo, hi) = wilson(8, 10).unwrap();
    assert!((lo - 49.016).abs() < 0.01, "{lo}");
    assert!((hi - 94.33).abs() < 0.01, "{hi}");
    // 0 of 10: 0 … z²/(n + z²) = 3.8415/13.8415 = 27.75 %.
    let (lo, hi) = wilson(0, 10).unwrap();
    assert_eq!(lo, 0.0);
    assert!((hi - 27.753).abs() < 0.01, "{hi}");
    // 13 of 13: symmetric to 0 of 13.
    let (lo13, hi13) = wilson(13, 13).unwrap();
    let (lo0, hi0) = wilson(0, 13).unwrap();
    assert!((lo13 - (100.0 - hi0)).abs() < 1e-9 && (hi13 - (100.0 - lo0)).abs() < 1e-9);
    assert!(wilson(0, 0).is_none());
    // All right: the upper bound is 100 % exactly, so the rate lies in its interval.
    assert_eq!(wilson(10, 10).unwrap().1, 100.0);
    // Large n: close to the normal interval.
    let (lo, hi) = wilson(5000, 10000).unwrap();
    assert!(
        (lo - 49.02).abs() < 0.01 && (hi - 50.98).abs() < 0.01,
        "{lo} {hi}"
    );
}

#[test]
fn subjects_are_estimated_from_all_their_steps() {
    // Subject 7: three steps, P(class 1) 0.4, 0.9, 0.8 → mean 0.7, class 1 although
    // one step says 0. Subject 2: two steps 0.6 / 0.3 for class 0 → mean 0.45 → class 1.
    let subject = [7, 2, 7, 7, 2, 5];
    let outputs = vec![
        Some(vec![0.6, 0.4]),
        Some(vec![0.6, 0.4]),
        Some(vec![0.1, 0.9]),
        Some(vec![0.2, 0.8]),
        Some(vec![0.3, 0.7]),
        None,
    ];
    let e = aggregate_subjects(&subject, &outputs, 2);
    assert_eq!(e.len(), 2, "subject 5 has no tested step");
    assert_eq!((e[0].subject, e[0].steps, e[0].estimate), (7, 3, 1.0));
    assert!((e[0].mean_probability[1] - 0.7).abs() < 1e-12);
    assert_eq!((e[1].subject, e[1].steps, e[1].estimate), (2, 2, 1.0));
    assert!((e[1].mean_probability[0] - 0.45).abs() < 1e-12);
    // Regression: the mean and the standard deviation of the values.
    let v = aggregate_subjects(
        &[1, 1, 1],
        &[Some(vec![170.0]), Some(vec![172.0]), Some(vec![177.0])],
        0,
    );
    assert!((v[0].estimate - 173.0).abs() < 1e-12);
    assert!((v[0].sd - (26.0f64 / 3.0).sqrt()).abs() < 1e-12);
}

#[test]
fn the_subject_bootstrap_brackets_the_rmse_and_is_fixed() {
    let groups = vec![
        vec![1.0, 4.0],
        vec![9.0],
        vec![0.25, 0.25, 0.25],
        vec![16.0],
    ];
    let (rmse, lo, hi) = bootstrap_rmse(&groups, 3).unwrap();
    let pooled = ((1.0 + 4.0 + 9.0 + 0.75 + 16.0) / 7.0f64).sqrt();
    assert!((rmse - pooled).abs() < 1e-12);
    assert!(
        lo <= rmse && rmse <= hi && lo >= 0.5 && hi <= 4.0,
        "{lo} {hi}"
    );
    assert_eq!(bootstrap_rmse(&groups, 3), Some((rmse, lo, hi)));
    // One subject: no spread.
    let (r, lo, hi) = bootstrap_rmse(&[vec![4.0, 4.0]], 0).unwrap();
    assert_eq!((r, lo, hi), (2.0, 2.0, 2.0));
}

/// `subjects` synthetic subjects, alternating gender, `steps` rows each; column 5
/// carries the gender plus noise when `informative`, and each subject has its own
/// offset on column 9 (what a forest can memorise).
fn synthetic(subjects: usize, steps: usize, informative: bool) -> (StepTable, Vec<Demographics>) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(22);
    let mut t = StepTable::default();
    let mut demo = Vec::new();
    for s in 0..subjects {
        let gender = if s % 2 == 0 {
            Gender::Female
        } else {
            Gender::Male
        };
        demo.push(Demographics {
            gender: Some(gender),
            height_cm: Some(160.0 + 2.0 * s as f64),
            age_years: Some(if s % 3 == 0 { 70.0 } else { 25.0 }),
        });
        let offset: f64 = rng.gen_range(-5.0..5.0);
        let mut f = Vec::new();
        let mut g = Vec::new();
        for _ in 0..steps {
            let mut row: Vec<f64> = (0..FEATURES).map(|_| rng.gen::<f64>()).collect();
            if informative {
                row[5] = gender as usize as f64 + 0.8 * rng.gen::<f64>();
            }
            row[9] = offset;
            f.extend(row);
            g.extend((0..GAIT_FEATURES).map(|_| rng.gen::<f64>()));
        }
        t.push_gait(s, &f, &g).unwrap();
    }
    (t, demo)
}

#[test]
fn loso_never_trains_on_the_test_subject() {
    let (t, d) = synthetic(8, 12, true);
    let (fold, folds) = task_folds(&t, &d, Task::Gender, Validation::Subject, 0);
    assert_eq!(folds, 8);
    for f in 0..folds {
        let test: Vec<usize> = (0..t.rows()).filter(|&i| fold[i] == Some(f)).collect();
        let train: Vec<usize> = (0..t.rows()).filter(|&i| fold[i] != Some(f)).collect();
        let test_subjects: Vec<usize> = test.iter().map(|&i| t.subject[i]).collect();
        assert!(
            test_subjects.iter().all(|&s| s == test_subjects[0]),
            "fold {f}"
        );
        assert!(
            train.iter().all(|&i| t.subject[i] != test_subjects[0]),
            "fold {f}: the test subject's steps are in training"
        );
        assert_eq!(test.len(), 12);
    }
}

#[test]
fn levels_count_steps_and_subjects_with_their_baselines() {
    let (t, d) = synthetic(8, 12, true);
    let p = ForestParams {
        trees: 30,
        ..ForestParams::default()
    };
    let e = evaluate(
        &t,
        &d,
        &FeatureSet::All.columns(),
        Task::Gender,
        Validation::Subject,
        &p,
    )
    .unwrap();
    let step = e.levels.iter().find(|l| l.level == Level::Step).unwrap();
    let subj = e.levels.iter().find(|l| l.level == Level::Subject).unwrap();
    assert_eq!((step.n, step.n_subjects), (96, 8));
    assert_eq!((subj.n, subj.n_subjects), (8, 8));
    // The step level is the pooled class rate.
    let rate = e.classes.as_ref().unwrap().class_rate_pct;
    assert!((step.class_rate_pct.unwrap() - rate).abs() < 1e-9);
    // The subject level counts the per-subject estimates.
    let right = e
        .per_subject
        .iter()
        .filter(|s| s.estimate == s.truth)
        .count();
    assert!((subj.class_rate_pct.unwrap() - 100.0 * right as f64 / 8.0).abs() < 1e-9);
    assert_eq!(subj.class_rate_ci95_pct, wilson(right, 8));
    // The gender is in column 5: most subjects are right.
    assert!(right >= 7, "{:?}", e.per_subject);
    // Leaving one of four women out leaves three against four men: the training
    // majority is always the other gender, a 0 % baseline.
    assert_eq!(subj.baseline_class_rate_pct, Some(0.0));
    assert_eq!(step.baseline_class_rate_pct, Some(0.0));
    // A regression: RMSE with a bootstrap interval and the training-mean baseline.
    let r = evaluate(
        &t,
        &d,
        &FeatureSet::AllGait.columns(),
        Task::HeightCm,
        Validation::Subject,
        &p,
    )
    .unwrap();
    for l in &r.levels {
        let (rmse, (lo, hi)) = (l.rmse.unwrap(), l.rmse_ci95.unwrap());
        assert!(lo <= rmse && rmse <= hi, "{l:?}");
        assert!(l.baseline_rmse.unwrap() > 0.0 && l.mae.unwrap() > 0.0);
    }
}

#[test]
fn gait_columns_need_gait_features() {
    let (t, d) = synthetic(4, 5, true);
    let mut bare = StepTable::default();
    bare.push(0, &t.features[..5 * FEATURES]).unwrap();
    bare.push(1, &t.features[5 * FEATURES..10 * FEATURES])
        .unwrap();
    let p = ForestParams {
        trees: 5,
        ..ForestParams::default()
    };
    let err = evaluate(
        &bare,
        &d,
        &FeatureSet::Gait.columns(),
        Task::Gender,
        Validation::TenFold,
        &p,
    )
    .unwrap_err();
    assert!(err.to_string().contains("gait features"), "{err}");
    assert_eq!(FeatureSet::AllGait.columns().len(), ROW_WIDTH);
    assert_eq!(gait_names().len(), GAIT_FEATURES);
    // A table with gait features on some rows only is refused.
    assert!(bare
        .push_gait(2, &t.features[..FEATURES], &t.gait[..GAIT_FEATURES])
        .is_err());
}

#[test]
fn the_grouped_bootstrap_draws_whole_subjects() {
    // Rows of 4 subjects; the targets are the subject's parity. With the grouped bootstrap
    // a tree sees whole subjects or none: a forest of one tree without bootstrap rows of
    // a subject it did not draw has leaves of its drawn subjects only. Checked through
    // determinism and a difference from the row bootstrap.
    let (t, d) = synthetic(6, 10, true);
    let x = t.matrix(
        &(0..t.rows()).collect::<Vec<_>>(),
        &FeatureSet::All.columns(),
    );
    let y: Vec<usize> = t
        .subject
        .iter()
        .map(|&s| d[s].gender.unwrap() as usize)
        .collect();
    let grouped = ForestParams {
        trees: 20,
        group_bootstrap: true,
        ..ForestParams::default()
    };
    let a = grouped
        .classifier()
        .fit_grouped(x.view(), &y, Some(&t.subject))
        .unwrap();
    let b = grouped
        .classifier()
        .fit_grouped(x.view(), &y, Some(&t.subject))
        .unwrap();
    assert_eq!(a, b);
    let rows = ForestParams {
        group_bootstrap: false,
        ..grouped
    };
    let c = rows
        .classifier()
        .fit_grouped(x.view(), &y, Some(&t.subject))
        .unwrap();
    assert_ne!(a, c);
    // Without the flag, groups change nothing: the same forest as linfa's fit.
    let ds = linfa::Dataset::new(x.clone(), ndarray::Array1::from(y.clone()));
    assert_eq!(c, rows.classifier().fit(&ds).unwrap());
    assert!(grouped
        .classifier()
        .fit_grouped(x.view(), &y, Some(&t.subject[..3]))
        .is_err());
}

#[test]
fn gait_features_of_a_synthetic_walk() {
    // 100 Hz, steps of 0.5 s: vertical ±2 m/s² at 2 Hz, sideways ±1 m/s² at 1 Hz.
    let fs = 100.0;
    let n = 2000;
    let mut acc = Vec::new();
    let mut gyr = Vec::new();
    for i in 0..n {
        let t = i as f64 / fs;
        let v = 9.81 + 2.0 * (2.0 * std::f64::consts::PI * 2.0 * t).cos();
        let h = (2.0 * std::f64::consts::PI * t).sin();
        acc.extend([h as f32, 0.0, v as f32]);
        gyr.extend([0.0, 0.0, (0.5 * h) as f32]);
    }
    let rec = Recording::new(fs, &acc, &gyr).unwrap();
    let seg = segment_steps(&rec, &SegmentParams::default()).unwrap();
    let g = gait_features(&rec, &seg.steps, seg.step_period_s).unwrap();
    assert_eq!(g.len(), seg.steps.len() * GAIT_FEATURES);
    let names = gait_names();
    let col = |name: &str| names.iter().position(|n| *n == name).unwrap();
    let first = &g[..GAIT_FEATURES];
    assert!((first[col("cadence_spm")] - 120.0).abs() < 2.0, "{first:?}");
    assert!((first[col("step_time_rel")] - 1.0).abs() < 0.05);
    // A clean periodic walk: regular steps and strides, symmetric.
    assert!(first[col("step_regularity")] > 0.9);
    assert!(first[col("stride_regularity")] > 0.9);
    assert!((first[col("step_symmetry")] - 1.0).abs() < 0.1);
    // Vertical range ≈ 4 m/s² (smoothed a little); the displacement of a 2 m/s² cosine
    // at 2 Hz: 2 · A / ω² = 2 · 2 / (4π)² = 25 mm.
    assert!((first[col("vert_range")] - 4.0).abs() < 0.3, "{first:?}");
    assert!(
        (first[col("vert_displacement_m")] - 0.0253).abs() < 0.004,
        "{first:?}"
    );
    // The vertical harmonics are even in the stride: a large harmonic ratio.
    assert!(first[col("harmonic_ratio_vert")] > 5.0, "{first:?}");
    // Turning the unit about the vertical changes the sensor-frame axes, not the gait
    // features.
    let turned: Vec<f32> = acc
        .chunks_exact(3)
        .flat_map(|a| [0.0, a[0], a[2]])
        .collect();
    let rec2 = Recording::new(fs, &turned, &gyr).unwrap();
    let g2 = gait_features(&rec2, &seg.steps, seg.step_period_s).unwrap();
    for (a, b) in g.iter().zip(&g2) {
        assert!((a - b).abs() < 1e-4, "{a} {b}");
    }
}

#[test]
fn the_split_is_fixed_balanced_and_disjoint() {
    assert!(SISFALL_DEV.iter().all(|s| !SISFALL_TEST.contains(s)));
    assert!(VOISARD_DEV.iter().all(|s| !VOISARD_TEST.contains(s)));
    assert_eq!(SISFALL_DEV.len() + SISFALL_TEST.len(), 26);
    let old = |l: &[&str]| l.iter().filter(|s| s.starts_with("SE")).count();
    assert_eq!((old(&SISFALL_DEV), old(&SISFALL_TEST)), (5, 5));
    assert!(Split::Dev.contains("sisfall", "sa01") && !Split::Test.contains("sisfall", "SA01"));
    assert!(Split::Test.contains("voisard", "3") && Split::All.contains("voisard", "3"));
    // A subject in no list is held out.
    assert!(Split::Test.contains("sisfall", "SA99"));
}
