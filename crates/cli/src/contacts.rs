//! `fewimu contacts`: ground contacts from a lower-trunk recording — detect on one file,
//! or evaluate on the Voisard and Mobilise-D layouts against their references.

use crate::error::{read_file, Error};
use fewimu_contacts::eval::{score, Counts, Metrics, Reference};
use fewimu_contacts::{
    causal, dissertation, gait, CausalParams, Contacts, FinalContact, Foot, FootState, TrunkImu,
};
use fewimu_motiondb::datasets::voisard;
use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Which detector.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// The step detector (heel-strike transients, voted sway cue).
    Gait,
    /// The dissertation's method (reassigned spectrogram, cycles, yaw sign).
    Dissertation,
    /// The baseline: peaks of the vertical acceleration, feet alternating.
    Peaks,
}

/// Which dataset layout.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Dataset {
    /// `voisard2023_ipol_gait_imu`: `GaitData/<s>-<t>_lb.txt` + `<s>-<t>.json`.
    Voisard,
    /// `mobgap_tvs_lab_example`: `<participant>/derived_csv/*_lowerback_imu.csv` +
    /// `*_reference_events.csv`.
    Mobgap,
}

/// The reference system of the Mobilise-D layout.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum System {
    /// The INDIP multi-sensor inertial reference.
    Indip,
    /// Optical stereophotogrammetry.
    Stereophoto,
}

impl System {
    fn name(self) -> &'static str {
        match self {
            System::Indip => "INDIP",
            System::Stereophoto => "Stereophoto",
        }
    }
}

/// A lower-back recording ready for a detector: gaps filled, SI units.
type Trunk = crate::load::ImuAxes;

/// Reads any IMU text format the formats crate detects.
fn read_trunk(path: &Path) -> Result<Trunk, Error> {
    crate::load::imu_axes(path, "left/right needs the trunk's angular velocity")
}

/// Offline (the whole recording) or streaming (the causal detector, final contacts
/// detected or assumed).
#[derive(Clone, Copy, PartialEq)]
pub enum Mode {
    /// The batch detectors.
    Offline,
    /// The causal detector.
    Stream(FinalContact),
}

/// The mode of the `--stream` and `--assume-fc` flags.
pub fn mode(stream: bool, assume_fc: bool) -> Mode {
    match (stream, assume_fc) {
        (false, _) => Mode::Offline,
        (true, false) => Mode::Stream(FinalContact::Detect),
        (true, true) => Mode::Stream(FinalContact::Share(0.2)),
    }
}

/// The causal detector's parameters for a sensor's forward axis.
fn causal_params(forward: [f32; 3], fc: FinalContact) -> CausalParams {
    CausalParams {
        forward_axis: forward,
        final_contact: fc,
        ..CausalParams::default()
    }
}

/// The latency of a method, s: how long after a frame its states are final.
fn latency_s(method: Method, mode: Mode, forward: [f32; 3], rate_hz: f64) -> Option<f64> {
    match (mode, method) {
        (Mode::Stream(fc), _) => Some(causal_params(forward, fc).latency_s(rate_hz)),
        (Mode::Offline, Method::Gait) => Some(gait::GaitParams::default().lookahead_s()),
        // Batch only: the whole recording.
        (Mode::Offline, _) => None,
    }
}

fn run_method(
    path: &Path,
    t: &Trunk,
    method: Method,
    mode: Mode,
    forward: [f32; 3],
) -> Result<Contacts, Error> {
    let fail = |source| Error::Contacts {
        path: path.to_owned(),
        source,
    };
    let imu = TrunkImu::new(t.rate_hz, &t.acc, &t.gyr).map_err(fail)?;
    if let Mode::Stream(fc) = mode {
        if method != Method::Gait {
            return Err(Error::Usage(
                "--stream runs the causal step detector: leave --method at gait".into(),
            ));
        }
        return causal::detect_causal(&imu, &causal_params(forward, fc)).map_err(fail);
    }
    match method {
        Method::Gait => gait::detect(
            &imu,
            &gait::GaitParams {
                forward_axis: forward,
                ..gait::GaitParams::default()
            },
        ),
        Method::Dissertation => dissertation::detect(
            &imu,
            &dissertation::DissertationParams {
                forward_axis: forward,
                ..dissertation::DissertationParams::default()
            },
        ),
        Method::Peaks => fewimu_contacts::baseline::detect_peaks(&imu),
    }
    .map_err(fail)
}

/// Parses `x,y,z`.
pub fn parse_axis(s: &str) -> Result<[f32; 3], String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|t| {
            t.trim()
                .parse::<f32>()
                .map_err(|_| format!("{t:?} is not a number"))
        })
        .collect::<Result<_, _>>()?;
    v.try_into()
        .map_err(|v: Vec<f32>| format!("expected x,y,z, got {} numbers", v.len()))
}

fn state_char(s: FootState) -> char {
    match s {
        FootState::Contact => 'C',
        FootState::NoContact => 'S',
        FootState::Unreliable => 'U',
    }
}

/// `fewimu contacts detect`.
pub fn detect(
    path: &Path,
    method: Method,
    mode: Mode,
    forward: [f32; 3],
    json_out: bool,
    out: &mut impl Write,
) -> Result<(), Error> {
    let t = read_trunk(path)?;
    let c = run_method(path, &t, method, mode, forward)?;
    if json_out {
        let steps: Vec<Value> = c
            .steps
            .iter()
            .map(|s| json!({"ic_s": s.ic as f64 / c.rate_hz, "foot": s.foot.name(), "end_s": s.end as f64 / c.rate_hz, "fc_s": s.fc.map(|f| f as f64 / c.rate_hz)}))
            .collect();
        let states = |v: &[FootState]| v.iter().map(|s| state_char(*s)).collect::<String>();
        let doc = json!({
            "file": path.display().to_string(),
            "rate_hz": c.rate_hz,
            "frames": c.frames(),
            "gap_values_filled": t.filled,
            "reliable_frames_pct": 100.0 * c.reliable_share(),
            "latency_s": latency_s(method, mode, forward, c.rate_hz),
            "steps": steps,
            "left": states(&c.left),
            "right": states(&c.right),
            "states": "C contact, S swing (no contact), U unreliable",
        });
        writeln!(out, "{doc}")?;
    } else {
        writeln!(out, "time_s,left,right")?;
        for i in 0..c.frames() {
            writeln!(
                out,
                "{:.3},{},{}",
                i as f64 / c.rate_hz,
                state_char(c.left[i]),
                state_char(c.right[i])
            )?;
        }
    }
    Ok(())
}

/// One evaluated trial.
struct Trial {
    name: String,
    samples: usize,
    seconds: f64,
    counts: Counts,
}

fn metrics_json(m: &Metrics) -> serde_json::Map<String, Value> {
    let num = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    let mut o = serde_json::Map::new();
    for (k, v) in [
        ("steps_detected_pct", m.steps_detected_pct),
        ("lr_classified_pct", m.lr_classified_pct),
        ("left_frames_pct", m.left_frames_pct),
        ("right_frames_pct", m.right_frames_pct),
        ("ic_precision", m.ic_precision),
        ("ic_recall", m.ic_recall),
        ("ic_f1_500ms", m.ic_f1_500ms),
        ("ic_precision_100ms", m.ic_precision_100ms),
        ("ic_recall_100ms", m.ic_recall_100ms),
        ("ic_f1_100ms", m.ic_f1_100ms),
        ("median_timing_error_s", m.median_timing_error_s),
        ("reliable_frames_pct", m.reliable_frames_pct),
    ] {
        o.insert(k.into(), num(v));
    }
    for (k, v) in [
        ("fc_f1_500ms", m.fc_f1_500ms),
        ("fc_f1_100ms", m.fc_f1_100ms),
    ] {
        o.insert(k.into(), v.map_or(Value::Null, |v| json!(v)));
    }
    o.insert("detected".into(), json!(m.detected));
    o.insert("reference".into(), json!(m.reference));
    o
}

/// The Voisard trials of `root` (the dataset folder, or its `GaitData`).
fn voisard_trials(root: &Path) -> Result<Vec<(String, PathBuf, PathBuf)>, Error> {
    let dir = if root.join("GaitData").is_dir() {
        root.join("GaitData")
    } else {
        root.to_owned()
    };
    let mut out = Vec::new();
    let entries = std::fs::read_dir(&dir).map_err(|source| Error::Io {
        path: dir.clone(),
        source,
    })?;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        if let Some(trial) = name.strip_suffix("_lb.txt") {
            let labels = dir.join(format!("{trial}.json"));
            if labels.is_file() {
                out.push((trial.to_owned(), e.path(), labels));
            }
        }
    }
    // Numeric order: 1-1, 1-2, 2-1, …, 10-2.
    out.sort_by_key(|(t, _, _)| {
        t.split('-')
            .map(|p| p.parse::<u32>().unwrap_or(u32::MAX))
            .collect::<Vec<_>>()
    });
    if out.is_empty() {
        return Err(Error::Usage(format!(
            "{}: no `<s>-<t>_lb.txt` with a `<s>-<t>.json` beside it (the Voisard layout)",
            dir.display()
        )));
    }
    Ok(out)
}

/// The reference of a Voisard trial (`fewimu_motiondb::datasets::voisard::contacts_reference`).
fn voisard_reference(path: &Path, frames: usize) -> Result<Reference, Error> {
    let labels = crate::load::lenient_json(path)?;
    voisard::contacts_reference(&labels, frames)
        .map_err(|e| Error::Usage(e.in_file(&path.display().to_string())))
}

/// The Mobilise-D trials of `root`: `(name, imu csv, events csv)`.
fn mobgap_trials(root: &Path) -> Result<Vec<(String, PathBuf, PathBuf)>, Error> {
    let mut out = Vec::new();
    let participants = std::fs::read_dir(root).map_err(|source| Error::Io {
        path: root.to_owned(),
        source,
    })?;
    for p in participants.flatten() {
        let dir = p.path().join("derived_csv");
        let Ok(files) = std::fs::read_dir(&dir) else {
            continue;
        };
        for f in files.flatten() {
            let name = f.file_name().to_string_lossy().to_string();
            if let Some(trial) = name.strip_suffix("_lowerback_imu.csv") {
                let events = dir.join(format!("{trial}_reference_events.csv"));
                if events.is_file() {
                    let who = p.file_name().to_string_lossy().to_string();
                    out.push((format!("{who}/{trial}"), f.path(), events));
                }
            }
        }
    }
    out.sort();
    if out.is_empty() {
        return Err(Error::Usage(format!(
            "{}: no `<participant>/derived_csv/*_lowerback_imu.csv` with its `*_reference_events.csv` (the Mobilise-D layout)",
            root.display()
        )));
    }
    Ok(out)
}

/// The reference of a Mobilise-D trial from one system's `MicroWB` events: regions = the
/// walking bouts; a foot is on the ground from its initial contact to its next final
/// contact, in the air from a final contact to the next initial contact; before a
/// foot's first event in a bout its state is unknown. `None` if the system has no bout.
fn mobgap_reference(
    path: &Path,
    frames: usize,
    rate_hz: f64,
    system: System,
) -> Result<Option<Reference>, Error> {
    let text = String::from_utf8_lossy(&read_file(path)?).to_string();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h.trim() == name)
            .ok_or_else(|| Error::Usage(format!("{}: no column {name}", path.display())))
    };
    let (c_sys, c_lvl, c_wb, c_s, c_e, c_ev, c_foot, c_t) = (
        col("system")?,
        col("level")?,
        col("wb_index")?,
        col("wb_start_s")?,
        col("wb_end_s")?,
        col("event")?,
        col("foot")?,
        col("time_s")?,
    );
    struct Ev {
        wb: usize,
        ic: bool,
        foot: Foot,
        frame: f64,
    }
    let mut bouts: Vec<(usize, usize, usize)> = Vec::new();
    let mut events = Vec::new();
    for (k, line) in lines.enumerate() {
        let v: Vec<&str> = line.split(',').collect();
        let at = |c: usize| v.get(c).copied().unwrap_or("").trim();
        if at(c_sys) != system.name() || at(c_lvl) != "MicroWB" {
            continue;
        }
        let num = |c: usize| -> Result<f64, Error> {
            at(c).parse::<f64>().map_err(|_| {
                Error::Usage(format!(
                    "{}: line {}: {:?} is not a number",
                    path.display(),
                    k + 2,
                    at(c)
                ))
            })
        };
        let wb = num(c_wb)? as usize;
        let (s, e) = (num(c_s)?, num(c_e)?);
        let region = (
            (s * rate_hz).round() as usize,
            ((e * rate_hz).round() as usize).min(frames.saturating_sub(1)),
        );
        if !bouts.iter().any(|b| b.0 == wb) {
            bouts.push((wb, region.0, region.1));
        }
        let t = num(c_t)?;
        if !t.is_finite() {
            continue; // the reference missed this event
        }
        let foot = match at(c_foot) {
            "Left" => Foot::Left,
            "Right" => Foot::Right,
            other => {
                return Err(Error::Usage(format!(
                    "{}: line {}: foot {other:?}",
                    path.display(),
                    k + 2
                )))
            }
        };
        events.push(Ev {
            wb,
            ic: at(c_ev) == "IC",
            foot,
            frame: t * rate_hz,
        });
    }
    if bouts.is_empty() {
        return Ok(None);
    }
    let mut r = Reference {
        regions: bouts.iter().map(|b| (b.1, b.2)).collect(),
        left: vec![None; frames],
        right: vec![None; frames],
        ..Reference::default()
    };
    events.sort_by(|a, b| a.frame.total_cmp(&b.frame));
    for e in &events {
        if e.ic {
            r.ics.push((e.frame, e.foot));
        } else {
            r.fcs.push((e.frame, e.foot));
        }
    }
    for &(wb, a, b) in &bouts {
        for foot in [Foot::Left, Foot::Right] {
            let mine: Vec<&Ev> = events
                .iter()
                .filter(|e| e.wb == wb && e.foot == foot)
                .collect();
            let states = if foot == Foot::Left {
                &mut r.left
            } else {
                &mut r.right
            };
            for (f, st) in states.iter_mut().enumerate().take(b + 1).skip(a) {
                let last = mine.iter().rev().find(|e| e.frame <= f as f64);
                *st = last.map(|e| e.ic);
            }
        }
    }
    Ok(Some(r))
}

/// What `fewimu contacts eval` runs.
pub struct EvalOptions {
    /// The dataset layout.
    pub dataset: Dataset,
    /// Its folder.
    pub root: PathBuf,
    /// The detector.
    pub method: Method,
    /// Offline or streaming.
    pub mode: Mode,
    /// Mobilise-D's reference system.
    pub system: System,
    /// The sensor's forward axis, else the dataset's.
    pub forward: Option<[f32; 3]>,
    /// Only these subjects (all when empty).
    pub subjects: Vec<String>,
    /// One JSON object.
    pub json: bool,
}

/// What an evaluation gave: the trials, the pooled run with final contacts assumed
/// (streaming), the rate, and the forward axis used.
struct Evaluated {
    trials: Vec<Trial>,
    assumed: Counts,
    rate_hz: f64,
    forward: [f32; 3],
}

/// `fewimu contacts eval`.
pub fn eval(o: &EvalOptions, out: &mut impl Write) -> Result<(), Error> {
    let e = evaluate(o)?;
    if o.json {
        eval_json(o, &e, out)
    } else {
        eval_table(o, &e, out)
    }
}

/// Runs the detector on every trial of the options' subjects.
#[allow(clippy::disallowed_methods)] // native CLI: the clock exists
fn evaluate(o: &EvalOptions) -> Result<Evaluated, Error> {
    let EvalOptions {
        dataset,
        ref root,
        method,
        mode,
        system,
        forward,
        ref subjects,
        ..
    } = *o;
    // How the sensor is worn: documented conventions of the two datasets.
    let forward = forward.unwrap_or(match dataset {
        // An Xsens MTw flat on the lower back: its z axis leaves the top face, backwards.
        Dataset::Voisard => [0.0, 0.0, -1.0],
        // Mobilise-D: x vertical, y medio-lateral, z antero-posterior (forward).
        Dataset::Mobgap => [0.0, 0.0, 1.0],
    });
    let mut trials = Vec::new();
    let list = match dataset {
        Dataset::Voisard => voisard_trials(root)?,
        Dataset::Mobgap => mobgap_trials(root)?,
    };
    let subject_of = |name: &str| -> String {
        match dataset {
            Dataset::Voisard => name.split('-').next().unwrap_or(name).to_owned(),
            Dataset::Mobgap => name.split('/').next().unwrap_or(name).to_owned(),
        }
    };
    let list: Vec<_> = list
        .into_iter()
        .filter(|(name, _, _)| subjects.is_empty() || subjects.contains(&subject_of(name)))
        .collect();
    if list.is_empty() {
        return Err(Error::Usage(format!(
            "{}: no trial of the subjects {subjects:?}",
            root.display()
        )));
    }
    let mut rate_hz = 0.0;
    // Streaming: the same run with final contacts assumed, for the per-frame columns
    // without them.
    let mut pooled_assumed = Counts::default();
    for (name, imu_path, ref_path) in list {
        let t = read_trunk(&imu_path)?;
        rate_hz = t.rate_hz;
        let frames = t.acc.len() / 3;
        let reference = match dataset {
            Dataset::Voisard => Some(voisard_reference(&ref_path, frames)?),
            Dataset::Mobgap => mobgap_reference(&ref_path, frames, t.rate_hz, system)?,
        };
        let Some(reference) = reference else { continue };
        let started = Instant::now();
        let c = run_method(&imu_path, &t, method, mode, forward)?;
        let seconds = started.elapsed().as_secs_f64();
        if mode == Mode::Stream(FinalContact::Detect) {
            let assumed = run_method(
                &imu_path,
                &t,
                method,
                Mode::Stream(FinalContact::Share(0.2)),
                forward,
            )?;
            pooled_assumed.add(&score(&assumed, &reference));
        }
        trials.push(Trial {
            name,
            samples: frames,
            seconds,
            counts: score(&c, &reference),
        });
    }
    Ok(Evaluated {
        trials,
        assumed: pooled_assumed,
        rate_hz,
        forward,
    })
}

fn method_name(method: Method) -> &'static str {
    match method {
        Method::Gait => "gait",
        Method::Dissertation => "dissertation",
        Method::Peaks => "peaks",
    }
}

/// The pooled metrics, the samples and the seconds of the trials.
fn pooled(trials: &[Trial]) -> (Metrics, usize, f64) {
    let mut pooled = Counts::default();
    for t in trials {
        pooled.add(&t.counts);
    }
    let samples: usize = trials.iter().map(|t| t.samples).sum();
    let seconds: f64 = trials.iter().map(|t| t.seconds).sum();
    (pooled.metrics(), samples, seconds)
}

/// The evaluation as one JSON object.
fn eval_json(o: &EvalOptions, e: &Evaluated, out: &mut impl Write) -> Result<(), Error> {
    let (m, samples, seconds) = pooled(&e.trials);
    let mut doc = serde_json::Map::new();
    doc.insert(
        "dataset".into(),
        json!(match o.dataset {
            Dataset::Voisard => "voisard",
            Dataset::Mobgap => "mobgap",
        }),
    );
    doc.insert("method".into(), json!(method_name(o.method)));
    doc.insert(
        "mode".into(),
        json!(match o.mode {
            Mode::Offline => "offline",
            Mode::Stream(FinalContact::Detect) => "stream",
            Mode::Stream(FinalContact::Share(_)) => "stream, final contacts assumed",
        }),
    );
    doc.insert(
        "latency_s".into(),
        json!(latency_s(o.method, o.mode, e.forward, e.rate_hz)),
    );
    if !o.subjects.is_empty() {
        doc.insert("subjects".into(), json!(o.subjects));
    }
    if o.mode == Mode::Stream(FinalContact::Detect) {
        let a = e.assumed.metrics();
        doc.insert(
            "final_contacts_assumed".into(),
            json!({"left_frames_pct": a.left_frames_pct, "right_frames_pct": a.right_frames_pct, "double_support_share": 0.2}),
        );
    }
    if o.dataset == Dataset::Mobgap {
        doc.insert("reference_system".into(), json!(o.system.name()));
    }
    doc.insert("forward_axis".into(), json!(e.forward));
    doc.extend(metrics_json(&m));
    doc.insert("samples".into(), json!(samples));
    doc.insert(
        "samples_per_s".into(),
        json!(samples as f64 / seconds.max(1e-9)),
    );
    let list: Vec<Value> = e
        .trials
        .iter()
        .map(|t| {
            let mut o = serde_json::Map::new();
            o.insert("trial".into(), json!(t.name));
            o.extend(metrics_json(&t.counts.metrics()));
            Value::Object(o)
        })
        .collect();
    doc.insert("trials".into(), Value::Array(list));
    writeln!(out, "{}", Value::Object(doc))?;
    Ok(())
}

/// The evaluation as a table, a row per trial and the pooled row.
fn eval_table(o: &EvalOptions, e: &Evaluated, out: &mut impl Write) -> Result<(), Error> {
    let (m, samples, seconds) = pooled(&e.trials);
    writeln!(
        out,
        "{:<32} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>7} {:>6} {:>6}",
        "trial", "steps%", "L/R%", "left%", "right%", "F1.5", "F1.1", "err_s", "rel%", "ICs"
    )?;
    let fc = |v: Option<f64>| v.map_or("—".to_owned(), |v| format!("{v:.3}"));
    let row = |name: &str, m: &Metrics, out: &mut dyn Write| -> std::io::Result<()> {
        writeln!(
            out,
            "{:<32} {:>6.1} {:>6.1} {:>6.1} {:>6.1} {:>6.3} {:>6.3} {:>7.3} {:>6.1} {:>3}/{:<3}",
            name,
            m.steps_detected_pct,
            m.lr_classified_pct,
            m.left_frames_pct,
            m.right_frames_pct,
            m.ic_f1_500ms,
            m.ic_f1_100ms,
            m.median_timing_error_s,
            m.reliable_frames_pct,
            m.detected,
            m.reference
        )
    };
    for t in &e.trials {
        row(&t.name, &t.counts.metrics(), out)?;
    }
    row(&format!("pooled ({})", method_name(o.method)), &m, out)?;
    writeln!(
        out,
        "final contacts: F1 {} at ±0.5 s, {} at ±0.1 s; latency {}",
        fc(m.fc_f1_500ms),
        fc(m.fc_f1_100ms),
        latency_s(o.method, o.mode, e.forward, e.rate_hz)
            .map_or("the whole recording".to_owned(), |l| format!("{l:.2} s"))
    )?;
    writeln!(
        out,
        "{} samples in {:.3} s: {:.0} samples/s",
        samples,
        seconds,
        samples as f64 / seconds.max(1e-9)
    )?;
    Ok(())
}
