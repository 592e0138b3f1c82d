//! The soft-biometrics exports in a real wasm runtime (Node and headless Chromium, like
//! `contacts.rs`): each export returns what the biometrics crate computes — the crate
//! called directly in the same module is the oracle — and bad input arrives as a JS
//! `Error` whose message starts with the export's name. (Real Voisard recordings go
//! through the npm package in `e2e/biometrics-node.test.mjs`.)
#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used)]

use fewimu_biometrics::model::MODEL_TASKS;
use fewimu_biometrics::{
    evaluate, segment_steps, step_features, Demographics, FeatureSet, ForestParams, Gender, Model,
    Recording, SegmentParams, StepTable, Task, Validation,
};
use fewimu_wasm_tests::message;
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::wasm_bindgen_test;

const RATE: f64 = 100.0;

/// A walk-like signal of one subject: 20 s at 100 Hz, a vertical bounce at the step
/// frequency `f` (with a harmonic), forward surge, sway and yaw at half of it, and a
/// little deterministic noise so that no two steps are alike. `seed` varies the noise.
fn walk(f: f64, bounce: f64, seed: u64) -> Walk {
    let n = 2000;
    let mut state = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
    let mut noise = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 33) as f64 / (1u64 << 31) as f64 - 0.5) * 0.2
    };
    let mut acc = Vec::with_capacity(3 * n);
    let mut gyr = Vec::with_capacity(3 * n);
    for i in 0..n {
        let ph = std::f64::consts::TAU * f * i as f64 / RATE;
        acc.extend([
            (9.81 + bounce * ph.cos() + 0.4 * bounce * (2.0 * ph + 0.5).cos() + noise()) as f32,
            (0.6 * (ph / 2.0).sin() + noise()) as f32,
            (-ph.sin() + noise()) as f32,
        ]);
        gyr.extend([
            (0.1 * (ph / 2.0 + 0.3).sin() + 0.1 * noise()) as f32,
            (0.05 * ph.cos() + 0.1 * noise()) as f32,
            (0.3 * (ph / 2.0).sin() + 0.1 * noise()) as f32,
        ]);
    }
    (acc, gyr)
}

/// A walk per subject (acceleration, angular velocity) and their demographics arrays.
type Cohort = (Vec<Walk>, Vec<i8>, Vec<f64>, Vec<f64>);
type Walk = (Vec<f32>, Vec<f32>);

/// Six subjects: three women with a quick, light step, three men with a slower,
/// heavier one; heights and ages to match three classes each.
fn cohort() -> Cohort {
    let walks = (0..6)
        .map(|s| {
            let female = s < 3;
            let f = if female { 2.0 } else { 1.65 } + 0.03 * (s % 3) as f64;
            let bounce = if female { 1.2 } else { 2.0 } + 0.1 * (s % 3) as f64;
            walk(f, bounce, s as u64 + 1)
        })
        .collect();
    let gender = vec![0, 0, 0, 1, 1, 1];
    let height = vec![160.0, 168.0, 175.0, 172.0, 181.0, 190.0];
    let age = vec![25.0, 45.0, 60.0, 30.0, 42.0, f64::NAN];
    (walks, gender, height, age)
}

fn demographics(gender: &[i8], height: &[f64], age: &[f64]) -> Vec<Demographics> {
    (0..gender.len())
        .map(|s| Demographics {
            gender: [Some(Gender::Female), Some(Gender::Male)][gender[s] as usize],
            height_cm: Some(height[s]).filter(|v| !v.is_nan()),
            age_years: Some(age[s]).filter(|v| !v.is_nan()),
        })
        .collect()
}

fn get(v: &JsValue, key: &str) -> JsValue {
    js_sys::Reflect::get(v, &key.into()).unwrap()
}

fn num(v: &JsValue, key: &str) -> f64 {
    get(v, key)
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number"))
}

fn u32s(v: &JsValue, key: &str) -> Vec<u32> {
    get(v, key)
        .dyn_into::<js_sys::Uint32Array>()
        .unwrap()
        .to_vec()
}

fn f64s(v: &JsValue, key: &str) -> Vec<f64> {
    get(v, key)
        .dyn_into::<js_sys::Float64Array>()
        .unwrap()
        .to_vec()
}

/// The features of every subject's walk, through the exports, in one table.
fn table_of(walks: &[Walk]) -> (fewimu::JsTable, StepTable) {
    let mut js = fewimu::JsTable::new();
    let mut native = StepTable::default();
    for (s, (acc, gyr)) in walks.iter().enumerate() {
        let seg = fewimu::segment_steps(RATE, acc, gyr, None).unwrap();
        let f = fewimu::step_features(RATE, acc, gyr, &u32s(&seg, "steps")).unwrap();
        assert_eq!(js.push(s as u32, &f).unwrap(), f.len() / 56);
        native.push(s, &f).unwrap();
    }
    (js, native)
}

#[wasm_bindgen_test]
fn segment_and_features_are_the_crate_functions() {
    let (acc, gyr) = walk(1.8, 1.5, 7);
    let rec = Recording::new(RATE, &acc, &gyr).unwrap();
    let want = segment_steps(&rec, &SegmentParams::default()).unwrap();
    let got = fewimu::segment_steps(RATE, &acc, &gyr, None).unwrap();
    let pairs: Vec<u32> = want
        .steps
        .iter()
        .flat_map(|&(a, b)| [a as u32, b as u32])
        .collect();
    assert_eq!(u32s(&got, "steps"), pairs);
    let valleys: Vec<u32> = want.valleys.iter().map(|&v| v as u32).collect();
    assert_eq!(u32s(&got, "valleys"), valleys);
    assert_eq!(num(&got, "stepPeriodS"), want.step_period_s);
    assert_eq!(num(&got, "stepCount") as usize, want.steps.len());
    assert_eq!(num(&got, "samples"), 2000.0);
    // 20 s at 1.8 steps per second.
    assert!(want.steps.len() >= 30, "{} steps", want.steps.len());
    assert!((want.step_period_s - 1.0 / 1.8).abs() < 0.02);
    let vertical = get(&got, "vertical")
        .dyn_into::<js_sys::Float32Array>()
        .unwrap()
        .to_vec();
    assert_eq!(vertical, rec.vertical_mps2);

    let f = fewimu::step_features(RATE, &acc, &gyr, &pairs).unwrap();
    assert_eq!(f, step_features(&rec, &want.steps).unwrap());
    assert_eq!(f.len(), 56 * want.steps.len());
    let names = fewimu::feature_names();
    assert_eq!(names.len(), 56);
    assert_eq!(names[0], "step_length_frames");
    assert_eq!(names[2], "acc_x_mean");
    assert_eq!(names[55], "gyr_z_max_fft_amplitude");
    assert_eq!(
        fewimu::feature_set_columns("gyr").unwrap(),
        FeatureSet::Gyroscope
            .columns()
            .iter()
            .map(|&c| c as u32)
            .collect::<Vec<_>>()
    );
    // A step's length and duration are its first two features.
    let (a, b) = want.steps[0];
    assert_eq!(f[0], (b - a) as f64);
    assert_eq!(f[1], (b - a) as f64 / RATE);

    // Gaps are filled the way the readers' consumers expect.
    let mut holey = acc.clone();
    holey[3 * 10] = f32::NAN;
    let filled = fewimu::six_axes(RATE, holey, gyr.clone()).unwrap();
    assert_eq!(num(&filled, "filledValues"), 1.0);
    let acc2 = get(&filled, "acc")
        .dyn_into::<js_sys::Float32Array>()
        .unwrap()
        .to_vec();
    assert_eq!(acc2[30], (acc[27] + acc[33]) / 2.0);
}

#[wasm_bindgen_test]
fn evaluation_is_the_crate_evaluation() {
    let (walks, gender, height, age) = cohort();
    let (js, native) = table_of(&walks);
    let demo = demographics(&gender, &height, &age);
    let params = ForestParams {
        trees: 25,
        seed: 3,
        ..ForestParams::default()
    };
    for (task, validation) in [
        (Task::Gender, Validation::TenFold),
        (Task::Gender, Validation::Subject),
        (Task::Height, Validation::TenFold),
        (Task::AgeYears, Validation::TenFold),
    ] {
        let got = fewimu::evaluate_biometrics(
            &js,
            &gender,
            &height,
            &age,
            task.name(),
            validation.name(),
            Some("acc".into()),
            Some(25),
            Some(3),
            None,
        )
        .unwrap();
        let columns = FeatureSet::Acceleration.columns();
        let want = evaluate(&native, &demo, &columns, task, validation, &params).unwrap();
        let what = format!("{} {}", task.name(), validation.name());
        assert_eq!(num(&got, "testRows") as usize, want.test_rows, "{what}");
        assert_eq!(
            num(&got, "excludedRows") as usize,
            want.excluded_rows,
            "{what}"
        );
        assert_eq!(f64s(&got, "importancePct"), want.importance_pct, "{what}");
        let names: Vec<String> = js_sys::Array::from(&get(&got, "featureNames"))
            .iter()
            .map(|v| v.as_string().unwrap())
            .collect();
        assert_eq!(names.len(), 29);
        let predictions: Vec<f64> = want
            .predictions
            .iter()
            .map(|p| p.unwrap_or(f64::NAN))
            .collect();
        let got_p = f64s(&got, "predictions");
        assert_eq!(got_p.len(), predictions.len());
        assert!(got_p
            .iter()
            .zip(&predictions)
            .all(|(a, b)| a == b || (a.is_nan() && b.is_nan())));
        if let Some(c) = &want.classes {
            let confusion: Vec<Vec<usize>> = js_sys::Array::from(&get(&got, "confusion"))
                .iter()
                .map(|row| {
                    js_sys::Array::from(&row)
                        .iter()
                        .map(|v| v.as_f64().unwrap() as usize)
                        .collect()
                })
                .collect();
            assert_eq!(confusion, c.confusion, "{what}");
            let total: usize = confusion.iter().flatten().sum();
            assert_eq!(
                total, want.test_rows,
                "{what}: the matrix holds every tested step"
            );
            assert_eq!(num(&got, "classRatePct"), c.class_rate_pct);
            assert_eq!(get(&got, "sensitivityPct").as_f64(), c.sensitivity_pct);
            assert_eq!(get(&got, "chi2P").as_f64(), c.chi2_p);
            assert_eq!(get(&got, "subjectRatePct").as_f64(), want.subject_rate_pct);
        } else {
            assert!(get(&got, "confusion").is_null());
            let groups = js_sys::Array::from(&get(&got, "rmse"));
            assert_eq!(groups.length() as usize, want.rmse.len());
            assert_eq!(num(&groups.get(0), "rmse"), want.rmse[0].rmse);
            assert_eq!(get(&groups.get(0), "group").as_string().unwrap(), "all");
        }
    }
    // The two kinds of walker are told apart (they differ in cadence and bounce).
    let g = fewimu::evaluate_biometrics(
        &js,
        &gender,
        &height,
        &age,
        "gender",
        "10fold",
        None,
        Some(25),
        None,
        None,
    )
    .unwrap();
    assert!(num(&g, "classRatePct") > 90.0);
}

#[wasm_bindgen_test]
fn a_model_predicts_as_the_crate_model_and_survives_its_bytes() {
    let (walks, gender, height, age) = cohort();
    let (js, native) = table_of(&walks);
    let demo = demographics(&gender, &height, &age);
    let params = ForestParams {
        trees: 30,
        seed: 5,
        ..ForestParams::default()
    };
    let model = fewimu::JsModel::train(
        &js,
        &gender,
        &height,
        &age,
        "lb",
        None,
        RATE,
        Some(30),
        Some(5),
        None,
    )
    .unwrap();
    let want = Model::train(&native, &demo, "lb", FeatureSet::All, RATE, &params).unwrap();
    assert_eq!(model.to_bytes(), want.to_bytes());
    assert_eq!(model.sensor(), "lb");
    assert_eq!(model.feature_set(), "all");
    assert_eq!(model.trained_subjects(), 6);
    assert_eq!(model.trained_steps(), native.rows());
    assert_eq!(
        model.importance("gender").unwrap(),
        want.forest(Task::Gender).unwrap().importance_pct
    );

    // A new walk of a woman of the cohort's kind.
    let (acc, gyr) = walk(2.02, 1.25, 99);
    let got = model.predict(RATE, &acc, &gyr).unwrap();
    let rec = Recording::new(RATE, &acc, &gyr).unwrap();
    let seg = segment_steps(&rec, &SegmentParams::default()).unwrap();
    let p = want
        .predict(&step_features(&rec, &seg.steps).unwrap(), RATE)
        .unwrap();
    assert_eq!(num(&got, "predictedSteps") as usize, p.steps);
    assert_eq!(num(&got, "stepCount") as usize, seg.steps.len());
    let per_step = get(&got, "perStep");
    let aggregate = get(&got, "aggregate");
    for (i, task) in MODEL_TASKS.iter().enumerate() {
        let values = f64s(&per_step, task.name());
        let width = if task.is_regression() {
            1
        } else {
            task.classes().len()
        };
        assert_eq!(values.len(), p.steps * width, "{}", task.name());
        if width == want.forest(*task).unwrap().classes() {
            assert_eq!(&values, p.per_step[i].as_ref().unwrap(), "{}", task.name());
        }
    }
    let g = get(&aggregate, "gender");
    assert_eq!(get(&g, "name").as_string().unwrap(), "female");
    let c = p.classes[0].as_ref().unwrap();
    assert_eq!(num(&g, "confidence"), c.confidence);
    assert_eq!(num(&g, "agreement"), c.agreement);
    let h = get(&aggregate, "height_cm");
    assert_eq!(num(&h, "mean"), p.values[0].unwrap().mean);
    let female = f64s(&got, "femaleProbability");
    assert_eq!(female.len(), p.steps);
    assert!(female.iter().sum::<f64>() / female.len() as f64 > 0.5);

    // Bytes and JSON give the same model.
    let again = fewimu::JsModel::from_bytes(&model.to_bytes()).unwrap();
    assert_eq!(again.to_bytes(), model.to_bytes());
    // JSON: the same forests up to the last bit of a threshold (serde_json's default
    // float parser is not exactly round-trip), so the same predictions on these steps.
    let from_json = fewimu::JsModel::from_bytes(model.to_json().as_bytes()).unwrap();
    assert_eq!(from_json.to_bytes().len(), model.to_bytes().len());
    let via_json = from_json.predict(RATE, &acc, &gyr).unwrap();
    for task in MODEL_TASKS {
        assert_eq!(
            f64s(&get(&via_json, "perStep"), task.name()),
            f64s(&per_step, task.name()),
            "{} through JSON",
            task.name()
        );
    }
    let features = step_features(&rec, &seg.steps).unwrap();
    let direct = again.predict_features(&features, RATE).unwrap();
    assert_eq!(
        f64s(&get(&direct, "perStep"), "gender"),
        f64s(&per_step, "gender")
    );
}

#[wasm_bindgen_test]
fn bad_input_names_the_export_and_the_cause() {
    let (acc, gyr) = walk(1.8, 1.5, 1);
    let seg = |rate: f64, acc: &[f32], gyr: &[f32]| {
        message(
            fewimu::segment_steps(rate, acc, gyr, None)
                .map(|_| ())
                .unwrap_err(),
        )
    };
    let flat: Vec<f32> = (0..6000)
        .map(|i| if i % 3 == 0 { 9.81 } else { 0.0 })
        .collect();
    assert_eq!(
        seg(RATE, &flat, &vec![0.0; 6000]),
        "segmentSteps: the vertical acceleration is constant (range 0.00e0 m/s²): no steps to find"
    );
    assert!(seg(5.0, &acc, &gyr).starts_with("segmentSteps: rate_hz = 5 is out of range"));
    assert_eq!(
        seg(RATE, &acc, &[]),
        "segmentSteps: the gyroscope is absent: half of the features of Table 4.4 are the angular velocity's"
    );
    assert!(seg(RATE, &acc[..300], &gyr[..300])
        .starts_with("segmentSteps: no steps found: 1.00 s recorded"));
    let mut nan = acc.clone();
    nan[3 * 5 + 1] = f32::NAN;
    assert_eq!(
        seg(RATE, &nan, &gyr),
        "segmentSteps: acceleration sample 5 (axis 1) is NaN, not a finite number (fill gaps first)"
    );
    let feat = |steps: &[u32]| {
        message(
            fewimu::step_features(RATE, &acc, &gyr, steps)
                .map(|_| ())
                .unwrap_err(),
        )
    };
    assert_eq!(
        feat(&[0, 50, 60]),
        "stepFeatures: steps must be [start, end) pairs, got 3 numbers"
    );
    assert_eq!(
        feat(&[1990, 2050]),
        "stepFeatures: step 0 is [1990, 2050): a step needs start < end ≤ 2000 (the samples)"
    );
    assert_eq!(feat(&[]), "stepFeatures: no steps given");

    let mut table = fewimu::JsTable::new();
    assert_eq!(
        message(table.push(0, &[1.0; 55]).map(|_| ()).unwrap_err()),
        "BiometricsTable.push: 55 feature values are not whole rows of 56"
    );
    let seg_ok = fewimu::segment_steps(RATE, &acc, &gyr, None).unwrap();
    let f = fewimu::step_features(RATE, &acc, &gyr, &u32s(&seg_ok, "steps")).unwrap();
    table.push(0, &f).unwrap();
    table.push(1, &f).unwrap();
    let eval = |task: &str, validation: &str, gender: &[i8]| {
        message(
            fewimu::evaluate_biometrics(
                &table,
                gender,
                &[170.0, f64::NAN],
                &[40.0, f64::NAN],
                task,
                validation,
                None,
                Some(5),
                None,
                None,
            )
            .map(|_| ())
            .unwrap_err(),
        )
    };
    assert_eq!(
        eval("gender", "10fold", &[0, 0]),
        "evaluateBiometrics: gender: every step is of one class (female), nothing to tell apart"
    );
    assert_eq!(
        eval("shoe_size", "10fold", &[0, 1]),
        "evaluateBiometrics: task must be one of gender, height, age, height_female, height_male, age_female, age_male, age_group, height_cm, age_years, got 'shoe_size'"
    );
    assert_eq!(
        eval("gender", "5fold", &[0, 1]),
        "evaluateBiometrics: validation must be '10fold' ('10fold_steps') or 'subject' ('loso'), got '5fold'"
    );
    assert_eq!(
        eval("gender", "10fold", &[0, 2]),
        "evaluateBiometrics: subject 1: gender 2 is not 0 (female), 1 (male) or −1 (unknown)"
    );
    assert_eq!(
        eval("gender", "10fold", &[0]),
        "evaluateBiometrics: gender, heightCm and ageYears must have one entry per subject: got 1, 2 and 2"
    );
    let m = message(
        fewimu::JsModel::train(
            &table,
            &[-1, -1],
            &[f64::NAN; 2],
            &[f64::NAN; 2],
            "lb",
            None,
            RATE,
            Some(5),
            None,
            None,
        )
        .map(|_| ())
        .unwrap_err(),
    );
    assert_eq!(
        m,
        "BiometricsModel.train: the training subjects have no usable labels (gender, height or age)"
    );
    let m = message(
        fewimu::JsModel::train(
            &table,
            &[0, 1],
            &[170.0, 180.0],
            &[30.0, 50.0],
            "lb",
            Some("mag".into()),
            RATE,
            None,
            None,
            None,
        )
        .map(|_| ())
        .unwrap_err(),
    );
    assert_eq!(
        m,
        "BiometricsModel.train: featureSet must be 'all', 'acc', 'gyr', 'gait', 'gait-step' or 'all+gait', got 'mag'"
    );
    let m = message(
        fewimu::JsModel::from_bytes(b"not a model")
            .map(|_| ())
            .unwrap_err(),
    );
    assert_eq!(
        m,
        "BiometricsModel.fromBytes: model: not a fewimu biometrics model (no FWBIOM magic at byte 0)"
    );
    let model = fewimu::JsModel::train(
        &table,
        &[0, 1],
        &[170.0, 180.0],
        &[30.0, 50.0],
        "lb",
        None,
        RATE,
        Some(5),
        None,
        None,
    )
    .unwrap();
    let bytes = model.to_bytes();
    let m = message(
        fewimu::JsModel::from_bytes(&bytes[..bytes.len() - 3])
            .map(|_| ())
            .unwrap_err(),
    );
    assert!(
        m.starts_with("BiometricsModel.fromBytes: model: truncated"),
        "{m}"
    );
    let m = message(model.predict(50.0, &acc, &gyr).map(|_| ()).unwrap_err());
    assert!(
        m.starts_with("BiometricsModel.predict: the model was trained on 100 Hz recordings and this one is 50 Hz"),
        "{m}"
    );
    let m = message(
        model
            .predict(RATE, &flat, &vec![0.0; 6000])
            .map(|_| ())
            .unwrap_err(),
    );
    assert!(
        m.starts_with("BiometricsModel.predict: the vertical acceleration is constant"),
        "{m}"
    );
    let m = message(
        fewimu::six_axes(RATE, vec![f32::NAN; 30], vec![0.0; 30])
            .map(|_| ())
            .unwrap_err(),
    );
    assert_eq!(
        m,
        "sixAxes: the acceleration's x axis has no value at all (every sample is NaN)"
    );
}
