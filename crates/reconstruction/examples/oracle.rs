//! Lower bounds of retrieval on the HDM05 clips, mirrored base, scenario DB3 (each actor's
//! clips against the other actors'): the base frame with the smallest root-aligned pose
//! error per test frame (no method can pick better from this base), and the pose error
//! of the single-frame nearest neighbour in feature space (setup E).
//!
//! `cargo run --release -p fewimu-reconstruction --example oracle` (reads
//! `$FEWIMU_DATA/hdm05_asf_amc`, default `../shared/data`).
#![allow(missing_docs, clippy::unwrap_used)]
use fewimu_formats::asf_amc::{read_amc, read_asf};
use fewimu_reconstruction::clip::ClipFrames;
use fewimu_reconstruction::eval::{aligned_positions, eval_joints};
use fewimu_reconstruction::recon::skeleton_of;
use fewimu_reconstruction::{BuildParams, ClipSource, KnowledgeBase};
use nalgebra::{Quaternion, UnitQuaternion};

fn q(v: &[f32]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(
        v[3] as f64,
        v[0] as f64,
        v[1] as f64,
        v[2] as f64,
    ))
}

fn main() {
    let Some(data) = fewimu_testdata::data_dir() else {
        eprintln!("no shared data (set FEWIMU_DATA)");
        return;
    };
    let dir = data.join("hdm05_asf_amc");
    let mut names: Vec<String> = std::fs::read_dir(dir.join("amc"))
        .unwrap()
        .flatten()
        .map(|e| {
            e.file_name()
                .to_string_lossy()
                .trim_end_matches(".amc")
                .to_string()
        })
        .collect();
    names.sort();
    let motions: Vec<_> = names
        .iter()
        .map(|n| {
            let a = n.split('_').nth(1).unwrap();
            let asf =
                read_asf(&std::fs::read(dir.join(format!("asf/HDM_{a}.asf"))).unwrap()).unwrap();
            read_amc(
                &asf,
                &std::fs::read(dir.join(format!("amc/{n}.amc"))).unwrap(),
            )
            .unwrap()
        })
        .collect();
    let sources: Vec<ClipSource> = names
        .iter()
        .zip(&motions)
        .map(|(n, m)| ClipSource {
            name: n.clone(),
            actor: n.split('_').nth(1).map(str::to_owned),
            motion: m,
            contacts: None,
        })
        .collect();
    let kb = KnowledgeBase::build(
        &sources,
        &BuildParams {
            mirror: true,
            ..Default::default()
        },
        &mut |_, _| {},
    )
    .unwrap();
    let (mut sum, mut n) = (0.0, 0usize);
    let (mut sum_feat, mut n_feat) = (0.0, 0usize);
    for (name, m) in names.iter().zip(&motions) {
        let actor = name.split('_').nth(1).unwrap();
        let truth = ClipFrames::compute(name, m, 25.0, None).unwrap();
        let sk = skeleton_of(&truth.motion).unwrap();
        let joints = eval_joints(&sk);
        let nj = sk.len();
        // Base frames of other actors, posed on the test skeleton.
        let base: Vec<usize> = (0..kb.frames())
            .filter(|&i| kb.clips()[kb.clip_of()[i] as usize].actor.as_deref() != Some(actor))
            .collect();
        let posed: Vec<Vec<nalgebra::Vector3<f64>>> = base
            .iter()
            .map(|&i| {
                let mut rot = Vec::with_capacity(nj * 4);
                for j in 0..nj {
                    let r = kb.rotation(i, j);
                    let c = r.quaternion();
                    rot.extend([c.i as f32, c.j as f32, c.k as f32, c.w as f32]);
                }
                aligned_positions(&sk, kb.rotation(i, 0), &rot)
            })
            .collect();
        for f in 0..truth.frames() {
            let t = &truth.rotations[f * nj * 4..(f + 1) * nj * 4];
            let gt = aligned_positions(&sk, q(&t[..4]), t);
            let best = posed
                .iter()
                .map(|p| {
                    joints
                        .iter()
                        .map(|&j| (p[j] - gt[j]).norm_squared())
                        .sum::<f64>()
                })
                .fold(f64::INFINITY, f64::min);
            sum += best * 1e4;
            n += joints.len();
            // Pose error of the feature-space nearest neighbour (setup E, one frame).
            let feat = &truth.acc_mps2[f * 15..f * 15 + 15];
            let (bi, _) = base
                .iter()
                .enumerate()
                .map(|(k, &i)| {
                    (
                        k,
                        kb.features(i)[6..15]
                            .iter()
                            .zip(&feat[6..15])
                            .map(|(a, b)| (a - b) * (a - b))
                            .sum::<f32>(),
                    )
                })
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            sum_feat += joints
                .iter()
                .map(|&j| (posed[bi][j] - gt[j]).norm_squared())
                .sum::<f64>()
                * 1e4;
            n_feat += joints.len();
        }
    }
    println!(
        "DB3 mirrored: oracle pose-space NN {:.2} cm; feature-space NN (E, one frame) {:.2} cm",
        (sum / n as f64).sqrt(),
        (sum_feat / n_feat as f64).sqrt()
    );
}
