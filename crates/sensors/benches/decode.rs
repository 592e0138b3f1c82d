//! Decode throughput (bytes per second) of the Xbus and line-protocol decoders on about
//! 1 MB of encoded procedural IMU samples (three sensors at 100 Hz with packet counter,
//! sample time, acceleration, rate of turn, magnetic field and quaternion; fixed seed, so
//! no shared data is needed), pushed in 64-byte chunks (what a serial port's reads look
//! like) and in one chunk, beside a same-run baseline: a plain scan of the same bytes
//! counting the frame delimiter (`FA` for Xbus, `\n` for the line protocol), so that the
//! figures can be given as ratios.
//!
//! `cargo bench -p fewimu-sensors --bench decode -- --warm-up-time 1 --measurement-time 3`
//! (`--bench decode`: the library's own test harness does not take criterion's options).

#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use fewimu_sensors::encode::{encode, interleave, Options};
use fewimu_sensors::line::{Format, LineDecoder};
use fewimu_sensors::xbus::XbusDecoder;
use fewimu_sensors::{Decoder, Protocol, Sample, SensorInfo};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

const RATE_HZ: f64 = 100.0;
const SENSORS: usize = 3;
const TARGET_BYTES: usize = 1 << 20;

/// `n` samples per sensor of a walking-like signal with sensor noise, interleaved.
fn samples(n: usize) -> Vec<Sample> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
    let per_sensor: Vec<Vec<Sample>> = (0..SENSORS)
        .map(|k| {
            (0..n)
                .map(|i| {
                    let t = i as f64 / RATE_HZ;
                    let w = 2.0 * std::f64::consts::PI * 1.8 * t + k as f64;
                    let mut noise = |sd: f64| (rng.gen::<f64>() - 0.5) * 2.0 * sd;
                    let acc = [
                        (1.5 * w.sin() + noise(0.05)) as f32,
                        (9.81 + 2.0 * (2.0 * w).cos() + noise(0.05)) as f32,
                        (0.8 * w.cos() + noise(0.05)) as f32,
                    ];
                    let gyr = [
                        (0.6 * w.cos() + noise(0.01)) as f32,
                        (0.2 * w.sin() + noise(0.01)) as f32,
                        (0.4 * (2.0 * w).sin() + noise(0.01)) as f32,
                    ];
                    let mag = [
                        (0.3 + noise(0.01)) as f32,
                        (-0.1 + noise(0.01)) as f32,
                        (0.9 + noise(0.01)) as f32,
                    ];
                    let half = 0.1 * w.sin();
                    let quat = [half.cos() as f32, 0.0, 0.0, half.sin() as f32];
                    Sample {
                        sensor: k as u16,
                        counter: Some(i as u64),
                        time_s: Some((i as f64 * 100.0).round() / 10_000.0),
                        acc_mps2: Some(acc),
                        gyr_rads: Some(gyr),
                        mag: Some(mag),
                        quat: Some(quat),
                    }
                })
                .collect()
        })
        .collect();
    interleave(&per_sensor, RATE_HZ)
}

fn sensors() -> Vec<SensorInfo> {
    ["lb", "lw", "rw"]
        .iter()
        .map(|id| SensorInfo {
            id: id.to_string(),
            rate_hz: Some(RATE_HZ),
            device: None,
            mag_unit: "a.u.".into(),
        })
        .collect()
}

/// About [`TARGET_BYTES`] of `protocol`'s bytes, and the samples they hold.
fn stream(protocol: Protocol, format: Format) -> (Vec<u8>, usize) {
    let o = Options {
        line_format: format,
        ..Options::default()
    };
    let probe = encode(protocol, &sensors(), &samples(100), &o).unwrap().0;
    let per_sample = probe.len() as f64 / (100 * SENSORS) as f64;
    let n = (TARGET_BYTES as f64 / per_sample / SENSORS as f64).ceil() as usize;
    let all = samples(n);
    let bytes = encode(protocol, &sensors(), &all, &o).unwrap().0;
    (bytes, all.len())
}

fn decode(mut d: Box<dyn Decoder>, bytes: &[u8], chunk: usize, out: &mut Vec<Sample>) -> u64 {
    out.clear();
    for c in bytes.chunks(chunk) {
        d.push(c, out);
    }
    d.finish(out);
    d.stats().samples
}

fn bench(c: &mut Criterion) {
    let cases: [(&str, Protocol, Format, u8); 3] = [
        ("xbus_f32", Protocol::Xbus, Format::Csv, 0xFA),
        ("line_csv", Protocol::Line, Format::Csv, b'\n'),
        ("line_ndjson", Protocol::Line, Format::Ndjson, b'\n'),
    ];
    for (name, protocol, format, delimiter) in cases {
        let (bytes, n) = stream(protocol, format);
        let mut out = Vec::with_capacity(n);
        // The decoders must decode every sample, or the figures mean nothing.
        let make = || -> Box<dyn Decoder> {
            match protocol {
                Protocol::Xbus => Box::new(XbusDecoder::new()),
                Protocol::Line => Box::new(LineDecoder::new()),
            }
        };
        assert_eq!(decode(make(), &bytes, 64, &mut out), n as u64, "{name}");
        assert_eq!(decode(make(), &bytes, bytes.len(), &mut out), n as u64);
        eprintln!(
            "{name}: {} bytes, {n} samples, {:.1} bytes per sample",
            bytes.len(),
            bytes.len() as f64 / n as f64
        );
        let mut g = c.benchmark_group(format!("decode_{name}_1MB"));
        g.throughput(Throughput::Bytes(bytes.len() as u64));
        g.bench_function("baseline_scan", |b| {
            b.iter(|| {
                black_box(&bytes)
                    .iter()
                    .filter(|&&x| x == delimiter)
                    .count()
            })
        });
        g.bench_function("chunks_64", |b| {
            b.iter(|| decode(make(), black_box(&bytes), 64, &mut out))
        });
        g.bench_function("one_chunk", |b| {
            b.iter(|| decode(make(), black_box(&bytes), bytes.len(), &mut out))
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
