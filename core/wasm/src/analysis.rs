//! Voice analysis for JS: samples in, a column-oriented result out.
//!
//! [`Analyzer`] owns a [`lipsurf_core::analysis::Analyzer`] (its FFT plans and scratch
//! survive between calls). [`AnalysisResult`] keeps the Rust [`Analysis`] and hands out
//! one typed array per field, named after the fields of the CLI's JSON contract
//! (`pulses_t_s` is the `t_s` of every pulse), so JS never builds per-pulse objects.
//! `to_json` gives the contract part of the CLI's document (format, version, rate, duration,
//! segments, pulses) at full precision; the CLI rounds its numbers and adds mouth values.
//!
//! [`decode_wav`] is the CLI's WAV reader: browsers' decoders scale 16-bit PCM differently
//! (Chromium divides positive samples by 32767, negative ones by 32768), so a page that wants
//! the CLI's numbers for a WAV file reads it with this rather than with `decodeAudioData`.

use lipsurf_core::analysis::Analyzer as CoreAnalyzer;
#[cfg(feature = "full")]
use lipsurf_core::stream::BlockAnalysis;
use lipsurf_core::wav::MonoAudio;
#[cfg(feature = "full")]
use lipsurf_core::Segment;
use lipsurf_core::{wav, Analysis, AnalysisSettings, Error, Pulse, Result, SegmentKind};
#[cfg(feature = "full")]
use serde::Serialize;
use wasm_bindgen::prelude::*;

use crate::js_error;

#[wasm_bindgen]
extern "C" {
    /// A JS function called with the fraction done (0‥1); returning `false` cancels.
    #[wasm_bindgen(typescript_type = "(fraction: number) => boolean | void")]
    pub type ProgressCallback;

    #[wasm_bindgen(method, catch, js_name = call)]
    fn call(
        this: &ProgressCallback,
        this_arg: &JsValue,
        fraction: f64,
    ) -> std::result::Result<JsValue, JsValue>;
}

/// A reusable analysis engine.
#[wasm_bindgen]
pub struct Analyzer {
    inner: CoreAnalyzer,
}

#[wasm_bindgen]
impl Analyzer {
    /// Default settings when `settings_json` is absent; otherwise an `AnalysisSettings`
    /// document as stored in models (unknown fields are rejected).
    #[wasm_bindgen(constructor)]
    pub fn new(settings_json: Option<String>) -> std::result::Result<Analyzer, JsError> {
        new_core_analyzer(settings_json.as_deref()).map(|inner| Analyzer { inner }).map_err(js_error)
    }

    /// The settings in effect, as JSON.
    pub fn settings_json(&self) -> String {
        crate::flat::analysis_settings_json(self.inner.settings())
    }

    /// Analyse mono samples at `sample_rate_hz`.
    pub fn analyze(
        &mut self,
        samples: &[f32],
        sample_rate_hz: u32,
    ) -> std::result::Result<AnalysisResult, JsError> {
        analyze_checked(&mut self.inner, samples, sample_rate_hz, &mut |_| true)
            .map(AnalysisResult::from)
            .map_err(js_error)
    }

    /// As `analyze`, calling `progress(fraction)` now and then. The call fails with
    /// "analysis cancelled" when `progress` returns `false`, and with the thrown
    /// message when `progress` throws.
    pub fn analyze_with_progress(
        &mut self,
        samples: &[f32],
        sample_rate_hz: u32,
        progress: &ProgressCallback,
    ) -> std::result::Result<AnalysisResult, JsError> {
        self.analyze_reporting(samples, sample_rate_hz, progress)
    }

    /// As `analyze_with_progress`, for a file read with `decode_wav`: its samples are analysed
    /// where they are, in WASM memory, rather than copied out to JS (`samples()`) and back in.
    pub fn analyze_decoded_with_progress(
        &mut self,
        wav: &DecodedWav,
        progress: &ProgressCallback,
    ) -> std::result::Result<AnalysisResult, JsError> {
        self.analyze_reporting(&wav.audio.samples, wav.audio.sample_rate_hz, progress)
    }
}

impl Analyzer {
    /// The progress calls' analysis of `samples`, wherever they are held.
    fn analyze_reporting(
        &mut self,
        samples: &[f32],
        sample_rate_hz: u32,
        progress: &ProgressCallback,
    ) -> std::result::Result<AnalysisResult, JsError> {
        let mut stop: Option<String> = None;
        let mut on_progress = |fraction: f64| match progress.call(&JsValue::NULL, fraction) {
            Ok(v) if v.as_bool() == Some(false) => {
                stop = Some("analysis cancelled".into());
                false
            }
            Ok(_) => true,
            Err(thrown) => {
                let what = thrown.as_string().unwrap_or_else(|| format!("{thrown:?}"));
                stop = Some(format!("progress callback failed: {what}"));
                false
            }
        };
        let result = analyze_checked(&mut self.inner, samples, sample_rate_hz, &mut on_progress);
        match (result, stop) {
            (Ok(analysis), _) => Ok(AnalysisResult::from(analysis)),
            (Err(_), Some(why)) => Err(JsError::new(&why)),
            (Err(e), None) => Err(js_error(e)),
        }
    }
}

/// A long input's analysis fed a block at a time (`lipsurf_core::stream`): JS hands over one
/// block per `push` — so WASM memory holds one block, not the file — twice when `passes` is 2
/// (a scan, then the analysis), and reads the result from `finish`. Inputs of at most
/// 20 minutes have `passes` 1: they are collected and analysed whole, as `Analyzer::analyze`
/// does (callers holding such an input whole may as well use that). Only in the full build:
/// the page's first analysis of a file of up to 20 minutes never needs it.
#[cfg(feature = "full")]
#[wasm_bindgen]
pub struct BlockAnalyzer {
    inner: CoreAnalyzer,
    blocks: Option<BlockAnalysis>,
}

#[cfg(feature = "full")]
#[wasm_bindgen]
impl BlockAnalyzer {
    /// `n_samples` mono samples at `sample_rate_hz` will follow; settings as for `Analyzer`.
    #[wasm_bindgen(constructor)]
    pub fn new(
        settings_json: Option<String>,
        sample_rate_hz: u32,
        n_samples: usize,
    ) -> std::result::Result<BlockAnalyzer, JsError> {
        let mut inner = new_core_analyzer(settings_json.as_deref()).map_err(js_error)?;
        let blocks = BlockAnalysis::new(&mut inner, sample_rate_hz, n_samples).map_err(js_error)?;
        Ok(BlockAnalyzer { inner, blocks: Some(blocks) })
    }

    /// 2 when the input is read twice (long), 1 when it is collected and analysed whole.
    #[wasm_bindgen(getter)]
    pub fn passes(&self) -> usize {
        self.blocks.as_ref().map_or(0, |b| b.passes())
    }

    /// True while another pass over the input, from its first sample, is wanted.
    #[wasm_bindgen(getter)]
    pub fn wants_samples(&self) -> bool {
        self.blocks.as_ref().is_some_and(|b| b.wants_samples())
    }

    /// Rough fraction of the work done, 0‥1.
    #[wasm_bindgen(getter)]
    pub fn fraction_done(&self) -> f64 {
        self.blocks.as_ref().map_or(1.0, |b| b.fraction_done())
    }

    /// The next samples of the current pass.
    pub fn push(&mut self, block: &[f32]) -> std::result::Result<(), JsError> {
        let Some(blocks) = &mut self.blocks else {
            return Err(JsError::new("the analysis has already finished"));
        };
        blocks.push(&mut self.inner, block).map_err(js_error)
    }

    /// The analysis, once every pass has been fed (the handle cannot be fed again).
    pub fn finish(&mut self) -> std::result::Result<AnalysisResult, JsError> {
        let Some(blocks) = self.blocks.take() else {
            return Err(JsError::new("the analysis has already finished"));
        };
        blocks.finish(&mut self.inner).map(AnalysisResult::from).map_err(js_error)
    }
}

/// The outcome of one analysis, read column by column.
#[wasm_bindgen]
pub struct AnalysisResult {
    analysis: Analysis,
}

impl AnalysisResult {
    /// The core's analysis, for the model and timeline handles.
    pub(crate) fn analysis(&self) -> &Analysis {
        &self.analysis
    }
}

impl From<Analysis> for AnalysisResult {
    fn from(analysis: Analysis) -> Self {
        AnalysisResult { analysis }
    }
}

#[wasm_bindgen]
impl AnalysisResult {
    /// Rate of the input as given.
    #[wasm_bindgen(getter)]
    pub fn sample_rate_hz(&self) -> u32 {
        self.analysis.sample_rate_hz
    }

    #[wasm_bindgen(getter)]
    pub fn duration_s(&self) -> f64 {
        self.analysis.duration_s
    }

    #[wasm_bindgen(getter)]
    pub fn pulse_count(&self) -> usize {
        self.analysis.pulses.len()
    }

    #[wasm_bindgen(getter)]
    pub fn segment_count(&self) -> usize {
        self.analysis.segments.len()
    }

    pub fn pulses_t_s(&self) -> Vec<f64> {
        pulse_column(&self.analysis, |p| p.t_s)
    }

    pub fn pulses_period_s(&self) -> Vec<f64> {
        pulse_column(&self.analysis, |p| p.period_s)
    }

    pub fn pulses_f0_hz(&self) -> Vec<f64> {
        pulse_column(&self.analysis, |p| p.f0_hz)
    }

    pub fn pulses_mean_khz(&self) -> Vec<f64> {
        pulse_column(&self.analysis, |p| p.mean_khz)
    }

    pub fn pulses_variance_khz2(&self) -> Vec<f64> {
        pulse_column(&self.analysis, |p| p.variance_khz2)
    }

    pub fn segments_start_s(&self) -> Vec<f64> {
        self.analysis.segments.iter().map(|s| s.start_s).collect()
    }

    pub fn segments_end_s(&self) -> Vec<f64> {
        self.analysis.segments.iter().map(|s| s.end_s).collect()
    }

    /// One code per segment: 0 silence, 1 voiced, 2 unvoiced.
    pub fn segments_kind(&self) -> Vec<u8> {
        self.analysis.segments.iter().map(|s| segment_kind_code(s.kind)).collect()
    }
}

#[cfg(feature = "full")]
#[wasm_bindgen]
impl AnalysisResult {
    /// The analysis as a `lipsurf-timeline` version 1 document: the fields of the contract
    /// of `lipsurf analyze`, unrounded.
    pub fn to_json(&self) -> std::result::Result<String, JsError> {
        timeline_json(&self.analysis).map_err(js_error)
    }
}

/// A WAV file read and mixed down to mono as the CLI does it.
#[wasm_bindgen]
pub struct DecodedWav {
    audio: MonoAudio,
}

#[wasm_bindgen]
impl DecodedWav {
    #[wasm_bindgen(getter)]
    pub fn sample_rate_hz(&self) -> u32 {
        self.audio.sample_rate_hz
    }

    #[wasm_bindgen(getter)]
    pub fn frame_count(&self) -> usize {
        self.audio.samples.len()
    }

    /// The mono samples in [-1, 1] (a copy).
    pub fn samples(&self) -> Vec<f32> {
        self.audio.samples.clone()
    }
}

/// Read a WAV file held in memory (PCM 8–32 bit or float, any channel count).
#[wasm_bindgen]
pub fn decode_wav(bytes: &[u8]) -> std::result::Result<DecodedWav, JsError> {
    wav::decode_wav(bytes).map(|audio| DecodedWav { audio }).map_err(js_error)
}

/// Segment kinds as small integers for a `Uint8Array` (mirrored in `web/shared/protocol.ts`).
pub fn segment_kind_code(kind: SegmentKind) -> u8 {
    match kind {
        SegmentKind::Silence => 0,
        SegmentKind::Voiced => 1,
        SegmentKind::Unvoiced => 2,
    }
}

fn pulse_column(analysis: &Analysis, field: impl Fn(&Pulse) -> f64) -> Vec<f64> {
    analysis.pulses.iter().map(field).collect()
}

fn new_core_analyzer(settings_json: Option<&str>) -> Result<CoreAnalyzer> {
    let settings = match settings_json {
        None => AnalysisSettings::default(),
        Some(text) => crate::flat::read_settings(text)
            .map_err(|e| Error::InvalidInput(format!("analysis settings are not valid: {e}")))?,
    };
    CoreAnalyzer::new(settings)
}

/// Checks made at the boundary, before the core sees the samples: whatever JS hands over,
/// the facade answers with an error rather than trusting every later stage to cope. The
/// samples themselves (NaN, infinities, absurd magnitudes) are the core's first check
/// (`analysis::validate`), one vectorised pass that names the sample and its time; a second
/// scan here cost the browser ~5 % of the analysis.
fn check_input(samples: &[f32], sample_rate_hz: u32) -> Result<()> {
    if sample_rate_hz == 0 {
        return Err(Error::InvalidInput("the sample rate is 0 Hz".into()));
    }
    if samples.is_empty() {
        return Err(Error::InvalidInput("there are no samples".into()));
    }
    Ok(())
}

fn analyze_checked(
    analyzer: &mut CoreAnalyzer,
    samples: &[f32],
    sample_rate_hz: u32,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Analysis> {
    check_input(samples, sample_rate_hz)?;
    analyzer.analyze_with_progress(samples, sample_rate_hz, progress)
}

/// The document `lipsurf analyze` prints (issue 2's contract), fields in contract order.
#[cfg(feature = "full")]
#[derive(Serialize)]
struct TimelineDocument<'a> {
    format: &'static str,
    version: u32,
    sample_rate_hz: u32,
    duration_s: f64,
    segments: &'a [Segment],
    pulses: &'a [Pulse],
}

#[cfg(feature = "full")]
fn timeline_json(analysis: &Analysis) -> Result<String> {
    let doc = TimelineDocument {
        format: "lipsurf-timeline",
        version: 1,
        sample_rate_hz: analysis.sample_rate_hz,
        duration_s: analysis.duration_s,
        segments: &analysis.segments,
        pulses: &analysis.pulses,
    };
    serde_json::to_string(&doc).map_err(|e| Error::InvalidInput(format!("cannot write JSON: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_analysis() -> Analysis {
        Analysis {
            sample_rate_hz: 16_000,
            duration_s: 0.5,
            segments: vec![
                Segment { start_s: 0.0, end_s: 0.1, kind: SegmentKind::Silence },
                Segment { start_s: 0.1, end_s: 0.4, kind: SegmentKind::Voiced },
                Segment { start_s: 0.4, end_s: 0.5, kind: SegmentKind::Unvoiced },
            ],
            pulses: vec![
                Pulse { t_s: 0.1, period_s: 0.005, f0_hz: 200.0, mean_khz: 1.5, variance_khz2: 1.1 },
                Pulse { t_s: 0.105, period_s: 0.004, f0_hz: 250.0, mean_khz: 1.7, variance_khz2: 1.2 },
            ],
            frames: Vec::new(),
        }
    }

    #[test]
    fn columns_follow_the_pulses_in_order() {
        let r = AnalysisResult::from(sample_analysis());
        assert_eq!(r.pulse_count(), 2);
        assert_eq!(r.pulses_t_s(), vec![0.1, 0.105]);
        assert_eq!(r.pulses_period_s(), vec![0.005, 0.004]);
        assert_eq!(r.pulses_f0_hz(), vec![200.0, 250.0]);
        assert_eq!(r.pulses_mean_khz(), vec![1.5, 1.7]);
        assert_eq!(r.pulses_variance_khz2(), vec![1.1, 1.2]);
        assert_eq!(r.segments_start_s(), vec![0.0, 0.1, 0.4]);
        assert_eq!(r.segments_end_s(), vec![0.1, 0.4, 0.5]);
        assert_eq!(r.segments_kind(), vec![0, 1, 2]);
    }

    #[test]
    fn json_follows_the_cli_contract() {
        let text = timeline_json(&sample_analysis()).unwrap();
        assert!(text.starts_with(r#"{"format":"lipsurf-timeline","version":1,"sample_rate_hz":16000,"#));
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["duration_s"], 0.5);
        assert_eq!(v["segments"][1]["kind"], "voiced");
        assert_eq!(v["segments"].as_array().unwrap().len(), 3);
        assert_eq!(v["pulses"][1]["f0_hz"], 250.0);
        assert_eq!(v["pulses"][0]["variance_khz2"], 1.1);
        assert!(v.get("frames").is_none(), "frames are not part of version 1");
    }

    #[test]
    fn bad_input_is_refused_before_the_core() {
        assert!(matches!(check_input(&[0.0; 4], 0), Err(Error::InvalidInput(_))));
        assert!(matches!(check_input(&[], 16_000), Err(Error::InvalidInput(_))));
        assert!(check_input(&[0.0, 0.5, -0.5], 16_000).is_ok());
        // Bad samples are the core's to refuse, through the same call.
        let mut core = new_core_analyzer(None).unwrap();
        for bad in [f32::NAN, f32::INFINITY, -f32::INFINITY, 1e30] {
            let samples = [0.0, 0.1, bad, 0.0];
            let Err(Error::InvalidInput(m)) = analyze_checked(&mut core, &samples, 16_000, &mut |_| true)
            else {
                panic!("{bad} accepted");
            };
            assert!(m.contains("sample 2 (at 0.000 s)"), "{m}");
        }
    }

    #[test]
    fn decoded_wav_is_the_cli_reading() {
        let samples: Vec<f32> = (0..100).map(|i| ((i as f32) * 0.1).sin() * 0.5).collect();
        let bytes = wav::encode_wav_i16(&samples, 22_050);
        let decoded = decode_wav(&bytes).unwrap();
        let cli = wav::decode_wav(&bytes).unwrap();
        assert_eq!(decoded.sample_rate_hz(), 22_050);
        assert_eq!(decoded.frame_count(), 100);
        assert_eq!(decoded.samples(), cli.samples);
    }

    #[test]
    fn settings_come_from_json_or_default() {
        let a = new_core_analyzer(None).unwrap();
        assert_eq!(a.settings(), &AnalysisSettings::default());
        let b = new_core_analyzer(Some(r#"{"min_f0_hz": 75.0}"#)).unwrap();
        assert_eq!(b.settings().min_f0_hz, 75.0);
        assert_eq!(b.settings().max_f0_hz, AnalysisSettings::default().max_f0_hz);
        assert!(matches!(new_core_analyzer(Some("{not json")), Err(Error::InvalidInput(_))));
        assert!(matches!(new_core_analyzer(Some(r#"{"speed": 2}"#)), Err(Error::InvalidInput(_))));
    }
}
