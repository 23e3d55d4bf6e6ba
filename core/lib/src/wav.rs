//! WAV input for the CLI, the web app and tests: PCM of 1 to 4 bytes per sample (8-bit
//! unsigned, 16/24/32-bit signed, any valid-bit count inside those containers), 32- and
//! 64-bit float, G.711 A-law and µ-law, plain or `WAVE_FORMAT_EXTENSIBLE`, any channel
//! count, mixed down to mono f32 (in [-1, 1] for the integer formats).
//!
//! The RIFF chunks are walked here rather than by hound: hound refuses A-law and µ-law,
//! reads samples by their valid bits instead of their container, and trusts sizes that
//! hostile or streamed files get wrong. Nothing the header claims is trusted for
//! allocation: samples are only ever made from bytes that are present.

use crate::{Error, Result};
use std::io::Cursor;

/// Mono samples and their rate.
#[derive(Debug, Clone, PartialEq)]
pub struct MonoAudio {
    pub samples: Vec<f32>,
    pub sample_rate_hz: u32,
}

/// How the samples of a data chunk are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    /// Signed integers (unsigned for one-byte containers), little-endian.
    Pcm,
    Float,
    ALaw,
    MuLaw,
}

/// What the `fmt ` chunk says.
#[derive(Debug, Clone, Copy)]
struct Format {
    encoding: Encoding,
    channels: usize,
    sample_rate_hz: u32,
    /// Bytes per sample of one channel (`block_align / channels`).
    width: usize,
}

const WAVE_FORMAT_PCM: u16 = 0x0001;
const WAVE_FORMAT_IEEE_FLOAT: u16 = 0x0003;
const WAVE_FORMAT_ALAW: u16 = 0x0006;
const WAVE_FORMAT_MULAW: u16 = 0x0007;
const WAVE_FORMAT_EXTENSIBLE: u16 = 0xFFFE;
/// The last 14 bytes of every `KSDATAFORMAT_SUBTYPE_*` GUID whose first two bytes are a
/// format tag (`xxxxxxxx-0000-0010-8000-00aa00389b71`).
const SUBTYPE_GUID_TAIL: [u8; 14] = [0, 0, 0, 0, 0x10, 0, 0x80, 0, 0, 0xAA, 0, 0x38, 0x9B, 0x71];
/// A data size streaming writers leave when they cannot seek back: "to the end of the file".
const UNKNOWN_SIZE: u32 = u32::MAX;

/// Decode a WAV file held in memory. Truncated or malformed files are errors, never panics.
pub fn decode_wav(bytes: &[u8]) -> Result<MonoAudio> {
    check_header(bytes)?;
    let (format, data) = chunks(bytes)?;
    let frame_bytes = format.channels * format.width;
    let frames = data.len() / frame_bytes;
    if frames == 0 {
        return Err(Error::Wav("the file holds no audio samples".into()));
    }
    let mut mono = Vec::with_capacity(frames);
    decode_into(format, &data[..frames * frame_bytes], 0, &mut mono)?;
    Ok(MonoAudio { samples: mono, sample_rate_hz: format.sample_rate_hz })
}

/// The errors for a file that is empty or does not start with a RIFF/WAVE header, named
/// after what it is when its first bytes say so.
fn check_header(bytes: &[u8]) -> Result<()> {
    if bytes.is_empty() {
        return Err(Error::Wav("the file is empty".into()));
    }
    if bytes.len() < 12 || &bytes[..4] != b"RIFF" || &bytes[8..12] != b"WAVE" {
        return Err(Error::Wav(match sniff(bytes) {
            Some(kind) => format!("this is {kind}, not a WAV file (no RIFF/WAVE header)"),
            None => "no RIFF/WAVE header (not a WAV file)".into(),
        }));
    }
    Ok(())
}

/// Decode whole frames of `data` and append them, mixed to mono, to `out`; `first` is the
/// index of the first frame in the file (for the message about a non-finite sample).
fn decode_into(format: Format, data: &[u8], first: usize, out: &mut Vec<f32>) -> Result<()> {
    let (channels, width) = (format.channels, format.width);
    let start = out.len();
    match (format.encoding, width) {
        (Encoding::Float, 4) => mix(data, channels, 4, out, |b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        (Encoding::Float, 8) => mix(data, channels, 8, out, |b| {
            f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]) as f32
        }),
        (Encoding::Pcm, 1) => mix(data, channels, 1, out, |b| (b[0] as f32 - 128.0) / 128.0),
        (Encoding::Pcm, 2) => {
            mix(data, channels, 2, out, |b| i16::from_le_bytes([b[0], b[1]]) as f32 / 32_768.0)
        }
        (Encoding::Pcm, 3) => mix(data, channels, 3, out, |b| {
            (i32::from_le_bytes([0, b[0], b[1], b[2]]) >> 8) as f32 / 8_388_608.0
        }),
        (Encoding::Pcm, 4) => mix(data, channels, 4, out, |b| {
            i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32 / 2_147_483_648.0
        }),
        (Encoding::ALaw, 1) => mix(data, channels, 1, out, |b| ALAW[b[0] as usize] as f32 / 32_768.0),
        (Encoding::MuLaw, 1) => mix(data, channels, 1, out, |b| MULAW[b[0] as usize] as f32 / 32_768.0),
        (encoding, _) => {
            return Err(Error::Wav(format!(
                "unsupported sample format: {encoding:?} in {width}-byte samples"
            )))
        }
    };
    // Integer codes always decode to finite values; only float data needs the scan (a pass
    // over every sample, which for a 10-minute file is a measurable part of the read).
    if format.encoding == Encoding::Float {
        if let Some(i) = out[start..].iter().position(|v| !v.is_finite()) {
            return Err(Error::Wav(format!("sample {} is not a finite number", first + i)));
        }
    }
    Ok(())
}

/// Walk the chunks after `RIFF....WAVE` to the `fmt ` chunk and the data chunk after it.
/// The RIFF size is ignored (writers get it wrong and nothing depends on it); chunks are
/// word-aligned; a data size of `0xFFFFFFFF` means "to the end of the file".
fn chunks(bytes: &[u8]) -> Result<(Format, &[u8])> {
    let (format, at, len) = walk(bytes.len(), &mut |at, n| {
        Ok(at.checked_add(n).and_then(|end| bytes.get(at..end)).map(<[u8]>::to_vec))
    })?;
    Ok((format, &bytes[at..at + len]))
}

/// The walk of [`chunks`] over a file of `len` bytes read through `get(at, n)` (the `n`
/// bytes at `at`, `None` when the file ends first): the format, and where the data chunk's
/// bytes start and how many there are.
fn walk(
    len: usize,
    get: &mut dyn FnMut(usize, usize) -> Result<Option<Vec<u8>>>,
) -> Result<(Format, usize, usize)> {
    let mut format: Option<Format> = None;
    let mut at = 12usize;
    loop {
        let Some(header) = get(at, 8)? else {
            return Err(Error::Wav(if format.is_none() {
                "the file ends before its format (fmt) chunk: truncated".into()
            } else {
                "the file ends before its data chunk: truncated".into()
            }));
        };
        let id = [header[0], header[1], header[2], header[3]];
        let size = u32::from_le_bytes([header[4], header[5], header[6], header[7]]);
        let body_at = at + 8;
        let rest = len - body_at;
        match &id {
            b"fmt " => {
                let body = get(body_at, size as usize)?.ok_or_else(|| {
                    Error::Wav("the file is truncated inside its format (fmt) chunk".into())
                })?;
                format = Some(parse_format(&body)?);
            }
            b"data" => {
                let Some(format) = format else {
                    return Err(Error::Wav("the data chunk comes before any format (fmt) chunk".into()));
                };
                if size == UNKNOWN_SIZE {
                    return Ok((format, body_at, rest));
                }
                let frame_bytes = format.channels * format.width;
                if size as usize > rest {
                    return Err(Error::Wav(format!(
                        "the file is truncated: the header declares {} samples but only {} are present",
                        size as usize / format.width,
                        rest / frame_bytes * format.channels
                    )));
                }
                return Ok((format, body_at, size as usize));
            }
            _ => {}
        }
        // Skip the chunk and its pad byte; a chunk running past the end ends the walk above.
        at = body_at.saturating_add(size as usize).saturating_add(size as usize & 1);
    }
}

/// A WAV file read from disk a block at a time (for inputs too long to hold): the same
/// formats, checks and samples as [`read_wav_file`], with memory for one block.
pub struct WavReader {
    file: std::fs::File,
    format: Format,
    data_at: u64,
    frames: usize,
    next: usize,
    bytes: Vec<u8>,
}

impl WavReader {
    pub fn open(path: &std::path::Path) -> Result<WavReader> {
        use std::io::{Read, Seek, SeekFrom};
        let io = |e: std::io::Error| Error::Io(format!("cannot read {}: {e}", path.display()));
        let mut file = std::fs::File::open(path).map_err(io)?;
        let len = file.metadata().map_err(io)?.len() as usize;
        let mut head = vec![0u8; len.min(64)];
        file.read_exact(&mut head).map_err(io)?;
        check_header(&head)?;
        let (format, data_at, data_len) = walk(len, &mut |at, n| {
            if at.checked_add(n).is_none_or(|end| end > len) {
                return Ok(None);
            }
            let mut buf = vec![0u8; n];
            file.seek(SeekFrom::Start(at as u64)).map_err(io)?;
            file.read_exact(&mut buf).map_err(io)?;
            Ok(Some(buf))
        })?;
        let frames = data_len / (format.channels * format.width);
        if frames == 0 {
            return Err(Error::Wav("the file holds no audio samples".into()));
        }
        let mut reader =
            WavReader { file, format, data_at: data_at as u64, frames, next: 0, bytes: Vec::new() };
        reader.rewind()?;
        Ok(reader)
    }

    pub fn sample_rate_hz(&self) -> u32 {
        self.format.sample_rate_hz
    }

    /// Samples (frames of all channels) in the file.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Back to the first sample.
    pub fn rewind(&mut self) -> Result<()> {
        use std::io::{Seek, SeekFrom};
        self.file
            .seek(SeekFrom::Start(self.data_at))
            .map_err(|e| Error::Io(format!("cannot read the WAV file: {e}")))?;
        self.next = 0;
        Ok(())
    }

    /// The next at most `max` mono samples into `out` (cleared first); empty at the end.
    pub fn read(&mut self, out: &mut Vec<f32>, max: usize) -> Result<()> {
        use std::io::Read;
        out.clear();
        let n = max.min(self.frames - self.next);
        let frame_bytes = self.format.channels * self.format.width;
        self.bytes.resize(n * frame_bytes, 0);
        self.file
            .read_exact(&mut self.bytes)
            .map_err(|e| Error::Io(format!("cannot read the WAV file: {e}")))?;
        decode_into(self.format, &self.bytes, self.next, out)?;
        self.next += n;
        Ok(())
    }
}

/// A WAV file decoded as its bytes arrive, for callers that read the file in slices (the
/// browser reads a dropped file through `Blob.slice`): made from the file's first bytes, it
/// turns the data chunk's bytes, cut anywhere (a slice may end inside a frame), into the same
/// mono samples [`decode_wav`] gives for the whole file, holding at most one partial frame.
#[derive(Debug, Clone)]
pub struct WavStream {
    format: Format,
    data_at: usize,
    frames: usize,
    /// Frames decoded since the start (or the last rewind).
    next: usize,
    /// The bytes of a frame the last slice ended inside.
    carry: Vec<u8>,
}

impl WavStream {
    /// Reads the header from `head`, the file's first bytes (they must reach the data chunk's
    /// first sample), of a file of `file_bytes` bytes. The checks and messages are
    /// [`decode_wav`]'s; a header running past `head` inside the file is an error of its own.
    pub fn new(head: &[u8], file_bytes: usize) -> Result<WavStream> {
        if file_bytes < head.len() {
            return Err(Error::InvalidInput(format!(
                "{} header bytes were given for a file of {file_bytes} bytes",
                head.len()
            )));
        }
        check_header(head)?;
        let (format, data_at, data_len) = walk(file_bytes, &mut |at, n| match at.checked_add(n) {
            Some(end) if end <= head.len() => Ok(Some(head[at..end].to_vec())),
            Some(end) if end <= file_bytes => {
                Err(Error::Wav(format!("the WAV header runs past the first {} bytes read", head.len())))
            }
            _ => Ok(None),
        })?;
        let frames = data_len / (format.channels * format.width);
        if frames == 0 {
            return Err(Error::Wav("the file holds no audio samples".into()));
        }
        Ok(WavStream { format, data_at, frames, next: 0, carry: Vec::new() })
    }

    pub fn sample_rate_hz(&self) -> u32 {
        self.format.sample_rate_hz
    }

    pub fn channels(&self) -> usize {
        self.format.channels
    }

    /// Samples (frames of all channels) in the file.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Bytes of one frame (every channel's sample).
    pub fn frame_bytes(&self) -> usize {
        self.format.channels * self.format.width
    }

    /// Offset of the data chunk's first byte in the file.
    pub fn data_offset(&self) -> usize {
        self.data_at
    }

    /// Bytes of the data chunk's whole frames (what [`WavStream::push`] reads).
    pub fn data_bytes(&self) -> usize {
        self.frames * self.frame_bytes()
    }

    /// Frames decoded so far.
    pub fn frames_done(&self) -> usize {
        self.next
    }

    /// Back to the first sample (another pass over the file).
    pub fn rewind(&mut self) {
        self.next = 0;
        self.carry.clear();
    }

    /// Decodes the next `bytes` of the data chunk, continuing where the last call stopped,
    /// and appends the frames they complete, mixed to mono, to `out`. Bytes past the last
    /// whole frame are ignored.
    pub fn push(&mut self, bytes: &[u8], out: &mut Vec<f32>) -> Result<()> {
        let frame_bytes = self.frame_bytes();
        let left = self.data_bytes() - (self.next * frame_bytes + self.carry.len());
        let mut rest = &bytes[..bytes.len().min(left)];
        if !self.carry.is_empty() {
            let need = (frame_bytes - self.carry.len()).min(rest.len());
            self.carry.extend_from_slice(&rest[..need]);
            rest = &rest[need..];
            if self.carry.len() < frame_bytes {
                return Ok(());
            }
            decode_into(self.format, &self.carry, self.next, out)?;
            self.next += 1;
            self.carry.clear();
        }
        let whole = rest.len() / frame_bytes * frame_bytes;
        decode_into(self.format, &rest[..whole], self.next, out)?;
        self.next += whole / frame_bytes;
        self.carry.extend_from_slice(&rest[whole..]);
        Ok(())
    }
}

/// Read a `fmt ` chunk body (at least the 16 bytes of PCMWAVEFORMAT).
fn parse_format(body: &[u8]) -> Result<Format> {
    if body.len() < 16 {
        return Err(Error::Wav(format!(
            "the format (fmt) chunk is {} bytes, at least 16 are needed",
            body.len()
        )));
    }
    let u16_at = |i: usize| u16::from_le_bytes([body[i], body[i + 1]]);
    let mut tag = u16_at(0);
    let channels = u16_at(2) as usize;
    let sample_rate_hz = u32::from_le_bytes([body[4], body[5], body[6], body[7]]);
    let block_align = u16_at(12) as usize;
    let bits = u16_at(14) as usize;
    if channels == 0 {
        return Err(Error::Wav("the header declares zero channels".into()));
    }
    if sample_rate_hz == 0 {
        return Err(Error::Wav("the header declares a sample rate of 0 Hz".into()));
    }
    if tag == WAVE_FORMAT_EXTENSIBLE {
        // WAVEFORMATEXTENSIBLE: cbSize, valid bits, channel mask, then the sub-format GUID.
        if body.len() < 40 || u16_at(16) < 22 {
            return Err(Error::Wav("the WAVE_FORMAT_EXTENSIBLE header is too short".into()));
        }
        if body[26..40] != SUBTYPE_GUID_TAIL {
            return Err(Error::Wav("unsupported WAVE_FORMAT_EXTENSIBLE sub-format".into()));
        }
        tag = u16_at(24);
    }
    let encoding = match tag {
        WAVE_FORMAT_PCM => Encoding::Pcm,
        WAVE_FORMAT_IEEE_FLOAT => Encoding::Float,
        WAVE_FORMAT_ALAW => Encoding::ALaw,
        WAVE_FORMAT_MULAW => Encoding::MuLaw,
        other => {
            return Err(Error::Wav(format!(
                "unsupported WAV encoding {} (format tag {other:#06x}); lipsurf reads PCM, float, A-law and µ-law",
                encoding_name(other)
            )))
        }
    };
    // The container is what the samples occupy; bits may be fewer (24 valid bits in 4 bytes).
    let width = if block_align == 0 || !block_align.is_multiple_of(channels) {
        // A broken block align: fall back on the bits, rounded up to whole bytes.
        bits.div_ceil(8)
    } else {
        block_align / channels
    };
    if width == 0 || bits > 8 * width {
        return Err(Error::Wav(format!(
            "the header declares {bits}-bit samples in {block_align}-byte frames of {channels} channel(s)"
        )));
    }
    Ok(Format { encoding, channels, sample_rate_hz, width })
}

/// A name for the format tags people meet in practice.
fn encoding_name(tag: u16) -> &'static str {
    match tag {
        0x0002 => "Microsoft ADPCM",
        0x0011 => "IMA ADPCM",
        0x0031 => "GSM 6.10",
        0x0050 => "MPEG",
        0x0055 => "MP3",
        0x00FF | 0x1610 => "AAC",
        0x6750 | 0x674F => "Vorbis",
        0xF1AC => "FLAC",
        _ => "of an unknown kind",
    }
}

/// What a file that is not a WAV file looks like, from its first bytes.
fn sniff(bytes: &[u8]) -> Option<&'static str> {
    let starts = |magic: &[u8]| bytes.starts_with(magic);
    Some(if starts(b"\x89PNG") {
        "a PNG image"
    } else if starts(b"\xFF\xD8\xFF") {
        "a JPEG image"
    } else if starts(b"GIF8") {
        "a GIF image"
    } else if starts(b"%PDF") {
        "a PDF document"
    } else if starts(b"PK\x03\x04") {
        "a ZIP archive"
    } else if starts(b"fLaC") {
        "a FLAC file"
    } else if starts(b"OggS") {
        "an Ogg file"
    } else if starts(b"ID3") || (bytes.len() > 1 && bytes[0] == 0xFF && bytes[1] & 0xE0 == 0xE0) {
        "an MP3 file"
    } else if bytes.len() > 8 && &bytes[4..8] == b"ftyp" {
        "an MP4/M4A file"
    } else if starts(b"FORM") {
        "an AIFF file"
    } else if starts(b"RIFF") {
        "a RIFF file of another kind"
    } else if starts(b"{") || starts(b"[") {
        "a JSON document"
    } else {
        return None;
    })
}

/// G.711 A-law to 16-bit linear (ITU-T G.711: even bits inverted, sign bit set for
/// positive values, 3-bit segment, 4-bit step, each step centred in its interval).
const ALAW: [i16; 256] = {
    let mut t = [0i16; 256];
    let mut i = 0;
    while i < 256 {
        let a = (i as u8) ^ 0x55;
        let segment = ((a >> 4) & 7) as i32;
        let step = (a & 0x0F) as i32;
        let magnitude = if segment == 0 { (step << 4) + 8 } else { ((step << 4) + 0x108) << (segment - 1) };
        t[i] = if a & 0x80 != 0 { magnitude as i16 } else { -magnitude as i16 };
        i += 1;
    }
    t
};

/// G.711 µ-law to 16-bit linear (all bits inverted, sign bit set for negative values,
/// biased exponent–mantissa with the bias 0x84 removed).
const MULAW: [i16; 256] = {
    let mut t = [0i16; 256];
    let mut i = 0;
    while i < 256 {
        let u = !(i as u8);
        let exponent = ((u >> 4) & 7) as i32;
        let mantissa = (u & 0x0F) as i32;
        let magnitude = (((mantissa << 3) + 0x84) << exponent) - 0x84;
        t[i] = if u & 0x80 != 0 { -magnitude as i16 } else { magnitude as i16 };
        i += 1;
    }
    t
};

/// Decode interleaved little-endian samples of `width` bytes, average the channels and
/// append the result to `out`. Generic over the decoder so each format compiles to its own
/// tight loop.
fn mix(data: &[u8], channels: usize, width: usize, out: &mut Vec<f32>, decode: impl Fn(&[u8]) -> f32) {
    if channels == 1 {
        out.extend(data.chunks_exact(width).map(decode));
        return;
    }
    let gain = 1.0 / channels as f32;
    out.extend(
        data.chunks_exact(channels * width)
            .map(|frame| frame.chunks_exact(width).map(&decode).sum::<f32>() * gain),
    );
}

/// Read and decode a WAV file from disk.
pub fn read_wav_file(path: &std::path::Path) -> Result<MonoAudio> {
    let bytes = std::fs::read(path).map_err(|e| Error::Io(format!("cannot read {}: {e}", path.display())))?;
    decode_wav(&bytes)
}

/// Write mono 16-bit PCM (used by tests and fixture tools).
pub fn encode_wav_i16(samples: &[f32], sample_rate_hz: u32) -> Vec<u8> {
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: sample_rate_hz,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut out = Cursor::new(Vec::new());
    {
        let mut w = hound::WavWriter::new(&mut out, spec).expect("in-memory writer");
        for &s in samples {
            let v = (s.clamp(-1.0, 1.0) * 32767.0).round() as i16;
            w.write_sample(v).expect("in-memory write");
        }
        w.finalize().expect("in-memory finalize");
    }
    out.into_inner()
}

/// A WAV file with a hand-made header around `data`, for tests and fixture tools (broken
/// files included): `tag` is the format tag, `width` the bytes per sample (block align and
/// byte rate follow from it), `bits` the declared bits, `fmt_extra` what follows the 16
/// bytes of the format; the data chunk claims `data_size` bytes (the data's length if `None`).
#[allow(clippy::too_many_arguments)]
pub fn wav_with_header(
    tag: u16,
    channels: u16,
    rate_hz: u32,
    width: u16,
    bits: u16,
    fmt_extra: &[u8],
    data: &[u8],
    data_size: Option<u32>,
) -> Vec<u8> {
    let block = width.wrapping_mul(channels);
    let mut out = b"RIFF\0\0\0\0WAVEfmt ".to_vec();
    out.extend((16 + fmt_extra.len() as u32).to_le_bytes());
    out.extend(tag.to_le_bytes());
    out.extend(channels.to_le_bytes());
    out.extend(rate_hz.to_le_bytes());
    out.extend(rate_hz.wrapping_mul(block as u32).to_le_bytes());
    out.extend(block.to_le_bytes());
    out.extend(bits.to_le_bytes());
    out.extend(fmt_extra);
    out.extend(b"data");
    out.extend(data_size.unwrap_or(data.len() as u32).to_le_bytes());
    out.extend(data);
    let riff = (out.len() - 8) as u32;
    out[4..8].copy_from_slice(&riff.to_le_bytes());
    out
}

/// What follows the format in a `WAVE_FORMAT_EXTENSIBLE` header (for [`wav_with_header`]):
/// cbSize 22, the valid bits, a channel mask and the sub-format GUID of `sub_tag`.
pub fn extensible_fmt_extra(valid_bits: u16, sub_tag: u16) -> Vec<u8> {
    let mut e = 22u16.to_le_bytes().to_vec();
    e.extend(valid_bits.to_le_bytes());
    e.extend(4u32.to_le_bytes());
    e.extend(sub_tag.to_le_bytes());
    e.extend(SUBTYPE_GUID_TAIL);
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(spec: hound::WavSpec, frames: &[[f64; 2]]) -> Vec<u8> {
        let mut out = Cursor::new(Vec::new());
        let mut w = hound::WavWriter::new(&mut out, spec).unwrap();
        for f in frames {
            for &v in &f[..spec.channels as usize] {
                match (spec.sample_format, spec.bits_per_sample) {
                    (hound::SampleFormat::Float, _) => w.write_sample(v as f32).unwrap(),
                    (_, 8) => w.write_sample((v * 127.0).round() as i8).unwrap(),
                    (_, 16) => w.write_sample((v * 32767.0).round() as i16).unwrap(),
                    (_, bits) => {
                        w.write_sample((v * ((1i64 << (bits - 1)) - 1) as f64).round() as i32).unwrap()
                    }
                }
            }
        }
        w.finalize().unwrap();
        out.into_inner()
    }

    #[test]
    fn every_sample_format_decodes_to_the_same_signal() {
        let frames: Vec<[f64; 2]> =
            (0..100).map(|i| [(i as f64 * 0.1).sin() * 0.8, -(i as f64 * 0.1).sin() * 0.4]).collect();
        let formats = [
            (hound::SampleFormat::Int, 8, 1.0 / 64.0),
            (hound::SampleFormat::Int, 16, 1e-4),
            (hound::SampleFormat::Int, 24, 1e-6),
            (hound::SampleFormat::Int, 32, 1e-6),
            (hound::SampleFormat::Float, 32, 1e-7),
        ];
        for (fmt, bits, tol) in formats {
            for channels in [1u16, 2] {
                let spec = hound::WavSpec {
                    channels,
                    sample_rate: 22_050,
                    bits_per_sample: bits,
                    sample_format: fmt,
                };
                let audio = decode_wav(&write(spec, &frames)).unwrap();
                assert_eq!(audio.sample_rate_hz, 22_050);
                assert_eq!(audio.samples.len(), 100);
                for (got, f) in audio.samples.iter().zip(&frames) {
                    let want = if channels == 1 { f[0] } else { 0.5 * (f[0] + f[1]) };
                    assert!(
                        (*got as f64 - want).abs() < tol,
                        "{bits}-bit {fmt:?} x{channels}: {got} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn bad_files_are_clear_errors() {
        assert!(decode_wav(&[]).unwrap_err().to_string().contains("empty"));
        assert!(decode_wav(b"\x89PNG\r\n\x1a\n0000000000000000").is_err());
        let good = encode_wav_i16(&[0.1; 1000], 16_000);
        let truncated = &good[..good.len() - 500];
        assert!(decode_wav(truncated).unwrap_err().to_string().contains("truncated"));
        assert!(decode_wav(&good[..44]).is_err());
        assert!(decode_wav(&good[..20]).is_err());
    }

    #[test]
    fn round_trip_i16() {
        let x: Vec<f32> = (0..500).map(|i| (i as f32 * 0.05).sin() * 0.9).collect();
        let back = decode_wav(&encode_wav_i16(&x, 8_000)).unwrap();
        for (a, b) in x.iter().zip(&back.samples) {
            assert!((a - b).abs() < 1e-4);
        }
    }

    fn raw_wav(
        tag: u16,
        channels: u16,
        rate: u32,
        width: u16,
        bits: u16,
        extra: &[u8],
        data: &[u8],
    ) -> Vec<u8> {
        wav_with_header(tag, channels, rate, width, bits, extra, data, None)
    }

    fn extensible(valid_bits: u16, sub_tag: u16) -> Vec<u8> {
        extensible_fmt_extra(valid_bits, sub_tag)
    }

    #[test]
    fn g711_tables_match_the_standard() {
        // Reference points of ITU-T G.711 (and of every codec that implements it).
        assert_eq!((ALAW[0xD5], ALAW[0x55], ALAW[0xAA], ALAW[0x2A]), (8, -8, 32_256, -32_256));
        assert_eq!((MULAW[0xFF], MULAW[0x7F], MULAW[0x80], MULAW[0x00]), (0, 0, 32_124, -32_124));
        assert_eq!((MULAW[0xFE], MULAW[0x7E]), (8, -8));
        // Each law is odd: flipping the sign bit negates the value.
        for i in 0..128 {
            assert_eq!(ALAW[i], -ALAW[i | 0x80], "A-law {i:#x}");
            assert_eq!(MULAW[i], -MULAW[i | 0x80], "µ-law {i:#x}");
        }
        // And monotonic in magnitude along its code order.
        let mut a: Vec<i16> = ALAW.to_vec();
        a.sort_unstable();
        a.dedup();
        assert_eq!(a.len(), 256, "A-law has 256 distinct levels");
        let mut u: Vec<i16> = MULAW.to_vec();
        u.sort_unstable();
        u.dedup();
        assert_eq!(u.len(), 255, "µ-law has 255 distinct levels (two zeros)");
    }

    #[test]
    fn alaw_and_mulaw_files_decode_plain_and_extensible() {
        let codes: Vec<u8> = (0..=255).collect();
        for (tag, table) in [(WAVE_FORMAT_ALAW, &ALAW), (WAVE_FORMAT_MULAW, &MULAW)] {
            let plain = decode_wav(&raw_wav(tag, 1, 8_000, 1, 8, &0u16.to_le_bytes(), &codes)).unwrap();
            let ext =
                decode_wav(&raw_wav(WAVE_FORMAT_EXTENSIBLE, 1, 8_000, 1, 8, &extensible(8, tag), &codes))
                    .unwrap();
            assert_eq!(plain.sample_rate_hz, 8_000);
            assert_eq!(plain, ext);
            for (i, s) in plain.samples.iter().enumerate() {
                assert_eq!(*s, table[i] as f32 / 32_768.0);
            }
        }
    }

    #[test]
    fn samples_are_read_by_their_container() {
        // 24 valid bits in 4-byte containers, as WAVE_FORMAT_EXTENSIBLE writers store them.
        let values = [0x0012_3400i32, -0x0800_0000, 0x7FFF_FF00];
        let data: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let audio = decode_wav(&raw_wav(WAVE_FORMAT_EXTENSIBLE, 1, 48_000, 4, 32, &extensible(24, 1), &data))
            .unwrap();
        let want: Vec<f32> = values.iter().map(|&v| v as f32 / 2_147_483_648.0).collect();
        assert_eq!(audio.samples, want);
        // 64-bit float.
        let data: Vec<u8> = [0.25f64, -0.5].iter().flat_map(|v| v.to_le_bytes()).collect();
        let audio = decode_wav(&raw_wav(WAVE_FORMAT_IEEE_FLOAT, 1, 16_000, 8, 64, &[], &data)).unwrap();
        assert_eq!(audio.samples, vec![0.25, -0.5]);
    }

    #[test]
    fn header_sizes_are_not_trusted() {
        let pcm: Vec<u8> = (0..200i16).flat_map(|v| (v * 100).to_le_bytes()).collect();
        let good = raw_wav(WAVE_FORMAT_PCM, 1, 16_000, 2, 16, &[], &pcm);
        let want = decode_wav(&good).unwrap();
        // A wrong RIFF size does not matter.
        let mut riff = good.clone();
        riff[4..8].copy_from_slice(&7u32.to_le_bytes());
        assert_eq!(decode_wav(&riff).unwrap(), want);
        // An unknown data size (streamed) means "to the end".
        let mut streamed = good.clone();
        streamed[40..44].copy_from_slice(&u32::MAX.to_le_bytes());
        assert_eq!(decode_wav(&streamed).unwrap(), want);
        // Ten hours claimed, 200 samples present: a truncation error, nothing allocated for it.
        let mut long = good.clone();
        long[40..44].copy_from_slice(&(10 * 3600 * 16_000 * 2u32).to_le_bytes());
        let e = decode_wav(&long).unwrap_err().to_string();
        assert!(e.contains("truncated") && e.contains("576000000 samples") && e.contains("200"), "{e}");
        // A chunk of odd length before the data is padded to a word.
        let mut padded = good[..36].to_vec();
        padded.extend(b"LIST\x03\0\0\0abc\0");
        padded.extend(&good[36..]);
        assert_eq!(decode_wav(&padded).unwrap(), want);
        // A chunk size that runs past the end.
        let mut runaway = good[..36].to_vec();
        runaway.extend(b"junk\xF0\xFF\xFF\xFF");
        assert!(decode_wav(&runaway).unwrap_err().to_string().contains("truncated"));
    }

    #[test]
    fn unreadable_formats_name_what_they_are() {
        let e = |b: &[u8]| decode_wav(b).unwrap_err().to_string();
        assert!(e(b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR").contains("a PNG image"));
        assert!(e(b"ID3\x04\0\0\0\0\0\0").contains("an MP3 file"));
        assert!(e(&raw_wav(0x55, 1, 44_100, 1, 0, &[], &[0; 10])).contains("MP3 (format tag 0x0055)"));
        assert!(e(&raw_wav(WAVE_FORMAT_PCM, 0, 44_100, 2, 16, &[], &[0; 10])).contains("zero channels"));
        assert!(e(&raw_wav(WAVE_FORMAT_PCM, 1, 0, 2, 16, &[], &[0; 10])).contains("0 Hz"));
        assert!(e(&raw_wav(WAVE_FORMAT_PCM, 1, 8_000, 2, 24, &[], &[0; 10])).contains("24-bit"));
        assert!(e(&raw_wav(WAVE_FORMAT_PCM, 1, 8_000, 2, 16, &[], &[])).contains("no audio samples"));
        let mut ext = extensible(16, 1);
        ext[10] = 0x42;
        assert!(e(&raw_wav(WAVE_FORMAT_EXTENSIBLE, 1, 8_000, 2, 16, &ext, &[0; 4])).contains("sub-format"));
    }

    /// The formats the stream is checked on: (tag, bytes per sample, declared bits, fmt extra).
    fn stream_formats() -> Vec<(u16, u16, u16, Vec<u8>)> {
        vec![
            (WAVE_FORMAT_PCM, 1, 8, vec![]),
            (WAVE_FORMAT_PCM, 2, 16, vec![]),
            (WAVE_FORMAT_PCM, 3, 24, vec![]),
            (WAVE_FORMAT_PCM, 4, 32, vec![]),
            (WAVE_FORMAT_EXTENSIBLE, 4, 32, extensible(24, WAVE_FORMAT_PCM)),
            (WAVE_FORMAT_IEEE_FLOAT, 4, 32, vec![]),
            (WAVE_FORMAT_IEEE_FLOAT, 8, 64, vec![]),
            (WAVE_FORMAT_ALAW, 1, 8, 0u16.to_le_bytes().to_vec()),
            (WAVE_FORMAT_MULAW, 1, 8, 0u16.to_le_bytes().to_vec()),
        ]
    }

    /// Every sample of `file` through a [`WavStream`], the data chunk cut into slices of the
    /// sizes in `cuts` (cycled), twice (the second pass after a rewind must repeat the first).
    fn streamed(file: &[u8], head_bytes: usize, cuts: &[usize]) -> Result<Vec<f32>> {
        let mut stream = WavStream::new(&file[..head_bytes.min(file.len())], file.len())?;
        let mut passes = Vec::new();
        for _ in 0..2 {
            stream.rewind();
            let mut out = Vec::new();
            let (mut at, end) = (stream.data_offset(), file.len());
            for &cut in cuts.iter().cycle() {
                if at >= end {
                    break;
                }
                let next = (at + cut.max(1)).min(end);
                stream.push(&file[at..next], &mut out)?;
                at = next;
            }
            assert_eq!(stream.frames_done(), stream.frames());
            assert_eq!(out.len(), stream.frames());
            passes.push(out);
        }
        assert_eq!(passes[0], passes[1], "a rewound stream decodes the same samples");
        Ok(passes.swap_remove(0))
    }

    /// Same samples, bit for bit, or the same error.
    fn assert_stream_is_whole(file: &[u8], head_bytes: usize, cuts: &[usize], what: &str) {
        let whole = decode_wav(file);
        let stream = streamed(file, head_bytes, cuts);
        match (whole, stream) {
            (Ok(w), Ok(s)) => {
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&w.samples), bits(&s), "{what}");
            }
            (Err(w), Err(s)) => assert_eq!(w.to_string(), s.to_string(), "{what}"),
            (w, s) => panic!("{what}: whole {w:?}, streamed {s:?}"),
        }
    }

    #[test]
    fn the_stream_decodes_what_decode_wav_decodes() {
        let mut seed = 0x2545_F491u32;
        let mut byte = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            (seed >> 24) as u8
        };
        for (tag, width, bits, extra) in stream_formats() {
            for channels in 1..=8u16 {
                let frame = (width * channels) as usize;
                let data: Vec<u8> = if tag == WAVE_FORMAT_IEEE_FLOAT {
                    // Finite values (random bytes would mostly be refused as NaN).
                    (0..37 * channels as usize)
                        .flat_map(|i| {
                            let v = ((i as f64) * 0.37).sin() * 0.9;
                            if width == 4 {
                                (v as f32).to_le_bytes().to_vec()
                            } else {
                                v.to_le_bytes().to_vec()
                            }
                        })
                        .collect()
                } else {
                    (0..37 * frame).map(|_| byte()).collect()
                };
                // A trailing partial frame too: it is never decoded.
                let mut data = data;
                data.extend(std::iter::repeat_n(0x11, frame / 2));
                let file = raw_wav(tag, channels, 8_000, width, bits, &extra, &data);
                let what = format!("tag {tag:#x} {bits}-bit x{channels}");
                // Slices of one byte, of a frame and a half (every cut mid-frame), of a
                // frame, and the whole chunk at once.
                for cuts in [vec![1], vec![frame + frame / 2 + 1], vec![frame], vec![usize::MAX / 2]] {
                    assert_stream_is_whole(&file, 1 << 16, &cuts, &what);
                }
            }
        }
    }

    #[test]
    fn the_stream_refuses_what_decode_wav_refuses() {
        // A NaN in the third frame: the same message, whichever slice holds it.
        let data: Vec<u8> = [0.5f32, -0.25, f32::NAN, 0.125].iter().flat_map(|v| v.to_le_bytes()).collect();
        let file = raw_wav(WAVE_FORMAT_IEEE_FLOAT, 1, 8_000, 4, 32, &[], &data);
        for cut in [1, 3, 4, 16] {
            assert_stream_is_whole(&file, 64, &[cut], "NaN");
        }
        let good = encode_wav_i16(&[0.1; 100], 16_000);
        // Headers decode_wav refuses: the same messages.
        let mut long = good.clone();
        long[40..44].copy_from_slice(&(10 * 3600 * 16_000 * 2u32).to_le_bytes());
        for bad in [&good[..20], &good[..44], &long[..], &b"\x89PNG\r\n\x1a\n00000000"[..]] {
            let (w, s) = (decode_wav(bad).unwrap_err(), WavStream::new(bad, bad.len()).unwrap_err());
            assert_eq!(w.to_string(), s.to_string());
        }
        // A header that does not fit in the bytes given is named as such, not as truncation.
        let e = WavStream::new(&good[..30], good.len()).unwrap_err().to_string();
        assert!(e.contains("past the first 30 bytes"), "{e}");
        assert!(WavStream::new(&good, 10).is_err());
    }

    proptest::proptest! {
        #[test]
        fn any_slicing_gives_decode_wav_samples(
            format in 0usize..9,
            channels in 1u16..=8,
            frames in 1usize..200,
            noise in proptest::collection::vec(proptest::num::u8::ANY, 8 * 8 * 200),
            cuts in proptest::collection::vec(1usize..97, 1..12),
            head_bytes in 44usize..200,
        ) {
            let (tag, width, bits, extra) = stream_formats().swap_remove(format);
            let n = frames * (width * channels) as usize;
            let mut data = noise[..n].to_vec();
            if tag == WAVE_FORMAT_IEEE_FLOAT {
                // Clear each sample's top exponent bit: finite values (a NaN or infinity
                // would end both decodings at the first one, tested above).
                for sample in data.chunks_exact_mut(width as usize) {
                    sample[width as usize - 1] &= 0xBF;
                }
            }
            let file = raw_wav(tag, channels, 44_100, width, bits, &extra, &data);
            // Headers here are 44 to 80 bytes: a shorter head is an error of its own.
            let header = file.len() - data.len();
            proptest::prop_assume!(head_bytes >= header);
            assert_stream_is_whole(&file, head_bytes, &cuts, "proptest");
        }
    }
}
