//! What the detector tests share: a synthetic walk whose contacts are known, and the
//! Voisard lower-back reader.

#![allow(clippy::unwrap_used, dead_code)]

use fewimu_contacts::Foot;
use fewimu_testdata::read;

pub const G: f32 = 9.806_65;

/// A synthetic walk at `rate` Hz: a tilted sensor (gravity split between x and z, like
/// the Voisard lower-back unit), steps every `step_s` seconds starting with the left foot
/// at `first_s`, each heel strike a sharp rise of the vertical and fall of the forward
/// acceleration, a lateral sway and a roll at half the step frequency. Returns
/// `(acc, gyr, initial contacts as (sample, foot))`. The sensor frame: forward = −z.
pub fn synthetic_walk(
    rate: f64,
    seconds: f64,
    first_s: f64,
    step_s: f64,
) -> (Vec<f32>, Vec<f32>, Vec<(usize, Foot)>) {
    let n = (seconds * rate) as usize;
    let tilt = 0.5f64; // rad about y: up = (cos, 0, sin)
    let up = [tilt.cos(), 0.0, tilt.sin()];
    // forward is −z with its vertical part removed; left = up × forward.
    let f0 = [0.0, 0.0, -1.0];
    let along = f0[2] * up[2];
    let mut fwd = [f0[0] - along * up[0], 0.0, f0[2] - along * up[2]];
    let fnorm = (fwd[0] * fwd[0] + fwd[2] * fwd[2]).sqrt();
    fwd = [fwd[0] / fnorm, 0.0, fwd[2] / fnorm];
    let left = [
        up[1] * fwd[2] - up[2] * fwd[1],
        up[2] * fwd[0] - up[0] * fwd[2],
        up[0] * fwd[1] - up[1] * fwd[0],
    ];
    let mut ics = Vec::new();
    let mut t = first_s;
    let mut foot = Foot::Left;
    while t < seconds - 1.0 {
        ics.push(((t * rate).round() as usize, foot));
        foot = foot.other();
        t += step_s;
    }
    let (mut acc, mut gyr) = (Vec::with_capacity(3 * n), Vec::with_capacity(3 * n));
    for i in 0..n {
        let ts = i as f64 / rate;
        let (mut v, mut f, mut l, mut roll) = (0.0, 0.0, 0.0, 0.0);
        for &(ic, ft) in &ics {
            let d = ts - ic as f64 / rate;
            // A smooth step of the vertical (rise) and forward (fall) acceleration at the
            // strike, relaxing over the step.
            if d > -0.1 && d < step_s {
                let rise = 1.0 / (1.0 + (-d / 0.02).exp());
                let relax = (-(d.max(0.0)) / 0.15).exp();
                v += 3.0 * rise * relax;
                f -= 2.0 * rise * relax;
            }
            if (0.0..step_s).contains(&d) {
                let s = if ft == Foot::Left { 1.0 } else { -1.0 };
                let phase = (std::f64::consts::PI * d / step_s).sin();
                l -= s * 0.8 * phase; // pushed back to the right during left stance
                roll += s * 0.15 * phase;
            }
        }
        // Small deterministic "noise" so nothing is exactly flat.
        let noise = 0.02 * ((i as f64 * 12.9898).sin() * 43758.5453).fract();
        for k in 0..3 {
            acc.push((up[k] * (G as f64 + v) + fwd[k] * f + left[k] * l + noise) as f32);
            gyr.push((fwd[k] * roll + 0.01 * up[k] * (ts * 3.0).sin()) as f32);
        }
    }
    (acc, gyr, ics)
}

/// `(acc, gyr)` of a Voisard lower-back recording on its packet-counter timeline, gaps
/// filled linearly (as the CLI does).
pub fn voisard(dir: &std::path::Path, trial: &str) -> (Vec<f32>, Vec<f32>) {
    let text = String::from_utf8(read(
        dir,
        &format!("voisard2023_ipol_gait_imu/GaitData/{trial}_lb.txt"),
    ))
    .unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(2)
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split('\t').map(|t| t.trim().parse().unwrap()).collect())
        .collect();
    let first = rows[0][0] as usize;
    let n = rows[rows.len() - 1][0] as usize - first + 1;
    let mut data = vec![f32::NAN; n * 6];
    for r in &rows {
        let i = r[0] as usize - first;
        for k in 0..6 {
            data[6 * i + k] = r[1 + k] as f32;
        }
    }
    fewimu_signal::interpolate_gaps(&mut data, 6).unwrap();
    let acc = data.chunks_exact(6).flat_map(|r| r[..3].to_vec()).collect();
    let gyr = data.chunks_exact(6).flat_map(|r| r[3..].to_vec()).collect();
    (acc, gyr)
}
