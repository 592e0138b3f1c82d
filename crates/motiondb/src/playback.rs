//! Skeletal takes read back from the database: the rows of `skeleton_misc` / `skeleton`
//! and `amc_data` / `bvh_data` (or the take's `frame_blob`) become a
//! [`fewimu_kinematics::Motion`] again, the form the forward kinematics, the player and
//! the exporters take.
//!
//! AMC goes through the ASF reader (the skeleton rows are written out as an ASF text and
//! read back, so the axis and length conventions are the reader's, not a second copy)
//! and [`fewimu_formats::asf_amc::amc_motion`]; BVH through
//! [`fewimu_formats::bvh::motion_from_values`], the last step of the BVH reader.

use crate::engine::Engine;
use crate::error::{Error, Result};
use crate::frames::{frames_from_rows, load_frames, Frames};
use crate::value::Value;
use fewimu_formats::asf_amc::{self, AmcValues};
use fewimu_formats::bvh::{self, BvhJoint};
use fewimu_kinematics::{Axis, Channel, Joint, Motion};
use nalgebra::Vector3;
use std::collections::HashMap;
use std::fmt::Write as _;

/// The `<format>_file` tables [`skeletal_take`] reads.
pub const SKELETAL_TABLES: &[&str] = &["amc_file", "bvh_file"];

/// A skeletal take of the database as a motion.
#[derive(Debug, Clone)]
pub struct StoredTake {
    /// `amc_file` or `bvh_file`.
    pub file_table: &'static str,
    /// Row id in `file_table`.
    pub file_id: i64,
    /// The `motion` the take belongs to.
    pub motion_id: i64,
    /// The source path recorded at import.
    pub path: String,
    /// The take's frame that aligns with the motion's other takes: the `sync_frame` column
    /// (seconds) × the frame rate, rounded (0 when not set).
    pub sync_frame: i64,
    /// Local transforms per frame, metres and unit quaternions.
    pub motion: Motion,
}

fn take_err(table: &str, id: i64, message: impl std::fmt::Display) -> Error {
    Error::Import(format!("{table} {id}: {message}"))
}

/// Reads take `file_id` of `file_table` (`amc_file` or `bvh_file`) as a [`Motion`].
pub fn skeletal_take<E: Engine + ?Sized>(
    e: &mut E,
    file_table: &str,
    file_id: i64,
) -> Result<StoredTake> {
    let (table, unit_column) = match file_table {
        "amc_file" => ("amc_file", "angle_unit"),
        "bvh_file" => ("bvh_file", "length_unit_m"),
        other => {
            return Err(Error::Import(format!(
                "no skeletal take in table '{other}' (one of {})",
                SKELETAL_TABLES.join(", ")
            )))
        }
    };
    let rows = e.query(
        &format!(
            "SELECT motion_id, skeleton_id, path, frame_count, frame_rate, sync_frame, {unit_column} \
             FROM {table} WHERE id = ?1"
        ),
        &[file_id.into()],
    )?;
    if rows.is_empty() {
        return Err(take_err(table, file_id, "no such take"));
    }
    let motion_id: i64 = rows.get(0, 0)?;
    let skeleton_id: Option<i64> = rows.get(0, 1)?;
    let path: String = rows.get(0, 2)?;
    let frame_count: i64 = rows.get(0, 3)?;
    let rate_hz: f64 = rows.get(0, 4)?;
    let sync_s: Option<f64> = rows.get(0, 5)?;
    let unit = rows.rows[0][6].clone();
    let skeleton_id = skeleton_id.ok_or_else(|| take_err(table, file_id, "has no skeleton_id"))?;
    let bones = skeleton_rows(e, skeleton_id)?;
    let motion = if table == "amc_file" {
        let degrees = match unit {
            Value::Text(t) => t == "deg",
            _ => skeleton_degrees(e, skeleton_id)?,
        };
        amc_take(e, file_id, skeleton_id, &bones, rate_hz, degrees)?
    } else {
        let unit_m = match unit {
            Value::Real(m) if m > 0.0 => m,
            _ => bvh::DEFAULT_LENGTH_UNIT_M,
        };
        bvh_take(e, file_id, &bones, rate_hz, unit_m)?
    };
    if motion.frames() as i64 != frame_count {
        return Err(take_err(
            table,
            file_id,
            format!(
                "frame_count says {frame_count} frames, the data holds {}",
                motion.frames()
            ),
        ));
    }
    Ok(StoredTake {
        file_table: table,
        file_id,
        motion_id,
        path,
        sync_frame: crate::library::sync_frame_number(sync_s, rate_hz),
        motion,
    })
}

/// One `skeleton` row with its joint's and parent's names.
struct BoneRow {
    name: String,
    parent: Option<String>,
    direction: [f64; 3],
    length: Option<f64>,
    offset: [f64; 3],
    axis: [f64; 3],
    axis_order: Option<String>,
    dof: String,
    limits: Option<String>,
}

fn skeleton_rows<E: Engine + ?Sized>(e: &mut E, skeleton_id: i64) -> Result<Vec<BoneRow>> {
    let rows = e.query(
        "SELECT j.name, p.name, s.direction_x, s.direction_y, s.direction_z, s.length, \
         s.offset_x, s.offset_y, s.offset_z, s.axis_x, s.axis_y, s.axis_z, s.axis_order, s.dof, \
         s.limits FROM skeleton s JOIN joints j ON j.id = s.joint_id \
         LEFT JOIN joints p ON p.id = s.parent_id WHERE s.skeleton_id = ?1 ORDER BY s.joint_id",
        &[skeleton_id.into()],
    )?;
    if rows.is_empty() {
        return Err(Error::Import(format!(
            "skeleton {skeleton_id} has no rows in table skeleton"
        )));
    }
    let f =
        |r: usize, c: usize| -> Result<f64> { Ok(rows.get::<Option<f64>>(r, c)?.unwrap_or(0.0)) };
    let mut out = Vec::with_capacity(rows.len());
    for r in 0..rows.len() {
        out.push(BoneRow {
            name: rows.get(r, 0)?,
            parent: rows.get(r, 1)?,
            direction: [f(r, 2)?, f(r, 3)?, f(r, 4)?],
            length: rows.get(r, 5)?,
            offset: [f(r, 6)?, f(r, 7)?, f(r, 8)?],
            axis: [f(r, 9)?, f(r, 10)?, f(r, 11)?],
            axis_order: rows.get(r, 12)?,
            dof: rows.get::<Option<String>>(r, 13)?.unwrap_or_default(),
            limits: rows.get(r, 14)?,
        });
    }
    topological(out, skeleton_id)
}

/// Rows ordered so that every parent comes before its children (roots first, siblings in
/// row order).
fn topological(rows: Vec<BoneRow>, skeleton_id: i64) -> Result<Vec<BoneRow>> {
    let index: HashMap<&str, usize> = rows
        .iter()
        .enumerate()
        .map(|(i, b)| (b.name.as_str(), i))
        .collect();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); rows.len()];
    let mut roots = Vec::new();
    for (i, b) in rows.iter().enumerate() {
        match b.parent.as_deref() {
            None => roots.push(i),
            Some(p) => match index.get(p) {
                Some(&pi) => children[pi].push(i),
                None => {
                    return Err(Error::Import(format!(
                        "skeleton {skeleton_id}: joint '{}' has parent '{p}', which is not in the skeleton",
                        b.name
                    )))
                }
            },
        }
    }
    let mut order = Vec::with_capacity(rows.len());
    let mut stack: Vec<usize> = roots.into_iter().rev().collect();
    while let Some(i) = stack.pop() {
        order.push(i);
        stack.extend(children[i].iter().rev());
    }
    if order.len() != rows.len() {
        return Err(Error::Import(format!(
            "skeleton {skeleton_id}: the parent links form a cycle"
        )));
    }
    let mut slots: Vec<Option<BoneRow>> = rows.into_iter().map(Some).collect();
    Ok(order.into_iter().filter_map(|i| slots[i].take()).collect())
}

fn skeleton_degrees<E: Engine + ?Sized>(e: &mut E, skeleton_id: i64) -> Result<bool> {
    let rows = e.query(
        "SELECT angle_unit FROM skeleton_misc WHERE id = ?1",
        &[skeleton_id.into()],
    )?;
    Ok(rows.is_empty() || rows.get::<Option<String>>(0, 0)?.as_deref() != Some("rad"))
}

fn channel(name: &str) -> Option<Channel> {
    let axis = |c: u8| match c {
        b'x' => Some(Axis::X),
        b'y' => Some(Axis::Y),
        b'z' => Some(Axis::Z),
        _ => None,
    };
    match name.as_bytes() {
        [b'r', a] => axis(*a).map(Channel::Rotation),
        [b't', a] => axis(*a).map(Channel::Translation),
        [b'l'] => Some(Channel::Length),
        _ => None,
    }
}

fn channels_of(b: &BoneRow) -> Result<Vec<Channel>> {
    b.dof
        .split_whitespace()
        .map(|t| {
            channel(&t.to_ascii_lowercase()).ok_or_else(|| {
                Error::Import(format!(
                    "joint '{}' has dof '{t}' (expected tx … rz or l)",
                    b.name
                ))
            })
        })
        .collect()
}

/// The take's values for `channels` (`<joint>.<dof>`), frames × channels: from the
/// frame blob when there is one, else from the rows.
fn values_for<E: Engine + ?Sized>(
    e: &mut E,
    table: &str,
    file_id: i64,
    channels: &[String],
) -> Result<Vec<f64>> {
    let has_blob: i64 = e
        .query(
            "SELECT count(*) FROM frame_blob WHERE file_table = ?1 AND file_id = ?2",
            &[table.into(), file_id.into()],
        )?
        .get(0, 0)?;
    let frames: Frames = if has_blob > 0 {
        load_frames(e, table, file_id)?
    } else {
        frames_from_rows(e, table, file_id, Some(channels))?
    };
    let index: HashMap<&str, usize> = frames
        .channels
        .iter()
        .enumerate()
        .map(|(i, c)| (c.as_str(), i))
        .collect();
    let columns = channels
        .iter()
        .map(|c| {
            index
                .get(c.as_str())
                .copied()
                .ok_or_else(|| take_err(table, file_id, format!("no values for channel '{c}'")))
        })
        .collect::<Result<Vec<usize>>>()?;
    let n = frames.channels.len();
    let mut out = Vec::with_capacity(frames.frame_count * columns.len());
    for f in 0..frames.frame_count {
        let row = &frames.data[f * n..(f + 1) * n];
        for (&c, name) in columns.iter().zip(channels) {
            let v = row[c];
            if !v.is_finite() {
                return Err(take_err(
                    table,
                    file_id,
                    format!("frame {f}: channel '{name}' holds no number"),
                ));
            }
            out.push(f64::from(v));
        }
    }
    Ok(out)
}

fn dof_text(channels: &[Channel]) -> String {
    channels
        .iter()
        .map(|c| match c {
            Channel::Rotation(a) => format!("r{}", a.letter().to_ascii_lowercase()),
            Channel::Translation(a) => format!("t{}", a.letter().to_ascii_lowercase()),
            Channel::Length => "l".into(),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The skeleton rows written out as an ASF text, for the ASF reader.
fn asf_text<E: Engine + ?Sized>(e: &mut E, skeleton_id: i64, bones: &[BoneRow]) -> Result<String> {
    let rows = e.query(
        "SELECT name, version, mass, length, angle_unit, root_order, root_axis, root_position_x, \
         root_position_y, root_position_z, root_orientation_x, root_orientation_y, \
         root_orientation_z FROM skeleton_misc WHERE id = ?1",
        &[skeleton_id.into()],
    )?;
    if rows.is_empty() {
        return Err(Error::Import(format!("no skeleton_misc row {skeleton_id}")));
    }
    let num = |c: usize, default: f64| -> Result<f64> {
        Ok(rows.get::<Option<f64>>(0, c)?.unwrap_or(default))
    };
    let name: String = rows.get(0, 0)?;
    let version: Option<String> = rows.get(0, 1)?;
    let angle: String = rows
        .get::<Option<String>>(0, 4)?
        .unwrap_or_else(|| "deg".into());
    let root_order: String = rows.get::<Option<String>>(0, 5)?.unwrap_or_default();
    let root_axis: String = rows
        .get::<Option<String>>(0, 6)?
        .unwrap_or_else(|| "XYZ".into());
    let mut t = String::new();
    // `write!` to a String cannot fail.
    let _ = writeln!(t, ":version {}", version.as_deref().unwrap_or("1.10"));
    let _ = writeln!(
        t,
        ":name {}",
        name.split_whitespace().next().unwrap_or("skeleton")
    );
    let _ = writeln!(
        t,
        ":units\n  mass {}\n  length {}\n  angle {angle}",
        num(2, 1.0)?,
        num(3, 1.0)?
    );
    let _ = writeln!(
        t,
        ":root\n  order {root_order}\n  axis {root_axis}\n  position {} {} {}\n  orientation {} {} {}",
        num(7, 0.0)?,
        num(8, 0.0)?,
        num(9, 0.0)?,
        num(10, 0.0)?,
        num(11, 0.0)?,
        num(12, 0.0)?
    );
    t.push_str(":bonedata\n");
    let mut hierarchy: Vec<(String, Vec<&str>)> = Vec::new();
    for (k, b) in bones.iter().enumerate() {
        let Some(parent) = b.parent.as_deref() else {
            continue;
        };
        let [dx, dy, dz] = b.direction;
        let [ax, ay, az] = b.axis;
        let _ = writeln!(
            t,
            "  begin\n    id {k}\n    name {}\n    direction {dx} {dy} {dz}\n    length {}\n    axis {ax} {ay} {az} {}",
            b.name,
            b.length.unwrap_or(0.0),
            b.axis_order.as_deref().unwrap_or("XYZ")
        );
        if !b.dof.trim().is_empty() {
            let _ = writeln!(t, "    dof {}", b.dof);
            if let Some(l) = b.limits.as_deref().filter(|l| !l.trim().is_empty()) {
                let _ = writeln!(t, "    limits {l}");
            }
        }
        t.push_str("  end\n");
        match hierarchy.iter_mut().find(|(p, _)| p == parent) {
            Some((_, c)) => c.push(&b.name),
            None => hierarchy.push((parent.to_owned(), vec![&b.name])),
        }
    }
    t.push_str(":hierarchy\n  begin\n");
    for (p, c) in &hierarchy {
        let _ = writeln!(t, "    {p} {}", c.join(" "));
    }
    t.push_str("  end\n");
    Ok(t)
}

fn amc_take<E: Engine + ?Sized>(
    e: &mut E,
    file_id: i64,
    skeleton_id: i64,
    bones: &[BoneRow],
    rate_hz: f64,
    degrees: bool,
) -> Result<Motion> {
    let text = asf_text(e, skeleton_id, bones)?;
    let asf = asf_amc::read_asf(text.as_bytes()).map_err(|er| {
        Error::Import(format!(
            "skeleton {skeleton_id}: the stored rows do not make an ASF skeleton: {er}"
        ))
    })?;
    let mut channels: Vec<String> = asf
        .root
        .order
        .iter()
        .map(|c| format!("root.{}", dof_text(std::slice::from_ref(c))))
        .collect();
    for b in &asf.bones {
        channels.extend(
            b.dof
                .iter()
                .map(|c| format!("{}.{}", b.name, dof_text(std::slice::from_ref(c)))),
        );
    }
    let values = values_for(e, "amc_file", file_id, &channels)?;
    let raw = AmcValues {
        per_frame: channels.len(),
        values,
        degrees,
    };
    asf_amc::amc_motion(&asf, &raw, rate_hz).map_err(|er| take_err("amc_file", file_id, er))
}

fn bvh_take<E: Engine + ?Sized>(
    e: &mut E,
    file_id: i64,
    bones: &[BoneRow],
    rate_hz: f64,
    unit_m: f64,
) -> Result<Motion> {
    let skeleton_rows_index: HashMap<&str, usize> = bones
        .iter()
        .enumerate()
        .map(|(i, b)| (b.name.as_str(), i))
        .collect();
    let mut joints = Vec::with_capacity(bones.len());
    let mut nodes = Vec::with_capacity(bones.len());
    let mut channels = Vec::new();
    let mut has_children = vec![false; bones.len()];
    for b in bones {
        if let Some(p) = b.parent.as_deref().and_then(|p| skeleton_rows_index.get(p)) {
            has_children[*p] = true;
        }
    }
    for (i, b) in bones.iter().enumerate() {
        let own = channels_of(b).map_err(|er| take_err("bvh_file", file_id, er))?;
        let parent = b
            .parent
            .as_deref()
            .and_then(|p| skeleton_rows_index.get(p).copied());
        let [x, y, z] = b.offset;
        joints.push(Joint::new(
            b.name.clone(),
            parent,
            Vector3::new(x, y, z) * unit_m,
        ));
        channels.extend(
            own.iter()
                .map(|c| format!("{}.{}", b.name, dof_text(std::slice::from_ref(c)))),
        );
        nodes.push(BvhJoint {
            name: b.name.clone(),
            first_channel: channels.len() - own.len(),
            end_site: own.is_empty() && !has_children[i],
            channels: own,
            line: 0,
        });
    }
    let values = values_for(e, "bvh_file", file_id, &channels)?;
    bvh::motion_from_values(joints, &nodes, &values, rate_hz, unit_m)
        .map_err(|er| take_err("bvh_file", file_id, er))
}
