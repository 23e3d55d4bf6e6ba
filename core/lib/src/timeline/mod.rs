//! The animation timeline: per-pulse mouth values become frames an animator can ship.
//!
//! One code path serves the CLI and the browser. [`build_timeline`] takes the analysis
//! (pulses, segments, acoustic frames) and one [`MouthParams`] per pulse and returns
//! frames at equidistant times `k / fps`, following sections 5–6 of the paper and going
//! past it where it stops:
//!
//! 1. **Track.** Per utterance (a run of voiced/unvoiced segments), the pulse values pass
//!    a running median (outliers out, steps kept), then form a continuous function of
//!    time: linear between pulses closer than [`TimelineSettings::max_pulse_gap_s`],
//!    an eased S-curve across longer holes. Each frame is the average of that function
//!    over the frame's own interval `[t - 1/(2 fps), t + 1/(2 fps)]` — interpolation
//!    across all pulses in the frame, which also keeps low frame rates free of aliasing.
//! 2. **Unvoiced speech** (s, f, sh, t, k…) has no pulses. Across it the mouth eases from
//!    the voiced pose before to the voiced pose after, blended towards
//!    [`TimelineSettings::unvoiced`] — a slightly open, narrow mouth with the teeth
//!    nearly together, what a viewer expects for hissing sounds — by
//!    [`TimelineSettings::unvoiced_strength`], with ramps of
//!    [`TimelineSettings::unvoiced_ramp_s`] so short bursts barely move the mouth.
//! 3. **Smoothing** (zero phase): a weighted median over
//!    [`TimelineSettings::median_hold_s`] that drops the runs in which a held sound's
//!    values flip to a neighbouring sound's pose (the median passes a lasting change
//!    unchanged; its guide moments are themselves a running median over frames, so a
//!    short wander of the moments votes with the held sound), then a *hold filter* that averages the mouth over
//!    [`TimelineSettings::hold_s`] while the sound holds (a bilateral filter guided by
//!    the pulses' spectral moments: frames whose moments differ are not mixed, so a
//!    change of sound stays sharp), then a short Gaussian over the utterance's frames
//!    (see `smooth.rs` for why). Live input uses [`LiveSmoother`] instead.
//! 4. **Silence.** Between utterances closer than
//!    [`TimelineSettings::short_silence_s`] (0.5 s) the mouth follows a cubic Hermite
//!    S-curve with zero end slopes from the end pose of one to the start pose of the
//!    next. Longer silences, and the start and end of the file, go through the neutral
//!    ("thinking") pose: an utterance starts from neutral and ends in it over
//!    [`TimelineSettings::lead_s`] (a whole number of frames, at least two so there is
//!    always an in-between pose; the count depends on the frame rate), and between neutral and closed (all zero) the mouth
//!    moves on linear ramps of [`TimelineSettings::close_ramp_s`]. If the audio ends
//!    mid-speech, frames are added after its end so the mouth still comes to rest.
//! 5. **Closed lips** for /b/ /m/ /p/: animator markers
//!    ([`TimelineSettings::closed`]) and, when [`TimelineSettings::detect_closures`] is
//!    on, closures found by [`crate::closure`]. Each shuts the mouth completely over its
//!    range (at least one frame) with eased ramps of [`TimelineSettings::closure_ramp_s`]
//!    on both sides.
//! 6. Every value is clamped to [`PARAM_RANGES`]; no frame holds NaN. A file of pure
//!    silence gives a closed mouth throughout.

mod live;
mod smooth;

pub use live::{LiveSmoother, LiveSmootherSettings};

use serde::{Deserialize, Serialize};

use crate::closure::{self, DetectorSettings};
use crate::{Analysis, Error, MouthParams, Result, SegmentKind};

/// Lowest frame rate a timeline can be built at.
pub const MIN_FPS: f64 = 12.0;
/// Highest frame rate a timeline can be built at.
pub const MAX_FPS: f64 = 120.0;
/// Largest number of frames one timeline may hold (about 23 hours at 120 fps), so a
/// corrupt duration gives an error instead of exhausting memory.
pub const MAX_FRAMES: usize = 10_000_000;

/// Reach (seconds either side) of a running median over frames of the moments that guide
/// the robust hold's weighted median (see `smooth::median_guides`): runs of a held vowel's
/// moments wandering towards a neighbouring sound, shorter than about this, vote with the
/// held sound. Used where it spans at least two frames either side (from 22.5 fps). On the
/// espeak voices' held vowels at 30 fps it took the RMS frame-to-frame change from 0.023
/// to 0.019 (built-in model) and from 0.022 to 0.020 (own models), while 200 ms sounds
/// between the closest clusters reach 91 % at 24 and 30 fps instead of 81–82 %. Longer
/// reaches (0.1 s) lose 200 ms sounds. A constant rather than a setting for now: the
/// WASM facade lists every setting field (core/wasm/src/flat.rs).
const GUIDE_MEDIAN_S: f64 = 0.067;

/// Range of each mouth parameter, in [`crate::PARAM_NAMES`] order. Jaw is an opening
/// (0 = teeth together, 1 = wide open); flare, edges and corners are signed
/// displacements from the silent mouth (Table 1 of the paper uses −1‥1).
pub const PARAM_RANGES: [(f32, f32); 4] = [(0.0, 1.0), (-1.0, 1.0), (-1.0, 1.0), (-1.0, 1.0)];

/// `p` with every parameter clamped to [`PARAM_RANGES`]; NaN becomes the closed value 0.
pub fn clamp_params(p: MouthParams) -> MouthParams {
    let mut a = p.to_array();
    for (x, (lo, hi)) in a.iter_mut().zip(PARAM_RANGES) {
        *x = if x.is_nan() { 0.0 } else { x.clamp(lo, hi) };
    }
    MouthParams::from_array(a)
}

/// A span of time, seconds from the start of the input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeRange {
    pub start_s: f64,
    pub end_s: f64,
}

impl TimeRange {
    pub const fn new(start_s: f64, end_s: f64) -> Self {
        TimeRange { start_s, end_s }
    }

    pub fn duration_s(&self) -> f64 {
        self.end_s - self.start_s
    }

    fn validate(&self, what: &str) -> Result<()> {
        if !(self.start_s.is_finite() && self.end_s.is_finite()) {
            return Err(Error::InvalidInput(format!("{what}: times must be finite numbers")));
        }
        if self.start_s < 0.0 || self.end_s < self.start_s {
            return Err(Error::InvalidInput(format!(
                "{what}: {:.3}-{:.3} s is not a range (need 0 <= start <= end)",
                self.start_s, self.end_s
            )));
        }
        Ok(())
    }
}

/// Parse animator markers as written on the command line: `1.20-1.28,2.05-2.11`
/// (seconds; spaces allowed; an empty string is no markers).
pub fn parse_time_ranges(spec: &str) -> Result<Vec<TimeRange>> {
    let mut out = Vec::new();
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let bad = || Error::InvalidInput(format!("closure marker '{part}': expected START-END in seconds"));
        let (a, b) = part.split_once('-').ok_or_else(bad)?;
        let start_s: f64 = a.trim().parse().map_err(|_| bad())?;
        let end_s: f64 = b.trim().parse().map_err(|_| bad())?;
        let r = TimeRange::new(start_s, end_s);
        r.validate(&format!("closure marker '{part}'"))?;
        out.push(r);
    }
    Ok(out)
}

/// Where a closed-lip span came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ClosureSource {
    /// Given by the animator.
    Marker,
    /// Found in the audio by [`crate::closure`].
    Detected,
}

/// A span during which the lips are held shut (a /b/ /m/ /p/).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Closure {
    pub start_s: f64,
    pub end_s: f64,
    pub source: ClosureSource,
}

/// One animation frame. Serialises as `{ "t_s", "jaw", "flare", "edges", "corners" }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Time the frame is shown from: `index / fps`.
    pub t_s: f64,
    #[serde(flatten)]
    pub params: MouthParams,
    /// How far a closure holds the lips shut in this frame (0 = not at all, 1 = shut).
    #[serde(skip)]
    pub closure: f32,
}

/// Settings of [`build_timeline`]. Every field has a default, so a JSON object with any
/// subset of the fields is a valid settings document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimelineSettings {
    /// Frames per second, 12–120.
    pub fps: f64,
    /// Standard deviation of the zero-phase smoothing over frames, seconds, counting the
    /// frame averaging's own box of one frame (σ = 1/(fps √12), 24 ms at 12 fps): the
    /// Gaussian adds the rest, so low frame rates are not smoothed twice; 0 turns the
    /// Gaussian off. 35 ms removes pulse jitter while a vowel change still reaches 90 %
    /// of its new value about 50 ms after it happens.
    pub smoothing_s: f64,
    /// Pulses in the running median applied before resampling (odd; 1 turns it off).
    pub median_pulses: usize,
    /// Reach (standard deviation, seconds) of the hold filter: while the sound holds —
    /// its spectral moments stay within about [`Self::hold_guide`] — the mouth values
    /// are averaged over this much time, so a held vowel holds one pose even where the
    /// predictor surfaces are steep; across a real change of sound the moments differ
    /// and the filter does not mix the two sides. 0 turns it off.
    pub hold_s: f64,
    /// Moment distance (kHz and kHz², Euclidean) over which the hold filter's weight
    /// falls to e^-1/2: smaller keeps more detail, larger holds more. 0.03 is under a
    /// third of the distance between the closest training clusters of the built-in model
    /// (0.11), so even with scattered moments a change between any two of its sounds keeps
    /// its speed (90 % within 80 ms: 73 ms for ae→o under noise at 30 fps; 0.035 takes
    /// 87 ms) and a 200 ms sound between them reaches 80 % (81 % at 120 fps), while a held
    /// sound's values are averaged over more of its wander than at 0.02 (median jitter of
    /// the espeak voices' held vowels 0.023 against 0.029).
    pub hold_guide: f64,
    /// Reach (standard deviation, seconds; the window is cut at 2σ) of the weighted median
    /// over frames that runs before the hold filter; 0 turns it off. Real held vowels
    /// flip to a neighbouring sound's pose for 50–250 ms at a time (their moments wander
    /// across a cluster edge): averaging only blurs such runs, a median over a window
    /// where they are the minority drops them, while a lasting change of sound passes it
    /// unchanged and stays as fast. Sounds shorter than about half the window are kept
    /// only where their moments differ from their neighbours' (see
    /// [`Self::median_hold_guide`]).
    pub median_hold_s: f64,
    /// Moment distance (kHz and kHz², Euclidean) at which a vote in the weighted median
    /// weighs e^-1/2; the weight is e^(−(d/σ)⁸/2), nearly full (0.97) up to 0.7σ and
    /// under 0.02 beyond 1.3σ. 0.08 lets the wander of a held vowel's moments (median
    /// 0.08 on the espeak voices) vote together while a 150 ms sound between neighbours
    /// 0.17 or more away still reaches 90 % of its pose, and a 200 ms sound between the
    /// closest (the built-in model's ae/o and oo/ey, 0.11–0.13 apart) 80 %; shorter
    /// sounds between those can be lost to it. On the espeak voices' held vowels this
    /// took the RMS frame-to-frame change from 0.039 (a Gaussian weight of σ 0.05) to
    /// 0.029; a Gaussian weight broad enough to do better (σ 0.06: 0.032) loses those
    /// 200 ms sounds at 12 fps (74 %).
    pub median_hold_guide: f64,
    /// Silences shorter than this are bridged with an S-curve; longer ones close the mouth.
    pub short_silence_s: f64,
    /// Time from the neutral pose to an utterance's first pose, and from its last pose
    /// back to neutral, at the start and end of speech.
    pub lead_s: f64,
    /// Duration of the linear ramps between neutral and closed around a long silence.
    pub close_ramp_s: f64,
    /// The neutral ("thinking") pose utterances start from and end in.
    pub neutral: MouthParams,
    /// The pose unvoiced speech is drawn towards.
    pub unvoiced: MouthParams,
    /// How far (0–1) unvoiced speech moves from the eased voiced pose to [`Self::unvoiced`].
    pub unvoiced_strength: f32,
    /// Ramp into and out of the unvoiced pose.
    pub unvoiced_ramp_s: f64,
    /// Pulse centres further apart than this are not joined linearly: the gap between
    /// them is eased with an S-curve (an unvoiced sound or a short pause inside speech).
    pub max_pulse_gap_s: f64,
    /// Speech spans shorter than this (clicks, a lone burst) do not move the mouth.
    pub min_speech_s: f64,
    /// Find closed-lip sounds (b, m, p) in the audio and close the mouth for them.
    pub detect_closures: bool,
    /// Thresholds of the closure detector.
    pub detector: DetectorSettings,
    /// Eased ramp into and out of each closure.
    pub closure_ramp_s: f64,
    /// Animator markers: time ranges during which the lips must be shut.
    pub closed: Vec<TimeRange>,
}

impl Default for TimelineSettings {
    fn default() -> Self {
        TimelineSettings {
            fps: 30.0,
            smoothing_s: 0.035,
            median_pulses: 5,
            hold_s: 0.3,
            hold_guide: 0.03,
            median_hold_s: 0.3,
            median_hold_guide: 0.08,
            short_silence_s: 0.5,
            lead_s: 0.1,
            close_ramp_s: 0.12,
            neutral: MouthParams::new(0.08, 0.05, 0.0, 0.0),
            unvoiced: MouthParams::new(0.15, -0.2, 0.2, 0.0),
            unvoiced_strength: 0.7,
            unvoiced_ramp_s: 0.04,
            max_pulse_gap_s: 0.03,
            min_speech_s: 0.03,
            detect_closures: true,
            detector: DetectorSettings::default(),
            closure_ramp_s: 0.06,
            closed: Vec::new(),
        }
    }
}

impl TimelineSettings {
    /// Check every field, naming the first that is unusable.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidInput(m));
        if !(self.fps >= MIN_FPS && self.fps <= MAX_FPS) {
            return bad(format!("fps must be between {MIN_FPS} and {MAX_FPS}, got {}", self.fps));
        }
        let durations = [
            ("smoothing_s", self.smoothing_s, 0.5),
            ("hold_s", self.hold_s, 1.0),
            ("median_hold_s", self.median_hold_s, 1.0),
            ("short_silence_s", self.short_silence_s, 10.0),
            ("lead_s", self.lead_s, 2.0),
            ("close_ramp_s", self.close_ramp_s, 2.0),
            ("unvoiced_ramp_s", self.unvoiced_ramp_s, 2.0),
            ("max_pulse_gap_s", self.max_pulse_gap_s, 1.0),
            ("min_speech_s", self.min_speech_s, 1.0),
            ("closure_ramp_s", self.closure_ramp_s, 1.0),
        ];
        for (name, v, max) in durations {
            if !(v >= 0.0 && v <= max) {
                return bad(format!("{name} must be between 0 and {max} s, got {v}"));
            }
        }
        if !(self.hold_guide > 0.0 && self.hold_guide <= 10.0) {
            return bad(format!("hold_guide must be above 0 and at most 10, got {}", self.hold_guide));
        }
        if !(self.median_hold_guide > 0.0 && self.median_hold_guide <= 10.0) {
            return bad(format!(
                "median_hold_guide must be above 0 and at most 10, got {}",
                self.median_hold_guide
            ));
        }
        if self.max_pulse_gap_s <= 0.0 {
            return bad("max_pulse_gap_s must be positive".into());
        }
        if self.median_pulses == 0 || self.median_pulses & 1 == 0 || self.median_pulses > 31 {
            return bad(format!("median_pulses must be odd, 1 to 31, got {}", self.median_pulses));
        }
        if !(0.0..=1.0).contains(&self.unvoiced_strength) {
            return bad(format!("unvoiced_strength must be between 0 and 1, got {}", self.unvoiced_strength));
        }
        for (name, pose) in [("neutral", self.neutral), ("unvoiced", self.unvoiced)] {
            if pose != clamp_params(pose) || pose.to_array().iter().any(|x| !x.is_finite()) {
                return bad(format!("{name} pose {pose:?} is outside the parameter ranges"));
            }
        }
        for r in &self.closed {
            r.validate("closure marker")?;
        }
        self.detector.validate()
    }
}

/// Frames, closures and speech spans of one input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Timeline {
    pub fps: f64,
    /// Duration of the audio. The frames cover at least this; see [`Timeline::end_s`].
    pub duration_s: f64,
    /// Frame `k` is shown from `k / fps` to `(k + 1) / fps`.
    pub frames: Vec<Frame>,
    /// Closed-lip spans that were applied, sorted by start.
    pub closures: Vec<Closure>,
    /// Speech spans (runs of voiced and unvoiced segments) that moved the mouth.
    pub utterances: Vec<TimeRange>,
}

impl Timeline {
    /// End of the last frame: `frames.len() / fps`. At least the audio duration; more when
    /// the audio ends mid-speech and frames were added to bring the mouth to rest.
    pub fn end_s(&self) -> f64 {
        self.frames.len() as f64 / self.fps
    }

    /// Index of the frame on screen at `t_s` (clamped to the frames that exist).
    pub fn frame_index_at(&self, t_s: f64) -> usize {
        let last = self.frames.len().saturating_sub(1);
        if t_s.is_nan() || t_s <= 0.0 {
            return 0;
        }
        ((t_s * self.fps + 1e-9).floor() as usize).min(last)
    }

    /// The mouth at `t_s`, linearly interpolated between frames (for renderers that draw
    /// faster than the frame rate).
    pub fn params_at(&self, t_s: f64) -> MouthParams {
        let Some(first) = self.frames.first() else { return MouthParams::CLOSED };
        if t_s.is_nan() || t_s <= 0.0 {
            return first.params;
        }
        let x = t_s * self.fps;
        let k = x.floor() as usize;
        if k + 1 >= self.frames.len() {
            return self.frames[self.frames.len() - 1].params;
        }
        let f = (x - k as f64) as f32;
        lerp(self.frames[k].params.to_array(), self.frames[k + 1].params.to_array(), f).into_params()
    }
}

/// `3x² − 2x³`: the cubic Hermite basis with zero slope at both ends, for `x` in 0‥1.
pub fn hermite01(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

type Pose = [f32; 4];

trait IntoParams {
    fn into_params(self) -> MouthParams;
}

impl IntoParams for Pose {
    fn into_params(self) -> MouthParams {
        MouthParams::from_array(self)
    }
}

fn lerp(a: Pose, b: Pose, f: f32) -> Pose {
    [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f, a[3] + (b[3] - a[3]) * f]
}

/// A pulse as a point of the track: its centre and its pose (clamped to range).
#[derive(Debug, Clone, Copy)]
struct Knot {
    t_s: f64,
    pose: Pose,
    /// The pulse's spectral moments (mean kHz, variance kHz²): what the mouth is a
    /// function of, used to tell a held sound from a change.
    guide: [f32; 2],
}

/// One run of speech segments and the unvoiced parts inside it.
#[derive(Debug, Clone)]
struct Span {
    start_s: f64,
    end_s: f64,
    unvoiced: Vec<(f64, f64)>,
}

/// A span placed on the frame grid: frames `first..=last` carry its pose.
#[derive(Debug)]
struct Placed {
    span: Span,
    first: usize,
    last: usize,
    poses: Vec<Pose>,
}

/// Build the animation timeline for `analysis` with one mouth value per pulse.
///
/// Errors (never panics) when the settings are out of range, `pulse_params` does not
/// have one entry per pulse, or the analysis holds non-finite numbers.
pub fn build_timeline(
    analysis: &Analysis,
    pulse_params: &[MouthParams],
    settings: &TimelineSettings,
) -> Result<Timeline> {
    settings.validate()?;
    let knots = checked_knots(analysis, pulse_params)?;
    let fps = settings.fps;
    let duration_s = analysis.duration_s;
    let audio_frames = ((duration_s * fps - 1e-9).ceil().max(1.0)) as usize;
    if audio_frames > MAX_FRAMES {
        return Err(Error::InvalidInput(format!(
            "{duration_s} s at {fps} fps is more than {MAX_FRAMES} frames"
        )));
    }

    let spans = speech_spans(analysis, settings);
    let utterances: Vec<TimeRange> = spans.iter().map(|s| TimeRange::new(s.start_s, s.end_s)).collect();
    let placed = place_spans(spans, &knots, settings);

    // At least two lead frames, so there is always an in-between pose and speech never
    // snaps open from neutral, even at 12 fps.
    let lead = if settings.lead_s > 0.0 { frames_for(settings.lead_s, fps).max(2) } else { 0 };
    let ramp = frames_for(settings.close_ramp_s, fps);
    let mut n = audio_frames;
    if let Some(last) = placed.last() {
        n = n.max(last.last + lead + ramp + 1);
    }
    let mut poses: Vec<Pose> = vec![[0.0; 4]; n];
    compose(&mut poses, &placed, settings, lead, ramp);

    let closures = collect_closures(analysis, settings, n as f64 / fps)?;
    let weights = closure_weights(&closures, n, settings);
    let frames = poses
        .iter()
        .zip(&weights)
        .enumerate()
        .map(|(k, (&pose, &w))| {
            let p = lerp(pose, [0.0; 4], w).into_params();
            Frame { t_s: k as f64 / fps, params: clamp_params(p), closure: w }
        })
        .collect();
    Ok(Timeline { fps, duration_s, frames, closures, utterances })
}

/// A duration as a whole number of frames: 0 when the duration is 0, else at least 1.
fn frames_for(duration_s: f64, fps: f64) -> usize {
    if duration_s <= 0.0 {
        0
    } else {
        ((duration_s * fps).round() as usize).max(1)
    }
}

/// The pulses as knots at their centres, in time order, with values clamped to range;
/// checks the analysis on the way (one pass over the pulses and their mouth values for
/// both: 3.5 MB for 10 minutes).
fn checked_knots(analysis: &Analysis, pulse_params: &[MouthParams]) -> Result<Vec<Knot>> {
    let bad = |m: String| Err(Error::InvalidInput(m));
    if !(analysis.duration_s.is_finite() && analysis.duration_s >= 0.0) {
        return bad(format!("duration_s must be a finite, non-negative number, got {}", analysis.duration_s));
    }
    if pulse_params.len() != analysis.pulses.len() {
        return bad(format!(
            "{} mouth values for {} pulses: need one per pulse",
            pulse_params.len(),
            analysis.pulses.len()
        ));
    }
    let mut knots: Vec<Knot> = Vec::with_capacity(analysis.pulses.len());
    let mut in_order = true;
    for (i, (p, m)) in analysis.pulses.iter().zip(pulse_params).enumerate() {
        if !(p.t_s.is_finite() && p.period_s.is_finite() && p.period_s >= 0.0) {
            return bad(format!(
                "pulse {i}: time and period must be finite (t_s {}, period_s {})",
                p.t_s, p.period_s
            ));
        }
        if !(p.mean_khz.is_finite() && p.variance_khz2.is_finite()) {
            return bad(format!(
                "pulse {i}: moments must be finite ({} kHz, {} kHz²)",
                p.mean_khz, p.variance_khz2
            ));
        }
        if m.to_array().iter().any(|x| !x.is_finite()) {
            return bad(format!("pulse {i}: mouth values must be finite, got {m:?}"));
        }
        let t_s = p.t_s + 0.5 * p.period_s;
        in_order &= knots.last().is_none_or(|before| before.t_s <= t_s);
        knots.push(Knot {
            t_s,
            pose: clamp_params(*m).to_array(),
            guide: [p.mean_khz as f32, p.variance_khz2 as f32],
        });
    }
    for (i, s) in analysis.segments.iter().enumerate() {
        if !(s.start_s.is_finite() && s.end_s.is_finite() && s.start_s <= s.end_s) {
            return bad(format!("segment {i}: {}-{} s is not a time range", s.start_s, s.end_s));
        }
    }
    if !in_order {
        crate::order::sort_by_key(&mut knots, |k| k.t_s);
    }
    Ok(knots)
}

/// Runs of non-silent segments, clipped to the audio, without the ones too short to
/// matter. Without segments (hand-made input), runs of pulses stand in for them.
fn speech_spans(analysis: &Analysis, settings: &TimelineSettings) -> Vec<Span> {
    let duration = analysis.duration_s;
    let mut spans: Vec<Span> = Vec::new();
    let mut segments: Vec<_> = analysis.segments.clone();
    crate::order::sort_by_key(&mut segments, |s| s.start_s);
    if segments.is_empty() {
        for p in &analysis.pulses {
            let (a, b) = (p.t_s, p.t_s + p.period_s);
            match spans.last_mut() {
                Some(s) if a - s.end_s <= settings.max_pulse_gap_s => s.end_s = s.end_s.max(b),
                _ => spans.push(Span { start_s: a, end_s: b, unvoiced: Vec::new() }),
            }
        }
    } else {
        for seg in segments.iter().filter(|s| s.kind != SegmentKind::Silence) {
            let (a, b) = (seg.start_s, seg.end_s);
            match spans.last_mut() {
                Some(s) if a <= s.end_s + 1e-6 => s.end_s = s.end_s.max(b),
                _ => spans.push(Span { start_s: a, end_s: b, unvoiced: Vec::new() }),
            }
            if seg.kind == SegmentKind::Unvoiced {
                spans.last_mut().expect("pushed above").unvoiced.push((a, b));
            }
        }
    }
    spans
        .into_iter()
        .filter_map(|mut s| {
            s.start_s = s.start_s.max(0.0);
            s.end_s = s.end_s.min(duration);
            (s.end_s - s.start_s >= settings.min_speech_s && s.end_s > s.start_s).then_some(s)
        })
        .collect()
}

/// Put spans on the frame grid, merge spans that share or touch a frame (there would be
/// no frame left for the silence between them), and compute their smoothed poses.
fn place_spans(spans: Vec<Span>, knots: &[Knot], settings: &TimelineSettings) -> Vec<Placed> {
    let fps = settings.fps;
    let range = |s: &Span| {
        let first = (s.start_s * fps - 0.5).ceil().max(0.0) as usize;
        let last = ((s.end_s * fps + 0.5).floor().max(0.0) as usize).max(first);
        (first, last)
    };
    let mut merged: Vec<(Span, usize, usize)> = Vec::new();
    for s in spans {
        let (first, last) = range(&s);
        match merged.last_mut() {
            Some((m, _, mlast)) if first <= *mlast + 1 => {
                m.end_s = m.end_s.max(s.end_s);
                m.unvoiced.extend(s.unvoiced);
                *mlast = (*mlast).max(last);
            }
            _ => merged.push((s, first, last)),
        }
    }
    // The frame averaging is itself a box of one frame (σ = 1/(fps √12)); the Gaussian adds
    // only what is missing to `smoothing_s` (variances add), so low frame rates are not
    // smoothed twice.
    let box_var_s2 = 1.0 / (12.0 * fps * fps);
    let extra_s = (settings.smoothing_s.powi(2) - box_var_s2).max(0.0).sqrt();
    let taps = smooth::gaussian_taps(extra_s * fps);
    merged
        .into_iter()
        .map(|(span, first, last)| {
            let lo = knots.partition_point(|k| k.t_s < span.start_s);
            let hi = knots.partition_point(|k| k.t_s <= span.end_s);
            let span_knots = &knots[lo..hi];
            let raw: Vec<Pose> = span_knots.iter().map(|k| k.pose).collect();
            let poses = smooth::median_filter(&raw, settings.median_pulses);
            let track = Track::new(span_knots, &poses, &span, settings);
            let box_poses: Vec<Pose> =
                (first..=last).map(|k| track.frame_average(k as f64 / fps, fps)).collect();
            let guided = settings.hold_s > 0.0 || settings.median_hold_s > 0.0;
            let held = if guided && !span_knots.is_empty() {
                let guides = smooth::frame_guides(span_knots, first, last, fps);
                // Under two frames either side (below 22.5 fps at the default), a median of
                // three frames spans 250 ms or more: longer than the short sounds the
                // robust hold must keep, so the guides are used as they are.
                let radius = (GUIDE_MEDIAN_S * fps).round() as usize;
                let median_guides = (radius >= 2).then(|| smooth::median_guides(&guides, radius));
                // The median weighs every frame below 30 fps and otherwise only frames
                // 15–30 per second apart: a score of votes in its window are as steady
                // as all, and its cost stays that of 30 fps at any frame rate.
                let stride = ((fps / 15.0).floor() as usize).max(1);
                let robust = smooth::median_hold(
                    &box_poses,
                    median_guides.as_deref().unwrap_or(&guides),
                    settings.median_hold_s * fps,
                    settings.median_hold_guide,
                    stride,
                );
                smooth::hold_filter(&robust, &guides, settings.hold_s * fps, settings.hold_guide)
            } else {
                box_poses
            };
            let poses = smooth::smooth_symmetric(&held, &taps);
            Placed { span, first, last, poses }
        })
        .collect()
}

/// The mouth inside one span as a continuous function of time.
struct Track<'a> {
    /// The span's knots, in time order (their times are used), and their poses after
    /// the pulse median (apart, so the knots are not copied per span).
    knots: &'a [Knot],
    poses: &'a [Pose],
    span: &'a Span,
    settings: &'a TimelineSettings,
    /// Per unvoiced segment of the span (in order of start), the latest end up to it, so
    /// a frame finds the few segments it overlaps by two binary searches.
    unvoiced_reach_s: Vec<f64>,
}

impl<'a> Track<'a> {
    fn new(knots: &'a [Knot], poses: &'a [Pose], span: &'a Span, settings: &'a TimelineSettings) -> Self {
        let unvoiced_reach_s = span
            .unvoiced
            .iter()
            .scan(f64::NEG_INFINITY, |reach, u| {
                *reach = reach.max(u.1);
                Some(*reach)
            })
            .collect();
        Track { knots, poses, span, settings, unvoiced_reach_s }
    }

    /// Average of the track over the frame interval around `t_s`, clipped to the span,
    /// by the midpoint rule with sample points at most 4 ms apart.
    fn frame_average(&self, t_s: f64, fps: f64) -> Pose {
        let half = 0.5 / fps;
        let lo = (t_s - half).max(self.span.start_s);
        let hi = (t_s + half).min(self.span.end_s).max(lo);
        let m = (((hi - lo) / 0.004).ceil() as usize).clamp(1, 64);
        let step = (hi - lo) / m as f64;
        let mut cursor = self.knots.partition_point(|k| k.t_s <= lo).saturating_sub(1);
        // The unvoiced segments that can reach into (lo, hi): none ending by lo, none
        // starting at hi or later.
        let from = self.unvoiced_reach_s.partition_point(|&e| e <= lo);
        let to = self.span.unvoiced.partition_point(|u| u.0 < hi).max(from);
        let unvoiced = &self.span.unvoiced[from..to];
        let mut acc = [0f32; 4];
        for j in 0..m {
            let v = self.at(lo + (j as f64 + 0.5) * step, &mut cursor, unvoiced);
            for p in 0..4 {
                acc[p] += v[p];
            }
        }
        acc.map(|a| a / m as f32)
    }

    /// The pose at `t_s`; `cursor` is a knot index at or before `t_s`, advanced as
    /// time moves forward so a frame's samples cost O(1) each; `unvoiced` holds at least
    /// the span's unvoiced segments around `t_s`.
    fn at(&self, t_s: f64, cursor: &mut usize, unvoiced_segments: &[(f64, f64)]) -> Pose {
        let s = self.settings;
        let unvoiced = s.unvoiced.to_array();
        let (Some(first), Some(&first_pose)) = (self.knots.first(), self.poses.first()) else {
            return unvoiced;
        };
        let voiced = if t_s <= first.t_s {
            first_pose
        } else {
            while *cursor + 1 < self.knots.len() && self.knots[*cursor + 1].t_s <= t_s {
                *cursor += 1;
            }
            let (a_s, a) = (self.knots[*cursor].t_s, self.poses[*cursor]);
            match (self.knots.get(*cursor + 1), self.poses.get(*cursor + 1)) {
                (Some(&Knot { t_s: b_s, .. }), Some(&b)) => {
                    let gap = b_s - a_s;
                    let x = if gap > 0.0 { (t_s - a_s) / gap } else { 1.0 };
                    let f = if gap <= s.max_pulse_gap_s { x } else { hermite01(x) };
                    lerp(a, b, f as f32)
                }
                _ => a,
            }
        };
        let w = self.unvoiced_weight(t_s, unvoiced_segments);
        if w > 0.0 {
            lerp(voiced, unvoiced, w)
        } else {
            voiced
        }
    }

    /// How far unvoiced speech pulls the mouth towards the unvoiced pose at `t_s`: a
    /// trapezoid over each unvoiced segment, eased, scaled by the strength.
    fn unvoiced_weight(&self, t_s: f64, unvoiced_segments: &[(f64, f64)]) -> f32 {
        let s = self.settings;
        let mut w: f64 = 0.0;
        for &(a, b) in unvoiced_segments {
            if t_s <= a || t_s >= b {
                continue;
            }
            let edge = (t_s - a).min(b - t_s);
            let x = if s.unvoiced_ramp_s > 0.0 { edge / s.unvoiced_ramp_s } else { 1.0 };
            w = w.max(hermite01(x));
        }
        (w as f32) * s.unvoiced_strength
    }
}

/// Fill `poses` with the utterances, the silences between them, and the neutral leads.
fn compose(poses: &mut [Pose], placed: &[Placed], settings: &TimelineSettings, lead: usize, ramp: usize) {
    let neutral = settings.neutral.to_array();
    for p in placed {
        poses[p.first..=p.last].copy_from_slice(&p.poses);
    }
    let Some(first) = placed.first() else { return };
    // Before the first utterance: closed, linear ramp to neutral, eased lead to the pose.
    let b = first.first;
    let l = lead.min(b);
    let r = ramp.min(b - l);
    open_into(poses, b, l, r, neutral, first.poses[0]);

    for w in placed.windows(2) {
        let (u, v) = (&w[0], &w[1]);
        let (a, b) = (u.last, v.first);
        let end = *u.poses.last().expect("a placed span has a frame");
        let start = v.poses[0];
        let gap_s = v.span.start_s - u.span.end_s;
        if gap_s < settings.short_silence_s {
            for (k, pose) in poses.iter_mut().enumerate().take(b).skip(a + 1) {
                let x = (k - a) as f64 / (b - a) as f64;
                *pose = lerp(end, start, hermite01(x) as f32);
            }
        } else {
            // Fit lead and ramps into the gap: 2 (l + r) <= b - a leaves the middle closed.
            let (mut l, mut r) = (lead, ramp);
            while 2 * (l + r) > b - a {
                if r > 1 {
                    r -= 1;
                } else if l > 1 {
                    l -= 1;
                } else if r > 0 {
                    r = 0;
                } else {
                    break;
                }
            }
            close_from(poses, a, l, r, neutral, end);
            open_into(poses, b, l, r, neutral, start);
        }
    }

    let last = placed.last().expect("non-empty");
    let end = *last.poses.last().expect("a placed span has a frame");
    close_from(poses, last.last, lead, ramp, neutral, end);
}

/// Frames before `b`: eased from neutral (reached exactly at `b - lead`) to `pose`, and
/// before that a linear ramp of `ramp` frames from closed to neutral.
fn open_into(poses: &mut [Pose], b: usize, lead: usize, ramp: usize, neutral: Pose, pose: Pose) {
    for j in 1..=lead.min(b) {
        let k = b - j;
        let x = (lead - j) as f64 / lead as f64;
        poses[k] = lerp(neutral, pose, hermite01(x) as f32);
    }
    for j in 1..=ramp {
        let Some(k) = b.checked_sub(lead + j) else { break };
        let f = (ramp - j) as f32 / ramp as f32;
        poses[k] = lerp([0.0; 4], neutral, f);
    }
}

/// Frames after `a`: eased from `pose` to neutral (reached at `a + lead`), then a linear
/// ramp of `ramp` frames down to closed. Frames past the end of `poses` are skipped.
fn close_from(poses: &mut [Pose], a: usize, lead: usize, ramp: usize, neutral: Pose, pose: Pose) {
    let n = poses.len();
    for j in 1..=lead {
        let k = a + j;
        if k >= n {
            return;
        }
        poses[k] = lerp(pose, neutral, hermite01(j as f64 / lead as f64) as f32);
    }
    for j in 1..=ramp {
        let k = a + lead + j;
        if k >= n {
            return;
        }
        poses[k] = lerp(neutral, [0.0; 4], j as f32 / ramp as f32);
    }
}

/// Animator markers plus detected closures (those overlapping a marker are dropped:
/// the animator's timing wins), clipped to the frames, sorted by start.
fn collect_closures(analysis: &Analysis, settings: &TimelineSettings, end_s: f64) -> Result<Vec<Closure>> {
    let mut out: Vec<Closure> = settings
        .closed
        .iter()
        .filter(|r| r.start_s < end_s)
        .map(|r| Closure { start_s: r.start_s, end_s: r.end_s.min(end_s), source: ClosureSource::Marker })
        .collect();
    if settings.detect_closures {
        let markers = out.clone();
        for r in closure::detect_closures(analysis, &settings.detector)? {
            let overlaps = markers.iter().any(|m| r.start_s < m.end_s && m.start_s < r.end_s);
            if !overlaps && r.start_s < end_s {
                out.push(Closure {
                    start_s: r.start_s,
                    end_s: r.end_s.min(end_s),
                    source: ClosureSource::Detected,
                });
            }
        }
    }
    crate::order::sort_by_key(&mut out, |r| r.start_s);
    Ok(out)
}

/// Per frame, how far the lips are held shut: 1 on every frame inside a closure (at
/// least the frame nearest its middle), eased down to 0 over the ramp on both sides.
fn closure_weights(closures: &[Closure], n: usize, settings: &TimelineSettings) -> Vec<f32> {
    let fps = settings.fps;
    let mut w = vec![0f32; n];
    if n == 0 {
        return w;
    }
    let ramp = frames_for(settings.closure_ramp_s, fps);
    for c in closures {
        let (k0, k1) = closure_frames(c.start_s, c.end_s, fps, n);
        for x in &mut w[k0..=k1] {
            *x = 1.0;
        }
        for j in 1..ramp {
            let f = hermite01(1.0 - j as f64 / ramp as f64) as f32;
            if let Some(k) = k0.checked_sub(j) {
                w[k] = w[k].max(f);
            }
            if k1 + j < n {
                w[k1 + j] = w[k1 + j].max(f);
            }
        }
    }
    w
}

/// First and last frame whose time lies in `[start_s, end_s]`; a range between two
/// frame times gets the frame nearest its middle.
pub(crate) fn closure_frames(start_s: f64, end_s: f64, fps: f64, n: usize) -> (usize, usize) {
    let last = n.saturating_sub(1) as f64;
    let k0 = (start_s * fps - 1e-9).ceil().clamp(0.0, last);
    let k1 = (end_s * fps + 1e-9).floor().clamp(0.0, last);
    if k0 <= k1 {
        (k0 as usize, k1 as usize)
    } else {
        let mid = (0.5 * (start_s + end_s) * fps).round().clamp(0.0, last) as usize;
        (mid, mid)
    }
}
