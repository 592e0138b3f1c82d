//! Inertial sensors: Xsens MT Manager / Awinda text and the other IMU tables.

use super::*;
use crate::datasets::participants::{participants_repaired, Participant};
use crate::datasets::sisfall;

/// Subject facts from a companion table: Voisard et al.'s `participants.csv` in the
/// folder or its parent, read by [`crate::datasets::voisard::participants_repaired`]: a
/// bad cell of the subject's row is read as unknown and reported in `warnings` (file,
/// line, cause), as is a table that cannot be read at all; the import goes on.
pub(super) fn voisard_demographics(
    files: &[SourceFile],
    path: &str,
    subject: u32,
    warnings: &mut Vec<String>,
) -> Demographics {
    table_demographics(files, path, |p| p.is_subject(subject), warnings)
}

/// The demographics of the subject `is_row` picks in the `participants.csv` beside the
/// file or one folder up (Voisard, SisFall); a bad cell of that row, or a bad table, is a
/// warning and reads as unknown.
fn table_demographics(
    files: &[SourceFile],
    path: &str,
    is_row: impl Fn(&Participant) -> bool,
    warnings: &mut Vec<String>,
) -> Demographics {
    let dir = dir_of(path);
    let parent = dir_of(dir);
    let Some(table) = files.iter().find(|f| {
        file_name(&f.path) == "participants.csv" && {
            let d = dir_of(&f.path);
            d == dir || d == parent
        }
    }) else {
        return Demographics::default();
    };
    let (rows, problems) = participants_repaired(&String::from_utf8_lossy(&table.bytes));
    let row = rows.iter().find(|p| is_row(p));
    for p in &problems {
        if p.line.is_none() || p.line == row.map(|r| r.line) {
            let effect = match p.line {
                Some(_) => "read as unknown",
                None => "no demographics from it",
            };
            warnings.push(format!("{}; {effect}", p.in_file(&table.path)));
        }
    }
    row.map(|r| r.demographics).unwrap_or_default()
}

/// `(x, y, z)` channel indices of a quantity, in file order.
pub(super) fn channels_of(rec: &ImuRecording, q: Quantity) -> Option<[usize; 3]> {
    let idx: Vec<usize> = rec
        .channels
        .iter()
        .enumerate()
        .filter(|(_, c)| c.quantity == q)
        .map(|(i, _)| i)
        .collect();
    idx.try_into().ok()
}

/// What a recording's path (and its companions) say of its take: the take, the sensor's
/// placement, the subject's demographics.
/// What a file's name and companions say of its take: the take, the sensor's placement,
/// the subject's demographics and, where the dataset names the activity, its keyword
/// chain (else the take's class gives one).
struct ImuTake {
    take: TakeName,
    placement: Option<String>,
    demographics: Demographics,
    chain: Option<Vec<(String, Option<String>)>>,
}

fn imu_take(
    ctx: &mut Context<'_>,
    file: &SourceFile,
    rec: &ImuRecording,
    format: &str,
    stem: &str,
) -> ImuTake {
    // The take: Voisard `<s>-<t>_<placement>` → `<s>-<t>`; Xsens MT Manager
    // `MT_<…>_<device id>` → without the device id, so a take's sensors share a motion.
    let mut take = TakeName::named(stem);
    let mut placement: Option<String> = None;
    let mut demographics = Demographics::default();
    let mut chain = None;
    if let Some(n) = sisfall::parse_name(&file.path) {
        take.source = Some("SisFall".into());
        take.actor = Some(n.subject.clone());
        take.take = Some(n.trial);
        placement = Some(sisfall::PLACEMENT.into());
        chain = sisfall::activity_chain(&n.activity);
        if chain.is_none() {
            ctx.warnings.push(format!(
                "{}: activity {} is not one of SisFall's D01–D19, F01–F15: no keyword",
                file.path, n.activity
            ));
        }
        demographics = table_demographics(
            ctx.files,
            &file.path,
            |p| p.is_named(&n.subject),
            &mut ctx.warnings,
        );
        return ImuTake {
            take,
            placement,
            demographics,
            chain,
        };
    }
    if let Some((s, t, p)) = names::voisard_name(&file.path) {
        take.motion = format!("{s}-{t}");
        take.source = Some("Voisard2023".into());
        take.actor = Some(names::voisard_actor(s));
        take.class = Some("walk".into());
        placement = Some(p);
        demographics = voisard_demographics(ctx.files, &file.path, s, &mut ctx.warnings);
    } else if let Some((prefix, id)) = stem.rsplit_once('_') {
        if rec.sensor_id.as_deref() == Some(id) || (id.len() == 8 && stem.starts_with("MT_")) {
            take.motion = prefix.to_owned();
        }
    }
    if take.actor.is_none() && format == "imu" {
        // Mobilise-D: the participant's folder (HA_001) above derived_csv/.
        let dir = dir_of(&file.path);
        let folder = if file_name(dir) == "derived_csv" {
            dir_of(dir)
        } else {
            dir
        };
        let name = file_name(folder);
        if !name.is_empty() {
            take.actor = Some(name.to_owned());
        }
        if placement.is_none() && stem.contains("lowerback") {
            placement = Some("lowerback".into());
        }
    }
    ImuTake {
        take,
        placement,
        demographics,
        chain,
    }
}

/// The accelerometer, gyroscope and magnetometer channels of a recording.
struct Axes<'r> {
    rec: &'r ImuRecording,
    triads: [Option<[usize; 3]>; 3],
}

impl<'r> Axes<'r> {
    fn new(rec: &'r ImuRecording) -> Self {
        Self {
            rec,
            triads: [
                channels_of(rec, Quantity::Acceleration),
                channels_of(rec, Quantity::AngularVelocity),
                channels_of(rec, Quantity::MagneticField),
            ],
        }
    }

    /// Channel `c` of sample `s`, NULL when absent or not finite.
    fn value(&self, s: usize, c: usize) -> Value {
        opt(self.rec.data[s * self.rec.channels.len() + c].into())
    }

    /// The nine acc, gyr, mag values of sample `s` (NULL for a missing triad).
    fn push_nine(&self, s: usize, out: &mut Vec<Value>) {
        for c in self.triads {
            for k in 0..3 {
                out.push(c.map_or(Value::Null, |c| self.value(s, c[k])));
            }
        }
    }
}

/// The `xsens_file` or `imu_file` row of a recording.
fn file_row<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    table: &'static str,
    motion_id: i64,
    file: &SourceFile,
    rec: &ImuRecording,
) -> Result<i64> {
    let sql = format!(
        "INSERT INTO {table} (motion_id, path, frame_count, frame_rate, sync_frame) \
         VALUES (?1, ?2, ?3, ?4, ?5) RETURNING id"
    );
    let id = insert_returning_id(
        e,
        &sql,
        &[
            motion_id.into(),
            file.path.as_str().into(),
            (rec.samples() as i64).into(),
            rec.rate_hz.into(),
            Value::Null,
        ],
    )?;
    ctx.count(table, 1);
    Ok(id)
}

pub(super) fn import_imu<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    file: &SourceFile,
    format: &'static str,
) -> Result<(i64, &'static str, i64)> {
    let rec = imu_text::read(&file.bytes).map_err(|er| format_err(&file.path, er))?;
    let stem = names::parse_take(&file.path).motion;
    let ImuTake {
        take,
        placement,
        demographics,
        chain,
    } = imu_take(ctx, file, &rec, format, &stem);
    let frames = rec.samples();
    let motion_id = motion_id(e, ctx, &take, format, &file.path)?;
    if let Some(actor) = take.actor.clone() {
        link_subject(e, ctx, motion_id, &actor, &demographics)?;
    }
    let joint = match placement.as_deref().and_then(names::placement_joint) {
        Some(j) => Some(named_id(e, ctx, "joints", j)?),
        None => None,
    };
    let serial = rec.sensor_id.clone().unwrap_or_else(|| stem.clone());
    let (file_table, file_id) = if format == "xsens" {
        let name = placement.as_deref().unwrap_or(&serial);
        let sensor = sensor_id(e, ctx, "xsens_info", &serial, name)?;
        let file_id = file_row(e, ctx, "xsens_file", motion_id, file, &rec)?;
        xsens_rows(e, ctx, file_id, sensor, joint, &rec)?;
        ("xsens_file", file_id)
    } else {
        let device = match imu_text::detect(&file.bytes) {
            Some(Format::Geneactiv) => "GENEActiv",
            Some(Format::MobilisedCsv) => "Mobilise-D",
            Some(Format::SisFall) => "SisFall",
            _ => "csv",
        };
        let sensor = imu_sensor_id(e, ctx, device, &serial)?;
        let file_id = file_row(e, ctx, "imu_file", motion_id, file, &rec)?;
        imu_rows(e, ctx, file_id, sensor, joint, &rec)?;
        ("imu_file", file_id)
    };
    if ctx.options.frame_blobs {
        let names: Vec<String> = rec.channels.iter().map(|c| c.name.clone()).collect();
        put_frame_blob(e, file_table, file_id, frames, &names, &rec.data)?;
        ctx.count("frame_blob", 1);
    }
    if let Some(chain) = chain.or_else(|| take.class.as_deref().map(names::class_chain)) {
        annotate(e, ctx, motion_id, &chain, (0, frames.saturating_sub(1)))?;
    }
    Ok((motion_id, file_table, file_id))
}

/// The `name_map` row of an Xsens sensor at a joint, and its `xsens_data` rows.
fn xsens_rows<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    file_id: i64,
    sensor: i64,
    joint: Option<i64>,
    rec: &ImuRecording,
) -> Result<()> {
    if let Some(j) = joint {
        e.execute(
            "INSERT INTO name_map (xsens_file_id, sensor_id, joint_id) VALUES (?1, ?2, ?3)",
            &[file_id.into(), sensor.into(), j.into()],
        )?;
        ctx.count("name_map", 1);
    }
    let quats = imu_text::orientation_quaternions(rec);
    let axes = Axes::new(rec);
    bulk(
        e,
        ctx,
        "xsens_data",
        "INSERT INTO xsens_data (xsens_file_id, frame, sensor_id, sens_ornt_w, sens_ornt_x, \
         sens_ornt_y, sens_ornt_z, sens_acc_x, sens_acc_y, sens_acc_z, sens_gyr_x, sens_gyr_y, \
         sens_gyr_z, sens_mag_x, sens_mag_y, sens_mag_z) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, \
         ?13, ?14, ?15, ?16)",
        16,
        rec.samples(),
        |s, out| {
            out.push(file_id.into());
            out.push((s as i64).into());
            out.push(sensor.into());
            match &quats {
                Some(q) => {
                    let [x, y, z, w] = q[s];
                    out.extend([opt(w), opt(x), opt(y), opt(z)]);
                }
                None => out.extend([Value::Null, Value::Null, Value::Null, Value::Null]),
            }
            axes.push_nine(s, out);
        },
    )
}

/// The `imu_data` rows of a recording.
fn imu_rows<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    file_id: i64,
    sensor: i64,
    joint: Option<i64>,
    rec: &ImuRecording,
) -> Result<()> {
    let temp = rec
        .channels
        .iter()
        .position(|c| c.name.to_ascii_lowercase().starts_with("temp"));
    let axes = Axes::new(rec);
    bulk(
        e,
        ctx,
        "imu_data",
        "INSERT INTO imu_data (imu_file_id, frame, sensor_id, joint_id, acc_x_mps2, acc_y_mps2, \
         acc_z_mps2, gyr_x_rads, gyr_y_rads, gyr_z_rads, mag_x_ut, mag_y_ut, mag_z_ut, \
         temperature_c) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)",
        14,
        rec.samples(),
        |s, out| {
            out.push(file_id.into());
            out.push((s as i64).into());
            out.push(sensor.into());
            out.push(joint.map_or(Value::Null, Value::Integer));
            axes.push_nine(s, out);
            out.push(temp.map_or(Value::Null, |t| axes.value(s, t)));
        },
    )
}

pub(super) fn sensor_id<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    table: &'static str,
    serial: &str,
    name: &str,
) -> Result<i64> {
    if let Some(&id) = ctx.cache.named.get(&(table, serial.to_owned())) {
        return Ok(id);
    }
    let id = find_or_insert(
        e,
        ctx,
        "xsens_info",
        "SELECT id FROM xsens_info WHERE serial = ?1",
        &[serial.into()],
        "INSERT INTO xsens_info (name, serial) VALUES (?1, ?2) RETURNING id",
        &[name.into(), serial.into()],
    )?;
    ctx.cache.named.insert((table, serial.to_owned()), id);
    Ok(id)
}

pub(super) fn imu_sensor_id<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    device: &str,
    serial: &str,
) -> Result<i64> {
    let key = format!("{device}\u{1}{serial}");
    if let Some(&id) = ctx.cache.named.get(&("imu_sensor", key.clone())) {
        return Ok(id);
    }
    let id = find_or_insert(
        e,
        ctx,
        "imu_sensor",
        "SELECT id FROM imu_sensor WHERE device = ?1 AND serial = ?2",
        &[device.into(), serial.into()],
        "INSERT INTO imu_sensor (device, serial) VALUES (?1, ?2) RETURNING id",
        &[device.into(), serial.into()],
    )?;
    ctx.cache.named.insert(("imu_sensor", key), id);
    Ok(id)
}
