//! A parametric motion generator: walk, jog, turn (walking along a circular arc) and
//! jumping jack on a CMU-layout skeleton scaled to a body height, so the app can open
//! with a database of procedural motions.
//!
//! # Skeleton
//!
//! [`skeleton`] has the bones and the hierarchy of the CMU mocap ASF files (`root`,
//! `lhipjoint`, `lfemur`, `ltibia`, `lfoot`, `ltoes`, …, `rthumb`) in exactly the joint
//! model the ASF reader of `fewimu-formats` produces: a joint per bone at the bone's start,
//! named like the bone, with offset = parent bone length × parent direction; an end site
//! `<bone>_end` after each leaf bone; joints depth first in the CMU `:hierarchy` order;
//! every bone `axis 0 0 0`, so a joint's local rotation is its dof rotation itself. Each
//! joint's [`Joint::channels`] holds its Acclaim dof list ([`acclaim_dofs`]), and every
//! generated local rotation is exactly representable in it (the knee and elbow rotate
//! about `x` only, the ankle about `x` then `z`, …), so the clip can be written as ASF/AMC
//! without loss.
//!
//! World and zero pose: metres, y up, the subject faces +z and walks towards +z; its left
//! is +x (as in the CMU files). The zero pose stands upright with the arms hanging, the
//! feet flat on the ground (y = 0) and the root at its standing height.
//!
//! Segment lengths are fractions of the body height `H` after Drillis & Contini (1966) as
//! tabulated by D. A. Winter, *Biomechanics and Motor Control of Human Movement* (4th ed.,
//! 2009), Fig. 4.1: hip (greater trochanter) height 0.530 H, knee 0.285 H, ankle 0.039 H
//! (thigh 0.245 H, shank 0.246 H), shoulder 0.818 H, upper arm 0.186 H, forearm 0.146 H,
//! hand 0.108 H, foot length 0.152 H. Not from that figure (stated assumptions): hip joint
//! centres 0.1 H apart and 0.04 H below the root, C7 at 0.838 H, the skull base at 0.92 H,
//! shoulder joint centres 0.2 H apart, the ankle 20 % and the ball of the foot 73 % of the
//! foot length from the heel.
//!
//! # Locomotion
//!
//! * **Cadence.** Walking (and turning) step length follows the speed–step-length power
//!   law of Grieve (1968), `step ∝ v^0.42` (the preferred relation that A. D. Kuo, J.
//!   Biomech. Eng. 123:264–269, 2001, models), in Froude-scaled form with the leg length
//!   `L = 0.530 H`: `step / L = 1.09 · (v / √(g L))^0.42`, which gives a step of 0.72 m
//!   and 109 steps/min at 1.3 m/s for a 1.75 m adult. Jogging uses the linear stride
//!   frequency `f √(L/g) = 0.369 + 0.065 · v / √(g L)` (1.40 strides/s = 168 steps/min
//!   at 2.8 m/s for 1.75 m), an engineering fit in the range of recreational runners, not
//!   a published regression. Stride length = speed / stride frequency
//!   ([`GaitParams::stride_length_m`], [`GaitParams::cadence_steps_per_min`]).
//! * **Stance.** Each foot is planted at a footprint and rolls over it without sliding: a
//!   heel rocker (the heel point fixed while the foot pitches down to flat), foot flat,
//!   then a forefoot rocker (the `ltoes` joint — the ball — fixed, the toes flat on the
//!   ground, the heel rising). The stance fraction of the stride is 0.64 − 0.03 v for walks
//!   (0.60 at 1.3 m/s, so double support) and 0.36 − 0.04 (v − 2.8) for jogs (a flight
//!   phase). The contact flags of a [`GaitClip`] are these phases, not re-estimated.
//! * **Pelvis.** Forward speed fluctuating at step frequency, lateral sway towards the
//!   stance foot, pelvic rotation, obliquity and tilt; the heading follows the path (for a
//!   turn the tangent of the arc, with the body leaning into the turn by
//!   `atan(v²/(g R))` and the pelvis shifted inside the feet accordingly). The walking
//!   pelvis height is the smooth (8-harmonic Fourier) curve that gives the stance knee(s)
//!   a normal flexion pattern — in double support handing over from the trailing to the
//!   leading leg — lowered where a planted leg would be out of reach. The jogging and
//!   jumping pelvis follows a ballistic flight and a sinusoidal stance compression (a
//!   spring–mass bounce) at the level that gives every stance knee at least its target.
//! * **Footprints** lie a distance ahead of the pelvis at heel strike that a
//!   golden-section search chooses to minimise the stance knees' deviation from their
//!   targets plus the pelvis's mean-square vertical acceleration (each side separately in
//!   a turn, whose outer steps are longer).
//! * **Legs** are solved by closed-form inverse kinematics from the pelvis to the ankle
//!   target, with the knee plane chosen so that the foot orientation is reachable with the
//!   ankle's two dof. Every planted leg keeps at least 3° of knee flexion, so the stance
//!   foot cannot skate, and the knee, hip and ankle angle curves come out of the foot and
//!   pelvis trajectories. During the heel rocker the heel, not the ankle, is the fixed
//!   point (a rolling foot cannot keep both still); afterwards the ankle and the ball.
//! * **Swing.** Relative to the hip, the leg angle and the lateral offset are cubic
//!   Hermites that match the stance ends in value and rate (so the foot kicks back after
//!   toe off and retracts before heel strike), the leg length follows the knee target;
//!   the foot pitches from heel-up at toe off through level at mid-swing to the strike
//!   pitch, and the path is lifted (by a sin² bump) where a sole point would come closer
//!   than 1.2 cm to the ground.
//! * **Knee flexion** targets are piecewise-linear curves read off the normative walking
//!   data of D. A. Winter, *The Biomechanics and Motor Control of Human Gait* (1991) — 5° at
//!   heel strike, a loading-response peak (10 + 7 v degrees) at 12–15 % of the cycle, near
//!   extension at mid-stance, about 37° at toe off and a swing peak of about 60° at 72 % —
//!   and, for jogging, the usual running pattern (about 40° at mid-stance and 80–100° in
//!   swing), each smoothed to eight Fourier harmonics of the stride. They set the walking
//!   pelvis height (stance) and the swing leg length.
//! * **Arms** swing opposite the legs (shoulder and elbow flexion growing with speed); the
//!   trunk counter-rotates against the pelvis; the head is kept level, facing the direction
//!   of travel.
//!
//! Every gait is in steady state from the first frame (no gait initiation, no stopping),
//! starting with the left heel strike at t = 0; turns have a radius of at least
//! [`MIN_TURN_RADIUS_M`] (tighter ones would need the outer knee fully straight).
//!
//! # Jumping jack
//!
//! One cycle per second: feet together, a jump landing with the feet 0.34 H apart and the
//! arms abducted over the head (170°), a jump back. Landings and take-offs are on the
//! forefoot (the ball fixed), the pelvis follows a ballistic flight between contacts.
//!
//! # Mirroring
//!
//! `mirrored: true` returns [`mirror`](crate::mirror) of the unmirrored clip (reflected in
//! x, left and right swapped: a turn to the left becomes one to the right, the gait starts
//! with the right foot), with the contact flags swapped.

use crate::{edit, Axis, Channel, Error, Joint, Motion, Result, Skeleton};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use std::f64::consts::{PI, TAU};
use std::ops::RangeInclusive;

/// Gravitational acceleration used for the turn lean and the ballistic flights, m/s².
const G_MPS2: f64 = 9.81;
/// Least knee flexion of a planted leg: the planner keeps every stance leg this far from
/// full extension, so the inverse kinematics always reaches the footprint.
const REACH_MARGIN_RAD: f64 = 3.0 * PI / 180.0;
/// Weight of the pelvis's mean-square vertical acceleration ((m/s²)²) against the summed
/// squared knee error (rad²) when the walking footprints are planned.
const PELVIS_SMOOTHING: f64 = 1.0;

/// Which motion to generate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GaitKind {
    /// Walking straight ahead (+z).
    Walk,
    /// Jogging straight ahead, with a flight phase.
    Jog,
    /// Walking along a circular arc (left for a positive turn rate).
    Turn,
    /// Jumping jacks on the spot.
    JumpingJack,
}

impl GaitKind {
    /// A short lower-case name (`walk`, `jog`, `turn`, `jumping_jack`).
    pub fn name(self) -> &'static str {
        match self {
            GaitKind::Walk => "walk",
            GaitKind::Jog => "jog",
            GaitKind::Turn => "turn",
            GaitKind::JumpingJack => "jumping_jack",
        }
    }
}

/// Body heights [`generate`] accepts, metres (adults; children walk differently).
pub const HEIGHT_RANGE_M: RangeInclusive<f64> = 1.0..=2.3;
/// Walking (and turning) speeds accepted, m/s (up to the walk–run transition).
pub const WALK_SPEED_RANGE_MPS: RangeInclusive<f64> = 0.5..=2.0;
/// Jogging speeds accepted, m/s.
pub const JOG_SPEED_RANGE_MPS: RangeInclusive<f64> = 1.8..=4.0;
/// Largest turn rate accepted, degrees per second (either sign).
pub const MAX_TURN_RATE_DEG_PER_S: f64 = 90.0;
/// Smallest turning radius accepted (speed / turn rate), metres.
pub const MIN_TURN_RADIUS_M: f64 = 1.5;
/// Longest clip, seconds.
pub const MAX_DURATION_S: f64 = 600.0;
/// Highest frame rate, Hz.
pub const MAX_RATE_HZ: f64 = 1000.0;
/// Jumping-jack cycles per second.
pub const JUMPING_JACK_HZ: f64 = 1.0;

/// Parameters of [`generate`]. Start from a constructor ([`GaitParams::walk`], …) and
/// change fields with struct-update syntax.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitParams {
    /// Which motion.
    pub kind: GaitKind,
    /// Body height, metres ([`HEIGHT_RANGE_M`]).
    pub height_m: f64,
    /// Speed of travel, m/s ([`WALK_SPEED_RANGE_MPS`] for walks and turns,
    /// [`JOG_SPEED_RANGE_MPS`] for jogs, 0 for jumping jacks).
    pub speed_mps: f64,
    /// Turn rate of a [`GaitKind::Turn`], degrees per second, positive = to the left
    /// (counter-clockwise seen from above); must be 0 for the other kinds.
    pub turn_rate_deg_per_s: f64,
    /// Clip length, seconds (frames at `0, 1/rate, …` up to `duration_s`).
    pub duration_s: f64,
    /// Frame rate, Hz.
    pub rate_hz: f64,
    /// Mirror left and right (see the module docs).
    pub mirrored: bool,
}

impl GaitParams {
    /// A 1.75 m adult walking at 1.3 m/s for 10 s at 120 Hz.
    pub fn walk() -> Self {
        Self {
            kind: GaitKind::Walk,
            height_m: 1.75,
            speed_mps: 1.3,
            turn_rate_deg_per_s: 0.0,
            duration_s: 10.0,
            rate_hz: 120.0,
            mirrored: false,
        }
    }

    /// Jogging at 2.8 m/s.
    pub fn jog() -> Self {
        Self {
            kind: GaitKind::Jog,
            speed_mps: 2.8,
            ..Self::walk()
        }
    }

    /// Walking at 1.3 m/s while turning left at 30°/s (a 2.5 m radius), 12 s: one full
    /// circle.
    pub fn turn() -> Self {
        Self {
            kind: GaitKind::Turn,
            turn_rate_deg_per_s: 30.0,
            duration_s: 12.0,
            ..Self::walk()
        }
    }

    /// Jumping jacks on the spot ([`JUMPING_JACK_HZ`]).
    pub fn jumping_jack() -> Self {
        Self {
            kind: GaitKind::JumpingJack,
            speed_mps: 0.0,
            ..Self::walk()
        }
    }

    /// The default parameters of `kind`.
    pub fn of_kind(kind: GaitKind) -> Self {
        match kind {
            GaitKind::Walk => Self::walk(),
            GaitKind::Jog => Self::jog(),
            GaitKind::Turn => Self::turn(),
            GaitKind::JumpingJack => Self::jumping_jack(),
        }
    }

    /// Checks every parameter against its stated range.
    pub fn check(&self) -> Result<ValidGaitParams> {
        let p = self;
        if !(p.rate_hz.is_finite() && p.rate_hz > 0.0) {
            return Err(Error::BadRate(p.rate_hz));
        }
        if p.rate_hz > MAX_RATE_HZ {
            return Err(out_of_range(
                "rate_hz",
                p.rate_hz,
                "a frame rate in (0, 1000] Hz",
            ));
        }
        if !in_range(p.height_m, &HEIGHT_RANGE_M) {
            return Err(out_of_range(
                "height_m",
                p.height_m,
                "a body height in 1.0..=2.3 m",
            ));
        }
        if !(p.duration_s.is_finite() && p.duration_s > 0.0 && p.duration_s <= MAX_DURATION_S) {
            return Err(out_of_range(
                "duration_s",
                p.duration_s,
                "a duration in (0, 600] s",
            ));
        }
        let (speed_ok, speed_expected) = match p.kind {
            GaitKind::Walk | GaitKind::Turn => (
                in_range(p.speed_mps, &WALK_SPEED_RANGE_MPS),
                "a walking speed in 0.5..=2.0 m/s",
            ),
            GaitKind::Jog => (
                in_range(p.speed_mps, &JOG_SPEED_RANGE_MPS),
                "a jogging speed in 1.8..=4.0 m/s",
            ),
            GaitKind::JumpingJack => (p.speed_mps == 0.0, "0 (jumping jacks are done on the spot)"),
        };
        if !speed_ok {
            return Err(out_of_range("speed_mps", p.speed_mps, speed_expected));
        }
        let w = p.turn_rate_deg_per_s;
        if p.kind == GaitKind::Turn {
            if !(w.is_finite() && w.abs() <= MAX_TURN_RATE_DEG_PER_S) {
                return Err(out_of_range(
                    "turn_rate_deg_per_s",
                    w,
                    "a turn rate in -90..=90 °/s",
                ));
            }
            if w != 0.0 && p.speed_mps / w.to_radians().abs() < MIN_TURN_RADIUS_M {
                return Err(out_of_range(
                    "turn_rate_deg_per_s",
                    w,
                    "a turn rate whose radius speed / rate is at least 1.5 m",
                ));
            }
        } else if w != 0.0 {
            return Err(out_of_range(
                "turn_rate_deg_per_s",
                w,
                "0 (only a Turn turns)",
            ));
        }
        Ok(ValidGaitParams(*self))
    }

    /// Stride frequency (one left and one right step), Hz, from the relations of the
    /// module docs; for jumping jacks the jumping cycles per second.
    pub fn stride_hz(&self) -> Result<f64> {
        self.check()?;
        let leg_m = LEG_LENGTH_PER_HEIGHT * self.height_m;
        let froude_speed = self.speed_mps / (G_MPS2 * leg_m).sqrt();
        Ok(match self.kind {
            GaitKind::Walk | GaitKind::Turn => {
                let step_m = leg_m * WALK_STEP_COEFF * froude_speed.powf(WALK_STEP_EXPONENT);
                self.speed_mps / (2.0 * step_m)
            }
            GaitKind::Jog => {
                (JOG_FREQ_INTERCEPT + JOG_FREQ_SLOPE * froude_speed) * (G_MPS2 / leg_m).sqrt()
            }
            GaitKind::JumpingJack => JUMPING_JACK_HZ,
        })
    }

    /// Cadence, steps per minute (two steps per stride; for jumping jacks, jumps per
    /// minute).
    pub fn cadence_steps_per_min(&self) -> Result<f64> {
        Ok(120.0 * self.stride_hz()?)
    }

    /// Stride length = speed / stride frequency, metres (0 for jumping jacks).
    pub fn stride_length_m(&self) -> Result<f64> {
        Ok(self.speed_mps / self.stride_hz()?)
    }
}

fewimu_signal::valid_params!(
    #[derive(Debug, Clone, Copy, PartialEq)]
    ValidGaitParams(GaitParams)
);

/// Leg (hip joint) height as a fraction of body height (Winter 2009, Fig. 4.1).
const LEG_LENGTH_PER_HEIGHT: f64 = 0.530;
/// `step / L = WALK_STEP_COEFF · (v / √(g L))^WALK_STEP_EXPONENT` (module docs).
const WALK_STEP_COEFF: f64 = 1.09;
const WALK_STEP_EXPONENT: f64 = 0.42;
/// `f √(L/g) = JOG_FREQ_INTERCEPT + JOG_FREQ_SLOPE · v / √(g L)` (module docs).
const JOG_FREQ_INTERCEPT: f64 = 0.369;
const JOG_FREQ_SLOPE: f64 = 0.065;

fn in_range(v: f64, r: &RangeInclusive<f64>) -> bool {
    v.is_finite() && r.contains(&v)
}

fn out_of_range(name: &'static str, value: f64, expected: &'static str) -> Error {
    Error::OutOfRange {
        name,
        value,
        expected,
    }
}

/// A generated clip.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitClip {
    /// The motion (local transforms on the [`skeleton`]).
    pub motion: Motion,
    /// Per frame: is the `[left, right]` foot on the ground (the generator's phases).
    pub contacts: Vec<[bool; 2]>,
    /// Which motion.
    pub kind: GaitKind,
    /// The parameters it was made with.
    pub params: GaitParams,
    /// The foot's sole points — heel, ball, toe tip — each as `(joint, offset in the
    /// joint's frame, metres)`, for `[left, right]`: with the foot flat they touch the
    /// ground. For tests and contact analyses.
    pub sole_points: [[(usize, Vector3<f64>); 3]; 2],
}

// ---------------------------------------------------------------------------------------
// Skeleton
// ---------------------------------------------------------------------------------------

/// The joints of [`skeleton`], depth first in the CMU `:hierarchy` order.
pub const JOINT_NAMES: [&str; 38] = [
    "root",
    "lhipjoint",
    "lfemur",
    "ltibia",
    "lfoot",
    "ltoes",
    "ltoes_end",
    "rhipjoint",
    "rfemur",
    "rtibia",
    "rfoot",
    "rtoes",
    "rtoes_end",
    "lowerback",
    "upperback",
    "thorax",
    "lowerneck",
    "upperneck",
    "head",
    "head_end",
    "lclavicle",
    "lhumerus",
    "lradius",
    "lwrist",
    "lhand",
    "lfingers",
    "lfingers_end",
    "lthumb",
    "lthumb_end",
    "rclavicle",
    "rhumerus",
    "rradius",
    "rwrist",
    "rhand",
    "rfingers",
    "rfingers_end",
    "rthumb",
    "rthumb_end",
];

const ROOT: usize = 0;
/// `[hipjoint, femur, tibia, foot, toes, toes_end]` of the left and right leg.
const LEG: [[usize; 6]; 2] = [[1, 2, 3, 4, 5, 6], [7, 8, 9, 10, 11, 12]];
const LOWERBACK: usize = 13;
const UPPERBACK: usize = 14;
const THORAX: usize = 15;
const LOWERNECK: usize = 16;
const UPPERNECK: usize = 17;
const HEAD: usize = 18;
/// `[clavicle, humerus, radius]` of the left and right arm.
const ARM: [[usize; 3]; 2] = [[20, 21, 22], [29, 30, 31]];

const TX: Channel = Channel::Translation(Axis::X);
const TY: Channel = Channel::Translation(Axis::Y);
const TZ: Channel = Channel::Translation(Axis::Z);
const RX: Channel = Channel::Rotation(Axis::X);
const RY: Channel = Channel::Rotation(Axis::Y);
const RZ: Channel = Channel::Rotation(Axis::Z);

/// The 30 CMU bones in ASF `:bonedata` order with their parent (`root` or a bone) and dof.
const BONES: [(&str, &str, &[Channel]); 30] = [
    ("lhipjoint", "root", &[]),
    ("lfemur", "lhipjoint", &[RX, RY, RZ]),
    ("ltibia", "lfemur", &[RX]),
    ("lfoot", "ltibia", &[RX, RZ]),
    ("ltoes", "lfoot", &[RX]),
    ("rhipjoint", "root", &[]),
    ("rfemur", "rhipjoint", &[RX, RY, RZ]),
    ("rtibia", "rfemur", &[RX]),
    ("rfoot", "rtibia", &[RX, RZ]),
    ("rtoes", "rfoot", &[RX]),
    ("lowerback", "root", &[RX, RY, RZ]),
    ("upperback", "lowerback", &[RX, RY, RZ]),
    ("thorax", "upperback", &[RX, RY, RZ]),
    ("lowerneck", "thorax", &[RX, RY, RZ]),
    ("upperneck", "lowerneck", &[RX, RY, RZ]),
    ("head", "upperneck", &[RX, RY, RZ]),
    ("lclavicle", "thorax", &[RY, RZ]),
    ("lhumerus", "lclavicle", &[RX, RY, RZ]),
    ("lradius", "lhumerus", &[RX]),
    ("lwrist", "lradius", &[RY]),
    ("lhand", "lwrist", &[RX, RZ]),
    ("lfingers", "lhand", &[RX]),
    ("lthumb", "lwrist", &[RX, RZ]),
    ("rclavicle", "thorax", &[RY, RZ]),
    ("rhumerus", "rclavicle", &[RX, RY, RZ]),
    ("rradius", "rhumerus", &[RX]),
    ("rwrist", "rradius", &[RY]),
    ("rhand", "rwrist", &[RX, RZ]),
    ("rfingers", "rhand", &[RX]),
    ("rthumb", "rwrist", &[RX, RZ]),
];

/// The Acclaim dof of the root (`TX TY TZ RX RY RZ`) and of every bone, in ASF
/// `:bonedata` order (CMU's: `lhipjoint` none, `lfemur rx ry rz`, `ltibia rx`, `lfoot rx
/// rz`, `ltoes rx`, …, `lclavicle ry rz`, `lradius rx`, `lwrist ry`, …). The joints of
/// [`skeleton`] carry the same lists in [`Joint::channels`].
pub fn acclaim_dofs() -> Vec<(&'static str, Vec<Channel>)> {
    std::iter::once(("root", vec![TX, TY, TZ, RX, RY, RZ]))
        .chain(BONES.iter().map(|&(name, _, dof)| (name, dof.to_vec())))
        .collect()
}

/// Segment geometry from body height (module docs), metres. Vectors are bone vectors in
/// the zero pose (left side; the right side mirrors x).
#[derive(Debug, Clone, Copy)]
struct Body {
    height: f64,
    /// root → left hip joint.
    hip: Vector3<f64>,
    thigh: f64,
    shank: f64,
    /// Heights above the sole of the ankle joint, the ball (`ltoes` joint) and the toe tip.
    ankle_h: f64,
    ball_h: f64,
    toe_h: f64,
    /// Horizontal distances: heel behind the ankle, ball ahead of the ankle, toe tip ahead
    /// of the ball.
    heel_back: f64,
    ankle_to_ball: f64,
    ball_to_toe: f64,
    spine: f64,
    neck: f64,
    head: f64,
    /// thorax end (C7) → left shoulder joint.
    clavicle: Vector3<f64>,
    humerus: f64,
    radius: f64,
    wrist: f64,
    hand: f64,
    fingers: f64,
    thumb: f64,
}

impl Body {
    fn new(h: f64) -> Self {
        let foot = 0.152 * h;
        let forearm = 0.146 * h;
        let hand = 0.108 * h;
        Body {
            height: h,
            hip: Vector3::new(0.05 * h, -0.04 * h, 0.0),
            thigh: 0.245 * h,
            shank: 0.246 * h,
            ankle_h: 0.039 * h,
            ball_h: 0.012 * h,
            toe_h: 0.006 * h,
            heel_back: 0.20 * foot,
            ankle_to_ball: 0.53 * foot,
            ball_to_toe: 0.27 * foot,
            spine: (0.838 - 0.570) / 3.0 * h,
            neck: (0.92 - 0.838) / 2.0 * h,
            head: 0.08 * h,
            clavicle: Vector3::new(0.10 * h, -0.02 * h, 0.0),
            humerus: 0.186 * h,
            radius: forearm * 2.0 / 3.0,
            wrist: forearm / 3.0,
            hand: 0.45 * hand,
            fingers: 0.55 * hand,
            thumb: 0.40 * hand,
        }
    }

    /// Standing root height: hip joint height (0.530 H) + the root's height above it.
    fn root_height(&self) -> f64 {
        LEG_LENGTH_PER_HEIGHT * self.height - self.hip.y
    }

    fn hip(&self, side: usize) -> Vector3<f64> {
        let mut v = self.hip;
        v.x *= side_sign(side);
        v
    }

    /// ankle → ball joint, in the foot frame.
    fn foot_vec(&self) -> Vector3<f64> {
        Vector3::new(0.0, self.ball_h - self.ankle_h, self.ankle_to_ball)
    }

    /// ball joint → toe tip, in the toes frame.
    fn toes_vec(&self) -> Vector3<f64> {
        Vector3::new(0.0, self.toe_h - self.ball_h, self.ball_to_toe)
    }

    /// The heel's sole point in the foot frame.
    fn heel_local(&self) -> Vector3<f64> {
        Vector3::new(0.0, -self.ankle_h, -self.heel_back)
    }

    /// Bone vector of each of the 30 bones, in [`BONES`] order.
    fn bone_vectors(&self) -> [Vector3<f64>; 30] {
        let down = |l: f64| Vector3::new(0.0, -l, 0.0);
        let up = |l: f64| Vector3::new(0.0, l, 0.0);
        let mirror = |v: Vector3<f64>| Vector3::new(-v.x, v.y, v.z);
        let thumb = Vector3::new(0.0, -1.0, 1.0).normalize() * self.thumb;
        let leg = [
            self.hip,
            down(self.thigh),
            down(self.shank),
            self.foot_vec(),
            self.toes_vec(),
        ];
        let arm = [
            self.clavicle,
            down(self.humerus),
            down(self.radius),
            down(self.wrist),
            down(self.hand),
            down(self.fingers),
            thumb,
        ];
        let mut v = [Vector3::zeros(); 30];
        for (i, b) in leg.iter().enumerate() {
            v[i] = *b;
            v[5 + i] = mirror(*b);
        }
        v[10] = up(self.spine);
        v[11] = up(self.spine);
        v[12] = up(self.spine);
        v[13] = up(self.neck);
        v[14] = up(self.neck);
        v[15] = up(self.head);
        for (i, b) in arm.iter().enumerate() {
            v[16 + i] = *b;
            v[23 + i] = mirror(*b);
        }
        v
    }
}

fn side_sign(side: usize) -> f64 {
    if side == 0 {
        1.0
    } else {
        -1.0
    }
}

/// The CMU-layout skeleton of a subject `height_m` tall (module docs): 38 joints, joint
/// names and parents as the ASF reader makes them of a CMU file, Acclaim dof in
/// [`Joint::channels`], the root's offset its standing position `(0, 0.57 H, 0)`.
pub fn skeleton(height_m: f64) -> Result<Skeleton> {
    if !in_range(height_m, &HEIGHT_RANGE_M) {
        return Err(out_of_range(
            "height_m",
            height_m,
            "a body height in 1.0..=2.3 m",
        ));
    }
    let body = Body::new(height_m);
    let vectors = body.bone_vectors();
    let bone = |name: &str| BONES.iter().position(|b| b.0 == name);
    let mut joints = Vec::with_capacity(JOINT_NAMES.len());
    for (j, &name) in JOINT_NAMES.iter().enumerate() {
        if j == ROOT {
            let mut root = Joint::new("root", None, Vector3::new(0.0, body.root_height(), 0.0));
            root.channels = vec![TX, TY, TZ, RX, RY, RZ];
            joints.push(root);
            continue;
        }
        let (parent_name, channels, offset) = match name.strip_suffix("_end") {
            Some(leaf) => {
                let b = bone(leaf).ok_or(Error::NoRoot)?;
                (leaf, Vec::new(), vectors[b])
            }
            None => {
                let b = bone(name).ok_or(Error::NoRoot)?;
                let parent = BONES[b].1;
                let offset = bone(parent).map_or(Vector3::zeros(), |p| vectors[p]);
                (parent, BONES[b].2.to_vec(), offset)
            }
        };
        let parent = JOINT_NAMES.iter().position(|n| *n == parent_name);
        let mut joint = Joint::new(name, parent, offset);
        joint.channels = channels;
        joints.push(joint);
    }
    Skeleton::new(joints)
}

// ---------------------------------------------------------------------------------------
// Small maths
// ---------------------------------------------------------------------------------------

fn rot_x(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a)
}

fn rot_y(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a)
}

fn rot_z(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a)
}

/// Acclaim `rx ry rz` applied in that order: `Rz · Ry · Rx`.
fn xyz(rx: f64, ry: f64, rz: f64) -> UnitQuaternion<f64> {
    rot_z(rz) * rot_y(ry) * rot_x(rx)
}

/// Quintic smoothstep on [0, 1] (zero first and second derivative at both ends).
fn smooth(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * x * (x * (6.0 * x - 15.0) + 10.0)
}

/// Cubic Hermite on [0, 1] from `p0` (slope `m0`) to `p1` (slope `m1`), slopes per unit
/// of the parameter.
fn hermite<T>(p0: T, m0: T, p1: T, m1: T, s: f64) -> T
where
    T: std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    let s2 = s * s;
    let s3 = s2 * s;
    p0 * (2.0 * s3 - 3.0 * s2 + 1.0)
        + m0 * (s3 - 2.0 * s2 + s)
        + p1 * (-2.0 * s3 + 3.0 * s2)
        + m1 * (s3 - s2)
}

/// Piecewise-linear interpolation through `(x, y)` points sorted by x.
fn polyline(points: &[(f64, f64)], x: f64) -> f64 {
    let Some(&(x0, y0)) = points.first() else {
        return 0.0;
    };
    if x <= x0 {
        return y0;
    }
    for w in points.windows(2) {
        let ((xa, ya), (xb, yb)) = (w[0], w[1]);
        if x <= xb {
            return if xb > xa {
                ya + (yb - ya) * (x - xa) / (xb - xa)
            } else {
                yb
            };
        }
    }
    points.last().map_or(0.0, |p| p.1)
}

/// The minimum of `f` on `[a, b]` by golden-section search (`iterations` steps).
fn golden_section(mut a: f64, mut b: f64, iterations: usize, mut f: impl FnMut(f64) -> f64) -> f64 {
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    let mut c = b - phi * (b - a);
    let mut d = a + phi * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..iterations {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - phi * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + phi * (b - a);
            fd = f(d);
        }
    }
    (a + b) / 2.0
}

/// A truncated Fourier series of a 1-periodic function.
#[derive(Debug, Clone)]
struct Fourier {
    mean: f64,
    cos: Vec<f64>,
    sin: Vec<f64>,
}

impl Fourier {
    /// The first `harmonics` harmonics of the function sampled at `u = j / N` (the
    /// least-squares fit of that order).
    fn fit(samples: &[f64], harmonics: usize) -> Self {
        let n = samples.len().max(1) as f64;
        let mean = samples.iter().sum::<f64>() / n;
        let (mut cos, mut sin) = (vec![0.0; harmonics], vec![0.0; harmonics]);
        for (j, &v) in samples.iter().enumerate() {
            let (s1, c1) = (TAU * j as f64 / n).sin_cos();
            let (mut s, mut c) = (s1, c1);
            for (a, b) in cos.iter_mut().zip(&mut sin) {
                *a += v * c;
                *b += v * s;
                (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
            }
        }
        for v in cos.iter_mut().chain(&mut sin) {
            *v *= 2.0 / n;
        }
        Self { mean, cos, sin }
    }

    fn eval(&self, u: f64) -> f64 {
        let (s1, c1) = (TAU * u).sin_cos();
        let (mut s, mut c) = (s1, c1);
        let mut v = self.mean;
        for (a, b) in self.cos.iter().zip(&self.sin) {
            v += a * c + b * s;
            (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
        }
        v
    }

    /// Mean square of the second derivative over one period (in units of the period).
    fn mean_square_second_derivative(&self) -> f64 {
        self.cos
            .iter()
            .zip(&self.sin)
            .enumerate()
            .map(|(k, (a, b))| (TAU * (k + 1) as f64).powi(4) * (a * a + b * b) / 2.0)
            .sum()
    }

    fn shift(&mut self, dy: f64) {
        self.mean += dy;
    }
}

/// A stride-periodic knee flexion target (radians) from stance and swing keypoints in
/// degrees, each over its own normalised time, smoothed to 8 harmonics.
fn knee_target(duty: f64, stance: &[(f64, f64)], swing: &[(f64, f64)]) -> Fourier {
    const N: usize = 512;
    let samples: Vec<f64> = (0..N)
        .map(|j| {
            let u = j as f64 / N as f64;
            let deg = if u < duty {
                polyline(stance, u / duty)
            } else {
                polyline(swing, (u - duty) / (1.0 - duty))
            };
            deg.to_radians()
        })
        .collect();
    Fourier::fit(&samples, 8)
}

// ---------------------------------------------------------------------------------------
// Feet
// ---------------------------------------------------------------------------------------

/// Foot pitch during stance (positive = toes up) and the rocker it rolls on.
#[derive(Debug, Clone, Copy)]
struct Rocker {
    /// Pitch at initial contact, rad: > 0 heel first, < 0 forefoot first.
    strike: f64,
    /// Stance fraction at which the foot is flat.
    flat: f64,
    /// Stance fraction at which the heel starts to rise.
    heel_off: f64,
    /// Heel-up pitch at the end of stance, rad (> 0; the pitch is −`off`).
    off: f64,
}

impl Rocker {
    fn pitch(&self, tau: f64) -> f64 {
        if tau < self.flat {
            self.strike * (1.0 - smooth(tau / self.flat))
        } else if tau < self.heel_off {
            0.0
        } else {
            let s = ((tau - self.heel_off) / (1.0 - self.heel_off)).min(1.0);
            -self.off * s * s
        }
    }

    /// d pitch / d tau at the end of stance.
    fn off_rate(&self) -> f64 {
        -2.0 * self.off / (1.0 - self.heel_off)
    }

    /// Pitch during the swing (or flight) at fraction `sigma`, `ratio` = swing / stance
    /// duration: the heel keeps rising briefly after toe off (continuous rate), the foot is
    /// level at mid-swing and reaches the strike pitch at rest.
    fn swing_pitch(&self, sigma: f64, ratio: f64) -> f64 {
        let mid_slope = 3.0 * self.strike; // per unit sigma at mid-swing
        if sigma < 0.5 {
            let r = sigma / 0.5;
            hermite(
                -self.off,
                0.5 * self.off_rate() * ratio,
                0.0,
                0.5 * mid_slope,
                r,
            )
        } else {
            let r = (sigma - 0.5) / 0.5;
            hermite(0.0, 0.5 * mid_slope, self.strike, 0.0, r)
        }
    }
}

/// Where a foot is and how it is turned: ankle position, world orientation of the foot
/// frame, and the toes' local rotation about x.
#[derive(Debug, Clone, Copy)]
struct FootState {
    ankle: Vector3<f64>,
    rot: UnitQuaternion<f64>,
    toe: f64,
}

/// A footprint: the ankle position with the foot flat, and the foot's heading (yaw).
#[derive(Debug, Clone, Copy)]
struct Footprint {
    ankle: Vector3<f64>,
    yaw: f64,
}

impl Body {
    /// The foot on `print` at pitch `p`, rolling on the heel (p > 0) or on the ball
    /// (p < 0) without sliding.
    fn rocker_state(&self, print: &Footprint, p: f64) -> FootState {
        let yaw = rot_y(print.yaw);
        let rot = yaw * rot_x(-p);
        let ankle = if p >= 0.0 {
            let heel = print.ankle + yaw * self.heel_local();
            heel - rot * self.heel_local()
        } else {
            let ball = print.ankle + yaw * self.foot_vec();
            ball - rot * self.foot_vec()
        };
        FootState {
            ankle,
            rot,
            toe: p.min(0.0),
        }
    }

    /// Sole points (heel, ball, toe tip) of a foot state, world.
    fn sole_world(&self, s: &FootState) -> [Vector3<f64>; 3] {
        let heel = s.ankle + s.rot * self.heel_local();
        let ball_joint = s.ankle + s.rot * self.foot_vec();
        let ball = ball_joint + s.rot * Vector3::new(0.0, -self.ball_h, 0.0);
        let toes = s.rot * rot_x(s.toe);
        let toe = ball_joint + toes * (self.toes_vec() + Vector3::new(0.0, -self.toe_h, 0.0));
        [heel, ball, toe]
    }
}

// ---------------------------------------------------------------------------------------
// Leg inverse kinematics
// ---------------------------------------------------------------------------------------

/// Local rotations of `[femur, tibia, foot, toes]` that put the ankle at `foot.ankle` with
/// the foot frame `foot.rot`, the hip at `hip` and the pelvis turned by `pelvis`.
///
/// The knee plane (through hip and ankle) is turned about the hip–ankle line so that the
/// foot's lateral axis lies in the tibia's x–y plane: then the foot rotation relative to
/// the tibia is `Rz · Rx`, exactly the ankle's `rx rz` dof, and the knee turns about the
/// femur's x axis only (`rx`).
fn leg_ik(
    body: &Body,
    hip: Vector3<f64>,
    pelvis: &UnitQuaternion<f64>,
    foot: &FootState,
) -> [UnitQuaternion<f64>; 4] {
    let (l1, l2) = (body.thigh, body.shank);
    let to_hip = hip - foot.ankle;
    let d = to_hip
        .norm()
        .clamp((l1 - l2).abs() + 1e-6, (l1 + l2) * (1.0 - 1e-9));
    let u = to_hip.normalize();
    let cos_g = ((l2 * l2 + d * d - l1 * l1) / (2.0 * l2 * d)).clamp(-1.0, 1.0);
    let (sin_g, cos_g) = (cos_g.acos().sin(), cos_g);
    let e = foot.rot * Vector3::x();
    let forward = foot.rot * Vector3::z();
    let e_perp = e - u * e.dot(&u);
    let ne = e_perp.norm();
    let e1 = if ne > 1e-9 {
        e_perp / ne
    } else {
        u.cross(&forward).normalize()
    };
    let e2 = u.cross(&e1);
    let alpha = if ne > 1e-9 && cos_g > 1e-9 {
        (sin_g / cos_g * u.dot(&e) / ne).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let beta = (1.0 - alpha * alpha).sqrt();
    let w_plus = e1 * alpha + e2 * beta;
    let w_minus = e1 * alpha - e2 * beta;
    let w = if w_plus.dot(&forward) >= w_minus.dot(&forward) {
        w_plus
    } else {
        w_minus
    };
    let y_t = u * cos_g + w * sin_g;
    let z_t = w * cos_g - u * sin_g;
    let n = u.cross(&w);
    let knee = foot.ankle + y_t * l2;
    let y_f = (hip - knee).normalize();
    let z_f = n.cross(&y_f);
    let frame = |x: Vector3<f64>, y: Vector3<f64>, z: Vector3<f64>| {
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
            Matrix3::from_columns(&[x, y, z]),
        ))
    };
    let femur = frame(n, y_f, z_f);
    let tibia = frame(n, y_t, z_t);
    [
        pelvis.inverse() * femur,
        femur.inverse() * tibia,
        tibia.inverse() * foot.rot,
        rot_x(foot.toe),
    ]
}

/// Knee flexion `k` ↔ hip–ankle distance.
fn hip_ankle_distance(body: &Body, k: f64) -> f64 {
    let (l1, l2) = (body.thigh, body.shank);
    (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * k.cos()).sqrt()
}

fn knee_of_distance(body: &Body, d: f64) -> f64 {
    let (l1, l2) = (body.thigh, body.shank);
    ((d * d - l1 * l1 - l2 * l2) / (2.0 * l1 * l2))
        .clamp(-1.0, 1.0)
        .acos()
}

/// The root height at which a leg from `hip_rel` (hip relative to the root, world axes)
/// reaches `ankle` with hip–ankle distance `d`, given the root's horizontal position.
/// `None` when the ankle is horizontally farther than `d`.
fn root_height_for(
    root_xz: Vector3<f64>,
    hip_rel: Vector3<f64>,
    ankle: Vector3<f64>,
    d: f64,
) -> Option<f64> {
    let dx = root_xz.x + hip_rel.x - ankle.x;
    let dz = root_xz.z + hip_rel.z - ankle.z;
    let h2 = dx * dx + dz * dz;
    (d * d >= h2).then(|| ankle.y + (d * d - h2).sqrt() - hip_rel.y)
}

// ---------------------------------------------------------------------------------------
// Vertical motion of the root
// ---------------------------------------------------------------------------------------

/// A spring–mass bounce: contacts of `contact_s` (a half-sine dip from the contact level
/// `level` with touch-down speed `v0`) alternating with ballistic flights of `flight_s`;
/// the first contact starts at `start_s`.
#[derive(Debug, Clone, Copy)]
struct Bounce {
    level: f64,
    contact_s: f64,
    flight_s: f64,
    start_s: f64,
}

impl Bounce {
    fn v0(&self) -> f64 {
        G_MPS2 * self.flight_s / 2.0
    }

    /// Height relative to the contact level.
    fn shape(&self, t: f64) -> f64 {
        let period = self.contact_s + self.flight_s;
        let tau = (t - self.start_s).rem_euclid(period);
        let v0 = self.v0();
        if tau < self.contact_s {
            -(v0 * self.contact_s / PI) * (PI * tau / self.contact_s).sin()
        } else {
            let f = tau - self.contact_s;
            v0 * f - 0.5 * G_MPS2 * f * f
        }
    }

    fn y(&self, t: f64) -> f64 {
        self.level + self.shape(t)
    }
}

#[derive(Debug, Clone)]
enum Vertical {
    /// Root height as a function of stride phase.
    Fourier(Fourier),
    Bounce(Bounce),
}

// ---------------------------------------------------------------------------------------
// A pose
// ---------------------------------------------------------------------------------------

/// One frame: root position, local rotations, contact flags.
struct Pose {
    root: Vector3<f64>,
    local: [UnitQuaternion<f64>; 38],
    contact: [bool; 2],
}

/// Upper-body settings.
#[derive(Debug, Clone, Copy)]
struct Arms {
    /// Shoulder flexion mean and amplitude, rad (flexion = forward).
    flex_mean: f64,
    flex_amp: f64,
    /// Elbow flexion mean and amplitude, rad.
    elbow_mean: f64,
    elbow_amp: f64,
    /// Shoulder abduction, rad.
    abduction: f64,
    /// Forward trunk lean, rad.
    lean: f64,
}

/// Spine, arms and head for a pelvis `pelvis`: the trunk turned by `trunk` (Acclaim x, y,
/// z angles relative to the pelvis, spread over the three spine joints), the arms at
/// `[flexion, elbow, abduction, clavicle elevation]` per side, the head level and facing
/// `heading`.
fn upper_body(
    local: &mut [UnitQuaternion<f64>; 38],
    pelvis: &UnitQuaternion<f64>,
    trunk: [f64; 3],
    arms: [[f64; 4]; 2],
    heading: f64,
) {
    let spine = xyz(trunk[0] / 3.0, trunk[1] / 3.0, trunk[2] / 3.0);
    local[LOWERBACK] = spine;
    local[UPPERBACK] = spine;
    local[THORAX] = spine;
    let neck = pelvis * spine * spine * spine * local[LOWERNECK] * local[UPPERNECK];
    local[HEAD] = neck.inverse() * rot_y(heading);
    for (side, a) in arms.iter().enumerate() {
        let s = side_sign(side);
        let [clavicle, humerus, radius] = ARM[side];
        local[clavicle] = rot_z(s * a[3]);
        local[humerus] = xyz(-a[0], 0.0, s * a[2]);
        local[radius] = rot_x(-a[1]);
    }
}

// ---------------------------------------------------------------------------------------
// Locomotion: walk, jog, turn
// ---------------------------------------------------------------------------------------

/// A straight line (curvature 0) or a circular arc through the origin, heading +z at
/// arc length 0; positive curvature turns left (towards +x).
#[derive(Debug, Clone, Copy)]
struct Path {
    curvature: f64,
}

impl Path {
    /// The point at arc length `s`, `n` to the left of the path, on the ground.
    fn point(&self, s: f64, n: f64) -> Vector3<f64> {
        let k = self.curvature;
        let psi = k * s;
        let on = if k == 0.0 {
            Vector3::new(0.0, 0.0, s)
        } else {
            Vector3::new((1.0 - psi.cos()) / k, 0.0, psi.sin() / k)
        };
        on + Vector3::new(psi.cos(), 0.0, -psi.sin()) * n
    }

    fn heading(&self, s: f64) -> f64 {
        self.curvature * s
    }
}

/// Swing end conditions relative to the hip: `[value at toe off, rate, value at heel
/// strike, rate]` (rates per unit swing fraction) of the lateral offset, the leg angle and
/// the sagittal leg length; the knee-target shifts at both ends; and the knee-driven leg
/// length with its rates at both ends.
#[derive(Debug, Clone, Copy, Default)]
struct SwingEnds {
    lateral: [f64; 4],
    angle: [f64; 4],
    length: [f64; 4],
    knee: [f64; 2],
    target: [f64; 4],
}

/// [`hermite`] of `[p0, m0, p1, m1]`.
fn hermite4(h: &[f64; 4], s: f64) -> f64 {
    hermite(h[0], h[1], h[2], h[3], s)
}

#[derive(Debug, Clone)]
struct Loco {
    body: Body,
    path: Path,
    speed: f64,
    stride_hz: f64,
    duty: f64,
    /// Per side: flat-ankle position ahead of the root (along the path) at heel strike, m.
    ahead: [f64; 2],
    half_width: f64,
    toe_out: f64,
    rocker: Rocker,
    knee: Fourier,
    /// Relative forward speed fluctuation and the stride phase of its maximum.
    speed_var: f64,
    speed_peak: f64,
    /// Lateral sway amplitude (m) and the stride phase of its leftmost point.
    sway: f64,
    sway_peak: f64,
    yaw_amp: f64,
    roll_amp: f64,
    roll_peak: f64,
    tilt_amp: f64,
    lean_turn: f64,
    vertical: Vertical,
    /// Clearance lift of the swing (m, × sin² of the swing phase) per side.
    lift: [f64; 2],
    ends: [SwingEnds; 2],
    arms: Arms,
}

impl Loco {
    fn new(p: &GaitParams) -> Result<Self> {
        let body = Body::new(p.height_m);
        let h = p.height_m;
        let v = p.speed_mps;
        let stride_hz = p.stride_hz()?;
        let curvature = if p.kind == GaitKind::Turn {
            p.turn_rate_deg_per_s.to_radians() / v
        } else {
            0.0
        };
        let jog = p.kind == GaitKind::Jog;
        let scale = h / 1.75;
        let (duty, rocker, knee, arms) = if jog {
            let duty = (0.36 - 0.04 * (v - 2.8)).clamp(0.28, 0.42);
            let swing_peak = 80.0 + 6.0 * v;
            let knee = knee_target(
                duty,
                &[(0.0, 18.0), (0.45, 40.0), (1.0, 16.0)],
                &[
                    (0.0, 16.0),
                    (0.25, 0.55 * swing_peak),
                    (0.5, 0.95 * swing_peak),
                    (0.6, swing_peak),
                    (0.75, 0.8 * swing_peak),
                    (0.9, 40.0),
                    (1.0, 18.0),
                ],
            );
            let rocker = Rocker {
                strike: 6f64.to_radians(),
                flat: 0.12,
                heel_off: 0.40,
                off: 50f64.to_radians(),
            };
            let arms = Arms {
                flex_mean: -5f64.to_radians(),
                flex_amp: (20.0 + 4.0 * v).to_radians(),
                elbow_mean: 85f64.to_radians(),
                elbow_amp: 12f64.to_radians(),
                abduction: 12f64.to_radians(),
                lean: 7f64.to_radians(),
            };
            (duty, rocker, knee, arms)
        } else {
            let duty = 0.64 - 0.03 * v;
            let lr = 10.0 + 7.0 * v;
            let knee = knee_target(
                duty,
                &[
                    (0.0, 4.0),
                    (0.22, lr),
                    (0.35, 0.8 * lr),
                    (0.62, 5.0),
                    (0.78, 8.0),
                    (0.9, 20.0),
                    (1.0, 36.0),
                ],
                &[
                    (0.0, 36.0),
                    (0.15, 52.0),
                    (0.30, 60.0),
                    (0.40, 58.0),
                    (0.55, 45.0),
                    (0.75, 22.0),
                    (0.92, 6.0),
                    (1.0, 4.0),
                ],
            );
            let rocker = Rocker {
                strike: (12.0 + 6.0 * v).to_radians(),
                flat: 0.13,
                heel_off: 0.58,
                off: (40.0 + 8.0 * v).to_radians(),
            };
            let arms = Arms {
                flex_mean: -5f64.to_radians(),
                flex_amp: (6.0 + 9.0 * v).to_radians(),
                elbow_mean: (15.0 + 5.0 * v).to_radians(),
                elbow_amp: (3.0 + 5.0 * v).to_radians(),
                abduction: 8f64.to_radians(),
                lean: 2f64.to_radians(),
            };
            (duty, rocker, knee, arms)
        };
        let mut loco = Loco {
            body,
            path: Path { curvature },
            speed: v,
            stride_hz,
            duty,
            ahead: [0.0; 2],
            half_width: if jog { 0.025 * h } else { 0.04 * h },
            toe_out: if jog { 3f64 } else { 6f64 }.to_radians(),
            rocker,
            knee,
            speed_var: if jog { 0.05 } else { 0.06 },
            speed_peak: if jog { duty / 2.0 + 0.25 } else { 0.05 },
            sway: if jog {
                0.01 * scale
            } else {
                (0.03 - 0.006 * v) * scale
            },
            sway_peak: if jog { duty / 2.0 } else { 0.3 },
            yaw_amp: if jog { 6f64 } else { 3.0 + 2.0 * v }.to_radians(),
            roll_amp: if jog { 3f64 } else { 4f64 }.to_radians(),
            roll_peak: if jog { duty / 2.0 } else { 0.17 },
            tilt_amp: 1.5f64.to_radians(),
            lean_turn: -(v * v * curvature / G_MPS2).atan(),
            vertical: Vertical::Bounce(Bounce {
                level: body.root_height(),
                contact_s: 0.0,
                flight_s: 0.0,
                start_s: 0.0,
            }),
            lift: [0.0; 2],
            ends: [SwingEnds::default(); 2],
            arms,
        };
        loco.plan(jog);
        Ok(loco)
    }

    fn period(&self) -> f64 {
        1.0 / self.stride_hz
    }

    /// Stride phase of `side` at time `t` (heel strike at integers).
    fn phase(&self, side: usize, t: f64) -> f64 {
        t * self.stride_hz - 0.5 * side as f64
    }

    fn s_root(&self, t: f64) -> f64 {
        let f = self.stride_hz;
        let amp = self.speed * self.speed_var / (4.0 * PI * f);
        self.speed * t + amp * (2.0 * TAU * (t * f - self.speed_peak)).sin()
    }

    fn n_root(&self, t: f64) -> f64 {
        self.sway * (TAU * (t * self.stride_hz - self.sway_peak)).cos()
    }

    /// Root rotation (world) and the heading of travel at `t`.
    fn root_rotation(&self, t: f64) -> (UnitQuaternion<f64>, f64) {
        let u = t * self.stride_hz;
        let heading = self.path.heading(self.s_root(t));
        let yaw = -self.yaw_amp * (TAU * u).cos();
        let roll = self.roll_amp * (TAU * (u - self.roll_peak)).cos() + self.lean_turn;
        let tilt = self.tilt_amp * (2.0 * TAU * (u - 0.1)).cos();
        (rot_y(heading + yaw) * rot_z(roll) * rot_x(tilt), heading)
    }

    /// Root position on the ground plane (y = 0).
    fn root_xz(&self, t: f64) -> Vector3<f64> {
        self.path.point(self.s_root(t), self.n_root(t))
    }

    fn root_y(&self, t: f64) -> f64 {
        match &self.vertical {
            Vertical::Fourier(f) => f.eval(t * self.stride_hz),
            Vertical::Bounce(b) => b.y(t),
        }
    }

    fn footprint(&self, side: usize, cycle: f64) -> Footprint {
        let t_hs = (cycle + 0.5 * side as f64) / self.stride_hz;
        let s = self.s_root(t_hs) + self.ahead[side];
        // Leaning into a turn puts the pelvis inside the feet.
        let n = side_sign(side) * self.half_width + self.body.root_height() * self.lean_turn.tan();
        let mut ankle = self.path.point(s, n);
        ankle.y = self.body.ankle_h;
        Footprint {
            ankle,
            yaw: self.path.heading(s) + side_sign(side) * self.toe_out,
        }
    }

    fn stance_duration(&self) -> f64 {
        self.duty * self.period()
    }

    fn swing_duration(&self) -> f64 {
        (1.0 - self.duty) * self.period()
    }

    /// The stance foot of `side` in cycle `cycle` at stance fraction `tau`.
    fn stance(&self, side: usize, cycle: f64, tau: f64) -> FootState {
        self.body
            .rocker_state(&self.footprint(side, cycle), self.rocker.pitch(tau))
    }

    /// Hip of `side` relative to the root (world axes) and the root rotation.
    fn hip_rel(&self, side: usize, t: f64) -> Vector3<f64> {
        self.root_rotation(t).0 * self.body.hip(side)
    }

    fn hip(&self, side: usize, t: f64) -> Vector3<f64> {
        let mut r = self.root_xz(t);
        r.y = self.root_y(t);
        r + self.hip_rel(side, t)
    }

    /// The hip of `side` at `t` and the horizontal forward and left directions of travel.
    fn hip_frame(&self, side: usize, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let psi = self.path.heading(self.s_root(t));
        let fwd = Vector3::new(psi.sin(), 0.0, psi.cos());
        let left = Vector3::new(psi.cos(), 0.0, -psi.sin());
        (self.hip(side, t), fwd, left)
    }

    /// `ankle` relative to the hip of `side` at `t`: (forward, up, left).
    fn hip_relative(&self, side: usize, t: f64, ankle: Vector3<f64>) -> Vector3<f64> {
        let (hip, fwd, left) = self.hip_frame(side, t);
        let a = ankle - hip;
        Vector3::new(a.dot(&fwd), a.y, a.dot(&left))
    }

    /// The end conditions of the swing of `side`, relative to the hip: the same for every
    /// cycle, since the gait repeats every stride (shifted along the path).
    fn swing_ends(&self, side: usize) -> SwingEnds {
        let cycle = 1.0;
        let t_st = self.stance_duration();
        let t_sw = self.swing_duration();
        let t0 = (cycle + 0.5 * side as f64) / self.stride_hz + t_st;
        let t1 = t0 + t_sw;
        let dt = 1e-4 * t_sw;
        let off = self.stance(side, cycle, 1.0);
        let before = self.stance(side, cycle, 1.0 - dt / t_st);
        let strike = self.stance(side, cycle + 1.0, 0.0);
        let after = self.stance(side, cycle + 1.0, dt / t_st);
        let q0 = self.hip_relative(side, t0, off.ankle);
        let q0b = self.hip_relative(side, t0 - dt, before.ankle);
        let q1 = self.hip_relative(side, t1, strike.ankle);
        let q1a = self.hip_relative(side, t1 + dt, after.ankle);
        let per_sigma = t_sw / dt;
        let polar = |q: Vector3<f64>| ((q.x * q.x + q.y * q.y).sqrt(), q.x.atan2(-q.y));
        let ((r0, th0), (r0b, th0b)) = (polar(q0), polar(q0b));
        let ((r1, th1), (r1a, th1a)) = (polar(q1), polar(q1a));
        let target = |t: f64| self.knee.eval(self.phase(side, t));
        let mut e = SwingEnds {
            lateral: [
                q0.z,
                (q0.z - q0b.z) * per_sigma,
                q1.z,
                (q1a.z - q1.z) * per_sigma,
            ],
            angle: [th0, (th0 - th0b) * per_sigma, th1, (th1a - th1) * per_sigma],
            length: [r0, (r0 - r0b) * per_sigma, r1, (r1a - r1) * per_sigma],
            knee: [
                knee_of_distance(&self.body, q0.norm()) - target(t0),
                knee_of_distance(&self.body, q1.norm()) - target(t1),
            ],
            target: [0.0; 4],
        };
        let h = 1e-4;
        let (g0, g1) = (self.sagittal(cycle, 0.0, &e), self.sagittal(cycle, 1.0, &e));
        e.target = [
            g0,
            (self.sagittal(cycle, h, &e) - g0) / h,
            g1,
            (g1 - self.sagittal(cycle, 1.0 - h, &e)) / h,
        ];
        e
    }

    /// The sagittal hip–ankle distance the knee target asks for at swing fraction `s`,
    /// the target shifted to start and end at the actual stance knees.
    fn sagittal(&self, cycle: f64, s: f64, e: &SwingEnds) -> f64 {
        let phi = cycle + self.duty + s * (1.0 - self.duty);
        let k = self.knee.eval(phi)
            + e.knee[0] * (1.0 - smooth(s / 0.35))
            + e.knee[1] * smooth((s - 0.65) / 0.35);
        let d = hip_ankle_distance(&self.body, k.max(REACH_MARGIN_RAD));
        let l = hermite4(&e.lateral, s);
        (d * d - l * l).max(0.01 * d * d).sqrt()
    }

    /// The swing foot of `side` between the toe off of cycle `cycle` and the next heel
    /// strike, at swing fraction `sigma`, without the clearance lift.
    ///
    /// Relative to the hip, in the plane of travel: the leg angle (hip–ankle line against
    /// the vertical) and the lateral offset are cubic Hermites matching the stance ends in
    /// value and rate; the sagittal leg length follows the knee target, shifted to start
    /// and end at the actual stance knees, with local C¹ blends of the rate mismatch. So the
    /// ankle never leaves the leg's reach.
    fn swing_base(&self, side: usize, cycle: f64, sigma: f64) -> FootState {
        let t_st = self.stance_duration();
        let t_sw = self.swing_duration();
        let t0 = (cycle + 0.5 * side as f64) / self.stride_hz + t_st;
        let e = &self.ends[side];
        let l = hermite4(&e.lateral, sigma);
        let angle = hermite4(&e.angle, sigma);
        let [r0, dr0, r1, dr1] = e.length;
        let [g0, dg0, g1, dg1] = e.target;
        let reach = hip_ankle_distance(&self.body, REACH_MARGIN_RAD);
        let r = (self.sagittal(cycle, sigma, e)
            + (r0 - g0 + (dr0 - dg0) * sigma) * (1.0 - smooth(sigma / 0.35))
            + (r1 - g1 + (dr1 - dg1) * (sigma - 1.0)) * smooth((sigma - 0.65) / 0.35))
        .min((reach * reach - l * l).max(0.0).sqrt());
        let (hip, fwd, left) = self.hip_frame(side, t0 + sigma * t_sw);
        let ankle =
            hip + fwd * (r * angle.sin()) + Vector3::new(0.0, -r * angle.cos(), 0.0) + left * l;
        let pitch = self.rocker.swing_pitch(sigma, t_sw / t_st);
        let print_yaw = |c: f64| self.footprint(side, c).yaw;
        let yaw = hermite(print_yaw(cycle), 0.0, print_yaw(cycle + 1.0), 0.0, sigma);
        let rot = rot_y(yaw) * rot_x(-pitch);
        // Toes: level with the ground while the foot points down after toe off, then
        // straight.
        let toe = pitch.min(0.0) * (1.0 - smooth(sigma / 0.5));
        FootState { ankle, rot, toe }
    }

    fn swing(&self, side: usize, cycle: f64, sigma: f64) -> FootState {
        let mut s = self.swing_base(side, cycle, sigma);
        s.ankle.y += self.lift[side] * (PI * sigma).sin().powi(2);
        s
    }

    /// The phase of `side` at `t`, its fraction of the stride and the foot, when that foot
    /// is in stance.
    fn stance_at(&self, side: usize, t: f64) -> Option<(f64, f64, FootState)> {
        let phi = self.phase(side, t);
        let cycle = phi.floor();
        let u = phi - cycle;
        (u < self.duty).then(|| (phi, u, self.stance(side, cycle, u / self.duty)))
    }

    fn foot(&self, side: usize, t: f64) -> (FootState, bool) {
        let phi = self.phase(side, t);
        let cycle = phi.floor();
        let u = phi - cycle;
        if u < self.duty {
            (self.stance(side, cycle, u / self.duty), true)
        } else {
            (
                self.swing(side, cycle, (u - self.duty) / (1.0 - self.duty)),
                false,
            )
        }
    }

    /// Samples of one stride for planning: times.
    fn plan_times(&self) -> Vec<f64> {
        const N: usize = 144;
        (0..N)
            .map(|j| j as f64 / N as f64 * self.period())
            .collect()
    }

    /// Per planning time: the root height that gives the stance leg its target knee —
    /// in double support a smooth blend from the trailing leg's to the leading leg's — and
    /// the highest root every stance leg reaches with the knee bent at least
    /// [`REACH_MARGIN_RAD`]; infinite in flight.
    fn stance_heights(&self, times: &[f64]) -> Vec<(f64, f64)> {
        let d_max = hip_ankle_distance(&self.body, REACH_MARGIN_RAD);
        // The wanted height hands over from the trailing to the leading leg during the
        // first 40 % of double support.
        let double = (0.4 * (self.duty - 0.5)).max(1e-9);
        times
            .iter()
            .map(|&t| {
                let root = self.root_xz(t);
                let mut reach = f64::INFINITY;
                // (stance fraction of the stride, wanted height) per stance leg.
                let mut legs: Vec<(f64, f64)> = Vec::with_capacity(2);
                for side in 0..2 {
                    let Some((phi, u, foot)) = self.stance_at(side, t) else {
                        continue;
                    };
                    let hip_rel = self.hip_rel(side, t);
                    let d = hip_ankle_distance(&self.body, self.knee.eval(phi));
                    let low = foot.ankle.y - hip_rel.y;
                    legs.push((
                        u,
                        root_height_for(root, hip_rel, foot.ankle, d).unwrap_or(low),
                    ));
                    reach =
                        reach.min(root_height_for(root, hip_rel, foot.ankle, d_max).unwrap_or(low));
                }
                legs.sort_by(|a, b| a.0.total_cmp(&b.0));
                let want = match legs.as_slice() {
                    [] => f64::INFINITY,
                    [(_, w)] => *w,
                    [(u_new, w_new), (_, w_old), ..] => {
                        let k = smooth(u_new / double);
                        (1.0 - k) * w_old + k * w_new
                    }
                };
                (want.min(reach), reach)
            })
            .collect()
    }

    /// Lowers the vertical until every stance leg is within reach on a fine grid that
    /// includes each toe off and heel strike.
    fn enforce_reach(&mut self) {
        let period = self.period();
        let mut times: Vec<f64> = (0..=2000).map(|j| j as f64 / 2000.0 * period).collect();
        for side in 0..2 {
            for (u, eps) in [(0.0, 0.0), (self.duty, -1e-9)] {
                let t = (u + 0.5 * side as f64) * period + eps * period;
                times.push(t.rem_euclid(period));
            }
        }
        let over = times
            .iter()
            .zip(self.stance_heights(&times))
            .map(|(&t, (_, reach))| self.root_y(t) - reach)
            .fold(0.0f64, f64::max);
        match &mut self.vertical {
            Vertical::Fourier(f) => f.shift(-over),
            Vertical::Bounce(b) => b.level -= over,
        }
    }

    /// Fits the vertical to the current footprints; returns the knee error (rad², summed
    /// over stance samples).
    fn fit_vertical(&mut self, jog: bool) -> f64 {
        let times = self.plan_times();
        let heights = self.stance_heights(&times);
        if jog {
            let t_st = self.stance_duration();
            let mut b = Bounce {
                level: 0.0,
                contact_s: t_st,
                flight_s: self.period() / 2.0 - t_st,
                start_s: 0.0,
            };
            // The highest level at which every stance knee is at least at its target.
            let mut level = f64::INFINITY;
            for (&t, &(want, _)) in times.iter().zip(&heights) {
                if want.is_finite() {
                    level = level.min(want - b.shape(t));
                }
            }
            b.level = if level.is_finite() {
                level
            } else {
                self.body.root_height()
            };
            self.vertical = Vertical::Bounce(b);
        } else {
            // Fit the wanted heights, pushing the targets down where the fit leaves a
            // stance leg out of reach.
            let mut target: Vec<f64> = heights.iter().map(|h| h.0).collect();
            let mut f = Fourier::fit(&target, 8);
            let n = times.len();
            let width = n as f64 / 30.0;
            for _ in 0..30 {
                let over: Vec<f64> = times
                    .iter()
                    .zip(&heights)
                    .map(|(&t, &(_, reach))| (f.eval(t * self.stride_hz) - reach).max(0.0))
                    .collect();
                if over.iter().all(|&o| o <= 0.0) {
                    break;
                }
                // Push down by smooth (Gaussian) bumps around each violation, so the fit
                // stays free of sharp notches.
                for (j, y) in target.iter_mut().enumerate() {
                    let push = over
                        .iter()
                        .enumerate()
                        .filter(|(_, &o)| o > 0.0)
                        .map(|(k, &o)| {
                            let d = (j as f64 - k as f64).abs();
                            let d = d.min(n as f64 - d) / width;
                            o * (-0.5 * d * d).exp()
                        })
                        .fold(0.0f64, f64::max);
                    *y -= 1.5 * push;
                }
                f = Fourier::fit(&target, 8);
            }
            let over = times
                .iter()
                .zip(&heights)
                .map(|(&t, &(_, reach))| f.eval(t * self.stride_hz) - reach)
                .fold(0.0f64, f64::max);
            f.shift(-over);
            self.vertical = Vertical::Fourier(f);
        }
        // Knee error of the stance legs.
        let mut err = 0.0;
        for &t in &times {
            for side in 0..2 {
                let Some((phi, _, foot)) = self.stance_at(side, t) else {
                    continue;
                };
                let d = (self.hip(side, t) - foot.ankle).norm();
                let k = knee_of_distance(&self.body, d);
                let miss = (d - (self.body.thigh + self.body.shank)).max(0.0);
                err += (k - self.knee.eval(phi)).powi(2) + 1e4 * miss * miss;
            }
        }
        // A smooth pelvis: its mean-square vertical acceleration, (m/s²)².
        if let Vertical::Fourier(f) = &self.vertical {
            err += PELVIS_SMOOTHING * f.mean_square_second_derivative() * self.stride_hz.powi(4);
        }
        err
    }

    /// Chooses the footprint position (golden-section search on the knee error), fits the
    /// vertical and the swing clearance.
    fn plan(&mut self, jog: bool) {
        let stride = self.speed / self.stride_hz;
        let both = golden_section(0.0, 0.6 * stride, 28, |x| {
            self.ahead = [x, x];
            self.fit_vertical(jog)
        });
        self.ahead = [both, both];
        if self.path.curvature != 0.0 {
            // Turning: inner and outer steps differ, so each side gets its own footprint.
            for side in [1, 0, 1] {
                let x = golden_section(0.6 * both, 1.4 * both, 20, |x| {
                    self.ahead[side] = x;
                    self.fit_vertical(jog)
                });
                self.ahead[side] = x;
            }
        }
        self.fit_vertical(jog);
        self.enforce_reach();
        self.ends = [self.swing_ends(0), self.swing_ends(1)];
        self.plan_lift();
    }

    /// The clearance lift per side: the sole must stay `margin · sin(π σ)` above ground.
    fn plan_lift(&mut self) {
        let margin = 0.012 * self.body.height / 1.75;
        for side in 0..2 {
            let mut lift = 0.0f64;
            for j in 1..64 {
                let sigma = j as f64 / 64.0;
                let w = (PI * sigma).sin().powi(2);
                if w < 0.05 {
                    continue;
                }
                let s = self.swing_base(side, 1.0, sigma);
                let low = self
                    .body
                    .sole_world(&s)
                    .iter()
                    .map(|p| p.y)
                    .fold(f64::INFINITY, f64::min);
                let deficit = margin * (PI * sigma).sin() - low;
                lift = lift.max(deficit / w);
            }
            self.lift[side] = lift.clamp(0.0, 0.15 * self.body.height);
        }
    }

    fn pose(&self, t: f64) -> Pose {
        let (pelvis, heading) = self.root_rotation(t);
        let mut root = self.root_xz(t);
        root.y = self.root_y(t);
        let mut local = [UnitQuaternion::identity(); 38];
        local[ROOT] = pelvis;
        let mut contact = [false; 2];
        for side in 0..2 {
            let (foot, on) = self.foot(side, t);
            contact[side] = on;
            let hip = root + pelvis * self.body.hip(side);
            let q = leg_ik(&self.body, hip, &pelvis, &foot);
            let leg = LEG[side];
            local[leg[1]] = q[0];
            local[leg[2]] = q[1];
            local[leg[3]] = q[2];
            local[leg[4]] = q[3];
        }
        // Pelvis angles relative to the heading, for the trunk to counter.
        let u = t * self.stride_hz;
        let yaw = -self.yaw_amp * (TAU * u).cos();
        let roll = self.roll_amp * (TAU * (u - self.roll_peak)).cos();
        let tilt = self.tilt_amp * (2.0 * TAU * (u - 0.1)).cos();
        let trunk = [self.arms.lean - tilt, -1.7 * yaw, -roll];
        let a = &self.arms;
        let arms = [0, 1].map(|side| {
            // The arm swings with the opposite leg: back when its own leg strikes.
            let phi = self.phase(side, t);
            let c = (TAU * (phi - 0.5 - 0.05)).cos();
            [
                a.flex_mean + a.flex_amp * c,
                a.elbow_mean + a.elbow_amp * c,
                a.abduction,
                0.0,
            ]
        });
        upper_body(&mut local, &pelvis, trunk, arms, heading);
        Pose {
            root,
            local,
            contact,
        }
    }
}

// ---------------------------------------------------------------------------------------
// Jumping jack
// ---------------------------------------------------------------------------------------

#[derive(Debug, Clone)]
struct Jack {
    body: Body,
    period: f64,
    /// Contact share of each half cycle.
    contact: f64,
    /// Ankle distance from the midline with the feet together and apart, m.
    together: f64,
    apart: f64,
    rocker: Rocker,
    bounce: Bounce,
    lift: f64,
}

impl Jack {
    fn new(p: &GaitParams) -> Result<Self> {
        let h = p.height_m;
        let body = Body::new(h);
        let period = 1.0 / p.stride_hz()?;
        let contact = 0.68;
        let mut jack = Jack {
            body,
            period,
            contact,
            together: 0.05 * h,
            apart: 0.17 * h,
            rocker: Rocker {
                strike: -14f64.to_radians(),
                flat: 0.35,
                heel_off: 0.65,
                off: 22f64.to_radians(),
            },
            bounce: Bounce {
                level: 0.0,
                contact_s: contact * period / 2.0,
                flight_s: (1.0 - contact) * period / 2.0,
                start_s: -contact * period / 4.0,
            },
            lift: 0.03 * h,
        };
        // Contact level: every contact sample reachable, touch-down knees at least 12°.
        let d_max = hip_ankle_distance(&body, REACH_MARGIN_RAD);
        let d_td = hip_ankle_distance(&body, 8f64.to_radians());
        let mut level = f64::INFINITY;
        for window in 0..2 {
            for j in 0..=32 {
                let tau = j as f64 / 32.0;
                let t = jack.window_start(window as f64) + tau * jack.bounce.contact_s;
                for side in 0..2 {
                    let foot = jack.stance(side, window as f64, tau);
                    let hip_rel = body.hip(side);
                    let d = if j == 0 { d_td } else { d_max };
                    if let Some(y) = root_height_for(Vector3::zeros(), hip_rel, foot.ankle, d) {
                        level = level.min(y - jack.bounce.shape(t));
                    }
                }
            }
        }
        jack.bounce.level = if level.is_finite() {
            level
        } else {
            body.root_height()
        };
        Ok(jack)
    }

    /// Start time of contact window `k` (even: feet together, odd: apart).
    fn window_start(&self, k: f64) -> f64 {
        (k / 2.0 - self.contact / 4.0) * self.period
    }

    fn print(&self, side: usize, window: f64) -> Footprint {
        let apart = window.rem_euclid(2.0) >= 1.0;
        let (n, toe_out) = if apart {
            (self.apart, 12f64.to_radians())
        } else {
            (self.together, 5f64.to_radians())
        };
        let s = side_sign(side);
        Footprint {
            ankle: Vector3::new(s * n, self.body.ankle_h, 0.0),
            yaw: s * toe_out,
        }
    }

    fn stance(&self, side: usize, window: f64, tau: f64) -> FootState {
        self.body
            .rocker_state(&self.print(side, window), self.rocker.pitch(tau))
    }

    fn flight(&self, side: usize, window: f64, sigma: f64) -> FootState {
        let t_c = self.bounce.contact_s;
        let t_f = self.bounce.flight_s;
        let dt = 1e-4 * t_c;
        let off = self.stance(side, window, 1.0);
        let before = self.stance(side, window, 1.0 - dt / t_c);
        let off_vel = (off.ankle - before.ankle) / dt * t_f;
        let land = self.stance(side, window + 1.0, 0.0);
        let mut ankle = hermite(off.ankle, off_vel, land.ankle, Vector3::zeros(), sigma);
        ankle.y += self.lift * (PI * sigma).sin().powi(2);
        let pitch = self.rocker.swing_pitch(sigma, t_f / t_c);
        let yaw = hermite(
            self.print(side, window).yaw,
            0.0,
            self.print(side, window + 1.0).yaw,
            0.0,
            sigma,
        );
        FootState {
            ankle,
            rot: rot_y(yaw) * rot_x(-pitch),
            toe: pitch.min(0.0),
        }
    }

    fn pose(&self, t: f64) -> Pose {
        let x = t / self.period * 2.0 + self.contact / 2.0;
        let window = x.floor();
        let w = x - window;
        let on = w < self.contact;
        let root = Vector3::new(0.0, self.bounce.y(t), 0.0);
        let pelvis = UnitQuaternion::identity();
        let mut local = [UnitQuaternion::identity(); 38];
        for (side, leg) in LEG.iter().enumerate() {
            let foot = if on {
                self.stance(side, window, w / self.contact)
            } else {
                self.flight(side, window, (w - self.contact) / (1.0 - self.contact))
            };
            let hip = root + self.body.hip(side);
            let q = leg_ik(&self.body, hip, &pelvis, &foot);
            local[leg[1]] = q[0];
            local[leg[2]] = q[1];
            local[leg[3]] = q[2];
            local[leg[4]] = q[3];
        }
        // Arms: down with the feet together, over the head with the feet apart.
        let up = (1.0 - (TAU * t / self.period).cos()) / 2.0;
        let abduction = (8.0 + 162.0 * up).to_radians();
        let arm = [
            0.0,
            (10.0 - 5.0 * up).to_radians(),
            abduction,
            (18.0 * up).to_radians(),
        ];
        upper_body(&mut local, &pelvis, [0.0; 3], [arm, arm], 0.0);
        Pose {
            root,
            local,
            contact: [on, on],
        }
    }
}

// ---------------------------------------------------------------------------------------
// Generation
// ---------------------------------------------------------------------------------------

/// Generates the clip `params` describe (see the module docs), after
/// [`GaitParams::check`].
pub fn generate(params: &GaitParams) -> Result<GaitClip> {
    let params = &params.check()?;
    let skeleton = skeleton(params.height_m)?;
    let n = skeleton.len();
    let frames = (params.duration_s * params.rate_hz + 1e-9).floor() as usize + 1;
    let pose: Box<dyn Fn(f64) -> Pose> = match params.kind {
        GaitKind::JumpingJack => {
            let jack = Jack::new(params)?;
            Box::new(move |t| jack.pose(t))
        }
        _ => {
            let loco = Loco::new(params)?;
            Box::new(move |t| loco.pose(t))
        }
    };
    let mut translations = Vec::with_capacity(frames * n * 3);
    let mut rotations = Vec::with_capacity(frames * n * 4);
    let mut contacts = Vec::with_capacity(frames);
    for f in 0..frames {
        let p = pose(f as f64 / params.rate_hz);
        for (j, joint) in skeleton.joints().iter().enumerate() {
            let t = if j == ROOT {
                p.root
            } else {
                joint.offset_in_parent_m
            };
            translations.extend([t.x as f32, t.y as f32, t.z as f32]);
            let q = p.local[j].quaternion();
            rotations.extend([q.i as f32, q.j as f32, q.k as f32, q.w as f32]);
        }
        contacts.push(p.contact);
    }
    let motion = Motion::new(skeleton, params.rate_hz, translations, rotations)?;
    let body = Body::new(params.height_m);
    let sole = |side: usize| {
        let leg = LEG[side];
        [
            (leg[3], body.heel_local()),
            (
                leg[3],
                body.foot_vec() + Vector3::new(0.0, -body.ball_h, 0.0),
            ),
            (leg[5], Vector3::new(0.0, -body.toe_h, 0.0)),
        ]
    };
    let mut clip = GaitClip {
        motion,
        contacts,
        kind: params.kind,
        params: *params.params(),
        sole_points: [sole(0), sole(1)],
    };
    if params.mirrored {
        clip.motion = edit::mirror(&clip.motion, Axis::X)?;
        for c in &mut clip.contacts {
            c.swap(0, 1);
        }
    }
    Ok(clip)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_index_constants_match_the_names() {
        let s = skeleton(1.75).unwrap();
        assert_eq!(s.len(), JOINT_NAMES.len());
        let name = |j: usize| s.joints()[j].name.as_str();
        assert_eq!(name(ROOT), "root");
        for (side, p) in ["l", "r"].iter().enumerate() {
            let leg = LEG[side];
            for (k, b) in ["hipjoint", "femur", "tibia", "foot", "toes", "toes_end"]
                .iter()
                .enumerate()
            {
                assert_eq!(name(leg[k]), format!("{p}{b}"));
            }
            let arm = ARM[side];
            for (k, b) in ["clavicle", "humerus", "radius"].iter().enumerate() {
                assert_eq!(name(arm[k]), format!("{p}{b}"));
            }
        }
        for (j, n) in [
            (LOWERBACK, "lowerback"),
            (UPPERBACK, "upperback"),
            (THORAX, "thorax"),
            (LOWERNECK, "lowerneck"),
            (UPPERNECK, "upperneck"),
            (HEAD, "head"),
        ] {
            assert_eq!(name(j), n);
        }
    }

    #[test]
    fn leg_ik_reaches_the_target_with_representable_rotations() {
        let body = Body::new(1.75);
        let pelvis = rot_y(0.2) * rot_z(0.05);
        let hip = Vector3::new(0.1, 0.9, 0.3);
        let foot = FootState {
            ankle: Vector3::new(0.15, 0.12, 0.55),
            rot: rot_y(0.3) * rot_x(0.4),
            toe: -0.2,
        };
        let [fem, tib, ft, _] = leg_ik(&body, hip, &pelvis, &foot);
        let g_fem = pelvis * fem;
        let knee = hip + g_fem * Vector3::new(0.0, -body.thigh, 0.0);
        let g_tib = g_fem * tib;
        let ankle = knee + g_tib * Vector3::new(0.0, -body.shank, 0.0);
        assert!((ankle - foot.ankle).norm() < 1e-9, "{ankle:?}");
        assert!((g_tib * ft).angle_to(&foot.rot) < 1e-9);
        // Knee about x only; the foot as Rz·Rx (its x axis in the tibia's x–y plane).
        assert!(tib.axis().is_none_or(|a| (a.x.abs() - 1.0).abs() < 1e-9));
        assert!((ft * Vector3::x()).z.abs() < 1e-9);
    }
}
