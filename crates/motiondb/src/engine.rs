//! The SQL-engine trait every database backend implements.

use crate::dialect::Dialect;
use crate::error::Result;
use crate::value::{Rows, Value};

/// An SQL database connection: rusqlite natively ([`crate::SqliteEngine`]), sql.js in the
/// browser (the wasm crate), a PostgreSQL client later.
///
/// Statements are SQLite-dialect text with numbered placeholders `?1`, `?2`, … bound
/// from `params` in order; an engine for another dialect translates the placeholders.
/// Methods take `&mut self`: a connection runs one statement at a time.
pub trait Engine {
    /// The dialect this engine speaks, used to pick the schema text.
    fn dialect(&self) -> Dialect;

    /// Runs a batch of `;`-separated statements without parameters.
    fn execute_batch(&mut self, sql: &str) -> Result<()>;

    /// Runs one statement with bound parameters; returns the number of rows changed.
    fn execute(&mut self, sql: &str, params: &[Value]) -> Result<u64>;

    /// Runs one query with bound parameters and returns all its rows.
    fn query(&mut self, sql: &str, params: &[Value]) -> Result<Rows>;

    /// Starts a transaction.
    fn begin(&mut self) -> Result<()> {
        self.execute_batch("BEGIN")
    }

    /// Commits the transaction [`Engine::begin`] started.
    fn commit(&mut self) -> Result<()> {
        self.execute_batch("COMMIT")
    }

    /// Rolls back the transaction [`Engine::begin`] started.
    fn rollback(&mut self) -> Result<()> {
        self.execute_batch("ROLLBACK")
    }
}

/// Runs `f` in a transaction: commits when it returns `Ok`, rolls back (and returns the
/// first error) when it returns `Err`, so a failed unit of work leaves nothing behind.
pub fn transaction<E, T, F>(engine: &mut E, f: F) -> Result<T>
where
    E: Engine + ?Sized,
    F: FnOnce(&mut E) -> Result<T>,
{
    engine.begin()?;
    match f(engine) {
        Ok(v) => {
            engine.commit()?;
            Ok(v)
        }
        Err(e) => {
            // The original error is the one worth reporting; a failed rollback means the
            // connection is already outside the transaction.
            let _ = engine.rollback();
            Err(e)
        }
    }
}
