//! Several sensors onto one clock: the reconstruction wants one frame of every site at
//! its rate (25 Hz), the sensors deliver their own samples at their own times.

use std::collections::VecDeque;

/// Resamples `n` sensors' accelerations onto frames `dt` apart by linear interpolation.
/// A frame at time `t` is emitted once every sensor has a sample at or after `t`; the
/// first frame is at the latest of the sensors' first samples.
#[derive(Debug, Clone)]
pub struct FrameAssembler {
    dt_s: f64,
    next_s: Option<f64>,
    queues: Vec<VecDeque<(f64, [f32; 3])>>,
    out_of_order: u64,
}

impl FrameAssembler {
    /// `sensors` sensors, frames at `rate_hz`.
    pub fn new(sensors: usize, rate_hz: f64) -> crate::Result<FrameAssembler> {
        if sensors == 0 || sensors > 16 {
            return Err(crate::Error::Parameter(format!("{sensors} sensors: 1–16")));
        }
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(crate::Error::Parameter(format!(
                "rate {rate_hz} Hz is not positive"
            )));
        }
        Ok(FrameAssembler {
            dt_s: 1.0 / rate_hz,
            next_s: None,
            queues: vec![VecDeque::new(); sensors],
            out_of_order: 0,
        })
    }

    /// Sensors.
    pub fn sensors(&self) -> usize {
        self.queues.len()
    }

    /// Samples refused because their time was not after the sensor's previous one.
    pub fn out_of_order(&self) -> u64 {
        self.out_of_order
    }

    /// The time of the next frame, once known.
    pub fn next_time_s(&self) -> Option<f64> {
        self.next_s
    }

    /// One sample of `sensor` at `t_s`. Non-finite values are refused (counted as out of
    /// order): a gap is bridged by interpolation instead.
    pub fn push(&mut self, sensor: usize, t_s: f64, acc: [f32; 3]) -> crate::Result<()> {
        let n = self.queues.len();
        let q = self
            .queues
            .get_mut(sensor)
            .ok_or_else(|| crate::Error::Parameter(format!("sensor {sensor} of {n}")))?;
        let later = q.back().is_none_or(|&(t, _)| t_s > t);
        if !later || !t_s.is_finite() || !acc.iter().all(|x| x.is_finite()) {
            self.out_of_order += 1;
            return Ok(());
        }
        q.push_back((t_s, acc));
        Ok(())
    }

    /// Appends every frame that can be made: `1 + 3 · sensors` values each, the time and
    /// every sensor's acceleration. Returns the frames appended.
    pub fn drain(&mut self, out: &mut Vec<f64>) -> usize {
        if self.next_s.is_none() {
            if self.queues.iter().any(|q| q.is_empty()) {
                return 0;
            }
            self.next_s = self.queues.iter().map(|q| q[0].0).reduce(f64::max);
        }
        let mut frames = 0;
        loop {
            let t = self.next_s.expect("set above");
            if !self
                .queues
                .iter()
                .all(|q| q.back().is_some_and(|&(tb, _)| tb >= t))
            {
                return frames;
            }
            out.push(t);
            for q in &mut self.queues {
                // Keep the last sample at or before t as the bracket's left end.
                while q.len() >= 2 && q[1].0 <= t {
                    q.pop_front();
                }
                let (t0, a0) = q[0];
                let v = match q.get(1) {
                    Some(&(t1, a1)) if t > t0 => {
                        let w = ((t - t0) / (t1 - t0)) as f32;
                        [0, 1, 2].map(|k| a0[k] + w * (a1[k] - a0[k]))
                    }
                    _ => a0,
                };
                out.extend(v.iter().map(|&x| x as f64));
            }
            frames += 1;
            self.next_s = Some(t + self.dt_s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_on_a_common_clock() {
        let mut a = FrameAssembler::new(2, 25.0).unwrap();
        // Sensor 0 at 100 Hz from t = 0, sensor 1 at 50 Hz from t = 0.013.
        for i in 0..40 {
            let t = i as f64 * 0.01;
            a.push(0, t, [t as f32, 0.0, 1.0]).unwrap();
        }
        for i in 0..20 {
            let t = 0.013 + i as f64 * 0.02;
            a.push(1, t, [2.0 * t as f32, 5.0, 0.0]).unwrap();
        }
        let mut out = Vec::new();
        let n = a.drain(&mut out);
        assert!(n >= 9, "{n} frames");
        for f in out.chunks_exact(7) {
            let t = f[0];
            assert!((f[1] - t).abs() < 1e-5, "{f:?}");
            assert!((f[4] - 2.0 * t).abs() < 1e-5, "{f:?}");
            assert_eq!(f[5], 5.0);
        }
        assert!((out[0] - 0.013).abs() < 1e-6);
        a.push(0, 0.1, [0.0; 3]).unwrap();
        assert_eq!(a.out_of_order(), 1);
    }
}
