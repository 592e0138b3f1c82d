//! The importer on the real shared data: every count checked against one computed here
//! from the files' text (not through the readers), re-import, a bad file, frame blobs
//! against the relational rows, and the saved queries.

mod common;

use fewimu_motiondb::import::{import_files, ImportOptions, SourceFile, Subjects, Summary};
use fewimu_motiondb::{
    apply_schema, frames_from_rows, load_frames, run_saved, Engine, Indexes, SqliteEngine,
};
use std::collections::BTreeSet;
use std::path::Path;

use fewimu_testdata::data_dir;

/// Every file below `rel`, with paths relative to the data directory.
fn files_under(dir: &Path, rel: &str) -> Vec<SourceFile> {
    fewimu_testdata::files_below(&dir.join(rel))
        .into_iter()
        .map(|p| {
            SourceFile::new(
                fewimu_testdata::relative(dir, &p),
                std::fs::read(&p).expect("read"),
            )
        })
        .collect()
}

fn count(db: &mut SqliteEngine, sql: &str) -> i64 {
    db.query(sql, &[]).expect(sql).get(0, 0).expect("count")
}

const TABLES: &[&str] = &[
    "motion",
    "actors",
    "actors_motion",
    "keywords",
    "annotations",
    "joints",
    "skeleton",
    "skeleton_misc",
    "amc_file",
    "amc_data",
    "bvh_file",
    "bvh_data",
    "c3d_file",
    "c3d_data",
    "markers",
    "animal",
    "animal_motion",
    "source_file",
    "frame_blob",
    "physics_based_features",
];

fn table_counts(db: &mut SqliteEngine) -> Vec<(String, i64)> {
    TABLES
        .iter()
        .map(|t| {
            (
                t.to_string(),
                count(db, &format!("SELECT count(*) FROM {t}")),
            )
        })
        .collect()
}

/// AMC frames counted from the text: lines holding one integer alone.
fn amc_frames(text: &str) -> usize {
    text.lines()
        .filter(|l| {
            let t = l.trim();
            !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit())
        })
        .count()
}

/// Bones with a `dof` line in an ASF's text, plus the root.
fn asf_slots(text: &str) -> usize {
    1 + text
        .lines()
        .filter(|l| l.trim_start().starts_with("dof "))
        .count()
}

fn human_files(dir: &Path) -> Vec<SourceFile> {
    let mut files = files_under(dir, "hdm05_asf_amc");
    files.extend(files_under(dir, "cmu_asf_amc"));
    // The C3D of the AMC/C3D pair is imported later, to see it join its take.
    files.retain(|f| !f.path.ends_with(".c3d"));
    files
}

fn import(db: &mut SqliteEngine, files: &[SourceFile], subjects: Subjects) -> Summary {
    let options = ImportOptions {
        subjects,
        timestamp: "2026-12-14T00:00:00Z".into(),
        ..ImportOptions::default()
    };
    import_files(db, files, &options, &mut |_, _, _| true)
}

fn fresh() -> SqliteEngine {
    let mut db = SqliteEngine::open_in_memory().expect("db");
    apply_schema(&mut db, Indexes::With).expect("schema");
    db
}

#[test]
fn human_data_imports_with_independent_counts() {
    let Some(dir) = data_dir() else { return };
    let files = human_files(&dir);
    let mut db = fresh();
    let summary = import(&mut db, &files, Subjects::Human);
    assert!(summary.errors.is_empty(), "{:?}", summary.errors);

    // amc_data: frames × (bones with dof + root) per AMC, from the text.
    let mut expected_rows = 0usize;
    let mut expected_throw_bd = 0usize;
    let mut amc_count = 0;
    for f in files.iter().filter(|f| f.path.ends_with(".amc")) {
        let text = String::from_utf8_lossy(&f.bytes);
        let name = Path::new(&f.path)
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let asf_rel = if name.starts_with("HDM_") {
            let actor = name.split('_').nth(1).unwrap();
            if f.path.contains("paired") {
                format!("hdm05_asf_amc/paired_amc_c3d/HDM_{actor}.asf")
            } else {
                format!("hdm05_asf_amc/asf/HDM_{actor}.asf")
            }
        } else {
            let subject = name.split('_').next().unwrap();
            format!("cmu_asf_amc/{subject}/{subject}.asf")
        };
        let asf = std::fs::read_to_string(dir.join(&asf_rel)).unwrap();
        let n = amc_frames(&text) * asf_slots(&asf);
        expected_rows += n;
        if name.starts_with("HDM_bd_throw") {
            expected_throw_bd += n;
        }
        amc_count += 1;
    }
    assert_eq!(count(&mut db, "SELECT count(*) FROM amc_file"), amc_count);
    // physics_based_features: a row per AMC frame, the COM of a standing human height.
    let frames_total: i64 = count(&mut db, "SELECT sum(frame_count) FROM amc_file");
    assert_eq!(
        count(&mut db, "SELECT count(*) FROM physics_based_features"),
        frames_total
    );
    let (lo, hi): (f64, f64) = {
        let r = db
            .query(
                "SELECT min(com_y_m), max(com_y_m) FROM physics_based_features",
                &[],
            )
            .unwrap();
        (r.get(0, 0).unwrap(), r.get(0, 1).unwrap())
    };
    assert!(lo > 0.0 && hi < 1.4, "COM height {lo}..{hi} m");
    assert_eq!(
        count(&mut db, "SELECT count(*) FROM amc_data") as usize,
        expected_rows
    );
    assert!(expected_throw_bd > 0);

    // Actors: HDM05's from the names, CMU's subjects with trials.
    let mut actors = BTreeSet::new();
    for f in &files {
        let name = Path::new(&f.path)
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        if let Some(rest) = name.strip_prefix("HDM_") {
            if name.ends_with(".amc") || name.ends_with(".c3d") {
                actors.insert(rest.split('_').next().unwrap().to_owned());
            }
        } else if name.ends_with(".amc") {
            let stem = name.trim_end_matches(".amc");
            let parts: Vec<&str> = stem.split('_').collect();
            if parts.len() == 2 {
                actors.insert(format!("cmu-{}", parts[0]));
            }
        }
    }
    let rows = run_saved(&mut db, "all_actors", &[]).expect("query");
    let got: BTreeSet<String> = (0..rows.len())
        .map(|r| rows.get::<String>(r, 1).unwrap())
        .collect();
    assert_eq!(got, actors);

    // Events from the class names in the file names.
    let classes: Vec<String> = files
        .iter()
        .filter(|f| f.path.contains("/amc/"))
        .map(|f| {
            Path::new(&f.path)
                .file_name()
                .unwrap()
                .to_string_lossy()
                .split('_')
                .nth(2)
                .unwrap()
                .to_owned()
        })
        .collect();
    let n = |pred: &dyn Fn(&str) -> bool| classes.iter().filter(|c| pred(c)).count();
    let jog = run_saved(
        &mut db,
        "motions_of_event",
        &[("event".into(), "jog".into())],
    )
    .unwrap();
    assert_eq!(jog.len(), n(&|c| c.starts_with("jog")));
    let sports = ["throw", "kick", "elbowToKnee", "rotateArms", "squat"];
    let group = run_saved(
        &mut db,
        "annotations_of_group",
        &[("group".into(), "sports".into())],
    )
    .unwrap();
    assert_eq!(group.len(), n(&|c| sports.iter().any(|s| c.starts_with(s))));
    let loco = run_saved(
        &mut db,
        "annotations_of_group",
        &[("group".into(), "locomotion".into())],
    )
    .unwrap();
    assert_eq!(
        loco.len(),
        n(&|c| ["jog", "hop", "sneak"].iter().any(|s| c.starts_with(s)))
    );
    let throw = run_saved(&mut db, "amc_data_of_event", &[]).unwrap();
    assert_eq!(throw.len(), expected_throw_bd);
    // The blob version holds the same numbers: per take, frames × the take's channels.
    let blobs = run_saved(&mut db, "amc_frames_of_event", &[]).unwrap();
    let mut values = 0usize;
    for r in 0..blobs.len() {
        let frames: i64 = blobs.get(r, 2).unwrap();
        let data: Vec<u8> = blobs.get(r, 5).unwrap();
        values += data.len() / 4;
        assert_eq!(data.len() as i64 % (4 * frames), 0);
    }
    let dofs: i64 = db
        .query("SELECT count(tx) + count(ty) + count(tz) + count(rx) + count(ry) + count(rz) + count(l) FROM amc_data d JOIN amc_file f ON f.id = d.amc_file_id WHERE f.path LIKE '%HDM_bd_throw%'", &[])
        .unwrap()
        .get(0, 0)
        .unwrap();
    assert_eq!(values as i64, dofs);
    let none = run_saved(
        &mut db,
        "amc_data_of_event",
        &[("actor".into(), "mm".into())],
    )
    .unwrap();
    assert_eq!(none.len(), 0, "mm is in the holdout, not the shared data");

    // The AMC/C3D pair is one motion, synchronised frame for frame.
    let c3d = files_under(&dir, "hdm05_asf_amc/paired_amc_c3d");
    let s2 = import(&mut db, &c3d, Subjects::Human);
    assert!(s2.errors.is_empty(), "{:?}", s2.errors);
    assert_eq!(s2.imported(), 1, "only the C3D is new");
    assert_eq!(
        count(
            &mut db,
            "SELECT count(*) FROM motion WHERE name = 'HDM_dg_06-03_03_120'"
        ),
        1
    );
    let sync = run_saved(&mut db, "synchronized_c3d", &[]).unwrap();
    assert_eq!(sync.len(), 202);
    for r in 0..sync.len() {
        assert_eq!(
            sync.get::<i64>(r, 1).unwrap(),
            sync.get::<i64>(r, 2).unwrap()
        );
    }

    // Importing again adds nothing.
    let before = table_counts(&mut db);
    let again = import(&mut db, &files, Subjects::Human);
    assert_eq!(again.imported(), 0);
    assert_eq!(again.duplicates() + again.ignored(), files.len());
    assert_eq!(table_counts(&mut db), before);
    let fk = db.query("PRAGMA foreign_key_check", &[]).unwrap();
    assert!(fk.is_empty(), "{:?}", fk.rows);
}

#[test]
fn frame_blobs_equal_the_rows() {
    let Some(dir) = data_dir() else { return };
    let mut files = files_under(&dir, "cmu_asf_amc/02");
    files.extend(files_under(&dir, "hdm05_asf_amc/paired_amc_c3d"));
    files.extend(files_under(&dir, "mann_dog_mocap_bvh").into_iter().take(2));
    let mut db = fresh();
    let s = import(&mut db, &files, Subjects::Human);
    assert!(s.errors.is_empty(), "{:?}", s.errors);
    let tables = db
        .query("SELECT file_table, file_id FROM frame_blob", &[])
        .unwrap();
    assert!(tables.len() >= 4);
    for r in 0..tables.len() {
        let table: String = tables.get(r, 0).unwrap();
        let id: i64 = tables.get(r, 1).unwrap();
        let blob = load_frames(&mut db, &table, id).unwrap();
        let rows = frames_from_rows(&mut db, &table, id, Some(&blob.channels)).unwrap();
        assert_eq!(blob.frame_count, rows.frame_count, "{table} {id}");
        assert_eq!(blob.data.len(), rows.data.len());
        for (i, (a, b)) in blob.data.iter().zip(&rows.data).enumerate() {
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "{table} {id} value {i}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn a_bad_file_is_reported_and_leaves_nothing() {
    let Some(dir) = data_dir() else { return };
    let asf = fewimu_testdata::read(&dir, "cmu_asf_amc/02/02.asf");
    let amc = fewimu_testdata::read(&dir, "cmu_asf_amc/02/02_01.amc");
    let text = String::from_utf8_lossy(&amc).into_owned();
    // Cut inside frame 100: after its number and two bone lines.
    let at = text.find("\n100\n").unwrap() + 5;
    let cut_end = at + text[at..].match_indices('\n').nth(1).unwrap().0;
    let truncated = text.as_bytes()[..cut_end].to_vec();
    let mut db = fresh();
    let ok = import(
        &mut db,
        &[SourceFile::new("s/02.asf", asf.clone())],
        Subjects::Human,
    );
    assert!(ok.errors.is_empty());
    let before = table_counts(&mut db);
    let bad = import(
        &mut db,
        &[
            SourceFile::new("s/02.asf", asf.clone()),
            SourceFile::new("s/02_01.amc", truncated),
        ],
        Subjects::Human,
    );
    assert_eq!(bad.errors.len(), 1, "{:?}", bad.errors);
    let e = &bad.errors[0];
    assert_eq!(e.path, "s/02_01.amc");
    assert!(
        e.cause.contains("s/02_01.amc") && e.cause.contains("frame") && e.cause.contains("missing"),
        "{}",
        e.cause
    );
    assert_eq!(
        table_counts(&mut db),
        before,
        "the failed file left rows behind"
    );
    // A file with no skeleton to go with it.
    let lone = import(
        &mut db,
        &[SourceFile::new("t/02_01.amc", amc.clone())],
        Subjects::Human,
    );
    assert!(
        lone.errors[0].cause.contains("no ASF"),
        "{}",
        lone.errors[0].cause
    );
    // A truncated C3D names the file and the byte.
    let c3d = fewimu_testdata::read(&dir, "hdm05_asf_amc/paired_amc_c3d/HDM_dg_06-03_03_120.c3d");
    let cut = import(
        &mut db,
        &[SourceFile::new("u/x.c3d", c3d[..c3d.len() / 2].to_vec())],
        Subjects::Human,
    );
    assert_eq!(cut.errors.len(), 1);
    assert!(
        cut.errors[0].cause.starts_with("u/x.c3d: "),
        "{}",
        cut.errors[0].cause
    );
    assert_eq!(table_counts(&mut db), before);
    // And the good one still imports afterwards.
    let good = import(
        &mut db,
        &[
            SourceFile::new("s/02_01.amc", amc),
            SourceFile::companion("s/02.asf", asf),
        ],
        Subjects::Human,
    );
    assert!(good.errors.is_empty(), "{:?}", good.errors);
    assert_eq!(good.imported(), 1);
}

#[test]
fn quadruped_data_and_queries() {
    let Some(dir) = data_dir() else { return };
    let files = files_under(&dir, "mann_dog_mocap_bvh");
    let mut db = fresh();
    let s = import(&mut db, &files, Subjects::Quadruped);
    assert!(s.errors.is_empty(), "{:?}", s.errors);
    let bvhs: Vec<String> = files
        .iter()
        .filter(|f| f.path.ends_with(".bvh"))
        .map(|f| {
            Path::new(&f.path)
                .file_stem()
                .unwrap()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    assert_eq!(s.imported(), bvhs.len());
    // Subjects: the names' first field.
    let dogs: BTreeSet<&str> = bvhs.iter().map(|b| b.split('_').next().unwrap()).collect();
    assert_eq!(
        run_saved(&mut db, "all_subjects", &[]).unwrap().len(),
        dogs.len()
    );
    assert_eq!(
        run_saved(&mut db, "subjects_of_type", &[]).unwrap().len(),
        dogs.len()
    );
    assert_eq!(
        run_saved(
            &mut db,
            "subjects_of_type",
            &[("type".into(), "sheep".into())]
        )
        .unwrap()
        .len(),
        0
    );
    // Gaits from the clip list, read here with a plain split.
    let info = String::from_utf8_lossy(&fewimu_testdata::read(
        &dir,
        "mann_dog_mocap_bvh/dog_clips_info.txt",
    ))
    .into_owned();
    let kind_of = |clip: &str| -> Option<String> {
        info.lines().find_map(|l| {
            let mut w = l.split_whitespace();
            (w.next()?.trim_end_matches('*') == clip)
                .then(|| w.next().map(|n| n.to_owned()))
                .flatten()
        })
    };
    let walk_or_run = bvhs
        .iter()
        .filter(|b| {
            kind_of(b).is_some_and(|k| k.starts_with("dog_walk") || k.starts_with("dog_run"))
        })
        .count();
    assert!(walk_or_run > 0);
    assert_eq!(
        run_saved(&mut db, "motions_of_two_gaits", &[])
            .unwrap()
            .len(),
        walk_or_run
    );
    let cameras = count(&mut db, "SELECT count(*) FROM camera");
    assert_eq!(
        run_saved(
            &mut db,
            "cameras_of_gait",
            &[("gait".into(), "walk".into())]
        )
        .unwrap()
        .len() as i64,
        cameras
    );
    // bvh_data: frames × joints with channels, frames from the text.
    for f in files.iter().filter(|f| f.path.ends_with(".bvh")) {
        let text = String::from_utf8_lossy(&f.bytes);
        let frames: usize = text
            .lines()
            .find_map(|l| l.trim().strip_prefix("Frames:"))
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        let joints = text
            .lines()
            .filter(|l| l.trim_start().starts_with("CHANNELS"))
            .count();
        let rows = count(&mut db, &format!("SELECT count(*) FROM bvh_data d JOIN bvh_file f ON f.id = d.bvh_file_id WHERE f.path = '{}'", f.path));
        assert_eq!(rows as usize, frames * joints, "{}", f.path);
    }
}

#[test]
fn motion_tensor_of_real_takes() {
    use fewimu_motiondb::{motion_tensor, TensorSpec};
    let Some(dir) = data_dir() else { return };
    let mut db = fresh();
    let s = import(
        &mut db,
        &files_under(&dir, "hdm05_asf_amc"),
        Subjects::Human,
    );
    assert!(s.errors.is_empty(), "{:?}", s.errors);
    let spec = TensorSpec {
        actors: vec!["bd".into(), "bk".into(), "dg".into()],
        classes: vec!["hop".into(), "sneak".into(), "throw".into()],
        repetitions: 2,
        frames: 50,
        source: Some("HDM05".into()),
    };
    let t = motion_tensor(&mut db, &spec).expect("tensor");
    let nd = t.channels.len();
    assert_eq!(t.shape, [3, 3, 2, 50, nd]);
    assert_eq!(t.data.len(), 3 * 3 * 2 * 50 * nd);
    // Two hops and two sneaks per actor, one throw: the second throw slot is empty.
    for a in 0..3 {
        assert!(t.motions[a * 6].is_some() && t.motions[a * 6 + 1].is_some());
        assert!(t.motions[a * 6 + 4].is_some() && t.motions[a * 6 + 5].is_none());
    }
    // Each slot's first and last frame are the take's first and last frame.
    let m = t.motions[0].unwrap();
    let file: i64 = db
        .query("SELECT id FROM amc_file WHERE motion_id = ?1", &[m.into()])
        .unwrap()
        .get(0, 0)
        .unwrap();
    let f = load_frames(&mut db, "amc_file", file).unwrap();
    assert_eq!(&t.data[..nd], &f.data[..nd]);
    assert_eq!(
        &t.data[49 * nd..50 * nd],
        &f.data[(f.frame_count - 1) * nd..f.frame_count * nd]
    );
    assert!(t.data[5 * 50 * nd..6 * 50 * nd].iter().all(|v| v.is_nan()));
}

#[test]
fn physics_rows_equal_the_kinematics_crate() {
    use fewimu_formats::asf_amc::{read_amc, read_asf};
    use fewimu_kinematics::{physics_features, BodyModel, PhysicsParams, Sex};
    let Some(dir) = data_dir() else { return };
    let asf = fewimu_testdata::read(&dir, "hdm05_asf_amc/asf/HDM_bk.asf");
    let amc = fewimu_testdata::read(&dir, "hdm05_asf_amc/amc/HDM_bk_squat1Reps_013_120.amc");
    let mut db = fresh();
    let s = import(
        &mut db,
        &[
            SourceFile::new("a/asf/HDM_bk.asf", asf.clone()),
            SourceFile::new("a/amc/HDM_bk_squat1Reps_013_120.amc", amc.clone()),
        ],
        Subjects::Human,
    );
    assert!(s.errors.is_empty(), "{:?}", s.errors);
    let motion = read_amc(&read_asf(&asf).unwrap(), &amc).unwrap();
    let model = BodyModel::for_skeleton(&motion.skeleton, Sex::Male, 70.0);
    let want = physics_features(&motion, &model, &PhysicsParams::default()).unwrap();
    let rows = db.query("SELECT com_x_m, com_y_m, com_z_m, zmp_x_m, zmp_z_m, ang_mom_x_kgm2ps FROM physics_based_features ORDER BY frame", &[]).unwrap();
    assert_eq!(rows.len(), motion.frames());
    for f in 0..rows.len() {
        let com_y: f64 = rows.get(f, 1).unwrap();
        assert_eq!(com_y as f32, want.com_m[3 * f + 1], "frame {f}");
        let zmp: Option<f64> = match &rows.rows[f][3] {
            fewimu_motiondb::Value::Real(v) => Some(*v),
            _ => None,
        };
        let w = want.zmp_m[2 * f];
        assert!(
            zmp.map_or(w.is_nan(), |z| z as f32 == w),
            "frame {f}: {zmp:?} vs {w}"
        );
    }
}

/// The PostgreSQL servers the environment names (`scripts/test.sh` starts them), trimmed;
/// `None` after a note when one is missing — except under CI, where that fails the test.
#[cfg(feature = "postgres")]
fn pg_urls<const N: usize>(keys: [&str; N]) -> Option<[String; N]> {
    let urls = keys.map(|k| {
        std::env::var(k)
            .ok()
            .map(|u| u.trim().to_owned())
            .filter(|u| !u.is_empty())
    });
    if urls.iter().all(Option::is_some) {
        return Some(urls.map(Option::unwrap));
    }
    assert!(
        std::env::var("CI").map_or(true, |v| v.is_empty() || v == "0" || v == "false"),
        "CI must run the PostgreSQL import tests ({}; scripts/test.sh starts the servers)",
        keys.join(", ")
    );
    eprintln!("skipped: {} needed", keys.join(" and "));
    None
}

/// The same import into PostgreSQL gives the same rows and the same saved-query answers.
#[cfg(feature = "postgres")]
#[test]
fn postgres_import_matches_sqlite() {
    use fewimu_motiondb::{saved_queries, PgEngine};
    let Some(dir) = data_dir() else { return };
    let Some([url]) = pg_urls(["FEWIMU_PG_URL"]) else {
        return;
    };
    let mut human = files_under(&dir, "hdm05_asf_amc");
    human.extend(files_under(&dir, "cmu_asf_amc/02"));
    let dogs = files_under(&dir, "mann_dog_mocap_bvh");
    let mut pg = PgEngine::connect(&url).expect("connect");
    let schema = format!("imp_{}", std::process::id());
    pg.execute_batch(&format!("DROP SCHEMA IF EXISTS {schema} CASCADE; CREATE SCHEMA {schema}; SET search_path = {schema}, public")).unwrap();
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        apply_schema(&mut pg, Indexes::With).expect("schema on PG");
        let mut lite = fresh();
        let options = ImportOptions {
            timestamp: "2026-12-14T00:00:00Z".into(),
            ..ImportOptions::default()
        };
        let quad = ImportOptions {
            subjects: Subjects::Quadruped,
            ..options.clone()
        };
        for (db, name) in [
            (&mut pg as &mut dyn Engine, "pg"),
            (&mut lite as &mut dyn Engine, "sqlite"),
        ] {
            let a = import_files(db, &human, &options, &mut |_, _, _| true);
            assert!(a.errors.is_empty(), "{name}: {:?}", a.errors);
            let b = import_files(db, &dogs, &quad, &mut |_, _, _| true);
            assert!(b.errors.is_empty(), "{name}: {:?}", b.errors);
        }
        for t in TABLES {
            let sql = format!("SELECT count(*) FROM {t}");
            let p: i64 = pg.query(&sql, &[]).unwrap().get(0, 0).unwrap();
            assert_eq!(p, count(&mut lite, &sql), "{t}");
        }
        for q in saved_queries().unwrap() {
            let p =
                run_saved(&mut pg, q.name, &[]).unwrap_or_else(|e| panic!("{} on PG: {e}", q.name));
            let l = run_saved(&mut lite, q.name, &[]).unwrap();
            assert_eq!(p.len(), l.len(), "{}", q.name);
        }
        // The dissertation's queries as printed (literal values, comma joins) run on both.
        for q in fewimu_motiondb::dissertation_queries() {
            let p = pg
                .query(q.sql, &[])
                .unwrap_or_else(|e| panic!("{} on PG: {e}", q.id));
            let l = lite.query(q.sql, &[]).unwrap();
            assert_eq!((p.len(), p.columns), (l.len(), l.columns), "{}", q.id);
        }
        let again = import_files(&mut pg, &human, &options, &mut |_, _, _| true);
        assert_eq!(again.imported(), 0);
        assert_eq!(again.total_rows(), 0);
        let blob = load_frames(&mut pg, "amc_file", 1).unwrap();
        let rows = frames_from_rows(&mut pg, "amc_file", 1, Some(&blob.channels)).unwrap();
        assert_eq!(blob.data.len(), rows.data.len());
    }));
    let _ = pg.execute_batch(&format!("DROP SCHEMA IF EXISTS {schema} CASCADE"));
    if let Err(e) = result {
        std::panic::resume_unwind(e);
    }
}

/// The quadruped TRC query on a TRC made here from a real dog take: the BVH's joint
/// positions written as markers (the shared data has no quadruped TRC).
#[test]
fn quadruped_trc_query_on_markers_from_a_dog_take() {
    use fewimu_formats::markers::MarkerData;
    use fewimu_formats::{bvh, trc};
    let Some(dir) = data_dir() else { return };
    let take = "D1_007_KAN01_001";
    let bytes = fewimu_testdata::read(&dir, &format!("mann_dog_mocap_bvh/{take}.bvh"));
    let b = bvh::read(&bytes).unwrap();
    let positions = b.motion.joint_positions();
    let labels: Vec<String> = b
        .motion
        .skeleton
        .joints()
        .iter()
        .map(|j| j.name.clone())
        .collect();
    let frames = b.motion.frames();
    let markers = MarkerData {
        labels: labels.clone(),
        rate_hz: b.motion.rate_hz,
        first_frame: 1,
        units: "m".into(),
        positions: positions.clone(),
        residuals: vec![0.0; frames * labels.len()],
    };
    let trc_bytes = trc::write_trc(&markers, &format!("{take}.trc")).unwrap();
    let files = vec![
        SourceFile::new(format!("dogs/{take}.bvh"), bytes),
        SourceFile::new(format!("dogs/{take}.trc"), trc_bytes),
        SourceFile::new(
            "dogs/dog_clips_info.txt",
            fewimu_testdata::read(&dir, "mann_dog_mocap_bvh/dog_clips_info.txt"),
        ),
    ];
    let mut db = fresh();
    let s = import(&mut db, &files, Subjects::Quadruped);
    assert!(s.errors.is_empty(), "{:?}", s.errors);
    assert_eq!(
        count(&mut db, "SELECT count(*) FROM motion"),
        1,
        "the TRC joins the BVH's take"
    );
    let marker = "RightShoulder";
    let j = labels.iter().position(|l| l == marker).expect("joint");
    let rows = run_saved(
        &mut db,
        "trc_data_of_gait",
        &[
            ("gait".into(), "walk".into()),
            ("animal".into(), "D1".into()),
            ("marker".into(), marker.into()),
        ],
    )
    .unwrap();
    assert_eq!(rows.len(), frames);
    // The dissertation's query 5 (§2.2.3.2) as printed, on this take's names: the same rows.
    let printed = fewimu_motiondb::dissertation_queries()
        .into_iter()
        .find(|q| q.id == "quadruped-5")
        .unwrap()
        .sql
        .replace("'trot'", "'walk'")
        .replace("'Gaia'", "'D1'")
        .replace("'ShoulderR'", &format!("'{marker}'"));
    let td = db.query(&printed, &[]).unwrap();
    assert_eq!(td.len(), frames);
    assert!(
        td.columns.starts_with(&[
            "trc_file_id".into(),
            "frame".into(),
            "marker_id".into(),
            "x".into()
        ]),
        "{:?}",
        td.columns
    );
    let n = labels.len();
    for f in [0, frames / 2, frames - 1] {
        let x: f64 = rows.get(f, 2).unwrap();
        assert!(
            (x as f32 - positions[3 * (f * n + j)]).abs() < 1e-5,
            "frame {f}"
        );
    }
    let none = run_saved(
        &mut db,
        "trc_data_of_gait",
        &[
            ("gait".into(), "run".into()),
            ("animal".into(), "D1".into()),
            ("marker".into(), marker.into()),
        ],
    )
    .unwrap();
    assert_eq!(none.len(), 0);
}

/// A Voisard recording with its `participants.csv`: the subject's row fills `actors`; a
/// bad cell of that row is read as unknown with a warning naming file, line and cause,
/// and the file still imports. Gender is read by the one rule of
/// `datasets::voisard::participants` (`female` is F, where the importer's old copy
/// stored NULL for anything but `F`/`M`).
#[test]
fn voisard_participants_fill_actors_and_a_bad_row_warns() {
    let Some(dir) = data_dir() else { return };
    let rec =
        std::fs::read(dir.join("voisard2023_ipol_gait_imu/GaitData/1-1_lb.txt")).expect("read");
    let actor = |table: &str| {
        let mut db = fresh();
        let files = [
            SourceFile::new("voisard/GaitData/1-1_lb.txt", rec.clone()),
            SourceFile::companion("voisard/participants.csv", table.as_bytes().to_vec()),
        ];
        let s = import(&mut db, &files, Subjects::Human);
        assert!(s.errors.is_empty(), "{:?}", s.errors);
        assert_eq!(s.imported(), 1);
        let rows = db
            .query(
                "SELECT gender, height_cm, age_years FROM actors WHERE name = 'voisard-1'",
                &[],
            )
            .expect("actor");
        let row: (Option<String>, Option<f64>, Option<i64>) = (
            rows.get(0, 0).expect("gender"),
            rows.get(0, 1).expect("height"),
            rows.get(0, 2).expect("age"),
        );
        (
            row,
            s.reports[0].warnings.clone(),
            s.to_json(0.0)["warnings"].clone(),
        )
    };
    let header = "subject,age_years,gender,height_cm,weight_kg\n";
    let (good, warnings, _) = actor(&format!("{header}2,60,M,167.0,\n1,49,F,175.0,75.0\n"));
    assert_eq!(good, (Some("F".into()), Some(175.0), Some(49)));
    assert!(warnings.is_empty(), "{warnings:?}");
    let (spelled, _, _) = actor(&format!("{header}1,49,female,175.0,75.0\n"));
    assert_eq!(spelled.0.as_deref(), Some("F"));
    // Subject 2's bad row is not this file's business; subject 1's bad height is.
    let (bad, warnings, json) = actor(&format!("{header}2,60,X,167.0,\n1,49,F,tall,75.0\n"));
    assert_eq!(bad, (Some("F".into()), None, Some(49)));
    assert_eq!(
        warnings,
        ["voisard/participants.csv line 3: height_cm \"tall\" is not a number; read as unknown"]
    );
    assert_eq!(json[0]["path"], "voisard/GaitData/1-1_lb.txt");
    let (_, warnings, _) = actor("who,age\n1,49\n");
    assert_eq!(
        warnings,
        ["voisard/participants.csv: no `subject` column; no demographics from it"]
    );
}

/// A sample of SisFall (the benchmark imports all of it): every file becomes a motion of
/// its subject, at 200 Hz, annotated with its activity under the keyword hierarchy (D01
/// "walking slowly" under walk under locomotion); the subjects' rows of
/// `participants.csv` fill `actors`, read independently here.
#[test]
fn sisfall_imports_with_activities_as_keywords_and_demographics_as_actors() {
    let Some(dir) = fewimu_testdata::unpacked("sisfall_gait", "sisfall_gait") else {
        return;
    };
    let table = std::fs::read_to_string(dir.join("participants.csv")).expect("participants");
    let mut files = vec![SourceFile::companion(
        "sisfall/participants.csv",
        table.clone().into_bytes(),
    )];
    let picks = [
        "SA01/D01_SA01_R01.txt",
        "SA01/D03_SA01_R01.txt",
        "SE06/D05_SE06_R02.txt",
        "SA02/D02_SA02_R01.txt",
    ];
    for rel in picks {
        files.push(SourceFile::new(
            format!("sisfall/{rel}"),
            fewimu_testdata::read(&dir, rel),
        ));
    }
    let mut db = fresh();
    let s = import(&mut db, &files, Subjects::Human);
    assert!(s.errors.is_empty(), "{:?}", s.errors);
    assert_eq!(s.imported(), picks.len());
    for rel in picks {
        let stem = rel.rsplit('/').next().unwrap().trim_end_matches(".txt");
        let subject = &stem[4..8];
        let lines = std::fs::read_to_string(dir.join(rel))
            .unwrap()
            .lines()
            .filter(|l| !l.trim().is_empty())
            .count();
        let rows = db
            .query(
                "SELECT m.source, a.name, a.gender, a.height_cm, a.age_years, f.frame_rate, f.frame_count \
                 FROM motion m JOIN actors_motion am ON am.motion_id = m.id JOIN actors a ON a.id = am.actors_id \
                 JOIN imu_file f ON f.motion_id = m.id WHERE m.name = ?1",
                &[stem.into()],
            )
            .expect("motion");
        let got: (String, String, String, f64, i64, f64, i64) = (
            rows.get(0, 0).unwrap(),
            rows.get(0, 1).unwrap(),
            rows.get(0, 2).unwrap(),
            rows.get(0, 3).unwrap(),
            rows.get(0, 4).unwrap(),
            rows.get(0, 5).unwrap(),
            rows.get(0, 6).unwrap(),
        );
        // participants.csv by hand: subject,age_years,gender,height_cm,weight_kg.
        let row: Vec<&str> = table
            .lines()
            .find(|l| l.starts_with(subject))
            .unwrap()
            .split(',')
            .collect();
        assert_eq!(
            got,
            (
                "SisFall".into(),
                subject.into(),
                row[2].into(),
                row[3].parse().unwrap(),
                row[1].parse().unwrap(),
                200.0,
                lines as i64
            ),
            "{rel}"
        );
        assert_eq!(count(&mut db, &format!("SELECT count(*) FROM imu_data d JOIN imu_file f ON f.id = d.imu_file_id JOIN motion m ON m.id = f.motion_id WHERE m.name = '{stem}'")), lines as i64);
    }
    let mut chain = |motion: &str| -> String {
        let rows = db
            .query(
                "WITH RECURSIVE up(id, keyword, parent_id, depth) AS ( \
                   SELECT k.id, k.keyword, k.parent_id, 0 FROM annotations an JOIN motion m ON m.id = an.motion_id \
                   JOIN keywords k ON k.id = an.keyword_id WHERE m.name = ?1 \
                   UNION ALL SELECT k.id, k.keyword, k.parent_id, up.depth + 1 FROM keywords k JOIN up ON k.id = up.parent_id) \
                 SELECT group_concat(keyword, ' > ') FROM (SELECT keyword FROM up ORDER BY depth DESC)",
                &[motion.into()],
            )
            .unwrap();
        rows.get(0, 0).unwrap()
    };
    assert_eq!(chain("D01_SA01_R01"), "locomotion > walk > walking slowly");
    assert_eq!(
        chain("D03_SA01_R01"),
        "locomotion > run > jog > jogging slowly"
    );
    assert_eq!(
        chain("D05_SE06_R02"),
        "locomotion > walk > stairs > walking upstairs and downstairs slowly"
    );
    // "All walking" is one query: the walks and the stairs, not the jog.
    let walks = count(
        &mut db,
        "WITH RECURSIVE under(id) AS (SELECT id FROM keywords WHERE keyword = 'walk' \
         UNION ALL SELECT k.id FROM keywords k JOIN under u ON k.parent_id = u.id) \
         SELECT count(DISTINCT an.motion_id) FROM annotations an JOIN under u ON u.id = an.keyword_id",
    );
    assert_eq!(walks, 3);
}

/// A sample of Bandai Namco dataset-2 (the benchmark imports all 2,501 takes): each BVH
/// becomes a motion of the collection with its frames (the header's count, read here
/// by hand), its content and its style as keyword annotations from the JSON sidecar; a
/// sidecar that disagrees with the name, or is missing, is a warning naming the file.
#[test]
fn bandai_namco_takes_import_with_content_and_style_keywords() {
    let Some(dir) = fewimu_testdata::unpacked("bandai_namco_bvh", "dataset-2") else {
        return;
    };
    let mut files = Vec::new();
    for n in ["content_label.txt", "style_label.txt"] {
        files.push(SourceFile::companion(
            format!("bn/{n}"),
            fewimu_testdata::read(&dir, n),
        ));
    }
    let takes = [
        "dataset-2_walk_elderly_001",
        "dataset-2_walk_normal_001",
        "dataset-2_run_elderly_002",
        "dataset-2_wave-left-hand_feminine_003",
    ];
    for t in takes {
        files.push(SourceFile::new(
            format!("bn/{t}.bvh"),
            fewimu_testdata::read(&dir, &format!("{t}.bvh")),
        ));
        files.push(SourceFile::companion(
            format!("bn/{t}.json"),
            fewimu_testdata::read(&dir, &format!("{t}.json")),
        ));
    }
    // A take whose sidecar says another style, and one without a sidecar.
    let odd = "dataset-2_walk_active_001";
    files.push(SourceFile::new(
        format!("bn/{odd}.bvh"),
        fewimu_testdata::read(&dir, &format!("{odd}.bvh")),
    ));
    files.push(SourceFile::companion(
        format!("bn/{odd}.json"),
        fewimu_testdata::read(&dir, "dataset-2_walk_masculine_001.json"),
    ));
    let lone = "dataset-2_run_normal_001";
    files.push(SourceFile::new(
        format!("bn/{lone}.bvh"),
        fewimu_testdata::read(&dir, &format!("{lone}.bvh")),
    ));
    let mut db = fresh();
    let s = import(&mut db, &files, Subjects::Human);
    assert!(s.errors.is_empty(), "{:?}", s.errors);
    assert_eq!(s.imported(), takes.len() + 2);
    for t in takes.iter().chain([&odd, &lone]) {
        let text = String::from_utf8(fewimu_testdata::read(&dir, &format!("{t}.bvh"))).unwrap();
        let frames: i64 = text
            .lines()
            .find_map(|l| l.trim().strip_prefix("Frames:"))
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        assert_eq!(
            count(&mut db, &format!("SELECT f.frame_count FROM bvh_file f JOIN motion m ON m.id = f.motion_id WHERE m.name = '{t}' AND m.source = 'Bandai Namco'")),
            frames,
            "{t}"
        );
    }
    let warnings: Vec<String> = s.reports.iter().flat_map(|r| r.warnings.clone()).collect();
    assert!(
        warnings.iter().any(|w| w.starts_with(&format!(
            "bn/{odd}.bvh: its sidecar says walk/masculine, its name walk/active"
        ))),
        "{warnings:?}"
    );
    assert!(
        warnings
            .iter()
            .any(|w| w.starts_with(&format!("bn/{lone}.bvh: no {lone}.json beside it"))),
        "{warnings:?}"
    );
    // "Every elderly-style walk" is one query over two hierarchies.
    let elderly_walks = count(
        &mut db,
        "SELECT count(*) FROM motion m WHERE EXISTS (SELECT 1 FROM annotations a JOIN keywords k ON k.id = a.keyword_id \
         WHERE a.motion_id = m.id AND k.keyword = 'elderly') AND EXISTS (SELECT 1 FROM annotations a \
         JOIN keywords k ON k.id = a.keyword_id WHERE a.motion_id = m.id AND k.keyword = 'walk')",
    );
    assert_eq!(elderly_walks, 1);
    assert_eq!(count(&mut db, "SELECT count(*) FROM keywords k JOIN keywords p ON p.id = k.parent_id WHERE k.keyword = 'wave left hand' AND p.keyword = 'wave'"), 1);
    assert_eq!(count(&mut db, "SELECT count(*) FROM keywords k JOIN keywords p ON p.id = k.parent_id WHERE k.keyword = 'masculine' AND p.keyword = 'style'"), 1);
}

/// PostgreSQL beyond one machine: the same import into SQLite, into PostgreSQL with the
/// data tables hash-partitioned by file id (4 partitions), and into PostgreSQL whose
/// partitions 2 and 3 live on a second server (postgres_fdw foreign partitions) gives the
/// same rows and the same saved-query answers; the rows are where the partitions say.
/// Needs `FEWIMU_PG_URL` and `FEWIMU_PG_URL2` (`scripts/test.sh` starts both servers).
#[cfg(feature = "postgres")]
#[test]
fn partitioned_and_sharded_postgres_answer_as_sqlite() {
    use fewimu_motiondb::partition::{
        attach_remote_partitions, partition_by_file, RemoteServer, PARTITIONED,
    };
    use fewimu_motiondb::{saved_queries, PgEngine};
    let Some(dir) = data_dir() else { return };
    let Some(urls) = pg_urls(["FEWIMU_PG_URL", "FEWIMU_PG_URL2"]) else {
        return;
    };
    let mut files = files_under(&dir, "hdm05_asf_amc");
    files.extend(files_under(&dir, "cmu_asf_amc/02"));
    files.extend(
        files_under(&dir, "voisard2023_ipol_gait_imu/GaitData")
            .into_iter()
            .filter(|f| f.path.contains("/1-")),
    );
    files.extend(files_under(&dir, "mobgap_tvs_lab_example"));
    let options = ImportOptions {
        timestamp: "2026-12-14T00:00:00Z".into(),
        ..ImportOptions::default()
    };
    let id = std::process::id();
    let (parted, sharded) = (format!("part_{id}"), format!("shard_{id}"));
    let mut one = PgEngine::connect(&urls[0]).expect("connect");
    let mut two = PgEngine::connect(&urls[1]).expect("connect 2");
    let cleanup = |one: &mut PgEngine, two: &mut PgEngine| {
        let _ = one.execute_batch(&format!("DROP SCHEMA IF EXISTS {parted} CASCADE; DROP SCHEMA IF EXISTS {sharded} CASCADE; DROP SERVER IF EXISTS shard2_{id} CASCADE"));
        let _ = two.execute_batch(&format!("DROP SCHEMA IF EXISTS {sharded}_there CASCADE"));
    };
    cleanup(&mut one, &mut two);
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut lite = fresh();
        assert!(import(&mut lite, &files, Subjects::Human).errors.is_empty());
        // The second server as the first one reaches it.
        let u2 = urls[1].trim().trim_start_matches("postgres://");
        let (user, rest) = u2.split_once('@').unwrap();
        let (hostport, dbname) = rest.split_once('/').unwrap();
        let (host, port) = hostport.split_once(':').unwrap();
        let remote = RemoteServer {
            name: format!("shard2_{id}"),
            host: host.into(),
            port: port.parse().unwrap(),
            dbname: dbname.into(),
            user: user.into(),
            schema: format!("{sharded}_there"),
        };
        for (schema, shard) in [(&parted, false), (&sharded, true)] {
            one.execute_batch(&format!(
                "CREATE SCHEMA {schema}; SET search_path = {schema}, public"
            ))
            .unwrap();
            apply_schema(&mut one, Indexes::With).expect("schema");
            partition_by_file(&mut one, 4).expect("partition");
            if shard {
                attach_remote_partitions(&mut one, &mut two, &remote, &[2, 3])
                    .expect("remote partitions");
            }
            let s = import_files(&mut one, &files, &options, &mut |_, _, _| true);
            assert!(s.errors.is_empty(), "{schema}: {:?}", s.errors);
            for t in TABLES {
                let sql = format!("SELECT count(*) FROM {t}");
                let p: i64 = one.query(&sql, &[]).unwrap().get(0, 0).unwrap();
                assert_eq!(p, count(&mut lite, &sql), "{schema}: {t}");
            }
            for q in saved_queries().unwrap() {
                let p = run_saved(&mut one, q.name, &[])
                    .unwrap_or_else(|e| panic!("{} on {schema}: {e}", q.name));
                let l = run_saved(&mut lite, q.name, &[]).unwrap();
                assert_eq!(p.len(), l.len(), "{schema}: {}", q.name);
            }
            // The same numbers, not only counts.
            for sql in [
                "SELECT sum(rx), sum(tz) FROM amc_data",
                "SELECT sum(sens_acc_x) FROM xsens_data",
                "SELECT sum(acc_z_mps2) FROM imu_data",
            ] {
                let p: f64 = one.query(sql, &[]).unwrap().get(0, 0).unwrap();
                let l: f64 = lite.query(sql, &[]).unwrap().get(0, 0).unwrap();
                assert!(
                    (p - l).abs() <= 1e-9 * l.abs().max(1.0),
                    "{schema}: {sql}: {p} vs {l}"
                );
            }
            // Every data table is partitioned, each file's rows in one partition; with the
            // shard, partitions 2 and 3 hold their rows on the second server.
            for t in PARTITIONED {
                let parts: i64 = one.query(&format!("SELECT count(*) FROM pg_inherits WHERE inhparent = CAST('{t}' AS regclass)"), &[]).unwrap().get(0, 0).unwrap();
                assert_eq!(parts, 4, "{schema}: {t}");
                let key = t.replace("_data", "_file_id");
                let split: i64 = one.query(&format!("SELECT count(*) FROM (SELECT {key} FROM {t} GROUP BY {key} HAVING count(DISTINCT tableoid) > 1) x"), &[]).unwrap().get(0, 0).unwrap();
                assert_eq!(split, 0, "{schema}: {t}: a file split over partitions");
            }
            if shard {
                let there: i64 = two.query(&format!("SELECT (SELECT count(*) FROM {0}.amc_data_p2) + (SELECT count(*) FROM {0}.amc_data_p3)", remote.schema), &[]).unwrap().get(0, 0).unwrap();
                // What the local partitions do not hold is on the second server.
                let here: i64 = one.query("SELECT (SELECT count(*) FROM amc_data) - (SELECT count(*) FROM amc_data_p0) - (SELECT count(*) FROM amc_data_p1)", &[]).unwrap().get(0, 0).unwrap();
                assert!(there > 0, "the second server holds amc_data rows");
                assert_eq!(there, here);
            }
        }
    }));
    cleanup(&mut one, &mut two);
    if let Err(e) = result {
        std::panic::resume_unwind(e);
    }
}
