//! Foot-contact labels from foot kinematics, for motions that have no force plates or
//! annotations: a foot is on the ground in a frame when its lowest point is close to the
//! ground **and** it is nearly still — the dissertation's heuristic of local minima of
//! foot speed near the floor (§3.4.1), with explicit thresholds.
//!
//! The ground height is estimated per motion as a low percentile of all foot-point
//! heights (robust to a few frames of marker or pose noise), unless given.

use crate::{Axis, Motion};

/// Thresholds of the contact heuristic.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactParams {
    /// Up axis of the world frame.
    pub up: Axis,
    /// A foot point counts as "low" within this height above the ground, metres.
    pub max_height_m: f64,
    /// …and as "still" below this speed, m/s (central difference over ±1 frame).
    pub max_speed_mps: f64,
    /// Ground height, metres; `None` estimates it as the `ground_percentile` of all foot
    /// point heights.
    pub ground_m: Option<f64>,
    /// Percentile (0–100) used for the ground estimate.
    pub ground_percentile: f64,
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            up: Axis::Y,
            max_height_m: 0.05,
            max_speed_mps: 0.4,
            ground_m: None,
            ground_percentile: 2.0,
        }
    }
}

/// A foot: the joints whose points can carry weight (ankle, toe / heel end site).
#[derive(Debug, Clone, PartialEq)]
pub struct Foot {
    /// Name (`left`, `right`, `front left paw`, …).
    pub name: String,
    /// Joints of the foot; the foot is in contact when any of them is low and still.
    pub joints: Vec<usize>,
}

/// Contact labels: `frames × feet`, `true` = on the ground; plus the ground height used.
#[derive(Debug, Clone, PartialEq)]
pub struct Contacts {
    /// `frames × feet` contact flags.
    pub on_ground: Vec<bool>,
    /// Ground height used, metres.
    pub ground_m: f64,
}

/// Labels each frame of `motion` for each foot.
pub fn foot_contacts(motion: &Motion, feet: &[Foot], params: &ContactParams) -> Contacts {
    let positions = motion.joint_positions();
    let n = motion.skeleton.len();
    let frames = motion.frames();
    let up = match params.up {
        Axis::X => 0,
        Axis::Y => 1,
        Axis::Z => 2,
    };
    let height = |f: usize, j: usize| f64::from(positions[(f * n + j) * 3 + up]);
    let ground_m = params.ground_m.unwrap_or_else(|| {
        let mut h: Vec<f64> = feet
            .iter()
            .flat_map(|foot| foot.joints.iter())
            .flat_map(|&j| (0..frames).map(move |f| (f, j)))
            .map(|(f, j)| height(f, j))
            .filter(|v| v.is_finite())
            .collect();
        if h.is_empty() {
            return 0.0;
        }
        h.sort_by(f64::total_cmp);
        let k = ((params.ground_percentile.clamp(0.0, 100.0) / 100.0) * (h.len() - 1) as f64)
            .round() as usize;
        h[k]
    });
    let speed = |f: usize, j: usize| {
        if frames < 2 {
            return 0.0;
        }
        let (a, b) = (f.saturating_sub(1), (f + 1).min(frames - 1));
        let d: f64 = (0..3)
            .map(|c| {
                f64::from(positions[(b * n + j) * 3 + c] - positions[(a * n + j) * 3 + c]).powi(2)
            })
            .sum();
        d.sqrt() * motion.rate_hz / (b - a) as f64
    };
    let mut on_ground = Vec::with_capacity(frames * feet.len());
    for f in 0..frames {
        for foot in feet {
            on_ground.push(foot.joints.iter().any(|&j| {
                height(f, j) - ground_m <= params.max_height_m
                    && speed(f, j) <= params.max_speed_mps
            }));
        }
    }
    Contacts {
        on_ground,
        ground_m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo;

    #[test]
    fn the_demo_walk_alternates_stance_and_swing() {
        let rate = 100.0;
        let frames = 300;
        let m = demo::walk_motion(frames, rate).unwrap();
        let s = m.skeleton.clone();
        // The demo's feet slide (it is procedural, the root moves at constant speed), so
        // only height decides here.
        let params = ContactParams {
            max_speed_mps: f64::INFINITY,
            max_height_m: 0.03,
            ..ContactParams::default()
        };
        let feet = [
            Foot {
                name: "left".into(),
                joints: vec![s.index_of("l_ankle").unwrap(), s.index_of("l_toe").unwrap()],
            },
            Foot {
                name: "right".into(),
                joints: vec![s.index_of("r_ankle").unwrap(), s.index_of("r_toe").unwrap()],
            },
        ];
        let c = foot_contacts(&m, &feet, &params);
        let left: Vec<bool> = c.on_ground.chunks(2).map(|p| p[0]).collect();
        let right: Vec<bool> = c.on_ground.chunks(2).map(|p| p[1]).collect();
        let share = |v: &[bool]| v.iter().filter(|&&b| b).count() as f64 / v.len() as f64;
        assert!(
            (0.2..0.9).contains(&share(&left)),
            "left stance share {}",
            share(&left)
        );
        assert!(
            (0.2..0.9).contains(&share(&right)),
            "right stance share {}",
            share(&right)
        );
        // Each foot is off the ground at some point of every stride (0.9 Hz → 111 frames).
        for w in left.chunks(111).filter(|w| w.len() == 111) {
            assert!(w.iter().any(|&b| !b) && w.iter().any(|&b| b));
        }
        assert!(c.ground_m.abs() < 0.05, "ground {}", c.ground_m);
    }
}
