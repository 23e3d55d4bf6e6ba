//! Accuracy on the espeak-ng voice fixtures, printed as figures (run with `--nocapture`):
//!
//! * trained: for each of the ten voices, a model trained on one take set (sustained at
//!   pitch 50 / speed 150 and the word at 45 / 140) classifies the other takes of that voice
//!   (sustained at 35 / 90 and 65 / 120, the word at 70 / 175);
//! * built-in: the committed built-in model on the four voices it never saw, adapted to
//!   each voice over its whole session, and without adaptation;
//! * mouth error: mean absolute error of the four parameters against Table 1 per sound.
//!
//! `cargo test --release -p lipsurf-core --test accuracy_espeak -- --nocapture`
//!
//! The targets are ≥ 90 % of takes for ≥ 4 voices (trained) and ≥ 80 % (built-in
//! on unseen voices). Neither is met with this analysis, and the assertions below are floors
//! a little under what it reaches today (see each message), so a regression fails while the
//! figures are printed. Why the targets are out of reach of the model side alone, measured
//! on the pulses of these fixtures (steady parts as the trainer finds them):
//! * within a voice, nearest centroid in the moment plane classifies 85 % of the test takes
//!   (leave-one-take-set-out over all five sets: 81–90 %); the surfaces reach 83.8 %. The
//!   take-to-take scatter of a sound's median (σ ≈ 0.06 kHz on the mean axis, 0.06 kHz² on
//!   the variance axis at 0–4 kHz) is as large as the gaps between aa, ae and o, and it is
//!   not a pitch effect a map could remove (the per-take-set offsets average out across
//!   sounds).
//! * across voices, the espeak-ng accents move single vowels, not the whole plane (en-029's
//!   oo and en-gb-x-rp's ey sit 0.5–0.6 kHz below the other voices' while their other vowels
//!   do not): even nearest centroid after each voice's own shift and scale reaches 50–57 %
//!   of takes on unseen voices (leave-one-voice-out over all ten voices: 49–53 %), about
//!   what the built-in model does.

mod accuracy_common;

use accuracy_common::*;
use lipsurf_core::model::{Adaptation, AdaptationSettings, Model};
use lipsurf_core::train::{build_model, TrainSettings};

#[test]
fn trained_models_recognise_other_takes_of_their_voice() {
    let settings = TrainSettings::default();
    let mut analyzer = analyzer(&settings.analysis);
    let mut all = Scores::new();
    let mut per_voice = Vec::new();
    for voice in VOICES {
        let train = takes(&mut analyzer, voice, &["sus-c", "word-a"]);
        let test = takes(&mut analyzer, voice, &["sus-a", "sus-b", "word-b"]);
        let (model, _) = build_model(&train, &settings).expect("model");
        let s = score(&model, &test, &Adaptation::IDENTITY);
        println!(
            "trained {voice:<18} {:>2}/{} = {:>5.1} %  wrong: {}",
            s.right,
            s.total,
            100.0 * s.fraction(),
            s.wrong.join(" ")
        );
        per_voice.push((voice, s.fraction()));
        all.add(&s);
    }
    println!("trained, all voices: {}/{} = {:.1} % of takes", all.right, all.total, 100.0 * all.fraction());
    println!(
        "trained mouth error vs Table 1 (mean |Δ| of 4 params): {}; mean {:.3}",
        all.mae_line(),
        all.mean_mae()
    );
    let at = |f: f64| per_voice.iter().filter(|v| v.1 >= f).collect::<Vec<_>>();
    println!(
        "voices ≥ 90 %: {} (target ≥ 4); voices ≥ 80 %: {}",
        at(0.9).len(),
        at(0.8).iter().map(|v| v.0).collect::<Vec<_>>().join(", ")
    );
    // Floors just under what this reaches (83.8 % of takes; 7 voices at 87.5 %, one at 95.8 %;
    // mouth error 0.094). The target (≥ 90 % for ≥ 4 voices) is not met: see the
    // module comment.
    assert!(all.fraction() >= 0.82, "trained accuracy fell to {:.1} % (was 83.8 %)", 100.0 * all.fraction());
    let good = at(0.85);
    assert!(
        good.len() >= 4 && good.iter().any(|v| is_female(v.0)) && good.iter().any(|v| !is_female(v.0)),
        "fewer than 4 voices (male and female) at ≥ 85 %: {good:?}"
    );
    assert!(all.mean_mae() < 0.10, "trained mouth error rose to {:.3} (was 0.094)", all.mean_mae());
}

/// Speaker adaptation offered for trained models: a model trained on one voice (all its
/// takes) classifies the takes of another voice of the same sex, with the model's shift and
/// scale fitted to that voice's session and without. Printed per voice pair.
#[test]
fn trained_models_adapted_to_another_voice() {
    let settings = TrainSettings::default();
    let mut analyzer = analyzer(&settings.analysis);
    let sessions: Vec<_> = VOICES.iter().map(|v| (*v, takes(&mut analyzer, v, &ALL_VARIANTS))).collect();
    let (mut adapted, mut plain) = (Scores::new(), Scores::new());
    for (voice, train) in &sessions {
        let (model, _) = build_model(train, &settings).expect("model");
        let model = model.with_adaptation(AdaptationSettings::default()).expect("adaptation on");
        for (other, test) in sessions.iter().filter(|(o, _)| o != voice && is_female(o) == is_female(voice)) {
            let a = score(&model, test, &session_adaptation(&model, test));
            let p = score(&model, test, &Adaptation::IDENTITY);
            println!(
                "trained on {voice:<18} → {other:<18} adapted {:>5.1} %, unadapted {:>5.1} %",
                100.0 * a.fraction(),
                100.0 * p.fraction()
            );
            adapted.add(&a);
            plain.add(&p);
        }
    }
    println!(
        "trained on one voice, classifying another (same sex): adapted {:.1} %, unadapted {:.1} % of takes",
        100.0 * adapted.fraction(),
        100.0 * plain.fraction()
    );
    // Measured: adapted 49.6 %, unadapted 45.8 %.
    assert!(adapted.fraction() >= 0.47, "adapted trained models fell to {:.3}", adapted.fraction());
    assert!(adapted.fraction() > plain.fraction(), "adaptation no longer helps trained models");
}

#[test]
fn builtin_model_on_voices_it_never_saw() {
    let model = Model::builtin().expect("built-in model");
    let provenance = &model.doc().provenance;
    for v in HELD_OUT {
        assert!(!provenance.speakers.iter().any(|s| s == v), "{v} was used to build the built-in model");
    }
    let mut analyzer = analyzer(model.analysis_settings());
    let (mut adapted, mut plain) = (Scores::new(), Scores::new());
    for voice in HELD_OUT {
        let test = takes(&mut analyzer, voice, &ALL_VARIANTS);
        let map = session_adaptation(&model, &test);
        let a = score(&model, &test, &map);
        let p = score(&model, &test, &Adaptation::IDENTITY);
        println!(
            "built-in {voice:<18} adapted {:>2}/{} = {:>5.1} %, unadapted {:>5.1} %  (map: mean ×{:.2}{:+.2} kHz, var ×{:.2}{:+.2} kHz²)",
            a.right,
            a.total,
            100.0 * a.fraction(),
            100.0 * p.fraction(),
            map.mean_gain,
            map.mean_offset_khz,
            map.variance_gain,
            map.variance_offset_khz2
        );
        adapted.add(&a);
        plain.add(&p);
    }
    println!(
        "built-in on unseen voices: adapted {:.1} %, unadapted {:.1} % of takes (target ≥ 80 %)",
        100.0 * adapted.fraction(),
        100.0 * plain.fraction()
    );
    println!("built-in mouth error vs Table 1: {}; mean {:.3}", adapted.mae_line(), adapted.mean_mae());
    assert!(
        adapted.fraction() >= 0.46,
        "built-in accuracy on unseen voices fell to {:.1} % (was 48.1 %)",
        100.0 * adapted.fraction()
    );
    assert!(adapted.fraction() > 3.0 / 8.0 * 1.0, "no better than guessing among the nearest three sounds");
    assert!(adapted.mean_mae() < 0.30, "built-in mouth error rose to {:.3} (was 0.279)", adapted.mean_mae());
}
