//! The hierarchical keyword vocabulary of the annotations (`keywords.parent_id`).

use crate::engine::Engine;
use crate::error::{Error, Result};
use crate::value::{Rows, Value};

/// Bound on the depth the recursive queries follow, so that a cycle written into the
/// table by hand ends the query instead of running forever. The HDM05 hierarchy is three
/// levels deep.
const MAX_DEPTH: i64 = 64;

/// One keyword of a hierarchy query.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Keyword {
    /// `keywords.id`.
    pub id: i64,
    /// The keyword.
    pub keyword: String,
    /// Its parent's id, `None` at the top.
    pub parent_id: Option<i64>,
    /// Distance from the keyword the query started at (1 = child or parent).
    pub depth: i64,
}

fn keywords_of(rows: &Rows) -> Result<Vec<Keyword>> {
    (0..rows.len())
        .map(|r| {
            Ok(Keyword {
                id: rows.get(r, 0)?,
                keyword: rows.get(r, 1)?,
                parent_id: rows.get(r, 2)?,
                depth: rows.get(r, 3)?,
            })
        })
        .collect()
}

/// The id of `keyword`, if it exists.
pub fn keyword_id<E: Engine + ?Sized>(engine: &mut E, keyword: &str) -> Result<Option<i64>> {
    let rows = engine.query(
        "SELECT id FROM keywords WHERE keyword = ?1",
        &[keyword.into()],
    )?;
    if rows.is_empty() {
        Ok(None)
    } else {
        rows.get(0, 0).map(Some)
    }
}

/// Adds `keyword` under `parent` (or at the top with `None`) and returns its id. If it
/// exists already under the same parent, returns the existing id (so importers can call
/// it for every file); under another parent it is [`Error::KeywordConflict`]. A parent
/// that does not exist is [`Error::NoSuchKeyword`].
pub fn insert_keyword<E: Engine + ?Sized>(
    engine: &mut E,
    keyword: &str,
    parent: Option<&str>,
) -> Result<i64> {
    let parent_id = match parent {
        Some(p) => Some(keyword_id(engine, p)?.ok_or_else(|| Error::NoSuchKeyword(p.to_owned()))?),
        None => None,
    };
    let existing = engine.query(
        "SELECT k.id, k.parent_id, p.keyword FROM keywords k \
         LEFT JOIN keywords p ON p.id = k.parent_id WHERE k.keyword = ?1",
        &[keyword.into()],
    )?;
    if !existing.is_empty() {
        let id: i64 = existing.get(0, 0)?;
        let existing_parent: Option<i64> = existing.get(0, 1)?;
        if existing_parent == parent_id {
            return Ok(id);
        }
        let name =
            |p: Option<String>| p.map_or_else(|| "no parent".to_owned(), |p| format!("`{p}`"));
        return Err(Error::KeywordConflict {
            keyword: keyword.to_owned(),
            existing: name(existing.get(0, 2)?),
            requested: name(parent.map(str::to_owned)),
        });
    }
    let rows = engine.query(
        "INSERT INTO keywords (keyword, parent_id) VALUES (?1, ?2) RETURNING id",
        &[keyword.into(), Value::from(parent_id)],
    )?;
    rows.get(0, 0)
}

/// Every keyword below `keyword` (children, grandchildren, …), nearest first, then by
/// name. [`Error::NoSuchKeyword`] if `keyword` does not exist.
pub fn descendants<E: Engine + ?Sized>(engine: &mut E, keyword: &str) -> Result<Vec<Keyword>> {
    if keyword_id(engine, keyword)?.is_none() {
        return Err(Error::NoSuchKeyword(keyword.to_owned()));
    }
    let rows = engine.query(
        "WITH RECURSIVE below (id, keyword, parent_id, depth) AS ( \
             SELECT id, keyword, parent_id, 0 FROM keywords WHERE keyword = ?1 \
             UNION ALL \
             SELECT k.id, k.keyword, k.parent_id, b.depth + 1 \
             FROM keywords k JOIN below b ON k.parent_id = b.id \
             WHERE b.depth < ?2 \
         ) \
         SELECT id, keyword, parent_id, depth FROM below WHERE depth > 0 \
         ORDER BY depth, keyword",
        &[keyword.into(), MAX_DEPTH.into()],
    )?;
    keywords_of(&rows)
}

/// The keywords above `keyword`: its parent first, the top of its hierarchy last.
/// [`Error::NoSuchKeyword`] if `keyword` does not exist.
pub fn ancestors<E: Engine + ?Sized>(engine: &mut E, keyword: &str) -> Result<Vec<Keyword>> {
    if keyword_id(engine, keyword)?.is_none() {
        return Err(Error::NoSuchKeyword(keyword.to_owned()));
    }
    let rows = engine.query(
        "WITH RECURSIVE above (id, keyword, parent_id, depth) AS ( \
             SELECT id, keyword, parent_id, 0 FROM keywords WHERE keyword = ?1 \
             UNION ALL \
             SELECT k.id, k.keyword, k.parent_id, a.depth + 1 \
             FROM keywords k JOIN above a ON k.id = a.parent_id \
             WHERE a.depth < ?2 \
         ) \
         SELECT id, keyword, parent_id, depth FROM above WHERE depth > 0 ORDER BY depth",
        &[keyword.into(), MAX_DEPTH.into()],
    )?;
    keywords_of(&rows)
}
