//! The motion library: what the player's search offers and finds, a motion's takes,
//! sensors and annotations for playback, and the skeletal motions a reconstruction can
//! test on. Every view asks here instead of writing its own SQL.

use crate::engine::{has_table, Engine};
use crate::error::{Error, Result};
use crate::value::{Rows, Value};
use serde::Serialize;

/// Most motions one search lists; more are counted.
pub const SEARCH_LIMIT: usize = 500;

/// A keyword with its parent and how many motions are annotated with it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeywordCount {
    /// The keyword.
    pub keyword: String,
    /// Its parent, if any.
    pub parent: Option<String>,
    /// Motions annotated with it (not counting those below it).
    pub motions: i64,
}

/// What the search form offers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SearchOptions {
    /// Human actors and animals, by name.
    pub actors: Vec<String>,
    /// Every keyword, by name.
    pub keywords: Vec<KeywordCount>,
    /// Every motion source.
    pub sources: Vec<String>,
}

/// The search form's criteria; each one given must match.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MotionSearch {
    /// A human actor's or an animal's name.
    pub actor: Option<String>,
    /// A keyword: motions annotated with it or any keyword below it.
    pub event: Option<String>,
    /// The motion's source.
    pub source: Option<String>,
    /// The take number of the name ([`motion_number`]).
    pub number: Option<i64>,
}

/// A motion a search found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FoundMotion {
    /// `motion.id`.
    pub id: i64,
    /// `motion.name`.
    pub name: String,
    /// `motion.source`.
    pub source: Option<String>,
    /// `motion.file_type`.
    pub file_type: Option<String>,
    /// `motion.synthesized` (0 or 1).
    pub synthesized: Option<i64>,
    /// Its actors and animals, `, `-separated.
    pub actors: Option<String>,
    /// Its keywords, `, `-separated.
    pub keywords: Option<String>,
    /// Its take formats (`amc bvh c3d trc imu xsens`), space-separated.
    pub takes: Option<String>,
    /// `frames @ rate` of its first skeletal or marker take.
    pub frames_at_hz: Option<String>,
    /// The number in its name.
    pub number: Option<i64>,
    /// Whether it has a skeletal or marker take the player shows.
    pub playable: bool,
}

/// A search's result: the first [`SEARCH_LIMIT`] motions of `total`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SearchResult {
    /// The motions, by name.
    pub motions: Vec<FoundMotion>,
    /// How many matched.
    pub total: usize,
    /// [`SEARCH_LIMIT`].
    pub limit: usize,
}

/// The number in a take's name: HDM05 `HDM_bd_throwBasketball_001_120` → 1 and
/// `HDM_dg_06-03_03_120` → 3 (the last number is the frame rate), CMU `02_01` → 1, the
/// dogs' `D1_001_KAN01_001` → 1; `None` when the name has none.
pub fn motion_number(name: &str) -> Option<i64> {
    let parts: Vec<&str> = name.split('_').collect();
    let number = |s: &str| -> Option<i64> {
        (!s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()))
            .then(|| s.parse().ok())
            .flatten()
    };
    let n = parts.len();
    // HDM_xx_<anything>_<number>_<rate>
    if n >= 5
        && parts[0] == "HDM"
        && parts[1].len() == 2
        && parts[1].bytes().all(|b| b.is_ascii_lowercase())
    {
        if let (Some(k), Some(_)) = (number(parts[n - 2]), number(parts[n - 1])) {
            return Some(k);
        }
    }
    // <digits>_<digits>
    if n == 2 && number(parts[0]).is_some() {
        if let Some(k) = number(parts[1]) {
            return Some(k);
        }
    }
    if n >= 2 {
        return number(parts[n - 1]);
    }
    None
}

/// What the search form offers: actors (human and animal), keywords with their
/// parents and counts, sources.
pub fn search_options<E: Engine + ?Sized>(e: &mut E) -> Result<SearchOptions> {
    let actors = e
        .query(
            "SELECT name FROM actors UNION ALL SELECT name FROM animal ORDER BY 1",
            &[],
        )?
        .column(0)?;
    let k = e.query(
        "SELECT k.keyword, p.keyword, (SELECT count(DISTINCT motion_id) FROM annotations a \
         WHERE a.keyword_id = k.id) FROM keywords k LEFT JOIN keywords p ON p.id = k.parent_id \
         ORDER BY k.keyword",
        &[],
    )?;
    let keywords = (0..k.len())
        .map(|r| {
            Ok(KeywordCount {
                keyword: k.get(r, 0)?,
                parent: k.get(r, 1)?,
                motions: k.get(r, 2)?,
            })
        })
        .collect::<Result<_>>()?;
    let sources = e
        .query(
            "SELECT DISTINCT source FROM motion WHERE source IS NOT NULL ORDER BY source",
            &[],
        )?
        .column(0)?;
    Ok(SearchOptions {
        actors,
        keywords,
        sources,
    })
}

const SEARCH: &str = "WITH RECURSIVE below(id) AS (
        SELECT id FROM keywords WHERE keyword = ?2
        UNION SELECT k.id FROM keywords k JOIN below b ON k.parent_id = b.id)
     SELECT m.id, m.name, m.source, m.file_type, m.synthesized,
       (SELECT group_concat(name, ', ') FROM (
          SELECT a.name FROM actors_motion am JOIN actors a ON a.id = am.actors_id WHERE am.motion_id = m.id
          UNION SELECT an.name FROM animal_motion x JOIN animal an ON an.id = x.animal_id WHERE x.motion_id = m.id)),
       (SELECT group_concat(keyword, ', ') FROM (
          SELECT DISTINCT k.keyword FROM annotations n JOIN keywords k ON k.id = n.keyword_id WHERE n.motion_id = m.id)),
       (SELECT group_concat(t, ' ') FROM (
          SELECT 'amc' AS t FROM amc_file WHERE motion_id = m.id UNION SELECT 'bvh' FROM bvh_file WHERE motion_id = m.id
          UNION SELECT 'c3d' FROM c3d_file WHERE motion_id = m.id UNION SELECT 'trc' FROM trc_file WHERE motion_id = m.id
          UNION SELECT 'imu' FROM imu_file WHERE motion_id = m.id UNION SELECT 'xsens' FROM xsens_file WHERE motion_id = m.id)),
       COALESCE((SELECT frame_count || ' @ ' || frame_rate FROM amc_file WHERE motion_id = m.id LIMIT 1),
                (SELECT frame_count || ' @ ' || frame_rate FROM bvh_file WHERE motion_id = m.id LIMIT 1),
                (SELECT frame_count || ' @ ' || frame_rate FROM c3d_file WHERE motion_id = m.id LIMIT 1),
                (SELECT frame_count || ' @ ' || frame_rate FROM trc_file WHERE motion_id = m.id LIMIT 1))
     FROM motion m
     WHERE (?1 IS NULL
            OR EXISTS (SELECT 1 FROM actors_motion am JOIN actors a ON a.id = am.actors_id WHERE am.motion_id = m.id AND a.name = ?1)
            OR EXISTS (SELECT 1 FROM animal_motion x JOIN animal an ON an.id = x.animal_id WHERE x.motion_id = m.id AND an.name = ?1))
       AND (?2 IS NULL OR EXISTS (SELECT 1 FROM annotations n WHERE n.motion_id = m.id AND n.keyword_id IN (SELECT id FROM below)))
       AND (?3 IS NULL OR m.source = ?3)
     ORDER BY m.name, m.id";

fn clean(v: &Option<String>) -> Option<String> {
    v.as_deref()
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(str::to_owned)
}

/// Motions matching every given criterion, by name; an unknown keyword or a negative
/// number is an [`Error::Query`].
pub fn search_motions<E: Engine + ?Sized>(e: &mut E, q: &MotionSearch) -> Result<SearchResult> {
    let (actor, event, source) = (clean(&q.actor), clean(&q.event), clean(&q.source));
    if let Some(n) = q.number.filter(|n| *n < 0) {
        return Err(Error::Query(format!(
            "motion number must be a whole number ≥ 0, got '{n}'"
        )));
    }
    if let Some(ev) = &event {
        if crate::keyword_id(e, ev)?.is_none() {
            return Err(Error::Query(format!(
                "no keyword '{ev}' in this database (the event list shows the keywords it has)"
            )));
        }
    }
    let rows = e.query(
        SEARCH,
        &[Value::from(actor), Value::from(event), Value::from(source)],
    )?;
    let mut found = Vec::new();
    for r in 0..rows.len() {
        let name: String = rows.get(r, 1)?;
        let number = motion_number(&name);
        if q.number.is_some() && number != q.number {
            continue;
        }
        let takes: Option<String> = rows.get(r, 7)?;
        let playable = takes.as_deref().is_some_and(|t| {
            t.split(' ')
                .any(|x| matches!(x, "amc" | "bvh" | "c3d" | "trc"))
        });
        found.push(FoundMotion {
            id: rows.get(r, 0)?,
            name,
            source: rows.get(r, 2)?,
            file_type: rows.get(r, 3)?,
            synthesized: rows.get(r, 4)?,
            actors: rows.get(r, 5)?,
            keywords: rows.get(r, 6)?,
            takes,
            frames_at_hz: rows.get(r, 8)?,
            number,
            playable,
        });
    }
    let total = found.len();
    found.truncate(SEARCH_LIMIT);
    Ok(SearchResult {
        motions: found,
        total,
        limit: SEARCH_LIMIT,
    })
}

/// A take of a motion: its table and row, rate, sync frame and path.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct TakeInfo {
    /// `amc_file`, `bvh_file`, `c3d_file` or `trc_file`.
    pub table: String,
    /// Row id in `table`.
    pub file_id: i64,
    /// Frame rate, Hz.
    pub rate_hz: f64,
    /// The frame that aligns it with the motion's other takes: the `sync_frame` column
    /// (seconds, as the dissertation defines it) × the frame rate, rounded (0 when not set).
    pub sync_frame: i64,
    /// The source path recorded at import.
    pub path: String,
}

/// A C3D event.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct TakeEvent {
    /// `Foot Strike`, `Foot Off`, …
    pub label: Option<String>,
    /// `Left`, `Right`, …
    pub context: Option<String>,
    /// Time, s.
    pub time_s: Option<f64>,
    /// Frame.
    pub frame: Option<i64>,
}

/// Where an inertial sensor of the motion sat.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImuPlacement {
    /// The joint.
    pub joint: String,
    /// The sensor, as a person names it.
    pub label: String,
}

/// An annotation segment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnnotationSpan {
    /// The keyword.
    pub keyword: String,
    /// Its parent keyword.
    pub parent: Option<String>,
    /// First frame.
    pub start: i64,
    /// Last frame.
    pub end: i64,
    /// Who annotated.
    pub annotator: Option<String>,
}

/// Everything the player shows of a motion beside its poses and markers.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct MotionDetail {
    /// `motion.id`.
    pub id: i64,
    /// `motion.name`.
    pub name: String,
    /// `motion.source`.
    pub source: Option<String>,
    /// `motion.file_type`.
    pub file_type: Option<String>,
    /// Its actors and animals.
    pub actors: Vec<String>,
    /// Its first skeletal take (AMC before BVH).
    pub skeletal: Option<TakeInfo>,
    /// Its first marker take (C3D before TRC).
    pub markers: Option<TakeInfo>,
    /// The marker take's C3D events, by time.
    pub events: Vec<TakeEvent>,
    /// Where its inertial sensors sat.
    pub imus: Vec<ImuPlacement>,
    /// Its annotations, by start frame.
    pub annotations: Vec<AnnotationSpan>,
}

/// The frame number of a `sync_frame` (seconds, as the dissertation defines it, so the
/// frame is `sync_frame × frame_rate`); 0 when it is not set.
pub(crate) fn sync_frame_number(sync_s: Option<f64>, rate_hz: f64) -> i64 {
    sync_s.map_or(0, |s| (s * rate_hz).round() as i64)
}

fn first_take<E: Engine + ?Sized>(
    e: &mut E,
    motion_id: i64,
    tables: &[&str],
) -> Result<Option<TakeInfo>> {
    for table in tables {
        let rows = e.query(
            &format!(
                "SELECT id, frame_rate, sync_frame, path FROM {table} WHERE motion_id = ?1 ORDER BY id LIMIT 1"
            ),
            &[motion_id.into()],
        )?;
        if !rows.is_empty() {
            return Ok(Some(TakeInfo {
                table: (*table).to_owned(),
                file_id: rows.get(0, 0)?,
                rate_hz: rows.get(0, 1)?,
                sync_frame: sync_frame_number(rows.get(0, 2)?, rows.get(0, 1)?),
                path: rows.get(0, 3)?,
            }));
        }
    }
    Ok(None)
}

/// Motion `motion_id`'s first skeletal take (AMC before BVH), if any.
pub fn first_skeletal_take<E: Engine + ?Sized>(
    e: &mut E,
    motion_id: i64,
) -> Result<Option<TakeInfo>> {
    first_take(e, motion_id, crate::SKELETAL_TABLES)
}

/// Everything the player shows of motion `id` beside its poses and markers;
/// [`Error::Query`] when it is not in `motion`.
pub fn motion_detail<E: Engine + ?Sized>(e: &mut E, id: i64) -> Result<MotionDetail> {
    let meta = e.query(
        "SELECT name, source, file_type FROM motion WHERE id = ?1",
        &[id.into()],
    )?;
    if meta.is_empty() {
        return Err(Error::Query(format!("motion {id} is not in the database")));
    }
    let actors = e
        .query(
            "SELECT a.name FROM actors_motion am JOIN actors a ON a.id = am.actors_id WHERE am.motion_id = ?1 \
             UNION SELECT an.name FROM animal_motion x JOIN animal an ON an.id = x.animal_id WHERE x.motion_id = ?1",
            &[id.into()],
        )?
        .column(0)?;
    let skeletal = first_skeletal_take(e, id)?;
    let markers = first_take(e, id, &["c3d_file", "trc_file"])?;
    let events = match &markers {
        Some(m) if m.table == "c3d_file" => events_of(e, m.file_id)?,
        _ => Vec::new(),
    };
    Ok(MotionDetail {
        id,
        name: meta.get(0, 0)?,
        source: meta.get(0, 1)?,
        file_type: meta.get(0, 2)?,
        actors,
        skeletal,
        markers,
        events,
        imus: placements(e, id)?,
        annotations: annotations(e, id)?,
    })
}

fn events_of<E: Engine + ?Sized>(e: &mut E, file_id: i64) -> Result<Vec<TakeEvent>> {
    let rows = e.query(
        "SELECT label, context, time_s, frame FROM c3d_event WHERE c3d_file_id = ?1 ORDER BY time_s",
        &[file_id.into()],
    )?;
    (0..rows.len())
        .map(|r| {
            Ok(TakeEvent {
                label: rows.get(r, 0)?,
                context: rows.get(r, 1)?,
                time_s: rows.get(r, 2)?,
                frame: rows.get(r, 3)?,
            })
        })
        .collect()
}

fn placements<E: Engine + ?Sized>(e: &mut E, id: i64) -> Result<Vec<ImuPlacement>> {
    let rows = e.query(
        "SELECT DISTINCT j.name, COALESCE(s.description, s.device || ' ' || COALESCE(s.serial, s.id)) \
           FROM imu_file f JOIN imu_data d ON d.imu_file_id = f.id AND d.frame = 0 \
           JOIN joints j ON j.id = d.joint_id JOIN imu_sensor s ON s.id = d.sensor_id WHERE f.motion_id = ?1 \
         UNION SELECT j.name, COALESCE(i.name, 'Xsens ' || i.id) FROM xsens_file f JOIN name_map n ON n.xsens_file_id = f.id \
           JOIN joints j ON j.id = n.joint_id JOIN xsens_info i ON i.id = n.sensor_id WHERE f.motion_id = ?1",
        &[id.into()],
    )?;
    (0..rows.len())
        .map(|r| {
            Ok(ImuPlacement {
                joint: rows.get(r, 0)?,
                label: text_of(&rows, r, 1)?,
            })
        })
        .collect()
}

/// A column that may hold a number where text is expected (`s.id` in a COALESCE).
fn text_of(rows: &Rows, r: usize, c: usize) -> Result<String> {
    Ok(match &rows.rows[r][c] {
        Value::Text(s) => s.clone(),
        Value::Integer(i) => i.to_string(),
        Value::Real(x) => x.to_string(),
        _ => String::new(),
    })
}

fn annotations<E: Engine + ?Sized>(e: &mut E, id: i64) -> Result<Vec<AnnotationSpan>> {
    let rows = e.query(
        "SELECT k.keyword, (SELECT p.keyword FROM keywords p WHERE p.id = k.parent_id), \
         n.startframe, n.endframe, n.annotator FROM annotations n JOIN keywords k ON k.id = n.keyword_id \
         WHERE n.motion_id = ?1 ORDER BY n.startframe, k.keyword",
        &[id.into()],
    )?;
    (0..rows.len())
        .map(|r| {
            Ok(AnnotationSpan {
                keyword: rows.get(r, 0)?,
                parent: rows.get(r, 1)?,
                start: rows.get(r, 2)?,
                end: rows.get(r, 3)?,
                annotator: rows.get(r, 4)?,
            })
        })
        .collect()
}

/// The ids among `ids` that are not in `motion`.
pub fn missing_motions<E: Engine + ?Sized>(e: &mut E, ids: &[i64]) -> Result<Vec<i64>> {
    let mut out = Vec::new();
    for &id in ids {
        if e.query("SELECT 1 FROM motion WHERE id = ?1", &[id.into()])?
            .is_empty()
        {
            out.push(id);
        }
    }
    Ok(out)
}

/// A motion with a skeletal take, for the reconstruction's test-motion list.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct SkeletalMotion {
    /// `motion.id`.
    pub id: i64,
    /// `motion.name`.
    pub name: String,
    /// `motion.source`.
    pub source: Option<String>,
    /// Its first skeletal take's table.
    pub table: String,
    /// Its frames.
    pub frames: i64,
    /// Its rate, Hz.
    pub rate_hz: f64,
}

/// The first `limit` motions with a skeletal take, by source and name.
pub fn skeletal_motions<E: Engine + ?Sized>(
    e: &mut E,
    limit: usize,
) -> Result<Vec<SkeletalMotion>> {
    let rows = e.query(
        "SELECT m.id, m.name, m.source, t.tbl, t.frames, t.rate_hz FROM motion m JOIN ( \
           SELECT motion_id, 'amc_file' AS tbl, frame_count AS frames, frame_rate AS rate_hz, id FROM amc_file \
           UNION ALL SELECT motion_id, 'bvh_file', frame_count, frame_rate, id FROM bvh_file) t ON t.motion_id = m.id \
         GROUP BY m.id ORDER BY m.source, m.name LIMIT ?1",
        &[(limit as i64).into()],
    )?;
    (0..rows.len())
        .map(|r| {
            Ok(SkeletalMotion {
                id: rows.get(r, 0)?,
                name: rows.get(r, 1)?,
                source: rows.get(r, 2)?,
                table: rows.get(r, 3)?,
                frames: rows.get(r, 4)?,
                rate_hz: rows.get(r, 5)?,
            })
        })
        .collect()
}

/// A query that selects motions, and what a person calls them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NamedQuery {
    /// The SQL.
    pub sql: String,
    /// Its name.
    pub name: String,
}

/// The default knowledge-base query: HDM05's motions when the database has them, else
/// the source with the most skeletal motions (the demo image's synthesized ones).
pub fn default_base_query<E: Engine + ?Sized>(e: &mut E) -> Result<NamedQuery> {
    let rows = e.query(
        "SELECT m.source, count(*) AS n FROM motion m \
         WHERE EXISTS (SELECT 1 FROM amc_file a WHERE a.motion_id = m.id) \
            OR EXISTS (SELECT 1 FROM bvh_file b WHERE b.motion_id = m.id) \
         GROUP BY m.source ORDER BY (m.source = 'HDM05') DESC, n DESC, m.source",
        &[],
    )?;
    let q = |sql: &str, name: &str| NamedQuery {
        sql: sql.into(),
        name: name.into(),
    };
    if rows.is_empty() {
        return Ok(q("SELECT id FROM motion", "all motions"));
    }
    Ok(match rows.get::<Option<String>>(0, 0)? {
        None => q(
            "SELECT id FROM motion WHERE source IS NULL",
            "motions without source",
        ),
        Some(s) => q(
            &format!(
                "SELECT id FROM motion WHERE source = '{}'",
                s.replace('\'', "''")
            ),
            &s,
        ),
    })
}

/// Whether the image has the knowledge-base tables (images made before them do not).
pub fn has_knowledge_bases<E: Engine + ?Sized>(e: &mut E) -> Result<bool> {
    has_table(e, "knowledge_base")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_of_every_naming_scheme() {
        for (name, n) in [
            ("HDM_bd_throwBasketball_001_120", Some(1)),
            ("HDM_dg_06-03_03_120", Some(3)),
            ("02_01", Some(1)),
            ("D1_001_KAN01_001", Some(1)),
            ("walk", None),
            ("demo_walk_185cm_1.5mps", None),
            ("take_12", Some(12)),
        ] {
            assert_eq!(motion_number(name), n, "{name}");
        }
    }
}
