//! The evaluation metrics, defined once (the CLI, the tests and the benchmark scripts all
//! use these definitions; `docs/contacts.md` states them in words).
//!
//! * Only **evaluation regions** count (Voisard: `TrialBoundaries`; Mobilise-D: the
//!   reference system's walking bouts). Detected contacts outside every region are ignored.
//! * **Matching** at a tolerance: all (detected, reference) pairs with |Δt| ≤ tolerance,
//!   sorted by |Δt| (ties: earlier reference, then earlier detection), accepted greedily
//!   when neither member is matched yet. The foot is not used for matching.
//! * `ic_precision` = matched / detected, `ic_recall` = matched / reference,
//!   `ic_f1` = 2PR / (P + R) (0 when undefined), at ±0.5 s and ±0.1 s.
//! * `median_timing_error_s` = median |Δt| of the matches at ±0.5 s.
//! * `steps_detected_pct` = 100 × reference contacts matched at ±0.5 s / reference
//!   contacts (the dissertation's "steps detected").
//! * `lr_classified_pct` = 100 × matches at ±0.5 s whose detected foot is the reference
//!   foot / matches at ±0.5 s.
//! * `left_frames_pct`, `right_frames_pct` = 100 × region frames where the foot's state
//!   (contact / no contact) equals the reference / region frames with a reference state.
//!   Unreliable frames count as wrong.
//! * `reliable_frames_pct` = 100 × region frames where both feet are reliable / region
//!   frames.
//! * `fc_f1_500ms` / `fc_f1_100ms`: final contacts (toe-off) matched as the initial ones
//!   (the foot not used), where the detector finds them; `None` where it assumes them.
//! * Over several trials every count is **pooled** (summed; the median over all matches),
//!   not averaged per trial.

use crate::states::{Contacts, Foot, FootState};

/// The tolerances reported, s.
pub const TOLERANCES_S: [f64; 2] = [0.5, 0.1];

/// The reference of one trial, on the frames of the recording.
#[derive(Debug, Clone, Default)]
pub struct Reference {
    /// Evaluation regions, `[start, end]` frames inclusive.
    pub regions: Vec<(usize, usize)>,
    /// Reference initial contacts: frame (may be fractional for timed references) and foot.
    pub ics: Vec<(f64, Foot)>,
    /// Reference final contacts (toe-off): frame and foot.
    pub fcs: Vec<(f64, Foot)>,
    /// Reference state per frame of the left foot: `Some(true)` on the ground,
    /// `Some(false)` in the air, `None` unknown (outside the regions).
    pub left: Vec<Option<bool>>,
    /// As `left`, for the right foot.
    pub right: Vec<Option<bool>>,
}

impl Reference {
    /// The reference of a trial labelled with each foot's **swing** intervals, as
    /// Voisard et al. label theirs (`TrialBoundaries`, `LeftFootEvents`,
    /// `RightFootEvents`, `[start, end]` frames): the one region is `trial` (its end
    /// clipped to the recording); inside it a foot is on the ground except in its swing
    /// intervals `[start, end)`, and each swing's end is an initial contact. Intervals
    /// that leave the trial or are empty (spurious detections after the walk) are
    /// ignored.
    pub fn from_swings(
        frames: usize,
        trial: (usize, usize),
        left_swings: &[(usize, usize)],
        right_swings: &[(usize, usize)],
    ) -> Self {
        let (a, b) = (trial.0, trial.1.min(frames.saturating_sub(1)));
        let mut r = Reference {
            regions: vec![(a, b)],
            left: vec![None; frames],
            right: vec![None; frames],
            ..Reference::default()
        };
        for f in (a..=b).take_while(|&f| f < frames) {
            r.left[f] = Some(true);
            r.right[f] = Some(true);
        }
        for (swings, foot) in [(left_swings, Foot::Left), (right_swings, Foot::Right)] {
            for &(s, e) in swings {
                if s < a || e > b || e <= s {
                    continue;
                }
                r.ics.push((e as f64, foot));
                r.fcs.push((s as f64, foot));
                let states = match foot {
                    Foot::Left => &mut r.left,
                    Foot::Right => &mut r.right,
                };
                for st in &mut states[s..e] {
                    *st = Some(false);
                }
            }
        }
        r.ics.sort_by(|x, y| x.0.total_cmp(&y.0));
        r.fcs.sort_by(|x, y| x.0.total_cmp(&y.0));
        r
    }

    /// Whether frame `f` lies in an evaluation region.
    pub fn in_region(&self, f: f64) -> bool {
        self.regions
            .iter()
            .any(|&(a, b)| a as f64 <= f && f <= b as f64)
    }
}

/// Counts of one or more trials; [`Counts::add`] pools them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Counts {
    /// Detected contacts inside the regions.
    pub detected: usize,
    /// Reference contacts.
    pub reference: usize,
    /// Matches at ±0.5 s and ±0.1 s.
    pub matched: [usize; 2],
    /// Matches at ±0.5 s with the right foot.
    pub foot_correct: usize,
    /// |Δt| of the matches at ±0.5 s, s.
    pub errors_s: Vec<f64>,
    /// Region frames with a reference state, per foot (left, right).
    pub frames: [usize; 2],
    /// Of those, frames classified correctly, per foot.
    pub frames_correct: [usize; 2],
    /// Region frames.
    pub region_frames: usize,
    /// Region frames with both feet reliable.
    pub reliable_frames: usize,
    /// Detected final contacts inside the regions.
    pub fc_detected: usize,
    /// Reference final contacts.
    pub fc_reference: usize,
    /// Final-contact matches at ±0.5 s and ±0.1 s.
    pub fc_matched: [usize; 2],
}

impl Counts {
    /// Pools another trial's counts into these.
    pub fn add(&mut self, o: &Counts) {
        self.detected += o.detected;
        self.reference += o.reference;
        for k in 0..2 {
            self.matched[k] += o.matched[k];
            self.frames[k] += o.frames[k];
            self.frames_correct[k] += o.frames_correct[k];
        }
        self.foot_correct += o.foot_correct;
        self.errors_s.extend_from_slice(&o.errors_s);
        self.region_frames += o.region_frames;
        self.reliable_frames += o.reliable_frames;
        self.fc_detected += o.fc_detected;
        self.fc_reference += o.fc_reference;
        for k in 0..2 {
            self.fc_matched[k] += o.fc_matched[k];
        }
    }

    /// The metrics of these counts.
    pub fn metrics(&self) -> Metrics {
        let ratio = |a: usize, b: usize| if b == 0 { 0.0 } else { a as f64 / b as f64 };
        let f1 = |p: f64, r: f64| {
            if p + r == 0.0 {
                0.0
            } else {
                2.0 * p * r / (p + r)
            }
        };
        let p = [
            ratio(self.matched[0], self.detected),
            ratio(self.matched[1], self.detected),
        ];
        let r = [
            ratio(self.matched[0], self.reference),
            ratio(self.matched[1], self.reference),
        ];
        Metrics {
            steps_detected_pct: 100.0 * r[0],
            lr_classified_pct: 100.0 * ratio(self.foot_correct, self.matched[0]),
            left_frames_pct: 100.0 * ratio(self.frames_correct[0], self.frames[0]),
            right_frames_pct: 100.0 * ratio(self.frames_correct[1], self.frames[1]),
            ic_precision: p[0],
            ic_recall: r[0],
            ic_f1_500ms: f1(p[0], r[0]),
            ic_precision_100ms: p[1],
            ic_recall_100ms: r[1],
            ic_f1_100ms: f1(p[1], r[1]),
            median_timing_error_s: median(&self.errors_s),
            reliable_frames_pct: 100.0 * ratio(self.reliable_frames, self.region_frames),
            fc_f1_500ms: (self.fc_detected > 0).then(|| {
                f1(
                    ratio(self.fc_matched[0], self.fc_detected),
                    ratio(self.fc_matched[0], self.fc_reference),
                )
            }),
            fc_f1_100ms: (self.fc_detected > 0).then(|| {
                f1(
                    ratio(self.fc_matched[1], self.fc_detected),
                    ratio(self.fc_matched[1], self.fc_reference),
                )
            }),
            detected: self.detected,
            reference: self.reference,
        }
    }
}

/// The reported metrics (see the [module docs](self) for their definitions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Reference contacts matched at ±0.5 s, %.
    pub steps_detected_pct: f64,
    /// Matches at ±0.5 s with the right foot, %.
    pub lr_classified_pct: f64,
    /// Left-foot frames classified correctly, %.
    pub left_frames_pct: f64,
    /// Right-foot frames classified correctly, %.
    pub right_frames_pct: f64,
    /// Precision at ±0.5 s.
    pub ic_precision: f64,
    /// Recall at ±0.5 s.
    pub ic_recall: f64,
    /// F1 at ±0.5 s.
    pub ic_f1_500ms: f64,
    /// Precision at ±0.1 s.
    pub ic_precision_100ms: f64,
    /// Recall at ±0.1 s.
    pub ic_recall_100ms: f64,
    /// F1 at ±0.1 s.
    pub ic_f1_100ms: f64,
    /// Median |Δt| of the matches at ±0.5 s, s (NaN without matches).
    pub median_timing_error_s: f64,
    /// Region frames with both feet reliable, %.
    pub reliable_frames_pct: f64,
    /// Final contacts (toe-off), F1 at ±0.5 s; `None` where the method assumes them.
    pub fc_f1_500ms: Option<f64>,
    /// Final contacts, F1 at ±0.1 s.
    pub fc_f1_100ms: Option<f64>,
    /// Detected contacts in the regions.
    pub detected: usize,
    /// Reference contacts.
    pub reference: usize,
}

fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    if s.len() % 2 == 1 {
        s[m]
    } else {
        (s[m - 1] + s[m]) / 2.0
    }
}

/// Greedy one-to-one matching (see the [module docs](self)): `(reference index,
/// detection index, |Δ|)` per match, in acceptance order.
pub fn match_events(
    detected: &[f64],
    reference: &[f64],
    tolerance: f64,
) -> Vec<(usize, usize, f64)> {
    let mut pairs = Vec::new();
    for (r, &t) in reference.iter().enumerate() {
        for (d, &u) in detected.iter().enumerate() {
            let e = (u - t).abs();
            if e <= tolerance {
                pairs.push((e, r, d));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let (mut used_r, mut used_d) = (vec![false; reference.len()], vec![false; detected.len()]);
    let mut out = Vec::new();
    for (e, r, d) in pairs {
        if !used_r[r] && !used_d[d] {
            used_r[r] = true;
            used_d[d] = true;
            out.push((r, d, e));
        }
    }
    out
}

/// Scores one trial's detection against its reference.
pub fn score(contacts: &Contacts, reference: &Reference) -> Counts {
    let rate = contacts.rate_hz;
    let det: Vec<(f64, Foot)> = contacts
        .steps
        .iter()
        .map(|s| (s.ic as f64, s.foot))
        .filter(|(f, _)| reference.in_region(*f))
        .collect();
    let det_s: Vec<f64> = det.iter().map(|d| d.0 / rate).collect();
    let ref_s: Vec<f64> = reference.ics.iter().map(|r| r.0 / rate).collect();
    let mut c = Counts {
        detected: det.len(),
        reference: reference.ics.len(),
        ..Counts::default()
    };
    for (k, tol) in TOLERANCES_S.iter().enumerate() {
        let m = match_events(&det_s, &ref_s, *tol + 1e-9);
        c.matched[k] = m.len();
        if k == 0 {
            c.foot_correct = m
                .iter()
                .filter(|(r, d, _)| det[*d].1 == reference.ics[*r].1)
                .count();
            c.errors_s = m.iter().map(|x| x.2).collect();
        }
    }
    let fc_det: Vec<f64> = contacts
        .steps
        .iter()
        .filter_map(|s| s.fc)
        .map(|f| f as f64)
        .filter(|f| reference.in_region(*f))
        .map(|f| f / rate)
        .collect();
    let fc_ref: Vec<f64> = reference.fcs.iter().map(|r| r.0 / rate).collect();
    c.fc_detected = fc_det.len();
    c.fc_reference = fc_ref.len();
    for (k, tol) in TOLERANCES_S.iter().enumerate() {
        c.fc_matched[k] = match_events(&fc_det, &fc_ref, *tol + 1e-9).len();
    }
    for (k, (truth, got)) in [
        (&reference.left, &contacts.left),
        (&reference.right, &contacts.right),
    ]
    .into_iter()
    .enumerate()
    {
        for (t, g) in truth.iter().zip(got.iter()) {
            if let Some(t) = t {
                c.frames[k] += 1;
                let ok = matches!(
                    (t, g),
                    (true, FootState::Contact) | (false, FootState::NoContact)
                );
                c.frames_correct[k] += usize::from(ok);
            }
        }
    }
    let n = contacts.frames();
    for &(a, b) in &reference.regions {
        for f in a..=b.min(n.saturating_sub(1)) {
            c.region_frames += 1;
            let reliable = contacts.left[f] != FootState::Unreliable
                && contacts.right[f] != FootState::Unreliable;
            c.reliable_frames += usize::from(reliable);
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reference_from_swing_intervals() {
        // 40 frames, trial 5..=39 (its end 50 clipped to the recording); left swings
        // 8..12 and 40..45 (outside: ignored), right swing 15..20 and an empty 25..25.
        let r = Reference::from_swings(40, (5, 50), &[(8, 12), (40, 45)], &[(15, 20), (25, 25)]);
        assert_eq!(r.regions, vec![(5, 39)]);
        assert_eq!(r.ics, vec![(12.0, Foot::Left), (20.0, Foot::Right)]);
        let expect = |swing: std::ops::Range<usize>| -> Vec<Option<bool>> {
            (0..40)
                .map(|f| (5..=39).contains(&f).then_some(!swing.contains(&f)))
                .collect()
        };
        assert_eq!(r.left, expect(8..12));
        assert_eq!(r.right, expect(15..20));
        let empty = Reference::from_swings(0, (0, 10), &[(1, 2)], &[]);
        assert!(empty.ics.is_empty() && empty.left.is_empty());
    }
}
