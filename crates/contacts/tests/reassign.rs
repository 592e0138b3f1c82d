//! The reassigned spectrogram against oracles: the three windowed spectra against a
//! naive DFT, and signals whose instantaneous frequency and group delay are known — a
//! tone off the bin grid, an impulse, a linear chirp — plus bad input and parameters.

use fewimu_contacts::reassign::WindowKind;
use fewimu_contacts::{Error, ReassignParams};

const FS: f64 = 25.0;

/// A fixed-seed linear congruential generator: noise without a dependency.
fn noise(n: usize, seed: u64) -> Vec<f32> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 33) as f64 / (1u64 << 31) as f64 - 0.5) as f32
        })
        .collect()
}

/// Σ_m w[m] x[start + m] e^{−j2πkm/N}, in f64.
fn naive_dft(x: &[f32], start: usize, w: &[f64], n: usize, k: usize) -> (f64, f64) {
    let (mut re, mut im) = (0.0, 0.0);
    for (m, wm) in w.iter().enumerate() {
        let v = f64::from(x[start + m]) * wm;
        let a = -std::f64::consts::TAU * (k * m) as f64 / n as f64;
        re += v * a.cos();
        im += v * a.sin();
    }
    (re, im)
}

#[test]
fn the_three_spectra_equal_a_naive_dft_with_each_window() {
    for kind in [WindowKind::Hann, WindowKind::Blackman] {
        let p = ReassignParams {
            kind,
            ..ReassignParams::new(FS)
        };
        let r = p.check().expect("params");
        let x = noise(120, 7);
        let l = p.window;
        let span = (l - 1) as f64;
        let tau = std::f64::consts::TAU;
        let h: Vec<f64> = (0..l)
            .map(|m| {
                let f = tau * m as f64 / span;
                match kind {
                    WindowKind::Hann => 0.5 - 0.5 * f.cos(),
                    WindowKind::Blackman => 0.42 - 0.5 * f.cos() + 0.08 * (2.0 * f).cos(),
                }
            })
            .collect();
        let th: Vec<f64> = (0..l).map(|m| (m as f64 - span / 2.0) * h[m]).collect();
        // The derivative window by central differences of the continuous window.
        let dh: Vec<f64> = (0..l)
            .map(|m| {
                let w = |t: f64| {
                    let f = tau * t / span;
                    match kind {
                        WindowKind::Hann => 0.5 - 0.5 * f.cos(),
                        WindowKind::Blackman => 0.42 - 0.5 * f.cos() + 0.08 * (2.0 * f).cos(),
                    }
                };
                (w(m as f64 + 1e-4) - w(m as f64 - 1e-4)) / 2e-4
            })
            .collect();
        for frame in [0usize, 13, 95] {
            let s = r.spectra(&x, frame).expect("spectra");
            assert_eq!(s.h.len(), p.fft_len / 2 + 1);
            let start = frame * p.hop;
            let mut worst = 0.0f64;
            for k in (0..=p.fft_len / 2).step_by(7) {
                for (got, w) in [(&s.h, &h), (&s.th, &th), (&s.dh, &dh)] {
                    let (re, im) = naive_dft(&x, start, w, p.fft_len, k);
                    let d = (f64::from(got[k].re) - re).hypot(f64::from(got[k].im) - im);
                    worst = worst.max(d);
                }
            }
            assert!(worst < 2e-4, "{kind:?} frame {frame}: off by {worst}");
        }
    }
}

#[test]
fn a_tone_off_the_bin_grid_is_reassigned_to_its_frequency() {
    let r = ReassignParams::new(FS).check().expect("params");
    // (tone, tolerance): the cells within 6 dB of the peak span about ±0.7 Hz of the
    // grid; reassigned, they sit within 0.02 Hz of the tone where its mirror images
    // (at −f0 and fs − f0) are far, within the grid step (0.049 Hz) near 0 Hz and fs/2
    // (see the module docs on the main lobe).
    for (f0, tol) in [(4.7f64, 0.02), (6.345, 0.02), (2.93, 0.049), (9.1, 0.049)] {
        let x: Vec<f32> = (0..250)
            .map(|n| (std::f64::consts::TAU * f0 * n as f64 / FS + 0.4).sin() as f32)
            .collect();
        let out = r.process(&x).expect("process");
        assert_eq!(out.frames, 250 - 25 + 1);
        let strong: Vec<usize> = (0..out.len())
            .filter(|&i| out.intensities_db[i] > -6.0)
            .collect();
        assert!(strong.len() > 200, "{f0} Hz: {} strong cells", strong.len());
        let worst = strong
            .iter()
            .map(|&i| (f64::from(out.freqs_hz[i]) - f0).abs())
            .fold(0.0, f64::max);
        assert!(worst < tol, "{f0} Hz: reassigned up to {worst} Hz away");
        assert!(out
            .intensities_db
            .iter()
            .all(|&d| (-40.0..=0.0).contains(&d)));
    }
}

#[test]
fn an_impulse_is_reassigned_to_its_instant() {
    let r = ReassignParams::new(FS).check().expect("params");
    let n0 = 61usize;
    let mut x = vec![0.0f32; 150];
    x[n0] = 1.0;
    let out = r.process(&x).expect("process");
    let t0 = n0 as f64 / FS;
    let strong: Vec<usize> = (0..out.len())
        .filter(|&i| out.intensities_db[i] > -20.0)
        .collect();
    assert!(strong.len() > 1000, "{} strong cells", strong.len());
    let worst = strong
        .iter()
        .map(|&i| (f64::from(out.times_s[i]) - t0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-4, "reassigned up to {worst} s from the impulse");
}

#[test]
fn a_linear_chirp_is_reassigned_onto_its_instantaneous_frequency() {
    let r = ReassignParams::new(FS).check().expect("params");
    // f(t) = 3 + 0.25 t Hz over 16 s: phase 2π(3t + 0.125 t²).
    let x: Vec<f32> = (0..400)
        .map(|n| {
            let t = n as f64 / FS;
            (std::f64::consts::TAU * (3.0 * t + 0.125 * t * t)).cos() as f32
        })
        .collect();
    let out = r.process(&x).expect("process");
    let mut worst = 0.0f64;
    let mut n = 0;
    for i in 0..out.len() {
        let t = f64::from(out.times_s[i]);
        if out.intensities_db[i] < -6.0 || !(1.0..15.0).contains(&t) {
            continue;
        }
        worst = worst.max((f64::from(out.freqs_hz[i]) - (3.0 + 0.25 * t)).abs());
        n += 1;
    }
    assert!(n > 500, "{n} strong cells");
    assert!(worst < 0.04, "up to {worst} Hz off the chirp");
}

#[test]
fn bad_input_and_parameters_are_errors_naming_them() {
    let r = ReassignParams::new(FS).check().expect("params");
    assert_eq!(
        r.process(&[0.0; 10]).unwrap_err(),
        Error::TooShort {
            samples: 10,
            window: 25
        }
    );
    let mut x = noise(60, 1);
    x[33] = f32::NAN;
    let e = r.process(&x).unwrap_err();
    assert!(matches!(e, Error::NotFinite { index: 33, .. }), "{e}");
    assert!(e.to_string().contains("sample 33"), "{e}");
    assert!(r.spectra(&noise(60, 1), 36).is_err(), "frame past the end");
    for (p, name) in [
        (
            ReassignParams {
                rate_hz: 0.0,
                ..ReassignParams::new(FS)
            },
            "rate_hz",
        ),
        (
            ReassignParams {
                window: 2,
                ..ReassignParams::new(FS)
            },
            "window",
        ),
        (
            ReassignParams {
                hop: 0,
                ..ReassignParams::new(FS)
            },
            "hop",
        ),
        (
            ReassignParams {
                fft_len: 16,
                ..ReassignParams::new(FS)
            },
            "fft_len",
        ),
        (
            ReassignParams {
                floor_db: 3.0,
                ..ReassignParams::new(FS)
            },
            "floor_db",
        ),
    ] {
        let e = p.check().unwrap_err().to_string();
        assert!(e.starts_with(name), "{e}");
    }
    // Silence has no energy to reassign: no points, not a panic.
    let out = r.process(&[0.0; 100]).expect("silence");
    assert!(out.is_empty());
    assert_eq!(out.frames, 76);
}
