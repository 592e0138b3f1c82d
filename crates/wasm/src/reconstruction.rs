//! Full-body reconstruction from a few accelerometers and foot contacts at the boundary
//! (`fewimu-reconstruction`, dissertation ch. 3): knowledge bases built clip by clip,
//! stored in the database and read back; simulated sensor inputs of a test motion; the
//! streaming reconstructor (kd-tree, OLNG / GCCMR, synthesis) with per-stage times; the
//! error against the ground truth; and outputs turned back into a `Motion` for the
//! player.
//!
//! Layouts: accelerations cross as `Float32Array`s of `frames × (3 · sites)` m/s² in the
//! setup's site order; contacts as `Uint8Array`s of `frames × 2` (left, right)
//! `FootState` values (0 unreliable, 1 contact, 2 no contact); one output frame as
//! `joints × 4` local rotations (`x, y, z, w`, the root's with the heading), then the root
//! position (3, metres), then the heading (radians) — `joints × 4 + 4` values, a batch
//! `frames` such rows. Every error is a JS `Error` whose message starts with the export's
//! name.

use crate::db::{SqlJsDatabase, SqlJsEngine};
use crate::js::{from_js, object, to_js};
use crate::js_error;
use crate::motion::JsMotion;
use fewimu_contacts::FootState;
use fewimu_kinematics::{quaternion_xyzw, Motion, Skeleton};
use fewimu_motiondb::{Engine, KnowledgeBaseRecord, KnowledgeBaseTake};
use fewimu_reconstruction::clip::{estimate_contacts as crate_estimate_contacts, yaw};
use fewimu_reconstruction::recon::skeleton_of;
use fewimu_reconstruction::SiteMap;
use fewimu_reconstruction::{
    default_k, eval, simulate_input_with, BuildParams, ClipSource, FeatureIndex, InputFrames,
    KnowledgeBase, Method, NoiseModel, Output, ReconstructParams, Reconstructor, Setup,
};
use js_sys::{Array, Float32Array, Uint8Array};
use nalgebra::Vector3;
use serde_json::{json, Value};
use std::sync::Arc;
use wasm_bindgen::prelude::*;

#[wasm_bindgen(typescript_custom_section)]
const TS: &str = r#"
/** A reconstruction's RMS joint position error against the ground truth (root-aligned). */
export interface ReconstructionError { perFrameCm: Float32Array; rmsCm: number; frames: number }
/** Where the five sensors sit on a skeleton the rules do not know: keyed by site ("1"–"5", "left ankle", "right ankle", "left wrist", "right wrist", "lower trunk"), a joint name or {joint, towards (a child), share (0–1 of the way)}. */
export type SiteMap = Record<string, string | { joint: string; towards?: string | null; share?: number }>;
/** Foot contacts of a motion's virtual trunk sensor, `frames × 2` states; `reason` when the detector refused it. */
export interface EstimatedContacts { contacts: Uint8Array; reason: string | null }
/** A skeletal take a query selected. */
export interface SkeletalTake { motionId: number; fileTable: string; fileId: number; name: string; actor: string | null; frames: number; rateHz: number }
/** The skeletal takes of a query's motions; skipped: motions with no skeletal take. */
export interface SkeletalTakes { takes: SkeletalTake[]; motionIds: number[]; skippedMotionIds: number[] }
/** A clip of a knowledge base: its frames are `start .. start + frames` of the base. */
export interface KnowledgeBaseClip { name: string; actor: string | null; mirrored: boolean; start: number; frames: number }
/** The reconstructor's options (defaults K = `kb.defaultK`, M = 13, I = 64, time warping up to 3 frames, 8 iterations). */
export interface ReconstructionOptions { k?: number | null; window?: number | null; candidates?: number | null; maxStep?: number | null; minStep?: number | null; iterations?: number | null }
/** Stage times summed over the frames pushed, with the parameters they ran with. */
export interface StageTimes { frames: number; nnMs: number; graphMs: number; synthMs: number; totalMs: number; kdBuildMs: number; k: number; window: number; candidates: number; baseFrames: number }
"#;

/// Milliseconds from the global `performance.now()` (a window, a worker or Node); 0 when
/// there is none. Never `std::time::Instant`, which panics on wasm32.
fn now_ms() -> f64 {
    thread_local! {
        static NOW: Option<(JsValue, js_sys::Function)> = {
            let perf = js_sys::Reflect::get(&js_sys::global(), &JsValue::from_str("performance")).ok();
            perf.and_then(|p| {
                let f = js_sys::Reflect::get(&p, &JsValue::from_str("now")).ok()?;
                f.dyn_into::<js_sys::Function>().ok().map(|f| (p, f))
            })
        };
    }
    NOW.with(|n| {
        n.as_ref()
            .and_then(|(p, f)| f.call0(p).ok())
            .and_then(|v| v.as_f64())
            .unwrap_or(0.0)
    })
}

fn setup_of(function: &str, text: &str) -> Result<Setup, JsError> {
    Setup::parse(text).map_err(|e| js_error(function, e))
}

fn method_of(function: &str, text: &str) -> Result<Method, JsError> {
    Method::parse(text).ok_or_else(|| {
        js_error(
            function,
            format!("method must be 'olng' or 'gccmr', got '{text}'"),
        )
    })
}

fn foot_state(function: &str, frame: usize, v: u8) -> Result<FootState, JsError> {
    match v {
        0 => Ok(FootState::Unreliable),
        1 => Ok(FootState::Contact),
        2 => Ok(FootState::NoContact),
        other => Err(js_error(
            function,
            format!("contacts of frame {frame}: {other} is not a foot state (0 unreliable, 1 contact, 2 no contact)"),
        )),
    }
}

fn states_u8(v: &[[FootState; 2]]) -> Vec<u8> {
    v.iter().flat_map(|p| [p[0] as u8, p[1] as u8]).collect()
}

/// A site map from JS: an object, its JSON text, or nothing (`undefined`, `null`, `""`).
fn site_map(function: &str, v: JsValue) -> Result<Option<SiteMap>, JsError> {
    if v.is_undefined() || v.is_null() {
        return Ok(None);
    }
    let value: Value = match v.as_string() {
        Some(t) if t.trim().is_empty() => return Ok(None),
        Some(t) => serde_json::from_str(&t)
            .map_err(|e| js_error(function, format!("site map: not JSON: {e}")))?,
        None => from_js(function, "sites", v)?,
    };
    SiteMap::from_value(&value)
        .map(Some)
        .map_err(|e| js_error(function, e))
}

/// A clip held by the builder: name, actor, motion, contact labels.
type BuilderClip = (String, Option<String>, Motion, Option<Vec<[bool; 2]>>);

/// A builder of a knowledge base, one clip at a time (so a worker can report progress
/// between clips); `finish` computes every clip's frames.
#[wasm_bindgen(js_name = KnowledgeBaseBuilder)]
pub struct JsKnowledgeBaseBuilder {
    mirror: bool,
    sites: Option<SiteMap>,
    clips: Vec<BuilderClip>,
}

#[wasm_bindgen(js_class = KnowledgeBaseBuilder)]
impl JsKnowledgeBaseBuilder {
    /// `mirror`: add every clip mirrored left↔right too (the dissertation's `…M` bases).
    /// `sites` (optional): where the five sensors sit on a skeleton whose joint names the
    /// rules do not know — a site map, as `fewimu reconstruct build --sites` reads it (an
    /// object, or its JSON text): keyed by site (`"1"`–`"5"` or `"left ankle"` …), each a
    /// joint name or `{joint, towards, share}`. It is kept in the base (`sites`), for its
    /// test motions too.
    #[wasm_bindgen(constructor)]
    pub fn new(
        mirror: Option<bool>,
        #[wasm_bindgen(unchecked_param_type = "SiteMap | string")] sites: JsValue,
    ) -> Result<JsKnowledgeBaseBuilder, JsError> {
        let sites = site_map("KnowledgeBaseBuilder", sites)?;
        Ok(JsKnowledgeBaseBuilder {
            mirror: mirror.unwrap_or(false),
            sites,
            clips: Vec::new(),
        })
    }

    /// Adds a clip (the motion is copied). Every clip must have the first one's joint
    /// names and tree; one that does not is refused here, naming the first difference.
    ///
    /// `contacts` (optional): foot-contact labels, `frames × 2` (left, right) at the
    /// motion's rate, 1 on the ground and 0 not (`footContactLabels` reads them from the
    /// database's annotations); without them the contacts come from the kinematics.
    pub fn add(
        &mut self,
        motion: &JsMotion,
        name: &str,
        actor: Option<String>,
        contacts: Option<Vec<u8>>,
    ) -> Result<(), JsError> {
        const F: &str = "KnowledgeBaseBuilder.add";
        if motion.0.frames() < 4 {
            return Err(js_error(
                F,
                format!(
                    "{name}: {} frames; a clip needs at least 4",
                    motion.0.frames()
                ),
            ));
        }
        let labels = match contacts {
            None => None,
            Some(c) if c.len() == 2 * motion.0.frames() => {
                Some(c.chunks_exact(2).map(|p| [p[0] != 0, p[1] != 0]).collect())
            }
            Some(c) => {
                return Err(js_error(
                    F,
                    format!(
                        "{name}: {} contact values; the motion's {} frames need {} (left, right per frame)",
                        c.len(),
                        motion.0.frames(),
                        2 * motion.0.frames()
                    ),
                ))
            }
        };
        if let Some((first, _, m, _)) = self.clips.first() {
            let (a, b) = (m.skeleton.joints(), motion.0.skeleton.joints());
            if a.len() != b.len() {
                return Err(js_error(
                    F,
                    format!(
                        "{name}: {} joints, the base's first clip ({first}) has {}",
                        b.len(),
                        a.len()
                    ),
                ));
            }
            if let Some((x, y)) = a
                .iter()
                .zip(b)
                .find(|(x, y)| x.name != y.name || x.parent != y.parent)
            {
                return Err(js_error(
                    F,
                    format!(
                        "{name}: joint '{}' where the base's first clip ({first}) has '{}'",
                        y.name, x.name
                    ),
                ));
            }
        }
        self.clips.push((
            name.to_owned(),
            actor.filter(|a| !a.is_empty()),
            motion.0.clone(),
            labels,
        ));
        Ok(())
    }

    /// Clips added.
    #[wasm_bindgen(getter)]
    pub fn clips(&self) -> usize {
        self.clips.len()
    }

    /// Builds the base; `onProgress(done, total)` (optional) is called after each clip
    /// (mirrored copies count as clips). The builder keeps its clips.
    pub fn finish(
        &self,
        #[wasm_bindgen(js_name = onProgress)] on_progress: Option<js_sys::Function>,
    ) -> Result<JsKnowledgeBase, JsError> {
        const F: &str = "KnowledgeBaseBuilder.finish";
        let sources: Vec<ClipSource<'_>> = self
            .clips
            .iter()
            .map(|(name, actor, motion, contacts)| ClipSource {
                name: name.clone(),
                actor: actor.clone(),
                motion,
                contacts: contacts.clone(),
            })
            .collect();
        let params = BuildParams {
            mirror: self.mirror,
            sites: self.sites.clone(),
            ..BuildParams::default()
        };
        let mut progress = |done: usize, total: usize| {
            if let Some(f) = &on_progress {
                // A throwing callback must not stop the build.
                let _ = f.call2(
                    &JsValue::NULL,
                    &JsValue::from(done as f64),
                    &JsValue::from(total as f64),
                );
            }
        };
        KnowledgeBase::build(&sources, &params, &mut progress)
            .map(|kb| JsKnowledgeBase(Arc::new(kb)))
            .map_err(|e| js_error(F, e))
    }
}

/// A motion knowledge base: clips at the analysis rate with their heading-free poses,
/// root motion, accelerations at all five sites and contacts.
#[wasm_bindgen(js_name = KnowledgeBase)]
pub struct JsKnowledgeBase(pub(crate) Arc<KnowledgeBase>);

#[wasm_bindgen(js_class = KnowledgeBase)]
impl JsKnowledgeBase {
    /// The site map the base was built with (an object keyed by site name), or `null`
    /// when the rules found the sites; give it to `simulateInput` and `estimateContacts`
    /// for the base's test motions.
    #[wasm_bindgen(getter, unchecked_return_type = "SiteMap | null")]
    pub fn sites(&self) -> Result<JsValue, JsError> {
        match self.0.sites() {
            None => Ok(JsValue::NULL),
            Some(m) => to_js("KnowledgeBase.sites", &m.to_json()),
        }
    }

    /// Reads `toBytes`' output, checking every length and value.
    #[wasm_bindgen(js_name = fromBytes)]
    pub fn from_bytes(bytes: &[u8]) -> Result<JsKnowledgeBase, JsError> {
        KnowledgeBase::from_bytes(bytes)
            .map(|kb| JsKnowledgeBase(Arc::new(kb)))
            .map_err(|e| js_error("KnowledgeBase.fromBytes", e))
    }

    /// The base as bytes (`FWKB`, version, JSON header, little-endian arrays).
    #[wasm_bindgen(js_name = toBytes)]
    pub fn to_bytes(&self) -> Vec<u8> {
        self.0.to_bytes()
    }

    /// Frames in the base.
    #[wasm_bindgen(getter)]
    pub fn frames(&self) -> usize {
        self.0.frames()
    }

    /// Clips in the base (mirrored copies counted).
    #[wasm_bindgen(getter, js_name = clipCount)]
    pub fn clip_count(&self) -> usize {
        self.0.clips().len()
    }

    /// The analysis rate, Hz.
    #[wasm_bindgen(getter, js_name = rateHz)]
    pub fn rate_hz(&self) -> f64 {
        self.0.rate_hz()
    }

    /// Whether the clips were added mirrored too.
    #[wasm_bindgen(getter)]
    pub fn mirrored(&self) -> bool {
        self.0.mirrored()
    }

    /// Joints of the base's layout.
    #[wasm_bindgen(getter, js_name = jointCount)]
    pub fn joint_count(&self) -> usize {
        self.0.joints().len()
    }

    /// The byte-format version `toBytes` writes.
    #[wasm_bindgen(getter, js_name = formatVersion)]
    pub fn format_version(&self) -> u32 {
        fewimu_reconstruction::kb::FORMAT_VERSION
    }

    /// K the reconstructor uses on this base by default (4096 at 6·10⁵ frames, scaled).
    #[wasm_bindgen(getter, js_name = defaultK)]
    pub fn default_k(&self) -> usize {
        default_k(self.0.frames())
    }

    /// The clips: `[{name, actor, mirrored, start, frames}]`.
    #[wasm_bindgen(unchecked_return_type = "KnowledgeBaseClip[]")]
    pub fn clips(&self) -> Result<JsValue, JsError> {
        let list: Vec<Value> = self
            .0
            .clips()
            .iter()
            .map(|c| {
                json!({"name": c.name, "actor": c.actor, "mirrored": c.mirrored,
                       "start": c.start, "frames": c.frames})
            })
            .collect();
        to_js("KnowledgeBase.clips", &list)
    }

    /// Whether a clip of this name is in the base.
    pub fn has(&self, name: &str) -> bool {
        self.0.clips().iter().any(|c| c.name == name)
    }

    /// The base without the clips named in `names` (their mirrored copies too): the test
    /// motion left out (scenario DB1). An empty result is an error.
    pub fn without(&self, names: Vec<String>) -> Result<JsKnowledgeBase, JsError> {
        let kb = self.0.subset(|c| !names.contains(&c.name));
        if kb.frames() == 0 {
            return Err(js_error(
                "KnowledgeBase.without",
                "leaving those clips out leaves no frames",
            ));
        }
        Ok(JsKnowledgeBase(Arc::new(kb)))
    }

    /// A base `copies` times as large **for timing only**: every clip repeated, each
    /// copy's features shifted by Gaussian noise of `jitterMps2` (default 0.05) so the
    /// kd-tree sees distinct points; `seed` default 1. The poses are the real ones.
    pub fn tiled(
        &self,
        copies: usize,
        #[wasm_bindgen(js_name = jitterMps2)] jitter_mps2: Option<f32>,
        seed: Option<u32>,
    ) -> Result<JsKnowledgeBase, JsError> {
        const F: &str = "KnowledgeBase.tiled";
        if !(1..=10_000).contains(&copies) {
            return Err(js_error(
                F,
                format!("copies = {copies}: expected 1 to 10000"),
            ));
        }
        let jitter = jitter_mps2.unwrap_or(0.05);
        if !(jitter.is_finite() && jitter >= 0.0) {
            return Err(js_error(F, format!("jitterMps2 = {jitter}: expected ≥ 0")));
        }
        let frames = self.0.frames().saturating_mul(copies);
        if frames > 4_000_000 {
            return Err(js_error(
                F,
                format!("{frames} frames would not fit in wasm32 memory (at most 4·10⁶)"),
            ));
        }
        Ok(JsKnowledgeBase(Arc::new(self.0.tiled(
            copies,
            jitter,
            u64::from(seed.unwrap_or(1)),
        ))))
    }

    /// Gravity's direction at `site` (1–5) in its segment's frame while standing still
    /// (the mean over the base's still frames): the `segmentUp` of `calibrateStill`.
    #[wasm_bindgen(js_name = siteUp)]
    pub fn site_up(&self, site: usize) -> Result<Vec<f32>, JsError> {
        const F: &str = "KnowledgeBase.siteUp";
        let s = fewimu_reconstruction::sites::Site::from_number(site)
            .ok_or_else(|| js_error(F, format!("site {site} is not one of 1–5")))?;
        self.0
            .site_up(s)
            .map(|v| v.iter().map(|&x| x as f32).collect())
            .ok_or_else(|| js_error(F, "the base is empty"))
    }

    /// `frames × (3 · sites)` features of `setup` (the kd-tree's points), for baselines.
    #[wasm_bindgen(js_name = setupFeatures)]
    pub fn setup_features(&self, setup: &str) -> Result<Vec<f32>, JsError> {
        let s = setup_of("KnowledgeBase.setupFeatures", setup)?;
        Ok(self.0.setup_features(&s))
    }
}

fn params_of(
    function: &str,
    setup: Setup,
    method: Method,
    options: JsValue,
) -> Result<ReconstructParams, JsError> {
    let mut p = ReconstructParams {
        setup,
        method,
        ..ReconstructParams::default()
    };
    let Some(v) = from_js::<Option<Value>>(function, "options", options)? else {
        return Ok(p);
    };
    let Some(o) = v.as_object() else {
        return Err(js_error(function, "options must be an object"));
    };
    let count = |key: &str, v: &Value| -> Result<Option<usize>, JsError> {
        if v.is_null() {
            return Ok(None);
        }
        v.as_u64().map(|n| Some(n as usize)).ok_or_else(|| {
            js_error(
                function,
                format!("options.{key} must be a whole number ≥ 0, got {v}"),
            )
        })
    };
    for (key, val) in o {
        match key.as_str() {
            "k" => p.k = count(key, val)?,
            "window" => {
                if let Some(n) = count(key, val)? {
                    p.graph.window = n;
                }
            }
            "candidates" => {
                if let Some(n) = count(key, val)? {
                    p.candidates = n;
                }
            }
            "maxStep" => {
                if let Some(n) = count(key, val)? {
                    p.graph.max_step = n;
                }
            }
            "minStep" => {
                if let Some(n) = count(key, val)? {
                    p.graph.min_step = n;
                }
            }
            "iterations" => {
                if let Some(n) = count(key, val)? {
                    p.synth.iterations = n;
                }
            }
            other => {
                return Err(js_error(
                    function,
                    format!("unknown option '{other}' (known: k, window, candidates, maxStep, minStep, iterations)"),
                ))
            }
        }
    }
    p.graph.check().map_err(|e| js_error(function, e))?;
    Ok(p)
}

/// The streaming reconstructor over one base and setup: the kd-tree is built by the
/// constructor (`kdBuildMs`), then each `push` takes one frame of accelerations and
/// contacts and returns one pose.
#[wasm_bindgen(js_name = Reconstruction)]
pub struct JsReconstruction {
    kb: Arc<KnowledgeBase>,
    index: Arc<FeatureIndex>,
    skeleton: Skeleton,
    inner: Reconstructor,
    kd_build_ms: f64,
    joints: usize,
}

impl JsReconstruction {
    fn fresh(
        function: &str,
        kb: Arc<KnowledgeBase>,
        index: Arc<FeatureIndex>,
        skeleton: Skeleton,
        params: ReconstructParams,
        kd_build_ms: f64,
    ) -> Result<JsReconstruction, JsError> {
        kb.check_skeleton("the output skeleton", &skeleton)
            .map_err(|e| js_error(function, e))?;
        let inner = Reconstructor::new(kb.clone(), index.clone(), &skeleton, params)
            .map_err(|e| js_error(function, e))?;
        Ok(JsReconstruction {
            kb,
            index,
            joints: skeleton.len(),
            skeleton,
            inner,
            kd_build_ms,
        })
    }

    fn push_one(
        &mut self,
        function: &str,
        acc: &[f32],
        c: [FootState; 2],
    ) -> Result<Output, JsError> {
        let mut clock = now_ms;
        self.inner
            .push_timed(acc, c, &mut clock)
            .map_err(|e| js_error(function, e))
    }

    fn flat(&self, o: &Output, out: &mut Vec<f32>) {
        out.extend_from_slice(&o.rotations);
        out.extend_from_slice(&o.root_m);
        out.push(o.heading_rad);
    }
}

#[wasm_bindgen(js_class = Reconstruction)]
impl JsReconstruction {
    /// A reconstructor over `kb` for `setup` (`A`–`H` of Table 3.2, or site numbers like
    /// `3 4 5`) and `method` (`olng` or `gccmr`), posing the base's own skeleton (use
    /// `forMotion` for a test motion's). `options` (optional):
    /// `{k, window, candidates, maxStep, minStep, iterations}` (K defaults to
    /// `kb.defaultK`, M = 13, I = 64, time warping up to 3 frames, 8 iterations). Builds
    /// the kd-tree (`kdBuildMs`).
    #[wasm_bindgen(constructor)]
    pub fn new(
        kb: &JsKnowledgeBase,
        setup: &str,
        method: &str,
        #[wasm_bindgen(unchecked_param_type = "ReconstructionOptions | undefined")]
        options: JsValue,
    ) -> Result<JsReconstruction, JsError> {
        const F: &str = "new Reconstruction";
        let setup = setup_of(F, setup)?;
        let method = method_of(F, method)?;
        let params = params_of(F, setup, method, options)?;
        let skeleton = kb.0.skeleton().map_err(|e| js_error(F, e))?;
        let t0 = now_ms();
        let index =
            Arc::new(FeatureIndex::build(&kb.0, &params.setup).map_err(|e| js_error(F, e))?);
        let kd_build_ms = now_ms() - t0;
        JsReconstruction::fresh(F, kb.0.clone(), index, skeleton, params, kd_build_ms)
    }

    /// A fresh reconstructor with the same base, kd-tree (no second build) and options
    /// but `method`.
    #[wasm_bindgen(js_name = withMethod)]
    pub fn with_method(&self, method: &str) -> Result<JsReconstruction, JsError> {
        const F: &str = "Reconstruction.withMethod";
        let mut params = self.inner.params().clone();
        params.method = method_of(F, method)?;
        JsReconstruction::fresh(
            F,
            self.kb.clone(),
            self.index.clone(),
            self.skeleton.clone(),
            params,
            self.kd_build_ms,
        )
    }

    /// A fresh reconstructor with the same base, kd-tree and options posing `motion`'s
    /// skeleton (its first frame: a test motion of the base's joint layout), with
    /// `method` (default: this one's).
    #[wasm_bindgen(js_name = forMotion)]
    pub fn for_motion(
        &self,
        motion: &JsMotion,
        method: Option<String>,
    ) -> Result<JsReconstruction, JsError> {
        const F: &str = "Reconstruction.forMotion";
        let mut params = self.inner.params().clone();
        if let Some(m) = method {
            params.method = method_of(F, &m)?;
        }
        let skeleton = skeleton_of(&motion.0).map_err(|e| js_error(F, e))?;
        JsReconstruction::fresh(
            F,
            self.kb.clone(),
            self.index.clone(),
            skeleton,
            params,
            self.kd_build_ms,
        )
    }

    /// One frame: `acc` holds 3 accelerations (m/s²) per site of the setup, `contacts`
    /// the two feet's states. Returns `joints × 4` rotations, the root (3), the heading.
    pub fn push(&mut self, acc: &[f32], contacts: &[u8]) -> Result<Vec<f32>, JsError> {
        const F: &str = "Reconstruction.push";
        if contacts.len() != 2 {
            return Err(js_error(
                F,
                format!(
                    "contacts must hold 2 foot states (left, right), got {}",
                    contacts.len()
                ),
            ));
        }
        let frame = self.inner.frames();
        let c = [
            foot_state(F, frame, contacts[0])?,
            foot_state(F, frame, contacts[1])?,
        ];
        let o = self.push_one(F, acc, c)?;
        let mut out = Vec::with_capacity(self.frame_len());
        self.flat(&o, &mut out);
        Ok(out)
    }

    /// Every frame of `acc` (`frames × 3 · sites`) with its `contacts` (`frames × 2`),
    /// continuing the stream: `frames × (joints × 4 + 4)` values.
    #[wasm_bindgen(js_name = reconstructMotion)]
    pub fn reconstruct_motion(
        &mut self,
        acc: &[f32],
        contacts: &[u8],
    ) -> Result<Vec<f32>, JsError> {
        const F: &str = "Reconstruction.reconstructMotion";
        let d = self.inner.params().setup.dims();
        if acc.len() % d != 0 || acc.len() / d != contacts.len() / 2 || contacts.len() % 2 != 0 {
            return Err(js_error(
                F,
                format!(
                    "{} values and {} contact values: setup {} needs {d} values and 2 foot states per frame",
                    acc.len(),
                    contacts.len(),
                    self.inner.params().setup.label()
                ),
            ));
        }
        let frames = acc.len() / d;
        let mut out = Vec::with_capacity(frames * self.frame_len());
        for f in 0..frames {
            let frame = self.inner.frames();
            let c = [
                foot_state(F, frame, contacts[2 * f])?,
                foot_state(F, frame, contacts[2 * f + 1])?,
            ];
            let o = self.push_one(F, &acc[f * d..(f + 1) * d], c)?;
            self.flat(&o, &mut out);
        }
        Ok(out)
    }

    /// Values per output frame: `joints × 4 + 4`.
    #[wasm_bindgen(getter, js_name = frameLength)]
    pub fn frame_len(&self) -> usize {
        self.joints * 4 + 4
    }

    /// Joints of the output skeleton.
    #[wasm_bindgen(getter, js_name = jointCount)]
    pub fn joint_count(&self) -> usize {
        self.joints
    }

    /// Frames pushed.
    #[wasm_bindgen(getter)]
    pub fn frames(&self) -> usize {
        self.inner.frames()
    }

    /// K in use.
    #[wasm_bindgen(getter)]
    pub fn k(&self) -> usize {
        self.inner.k()
    }

    /// Milliseconds the kd-tree build took (the constructor's).
    #[wasm_bindgen(getter, js_name = kdBuildMs)]
    pub fn kd_build_ms(&self) -> f64 {
        self.kd_build_ms
    }

    /// GCCMR frames whose contact constraint dropped every node (OLNG's pose was used).
    #[wasm_bindgen(getter)]
    pub fn fallbacks(&self) -> usize {
        self.inner.fallbacks()
    }

    /// The setup's label, e.g. `E [3 4 5]`.
    #[wasm_bindgen(getter)]
    pub fn setup(&self) -> String {
        self.inner.params().setup.label()
    }

    /// `olng` or `gccmr`.
    #[wasm_bindgen(getter)]
    pub fn method(&self) -> String {
        self.inner.params().method.name().to_owned()
    }

    /// `{frames, nnMs, graphMs, synthMs, totalMs, kdBuildMs, k, window, candidates}`:
    /// stage times summed over the frames pushed.
    #[wasm_bindgen(js_name = stageTimes, unchecked_return_type = "StageTimes")]
    pub fn stage_times(&self) -> Result<JsValue, JsError> {
        let t = self.inner.times();
        let p = self.inner.params();
        let times = json!({
            "frames": t.frames, "nnMs": t.nn_ms, "graphMs": t.graph_ms, "synthMs": t.synth_ms,
            "totalMs": t.total_ms(), "kdBuildMs": self.kd_build_ms, "k": self.inner.k(),
            "window": p.graph.window, "candidates": p.candidates, "baseFrames": self.kb.frames(),
        });
        to_js("Reconstruction.stageTimes", &times)
    }
}

/// The simulated input of a test motion: the setup's accelerations at the analysis rate,
/// the annotated (kinematic) contacts, and the ground truth.
#[wasm_bindgen(js_name = ReconstructionInput)]
pub struct JsInput {
    input: InputFrames,
    skeleton: Skeleton,
}

/// Simulates the sensors of `setup` on `motion` (virtual accelerometers at 25 Hz);
/// `noise`: add the Xsens MTx accelerometer's noise and bias (seed `seed`, default 1);
/// `sites`: the base's site map (`KnowledgeBase.sites`) for a skeleton the rules do not
/// know.
#[wasm_bindgen(js_name = simulateInput)]
pub fn simulate_input(
    motion: &JsMotion,
    setup: &str,
    noise: Option<bool>,
    seed: Option<u32>,
    #[wasm_bindgen(unchecked_param_type = "SiteMap | string | null")] sites: JsValue,
) -> Result<JsInput, JsError> {
    const F: &str = "simulateInput";
    let setup = setup_of(F, setup)?;
    let noise = noise
        .unwrap_or(false)
        .then(|| NoiseModel::xsens(u64::from(seed.unwrap_or(1))));
    let sites = site_map(F, sites)?;
    let input = simulate_input_with(
        "the test motion",
        &motion.0,
        &setup,
        25.0,
        None,
        noise,
        sites.as_ref(),
    )
    .map_err(|e| js_error(F, e))?;
    let skeleton = skeleton_of(&motion.0).map_err(|e| js_error(F, e))?;
    Ok(JsInput { input, skeleton })
}

fn output_of(row: &[f32], joints: usize) -> Output {
    let r = &row[joints * 4..];
    Output {
        rotations: row[..joints * 4].to_vec(),
        root_m: [r[0], r[1], r[2]],
        heading_rad: r[3],
        best_frame: 0,
        fallback: false,
        components: 0,
    }
}

fn outputs_of(function: &str, outputs: &[f32], joints: usize) -> Result<Vec<Output>, JsError> {
    let n = joints * 4 + 4;
    if outputs.is_empty() || outputs.len() % n != 0 {
        return Err(js_error(
            function,
            format!(
                "{} output values are not whole frames of {n} ({joints} joints × 4 + 4)",
                outputs.len()
            ),
        ));
    }
    if let Some(i) = outputs.iter().position(|v| !v.is_finite()) {
        return Err(js_error(
            function,
            format!("output value {i} (frame {}) is not finite", i / n),
        ));
    }
    Ok(outputs
        .chunks_exact(n)
        .map(|r| output_of(r, joints))
        .collect())
}

#[wasm_bindgen(js_class = ReconstructionInput)]
impl JsInput {
    /// Frames at the analysis rate.
    #[wasm_bindgen(getter)]
    pub fn frames(&self) -> usize {
        self.input.frames()
    }

    /// The analysis rate, Hz.
    #[wasm_bindgen(getter, js_name = rateHz)]
    pub fn rate_hz(&self) -> f64 {
        self.input.rate_hz
    }

    /// `frames × (3 · sites)` accelerations, m/s².
    #[wasm_bindgen(getter)]
    pub fn acc(&self) -> Float32Array {
        Float32Array::from(&self.input.acc_mps2[..])
    }

    /// The annotated contacts as GCCMR takes them (unreliable ±1 frame around a change of
    /// state, and where the trunk sensor is tilted more than 45°): what the CLI uses.
    #[wasm_bindgen(getter, js_name = contactsReliable)]
    pub fn contacts_reliable(&self) -> Uint8Array {
        let c = self.input.contacts_for_gccmr(
            fewimu_reconstruction::clip::CONTACT_MARGIN,
            Some(fewimu_reconstruction::clip::MAX_TILT_DEG),
        );
        Uint8Array::from(&states_u8(&c)[..])
    }

    /// `frames × 2` foot states from the motion's kinematics (all reliable).
    #[wasm_bindgen(getter, js_name = contactsAnnotated)]
    pub fn contacts_annotated(&self) -> Uint8Array {
        Uint8Array::from(&states_u8(&self.input.contacts_annotated)[..])
    }

    /// The setup's label.
    #[wasm_bindgen(getter)]
    pub fn setup(&self) -> String {
        self.input.setup.label()
    }

    /// The ground truth at the analysis rate, on the test motion's skeleton.
    #[wasm_bindgen(js_name = truthMotion)]
    pub fn truth_motion(&self) -> JsMotion {
        JsMotion(self.input.truth.motion.clone())
    }

    /// The error of `outputs` (`frames × (joints × 4 + 4)`, as `Reconstruction` gives
    /// them) against the ground truth: `{perFrameCm: Float32Array, rmsCm}` — RMS joint
    /// position error, root-aligned, over every joint but the root, fingers and thumbs.
    #[wasm_bindgen(unchecked_return_type = "ReconstructionError")]
    pub fn error(&self, outputs: &[f32]) -> Result<JsValue, JsError> {
        let o = outputs_of("ReconstructionInput.error", outputs, self.skeleton.len())?;
        let r = eval::rms_error(&self.skeleton, &self.input.truth, &o);
        Ok(object(&[
            ("perFrameCm", Float32Array::from(&r.per_frame_cm[..]).into()),
            ("rmsCm", r.rms_cm().into()),
            ("frames", (r.per_frame_cm.len() as f64).into()),
        ]))
    }

    /// `outputs` as a `Motion` at the analysis rate on the test motion's skeleton, placed
    /// where the ground truth starts: the root path turned by the truth's first heading
    /// and moved to its first position (the reconstruction starts at the origin, heading
    /// 0). `forwardKinematics()` poses it for the player.
    #[wasm_bindgen(js_name = motionOf)]
    pub fn motion_of(&self, outputs: &[f32]) -> Result<JsMotion, JsError> {
        const F: &str = "ReconstructionInput.motionOf";
        let o = outputs_of(F, outputs, self.skeleton.len())?;
        let truth = &self.input.truth;
        let (p0, psi0) = if truth.frames() > 0 {
            (
                truth.motion.translation(0, 0),
                f64::from(truth.heading_rad[0]),
            )
        } else {
            (Vector3::zeros(), 0.0)
        };
        outputs_motion(F, &self.skeleton, &o, self.input.rate_hz, p0, psi0)
    }
}

fn outputs_motion(
    function: &str,
    skeleton: &Skeleton,
    outputs: &[Output],
    rate_hz: f64,
    origin: Vector3<f64>,
    heading_rad: f64,
) -> Result<JsMotion, JsError> {
    let n = skeleton.len();
    let turn = yaw(heading_rad);
    let mut translations = Vec::with_capacity(outputs.len() * n * 3);
    let mut rotations = Vec::with_capacity(outputs.len() * n * 4);
    for o in outputs {
        let r = Vector3::new(
            f64::from(o.root_m[0]),
            f64::from(o.root_m[1]),
            f64::from(o.root_m[2]),
        );
        let mut p = turn * Vector3::new(r.x, 0.0, r.z);
        p.x += origin.x;
        p.z += origin.z;
        p.y = r.y;
        for (j, joint) in skeleton.joints().iter().enumerate() {
            let t = if j == 0 { p } else { joint.offset_in_parent_m };
            translations.extend([t.x as f32, t.y as f32, t.z as f32]);
        }
        let root = (turn * quaternion_xyzw(&o.rotations[..4])).into_inner();
        rotations.extend([root.i as f32, root.j as f32, root.k as f32, root.w as f32]);
        rotations.extend_from_slice(&o.rotations[4..n * 4]);
    }
    Motion::new(skeleton.clone(), rate_hz, translations, rotations)
        .map(JsMotion)
        .map_err(|e| js_error(function, e))
}

/// `outputs` (`frames × (joints × 4 + 4)`) as a `Motion` at `rateHz` on `motion`'s
/// skeleton (its first frame's offsets), where the reconstruction put it (root path from
/// the origin, heading 0 at the start).
#[wasm_bindgen(js_name = reconstructionMotion)]
pub fn reconstruction_motion(
    motion: &JsMotion,
    outputs: &[f32],
    #[wasm_bindgen(js_name = rateHz)] rate_hz: f64,
) -> Result<JsMotion, JsError> {
    const F: &str = "reconstructionMotion";
    let skeleton = skeleton_of(&motion.0).map_err(|e| js_error(F, e))?;
    let o = outputs_of(F, outputs, skeleton.len())?;
    outputs_motion(F, &skeleton, &o, rate_hz, Vector3::zeros(), 0.0)
}

/// Foot contacts estimated from `motion`'s virtual lower-trunk sensor by the contacts
/// crate's gait detector, at `frames` analysis frames: `{contacts: Uint8Array (frames ×
/// 2 foot states), reason: string | null}` — a motion the detector refuses (shorter
/// than 3 s, say) gets every frame unreliable and the reason.
#[wasm_bindgen(js_name = estimateContacts, unchecked_return_type = "EstimatedContacts")]
pub fn estimate_contacts(
    motion: &JsMotion,
    frames: usize,
    #[wasm_bindgen(unchecked_param_type = "SiteMap | string | null")] sites: JsValue,
) -> Result<JsValue, JsError> {
    const F: &str = "estimateContacts";
    let sites = site_map(F, sites)?;
    let (c, reason) = crate_estimate_contacts("the test motion", &motion.0, frames, sites.as_ref())
        .map_err(|e| js_error(F, e))?;
    Ok(object(&[
        ("contacts", Uint8Array::from(&states_u8(&c)[..]).into()),
        (
            "reason",
            reason.map_or(JsValue::NULL, |r| JsValue::from_str(&r)),
        ),
    ]))
}

/// Foot-contact labels of motion `motionId` from its `left foot contact` / `right foot
/// contact` annotations, `frames × 2` (1 on the ground), for `KnowledgeBaseBuilder.add`;
/// `undefined` when the motion has none.
#[wasm_bindgen(js_name = footContactLabels)]
pub fn foot_contact_labels(
    db: &SqlJsDatabase,
    #[wasm_bindgen(js_name = motionId)] motion_id: f64,
    frames: usize,
) -> Result<Option<Vec<u8>>, JsError> {
    let mut e = SqlJsEngine::new(db);
    let labels = fewimu_motiondb::foot_contact_labels(&mut e, motion_id as i64, frames)
        .map_err(|e| js_error("footContactLabels", e))?;
    Ok(labels.map(|l| {
        l.iter()
            .flat_map(|p| [u8::from(p[0]), u8::from(p[1])])
            .collect()
    }))
}

/// The skeletal takes (`amc_file` / `bvh_file`) of the motions a query selects (its
/// `motion_id` column, else `id`): `{takes: [{motionId, fileTable, fileId, name, actor,
/// frames, rateHz}], motionIds, skippedMotionIds}` (skipped: motions with no skeletal
/// take). An SQL error or a result without motion ids is an error.
#[wasm_bindgen(js_name = skeletalTakesOfQuery, unchecked_return_type = "SkeletalTakes")]
pub fn skeletal_takes_of_query(db: &SqlJsDatabase, sql: &str) -> Result<JsValue, JsError> {
    let mut e = SqlJsEngine::new(db);
    let q = fewimu_motiondb::skeletal_takes_of_query(&mut e, sql)
        .map_err(|e| js_error("skeletalTakesOfQuery", e))?;
    let takes: Array = q
        .takes
        .iter()
        .map(|t| {
            object(&[
                ("motionId", (t.motion_id as f64).into()),
                ("fileTable", t.file_table.into()),
                ("fileId", (t.file_id as f64).into()),
                ("name", t.name.as_str().into()),
                (
                    "actor",
                    t.actor.as_deref().map_or(JsValue::NULL, JsValue::from_str),
                ),
                ("frames", (t.frames as f64).into()),
                ("rateHz", t.rate_hz.into()),
            ])
        })
        .collect();
    let ids = |v: &[i64]| -> JsValue {
        v.iter()
            .map(|&i| JsValue::from(i as f64))
            .collect::<Array>()
            .into()
    };
    Ok(object(&[
        ("takes", takes.into()),
        ("motionIds", ids(&q.motion_ids)),
        ("skippedMotionIds", ids(&q.skipped_motion_ids)),
    ]))
}

/// Creates the knowledge-base tables (`schema/013_knowledge_base.sql`) in a database
/// made before they existed; a no-op where they do.
#[wasm_bindgen(js_name = ensureKnowledgeBaseTables)]
pub fn ensure_knowledge_base_tables(db: &SqlJsDatabase) -> Result<(), JsError> {
    const F: &str = "ensureKnowledgeBaseTables";
    let file = fewimu_motiondb::SCHEMA_FILES
        .iter()
        .find(|f| f.name.starts_with("013_knowledge_base"))
        .ok_or_else(|| js_error(F, "this build's schema has no knowledge_base table"))?;
    let mut e = SqlJsEngine::new(db);
    e.execute_batch(file.sql).map_err(|e| js_error(F, e))
}

/// Stores `kb` in the database under `name` (replacing a base of that name), with the
/// query that selected its motions, when it was built (`created`, ISO 8601), how long
/// (`buildMs`) and its takes (`[{motionId, fileTable, fileId, frames}]`).
/// Returns the row id.
#[wasm_bindgen(js_name = putKnowledgeBase)]
#[allow(clippy::too_many_arguments)]
pub fn put_knowledge_base(
    db: &SqlJsDatabase,
    kb: &JsKnowledgeBase,
    name: &str,
    query: Option<String>,
    created: &str,
    #[wasm_bindgen(js_name = buildMs)] build_ms: Option<f64>,
    #[wasm_bindgen(unchecked_param_type = "KnowledgeBaseTake[]")] takes: JsValue,
) -> Result<f64, JsError> {
    const F: &str = "putKnowledgeBase";
    let v: Value = from_js(F, "takes", takes)?;
    let list = v
        .as_array()
        .ok_or_else(|| js_error(F, "takes must be a list"))?;
    let mut takes = Vec::with_capacity(list.len());
    for (i, t) in list.iter().enumerate() {
        let int = |k: &str| {
            t.get(k)
                .and_then(Value::as_i64)
                .ok_or_else(|| js_error(F, format!("take {i}: '{k}' is not a whole number")))
        };
        takes.push(KnowledgeBaseTake {
            motion_id: int("motionId")?,
            file_table: t
                .get("fileTable")
                .and_then(Value::as_str)
                .ok_or_else(|| js_error(F, format!("take {i}: 'fileTable' is not a text")))?
                .to_owned(),
            file_id: int("fileId")?,
            frames: int("frames")?,
        });
    }
    let record = KnowledgeBaseRecord {
        name: name.to_owned(),
        query,
        params_json: json!({"rate_hz": kb.0.rate_hz(), "mirror": kb.0.mirrored()}).to_string(),
        rate_hz: kb.0.rate_hz(),
        frame_count: kb.0.frames() as i64,
        clip_count: kb.0.clips().len() as i64,
        mirrored: kb.0.mirrored(),
        format_version: i64::from(fewimu_reconstruction::kb::FORMAT_VERSION),
        created: created.to_owned(),
        build_ms,
        takes,
        bytes: kb.0.to_bytes(),
    };
    let mut e = SqlJsEngine::new(db);
    fewimu_motiondb::put_knowledge_base(&mut e, &record)
        .map(|id| id as f64)
        .map_err(|e| js_error(F, e))
}

/// Reads knowledge base `name` from the database.
#[wasm_bindgen(js_name = loadKnowledgeBase)]
pub fn load_knowledge_base(db: &SqlJsDatabase, name: &str) -> Result<JsKnowledgeBase, JsError> {
    const F: &str = "loadKnowledgeBase";
    let mut e = SqlJsEngine::new(db);
    let bytes = fewimu_motiondb::knowledge_base_bytes(&mut e, name).map_err(|e| js_error(F, e))?;
    KnowledgeBase::from_bytes(&bytes)
        .map(|kb| JsKnowledgeBase(Arc::new(kb)))
        .map_err(|e| js_error(F, format!("{name}: {e}")))
}

/// Deletes knowledge base `name`; `false` when there was none.
#[wasm_bindgen(js_name = deleteKnowledgeBase)]
pub fn delete_knowledge_base(db: &SqlJsDatabase, name: &str) -> Result<bool, JsError> {
    let mut e = SqlJsEngine::new(db);
    fewimu_motiondb::delete_knowledge_base(&mut e, name)
        .map_err(|e| js_error("deleteKnowledgeBase", e))
}
