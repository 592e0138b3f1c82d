//! The step detector: on a synthetic walk whose contacts are known, in streaming form
//! against the batch form on real recordings, and on bad input.

#![allow(clippy::unwrap_used)]

use fewimu_contacts::gait::{detect, GaitParams};
use fewimu_contacts::stream::StreamingDetector;
use fewimu_contacts::{Error, FootState, TrunkImu};
use fewimu_testdata::data_dir;

mod common;
use common::{synthetic_walk, voisard, G};

fn xsens_back() -> GaitParams {
    GaitParams {
        forward_axis: [0.0, 0.0, -1.0],
        ..GaitParams::default()
    }
}

#[test]
fn finds_every_synthetic_contact_and_its_foot() {
    for (rate, step_s) in [(100.0, 0.55), (60.0, 0.62), (128.0, 0.48)] {
        let (acc, gyr, ics) = synthetic_walk(rate, 20.0, 2.0, step_s);
        let imu = TrunkImu::new(rate, &acc, &gyr).unwrap();
        let c = detect(&imu, &xsens_back()).unwrap();
        for (ic, foot) in &ics {
            let s = c
                .steps
                .iter()
                .min_by_key(|s| (s.ic as i64 - *ic as i64).abs())
                .unwrap();
            let err_s = (s.ic as f64 - *ic as f64).abs() / rate;
            assert!(err_s <= 0.04, "rate {rate}: contact at {} vs {ic}", s.ic);
            assert_eq!(s.foot, *foot, "rate {rate}: step at {ic}");
        }
        // Nothing while standing before the walk; at most one spurious contact where the
        // synthetic walk stops abruptly.
        assert!(
            c.steps[0].ic + 5 >= ics[0].0,
            "rate {rate}: {:?}",
            c.steps[0]
        );
        assert!(
            c.steps.len() <= ics.len() + 1,
            "rate {rate}: {} steps",
            c.steps.len()
        );
        // Inside a step the striking foot is down; after the double support the other
        // is in the air.
        let (ic, foot) = ics[3];
        let next = ics[4].0;
        let mid = (ic + next) / 2;
        assert_eq!(c.of(foot)[mid], FootState::Contact);
        assert_eq!(c.of(foot.other())[mid], FootState::NoContact);
        assert_eq!(
            c.of(foot.other())[ic + 2],
            FootState::Contact,
            "double support"
        );
        // Standing still before the first step: both feet down.
        assert_eq!(c.left[(0.5 * rate) as usize], FootState::Contact);
        assert_eq!(c.right[(0.5 * rate) as usize], FootState::Contact);
        assert!(c.key_frames.len() >= ics.len() - 1);
    }
}

#[test]
fn a_sensor_worn_another_way_gives_the_same_steps() {
    let (acc, gyr, _) = synthetic_walk(100.0, 16.0, 2.0, 0.55);
    let imu = TrunkImu::new(100.0, &acc, &gyr).unwrap();
    let base = detect(&imu, &xsens_back()).unwrap();
    // Rotate the sensor frame (a proper rotation: 120° about (1, 1, 1), which permutes
    // the axes x → y → z → x) and its forward axis with it.
    let rot =
        |v: &[f32]| -> Vec<f32> { v.chunks_exact(3).flat_map(|a| [a[2], a[0], a[1]]).collect() };
    let (acc2, gyr2) = (rot(&acc), rot(&gyr));
    let imu2 = TrunkImu::new(100.0, &acc2, &gyr2).unwrap();
    let f = xsens_back().forward_axis;
    let turned = GaitParams {
        forward_axis: [f[2], f[0], f[1]],
        ..GaitParams::default()
    };
    let c = detect(&imu2, &turned).unwrap();
    assert_eq!(c.steps.len(), base.steps.len());
    for (a, b) in c.steps.iter().zip(&base.steps) {
        assert_eq!((a.ic, a.foot), (b.ic, b.foot));
    }
    // The wrong forward axis (backwards) swaps the sway cue's sign: every foot flips.
    let backwards = GaitParams {
        forward_axis: [-f[2], -f[0], -f[1]],
        ..GaitParams::default()
    };
    let c = detect(&imu2, &backwards).unwrap();
    let near: Vec<_> = c
        .steps
        .iter()
        .filter_map(|s| {
            base.steps
                .iter()
                .find(|b| b.ic.abs_diff(s.ic) <= 3)
                .map(|b| (s.foot, b.foot))
        })
        .collect();
    assert!(!near.is_empty());
    assert!(near.iter().all(|(a, b)| *a == b.other()), "{near:?}");
}

#[test]
fn streaming_gives_the_batch_result_whatever_the_chunk_sizes() {
    let Some(dir) = data_dir() else { return };
    // 7-1 has packet gaps; 1-1 is clean.
    for trial in ["1-1", "7-1"] {
        let (acc, gyr) = voisard(&dir, trial);
        let imu = TrunkImu::new(100.0, &acc, &gyr).unwrap();
        let batch = detect(&imu, &xsens_back()).unwrap();
        let mut s = StreamingDetector::new(100.0, xsens_back()).unwrap();
        let (mut left, mut right, mut steps) = (Vec::new(), Vec::new(), Vec::new());
        let mut seed = 12345u64;
        let mut at = 0;
        let n = acc.len() / 3;
        let mut latency_seen = 0usize;
        while at < n {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let k = 1 + (seed >> 33) as usize % 40;
            let end = (at + k).min(n);
            let u = s
                .push(&acc[3 * at..3 * end], &gyr[3 * at..3 * end])
                .unwrap();
            assert_eq!(u.first_frame, left.len());
            left.extend(u.left);
            right.extend(u.right);
            steps.extend(u.steps);
            at = end;
            latency_seen = latency_seen.max(at - s.final_frames());
        }
        let u = s.finish().unwrap();
        left.extend(u.left);
        right.extend(u.right);
        steps.extend(u.steps);
        assert_eq!(left, batch.left, "{trial}: left states");
        assert_eq!(right, batch.right, "{trial}: right states");
        assert_eq!(steps, batch.steps, "{trial}: steps");
        // Bounded latency: never more than the lookahead plus one batch (0.5 s) plus one chunk.
        let bound = ((s.latency_s() + 0.5) * 100.0).ceil() as usize + 40;
        assert!(
            latency_seen <= bound,
            "{trial}: latency {latency_seen} > {bound} samples"
        );
        assert!(s.latency_s() < 8.0, "latency {} s", s.latency_s());
    }
}

#[test]
fn a_bad_chunk_is_refused_whole_and_names_the_stream_sample() {
    let (acc, gyr, _) = synthetic_walk(100.0, 8.0, 2.0, 0.55);
    let mut s = StreamingDetector::new(100.0, xsens_back()).unwrap();
    s.push(&acc[..300], &gyr[..300]).unwrap();
    let mut bad = gyr[300..600].to_vec();
    bad[3 * 7 + 2] = f32::NAN;
    let e = s.push(&acc[300..600], &bad).unwrap_err();
    assert_eq!(
        e.to_string(),
        "gyroscope sample 107 (axis 2) is NaN, not a finite number (fill gaps first)"
    );
    assert_eq!(s.samples(), 100, "nothing of the bad chunk is kept");
    assert!(matches!(
        s.push(&acc[..3], &gyr[..6]),
        Err(Error::LengthMismatch { acc: 1, gyr: 2 })
    ));
    assert!(StreamingDetector::new(5.0, xsens_back()).is_err());
}

#[test]
fn bad_input_gets_a_clear_error_never_an_all_unreliable_result() {
    let (acc, gyr, _) = synthetic_walk(100.0, 8.0, 2.0, 0.55);
    let msg = |r: Result<TrunkImu<'_>, Error>| r.unwrap_err().to_string();
    assert_eq!(
        msg(TrunkImu::new(100.0, &acc[..3 * 200], &gyr[..3 * 200])),
        "2.00 s recorded (200 samples at 100 Hz): the detectors need at least 3 s"
    );
    assert!(msg(TrunkImu::new(10.0, &acc, &gyr)).starts_with("rate_hz = 10 is out of range"));
    assert!(msg(TrunkImu::new(f64::NAN, &acc, &gyr)).starts_with("rate_hz = NaN"));
    let mut nan = acc.clone();
    nan[3 * 250 + 1] = f32::NAN;
    assert_eq!(
        msg(TrunkImu::new(100.0, &nan, &gyr)),
        "acceleration sample 250 (axis 1) is NaN, not a finite number (fill gaps first)"
    );
    assert_eq!(
        msg(TrunkImu::new(100.0, &acc, &[])),
        "the gyroscope is absent: left/right needs the trunk's angular velocity"
    );
    let zeros = vec![0.0; gyr.len()];
    assert!(msg(TrunkImu::new(100.0, &acc, &zeros)).contains("zero throughout"));
    assert_eq!(
        msg(TrunkImu::new(100.0, &acc, &gyr[..gyr.len() - 3])),
        "the acceleration has 800 samples but the gyroscope 799"
    );
    assert!(msg(TrunkImu::new(100.0, &acc[..acc.len() - 1], &gyr))
        .contains("not whole x, y, z triples"));
    let in_g: Vec<f32> = acc.iter().map(|a| a / G).collect();
    assert!(msg(TrunkImu::new(100.0, &in_g, &gyr)).contains("is it in g"));
    let imu = TrunkImu::new(100.0, &acc, &gyr).unwrap();
    let bad = GaitParams {
        forward_axis: [0.0; 3],
        ..xsens_back()
    };
    assert!(detect(&imu, &bad)
        .unwrap_err()
        .to_string()
        .starts_with("forward_axis"));
}
