//! Models for JS: the built-in model or a model document, validated and with its predictor
//! surfaces built once, behind an opaque handle.
//!
//! ```js
//! const model = Model.builtin();            // or Model.from_json(text) (throws on a bad document)
//! const analyzer = new Analyzer(model.analysis_settings_json());
//! const prediction = Prediction.predict(result, model); // one mouth value per pulse
//! ```
//!
//! A model decides how the voice is analysed (its analysis settings) as well as how the
//! moments map to mouth values, so a page analyses with the settings of the model it uses.

use lipsurf_core::model::Model as CoreModel;
use lipsurf_core::Result;
use wasm_bindgen::prelude::*;

use crate::js_error;

/// The built-in model, read from its packed form (the same document and validation as the
/// core's `Model::builtin`, without linking a serde reader of model documents).
pub(crate) fn builtin_model() -> Result<CoreModel> {
    CoreModel::builtin_packed()
}

/// A validated lipsurf model.
#[wasm_bindgen]
pub struct Model {
    inner: CoreModel,
}

#[wasm_bindgen]
impl Model {
    /// The built-in model that needs no training.
    pub fn builtin() -> std::result::Result<Model, JsError> {
        builtin_model().map(|inner| Model { inner }).map_err(js_error)
    }

    /// The model's name from its document.
    #[wasm_bindgen(getter)]
    pub fn name(&self) -> String {
        self.inner.doc().name.clone()
    }

    /// The analysis settings the model must be applied with, as the JSON `Analyzer` takes.
    pub fn analysis_settings_json(&self) -> String {
        crate::flat::analysis_settings_json(self.inner.analysis_settings())
    }
}

/// Model documents from users: only in the full build (the core's reader and writer).
#[cfg(feature = "full")]
#[wasm_bindgen]
impl Model {
    /// Reads a `lipsurf-model` document; a document that is not one, or not valid, is
    /// refused with a message naming the problem.
    pub fn from_json(text: &str) -> std::result::Result<Model, JsError> {
        CoreModel::from_json(text).map(|inner| Model { inner }).map_err(js_error)
    }

    /// The document as JSON (reads back to an equal model).
    pub fn to_json(&self) -> String {
        self.inner.to_json()
    }
}

impl Model {
    pub(crate) fn core(&self) -> &CoreModel {
        &self.inner
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_is_the_cores_builtin() {
        assert!(builtin_model().unwrap() == CoreModel::builtin().unwrap());
    }

    #[test]
    fn builtin_round_trips_through_json() {
        let m = Model::builtin().unwrap_or_else(|_| panic!("built-in model"));
        let again = CoreModel::from_json(&m.to_json()).unwrap();
        assert!(again == *m.core());
        assert!(!m.name().is_empty());
    }

    #[test]
    fn settings_json_is_what_the_analyzer_reads() {
        let m = Model::builtin().unwrap_or_else(|_| panic!("built-in model"));
        let json = m.analysis_settings_json();
        let settings: lipsurf_core::AnalysisSettings = serde_json::from_str(&json).unwrap();
        assert_eq!(&settings, m.core().analysis_settings());
    }

    #[test]
    fn bad_documents_are_refused_by_the_core() {
        // JsError cannot be built off wasm32, so the refusals are checked on the core call the
        // facade forwards to.
        for text in ["", "{", "[]", r#"{"format":"other"}"#, r#"{"format":"lipsurf-model","version":9}"#] {
            assert!(CoreModel::from_json(text).is_err(), "{text} accepted");
        }
    }
}
