//! Jitter on real analyses: sustained vowels of ten espeak-ng voices (the committed
//! voice fixtures, 0.6 s each) through the analysis and the built-in model, then the
//! timeline at 30 fps. Reports the RMS frame-to-frame change over the held part of each
//! vowel for the raw track and for the smoothed timeline.
//!
//! On constructed noisy input the smoothing reaches the 0.02 target with room to spare
//! (`timeline_jitter.rs`). With the built-in model it does not: within a held vowel the
//! per-pulse moments wander across cluster edges for 50–250 ms at a time (median 0.08
//! kHz from the vowel's own centre, a quarter of the takes over 0.15) and the values
//! follow to a neighbouring sound's pose. The robust hold (a weighted median over
//! frames) drops such runs where they are the minority; what remains are runs that look
//! exactly like a short sound between neighbours as close as the built-in model's
//! closest clusters (0.11–0.13 apart), which the timeline must keep
//! (`short_sounds_stay_visible`). The robust hold's vote weight is nearly flat up to
//! 0.7 of its guide σ (0.08) and falls off steeply after it, so the wander votes together
//! while the closest clusters' short sounds still stand; with a Gaussian weight (σ 0.05)
//! the median was 0.039; the hold filter's guide of 0.03 (0.02 before) took it from 0.029
//! to 0.023. The robust hold's guide is now the running median over ±2 frames (at 30
//! fps) of the frames' mean moments (`GUIDE_MEDIAN_S` in timeline/mod.rs): wander runs
//! shorter than that window take the held sound's moments and vote with it, while steps
//! of the moments pass. Measured: median 0.0189 (0.023 without the guide median; raw
//! 0.22, before the robust hold 0.049); a voice's own trained model 0.0199 (0.022
//! without). Both meet the 0.02 at the median, narrowly for own models; the 90th
//! percentiles stay near 0.14–0.17 (takes whose moments sit between clusters for most
//! of the vowel). A mean over a longer reach (0.1 s instead of 0.05) reached 0.019 too
//! but lost 150 ms sounds at 24 fps; a longer guide median (0.1 s) loses 200 ms sounds.

use std::path::{Path, PathBuf};

use lipsurf_core::analysis::Analyzer;
use lipsurf_core::model::{Model, Sound};
use lipsurf_core::timeline::{build_timeline, Timeline, TimelineSettings};
use lipsurf_core::train::{analyse_take, build_model, Take, TrainSettings};
use lipsurf_core::wav::read_wav_file;

const VOWELS: [&str; 6] = ["aa", "ee", "oo", "ey", "ae", "o"];

fn voices_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/voices")
}

/// Largest per-parameter RMS frame-to-frame change over the held part of the longest
/// utterance (0.1 s in from each end, clear of the leads).
fn held_rms(t: &Timeline) -> Option<f64> {
    let u = t.utterances.iter().max_by(|a, b| a.duration_s().total_cmp(&b.duration_s()))?;
    let (a, b) = (u.start_s + 0.1, u.end_s - 0.1);
    let f: Vec<[f32; 4]> =
        t.frames.iter().filter(|f| f.t_s >= a && f.t_s <= b).map(|f| f.params.to_array()).collect();
    if f.len() < 8 {
        return None;
    }
    let mut acc = [0.0f64; 4];
    for w in f.windows(2) {
        for (s, (x, y)) in acc.iter_mut().zip(w[1].iter().zip(&w[0])) {
            *s += f64::from(x - y).powi(2);
        }
    }
    Some(acc.iter().map(|s| (s / (f.len() - 1) as f64).sqrt()).fold(0.0, f64::max))
}

fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

#[test]
fn smoothing_steadies_held_vowels_of_real_analyses() {
    let model = Model::builtin().expect("built-in model");
    let mut analyzer = Analyzer::new(model.analysis_settings().clone()).unwrap();
    let variants = [
        (
            "raw",
            TimelineSettings {
                smoothing_s: 0.0,
                median_pulses: 1,
                hold_s: 0.0,
                median_hold_s: 0.0,
                ..TimelineSettings::default()
            },
        ),
        (
            "median + Gaussian",
            TimelineSettings { hold_s: 0.0, median_hold_s: 0.0, ..TimelineSettings::default() },
        ),
        ("+ hold filter", TimelineSettings { median_hold_s: 0.0, ..TimelineSettings::default() }),
        ("default (+ robust hold)", TimelineSettings::default()),
    ];
    let mut rms: Vec<Vec<f64>> = vec![Vec::new(); variants.len()];
    let mut voices: Vec<PathBuf> =
        std::fs::read_dir(voices_dir()).expect("voice fixtures").map(|e| e.unwrap().path()).collect();
    voices.sort();
    for voice in &voices {
        for vowel in VOWELS {
            for take in ["a", "b", "c"] {
                let path = voice.join(format!("{vowel}_sus-{take}.wav"));
                if !path.exists() {
                    continue;
                }
                let audio = read_wav_file(&path).unwrap();
                let analysis = analyzer.analyze(&audio.samples, audio.sample_rate_hz).unwrap();
                let params = model.predict(&analysis);
                let per: Vec<Option<f64>> = variants
                    .iter()
                    .map(|(_, s)| held_rms(&build_timeline(&analysis, &params, s).unwrap()))
                    .collect();
                if per.iter().all(Option::is_some) {
                    for (r, x) in rms.iter_mut().zip(per) {
                        r.push(x.unwrap());
                    }
                }
            }
        }
    }
    let takes = rms[0].len();
    assert!(takes >= 100, "only {takes} sustained vowels analysed");
    println!(
        "{takes} sustained vowels of {} voices, built-in model, 30 fps, worst parameter per take:",
        voices.len()
    );
    let mut medians = Vec::new();
    for ((name, _), r) in variants.iter().zip(rms.iter_mut()) {
        let over = r.iter().filter(|&&x| x > 0.02).count();
        let (median, p90, max) = (quantile(r, 0.5), quantile(r, 0.9), quantile(r, 1.0));
        println!("  {name:<20} RMS change median {median:.4}  90th pct {p90:.4}  max {max:.4}  takes over 0.02: {over}");
        medians.push(median);
    }
    // What the timeline achieves on this model, as measured (raw 0.22, median + Gaussian
    // 0.10, + hold 0.049, default 0.0189): the 0.02 at the median of the takes.
    assert!(medians[3] <= 0.2 * medians[0], "smoothing removes less than expected: {medians:?}");
    assert!(medians[2] <= 0.6 * medians[1], "the hold filter no longer helps: {medians:?}");
    assert!(medians[3] <= 0.55 * medians[2], "the robust hold no longer helps: {medians:?}");
    assert!(medians[3] <= 0.02, "held vowels jitter more than the issue's 0.02: {medians:?}");
}

/// The same measurement with each voice's own trained model (trained on its sustained take
/// at pitch 50 / speed 150 and both words; measured on the other two sustained takes).
/// Measured with the default training settings (power moments): median 0.0199 against
/// the built-in model's 0.0189 on the same takes. Before the robust hold's guide median
/// own models jittered less (0.022 against 0.023): their clusters do not overlap the way
/// the pooled built-in clusters do; the guide median helps the pooled clusters' wander
/// more, so the order flipped and the test now guards each figure instead.
#[test]
fn own_trained_models_hold_vowels_steady() {
    let settings = TrainSettings::default();
    let mut analyzer = Analyzer::new(settings.analysis.clone()).unwrap();
    let builtin = Model::builtin().expect("built-in model");
    let mut builtin_analyzer = Analyzer::new(builtin.analysis_settings().clone()).unwrap();
    let timeline = TimelineSettings::default();
    let (mut own, mut pooled) = (Vec::new(), Vec::new());
    let mut voices: Vec<PathBuf> =
        std::fs::read_dir(voices_dir()).expect("voice fixtures").map(|e| e.unwrap().path()).collect();
    voices.sort();
    for voice in &voices {
        let mut takes = Vec::new();
        for sound in Sound::ALL {
            for variant in ["sus-c", "word-a", "word-b"] {
                let audio = read_wav_file(&voice.join(format!("{}_{variant}.wav", sound.id()))).unwrap();
                let take = Take {
                    sound,
                    samples: audio.samples,
                    sample_rate_hz: audio.sample_rate_hz,
                    source: variant.into(),
                    speaker: String::new(),
                };
                takes.push(analyse_take(&mut analyzer, &take));
            }
        }
        let (model, _) = build_model(&takes, &settings).expect("model");
        for vowel in VOWELS {
            for take in ["a", "b"] {
                let audio = read_wav_file(&voice.join(format!("{vowel}_sus-{take}.wav"))).unwrap();
                let analysis = analyzer.analyze(&audio.samples, audio.sample_rate_hz).unwrap();
                let mine =
                    held_rms(&build_timeline(&analysis, &model.predict(&analysis), &timeline).unwrap());
                let analysis = builtin_analyzer.analyze(&audio.samples, audio.sample_rate_hz).unwrap();
                let theirs =
                    held_rms(&build_timeline(&analysis, &builtin.predict(&analysis), &timeline).unwrap());
                if let (Some(a), Some(b)) = (mine, theirs) {
                    own.push(a);
                    pooled.push(b);
                }
            }
        }
    }
    let n = own.len();
    assert!(n >= 80, "only {n} sustained vowels analysed");
    let (own_median, pooled_median) = (quantile(&mut own, 0.5), quantile(&mut pooled, 0.5));
    println!(
        "{n} held-out sustained vowels, default timeline at 30 fps, worst parameter per take: \
         own trained model RMS change median {own_median:.4} (90th pct {:.4}), built-in {pooled_median:.4} \
         (90th pct {:.4}); target 0.02",
        quantile(&mut own, 0.9),
        quantile(&mut pooled, 0.9)
    );
    assert!(own_median <= 0.02, "held vowels jitter more with their own model: {own_median:.4} (was 0.0199)");
    assert!(
        pooled_median <= 0.02,
        "held vowels jitter more with the built-in model: {pooled_median:.4} (was 0.0189)"
    );
}
