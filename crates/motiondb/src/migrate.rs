//! Images written by an older schema, brought up to this one when they are opened.
//!
//! Version 1 (before 2026-12-24) named some attributes in the project's style; version 2
//! uses the dissertation's names (Tables 2.1–2.3, 2.6): a data table's key to its file is
//! `<format>_file_id` (`amc_file_id`, `c3d_file_id`, …), `actors_motion.actors_id`,
//! `animal.type_id`, `motion_camera.m_id`/`c_id`, `markers.label`, marker positions
//! `x`/`y`/`z`, the Xsens channels `sens_ornt_w` … `sens_mag_z`, and `sync_frame` is
//! REAL seconds. [`migrate`] renames the columns in place (`ALTER TABLE … RENAME COLUMN`,
//! which also rewrites the indexes and foreign keys that name them), converts the sync
//! frames to seconds and renames the frame blobs' channels, in one transaction.

use crate::engine::{has_table, transaction, Engine};
use crate::error::Result;
use crate::Dialect;

/// `(table, version-1 name, version-2 name)` of every renamed column.
pub const RENAMED_COLUMNS: &[(&str, &str, &str)] = &[
    ("actors_motion", "actor_id", "actors_id"),
    ("animal", "animal_type_id", "type_id"),
    ("motion_camera", "motion_id", "m_id"),
    ("motion_camera", "camera_id", "c_id"),
    ("markers", "name", "label"),
    ("amc_data", "file_id", "amc_file_id"),
    ("bvh_data", "file_id", "bvh_file_id"),
    ("c3d_data", "file_id", "c3d_file_id"),
    ("c3d_data", "x_m", "x"),
    ("c3d_data", "y_m", "y"),
    ("c3d_data", "z_m", "z"),
    ("c3d_analog_channel", "file_id", "c3d_file_id"),
    ("c3d_analog_data", "file_id", "c3d_file_id"),
    ("c3d_event", "file_id", "c3d_file_id"),
    ("c3d_force_platform", "file_id", "c3d_file_id"),
    ("trc_data", "file_id", "trc_file_id"),
    ("trc_data", "x_m", "x"),
    ("trc_data", "y_m", "y"),
    ("trc_data", "z_m", "z"),
    ("xsens_data", "file_id", "xsens_file_id"),
    ("xsens_data", "ori_w", "sens_ornt_w"),
    ("xsens_data", "ori_x", "sens_ornt_x"),
    ("xsens_data", "ori_y", "sens_ornt_y"),
    ("xsens_data", "ori_z", "sens_ornt_z"),
    ("xsens_data", "acc_x_mps2", "sens_acc_x"),
    ("xsens_data", "acc_y_mps2", "sens_acc_y"),
    ("xsens_data", "acc_z_mps2", "sens_acc_z"),
    ("xsens_data", "gyr_x_rads", "sens_gyr_x"),
    ("xsens_data", "gyr_y_rads", "sens_gyr_y"),
    ("xsens_data", "gyr_z_rads", "sens_gyr_z"),
    ("xsens_data", "mag_x_au", "sens_mag_x"),
    ("xsens_data", "mag_y_au", "sens_mag_y"),
    ("xsens_data", "mag_z_au", "sens_mag_z"),
    ("name_map", "file_id", "xsens_file_id"),
    ("bone_sens_offset", "file_id", "xsens_file_id"),
    ("imu_data", "file_id", "imu_file_id"),
    ("imu_orientation", "file_id", "imu_file_id"),
    ("delsys_data", "file_id", "delsys_file_id"),
    ("delsys_emg_data", "file_id", "delsys_emg_file_id"),
];

/// The tables whose `sync_frame` version 1 held as a frame number (version 2: seconds):
/// every table of frames ([`crate::FRAME_TABLES`]) and the Delsys files. `motion_camera`
/// has no rate of its own; its sync frame is left as it was.
pub fn sync_frame_tables() -> impl Iterator<Item = &'static str> {
    crate::FRAME_TABLES
        .iter()
        .copied()
        .chain(["delsys_file", "delsys_emg_file"])
}

/// What [`migrate`] did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Migration {
    /// `table.old → new` of each column renamed.
    pub renamed: Vec<String>,
    /// File rows whose sync frame became seconds.
    pub sync_rows: u64,
    /// Frame blobs whose channel names were renamed.
    pub blobs: u64,
}

impl Migration {
    /// Whether the image was already current.
    pub fn is_empty(&self) -> bool {
        self.renamed.is_empty()
    }

    /// One line for a log or a warning.
    pub fn summary(&self) -> String {
        format!(
            "migrated an image of schema version 1 to the dissertation's attribute names: \
             {} columns renamed, {} sync frames converted to seconds, {} frame blobs' channels renamed",
            self.renamed.len(),
            self.sync_rows,
            self.blobs
        )
    }
}

fn columns<E: Engine + ?Sized>(e: &mut E, table: &str) -> Result<Vec<String>> {
    let sql = match e.dialect() {
        Dialect::Sqlite => "SELECT name FROM pragma_table_info(?1)",
        Dialect::Postgres => {
            "SELECT column_name FROM information_schema.columns \
             WHERE table_name = ?1 AND table_schema = current_schema()"
        }
    };
    let rows = e.query(sql, &[table.into()])?;
    (0..rows.len()).map(|r| rows.get::<String>(r, 0)).collect()
}

/// Whether `engine` holds a fewimu image of version 1: a `motion` table and an
/// `amc_data` keyed by `file_id` (every version-1 image has both). Any other database,
/// a current image or one that is not fewimu's, is not touched.
pub fn needs_migration<E: Engine + ?Sized>(e: &mut E) -> Result<bool> {
    Ok(has_table(e, "motion")?
        && has_table(e, "amc_data")?
        && columns(e, "amc_data")?.iter().any(|c| c == "file_id"))
}

/// Brings a version-1 image to version 2, in one transaction (so call it outside one).
/// A current image, or an empty database, is left alone (an empty [`Migration`]).
pub fn migrate<E: Engine + ?Sized>(e: &mut E) -> Result<Migration> {
    if !needs_migration(e)? {
        return Ok(Migration::default());
    }
    transaction(e, |e| {
        let mut done = Migration::default();
        for (table, old, new) in RENAMED_COLUMNS {
            if !has_table(e, table)? {
                continue;
            }
            let cols = columns(e, table)?;
            if cols.iter().any(|c| c == old) && !cols.iter().any(|c| c == new) {
                e.execute_batch(&format!("ALTER TABLE {table} RENAME COLUMN {old} TO {new}"))?;
                done.renamed.push(format!("{table}.{old} → {new}"));
            }
        }
        for table in sync_frame_tables() {
            if has_table(e, table)? {
                // PostgreSQL types a column strictly: version 1 declared it INTEGER.
                // (SQLite's INTEGER affinity keeps a fraction as it is.)
                if e.dialect() == Dialect::Postgres {
                    e.execute_batch(&format!(
                        "ALTER TABLE {table} ALTER COLUMN sync_frame TYPE DOUBLE PRECISION"
                    ))?;
                }
                done.sync_rows += e.execute(
                    &format!(
                        "UPDATE {table} SET sync_frame = CAST(sync_frame AS DOUBLE PRECISION) / frame_rate \
                         WHERE sync_frame IS NOT NULL"
                    ),
                    &[],
                )?;
            }
        }
        done.blobs = rename_blob_channels(e)?;
        Ok(done)
    })
}

/// Renames `<entity>.<old>` channels of the frame blobs to `<entity>.<new>`.
fn rename_blob_channels<E: Engine + ?Sized>(e: &mut E) -> Result<u64> {
    if !has_table(e, "frame_blob")? {
        return Ok(0);
    }
    let rows = e.query("SELECT file_table, file_id, channels FROM frame_blob", &[])?;
    let mut changed = 0;
    for r in 0..rows.len() {
        let file_table: String = rows.get(r, 0)?;
        let data_table = file_table.replace("_file", "_data");
        let names: String = rows.get(r, 2)?;
        let renamed: Vec<String> = names
            .split(' ')
            .map(|ch| {
                let Some((entity, column)) = ch.rsplit_once('.') else {
                    return ch.to_owned();
                };
                RENAMED_COLUMNS
                    .iter()
                    .find(|(t, old, _)| *t == data_table && *old == column)
                    .map_or_else(|| ch.to_owned(), |(_, _, new)| format!("{entity}.{new}"))
            })
            .collect();
        let renamed = renamed.join(" ");
        if renamed != names {
            e.execute(
                "UPDATE frame_blob SET channels = ?1 WHERE file_table = ?2 AND file_id = ?3",
                &[
                    renamed.into(),
                    file_table.into(),
                    rows.get::<i64>(r, 1)?.into(),
                ],
            )?;
            changed += 1;
        }
    }
    Ok(changed)
}
