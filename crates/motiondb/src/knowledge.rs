//! Motion knowledge bases (`schema/013_knowledge_base.sql`): what the reconstruction
//! crate builds from a selection of skeletal takes, stored whole as bytes beside the
//! query, parameters and takes it came from; and the skeletal takes a user's query
//! selects ([`skeletal_takes_of_query`]), the input of such a build.
//!
//! The bytes are opaque here: their layout belongs to the crate that writes them
//! (`format_version` says which). A knowledge base is derived data, rebuildable from its
//! takes and `params_json`.

use crate::engine::{transaction, Engine};
use crate::error::{Error, Result};
use crate::frames::FRAME_TABLES;
use crate::playback::SKELETAL_TABLES;
use crate::value::{Rows, Value};
use std::collections::{HashMap, HashSet};

/// One take that went into a knowledge base (a `knowledge_base_motion` row).
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "camelCase")]
pub struct KnowledgeBaseTake {
    /// The take's `motion`.
    pub motion_id: i64,
    /// The take's `<sensor>_file` table: `amc_file` or `bvh_file` for skeletal takes.
    pub file_table: String,
    /// Row id in `file_table`.
    pub file_id: i64,
    /// Frames of the take that went in.
    pub frames: i64,
}

/// A knowledge base to store with [`put_knowledge_base`].
#[derive(Debug, Clone, PartialEq)]
pub struct KnowledgeBaseRecord {
    /// Unique name; storing another base under it replaces that one.
    pub name: String,
    /// The SQL that selected the motions, if any.
    pub query: Option<String>,
    /// The build parameters, a JSON text (checked to parse).
    pub params_json: String,
    /// Frame rate of the base's frames, Hz (> 0).
    pub rate_hz: f64,
    /// Frames in the base (≥ 0).
    pub frame_count: i64,
    /// Clips in the base (≥ 0).
    pub clip_count: i64,
    /// Whether mirrored copies of the takes were added.
    pub mirrored: bool,
    /// The layout version of `bytes`.
    pub format_version: i64,
    /// When it was built, ISO 8601 (the caller's clock: this crate reads none).
    pub created: String,
    /// How long the build took, milliseconds.
    pub build_ms: Option<f64>,
    /// The takes that went in (each once).
    pub takes: Vec<KnowledgeBaseTake>,
    /// The serialised knowledge base.
    pub bytes: Vec<u8>,
}

/// A stored knowledge base without its bytes ([`knowledge_bases`]).
#[derive(Debug, Clone, PartialEq)]
pub struct KnowledgeBaseInfo {
    /// Row id in `knowledge_base`.
    pub id: i64,
    /// Unique name.
    pub name: String,
    /// The SQL that selected the motions, if any.
    pub query: Option<String>,
    /// The build parameters, a JSON text.
    pub params_json: String,
    /// Frame rate, Hz.
    pub rate_hz: f64,
    /// Frames in the base.
    pub frame_count: i64,
    /// Clips in the base.
    pub clip_count: i64,
    /// Whether mirrored copies were added.
    pub mirrored: bool,
    /// The layout version of the bytes.
    pub format_version: i64,
    /// When it was built, ISO 8601.
    pub created: String,
    /// How long the build took, milliseconds.
    pub build_ms: Option<f64>,
    /// Length of the stored bytes.
    pub bytes_len: i64,
}

/// A skeletal take selected by a query ([`skeletal_takes_of_query`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TakeRef {
    /// The take's `motion`.
    pub motion_id: i64,
    /// `amc_file` or `bvh_file` (one of [`SKELETAL_TABLES`]).
    pub file_table: &'static str,
    /// Row id in `file_table`.
    pub file_id: i64,
    /// `motion.name`.
    pub name: String,
    /// The motion's actor (`actors` through `actors_motion`, the lowest id), else its
    /// animal (`animal` through `animal_motion`), else `None`.
    pub actor: Option<String>,
    /// The take's `frame_count`.
    pub frames: i64,
    /// The take's `frame_rate`, Hz.
    pub rate_hz: f64,
}

impl TakeRef {
    /// The take as a [`KnowledgeBaseTake`] with all its frames.
    pub fn kb_take(&self) -> KnowledgeBaseTake {
        KnowledgeBaseTake {
            motion_id: self.motion_id,
            file_table: self.file_table.to_owned(),
            file_id: self.file_id,
            frames: self.frames,
        }
    }
}

/// What a query selects ([`skeletal_takes_of_query`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct QueryTakes {
    /// The motions' skeletal takes: motions in the order the query first gives them,
    /// within a motion the tables in [`SKELETAL_TABLES`] order, then by row id.
    pub takes: Vec<TakeRef>,
    /// Every distinct motion id of the result, in first-seen order.
    pub motion_ids: Vec<i64>,
    /// The motions among them that have no skeletal take (a C3D, TRC or IMU only), in
    /// the same order; they add nothing to `takes`.
    pub skipped_motion_ids: Vec<i64>,
}

/// Ids bound per `IN (…)` list: below the 999 variables of older SQLite builds.
const CHUNK: usize = 500;

fn invalid(name: &str, message: impl std::fmt::Display) -> Error {
    Error::KnowledgeBase(format!("knowledge base `{name}`: {message}"))
}

fn check_record(e: &mut (impl Engine + ?Sized), r: &KnowledgeBaseRecord) -> Result<()> {
    let name = r.name.as_str();
    if name.trim().is_empty() {
        return Err(Error::KnowledgeBase(
            "a knowledge base needs a non-empty name".to_owned(),
        ));
    }
    if let Err(err) = serde_json::from_str::<serde_json::Value>(&r.params_json) {
        return Err(invalid(name, format!("params_json is not JSON: {err}")));
    }
    if !(r.rate_hz.is_finite() && r.rate_hz > 0.0) {
        return Err(invalid(
            name,
            format!("rate_hz must be positive, is {}", r.rate_hz),
        ));
    }
    for (what, v) in [("frame_count", r.frame_count), ("clip_count", r.clip_count)] {
        if v < 0 {
            return Err(invalid(name, format!("{what} must be ≥ 0, is {v}")));
        }
    }
    if let Some(ms) = r.build_ms {
        if !(ms.is_finite() && ms >= 0.0) {
            return Err(invalid(name, format!("build_ms must be ≥ 0, is {ms}")));
        }
    }
    let mut seen = HashSet::new();
    for t in &r.takes {
        let take = format!("{} {} (motion {})", t.file_table, t.file_id, t.motion_id);
        if !FRAME_TABLES.contains(&t.file_table.as_str()) {
            return Err(invalid(
                name,
                format!(
                    "take {take}: no take table '{}' (one of {})",
                    t.file_table,
                    FRAME_TABLES.join(", ")
                ),
            ));
        }
        if t.frames < 0 {
            return Err(invalid(
                name,
                format!("take {take}: frames must be ≥ 0, is {}", t.frames),
            ));
        }
        if !seen.insert((t.motion_id, t.file_table.as_str(), t.file_id)) {
            return Err(invalid(name, format!("take {take} is listed twice")));
        }
        // file_table is one of FRAME_TABLES, so the text is a known table name.
        let owner = e.query(
            &format!("SELECT motion_id FROM {} WHERE id = ?1", t.file_table),
            &[t.file_id.into()],
        )?;
        match owner.rows.first().map(|row| &row[0]) {
            None => {
                return Err(invalid(
                    name,
                    format!("take {take}: no row {} in {}", t.file_id, t.file_table),
                ))
            }
            Some(Value::Integer(m)) if *m == t.motion_id => {}
            Some(other) => {
                return Err(invalid(
                    name,
                    format!(
                        "take {take}: {} {} belongs to motion {}",
                        t.file_table,
                        t.file_id,
                        match other {
                            Value::Integer(m) => m.to_string(),
                            v => v.type_name().to_owned(),
                        }
                    ),
                ))
            }
        }
    }
    Ok(())
}

fn id_of_name<E: Engine + ?Sized>(e: &mut E, name: &str) -> Result<Option<i64>> {
    let rows = e.query(
        "SELECT id FROM knowledge_base WHERE name = ?1",
        &[name.into()],
    )?;
    if rows.is_empty() {
        Ok(None)
    } else {
        rows.get(0, 0).map(Some)
    }
}

fn delete_by_id<E: Engine + ?Sized>(e: &mut E, id: i64) -> Result<()> {
    e.execute(
        "DELETE FROM knowledge_base_motion WHERE kb_id = ?1",
        &[id.into()],
    )?;
    e.execute("DELETE FROM knowledge_base WHERE id = ?1", &[id.into()])?;
    Ok(())
}

/// Stores `record` and its takes in one transaction (so call it outside one), replacing
/// the base of the same name and its take rows if there is one; returns the new row id.
/// The record is checked first: a name, `params_json` that parses, `rate_hz` > 0, counts
/// ≥ 0, and each take once, in a `<sensor>_file` table, belonging to its motion.
pub fn put_knowledge_base<E: Engine + ?Sized>(
    e: &mut E,
    record: &KnowledgeBaseRecord,
) -> Result<i64> {
    transaction(e, |e| {
        check_record(e, record)?;
        if let Some(old) = id_of_name(e, &record.name)? {
            delete_by_id(e, old)?;
        }
        let rows = e.query(
            "INSERT INTO knowledge_base (name, query, params_json, rate_hz, frame_count, \
             clip_count, mirrored, format_version, created, build_ms, bytes) \
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11) RETURNING id",
            &[
                record.name.as_str().into(),
                record.query.clone().into(),
                record.params_json.as_str().into(),
                record.rate_hz.into(),
                record.frame_count.into(),
                record.clip_count.into(),
                record.mirrored.into(),
                record.format_version.into(),
                record.created.as_str().into(),
                record.build_ms.into(),
                Value::Blob(record.bytes.clone()),
            ],
        )?;
        let id: i64 = rows.get(0, 0)?;
        if !record.takes.is_empty() {
            let params: Vec<Value> = record
                .takes
                .iter()
                .flat_map(|t| {
                    [
                        id.into(),
                        t.motion_id.into(),
                        t.file_table.as_str().into(),
                        t.file_id.into(),
                        t.frames.into(),
                    ]
                })
                .collect();
            e.insert_rows(
                "INSERT INTO knowledge_base_motion (kb_id, motion_id, file_table, file_id, frames) \
                 VALUES (?1, ?2, ?3, ?4, ?5)",
                5,
                &params,
            )?;
        }
        Ok(id)
    })
}

fn info_of(rows: &Rows, r: usize) -> Result<KnowledgeBaseInfo> {
    Ok(KnowledgeBaseInfo {
        id: rows.get(r, 0)?,
        name: rows.get(r, 1)?,
        query: rows.get(r, 2)?,
        params_json: rows.get(r, 3)?,
        rate_hz: rows.get(r, 4)?,
        frame_count: rows.get(r, 5)?,
        clip_count: rows.get(r, 6)?,
        mirrored: rows.get(r, 7)?,
        format_version: rows.get(r, 8)?,
        created: rows.get(r, 9)?,
        build_ms: rows.get(r, 10)?,
        bytes_len: rows.get(r, 11)?,
    })
}

/// Every stored knowledge base without its bytes, ordered by name (byte order, the same
/// on every engine).
pub fn knowledge_bases<E: Engine + ?Sized>(e: &mut E) -> Result<Vec<KnowledgeBaseInfo>> {
    let rows = e.query(
        "SELECT id, name, query, params_json, rate_hz, frame_count, clip_count, mirrored, \
         format_version, created, build_ms, length(bytes) FROM knowledge_base ORDER BY name",
        &[],
    )?;
    let mut out = (0..rows.len())
        .map(|r| info_of(&rows, r))
        .collect::<Result<Vec<_>>>()?;
    out.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(out)
}

/// The takes of knowledge base `kb_id`, ordered by motion, table and row id (the table
/// keeps no order of its own); empty for an unknown id.
pub fn knowledge_base_takes<E: Engine + ?Sized>(
    e: &mut E,
    kb_id: i64,
) -> Result<Vec<KnowledgeBaseTake>> {
    let rows = e.query(
        "SELECT motion_id, file_table, file_id, frames FROM knowledge_base_motion \
         WHERE kb_id = ?1 ORDER BY motion_id, file_table, file_id",
        &[kb_id.into()],
    )?;
    let mut out = (0..rows.len())
        .map(|r| {
            Ok(KnowledgeBaseTake {
                motion_id: rows.get(r, 0)?,
                file_table: rows.get(r, 1)?,
                file_id: rows.get(r, 2)?,
                frames: rows.get(r, 3)?,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    out.sort();
    Ok(out)
}

/// The names of the stored knowledge bases, sorted.
fn names<E: Engine + ?Sized>(e: &mut E) -> Result<Vec<String>> {
    let mut names = e
        .query("SELECT name FROM knowledge_base", &[])?
        .column::<String>(0)?;
    names.sort();
    Ok(names)
}

/// The bytes of knowledge base `name`; [`Error::NoSuchKnowledgeBase`] (naming it and
/// listing the stored names) when there is none.
pub fn knowledge_base_bytes<E: Engine + ?Sized>(e: &mut E, name: &str) -> Result<Vec<u8>> {
    let rows = e.query(
        "SELECT bytes FROM knowledge_base WHERE name = ?1",
        &[name.into()],
    )?;
    match rows
        .rows
        .into_iter()
        .next()
        .and_then(|r| r.into_iter().next())
    {
        Some(Value::Blob(bytes)) => Ok(bytes),
        Some(other) => Err(Error::Type {
            column: 0,
            name: "bytes".to_owned(),
            expected: "Vec<u8>",
            found: other.type_name(),
        }),
        None => Err(Error::NoSuchKnowledgeBase {
            name: name.to_owned(),
            existing: names(e)?,
        }),
    }
}

/// Deletes knowledge base `name` and its take rows in one transaction (so call it outside
/// one); `false` when there was none.
pub fn delete_knowledge_base<E: Engine + ?Sized>(e: &mut E, name: &str) -> Result<bool> {
    transaction(e, |e| match id_of_name(e, name)? {
        Some(id) => delete_by_id(e, id).map(|()| true),
        None => Ok(false),
    })
}

/// `?1, ?2, …, ?n`.
fn placeholders(n: usize) -> String {
    (1..=n)
        .map(|i| format!("?{i}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The integer ids of a result cell: integers, and integral reals (as a JS number would
/// count them); anything else (NULL, text) is not an id.
fn id_of(v: &Value) -> Option<i64> {
    match v {
        Value::Integer(i) => Some(*i),
        #[allow(clippy::cast_possible_truncation)]
        Value::Real(x) if x.fract() == 0.0 && x.abs() < 9.0e15 => Some(*x as i64),
        _ => None,
    }
}

/// The skeletal takes of the motions a query selects — the rules of the player's
/// "motion ids of a console query" (`web/src/worker/player.js`, `motionIdsOf`):
///
/// - `sql` is one statement (a trailing `;` is allowed), run as given, without
///   parameters; an engine error comes back as [`Error::Sql`] with its message and the
///   statement.
/// - The motion ids are the result's `motion_id` column, or its `id` column when there
///   is none (names compared ignoring ASCII case; the first such column); a result with
///   neither is an [`Error::Query`] naming the columns it has. Cells that are not
///   integers (NULL, text) are ignored; ids are de-duplicated in first-seen order.
/// - A result with no ids, or with ids that are not in `motion`, is an [`Error::Query`].
/// - Every `amc_file` / `bvh_file` take of each motion is listed; motions with none are
///   listed in [`QueryTakes::skipped_motion_ids`].
pub fn skeletal_takes_of_query<E: Engine + ?Sized>(e: &mut E, sql: &str) -> Result<QueryTakes> {
    let mut text = sql.trim();
    while let Some(rest) = text.strip_suffix(';') {
        text = rest.trim_end();
    }
    if text.is_empty() {
        return Err(Error::Query("the motion query is empty".to_owned()));
    }
    let result = e.query(text, &[])?;
    if result.columns.is_empty() {
        return Err(Error::Query(
            "the motion query returns no columns: a SELECT with a motion_id or id column is needed"
                .to_owned(),
        ));
    }
    let find = |name: &str| {
        result
            .columns
            .iter()
            .position(|c| c.eq_ignore_ascii_case(name))
    };
    let Some(col) = find("motion_id").or_else(|| find("id")) else {
        return Err(Error::Query(format!(
            "the motion query's result has no motion_id or id column (columns: {})",
            result.columns.join(", ")
        )));
    };
    let mut seen = HashSet::new();
    let motion_ids: Vec<i64> = result
        .rows
        .iter()
        .filter_map(|row| row.get(col).and_then(id_of))
        .filter(|id| seen.insert(*id))
        .collect();
    if motion_ids.is_empty() {
        return Err(Error::Query(format!(
            "the motion query selects no motions: its {} column holds no integer ids ({} rows)",
            result.columns[col],
            result.len()
        )));
    }

    // Name and actor of each motion; ids missing here are not motions.
    let mut motions: HashMap<i64, (String, Option<String>)> = HashMap::new();
    for chunk in motion_ids.chunks(CHUNK) {
        let rows = e.query(
            &format!(
                "SELECT m.id, m.name, COALESCE(\
                 (SELECT a.name FROM actors_motion am JOIN actors a ON a.id = am.actors_id \
                  WHERE am.motion_id = m.id ORDER BY a.id LIMIT 1), \
                 (SELECT an.name FROM animal_motion x JOIN animal an ON an.id = x.animal_id \
                  WHERE x.motion_id = m.id ORDER BY an.id LIMIT 1)) \
                 FROM motion m WHERE m.id IN ({})",
                placeholders(chunk.len())
            ),
            &chunk.iter().map(|&i| i.into()).collect::<Vec<Value>>(),
        )?;
        for r in 0..rows.len() {
            motions.insert(rows.get(r, 0)?, (rows.get(r, 1)?, rows.get(r, 2)?));
        }
    }
    let unknown: Vec<i64> = motion_ids
        .iter()
        .copied()
        .filter(|id| !motions.contains_key(id))
        .collect();
    if !unknown.is_empty() {
        let shown: Vec<String> = unknown.iter().take(5).map(i64::to_string).collect();
        let more = if unknown.len() > 5 {
            format!(" (and {} more)", unknown.len() - 5)
        } else {
            String::new()
        };
        return Err(Error::Query(format!(
            "the motion query's {} {}{more} {} not in table motion",
            result.columns[col],
            shown.join(", "),
            if unknown.len() == 1 { "is" } else { "are" }
        )));
    }

    // Takes per motion, in SKELETAL_TABLES order, each table by row id.
    let mut by_motion: HashMap<i64, Vec<(&'static str, i64, i64, f64)>> = HashMap::new();
    for &table in SKELETAL_TABLES {
        for chunk in motion_ids.chunks(CHUNK) {
            let rows = e.query(
                &format!(
                    "SELECT motion_id, id, frame_count, frame_rate FROM {table} \
                     WHERE motion_id IN ({}) ORDER BY id",
                    placeholders(chunk.len())
                ),
                &chunk.iter().map(|&i| i.into()).collect::<Vec<Value>>(),
            )?;
            for r in 0..rows.len() {
                by_motion.entry(rows.get(r, 0)?).or_default().push((
                    table,
                    rows.get(r, 1)?,
                    rows.get(r, 2)?,
                    rows.get(r, 3)?,
                ));
            }
        }
    }
    let mut out = QueryTakes {
        motion_ids: motion_ids.clone(),
        ..QueryTakes::default()
    };
    for id in motion_ids {
        let (name, actor) = &motions[&id];
        match by_motion.get(&id) {
            Some(takes) => {
                out.takes
                    .extend(
                        takes
                            .iter()
                            .map(|&(file_table, file_id, frames, rate_hz)| TakeRef {
                                motion_id: id,
                                file_table,
                                file_id,
                                name: name.clone(),
                                actor: actor.clone(),
                                frames,
                                rate_hz,
                            }),
                    )
            }
            None => out.skipped_motion_ids.push(id),
        }
    }
    Ok(out)
}

/// The keywords whose annotations say a foot is on the ground, `[left, right]` (the demo
/// image's, and what an importer of contact labels should use).
pub const FOOT_CONTACT_KEYWORDS: [&str; 2] = ["left foot contact", "right foot contact"];

/// Per-frame foot-contact labels of a motion from its annotations: frame `f` of foot `s`
/// is on the ground when an annotation of [`FOOT_CONTACT_KEYWORDS`]`[s]` spans it
/// (`startframe..=endframe`, in the take's frames). `None` when the motion has no such
/// annotation, so the caller labels the contacts from the kinematics instead.
pub fn foot_contact_labels<E: Engine + ?Sized>(
    e: &mut E,
    motion_id: i64,
    frames: usize,
) -> Result<Option<Vec<[bool; 2]>>> {
    let rows = e.query(
        "SELECT k.keyword, a.startframe, a.endframe FROM annotations a \
         JOIN keywords k ON k.id = a.keyword_id \
         WHERE a.motion_id = ?1 AND k.keyword IN (?2, ?3) ORDER BY a.id",
        &[
            motion_id.into(),
            FOOT_CONTACT_KEYWORDS[0].into(),
            FOOT_CONTACT_KEYWORDS[1].into(),
        ],
    )?;
    if rows.is_empty() {
        return Ok(None);
    }
    let mut out = vec![[false; 2]; frames];
    for r in 0..rows.len() {
        let keyword: String = rows.get(r, 0)?;
        let (start, end): (i64, i64) = (rows.get(r, 1)?, rows.get(r, 2)?);
        let side = usize::from(keyword == FOOT_CONTACT_KEYWORDS[1]);
        let (a, b) = (start.max(0) as usize, (end.max(-1) + 1) as usize);
        for f in out.iter_mut().take(b.min(frames)).skip(a) {
            f[side] = true;
        }
    }
    Ok(Some(out))
}
