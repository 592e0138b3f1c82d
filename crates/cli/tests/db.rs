//! `fewimu import` and `fewimu query` through the real binary.
#![allow(clippy::unwrap_used)]

mod common;

use common::{fewimu, scratch};
use fewimu_testdata::data_dir;
use fewimu_testdata::stdout_json as json;

#[test]
fn import_then_query_then_reimport() {
    let Some(data) = data_dir() else { return };
    let dir = scratch("import");
    let db = dir.join("m.sqlite");
    let db_s = db.to_str().unwrap();
    let src = data.join("cmu_asf_amc/02");
    let out = fewimu(&[
        "import",
        "--json",
        "--db",
        db_s,
        "--timestamp",
        "2026-01-01T00:00:00Z",
        src.to_str().unwrap(),
    ]);
    // 02_01_crlf.amc and 02_01.amc are the same take with other line ends: both import.
    fewimu_testdata::assert_ok(&out, &[]);
    let s = json(&out);
    for key in ["files", "rows", "seconds", "errors"] {
        assert!(s.get(key).is_some(), "summary lacks {key}: {s}");
    }
    assert_eq!(s["files"], 3, "{s}");
    let amc_rows = s["rows"]["amc_data"].as_u64().unwrap();
    // Frames × (bones with dof + root), from the text.
    let amc = std::fs::read_to_string(src.join("02_01.amc")).unwrap();
    let asf = std::fs::read_to_string(src.join("02.asf")).unwrap();
    let frames = amc
        .lines()
        .filter(|l| !l.trim().is_empty() && l.trim().bytes().all(|b| b.is_ascii_digit()))
        .count();
    let slots = 1 + asf
        .lines()
        .filter(|l| l.trim_start().starts_with("dof "))
        .count();
    assert_eq!(amc_rows as usize, 2 * frames * slots);

    let q = fewimu(&["query", db_s, "--saved", "all_actors", "--json"]);
    assert!(q.status.success(), "{}", String::from_utf8_lossy(&q.stderr));
    let r = json(&q);
    assert_eq!(r["row_count"], 1);
    assert_eq!(r["rows"][0][1], "cmu-02");
    assert!(r["ms"].as_f64().unwrap() >= 0.0);
    assert!(r["columns"].as_array().unwrap().iter().any(|c| c == "name"));

    let q = fewimu(&[
        "query",
        db_s,
        "--sql",
        "SELECT count(*) AS n FROM amc_data WHERE frame < :f",
        "--param",
        "f=10",
        "--json",
    ]);
    assert!(q.status.success(), "{}", String::from_utf8_lossy(&q.stderr));
    assert_eq!(json(&q)["rows"][0][0], (2 * 10 * slots) as u64);

    // A value that is SQL is only ever a value.
    let q = fewimu(&[
        "query",
        db_s,
        "--saved",
        "subjects_of_type",
        "--param",
        "type=x' OR '1'='1",
        "--json",
    ]);
    assert_eq!(json(&q)["row_count"], 0);

    let again = fewimu(&["import", "--json", "--db", db_s, src.to_str().unwrap()]);
    assert!(again.status.success());
    let a = json(&again);
    assert_eq!(a["files"], 0);
    assert_eq!(a["duplicates"], 3);
    assert_eq!(a["total_rows"], 0);
}

#[test]
fn bad_files_are_reported_and_the_rest_imports() {
    let Some(data) = data_dir() else { return };
    let dir = scratch("bad");
    std::fs::copy(data.join("cmu_asf_amc/35/35.asf"), dir.join("35.asf")).unwrap();
    std::fs::copy(data.join("cmu_asf_amc/35/35_01.amc"), dir.join("35_01.amc")).unwrap();
    let c3d =
        std::fs::read(data.join("hdm05_asf_amc/paired_amc_c3d/HDM_dg_06-03_03_120.c3d")).unwrap();
    std::fs::write(dir.join("cut.c3d"), &c3d[..700]).unwrap();
    let db = dir.join("m.sqlite");
    let out = fewimu(&[
        "import",
        "--json",
        "--db",
        db.to_str().unwrap(),
        dir.join("35.asf").to_str().unwrap(),
        dir.join("35_01.amc").to_str().unwrap(),
        dir.join("cut.c3d").to_str().unwrap(),
    ]);
    assert!(
        !out.status.success(),
        "a failed file makes the exit status 1"
    );
    let s = json(&out);
    assert_eq!(s["files"], 2);
    let errors = s["errors"].as_array().unwrap();
    assert_eq!(errors.len(), 1);
    assert!(errors[0]["path"].as_str().unwrap().ends_with("cut.c3d"));
    assert!(
        errors[0]["cause"].as_str().unwrap().contains("C3D"),
        "{}",
        errors[0]["cause"]
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("cut.c3d"), "{stderr}");
    let q = fewimu(&[
        "query",
        db.to_str().unwrap(),
        "--sql",
        "SELECT count(*) FROM c3d_file",
        "--json",
    ]);
    assert_eq!(json(&q)["rows"][0][0], 0);
}

#[test]
fn query_errors_are_clear() {
    let dir = scratch("qerr");
    let db = dir.join("e.sqlite");
    let db_s = db.to_str().unwrap();
    let missing = fewimu(&["query", db_s, "--saved", "all_actors"]);
    assert!(!missing.status.success());
    assert!(String::from_utf8_lossy(&missing.stderr).contains("no such database"));
    let out = fewimu(&["import", "--db", db_s, dir.to_str().unwrap()]);
    fewimu_testdata::assert_ok(&out, &[]);
    // Without --json the summary is text.
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("imported 0 files: 0 rows in "), "{text}");
    let bad = fewimu(&["query", db_s, "--sql", "SELEC 1"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("syntax error"));
    let nosuch = fewimu(&["query", db_s, "--saved", "nope"]);
    assert!(
        String::from_utf8_lossy(&nosuch.stderr).contains("all_actors"),
        "lists the saved queries"
    );
    let param = fewimu(&["query", db_s, "--saved", "all_actors", "--param", "x=1"]);
    assert!(String::from_utf8_lossy(&param.stderr).contains("no parameter 'x'"));
    let list = fewimu(&["queries"]);
    assert!(String::from_utf8_lossy(&list.stdout).contains("amc_data_of_event"));
    let pg = fewimu(&["schema", "--dialect", "postgres"]);
    assert!(String::from_utf8_lossy(&pg.stdout).contains("GENERATED"));
}

/// `fewimu demo-db`: the demo image carries what the live views need — a knowledge base
/// and a biometrics model, both without the held-out subject, that load and run.
#[test]
fn demo_db_holds_a_base_and_a_model_without_the_held_out_subject() {
    use fewimu_motiondb::demo::{demo_clips, demo_subjects, HELD_OUT_ACTOR};
    let dir = scratch("demo");
    let db = dir.join("demo.sqlite");
    let out = fewimu(&["demo-db", "--json", "--out", db.to_str().unwrap()]);
    fewimu_testdata::assert_ok(&out, &[]);
    let summary = json(&out);
    let c = rusqlite::Connection::open(&db).unwrap();

    // The base: every clip but the held-out subject's, by the generator's own list.
    let bytes: Vec<u8> = c
        .query_row("SELECT bytes FROM knowledge_base", [], |r| r.get(0))
        .unwrap();
    let kb = fewimu_reconstruction::KnowledgeBase::from_bytes(&bytes).unwrap();
    let mut want: Vec<String> = demo_clips()
        .into_iter()
        .filter(|c| c.actor != HELD_OUT_ACTOR)
        .map(|c| c.name)
        .collect();
    want.sort();
    let mut got: Vec<String> = kb.clips().iter().map(|c| c.name.clone()).collect();
    got.sort();
    assert_eq!(got, want);
    assert_eq!(summary["knowledge_base"]["clips"], want.len());
    let held_in_base: i64 = c
        .query_row(
            "SELECT count(*) FROM knowledge_base_motion k JOIN actors_motion am ON am.motion_id = k.motion_id \
             JOIN actors a ON a.id = am.actors_id WHERE a.name = ?1",
            [HELD_OUT_ACTOR],
            |r| r.get(0),
        )
        .unwrap();
    assert_eq!(held_in_base, 0);

    // The model: trained on every other subject, labelled synthesized, and it estimates
    // the held-out subject's walk.
    let (bytes, synthesized, subjects_json): (Vec<u8>, bool, String) = c
        .query_row(
            "SELECT bytes, synthesized, subjects_json FROM biometrics_model",
            [],
            |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)),
        )
        .unwrap();
    assert!(synthesized);
    let model = fewimu_biometrics::Model::from_bytes(&bytes).unwrap();
    let mut subjects = model.subjects.clone();
    subjects.sort();
    let mut others: Vec<String> = demo_subjects()
        .into_iter()
        .map(|s| s.actor)
        .filter(|a| a != HELD_OUT_ACTOR)
        .collect();
    others.sort();
    assert_eq!(subjects, others);
    let stored: Vec<String> = serde_json::from_str(&subjects_json).unwrap();
    assert_eq!(stored.len(), others.len());
    let mut st = c
        .prepare(
            "SELECT d.acc_x_mps2, d.acc_y_mps2, d.acc_z_mps2, d.gyr_x_rads, d.gyr_y_rads, d.gyr_z_rads, f.frame_rate \
             FROM imu_data d JOIN imu_file f ON f.id = d.imu_file_id JOIN joints j ON j.id = d.joint_id \
             JOIN actors_motion am ON am.motion_id = f.motion_id JOIN actors a ON a.id = am.actors_id \
             WHERE a.name = ?1 AND j.name = 'lowerback' ORDER BY f.id, d.frame",
        )
        .unwrap();
    let (mut acc, mut gyr, mut rate) = (Vec::new(), Vec::new(), 0.0);
    let mut rows = st.query([HELD_OUT_ACTOR]).unwrap();
    while let Some(r) = rows.next().unwrap() {
        for k in 0..3 {
            acc.push(r.get::<_, f64>(k).unwrap() as f32);
            gyr.push(r.get::<_, f64>(3 + k).unwrap() as f32);
        }
        rate = r.get(6).unwrap();
    }
    assert!(
        acc.len() >= 3 * 500,
        "the held-out walk: {} samples",
        acc.len() / 3
    );
    let rec = fewimu_biometrics::Recording::new(rate, &acc, &gyr).unwrap();
    let seg = fewimu_biometrics::segment_steps(&rec, &model.segment_params()).unwrap();
    assert!(seg.steps.len() >= 8, "steps in 10 s: {}", seg.steps.len());
    let features = fewimu_biometrics::step_features(&rec, &seg.steps).unwrap();
    let p = model.predict(&features, rate).unwrap();
    assert_eq!(p.steps, seg.steps.len());
    assert!(p.classes[0].is_some(), "a gender estimate");
    let _ = std::fs::remove_dir_all(&dir);
}

/// An image of the previous schema (the motiondb fixture) is migrated when a command
/// opens it, with a warning, and then answers the dissertation's names.
#[test]
fn an_old_image_is_migrated_when_opened() {
    let dir = scratch("migrate");
    let db = dir.join("v1.sqlite");
    let fixture = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../motiondb/tests/fixtures/schema_v1.sqlite");
    std::fs::copy(fixture, &db).unwrap();
    let db_s = db.to_str().unwrap();
    let sql = "SELECT mk.label, d.x FROM c3d_data d JOIN markers mk ON mk.id = d.marker_id \
               WHERE d.c3d_file_id = 900 AND d.frame = 1 ORDER BY mk.label";
    let q = fewimu(&["query", db_s, "--sql", sql, "--json"]);
    assert!(q.status.success(), "{}", String::from_utf8_lossy(&q.stderr));
    let err = String::from_utf8_lossy(&q.stderr);
    assert!(
        err.contains("warning:") && err.contains("v1.sqlite") && err.contains("columns renamed"),
        "{err}"
    );
    let r = json(&q);
    assert_eq!(r["rows"][1][0], "RFHD");
    assert_eq!(r["rows"][1][1], 0.31);
    // The second time there is nothing to say.
    let again = fewimu(&["query", db_s, "--saved", "all_actors", "--json"]);
    assert!(again.status.success());
    assert!(!String::from_utf8_lossy(&again.stderr).contains("migrated"));
    // The dissertation's queries as printed, by the app's names; listed by `queries`.
    let list = fewimu(&["queries"]);
    let list = String::from_utf8_lossy(&list.stdout).into_owned();
    assert_eq!(
        list.lines()
            .filter(|l| l.starts_with("dissertation:"))
            .count(),
        12,
        "{list}"
    );
    let animals = json(&fewimu(&[
        "query",
        db_s,
        "--saved",
        "dissertation:quadruped-1",
        "--json",
    ]));
    assert_eq!(animals["row_count"], 1);
    assert!(animals["columns"]
        .as_array()
        .unwrap()
        .iter()
        .any(|c| c == "type_id"));
    let bad = fewimu(&["query", db_s, "--saved", "dissertation:human-9"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("there are: human-1"));
    let literal = fewimu(&[
        "query",
        db_s,
        "--saved",
        "dissertation:human-1",
        "--param",
        "x=1",
    ]);
    assert!(String::from_utf8_lossy(&literal.stderr).contains("take no --param"));
}
