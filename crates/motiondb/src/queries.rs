//! The saved queries of `schema/queries/` (the dissertation's example queries) and named
//! parameters.
//!
//! A saved query is one SQL statement after a header of `-- key: value` lines: `title`,
//! `description`, `schema` (`human` or `quadruped`) and one `param: <name> <type> =
//! <default>` per parameter (`text`, `integer` or `real`). The statement refers to
//! parameters as `:name`; [`bind_named`] turns them into numbered placeholders with the
//! values in order, so every engine binds them (no value is ever pasted into SQL text).

use crate::engine::Engine;
use crate::error::{Error, Result};
use crate::value::{Rows, Value};

/// A parameter's type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamType {
    /// TEXT.
    Text,
    /// INTEGER.
    Integer,
    /// REAL.
    Real,
}

impl ParamType {
    /// `text`, `integer` or `real`.
    pub fn name(self) -> &'static str {
        match self {
            ParamType::Text => "text",
            ParamType::Integer => "integer",
            ParamType::Real => "real",
        }
    }

    /// Parses a value given as text (command line, form field) into this type.
    pub fn parse(self, param: &str, text: &str) -> Result<Value> {
        match self {
            ParamType::Text => Ok(Value::Text(text.to_owned())),
            ParamType::Integer => text.trim().parse::<i64>().map(Value::Integer).map_err(|_| {
                Error::Query(format!("parameter '{param}': '{text}' is not an integer"))
            }),
            ParamType::Real => text
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .map(Value::Real)
                .ok_or_else(|| {
                    Error::Query(format!("parameter '{param}': '{text}' is not a number"))
                }),
        }
    }
}

/// One declared parameter.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Param {
    /// Name, as `:name` in the SQL.
    pub name: String,
    /// Type.
    pub kind: ParamType,
    /// Default value as text.
    pub default: String,
}

/// One saved query.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SavedQuery {
    /// File stem, e.g. `all_actors`.
    pub name: &'static str,
    /// Short title.
    pub title: String,
    /// What it returns and where it comes from.
    pub description: String,
    /// `human` or `quadruped`.
    pub schema: String,
    /// Declared parameters, in header order.
    pub params: Vec<Param>,
    /// The statement (header removed).
    pub sql: String,
}

macro_rules! query_files {
    ($($name:literal),* $(,)?) => {
        &[$(($name, include_str!(concat!("../../../schema/queries/", $name, ".sql")))),*]
    };
}

/// Every file of `schema/queries/` (name, text), in name order. A test checks the list
/// against the folder.
pub const QUERY_FILES: &[(&str, &str)] = query_files!(
    "all_actors",
    "all_keywords",
    "all_subjects",
    "amc_data_of_event",
    "amc_frames_of_event",
    "annotations_of_group",
    "cameras_of_gait",
    "motions_of_event",
    "motions_of_two_gaits",
    "subjects_of_type",
    "synchronized_c3d",
    "trc_data_of_gait",
);

/// Parses one saved-query file.
pub fn parse_saved_query(name: &'static str, text: &str) -> Result<SavedQuery> {
    let mut q = SavedQuery {
        name,
        title: name.to_owned(),
        description: String::new(),
        schema: "human".to_owned(),
        params: Vec::new(),
        sql: String::new(),
    };
    let mut body = Vec::new();
    let mut in_header = true;
    for (i, line) in text.lines().enumerate() {
        let header = line
            .strip_prefix("--")
            .map(str::trim)
            .and_then(|l| l.split_once(':'));
        match (in_header, header) {
            (true, Some((key, value))) => {
                let value = value.trim();
                match key.trim() {
                    "title" => q.title = value.to_owned(),
                    "description" => q.description = value.to_owned(),
                    "schema" => q.schema = value.to_owned(),
                    "param" => {
                        let err = || {
                            Error::Query(format!(
                                "schema/queries/{name}.sql: line {}: expected `-- param: <name> text|integer|real = <default>`",
                                i + 1
                            ))
                        };
                        let (decl, default) = value.split_once('=').ok_or_else(err)?;
                        let mut it = decl.split_whitespace();
                        let (Some(pname), Some(kind), None) = (it.next(), it.next(), it.next())
                        else {
                            return Err(err());
                        };
                        let kind = match kind {
                            "text" => ParamType::Text,
                            "integer" => ParamType::Integer,
                            "real" => ParamType::Real,
                            _ => return Err(err()),
                        };
                        q.params.push(Param {
                            name: pname.to_owned(),
                            kind,
                            default: default.trim().to_owned(),
                        });
                    }
                    _ => body.push(line),
                }
            }
            _ => {
                in_header = false;
                body.push(line);
            }
        }
    }
    q.sql = body.join("\n").trim().to_owned();
    // Every :name used must be declared, and the other way round.
    let (_, used) = bind_named(&q.sql, &[])?;
    for u in &used {
        if !q.params.iter().any(|p| &p.name == u) {
            return Err(Error::Query(format!(
                "schema/queries/{name}.sql: `:{u}` is used but not declared"
            )));
        }
    }
    for p in &q.params {
        if !used.contains(&p.name) {
            return Err(Error::Query(format!(
                "schema/queries/{name}.sql: parameter `{}` is declared but not used",
                p.name
            )));
        }
    }
    Ok(q)
}

/// Every saved query.
pub fn saved_queries() -> Result<Vec<SavedQuery>> {
    QUERY_FILES
        .iter()
        .map(|(name, text)| parse_saved_query(name, text))
        .collect()
}

/// The saved query called `name`.
pub fn saved_query(name: &str) -> Result<SavedQuery> {
    let all = saved_queries()?;
    let names: Vec<&str> = all.iter().map(|q| q.name).collect();
    let joined = names.join(", ");
    all.into_iter()
        .find(|q| q.name == name)
        .ok_or_else(|| Error::Query(format!("no saved query '{name}' (there are: {joined})")))
}

/// Rewrites `:name` parameters to `?1`, `?2`, … (one number per distinct name, in order
/// of first use), skipping string literals, quoted identifiers and comments. Returns the
/// SQL and the names in number order; `values` is ignored here (see [`bind_values`]).
pub fn bind_named(sql: &str, _values: &[(String, Value)]) -> Result<(String, Vec<String>)> {
    let b = sql.as_bytes();
    let mut out = String::with_capacity(sql.len());
    let mut names: Vec<String> = Vec::new();
    let mut i = 0;
    let mut last = 0;
    while i < b.len() {
        match b[i] {
            q @ (b'\'' | b'"') => {
                i += 1;
                while i < b.len() {
                    if b[i] == q {
                        if i + 1 < b.len() && b[i + 1] == q {
                            i += 2;
                            continue;
                        }
                        break;
                    }
                    i += 1;
                }
                i += 1;
            }
            b'-' if b.get(i + 1) == Some(&b'-') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                    i += 1;
                }
                i += 2;
            }
            b':' if b
                .get(i + 1)
                .is_some_and(|c| c.is_ascii_alphabetic() || *c == b'_')
                && (i == 0 || b[i - 1] != b':') =>
            {
                let start = i + 1;
                let mut end = start;
                while end < b.len() && (b[end].is_ascii_alphanumeric() || b[end] == b'_') {
                    end += 1;
                }
                let name = &sql[start..end];
                let n = match names.iter().position(|x| x == name) {
                    Some(p) => p + 1,
                    None => {
                        names.push(name.to_owned());
                        names.len()
                    }
                };
                out.push_str(&sql[last..i]);
                out.push_str(&format!("?{n}"));
                last = end;
                i = end;
            }
            _ => i += 1,
        }
    }
    out.push_str(&sql[last.min(sql.len())..]);
    Ok((out, names))
}

/// The values for the numbered placeholders of `names` from `given` (name → text),
/// falling back to each parameter's default; unknown names in `given` are an error.
pub fn bind_values(query: &SavedQuery, given: &[(String, String)]) -> Result<Vec<Value>> {
    for (k, _) in given {
        if !query.params.iter().any(|p| &p.name == k) {
            let declared: Vec<&str> = query.params.iter().map(|p| p.name.as_str()).collect();
            return Err(Error::Query(format!(
                "saved query '{}' has no parameter '{k}' (it has: {})",
                query.name,
                if declared.is_empty() {
                    "none".to_owned()
                } else {
                    declared.join(", ")
                }
            )));
        }
    }
    let (_, names) = bind_named(&query.sql, &[])?;
    names
        .iter()
        .map(|n| {
            let p = query
                .params
                .iter()
                .find(|p| &p.name == n)
                .ok_or_else(|| Error::Query(format!("`:{n}` is not declared")))?;
            let text = given
                .iter()
                .rev()
                .find(|(k, _)| k == n)
                .map(|(_, v)| v.as_str())
                .unwrap_or(&p.default);
            p.kind.parse(n, text)
        })
        .collect()
}

/// Runs a saved query with `given` parameters (the others take their defaults).
pub fn run_saved<E: Engine + ?Sized>(
    engine: &mut E,
    name: &str,
    given: &[(String, String)],
) -> Result<Rows> {
    let q = saved_query(name)?;
    let values = bind_values(&q, given)?;
    let (sql, _) = bind_named(&q.sql, &[])?;
    engine.query(&sql, &values)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_parameters_become_numbered() {
        let (sql, names) = bind_named(
            "SELECT ':x' AS \"a:b\", :b, :a -- :c\n, :b, x::int /* :d */",
            &[],
        )
        .expect("ok");
        assert_eq!(
            sql,
            "SELECT ':x' AS \"a:b\", ?1, ?2 -- :c\n, ?1, x::int /* :d */"
        );
        assert_eq!(names, ["b", "a"]);
    }

    #[test]
    fn every_saved_query_parses() {
        let all = saved_queries().expect("parse");
        assert_eq!(all.len(), QUERY_FILES.len());
        for q in &all {
            assert!(
                !q.title.is_empty() && !q.description.is_empty(),
                "{}",
                q.name
            );
            assert!(
                matches!(q.schema.as_str(), "human" | "quadruped"),
                "{}",
                q.name
            );
            assert!(q.sql.to_ascii_uppercase().contains("SELECT"), "{}", q.name);
        }
        let q = saved_query("amc_data_of_event").expect("exists");
        assert_eq!(q.params.len(), 3);
        let v = bind_values(&q, &[("actor".into(), "bk".into())]).expect("bind");
        assert_eq!(
            v,
            [
                Value::from("throw"),
                Value::from("bk"),
                Value::from("HDM05")
            ]
        );
        assert!(bind_values(&q, &[("nope".into(), "1".into())]).is_err());
        assert!(saved_query("nope").is_err());
    }

    #[test]
    fn header_errors_name_the_line() {
        let e = parse_saved_query("t", "-- param: x\nSELECT :x").expect_err("bad");
        assert!(e.to_string().contains("line 1"), "{e}");
        let e = parse_saved_query("t", "SELECT :y").expect_err("undeclared");
        assert!(e.to_string().contains(":y"), "{e}");
        assert!(ParamType::Integer.parse("n", "1x").is_err());
    }
}

/// One of the dissertation's example queries (`schema/dissertation/queries.sql`), as a
/// reader of §2.1.4.2 / §2.2.3.2 types it: literal values, the dissertation's attribute
/// names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DissertationQuery {
    /// `human-1` … `human-6`, `quadruped-1` … `quadruped-5`, `extra-<n>` for the ones
    /// this project adds.
    pub id: &'static str,
    /// What it asks.
    pub title: &'static str,
    /// The statement, ending in `;`.
    pub sql: &'static str,
}

const DISSERTATION_QUERIES: &str = include_str!("../../../schema/dissertation/queries.sql");

/// The dissertation's example queries, in the file's order.
pub fn dissertation_queries() -> Vec<DissertationQuery> {
    let mut out = Vec::new();
    let mut rest = DISSERTATION_QUERIES;
    while let Some(at) = rest.find("-- query: ") {
        let after = &rest[at + "-- query: ".len()..];
        let line_end = after.find('\n').unwrap_or(after.len());
        let (id, title) = after[..line_end]
            .split_once(' ')
            .unwrap_or((&after[..line_end], ""));
        let body = &after[line_end..];
        let end = body.find(';').map_or(body.len(), |i| i + 1);
        out.push(DissertationQuery {
            id,
            title,
            sql: body[..end].trim(),
        });
        rest = &body[end..];
    }
    out
}
