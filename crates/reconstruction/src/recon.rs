//! The reconstructor: per input frame, the K nearest base frames (kd-tree), the graph
//! update (OLNG, or GCCMR with the frame's reliable contacts), the I cheapest candidates,
//! and the synthesised pose. [`Reconstructor::push`] takes one frame and returns one
//! pose; [`reconstruct`] is the same loop over a whole recording, so the streaming and
//! batch results are the same by construction (and tested).

use crate::graph::{Graph, GraphParams};
use crate::index::FeatureIndex;
use crate::kb::KnowledgeBase;
use crate::sites::Setup;
use crate::synth::{check_output_skeleton, SynthParams, Synthesizer};
use crate::{Error, Result};
use fewimu_contacts::FootState;
use fewimu_kinematics::{Joint, Motion, Skeleton};
use std::sync::Arc;

/// Retrieval method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// Online lazy neighbourhood graph (Tautges et al. 2011): no contacts.
    Olng,
    /// Ground-contact constrained motion retrieval (§3.4.2).
    Gccmr,
}

impl Method {
    /// `"olng"` or `"gccmr"`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Olng => "olng",
            Method::Gccmr => "gccmr",
        }
    }

    /// Parses `olng` / `gccmr` (any case).
    pub fn parse(s: &str) -> Option<Method> {
        match s.to_ascii_lowercase().as_str() {
            "olng" => Some(Method::Olng),
            "gccmr" => Some(Method::Gccmr),
            _ => None,
        }
    }
}

/// Everything a reconstruction is run with; defaults are the dissertation's.
#[derive(Debug, Clone, PartialEq)]
pub struct ReconstructParams {
    /// Sensor setup (E).
    pub setup: Setup,
    /// Retrieval method (GCCMR).
    pub method: Method,
    /// Neighbours per frame; `None` scales with the base ([`default_k`]).
    pub k: Option<usize>,
    /// Graph window and time warping (M = 13).
    pub graph: GraphParams,
    /// Candidate poses for synthesis (I = 64).
    pub candidates: usize,
    /// Solver and energy weights.
    pub synth: SynthParams,
}

impl Default for ReconstructParams {
    fn default() -> Self {
        Self {
            setup: Setup::standard(),
            method: Method::Gccmr,
            k: None,
            graph: GraphParams::default(),
            candidates: 64,
            synth: SynthParams::default(),
        }
    }
}

/// K for a base of `frames` frames: the dissertation's K = 4096 at N ≈ 6·10⁵ (0.68 %),
/// scaled with N, at least 256 (small bases need a wider net to find coherent paths) and
/// at most the base.
pub fn default_k(frames: usize) -> usize {
    let k = (4096.0 * frames as f64 / 6.0e5).round() as usize;
    k.clamp(256, 4096).min(frames.max(1))
}

/// Milliseconds spent per stage, summed over the frames pushed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimes {
    /// Frames timed.
    pub frames: usize,
    /// Nearest-neighbour search.
    pub nn_ms: f64,
    /// Graph update and candidate selection.
    pub graph_ms: f64,
    /// Energy minimisation.
    pub synth_ms: f64,
}

impl StageTimes {
    /// Total milliseconds.
    pub fn total_ms(&self) -> f64 {
        self.nn_ms + self.graph_ms + self.synth_ms
    }
}

/// One reconstructed frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// `joints × 4` local rotations `x, y, z, w` (the root's includes the heading).
    pub rotations: Vec<f32>,
    /// Root position, metres (the heading frame of the first output frame).
    pub root_m: [f32; 3],
    /// Heading, radians.
    pub heading_rad: f32,
    /// The cheapest candidate's base frame.
    pub best_frame: u32,
    /// GCCMR only: the contact constraint dropped every node, so the frame was OLNG's.
    pub fallback: bool,
    /// Principal components of the local model.
    pub components: u32,
}

/// The streaming reconstructor.
#[derive(Debug)]
pub struct Reconstructor {
    kb: Arc<KnowledgeBase>,
    index: Arc<FeatureIndex>,
    params: ReconstructParams,
    k: usize,
    graph: Graph,
    synth: Synthesizer,
    nn: Vec<(u32, f32)>,
    cands: Vec<(u32, f32)>,
    frame: usize,
    times: StageTimes,
    fallbacks: usize,
}

/// The skeleton a motion's first frame shows (its translations as the offsets), rooted
/// at the pelvis as every clip is (`fewimu_kinematics::body::pelvis_rooted`): the output
/// skeleton of an evaluation.
pub fn skeleton_of(motion: &Motion) -> Result<Skeleton> {
    let m =
        fewimu_kinematics::body::pelvis_rooted(motion).map_err(crate::kin("output skeleton"))?;
    Skeleton::new(first_frame_joints(&m)).map_err(crate::kin("output skeleton"))
}

/// The joints of `motion`'s skeleton with the first frame's translations as the offsets
/// (the root's offset kept).
pub(crate) fn first_frame_joints(motion: &Motion) -> Vec<Joint> {
    motion
        .skeleton
        .joints()
        .iter()
        .enumerate()
        .map(|(j, joint)| {
            let mut out = joint.clone();
            if joint.parent.is_some() && motion.frames() > 0 {
                out.offset_in_parent_m = motion.translation(0, j);
            }
            out
        })
        .collect()
}

impl Reconstructor {
    /// A reconstructor over `kb` and its kd-tree `index` (built for `params.setup`),
    /// posing `skeleton` (the base's joint layout; the user's, or the base's own).
    pub fn new(
        kb: Arc<KnowledgeBase>,
        index: Arc<FeatureIndex>,
        skeleton: &Skeleton,
        params: ReconstructParams,
    ) -> Result<Self> {
        if index.setup() != &params.setup {
            return Err(Error::BadSetup(format!(
                "{} (the kd-tree was built for {})",
                params.setup.label(),
                index.setup().label()
            )));
        }
        if index.frames() != kb.frames() {
            return Err(Error::Base(format!(
                "the kd-tree indexes {} frames, the base has {}",
                index.frames(),
                kb.frames()
            )));
        }
        if !(1..=4096).contains(&params.candidates) {
            return Err(Error::OutOfRange {
                name: "candidates (I)",
                value: params.candidates.to_string(),
                expected: "1 to 4096 (the dissertation uses 64)",
            });
        }
        let k = params.k.unwrap_or_else(|| default_k(kb.frames()));
        if k == 0 || k > 65_536 {
            return Err(Error::OutOfRange {
                name: "K",
                value: k.to_string(),
                expected: "1 to 65536 neighbours",
            });
        }
        check_output_skeleton(&kb, skeleton, &params.setup)?;
        let graph = Graph::new(params.graph, kb.frames())?;
        let synth = Synthesizer::new(
            skeleton,
            &params.setup,
            kb.rate_hz(),
            params.synth,
            kb.sites(),
        )?;
        let k = k.min(kb.frames());
        Ok(Reconstructor {
            kb,
            index,
            k,
            params,
            graph,
            synth,
            nn: Vec::new(),
            cands: Vec::new(),
            frame: 0,
            times: StageTimes::default(),
            fallbacks: 0,
        })
    }

    /// The base.
    pub fn kb(&self) -> &KnowledgeBase {
        &self.kb
    }

    /// Frames pushed.
    pub fn frames(&self) -> usize {
        self.frame
    }

    /// K in use.
    pub fn k(&self) -> usize {
        self.k
    }

    /// The parameters.
    pub fn params(&self) -> &ReconstructParams {
        &self.params
    }

    /// Frames the contact constraint had to skip (GCCMR).
    pub fn fallbacks(&self) -> usize {
        self.fallbacks
    }

    /// Stage times so far (only [`push_timed`](Self::push_timed) adds to them).
    pub fn times(&self) -> StageTimes {
        self.times
    }

    /// One frame: `acc_mps2` holds 3 accelerations (m/s², sensor frame) per site of the
    /// setup, in site order; `contacts` the input's state per foot (left, right).
    pub fn push(&mut self, acc_mps2: &[f32], contacts: [FootState; 2]) -> Result<Output> {
        self.push_timed(acc_mps2, contacts, &mut || 0.0)
    }

    /// [`push`](Self::push), adding each stage's time by `clock` (milliseconds).
    pub fn push_timed(
        &mut self,
        acc_mps2: &[f32],
        contacts: [FootState; 2],
        clock: &mut dyn FnMut() -> f64,
    ) -> Result<Output> {
        let d = self.params.setup.dims();
        if acc_mps2.len() != d {
            return Err(Error::BadInput {
                frame: self.frame,
                detail: format!(
                    "{} values; setup {} needs {d} (3 per sensor)",
                    acc_mps2.len(),
                    self.params.setup.label()
                ),
            });
        }
        if let Some(i) = acc_mps2.iter().position(|v| !v.is_finite()) {
            return Err(Error::BadInput {
                frame: self.frame,
                detail: format!(
                    "value {i} ({} axis {}) is {}",
                    self.params.setup.sites[i / 3].name(),
                    ["x", "y", "z"][i % 3],
                    acc_mps2[i]
                ),
            });
        }
        let t0 = clock();
        self.index.nearest(acc_mps2, self.k, &mut self.nn);
        let t1 = clock();
        let wanted = match self.params.method {
            Method::Olng => [None, None],
            Method::Gccmr => contacts.map(|c| match c {
                FootState::Contact => Some(true),
                FootState::NoContact => Some(false),
                FootState::Unreliable => None,
            }),
        };
        self.graph.update(&self.kb, &self.nn, wanted);
        self.graph
            .candidates(self.params.candidates, &mut self.cands);
        let t2 = clock();
        let scale = self.graph.best_sum();
        let pose = self.synth.solve(&self.kb, &self.cands, scale, acc_mps2)?;
        let t3 = clock();
        self.times.frames += 1;
        self.times.nn_ms += t1 - t0;
        self.times.graph_ms += t2 - t1;
        self.times.synth_ms += t3 - t2;
        let fallback = self.graph.fallback();
        self.fallbacks += usize::from(fallback);
        self.frame += 1;
        let mut rotations = Vec::with_capacity(pose.rotations.len() * 4);
        for q in &pose.rotations {
            let c = q.quaternion();
            rotations.extend([c.i as f32, c.j as f32, c.k as f32, c.w as f32]);
        }
        Ok(Output {
            rotations,
            root_m: [
                pose.root_m.x as f32,
                pose.root_m.y as f32,
                pose.root_m.z as f32,
            ],
            heading_rad: pose.heading_rad as f32,
            best_frame: self.cands.first().map_or(0, |c| c.0),
            fallback,
            components: pose.components as u32,
        })
    }
}

/// The batch run: every frame of `acc_mps2` (`frames × dims`) with its `contacts`
/// through one [`Reconstructor`].
pub fn reconstruct(
    kb: Arc<KnowledgeBase>,
    index: Arc<FeatureIndex>,
    skeleton: &Skeleton,
    params: ReconstructParams,
    acc_mps2: &[f32],
    contacts: &[[FootState; 2]],
) -> Result<Vec<Output>> {
    let d = params.setup.dims();
    if acc_mps2.len() % d != 0 || acc_mps2.len() / d != contacts.len() {
        return Err(Error::BadInput {
            frame: 0,
            detail: format!(
                "{} values and {} contact frames; setup {} needs {d} values per frame and one contact pair per frame",
                acc_mps2.len(),
                contacts.len(),
                params.setup.label()
            ),
        });
    }
    let mut r = Reconstructor::new(kb, index, skeleton, params)?;
    acc_mps2
        .chunks_exact(d)
        .zip(contacts)
        .map(|(a, c)| r.push(a, *c))
        .collect()
}
