#![no_main]
//! Encoder → decoder round trip: samples, sensors, protocol, precision or line format and
//! faults all come from the input; the bytes are decoded in chunks whose sizes come from
//! the input. The decoded samples must be exactly the samples neither dropped nor
//! corrupted (fixed-point Xbus: within the format's resolution), with each sensor's packet
//! counter continued, and the counts must be the injected ones: checksum errors = frames
//! corrupted, resyncs = the expected resyncs, dropped packets = the samples lost between a
//! sensor's first and last decoded ones, nothing malformed or truncated.
use fewimu_sensors::encode::{encode, Faults, Options};
use fewimu_sensors::line::{Format, LineDecoder};
use fewimu_sensors::xbus::{Precision, XbusDecoder};
use fewimu_sensors::{Decoder, Protocol, Sample, SensorInfo};
use libfuzzer_sys::fuzz_target;

#[path = "sensors_common.rs"]
mod common;
use common::Bytes;

/// A finite real: the input's f32 bits where they are finite (any value the line
/// protocol's shortest printing must bring back), else a small fixed-point value; for the
/// fixed-point precisions always the small value (they hold ±2048).
fn real(b: &mut Bytes, wide: bool) -> f32 {
    let raw = b.u32();
    let x = f32::from_bits(raw);
    if wide && x.is_finite() {
        x
    } else {
        (raw as u16 as i16) as f32 / 16.0
    }
}

fn triple(b: &mut Bytes, wide: bool) -> [f32; 3] {
    [real(b, wide), real(b, wide), real(b, wide)]
}

fuzz_target!(|data: &[u8]| {
    let (mode, sizes, rest) = common::split(data);
    let mut b = Bytes(rest);
    let protocol = if mode & 1 == 0 {
        Protocol::Xbus
    } else {
        Protocol::Line
    };
    let c = b.u8();
    let precision = [
        Precision::Float32,
        Precision::Fp1220,
        Precision::Fp1632,
        Precision::Float64,
    ][(c & 3) as usize];
    let line_format = if c & 4 == 0 {
        Format::Csv
    } else {
        Format::Ndjson
    };
    let line_checksum = c & 8 == 0;
    let with_counter = c & 16 == 0;
    let digit_free_ids = c & 32 != 0;
    let n_sensors = 1 + (b.u8() % 4) as usize;
    let faults = Faults {
        seed: b.u8() as u64,
        garbage_every: (b.u8() % 6) as usize,
        garbage_len: 1 + b.u16() as usize % 1500,
        corrupt_every: if line_checksum || protocol == Protocol::Xbus {
            (b.u8() % 6) as usize
        } else {
            0
        },
        drop_every: (b.u8() % 6) as usize,
    };
    let starts: Vec<u64> = (0..n_sensors)
        .map(|_| {
            if protocol == Protocol::Xbus {
                b.u16() as u64
            } else {
                b.u32() as u64 * 7
            }
        })
        .collect();
    let wide = matches!(precision, Precision::Float32 | Precision::Float64);
    let mut next = vec![0u64; n_sensors];
    let mut samples = Vec::new();
    while !b.is_empty() && samples.len() < 400 {
        let k = (b.u8() as usize) % n_sensors;
        let mask = b.u8();
        let s = Sample {
            sensor: k as u16,
            counter: with_counter.then(|| starts[k] + next[k]),
            time_s: (mask & 1 != 0).then(|| b.u32() as f64 / 10_000.0),
            acc_mps2: (mask & 2 != 0).then(|| triple(&mut b, wide)),
            gyr_rads: (mask & 4 != 0).then(|| triple(&mut b, wide)),
            mag: (mask & 8 != 0).then(|| triple(&mut b, wide)),
            quat: (mask & 16 != 0).then(|| {
                let [w, x, y] = triple(&mut b, wide);
                [w, x, y, real(&mut b, wide)]
            }),
        };
        next[k] += 1;
        samples.push(s);
    }
    let sensors: Vec<SensorInfo> = (0..n_sensors)
        .map(|k| SensorInfo {
            id: if digit_free_ids {
                ["lb", "lw", "rw", "ch"][k].into()
            } else {
                format!("s{k}")
            },
            rate_hz: Some(100.0),
            device: None,
            mag_unit: "a.u.".into(),
        })
        .collect();
    let o = Options {
        precision,
        line_format,
        line_checksum,
        rate_hz: 100.0,
        faults,
    };
    let Ok((bytes, inj)) = encode(protocol, &sensors, &samples, &o) else {
        return; // e.g. CSV samples without a single channel
    };
    if std::env::var_os("SENSORS_FUZZ_SHOW").is_some() {
        // To report a failing input: the stream as the decoder sees it.
        eprintln!(
            "{protocol:?} {o:?}\nchunk sizes {sizes:?}\n{}",
            String::from_utf8_lossy(&bytes)
        );
        eprintln!(
            "{}",
            bytes
                .iter()
                .map(|b| format!("{b:02X}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }

    // The samples a decoder cannot return, by the documented meaning of the faults.
    let mut lost = vec![false; samples.len()];
    let mut sent = 0;
    for (i, l) in lost.iter_mut().enumerate() {
        if faults.drop_every > 0 && (i + 1) % faults.drop_every == 0 {
            *l = true;
            continue;
        }
        sent += 1;
        *l = faults.corrupt_every > 0 && sent % faults.corrupt_every == 0;
    }
    let lost_at: Vec<usize> = (0..samples.len()).filter(|&i| lost[i]).collect();
    assert_eq!(lost_at, inj.lost_samples, "lost samples vs the report");
    assert_eq!(lost_at.len(), inj.dropped + inj.corrupted, "{inj:?}");

    let make: fn() -> Box<dyn Decoder> = match protocol {
        Protocol::Xbus => || Box::new(XbusDecoder::new()),
        Protocol::Line => || Box::new(LineDecoder::new()),
    };
    let run = common::decode(make(), &bytes, sizes);
    let st = run.stats;

    // Expected samples: the survivors, counters continued from each sensor's first one.
    let mut first: Vec<Option<u64>> = vec![None; n_sensors];
    let mut expected = Vec::new();
    let mut gaps = 0u64;
    let mut last: Vec<Option<u64>> = vec![None; n_sensors];
    for (s, _) in samples.iter().zip(&lost).filter(|(_, &l)| !l) {
        let k = s.sensor as usize;
        let mut e = *s;
        if let Some(c) = s.counter {
            let c0 = *first[k].get_or_insert(c);
            let base = if protocol == Protocol::Xbus {
                c0 % 65536
            } else {
                c0
            };
            let u = base + (c - c0);
            if let Some(l) = last[k] {
                gaps += u - l - 1;
            }
            last[k] = Some(u);
            e.counter = Some(u);
        }
        expected.push(e);
    }
    // A complete, valid message can hide in a frame's data (a fuzzer makes such data
    // easily; on real data it takes 5 exact bytes, e.g. `FA 10 F0 00 00`). Xbus framing
    // cannot tell it from a real message: once a damaged frame makes the decoder search
    // through such data it reads it (docs/sensors.md, "Resynchronisation and false
    // preambles"), and the exact counts below no longer hold. Such a stream is recognised
    // here without the decoder: it holds more valid messages, at any offset, than were sent.
    let sent_messages = (inj.frames - inj.corrupted + inj.messages) as u64;
    if protocol == Protocol::Xbus {
        let valid_anywhere = (0..bytes.len())
            .filter(|&i| fewimu_sensors::xbus::message_at(&bytes, i))
            .count() as u64;
        if valid_anywhere > sent_messages {
            assert_eq!(st.samples, run.samples.len() as u64, "{st:?}");
            assert_eq!(st.bytes, bytes.len() as u64);
            return;
        }
    }
    assert_eq!(
        run.samples.len(),
        expected.len(),
        "samples decoded: {st:?} {inj:?}"
    );
    for (i, (d, e)) in run.samples.iter().zip(&expected).enumerate() {
        let exact = common::bits(e);
        if protocol == Protocol::Line || wide {
            assert_eq!(*d, exact, "sample {i}: decoded vs sent");
        } else {
            assert_eq!(
                (d.sensor, d.counter, d.time_s),
                (exact.sensor, exact.counter, exact.time_s),
                "sample {i}"
            );
            // Fixed point: within half a step (2^-21 for 12.20) plus the f32 rounding.
            fn close(a: Option<&[u32]>, b: Option<&[f32]>) -> bool {
                match (a, b) {
                    (None, None) => true,
                    (Some(a), Some(b)) => a
                        .iter()
                        .zip(b)
                        .all(|(&x, &y)| (f32::from_bits(x) - y).abs() <= 1e-6 + y.abs() * 2.5e-7),
                    _ => false,
                }
            }
            let ok = close(
                d.acc.as_ref().map(|v| &v[..]),
                e.acc_mps2.as_ref().map(|v| &v[..]),
            ) && close(
                d.gyr.as_ref().map(|v| &v[..]),
                e.gyr_rads.as_ref().map(|v| &v[..]),
            ) && close(
                d.mag.as_ref().map(|v| &v[..]),
                e.mag.as_ref().map(|v| &v[..]),
            ) && close(
                d.quat.as_ref().map(|v| &v[..]),
                e.quat.as_ref().map(|v| &v[..]),
            );
            assert!(ok, "sample {i}: {d:?} vs {e:?}");
        }
    }
    assert_eq!(st.samples, expected.len() as u64);
    assert_eq!(run.sensors.len(), n_sensors, "sensors: {:?}", run.sensors);
    if protocol == Protocol::Line {
        let ids: Vec<&str> = run.sensors.iter().map(|s| s.id.as_str()).collect();
        let want: Vec<&str> = sensors.iter().map(|s| s.id.as_str()).collect();
        assert_eq!(ids, want);
    }
    assert!(
        run.sensors.iter().all(|s| s.rate_hz == Some(100.0)),
        "{:?}",
        run.sensors
    );
    assert_eq!(
        st.checksum_errors, inj.corrupted as u64,
        "checksum errors vs corrupted: {st:?} {inj:?}"
    );
    assert_eq!(
        st.resyncs, inj.expected_resyncs as u64,
        "resyncs vs expected: {st:?} {inj:?}"
    );
    assert_eq!(
        st.dropped_packets, gaps,
        "dropped packets vs lost between decoded: {st:?} {inj:?}"
    );
    assert_eq!((st.malformed, st.truncated_bytes), (0, 0), "{st:?}");
    assert_eq!(
        st.messages,
        (inj.frames - inj.corrupted + inj.messages) as u64,
        "messages: {st:?} {inj:?}"
    );
    assert_eq!(st.bytes, bytes.len() as u64);
});
