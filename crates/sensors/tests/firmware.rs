//! The reference firmware (`firmware/fewimu-line/fewimu-line.ino`) cannot be built for a
//! board here (no Arduino toolchain), so its emulator (`firmware/emulate.mjs`, a
//! line-for-line transcription of the sketch's formatting) stands for it: its output must
//! decode with no error, declare what the sketch declares, keep its counter continuous
//! and hold the values of its synthetic signal. The two files must agree on the header
//! and the scale factors, and the sketch itself, built for the host with g++ against the
//! minimal Arduino core of `firmware/host/` and fed the emulator's raw counts, must print
//! exactly the emulator's bytes. Skips with a message when `node` (or, for the host
//! build, `g++`) is not installed.

#![allow(missing_docs, clippy::unwrap_used)]

use std::path::PathBuf;
use std::process::Command;

use fewimu_sensors::calibrate::{calibrate_still, StillParams};
use fewimu_sensors::line::LineDecoder;
use fewimu_sensors::{Decoder, EventKind, Sample};

const G: f32 = 9.80665;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The emulator's stdout, or `None` without node.
fn emulate(args: &[&str]) -> Option<Vec<u8>> {
    let out = match Command::new("node")
        .arg(root().join("firmware/emulate.mjs"))
        .args(args)
        .output()
    {
        Ok(o) => o,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            eprintln!("firmware test: node is not installed; skipped");
            return None;
        }
        Err(e) => panic!("node firmware/emulate.mjs: {e}"),
    };
    assert!(
        out.status.success(),
        "emulate.mjs failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(out.stdout)
}

/// Decodes in 61-byte reads (a serial port's chunks, frames split anywhere).
fn decode(bytes: &[u8]) -> (LineDecoder, Vec<Sample>, Vec<fewimu_sensors::Event>) {
    let mut d = LineDecoder::new();
    let mut out = Vec::new();
    for c in bytes.chunks(61) {
        d.push(c, &mut out);
    }
    d.finish(&mut out);
    let events = d.drain_events();
    (d, out, events)
}

/// The string literals between `start` and the next `;` of `text`, concatenated.
fn literal_after(text: &str, start: &str) -> String {
    let from = text
        .find(start)
        .unwrap_or_else(|| panic!("{start} not found"));
    let span = &text[from + start.len()..];
    let span = &span[..span.find(';').unwrap()];
    span.split('"').skip(1).step_by(2).collect()
}

#[test]
fn sketch_and_emulator_agree() {
    let ino = std::fs::read_to_string(root().join("firmware/fewimu-line/fewimu-line.ino")).unwrap();
    let mjs = std::fs::read_to_string(root().join("firmware/emulate.mjs")).unwrap();
    let header = literal_after(&ino, "const char HEADER[] =");
    assert!(header.starts_with("#fewimu-line 1 "), "{header}");
    assert_eq!(header, literal_after(&mjs, "const HEADER ="));
    for constant in ["ACC_NUM", "GYR_NUM"] {
        let of = |text: &str| {
            let l = text
                .lines()
                .find(|l| l.contains(&format!("{constant} =")))
                .unwrap();
            let l = &l[l.find(constant).unwrap()..];
            l.trim_end_matches(';').to_string()
        };
        assert_eq!(of(&ino), of(&mjs), "{constant}");
    }
    for name in ["RATE_HZ", "HEADER_EVERY_S"] {
        let value = |text: &str| -> String {
            let l = text
                .lines()
                .find(|l| l.starts_with("const") && l.contains(&format!(" {name} =")))
                .unwrap_or_else(|| panic!("{name}"));
            let v = &l[l.find('=').unwrap() + 1..];
            v[..v.find(';').unwrap()].trim().to_string()
        };
        assert_eq!(value(&ino), value(&mjs), "{name}");
    }
    assert!(header.contains(&format!("rate_hz={}", 100)));
}

#[test]
// A native test feeding a child process: the thread that writes its stdin never runs on
// wasm.
#[allow(clippy::disallowed_methods)]
fn sketch_built_for_the_host_prints_the_emulators_bytes() {
    let Some(expected) = emulate(&["--seconds", "25"]) else {
        return;
    };
    let raw = emulate(&["--seconds", "25", "--raw"]).unwrap();
    let dir = std::env::temp_dir().join(format!("fewimu-firmware-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join("fewimu-line-host");
    let r = root();
    let built = match Command::new("g++")
        .args(["-std=c++17", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(r.join("firmware/host"))
        .args(["-include", "Arduino.h", "-x", "c++"])
        .arg(r.join("firmware/fewimu-line/fewimu-line.ino"))
        .args(["-x", "none"])
        .arg(r.join("firmware/host/host.cpp"))
        .arg("-o")
        .arg(&exe)
        .output()
    {
        Ok(o) => o,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            eprintln!("firmware test: g++ is not installed; the host build is skipped");
            return;
        }
        Err(e) => panic!("g++: {e}"),
    };
    assert!(
        built.status.success(),
        "the sketch does not build for the host:\n{}",
        String::from_utf8_lossy(&built.stderr)
    );
    let mut child = Command::new(&exe)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        use std::io::Write;
        stdin.write_all(&raw).unwrap();
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(out.status.success());
    assert_eq!(out.stdout.len(), expected.len());
    if let Some(i) = (0..expected.len()).find(|&i| out.stdout[i] != expected[i]) {
        let line = expected[..i].iter().filter(|&&b| b == b'\n').count() + 1;
        panic!("the sketch and emulate.mjs differ at byte {i} (line {line})");
    }
}

#[test]
fn emulated_firmware_decodes_cleanly() {
    let Some(bytes) = emulate(&["--seconds", "25"]) else {
        return;
    };
    let (d, samples, events) = decode(&bytes);
    let st = d.stats();
    assert_eq!(st.bytes, bytes.len() as u64);
    assert_eq!(
        (
            st.malformed,
            st.checksum_errors,
            st.resyncs,
            st.dropped_packets
        ),
        (0, 0, 0, 0),
        "{st:?} {events:?}"
    );
    assert_eq!((st.discarded_bytes, st.truncated_bytes), (0, 0), "{st:?}");
    assert_eq!(samples.len(), 2500);
    // The header at start and every 10 s; the decoder's sensor is the sketch's.
    let headers = events
        .iter()
        .filter(|e| e.kind == EventKind::Header)
        .count();
    assert_eq!(headers, 3, "{events:?}");
    assert!(
        events.iter().all(|e| e.kind == EventKind::Header),
        "{events:?}"
    );
    let sensors = d.sensors();
    assert_eq!(sensors.len(), 1);
    assert_eq!(sensors[0].id, "imu0");
    assert_eq!(sensors[0].rate_hz, Some(100.0));
    assert_eq!(sensors[0].device.as_deref(), Some("MPU-6050"));
    let h = d.header().unwrap();
    assert!(h.acc_in_g && h.gyr_in_deg && h.checksum);
    assert_eq!(h.counter_mod, 1 << 32);

    // Counter continuity across the repeated headers.
    for (i, s) in samples.iter().enumerate() {
        assert_eq!(s.sensor, 0);
        assert_eq!(s.counter, Some(i as u64), "sample {i}");
        assert!(s.time_s.is_none() && s.mag.is_none() && s.quat.is_none());
    }

    // Values within the emulated signal (in m/s² and rad/s now): 0.5 g, 0.25 g and
    // 1 ± 0.75 g; 90, 45 and 180 deg/s; ±4 counts of noise and the printing's rounding.
    let acc_noise = 5.0 / 4096.0 * G;
    let gyr_noise = (5.0 / 65.5f32).to_radians();
    let acc_lim = [(-0.5, 0.5), (-0.25, 0.25), (0.25, 1.75)];
    let gyr_lim = [90.0f32, 45.0, 180.0];
    let (mut acc_max, mut gyr_max) = ([0.0f32; 3], [0.0f32; 3]);
    for s in &samples {
        let a = s.acc_mps2.unwrap();
        let w = s.gyr_rads.unwrap();
        for k in 0..3 {
            let (lo, hi) = acc_lim[k];
            assert!(
                a[k] >= lo * G - acc_noise && a[k] <= hi * G + acc_noise,
                "acc {a:?} at {:?}",
                s.counter
            );
            assert!(
                w[k].abs() <= gyr_lim[k].to_radians() + gyr_noise,
                "gyr {w:?} at {:?}",
                s.counter
            );
            acc_max[k] = acc_max[k].max((a[k] - if k == 2 { G } else { 0.0 }).abs());
            gyr_max[k] = gyr_max[k].max(w[k].abs());
        }
    }
    // ... and the sines reached their amplitudes (the signal is really there).
    for k in 0..3 {
        let amp = [0.5, 0.25, 0.75][k] * G;
        assert!(acc_max[k] > 0.98 * amp, "acc axis {k}: {}", acc_max[k]);
        assert!(gyr_max[k] > 0.98 * gyr_lim[k].to_radians(), "gyr axis {k}");
    }

    // The first two seconds are still: a calibration finds gravity on +z and no bias.
    let still = &samples[..200];
    let acc: Vec<f32> = still.iter().flat_map(|s| s.acc_mps2.unwrap()).collect();
    let gyr: Vec<f32> = still.iter().flat_map(|s| s.gyr_rads.unwrap()).collect();
    let c = calibrate_still(&acc, &gyr, 100.0, None, &StillParams::default()).unwrap();
    assert!(c.gravity[2] > 0.9999, "{:?}", c.gravity);
    assert!(
        (c.acc_norm_mps2 - 9.80665).abs() < 0.01,
        "{}",
        c.acc_norm_mps2
    );
    assert!(
        c.gyro_bias_rads.iter().all(|b| b.abs() < 2e-4),
        "{:?}",
        c.gyro_bias_rads
    );
}

#[test]
fn emulated_skipped_slots_are_dropped_packets() {
    let Some(bytes) = emulate(&["--seconds", "25", "--skip-every", "7", "--signal", "still"])
    else {
        return;
    };
    let (d, samples, _) = decode(&bytes);
    let st = d.stats();
    assert_eq!(
        (st.malformed, st.checksum_errors, st.resyncs),
        (0, 0, 0),
        "{st:?}"
    );
    let served: Vec<u64> = (0..2500u64).filter(|i| (i + 1) % 7 != 0).collect();
    let counters: Vec<u64> = samples.iter().map(|s| s.counter.unwrap()).collect();
    assert_eq!(counters, served);
    // Every skipped slot between two served ones of the same header session is counted
    // (a repeated header starts the counter afresh, so a gap across one is not).
    let expected = served
        .windows(2)
        .filter(|w| w[0] / 1000 == w[1] / 1000)
        .map(|w| w[1] - w[0] - 1)
        .sum::<u64>();
    assert_eq!(st.dropped_packets, expected);
    // 357 slots skipped; slot 1000 is the first of the second header session, so its gap
    // is not seen.
    assert_eq!(expected, 356);
}
