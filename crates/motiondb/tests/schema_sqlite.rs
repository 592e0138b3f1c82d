//! The schema on SQLite (rusqlite, in memory): applies with and without indexes,
//! idempotently; every foreign key holds; the index files index every key.
#![cfg(feature = "native")]

mod common;

use std::collections::{BTreeMap, BTreeSet};

use common::{created, schema_files_on_disk};
use fewimu_motiondb::{
    apply_indexes, apply_schema, schema_sql, Dialect, Engine, FileKind, Indexes, SqliteEngine,
    Value, SCHEMA_FILES,
};

fn fresh(indexes: Indexes) -> SqliteEngine {
    let mut db = SqliteEngine::open_in_memory().expect("opens");
    apply_schema(&mut db, indexes).expect("schema applies");
    db
}

fn strings(db: &mut SqliteEngine, sql: &str) -> Vec<String> {
    db.query(sql, &[])
        .expect(sql)
        .column::<String>(0)
        .expect("text column")
}

fn count(db: &mut SqliteEngine, sql: &str) -> i64 {
    db.query(sql, &[]).expect(sql).get(0, 0).expect("integer")
}

fn all_tables(db: &mut SqliteEngine) -> Vec<String> {
    strings(
        db,
        "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name",
    )
}

/// The CREATE TABLE names of every table file on disk.
fn ddl_tables() -> BTreeSet<String> {
    schema_files_on_disk()
        .iter()
        .flat_map(|(_, sql)| created(sql, "TABLE"))
        .collect()
}

fn ddl_indexes() -> BTreeSet<String> {
    schema_files_on_disk()
        .iter()
        .flat_map(|(_, sql)| created(sql, "INDEX"))
        .collect()
}

#[test]
fn schema_files_match_the_folder() {
    let disk = schema_files_on_disk();
    let names: Vec<&str> = disk.iter().map(|(n, _)| n.as_str()).collect();
    let compiled: Vec<&str> = SCHEMA_FILES.iter().map(|f| f.name).collect();
    assert_eq!(
        compiled, names,
        "SCHEMA_FILES must list every schema/*.sql in name order"
    );
    for (f, (_, text)) in SCHEMA_FILES.iter().zip(&disk) {
        assert_eq!(f.sql, text, "{}", f.name);
        let is_index_file = f.name.ends_with("_indexes.sql");
        assert_eq!(f.kind == FileKind::Indexes, is_index_file, "{}", f.name);
        // Indexes live only in the index files, tables never there.
        assert_eq!(
            created(text, "INDEX").is_empty(),
            !is_index_file,
            "{}",
            f.name
        );
        if is_index_file {
            assert!(created(text, "TABLE").is_empty(), "{}", f.name);
        }
    }
}

#[test]
fn applies_twice_with_and_without_indexes() {
    let want_tables = ddl_tables();
    assert!(want_tables.len() >= 30, "{want_tables:?}");
    for indexes in [Indexes::With, Indexes::Without] {
        let mut db = fresh(indexes);
        apply_schema(&mut db, indexes).expect("applies a second time");
        let tables: BTreeSet<String> = all_tables(&mut db).into_iter().collect();
        assert_eq!(tables, want_tables, "{indexes:?}");
        // The seed ran twice and left one copy.
        assert_eq!(count(&mut db, "SELECT count(*) FROM keywords"), 15);
        let explicit: BTreeSet<String> = strings(
            &mut db,
            "SELECT name FROM sqlite_master WHERE type = 'index' AND sql IS NOT NULL",
        )
        .into_iter()
        .collect();
        match indexes {
            Indexes::With => assert_eq!(explicit, ddl_indexes()),
            Indexes::Without => assert!(explicit.is_empty(), "{explicit:?}"),
        }
    }
    // Indexes added after a load without them give the same database as building with them.
    let mut later = fresh(Indexes::Without);
    apply_indexes(&mut later).expect("indexes apply");
    apply_indexes(&mut later).expect("indexes apply twice");
    let dump = |db: &mut SqliteEngine| {
        strings(
            db,
            "SELECT sql FROM sqlite_master WHERE sql IS NOT NULL ORDER BY name",
        )
    };
    assert_eq!(dump(&mut later), dump(&mut fresh(Indexes::With)));
}

#[test]
fn schema_sql_runs_as_one_text() {
    // What the wasm crate hands sql.js: the files concatenated.
    let sql = schema_sql(Dialect::Sqlite, Indexes::With).expect("text");
    let mut db = SqliteEngine::open_in_memory().expect("opens");
    db.execute_batch(&sql).expect("runs");
    db.execute_batch(&sql).expect("runs again");
    assert_eq!(all_tables(&mut db).len(), ddl_tables().len());
    let without = schema_sql(Dialect::Sqlite, Indexes::Without).expect("text");
    assert!(!without.contains("CREATE INDEX"));
}

/// A foreign key as SQLite reads it from the DDL.
#[derive(Debug)]
struct Fk {
    from: String,
    table: String,
    to: String,
}

fn foreign_keys(db: &mut SqliteEngine, table: &str) -> Vec<Fk> {
    let rows = db
        .query(
            r#"SELECT "from", "table", "to" FROM pragma_foreign_key_list(?1)"#,
            &[table.into()],
        )
        .expect("fk list");
    (0..rows.len())
        .map(|r| Fk {
            from: rows.get(r, 0).expect("from"),
            table: rows.get(r, 1).expect("table"),
            to: rows.get(r, 2).expect("to"),
        })
        .collect()
}

/// (name, declared type, pk position) of each column.
fn columns(db: &mut SqliteEngine, table: &str) -> Vec<(String, String, i64)> {
    let rows = db
        .query(
            "SELECT name, type, pk FROM pragma_table_info(?1) ORDER BY cid",
            &[table.into()],
        )
        .expect("table info");
    (0..rows.len())
        .map(|r| {
            (
                rows.get(r, 0).expect("n"),
                rows.get(r, 1).expect("t"),
                rows.get(r, 2).expect("pk"),
            )
        })
        .collect()
}

/// Fills every table with one row whose foreign keys point at the parents' rows, in
/// dependency order computed from the DDL; returns the tables in that order.
fn fill_every_table(db: &mut SqliteEngine) -> Vec<String> {
    let tables = all_tables(db);
    let fks: BTreeMap<String, Vec<Fk>> = tables
        .iter()
        .map(|t| (t.clone(), foreign_keys(db, t)))
        .collect();
    let mut done: Vec<String> = Vec::new();
    while done.len() < tables.len() {
        let before = done.len();
        for t in &tables {
            if done.contains(t) {
                continue;
            }
            let ready = fks[t]
                .iter()
                .all(|fk| fk.table == *t || done.contains(&fk.table));
            if !ready {
                continue;
            }
            let cols = columns(db, t);
            let mut values = Vec::new();
            for (name, ty, _) in &cols {
                let fk = fks[t].iter().find(|fk| fk.from == *name);
                let v = match (fk, ty.as_str(), name.as_str()) {
                    (Some(fk), _, _) if fk.table == *t => Value::Null,
                    (Some(fk), _, _) => {
                        assert_eq!(fk.to, "id", "{t}.{name} references {}({})", fk.table, fk.to);
                        Value::Integer(1)
                    }
                    (None, _, "gender" | "sex") => "F".into(),
                    (None, _, "angle_unit") => "deg".into(),
                    (None, "INTEGER" | "BOOLEAN", _) => Value::Integer(1),
                    (None, "REAL", _) => Value::Real(1.5),
                    (None, "TEXT", _) => format!("{t} {name}").into(),
                    (None, "BLOB", _) => Value::Blob(vec![0, 0, 192, 63]),
                    (None, other, _) => panic!("{t}.{name}: no test value for type {other}"),
                };
                values.push(v);
            }
            let names: Vec<&str> = cols.iter().map(|c| c.0.as_str()).collect();
            let marks: Vec<String> = (1..=cols.len()).map(|i| format!("?{i}")).collect();
            let sql = format!(
                "INSERT OR IGNORE INTO {t} ({}) VALUES ({})",
                names.join(", "),
                marks.join(", ")
            );
            db.execute(&sql, &values).expect(&sql);
            assert!(count(db, &format!("SELECT count(*) FROM {t}")) >= 1, "{t}");
            done.push(t.clone());
        }
        assert!(
            done.len() > before,
            "foreign keys form a cycle among {tables:?} minus {done:?}"
        );
    }
    done
}

#[test]
fn every_foreign_key_holds() {
    for indexes in [Indexes::With, Indexes::Without] {
        let mut db = fresh(indexes);
        assert_eq!(
            count(&mut db, "PRAGMA foreign_keys"),
            1,
            "the engine turns them on"
        );
        let order = fill_every_table(&mut db);
        assert_eq!(order.len(), ddl_tables().len());
        let broken = db.query("PRAGMA foreign_key_check", &[]).expect("check");
        assert!(broken.is_empty(), "{:?}", broken.rows);

        // Enforcement: a dangling reference is refused …
        let err = db
            .execute(
                "INSERT INTO amc_data (amc_file_id, frame, joint_id) VALUES (999, 0, 1)",
                &[],
            )
            .expect_err("dangling file_id");
        assert!(
            err.to_string().contains("FOREIGN KEY constraint failed"),
            "{err}"
        );
        // … and the check finds one slipped in with enforcement off.
        db.execute_batch("PRAGMA foreign_keys = OFF").expect("off");
        db.execute(
            "INSERT INTO c3d_data (c3d_file_id, frame, marker_id) VALUES (1, 5, 77)",
            &[],
        )
        .expect("accepted without enforcement");
        let broken = db.query("PRAGMA foreign_key_check", &[]).expect("check");
        assert_eq!(broken.len(), 1);
        assert_eq!(broken.get::<String>(0, 0).expect("table"), "c3d_data");
        assert_eq!(broken.get::<String>(0, 2).expect("parent"), "markers");
    }
}

/// Leading column of each index of `table`, with the index's origin (`c` created,
/// `pk`, `u` unique).
fn index_leads(db: &mut SqliteEngine, table: &str) -> Vec<(String, String, Vec<String>)> {
    let rows = db
        .query(
            "SELECT name, origin FROM pragma_index_list(?1)",
            &[table.into()],
        )
        .expect("index list");
    let mut out = Vec::new();
    for r in 0..rows.len() {
        let name: String = rows.get(r, 0).expect("name");
        let origin: String = rows.get(r, 1).expect("origin");
        let cols = db
            .query(
                "SELECT name FROM pragma_index_info(?1) ORDER BY seqno",
                &[name.clone().into()],
            )
            .expect("index info")
            .column::<String>(0)
            .expect("names");
        out.push((name, origin, cols));
    }
    out
}

#[test]
fn index_files_index_every_key() {
    let mut with = fresh(Indexes::With);
    let mut without = fresh(Indexes::Without);
    let mut explicit_seen = BTreeSet::new();
    for t in all_tables(&mut with) {
        let leads = index_leads(&mut with, &t);
        let cols = columns(&mut with, &t);
        // Primary key: a rowid alias (one INTEGER column) or an index the engine keeps.
        let mut pk: Vec<(i64, String, String)> = cols
            .iter()
            .filter(|c| c.2 > 0)
            .map(|c| (c.2, c.0.clone(), c.1.clone()))
            .collect();
        pk.sort();
        let pk_cols: Vec<String> = pk.iter().map(|p| p.1.clone()).collect();
        assert!(!pk.is_empty(), "{t} has no primary key");
        let rowid = pk.len() == 1 && pk[0].2 == "INTEGER";
        assert!(
            rowid || leads.iter().any(|(_, o, c)| o == "pk" && *c == pk_cols),
            "{t}: primary key {pk_cols:?} not indexed: {leads:?}"
        );
        // Every foreign-key column leads some index, with the index files.
        for fk in foreign_keys(&mut with, &t) {
            let covering: Vec<&(String, String, Vec<String>)> = leads
                .iter()
                .filter(|(_, _, c)| c.first() == Some(&fk.from))
                .collect();
            assert!(!covering.is_empty(), "{t}.{} has no index", fk.from);
            // Without them, only the engine's own key indexes remain.
            let has_own = covering.iter().any(|(_, o, _)| o != "c");
            let covered_without = index_leads(&mut without, &t)
                .iter()
                .any(|(_, _, c)| c.first() == Some(&fk.from));
            assert_eq!(covered_without, has_own, "{t}.{}", fk.from);
        }
        // No index file entry is redundant: each created index leads with a foreign-key
        // column that no key index already leads.
        let fk_cols: Vec<String> = foreign_keys(&mut with, &t)
            .into_iter()
            .map(|f| f.from)
            .collect();
        for (name, origin, c) in &leads {
            if origin != "c" {
                continue;
            }
            explicit_seen.insert(name.clone());
            let lead = &c[0];
            assert!(
                fk_cols.contains(lead),
                "{name} on {t}({lead}) is not a foreign key"
            );
            let dup = leads
                .iter()
                .any(|(n, o, c2)| n != name && o != "c" && c2.first() == Some(lead));
            assert!(!dup, "{name} duplicates a key index on {t}({lead})");
        }
    }
    assert_eq!(explicit_seen, ddl_indexes());
}

/// SQLite storage of amc_data: one row per frame × joint of a CMU-like skeleton
/// (31 joints: the root with 6 DOFs, the rest 0–3 rotations), measured from the page count.
#[test]
fn amc_data_storage_per_row() {
    for indexes in [Indexes::Without, Indexes::With] {
        let mut db = fresh(indexes);
        db.execute_batch(
            "INSERT INTO motion (id, name, file_type) VALUES (1, 'm', 'amc');
             INSERT INTO amc_file (id, motion_id, path, frame_count, frame_rate) VALUES (1, 1, 'm.amc', 2000, 120);",
        )
        .expect("parents");
        let dofs: Vec<usize> = (0..31)
            .map(|j| {
                if j == 0 {
                    6
                } else {
                    [3, 1, 2, 3, 0, 2, 1, 3][j % 8]
                }
            })
            .collect();
        for (j, _) in dofs.iter().enumerate() {
            db.execute(
                "INSERT INTO joints (id, name) VALUES (?1, ?2)",
                &[(j as i64 + 1).into(), format!("j{j}").into()],
            )
            .expect("joint");
        }
        let page =
            |db: &mut SqliteEngine| count(db, "PRAGMA page_count") * count(db, "PRAGMA page_size");
        let before = page(&mut db);
        let mut seed: u64 = 0x2545_F491_4F6C_DD1D;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 360.0 - 180.0
        };
        let frames = 2000;
        db.begin().expect("begin");
        for frame in 0..frames {
            for (j, &n) in dofs.iter().enumerate() {
                let mut v: Vec<Value> = vec![
                    Value::Integer(1),
                    Value::Integer(frame),
                    Value::Integer(j as i64 + 1),
                ];
                // tx ty tz for the root only, then rx ry rz.
                let trans = if n == 6 { 3 } else { 0 };
                let rot = n - trans;
                v.extend((0..3).map(|k| {
                    if k < trans {
                        Value::Real(next())
                    } else {
                        Value::Null
                    }
                }));
                v.extend((0..3).map(|k| {
                    if k < rot {
                        Value::Real(next())
                    } else {
                        Value::Null
                    }
                }));
                db.execute("INSERT INTO amc_data (amc_file_id, frame, joint_id, tx, ty, tz, rx, ry, rz) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)", &v)
                    .expect("row");
            }
        }
        db.commit().expect("commit");
        let rows = frames * dofs.len() as i64;
        assert_eq!(count(&mut db, "SELECT count(*) FROM amc_data"), rows);
        let per_row = (page(&mut db) - before) as f64 / rows as f64;
        let mean_dofs = dofs.iter().sum::<usize>() as f64 / dofs.len() as f64;
        println!(
            "amc_data {indexes:?}: {per_row:.1} bytes/row ({mean_dofs:.2} DOFs/row on average)"
        );
        // 3 varint keys + a 10-byte record header + 8 bytes per DOF, in a B-tree ~90 % full;
        // the joint index adds ~10 bytes a row.
        let bound = match indexes {
            Indexes::Without => 48.0,
            Indexes::With => 64.0,
        };
        assert!(per_row < bound, "{per_row} bytes/row");
    }
}
