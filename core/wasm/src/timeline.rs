//! Timelines for JS: per-pulse mouth values and the animation frames built from them,
//! column by column, and every export format as text.
//!
//! The stages are separate handles so a page re-runs only what a change touches:
//!
//! ```js
//! const prediction = Prediction.predict(result, model);        // model changed → redo this
//! const anim = Animation.build(result, prediction, '{"fps":24}'); // settings changed → only this
//! anim.frames_jaw();                                            // Float32Array, one per frame
//! anim.export(result, prediction, 'rhubarb-tsv', 'take1.wav');  // the CLI's export names
//! const sheet = anim.sprite_sheet(128);                         // PNG bytes + JSON index
//! ```
//!
//! Settings are a `TimelineSettings` JSON document with any subset of its fields; unknown
//! fields and out-of-range values are refused with a `JsError` naming them. The first-load
//! build reads the scalar fields only (`flat.rs`); the poses, the closure detector and the
//! closure markers need the full build. Nothing here panics.

#[cfg(feature = "full")]
use lipsurf_core::export::cues::CueSettings;
#[cfg(feature = "full")]
use lipsurf_core::export::{export, ExportFormat, ExportInput};
#[cfg(feature = "full")]
use lipsurf_core::render::{sheet_grid, MouthStyle, SpriteSheet};
use lipsurf_core::timeline::{build_timeline, ClosureSource, Timeline, TimelineSettings};
use lipsurf_core::{Error, MouthParams, Result};
use wasm_bindgen::prelude::*;

use crate::analysis::AnalysisResult;
use crate::js_error;
use crate::model::Model;

/// One mouth value per pulse of an analysis, from one model.
#[wasm_bindgen]
pub struct Prediction {
    params: Vec<MouthParams>,
}

#[wasm_bindgen]
impl Prediction {
    /// The model's mouth values for every pulse of `analysis` (adapted to the speaker by
    /// the file's own pulses, as the CLI does).
    pub fn predict(analysis: &AnalysisResult, model: &Model) -> Prediction {
        Prediction { params: model.core().predict(analysis.analysis()) }
    }

    #[wasm_bindgen(getter)]
    pub fn pulse_count(&self) -> usize {
        self.params.len()
    }

    pub fn jaw(&self) -> Vec<f32> {
        self.params.iter().map(|p| p.jaw).collect()
    }

    pub fn flare(&self) -> Vec<f32> {
        self.params.iter().map(|p| p.flare).collect()
    }

    pub fn edges(&self) -> Vec<f32> {
        self.params.iter().map(|p| p.edges).collect()
    }

    pub fn corners(&self) -> Vec<f32> {
        self.params.iter().map(|p| p.corners).collect()
    }
}

/// The settings `Animation.build` uses when given none, as JSON (every field, the nested
/// ones too: only in the full build).
#[cfg(feature = "full")]
#[wasm_bindgen]
pub fn default_timeline_settings_json() -> String {
    crate::json::to_string(&TimelineSettings::default()).unwrap_or_default()
}

#[cfg(feature = "full")]
/// The export names `Animation.export` accepts, comma-separated, in the CLI's order.
#[wasm_bindgen]
pub fn export_format_names() -> String {
    ExportFormat::ALL.iter().map(|f| f.name()).collect::<Vec<_>>().join(",")
}

#[cfg(feature = "full")]
/// The file name ending of an export format (e.g. `timeline.json`, `tsv`).
#[wasm_bindgen]
pub fn export_extension(format: &str) -> std::result::Result<String, JsError> {
    format.parse::<ExportFormat>().map(|f| f.extension().to_string()).map_err(js_error)
}

#[cfg(feature = "full")]
/// The MIME type of an export format.
#[wasm_bindgen]
pub fn export_mime_type(format: &str) -> std::result::Result<String, JsError> {
    format.parse::<ExportFormat>().map(|f| f.mime_type().to_string()).map_err(js_error)
}

/// The animation frames, closures and utterances of one analysis.
#[wasm_bindgen]
pub struct Animation {
    timeline: Timeline,
}

#[wasm_bindgen]
impl Animation {
    /// Builds the timeline of `analysis` from `prediction` (which must come from the same
    /// analysis) with `settings_json` (default settings when absent).
    pub fn build(
        analysis: &AnalysisResult,
        prediction: &Prediction,
        settings_json: Option<String>,
    ) -> std::result::Result<Animation, JsError> {
        build(analysis, prediction, settings_json.as_deref()).map_err(js_error)
    }

    #[wasm_bindgen(getter)]
    pub fn fps(&self) -> f64 {
        self.timeline.fps
    }

    /// Duration of the audio.
    #[wasm_bindgen(getter)]
    pub fn duration_s(&self) -> f64 {
        self.timeline.duration_s
    }

    /// End of the last frame (at least the audio's duration).
    #[wasm_bindgen(getter)]
    pub fn end_s(&self) -> f64 {
        self.timeline.end_s()
    }

    #[wasm_bindgen(getter)]
    pub fn frame_count(&self) -> usize {
        self.timeline.frames.len()
    }

    pub fn frames_t_s(&self) -> Vec<f64> {
        self.timeline.frames.iter().map(|f| f.t_s).collect()
    }

    pub fn frames_jaw(&self) -> Vec<f32> {
        self.frame_column(|p| p.jaw)
    }

    pub fn frames_flare(&self) -> Vec<f32> {
        self.frame_column(|p| p.flare)
    }

    pub fn frames_edges(&self) -> Vec<f32> {
        self.frame_column(|p| p.edges)
    }

    pub fn frames_corners(&self) -> Vec<f32> {
        self.frame_column(|p| p.corners)
    }

    /// How far a closure holds the lips shut in each frame (0‥1).
    pub fn frames_closure(&self) -> Vec<f32> {
        self.timeline.frames.iter().map(|f| f.closure).collect()
    }

    pub fn closures_start_s(&self) -> Vec<f64> {
        self.timeline.closures.iter().map(|c| c.start_s).collect()
    }

    pub fn closures_end_s(&self) -> Vec<f64> {
        self.timeline.closures.iter().map(|c| c.end_s).collect()
    }

    /// One code per closure: 0 an animator marker, 1 found in the audio.
    pub fn closures_source(&self) -> Vec<u8> {
        self.timeline.closures.iter().map(|c| u8::from(c.source == ClosureSource::Detected)).collect()
    }

    pub fn utterances_start_s(&self) -> Vec<f64> {
        self.timeline.utterances.iter().map(|u| u.start_s).collect()
    }

    pub fn utterances_end_s(&self) -> Vec<f64> {
        self.timeline.utterances.iter().map(|u| u.end_s).collect()
    }
}

/// The exports: only in the full build (the first load draws and plays; it exports nothing).
#[cfg(feature = "full")]
#[wasm_bindgen]
impl Animation {
    /// The timeline in `format` (one of `export_format_names()`); `sound_file` is recorded
    /// in the Rhubarb JSON and XML documents.
    pub fn export(
        &self,
        analysis: &AnalysisResult,
        prediction: &Prediction,
        format: &str,
        sound_file: &str,
    ) -> std::result::Result<String, JsError> {
        self.export_text(analysis, prediction, format, sound_file).map_err(js_error)
    }

    /// Every frame drawn at `frame_px` in one PNG grid, with its JSON index naming `image`.
    pub fn sprite_sheet(&self, frame_px: u32, image: &str) -> std::result::Result<SpriteSheetFile, JsError> {
        self.sheet(frame_px, image).map_err(js_error)
    }
}

impl Animation {
    fn frame_column(&self, field: impl Fn(&MouthParams) -> f32) -> Vec<f32> {
        self.timeline.frames.iter().map(|f| field(&f.params)).collect()
    }

    #[cfg(feature = "full")]
    fn export_text(
        &self,
        analysis: &AnalysisResult,
        prediction: &Prediction,
        format: &str,
        sound_file: &str,
    ) -> Result<String> {
        let format: ExportFormat = format.parse()?;
        check_same_analysis(analysis, prediction)?;
        let cues = CueSettings { sound_file: sound_file.to_string(), ..CueSettings::default() };
        let input = ExportInput {
            analysis: analysis.analysis(),
            pulse_params: Some(&prediction.params),
            timeline: &self.timeline,
            cues: &cues,
        };
        export(format, &input)
    }

    #[cfg(feature = "full")]
    fn sheet(&self, frame_px: u32, image: &str) -> Result<SpriteSheetFile> {
        let frames = &self.timeline.frames;
        check_sheet_memory(frames.len(), frame_px)?;
        let mut sheet = SpriteSheet::new(frames.len(), frame_px, None, &MouthStyle::default(), image)?;
        for f in frames {
            sheet.push(f.t_s, f.params)?;
        }
        let (png, index) = sheet.finish()?;
        let index_json = serde_json::to_string_pretty(&index)
            .map_err(|e| Error::InvalidInput(format!("cannot write the sheet index: {e}")))?;
        Ok(SpriteSheetFile { png, index_json })
    }
}

#[cfg(feature = "full")]
/// A sprite sheet: the PNG and its `lipsurf-sprite-sheet` JSON index.
#[wasm_bindgen]
pub struct SpriteSheetFile {
    png: Vec<u8>,
    index_json: String,
}

#[cfg(feature = "full")]
#[wasm_bindgen]
impl SpriteSheetFile {
    pub fn png(&self) -> Vec<u8> {
        self.png.clone()
    }

    #[wasm_bindgen(getter)]
    pub fn index_json(&self) -> String {
        self.index_json.clone()
    }
}

#[cfg(feature = "full")]
/// Largest sprite sheet picture drawn in the browser. The core allows sheets of up to
/// 16384 px a side (1 GiB of pixels); in WASM a failed allocation of that size aborts the
/// instance instead of returning an error, so the facade refuses such sheets up front.
const MAX_SHEET_BYTES: u64 = 256 << 20;

#[cfg(feature = "full")]
fn check_sheet_memory(frames: usize, frame_px: u32) -> Result<()> {
    let (columns, rows) = sheet_grid(frames, frame_px, None)?;
    let bytes = u64::from(columns) * u64::from(rows) * u64::from(frame_px).pow(2) * 4;
    if bytes > MAX_SHEET_BYTES {
        return Err(Error::InvalidInput(format!(
            "a sprite sheet of {frames} frames at {frame_px} px would take {} MB, more than the {} MB \
             drawn in the browser: choose a smaller frame size",
            bytes >> 20,
            MAX_SHEET_BYTES >> 20
        )));
    }
    Ok(())
}

fn check_same_analysis(analysis: &AnalysisResult, prediction: &Prediction) -> Result<()> {
    let pulses = analysis.analysis().pulses.len();
    if prediction.params.len() != pulses {
        return Err(Error::InvalidInput(format!(
            "the prediction has {} mouth values but the analysis {pulses} pulses: predict from this analysis",
            prediction.params.len()
        )));
    }
    Ok(())
}

fn parse_settings(settings_json: Option<&str>) -> Result<TimelineSettings> {
    match settings_json {
        None => Ok(TimelineSettings::default()),
        Some(text) => crate::flat::read_settings(text)
            .map_err(|e| Error::InvalidInput(format!("timeline settings are not valid: {e}"))),
    }
}

fn build(
    analysis: &AnalysisResult,
    prediction: &Prediction,
    settings_json: Option<&str>,
) -> Result<Animation> {
    let settings = parse_settings(settings_json)?;
    check_same_analysis(analysis, prediction)?;
    build_timeline(analysis.analysis(), &prediction.params, &settings).map(|timeline| Animation { timeline })
}

#[cfg(test)]
mod tests {
    use super::*;
    use lipsurf_core::{Analysis, Pulse, Segment, SegmentKind};

    /// Half a second of speech: a voiced run of 200 Hz pulses between two silences.
    fn speech() -> AnalysisResult {
        let pulses = (0..60)
            .map(|i| Pulse {
                t_s: 0.2 + i as f64 * 0.005,
                period_s: 0.005,
                f0_hz: 200.0,
                mean_khz: 1.2 + 0.01 * (i % 7) as f64,
                variance_khz2: 1.1,
            })
            .collect();
        AnalysisResult::from(Analysis {
            sample_rate_hz: 16_000,
            duration_s: 1.0,
            segments: vec![
                Segment { start_s: 0.0, end_s: 0.2, kind: SegmentKind::Silence },
                Segment { start_s: 0.2, end_s: 0.5, kind: SegmentKind::Voiced },
                Segment { start_s: 0.5, end_s: 1.0, kind: SegmentKind::Silence },
            ],
            pulses,
            frames: Vec::new(),
        })
    }

    fn model() -> Model {
        Model::builtin().unwrap_or_else(|_| panic!("built-in model"))
    }

    #[test]
    fn columns_have_one_entry_per_frame_and_pulse() {
        let a = speech();
        let p = Prediction::predict(&a, &model());
        assert_eq!(p.pulse_count(), 60);
        assert_eq!(p.jaw().len(), 60);
        let anim = build(&a, &p, Some(r#"{"fps": 24}"#)).unwrap();
        assert_eq!(anim.fps(), 24.0);
        let n = anim.frame_count();
        assert!(n >= 24, "{n} frames for 1 s at 24 fps");
        for col in [anim.frames_jaw(), anim.frames_flare(), anim.frames_edges(), anim.frames_corners()] {
            assert_eq!(col.len(), n);
            assert!(col.iter().all(|v| v.is_finite()));
        }
        assert_eq!(anim.frames_t_s()[1], 1.0 / 24.0);
        // The columns are the core's frames, in order; the file starts with a shut mouth.
        let settings = TimelineSettings { fps: 24.0, ..TimelineSettings::default() };
        let core = build_timeline(a.analysis(), &p.params, &settings).unwrap();
        let jaw = anim.frames_jaw();
        assert_eq!(jaw[0], 0.0);
        for (k, f) in core.frames.iter().enumerate() {
            assert_eq!((jaw[k], anim.frames_corners()[k]), (f.params.jaw, f.params.corners), "frame {k}");
        }
        assert_eq!(anim.utterances_start_s().len(), 1);
    }

    #[test]
    fn bad_settings_and_mismatched_predictions_are_refused() {
        let a = speech();
        let p = Prediction::predict(&a, &model());
        assert!(build(&a, &p, Some(r#"{"fps": 1000}"#)).is_err());
        assert!(build(&a, &p, Some(r#"{"speed": 2}"#)).is_err());
        assert!(build(&a, &p, Some("{")).is_err());
        let other = Prediction { params: vec![MouthParams::CLOSED; 3] };
        assert!(build(&a, &other, None).is_err());
    }

    #[test]
    fn every_export_format_writes_text() {
        let a = speech();
        let p = Prediction::predict(&a, &model());
        let anim = build(&a, &p, None).unwrap();
        for name in export_format_names().split(',') {
            let text = anim.export_text(&a, &p, name, "take.wav").unwrap();
            assert!(!text.is_empty(), "{name}");
        }
        let csv = anim.export_text(&a, &p, "csv", "").unwrap();
        assert_eq!(csv.lines().count(), anim.frame_count() + 1);
        assert!(anim.export_text(&a, &p, "gif", "").is_err());
    }

    #[test]
    fn the_sprite_sheet_holds_every_frame() {
        let a = speech();
        let p = Prediction::predict(&a, &model());
        let anim = build(&a, &p, Some(r#"{"fps": 12}"#)).unwrap();
        let sheet = anim.sheet(32, "take.png").unwrap();
        assert_eq!(&sheet.png()[..8], b"\x89PNG\r\n\x1a\n");
        let index: serde_json::Value = serde_json::from_str(&sheet.index_json()).unwrap();
        assert_eq!(index["frames"].as_array().unwrap().len(), anim.frame_count());
        assert_eq!(index["image"], "take.png");
    }

    #[test]
    fn a_sheet_too_large_for_the_browser_is_refused_before_drawing() {
        // 200 frames at 1024 px: a 15 × 14 grid the core accepts (under 16384 px a side),
        // 840 MiB of pixels.
        let e = check_sheet_memory(200, 1024).unwrap_err().to_string();
        assert!(e.contains("smaller frame size"), "{e}");
        assert!(check_sheet_memory(300, 128).is_ok());
        assert!(check_sheet_memory(0, 128).is_err());
    }
}
