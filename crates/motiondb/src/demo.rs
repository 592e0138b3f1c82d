//! The demo database: procedural motions from `fewimu_kinematics::gait` (walk, jog, turn,
//! jumping jack; CMU-layout skeleton; eight synthetic subjects of different body heights,
//! several speeds, left/right mirrored), written as ASF/AMC and imported through the
//! normal importer, marked `synthesized`, with their actors (gender, height and age, all
//! made up and labelled so in the actor names' source), class annotations, per-foot
//! contact annotations from the generator's phases, and virtual IMU recordings: one
//! `imu_file` per sensor (both wrists and the lower trunk, the dissertation's three
//! sites), each sensor an `imu_sensor` of device `virtual` whose serial is a name every
//! replay protocol can send (`virtual-lwrist`, …).
//!
//! One subject, [`HELD_OUT_ACTOR`], is the visitor's test person: the CLI's demo image
//! builds its stored knowledge base and biometrics model from every other subject, so
//! replaying that subject's walks shows motion neither has seen.

use crate::engine::{transaction, Engine};
use crate::error::{Error, Result};
use crate::import::{import_files, names, ImportOptions, SourceFile, Summary};
use crate::keywords::insert_keyword;
use crate::value::Value;
use fewimu_formats::asf_amc::{
    asf_from_skeleton, write_amc, write_asf, AcclaimWriteOptions, SkeletonAsfOptions,
};
use fewimu_kinematics::gait::{generate, GaitClip, GaitKind, GaitParams};
use fewimu_kinematics::{simulate, Gravity, VirtualSensor};

/// The collection name of the demo motions (`motion.source`).
pub const DEMO_SOURCE: &str = "fewimu demo";

/// The subject left out of the demo image's stored knowledge base and biometrics model.
pub const HELD_OUT_ACTOR: &str = "demo-174cm";

/// One synthetic subject of the demo (an `actors` row). The demographics are invented:
/// the generator's motion depends on the body height only.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoSubject {
    /// Actor name (`demo-<height>cm`).
    pub actor: String,
    /// Body height, cm.
    pub height_cm: u32,
    /// `F` or `M`.
    pub gender: &'static str,
    /// Age, years.
    pub age_years: i64,
    /// A walker's one walk, m/s; `None` for the subjects with every motion class.
    pub walk_speed_mps: Option<f64>,
}

/// The demo's subjects: two with every motion class (1.60 m and 1.85 m) and six walkers
/// with one walk each.
pub fn demo_subjects() -> Vec<DemoSubject> {
    [
        (160, "F", 31, 0.0),
        (185, "M", 44, 0.0),
        (152, "F", 67, 1.1),
        (166, "F", 24, 1.3),
        (171, "M", 58, 1.2),
        (174, "F", 45, 1.3),
        (179, "M", 27, 1.4),
        (192, "M", 36, 1.35),
    ]
    .into_iter()
    .map(|(height_cm, gender, age_years, walk_mps)| DemoSubject {
        actor: format!("demo-{height_cm}cm"),
        height_cm,
        gender,
        age_years,
        walk_speed_mps: (walk_mps > 0.0).then_some(walk_mps),
    })
    .collect()
}

/// One demo clip: its parameters and the names it is filed under.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoClip {
    /// Take name (`motion.name`).
    pub name: String,
    /// Actor name (a [`DemoSubject`]'s).
    pub actor: String,
    /// Motion class keyword (placed in the hierarchy like an HDM05 class).
    pub class: &'static str,
    /// Generator parameters.
    pub params: GaitParams,
}

/// The clips of the demo database. The subjects with every class: walks at 1.0 and
/// 1.5 m/s, a jog at 2.8 m/s, a left turn at 1.2 m/s and 30°/s, each also mirrored, and
/// jumping jacks (symmetric, so not mirrored); 5 s each. The walkers: one walk of 10 s
/// each (long enough for the step detectors). All at 60 Hz.
pub fn demo_clips() -> Vec<DemoClip> {
    let mut out = Vec::new();
    for subject in demo_subjects() {
        let height_cm = subject.height_cm;
        let base = GaitParams {
            height_m: f64::from(height_cm) / 100.0,
            duration_s: if subject.walk_speed_mps.is_none() {
                5.0
            } else {
                10.0
            },
            rate_hz: DEMO_RATE_HZ,
            ..GaitParams::walk()
        };
        let walk = |speed_mps| GaitParams { speed_mps, ..base };
        let variants: Vec<(&'static str, GaitParams)> = if let Some(v) = subject.walk_speed_mps {
            vec![("walk", walk(v))]
        } else {
            vec![
                ("walk", walk(1.0)),
                ("walk", walk(1.5)),
                (
                    "jog",
                    GaitParams {
                        kind: GaitKind::Jog,
                        speed_mps: 2.8,
                        ..base
                    },
                ),
                (
                    "walkLeftCircle",
                    GaitParams {
                        kind: GaitKind::Turn,
                        speed_mps: 1.2,
                        turn_rate_deg_per_s: 30.0,
                        ..base
                    },
                ),
                (
                    "jumpingJack",
                    GaitParams {
                        kind: GaitKind::JumpingJack,
                        speed_mps: 0.0,
                        ..base
                    },
                ),
            ]
        };
        for (class, p) in variants {
            // A jumping jack is left/right symmetric: its mirror is the same take.
            let mirrors: &[bool] =
                if p.kind == GaitKind::JumpingJack || subject.walk_speed_mps.is_some() {
                    &[false]
                } else {
                    &[false, true]
                };
            for &mirrored in mirrors {
                let params = GaitParams { mirrored, ..p };
                let name = format!(
                    "demo_{}_{height_cm}cm_{:.1}mps{}",
                    p.kind.name(),
                    p.speed_mps,
                    if mirrored { "_mirrored" } else { "" }
                );
                out.push(DemoClip {
                    name,
                    actor: subject.actor.clone(),
                    class,
                    params,
                });
            }
        }
    }
    out
}

fn err(e: impl std::fmt::Display) -> Error {
    Error::Import(format!("demo database: {e}"))
}

/// Frame rate of the demo clips, Hz (AMC files carry none; the import is told).
pub const DEMO_RATE_HZ: f64 = 60.0;

/// The sensors of the dissertation's setup on the CMU-layout skeleton: (joint, site name).
pub const DEMO_SENSORS: [(&str, &str); 3] = [
    ("lwrist", "left wrist"),
    ("rwrist", "right wrist"),
    ("lowerback", "lower trunk"),
];

/// The `imu_sensor.serial` of the demo's virtual sensor at `joint`: one sensor per site,
/// named so that every replay protocol can send it (1–32 of A–Z a–z 0–9 _ . -).
pub fn demo_sensor_serial(joint: &str) -> String {
    format!("virtual-{joint}")
}

/// Builds the demo database into `engine` (schema applied): imports the clips and adds
/// their annotations and virtual IMU recordings. Returns the import summary.
pub fn build_demo<E: Engine + ?Sized>(engine: &mut E, timestamp: &str) -> Result<Summary> {
    let clips = demo_clips();
    let mut generated: Vec<GaitClip> = Vec::with_capacity(clips.len());
    let mut files = Vec::with_capacity(clips.len() + 2);
    let write = AcclaimWriteOptions::default();
    for c in &clips {
        let clip = generate(&c.params).map_err(err)?;
        // One folder per body height: its skeleton, and the takes that find it there.
        let folder = format!("demo/{}", c.actor);
        let asf = asf_from_skeleton(
            &clip.motion.skeleton,
            &SkeletonAsfOptions {
                name: c.actor.clone(),
                ..SkeletonAsfOptions::default()
            },
        )
        .map_err(err)?;
        let asf_path = format!("{folder}/{}.asf", c.actor);
        if !files.iter().any(|f: &SourceFile| f.path == asf_path) {
            files.push(SourceFile::new(
                asf_path,
                write_asf(&asf, &write).map_err(err)?.into_bytes(),
            ));
        }
        let amc = write_amc(&asf, &clip.motion, &write).map_err(err)?;
        files.push(SourceFile::new(
            format!("{folder}/{}.amc", c.name),
            amc.into_bytes(),
        ));
        generated.push(clip);
    }
    let options = ImportOptions {
        source: Some(DEMO_SOURCE.to_owned()),
        synthesized: true,
        annotator: "fewimu gait generator".to_owned(),
        timestamp: timestamp.to_owned(),
        amc_rate_hz: DEMO_RATE_HZ,
        ..ImportOptions::default()
    };
    let summary = import_files(engine, &files, &options, &mut |_, _, _| true);
    if let Some(e) = summary.errors.first() {
        return Err(err(format!("{}: {}", e.path, e.cause)));
    }
    for (c, clip) in clips.iter().zip(&generated) {
        transaction(engine, |e| annotate_clip(e, c, clip, timestamp))?;
    }
    Ok(summary)
}

fn id_of<E: Engine + ?Sized>(e: &mut E, sql: &str, params: &[Value]) -> Result<Option<i64>> {
    let rows = e.query(sql, params)?;
    if rows.is_empty() {
        Ok(None)
    } else {
        rows.get(0, 0).map(Some)
    }
}

fn keyword_under<E: Engine + ?Sized>(e: &mut E, chain: &[(String, Option<String>)]) -> Result<i64> {
    let mut id = None;
    for (k, parent) in chain {
        id = Some(insert_keyword(e, k, parent.as_deref())?);
    }
    id.ok_or_else(|| err("empty keyword chain"))
}

fn annotation<E: Engine + ?Sized>(
    e: &mut E,
    motion: i64,
    keyword: i64,
    span: (usize, usize),
    ts: &str,
) -> Result<()> {
    e.execute(
        "INSERT INTO annotations (annotator, timestamp, startframe, endframe, motion_id, keyword_id) \
         VALUES ('fewimu gait generator', ?1, ?2, ?3, ?4, ?5)",
        &[ts.into(), (span.0 as i64).into(), (span.1 as i64).into(), motion.into(), keyword.into()],
    )?;
    Ok(())
}

/// Runs of `true` in `flags` as inclusive (start, end) frame spans.
fn runs(flags: impl Iterator<Item = bool>) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    let mut last = 0;
    for (i, f) in flags.enumerate() {
        match (f, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push((s, i - 1));
                start = None;
            }
            _ => {}
        }
        last = i;
    }
    if let Some(s) = start {
        out.push((s, last));
    }
    out
}

fn annotate_clip<E: Engine + ?Sized>(
    e: &mut E,
    c: &DemoClip,
    clip: &GaitClip,
    ts: &str,
) -> Result<()> {
    let motion = id_of(
        e,
        "SELECT id FROM motion WHERE name = ?1 AND source = ?2",
        &[c.name.as_str().into(), DEMO_SOURCE.into()],
    )?
    .ok_or_else(|| err(format!("{} was not imported", c.name)))?;
    // Done before (the clip was imported and annotated by an earlier build)?
    if id_of(
        e,
        "SELECT id FROM imu_file WHERE motion_id = ?1",
        &[motion.into()],
    )?
    .is_some()
    {
        return Ok(());
    }
    let subject = demo_subjects()
        .into_iter()
        .find(|s| s.actor == c.actor)
        .ok_or_else(|| err(format!("{}: no subject {}", c.name, c.actor)))?;
    let actor = match id_of(
        e,
        "SELECT id FROM actors WHERE name = ?1",
        &[c.actor.as_str().into()],
    )? {
        Some(id) => id,
        None => {
            e.execute(
                "INSERT INTO actors (name, gender, height_cm, age_years) VALUES (?1, ?2, ?3, ?4)",
                &[
                    c.actor.as_str().into(),
                    subject.gender.into(),
                    f64::from(subject.height_cm).into(),
                    subject.age_years.into(),
                ],
            )?;
            id_of(
                e,
                "SELECT id FROM actors WHERE name = ?1",
                &[c.actor.as_str().into()],
            )?
            .ok_or_else(|| err("actor"))?
        }
    };
    e.execute(
        "INSERT INTO actors_motion (actors_id, motion_id) VALUES (?1, ?2)",
        &[actor.into(), motion.into()],
    )?;
    let frames = clip.motion.frames();
    let class = keyword_under(e, &names::class_chain(c.class))?;
    annotation(e, motion, class, (0, frames.saturating_sub(1)), ts)?;
    let contact = [
        ("foot contact", None),
        ("left foot contact", Some("foot contact")),
        ("right foot contact", Some("foot contact")),
    ];
    let mut ids = Vec::new();
    for (k, p) in contact {
        ids.push(insert_keyword(e, k, p)?);
    }
    for side in 0..2 {
        for span in runs(clip.contacts.iter().map(|c| c[side])) {
            annotation(e, motion, ids[1 + side], span, ts)?;
        }
    }
    // Virtual IMUs at the motion's frames: one file per sensor, as a device records them.
    let skel = &clip.motion.skeleton;
    let sensors: Vec<VirtualSensor> = DEMO_SENSORS
        .iter()
        .map(|(joint, name)| {
            skel.index_of(joint)
                .map(|j| VirtualSensor::at_joint(*name, j))
                .ok_or_else(|| err(format!("no joint {joint}")))
        })
        .collect::<Result<_>>()?;
    let readings = simulate(&clip.motion, &sensors, Gravity::default()).map_err(err)?;
    for ((joint, name), r) in DEMO_SENSORS.iter().zip(&readings) {
        let path = format!("virtual:{}/{joint}", c.name);
        e.execute(
            "INSERT INTO imu_file (motion_id, path, frame_count, frame_rate, sync_frame) VALUES (?1, ?2, ?3, ?4, 0)",
            &[motion.into(), path.as_str().into(), (frames as i64).into(), clip.motion.rate_hz.into()],
        )?;
        let file = id_of(
            e,
            "SELECT id FROM imu_file WHERE path = ?1",
            &[path.as_str().into()],
        )?
        .ok_or_else(|| err("imu_file"))?;
        let serial = demo_sensor_serial(joint);
        e.execute(
            "INSERT INTO imu_sensor (device, serial, description) VALUES ('virtual', ?1, ?2) \
             ON CONFLICT (device, serial) DO NOTHING",
            &[
                serial.as_str().into(),
                format!("virtual sensor at the {name}").into(),
            ],
        )?;
        let sensor = id_of(
            e,
            "SELECT id FROM imu_sensor WHERE device = 'virtual' AND serial = ?1",
            &[serial.as_str().into()],
        )?
        .ok_or_else(|| err("imu_sensor"))?;
        let joint_id = id_of(
            e,
            "SELECT id FROM joints WHERE name = ?1",
            &[(*joint).into()],
        )?;
        let mut rows = Vec::with_capacity(frames * 14);
        for f in 0..frames {
            rows.extend([
                Value::Integer(file),
                Value::Integer(f as i64),
                Value::Integer(sensor),
                joint_id.map_or(Value::Null, Value::Integer),
            ]);
            for k in 0..3 {
                rows.push(Value::Real(r.acc_sensor_mps2[3 * f + k].into()));
            }
            for k in 0..3 {
                rows.push(Value::Real(r.gyr_sensor_rads[3 * f + k].into()));
            }
            rows.extend([Value::Null, Value::Null, Value::Null, Value::Null]);
        }
        e.insert_rows(
            "INSERT INTO imu_data (imu_file_id, frame, sensor_id, joint_id, acc_x_mps2, acc_y_mps2, acc_z_mps2, \
             gyr_x_rads, gyr_y_rads, gyr_z_rads, mag_x_ut, mag_y_ut, mag_z_ut, temperature_c) \
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)",
            14,
            &rows,
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::runs;

    #[test]
    fn contact_runs() {
        let f = [false, true, true, false, true];
        assert_eq!(runs(f.iter().copied()), [(1, 2), (4, 4)]);
        assert_eq!(runs([true, true].iter().copied()), [(0, 1)]);
        assert!(runs([false].iter().copied()).is_empty());
    }
}
