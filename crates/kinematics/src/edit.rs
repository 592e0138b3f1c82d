//! Motion edits the knowledge base needs: resampling to the analysis rate and left/right
//! mirroring (the dissertation's "M" knowledge bases double the data this way).

use crate::{Axis, Error, Motion, Result, Skeleton};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Resamples a motion to `rate_out_hz` with the band-limited resampler of
/// `fewimu-signal` (anti-aliased when down-sampling, e.g. 120 → 25 Hz).
///
/// Translations are resampled per component. Rotations are resampled as quaternion
/// components after making each joint's quaternion sequence sign-continuous (q and −q
/// are the same rotation; the filter must not average across a flip), then renormalised
/// — accurate for the smooth, band-limited rotations of human motion.
pub fn resample(motion: &Motion, rate_out_hz: f64) -> Result<Motion> {
    let resampler = fewimu_signal::ResampleParams::new(motion.rate_hz, rate_out_hz).check()?;
    let n = motion.skeleton.len();
    let frames = motion.frames();
    let translations_m = resampler.process_channels(&motion.translations_m, 3 * n)?;
    let mut rotations = motion.rotations.clone();
    for j in 0..n {
        for f in 1..frames {
            let (prev, cur) = ((f - 1) * n + j, f * n + j);
            let dot: f32 = (0..4)
                .map(|c| rotations[prev * 4 + c] * rotations[cur * 4 + c])
                .sum();
            if dot < 0.0 {
                for c in 0..4 {
                    rotations[cur * 4 + c] = -rotations[cur * 4 + c];
                }
            }
        }
    }
    let mut rotations = resampler.process_channels(&rotations, 4 * n)?;
    for q in rotations.chunks_exact_mut(4) {
        let norm = q.iter().map(|v| v * v).sum::<f32>().sqrt();
        if norm > 0.0 {
            q.iter_mut().for_each(|v| *v /= norm);
        } else {
            q.copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
        }
    }
    Motion::new(
        motion.skeleton.clone(),
        rate_out_hz,
        translations_m,
        rotations,
    )
}

/// The left/right partner of every joint, found by name: `l`/`r` prefixes (CMU, HDM05:
/// `lhumerus`/`rhumerus`), `l_`/`r_`, `Left`/`Right` anywhere in the name (BVH:
/// `LeftArm`), `.L`/`.R` and `_l`/`_r` suffixes. Joints without a partner map to
/// themselves.
pub fn left_right_partners(skeleton: &Skeleton) -> Vec<usize> {
    let names: Vec<&str> = skeleton.joints().iter().map(|j| j.name.as_str()).collect();
    let swap = |name: &str| -> Vec<String> {
        let mut c = Vec::new();
        for (a, b) in [("Left", "Right"), ("left", "right"), ("LEFT", "RIGHT")] {
            if name.contains(a) {
                c.push(name.replacen(a, b, 1));
            }
            if name.contains(b) {
                c.push(name.replacen(b, a, 1));
            }
        }
        for (a, b) in [("l_", "r_"), ("L_", "R_"), ("l", "r"), ("L", "R")] {
            if let Some(rest) = name.strip_prefix(a) {
                c.push(format!("{b}{rest}"));
            }
            if let Some(rest) = name.strip_prefix(b) {
                c.push(format!("{a}{rest}"));
            }
        }
        for (a, b) in [(".L", ".R"), ("_l", "_r"), ("_L", "_R")] {
            if let Some(rest) = name.strip_suffix(a) {
                c.push(format!("{rest}{b}"));
            }
            if let Some(rest) = name.strip_suffix(b) {
                c.push(format!("{rest}{a}"));
            }
        }
        c
    };
    names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            swap(name)
                .iter()
                .find_map(|c| names.iter().position(|n| n == c))
                .unwrap_or(i)
        })
        .collect()
}

/// Mirrors a motion left↔right: reflects it in the plane normal to `lateral` (the axis
/// that points to the subject's side; x for ASF/BVH subjects facing ±z) and swaps every
/// joint's data with its partner's ([`left_right_partners`]). Joint names stay where
/// they are, so a mirrored walk that starts with the right foot now starts with the left.
///
/// Reflection `S` (−1 on the lateral axis) maps a translation `t` to `S·t` and a rotation
/// `R` to `S·R·S`, i.e. the quaternion's two non-lateral vector components change sign.
pub fn mirror(motion: &Motion, lateral: Axis) -> Result<Motion> {
    let partners = left_right_partners(&motion.skeleton);
    let s = &motion.skeleton;
    for (j, joint) in s.joints().iter().enumerate() {
        let p = partners[j];
        let parent_ok = match (joint.parent, s.joints()[p].parent) {
            (None, None) => true,
            (Some(a), Some(b)) => partners[a] == b,
            _ => false,
        };
        if !parent_ok {
            return Err(Error::Asymmetric {
                joint: joint.name.clone(),
                partner: s.joints()[p].name.clone(),
            });
        }
    }
    let k = match lateral {
        Axis::X => 0,
        Axis::Y => 1,
        Axis::Z => 2,
    };
    let reflect = |v: Vector3<f64>| {
        let mut v = v;
        v[k] = -v[k];
        v
    };
    let mut joints = s.joints().to_vec();
    for (j, joint) in joints.iter_mut().enumerate() {
        joint.offset_in_parent_m = reflect(s.joints()[partners[j]].offset_in_parent_m);
    }
    let skeleton = Skeleton::new(joints)?;
    let n = s.len();
    let frames = motion.frames();
    let mut t = Vec::with_capacity(motion.translations_m.len());
    let mut r = Vec::with_capacity(motion.rotations.len());
    for f in 0..frames {
        for &p in &partners {
            let tv = reflect(motion.translation(f, p));
            t.extend([tv.x as f32, tv.y as f32, tv.z as f32]);
            let q = motion.rotation(f, p);
            let c = q.quaternion();
            let mut v = [c.i, c.j, c.k];
            for (axis, comp) in v.iter_mut().enumerate() {
                if axis != k {
                    *comp = -*comp;
                }
            }
            let m = UnitQuaternion::from_quaternion(Quaternion::new(c.w, v[0], v[1], v[2]));
            let m = m.quaternion();
            r.extend([m.i as f32, m.j as f32, m.k as f32, m.w as f32]);
        }
    }
    debug_assert_eq!(t.len(), frames * n * 3);
    Motion::new(skeleton, motion.rate_hz, t, r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{demo, Joint};

    fn demo_motion(rate: f64, frames: usize) -> Motion {
        demo::walk_motion(frames, rate).unwrap()
    }

    #[test]
    fn partners_are_found_by_name() {
        let s = demo::skeleton();
        let p = left_right_partners(&s);
        assert_eq!(s.joints()[p[s.index_of("l_knee").unwrap()]].name, "r_knee");
        assert_eq!(
            p[s.index_of("spine").unwrap()],
            s.index_of("spine").unwrap()
        );
        let names = [
            "Hips",
            "LeftUpLeg",
            "RightUpLeg",
            "lhumerus",
            "rhumerus",
            "thigh.L",
            "thigh.R",
            "root",
        ];
        let joints = names
            .iter()
            .map(|n| {
                Joint::new(
                    *n,
                    if *n == "Hips" { None } else { Some(0) },
                    Vector3::zeros(),
                )
            })
            .collect();
        let s = Skeleton::new(joints).unwrap();
        assert_eq!(left_right_partners(&s), vec![0, 2, 1, 4, 3, 6, 5, 7]);
    }

    #[test]
    fn mirroring_reflects_positions_and_twice_is_identity() {
        let m = demo_motion(60.0, 90);
        let mm = mirror(&m, Axis::X).unwrap();
        let (p, q) = (m.joint_positions(), mm.joint_positions());
        let s = &m.skeleton;
        let partners = left_right_partners(s);
        let n = s.len();
        for f in [0, 17, 89] {
            for j in 0..n {
                let a = &p[(f * n + partners[j]) * 3..][..3];
                let b = &q[(f * n + j) * 3..][..3];
                assert!(
                    (a[0] + b[0]).abs() < 1e-5
                        && (a[1] - b[1]).abs() < 1e-5
                        && (a[2] - b[2]).abs() < 1e-5,
                    "frame {f} joint {j}: {a:?} vs {b:?}"
                );
            }
        }
        let back = mirror(&mm, Axis::X).unwrap();
        for (a, b) in back.joint_positions().iter().zip(&p) {
            assert!((a - b).abs() < 1e-5);
        }
    }

    #[test]
    fn resampling_keeps_the_pose_and_the_bone_lengths() {
        let m = demo_motion(120.0, 600);
        let r = resample(&m, 25.0).unwrap();
        assert_eq!(r.frames(), fewimu_signal::resampled_len(600, 120.0, 25.0));
        assert_eq!(r.frames(), 125);
        assert_eq!(r.rate_hz, 25.0);
        let (p, q) = (m.joint_positions(), r.joint_positions());
        let n = m.skeleton.len();
        // Frame k at 25 Hz is at t = k/25 s = frame 4.8k at 120 Hz; compare where both exist.
        for k in (5..120).step_by(5) {
            let f = k * 24 / 5;
            for j in 0..n {
                let d: f32 = (0..3)
                    .map(|c| (p[(f * n + j) * 3 + c] - q[(k * n + j) * 3 + c]).powi(2))
                    .sum::<f32>()
                    .sqrt();
                assert!(d < 0.01, "k={k} joint {j}: {d} m");
            }
        }
        assert!(matches!(resample(&m, -1.0), Err(Error::Signal(_))));
    }
}
