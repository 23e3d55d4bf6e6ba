//! Pure tones are not voices: a sine (a test tone, mains hum, a whistle) gets no glottal
//! pulses, so the mouth stays closed, while every voice fixture keeps its voicing. The
//! pitch tracker refuses voiced candidates to a frame whose energy sits in one spectral
//! peak (`pitch::TONE_PEAK_FRACTION`); this file measures that share on the voices.

use std::path::{Path, PathBuf};

use lipsurf_core::analysis::{Analyzer, ANALYSIS_RATE_HZ, PITCH_RATE_HZ};
use lipsurf_core::pitch::{PitchSettings, PitchTracker, TONE_MIN_FRAMES, TONE_PEAK_FRACTION};
use lipsurf_core::resample::Resampler;
use lipsurf_core::timeline::{build_timeline, TimelineSettings};
use lipsurf_core::wav::read_wav_file;
use lipsurf_core::{model::Model, AnalysisSettings};

fn sine(f_hz: f64, rate_hz: u32, seconds: f64, amplitude: f64) -> Vec<f32> {
    let n = (seconds * rate_hz as f64) as usize;
    (0..n)
        .map(|i| (amplitude * (2.0 * std::f64::consts::PI * f_hz * i as f64 / rate_hz as f64).sin()) as f32)
        .collect()
}

#[test]
fn sines_get_no_pulses_and_a_closed_mouth() {
    let model = Model::builtin().unwrap();
    for rate_hz in [16_000u32, 44_100] {
        for f_hz in [100.0, 440.0, 1_000.0, 1_800.0] {
            for amplitude in [0.05, 0.5, 0.99] {
                let x = sine(f_hz, rate_hz, 1.5, amplitude);
                let a = Analyzer::new(AnalysisSettings::default()).unwrap().analyze(&x, rate_hz).unwrap();
                assert!(
                    a.pulses.is_empty(),
                    "{f_hz} Hz at {rate_hz} Hz, amplitude {amplitude}: {} pulses",
                    a.pulses.len()
                );
                let t = build_timeline(&a, &model.predict(&a), &TimelineSettings::default()).unwrap();
                for f in &t.frames {
                    assert!(f.params.jaw.abs() < 1e-6, "{f_hz} Hz opens the mouth at {} s", f.t_s);
                }
            }
        }
    }
}

fn voice_files() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures");
    let mut files = vec![root.join("real/arctic_a0007.wav")];
    for dir in ["voices", "labelled"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir)) else { continue };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                files.extend(std::fs::read_dir(&p).unwrap().flatten().map(|e| e.path()));
            } else {
                files.push(p);
            }
        }
    }
    files.retain(|p| p.extension().is_some_and(|e| e == "wav"));
    files.sort();
    files
}

/// The tracker's frames of `x` at the analysis' own rates (input → 10 kHz → 5 kHz).
fn pitch_frames(x: &[f32], rate_hz: u32) -> Vec<lipsurf_core::pitch::PitchFrame> {
    let mut y = Vec::new();
    Resampler::new(rate_hz, ANALYSIS_RATE_HZ, (0.45 * rate_hz as f64).min(4_000.0))
        .unwrap()
        .process(x, &mut y);
    let mut z = Vec::new();
    Resampler::new(ANALYSIS_RATE_HZ, PITCH_RATE_HZ, 2_000.0).unwrap().process(&y, &mut z);
    let settings = PitchSettings::default();
    let n_frames = (x.len() as f64 / rate_hz as f64 / settings.hop_s).ceil() as usize;
    PitchTracker::new(settings, PITCH_RATE_HZ as f64)
        .unwrap()
        .track(&z, n_frames, 0.0, &mut |_| true)
        .unwrap()
}

#[test]
fn voices_are_never_tones() {
    let files = voice_files();
    assert!(files.len() > 100, "voice fixtures missing: {}", files.len());
    let (mut longest, mut worst_file, mut one_peak, mut examined) = (0usize, String::new(), 0usize, 0usize);
    let mut largest = 0.0f64;
    for path in &files {
        let audio = read_wav_file(path).unwrap();
        let frames = pitch_frames(&audio.samples, audio.sample_rate_hz);
        let mut run = 0;
        for f in &frames {
            examined += usize::from(f.peak_fraction > 0.0);
            largest = largest.max(f.peak_fraction);
            if f.peak_fraction >= TONE_PEAK_FRACTION {
                one_peak += 1;
                run += 1;
                if run > longest {
                    longest = run;
                    worst_file = path.display().to_string();
                }
            } else {
                run = 0;
            }
        }
    }
    println!(
        "{} voice files, {examined} frames examined: {one_peak} with ≥ {TONE_PEAK_FRACTION} of their energy in one \
         peak (largest share {largest:.3}), longest run {longest} frames ({worst_file}); a tone needs {TONE_MIN_FRAMES}",
        files.len()
    );
    assert!(
        2 * longest < TONE_MIN_FRAMES,
        "a voice holds one spectral peak for {longest} frames in {worst_file}"
    );
}

/// A pulse train through formant resonators (bandwidth 50 Hz), at 48 kHz, peak 0.3.
fn synthetic_vowel(f0_hz: f64, formants_hz: &[f64], seconds: f64) -> Vec<f32> {
    let rate = 48_000.0;
    let n = (seconds * rate) as usize;
    let mut x = vec![0.0f64; n];
    let mut t = 0.0;
    while (t as usize) < n {
        x[t as usize] = 1.0;
        t += rate / f0_hz;
    }
    for &f in formants_hz {
        let r = (-std::f64::consts::PI * 50.0 / rate).exp();
        let (a1, a2) = (2.0 * r * (2.0 * std::f64::consts::PI * f / rate).cos(), -r * r);
        let mut y = vec![0.0; n];
        for i in 0..n {
            y[i] = x[i] + a1 * if i >= 1 { y[i - 1] } else { 0.0 } + a2 * if i >= 2 { y[i - 2] } else { 0.0 };
        }
        x = y;
    }
    let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    x.iter().map(|v| (0.3 * v / peak) as f32).collect()
}

/// The most one-peaked vowels — a high "ee" or "oo" with the fundamental on the first
/// formant — are still voices.
#[test]
fn high_pitched_vowels_stay_voiced() {
    for (name, formants) in [("ee", [270.0, 2290.0, 3010.0]), ("oo", [300.0, 870.0, 2240.0])] {
        for f0_hz in [250.0, 300.0, 350.0] {
            let x = synthetic_vowel(f0_hz, &formants, 1.0);
            let a = Analyzer::new(AnalysisSettings::default()).unwrap().analyze(&x, 48_000).unwrap();
            let expected = (0.8 * f0_hz) as usize;
            assert!(
                a.pulses.len() > expected,
                "{name} at {f0_hz} Hz: {} pulses, want > {expected}",
                a.pulses.len()
            );
        }
    }
}
