//! The knowledge base: clips of one joint layout at the analysis rate, with per frame the
//! heading-free pose, the root's motion in the heading frame, the accelerations at all
//! five sites and the two feet's contacts (see [`crate::clip`]).
//!
//! Storage per frame: 15 `f32` features, 4 `f32` root channels, `joints × 4` `i16`
//! rotation components (unit quaternions × 32767; 0.003° worst-case error) and one
//! contact byte — 276 bytes for the 31-joint ASF layout, so 6·10⁵ frames take 166 MB.
//!
//! Bytes (`to_bytes` / `from_bytes`): `FWKB`, a `u32` version, a `u32` header length, a
//! JSON header (rate, joints, clips), then the arrays little-endian in the order above.

use crate::clip::{ClipFrames, ANALYSIS_RATE_HZ, ROOT_CHANNELS};
use crate::sites::{Setup, SiteMap};
use crate::{kin, Error, Result};
use fewimu_kinematics::{mirror, Axis, Joint, Motion, Skeleton};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde_json::{json, Value};

/// Features stored per frame: 3 accelerations × 5 sites.
pub const FEATURES: usize = 15;
const MAGIC: &[u8; 4] = b"FWKB";
/// Version of the byte format.
pub const FORMAT_VERSION: u32 = 1;

/// A motion that goes into a base.
#[derive(Debug, Clone)]
pub struct ClipSource<'a> {
    /// Name (the motion's name in the database, or the file's).
    pub name: String,
    /// The actor, when known (scenarios DB2 and DB3 select by it).
    pub actor: Option<String>,
    /// The motion, at any rate.
    pub motion: &'a Motion,
    /// Contact labels from annotations, `frames × (left, right)` at the motion's rate;
    /// `None` labels them from foot kinematics.
    pub contacts: Option<Vec<[bool; 2]>>,
}

/// How a base is built.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildParams {
    /// Analysis rate, Hz (25).
    pub rate_hz: f64,
    /// Add every clip mirrored left↔right too (the dissertation's `…M` bases).
    pub mirror: bool,
    /// Sites on a skeleton the rules do not know; the base keeps the map, and its
    /// reconstructions and test inputs use it.
    pub sites: Option<SiteMap>,
}

impl Default for BuildParams {
    fn default() -> Self {
        Self {
            rate_hz: ANALYSIS_RATE_HZ,
            mirror: false,
            sites: None,
        }
    }
}

/// One clip of a base.
#[derive(Debug, Clone, PartialEq)]
pub struct ClipInfo {
    /// The source's name.
    pub name: String,
    /// The source's actor.
    pub actor: Option<String>,
    /// Whether this is the mirrored copy.
    pub mirrored: bool,
    /// First frame in the base.
    pub start: u32,
    /// Number of frames.
    pub frames: u32,
}

/// A motion knowledge base.
#[derive(Debug, Clone, PartialEq)]
pub struct KnowledgeBase {
    rate_hz: f64,
    mirrored: bool,
    sites: Option<SiteMap>,
    joints: Vec<Joint>,
    clips: Vec<ClipInfo>,
    clip_of: Vec<u32>,
    features: Vec<f32>,
    root: Vec<f32>,
    rotations: Vec<i16>,
    contacts: Vec<u8>,
}

fn quantise(v: f32) -> i16 {
    (v.clamp(-1.0, 1.0) * 32767.0).round() as i16
}

impl KnowledgeBase {
    /// A base of no clips yet, of `joints` at `rate_hz`.
    fn empty(rate_hz: f64, mirrored: bool, joints: Vec<Joint>) -> KnowledgeBase {
        KnowledgeBase {
            rate_hz,
            mirrored,
            sites: None,
            joints,
            clips: Vec::new(),
            clip_of: Vec::new(),
            features: Vec::new(),
            root: Vec::new(),
            rotations: Vec::new(),
            contacts: Vec::new(),
        }
    }

    /// Builds a base from `sources`; `progress(done, total)` is called after each clip.
    /// Every source must have the first one's joint names and tree.
    pub fn build(
        sources: &[ClipSource<'_>],
        params: &BuildParams,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Result<KnowledgeBase> {
        let first = sources
            .first()
            .ok_or_else(|| Error::Base("no motions to build from".into()))?;
        let mut joints = crate::recon::skeleton_of(first.motion)?.joints().to_vec();
        for joint in &mut joints {
            joint.channels.clear();
        }
        let mut kb = KnowledgeBase::empty(params.rate_hz, params.mirror, joints);
        kb.sites = params.sites.clone();
        let sites = params.sites.as_ref();
        let total = sources.len() * if params.mirror { 2 } else { 1 };
        let mut done = 0;
        for src in sources {
            let frames = ClipFrames::compute_with(
                &src.name,
                src.motion,
                params.rate_hz,
                src.contacts.as_deref(),
                sites,
            )?;
            kb.check_layout(&src.name, &frames.motion.skeleton)?;
            kb.push(&src.name, src.actor.clone(), false, &frames);
            done += 1;
            progress(done, total);
            if params.mirror {
                let m =
                    mirror(src.motion, Axis::X).map_err(kin(format!("{}: mirroring", src.name)))?;
                let labels: Option<Vec<[bool; 2]>> = src
                    .contacts
                    .as_ref()
                    .map(|c| c.iter().map(|&[l, r]| [r, l]).collect());
                let frames = ClipFrames::compute_with(
                    &src.name,
                    &m,
                    params.rate_hz,
                    labels.as_deref(),
                    sites,
                )?;
                kb.push(&src.name, src.actor.clone(), true, &frames);
                done += 1;
                progress(done, total);
            }
        }
        Ok(kb)
    }

    fn check_layout(&self, what: &str, s: &Skeleton) -> Result<()> {
        if s.len() != self.joints.len() {
            return Err(Error::Layout {
                clip: what.to_owned(),
                detail: format!("{} joints, the base has {}", s.len(), self.joints.len()),
            });
        }
        for (a, b) in s.joints().iter().zip(&self.joints) {
            if a.name != b.name || a.parent != b.parent {
                return Err(Error::Layout {
                    clip: what.to_owned(),
                    detail: format!("joint '{}' where the base has '{}'", a.name, b.name),
                });
            }
        }
        Ok(())
    }

    /// Checks that `skeleton` has this base's joint layout.
    pub fn check_skeleton(&self, what: &str, skeleton: &Skeleton) -> Result<()> {
        self.check_layout(what, skeleton)
    }

    fn push(&mut self, name: &str, actor: Option<String>, mirrored: bool, c: &ClipFrames) {
        let start = self.contacts.len() as u32;
        let id = self.clips.len() as u32;
        let n = c.frames();
        self.clips.push(ClipInfo {
            name: name.to_owned(),
            actor,
            mirrored,
            start,
            frames: n as u32,
        });
        self.clip_of.extend(std::iter::repeat_n(id, n));
        self.features.extend_from_slice(&c.acc_mps2);
        self.root.extend_from_slice(&c.root);
        self.rotations
            .extend(c.rotations.iter().map(|&v| quantise(v)));
        self.contacts.extend(
            c.contacts
                .iter()
                .map(|&[l, r]| u8::from(l) | (u8::from(r) << 1)),
        );
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.contacts.len()
    }

    /// The analysis rate, Hz.
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// Whether the clips were added mirrored too.
    pub fn mirrored(&self) -> bool {
        self.mirrored
    }

    /// The site map the base was built with, if any (its test inputs and reconstructions
    /// take it too).
    pub fn sites(&self) -> Option<&SiteMap> {
        self.sites.as_ref()
    }

    /// The clips.
    pub fn clips(&self) -> &[ClipInfo] {
        &self.clips
    }

    /// The joints (names, tree, offsets of the first clip's skeleton).
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The first clip's skeleton, the default output skeleton.
    pub fn skeleton(&self) -> Result<Skeleton> {
        Skeleton::new(self.joints.clone()).map_err(kin("knowledge-base skeleton"))
    }

    /// Clip of each frame.
    pub fn clip_of(&self) -> &[u32] {
        &self.clip_of
    }

    /// The 15 features of frame `i` (sites 1–5 × xyz).
    pub fn features(&self, i: usize) -> &[f32] {
        &self.features[i * FEATURES..(i + 1) * FEATURES]
    }

    /// Gravity's direction ("up", the specific force's direction at rest) at `site` in
    /// its segment's frame while standing still: the mean direction over the base's
    /// stillest frames — those whose largest deviation of a site's acceleration from
    /// gravity is within 0.3 m/s², or the stillest 5 % when fewer are (a base of walks
    /// only). A still-pose calibration rotates a real sensor's "up" onto it. `None` for an
    /// empty base.
    pub fn site_up(&self, site: crate::sites::Site) -> Option<[f64; 3]> {
        const G: f64 = 9.80665;
        let norm3 = |a: &[f32]| (a[0] as f64).hypot(a[1] as f64).hypot(a[2] as f64);
        let score: Vec<f64> = self
            .features
            .chunks_exact(FEATURES)
            .map(|f| {
                f.chunks_exact(3)
                    .map(|a| (norm3(a) - G).abs())
                    .fold(0.0, f64::max)
            })
            .collect();
        if score.is_empty() {
            return None;
        }
        let mut sorted = score.clone();
        sorted.sort_by(f64::total_cmp);
        let limit = f64::max(0.3, sorted[(sorted.len() - 1) / 20]);
        let mut sum = [0.0f64; 3];
        for (f, _) in self
            .features
            .chunks_exact(FEATURES)
            .zip(&score)
            .filter(|(_, &s)| s <= limit)
        {
            let a = &f[site.index() * 3..site.index() * 3 + 3];
            let n = norm3(a);
            if n > 0.0 {
                for k in 0..3 {
                    sum[k] += a[k] as f64 / n;
                }
            }
        }
        let norm = sum[0].hypot(sum[1]).hypot(sum[2]);
        (norm > 0.0).then(|| sum.map(|v| v / norm))
    }

    /// `frames × dims` features of `setup`.
    pub fn setup_features(&self, setup: &Setup) -> Vec<f32> {
        let d = setup.dims();
        let mut out = Vec::with_capacity(self.frames() * d);
        for f in self.features.chunks_exact(FEATURES) {
            for s in &setup.sites {
                out.extend_from_slice(&f[s.index() * 3..s.index() * 3 + 3]);
            }
        }
        out
    }

    /// Root channels of frame `i`: height (m), velocity x, z in the heading frame (m/s),
    /// yaw rate (rad/s).
    pub fn root(&self, i: usize) -> [f32; ROOT_CHANNELS] {
        let r = &self.root[i * ROOT_CHANNELS..(i + 1) * ROOT_CHANNELS];
        [r[0], r[1], r[2], r[3]]
    }

    /// Local rotation of joint `j` at frame `i` (the root's heading-free).
    pub fn rotation(&self, i: usize, j: usize) -> UnitQuaternion<f64> {
        let k = (i * self.joints.len() + j) * 4;
        let q = &self.rotations[k..k + 4];
        let f = |v: i16| f64::from(v) / 32767.0;
        UnitQuaternion::from_quaternion(Quaternion::new(f(q[3]), f(q[0]), f(q[1]), f(q[2])))
    }

    /// Contacts (left, right) of frame `i`.
    pub fn contacts(&self, i: usize) -> [bool; 2] {
        let c = self.contacts[i];
        [c & 1 != 0, c & 2 != 0]
    }

    /// The frame before `i` in its clip, if any.
    pub fn previous_in_clip(&self, i: usize) -> Option<usize> {
        (i > 0 && self.clip_of[i - 1] == self.clip_of[i]).then(|| i - 1)
    }

    /// A base holding only the clips `keep` accepts (scenarios DB1–DB3 leave the test
    /// motion, or actors, out).
    pub fn subset(&self, keep: impl Fn(&ClipInfo) -> bool) -> KnowledgeBase {
        let mut out = KnowledgeBase::empty(self.rate_hz, self.mirrored, self.joints.clone());
        out.sites = self.sites.clone();
        let jn = self.joints.len() * 4;
        for c in self.clips.iter().filter(|c| keep(c)) {
            let (a, b) = (c.start as usize, (c.start + c.frames) as usize);
            let id = out.clips.len() as u32;
            out.clips.push(ClipInfo {
                start: out.contacts.len() as u32,
                ..c.clone()
            });
            out.clip_of.extend(std::iter::repeat_n(id, b - a));
            out.features
                .extend_from_slice(&self.features[a * FEATURES..b * FEATURES]);
            out.root
                .extend_from_slice(&self.root[a * ROOT_CHANNELS..b * ROOT_CHANNELS]);
            out.rotations
                .extend_from_slice(&self.rotations[a * jn..b * jn]);
            out.contacts.extend_from_slice(&self.contacts[a..b]);
        }
        out
    }

    /// A base `copies` times as large for **timing only**: every clip repeated, each
    /// copy's features shifted by Gaussian noise of `jitter_mps2` so the kd-tree sees
    /// distinct points. The poses are the real ones, repeated.
    pub fn tiled(&self, copies: usize, jitter_mps2: f32, seed: u64) -> KnowledgeBase {
        let mut out = self.clone();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        for k in 1..copies.max(1) {
            for c in &self.clips {
                let (a, b) = (c.start as usize, (c.start + c.frames) as usize);
                let id = out.clips.len() as u32;
                out.clips.push(ClipInfo {
                    name: format!("{} (copy {k})", c.name),
                    start: out.contacts.len() as u32,
                    ..c.clone()
                });
                out.clip_of.extend(std::iter::repeat_n(id, b - a));
                for v in &self.features[a * FEATURES..b * FEATURES] {
                    let u: f32 = rng.gen::<f32>() - 0.5;
                    let w: f32 = rng.gen::<f32>() - 0.5;
                    out.features.push(v + (u + w) * 2.45 * jitter_mps2);
                }
                out.root
                    .extend_from_slice(&self.root[a * ROOT_CHANNELS..b * ROOT_CHANNELS]);
                let jn = self.joints.len() * 4;
                out.rotations
                    .extend_from_slice(&self.rotations[a * jn..b * jn]);
                out.contacts.extend_from_slice(&self.contacts[a..b]);
            }
        }
        out
    }

    /// The base as bytes (see the module docs).
    pub fn to_bytes(&self) -> Vec<u8> {
        let header = json!({
            "rate_hz": self.rate_hz,
            "mirrored": self.mirrored,
            "sites": self.sites.as_ref().map(SiteMap::to_json),
            "frames": self.frames(),
            "joints": self.joints.iter().map(|j| json!({
                "name": j.name,
                "parent": j.parent,
                "offset_m": [j.offset_in_parent_m.x, j.offset_in_parent_m.y, j.offset_in_parent_m.z],
            })).collect::<Vec<_>>(),
            "clips": self.clips.iter().map(|c| json!({
                "name": c.name, "actor": c.actor, "mirrored": c.mirrored,
                "start": c.start, "frames": c.frames,
            })).collect::<Vec<_>>(),
        })
        .to_string();
        let mut out = Vec::with_capacity(
            12 + header.len()
                + self.features.len() * 4
                + self.root.len() * 4
                + self.rotations.len() * 2
                + self.contacts.len(),
        );
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(header.len() as u32).to_le_bytes());
        out.extend_from_slice(header.as_bytes());
        for v in self.features.iter().chain(&self.root) {
            out.extend_from_slice(&v.to_le_bytes());
        }
        for v in &self.rotations {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&self.contacts);
        out
    }

    /// Reads [`to_bytes`](Self::to_bytes)' output, checking every length and value.
    pub fn from_bytes(bytes: &[u8]) -> Result<KnowledgeBase> {
        let bad = |offset: usize, detail: String| Error::Format { offset, detail };
        if bytes.len() < 12 || &bytes[..4] != MAGIC {
            return Err(bad(0, "not a fewimu knowledge base (no FWKB magic)".into()));
        }
        let word =
            |o: usize| u32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
        let version = word(4);
        if version != FORMAT_VERSION {
            return Err(bad(
                4,
                format!("version {version}; this build reads {FORMAT_VERSION}"),
            ));
        }
        let hlen = word(8) as usize;
        let body = 12usize
            .checked_add(hlen)
            .filter(|&e| e <= bytes.len())
            .ok_or_else(|| {
                bad(
                    8,
                    format!(
                        "header of {hlen} bytes runs past the end ({} bytes)",
                        bytes.len()
                    ),
                )
            })?;
        let header: Value = serde_json::from_slice(&bytes[12..body]).map_err(|e| {
            bad(
                12 + e.column().saturating_sub(1),
                format!("header JSON: {e}"),
            )
        })?;
        let field = |k: &str| {
            header
                .get(k)
                .ok_or_else(|| bad(12, format!("header has no '{k}'")))
        };
        let rate_hz = field("rate_hz")?
            .as_f64()
            .filter(|r| r.is_finite() && *r > 0.0)
            .ok_or_else(|| bad(12, "rate_hz is not a positive number".into()))?;
        let mirrored = field("mirrored")?
            .as_bool()
            .ok_or_else(|| bad(12, "mirrored is not a boolean".into()))?;
        let sites = match header.get("sites") {
            None | Some(Value::Null) => None,
            Some(v) => {
                Some(SiteMap::from_value(v).map_err(|e| bad(12, format!("header sites: {e}")))?)
            }
        };
        let frames = field("frames")?
            .as_u64()
            .ok_or_else(|| bad(12, "frames is not a count".into()))? as usize;
        let joints = header_joints(field("joints")?)?;
        if joints.is_empty() {
            return Err(bad(12, "no joints".into()));
        }
        let (clips, clip_of) = header_clips(field("clips")?, frames, bytes.len())?;
        if clip_of.len() != frames {
            return Err(bad(
                12,
                format!(
                    "the clips hold {} frames, the header says {frames}",
                    clip_of.len()
                ),
            ));
        }
        let jn = joints.len() * 4;
        let need = frames
            .checked_mul(FEATURES * 4 + ROOT_CHANNELS * 4 + jn * 2 + 1)
            .ok_or_else(|| bad(12, "frame count overflows".into()))?;
        if bytes.len() - body != need {
            return Err(bad(
                body,
                format!(
                    "{} bytes of arrays for {frames} frames of {} joints; expected {need}",
                    bytes.len() - body,
                    joints.len()
                ),
            ));
        }
        let mut o = body;
        let mut floats = |count: usize| -> Result<Vec<f32>> {
            let v: Vec<f32> = bytes[o..o + count * 4]
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                .collect();
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(bad(o + k * 4, "a value that is not finite".into()));
            }
            o += count * 4;
            Ok(v)
        };
        let features = floats(frames * FEATURES)?;
        let root = floats(frames * ROOT_CHANNELS)?;
        let rotations: Vec<i16> = bytes[o..o + frames * jn * 2]
            .chunks_exact(2)
            .map(|b| i16::from_le_bytes([b[0], b[1]]))
            .collect();
        o += frames * jn * 2;
        let contacts = bytes[o..o + frames].to_vec();
        if let Some(k) = contacts.iter().position(|&c| c > 3) {
            return Err(bad(
                o + k,
                format!("contact byte {} (expected 0–3)", contacts[k]),
            ));
        }
        if let Some(k) = rotations
            .chunks_exact(4)
            .position(|q| q.iter().all(|&v| v == 0))
        {
            return Err(bad(
                body + (frames * (FEATURES + ROOT_CHANNELS)) * 4 + k * 8,
                "a zero rotation".into(),
            ));
        }
        Ok(KnowledgeBase {
            rate_hz,
            mirrored,
            sites,
            joints,
            clips,
            clip_of,
            features,
            root,
            rotations,
            contacts,
        })
    }
}

/// The header's `joints`: name, parent (an earlier joint), `offset_m`.
fn header_joints(joints_json: &Value) -> Result<Vec<Joint>> {
    let bad = |offset: usize, detail: String| Error::Format { offset, detail };
    let mut joints = Vec::new();
    for (i, j) in joints_json
        .as_array()
        .ok_or_else(|| bad(12, "joints is not a list".into()))?
        .iter()
        .enumerate()
    {
        let name = j
            .get("name")
            .and_then(Value::as_str)
            .ok_or_else(|| bad(12, format!("joint {i} has no name")))?;
        let parent = match j.get("parent") {
            Some(Value::Null) | None => None,
            Some(p) => Some(p.as_u64().filter(|&p| (p as usize) < i).ok_or_else(|| {
                bad(
                    12,
                    format!("joint {i} ('{name}'): parent is not an earlier joint"),
                )
            })? as usize),
        };
        let o: Vec<f64> = j
            .get("offset_m")
            .and_then(Value::as_array)
            .map(|a| a.iter().filter_map(Value::as_f64).collect())
            .unwrap_or_default();
        let [x, y, z] = o[..] else {
            return Err(bad(
                12,
                format!("joint {i} ('{name}'): offset_m is not three numbers"),
            ));
        };
        joints.push(Joint::new(name, parent, Vector3::new(x, y, z)));
    }
    Ok(joints)
}

/// The header's `clips`, one after the other over the `frames` frames, and each frame's
/// clip.
fn header_clips(
    clips_json: &Value,
    frames: usize,
    byte_count: usize,
) -> Result<(Vec<ClipInfo>, Vec<u32>)> {
    let bad = |offset: usize, detail: String| Error::Format { offset, detail };
    let mut clips = Vec::new();
    let mut clip_of = Vec::with_capacity(frames.min(byte_count));
    for (i, c) in clips_json
        .as_array()
        .ok_or_else(|| bad(12, "clips is not a list".into()))?
        .iter()
        .enumerate()
    {
        let s = |k: &str| {
            c.get(k)
                .and_then(Value::as_u64)
                .ok_or_else(|| bad(12, format!("clip {i}: '{k}' is not a count")))
        };
        let (start, n) = (s("start")? as usize, s("frames")? as usize);
        if start != clip_of.len() || n == 0 {
            return Err(bad(
                12,
                format!(
                    "clip {i}: starts at frame {start} with {n} frames; expected to start at {}",
                    clip_of.len()
                ),
            ));
        }
        if clip_of.len() + n > frames || n > byte_count {
            return Err(bad(
                12,
                format!("clip {i}: {n} frames run past the {frames} the header declares"),
            ));
        }
        clip_of.extend(std::iter::repeat_n(i as u32, n));
        clips.push(ClipInfo {
            name: c
                .get("name")
                .and_then(Value::as_str)
                .unwrap_or("")
                .to_owned(),
            actor: c.get("actor").and_then(Value::as_str).map(str::to_owned),
            mirrored: c.get("mirrored").and_then(Value::as_bool).unwrap_or(false),
            start: start as u32,
            frames: n as u32,
        });
    }
    Ok((clips, clip_of))
}
