//! `fewimu biometrics` on the real Voisard data: the evaluation's rows and their
//! consistency, the feature export the scikit-learn oracle reads, a model trained, saved
//! in both formats and applied, a holdout split, and bad input.

#![allow(clippy::unwrap_used)]

mod common;

use common::{fewimu, ok_json, scratch};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The steps counted in a row's confusion matrix.
fn confusion_sum(r: &Value) -> u64 {
    r["confusion"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|row| row.as_array().unwrap())
        .map(|x| x.as_u64().unwrap())
        .sum()
}

fn voisard() -> Option<PathBuf> {
    Some(fewimu_testdata::data_dir()?.join("voisard2023_ipol_gait_imu"))
}

/// The arguments of `fewimu biometrics <cmd> --dataset voisard <folder>`, then `extra`.
fn voisard_args<'a>(cmd: &'a str, folder: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "biometrics",
        cmd,
        "--dataset",
        "voisard",
        folder.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    args
}

/// The arguments of `fewimu biometrics predict <recording> --model <model>`, then `extra`.
fn predict_args<'a>(recording: &'a Path, model: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "biometrics",
        "predict",
        recording.to_str().unwrap(),
        "--model",
        model.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    args
}

#[test]
fn eval_rows_are_complete_and_consistent() {
    let Some(v) = voisard() else { return };
    let j = ok_json(&voisard_args(
        "eval",
        &v,
        &[
            "--sensor",
            "lb",
            "--task",
            "gender,height,height_female,height_cm",
            "--features",
            "all,acc",
            "--trees",
            "60",
            "--method",
            "dissertation",
            "--json",
        ],
    ));
    let rows = j["rows"].as_array().unwrap();
    // Three tasks × two feature sets × two validations × two levels, and height_female
    // skipped once per feature set and validation.
    assert_eq!(rows.len(), 3 * 2 * 2 * 2 + 2 * 2);
    for r in rows {
        for k in [
            "task",
            "sensor",
            "features",
            "method",
            "validation",
            "level",
            "class_rate_pct",
            "ci95_pct",
            "baseline_class_rate_pct",
            "n_subjects",
            "rmse",
        ] {
            assert!(r.get(k).is_some(), "{k} missing in {r}");
        }
        if r["skipped"].is_string() {
            continue;
        }
        assert_eq!(r["method"], "dissertation");
        assert!(["10fold_steps", "loso"].contains(&r["validation"].as_str().unwrap()));
        if r["level"] == "subject" {
            let subjects = r["subjects"].as_array().unwrap();
            assert_eq!(subjects.len() as u64, r["n_subjects"].as_u64().unwrap());
            assert_eq!(r["n"], r["n_subjects"]);
            continue;
        }
        assert_eq!(r["level"], "step");
        for k in ["sensitivity_pct", "specificity_pct", "ppv_pct", "confusion"] {
            assert!(r.get(k).is_some(), "{k} missing in {r}");
        }
        let n = r["n_rows"].as_u64().unwrap();
        if r["task"] == "height_cm" {
            assert!(r["class_rate_pct"].is_null());
            let rmse = r["rmse"].as_f64().unwrap();
            assert!(rmse > 0.0 && rmse < 15.0, "{r}");
            let groups: Vec<&str> = r["rmse_groups"]
                .as_array()
                .unwrap()
                .iter()
                .map(|g| g["group"].as_str().unwrap())
                .collect();
            assert!(
                groups.contains(&"female") && groups.contains(&"male"),
                "{groups:?}"
            );
        } else {
            let c = confusion_sum(r);
            assert_eq!(c, n, "confusion vs n_rows in {r}");
            let rate = r["class_rate_pct"].as_f64().unwrap();
            assert!((0.0..=100.0).contains(&rate));
        }
    }
    let find = |task: &str, v: &str| {
        rows.iter()
            .find(|r| {
                r["task"] == task
                    && r["validation"] == v
                    && r["features"] == "all"
                    && (r["level"] == "step" || r["level"].is_null())
            })
            .unwrap()
    };
    // Steps of the same subjects in training and test: gender is easy.
    let g = find("gender", "10fold_steps");
    assert!(g["class_rate_pct"].as_f64().unwrap() > 90.0, "{g}");
    assert!(g["chi2_p"].as_f64().unwrap() < 1e-6, "{g}");
    // Subject 10 has no height: its steps are left out of the height tasks.
    assert!(
        find("height", "10fold_steps")["excluded_rows"]
            .as_u64()
            .unwrap()
            > 0
    );
    // Three women, two of them 171–179 cm and one without a height: one class → skipped.
    let hf = find("height_female", "10fold_steps");
    assert!(
        hf["skipped"].as_str().unwrap().contains("one class"),
        "{hf}"
    );
    assert!(find("gender", "loso")["n_subjects"].as_u64().unwrap() == 10);
    // The subject level of 10-fold: every subject's steps are tested, each subject once.
    let sub = rows
        .iter()
        .find(|r| r["task"] == "gender" && r["level"] == "subject" && r["features"] == "all")
        .unwrap();
    assert_eq!(sub["n_subjects"], 10);
}

#[test]
fn features_export_holds_every_step_and_fold() {
    let Some(v) = voisard() else { return };
    let dir = scratch("features");
    let out = fewimu(&voisard_args(
        "features",
        &v,
        &["--out", dir.to_str().unwrap()],
    ));
    fewimu_testdata::assert_ok(&out, &[]);
    let csv = std::fs::read_to_string(dir.join("steps.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 8 + 56 + 10 + 21);
    assert_eq!(header[8 + 56 + 10], "vert_std");
    assert_eq!(header[8], "step_length_frames");
    let fold = header.iter().position(|h| *h == "fold_gender").unwrap();
    let mut sensors = std::collections::BTreeMap::new();
    for l in lines {
        let c: Vec<&str> = l.split(',').collect();
        assert_eq!(c.len(), header.len());
        let f: i64 = c[fold].parse().unwrap();
        assert!((0..10).contains(&f));
        let len: f64 = c[8].parse().unwrap();
        let (a, b): (f64, f64) = (c[3].parse().unwrap(), c[4].parse().unwrap());
        assert_eq!(len, b - a);
        *sensors.entry(c[2].to_owned()).or_insert(0) += 1;
    }
    assert_eq!(
        sensors.keys().cloned().collect::<Vec<_>>(),
        ["lb", "lf", "rf"]
    );
    assert!(sensors["lb"] > 400, "{sensors:?}");
}

#[test]
fn a_saved_model_predicts_a_recording() {
    let Some(v) = voisard() else { return };
    let dir = scratch("model");
    for ext in ["bin", "json"] {
        let model = dir.join(format!("m.{ext}"));
        let out = fewimu(&voisard_args(
            "train",
            &v,
            &["--trees", "40", "--out", model.to_str().unwrap()],
        ));
        fewimu_testdata::assert_ok(&out, &[]);
        // Subject 1 (female, 175 cm, 49 years) is in the training data.
        let j = ok_json(&predict_args(
            &v.join("GaitData/1-1_lb.txt"),
            &model,
            &["--json"],
        ));
        let tasks = j["tasks"].as_array().unwrap();
        assert_eq!(tasks[0]["task"], "gender");
        assert_eq!(tasks[0]["class"], "female", "{}", tasks[0]);
        assert!(tasks[0]["confidence"].as_f64().unwrap() > 0.5);
        let steps = j["steps"].as_array().unwrap().len();
        assert!(steps > 20, "{steps}");
        assert_eq!(
            tasks[0]["per_step_probabilities"].as_array().unwrap().len(),
            2 * steps
        );
        let h = tasks.iter().find(|t| t["task"] == "height_cm").unwrap();
        assert!((h["mean"].as_f64().unwrap() - 175.0).abs() < 8.0, "{h}");
    }
    // The JSON file names its subjects as the database does, so the app can tell.
    let j: Value = serde_json::from_slice(&std::fs::read(dir.join("m.json")).unwrap()).unwrap();
    assert_eq!(j["subjects"][0], "voisard-1");
    assert_eq!(j["subjects"].as_array().unwrap().len(), 10);
    // A damaged model names itself and the cause.
    let bytes = std::fs::read(dir.join("m.bin")).unwrap();
    let cut = dir.join("cut.bin");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let out = fewimu(&predict_args(&v.join("GaitData/1-1_lb.txt"), &cut, &[]));
    fewimu_testdata::assert_fails_with(&out, &["cut.bin", "truncated"]);
}

fn link_subjects(from: &Path, to: &Path, subjects: &[u32]) {
    let g = to.join("GaitData");
    std::fs::create_dir_all(&g).unwrap();
    for e in std::fs::read_dir(from.join("GaitData")).unwrap().flatten() {
        let n = e.file_name().to_string_lossy().to_string();
        let s: u32 = n.split('-').next().unwrap().parse().unwrap_or(0);
        if subjects.contains(&s) {
            std::fs::copy(e.path(), g.join(&n)).unwrap();
        }
    }
}

/// `biometrics eval` trained on `train`, tested on `test`: the lower back, all features.
fn holdout_eval(train: &Path, test: &Path, tasks: &str, trees: &str) -> Value {
    ok_json(&voisard_args(
        "eval",
        train,
        &[
            "--test",
            test.to_str().unwrap(),
            "--sensor",
            "lb",
            "--task",
            tasks,
            "--features",
            "all",
            "--trees",
            trees,
            "--method",
            "dissertation",
            "--json",
        ],
    ))
}

#[test]
fn holdout_trains_on_one_folder_and_tests_on_the_other() {
    let Some(v) = voisard() else { return };
    let (a, b) = (scratch("train"), scratch("test"));
    link_subjects(&v, &a, &[1, 2, 3, 4, 5, 6, 7]);
    link_subjects(&v, &b, &[8, 9, 10]);
    // No participants.csv in either: demographics come from the trials' JSON labels.
    let j = holdout_eval(&a, &b, "gender,age", "40");
    let rows = j["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2 * 2);
    assert_eq!(j["test_subjects"], 3);
    for r in rows {
        assert_eq!(r["validation"], "holdout");
        if r["level"] == "subject" {
            assert_eq!(r["n_subjects"], 3);
            continue;
        }
        let n = r["n_rows"].as_u64().unwrap();
        let c = confusion_sum(r);
        assert_eq!(c, n);
        assert!(n > 100, "{r}");
    }
}

#[test]
fn holdout_subjects_also_in_training_are_not_tested() {
    let Some(v) = voisard() else { return };
    let (a, b) = (scratch("train2"), scratch("test2"));
    link_subjects(&v, &a, &[1, 2, 3, 4, 5, 6, 7]);
    link_subjects(&v, &b, &[6, 7, 8, 9, 10]);
    let j = holdout_eval(&a, &b, "gender", "20");
    assert_eq!(j["test_subjects"], 3);
    assert_eq!(
        j["test_subjects_also_in_training"],
        serde_json::json!(["6", "7"])
    );
    // Only subjects 8–10 are tested: their steps, not 6's and 7's.
    let c = scratch("test3");
    link_subjects(&v, &c, &[8, 9, 10]);
    let only = holdout_eval(&a, &c, "gender", "20");
    assert_eq!(j["rows"][0]["n_rows"], only["rows"][0]["n_rows"]);
    let out = fewimu(&voisard_args(
        "eval",
        &a,
        &["--test", a.to_str().unwrap(), "--sensor", "lb"],
    ));
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("nothing to test on"));
}

#[test]
fn bad_input_gets_a_clear_error() {
    let dir = scratch("bad");
    let out = fewimu(&voisard_args("eval", &dir, &[]));
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no `<subject>-<trial>.json`"));
    // A standing-still recording: no steps.
    let mut text = String::from(
        "Acquisition frequency: 100 Hz\nPacketCounter\tAcc_X\tAcc_Y\tAcc_Z\tGyr_X\tGyr_Y\tGyr_Z\n",
    );
    for i in 0..1000 {
        text.push_str(&format!("{i}\t0.0\t0.0\t9.80665\t0\t0\t0\n"));
    }
    let still = dir.join("still.txt");
    std::fs::write(&still, text).unwrap();
    let model = dir.join("none.bin");
    std::fs::write(&model, b"FWBIOM\x02\x00\x00\x00").unwrap();
    let out = fewimu(&predict_args(&still, &model, &[]));
    fewimu_testdata::assert_fails_with(&out, &["none.bin", "version 2"]);
    let Some(v) = voisard() else { return };
    let good = dir.join("good.bin");
    let out = fewimu(&voisard_args(
        "train",
        &v,
        &["--trees", "5", "--out", good.to_str().unwrap()],
    ));
    assert!(out.status.success());
    let out = fewimu(&predict_args(&still, &good, &[]));
    fewimu_testdata::assert_fails_with(&out, &["still.txt", "constant"]);
    let out = fewimu(&voisard_args("eval", &v, &["--task", "weight"]));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--task weight: expected one of"));
}

fn sisfall() -> Option<PathBuf> {
    fewimu_testdata::unpacked("sisfall_gait", "sisfall_gait")
}

/// A SisFall folder with `subjects`' walking-slowly recordings (D01) and the
/// participants table: a small real sample for CI.
fn sisfall_sample(from: &Path, name: &str, subjects: &[&str]) -> PathBuf {
    let dir = scratch(name);
    std::fs::copy(from.join("participants.csv"), dir.join("participants.csv")).unwrap();
    for s in subjects {
        std::fs::create_dir_all(dir.join(s)).unwrap();
        let f = format!("D01_{s}_R01.txt");
        std::fs::copy(from.join(s).join(&f), dir.join(s).join(&f)).unwrap();
    }
    dir
}

#[test]
fn sisfall_sample_rows_carry_every_key_at_both_levels() {
    let Some(s) = sisfall() else { return };
    // Two folders combined: young adults in one, over-60s in the other.
    let young = sisfall_sample(&s, "sis-young", &["SA01", "SA02", "SA07"]);
    let old = sisfall_sample(&s, "sis-old", &["SE01", "SE03", "SE06"]);
    let j = ok_json(&[
        "biometrics",
        "eval",
        "--dataset",
        "sisfall",
        young.to_str().unwrap(),
        old.to_str().unwrap(),
        "--task",
        "gender,age_group,height_cm",
        "--validation",
        "loso,10fold",
        "--trees",
        "20",
        "--json",
    ]);
    assert_eq!(j["dataset"], "sisfall");
    assert_eq!(j["subjects"], 6);
    let rows = j["rows"].as_array().unwrap();
    // 3 tasks × 2 validations × 2 levels × 2 methods (dissertation all, acc, gyr; gait).
    assert_eq!(rows.len(), 3 * 2 * 2 * 4);
    for r in rows {
        assert!(r["skipped"].is_null(), "{r}");
        for k in [
            "level",
            "validation",
            "class_rate_pct",
            "ci95_pct",
            "baseline_class_rate_pct",
            "rmse",
            "n_subjects",
            "method",
        ] {
            assert!(r.get(k).is_some(), "{k} missing in {r}");
        }
        assert_eq!(r["sensor"], "waist");
        assert_eq!(r["n_subjects"], 6, "{r}");
        let regression = r["task"] == "height_cm";
        if regression {
            let (rmse, base) = (
                r["rmse"].as_f64().unwrap(),
                r["baseline_rmse"].as_f64().unwrap(),
            );
            assert!(rmse > 0.0 && base > 0.0, "{r}");
            let ci = r["rmse_ci95"].as_array().unwrap();
            assert!(
                ci[0].as_f64().unwrap() <= rmse && rmse <= ci[1].as_f64().unwrap(),
                "{r}"
            );
        } else {
            let rate = r["class_rate_pct"].as_f64().unwrap();
            let ci = r["ci95_pct"].as_array().unwrap();
            let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
            assert!(lo <= rate && rate <= hi, "{r}");
            if r["level"] == "subject" {
                // Six subjects: a wide interval.
                assert!(hi - lo > 30.0, "{r}");
            }
        }
    }
    // Young vs over-60 on the subject level: every subject estimated once, with its truth.
    let ag = rows
        .iter()
        .find(|r| r["task"] == "age_group" && r["level"] == "subject" && r["validation"] == "loso")
        .unwrap();
    let subjects = ag["subjects"].as_array().unwrap();
    assert_eq!(subjects.len(), 6);
    for s in subjects {
        let young = s["subject"].as_str().unwrap().starts_with("SA");
        assert_eq!(s["truth"], if young { "<60 y" } else { "≥60 y" }, "{s}");
    }
    // A subject in both folders is refused.
    let twice = sisfall_sample(&s, "sis-twice", &["SA01"]);
    let out = fewimu(&[
        "biometrics",
        "eval",
        "--dataset",
        "sisfall",
        young.to_str().unwrap(),
        twice.to_str().unwrap(),
    ]);
    fewimu_testdata::assert_fails_with(&out, &["SA01", "also in"]);
}

#[test]
fn sisfall_bad_input_names_the_file() {
    let dir = scratch("sis-bad");
    // No participants table.
    let out = fewimu(&[
        "biometrics",
        "eval",
        "--dataset",
        "sisfall",
        dir.to_str().unwrap(),
    ]);
    fewimu_testdata::assert_fails_with(&out, &["participants.csv"]);
    std::fs::write(dir.join("participants.csv"), "subject,gender\nSA01,X\n").unwrap();
    let out = fewimu(&[
        "biometrics",
        "eval",
        "--dataset",
        "sisfall",
        dir.to_str().unwrap(),
    ]);
    fewimu_testdata::assert_fails_with(&out, &["participants.csv", "line 2"]);
    std::fs::write(dir.join("participants.csv"), "subject,gender\nSA01,F\n").unwrap();
    std::fs::create_dir_all(dir.join("SA01")).unwrap();
    std::fs::write(dir.join("SA01/D01_SA01_R01.txt"), "1,2,3\n").unwrap();
    let out = fewimu(&[
        "biometrics",
        "eval",
        "--dataset",
        "sisfall",
        dir.to_str().unwrap(),
    ]);
    fewimu_testdata::assert_fails_with(&out, &["D01_SA01_R01.txt"]);
}
