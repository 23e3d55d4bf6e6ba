//! A WAV file decoded slice by slice for JS: the page's worker keeps a long file as its Blob
//! and reads it in `Blob.slice` pieces, one pass per analysis pass, so neither the file's
//! bytes nor its samples are ever held whole. [`WavStream`] is the core's
//! [`lipsurf_core::wav::WavStream`]: the CLI's format checks and samples, bit for bit.

use lipsurf_core::wav;
use wasm_bindgen::prelude::*;

use crate::js_error;

/// A WAV file's header, and the decoder of its data chunk's bytes into mono samples.
#[wasm_bindgen]
pub struct WavStream {
    inner: wav::WavStream,
    out: Vec<f32>,
}

#[wasm_bindgen]
impl WavStream {
    /// `head` is the file's first bytes (at least through the data chunk's header; 64 KiB
    /// covers the chunks writers put before it), `file_bytes` the file's length. Errors are
    /// `decode_wav`'s for the same file, or that the header runs past `head`.
    #[wasm_bindgen(constructor)]
    pub fn new(head: &[u8], file_bytes: f64) -> Result<WavStream, JsError> {
        if !(file_bytes.is_finite() && file_bytes >= 0.0 && file_bytes <= usize::MAX as f64) {
            return Err(JsError::new(&format!("a file of {file_bytes} bytes cannot be read")));
        }
        let inner = wav::WavStream::new(head, file_bytes as usize).map_err(js_error)?;
        Ok(WavStream { inner, out: Vec::new() })
    }

    #[wasm_bindgen(getter)]
    pub fn sample_rate_hz(&self) -> u32 {
        self.inner.sample_rate_hz()
    }

    #[wasm_bindgen(getter)]
    pub fn channels(&self) -> usize {
        self.inner.channels()
    }

    /// Samples (frames of all channels) in the file.
    #[wasm_bindgen(getter)]
    pub fn frame_count(&self) -> usize {
        self.inner.frames()
    }

    /// Offset of the first sample's byte in the file.
    #[wasm_bindgen(getter)]
    pub fn data_offset(&self) -> f64 {
        self.inner.data_offset() as f64
    }

    /// Bytes of the data chunk's whole frames, from `data_offset` on.
    #[wasm_bindgen(getter)]
    pub fn data_bytes(&self) -> f64 {
        self.inner.data_bytes() as f64
    }

    /// Frames decoded since the start or the last `rewind`.
    #[wasm_bindgen(getter)]
    pub fn frames_done(&self) -> usize {
        self.inner.frames_done()
    }

    /// Back to the first sample, for another pass.
    pub fn rewind(&mut self) {
        self.inner.rewind();
    }

    /// Most samples one call of `decode_into` gives for `n_bytes` bytes (the frames they and a
    /// partial frame left from the last call complete).
    pub fn max_samples(&self, n_bytes: usize) -> usize {
        n_bytes / self.inner.frame_bytes() + 1
    }

    /// Writes into `out` the mono samples of the frames the next `bytes` of the data chunk
    /// complete (a slice may end inside a frame; its rest comes with the next call) and
    /// returns how many. `out` is the caller's, reused from call to call, so a pass over a
    /// long file makes no array per slice; it must hold `max_samples(bytes.length)`.
    pub fn decode_into(&mut self, bytes: &[u8], out: &mut [f32]) -> Result<usize, JsError> {
        if out.len() < self.max_samples(bytes.len()) {
            return Err(JsError::new(&format!(
                "the output holds {} samples, {} bytes may give {}",
                out.len(),
                bytes.len(),
                self.max_samples(bytes.len())
            )));
        }
        self.out.clear();
        self.inner.push(bytes, &mut self.out).map_err(js_error)?;
        out[..self.out.len()].copy_from_slice(&self.out);
        Ok(self.out.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slices_give_the_cli_samples() {
        let samples: Vec<f32> = (0..1000).map(|i| ((i as f32) * 0.01).sin() * 0.7).collect();
        let bytes = wav::encode_wav_i16(&samples, 16_000);
        let cli = wav::decode_wav(&bytes).unwrap().samples;
        let mut stream = WavStream::new(&bytes[..100], bytes.len() as f64).unwrap();
        assert_eq!((stream.sample_rate_hz(), stream.channels(), stream.frame_count()), (16_000, 1, 1000));
        assert_eq!((stream.data_offset(), stream.data_bytes()), (44.0, 2000.0));
        let mut got = Vec::new();
        let mut out = vec![0.0; stream.max_samples(333)];
        for slice in bytes[44..].chunks(333) {
            let n = stream.decode_into(slice, &mut out).unwrap();
            got.extend_from_slice(&out[..n]);
        }
        assert_eq!(got, cli);
        assert_eq!(stream.frames_done(), 1000);
        stream.rewind();
        let mut all = vec![0.0; stream.max_samples(2000)];
        assert_eq!(stream.decode_into(&bytes[44..], &mut all).unwrap(), 1000);
        assert_eq!(&all[..1000], &cli[..]);
    }
}
