//! WAV parsing on arbitrary bytes: an error or finite mono samples, never a panic, and
//! never an allocation the file's bytes do not back.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lipsurf_core::wav::decode_wav;

fuzz_target!(|data: &[u8]| {
    if let Ok(audio) = decode_wav(data) {
        assert!(!audio.samples.is_empty());
        // Every decoded sample came from at least one byte of the file.
        assert!(audio.samples.len() <= data.len());
        assert!(audio.samples.iter().all(|s| s.is_finite()), "non-finite sample");
    }
});
