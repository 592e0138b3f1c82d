//! The reconstruction exports in a real wasm runtime (Node and headless Chromium, like
//! `biometrics.rs`): the reconstruction crate called directly in the same module is the
//! oracle — the builder's base has the crate's bytes, the simulated input is the crate's,
//! the binding's poses equal `reconstruct`'s on the same input, streaming `push` equals
//! the batch, the error is `eval::rms_error`'s — and bad input arrives as a JS `Error`
//! whose message starts with the export's name. (Real HDM05 motions go through the npm
//! package in `e2e/reconstruction-node.test.mjs`.)
#![cfg(target_arch = "wasm32")]
#![allow(clippy::unwrap_used)]

use fewimu::{JsInput, JsKnowledgeBase, JsKnowledgeBaseBuilder, JsMotion, JsReconstruction};
use fewimu_contacts::FootState;
use fewimu_kinematics::gait::{generate, GaitKind, GaitParams};
use fewimu_kinematics::Motion;
use fewimu_reconstruction::recon::skeleton_of;
use fewimu_reconstruction::{
    eval, reconstruct, simulate_input, BuildParams, ClipSource, FeatureIndex, KnowledgeBase,
    Method, ReconstructParams, Setup,
};
use fewimu_wasm_tests::message;
use std::sync::Arc;
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::wasm_bindgen_test;

fn get(v: &JsValue, key: &str) -> JsValue {
    js_sys::Reflect::get(v, &JsValue::from_str(key)).unwrap()
}

/// A parametric clip of the gait module (CMU layout), `seconds` long at 60 Hz.
fn clip(kind: GaitKind, speed: f64, height: f64, seconds: f64) -> Motion {
    let mut p = GaitParams::of_kind(kind);
    p.speed_mps = if kind == GaitKind::JumpingJack {
        0.0
    } else {
        speed
    };
    p.height_m = height;
    p.duration_s = seconds;
    p.rate_hz = 60.0;
    f32_offsets(generate(&p).unwrap().motion)
}

/// The motion with its skeleton's offsets rounded to `f32`, as they cross the boundary
/// (`new Motion` takes a `Float32Array`), so the crate sees what the binding sees.
fn f32_offsets(mut m: Motion) -> Motion {
    let joints = m
        .skeleton
        .joints()
        .iter()
        .map(|j| {
            let mut j = j.clone();
            j.offset_in_parent_m = j.offset_in_parent_m.map(|v| f64::from(v as f32));
            j
        })
        .collect();
    m.skeleton = fewimu_kinematics::Skeleton::new(joints).unwrap();
    m
}

/// The base's clips: a walk, a jog, a turn and a jumping jack.
fn base_motions() -> Vec<(String, Motion)> {
    vec![
        ("walk".into(), clip(GaitKind::Walk, 1.2, 1.75, 6.0)),
        ("jog".into(), clip(GaitKind::Jog, 2.5, 1.75, 4.0)),
        ("turn".into(), clip(GaitKind::Turn, 1.1, 1.75, 4.0)),
        ("jack".into(), clip(GaitKind::JumpingJack, 0.0, 1.75, 4.0)),
    ]
}

/// The test motion: a walk at another speed by a taller body, never in the base.
fn test_motion() -> Motion {
    clip(GaitKind::Walk, 1.4, 1.82, 3.0)
}

fn js_motion(m: &Motion) -> JsMotion {
    js_motion_named(m, |_| {})
}

/// `m` as a binding motion, its joint names as `rename` leaves them.
fn js_motion_named(m: &Motion, rename: impl FnOnce(&mut [String])) -> JsMotion {
    let s = &m.skeleton;
    let mut names: Vec<String> = s.joints().iter().map(|j| j.name.clone()).collect();
    rename(&mut names);
    JsMotion::new(
        names,
        &s.parent_indices(),
        &s.offsets_m(),
        m.rate_hz,
        m.translations_m.clone(),
        m.rotations.clone(),
    )
    .unwrap()
}

fn js_base(mirror: bool) -> JsKnowledgeBase {
    let mut b = JsKnowledgeBaseBuilder::new(Some(mirror), JsValue::UNDEFINED).unwrap();
    for (name, m) in base_motions() {
        b.add(&js_motion(&m), &name, Some("synthetic".into()), None)
            .unwrap();
    }
    b.finish(None).unwrap()
}

fn crate_base(mirror: bool) -> KnowledgeBase {
    let motions = base_motions();
    let sources: Vec<ClipSource<'_>> = motions
        .iter()
        .map(|(name, m)| ClipSource {
            name: name.clone(),
            actor: Some("synthetic".into()),
            motion: m,
            contacts: None,
        })
        .collect();
    let params = BuildParams {
        mirror,
        ..BuildParams::default()
    };
    KnowledgeBase::build(&sources, &params, &mut |_, _| {}).unwrap()
}

const OPTIONS: &str = r#"{"k": 64, "candidates": 16}"#;

/// Reconstruction options as the JS object `json` reads as.
fn options(json: &str) -> JsValue {
    js_sys::JSON::parse(json).unwrap()
}

fn flat(outputs: &[fewimu_reconstruction::Output]) -> Vec<f32> {
    let mut v = Vec::new();
    for o in outputs {
        v.extend_from_slice(&o.rotations);
        v.extend_from_slice(&o.root_m);
        v.push(o.heading_rad);
    }
    v
}

fn foot_states(c: &[u8]) -> Vec<[FootState; 2]> {
    let s = |v: u8| match v {
        1 => FootState::Contact,
        2 => FootState::NoContact,
        _ => FootState::Unreliable,
    };
    c.chunks_exact(2).map(|p| [s(p[0]), s(p[1])]).collect()
}

#[wasm_bindgen_test]
fn the_builder_makes_the_crates_base_and_its_bytes_round_trip() {
    for mirror in [false, true] {
        let kb = js_base(mirror);
        let want = crate_base(mirror);
        assert_eq!(kb.frames(), want.frames());
        assert_eq!(kb.clip_count(), if mirror { 8 } else { 4 });
        assert_eq!(kb.mirrored(), mirror);
        assert!(
            kb.to_bytes() == want.to_bytes(),
            "builder ≠ crate (mirror {mirror})"
        );
        let back = JsKnowledgeBase::from_bytes(&kb.to_bytes()).unwrap();
        assert!(
            back.to_bytes() == want.to_bytes(),
            "bytes do not round-trip"
        );
        let clips = clips_of(&kb.clips().unwrap());
        assert_eq!(clips.len(), kb.clip_count());
        assert_eq!(clips[0].0, "walk");
    }
    // Progress is reported once per clip.
    let mut b = JsKnowledgeBaseBuilder::new(Some(true), JsValue::UNDEFINED).unwrap();
    for (name, m) in base_motions() {
        b.add(&js_motion(&m), &name, None, None).unwrap();
    }
    let calls = js_sys::Array::new();
    let calls2 = calls.clone();
    let cb = wasm_bindgen::closure::Closure::<dyn FnMut(f64, f64)>::new(move |d: f64, t: f64| {
        calls2.push(&js_sys::Array::of2(&d.into(), &t.into()));
    });
    b.finish(Some(
        cb.as_ref().unchecked_ref::<js_sys::Function>().clone(),
    ))
    .unwrap();
    assert_eq!(calls.length(), 8);
    let last: js_sys::Array = calls.get(7).dyn_into().unwrap();
    assert_eq!(last.get(0).as_f64(), Some(8.0));
    assert_eq!(last.get(1).as_f64(), Some(8.0));
}

/// The (name, frames) of each clip of `KnowledgeBase.clips`.
fn clips_of(v: &JsValue) -> Vec<(String, u64)> {
    let a: js_sys::Array = v.clone().dyn_into().unwrap();
    a.iter()
        .map(|c| {
            (
                get(&c, "name").as_string().unwrap(),
                get(&c, "frames").as_f64().unwrap() as u64,
            )
        })
        .collect()
}

#[wasm_bindgen_test]
fn without_and_tiled_are_the_crates_subset_and_tiling() {
    let kb = js_base(false);
    let want = crate_base(false);
    let w = kb.without(vec!["jog".into()]).unwrap();
    assert!(
        w.to_bytes() == want.subset(|c| c.name != "jog").to_bytes(),
        "without ≠ subset"
    );
    assert!(!w.has("jog") && w.has("walk"));
    let t = kb.tiled(3, Some(0.05), Some(7)).unwrap();
    assert_eq!(t.frames(), 3 * kb.frames());
    assert!(
        t.to_bytes() == want.tiled(3, 0.05, 7).to_bytes(),
        "tiled ≠ crate"
    );
    assert!(kb.setup_features("E").unwrap() == want.setup_features(&Setup::parse("E").unwrap()));
}

#[wasm_bindgen_test]
fn simulated_input_is_the_crates() {
    let m = test_motion();
    let input =
        fewimu::simulate_input(&js_motion(&m), "E", None, None, JsValue::UNDEFINED).unwrap();
    let want = simulate_input("x", &m, &Setup::parse("E").unwrap(), 25.0, None, None).unwrap();
    assert_eq!(input.frames(), want.frames());
    assert!(input.acc().to_vec() == want.acc_mps2, "acc ≠ crate");
    let c = input.contacts_annotated().to_vec();
    assert_eq!(foot_states(&c), want.contacts_annotated);
    // With noise: seeded, so the same twice, and different from the clean input.
    let a = fewimu::simulate_input(&js_motion(&m), "E", Some(true), Some(3), JsValue::UNDEFINED)
        .unwrap();
    let b = fewimu::simulate_input(&js_motion(&m), "E", Some(true), Some(3), JsValue::UNDEFINED)
        .unwrap();
    assert!(a.acc().to_vec() == b.acc().to_vec());
    assert!(a.acc().to_vec() != want.acc_mps2);
}

fn run(input: &JsInput, m: &JsMotion, method: &str) -> (JsReconstruction, Vec<f32>) {
    let base = js_base(false);
    let r = JsReconstruction::new(&base, "E", method, options(OPTIONS)).unwrap();
    let mut r = r.for_motion(m, None).unwrap();
    let out = r
        .reconstruct_motion(&input.acc().to_vec(), &input.contacts_annotated().to_vec())
        .unwrap();
    (r, out)
}

#[wasm_bindgen_test]
fn poses_equal_the_crates_for_both_methods_and_streaming_equals_batch() {
    let m = test_motion();
    let jm = js_motion(&m);
    let input = fewimu::simulate_input(&jm, "E", None, None, JsValue::UNDEFINED).unwrap();
    let acc = input.acc().to_vec();
    let contacts = input.contacts_annotated().to_vec();
    let kb = Arc::new(crate_base(false));
    let setup = Setup::parse("E").unwrap();
    let index = Arc::new(FeatureIndex::build(&kb, &setup).unwrap());
    let skeleton = skeleton_of(&m).unwrap();
    for method in ["olng", "gccmr"] {
        let (r, batch) = run(&input, &jm, method);
        let params = ReconstructParams {
            setup: setup.clone(),
            method: Method::parse(method).unwrap(),
            k: Some(64),
            candidates: 16,
            ..ReconstructParams::default()
        };
        let want = reconstruct(
            kb.clone(),
            index.clone(),
            &skeleton,
            params,
            &acc,
            &foot_states(&contacts),
        )
        .unwrap();
        assert!(batch == flat(&want), "{method}: binding ≠ crate");
        assert_eq!(batch.len(), input.frames() * r.frame_len());
        assert_eq!(r.frames(), input.frames());
        assert_eq!(r.k(), 64);
        assert_eq!(r.method(), method);

        // One frame at a time, through a reconstructor made with withMethod.
        let base = js_base(false);
        let other = if method == "olng" { "gccmr" } else { "olng" };
        let first = JsReconstruction::new(&base, "E", other, options(OPTIONS)).unwrap();
        let mut s = first
            .for_motion(&jm, None)
            .unwrap()
            .with_method(method)
            .unwrap();
        let d = 9;
        let mut stream = Vec::new();
        for f in 0..input.frames() {
            stream.extend(
                s.push(&acc[f * d..(f + 1) * d], &contacts[2 * f..2 * f + 2])
                    .unwrap(),
            );
        }
        assert!(stream == batch, "{method}: streaming ≠ batch");

        // Stage times: every frame timed, every stage non-negative.
        let t = r.stage_times().unwrap();
        assert_eq!(get(&t, "frames").as_f64(), Some(input.frames() as f64));
        for k in ["nnMs", "graphMs", "synthMs", "kdBuildMs"] {
            let v = get(&t, k).as_f64().unwrap();
            assert!(v.is_finite() && v >= 0.0, "{k} = {v}");
        }

        // The error is the crate's.
        let e = input.error(&batch).unwrap();
        let truth = simulate_input("x", &m, &setup, 25.0, None, None)
            .unwrap()
            .truth;
        let want_e = eval::rms_error(&skeleton, &truth, &want);
        let per: js_sys::Float32Array = get(&e, "perFrameCm").dyn_into().unwrap();
        assert!(
            per.to_vec() == want_e.per_frame_cm,
            "per-frame error ≠ crate"
        );
        assert_eq!(get(&e, "rmsCm").as_f64(), Some(want_e.rms_cm()));
        assert!(want_e.rms_cm().is_finite() && want_e.rms_cm() < 100.0);
    }
}

#[wasm_bindgen_test]
fn outputs_become_a_motion_where_the_truth_starts() {
    let m = test_motion();
    let jm = js_motion(&m);
    let input = fewimu::simulate_input(&jm, "E", None, None, JsValue::UNDEFINED).unwrap();
    let (r, out) = run(&input, &jm, "gccmr");
    let motion = input.motion_of(&out).unwrap();
    assert_eq!(motion.frames(), input.frames());
    assert_eq!(motion.joint_count(), r.joint_count());
    assert_eq!(motion.rate_hz(), 25.0);
    let fk = motion.forward_kinematics();
    assert!(fk.iter().all(|v| v.is_finite()));
    let truth = input.truth_motion().forward_kinematics();
    // The root starts where the truth's does (x, z), at the reconstructed height.
    assert!((fk[0] - truth[0]).abs() < 1e-4 && (fk[2] - truth[2]).abs() < 1e-4);
    // Unplaced: the reconstruction's own frame starts at the origin.
    let raw = fewimu::reconstruction_motion(&jm, &out, 25.0).unwrap();
    let fk = raw.forward_kinematics();
    assert!(fk[0].abs() < 1e-4 && fk[2].abs() < 1e-4);
}

#[wasm_bindgen_test]
fn bad_input_gives_errors_that_name_the_export() {
    let kb = js_base(false);
    let m = test_motion();
    let jm = js_motion(&m);
    let start = |e: wasm_bindgen::JsError, prefix: &str| {
        let msg = message(e);
        assert!(msg.starts_with(prefix), "{msg}");
        msg
    };
    let e = JsReconstruction::new(&kb, "Z", "gccmr", JsValue::UNDEFINED)
        .map(|_| ())
        .unwrap_err();
    assert!(start(e, "new Reconstruction: setup 'Z'").contains("A–H"));
    let e = JsReconstruction::new(&kb, "E", "nearest", JsValue::UNDEFINED)
        .map(|_| ())
        .unwrap_err();
    start(
        e,
        "new Reconstruction: method must be 'olng' or 'gccmr', got 'nearest'",
    );
    let e = JsReconstruction::new(&kb, "E", "olng", options(r#"{"K": 5}"#))
        .map(|_| ())
        .unwrap_err();
    start(e, "new Reconstruction: unknown option 'K'");
    let e = JsReconstruction::new(&kb, "E", "olng", options(r#"{"window": 0}"#))
        .map(|_| ())
        .unwrap_err();
    start(e, "new Reconstruction: window (M) = 0 is out of range");
    let e = JsReconstruction::new(&kb, "E", "olng", options(r#"{"k": -3}"#))
        .map(|_| ())
        .unwrap_err();
    start(e, "new Reconstruction: options.k must be a whole number");

    let mut r = JsReconstruction::new(&kb, "E", "gccmr", options(OPTIONS)).unwrap();
    let e = r.push(&[0.0; 6], &[1, 1]).map(|_| ()).unwrap_err();
    assert!(start(e, "Reconstruction.push: input frame 0: 6 values").contains("needs 9"));
    let e = r.push(&[f32::NAN; 9], &[1, 1]).map(|_| ()).unwrap_err();
    start(e, "Reconstruction.push: input frame 0: value 0");
    let e = r.push(&[0.0; 9], &[1, 7]).map(|_| ()).unwrap_err();
    start(
        e,
        "Reconstruction.push: contacts of frame 0: 7 is not a foot state",
    );
    let e = r.push(&[0.0; 9], &[1]).map(|_| ()).unwrap_err();
    start(e, "Reconstruction.push: contacts must hold 2");
    let e = r
        .reconstruct_motion(&[0.0; 18], &[1, 1])
        .map(|_| ())
        .unwrap_err();
    start(
        e,
        "Reconstruction.reconstructMotion: 18 values and 2 contact values",
    );
    let e = r.with_method("x").map(|_| ()).unwrap_err();
    start(e, "Reconstruction.withMethod: method must be");

    let e = JsKnowledgeBase::from_bytes(b"not a base")
        .map(|_| ())
        .unwrap_err();
    start(e, "KnowledgeBase.fromBytes: knowledge-base file, byte 0");
    let mut bytes = kb.to_bytes();
    bytes.truncate(bytes.len() - 3);
    let e = JsKnowledgeBase::from_bytes(&bytes).map(|_| ()).unwrap_err();
    start(e, "KnowledgeBase.fromBytes: knowledge-base file, byte");
    let e = kb
        .without(vec![
            "walk".into(),
            "jog".into(),
            "turn".into(),
            "jack".into(),
        ])
        .map(|_| ())
        .unwrap_err();
    start(
        e,
        "KnowledgeBase.without: leaving those clips out leaves no frames",
    );
    let e = kb.tiled(0, None, None).map(|_| ()).unwrap_err();
    start(e, "KnowledgeBase.tiled: copies = 0");
    let e = kb.setup_features("9").map(|_| ()).unwrap_err();
    start(e, "KnowledgeBase.setupFeatures: setup '9'");

    let e = JsKnowledgeBaseBuilder::new(None, JsValue::UNDEFINED)
        .unwrap()
        .finish(None)
        .map(|_| ())
        .unwrap_err();
    start(e, "KnowledgeBaseBuilder.finish: knowledge base: no motions");
    // A site map that is not one.
    let e = JsKnowledgeBaseBuilder::new(None, JsValue::from_str("{\"9\": \"root\"}"))
        .map(|_| ())
        .unwrap_err();
    start(e, "KnowledgeBaseBuilder: site map: '9' is not a site");
    // Joints the rules do not know: refused without a site map, built with one.
    let anonymous = js_motion_named(&m, |names| {
        for (i, n) in names.iter_mut().enumerate() {
            *n = format!("j{i}");
        }
    });
    let mut b = JsKnowledgeBaseBuilder::new(None, JsValue::UNDEFINED).unwrap();
    b.add(&anonymous, "walk", None, None).unwrap();
    let e = b.finish(None).map(|_| ()).unwrap_err();
    assert!(message(e).contains("left ankle"));
    let j = |n: &str| format!("j{}", m.skeleton.index_of(n).unwrap());
    let map = format!(
        r#"{{"1": {{"joint": "{}", "towards": "{}", "share": 0.9}}, "2": {{"joint": "{}", "towards": "{}", "share": 0.9}},
            "3": {{"joint": "{}", "towards": "{}"}}, "4": {{"joint": "{}", "towards": "{}"}}, "5": "{}"}}"#,
        j("ltibia"),
        j("lfoot"),
        j("rtibia"),
        j("rfoot"),
        j("lradius"),
        j("lwrist"),
        j("rradius"),
        j("rwrist"),
        j("lowerback")
    );
    let mut b = JsKnowledgeBaseBuilder::new(None, JsValue::from_str(&map)).unwrap();
    b.add(&anonymous, "walk", None, None).unwrap();
    let built = b.finish(None).unwrap();
    assert!(built.frames() > 0);
    // The base keeps its map; with it the anonymous motion's sensors are the named one's.
    let sites = built.sites().unwrap();
    assert!(!sites.is_null());
    let named = fewimu::simulate_input(&jm, "E", None, None, JsValue::UNDEFINED).unwrap();
    let mapped = fewimu::simulate_input(&anonymous, "E", None, None, sites.clone()).unwrap();
    assert_eq!(named.acc().to_vec(), mapped.acc().to_vec());
    let e = fewimu::simulate_input(&anonymous, "E", None, None, JsValue::UNDEFINED)
        .map(|_| ())
        .unwrap_err();
    assert!(message(e).contains("left ankle"));
    assert!(fewimu::estimate_contacts(&anonymous, 20, sites).is_ok());
    // A clip of another joint layout: the first joint renamed.
    let mut b = JsKnowledgeBaseBuilder::new(None, JsValue::UNDEFINED).unwrap();
    b.add(&jm, "walk", None, None).unwrap();
    let other = js_motion_named(&m, |names| names[1] = "elsewhere".into());
    let e = b.add(&other, "odd", None, None).unwrap_err();
    start(
        e,
        "KnowledgeBaseBuilder.add: odd: joint 'elsewhere' where the base's first clip (walk) has",
    );

    let e = fewimu::simulate_input(&jm, "E F", None, None, JsValue::UNDEFINED)
        .map(|_| ())
        .unwrap_err();
    start(e, "simulateInput: setup 'E F'");
    let input = fewimu::simulate_input(&jm, "E", None, None, JsValue::UNDEFINED).unwrap();
    let e = input.error(&[0.0; 10]).map(|_| ()).unwrap_err();
    start(
        e,
        "ReconstructionInput.error: 10 output values are not whole frames",
    );
    let e = input.motion_of(&[]).map(|_| ()).unwrap_err();
    start(e, "ReconstructionInput.motionOf: 0 output values");
}

#[wasm_bindgen_test]
fn contact_labels_given_to_the_builder_are_the_bases_contacts() {
    // Labels that say "left on the ground" in every frame, whatever the kinematics say:
    // the base built through the binding equals the crate's built with the same labels;
    // a wrong length is refused with the clip's name.
    let motions = base_motions();
    let (name, m) = &motions[0];
    let labels: Vec<[bool; 2]> = (0..m.frames()).map(|f| [true, f % 2 == 0]).collect();
    let flat: Vec<u8> = labels
        .iter()
        .flat_map(|l| [u8::from(l[0]), u8::from(l[1])])
        .collect();
    let mut b = JsKnowledgeBaseBuilder::new(Some(false), JsValue::UNDEFINED).unwrap();
    b.add(&js_motion(m), name, None, Some(flat.clone()))
        .unwrap();
    let ours = KnowledgeBase::from_bytes(&b.finish(None).unwrap().to_bytes()).unwrap();
    let src = [ClipSource {
        name: name.clone(),
        actor: None,
        motion: m,
        contacts: Some(labels),
    }];
    let theirs = KnowledgeBase::build(&src, &BuildParams::default(), &mut |_, _| {}).unwrap();
    assert_eq!(ours.to_bytes(), theirs.to_bytes());
    assert!((0..ours.frames()).all(|i| ours.contacts(i)[0]));
    let e = b
        .add(&js_motion(m), "short", None, Some(flat[..4].to_vec()))
        .unwrap_err();
    let msg = format!("{:?}", wasm_bindgen::JsValue::from(e));
    assert!(
        msg.contains("short") && msg.contains("contact values"),
        "{msg}"
    );
}

#[wasm_bindgen_test]
fn site_up_is_the_crates() {
    let js = js_base(false);
    let native = crate_base(false);
    for n in 1..=5 {
        let site = fewimu_reconstruction::sites::Site::from_number(n).unwrap();
        let want = native
            .site_up(site)
            .expect("the gait clips stand still at times");
        let got = js.site_up(n).unwrap();
        for k in 0..3 {
            assert_eq!(got[k], want[k] as f32, "site {n}");
        }
        let norm: f32 = got.iter().map(|v| v * v).sum::<f32>().sqrt();
        assert!((norm - 1.0).abs() < 1e-5);
    }
    assert!(message(js.site_up(6).unwrap_err()).starts_with("KnowledgeBase.siteUp: site 6"));
}
