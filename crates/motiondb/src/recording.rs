//! Sensor recordings written live into the database (the Sensors view's recorder), in
//! the layout the importers write (`schema/008_imu.sql`, `schema/014_sensor_recording.sql`):
//!
//! - a `motion` (file_type `imu`, source `recorded`);
//! - per sensor an `imu_sensor` (device, serial = the sensor's id; shared across
//!   recordings) and an `imu_file` (path `serial:<protocol>/<id>`) whose `imu_data` rows
//!   are its samples: frame = packet counter minus the sensor's first counter (a dropped
//!   packet is a missing frame), joint = its [`Site`]'s joint; orientation quaternions go
//!   to `imu_orientation`;
//! - the typed annotations as keywords ([`keywords_of`]; found by exact name, as the
//!   importers find them, else added under `miscellaneous`), one `annotations` row each
//!   spanning the recording;
//! - what the schema has no column for (protocol, first counters, calibration, decoder
//!   counts, events, the typed text) as one JSON row of `imu_recording`.
//!
//! Every call is one transaction: a batch goes in whole or not at all. Nothing is kept
//! in memory between calls, so a restarted worker continues a recording from the rows.

use crate::engine::{has_table, transaction, Engine};
use crate::error::{Error, Result};
use crate::keywords::{insert_keyword, keyword_id};
use crate::sites::Site;
use crate::value::Value;
use serde::Serialize;
use serde_json::{json, Map, Value as Json};
use std::collections::BTreeMap;

/// The `annotations.annotator` of the recorder's rows.
pub const ANNOTATOR: &str = "fewimu sensors view";
/// Where a typed keyword the hierarchy does not know goes.
pub const NEW_KEYWORD_PARENT: &str = "miscellaneous";
/// The longest keyword taken from typed annotations, characters.
pub const MAX_KEYWORD_CHARS: usize = 80;
/// The most decoder events a recording's metadata keeps (the newest).
pub const MAX_EVENTS: usize = 200;

/// The typed annotations as keywords: split on commas, semicolons and new lines, inner
/// white space collapsed, empty and over-long ones dropped, each once (exact match).
pub fn keywords_of(text: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for part in text.split([',', ';', '\n']) {
        let w = part.split_whitespace().collect::<Vec<_>>().join(" ");
        if !w.is_empty() && w.chars().count() <= MAX_KEYWORD_CHARS && !out.contains(&w) {
            out.push(w);
        }
    }
    out
}

/// A recording just started.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Started {
    /// Its `motion.id`.
    pub motion_id: i64,
    /// Its name (the given one, else `recording <started_at>`).
    pub name: String,
}

/// Starts a recording: its motion, metadata row and annotations. `started_at` is ISO
/// 8601 (the caller's clock: this crate reads none).
pub fn start_recording<E: Engine + ?Sized>(
    e: &mut E,
    name: &str,
    annotations: &str,
    started_at: &str,
) -> Result<Started> {
    let name = match name.trim() {
        "" => format!(
            "recording {}",
            started_at.get(..19).unwrap_or(started_at).replace('T', " ")
        ),
        n => n.to_owned(),
    };
    ensure_tables(e)?;
    transaction(e, |e| {
        let motion_id: i64 = e
            .query(
                "INSERT INTO motion (name, file_type, source, synthesized) \
                 VALUES (?1, 'imu', 'recorded', 0) RETURNING id",
                &[name.as_str().into()],
            )?
            .get(0, 0)?;
        let meta = json!({
            "name": name, "annotations": annotations, "keywords": keywords_of(annotations),
            "sensors": {}, "stats": {}, "events": [],
        });
        e.execute(
            "INSERT INTO imu_recording (motion_id, started_at, meta) VALUES (?1, ?2, ?3)",
            &[motion_id.into(), started_at.into(), meta.to_string().into()],
        )?;
        annotate(e, motion_id, annotations, started_at, 0)?;
        Ok(Started { motion_id, name })
    })
}

/// Creates `imu_recording` and `imu_orientation` (`schema/014_sensor_recording.sql`) in
/// an image made before them.
fn ensure_tables<E: Engine + ?Sized>(e: &mut E) -> Result<()> {
    if has_table(e, "imu_recording")? && has_table(e, "imu_orientation")? {
        return Ok(());
    }
    let file = crate::schema::SCHEMA_FILES
        .iter()
        .find(|f| f.name.starts_with("014_sensor_recording"))
        .ok_or_else(|| Error::Recording("this build's schema has no imu_recording".into()))?;
    let sql = crate::to_dialect(file.sql, e.dialect(), file.name)?;
    e.execute_batch(&sql)
}

/// One batch of samples, `n` of them: `sensor[i]` indexes the batch's sensor list,
/// `frame[i]` is the sample's frame; `acc_mps2`, `gyr_rads`, `mag` 3 values per sample
/// and `quat` (w, x, y, z) 4, NaN where absent.
#[derive(Debug, Clone, Copy)]
pub struct Batch<'a> {
    /// Index into the sensor list, per sample.
    pub sensor: &'a [u16],
    /// Frame per sample (the packet counter minus the sensor's first).
    pub frame: &'a [f64],
    /// Specific force, m/s², 3 per sample.
    pub acc_mps2: &'a [f32],
    /// Angular velocity, rad/s, 3 per sample.
    pub gyr_rads: &'a [f32],
    /// Magnetic field in the sensor's unit, 3 per sample.
    pub mag: &'a [f32],
    /// Orientation w, x, y, z, 4 per sample (or empty).
    pub quat: &'a [f32],
}

/// What else an append carries.
#[derive(Debug, Clone, Default)]
pub struct AppendExtras {
    /// The decoders' counts per port (replaces the stored ones).
    pub stats: Option<Json>,
    /// New decoder events (appended; the newest [`MAX_EVENTS`] are kept).
    pub events: Vec<Json>,
    /// The typed annotations now (re-annotates when they changed).
    pub annotations: Option<String>,
    /// Set on the last append: the recording's `stopped_at`, ISO 8601.
    pub stopped_at: Option<String>,
    /// Now, ISO 8601 (annotation timestamps).
    pub now: String,
}

/// What an append stored.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Appended {
    /// The recording's motion.
    pub motion_id: i64,
    /// Samples stored by this call.
    pub appended: usize,
    /// Per sensor key: frames stored so far (last frame + 1).
    pub frames: BTreeMap<String, i64>,
}

struct FileState {
    file_id: i64,
    sensor_id: i64,
    joint_id: Option<i64>,
    max_frame: i64,
}

fn err(motion_id: i64, what: String) -> Error {
    Error::Recording(format!("recording {motion_id}: {what}"))
}

/// Appends a batch to recording `motion_id`. `sensors` lists the batch's sensors as
/// objects `{key, id, device?, protocol, site?, rateHz?, …}` (the rest is kept in the
/// metadata as given); a sensor is new the first time its key comes. A frame not after
/// the last one stored for its sensor is refused (a reconnection continues after it),
/// and so is a sample of a sensor the list does not have: the whole batch then stores
/// nothing.
pub fn append_recording<E: Engine + ?Sized>(
    e: &mut E,
    motion_id: i64,
    sensors: &[Json],
    batch: &Batch<'_>,
    extras: &AppendExtras,
) -> Result<Appended> {
    check_batch(motion_id, sensors.len(), batch)?;
    transaction(e, |e| {
        let mut meta = read_meta(e, motion_id)?;
        let mut files = Vec::with_capacity(sensors.len());
        for info in sensors {
            files.push(sensor_file(e, motion_id, &mut meta, info)?);
        }
        insert_samples(e, motion_id, sensors, &mut files, batch)?;
        let mut last = 0;
        for f in &files {
            e.execute(
                "UPDATE imu_file SET frame_count = ?1 WHERE id = ?2",
                &[(f.max_frame + 1).into(), f.file_id.into()],
            )?;
            last = last.max(f.max_frame);
        }
        update_meta(e, motion_id, &mut meta, extras, last)?;
        let frames = meta["sensors"]
            .as_object()
            .map(|m| {
                m.iter()
                    .filter_map(|(k, v)| Some((k.clone(), v.get("fileId")?.as_i64()?)))
                    .collect::<Vec<_>>()
            })
            .unwrap_or_default();
        let mut out = BTreeMap::new();
        for (key, file_id) in frames {
            out.insert(key, max_frame(e, file_id)? + 1);
        }
        Ok(Appended {
            motion_id,
            appended: batch.frame.len(),
            frames: out,
        })
    })
}

fn check_batch(motion_id: i64, sensors: usize, b: &Batch<'_>) -> Result<()> {
    let n = b.frame.len();
    let lens = [
        ("sensor", b.sensor.len(), n),
        ("acc", b.acc_mps2.len(), 3 * n),
        ("gyr", b.gyr_rads.len(), 3 * n),
        ("mag", b.mag.len(), 3 * n),
    ];
    for (what, got, want) in lens {
        if got != want {
            return Err(err(
                motion_id,
                format!("{what} has {got} values for {n} samples (needs {want})"),
            ));
        }
    }
    if !b.quat.is_empty() && b.quat.len() != 4 * n {
        return Err(err(
            motion_id,
            format!(
                "quat has {} values for {n} samples (needs {})",
                b.quat.len(),
                4 * n
            ),
        ));
    }
    if let Some(i) = b.sensor.iter().position(|&s| usize::from(s) >= sensors) {
        return Err(err(
            motion_id,
            format!(
                "sample {i}: sensor {} is not among the {sensors} listed",
                b.sensor[i]
            ),
        ));
    }
    if let Some(i) = b
        .frame
        .iter()
        .position(|f| !(f.is_finite() && *f >= 0.0 && f.fract() == 0.0))
    {
        return Err(err(
            motion_id,
            format!("sample {i}: frame {} is not a frame number", b.frame[i]),
        ));
    }
    Ok(())
}

fn read_meta<E: Engine + ?Sized>(e: &mut E, motion_id: i64) -> Result<Json> {
    recording_meta(e, motion_id)?
        .ok_or_else(|| err(motion_id, "is not in the open database".into()))
}

/// A recording's metadata (`imu_recording.meta`), or `None` for a motion that is not a
/// recording (or an image without the table).
pub fn recording_meta<E: Engine + ?Sized>(e: &mut E, motion_id: i64) -> Result<Option<Json>> {
    if !has_table(e, "imu_recording")? {
        return Ok(None);
    }
    let rows = e.query(
        "SELECT meta FROM imu_recording WHERE motion_id = ?1",
        &[motion_id.into()],
    )?;
    if rows.is_empty() {
        return Ok(None);
    }
    let text: String = rows.get(0, 0)?;
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| err(motion_id, format!("its metadata is not JSON ({e})")))
}

fn text<'a>(info: &'a Json, key: &str) -> Option<&'a str> {
    info.get(key)
        .and_then(Json::as_str)
        .filter(|s| !s.is_empty())
}

/// The file of one listed sensor: found in the metadata, else created; its placement
/// and rate brought up to date.
fn sensor_file<E: Engine + ?Sized>(
    e: &mut E,
    motion_id: i64,
    meta: &mut Json,
    info: &Json,
) -> Result<FileState> {
    let key = text(info, "key")
        .ok_or_else(|| err(motion_id, format!("a sensor without a key: {info}")))?;
    let id = text(info, "id").ok_or_else(|| err(motion_id, format!("sensor {key} has no id")))?;
    let protocol = text(info, "protocol").unwrap_or("line");
    let device = text(info, "device").map(str::to_owned).unwrap_or_else(|| {
        if protocol == "xbus" {
            "Xsens (Xbus)"
        } else {
            "line protocol"
        }
        .into()
    });
    let rate = info
        .get("rateHz")
        .and_then(Json::as_f64)
        .filter(|r| *r > 0.0);
    let sensors = meta
        .as_object_mut()
        .ok_or_else(|| err(motion_id, "its metadata is not an object".into()))?
        .entry("sensors")
        .or_insert_with(|| json!({}));
    let known = sensors.get(key).cloned().unwrap_or_else(|| json!({}));
    let sensor_id = sensor_row(e, &device, id, protocol)?;
    let (file_id, max) = match known.get("fileId").and_then(Json::as_i64) {
        Some(file_id) => (file_id, max_frame(e, file_id)?),
        None => {
            let file_id: i64 = e
                .query(
                    "INSERT INTO imu_file (motion_id, path, frame_count, frame_rate, sync_frame) \
                     VALUES (?1, ?2, 0, ?3, NULL) RETURNING id",
                    &[
                        motion_id.into(),
                        format!("serial:{protocol}/{id}").into(),
                        rate.unwrap_or(100.0).into(),
                    ],
                )?
                .get(0, 0)?;
            (file_id, -1)
        }
    };
    let site = text(info, "site").and_then(Site::from_key);
    let joint_id = match site {
        Some(site) => Some(joint_row(e, site.joint())?),
        None => None,
    };
    // One placement per sensor and recording: a site chosen (or corrected) while
    // recording applies to the rows already stored too.
    let before = text(&known, "site").and_then(Site::from_key);
    if max >= 0 && before != site {
        e.execute(
            "UPDATE imu_data SET joint_id = ?1 WHERE imu_file_id = ?2",
            &[Value::from(joint_id), file_id.into()],
        )?;
    }
    if let Some(r) = rate.filter(|r| known.get("rateHz").and_then(Json::as_f64) != Some(*r)) {
        e.execute(
            "UPDATE imu_file SET frame_rate = ?1 WHERE id = ?2",
            &[r.into(), file_id.into()],
        )?;
    }
    let mut merged: Map<String, Json> = known.as_object().cloned().unwrap_or_default();
    if let Some(o) = info.as_object() {
        merged.extend(o.clone());
    }
    merged.insert("fileId".into(), file_id.into());
    merged.insert("sensorRowId".into(), sensor_id.into());
    if let Some(s) = sensors.as_object_mut() {
        s.insert(key.to_owned(), Json::Object(merged));
    }
    Ok(FileState {
        file_id,
        sensor_id,
        joint_id,
        max_frame: max,
    })
}

fn sensor_row<E: Engine + ?Sized>(
    e: &mut E,
    device: &str,
    serial: &str,
    protocol: &str,
) -> Result<i64> {
    let rows = e.query(
        "SELECT id FROM imu_sensor WHERE device = ?1 AND serial = ?2",
        &[device.into(), serial.into()],
    )?;
    if !rows.is_empty() {
        return rows.get(0, 0);
    }
    e.query(
        "INSERT INTO imu_sensor (device, serial, description) VALUES (?1, ?2, ?3) RETURNING id",
        &[
            device.into(),
            serial.into(),
            format!("live over Web Serial ({protocol})").into(),
        ],
    )?
    .get(0, 0)
}

fn joint_row<E: Engine + ?Sized>(e: &mut E, name: &str) -> Result<i64> {
    let rows = e.query("SELECT id FROM joints WHERE name = ?1", &[name.into()])?;
    if !rows.is_empty() {
        return rows.get(0, 0);
    }
    e.query(
        "INSERT INTO joints (name) VALUES (?1) RETURNING id",
        &[name.into()],
    )?
    .get(0, 0)
}

fn max_frame<E: Engine + ?Sized>(e: &mut E, file_id: i64) -> Result<i64> {
    let rows = e.query(
        "SELECT max(frame) FROM imu_data WHERE imu_file_id = ?1",
        &[file_id.into()],
    )?;
    Ok(rows.get::<Option<i64>>(0, 0)?.unwrap_or(-1))
}

fn finite(x: f32) -> Value {
    if x.is_finite() {
        Value::Real(f64::from(x))
    } else {
        Value::Null
    }
}

fn insert_samples<E: Engine + ?Sized>(
    e: &mut E,
    motion_id: i64,
    sensors: &[Json],
    files: &mut [FileState],
    b: &Batch<'_>,
) -> Result<()> {
    let n = b.frame.len();
    let mut data = Vec::with_capacity(13 * n);
    let mut quats = Vec::new();
    for i in 0..n {
        let s = usize::from(b.sensor[i]);
        let f = &mut files[s];
        let frame = b.frame[i] as i64;
        if frame <= f.max_frame {
            let key = text(&sensors[s], "key").unwrap_or("?");
            return Err(err(
                motion_id,
                format!(
                    "sample {i} of {key}: frame {frame} is not after the last stored ({})",
                    f.max_frame
                ),
            ));
        }
        data.extend([
            f.file_id.into(),
            frame.into(),
            f.sensor_id.into(),
            Value::from(f.joint_id),
        ]);
        for v in [b.acc_mps2, b.gyr_rads, b.mag] {
            data.extend(v[3 * i..3 * i + 3].iter().map(|&x| finite(x)));
        }
        if let Some(q) = b
            .quat
            .get(4 * i..4 * i + 4)
            .filter(|q| q.iter().all(|x| x.is_finite()))
        {
            quats.extend([f.file_id.into(), frame.into(), f.sensor_id.into()]);
            quats.extend(q.iter().map(|&x| Value::Real(f64::from(x))));
        }
        f.max_frame = frame;
    }
    e.insert_rows(
        "INSERT INTO imu_data (imu_file_id, frame, sensor_id, joint_id, acc_x_mps2, acc_y_mps2, \
         acc_z_mps2, gyr_x_rads, gyr_y_rads, gyr_z_rads, mag_x_ut, mag_y_ut, mag_z_ut) \
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)",
        13,
        &data,
    )?;
    if !quats.is_empty() {
        e.insert_rows(
            "INSERT INTO imu_orientation (imu_file_id, frame, sensor_id, quat_w, quat_x, quat_y, \
             quat_z) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)",
            7,
            &quats,
        )?;
    }
    Ok(())
}

fn update_meta<E: Engine + ?Sized>(
    e: &mut E,
    motion_id: i64,
    meta: &mut Json,
    x: &AppendExtras,
    last_frame: i64,
) -> Result<()> {
    if let Some(stats) = &x.stats {
        meta["stats"] = stats.clone();
    }
    if !x.events.is_empty() {
        let mut events = meta["events"].as_array().cloned().unwrap_or_default();
        events.extend(x.events.iter().cloned());
        let drop = events.len().saturating_sub(MAX_EVENTS);
        meta["events"] = Json::Array(events.split_off(drop));
    }
    if let Some(text) = &x.annotations {
        if meta["annotations"].as_str() != Some(text.as_str()) {
            e.execute(
                "DELETE FROM annotations WHERE motion_id = ?1 AND annotator = ?2",
                &[motion_id.into(), ANNOTATOR.into()],
            )?;
            annotate(e, motion_id, text, &x.now, last_frame)?;
            meta["annotations"] = text.as_str().into();
            meta["keywords"] = json!(keywords_of(text));
        }
    }
    // The annotations span the recording (frames of its longest sensor).
    e.execute(
        "UPDATE annotations SET endframe = ?1 WHERE motion_id = ?2 AND annotator = ?3 AND endframe < ?1",
        &[last_frame.into(), motion_id.into(), ANNOTATOR.into()],
    )?;
    e.execute(
        "UPDATE imu_recording SET meta = ?1, stopped_at = ?2 WHERE motion_id = ?3",
        &[
            meta.to_string().into(),
            Value::from(x.stopped_at.clone()),
            motion_id.into(),
        ],
    )?;
    Ok(())
}

fn annotate<E: Engine + ?Sized>(
    e: &mut E,
    motion_id: i64,
    text: &str,
    timestamp: &str,
    end_frame: i64,
) -> Result<()> {
    for word in keywords_of(text) {
        let id = match keyword_id(e, &word)? {
            Some(id) => id,
            None => {
                // An image whose vocabulary lacks the category gets it at the top.
                if keyword_id(e, NEW_KEYWORD_PARENT)?.is_none() {
                    insert_keyword(e, NEW_KEYWORD_PARENT, None)?;
                }
                insert_keyword(e, &word, Some(NEW_KEYWORD_PARENT))?
            }
        };
        e.execute(
            "INSERT INTO annotations (annotator, timestamp, startframe, endframe, motion_id, \
             keyword_id) VALUES (?1, ?2, 0, ?3, ?4, ?5)",
            &[
                ANNOTATOR.into(),
                timestamp.into(),
                end_frame.into(),
                motion_id.into(),
                id.into(),
            ],
        )?;
    }
    Ok(())
}
