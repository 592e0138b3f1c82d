//! `fewimu inspect`: what a file holds.

use crate::error::Error;
use crate::load::{load, LoadOptions, Loaded};
use serde_json::{json, Value};
use std::io::Write;
use std::path::Path;

/// Summary of a loaded file with the keys the CLI promises: `format`, `frames`,
/// `rate_hz`, `duration_s`, `labels`, `units`, `events`, `warnings`, plus format-specific
/// keys.
pub fn summary(path: &Path, loaded: &Loaded) -> Value {
    let duration = |frames: usize, rate: f64| {
        if rate > 0.0 {
            frames.saturating_sub(1) as f64 / rate
        } else {
            0.0
        }
    };
    let mut v = match loaded {
        Loaded::Motion {
            format,
            motion,
            extra,
        } => {
            let mut v = json!({
                "format": format.to_string(),
                "frames": motion.frames(),
                "rate_hz": motion.rate_hz,
                "duration_s": motion.duration_s(),
                "labels": motion.skeleton.joints().iter().map(|j| j.name.clone()).collect::<Vec<_>>(),
                "units": { "length": "m", "angle": "rad" },
                "events": [],
                "warnings": [],
                "joints": motion.skeleton.len(),
            });
            merge(&mut v, extra);
            v
        }
        Loaded::Skeleton(asf) => json!({
            "format": "ASF",
            "frames": 0,
            "rate_hz": null,
            "duration_s": 0.0,
            "labels": asf.bones.iter().map(|b| b.name.clone()).collect::<Vec<_>>(),
            "units": { "length": "m", "angle": "rad", "metres_per_asf_unit": asf.units.metres_per_unit },
            "events": [],
            "warnings": [],
            "joints": asf.skeleton.len(),
            "name": asf.name,
        }),
        Loaded::C3d(c) => json!({
            "format": "C3D",
            "processor": format!("{:?}", c.processor),
            "frames": c.frames,
            "first_frame": c.points.first_frame,
            "rate_hz": c.points.rate_hz,
            "duration_s": duration(c.frames, c.points.rate_hz),
            "labels": c.points.labels,
            "units": { "points": c.points.units, "analog": c.analog.units },
            "events": c.events.iter().map(|e| json!({ "label": e.label, "context": e.context, "time_s": e.time_s, "frame": e.frame })).collect::<Vec<_>>(),
            "warnings": c.warnings,
            "points": c.points.labels.len(),
            "point_scale": c.header.scale,
            "analog_channels": c.analog.labels.len(),
            "analog_labels": c.analog.labels,
            "analog_rate_hz": c.analog.rate_hz,
            "force_platforms": c.force_platforms.iter().map(|p| json!({ "type": p.plate_type, "channels": p.channels })).collect::<Vec<_>>(),
        }),
        Loaded::Trc(t) => json!({
            "format": "TRC",
            "frames": t.markers.frames(),
            "first_frame": t.markers.first_frame,
            "rate_hz": t.markers.rate_hz,
            "duration_s": duration(t.markers.frames(), t.markers.rate_hz),
            "labels": t.markers.labels,
            "units": { "points": t.markers.units },
            "events": [],
            "warnings": [],
            "points": t.markers.labels.len(),
        }),
        Loaded::Table(t) => {
            let rate = t.rate_hz();
            json!({
                "format": "MOT",
                "frames": t.rows(),
                "rate_hz": rate,
                "duration_s": rate.map_or(0.0, |r| duration(t.rows(), r)),
                "labels": t.names,
                "units": { "in_degrees": t.in_degrees },
                "events": [],
                "warnings": [],
                "columns": t.cols(),
            })
        }
        Loaded::Imu(format, rec) => json!({
            "format": format.to_string(),
            "frames": rec.samples(),
            "rate_hz": rec.rate_hz,
            "duration_s": duration(rec.samples(), rec.rate_hz),
            "labels": rec.channels.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
            "units": rec.channels.iter().map(|c| c.unit.clone()).collect::<Vec<_>>(),
            "events": [],
            "warnings": rec.warnings,
            "sensor_id": rec.sensor_id,
            "gaps": rec.gaps.len(),
            "missing_samples": rec.gaps.iter().map(|g| g.missing).sum::<usize>(),
            "first_packet_counter": rec.packet_counter.as_ref().and_then(|c| c.first()),
            "metadata": rec.metadata.iter().map(|(k, v)| json!([k, v])).collect::<Vec<_>>(),
        }),
    };
    merge(&mut v, &json!({ "file": path.display().to_string() }));
    v
}

fn merge(into: &mut Value, extra: &Value) {
    if let (Some(a), Some(b)) = (into.as_object_mut(), extra.as_object()) {
        for (k, v) in b {
            a.insert(k.clone(), v.clone());
        }
    }
}

/// Runs the command.
pub fn run(
    path: &Path,
    opts: &LoadOptions,
    as_json: bool,
    out: &mut impl Write,
) -> Result<(), Error> {
    let loaded = load(path, opts)?;
    let v = summary(path, &loaded);
    if as_json {
        serde_json::to_writer_pretty(&mut *out, &v).map_err(std::io::Error::from)?;
        writeln!(out)?;
        return Ok(());
    }
    let get = |k: &str| v.get(k).cloned().unwrap_or(Value::Null);
    writeln!(
        out,
        "{}: {}",
        path.display(),
        get("format").as_str().unwrap_or("?")
    )?;
    writeln!(
        out,
        "  frames    {} at {} Hz ({:.3} s)",
        get("frames"),
        get("rate_hz"),
        get("duration_s").as_f64().unwrap_or(0.0)
    )?;
    let labels: Vec<String> = get("labels")
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|l| l.as_str().map(str::to_owned))
                .collect()
        })
        .unwrap_or_default();
    let shown = labels
        .iter()
        .take(12)
        .cloned()
        .collect::<Vec<_>>()
        .join(", ");
    writeln!(
        out,
        "  labels    {} ({}{})",
        labels.len(),
        shown,
        if labels.len() > 12 { ", …" } else { "" }
    )?;
    writeln!(out, "  units     {}", get("units"))?;
    for (k, val) in v.as_object().into_iter().flatten() {
        if [
            "format",
            "frames",
            "rate_hz",
            "duration_s",
            "labels",
            "units",
            "warnings",
            "file",
            "metadata",
            "analog_labels",
        ]
        .contains(&k.as_str())
        {
            continue;
        }
        if val.as_array().is_some_and(|a| a.is_empty()) {
            continue;
        }
        writeln!(out, "  {k:<9} {val}")?;
    }
    for w in get("warnings").as_array().into_iter().flatten() {
        writeln!(out, "  warning   {}", w.as_str().unwrap_or(""))?;
    }
    Ok(())
}
