//! `fewimu import` and `fewimu query`: the motion database from the command line.

use crate::error::Error;
use fewimu_motiondb::import::{import_files, ImportOptions, SourceFile, Subjects};
use fewimu_motiondb::{
    apply_indexes, apply_schema, bind_named, bind_values, saved_query, Engine, Indexes, PgEngine,
    SqliteEngine, Value,
};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Migrates an image of an older schema in place (`fewimu_motiondb::migrate`), saying so
/// on stderr.
fn migrate_reporting(e: &mut dyn Engine, db: &str) -> Result<(), Error> {
    let done = fewimu_motiondb::migrate::migrate(e).map_err(|er| Error::Db(db.to_owned(), er))?;
    if !done.is_empty() {
        eprintln!("warning: {db}: {}", done.summary());
    }
    Ok(())
}

/// The prefix of the dissertation's queries as printed among the saved ones
/// (`dissertation:human-5`), as in the app's query console.
pub const DISSERTATION: &str = "dissertation:";

/// A database named on the command line: a SQLite file or a `postgres://` URL; an
/// existing image of an older schema is migrated.
pub fn open(db: &str) -> Result<(Box<dyn Engine>, bool), Error> {
    if db.starts_with("postgres://") || db.starts_with("postgresql://") {
        let e = PgEngine::connect(db).map_err(|e| Error::Db(db.to_owned(), e))?;
        // Whether the schema is there yet decides how indexes are built.
        let mut e: Box<dyn Engine> = Box::new(e);
        let fresh = e
            .query(
                "SELECT count(*) FROM information_schema.tables WHERE table_name = 'motion' \
                 AND table_schema = current_schema()",
                &[],
            )
            .and_then(|r| r.get::<i64>(0, 0))
            .map_err(|e| Error::Db(db.to_owned(), e))?
            == 0;
        if !fresh {
            migrate_reporting(e.as_mut(), db)?;
        }
        Ok((e, fresh))
    } else {
        let fresh = !Path::new(db).exists();
        let conn = rusqlite::Connection::open(db).map_err(|e| Error::Io {
            path: PathBuf::from(db),
            source: std::io::Error::other(e.to_string()),
        })?;
        let mut e = SqliteEngine::from_connection(conn).map_err(|e| Error::Db(db.to_owned(), e))?;
        // Bulk-load settings: the journal in memory and no fsync per commit. A crash
        // mid-import can lose the last files; importing again is safe (duplicates are
        // skipped by content hash).
        e.execute_batch(
            "PRAGMA journal_mode = MEMORY; PRAGMA synchronous = OFF; PRAGMA cache_size = -65536",
        )
        .map_err(|e| Error::Db(db.to_owned(), e))?;
        let mut e: Box<dyn Engine> = Box::new(e);
        if !fresh {
            migrate_reporting(e.as_mut(), db)?;
        }
        Ok((e, fresh))
    }
}

/// Every file under `paths` (folders recursively, in name order), plus the companions
/// an AMC needs from outside them (ASF files beside it or in `../asf/`).
fn collect(paths: &[PathBuf]) -> Result<Vec<SourceFile>, Error> {
    let mut found: Vec<PathBuf> = Vec::new();
    for p in paths {
        walk(p, &mut found)?;
    }
    found.sort();
    found.dedup();
    let mut files = Vec::with_capacity(found.len());
    for p in &found {
        let bytes = crate::error::read_file(p)?;
        files.push(SourceFile::new(display(p), bytes));
    }
    let mut extra: Vec<PathBuf> = Vec::new();
    for p in &found {
        let is = |ext: &str| {
            p.extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| e.eq_ignore_ascii_case(ext))
        };
        let dir = p.parent().unwrap_or(Path::new("."));
        let companions: Vec<PathBuf> = if is("amc") {
            [dir.to_path_buf(), dir.join("../asf")]
                .iter()
                .filter_map(|d| std::fs::read_dir(d).ok())
                .flat_map(|rd| rd.flatten().map(|e| e.path()))
                .filter(|c| {
                    c.extension()
                        .and_then(|e| e.to_str())
                        .is_some_and(|e| e.eq_ignore_ascii_case("asf"))
                })
                .collect()
        } else if is("bvh") {
            vec![dir.join("dog_clips_info.txt")]
        } else if is("txt") {
            vec![
                dir.join("participants.csv"),
                dir.join("../participants.csv"),
            ]
        } else {
            Vec::new()
        };
        for c in companions {
            if c.is_file() && !found.contains(&c) && !extra.contains(&c) {
                extra.push(c);
            }
        }
    }
    for c in extra {
        let bytes = crate::error::read_file(&c)?;
        files.push(SourceFile::companion(display(&normalise(&c)), bytes));
    }
    Ok(files)
}

fn normalise(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            std::path::Component::ParentDir if out.file_name().is_some() => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

fn display(p: &Path) -> String {
    p.to_string_lossy().replace('\\', "/")
}

fn walk(p: &Path, out: &mut Vec<PathBuf>) -> Result<(), Error> {
    let meta = std::fs::metadata(p).map_err(|source| Error::Io {
        path: p.to_path_buf(),
        source,
    })?;
    if meta.is_dir() {
        let rd = std::fs::read_dir(p).map_err(|source| Error::Io {
            path: p.to_path_buf(),
            source,
        })?;
        let mut entries: Vec<PathBuf> = rd.flatten().map(|e| e.path()).collect();
        entries.sort();
        for e in entries {
            walk(&e, out)?;
        }
    } else {
        out.push(p.to_path_buf());
    }
    Ok(())
}

/// The current time, ISO 8601 UTC, to second precision.
pub fn now_iso8601() -> String {
    #[allow(clippy::disallowed_methods)] // native CLI: the clock exists
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    iso8601(secs)
}

/// Seconds since 1970 as `YYYY-MM-DDTHH:MM:SSZ` (proleptic Gregorian, H. Hinnant's
/// days-from-civil inverse).
pub fn iso8601(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

/// `fewimu demo-db`: the demo database into a fresh SQLite file; prints the summary.
pub fn demo(
    path: &Path,
    timestamp: &str,
    json_out: bool,
    out: &mut dyn Write,
) -> Result<(), Error> {
    #[allow(clippy::disallowed_methods)] // native CLI: the clock exists
    let start = std::time::Instant::now();
    let tmp = path.with_extension("sqlite.tmp");
    let _ = std::fs::remove_file(&tmp);
    let name = tmp.to_string_lossy().into_owned();
    let (mut engine, _) = open(&name)?;
    let dberr = |e| Error::Db(path.display().to_string(), e);
    apply_schema(engine.as_mut(), Indexes::Without).map_err(dberr)?;
    let summary = fewimu_motiondb::demo::build_demo(engine.as_mut(), timestamp).map_err(dberr)?;
    apply_indexes(engine.as_mut()).map_err(dberr)?;
    drop(engine);
    // What the live views need, derived from the motions just written.
    let base = crate::demo::store_base(&name, timestamp)?;
    let model = crate::demo::store_model(&name, timestamp)?;
    let (mut engine, _) = open(&name)?;
    engine.execute_batch("VACUUM").map_err(dberr)?;
    drop(engine);
    std::fs::rename(&tmp, path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut json = summary.to_json(start.elapsed().as_secs_f64());
    json["knowledge_base"] = base;
    json["biometrics_model"] = model;
    if json_out {
        crate::error::print_json(out, &json)?;
    } else {
        writeln!(out, "demo image {}:", path.display())?;
        print_summary(out, &json)?;
    }
    Ok(())
}

/// Options of `fewimu import`.
pub struct ImportArgs {
    pub db: String,
    pub subjects: Subjects,
    pub source: Option<String>,
    pub synthesized: bool,
    pub no_indexes: bool,
    pub descriptions: Option<PathBuf>,
    pub timestamp: Option<String>,
    pub paths: Vec<PathBuf>,
    /// The summary as JSON rather than text.
    pub json: bool,
}

/// Reads a CMU description file: lines `<subject>_<trial> <description…>` (tab or
/// spaces); `#` starts a comment.
fn read_descriptions(path: &Path) -> Result<Vec<(String, String)>, Error> {
    let text = String::from_utf8_lossy(&crate::error::read_file(path)?).into_owned();
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let Some((take, desc)) = line.split_once(|c: char| c.is_whitespace()) else {
            return Err(Error::Usage(format!(
                "{}: line {}: expected `<subject>_<trial> <description>`",
                path.display(),
                i + 1
            )));
        };
        out.push((take.to_owned(), desc.trim().to_owned()));
    }
    Ok(out)
}

/// `fewimu import`: prints the JSON summary; fails (exit 1) when any file failed, after
/// importing all the others.
pub fn import(args: ImportArgs, out: &mut dyn Write) -> Result<bool, Error> {
    #[allow(clippy::disallowed_methods)] // native CLI: the clock exists
    let start = std::time::Instant::now();
    let files = collect(&args.paths)?;
    let (mut engine, fresh) = open(&args.db)?;
    let db = args.db.clone();
    let dberr = |e| Error::Db(db.clone(), e);
    // A new database loads faster without the secondary indexes; they are built after.
    let deferred = fresh && !args.no_indexes;
    apply_schema(
        engine.as_mut(),
        if fresh {
            Indexes::Without
        } else {
            Indexes::With
        },
    )
    .map_err(dberr)?;
    let options = ImportOptions {
        subjects: args.subjects,
        source: args.source,
        synthesized: args.synthesized,
        timestamp: args.timestamp.unwrap_or_else(now_iso8601),
        descriptions: match &args.descriptions {
            Some(p) => read_descriptions(p)?,
            None => Vec::new(),
        },
        ..ImportOptions::default()
    };
    let summary = import_files(engine.as_mut(), &files, &options, &mut |_, _, _| true);
    if deferred {
        apply_indexes(engine.as_mut()).map_err(dberr)?;
    }
    let seconds = start.elapsed().as_secs_f64();
    let json = summary.to_json(seconds);
    if args.json {
        crate::error::print_json(out, &json)?;
    } else {
        print_summary(out, &json)?;
    }
    for e in &summary.errors {
        eprintln!("fewimu import: {}", e.cause);
    }
    Ok(summary.errors.is_empty())
}

/// The import summary as text: the counts, the rows per table, what was repaired or
/// left out (the errors also go to stderr).
fn print_summary(out: &mut dyn Write, s: &serde_json::Value) -> Result<(), Error> {
    let n = |k: &str| s[k].as_u64().unwrap_or(0);
    let len = |k: &str| s[k].as_array().map_or(0, Vec::len);
    writeln!(
        out,
        "imported {} files: {} rows in {:.2} s ({:.0} rows/s); {} imported before, {} not motion files, {} refused",
        n("files"),
        n("total_rows"),
        s["seconds"].as_f64().unwrap_or(0.0),
        s["rows_per_second"].as_f64().unwrap_or(0.0),
        n("duplicates"),
        n("ignored"),
        len("errors"),
    )?;
    if let Some(rows) = s["rows"].as_object() {
        for (table, count) in rows {
            writeln!(out, "  {table:<28} {count:>12}")?;
        }
    }
    for w in s["warnings"].as_array().into_iter().flatten() {
        writeln!(
            out,
            "warning: {}: {}",
            w["path"].as_str().unwrap_or(""),
            w["warning"].as_str().unwrap_or("")
        )?;
    }
    for e in s["errors"].as_array().into_iter().flatten() {
        writeln!(out, "refused: {}", e["cause"].as_str().unwrap_or(""))?;
    }
    Ok(())
}

/// `fewimu partition`: the schema on a PostgreSQL server with the data tables
/// partitioned by file id, some partitions on `remote` (see
/// `fewimu_motiondb::partition`).
pub fn partition(
    db: &str,
    partitions: u32,
    remote: Option<&str>,
    remainders: &[u32],
    remote_schema: &str,
    out: &mut dyn Write,
) -> Result<(), Error> {
    use fewimu_motiondb::partition::{attach_remote_partitions, partition_by_file, RemoteServer};
    if !db.starts_with("postgres://") {
        return Err(Error::Usage(format!(
            "partition --db {db}: a postgres:// URL (SQLite has no partitions)"
        )));
    }
    let dberr = |what: &str, e| Error::Db(what.to_owned(), e);
    let mut e = PgEngine::connect(db).map_err(|er| dberr(db, er))?;
    apply_schema(&mut e, Indexes::With).map_err(|er| dberr(db, er))?;
    partition_by_file(&mut e, partitions).map_err(|er| dberr(db, er))?;
    writeln!(
        out,
        "{db}: the data tables are partitioned by file id into {partitions} partitions"
    )?;
    let Some(r) = remote else {
        if !remainders.is_empty() {
            return Err(Error::Usage("--remainders needs --remote".into()));
        }
        return Ok(());
    };
    // postgres://user@host:port/db
    let parsed = r.strip_prefix("postgres://").and_then(|rest| {
        let (user, rest) = rest.split_once('@')?;
        let (hostport, dbname) = rest.split_once('/')?;
        let (host, port) = hostport.split_once(':').unwrap_or((hostport, "5432"));
        Some(RemoteServer {
            name: "fewimu_remote".into(),
            host: host.into(),
            port: port.parse().ok()?,
            dbname: dbname.into(),
            user: user.into(),
            schema: remote_schema.into(),
        })
    });
    let server = parsed.ok_or_else(|| {
        Error::Usage(format!(
            "--remote {r}: expected postgres://user@host:port/db"
        ))
    })?;
    let mut there = PgEngine::connect(r).map_err(|er| dberr(r, er))?;
    attach_remote_partitions(&mut e, &mut there, &server, remainders)
        .map_err(|er| dberr(db, er))?;
    writeln!(out, "partitions {remainders:?} of each data table live on {r} (schema {remote_schema}), as foreign partitions")?;
    Ok(())
}

fn parse_param(p: &str) -> Result<(String, String), Error> {
    p.split_once('=')
        .map(|(k, v)| (k.trim().to_owned(), v.to_owned()))
        .ok_or_else(|| Error::Usage(format!("--param '{p}': expected name=value")))
}

fn text_of(v: &Value) -> String {
    match v {
        Value::Null => "NULL".into(),
        Value::Integer(i) => i.to_string(),
        Value::Real(x) => x.to_string(),
        Value::Text(s) => s.clone(),
        Value::Blob(b) => format!("<{} bytes>", b.len()),
    }
}

/// `fewimu query`.
pub fn query(
    db: &str,
    saved: Option<&str>,
    sql: Option<&str>,
    params: &[String],
    json: bool,
    out: &mut dyn Write,
) -> Result<(), Error> {
    if !Path::new(db).exists() && !db.starts_with("postgres") {
        return Err(Error::Usage(format!("{db}: no such database")));
    }
    let given = params
        .iter()
        .map(|p| parse_param(p))
        .collect::<Result<Vec<_>, _>>()?;
    let (text, values) = match (saved, sql) {
        (Some(name), None) if name.starts_with(DISSERTATION) => {
            let id = &name[DISSERTATION.len()..];
            let all = fewimu_motiondb::dissertation_queries();
            let q = all.iter().find(|q| q.id == id).ok_or_else(|| {
                let ids: Vec<&str> = all.iter().map(|q| q.id).collect();
                Error::Usage(format!(
                    "--saved {name}: no such query of the dissertation (there are: {})",
                    ids.join(", ")
                ))
            })?;
            if !given.is_empty() {
                return Err(Error::Usage(format!(
                    "--saved {name}: the dissertation's queries take no --param (their values are literals)"
                )));
            }
            (q.sql.to_owned(), Vec::new())
        }
        (Some(name), None) => {
            let q = saved_query(name).map_err(|e| Error::Db(db.to_owned(), e))?;
            let values = bind_values(&q, &given).map_err(|e| Error::Db(db.to_owned(), e))?;
            let (text, _) = bind_named(&q.sql, &[]).map_err(|e| Error::Db(db.to_owned(), e))?;
            (text, values)
        }
        (None, Some(sql)) => {
            let (text, names) = bind_named(sql, &[]).map_err(|e| Error::Db(db.to_owned(), e))?;
            let mut values = Vec::new();
            for n in &names {
                let v = given
                    .iter()
                    .rev()
                    .find(|(k, _)| k == n)
                    .map(|(_, v)| v.clone())
                    .ok_or_else(|| {
                        Error::Usage(format!("the SQL uses :{n}; give --param {n}=…"))
                    })?;
                // Numbers bind as numbers; everything else as text.
                values.push(if let Ok(i) = v.parse::<i64>() {
                    Value::Integer(i)
                } else if let Ok(x) = v.parse::<f64>() {
                    Value::Real(x)
                } else {
                    Value::Text(v)
                });
            }
            for (k, _) in &given {
                if !names.contains(k) {
                    return Err(Error::Usage(format!("--param {k}: the SQL has no :{k}")));
                }
            }
            (text, values)
        }
        _ => {
            return Err(Error::Usage(
                "give exactly one of --saved NAME and --sql TEXT".into(),
            ))
        }
    };
    let (mut engine, _) = open(db)?;
    #[allow(clippy::disallowed_methods)] // native CLI: the clock exists
    let start = std::time::Instant::now();
    let rows = engine
        .query(&text, &values)
        .map_err(|e| Error::Db(db.to_owned(), e))?;
    let ms = start.elapsed().as_secs_f64() * 1e3;
    if json {
        let body = serde_json::json!({
            "columns": rows.columns,
            "rows": rows.rows.iter().map(|r| r.iter().map(Value::to_json).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "row_count": rows.len(),
            "ms": ms,
        });
        writeln!(out, "{body}")?;
    } else {
        writeln!(out, "{}", rows.columns.join("\t"))?;
        for r in &rows.rows {
            writeln!(
                out,
                "{}",
                r.iter().map(text_of).collect::<Vec<_>>().join("\t")
            )?;
        }
        writeln!(out, "({} rows, {ms:.1} ms)", rows.len())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso8601_against_known_dates() {
        assert_eq!(iso8601(0), "1970-01-01T00:00:00Z");
        assert_eq!(iso8601(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(iso8601(1_798_761_599), "2026-12-31T23:59:59Z");
    }
}
