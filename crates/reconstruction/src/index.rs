//! The kd-tree over a setup's per-frame feature vectors (kiddo's `ImmutableKdTree`,
//! squared Euclidean distance), one const-generic tree per feature width (3 per site).

use crate::kb::KnowledgeBase;
use crate::sites::Setup;
use crate::{Error, Result};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use std::num::NonZero;

enum Tree {
    D3(ImmutableKdTree<f32, 3>),
    D6(ImmutableKdTree<f32, 6>),
    D9(ImmutableKdTree<f32, 9>),
    D12(ImmutableKdTree<f32, 12>),
    D15(ImmutableKdTree<f32, 15>),
}

/// A kd-tree over one setup's features of a knowledge base.
pub struct FeatureIndex {
    setup: Setup,
    frames: usize,
    tree: Tree,
}

impl std::fmt::Debug for FeatureIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FeatureIndex")
            .field("setup", &self.setup.label())
            .field("frames", &self.frames)
            .finish()
    }
}

fn points<const D: usize>(flat: &[f32]) -> Vec<[f32; D]> {
    flat.chunks_exact(D)
        .map(|c| {
            let mut p = [0.0; D];
            p.copy_from_slice(c);
            p
        })
        .collect()
}

fn query<const D: usize>(
    tree: &ImmutableKdTree<f32, D>,
    q: &[f32],
    k: NonZero<usize>,
    out: &mut Vec<(u32, f32)>,
) {
    let mut p = [0.0; D];
    p.copy_from_slice(q);
    out.clear();
    out.extend(
        tree.nearest_n_within::<SquaredEuclidean>(&p, f32::INFINITY, k, false)
            .into_iter()
            .map(|n| (n.item as u32, n.distance.sqrt())),
    );
}

impl FeatureIndex {
    /// Builds the tree of `setup` over `kb`.
    pub fn build(kb: &KnowledgeBase, setup: &Setup) -> Result<FeatureIndex> {
        if kb.frames() == 0 {
            return Err(Error::Base("the base has no frames".into()));
        }
        if kb.frames() > u32::MAX as usize {
            return Err(Error::Base(format!("{} frames; at most 2^32", kb.frames())));
        }
        let flat = kb.setup_features(setup);
        let tree = match setup.dims() {
            3 => Tree::D3(ImmutableKdTree::new_from_slice(&points::<3>(&flat))),
            6 => Tree::D6(ImmutableKdTree::new_from_slice(&points::<6>(&flat))),
            9 => Tree::D9(ImmutableKdTree::new_from_slice(&points::<9>(&flat))),
            12 => Tree::D12(ImmutableKdTree::new_from_slice(&points::<12>(&flat))),
            15 => Tree::D15(ImmutableKdTree::new_from_slice(&points::<15>(&flat))),
            d => return Err(Error::BadSetup(format!("{} ({d} features)", setup.label()))),
        };
        Ok(FeatureIndex {
            setup: setup.clone(),
            frames: kb.frames(),
            tree,
        })
    }

    /// The setup.
    pub fn setup(&self) -> &Setup {
        &self.setup
    }

    /// Frames indexed.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The `k` nearest frames to `q` (`setup.dims()` values) as `(frame, distance)`,
    /// in no particular order; `k` is capped at the base size.
    pub fn nearest(&self, q: &[f32], k: usize, out: &mut Vec<(u32, f32)>) {
        let k = NonZero::new(k.clamp(1, self.frames)).unwrap_or(NonZero::<usize>::MIN);
        match &self.tree {
            Tree::D3(t) => query(t, q, k, out),
            Tree::D6(t) => query(t, q, k, out),
            Tree::D9(t) => query(t, q, k, out),
            Tree::D12(t) => query(t, q, k, out),
            Tree::D15(t) => query(t, q, k, out),
        }
    }
}
