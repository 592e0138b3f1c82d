//! IMU sources of the database: every `xsens_file` and `imu_file` with its motion,
//! actors, sensor and site ([`imu_files`]), and one of them read back as the
//! [`ImuRecording`] the file readers give ([`stored_imu`]), so an analysis takes a
//! database recording and a file the same way.

use crate::engine::{has_table, Engine};
use crate::error::{Error, Result};
use crate::sites::Site;
use crate::value::{Rows, Value};
use fewimu_formats::imu::{Gap, ImuChannel, ImuRecording, Quantity};
use serde::Serialize;
use std::collections::HashMap;

/// The two tables of IMU files.
pub const IMU_TABLES: &[&str] = &["xsens_file", "imu_file"];

/// An actor with what the biometrics need.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ActorInfo {
    /// `actors.id`.
    pub id: i64,
    /// `actors.name`.
    pub name: String,
    /// `actors.gender` (`m`, `f`, …), where known.
    pub gender: Option<String>,
    /// `actors.height_cm`, where known.
    pub height_cm: Option<f64>,
    /// `actors.age_years`, where known.
    pub age_years: Option<f64>,
}

/// One IMU file of the database.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ImuFile {
    /// `xsens_file` or `imu_file`.
    pub table: &'static str,
    /// Row id in `table`.
    pub id: i64,
    /// The `motion` it belongs to.
    pub motion_id: i64,
    /// The motion's name.
    pub motion: String,
    /// The motion's `source` (`recorded` for a Sensors-view recording).
    pub source: Option<String>,
    /// The motion's actors, `, `-separated (empty when none).
    pub actors: String,
    /// The motion's one actor, when it has exactly one (a take with several has no
    /// single subject).
    pub actor: Option<ActorInfo>,
    /// The source path recorded at import.
    pub path: String,
    /// The end of `path` that tells takes apart (`GaitData/1-1_lb.txt`).
    pub short_path: String,
    /// The sensor's device (`imu_sensor.device`) or name (`xsens_info.name`).
    pub sensor: String,
    /// The sensor's serial, where stored.
    pub serial: Option<String>,
    /// The joint it was stored under.
    pub joint: Option<String>,
    /// Its site: from the joint, else from the path.
    pub site: Option<Site>,
    /// Its biometrics placement (`lb`, `lf`, `rf`), from the site.
    pub placement: Option<&'static str>,
    /// `frame_count`.
    pub frame_count: i64,
    /// `frame_rate`, Hz.
    pub rate_in_hz: f64,
    /// `frame_count / frame_rate`, s.
    pub duration_s: f64,
    /// Whether its rows carry angular velocity.
    pub gyroscope: bool,
}

/// The end of an imported file's path that tells takes apart: its last two parts, not
/// counting a `derived_csv` folder (`HA_001/…_lowerback_imu.csv`: Mobilise-D's
/// participants share take names; `GaitData/1-1_lb.txt`).
pub fn short_path(path: &str) -> String {
    let parts: Vec<&str> = path
        .split(['/', '\\'])
        .filter(|p| !p.is_empty() && *p != "derived_csv")
        .collect();
    parts[parts.len().saturating_sub(2)..].join("/")
}

const LIST: &str = "SELECT 'xsens_file', f.id, f.motion_id, m.name, m.source, f.path, \
       i.name, i.serial, \
       (SELECT j.name FROM name_map n JOIN joints j ON j.id = n.joint_id WHERE n.xsens_file_id = f.id LIMIT 1), \
       f.frame_count, f.frame_rate, \
       (SELECT sens_gyr_x IS NOT NULL FROM xsens_data d WHERE d.xsens_file_id = f.id LIMIT 1) \
     FROM xsens_file f JOIN motion m ON m.id = f.motion_id \
     LEFT JOIN xsens_info i ON i.id = (SELECT sensor_id FROM xsens_data d WHERE d.xsens_file_id = f.id LIMIT 1) \
   UNION ALL \
   SELECT 'imu_file', f.id, f.motion_id, m.name, m.source, f.path, s.device, s.serial, \
       (SELECT j.name FROM imu_data d JOIN joints j ON j.id = d.joint_id WHERE d.imu_file_id = f.id LIMIT 1), \
       f.frame_count, f.frame_rate, \
       (SELECT gyr_x_rads IS NOT NULL FROM imu_data d WHERE d.imu_file_id = f.id LIMIT 1) \
     FROM imu_file f JOIN motion m ON m.id = f.motion_id \
     LEFT JOIN imu_sensor s ON s.id = (SELECT sensor_id FROM imu_data d WHERE d.imu_file_id = f.id LIMIT 1) \
   ORDER BY 3 DESC, 6, 1";

/// Every IMU file of the database, newest motion first, then by path.
pub fn imu_files<E: Engine + ?Sized>(e: &mut E) -> Result<Vec<ImuFile>> {
    let actors = actors_by_motion(e)?;
    let rows = e.query(LIST, &[])?;
    let mut out = Vec::with_capacity(rows.len());
    for r in 0..rows.len() {
        let table: String = rows.get(r, 0)?;
        let motion_id: i64 = rows.get(r, 2)?;
        let path: String = rows.get(r, 5)?;
        let joint: Option<String> = rows.get(r, 8)?;
        let frame_count: i64 = rows.get(r, 9)?;
        let rate_in_hz: f64 = rows.get(r, 10)?;
        let site = Site::of(joint.as_deref(), &path);
        let (names, actor) = actors.get(&motion_id).cloned().unwrap_or_default();
        out.push(ImuFile {
            table: if table == "xsens_file" {
                "xsens_file"
            } else {
                "imu_file"
            },
            id: rows.get(r, 1)?,
            motion_id,
            motion: rows.get(r, 3)?,
            source: rows.get(r, 4)?,
            actors: names.join(", "),
            actor,
            short_path: short_path(&path),
            path,
            sensor: rows.get::<Option<String>>(r, 6)?.unwrap_or_default(),
            serial: rows.get(r, 7)?,
            joint,
            site,
            placement: site.and_then(Site::placement),
            frame_count,
            rate_in_hz,
            duration_s: frame_count as f64 / rate_in_hz,
            gyroscope: rows.get::<Option<bool>>(r, 11)?.unwrap_or(false),
        });
    }
    Ok(out)
}

type MotionActors = HashMap<i64, (Vec<String>, Option<ActorInfo>)>;

fn actors_by_motion<E: Engine + ?Sized>(e: &mut E) -> Result<MotionActors> {
    let rows = e.query(
        "SELECT am.motion_id, a.id, a.name, a.gender, a.height_cm, a.age_years \
         FROM actors_motion am JOIN actors a ON a.id = am.actors_id ORDER BY a.id",
        &[],
    )?;
    let mut out: MotionActors = HashMap::new();
    for r in 0..rows.len() {
        let info = ActorInfo {
            id: rows.get(r, 1)?,
            name: rows.get(r, 2)?,
            gender: rows.get(r, 3)?,
            height_cm: rows.get(r, 4)?,
            age_years: rows.get(r, 5)?,
        };
        let entry = out.entry(rows.get(r, 0)?).or_default();
        entry.1 = entry.0.is_empty().then(|| info.clone());
        entry.0.push(info.name);
    }
    Ok(out)
}

fn table_names(table: &str) -> Result<(&'static str, &'static str, &'static str)> {
    match table {
        "xsens_file" => Ok(("xsens_file", "xsens_data", "a.u.")),
        "imu_file" => Ok(("imu_file", "imu_data", "uT")),
        other => Err(Error::Import(format!(
            "no IMU table '{other}' (one of {})",
            IMU_TABLES.join(", ")
        ))),
    }
}

/// IMU file `id` of `table` (`xsens_file` or `imu_file`) as an [`ImuRecording`]: one
/// sample per frame `0 … frame_count − 1` (or up to the last stored frame, if later:
/// then a warning says so), NaN and a [`Gap`] where no row or no acceleration is
/// stored, the frame as packet counter. Channels `Acc_X…` (m/s²), and `Gyr_X…`
/// (rad/s), `Mag_X…` (the table's unit) and `Quat_W…` (w first; `xsens_data`'s
/// orientation, or `imu_orientation`) where any row carries them.
pub fn stored_imu<E: Engine + ?Sized>(e: &mut E, table: &str, id: i64) -> Result<ImuRecording> {
    let (table, data, mag_unit) = table_names(table)?;
    let info = e.query(
        &format!("SELECT frame_count, frame_rate, path FROM {table} WHERE id = ?1"),
        &[id.into()],
    )?;
    if info.is_empty() {
        return Err(Error::Import(format!(
            "{table} {id} is not in the open database"
        )));
    }
    let (frame_count, rate_hz, path): (i64, f64, String) =
        (info.get(0, 0)?, info.get(0, 1)?, info.get(0, 2)?);
    // The Xsens table keeps the dissertation's names (Table 2.3), the other IMUs the
    // project's (units in the names).
    let columns = if table == "xsens_file" {
        "sens_acc_x, sens_acc_y, sens_acc_z, sens_gyr_x, sens_gyr_y, sens_gyr_z, \
         sens_mag_x, sens_mag_y, sens_mag_z, sens_ornt_w, sens_ornt_x, sens_ornt_y, sens_ornt_z"
    } else {
        "acc_x_mps2, acc_y_mps2, acc_z_mps2, gyr_x_rads, gyr_y_rads, gyr_z_rads, \
         mag_x_ut, mag_y_ut, mag_z_ut"
    };
    let quat = table == "xsens_file";
    let rows = e.query(
        &format!("SELECT frame, {columns} FROM {data} WHERE {table}_id = ?1 ORDER BY frame"),
        &[id.into()],
    )?;
    let orientation = if !quat && has_table(e, "imu_orientation")? {
        Some(e.query(
            "SELECT frame, quat_w, quat_x, quat_y, quat_z FROM imu_orientation \
             WHERE imu_file_id = ?1 ORDER BY frame",
            &[id.into()],
        )?)
    } else {
        None
    };
    let last = match rows.rows.last() {
        Some(r) => frame_of(&r[0])? + 1,
        None => 0,
    };
    let samples = (frame_count.max(0) as usize).max(last);
    let mut warnings = Vec::new();
    if samples > frame_count.max(0) as usize {
        warnings.push(format!(
            "{table} {id} ({path}): rows up to frame {} although frame_count is {frame_count}: read them all",
            samples - 1
        ));
    }
    let mut rec = Assembly::new(samples);
    for row in &rows.rows {
        rec.put(frame_of(&row[0])?, &row[1..])?;
    }
    if let Some(o) = &orientation {
        rec.put_orientation(o)?;
    }
    Ok(rec.finish(rate_hz, mag_unit, warnings))
}

fn frame_of(v: &Value) -> Result<usize> {
    match v {
        Value::Integer(f) if *f >= 0 => Ok(*f as usize),
        other => Err(Error::Import(format!(
            "an IMU row's frame is {other:?}, not a frame number"
        ))),
    }
}

fn real(v: &Value) -> f32 {
    match v {
        Value::Real(x) => *x as f32,
        Value::Integer(x) => *x as f32,
        _ => f32::NAN,
    }
}

/// Columns acc ×3, gyr ×3, mag ×3, quat ×4 per frame, NaN until a row fills them.
struct Assembly {
    values: Vec<[f32; 13]>,
    present: [bool; 4],
}

impl Assembly {
    fn new(samples: usize) -> Assembly {
        Assembly {
            values: vec![[f32::NAN; 13]; samples],
            present: [false; 4],
        }
    }

    fn put(&mut self, frame: usize, row: &[Value]) -> Result<()> {
        let out = &mut self.values[frame];
        for (k, v) in row.iter().enumerate() {
            out[k] = real(v);
        }
        for (group, range) in [(0, 0..3), (1, 3..6), (2, 6..9), (3, 9..13)] {
            if range.clone().any(|k| out[k].is_finite()) {
                self.present[group] = true;
            }
        }
        Ok(())
    }

    fn put_orientation(&mut self, rows: &Rows) -> Result<()> {
        for row in &rows.rows {
            let frame = frame_of(&row[0])?;
            if let Some(out) = self.values.get_mut(frame) {
                for k in 0..4 {
                    out[9 + k] = real(&row[1 + k]);
                }
                self.present[3] = true;
            }
        }
        Ok(())
    }

    fn finish(self, rate_hz: f64, mag_unit: &str, warnings: Vec<String>) -> ImuRecording {
        let groups: [(&[&str], Quantity, &str, usize); 4] = [
            (
                &["Acc_X", "Acc_Y", "Acc_Z"],
                Quantity::Acceleration,
                "m/s^2",
                0,
            ),
            (
                &["Gyr_X", "Gyr_Y", "Gyr_Z"],
                Quantity::AngularVelocity,
                "rad/s",
                3,
            ),
            (
                &["Mag_X", "Mag_Y", "Mag_Z"],
                Quantity::MagneticField,
                mag_unit,
                6,
            ),
            (
                &["Quat_W", "Quat_X", "Quat_Y", "Quat_Z"],
                Quantity::Orientation,
                "",
                9,
            ),
        ];
        let mut channels = Vec::new();
        let mut columns = Vec::new();
        for (g, (names, quantity, unit, first)) in groups.into_iter().enumerate() {
            // Acceleration always: an analysis asks for it by name.
            if g == 0 || self.present[g] {
                for (k, name) in names.iter().enumerate() {
                    channels.push(ImuChannel {
                        name: (*name).into(),
                        quantity,
                        unit: unit.into(),
                    });
                    columns.push(first + k);
                }
            }
        }
        let samples = self.values.len();
        let mut data = Vec::with_capacity(samples * columns.len());
        let mut gaps: Vec<Gap> = Vec::new();
        for (i, row) in self.values.iter().enumerate() {
            data.extend(columns.iter().map(|&c| row[c]));
            if !row[0].is_finite() {
                match gaps.last_mut() {
                    Some(g) if g.start + g.missing == i => g.missing += 1,
                    _ => gaps.push(Gap {
                        start: i,
                        missing: 1,
                        after_line: 0,
                    }),
                }
            }
        }
        ImuRecording {
            sensor_id: None,
            rate_hz,
            channels,
            data,
            time_s: (0..samples).map(|i| i as f64 / rate_hz).collect(),
            packet_counter: Some((0..samples as u64).collect()),
            gaps,
            metadata: Vec::new(),
            warnings,
        }
    }
}
