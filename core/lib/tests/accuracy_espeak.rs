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
//! on unseen voices). The trained one is met since trained models take their moments from
//! the power spectrum with pre-emphasis 0.8 (`TrainSettings::default`; the analysis
//! contract keeps the paper's magnitude spectrum): 89.2 % of takes, 4 voices at ≥ 90 %
//! (male and female), mouth error 0.066; with the contract's settings it was 83.8 %, one
//! voice, 0.094. The built-in target is not met (48.1 %; moving single clusters is tried
//! below). The assertions are floors a little under today's figures (see each message), so a
//! regression fails while figures are printed.
//!
//! How the moment convention was chosen: nearest centroid on each take's steady pulses (the
//! trainer's steady part, found again under each convention), within a voice (trained on
//! sus-c + word-a, tested on the rest, as below) and on unseen voices after each voice's own
//! shift and scale (median and IQR of all its pulses; four held-out voices / leave one voice
//! out of ten). A scratch experiment, pulses from today's epochs, 1024-point FFT, 0–4 kHz:
//!
//! | convention                                   | within | voices ≥ 90 % | unseen / LOVO |
//! |----------------------------------------------|--------|---------------|---------------|
//! | magnitude, pre-emphasis 0.97, one period      | 86.7   | 3             | 50.6 / 57.5   |
//! | magnitude, pre-emphasis 0 / 0.5 / 0.8         | 82.1 / 87.9 / 87.9 | 2 / 3 / 4 | 59.4 / 63.8, 58.1 / 65.5, 56.9 / 62.8 |
//! | power, pre-emphasis 0.97 / 0.8 / 0.5 / 0      | 92.1 / 92.1 / 90.0 / 86.2 | 7 / 8 / 6 / 3 | 55.0 / 58.0, 64.4 / 67.2, 55.6 / 60.5, 65.0 / 70.2 |
//! | magnitude^0.5 / ^1.5 / ^3                     | 80.4 / 90.4 / 89.2 | 3 / 6 / 6 | 54.4 / 57.5, 55.0 / 61.8, 50.6 / 53.5 |
//! | log magnitude, 40 / 60 dB floor               | 75.0 / 75.8 | 0       | 50.0 / 55.0, 46.9 / 52.0 |
//! | two periods rectangular                       | 85.8   | 4             | 55.0 / 58.0   |
//! | Hann on the epoch: 2 / 3 periods, 20 / 30 ms  | 90.0 each | 6 / 6 / 6 / 5 | 48.8–53.1 / 56.8–59.5 |
//! | band 0–2.5 / 0–3 / 0–5 kHz                    | 79.6 / 83.8 / 84.6 | 1 / 2 / 2 | 44.4 / 56.0, 58.8 / 61.0, 46.2 / 52.0 |
//! | running median of 3 / 5 / 9 pulses            | 86.2 / 88.3 / 86.2 | 4 / 5 / 4 | 48.1–51.9 / 54.8–57.8 |
//! | cepstral lifter 0.6 T / 1.5 / 2.5 ms          | 84.2 / 80.8 / 82.9 | 3 / 1 / 2 | 50.0–54.4 / 55.5–56.5 |
//! | the lifters over 2 periods Hann               | 91.2 / 91.7 / 90.4 | 6  | 48.1–50.0 / 50.5–57.8 |
//! | LPC-10 envelope, one period / 2 periods Hann  | 89.2 / 92.1 | 7 / 6   | 53.8 / 57.8, 50.6 / 55.0 |
//! | power 0.8 over 2 periods Hann / over 0–5 kHz  | 93.3 / 94.2 | 8 / 7   | 60.6 / 64.8, 55.6 / 60.5 |
//!
//! Smoothing the spectrum (lifter, LPC) or lengthening the window helps within a voice
//! about as much as squaring the magnitudes; squaring is the smallest change (one branch in
//! the per-pulse moments, the same window and band), and with the surfaces it reaches the
//! figures above. No convention gets near 80 % on unseen voices: the best are powers without
//! pre-emphasis (65–70 %, up to 75 % when the voice's centre and spread are taken over its
//! take centres instead of all pulses), and even an oracle that matches each voice's own
//! labelled class centres to the others' in mean and spread per axis reaches only 60–74 %.
//! The espeak-ng accents move single vowels, not the whole plane (en-029's oo and
//! en-gb-x-rp's ey sit 0.5–0.6 kHz below the other voices'), which no shift and scale of the
//! plane undoes. The built-in model keeps the magnitude spectrum over 0–2.5 kHz: rebuilt with
//! powers it reached 43.1 % (0–2.5 kHz) or 58.1 % with jaw~F1 −0.14 and edges~F2 −0.26 on
//! arctic_a0007 (0–4 kHz), against 48.1 % and 0.60 / 0.52 now.
//!
//! Moving the clusters one by one (session six, a scratch experiment; nothing of it is in the
//! library): after the global shift and scale, the model's eight clusters are adapted to the
//! speaker's own unlabelled pulses as in GMM-UBM speaker adaptation — the clusters as mixture
//! components (their centre and per-axis σ), five EM iterations over the speaker's data, each
//! cluster's points moved by the MAP shift Δ_k = n_k / (n_k + r) · (x̄_k − μ_k) with relevance
//! r, the surfaces rebuilt from the moved points. "Held out": the committed model on the four
//! unseen voices (% of takes); "LOVO": a model built as the built-in is (magnitude, 0.97,
//! 0–2.5 kHz, 12 points) from nine of the ten voices, tested on the tenth; "arctic": jaw~F1 /
//! edges~F2 on arctic_a0007, the adaptation fed that file's own pulses. Oracles use the labels
//! of the very takes they score.
//!
//! | variant                                                            | held out    | LOVO        | arctic      |
//! |--------------------------------------------------------------------|-------------|-------------|-------------|
//! | global shift and scale only (today; unadapted in brackets)         | 48.1 (51.9) | 50.7 (46.8) | 0.60 / 0.52 |
//! | MAP centres, all pulses, Gaussian, r = 0 / 10 / 100 / 1000 pulses   | 45.6 / 45.6 / 46.9 / 49.4 | |     |
//! | the same, Student-t ν = 3 / σ ×2                                    | 44.4–51.2 / 31.2–47.5 |  |       |
//! | MAP centres, each take's unlabelled steady part, t ν = 3, r = 100   | 56.2        | 51.5        | 0.60 / 0.54 |
//! | MAP centres, medians of voiced runs, r = 10 runs, σ ×2              | 55.0        | 52.2        | 0.64 / 0.52 |
//! | MAP centres, medians of 8-pulse chunks, r = 10                      | 54.4        | 54.8        | 0.61 / 0.53 |
//! | + uniform background component (0.5 / 2), data-driven weights      | 51.9–54.4   |             | 0.59–0.60 / 0.52–0.54 |
//! | only clusters with ≥ 5 / 10 % of the responsibility mass move       | 53.1 / 50.6 |             | 0.59 / 0.55 |
//! | MAP centres and σ (points scaled about the centre), chunks, r = 10  | 57.5        |             | 0.61 / 0.52 |
//! | decision-directed: take medians to nearest cluster, r = 0/1/3/10    | 52.5 / 53.8 / 55.0 / 47.5 | | 0.60–0.61 / 0.52–0.55 |
//! | full 2-D affine per speaker by EM (MLLR-like, prior to identity)    | 31.9–57.5   |             |             |
//! | oracle: full 2-D affine from the model's to the voice's centres     | 58.1        |             |             |
//! | oracle: each cluster moved to the voice's labelled steady median    | 68.1        | 64.5        |             |
//! | oracle: moved and scaled to the voice's labelled median and σ       | 81.9        | 76.5        |             |
//! | the voice's own model, same settings (sus-c + word-a → the rest)    | 77.1        |             |             |
//!
//! Other conventions, a model built from the six training voices as the built-in is (global /
//! best MAP / oracle centres / oracle centres and σ):
//!
//! | convention               | held out                  | LOVO                      | arctic       |
//! |--------------------------|---------------------------|---------------------------|--------------|
//! | power, 0.8, 0–4 kHz      | 59.4 / 64.4 / 76.2 / 89.4 | 62.5 / 64.0 / 81.8 / 89.8 | 0.12 / −0.03 |
//! | power, none, 0–4 kHz     | 65.6 / 71.9 / 83.1 / 85.0 | 67.0 / 72.2 / 84.5 / 87.5 | 0.42 / −0.63 |
//! | power, 0.8, 0–2.5 kHz    | 45.6 / 40.0 / 73.1 / 85.0 |                           | 0.49 / 0.02  |
//!
//! (With no pre-emphasis `build_model` fails: the per-speaker map pushes some pulses' variance
//! below zero and the model refuses the point; for that row, and the 0–2.5 kHz one, mapped
//! pulses outside the valid range were dropped before pooling.)
//!
//! No label-free variant gets near 80 %: the best gain 8–10 points held out (56–58 %) and
//! 1–4 in LOVO (52–55 %), with arctic intact. Likely why: the accents' moves of single vowels
//! (0.5–0.6 kHz) are larger than the gaps between the clusters (0.1–0.3 kHz), so a sound's
//! pulses lie nearer another sound's cluster and EM pulls clusters onto the wrong sound's
//! pulses; the larger r that stops this also stops the useful moves. Even with the labels, moving the centres
//! reaches 68 % (65 % LOVO); moving and rescaling reaches 82 % held out but 76.5 % LOVO, the
//! order of the voice's own trained model under this convention. 80 % on unseen voices needs
//! the speaker's labels (an enrolment, i.e. training) or a convention that parts the sounds
//! better and still follows real speech: the power spectra over 0–4 kHz reach 72 % with MAP
//! but lose edges~F2 on arctic.
//!
//! A warped frequency axis (session nine, a scratch experiment; nothing of it is in the
//! library). Each bin keeps its mass, but its cell is placed on a warped axis scaled so that
//! the band edge stays where it is. The warps were mel ln(1 + f/700), ln(1 + f/1400), ERB
//! rate and ln(1 + f/100); each was crossed with magnitude or power, pre-emphasis 0 / 0.5 /
//! 0.8 / 0.97 and bands of 2.5 / 3.5 / 4 kHz, 120 models in all. Each was built as the
//! built-in is, from the six training voices. Mel with the committed convention (magnitude,
//! 0.97, 0–2.5 kHz) reached 55.0 % held out (unadapted 53.8) with arctic 0.68 / 0.52,
//! against 48.1 % and 0.60 / 0.52 unwarped. The best held-out figure of the 120 was 69.4 %
//! (mel, power, no pre-emphasis, 0–3.5 kHz), but there edges~F2 on arctic is −0.37. No
//! combination that keeps arctic at ≥ 0.5 / ≥ 0.4 passed 55 %. The ceiling shows even on the
//! voices a model was built from, classified in-sample after adaptation: 64.6 % for the
//! committed model, and at most 86.2 % for any of the 120.
//!
//! Dividing each pulse's spectrum by the speaker's long-term average spectrum raised to γ
//! (the geometric mean over all of the speaker's pulses, floored 40 dB under its peak; the
//! spectral form of cepstral mean normalisation) was tried in the same experiment, to take
//! away the tilt that parts real speech from espeak-ng. With the committed convention and
//! γ = 1 it reached 55.0 % held out with arctic 0.64 / 0.55. With power and no pre-emphasis
//! over 0–4 kHz it took arctic's edges~F2 from −0.61 to +0.09 (γ = 0.5) and +0.17 (γ = 1).
//! Held out it stayed at 62–65 %, and in-sample at 83–84 %.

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
    // The target: ≥ 90 % for ≥ 4 voices, male and female (met: 4 voices). Floors just
    // under the rest of what this reaches (89.2 % of takes; mouth error 0.066).
    let good = at(0.9);
    assert!(
        good.len() >= 4 && good.iter().any(|v| is_female(v.0)) && good.iter().any(|v| !is_female(v.0)),
        "fewer than 4 voices (male and female) at ≥ 90 %: {good:?}"
    );
    assert!(all.fraction() >= 0.875, "trained accuracy fell to {:.1} % (was 89.2 %)", 100.0 * all.fraction());
    assert!(all.mean_mae() < 0.075, "trained mouth error rose to {:.3} (was 0.066)", all.mean_mae());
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
    // Measured: adapted 52.5 %, unadapted 48.1 %.
    assert!(adapted.fraction() >= 0.50, "adapted trained models fell to {:.3}", adapted.fraction());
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
