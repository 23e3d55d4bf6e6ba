//! The committed built-in model is what scripts/build-builtin-model.sh makes from the
//! committed fixtures with the current analysis: rebuilding it here in-process must give the
//! same clusters. When the analysis changes, this fails; rebuild with
//! `LIPSURF_REGENERATE=1 cargo test --release -p lipsurf-core --test model_builtin`
//! (which runs the script) or with the script directly.

use lipsurf_core::analysis::Analyzer;
use lipsurf_core::model::{AdaptationMode, Model, Sound};
use lipsurf_core::train::{analyse_take, build_model, Take, TrainSettings};
use lipsurf_core::wav::read_wav_file;
use std::path::PathBuf;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The voices and variants named in the script, read from it so the two cannot drift.
fn script_list(name: &str) -> Vec<String> {
    let script = std::fs::read_to_string(repo().join("scripts/build-builtin-model.sh")).expect("script");
    let line = script
        .lines()
        .find(|l| l.starts_with(&format!("{name}=(")))
        .unwrap_or_else(|| panic!("{name} in script"));
    line.split_once('(').unwrap().1.trim_end_matches(')').split_whitespace().map(str::to_string).collect()
}

/// A scalar `NAME=value` set in the script.
fn script_value(name: &str) -> String {
    let script = std::fs::read_to_string(repo().join("scripts/build-builtin-model.sh")).expect("script");
    let prefix = format!("{name}=");
    script
        .lines()
        .find_map(|l| l.strip_prefix(&prefix))
        .unwrap_or_else(|| panic!("{name} in script"))
        .trim()
        .to_string()
}

#[test]
fn builtin_model_matches_a_rebuild_from_the_fixtures() {
    if std::env::var("LIPSURF_REGENERATE").is_ok_and(|v| v == "1") {
        let status = std::process::Command::new("bash")
            .arg(repo().join("scripts/build-builtin-model.sh"))
            .current_dir(repo())
            .status()
            .expect("run the build script");
        assert!(status.success(), "scripts/build-builtin-model.sh failed");
    }
    let text = std::fs::read_to_string(repo().join("core/lib/assets/builtin-model.json")).unwrap();
    let committed = Model::from_json(&text).expect("committed built-in model parses");
    assert_eq!(Model::builtin().unwrap(), committed, "the compiled-in copy is stale: rebuild the crate");
    let doc = committed.doc();
    assert_eq!(doc.adaptation.settings.mode, AdaptationMode::ShiftScale);

    let voices = script_list("TRAIN_VOICES");
    let variants = script_list("variants");
    assert!(voices.len() >= 6 && variants.len() == 5, "{voices:?} {variants:?}");
    let mut analyzer = Analyzer::new(doc.analysis.clone()).unwrap();
    let mut takes = Vec::new();
    for v in &voices {
        for s in Sound::ALL {
            for var in &variants {
                let rel = format!("tests/fixtures/voices/{v}/{}_{var}.wav", s.id());
                let audio = read_wav_file(&repo().join(&rel)).unwrap();
                takes.push(analyse_take(
                    &mut analyzer,
                    &Take {
                        sound: s,
                        samples: audio.samples,
                        sample_rate_hz: audio.sample_rate_hz,
                        source: rel,
                        speaker: v.clone(),
                    },
                ));
            }
        }
    }
    let max_points = script_value("MAX_POINTS").parse().expect("MAX_POINTS is a number");
    let settings = TrainSettings {
        analysis: doc.analysis.clone(),
        max_points_per_sound: max_points,
        surface: doc.surface.clone(),
        adaptation: doc.adaptation.settings.clone(),
        ..TrainSettings::default()
    };
    let (rebuilt, _) = build_model(&takes, &settings).unwrap();
    let stale = "the built-in model is stale (the analysis or the fixtures changed): run scripts/build-builtin-model.sh";
    assert_eq!(rebuilt.doc().sounds, doc.sounds, "{stale}");
    assert_eq!(rebuilt.doc().adaptation.reference, doc.adaptation.reference, "{stale}");
    assert_eq!(rebuilt.doc().provenance.takes, doc.provenance.takes, "{stale}");
}
