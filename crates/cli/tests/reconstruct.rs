//! `fewimu reconstruct` on real HDM05 clips: the evaluation's runs and what they must
//! hold (test motions never in the base, the scenarios' bases, every key of the issue),
//! a base written to a file and to the database and read back, and bad input.

#![allow(clippy::unwrap_used)]

mod common;

use common::{fewimu, ok_json, scratch};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A folder of a few HDM05 clips (symlinks into the shared data) with the ASFs beside.
fn clips(dir: &Path, names: &[&str]) -> Option<PathBuf> {
    let data = fewimu_testdata::data_dir()?.join("hdm05_asf_amc");
    let out = dir.join("amc");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::create_dir_all(dir.join("asf")).unwrap();
    for a in ["bd", "bk", "dg"] {
        let f = format!("HDM_{a}.asf");
        let _ = std::os::unix::fs::symlink(data.join("asf").join(&f), dir.join("asf").join(&f));
    }
    for n in names {
        let f = format!("{n}.amc");
        std::os::unix::fs::symlink(data.join("amc").join(&f), out.join(&f)).unwrap();
    }
    Some(out)
}

/// The arguments of `fewimu reconstruct eval --kb <kb>`, then `rest`.
fn eval_args<'a>(kb: &'a str, rest: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["reconstruct", "eval", "--kb", kb];
    args.extend_from_slice(rest);
    args
}

const NAMES: [&str; 6] = [
    "HDM_bd_jogLeftCircle4StepsRstart_001_120",
    "HDM_bk_jogLeftCircle4StepsRstart_003_120",
    "HDM_dg_jogLeftCircle4StepsRstart_008_120",
    "HDM_bd_sneak2StepsLStart_001_120",
    "HDM_bk_sneak2StepsLStart_004_120",
    "HDM_dg_sneak2StepsLStart_007_120",
];

#[test]
fn eval_runs_hold_every_key_and_never_test_on_the_base() {
    let dir = scratch("eval");
    let Some(amc) = clips(&dir, &NAMES) else {
        return;
    };
    let a = amc.to_str().unwrap();
    let v = ok_json(&eval_args(
        a,
        &[
            "--test",
            a,
            "--setup",
            "E,H",
            "--method",
            "gccmr,olng",
            "--scenario",
            "db1,db2,db3",
            "--json",
        ],
    ));
    let total = v["base"]["frames"].as_u64().unwrap();
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3 * 2 * 2, "scenarios × setups × methods");
    let test_frames: u64 = v["tests"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["frames"].as_u64().unwrap())
        .sum();
    assert_eq!(
        test_frames, total,
        "every clip is a test motion and a base clip"
    );
    for r in runs {
        for key in [
            "setup",
            "method",
            "contacts",
            "scenario",
            "rms_cm",
            "frames",
            "fps",
            "ms_per_frame",
        ] {
            assert!(!r[key].is_null(), "{key} missing in {r}");
        }
        for stage in ["nn", "graph", "synthesis", "total"] {
            assert!(r["ms_per_frame"][stage].as_f64().unwrap() >= 0.0);
        }
        let rms = r["rms_cm"].as_f64().unwrap();
        assert!(rms.is_finite() && rms > 0.5 && rms < 60.0, "{rms}");
        assert_eq!(r["frames"].as_u64().unwrap(), total);
        assert_eq!(r["motions"].as_array().unwrap().len(), 6);
        // The largest sub-base never holds the test motion: DB1 is the base minus the
        // smallest test clip at most; DB2 the test actor's other clip; DB3 the other two
        // actors' four clips.
        let base = r["base_frames"].as_u64().unwrap();
        assert!(base < total, "{r}");
        assert_eq!(
            r["contacts"],
            if r["method"] == "gccmr" {
                "annotated"
            } else {
                "none"
            }
        );
    }
    // The same clips' own poses are not available, so the error is far above zero; a
    // base of jogs and sneaks reconstructs jogs and sneaks within a few decimetres.
    let db1_e: Vec<&Value> = runs
        .iter()
        .filter(|r| r["scenario"] == "DB1" && r["setup"] == "E [3 4 5]")
        .collect();
    assert_eq!(db1_e.len(), 2);
}

#[test]
fn a_base_file_and_a_stored_base_give_the_same_runs() {
    let dir = scratch("build");
    let Some(amc) = clips(&dir, &NAMES[..4]) else {
        return;
    };
    let a = amc.to_str().unwrap();
    let file = dir.join("base.fwkb");
    let built = ok_json(&[
        "reconstruct",
        "build",
        "--json",
        "--kb",
        a,
        "--out",
        file.to_str().unwrap(),
        "--mirror",
    ]);
    assert_eq!(built["clips"], 8, "4 clips and their mirrors");
    assert!(built["mirrored"].as_bool().unwrap());
    let from_files = ok_json(&eval_args(a, &["--mirror", "--test", a, "--json"]));
    let from_base = ok_json(&eval_args(file.to_str().unwrap(), &["--test", a, "--json"]));
    assert_eq!(
        from_files["runs"][0]["rms_cm"],
        from_base["runs"][0]["rms_cm"]
    );
    assert_eq!(from_base["base"]["frames"], built["frames"]);
    // Into the database, by a query over imported motions.
    let db = dir.join("m.sqlite");
    let db_s = db.to_str().unwrap();
    let out = fewimu(&["import", "--db", db_s, a]);
    fewimu_testdata::assert_ok(&out, &[]);
    let stored = ok_json(&[
        "reconstruct",
        "build",
        "--json",
        "--db",
        db_s,
        "--name",
        "jog",
        "--kb",
        "SELECT id FROM motion WHERE name LIKE '%jog%'",
    ]);
    assert_eq!(stored["clips"], 3, "the three jogs");
    assert_eq!(stored["stored"]["name"], "jog");
    let listed = fewimu(&[
        "query",
        db_s,
        "--sql",
        "SELECT name, clip_count, frame_count FROM knowledge_base",
    ]);
    let text = String::from_utf8_lossy(&listed.stdout);
    assert!(text.contains("jog"), "{text}");
}

#[test]
fn bad_input_is_refused_with_the_reason() {
    let dir = scratch("bad");
    let Some(amc) = clips(&dir, &NAMES[..2]) else {
        return;
    };
    let a = amc.to_str().unwrap();
    let sites = dir.join("sites.json");
    std::fs::write(&sites, r#"{"ankle": "ltibia"}"#).unwrap();
    let sites = sites.to_str().unwrap();
    let cases: [(&[&str], &str); 6] = [
        (
            &eval_args(a, &["--test", a, "--sites", sites]),
            "site map: 'ankle' is not a site",
        ),
        (
            &eval_args(a, &["--test", "/nonexistent/x.amc"]),
            "no such file",
        ),
        (&eval_args(a, &["--test", a, "--setup", "Q"]), "setup 'Q'"),
        (
            &eval_args(a, &["--test", a, "--method", "knn"]),
            "expected gccmr or olng",
        ),
        (
            &eval_args("SELECT id FROM motion", &["--test", a]),
            "needs --db",
        ),
        (&eval_args(a, &["--test", a, "--window", "0"]), "window"),
    ];
    for (args, want) in cases {
        let out = fewimu(args);
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{args:?}: {err}");
        // A site map's error is its own, not a setup's.
        assert!(
            !(want.starts_with("site map") && err.contains("Table 3.2")),
            "{err}"
        );
    }
    let broken = dir.join("broken.fwkb");
    std::fs::write(&broken, b"FWKB\x01\0\0\0\xff\xff\0\0{").unwrap();
    let out = fewimu(&eval_args(broken.to_str().unwrap(), &["--test", a]));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("byte 8"), "{err}");
}

/// Bandai Namco takes (a floor-level `joint_Root` above `Hips`, bones along x, the pelvis
/// turned 90° about z, `LowerLeg_L`/`LowerArm_L` names): a base of walks of two styles
/// reconstructs a walk of a third, leave one style out, within a few centimetres of the
/// retrieval lower bound — before the skeleton-agnostic root and heading every setup gave
/// about 19 cm, as an average pose would.
#[test]
fn bandai_walks_reconstruct_leave_one_style_out_near_the_lower_bound() {
    let Some(data) = fewimu_testdata::unpacked("bandai_namco_bvh", "dataset-2") else {
        return;
    };
    let dir = scratch("bandai");
    let (base, test) = (dir.join("base"), dir.join("test"));
    std::fs::create_dir_all(&base).unwrap();
    std::fs::create_dir_all(&test).unwrap();
    for style in ["normal", "active"] {
        for n in 1..=4 {
            let f = format!("dataset-2_walk_{style}_{n:03}.bvh");
            std::os::unix::fs::symlink(data.join(&f), base.join(&f)).unwrap();
        }
    }
    let f = "dataset-2_walk_masculine_001.bvh";
    std::os::unix::fs::symlink(data.join(f), test.join(f)).unwrap();
    std::os::unix::fs::symlink(data.join(f), base.join(f)).unwrap();
    let v = ok_json(&[
        "reconstruct",
        "eval",
        "--kb",
        base.to_str().unwrap(),
        "--test",
        test.to_str().unwrap(),
        "--scenario",
        "style",
        "--setup",
        "E",
        "--method",
        "gccmr,olng",
        "--lower-bound",
        "--json",
    ]);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    for r in runs {
        assert_eq!(r["scenario"], "style");
        // The test take's own style is left out of its base: 8 walks remain.
        assert!(r["base_frames"].as_u64().unwrap() < v["base"]["frames"].as_u64().unwrap());
        let (rms, bound) = (
            r["rms_cm"].as_f64().unwrap(),
            r["lower_bound_cm"].as_f64().unwrap(),
        );
        assert!(bound > 0.0 && bound < rms, "{r}");
        assert!(
            rms < 12.0,
            "{} {}: {rms} cm (bound {bound})",
            r["method"],
            r["setup"]
        );
    }
}
