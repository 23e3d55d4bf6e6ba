//! Mouth pictures for JS: the core renderer behind an opaque handle.
//!
//! [`MouthRenderer`] owns the core renderer (pixmap, clip mask, path buffer) for one
//! picture size, so drawing a frame allocates no picture in Rust. Pixels come out as
//! **straight-alpha** RGBA8, which is what `ImageData` holds (the core's native output is
//! premultiplied; with the default opaque style the two are identical):
//!
//! ```js
//! const mouth = new MouthRenderer(256);            // or new MouthRenderer(256, styleJson)
//! const image = new ImageData(mouth.render(jaw, flare, edges, corners), 256);
//! ctx.putImageData(image, 0, 0);
//! // or, reusing one ImageData per size:
//! mouth.render_into(jaw, flare, edges, corners, image.data);
//! ```
//!
//! Nothing here panics: sizes and styles are checked in the constructor, parameter values
//! are clamped for drawing (NaN draws the closed mouth), and a buffer of the wrong length
//! is refused with a `JsError`.

use lipsurf_core::render::{MouthRenderer as CoreRenderer, MouthStyle};
use lipsurf_core::MouthParams;
use wasm_bindgen::prelude::*;
use wasm_bindgen::Clamped;

use crate::js_error;

/// The core's `MouthStyle::from_json`, read with the facade's JSON reader. Only the full build
/// reads styles: the pages draw the default one.
#[cfg(feature = "full")]
fn style_from_json(text: &str) -> lipsurf_core::Result<MouthStyle> {
    let style: MouthStyle = crate::json::from_str(text)
        .map_err(|e| lipsurf_core::Error::InvalidInput(format!("style JSON: {e}")))?;
    style.validate()?;
    Ok(style)
}

/// A reusable mouth renderer for square pictures of one size.
#[wasm_bindgen]
pub struct MouthRenderer {
    inner: CoreRenderer,
}

#[wasm_bindgen]
impl MouthRenderer {
    /// A renderer for `size_px` × `size_px` pictures (16–4096; the look is designed for
    /// 64–1024) in the default style, or in `style_json` (any subset of the fields of the
    /// core's `MouthStyle`; unknown fields are refused).
    #[wasm_bindgen(constructor)]
    pub fn new(size_px: u32, style_json: Option<String>) -> Result<MouthRenderer, JsError> {
        let style = match style_json.as_deref() {
            #[cfg(feature = "full")]
            Some(text) => style_from_json(text).map_err(js_error)?,
            #[cfg(not(feature = "full"))]
            Some(_) => return Err(JsError::new("this build of the module draws only the default style")),
            None => MouthStyle::default(),
        };
        CoreRenderer::new(size_px, style).map(|inner| MouthRenderer { inner }).map_err(js_error)
    }

    /// Side of the pictures, in pixels.
    #[wasm_bindgen(getter)]
    pub fn size_px(&self) -> u32 {
        self.inner.size_px()
    }

    /// Bytes in one picture: `size_px * size_px * 4`.
    #[wasm_bindgen(getter)]
    pub fn byte_length(&self) -> usize {
        self.inner.pixels().len()
    }

    /// Draws one pose and returns a copy of its straight-alpha RGBA8 pixels as a
    /// `Uint8ClampedArray`, ready for `new ImageData(pixels, size_px)`.
    #[wasm_bindgen(unchecked_return_type = "Uint8ClampedArray<ArrayBuffer>")]
    pub fn render(&mut self, jaw: f32, flare: f32, edges: f32, corners: f32) -> Clamped<Vec<u8>> {
        Clamped(self.inner.render_straight(MouthParams::new(jaw, flare, edges, corners)).to_vec())
    }

    /// Draws one pose into `out` (for example an `ImageData`'s `data`; any 8-bit typed
    /// array), which must hold exactly `byte_length` bytes.
    pub fn render_into(
        &mut self,
        jaw: f32,
        flare: f32,
        edges: f32,
        corners: f32,
        #[wasm_bindgen(unchecked_param_type = "Uint8ClampedArray | Uint8Array")] out: &mut [u8],
    ) -> Result<(), JsError> {
        let expected = self.byte_length();
        if out.len() != expected {
            return Err(JsError::new(&format!(
                "render_into: the buffer holds {} bytes, a {}-px picture needs {expected}",
                out.len(),
                self.size_px()
            )));
        }
        out.copy_from_slice(self.inner.render_straight(MouthParams::new(jaw, flare, edges, corners)));
        Ok(())
    }
}
