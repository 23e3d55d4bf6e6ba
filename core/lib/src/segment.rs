//! Frame features and the silence / voiced / unvoiced segmentation.
//!
//! Voicing comes from the pitch path. Among unvoiced frames, silence is told from
//! unvoiced speech by level against an *adaptive* threshold: 10 dB above the recording's
//! own noise floor (its 10th-percentile frame level), kept between 50 and 20 dB below its
//! loudest frame. Levels are relative to that loudest frame, so a quiet and a loud copy of
//! one recording segment identically, and a noisy room raises the floor with the noise.

use crate::fft2::RealPairFftX4;
use crate::{Segment, SegmentKind};

/// Level and spectral shape of one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameSpectrum {
    /// RMS level in dB full scale (−200 for digital silence).
    pub level_dbfs: f64,
    pub centroid_khz: f64,
    pub high_band_ratio: f64,
}

/// Computes [`FrameSpectrum`] per frame with a short Hann-windowed FFT, two frames per
/// transform and four transforms at a time ([`RealPairFftX4`]); owns its plans.
pub struct FrameAnalyzer {
    rate_hz: f64,
    window: Vec<f32>,
    fft: RealPairFftX4,
}

/// Level assigned to frames with no energy at all.
pub const SILENT_DB: f64 = -200.0;

/// The features of a frame with no energy (what `frame_pairs` leaves where it has no pair).
pub(crate) const SILENT_SPECTRUM: FrameSpectrum =
    FrameSpectrum { level_dbfs: SILENT_DB, centroid_khz: 0.0, high_band_ratio: 0.0 };

impl FrameAnalyzer {
    pub fn new(rate_hz: f64, n_fft: usize) -> Self {
        let window = (0..n_fft)
            .map(|i| {
                (0.5 - 0.5 * (2.0 * std::f64::consts::PI * (i as f64 + 0.5) / n_fft as f64).cos()) as f32
            })
            .collect();
        FrameAnalyzer { rate_hz, window, fft: RealPairFftX4::new(n_fft) }
    }

    /// Features of the frames centred at each pair of samples in `centres` (up to four pairs,
    /// in one batch transform): those of pair j go to `out[j]`. Each frame's level comes from
    /// the `hop` samples around its centre.
    pub fn frame_pairs(
        &mut self,
        x: &[f32],
        centres: &[(usize, usize)],
        hop: usize,
        out: &mut [(FrameSpectrum, FrameSpectrum); 4],
    ) {
        let n = self.window.len();
        let level = |centre: usize| {
            let lo = centre.saturating_sub(hop / 2).min(x.len());
            let hi = (lo + hop).min(x.len());
            let energy: f64 = x[lo..hi].iter().map(|&v| (v as f64) * (v as f64)).sum();
            if energy > 0.0 {
                10.0 * (energy / (hi - lo).max(1) as f64).log10()
            } else {
                SILENT_DB
            }
        };
        // Frame samples, zero outside the signal.
        let frame = |centre: usize, k: usize| {
            let j = centre as isize - (n / 2) as isize + k as isize;
            if j >= 0 && (j as usize) < x.len() {
                x[j as usize]
            } else {
                0.0
            }
        };
        let inside = |centre: usize| centre >= n / 2 && centre - n / 2 + n <= x.len();
        let window = &self.window;
        for lane in 0..4 {
            let Some(&(centre_a, centre_b)) = centres.get(lane) else {
                self.fft.set(lane, None, None);
                continue;
            };
            if inside(centre_a) && inside(centre_b) {
                let (fa, fb) = (&x[centre_a - n / 2..][..n], &x[centre_b - n / 2..][..n]);
                self.fft.set_with(lane, |k| (fa[k] * window[k], fb[k] * window[k]));
            } else {
                self.fft.set_with(lane, |k| (frame(centre_a, k) * window[k], frame(centre_b, k) * window[k]));
            }
        }
        self.fft.forward();
        let df_khz = self.rate_hz / n as f64 / 1000.0;
        for (lane, &(centre_a, centre_b)) in centres.iter().enumerate().take(4) {
            let mut sums = [[0.0f64; 3]; 2];
            for k in 0..=n / 2 {
                let (a, b) = self.fft.split(lane, k);
                let f = k as f64 * df_khz;
                for (acc, c) in sums.iter_mut().zip([a, b]) {
                    let p = c.norm_sqr() as f64;
                    acc[0] += p;
                    acc[1] += p * f;
                    if f >= 1.0 {
                        acc[2] += p;
                    }
                }
            }
            let shape = |level_dbfs: f64, [total, weighted, high]: [f64; 3]| FrameSpectrum {
                level_dbfs,
                centroid_khz: if total > 0.0 { weighted / total } else { 0.0 },
                high_band_ratio: if total > 0.0 { high / total } else { 0.0 },
            };
            out[lane] = (shape(level(centre_a), sums[0]), shape(level(centre_b), sums[1]));
        }
    }
}

/// The level below which an unvoiced frame is silence, in dB relative to the loudest frame.
pub fn silence_threshold_db(relative_levels_db: &[f64]) -> f64 {
    let mut levels: Vec<f64> = relative_levels_db.iter().copied().filter(|v| v.is_finite()).collect();
    if levels.is_empty() {
        return 0.0;
    }
    // The 10th percentile: only its rank matters, so a selection instead of a (stable) sort.
    let rank = levels.len() / 10;
    let floor = *levels.select_nth_unstable_by(rank, f64::total_cmp).1;
    (floor + 10.0).clamp(-50.0, -20.0)
}

/// Classify frames. Digital silence is always silence; isolated single unvoiced frames
/// between silences are folded into silence (clicks are not speech).
pub fn classify_frames(voiced: &[bool], relative_levels_db: &[f64], threshold_db: f64) -> Vec<SegmentKind> {
    let mut kinds: Vec<SegmentKind> = voiced
        .iter()
        .zip(relative_levels_db)
        .map(|(&v, &l)| {
            if v {
                SegmentKind::Voiced
            } else if l < threshold_db {
                SegmentKind::Silence
            } else {
                SegmentKind::Unvoiced
            }
        })
        .collect();
    for i in 0..kinds.len() {
        if kinds[i] == SegmentKind::Unvoiced {
            let before = i == 0 || kinds[i - 1] == SegmentKind::Silence;
            let after = i + 1 >= kinds.len() || kinds[i + 1] == SegmentKind::Silence;
            if before && after {
                kinds[i] = SegmentKind::Silence;
            }
        }
    }
    kinds
}

/// Merge per-frame kinds into segments tiling `[0, duration_s)`; frame i covers `[i·hop, (i+1)·hop)`.
pub fn segments_from_frames(kinds: &[SegmentKind], hop_s: f64, duration_s: f64) -> Vec<Segment> {
    let mut out: Vec<Segment> = Vec::new();
    for (i, &kind) in kinds.iter().enumerate() {
        let start_s = round_ns(i as f64 * hop_s);
        if start_s >= duration_s {
            break;
        }
        let end_s = round_ns((i + 1) as f64 * hop_s).min(duration_s);
        match out.last_mut() {
            Some(last) if last.kind == kind => last.end_s = end_s,
            _ => out.push(Segment { start_s, end_s, kind }),
        }
    }
    if let Some(last) = out.last_mut() {
        last.end_s = duration_s;
    }
    out
}

/// Frame-grid times rounded to the nanosecond, so 41 × 0.01 prints as 0.41.
fn round_ns(t_s: f64) -> f64 {
    (t_s * 1e9).round() / 1e9
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threshold_adapts_to_the_floor_within_bounds() {
        let mut levels = vec![-60.0; 50];
        levels.extend(vec![-3.0; 50]);
        assert_eq!(silence_threshold_db(&levels), -50.0);
        let noisy: Vec<f64> = (0..100).map(|i| if i < 50 { -30.0 } else { -2.0 }).collect();
        assert_eq!(silence_threshold_db(&noisy), -20.0);
        let mid: Vec<f64> = (0..100).map(|i| if i < 50 { -45.0 } else { -2.0 }).collect();
        assert_eq!(silence_threshold_db(&mid), -35.0);
    }

    #[test]
    fn segments_tile_the_signal() {
        use SegmentKind::*;
        let kinds = [Silence, Silence, Voiced, Voiced, Unvoiced, Silence];
        let s = segments_from_frames(&kinds, 0.01, 0.055);
        assert_eq!(s.len(), 4);
        assert_eq!(s[0].start_s, 0.0);
        assert_eq!(s.last().unwrap().end_s, 0.055);
        for w in s.windows(2) {
            assert_eq!(w[0].end_s, w[1].start_s);
            assert_ne!(w[0].kind, w[1].kind);
        }
    }

    #[test]
    fn isolated_unvoiced_frames_become_silence() {
        use SegmentKind::*;
        let k = classify_frames(&[false; 3], &[-60.0, -10.0, -60.0], -40.0);
        assert_eq!(k, vec![Silence, Silence, Silence]);
        let k = classify_frames(&[false; 4], &[-60.0, -10.0, -10.0, -60.0], -40.0);
        assert_eq!(k, vec![Silence, Unvoiced, Unvoiced, Silence]);
    }
}
