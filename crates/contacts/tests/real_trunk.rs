//! The reassigned spectrogram on real lower-back recordings (Voisard et al. 2023, the
//! clean trials): after the dissertation's pre-processing (25 Hz, moving average of 5,
//! ‖a‖ − g), the strongest reassigned frequency of a straight walk is the step frequency
//! that the foot sensors' swing intervals give — an independent reference.

use fewimu_contacts::ReassignParams;
use fewimu_signal::{preprocess_acc, PreprocessParams};
use fewimu_testdata::{data_dir, read};

/// `(packet counter, acc x, y, z)` rows of an Xsens Awinda text export.
fn lower_back(text: &str) -> Vec<(f64, [f32; 3])> {
    text.lines()
        .skip(2)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l
                .split('\t')
                .map(|t| t.trim().parse().expect("number"))
                .collect();
            (v[0], [v[1] as f32, v[2] as f32, v[3] as f32])
        })
        .collect()
}

fn pairs(v: &serde_json::Value) -> Vec<(usize, usize)> {
    v.as_array()
        .expect("list")
        .iter()
        .map(|p| {
            (
                p[0].as_u64().expect("start") as usize,
                p[1].as_u64().expect("end") as usize,
            )
        })
        .collect()
}

#[test]
fn the_strongest_reassigned_frequency_of_a_straight_walk_is_the_step_frequency() {
    let Some(dir) = data_dir() else {
        return;
    };
    let r = ReassignParams::new(25.0).check().expect("params");
    for subject in [1, 2, 3, 5] {
        let base = format!("voisard2023_ipol_gait_imu/GaitData/{subject}-1");
        let labels = String::from_utf8(read(&dir, &format!("{base}.json"))).expect("utf8");
        let labels: serde_json::Value =
            serde_json::from_str(&labels.replace("NaN", "null")).expect("json");
        let trial = pairs(&serde_json::json!([labels["TrialBoundaries"]]))[0];
        let uturn = pairs(&serde_json::json!([labels["UTurnBoundaries"]]))[0];
        let rows =
            lower_back(&String::from_utf8(read(&dir, &format!("{base}_lb.txt"))).expect("utf8"));
        // The first straight walk: from the start of the trial to the U-turn. These trials
        // lose no packets there (checked, not assumed).
        let (a, b) = (trial.0, uturn.0);
        for w in rows[a..b].windows(2) {
            assert_eq!(
                w[1].0 - w[0].0,
                1.0,
                "{base}: a packet is missing at {}",
                w[0].0
            );
        }
        let acc: Vec<f32> = rows[a..b].iter().flat_map(|(_, v)| *v).collect();
        let x = preprocess_acc(&acc, PreprocessParams::new(100.0)).expect("preprocess");
        let out = r.process(&x).expect("reassign");
        // Power-weighted histogram of the reassigned frequencies, 0.5–4 Hz, 0.05 Hz bins.
        let mut hist = vec![0.0f64; 70];
        for i in 0..out.len() {
            let f = f64::from(out.freqs_hz[i]);
            if (0.5..4.0).contains(&f) {
                hist[((f - 0.5) / 0.05) as usize] +=
                    10f64.powf(f64::from(out.intensities_db[i]) / 10.0);
            }
        }
        let peak = hist
            .iter()
            .enumerate()
            .max_by(|x, y| x.1.total_cmp(y.1))
            .map(|(k, _)| 0.5 + 0.05 * (k as f64 + 0.5))
            .expect("bins");
        // Reference: heel strikes (ends of swing intervals) of both feet in the segment.
        let mut strikes: Vec<usize> = pairs(&labels["LeftFootEvents"])
            .into_iter()
            .chain(pairs(&labels["RightFootEvents"]))
            .map(|(_, end)| end)
            .filter(|&e| e > a && e < b)
            .collect();
        strikes.sort_unstable();
        let mut steps: Vec<usize> = strikes.windows(2).map(|w| w[1] - w[0]).collect();
        steps.sort_unstable();
        assert!(steps.len() >= 8, "{base}: {} steps", steps.len());
        let step_hz = 100.0 / steps[steps.len() / 2] as f64;
        eprintln!(
            "{base}: strongest reassigned frequency {peak:.2} Hz, step frequency {step_hz:.2} Hz"
        );
        assert!(
            (peak - step_hz).abs() < 0.1,
            "{base}: strongest reassigned frequency {peak:.2} Hz, step frequency {step_hz:.2} Hz"
        );
    }
}
