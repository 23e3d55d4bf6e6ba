//! Live voice for JS: microphone blocks in, new pulses and a smoothed mouth out.
//!
//! ```js
//! const live = new LiveVoice(modelJson /* or null: built-in */, 48000);
//! const rows = new Float64Array(live_max_pulses_per_call() * live_pulse_fields());
//! const mouth = new Float32Array(4);
//! const n = live.push(block, rows, mouth); // rows: n pulses × FIELDS, mouth: smoothed values
//! ```
//!
//! [`LiveVoice`] owns the core's [`LiveAnalyzer`] (sliding 0.3 s window; a pulse is reported
//! once its whole period has arrived), a [`LivePredictor`] (the model's surfaces with running
//! speaker statistics) and the causal [`LiveSmoother`]. The pulse buffer is allocated once and
//! reused, and the caller passes the output arrays, so a block costs no allocation on either
//! side. Between pulses the mouth is fed the model's silence pose once per 10 ms of unvoiced
//! input, so it closes when the voice stops.

use lipsurf_core::live::{LiveAnalyzer, LiveState};
use lipsurf_core::model::{LivePredictor, Model as CoreModel};
use lipsurf_core::timeline::{LiveSmoother, LiveSmootherSettings};
use lipsurf_core::{AnalysisSettings, Error, MouthParams, Pulse, Result};
use wasm_bindgen::prelude::*;

use crate::js_error;

/// Numbers per pulse row of [`LiveVoice::push`], in this order: `t_s`, `period_s`, `f0_hz`,
/// `mean_khz`, `variance_khz2`, adapted mean and variance (where the model reads the pulse),
/// the surface values jaw, flare, edges, corners, then the smoothed jaw, flare, edges,
/// corners after the pulse.
pub const FIELDS: usize = 15;
/// Most pulses one call can return: 0.3 s of voice at 500 Hz, more than any block can hold.
pub const MAX_PULSES_PER_CALL: usize = 160;
/// Unvoiced input between two silence inputs to the smoother.
const SILENCE_STEP_S: f64 = 0.01;
/// The mouth starts closing only this long after the end of the last pulse: the analyzer's
/// newest frame sits at the edge of its window and may read unvoiced in the middle of a vowel.
const CLOSE_AFTER_S: f64 = 0.06;

/// The live pipeline without the JS boundary (tested natively).
pub(crate) struct LiveCore {
    analyzer: LiveAnalyzer,
    predictor: LivePredictor,
    smoother: LiveSmoother,
    silence: MouthParams,
    pulses: Vec<Pulse>,
    mouth: MouthParams,
    last_input_t_s: f64,
    /// End of the last pulse (its start plus its period).
    last_pulse_end_s: f64,
    /// Pulses that did not fit the caller's row buffer (reported, never silently lost).
    overflowed: u64,
}

impl LiveCore {
    /// A pipeline through `model`, analysing with `settings` (the model's own when `None`).
    pub(crate) fn new(
        model: &CoreModel,
        rate_hz: u32,
        settings: Option<AnalysisSettings>,
    ) -> Result<LiveCore> {
        let settings = settings.unwrap_or_else(|| model.analysis_settings().clone());
        Ok(LiveCore {
            analyzer: LiveAnalyzer::new(settings, rate_hz)?,
            predictor: model.live(),
            smoother: LiveSmoother::new(LiveSmootherSettings::default())?,
            silence: model.silence(),
            pulses: Vec::with_capacity(MAX_PULSES_PER_CALL),
            mouth: MouthParams::CLOSED,
            last_input_t_s: f64::NEG_INFINITY,
            last_pulse_end_s: f64::NEG_INFINITY,
            overflowed: 0,
        })
    }

    /// Analyses `block`, writes one row per new pulse into `rows` (up to its length) and the
    /// smoothed mouth into `mouth`; returns the number of rows written.
    pub(crate) fn push(&mut self, block: &[f32], rows: &mut [f64], mouth: &mut [f32]) -> Result<usize> {
        if mouth.len() < 4 {
            return Err(Error::InvalidInput("the mouth array needs 4 elements".into()));
        }
        self.pulses.clear();
        let state = self.analyzer.push(block, &mut self.pulses)?;
        let capacity = rows.len() / FIELDS;
        let mut written = 0;
        for p in &self.pulses {
            let raw = self.predictor.push(p);
            let (m, v) = self.predictor.adaptation().apply(p.mean_khz, p.variance_khz2);
            self.mouth = self.smoother.push(raw, p.t_s);
            self.last_input_t_s = p.t_s;
            self.last_pulse_end_s = p.t_s + p.period_s;
            if written < capacity {
                let s = self.mouth;
                let row = [
                    p.t_s,
                    p.period_s,
                    p.f0_hz,
                    p.mean_khz,
                    p.variance_khz2,
                    m,
                    v,
                    raw.jaw.into(),
                    raw.flare.into(),
                    raw.edges.into(),
                    raw.corners.into(),
                    s.jaw.into(),
                    s.flare.into(),
                    s.edges.into(),
                    s.corners.into(),
                ];
                rows[written * FIELDS..(written + 1) * FIELDS].copy_from_slice(&row);
                written += 1;
            } else {
                self.overflowed += 1;
            }
        }
        let quiet =
            self.pulses.is_empty() && !state.voiced && state.time_s - self.last_pulse_end_s >= CLOSE_AFTER_S;
        if quiet && state.time_s - self.last_input_t_s >= SILENCE_STEP_S {
            self.mouth = self.smoother.push(self.silence, state.time_s);
            self.last_input_t_s = state.time_s;
        }
        mouth[..4].copy_from_slice(&self.mouth.to_array());
        Ok(written)
    }

    pub(crate) fn state(&self) -> LiveState {
        self.analyzer.state()
    }

    pub(crate) fn reset(&mut self) {
        self.analyzer.reset();
        self.predictor.reset();
        self.smoother.reset();
        self.mouth = MouthParams::CLOSED;
        self.last_input_t_s = f64::NEG_INFINITY;
        self.last_pulse_end_s = f64::NEG_INFINITY;
    }
}

/// Numbers per pulse row of `LiveVoice.push`.
#[wasm_bindgen]
pub fn live_pulse_fields() -> usize {
    FIELDS
}

/// Rows one `LiveVoice.push` can return at most (size its `rows` for this).
#[wasm_bindgen]
pub fn live_max_pulses_per_call() -> usize {
    MAX_PULSES_PER_CALL
}

/// The live pipeline for one microphone stream.
#[wasm_bindgen]
pub struct LiveVoice {
    core: LiveCore,
}

#[wasm_bindgen]
impl LiveVoice {
    /// A live pipeline for `rate_hz` input through the model `model_json` (a `lipsurf-model`
    /// document) or, when absent, the built-in model. `analysis_json` (an `AnalysisSettings`
    /// document) overrides the model's analysis settings: the Train page uses the trainer's
    /// settings to show a take's pulses where the trainer will see them (the mouth values are
    /// then not the model's, and are not shown).
    #[wasm_bindgen(constructor)]
    pub fn new(
        model_json: Option<String>,
        rate_hz: u32,
        analysis_json: Option<String>,
    ) -> std::result::Result<LiveVoice, JsError> {
        let model = match model_json {
            Some(text) => CoreModel::from_json(&text),
            None => CoreModel::builtin(),
        }
        .map_err(js_error)?;
        let settings = match analysis_json {
            Some(text) => Some(
                serde_json::from_str::<AnalysisSettings>(&text)
                    .map_err(|e| JsError::new(&format!("analysis settings: {e}")))?,
            ),
            None => None,
        };
        LiveCore::new(&model, rate_hz, settings).map(|core| LiveVoice { core }).map_err(js_error)
    }

    /// Feeds a block of mono samples. New pulses are written as rows of `FIELDS` numbers into
    /// `rows`, the smoothed mouth (jaw, flare, edges, corners) into `mouth`; returns the rows
    /// written. A block with a non-finite sample is refused and dropped.
    pub fn push(
        &mut self,
        block: &[f32],
        rows: &mut [f64],
        mouth: &mut [f32],
    ) -> std::result::Result<usize, JsError> {
        self.core.push(block, rows, mouth).map_err(js_error)
    }

    /// Seconds of input received.
    #[wasm_bindgen(getter)]
    pub fn time_s(&self) -> f64 {
        self.core.state().time_s
    }

    /// Level of the newest 10 ms relative to the stream's recent peak (dB).
    #[wasm_bindgen(getter)]
    pub fn level_db(&self) -> f64 {
        self.core.state().level_db
    }

    #[wasm_bindgen(getter)]
    pub fn voiced(&self) -> bool {
        self.core.state().voiced
    }

    #[wasm_bindgen(getter)]
    pub fn f0_hz(&self) -> f64 {
        self.core.state().f0_hz
    }

    /// Pulses that did not fit the row buffers so far.
    #[wasm_bindgen(getter)]
    pub fn overflowed(&self) -> f64 {
        self.core.overflowed as f64
    }

    /// Forget the stream and the speaker (a new session).
    pub fn reset(&mut self) {
        self.core.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lipsurf_core::wav::read_wav_file;
    use std::path::Path;

    fn fixture(rel: &str) -> Vec<f32> {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures").join(rel);
        read_wav_file(&path).unwrap().samples
    }

    fn run(model: &CoreModel, x: &[f32], rate: u32, block: usize) -> (Vec<[f64; FIELDS]>, Vec<[f32; 4]>) {
        let mut live = LiveCore::new(model, rate, None).unwrap();
        let mut rows = vec![0.0; MAX_PULSES_PER_CALL * FIELDS];
        let mut mouth = [0f32; 4];
        let mut out = Vec::new();
        let mut mouths = Vec::new();
        for b in x.chunks(block) {
            let n = live.push(b, &mut rows, &mut mouth).unwrap();
            for r in rows[..n * FIELDS].chunks(FIELDS) {
                out.push(<[f64; FIELDS]>::try_from(r).unwrap());
            }
            mouths.push(mouth);
        }
        (out, mouths)
    }

    #[test]
    fn an_open_vowel_opens_the_mouth_and_silence_closes_it() {
        // At 48 kHz, a microphone's usual rate, as the browser delivers it.
        let model = CoreModel::builtin().unwrap();
        let rate = 48_000;
        let mut x16 = vec![0.0f32; 8000];
        for _ in 0..3 {
            x16.extend(fixture("voices/en-us+m1/aa_sus-a.wav"));
        }
        x16.extend(vec![0.0f32; 16_000]);
        let mut x = Vec::new();
        lipsurf_core::resample::Resampler::new(16_000, rate, 7_000.0).unwrap().process(&x16, &mut x);
        let (rows, mouths) = run(&model, &x, rate, 128);
        assert!(rows.len() > 50, "{} pulses", rows.len());
        let peak_jaw = mouths.iter().map(|m| m[0]).fold(0.0f32, f32::max);
        assert!(peak_jaw > 0.3, "jaw only reached {peak_jaw}");
        // While the vowel holds, the smoothed mouth sits where the pulses are (it is not
        // pulled towards silence between pulses).
        let held: Vec<&[f64; FIELDS]> = rows.iter().filter(|r| r[0] > 1.0 && r[0] < 2.0).collect();
        let mut raw: Vec<f64> = held.iter().map(|r| r[7]).collect();
        let mut smooth: Vec<f64> = held.iter().map(|r| r[11]).collect();
        raw.sort_by(f64::total_cmp);
        smooth.sort_by(f64::total_cmp);
        let (r, s) = (raw[raw.len() / 2], smooth[smooth.len() / 2]);
        assert!((r - s).abs() < 0.05, "smoothed jaw {s} vs per-pulse {r}");
        let last = mouths.last().unwrap();
        assert!(last[0].abs() < 0.05, "mouth still open after 1 s of silence: {last:?}");
        for w in rows.windows(2) {
            assert!(w[1][0] > w[0][0], "pulse times go back");
        }
        for r in &rows {
            assert!(r.iter().all(|v| v.is_finite()), "{r:?}");
        }
    }

    #[test]
    fn block_size_does_not_change_the_pulses() {
        let model = CoreModel::builtin().unwrap();
        let x = fixture("voices/en-gb/ee_sus-a.wav");
        let (a, _) = run(&model, &x, 16_000, 128);
        let (b, _) = run(&model, &x, 16_000, 1000);
        assert_eq!(a.len(), b.len());
        for (p, q) in a.iter().zip(&b) {
            assert!((p[0] - q[0]).abs() < 1e-9 && (p[3] - q[3]).abs() < 1e-9);
        }
    }

    #[test]
    fn small_buffers_and_bad_input_are_errors_or_counted() {
        let model = CoreModel::builtin().unwrap();
        let mut live = LiveCore::new(&model, 16_000, None).unwrap();
        let mut mouth = [0f32; 4];
        assert!(live.push(&[0.0; 10], &mut [], &mut [0f32; 3]).is_err());
        assert!(live.push(&[f32::NAN], &mut [], &mut mouth).is_err());
        let x = fixture("voices/en-gb/aa_sus-a.wav");
        let written = live.push(&x, &mut [0.0; FIELDS], &mut mouth).unwrap();
        assert!(written <= 1);
        assert!(live.overflowed > 0, "the pulses beyond the row buffer were not counted");
        assert!(LiveCore::new(&model, 100, None).is_err());
        let bad = AnalysisSettings { min_f0_hz: -1.0, ..AnalysisSettings::default() };
        assert!(LiveCore::new(&model, 16_000, Some(bad)).is_err());
    }
}
