//! Training: labelled takes → per-sound clusters in the moment plane → a [`Model`].
//!
//! 1. Each take is analysed ([`Analyzer`]) and its **steady part** found ([`steady_part`]):
//!    the pulses are split into voiced runs, and inside them the window whose moments
//!    vary least is kept, so a word's consonants and transitions stay out of the cluster.
//!    For the voiced fricatives (z, zh) the window with the most frication (highest
//!    spectral mean) among the steady ones is taken instead, since in "easy" or "pleasure"
//!    the vowel is longer and steadier than the consonant we want.
//! 2. Takes are grouped by speaker; each speaker's pulses are mapped into a common
//!    reference frame by their robust centre and spread ([`crate::model::SpeakerStats`]), so
//!    several voices can be pooled (the built-in model) and a trained model stores the
//!    statistics that speaker adaptation needs.
//! 3. Per sound the pooled steady pulses are cleaned: outliers beyond 3 robust σ go, and so
//!    do points that lie closer (in σ units) to another sound's cluster than to their own.
//! 4. The cleaned cluster is reduced to at most [`TrainSettings::max_points_per_sound`]
//!    representative points by k-medoids, so thousands of pulses don't make a noisy surface.
//!    Enough of them (24) that each sound's points span its cluster: inside their hull the
//!    surfaces are flat at the sound's table values, so a take that lands anywhere in its
//!    cluster reads as that sound. With fewer points (12, or one per 8 pulses) the flat
//!    part shrinks towards the centre and more of the cluster is a slope towards a
//!    neighbour (tests/accuracy_espeak.rs, trained on one take set per voice, with magnitude
//!    spectra: 80.8 % of the other takes classified right with 12 points, 83.8 % with 24;
//!    mouth error 0.111 → 0.094).
//! 5. A report per sound (pulses used, spread, overlap with the others) and plain-language
//!    warnings are returned with the model.

use crate::analysis::Analyzer;
use crate::model::{
    table1_parameters, Adaptation, AdaptationBlock, AdaptationSettings, Model, ModelDoc, Provenance, Sound,
    SoundCluster, SpeakerStats, TakeRecord, MODEL_FORMAT, MODEL_VERSION,
};
use crate::surface::SurfaceSettings;
use crate::{Analysis, AnalysisSettings, Error, MouthParams, Pulse, Result, SegmentKind, SpectrumDensity};
use std::ops::Range;

/// A labelled recording.
#[derive(Debug, Clone)]
pub struct Take {
    pub sound: Sound,
    pub samples: Vec<f32>,
    pub sample_rate_hz: u32,
    /// Where it came from (file name), for the report.
    pub source: String,
    /// Who is speaking; takes of one speaker are normalised together. Empty = one speaker.
    pub speaker: String,
}

/// A take after analysis.
#[derive(Debug, Clone)]
pub struct AnalysedTake {
    pub sound: Sound,
    pub source: String,
    pub speaker: String,
    /// Fraction of samples at or beyond ±0.999 of full scale.
    pub clipped_fraction: f64,
    /// `Err` holds why the analysis failed (the take is then unusable).
    pub analysis: std::result::Result<Analysis, String>,
}

/// Training settings.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainSettings {
    pub analysis: AnalysisSettings,
    pub surface: SurfaceSettings,
    /// Adaptation stored in the model (off for a speaker's own model, on for the built-in).
    pub adaptation: AdaptationSettings,
    pub max_points_per_sound: usize,
    /// Model name.
    pub name: String,
    /// Provenance: how the takes were made, in words.
    pub method: String,
    /// Extra provenance notes.
    pub notes: Vec<String>,
}

impl Default for TrainSettings {
    /// A speaker's own model takes its moments from the power spectrum with pre-emphasis 0.8
    /// over 0–4 kHz (the analysis contract's default is the paper's magnitude spectrum with
    /// 0.97): on the espeak-ng fixtures the power density separates a voice's sounds better
    /// across pitch and speed (tests/accuracy_espeak.rs: 89.2 % of other takes classified
    /// right, 4 voices ≥ 90 %, against 83.8 % and 1 with the contract's settings; mouth error
    /// 0.066 against 0.094). The model records these settings and is always applied with them.
    fn default() -> Self {
        TrainSettings {
            analysis: AnalysisSettings {
                spectrum: SpectrumDensity::Power,
                pre_emphasis: 0.8,
                ..AnalysisSettings::default()
            },
            surface: SurfaceSettings::default(),
            adaptation: AdaptationSettings::none(),
            max_points_per_sound: 24,
            name: "trained".into(),
            method: "lipsurf train: steady voiced parts of labelled takes".into(),
            notes: Vec::new(),
        }
    }
}

/// What happened to one take.
#[derive(Debug, Clone, PartialEq)]
pub struct TakeReport {
    pub sound: Sound,
    pub source: String,
    pub speaker: String,
    /// Which take of its sound this is (1-based, in input order).
    pub number: usize,
    /// Steady pulses this take contributed before cleaning.
    pub pulses: usize,
    /// Duration of the steady part.
    pub steady_s: f64,
    /// Why the take was not used, if it wasn't.
    pub unusable: Option<String>,
}

/// The cluster of one sound.
#[derive(Debug, Clone, PartialEq)]
pub struct SoundReport {
    pub sound: Sound,
    pub takes_used: usize,
    /// Pulses in the cleaned cluster.
    pub pulses_used: usize,
    /// Pulses dropped as outliers or as lying inside another sound's cluster.
    pub pulses_dropped: usize,
    pub points: usize,
    /// Robust centre `[mean_khz, variance_khz2]`.
    pub center: [f64; 2],
    /// Robust σ on each axis.
    pub spread: [f64; 2],
    /// For every other sound, the fraction of this sound's steady pulses that lie closer to
    /// that sound's cluster than to their own (σ-normalised distance), largest first.
    pub overlaps: Vec<(Sound, f64)>,
}

/// The trainer's report.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TrainReport {
    pub takes: Vec<TakeReport>,
    pub sounds: Vec<SoundReport>,
    /// Plain-language warnings for the speaker.
    pub warnings: Vec<String>,
}

impl TrainReport {
    /// A human-readable summary (what `lipsurf train` prints).
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        s.push_str("sound  takes  pulses  points  centre (kHz, kHz²)  spread        nearest overlap\n");
        for r in &self.sounds {
            let overlap =
                r.overlaps.first().map_or("-".to_string(), |(o, f)| format!("{:>4.0} % with {o}", f * 100.0));
            s.push_str(&format!(
                "{:<5}  {:>5}  {:>6}  {:>6}  {:>6.3}, {:>6.3}      ±{:.3}, ±{:.3}  {overlap}\n",
                r.sound.id(),
                r.takes_used,
                r.pulses_used,
                r.points,
                r.center[0],
                r.center[1],
                r.spread[0],
                r.spread[1],
            ));
        }
        for w in &self.warnings {
            s.push_str(&format!("warning: {w}\n"));
        }
        s
    }
}

/// Share of a sound's pulses closer to another cluster above which the speaker is told to
/// re-record.
pub const OVERLAP_WARNING: f64 = 0.25;
/// Shortest steady part a take must have.
pub const MIN_STEADY_S: f64 = 0.05;
/// Clipped-sample share above which a take is unusable.
pub const MAX_CLIPPED: f64 = 0.01;

/// Analyse the takes, then [`build_model`].
pub fn train(takes: &[Take], settings: &TrainSettings) -> Result<(Model, TrainReport)> {
    let mut analyzer = Analyzer::new(settings.analysis.clone())?;
    let analysed: Vec<AnalysedTake> = takes.iter().map(|t| analyse_take(&mut analyzer, t)).collect();
    build_model(&analysed, settings)
}

/// Analyse one take (errors are kept in the result: the take becomes unusable).
pub fn analyse_take(analyzer: &mut Analyzer, take: &Take) -> AnalysedTake {
    let clipped = take.samples.iter().filter(|s| s.abs() >= 0.999).count();
    AnalysedTake {
        sound: take.sound,
        source: take.source.clone(),
        speaker: take.speaker.clone(),
        clipped_fraction: clipped as f64 / take.samples.len().max(1) as f64,
        analysis: analyzer.analyze(&take.samples, take.sample_rate_hz).map_err(|e| e.to_string()),
    }
}

/// Ranges of pulse indices that form voiced runs: consecutive pulses no more than two
/// periods apart and inside one voiced segment (when the analysis has segments).
pub fn voiced_runs(analysis: &Analysis) -> Vec<Range<usize>> {
    let pulses = &analysis.pulses;
    let voiced: Vec<(f64, f64)> = analysis
        .segments
        .iter()
        .filter(|s| s.kind == SegmentKind::Voiced)
        .map(|s| (s.start_s, s.end_s))
        .collect();
    let segment_of = |t: f64| voiced.iter().position(|&(a, b)| t >= a && t < b);
    let mut runs = Vec::new();
    let mut start = 0;
    for i in 1..=pulses.len() {
        let split = i == pulses.len() || {
            let (p, q) = (&pulses[i - 1], &pulses[i]);
            q.t_s < p.t_s
                || q.t_s - p.t_s > 2.0 * p.period_s.max(1e-4)
                || segment_of(p.t_s) != segment_of(q.t_s)
        };
        if split {
            if i > start {
                runs.push(start..i);
            }
            start = i;
        }
    }
    runs
}

/// Scale of the moment plane for steadiness scores: 0.1 kHz on the mean axis, 0.1 kHz² on
/// the variance axis count the same.
const UNIT: f64 = 0.1;

/// The steady part of a take: a range of pulse indices inside one voiced run.
///
/// Windows slide along every voiced run: windows of about half the run (60–250 ms) and
/// short 60 ms ones. A window's unsteadiness is the mean squared distance of its pulses'
/// moments from their mean (0.1 kHz and 0.1 kHz² count alike); its level is the median
/// level of the analysis frames it covers.
/// * Vowels (and `sound == None`): among the windows within 6 dB of the loudest one (a
///   word's vowel is its loudest part; nasal codas and voiced onsets are quieter), the
///   steadiest of the longest kind wins.
/// * Voiced fricatives: a voiced fricative is 10–20 dB weaker than a vowel. In a word
///   ("easy", "pleasure") it is the dip between two louder stretches: among the short
///   windows 8–25 dB below the loudest that have a window within 6 dB of the loudest both
///   before and after them, the steadiest of the quietest (within 2 dB of the dip's
///   bottom) wins. A sustained "zzz" has no such dip; then the
///   steadiest long window wins.
pub fn steady_part(analysis: &Analysis, sound: Option<Sound>) -> Option<Range<usize>> {
    let pulses = &analysis.pulses;
    let fricative = sound.is_some_and(Sound::is_fricative);
    struct Candidate {
        window: Range<usize>,
        unsteady: f64,
        level_db: f64,
        duration_s: f64,
        short: bool,
    }
    let mut candidates: Vec<Candidate> = Vec::new();
    for run in voiced_runs(analysis).into_iter().filter(|r| r.len() >= 4) {
        let in_run = &pulses[run.clone()];
        let run_s = duration(in_run);
        let long_s = (0.5 * run_s).clamp(0.06, 0.25).min(run_s);
        let mut ws: Vec<(Range<usize>, bool)> =
            windows(in_run, long_s).into_iter().map(|w| (w, false)).collect();
        if ws.is_empty() {
            ws.push((0..in_run.len(), false));
        }
        ws.extend(windows(in_run, 0.06).into_iter().map(|w| (w, true)));
        for (w, short) in ws {
            let window = run.start + w.start..run.start + w.end;
            let p = &pulses[window.clone()];
            candidates.push(Candidate {
                unsteady: unsteadiness(p),
                level_db: frame_level_db(analysis, p),
                duration_s: duration(p),
                window,
                short,
            });
        }
    }
    let best = |c: &[&Candidate], key: &dyn Fn(&Candidate) -> f64| {
        c.iter().map(|c| key(c)).fold(f64::NEG_INFINITY, f64::max)
    };
    let all: Vec<&Candidate> = candidates.iter().collect();
    let loudest = best(&all, &|c| c.level_db);
    if fricative {
        let loud: Vec<&Range<usize>> =
            all.iter().filter(|c| c.level_db >= loudest - 6.0).map(|c| &c.window).collect();
        let dip = all
            .iter()
            .filter(|c| c.short && c.level_db <= loudest - 8.0 && c.level_db >= loudest - 25.0)
            .filter(|c| {
                loud.iter().any(|w| w.end <= c.window.start) && loud.iter().any(|w| w.start >= c.window.end)
            })
            .collect::<Vec<_>>();
        // The dip's bottom: the quietest of those windows (within 2 dB), the steadiest there.
        let bottom = dip.iter().map(|c| c.level_db).fold(f64::INFINITY, f64::min);
        let dip = dip
            .into_iter()
            .filter(|c| c.level_db <= bottom + 2.0)
            .min_by(|a, b| a.unsteady.total_cmp(&b.unsteady));
        if let Some(c) = dip {
            return Some(c.window.clone());
        }
        let longest = best(&all, &|c| c.duration_s);
        return all
            .into_iter()
            .filter(|c| c.duration_s >= 0.8 * longest)
            .min_by(|a, b| a.unsteady.total_cmp(&b.unsteady))
            .map(|c| c.window.clone());
    }
    let loud: Vec<&Candidate> = all.into_iter().filter(|c| c.level_db >= loudest - 6.0).collect();
    let longest = best(&loud, &|c| c.duration_s);
    loud.into_iter()
        .filter(|c| c.duration_s >= 0.8 * longest)
        .min_by(|a, b| a.unsteady.total_cmp(&b.unsteady))
        .map(|c| c.window.clone())
}

/// Median level (dB re the loudest frame) of the analysis frames a stretch of pulses
/// covers; 0 when the analysis has no frames (then every window counts as loud).
fn frame_level_db(analysis: &Analysis, pulses: &[Pulse]) -> f64 {
    let (Some(a), Some(b)) = (pulses.first(), pulses.last()) else { return 0.0 };
    let (t0, t1) = (a.t_s, b.t_s + b.period_s);
    let levels: Vec<f64> =
        analysis.frames.iter().filter(|f| f.t_s >= t0 && f.t_s < t1).map(|f| f.level_db).collect();
    if levels.is_empty() {
        0.0
    } else {
        median(levels)
    }
}

fn duration(pulses: &[Pulse]) -> f64 {
    match (pulses.first(), pulses.last()) {
        (Some(a), Some(b)) => b.t_s + b.period_s - a.t_s,
        _ => 0.0,
    }
}

/// Start/end indices of every window of about `length_s` (at least 4 pulses), stepping by
/// a quarter window.
fn windows(pulses: &[Pulse], length_s: f64) -> Vec<Range<usize>> {
    let n = pulses.len();
    let mut out = Vec::new();
    let mut start = 0;
    let mut end = 0;
    while start < n {
        while end < n && (end - start < 4 || duration(&pulses[start..end]) < length_s) {
            end += 1;
        }
        if end - start < 4 || duration(&pulses[start..end]) < 0.8 * length_s {
            break;
        }
        out.push(start..end);
        if end == n {
            break;
        }
        start += ((end - start) / 4).max(1);
    }
    out
}

fn unsteadiness(pulses: &[Pulse]) -> f64 {
    let n = pulses.len() as f64;
    let (mm, mv) = pulses.iter().fold((0.0, 0.0), |(a, b), p| (a + p.mean_khz / n, b + p.variance_khz2 / n));
    pulses
        .iter()
        .map(|p| ((p.mean_khz - mm) / UNIT).powi(2) + ((p.variance_khz2 - mv) / UNIT).powi(2))
        .sum::<f64>()
        / n
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_unstable_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn mad_sigma(v: &[f64], centre: f64) -> f64 {
    1.4826 * median(v.iter().map(|x| (x - centre).abs()).collect())
}

/// Smallest robust σ used for cleaning and overlap (keeps a near-constant synthetic cluster
/// from making everything else look far away).
const MIN_SIGMA: f64 = 0.01;

#[derive(Debug, Clone, Copy)]
struct Gauss {
    c: [f64; 2],
    s: [f64; 2],
}

impl Gauss {
    fn of(points: &[[f64; 2]]) -> Gauss {
        let c0 = median(points.iter().map(|p| p[0]).collect());
        let c1 = median(points.iter().map(|p| p[1]).collect());
        let xs: Vec<f64> = points.iter().map(|p| p[0]).collect();
        let ys: Vec<f64> = points.iter().map(|p| p[1]).collect();
        Gauss { c: [c0, c1], s: [mad_sigma(&xs, c0).max(MIN_SIGMA), mad_sigma(&ys, c1).max(MIN_SIGMA)] }
    }

    /// Squared σ-normalised distance.
    fn d2(&self, p: [f64; 2]) -> f64 {
        ((p[0] - self.c[0]) / self.s[0]).powi(2) + ((p[1] - self.c[1]) / self.s[1]).powi(2)
    }
}

/// Build a model from analysed takes (the part of training that runs after analysis; it
/// is deterministic: the same pulses give the same model).
pub fn build_model(takes: &[AnalysedTake], settings: &TrainSettings) -> Result<(Model, TrainReport)> {
    if settings.max_points_per_sound == 0 {
        return Err(Error::Training("max_points_per_sound must be at least 1".into()));
    }
    let mut report = TrainReport::default();
    let mut take_counts = [0usize; 8];

    // 1. Steady parts, per take.
    struct Used<'a> {
        sound: Sound,
        speaker: &'a str,
        pulses: Vec<[f64; 2]>,
    }
    let mut used: Vec<Used> = Vec::new();
    for take in takes {
        take_counts[take.sound.index()] += 1;
        let number = take_counts[take.sound.index()];
        let name = format!("take {number} of {} ({})", take.sound, take.source);
        let mut tr = TakeReport {
            sound: take.sound,
            source: take.source.clone(),
            speaker: take.speaker.clone(),
            number,
            pulses: 0,
            steady_s: 0.0,
            unusable: None,
        };
        let problem = match &take.analysis {
            Err(e) => Some(format!("{name} is unusable: it could not be analysed ({e})")),
            Ok(_) if take.clipped_fraction > MAX_CLIPPED => Some(format!(
                "{name} is unusable: it is clipped ({:.1} % of samples at full scale); record it quieter",
                take.clipped_fraction * 100.0
            )),
            Ok(a) if a.pulses.is_empty() => Some(format!("{name} is unusable: no voiced speech found")),
            Ok(a) => match steady_part(a, Some(take.sound)) {
                None => Some(format!("{name} is unusable: its voiced part is too short")),
                Some(r) => {
                    let steady = &a.pulses[r.clone()];
                    tr.steady_s = duration(steady);
                    tr.pulses = steady.len();
                    if tr.steady_s < MIN_STEADY_S {
                        Some(format!(
                            "{name} is unusable: its steady part is too short ({:.0} ms; hold the sound longer)",
                            tr.steady_s * 1000.0
                        ))
                    } else {
                        let pts = steady
                            .iter()
                            .filter(|p| p.mean_khz.is_finite() && p.variance_khz2.is_finite())
                            .map(|p| [p.mean_khz, p.variance_khz2])
                            .collect();
                        used.push(Used { sound: take.sound, speaker: &take.speaker, pulses: pts });
                        None
                    }
                }
            },
        };
        if take.clipped_fraction > 0.001 && take.clipped_fraction <= MAX_CLIPPED {
            report.warnings.push(format!(
                "{name} is clipped in places ({:.2} % of samples); its moments may be off",
                take.clipped_fraction * 100.0
            ));
        }
        if let Some(p) = &problem {
            report.warnings.push(p.clone());
            tr.pulses = 0;
        }
        tr.unusable = problem;
        report.takes.push(tr);
    }
    let takes_used = |s: Sound| used.iter().filter(|u| u.sound == s).count();
    if used.is_empty() {
        return Err(Error::Training("no take is usable: no voiced speech was found in any of them".into()));
    }

    // 2. Speaker normalisation: stats over all voiced pulses of each speaker's takes.
    let mut speakers: Vec<&str> = takes.iter().map(|t| t.speaker.as_str()).collect();
    speakers.sort_unstable();
    speakers.dedup();
    let mut speaker_stats: Vec<(&str, SpeakerStats)> = Vec::new();
    for &spk in &speakers {
        let pulses: Vec<&Pulse> = takes
            .iter()
            .filter(|t| t.speaker == spk)
            .filter_map(|t| t.analysis.as_ref().ok())
            .flat_map(|a| a.pulses.iter())
            .collect();
        if let Some(st) = SpeakerStats::from_pulses(pulses) {
            speaker_stats.push((spk, st));
        }
    }
    let reference = pooled_reference(&speaker_stats.iter().map(|s| s.1).collect::<Vec<_>>())
        .ok_or_else(|| Error::Training("no voiced pulses in any take".into()))?;
    let full_trust = AdaptationSettings {
        mode: crate::model::AdaptationMode::ShiftScale,
        prior_runs: 0.0,
        ..AdaptationSettings::default()
    };
    let maps: Vec<(&str, Adaptation)> = speaker_stats
        .iter()
        .map(|(spk, st)| {
            let map = if speaker_stats.len() == 1 {
                Adaptation::IDENTITY
            } else {
                full_trust.fit(&reference, Some(st))
            };
            (*spk, map)
        })
        .collect();
    let map_of = |spk: &str| maps.iter().find(|m| m.0 == spk).map_or(Adaptation::IDENTITY, |m| m.1);

    // 3. Pool per sound, drop outliers.
    let mut pooled: Vec<(Sound, Vec<[f64; 2]>)> = Vec::new();
    for s in Sound::ALL {
        let mut pts = Vec::new();
        for u in used.iter().filter(|u| u.sound == s) {
            let map = map_of(u.speaker);
            pts.extend(u.pulses.iter().map(|p| {
                let (m, v) = map.apply(p[0], p[1]);
                [m, v]
            }));
        }
        if !pts.is_empty() {
            pooled.push((s, pts));
        }
    }
    let raw_counts: Vec<usize> = pooled.iter().map(|p| p.1.len()).collect();
    for (_, pts) in &mut pooled {
        let g = Gauss::of(pts);
        pts.retain(|p| g.d2(*p) <= 9.0);
    }

    // 4. Overlap: share of each cluster's points closer to another cluster.
    let gauss: Vec<Gauss> = pooled.iter().map(|p| Gauss::of(&p.1)).collect();
    let mut overlaps: Vec<Vec<(Sound, f64)>> = Vec::new();
    for (i, (_, pts)) in pooled.iter().enumerate() {
        let mut ov: Vec<(Sound, f64)> = Vec::new();
        for (j, (other, _)) in pooled.iter().enumerate() {
            if i == j {
                continue;
            }
            let closer = pts.iter().filter(|p| gauss[j].d2(**p) <= gauss[i].d2(**p)).count();
            ov.push((*other, closer as f64 / pts.len().max(1) as f64));
        }
        crate::order::sort_by_key(&mut ov, |o| -o.1);
        overlaps.push(ov);
    }
    // Drop the ambiguous points (closer to another cluster) unless that leaves too little.
    let cleaned: Vec<Vec<[f64; 2]>> = pooled
        .iter()
        .enumerate()
        .map(|(i, (_, pts))| {
            let own: Vec<[f64; 2]> = pts
                .iter()
                .copied()
                .filter(|p| {
                    let d = gauss[i].d2(*p);
                    gauss.iter().enumerate().all(|(j, g)| j == i || g.d2(*p) >= d)
                })
                .collect();
            if own.len() * 2 >= pts.len() && !own.is_empty() {
                own
            } else {
                pts.clone()
            }
        })
        .collect();

    // 5. Representative points and the report. A point already representing an earlier
    // sound is not used again (two sounds cannot have one position on the surfaces).
    let mut clusters = Vec::new();
    let mut taken: Vec<([f64; 2], Sound)> = Vec::new();
    for (i, (sound, _)) in pooled.iter().enumerate() {
        // Matching the speakers' planes can carry a few pulses of an extreme voice past the
        // edge of the moment plane (a variance below 0): the model would refuse the point.
        let band_khz = settings.analysis.band_max_khz;
        let pts: Vec<[f64; 2]> =
            cleaned[i].iter().copied().filter(|p| crate::model::point_in_range(*p, band_khz)).collect();
        if pts.is_empty() {
            report.warnings.push(format!(
                "re-record {sound}: once the voices are matched, none of its pulses lies inside the moment plane"
            ));
            continue;
        }
        let pts = &pts;
        let g = Gauss::of(pts);
        if let Some((other, f)) = overlaps[i].first() {
            if *f > OVERLAP_WARNING {
                report.warnings.push(format!(
                    "re-record {sound}: it overlaps {other} ({:.0} % of its pulses are closer to {other})",
                    f * 100.0
                ));
            }
        }
        let mut points = k_medoids(pts, settings.max_points_per_sound);
        let same = |p: &[f64; 2], q: &[f64; 2]| (p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9;
        let clash = points.iter().find_map(|p| taken.iter().find(|t| same(p, &t.0)).map(|t| t.1));
        points.retain(|p| !taken.iter().any(|t| same(p, &t.0)));
        if points.is_empty() {
            let other = clash.map_or(String::new(), |o| format!(" {o}"));
            report.warnings.push(format!(
                "re-record {sound}: its takes sound exactly like{other}, so the model leaves {sound} out"
            ));
            continue;
        }
        taken.extend(points.iter().map(|p| (*p, *sound)));
        report.sounds.push(SoundReport {
            sound: *sound,
            takes_used: takes_used(*sound),
            pulses_used: pts.len(),
            pulses_dropped: raw_counts[i] - pts.len(),
            points: points.len(),
            center: g.c,
            spread: g.s,
            overlaps: overlaps[i].clone(),
        });
        clusters.push(SoundCluster {
            id: sound.id().to_string(),
            pulses: pts.len() as u64,
            center: g.c,
            spread: g.s,
            points,
        });
    }
    for s in Sound::ALL {
        if !pooled.iter().any(|p| p.0 == s) {
            report
                .warnings
                .push(format!("no usable take of {s} ({}): the model will not know it; record it", s.word()));
        }
    }
    if clusters.len() < 2 {
        return Err(Error::Training(format!(
            "only {} sound has usable takes; a model needs at least two",
            clusters.len()
        )));
    }

    // 6. The document.
    let mut provenance = Provenance {
        tool: format!("lipsurf {}", env!("CARGO_PKG_VERSION")),
        method: settings.method.clone(),
        speakers: speakers.iter().filter(|s| !s.is_empty()).map(|s| s.to_string()).collect(),
        takes: Vec::new(),
        notes: settings.notes.clone(),
    };
    for t in &report.takes {
        provenance.takes.push(TakeRecord {
            sound: t.sound.id().to_string(),
            source: t.source.clone(),
            speaker: t.speaker.clone(),
            pulses_used: t.pulses as u64,
        });
    }
    provenance.notes.extend(report.warnings.iter().cloned());
    let doc = ModelDoc {
        format: MODEL_FORMAT.into(),
        version: MODEL_VERSION,
        name: settings.name.clone(),
        provenance,
        analysis: settings.analysis.clone(),
        surface: settings.surface.clone(),
        adaptation: AdaptationBlock { settings: settings.adaptation.clone(), reference },
        parameters: table1_parameters(),
        sounds: clusters,
    };
    let model = Model::from_doc(doc)
        .map_err(|e| Error::Training(format!("the clusters do not make a model: {e}")))?;
    Ok((model, report))
}

/// The reference frame for several speakers: mean centres, geometric-mean spreads.
fn pooled_reference(stats: &[SpeakerStats]) -> Option<SpeakerStats> {
    let n = stats.len() as f64;
    if stats.is_empty() {
        return None;
    }
    let mean = |f: fn(&SpeakerStats) -> f64| stats.iter().map(f).sum::<f64>() / n;
    let gmean = |f: fn(&SpeakerStats) -> f64| (stats.iter().map(|s| f(s).ln()).sum::<f64>() / n).exp();
    Some(SpeakerStats {
        mean_center_khz: mean(|s| s.mean_center_khz),
        mean_spread_khz: gmean(|s| s.mean_spread_khz),
        variance_center_khz2: mean(|s| s.variance_center_khz2),
        variance_spread_khz2: gmean(|s| s.variance_spread_khz2),
        voiced_runs: mean(|s| s.voiced_runs),
        pulses: stats.iter().map(|s| s.pulses).sum(),
    })
}

/// Most points k-medoids works on; larger clusters are thinned evenly first (keeps the
/// build well under 50 ms for a whole session).
const MAX_MEDOID_INPUT: usize = 400;

/// At most `k` representative points of a cluster: deterministic k-medoids (farthest-point
/// start from the point nearest the median, then alternating assignment and medoid update).
fn k_medoids(points: &[[f64; 2]], k: usize) -> Vec<[f64; 2]> {
    let step = points.len().div_ceil(MAX_MEDOID_INPUT).max(1);
    let pts: Vec<[f64; 2]> = points.iter().step_by(step).copied().collect();
    let mut uniq = pts.clone();
    crate::order::sort_by_keys(&mut uniq, |p| [p[0], p[1]]);
    // Points a rounding error apart count as one (the model refuses both, `model::same_point`):
    // a synthetic or very steady take gives such pulses.
    uniq.dedup_by(|a, b| crate::model::same_point(*a, *b));
    let k = k.min(uniq.len());
    if k == 0 {
        return Vec::new();
    }
    let d2 = |a: &[f64; 2], b: &[f64; 2]| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
    let g = Gauss::of(&pts);
    let first = (0..uniq.len()).min_by(|&a, &b| g.d2(uniq[a]).total_cmp(&g.d2(uniq[b]))).unwrap_or(0);
    let mut medoids = vec![uniq[first]];
    let mut nearest: Vec<f64> = uniq.iter().map(|p| d2(p, &uniq[first])).collect();
    while medoids.len() < k {
        let far = (0..uniq.len()).max_by(|&a, &b| nearest[a].total_cmp(&nearest[b])).unwrap_or(0);
        medoids.push(uniq[far]);
        for (i, p) in uniq.iter().enumerate() {
            nearest[i] = nearest[i].min(d2(p, &uniq[far]));
        }
    }
    for _ in 0..10 {
        let mut groups: Vec<Vec<[f64; 2]>> = vec![Vec::new(); k];
        for p in &pts {
            let j = (0..k).min_by(|&a, &b| d2(p, &medoids[a]).total_cmp(&d2(p, &medoids[b]))).unwrap_or(0);
            groups[j].push(*p);
        }
        let mut changed = false;
        for (j, grp) in groups.iter().enumerate() {
            if grp.is_empty() {
                continue;
            }
            let best = grp
                .iter()
                .min_by(|a, b| {
                    let ca: f64 = grp.iter().map(|q| d2(a, q).sqrt()).sum();
                    let cb: f64 = grp.iter().map(|q| d2(b, q).sqrt()).sum();
                    ca.total_cmp(&cb)
                })
                .copied()
                .unwrap_or(medoids[j]);
            if best != medoids[j] && !medoids.iter().any(|m| crate::model::same_point(*m, best)) {
                medoids[j] = best;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    medoids
}

/// One voiced segment as the model hears it.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentClass {
    pub start_s: f64,
    pub end_s: f64,
    /// Pulses in the segment and in its steady part.
    pub pulses: usize,
    pub steady_pulses: usize,
    /// Median mouth values over the steady part.
    pub params: MouthParams,
    /// The training sound nearest to `params`, with the distance.
    pub sound: Sound,
    pub distance: f32,
}

/// Classify every voiced run of an analysis: the median predicted parameters over the run's
/// steady part, and the training sound whose table values are nearest. A diagnostic of how
/// the model hears a recording (and what the accuracy tests use).
pub fn classify(model: &Model, analysis: &Analysis, adaptation: &Adaptation) -> Vec<SegmentClass> {
    let params = model.predict_pulses(&analysis.pulses, adaptation);
    let mut out = Vec::new();
    for run in voiced_runs(analysis) {
        let sub = Analysis {
            sample_rate_hz: analysis.sample_rate_hz,
            duration_s: analysis.duration_s,
            segments: Vec::new(),
            pulses: analysis.pulses[run.clone()].to_vec(),
            frames: Vec::new(),
        };
        let steady = steady_part(&sub, None).unwrap_or(0..sub.pulses.len());
        let steady = run.start + steady.start..run.start + steady.end;
        let med =
            |k: usize| median(params[steady.clone()].iter().map(|p| p.to_array()[k] as f64).collect()) as f32;
        let p = MouthParams::new(med(0), med(1), med(2), med(3));
        if let Some((sound, distance)) = model.nearest_sound(p) {
            let (a, b) = (&analysis.pulses[run.start], &analysis.pulses[run.end - 1]);
            out.push(SegmentClass {
                start_s: a.t_s,
                end_s: b.t_s + b.period_s,
                pulses: run.len(),
                steady_pulses: steady.len(),
                params: p,
                sound,
                distance,
            });
        }
    }
    out
}

/// The sound of a whole take: the nearest training sound (by parameters) to the median
/// mouth values over the take's steady part. `prompt` is the sound the speaker was asked
/// for, if known: it only chooses *where* to look, as training does (the frication dip of
/// "easy" for z, the vowel otherwise); the answer comes from the surfaces alone. With
/// `None` the take's loudest steady stretch is used.
pub fn classify_take(
    model: &Model,
    analysis: &Analysis,
    prompt: Option<Sound>,
    adaptation: &Adaptation,
) -> Option<(Sound, MouthParams)> {
    let steady = steady_part(analysis, prompt)?;
    let params = model.predict_pulses(&analysis.pulses[steady], adaptation);
    let med = |k: usize| median(params.iter().map(|p| p.to_array()[k] as f64).collect()) as f32;
    let p = MouthParams::new(med(0), med(1), med(2), med(3));
    model.nearest_sound(p).map(|(s, _)| (s, p))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pulses a rounding error apart (a synthetic or very steady take; the browser's FFT
    /// rounds differently from the native one) give one representative, not two that the
    /// model would refuse as the same point.
    #[test]
    fn medoids_are_never_the_same_point() {
        let mut points = Vec::new();
        for i in 0..60 {
            let e = (i % 4) as f64 * 1e-12;
            points.push(if i % 2 == 0 { [0.93 + e, 0.045 - e] } else { [1.2 + e, 0.3] });
        }
        let medoids = k_medoids(&points, 8);
        assert_eq!(medoids.len(), 2, "{medoids:?}");
        for (i, a) in medoids.iter().enumerate() {
            for b in &medoids[i + 1..] {
                assert!(!crate::model::same_point(*a, *b), "{a:?} and {b:?}");
            }
        }
    }
}
