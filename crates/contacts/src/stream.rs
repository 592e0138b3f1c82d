//! The step detector fed as samples arrive (Web Serial): push samples, get the frames
//! whose states are final.
//!
//! A frame's state depends on the input from [`GaitParams::lookback_s`] before it to
//! [`GaitParams::lookahead_s`] after it (every filter and vote of [`crate::gait`] has a
//! fixed reach, and running sums restart on fixed block boundaries). So after each push
//! the detector re-runs on a trailing buffer — starting on a block boundary at least the
//! lookback before the first frame not yet final — and hands out the frames that are
//! now the lookahead old. The result is exactly the batch form's (tested on the shared
//! recordings); the latency is the lookahead (7.2 s with the defaults: one
//! longest step per step that votes ahead, plus the analysis windows).

use crate::error::Result;
use crate::filters::BLOCK;
use crate::gait::{detect, GaitParams, ValidGaitParams};
use crate::states::{FootState, Step};
use crate::trunk::TrunkImu;

/// Frames that became final in one push.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StreamUpdate {
    /// Index of the first frame in `left` / `right`.
    pub first_frame: usize,
    /// Left-foot states of the new final frames.
    pub left: Vec<FootState>,
    /// Right-foot states of the new final frames.
    pub right: Vec<FootState>,
    /// Whether each new final frame stands still.
    pub stationary: Vec<bool>,
    /// The steps handed out: here those whose initial contact is among the new final
    /// frames; in [`crate::causal`] those completed (their end and final contact known).
    pub steps: Vec<Step>,
}

/// The streaming step detector.
#[derive(Debug, Clone)]
pub struct StreamingDetector {
    params: ValidGaitParams,
    rate_hz: f64,
    acc: Vec<f32>,
    gyr: Vec<f32>,
    done: usize,
    checked: bool,
    min_batch: usize,
}

impl StreamingDetector {
    /// A detector for a sensor sampled at `rate_hz`.
    pub fn new(rate_hz: f64, params: GaitParams) -> Result<Self> {
        let params = params.check()?;
        crate::check::rate(rate_hz)?;
        Ok(Self {
            params,
            rate_hz,
            acc: Vec::new(),
            gyr: Vec::new(),
            done: 0,
            checked: false,
            min_batch: ((0.5 * rate_hz) as usize).max(1),
        })
    }

    /// Samples pushed so far.
    pub fn samples(&self) -> usize {
        self.acc.len() / 3
    }

    /// Frames handed out so far.
    pub fn final_frames(&self) -> usize {
        self.done
    }

    /// The latency: how much later input a frame waits for, s.
    pub fn latency_s(&self) -> f64 {
        self.params.lookahead_s()
    }

    /// Pushes interleaved `x, y, z` samples (acceleration m/s², angular velocity rad/s);
    /// returns the frames that became final. A bad chunk is refused whole (nothing of it
    /// is kept), with the sample index counted from the stream's start.
    pub fn push(&mut self, acc_xyz_mps2: &[f32], gyr_xyz_radps: &[f32]) -> Result<StreamUpdate> {
        self.append(acc_xyz_mps2, gyr_xyz_radps)?;
        let look = (self.params.lookahead_s() * self.rate_hz).ceil() as usize;
        let n = self.samples();
        let upto = n.saturating_sub(look);
        if upto < self.done + self.min_batch {
            return Ok(StreamUpdate {
                first_frame: self.done,
                ..StreamUpdate::default()
            });
        }
        self.run(upto)
    }

    /// Ends the stream: every remaining frame becomes final (as the batch form sees the
    /// end of a recording).
    pub fn finish(&mut self) -> Result<StreamUpdate> {
        let n = self.samples();
        self.run(n)
    }

    fn append(&mut self, acc: &[f32], gyr: &[f32]) -> Result<()> {
        crate::check::chunk(self.samples(), acc, gyr)?;
        self.acc.extend_from_slice(acc);
        self.gyr.extend_from_slice(gyr);
        Ok(())
    }

    fn run(&mut self, upto: usize) -> Result<StreamUpdate> {
        let n = self.samples();
        if !self.checked {
            // The whole-recording checks (length, gravity, gyroscope) once enough is in.
            TrunkImu::new(self.rate_hz, &self.acc, &self.gyr)?;
            self.checked = true;
        }
        let back = (self.params.lookback_s() * self.rate_hz).ceil() as usize;
        let start = self.done.saturating_sub(back) / BLOCK * BLOCK;
        let imu = TrunkImu::trusted(
            self.rate_hz,
            &self.acc[3 * start..3 * n],
            &self.gyr[3 * start..3 * n],
        );
        let c = detect(&imu, &self.params)?;
        let (a, b) = (self.done - start, upto - start);
        let update = StreamUpdate {
            first_frame: self.done,
            left: c.left[a..b].to_vec(),
            right: c.right[a..b].to_vec(),
            stationary: c.stationary[a..b].to_vec(),
            steps: c
                .steps
                .iter()
                .filter(|s| (a..b).contains(&s.ic))
                .map(|s| Step {
                    ic: s.ic + start,
                    end: s.end + start,
                    ..*s
                })
                .collect(),
        };
        self.done = upto;
        Ok(update)
    }
}
