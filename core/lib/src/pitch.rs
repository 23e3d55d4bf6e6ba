//! Pitch tracking by normalised autocorrelation with a Viterbi path, after Boersma (1993),
//! the method behind Praat's `To Pitch (ac)`.
//!
//! Per frame the Hann-windowed autocorrelation, divided by the window's own
//! autocorrelation, gives candidate lags with strengths in 0‥1. An octave cost favours
//! the highest of near-equal candidates (so a period-doubling subharmonic does not win)
//! and the Viterbi path pays for octave jumps and voicing changes, which removes the
//! isolated octave errors a frame-by-frame picker makes. Creak — irregular, weakly
//! periodic low pitch — lowers the strengths below the voicing threshold, so it is
//! labelled unvoiced instead of producing a wild contour.

use crate::fft2::RealPairFftX4;
use crate::{Error, Result};
use rustfft::num_complex::Complex;

/// Settings of the tracker; the defaults are Praat's for `To Pitch (ac)`.
#[derive(Debug, Clone, PartialEq)]
pub struct PitchSettings {
    pub min_f0_hz: f64,
    pub max_f0_hz: f64,
    pub hop_s: f64,
    pub periods_per_window: f64,
    pub silence_threshold: f64,
    pub voicing_threshold: f64,
    pub octave_cost: f64,
    pub octave_jump_cost: f64,
    pub voiced_unvoiced_cost: f64,
    pub max_candidates: usize,
}

impl Default for PitchSettings {
    fn default() -> Self {
        PitchSettings {
            min_f0_hz: 60.0,
            max_f0_hz: 500.0,
            hop_s: 0.01,
            periods_per_window: 3.0,
            silence_threshold: 0.03,
            voicing_threshold: 0.45,
            octave_cost: 0.01,
            octave_jump_cost: 0.35,
            voiced_unvoiced_cost: 0.14,
            max_candidates: 15,
        }
    }
}

/// The tracker's verdict for one frame centred at `(i + 0.5) · hop_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchFrame {
    /// 0 when the frame is unvoiced.
    pub f0_hz: f64,
    /// Normalised autocorrelation of the strongest voiced candidate (0 if none).
    pub periodicity: f64,
    /// Share of the frame's energy in its strongest spectral peak (0 when not examined):
    /// near 1 for a pure tone, which is never taken for a voice (see [`TONE_PEAK_FRACTION`]).
    pub peak_fraction: f64,
    /// Part of a steady tone (see [`TONE_PEAK_FRACTION`]): not speech, whatever its level.
    pub tone: bool,
}

/// A run of at least [`TONE_MIN_FRAMES`] frames each with at least this share of its
/// energy in one spectral peak (±[`TONE_PEAK_BINS`] bins, the window's main lobe) is a
/// steady tone — a test signal, a hum, a whistle — not a voice: its frames get no voiced
/// candidates. A voice spreads its energy over several harmonics: at most 0.990 in any frame
/// of the 426 voice fixtures (`tests/pitch_tones.rs`), and 0.98 for a synthetic high "ee"
/// (f0 300 Hz on its first formant), the most one-peaked vowel. A sine holds 0.9994–0.9999
/// at most frequencies for as long as it sounds; a few (80 Hz, 220–250 Hz) measure
/// 0.976–0.996 and may pass for a voice, which is the side to err on.
pub const TONE_PEAK_FRACTION: f64 = 0.995;

/// Shortest run of one-peak frames taken for a tone: 0.2 s at the 10 ms hop.
pub const TONE_MIN_FRAMES: usize = 20;

/// Frames on each side of a tone's run silenced with it: half the 50 ms window, in hops.
const TONE_EDGE_FRAMES: usize = 3;

/// Half-width of a spectral peak in FFT bins, ±52 Hz at the pitch tracker's 5 kHz and
/// 384-point transform: the Hann window's main lobe (±40 Hz for 50 ms), narrower than the
/// spacing of two harmonics of the lowest voice (60 Hz).
const TONE_PEAK_BINS: usize = 4;

#[derive(Debug, Clone, Copy)]
struct Candidate {
    /// 0 for the unvoiced candidate.
    f0_hz: f64,
    /// `log2(f0_hz)`, kept for the path's octave-jump costs.
    log2_f0: f64,
    strength: f64,
}

/// A pitch tracker for one sample rate; owns its FFT plans and buffers.
pub struct PitchTracker {
    settings: PitchSettings,
    rate_hz: f64,
    window: Vec<f32>,
    /// Reciprocal of the window's normalised autocorrelation, per lag.
    inv_window_ac: Vec<f64>,
    min_lag: usize,
    max_lag: usize,
    /// Frames are transformed two to a pair and four pairs at a time (see [`RealPairFftX4`]).
    fft: RealPairFftX4,
    /// The pairs of the batch being gathered, in frame order (see `track_with_peak`).
    batch: Vec<PendingPair>,
    /// Windowed frames waiting for the pair transform.
    frames: [Vec<f32>; 2],
    /// Autocorrelation (unnormalised) of the frame being examined, lags 0..=max_lag + 1.
    ac: Vec<f32>,
    /// The same, normalised by lag 0 and by the window's autocorrelation.
    r: Vec<f64>,
    /// Voiced candidates of the frame being examined, before ranking.
    voiced: Vec<Candidate>,
}

/// Every frame's candidates in one buffer: frame i's are `all[start[i]..start[i + 1]]`,
/// the unvoiced one first (one allocation for a whole track instead of one per frame).
struct Candidates {
    all: Vec<Candidate>,
    start: Vec<usize>,
}

impl Candidates {
    fn frame(&self, i: usize) -> &[Candidate] {
        &self.all[self.start[i]..self.start[i + 1]]
    }

    fn len(&self) -> usize {
        self.start.len() - 1
    }
}

/// A frame after windowing: its unvoiced strength, and whether any voiced path can use it.
#[derive(Debug, Clone, Copy)]
struct Prepared {
    unvoiced_strength: f64,
    needs_ac: bool,
}

/// Most frame pairs a batch holds (those that need no transform included).
const MAX_BATCH_PAIRS: usize = 64;

/// A frame pair waiting for its batch: what `prepare` found, and the pair's lane in the batch
/// transform when either frame needs its autocorrelation.
#[derive(Debug, Clone, Copy)]
struct PendingPair {
    pair: [Option<Prepared>; 2],
    lane: Option<usize>,
}

impl PitchTracker {
    pub fn new(settings: PitchSettings, rate_hz: f64) -> Result<Self> {
        let s = &settings;
        if !(s.min_f0_hz > 0.0 && s.max_f0_hz > s.min_f0_hz && s.max_f0_hz < rate_hz / 4.0) {
            return Err(Error::InvalidInput(format!(
                "pitch range {}–{} Hz does not fit a {} Hz signal",
                s.min_f0_hz, s.max_f0_hz, rate_hz
            )));
        }
        if !(s.hop_s > 0.0 && s.periods_per_window >= 1.0 && s.max_candidates >= 1) {
            return Err(Error::InvalidInput("invalid pitch tracker settings".into()));
        }
        let win_len = ((s.periods_per_window / s.min_f0_hz) * rate_hz).round() as usize | 1;
        let max_lag = ((rate_hz / s.min_f0_hz).ceil() as usize).min(win_len - 1);
        let min_lag = ((rate_hz / s.max_f0_hz).floor() as usize).max(2);
        let window: Vec<f32> = (0..win_len)
            .map(|i| {
                let x = (i as f64 + 0.5) / win_len as f64;
                (0.5 - 0.5 * (2.0 * std::f64::consts::PI * x).cos()) as f32
            })
            .collect();
        let n_fft = fast_fft_len(win_len + max_lag + 2);
        let mut w64 = vec![0.0f64; max_lag + 2];
        for (lag, v) in w64.iter_mut().enumerate() {
            *v = (0..win_len - lag).map(|i| window[i] as f64 * window[i + lag] as f64).sum();
        }
        let w0 = w64[0];
        let inv_window_ac = w64.iter().map(|v| w0 / v).collect();
        Ok(PitchTracker {
            rate_hz,
            window,
            inv_window_ac,
            min_lag,
            max_lag,
            fft: RealPairFftX4::new(n_fft),
            batch: Vec::new(),
            frames: [vec![0.0; win_len], vec![0.0; win_len]],
            ac: vec![0.0; max_lag + 2],
            r: vec![0.0; max_lag + 2],
            voiced: Vec::new(),
            settings,
        })
    }

    pub fn settings(&self) -> &PitchSettings {
        &self.settings
    }

    /// Track `n_frames` frames of `x` (sampled at the tracker's rate) and return the best path.
    /// `progress(i)` is called every few hundred frames; returning `false` cancels.
    /// `reference_peak` raises the signal's own peak when the signal is a window of a longer
    /// stream: quiet frames are judged against the loudest the stream has been.
    pub fn track(
        &mut self,
        x: &[f32],
        n_frames: usize,
        reference_peak: f64,
        progress: &mut dyn FnMut(usize) -> bool,
    ) -> Result<Vec<PitchFrame>> {
        let global_mean = x.iter().map(|&v| v as f64).sum::<f64>() / x.len().max(1) as f64;
        // `f64::max` without its NaN test (neither the running maximum nor |v − mean| is one).
        let max = |m: f64, a: f64| if m < a { a } else { m };
        let global_peak =
            x.iter().map(|&v| (v as f64 - global_mean).abs()).fold(0.0, max).max(reference_peak);
        self.track_with_peak(x, n_frames, global_peak, progress)
    }

    /// As [`PitchTracker::track`], with the level reference given: `global_peak` is the largest
    /// `|x − mean|` of the whole signal when `x` is one block of it (blockwise analysis of a long
    /// input judges every block against the same peak).
    pub fn track_with_peak(
        &mut self,
        x: &[f32],
        n_frames: usize,
        global_peak: f64,
        progress: &mut dyn FnMut(usize) -> bool,
    ) -> Result<Vec<PitchFrame>> {
        let mut candidates = Candidates { all: Vec::with_capacity(4 * n_frames), start: vec![0] };
        candidates.start.reserve(n_frames);
        let mut periodicity = Vec::with_capacity(n_frames);
        let mut peak_fractions = Vec::with_capacity(n_frames);
        // Frame pairs (i, i + 1) whose autocorrelation is wanted go four to a batch transform;
        // the pairs in between (silence: no autocorrelation) wait with them, so that every
        // frame's candidates are still appended in frame order.
        let mut batch = std::mem::take(&mut self.batch);
        batch.clear();
        let mut lanes = 0;
        let mut i = 0;
        while i < n_frames {
            if i % 512 == 0 && !progress(i) {
                self.batch = batch;
                return Err(Error::InvalidInput("analysis cancelled".into()));
            }
            let pair = [
                Some(self.prepare(x, i, global_peak, 0)),
                (i + 1 < n_frames).then(|| self.prepare(x, i + 1, global_peak, 1)),
            ];
            let needs = pair.map(|p| p.is_some_and(|p| p.needs_ac));
            let lane = (needs[0] || needs[1]).then_some(lanes);
            if lane.is_some() {
                let [fa, fb] = &self.frames;
                self.fft.set(lanes, needs[0].then_some(&fa[..]), needs[1].then_some(&fb[..]));
                lanes += 1;
            }
            batch.push(PendingPair { pair, lane });
            i += 2;
            // A batch closes when its four lanes are taken, and early at the end, while no
            // lane is (nothing waits), or after many silent pairs (the wait stays bounded).
            if lanes == 4 || lanes == 0 || i >= n_frames || batch.len() >= MAX_BATCH_PAIRS {
                self.finish_batch(&batch, lanes, &mut candidates, &mut periodicity, &mut peak_fractions);
                batch.clear();
                lanes = 0;
            }
        }
        self.batch = batch;
        let tones = silence_tones(&mut candidates, &mut periodicity, &peak_fractions);
        let path = self.viterbi(&candidates);
        Ok(path
            .iter()
            .enumerate()
            .zip(periodicity.iter().zip(&peak_fractions).zip(&tones))
            .map(|((i, &k), ((&p, &q), &tone))| PitchFrame {
                f0_hz: candidates.frame(i)[k].f0_hz,
                periodicity: p,
                peak_fraction: q,
                tone,
            })
            .collect())
    }

    /// Transforms the `lanes` pairs of `batch` that need it, then appends every frame of the
    /// batch, in order: its unvoiced candidate, its voiced ones, periodicity and peak share.
    fn finish_batch(
        &mut self,
        batch: &[PendingPair],
        lanes: usize,
        candidates: &mut Candidates,
        periodicity: &mut Vec<f64>,
        peak_fractions: &mut Vec<f64>,
    ) {
        let mut fractions = [[0.0; 2]; 4];
        if lanes > 0 {
            for lane in lanes..4 {
                self.fft.set(lane, None, None);
            }
            let lags = self.ac.len();
            self.fft.autocorrelate_inspecting(lags, |lane, power| {
                if lane < lanes {
                    fractions[lane] = peak_shares(power);
                }
            });
        }
        for pending in batch {
            for (slot, prep) in pending.pair.iter().enumerate() {
                let Some(prep) = prep else { continue };
                let unvoiced = Candidate { f0_hz: 0.0, log2_f0: 0.0, strength: prep.unvoiced_strength };
                candidates.all.push(unvoiced);
                match pending.lane {
                    Some(lane) if prep.needs_ac => {
                        peak_fractions.push(fractions[lane][slot]);
                        self.fft.autocorrelation(lane, slot, &mut self.ac);
                        periodicity.push(self.candidates(&mut candidates.all));
                    }
                    _ => {
                        peak_fractions.push(0.0);
                        periodicity.push(0.0);
                    }
                }
                candidates.start.push(candidates.all.len());
            }
        }
    }

    /// Window frame `frame` into slot `slot` and decide whether it needs its autocorrelation.
    fn prepare(&mut self, x: &[f32], frame: usize, global_peak: f64, slot: usize) -> Prepared {
        let s = &self.settings;
        let win_len = self.window.len();
        let centre = ((frame as f64 + 0.5) * s.hop_s * self.rate_hz).round() as isize;
        let start = centre - (win_len / 2) as isize;
        // As in Praat: the local mean looks one longest period to both sides of the centre,
        // the local peak half a longest period (so a loud neighbour at the window's edge does
        // not make a quiet frame look loud).
        let sample = |j: isize| if j >= 0 && (j as usize) < x.len() { x[j as usize] } else { 0.0 };
        let period = self.max_lag as isize;
        // Sums over [lo, hi) of the signal, zero outside it.
        let span = |lo: isize, hi: isize| {
            &x[lo.clamp(0, x.len() as isize) as usize..hi.clamp(0, x.len() as isize) as usize]
        };
        let sum: f32 = span(centre - period, centre + period).iter().sum();
        let mean = sum / (2 * period) as f32;
        let local_peak = span(centre - period / 2 - 1, centre + period / 2 + 2).iter().fold(
            if centre - period / 2 - 1 < 0 || centre + period / 2 + 2 > x.len() as isize {
                mean.abs()
            } else {
                0.0
            },
            // `f32::max` without its NaN test (neither operand is one).
            |m, &v| {
                let a = (v - mean).abs();
                if m < a {
                    a
                } else {
                    m
                }
            },
        ) as f64;
        let relative_peak = if global_peak > 0.0 { local_peak / global_peak } else { 0.0 };
        let unvoiced_strength = s.voicing_threshold
            + (2.0 - relative_peak / (s.silence_threshold / (1.0 + s.voicing_threshold))).max(0.0);
        // A voiced candidate scores at most 1, and leaving the unvoiced state costs two
        // voicing transitions: when the unvoiced candidate beats that by itself, no path
        // through this frame can be voiced, so its autocorrelation need not be computed.
        let vu = s.voiced_unvoiced_cost * 0.01 / s.hop_s;
        let needs_ac = local_peak > 0.0 && unvoiced_strength <= 1.0 + 2.0 * vu + 1e-9;
        if needs_ac {
            let buf = &mut self.frames[slot];
            if start >= 0 && start as usize + win_len <= x.len() {
                let src = &x[start as usize..start as usize + win_len];
                for ((v, &xi), &w) in buf.iter_mut().zip(src).zip(&self.window) {
                    *v = (xi - mean) * w;
                }
            } else {
                for (k, v) in buf.iter_mut().enumerate() {
                    *v = (sample(start + k as isize) - mean) * self.window[k];
                }
            }
        }
        Prepared { unvoiced_strength, needs_ac }
    }

    /// Appends to `out` the voiced candidates of the frame whose autocorrelation is in
    /// `self.ac`; returns the frame's periodicity.
    fn candidates(&mut self, out: &mut Vec<Candidate>) -> f64 {
        let r0 = self.ac[0] as f64;
        if r0 <= 0.0 {
            return 0.0;
        }
        let inv_r0 = 1.0 / r0;
        for ((r, &a), &w) in self.r.iter_mut().zip(&self.ac).zip(&self.inv_window_ac) {
            *r = a as f64 * inv_r0 * w;
        }
        let s = &self.settings;
        let mut best_r = 0.0f64;
        let mut voiced = std::mem::take(&mut self.voiced);
        voiced.clear();
        let (lo, floor) = (self.min_lag.max(1), 0.5 * s.voicing_threshold);
        // Lags lo..max_lag with their neighbours, as windows of r (no bounds check per lag).
        let around = if lo < self.max_lag { &self.r[lo - 1..self.max_lag + 1] } else { &[] };
        for (lag, w) in (lo..).zip(around.windows(3)) {
            let (a, b, c) = (w[0], w[1], w[2]);
            if b > floor && b > a && b >= c {
                // Parabolic interpolation places the peak; its height comes from sin(x)/x
                // interpolation, which does not underestimate peaks that fall between lags
                // (at high pitch those are few samples apart, and a low estimate would hand
                // the frame to the subharmonic).
                let denom = a - 2.0 * b + c;
                let dl = if denom < 0.0 { (0.5 * (a - c) / denom).clamp(-0.5, 0.5) } else { 0.0 };
                let mut peak = self.sinc_at(lag as f64 + dl, r0).max(b);
                if peak > 1.0 {
                    peak = 1.0 / peak;
                }
                let lag_f = lag as f64 + dl;
                let f0_hz = self.rate_hz / lag_f;
                if f0_hz < s.min_f0_hz || f0_hz > s.max_f0_hz {
                    continue;
                }
                best_r = best_r.max(peak);
                // The octave cost favours the highest of near-equal candidates: a perfectly
                // periodic signal also correlates at 2, 3… periods.
                let strength = peak - s.octave_cost * (s.max_f0_hz / f0_hz).log2();
                voiced.push(Candidate { f0_hz, log2_f0: f0_hz.log2(), strength });
            }
        }
        crate::order::sort_by_key(&mut voiced, |c| -c.strength);
        voiced.truncate(s.max_candidates.saturating_sub(1).max(1));
        out.extend_from_slice(&voiced);
        self.voiced = voiced;
        best_r
    }

    /// The normalised autocorrelation at a fractional lag, by sin(x)/x interpolation with a
    /// smooth polynomial taper. `sin(π(δ − k)) = (−1)^k sin(πδ)`, so one sine serves all taps.
    fn sinc_at(&self, lag_f: f64, r0: f64) -> f64 {
        const DEPTH: isize = 8;
        let centre = lag_f.floor() as isize;
        let frac = lag_f - centre as f64;
        if frac.abs() < 1e-9 {
            return self.ac[centre as usize] as f64 / r0 * self.inv_window_ac[centre as usize];
        }
        let sin_frac = (std::f64::consts::PI * frac).sin();
        let mut sum = 0.0;
        for k in centre - DEPTH + 1..=centre + DEPTH {
            if k < 0 || k as usize > self.max_lag + 1 {
                continue;
            }
            let d = lag_f - k as f64;
            let sign = if (centre - k) % 2 == 0 { 1.0 } else { -1.0 };
            let sinc = sign * sin_frac / (std::f64::consts::PI * d);
            let u = d / DEPTH as f64;
            let taper = (1.0 - u * u) * (1.0 - u * u);
            sum += self.ac[k as usize] as f64 * self.inv_window_ac[k as usize] * sinc * taper;
        }
        sum / r0
    }

    /// Highest-scoring path: sum of strengths minus transition costs.
    fn viterbi(&self, cands: &Candidates) -> Vec<usize> {
        let s = &self.settings;
        let time_correction = 0.01 / s.hop_s;
        let (vu, oj) = (s.voiced_unvoiced_cost * time_correction, s.octave_jump_cost * time_correction);
        let n = cands.len();
        if n == 0 {
            return Vec::new();
        }
        let mut score: Vec<f64> = cands.frame(0).iter().map(|c| c.strength).collect();
        let mut next: Vec<f64> = Vec::new();
        // Best predecessor of each candidate, laid out like `cands.all`.
        let mut back = vec![0usize; cands.all.len()];
        for i in 1..n {
            let prev = cands.frame(i - 1);
            next.clear();
            for (c, from) in cands.frame(i).iter().zip(&mut back[cands.start[i]..cands.start[i + 1]]) {
                let mut best = f64::NEG_INFINITY;
                let mut arg = 0;
                for (k, p) in prev.iter().enumerate() {
                    let cost = match (p.f0_hz > 0.0, c.f0_hz > 0.0) {
                        (false, false) => 0.0,
                        (true, true) => oj * (p.log2_f0 - c.log2_f0).abs(),
                        _ => vu,
                    };
                    let v = score[k] - cost;
                    if v > best {
                        best = v;
                        arg = k;
                    }
                }
                next.push(best + c.strength);
                *from = arg;
            }
            std::mem::swap(&mut score, &mut next);
        }
        let mut path = vec![0usize; n];
        let mut k = score.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).map(|(k, _)| k).unwrap_or(0);
        for i in (0..n).rev() {
            path[i] = k;
            k = back[cands.start[i] + k];
        }
        path
    }
}

/// Each frame's share of energy within ±[`TONE_PEAK_BINS`] of its strongest bin, from the
/// power spectra of a frame pair (|A|² real, |B|² imaginary, bins 0..=N/2).
fn peak_shares(power: &[Complex<f32>]) -> [f64; 2] {
    // One pass for both frames: totals, and each frame's strongest bin.
    let (mut total, mut peak, mut at) = ([0.0f32; 2], [0.0f32; 2], [0usize; 2]);
    for (k, z) in power.iter().enumerate() {
        total[0] += z.re;
        total[1] += z.im;
        if z.re > peak[0] {
            (peak[0], at[0]) = (z.re, k);
        }
        if z.im > peak[1] {
            (peak[1], at[1]) = (z.im, k);
        }
    }
    std::array::from_fn(|slot| {
        if total[slot] <= 0.0 {
            return 0.0;
        }
        let lobe =
            &power[at[slot].saturating_sub(TONE_PEAK_BINS)..(at[slot] + TONE_PEAK_BINS + 1).min(power.len())];
        let part = |z: &Complex<f32>| if slot == 0 { z.re } else { z.im };
        (lobe.iter().map(part).sum::<f32>() / total[slot]) as f64
    })
}

/// Takes the voiced candidates (and the periodicity) from every frame of a steady tone
/// (see [`TONE_PEAK_FRACTION`]), leaving the path only the unvoiced one there; returns
/// which frames those are.
fn silence_tones(candidates: &mut Candidates, periodicity: &mut [f64], peak_fractions: &[f64]) -> Vec<bool> {
    let mut tones = vec![false; peak_fractions.len()];
    let mut i = 0;
    while i < peak_fractions.len() {
        let run = peak_fractions[i..].iter().take_while(|&&q| q >= TONE_PEAK_FRACTION).count();
        if run >= TONE_MIN_FRAMES {
            // With the frames whose windows reach into the tone from either side (their
            // spectra are the tone's, cut off).
            let (lo, hi) =
                (i.saturating_sub(TONE_EDGE_FRAMES), (i + run + TONE_EDGE_FRAMES).min(peak_fractions.len()));
            for frame in lo..hi {
                // The frame's first candidate is the unvoiced one.
                for c in &mut candidates.all[candidates.start[frame] + 1..candidates.start[frame + 1]] {
                    c.strength = -1e30;
                }
                periodicity[frame] = 0.0;
                tones[frame] = true;
            }
        }
        i += run.max(1);
    }
    tones
}

/// The smallest even length ≥ `n` of the form 2^a·3^b (both cheap for the FFT).
fn fast_fft_len(n: usize) -> usize {
    let mut best = n.next_power_of_two();
    let mut p3 = 1;
    while p3 < best {
        let mut m = p3;
        while m < n {
            m *= 2;
        }
        if m % 2 == 0 && m < best {
            best = m;
        }
        p3 *= 3;
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pulse_train(rate: f64, f0: impl Fn(f64) -> f64, dur_s: f64) -> Vec<f32> {
        // Impulses through a damped resonator at 700 Hz: a crude vowel.
        let n = (dur_s * rate) as usize;
        let mut x = vec![0.0f32; n];
        let mut phase = 0.0;
        for (i, v) in x.iter_mut().enumerate() {
            let t = i as f64 / rate;
            phase += f0(t) / rate;
            if phase >= 1.0 {
                phase -= 1.0;
                *v = 1.0;
            }
        }
        let (r, w) = (0.97f64, 2.0 * std::f64::consts::PI * 700.0 / rate);
        let (a1, a2) = (2.0 * r * w.cos(), -r * r);
        let (mut y1, mut y2) = (0.0, 0.0);
        for v in x.iter_mut() {
            let y = *v as f64 + a1 * y1 + a2 * y2;
            y2 = y1;
            y1 = y;
            *v = (y * 0.05) as f32;
        }
        x
    }

    #[test]
    fn steady_pitch_is_found() {
        let rate = 5000.0;
        // Periods of whole samples, so the impulse train itself has no jitter.
        for &f in &[5000.0 / 60.0, 125.0, 200.0, 312.5, 5000.0 / 11.0] {
            let x = pulse_train(rate, |_| f, 1.0);
            let mut t = PitchTracker::new(PitchSettings::default(), rate).unwrap();
            let frames = t.track(&x, 100, 0.0, &mut |_| true).unwrap();
            let mid = &frames[10..90];
            assert!(mid.iter().all(|p| p.f0_hz > 0.0), "{f}: unvoiced frames");
            for p in mid {
                assert!((p.f0_hz - f).abs() / f < 0.01, "{f}: got {}", p.f0_hz);
            }
        }
    }

    #[test]
    fn silence_is_unvoiced() {
        let mut t = PitchTracker::new(PitchSettings::default(), 5000.0).unwrap();
        let frames = t.track(&vec![0.0; 5000], 100, 0.0, &mut |_| true).unwrap();
        assert!(frames.iter().all(|p| p.f0_hz == 0.0));
    }

    #[test]
    fn rejects_impossible_ranges() {
        let s = PitchSettings { min_f0_hz: 500.0, max_f0_hz: 60.0, ..Default::default() };
        assert!(PitchTracker::new(s, 5000.0).is_err());
    }
}
