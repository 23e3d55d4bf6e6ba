//! Smoothing removes jitter without visible lag: on sustained vowels with noisy
//! per-pulse values (Gaussian jitter plus outlier pulses, as where surface clusters
//! overlap), the RMS frame-to-frame change is at most 0.02 per parameter at 30 fps,
//! while a vowel change still reaches 90 % of its new value within 80 ms (at 30 fps,
//! and as drawn between frames at 12–120 fps), and short sounds stay visible.

mod timeline_support;

use lipsurf_core::timeline::{build_timeline, Timeline, TimelineSettings};
use lipsurf_core::MouthParams;
use timeline_support::*;

/// Per-pulse noise of the constructed track: σ = 0.06 on every parameter and 4 % of
/// pulses replaced by a random other training sound.
const NOISY: Noise = Noise { sd: 0.06, outliers: 0.04, seed: 7 };

fn timeline(builder: Builder, fps: f64) -> Timeline {
    let (analysis, params) = builder.build();
    build_timeline(&analysis, &params, &TimelineSettings { fps, ..TimelineSettings::default() }).unwrap()
}

/// RMS of frame-to-frame change per parameter over frames with `a <= t <= b`.
fn rms_change(t: &Timeline, a: f64, b: f64) -> [f64; 4] {
    let f: Vec<MouthParams> =
        t.frames.iter().filter(|f| f.t_s >= a && f.t_s <= b).map(|f| f.params).collect();
    let mut acc = [0.0f64; 4];
    for w in f.windows(2) {
        for (a, (x, y)) in acc.iter_mut().zip(w[1].to_array().into_iter().zip(w[0].to_array())) {
            *a += f64::from(x - y).powi(2);
        }
    }
    acc.map(|s| (s / (f.len() - 1) as f64).sqrt())
}

#[test]
fn sustained_vowels_do_not_jitter() {
    for (sound, name) in [(AA, "aa"), (EE, "ee"), (OO, "oo"), (O, "o"), (ZH, "zh")] {
        for (f0_hz, seed) in [(95.0, 3), (120.0, 5), (220.0, 11)] {
            let mut b = Builder::new(2.0, Noise { seed, ..NOISY });
            b.f0_hz = f0_hz;
            let t = timeline(b.voiced(0.3, 1.7, sound), 30.0);
            // Steady part: away from the lead-in and lead-out.
            let rms = rms_change(&t, 0.5, 1.5);
            println!(
                "{name} at {f0_hz} Hz: RMS frame-to-frame change {:.4} {:.4} {:.4} {:.4}",
                rms[0], rms[1], rms[2], rms[3]
            );
            for (p, r) in rms.iter().enumerate() {
                assert!(*r <= 0.02, "{name} at {f0_hz} Hz, parameter {p}: RMS change {r:.4} > 0.02");
            }
        }
    }
}

#[test]
fn the_gaussian_alone_also_keeps_held_vowels_steady() {
    // Without the hold filters (for example where moments shift while a sound holds),
    // the pulse median and the Gaussian by themselves still meet the limit on this input.
    let s = TimelineSettings { hold_s: 0.0, median_hold_s: 0.0, ..TimelineSettings::default() };
    for (sound, seed) in [(AA, 3), (EE, 4), (OO, 5), (O, 6)] {
        let (analysis, params) = Builder::new(2.0, Noise { seed, ..NOISY }).voiced(0.3, 1.7, sound).build();
        let t = build_timeline(&analysis, &params, &s).unwrap();
        let rms = rms_change(&t, 0.5, 1.5);
        assert!(rms.iter().all(|&r| r <= 0.02), "Gaussian alone: {rms:?}");
    }
}

#[test]
fn without_smoothing_the_same_input_does_jitter() {
    // The jitter test is not vacuous: the raw track is well above the limit.
    let (analysis, params) = Builder::new(2.0, NOISY).voiced(0.3, 1.7, AA).build();
    let raw = TimelineSettings {
        smoothing_s: 0.0,
        median_pulses: 1,
        hold_s: 0.0,
        median_hold_s: 0.0,
        ..TimelineSettings::default()
    };
    let t = build_timeline(&analysis, &params, &raw).unwrap();
    let rms = rms_change(&t, 0.5, 1.5);
    assert!(rms.iter().any(|&r| r > 0.03), "raw RMS change {rms:?}");
}

/// Time after `t_change` of the first frame that has covered 90 % of the change,
/// worst over the parameters that change by at least 0.4. The old and new values are
/// the track's own levels 0.15–0.3 s before and after the change, so a level offset
/// (outlier pulses pull the mean) does not count as lag.
fn reach_time_s(times: &[f64], track: &[[f32; 4]], t_change: f64) -> f64 {
    let level = |a: f64, b: f64, p: usize| {
        let v: Vec<f32> =
            times.iter().zip(track).filter(|(t, _)| **t >= a && **t <= b).map(|(_, x)| x[p]).collect();
        v.iter().sum::<f32>() / v.len() as f32
    };
    let mut worst: f64 = 0.0;
    for p in 0..4 {
        let (old, new) =
            (level(t_change - 0.3, t_change - 0.15, p), level(t_change + 0.15, t_change + 0.3, p));
        let delta = new - old;
        if delta.abs() < 0.4 {
            continue;
        }
        let reached = times
            .iter()
            .zip(track)
            .filter(|(t, _)| **t >= t_change - 0.1)
            .find(|(_, x)| (x[p] - old) / delta >= 0.9)
            .map_or(f64::INFINITY, |(t, _)| t - t_change);
        worst = worst.max(reached);
    }
    worst
}

/// Mean track over `runs` noise realisations (the step response under noise).
fn mean_track(
    from: MouthParams,
    to: MouthParams,
    change_s: f64,
    noise: Noise,
    runs: u64,
) -> (Vec<f64>, Vec<[f32; 4]>) {
    let mut mean: Vec<[f32; 4]> = Vec::new();
    let mut times = Vec::new();
    for k in 0..runs {
        let seed = noise.seed * 1000 + k;
        let b =
            Builder::new(2.0, Noise { seed, ..noise }).voiced(0.3, change_s, from).voiced(change_s, 1.7, to);
        let t = timeline(b, 30.0);
        if mean.is_empty() {
            mean = vec![[0.0; 4]; t.frames.len()];
            times = t.frames.iter().map(|f| f.t_s).collect();
        }
        for (m, f) in mean.iter_mut().zip(&t.frames) {
            for (a, x) in m.iter_mut().zip(f.params.to_array()) {
                *a += x / runs as f32;
            }
        }
    }
    (times, mean)
}

#[test]
fn a_vowel_change_reaches_ninety_percent_within_80_ms() {
    // Every ordered pair of Table 1 sounds, with the moments of the built-in model's
    // cluster centres: the closest pairs (ae/o 0.11, oo/ey 0.13 apart) are the hardest
    // for the hold filter, which must not mix them. Clean, and under noise as the mean
    // of eight noisy runs; the change on a frame time and between frame times.
    let sounds = [(AA, "aa"), (EE, "ee"), (OO, "oo"), (EY, "ey"), (AE, "ae"), (O, "o"), (Z, "z"), (ZH, "zh")];
    let (mut slowest_clean, mut slowest_noisy): (f64, f64) = (0.0, 0.0);
    for (from, a) in sounds {
        for (to, b) in sounds.iter().filter(|s| s.1 != a) {
            for (i, change_s) in [1.0, 1.013, 1.027].into_iter().enumerate() {
                let clean = mean_track(from, *to, change_s, CLEAN, 1);
                let r = reach_time_s(&clean.0, &clean.1, change_s);
                assert!(r <= 0.080, "{a}→{b} at {change_s} s: 90 % only after {:.0} ms", r * 1e3);
                slowest_clean = slowest_clean.max(r);
                let noisy = mean_track(from, *to, change_s, Noise { seed: 40 + i as u64, ..NOISY }, 8);
                let r = reach_time_s(&noisy.0, &noisy.1, change_s);
                assert!(r <= 0.080, "{a}→{b} at {change_s} s, noisy: 90 % only after {:.0} ms", r * 1e3);
                slowest_noisy = slowest_noisy.max(r);
            }
        }
    }
    println!(
        "56 vowel changes at 30 fps: 90 % after at most {:.0} ms clean, {:.0} ms noisy",
        slowest_clean * 1e3,
        slowest_noisy * 1e3
    );
}

/// Time after `t_change` at which the mouth as drawn between frames (linear
/// interpolation, [`Timeline::params_at`]) first covers 90 % of the change, worst over the
/// parameters that change by at least 0.4; levels as in [`reach_time_s`].
fn drawn_reach_time_s(t: &Timeline, t_change: f64) -> f64 {
    let times: Vec<f64> = (0..2000).map(|k| k as f64 * 1e-3).collect();
    let track: Vec<[f32; 4]> = times.iter().map(|&x| t.params_at(x).to_array()).collect();
    reach_time_s(&times, &track, t_change)
}

#[test]
fn a_vowel_change_reaches_ninety_percent_within_80_ms_at_every_frame_rate() {
    // As above at 12–120 fps, for the mouth as a renderer draws it between frames: at
    // 12 fps one frame lasts 83 ms, so a frame-held mouth cannot show any change within
    // 80 ms of it; drawn between frames it can. The robust hold's median passes the
    // change as it is, so the time is that of the Gaussian and the frame averaging.
    let sounds = [(AA, "aa"), (EE, "ee"), (OO, "oo"), (EY, "ey"), (AE, "ae"), (O, "o"), (Z, "z"), (ZH, "zh")];
    for fps in FRAME_RATES {
        let mut slowest: f64 = 0.0;
        for (from, a) in sounds {
            for (to, b) in sounds.iter().filter(|s| s.1 != a) {
                for change_s in [1.0, 1.013, 1.027] {
                    let build = |noise: Noise| {
                        let b =
                            Builder::new(2.0, noise).voiced(0.3, change_s, from).voiced(change_s, 1.7, *to);
                        timeline(b, fps)
                    };
                    let r = drawn_reach_time_s(&build(CLEAN), change_s);
                    assert!(r <= 0.080, "{fps} fps, {a}→{b} at {change_s} s: 90 % after {:.0} ms", r * 1e3);
                    slowest = slowest.max(r);
                }
            }
        }
        println!("{fps} fps: 56 vowel changes drawn at 90 % after at most {:.0} ms", slowest * 1e3);
    }
}

/// How far (0–1) a sound held for `duration_s` between two stretches of another sound
/// gets towards its own pose: the worst over the parameters that differ by at least 0.4.
fn short_sound_reach(from: MouthParams, to: MouthParams, duration_s: f64, fps: f64) -> f64 {
    let b = Builder::new(2.0, CLEAN).voiced(0.3, 1.0, from).voiced(1.0, 1.0 + duration_s, to).voiced(
        1.0 + duration_s,
        1.7,
        from,
    );
    let t = timeline(b, fps);
    let (a, z) = (from.to_array(), to.to_array());
    (0..4)
        .filter(|&p| (z[p] - a[p]).abs() >= 0.4)
        .map(|p| {
            t.frames
                .iter()
                .filter(|f| f.t_s >= 0.95 && f.t_s <= 1.05 + duration_s)
                .map(|f| f64::from((f.params.to_array()[p] - a[p]) / (z[p] - a[p])))
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn short_sounds_stay_visible() {
    // The robust hold's median drops runs that hold less than half its window, so it must
    // tell a short sound from a held sound's wander by the moments: a sound of 150 ms
    // between neighbours whose cluster centres lie 0.17 or more apart (all but the four
    // closest pairs of the built-in model) still reaches 90 % of its pose, and every
    // sound of 200 ms reaches 80 %. The closest pairs (ae/o 0.11, oo/ey 0.13 apart) are
    // as close as a real held vowel's moments wander, and may lose a 150 ms sound.
    let sounds = [AA, EE, OO, EY, AE, O, Z, ZH];
    for fps in FRAME_RATES {
        let (mut worst_150, mut worst_200): (f64, f64) = (1.0, 1.0);
        for from in sounds {
            for to in sounds.iter().copied().filter(|s| *s != from) {
                let (m, n) = (moments_of(from), moments_of(to));
                let apart = ((m.0 - n.0).powi(2) + (m.1 - n.1).powi(2)).sqrt();
                let r200 = short_sound_reach(from, to, 0.2, fps);
                assert!(r200 >= 0.8, "{fps} fps: 200 ms {to:?} between {from:?} reaches {r200:.2}");
                worst_200 = worst_200.min(r200);
                if apart >= 0.17 {
                    let r150 = short_sound_reach(from, to, 0.15, fps);
                    assert!(r150 >= 0.9, "{fps} fps: 150 ms {to:?} between {from:?} reaches {r150:.2}");
                    worst_150 = worst_150.min(r150);
                }
            }
        }
        println!(
            "{fps} fps: short sounds reach at least {:.0} % (150 ms, neighbours >= 0.17 apart), {:.0} % (200 ms)",
            worst_150 * 100.0,
            worst_200 * 100.0
        );
    }
}

#[test]
fn zero_phase_a_change_is_centred_on_its_time() {
    // Zero phase: halfway through the change exactly at the change, at every frame rate.
    for fps in FRAME_RATES {
        let (analysis, params) = Builder::new(2.0, CLEAN).voiced(0.3, 1.0, AA).voiced(1.0, 1.7, EE).build();
        let s = TimelineSettings { fps, ..TimelineSettings::default() };
        let t = build_timeline(&analysis, &params, &s).unwrap();
        let jaw = |x: f64| t.params_at(x).jaw;
        let half = jaw(1.0);
        assert!((half - 0.5).abs() < 0.12, "{fps} fps: jaw {half} at the change");
        // Symmetric about the change.
        for d in [0.02, 0.04, 0.06] {
            let (before, after) = (jaw(1.0 - d), jaw(1.0 + d));
            assert!((before - 1.0 + after).abs() < 0.12, "{fps} fps ±{d}: {before} / {after}");
        }
    }
}
