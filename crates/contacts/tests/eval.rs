//! The metrics: greedy matching against an independent implementation of the same
//! definition, and the counts of a hand-made case.

#![allow(clippy::unwrap_used)]

use fewimu_contacts::eval::{match_events, score, Reference};
use fewimu_contacts::states::{states_from_steps, StepFill};
use fewimu_contacts::{Foot, Step};

/// The definition, written differently: repeatedly take the closest unmatched pair
/// (ties: earlier reference, then earlier detection).
fn naive(det: &[f64], refs: &[f64], tol: f64) -> Vec<(usize, usize)> {
    let (mut ud, mut ur) = (vec![false; det.len()], vec![false; refs.len()]);
    let mut out = Vec::new();
    loop {
        let mut best: Option<(f64, usize, usize)> = None;
        for (r, &t) in refs.iter().enumerate() {
            for (d, &u) in det.iter().enumerate() {
                if ur[r] || ud[d] || (u - t).abs() > tol {
                    continue;
                }
                let cand = ((u - t).abs(), r, d);
                if best.is_none_or(|b| cand < b) {
                    best = Some(cand);
                }
            }
        }
        let Some((_, r, d)) = best else { break };
        ur[r] = true;
        ud[d] = true;
        out.push((r, d));
    }
    out
}

#[test]
fn greedy_matching_equals_the_naive_definition_on_random_events() {
    let mut seed = 7u64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..300 {
        let nd = (next() * 15.0) as usize;
        let nr = (next() * 15.0) as usize;
        // On a 10 ms grid, so ties happen.
        let det: Vec<f64> = (0..nd).map(|_| (next() * 500.0).round() / 100.0).collect();
        let refs: Vec<f64> = (0..nr).map(|_| (next() * 500.0).round() / 100.0).collect();
        for tol in [0.1, 0.5] {
            let got: Vec<(usize, usize)> = match_events(&det, &refs, tol)
                .iter()
                .map(|m| (m.0, m.1))
                .collect();
            assert_eq!(got, naive(&det, &refs, tol));
        }
    }
}

#[test]
fn counts_of_a_hand_made_trial() {
    // 10 Hz, 40 frames; region 5..=34. Reference: left contacts at 10 and 30, right at 20.
    let rate = 10.0;
    let reference = Reference {
        regions: vec![(5, 34)],
        ics: vec![(10.0, Foot::Left), (20.0, Foot::Right), (30.0, Foot::Left)],
        // Each swing's start: right at 5, left at 15.
        fcs: vec![(5.0, Foot::Right), (15.0, Foot::Left)],
        left: (0..40)
            .map(|f| (5..=34).contains(&f).then_some(!(15..30).contains(&f)))
            .collect(),
        right: (0..40)
            .map(|f| (5..=34).contains(&f).then_some(!(5..20).contains(&f)))
            .collect(),
    };
    // Detected: 11 (left, right foot), 22 (left — wrong foot), 38 (outside the region).
    let steps = vec![
        Step {
            ic: 11,
            foot: Foot::Left,
            end: 22,
            score: 1.0,
            fc: Some(13),
        },
        Step {
            ic: 22,
            foot: Foot::Left,
            end: 22,
            score: 1.0,
            fc: None,
        },
        Step {
            ic: 38,
            foot: Foot::Right,
            end: 38,
            score: 1.0,
            fc: None,
        },
    ];
    let c = states_from_steps(rate, 40, steps, vec![false; 40], StepFill::Binary);
    let k = score(&c, &reference);
    assert_eq!(k.detected, 2, "the contact outside the region is ignored");
    assert_eq!(k.reference, 3);
    assert_eq!(
        k.matched,
        [2, 1],
        "±0.5 s: 11↔10, 22↔20; ±0.1 s: only 11↔10"
    );
    assert_eq!(k.foot_correct, 1);
    let m = k.metrics();
    assert!((m.ic_precision - 1.0).abs() < 1e-12);
    assert!((m.ic_recall - 2.0 / 3.0).abs() < 1e-12);
    assert!((m.ic_f1_500ms - 0.8).abs() < 1e-12);
    assert!((m.ic_f1_100ms - 2.0 * 0.5 * (1.0 / 3.0) / (0.5 + 1.0 / 3.0)).abs() < 1e-12);
    assert!(
        (m.median_timing_error_s - 0.15).abs() < 1e-9,
        "{}",
        m.median_timing_error_s
    );
    assert!((m.lr_classified_pct - 50.0).abs() < 1e-9);
    // Frames 11..22 are reliable (left contact, right swing); the rest of the region not.
    assert_eq!(k.region_frames, 30);
    assert_eq!(k.reliable_frames, 11);
    // Left truth is contact on 11..15 and swing on 15..22: 4 of 30 right; right truth is
    // swing on 11..20 and contact on 20..22: 9 of 30 right.
    assert_eq!(k.frames, [30, 30]);
    assert_eq!(k.frames_correct, [4, 9]);
    // One final contact detected (13): 15 is within ±0.5 s, not ±0.1 s.
    assert_eq!(
        (k.fc_detected, k.fc_reference, k.fc_matched),
        (1, 2, [1, 0])
    );
    assert!((m.fc_f1_500ms.unwrap() - 2.0 * 0.5 / 1.5).abs() < 1e-12);
    assert_eq!(m.fc_f1_100ms, Some(0.0));
    // A detector that assumes its final contacts has no final-contact figures.
    let mut assumed = c.clone();
    assumed.steps.iter_mut().for_each(|s| s.fc = None);
    assert_eq!(score(&assumed, &reference).metrics().fc_f1_500ms, None);
}
