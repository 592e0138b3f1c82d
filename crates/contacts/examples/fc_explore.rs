//! Development only: where the final contact (toe-off) sits in the trunk signals after
//! the reference initial contact, on the Voisard trials given (the development split).
//! `cargo run --release -p fewimu-contacts --example fc_explore -- DIR 1 2 3 4 5`
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod dev;

use fewimu_contacts::trunk::body_signals;
use fewimu_contacts::TrunkImu;

fn smooth(x: &[f64], sigma: f64, r: usize) -> Vec<f64> {
    let k: Vec<f64> = (0..=2 * r)
        .map(|j| (-0.5 * ((j as f64 - r as f64) / sigma).powi(2)).exp())
        .collect();
    let s: f64 = k.iter().sum();
    (0..x.len())
        .map(|i| {
            k.iter()
                .enumerate()
                .map(|(j, w)| w / s * x[(i + j).saturating_sub(r).min(x.len() - 1)])
                .sum()
        })
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = std::path::Path::new(&args[1]);
    let mut errs: Vec<Vec<f64>> = vec![Vec::new(); 10];
    let names = [
        "fwd max",
        "fwd min",
        "vert max",
        "vert min",
        "fixed 0.11 s",
        "share 0.2 prev",
        "fwd slope min",
        "vert slope max",
        "mean(fwd min, share)",
        "fwd min from 0.07",
    ];
    let mut offsets = Vec::new();
    for s in &args[2..] {
        for t in 1..=2 {
            let (acc, gyr, j) = dev::voisard_trial(dir, s, t);
            let get = |k: &str| dev::label_pairs(&j, k);
            let (lf, rf) = (get("LeftFootEvents"), get("RightFootEvents"));
            let imu = TrunkImu::new(100.0, &acc, &gyr).unwrap();
            let b = body_signals(&imu, [0.0, 0.0, -1.0], 2.0);
            let sf = smooth(&b.forward_mps2, 5.0, 10);
            let sv = smooth(&b.vertical_mps2, 5.0, 10);
            {
                let d = |v: &[f64]| -> Vec<f64> {
                    (0..v.len())
                        .map(|i| v[(i + 1).min(v.len() - 1)] - v[i.saturating_sub(1)])
                        .collect()
                };
                let (dv, df) = (d(&sv), d(&sf));
                let all: Vec<usize> = lf
                    .iter()
                    .chain(&rf)
                    .map(|p| p.1)
                    .filter(|&i| i > 10 && i + 10 < dv.len())
                    .collect();
                let m = |x: &[f64]| {
                    all.iter()
                        .map(|&i| (i - 5..i + 5).map(|k| x[k]).sum::<f64>())
                        .sum::<f64>()
                        / all.len() as f64
                };
                let corr: f64 = (0..dv.len()).map(|i| dv[i] * df[i]).sum::<f64>()
                    / ((0..dv.len()).map(|i| dv[i] * dv[i]).sum::<f64>()
                        * (0..dv.len()).map(|i| df[i] * df[i]).sum::<f64>())
                    .sqrt();
                // lag of max cross-correlation between v and f within ±0.3 s
                let xc = |lag: isize| -> f64 {
                    (30..sv.len() - 30)
                        .map(|i| sv[i] * sf[(i as isize + lag) as usize])
                        .sum::<f64>()
                };
                let best = (-30..=30).max_by(|a, b| xc(*a).total_cmp(&xc(*b))).unwrap();
                println!("{s}-{t}: mean v' at IC {:+.3}, mean f' at IC {:+.3}, corr(v', f') {:+.3}, xcorr peak lag {best} ({:+.1})", m(&dv), m(&df), corr, xc(best) / xc(0).abs());
            }
            // reference IC = swing end of foot X; FC = next swing start of the other foot.
            let mut ics: Vec<usize> = lf.iter().chain(&rf).map(|p| p.1).collect();
            ics.sort();
            for (swings, other) in [(&lf, &rf), (&rf, &lf)] {
                for &(_, ic) in swings.iter() {
                    let Some(&(fc, _)) = other.iter().find(|o| o.0 > ic && o.0 < ic + 40) else {
                        continue;
                    };
                    offsets.push((fc - ic) as f64 / 100.0);
                    let prev = ics.iter().rev().find(|&&x| x < ic).copied();
                    let first = |sig: &[f64], max: bool| -> Option<usize> {
                        (ic + 4..ic + 30).find(|&c| {
                            if max {
                                sig[c] > sig[c - 1] && sig[c] >= sig[c + 1]
                            } else {
                                sig[c] < sig[c - 1] && sig[c] <= sig[c + 1]
                            }
                        })
                    };
                    let d = |v: Vec<f64>| -> Vec<f64> {
                        (0..v.len())
                            .map(|i| v[(i + 1).min(v.len() - 1)] - v[i.saturating_sub(1)])
                            .collect()
                    };
                    let dsf = d(sf.clone());
                    let dsv = d(sv.clone());
                    let cands = [
                        first(&sf, true),
                        first(&sf, false),
                        first(&sv, true),
                        first(&sv, false),
                        Some(ic + 11),
                        prev.map(|p| ic + ((ic - p) as f64 * 0.2).round() as usize),
                        first(&dsf, false),
                        first(&dsv, true),
                        match (first(&sf, false), prev) {
                            (Some(c), Some(p)) => {
                                Some((c + ic + ((ic - p) as f64 * 0.2).round() as usize) / 2)
                            }
                            (c, _) => c,
                        },
                        (ic + 7..ic + 30).find(|&c| sf[c] < sf[c - 1] && sf[c] <= sf[c + 1]),
                    ];
                    for (k, c) in cands.iter().enumerate() {
                        errs[k].push(c.map_or(1.0, |c| (c as f64 - fc as f64) / 100.0));
                    }
                }
            }
        }
    }
    offsets.sort_by(f64::total_cmp);
    println!(
        "FC − IC: median {:.3} s, p10 {:.3}, p90 {:.3} (n {})",
        offsets[offsets.len() / 2],
        offsets[offsets.len() / 10],
        offsets[9 * offsets.len() / 10],
        offsets.len()
    );
    for (k, e) in errs.iter_mut().enumerate() {
        let within = e.iter().filter(|x| x.abs() <= 0.1).count() as f64 / e.len() as f64;
        let within5 = e.iter().filter(|x| x.abs() <= 0.05).count() as f64 / e.len() as f64;
        e.sort_by(f64::total_cmp);
        println!(
            "{:<16} median error {:+.3} s, within ±0.1 s {:.1} %, ±0.05 s {:.1} %",
            names[k],
            e[e.len() / 2],
            100.0 * within,
            100.0 * within5
        );
    }
}
