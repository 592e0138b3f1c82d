//! One motion at the analysis rate, with everything the knowledge base keeps per frame,
//! and the simulated sensor input of a test motion.
//!
//! Conventions (y up, as ASF and BVH):
//! - **Root**: the pelvis (`fewimu_kinematics::body::pelvis_rooted`): a motion whose
//!   pelvis hangs under a floor-level reference joint (Bandai Namco's `joint_Root` above
//!   `Hips`) is re-rooted first, so root motion, heading and posture are the body's.
//! - **Heading** ψ of a frame: the yaw of the body's lateral axis,
//!   `ψ = atan2(−l_z, l_x)` with `l = R_root · â` and `â` the right-to-left hip direction
//!   in the root's frame (`body::lateral_axis`: x̂ on ASF and CMU BVH, −ŷ on Bandai
//!   Namco, whose bones run along x). The lateral axis stays horizontal
//!   when the body bends forward or lies on its back, where the forward axis would not.
//! - **Heading-free pose**: the root rotation with the heading taken off,
//!   `R_yaw(ψ)⁻¹ · R_root`, and every other joint's local rotation as it is.
//!   Accelerometers in sensor frames cannot see the heading, so the base stores none.
//! - **Root motion** in the heading frame: height (m), horizontal velocity
//!   (`R_yaw(ψ_t)⁻¹ · (p_t − p_{t−1}) · rate`, m/s) and yaw rate
//!   (`(ψ_t − ψ_{t−1}) · rate`, rad/s): backward differences, so integrating them gives
//!   the root path back exactly.
//! - **Accelerations**: the virtual sensors of [`crate::sites`] on the motion resampled
//!   to the analysis rate (`fewimu_kinematics::simulate`: specific force in the sensor
//!   frame, m/s², central second differences).
//! - **Contacts**: per foot, `fewimu_kinematics::foot_contacts` (foot point low and
//!   still), unless the caller gives labels (annotations).

use crate::sites::{placements_with, trunk_axes, Setup, Site, SiteMap};
use crate::{kin, Error, Result};
use fewimu_contacts::FootState;
use fewimu_kinematics::body::{lateral_axis, pelvis_rooted, side_and_part, Side};
use fewimu_kinematics::{foot_contacts, resample, simulate, ContactParams, Foot, Gravity, Motion};
use nalgebra::{UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The analysis rate of the dissertation, Hz.
pub const ANALYSIS_RATE_HZ: f64 = 25.0;

/// Root channels per frame: height, forward/lateral velocity in the heading frame, yaw
/// rate.
pub const ROOT_CHANNELS: usize = 4;

/// One motion at the analysis rate.
#[derive(Debug, Clone, PartialEq)]
pub struct ClipFrames {
    /// The motion at the analysis rate (for the ground truth of an evaluation).
    pub motion: Motion,
    /// `frames × joints × 4` local rotations (`x, y, z, w`), the root's heading-free.
    pub rotations: Vec<f32>,
    /// `frames × 4`: root height (m), velocity x and z in the heading frame (m/s), yaw
    /// rate (rad/s).
    pub root: Vec<f32>,
    /// Heading per frame, radians.
    pub heading_rad: Vec<f32>,
    /// `frames × 15`: acceleration (m/s², sensor frame) at sites 1–5.
    pub acc_mps2: Vec<f32>,
    /// `frames × 2` contact flags (left, right).
    pub contacts: Vec<[bool; 2]>,
}

/// Heading of a root rotation: the yaw of the body's lateral axis `lateral` (in the
/// root's frame, `fewimu_kinematics::body::lateral_axis`; x for ASF and CMU BVH) — see the module docs.
pub fn heading_of(root: &UnitQuaternion<f64>, lateral: &Vector3<f64>) -> f64 {
    let l = root * lateral;
    (-l.z).atan2(l.x)
}

/// Rotation about the up axis (y) by `psi` radians.
pub fn yaw(psi: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::y_axis(), psi)
}

/// Wraps an angle to (−π, π].
pub fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let r = a.rem_euclid(t);
    if r > std::f64::consts::PI {
        r - t
    } else {
        r
    }
}

/// The feet of a skeleton for contact labels: per side, the joints whose part
/// (`fewimu_kinematics::body::side_and_part`) is a foot, ankle or toe — `lfoot`/`ltoes`,
/// `LeftFoot`/`LeftToeBase`, `Foot_L`/`Toes_L`, `foot.L`…
pub fn feet(motion: &Motion) -> [Foot; 2] {
    let mut left = Vec::new();
    let mut right = Vec::new();
    for (j, joint) in motion.skeleton.joints().iter().enumerate() {
        let (side, part) = side_and_part(&joint.name);
        if !(part.contains("foot") || part.contains("toe") || part == "ankle") {
            continue;
        }
        match side {
            Some(Side::Left) => left.push(j),
            Some(Side::Right) => right.push(j),
            None => {}
        }
    }
    [
        Foot {
            name: "left".into(),
            joints: left,
        },
        Foot {
            name: "right".into(),
            joints: right,
        },
    ]
}

impl ClipFrames {
    /// Resamples `motion` to `rate_hz` and computes every per-frame quantity; `labels`
    /// (`frames × 2` at the motion's own rate) replace the kinematic contacts.
    pub fn compute(
        name: &str,
        motion: &Motion,
        rate_hz: f64,
        labels: Option<&[[bool; 2]]>,
    ) -> Result<ClipFrames> {
        ClipFrames::compute_with(name, motion, rate_hz, labels, None)
    }

    /// As [`ClipFrames::compute`], with the sites of `sites` where it names them.
    pub fn compute_with(
        name: &str,
        motion: &Motion,
        rate_hz: f64,
        labels: Option<&[[bool; 2]]>,
        sites: Option<&SiteMap>,
    ) -> Result<ClipFrames> {
        if !(rate_hz.is_finite() && (5.0..=240.0).contains(&rate_hz)) {
            return Err(Error::OutOfRange {
                name: "rate_hz",
                value: rate_hz.to_string(),
                expected: "5 to 240 Hz (the dissertation uses 25)",
            });
        }
        if motion.frames() < 4 {
            return Err(Error::Base(format!(
                "{name}: {} frames; a clip needs at least 4",
                motion.frames()
            )));
        }
        let rooted = pelvis_rooted(motion).map_err(kin(name.to_owned()))?;
        let m = if (rooted.rate_hz - rate_hz).abs() < 1e-9 {
            rooted
        } else {
            resample(&rooted, rate_hz)
                .map_err(kin(format!("{name}: resampling to {rate_hz} Hz")))?
        };
        let frames = m.frames();
        if frames < 4 {
            return Err(Error::Base(format!(
                "{name}: {frames} frames at {rate_hz} Hz; a clip needs at least 4"
            )));
        }
        let n = m.skeleton.len();
        let placed = placements_with(&m.skeleton, name, sites)?;
        let sensors: Vec<_> = placed.iter().map(|p| p.sensor()).collect();
        let readings = simulate(&m, &sensors, Gravity::default())
            .map_err(kin(format!("{name}: virtual sensors")))?;
        let mut acc_mps2 = vec![0.0f32; frames * 15];
        for (s, r) in readings.iter().enumerate() {
            for f in 0..frames {
                acc_mps2[f * 15 + s * 3..f * 15 + s * 3 + 3]
                    .copy_from_slice(&r.acc_sensor_mps2[f * 3..f * 3 + 3]);
            }
        }
        let root_joint = 0;
        let lateral = lateral_axis(&m);
        let heading: Vec<f64> = (0..frames)
            .map(|f| heading_of(&m.rotation(f, root_joint), &lateral))
            .collect();
        let mut rotations = m.rotations.clone();
        for f in 0..frames {
            let q = yaw(heading[f]).inverse() * m.rotation(f, root_joint);
            let c = q.quaternion();
            rotations[f * n * 4..f * n * 4 + 4]
                .copy_from_slice(&[c.i as f32, c.j as f32, c.k as f32, c.w as f32]);
        }
        let pos: Vec<Vector3<f64>> = (0..frames).map(|f| m.translation(f, root_joint)).collect();
        let mut root = vec![0.0f32; frames * ROOT_CHANNELS];
        for f in 0..frames {
            // Backward differences (forward at the first frame), so that integrating
            // `p_t = p_{t−1} + R_yaw(ψ_t) · v_t / rate` and `ψ_t = ψ_{t−1} + ω_t / rate`
            // gives the clip's own root path back.
            let (a, b) = if f == 0 { (0, 1) } else { (f - 1, f) };
            let v = (pos[b] - pos[a]) * rate_hz;
            let vh = yaw(heading[f]).inverse() * v;
            let w = wrap(heading[b] - heading[a]) * rate_hz;
            root[f * 4..f * 4 + 4].copy_from_slice(&[
                pos[f].y as f32,
                vh.x as f32,
                vh.z as f32,
                w as f32,
            ]);
        }
        let contacts = match labels {
            Some(l) => resample_labels(l, motion.frames(), frames),
            None => {
                let c = foot_contacts(&m, &feet(&m), &ContactParams::default());
                c.on_ground.chunks_exact(2).map(|p| [p[0], p[1]]).collect()
            }
        };
        Ok(ClipFrames {
            motion: m,
            rotations,
            root,
            heading_rad: heading.iter().map(|&h| h as f32).collect(),
            acc_mps2,
            contacts,
        })
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.contacts.len()
    }
}

/// Labels at one frame count picked at another by nearest time.
fn resample_labels(labels: &[[bool; 2]], from: usize, to: usize) -> Vec<[bool; 2]> {
    (0..to)
        .map(|f| {
            let i = if to > 1 {
                ((f as f64) * (from.saturating_sub(1)) as f64 / (to - 1) as f64).round() as usize
            } else {
                0
            };
            labels
                .get(i.min(labels.len().saturating_sub(1)))
                .copied()
                .unwrap_or([false; 2])
        })
        .collect()
}

/// Additive sensor noise for simulated inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseModel {
    /// Noise density of the accelerometer, m/s²/√Hz (white, per axis).
    pub density_mps2_per_sqrt_hz: f64,
    /// Constant bias per axis, drawn once per sensor from N(0, σ_b), m/s².
    pub bias_sigma_mps2: f64,
    /// Seed of the generator.
    pub seed: u64,
}

impl NoiseModel {
    /// The Xsens MTx/MTw accelerometer of Table 4.3: noise density 0.002 m/s²/√Hz, and a
    /// bias stability of 0.02 m/s² used as the spread of a constant bias.
    pub fn xsens(seed: u64) -> NoiseModel {
        NoiseModel {
            density_mps2_per_sqrt_hz: 0.002,
            bias_sigma_mps2: 0.02,
            seed,
        }
    }

    /// Adds the noise to `frames × (3·sensors)` values sampled at `rate_hz`.
    pub fn apply(&self, values: &mut [f32], channels: usize, rate_hz: f64) {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(self.seed);
        let sigma = self.density_mps2_per_sqrt_hz * (rate_hz / 2.0).sqrt();
        let bias: Vec<f64> = (0..channels)
            .map(|_| gauss(&mut rng) * self.bias_sigma_mps2)
            .collect();
        for row in values.chunks_exact_mut(channels) {
            for (v, b) in row.iter_mut().zip(&bias) {
                *v += (b + gauss(&mut rng) * sigma) as f32;
            }
        }
    }
}

fn gauss(rng: &mut Xoshiro256PlusPlus) -> f64 {
    // Box–Muller; u1 in (0, 1].
    let u1: f64 = 1.0 - rng.gen::<f64>();
    let u2: f64 = rng.gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The input of one test motion for a setup.
#[derive(Debug, Clone, PartialEq)]
pub struct InputFrames {
    /// The setup the accelerations are for.
    pub setup: Setup,
    /// Analysis rate, Hz.
    pub rate_hz: f64,
    /// `frames × (3 · sites)`: acceleration per site of the setup, in setup order.
    pub acc_mps2: Vec<f32>,
    /// Contacts from the motion's labels (annotations or foot kinematics), all reliable.
    pub contacts_annotated: Vec<[FootState; 2]>,
    /// The ground truth at the analysis rate.
    pub truth: ClipFrames,
    /// The site map the input was simulated with, if any.
    pub sites: Option<SiteMap>,
}

impl InputFrames {
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.truth.frames()
    }

    /// The annotated contacts as GCCMR takes them: unreliable within `margin` frames of a
    /// foot's change of state ([`with_margin`]) and, when the setup has the trunk sensor,
    /// where the trunk is tilted more than `max_tilt_deg` from upright
    /// ([`upright_contacts`]). The defaults are [`CONTACT_MARGIN`] and [`MAX_TILT_DEG`].
    pub fn contacts_for_gccmr(
        &self,
        margin: usize,
        max_tilt_deg: Option<f64>,
    ) -> Vec<[FootState; 2]> {
        let c = with_margin(&self.contacts_annotated, margin);
        let trunk = self.setup.sites.iter().position(|s| *s == Site::LowerTrunk);
        match (max_tilt_deg, trunk) {
            (Some(tilt), Some(k)) => {
                let d = self.setup.dims();
                let acc: Vec<f32> = self
                    .acc_mps2
                    .chunks_exact(d)
                    .flat_map(|r| r[k * 3..k * 3 + 3].iter().copied())
                    .collect();
                let (up, _) = trunk_axes(&self.truth.motion.skeleton, self.sites.as_ref());
                let up = [up.x as f32, up.y as f32, up.z as f32];
                upright_contacts(&c, &acc, up, tilt, TILT_HALF_WINDOW)
            }
            _ => c,
        }
    }

    /// The accelerations of frame `f`.
    pub fn frame(&self, f: usize) -> &[f32] {
        let d = self.setup.dims();
        &self.acc_mps2[f * d..(f + 1) * d]
    }
}

/// Frames either side of a labelled contact change that GCCMR treats as unreliable (1).
pub const CONTACT_MARGIN: usize = 1;
/// Trunk tilt from upright beyond which contacts are unreliable, degrees (45).
pub const MAX_TILT_DEG: f64 = 45.0;
/// Half-width of the average the tilt is taken over, frames (6: ± 0.24 s at 25 Hz).
pub const TILT_HALF_WINDOW: usize = 6;

/// Contact states with every frame within `margin` frames of a foot's change of state
/// marked unreliable: the labels of a transition are the least certain.
pub fn with_margin(states: &[[FootState; 2]], margin: usize) -> Vec<[FootState; 2]> {
    let mut out = states.to_vec();
    if margin == 0 {
        return out;
    }
    for foot in 0..2 {
        for f in 1..states.len() {
            if states[f][foot] != states[f - 1][foot] {
                let (a, b) = (f.saturating_sub(margin), (f + margin).min(states.len()));
                for s in &mut out[a..b] {
                    s[foot] = FootState::Unreliable;
                }
            }
        }
    }
    out
}

/// Simulates the sensors of `setup` on a test motion: virtual accelerations at the
/// analysis rate (plus `noise`), and its contacts from `labels` or foot kinematics.
pub fn simulate_input(
    name: &str,
    motion: &Motion,
    setup: &Setup,
    rate_hz: f64,
    labels: Option<&[[bool; 2]]>,
    noise: Option<NoiseModel>,
) -> Result<InputFrames> {
    simulate_input_with(name, motion, setup, rate_hz, labels, noise, None)
}

/// As [`simulate_input`], with the sites of `sites` where it names them (a base's own
/// map: `KnowledgeBase::sites`).
pub fn simulate_input_with(
    name: &str,
    motion: &Motion,
    setup: &Setup,
    rate_hz: f64,
    labels: Option<&[[bool; 2]]>,
    noise: Option<NoiseModel>,
    sites: Option<&SiteMap>,
) -> Result<InputFrames> {
    let truth = ClipFrames::compute_with(name, motion, rate_hz, labels, sites)?;
    let frames = truth.frames();
    let d = setup.dims();
    let mut acc = vec![0.0f32; frames * d];
    for f in 0..frames {
        for (k, s) in setup.sites.iter().enumerate() {
            let i = f * 15 + s.index() * 3;
            acc[f * d + k * 3..f * d + k * 3 + 3].copy_from_slice(&truth.acc_mps2[i..i + 3]);
        }
    }
    if let Some(n) = noise {
        n.apply(&mut acc, d, rate_hz);
    }
    let contacts_annotated = truth
        .contacts
        .iter()
        .map(|c| {
            c.map(|on| {
                if on {
                    FootState::Contact
                } else {
                    FootState::NoContact
                }
            })
        })
        .collect();
    Ok(InputFrames {
        setup: setup.clone(),
        rate_hz,
        acc_mps2: acc,
        contacts_annotated,
        truth,
        sites: sites.cloned(),
    })
}

/// Contacts estimated from the motion's lower-trunk sensor by the contacts crate's gait
/// detector (run at the motion's own rate, the trunk sensor's forward axis from
/// [`crate::sites::trunk_axes`]), picked at the analysis frames by nearest time. A motion the detector refuses
/// (shorter than 3 s, say) gets every frame unreliable; the reason comes back too.
pub fn estimate_contacts(
    name: &str,
    motion: &Motion,
    analysis_frames: usize,
    sites: Option<&SiteMap>,
) -> Result<(Vec<[FootState; 2]>, Option<String>)> {
    let trunk = Site::LowerTrunk.placement_with(&motion.skeleton, name, sites)?;
    let r = simulate(motion, &[trunk.sensor()], Gravity::default())
        .map_err(kin(format!("{name}: virtual trunk sensor")))?;
    let r = &r[0];
    let unreliable = vec![[FootState::Unreliable; 2]; analysis_frames];
    let imu = match fewimu_contacts::TrunkImu::new(
        motion.rate_hz,
        &r.acc_sensor_mps2,
        &r.gyr_sensor_rads,
    ) {
        Ok(i) => i,
        Err(e) => return Ok((unreliable, Some(e.to_string()))),
    };
    let (_, forward) = trunk_axes(&motion.skeleton, sites);
    let params = fewimu_contacts::gait::GaitParams {
        forward_axis: [forward.x as f32, forward.y as f32, forward.z as f32],
        ..Default::default()
    };
    let c = match fewimu_contacts::gait::detect(&imu, &params) {
        Ok(c) => c,
        Err(e) => return Ok((unreliable, Some(e.to_string()))),
    };
    let (left, right) = (
        c.of(fewimu_contacts::Foot::Left),
        c.of(fewimu_contacts::Foot::Right),
    );
    let from = left.len();
    let out = (0..analysis_frames)
        .map(|f| {
            let i = if analysis_frames > 1 {
                ((f as f64) * from.saturating_sub(1) as f64 / (analysis_frames - 1) as f64).round()
                    as usize
            } else {
                0
            };
            let i = i.min(from.saturating_sub(1));
            [
                left.get(i).copied().unwrap_or(FootState::Unreliable),
                right.get(i).copied().unwrap_or(FootState::Unreliable),
            ]
        })
        .collect();
    Ok((out, None))
}

/// Marks contacts unreliable where the lower trunk is tilted more than `max_tilt_deg`
/// from upright (lying down, bending to the floor): foot contacts say little about a
/// body that does not stand on its feet. The tilt comes from the trunk sensor's own
/// readings (`frames × 3`, m/s², sensor frame; `up` the sensor axis that points up when
/// the subject stands — [`crate::sites::trunk_axes`]: `+y` for the ASF/BVH trunk frame),
/// averaged over ± `half_window`
/// frames so that the motion's own accelerations average out.
pub fn upright_contacts(
    contacts: &[[FootState; 2]],
    trunk_acc_mps2: &[f32],
    up: [f32; 3],
    max_tilt_deg: f64,
    half_window: usize,
) -> Vec<[FootState; 2]> {
    let frames = contacts.len().min(trunk_acc_mps2.len() / 3);
    let cos_max = max_tilt_deg.to_radians().cos();
    let mut out = contacts.to_vec();
    for (f, c) in out.iter_mut().enumerate().take(frames) {
        let (a, b) = (
            f.saturating_sub(half_window),
            (f + half_window + 1).min(frames),
        );
        let mut m = [0.0f64; 3];
        for row in trunk_acc_mps2[a * 3..b * 3].chunks_exact(3) {
            for k in 0..3 {
                m[k] += f64::from(row[k]);
            }
        }
        let norm = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
        let cos = if norm > 0.0 {
            (m[0] * f64::from(up[0]) + m[1] * f64::from(up[1]) + m[2] * f64::from(up[2])) / norm
        } else {
            1.0
        };
        if cos < cos_max {
            *c = [FootState::Unreliable; 2];
        }
    }
    out
}
