//! Speaker models: the versioned `lipsurf-model` JSON document, its validation, and
//! prediction of the four mouth parameters from a moment track.
//!
//! A model holds, per training sound, a few representative points of its cluster in the
//! moment plane; the editable parameter table (Table 1 by default, silence all zero); the
//! analysis settings the points were measured with; the reference statistics and settings
//! of speaker adaptation ([`adapt`]); and provenance. Loading validates every field and
//! builds the [`PredictorSurfaces`] once.
//!
//! ```text
//! { "format": "lipsurf-model", "version": 1, "name": "…",
//!   "provenance": { "tool": "lipsurf 0.1.0", "method": "…", "speakers": [...], "takes": [...], "notes": [...] },
//!   "analysis": { "min_f0_hz": 60, "max_f0_hz": 500, "band_max_khz": 4, "pre_emphasis": 0.97 },
//!   "surface": { "margin_fraction": 0.2, ... },
//!   "adaptation": { "mode": "shift-scale", ..., "reference": { "mean_center_khz": …, ... } },
//!   "parameters": { "aa": { "jaw": 1, "flare": 0.15, "edges": 0, "corners": 0 }, ..., "silence": {…} },
//!   "sounds": [ { "id": "aa", "pulses": 412, "center": [1.61, 1.12], "spread": [0.04, 0.03],
//!                 "points": [[1.60, 1.11], ...] }, ... ] }
//! ```

mod adapt;
pub mod packed;
mod sound;

pub use adapt::{Adaptation, AdaptationMode, AdaptationSettings, RunningStats, SpeakerStats, MIN_RUN_PULSES};
pub use sound::{Sound, PARAM_MAX, PARAM_MIN};

use crate::surface::{PredictorSurfaces, SurfaceEvaluator, SurfacePoint, SurfaceSettings};
use crate::{Analysis, AnalysisSettings, Error, MouthParams, Pulse, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;

/// The `format` field of every model document.
pub const MODEL_FORMAT: &str = "lipsurf-model";
/// The document version this build writes and reads.
pub const MODEL_VERSION: u64 = 1;

/// Two moment points closer than a rounding error of the moments on both axes: one point
/// to a triangulation, so a model may not hold both (the trainer merges them).
pub(crate) fn same_point(a: [f64; 2], b: [f64; 2]) -> bool {
    (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9
}

/// How a model was made, for people reading the file.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Provenance {
    /// Program and version that wrote the model.
    pub tool: String,
    /// How the points were obtained, in words.
    pub method: String,
    /// Speakers (voices) whose takes went in.
    pub speakers: Vec<String>,
    /// The takes that went in.
    pub takes: Vec<TakeRecord>,
    /// Anything else worth knowing (warnings of the trainer, held-out voices…).
    pub notes: Vec<String>,
}

/// One take that went into a model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TakeRecord {
    pub sound: String,
    pub source: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub speaker: String,
    pub pulses_used: u64,
}

/// The adaptation block: settings plus the reference speaker statistics the points are in.
/// In the document the settings' fields sit beside `reference` (see [`AdaptationBlockDoc`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "AdaptationBlockDoc", into = "AdaptationBlockDoc")]
pub struct AdaptationBlock {
    pub settings: AdaptationSettings,
    /// Statistics of the (reference) speaker the points were measured on.
    pub reference: SpeakerStats,
}

/// [`AdaptationBlock`] as written: one flat object. Spelled out rather than
/// `#[serde(flatten)]`, which buffers the object through serde's generic `Content` (every
/// visitor of the settings linked twice, a tenth of the first-load WASM module) and cannot
/// refuse unknown fields.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct AdaptationBlockDoc {
    mode: AdaptationMode,
    prior_runs: f64,
    max_mean_shift_khz: f64,
    max_variance_shift_khz2: f64,
    scale_range: [f64; 2],
    reference: SpeakerStats,
}

impl From<AdaptationBlockDoc> for AdaptationBlock {
    fn from(d: AdaptationBlockDoc) -> Self {
        let AdaptationBlockDoc {
            mode,
            prior_runs,
            max_mean_shift_khz,
            max_variance_shift_khz2,
            scale_range,
            reference,
        } = d;
        let settings =
            AdaptationSettings { mode, prior_runs, max_mean_shift_khz, max_variance_shift_khz2, scale_range };
        AdaptationBlock { settings, reference }
    }
}

impl From<AdaptationBlock> for AdaptationBlockDoc {
    fn from(b: AdaptationBlock) -> Self {
        let AdaptationSettings { mode, prior_runs, max_mean_shift_khz, max_variance_shift_khz2, scale_range } =
            b.settings;
        AdaptationBlockDoc {
            mode,
            prior_runs,
            max_mean_shift_khz,
            max_variance_shift_khz2,
            scale_range,
            reference: b.reference,
        }
    }
}

/// One training sound's cluster.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoundCluster {
    /// Sound id (`aa`, `ee`, …).
    pub id: String,
    /// Pulses the cluster was made from (after cleaning).
    pub pulses: u64,
    /// Robust centre `[mean_khz, variance_khz2]` of the cleaned cluster.
    pub center: [f64; 2],
    /// Robust spread (σ) of the cleaned cluster on each axis.
    pub spread: [f64; 2],
    /// Representative points `[mean_khz, variance_khz2]`: the surface's vertices.
    pub points: Vec<[f64; 2]>,
}

/// The model document exactly as stored (everything but the derived surfaces).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelDoc {
    pub format: String,
    pub version: u64,
    pub name: String,
    pub provenance: Provenance,
    pub analysis: AnalysisSettings,
    pub surface: SurfaceSettings,
    pub adaptation: AdaptationBlock,
    /// Mouth values per sound id, plus `silence`. Editable.
    pub parameters: BTreeMap<String, MouthParams>,
    pub sounds: Vec<SoundCluster>,
}

/// A validated model with its predictor surfaces built.
#[derive(Debug, Clone)]
pub struct Model {
    doc: ModelDoc,
    /// `(sound, parameters)` of the sounds that have points, in document order.
    table: Vec<(Sound, MouthParams)>,
    silence: MouthParams,
    surfaces: Arc<PredictorSurfaces>,
}

impl PartialEq for Model {
    fn eq(&self, other: &Self) -> bool {
        self.doc == other.doc
    }
}

/// The built-in model's document, committed in the repository
/// (`scripts/build-builtin-model.sh` rebuilds it from the shipped fixtures).
pub const BUILTIN_MODEL_JSON: &str = include_str!("../assets/builtin-model.json");

impl Model {
    /// The built-in model that works without training: several voices pooled after
    /// per-speaker normalisation, with speaker adaptation on.
    pub fn builtin() -> Result<Model> {
        Model::from_json(BUILTIN_MODEL_JSON).map_err(|e| Error::Model(format!("built-in model: {e}")))
    }

    /// The same built-in model read from its packed form ([`packed`]), without serde: what
    /// the browser's first-load module uses.
    pub fn builtin_packed() -> Result<Model> {
        Model::from_doc(packed::unpack(packed::BUILTIN_MODEL_PACKED)?)
    }

    /// Parse and validate a model document.
    pub fn from_json(text: &str) -> Result<Model> {
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| json_error(text, e))?;
        let obj =
            value.as_object().ok_or_else(|| Error::Model("the document is not a JSON object".into()))?;
        match obj.get("format").and_then(|f| f.as_str()) {
            Some(MODEL_FORMAT) => {}
            Some(other) => {
                return Err(Error::Model(format!(
                    "not a lipsurf model: format is '{other}', expected '{MODEL_FORMAT}'"
                )))
            }
            None => {
                return Err(Error::Model(format!(
                    "not a lipsurf model: no \"format\": \"{MODEL_FORMAT}\" field"
                )))
            }
        }
        match obj.get("version").and_then(|v| v.as_u64()) {
            Some(MODEL_VERSION) => {}
            Some(v) if v > MODEL_VERSION => {
                return Err(Error::Model(format!(
                    "made by a newer lipsurf (version {v}); this one reads version {MODEL_VERSION}"
                )))
            }
            Some(v) => {
                return Err(Error::Model(format!(
                    "unknown model version {v}; this lipsurf reads version {MODEL_VERSION}"
                )))
            }
            None => {
                return Err(Error::Model("the \"version\" field is missing or not a whole number".into()))
            }
        }
        let doc: ModelDoc = serde_json::from_value(value).map_err(|e| Error::Model(format!("{e}")))?;
        Model::from_doc(doc)
    }

    /// The document as pretty JSON; [`Model::from_json`] reads it back to an equal model.
    pub fn to_json(&self) -> String {
        // Serialising plain structs of finite numbers and strings cannot fail.
        serde_json::to_string_pretty(&self.doc).unwrap_or_default() + "\n"
    }

    /// Validate a document and build its surfaces.
    pub fn from_doc(doc: ModelDoc) -> Result<Model> {
        let (table, silence) = validate(&doc)?;
        let mut points = Vec::new();
        for (cluster, (_, params)) in doc.sounds.iter().zip(&table) {
            for p in &cluster.points {
                points.push(SurfacePoint { mean_khz: p[0], variance_khz2: p[1], values: params.to_array() });
            }
        }
        let surfaces =
            PredictorSurfaces::build(&points, &doc.surface).map_err(|e| Error::Model(e.to_string()))?;
        Ok(Model { doc, table, silence, surfaces: Arc::new(surfaces) })
    }

    pub fn doc(&self) -> &ModelDoc {
        &self.doc
    }

    /// The predictor surfaces (for heat maps and drawing the triangulation).
    pub fn surfaces(&self) -> &Arc<PredictorSurfaces> {
        &self.surfaces
    }

    /// The analysis settings the model must be applied with.
    pub fn analysis_settings(&self) -> &AnalysisSettings {
        &self.doc.analysis
    }

    /// Sounds with points and their mouth values, in document order.
    pub fn table(&self) -> &[(Sound, MouthParams)] {
        &self.table
    }

    /// The mouth values for silence (Table 1: all zero).
    pub fn silence(&self) -> MouthParams {
        self.silence
    }

    /// A copy with one entry of the parameter table changed (`None` = silence).
    pub fn with_params(&self, sound: Option<Sound>, params: MouthParams) -> Result<Model> {
        let mut doc = self.doc.clone();
        doc.parameters.insert(sound.map_or("silence", Sound::id).to_string(), params);
        Model::from_doc(doc)
    }

    /// A copy with other adaptation settings (e.g. switching adaptation on for a trained model).
    pub fn with_adaptation(&self, settings: AdaptationSettings) -> Result<Model> {
        let mut doc = self.doc.clone();
        doc.adaptation.settings = settings;
        Model::from_doc(doc)
    }

    /// The reference speaker statistics the model's points are in.
    pub fn reference_stats(&self) -> &SpeakerStats {
        &self.doc.adaptation.reference
    }

    /// The speaker map for a speaker observed through `stats` (their own pulses), following
    /// the model's adaptation settings.
    pub fn adaptation_for(&self, stats: Option<&SpeakerStats>) -> Adaptation {
        self.doc.adaptation.settings.fit(&self.doc.adaptation.reference, stats)
    }

    /// The speaker map for one file: adapted to the file's own pulses.
    pub fn adaptation_for_analysis(&self, analysis: &Analysis) -> Adaptation {
        self.adaptation_for(SpeakerStats::from_pulses(&analysis.pulses).as_ref())
    }

    /// Mouth values for every pulse of an analysis (same order), adapted to the speaker by
    /// the statistics of the file itself.
    ///
    /// The analysis must have been made with [`Model::analysis_settings`] (the built-in
    /// model, for one, uses a 0–2.5 kHz band): moments from other settings land elsewhere
    /// in the plane. [`Model::analyze_and_predict`] does both steps.
    pub fn predict(&self, analysis: &Analysis) -> Vec<MouthParams> {
        self.predict_pulses(&analysis.pulses, &self.adaptation_for_analysis(analysis))
    }

    /// Analyse samples with the model's own settings and predict every pulse.
    pub fn analyze_and_predict(
        &self,
        samples: &[f32],
        sample_rate_hz: u32,
    ) -> Result<(Analysis, Vec<MouthParams>)> {
        let analysis =
            crate::analysis::Analyzer::new(self.doc.analysis.clone())?.analyze(samples, sample_rate_hz)?;
        let params = self.predict(&analysis);
        Ok((analysis, params))
    }

    /// Mouth values for pulses under a given speaker map (e.g. one fitted over several files).
    pub fn predict_pulses(&self, pulses: &[Pulse], adaptation: &Adaptation) -> Vec<MouthParams> {
        let mut eval = SurfaceEvaluator::new(self.surfaces.clone());
        pulses
            .iter()
            .map(|p| {
                let (m, v) = adaptation.apply(p.mean_khz, p.variance_khz2);
                MouthParams::from_array(eval.evaluate(m, v))
            })
            .collect()
    }

    /// The training sound whose table values are nearest (Euclidean over the four
    /// parameters) to `params`, with that distance.
    pub fn nearest_sound(&self, params: MouthParams) -> Option<(Sound, f32)> {
        let p = params.to_array();
        self.table
            .iter()
            .map(|(s, q)| {
                let d2: f32 = q.to_array().iter().zip(p).map(|(a, b)| (a - b) * (a - b)).sum();
                (*s, d2.sqrt())
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// A per-pulse predictor for live input.
    pub fn live(&self) -> LivePredictor {
        LivePredictor::new(self)
    }
}

/// Per-pulse prediction for live input: a hinted surface evaluator and running speaker
/// statistics (a window of 2000 pulses: 10–25 s of voice at typical pitch). The speaker map is refit
/// whenever the statistics are refreshed.
#[derive(Debug, Clone)]
pub struct LivePredictor {
    evaluator: SurfaceEvaluator,
    stats: RunningStats,
    settings: AdaptationSettings,
    reference: SpeakerStats,
    adaptation: Adaptation,
    refreshed_at: u64,
    pushed: u64,
}

impl LivePredictor {
    /// Pulses the running statistics keep.
    pub const WINDOW_PULSES: usize = 2000;

    pub fn new(model: &Model) -> LivePredictor {
        LivePredictor {
            evaluator: SurfaceEvaluator::new(model.surfaces.clone()),
            stats: RunningStats::new(Self::WINDOW_PULSES),
            settings: model.doc.adaptation.settings.clone(),
            reference: model.doc.adaptation.reference,
            adaptation: Adaptation::IDENTITY,
            refreshed_at: 0,
            pushed: 0,
        }
    }

    /// The mouth values for the next pulse. The pulse also updates the speaker statistics.
    pub fn push(&mut self, pulse: &Pulse) -> MouthParams {
        self.stats.push(pulse);
        self.pushed += 1;
        if self.pushed == 1 || self.pushed - self.refreshed_at >= RunningStats::REFRESH_PULSES as u64 {
            self.refreshed_at = self.pushed;
            self.adaptation = self.settings.fit(&self.reference, self.stats.current());
        }
        let (m, v) = self.adaptation.apply(pulse.mean_khz, pulse.variance_khz2);
        MouthParams::from_array(self.evaluator.evaluate(m, v))
    }

    /// The current speaker map.
    pub fn adaptation(&self) -> &Adaptation {
        &self.adaptation
    }

    /// Forget the speaker and the track position.
    pub fn reset(&mut self) {
        self.stats.reset();
        self.evaluator.reset();
        self.adaptation = Adaptation::IDENTITY;
        self.refreshed_at = 0;
        self.pushed = 0;
    }
}

fn json_error(text: &str, e: serde_json::Error) -> Error {
    match e.classify() {
        serde_json::error::Category::Eof => Error::Model(format!(
            "the document ends early (line {}, column {}): the file is truncated",
            e.line(),
            e.column()
        )),
        _ if non_finite_at(text, e.line(), e.column()) => Error::Model(format!(
            "line {}, column {}: NaN and Infinity are not numbers in JSON; every number in a model must be finite",
            e.line(),
            e.column()
        )),
        _ => Error::Model(format!("not valid JSON: {e}")),
    }
}

/// Whether the JSON error at `line`/`column` (1-based; serde_json points at or just past
/// the offending character) sits on a `NaN` or `Infinity` token, as other tools write them.
fn non_finite_at(text: &str, line: usize, column: usize) -> bool {
    let Some(row) = text.lines().nth(line.saturating_sub(1)) else { return false };
    let chars: Vec<char> = row.chars().collect();
    let at = column.saturating_sub(1).min(chars.len());
    let window: String = chars[at.saturating_sub(2)..(at + 9).min(chars.len())].iter().collect();
    window.contains("NaN") || window.contains("Infinity")
}

/// Widest moment values accepted for a point: means within the band, variances within the
/// band's square (a density over `0..band` has variance at most `band² / 4`).
fn check_point(what: &str, p: [f64; 2], band_khz: f64) -> Result<()> {
    if !(p[0].is_finite() && p[1].is_finite()) {
        return Err(Error::Model(format!("{what} is not a pair of finite numbers")));
    }
    if !mean_in_range(p[0], band_khz) {
        return Err(Error::Model(format!("{what} has mean {} kHz, outside the band 0–{band_khz} kHz", p[0])));
    }
    if !variance_in_range(p[1], band_khz) {
        let max_var = band_khz * band_khz / 4.0;
        return Err(Error::Model(format!("{what} has variance {} kHz², outside 0–{max_var} kHz²", p[1])));
    }
    Ok(())
}

fn mean_in_range(mean_khz: f64, band_khz: f64) -> bool {
    mean_khz > 0.0 && mean_khz < band_khz
}

fn variance_in_range(variance_khz2: f64, band_khz: f64) -> bool {
    variance_khz2 > 0.0 && variance_khz2 <= band_khz * band_khz / 4.0
}

/// Whether a model may hold the point `[mean_khz, variance_khz2]` (what loading checks).
pub(crate) fn point_in_range(p: [f64; 2], band_khz: f64) -> bool {
    mean_in_range(p[0], band_khz) && variance_in_range(p[1], band_khz)
}

fn check_params(what: &str, p: &MouthParams) -> Result<()> {
    for (name, v) in crate::PARAM_NAMES.iter().zip(p.to_array()) {
        if !v.is_finite() || !(PARAM_MIN..=PARAM_MAX).contains(&v) {
            return Err(Error::Model(format!(
                "parameter {name} of {what} is {v}; values must lie in {PARAM_MIN}..{PARAM_MAX}"
            )));
        }
    }
    Ok(())
}

fn check_analysis(a: &AnalysisSettings) -> Result<()> {
    let bad = |m: String| Err(Error::Model(format!("analysis settings: {m}")));
    let all_finite = [a.min_f0_hz, a.max_f0_hz, a.band_max_khz, a.pre_emphasis].iter().all(|v| v.is_finite());
    if !all_finite {
        return bad("every value must be a finite number".into());
    }
    if !(a.min_f0_hz >= 20.0 && a.min_f0_hz < a.max_f0_hz && a.max_f0_hz <= 2000.0) {
        return bad(format!("pitch range {}–{} Hz is not usable", a.min_f0_hz, a.max_f0_hz));
    }
    if !(0.0..1.0).contains(&a.pre_emphasis) {
        return bad(format!("pre_emphasis {} must lie in 0 ≤ p < 1", a.pre_emphasis));
    }
    // Whatever else the analysis needs (the band below its Nyquist rate, …), it says itself.
    crate::analysis::Analyzer::new(a.clone()).map_err(|e| Error::Model(format!("analysis settings: {e}")))?;
    Ok(())
}

/// Everything [`Model::from_doc`] checks; returns the parsed table and silence entry.
fn validate(doc: &ModelDoc) -> Result<(Vec<(Sound, MouthParams)>, MouthParams)> {
    if doc.format != MODEL_FORMAT {
        return Err(Error::Model(format!("not a lipsurf model: format is '{}'", doc.format)));
    }
    if doc.version != MODEL_VERSION {
        return Err(Error::Model(if doc.version > MODEL_VERSION {
            format!(
                "made by a newer lipsurf (version {}); this one reads version {MODEL_VERSION}",
                doc.version
            )
        } else {
            format!("unknown model version {}", doc.version)
        }));
    }
    check_analysis(&doc.analysis)?;
    doc.surface.validate().map_err(|e| Error::Model(e.to_string()))?;
    doc.adaptation.settings.validate()?;
    doc.adaptation.reference.validate("adaptation reference")?;

    for (id, params) in &doc.parameters {
        if id != "silence" {
            Sound::parse(id).ok_or_else(|| Error::Model(format!("parameters: {}", sound::unknown_id(id))))?;
        }
        check_params(&format!("'{id}'"), params)?;
    }
    let silence = *doc
        .parameters
        .get("silence")
        .ok_or_else(|| Error::Model("parameters: the 'silence' entry is missing".into()))?;

    let band = doc.analysis.band_max_khz;
    let mut table = Vec::with_capacity(doc.sounds.len());
    let mut seen = [false; Sound::ALL.len()];
    let mut all: Vec<([f64; 2], String)> = Vec::new();
    for cluster in &doc.sounds {
        let sound = Sound::parse(&cluster.id)
            .ok_or_else(|| Error::Model(format!("sounds: {}", sound::unknown_id(&cluster.id))))?;
        if std::mem::replace(&mut seen[sound.index()], true) {
            return Err(Error::Model(format!("sound '{sound}' is listed twice")));
        }
        let params = *doc
            .parameters
            .get(sound.id())
            .ok_or_else(|| Error::Model(format!("parameters: no entry for sound '{sound}'")))?;
        if cluster.points.is_empty() {
            return Err(Error::Model(format!("sound '{sound}' has no points")));
        }
        check_point(&format!("the centre of sound '{sound}'"), cluster.center, band)?;
        if !(cluster.spread.iter().all(|s| s.is_finite() && *s >= 0.0)) {
            return Err(Error::Model(format!("the spread of sound '{sound}' must be finite and ≥ 0")));
        }
        for (i, p) in cluster.points.iter().enumerate() {
            let what = format!("point {i} of sound '{sound}'");
            check_point(&what, *p, band)?;
            all.push((*p, what));
        }
        table.push((sound, params));
    }
    if table.len() < 2 {
        return Err(Error::Model(format!(
            "a model needs points for at least two sounds, this one has {}",
            table.len()
        )));
    }
    // Duplicates (exact, or closer than a rounding error of the moments).
    let mut order: Vec<usize> = (0..all.len()).collect();
    crate::order::sort_by_keys(&mut order, |&i| all[i].0);
    for w in order.windows(2) {
        let (p, q) = (&all[w[0]], &all[w[1]]);
        if same_point(p.0, q.0) {
            return Err(Error::Model(format!(
                "{} and {} are the same point ({}, {})",
                p.1, q.1, p.0[0], p.0[1]
            )));
        }
    }
    if all.len() < 3 {
        return Err(Error::Model(format!("a model needs at least three points, this one has {}", all.len())));
    }
    // Collinear: every point on the line through the two farthest-apart ones.
    let (a, b) = farthest_pair(&all);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len = (dx * dx + dy * dy).sqrt();
    let off_line =
        all.iter().map(|(p, _)| ((p[0] - a[0]) * dy - (p[1] - a[1]) * dx).abs() / len).fold(0.0, f64::max);
    if off_line < 1e-6 * len.max(1e-9) {
        return Err(Error::Model(format!(
            "all {} points lie on one line: the surfaces cannot tell the sounds apart in two dimensions",
            all.len()
        )));
    }
    Ok((table, silence))
}

fn farthest_pair(all: &[([f64; 2], String)]) -> ([f64; 2], [f64; 2]) {
    let mut best = (all[0].0, all[0].0, -1.0);
    for (i, (p, _)) in all.iter().enumerate() {
        for (q, _) in &all[i + 1..] {
            let d = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
            if d > best.2 {
                best = (*p, *q, d);
            }
        }
    }
    (best.0, best.1)
}

/// The parameter table of the paper: Table 1 for every sound, silence all zero.
pub fn table1_parameters() -> BTreeMap<String, MouthParams> {
    let mut t: BTreeMap<String, MouthParams> =
        Sound::ALL.iter().map(|s| (s.id().to_string(), s.table1())).collect();
    t.insert("silence".into(), MouthParams::CLOSED);
    t
}
