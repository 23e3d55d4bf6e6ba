//! Spectral moments of one glottal pulse — the paper's track coordinates.
//!
//! Convention: the pulse's samples (optionally pre-emphasised, `y[n] = x[n] − α·x[n−1]`,
//! using the sample before the pulse) are zero-padded to `n_fft` and transformed; the
//! magnitude of bin k is taken as the height of a density that is constant on the bin's
//! cell `[f_k − Δ/2, f_k + Δ/2]`, cells clipped to the band `[0, band_max]`. The density is
//! normalised to unit area and its mean and variance are computed exactly for that
//! piecewise-constant shape. So a flat spectrum (an impulse) gives the uniform density on
//! the band: mean `band/2` (2.00 kHz for 0–4 kHz) and variance `band²/12` (1.33 kHz²),
//! independently of `n_fft`. Magnitudes as in the paper (ADFT) by default; with
//! [`SpectrumDensity::Power`] the density is `|X|²` instead, which weighs the formant peaks
//! more against the skirts between harmonics and the floor, so a pulse's moments depend
//! less on where its pitch puts the harmonics (within a voice, nearest centroid on the
//! espeak-ng fixtures: 86.7 % of takes with magnitudes, 92.1 % with powers; see
//! tests/accuracy_espeak.rs). A flat spectrum is flat either way (2.00 kHz, 1.33 kHz²).

use crate::fft2::RealPairFftX4;
use crate::{Error, Result, SpectrumDensity};

/// First and second central moments of a normalised spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moments {
    pub mean_khz: f64,
    pub variance_khz2: f64,
}

/// A pulse's samples in a signal: (first sample, length).
pub type Span = (usize, usize);

/// Computes pulse moments at one sample rate; owns its FFT plan and buffers.
pub struct MomentAnalyzer {
    rate_hz: f64,
    band_max_khz: f64,
    pre_emphasis: f32,
    /// Density from |X|² instead of |X|.
    power: bool,
    /// Pulses are transformed two to a pair, four pairs at a time.
    fft: RealPairFftX4,
    /// The pre-emphasised samples of a pair's two pulses, on their way into the transform.
    staging: [Vec<f32>; 2],
    mags: [Vec<f64>; 2],
    /// Per used bin: (cell low kHz, cell high kHz).
    cells: Vec<(f64, f64)>,
}

impl MomentAnalyzer {
    /// `n_fft` must hold the longest pulse; `band_max_khz` must not exceed half the rate.
    pub fn new(rate_hz: f64, n_fft: usize, band_max_khz: f64, pre_emphasis: f64) -> Result<Self> {
        if !(band_max_khz > 0.0 && band_max_khz * 1000.0 <= rate_hz / 2.0 + 1e-9) {
            return Err(Error::InvalidInput(format!(
                "moment band 0–{band_max_khz} kHz does not fit a {rate_hz} Hz signal"
            )));
        }
        if !(0.0..1.0).contains(&pre_emphasis) {
            return Err(Error::InvalidInput(format!("pre-emphasis {pre_emphasis} must be in [0, 1)")));
        }
        if n_fft < 8 {
            return Err(Error::InvalidInput("FFT length too short".into()));
        }
        let df_khz = rate_hz / n_fft as f64 / 1000.0;
        let mut cells = Vec::new();
        for k in 0..=n_fft / 2 {
            let lo = ((k as f64 - 0.5) * df_khz).max(0.0);
            let hi = ((k as f64 + 0.5) * df_khz).min(band_max_khz);
            if hi <= lo {
                break;
            }
            cells.push((lo, hi));
        }
        Ok(MomentAnalyzer {
            rate_hz,
            band_max_khz,
            pre_emphasis: pre_emphasis as f32,
            power: false,
            fft: RealPairFftX4::new(n_fft),
            staging: [vec![0.0; n_fft], vec![0.0; n_fft]],
            mags: [vec![0.0; cells.len()], vec![0.0; cells.len()]],
            cells,
        })
    }

    /// Which spectrum the density is made of (magnitude unless set).
    pub fn with_density(mut self, density: SpectrumDensity) -> Self {
        self.power = density == SpectrumDensity::Power;
        self
    }

    pub fn n_fft(&self) -> usize {
        self.staging[0].len()
    }

    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    pub fn band_max_khz(&self) -> f64 {
        self.band_max_khz
    }

    /// Moments of `signal[start .. start + len]`. A pulse longer than the FFT is truncated.
    /// Returns `None` for a pulse with no energy in the band.
    pub fn pulse(&mut self, signal: &[f32], start: usize, len: usize) -> Option<Moments> {
        self.pulse_pair(signal, (start, len), None).0
    }

    /// Moments of two pulses `(start, len)` with one transform.
    pub fn pulse_pair(
        &mut self,
        signal: &[f32],
        a: (usize, usize),
        b: Option<(usize, usize)>,
    ) -> (Option<Moments>, Option<Moments>) {
        let mut out = [(None, None); 4];
        self.pulse_pairs(signal, &[(a, b)], &mut out);
        out[0]
    }

    /// [`pulse_pair`](Self::pulse_pair) for up to four pairs at once (one batch transform):
    /// the moments of pair j go to `out[j]`.
    pub fn pulse_pairs(
        &mut self,
        signal: &[f32],
        pairs: &[(Span, Option<Span>)],
        out: &mut [(Option<Moments>, Option<Moments>); 4],
    ) {
        let n = self.n_fft();
        let clip = |(start, len): (usize, usize)| (start, len.min(n).min(signal.len().saturating_sub(start)));
        let alpha = self.pre_emphasis;
        let mut spans = [((0, 0), (0, 0)); 4];
        for (lane, span) in spans.iter_mut().enumerate() {
            let Some(&(a, b)) = pairs.get(lane) else {
                self.fft.set(lane, None, None);
                continue;
            };
            *span = (clip(a), b.map(clip).unwrap_or((0, 0)));
            let [sa, sb] = &mut self.staging;
            // Pre-emphasised samples of a pulse, using the sample before the pulse (the first
            // sample of the signal stands in for its missing predecessor).
            for ((start, len), dst) in [(span.0, &mut *sa), (span.1, &mut *sb)] {
                for (k, d) in dst[..len].iter_mut().enumerate() {
                    let v = signal[start + k];
                    let prev = if start + k > 0 { signal[start + k - 1] } else { v };
                    *d = v - alpha * prev;
                }
            }
            self.fft.set(lane, Some(&sa[..span.0 .1]), Some(&sb[..span.1 .1]));
        }
        self.fft.forward();
        for (lane, &(a, b)) in spans.iter().enumerate().take(pairs.len().min(4)) {
            for k in 0..self.cells.len() {
                let (za, zb) = self.fft.split(lane, k);
                let (pa, pb) = (za.norm_sqr() as f64, zb.norm_sqr() as f64);
                (self.mags[0][k], self.mags[1][k]) =
                    if self.power { (pa, pb) } else { (pa.sqrt(), pb.sqrt()) };
            }
            let ma = if a.1 > 0 { moments_of_cells(&self.cells, self.mags[0].iter().copied()) } else { None };
            let mb = if b.1 > 0 { moments_of_cells(&self.cells, self.mags[1].iter().copied()) } else { None };
            out[lane] = (ma, mb);
        }
    }

    /// Moments of an arbitrary magnitude spectrum laid out like this analyzer's bins.
    pub fn spectrum(&self, magnitudes: &[f64]) -> Option<Moments> {
        moments_of_cells(&self.cells, magnitudes.iter().copied())
    }
}

fn moments_of_cells(cells: &[(f64, f64)], mags: impl Iterator<Item = f64>) -> Option<Moments> {
    let (mut m0, mut m1, mut m2) = (0.0f64, 0.0f64, 0.0f64);
    for (&(lo, hi), h) in cells.iter().zip(mags) {
        let mass = h * (hi - lo);
        m0 += mass;
        m1 += mass * 0.5 * (lo + hi);
        m2 += mass * (lo * lo + lo * hi + hi * hi) / 3.0;
    }
    if m0.is_nan() || m0 <= 0.0 || !m0.is_finite() {
        return None;
    }
    let mean = m1 / m0;
    let variance = (m2 / m0 - mean * mean).max(0.0);
    Some(Moments { mean_khz: mean, variance_khz2: variance })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Naive O(n²) DFT magnitudes, the reference for the FFT path.
    fn naive_mags(x: &[f64], n: usize) -> Vec<f64> {
        (0..=n / 2)
            .map(|k| {
                let (mut re, mut im) = (0.0, 0.0);
                for (j, &v) in x.iter().enumerate() {
                    let ph = -2.0 * std::f64::consts::PI * (k * j) as f64 / n as f64;
                    re += v * ph.cos();
                    im += v * ph.sin();
                }
                (re * re + im * im).sqrt()
            })
            .collect()
    }

    #[test]
    fn flat_spectrum_gives_uniform_moments() {
        for &n in &[64usize, 256, 512, 1000] {
            let mut m = MomentAnalyzer::new(10_000.0, n, 4.0, 0.0).unwrap();
            let mut x = vec![0.0f32; 100];
            x[0] = 1.0;
            let r = m.pulse(&x, 0, 50).unwrap();
            assert!((r.mean_khz - 2.0).abs() < 1e-9, "{n}: {}", r.mean_khz);
            assert!((r.variance_khz2 - 16.0 / 12.0).abs() < 1e-9, "{n}: {}", r.variance_khz2);
        }
    }

    #[test]
    fn fft_path_matches_naive_dft() {
        let n = 256;
        let mut m = MomentAnalyzer::new(10_000.0, n, 4.0, 0.97).unwrap();
        let x: Vec<f32> =
            (0..120).map(|i| ((i as f32 * 0.37).sin() + (i as f32 * 1.3).cos() * 0.4) * 0.3).collect();
        let got = m.pulse(&x, 10, 80).unwrap();
        let emph: Vec<f64> = (10..90).map(|i| x[i] as f64 - 0.97 * x[i - 1] as f64).collect();
        let want = m.spectrum(&naive_mags(&emph, n)).unwrap();
        assert!((got.mean_khz - want.mean_khz).abs() < 1e-5, "{got:?} vs {want:?}");
        assert!((got.variance_khz2 - want.variance_khz2).abs() < 1e-5, "{got:?} vs {want:?}");
    }

    #[test]
    fn power_density_squares_the_magnitudes() {
        let n = 256;
        let mut m = MomentAnalyzer::new(10_000.0, n, 4.0, 0.97).unwrap().with_density(SpectrumDensity::Power);
        let x: Vec<f32> =
            (0..120).map(|i| ((i as f32 * 0.37).sin() + (i as f32 * 1.3).cos() * 0.4) * 0.3).collect();
        let got = m.pulse(&x, 10, 80).unwrap();
        let emph: Vec<f64> = (10..90).map(|i| x[i] as f64 - 0.97 * x[i - 1] as f64).collect();
        let powers: Vec<f64> = naive_mags(&emph, n).iter().map(|a| a * a).collect();
        let want = m.spectrum(&powers).unwrap();
        assert!((got.mean_khz - want.mean_khz).abs() < 1e-5, "{got:?} vs {want:?}");
        assert!((got.variance_khz2 - want.variance_khz2).abs() < 1e-5, "{got:?} vs {want:?}");
        let magnitude = MomentAnalyzer::new(10_000.0, n, 4.0, 0.97).unwrap().pulse(&x, 10, 80).unwrap();
        assert!((got.mean_khz - magnitude.mean_khz).abs() > 1e-3, "the density setting changed nothing");
        // A flat spectrum stays the uniform density.
        let mut impulse = vec![0.0f32; 100];
        impulse[0] = 1.0;
        let mut flat =
            MomentAnalyzer::new(10_000.0, n, 4.0, 0.0).unwrap().with_density(SpectrumDensity::Power);
        let r = flat.pulse(&impulse, 0, 50).unwrap();
        assert!((r.mean_khz - 2.0).abs() < 1e-9 && (r.variance_khz2 - 16.0 / 12.0).abs() < 1e-9, "{r:?}");
    }

    #[test]
    fn a_tone_sits_at_its_frequency() {
        let n = 512;
        let mut m = MomentAnalyzer::new(10_000.0, n, 4.0, 0.0).unwrap();
        // A full-length tone exactly on bin 77: all mass in that one cell.
        let f_hz = 77.0 * 10_000.0 / n as f64;
        let x: Vec<f32> =
            (0..n).map(|i| (2.0 * std::f64::consts::PI * f_hz * i as f64 / 10_000.0).sin() as f32).collect();
        let r = m.pulse(&x, 0, n).unwrap();
        assert!((r.mean_khz - f_hz / 1000.0).abs() < 1e-3, "{r:?}");
        let cell_khz = 10.0 / n as f64;
        assert!(r.variance_khz2 < cell_khz * cell_khz / 12.0 * 1.1, "{r:?}");
    }

    #[test]
    fn silence_has_no_moments_and_bad_settings_are_errors() {
        let mut m = MomentAnalyzer::new(10_000.0, 256, 4.0, 0.97).unwrap();
        assert!(m.pulse(&[0.0; 300], 0, 100).is_none());
        assert!(MomentAnalyzer::new(10_000.0, 256, 6.0, 0.97).is_err());
        assert!(MomentAnalyzer::new(10_000.0, 256, 4.0, 1.5).is_err());
    }
}
