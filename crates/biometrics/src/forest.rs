//! Random forests (§4.2.8): classifiers and regressors on linfa's traits and datasets.
//!
//! linfa-ensemble 0.8.1 cannot stand in (classification only, features drawn once per
//! tree, one tree by default, no forest importance), so the forest is implemented here
//! once, on [`linfa::traits::Fit`] and [`linfa::traits::PredictInplace`] over
//! [`linfa::DatasetBase`]:
//!
//! * every tree is grown on a bootstrap sample of the rows (drawn with replacement, kept
//!   as per-row counts, as scikit-learn does) with its own generator, seeded from the
//!   forest's seed and the tree's index, so a forest is the same on every platform and
//!   however many threads grow it;
//! * at every node `max_features` (7) features are drawn without replacement, and the
//!   best split of each is searched; a feature found constant in the node does not count,
//!   so the search goes on until 7 usable features are seen or none is left
//!   (scikit-learn counts constant features among the 7 unless all were constant; on the
//!   Voisard sets the two rules give the same figures within 0.05 cm / 0.05 years);
//! * the best split minimises the weighted Gini impurity (classifier) or the weighted
//!   squared error (regressor) of the children; nodes split until they are pure or hold
//!   fewer than `min_samples_split` (2) distinct rows — unlimited depth by default;
//! * split thresholds lie halfway between neighbouring values. Values are first ranked
//!   into at most `max_bins` (256) bins per feature by quantiles; a feature with no more
//!   distinct values than that keeps every threshold (exactly scikit-learn's search),
//!   otherwise the candidate thresholds are the bin edges. Per node, the split of a
//!   feature is found from a histogram of its bins or, for nodes much smaller than the
//!   number of bins, by sorting the node's bins — the same split either way;
//! * the importance of a feature is its impurity decrease summed over the tree's nodes,
//!   normalised to 1 per tree, averaged over the trees, in percent ("mean decrease in
//!   impurity", scikit-learn's `feature_importances_`);
//! * a classifier predicts the class of highest mean leaf probability over the trees
//!   (soft voting, scikit-learn's rule); a regressor the mean of the leaf means.

use linfa::dataset::{AsTargets, DatasetBase};
use linfa::traits::{Fit, PredictInplace};
use ndarray::{Array1, ArrayBase, ArrayView2, Data, Ix1, Ix2};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::error::{Error, Result};

/// The forest's hyper-parameters; the defaults are the dissertation's (§4.2.8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForestParams {
    /// Number of trees (400).
    pub trees: usize,
    /// Features drawn at every split (7).
    pub max_features: usize,
    /// Largest depth, `None` for unlimited (the default).
    pub max_depth: Option<usize>,
    /// A node with fewer distinct rows than this is a leaf (2).
    pub min_samples_split: usize,
    /// Grow each tree on a bootstrap sample (true).
    pub bootstrap: bool,
    /// Draw the bootstrap sample by group (subject) rather than by row, when the fit is
    /// given groups ([`ClassifierParams::fit_grouped`]): as many groups as there are,
    /// with replacement, each drawn group's rows all counted once per draw (false).
    pub group_bootstrap: bool,
    /// Bins per feature (256, at most 65,536).
    pub max_bins: usize,
    /// Seed of the generator (0).
    pub seed: u64,
    /// Threads that grow trees natively (1); the result does not depend on it.
    pub threads: usize,
}

impl Default for ForestParams {
    fn default() -> Self {
        Self {
            trees: 400,
            max_features: 7,
            max_depth: None,
            min_samples_split: 2,
            bootstrap: true,
            group_bootstrap: false,
            max_bins: 256,
            seed: 0,
            threads: 1,
        }
    }
}

impl ForestParams {
    fn check(&self, n_features: usize) -> Result<()> {
        let bad = |name, value: usize, expected| {
            Err(Error::OutOfRange {
                name,
                value: value as f64,
                expected,
            })
        };
        if self.trees == 0 {
            return bad("trees", 0, "at least 1");
        }
        if self.max_features == 0 {
            return bad("max_features", 0, "at least 1");
        }
        if self.min_samples_split < 2 {
            return bad("min_samples_split", self.min_samples_split, "at least 2");
        }
        if !(2..=65_536).contains(&self.max_bins) {
            return bad("max_bins", self.max_bins, "2 to 65536");
        }
        if n_features == 0 {
            return bad("features", 0, "at least 1 column");
        }
        Ok(())
    }

    /// Parameters of a classifier with these hyper-parameters.
    pub fn classifier(self) -> ClassifierParams {
        ClassifierParams(self)
    }

    /// Parameters of a regressor with these hyper-parameters.
    pub fn regressor(self) -> RegressorParams {
        RegressorParams(self)
    }
}

/// A [`ForestParams`] that fits a [`RandomForest`] classifier with linfa's `Fit`
/// (targets: class indices `0 … k−1`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ClassifierParams(pub ForestParams);

/// A [`ForestParams`] that fits a [`RandomForest`] regressor with linfa's `Fit`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RegressorParams(pub ForestParams);

/// What a forest predicts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Classes `0 … classes−1`.
    Classifier {
        /// Number of classes.
        classes: usize,
    },
    /// A real value.
    Regressor,
}

impl Kind {
    fn values_per_leaf(self) -> usize {
        match self {
            Kind::Classifier { classes } => classes,
            Kind::Regressor => 1,
        }
    }
}

/// Marks a leaf in [`Node::feature`].
pub const LEAF: u32 = u32::MAX;

/// One node of a tree: 16 bytes, so a step down the tree reads one cache line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// A split's threshold (`x ≤ threshold` goes left); 0 for a leaf.
    pub threshold: f64,
    /// The feature split on, or [`LEAF`].
    pub feature: u32,
    /// A split's right child (the left child is the next node), or a leaf's index into
    /// the leaf values.
    pub next: u32,
}

/// A trained forest, stored flat: the trees' nodes in pre-order one after the other, so a
/// split's left child is the next node.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomForest {
    /// Classifier or regressor.
    pub kind: Kind,
    /// Number of feature columns.
    pub features: usize,
    /// Every tree's nodes, tree after tree, each in pre-order.
    pub nodes: Vec<Node>,
    /// First node of each tree.
    pub roots: Vec<u32>,
    /// Per leaf: the class probabilities (classifier) or the mean (regressor).
    pub leaf_values: Vec<f32>,
    /// Impurity-based importance of each feature, percent (sums to 100, or all 0 when no
    /// tree split).
    pub importance_pct: Vec<f64>,
}

/// The training rows binned per feature, column-major.
struct Binned {
    rows: usize,
    /// `bins[c * rows + r]`.
    bins: Vec<u16>,
    /// Per column: the number of bins.
    counts: Vec<usize>,
    /// Per column: the threshold above each bin (between it and the next).
    edges: Vec<Vec<f64>>,
}

fn bin_columns(x: &ArrayView2<f64>, max_bins: usize) -> Binned {
    let (rows, cols) = x.dim();
    let mut bins = vec![0u16; rows * cols];
    let mut counts = Vec::with_capacity(cols);
    let mut edges = Vec::with_capacity(cols);
    let mut order: Vec<usize> = Vec::with_capacity(rows);
    for c in 0..cols {
        let col = x.column(c);
        order.clear();
        order.extend(0..rows);
        order.sort_by(|&a, &b| col[a].total_cmp(&col[b]));
        let distinct = 1 + order.windows(2).filter(|w| col[w[0]] != col[w[1]]).count();
        let mut e = Vec::new();
        let mut bin = 0usize;
        let mut i = 0;
        while i < rows {
            // The run of equal values starting at i.
            let mut j = i + 1;
            while j < rows && col[order[j]] == col[order[i]] {
                j += 1;
            }
            for &r in &order[i..j] {
                bins[c * rows + r] = bin as u16;
            }
            if j < rows {
                let close = distinct <= max_bins
                    || j * max_bins >= (bin + 1) * rows
                    || rows - j < max_bins - bin;
                if close && bin + 1 < max_bins {
                    let (lo, hi) = (col[order[j - 1]], col[order[j]]);
                    let mid = lo + (hi - lo) / 2.0;
                    // Halfway, or the lower value when halfway rounds up to the upper.
                    e.push(if mid < hi { mid } else { lo });
                    bin += 1;
                }
            }
            i = j;
        }
        counts.push(bin + 1);
        edges.push(e);
    }
    Binned {
        rows,
        bins,
        counts,
        edges,
    }
}

/// Most classes a classifier takes (statistics live on the stack).
pub const MAX_CLASSES: usize = 16;
const MAX_WIDTH: usize = MAX_CLASSES;

/// The training targets.
enum Targets<'a> {
    Classes { y: &'a [usize], classes: usize },
    Values(&'a [f64]),
}

impl Targets<'_> {
    /// Statistics per row: class one-hot or (value) — `width` numbers.
    fn width(&self) -> usize {
        match self {
            Targets::Classes { classes, .. } => *classes,
            Targets::Values(_) => 2,
        }
    }
}

/// A node's impurity × weight from its statistics (class weights, or weight and sum and
/// sum of squares packed as `[w, s, ss]` for regression).
fn node_score(stats: &[f64], targets: &Targets) -> f64 {
    // The quantity the children maximise: Σ_j c_j² / W (Gini) or S² / W (squared error).
    match targets {
        Targets::Classes { .. } => {
            let w: f64 = stats.iter().sum();
            if w > 0.0 {
                stats.iter().map(|c| c * c).sum::<f64>() / w
            } else {
                0.0
            }
        }
        Targets::Values(_) => {
            if stats[0] > 0.0 {
                stats[1] * stats[1] / stats[0]
            } else {
                0.0
            }
        }
    }
}

/// The children's [`node_score`] sum for a split with `left` statistics out of `total`.
fn split_score(left: &[f64], total: &[f64], targets: &Targets) -> f64 {
    match targets {
        Targets::Classes { .. } => {
            let (mut wl, mut wr, mut l2, mut r2) = (0.0, 0.0, 0.0, 0.0);
            for (l, t) in left.iter().zip(total) {
                let r = t - l;
                wl += l;
                wr += r;
                l2 += l * l;
                r2 += r * r;
            }
            if wl > 0.0 && wr > 0.0 {
                l2 / wl + r2 / wr
            } else {
                f64::NEG_INFINITY
            }
        }
        Targets::Values(_) => {
            let (wl, sl) = (left[0], left[1]);
            let (wr, sr) = (total[0] - wl, total[1] - sl);
            if wl > 0.0 && wr > 0.0 {
                sl * sl / wl + sr * sr / wr
            } else {
                f64::NEG_INFINITY
            }
        }
    }
}

struct Split {
    feature: usize,
    bin: usize,
    score: f64,
}

struct Grower<'a> {
    data: &'a Binned,
    targets: &'a Targets<'a>,
    params: &'a ForestParams,
    kind: Kind,
    /// Bootstrap count of every row.
    weight: Vec<f64>,
    // Scratch.
    hist: Vec<f64>,
    pairs: Vec<(u16, u32)>,
    total: Vec<f64>,
    features: Vec<usize>,
    // Output.
    nodes: Vec<Node>,
    leaf_values: Vec<f32>,
    importance: Vec<f64>,
}

impl Grower<'_> {
    fn add_row(&self, stats: &mut [f64], r: usize) {
        let w = self.weight[r];
        match self.targets {
            Targets::Classes { y, .. } => stats[y[r]] += w,
            Targets::Values(y) => {
                stats[0] += w;
                stats[1] += w * y[r];
            }
        }
    }

    /// Impurity (Gini, or variance) × weight of a node with these statistics and rows.
    fn impurity_weighted(&self, stats: &[f64], rows: &[u32]) -> f64 {
        match self.targets {
            Targets::Classes { .. } => {
                let w: f64 = stats.iter().sum();
                w - node_score(stats, self.targets)
            }
            Targets::Values(y) => {
                let ss: f64 = rows
                    .iter()
                    .map(|&r| self.weight[r as usize] * y[r as usize] * y[r as usize])
                    .sum();
                (ss - node_score(stats, self.targets)).max(0.0)
            }
        }
    }

    /// The best split of `feature` over `rows`, if the feature is not constant there.
    /// Returns `None` for a constant feature, `Some(None)` when no split improves.
    fn best_of(&mut self, feature: usize, rows: &[u32], parent: f64) -> Option<Option<Split>> {
        let width = self.targets.width();
        let n_bins = self.data.counts[feature];
        let col = &self.data.bins[feature * self.data.rows..(feature + 1) * self.data.rows];
        let n = rows.len();
        let targets = self.targets;
        let total = &self.total[..width];
        let mut best: Option<Split> = None;
        let mut consider = |left: &[f64], bin: usize| {
            let score = split_score(left, total, targets);
            if score > parent + 1e-12 * parent.abs().max(1.0)
                && best.as_ref().is_none_or(|b| score > b.score)
            {
                best = Some(Split {
                    feature,
                    bin,
                    score,
                });
            }
        };
        if n * 8 < n_bins {
            // Few rows, many bins: sort the rows by bin.
            self.pairs.clear();
            self.pairs
                .extend(rows.iter().map(|&r| (col[r as usize], r)));
            self.pairs.sort_unstable_by_key(|p| p.0);
            if self.pairs[0].0 == self.pairs[n - 1].0 {
                return None;
            }
            let mut buf = [0.0; MAX_WIDTH];
            let left = &mut buf[..width];
            for i in 0..n - 1 {
                let (b, r) = self.pairs[i];
                self.add_row(left, r as usize);
                if self.pairs[i + 1].0 != b {
                    consider(left, b as usize);
                }
            }
        } else {
            let hist = &mut self.hist[..n_bins * width];
            hist.iter_mut().for_each(|v| *v = 0.0);
            let (mut lo, mut hi) = (u16::MAX, 0u16);
            match self.targets {
                Targets::Classes { y, .. } => {
                    for &r in rows {
                        let b = col[r as usize];
                        lo = lo.min(b);
                        hi = hi.max(b);
                        hist[b as usize * width + y[r as usize]] += self.weight[r as usize];
                    }
                }
                Targets::Values(y) => {
                    for &r in rows {
                        let b = col[r as usize];
                        lo = lo.min(b);
                        hi = hi.max(b);
                        let w = self.weight[r as usize];
                        hist[b as usize * 2] += w;
                        hist[b as usize * 2 + 1] += w * y[r as usize];
                    }
                }
            }
            if lo == hi {
                return None;
            }
            let mut buf = [0.0; MAX_WIDTH];
            let left = &mut buf[..width];
            for b in lo as usize..hi as usize {
                let h = &hist[b * width..(b + 1) * width];
                if h.iter().all(|&v| v == 0.0) {
                    continue;
                }
                for (l, v) in left.iter_mut().zip(h) {
                    *l += v;
                }
                consider(left, b);
            }
        }
        Some(best)
    }

    fn leaf(&mut self, stats: &[f64]) {
        self.nodes.push(Node {
            threshold: 0.0,
            feature: LEAF,
            next: (self.leaf_values.len() / self.kind.values_per_leaf()) as u32,
        });
        match self.targets {
            Targets::Classes { .. } => {
                let w: f64 = stats.iter().sum();
                self.leaf_values
                    .extend(stats.iter().map(|c| (c / w.max(f64::MIN_POSITIVE)) as f32));
            }
            Targets::Values(_) => self
                .leaf_values
                .push((stats[1] / stats[0].max(f64::MIN_POSITIVE)) as f32),
        }
    }

    fn grow(&mut self, rows: &mut [u32], rng: &mut Xoshiro256PlusPlus) -> u32 {
        let root = self.nodes.len() as u32;
        let width = self.targets.width();
        let n_features = self.data.counts.len();
        // (rows range, depth, parent to patch with the right child's index)
        let mut stack: Vec<(usize, usize, usize, Option<usize>)> = vec![(0, rows.len(), 0, None)];
        let mut tree_importance = vec![0.0; n_features];
        while let Some((lo, hi, depth, parent)) = stack.pop() {
            let idx = self.nodes.len();
            if let Some(p) = parent {
                self.nodes[p].next = idx as u32;
            }
            let node = &mut rows[lo..hi];
            let mut buf = [0.0; MAX_WIDTH];
            let stats = &mut buf[..width];
            for &r in node.iter() {
                self.add_row(stats, r as usize);
            }
            let impurity = self.impurity_weighted(stats, node);
            let depth_ok = self.params.max_depth.is_none_or(|d| depth < d);
            if node.len() < self.params.min_samples_split || !depth_ok || impurity <= 1e-12 {
                self.leaf(stats);
                continue;
            }
            self.total[..width].copy_from_slice(stats);
            let parent_score = node_score(stats, self.targets);
            // Draw features without replacement until max_features usable ones are seen.
            self.features.clear();
            self.features.extend(0..n_features);
            let mut best: Option<Split> = None;
            let mut usable = 0;
            let mut remaining = n_features;
            while remaining > 0 && usable < self.params.max_features {
                let k = rng.gen_range(0..remaining);
                remaining -= 1;
                self.features.swap(k, remaining);
                let f = self.features[remaining];
                if let Some(s) = self.best_of(f, node, parent_score) {
                    usable += 1;
                    if let Some(s) = s {
                        if best.as_ref().is_none_or(|b| s.score > b.score) {
                            best = Some(s);
                        }
                    }
                }
            }
            let Some(split) = best else {
                self.leaf(stats);
                continue;
            };
            // Partition: bins ≤ split.bin to the left.
            let col = &self.data.bins
                [split.feature * self.data.rows..(split.feature + 1) * self.data.rows];
            let mut m = 0;
            for i in 0..node.len() {
                if col[node[i] as usize] as usize <= split.bin {
                    node.swap(i, m);
                    m += 1;
                }
            }
            tree_importance[split.feature] += split.score - parent_score;
            self.nodes.push(Node {
                threshold: self.data.edges[split.feature][split.bin],
                feature: split.feature as u32,
                next: 0,
            });
            stack.push((lo + m, hi, depth + 1, Some(idx)));
            stack.push((lo, lo + m, depth + 1, None));
        }
        let sum: f64 = tree_importance.iter().sum();
        if sum > 0.0 {
            for (a, t) in self.importance.iter_mut().zip(&tree_importance) {
                *a += t / sum;
            }
        }
        root
    }
}

/// A tree's nodes before they are joined into the forest.
struct Tree {
    nodes: Vec<Node>,
    leaf_values: Vec<f32>,
    importance: Vec<f64>,
}

/// Rows by group, for the grouped bootstrap.
struct Groups {
    rows: Vec<Vec<u32>>,
}

impl Groups {
    fn new(of_row: &[usize]) -> Self {
        let mut ids: Vec<usize> = of_row.to_vec();
        ids.sort_unstable();
        ids.dedup();
        let mut rows = vec![Vec::new(); ids.len()];
        for (r, g) in of_row.iter().enumerate() {
            if let Ok(i) = ids.binary_search(g) {
                rows[i].push(r as u32);
            }
        }
        Self { rows }
    }
}

fn grow_tree(
    data: &Binned,
    targets: &Targets,
    params: &ForestParams,
    kind: Kind,
    tree: usize,
    groups: Option<&Groups>,
) -> Tree {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(
        params
            .seed
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(tree as u64),
    );
    let n = data.rows;
    let mut weight = vec![0.0; n];
    if let (true, Some(g)) = (params.bootstrap, groups) {
        let k = g.rows.len();
        for _ in 0..k {
            for &r in &g.rows[rng.gen_range(0..k)] {
                weight[r as usize] += 1.0;
            }
        }
    } else if params.bootstrap {
        for _ in 0..n {
            weight[rng.gen_range(0..n)] += 1.0;
        }
    } else {
        weight.iter_mut().for_each(|w| *w = 1.0);
    }
    let mut rows: Vec<u32> = (0..n as u32)
        .filter(|&r| weight[r as usize] > 0.0)
        .collect();
    let width = targets.width();
    let max_bins = data.counts.iter().copied().max().unwrap_or(1);
    let mut g = Grower {
        data,
        targets,
        params,
        kind,
        weight,
        hist: vec![0.0; max_bins * width],
        pairs: Vec::new(),
        total: vec![0.0; width],
        features: Vec::new(),
        nodes: Vec::new(),
        leaf_values: Vec::new(),
        importance: vec![0.0; data.counts.len()],
    };
    g.grow(&mut rows, &mut rng);
    Tree {
        nodes: g.nodes,
        leaf_values: g.leaf_values,
        importance: g.importance,
    }
}

fn fit_forest(
    x: ArrayView2<f64>,
    targets: &Targets,
    params: &ForestParams,
    kind: Kind,
    groups: Option<&[usize]>,
) -> Result<RandomForest> {
    let (rows, cols) = x.dim();
    params.check(cols)?;
    if rows == 0 {
        return Err(Error::Training("no training rows".into()));
    }
    if let Some(g) = groups {
        if g.len() != rows {
            return Err(Error::Training(format!(
                "{} groups for {rows} rows",
                g.len()
            )));
        }
    }
    let groups = groups.filter(|_| params.group_bootstrap).map(Groups::new);
    let groups = groups.as_ref();
    if let Some((r, c)) = x
        .indexed_iter()
        .find(|(_, v)| !v.is_finite())
        .map(|(i, _)| i)
    {
        return Err(Error::Training(format!(
            "feature row {r}, column {c} is {}, not a finite number",
            x[(r, c)]
        )));
    }
    let data = bin_columns(&x, params.max_bins);
    let threads = params.threads.clamp(1, params.trees);
    let trees: Vec<Tree> = if threads == 1 {
        (0..params.trees)
            .map(|t| grow_tree(&data, targets, params, kind, t, groups))
            .collect()
    } else {
        let mut out: Vec<Option<Tree>> = (0..params.trees).map(|_| None).collect();
        std::thread::scope(|s| {
            for (chunk_no, chunk) in out.chunks_mut(params.trees.div_ceil(threads)).enumerate() {
                let (data, params) = (&data, params);
                let first = chunk_no * params.trees.div_ceil(threads);
                s.spawn(move || {
                    for (i, slot) in chunk.iter_mut().enumerate() {
                        *slot = Some(grow_tree(data, targets, params, kind, first + i, groups));
                    }
                });
            }
        });
        out.into_iter().flatten().collect()
    };
    let per_leaf = kind.values_per_leaf();
    let mut f = RandomForest {
        kind,
        features: cols,
        nodes: Vec::new(),
        roots: Vec::with_capacity(trees.len()),
        leaf_values: Vec::new(),
        importance_pct: vec![0.0; cols],
    };
    for t in trees {
        let node_base = f.nodes.len() as u32;
        let leaf_base = (f.leaf_values.len() / per_leaf) as u32;
        f.roots.push(node_base);
        f.nodes.extend(t.nodes.iter().map(|n| Node {
            next: n.next
                + if n.feature == LEAF {
                    leaf_base
                } else {
                    node_base
                },
            ..*n
        }));
        f.leaf_values.extend(t.leaf_values);
        for (a, v) in f.importance_pct.iter_mut().zip(t.importance) {
            *a += v;
        }
    }
    let sum: f64 = f.importance_pct.iter().sum();
    if sum > 0.0 {
        f.importance_pct.iter_mut().for_each(|v| *v *= 100.0 / sum);
    }
    Ok(f)
}

impl RandomForest {
    /// Number of trees.
    pub fn trees(&self) -> usize {
        self.roots.len()
    }

    /// Number of classes of a classifier (1 for a regressor).
    pub fn classes(&self) -> usize {
        self.kind.values_per_leaf()
    }

    /// The leaf a row reaches in the tree starting at `root`.
    pub fn leaf_of(&self, root: u32, row: &[f64]) -> usize {
        let mut i = root as usize;
        loop {
            let n = self.nodes[i];
            if n.feature == LEAF {
                return n.next as usize;
            }
            i = if row[n.feature as usize] <= n.threshold {
                i + 1
            } else {
                n.next as usize
            };
        }
    }

    /// Mean leaf values over the trees for each row of `x` (rows × classes: class
    /// probabilities; rows × 1 for a regressor). Blocks of 128 rows (in L1/L2 cache) go
    /// through the forest tree by tree, eight lanes at once down each tree so
    /// their memory reads overlap (a lane takes the next row when it reaches a leaf),
    /// without a branch on the comparisons. On the 10k × 56 random anchor, 8 lanes and
    /// 128-row blocks beat 16 lanes (2.2×), lanes in lockstep (2.6×) and 512-row blocks.
    pub fn predict_values(&self, x: ArrayView2<f64>) -> Result<Vec<f64>> {
        const LANES: usize = 8;
        const BLOCK: usize = 128;
        let (rows, cols) = x.dim();
        if cols != self.features {
            return Err(Error::Training(format!(
                "the model was trained on {} features, the rows have {cols}",
                self.features
            )));
        }
        let k = self.kind.values_per_leaf();
        let mut out = vec![0.0f64; rows * k];
        let contiguous = x.as_standard_layout();
        let flat = contiguous.as_slice().unwrap_or(&[]);
        const DONE: usize = usize::MAX;
        for block in (0..rows).step_by(BLOCK) {
            let block_end = (block + BLOCK).min(rows);
            for &root in &self.roots {
                let root = root as usize;
                // Each lane walks one row down the tree and takes the next row when it
                // reaches a leaf.
                let mut row = [DONE; LANES];
                let mut at = [root; LANES];
                let mut next_row = block;
                for r in row.iter_mut() {
                    if next_row < block_end {
                        *r = next_row;
                        next_row += 1;
                    }
                }
                let mut active = row.iter().filter(|&&r| r != DONE).count();
                while active > 0 {
                    for j in 0..LANES {
                        let r = row[j];
                        if r == DONE {
                            continue;
                        }
                        let n = self.nodes[at[j]];
                        if n.feature == LEAF {
                            let leaf = n.next as usize;
                            for (o, v) in out[r * k..(r + 1) * k]
                                .iter_mut()
                                .zip(&self.leaf_values[leaf * k..(leaf + 1) * k])
                            {
                                *o += f64::from(*v);
                            }
                            at[j] = root;
                            if next_row < block_end {
                                row[j] = next_row;
                                next_row += 1;
                            } else {
                                row[j] = DONE;
                                active -= 1;
                            }
                            continue;
                        }
                        // Left is the next node; the comparison picks without a branch.
                        let right = usize::from(flat[r * cols + n.feature as usize] > n.threshold);
                        let left = at[j] + 1;
                        at[j] = left + right * (n.next as usize - left);
                    }
                }
            }
        }
        let t = self.roots.len().max(1) as f64;
        out.iter_mut().for_each(|v| *v /= t);
        Ok(out)
    }

    /// Predicted class (classifier) of each row.
    pub fn predict_classes(&self, x: ArrayView2<f64>) -> Result<Vec<usize>> {
        let k = self.kind.values_per_leaf();
        let p = self.predict_values(x)?;
        Ok(p.chunks_exact(k).map(argmax).collect())
    }
}

/// Index of the largest value (the first of equals).
pub fn argmax(p: &[f64]) -> usize {
    let mut best = 0;
    for (i, &v) in p.iter().enumerate() {
        if v > p[best] {
            best = i;
        }
    }
    best
}

/// A fit's targets: as many as the rows.
fn one_target_per_row(targets: usize, rows: usize) -> Result<()> {
    if targets != rows {
        return Err(Error::Training(format!(
            "{targets} targets for {rows} rows"
        )));
    }
    Ok(())
}

impl ClassifierParams {
    /// Fits on `x` with class targets `y`; with `groups` (one per row, e.g. the subject)
    /// and [`ForestParams::group_bootstrap`], each tree's bootstrap draws groups.
    pub fn fit_grouped(
        &self,
        x: ArrayView2<f64>,
        y: &[usize],
        groups: Option<&[usize]>,
    ) -> Result<RandomForest> {
        one_target_per_row(y.len(), x.nrows())?;
        let classes = y.iter().copied().max().map_or(0, |m| m + 1);
        if classes > MAX_CLASSES {
            return Err(Error::Training(format!(
                "class index {} found; at most {MAX_CLASSES} classes are supported",
                classes - 1
            )));
        }
        let mut present = vec![false; classes];
        y.iter().for_each(|&c| present[c] = true);
        let distinct = present.iter().filter(|&&p| p).count();
        if distinct < 2 {
            return Err(Error::Training(format!(
                "a classifier needs two classes; the training rows hold {distinct}"
            )));
        }
        let targets = Targets::Classes { y, classes };
        fit_forest(x, &targets, &self.0, Kind::Classifier { classes }, groups)
    }
}

impl RegressorParams {
    /// Fits on `x` with value targets `y`; `groups` as [`ClassifierParams::fit_grouped`].
    pub fn fit_grouped(
        &self,
        x: ArrayView2<f64>,
        y: &[f64],
        groups: Option<&[usize]>,
    ) -> Result<RandomForest> {
        one_target_per_row(y.len(), x.nrows())?;
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            return Err(Error::Training(format!(
                "target {i} is {}, not a finite number",
                y[i]
            )));
        }
        fit_forest(x, &Targets::Values(y), &self.0, Kind::Regressor, groups)
    }
}

impl<D, T> Fit<ArrayBase<D, Ix2>, T, Error> for ClassifierParams
where
    D: Data<Elem = f64>,
    T: AsTargets<Elem = usize, Ix = Ix1>,
{
    type Object = RandomForest;

    fn fit(&self, dataset: &DatasetBase<ArrayBase<D, Ix2>, T>) -> Result<RandomForest> {
        let y: Vec<usize> = dataset.as_targets().iter().copied().collect();
        self.fit_grouped(dataset.records.view(), &y, None)
    }
}

impl<D, T> Fit<ArrayBase<D, Ix2>, T, Error> for RegressorParams
where
    D: Data<Elem = f64>,
    T: AsTargets<Elem = f64, Ix = Ix1>,
{
    type Object = RandomForest;

    fn fit(&self, dataset: &DatasetBase<ArrayBase<D, Ix2>, T>) -> Result<RandomForest> {
        let y: Vec<f64> = dataset.as_targets().iter().copied().collect();
        self.fit_grouped(dataset.records.view(), &y, None)
    }
}

/// linfa's `predict`: classes for a classifier (as `usize`).
impl<D: Data<Elem = f64>> PredictInplace<ArrayBase<D, Ix2>, Array1<usize>> for RandomForest {
    fn predict_inplace(&self, x: &ArrayBase<D, Ix2>, y: &mut Array1<usize>) {
        // A model/feature mismatch leaves the defaults; `predict_classes` reports it.
        if let Ok(c) = self.predict_classes(x.view()) {
            y.iter_mut().zip(c).for_each(|(o, c)| *o = c);
        }
    }

    fn default_target(&self, x: &ArrayBase<D, Ix2>) -> Array1<usize> {
        Array1::zeros(x.nrows())
    }
}

/// linfa's `predict`: values for a regressor (the class-0 probability for a classifier).
impl<D: Data<Elem = f64>> PredictInplace<ArrayBase<D, Ix2>, Array1<f64>> for RandomForest {
    fn predict_inplace(&self, x: &ArrayBase<D, Ix2>, y: &mut Array1<f64>) {
        let k = self.kind.values_per_leaf();
        if let Ok(v) = self.predict_values(x.view()) {
            y.iter_mut()
                .zip(v.chunks_exact(k))
                .for_each(|(o, v)| *o = v[0]);
        }
    }

    fn default_target(&self, x: &ArrayBase<D, Ix2>) -> Array1<f64> {
        Array1::zeros(x.nrows())
    }
}
