//! The dissertation's Tables 2.4 and 2.5, measured here: every saved query with and
//! without the secondary indexes, on a database of all the shared data and on a scaled
//! one (≥ 10 M `amc_data` rows: the real HDM05 clips copied under new motion ids, marked
//! synthesized, for timing only); bulk frame retrieval in rows/s from the rows and from
//! the frame blobs; import rows/s. Prints Markdown and writes `target/bench/tables.json`.
//!
//! `FEWIMU_BENCH_SCALED_ROWS` changes the scaled size (default 10 000 000);
//! `FEWIMU_BENCH_IMAGE=path.sqlite` also writes the scaled image for the browser bench.

#![allow(clippy::disallowed_methods)] // Instant::now: a native benchmark
#![allow(missing_docs, clippy::unwrap_used)]

use fewimu_motiondb::import::{import_files, ImportOptions, SourceFile, Subjects};
use fewimu_motiondb::{
    apply_schema, bind_named, bind_values, frames_from_rows, load_frames, saved_queries, Engine,
    Indexes, SavedQuery, SqliteEngine,
};
use std::path::{Path, PathBuf};
use std::time::Instant;

fn data_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("FEWIMU_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"));
    dir.is_dir().then_some(dir)
}

fn files_under(base: &Path, rel: &str, out: &mut Vec<SourceFile>) {
    fn walk(base: &Path, p: &Path, out: &mut Vec<SourceFile>) {
        let Ok(rd) = std::fs::read_dir(p) else { return };
        let mut entries: Vec<PathBuf> = rd.flatten().map(|e| e.path()).collect();
        entries.sort();
        for e in entries {
            if e.is_dir() {
                walk(base, &e, out);
            } else if let Ok(bytes) = std::fs::read(&e) {
                let rel = e
                    .strip_prefix(base)
                    .unwrap_or(&e)
                    .to_string_lossy()
                    .into_owned();
                out.push(SourceFile::new(rel, bytes));
            }
        }
    }
    walk(base, &base.join(rel), out);
}

const HUMAN: &[&str] = &[
    "hdm05_asf_amc",
    "cmu_asf_amc",
    "cmu_bvh_cgspeed",
    "bvh_misc_bvhtoolbox",
    "c3d_org_samples",
    "ezc3d_testfiles",
    "vicon_nexus_c3d_csv_pair",
    "opensim_trc",
    "voisard2023_ipol_gait_imu",
    "xsens_mt_opensense_example",
    "mobgap_tvs_lab_example",
    "gaitpy_demo_lumbar",
];

fn build(dir: &Path, indexes: Indexes, smoke: bool) -> (SqliteEngine, u64, f64) {
    let mut db = SqliteEngine::open_in_memory().expect("db");
    apply_schema(&mut db, Indexes::Without).expect("schema");
    let mut human = Vec::new();
    let folders: &[&str] = if smoke {
        &["cmu_asf_amc", "hdm05_asf_amc/paired_amc_c3d"]
    } else {
        HUMAN
    };
    for d in folders {
        files_under(dir, d, &mut human);
    }
    let mut dogs = Vec::new();
    files_under(dir, "mann_dog_mocap_bvh", &mut dogs);
    let opts = ImportOptions::default();
    let t = Instant::now();
    let a = import_files(&mut db, &human, &opts, &mut |_, _, _| true);
    let q = ImportOptions {
        subjects: Subjects::Quadruped,
        ..opts
    };
    let b = import_files(&mut db, &dogs, &q, &mut |_, _, _| true);
    if indexes == Indexes::With {
        fewimu_motiondb::apply_indexes(&mut db).expect("indexes");
    }
    let secs = t.elapsed().as_secs_f64();
    (db, a.total_rows() + b.total_rows(), secs)
}

fn drop_indexes(db: &mut SqliteEngine) {
    let rows = db
        .query(
            "SELECT name FROM sqlite_master WHERE type = 'index' AND sql IS NOT NULL",
            &[],
        )
        .expect("indexes");
    for r in 0..rows.len() {
        let name: String = rows.get(r, 0).expect("name");
        db.execute_batch(&format!("DROP INDEX {name}"))
            .expect("drop");
    }
}

/// Median ms and row count of `runs` runs.
fn time_query(db: &mut SqliteEngine, q: &SavedQuery, runs: usize) -> (f64, usize) {
    let values = bind_values(q, &[]).expect("bind");
    let (sql, _) = bind_named(&q.sql, &[]).expect("sql");
    let mut times = Vec::new();
    let mut n = 0;
    for _ in 0..runs {
        let t = Instant::now();
        n = db.query(&sql, &values).expect("query").len();
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], n)
}

/// Copies the HDM05 AMC takes (motion, annotations, actors, amc_file, amc_data,
/// frame_blob) under new ids until amc_data has `target` rows.
fn scale(db: &mut SqliteEngine, target: i64) -> i64 {
    let count = |db: &mut SqliteEngine| -> i64 {
        db.query("SELECT count(*) FROM amc_data", &[])
            .unwrap()
            .get(0, 0)
            .unwrap()
    };
    db.execute_batch("BEGIN").unwrap();
    let mut copy = 0;
    while count(db) < target {
        copy += 1;
        let sql = format!(
            "CREATE TEMP TABLE map AS SELECT m.id AS old, (SELECT max(id) FROM motion) + row_number() OVER (ORDER BY m.id) AS new \
               FROM motion m WHERE m.source = 'HDM05' AND m.synthesized = 0 AND EXISTS (SELECT 1 FROM amc_file f WHERE f.motion_id = m.id); \
             INSERT INTO motion (id, name, file_type, source, path, synthesized) \
               SELECT map.new, m.name || '#{copy}', m.file_type, m.source, m.path, 1 FROM map JOIN motion m ON m.id = map.old; \
             INSERT INTO actors_motion (actors_id, motion_id) SELECT am.actors_id, map.new FROM actors_motion am JOIN map ON map.old = am.motion_id; \
             INSERT INTO annotations (annotator, timestamp, startframe, endframe, motion_id, keyword_id) \
               SELECT a.annotator, a.timestamp, a.startframe, a.endframe, map.new, a.keyword_id FROM annotations a JOIN map ON map.old = a.motion_id; \
             CREATE TEMP TABLE fmap AS SELECT f.id AS old, (SELECT max(id) FROM amc_file) + row_number() OVER (ORDER BY f.id) AS new, map.new AS motion \
               FROM amc_file f JOIN map ON map.old = f.motion_id; \
             INSERT INTO amc_file (id, motion_id, skeleton_id, path, frame_count, frame_rate, sync_frame) \
               SELECT fmap.new, fmap.motion, f.skeleton_id, f.path, f.frame_count, f.frame_rate, f.sync_frame FROM fmap JOIN amc_file f ON f.id = fmap.old; \
             INSERT INTO amc_data SELECT fmap.new, d.frame, d.joint_id, d.tx, d.ty, d.tz, d.rx, d.ry, d.rz, d.l \
               FROM fmap JOIN amc_data d ON d.amc_file_id = fmap.old ORDER BY fmap.new, d.frame, d.joint_id; \
             INSERT INTO frame_blob SELECT b.file_table, fmap.new, b.frame_count, b.channel_count, b.channels, b.data \
               FROM fmap JOIN frame_blob b ON b.file_table = 'amc_file' AND b.file_id = fmap.old; \
             DROP TABLE map; DROP TABLE fmap;"
        );
        db.execute_batch(&sql).unwrap();
    }
    db.execute_batch("COMMIT").unwrap();
    count(db)
}

fn retrieval(db: &mut SqliteEngine, limit: usize) -> (f64, f64, i64) {
    let files = db
        .query(
            "SELECT f.id, f.frame_count FROM amc_file f ORDER BY f.id LIMIT ?1",
            &[(limit as i64).into()],
        )
        .unwrap();
    let ids: Vec<i64> = (0..files.len()).map(|r| files.get(r, 0).unwrap()).collect();
    let rows: i64 = db
        .query(
            &format!(
                "SELECT count(*) FROM amc_data WHERE amc_file_id IN ({})",
                ids.iter()
                    .map(|i| i.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            ),
            &[],
        )
        .unwrap()
        .get(0, 0)
        .unwrap();
    let t = Instant::now();
    let mut sum = 0usize;
    for &id in &ids {
        sum += load_frames(db, "amc_file", id).unwrap().data.len();
    }
    let blob_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    for &id in &ids {
        let ch = load_frames(db, "amc_file", id).unwrap().channels;
        sum += frames_from_rows(db, "amc_file", id, Some(&ch))
            .unwrap()
            .data
            .len();
    }
    let rows_s = t.elapsed().as_secs_f64();
    assert!(sum > 0);
    (rows as f64 / blob_s, rows as f64 / rows_s, rows)
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --all-targets` runs this without it:
    // then a smoke run on a small scale, so the test suite stays fast.
    let smoke = !std::env::args().any(|a| a == "--bench");
    let Some(dir) = data_dir() else {
        eprintln!("tables: skipped, no shared data (set FEWIMU_DATA)");
        return;
    };
    let queries = saved_queries().expect("saved queries");
    let mut json = serde_json::Map::new();

    let (mut with, rows, secs) = build(&dir, Indexes::With, smoke);
    let (mut without, _, secs_without) = build(&dir, Indexes::Without, smoke);
    println!("\n## Import of all shared data (native, in memory)\n");
    println!("{rows} rows in {secs:.2} s with indexes built after the load ({:.0} rows/s); {secs_without:.2} s without indexes ({:.0} rows/s)", rows as f64 / secs, rows as f64 / secs_without);
    json.insert("import".into(), serde_json::json!({"rows": rows, "seconds_with_indexes": secs, "seconds_without_indexes": secs_without}));

    println!("\n## Table 2.4 — saved queries, all shared data (median of 5, ms)\n");
    println!("| query | rows | with indexes | without | ratio |\n|---|---:|---:|---:|---:|");
    let mut real = Vec::new();
    for q in &queries {
        let (a, n) = time_query(&mut with, q, 5);
        let (b, m) = time_query(&mut without, q, 5);
        assert_eq!(n, m, "{}: indexes changed the result", q.name);
        println!(
            "| {} | {n} | {a:.2} | {b:.2} | {:.2} |",
            q.name,
            b / a.max(1e-6)
        );
        real.push(serde_json::json!({"query": q.name, "rows": n, "ms_with": a, "ms_without": b}));
    }
    json.insert("table_2_4_real".into(), real.into());
    drop(without);

    let target: i64 = if smoke {
        1 // the real rows already exceed it: no copies
    } else {
        std::env::var("FEWIMU_BENCH_SCALED_ROWS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(10_000_000)
    };
    let t = Instant::now();
    let scaled = scale(&mut with, target);
    println!(
        "\n## Scaled database: {scaled} amc_data rows (built in {:.1} s)\n",
        t.elapsed().as_secs_f64()
    );
    println!("| query | rows | with indexes | without | ratio |\n|---|---:|---:|---:|---:|");
    let mut with_ms = Vec::new();
    for q in &queries {
        with_ms.push(time_query(&mut with, q, 3));
    }
    if let (false, Ok(path)) = (smoke, std::env::var("FEWIMU_BENCH_IMAGE")) {
        let _ = std::fs::remove_file(&path);
        with.execute_batch(&format!("VACUUM INTO '{}'", path.replace('\'', "''")))
            .expect("write image");
        println!("(scaled image written to {path})\n");
    }
    // A motion tensor (§2.1.6.2) of the scaled database: 3 actors × 3 classes × 8 takes.
    let spec = fewimu_motiondb::TensorSpec {
        actors: vec!["bd".into(), "bk".into(), "dg".into()],
        classes: vec!["hop".into(), "sneak".into(), "jog".into()],
        repetitions: 8,
        frames: 100,
        source: Some("HDM05".into()),
    };
    let t = Instant::now();
    match fewimu_motiondb::motion_tensor(&mut with, &spec) {
        Ok(tensor) => {
            let tensor_ms = t.elapsed().as_secs_f64() * 1e3;
            let filled = tensor.motions.iter().filter(|m| m.is_some()).count();
            println!(
                "\nmotion tensor {:?} ({filled} of {} slots filled) built in {tensor_ms:.1} ms\n",
                tensor.shape,
                tensor.motions.len()
            );
            json.insert(
                "motion_tensor".into(),
                serde_json::json!({"shape": tensor.shape, "filled": filled, "ms": tensor_ms}),
            );
        }
        // The smoke run (cargo test) has no HDM05 takes.
        Err(e) => println!("\nmotion tensor: {e}\n"),
    }
    let (blob_rps, rows_rps, n) = retrieval(&mut with, 200);
    drop_indexes(&mut with);
    let mut scaled_json = Vec::new();
    for (q, (a, n)) in queries.iter().zip(with_ms) {
        let (b, m) = time_query(&mut with, q, 3);
        assert_eq!(n, m);
        println!(
            "| {} | {n} | {a:.2} | {b:.2} | {:.2} |",
            q.name,
            b / a.max(1e-6)
        );
        scaled_json
            .push(serde_json::json!({"query": q.name, "rows": n, "ms_with": a, "ms_without": b}));
    }
    json.insert(
        "table_2_4_scaled".into(),
        serde_json::json!({"amc_data_rows": scaled, "queries": scaled_json}),
    );
    println!("\n## Table 2.5 — bulk frame retrieval ({n} amc_data rows of 200 takes)\n");
    println!("| path | rows/s | ratio |\n|---|---:|---:|");
    println!("| relational rows (frames_from_rows) | {rows_rps:.0} | 1.00 |");
    println!(
        "| frame blob (load_frames) | {blob_rps:.0} | {:.1} |",
        blob_rps / rows_rps
    );
    json.insert(
        "table_2_5".into(),
        serde_json::json!({"rows": n, "rows_per_s_rows": rows_rps, "rows_per_s_blob": blob_rps}),
    );
    let out = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/bench");
    let _ = std::fs::create_dir_all(&out);
    let _ = std::fs::write(
        out.join("tables.json"),
        serde_json::to_string_pretty(&json).unwrap_or_default(),
    );
}
