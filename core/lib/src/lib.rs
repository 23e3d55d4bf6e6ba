//! lipsurf-core: a voice becomes mouth animation.
//!
//! Data flow: samples → [`analysis`] (resample, pitch, glottal pulses, segments) →
//! [`moments`] per pulse → [`surface`] predictor surfaces from a [`model`] → [`timeline`]
//! frames → [`export`] formats and [`render`]ed pixels.
//! Everything here is plain Rust: no wasm-bindgen, no web-sys, tested natively.

pub mod analysis;
pub mod closure;
pub mod error;
pub mod export;
pub mod fft2;
pub mod live;
pub mod model;
pub mod moments;
pub mod order;
pub mod pitch;
pub mod render;
pub mod resample;
pub mod segment;
pub mod stockham;
pub mod stream;
pub mod surface;
pub mod timeline;
pub mod train;
pub mod types;
pub mod wav;

pub use error::{Error, Result};
pub use types::*;
