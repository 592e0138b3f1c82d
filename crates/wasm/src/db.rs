//! The motion database in the browser: [`SqlJsEngine`] implements the motion database's
//! `Engine` over a sql.js `Database`, so the importer and the queries of
//! `fewimu-motiondb` run unchanged on the database the page has loaded.

use crate::js;
use crate::js_error;
use fewimu_motiondb::import::{import_files, ImportOptions, SourceFile, Subjects};
use fewimu_motiondb::{Dialect, Engine, Error, Result as DbResult, Rows, Value};
use js_sys::{Array, Uint8Array};
use serde::Deserialize;
use std::collections::HashMap;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

#[wasm_bindgen]
extern "C" {
    /// A sql.js `Database`.
    #[wasm_bindgen(typescript_type = "any")]
    pub type SqlJsDatabase;
    #[wasm_bindgen(method, catch)]
    fn exec(this: &SqlJsDatabase, sql: &str) -> Result<JsValue, JsValue>;
    #[wasm_bindgen(method, catch)]
    fn prepare(this: &SqlJsDatabase, sql: &str) -> Result<SqlJsStatement, JsValue>;
    #[wasm_bindgen(method, js_name = getRowsModified)]
    fn get_rows_modified(this: &SqlJsDatabase) -> f64;

    /// A sql.js `Statement`.
    type SqlJsStatement;
    #[wasm_bindgen(method, catch)]
    fn bind(this: &SqlJsStatement, values: &Array) -> Result<bool, JsValue>;
    #[wasm_bindgen(method, catch)]
    fn step(this: &SqlJsStatement) -> Result<bool, JsValue>;
    #[wasm_bindgen(method, catch)]
    fn get(this: &SqlJsStatement) -> Result<Array, JsValue>;
    #[wasm_bindgen(method, js_name = getColumnNames)]
    fn get_column_names(this: &SqlJsStatement) -> Array;
    #[wasm_bindgen(method)]
    fn reset(this: &SqlJsStatement) -> bool;
    #[wasm_bindgen(method)]
    fn free(this: &SqlJsStatement) -> bool;
}

fn message(e: &JsValue) -> String {
    e.dyn_ref::<js_sys::Error>()
        .map(|e| String::from(e.message()))
        .or_else(|| e.as_string())
        .unwrap_or_else(|| format!("{e:?}"))
}

fn to_js(v: &Value) -> JsValue {
    match v {
        Value::Null => JsValue::NULL,
        Value::Integer(i) => JsValue::from_f64(*i as f64),
        Value::Real(x) => JsValue::from_f64(*x),
        Value::Text(s) => JsValue::from_str(s),
        Value::Blob(b) => Uint8Array::from(b.as_slice()).into(),
    }
}

fn from_js(v: JsValue) -> Value {
    if v.is_null() || v.is_undefined() {
        Value::Null
    } else if let Some(x) = v.as_f64() {
        if x.fract() == 0.0 && x.abs() < 9.007_199_254_740_992e15 {
            Value::Integer(x as i64)
        } else {
            Value::Real(x)
        }
    } else if let Some(s) = v.as_string() {
        Value::Text(s)
    } else if let Some(b) = v.dyn_ref::<Uint8Array>() {
        Value::Blob(b.to_vec())
    } else {
        Value::Null
    }
}

/// sql.js as an `Engine`. Prepared statements are cached for the engine's lifetime and
/// freed when it is dropped (sql.js's `export()` frees them too, so an engine lives for
/// one call from JS).
pub struct SqlJsEngine<'a> {
    db: &'a SqlJsDatabase,
    statements: HashMap<String, SqlJsStatement>,
}

impl<'a> SqlJsEngine<'a> {
    /// Wraps a sql.js database.
    pub fn new(db: &'a SqlJsDatabase) -> Self {
        Self {
            db,
            statements: HashMap::new(),
        }
    }

    fn statement(&mut self, sql: &str) -> DbResult<&SqlJsStatement> {
        if !self.statements.contains_key(sql) {
            let stmt = self
                .db
                .prepare(sql)
                .map_err(|e| Error::sql(message(&e), sql))?;
            self.statements.insert(sql.to_owned(), stmt);
        }
        self.statements
            .get(sql)
            .ok_or_else(|| Error::sql("statement cache lost the statement", sql))
    }

    fn run(
        &mut self,
        sql: &str,
        params: &[Value],
        mut row: impl FnMut(Array),
    ) -> DbResult<Vec<String>> {
        let stmt = self.statement(sql)?;
        let values: Array = params.iter().map(to_js).collect();
        let result = (|| {
            stmt.bind(&values)
                .map_err(|e| Error::sql(message(&e), sql))?;
            let columns: Vec<String> = stmt
                .get_column_names()
                .iter()
                .map(|c| c.as_string().unwrap_or_default())
                .collect();
            while stmt.step().map_err(|e| Error::sql(message(&e), sql))? {
                row(stmt.get().map_err(|e| Error::sql(message(&e), sql))?);
            }
            Ok(columns)
        })();
        stmt.reset();
        result
    }
}

impl Drop for SqlJsEngine<'_> {
    fn drop(&mut self) {
        for (_, s) in self.statements.drain() {
            s.free();
        }
    }
}

impl Engine for SqlJsEngine<'_> {
    fn dialect(&self) -> Dialect {
        Dialect::Sqlite
    }

    fn execute_batch(&mut self, sql: &str) -> DbResult<()> {
        self.db
            .exec(sql)
            .map(|_| ())
            .map_err(|e| Error::sql(message(&e), sql))
    }

    fn execute(&mut self, sql: &str, params: &[Value]) -> DbResult<u64> {
        self.run(sql, params, |_| {})?;
        Ok(self.db.get_rows_modified() as u64)
    }

    fn query(&mut self, sql: &str, params: &[Value]) -> DbResult<Rows> {
        let mut rows = Vec::new();
        let columns = self.run(sql, params, |r| rows.push(r.iter().map(from_js).collect()))?;
        Ok(Rows { columns, rows })
    }

    fn insert_rows(&mut self, sql: &str, width: usize, params: &[Value]) -> DbResult<u64> {
        fewimu_motiondb::whole_rows(sql, width, params)?;
        // Several rows per statement (`VALUES (…), (…), …`), so the crossings into sql.js
        // are per block of rows, not per row; other statement shapes run row by row.
        let per_statement = (32_000 / width).clamp(1, 256);
        let rows = params.len() / width;
        let mut n = 0u64;
        let mut start = 0;
        while start < rows {
            let k = per_statement.min(rows - start);
            let chunk = &params[start * width..(start + k) * width];
            match fewimu_motiondb::multi_row_insert(sql, width, k) {
                Some(text) => {
                    self.run(&text, chunk, |_| {})?;
                    n += self.db.get_rows_modified() as u64;
                }
                None => {
                    for row in chunk.chunks_exact(width) {
                        n += self.execute(sql, row)?;
                    }
                }
            }
            start += k;
        }
        Ok(n)
    }
}

#[wasm_bindgen(typescript_custom_section)]
const TS: &str = r#"
/** A declared parameter of a saved query. */
export interface SavedQueryParam { name: string; type: string; default: string | null }
/** A saved query of `schema/queries/`. */
export interface SavedQuery { name: string; title: string; description: string; schema: string; params: SavedQueryParam[]; sql: string }
/** A saved query's statement with `?N` placeholders and its bound values, for sql.js's `stmt.bind(params)`. */
export interface BoundQuery { sql: string; params: (string | number | null)[] }
/** How `importFiles` stores the files; all optional. */
export interface ImportFilesOptions { timestamp?: string; subjects?: "human" | "quadruped"; source?: string; synthesized?: boolean }
/** What `importFiles` did (`seconds` is 0: the caller times it). */
export interface ImportSummary {
  files: number; duplicates: number; ignored: number; rows: Record<string, number>; total_rows: number;
  seconds: number; rows_per_second: number; errors: { path: string; cause: string }[];
  warnings: { path: string; warning: string }[];
}
/** Which takes a motion tensor holds. */
export interface TensorSpec { actors: string[]; classes: string[]; repetitions: number; frames: number; source?: string | null }
/** A motion tensor: `data` is `shape` row-major; `motions` the motion id per slot, null where no take. */
export interface MotionTensor { shape: number[]; channels: string[]; motions: (number | null)[]; data: Float32Array }
/** What `migrateDatabase` did: `renamed` is empty when the database was current. */
export interface Migration { renamed: string[]; syncRows: number; blobs: number; summary: string }
/** One of the dissertation's example queries as printed (literal values). */
export interface DissertationQuery { id: string; title: string; sql: string }
"#;

/// Brings a database written by an older schema (version 1, before the dissertation's
/// attribute names) up to this one, in place and in one transaction: the columns renamed,
/// sync frames in seconds, frame-blob channels renamed. A current database is left alone.
#[wasm_bindgen(js_name = migrateDatabase, unchecked_return_type = "Migration")]
pub fn migrate_database(db: &SqlJsDatabase) -> Result<JsValue, JsError> {
    const F: &str = "migrateDatabase";
    let mut engine = SqlJsEngine::new(db);
    let done = fewimu_motiondb::migrate::migrate(&mut engine).map_err(|e| js_error(F, e))?;
    js::to_js(
        F,
        &serde_json::json!({
            "renamed": done.renamed,
            "syncRows": done.sync_rows,
            "blobs": done.blobs,
            "summary": if done.is_empty() { String::new() } else { done.summary() },
        }),
    )
}

/// The dissertation's example queries (§2.1.4.2, §2.2.3.2) as printed, with literal
/// values: `schema/dissertation/queries.sql`.
#[wasm_bindgen(js_name = dissertationQueries, unchecked_return_type = "DissertationQuery[]")]
pub fn dissertation_queries() -> Result<JsValue, JsError> {
    let list: Vec<serde_json::Value> = fewimu_motiondb::dissertation_queries()
        .iter()
        .map(|q| serde_json::json!({ "id": q.id, "title": q.title, "sql": q.sql }))
        .collect();
    js::to_js("dissertationQueries", &list)
}

/// The saved queries of `schema/queries/`.
#[wasm_bindgen(js_name = savedQueries, unchecked_return_type = "SavedQuery[]")]
pub fn saved_queries() -> Result<JsValue, JsError> {
    const F: &str = "savedQueries";
    let all = fewimu_motiondb::saved_queries().map_err(|e| js_error(F, e))?;
    let list: Vec<serde_json::Value> = all
        .iter()
        .map(|q| {
            serde_json::json!({
                "name": q.name,
                "title": q.title,
                "description": q.description,
                "schema": q.schema,
                "params": q.params.iter().map(|p| serde_json::json!({
                    "name": p.name, "type": p.kind.name(), "default": p.default
                })).collect::<Vec<_>>(),
                "sql": q.sql,
            })
        })
        .collect();
    js::to_js(F, &list)
}

/// Binds a saved query's parameters: `params` is `{name: "value", …}` (strings; other
/// values are read as their JSON text; missing ones take their defaults).
#[wasm_bindgen(js_name = bindSavedQuery, unchecked_return_type = "BoundQuery")]
pub fn bind_saved_query(
    name: &str,
    #[wasm_bindgen(unchecked_param_type = "Record<string, string> | undefined")] params: JsValue,
) -> Result<JsValue, JsError> {
    const F: &str = "bindSavedQuery";
    let fail = |e: String| js_error(F, e);
    let q = fewimu_motiondb::saved_query(name).map_err(|e| fail(e.to_string()))?;
    let given: Option<serde_json::Map<String, serde_json::Value>> =
        js::from_js(F, "params", params)?;
    let given: Vec<(String, String)> = given
        .unwrap_or_default()
        .into_iter()
        .map(|(k, v)| {
            let text = match v {
                serde_json::Value::String(s) => s,
                other => other.to_string(),
            };
            (k, text)
        })
        .collect();
    let values = fewimu_motiondb::bind_values(&q, &given).map_err(|e| fail(e.to_string()))?;
    let (sql, _) = fewimu_motiondb::bind_named(&q.sql, &[]).map_err(|e| fail(e.to_string()))?;
    js::to_js(
        F,
        &serde_json::json!({
            "sql": sql,
            "params": values.iter().map(Value::to_json).collect::<Vec<_>>(),
        }),
    )
}

#[derive(Default, Deserialize)]
#[serde(default)]
struct ImportFilesOptions {
    timestamp: Option<String>,
    subjects: Option<String>,
    source: Option<String>,
    synthesized: Option<bool>,
}

/// Imports files into a sql.js database with the same mapping as `fewimu import`.
/// `paths[i]` names `contents[i]` (relative paths keep folders, which is how an AMC finds
/// its ASF); `options`: `{timestamp: ISO 8601, subjects: "human"|"quadruped", source,
/// synthesized}`, all optional. Returns the summary (`files`, `duplicates`, `ignored`,
/// `rows`, `total_rows`, `seconds` = 0 — the caller times it — and `errors: [{path,
/// cause}]`). Each file runs in its own transaction; a bad file is reported and leaves
/// nothing behind.
#[wasm_bindgen(js_name = importFiles, unchecked_return_type = "ImportSummary")]
pub fn import_files_js(
    db: &SqlJsDatabase,
    paths: Vec<String>,
    contents: Vec<Uint8Array>,
    #[wasm_bindgen(unchecked_param_type = "ImportFilesOptions | undefined")] options: JsValue,
) -> Result<JsValue, JsError> {
    const F: &str = "importFiles";
    let fail = |e: String| js_error(F, e);
    if paths.len() != contents.len() {
        return Err(fail(format!(
            "{} paths but {} file contents",
            paths.len(),
            contents.len()
        )));
    }
    let given: Option<ImportFilesOptions> = js::from_js(F, "options", options)?;
    let mut options = ImportOptions::default();
    if let Some(o) = given {
        if let Some(t) = o.timestamp {
            options.timestamp = t;
        }
        match o.subjects.as_deref() {
            None | Some("human") => {}
            Some("quadruped") => options.subjects = Subjects::Quadruped,
            Some(other) => {
                return Err(fail(format!(
                    "subjects must be 'human' or 'quadruped', not '{other}'"
                )))
            }
        }
        if o.source.is_some() {
            options.source = o.source;
        }
        if let Some(s) = o.synthesized {
            options.synthesized = s;
        }
        options.annotator = "fewimu web import".to_owned();
    }
    let files: Vec<SourceFile> = paths
        .into_iter()
        .zip(contents)
        .map(|(p, c)| SourceFile::new(p, c.to_vec()))
        .collect();
    let mut engine = SqlJsEngine::new(db);
    engine
        .execute_batch("PRAGMA foreign_keys = ON")
        .map_err(|e| fail(e.to_string()))?;
    let summary = import_files(&mut engine, &files, &options, &mut |_, _, _| true);
    js::to_js(F, &summary.to_json(0.0))
}

/// A take's frames as one `Float32Array` (frames × channels, row-major) with its channel
/// names, read from the take's frame blob in one step.
#[wasm_bindgen(js_name = Frames)]
pub struct JsFrames {
    frame_count: usize,
    channels: Vec<String>,
    data: Vec<f32>,
}

#[wasm_bindgen(js_class = Frames)]
impl JsFrames {
    /// Number of frames.
    #[wasm_bindgen(getter, js_name = frameCount)]
    pub fn frame_count(&self) -> usize {
        self.frame_count
    }
    /// Channel names, `<joint or marker>.<column>`.
    #[wasm_bindgen(getter)]
    pub fn channels(&self) -> Vec<String> {
        self.channels.clone()
    }
    /// `frameCount × channels.length` values (NaN where a row holds NULL).
    #[wasm_bindgen(getter)]
    pub fn data(&self) -> Vec<f32> {
        self.data.clone()
    }
}

/// Loads one take (`fileTable`: `amc_file`, `bvh_file`, `c3d_file`, `trc_file`,
/// `xsens_file` or `imu_file`; `fileId` its id) from a sql.js database as [`JsFrames`];
/// `fromRows = true` reads the relational rows instead of the frame blob (slower, the
/// source of truth).
#[wasm_bindgen(js_name = loadFrames)]
pub fn load_frames_js(
    db: &SqlJsDatabase,
    file_table: &str,
    file_id: f64,
    from_rows: Option<bool>,
) -> Result<JsFrames, JsError> {
    let mut engine = SqlJsEngine::new(db);
    let id = file_id as i64;
    let f = if from_rows.unwrap_or(false) {
        let channels = fewimu_motiondb::load_frames(&mut engine, file_table, id)
            .ok()
            .map(|f| f.channels);
        fewimu_motiondb::frames_from_rows(&mut engine, file_table, id, channels.as_deref())
    } else {
        fewimu_motiondb::load_frames(&mut engine, file_table, id)
    }
    .map_err(|e| js_error("loadFrames", e))?;
    Ok(JsFrames {
        frame_count: f.frame_count,
        channels: f.channels,
        data: f.data,
    })
}

/// A motion tensor (dissertation §2.1.6.2) from a sql.js database: `spec` is
/// `{actors: [...], classes: [...], repetitions: n, frames: n, source?: "HDM05"}`.
/// Returns `{shape: [actors, classes, repetitions, frames, dofs], channels, motions
/// (motion id per slot, null where no take), data: Float32Array}`.
#[wasm_bindgen(js_name = motionTensor, unchecked_return_type = "MotionTensor")]
pub fn motion_tensor_js(
    db: &SqlJsDatabase,
    #[wasm_bindgen(unchecked_param_type = "TensorSpec")] spec: JsValue,
) -> Result<js_sys::Object, JsError> {
    const F: &str = "motionTensor";
    let fail = |e: String| js_error(F, e);
    let v: serde_json::Value = js::from_js(F, "spec", spec)?;
    let strings = |key: &str| -> Result<Vec<String>, JsError> {
        v.get(key)
            .and_then(|a| a.as_array())
            .ok_or_else(|| fail(format!("spec.{key} must be a list of names")))?
            .iter()
            .map(|s| {
                s.as_str()
                    .map(str::to_owned)
                    .ok_or_else(|| fail(format!("spec.{key} must hold strings")))
            })
            .collect()
    };
    let number = |key: &str| -> Result<usize, JsError> {
        v.get(key)
            .and_then(|n| n.as_u64())
            .map(|n| n as usize)
            .ok_or_else(|| fail(format!("spec.{key} must be a whole number")))
    };
    let spec = fewimu_motiondb::TensorSpec {
        actors: strings("actors")?,
        classes: strings("classes")?,
        repetitions: number("repetitions")?,
        frames: number("frames")?,
        source: v.get("source").and_then(|s| s.as_str()).map(str::to_owned),
    };
    let mut engine = SqlJsEngine::new(db);
    let t = fewimu_motiondb::motion_tensor(&mut engine, &spec).map_err(|e| fail(e.to_string()))?;
    let out = js_sys::Object::new();
    let set =
        |k: &str, v: JsValue| js_sys::Reflect::set(&out, &JsValue::from_str(k), &v).map(|_| ());
    let shape: Array = t
        .shape
        .iter()
        .map(|&n| JsValue::from_f64(n as f64))
        .collect();
    let channels: Array = t.channels.iter().map(|c| JsValue::from_str(c)).collect();
    let motions: Array = t
        .motions
        .iter()
        .map(|m| m.map_or(JsValue::NULL, |m| JsValue::from_f64(m as f64)))
        .collect();
    set("shape", shape.into())
        .and_then(|_| set("channels", channels.into()))
        .and_then(|_| set("motions", motions.into()))
        .and_then(|_| set("data", js_sys::Float32Array::from(t.data.as_slice()).into()))
        .map_err(|e| fail(message(&e)))?;
    Ok(out)
}

/// Loads a skeletal take (`fileTable`: `amc_file` or `bvh_file`; `fileId` its id) from a
/// sql.js database as a [`crate::motion::JsMotion`]: the stored skeleton rows and values
/// (frame blob, else rows) become local transforms again, ready for `forwardKinematics`.
#[wasm_bindgen(js_name = loadSkeletalTake)]
pub fn load_skeletal_take_js(
    db: &SqlJsDatabase,
    file_table: &str,
    file_id: f64,
) -> Result<crate::motion::JsMotion, JsError> {
    if !(file_id.is_finite() && file_id.fract() == 0.0) {
        return Err(js_error(
            "loadSkeletalTake",
            format!("fileId must be a whole number, got {file_id}"),
        ));
    }
    let mut engine = SqlJsEngine::new(db);
    fewimu_motiondb::skeletal_take(&mut engine, file_table, file_id as i64)
        .map(|t| crate::motion::JsMotion(t.motion))
        .map_err(|e| js_error("loadSkeletalTake", e))
}
