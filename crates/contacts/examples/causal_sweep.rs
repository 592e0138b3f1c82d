//! Development only: the causal detector's left/right parameters on the Voisard subjects
//! given (the development split is 1–5).
//! `cargo run --release -p fewimu-contacts --example causal_sweep -- DIR 1 2 3 4 5`
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod dev;

use fewimu_contacts::eval::{score, Counts, Reference};
use fewimu_contacts::{detect_causal, CausalParams, TrunkImu};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = std::path::Path::new(&args[1]);
    let mut trials = Vec::new();
    for s in &args[2..] {
        for t in 1..=2 {
            let (acc, gyr, j) = dev::voisard_trial(dir, s, t);
            let get = |k: &str| dev::label_pairs(&j, k);
            let tb = get("TrialBoundaries")[0];
            let r = Reference::from_swings(
                acc.len() / 3,
                tb,
                &get("LeftFootEvents"),
                &get("RightFootEvents"),
            );
            trials.push((acc, gyr, r));
        }
    }
    let base = CausalParams {
        forward_axis: [0.0, 0.0, -1.0],
        ..CausalParams::default()
    };
    let mut variants: Vec<(String, CausalParams)> = vec![("default".into(), base)];
    for w in [0.3, 0.4, 0.5] {
        variants.push((
            format!("own_window {w}"),
            CausalParams {
                own_window_s: w,
                ..base
            },
        ));
    }
    for w in [0.0, 2.0] {
        variants.push((
            format!("own_weight {w}"),
            CausalParams {
                own_weight: w,
                ..base
            },
        ));
    }
    for v in [3, 10] {
        variants.push((
            format!("vote_back {v}"),
            CausalParams {
                vote_back: v,
                ..base
            },
        ));
    }
    for s in [0.55, 2.2] {
        variants.push((
            format!("sway_window {s}"),
            CausalParams {
                sway_window_s: s,
                ..base
            },
        ));
    }
    for r in [0.0, 0.5, 2.0] {
        variants.push((
            format!("roll_weight {r}"),
            CausalParams {
                roll_weight: r,
                ..base
            },
        ));
    }
    for o in [1.15, 1.6] {
        variants.push((
            format!("step_overrun {o}"),
            CausalParams {
                step_overrun: o,
                ..base
            },
        ));
    }
    for (a, r) in [(0.08, 0.1), (0.12, 0.15), (0.05, 0.08)] {
        variants.push((
            format!("peak_ahead {a} radius {r}"),
            CausalParams {
                peak_ahead_s: a,
                smooth_radius_s: r,
                ..base
            },
        ));
    }
    for (name, p) in variants {
        let mut c = Counts::default();
        for (acc, gyr, r) in &trials {
            let imu = TrunkImu::new(100.0, acc, gyr).unwrap();
            c.add(&score(&detect_causal(&imu, &p).unwrap(), r));
        }
        let m = c.metrics();
        println!(
            "{name:<28} L/R {:5.1}  frames {:5.1} {:5.1}  F1.1 {:.3}  FC F1.1 {:.3}  latency {:.2}",
            m.lr_classified_pct,
            m.left_frames_pct,
            m.right_frames_pct,
            m.ic_f1_100ms,
            m.fc_f1_100ms.unwrap_or(0.0),
            p.latency_s(100.0)
        );
    }
}
