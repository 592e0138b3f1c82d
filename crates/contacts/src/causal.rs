//! The causal step detector: every frame's contact states are final a fixed, short time
//! after the frame ([`CausalParams::latency_s`], 0.24 s at 100 Hz with the defaults), so
//! a live reconstruction can use them while the person moves.
//!
//! It is one sample-by-sample pipeline ([`CausalDetector::push`]); the batch form
//! [`detect_causal`] pushes a whole recording through it, so the two give the same
//! result by construction (and a test checks it with random chunk sizes).
//!
//! # Initial contacts
//!
//! As in [`crate::gait`]: the score is the vertical acceleration's slope minus the
//! forward acceleration's, each divided by its RMS — here over the `norm_back_s` *before*
//! the sample only. The slopes come from a Gaussian (σ = `smooth_sigma_s`) cut at
//! ±`smooth_radius_s`, which is the first part of the latency. A contact is a sample with
//! a score ≥ `peak_threshold`, the largest from `min_step_s` before it to `peak_ahead_s`
//! after it (the second part), and at least `min_step_s` after the previous contact.
//!
//! # Final contacts (toe-off)
//!
//! After the strike the trunk is braked — its forward acceleration falls — until the
//! trailing foot pushes off and leaves the ground: the final contact is the first local
//! minimum of the (smoothed) forward acceleration from `fc_min_s` to `fc_max_s` after
//! the strike. (Chosen among seven candidates on the development split, Voisard
//! subjects 1–5; see `docs/contacts.md`.) Where no minimum is found, the window's end
//! is taken. With
//! [`FinalContact::Share`] the other foot leaves the ground after a fixed share of the
//! previous step instead (the offline detector's rule).
//!
//! # Left or right
//!
//! A step's foot is decided when its contact is found, from the cues of the steps before
//! it in the bout (each cue as in [`crate::gait`], with a trailing high-pass) — steps
//! alternate, so their alternating sum votes — and the step's own first part, weighted
//! by `own_weight`. Decisions are never revised.
//!
//! # States
//!
//! A frame belongs to the last step whose contact is at or before it, for at most
//! `step_overrun` × the step before it (or `max_step_s` at a bout's first step). In it
//! the striking foot is on the ground, the other foot until its final contact. Frames in
//! no step are unreliable, except standing still (the acceleration's magnitude varying
//! by less than `still_threshold_mps2` over the last `still_window_s`): both feet down.

use std::collections::VecDeque;

use crate::error::{Error, Result};
use crate::filters::BLOCK;
use crate::states::{Contacts, Foot, FootState, Step};
use crate::stream::StreamUpdate;
use crate::trunk::{body_axes, dot, norm3, TrunkImu};

/// How the end of double support is found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FinalContact {
    /// Detected from the trunk's forward acceleration (the default).
    Detect,
    /// Assumed: the other foot leaves the ground after this share of the previous step.
    Share(f64),
}

/// Parameters of the causal detector; the defaults are the tuned values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CausalParams {
    /// Sensor-frame axis pointing roughly forward (as [`crate::GaitParams::forward_axis`]).
    pub forward_axis: [f32; 3],
    /// Trailing window that estimates the vertical, s (2).
    pub gravity_window_s: f64,
    /// Gaussian smoothing of the accelerations, s (0.05).
    pub smooth_sigma_s: f64,
    /// Reach of the smoothing kernel on each side, s (0.1): part of the latency.
    pub smooth_radius_s: f64,
    /// RMS normalisation of the slopes over this long before the sample, s (3).
    pub norm_back_s: f64,
    /// Score threshold of an initial contact (0.5).
    pub peak_threshold: f64,
    /// Floor of the slopes' RMS, m/s³ (2).
    pub min_rms_mps3: f64,
    /// Shortest step, s (0.3).
    pub min_step_s: f64,
    /// How far after a contact its score must stay lower, s (0.12): part of the latency.
    pub peak_ahead_s: f64,
    /// Longest step, s: contacts further apart start a new bout (1.5).
    pub max_step_s: f64,
    /// Trailing high-pass of the sway cues: this long a mean is removed, s (1.1).
    pub sway_window_s: f64,
    /// Weight of the roll rate against the lateral acceleration in the cue (1).
    pub roll_weight: f64,
    /// Steps before each step that vote on its foot (6).
    pub vote_back: usize,
    /// Weight of the step's own first part in the vote (1).
    pub own_weight: f64,
    /// The step's own first part lasts this long; its foot is decided at its end, so it
    /// bounds the latency from below, s (0.23).
    pub own_window_s: f64,
    /// Final contacts detected or assumed.
    pub final_contact: FinalContact,
    /// The final contact's search window after the strike: from, s (0.04).
    pub fc_min_s: f64,
    /// … to, s (0.3).
    pub fc_max_s: f64,
    /// A step lasts at most this many times the step before it (1.6).
    pub step_overrun: f64,
    /// Standing still: the acceleration magnitude's standard deviation below this, m/s²
    /// (0.2) …
    pub still_threshold_mps2: f64,
    /// … over this long a trailing window, s (1).
    pub still_window_s: f64,
}

impl Default for CausalParams {
    fn default() -> Self {
        Self {
            forward_axis: [0.0, 0.0, 1.0],
            gravity_window_s: 2.0,
            smooth_sigma_s: 0.05,
            smooth_radius_s: 0.1,
            norm_back_s: 3.0,
            peak_threshold: 0.5,
            min_rms_mps3: 2.0,
            min_step_s: 0.3,
            peak_ahead_s: 0.12,
            max_step_s: 1.5,
            sway_window_s: 1.1,
            roll_weight: 1.0,
            vote_back: 6,
            own_weight: 1.0,
            own_window_s: 0.23,
            final_contact: FinalContact::Detect,
            fc_min_s: 0.04,
            fc_max_s: 0.3,
            step_overrun: 1.6,
            still_threshold_mps2: 0.2,
            still_window_s: 1.0,
        }
    }
}

impl CausalParams {
    /// Checks every parameter.
    pub fn check(&self) -> Result<()> {
        let bad = crate::check::out_of_range;
        crate::check::forward_axis(self.forward_axis)?;
        crate::check::positive(&[
            ("gravity_window_s", self.gravity_window_s),
            ("smooth_sigma_s", self.smooth_sigma_s),
            ("norm_back_s", self.norm_back_s),
            ("min_step_s", self.min_step_s),
            ("max_step_s", self.max_step_s),
            ("sway_window_s", self.sway_window_s),
            ("still_window_s", self.still_window_s),
            ("still_threshold_mps2", self.still_threshold_mps2),
            ("min_rms_mps3", self.min_rms_mps3),
            ("fc_max_s", self.fc_max_s),
            ("step_overrun", self.step_overrun),
        ])?;
        for (name, v) in [
            ("smooth_radius_s", self.smooth_radius_s),
            ("peak_ahead_s", self.peak_ahead_s),
            ("fc_min_s", self.fc_min_s),
            ("own_window_s", self.own_window_s),
        ] {
            if !(v.is_finite() && (0.0..=2.0).contains(&v)) {
                return bad(name, v, "0 to 2 s");
            }
        }
        if self.max_step_s <= self.min_step_s {
            return bad("max_step_s", self.max_step_s, "longer than min_step_s");
        }
        if self.fc_max_s <= self.fc_min_s {
            return bad("fc_max_s", self.fc_max_s, "later than fc_min_s");
        }
        if !self.peak_threshold.is_finite() {
            return bad("peak_threshold", self.peak_threshold, "a finite score");
        }
        for (name, v) in [
            ("roll_weight", self.roll_weight),
            ("own_weight", self.own_weight),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, v, "a finite weight ≥ 0");
            }
        }
        if let FinalContact::Share(s) = self.final_contact {
            if !(0.0..1.0).contains(&s) {
                return bad("final_contact share", s, "a share from 0 to below 1");
            }
        }
        Ok(())
    }

    /// The latency at `rate_hz`: a frame's states are final once this much later input
    /// has arrived, s. The smoothing's reach, one sample for the slope, and the peak test's
    /// look ahead.
    pub fn latency_s(&self, rate_hz: f64) -> f64 {
        Delays::new(self, rate_hz).latency as f64 / rate_hz
    }
}

/// The pipeline's reaches, in samples.
#[derive(Debug, Clone, Copy)]
struct Delays {
    /// Smoothing radius.
    radius: usize,
    /// Peak test ahead.
    ahead: usize,
    /// Peak test behind, and the refractory time.
    back: usize,
    /// The step's own first part.
    own: usize,
    /// Frames become final this many samples late.
    latency: usize,
}

impl Delays {
    fn new(p: &CausalParams, rate_hz: f64) -> Self {
        let s = |x: f64| (x * rate_hz).round() as usize;
        let radius = s(p.smooth_radius_s);
        let ahead = s(p.peak_ahead_s);
        // A contact at k is known once the score at k + ahead is, which needs the
        // smoothed signal one sample further (the central slope).
        let own = s(p.own_window_s).max(1);
        let latency = (radius + 1 + ahead).max(own);
        Self {
            radius,
            ahead,
            own,
            back: s(p.min_step_s).max(1),
            latency,
        }
    }
}

/// A trailing-window mean, pushed one value at a time; the sum is recomputed exactly
/// every [`BLOCK`] values so it does not drift on endless streams.
#[derive(Debug, Clone)]
struct Trailing {
    window: usize,
    values: VecDeque<f64>,
    sum: f64,
    pushed: usize,
}

impl Trailing {
    fn new(window: usize) -> Self {
        Self {
            window: window.max(1),
            values: VecDeque::new(),
            sum: 0.0,
            pushed: 0,
        }
    }

    /// Pushes `x`; the mean of the last `window` values (fewer at the start).
    fn push(&mut self, x: f64) -> f64 {
        self.values.push_back(x);
        if self.values.len() > self.window {
            let old = self.values.pop_front().unwrap_or(0.0);
            self.sum -= old;
        }
        self.sum += x;
        self.pushed += 1;
        if self.pushed % BLOCK == 0 {
            self.sum = self.values.iter().sum();
        }
        self.sum / self.values.len() as f64
    }
}

/// A signal's recent history, indexed by absolute sample.
#[derive(Debug, Clone, Default)]
struct History {
    base: usize,
    values: VecDeque<f64>,
}

impl History {
    fn end(&self) -> usize {
        self.base + self.values.len()
    }

    fn push(&mut self, x: f64) {
        self.values.push_back(x);
    }

    /// The value at `i`, clamped to what is kept (the signal extended by its ends).
    fn at(&self, i: usize) -> f64 {
        let i = i.clamp(self.base, self.end().saturating_sub(1));
        self.values.get(i - self.base).copied().unwrap_or(0.0)
    }

    fn trim(&mut self, keep_from: usize) {
        while self.base < keep_from && self.values.len() > 1 {
            self.values.pop_front();
            self.base += 1;
        }
    }
}

/// What an all-zero gyroscope is called at a stream's start.
const FIRST_SECOND: &str = "zero throughout the first second";

/// A step being built.
#[derive(Debug, Clone, Copy)]
struct Open {
    step: Step,
    /// Length of the step before it in the bout, samples.
    previous_len: Option<usize>,
    /// The end of the other foot's contact, once known.
    fc: Option<usize>,
    /// Whether the final contact's search is over.
    fc_done: bool,
    /// The last frame that belongs to the step (exclusive), while no later contact is
    /// known.
    last: usize,
    /// Whether the step closed (the next contact, or its time ran out).
    closed: bool,
    /// The vote of the steps before (the step's own part is added when it is in).
    prior: f64,
    /// Whether the foot is decided.
    decided: bool,
}

/// Frames and steps that became final in one push (the streaming forms share it).
pub type CausalUpdate = StreamUpdate;

/// The causal detector, fed as samples arrive.
#[derive(Debug, Clone)]
pub struct CausalDetector {
    p: CausalParams,
    rate_hz: f64,
    d: Delays,
    kernel: Vec<f64>,
    forward: [f64; 3],
    gravity: [Trailing; 3],
    lat_mean: Trailing,
    roll_mean: Trailing,
    lat_sq: Trailing,
    roll_sq: Trailing,
    dv_sq: Trailing,
    df_sq: Trailing,
    norm_mean: Trailing,
    norm_sq: Trailing,
    /// Dynamic vertical and forward acceleration (raw, for the smoothing).
    vertical: History,
    forward_acc: History,
    /// Smoothed vertical and forward acceleration.
    sv: History,
    sf: History,
    /// High-passed lateral acceleration and roll rate, and their trailing RMS.
    lat: History,
    roll: History,
    lat_rms: History,
    roll_rms: History,
    score: History,
    still: History,
    /// Samples pushed.
    n: usize,
    /// The next sample the peak test runs at.
    next_peak: usize,
    /// Frames handed out.
    done: usize,
    /// Steps of the current bout, decided; their cues.
    bout_cues: Vec<f64>,
    open: VecDeque<Open>,
    last_ic: Option<usize>,
    checked: bool,
    first_acc: Vec<f32>,
    first_gyr: Vec<f32>,
}

impl CausalDetector {
    /// A detector for a sensor sampled at `rate_hz`.
    pub fn new(rate_hz: f64, params: CausalParams) -> Result<Self> {
        params.check()?;
        crate::check::rate(rate_hz)?;
        let d = Delays::new(&params, rate_hz);
        let sigma = params.smooth_sigma_s * rate_hz;
        let r = d.radius as isize;
        let mut kernel: Vec<f64> = (-r..=r)
            .map(|j| (-0.5 * (j as f64 / sigma).powi(2)).exp())
            .collect();
        let s: f64 = kernel.iter().sum();
        kernel.iter_mut().for_each(|v| *v /= s);
        let f = params.forward_axis.map(f64::from);
        let w = |s: f64| ((s * rate_hz).round() as usize).max(1);
        Ok(Self {
            p: params,
            rate_hz,
            d,
            kernel,
            forward: f,
            gravity: std::array::from_fn(|_| Trailing::new(w(params.gravity_window_s))),
            lat_mean: Trailing::new(w(params.sway_window_s)),
            roll_mean: Trailing::new(w(params.sway_window_s)),
            lat_sq: Trailing::new(w(params.norm_back_s)),
            roll_sq: Trailing::new(w(params.norm_back_s)),
            dv_sq: Trailing::new(w(params.norm_back_s)),
            df_sq: Trailing::new(w(params.norm_back_s)),
            norm_mean: Trailing::new(w(params.still_window_s)),
            norm_sq: Trailing::new(w(params.still_window_s)),
            vertical: History::default(),
            forward_acc: History::default(),
            sv: History::default(),
            sf: History::default(),
            lat: History::default(),
            roll: History::default(),
            lat_rms: History::default(),
            roll_rms: History::default(),
            score: History::default(),
            still: History::default(),
            n: 0,
            next_peak: 0,
            done: 0,
            bout_cues: Vec::new(),
            open: VecDeque::new(),
            last_ic: None,
            checked: false,
            first_acc: Vec::new(),
            first_gyr: Vec::new(),
        })
    }

    /// The latency: a frame's states are final once this much later input arrived, s.
    pub fn latency_s(&self) -> f64 {
        self.d.latency as f64 / self.rate_hz
    }

    /// Samples pushed so far.
    pub fn samples(&self) -> usize {
        self.n
    }

    /// Frames handed out so far.
    pub fn final_frames(&self) -> usize {
        self.done
    }

    /// Pushes interleaved `x, y, z` samples (acceleration m/s², angular velocity rad/s);
    /// returns what became final. A bad chunk is refused whole (nothing of it is kept),
    /// with the sample index counted from the stream's start.
    pub fn push(&mut self, acc_xyz_mps2: &[f32], gyr_xyz_radps: &[f32]) -> Result<CausalUpdate> {
        crate::check::chunk(
            self.n + self.first_acc.len() / 3,
            acc_xyz_mps2,
            gyr_xyz_radps,
        )?;
        if self.checked {
            return Ok(self.feed(acc_xyz_mps2, gyr_xyz_radps));
        }
        // The first second is checked (gravity in m/s², a gyroscope) before anything runs.
        self.first_acc.extend_from_slice(acc_xyz_mps2);
        self.first_gyr.extend_from_slice(gyr_xyz_radps);
        if self.first_acc.len() / 3 < self.rate_hz.ceil() as usize {
            return Ok(CausalUpdate {
                first_frame: self.done,
                ..CausalUpdate::default()
            });
        }
        if let Err(e) =
            crate::check::gyroscope_and_gravity(&self.first_acc, &self.first_gyr, FIRST_SECOND)
        {
            let keep = self.first_acc.len() - acc_xyz_mps2.len();
            self.first_acc.truncate(keep);
            self.first_gyr.truncate(keep);
            return Err(e);
        }
        self.checked = true;
        let (acc, gyr) = (
            std::mem::take(&mut self.first_acc),
            std::mem::take(&mut self.first_gyr),
        );
        Ok(self.feed(&acc, &gyr))
    }

    /// Ends the stream: the remaining frames become final (the signal extended by its
    /// last value, as the batch filters do at a recording's end).
    pub fn finish(&mut self) -> Result<CausalUpdate> {
        let mut u = CausalUpdate {
            first_frame: self.done,
            ..CausalUpdate::default()
        };
        if !self.checked && !self.first_acc.is_empty() {
            let samples = self.first_acc.len() / 3;
            if samples < self.rate_hz.ceil() as usize {
                return Err(Error::RecordingTooShort {
                    samples,
                    rate_hz: self.rate_hz,
                    seconds: samples as f64 / self.rate_hz,
                    needed_s: 1.0,
                });
            }
        }
        if !self.checked {
            crate::check::gyroscope_and_gravity(&self.first_acc, &self.first_gyr, FIRST_SECOND)?;
            self.checked = true;
            let (acc, gyr) = (
                std::mem::take(&mut self.first_acc),
                std::mem::take(&mut self.first_gyr),
            );
            u = self.feed(&acc, &gyr);
        }
        let rest = self.drain_end();
        merge(&mut u, rest);
        Ok(u)
    }

    fn drain_end(&mut self) -> CausalUpdate {
        let n = self.n;
        let mut u = CausalUpdate {
            first_frame: self.done,
            ..CausalUpdate::default()
        };
        // The smoothing and the peak test see the signal extended by its last value.
        let mut j = self.sv.end();
        while j < n {
            self.smooth_at(j);
            j += 1;
        }
        let mut k = self.score_end();
        while k < n {
            self.score_at(k);
            k += 1;
        }
        while self.next_peak < n {
            self.peak_at(self.next_peak, n);
            self.next_peak += 1;
        }
        self.fc_search();
        self.decide_feet(true);
        for o in self.open.iter_mut() {
            o.fc_done = true;
            if o.fc.is_none() {
                o.fc = Some(fc_fallback(&self.p, o, self.rate_hz));
            }
        }
        while self.done < n {
            self.finalise_frame(&mut u);
        }
        for o in self.open.iter_mut() {
            o.closed = true;
        }
        self.emit_steps(&mut u, true);
        u
    }

    fn feed(&mut self, acc: &[f32], gyr: &[f32]) -> CausalUpdate {
        let mut u = CausalUpdate {
            first_frame: self.done,
            ..CausalUpdate::default()
        };
        for (a, w) in acc.chunks_exact(3).zip(gyr.chunks_exact(3)) {
            self.sample(
                [a[0] as f64, a[1] as f64, a[2] as f64],
                [w[0] as f64, w[1] as f64, w[2] as f64],
            );
            let n = self.n;
            // The newest sample makes the smoothed value `radius` back computable, the
            // score one further back, the peak test `ahead` further.
            if n > self.d.radius {
                self.smooth_at(n - 1 - self.d.radius);
            }
            if n > self.d.radius + 1 {
                self.score_at(n - 2 - self.d.radius);
            }
            if n > self.d.latency {
                self.peak_at(n - 1 - self.d.latency, n);
                self.next_peak = n - self.d.latency;
            }
            self.fc_search();
            self.decide_feet(false);
            while self.done + self.d.latency < n {
                self.finalise_frame(&mut u);
            }
            self.emit_steps(&mut u, false);
            self.trim();
        }
        u
    }

    /// The body-frame signals of one new sample.
    fn sample(&mut self, a: [f64; 3], w: [f64; 3]) {
        let g = [0, 1, 2].map(|c| self.gravity[c].push(a[c]));
        let [up, fwd, left] = body_axes(g, self.forward);
        let d = [a[0] - g[0], a[1] - g[1], a[2] - g[2]];
        self.vertical.push(dot(d, up));
        self.forward_acc.push(dot(d, fwd));
        let l = dot(d, left);
        let r = dot(w, fwd);
        let l_hp = l - self.lat_mean.push(l);
        let r_hp = r - self.roll_mean.push(r);
        self.lat.push(l_hp);
        self.roll.push(r_hp);
        self.lat_rms.push(self.lat_sq.push(l_hp * l_hp).sqrt());
        self.roll_rms.push(self.roll_sq.push(r_hp * r_hp).sqrt());
        let an = norm3(a);
        let m = self.norm_mean.push(an);
        let m2 = self.norm_sq.push(an * an);
        self.still.push(f64::from(
            (m2 - m * m).max(0.0).sqrt() < self.p.still_threshold_mps2,
        ));
        self.n += 1;
    }

    /// Smoothed vertical and forward acceleration at `j`.
    fn smooth_at(&mut self, j: usize) {
        let r = self.d.radius;
        let (mut v, mut f) = (0.0, 0.0);
        for (i, k) in self.kernel.iter().enumerate() {
            let idx = (j + i).saturating_sub(r);
            v += k * self.vertical.at(idx);
            f += k * self.forward_acc.at(idx);
        }
        self.sv.push(v);
        self.sf.push(f);
    }

    fn score_end(&self) -> usize {
        self.score.end()
    }

    /// The contact score at `i` (needs the smoothed signals up to `i + 1`).
    fn score_at(&mut self, i: usize) {
        let slope = |h: &History| -> f64 {
            if i == 0 {
                h.at(1) - h.at(0)
            } else {
                (h.at(i + 1) - h.at(i - 1)) / 2.0
            }
        };
        let dv = slope(&self.sv) * self.rate_hz;
        let df = slope(&self.sf) * self.rate_hz;
        let rv = self.dv_sq.push(dv * dv).sqrt();
        let rf = self.df_sq.push(df * df).sqrt();
        let floor = self.p.min_rms_mps3;
        self.score.push(dv / rv.max(floor) - df / rf.max(floor));
    }

    /// The peak test at `k`; `n` samples are in.
    fn peak_at(&mut self, k: usize, n: usize) {
        if k == 0 || k >= self.score.end() {
            return;
        }
        let s = self.score.at(k);
        if s < self.p.peak_threshold {
            return;
        }
        if let Some(last) = self.last_ic {
            if k - last < self.d.back {
                return;
            }
        }
        let lo = k.saturating_sub(self.d.back);
        let hi = (k + self.d.ahead).min(self.score.end() - 1);
        if k + 1 >= n {
            // The recording's last sample is never a contact (as in the batch detectors).
            return;
        }
        if (lo..=hi).any(|i| self.score.at(i) > s) {
            return;
        }
        self.contact(k, s, n);
    }

    /// A new initial contact at `k`: closes the step before, decides this one's foot.
    fn contact(&mut self, k: usize, score: f64, n: usize) {
        let max_gap = (self.p.max_step_s * self.rate_hz).round() as usize;
        let new_bout = self.last_ic.is_none_or(|l| k - l > max_gap);
        let mut previous_len = None;
        if new_bout {
            self.bout_cues.clear();
        } else if let Some(prev) = self.last_ic {
            previous_len = Some(k - prev);
            // The previous step's cue, now complete.
            let end = k.min(prev + self.rate_hz as usize).max(prev + 1);
            let c = self.cue(prev, end, k);
            self.bout_cues.push(c);
            if let Some(o) = self.open.iter_mut().rev().find(|o| o.step.ic == prev) {
                o.step.end = k;
                o.last = k;
                o.closed = true;
            }
        }
        let mut prior = 0.0;
        let mut sign = 1.0;
        for c in self.bout_cues.iter().rev().take(self.p.vote_back) {
            sign = -sign;
            prior += sign * c;
        }
        let _ = n;
        let last = k + previous_len.map_or(max_gap, |l| {
            ((self.p.step_overrun * l as f64).round() as usize).min(max_gap)
        });
        self.open.push_back(Open {
            step: Step {
                ic: k,
                foot: Foot::Left,
                end: k,
                score,
                fc: None,
            },
            previous_len,
            fc: None,
            fc_done: false,
            last,
            closed: false,
            prior,
            decided: false,
        });
        self.last_ic = Some(k);
    }

    /// Decides the feet of the steps whose own first part is in (all of them at the end).
    fn decide_feet(&mut self, all: bool) {
        let n = self.n;
        let own = self.d.own;
        let mut decided = Vec::new();
        for (i, o) in self.open.iter().enumerate() {
            let k = o.step.ic;
            if !o.decided && (all || n >= k + own) {
                let end = (k + own).min(n).max(k + 1);
                let vote = o.prior + self.p.own_weight * self.cue(k, end, end - 1);
                decided.push((i, if vote > 0.0 { Foot::Left } else { Foot::Right }));
            }
        }
        for (i, foot) in decided {
            self.open[i].step.foot = foot;
            self.open[i].decided = true;
        }
    }

    /// The left/right cue over `[a, b)`, normalised by the RMS at `at`.
    fn cue(&self, a: usize, b: usize, at: usize) -> f64 {
        let m = (b - a) as f64;
        let l: f64 = (a..b).map(|i| self.lat.at(i)).sum::<f64>() / m;
        let r: f64 = (a..b).map(|i| self.roll.at(i)).sum::<f64>() / m;
        -l / (self.lat_rms.at(at) + 1e-9) + self.p.roll_weight * r / (self.roll_rms.at(at) + 1e-9)
    }

    /// Looks for the open steps' final contacts: the first minimum of the smoothed forward
    /// acceleration in the window.
    fn fc_search(&mut self) {
        let s = |x: f64| (x * self.rate_hz).round() as usize;
        let (lo, hi) = (s(self.p.fc_min_s), s(self.p.fc_max_s));
        let known = self.sf.end(); // smoothed values 0..known
        let share = match self.p.final_contact {
            FinalContact::Share(f) => Some(f),
            FinalContact::Detect => None,
        };
        let rate = self.rate_hz;
        let p = self.p;
        for o in self.open.iter_mut().filter(|o| !o.fc_done) {
            let k = o.step.ic;
            if let Some(f) = share {
                let len = o.previous_len.unwrap_or((0.55 * rate) as usize);
                o.fc = Some(k + (f * len as f64).round() as usize);
                o.fc_done = true;
                continue;
            }
            // A minimum at c is known once c + 1 is smoothed.
            let upto = known.saturating_sub(1).min(k + hi);
            let mut found = None;
            for c in (k + lo).max(1)..upto {
                let (a, b, x) = (self.sf.at(c - 1), self.sf.at(c), self.sf.at(c + 1));
                if b < a && b <= x {
                    found = Some(c);
                    break;
                }
            }
            if let Some(c) = found {
                o.fc = Some(c);
                o.fc_done = true;
            } else if known > k + hi {
                o.fc = Some(fc_fallback(&p, o, rate));
                o.fc_done = true;
            }
        }
    }

    /// Frame `self.done`'s states.
    fn finalise_frame(&mut self, u: &mut CausalUpdate) {
        let t = self.done;
        let still = self
            .still
            .at((t + self.d.latency).min(self.n.saturating_sub(1)))
            > 0.5;
        let step = self
            .open
            .iter()
            .rev()
            .find(|o| o.step.ic <= t && t < o.last);
        let (mut l, mut r) = (FootState::Unreliable, FootState::Unreliable);
        if let Some(o) = step {
            let other_down = match o.fc {
                Some(c) => t < c,
                None => true, // still searching: the foot has not been seen to lift
            };
            let other = if other_down {
                FootState::Contact
            } else {
                FootState::NoContact
            };
            (l, r) = match o.step.foot {
                Foot::Left => (FootState::Contact, other),
                Foot::Right => (other, FootState::Contact),
            };
        }
        if still && step.is_none() {
            (l, r) = (FootState::Contact, FootState::Contact);
        }
        u.left.push(l);
        u.right.push(r);
        u.stationary.push(still);
        self.done += 1;
    }

    /// Hands out the steps that are complete (closed, final contact known, their frames
    /// final).
    fn emit_steps(&mut self, u: &mut CausalUpdate, all: bool) {
        while let Some(o) = self.open.front() {
            let frames_done = self.done >= o.last.min(self.n);
            let timed_out = self.done >= o.last;
            if !(all || ((o.closed || timed_out) && o.fc_done && frames_done)) {
                break;
            }
            // Keep the newest step while it may still be closed by the next contact.
            if !all && !o.closed && self.open.len() == 1 && !timed_out {
                break;
            }
            let o = self.open.pop_front().expect("front exists");
            let mut s = o.step;
            if self.p.final_contact == FinalContact::Detect && s.end > s.ic {
                s.fc = o.fc.filter(|&c| c < s.end);
            }
            u.steps.push(s);
        }
    }

    fn trim(&mut self) {
        if self.n % 256 != 0 {
            return;
        }
        let keep = ((self.p.max_step_s + 2.0) * self.rate_hz) as usize + self.kernel.len() + 4;
        let from = self.done.saturating_sub(keep).min(
            self.open
                .front()
                .map_or(usize::MAX, |o| o.step.ic.saturating_sub(2)),
        );
        for h in [
            &mut self.vertical,
            &mut self.forward_acc,
            &mut self.sv,
            &mut self.sf,
            &mut self.lat,
            &mut self.roll,
            &mut self.lat_rms,
            &mut self.roll_rms,
            &mut self.score,
            &mut self.still,
        ] {
            h.trim(from);
        }
    }
}

fn fc_fallback(p: &CausalParams, o: &Open, rate_hz: f64) -> usize {
    o.step.ic + (p.fc_max_s * rate_hz).round() as usize
}

fn merge(a: &mut CausalUpdate, b: CausalUpdate) {
    a.left.extend(b.left);
    a.right.extend(b.right);
    a.stationary.extend(b.stationary);
    a.steps.extend(b.steps);
}

/// Runs the causal detector over a whole recording (exactly what the stream gives).
pub fn detect_causal(imu: &TrunkImu<'_>, params: &CausalParams) -> Result<Contacts> {
    let mut d = CausalDetector::new(imu.rate_hz(), *params)?;
    let mut u = d.push(imu.acc_mps2(), imu.gyr_radps())?;
    merge(&mut u, d.finish()?);
    Ok(contacts_from(imu.rate_hz(), u))
}

/// The [`Contacts`] of everything a stream handed out (from its first frame).
pub fn contacts_from(rate_hz: f64, u: CausalUpdate) -> Contacts {
    let key_frames = u
        .steps
        .iter()
        .filter(|s| s.end > s.ic)
        .map(|s| s.ic)
        .collect();
    Contacts {
        rate_hz,
        steps: u.steps,
        left: u.left,
        right: u.right,
        stationary: u.stationary,
        key_frames,
    }
}
