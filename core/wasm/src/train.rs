//! Training for JS: labelled takes in, a `lipsurf-model` document and the trainer's report out.
//!
//! ```js
//! const trainer = new Trainer('My voice');              // the model's default name
//! const take = trainer.add_take('aa', samples, 48000, 'aa take 1'); // analysed now
//! take.pulses_mean_khz(); take.steady_start; take.problem;          // for the moment plane
//! const result = trainer.build('');                                 // throws when nothing is usable
//! result.model_json; JSON.parse(result.report_json).warnings;
//! ```
//!
//! The same steps as `lipsurf train` ([`analyse_take`] per take, then [`build_model`] over
//! all of them in the order they were added), so the same samples give the same model.
//! A [`Trainer`] keeps every take's analysis, so removing a take or building again does not
//! re-analyse anything.

use lipsurf_core::analysis::Analyzer as CoreAnalyzer;
use lipsurf_core::model::{Model as CoreModel, Sound};
use lipsurf_core::train::{
    analyse_take, build_model, steady_part, AnalysedTake, Take, TrainReport, TrainSettings, MAX_CLIPPED,
    MIN_STEADY_S,
};
use lipsurf_core::{Error, MouthParams, Pulse, Result};
use serde_json::json;
use wasm_bindgen::prelude::*;

use crate::js_error;

/// Takes a trainer holds at most (about an hour of takes at a few seconds each).
const MAX_TAKES: usize = 1000;

/// The trainer without the JS boundary (tested natively).
pub(crate) struct TrainerCore {
    analyzer: CoreAnalyzer,
    settings: TrainSettings,
    takes: Vec<(u32, AnalysedTake)>,
    next_id: u32,
}

/// One analysed take: its pulses, its steady part and, if it cannot be used, why.
#[wasm_bindgen]
pub struct TakeAnalysis {
    id: u32,
    sound: Sound,
    pulses: Vec<Pulse>,
    steady: Option<std::ops::Range<usize>>,
    problem: Option<String>,
    duration_s: f64,
}

impl TrainerCore {
    pub(crate) fn new(name: &str) -> Result<TrainerCore> {
        let settings = TrainSettings {
            name: if name.trim().is_empty() { "trained".into() } else { name.trim().to_string() },
            method: "lipsurf Train page: steady voiced parts of microphone takes".into(),
            ..TrainSettings::default()
        };
        Ok(TrainerCore {
            analyzer: CoreAnalyzer::new(settings.analysis.clone())?,
            settings,
            takes: Vec::new(),
            next_id: 1,
        })
    }

    pub(crate) fn add_take(
        &mut self,
        sound: &str,
        samples: &[f32],
        rate_hz: u32,
        source: &str,
    ) -> Result<TakeAnalysis> {
        if self.takes.len() >= MAX_TAKES {
            return Err(Error::InvalidInput(format!(
                "a session holds at most {MAX_TAKES} takes; discard some"
            )));
        }
        let sound = Sound::from_id(sound)?;
        let take = Take {
            sound,
            samples: samples.to_vec(),
            sample_rate_hz: rate_hz,
            source: source.into(),
            speaker: String::new(),
        };
        let analysed = analyse_take(&mut self.analyzer, &take);
        let id = self.next_id;
        self.next_id += 1;
        let summary = summarise(id, &analysed, samples.len(), rate_hz);
        self.takes.push((id, analysed));
        Ok(summary)
    }

    pub(crate) fn remove_take(&mut self, id: u32) -> bool {
        let before = self.takes.len();
        self.takes.retain(|(i, _)| *i != id);
        self.takes.len() != before
    }

    pub(crate) fn build(&mut self, name: &str) -> Result<(CoreModel, TrainReport)> {
        if !name.trim().is_empty() {
            self.settings.name = name.trim().to_string();
        }
        let takes: Vec<AnalysedTake> = self.takes.iter().map(|(_, t)| t.clone()).collect();
        if takes.is_empty() {
            return Err(Error::Training("record at least one take before building a model".into()));
        }
        build_model(&takes, &self.settings)
    }
}

/// Why a take cannot be used (the trainer's own tests, in its words), or `None`.
fn summarise(id: u32, take: &AnalysedTake, samples: usize, rate_hz: u32) -> TakeAnalysis {
    let duration_s = samples as f64 / rate_hz.max(1) as f64;
    let (pulses, steady, problem) = match &take.analysis {
        Err(e) => (Vec::new(), None, Some(format!("it could not be analysed ({e})"))),
        Ok(a) => {
            let steady = steady_part(a, Some(take.sound));
            let problem = if take.clipped_fraction > MAX_CLIPPED {
                Some(format!(
                    "it is clipped ({:.1} % of samples at full scale); record it quieter",
                    take.clipped_fraction * 100.0
                ))
            } else if a.pulses.is_empty() {
                Some("no voiced speech found".to_string())
            } else {
                match &steady {
                    None => Some("its voiced part is too short".to_string()),
                    Some(r) => {
                        let p = &a.pulses[r.clone()];
                        let steady_s =
                            p.last().map_or(0.0, |l| l.t_s + l.period_s) - p.first().map_or(0.0, |f| f.t_s);
                        (steady_s < MIN_STEADY_S).then(|| {
                            format!(
                                "its steady part is too short ({:.0} ms; hold the sound longer)",
                                steady_s * 1000.0
                            )
                        })
                    }
                }
            };
            (a.pulses.clone(), steady, problem)
        }
    };
    TakeAnalysis { id, sound: take.sound, pulses, steady, problem, duration_s }
}

/// The report as the JSON the Train page shows: takes, per-sound clusters and the warnings.
fn report_json(report: &TrainReport) -> String {
    let takes: Vec<_> = report
        .takes
        .iter()
        .map(|t| {
            json!({
                "sound": t.sound.id(), "source": t.source, "number": t.number, "pulses": t.pulses,
                "steady_s": t.steady_s, "unusable": t.unusable,
            })
        })
        .collect();
    let sounds: Vec<_> = report
        .sounds
        .iter()
        .map(|s| {
            json!({
                "sound": s.sound.id(), "takes_used": s.takes_used, "pulses_used": s.pulses_used,
                "pulses_dropped": s.pulses_dropped, "points": s.points, "center": s.center, "spread": s.spread,
                "overlaps": s.overlaps.iter().map(|(o, f)| json!({"sound": o.id(), "fraction": f})).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({ "takes": takes, "sounds": sounds, "warnings": report.warnings }).to_string()
}

/// A model document with one row of its parameter table changed (`sound` is a sound id or
/// `silence`); the values are checked by the core as for any document.
pub(crate) fn with_params(model_json: &str, sound: &str, params: MouthParams) -> Result<String> {
    let model = CoreModel::from_json(model_json)?;
    let which = if sound == "silence" { None } else { Some(Sound::from_id(sound)?) };
    Ok(model.with_params(which, params)?.to_json())
}

/// Labelled takes → model.
#[wasm_bindgen]
pub struct Trainer {
    core: TrainerCore,
}

#[wasm_bindgen]
impl Trainer {
    /// A trainer whose model will be called `name`.
    #[wasm_bindgen(constructor)]
    pub fn new(name: &str) -> std::result::Result<Trainer, JsError> {
        TrainerCore::new(name).map(|core| Trainer { core }).map_err(js_error)
    }

    /// Analyses a take of `sound` (`aa`, `ee`, … `zh`) and keeps it for the model.
    pub fn add_take(
        &mut self,
        sound: &str,
        samples: &[f32],
        sample_rate_hz: u32,
        source: &str,
    ) -> std::result::Result<TakeAnalysis, JsError> {
        self.core.add_take(sound, samples, sample_rate_hz, source).map_err(js_error)
    }

    /// Forgets a take; false when there is no take of that id.
    pub fn remove_take(&mut self, id: u32) -> bool {
        self.core.remove_take(id)
    }

    #[wasm_bindgen(getter)]
    pub fn take_count(&self) -> usize {
        self.core.takes.len()
    }

    /// Builds the model (called `name`; empty keeps the trainer's name) from every take kept;
    /// fails with the trainer's reason when no take is usable.
    pub fn build(&mut self, name: &str) -> std::result::Result<TrainResult, JsError> {
        let (model, report) = self.core.build(name).map_err(js_error)?;
        Ok(TrainResult {
            model_json: model.to_json(),
            report_json: report_json(&report),
            report_text: report.to_text(),
        })
    }
}

#[wasm_bindgen]
impl TakeAnalysis {
    #[wasm_bindgen(getter)]
    pub fn id(&self) -> u32 {
        self.id
    }

    #[wasm_bindgen(getter)]
    pub fn sound(&self) -> String {
        self.sound.id().to_string()
    }

    #[wasm_bindgen(getter)]
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    #[wasm_bindgen(getter)]
    pub fn pulse_count(&self) -> usize {
        self.pulses.len()
    }

    pub fn pulses_t_s(&self) -> Vec<f64> {
        self.pulses.iter().map(|p| p.t_s).collect()
    }

    pub fn pulses_period_s(&self) -> Vec<f64> {
        self.pulses.iter().map(|p| p.period_s).collect()
    }

    pub fn pulses_mean_khz(&self) -> Vec<f64> {
        self.pulses.iter().map(|p| p.mean_khz).collect()
    }

    pub fn pulses_variance_khz2(&self) -> Vec<f64> {
        self.pulses.iter().map(|p| p.variance_khz2).collect()
    }

    /// First pulse of the steady part the trainer will use (-1 when there is none).
    #[wasm_bindgen(getter)]
    pub fn steady_start(&self) -> i32 {
        self.steady.as_ref().map_or(-1, |r| r.start as i32)
    }

    /// One past the last pulse of the steady part (-1 when there is none).
    #[wasm_bindgen(getter)]
    pub fn steady_end(&self) -> i32 {
        self.steady.as_ref().map_or(-1, |r| r.end as i32)
    }

    /// Why the take cannot be used, in words; absent for a usable take.
    #[wasm_bindgen(getter)]
    pub fn problem(&self) -> Option<String> {
        self.problem.clone()
    }
}

/// A built model and the trainer's report.
#[wasm_bindgen]
pub struct TrainResult {
    model_json: String,
    report_json: String,
    report_text: String,
}

#[wasm_bindgen]
impl TrainResult {
    /// The `lipsurf-model` document.
    #[wasm_bindgen(getter)]
    pub fn model_json(&self) -> String {
        self.model_json.clone()
    }

    /// `{takes: [...], sounds: [...], warnings: [...]}` (see the Train page).
    #[wasm_bindgen(getter)]
    pub fn report_json(&self) -> String {
        self.report_json.clone()
    }

    /// The report as `lipsurf train` prints it.
    #[wasm_bindgen(getter)]
    pub fn report_text(&self) -> String {
        self.report_text.clone()
    }
}

/// `model_json` with the parameter row of `sound` (or `silence`) set to the four values.
#[wasm_bindgen]
pub fn model_with_params(
    model_json: &str,
    sound: &str,
    jaw: f32,
    flare: f32,
    edges: f32,
    corners: f32,
) -> std::result::Result<String, JsError> {
    with_params(model_json, sound, MouthParams::new(jaw, flare, edges, corners)).map_err(js_error)
}

#[cfg(test)]
mod tests {
    use super::*;
    use lipsurf_core::train::train;
    use lipsurf_core::wav::read_wav_file;
    use std::path::Path;

    const SOUNDS: [&str; 8] = ["aa", "ee", "oo", "ey", "ae", "o", "z", "zh"];

    fn fixture(voice: &str, sound: &str) -> (Vec<f32>, u32) {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests/fixtures/voices")
            .join(voice)
            .join(format!("{sound}_sus-a.wav"));
        let a = read_wav_file(&path).unwrap();
        (a.samples, a.sample_rate_hz)
    }

    #[test]
    fn same_takes_same_model_as_the_core_trainer() {
        let mut trainer = TrainerCore::new("trained").unwrap();
        let mut takes = Vec::new();
        for s in SOUNDS {
            let (x, rate) = fixture("en-us+m1", s);
            let t = trainer.add_take(s, &x, rate, s).unwrap();
            assert!(t.problem.is_none(), "{s}: {:?}", t.problem);
            assert!(t.steady.is_some() && !t.pulses.is_empty());
            takes.push(Take {
                sound: Sound::from_id(s).unwrap(),
                samples: x,
                sample_rate_hz: rate,
                source: s.into(),
                speaker: String::new(),
            });
        }
        let (page, report) = trainer.build("").unwrap();
        let (core, _) =
            train(&takes, &TrainSettings { method: trainer.settings.method.clone(), ..Default::default() })
                .unwrap();
        assert_eq!(page.doc().sounds, core.doc().sounds);
        assert_eq!(page.doc().parameters, core.doc().parameters);
        let json: serde_json::Value = serde_json::from_str(&report_json(&report)).unwrap();
        assert_eq!(json["sounds"].as_array().unwrap().len(), 8);
        assert_eq!(json["takes"].as_array().unwrap().len(), 8);
    }

    #[test]
    fn removing_a_take_and_unusable_takes() {
        let mut trainer = TrainerCore::new("  ").unwrap();
        assert!(trainer.build("x").is_err(), "built from nothing");
        let silent = trainer.add_take("aa", &vec![0.0; 16_000], 16_000, "quiet").unwrap();
        assert!(silent.problem.as_deref().unwrap().contains("no voiced speech"));
        assert!(trainer.build("").is_err());
        let clipped = trainer.add_take("ee", &vec![1.0; 16_000], 16_000, "loud").unwrap();
        assert!(clipped.problem.is_some());
        let (x, rate) = fixture("en-gb", "aa");
        let good = trainer.add_take("aa", &x, rate, "good").unwrap();
        let (y, rate_y) = fixture("en-gb", "oo");
        let other = trainer.add_take("oo", &y, rate_y, "other").unwrap();
        let (model, report) = trainer.build("Named").unwrap();
        assert_eq!(model.doc().name, "Named");
        assert!(report.warnings.iter().any(|w| w.contains("unusable")), "{:?}", report.warnings);
        assert!(trainer.remove_take(silent.id) && !trainer.remove_take(silent.id));
        assert!(trainer.remove_take(clipped.id));
        assert_eq!(trainer.takes.len(), 2);
        assert!(trainer.remove_take(good.id));
        assert!(trainer.build("").is_err(), "one sound is not a model");
        assert!(trainer.remove_take(other.id));
        assert!(trainer.add_take("xx", &x, rate, "?").is_err());
        assert!(trainer.add_take("aa", &x, 10, "?").is_ok_and(|t| t.problem.is_some()));
    }

    #[test]
    fn parameter_edits_are_validated() {
        let json = CoreModel::builtin().unwrap().to_json();
        let edited = with_params(&json, "aa", MouthParams::new(0.5, 0.1, -0.2, 0.3)).unwrap();
        let m = CoreModel::from_json(&edited).unwrap();
        assert_eq!(m.doc().parameters["aa"], MouthParams::new(0.5, 0.1, -0.2, 0.3));
        assert!(with_params(&json, "aa", MouthParams::new(f32::NAN, 0.0, 0.0, 0.0)).is_err());
        assert!(with_params(&json, "nope", MouthParams::CLOSED).is_err());
        assert!(with_params("{", "aa", MouthParams::CLOSED).is_err());
        assert!(with_params(&json, "silence", MouthParams::CLOSED).is_ok());
    }
}
