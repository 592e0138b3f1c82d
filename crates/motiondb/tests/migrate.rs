//! Images of schema version 1 (before the dissertation's attribute names) are migrated
//! when opened: `tests/fixtures/schema_v1.sqlite` is the demo image the last version-1
//! commit wrote (cut to two motions, plus a version-1 row in every table the demo leaves
//! empty; `fixtures/make_v1_image.py` makes it).
#![cfg(feature = "native")]
#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;

use fewimu_motiondb::migrate::{migrate, needs_migration, RENAMED_COLUMNS};
use fewimu_motiondb::{
    apply_schema, dissertation_queries, load_frames, run_saved, saved_queries, Engine, Indexes,
    SqliteEngine, Value,
};

fn v1_image() -> (tempfile_path::TempCopy, SqliteEngine) {
    let src =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/schema_v1.sqlite");
    let copy = tempfile_path::TempCopy::of(&src);
    let conn = rusqlite::Connection::open(&copy.path).expect("opens the copy");
    (copy, SqliteEngine::from_connection(conn).expect("engine"))
}

/// A copy of a file under the target directory, removed on drop.
mod tempfile_path {
    pub struct TempCopy {
        pub path: std::path::PathBuf,
    }
    impl TempCopy {
        pub fn of(src: &std::path::Path) -> TempCopy {
            let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
            let path = dir.join(format!(
                "migrate-{}-{:?}.sqlite",
                std::process::id(),
                std::thread::current().id()
            ));
            std::fs::copy(src, &path).expect("copies the fixture");
            TempCopy { path }
        }
    }
    impl Drop for TempCopy {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

fn fresh() -> SqliteEngine {
    let mut db = SqliteEngine::open_in_memory().expect("opens");
    apply_schema(&mut db, Indexes::With).expect("schema");
    db
}

/// Table → its column names in order.
fn layout(db: &mut SqliteEngine) -> BTreeMap<String, Vec<String>> {
    let tables = db
        .query(
            "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%' ORDER BY name",
            &[],
        )
        .unwrap()
        .column::<String>(0)
        .unwrap();
    tables
        .into_iter()
        .map(|t| {
            let cols = db
                .query(
                    "SELECT name FROM pragma_table_info(?1)",
                    &[t.as_str().into()],
                )
                .unwrap()
                .column::<String>(0)
                .unwrap();
            (t, cols)
        })
        .collect()
}

/// Index name → the SQL that created it, with the table's columns as they are now.
fn indexes(db: &mut SqliteEngine) -> BTreeMap<String, String> {
    let rows = db
        .query(
            "SELECT name, tbl_name FROM sqlite_master WHERE type = 'index' AND sql IS NOT NULL ORDER BY name",
            &[],
        )
        .unwrap();
    (0..rows.len())
        .map(|r| {
            let name: String = rows.get(r, 0).unwrap();
            let table: String = rows.get(r, 1).unwrap();
            let cols = db
                .query(
                    "SELECT name FROM pragma_index_info(?1)",
                    &[name.as_str().into()],
                )
                .unwrap()
                .column::<String>(0)
                .unwrap();
            (name, format!("{table} ({})", cols.join(", ")))
        })
        .collect()
}

fn one<T: fewimu_motiondb::FromValue>(db: &mut SqliteEngine, sql: &str) -> T {
    db.query(sql, &[]).expect(sql).get(0, 0).expect(sql)
}

#[test]
fn the_fixture_is_a_version_1_image() {
    let (_copy, mut db) = v1_image();
    assert!(needs_migration(&mut db).unwrap());
    let cols = layout(&mut db);
    for (table, old, _) in RENAMED_COLUMNS {
        assert!(
            cols[*table].iter().any(|c| c == old),
            "the fixture's {table} has no version-1 column {old}"
        );
    }
    assert!(
        !needs_migration(&mut fresh()).unwrap(),
        "a fresh database is current"
    );
}

#[test]
fn a_version_1_image_gets_the_current_layout_and_keeps_its_rows() {
    let (_copy, mut db) = v1_image();
    let counts_before: Vec<i64> = layout(&mut db)
        .keys()
        .map(|t| one(&mut db, &format!("SELECT count(*) FROM {t}")))
        .collect();
    let done = apply_schema(&mut db, Indexes::With).expect("migrates and applies");
    assert_eq!(
        done.renamed.len(),
        RENAMED_COLUMNS.len(),
        "{:?}",
        done.renamed
    );
    assert!(
        done.summary().contains("columns renamed"),
        "{}",
        done.summary()
    );
    // Every table has exactly the columns of a database made today, in the same order,
    // and every index the schema makes, on the renamed columns.
    let mut now = fresh();
    assert_eq!(layout(&mut db), layout(&mut now));
    assert_eq!(indexes(&mut db), indexes(&mut now));
    let counts_after: Vec<i64> = layout(&mut db)
        .keys()
        .map(|t| one(&mut db, &format!("SELECT count(*) FROM {t}")))
        .collect();
    assert_eq!(counts_before, counts_after, "no row is lost or added");
    // Nothing left to do the second time.
    assert!(apply_schema(&mut db, Indexes::With).unwrap().is_empty());
    assert!(migrate(&mut db).unwrap().is_empty());
    let fk: i64 = db
        .query("SELECT count(*) FROM pragma_foreign_key_check", &[])
        .unwrap()
        .get(0, 0)
        .unwrap();
    assert_eq!(fk, 0, "every foreign key still holds");
}

#[test]
fn values_move_with_their_columns() {
    let (_copy, mut db) = v1_image();
    let done = apply_schema(&mut db, Indexes::With).unwrap();
    // The hand-written version-1 rows, read under the dissertation's names.
    let xsens = db
        .query(
            "SELECT sens_ornt_w, sens_acc_z, sens_gyr_y, sens_mag_z FROM xsens_data WHERE xsens_file_id = 900",
            &[],
        )
        .unwrap();
    let got: Vec<f64> = (0..4).map(|c| xsens.get(0, c).unwrap()).collect();
    assert_eq!(got, [1.0, 9.81, 0.02, -0.8]);
    let x: f64 = one(&mut db, "SELECT d.x FROM c3d_data d JOIN markers mk ON mk.id = d.marker_id WHERE d.c3d_file_id = 900 AND d.frame = 1 AND mk.label = 'RFHD'");
    assert_eq!(x, 0.31);
    let gaia: String = one(
        &mut db,
        "SELECT t.name FROM animal a JOIN animal_type t ON t.id = a.type_id WHERE a.name = 'Gaia'",
    );
    assert_eq!(gaia, "dog");
    let cam: i64 = one(&mut db, "SELECT c_id FROM motion_camera WHERE m_id = 901");
    assert_eq!(cam, 900);
    // Sync frames become seconds (frame / rate); the camera's, which has no rate, stays.
    let c3d: f64 = one(&mut db, "SELECT sync_frame FROM c3d_file WHERE id = 900");
    assert!((c3d - 12.0 / 120.0).abs() < 1e-12, "{c3d}");
    let amc: f64 = one(&mut db, "SELECT sync_frame FROM amc_file WHERE id = 900");
    assert!((amc - 24.0 / 120.0).abs() < 1e-12, "{amc}");
    let bvh: f64 = one(&mut db, "SELECT sync_frame FROM bvh_file WHERE id = 900");
    assert!((bvh - 0.1).abs() < 1e-12, "{bvh}");
    let camera: i64 = one(
        &mut db,
        "SELECT sync_frame FROM motion_camera WHERE m_id = 901",
    );
    assert_eq!(camera, 3);
    assert!(done.sync_rows >= 3, "{done:?}");
    // The frame blobs name their channels by the new columns.
    assert_eq!(done.blobs, 2, "{done:?}");
    let c3d = load_frames(&mut db, "c3d_file", 900).unwrap();
    assert_eq!(c3d.channels[..3], ["LFHD.x", "LFHD.y", "LFHD.z"]);
    let trc = load_frames(&mut db, "trc_file", 900).unwrap();
    assert_eq!(trc.channels, ["LFHD.x", "LFHD.y", "LFHD.z"]);
    // The player's view of the migrated take: the sync frame as a frame number again.
    let info = fewimu_motiondb::motion_detail(&mut db, 900).unwrap();
    assert_eq!(info.markers.expect("the c3d take").sync_frame, 12);
}

#[test]
fn every_saved_and_dissertation_query_runs_on_the_migrated_image() {
    let (_copy, mut db) = v1_image();
    apply_schema(&mut db, Indexes::With).unwrap();
    for q in saved_queries().unwrap() {
        run_saved(&mut db, q.name, &[]).unwrap_or_else(|e| panic!("{}: {e}", q.name));
    }
    let all = dissertation_queries();
    let ids: Vec<&str> = all.iter().map(|q| q.id).collect();
    assert_eq!(
        ids.iter().filter(|i| !i.starts_with("extra-")).count(),
        11,
        "the dissertation prints 11 queries: {ids:?}"
    );
    for q in &all {
        assert!(q.sql.ends_with(';') && !q.title.is_empty(), "{q:?}");
        db.query(q.sql, &[])
            .unwrap_or_else(|e| panic!("{} ({}): {e}", q.id, q.title));
    }
    // The hand-written rows answer the queries they match, as printed.
    let by_id = |id: &str| all.iter().find(|q| q.id == id).unwrap().sql;
    let actors = db.query(by_id("human-1"), &[]).unwrap();
    assert!(!actors.is_empty() && actors.columns.contains(&"height_cm".to_owned()));
    let animals = db.query(by_id("quadruped-1"), &[]).unwrap();
    assert_eq!(animals.len(), 1);
    assert!(
        animals.columns.contains(&"type_id".to_owned()),
        "{:?}",
        animals.columns
    );
    let xsens = db
        .query(&by_id("extra-1").replace("= 1", "= 900"), &[])
        .unwrap();
    assert_eq!(xsens.len(), 1);
    assert_eq!(xsens.rows[0][2], Value::Real(1.0));
}

#[test]
fn the_sync_query_multiplies_seconds_by_the_rate() {
    // human-5 on a fresh database: a C3D file at 100 Hz synchronised at 0.05 s keeps its
    // frames from 5 on.
    let mut db = fresh();
    db.execute_batch(
        "INSERT INTO motion (id, name, file_type) VALUES (1, 't', 'c3d');
         INSERT INTO markers (id, label) VALUES (1, 'LFHD');
         INSERT INTO c3d_file (id, motion_id, path, frame_count, frame_rate, sync_frame)
           VALUES (1, 1, 't.c3d', 10, 100, 0.05);",
    )
    .unwrap();
    for f in 0..10 {
        db.execute(
            "INSERT INTO c3d_data (c3d_file_id, frame, marker_id, x, y, z) VALUES (1, ?1, 1, 0, 0, 0)",
            &[Value::Integer(f)],
        )
        .unwrap();
    }
    let q = dissertation_queries()
        .into_iter()
        .find(|q| q.id == "human-5")
        .unwrap();
    let rows = db.query(q.sql, &[]).unwrap();
    let frames: Vec<i64> = (0..rows.len()).map(|r| rows.get(r, 1).unwrap()).collect();
    assert_eq!(frames, (5..10).collect::<Vec<_>>());
}

#[test]
fn a_database_that_is_not_fewimus_is_left_alone() {
    let mut db = SqliteEngine::open_in_memory().unwrap();
    db.execute_batch("CREATE TABLE markers (id INTEGER PRIMARY KEY, name TEXT); CREATE TABLE amc_data (file_id INTEGER);")
        .unwrap();
    assert!(!needs_migration(&mut db).unwrap());
    assert!(migrate(&mut db).unwrap().is_empty());
    let cols = layout(&mut db);
    assert_eq!(cols["markers"], ["id", "name"]);
}
