//! The causal detector (batch, and pushed 10 samples at a time as the live worker does)
//! against the baseline of the offline step detector in the same run, on ten minutes of
//! a synthetic 100 Hz walk (gait-like vertical, forward and lateral accelerations, roll).

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use fewimu_contacts::causal::CausalDetector;
use fewimu_contacts::{detect, detect_causal, CausalParams, GaitParams, TrunkImu};

/// `(acc, gyr)`: a walk at 1.8 steps/s with a heel-strike transient per step.
fn walk(n: usize) -> (Vec<f32>, Vec<f32>) {
    let (mut acc, mut gyr) = (Vec::with_capacity(3 * n), Vec::with_capacity(3 * n));
    for i in 0..n {
        let t = i as f32 / 100.0;
        let phase = (t * 1.8).fract();
        let strike = (-phase / 0.05).exp();
        let side = if (t * 0.9).fract() < 0.5 { 1.0 } else { -1.0 };
        let sway = side * (std::f32::consts::PI * phase).sin();
        acc.extend_from_slice(&[0.8 * sway, 9.81 + 3.0 * strike, -2.0 * strike]);
        gyr.extend_from_slice(&[0.01, 0.02 * sway, 0.15 * sway]);
    }
    (acc, gyr)
}

fn bench(c: &mut Criterion) {
    let (acc, gyr) = walk(100 * 600);
    let imu = TrunkImu::new(100.0, &acc, &gyr).unwrap();
    let mut g = c.benchmark_group("contacts_10min_100Hz");
    g.throughput(Throughput::Elements((acc.len() / 3) as u64));
    g.sample_size(10);
    g.bench_function("baseline_offline_gait", |b| {
        b.iter(|| detect(&imu, &GaitParams::default()).unwrap().steps.len())
    });
    g.bench_function("causal_batch", |b| {
        b.iter(|| {
            detect_causal(&imu, &CausalParams::default())
                .unwrap()
                .steps
                .len()
        })
    });
    g.bench_function("causal_stream_10_per_push", |b| {
        b.iter(|| {
            let mut d = CausalDetector::new(100.0, CausalParams::default()).unwrap();
            let mut steps = 0;
            for (a, w) in acc.chunks(30).zip(gyr.chunks(30)) {
                steps += d.push(a, w).unwrap().steps.len();
            }
            steps + d.finish().unwrap().steps.len()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
