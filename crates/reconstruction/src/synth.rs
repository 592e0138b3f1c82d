//! Pose synthesis by energy minimisation (dissertation §3.4.3, Eq. 3.8):
//!
//! `q_t = argmin  w_pose·E_pose + w_motion·E_motion + w_smooth·E_smooth + w_control·E_control`
//!
//! in a **local space** of the I candidate poses of the frame:
//!
//! - The pose vector `x` (D = 3 + 3·joints): root height (m), root velocity x and z in
//!   the heading frame (m/s), then per joint the rotation vector of `q_ref⁻¹ · q_j`
//!   (radians) about the best candidate `q_ref`. The heading advances by the candidates'
//!   mean yaw rate; it is not optimised (accelerometers cannot see it).
//! - The local model: the candidates' weighted mean `μ` and principal directions `U` with
//!   variances `λ` (weights `∝ 1 / path cost`), keeping components up to 95 % of the
//!   variance, at most 16; `x = μ + U·α` and the unknowns are `α`.
//! - `E_pose = Σ α_k² / λ_k` — the pose prior: a Gaussian of the candidates.
//! - `E_motion = ‖x − (x_{t−1} + Δ̄)‖²` — the motion prior: the change from the previous
//!   output follows the candidates' own change from their previous frame, `Δ̄` (weighted
//!   mean of `v_i(t) − v_i(t−1)` in their clips).
//! - `E_smooth = ‖x − 2·x_{t−1} + x_{t−2}‖²` — no jumps in the second difference.
//! - `E_control` — the synthesised motion's accelerations at the setup's sensors
//!   against the measured ones, in two parts:
//!   - *tilt* (`tilt_share`, 1): `‖R_s,t⁻¹(l − g) − a_s,t‖²`, this frame's sensor
//!     orientation against gravity, with the linear part `l` the second difference of the
//!     last three output frames (one frame behind);
//!   - *exact stencil* (`linear_share`, 0 by default): `‖R_s,t−1⁻¹((p_s,t − 2p_s,t−1 +
//!     p_s,t−2)·rate² − g) − a_s,t−1‖²`, the previous frame's measurement against the
//!     same central difference the sensor simulation uses, which the new pose completes.
//!     On the shared data it made every setup worse (docs/reconstruction.md), so it is off
//!     unless asked for.
//!
//! Gauss–Newton with Levenberg–Marquardt damping (nalgebra's Cholesky), Jacobians by
//! forward differences, at most `iterations` steps (8). Weights and why they are what
//! they are: `docs/reconstruction.md`.

use crate::clip::{yaw, ROOT_CHANNELS};
use crate::kb::KnowledgeBase;
use crate::sites::{Setup, SiteMap, SitePlacement};
use crate::{Error, Result};
use fewimu_kinematics::Skeleton;
use nalgebra::{DMatrix, DVector, UnitQuaternion, Vector3};

/// Weights of the energy terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynthesisWeights {
    /// Pose prior (per unit of candidate standard deviation).
    pub pose: f64,
    /// Motion prior (per radian, metre or m/s).
    pub motion: f64,
    /// Smoothness (per radian of second difference).
    pub smooth: f64,
    /// Control (per m/s² of acceleration error).
    pub control: f64,
}

impl Default for SynthesisWeights {
    fn default() -> Self {
        Self {
            pose: 1.0,
            motion: 4.0,
            smooth: 1.0,
            control: 0.003,
        }
    }
}

/// Parameters of the solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynthParams {
    /// Energy weights.
    pub weights: SynthesisWeights,
    /// Most Gauss–Newton steps per frame (8).
    pub iterations: usize,
    /// Most principal components of the local model (16).
    pub max_components: usize,
    /// Share of the candidates' variance the kept components explain (0.95).
    pub variance_kept: f64,
    /// Width of the candidate weights relative to the best path cost:
    /// `w_i = exp(−(s_i − s_1) / (kernel · s_1))`, so a candidate `kernel` times dearer
    /// than the best weighs `1/e` of it (0.1).
    pub kernel: f64,
    /// Weight of this frame's tilt residual relative to the exact one of the previous
    /// frame (1).
    pub tilt_share: f64,
    /// Weight of the previous frame's exact-stencil residual (0: on the shared data it
    /// made every setup worse, see docs/reconstruction.md).
    pub linear_share: f64,
}

impl Default for SynthParams {
    fn default() -> Self {
        Self {
            weights: SynthesisWeights::default(),
            iterations: 8,
            max_components: 16,
            variance_kept: 0.95,
            kernel: 0.1,
            tilt_share: 1.0,
            linear_share: 0.0,
        }
    }
}

/// One synthesised frame.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthPose {
    /// Root position in the reconstruction's world, metres.
    pub root_m: Vector3<f64>,
    /// Heading, radians.
    pub heading_rad: f64,
    /// Local rotations (the root's includes the heading).
    pub rotations: Vec<UnitQuaternion<f64>>,
    /// Root velocity x, z in the heading frame, m/s (part of the pose vector).
    pub velocity_h: [f64; 2],
    /// Sensor positions (setup order), world, metres.
    sensor_m: Vec<Vector3<f64>>,
    /// Sensor orientations (setup order), world.
    sensor_rot: Vec<UnitQuaternion<f64>>,
    /// The measured accelerations of this frame.
    measured: Vec<f64>,
    /// Energy at the solution.
    pub energy: f64,
    /// Components of the local model.
    pub components: usize,
}

/// The synthesis state between frames.
#[derive(Debug, Clone)]
pub struct Synthesizer {
    parents: Vec<Option<usize>>,
    offsets: Vec<Vector3<f64>>,
    sensors: Vec<SitePlacement>,
    rate_hz: f64,
    params: SynthParams,
    history: Vec<SynthPose>,
}

const G: f64 = 9.806_65;

/// A candidate for [`Synthesizer::solve`]: a base frame and its path cost.
pub type Candidate = (u32, f32);

impl Synthesizer {
    /// A synthesiser that poses `skeleton` (the base's joint layout) with the sensors of
    /// `setup`, at `rate_hz`.
    pub fn new(
        skeleton: &Skeleton,
        setup: &Setup,
        rate_hz: f64,
        params: SynthParams,
        sites: Option<&SiteMap>,
    ) -> Result<Self> {
        if params.iterations > 100
            || params.max_components == 0
            || !(0.0..=1.0).contains(&params.variance_kept)
        {
            return Err(Error::OutOfRange {
                name: "synthesis parameters",
                value: format!("{params:?}"),
                expected: "iterations ≤ 100, max_components ≥ 1, variance_kept in 0–1",
            });
        }
        let w = params.weights;
        if [w.pose, w.motion, w.smooth, w.control]
            .iter()
            .any(|v| !(v.is_finite() && *v >= 0.0))
        {
            return Err(Error::OutOfRange {
                name: "energy weights",
                value: format!("{w:?}"),
                expected: "finite and ≥ 0",
            });
        }
        let sensors = setup
            .sites
            .iter()
            .map(|s| s.placement_with(skeleton, "output skeleton", sites))
            .collect::<Result<Vec<_>>>()?;
        Ok(Synthesizer {
            parents: skeleton.joints().iter().map(|j| j.parent).collect(),
            offsets: skeleton
                .joints()
                .iter()
                .map(|j| j.offset_in_parent_m)
                .collect(),
            sensors,
            rate_hz,
            params,
            history: Vec::new(),
        })
    }

    /// Forgets the previous frames.
    pub fn reset(&mut self) {
        self.history.clear();
    }

    fn joints(&self) -> usize {
        self.parents.len()
    }

    /// Candidate pose vector of base frame `f` about `q_ref`.
    fn vector_of(
        &self,
        kb: &KnowledgeBase,
        f: usize,
        q_ref: &[UnitQuaternion<f64>],
        out: &mut [f64],
    ) {
        let r = kb.root(f);
        out[0] = f64::from(r[0]);
        out[1] = f64::from(r[1]);
        out[2] = f64::from(r[2]);
        for (j, q0) in q_ref.iter().enumerate() {
            let v = (q0.inverse() * kb.rotation(f, j)).scaled_axis();
            out[3 + 3 * j..6 + 3 * j].copy_from_slice(&[v.x, v.y, v.z]);
        }
    }

    fn vector_of_pose(&self, p: &SynthPose, q_ref: &[UnitQuaternion<f64>], out: &mut [f64]) {
        out[0] = p.root_m.y;
        out[1] = p.velocity_h[0];
        out[2] = p.velocity_h[1];
        for (j, q0) in q_ref.iter().enumerate() {
            let q = if j == 0 {
                yaw(p.heading_rad).inverse() * p.rotations[0]
            } else {
                p.rotations[j]
            };
            let v = (q0.inverse() * q).scaled_axis();
            out[3 + 3 * j..6 + 3 * j].copy_from_slice(&[v.x, v.y, v.z]);
        }
    }

    /// Pose of vector `x`: rotations, root, sensor positions and orientations.
    fn pose_of(
        &self,
        x: &[f64],
        q_ref: &[UnitQuaternion<f64>],
        heading: f64,
    ) -> (SynthPose, Vec<UnitQuaternion<f64>>) {
        let n = self.joints();
        let mut rotations = Vec::with_capacity(n);
        for (j, q0) in q_ref.iter().enumerate() {
            let v = Vector3::new(x[3 + 3 * j], x[4 + 3 * j], x[5 + 3 * j]);
            let q = q0 * UnitQuaternion::from_scaled_axis(v);
            rotations.push(if j == 0 { yaw(heading) * q } else { q });
        }
        let step = yaw(heading) * Vector3::new(x[1], 0.0, x[2]) / self.rate_hz;
        let mut root_m = match self.history.last() {
            Some(p) => p.root_m + step,
            None => Vector3::zeros(),
        };
        root_m.y = x[0];
        let mut pos = vec![Vector3::zeros(); n];
        let mut rot = vec![UnitQuaternion::identity(); n];
        for j in 0..n {
            match self.parents[j] {
                None => {
                    pos[j] = root_m;
                    rot[j] = rotations[j];
                }
                Some(p) => {
                    pos[j] = pos[p] + rot[p] * self.offsets[j];
                    rot[j] = rot[p] * rotations[j];
                }
            }
        }
        let sensor_m = self
            .sensors
            .iter()
            .map(|s| pos[s.joint] + rot[s.joint] * s.offset_in_joint_m)
            .collect();
        let sensor_rot: Vec<UnitQuaternion<f64>> =
            self.sensors.iter().map(|s| rot[s.joint]).collect();
        (
            SynthPose {
                root_m,
                heading_rad: heading,
                rotations,
                velocity_h: [x[1], x[2]],
                sensor_m,
                sensor_rot: sensor_rot.clone(),
                measured: Vec::new(),
                energy: 0.0,
                components: 0,
            },
            sensor_rot,
        )
    }

    /// The principal components `(variance, direction)` of the candidates' vectors `v`
    /// (rows of `mu.len()`) weighted by `w` around their mean `mu`, strongest first, as
    /// many as the parameters keep.
    fn local_pca(&self, v: &[f64], w: &[f64], mu: &[f64]) -> Vec<(f64, DVector<f64>)> {
        let (c, d_full) = (w.len(), mu.len());
        let x = DMatrix::from_fn(c, d_full, |i, k| w[i].sqrt() * (v[i * d_full + k] - mu[k]));
        let gram = &x * x.transpose();
        let eig = gram.symmetric_eigen();
        let mut order: Vec<usize> = (0..c).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
        let total: f64 = eig.eigenvalues.iter().filter(|l| **l > 0.0).sum();
        let mut comps: Vec<(f64, DVector<f64>)> = Vec::new();
        let mut kept = 0.0;
        for &k in &order {
            let lambda = eig.eigenvalues[k];
            if comps.len() >= self.params.max_components
                || lambda <= 1e-12
                || (total > 0.0 && kept / total >= self.params.variance_kept)
            {
                break;
            }
            let u = x.transpose() * eig.eigenvectors.column(k) / lambda.sqrt();
            comps.push((lambda, u));
            kept += lambda;
        }
        comps
    }

    /// Synthesises the frame from `candidates` (cheapest first) and the measured
    /// accelerations `acc_mps2` (3 per setup sensor). `scale` is the best candidate's
    /// path cost without the padding of missing frames: the kernel's width is relative
    /// to it.
    pub fn solve(
        &mut self,
        kb: &KnowledgeBase,
        candidates: &[Candidate],
        scale: f32,
        acc_mps2: &[f32],
    ) -> Result<SynthPose> {
        let n = self.joints();
        let d_full = 3 + 3 * n;
        let Some(&(best, _)) = candidates.first() else {
            return Err(Error::Base("no candidate poses for the frame".into()));
        };
        let q_ref: Vec<UnitQuaternion<f64>> =
            (0..n).map(|j| kb.rotation(best as usize, j)).collect();
        // Candidate vectors, weights, the change from each one's previous frame.
        let c = candidates.len();
        let mut v = vec![0.0; c * d_full];
        let mut wsum = 0.0;
        let mut w = Vec::with_capacity(c);
        let mut yaw_rate = 0.0;
        let mut delta = vec![0.0; d_full];
        let mut prev_v = vec![0.0; d_full];
        let s1 = f64::from(candidates[0].1);
        let width = (self.params.kernel * f64::from(scale)).max(1e-6);
        for (i, &(f, cost)) in candidates.iter().enumerate() {
            let wi = if self.params.kernel > 0.0 {
                (-(f64::from(cost) - s1) / width).exp()
            } else {
                1.0 / (f64::from(cost) + 1e-3)
            };
            w.push(wi);
            wsum += wi;
            self.vector_of(kb, f as usize, &q_ref, &mut v[i * d_full..(i + 1) * d_full]);
            yaw_rate += wi * f64::from(kb.root(f as usize)[ROOT_CHANNELS - 1]);
            if let Some(pf) = kb.previous_in_clip(f as usize) {
                self.vector_of(kb, pf, &q_ref, &mut prev_v);
                for k in 0..d_full {
                    delta[k] += wi * (v[i * d_full + k] - prev_v[k]);
                }
            }
        }
        for wi in &mut w {
            *wi /= wsum;
        }
        yaw_rate /= wsum;
        delta.iter_mut().for_each(|x| *x /= wsum);
        let mut mu = vec![0.0; d_full];
        for i in 0..c {
            for k in 0..d_full {
                mu[k] += w[i] * v[i * d_full + k];
            }
        }
        // Local PCA through the c × c Gram matrix of the weighted, centred vectors.
        let comps = self.local_pca(&v, &w, &mu);
        let dims = comps.len();
        let heading = match self.history.last() {
            Some(p) => p.heading_rad + yaw_rate / self.rate_hz,
            None => 0.0,
        };
        // Previous outputs in this frame's tangent space.
        let h = self.history.len();
        let mut prev1 = vec![0.0; d_full];
        let mut prev2 = vec![0.0; d_full];
        if h >= 1 {
            self.vector_of_pose(&self.history[h - 1], &q_ref, &mut prev1);
        }
        if h >= 2 {
            self.vector_of_pose(&self.history[h - 2], &q_ref, &mut prev2);
        }
        let wt = self.params.weights;
        let rate2 = self.rate_hz * self.rate_hz;
        let g_world = Vector3::new(0.0, -G, 0.0);
        let mut xbuf = vec![0.0; d_full];
        let mut residuals = |alpha: &[f64], out: &mut Vec<f64>| -> SynthPose {
            out.clear();
            xbuf.copy_from_slice(&mu);
            for (a, (_, u)) in alpha.iter().zip(&comps) {
                for k in 0..d_full {
                    xbuf[k] += a * u[k];
                }
            }
            for (a, (lambda, _)) in alpha.iter().zip(&comps) {
                out.push(wt.pose.sqrt() * a / lambda.sqrt());
            }
            if h >= 1 {
                let s = wt.motion.sqrt();
                out.extend((0..d_full).map(|k| s * (xbuf[k] - prev1[k] - delta[k])));
            }
            if h >= 2 {
                let s = wt.smooth.sqrt();
                out.extend((0..d_full).map(|k| s * (xbuf[k] - 2.0 * prev1[k] + prev2[k])));
            }
            let (pose, sensor_rot) = self.pose_of(&xbuf, &q_ref, heading);
            let s = wt.control.sqrt();
            for (k, r) in sensor_rot.iter().enumerate() {
                if h >= 2 && self.params.linear_share > 0.0 {
                    // The measurement of t−1 is the central difference around t−1: the
                    // new position completes its stencil exactly.
                    let prev = &self.history[h - 1];
                    let lin = (pose.sensor_m[k] - 2.0 * prev.sensor_m[k]
                        + self.history[h - 2].sensor_m[k])
                        * rate2;
                    let a_hat = prev.sensor_rot[k].inverse() * (lin - g_world);
                    let s_lin = s * self.params.linear_share.sqrt();
                    for (axis, value) in a_hat.iter().enumerate() {
                        out.push(s_lin * (value - prev.measured[k * 3 + axis]));
                    }
                }
                // This frame's measurement: the sensor's tilt against gravity, with the
                // linear part as last known (one frame behind), down-weighted.
                let lin = if h >= 3 {
                    let (a, b, c) = (
                        &self.history[h - 1],
                        &self.history[h - 2],
                        &self.history[h - 3],
                    );
                    (a.sensor_m[k] - 2.0 * b.sensor_m[k] + c.sensor_m[k]) * rate2
                } else {
                    Vector3::zeros()
                };
                let a_hat = r.inverse() * (lin - g_world);
                let s_tilt = s * self.params.tilt_share.sqrt();
                for (axis, value) in a_hat.iter().enumerate() {
                    out.push(s_tilt * (value - f64::from(acc_mps2[k * 3 + axis])));
                }
            }
            pose
        };
        let lambdas: Vec<f64> = comps.iter().map(|(l, _)| *l).collect();
        let (mut pose, energy) = minimise(&mut residuals, &lambdas, self.params.iterations);
        pose.energy = energy;
        pose.components = dims;
        pose.measured = acc_mps2.iter().map(|&v| f64::from(v)).collect();
        if self.history.len() == 3 {
            self.history.remove(0);
        }
        self.history.push(pose.clone());
        Ok(pose)
    }
}

/// Damped Gauss–Newton (Levenberg–Marquardt) on the coefficients of the components whose
/// variances are `lambdas`, from zero: at most `iterations` steps, each trying up to six
/// dampings. Gives the best pose and its energy (the sum of squared residuals).
fn minimise(
    residuals: &mut dyn FnMut(&[f64], &mut Vec<f64>) -> SynthPose,
    lambdas: &[f64],
    iterations: usize,
) -> (SynthPose, f64) {
    let dims = lambdas.len();
    let mut alpha = vec![0.0; dims];
    let mut r0 = Vec::new();
    let mut pose = residuals(&alpha, &mut r0);
    let mut energy: f64 = r0.iter().map(|v| v * v).sum();
    let mut damping = 1e-3;
    let mut r1 = Vec::new();
    let mut trial = vec![0.0; dims];
    for _ in 0..iterations {
        if dims == 0 {
            break;
        }
        let m = r0.len();
        let mut jac = DMatrix::zeros(m, dims);
        for k in 0..dims {
            let step = 1e-4 * lambdas[k].sqrt().max(1e-3);
            trial.copy_from_slice(&alpha);
            trial[k] += step;
            residuals(&trial, &mut r1);
            for i in 0..m {
                jac[(i, k)] = (r1[i] - r0[i]) / step;
            }
        }
        let jt = jac.transpose();
        let jtj = &jt * &jac;
        let g = &jt * DVector::from_column_slice(&r0);
        let mut improved = false;
        for _ in 0..6 {
            let mut a = jtj.clone();
            for k in 0..dims {
                a[(k, k)] += damping * (1.0 + jtj[(k, k)]);
            }
            let Some(chol) = a.cholesky() else {
                damping *= 10.0;
                continue;
            };
            let dx = chol.solve(&(-&g));
            for k in 0..dims {
                trial[k] = alpha[k] + dx[k];
            }
            let p = residuals(&trial, &mut r1);
            let e: f64 = r1.iter().map(|v| v * v).sum();
            if e < energy {
                alpha.copy_from_slice(&trial);
                std::mem::swap(&mut r0, &mut r1);
                let gain = energy - e;
                energy = e;
                pose = p;
                damping = (damping * 0.3).max(1e-9);
                improved = gain > 1e-10 * energy.max(1.0);
                break;
            }
            damping *= 10.0;
        }
        if !improved {
            break;
        }
    }
    (pose, energy)
}

/// Checks that a skeleton fits the base and has every site of `setup`.
pub fn check_output_skeleton(kb: &KnowledgeBase, skeleton: &Skeleton, setup: &Setup) -> Result<()> {
    kb.check_skeleton("output skeleton", skeleton)?;
    for s in &setup.sites {
        s.placement_with(skeleton, "output skeleton", kb.sites())?;
    }
    Ok(())
}
