//! The dissertation's method on a synthetic walk of known step frequency.

#![allow(clippy::unwrap_used)]

use fewimu_contacts::dissertation::{detect_traced, DissertationParams};
use fewimu_contacts::TrunkImu;

#[test]
fn cycles_have_the_step_period_of_a_synthetic_walk() {
    // A tilted sensor; ‖a‖ − g is a heel-strike pulse train at the step period.
    let (rate, step_s, seconds) = (100.0, 0.55, 20.0);
    let n = (seconds * rate) as usize;
    let (mut acc, mut gyr) = (Vec::new(), Vec::new());
    for i in 0..n {
        let t = i as f64 / rate;
        let walking = (2.0..18.0).contains(&t);
        let phase = ((t - 2.0) / step_s).fract();
        // Zero mean over a step (∫ 3 e^(−φ/0.12) dφ ≈ 0.36), as ‖a‖ − g of real walking.
        // The walk fades in and out over a second, as a real one does.
        let envelope = ((t - 2.0).min(18.0 - t)).clamp(0.0, 1.0);
        let pulse = if walking {
            envelope * (3.0 * (-phase / 0.12).exp() - 0.36)
        } else {
            0.0
        };
        let g = 9.80665 + pulse;
        acc.extend([(g * 0.8) as f32, 0.0, (g * 0.6) as f32]);
        // Yaw about the vertical alternating each step: + on even steps.
        let step = ((t - 2.0) / step_s).floor() as i64;
        let yaw = if walking {
            if step % 2 == 0 {
                0.3
            } else {
                -0.3
            }
        } else {
            0.001
        };
        gyr.extend([(yaw * 0.8) as f32, 0.0, (yaw * 0.6) as f32]);
    }
    let imu = TrunkImu::new(rate, &acc, &gyr).unwrap();
    let (c, trace) = detect_traced(&imu, &DissertationParams::default()).unwrap();
    assert!(!trace.clusters.is_empty());
    let main = trace.clusters.iter().max_by_key(|c| c.points).unwrap();
    assert!(
        (f64::from(main.dominant_hz) - 1.0 / step_s).abs() < 0.15,
        "dominant {} Hz vs {} Hz",
        main.dominant_hz,
        1.0 / step_s
    );
    assert!(main.points >= 100);
    // About one cycle per step inside the walk, alternating feet.
    let steps = (16.0 / step_s) as usize;
    assert!(
        c.steps.len() + 3 >= steps && c.steps.len() <= steps + 1,
        "{} cycles for {steps} steps",
        c.steps.len()
    );
    let alternating = c
        .steps
        .windows(2)
        .filter(|w| w[0].foot != w[1].foot)
        .count();
    assert!(
        alternating + 2 >= c.steps.len(),
        "{alternating} alternations in {}",
        c.steps.len()
    );
    for s in &c.steps {
        let len_s = (s.end - s.ic) as f64 / rate;
        assert!((len_s - step_s).abs() < 0.06, "cycle of {len_s} s");
    }
    // The pre-processed signal is at 25 Hz.
    assert_eq!(
        trace.preprocessed.len(),
        fewimu_signal::resampled_len(n, rate, 25.0)
    );
}
