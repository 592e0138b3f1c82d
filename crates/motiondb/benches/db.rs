//! Bulk insert and bulk retrieval of `amc_data`-shaped rows (criterion), each against a
//! baseline in the same run: insert through `Engine::insert_rows` vs a hand-written
//! rusqlite loop binding plain numbers; retrieval from the `frame_blob` vs from the rows;
//! a skeletal take read back as a `Motion` (the player's load) vs reading its blob alone.

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use fewimu_motiondb::{
    apply_schema, frames_from_rows, load_frames, put_frame_blob, skeletal_take, Engine, Indexes,
    SqliteEngine, Value,
};

const JOINTS: usize = 30;

fn fresh(indexes: Indexes) -> SqliteEngine {
    let mut db = SqliteEngine::open_in_memory().expect("db");
    apply_schema(&mut db, indexes).expect("schema");
    db.execute_batch(
        "INSERT INTO motion (id, name, file_type) VALUES (1, 'm', 'amc'); \
         INSERT INTO amc_file (id, motion_id, path, frame_count, frame_rate) VALUES (1, 1, 'p', 0, 120);",
    )
    .expect("rows");
    for j in 0..JOINTS {
        db.execute(
            "INSERT INTO joints (id, name) VALUES (?1, ?2)",
            &[(j as i64 + 1).into(), format!("j{j}").into()],
        )
        .expect("joint");
    }
    db
}

const INSERT: &str =
    "INSERT INTO amc_data (amc_file_id, frame, joint_id, tx, ty, tz, rx, ry, rz, l) \
                      VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)";

fn rows(n: usize) -> Vec<Value> {
    let mut v = Vec::with_capacity(n * 10);
    for r in 0..n {
        v.extend([
            Value::Integer(1),
            Value::Integer((r / JOINTS) as i64),
            Value::Integer((r % JOINTS) as i64 + 1),
            Value::Null,
            Value::Null,
            Value::Null,
            Value::Real(r as f64 * 0.1),
            Value::Real(-(r as f64)),
            Value::Real(1.5),
            Value::Null,
        ]);
    }
    v
}

fn insert(c: &mut Criterion) {
    let n = 120_000;
    let values = rows(n);
    let mut g = c.benchmark_group("insert_amc_data");
    g.sample_size(10);
    g.throughput(Throughput::Elements(n as u64));
    for (label, idx) in [
        ("insert_rows/indexed", Indexes::With),
        ("insert_rows/no_indexes", Indexes::Without),
    ] {
        g.bench_function(label, |b| {
            b.iter_batched(
                || fresh(idx),
                |mut db| {
                    db.begin().unwrap();
                    db.insert_rows(INSERT, 10, &values).unwrap();
                    db.commit().unwrap();
                    db
                },
                criterion::BatchSize::PerIteration,
            )
        });
    }
    // Baseline: rusqlite with the numbers bound directly, no Value.
    g.bench_function("baseline_rusqlite_loop/no_indexes", |b| {
        b.iter_batched(
            || fresh(Indexes::Without),
            |mut db| {
                let conn = db.connection_mut();
                let tx = conn.transaction().unwrap();
                {
                    let mut st = tx.prepare_cached(INSERT).unwrap();
                    for r in 0..n {
                        st.execute(rusqlite::params![
                            1i64,
                            (r / JOINTS) as i64,
                            (r % JOINTS) as i64 + 1,
                            None::<f64>,
                            None::<f64>,
                            None::<f64>,
                            r as f64 * 0.1,
                            -(r as f64),
                            1.5f64,
                            None::<f64>
                        ])
                        .unwrap();
                    }
                }
                tx.commit().unwrap();
                db
            },
            criterion::BatchSize::PerIteration,
        )
    });
    g.finish();
}

fn retrieve(c: &mut Criterion) {
    let mut g = c.benchmark_group("retrieve_amc_take");
    for frames in [600usize, 6000] {
        let n = frames * JOINTS;
        let mut db = fresh(Indexes::With);
        db.begin().unwrap();
        db.insert_rows(INSERT, 10, &rows(n)).unwrap();
        db.commit().unwrap();
        let channels: Vec<String> = (0..JOINTS)
            .flat_map(|j| ["rx", "ry", "rz"].map(|c| format!("j{j}.{c}")))
            .collect();
        let from_rows = frames_from_rows(&mut db, "amc_file", 1, Some(&channels)).unwrap();
        put_frame_blob(&mut db, "amc_file", 1, frames, &channels, &from_rows.data).unwrap();
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("frame_blob", frames), &frames, |b, _| {
            b.iter(|| load_frames(&mut db, "amc_file", 1).unwrap().data.len())
        });
        g.bench_with_input(
            BenchmarkId::new("baseline_rows", frames),
            &frames,
            |b, _| {
                b.iter(|| {
                    frames_from_rows(&mut db, "amc_file", 1, Some(&channels))
                        .unwrap()
                        .data
                        .len()
                })
            },
        );
    }
    g.finish();
}

/// The player's load of one take: skeleton rows → ASF → `Motion` (+ forward kinematics),
/// against the baseline of reading the take's frame blob alone.
fn skeletal(c: &mut Criterion) {
    let mut db = SqliteEngine::open_in_memory().expect("db");
    apply_schema(&mut db, Indexes::With).expect("schema");
    fewimu_motiondb::demo::build_demo(&mut db, "2026-01-01T00:00:00Z").expect("demo");
    let rows = db
        .query(
            "SELECT id, frame_count FROM amc_file ORDER BY frame_count DESC LIMIT 1",
            &[],
        )
        .unwrap();
    let (id, frames): (i64, i64) = (rows.get(0, 0).unwrap(), rows.get(0, 1).unwrap());
    let mut g = c.benchmark_group("skeletal_take");
    g.throughput(Throughput::Elements(frames as u64));
    g.bench_function("baseline_frame_blob", |b| {
        b.iter(|| load_frames(&mut db, "amc_file", id).unwrap().data.len())
    });
    g.bench_function("motion", |b| {
        b.iter(|| {
            skeletal_take(&mut db, "amc_file", id)
                .unwrap()
                .motion
                .frames()
        })
    });
    g.bench_function("motion_and_forward_kinematics", |b| {
        b.iter(|| {
            skeletal_take(&mut db, "amc_file", id)
                .unwrap()
                .motion
                .forward_kinematics()
                .len()
        })
    });
    g.finish();
}

criterion_group!(benches, insert, retrieve, skeletal);
criterion_main!(benches);
