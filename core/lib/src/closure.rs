//! Closed lips for /b/ /m/ /p/, found in the acoustics.
//!
//! The paper leaves closed-lip sounds to the animator. Here they are detected from the
//! analysis' 10 ms [`AcousticFrame`]s with two physically motivated rules:
//!
//! 1. **Stop closure + burst.** A stop is a stretch where the mouth is sealed — either
//!    near silence (a voiceless closure, at least [`DetectorSettings::gap_db`] below the
//!    local speech peak and reaching [`DetectorSettings::deep_db`] somewhere) or a *voice
//!    bar* (voicing with the lips shut: periodic, 12–35 dB down, nearly all its energy
//!    in the first harmonic) — followed by a burst, a sudden rise of the level. Where the
//!    seal is tells the burst spectrum: lips release a weak, low, diffuse burst, the
//!    tongue behind the teeth (t, d) or at the palate (k, g) a strong high or mid one. So
//!    a closure is bilabial when its burst's spectral centroid and share of energy above
//!    1 kHz stay low, and — for voiced stops, whose bursts are weak — when the voice bar
//!    is pure (its centroid within [`DetectorSettings::voice_bar_max_harmonic`] times
//!    f0; a dental fricative like "th" in *the* adds turbulence and fails this).
//! 2. **Nasal murmur.** /m/ is voiced, 6–25 dB below the vowels, with a very low
//!    spectral centroid but, unlike /n/ and /ng/, some energy above 1 kHz
//!    ([`DetectorSettings::nasal_min_high_band`]). A murmur followed directly by a
//!    voiceless closure ("lamp", "bumped") keeps the lips shut through that closure.
//!
//! The thresholds were set on espeak-ng speech whose phoneme timing is known (see
//! `scripts/make-labelled-fixtures.sh` and `tests/closure_labelled.rs`, which reports
//! recall and precision per voice) and checked on voices and sentences not used for
//! setting them. Levels are relative to the local speech peak and the deep-closure
//! requirement adapts to the recording's noise floor, so loud, quiet and noisy
//! recordings are treated alike.

use serde::{Deserialize, Serialize};

use crate::timeline::TimeRange;
use crate::{AcousticFrame, Analysis, Error, Result, SegmentKind};

/// Thresholds of [`detect_closures`]. Levels are dB below the loudest frame within
/// [`DetectorSettings::reference_window_s`] (the local speech peak).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DetectorSettings {
    /// Half-width of the window the local speech peak is taken over.
    pub reference_window_s: f64,
    /// A frame this far below the local peak counts as closure silence.
    pub gap_db: f64,
    /// A voiceless closure must somewhere reach this far below the local peak (or to
    /// within a few dB of the recording's noise floor, whichever is shallower).
    pub deep_db: f64,
    /// Voice-bar frames are at least this far below the local peak…
    pub voice_bar_db: f64,
    /// …and at most this far (further down is silence, not voicing).
    pub voice_bar_floor_db: f64,
    pub voice_bar_max_centroid_khz: f64,
    pub voice_bar_max_high_band: f64,
    /// Somewhere in a voiced closure, the centroid must be within this many multiples
    /// of f0 (energy in the first harmonic only: the lips are shut).
    pub voice_bar_max_harmonic: f64,
    pub min_closure_s: f64,
    /// Longer low stretches are pauses; a burst after one is an utterance onset.
    pub max_closure_s: f64,
    /// At an utterance onset the lips are taken to be shut this long before the burst.
    pub onset_closure_s: f64,
    /// The burst must rise at least this much above the end of the closure…
    pub burst_rise_db: f64,
    /// …to within this much of the local peak.
    pub burst_floor_db: f64,
    pub burst_max_centroid_khz: f64,
    pub burst_max_high_band: f64,
    /// Voiced stops have weak bursts: bilabial ones stay below this centroid.
    pub voiced_burst_max_centroid_khz: f64,
    /// Nasal murmur lies between `nasal_drop_db` and `nasal_floor_db` below the peak.
    pub nasal_drop_db: f64,
    pub nasal_floor_db: f64,
    pub nasal_max_centroid_khz: f64,
    /// /m/ keeps some energy above 1 kHz; /n/ and /ng/ have almost none.
    pub nasal_min_high_band: f64,
    pub nasal_max_high_band: f64,
    pub nasal_min_s: f64,
}

impl Default for DetectorSettings {
    fn default() -> Self {
        DetectorSettings {
            reference_window_s: 0.25,
            gap_db: 25.0,
            deep_db: 30.0,
            voice_bar_db: 12.0,
            voice_bar_floor_db: 35.0,
            voice_bar_max_centroid_khz: 0.35,
            voice_bar_max_high_band: 0.06,
            voice_bar_max_harmonic: 1.8,
            min_closure_s: 0.02,
            max_closure_s: 0.25,
            onset_closure_s: 0.06,
            burst_rise_db: 6.0,
            burst_floor_db: 30.0,
            burst_max_centroid_khz: 1.3,
            burst_max_high_band: 0.5,
            voiced_burst_max_centroid_khz: 0.85,
            nasal_drop_db: 6.0,
            nasal_floor_db: 25.0,
            nasal_max_centroid_khz: 0.42,
            nasal_min_high_band: 0.03,
            nasal_max_high_band: 0.2,
            nasal_min_s: 0.04,
        }
    }
}

impl DetectorSettings {
    /// Every threshold must be a finite, non-negative number.
    pub fn validate(&self) -> Result<()> {
        let s = self;
        let fields = [
            ("reference_window_s", s.reference_window_s),
            ("gap_db", s.gap_db),
            ("deep_db", s.deep_db),
            ("voice_bar_db", s.voice_bar_db),
            ("voice_bar_floor_db", s.voice_bar_floor_db),
            ("voice_bar_max_centroid_khz", s.voice_bar_max_centroid_khz),
            ("voice_bar_max_high_band", s.voice_bar_max_high_band),
            ("voice_bar_max_harmonic", s.voice_bar_max_harmonic),
            ("min_closure_s", s.min_closure_s),
            ("max_closure_s", s.max_closure_s),
            ("onset_closure_s", s.onset_closure_s),
            ("burst_rise_db", s.burst_rise_db),
            ("burst_floor_db", s.burst_floor_db),
            ("burst_max_centroid_khz", s.burst_max_centroid_khz),
            ("burst_max_high_band", s.burst_max_high_band),
            ("voiced_burst_max_centroid_khz", s.voiced_burst_max_centroid_khz),
            ("nasal_drop_db", s.nasal_drop_db),
            ("nasal_floor_db", s.nasal_floor_db),
            ("nasal_max_centroid_khz", s.nasal_max_centroid_khz),
            ("nasal_min_high_band", s.nasal_min_high_band),
            ("nasal_max_high_band", s.nasal_max_high_band),
            ("nasal_min_s", s.nasal_min_s),
        ];
        for (name, v) in fields {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidInput(format!("closure detector: {name} must be >= 0, got {v}")));
            }
        }
        if s.reference_window_s > 5.0 || s.max_closure_s > 5.0 {
            return Err(Error::InvalidInput(
                "closure detector: windows longer than 5 s make no sense".into(),
            ));
        }
        Ok(())
    }
}

/// Closed-lip spans found in `analysis.frames`, sorted and non-overlapping.
/// An analysis without acoustic frames (hand-made input) has none.
pub fn detect_closures(analysis: &Analysis, settings: &DetectorSettings) -> Result<Vec<TimeRange>> {
    settings.validate()?;
    let frames = &analysis.frames;
    if frames.len() < 3 {
        return Ok(Vec::new());
    }
    // One pass over the frames for the check and the levels (the frames are 56 bytes
    // each: every pass over them reads 3 MB for 10 minutes).
    let mut level = Vec::with_capacity(frames.len());
    let mut finite = true;
    for f in frames {
        finite &= frame_is_finite(f);
        level.push(f.level_db);
    }
    if !finite {
        return Err(Error::InvalidInput("acoustic frames hold non-finite numbers".into()));
    }
    let hop_s = hop_of(frames);
    let f = Features::new(frames, &level, settings, hop_s);
    let mut found = f.stops();
    found.extend(f.nasals());
    Ok(merge(found, hop_s))
}

fn frame_is_finite(f: &AcousticFrame) -> bool {
    [f.t_s, f.level_db, f.periodicity, f.f0_hz, f.centroid_khz, f.high_band_ratio]
        .iter()
        .all(|x| x.is_finite())
}

/// Frame spacing: the median step between frame centres (10 ms for the analysis).
///
/// Regular frames have few distinct steps (the rounding of their times: 18 for the
/// analysis' 10 minutes, two or three taking turns at a time), so the steps are counted
/// per distinct value, the last one matched tried first and then the newest, and the
/// median is read off the counts in value order:
/// the value a selection gives, without copying and partitioning 60 000 numbers. Frames
/// with many distinct steps take the selection.
fn hop_of(frames: &[AcousticFrame]) -> f64 {
    let steps = || frames.windows(2).map(|w| w[1].t_s - w[0].t_s).filter(|d| *d > 0.0);
    let mut distinct = [(0f64, 0usize); 32];
    let (mut kinds, mut last, mut total) = (0, 0, 0);
    'steps: for d in steps() {
        total += 1;
        if distinct[last].0 == d {
            distinct[last].1 += 1;
            continue;
        }
        for (k, (value, count)) in distinct[..kinds].iter_mut().enumerate().rev() {
            if *value == d {
                *count += 1;
                last = k;
                continue 'steps;
            }
        }
        if kinds == distinct.len() {
            let mut all: Vec<f64> = steps().collect();
            let mid = all.len() / 2;
            return *all.select_nth_unstable_by(mid, f64::total_cmp).1;
        }
        distinct[kinds] = (d, 1);
        last = kinds;
        kinds += 1;
    }
    let distinct = &mut distinct[..kinds];
    distinct.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    // The step at index total / 2 in value order: the first value whose count, with
    // those of the smaller values, passes that index.
    let mut through = 0;
    for &(value, count) in distinct.iter() {
        through += count;
        if through > total / 2 {
            return value;
        }
    }
    0.01
}

/// Per-frame features the two rules share.
struct Features<'a> {
    frames: &'a [AcousticFrame],
    s: &'a DetectorSettings,
    hop_s: f64,
    /// Local speech peak per frame.
    peak_db: Vec<f64>,
    /// Closure silence per frame.
    gap: Vec<bool>,
    /// Closure silence or voice bar, per frame.
    sealed: Vec<bool>,
    /// Nasal murmur per frame.
    murmur: Vec<bool>,
    /// Depth a voiceless closure must reach below the local peak, per frame.
    deep_db: Vec<f64>,
}

impl<'a> Features<'a> {
    fn new(frames: &'a [AcousticFrame], level: &[f64], s: &'a DetectorSettings, hop_s: f64) -> Self {
        let n = frames.len();
        let w = (s.reference_window_s / hop_s).round() as usize;
        let peak_db = sliding_max(level, w);
        let floor_db = noise_floor_db(level);
        let mut gap = vec![false; n];
        let mut sealed = vec![false; n];
        let mut murmur = vec![false; n];
        let mut deep_db = vec![0.0; n];
        // Both rules' masks in one pass over the frames (each pass reads 3 MB for 10 min).
        for i in 0..n {
            let f = &frames[i];
            let down = peak_db[i] - f.level_db;
            let voiced = f.kind == SegmentKind::Voiced;
            gap[i] = down >= s.gap_db;
            let bar = voiced
                && down >= s.voice_bar_db
                && down <= s.voice_bar_floor_db
                && f.centroid_khz <= s.voice_bar_max_centroid_khz
                && f.high_band_ratio <= s.voice_bar_max_high_band;
            sealed[i] = gap[i] || bar;
            murmur[i] = voiced
                && down >= s.nasal_drop_db
                && down <= s.nasal_floor_db
                && f.centroid_khz <= s.nasal_max_centroid_khz
                && (s.nasal_min_high_band..=s.nasal_max_high_band).contains(&f.high_band_ratio);
            deep_db[i] = s.deep_db.min(peak_db[i] - floor_db - 3.0).max(s.gap_db);
        }
        Features { frames, s, hop_s, peak_db, gap, sealed, murmur, deep_db }
    }

    fn start_of(&self, i: usize) -> f64 {
        self.frames[i].t_s - 0.5 * self.hop_s
    }

    fn end_of(&self, i: usize) -> f64 {
        self.frames[i].t_s + 0.5 * self.hop_s
    }

    fn voiced(&self, i: usize) -> bool {
        self.frames[i].kind == SegmentKind::Voiced
    }

    /// Rule 1: sealed stretch (silence or voice bar) + bilabial burst.
    fn stops(&self) -> Vec<TimeRange> {
        let (fr, s, n) = (self.frames, self.s, self.frames.len());
        let mut out = Vec::new();
        for (i0, i1) in runs(&self.sealed, 0) {
            if i1 + 2 >= n {
                continue;
            }
            let dur = (i1 - i0 + 1) as f64 * self.hop_s;
            if dur < s.min_closure_s {
                continue;
            }
            let onset = dur > s.max_closure_s || i0 == 0;
            let burst = [i1 + 1, i1 + 2];
            let burst_db = fr[burst[0]].level_db.max(fr[burst[1]].level_db);
            let tail = i0.max(i1.saturating_sub(2))..=i1;
            let tail_db = tail.clone().map(|k| fr[k].level_db).sum::<f64>() / tail.count() as f64;
            if burst_db - tail_db < s.burst_rise_db || burst_db < self.peak_db[i1] - s.burst_floor_db {
                continue;
            }
            // An onset from a pause needs a real (aperiodic) burst, not a vowel starting.
            if onset && self.voiced(burst[0]) {
                continue;
            }
            let burst_c = fr[burst[0]].centroid_khz.max(fr[burst[1]].centroid_khz);
            let burst_h = fr[burst[0]].high_band_ratio.max(fr[burst[1]].high_band_ratio);
            let voiced_stop = !(i0..=i1).any(|k| self.gap[k]);
            let bilabial = if voiced_stop {
                let purest = (i0..=i1)
                    .filter(|&k| fr[k].f0_hz > 0.0)
                    .map(|k| fr[k].centroid_khz * 1000.0 / fr[k].f0_hz)
                    .fold(f64::INFINITY, f64::min);
                purest <= s.voice_bar_max_harmonic && burst_c <= s.voiced_burst_max_centroid_khz
            } else {
                let deepest = (i0..=i1)
                    .map(|k| fr[k].level_db - self.peak_db[k] + self.deep_db[k])
                    .fold(f64::INFINITY, f64::min);
                burst_c <= s.burst_max_centroid_khz
                    && burst_h <= s.burst_max_high_band
                    && (onset || deepest <= 0.0)
            };
            if !bilabial {
                continue;
            }
            let end_s = self.end_of(i1);
            let start_s =
                if onset { (end_s - s.onset_closure_s).max(self.start_of(i0)) } else { self.start_of(i0) };
            out.push(TimeRange::new(start_s.max(0.0), end_s));
        }
        out
    }

    /// Rule 2: /m/ murmur, extended through a voiceless closure right after it.
    fn nasals(&self) -> Vec<TimeRange> {
        let (fr, s, n) = (self.frames, self.s, self.frames.len());
        let mut out = Vec::new();
        for (i0, mut i1) in runs(&self.murmur, 1) {
            if ((i1 - i0 + 1) as f64) * self.hop_s < s.nasal_min_s {
                continue;
            }
            let mut j = i1;
            while j + 1 < n && self.gap[j + 1] && ((j + 1 - i1) as f64) * self.hop_s <= s.max_closure_s {
                j += 1;
            }
            if j > i1 && j + 1 < n && fr[j + 1].level_db > fr[j].level_db + s.burst_rise_db {
                i1 = j;
            }
            out.push(TimeRange::new(self.start_of(i0).max(0.0), self.end_of(i1)));
        }
        out
    }
}

/// Maximal runs of `true`, bridging up to `max_hole` false entries inside a run.
fn runs(mask: &[bool], max_hole: usize) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    for (i, _) in mask.iter().enumerate().filter(|(_, &m)| m) {
        match out.last_mut() {
            Some((_, end)) if i - *end - 1 <= max_hole => *end = i,
            _ => out.push((i, i)),
        }
    }
    out
}

/// Maximum of `x` over `[i - w, i + w]` (clipped to the data) for every `i`, by the van
/// Herk–Gil-Werman scheme: in blocks of 2w + 1 values, the running maximum from each
/// block's start (`ahead`) and the one back from its end (`behind`). A window of that
/// length spans one block or the end of one and the start of the next, so its maximum
/// is the larger of `behind` at its first value and `ahead` at its last; clipped
/// windows start a block or end in the last one. Three branch-free passes of `max` (a
/// monotonic queue branched unpredictably on every value).
fn sliding_max(x: &[f64], w: usize) -> Vec<f64> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    let w = w.min(n);
    let block = 2 * w + 1;
    let mut ahead = x.to_vec();
    let mut behind = x.to_vec();
    for b in ahead.chunks_mut(block) {
        for i in 1..b.len() {
            b[i] = b[i].max(b[i - 1]);
        }
    }
    for b in behind.chunks_mut(block) {
        for i in (1..b.len()).rev() {
            b[i - 1] = b[i - 1].max(b[i]);
        }
    }
    let last_block = (n - 1) / block;
    (0..n)
        .map(|i| {
            let hi = (i + w).min(n - 1);
            if i < w {
                // Clipped at the start: the window starts block 0 and ends inside it.
                ahead[hi]
            } else if hi == n - 1 && (i - w) / block == last_block {
                // Clipped at the end, inside the last block.
                behind[i - w]
            } else {
                behind[i - w].max(ahead[hi])
            }
        })
        .collect()
}

/// The recording's noise floor: its 10th-percentile frame level.
fn noise_floor_db(level: &[f64]) -> f64 {
    let mut v = level.to_vec();
    let k = v.len() / 10;
    *v.select_nth_unstable_by(k, f64::total_cmp).1
}

/// Sort and join spans that overlap or nearly touch (within one frame).
fn merge(mut spans: Vec<TimeRange>, hop_s: f64) -> Vec<TimeRange> {
    crate::order::sort_by_key(&mut spans, |r| r.start_s);
    let mut out: Vec<TimeRange> = Vec::new();
    for r in spans {
        match out.last_mut() {
            Some(last) if r.start_s <= last.end_s + hop_s => last.end_s = last.end_s.max(r.end_s),
            _ => out.push(r),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_bridge_small_holes() {
        let m = [true, true, false, true, false, false, true];
        assert_eq!(runs(&m, 0), vec![(0, 1), (3, 3), (6, 6)]);
        assert_eq!(runs(&m, 1), vec![(0, 3), (6, 6)]);
    }

    #[test]
    fn sliding_max_matches_naive() {
        // Every length up to 50 with every reach up to past the length, so windows clip at
        // the start, at the end and at both, and the last block is short or whole.
        let data: Vec<f64> = (0..50).map(|i| ((i * 37) % 11) as f64 - (i as f64) * 0.1).collect();
        for n in 0..=data.len() {
            let x = &data[..n];
            for w in (0..=n + 2).chain([60, usize::MAX]) {
                let fast = sliding_max(x, w);
                assert_eq!(fast.len(), n);
                for (i, &got) in fast.iter().enumerate() {
                    let lo = i.saturating_sub(w);
                    let hi = i.saturating_add(w).min(n - 1);
                    let naive = x[lo..=hi].iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    assert_eq!(got, naive, "n {n} w {w} i {i}");
                }
            }
        }
    }

    fn frames_at(times: &[f64]) -> Vec<AcousticFrame> {
        times
            .iter()
            .map(|&t_s| AcousticFrame {
                t_s,
                level_db: -20.0,
                periodicity: 0.0,
                f0_hz: 0.0,
                centroid_khz: 1.0,
                high_band_ratio: 0.1,
                kind: SegmentKind::Silence,
            })
            .collect()
    }

    #[test]
    fn hop_is_the_median_step() {
        // The median by sorting every step, for reference.
        let naive = |times: &[f64]| {
            let mut steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).filter(|d| *d > 0.0).collect();
            steps.sort_by(f64::total_cmp);
            steps.get(steps.len() / 2).copied().unwrap_or(0.01)
        };
        // Analysis-like times (a few distinct steps from rounding), a repeated time, a
        // gap, irregular times (more distinct steps than are counted), and no steps.
        let regular: Vec<f64> = (0..60_000).map(|i| (i as f64 + 0.5) * 0.01).collect();
        let mut gappy = regular.clone();
        gappy[100] = gappy[99];
        gappy.drain(2000..2400);
        let irregular: Vec<f64> = (0..500).map(|i| (i as f64).powf(1.3) * 0.01).collect();
        for times in [&regular[..], &gappy, &irregular, &[0.5, 0.5, 0.5], &[1.0, 2.0, 4.0, 8.0]] {
            assert_eq!(hop_of(&frames_at(times)), naive(times), "{:?}", &times[..times.len().min(4)]);
        }
    }

    #[test]
    fn merge_joins_touching_spans() {
        let m =
            merge(vec![TimeRange::new(0.5, 0.6), TimeRange::new(0.1, 0.2), TimeRange::new(0.205, 0.3)], 0.01);
        assert_eq!(m, vec![TimeRange::new(0.1, 0.3), TimeRange::new(0.5, 0.6)]);
    }
}
