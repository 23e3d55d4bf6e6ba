//! Inputs the fuzz targets (fuzz/, run by scripts/fuzz.sh) found to break a guarantee —
//! a panic, a hang or a non-finite output — each kept as a named test of the public call
//! that failed, plus a replay of the committed seed corpus (tests/fixtures/corpus/) through
//! the same checks the targets make. Plain `cargo test`, on stable.

use lipsurf_core::analysis::Analyzer;
use lipsurf_core::model::Model;
use lipsurf_core::timeline::{build_timeline, TimelineSettings};
use lipsurf_core::wav::decode_wav;
use lipsurf_core::{Analysis, AnalysisSettings, MouthParams};
use std::path::PathBuf;

fn corpus(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/corpus").join(target);
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| {
            let path = e.unwrap().path();
            (path.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&path).unwrap())
        })
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no seeds in {}", dir.display());
    files
}

fn assert_finite_analysis(what: &str, a: &Analysis) {
    assert!(a.duration_s.is_finite(), "{what}: duration");
    for s in &a.segments {
        assert!(s.start_s.is_finite() && s.end_s.is_finite() && s.start_s <= s.end_s, "{what}: {s:?}");
    }
    for p in &a.pulses {
        let v = [p.t_s, p.period_s, p.f0_hz, p.mean_khz, p.variance_khz2];
        assert!(v.iter().all(|x| x.is_finite()) && p.period_s > 0.0, "{what}: {p:?}");
    }
}

fn assert_finite_params(what: &str, params: &[MouthParams]) {
    for p in params {
        assert!(p.to_array().iter().all(|v| v.is_finite()), "{what}: {p:?}");
    }
}

/// Analysis, prediction and timeline of `samples`, checked as the `analysis` target does.
fn analyse_all_the_way(what: &str, samples: &[f32], rate_hz: u32) {
    let Ok(analysis) = Analyzer::new(AnalysisSettings::default()).unwrap().analyze(samples, rate_hz) else {
        return;
    };
    assert_finite_analysis(what, &analysis);
    let params = Model::builtin().unwrap().predict(&analysis);
    assert_finite_params(what, &params);
    let timeline = build_timeline(&analysis, &params, &TimelineSettings::default()).unwrap();
    assert_finite_params(what, &timeline.frames.iter().map(|f| f.params).collect::<Vec<_>>());
}

#[test]
fn wav_seeds_decode_to_finite_samples_or_a_message() {
    let mut decoded = 0;
    for (name, bytes) in corpus("wav") {
        match decode_wav(&bytes) {
            Ok(audio) => {
                decoded += 1;
                assert!(audio.samples.len() <= bytes.len(), "{name}");
                assert!(audio.samples.iter().all(|s| s.is_finite() && s.abs() <= 1.0), "{name}");
                analyse_all_the_way(&name, &audio.samples, audio.sample_rate_hz);
            }
            Err(e) => assert!(!e.to_string().is_empty(), "{name}"),
        }
    }
    assert!(decoded >= 10, "only {decoded} seeds decode");
}

#[test]
fn model_seeds_load_or_are_refused_with_a_message() {
    let mut loaded = 0;
    for (name, bytes) in corpus("model_json") {
        let text = String::from_utf8(bytes).unwrap();
        match Model::from_json(&text) {
            Ok(model) => {
                loaded += 1;
                assert!(Model::from_json(&model.to_json()).unwrap() == model, "{name}: round trip");
                for cell in model.surfaces().sample_grid(9, 7).unwrap() {
                    assert!(cell.iter().all(|v| v.is_finite()), "{name}");
                }
            }
            Err(e) => assert!(e.to_string().starts_with("invalid model: "), "{name}: {e}"),
        }
    }
    assert_eq!(loaded, 1, "exactly the small model seed is valid");
}

/// The bytes of a fuzz input as hex.
fn unhex(s: &str) -> Vec<u8> {
    (0..s.len()).step_by(2).map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap()).collect()
}

/// `analysis` target, crash-57191c0a: raw f32 samples at 16 kHz, finite but up to 2.7e38.
/// The frame energies overflowed to inf and the acoustic frames' spectral centroids came
/// out NaN. Such samples are now refused, with the sample named.
#[test]
fn huge_finite_samples_are_refused_not_turned_into_nan() {
    let input = unhex("02010000000003008098afc4d4dee30000e2dacdbba68e755c4634261e1c202a394d647c95adc10000003f0000c0d2dde3e2dccfbea99178604936281f1c1f28374a7fcdcccc41607992aabfd0dce3003d");
    // The target's reading: rate selector 2 (16 kHz), kind 1 (raw f32), default settings.
    assert_eq!(&input[..3], &[2, 1, 0]);
    let samples: Vec<f32> =
        input[3..].chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    assert!(samples.iter().all(|v| v.is_finite()));
    let e = Analyzer::new(AnalysisSettings::default()).unwrap().analyze(&samples, 16_000).unwrap_err();
    assert!(e.to_string().contains("far outside the ±1 range"), "{e}");
    // Loud but sane audio (20 dB over full scale) still analyses, with finite frames.
    let loud: Vec<f32> = (0..16_000).map(|i| 10.0 * (i as f32 * 0.09).sin()).collect();
    let a = Analyzer::new(AnalysisSettings::default()).unwrap().analyze(&loud, 16_000).unwrap();
    assert!(a.frames.iter().all(|f| f.centroid_khz.is_finite() && f.level_db.is_finite()));
    analyse_all_the_way("loud sine", &loud, 16_000);
}
