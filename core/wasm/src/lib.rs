//! wasm-bindgen facade over lipsurf-core. Each area lives in its own module; handles own
//! their buffers so no allocation happens per audio block. Every fallible call returns a
//! `JsError` with a readable message: a panic would poison the module (release builds
//! abort, and an aborted instance cannot be used again).
//!
//! Data crosses the boundary as typed arrays, never as one JS object per pulse or frame.

mod analysis;
mod flat;
pub mod json;
#[cfg(feature = "full")]
mod live;
mod model;
mod render;
mod surfaces;
mod timeline;
#[cfg(feature = "full")]
mod train;
#[cfg(feature = "full")]
mod wav;

pub use analysis::{decode_wav, AnalysisResult, Analyzer, DecodedWav};
// Long inputs (block analysis, sliced WAV reads) are the full build's: the page moves to it
// before it reads such a file.
#[cfg(feature = "full")]
pub use analysis::BlockAnalyzer;
#[cfg(feature = "full")]
pub use wav::WavStream;

use wasm_bindgen::JsError;

/// The one place where core errors become JS exceptions, so every module reports alike.
pub(crate) fn js_error(e: lipsurf_core::Error) -> JsError {
    JsError::new(&e.to_string())
}
