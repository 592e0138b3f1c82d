//! Stored knowledge bases (`schema/013_knowledge_base.sql`): put, list, read, replace and
//! delete, with a blob of a few hundred KB compared byte for byte, on SQLite and (with
//! `FEWIMU_PG_URL`) PostgreSQL; and the skeletal takes of a query on a database of real
//! HDM05 ASF/AMC files (plus a CMU BVH and a C3D-only take), checked against the files.

use std::collections::hash_map::RandomState;
use std::hash::{BuildHasher, Hasher};

use fewimu_motiondb::import::{import_files, ImportOptions, SourceFile};
use fewimu_motiondb::{
    apply_schema, delete_knowledge_base, knowledge_base_bytes, knowledge_base_takes,
    knowledge_bases, put_knowledge_base, skeletal_takes_of_query, Engine, Error, Indexes,
    KnowledgeBaseRecord, KnowledgeBaseTake, PgEngine, SqliteEngine,
};
use fewimu_testdata::data_dir;

fn fresh() -> SqliteEngine {
    let mut db = SqliteEngine::open_in_memory().expect("db");
    apply_schema(&mut db, Indexes::With).expect("schema");
    db
}

fn count<E: Engine + ?Sized>(db: &mut E, sql: &str) -> i64 {
    db.query(sql, &[]).expect(sql).get(0, 0).expect(sql)
}

/// `n` bytes that are not a pattern a store could get right by accident: xorshift
/// output, a run of zeros, every byte value, and 0xff runs.
fn noisy_bytes(n: usize, seed: u64) -> Vec<u8> {
    let mut s = seed | 1;
    let mut out: Vec<u8> = (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 24) as u8
        })
        .collect();
    out[1000..5000].fill(0);
    for (i, b) in out[6000..6256].iter_mut().enumerate() {
        *b = i as u8;
    }
    out[n - 300..].fill(0xff);
    out
}

/// Two motions with an AMC take each, and a third with a BVH take; no skeleton rows
/// (the knowledge-base tables only point at the takes).
fn minimal_takes<E: Engine + ?Sized>(db: &mut E) {
    db.execute_batch(
        "INSERT INTO motion (id, name, file_type) VALUES (1, 'walk', 'amc'), (2, 'run', 'amc'), (3, 'dog', 'bvh');
         INSERT INTO amc_file (id, motion_id, path, frame_count, frame_rate) VALUES (1, 1, 'walk.amc', 500, 120), (2, 2, 'run.amc', 300, 120);
         INSERT INTO bvh_file (id, motion_id, path, frame_count, frame_rate) VALUES (1, 3, 'dog.bvh', 200, 60);",
    )
    .expect("takes");
}

fn take(motion_id: i64, file_table: &str, file_id: i64, frames: i64) -> KnowledgeBaseTake {
    KnowledgeBaseTake {
        motion_id,
        file_table: file_table.to_owned(),
        file_id,
        frames,
    }
}

fn record(name: &str, bytes: Vec<u8>, takes: Vec<KnowledgeBaseTake>) -> KnowledgeBaseRecord {
    KnowledgeBaseRecord {
        name: name.to_owned(),
        query: Some("SELECT id FROM motion WHERE file_type = 'amc'".to_owned()),
        params_json: r#"{"window":16,"features":["lhand","rhand"],"mirror":true}"#.to_owned(),
        rate_hz: 60.0,
        frame_count: 800,
        clip_count: takes.len() as i64,
        mirrored: true,
        format_version: 3,
        created: "2026-12-14T10:00:00Z".to_owned(),
        build_ms: Some(1234.5),
        takes,
        bytes,
    }
}

/// The whole put/list/get/replace/delete cycle, for any engine with the schema applied.
fn round_trip<E: Engine + ?Sized>(db: &mut E) {
    minimal_takes(db);
    assert!(knowledge_bases(db).expect("list").is_empty());
    let err = knowledge_base_bytes(db, "walks").expect_err("nothing stored");
    assert_eq!(
        err.to_string(),
        "no knowledge base named `walks` (the database has none)"
    );

    let big = noisy_bytes(384 * 1024 + 7, 0x9e37_79b9_7f4a_7c15);
    let a = record(
        "walks",
        big.clone(),
        vec![take(2, "amc_file", 2, 300), take(1, "amc_file", 1, 500)],
    );
    let a_id = put_knowledge_base(db, &a).expect("put walks");
    let mut b = record("dog", Vec::new(), vec![take(3, "bvh_file", 1, 200)]);
    b.query = None;
    b.build_ms = None;
    b.mirrored = false;
    b.params_json = "{}".to_owned();
    let b_id = put_knowledge_base(db, &b).expect("put dog");
    assert_ne!(a_id, b_id);

    // Listed by name, every column but the bytes.
    let list = knowledge_bases(db).expect("list");
    let names: Vec<&str> = list.iter().map(|i| i.name.as_str()).collect();
    assert_eq!(names, ["dog", "walks"]);
    let (d, w) = (&list[0], &list[1]);
    assert_eq!((d.id, w.id), (b_id, a_id));
    assert_eq!(w.query, a.query);
    assert_eq!(w.params_json, a.params_json);
    assert_eq!(w.rate_hz, 60.0);
    assert_eq!((w.frame_count, w.clip_count), (800, 2));
    assert!(w.mirrored);
    assert_eq!(w.format_version, 3);
    assert_eq!(w.created, "2026-12-14T10:00:00Z");
    assert_eq!(w.build_ms, Some(1234.5));
    assert_eq!(w.bytes_len, big.len() as i64);
    assert_eq!(
        (d.query.as_deref(), d.build_ms, d.mirrored),
        (None, None, false)
    );
    assert_eq!(d.bytes_len, 0);

    // The bytes exactly; the takes sorted by motion, table, id.
    assert!(knowledge_base_bytes(db, "walks").expect("bytes") == big);
    assert_eq!(
        knowledge_base_bytes(db, "dog").expect("bytes"),
        Vec::<u8>::new()
    );
    assert_eq!(
        knowledge_base_takes(db, a_id).expect("takes"),
        [take(1, "amc_file", 1, 500), take(2, "amc_file", 2, 300)]
    );
    assert_eq!(
        knowledge_base_takes(db, b_id).expect("takes"),
        [take(3, "bvh_file", 1, 200)]
    );
    assert!(knowledge_base_takes(db, 9999).expect("none").is_empty());

    let err = knowledge_base_bytes(db, "walk").expect_err("absent");
    assert!(
        matches!(&err, Error::NoSuchKnowledgeBase { name, existing } if name == "walk" && existing == &["dog", "walks"]),
        "{err:?}"
    );
    assert_eq!(
        err.to_string(),
        "no knowledge base named `walk` (the database has: dog, walks)"
    );

    // An invalid record is refused and leaves the stored base of its name as it was.
    let bad = [
        {
            let mut r = record("walks", vec![1], vec![]);
            r.params_json = "{window: 16".to_owned();
            (r, "params_json is not JSON")
        },
        (
            record(
                "walks",
                vec![1],
                vec![take(1, "amc_file", 1, 5), take(1, "amc_file", 1, 5)],
            ),
            "listed twice",
        ),
        (
            record("walks", vec![1], vec![take(1, "amc_file", 2, 5)]),
            "amc_file 2 belongs to motion 2",
        ),
        (
            record("walks", vec![1], vec![take(1, "amc_file", 77, 5)]),
            "no row 77 in amc_file",
        ),
        (
            record("walks", vec![1], vec![take(1, "amc_data", 1, 5)]),
            "no take table 'amc_data'",
        ),
        (
            {
                let mut r = record("walks", vec![1], vec![]);
                r.rate_hz = 0.0;
                r
            },
            "rate_hz must be positive",
        ),
        (record(" ", vec![1], vec![]), "non-empty name"),
    ];
    for (r, want) in bad {
        let err = put_knowledge_base(db, &r).expect_err(want);
        assert!(matches!(err, Error::KnowledgeBase(_)), "{err:?}");
        assert!(err.to_string().contains(want), "{err} lacks {want:?}");
    }
    assert!(knowledge_base_bytes(db, "walks").expect("kept") == big);
    assert_eq!(knowledge_bases(db).expect("list").len(), 2);
    assert_eq!(
        count(db, "SELECT count(*) FROM knowledge_base_motion"),
        3,
        "nothing half-written"
    );

    // Replacing: new bytes and takes, the old take rows gone.
    let big2 = noisy_bytes(300 * 1024, 42);
    assert_ne!(big, big2);
    let mut a2 = record("walks", big2.clone(), vec![take(2, "amc_file", 2, 120)]);
    a2.format_version = 4;
    let a2_id = put_knowledge_base(db, &a2).expect("replace");
    let list = knowledge_bases(db).expect("list");
    assert_eq!(list.len(), 2);
    let w = list.iter().find(|i| i.name == "walks").expect("walks");
    assert_eq!(
        (w.id, w.format_version, w.bytes_len),
        (a2_id, 4, big2.len() as i64)
    );
    assert!(knowledge_base_bytes(db, "walks").expect("bytes") == big2);
    assert_eq!(
        knowledge_base_takes(db, a2_id).expect("takes"),
        [take(2, "amc_file", 2, 120)]
    );
    if a2_id != a_id {
        assert!(knowledge_base_takes(db, a_id).expect("old").is_empty());
    }
    assert_eq!(count(db, "SELECT count(*) FROM knowledge_base_motion"), 2);

    // Deleting.
    assert!(delete_knowledge_base(db, "dog").expect("delete"));
    assert!(!delete_knowledge_base(db, "dog").expect("delete again"));
    assert!(knowledge_base_takes(db, b_id).expect("gone").is_empty());
    let names: Vec<String> = knowledge_bases(db)
        .expect("list")
        .into_iter()
        .map(|i| i.name)
        .collect();
    assert_eq!(names, ["walks"]);
    assert!(delete_knowledge_base(db, "walks").expect("delete"));
    assert_eq!(count(db, "SELECT count(*) FROM knowledge_base"), 0);
    assert_eq!(count(db, "SELECT count(*) FROM knowledge_base_motion"), 0);
}

/// The query rules on the takes of [`minimal_takes`] plus a motion without any, for any
/// engine (the real-data test below is SQLite only).
fn query_on_minimal<E: Engine + ?Sized>(db: &mut E) {
    db.execute_batch("INSERT INTO motion (id, name, file_type) VALUES (4, 'markers', 'c3d')")
        .expect("motion");
    let got = skeletal_takes_of_query(db, "SELECT id AS motion_id FROM motion ORDER BY id DESC;")
        .expect("query");
    assert_eq!(got.motion_ids, [4, 3, 2, 1]);
    assert_eq!(got.skipped_motion_ids, [4]);
    let seen: Vec<(i64, &str, i64, i64, f64, &str)> = got
        .takes
        .iter()
        .map(|t| {
            (
                t.motion_id,
                t.file_table,
                t.file_id,
                t.frames,
                t.rate_hz,
                t.name.as_str(),
            )
        })
        .collect();
    assert_eq!(
        seen,
        [
            (3, "bvh_file", 1, 200, 60.0, "dog"),
            (2, "amc_file", 2, 300, 120.0, "run"),
            (1, "amc_file", 1, 500, 120.0, "walk"),
        ]
    );
    assert!(got.takes.iter().all(|t| t.actor.is_none()));
    let err = skeletal_takes_of_query(db, "SELEC id FROM motion").expect_err("syntax");
    assert!(matches!(err, Error::Sql { .. }), "{err:?}");
    assert!(err.to_string().contains("syntax error"), "{err}");
    let err = skeletal_takes_of_query(db, "SELECT name FROM motion").expect_err("columns");
    assert_eq!(
        err.to_string(),
        "the motion query's result has no motion_id or id column (columns: name)"
    );
}

#[test]
fn knowledge_bases_round_trip_on_sqlite() {
    let mut db = fresh();
    round_trip(&mut db);
    query_on_minimal(&mut db);
    // The foreign keys hold throughout.
    assert!(db
        .query("PRAGMA foreign_key_check", &[])
        .expect("check")
        .is_empty());
}

#[test]
fn knowledge_bases_round_trip_on_a_file_database() {
    // Blobs past the page size go to overflow pages; read back after reopening.
    let dir = std::env::temp_dir().join(format!("fewimu-kb-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let path = dir.join("kb.sqlite");
    let _ = std::fs::remove_file(&path);
    let big = noisy_bytes(512 * 1024, 7);
    {
        let mut db =
            SqliteEngine::from_connection(rusqlite::Connection::open(&path).expect("open"))
                .expect("engine");
        apply_schema(&mut db, Indexes::With).expect("schema");
        minimal_takes(&mut db);
        put_knowledge_base(
            &mut db,
            &record("walks", big.clone(), vec![take(1, "amc_file", 1, 500)]),
        )
        .expect("put");
    }
    let mut db = SqliteEngine::from_connection(rusqlite::Connection::open(&path).expect("reopen"))
        .expect("engine");
    assert!(knowledge_base_bytes(&mut db, "walks").expect("bytes") == big);
    drop(db);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The server's URL from `FEWIMU_PG_URL`; `None` after a note without it, a panic when
/// `CI` is set (as in tests/postgres.rs).
fn server_url(test: &str) -> Option<String> {
    match std::env::var("FEWIMU_PG_URL") {
        Ok(url) if !url.trim().is_empty() => Some(url.trim().to_owned()),
        _ => {
            let ci = std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "0" && v != "false");
            assert!(
                !ci,
                "{test}: CI is set but FEWIMU_PG_URL is not (FEWIMU_PG_URL=\"$(scripts/pg.sh start)\")"
            );
            eprintln!("{test}: skipped (no FEWIMU_PG_URL)");
            None
        }
    }
}

#[test]
fn knowledge_bases_round_trip_on_postgres() {
    let Some(url) = server_url("knowledge_bases_round_trip_on_postgres") else {
        return;
    };
    let mut h = RandomState::new().build_hasher();
    h.write_u32(std::process::id());
    let schema = format!("t_kb_{:016x}", h.finish());
    let mut db = PgEngine::connect(&url).expect("connect");
    db.execute_batch(&format!(
        "CREATE SCHEMA {schema}; SET search_path = {schema}, public"
    ))
    .expect("schema");
    // Dropped whether the test passes or panics.
    struct Drop_<'a>(&'a str, &'a str);
    impl Drop for Drop_<'_> {
        fn drop(&mut self) {
            if let Ok(mut db) = PgEngine::connect(self.0) {
                let _ = db.execute_batch(&format!("DROP SCHEMA IF EXISTS {} CASCADE", self.1));
            }
        }
    }
    let _cleanup = Drop_(&url, &schema);
    apply_schema(&mut db, Indexes::With).expect("schema applies");
    let types = db
        .query(
            "SELECT column_name, data_type FROM information_schema.columns \
             WHERE table_schema = current_schema() AND table_name = 'knowledge_base' \
             AND column_name IN ('bytes', 'mirrored', 'rate_hz') ORDER BY 1",
            &[],
        )
        .expect("columns");
    let types: Vec<(String, String)> = (0..types.len())
        .map(|r| (types.get(r, 0).unwrap(), types.get(r, 1).unwrap()))
        .collect();
    assert_eq!(
        types,
        [
            ("bytes".to_owned(), "bytea".to_owned()),
            ("mirrored".to_owned(), "boolean".to_owned()),
            ("rate_hz".to_owned(), "double precision".to_owned()),
        ]
    );
    round_trip(&mut db);
    query_on_minimal(&mut db);
}

// ---------------------------------------------------------------- queries on real data

/// AMC frames counted from the text: lines holding one integer alone.
fn amc_frames(bytes: &[u8]) -> i64 {
    String::from_utf8_lossy(bytes)
        .lines()
        .filter(|l| {
            let t = l.trim();
            !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit())
        })
        .count() as i64
}

struct RealDb {
    db: SqliteEngine,
    /// (motion name, path, frames) of the AMC files imported, per actor.
    amc: Vec<(String, String, String, i64)>,
}

/// HDM05's bd and bk: both ASFs and the first five AMCs of each; the CMU BVH; the C3D of
/// the HDM05 pair without its AMC (a motion with no skeletal take).
fn real_db() -> Option<RealDb> {
    let dir = data_dir()?;
    let mut files = Vec::new();
    let mut amc = Vec::new();
    for actor in ["bd", "bk"] {
        let asf = format!("hdm05_asf_amc/asf/HDM_{actor}.asf");
        files.push(SourceFile::new(&asf, fewimu_testdata::read(&dir, &asf)));
        let mut names: Vec<String> = std::fs::read_dir(dir.join("hdm05_asf_amc/amc"))
            .expect("amc dir")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with(&format!("HDM_{actor}_")) && n.ends_with(".amc"))
            .collect();
        names.sort();
        assert!(names.len() >= 5, "{actor}: {names:?}");
        for n in &names[..5] {
            let rel = format!("hdm05_asf_amc/amc/{n}");
            let bytes = fewimu_testdata::read(&dir, &rel);
            let stem = n.trim_end_matches(".amc").to_owned();
            amc.push((actor.to_owned(), stem, rel.clone(), amc_frames(&bytes)));
            files.push(SourceFile::new(&rel, bytes));
        }
    }
    for rel in [
        "cmu_bvh_cgspeed/131_01.bvh",
        "hdm05_asf_amc/paired_amc_c3d/HDM_dg_06-03_03_120.c3d",
    ] {
        files.push(SourceFile::new(rel, fewimu_testdata::read(&dir, rel)));
    }
    let mut db = fresh();
    let options = ImportOptions {
        physics: false,
        frame_blobs: false,
        timestamp: "2026-12-14T00:00:00Z".into(),
        ..ImportOptions::default()
    };
    let summary = import_files(&mut db, &files, &options, &mut |_, _, _| true);
    assert!(summary.errors.is_empty(), "{:?}", summary.errors);
    Some(RealDb { db, amc })
}

fn id_of(db: &mut SqliteEngine, sql: &str, param: &str) -> i64 {
    db.query(sql, &[param.into()])
        .expect(sql)
        .get(0, 0)
        .expect(sql)
}

#[test]
fn skeletal_takes_of_queries_on_hdm05() {
    let Some(RealDb { mut db, amc }) = real_db() else {
        return;
    };
    let db = &mut db;

    // bd's motions, many rows each, newest take first: exactly bd's AMC takes, in the
    // order the query first gives each motion.
    let q = "SELECT f.motion_id, d.frame, d.joint_id FROM amc_file f \
             JOIN amc_data d ON d.amc_file_id = f.id \
             JOIN actors_motion am ON am.motion_id = f.motion_id \
             JOIN actors a ON a.id = am.actors_id \
             WHERE a.name = 'bd' AND d.frame < 3 ORDER BY f.id DESC, d.frame;";
    let got = skeletal_takes_of_query(db, q).expect("bd");
    assert!(got.skipped_motion_ids.is_empty());
    let mut want: Vec<&(String, String, String, i64)> =
        amc.iter().filter(|(a, ..)| a == "bd").collect();
    assert_eq!(want.len(), 5);
    // Import order is file order, so amc_file ids rise with it; the query reverses them.
    want.reverse();
    assert_eq!(got.takes.len(), want.len());
    assert_eq!(got.motion_ids.len(), want.len());
    for (t, (actor, name, path, frames)) in got.takes.iter().zip(&want) {
        assert_eq!(t.file_table, "amc_file");
        assert_eq!(
            t.file_id,
            id_of(db, "SELECT id FROM amc_file WHERE path = ?1", path)
        );
        assert_eq!(
            t.motion_id,
            id_of(db, "SELECT id FROM motion WHERE name = ?1", name)
        );
        assert_eq!(&t.name, name);
        assert_eq!(t.actor.as_deref(), Some(actor.as_str()));
        assert_eq!(t.frames, *frames, "{name}");
        assert_eq!(t.rate_hz, 120.0, "{name}");
    }
    assert_eq!(
        got.motion_ids,
        got.takes.iter().map(|t| t.motion_id).collect::<Vec<_>>()
    );

    // No motion_id column: the id column, here bk's motions by name.
    let got = skeletal_takes_of_query(
        db,
        "SELECT name, id FROM motion WHERE name LIKE 'HDM_bk%' ORDER BY name",
    )
    .expect("bk");
    let bk: Vec<&String> = amc
        .iter()
        .filter(|(a, ..)| a == "bk")
        .map(|(_, n, ..)| n)
        .collect();
    assert_eq!(got.takes.iter().map(|t| &t.name).collect::<Vec<_>>(), bk);
    assert!(got.takes.iter().all(|t| t.actor.as_deref() == Some("bk")));

    // Every motion: the BVH take too, the C3D-only motion skipped and listed; NULL ids
    // ignored.
    let got = skeletal_takes_of_query(
        db,
        "SELECT NULL AS motion_id UNION ALL SELECT id FROM motion",
    )
    .expect("all");
    let c3d_only = id_of(
        db,
        "SELECT id FROM motion WHERE name = ?1",
        "HDM_dg_06-03_03_120",
    );
    assert_eq!(got.skipped_motion_ids, [c3d_only]);
    assert_eq!(
        got.motion_ids.len() as i64,
        count(db, "SELECT count(*) FROM motion")
    );
    assert_eq!(got.takes.len(), 11);
    let bvh: Vec<_> = got
        .takes
        .iter()
        .filter(|t| t.file_table == "bvh_file")
        .collect();
    assert_eq!(bvh.len(), 1);
    assert_eq!(bvh[0].name, "131_01");
    assert_eq!(bvh[0].frames, count(db, "SELECT frame_count FROM bvh_file"));

    // The takes go into a knowledge base as they are.
    let takes: Vec<KnowledgeBaseTake> = got.takes.iter().map(|t| t.kb_take()).collect();
    let mut r = record("all", vec![7; 1000], takes.clone());
    r.query = Some("SELECT id FROM motion".into());
    let id = put_knowledge_base(db, &r).expect("put");
    let mut sorted = takes;
    sorted.sort();
    assert_eq!(knowledge_base_takes(db, id).expect("takes"), sorted);

    // Errors, not panics.
    let err = skeletal_takes_of_query(db, "SELEC motion_id FROM motion").expect_err("syntax");
    assert!(matches!(err, Error::Sql { .. }), "{err:?}");
    assert!(err.to_string().contains("syntax error"), "{err}");
    assert!(err.to_string().contains("SELEC motion_id"), "{err}");
    let err = skeletal_takes_of_query(db, "SELECT id FROM no_such_table").expect_err("table");
    assert!(
        err.to_string().contains("no such table: no_such_table"),
        "{err}"
    );
    let err =
        skeletal_takes_of_query(db, "SELECT name, source AS src FROM motion").expect_err("columns");
    assert!(matches!(err, Error::Query(_)), "{err:?}");
    assert_eq!(
        err.to_string(),
        "the motion query's result has no motion_id or id column (columns: name, src)"
    );
    let err = skeletal_takes_of_query(db, "SELECT id FROM motion WHERE name = 'nobody'")
        .expect_err("empty");
    assert!(err.to_string().contains("selects no motions"), "{err}");
    let err = skeletal_takes_of_query(
        db,
        "SELECT 99999 AS motion_id, 99998 UNION ALL SELECT 99998, 0",
    )
    .expect_err("unknown");
    assert_eq!(
        err.to_string(),
        "the motion query's motion_id 99999, 99998 are not in table motion"
    );
    let err = skeletal_takes_of_query(db, " ;; ").expect_err("blank");
    assert!(err.to_string().contains("empty"), "{err}");
    let err = skeletal_takes_of_query(db, "SELECT 1 AS id; SELECT 2 AS id").expect_err("two");
    assert!(matches!(err, Error::Sql { .. }), "{err:?}");
}
