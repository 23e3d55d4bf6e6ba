//! The analysis pipeline: samples at any rate → resampled to 10 kHz → pitch path →
//! segments → glottal pulses → per-pulse moments. [`Analyzer`] owns its FFT plans,
//! filters and buffers, so analysing many inputs allocates only for the results.

use crate::moments::MomentAnalyzer;
use crate::pitch::{PitchFrame, PitchSettings, PitchTracker};
use crate::resample::{dot, Resampler};
use crate::segment::{classify_frames, segments_from_frames, silence_threshold_db, FrameAnalyzer, SILENT_DB};
use crate::{AcousticFrame, Analysis, AnalysisSettings, Error, Pulse, Result, SegmentKind};

/// Internal analysis rate. 10 kHz keeps the whole 0–4 kHz moment band clear of the
/// anti-aliasing filter while keeping every stage cheap.
pub const ANALYSIS_RATE_HZ: u32 = 10_000;
/// The pitch tracker runs on a further halved signal: the autocorrelation only needs
/// the low harmonics, and half the rate is half the work.
pub const PITCH_RATE_HZ: u32 = 5_000;
/// Frame step of the pitch path, segmentation and acoustic features.
pub const HOP_S: f64 = 0.01;
/// Input rates accepted.
pub const MIN_RATE_HZ: u32 = 8_000;
pub const MAX_RATE_HZ: u32 = 192_000;
/// FFT length for pulse spectra (holds a 60 Hz period at 10 kHz).
const MOMENT_FFT_LEN: usize = 256;
const FRAME_FFT_LEN: usize = 128;
const DIGITAL_SILENCE_DBFS: f64 = -160.0;

/// A reusable analysis engine.
pub struct Analyzer {
    settings: AnalysisSettings,
    input_resampler: Option<Resampler>,
    pub(crate) decimator: Resampler,
    pub(crate) pitch: PitchTracker,
    moments: MomentAnalyzer,
    frames: FrameAnalyzer,
    x_analysis: Vec<f32>,
    x_pitch: Vec<f32>,
    /// For windows of a stream: the loudest the stream has been (see [`Analyzer::set_reference_peak`]).
    pub(crate) reference_peak: f32,
    /// Long inputs are analysed in blocks of this many frames (see [`crate::stream`]).
    pub(crate) block_frames: usize,
    /// Inputs of at most this many frames are analysed as a whole.
    pub(crate) whole_max_frames: usize,
    /// Scratch of the epoch search, reused between calls.
    values: Vec<f64>,
}

impl Analyzer {
    pub fn new(settings: AnalysisSettings) -> Result<Self> {
        let s = &settings;
        if !(s.min_f0_hz.is_finite()
            && s.max_f0_hz.is_finite()
            && s.min_f0_hz >= 40.0
            && s.max_f0_hz <= 1000.0)
        {
            return Err(Error::InvalidInput(format!(
                "pitch range {}–{} Hz must lie within 40–1000 Hz",
                s.min_f0_hz, s.max_f0_hz
            )));
        }
        let rate = ANALYSIS_RATE_HZ as f64;
        let pitch_settings =
            PitchSettings { min_f0_hz: s.min_f0_hz, max_f0_hz: s.max_f0_hz, ..PitchSettings::default() };
        let n_fft = ((rate / s.min_f0_hz).ceil() as usize + 1).next_power_of_two().max(MOMENT_FFT_LEN);
        Ok(Analyzer {
            decimator: Resampler::new(ANALYSIS_RATE_HZ, PITCH_RATE_HZ, 2_000.0)?,
            pitch: PitchTracker::new(pitch_settings, PITCH_RATE_HZ as f64)?,
            moments: MomentAnalyzer::new(rate, n_fft, s.band_max_khz, s.pre_emphasis)?
                .with_density(s.spectrum),
            frames: FrameAnalyzer::new(rate, FRAME_FFT_LEN),
            input_resampler: None,
            x_analysis: Vec::new(),
            x_pitch: Vec::new(),
            reference_peak: 0.0,
            block_frames: crate::stream::frames_for(crate::stream::DEFAULT_BLOCK_S),
            whole_max_frames: crate::stream::frames_for(crate::stream::DEFAULT_WHOLE_MAX_S),
            values: Vec::new(),
            settings,
        })
    }

    pub fn settings(&self) -> &AnalysisSettings {
        &self.settings
    }

    /// When the samples analysed are a window of a longer stream (live input), judge levels
    /// and voicing against `peak` — the stream's recent loudest absolute sample — instead of
    /// the window's own loudest, so a quiet window is not mistaken for a loud one. 0 turns
    /// it off (a file is its own reference).
    pub fn set_reference_peak(&mut self, peak: f32) {
        self.reference_peak = if peak.is_finite() { peak.abs() } else { 0.0 };
    }

    /// Analyse mono samples at `sample_rate_hz` ([`MIN_RATE_HZ`]–[`MAX_RATE_HZ`]).
    pub fn analyze(&mut self, samples: &[f32], sample_rate_hz: u32) -> Result<Analysis> {
        self.analyze_with_progress(samples, sample_rate_hz, &mut |_| true)
    }

    /// As [`Analyzer::analyze`], calling `progress(fraction)` now and then; returning
    /// `false` from it cancels the analysis with an error.
    pub fn analyze_with_progress(
        &mut self,
        samples: &[f32],
        sample_rate_hz: u32,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<Analysis> {
        validate(samples, sample_rate_hz)?;
        let duration_s = samples.len() as f64 / sample_rate_hz as f64;
        if crate::stream::is_long(self, samples.len(), sample_rate_hz) {
            // Validated above: the blocks need not be checked again.
            return crate::stream::analyze_slice(self, samples, sample_rate_hz, progress);
        }
        if !progress(0.0) {
            return Err(cancelled());
        }
        self.resample_input(samples, sample_rate_hz)?;
        if !progress(0.25) {
            return Err(cancelled());
        }
        self.decimator.process(&self.x_analysis, &mut self.x_pitch);
        let n_frames = ((duration_s / HOP_S).ceil() as usize).max(1);
        let pitch_frames =
            self.pitch.track(&self.x_pitch, n_frames, self.reference_peak as f64, &mut |i| {
                progress(0.3 + 0.55 * i as f64 / n_frames as f64)
            })?;
        let x = std::mem::take(&mut self.x_analysis);
        let mut frames = Vec::with_capacity(n_frames);
        self.raw_frames(&x, 0, 0, &pitch_frames, &mut frames);
        finish_frames(&mut frames, self.reference_peak);
        let kinds: Vec<SegmentKind> = frames.iter().map(|f| f.kind).collect();
        let segments = segments_from_frames(&kinds, HOP_S, duration_s);
        if !progress(0.9) {
            self.x_analysis = x;
            return Err(cancelled());
        }
        let mut epochs = Vec::new();
        find_epochs(&x, 0, x.len(), &frames, 0, &mut self.values, &mut epochs);
        let mut pulses = Vec::with_capacity(epochs.len());
        for group in epochs.chunks(8) {
            self.pulse_pairs(&x, 0, group, &mut pulses);
        }
        self.x_analysis = x;
        progress(1.0);
        Ok(Analysis { sample_rate_hz, duration_s, segments, pulses, frames })
    }

    /// The input resampler for `rate`, designed on first use and kept while the rate stays.
    pub(crate) fn input_resampler(&mut self, rate: u32) -> Result<&Resampler> {
        let reuse = matches!(&self.input_resampler, Some(r) if r.in_rate_hz() == rate);
        if !reuse {
            let passband = (0.45 * rate as f64).min(self.settings.band_max_khz * 1000.0);
            self.input_resampler = Some(Resampler::new(rate, ANALYSIS_RATE_HZ, passband)?);
        }
        Ok(self.input_resampler.as_ref().expect("designed above"))
    }

    /// The input at the analysis rate, DC-blocked on the way (the operations of
    /// [`dc_block_from`] from the start of the signal).
    fn resample_input(&mut self, samples: &[f32], rate: u32) -> Result<()> {
        let mut out = std::mem::take(&mut self.x_analysis);
        self.input_resampler(rate)?.process_blocking_dc(samples, &mut out, true);
        self.x_analysis = out;
        Ok(())
    }

    /// Appends the frames `first .. first + pitch.len()` (with their pitch `pitch`) to `out`,
    /// their spectra from `x`, the analysis-rate signal from sample `x0` on; levels stay in
    /// dB full scale and kinds say only voiced or not until [`finish_frames`]. `first` must
    /// be even: frames are transformed in (even, odd) pairs, as for the whole signal.
    pub(crate) fn raw_frames(
        &mut self,
        x: &[f32],
        x0: usize,
        first: usize,
        pitch: &[PitchFrame],
        out: &mut Vec<AcousticFrame>,
    ) {
        let hop = (HOP_S * ANALYSIS_RATE_HZ as f64).round() as usize;
        let centre = |i: usize| (i * hop + hop / 2).saturating_sub(x0);
        // Four frame pairs per batch transform (see `FrameAnalyzer::frame_pairs`).
        let mut spectra = [(crate::segment::SILENT_SPECTRUM, crate::segment::SILENT_SPECTRUM); 4];
        for (g, group) in pitch.chunks(8).enumerate() {
            let i0 = first + 8 * g;
            let pairs = group.len().div_ceil(2);
            let centres: [(usize, usize); 4] =
                std::array::from_fn(|j| (centre(i0 + 2 * j), centre(i0 + 2 * j + 1)));
            self.frames.frame_pairs(x, &centres[..pairs], hop, &mut spectra);
            for (j, p) in group.iter().enumerate() {
                let i = i0 + j;
                let s = if j % 2 == 0 { spectra[j / 2].0 } else { spectra[j / 2].1 };
                out.push(AcousticFrame {
                    t_s: (i as f64 + 0.5) * HOP_S,
                    level_db: s.level_dbfs,
                    periodicity: p.periodicity,
                    f0_hz: p.f0_hz,
                    centroid_khz: s.centroid_khz,
                    high_band_ratio: s.high_band_ratio,
                    // A steady tone is not speech: silence, whatever its level (kept by
                    // `finish_frames`).
                    kind: if p.tone {
                        SegmentKind::Silence
                    } else if p.f0_hz > 0.0 {
                        SegmentKind::Voiced
                    } else {
                        SegmentKind::Unvoiced
                    },
                });
            }
        }
    }

    /// Moments of epochs `a` and `b` (one transform) of `x`, the analysis-rate signal from
    /// sample `x0` on, appended to `out` as pulses.
    pub(crate) fn pulse_pair(
        &mut self,
        x: &[f32],
        x0: usize,
        a: Epoch,
        b: Option<Epoch>,
        out: &mut Vec<Pulse>,
    ) {
        let both = [a, b.unwrap_or(a)];
        self.pulse_pairs(x, x0, &both[..1 + b.is_some() as usize], out);
    }

    /// [`pulse_pair`](Self::pulse_pair) for `epochs` taken two by two (up to eight, the last
    /// possibly alone), in one batch transform.
    pub(crate) fn pulse_pairs(&mut self, x: &[f32], x0: usize, epochs: &[Epoch], out: &mut Vec<Pulse>) {
        debug_assert!(epochs.len() <= 8, "a batch holds four pairs");
        let rate = ANALYSIS_RATE_HZ as f64;
        let span = |e: &Epoch| (e.2 - x0, e.3);
        let mut pairs = [((0, 0), None); 4];
        for (p, two) in pairs.iter_mut().zip(epochs.chunks(2)) {
            *p = (span(&two[0]), two.get(1).map(span));
        }
        let mut moments = [(None, None); 4];
        self.moments.pulse_pairs(x, &pairs[..epochs.len().div_ceil(2).min(4)], &mut moments);
        for (two, &(ma, mb)) in epochs.chunks(2).zip(&moments) {
            for (ep, m) in [(Some(two[0]), ma), (two.get(1).copied(), mb)] {
                if let (Some((t_e, period, _, _)), Some(m)) = (ep, m) {
                    let period_s = period / rate;
                    out.push(Pulse {
                        t_s: t_e / rate,
                        period_s,
                        f0_hz: 1.0 / period_s,
                        mean_khz: m.mean_khz,
                        variance_khz2: m.variance_khz2,
                    });
                }
            }
        }
    }

    /// Samples a pulse's moments read: the pre-emphasis predecessor and at most one FFT length.
    pub(crate) fn moment_span(&self) -> usize {
        self.moments.n_fft() + 1
    }
}

/// (epoch in samples, period in samples, first sample, length) of one pulse.
pub(crate) type Epoch = (f64, f64, usize, usize);

/// Levels relative to the loudest frame (or `reference_peak`), the adaptive silence threshold
/// and the frame kinds, for frames made by [`Analyzer::raw_frames`].
pub(crate) fn finish_frames(frames: &mut [AcousticFrame], reference_peak: f32) {
    // A full-scale sine of amplitude `peak` has RMS peak/√2.
    let reference_db = if reference_peak > 0.0 {
        20.0 * (reference_peak as f64 / std::f64::consts::SQRT_2).log10()
    } else {
        f64::NEG_INFINITY
    };
    let max_db = frames.iter().map(|f| f.level_db).fold(reference_db, f64::max);
    // Digital silence (below −160 dBFS: true zeros and filter round-off) is silence whatever the
    // loudest frame is; everything else is judged relative to the recording itself.
    let relative: Vec<f64> = frames
        .iter()
        .map(|f| if f.level_db < DIGITAL_SILENCE_DBFS { SILENT_DB } else { f.level_db - max_db })
        .collect();
    let threshold = silence_threshold_db(&relative);
    let voiced: Vec<bool> = frames.iter().map(|f| f.f0_hz > 0.0).collect();
    let kinds = classify_frames(&voiced, &relative, threshold);
    for ((f, r), kind) in frames.iter_mut().zip(relative).zip(kinds) {
        f.level_db = if r.is_finite() { r.max(-200.0) } else { -200.0 };
        if f.kind != SegmentKind::Silence {
            f.kind = kind;
        }
    }
}

/// Glottal pulses through each voiced run of `frames` (frame `first` onwards): epochs one
/// local period apart, each snapped to the waveform's main excitation peak within ±20–25 %
/// of a period. `x` holds the analysis-rate signal from sample `x0` on, far enough around
/// the runs for every read (the whole signal, or a block with margins); `total` is the
/// whole signal's length. Positions are absolute, so a block gives the whole signal's bits.
pub(crate) fn find_epochs(
    x: &[f32],
    x0: usize,
    total: usize,
    frames: &[AcousticFrame],
    first: usize,
    values: &mut Vec<f64>,
    epochs: &mut Vec<Epoch>,
) {
    let rate = ANALYSIS_RATE_HZ as f64;
    let hop = HOP_S * rate;
    let at = |j: usize| j.checked_sub(x0).and_then(|r| x.get(r)).copied();
    let mut i = 0;
    while i < frames.len() {
        if frames[i].kind != SegmentKind::Voiced {
            i += 1;
            continue;
        }
        let i0 = i;
        while i < frames.len() && frames[i].kind == SegmentKind::Voiced {
            i += 1;
        }
        let run = &frames[i0..i];
        // Absolute frame indices of the run's ends.
        let (g0, g1) = (first + i0, first + i);
        let s0 = (g0 as f64 * hop) as usize;
        let s1 = ((g1 as f64 * hop) as usize).min(total);
        // Period in samples at sample position `pos`, from the run's f0 contour.
        let period_at = |pos: usize| -> f64 {
            let fpos = (pos as f64 / hop - 0.5 - g0 as f64).clamp(0.0, (run.len() - 1) as f64);
            let k = fpos.floor() as usize;
            let k1 = (k + 1).min(run.len() - 1);
            let w = fpos - k as f64;
            let f0 = run[k].f0_hz * (1.0 - w) + run[k1].f0_hz * w;
            rate / f0
        };
        let sign = dominant_polarity(&x[s0 - x0..(s1 - x0).min(x.len())], period_at(s0));
        // Anchor on the main excitation peak of the first period: the sample whose comb
        // of up to four successive periods sums highest, so a one-off transient at the
        // start of the run (an onset click, the edge of a live window) cannot win.
        let t0 = period_at(s0);
        let first_end = (s0 + t0.ceil() as usize).min(s1).max(s0 + 1).min(total);
        let teeth = (((s1 - s0) as f64 / t0) as usize).clamp(1, 4);
        let mut offsets = [0usize; 4];
        for (k, o) in offsets.iter_mut().enumerate().take(teeth) {
            *o = (k as f64 * t0).round() as usize;
        }
        let comb =
            |j: usize| -> f32 { offsets[..teeth].iter().map(|&o| at(j + o).map_or(0.0, |v| sign * v)).sum() };
        let mut e = s0;
        let mut best = f32::NEG_INFINITY;
        for j in s0..first_end {
            let c = comb(j);
            if c > best {
                best = c;
                e = j;
            }
        }
        // Exact epoch time in samples (sub-sample), `e` its integer part for indexing.
        let mut t_e = e as f64;
        let lead = (0.1 * t0).round() as usize;
        loop {
            let t = period_at(e);
            let step = next_period(x, e - x0, t, values);
            let period = step.unwrap_or(t);
            let len = period.round().max(1.0) as usize;
            // The pulse's window opens a tenth of a period before the excitation peak,
            // where the previous pulse has decayed: a rectangular cut there barely
            // changes the spectrum, whereas a cut through the peak makes one sample of
            // epoch jitter move the moments.
            // (One lead per run, so successive pulses still tile without overlap.)
            if e >= lead && e - lead + len <= total {
                epochs.push((t_e - lead as f64, period, e - lead, len));
            }
            match step {
                Some(p) if (t_e + p).round() < s1 as f64 => {
                    t_e += p;
                    e = t_e.round() as usize;
                }
                _ => break,
            }
        }
    }
}

/// The lag (in samples, sub-sample precise) at which the period starting at `e` repeats:
/// the normalised cross-correlation of `x[e..e+T]` with the next period, searched within
/// ±10 % of the pitch path's period `t`. Following the waveform's own similarity keeps
/// the epochs locked through competing peaks and clipped (flat-topped) pulses.
/// `values` is scratch space, reused between calls.
fn next_period(x: &[f32], e: usize, t: f64, values: &mut Vec<f64>) -> Option<f64> {
    let w = t.round() as usize;
    let lo = (0.9 * t).floor() as usize;
    let hi = (1.1 * t).ceil() as usize;
    if w < 2 || e + hi + w + 1 > x.len() {
        return None;
    }
    let a = &x[e..e + w];
    // Energy of the candidate period, slid along one sample per lag.
    let mut energy = dot(&x[e + lo - 1..e + lo - 1 + w], &x[e + lo - 1..e + lo - 1 + w]) as f64;
    values.clear();
    for lag in lo - 1..=hi + 1 {
        if lag > lo - 1 {
            let (out, inn) = (x[e + lag - 1] as f64, x[e + lag + w - 1] as f64);
            // `f64::max` without its NaN test (none here), which the browser runs as a call.
            let e = energy - out * out + inn * inn;
            energy = if e < 0.0 { 0.0 } else { e };
        }
        let b = &x[e + lag..e + lag + w];
        values.push(if energy > 0.0 { dot(a, b) as f64 / energy.sqrt() } else { 0.0 });
    }
    let mut best = 1;
    for k in 1..values.len() - 1 {
        if values[k] > values[best] {
            best = k;
        }
    }
    let (ym, y0, yp) = (values[best - 1], values[best], values[best + 1]);
    let denom = ym - 2.0 * y0 + yp;
    let delta = if denom < 0.0 { (0.5 * (ym - yp) / denom).clamp(-0.5, 0.5) } else { 0.0 };
    Some((lo - 1 + best) as f64 + delta)
}

/// +1 when positive peaks dominate the run, −1 when negative ones do.
fn dominant_polarity(x: &[f32], period: f64) -> f32 {
    let step = (period.round() as usize).max(1);
    let (mut pos, mut neg) = (0.0f64, 0.0f64);
    // `f32::max` without its NaN test (the running maximum never is one), which the WASM
    // build otherwise makes a call or a double select per sample.
    let max = |m: f32, v: f32| if m < v { v } else { m };
    for chunk in x.chunks(step) {
        pos += chunk.iter().fold(0.0f32, |m, &v| max(m, v)) as f64;
        neg += chunk.iter().fold(0.0f32, |m, &v| max(m, -v)) as f64;
    }
    if neg > pos {
        -1.0
    } else {
        1.0
    }
}

/// One-pole DC blocker (−3 dB near 8 Hz at 10 kHz): a DC offset must not move the moments.
/// Over a block, continuing from a previous block's last input and output (`None` at the
/// start: the first sample is its own predecessor); returns the state after `x`. (The whole
/// signal's is run by [`Resampler::process_blocking_dc`] as it resamples.)
pub(crate) fn dc_block_from(x: &mut [f32], prev_in: Option<f32>, prev_out: f32) -> (Option<f32>, f32) {
    let Some(mut prev_in) = prev_in.or(x.first().copied()) else {
        return (None, prev_out);
    };
    let mut prev_out = prev_out;
    for v in x.iter_mut() {
        let y = dc_block_step(*v, prev_in, prev_out);
        prev_in = *v;
        prev_out = y;
        *v = y;
    }
    (Some(prev_in), prev_out)
}

/// One output of the DC blocker: `v − prev_in + 0.995·prev_out`.
#[inline]
pub(crate) fn dc_block_step(v: f32, prev_in: f32, prev_out: f32) -> f32 {
    v - prev_in + 0.995 * prev_out
}

pub(crate) fn cancelled() -> Error {
    Error::InvalidInput("analysis cancelled".into())
}

/// Reject what cannot be analysed, naming the problem.
pub fn validate(samples: &[f32], sample_rate_hz: u32) -> Result<()> {
    validate_rate(sample_rate_hz)?;
    if samples.is_empty() {
        return Err(Error::InvalidInput("there are no samples".into()));
    }
    validate_block(samples, 0, sample_rate_hz)
}

pub(crate) fn validate_rate(sample_rate_hz: u32) -> Result<()> {
    if !(MIN_RATE_HZ..=MAX_RATE_HZ).contains(&sample_rate_hz) {
        return Err(Error::InvalidInput(format!(
            "sample rate {sample_rate_hz} Hz is outside the supported {MIN_RATE_HZ}–{MAX_RATE_HZ} Hz"
        )));
    }
    Ok(())
}

/// The sample checks of [`validate`] for `samples`, which start at sample `offset` of the input.
pub(crate) fn validate_block(samples: &[f32], offset: usize, sample_rate_hz: u32) -> Result<()> {
    // Chunk by chunk without early exit (vectorises); the position only for a failing chunk.
    // Beyond non-finite samples, finite ones near f32::MAX are refused too (found by
    // fuzzing: they overflow frame energies to inf and spectral centroids to NaN).
    const CHUNK: usize = 1024;
    // The bits of |v| order like |v| for every float, and those of infinity and of every NaN
    // are above those of any finite value: one integer compare catches all three, and a
    // chunk's check is an unsigned max reduction, which vectorises (the float compares and a
    // boolean fold did not). 60 s at 44.1 kHz in the lite module under Node: 2.3 → 1.5 ms,
    // about the time to read its 10 MB (more accumulator lanes gained nothing).
    const LIMIT_BITS: u32 = MAX_ABS_SAMPLE.to_bits();
    let magnitude_bits = |v: &f32| v.to_bits() & 0x7fff_ffff;
    let unusable = |v: &f32| magnitude_bits(v) > LIMIT_BITS;
    let bad_chunk =
        samples.chunks(CHUNK).position(|c| c.iter().map(magnitude_bits).fold(0, u32::max) > LIMIT_BITS);
    if let Some(k) =
        bad_chunk.and_then(|c| samples[c * CHUNK..].iter().position(unusable).map(|i| c * CHUNK + i))
    {
        let i = offset + k;
        let at_s = i as f64 / sample_rate_hz as f64;
        return Err(Error::InvalidInput(if samples[k].is_finite() {
            format!(
                "sample {i} (at {at_s:.3} s) is {}, far outside the ±1 range of audio (limit ±{MAX_ABS_SAMPLE})",
                samples[k]
            )
        } else {
            format!("sample {i} (at {at_s:.3} s) is not a finite number")
        }));
    }
    Ok(())
}

/// Largest sample magnitude analysed: 60 dB above full scale. Audio lies within about ±1;
/// far beyond it is a wrong format or gain, not a voice.
pub const MAX_ABS_SAMPLE: f32 = 1000.0;

/// One-shot convenience wrapper around [`Analyzer`].
pub fn analyze(samples: &[f32], sample_rate_hz: u32, settings: &AnalysisSettings) -> Result<Analysis> {
    Analyzer::new(settings.clone())?.analyze(samples, sample_rate_hz)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What the float compares the check replaced say of `v`.
    fn refused(v: f32) -> bool {
        v.is_nan() || v.abs() > MAX_ABS_SAMPLE
    }

    #[test]
    fn dc_blocking_while_resampling_gives_the_bits_of_blocking_after() {
        let x: Vec<f32> =
            (0..30_011).map(|i| ((i * 7919 % 2003) as f32 / 1001.0 - 1.0) * 0.8 + 0.1).collect();
        for rate in [44_100, 48_000, 16_000, ANALYSIS_RATE_HZ] {
            let r = Resampler::new(rate, ANALYSIS_RATE_HZ, 4_000.0).unwrap();
            let (mut fused, mut apart) = (Vec::new(), Vec::new());
            r.process_blocking_dc(&x, &mut fused, true);
            r.process(&x, &mut apart);
            dc_block_from(&mut apart, None, 0.0);
            assert_eq!(fused.len(), apart.len());
            assert!(fused.iter().zip(&apart).all(|(g, w)| g.to_bits() == w.to_bits()), "{rate} Hz");
        }
    }

    #[test]
    fn the_bit_compare_refuses_what_the_float_compares_did() {
        let next_up = f32::from_bits(MAX_ABS_SAMPLE.to_bits() + 1);
        let edge = [0.0, -0.0, 1.0, -1.0, MAX_ABS_SAMPLE, -MAX_ABS_SAMPLE, next_up, -next_up, 1e30, f32::MAX];
        let odd = [f32::MIN_POSITIVE, 1e-45, f32::INFINITY, -f32::INFINITY, f32::NAN, -f32::NAN];
        let nan_payload = [f32::from_bits(0x7f80_0001), f32::from_bits(0xffc0_1234)];
        for v in edge.into_iter().chain(odd).chain(nan_payload) {
            assert_eq!(validate_block(&[v], 0, 16_000).is_err(), refused(v), "{v} ({:#x})", v.to_bits());
        }
    }

    #[test]
    fn bad_samples_are_named_wherever_they_are() {
        let n = 5000;
        let cases = [
            (f32::NAN, "is not a finite number".to_string()),
            (f32::INFINITY, "is not a finite number".to_string()),
            (-f32::INFINITY, "is not a finite number".to_string()),
            (-1500.0, format!("is -1500, far outside the ±1 range of audio (limit ±{MAX_ABS_SAMPLE})")),
        ];
        for (bad, says) in cases {
            // Chunk edges (1024), the first and last sample, and a second bad one later.
            for at in [0, 1, 1023, 1024, 1025, 2047, 2048, 4095, n - 1] {
                let mut samples = vec![0.25f32; n];
                samples[at] = bad;
                if at + 7 < n {
                    samples[at + 7] = f32::NAN;
                }
                let Err(Error::InvalidInput(m)) = validate_block(&samples, 0, 16_000) else {
                    panic!("{bad} at {at} accepted");
                };
                let at_s = at as f64 / 16_000.0;
                assert_eq!(m, format!("sample {at} (at {at_s:.3} s) {says}"));
                // A block starting later in the input names the input's sample.
                let Err(Error::InvalidInput(m)) = validate_block(&samples, 48_000, 16_000) else {
                    panic!("{bad} at {at} accepted");
                };
                let at_s = (at + 48_000) as f64 / 16_000.0;
                assert_eq!(m, format!("sample {} (at {at_s:.3} s) {says}", at + 48_000));
            }
        }
        let mut fine = vec![0.25f32; n];
        fine[1024] = MAX_ABS_SAMPLE;
        fine[3000] = -MAX_ABS_SAMPLE;
        assert!(validate_block(&fine, 0, 16_000).is_ok());
    }
}
