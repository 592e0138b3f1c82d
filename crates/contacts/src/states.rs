//! Per-frame, per-foot contact states from detected steps (§3.3, output step 5).

/// A foot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Foot {
    /// The left foot.
    Left,
    /// The right foot.
    Right,
}

impl Foot {
    /// The other foot.
    pub fn other(self) -> Self {
        match self {
            Foot::Left => Foot::Right,
            Foot::Right => Foot::Left,
        }
    }

    /// `"left"` or `"right"`.
    pub fn name(self) -> &'static str {
        match self {
            Foot::Left => "left",
            Foot::Right => "right",
        }
    }
}

/// The state of one foot in one frame. The `u8` values are what crosses into JavaScript.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum FootState {
    /// Not known: outside every detected gait cycle and not standing still.
    Unreliable = 0,
    /// On the ground.
    Contact = 1,
    /// In the air (swing).
    NoContact = 2,
}

/// One detected step: the initial contact (heel strike) of `foot`, and the sample where
/// the step ends (the next initial contact, or the end of the walking bout).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Sample of the initial contact.
    pub ic: usize,
    /// The foot that strikes.
    pub foot: Foot,
    /// End of the step (exclusive): the next initial contact in the same bout, or `ic`
    /// when this is the bout's last.
    pub end: usize,
    /// Detector score (the peak value, or the cluster intensity): larger is surer.
    pub score: f64,
    /// The other foot's final contact (toe-off) in this step, where the detector finds
    /// final contacts ([`crate::causal`]); `None` where it assumes them.
    pub fc: Option<usize>,
}

/// The result of a detector: steps, and per frame the state of each foot.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Contacts {
    /// Rate of the frames, Hz (the input's rate).
    pub rate_hz: f64,
    /// The steps, in time order.
    pub steps: Vec<Step>,
    /// Left-foot state per frame.
    pub left: Vec<FootState>,
    /// Right-foot state per frame.
    pub right: Vec<FootState>,
    /// Frames standing still (both feet on the ground).
    pub stationary: Vec<bool>,
    /// Key frames: the initial contacts that open a reliable step (one with a next
    /// contact of the other foot in the same bout).
    pub key_frames: Vec<usize>,
}

impl Contacts {
    /// The state of `foot` per frame.
    pub fn of(&self, foot: Foot) -> &[FootState] {
        match foot {
            Foot::Left => &self.left,
            Foot::Right => &self.right,
        }
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.left.len()
    }

    /// Share of frames where both feet are reliable (contact or no contact).
    pub fn reliable_share(&self) -> f64 {
        let n = self.frames();
        if n == 0 {
            return 0.0;
        }
        let ok = self
            .left
            .iter()
            .zip(&self.right)
            .filter(|(l, r)| **l != FootState::Unreliable && **r != FootState::Unreliable)
            .count();
        ok as f64 / n as f64
    }
}

/// How a step fills the frames between its initial contact and the next.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepFill {
    /// The striking foot is on the ground for the whole step, the other foot in the air
    /// (the dissertation's black/white patches, Fig. 3.5).
    Binary,
    /// As `Binary`, but the other foot stays on the ground for this share of the step
    /// after the strike (double support; typical walking: 0.2–0.25).
    DoubleSupport(f64),
}

/// Builds per-frame states: each reliable step (one whose `end` is a later contact)
/// writes its frames as `fill` says; frames standing still get both feet on the ground,
/// also where a step was found (a trunk that still is not walking: arm motions move it
/// enough for the step score); the rest stays unreliable.
pub fn states_from_steps(
    rate_hz: f64,
    frames: usize,
    steps: Vec<Step>,
    stationary: Vec<bool>,
    fill: StepFill,
) -> Contacts {
    let mut left = vec![FootState::Unreliable; frames];
    let mut right = vec![FootState::Unreliable; frames];
    let mut key_frames = Vec::new();
    for s in &steps {
        if s.end <= s.ic {
            continue;
        }
        key_frames.push(s.ic);
        let end = s.end.min(frames);
        let len = end.saturating_sub(s.ic);
        let ds = match fill {
            StepFill::Binary => 0,
            StepFill::DoubleSupport(f) => (f * len as f64).round() as usize,
        };
        let (on, off) = match s.foot {
            Foot::Left => (&mut left, &mut right),
            Foot::Right => (&mut right, &mut left),
        };
        for i in s.ic..end {
            on[i] = FootState::Contact;
            off[i] = if i - s.ic < ds {
                FootState::Contact
            } else {
                FootState::NoContact
            };
        }
    }
    // Standing still wins over a step found there (a still trunk is not walking).
    for (i, still) in stationary.iter().enumerate().take(frames) {
        if *still {
            left[i] = FootState::Contact;
            right[i] = FootState::Contact;
        }
    }
    Contacts {
        rate_hz,
        steps,
        left,
        right,
        stationary,
        key_frames,
    }
}

/// Frames standing still: the acceleration magnitude varies by less than
/// `threshold_mps2` (standard deviation over a centred `window_s`), outside any step.
pub fn stationary_frames(
    acc_norm_mps2: &[f64],
    rate_hz: f64,
    window_s: f64,
    threshold_mps2: f64,
) -> Vec<bool> {
    let half = ((window_s * rate_hz / 2.0).round() as usize).max(1);
    let mean = crate::filters::window_mean(acc_norm_mps2, half, half);
    let sq: Vec<f64> = acc_norm_mps2.iter().map(|v| v * v).collect();
    let mean_sq = crate::filters::window_mean(&sq, half, half);
    mean.iter()
        .zip(&mean_sq)
        .map(|(m, m2)| (m2 - m * m).max(0.0).sqrt() < threshold_mps2)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standing_still_wins_over_a_step_found_there() {
        // Two steps over frames 0–20 and 20–40; frames 25–34 are still (say, waving
        // arms move the trunk enough for a step score, but not its acceleration's
        // magnitude): both feet are down there, the steps keep the rest.
        let step = |ic, foot, end| Step {
            ic,
            foot,
            end,
            score: 1.0,
            fc: None,
        };
        let steps = vec![step(0, Foot::Left, 20), step(20, Foot::Right, 40)];
        let still: Vec<bool> = (0..50).map(|i| (25..35).contains(&i)).collect();
        let c = states_from_steps(100.0, 50, steps, still, StepFill::Binary);
        for i in 25..35 {
            assert_eq!(
                (c.left[i], c.right[i]),
                (FootState::Contact, FootState::Contact),
                "frame {i}"
            );
        }
        assert_eq!(
            (c.left[22], c.right[22]),
            (FootState::NoContact, FootState::Contact)
        );
        assert_eq!(
            (c.left[10], c.right[10]),
            (FootState::Contact, FootState::NoContact)
        );
        assert_eq!(
            c.left[45],
            FootState::Unreliable,
            "neither a step nor still"
        );
    }
}
