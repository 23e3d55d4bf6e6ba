//! Long inputs analysed block by block, in memory independent of their length.
//!
//! The whole-signal analysis ([`Analyzer::analyze`]) keeps the signal at the analysis and
//! pitch rates, every frame's pitch candidates and the epochs of the whole input at once.
//! Here the input is read twice, a block at a time:
//!
//! 1. **Scan.** The input runs through the resampler, DC blocker and decimator as a stream
//!    (each stage keeps only the samples its filter still needs), and only the sum, minimum
//!    and maximum of the pitch-rate signal are kept: they give the pitch tracker's level
//!    reference, the whole signal's largest `|x − mean|`, exactly as the whole-signal
//!    tracker computes it.
//! 2. **Analysis.** The same stream again, analysed in blocks of about
//!    [`DEFAULT_BLOCK_S`]. Each block's pitch path is tracked a little past its nominal end
//!    and the block is cut at a frame with no voiced candidate — silence or unvoiced, where
//!    every Viterbi path passes through the one unvoiced state, so the paths on either side
//!    are the whole signal's (up to the rounding of the accumulated score). Cut frames are
//!    even, so frames and pulses are transformed in the same pairs as for the whole signal;
//!    the signal is kept a few frames before each block and a fifth of a second past its cut,
//!    enough for every window, epoch search and pulse that reads across it. Frame levels and
//!    the silence threshold, which need the loudest frame and the 10th-percentile level, are
//!    settled when the frames (part of the output) are complete.
//!
//! Every stage reproduces the whole signal's samples bit for bit, so a long input gives the
//! whole-signal analysis except where a block had to be cut inside voicing (no frame without
//! a voiced candidate within a second of its nominal end: a sustained tone, say); those cuts
//! are counted in [`BlockAnalysis::forced_cuts`]. Inputs of at most one block (plus the cut
//! search) take the whole-signal path, unchanged.

use crate::analysis::{
    cancelled, dc_block_from, find_epochs, finish_frames, validate_block, validate_rate, Analyzer, Epoch,
    ANALYSIS_RATE_HZ, HOP_S, PITCH_RATE_HZ,
};
use crate::resample::Resampler;
use crate::segment::segments_from_frames;
use crate::{AcousticFrame, Analysis, Error, Pulse, Result, SegmentKind};

/// Nominal block length of a long input's analysis.
pub const DEFAULT_BLOCK_S: f64 = 30.0;
/// Longest input analysed as a whole by default. The blocks cost a second pass through the
/// resampling chain (about 30 % more time); up to this length the whole signal's
/// intermediates (about 35 % of the input's own samples at 44.1 kHz, some 90 MB at most)
/// are the better trade.
pub const DEFAULT_WHOLE_MAX_S: f64 = 1200.0;
/// Shortest block length [`Analyzer::set_block_s`] accepts.
pub const MIN_BLOCK_S: f64 = 1.0;
/// Frames past a block's nominal end searched for a cut.
const CUT_SEARCH_FRAMES: usize = 100;
/// Frames tracked before a block's first frame, so the tracker's windows (2.5 frames to
/// either side of a centre at the lowest pitch) see the signal there; even.
const LEAD_FRAMES: usize = 6;
/// Analysis-rate samples kept past a block's cut: a voiced run ending at the cut reads up to
/// one period of its anchor comb, 2.2 periods of cross-correlation and a moment window past
/// it (at most about 0.09 s at 40 Hz).
const TAIL_SAMPLES: usize = 2_000;
/// Input samples handed through the signal chain at once.
pub const READ_BLOCK: usize = 1 << 17;

/// Analysis frames in `seconds`, rounded down to an even count.
pub(crate) fn frames_for(seconds: f64) -> usize {
    ((seconds / HOP_S).round() as usize) / 2 * 2
}

fn frame_count(n_samples: usize, sample_rate_hz: u32) -> usize {
    let duration_s = n_samples as f64 / sample_rate_hz as f64;
    ((duration_s / HOP_S).ceil() as usize).max(1)
}

/// Whether `analyzer` analyses `n_samples` at `sample_rate_hz` block by block.
pub(crate) fn is_long(analyzer: &Analyzer, n_samples: usize, sample_rate_hz: u32) -> bool {
    let shortest = analyzer.whole_max_frames.max(analyzer.block_frames + CUT_SEARCH_FRAMES + LEAD_FRAMES);
    frame_count(n_samples, sample_rate_hz) > shortest
}

/// [`Analyzer::analyze_with_progress`] for a long input held in memory: two passes of
/// [`READ_BLOCK`]-sample pieces through a [`BlockAnalysis`].
pub(crate) fn analyze_slice(
    analyzer: &mut Analyzer,
    samples: &[f32],
    sample_rate_hz: u32,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Analysis> {
    let mut blocks = BlockAnalysis::new(analyzer, sample_rate_hz, samples.len())?;
    blocks.validated = true;
    if !progress(0.0) {
        return Err(cancelled());
    }
    while blocks.wants_samples() {
        for piece in samples.chunks(READ_BLOCK) {
            blocks.push(analyzer, piece)?;
            if !progress(blocks.fraction_done()) {
                return Err(cancelled());
            }
        }
    }
    let analysis = blocks.finish(analyzer)?;
    progress(1.0);
    Ok(analysis)
}

impl Analyzer {
    /// Analyse inputs longer than `seconds` (default [`DEFAULT_WHOLE_MAX_S`]) in blocks;
    /// inputs of at most one block are always analysed as a whole.
    pub fn set_whole_max_s(&mut self, seconds: f64) -> Result<()> {
        if !(seconds.is_finite() && seconds >= 0.0) {
            return Err(Error::InvalidInput(format!("whole-input limit {seconds} s must be ≥ 0")));
        }
        self.whole_max_frames = frames_for(seconds.min(1e9));
        Ok(())
    }

    /// Analyse long inputs in blocks of about `seconds` (at least [`MIN_BLOCK_S`]; the default
    /// is [`DEFAULT_BLOCK_S`]).
    pub fn set_block_s(&mut self, seconds: f64) -> Result<()> {
        if !(seconds.is_finite() && seconds >= MIN_BLOCK_S) {
            return Err(Error::InvalidInput(format!(
                "block length {seconds} s must be at least {MIN_BLOCK_S} s"
            )));
        }
        self.block_frames = frames_for(seconds.min(1e9));
        Ok(())
    }

    /// The nominal block length of long inputs, in seconds.
    pub fn block_s(&self) -> f64 {
        self.block_frames as f64 * HOP_S
    }
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// One resampler run over a stream: every output sample is the one [`Resampler::process`]
/// gives for the whole signal. The buffered input always starts on a multiple of `down`
/// input samples, where the resampler's polyphase pattern starts over, so processing the
/// buffer gives the whole signal's outputs wherever their windows lie inside it.
struct StreamStage {
    up: u64,
    down: u64,
    /// Input samples an output's window may reach to either side of its position (the
    /// filter's half length is below 0.3 % of the input rate plus 32 samples for every
    /// resampler the analysis designs; this is twice that).
    reach: usize,
    buffer: Vec<f32>,
    /// Input index of `buffer[0]`.
    buffer_start: usize,
    n_in: usize,
    n_out: usize,
    next_out: usize,
    scratch: Vec<f32>,
}

impl StreamStage {
    fn new(r: &Resampler, n_in: usize) -> Self {
        let (fin, fout) = (r.in_rate_hz() as u64, r.out_rate_hz() as u64);
        let g = gcd(fin, fout);
        StreamStage {
            up: fout / g,
            down: fin / g,
            reach: (fin / 100) as usize + 64,
            buffer: Vec::new(),
            buffer_start: 0,
            n_in,
            n_out: r.output_len(n_in),
            next_out: 0,
            scratch: Vec::new(),
        }
    }

    /// Feed the next input samples; appends to `out` the outputs they complete.
    fn push(&mut self, r: &Resampler, input: &[f32], out: &mut Vec<f32>) {
        self.buffer.extend_from_slice(input);
        let in_end = self.buffer_start + self.buffer.len();
        let end = if in_end >= self.n_in {
            self.n_out
        } else {
            ((in_end.saturating_sub(self.reach) as u64 * self.up / self.down) as usize).min(self.n_out)
        };
        if end <= self.next_out {
            return;
        }
        r.process(&self.buffer, &mut self.scratch);
        let first = (self.buffer_start as u64 * self.up / self.down) as usize;
        out.extend_from_slice(&self.scratch[self.next_out - first..end - first]);
        self.next_out = end;
        // Keep the input from the next output's window on, from a multiple of `down`.
        let needed = ((end as u64 * self.down / self.up) as usize).saturating_sub(self.reach);
        let keep_from = needed / self.down as usize * self.down as usize;
        if keep_from > self.buffer_start {
            self.buffer.drain(..keep_from - self.buffer_start);
            self.buffer_start = keep_from;
        }
    }

    /// Samples held (for the memory tests).
    fn capacity(&self) -> usize {
        self.buffer.capacity() + self.scratch.capacity()
    }
}

/// Input → analysis rate → DC blocker → pitch rate, as a stream.
struct Chain {
    input: StreamStage,
    decimator: StreamStage,
    dc: (Option<f32>, f32),
}

impl Chain {
    fn new(analyzer: &mut Analyzer, sample_rate_hz: u32, n_in: usize) -> Result<Self> {
        let input = StreamStage::new(analyzer.input_resampler(sample_rate_hz)?, n_in);
        let decimator = StreamStage::new(&analyzer.decimator, input.n_out);
        Ok(Chain { input, decimator, dc: (None, 0.0) })
    }

    /// Appends the analysis-rate and pitch-rate samples that `block` completes.
    fn push(
        &mut self,
        analyzer: &mut Analyzer,
        rate: u32,
        block: &[f32],
        x10: &mut Vec<f32>,
        x5: &mut Vec<f32>,
    ) -> Result<()> {
        let start = x10.len();
        self.input.push(analyzer.input_resampler(rate)?, block, x10);
        self.dc = dc_block_from(&mut x10[start..], self.dc.0, self.dc.1);
        self.decimator.push(&analyzer.decimator, &x10[start..], x5);
        Ok(())
    }
}

/// A pulse waiting for its partner in the next block (pulses are transformed in pairs):
/// its epoch and its samples, the pre-emphasis predecessor first.
struct Pending {
    epoch: Epoch,
    samples: Vec<f32>,
}

/// A long input's analysis, fed block by block: the whole input once for the scan, then
/// once more for the analysis (see the module documentation). Inputs short enough for the
/// whole-signal analysis are fed once and analysed as a whole by [`BlockAnalysis::finish`].
///
/// ```text
/// let mut blocks = BlockAnalysis::new(&mut analyzer, rate, n)?;
/// while blocks.wants_samples() {
///     for block in the input from its start { blocks.push(&mut analyzer, block)? }
/// }
/// let analysis = blocks.finish(&mut analyzer)?;
/// ```
pub struct BlockAnalysis {
    sample_rate_hz: u32,
    n_in: usize,
    /// Samples fed in the current pass.
    fed: usize,
    /// 1 scanning, 2 analysing, 3 done.
    pass: u8,
    /// Short input: the samples, analysed as a whole at the end.
    whole: Option<Vec<f32>>,
    /// The samples are known to be valid (checked by the caller).
    validated: bool,
    chain: Chain,
    x10: Vec<f32>,
    x10_start: usize,
    x5: Vec<f32>,
    x5_start: usize,
    n10: usize,
    n5: usize,
    // Scan: sum, minimum and maximum of the pitch-rate signal.
    sum: f64,
    min: f32,
    max: f32,
    global_peak: f64,
    n_frames: usize,
    next_frame: usize,
    frames: Vec<AcousticFrame>,
    pulses: Vec<Pulse>,
    epochs: Vec<Epoch>,
    values: Vec<f64>,
    pending: Option<Pending>,
    pair: Vec<f32>,
    cuts: Vec<usize>,
    forced_cuts: usize,
}

impl BlockAnalysis {
    /// Prepare to analyse `n_samples` mono samples at `sample_rate_hz` with `analyzer`.
    pub fn new(analyzer: &mut Analyzer, sample_rate_hz: u32, n_samples: usize) -> Result<Self> {
        validate_rate(sample_rate_hz)?;
        if n_samples == 0 {
            return Err(Error::InvalidInput("there are no samples".into()));
        }
        let chain = Chain::new(analyzer, sample_rate_hz, n_samples)?;
        let long = is_long(analyzer, n_samples, sample_rate_hz);
        let (n10, n5) = (chain.input.n_out, chain.decimator.n_out);
        Ok(BlockAnalysis {
            sample_rate_hz,
            n_in: n_samples,
            fed: 0,
            pass: if long { 1 } else { 2 },
            whole: (!long).then(Vec::new),
            validated: false,
            chain,
            x10: Vec::new(),
            x10_start: 0,
            x5: Vec::new(),
            x5_start: 0,
            n10,
            n5,
            sum: 0.0,
            min: 0.0,
            max: 0.0,
            global_peak: 0.0,
            n_frames: frame_count(n_samples, sample_rate_hz),
            next_frame: 0,
            frames: Vec::new(),
            pulses: Vec::new(),
            epochs: Vec::new(),
            values: Vec::new(),
            pending: None,
            pair: Vec::new(),
            cuts: Vec::new(),
            forced_cuts: 0,
        })
    }

    /// Whether the input is read twice (long) or once (analysed as a whole).
    pub fn passes(&self) -> usize {
        if self.whole.is_some() {
            1
        } else {
            2
        }
    }

    /// True while the analysis needs (another) pass over the input from its first sample.
    pub fn wants_samples(&self) -> bool {
        self.pass < 3
    }

    /// Rough fraction of the work done (the scan counts for 30 %).
    pub fn fraction_done(&self) -> f64 {
        let fed = self.fed as f64 / self.n_in as f64;
        match (self.pass, self.whole.is_some()) {
            (_, true) => 0.3 * fed.min(1.0),
            (1, _) => 0.3 * fed,
            (2, _) => 0.3 + 0.7 * self.next_frame as f64 / self.n_frames as f64,
            _ => 1.0,
        }
    }

    /// Frames at which blocks were cut (for tests and reports).
    pub fn cuts(&self) -> &[usize] {
        &self.cuts
    }

    /// Cuts that had to be made at a frame with voiced candidates (the result may differ
    /// from the whole-signal analysis around them).
    pub fn forced_cuts(&self) -> usize {
        self.forced_cuts
    }

    /// Samples of signal and scratch held now (bounded by the block length, not the input's).
    pub fn held_samples(&self) -> usize {
        self.x10.capacity()
            + self.x5.capacity()
            + self.chain.input.capacity()
            + self.chain.decimator.capacity()
            + self.pair.capacity()
    }

    /// Feed the next samples of the current pass, in order from the input's first sample.
    pub fn push(&mut self, analyzer: &mut Analyzer, block: &[f32]) -> Result<()> {
        if self.pass > 2 || self.fed + block.len() > self.n_in {
            return Err(Error::InvalidInput(format!(
                "more samples than the {} announced were fed to the analysis",
                self.n_in
            )));
        }
        if !self.validated {
            validate_block(block, self.fed, self.sample_rate_hz)?;
        }
        if let Some(whole) = &mut self.whole {
            whole.extend_from_slice(block);
            self.fed += block.len();
            if self.fed == self.n_in {
                self.pass = 3;
            }
            return Ok(());
        }
        for piece in block.chunks(READ_BLOCK) {
            let rate = self.sample_rate_hz;
            self.chain.push(analyzer, rate, piece, &mut self.x10, &mut self.x5)?;
            self.fed += piece.len();
            if self.pass == 1 {
                self.scan_new_samples();
            } else {
                while self.next_block(analyzer)? {}
            }
        }
        if self.fed == self.n_in {
            if self.pass == 1 {
                self.end_scan(analyzer)?;
            } else if self.next_frame < self.n_frames {
                return Err(Error::InvalidInput("the analysis ended before its last block".into()));
            } else {
                self.pass = 3;
            }
        }
        Ok(())
    }

    fn scan_new_samples(&mut self) {
        // The whole-signal tracker's sum, in the same order.
        self.sum = self.x5.iter().fold(self.sum, |s, &v| s + v as f64);
        let (lo, hi) = self.x5.iter().fold((self.min, self.max), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        (self.min, self.max) = (lo, hi);
        self.x10.clear();
        self.x5.clear();
    }

    fn end_scan(&mut self, analyzer: &mut Analyzer) -> Result<()> {
        let mean = self.sum / self.n5.max(1) as f64;
        // max |v − mean| over the signal: subtracting a constant keeps the order of the values.
        let peak = (self.max as f64 - mean).max(mean - self.min as f64).max(0.0);
        self.global_peak = peak.max(analyzer.reference_peak as f64);
        self.chain = Chain::new(analyzer, self.sample_rate_hz, self.n_in)?;
        self.pass = 2;
        self.fed = 0;
        Ok(())
    }

    /// Analyse the next block if the signal it needs has arrived; false when it has not.
    fn next_block(&mut self, analyzer: &mut Analyzer) -> Result<bool> {
        let c = self.next_frame;
        if c >= self.n_frames {
            return Ok(false);
        }
        let hop10 = (HOP_S * ANALYSIS_RATE_HZ as f64).round() as usize;
        let hop5 = (HOP_S * PITCH_RATE_HZ as f64).round() as usize;
        let b = (c + analyzer.block_frames + CUT_SEARCH_FRAMES).min(self.n_frames);
        let last = b == self.n_frames;
        let (need5, need10) = if last {
            (self.n5, self.n10)
        } else {
            ((hop5 * (b + LEAD_FRAMES)).min(self.n5), (hop10 * b + TAIL_SAMPLES).min(self.n10))
        };
        if self.x5_start + self.x5.len() < need5 || self.x10_start + self.x10.len() < need10 {
            return Ok(false);
        }
        let a = c - c.min(LEAD_FRAMES);
        let x5 = &self.x5[hop5 * a - self.x5_start..need5 - self.x5_start];
        let pitch = analyzer.pitch.track_with_peak(x5, b - a, self.global_peak, &mut |_| true)?;
        // Whether frame f (absolute) has no voiced candidate: every path passes through it.
        let unvoiced_only = |f: usize| pitch[f - a].periodicity == 0.0;
        let c1 = if last {
            self.n_frames
        } else {
            let candidates = (c + analyzer.block_frames..b - 1).step_by(2);
            let pause = candidates
                .clone()
                .find(|&f| unvoiced_only(f - 1) && unvoiced_only(f) && unvoiced_only(f + 1));
            match pause.or_else(|| candidates.clone().find(|&f| unvoiced_only(f))) {
                Some(f) => f,
                None => {
                    self.forced_cuts += 1;
                    candidates
                        .min_by(|&f, &g| pitch[f - a].periodicity.total_cmp(&pitch[g - a].periodicity))
                        .unwrap_or(c + analyzer.block_frames)
                }
            }
        };
        let x10 = &self.x10[..need10 - self.x10_start];
        let first_new = self.frames.len();
        analyzer.raw_frames(x10, self.x10_start, c, &pitch[c - a..c1 - a], &mut self.frames);
        self.epochs.clear();
        find_epochs(
            x10,
            self.x10_start,
            self.n10,
            &self.frames[first_new..],
            c,
            &mut self.values,
            &mut self.epochs,
        );
        self.moments(analyzer);
        if !last {
            self.cuts.push(c1);
        }
        self.next_frame = c1;
        // Drop the signal the next block no longer reads.
        let keep = c1 - c1.min(LEAD_FRAMES);
        let drop5 = (hop5 * keep).saturating_sub(self.x5_start).min(self.x5.len());
        self.x5.drain(..drop5);
        self.x5_start += drop5;
        let drop10 = (hop10 * keep).saturating_sub(self.x10_start).min(self.x10.len());
        self.x10.drain(..drop10);
        self.x10_start += drop10;
        Ok(true)
    }

    /// Moments of this block's epochs, paired as in the whole signal (a pulse left over from
    /// the previous block pairs with this block's first).
    fn moments(&mut self, analyzer: &mut Analyzer) {
        let (x, x0) = (&self.x10[..], self.x10_start);
        let n = analyzer.moment_span() - 1;
        let mut rest = &self.epochs[..];
        if let (Some(p), Some(&first)) = (&self.pending, rest.first()) {
            self.pair.clear();
            self.pair.extend_from_slice(&p.samples);
            let at_a = 1;
            let len_a = p.samples.len() - 1;
            let at_b = self.pair.len() + 1;
            copy_pulse(x, x0, first, n, &mut self.pair);
            let len_b = self.pair.len() - at_b;
            let a = (p.epoch.0, p.epoch.1, at_a, len_a);
            let b = (first.0, first.1, at_b, len_b);
            analyzer.pulse_pair(&self.pair, 0, a, Some(b), &mut self.pulses);
            self.pending = None;
            rest = &rest[1..];
        }
        // Whole pairs, four to a batch transform; an odd one waits for the next block.
        let whole = rest.len() / 2 * 2;
        for group in rest[..whole].chunks(8) {
            analyzer.pulse_pairs(x, x0, group, &mut self.pulses);
        }
        if let [odd] = &rest[whole..] {
            let mut samples = self.pending.take().map(|p| p.samples).unwrap_or_default();
            samples.clear();
            copy_pulse(x, x0, *odd, n, &mut samples);
            self.pending = Some(Pending { epoch: *odd, samples });
        }
    }

    /// The analysis, once every pass has been fed.
    pub fn finish(mut self, analyzer: &mut Analyzer) -> Result<Analysis> {
        if self.pass < 3 {
            return Err(Error::InvalidInput(format!(
                "the analysis was fed {} of {} samples",
                self.fed, self.n_in
            )));
        }
        if let Some(whole) = &self.whole {
            return analyzer.analyze(whole, self.sample_rate_hz);
        }
        if let Some(p) = self.pending.take() {
            let a = (p.epoch.0, p.epoch.1, 1, p.samples.len() - 1);
            analyzer.pulse_pair(&p.samples, 0, a, None, &mut self.pulses);
        }
        finish_frames(&mut self.frames, analyzer.reference_peak);
        let duration_s = self.n_in as f64 / self.sample_rate_hz as f64;
        let kinds: Vec<SegmentKind> = self.frames.iter().map(|f| f.kind).collect();
        let segments = segments_from_frames(&kinds, HOP_S, duration_s);
        Ok(Analysis {
            sample_rate_hz: self.sample_rate_hz,
            duration_s,
            segments,
            pulses: self.pulses,
            frames: self.frames,
        })
    }
}

/// Appends the samples the moments of `epoch` read — its predecessor (the first sample of
/// the signal stands in for its own), then at most `n` samples — from `x`, the signal from
/// sample `x0` on.
fn copy_pulse(x: &[f32], x0: usize, epoch: Epoch, n: usize, out: &mut Vec<f32>) {
    let start = epoch.2 - x0;
    let len = epoch.3.min(n).min(x.len() - start);
    out.push(if epoch.2 > 0 { x[start - 1] } else { x[start] });
    out.extend_from_slice(&x[start..start + len]);
}
