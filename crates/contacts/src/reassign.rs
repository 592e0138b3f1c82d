//! The reassigned spectrogram (Auger & Flandrin 1995; Fitz & Fulop 2009, as the
//! dissertation uses it in §3.3.2).
//!
//! Each STFT cell is moved from its grid point (frame centre, bin frequency) to the
//! centre of gravity of the signal's energy around it: the *instantaneous frequency*
//! from the derivative window and the *local group delay* from the time-weighted window,
//!
//! ```text
//! f̂ = f_k − Im(X_Dh · X_h*) / |X_h|² · fs / 2π        (rad/sample → Hz)
//! t̂ = t_c + Re(X_Th · X_h*) / |X_h|² / fs             (samples → s)
//! ```
//!
//! with `h` the analysis window, `Th[m] = (m − (L−1)/2) · h[m]` and `Dh[m] = dh/dm`
//! (the window's analytic derivative, per sample). A pure tone is reassigned to its
//! frequency in every bin near it, an impulse to its instant in every frame that sees it
//! — the properties the tests check, beside the three spectra against a naive DFT.
//!
//! Defaults are the dissertation's: 25 Hz input, a 25-sample window moved by one sample
//! (24 samples overlap), FFT length 512.
//!
//! Resolution: the 1 s window's Hann main lobe is 2 fs / L = 2 Hz wide on each side, so
//! a real component closer than that to 0 Hz or to fs/2 overlaps its mirror image and
//! its cells are reassigned between the two. Step frequencies (≈ 1–2.5 Hz) are in that
//! zone at 25 Hz; the cycle clustering that follows (§3.3.3) works on the dominant
//! points, and the tests check exactness only where the model holds.
//!
//! `floor_db` (−40 dB below the strongest cell) is this crate's choice: the
//! dissertation names an intensity threshold in dB without a value; the evaluation of
//! the contact detector is where it gets tuned.

use crate::error::{Error, Result};
use rustfft::num_complex::Complex32;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// The analysis window's shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WindowKind {
    /// Symmetric Hann, `0.5 − 0.5 cos(2πm / (L − 1))`: zero at both ends, so the
    /// derivative window needs no end correction.
    Hann,
    /// Symmetric Blackman (lower side lobes, wider main lobe).
    Blackman,
}

/// Parameters of the reassigned spectrogram; [`ReassignParams::check`] turns them into a
/// [`Reassigner`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReassignParams {
    /// Sampling rate of the input, Hz (25 after the dissertation's pre-processing).
    pub rate_hz: f64,
    /// Window length, samples (25).
    pub window: usize,
    /// Step between frames, samples (1: a 24-sample overlap).
    pub hop: usize,
    /// FFT length, samples (512), ≥ `window`: zero padding refines the grid; the
    /// reassignment, not the grid, gives the precision.
    pub fft_len: usize,
    /// Window shape (Hann).
    pub kind: WindowKind,
    /// Points weaker than this many dB below the strongest cell are dropped (−40).
    pub floor_db: f32,
}

impl ReassignParams {
    /// The dissertation's values at `rate_hz`.
    pub fn new(rate_hz: f64) -> Self {
        Self {
            rate_hz,
            window: 25,
            hop: 1,
            fft_len: 512,
            kind: WindowKind::Hann,
            floor_db: -40.0,
        }
    }

    /// Checks every parameter and prepares the windows and the FFT plan.
    pub fn check(self) -> Result<Reassigner> {
        let bad = |name, value: f64, expected| Error::OutOfRange {
            name,
            value,
            expected,
        };
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0) {
            return Err(bad("rate_hz", self.rate_hz, "a finite rate > 0 Hz"));
        }
        if self.window < 3 {
            return Err(bad("window", self.window as f64, "≥ 3 samples"));
        }
        if self.hop == 0 || self.hop > self.window {
            return Err(bad("hop", self.hop as f64, "1 to the window length"));
        }
        if self.fft_len < self.window || self.fft_len > 1 << 20 {
            return Err(bad(
                "fft_len",
                self.fft_len as f64,
                "the window length to 2^20 samples",
            ));
        }
        if !(self.floor_db.is_finite() && self.floor_db <= 0.0) {
            return Err(bad(
                "floor_db",
                f64::from(self.floor_db),
                "a finite level ≤ 0 dB (relative to the strongest cell)",
            ));
        }
        let l = self.window;
        let span = (l - 1) as f64;
        let centre = span / 2.0;
        let tau = std::f64::consts::TAU;
        let (mut h, mut th, mut dh) = (vec![0.0; l], vec![0.0; l], vec![0.0; l]);
        for m in 0..l {
            let phase = tau * m as f64 / span;
            let (w, dw) = match self.kind {
                WindowKind::Hann => (0.5 - 0.5 * phase.cos(), 0.5 * phase.sin() * tau / span),
                WindowKind::Blackman => (
                    0.42 - 0.5 * phase.cos() + 0.08 * (2.0 * phase).cos(),
                    (0.5 * phase.sin() - 0.16 * (2.0 * phase).sin()) * tau / span,
                ),
            };
            h[m] = w as f32;
            th[m] = ((m as f64 - centre) * w) as f32;
            dh[m] = dw as f32;
        }
        let fft = FftPlanner::<f32>::new().plan_fft_forward(self.fft_len);
        Ok(Reassigner {
            params: self,
            h,
            th,
            dh,
            fft,
        })
    }
}

/// The three spectra of one frame, bins `0 ..= fft_len / 2`.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameSpectra {
    /// With the analysis window `h`.
    pub h: Vec<Complex32>,
    /// With the time-weighted window `Th`.
    pub th: Vec<Complex32>,
    /// With the derivative window `Dh`.
    pub dh: Vec<Complex32>,
}

/// Reassigned points, one per kept STFT cell, as parallel arrays (the layout that
/// crosses into JavaScript as typed arrays).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Reassigned {
    /// Reassigned time, seconds from the first sample.
    pub times_s: Vec<f32>,
    /// Reassigned frequency, Hz.
    pub freqs_hz: Vec<f32>,
    /// Energy of the cell, dB relative to the strongest cell (≤ 0).
    pub intensities_db: Vec<f32>,
    /// Number of STFT frames analysed.
    pub frames: usize,
}

impl Reassigned {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.times_s.len()
    }

    /// Whether no point was kept.
    pub fn is_empty(&self) -> bool {
        self.times_s.is_empty()
    }
}

/// A checked reassigned-spectrogram analyser (windows and FFT plan ready).
pub struct Reassigner {
    params: ReassignParams,
    h: Vec<f32>,
    th: Vec<f32>,
    dh: Vec<f32>,
    fft: Arc<dyn Fft<f32>>,
}

impl std::fmt::Debug for Reassigner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Reassigner")
            .field("params", &self.params)
            .finish_non_exhaustive()
    }
}

/// Scratch buffers of one analysis.
struct Scratch {
    a: Vec<Complex32>,
    b: Vec<Complex32>,
    fft: Vec<Complex32>,
}

impl Reassigner {
    /// The parameters this analyser was made from.
    pub fn params(&self) -> &ReassignParams {
        &self.params
    }

    /// Number of STFT frames for `samples` input samples.
    pub fn frames_for(&self, samples: usize) -> usize {
        let p = &self.params;
        if samples < p.window {
            0
        } else {
            (samples - p.window) / p.hop + 1
        }
    }

    fn check_input(&self, x: &[f32]) -> Result<()> {
        if x.len() < self.params.window {
            return Err(Error::TooShort {
                samples: x.len(),
                window: self.params.window,
            });
        }
        match x.iter().position(|v| !v.is_finite()) {
            Some(index) => Err(Error::NotFinite {
                index,
                value: x[index],
            }),
            None => Ok(()),
        }
    }

    fn scratch(&self) -> Scratch {
        let n = self.params.fft_len;
        Scratch {
            a: vec![Complex32::default(); n],
            b: vec![Complex32::default(); n],
            fft: vec![Complex32::default(); self.fft.get_inplace_scratch_len()],
        }
    }

    /// One frame: `a` ← FFT(h·x + j·Th·x), `b` ← FFT(Dh·x). Two real transforms share
    /// the first complex FFT; [`Self::split`] separates them.
    fn transform(&self, x: &[f32], frame: usize, s: &mut Scratch) {
        let start = frame * self.params.hop;
        let seg = &x[start..start + self.params.window];
        for (m, &v) in seg.iter().enumerate() {
            s.a[m] = Complex32::new(self.h[m] * v, self.th[m] * v);
            s.b[m] = Complex32::new(self.dh[m] * v, 0.0);
        }
        for c in s.a[seg.len()..]
            .iter_mut()
            .chain(s.b[seg.len()..].iter_mut())
        {
            *c = Complex32::default();
        }
        self.fft.process_with_scratch(&mut s.a, &mut s.fft);
        self.fft.process_with_scratch(&mut s.b, &mut s.fft);
    }

    /// X_h[k] and X_Th[k] from the packed transform `z` of h·x + j·Th·x.
    #[inline]
    fn split(z: &[Complex32], k: usize) -> (Complex32, Complex32) {
        let n = z.len();
        let zk = z[k];
        let zc = z[(n - k) % n].conj();
        let xh = (zk + zc) * 0.5;
        // (zk − zc) / 2j
        let d = (zk - zc) * 0.5;
        (xh, Complex32::new(d.im, -d.re))
    }

    /// The three spectra of frame `frame` (bins `0 ..= fft_len / 2`), for inspection and
    /// plotting.
    pub fn spectra(&self, x: &[f32], frame: usize) -> Result<FrameSpectra> {
        self.check_input(x)?;
        let frames = self.frames_for(x.len());
        if frame >= frames {
            return Err(Error::OutOfRange {
                name: "frame",
                value: frame as f64,
                expected: "below the number of frames of the input",
            });
        }
        let mut s = self.scratch();
        self.transform(x, frame, &mut s);
        let bins = self.params.fft_len / 2 + 1;
        let mut out = FrameSpectra {
            h: Vec::with_capacity(bins),
            th: Vec::with_capacity(bins),
            dh: Vec::with_capacity(bins),
        };
        for k in 0..bins {
            let (xh, xth) = Self::split(&s.a, k);
            out.h.push(xh);
            out.th.push(xth);
            out.dh.push(s.b[k]);
        }
        Ok(out)
    }

    /// The reassigned points of `x` (sampled at `rate_hz`): every cell within
    /// `floor_db` of the strongest, moved to its reassigned time and frequency; cells
    /// reassigned outside the signal or outside 0 … fs/2 are dropped.
    pub fn process(&self, x: &[f32]) -> Result<Reassigned> {
        self.check_input(x)?;
        let p = &self.params;
        let frames = self.frames_for(x.len());
        let n = p.fft_len;
        let bins = n / 2 + 1;
        let fs = p.rate_hz as f32;
        let to_hz = fs / std::f32::consts::TAU;
        let bin_rad = std::f32::consts::TAU / n as f32;
        let centre = (p.window - 1) as f32 / 2.0;
        let end_s = (x.len() - 1) as f32 / fs;
        let nyquist = fs / 2.0;
        let floor = 10f32.powf(p.floor_db / 10.0);
        let mut s = self.scratch();
        // Energies are kept relative to the largest seen so far; a cell below the
        // floor of that running maximum can never pass the final one.
        let mut max_power = 0.0f32;
        let mut power = Vec::new();
        let mut out = Reassigned {
            frames,
            ..Reassigned::default()
        };
        for frame in 0..frames {
            self.transform(x, frame, &mut s);
            let t_c = (frame * p.hop) as f32 + centre;
            for k in 0..bins {
                let (xh, xth) = Self::split(&s.a, k);
                let pw = xh.norm_sqr();
                if pw <= f32::MIN_POSITIVE || pw < max_power * floor {
                    continue;
                }
                max_power = max_power.max(pw);
                let inv = 1.0 / pw;
                let omega = k as f32 * bin_rad - (s.b[k] * xh.conj()).im * inv;
                let f_hz = omega * to_hz;
                let t_s = (t_c + (xth * xh.conj()).re * inv) / fs;
                if !(0.0..=nyquist).contains(&f_hz) || !(0.0..=end_s).contains(&t_s) {
                    continue;
                }
                out.times_s.push(t_s);
                out.freqs_hz.push(f_hz);
                power.push(pw);
            }
        }
        let keep = max_power * floor;
        let mut w = 0;
        for (r, &pw) in power.iter().enumerate() {
            if pw >= keep {
                out.times_s[w] = out.times_s[r];
                out.freqs_hz[w] = out.freqs_hz[r];
                out.intensities_db.push(10.0 * (pw / max_power).log10());
                w += 1;
            }
        }
        out.times_s.truncate(w);
        out.freqs_hz.truncate(w);
        Ok(out)
    }
}
