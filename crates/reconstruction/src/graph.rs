//! The online lazy neighbourhood graph (OLNG; Tautges et al. 2011) and its
//! ground-contact constraint (GCCMR, dissertation §3.4.2).
//!
//! At every input frame t the K nearest knowledge-base frames of the readings become the
//! graph's new nodes. A node at base frame `i` continues a node of frame t−1 at base frame
//! `i − s` of the **same clip** for a step `s` in `min_step..=max_step` (time warping:
//! 0 holds a pose, 2–3 play the clip faster); it takes the predecessor with the cheapest
//! path. A path's cost is the sum of its nodes' feature distances over the last `M`
//! frames; a path shorter than `M` pays the frame's largest neighbour distance (the
//! K-th) for each missing frame, so a temporally coherent path beats a lone close match.
//! The nodes with the cheapest paths are the candidate poses.
//!
//! GCCMR: where the input's contact state of a foot is reliable, every new node whose
//! base frame has the other state for that foot is dropped before it joins the graph,
//! whatever its cost. If that would drop every node, the frame is handled as by OLNG and
//! counted ([`Graph::fallback`]).
//!
//! Each node keeps its path's last `M` distances in a ring indexed by `t mod M` (zero
//! outside the path), so the window sum is exact and never drifts.

use crate::kb::KnowledgeBase;
use crate::{Error, Result};

/// Parameters of the graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GraphParams {
    /// Window length M in frames (13).
    pub window: usize,
    /// Smallest index step between consecutive nodes of a path (0: a pose may hold).
    pub min_step: usize,
    /// Largest index step (3: up to 3× the clip's speed).
    pub max_step: usize,
}

impl Default for GraphParams {
    fn default() -> Self {
        Self {
            window: 13,
            min_step: 0,
            max_step: 3,
        }
    }
}

impl GraphParams {
    /// Checks the ranges.
    pub fn check(&self) -> Result<ValidGraphParams> {
        if !(1..=200).contains(&self.window) {
            return Err(Error::OutOfRange {
                name: "window (M)",
                value: self.window.to_string(),
                expected: "1 to 200 frames (the dissertation uses 13)",
            });
        }
        if self.min_step > self.max_step || self.max_step > 10 {
            return Err(Error::OutOfRange {
                name: "max_step",
                value: format!("{}..={}", self.min_step, self.max_step),
                expected: "min_step ≤ max_step ≤ 10",
            });
        }
        Ok(ValidGraphParams(*self))
    }
}

fewimu_signal::valid_params!(
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    ValidGraphParams(GraphParams)
);

/// A node of the graph at the latest frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// Base frame.
    pub frame: u32,
    /// Feature distance at this frame.
    pub dist: f32,
    /// Sum of the path's distances over the window.
    pub sum: f32,
    /// Path length, capped at M.
    pub len: u32,
    /// Index of the predecessor in the previous frame's nodes, or `u32::MAX`.
    pub pred: u32,
}

const NONE: u32 = u32::MAX;

/// The graph's state between frames.
#[derive(Debug, Clone)]
pub struct Graph {
    params: ValidGraphParams,
    t: u32,
    prev: Vec<Node>,
    cur: Vec<Node>,
    ring_prev: Vec<f32>,
    ring_cur: Vec<f32>,
    stamp: Vec<u32>,
    slot: Vec<u32>,
    pad_prev: f32,
    pad: f32,
    fallback: bool,
    order: Vec<u32>,
}

impl Graph {
    /// An empty graph over a base of `frames` frames.
    pub fn new(params: GraphParams, frames: usize) -> Result<Graph> {
        let params = params.check()?;
        Ok(Graph {
            params,
            t: 0,
            prev: Vec::new(),
            cur: Vec::new(),
            ring_prev: Vec::new(),
            ring_cur: Vec::new(),
            stamp: vec![0; frames],
            slot: vec![0; frames],
            pad_prev: 0.0,
            pad: 0.0,
            fallback: false,
            order: Vec::new(),
        })
    }

    /// Frames pushed so far.
    pub fn frames(&self) -> usize {
        self.t as usize
    }

    /// Whether the constraint dropped every node at the last frame, so it was skipped.
    pub fn fallback(&self) -> bool {
        self.fallback
    }

    /// The nodes of the last frame.
    pub fn nodes(&self) -> &[Node] {
        &self.cur
    }

    /// A node's path cost with the padding of missing frames.
    pub fn score(&self, n: &Node) -> f32 {
        n.sum + (self.params.window as u32 - n.len) as f32 * self.pad
    }

    /// Adds frame t: `neighbours` are `(base frame, distance)`; `contacts` the input's
    /// reliable contact state per foot (`None`: unreliable, or OLNG).
    pub fn update(
        &mut self,
        kb: &KnowledgeBase,
        neighbours: &[(u32, f32)],
        contacts: [Option<bool>; 2],
    ) {
        let m = self.params.window;
        std::mem::swap(&mut self.prev, &mut self.cur);
        std::mem::swap(&mut self.ring_prev, &mut self.ring_cur);
        self.pad_prev = self.pad;
        self.cur.clear();
        self.ring_cur.clear();
        let t = self.t;
        let slot_t = t as usize % m;
        let agrees = |f: u32| {
            let c = kb.contacts(f as usize);
            contacts
                .iter()
                .zip(c)
                .all(|(want, has)| want.is_none_or(|w| w == has))
        };
        let constrained = contacts.iter().any(Option::is_some);
        let any_agree = constrained && neighbours.iter().any(|&(f, _)| agrees(f));
        self.fallback = constrained && !any_agree;
        let filter = constrained && any_agree;
        self.pad = neighbours
            .iter()
            .filter(|&&(f, _)| !filter || agrees(f))
            .map(|&(_, d)| d)
            .fold(0.0f32, f32::max);
        let clip_of = kb.clip_of();
        for &(f, d) in neighbours {
            if filter && !agrees(f) {
                continue;
            }
            // The cheapest predecessor among the previous frame's nodes.
            let mut best = NONE;
            let mut best_score = f32::INFINITY;
            for s in self.params.min_step..=self.params.max_step {
                let Some(pf) = (f as usize).checked_sub(s) else {
                    break;
                };
                if clip_of[pf] != clip_of[f as usize] {
                    break;
                }
                if t > 0 && self.stamp[pf] == t {
                    let k = self.slot[pf];
                    let p = &self.prev[k as usize];
                    let score = p.sum + (m as u32 - p.len) as f32 * self.pad_prev;
                    if score < best_score {
                        best_score = score;
                        best = k;
                    }
                }
            }
            let base = self.ring_cur.len();
            let (len, pred) = if best == NONE {
                self.ring_cur.extend(std::iter::repeat_n(0.0, m));
                (1, NONE)
            } else {
                let p = self.prev[best as usize];
                let r = best as usize * m;
                self.ring_cur.extend_from_slice(&self.ring_prev[r..r + m]);
                ((p.len + 1).min(m as u32), best)
            };
            self.ring_cur[base + slot_t] = d;
            let sum = self.ring_cur[base..base + m].iter().sum();
            self.cur.push(Node {
                frame: f,
                dist: d,
                sum,
                len,
                pred,
            });
        }
        // Stamp after all predecessors are found (a node's own frame may also be a
        // predecessor of another new node with step 0).
        for (k, n) in self.cur.iter().enumerate() {
            self.stamp[n.frame as usize] = t + 1;
            self.slot[n.frame as usize] = k as u32;
        }
        self.t += 1;
    }

    /// The path sum without padding of the cheapest node of the last frame (0 if none).
    pub fn best_sum(&self) -> f32 {
        self.cur
            .iter()
            .min_by(|a, b| {
                self.score(a)
                    .total_cmp(&self.score(b))
                    .then(a.frame.cmp(&b.frame))
            })
            .map_or(0.0, |n| n.sum)
    }

    /// The `count` cheapest nodes of the last frame, cheapest first, as
    /// `(base frame, path cost)`.
    pub fn candidates(&mut self, count: usize, out: &mut Vec<(u32, f32)>) {
        self.order.clear();
        self.order.extend(0..self.cur.len() as u32);
        let cur = &self.cur;
        let (m, pad) = (self.params.window as u32, self.pad);
        let score = |k: &u32| {
            let n = &cur[*k as usize];
            n.sum + (m - n.len) as f32 * pad
        };
        let count = count.min(self.order.len());
        if count > 0 && count < self.order.len() {
            self.order.select_nth_unstable_by(count - 1, |a, b| {
                score(a).total_cmp(&score(b)).then(a.cmp(b))
            });
            self.order.truncate(count);
        }
        self.order.sort_unstable_by(|a, b| {
            score(a)
                .total_cmp(&score(b))
                .then(cur[*a as usize].frame.cmp(&cur[*b as usize].frame))
        });
        out.clear();
        out.extend(
            self.order
                .iter()
                .map(|&k| (cur[k as usize].frame, score(&k))),
        );
    }
}
