//! The body on any skeleton: which joint is the pelvis, the knees, the wrists…, found by
//! name on the conventions people use, and the motion re-rooted at the pelvis.
//!
//! A joint name is read as a **side** and a **part**: the side from `Left`/`Right`
//! anywhere (`LeftForeArm`, `mixamorig:LeftLeg`), `l_`/`r_`, `l.`/`r.` prefixes,
//! `_l`/`_r`, `.l`/`.r`, `-l`/`-r` suffixes in any case (`LowerLeg_L`, `forearm.R`), or
//! the ASF one-letter prefix on the ASF bone names (`ltibia`, `rradius`); the part is
//! what is left, lower case, without separators (`forearm`, `lowerleg`, `tibia`).
//! Namespace prefixes (`mixamorig:`) are dropped; an end site `<bone>_end` has its
//! bone's side and the part with `end` appended (`ltoes_end` → left, `toesend`).
//!
//! Each [`Role`] is the joint whose **origin** is at that point of the body: the knee is
//! the origin of the shank joint (`ltibia`, `LeftLeg`, `LowerLeg_L`), the ankle the
//! origin of the foot joint, and so on. The pelvis is found from the tree, not the
//! name: the lowest common ancestor of the two thighs (`root` in ASF, `Hips` in BVH
//! even under a floor-level `joint_Root`).

use crate::{Error, Motion, Result, Skeleton};
use nalgebra::{UnitQuaternion, Vector3};

/// Left or right.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// The subject's left.
    Left,
    /// The subject's right.
    Right,
}

/// ASF bone names that take a one-letter `l`/`r` prefix.
const ASF_PARTS: [&str; 13] = [
    "hipjoint", "femur", "tibia", "foot", "toes", "clavicle", "humerus", "radius", "wrist", "hand",
    "fingers", "thumb", "shoulder",
];

/// A joint name as side and part (see the module docs).
pub fn side_and_part(name: &str) -> (Option<Side>, String) {
    let base = name.rsplit(':').next().unwrap_or(name);
    let lower = base.to_ascii_lowercase();
    // End sites (`ltoes_end`, `LeftToeBase_end`): the bone's side, the part with `end`.
    if let Some(stem) = lower.strip_suffix("_end").filter(|s| !s.is_empty()) {
        let (side, part) = side_and_part(stem);
        return (side, format!("{part}end"));
    }
    let clean = |s: &str| -> String { s.chars().filter(|c| c.is_ascii_alphanumeric()).collect() };
    for (word, side) in [("left", Side::Left), ("right", Side::Right)] {
        if let Some(i) = lower.find(word) {
            let rest = format!("{}{}", &lower[..i], &lower[i + word.len()..]);
            return (Some(side), clean(&rest));
        }
    }
    for (c, side) in [('l', Side::Left), ('r', Side::Right)] {
        for sep in ['_', '.', '-', ' '] {
            let prefix = format!("{c}{sep}");
            if let Some(rest) = lower.strip_prefix(&prefix) {
                return (Some(side), clean(rest));
            }
            let suffix = format!("{sep}{c}");
            if let Some(rest) = lower.strip_suffix(&suffix) {
                return (Some(side), clean(rest));
            }
        }
        if let Some(rest) = lower.strip_prefix(c) {
            if ASF_PARTS.contains(&rest) {
                return (Some(side), rest.to_owned());
            }
        }
    }
    (None, clean(&lower))
}

/// A point of the body: the joint whose origin is there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Role {
    /// Hip joint centre: origin of the thigh.
    Hip(Side),
    /// Knee: origin of the shank.
    Knee(Side),
    /// Ankle: origin of the foot.
    Ankle(Side),
    /// Ball of the foot: origin of the toes.
    Toe(Side),
    /// Shoulder joint: origin of the upper arm.
    Shoulder(Side),
    /// Elbow: origin of the forearm.
    Elbow(Side),
    /// Wrist: origin of the hand (or the ASF `wrist` bone).
    Wrist(Side),
    /// Base of the neck.
    Neck,
    /// Head.
    Head,
}

impl Role {
    /// Part names for the role, preferred first.
    fn parts(self) -> &'static [&'static str] {
        match self {
            Role::Hip(_) => &["femur", "upleg", "upperleg", "thigh", "hip"],
            Role::Knee(_) => &["tibia", "leg", "lowerleg", "shin", "calf", "knee", "shank"],
            Role::Ankle(_) => &["foot", "ankle"],
            Role::Toe(_) => &["toes", "toebase", "toe", "ball", "toes0"],
            Role::Shoulder(_) => &["humerus", "arm", "upperarm"],
            Role::Elbow(_) => &["radius", "forearm", "lowerarm", "elbow"],
            Role::Wrist(_) => &["wrist", "hand"],
            Role::Neck => &["lowerneck", "neck", "neck1", "neck01"],
            Role::Head => &["head"],
        }
    }

    fn side(self) -> Option<Side> {
        match self {
            Role::Hip(s)
            | Role::Knee(s)
            | Role::Ankle(s)
            | Role::Toe(s)
            | Role::Shoulder(s)
            | Role::Elbow(s)
            | Role::Wrist(s) => Some(s),
            Role::Neck | Role::Head => None,
        }
    }

    /// `"left knee"`, …
    pub fn name(self) -> String {
        let side = match self.side() {
            Some(Side::Left) => "left ",
            Some(Side::Right) => "right ",
            None => "",
        };
        let part = match self {
            Role::Hip(_) => "hip",
            Role::Knee(_) => "knee",
            Role::Ankle(_) => "ankle",
            Role::Toe(_) => "toe",
            Role::Shoulder(_) => "shoulder",
            Role::Elbow(_) => "elbow",
            Role::Wrist(_) => "wrist",
            Role::Neck => "neck",
            Role::Head => "head",
        };
        format!("{side}{part}")
    }

    /// Every role, in the order of the canonical evaluation set.
    pub const ALL: [Role; 16] = [
        Role::Hip(Side::Left),
        Role::Hip(Side::Right),
        Role::Knee(Side::Left),
        Role::Knee(Side::Right),
        Role::Ankle(Side::Left),
        Role::Ankle(Side::Right),
        Role::Toe(Side::Left),
        Role::Toe(Side::Right),
        Role::Shoulder(Side::Left),
        Role::Shoulder(Side::Right),
        Role::Elbow(Side::Left),
        Role::Elbow(Side::Right),
        Role::Wrist(Side::Left),
        Role::Wrist(Side::Right),
        Role::Neck,
        Role::Head,
    ];

    /// The joint of this role on `skeleton`, if its name says so.
    pub fn find(self, skeleton: &Skeleton) -> Option<usize> {
        let parsed: Vec<_> = skeleton
            .joints()
            .iter()
            .map(|j| side_and_part(&j.name))
            .collect();
        self.parts().iter().find_map(|part| {
            parsed
                .iter()
                .position(|(side, p)| *side == self.side() && p == part)
        })
    }
}

/// The pelvis: the lowest common ancestor of the two thighs, or else the root.
pub fn pelvis(skeleton: &Skeleton) -> usize {
    let (Some(l), Some(r)) = (
        Role::Hip(Side::Left).find(skeleton),
        Role::Hip(Side::Right).find(skeleton),
    ) else {
        return 0;
    };
    let chain = |mut j: usize| {
        let mut c = vec![j];
        while let Some(p) = skeleton.joints()[j].parent {
            c.push(p);
            j = p;
        }
        c
    };
    let left = chain(l);
    let right = chain(r);
    left.iter()
        .skip(1)
        .find(|j| right.contains(j))
        .copied()
        .unwrap_or(0)
}

/// Rest-pose position of every joint relative to the root, metres (every local
/// rotation the identity).
pub fn rest_positions_m(skeleton: &Skeleton) -> Vec<Vector3<f64>> {
    let mut pos: Vec<Vector3<f64>> = Vec::with_capacity(skeleton.len());
    for joint in skeleton.joints() {
        pos.push(match joint.parent {
            None => Vector3::zeros(),
            Some(p) => pos[p] + joint.offset_in_parent_m,
        });
    }
    pos
}

/// The body's lateral axis (towards the left) in the root's frame, from the first frame:
/// the direction from the right hip to the left hip, or else from the right knee or
/// shoulder to the left, or else x (the ASF/BVH convention of subjects facing ±z). The
/// hips sit rigidly in the pelvis, so any frame gives the same axis; the body's heading
/// is this axis's yaw, whatever the skeleton's rest pose and axis conventions.
pub fn lateral_axis(motion: &Motion) -> Vector3<f64> {
    let s = &motion.skeleton;
    if motion.frames() == 0 {
        return Vector3::x();
    }
    let mut pos: Vec<Vector3<f64>> = Vec::with_capacity(s.len());
    let mut rot: Vec<UnitQuaternion<f64>> = Vec::with_capacity(s.len());
    for (j, joint) in s.joints().iter().enumerate() {
        let (t, r) = (motion.translation(0, j), motion.rotation(0, j));
        let (p, q) = match joint.parent {
            None => (t, r),
            Some(p) => (pos[p] + rot[p] * t, rot[p] * r),
        };
        pos.push(p);
        rot.push(q);
    }
    for (l, r) in [
        (Role::Hip(Side::Left), Role::Hip(Side::Right)),
        (Role::Knee(Side::Left), Role::Knee(Side::Right)),
        (Role::Shoulder(Side::Left), Role::Shoulder(Side::Right)),
    ] {
        if let (Some(l), Some(r)) = (l.find(s), r.find(s)) {
            let d = rot[0].inverse() * (pos[l] - pos[r]);
            if d.norm() > 1e-3 {
                return d.normalize();
            }
        }
    }
    Vector3::x()
}

/// `motion` with its pelvis ([`pelvis`]) as the root: the joints above the pelvis (a
/// floor-level reference joint, static or not) are folded into the pelvis's world
/// position and rotation and dropped. A motion rooted at its pelvis comes back as it
/// is. Joints that hang off the dropped joints other than through the pelvis are an
/// error, since the re-rooted motion would lose them.
pub fn pelvis_rooted(motion: &Motion) -> Result<Motion> {
    let s = &motion.skeleton;
    let p = pelvis(s);
    if p == 0 {
        return Ok(motion.clone());
    }
    let mut above = Vec::new();
    let mut j = p;
    while let Some(parent) = s.joints()[j].parent {
        above.push(parent);
        j = parent;
    }
    above.reverse();
    let in_subtree = |mut j: usize| loop {
        if j == p {
            return true;
        }
        match s.joints()[j].parent {
            Some(parent) => j = parent,
            None => return false,
        }
    };
    let keep: Vec<usize> = (0..s.len()).filter(|&j| in_subtree(j)).collect();
    if let Some(lost) = (0..s.len()).find(|j| !keep.contains(j) && !above.contains(j)) {
        return Err(Error::Reroot {
            pelvis: s.joints()[p].name.clone(),
            joint: s.joints()[lost].name.clone(),
        });
    }
    let mut new_index = vec![usize::MAX; s.len()];
    for (i, &j) in keep.iter().enumerate() {
        new_index[j] = i;
    }
    let rest = rest_positions_m(s);
    let joints = keep
        .iter()
        .map(|&j| {
            let mut joint = s.joints()[j].clone();
            if j == p {
                joint.parent = None;
                joint.offset_in_parent_m = rest[p];
            } else {
                joint.parent = joint.parent.map(|q| new_index[q]);
            }
            joint
        })
        .collect();
    let skeleton = Skeleton::new(joints)?;
    let frames = motion.frames();
    let mut t = Vec::with_capacity(frames * keep.len() * 3);
    let mut r = Vec::with_capacity(frames * keep.len() * 4);
    for f in 0..frames {
        let mut pos = Vector3::zeros();
        let mut rot = UnitQuaternion::identity();
        for &a in above.iter().chain(std::iter::once(&p)) {
            pos += rot * motion.translation(f, a);
            rot *= motion.rotation(f, a);
        }
        for &j in &keep {
            let (tv, q) = if j == p {
                (pos, rot)
            } else {
                (motion.translation(f, j), motion.rotation(f, j))
            };
            t.extend([tv.x as f32, tv.y as f32, tv.z as f32]);
            let c = q.quaternion();
            r.extend([c.i as f32, c.j as f32, c.k as f32, c.w as f32]);
        }
    }
    debug_assert_eq!(t.len(), frames * keep.len() * 3);
    Motion::new(skeleton, motion.rate_hz, t, r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Joint;

    #[test]
    fn names_are_read_as_side_and_part() {
        let cases = [
            ("ltibia", Some(Side::Left), "tibia"),
            ("rradius", Some(Side::Right), "radius"),
            ("lowerback", None, "lowerback"),
            ("root", None, "root"),
            ("LeftForeArm", Some(Side::Left), "forearm"),
            ("mixamorig:RightLeg", Some(Side::Right), "leg"),
            ("LowerLeg_L", Some(Side::Left), "lowerleg"),
            ("Hand_R", Some(Side::Right), "hand"),
            ("forearm.L", Some(Side::Left), "forearm"),
            ("thigh_r", Some(Side::Right), "thigh"),
            ("L_Knee", Some(Side::Left), "knee"),
            ("RHipJoint", Some(Side::Right), "hipjoint"),
            ("Hips", None, "hips"),
            ("Spine1", None, "spine1"),
            ("ltoes_end", Some(Side::Left), "toesend"),
            ("RightToeBase_end", Some(Side::Right), "toebaseend"),
        ];
        for (name, side, part) in cases {
            assert_eq!(side_and_part(name), (side, part.to_owned()), "{name}");
        }
    }

    /// A floor-level root above `Hips`, bones along +x and the pelvis turned 90° about
    /// z, as Bandai Namco's takes.
    fn floor_rooted() -> Skeleton {
        let j = |n: &str, p: Option<usize>, x: f64, y: f64, z: f64| {
            Joint::new(n, p, Vector3::new(x, y, z))
        };
        Skeleton::new(vec![
            j("joint_Root", None, 0.0, 0.0, 0.0),
            j("Hips", Some(0), 0.0, 0.93, 0.0),
            j("Spine", Some(1), 0.157, 0.0, 0.0),
            j("UpperLeg_L", Some(1), -0.02, -0.065, 0.0),
            j("LowerLeg_L", Some(3), 0.39, 0.0, 0.0),
            j("UpperLeg_R", Some(1), -0.02, 0.065, 0.0),
            j("LowerLeg_R", Some(5), -0.39, 0.0, 0.0),
        ])
        .unwrap()
    }

    #[test]
    fn the_pelvis_is_where_the_legs_meet() {
        let s = floor_rooted();
        assert_eq!(pelvis(&s), 1);
        assert_eq!(Role::Knee(Side::Left).find(&s), Some(4));
        assert_eq!(Role::Hip(Side::Right).find(&s), Some(5));
        // Left is −y in the Hips frame (from the hips' offsets).
        let frame: Vec<f32> = s
            .joints()
            .iter()
            .flat_map(|j| {
                j.offset_in_parent_m
                    .iter()
                    .map(|&v| v as f32)
                    .collect::<Vec<_>>()
            })
            .collect();
        let still = [0.0f32, 0.0, 0.0, 1.0].repeat(s.len());
        let m = Motion::new(s.clone(), 30.0, frame, still).unwrap();
        let l = lateral_axis(&pelvis_rooted(&m).unwrap());
        assert!((l - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-6, "{l}");
    }

    #[test]
    fn rerooting_keeps_every_world_position() {
        let s = floor_rooted();
        let n = s.len();
        let frames = 3;
        let mut t = Vec::new();
        let mut r = Vec::new();
        for f in 0..frames {
            for (j, joint) in s.joints().iter().enumerate() {
                let o = if j == 0 {
                    Vector3::new(0.1 * f as f64, 0.0, 0.2)
                } else {
                    joint.offset_in_parent_m
                };
                t.extend([o.x as f32, o.y as f32, o.z as f32]);
                let q = UnitQuaternion::from_euler_angles(0.1 * j as f64, 0.2 * f as f64, 0.3);
                let c = q.quaternion();
                r.extend([c.i as f32, c.j as f32, c.k as f32, c.w as f32]);
            }
        }
        let m = Motion::new(s.clone(), 30.0, t, r).unwrap();
        let re = pelvis_rooted(&m).unwrap();
        assert_eq!(re.skeleton.len(), n - 1);
        assert_eq!(re.skeleton.joints()[0].name, "Hips");
        let a = m.joint_positions();
        let b = re.joint_positions();
        for f in 0..frames {
            for j in 1..n {
                for k in 0..3 {
                    let x = a[(f * n + j) * 3 + k];
                    let y = b[(f * (n - 1) + j - 1) * 3 + k];
                    assert!((x - y).abs() < 1e-5, "frame {f} joint {j}: {x} vs {y}");
                }
            }
        }
        // A motion rooted at its pelvis stays as it is.
        assert_eq!(pelvis_rooted(&re).unwrap(), re);
    }
}
