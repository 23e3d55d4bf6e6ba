//! The `lipsurf-model` document: exact round trip, and a clear refusal, naming the problem,
//! for every kind of broken file.

use lipsurf_core::model::{
    table1_parameters, AdaptationBlock, AdaptationMode, AdaptationSettings, Model, ModelDoc, Provenance,
    Sound, SoundCluster, SpeakerStats, MODEL_FORMAT, MODEL_VERSION,
};
use lipsurf_core::surface::SurfaceSettings;
use lipsurf_core::{MouthParams, Pulse};

fn doc() -> ModelDoc {
    let centres = [
        [1.95, 1.40],
        [2.55, 0.90],
        [2.20, 1.00],
        [2.35, 1.05],
        [1.78, 1.05],
        [1.85, 0.95],
        [2.28, 1.70],
        [2.78, 0.80],
    ];
    ModelDoc {
        format: MODEL_FORMAT.into(),
        version: MODEL_VERSION,
        name: "test".into(),
        provenance: Provenance {
            tool: "lipsurf test".into(),
            method: "hand-made".into(),
            speakers: vec!["nobody".into()],
            takes: vec![],
            notes: vec!["made for tests".into()],
        },
        analysis: Default::default(),
        surface: SurfaceSettings::default(),
        adaptation: AdaptationBlock {
            settings: AdaptationSettings::default(),
            reference: SpeakerStats {
                mean_center_khz: 2.2,
                mean_spread_khz: 0.35,
                variance_center_khz2: 1.1,
                variance_spread_khz2: 0.25,
                voiced_runs: 24.0,
                pulses: 4000,
            },
        },
        parameters: table1_parameters(),
        sounds: Sound::ALL
            .iter()
            .zip(centres)
            .map(|(s, c)| SoundCluster {
                id: s.id().into(),
                pulses: 3,
                center: c,
                spread: [0.02, 0.02],
                points: vec![c, [c[0] + 0.02, c[1] + 0.01], [c[0] - 0.013, c[1] + 0.021]],
            })
            .collect(),
    }
}

fn json_of(d: &ModelDoc) -> String {
    serde_json::to_string_pretty(d).unwrap()
}

fn refused(text: &str) -> String {
    match Model::from_json(text) {
        Ok(_) => panic!("accepted a bad model:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn with(edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value = serde_json::from_str(&json_of(&doc())).unwrap();
    edit(&mut v);
    serde_json::to_string(&v).unwrap()
}

#[test]
fn round_trip_is_exact() {
    let m = Model::from_doc(doc()).unwrap();
    let text = m.to_json();
    let back = Model::from_json(&text).unwrap();
    assert_eq!(back, m);
    assert_eq!(back.doc(), m.doc());
    assert_eq!(back.to_json(), text, "serialising the loaded model changes the text");
    // Awkward floats survive too.
    let mut d = doc();
    d.sounds[0].points[0] = [1.0 + f64::EPSILON, 0.1 + 0.2];
    d.parameters.insert("aa".into(), MouthParams::new(0.1 + 0.2, 1.0 / 3.0, -0.7, 1e-7));
    let m = Model::from_doc(d.clone()).unwrap();
    assert_eq!(Model::from_json(&m.to_json()).unwrap().doc(), &d);
    assert!(text.contains("\"format\": \"lipsurf-model\"") && text.contains("\"version\": 1"));
}

#[test]
fn truncated_and_non_json_files_are_refused() {
    let text = json_of(&doc());
    for cut in [1, text.len() / 3, text.len() / 2, text.len() - 2] {
        let e = refused(&text[..cut]);
        assert!(e.contains("truncated"), "cut at {cut}: {e}");
    }
    assert!(refused("").contains("truncated"));
    assert!(refused("hello").contains("not valid JSON"));
    assert!(refused("[1, 2]").contains("not a JSON object"));
}

#[test]
fn newer_or_foreign_documents_are_refused_clearly() {
    let e = refused(&with(|v| v["version"] = 99.into()));
    assert!(e.contains("made by a newer lipsurf (version 99); this one reads version 1"), "{e}");
    // Refused before anything else in it is looked at.
    let e = refused(&with(|v| {
        v["version"] = 2.into();
        v["sounds"] = "whatever a future version stores".into();
    }));
    assert!(e.contains("newer lipsurf (version 2)"), "{e}");
    assert!(refused(&with(|v| v["version"] = 0.into())).contains("unknown model version 0"));
    assert!(refused(&with(|v| v["version"] = "1".into()))
        .contains("\"version\" field is missing or not a whole number"));
    assert!(
        refused(&with(|v| v["format"] = "lipsurf-timeline".into())).contains("format is 'lipsurf-timeline'")
    );
    assert!(refused(&with(|v| {
        v.as_object_mut().unwrap().remove("format");
    }))
    .contains("no \"format\""));
}

#[test]
fn non_finite_and_out_of_range_numbers_are_refused() {
    // JSON has no NaN; a NaN or Infinity written by a careless tool is a syntax error, and
    // the message says so rather than only pointing at a column.
    for token in ["NaN", "-Infinity", "Infinity"] {
        let e = refused(&json_of(&doc()).replacen("1.95", token, 1));
        assert!(e.contains("NaN and Infinity are not numbers in JSON"), "{token}: {e}");
    }
    // Other syntax errors keep the parser's message.
    assert!(refused(&json_of(&doc()).replacen("1.95", "1.95x", 1)).contains("not valid JSON"));
    // Overflowing numbers.
    let text = json_of(&doc()).replacen("1.95", "1e999", 1);
    let e = refused(&text);
    assert!(e.contains("out of range") || e.contains("finite"), "{e}");
    let e = refused(&with(|v| v["sounds"][1]["points"][2][1] = (-0.5).into()));
    assert!(e.contains("point 2 of sound 'ee' has variance -0.5"), "{e}");
    let e = refused(&with(|v| v["sounds"][3]["points"][0][0] = 7.5.into()));
    assert!(e.contains("point 0 of sound 'ey' has mean 7.5 kHz, outside the band"), "{e}");
    let e = refused(&with(|v| v["parameters"]["oo"]["corners"] = 1.5.into()));
    assert!(e.contains("parameter corners of 'oo' is 1.5"), "{e}");
    let e = refused(&with(|v| v["adaptation"]["reference"]["mean_spread_khz"] = 0.0.into()));
    assert!(e.contains("adaptation reference: spreads must be positive"), "{e}");
    let e = refused(&with(|v| v["analysis"]["pre_emphasis"] = 1.5.into()));
    assert!(e.contains("pre_emphasis 1.5"), "{e}");
    let e = refused(&with(|v| v["analysis"]["min_f0_hz"] = 600.0.into()));
    assert!(e.contains("pitch range 600–500 Hz"), "{e}");
    let e = refused(&with(|v| v["surface"]["boundary_points_per_side"] = 0.into()));
    assert!(e.contains("boundary_points_per_side"), "{e}");
    let e = refused(&with(|v| v["adaptation"]["scale_range"] = serde_json::json!([1.2, 0.9])));
    assert!(e.contains("scale_range"), "{e}");
}

#[test]
fn unknown_or_missing_pieces_are_named() {
    let e = refused(&with(|v| v["sounds"][4]["id"] = "ah".into()));
    assert!(e.contains("unknown sound id 'ah'") && e.contains("known: aa, ee"), "{e}");
    let e = refused(&with(|v| {
        v["parameters"]
            .as_object_mut()
            .unwrap()
            .insert("uh".into(), serde_json::json!({"jaw":0,"flare":0,"edges":0,"corners":0}));
    }));
    assert!(e.contains("parameters: unknown sound id 'uh'"), "{e}");
    let e = refused(&with(|v| {
        v["parameters"].as_object_mut().unwrap().remove("zh");
    }));
    assert!(e.contains("no entry for sound 'zh'"), "{e}");
    let e = refused(&with(|v| {
        v["parameters"].as_object_mut().unwrap().remove("silence");
    }));
    assert!(e.contains("'silence' entry is missing"), "{e}");
    let e = refused(&with(|v| v["sounds"][2]["id"] = "aa".into()));
    assert!(e.contains("sound 'aa' is listed twice"), "{e}");
    let e = refused(&with(|v| v["sounds"][5]["points"] = serde_json::json!([])));
    assert!(e.contains("sound 'o' has no points"), "{e}");
    let e = refused(&with(|v| v["colour"] = "blue".into()));
    assert!(e.contains("unknown field `colour`"), "{e}");
    let e = refused(&with(|v| {
        v.as_object_mut().unwrap().remove("adaptation");
    }));
    assert!(e.contains("missing field `adaptation`"), "{e}");
}

#[test]
fn degenerate_point_sets_are_refused() {
    // One point in all.
    let e = refused(&with(|v| {
        let s = v["sounds"].as_array_mut().unwrap();
        s.truncate(1);
        s[0]["points"] = serde_json::json!([[2.0, 1.2]]);
    }));
    assert!(e.contains("at least two sounds"), "{e}");
    let e = refused(&with(|v| {
        let s = v["sounds"].as_array_mut().unwrap();
        s.truncate(2);
        s[0]["points"] = serde_json::json!([[2.0, 1.2]]);
        s[1]["points"] = serde_json::json!([[2.2, 1.0]]);
    }));
    assert!(e.contains("at least three points"), "{e}");
    // Collinear.
    let e = refused(&with(|v| {
        let s = v["sounds"].as_array_mut().unwrap();
        s.truncate(3);
        s[0]["points"] = serde_json::json!([[1.8, 1.0], [1.9, 1.1]]);
        s[1]["points"] = serde_json::json!([[2.0, 1.2]]);
        s[2]["points"] = serde_json::json!([[2.2, 1.4], [2.5, 1.7]]);
    }));
    assert!(e.contains("all 5 points lie on one line"), "{e}");
    // Duplicates, within a sound or across sounds.
    let e = refused(&with(|v| v["sounds"][7]["points"][1] = v["sounds"][0]["points"][0].clone()));
    assert!(e.contains("point 0 of sound 'aa' and point 1 of sound 'zh' are the same point"), "{e}");
    let e = refused(&with(|v| v["sounds"][6]["points"][2] = v["sounds"][6]["points"][0].clone()));
    assert!(e.contains("of sound 'z' are the same point"), "{e}");
}

#[test]
fn table_edits_and_adaptation_switch() {
    let m = Model::from_doc(doc()).unwrap();
    let c = m.doc().sounds[0].points[0];
    assert_eq!(m.surfaces().evaluate(c[0], c[1]), Sound::Aa.table1().to_array());
    let edited = m.with_params(Some(Sound::Aa), MouthParams::new(0.8, 0.1, 0.0, 0.0)).unwrap();
    assert_eq!(edited.surfaces().evaluate(c[0], c[1]), [0.8, 0.1, 0.0, 0.0]);
    assert!(m.with_params(Some(Sound::Aa), MouthParams::new(f32::NAN, 0.0, 0.0, 0.0)).is_err());
    assert_eq!(m.silence(), MouthParams::CLOSED);
    assert_eq!(m.nearest_sound(Sound::Oo.table1()).unwrap().0, Sound::Oo);
    let off = m.with_adaptation(AdaptationSettings::none()).unwrap();
    assert_eq!(off.doc().adaptation.settings.mode, AdaptationMode::None);
    assert!(Model::from_json(&off.to_json()).unwrap().doc().adaptation.settings.mode == AdaptationMode::None);
}

/// A speaker whose moments are another's shifted by +0.25 kHz and scaled: the fitted map
/// takes their pulses back onto the other's (median and IQR move with an affine map).
#[test]
fn adaptation_undoes_shift_and_scale() {
    let m = Model::from_doc(doc()).unwrap();
    let distort = |mean: f64, var: f64| (0.25 + 1.1 * mean, -0.1 + 0.9 * var);
    // A long "session": every sound several times, as runs separated by gaps.
    let (mut orig, mut dist) = (Vec::new(), Vec::new());
    let mut t = 0.0;
    for rep in 0..4 {
        for s in &m.doc().sounds {
            for (i, p) in s.points.iter().cycle().take(30).enumerate() {
                let jitter = 0.002 * ((i + rep) % 5) as f64;
                let (mean, var) = (p[0] + jitter, p[1] - jitter);
                let (dm, dv) = distort(mean, var);
                let pulse =
                    Pulse { t_s: t, period_s: 0.005, f0_hz: 200.0, mean_khz: mean, variance_khz2: var };
                orig.push(pulse);
                dist.push(Pulse { mean_khz: dm, variance_khz2: dv, ..pulse });
                t += 0.005;
            }
            t += 0.2;
        }
    }
    let reference = SpeakerStats::from_pulses(&orig).unwrap();
    let stats = SpeakerStats::from_pulses(&dist).unwrap();
    assert_eq!(stats.voiced_runs, 32.0);
    let full = AdaptationSettings { prior_runs: 0.0, ..AdaptationSettings::default() };
    let map = full.fit(&reference, Some(&stats));
    for p in &orig {
        let (a, b) =
            map.apply(distort(p.mean_khz, p.variance_khz2).0, distort(p.mean_khz, p.variance_khz2).1);
        assert!((a - p.mean_khz).abs() < 1e-9 && (b - p.variance_khz2).abs() < 1e-9, "({a}, {b}) vs {p:?}");
    }
    // Shift only: the centres meet, the spread stays.
    let shift =
        AdaptationSettings { mode: AdaptationMode::Shift, ..full.clone() }.fit(&reference, Some(&stats));
    assert_eq!(shift.mean_gain, 1.0);
    assert!((shift.apply(stats.mean_center_khz, 1.0).0 - reference.mean_center_khz).abs() < 1e-12);
    // Bounds: a shift beyond the limit is cut to it.
    let far = SpeakerStats { mean_center_khz: reference.mean_center_khz + 5.0, ..reference };
    let cut = full.fit(&reference, Some(&far));
    assert!(
        (cut.apply(far.mean_center_khz, 1.0).0 - (far.mean_center_khz - full.max_mean_shift_khz)).abs()
            < 1e-9
    );
    // With the model's prior, a single short run barely moves it; a session moves it more.
    let weak = m.adaptation_for(SpeakerStats::from_pulses(&dist[..30]).as_ref());
    let strong = m.adaptation_for(Some(&stats));
    let moved = |a: &lipsurf_core::model::Adaptation| {
        let (x, y) = a.apply(2.2, 1.1);
        (x - 2.2).abs() + (y - 1.1).abs()
    };
    assert!(moved(&weak) < 0.5 * moved(&strong), "one run moved the map as much as a session");
    assert_eq!(m.adaptation_for(None), lipsurf_core::model::Adaptation::IDENTITY);
    // The live predictor's running statistics end on the same map as the whole file's.
    let mut live = m.live();
    for p in &dist {
        assert!(live.push(p).jaw.is_finite());
    }
    let a = live.adaptation().apply(2.2, 1.1);
    let b = strong.apply(2.2, 1.1);
    assert!((a.0 - b.0).abs() < 0.05 && (a.1 - b.1).abs() < 0.05, "live {a:?} vs file {b:?}");
    // And the file-level prediction uses that map.
    let analysis = lipsurf_core::Analysis {
        sample_rate_hz: 16_000,
        duration_s: t,
        segments: vec![],
        pulses: dist.clone(),
        frames: vec![],
    };
    assert_eq!(m.predict(&analysis), m.predict_pulses(&dist, &strong));
}
