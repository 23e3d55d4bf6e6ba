//! The bad-input matrix of issue 8, through the `lipsurf` binary: every input either gives
//! exit 1 with one clear line naming the problem, or a sensible animation (finite frames in
//! range; silence keeps the mouth shut) — never a panic, a hang or an empty document.
//!
//! Inputs are made here, deterministically, from the real speech fixture and from
//! synthetic signals. `cargo test -p lipsurf-cli --test bad_input -- --nocapture` prints the
//! matrix as a table (input → outcome).

use lipsurf_core::wav;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Counts the bytes each thread has live, and their peak, so a core-level check can show
/// that decoding a header's claim allocates nothing for it (per thread: the tests run side
/// by side).
struct Counting;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn count(delta: isize) {
    let now = LIVE.with(|l| {
        l.set(l.get() + delta);
        l.get()
    });
    PEAK.with(|p| p.set(p.get().max(now)));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            count(layout.size() as isize);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        unsafe { System.dealloc(p, layout) };
        count(-(layout.size() as isize));
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Longest any one run may take before it counts as a hang.
const HANG_LIMIT: Duration = Duration::from_secs(60);

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures").join(name)
}

fn scratch_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lipsurf-bad-input-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// What one run of the binary gave.
#[derive(Debug)]
enum Outcome {
    /// Exit 1 with this one line on stderr.
    Refused(String),
    /// Exit 0: the document's pulses and frames.
    Animated { pulses: usize, frames: Vec<[f64; 4]>, seconds: f64 },
}

/// Runs `lipsurf ARGS`, failing the test on a panic, a hang, a signal, a usage error, more
/// than one line of error, or an unreadable document.
fn run(label: &str, args: &[&str]) -> Outcome {
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_lipsurf"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run lipsurf");
    // Drain the pipes on threads so a large document cannot block the child.
    let mut out_pipe = child.stdout.take().unwrap();
    let mut err_pipe = child.stderr.take().unwrap();
    let out_thread = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut out_pipe, &mut v).map(|_| v)
    });
    let err_thread = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut err_pipe, &mut v).map(|_| v)
    });
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > HANG_LIMIT {
            child.kill().ok();
            panic!("{label}: still running after {HANG_LIMIT:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let seconds = start.elapsed().as_secs_f64();
    let stdout = out_thread.join().unwrap().unwrap();
    let stderr = String::from_utf8_lossy(&err_thread.join().unwrap().unwrap()).into_owned();
    assert!(!stderr.contains("panicked"), "{label}: {stderr}");
    match status.code() {
        Some(0) => {
            let doc: serde_json::Value = serde_json::from_slice(&stdout)
                .unwrap_or_else(|e| panic!("{label}: the document is not JSON: {e}"));
            let frames: Vec<[f64; 4]> = doc["frames"]
                .as_array()
                .unwrap_or_else(|| panic!("{label}: no frames"))
                .iter()
                .map(|f| ["jaw", "flare", "edges", "corners"].map(|k| f[k].as_f64().unwrap_or(f64::NAN)))
                .collect();
            assert!(!frames.is_empty(), "{label}: no frames");
            for (k, f) in frames.iter().enumerate() {
                let in_range = f[0] >= 0.0 && f[0] <= 1.0 && f[1..].iter().all(|v| (-1.0..=1.0).contains(v));
                assert!(in_range, "{label}: frame {k} is {f:?}");
            }
            for p in doc["pulses"].as_array().unwrap() {
                for key in ["t_s", "period_s", "f0_hz", "mean_khz", "variance_khz2", "jaw"] {
                    assert!(p[key].as_f64().is_some_and(f64::is_finite), "{label}: pulse {key} {p}");
                }
            }
            Outcome::Animated { pulses: doc["pulses"].as_array().unwrap().len(), frames, seconds }
        }
        Some(1) => {
            assert!(stdout.is_empty(), "{label}: output beside an error");
            let line = stderr.trim_end();
            assert_eq!(line.lines().count(), 1, "{label}: {stderr}");
            assert!(line.starts_with("lipsurf: "), "{label}: {stderr}");
            Outcome::Refused(line["lipsurf: ".len()..].to_string())
        }
        other => panic!("{label}: exit {other:?}: {stderr}"),
    }
}

/// `lipsurf analyze` on `bytes` written to `name`.
fn analyze(name: &str, bytes: &[u8]) -> Outcome {
    let path = scratch_dir().join(name);
    std::fs::write(&path, bytes).unwrap();
    run(name, &["analyze", &path.display().to_string()])
}

/// `lipsurf analyze SPEECH --model` with the model document `text`.
fn analyze_with_model(name: &str, text: &str) -> Outcome {
    let path = scratch_dir().join(name);
    std::fs::write(&path, text).unwrap();
    let speech = fixture("real/arctic_a0007.wav").display().to_string();
    run(name, &["analyze", &speech, "--model", &path.display().to_string()])
}

// ---- Writing WAV files of every kind ----------------------------------------------------

const PCM: u16 = 1;
const FLOAT: u16 = 3;
const ALAW: u16 = 6;
const MULAW: u16 = 7;
const EXTENSIBLE: u16 = 0xFFFE;

/// A WAV file with a hand-made header: `fmt_extra` follows the 16 bytes of the format,
/// `data_size` (default: the data's length) is what the data chunk claims.
fn wav_file(tag: u16, channels: u16, rate: u32, width: u16, fmt_extra: &[u8], data: &[u8]) -> Vec<u8> {
    wav_claiming(tag, channels, rate, width, 8 * width, fmt_extra, data, data.len() as u32)
}

#[allow(clippy::too_many_arguments)]
fn wav_claiming(
    tag: u16,
    channels: u16,
    rate: u32,
    width: u16,
    bits: u16,
    fmt_extra: &[u8],
    data: &[u8],
    data_size: u32,
) -> Vec<u8> {
    wav::wav_with_header(tag, channels, rate, width, bits, fmt_extra, data, Some(data_size))
}

fn extensible_extra(valid_bits: u16, sub_tag: u16) -> Vec<u8> {
    wav::extensible_fmt_extra(valid_bits, sub_tag)
}

fn i16_bytes(x: &[f32]) -> Vec<u8> {
    x.iter().flat_map(|v| ((v.clamp(-1.0, 1.0) * 32767.0).round() as i16).to_le_bytes()).collect()
}

/// G.711 A-law encoding of one sample (the standard's segment search on 13-bit magnitudes).
fn alaw_encode(v: f32) -> u8 {
    let s = ((v.clamp(-1.0, 1.0) * 32767.0).round() as i32) >> 3;
    let (sign, m) = if s >= 0 { (0x80u8, s) } else { (0, -s - 1) };
    let code = if m < 32 {
        (m >> 1) as u8
    } else {
        let seg = (31 - (m as u32).leading_zeros() - 4).min(7);
        ((seg << 4) as u8) | ((m >> seg) & 0x0F) as u8
    };
    (code | sign) ^ 0x55
}

/// G.711 µ-law encoding of one sample (bias 0x84, exponent from the top bit).
fn mulaw_encode(v: f32) -> u8 {
    let s = ((v.clamp(-1.0, 1.0) * 32767.0).round() as i32).clamp(-32635, 32635);
    let sign = if s < 0 { 0x80u8 } else { 0 };
    let m = s.abs() + 0x84;
    let exp = (31 - (m as u32).leading_zeros()).saturating_sub(7);
    let mant = ((m >> (exp + 3)) & 0x0F) as u8;
    !(sign | (exp << 4) as u8 | mant)
}

/// The real speech fixture as mono samples at 16 kHz.
fn speech() -> Vec<f32> {
    wav::read_wav_file(&fixture("real/arctic_a0007.wav")).unwrap().samples
}

/// A sustained synthetic vowel at `rate_hz`: a 140 Hz pulse train through formant
/// resonators at 700 and 1200 Hz, 0.4 s of silence around 1 s of voice.
fn vowel(rate_hz: u32) -> Vec<f32> {
    let rate = rate_hz as f64;
    let pad = (0.4 * rate) as usize;
    let voiced = rate as usize;
    let mut x = vec![0.0f64; pad + voiced + pad];
    let mut phase = 0.0;
    for v in &mut x[pad..pad + voiced] {
        phase += 140.0 / rate;
        if phase >= 1.0 {
            phase -= 1.0;
            *v = 1.0;
        }
    }
    for (f_hz, bw_hz) in [(700.0, 130.0), (1200.0, 150.0)] {
        let r = (-std::f64::consts::PI * bw_hz / rate).exp();
        let (a1, a2) = (2.0 * r * (2.0 * std::f64::consts::PI * f_hz / rate).cos(), -r * r);
        let (mut y1, mut y2) = (0.0, 0.0);
        for v in &mut x {
            let y = *v + a1 * y1 + a2 * y2;
            (y2, y1) = (y1, y);
            *v = y;
        }
    }
    let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    x.iter().map(|v| (0.7 * v / peak) as f32).collect()
}

/// A deterministic pseudo-random sequence in [-1, 1] (xorshift).
fn noise(n: usize, seed: u32) -> Vec<f32> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 17;
            s ^= s << 5;
            s as f32 / u32::MAX as f32 * 2.0 - 1.0
        })
        .collect()
}

/// Three piano-like chords (C, F, G major, five harmonics a note, decaying), 0.8 s each.
fn chords(rate_hz: u32) -> Vec<f32> {
    let rate = rate_hz as f64;
    let chords = [[261.63, 329.63, 392.0], [349.23, 440.0, 523.25], [392.0, 493.88, 587.33]];
    let len = (0.8 * rate) as usize;
    let mut out = Vec::with_capacity(3 * len);
    for notes in chords {
        for i in 0..len {
            let t = i as f64 / rate;
            let mut v = 0.0;
            for f in notes {
                for h in 1..=5 {
                    v += (2.0 * std::f64::consts::PI * f * h as f64 * t).sin() / (h * h) as f64;
                }
            }
            out.push((0.15 * v * (-2.5 * t).exp()) as f32);
        }
    }
    out
}

// ---- The matrix ------------------------------------------------------------------------

struct Row {
    input: String,
    outcome: String,
}

fn describe(o: &Outcome) -> String {
    match o {
        Outcome::Refused(m) => format!("refused: {m}"),
        Outcome::Animated { pulses, frames, seconds } => {
            let max_jaw = frames.iter().map(|f| f[0]).fold(0.0, f64::max);
            let shut = frames.iter().filter(|f| f.iter().all(|v| *v == 0.0)).count();
            format!(
                "animated: {pulses} pulses, {} frames ({shut} shut), max jaw {max_jaw:.2}, {seconds:.2} s",
                frames.len()
            )
        }
    }
}

fn refused(o: &Outcome, label: &str, needles: &[&str]) {
    let Outcome::Refused(m) = o else { panic!("{label}: expected a refusal, got {o:?}") };
    for n in needles {
        assert!(m.contains(n), "{label}: '{m}' does not say '{n}'");
    }
}

fn pulses(o: &Outcome, label: &str) -> usize {
    match o {
        Outcome::Animated { pulses, .. } => *pulses,
        Outcome::Refused(m) => panic!("{label}: refused: {m}"),
    }
}

fn frames<'a>(o: &'a Outcome, label: &str) -> &'a [[f64; 4]] {
    match o {
        Outcome::Animated { frames, .. } => frames,
        Outcome::Refused(m) => panic!("{label}: refused: {m}"),
    }
}

/// `got` pulses within `tolerance` (a fraction) of `want`.
fn near(label: &str, got: usize, want: usize, tolerance: f64) {
    let off = (got as f64 - want as f64).abs() / want.max(1) as f64;
    assert!(off <= tolerance, "{label}: {got} pulses against {want} (off by {:.1} %)", 100.0 * off);
}

#[test]
fn bad_input_matrix() {
    let mut rows: Vec<Row> = Vec::new();
    let mut record = |input: &str, o: &Outcome| rows.push(Row { input: input.into(), outcome: describe(o) });

    let x = speech();
    let rate = 16_000;
    let pcm16 = wav_file(PCM, 1, rate, 2, &[], &i16_bytes(&x));
    let reference = analyze("speech-16bit.wav", &pcm16);
    record("speech, 16-bit PCM mono 16 kHz (reference)", &reference);
    let n_ref = pulses(&reference, "reference");
    assert!(n_ref > 200);

    // -- Broken files --
    let o = analyze("empty.wav", &[]);
    refused(&o, "empty", &["empty"]);
    record("empty file", &o);

    let o = analyze("header-only.wav", &pcm16[..44]);
    refused(&o, "header only", &["truncated"]);
    record("44-byte WAV header only", &o);

    let o = analyze("truncated.wav", &pcm16[..pcm16.len() / 3]);
    refused(&o, "truncated", &["truncated"]);
    record("data chunk truncated to a third", &o);

    let mut riff_wrong = pcm16.clone();
    riff_wrong[4..8].copy_from_slice(&12u32.to_le_bytes());
    let o = analyze("riff-size-wrong.wav", &riff_wrong);
    assert_eq!(pulses(&o, "RIFF size"), n_ref, "a wrong RIFF size changes nothing");
    record("wrong RIFF size in the header", &o);

    let mut streamed = pcm16.clone();
    streamed[40..44].copy_from_slice(&u32::MAX.to_le_bytes());
    let o = analyze("data-size-unknown.wav", &streamed);
    assert_eq!(pulses(&o, "streamed"), n_ref, "0xFFFFFFFF reads to the end");
    record("data size 0xFFFFFFFF (streamed)", &o);

    let mut bits_wrong = pcm16.clone();
    bits_wrong[34..36].copy_from_slice(&24u16.to_le_bytes());
    let o = analyze("bits-wrong.wav", &bits_wrong);
    refused(&o, "bits vs block", &["24-bit samples in 2-byte frames"]);
    record("24 bits per sample in 2-byte frames", &o);

    let ten_hours = 10 * 3600 * rate * 2;
    let claim = wav_claiming(PCM, 1, rate, 2, 16, &[], &i16_bytes(&x[..16_000]), ten_hours);
    let o = analyze("ten-hours.wav", &claim);
    refused(&o, "ten hours", &["truncated", "576000000 samples", "16000"]);
    record("header claims 10 h, 1 s present", &o);

    let png = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x10\0\0\0\x10\x08\x06\0\0\0\x1f\xf3\xffa";
    let o = analyze("picture.wav", png);
    refused(&o, "png", &["PNG image", "not a WAV file"]);
    record("a PNG renamed .wav", &o);

    let o = analyze("mp3-in-wav.wav", &wav_file(0x55, 1, 44_100, 1, &[], &[0xFF; 400]));
    refused(&o, "mp3 tag", &["MP3", "0x0055"]);
    record("MP3 data in a WAV container", &o);

    // -- Every encoding of the same speech --
    let pcm8: Vec<u8> = x.iter().map(|v| ((v.clamp(-1.0, 1.0) * 127.0).round() + 128.0) as u8).collect();
    let pcm24: Vec<u8> =
        x.iter().flat_map(|v| ((v * 8_388_607.0).round() as i32).to_le_bytes()[..3].to_vec()).collect();
    let float32: Vec<u8> = x.iter().flat_map(|v| v.to_le_bytes()).collect();
    let alaw: Vec<u8> = x.iter().map(|&v| alaw_encode(v)).collect();
    let mulaw: Vec<u8> = x.iter().map(|&v| mulaw_encode(v)).collect();
    let in32: Vec<u8> =
        x.iter().flat_map(|v| (((v * 8_388_607.0).round() as i32) << 8).to_le_bytes()).collect();
    let cb0 = 0u16.to_le_bytes();
    let encodings: Vec<(&str, Vec<u8>, f64)> = vec![
        ("8-bit unsigned PCM", wav_file(PCM, 1, rate, 1, &[], &pcm8), 0.10),
        ("24-bit PCM", wav_file(PCM, 1, rate, 3, &[], &pcm24), 0.01),
        ("32-bit float", wav_file(FLOAT, 1, rate, 4, &[], &float32), 0.01),
        ("A-law (G.711)", wav_file(ALAW, 1, rate, 1, &cb0, &alaw), 0.05),
        ("µ-law (G.711)", wav_file(MULAW, 1, rate, 1, &cb0, &mulaw), 0.05),
        (
            "EXTENSIBLE 16-bit PCM",
            wav_file(EXTENSIBLE, 1, rate, 2, &extensible_extra(16, PCM), &i16_bytes(&x)),
            0.0,
        ),
        (
            "EXTENSIBLE 24 bits in 32",
            wav_file(EXTENSIBLE, 1, rate, 4, &extensible_extra(24, PCM), &in32),
            0.01,
        ),
        ("EXTENSIBLE µ-law", wav_file(EXTENSIBLE, 1, rate, 1, &extensible_extra(8, MULAW), &mulaw), 0.05),
    ];
    for (name, bytes, tolerance) in encodings {
        let o = analyze(&format!("{name}.wav"), &bytes);
        near(name, pulses(&o, name), n_ref, tolerance);
        record(&format!("speech, {name}"), &o);
    }

    // -- Channels: every channel the speech at its own gain --
    for channels in 1..=8u16 {
        let data: Vec<u8> = x
            .iter()
            .flat_map(|v| (0..channels).map(move |c| v * (1.0 - 0.08 * c as f32)))
            .flat_map(|v| ((v * 32767.0).round() as i16).to_le_bytes())
            .collect();
        let o = analyze(&format!("speech-{channels}ch.wav"), &wav_file(PCM, channels, rate, 2, &[], &data));
        near(&format!("{channels} channels"), pulses(&o, "channels"), n_ref, 0.05);
        record(&format!("speech, {channels} channel(s)"), &o);
    }

    // -- Rates: the same synthetic vowel (1 s at 140 Hz = about 140 pulses) --
    for rate_hz in [8_000, 16_000, 44_100, 96_000, 192_000] {
        let o = analyze(
            &format!("vowel-{rate_hz}.wav"),
            &wav_file(PCM, 1, rate_hz, 2, &[], &i16_bytes(&vowel(rate_hz))),
        );
        let n = pulses(&o, "rate");
        assert!((125..=150).contains(&n), "{rate_hz} Hz: {n} pulses for 1 s at 140 Hz");
        record(&format!("vowel at {} kHz", rate_hz as f64 / 1000.0), &o);
    }
    let o = analyze("vowel-4000.wav", &wav_file(PCM, 1, 4_000, 2, &[], &i16_bytes(&vowel(4_000))));
    refused(&o, "4 kHz", &["4000 Hz", "8000"]);
    record("vowel at 4 kHz (below the supported rates)", &o);

    // -- Signals --
    let o = analyze("silence.wav", &wav_file(PCM, 1, rate, 2, &[], &vec![0u8; 2 * 3 * rate as usize]));
    assert_eq!(pulses(&o, "silence"), 0);
    assert!(frames(&o, "silence").iter().all(|f| *f == [0.0; 4]), "silence must keep the mouth shut");
    record("3 s of digital silence", &o);

    let o =
        analyze("white-noise.wav", &wav_file(PCM, 1, rate, 2, &[], &i16_bytes(&noise(2 * rate as usize, 7))));
    let n = pulses(&o, "noise");
    assert!(n < 20, "white noise gave {n} pulses");
    record("2 s of white noise", &o);

    let sine: Vec<f32> = (0..2 * rate)
        .map(|i| 0.5 * (2.0 * std::f32::consts::PI * 1000.0 * i as f32 / rate as f32).sin())
        .collect();
    let o = analyze("sine-1khz.wav", &wav_file(PCM, 1, rate, 2, &[], &i16_bytes(&sine)));
    // A steady tone is not a voice (pitch::TONE_PEAK_FRACTION): no pulses, the mouth shut.
    assert_eq!(pulses(&o, "sine"), 0);
    assert!(frames(&o, "sine").iter().all(|f| *f == [0.0; 4]), "a tone must keep the mouth shut");
    record("2 s of a 1 kHz sine", &o);

    let o = analyze("chords.wav", &wav_file(PCM, 1, 44_100, 2, &[], &i16_bytes(&chords(44_100))));
    frames(&o, "music");
    record("music: three piano-like chords, 44.1 kHz", &o);

    let clipped: Vec<f32> = x.iter().map(|v| (v * 10.0).clamp(-1.0, 1.0)).collect();
    let o = analyze("clipped.wav", &wav_file(PCM, 1, rate, 2, &[], &i16_bytes(&clipped)));
    // Ten times louder, hard-limited: the quiet voiced stretches now pass the voicing
    // thresholds too, so more pulses are found, but none of the speech's are lost.
    let n = pulses(&o, "clipped");
    assert!(n >= n_ref * 9 / 10 && n <= n_ref * 3 / 2, "clipped: {n} pulses against {n_ref}");
    record("speech clipped (×10, hard limits)", &o);

    let offset: Vec<f32> = x.iter().map(|v| v * 0.6 + 0.35).collect();
    let o = analyze("dc-offset.wav", &wav_file(PCM, 1, rate, 2, &[], &i16_bytes(&offset)));
    near("DC offset", pulses(&o, "dc"), n_ref, 0.05);
    record("speech with a DC offset of 0.35", &o);

    // -- Model documents --
    let model: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(fixture("../../core/lib/assets/builtin-model.json")).unwrap(),
    )
    .unwrap();
    let text = serde_json::to_string_pretty(&model).unwrap();
    let o = analyze_with_model("model-ok.json", &text);
    record("built-in model document, re-read from a file", &o);

    let o = analyze_with_model("model-truncated.json", &text[..text.len() / 2]);
    refused(&o, "truncated model", &["truncated"]);
    record("model JSON truncated", &o);

    let first = model["sounds"][0]["points"][0][0].to_string();
    let o = analyze_with_model("model-nan.json", &text.replacen(&first, "NaN", 1));
    refused(&o, "NaN model", &["NaN and Infinity are not numbers"]);
    record("model JSON with NaN", &o);

    let with_points = |f: &dyn Fn(usize) -> Vec<[f64; 2]>| {
        let mut m = model.clone();
        for (k, s) in m["sounds"].as_array_mut().unwrap().iter_mut().enumerate() {
            s["points"] = serde_json::json!(f(k));
        }
        serde_json::to_string(&m).unwrap()
    };
    let collinear = with_points(&|k| {
        (0..4).map(|i| [0.8 + 0.04 * (4 * k + i) as f64, 0.5 + 0.03 * (4 * k + i) as f64]).collect()
    });
    let o = analyze_with_model("model-collinear.json", &collinear);
    refused(&o, "collinear", &["on one line"]);
    record("model points all collinear", &o);

    let mut one = model.clone();
    one["sounds"] = serde_json::json!([{ "id": "aa", "pulses": 1, "center": [1.5, 1.2], "spread": [0.0, 0.0], "points": [[1.5, 1.2]] }]);
    let o = analyze_with_model("model-one-point.json", &serde_json::to_string(&one).unwrap());
    refused(&o, "one point", &["at least two sounds"]);
    record("model with one point", &o);

    let o = analyze_with_model("model-duplicates.json", &with_points(&|_| vec![[1.5, 1.2], [1.5, 1.2]]));
    refused(&o, "duplicates", &["same point"]);
    record("model points all duplicates", &o);

    let mut v99 = model.clone();
    v99["version"] = serde_json::json!(99);
    let o = analyze_with_model("model-v99.json", &serde_json::to_string(&v99).unwrap());
    refused(&o, "version 99", &["version 99", "newer"]);
    record("model claims version 99", &o);

    let width = rows.iter().map(|r| r.input.chars().count()).max().unwrap_or(0);
    println!("\nBad-input matrix (lipsurf analyze):\n");
    println!("| {:width$} | outcome |", "input");
    println!("|{}|---------|", "-".repeat(width + 2));
    for r in &rows {
        println!("| {:width$} | {} |", r.input, r.outcome);
    }
}

/// A header claiming ten hours over one second of data: the reader allocates for the bytes
/// present, not for the claim (10 h at 16 kHz would be 2.3 GB of f32).
#[test]
fn a_claimed_ten_hours_allocates_nothing_for_the_claim() {
    let one_second = i16_bytes(&vowel(16_000)[..16_000]);
    let claim = wav_claiming(PCM, 1, 16_000, 2, 16, &[], &one_second, 10 * 3600 * 16_000 * 2);
    let mut streamed = claim.clone();
    streamed[40..44].copy_from_slice(&u32::MAX.to_le_bytes());
    let before = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(before));
    assert!(wav::decode_wav(&claim).unwrap_err().to_string().contains("truncated"));
    let audio = wav::decode_wav(&streamed).unwrap();
    assert_eq!(audio.samples.len(), 16_000);
    let peak = PEAK.with(Cell::get) - before;
    assert!(peak < 1 << 20, "decoding allocated {peak} bytes at its peak");
}
