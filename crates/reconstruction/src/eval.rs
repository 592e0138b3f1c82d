//! The error measure of the evaluation.
//!
//! **RMS joint-position error**, cm: `sqrt(mean over frames and evaluated joints of
//! ‖p̂ − p‖²)`, with both poses on the test motion's skeleton, **root-aligned**: each pose
//! is put with its root at the origin and its own heading removed (the root rotation
//! `R_yaw(ψ)⁻¹ · R_root`, see [`crate::clip`]). What remains is the posture, the root's
//! tilt included; the root's position and heading, which accelerometers cannot observe
//! without drift, are left out. The evaluated joints are every joint but the root and the
//! fingers and thumbs ([`eval_joints`]; 26 of the 31 ASF joints).

use crate::clip::{yaw, ClipFrames};
use crate::recon::Output;
use crate::KnowledgeBase;
use fewimu_kinematics::{quaternion_xyzw, Skeleton};
use nalgebra::{UnitQuaternion, Vector3};

/// The joints the error is taken over.
pub fn eval_joints(skeleton: &Skeleton) -> Vec<usize> {
    skeleton
        .joints()
        .iter()
        .enumerate()
        .filter(|(j, joint)| {
            let n = joint.name.to_ascii_lowercase();
            *j != 0
                && joint.parent.is_some()
                && !n.contains("finger")
                && !n.contains("thumb")
                && !n.ends_with("_end")
                && !n.contains("end site")
        })
        .map(|(j, _)| j)
        .collect()
}

/// Root-aligned joint positions of one pose: root at the origin, `root_heading_free` as
/// the root rotation.
pub fn aligned_positions(
    skeleton: &Skeleton,
    root_heading_free: UnitQuaternion<f64>,
    rotations: &[f32],
) -> Vec<Vector3<f64>> {
    let n = skeleton.len();
    let mut pos = vec![Vector3::zeros(); n];
    let mut rot = vec![UnitQuaternion::identity(); n];
    for (j, joint) in skeleton.joints().iter().enumerate() {
        let local = if j == 0 {
            root_heading_free
        } else {
            quaternion_xyzw(&rotations[j * 4..j * 4 + 4])
        };
        match joint.parent {
            None => {
                pos[j] = Vector3::zeros();
                rot[j] = local;
            }
            Some(p) => {
                pos[j] = pos[p] + rot[p] * joint.offset_in_parent_m;
                rot[j] = rot[p] * local;
            }
        }
    }
    pos
}

/// Errors of a reconstruction.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorReport {
    /// Per frame, the RMS over the evaluated joints, cm.
    pub per_frame_cm: Vec<f32>,
    /// Sum of squared errors, cm² (to pool motions exactly).
    pub sum_sq_cm2: f64,
    /// Joint samples summed (frames × joints).
    pub samples: usize,
}

impl ErrorReport {
    /// RMS over every frame and joint, cm.
    pub fn rms_cm(&self) -> f64 {
        if self.samples == 0 {
            return f64::NAN;
        }
        (self.sum_sq_cm2 / self.samples as f64).sqrt()
    }

    fn with_capacity(frames: usize) -> ErrorReport {
        ErrorReport {
            per_frame_cm: Vec::with_capacity(frames),
            sum_sq_cm2: 0.0,
            samples: 0,
        }
    }

    /// Adds one frame: its squared error summed over `joints` joints, cm².
    fn add_frame(&mut self, sum_sq_cm2: f64, joints: usize) {
        self.sum_sq_cm2 += sum_sq_cm2;
        self.samples += joints;
        self.per_frame_cm
            .push((sum_sq_cm2 / joints.max(1) as f64).sqrt() as f32);
    }

    /// Pools reports of several motions.
    pub fn pooled(reports: &[ErrorReport]) -> ErrorReport {
        ErrorReport {
            per_frame_cm: reports
                .iter()
                .flat_map(|r| r.per_frame_cm.iter().copied())
                .collect(),
            sum_sq_cm2: reports.iter().map(|r| r.sum_sq_cm2).sum(),
            samples: reports.iter().map(|r| r.samples).sum(),
        }
    }
}

/// The error of `outputs` against `truth` on `skeleton`.
pub fn rms_error(skeleton: &Skeleton, truth: &ClipFrames, outputs: &[Output]) -> ErrorReport {
    let joints = eval_joints(skeleton);
    let n = skeleton.len();
    let mut report = ErrorReport::with_capacity(outputs.len());
    for (f, o) in outputs.iter().enumerate().take(truth.frames()) {
        let t_rot = &truth.rotations[f * n * 4..(f + 1) * n * 4];
        let gt = aligned_positions(skeleton, quaternion_xyzw(&t_rot[..4]), t_rot);
        let root = yaw(f64::from(o.heading_rad)).inverse() * quaternion_xyzw(&o.rotations[..4]);
        let re = aligned_positions(skeleton, root, &o.rotations);
        let mut s = 0.0;
        for &j in &joints {
            s += (re[j] - gt[j]).norm_squared() * 1e4;
        }
        report.add_frame(s, joints.len());
    }
    report
}

/// Root-aligned positions of every base frame posed on `skeleton` (the base's joint
/// layout), over `joints`: `frames × joints.len() × 3` metres, `f32`.
pub fn posed_base(kb: &KnowledgeBase, skeleton: &Skeleton, joints: &[usize]) -> Vec<f32> {
    let n = skeleton.len();
    let mut out = Vec::with_capacity(kb.frames() * joints.len() * 3);
    let mut rot = Vec::with_capacity(n * 4);
    for i in 0..kb.frames() {
        rot.clear();
        for j in 0..n {
            let c = kb.rotation(i, j);
            let c = c.quaternion();
            rot.extend([c.i as f32, c.j as f32, c.k as f32, c.w as f32]);
        }
        let p = aligned_positions(skeleton, kb.rotation(i, 0), &rot);
        for &j in joints {
            out.extend([p[j].x as f32, p[j].y as f32, p[j].z as f32]);
        }
    }
    out
}

/// The retrieval lower bound of `truth` on `kb`: per frame, the error of the base frame
/// whose root-aligned pose is closest to the truth (no method can pick better from this
/// base), measured as [`rms_error`] measures a reconstruction. Exact, by brute force
/// with early exit; `posed` is [`posed_base`] of `kb` on `skeleton` (to reuse it over
/// test motions).
pub fn lower_bound(skeleton: &Skeleton, posed: &[f32], truth: &ClipFrames) -> ErrorReport {
    let joints = eval_joints(skeleton);
    let n = skeleton.len();
    let width = joints.len() * 3;
    let mut report = ErrorReport::with_capacity(truth.frames());
    let mut gt = vec![0f32; width];
    for f in 0..truth.frames() {
        let t_rot = &truth.rotations[f * n * 4..(f + 1) * n * 4];
        let p = aligned_positions(skeleton, quaternion_xyzw(&t_rot[..4]), t_rot);
        for (k, &j) in joints.iter().enumerate() {
            gt[k * 3..k * 3 + 3].copy_from_slice(&[p[j].x as f32, p[j].y as f32, p[j].z as f32]);
        }
        let mut best = f32::INFINITY;
        for row in posed.chunks_exact(width.max(1)) {
            let mut s = 0.0f32;
            for (a, b) in row.chunks_exact(12).zip(gt.chunks_exact(12)) {
                s += a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f32>();
                if s >= best {
                    break;
                }
            }
            if s < best {
                let tail = width - width % 12;
                s += row[tail..]
                    .iter()
                    .zip(&gt[tail..])
                    .map(|(x, y)| (x - y) * (x - y))
                    .sum::<f32>();
                best = best.min(s);
            }
        }
        if !best.is_finite() {
            continue;
        }
        report.add_frame(f64::from(best) * 1e4, joints.len());
    }
    report
}
