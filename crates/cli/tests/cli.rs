//! Runs the real `fewimu` binary.
#![allow(clippy::unwrap_used)]

mod common;

use common::{fewimu, ok_json};
use fewimu_testdata::data_dir;
use std::path::PathBuf;

fn scratch(name: &str, content: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fewimu-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, content).unwrap();
    p
}

#[test]
fn preprocess_still_sensor_gives_zero() {
    let mut text =
        String::from("Acquisition frequency: 100 Hz\nPacketCounter\tAcc_X\tAcc_Y\tAcc_Z\n");
    for i in 0..200 {
        text.push_str(&format!("{i}\t0.0\t0.0\t9.80665\n"));
    }
    let p = scratch("still.txt", &text);
    let out = fewimu(&["preprocess", p.to_str().unwrap(), "--rate-in-hz", "100"]);
    fewimu_testdata::assert_ok(&out, &[]);
    let csv = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows[0], "time_s,dyn_acc_mps2");
    // 200 samples at 100 Hz span 1.99 s: 50 samples at 25 Hz.
    assert_eq!(rows.len() - 1, 50);
    for r in &rows[1..] {
        let v: f64 = r.split(',').nth(1).unwrap().parse().unwrap();
        assert!(v.abs() < 1e-4, "{r}");
    }
}

#[test]
fn bad_value_names_file_line_and_column() {
    let p = scratch("bad.csv", "Acc_X,Acc_Y,Acc_Z\n0,0,9.8\n0,oops,9.8\n");
    let out = fewimu(&["preprocess", p.to_str().unwrap(), "--rate-in-hz", "100"]);
    fewimu_testdata::assert_fails_with(
        &out,
        &["bad.csv: IMU CSV line 3, column 2: 'oops' is not a number"],
    );
}

#[test]
fn bad_parameters_and_missing_columns_are_reported() {
    let p = scratch("ok.csv", "Acc_X,Acc_Y,Acc_Z\n0,0,9.8\n0,0,9.8\n");
    let out = fewimu(&[
        "preprocess",
        p.to_str().unwrap(),
        "--rate-in-hz",
        "100",
        "--window",
        "4",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("window must be an odd number"));
    let out = fewimu(&[
        "preprocess",
        p.to_str().unwrap(),
        "--rate-in-hz",
        "100",
        "--columns",
        "a,b,c",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("ok.csv: IMU CSV line 1: no column 'a' in the header"),
        "{err}"
    );
    let out = fewimu(&["preprocess", p.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("not a format with a declared rate: give --rate-in-hz"),
        "{err}"
    );
}

#[test]
fn schema_is_printed() {
    let out = fewimu(&["schema"]);
    assert!(out.status.success());
    let sql = String::from_utf8(out.stdout).unwrap();
    assert!(sql.contains("CREATE TABLE IF NOT EXISTS motion"));
    assert!(sql.contains("CREATE TABLE IF NOT EXISTS annotations"));
}

/// The real Voisard et al. lower-back recording (Xsens MTw Awinda, 100 Hz): walking makes
/// the dynamic acceleration swing by several m/s² around a mean near zero.
#[test]
fn preprocess_real_lower_back_recording() {
    let Some(data) = data_dir() else { return };
    let file = data.join("voisard2023_ipol_gait_imu/GaitData/1-1_lb.txt");
    assert!(file.is_file(), "missing {}", file.display());
    // The rate comes from the file's `Acquisition frequency: 100 Hz` line.
    let out = fewimu(&["preprocess", file.to_str().unwrap(), "--format", "json"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    // This trial lost wireless packets: they are filled, and the user is told.
    assert!(
        stderr.contains("1-1_lb.txt: filled") && stderr.contains("by linear interpolation"),
        "{stderr}"
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let field = |name: &str| {
        json[name]
            .as_f64()
            .unwrap_or_else(|| panic!("no number '{name}' in the output"))
    };
    let frames_in = field("frames_in");
    let frames_out = field("frames_out");
    assert!(frames_in > 1000.0, "{frames_in}");
    assert!((frames_out - ((frames_in - 1.0) / 4.0).floor() - 1.0).abs() < 0.5);
    assert!(
        field("mean_mps2").abs() < 0.5,
        "mean {}",
        field("mean_mps2")
    );
    let rms = field("rms_mps2");
    assert!((0.3..5.0).contains(&rms), "rms {rms}");
    assert_eq!(
        json["dyn_acc_mps2"].as_array().unwrap().len() as f64,
        frames_out
    );
    assert!(field("filled_samples") > 0.0);
    assert_eq!(field("rate_in_hz"), 100.0);
}

fn inspect_json(path: &std::path::Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["inspect", path.to_str().unwrap(), "--json"];
    args.extend_from_slice(extra);
    ok_json(&args)
}

#[test]
fn inspect_reports_the_promised_keys_for_every_kind_of_file() {
    let Some(data) = data_dir() else { return };
    for rel in [
        "hdm05_asf_amc/paired_amc_c3d/HDM_dg_06-03_03_120.amc",
        "c3d_org_samples/sample_03/gait-pig.c3d",
        "mann_dog_mocap_bvh/D1_007_KAN01_001.bvh",
        "opensim_trc/gait2354_subject01/subject01_walk1.trc",
        "voisard2023_ipol_gait_imu/GaitData/6-1_lb.txt",
        "gaitpy_demo_lumbar/demo_data.csv",
    ] {
        let v = inspect_json(&data.join(rel), &[]);
        for key in [
            "format",
            "frames",
            "rate_hz",
            "duration_s",
            "labels",
            "units",
            "events",
            "warnings",
        ] {
            assert!(v.get(key).is_some(), "{rel}: no '{key}' in {v}");
        }
    }
    let amc = inspect_json(
        &data.join("hdm05_asf_amc/paired_amc_c3d/HDM_dg_06-03_03_120.amc"),
        &[],
    );
    assert_eq!(
        (
            amc["format"].as_str(),
            amc["frames"].as_u64(),
            amc["rate_hz"].as_f64()
        ),
        (Some("AMC"), Some(202), Some(120.0))
    );
    assert!(
        amc["asf"].as_str().unwrap().ends_with("HDM_dg.asf"),
        "the skeleton beside the clip is found"
    );
    // A BVH's End Sites are counted apart from its joints (read here by hand).
    let dog = "mann_dog_mocap_bvh/D1_007_KAN01_001.bvh";
    let text = String::from_utf8(fewimu_testdata::read(&data, dog)).unwrap();
    let count = |p: &[&str]| {
        text.lines()
            .filter(|l| p.iter().any(|w| l.trim_start().starts_with(w)))
            .count() as u64
    };
    let bvh = inspect_json(&data.join(dog), &[]);
    assert_eq!(
        (bvh["joints"].as_u64(), bvh["end_sites"].as_u64()),
        (Some(count(&["ROOT", "JOINT"])), Some(count(&["End Site"])))
    );
    assert!(bvh["end_sites"].as_u64().unwrap() > 0);
    let c3d = inspect_json(&data.join("c3d_org_samples/sample_03/gait-pig.c3d"), &[]);
    assert_eq!(
        (
            c3d["points"].as_u64(),
            c3d["analog_channels"].as_u64(),
            c3d["analog_rate_hz"].as_f64()
        ),
        (Some(77), Some(30), Some(800.0))
    );
    assert_eq!(c3d["events"].as_array().unwrap().len(), 9);
    let imu = inspect_json(
        &data.join("voisard2023_ipol_gait_imu/GaitData/6-1_lb.txt"),
        &[],
    );
    assert!(
        imu["gaps"].as_u64().unwrap() > 0 && imu["missing_samples"].as_u64().unwrap() > 0,
        "{imu}"
    );
    let trc = inspect_json(
        &data.join("opensim_trc/gait2354_subject01/subject01_walk1.trc"),
        &[],
    );
    assert_eq!(
        (
            trc["points"].as_u64(),
            trc["frames"].as_u64(),
            trc["rate_hz"].as_f64()
        ),
        (Some(41), Some(151), Some(60.0))
    );
}

#[test]
fn inspect_names_the_file_and_the_cause_of_a_bad_file() {
    let Some(data) = data_dir() else { return };
    let out = fewimu(&[
        "inspect",
        data.join("opensim_trc/pyomeca_csv_flavoured/markers.trc")
            .to_str()
            .unwrap(),
    ]);
    fewimu_testdata::assert_fails_with(
        &out,
        &["markers.trc: TRC line 3", "declared 652, found 93"],
    );
    let p = scratch(
        "lonely.amc",
        ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\n",
    );
    let out = fewimu(&["inspect", p.to_str().unwrap()]);
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("an AMC needs its skeleton: give --asf FILE")
    );
}

/// Reads a CSV of numbers (after its header) into rows.
fn numeric_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn convert_amc_to_bvh_keeps_every_joint_position() {
    let Some(data) = data_dir() else { return };
    let dir = std::env::temp_dir().join(format!("fewimu-cli-convert-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let amc = data.join("cmu_asf_amc/02/02_01.amc");
    let (bvh, a_csv, b_csv) = (
        dir.join("02_01.bvh"),
        dir.join("from_amc.csv"),
        dir.join("from_bvh.csv"),
    );
    // The BVH writer and reader both default to centimetres, so no unit option is needed.
    for (from, to) in [(&amc, &bvh), (&amc, &a_csv), (&bvh, &b_csv)] {
        let out = fewimu(&["convert", from.to_str().unwrap(), to.to_str().unwrap()]);
        fewimu_testdata::assert_ok(&out, &[]);
    }
    let (ha, ra) = numeric_csv(&a_csv);
    let (hb, rb) = numeric_csv(&b_csv);
    assert_eq!(ha, hb);
    assert_eq!(ra.len(), 343);
    let worst = ra
        .iter()
        .zip(&rb)
        .flat_map(|(x, y)| x.iter().zip(y).skip(1).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-3,
        "largest joint-position difference AMC vs BVH: {worst} m"
    );
}

#[test]
fn convert_c3d_to_trc_and_back_keeps_the_markers() {
    let Some(data) = data_dir() else { return };
    let dir = std::env::temp_dir().join(format!("fewimu-cli-markers-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let c3d = data.join("c3d_org_samples/sample_01/Eb015pi.c3d");
    let (trc, back, a, b) = (
        dir.join("eb.trc"),
        dir.join("eb.c3d"),
        dir.join("a.csv"),
        dir.join("b.csv"),
    );
    for (from, to) in [(&c3d, &trc), (&trc, &back), (&c3d, &a), (&back, &b)] {
        let out = fewimu(&["convert", from.to_str().unwrap(), to.to_str().unwrap()]);
        fewimu_testdata::assert_ok(&out, &[]);
    }
    let (ha, ra) = numeric_csv(&a);
    let (hb, rb) = numeric_csv(&b);
    assert_eq!(ha, hb);
    assert_eq!(ra.len(), 450);
    for (x, y) in ra.iter().zip(&rb) {
        for (p, q) in x.iter().zip(y) {
            assert!(
                (p.is_nan() && q.is_nan()) || (p - q).abs() < 1e-3,
                "{p} vs {q}"
            );
        }
    }
    let out = fewimu(&[
        "convert",
        c3d.to_str().unwrap(),
        dir.join("x.bvh").to_str().unwrap(),
    ]);
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("cannot convert"),
        "markers have no skeleton to write as BVH"
    );
}

#[test]
fn virtual_imu_of_a_real_walk() {
    let Some(data) = data_dir() else { return };
    let out_csv = std::env::temp_dir().join(format!("fewimu-vimu-{}.csv", std::process::id()));
    let amc = data.join("cmu_asf_amc/02/02_01.amc");
    let out = fewimu(&[
        "virtual-imu",
        amc.to_str().unwrap(),
        "--sensor",
        "lwrist",
        "--sensor",
        "rwrist",
        "--sensor",
        "lowerback:0,0.05,0",
        "--out",
        out_csv.to_str().unwrap(),
    ]);
    fewimu_testdata::assert_ok(&out, &[]);
    let (header, rows) = numeric_csv(&out_csv);
    assert_eq!(header.len(), 1 + 3 * 6 + 2, "{header:?}");
    assert_eq!(header.last().map(String::as_str), Some("contact_right"));
    // 343 frames at 120 Hz span 2.85 s: 72 frames at 25 Hz.
    assert_eq!(rows.len(), 72);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (ax, ay, az) = (
        col("lowerback_acc_x_mps2"),
        col("lowerback_acc_y_mps2"),
        col("lowerback_acc_z_mps2"),
    );
    let mean_norm = rows
        .iter()
        .map(|r| (r[ax].powi(2) + r[ay].powi(2) + r[az].powi(2)).sqrt())
        .sum::<f64>()
        / rows.len() as f64;
    assert!(
        (8.5..11.5).contains(&mean_norm),
        "the trunk sensor feels about 1 g on average: {mean_norm}"
    );
    for r in &rows {
        let n = (r[ax].powi(2) + r[ay].powi(2) + r[az].powi(2)).sqrt();
        assert!(n < 40.0, "no edge artefacts: {n} m/s²");
    }
    for foot in ["contact_left", "contact_right"] {
        let c = col(foot);
        let share = rows.iter().filter(|r| r[c] == 1.0).count() as f64 / rows.len() as f64;
        assert!((0.2..0.9).contains(&share), "{foot}: stance share {share}");
    }
    let out = fewimu(&[
        "virtual-imu",
        amc.to_str().unwrap(),
        "--sensor",
        "nose",
        "--out",
        out_csv.to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("no joint 'nose'; the joints are root, lhipjoint"));
}

fn contacts_eval(dataset: &str, folder: &str, extra: &[&str]) -> serde_json::Value {
    let dir = data_dir().unwrap().join(folder);
    let mut args = vec![
        "contacts",
        "eval",
        "--dataset",
        dataset,
        dir.to_str().unwrap(),
        "--json",
    ];
    args.extend_from_slice(extra);
    ok_json(&args)
}

#[test]
fn contacts_eval_reports_every_metric_and_beats_the_peers_on_the_shared_data() {
    if data_dir().is_none() {
        return;
    }
    let keys = [
        "steps_detected_pct",
        "lr_classified_pct",
        "left_frames_pct",
        "right_frames_pct",
        "ic_precision",
        "ic_recall",
        "ic_f1_500ms",
        "ic_f1_100ms",
        "median_timing_error_s",
        "reliable_frames_pct",
    ];
    let v = contacts_eval("voisard", "voisard2023_ipol_gait_imu", &[]);
    for k in keys {
        assert!(v[k].is_number(), "{k} missing: {v}");
    }
    let trials = v["trials"].as_array().unwrap();
    assert_eq!(trials.len(), 20);
    for t in trials {
        for k in keys {
            assert!(t[k].is_number(), "{}: {k}", t["trial"]);
        }
    }
    // Pooled counts are the sums of the trials'.
    let sum = |k: &str| trials.iter().map(|t| t[k].as_u64().unwrap()).sum::<u64>();
    assert_eq!(v["reference"].as_u64().unwrap(), sum("reference"));
    assert_eq!(
        sum("reference"),
        689,
        "the reference contacts of trial_quality.csv"
    );
    // The best mobgap 1.2.0 detector on these trials (scripts/bench/contacts_mobgap.py):
    // F1 0.978 at ±0.5 s, 0.927 at ±0.1 s.
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    assert!(f(&v, "ic_f1_500ms") > 0.978, "{v}");
    assert!(f(&v, "ic_f1_100ms") > 0.927, "{v}");
    assert!(f(&v, "median_timing_error_s") <= 0.03);
    assert!(f(&v, "lr_classified_pct") > 85.0);
    // Mobilise-D lab trials, both references: mobgap's best, run per bout or on the whole
    // recording (`--context`), whichever is higher.
    for (reference, f5, f1) in [("indip", 0.883, 0.601), ("stereophoto", 0.896, 0.677)] {
        let m = contacts_eval(
            "mobgap",
            "mobgap_tvs_lab_example",
            &["--reference", reference],
        );
        assert_eq!(m["trials"].as_array().unwrap().len(), 6);
        assert!(f(&m, "ic_f1_500ms") > f5, "{reference}: {m}");
        assert!(f(&m, "ic_f1_100ms") > f1, "{reference}: {m}");
        assert!(f(&m, "lr_classified_pct") > 90.0, "{reference}: {m}");
    }
    // The dissertation's method: its steps column (89.1 %) on Voisard.
    let d = contacts_eval(
        "voisard",
        "voisard2023_ipol_gait_imu",
        &["--method", "dissertation"],
    );
    assert!(f(&d, "steps_detected_pct") > 89.1, "{d}");
}

#[test]
fn contacts_eval_stream_is_final_within_half_a_second_and_reports_toe_offs() {
    if data_dir().is_none() {
        return;
    }
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    let offline = contacts_eval("voisard", "voisard2023_ipol_gait_imu", &[]);
    let s = contacts_eval("voisard", "voisard2023_ipol_gait_imu", &["--stream"]);
    assert_eq!(s["mode"], "stream");
    assert!(f(&s, "latency_s") <= 0.25, "{s}");
    assert!(f(&offline, "latency_s") > 4.0, "{offline}");
    // The offline detector assumes its final contacts: no figures for them.
    assert!(offline["fc_f1_100ms"].is_null() && offline["fc_f1_500ms"].is_null());
    for k in ["fc_f1_100ms", "fc_f1_500ms"] {
        assert!(f(&s, k) > 0.85, "{k}: {s}");
    }
    // mobgap's best offline at ±0.1 s on these trials: 0.927 (IcdIonescu).
    assert!(f(&s, "ic_f1_100ms") > 0.921, "{s}");
    // Per-frame columns with final contacts detected and assumed.
    let a = &s["final_contacts_assumed"];
    assert!(
        f(a, "left_frames_pct") > 70.0 && f(a, "right_frames_pct") > 70.0,
        "{a}"
    );
    // The same keys as the offline eval, trial by trial too.
    for (k, _) in offline.as_object().unwrap() {
        assert!(s.get(k).is_some(), "{k} missing in the stream's eval");
    }
    // One subject: its two trials.
    let one = contacts_eval(
        "voisard",
        "voisard2023_ipol_gait_imu",
        &["--stream", "--subjects", "6"],
    );
    let names: Vec<&str> = one["trials"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["trial"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["6-1", "6-2"]);
    let m = contacts_eval(
        "mobgap",
        "mobgap_tvs_lab_example",
        &["--stream", "--reference", "stereophoto"],
    );
    // mobgap's best offline, whole recording, at ±0.1 s: 0.677.
    assert!(f(&m, "ic_f1_100ms") > 0.677, "{m}");
    // Only the step detector has a streaming form.
    let dir = data_dir().unwrap().join("voisard2023_ipol_gait_imu");
    let out = fewimu(&[
        "contacts",
        "eval",
        "--dataset",
        "voisard",
        dir.to_str().unwrap(),
        "--stream",
        "--method",
        "peaks",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--stream runs the causal step detector"));
}

#[test]
fn contacts_detect_names_the_file_and_the_cause() {
    let mut text =
        String::from("Acquisition frequency: 100 Hz\nPacketCounter\tAcc_X\tAcc_Y\tAcc_Z\n");
    for i in 0..500 {
        text.push_str(&format!("{i}\t0.0\t0.0\t9.80665\n"));
    }
    let p = scratch("no-gyro.txt", &text);
    let out = fewimu(&["contacts", "detect", p.to_str().unwrap()]);
    fewimu_testdata::assert_fails_with(&out, &["no-gyro.txt: no gyroscope channels"]);
    let mut text = String::from(
        "Acquisition frequency: 100 Hz\nPacketCounter\tAcc_X\tAcc_Y\tAcc_Z\tGyr_X\tGyr_Y\tGyr_Z\n",
    );
    for i in 0..100 {
        text.push_str(&format!("{i}\t0.0\t0.0\t9.80665\t0.01\t0\t0\n"));
    }
    let p = scratch("short.txt", &text);
    let out = fewimu(&["contacts", "detect", p.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(
            "short.txt: 1.00 s recorded (100 samples at 100 Hz): the detectors need at least 3 s"
        ),
        "{err}"
    );
    if let Some(dir) = data_dir() {
        let f = dir.join("voisard2023_ipol_gait_imu/GaitData/1-1_lb.txt");
        let out = fewimu(&[
            "contacts",
            "detect",
            f.to_str().unwrap(),
            "--forward",
            "0,0,-1",
            "--json",
        ]);
        fewimu_testdata::assert_ok(&out, &[]);
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let frames = v["frames"].as_u64().unwrap() as usize;
        assert_eq!(v["left"].as_str().unwrap().len(), frames);
        assert!(v["steps"].as_array().unwrap().len() >= 34);
    }
}
