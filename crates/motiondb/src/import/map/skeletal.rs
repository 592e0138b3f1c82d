//! ASF/AMC and BVH: skeletons, joint channels, frames and physics.

use super::*;
use crate::datasets::bandai;

pub(super) fn axis_letter(a: Axis) -> char {
    a.letter()
}

pub(super) fn channel_name(c: &Channel) -> String {
    match c {
        Channel::Rotation(a) => format!("r{}", axis_letter(*a).to_ascii_lowercase()),
        Channel::Translation(a) => format!("t{}", axis_letter(*a).to_ascii_lowercase()),
        Channel::Length => "l".to_owned(),
    }
}

/// Column of a channel in amc_data / bvh_data (tx ty tz rx ry rz l).
pub(super) fn column_of(c: &Channel) -> usize {
    let axis = |a: &Axis| match a {
        Axis::X => 0,
        Axis::Y => 1,
        Axis::Z => 2,
    };
    match c {
        Channel::Translation(a) => axis(a),
        Channel::Rotation(a) => 3 + axis(a),
        Channel::Length => 6,
    }
}

/// The ASF an AMC belongs to: in the AMC's folder or a sibling `asf/` folder; HDM05's
/// `HDM_<actor>.asf` or CMU's `<subject>.asf` by name, else the only one.
pub(super) fn find_asf<'f>(files: &'f [SourceFile], amc_path: &str) -> Result<&'f SourceFile> {
    let dir = dir_of(amc_path);
    let parent = dir_of(dir);
    let sibling = if parent.is_empty() {
        "asf".to_owned()
    } else {
        format!("{parent}/asf")
    };
    let candidates: Vec<&SourceFile> = files
        .iter()
        .filter(|f| kind_of(&f.path) == Kind::Asf)
        .filter(|f| {
            let d = dir_of(&f.path);
            d == dir || d == sibling
        })
        .collect();
    let stem = file_name(amc_path);
    let wanted: Option<String> = {
        let parts: Vec<&str> = stem.split('_').collect();
        if parts.len() > 2 && parts[0] == "HDM" {
            Some(format!("HDM_{}.asf", parts[1]))
        } else if parts.len() >= 2 && parts[0].bytes().all(|b| b.is_ascii_digit()) {
            Some(format!("{}.asf", parts[0]))
        } else {
            None
        }
    };
    if let Some(w) = &wanted {
        if let Some(f) = candidates
            .iter()
            .find(|f| file_name(&f.path).eq_ignore_ascii_case(w))
        {
            return Ok(f);
        }
    }
    match candidates.as_slice() {
        [one] => Ok(one),
        [] => Err(Error::Import(format!(
            "{amc_path}: no ASF skeleton found beside it or in {sibling}/ (add the .asf file)"
        ))),
        many => Err(Error::Import(format!(
            "{amc_path}: {} ASF files beside it and none named {}: {}",
            many.len(),
            wanted.as_deref().unwrap_or("after it"),
            many.iter()
                .map(|f| file_name(&f.path))
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

/// Imports an ASF (skeleton_misc + skeleton rows) unless its bytes are there already;
/// returns (skeleton id, None).
pub(super) fn import_asf<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    file: &SourceFile,
    hash: &str,
) -> Result<(i64, Option<i64>)> {
    let rows = e.query(
        "SELECT file_id FROM source_file WHERE sha256 = ?1 AND file_table = 'skeleton_misc'",
        &[hash.into()],
    )?;
    if !rows.is_empty() {
        return Ok((rows.get(0, 0)?, None));
    }
    let asf = asf_amc::read_asf(&file.bytes).map_err(|er| format_err(&file.path, er))?;
    let id = insert_asf(e, ctx, &asf, &file.path)?;
    record_source(e, ctx, file, hash, "asf", None, "skeleton_misc", id)?;
    Ok((id, None))
}

pub(super) fn insert_asf<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    asf: &Asf,
    path: &str,
) -> Result<i64> {
    let mpu = asf.units.metres_per_unit;
    let deg = asf.units.angle == AngleUnit::Degrees;
    let ang = |r: f64| if deg { r.to_degrees() } else { r };
    let axis_text = |axes: &[Axis]| axes.iter().map(|a| a.letter()).collect::<String>();
    let root_order = asf
        .root
        .order
        .iter()
        .map(|c| channel_name(c).to_ascii_uppercase())
        .collect::<Vec<_>>()
        .join(" ");
    let p = asf.root.position_m / mpu;
    let o = asf.root.orientation_rad;
    let name = asf
        .name
        .clone()
        .unwrap_or_else(|| file_name(path).to_owned());
    let id = insert_returning_id(
        e,
        "INSERT INTO skeleton_misc (name, path, version, mass, length, angle_unit, root_order, \
         root_axis, root_position_x, root_position_y, root_position_z, root_orientation_x, \
         root_orientation_y, root_orientation_z, documentation) VALUES (?1, ?2, ?3, ?4, ?5, \
         ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15) RETURNING id",
        &[
            name.as_str().into(),
            path.into(),
            asf.version.as_deref().map_or(Value::Null, Value::from),
            asf.units.mass.into(),
            asf.units.length.into(),
            (if deg { "deg" } else { "rad" }).into(),
            root_order.as_str().into(),
            axis_text(&asf.root.axis).as_str().into(),
            p.x.into(),
            p.y.into(),
            p.z.into(),
            ang(o[0]).into(),
            ang(o[1]).into(),
            ang(o[2]).into(),
            asf.documentation.as_str().into(),
        ],
    )?;
    ctx.count("skeleton_misc", 1);
    let root = named_id(e, ctx, "joints", "root")?;
    e.execute(
        "INSERT INTO skeleton (skeleton_id, joint_id, parent_id, dof) VALUES (?1, ?2, NULL, ?3)",
        &[
            id.into(),
            root.into(),
            root_order.to_ascii_lowercase().into(),
        ],
    )?;
    ctx.count("skeleton", 1);
    for b in &asf.bones {
        let joint = named_id(e, ctx, "joints", &b.name)?;
        let parent = match b.parent {
            Some(pi) => {
                let pname = asf.bones[pi].name.clone();
                named_id(e, ctx, "joints", &pname)?
            }
            None => root,
        };
        let dof = b.dof.iter().map(channel_name).collect::<Vec<_>>().join(" ");
        let limits = b
            .limits
            .iter()
            .map(|(lo, hi)| {
                let conv = |v: f64| if v.is_finite() { ang(v) } else { v };
                format!("({} {})", fmt_limit(conv(*lo)), fmt_limit(conv(*hi)))
            })
            .collect::<Vec<_>>()
            .join(" ");
        e.execute(
            "INSERT INTO skeleton (skeleton_id, joint_id, parent_id, direction_x, direction_y, \
             direction_z, length, axis_x, axis_y, axis_z, axis_order, dof, limits) VALUES \
             (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)",
            &[
                id.into(),
                joint.into(),
                parent.into(),
                b.direction.x.into(),
                b.direction.y.into(),
                b.direction.z.into(),
                (b.length_m / mpu).into(),
                ang(b.axis_rad[0]).into(),
                ang(b.axis_rad[1]).into(),
                ang(b.axis_rad[2]).into(),
                axis_text(&b.axis_order).as_str().into(),
                dof.as_str().into(),
                if limits.is_empty() {
                    Value::Null
                } else {
                    limits.as_str().into()
                },
            ],
        )?;
        ctx.count("skeleton", 1);
    }
    Ok(id)
}

pub(super) fn fmt_limit(v: f64) -> String {
    if v == f64::INFINITY {
        "inf".into()
    } else if v == f64::NEG_INFINITY {
        "-inf".into()
    } else {
        format!("{v}")
    }
}

pub(super) fn import_amc<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    file: &SourceFile,
) -> Result<(i64, &'static str, i64)> {
    let asf_file = find_asf(ctx.files, &file.path)?;
    let asf = asf_amc::read_asf(&asf_file.bytes).map_err(|er| format_err(&asf_file.path, er))?;
    let asf_hash = sha256_hex(&asf_file.bytes);
    let skeleton_id = match e
        .query(
            "SELECT file_id FROM source_file WHERE sha256 = ?1 AND file_table = 'skeleton_misc'",
            &[asf_hash.as_str().into()],
        )?
        .rows
        .first()
    {
        Some(row) => match row.first() {
            Some(Value::Integer(id)) => *id,
            _ => {
                return Err(Error::Import(
                    "source_file.file_id is not an integer".into(),
                ))
            }
        },
        None => {
            let id = insert_asf(e, ctx, &asf, &asf_file.path)?;
            record_source(
                e,
                ctx,
                asf_file,
                &asf_hash,
                "asf",
                None,
                "skeleton_misc",
                id,
            )?;
            id
        }
    };
    let take = names::parse_take(&file.path);
    let rate = take.rate_hz.unwrap_or(ctx.options.amc_rate_hz);
    let (motion, raw) = asf_amc::read_amc_values(&asf, &file.bytes, rate)
        .map_err(|er| format_err(&file.path, er))?;
    let frames = motion.frames();
    let motion_id = motion_id(e, ctx, &take, "amc", &file.path)?;
    let file_id = skeletal_file(
        e,
        ctx,
        "amc_file",
        motion_id,
        skeleton_id,
        &file.path,
        frames,
        rate,
        Unit::Angle {
            degrees: raw.degrees,
        },
    )?;
    // Slots: root, then each bone with dofs; value offsets into a frame's values.
    let mut slots: Vec<JointSlot> = Vec::new();
    let mut names_out: Vec<String> = Vec::new();
    let root = named_id(e, ctx, "joints", "root")?;
    if !asf.root.order.is_empty() {
        slots.push((root, asf.root.order.iter().map(column_of).collect(), 0));
        names_out.extend(
            asf.root
                .order
                .iter()
                .map(|c| format!("root.{}", channel_name(c))),
        );
    }
    let mut first = asf.root.order.len();
    for b in &asf.bones {
        if b.dof.is_empty() {
            continue;
        }
        let j = named_id(e, ctx, "joints", &b.name)?;
        slots.push((j, b.dof.iter().map(column_of).collect(), first));
        names_out.extend(
            b.dof
                .iter()
                .map(|c| format!("{}.{}", b.name, channel_name(c))),
        );
        first += b.dof.len();
    }
    joint_rows(
        e,
        ctx,
        "amc_file",
        file_id,
        frames,
        &slots,
        &raw.values,
        raw.per_frame,
        &names_out,
    )?;
    finish_take(e, ctx, motion_id, &take, frames)?;
    physics(e, ctx, motion_id, &motion, take.actor.as_deref())?;
    Ok((motion_id, "amc_file", file_id))
}

/// How a skeletal take's values are to be read back: an AMC's angle unit, a BVH's length
/// unit.
#[derive(Clone, Copy)]
pub(super) enum Unit {
    Angle { degrees: bool },
    LengthM(f64),
}

/// The `<format>_file` row of a skeletal take (AMC, BVH); returns its id.
#[allow(clippy::too_many_arguments)]
pub(super) fn skeletal_file<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    table: &'static str,
    motion_id: i64,
    skeleton_id: i64,
    path: &str,
    frames: usize,
    rate_hz: f64,
    unit: Unit,
) -> Result<i64> {
    let (column, value) = match unit {
        Unit::Angle { degrees } => (
            "angle_unit",
            Value::from(if degrees { "deg" } else { "rad" }),
        ),
        Unit::LengthM(m) => ("length_unit_m", Value::Real(m)),
    };
    let sql = format!(
        "INSERT INTO {table} (motion_id, skeleton_id, path, frame_count, frame_rate, sync_frame, \
         {column}) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7) RETURNING id"
    );
    let id = insert_returning_id(
        e,
        &sql,
        &[
            motion_id.into(),
            skeleton_id.into(),
            path.into(),
            (frames as i64).into(),
            rate_hz.into(),
            Value::Real(0.0),
            value,
        ],
    )?;
    ctx.count(table, 1);
    Ok(id)
}

/// A joint's channels within a frame's values: the joint's id, the data-table column of
/// each channel ([`column_of`]) and the offset of its first value.
type JointSlot = (i64, Vec<usize>, usize);

/// The data rows of a skeletal take — per frame, one row per joint with channels, each
/// value in its column (`tx ty tz rx ry rz`, and `l` for AMC), NULL elsewhere — and its
/// frame blob (`values` as written, frames × `per_frame`, channels named `names`).
#[allow(clippy::too_many_arguments)]
pub(super) fn joint_rows<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    file_table: &'static str,
    file_id: i64,
    frames: usize,
    slots: &[JointSlot],
    values: &[f64],
    per_frame: usize,
    names: &[String],
) -> Result<()> {
    let (data_table, value_cols): (&'static str, usize) = match file_table {
        "amc_file" => ("amc_data", 7),
        _ => ("bvh_data", 6),
    };
    let columns = ["tx", "ty", "tz", "rx", "ry", "rz", "l"][..value_cols].join(", ");
    let marks: Vec<String> = (1..=3 + value_cols).map(|i| format!("?{i}")).collect();
    let sql = format!(
        "INSERT INTO {data_table} ({file_table}_id, frame, joint_id, {columns}) VALUES ({})",
        marks.join(", ")
    );
    let n = slots.len();
    bulk(
        e,
        ctx,
        data_table,
        &sql,
        3 + value_cols,
        frames * n,
        |r, out| {
            let (f, s) = (r / n, r % n);
            let (joint, cols, first) = &slots[s];
            out.push(file_id.into());
            out.push((f as i64).into());
            out.push((*joint).into());
            let start = out.len();
            out.resize(start + value_cols, Value::Null);
            for (k, &c) in cols.iter().enumerate() {
                if c < value_cols {
                    out[start + c] = Value::Real(values[f * per_frame + first + k]);
                }
            }
        },
    )?;
    if ctx.options.frame_blobs {
        let as_f32: Vec<f32> = values.iter().map(|&v| v as f32).collect();
        put_frame_blob(e, file_table, file_id, frames, names, &as_f32)?;
        ctx.count("frame_blob", 1);
    }
    Ok(())
}

/// Subject link and class annotation of a take.
pub(super) fn finish_take<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    motion_id: i64,
    take: &TakeName,
    frames: usize,
) -> Result<()> {
    if let Some(actor) = &take.actor {
        link_subject(e, ctx, motion_id, actor, &Demographics::default())?;
    }
    let span = (0, frames.saturating_sub(1));
    if let Some(class) = &take.class {
        annotate(e, ctx, motion_id, &names::class_chain(class), span)?;
    }
    let described = ctx
        .options
        .descriptions
        .iter()
        .find(|(t, _)| *t == take.motion)
        .map(|(_, d)| d.clone());
    if let Some(d) = described {
        annotate(e, ctx, motion_id, &names::class_chain(&d), span)?;
    }
    Ok(())
}

pub(super) fn physics<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    motion_id: i64,
    motion: &Motion,
    _actor: Option<&str>,
) -> Result<()> {
    if !ctx.options.physics || ctx.options.subjects == Subjects::Quadruped {
        return Ok(());
    }
    let n: i64 = e
        .query(
            "SELECT count(*) FROM physics_based_features WHERE motion_id = ?1",
            &[motion_id.into()],
        )?
        .get(0, 0)?;
    if n > 0 {
        return Ok(());
    }
    let female: i64 = e
        .query(
            "SELECT count(*) FROM actors_motion am JOIN actors a ON a.id = am.actors_id \
             WHERE am.motion_id = ?1 AND a.gender = 'F'",
            &[motion_id.into()],
        )?
        .get(0, 0)?;
    let Some(f) = crate::physics::features(motion, ctx.options.default_body_mass_kg, female > 0)
    else {
        return Ok(());
    };
    let frames = f.com_m.len() / 3;
    bulk(
        e,
        ctx,
        "physics_based_features",
        "INSERT INTO physics_based_features (motion_id, frame, com_x_m, com_y_m, com_z_m, \
         zmp_x_m, zmp_z_m, ang_mom_x_kgm2ps, ang_mom_y_kgm2ps, ang_mom_z_kgm2ps) VALUES \
         (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
        10,
        frames,
        |i, out| {
            out.push(motion_id.into());
            out.push((i as i64).into());
            for k in 0..3 {
                out.push(opt(f.com_m[3 * i + k].into()));
            }
            for k in 0..2 {
                out.push(opt(f.zmp_m[2 * i + k].into()));
            }
            for k in 0..3 {
                out.push(opt(f.angular_momentum_kgm2ps[3 * i + k].into()));
            }
        },
    )
}

// ---------------------------------------------------------------------------------------
// BVH.

/// A Bandai Namco take's content and style: from its JSON sidecar through the label
/// files beside it, else (with a warning naming the file and why) from its name;
/// `None` for another file.
fn bandai_labels(ctx: &mut Context<'_>, path: &str) -> Option<(String, String)> {
    let name = bandai::parse_name(path)?;
    let dir = dir_of(path);
    let beside = |n: &str| {
        ctx.files
            .iter()
            .find(|f| dir_of(&f.path) == dir && file_name(&f.path) == n)
    };
    let stem = file_name(path)
        .rsplit_once('.')
        .map_or(file_name(path), |(s, _)| s);
    let json_name = format!("{stem}.json");
    let read = match (
        beside(&json_name),
        beside("content_label.txt"),
        beside("style_label.txt"),
    ) {
        (Some(j), Some(c), Some(s)) => {
            let contents = bandai::labels(&String::from_utf8_lossy(&c.bytes));
            let styles = bandai::labels(&String::from_utf8_lossy(&s.bytes));
            bandai::sidecar(&j.bytes, &contents, &styles).map_err(|e| e.in_file(&j.path))
        }
        (j, c, s) => Err(format!(
            "{path}: no {} beside it",
            [
                (j.is_none(), json_name.as_str()),
                (c.is_none(), "content_label.txt"),
                (s.is_none(), "style_label.txt")
            ]
            .iter()
            .filter(|(missing, _)| *missing)
            .map(|(_, n)| *n)
            .collect::<Vec<_>>()
            .join(", ")
        )),
    };
    match read {
        Ok((content, style)) => {
            if (content.as_str(), style.as_str()) != (name.content.as_str(), name.style.as_str()) {
                ctx.warnings.push(format!(
                    "{path}: its sidecar says {content}/{style}, its name {}/{}: the sidecar's kept",
                    name.content, name.style
                ));
            }
            Some((content, style))
        }
        Err(why) => {
            ctx.warnings
                .push(format!("{why}; content and style taken from the file name"));
            Some((name.content, name.style))
        }
    }
}

pub(super) fn import_bvh<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    file: &SourceFile,
) -> Result<(i64, &'static str, i64)> {
    let unit = ctx.options.bvh_length_unit_m;
    let b = bvh::read_with(
        &file.bytes,
        &bvh::ReadOptions {
            length_unit_m: unit,
        },
    )
    .map_err(|er| format_err(&file.path, er))?;
    let frames = b.motion.frames();
    let rate = 1.0 / b.frame_time_s;
    let mut take = names::parse_take(&file.path);
    let bandai = bandai_labels(ctx, &file.path);
    if bandai.is_some() {
        take.source = Some(bandai::SOURCE.into());
    }
    // The dog clips: subject and motion type from the clip list beside them.
    let mut dog_kind: Option<String> = None;
    if ctx.options.subjects == Subjects::Quadruped {
        let dir = dir_of(&file.path);
        if let Some(info) = ctx
            .files
            .iter()
            .find(|f| dir_of(&f.path) == dir && file_name(&f.path) == "dog_clips_info.txt")
        {
            let text = String::from_utf8_lossy(&info.bytes);
            dog_kind = names::dog_clip_types(&text)
                .into_iter()
                .find(|(o, _)| *o == take.motion)
                .map(|(_, k)| k);
        }
        if take.actor.is_none() {
            take.actor = take.motion.split('_').next().map(str::to_owned);
        }
    }
    let skel = &b.motion.skeleton;
    let skeleton_id = insert_returning_id(
        e,
        "INSERT INTO skeleton_misc (name, path) VALUES (?1, ?2) RETURNING id",
        &[take.motion.as_str().into(), file.path.as_str().into()],
    )?;
    ctx.count("skeleton_misc", 1);
    let mut joint_ids = Vec::with_capacity(skel.len());
    for (i, j) in skel.joints().iter().enumerate() {
        let id = named_id(e, ctx, "joints", &j.name)?;
        joint_ids.push(id);
        let o = j.offset_in_parent_m / unit;
        let dof = b
            .joints
            .get(i)
            .map(|bj| {
                bj.channels
                    .iter()
                    .map(channel_name)
                    .collect::<Vec<_>>()
                    .join(" ")
            })
            .unwrap_or_default();
        e.execute(
            "INSERT INTO skeleton (skeleton_id, joint_id, parent_id, offset_x, offset_y, offset_z, \
             dof) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)",
            &[
                skeleton_id.into(),
                id.into(),
                j.parent.map_or(Value::Null, |p| Value::Integer(joint_ids[p])),
                o.x.into(),
                o.y.into(),
                o.z.into(),
                dof.as_str().into(),
            ],
        )?;
        ctx.count("skeleton", 1);
    }
    let motion_id = motion_id(e, ctx, &take, "bvh", &file.path)?;
    let file_id = skeletal_file(
        e,
        ctx,
        "bvh_file",
        motion_id,
        skeleton_id,
        &file.path,
        frames,
        rate,
        Unit::LengthM(unit),
    )?;
    let mut slots: Vec<JointSlot> = Vec::new();
    let mut names_out = Vec::new();
    for (i, bj) in b.joints.iter().enumerate() {
        if bj.channels.is_empty() {
            continue;
        }
        slots.push((
            joint_ids[i],
            bj.channels.iter().map(column_of).collect(),
            bj.first_channel,
        ));
        names_out.extend(
            bj.channels
                .iter()
                .map(|c| format!("{}.{}", bj.name, channel_name(c))),
        );
    }
    joint_rows(
        e,
        ctx,
        "bvh_file",
        file_id,
        frames,
        &slots,
        &b.values,
        b.channel_count,
        &names_out,
    )?;
    if let Some(actor) = take.actor.clone() {
        link_subject(e, ctx, motion_id, &actor, &Demographics::default())?;
    }
    let span = (0, frames.saturating_sub(1));
    if let Some((content, style)) = bandai {
        annotate(e, ctx, motion_id, &bandai::content_chain(&content), span)?;
        annotate(e, ctx, motion_id, &bandai::style_chain(&style), span)?;
    } else if let Some(kind) = dog_kind {
        annotate(e, ctx, motion_id, &names::quadruped_chain(&kind), span)?;
    } else if let Some(class) = &take.class {
        annotate(e, ctx, motion_id, &names::class_chain(class), span)?;
    }
    physics(e, ctx, motion_id, &b.motion, take.actor.as_deref())?;
    Ok((motion_id, "bvh_file", file_id))
}
