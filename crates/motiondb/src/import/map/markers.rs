//! Markers: C3D and TRC.

use super::*;

pub(super) fn marker_rows<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    table: &'static str,
    file_id: i64,
    m: &MarkerData,
    path: &str,
    residuals: bool,
) -> Result<Vec<f32>> {
    // POINT:UNITS may be empty in older C3D files; C3D software (Vicon, ezc3d, c3d.org's
    // own tools) reads such points as millimetres.
    let scale = if m.units.trim().is_empty() {
        Some(1e-3)
    } else {
        m.metres_per_unit()
    };
    let scale = scale.ok_or_else(|| {
        Error::Import(format!(
            "{path}: unknown length unit '{}' (expected mm, cm, m or in)",
            m.units
        ))
    })?;
    let mut ids = Vec::with_capacity(m.labels.len());
    for l in unique_labels(&m.labels) {
        ids.push(named_id(e, ctx, "markers", &l)?);
    }
    let n = m.labels.len();
    let frames = m.frames();
    let key = table.replace("_data", "_file_id");
    let (sql, width) = if residuals {
        (
            format!(
                "INSERT INTO {table} ({key}, frame, marker_id, x, y, z, residual) \
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)"
            ),
            7,
        )
    } else {
        (
            format!(
                "INSERT INTO {table} ({key}, frame, marker_id, x, y, z) \
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6)"
            ),
            6,
        )
    };
    let metres: Vec<f32> = m
        .positions
        .iter()
        .map(|&v| (f64::from(v) * scale) as f32)
        .collect();
    bulk(e, ctx, table, &sql, width, frames * n, |r, out| {
        out.push(file_id.into());
        out.push(((r / n) as i64).into());
        out.push(ids[r % n].into());
        for k in 0..3 {
            out.push(opt(metres[3 * r + k].into()));
        }
        if residuals {
            let res = m.residuals.get(r).copied().unwrap_or(0.0);
            out.push(if res < 0.0 {
                Value::Null
            } else {
                Value::Real(res.into())
            });
        }
    })?;
    Ok(metres)
}

/// Labels made unique within a file: a label used again gets `~2`, `~3`, … (some C3D
/// files repeat a label; each trajectory is kept).
pub(super) fn unique_labels(labels: &[String]) -> Vec<String> {
    let mut seen: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
    labels
        .iter()
        .map(|l| {
            let n = seen.entry(l.as_str()).or_insert(0);
            *n += 1;
            if *n == 1 {
                l.clone()
            } else {
                format!("{l}~{n}")
            }
        })
        .collect()
}

pub(super) fn marker_channel_names(m: &MarkerData) -> Vec<String> {
    unique_labels(&m.labels)
        .iter()
        .flat_map(|l| ["x", "y", "z"].map(|c| format!("{l}.{c}")))
        .collect()
}

pub(super) fn import_c3d<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    file: &SourceFile,
) -> Result<(i64, &'static str, i64)> {
    let c: C3d = c3d::read(&file.bytes).map_err(|er| format_err(&file.path, er))?;
    let take = names::parse_take(&file.path);
    let frames = c.frames;
    let rate = c.points.rate_hz;
    let motion_id = motion_id(e, ctx, &take, "c3d", &file.path)?;
    let has_analog = !c.analog.labels.is_empty();
    let file_id = insert_returning_id(
        e,
        "INSERT INTO c3d_file (motion_id, path, frame_count, frame_rate, sync_frame, first_frame, \
         analog_rate) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7) RETURNING id",
        &[
            motion_id.into(),
            file.path.as_str().into(),
            (frames as i64).into(),
            rate.into(),
            if take.source.is_some() {
                Value::Real(0.0)
            } else {
                Value::Null
            },
            c.points.first_frame.into(),
            if has_analog {
                Value::Real(c.analog.rate_hz)
            } else {
                Value::Null
            },
        ],
    )?;
    ctx.count("c3d_file", 1);
    let metres = marker_rows(e, ctx, "c3d_data", file_id, &c.points, &file.path, true)?;
    if ctx.options.frame_blobs && !c.points.labels.is_empty() {
        put_frame_blob(
            e,
            "c3d_file",
            file_id,
            frames,
            &marker_channel_names(&c.points),
            &metres,
        )?;
        ctx.count("frame_blob", 1);
    }
    if has_analog {
        let a = &c.analog;
        for (i, l) in a.labels.iter().enumerate() {
            e.execute(
                "INSERT INTO c3d_analog_channel (c3d_file_id, channel, label, unit) VALUES (?1, ?2, ?3, ?4)",
                &[
                    file_id.into(),
                    (i as i64).into(),
                    l.as_str().into(),
                    a.units.get(i).map_or(Value::Null, |u| Value::from(u.as_str())),
                ],
            )?;
            ctx.count("c3d_analog_channel", 1);
        }
        let nch = a.channels();
        bulk(
            e,
            ctx,
            "c3d_analog_data",
            "INSERT INTO c3d_analog_data (c3d_file_id, sample, channel, value) VALUES (?1, ?2, ?3, ?4)",
            4,
            a.samples() * nch,
            |r, out| {
                out.push(file_id.into());
                out.push(((r / nch) as i64).into());
                out.push(((r % nch) as i64).into());
                out.push(opt(a.data[r].into()));
            },
        )?;
    }
    for ev in &c.events {
        e.execute(
            "INSERT INTO c3d_event (c3d_file_id, label, context, time_s, frame) VALUES (?1, ?2, ?3, ?4, ?5)",
            &[
                file_id.into(),
                ev.label.as_str().into(),
                ev.context.as_str().into(),
                ev.time_s.into(),
                ev.frame.into(),
            ],
        )?;
        ctx.count("c3d_event", 1);
    }
    for (i, p) in c.force_platforms.iter().enumerate() {
        let corners = p
            .corners
            .iter()
            .flatten()
            .map(|v| format!("{v}"))
            .collect::<Vec<_>>()
            .join(",");
        let origin = p
            .origin
            .iter()
            .map(|v| format!("{v}"))
            .collect::<Vec<_>>()
            .join(",");
        e.execute(
            "INSERT INTO c3d_force_platform (c3d_file_id, platform, type, corners, origin) \
             VALUES (?1, ?2, ?3, ?4, ?5)",
            &[
                file_id.into(),
                (i as i64).into(),
                p.plate_type.into(),
                corners.as_str().into(),
                origin.as_str().into(),
            ],
        )?;
        ctx.count("c3d_force_platform", 1);
    }
    finish_take(e, ctx, motion_id, &take, frames)?;
    Ok((motion_id, "c3d_file", file_id))
}

pub(super) fn import_trc<E: Engine + ?Sized>(
    e: &mut E,
    ctx: &mut Context<'_>,
    file: &SourceFile,
) -> Result<(i64, &'static str, i64)> {
    let t = trc::read_trc(&file.bytes).map_err(|er| format_err(&file.path, er))?;
    let take = names::parse_take(&file.path);
    let frames = t.markers.frames();
    let motion_id = motion_id(e, ctx, &take, "trc", &file.path)?;
    let file_id = insert_returning_id(
        e,
        "INSERT INTO trc_file (motion_id, path, frame_count, frame_rate, sync_frame, first_frame, \
         units) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7) RETURNING id",
        &[
            motion_id.into(),
            file.path.as_str().into(),
            (frames as i64).into(),
            t.markers.rate_hz.into(),
            Value::Null,
            t.markers.first_frame.into(),
            t.markers.units.as_str().into(),
        ],
    )?;
    ctx.count("trc_file", 1);
    let metres = marker_rows(e, ctx, "trc_data", file_id, &t.markers, &file.path, false)?;
    if ctx.options.frame_blobs && !t.markers.labels.is_empty() {
        put_frame_blob(
            e,
            "trc_file",
            file_id,
            frames,
            &marker_channel_names(&t.markers),
            &metres,
        )?;
        ctx.count("frame_blob", 1);
    }
    finish_take(e, ctx, motion_id, &take, frames)?;
    Ok((motion_id, "trc_file", file_id))
}
