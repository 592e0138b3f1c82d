//! Forward kinematics and virtual IMUs, in joint-frames per second, beside a baseline
//! measured in the same run: FK with homogeneous 4×4 matrices (nalgebra `Matrix4`), the
//! textbook formulation.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use fewimu_kinematics::{demo, resample, simulate, Gravity, Motion, VirtualSensor};
use nalgebra::{Matrix4, Translation3};
use std::hint::black_box;

fn demo_motion(frames: usize, rate: f64) -> Motion {
    demo::walk_motion(frames, rate).expect("valid demo motion")
}

fn fk_matrices(m: &Motion) -> Vec<f32> {
    let n = m.skeleton.len();
    let mut out = Vec::with_capacity(m.frames() * n * 3);
    let mut world = vec![Matrix4::<f64>::identity(); n];
    for f in 0..m.frames() {
        for (j, joint) in m.skeleton.joints().iter().enumerate() {
            let local = Translation3::from(m.translation(f, j)).to_homogeneous()
                * m.rotation(f, j).to_homogeneous();
            world[j] = match joint.parent {
                None => local,
                Some(p) => world[p] * local,
            };
            out.extend([
                world[j][(0, 3)] as f32,
                world[j][(1, 3)] as f32,
                world[j][(2, 3)] as f32,
            ]);
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    let m = demo_motion(12_000, 120.0); // 100 s at 120 Hz, 21 joints
    let joint_frames = (m.frames() * m.skeleton.len()) as u64;
    let mut g = c.benchmark_group("fk_21_joints_12k_frames");
    g.throughput(Throughput::Elements(joint_frames));
    g.bench_function("baseline_matrix4", |b| {
        b.iter(|| fk_matrices(black_box(&m)))
    });
    g.bench_function("fewimu_forward_kinematics", |b| {
        b.iter(|| black_box(&m).forward_kinematics())
    });
    g.finish();

    let mut g = c.benchmark_group("virtual_imu_3_sensors_12k_frames");
    g.throughput(Throughput::Elements(m.frames() as u64));
    let sensors: Vec<VirtualSensor> = ["l_wrist", "r_wrist", "hips"]
        .iter()
        .map(|n| VirtualSensor::at_joint(*n, m.skeleton.index_of(n).expect("demo joint")))
        .collect();
    g.bench_function("baseline_forward_kinematics", |b| {
        b.iter(|| black_box(&m).forward_kinematics())
    });
    g.bench_function("fewimu_simulate", |b| {
        b.iter(|| simulate(black_box(&m), &sensors, Gravity::default()))
    });
    g.bench_function("fewimu_resample_120_to_25hz", |b| {
        b.iter(|| resample(black_box(&m), 25.0))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
