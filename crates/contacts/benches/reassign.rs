//! The reassigned spectrogram (two FFTs per frame and the reassignment) against the
//! baseline of a plain power spectrogram (one FFT per frame) in the same run, on one
//! minute of a 25 Hz gait-like signal (the dissertation's rate after pre-processing).

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use fewimu_contacts::ReassignParams;
use rustfft::num_complex::Complex32;
use rustfft::FftPlanner;

fn signal(n: usize) -> Vec<f32> {
    (0..n)
        .map(|i| {
            let t = i as f32 / 25.0;
            (std::f32::consts::TAU * 1.8 * t).sin() + 0.4 * (std::f32::consts::TAU * 0.9 * t).sin()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let x = signal(25 * 60);
    let p = ReassignParams::new(25.0);
    let r = p.check().unwrap();
    let mut g = c.benchmark_group("reassign_1min_25Hz");
    g.throughput(Throughput::Elements(x.len() as u64));
    g.bench_function("baseline_power_spectrogram", |b| {
        let fft = FftPlanner::<f32>::new().plan_fft_forward(p.fft_len);
        let h: Vec<f32> = (0..p.window)
            .map(|m| 0.5 - 0.5 * (std::f32::consts::TAU * m as f32 / (p.window - 1) as f32).cos())
            .collect();
        let mut buf = vec![Complex32::default(); p.fft_len];
        let mut scratch = vec![Complex32::default(); fft.get_inplace_scratch_len()];
        b.iter(|| {
            let mut total = 0.0f32;
            for f in 0..r.frames_for(x.len()) {
                for (m, c) in buf.iter_mut().enumerate() {
                    *c = if m < p.window {
                        Complex32::new(h[m] * x[f + m], 0.0)
                    } else {
                        Complex32::default()
                    };
                }
                fft.process_with_scratch(&mut buf, &mut scratch);
                total += buf[..=p.fft_len / 2]
                    .iter()
                    .map(|c| c.norm_sqr())
                    .sum::<f32>();
            }
            total
        })
    });
    g.bench_function("reassigned", |b| b.iter(|| r.process(&x).unwrap().len()));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
