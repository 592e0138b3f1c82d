//! The ground-contact exports in a real wasm runtime (Node and headless Chromium, like
//! `exports.rs`): each export returns what the contacts crate computes — the crate called
//! directly in the same module is the oracle — and bad input arrives as a JS `Error`
//! whose message starts with the export's name. (The real-data comparison with the native
//! CLI is `e2e/contacts-node.test.mjs`.)
#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used)]

use fewimu_contacts::{dissertation, gait, TrunkImu};
use fewimu_wasm_tests::message;
use wasm_bindgen::JsCast;
use wasm_bindgen_test::wasm_bindgen_test;

/// A walk-like trunk signal in the Mobilise-D frame (x up, y left, z forward): 20 s at
/// 100 Hz, steps at 1.8 Hz (a vertical bounce with its harmonic, a forward surge), the
/// sway and the yaw at half that (one period per stride).
fn walk() -> (Vec<f32>, Vec<f32>) {
    let (fs, n, f) = (100.0, 2000, 1.8);
    let mut acc = Vec::with_capacity(3 * n);
    let mut gyr = Vec::with_capacity(3 * n);
    for i in 0..n {
        let ph = std::f64::consts::TAU * f * i as f64 / fs;
        acc.extend([
            9.81 + 1.5 * ph.cos() + 0.8 * (2.0 * ph + 0.5).cos(),
            0.6 * (ph / 2.0).sin(),
            -ph.sin(),
        ]);
        gyr.extend([
            0.1 * (ph / 2.0 + 0.3).sin(),
            0.05 * ph.cos(),
            0.3 * (ph / 2.0).sin(),
        ]);
    }
    let to32 = |v: Vec<f64>| v.into_iter().map(|x| x as f32).collect();
    (to32(acc), to32(gyr))
}

fn states(v: &[fewimu_contacts::FootState]) -> Vec<u8> {
    v.iter().map(|s| *s as u8).collect()
}

#[wasm_bindgen_test]
fn detect_contacts_is_the_crate_detector() {
    let (acc, gyr) = walk();
    let imu = TrunkImu::new(100.0, &acc, &gyr).unwrap();

    let js = fewimu::detect_contacts(100.0, &acc, &gyr, None, None).unwrap();
    let (want, trace) = gait::detect_traced(&imu, &gait::GaitParams::default()).unwrap();
    assert_eq!(js.method(), "gait");
    assert_eq!(js.frames(), 2000);
    assert_eq!(js.left(), states(&want.left));
    assert_eq!(js.right(), states(&want.right));
    assert_eq!(js.steps(), want.steps.len());
    assert!(js.steps() >= 30, "{} steps in 20 s at 1.8 Hz", js.steps());
    let ic: Vec<u32> = want.steps.iter().map(|s| s.ic as u32).collect();
    assert_eq!(js.step_ic(), ic);
    let feet: Vec<u8> = want
        .steps
        .iter()
        .map(|s| u8::from(s.foot == fewimu_contacts::Foot::Right))
        .collect();
    assert_eq!(js.step_foot(), feet);
    assert_eq!(js.reliable_share(), want.reliable_share());
    let score: Vec<f32> = trace.score.iter().map(|&x| x as f32).collect();
    assert_eq!(js.score(), score);
    // 1.8 steps per second.
    assert!((js.cadence_steps_per_min() - 108.0).abs() < 2.0);

    let js = fewimu::detect_contacts(
        100.0,
        &acc,
        &gyr,
        Some("dissertation".into()),
        Some(vec![0.0, 0.0, 1.0]),
    )
    .unwrap();
    let (want, trace) =
        dissertation::detect_traced(&imu, &dissertation::DissertationParams::default()).unwrap();
    assert_eq!(js.method(), "dissertation");
    assert_eq!(js.left(), states(&want.left));
    assert_eq!(js.right(), states(&want.right));
    assert_eq!(js.preprocessed(), trace.preprocessed);
    assert_eq!(js.reassigned_times_s(), trace.points.times_s);
    assert_eq!(js.reassigned_freqs_hz(), trace.points.freqs_hz);
    assert_eq!(js.reassigned_intensities_db(), trace.points.intensities_db);
    assert!(js.steps() >= 25, "{} cycles", js.steps());

    let s = fewimu::reassigned_spectrogram(100.0, &acc, None).unwrap();
    assert_eq!(s.times_s(), trace.points.times_s);
    assert_eq!(s.rate_hz(), 25.0);
    let coarse = fewimu::reassigned_spectrogram(100.0, &acc, Some(-6.0)).unwrap();
    assert!(coarse.points() < s.points());
    assert!(coarse.intensities_db().iter().all(|&db| db >= -6.0));
}

#[wasm_bindgen_test]
fn the_stream_gives_the_batch_states() {
    let (acc, gyr) = walk();
    let batch = fewimu::detect_contacts(100.0, &acc, &gyr, None, None).unwrap();
    let mut stream = fewimu::JsContactStream::new(100.0, None, Some("offline".into())).unwrap();
    let mut left = Vec::new();
    for k in (0..2000).step_by(50) {
        let u = stream
            .push(&acc[3 * k..3 * (k + 50)], &gyr[3 * k..3 * (k + 50)])
            .unwrap();
        let part: js_sys::Uint8Array = js_sys::Reflect::get(&u, &"left".into())
            .unwrap()
            .dyn_into()
            .unwrap();
        left.extend(part.to_vec());
    }
    let u = stream.finish().unwrap();
    let part: js_sys::Uint8Array = js_sys::Reflect::get(&u, &"left".into())
        .unwrap()
        .dyn_into()
        .unwrap();
    left.extend(part.to_vec());
    assert_eq!(left, batch.left());
}

#[wasm_bindgen_test]
fn bad_input_names_the_export_and_the_cause() {
    let (acc, gyr) = walk();
    let detect = |rate: f64, acc: &[f32], gyr: &[f32]| {
        message(
            fewimu::detect_contacts(rate, acc, gyr, None, None)
                .map(|_| ())
                .unwrap_err(),
        )
    };
    assert!(detect(10.0, &acc, &gyr).starts_with("detectContacts: rate_hz = 10 is out of range"));
    let mut nan = acc.clone();
    nan[3 * 77 + 2] = f32::NAN;
    assert_eq!(
        detect(100.0, &nan, &gyr),
        "detectContacts: acceleration sample 77 (axis 2) is NaN, not a finite number (fill gaps first)"
    );
    assert_eq!(
        detect(100.0, &acc, &[]),
        "detectContacts: the gyroscope is absent: left/right needs the trunk's angular velocity"
    );
    assert_eq!(
        detect(100.0, &acc, &gyr[..3 * 1500]),
        "detectContacts: the acceleration has 2000 samples but the gyroscope 1500"
    );
    let m = message(
        fewimu::detect_contacts(100.0, &acc, &gyr, Some("fft".into()), None)
            .map(|_| ())
            .unwrap_err(),
    );
    assert_eq!(
        m,
        "detectContacts: method must be 'gait', 'causal' or 'dissertation', got 'fft'"
    );
    let m = message(
        fewimu::JsContactStream::new(100.0, Some(vec![1.0]), None)
            .map(|_| ())
            .unwrap_err(),
    );
    assert!(
        m.starts_with("ContactStream: forwardAxis must be 3 numbers"),
        "{m}"
    );
    let m = message(fewimu::voisard_reference("{}", 10).map(|_| ()).unwrap_err());
    assert_eq!(
        m,
        "voisardReference: the labels have no TrialBoundaries [start, end]"
    );
}
