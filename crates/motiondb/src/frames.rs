//! Bulk frame retrieval: a take's rows as one flat `f32` array (frames × channels).
//!
//! Two paths give the same numbers: [`frames_from_rows`] reads the relational
//! `<sensor>_data` rows (the source of truth), and [`load_frames`] reads the derived
//! `frame_blob` row the importer writes next to them (one read per take, which is what
//! makes retrieval into a `Float32Array` fast in the browser). [`refresh_frame_blob`]
//! rebuilds the blob from the rows after the rows were edited.

use crate::engine::Engine;
use crate::error::{Error, Result};
use crate::value::Value;

/// A take's values, `frame_count × channels.len()` row-major in `data`.
#[derive(Debug, Clone, PartialEq)]
pub struct Frames {
    /// Number of frames.
    pub frame_count: usize,
    /// Channel names, `<joint or marker>.<column>` (e.g. `lfemur.rx`, `LFHD.x`).
    pub channels: Vec<String>,
    /// The values; NaN where the row holds NULL.
    pub data: Vec<f32>,
}

/// The `<sensor>_file` tables with a frame table this module can read.
pub const FRAME_TABLES: &[&str] = &[
    "amc_file",
    "bvh_file",
    "c3d_file",
    "trc_file",
    "xsens_file",
    "imu_file",
];

fn check_table(file_table: &str) -> Result<()> {
    if FRAME_TABLES.contains(&file_table) {
        Ok(())
    } else {
        Err(Error::Import(format!(
            "no frame data for table '{file_table}' (one of {})",
            FRAME_TABLES.join(", ")
        )))
    }
}

/// Stores `values` (frames × channels) as the `frame_blob` of a file, replacing any.
pub fn put_frame_blob<E: Engine + ?Sized>(
    e: &mut E,
    file_table: &str,
    file_id: i64,
    frames: usize,
    channels: &[String],
    values: &[f32],
) -> Result<()> {
    check_table(file_table)?;
    if values.len() != frames * channels.len() {
        return Err(Error::Import(format!(
            "frame blob of {file_table} {file_id}: {} values are not {frames} frames × {} channels",
            values.len(),
            channels.len()
        )));
    }
    let mut bytes = Vec::with_capacity(4 * values.len());
    for v in values {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    e.execute(
        "DELETE FROM frame_blob WHERE file_table = ?1 AND file_id = ?2",
        &[file_table.into(), file_id.into()],
    )?;
    e.execute(
        "INSERT INTO frame_blob (file_table, file_id, frame_count, channel_count, channels, data) \
         VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
        &[
            file_table.into(),
            file_id.into(),
            (frames as i64).into(),
            (channels.len() as i64).into(),
            channels.join(" ").into(),
            Value::Blob(bytes),
        ],
    )?;
    Ok(())
}

/// Decodes a `frame_blob.data` value (little-endian f32).
pub fn decode_blob(bytes: &[u8]) -> Vec<f32> {
    bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

/// A file's frames from its `frame_blob` row.
pub fn load_frames<E: Engine + ?Sized>(
    e: &mut E,
    file_table: &str,
    file_id: i64,
) -> Result<Frames> {
    check_table(file_table)?;
    let rows = e.query(
        "SELECT frame_count, channel_count, channels, data FROM frame_blob \
         WHERE file_table = ?1 AND file_id = ?2",
        &[file_table.into(), file_id.into()],
    )?;
    if rows.is_empty() {
        return Err(Error::Import(format!(
            "{file_table} {file_id} has no frame_blob (import it with frame blobs, or call refresh_frame_blob)"
        )));
    }
    let frame_count: i64 = rows.get(0, 0)?;
    let channel_count: i64 = rows.get(0, 1)?;
    let names: String = rows.get(0, 2)?;
    let data: Vec<u8> = rows.get(0, 3)?;
    let channels: Vec<String> = names.split_whitespace().map(str::to_owned).collect();
    let data = decode_blob(&data);
    if channels.len() as i64 != channel_count || data.len() as i64 != frame_count * channel_count {
        return Err(Error::Import(format!(
            "frame_blob of {file_table} {file_id} is inconsistent: {} channels named, {channel_count} \
             declared, {} values for {frame_count} frames",
            channels.len(),
            data.len()
        )));
    }
    Ok(Frames {
        frame_count: frame_count as usize,
        channels,
        data,
    })
}

/// The data table, its entity column and name table, and its value columns.
fn layout(
    file_table: &str,
) -> (
    &'static str,
    &'static str,
    &'static str,
    &'static [&'static str],
) {
    const JOINT7: &[&str] = &["tx", "ty", "tz", "rx", "ry", "rz", "l"];
    const JOINT6: &[&str] = &["tx", "ty", "tz", "rx", "ry", "rz"];
    const XYZ: &[&str] = &["x", "y", "z"];
    match file_table {
        "amc_file" => ("amc_data", "joint_id", "joints", JOINT7),
        "bvh_file" => ("bvh_data", "joint_id", "joints", JOINT6),
        "c3d_file" => ("c3d_data", "marker_id", "markers", XYZ),
        "trc_file" => ("trc_data", "marker_id", "markers", XYZ),
        "xsens_file" => (
            "xsens_data",
            "sensor_id",
            "xsens_info",
            &[
                "sens_ornt_w",
                "sens_ornt_x",
                "sens_ornt_y",
                "sens_ornt_z",
                "sens_acc_x",
                "sens_acc_y",
                "sens_acc_z",
                "sens_gyr_x",
                "sens_gyr_y",
                "sens_gyr_z",
                "sens_mag_x",
                "sens_mag_y",
                "sens_mag_z",
            ],
        ),
        _ => (
            "imu_data",
            "sensor_id",
            "imu_sensor",
            &[
                "acc_x_mps2",
                "acc_y_mps2",
                "acc_z_mps2",
                "gyr_x_rads",
                "gyr_y_rads",
                "gyr_z_rads",
                "mag_x_ut",
                "mag_y_ut",
                "mag_z_ut",
                "temperature_c",
            ],
        ),
    }
}

/// A file's frames read from its relational rows, in the channel order `channels`
/// (`<name>.<column>`, as [`load_frames`] returns them) — or, when `channels` is `None`,
/// every non-NULL column of every entity, entities by id. For the IMU tables the
/// entity name is the sensor's id.
pub fn frames_from_rows<E: Engine + ?Sized>(
    e: &mut E,
    file_table: &str,
    file_id: i64,
    channels: Option<&[String]>,
) -> Result<Frames> {
    check_table(file_table)?;
    let (data_table, entity, names_table, columns) = layout(file_table);
    let name_col = if names_table == "joints" {
        "n.name"
    } else if names_table == "markers" {
        "n.label"
    } else {
        "CAST(n.id AS TEXT)"
    };
    let sql = format!(
        "SELECT d.frame, {name_col}, {cols} FROM {data_table} d JOIN {names_table} n ON n.id = d.{entity} \
         WHERE d.{file_table}_id = ?1 ORDER BY d.frame, d.{entity}",
        cols = columns.iter().map(|c| format!("d.{c}")).collect::<Vec<_>>().join(", ")
    );
    let rows = e.query(&sql, &[file_id.into()])?;
    let mut frame_count = 0usize;
    // Channel list: given, or discovered from the first frame's non-NULL cells.
    let owned: Vec<String>;
    let channels: &[String] = match channels {
        Some(c) => c,
        None => {
            let mut found = Vec::new();
            for r in 0..rows.len() {
                let f: i64 = rows.get(r, 0)?;
                if f != 0 {
                    break;
                }
                let name: String = rows.get(r, 1)?;
                for (k, c) in columns.iter().enumerate() {
                    if rows.rows[r][2 + k] != Value::Null {
                        found.push(format!("{name}.{c}"));
                    }
                }
            }
            owned = found;
            &owned
        }
    };
    let index: std::collections::HashMap<&str, usize> = channels
        .iter()
        .enumerate()
        .map(|(i, c)| (c.as_str(), i))
        .collect();
    let n = channels.len();
    let mut data: Vec<f32> = Vec::new();
    let mut key = String::new();
    for r in 0..rows.len() {
        let f = rows.get::<i64>(r, 0)? as usize;
        if f + 1 > frame_count {
            frame_count = f + 1;
            data.resize(frame_count * n, f32::NAN);
        }
        let name: String = rows.get(r, 1)?;
        for (k, c) in columns.iter().enumerate() {
            key.clear();
            key.push_str(&name);
            key.push('.');
            key.push_str(c);
            if let Some(&i) = index.get(key.as_str()) {
                data[f * n + i] = match rows.rows[r][2 + k] {
                    Value::Real(v) => v as f32,
                    Value::Integer(v) => v as f32,
                    _ => f32::NAN,
                };
            }
        }
    }
    Ok(Frames {
        frame_count,
        channels: channels.to_vec(),
        data,
    })
}

/// Rebuilds a file's `frame_blob` from its rows, keeping the blob's channel order when
/// one exists.
pub fn refresh_frame_blob<E: Engine + ?Sized>(
    e: &mut E,
    file_table: &str,
    file_id: i64,
) -> Result<Frames> {
    let existing = load_frames(e, file_table, file_id).ok().map(|f| f.channels);
    let frames = frames_from_rows(e, file_table, file_id, existing.as_deref())?;
    put_frame_blob(
        e,
        file_table,
        file_id,
        frames.frame_count,
        &frames.channels,
        &frames.data,
    )?;
    Ok(frames)
}
