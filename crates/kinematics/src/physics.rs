//! Physics-based features per frame (the dissertation's `physics_based_features`): the
//! whole-body centre of mass (COM), the zero-moment point (ZMP) on the ground and the
//! angular momentum about the COM, from segment masses and inertias of a published
//! anthropometric table.
//!
//! # Segment parameters
//!
//! Masses, COM positions and radii of gyration come from
//! P. de Leva (1996), "Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters",
//! *Journal of Biomechanics* 29(9):1223–1230, doi:10.1016/0021-9290(95)00178-6, Table 4
//! ([`DE_LEVA_1996`]; the head and trunk rows are the ones that end at C7, the landmark a
//! skeleton's neck joint stands for). Radii of gyration are read as: *sagittal* = about the
//! antero-posterior axis, *transverse* = about the medio-lateral axis, *longitudinal* =
//! about the segment's long axis (the table's headings leave the first two open to
//! interpretation; the trunk and hand values fit this reading, and the two differ little).
//!
//! # Body model
//!
//! [`BodyModel::for_skeleton`] finds the segments by joint names (case-insensitive, any
//! `namespace:` prefix such as `mixamorig:` dropped; sides as `Left`/`Right` or `l`/`r`
//! prefixes, `Left`/`Right` suffixes or `_l`/`.r` suffixes), trying in turn:
//!
//! * [`BodyMapping::Asf`]: Acclaim ASF skeletons of CMU and HDM05 (joints at bone starts:
//!   `lfemur` = hip, `ltibia` = knee, `lfoot` = ankle, `ltoes`, `lhumerus` = shoulder,
//!   `lradius` = elbow, `lhand` = wrist — CMU's `lwrist` bone is the distal forearm —,
//!   `lowerneck` = C7, `head`);
//! * [`BodyMapping::BoneNames`]: BVH skeletons named after bones (Mixamo, MotionBuilder,
//!   Daz: `LeftUpLeg`/`lThigh`, `LeftLeg`/`lShin`, `LeftFoot`, `LeftToeBase`, `LeftArm`/
//!   `lShldr`, `LeftForeArm`, `LeftHand`, `Neck`, `Head`);
//! * [`BodyMapping::JointNames`]: skeletons named after joints (the CMU BVH conversions:
//!   `LeftHip`, `LeftKnee`, `LeftAnkle`, `LeftToe`, `LeftShoulder`, `LeftElbow`,
//!   `LeftWrist`, `lowerneck`; the [`demo`](crate::demo) skeleton: `l_hip`, …).
//!
//! A layout is accepted when every joint it needs is found (toes are optional), the chains
//! hip → knee → ankle and shoulder → elbow → wrist descend the tree, and the rest pose (all
//! local rotations zero) is upright in a y-up world: the trunk points up and the legs
//! down. Otherwise — a quadruped such as the dog BVHs, whose joints carry human names — the
//! model falls back to [`BodyMapping::UniformRods`]: every bone of non-zero length is a
//! uniform slender rod with a share of the total mass proportional to its length.
//!
//! The fourteen segments of a recognised skeleton are the trunk (mid-hip → C7, oriented by
//! the pelvis), head + neck (C7 → top of the head, oriented by the head joint), and per side
//! the upper arm, forearm, hand (wrist → finger base), thigh, shank and foot (ankle → toe
//! tip), each oriented by its proximal joint. Approximations: the trunk is one rigid body
//! turning with the pelvis; the foot's table row runs heel → toe tip, applied here from the
//! ankle; the head's distal end is the head's end site (or the head joint when it has
//! none). Masses are scaled to add up to the given total exactly (the female column sums to
//! 99.99 %). Clavicles, the ASF pelvis bones (`lhipjoint`), thumbs and tails carry no mass.
//!
//! Segment inertia tensors are fixed in the orienting joint's frame, built in the rest
//! pose (where every joint frame is world-aligned) from the segment's long axis, the body's
//! forward direction (left × up, left from the right to the left hip) and the radii times
//! the segment's rest length.
//!
//! # Per-frame features
//!
//! [`physics_features`] runs forward kinematics in `f64`, places each segment's COM at
//! `proximal + c · (distal − proximal)` and returns, per frame:
//!
//! * **COM** `r_c = Σ mᵢ rᵢ / M`.
//! * **ZMP** from the point-mass (cart-table) model: the body is a point mass at the COM
//!   on flat horizontal ground at `y = ground_height_m`, y up, and the rate of change of the
//!   angular momentum about the COM is neglected; then the point on the ground about which
//!   gravity and inertial forces have no horizontal moment is
//!   `x_zmp = x_c − (y_c − y_ground) · ẍ_c / (ÿ_c + g)`, and likewise for z. It is `NaN`
//!   when `ÿ_c + g ≤ 0` (flight or free fall: the feet carry no load), or below a
//!   threshold ([`PhysicsParams::min_support_mps2`]). Optionally the COM trajectory is
//!   smoothed first ([`PhysicsParams::com_smoothing_radius_frames`]).
//! * **Angular momentum about the COM**
//!   `L = Σ mᵢ (rᵢ − r_c) × (vᵢ − v_c) + Σ Rᵢ Iᵢ Rᵢᵀ ωᵢ`, with `Rᵢ` the orienting joint's
//!   global rotation and `ωᵢ` its world angular velocity.
//!
//! **Derivatives.** Velocities use central differences `(p[t+1] − p[t−1]) / 2Δt` inside
//! and the second-order one-sided stencil `(−3p₀ + 4p₁ − p₂) / 2Δt` at the first frame,
//! mirrored at the last (forward / backward differences for 2 frames); accelerations use
//! `(p[t+1] − 2p[t] + p[t−1]) / Δt²` inside, and the first and last frame take the value of
//! their neighbour (one-sided: exact for constant acceleration, and far less noisy on mocap
//! than the 4-point one-sided stencil); zero for 1 or 2 frames.
//! Angular velocities are `log(R[t+1] · R[t−1]⁻¹) / 2Δt` inside and forward / backward
//! differences at the ends. A single frame has zero velocities. Differences amplify noise:
//! resample to the analysis rate or smooth the COM for the ZMP of raw mocap.

use crate::{Error, Motion, Result, Skeleton};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// Sex, which selects the column of the anthropometric table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Sex {
    /// Female values.
    Female,
    /// Male values.
    Male,
}

/// The body segments of the anthropometric table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SegmentKind {
    /// Head and neck (vertex → C7).
    HeadNeck,
    /// Trunk (C7 → mid-point of the hip joint centres).
    Trunk,
    /// Upper arm (shoulder → elbow joint centre).
    UpperArm,
    /// Forearm (elbow → wrist joint centre).
    Forearm,
    /// Hand (wrist joint centre → 3rd metacarpale).
    Hand,
    /// Thigh (hip → knee joint centre).
    Thigh,
    /// Shank (knee joint centre → lateral malleolus).
    Shank,
    /// Foot (heel → tip of the longest toe).
    Foot,
}

impl SegmentKind {
    /// Lower-case English name (`head and neck`, `upper arm`, …).
    pub fn name(self) -> &'static str {
        match self {
            SegmentKind::HeadNeck => "head and neck",
            SegmentKind::Trunk => "trunk",
            SegmentKind::UpperArm => "upper arm",
            SegmentKind::Forearm => "forearm",
            SegmentKind::Hand => "hand",
            SegmentKind::Thigh => "thigh",
            SegmentKind::Shank => "shank",
            SegmentKind::Foot => "foot",
        }
    }

    /// The table row of this segment.
    pub fn de_leva(self) -> &'static DeLevaRow {
        let i = match self {
            SegmentKind::HeadNeck => 0,
            SegmentKind::Trunk => 1,
            SegmentKind::UpperArm => 2,
            SegmentKind::Forearm => 3,
            SegmentKind::Hand => 4,
            SegmentKind::Thigh => 5,
            SegmentKind::Shank => 6,
            SegmentKind::Foot => 7,
        };
        &DE_LEVA_1996[i]
    }
}

/// Inertial parameters of one segment for one sex, as fractions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentParams {
    /// Segment mass / body mass.
    pub mass_fraction: f64,
    /// Distance of the segment's COM from the row's `origin` landmark towards its `end`
    /// landmark / segment length.
    pub com_from_origin: f64,
    /// Radius of gyration about the sagittal (antero-posterior) axis / segment length.
    pub r_sagittal: f64,
    /// Radius of gyration about the transverse (medio-lateral) axis / segment length.
    pub r_transverse: f64,
    /// Radius of gyration about the longitudinal axis / segment length.
    pub r_longitudinal: f64,
}

/// One row of de Leva (1996), Table 4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeLevaRow {
    /// The segment.
    pub segment: SegmentKind,
    /// Landmark the COM position is measured from.
    pub origin: &'static str,
    /// The other end of the segment's length.
    pub end: &'static str,
    /// Female values.
    pub female: SegmentParams,
    /// Male values.
    pub male: SegmentParams,
}

impl DeLevaRow {
    /// The column for `sex`.
    pub fn params(&self, sex: Sex) -> &SegmentParams {
        match sex {
            Sex::Female => &self.female,
            Sex::Male => &self.male,
        }
    }
}

const fn row(
    segment: SegmentKind,
    origin: &'static str,
    end: &'static str,
    female: [f64; 5],
    male: [f64; 5],
) -> DeLevaRow {
    const fn p(v: [f64; 5]) -> SegmentParams {
        SegmentParams {
            mass_fraction: v[0],
            com_from_origin: v[1],
            r_sagittal: v[2],
            r_transverse: v[3],
            r_longitudinal: v[4],
        }
    }
    DeLevaRow {
        segment,
        origin,
        end,
        female: p(female),
        male: p(male),
    }
}

/// de Leva P. (1996). Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters.
/// *Journal of Biomechanics* 29(9):1223–1230. doi:10.1016/0021-9290(95)00178-6.
///
/// Table 4, as fractions: `[mass, COM from origin, r sagittal, r transverse,
/// r longitudinal]`, female then male. Head and trunk use the rows ending at C7 (CERV).
/// Every row counts once: arms and legs appear twice in a body.
#[rustfmt::skip]
pub const DE_LEVA_1996: [DeLevaRow; 8] = [
    // segment, origin, end, female, male
    row(SegmentKind::HeadNeck, "VERT (vertex)", "CERV (C7)",
        [0.0668, 0.4841, 0.271, 0.295, 0.261], [0.0694, 0.5002, 0.303, 0.315, 0.261]),
    row(SegmentKind::Trunk, "CERV (C7)", "MIDH (mid-point of the hip joint centres)",
        [0.4257, 0.4964, 0.307, 0.292, 0.147], [0.4346, 0.5138, 0.328, 0.306, 0.169]),
    row(SegmentKind::UpperArm, "SJC (shoulder joint centre)", "EJC (elbow joint centre)",
        [0.0255, 0.5754, 0.278, 0.260, 0.148], [0.0271, 0.5772, 0.285, 0.269, 0.158]),
    row(SegmentKind::Forearm, "EJC (elbow joint centre)", "WJC (wrist joint centre)",
        [0.0138, 0.4559, 0.261, 0.257, 0.094], [0.0162, 0.4574, 0.276, 0.265, 0.121]),
    row(SegmentKind::Hand, "WJC (wrist joint centre)", "MET3 (3rd metacarpale)",
        [0.0056, 0.7474, 0.531, 0.454, 0.335], [0.0061, 0.7900, 0.628, 0.513, 0.401]),
    row(SegmentKind::Thigh, "HJC (hip joint centre)", "KJC (knee joint centre)",
        [0.1478, 0.3612, 0.369, 0.364, 0.162], [0.1416, 0.4095, 0.329, 0.329, 0.149]),
    row(SegmentKind::Shank, "KJC (knee joint centre)", "LMAL (lateral malleolus)",
        [0.0481, 0.4416, 0.271, 0.267, 0.093], [0.0433, 0.4459, 0.255, 0.249, 0.103]),
    row(SegmentKind::Foot, "HEEL", "TTIP (tip of the longest toe)",
        [0.0129, 0.4014, 0.299, 0.279, 0.139], [0.0137, 0.4415, 0.257, 0.245, 0.124]),
];

/// Left or right.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BodySide {
    /// Left.
    Left,
    /// Right.
    Right,
}

/// How a [`BodyModel`] was built from its skeleton.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BodyMapping {
    /// Acclaim ASF names (CMU, HDM05), de Leva segments.
    Asf,
    /// BVH names after bones (Mixamo, MotionBuilder, Daz), de Leva segments.
    BoneNames,
    /// Names after joints (CMU BVH conversions, the demo skeleton), de Leva segments.
    JointNames,
    /// Not a recognised upright human: every bone a uniform slender rod, mass
    /// proportional to length.
    UniformRods,
}

/// One end of a segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SegmentEnd {
    /// A joint (or end site).
    Joint(usize),
    /// The mid-point of two joints (the trunk's lower end between the hips).
    Midpoint(usize, usize),
}

impl SegmentEnd {
    /// The joints that define the end (the same twice for [`SegmentEnd::Joint`]).
    pub fn joints(self) -> (usize, usize) {
        match self {
            SegmentEnd::Joint(j) => (j, j),
            SegmentEnd::Midpoint(a, b) => (a, b),
        }
    }

    /// The end's position given every joint's position.
    pub fn position(self, joints_m: &[Vector3<f64>]) -> Vector3<f64> {
        match self {
            SegmentEnd::Joint(j) => joints_m[j],
            SegmentEnd::Midpoint(a, b) => (joints_m[a] + joints_m[b]) * 0.5,
        }
    }

    fn max_joint(self) -> usize {
        let (a, b) = self.joints();
        a.max(b)
    }
}

/// A rigid segment of a [`BodyModel`].
#[derive(Debug, Clone, PartialEq)]
pub struct BodySegment {
    /// Name (`left thigh`, `trunk`, or `parent-child` for a rod).
    pub name: String,
    /// The table segment; `None` for a [`BodyMapping::UniformRods`] rod.
    pub kind: Option<SegmentKind>,
    /// Side, for paired segments.
    pub side: Option<BodySide>,
    /// Proximal end.
    pub proximal: SegmentEnd,
    /// Distal end.
    pub distal: SegmentEnd,
    /// Joint whose global rotation orients the segment (and its inertia tensor).
    pub frame_joint: usize,
    /// Mass, kg.
    pub mass_kg: f64,
    /// COM position from the proximal towards the distal end / segment length.
    pub com_fraction: f64,
    /// Proximal-to-distal distance in the rest pose, metres.
    pub length_m: f64,
    /// Inertia tensor about the segment's COM in `frame_joint`'s frame, kg·m².
    pub inertia_kgm2: Matrix3<f64>,
}

impl BodySegment {
    /// The COM position given every joint's position.
    pub fn com_position(&self, joints_m: &[Vector3<f64>]) -> Vector3<f64> {
        let p = self.proximal.position(joints_m);
        p + (self.distal.position(joints_m) - p) * self.com_fraction
    }
}

/// Segment masses and inertias for one skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyModel {
    sex: Sex,
    total_mass_kg: f64,
    mapping: BodyMapping,
    joints: usize,
    segments: Vec<BodySegment>,
}

impl BodyModel {
    /// Builds the model of `skeleton` for a body of `total_mass_kg` (see the module docs
    /// for the mapping). Never fails: a skeleton it cannot map gets
    /// [`BodyMapping::UniformRods`]. A mass that is not finite and positive is kept as given
    /// and rejected by [`physics_features`].
    pub fn for_skeleton(skeleton: &Skeleton, sex: Sex, total_mass_kg: f64) -> Self {
        let rest = rest_positions(skeleton);
        let segments = LAYOUTS.iter().find_map(|layout| {
            let body = find_body(skeleton, &rest, layout)?;
            Some((
                layout.mapping,
                human_segments(skeleton, &rest, &body, sex, total_mass_kg),
            ))
        });
        let (mapping, segments) = segments.unwrap_or_else(|| {
            (
                BodyMapping::UniformRods,
                rod_segments(skeleton, total_mass_kg),
            )
        });
        Self {
            sex,
            total_mass_kg,
            mapping,
            joints: skeleton.len(),
            segments,
        }
    }

    /// The segments.
    pub fn segments(&self) -> &[BodySegment] {
        &self.segments
    }

    /// How the skeleton was mapped.
    pub fn mapping(&self) -> BodyMapping {
        self.mapping
    }

    /// Whether the skeleton was not recognised and the bones became uniform rods.
    pub fn is_fallback(&self) -> bool {
        self.mapping == BodyMapping::UniformRods
    }

    /// The sex given.
    pub fn sex(&self) -> Sex {
        self.sex
    }

    /// The total mass given, kg (the segments add up to it).
    pub fn total_mass_kg(&self) -> f64 {
        self.total_mass_kg
    }

    /// Number of joints of the skeleton the model was built for.
    pub fn joint_count(&self) -> usize {
        self.joints
    }
}

// ---------------------------------------------------------------------------------------
// Mapping by names.

#[derive(Clone, Copy, PartialEq, Eq)]
enum Role {
    Neck,
    Head,
    Hip,
    Knee,
    Ankle,
    Toe,
    Shoulder,
    Elbow,
    Wrist,
}

const SIDED: [Role; 7] = [
    Role::Hip,
    Role::Knee,
    Role::Ankle,
    Role::Toe,
    Role::Shoulder,
    Role::Elbow,
    Role::Wrist,
];

struct Layout {
    mapping: BodyMapping,
    /// Accepted normalised base names per role, in order of preference.
    names: [(Role, &'static [&'static str]); 9],
}

const LAYOUTS: [Layout; 3] = [
    Layout {
        mapping: BodyMapping::Asf,
        names: [
            (Role::Neck, &["lowerneck"]),
            (Role::Head, &["head"]),
            (Role::Hip, &["femur"]),
            (Role::Knee, &["tibia"]),
            (Role::Ankle, &["foot"]),
            (Role::Toe, &["toes"]),
            (Role::Shoulder, &["humerus"]),
            (Role::Elbow, &["radius"]),
            (Role::Wrist, &["hand"]),
        ],
    },
    Layout {
        mapping: BodyMapping::BoneNames,
        names: [
            (Role::Neck, &["lowerneck", "neck"]),
            (Role::Head, &["head"]),
            (Role::Hip, &["upleg", "thigh", "upperleg"]),
            (Role::Knee, &["leg", "shin", "lowerleg", "calf"]),
            (Role::Ankle, &["foot"]),
            (Role::Toe, &["toebase", "toe", "toes"]),
            (Role::Shoulder, &["arm", "shldr", "upperarm"]),
            (Role::Elbow, &["forearm", "lowerarm"]),
            (Role::Wrist, &["hand"]),
        ],
    },
    Layout {
        mapping: BodyMapping::JointNames,
        names: [
            (Role::Neck, &["lowerneck", "neck"]),
            (Role::Head, &["head"]),
            (Role::Hip, &["hip"]),
            (Role::Knee, &["knee"]),
            (Role::Ankle, &["ankle"]),
            (Role::Toe, &["toe", "toes", "toebase"]),
            (Role::Shoulder, &["shoulder"]),
            (Role::Elbow, &["elbow"]),
            (Role::Wrist, &["wrist"]),
        ],
    },
];

/// Lower-case alphanumerics after the last `:`.
fn normalise(name: &str) -> String {
    let base = name.rsplit(':').next().unwrap_or(name);
    base.chars()
        .filter(char::is_ascii_alphanumeric)
        .map(|c| c.to_ascii_lowercase())
        .collect()
}

/// Every reading of a joint name as `(side, base)`: unsided, side prefixes and suffixes.
fn name_readings(name: &str) -> Vec<(Option<BodySide>, String)> {
    let n = normalise(name);
    let mut out = vec![(None, n.clone())];
    for (word, side) in [("left", BodySide::Left), ("right", BodySide::Right)] {
        if let Some(rest) = n.strip_prefix(word) {
            out.push((Some(side), rest.to_string()));
        }
        if let Some(rest) = n.strip_suffix(word) {
            out.push((Some(side), rest.to_string()));
        }
    }
    for (letter, side) in [('l', BodySide::Left), ('r', BodySide::Right)] {
        if let Some(rest) = n.strip_prefix(letter) {
            out.push((Some(side), rest.to_string()));
        }
    }
    // `hip_l`, `Hip.R`, `hip-l`, `hip l`: a letter suffix after a separator.
    let lower = name.rsplit(':').next().unwrap_or(name).to_ascii_lowercase();
    for (letter, side) in [('l', BodySide::Left), ('r', BodySide::Right)] {
        for sep in ['_', '.', '-', ' '] {
            let suffix: String = [sep, letter].iter().collect();
            if lower.ends_with(&suffix) {
                out.push((Some(side), n[..n.len() - 1].to_string()));
            }
        }
    }
    out
}

/// The joints of a recognised human.
struct Body {
    pelvis: usize,
    neck: usize,
    head: usize,
    /// Per side (left, right): hip, knee, ankle, toe, shoulder, elbow, wrist.
    limbs: [[Option<usize>; 7]; 2],
}

impl Body {
    fn limb(&self, side: usize, role: Role) -> Option<usize> {
        let k = SIDED.iter().position(|&r| r == role)?;
        self.limbs[side][k]
    }
}

fn find_role(
    skeleton: &Skeleton,
    readings: &[Vec<(Option<BodySide>, String)>],
    names: &[&str],
    side: Option<BodySide>,
) -> Option<usize> {
    names.iter().find_map(|want| {
        (0..skeleton.len()).find(|&j| {
            readings[j]
                .iter()
                .any(|(s, base)| *s == side && base == want)
        })
    })
}

fn is_ancestor(skeleton: &Skeleton, ancestor: usize, mut j: usize) -> bool {
    let joints = skeleton.joints();
    loop {
        if j == ancestor {
            return true;
        }
        match joints[j].parent {
            Some(p) => j = p,
            None => return false,
        }
    }
}

fn common_ancestor(skeleton: &Skeleton, a: usize, b: usize) -> Option<usize> {
    let joints = skeleton.joints();
    let mut j = Some(a);
    while let Some(k) = j {
        if is_ancestor(skeleton, k, b) {
            return Some(k);
        }
        j = joints[k].parent;
    }
    None
}

/// Rest-pose (all rotations zero) joint positions: every joint frame is world-aligned.
fn rest_positions(skeleton: &Skeleton) -> Vec<Vector3<f64>> {
    let mut out: Vec<Vector3<f64>> = Vec::with_capacity(skeleton.len());
    for j in skeleton.joints() {
        let p = match j.parent {
            None => j.offset_in_parent_m,
            Some(p) => out[p] + j.offset_in_parent_m,
        };
        out.push(p);
    }
    out
}

/// Whether `to − from` points up: at least 30° above the horizontal (y ≥ ½ length).
fn points_up(from: Vector3<f64>, to: Vector3<f64>) -> bool {
    let d = to - from;
    let len = d.norm();
    len > 0.0 && d.y >= 0.5 * len
}

fn find_body(skeleton: &Skeleton, rest: &[Vector3<f64>], layout: &Layout) -> Option<Body> {
    let readings: Vec<_> = skeleton
        .joints()
        .iter()
        .map(|j| name_readings(&j.name))
        .collect();
    let names = |role: Role| {
        layout
            .names
            .iter()
            .find(|(r, _)| *r == role)
            .map_or(&[][..], |(_, n)| *n)
    };
    let neck = find_role(skeleton, &readings, names(Role::Neck), None)?;
    let head = find_role(skeleton, &readings, names(Role::Head), None)?;
    let mut limbs = [[None; 7]; 2];
    for (s, side) in [BodySide::Left, BodySide::Right].into_iter().enumerate() {
        for (k, &role) in SIDED.iter().enumerate() {
            limbs[s][k] = find_role(skeleton, &readings, names(role), Some(side));
        }
    }
    let mut body = Body {
        pelvis: 0,
        neck,
        head,
        limbs,
    };
    for s in 0..2 {
        let chain = |roles: [Role; 3]| -> Option<[usize; 3]> {
            Some([
                body.limb(s, roles[0])?,
                body.limb(s, roles[1])?,
                body.limb(s, roles[2])?,
            ])
        };
        let [hip, knee, ankle] = chain([Role::Hip, Role::Knee, Role::Ankle])?;
        let [shoulder, elbow, wrist] = chain([Role::Shoulder, Role::Elbow, Role::Wrist])?;
        let descends = |a: usize, b: usize| a != b && is_ancestor(skeleton, a, b);
        let chains = descends(hip, knee)
            && descends(knee, ankle)
            && descends(shoulder, elbow)
            && descends(elbow, wrist);
        if !chains
            || descends(ankle, neck)
            || descends(wrist, neck)
            || !points_up(rest[ankle], rest[hip])
        {
            return None;
        }
        // A toe that is not below the ankle is no toe.
        if let Some(toe) = body.limb(s, Role::Toe) {
            if !descends(ankle, toe) {
                body.limbs[s][3] = None;
            }
        }
    }
    let hips = (body.limb(0, Role::Hip)?, body.limb(1, Role::Hip)?);
    body.pelvis = common_ancestor(skeleton, hips.0, hips.1)?;
    let mid_hip = (rest[hips.0] + rest[hips.1]) * 0.5;
    if !is_ancestor(skeleton, body.pelvis, neck)
        || !is_ancestor(skeleton, neck, head)
        || !points_up(mid_hip, rest[neck])
    {
        return None;
    }
    Some(body)
}

/// The distal tip below `joint`: the preferred child (by name), through zero-length
/// links, or `joint` itself when it has no child.
fn tip(skeleton: &Skeleton, rest: &[Vector3<f64>], joint: usize, prefer: &[&str]) -> usize {
    let joints = skeleton.joints();
    let mut j = joint;
    loop {
        let children: Vec<usize> = (j + 1..joints.len())
            .filter(|&c| joints[c].parent == Some(j))
            .collect();
        let name = |c: usize| normalise(&joints[c].name);
        let pick = prefer
            .iter()
            .find_map(|p| children.iter().copied().find(|&c| name(c).contains(p)))
            .or_else(|| {
                children
                    .iter()
                    .copied()
                    .find(|&c| !["thumb", "eye", "jaw"].iter().any(|x| name(c).contains(x)))
            })
            .or_else(|| children.first().copied());
        match pick {
            None => return j,
            Some(c) if (rest[c] - rest[joint]).norm() > 1e-9 => return c,
            Some(c) => j = c,
        }
    }
}

struct Template {
    kind: SegmentKind,
    side: Option<BodySide>,
    proximal: SegmentEnd,
    distal: SegmentEnd,
    frame_joint: usize,
    /// Whether the table's origin landmark is the segment's distal end.
    origin_is_distal: bool,
}

fn human_segments(
    skeleton: &Skeleton,
    rest: &[Vector3<f64>],
    body: &Body,
    sex: Sex,
    total_mass_kg: f64,
) -> Vec<BodySegment> {
    let limb = |s: usize, role| body.limb(s, role).unwrap_or(body.pelvis);
    let (hip_l, hip_r) = (limb(0, Role::Hip), limb(1, Role::Hip));
    let mut templates = vec![
        Template {
            kind: SegmentKind::Trunk,
            side: None,
            proximal: SegmentEnd::Midpoint(hip_l, hip_r),
            distal: SegmentEnd::Joint(body.neck),
            frame_joint: body.pelvis,
            origin_is_distal: true,
        },
        Template {
            kind: SegmentKind::HeadNeck,
            side: None,
            proximal: SegmentEnd::Joint(body.neck),
            distal: SegmentEnd::Joint(tip(skeleton, rest, body.head, &["top", "end"])),
            frame_joint: body.head,
            origin_is_distal: true,
        },
    ];
    for (s, side) in [BodySide::Left, BodySide::Right].into_iter().enumerate() {
        let (hip, knee, ankle) = (
            limb(s, Role::Hip),
            limb(s, Role::Knee),
            limb(s, Role::Ankle),
        );
        let (shoulder, elbow, wrist) = (
            limb(s, Role::Shoulder),
            limb(s, Role::Elbow),
            limb(s, Role::Wrist),
        );
        let toe_tip = match body.limb(s, Role::Toe) {
            Some(toe) => tip(skeleton, rest, toe, &["end"]),
            None => tip(skeleton, rest, ankle, &["toe", "end"]),
        };
        let hand_tip = tip(
            skeleton,
            rest,
            wrist,
            &["middle", "finger", "index", "hand"],
        );
        let bone = |kind, a: usize, b: usize| Template {
            kind,
            side: Some(side),
            proximal: SegmentEnd::Joint(a),
            distal: SegmentEnd::Joint(b),
            frame_joint: a,
            origin_is_distal: false,
        };
        templates.extend([
            bone(SegmentKind::UpperArm, shoulder, elbow),
            bone(SegmentKind::Forearm, elbow, wrist),
            bone(SegmentKind::Hand, wrist, hand_tip),
            bone(SegmentKind::Thigh, hip, knee),
            bone(SegmentKind::Shank, knee, ankle),
            bone(SegmentKind::Foot, ankle, toe_tip),
        ]);
    }
    let fraction_sum: f64 = templates
        .iter()
        .map(|t| t.kind.de_leva().params(sex).mass_fraction)
        .sum();
    let left = (rest[hip_l] - rest[hip_r])
        .try_normalize(1e-12)
        .unwrap_or(Vector3::x());
    let up = Vector3::y();
    let forward = left.cross(&up).try_normalize(1e-12).unwrap_or(Vector3::z());
    templates
        .into_iter()
        .map(|t| {
            let p = t.kind.de_leva().params(sex);
            let (a, b) = (t.proximal.position(rest), t.distal.position(rest));
            let length_m = (b - a).norm();
            let mass_kg = total_mass_kg * p.mass_fraction / fraction_sum;
            let inertia_kgm2 = match (b - a).try_normalize(1e-12) {
                None => Matrix3::zeros(),
                Some(long) => {
                    let reference = if forward.dot(&long).abs() > 0.9 {
                        up
                    } else {
                        forward
                    };
                    let ap = (reference - long * reference.dot(&long))
                        .try_normalize(1e-12)
                        .unwrap_or_else(|| long.cross(&Vector3::x()).normalize());
                    let ml = long.cross(&ap);
                    let l2 = length_m * length_m;
                    (ap * ap.transpose() * p.r_sagittal.powi(2)
                        + ml * ml.transpose() * p.r_transverse.powi(2)
                        + long * long.transpose() * p.r_longitudinal.powi(2))
                        * (mass_kg * l2)
                }
            };
            let name = match t.side {
                None => t.kind.name().to_string(),
                Some(BodySide::Left) => format!("left {}", t.kind.name()),
                Some(BodySide::Right) => format!("right {}", t.kind.name()),
            };
            BodySegment {
                name,
                kind: Some(t.kind),
                side: t.side,
                proximal: t.proximal,
                distal: t.distal,
                frame_joint: t.frame_joint,
                mass_kg,
                com_fraction: if t.origin_is_distal {
                    1.0 - p.com_from_origin
                } else {
                    p.com_from_origin
                },
                length_m,
                inertia_kgm2,
            }
        })
        .collect()
}

/// Every bone of non-zero length as a uniform slender rod (`m L² / 12` about its
/// transverse axes), mass proportional to length; a single point mass at joint 0 when
/// there is no such bone.
fn rod_segments(skeleton: &Skeleton, total_mass_kg: f64) -> Vec<BodySegment> {
    let joints = skeleton.joints();
    let bones: Vec<(usize, usize, f64)> = joints
        .iter()
        .enumerate()
        .filter_map(|(j, joint)| {
            let len = joint.offset_in_parent_m.norm();
            let p = joint.parent?;
            (len.is_finite() && len > 0.0).then_some((p, j, len))
        })
        .collect();
    let total_len: f64 = bones.iter().map(|b| b.2).sum();
    if bones.is_empty() || !(total_len.is_finite() && total_len > 0.0) {
        return vec![BodySegment {
            name: joints.first().map_or_else(String::new, |j| j.name.clone()),
            kind: None,
            side: None,
            proximal: SegmentEnd::Joint(0),
            distal: SegmentEnd::Joint(0),
            frame_joint: 0,
            mass_kg: total_mass_kg,
            com_fraction: 0.5,
            length_m: 0.0,
            inertia_kgm2: Matrix3::zeros(),
        }];
    }
    bones
        .into_iter()
        .map(|(p, j, len)| {
            let mass_kg = total_mass_kg * len / total_len;
            let long = joints[j].offset_in_parent_m / len;
            BodySegment {
                name: format!("{}-{}", joints[p].name, joints[j].name),
                kind: None,
                side: None,
                proximal: SegmentEnd::Joint(p),
                distal: SegmentEnd::Joint(j),
                frame_joint: p,
                mass_kg,
                com_fraction: 0.5,
                length_m: len,
                inertia_kgm2: (Matrix3::identity() - long * long.transpose())
                    * (mass_kg * len * len / 12.0),
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------------------
// Per-frame features.

/// Parameters of [`physics_features`].
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicsParams {
    /// Gravity, m/s², acting along −y.
    pub gravity_mps2: f64,
    /// Height of the flat ground, metres (the ZMP lies on it).
    pub ground_height_m: f64,
    /// Half-width `k` of a centred moving average (`2k + 1` frames, shrinking symmetrically
    /// at the ends) applied to the COM trajectory before it is differentiated for the ZMP;
    /// 0 (the default) = off. The reported COM and angular momentum are not smoothed.
    pub com_smoothing_radius_frames: usize,
    /// The ZMP is `NaN` where `ÿ_c + g ≤ min_support_mps2`. 0 (the default) leaves it
    /// undefined only in flight or free fall; in flight, noise makes `ÿ_c + g` hover around
    /// 0, and a few m/s² mask those frames instead of returning wild values.
    pub min_support_mps2: f64,
}

impl Default for PhysicsParams {
    fn default() -> Self {
        Self {
            gravity_mps2: 9.81,
            ground_height_m: 0.0,
            com_smoothing_radius_frames: 0,
            min_support_mps2: 0.0,
        }
    }
}

impl PhysicsParams {
    /// Checks that gravity is finite and positive, the ground height finite and the
    /// support threshold finite and ≥ 0.
    pub fn check(&self) -> Result<ValidPhysicsParams> {
        if !(self.gravity_mps2.is_finite() && self.gravity_mps2 > 0.0) {
            return Err(Error::Physics(format!(
                "gravity_mps2 must be a finite value > 0, got {}",
                self.gravity_mps2
            )));
        }
        if !(self.min_support_mps2.is_finite() && self.min_support_mps2 >= 0.0) {
            return Err(Error::Physics(format!(
                "min_support_mps2 must be a finite value >= 0, got {}",
                self.min_support_mps2
            )));
        }
        if !self.ground_height_m.is_finite() {
            return Err(Error::Physics(format!(
                "ground_height_m must be finite, got {}",
                self.ground_height_m
            )));
        }
        Ok(ValidPhysicsParams(self.clone()))
    }
}

fewimu_signal::valid_params!(
    #[derive(Debug, Clone, PartialEq)]
    ValidPhysicsParams(PhysicsParams)
);

/// Physics-based features of every frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicsFeatures {
    /// `frames × 3` whole-body centre of mass, metres.
    pub com_m: Vec<f32>,
    /// `frames × 2` zero-moment point `x, z` on the ground plane, metres; `NaN` where it is
    /// undefined (vertical COM acceleration ≤ −g).
    pub zmp_m: Vec<f32>,
    /// `frames × 3` angular momentum about the centre of mass, kg·m²/s.
    pub angular_momentum_kgm2ps: Vec<f32>,
}

impl PhysicsFeatures {
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.com_m.len() / 3
    }
}

/// Computes the COM, ZMP and angular momentum about the COM of every frame of `motion`
/// with the segments of `model` (see the module docs for the model and the stencils).
///
/// Errors: a motion without frames, parameters that fail [`PhysicsParams::check`], a model
/// built for a skeleton of another size, a model without positive finite mass.
///
/// ```
/// use fewimu_kinematics::{demo, physics_features, BodyModel, PhysicsParams, Sex};
///
/// let walk = demo::walk_motion(240, 120.0)?;
/// let model = BodyModel::for_skeleton(&walk.skeleton, Sex::Female, 62.0);
/// let out = physics_features(&walk, &model, &PhysicsParams::default())?;
/// assert_eq!(out.com_m.len(), 240 * 3); // x, y, z per frame
/// assert_eq!(out.zmp_m.len(), 240 * 2); // x, z on the ground
/// # Ok::<(), fewimu_kinematics::Error>(())
/// ```
pub fn physics_features(
    motion: &Motion,
    model: &BodyModel,
    params: &PhysicsParams,
) -> Result<PhysicsFeatures> {
    let params = &params.check()?;
    let n = motion.skeleton.len();
    let frames = motion.frames();
    if frames == 0 {
        return Err(Error::Physics(
            "the motion has no frames (at least 1 is needed)".into(),
        ));
    }
    if model.joint_count() != n
        || model
            .segments()
            .iter()
            .any(|s| s.proximal.max_joint() >= n || s.distal.max_joint() >= n || s.frame_joint >= n)
    {
        return Err(Error::Physics(format!(
            "the body model was built for a skeleton of {} joints, the motion has {n}",
            model.joint_count()
        )));
    }
    let segments = model.segments();
    let total_kg: f64 = segments.iter().map(|s| s.mass_kg).sum();
    if !(total_kg.is_finite() && total_kg > 0.0)
        || segments
            .iter()
            .any(|s| !s.mass_kg.is_finite() || s.mass_kg < 0.0)
    {
        return Err(Error::Physics(format!(
            "the body model needs a finite positive mass, got {} kg",
            model.total_mass_kg()
        )));
    }

    // Forward kinematics in f64; per segment (segment-major): COM and orientation.
    let ns = segments.len();
    let mut seg_pos = vec![Vector3::zeros(); ns * frames];
    let mut seg_rot = vec![UnitQuaternion::identity(); ns * frames];
    let mut com = Vec::with_capacity(frames);
    let mut pos = vec![Vector3::zeros(); n];
    let mut rot = vec![UnitQuaternion::identity(); n];
    let joints = motion.skeleton.joints();
    for f in 0..frames {
        let t = &motion.translations_m[f * n * 3..(f + 1) * n * 3];
        let r = &motion.rotations[f * n * 4..(f + 1) * n * 4];
        for (j, joint) in joints.iter().enumerate() {
            let tj = Vector3::new(
                f64::from(t[3 * j]),
                f64::from(t[3 * j + 1]),
                f64::from(t[3 * j + 2]),
            );
            let rj = UnitQuaternion::from_quaternion(Quaternion::new(
                f64::from(r[4 * j + 3]),
                f64::from(r[4 * j]),
                f64::from(r[4 * j + 1]),
                f64::from(r[4 * j + 2]),
            ));
            (pos[j], rot[j]) = match joint.parent {
                None => (tj, rj),
                Some(p) => (pos[p] + rot[p] * tj, rot[p] * rj),
            };
        }
        let mut c = Vector3::zeros();
        for (i, s) in segments.iter().enumerate() {
            let p = s.com_position(&pos);
            c += p * s.mass_kg;
            seg_pos[i * frames + f] = p;
            seg_rot[i * frames + f] = rot[s.frame_joint];
        }
        com.push(c / total_kg);
    }

    let dt = 1.0 / motion.rate_hz;
    let g = params.gravity_mps2;
    let smoothed;
    let com_for_zmp: &[Vector3<f64>] = if params.com_smoothing_radius_frames > 0 {
        smoothed = moving_average(&com, params.com_smoothing_radius_frames);
        &smoothed
    } else {
        &com
    };
    let mut out = PhysicsFeatures {
        com_m: Vec::with_capacity(frames * 3),
        zmp_m: Vec::with_capacity(frames * 2),
        angular_momentum_kgm2ps: Vec::with_capacity(frames * 3),
    };
    let mut seg_vel = vec![Vector3::zeros(); ns];
    for f in 0..frames {
        let c = com[f];
        out.com_m.extend([c.x as f32, c.y as f32, c.z as f32]);

        let cz = com_for_zmp[f];
        let a = acceleration(com_for_zmp, f, dt);
        let denom = a.y + g;
        if denom > params.min_support_mps2 && denom.is_finite() {
            let h = cz.y - params.ground_height_m;
            out.zmp_m.extend([
                (cz.x - h * a.x / denom) as f32,
                (cz.z - h * a.z / denom) as f32,
            ]);
        } else {
            out.zmp_m.extend([f32::NAN, f32::NAN]);
        }

        let mut v_c = Vector3::zeros();
        for (i, s) in segments.iter().enumerate() {
            seg_vel[i] = velocity(&seg_pos[i * frames..(i + 1) * frames], f, dt);
            v_c += seg_vel[i] * s.mass_kg;
        }
        v_c /= total_kg;
        let mut l = Vector3::zeros();
        for (i, s) in segments.iter().enumerate() {
            let r = seg_pos[i * frames + f] - c;
            l += r.cross(&(seg_vel[i] - v_c)) * s.mass_kg;
            if s.inertia_kgm2 != Matrix3::zeros() {
                let q = &seg_rot[i * frames..(i + 1) * frames];
                let w = angular_velocity(q, f, dt);
                let rm = q[f].to_rotation_matrix();
                let rm = rm.matrix();
                l += rm * (s.inertia_kgm2 * (rm.transpose() * w));
            }
        }
        out.angular_momentum_kgm2ps
            .extend([l.x as f32, l.y as f32, l.z as f32]);
    }
    Ok(out)
}

/// First derivative at frame `f` (see the module docs for the stencils).
fn velocity(p: &[Vector3<f64>], f: usize, dt: f64) -> Vector3<f64> {
    let n = p.len();
    match n {
        0 | 1 => Vector3::zeros(),
        2 => (p[1] - p[0]) / dt,
        _ if f == 0 => (-3.0 * p[0] + 4.0 * p[1] - p[2]) / (2.0 * dt),
        _ if f + 1 == n => (3.0 * p[n - 1] - 4.0 * p[n - 2] + p[n - 3]) / (2.0 * dt),
        _ => (p[f + 1] - p[f - 1]) / (2.0 * dt),
    }
}

/// Second derivative at frame `f` (see the module docs for the stencils).
fn acceleration(p: &[Vector3<f64>], f: usize, dt: f64) -> Vector3<f64> {
    let n = p.len();
    let inv = 1.0 / (dt * dt);
    if n < 3 {
        return Vector3::zeros();
    }
    // The ends take the 3-point value of their neighbour: exact for quadratics like the
    // second-order one-sided stencil, with a third of its noise gain (√6 against √46).
    let c = f.clamp(1, n - 2);
    (p[c + 1] - 2.0 * p[c] + p[c - 1]) * inv
}

/// World-frame angular velocity at frame `f`: central difference inside, forward /
/// backward at the ends.
fn angular_velocity(q: &[UnitQuaternion<f64>], f: usize, dt: f64) -> Vector3<f64> {
    let n = q.len();
    if n < 2 {
        return Vector3::zeros();
    }
    let (a, b) = crate::virtual_imu::difference_frames(n, f);
    rotation_vector(&(q[b] * q[a].inverse())) / ((b - a) as f64 * dt)
}

/// The rotation vector (axis · angle, angle in [0, π]) of a unit quaternion.
fn rotation_vector(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let c = q.quaternion();
    let (w, v) = if c.w < 0.0 {
        (-c.w, -c.imag())
    } else {
        (c.w, c.imag())
    };
    let s = v.norm();
    if s < 1e-12 {
        // Small angle: 2·asin(s)/s → 2.
        return v * 2.0;
    }
    v * (2.0 * s.atan2(w) / s)
}

/// Centred moving average of half-width `k`, shrinking symmetrically at the ends.
fn moving_average(x: &[Vector3<f64>], k: usize) -> Vec<Vector3<f64>> {
    let n = x.len();
    (0..n)
        .map(|f| {
            let r = k.min(f).min(n - 1 - f);
            let sum: Vector3<f64> = x[f - r..=f + r].iter().sum();
            sum / (2 * r + 1) as f64
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{demo, Joint};

    #[test]
    fn the_table_adds_up_to_the_whole_body() {
        for sex in [Sex::Female, Sex::Male] {
            let paired = [1.0, 1.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0];
            let sum: f64 = DE_LEVA_1996
                .iter()
                .zip(paired)
                .map(|(r, k)| r.params(sex).mass_fraction * k)
                .sum();
            assert!((sum - 1.0).abs() < 2e-4, "{sex:?}: {sum}");
            for r in &DE_LEVA_1996 {
                assert_eq!(r.segment.de_leva(), r);
                let p = r.params(sex);
                for v in [
                    p.com_from_origin,
                    p.r_sagittal,
                    p.r_transverse,
                    p.r_longitudinal,
                ] {
                    assert!((0.05..0.95).contains(&v), "{:?}", r.segment);
                }
            }
        }
    }

    #[test]
    fn names_are_read_with_their_side() {
        let has = |name: &str, side: Option<BodySide>, base: &str| {
            name_readings(name)
                .iter()
                .any(|(s, b)| *s == side && b == base)
        };
        assert!(has("mixamorig:LeftUpLeg", Some(BodySide::Left), "upleg"));
        assert!(has("lfemur", Some(BodySide::Left), "femur"));
        assert!(has("RightHip", Some(BodySide::Right), "hip"));
        assert!(has("r_knee", Some(BodySide::Right), "knee"));
        assert!(has("Hip.L", Some(BodySide::Left), "hip"));
        assert!(has("thigh_r", Some(BodySide::Right), "thigh"));
        assert!(has("HandLeft", Some(BodySide::Left), "hand"));
        assert!(has("lowerneck", None, "lowerneck"));
        assert!(!has("LHipJoint", Some(BodySide::Left), "hip"));
    }

    #[test]
    fn rotation_vectors_take_the_short_way() {
        let q = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.3);
        let neg = UnitQuaternion::new_unchecked(-q.into_inner());
        assert!((rotation_vector(&q) - Vector3::new(0.0, 0.3, 0.0)).norm() < 1e-12);
        assert!((rotation_vector(&neg) - Vector3::new(0.0, 0.3, 0.0)).norm() < 1e-12);
        assert!(rotation_vector(&UnitQuaternion::identity()).norm() < 1e-15);
    }

    #[test]
    fn stencils_are_exact_for_quadratics() {
        let p: Vec<Vector3<f64>> = (0..6)
            .map(|i| {
                let t = i as f64 * 0.1;
                Vector3::new(1.0 + 2.0 * t + 1.5 * t * t, -t * t, 3.0 * t)
            })
            .collect();
        for f in 0..6 {
            let t = f as f64 * 0.1;
            let v = velocity(&p, f, 0.1);
            let a = acceleration(&p, f, 0.1);
            assert!(
                (v - Vector3::new(2.0 + 3.0 * t, -2.0 * t, 3.0)).norm() < 1e-9,
                "{f}"
            );
            assert!((a - Vector3::new(3.0, -2.0, 0.0)).norm() < 1e-9, "{f}");
        }
        let p: Vec<Vector3<f64>> = (0..12)
            .map(|i| Vector3::new(0.5 * (i as f64 * 0.1).powi(2), 0.0, 0.0))
            .collect();
        let smooth = moving_average(&p, 2);
        assert_eq!(smooth[0], p[0]);
        // Away from the ends the window is whole: a quadratic keeps its acceleration.
        for f in 3..9 {
            assert!((acceleration(&smooth, f, 0.1).x - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn the_demo_maps_by_joint_names() {
        let m = BodyModel::for_skeleton(&demo::skeleton(), Sex::Male, 75.0);
        assert_eq!(m.mapping(), BodyMapping::JointNames);
        assert_eq!(m.segments().len(), 2 + 2 * 6);
        let total: f64 = m.segments().iter().map(|s| s.mass_kg).sum();
        assert!((total - 75.0).abs() < 1e-9);
    }

    #[test]
    fn a_single_joint_is_a_point_mass() {
        let s = Skeleton::new(vec![Joint::new("only", None, Vector3::zeros())]).unwrap();
        let m = BodyModel::for_skeleton(&s, Sex::Female, 60.0);
        assert!(m.is_fallback());
        assert_eq!(m.segments().len(), 1);
        assert_eq!(m.segments()[0].mass_kg, 60.0);
    }
}
