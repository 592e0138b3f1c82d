//! The causal detector: contacts and feet of a synthetic walk whose contacts are known;
//! on real recordings, the stream equals the batch form whatever the chunk sizes, the
//! latency holds, and no frame depends on input later than the latency; bad input.

#![allow(clippy::unwrap_used)]

use fewimu_contacts::causal::{contacts_from, detect_causal, CausalDetector, CausalUpdate};
use fewimu_contacts::eval::{score, Reference};
use fewimu_contacts::{CausalParams, Error, FinalContact, FootState, TrunkImu};
use fewimu_testdata::{data_dir, read};

mod common;
use common::{synthetic_walk, voisard};

fn xsens_back() -> CausalParams {
    CausalParams {
        forward_axis: [0.0, 0.0, -1.0],
        ..CausalParams::default()
    }
}

#[test]
fn finds_every_synthetic_contact_and_its_foot_within_the_latency() {
    let (acc, gyr, ics) = synthetic_walk(100.0, 20.0, 2.0, 0.55);
    let imu = TrunkImu::new(100.0, &acc, &gyr).unwrap();
    let p = xsens_back();
    assert!(p.latency_s(100.0) <= 0.25, "latency {}", p.latency_s(100.0));
    let c = detect_causal(&imu, &p).unwrap();
    assert_eq!(c.steps.len(), ics.len(), "steps {:?}", c.steps);
    for (s, (ic, foot)) in c.steps.iter().zip(&ics).skip(1) {
        assert!(s.ic.abs_diff(*ic) <= 3, "contact {} vs {ic}", s.ic);
        assert_eq!(s.foot, *foot, "the foot of the contact at {ic}");
    }
    // In a step, the striking foot is down and the other lifts after its final contact.
    let s = c.steps[5];
    let fc = s.fc.expect("a final contact in a full step");
    assert!(
        fc > s.ic && fc < s.end,
        "final contact {fc} in {}..{}",
        s.ic,
        s.end
    );
    let (on, off) = match s.foot {
        fewimu_contacts::Foot::Left => (&c.left, &c.right),
        fewimu_contacts::Foot::Right => (&c.right, &c.left),
    };
    assert!(on[s.ic..s.end].iter().all(|x| *x == FootState::Contact));
    assert!(off[s.ic..fc].iter().all(|x| *x == FootState::Contact));
    assert!(off[fc..s.end].iter().all(|x| *x == FootState::NoContact));
}

/// Pushes `acc`/`gyr` in chunks of 1–40 samples; the frames and steps handed out, and
/// the largest number of pushed samples not yet final after the first second.
fn stream(acc: &[f32], gyr: &[f32], p: CausalParams, seed: u64) -> (CausalUpdate, usize) {
    let mut s = CausalDetector::new(100.0, p).unwrap();
    let mut all = CausalUpdate::default();
    let (mut seed, mut at, n) = (seed, 0, acc.len() / 3);
    let mut behind = 0;
    while at < n {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let end = (at + 1 + (seed >> 33) as usize % 40).min(n);
        let u = s
            .push(&acc[3 * at..3 * end], &gyr[3 * at..3 * end])
            .unwrap();
        assert_eq!(u.first_frame, all.left.len());
        all.left.extend(u.left);
        all.right.extend(u.right);
        all.stationary.extend(u.stationary);
        all.steps.extend(u.steps);
        at = end;
        if at > 100 {
            behind = behind.max(at - s.final_frames());
        }
    }
    let u = s.finish().unwrap();
    all.left.extend(u.left);
    all.right.extend(u.right);
    all.stationary.extend(u.stationary);
    all.steps.extend(u.steps);
    (all, behind)
}

#[test]
fn the_stream_is_the_batch_result_and_final_within_the_latency() {
    let Some(dir) = data_dir() else { return };
    // 7-1 has packet gaps; 1-1 is clean.
    for trial in ["1-1", "7-1"] {
        let (acc, gyr) = voisard(&dir, trial);
        let imu = TrunkImu::new(100.0, &acc, &gyr).unwrap();
        for p in [
            xsens_back(),
            CausalParams {
                final_contact: FinalContact::Share(0.2),
                ..xsens_back()
            },
        ] {
            let batch = detect_causal(&imu, &p).unwrap();
            for seed in [1, 2] {
                let (got, behind) = stream(&acc, &gyr, p, seed);
                let got = contacts_from(100.0, got);
                assert_eq!(got, batch, "{trial}: the stream (seed {seed}) differs");
                // A frame is final once `latency` later samples are in: never more behind.
                let latency = (p.latency_s(100.0) * 100.0).round() as usize;
                assert!(
                    behind <= latency + 1,
                    "{trial}: {behind} samples not final, latency {latency}"
                );
            }
        }
    }
}

#[test]
fn no_frame_depends_on_input_later_than_the_latency() {
    let Some(dir) = data_dir() else { return };
    let (acc, gyr) = voisard(&dir, "2-1");
    let p = xsens_back();
    let latency = (p.latency_s(100.0) * 100.0).round() as usize;
    let whole = detect_causal(&TrunkImu::new(100.0, &acc, &gyr).unwrap(), &p).unwrap();
    for cut in [900, 1234, 1777] {
        // Everything from `cut` on replaced by the walk played backwards.
        let mut a2 = acc.clone();
        let mut g2 = gyr.clone();
        let n = acc.len() / 3;
        for i in cut..n {
            let j = n - 1 - (i - cut);
            a2[3 * i..3 * i + 3].copy_from_slice(&acc[3 * j..3 * j + 3]);
            g2[3 * i..3 * i + 3].copy_from_slice(&gyr[3 * j..3 * j + 3]);
        }
        let other = detect_causal(&TrunkImu::new(100.0, &a2, &g2).unwrap(), &p).unwrap();
        let fixed = cut - latency;
        assert_eq!(whole.left[..fixed], other.left[..fixed], "cut {cut}");
        assert_eq!(whole.right[..fixed], other.right[..fixed], "cut {cut}");
        let before = |c: &fewimu_contacts::Contacts| -> Vec<(usize, fewimu_contacts::Foot)> {
            c.steps
                .iter()
                .filter(|s| s.ic + latency < cut)
                .map(|s| (s.ic, s.foot))
                .collect()
        };
        assert_eq!(
            before(&whole),
            before(&other),
            "cut {cut}: contacts and feet"
        );
        // The test can fail: later frames do change.
        assert_ne!(whole.left[cut..], other.left[cut..], "cut {cut}");
    }
}

#[test]
fn finds_the_contacts_and_toe_offs_of_real_walks() {
    let Some(dir) = data_dir() else { return };
    // Subjects 6 and 9: not used to choose the final-contact rule (subjects 1–5 were).
    for trial in ["6-1", "9-1"] {
        let (acc, gyr) = voisard(&dir, trial);
        let labels = String::from_utf8(read(
            &dir,
            &format!("voisard2023_ipol_gait_imu/GaitData/{trial}.json"),
        ))
        .unwrap();
        let v: serde_json::Value = serde_json::from_str(&labels.replace("NaN", "null")).unwrap();
        let pairs = |k: &str| -> Vec<(usize, usize)> {
            v[k].as_array()
                .unwrap()
                .iter()
                .map(|p| {
                    (
                        p[0].as_u64().unwrap() as usize,
                        p[1].as_u64().unwrap() as usize,
                    )
                })
                .collect()
        };
        let t = (
            v["TrialBoundaries"][0].as_u64().unwrap() as usize,
            v["TrialBoundaries"][1].as_u64().unwrap() as usize,
        );
        let r = Reference::from_swings(
            acc.len() / 3,
            t,
            &pairs("LeftFootEvents"),
            &pairs("RightFootEvents"),
        );
        let c = detect_causal(&TrunkImu::new(100.0, &acc, &gyr).unwrap(), &xsens_back()).unwrap();
        let m = score(&c, &r).metrics();
        assert!(m.ic_f1_100ms >= 0.9, "{trial}: IC F1 {m:?}");
        assert!(m.fc_f1_100ms.unwrap() >= 0.85, "{trial}: FC F1 {m:?}");
        assert!(m.lr_classified_pct >= 90.0, "{trial}: left/right {m:?}");
        assert!(
            m.left_frames_pct >= 85.0 && m.right_frames_pct >= 85.0,
            "{m:?}"
        );
    }
}

#[test]
fn bad_input_is_refused_with_the_sample_or_the_cause() {
    let (acc, gyr, _) = synthetic_walk(100.0, 8.0, 2.0, 0.55);
    let mut s = CausalDetector::new(100.0, xsens_back()).unwrap();
    s.push(&acc[..600], &gyr[..600]).unwrap();
    let mut bad = gyr[600..900].to_vec();
    bad[3 * 7 + 2] = f32::NAN;
    let e = s.push(&acc[600..900], &bad).unwrap_err();
    assert_eq!(
        e.to_string(),
        "gyroscope sample 207 (axis 2) is NaN, not a finite number (fill gaps first)"
    );
    assert_eq!(s.samples(), 200, "nothing of the bad chunk is kept");
    s.push(&acc[600..900], &gyr[600..900]).unwrap();
    assert_eq!(s.samples(), 300);
    assert!(matches!(
        s.push(&acc[..3], &gyr[..6]),
        Err(Error::LengthMismatch { acc: 1, gyr: 2 })
    ));
    // Acceleration in g, not m/s²: refused once the first second is in, and the stream
    // can go on with good samples.
    let in_g: Vec<f32> = acc.iter().map(|a| a / 9.81).collect();
    let mut s = CausalDetector::new(100.0, xsens_back()).unwrap();
    s.push(&in_g[..150], &gyr[..150]).unwrap();
    assert!(matches!(
        s.push(&in_g[150..450], &gyr[150..450]),
        Err(Error::NoGravity { .. })
    ));
    assert!(CausalDetector::new(5.0, xsens_back()).is_err());
    let bad_params = CausalParams {
        fc_min_s: 0.5,
        fc_max_s: 0.3,
        ..xsens_back()
    };
    assert!(CausalDetector::new(100.0, bad_params).is_err());
    // Too short to check at the end.
    let mut s = CausalDetector::new(100.0, xsens_back()).unwrap();
    s.push(&acc[..30], &gyr[..30]).unwrap();
    assert!(matches!(s.finish(), Err(Error::RecordingTooShort { .. })));
}
