//! Speed of the reconstruction's hot paths, natively, on a base of the kinematics crate's
//! procedural gaits (walk, jog, turn, jumping jacks; 10 s each at 25 Hz) tiled to ~10⁵
//! and ~6·10⁵ frames (`KnowledgeBase::tiled`, timing only): kd-tree build, K = 256 and
//! 4096 queries beside a brute-force linear scan in the same run, the graph update with
//! candidate selection, the synthesis of one frame, and a whole `Reconstructor::push`
//! (setup E, GCCMR, M = 13, I = 64).

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use fewimu_contacts::FootState;
use fewimu_kinematics::gait::{generate, GaitParams};
use fewimu_reconstruction::recon::skeleton_of;
use fewimu_reconstruction::{
    simulate_input, BuildParams, ClipSource, FeatureIndex, Graph, GraphParams, InputFrames,
    KnowledgeBase, ReconstructParams, Reconstructor, Setup, Synthesizer,
};
use std::sync::Arc;
use std::time::Duration;

fn base() -> (KnowledgeBase, InputFrames) {
    let clips: Vec<_> = [
        GaitParams::walk(),
        GaitParams::jog(),
        GaitParams::turn(),
        GaitParams::jumping_jack(),
    ]
    .iter()
    .map(|p| {
        generate(&GaitParams {
            duration_s: 10.0,
            rate_hz: 25.0,
            ..*p
        })
        .unwrap()
    })
    .collect();
    let sources: Vec<ClipSource> = clips
        .iter()
        .enumerate()
        .map(|(i, c)| ClipSource {
            name: format!("gait {i}"),
            actor: None,
            motion: &c.motion,
            contacts: Some(c.contacts.clone()),
        })
        .collect();
    let kb = KnowledgeBase::build(&sources, &BuildParams::default(), &mut |_, _| {}).unwrap();
    let probe = generate(&GaitParams {
        height_m: 1.65,
        speed_mps: 1.1,
        duration_s: 8.0,
        rate_hz: 25.0,
        ..GaitParams::walk()
    })
    .unwrap();
    let input = simulate_input(
        "probe",
        &probe.motion,
        &Setup::standard(),
        25.0,
        Some(&probe.contacts),
        None,
    )
    .unwrap();
    (kb, input)
}

fn tiled(kb: &KnowledgeBase, target: usize) -> KnowledgeBase {
    kb.tiled(target.div_ceil(kb.frames()), 0.05, 1)
}

/// The K nearest by a linear scan over the flat features (the baseline).
fn brute(flat: &[f32], d: usize, q: &[f32], k: usize, dist: &mut Vec<(f32, u32)>) {
    dist.clear();
    dist.extend(flat.chunks_exact(d).enumerate().map(|(i, p)| {
        let s: f32 = p.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum();
        (s, i as u32)
    }));
    dist.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0));
    dist.truncate(k);
}

fn search(c: &mut Criterion) {
    let (small, input) = base();
    let setup = Setup::standard();
    let d = setup.dims();
    for target in [100_000usize, 600_000] {
        let kb = tiled(&small, target);
        let n = kb.frames();
        let mut g = c.benchmark_group(format!("search_{n}_frames_setup_E"));
        g.sample_size(10)
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(2));
        g.bench_function("kdtree_build", |b| {
            b.iter(|| FeatureIndex::build(&kb, &setup).unwrap())
        });
        let index = FeatureIndex::build(&kb, &setup).unwrap();
        let flat = kb.setup_features(&setup);
        for k in [256usize, 4096] {
            let mut out = Vec::new();
            let mut f = 0;
            g.bench_with_input(BenchmarkId::new("kdtree_query", k), &k, |b, &k| {
                b.iter(|| {
                    f = (f + 1) % input.frames();
                    index.nearest(input.frame(f), k, &mut out);
                    out.len()
                })
            });
            let mut dist = Vec::new();
            g.bench_with_input(BenchmarkId::new("baseline_linear_scan", k), &k, |b, &k| {
                b.iter(|| {
                    f = (f + 1) % input.frames();
                    brute(&flat, d, input.frame(f), k, &mut dist);
                    dist.len()
                })
            });
        }
        g.finish();
    }
}

fn pipeline(c: &mut Criterion) {
    let (small, input) = base();
    let kb = Arc::new(tiled(&small, 600_000));
    let setup = Setup::standard();
    let index = Arc::new(FeatureIndex::build(&kb, &setup).unwrap());
    let skeleton = skeleton_of(&input.truth.motion).unwrap();
    let params = ReconstructParams::default();
    let k = fewimu_reconstruction::default_k(kb.frames());
    let want = |c: [FootState; 2]| {
        c.map(|s| match s {
            FootState::Contact => Some(true),
            FootState::NoContact => Some(false),
            FootState::Unreliable => None,
        })
    };
    // Neighbour lists of the whole input, precomputed.
    let nn: Vec<Vec<(u32, f32)>> = (0..input.frames())
        .map(|f| {
            let mut out = Vec::new();
            index.nearest(input.frame(f), k, &mut out);
            out
        })
        .collect();
    let mut g = c.benchmark_group(format!("pipeline_{}_frames_K{k}_setup_E", kb.frames()));
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let mut graph = Graph::new(GraphParams::default(), kb.frames()).unwrap();
    let mut cands = Vec::new();
    let mut f = 0;
    g.bench_function("graph_update_and_64_candidates", |b| {
        b.iter(|| {
            f = (f + 1) % input.frames();
            graph.update(&kb, &nn[f], want(input.contacts_annotated[f]));
            graph.candidates(64, &mut cands);
            cands.len()
        })
    });
    // Candidates of every frame, for the synthesis alone.
    let mut graph = Graph::new(GraphParams::default(), kb.frames()).unwrap();
    let per_frame: Vec<(Vec<(u32, f32)>, f32)> = (0..input.frames())
        .map(|f| {
            graph.update(&kb, &nn[f], want(input.contacts_annotated[f]));
            let mut c = Vec::new();
            graph.candidates(64, &mut c);
            (c, graph.best_sum())
        })
        .collect();
    let mut synth =
        Synthesizer::new(&skeleton, &setup, kb.rate_hz(), params.synth, kb.sites()).unwrap();
    let mut f = 0;
    g.bench_function("synthesis_per_frame", |b| {
        b.iter(|| {
            f = (f + 1) % input.frames();
            if f == 0 {
                synth.reset();
            }
            let (c, scale) = &per_frame[f];
            synth.solve(&kb, c, *scale, input.frame(f)).unwrap().energy
        })
    });
    let mut r = Reconstructor::new(kb.clone(), index.clone(), &skeleton, params).unwrap();
    let mut f = 0;
    g.bench_function("reconstructor_push", |b| {
        b.iter(|| {
            f = (f + 1) % input.frames();
            r.push(input.frame(f), input.contacts_annotated[f])
                .unwrap()
                .best_frame
        })
    });
    g.finish();
}

criterion_group!(benches, search, pipeline);
criterion_main!(benches);
