//! The rusqlite engine (feature `native`).

use rusqlite::types::{Assign, ValueRef};
use rusqlite::{params_from_iter, Connection, ToSql};

use crate::dialect::Dialect;
use crate::engine::Engine;
use crate::error::{Error, Result};
use crate::value::{Rows, Value};

/// A SQLite connection through rusqlite (bundled SQLite). Statements are prepared once
/// and cached, so a statement run per row of a bulk insert is parsed only once.
#[derive(Debug)]
pub struct SqliteEngine {
    conn: Connection,
}

fn sql_error(e: rusqlite::Error, sql: &str) -> Error {
    Error::sql(e.to_string(), sql)
}

impl SqliteEngine {
    /// A fresh in-memory database with foreign keys enforced.
    pub fn open_in_memory() -> Result<Self> {
        let conn = Connection::open_in_memory().map_err(|e| sql_error(e, ":memory:"))?;
        Self::from_connection(conn)
    }

    /// Wraps an open connection (the CLI opens files) and turns on foreign-key
    /// enforcement, which SQLite leaves off by default.
    pub fn from_connection(conn: Connection) -> Result<Self> {
        const FK: &str = "PRAGMA foreign_keys = ON";
        conn.execute_batch(FK).map_err(|e| sql_error(e, FK))?;
        Ok(Self { conn })
    }

    /// The underlying connection.
    pub fn connection(&self) -> &Connection {
        &self.conn
    }

    /// The underlying connection, mutably.
    pub fn connection_mut(&mut self) -> &mut Connection {
        &mut self.conn
    }

    /// Gives the connection back.
    pub fn into_inner(self) -> Connection {
        self.conn
    }
}

impl ToSql for Value {
    fn to_sql(&self, a: Assign<'_>) -> rusqlite::Result<()> {
        let v = match self {
            Value::Null => ValueRef::Null,
            Value::Integer(i) => ValueRef::Integer(*i),
            Value::Real(x) => ValueRef::Real(*x),
            Value::Text(s) => ValueRef::Text(s.as_bytes()),
            Value::Blob(b) => ValueRef::Blob(b),
        };
        v.to_sql(a)
    }
}

fn value_of(v: ValueRef<'_>) -> Value {
    match v {
        ValueRef::Null => Value::Null,
        ValueRef::Integer(i) => Value::Integer(i),
        ValueRef::Real(x) => Value::Real(x),
        ValueRef::Text(t) => Value::Text(String::from_utf8_lossy(t).into_owned()),
        ValueRef::Blob(b) => Value::Blob(b.to_vec()),
    }
}

impl Engine for SqliteEngine {
    fn dialect(&self) -> Dialect {
        Dialect::Sqlite
    }

    fn execute_batch(&mut self, sql: &str) -> Result<()> {
        self.conn.execute_batch(sql).map_err(|e| sql_error(e, sql))
    }

    fn execute(&mut self, sql: &str, params: &[Value]) -> Result<u64> {
        let mut stmt = self
            .conn
            .prepare_cached(sql)
            .map_err(|e| sql_error(e, sql))?;
        let n = stmt
            .execute(params_from_iter(params))
            .map_err(|e| sql_error(e, sql))?;
        Ok(n as u64)
    }

    fn query(&mut self, sql: &str, params: &[Value]) -> Result<Rows> {
        let mut stmt = self
            .conn
            .prepare_cached(sql)
            .map_err(|e| sql_error(e, sql))?;
        let columns: Vec<String> = stmt.column_names().map(str::to_owned).collect();
        let n = columns.len();
        let mut rows = Vec::new();
        let mut cursor = stmt
            .query(params_from_iter(params))
            .map_err(|e| sql_error(e, sql))?;
        while let Some(row) = cursor.next().map_err(|e| sql_error(e, sql))? {
            let values = (0..n)
                .map(|c| row.get_ref(c).map(value_of))
                .collect::<rusqlite::Result<Vec<_>>>()
                .map_err(|e| sql_error(e, sql))?;
            rows.push(values);
        }
        Ok(Rows { columns, rows })
    }
}
