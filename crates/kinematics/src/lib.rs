//! Skeletons and forward kinematics.
//!
//! A [`Skeleton`] is a tree of joints in topological order (every parent before its
//! children), each with a fixed offset from its parent in the parent's frame, in metres.
//! A pose gives the root translation and one local rotation per joint;
//! [`Skeleton::forward_kinematics`] turns it into global joint positions and
//! orientations, as flat arrays ready for the viewer (`joints × 3` positions,
//! `joints × 4` quaternions `x, y, z, w`).
//!
//! The file readers (ASF/AMC, BVH, …) build skeletons of this kind; [`demo`] holds the
//! built-in one the app shows without any data.

use nalgebra::{UnitQuaternion, Vector3};

pub mod body;
pub mod demo;
mod edit;
mod foot_contacts;
pub mod gait;
mod motion;
mod physics;
pub mod subject;
mod virtual_imu;
pub use edit::{left_right_partners, mirror, resample};
pub use foot_contacts::{foot_contacts, ContactParams, Contacts, Foot};
pub use motion::{euler_angles, euler_product, quaternion_xyzw, Axis, Channel, Motion};
pub use physics::{
    physics_features, BodyMapping, BodyModel, BodySegment, BodySide, DeLevaRow, PhysicsFeatures,
    PhysicsParams, SegmentEnd, SegmentKind, SegmentParams, Sex, ValidPhysicsParams, DE_LEVA_1996,
};
pub use subject::{Demographics, Gender};
pub use virtual_imu::{simulate, Gravity, ImuReadings, VirtualSensor};

/// Everything that can go wrong in this crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A joint names a parent that does not come before it.
    #[error("joint {joint} ('{name}') has parent {parent}, which is not an earlier joint")]
    BadParent {
        /// Joint index.
        joint: usize,
        /// Joint name.
        name: String,
        /// The parent index given.
        parent: i32,
    },
    /// The skeleton has no joints, or its first joint is not a root.
    #[error("a skeleton needs at least one joint, and joint 0 must be a root")]
    NoRoot,
    /// A pose does not fit the skeleton.
    #[error("pose has {got} {what}, the skeleton needs {expected}")]
    PoseSize {
        /// What was counted.
        what: &'static str,
        /// Count given.
        got: usize,
        /// Count needed.
        expected: usize,
    },
    /// Two joints share a name.
    #[error("joint name '{0}' is used twice")]
    DuplicateName(String),
    /// Resampling parameters were rejected.
    #[error("resampling: {0}")]
    Signal(#[from] fewimu_signal::Error),
    /// Mirroring needs a left/right symmetric tree.
    #[error("cannot mirror: joint '{joint}' and its partner '{partner}' do not hang from mirrored parents")]
    Asymmetric {
        /// The joint.
        joint: String,
        /// Its left/right partner.
        partner: String,
    },
    /// Re-rooting at the pelvis would drop a joint that does not hang from it.
    #[error(
        "cannot re-root at the pelvis '{pelvis}': joint '{joint}' hangs above it, not from it"
    )]
    Reroot {
        /// The pelvis.
        pelvis: String,
        /// A joint outside the pelvis's subtree.
        joint: String,
    },
    /// A frame rate that is not a finite positive number.
    #[error("frame rate must be a finite rate > 0 Hz, got {0}")]
    BadRate(f64),
    /// A parameter outside its range (the gait generator's height, speed, …).
    #[error("{name} = {value} is out of range: expected {expected}")]
    OutOfRange {
        /// The parameter.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// Physics features: no frames, invalid parameters, or a body model that does not fit.
    #[error("physics features: {0}")]
    Physics(String),
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A joint: its name, its parent (`None` for a root) and its offset from the parent in
/// the parent's frame, metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Unique name (`lhumerus`, `LeftArm`, …).
    pub name: String,
    /// Index of the parent joint, which comes earlier in the skeleton.
    pub parent: Option<usize>,
    /// Offset from the parent joint in the parent's frame, metres (for a root: its rest
    /// position in the world).
    pub offset_in_parent_m: Vector3<f64>,
    /// The degrees of freedom the source file animates, in the file's order (BVH channel
    /// order, ASF `dof` order); empty for a fixed joint or an end site. Writers use it.
    pub channels: Vec<Channel>,
}

impl Joint {
    /// A joint with no animated channels.
    pub fn new(
        name: impl Into<String>,
        parent: Option<usize>,
        offset_in_parent_m: Vector3<f64>,
    ) -> Self {
        Self {
            name: name.into(),
            parent,
            offset_in_parent_m,
            channels: Vec::new(),
        }
    }
}

/// A joint tree (or several, for files with more than one root) in topological order:
/// every joint after its parent.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    joints: Vec<Joint>,
}

/// Global joint positions and orientations of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct GlobalPose {
    /// `world_from_joint` translations, metres.
    pub positions_m: Vec<Vector3<f64>>,
    /// `world_from_joint` rotations.
    pub rotations: Vec<UnitQuaternion<f64>>,
}

impl Skeleton {
    /// Builds a skeleton from joints in topological order, checking the tree.
    pub fn new(joints: Vec<Joint>) -> Result<Self> {
        if joints.first().is_none_or(|j| j.parent.is_some()) {
            return Err(Error::NoRoot);
        }
        let mut names = std::collections::HashSet::new();
        for (i, j) in joints.iter().enumerate() {
            if let Some(p) = j.parent {
                if p >= i {
                    return Err(Error::BadParent {
                        joint: i,
                        name: j.name.clone(),
                        parent: p as i32,
                    });
                }
            }
            if !names.insert(j.name.as_str()) {
                return Err(Error::DuplicateName(j.name.clone()));
            }
        }
        Ok(Self { joints })
    }

    /// The joints, parents first.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// Always false: a skeleton has a root.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// Index of the joint called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Every joint's rest offset in its parent's frame, `joints × 3` metres (the flat form
    /// the viewer takes).
    pub fn offsets_m(&self) -> Vec<f32> {
        self.joints
            .iter()
            .flat_map(|j| {
                let o = j.offset_in_parent_m;
                [o.x as f32, o.y as f32, o.z as f32]
            })
            .collect()
    }

    /// Parent index per joint, `-1` for roots (the flat form the viewer takes).
    pub fn parent_indices(&self) -> Vec<i32> {
        self.joints
            .iter()
            .map(|j| j.parent.map_or(-1, |p| p as i32))
            .collect()
    }

    /// Forward kinematics: `world_from_joint = world_from_parent · (offset, local
    /// rotation)`, with the root placed at `root_translation_m`. `local_rotations[i]` is
    /// joint `i`'s rotation relative to its parent's frame.
    pub fn forward_kinematics(
        &self,
        root_translation_m: Vector3<f64>,
        local_rotations: &[UnitQuaternion<f64>],
    ) -> Result<GlobalPose> {
        let n = self.joints.len();
        if local_rotations.len() != n {
            return Err(Error::PoseSize {
                what: "rotations",
                got: local_rotations.len(),
                expected: n,
            });
        }
        let mut positions_m = Vec::with_capacity(n);
        let mut rotations = Vec::with_capacity(n);
        for (joint, local) in self.joints.iter().zip(local_rotations) {
            let (p, r) = match joint.parent {
                None => (root_translation_m + joint.offset_in_parent_m, *local),
                Some(parent) => {
                    let world_from_parent = rotations[parent];
                    let p: Vector3<f64> = positions_m[parent];
                    (
                        p + world_from_parent * joint.offset_in_parent_m,
                        world_from_parent * local,
                    )
                }
            };
            positions_m.push(p);
            rotations.push(r);
        }
        Ok(GlobalPose {
            positions_m,
            rotations,
        })
    }
}

impl GlobalPose {
    /// Appends `joints × 3` positions (metres) as `f32` to `out`.
    pub fn push_positions_f32(&self, out: &mut Vec<f32>) {
        out.extend(
            self.positions_m
                .iter()
                .flat_map(|p| [p.x as f32, p.y as f32, p.z as f32]),
        );
    }

    /// Appends `joints × 4` quaternions (`x, y, z, w`) as `f32` to `out`.
    pub fn push_rotations_f32(&self, out: &mut Vec<f32>) {
        out.extend(self.rotations.iter().flat_map(|r| {
            let q = r.quaternion();
            [q.i as f32, q.j as f32, q.k as f32, q.w as f32]
        }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn chain() -> Skeleton {
        Skeleton::new(vec![
            Joint::new("root", None, Vector3::zeros()),
            Joint::new("a", Some(0), Vector3::new(1.0, 0.0, 0.0)),
            Joint::new("b", Some(1), Vector3::new(1.0, 0.0, 0.0)),
            Joint::new("c", Some(0), Vector3::new(0.0, 2.0, 0.0)),
        ])
        .unwrap()
    }

    #[test]
    fn rotations_compose_down_the_chain() {
        let s = chain();
        let id = UnitQuaternion::identity();
        let quarter_z = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2);
        // Rotating joint 'a' by 90° about z swings 'b' from (2,0,0) to (1,1,0).
        let pose = s
            .forward_kinematics(Vector3::new(0.0, 0.0, 5.0), &[id, quarter_z, id, id])
            .unwrap();
        let want = [
            [0.0, 0.0, 5.0],
            [1.0, 0.0, 5.0],
            [1.0, 1.0, 5.0],
            [0.0, 2.0, 5.0],
        ];
        for (p, w) in pose.positions_m.iter().zip(want) {
            assert!((p - Vector3::from(w)).norm() < 1e-12, "{p:?} vs {w:?}");
        }
        // Rotating the root turns everything.
        let pose = s
            .forward_kinematics(Vector3::zeros(), &[quarter_z, id, id, id])
            .unwrap();
        assert!((pose.positions_m[2] - Vector3::new(0.0, 2.0, 0.0)).norm() < 1e-12);
        assert!((pose.positions_m[3] - Vector3::new(-2.0, 0.0, 0.0)).norm() < 1e-12);
        assert!(pose.rotations[2].angle_to(&quarter_z) < 1e-12);
    }

    #[test]
    fn bone_lengths_survive_any_pose() {
        let s = chain();
        let q = |a: f64, b: f64| UnitQuaternion::from_euler_angles(a, b, a * b);
        let pose = s
            .forward_kinematics(
                Vector3::new(3.0, -1.0, 2.0),
                &[q(0.3, 1.1), q(-2.0, 0.4), q(0.9, 0.9), q(1.5, -0.2)],
            )
            .unwrap();
        for (i, j) in s.joints().iter().enumerate().skip(1) {
            let p = j.parent.unwrap();
            let len = (pose.positions_m[i] - pose.positions_m[p]).norm();
            assert!((len - j.offset_in_parent_m.norm()).abs() < 1e-12);
        }
    }

    #[test]
    fn rejects_malformed_trees_and_poses() {
        let j = |name: &str, parent| Joint::new(name, parent, Vector3::zeros());
        assert_eq!(Skeleton::new(vec![]), Err(Error::NoRoot));
        assert_eq!(Skeleton::new(vec![j("a", Some(0))]), Err(Error::NoRoot));
        assert_eq!(
            Skeleton::new(vec![j("a", None), j("b", Some(2)), j("c", Some(0))]),
            Err(Error::BadParent {
                joint: 1,
                name: "b".into(),
                parent: 2
            })
        );
        assert_eq!(
            Skeleton::new(vec![j("a", None), j("a", Some(0))]),
            Err(Error::DuplicateName("a".into()))
        );
        let s = chain();
        assert_eq!(
            s.forward_kinematics(Vector3::zeros(), &[UnitQuaternion::identity()]),
            Err(Error::PoseSize {
                what: "rotations",
                got: 1,
                expected: 4
            })
        );
        assert_eq!(s.parent_indices(), vec![-1, 0, 1, 0]);
    }
}
