//! The trainer on real fixtures: steady parts, cleaning and reduction, the report's
//! plain-language warnings, refusals, determinism and build time.

use lipsurf_core::analysis::Analyzer;
use lipsurf_core::model::Sound;
use lipsurf_core::train::{analyse_take, build_model, steady_part, AnalysedTake, Take, TrainSettings};
use lipsurf_core::wav::read_wav_file;
use std::path::PathBuf;
use std::time::Instant;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn load(voice: &str, sound: Sound, variant: &str) -> Take {
    let rel = format!("tests/fixtures/voices/{voice}/{}_{variant}.wav", sound.id());
    let a = read_wav_file(&repo().join(&rel)).unwrap();
    Take { sound, samples: a.samples, sample_rate_hz: a.sample_rate_hz, source: rel, speaker: voice.into() }
}

fn session(an: &mut Analyzer, voice: &str, variants: &[&str]) -> Vec<AnalysedTake> {
    Sound::ALL
        .iter()
        .flat_map(|&s| variants.iter().map(move |v| (s, *v)))
        .map(|(s, v)| analyse_take(an, &load(voice, s, v)))
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median moments of a range of pulses.
fn centre(t: &AnalysedTake, r: std::ops::Range<usize>) -> (f64, f64) {
    let p = &t.analysis.as_ref().unwrap().pulses[r];
    (median(p.iter().map(|p| p.mean_khz).collect()), median(p.iter().map(|p| p.variance_khz2).collect()))
}

#[test]
fn steady_part_of_a_word_is_its_target_sound() {
    let mut an = Analyzer::new(Default::default()).unwrap();
    for voice in ["en+m3", "en+f3", "en-us+m1"] {
        for (sound, word_variant) in
            [(Sound::Ee, "word-a"), (Sound::Aa, "word-a"), (Sound::Z, "word-a"), (Sound::Zh, "word-b")]
        {
            let word = analyse_take(&mut an, &load(voice, sound, word_variant));
            let sustained = analyse_take(&mut an, &load(voice, sound, "sus-c"));
            let a = word.analysis.as_ref().unwrap();
            let steady = steady_part(a, Some(sound)).expect("a steady part");
            let whole = centre(&word, 0..a.pulses.len());
            let part = centre(&word, steady.clone());
            let s = sustained.analysis.as_ref().unwrap();
            let target = centre(&sustained, steady_part(s, Some(sound)).unwrap());
            let d = |x: (f64, f64)| ((x.0 - target.0).powi(2) + (x.1 - target.1).powi(2)).sqrt();
            println!(
                "{voice} {sound} '{}': steady {:?} of {} pulses, {:.3} from the sustained sound (whole word {:.3})",
                sound.word(),
                steady,
                a.pulses.len(),
                d(part),
                d(whole)
            );
            assert!(steady.len() < a.pulses.len(), "{voice} {sound}: the whole word was kept");
            if sound.is_fricative() {
                // The consonant of "easy" / "pleasure", not the vowels around it.
                assert!(d(part) < 0.5 * d(whole), "{voice} {sound}: the steady part is not the fricative");
            } else {
                // The vowel without the onset and coda: much steadier than the whole word.
                let spread = |r: std::ops::Range<usize>| {
                    let c = centre(&word, r.clone());
                    let p = &a.pulses[r];
                    p.iter()
                        .map(|p| (p.mean_khz - c.0).powi(2) + (p.variance_khz2 - c.1).powi(2))
                        .sum::<f64>()
                        / p.len() as f64
                };
                assert!(
                    spread(steady.clone()) < 0.5 * spread(0..a.pulses.len()),
                    "{voice} {sound}: the steady part is not steadier than the word"
                );
            }
        }
    }
}

#[test]
fn clusters_are_reduced_and_reported() {
    let mut an = Analyzer::new(Default::default()).unwrap();
    let takes = session(&mut an, "en+f3", &["sus-a", "sus-b", "sus-c", "word-a", "word-b"]);
    let (model, report) = build_model(&takes, &TrainSettings::default()).unwrap();
    print!("{}", report.to_text());
    assert_eq!(report.sounds.len(), 8);
    assert_eq!(report.takes.len(), 40);
    for (r, cluster) in report.sounds.iter().zip(&model.doc().sounds) {
        assert_eq!(r.takes_used, 5, "{}", r.sound);
        assert!(r.pulses_used >= 50, "{}: {} pulses", r.sound, r.pulses_used);
        assert!((1..=TrainSettings::default().max_points_per_sound).contains(&r.points));
        assert_eq!(cluster.points.len(), r.points);
        assert_eq!(r.overlaps.len(), 7);
        assert!(r.overlaps.windows(2).all(|w| w[0].1 >= w[1].1), "overlaps sorted, largest first");
        // Representatives are pulses of the cleaned cluster (within 3 σ of the raw pooled
        // cluster): a few robust σ of the cleaned one, whose MAD is tight when sustained and
        // word takes form two modes.
        for p in &cluster.points {
            let z =
                ((p[0] - r.center[0]) / r.spread[0]).powi(2) + ((p[1] - r.center[1]) / r.spread[1]).powi(2);
            assert!(z <= 36.0, "{}: representative {p:?} is {:.1} σ out", r.sound, z.sqrt());
        }
    }
    assert!(report.to_text().contains("sound  takes  pulses"));
    // Same pulses in, same model out (the web app relies on it).
    let (again, _) = build_model(&takes, &TrainSettings::default()).unwrap();
    assert_eq!(again, model);
    assert_eq!(lipsurf_core::model::Model::from_json(&model.to_json()).unwrap(), model);
}

#[test]
fn unusable_takes_and_overlaps_are_named_in_plain_words() {
    let mut an = Analyzer::new(Default::default()).unwrap();
    let mut takes = session(&mut an, "en-us+m1", &["sus-c"]);
    // zh recorded as "ee" (the same recording, quieter): overlaps ee.
    let mut as_zh = load("en-us+m1", Sound::Ee, "sus-c");
    as_zh.samples.iter_mut().for_each(|s| *s *= 0.5);
    as_zh.sound = Sound::Zh;
    as_zh.source = "zh-that-is-ee.wav".into();
    let zh_index = takes.iter().position(|t| t.sound == Sound::Zh).unwrap();
    takes[zh_index] = analyse_take(&mut an, &as_zh);
    // A silent take, a clipped one, one with a voiced blip too short to use.
    let silent = Take {
        sound: Sound::Oo,
        samples: vec![0.0; 16_000],
        sample_rate_hz: 16_000,
        source: "silent.wav".into(),
        speaker: "en-us+m1".into(),
    };
    takes.push(analyse_take(&mut an, &silent));
    let mut loud = load("en-us+m1", Sound::Aa, "sus-b");
    loud.samples.iter_mut().for_each(|s| *s = (*s * 30.0).clamp(-1.0, 1.0));
    loud.source = "loud.wav".into();
    takes.push(analyse_take(&mut an, &loud));
    let mut blip = load("en-us+m1", Sound::Ey, "sus-b");
    let keep = blip.samples.len() / 2;
    blip.samples.iter_mut().enumerate().for_each(|(i, s)| {
        if !(keep..keep + 480).contains(&i) {
            *s = 0.0
        }
    });
    blip.source = "blip.wav".into();
    takes.push(analyse_take(&mut an, &blip));

    let (_, report) = build_model(&takes, &TrainSettings::default()).unwrap();
    let w = report.warnings.join("\n");
    println!("{w}");
    assert!(w.contains("re-record zh: it overlaps ee"), "{w}");
    assert!(w.contains("take 2 of oo (silent.wav) is unusable: no voiced speech found"), "{w}");
    assert!(w.contains("take 2 of aa (loud.wav) is unusable: it is clipped"), "{w}");
    assert!(w.contains("take 2 of ey (blip.wav) is unusable"), "{w}");
    let silent_report = report.takes.iter().find(|t| t.source == "silent.wav").unwrap();
    assert!(silent_report.unusable.is_some() && silent_report.pulses == 0);
    // zh duplicates ee exactly, so it is left out; the usable takes made the other clusters.
    assert!(w.contains("re-record zh: its takes sound exactly like ee, so the model leaves zh out"), "{w}");
    assert_eq!(report.sounds.len(), 7);
}

#[test]
fn too_little_to_train_on_is_refused() {
    let mut an = Analyzer::new(Default::default()).unwrap();
    let one = vec![analyse_take(&mut an, &load("en+m3", Sound::Aa, "sus-a"))];
    let e = build_model(&one, &TrainSettings::default()).unwrap_err().to_string();
    assert!(e.contains("only 1 sound has usable takes; a model needs at least two"), "{e}");
    let silent = Take {
        sound: Sound::Aa,
        samples: vec![0.0; 8000],
        sample_rate_hz: 16_000,
        source: "s.wav".into(),
        speaker: String::new(),
    };
    let e =
        build_model(&[analyse_take(&mut an, &silent)], &TrainSettings::default()).unwrap_err().to_string();
    assert!(e.contains("no take is usable"), "{e}");
    let e = build_model(&one, &TrainSettings { max_points_per_sound: 0, ..TrainSettings::default() })
        .unwrap_err()
        .to_string();
    assert!(e.contains("max_points_per_sound"), "{e}");
    // Missing sounds are warned about, not fatal.
    let two: Vec<AnalysedTake> =
        [Sound::Aa, Sound::Ee].iter().map(|&s| analyse_take(&mut an, &load("en+m3", s, "sus-a"))).collect();
    let (m, report) = build_model(&two, &TrainSettings::default()).unwrap();
    assert_eq!(m.table().len(), 2);
    assert!(
        report.warnings.iter().any(|w| w.contains("no usable take of zh (pleasure)")),
        "{:?}",
        report.warnings
    );
}

#[test]
fn a_full_session_builds_in_under_50_ms() {
    let mut an = Analyzer::new(Default::default()).unwrap();
    // Eight sounds, five takes each: more than a speaker records in a session.
    let takes = session(&mut an, "en-gb", &["sus-a", "sus-b", "sus-c", "word-a", "word-b"]);
    let best = (0..3)
        .map(|_| {
            let t = Instant::now();
            build_model(&takes, &TrainSettings::default()).unwrap();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    println!("model build for 40 takes: {:.2} ms", best * 1e3);
    assert!(best < 0.05, "building took {:.1} ms", best * 1e3);
}

/// Matching several voices' planes can carry pulses of an extreme voice past the edge of the
/// moment plane (with power spectra and no pre-emphasis some variances fell below 0 kHz²);
/// the model then refused its own point. Such pulses are left out, and every point the
/// trainer writes lies inside the plane.
#[test]
fn pooled_voices_stay_inside_the_moment_plane() {
    use lipsurf_core::types::{AnalysisSettings, SpectrumDensity};
    let analysis = AnalysisSettings {
        spectrum: SpectrumDensity::Power,
        pre_emphasis: 0.0,
        ..AnalysisSettings::default()
    };
    let settings = TrainSettings { analysis: analysis.clone(), ..TrainSettings::default() };
    let mut an = Analyzer::new(analysis).unwrap();
    let voices = ["en+m3", "en+f3", "en-us+m1", "en+f2", "en-gb", "en-us+f4"];
    let takes: Vec<AnalysedTake> =
        voices.iter().flat_map(|v| session(&mut an, v, &["sus-a", "word-a"])).collect();
    let (model, report) = build_model(&takes, &settings).unwrap_or_else(|e| panic!("{e}"));
    let band = settings.analysis.band_max_khz;
    for c in &model.doc().sounds {
        for p in &c.points {
            assert!(p[0] > 0.0 && p[0] < band && p[1] > 0.0 && p[1] <= band * band / 4.0, "{}: {p:?}", c.id);
        }
    }
    assert_eq!(report.sounds.len(), 8, "{:?}", report.warnings);
}
