//! The rusqlite engine: typed values both ways, errors, transactions.
#![cfg(feature = "native")]

use fewimu_motiondb::{transaction, Engine, Error, SqliteEngine, Value};

#[test]
fn values_round_trip() {
    let mut db = SqliteEngine::open_in_memory().expect("opens");
    db.execute_batch("CREATE TABLE t (a INTEGER, b REAL, c TEXT, d BLOB, e INTEGER)")
        .expect("table");
    let n = db
        .execute(
            "INSERT INTO t VALUES (?1, ?2, ?3, ?4, ?5)",
            &[
                42i64.into(),
                0.25f64.into(),
                "Grüße".into(),
                vec![0u8, 255].into(),
                Value::from(None::<i64>),
            ],
        )
        .expect("insert");
    assert_eq!(n, 1);
    let rows = db
        .query(
            "SELECT a, b, c, d, e, b * 4 AS four FROM t WHERE a = ?1",
            &[42i64.into()],
        )
        .expect("q");
    assert_eq!(rows.columns, ["a", "b", "c", "d", "e", "four"]);
    assert_eq!(rows.get::<i64>(0, 0).expect("a"), 42);
    assert_eq!(rows.get::<f64>(0, 1).expect("b"), 0.25);
    assert_eq!(rows.get::<String>(0, 2).expect("c"), "Grüße");
    assert_eq!(rows.get::<Vec<u8>>(0, 3).expect("d"), [0, 255]);
    assert_eq!(rows.get::<Option<i64>>(0, 4).expect("e"), None);
    // An integral REAL may come back as an integer; f64 accepts both.
    assert_eq!(rows.get::<f64>(0, 5).expect("four"), 1.0);
    let e = rows.get::<i64>(0, 2).expect_err("text is not i64");
    assert_eq!(e.to_string(), "column 2 (c): expected i64, found TEXT");
    assert!(matches!(
        rows.get::<i64>(1, 0),
        Err(Error::OutOfRange { what: "row", .. })
    ));
    assert!(matches!(
        rows.get::<i64>(0, 9),
        Err(Error::OutOfRange { what: "column", .. })
    ));
}

#[test]
fn sql_errors_name_the_statement() {
    let mut db = SqliteEngine::open_in_memory().expect("opens");
    let e = db.query("SELEC 1", &[]).expect_err("syntax");
    let msg = e.to_string();
    assert!(
        msg.contains("syntax error") && msg.contains("`SELEC 1`"),
        "{msg}"
    );
}

#[test]
fn transactions_commit_or_roll_back() {
    let mut db = SqliteEngine::open_in_memory().expect("opens");
    db.execute_batch("CREATE TABLE t (x INTEGER NOT NULL)")
        .expect("table");
    transaction(&mut db, |db| {
        db.execute("INSERT INTO t VALUES (?1)", &[1i64.into()])
    })
    .expect("commits");
    let e = transaction(&mut db, |db| {
        db.execute("INSERT INTO t VALUES (?1)", &[2i64.into()])?;
        db.execute("INSERT INTO t VALUES (?1)", &[Value::Null])
    })
    .expect_err("NOT NULL");
    assert!(e.to_string().contains("NOT NULL constraint failed"), "{e}");
    let rows = db.query("SELECT x FROM t", &[]).expect("q");
    assert_eq!(
        rows.column::<i64>(0).expect("x"),
        [1],
        "the failed transaction left nothing behind"
    );
    // Works through a trait object too.
    let dynamic: &mut dyn Engine = &mut db;
    transaction(dynamic, |db| db.execute("INSERT INTO t VALUES (3)", &[])).expect("dyn");
}
