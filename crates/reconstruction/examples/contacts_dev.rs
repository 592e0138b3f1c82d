//! Estimated against annotated foot contacts on the Bandai Namco development takes
//! (styles normal and active, takes 001–002): per-frame agreement at the analysis rate,
//! and how the estimated states are spread, for the detector variants being compared.
//!
//! `cargo run --release -p fewimu-reconstruction --example contacts_dev` (reads
//! `target/data/bandai_namco_bvh/dataset-2`, or the folder given as the argument).
#![allow(missing_docs, clippy::unwrap_used)]
use fewimu_contacts::FootState;
use fewimu_reconstruction::clip::{estimate_contacts, ClipFrames, ANALYSIS_RATE_HZ};

fn main() {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "target/data/bandai_namco_bvh/dataset-2".into());
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| {
            n.ends_with(".bvh")
                && (n.contains("_normal_") || n.contains("_active_"))
                && (n.ends_with("_001.bvh") || n.ends_with("_002.bvh"))
        })
        .collect();
    names.sort();
    let (mut agree, mut known, mut total) = (0usize, 0usize, 0usize);
    let mut by_content: std::collections::BTreeMap<String, [usize; 3]> = Default::default();
    for n in &names {
        let bvh = fewimu_formats::bvh::read(&std::fs::read(format!("{dir}/{n}")).unwrap()).unwrap();
        let m = bvh.motion;
        let stem = n.trim_end_matches(".bvh");
        let truth = ClipFrames::compute(stem, &m, ANALYSIS_RATE_HZ, None).unwrap();
        let frames = truth.contacts.len();
        let (est, why) = estimate_contacts(stem, &m, frames, None).unwrap();
        let content = stem.split('_').nth(1).unwrap().to_owned();
        // The trunk's vertical acceleration about its 1 s mean, RMS (m/s²), and the
        // horizontal one: what tells gait from standing while the arms move.
        let trunk = fewimu_reconstruction::sites::Site::LowerTrunk
            .placement_with(&m.skeleton, stem, None)
            .unwrap();
        let r = &fewimu_kinematics::simulate(
            &m,
            &[trunk.sensor()],
            fewimu_kinematics::Gravity::default(),
        )
        .unwrap()[0];
        let a = &r.acc_sensor_mps2;
        let n = a.len() / 3;
        let mut g = [0f64; 3];
        for f in 0..n {
            for k in 0..3 {
                g[k] += f64::from(a[3 * f + k]) / n as f64;
            }
        }
        let gn = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        let up = [g[0] / gn, g[1] / gn, g[2] / gn];
        let (mut v2, mut h2) = (0f64, 0f64);
        for f in 0..n {
            let d: Vec<f64> = (0..3).map(|k| f64::from(a[3 * f + k]) - g[k]).collect();
            let v = d[0] * up[0] + d[1] * up[1] + d[2] * up[2];
            v2 += v * v;
            h2 += d.iter().map(|x| x * x).sum::<f64>() - v * v;
        }
        print!(
            "v {:5.2} h {:5.2}  ",
            (v2 / n as f64).sqrt(),
            (h2 / n as f64).sqrt()
        );
        let e = by_content.entry(content).or_default();
        let mut counts = [0usize; 3];
        let (mut same, mut swapped) = (0usize, 0usize);
        for (t, s) in truth.contacts.iter().zip(&est) {
            for k in 0..2 {
                if s[k] != FootState::Unreliable {
                    same += usize::from((s[k] == FootState::Contact) == t[k]);
                    swapped += usize::from((s[k] == FootState::Contact) == t[1 - k]);
                }
            }
        }
        for (t, s) in truth.contacts.iter().zip(&est) {
            for k in 0..2 {
                total += 1;
                e[2] += 1;
                counts[s[k] as usize] += 1;
                if s[k] != FootState::Unreliable {
                    known += 1;
                    e[1] += 1;
                    if (s[k] == FootState::Contact) == t[k] {
                        agree += 1;
                        e[0] += 1;
                    }
                }
            }
        }
        println!(
            "{stem:45} {frames:4} frames  unreliable {:4} contact {:4} air {:4}  truth on {:4}  same {same:4} swapped {swapped:4}{}",
            counts[0],
            counts[1],
            counts[2],
            truth.contacts.iter().map(|c| c[0] as usize + c[1] as usize).sum::<usize>(),
            why.map(|w| format!("  ({})", &w[..w.len().min(40)])).unwrap_or_default()
        );
    }
    for (c, [a, k, t]) in &by_content {
        println!(
            "{c:22} agree {:5.1} % of known, known {:5.1} % of foot-frames",
            100.0 * *a as f64 / (*k).max(1) as f64,
            100.0 * *k as f64 / (*t).max(1) as f64
        );
    }
    println!(
        "all: agree {:.1} % of known, known {:.1} %, agree {:.1} % of all",
        100.0 * agree as f64 / known.max(1) as f64,
        100.0 * known as f64 / total.max(1) as f64,
        100.0 * agree as f64 / total.max(1) as f64
    );
}
