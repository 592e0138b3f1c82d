//! `fewimu reconstruct`: full-body motion from a few accelerometers and ground contacts
//! (dissertation ch. 3) — evaluate setups × methods × scenarios on motion files, build a
//! knowledge base into a file or the database, and time the per-frame stages on a base
//! scaled up to the dissertation's size.

// A native CLI: the clock exists.
#![allow(clippy::disallowed_methods)]

use crate::error::Error;
use crate::load::{load, LoadOptions, Loaded};
use fewimu_contacts::FootState;
use fewimu_kinematics::Motion;
use fewimu_motiondb::import::names::parse_take;
use fewimu_reconstruction::clip::{estimate_contacts, ANALYSIS_RATE_HZ};
use fewimu_reconstruction::eval::{eval_joints, lower_bound, posed_base, rms_error};
use fewimu_reconstruction::recon::skeleton_of;
use fewimu_reconstruction::synth::SynthParams;
use fewimu_reconstruction::{
    default_k, simulate_input, simulate_input_with, BuildParams, ClipSource, FeatureIndex,
    GraphParams, InputFrames, KnowledgeBase, Method, NoiseModel, ReconstructParams, Reconstructor,
    Setup, StageTimes,
};
use serde_json::{json, Value};
use std::collections::{BTreeMap, HashSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

fn rec(what: impl Into<String>) -> impl FnOnce(fewimu_reconstruction::Error) -> Error {
    let what = what.into();
    move |source| Error::Reconstruction { what, source }
}

/// A motion read from a file, with what its name says.
pub struct Take {
    /// File stem.
    pub name: String,
    /// Actor (HDM05 `bd`, CMU `cmu-02`), if the name says.
    pub actor: Option<String>,
    /// Style (Bandai Namco `elderly`, …), if the name says.
    pub style: Option<String>,
    /// The file.
    pub path: PathBuf,
    /// The motion.
    pub motion: Motion,
    /// Foot-contact labels from the database's annotations, when it has them.
    pub contacts: Option<Vec<[bool; 2]>>,
}

fn walk(p: &Path, out: &mut Vec<PathBuf>) -> Result<(), Error> {
    if p.is_dir() {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(p)
            .map_err(|source| Error::Io {
                path: p.to_owned(),
                source,
            })?
            .flatten()
            .map(|e| e.path())
            .collect();
        entries.sort();
        for e in entries {
            walk(&e, out)?;
        }
    } else {
        let ext = p
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        if ext == "amc" || ext == "bvh" {
            out.push(p.to_owned());
        }
    }
    Ok(())
}

fn fingerprint(m: &Motion) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    m.frames().hash(&mut h);
    for v in m.rotations.iter().step_by(7) {
        v.to_bits().hash(&mut h);
    }
    h.finish()
}

/// Every AMC/BVH motion under `paths` (folders recursively, in name order). A file whose
/// motion equals an earlier one (CMU's CRLF copy of 02_01) is left out and listed.
pub fn load_takes(paths: &[PathBuf]) -> Result<(Vec<Take>, Vec<String>), Error> {
    let mut files = Vec::new();
    for p in paths {
        if !p.exists() {
            return Err(Error::Usage(format!(
                "{}: no such file or folder",
                p.display()
            )));
        }
        walk(p, &mut files)?;
    }
    files.dedup();
    let mut seen = HashSet::new();
    let mut takes = Vec::new();
    let mut duplicates = Vec::new();
    for path in files {
        let Loaded::Motion { motion, .. } = load(&path, &LoadOptions::default())? else {
            continue;
        };
        if !seen.insert(fingerprint(&motion)) {
            duplicates.push(path.display().to_string());
            continue;
        }
        let t = parse_take(&path.display().to_string());
        let style = style_of(&t.motion);
        takes.push(Take {
            name: t.motion,
            actor: t.actor,
            style,
            path,
            motion,
            contacts: None,
        });
    }
    Ok((takes, duplicates))
}

/// The site map of `--sites FILE`, if given.
pub fn site_map(path: Option<&Path>) -> Result<Option<fewimu_reconstruction::SiteMap>, Error> {
    let Some(path) = path else { return Ok(None) };
    let bytes = crate::error::read_file(path)?;
    let text = String::from_utf8_lossy(&bytes);
    fewimu_reconstruction::SiteMap::from_json(&text)
        .map(Some)
        .map_err(rec(path.display().to_string()))
}

/// The style a take's name gives (Bandai Namco `dataset-2_walk_elderly_003` → `elderly`).
fn style_of(name: &str) -> Option<String> {
    fewimu_motiondb::datasets::bandai::parse_name(name).map(|n| n.style)
}

/// A knowledge base from `sources`: a `.fwkb` file, or motion files and folders.
fn base_from(
    sources: &[String],
    params: &BuildParams,
) -> Result<(KnowledgeBase, f64, Vec<String>), Error> {
    if let [one] = sources {
        if one.ends_with(".fwkb") {
            let bytes = crate::error::read_file(Path::new(one))?;
            let kb = KnowledgeBase::from_bytes(&bytes).map_err(rec(one.clone()))?;
            return Ok((kb, 0.0, Vec::new()));
        }
    }
    if let Some(q) = sources.iter().find(|s| {
        let l = s.trim_start().to_ascii_lowercase();
        l.starts_with("select") || l.starts_with("with")
    }) {
        return Err(Error::Usage(format!(
            "--kb '{q}': a query needs --db (the database to run it on)"
        )));
    }
    let paths: Vec<PathBuf> = sources.iter().map(PathBuf::from).collect();
    let (takes, duplicates) = load_takes(&paths)?;
    let t0 = Instant::now();
    let kb = build_base(&takes, params)?;
    Ok((kb, t0.elapsed().as_secs_f64() * 1e3, duplicates))
}

fn build_base(takes: &[Take], params: &BuildParams) -> Result<KnowledgeBase, Error> {
    let sources: Vec<ClipSource<'_>> = takes
        .iter()
        .map(|t| ClipSource {
            name: t.name.clone(),
            actor: t.actor.clone(),
            motion: &t.motion,
            contacts: t.contacts.clone(),
        })
        .collect();
    KnowledgeBase::build(&sources, params, &mut |_, _| {}).map_err(rec("knowledge base"))
}

/// A knowledge base from the motions an SQL query selects in a database.
pub(crate) fn base_from_db(
    db: &str,
    query: &str,
    params: &BuildParams,
) -> Result<(KnowledgeBase, f64, Vec<String>), Error> {
    let (mut engine, _) = crate::db::open(db)?;
    let q = fewimu_motiondb::skeletal_takes_of_query(engine.as_mut(), query)
        .map_err(|e| Error::Db(db.to_owned(), e))?;
    let (takes, skipped) = (q.takes, q.skipped_motion_ids);
    if takes.is_empty() {
        return Err(Error::Usage(format!(
            "--kb '{query}': selects no motion with a skeletal take (AMC or BVH) in {db}"
        )));
    }
    let mut loaded = Vec::new();
    for t in &takes {
        let s = fewimu_motiondb::skeletal_take(engine.as_mut(), t.file_table, t.file_id)
            .map_err(|e| Error::Db(db.to_owned(), e))?;
        let contacts =
            fewimu_motiondb::foot_contact_labels(engine.as_mut(), t.motion_id, s.motion.frames())
                .map_err(|e| Error::Db(db.to_owned(), e))?;
        loaded.push(Take {
            name: t.name.clone(),
            actor: t.actor.clone(),
            style: style_of(&t.name),
            path: PathBuf::from(&s.path),
            motion: s.motion,
            contacts,
        });
    }
    let t0 = Instant::now();
    let kb = build_base(&loaded, params)?;
    let notes = skipped
        .iter()
        .map(|id| format!("motion {id}: no skeletal take"))
        .collect();
    Ok((kb, t0.elapsed().as_secs_f64() * 1e3, notes))
}

/// Where the reconstruction's contacts come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, clap::ValueEnum)]
pub enum ContactSource {
    /// The test motion's labels (foot kinematics), all reliable.
    Annotated,
    /// The contacts crate's detector on the virtual lower-trunk sensor.
    Estimated,
}

impl ContactSource {
    fn name(self) -> &'static str {
        match self {
            ContactSource::Annotated => "annotated",
            ContactSource::Estimated => "estimated",
        }
    }
}

/// Which part of the base a test motion is reconstructed from (§3.5.2.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, clap::ValueEnum)]
pub enum Scenario {
    /// DB1: every actor (the test motion left out).
    Db1,
    /// DB2: the test actor's other motions only.
    Db2,
    /// DB3: every other actor (leave one actor out).
    Db3,
    /// Leave one style out: only clips of another style than the test motion's (Bandai
    /// Namco's `normal`, `elderly`, … — an unseen way of moving); clips without a style
    /// stay.
    Style,
}

impl Scenario {
    fn name(self) -> &'static str {
        match self {
            Scenario::Db1 => "DB1",
            Scenario::Db2 => "DB2",
            Scenario::Db3 => "DB3",
            Scenario::Style => "style",
        }
    }

    fn keeps(self, clip_name: &str, clip_actor: Option<&str>, test: &Take) -> bool {
        if clip_name == test.name {
            return false;
        }
        match self {
            Scenario::Db1 => true,
            Scenario::Db2 => clip_actor.is_some() && clip_actor == test.actor.as_deref(),
            Scenario::Db3 => clip_actor != test.actor.as_deref(),
            Scenario::Style => {
                let style = style_of(clip_name);
                style.is_none() || style != test.style
            }
        }
    }
}

impl EvalArgs {
    fn build_params(&self) -> BuildParams {
        BuildParams {
            rate_hz: ANALYSIS_RATE_HZ,
            mirror: self.mirror,
            sites: self.sites.clone(),
        }
    }
}

/// What `reconstruct eval` runs.
pub struct EvalArgs {
    /// Base sources.
    pub kb: Vec<String>,
    /// Database for a query in `kb`.
    pub db: Option<String>,
    /// Test motion files and folders.
    pub test: Vec<PathBuf>,
    /// Setups.
    pub setups: Vec<String>,
    /// Methods.
    pub methods: Vec<Method>,
    /// Contact sources for GCCMR.
    pub contacts: Vec<ContactSource>,
    /// Scenarios.
    pub scenarios: Vec<Scenario>,
    /// Mirror the base.
    pub mirror: bool,
    /// Sites the rules do not find (`--sites FILE`).
    pub sites: Option<fewimu_reconstruction::SiteMap>,
    /// K (default scales with the base).
    pub k: Option<usize>,
    /// Windows M to run.
    pub windows: Vec<usize>,
    /// Candidate counts I to run.
    pub candidates: Vec<usize>,
    /// Largest index step of a path.
    pub max_step: usize,
    /// Most Gauss–Newton steps.
    pub iterations: usize,
    /// Candidate weight kernel (see `SynthParams::kernel`).
    pub kernel: f64,
    /// Energy weights.
    pub weights: fewimu_reconstruction::SynthesisWeights,
    /// Contacts count as unreliable where the trunk sensor is tilted more than this.
    pub max_tilt_deg: Option<f64>,
    /// Frames either side of a labelled contact change treated as unreliable.
    pub contact_margin: usize,
    /// Shares of the control term: the previous frame's exact stencil, this frame's tilt.
    pub control_split: [f64; 2],
    /// Add the Xsens noise model to the simulated input.
    pub noise: bool,
    /// Seed of the noise.
    pub seed: u64,
    /// Worker threads over the test motions.
    pub threads: usize,
    /// Also compute each scenario's retrieval lower bound (the closest base pose per
    /// frame, by brute force).
    pub lower_bound: bool,
    /// Print JSON.
    pub json: bool,
}

#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
struct RunKey {
    scenario: Scenario,
    setup: String,
    method: &'static str,
    contacts: &'static str,
    window: usize,
    candidates: usize,
}

#[derive(Default)]
struct RunAcc {
    sum_sq: f64,
    samples: usize,
    frames: usize,
    times: StageTimes,
    kd_ms: f64,
    kd_builds: usize,
    k: usize,
    base_frames: usize,
    fallbacks: usize,
    wall_s: f64,
    motions: Vec<Value>,
    notes: Vec<String>,
    /// The retrieval lower bound's squared-error sum and samples (cm²), when computed.
    bound: Option<(f64, usize)>,
}

struct TestCase {
    take: usize,
    inputs: BTreeMap<String, InputFrames>,
    estimated: Option<(Vec<[FootState; 2]>, Option<String>)>,
}

fn add_times(a: &mut StageTimes, b: StageTimes) {
    a.frames += b.frames;
    a.nn_ms += b.nn_ms;
    a.graph_ms += b.graph_ms;
    a.synth_ms += b.synth_ms;
}

/// One motion × one scenario: every setup × method × contacts × M × I on its sub-base.
fn run_case(
    args: &EvalArgs,
    kb: &KnowledgeBase,
    test: &Take,
    case: &TestCase,
    scenario: Scenario,
    setups: &[Setup],
) -> Result<Vec<(RunKey, RunAcc)>, Error> {
    let sub = Arc::new(kb.subset(|c| scenario.keeps(&c.name, c.actor.as_deref(), test)));
    let mut out = Vec::new();
    if sub.frames() == 0 {
        return Ok(out);
    }
    let skeleton = skeleton_of(&case_motion(case)).map_err(rec(&test.name))?;
    let bound = args.lower_bound.then(|| {
        let joints = eval_joints(&skeleton);
        let posed = posed_base(&sub, &skeleton, &joints);
        let truth = &case
            .inputs
            .values()
            .next()
            .unwrap_or_else(|| unreachable!())
            .truth;
        let e = lower_bound(&skeleton, &posed, truth);
        (e.sum_sq_cm2, e.samples)
    });
    for setup in setups {
        let t0 = Instant::now();
        let index = Arc::new(FeatureIndex::build(&sub, setup).map_err(rec(&test.name))?);
        let kd_ms = t0.elapsed().as_secs_f64() * 1e3;
        let input = &case.inputs[&setup.key()];
        let frames = input.frames();
        let mut variants: Vec<(Method, Option<ContactSource>)> = Vec::new();
        for &m in &args.methods {
            match m {
                Method::Olng => variants.push((m, None)),
                Method::Gccmr => variants.extend(args.contacts.iter().map(|&c| (m, Some(c)))),
            }
        }
        for &(method, csrc) in &variants {
            let contacts: Vec<[FootState; 2]> = match csrc {
                Some(ContactSource::Estimated) => case
                    .estimated
                    .as_ref()
                    .map(|(c, _)| c.clone())
                    .unwrap_or_else(|| vec![[FootState::Unreliable; 2]; frames]),
                _ => input.contacts_for_gccmr(args.contact_margin, args.max_tilt_deg),
            };
            for &window in &args.windows {
                for &cands in &args.candidates {
                    let params = ReconstructParams {
                        setup: setup.clone(),
                        method,
                        k: args.k,
                        graph: GraphParams {
                            window,
                            max_step: args.max_step,
                            ..GraphParams::default()
                        },
                        candidates: cands,
                        synth: SynthParams {
                            iterations: args.iterations,
                            kernel: args.kernel,
                            weights: args.weights,
                            linear_share: args.control_split[0],
                            tilt_share: args.control_split[1],
                            ..SynthParams::default()
                        },
                    };
                    let mut r = Reconstructor::new(sub.clone(), index.clone(), &skeleton, params)
                        .map_err(rec(&test.name))?;
                    let origin = Instant::now();
                    let mut clock = || origin.elapsed().as_secs_f64() * 1e3;
                    let mut outputs = Vec::with_capacity(frames);
                    for (f, c) in contacts.iter().enumerate().take(frames) {
                        outputs.push(
                            r.push_timed(input.frame(f), *c, &mut clock)
                                .map_err(rec(&test.name))?,
                        );
                    }
                    let wall_s = origin.elapsed().as_secs_f64();
                    let err = rms_error(&skeleton, &input.truth, &outputs);
                    let key = RunKey {
                        scenario,
                        setup: setup.label(),
                        method: method.name(),
                        contacts: csrc.map_or("none", ContactSource::name),
                        window,
                        candidates: cands,
                    };
                    let mut acc = RunAcc {
                        sum_sq: err.sum_sq_cm2,
                        samples: err.samples,
                        frames,
                        times: r.times(),
                        kd_ms,
                        kd_builds: 1,
                        k: r.k(),
                        base_frames: sub.frames(),
                        fallbacks: r.fallbacks(),
                        wall_s,
                        bound,
                        ..RunAcc::default()
                    };
                    let bad = err.per_frame_cm.iter().filter(|e| !e.is_finite()).count();
                    if bad > 0 || err.samples == 0 {
                        acc.notes.push(format!(
                            "{}: {bad} of {frames} frames gave no finite pose error (the \
                             reconstruction or the truth is not finite there)",
                            test.name
                        ));
                    }
                    if let (Some(ContactSource::Estimated), Some((_, Some(why)))) =
                        (csrc, &case.estimated)
                    {
                        acc.notes.push(format!(
                            "{}: contacts not estimated ({why}); every frame unreliable",
                            test.name
                        ));
                    }
                    acc.motions.push(json!({
                        "name": test.name,
                        "actor": test.actor,
                        "rms_cm": round(err.rms_cm(), 3),
                        "frames": frames,
                        "fallback_frames": r.fallbacks(),
                    }));
                    out.push((key, acc));
                }
            }
        }
    }
    Ok(out)
}

fn case_motion(case: &TestCase) -> Motion {
    case.inputs
        .values()
        .next()
        .map(|i| i.truth.motion.clone())
        .unwrap_or_else(|| unreachable!("a case has an input per setup"))
}

fn round(v: f64, digits: i32) -> f64 {
    let p = 10f64.powi(digits);
    (v * p).round() / p
}

/// `fewimu reconstruct eval`.
pub fn eval(args: &EvalArgs, out: &mut dyn Write) -> Result<(), Error> {
    let started = Instant::now();
    let setups = args
        .setups
        .iter()
        .map(|s| Setup::parse(s).map_err(rec(format!("--setup {s}"))))
        .collect::<Result<Vec<_>, _>>()?;
    if args.methods.is_empty()
        || args.scenarios.is_empty()
        || args.windows.is_empty()
        || args.candidates.is_empty()
    {
        return Err(Error::Usage(
            "--method, --scenario, --window and --candidates need at least one value".into(),
        ));
    }
    let (kb, build_ms, notes) = match &args.db {
        Some(db) => {
            let query = args.kb.join(" ");
            base_from_db(db, &query, &args.build_params())?
        }
        None => base_from(&args.kb, &args.build_params())?,
    };
    let (tests, dup_tests) = load_takes(&args.test)?;
    if tests.is_empty() {
        return Err(Error::Usage("--test: no AMC or BVH motion found".into()));
    }
    // Prepare every test motion's inputs once.
    let noise = args.noise.then(|| NoiseModel::xsens(args.seed));
    let mut cases = Vec::new();
    for (i, t) in tests.iter().enumerate() {
        skeleton_of(&t.motion)
            .and_then(|s| kb.check_skeleton(&t.name, &s))
            .map_err(rec(t.path.display().to_string()))?;
        let mut inputs = BTreeMap::new();
        for s in &setups {
            let input =
                simulate_input_with(&t.name, &t.motion, s, kb.rate_hz(), None, noise, kb.sites())
                    .map_err(rec(t.path.display().to_string()))?;
            inputs.insert(s.key(), input);
        }
        let frames = inputs.values().next().map_or(0, InputFrames::frames);
        let estimated = if args.contacts.contains(&ContactSource::Estimated) {
            Some(estimate_contacts(&t.name, &t.motion, frames, kb.sites()).map_err(rec(&t.name))?)
        } else {
            None
        };
        cases.push(TestCase {
            take: i,
            inputs,
            estimated,
        });
    }
    let jobs: Vec<(usize, Scenario)> = args
        .scenarios
        .iter()
        .flat_map(|&s| (0..cases.len()).map(move |c| (c, s)))
        .collect();
    let threads = args.threads.clamp(1, 64).min(jobs.len().max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<Result<Vec<(RunKey, RunAcc)>, Error>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let j = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(&(c, s)) = jobs.get(j) else { break };
                        let case = &cases[c];
                        mine.push(run_case(args, &kb, &tests[case.take], case, s, &setups));
                    }
                    mine
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| {
                h.join()
                    .unwrap_or_else(|_| vec![Err(Error::Usage("a worker thread panicked".into()))])
            })
            .collect()
    });
    let runs = merge_runs(results)?;
    let rows: Vec<Value> = runs.iter().map(|(k, a)| run_row(k, a)).collect();
    let summary = json!({
        "base": {
            "frames": kb.frames(),
            "clips": kb.clips().len(),
            "mirrored": kb.mirrored(),
            "rate_hz": kb.rate_hz(),
            "build_ms": round(build_ms, 1),
            "default_k": default_k(kb.frames()),
            "notes": notes,
        },
        "tests": tests.iter().zip(&cases).map(|(t, c)| json!({
            "name": t.name,
            "actor": t.actor,
            "frames": c.inputs.values().next().map_or(0, InputFrames::frames),
        })).collect::<Vec<_>>(),
        "duplicates_left_out": dup_tests,
        "error": "RMS over frames and the 26 ASF joints but root, fingers and thumbs, cm; both poses on the test motion's skeleton, root at the origin, each pose's own heading removed",
        "noise": noise.map(|n| json!({"density_mps2_per_sqrt_hz": n.density_mps2_per_sqrt_hz, "bias_sigma_mps2": n.bias_sigma_mps2, "seed": n.seed})),
        "threads": threads,
        "seconds": round(started.elapsed().as_secs_f64(), 2),
        "runs": rows,
    });
    if args.json {
        crate::error::print_json(out, &summary)?;
        return Ok(());
    }
    writeln!(
        out,
        "base: {} frames in {} clips at {} Hz{} (built in {:.0} ms); {} test motions",
        kb.frames(),
        kb.clips().len(),
        kb.rate_hz(),
        if kb.mirrored() { ", mirrored" } else { "" },
        build_ms,
        tests.len()
    )?;
    print_runs(out, &rows)
}

/// The runs of every worker, summed per key.
fn merge_runs(
    results: Vec<Result<Vec<(RunKey, RunAcc)>, Error>>,
) -> Result<BTreeMap<RunKey, RunAcc>, Error> {
    let mut runs: BTreeMap<RunKey, RunAcc> = BTreeMap::new();
    for r in results {
        for (key, acc) in r? {
            let e = runs.entry(key).or_default();
            e.sum_sq += acc.sum_sq;
            e.samples += acc.samples;
            e.frames += acc.frames;
            add_times(&mut e.times, acc.times);
            e.kd_ms += acc.kd_ms;
            e.kd_builds += acc.kd_builds;
            e.k = e.k.max(acc.k);
            e.base_frames = e.base_frames.max(acc.base_frames);
            e.fallbacks += acc.fallbacks;
            e.wall_s += acc.wall_s;
            e.motions.extend(acc.motions);
            e.notes.extend(acc.notes);
            if let Some((s, n)) = acc.bound {
                let (es, en) = e.bound.get_or_insert((0.0, 0));
                *es += s;
                *en += n;
            }
        }
    }
    Ok(runs)
}

/// One run's JSON row.
fn run_row(k: &RunKey, a: &RunAcc) -> Value {
    let f = a.times.frames.max(1) as f64;
    let total = a.times.total_ms() / f;
    let mut motions = a.motions.clone();
    motions.sort_by(|x, y| x["name"].as_str().cmp(&y["name"].as_str()));
    json!({
        "setup": k.setup,
        "method": k.method,
        "contacts": k.contacts,
        "scenario": k.scenario.name(),
        "window": k.window,
        "candidates": k.candidates,
        "k": a.k,
        "base_frames": a.base_frames,
        "rms_cm": round((a.sum_sq / a.samples.max(1) as f64).sqrt(), 3),
        "lower_bound_cm": a.bound.map(|(s, n)| round((s / n.max(1) as f64).sqrt(), 3)),
        "motions_mean_rms_cm": round(motions.iter().filter_map(|m| m["rms_cm"].as_f64()).sum::<f64>() / motions.len().max(1) as f64, 3),
        "frames": a.frames,
        "fps": round(1e3 / total.max(1e-9), 1),
        "ms_per_frame": {
            "nn": round(a.times.nn_ms / f, 4),
            "graph": round(a.times.graph_ms / f, 4),
            "synthesis": round(a.times.synth_ms / f, 4),
            "total": round(total, 4),
        },
        "kd_build_ms": round(a.kd_ms / a.kd_builds.max(1) as f64, 3),
        "fallback_frames": a.fallbacks,
        "motions": motions,
        "notes": a.notes,
    })
}

/// The runs as a text table.
fn print_runs(out: &mut dyn Write, rows: &[Value]) -> Result<(), Error> {
    writeln!(
        out,
        "{:<8} {:<14} {:<6} {:<10} {:>3} {:>4} {:>5} {:>8} {:>7} {:>7} {:>8} {:>8} {:>8} {:>8}",
        "scenario",
        "setup",
        "method",
        "contacts",
        "M",
        "I",
        "K",
        "rms_cm",
        "frames",
        "fps",
        "nn_ms",
        "graph_ms",
        "synth_ms",
        "kd_ms"
    )?;
    for r in rows {
        writeln!(
            out,
            "{:<8} {:<14} {:<6} {:<10} {:>3} {:>4} {:>5} {:>8.2} {:>7} {:>7.1} {:>8.3} {:>8.3} {:>8.3} {:>8.2}",
            r["scenario"].as_str().unwrap_or(""),
            r["setup"].as_str().unwrap_or(""),
            r["method"].as_str().unwrap_or(""),
            r["contacts"].as_str().unwrap_or(""),
            r["window"],
            r["candidates"],
            r["k"],
            r["rms_cm"].as_f64().unwrap_or(f64::NAN),
            r["frames"],
            r["fps"].as_f64().unwrap_or(f64::NAN),
            r["ms_per_frame"]["nn"].as_f64().unwrap_or(f64::NAN),
            r["ms_per_frame"]["graph"].as_f64().unwrap_or(f64::NAN),
            r["ms_per_frame"]["synthesis"].as_f64().unwrap_or(f64::NAN),
            r["kd_build_ms"].as_f64().unwrap_or(f64::NAN),
        )?;
    }
    Ok(())
}

/// `fewimu reconstruct build`: a base into a `.fwkb` file or the database.
pub fn build(
    kb_sources: &[String],
    db: Option<&str>,
    name: Option<&str>,
    out_file: Option<&Path>,
    params: &BuildParams,
    json_out: bool,
    out: &mut dyn Write,
) -> Result<(), Error> {
    let query = kb_sources.join(" ");
    let (kb, build_ms, notes) = match db {
        Some(d) if name.is_some() || out_file.is_none() => {
            let l = query.trim_start().to_ascii_lowercase();
            if l.starts_with("select") || l.starts_with("with") {
                base_from_db(d, &query, params)?
            } else {
                base_from(kb_sources, params)?
            }
        }
        _ => base_from(kb_sources, params)?,
    };
    let bytes = kb.to_bytes();
    if let Some(path) = out_file {
        std::fs::write(path, &bytes).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
    }
    let mut stored = Value::Null;
    if let (Some(d), Some(n)) = (db, name) {
        let (mut engine, _) = crate::db::open(d)?;
        let l = query.trim_start().to_ascii_lowercase();
        let is_query = l.starts_with("select") || l.starts_with("with");
        let takes = if is_query {
            fewimu_motiondb::skeletal_takes_of_query(engine.as_mut(), &query)
                .map_err(|e| Error::Db(d.to_owned(), e))?
                .takes
                .iter()
                .map(|t| t.kb_take())
                .collect()
        } else {
            Vec::new()
        };
        let record = fewimu_motiondb::KnowledgeBaseRecord {
            name: n.to_owned(),
            query: is_query.then(|| query.clone()),
            params_json: json!({"rate_hz": kb.rate_hz(), "mirror": params.mirror, "sites": kb.sites().map(fewimu_reconstruction::SiteMap::to_json), "sources": kb_sources})
                .to_string(),
            rate_hz: kb.rate_hz(),
            frame_count: kb.frames() as i64,
            clip_count: kb.clips().len() as i64,
            mirrored: kb.mirrored(),
            format_version: i64::from(fewimu_reconstruction::kb::FORMAT_VERSION),
            created: crate::db::now_iso8601(),
            build_ms: Some(build_ms),
            takes,
            bytes: bytes.clone(),
        };
        let id = fewimu_motiondb::put_knowledge_base(engine.as_mut(), &record)
            .map_err(|e| Error::Db(d.to_owned(), e))?;
        stored = json!({"db": d, "name": n, "id": id});
    }
    let summary = json!({
        "frames": kb.frames(),
        "clips": kb.clips().len(),
        "mirrored": kb.mirrored(),
        "rate_hz": kb.rate_hz(),
        "bytes": bytes.len(),
        "build_ms": round(build_ms, 1),
        "file": out_file.map(|p| p.display().to_string()),
        "stored": stored,
        "notes": notes,
    });
    if json_out {
        return crate::error::print_json(out, &summary);
    }
    writeln!(
        out,
        "knowledge base: {} frames at {} Hz from {} clips{}, {} bytes, built in {:.0} ms{}",
        kb.frames(),
        kb.rate_hz(),
        kb.clips().len(),
        if kb.mirrored() {
            " (mirrored included)"
        } else {
            ""
        },
        bytes.len(),
        build_ms,
        match (out_file, summary["stored"]["name"].as_str()) {
            (Some(p), _) => format!("; written to {}", p.display()),
            (None, Some(n)) => format!("; stored as “{n}”"),
            _ => String::new(),
        }
    )?;
    for n in summary["notes"].as_array().into_iter().flatten() {
        writeln!(
            out,
            "note: {}",
            n.as_str().map_or_else(|| n.to_string(), str::to_owned)
        )?;
    }
    Ok(())
}

/// `fewimu reconstruct bench`: per-frame stage times with the base tiled up to `frames`
/// (timing only: copies of the real clips with jittered features), beside the real base.
pub fn bench(
    kb_sources: &[String],
    test: &[PathBuf],
    frames: usize,
    seconds: f64,
    json_out: bool,
    out: &mut dyn Write,
) -> Result<(), Error> {
    let (kb, _, _) = base_from(
        kb_sources,
        &BuildParams {
            mirror: true,
            ..BuildParams::default()
        },
    )?;
    let (tests, _) = load_takes(test)?;
    let Some(t) = tests.first() else {
        return Err(Error::Usage("--test: no AMC or BVH motion found".into()));
    };
    let setup = Setup::standard();
    let input = simulate_input(&t.name, &t.motion, &setup, kb.rate_hz(), None, None)
        .map_err(rec(&t.name))?;
    let skeleton = skeleton_of(&input.truth.motion).map_err(rec(&t.name))?;
    let copies = frames.div_ceil(kb.frames().max(1)).max(1);
    let mut rows = Vec::new();
    for (label, base) in [("real", kb.clone()), ("tiled", kb.tiled(copies, 0.05, 1))] {
        let base = Arc::new(base);
        let t0 = Instant::now();
        let index = Arc::new(FeatureIndex::build(&base, &setup).map_err(rec("bench"))?);
        let kd_ms = t0.elapsed().as_secs_f64() * 1e3;
        let mut r =
            Reconstructor::new(base.clone(), index, &skeleton, ReconstructParams::default())
                .map_err(rec("bench"))?;
        let origin = Instant::now();
        let mut clock = || origin.elapsed().as_secs_f64() * 1e3;
        let mut f = 0;
        while origin.elapsed().as_secs_f64() < seconds || f < 25 {
            let i = f % input.frames();
            r.push_timed(input.frame(i), input.contacts_annotated[i], &mut clock)
                .map_err(rec("bench"))?;
            f += 1;
        }
        let s = r.times();
        let n = s.frames as f64;
        rows.push(json!({
            "base": label,
            "base_frames": base.frames(),
            "k": r.k(),
            "kd_build_ms": round(kd_ms, 1),
            "frames": s.frames,
            "ms_per_frame": {"nn": round(s.nn_ms / n, 4), "graph": round(s.graph_ms / n, 4), "synthesis": round(s.synth_ms / n, 4), "total": round(s.total_ms() / n, 4)},
            "fps": round(n * 1e3 / s.total_ms().max(1e-9), 1),
        }));
    }
    if json_out {
        writeln!(
            out,
            "{}",
            serde_json::to_string_pretty(
                &json!({"setup": setup.label(), "method": "gccmr", "runs": rows})
            )
            .unwrap_or_default()
        )?;
    } else {
        for r in &rows {
            writeln!(out, "{r}")?;
        }
    }
    Ok(())
}
