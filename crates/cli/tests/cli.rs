//! Runs the real `fewimu` binary.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;
use std::process::Command;

fn fewimu(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fewimu"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// `FEWIMU_DATA`, or `../shared/data` beside the repository. `None` (with a message) when
/// absent, except in CI, where the data must be there.
fn data_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("FEWIMU_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"));
    if dir.is_dir() {
        return Some(dir);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "CI: the shared data is missing at {}",
        dir.display()
    );
    eprintln!(
        "skipped: no shared data at {} (set FEWIMU_DATA)",
        dir.display()
    );
    None
}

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
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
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
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.csv:3: column 'Acc_Y': 'oops' is not a number"),
        "{err}"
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
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("no header line names all of the columns")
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
    let out = fewimu(&[
        "preprocess",
        file.to_str().unwrap(),
        "--rate-in-hz",
        "100",
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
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
}
