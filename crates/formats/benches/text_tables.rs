//! Parsing throughput of the table readers (TRC, Xsens MT / Awinda, GENEActiv,
//! Mobilise-D) on real files, beside a baseline over the same bytes (counting lines and
//! delimiter-separated fields). Skips when the shared data is absent.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use fewimu_formats::{imu_text, trc};
use std::hint::black_box;
use std::path::PathBuf;

fn data_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("FEWIMU_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"));
    dir.is_dir().then_some(dir)
}

fn baseline(bytes: &[u8]) -> (usize, usize) {
    let lines = bytes.iter().filter(|&&b| b == b'\n').count();
    let fields = bytes
        .split(|&b| b == b'\t' || b == b',' || b == b'\n')
        .filter(|t| !t.is_empty())
        .count();
    (lines, fields)
}

fn bench(c: &mut Criterion) {
    let Some(dir) = data_dir() else {
        eprintln!("skipped: no shared data (set FEWIMU_DATA)");
        return;
    };
    type Reader = fn(&[u8]) -> bool;
    let cases: [(&str, &str, Reader); 5] = [
        ("trc subject01_walk1", "opensim_trc/gait2354_subject01/subject01_walk1.trc", |b| trc::read_trc(b).is_ok()),
        ("xsens_mt 00B42268", "xsens_mt_opensense_example/MT_012005D6_009-001_00B42268.txt", |b| imu_text::read(b).is_ok()),
        ("xsens_awinda 6-1_lb (gaps)", "voisard2023_ipol_gait_imu/GaitData/6-1_lb.txt", |b| imu_text::read(b).is_ok()),
        ("geneactiv demo_data", "gaitpy_demo_lumbar/demo_data.csv", |b| imu_text::read(b).is_ok()),
        ("mobilised HA_001 Test11", "mobgap_tvs_lab_example/HA_001/derived_csv/TimeMeasure1_Test11_Trial1_lowerback_imu.csv", |b| imu_text::read(b).is_ok()),
    ];
    for (name, rel, reader) in cases {
        let Ok(bytes) = std::fs::read(dir.join(rel)) else {
            eprintln!("skipped {name}: {rel} not found");
            continue;
        };
        assert!(reader(&bytes), "{rel} must read");
        let mut g = c.benchmark_group(format!("{name} ({} kB)", bytes.len() / 1000));
        g.throughput(Throughput::Bytes(bytes.len() as u64));
        g.bench_function("read", |b| b.iter(|| reader(black_box(&bytes))));
        g.bench_function("baseline: count lines and fields", |b| {
            b.iter(|| baseline(black_box(&bytes)))
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
