//! Unit tests of the reconstruction pipeline on synthetic data (the kinematics crate's
//! procedural gait on the CMU/ASF joint layout), each against an independent oracle:
//! brute-force kNN for the kd-tree, a full-history re-implementation of the graph's
//! documented rules, hand-computed errors, byte-level corruption of the base format.

#![allow(missing_docs, clippy::unwrap_used)]

use fewimu_contacts::FootState;
use fewimu_kinematics::gait::{generate, GaitClip, GaitParams};
use fewimu_kinematics::{Joint, Motion, Skeleton};
use fewimu_reconstruction::eval::rms_error;
use fewimu_reconstruction::graph::Node;
use fewimu_reconstruction::recon::skeleton_of;
use fewimu_reconstruction::sites::TABLE_3_2;
use fewimu_reconstruction::{
    reconstruct, simulate_input, BuildParams, ClipFrames, ClipSource, Error, FeatureIndex, Graph,
    GraphParams, KnowledgeBase, Method, Output, ReconstructParams, Reconstructor, Setup, Site,
};
use nalgebra::{UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::HashSet;
use std::sync::{Arc, OnceLock};

// ---------------------------------------------------------------------------------------
// Fixtures
// ---------------------------------------------------------------------------------------

fn clips() -> &'static [GaitClip] {
    static C: OnceLock<Vec<GaitClip>> = OnceLock::new();
    C.get_or_init(|| {
        let walk = GaitParams {
            duration_s: 6.0,
            rate_hz: 25.0,
            ..GaitParams::walk()
        };
        [
            walk,
            GaitParams {
                duration_s: 6.0,
                rate_hz: 25.0,
                ..GaitParams::jog()
            },
            GaitParams {
                duration_s: 6.0,
                rate_hz: 25.0,
                ..GaitParams::turn()
            },
        ]
        .iter()
        .map(|p| generate(p).unwrap())
        .collect()
    })
}

const NAMES: [&str; 3] = ["walk", "jog", "turn"];

fn sources(clips: &[GaitClip]) -> Vec<ClipSource<'_>> {
    clips
        .iter()
        .zip(NAMES)
        .map(|(c, n)| ClipSource {
            name: n.to_owned(),
            actor: Some(format!("actor-{n}")),
            motion: &c.motion,
            contacts: Some(c.contacts.clone()),
        })
        .collect()
}

fn kb() -> &'static KnowledgeBase {
    static KB: OnceLock<KnowledgeBase> = OnceLock::new();
    KB.get_or_init(|| {
        KnowledgeBase::build(&sources(clips()), &BuildParams::default(), &mut |_, _| {}).unwrap()
    })
}

/// A walk of another body and speed, for the reconstructor (not in the base).
fn probe() -> &'static GaitClip {
    static P: OnceLock<GaitClip> = OnceLock::new();
    P.get_or_init(|| {
        generate(&GaitParams {
            height_m: 1.65,
            speed_mps: 1.1,
            duration_s: 2.4,
            rate_hz: 25.0,
            ..GaitParams::walk()
        })
        .unwrap()
    })
}

fn format_err(r: fewimu_reconstruction::Result<KnowledgeBase>) -> (usize, String) {
    match r {
        Err(e @ Error::Format { offset, .. }) => (offset, e.to_string()),
        Err(e) => panic!("expected a format error, got {e}"),
        Ok(_) => panic!("corrupt bytes were accepted"),
    }
}

// ---------------------------------------------------------------------------------------
// Setups
// ---------------------------------------------------------------------------------------

#[test]
fn setups_parse_letters_lists_and_reject_everything_else() {
    let expect: [(char, &[usize]); 8] = [
        ('A', &[5]),
        ('B', &[3, 4]),
        ('C', &[3, 5]),
        ('D', &[4, 5]),
        ('E', &[3, 4, 5]),
        ('F', &[1, 2]),
        ('G', &[1, 2, 5]),
        ('H', &[1, 2, 3, 4]),
    ];
    assert_eq!(TABLE_3_2, expect);
    for (l, nums) in expect {
        for text in [
            l.to_string(),
            l.to_ascii_lowercase().to_string(),
            format!(" {l} "),
        ] {
            let s = Setup::parse(&text).unwrap();
            assert_eq!(s.letter, Some(l), "{text}");
            let got: Vec<usize> = s.sites.iter().map(|s| s.number()).collect();
            assert_eq!(got, nums, "{text}");
            assert_eq!(s.dims(), 3 * nums.len());
            assert_eq!(s.key(), l.to_string());
        }
        // The same sites as numbers, in any order and with brackets, find the letter.
        let rev: Vec<String> = nums.iter().rev().map(|n| n.to_string()).collect();
        let s = Setup::parse(&format!("[{}]", rev.join(","))).unwrap();
        assert_eq!(s.letter, Some(l));
    }
    assert_eq!(Setup::standard(), Setup::parse("3 4 5").unwrap());
    let all = Setup::parse("1 2 3 4 5").unwrap();
    assert_eq!(all.letter, None);
    assert_eq!(all.sites, Site::ALL.to_vec());
    assert_eq!(all.dims(), 15);
    assert_eq!(all.label(), "[1 2 3 4 5]");
    assert_eq!(all.key(), "1-2-3-4-5");
    let dup = Setup::parse("4 3 3,4").unwrap();
    assert_eq!(dup.letter, Some('B'));
    assert_eq!(dup.sites, vec![Site::LeftWrist, Site::RightWrist]);
    assert_eq!(Setup::parse("2 5").unwrap().label(), "[2 5]");
    assert_eq!(Setup::parse("E").unwrap().label(), "E [3 4 5]");
    for bad in [
        "", "  ", "Z", "I", "0", "6", "1 6", "-1", "1 x", "AB", "[]", "3.5",
    ] {
        match Setup::parse(bad) {
            Err(Error::BadSetup(t)) => assert_eq!(t, bad),
            other => panic!("'{bad}': {other:?}"),
        }
    }
    for s in Site::ALL {
        assert_eq!(Site::from_number(s.number()), Some(s));
        assert_eq!(s.mirrored().mirrored(), s);
    }
    assert_eq!(Site::from_number(0), None);
    assert_eq!(Site::from_number(6), None);
}

// ---------------------------------------------------------------------------------------
// kd-tree against brute force
// ---------------------------------------------------------------------------------------

#[test]
fn kd_tree_nearest_equals_brute_force_knn() {
    let kb = kb();
    let n = kb.frames();
    assert!(n > 300, "{n} frames: the test needs more than K = 300");
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    for name in ["A", "E", "H", "1 2 3 4 5"] {
        let setup = Setup::parse(name).unwrap();
        let d = setup.dims();
        let flat = kb.setup_features(&setup);
        assert_eq!(flat.len(), n * d);
        // setup_features picks the right sites out of the 15 stored features.
        for f in [0, n / 2, n - 1] {
            for (k, s) in setup.sites.iter().enumerate() {
                assert_eq!(
                    &flat[f * d + 3 * k..f * d + 3 * k + 3],
                    &kb.features(f)[s.index() * 3..s.index() * 3 + 3]
                );
            }
        }
        let index = FeatureIndex::build(kb, &setup).unwrap();
        assert_eq!(index.frames(), n);
        assert_eq!(index.setup(), &setup);
        let mut out = Vec::new();
        for q in 0..12 {
            // Base frames with and without a perturbation, and points far from the data.
            let query: Vec<f32> = match q % 3 {
                0 => flat[(q * 37 % n) * d..(q * 37 % n + 1) * d].to_vec(),
                1 => flat[(q * 53 % n) * d..(q * 53 % n + 1) * d]
                    .iter()
                    .map(|v| v + rng.gen_range(-2.0..2.0))
                    .collect(),
                _ => (0..d).map(|_| rng.gen_range(-40.0..40.0)).collect(),
            };
            let mut brute: Vec<(u32, f64)> = flat
                .chunks_exact(d)
                .enumerate()
                .map(|(i, p)| {
                    let s: f64 = p
                        .iter()
                        .zip(&query)
                        .map(|(a, b)| (f64::from(*a) - f64::from(*b)).powi(2))
                        .sum();
                    (i as u32, s.sqrt())
                })
                .collect();
            brute.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            for k in [1usize, 7, 300] {
                index.nearest(&query, k, &mut out);
                assert_eq!(out.len(), k, "{name} q{q} K={k}");
                let frames: HashSet<u32> = out.iter().map(|o| o.0).collect();
                assert_eq!(frames.len(), k, "duplicates");
                let tol = |x: f64| 1e-4 * x.max(1.0);
                let kth = brute[k - 1].1;
                for &(f, dist) in &out {
                    let exact = brute.iter().find(|b| b.0 == f).unwrap().1;
                    assert!(
                        (f64::from(dist) - exact).abs() <= tol(exact),
                        "{name} q{q} K={k}: frame {f} at {dist}, brute force {exact}"
                    );
                    assert!(
                        exact <= kth + tol(kth),
                        "{name} q{q} K={k}: frame {f} at {exact} beyond the K-th {kth}"
                    );
                }
                // Same set, except for frames tied at the K-th distance.
                let sure: HashSet<u32> = brute[..k]
                    .iter()
                    .filter(|b| b.1 < kth - tol(kth))
                    .map(|b| b.0)
                    .collect();
                assert!(
                    sure.is_subset(&frames),
                    "{name} q{q} K={k}: a nearer frame is missing"
                );
                let mut got: Vec<f64> = out.iter().map(|o| f64::from(o.1)).collect();
                got.sort_by(f64::total_cmp);
                for (g, b) in got.iter().zip(&brute[..k]) {
                    assert!(
                        (g - b.1).abs() <= tol(b.1),
                        "{name} q{q} K={k}: {g} vs {}",
                        b.1
                    );
                }
            }
            // K above the base is capped; K = 0 is treated as 1.
            index.nearest(&query, n + 10, &mut out);
            assert_eq!(out.len(), n);
            index.nearest(&query, 0, &mut out);
            assert_eq!(out.len(), 1);
            assert!((f64::from(out[0].1) - brute[0].1).abs() <= 1e-4 * brute[0].1.max(1.0));
        }
    }
}

// ---------------------------------------------------------------------------------------
// Graph against a full-history oracle of its documented rules
// ---------------------------------------------------------------------------------------

/// A node with its whole path (distances, oldest first) and the base frames along it.
#[derive(Clone, Debug)]
struct ONode {
    frame: u32,
    dists: Vec<f32>,
    pred: u32,
}

struct Oracle {
    params: GraphParams,
    prev: Vec<ONode>,
    pad: f32,
    fallback: bool,
}

impl Oracle {
    fn len(&self, n: &ONode) -> usize {
        n.dists.len().min(self.params.window)
    }
    fn sum(&self, n: &ONode) -> f32 {
        let m = self.params.window;
        n.dists[n.dists.len().saturating_sub(m)..].iter().sum()
    }
    fn score(&self, n: &ONode, pad: f32) -> f32 {
        self.sum(n) + (self.params.window - self.len(n)) as f32 * pad
    }

    fn update(&mut self, kb: &KnowledgeBase, nb: &[(u32, f32)], want: [Option<bool>; 2]) {
        let agrees = |f: u32| {
            let c = kb.contacts(f as usize);
            (0..2).all(|i| want[i].is_none() || want[i] == Some(c[i]))
        };
        let constrained = want.iter().any(Option::is_some);
        let kept: Vec<(u32, f32)> = nb.iter().copied().filter(|&(f, _)| agrees(f)).collect();
        self.fallback = constrained && kept.is_empty();
        let used: Vec<(u32, f32)> = if constrained && !kept.is_empty() {
            kept
        } else {
            nb.to_vec()
        };
        let pad_prev = self.pad;
        self.pad = used.iter().map(|n| n.1).fold(0.0, f32::max);
        let clip_of = kb.clip_of();
        let mut cur = Vec::new();
        for &(f, d) in &used {
            let mut best: Option<(usize, f32)> = None;
            for s in self.params.min_step..=self.params.max_step {
                if s > f as usize {
                    break;
                }
                let pf = f - s as u32;
                if clip_of[pf as usize] != clip_of[f as usize] {
                    break;
                }
                if let Some(k) = self.prev.iter().position(|p| p.frame == pf) {
                    let sc = self.score(&self.prev[k], pad_prev);
                    if best.is_none_or(|b| sc < b.1) {
                        best = Some((k, sc));
                    }
                }
            }
            let (mut dists, pred) = match best {
                Some((k, _)) => (self.prev[k].dists.clone(), k as u32),
                None => (Vec::new(), u32::MAX),
            };
            dists.push(d);
            cur.push(ONode {
                frame: f,
                dists,
                pred,
            });
        }
        self.prev = cur;
    }
}

/// Random neighbour lists: a few trackers walking through clips with steps 0–4 (so some
/// chains break), their surroundings, and random frames; distances multiples of 1/8 so
/// that every sum is exact in f32 and the oracle must match bit for bit.
fn random_neighbours(
    kb: &KnowledgeBase,
    rng: &mut Xoshiro256PlusPlus,
    trackers: &mut [usize],
) -> Vec<(u32, f32)> {
    let n = kb.frames();
    let mut frames = Vec::new();
    for t in trackers.iter_mut() {
        *t = (*t + rng.gen_range(0..=4)) % n;
        for o in [0usize, 1, 2, 3] {
            if *t >= o {
                frames.push((*t - o) as u32);
            }
        }
    }
    for _ in 0..rng.gen_range(0..12) {
        frames.push(rng.gen_range(0..n) as u32);
    }
    let mut seen = HashSet::new();
    frames.retain(|f| seen.insert(*f));
    // Shuffle (Fisher–Yates) so the list order is arbitrary, as the kd-tree's.
    for i in (1..frames.len()).rev() {
        let j = rng.gen_range(0..=i);
        frames.swap(i, j);
    }
    frames
        .into_iter()
        .map(|f| (f, f32::from(rng.gen_range(0u8..64)) / 8.0))
        .collect()
}

#[test]
fn graph_matches_a_full_history_oracle_of_its_rules_with_and_without_contacts() {
    let kb = kb();
    let clip_of = kb.clip_of();
    for (case, params) in [
        GraphParams::default(),
        GraphParams {
            window: 1,
            ..GraphParams::default()
        },
        GraphParams {
            window: 5,
            min_step: 1,
            max_step: 2,
        },
        GraphParams {
            window: 4,
            min_step: 2,
            max_step: 2,
        },
        GraphParams {
            window: 30,
            min_step: 0,
            max_step: 10,
        },
    ]
    .into_iter()
    .enumerate()
    {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(100 + case as u64);
        let mut g = Graph::new(params, kb.frames()).unwrap();
        let mut o = Oracle {
            params,
            prev: Vec::new(),
            pad: 0.0,
            fallback: false,
        };
        let mut trackers = [0usize, 160, 320];
        let (mut linked, mut fallbacks, mut filtered) = (0, 0, 0);
        for t in 0..200 {
            let nb = random_neighbours(kb, &mut rng, &mut trackers);
            let want = [0, 1].map(|_| match rng.gen_range(0..4) {
                0 => Some(true),
                1 => Some(false),
                _ => None,
            });
            let prev_nodes: Vec<Node> = g.nodes().to_vec();
            g.update(kb, &nb, want);
            o.update(kb, &nb, want);
            assert_eq!(g.frames(), t + 1);
            assert_eq!(g.fallback(), o.fallback, "case {case} t {t}");
            fallbacks += usize::from(o.fallback);
            filtered += usize::from(o.prev.len() < nb.len());
            let nodes = g.nodes();
            assert_eq!(nodes.len(), o.prev.len(), "case {case} t {t}: node count");
            for (a, b) in nodes.iter().zip(&o.prev) {
                let ctx = format!("case {case} t {t} frame {}", b.frame);
                assert_eq!(a.frame, b.frame, "{ctx}");
                assert_eq!(a.dist, *b.dists.last().unwrap(), "{ctx}");
                assert_eq!(a.pred, b.pred, "{ctx}: predecessor");
                assert_eq!(a.len as usize, o.len(b), "{ctx}: length");
                assert_eq!(a.sum, o.sum(b), "{ctx}: window sum");
                assert_eq!(g.score(a), o.score(b, o.pad), "{ctx}: score");
                if a.pred != u32::MAX {
                    linked += 1;
                    let p = prev_nodes[a.pred as usize].frame;
                    assert_eq!(
                        clip_of[p as usize], clip_of[a.frame as usize],
                        "{ctx}: across clips"
                    );
                    let step = a.frame - p;
                    assert!(
                        (params.min_step..=params.max_step).contains(&(step as usize)),
                        "{ctx}: step {step}"
                    );
                }
                if !o.fallback {
                    let c = kb.contacts(a.frame as usize);
                    for i in 0..2 {
                        assert!(
                            want[i].is_none_or(|w| w == c[i]),
                            "{ctx}: contact {i} disagrees"
                        );
                    }
                }
            }
            // Candidates: every node sorted by (score, frame); a shorter list has the
            // smallest scores.
            let mut expect: Vec<(u32, f32)> = o
                .prev
                .iter()
                .map(|n| (n.frame, o.score(n, o.pad)))
                .collect();
            expect.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            let mut got = Vec::new();
            g.candidates(usize::MAX, &mut got);
            assert_eq!(got, expect, "case {case} t {t}: candidates");
            g.candidates(5, &mut got);
            assert_eq!(got.len(), expect.len().min(5));
            for (x, y) in got.iter().zip(&expect) {
                assert_eq!(x.1, y.1, "case {case} t {t}: 5 cheapest");
                assert!(expect.contains(x));
            }
            let best = o
                .prev
                .iter()
                .map(|n| (o.score(n, o.pad), n.frame, o.sum(n)))
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            assert_eq!(
                g.best_sum(),
                best.map_or(0.0, |b| b.2),
                "case {case} t {t}: best sum"
            );
        }
        // The random lists must exercise every branch.
        assert!(linked > 500, "case {case}: {linked} links");
        assert!(
            fallbacks > 0 && filtered > 20,
            "case {case}: {fallbacks} fallbacks, {filtered} filtered frames"
        );
    }
}

#[test]
fn a_clip_fed_its_own_features_finds_itself_with_zero_cost() {
    let kb = kb();
    let setup = Setup::standard();
    let index = FeatureIndex::build(kb, &setup).unwrap();
    let flat = kb.setup_features(&setup);
    let d = setup.dims();
    let params = GraphParams::default();
    let m = params.window;
    for c in kb.clips() {
        let mut g = Graph::new(params, kb.frames()).unwrap();
        let mut nb = Vec::new();
        let mut history: Vec<Vec<Node>> = Vec::new();
        for t in 0..c.frames as usize {
            let f = c.start as usize + t;
            index.nearest(&flat[f * d..(f + 1) * d], 32, &mut nb);
            g.update(kb, &nb, [None, None]);
            history.push(g.nodes().to_vec());
            let mut cands = Vec::new();
            g.candidates(4, &mut cands);
            assert_eq!(cands[0].0 as usize, f, "{} t {t}", c.name);
            let node = g.nodes().iter().find(|n| n.frame as usize == f).unwrap();
            assert_eq!(node.sum, 0.0);
            assert_eq!(node.len as usize, (t + 1).min(m));
            if t + 1 >= m {
                assert_eq!(
                    cands[0].1, 0.0,
                    "{} t {t}: a full path of exact matches",
                    c.name
                );
                // The path runs back through consecutive frames of the clip.
                let mut k = g
                    .nodes()
                    .iter()
                    .position(|n| n.frame as usize == f)
                    .unwrap();
                for back in 0..m {
                    let nodes = &history[t - back];
                    assert_eq!(nodes[k].frame as usize, f - back);
                    k = nodes[k].pred as usize;
                }
            } else {
                assert!(cands[0].1 > 0.0, "a short path pays the padding");
            }
        }
    }
}

#[test]
fn a_node_never_continues_a_node_of_another_clip() {
    let kb = kb();
    let (a, b) = (&kb.clips()[0], &kb.clips()[1]);
    let last_a = a.start + a.frames - 1;
    assert_eq!(b.start, last_a + 1);
    let mut g = Graph::new(GraphParams::default(), kb.frames()).unwrap();
    g.update(kb, &[(last_a, 0.5), (last_a - 1, 0.25)], [None, None]);
    g.update(
        kb,
        &[(b.start, 0.5), (b.start + 1, 0.5), (last_a, 1.0)],
        [None, None],
    );
    let n = g.nodes();
    // b.start and b.start + 1 lie 1–2 frames after clip a's last frames: no link.
    assert_eq!((n[0].pred, n[0].len), (u32::MAX, 1));
    assert_eq!((n[1].pred, n[1].len), (u32::MAX, 1));
    // last_a continues a node of its own clip: last_a − 1 (score 0.25 + 12 · 0.5) is
    // cheaper than last_a itself (0.5 + 12 · 0.5).
    assert_eq!(n[2].len, 2);
    assert_eq!(n[2].sum, 1.25);
    assert_eq!(n[2].pred, 1);
}

#[test]
fn gccmr_drops_disagreeing_nodes_and_falls_back_when_all_disagree() {
    let kb = kb();
    let by_state = |s: [bool; 2]| -> Vec<u32> {
        (0..kb.frames() as u32)
            .filter(|&f| kb.contacts(f as usize) == s)
            .collect()
    };
    let (lr, l, r) = (
        by_state([true, true]),
        by_state([true, false]),
        by_state([false, true]),
    );
    assert!(
        lr.len() >= 5 && l.len() >= 5 && r.len() >= 5,
        "{} {} {}",
        lr.len(),
        l.len(),
        r.len()
    );
    let nb: Vec<(u32, f32)> = lr[..5]
        .iter()
        .chain(&l[..5])
        .chain(&r[..5])
        .enumerate()
        .map(|(i, &f)| (f, i as f32))
        .collect();
    let mut g = Graph::new(GraphParams::default(), kb.frames()).unwrap();
    // Left on the ground, right unreliable: double support and left stance stay.
    g.update(kb, &nb, [Some(true), None]);
    assert!(!g.fallback());
    let kept: Vec<u32> = g.nodes().iter().map(|n| n.frame).collect();
    assert_eq!(kept, [&lr[..5], &l[..5]].concat());
    // The padding is the largest distance among the kept nodes (9), not all (14).
    assert_eq!(g.score(&g.nodes()[0]), 0.0 + 12.0 * 9.0);
    // Right in the air too: left stance only.
    g.update(kb, &nb, [Some(true), Some(false)]);
    let kept: Vec<u32> = g.nodes().iter().map(|n| n.frame).collect();
    assert_eq!(kept, l[..5].to_vec());
    // Nothing agrees with "both feet in the air" among these: every node, fallback.
    g.update(kb, &nb, [Some(false), Some(false)]);
    assert!(g.fallback());
    assert_eq!(g.nodes().len(), nb.len());
    // No reliable contact: OLNG, no fallback.
    g.update(kb, &nb, [None, None]);
    assert!(!g.fallback());
    assert_eq!(g.nodes().len(), nb.len());
}

#[test]
fn graph_parameters_are_checked() {
    for (p, name) in [
        (
            GraphParams {
                window: 0,
                ..Default::default()
            },
            "window (M)",
        ),
        (
            GraphParams {
                window: 201,
                ..Default::default()
            },
            "window (M)",
        ),
        (
            GraphParams {
                min_step: 4,
                max_step: 3,
                ..Default::default()
            },
            "max_step",
        ),
        (
            GraphParams {
                max_step: 11,
                ..Default::default()
            },
            "max_step",
        ),
    ] {
        match Graph::new(p, 10) {
            Err(Error::OutOfRange { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{p:?}: {other:?}"),
        }
    }
}

// ---------------------------------------------------------------------------------------
// Knowledge base
// ---------------------------------------------------------------------------------------

#[test]
fn base_bytes_round_trip_exactly() {
    let kb = kb();
    let bytes = kb.to_bytes();
    let back = KnowledgeBase::from_bytes(&bytes).unwrap();
    assert_eq!(&back, kb);
    assert_eq!(back.to_bytes(), bytes);
    assert_eq!(back.clips().len(), 3);
    assert_eq!(back.clips()[1].name, "jog");
    assert_eq!(back.clips()[1].actor.as_deref(), Some("actor-jog"));
    // The documented size: 15 + 4 floats, joints × 4 i16 and one byte per frame.
    let hlen = u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize;
    let per_frame = 15 * 4 + 4 * 4 + kb.joints().len() * 8 + 1;
    assert_eq!(bytes.len(), 12 + hlen + kb.frames() * per_frame);
    // Stored rotations are unit quaternions within the i16 quantisation of the truth.
    let c = ClipFrames::compute("walk", &clips()[0].motion, 25.0, None).unwrap();
    let n = kb.joints().len();
    for f in [0, 40, 120] {
        for j in 0..n {
            let r = &c.rotations[(f * n + j) * 4..(f * n + j) * 4 + 4];
            let q = kb.rotation(f, j);
            let t = fewimu_kinematics::quaternion_xyzw(r);
            assert!(
                q.angle_to(&t) < 1e-3,
                "frame {f} joint {j}: {}",
                q.angle_to(&t)
            );
        }
    }
}

#[test]
fn every_corruption_of_the_bytes_is_an_error_naming_its_offset() {
    let kb = kb();
    let bytes = kb.to_bytes();
    let hlen = u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize;
    let body = 12 + hlen;
    let frames = kb.frames();
    let jn = kb.joints().len() * 4;
    let check = |b: &[u8], expect: Option<usize>, what: &str| {
        let r = std::panic::catch_unwind(|| KnowledgeBase::from_bytes(b));
        let r = r.unwrap_or_else(|_| panic!("{what}: from_bytes panicked"));
        let (offset, msg) = format_err(r);
        assert!(msg.contains(&format!("byte {offset}")), "{what}: {msg}");
        if let Some(e) = expect {
            assert_eq!(offset, e, "{what}: {msg}");
        }
        assert!(
            offset <= b.len(),
            "{what}: offset {offset} past {} bytes",
            b.len()
        );
        msg
    };
    // Truncations: every cut in the first part, a stride through the arrays.
    let cuts = (0..body + 64)
        .chain((body + 64..bytes.len()).step_by(331))
        .chain([bytes.len() - 1]);
    for cut in cuts {
        let expect = if cut < 12 {
            0
        } else if cut < body {
            8
        } else {
            body
        };
        check(&bytes[..cut], Some(expect), &format!("cut at {cut}"));
    }
    // Extra bytes at the end.
    let mut b = bytes.clone();
    b.push(0);
    check(&b, Some(body), "one byte too many");
    // Magic and version.
    for k in 0..4 {
        let mut b = bytes.clone();
        b[k] ^= 0x20;
        check(&b, Some(0), "flipped magic");
    }
    let mut b = bytes.clone();
    b[4..8].copy_from_slice(&2u32.to_le_bytes());
    assert!(check(&b, Some(4), "version").contains("version 2"));
    // A header length running past the end.
    let mut b = bytes.clone();
    b[8..12].copy_from_slice(&(u32::MAX).to_le_bytes());
    check(&b, Some(8), "header length");
    // Header JSON that is not JSON, at several places: the offset lies in the header.
    for at in [0, hlen / 3, hlen / 2, hlen - 1] {
        let mut b = bytes.clone();
        b[12 + at] = 0x01;
        let (offset, msg) = format_err(KnowledgeBase::from_bytes(&b));
        assert!(
            (12..body).contains(&offset),
            "garbage at header byte {at}: {msg}"
        );
    }
    // A header lying about the frames (alone, and with the clips agreeing).
    let header: serde_json::Value = serde_json::from_slice(&bytes[12..body]).unwrap();
    let with_header = |h: &serde_json::Value| {
        let text = h.to_string();
        let mut b = bytes[..4 + 4].to_vec();
        b.extend_from_slice(&(text.len() as u32).to_le_bytes());
        b.extend_from_slice(text.as_bytes());
        let new_body = b.len();
        b.extend_from_slice(&bytes[body..]);
        (b, new_body)
    };
    let mut h = header.clone();
    h["frames"] = (frames + 1).into();
    let (b, _) = with_header(&h);
    assert!(check(&b, Some(12), "frames + 1").contains(&format!("header says {}", frames + 1)));
    let mut h = header.clone();
    h["frames"] = (frames + 1).into();
    let last = h["clips"].as_array().unwrap().len() - 1;
    h["clips"][last]["frames"] = (kb.clips()[last].frames + 1).into();
    let (b, nb) = with_header(&h);
    check(&b, Some(nb), "frames + 1 in the header and the last clip");
    let mut h = header.clone();
    h["clips"][1]["start"] = 5.into();
    let (b, _) = with_header(&h);
    check(&b, Some(12), "a clip starting in the wrong place");
    for key in ["rate_hz", "mirrored", "frames", "joints", "clips"] {
        let mut h = header.clone();
        h.as_object_mut().unwrap().remove(key);
        let (b, _) = with_header(&h);
        assert!(check(&b, Some(12), key).contains(key), "{key}");
    }
    let mut h = header.clone();
    h["joints"][3]["parent"] = 7.into();
    let (b, _) = with_header(&h);
    check(&b, Some(12), "a parent after its joint");
    // Values: a NaN feature, an infinite root channel, a contact byte of 7, a zero
    // rotation, each at an exact offset.
    for k in [0, 7, frames * 15 - 1] {
        let mut b = bytes.clone();
        let o = body + 4 * k;
        b[o..o + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        check(&b, Some(o), "NaN feature");
    }
    let o = body + frames * 15 * 4 + 4 * 9;
    let mut b = bytes.clone();
    b[o..o + 4].copy_from_slice(&f32::INFINITY.to_le_bytes());
    check(&b, Some(o), "infinite root channel");
    for k in [0, frames / 2, frames - 1] {
        let mut b = bytes.clone();
        let o = bytes.len() - frames + k;
        b[o] = 7;
        assert!(check(&b, Some(o), "contact byte").contains("contact byte 7"));
    }
    let q = 5 * (jn / 4) + 2; // frame 5, joint 2
    let o = body + frames * 19 * 4 + q * 8;
    let mut b = bytes.clone();
    b[o..o + 8].fill(0);
    check(&b, Some(o), "zero rotation");
}

#[test]
fn a_header_claiming_an_absurd_frame_count_is_an_error_not_a_panic() {
    let bytes = kb().to_bytes();
    let hlen = u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize;
    let mut h: serde_json::Value = serde_json::from_slice(&bytes[12..12 + hlen]).unwrap();
    h["frames"] = (1u64 << 62).into();
    let text = h.to_string();
    let mut b = bytes[..8].to_vec();
    b.extend_from_slice(&(text.len() as u32).to_le_bytes());
    b.extend_from_slice(text.as_bytes());
    b.extend_from_slice(&bytes[12 + hlen..]);
    let r = std::panic::catch_unwind(|| KnowledgeBase::from_bytes(&b));
    let r = r.unwrap_or_else(|_| panic!("from_bytes panicked on a header claiming 2^62 frames"));
    let (offset, msg) = format_err(r);
    assert!(msg.contains(&format!("byte {offset}")));
}

#[test]
fn a_mirrored_base_doubles_the_frames_and_swaps_sides_with_x_negated() {
    let plain = kb();
    let kb = KnowledgeBase::build(
        &sources(clips()),
        &BuildParams {
            mirror: true,
            ..BuildParams::default()
        },
        &mut |_, _| {},
    )
    .unwrap();
    assert!(kb.mirrored() && !plain.mirrored());
    assert_eq!(kb.frames(), 2 * plain.frames());
    assert_eq!(kb.clips().len(), 6);
    // Physics: the reflection S = diag(−1, 1, 1) maps the right wrist's world orientation
    // R to S·R·S on the left and its specific force f to S·f (gravity is along y), so the
    // reading (S·R·S)ᵀ·S·f = S·(Rᵀ·f): the same reading with its x component negated.
    // Likewise for the ankles, and the trunk is its own partner.
    let mut worst = 0.0f32;
    for (i, o) in plain.clips().iter().enumerate() {
        let (a, m) = (&kb.clips()[2 * i], &kb.clips()[2 * i + 1]);
        assert!(!a.mirrored && m.mirrored);
        assert_eq!((&a.name, a.frames), (&o.name, o.frames));
        assert_eq!((&m.name, m.frames), (&o.name, o.frames));
        for f in 0..o.frames as usize {
            let (fo, fa, fm) = (
                o.start as usize + f,
                a.start as usize + f,
                m.start as usize + f,
            );
            assert_eq!(
                kb.features(fa),
                plain.features(fo),
                "the unmirrored copy is unchanged"
            );
            let c = plain.contacts(fo);
            assert_eq!(kb.contacts(fm), [c[1], c[0]], "labels swap sides");
            for s in Site::ALL {
                let orig =
                    &plain.features(fo)[s.mirrored().index() * 3..s.mirrored().index() * 3 + 3];
                let mir = &kb.features(fm)[s.index() * 3..s.index() * 3 + 3];
                for k in 0..3 {
                    let expect = if k == 0 { -orig[k] } else { orig[k] };
                    let e = (mir[k] - expect).abs();
                    worst = worst.max(e);
                    assert!(
                        e < 1e-3,
                        "{} frame {f} {}: axis {k} {} vs {}",
                        o.name,
                        s.name(),
                        mir[k],
                        expect
                    );
                }
            }
            // The root: the heading ψ becomes −ψ, so in the heading frame the height and
            // forward velocity stay, the lateral velocity and the yaw rate flip.
            let (ro, rm) = (plain.root(fo), kb.root(fm));
            for (k, sign) in [(0, 1.0), (1, -1.0), (2, 1.0), (3, -1.0)] {
                assert!(
                    (rm[k] - sign * ro[k]).abs() < 1e-3,
                    "{} frame {f} root {k}: {} vs {}",
                    o.name,
                    rm[k],
                    ro[k]
                );
            }
        }
    }
    eprintln!("mirror: worst deviation {worst:e} m/s²");
    // The sides really differ (otherwise the swap would prove nothing).
    let f = kb.clips()[0].start as usize + 30;
    let d: f32 = (0..3)
        .map(|k| (kb.features(f)[6 + k] - kb.features(f)[9 + k]).abs())
        .sum();
    assert!(d > 0.1, "left and right wrist readings nearly equal: {d}");
}

#[test]
fn subset_keeps_exactly_the_chosen_clips() {
    let kb = kb();
    let sub = kb.subset(|c| c.name != "jog");
    let names: Vec<&str> = sub.clips().iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["walk", "turn"]);
    let (w, t) = (&kb.clips()[0], &kb.clips()[2]);
    assert_eq!(sub.frames() as u32, w.frames + t.frames);
    assert_eq!(sub.clips()[1].start, w.frames);
    assert_eq!(sub.clips()[1].actor.as_deref(), Some("actor-turn"));
    let n = kb.joints().len();
    for (i, src) in (w.start..w.start + w.frames)
        .chain(t.start..t.start + t.frames)
        .enumerate()
    {
        let src = src as usize;
        assert_eq!(sub.features(i), kb.features(src));
        assert_eq!(sub.root(i), kb.root(src));
        assert_eq!(sub.contacts(i), kb.contacts(src));
        for j in 0..n {
            assert_eq!(sub.rotation(i, j), kb.rotation(src, j));
        }
        assert_eq!(sub.clip_of()[i], u32::from(i as u32 >= w.frames));
    }
    assert_eq!(sub.previous_in_clip(w.frames as usize), None);
    assert_eq!(
        sub.previous_in_clip(w.frames as usize + 1),
        Some(w.frames as usize)
    );
    assert_eq!(kb.subset(|_| false).frames(), 0);
    assert_eq!(&kb.subset(|_| true), kb);
    assert!(FeatureIndex::build(&kb.subset(|_| false), &Setup::standard()).is_err());
}

#[test]
fn tiled_repeats_the_poses_and_jitters_only_the_features() {
    let kb = kb();
    let n = kb.frames();
    let jitter = 0.05f32;
    let t = kb.tiled(3, jitter, 11);
    assert_eq!(t.frames(), 3 * n);
    assert_eq!(t.clips().len(), 3 * kb.clips().len());
    assert_eq!(kb.tiled(1, jitter, 11), *kb);
    let joints = kb.joints().len();
    let mut moved = 0;
    for copy in 0..3 {
        for i in 0..n {
            let k = copy * n + i;
            assert_eq!(t.root(k), kb.root(i));
            assert_eq!(t.contacts(k), kb.contacts(i));
            for j in 0..joints {
                assert_eq!(t.rotation(k, j), kb.rotation(i, j));
            }
            for (a, b) in t.features(k).iter().zip(kb.features(i)) {
                let d = (a - b).abs();
                if copy == 0 {
                    assert_eq!(d, 0.0);
                } else {
                    assert!(d <= 2.45 * jitter + 1e-5, "copy {copy} frame {i}: {d}");
                    moved += usize::from(d > 0.0);
                }
            }
        }
    }
    assert!(
        moved > 2 * n * 15 * 9 / 10,
        "the copies' features are jittered"
    );
    // Each copy is its own clip: no path runs from one copy into the next.
    assert_eq!(t.previous_in_clip(n), None);
    assert_ne!(t.clip_of()[n - 1], t.clip_of()[n]);
}

// ---------------------------------------------------------------------------------------
// Reconstructor
// ---------------------------------------------------------------------------------------

fn setup_run() -> (
    Arc<KnowledgeBase>,
    Arc<FeatureIndex>,
    Skeleton,
    fewimu_reconstruction::InputFrames,
) {
    let kb = Arc::new(kb().clone());
    let setup = Setup::standard();
    let index = Arc::new(FeatureIndex::build(&kb, &setup).unwrap());
    let p = probe();
    let input = simulate_input("probe", &p.motion, &setup, 25.0, Some(&p.contacts), None).unwrap();
    let skeleton = skeleton_of(&input.truth.motion).unwrap();
    (kb, index, skeleton, input)
}

fn small_params(method: Method) -> ReconstructParams {
    ReconstructParams {
        method,
        k: Some(64),
        candidates: 16,
        ..ReconstructParams::default()
    }
}

fn bits(o: &[Output]) -> Vec<u32> {
    o.iter()
        .flat_map(|o| {
            o.rotations
                .iter()
                .chain(&o.root_m)
                .chain(std::iter::once(&o.heading_rad))
                .map(|v| v.to_bits())
                .chain([o.best_frame, u32::from(o.fallback), o.components])
        })
        .collect()
}

#[test]
fn streaming_push_equals_the_batch_run_bit_for_bit() {
    let (kb, index, skeleton, input) = setup_run();
    assert!(input.frames() > 50);
    for method in [Method::Olng, Method::Gccmr] {
        let params = small_params(method);
        let batch = reconstruct(
            kb.clone(),
            index.clone(),
            &skeleton,
            params.clone(),
            &input.acc_mps2,
            &input.contacts_annotated,
        )
        .unwrap();
        assert_eq!(batch.len(), input.frames());
        let mut r = Reconstructor::new(kb.clone(), index.clone(), &skeleton, params).unwrap();
        assert_eq!(r.k(), 64);
        let mut stream = Vec::new();
        let mut ticks = 0.0;
        for f in 0..input.frames() {
            // The timed variant must not change the result.
            let o = r
                .push_timed(input.frame(f), input.contacts_annotated[f], &mut || {
                    ticks += 1.0;
                    ticks
                })
                .unwrap();
            stream.push(o);
        }
        assert_eq!(bits(&stream), bits(&batch), "{method:?}");
        assert_eq!(stream, batch);
        assert_eq!(r.frames(), input.frames());
        assert_eq!(r.times().frames, input.frames());
        assert_eq!(
            r.times().total_ms(),
            3.0 * input.frames() as f64,
            "one tick per stage"
        );
        assert_eq!(r.fallbacks(), batch.iter().filter(|o| o.fallback).count());
        for o in &batch {
            assert!(o.rotations.iter().chain(&o.root_m).all(|v| v.is_finite()));
            assert!((o.best_frame as usize) < kb.frames());
            for q in o.rotations.chunks_exact(4) {
                let n: f32 = q.iter().map(|v| v * v).sum();
                assert!((n - 1.0).abs() < 1e-4, "unit quaternions");
            }
        }
        if method == Method::Olng {
            assert!(batch.iter().all(|o| !o.fallback), "OLNG never falls back");
        }
    }
}

#[test]
fn bad_input_and_parameters_are_errors_naming_the_frame_or_parameter() {
    let (kb, index, skeleton, input) = setup_run();
    let params = small_params(Method::Gccmr);
    let fresh =
        || Reconstructor::new(kb.clone(), index.clone(), &skeleton, params.clone()).unwrap();
    let mut r = fresh();
    let mut reference = fresh();
    for f in 0..3 {
        let a = r.push(input.frame(f), input.contacts_annotated[f]).unwrap();
        let b = reference
            .push(input.frame(f), input.contacts_annotated[f])
            .unwrap();
        assert_eq!(a, b);
    }
    let c = input.contacts_annotated[3];
    match r.push(&input.frame(3)[..8], c) {
        Err(e @ Error::BadInput { frame: 3, .. }) => {
            let m = e.to_string();
            assert!(
                m.starts_with("input frame 3:") && m.contains("8 values") && m.contains("needs 9"),
                "{m}"
            );
        }
        other => panic!("{other:?}"),
    }
    let mut long = input.frame(3).to_vec();
    long.push(0.0);
    assert!(matches!(
        r.push(&long, c),
        Err(Error::BadInput { frame: 3, .. })
    ));
    for (i, v) in [(4, f32::NAN), (8, f32::INFINITY), (0, f32::NEG_INFINITY)] {
        let mut bad = input.frame(3).to_vec();
        bad[i] = v;
        match r.push(&bad, c) {
            Err(e @ Error::BadInput { frame: 3, .. }) => {
                let m = e.to_string();
                let site = Setup::standard().sites[i / 3].name();
                assert!(m.contains(&format!("value {i}")) && m.contains(site), "{m}");
                assert!(
                    m.contains(&format!("axis {}", ["x", "y", "z"][i % 3])),
                    "{m}"
                );
            }
            other => panic!("{other:?}"),
        }
    }
    // The rejected frames left no trace: the next good frame is the reference's.
    for f in 3..6 {
        let a = r.push(input.frame(f), input.contacts_annotated[f]).unwrap();
        let b = reference
            .push(input.frame(f), input.contacts_annotated[f])
            .unwrap();
        assert_eq!(a, b, "frame {f} after rejected input");
    }
    assert_eq!(r.frames(), 6);
    // The index of another setup.
    let other = Arc::new(FeatureIndex::build(&kb, &Setup::parse("H").unwrap()).unwrap());
    match Reconstructor::new(kb.clone(), other, &skeleton, params.clone()) {
        Err(e @ Error::BadSetup(_)) => {
            let m = e.to_string();
            assert!(
                m.contains("E [3 4 5]") && m.contains("built for H [1 2 3 4]"),
                "{m}"
            );
        }
        other => panic!("{other:?}"),
    }
    // An index of another base.
    let small = kb.subset(|c| c.name == "walk");
    let idx_small = Arc::new(FeatureIndex::build(&small, &Setup::standard()).unwrap());
    assert!(matches!(
        Reconstructor::new(kb.clone(), idx_small, &skeleton, params.clone()),
        Err(Error::Base(_))
    ));
    let expect_range = |p: ReconstructParams, name: &str| match Reconstructor::new(
        kb.clone(),
        index.clone(),
        &skeleton,
        p,
    ) {
        Err(e @ Error::OutOfRange { .. }) => {
            let m = e.to_string();
            assert!(m.starts_with(name), "{m}");
        }
        other => panic!("{name}: {other:?}"),
    };
    expect_range(
        ReconstructParams {
            candidates: 0,
            ..params.clone()
        },
        "candidates (I) = 0",
    );
    expect_range(
        ReconstructParams {
            candidates: 4097,
            ..params.clone()
        },
        "candidates (I) = 4097",
    );
    expect_range(
        ReconstructParams {
            k: Some(0),
            ..params.clone()
        },
        "K = 0",
    );
    expect_range(
        ReconstructParams {
            graph: GraphParams {
                window: 0,
                ..params.graph
            },
            ..params.clone()
        },
        "window (M) = 0",
    );
    // An output skeleton of another layout.
    let two = Skeleton::new(vec![
        Joint::new("root", None, Vector3::zeros()),
        Joint::new("a", Some(0), Vector3::y()),
    ])
    .unwrap();
    assert!(matches!(
        Reconstructor::new(kb.clone(), index.clone(), &two, params.clone()),
        Err(Error::Layout { .. })
    ));
    // The batch run checks the array shapes.
    let n = input.frames();
    for (acc, contacts) in [
        (
            &input.acc_mps2[..input.acc_mps2.len() - 1],
            &input.contacts_annotated[..],
        ),
        (&input.acc_mps2[..], &input.contacts_annotated[..n - 1]),
    ] {
        match reconstruct(
            kb.clone(),
            index.clone(),
            &skeleton,
            params.clone(),
            acc,
            contacts,
        ) {
            Err(e @ Error::BadInput { frame: 0, .. }) => {
                assert!(e.to_string().contains("needs 9 values per frame"))
            }
            other => panic!("{other:?}"),
        }
    }
    // A NaN deep in a batch names its frame.
    let mut acc = input.acc_mps2.clone();
    acc[17 * 9 + 2] = f32::NAN;
    match reconstruct(
        kb.clone(),
        index.clone(),
        &skeleton,
        params,
        &acc,
        &input.contacts_annotated,
    ) {
        Err(e @ Error::BadInput { frame: 17, .. }) => {
            assert!(e.to_string().starts_with("input frame 17"))
        }
        other => panic!("{other:?}"),
    }
    let _ = FootState::Unreliable;
}

// ---------------------------------------------------------------------------------------
// Error measure
// ---------------------------------------------------------------------------------------

/// root → a (1 m up) → b (1 m up), one frame per pose, all rotations identity.
fn stick() -> (Skeleton, ClipFrames) {
    let skeleton = Skeleton::new(vec![
        Joint::new("root", None, Vector3::zeros()),
        Joint::new("a", Some(0), Vector3::y()),
        Joint::new("b", Some(1), Vector3::y()),
    ])
    .unwrap();
    let frames = 2;
    let t: Vec<f32> = (0..frames)
        .flat_map(|_| [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0])
        .collect();
    let r: Vec<f32> = (0..frames * 3).flat_map(|_| [0.0, 0.0, 0.0, 1.0]).collect();
    let motion = Motion::new(skeleton.clone(), 25.0, t, r.clone()).unwrap();
    let truth = ClipFrames {
        motion,
        rotations: r,
        root: vec![0.0; frames * 4],
        heading_rad: vec![0.0; frames],
        acc_mps2: vec![0.0; frames * 15],
        contacts: vec![[false; 2]; frames],
    };
    (skeleton, truth)
}

fn out_of(rots: [UnitQuaternion<f64>; 3], heading: f32) -> Output {
    Output {
        rotations: rots
            .iter()
            .flat_map(|q| {
                let c = q.quaternion();
                [c.i as f32, c.j as f32, c.k as f32, c.w as f32]
            })
            .collect(),
        root_m: [3.0, 1.0, -2.0],
        heading_rad: heading,
        best_frame: 0,
        fallback: false,
        components: 1,
    }
}

#[test]
fn rms_error_is_zero_for_the_truth_and_the_hand_computed_value_for_known_offsets() {
    let (skeleton, truth) = stick();
    let id = UnitQuaternion::identity();
    let ax = |v: Vector3<f64>, deg: f64| UnitQuaternion::from_scaled_axis(v * deg.to_radians());
    let e = rms_error(
        &skeleton,
        &truth,
        &[out_of([id; 3], 0.0), out_of([id; 3], 0.0)],
    );
    assert_eq!(e.samples, 4);
    assert_eq!(e.sum_sq_cm2, 0.0);
    assert_eq!(e.rms_cm(), 0.0);
    // A heading and a root position are not errors.
    let e = rms_error(
        &skeleton,
        &truth,
        &[out_of([ax(Vector3::y(), 40.0), id, id], 40f32.to_radians())],
    );
    assert!(e.rms_cm() < 1e-4, "{}", e.rms_cm());
    // Joint a turned 90° about z: a stays at (0,1,0), b goes to (−1,1,0) from (0,2,0):
    // √2 m at b, 0 at a, so the frame's RMS is √(2/2) m = 100 cm.
    let bent = out_of([id, ax(Vector3::z(), 90.0), id], 0.0);
    let e = rms_error(&skeleton, &truth, std::slice::from_ref(&bent));
    assert_eq!((e.samples, e.per_frame_cm.len()), (2, 1));
    assert!((e.rms_cm() - 100.0).abs() < 1e-3, "{}", e.rms_cm());
    assert!((e.sum_sq_cm2 - 2e4).abs() < 1e-1);
    // The root tilted 90° about x (no heading): a at (0,0,1), b at (0,0,2): √2 and 2√2 m,
    // RMS √((2 + 8)/2) m = 223.607 cm.
    let tilted = out_of([ax(Vector3::x(), 90.0), id, id], 0.0);
    let e = rms_error(&skeleton, &truth, &[tilted]);
    assert!(
        (e.rms_cm() - 5f64.sqrt() * 100.0).abs() < 1e-3,
        "{}",
        e.rms_cm()
    );
    // Two frames, one exact and one bent: √(2e4 / 4) = 70.71 cm; per frame 0 and 100.
    let e = rms_error(&skeleton, &truth, &[out_of([id; 3], 0.0), bent]);
    assert!((e.rms_cm() - 5000f64.sqrt()).abs() < 1e-3);
    assert!(e.per_frame_cm[0] == 0.0 && (e.per_frame_cm[1] - 100.0).abs() < 1e-3);
    // Pooling two reports equals the report of the frames together.
    let a = rms_error(&skeleton, &truth, &[out_of([id; 3], 0.0)]);
    let b = rms_error(
        &skeleton,
        &truth,
        &[
            out_of([id; 3], 0.0),
            out_of([id, ax(Vector3::z(), 90.0), id], 0.0),
        ],
    );
    let p = fewimu_reconstruction::ErrorReport::pooled(&[a, b]);
    assert_eq!(p.samples, 6);
    assert!((p.rms_cm() - (2e4f64 / 6.0).sqrt()).abs() < 1e-3);
    assert!(rms_error(&skeleton, &truth, &[]).rms_cm().is_nan());
}

#[test]
fn rms_error_of_a_real_motion_against_its_own_poses_is_zero() {
    let c = ClipFrames::compute("walk", &clips()[0].motion, 25.0, None).unwrap();
    let skeleton = skeleton_of(&c.motion).unwrap();
    let n = skeleton.len();
    let outs: Vec<Output> = (0..c.frames())
        .map(|f| Output {
            rotations: c.motion.rotations[f * n * 4..(f + 1) * n * 4].to_vec(),
            root_m: [0.0; 3],
            heading_rad: c.heading_rad[f],
            best_frame: 0,
            fallback: false,
            components: 0,
        })
        .collect();
    let e = rms_error(&skeleton, &c, &outs);
    assert_eq!(
        e.samples,
        c.frames() * fewimu_reconstruction::eval_joints(&skeleton).len()
    );
    assert!(e.rms_cm() < 1e-3, "{}", e.rms_cm());
    // And a pose of another frame is not zero.
    let shifted: Vec<Output> = outs
        .iter()
        .cycle()
        .skip(7)
        .take(outs.len())
        .cloned()
        .collect();
    assert!(rms_error(&skeleton, &c, &shifted).rms_cm() > 1.0);
}

// ---------------------------------------------------------------------------------------
// Any skeleton: a floor-level root, a pelvis turned in its own frame, other names
// ---------------------------------------------------------------------------------------

/// `m` as Bandai Namco's takes are laid out: a static `joint_Root` at the floor above
/// the pelvis, and the pelvis's own frame turned 90° about z (its bones then run along
/// another axis) — the same world motion, joint for joint.
fn floor_rooted_turned(m: &Motion) -> Motion {
    let c = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
    let s = &m.skeleton;
    let mut joints = vec![Joint::new("joint_Root", None, Vector3::zeros())];
    for j in s.joints() {
        let mut j = j.clone();
        j.parent = Some(j.parent.map_or(0, |p| p + 1));
        if j.parent == Some(1) {
            j.offset_in_parent_m = c.inverse() * j.offset_in_parent_m;
        }
        joints.push(j);
    }
    let skeleton = Skeleton::new(joints).unwrap();
    let (mut t, mut r) = (Vec::new(), Vec::new());
    let push = |t: &mut Vec<f32>, r: &mut Vec<f32>, v: Vector3<f64>, q: UnitQuaternion<f64>| {
        t.extend([v.x as f32, v.y as f32, v.z as f32]);
        let q = q.quaternion();
        r.extend([q.i as f32, q.j as f32, q.k as f32, q.w as f32]);
    };
    for f in 0..m.frames() {
        push(&mut t, &mut r, Vector3::zeros(), UnitQuaternion::identity());
        for (j, joint) in s.joints().iter().enumerate() {
            let (v, q) = (m.translation(f, j), m.rotation(f, j));
            match joint.parent {
                None => push(&mut t, &mut r, v, q * c),
                Some(0) => push(&mut t, &mut r, c.inverse() * v, c.inverse() * q),
                Some(_) => push(&mut t, &mut r, v, q),
            }
        }
    }
    Motion::new(skeleton, m.rate_hz, t, r).unwrap()
}

#[test]
fn a_floor_rooted_turned_pelvis_gives_the_same_clip_as_the_plain_skeleton() {
    use fewimu_reconstruction::eval::aligned_positions;
    for clip in clips() {
        let m = &clip.motion;
        let turned = floor_rooted_turned(m);
        // The same world motion (the layouts differ by the floor joint).
        let (a, b) = (m.joint_positions(), turned.joint_positions());
        let n = m.skeleton.len();
        assert!((0..m.frames() * n)
            .all(|i| (0..3).all(|k| (a[i * 3 + k] - b[(i + i / n + 1) * 3 + k]).abs() < 1e-5)));
        let x = ClipFrames::compute("plain", m, 25.0, Some(&clip.contacts)).unwrap();
        let y = ClipFrames::compute("turned", &turned, 25.0, Some(&clip.contacts)).unwrap();
        assert_eq!(y.motion.skeleton.len(), n, "re-rooted at the pelvis");
        assert_eq!(
            y.motion.skeleton.joints()[0].name,
            m.skeleton.joints()[0].name
        );
        let close = |p: &[f32], q: &[f32], tol: f32, what: &str| {
            assert_eq!(p.len(), q.len(), "{what}");
            let worst = p
                .iter()
                .zip(q)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f32::max);
            assert!(worst < tol, "{what}: differs by {worst}");
        };
        close(&x.acc_mps2, &y.acc_mps2, 1e-2, "accelerations");
        close(&x.root, &y.root, 1e-3, "root motion");
        close(&x.heading_rad, &y.heading_rad, 1e-4, "heading");
        let (sx, sy) = (skeleton_of(m).unwrap(), skeleton_of(&turned).unwrap());
        for f in 0..x.frames() {
            let rx = &x.rotations[f * n * 4..(f + 1) * n * 4];
            let ry = &y.rotations[f * n * 4..(f + 1) * n * 4];
            let q = |r: &[f32]| fewimu_kinematics::quaternion_xyzw(&r[..4]);
            let px = aligned_positions(&sx, q(rx), rx);
            let py = aligned_positions(&sy, q(ry), ry);
            for (j, (a, b)) in px.iter().zip(&py).enumerate() {
                assert!((a - b).norm() < 1e-4, "frame {f} joint {j}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn sites_are_found_on_every_naming_convention() {
    use fewimu_reconstruction::sites::{placements, SiteMap};
    // (shank, foot, forearm, hand, trunk) per convention, as a two-legged chain each.
    let conventions: [[&str; 5]; 5] = [
        ["ltibia", "lfoot", "lradius", "lwrist", "lowerback"],
        [
            "LeftLeg",
            "LeftFoot",
            "LeftForeArm",
            "LeftHand",
            "LowerBack",
        ],
        ["LowerLeg_L", "Foot_L", "LowerArm_L", "Hand_L", "Spine"],
        [
            "mixamorig:LeftLeg",
            "mixamorig:LeftFoot",
            "mixamorig:LeftForeArm",
            "mixamorig:LeftHand",
            "mixamorig:Spine",
        ],
        ["shin.L", "foot.L", "forearm.L", "hand.L", "spine"],
    ];
    for names in conventions {
        let right: Vec<String> = names[..4]
            .iter()
            .map(|n| {
                n.replace("Left", "Right")
                    .replace("_L", "_R")
                    .replace(".L", ".R")
                    .replacen('l', "r", usize::from(n.starts_with('l')))
            })
            .collect();
        let mut joints = vec![Joint::new("pelvis", None, Vector3::zeros())];
        joints.push(Joint::new(names[4], Some(0), Vector3::new(0.0, 0.1, 0.0)));
        for (side, list) in [
            (names[..4].to_vec(), 0),
            (right.iter().map(|s| s.as_str()).collect(), 1),
        ]
        .into_iter()
        .map(|(l, s)| (s, l))
        {
            let _ = side;
            let base = joints.len();
            joints.push(Joint::new(list[0], Some(0), Vector3::new(0.0, -0.4, 0.0)));
            joints.push(Joint::new(
                list[1],
                Some(base),
                Vector3::new(0.0, -0.4, 0.0),
            ));
            joints.push(Joint::new(list[2], Some(1), Vector3::new(0.3, 0.2, 0.0)));
            joints.push(Joint::new(
                list[3],
                Some(base + 2),
                Vector3::new(0.25, 0.0, 0.0),
            ));
        }
        let s = Skeleton::new(joints).unwrap();
        let p = placements(&s, "test").unwrap_or_else(|e| panic!("{names:?}: {e}"));
        let name = |j: usize| s.joints()[j].name.clone();
        assert_eq!(name(p[0].joint), names[0]);
        assert_eq!(name(p[1].joint), right[0]);
        assert_eq!(name(p[2].joint), names[2]);
        assert_eq!(name(p[3].joint), right[2]);
        assert_eq!(name(p[4].joint), names[4]);
        assert!((p[0].offset_in_joint_m - Vector3::new(0.0, -0.36, 0.0)).norm() < 1e-12);
        assert!((p[3].offset_in_joint_m - Vector3::new(0.25, 0.0, 0.0)).norm() < 1e-12);
        // A site map overrides the rules.
        let map = SiteMap::from_json(&format!(
            r#"{{"left_ankle": {{"joint": "{}", "towards": "{}", "share": 0.5}}, "5": "pelvis"}}"#,
            names[0], names[1]
        ))
        .unwrap();
        let p = fewimu_reconstruction::sites::placements_with(&s, "test", Some(&map)).unwrap();
        assert!((p[0].offset_in_joint_m - Vector3::new(0.0, -0.2, 0.0)).norm() < 1e-12);
        assert_eq!(p[4].joint, 0);
    }
    // Unknown names: the error lists the skeleton's joints.
    let s = Skeleton::new(vec![
        Joint::new("a", None, Vector3::zeros()),
        Joint::new("b", Some(0), Vector3::x()),
    ])
    .unwrap();
    let e = Site::LeftAnkle
        .placement(&s, "odd.bvh")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("odd.bvh") && e.contains("left ankle") && e.contains("joints: a b"),
        "{e}"
    );
    for bad in [
        r#"{"ankle": "a"}"#,
        r#"{"1": {"towards": "b"}}"#,
        r#"{"1": {"joint": "a", "share": 2}}"#,
        "[]",
    ] {
        assert!(SiteMap::from_json(bad).is_err(), "{bad}");
    }
}

#[test]
fn the_trunk_axes_follow_the_skeleton_not_a_convention() {
    use fewimu_reconstruction::sites::trunk_axes;
    let plain = &clips()[0].motion.skeleton;
    let (up, fwd) = trunk_axes(plain, None);
    assert!((up - Vector3::y()).norm() < 0.1, "{up}");
    assert!((fwd - Vector3::z()).norm() < 0.1, "{fwd}");
    // Bandai Namco's layout: bones along +x, left is −y in the pelvis frame.
    let j = |n: &str, p: Option<usize>, x: f64, y: f64| Joint::new(n, p, Vector3::new(x, y, 0.0));
    let s = Skeleton::new(vec![
        j("Hips", None, 0.0, 0.0),
        j("Spine", Some(0), 0.157, 0.0),
        j("Chest", Some(1), 0.09, 0.0),
        j("Neck", Some(2), 0.16, 0.0),
        j("UpperLeg_L", Some(0), -0.02, -0.065),
        j("UpperLeg_R", Some(0), -0.02, 0.065),
    ])
    .unwrap();
    let (up, fwd) = trunk_axes(&s, None);
    assert!((up - Vector3::x()).norm() < 1e-9, "{up}");
    assert!((fwd - Vector3::z()).norm() < 1e-9, "{fwd}");
}

#[test]
fn the_lower_bound_is_the_best_base_pose_by_brute_force() {
    use fewimu_reconstruction::eval::{aligned_positions, eval_joints, lower_bound, posed_base};
    let base = kb();
    let truth = ClipFrames::compute("probe", &probe().motion, 25.0, None).unwrap();
    let sk = skeleton_of(&probe().motion).unwrap();
    let joints = eval_joints(&sk);
    let posed = posed_base(base, &sk, &joints);
    let got = lower_bound(&sk, &posed, &truth);
    // The oracle: every base frame posed again, in f64, no early exit.
    let n = sk.len();
    let (mut sum, mut samples) = (0.0f64, 0usize);
    for f in 0..truth.frames() {
        let t = &truth.rotations[f * n * 4..(f + 1) * n * 4];
        let gt = aligned_positions(&sk, fewimu_kinematics::quaternion_xyzw(&t[..4]), t);
        let mut best = f64::INFINITY;
        for i in 0..base.frames() {
            let rot: Vec<f32> = (0..n)
                .flat_map(|j| {
                    let q = base.rotation(i, j);
                    let q = q.quaternion();
                    [q.i as f32, q.j as f32, q.k as f32, q.w as f32]
                })
                .collect();
            let p = aligned_positions(&sk, base.rotation(i, 0), &rot);
            best = best.min(joints.iter().map(|&j| (p[j] - gt[j]).norm_squared()).sum());
        }
        sum += best * 1e4;
        samples += joints.len();
    }
    let oracle = (sum / samples as f64).sqrt();
    assert_eq!(got.samples, samples);
    assert!(
        (got.rms_cm() - oracle).abs() < 1e-3 * oracle.max(1.0),
        "{} vs {oracle}",
        got.rms_cm()
    );
    assert!(got.rms_cm() > 0.0);
    // No reconstruction from this base can beat it.
    let setup = Setup::standard();
    let input = simulate_input("probe", &probe().motion, &setup, 25.0, None, None).unwrap();
    let base = Arc::new(base.clone());
    let index = Arc::new(FeatureIndex::build(&base, &setup).unwrap());
    let outputs = reconstruct(
        base,
        index,
        &sk,
        ReconstructParams::default(),
        &input.acc_mps2,
        &input.contacts_annotated,
    )
    .unwrap();
    assert!(rms_error(&sk, &truth, &outputs).rms_cm() >= got.rms_cm());
}

/// `m` with every joint renamed `j0`, `j1`, … (no naming rule finds anything).
fn anonymous(m: &Motion) -> Motion {
    let joints = m
        .skeleton
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let mut j = j.clone();
            j.name = format!("j{i}");
            j
        })
        .collect();
    Motion::new(
        Skeleton::new(joints).unwrap(),
        m.rate_hz,
        m.translations_m.clone(),
        m.rotations.clone(),
    )
    .unwrap()
}

#[test]
fn a_site_map_reconstructs_a_skeleton_the_rules_do_not_know_as_the_named_one() {
    use fewimu_reconstruction::{simulate_input_with, SiteMap};
    let s = &clips()[0].motion.skeleton;
    let j = |n: &str| format!("j{}", s.index_of(n).unwrap());
    let map = SiteMap::from_json(&format!(
        r#"{{"1": {{"joint": "{}", "towards": "{}", "share": 0.9}},
            "2": {{"joint": "{}", "towards": "{}", "share": 0.9}},
            "3": {{"joint": "{}", "towards": "{}", "share": 1.0}},
            "4": {{"joint": "{}", "towards": "{}", "share": 1.0}},
            "lower trunk": "{}"}}"#,
        j("ltibia"),
        j("lfoot"),
        j("rtibia"),
        j("rfoot"),
        j("lradius"),
        j("lwrist"),
        j("rradius"),
        j("rwrist"),
        j("lowerback")
    ))
    .unwrap();
    let renamed: Vec<Motion> = clips().iter().map(|c| anonymous(&c.motion)).collect();
    let sources: Vec<ClipSource> = clips()
        .iter()
        .zip(&renamed)
        .zip(NAMES)
        .map(|((c, m), n)| ClipSource {
            name: n.to_owned(),
            actor: None,
            motion: m,
            contacts: Some(c.contacts.clone()),
        })
        .collect();
    // Without the map the rules refuse, naming the site and the joints.
    let e = KnowledgeBase::build(&sources, &BuildParams::default(), &mut |_, _| {}).unwrap_err();
    assert!(
        e.to_string().contains("left ankle") && e.to_string().contains("j0 j1"),
        "{e}"
    );
    let params = BuildParams {
        sites: Some(map.clone()),
        ..BuildParams::default()
    };
    let built = KnowledgeBase::build(&sources, &params, &mut |_, _| {}).unwrap();
    // The base keeps its map through its bytes.
    let base = Arc::new(KnowledgeBase::from_bytes(&built.to_bytes()).unwrap());
    assert_eq!(base.sites(), Some(&map));
    let setup = Setup::standard();
    let p = probe();
    let probe_renamed = anonymous(&p.motion);
    let input = simulate_input_with(
        "probe",
        &probe_renamed,
        &setup,
        25.0,
        Some(&p.contacts),
        None,
        base.sites(),
    )
    .unwrap();
    let named = simulate_input("probe", &p.motion, &setup, 25.0, Some(&p.contacts), None).unwrap();
    let worst = input
        .acc_mps2
        .iter()
        .zip(&named.acc_mps2)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f32::max);
    assert!(
        worst < 1e-3,
        "the map's sensors read as the named ones: {worst}"
    );
    let sk = skeleton_of(&probe_renamed).unwrap();
    let index = Arc::new(FeatureIndex::build(&base, &setup).unwrap());
    let out = reconstruct(
        base,
        index,
        &sk,
        ReconstructParams::default(),
        &input.acc_mps2,
        &input.contacts_annotated,
    )
    .unwrap();
    let named_out = reconstruct(
        Arc::new(kb().clone()),
        Arc::new(FeatureIndex::build(kb(), &setup).unwrap()),
        &skeleton_of(&p.motion).unwrap(),
        ReconstructParams::default(),
        &named.acc_mps2,
        &named.contacts_annotated,
    )
    .unwrap();
    // Scored on the named skeleton (same layout), so the same joints count.
    let named_sk = skeleton_of(&p.motion).unwrap();
    let (a, b) = (
        rms_error(&named_sk, &named.truth, &out).rms_cm(),
        rms_error(&named_sk, &named.truth, &named_out).rms_cm(),
    );
    assert!(
        a.is_finite() && (a - b).abs() < 0.05 * b.max(1.0),
        "{a} vs {b} cm"
    );
}
