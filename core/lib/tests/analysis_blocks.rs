//! Long inputs analysed block by block (`lipsurf_core::stream`) against the whole-signal
//! analysis of the same samples, and the memory the blocks hold against the input's length.

use lipsurf_core::analysis::Analyzer;
use lipsurf_core::resample::Resampler;
use lipsurf_core::stream::BlockAnalysis;
use lipsurf_core::{wav, Analysis, AnalysisSettings};
use std::path::Path;

const RATE_HZ: u32 = 48_000;

/// `seconds` of real speech at 48 kHz: the ARCTIC clip repeated with a slow gain change,
/// a short pause between repetitions and, every fourth one, a 3 s sustained vowel (no
/// unvoiced frame for seconds: blocks must still cut somewhere), over faint noise.
fn long_speech(seconds: f64) -> Vec<f32> {
    let clip = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/real/arctic_a0007.wav");
    let clip = wav::read_wav_file(&clip).expect("fixture");
    let up = Resampler::new(clip.sample_rate_hz, RATE_HZ, 7_000.0).expect("resampler");
    let mut speech = Vec::new();
    up.process(&clip.samples, &mut speech);
    let n = (seconds * RATE_HZ as f64) as usize;
    let mut x = Vec::with_capacity(n);
    let mut noise = 12_345u32;
    let mut rep = 0;
    while x.len() < n {
        let gain = 0.6 + 0.4 * (rep as f32 * 0.7).sin();
        x.extend(speech.iter().map(|v| v * gain));
        if rep % 4 == 3 {
            let f0 = 110.0 + 10.0 * rep as f64 % 40.0;
            x.extend((0..3 * RATE_HZ as usize).map(|i| {
                let t = i as f64 / RATE_HZ as f64;
                let phase = (t * f0).fract();
                (0.3 * (-phase * 8.0).exp() * (2.0 * std::f64::consts::PI * 700.0 * t).sin()) as f32
            }));
        }
        x.extend(std::iter::repeat_n(0.0, RATE_HZ as usize / 4 + 37 * rep));
        rep += 1;
    }
    x.truncate(n);
    for v in &mut x {
        noise = noise.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        *v += ((noise >> 8) as f32 / (1u32 << 24) as f32 - 0.5) * 2e-4;
    }
    x
}

fn whole(samples: &[f32]) -> Analysis {
    let mut a = Analyzer::new(AnalysisSettings::default()).unwrap();
    a.set_whole_max_s(1e9).unwrap();
    a.analyze(samples, RATE_HZ).unwrap()
}

/// The blocked analysis fed in pieces of `piece` samples; also the cuts, the forced ones and
/// the most samples held at once.
fn blocked(samples: &[f32], block_s: f64, piece: usize) -> (Analysis, Vec<usize>, usize, usize) {
    let mut a = Analyzer::new(AnalysisSettings::default()).unwrap();
    a.set_whole_max_s(0.0).unwrap();
    a.set_block_s(block_s).unwrap();
    let mut b = BlockAnalysis::new(&mut a, RATE_HZ, samples.len()).unwrap();
    assert_eq!(b.passes(), 2);
    let mut held = 0;
    while b.wants_samples() {
        for p in samples.chunks(piece) {
            b.push(&mut a, p).unwrap();
            held = held.max(b.held_samples());
        }
    }
    let (cuts, forced) = (b.cuts().to_vec(), b.forced_cuts());
    (b.finish(&mut a).unwrap(), cuts, forced, held)
}

#[test]
fn blocks_reproduce_the_whole_signal_analysis() {
    let x = long_speech(150.0);
    let want = whole(&x);
    let (got, cuts, forced, _) = blocked(&x, 5.0, 10_007);
    assert!(cuts.len() >= 25, "{} cuts", cuts.len());
    assert_eq!(got.duration_s, want.duration_s);
    assert_eq!(got.frames.len(), want.frames.len());
    let (n_got, n_want) = (got.pulses.len() as f64, want.pulses.len() as f64);
    assert!((n_got - n_want).abs() <= 0.005 * n_want, "{n_got} pulses against {n_want}");
    // A cut inside voicing (forced) splits a voiced run, and the epochs of the second part
    // are anchored anew: pulses of such runs may differ. All others match to 1e-6; at cuts
    // without voiced candidates the blocks reproduce the whole analysis exactly.
    let voiced = |i: usize| want.frames.get(i).is_some_and(|f| f.f0_hz > 0.0);
    let forced_runs: Vec<(f64, f64)> = cuts
        .iter()
        .filter(|&&f| (f.saturating_sub(1)..f + 2).any(|i| want.frames[i].periodicity > 0.0))
        .map(|&f| {
            let (mut lo, mut hi) = (f, f);
            while lo > 0 && voiced(lo - 1) {
                lo -= 1;
            }
            while voiced(hi + 1) {
                hi += 1;
            }
            (lo as f64 * 0.01 - 0.05, (hi + 1) as f64 * 0.01 + 0.05)
        })
        .collect();
    assert_eq!(forced_runs.len(), forced, "forced cuts counted");
    let near_forced = |t: f64| forced_runs.iter().any(|&(lo, hi)| t >= lo && t <= hi);
    let mut compared = 0;
    for p in want.pulses.iter().filter(|p| !near_forced(p.t_s)) {
        let q = got
            .pulses
            .iter()
            .find(|q| (q.t_s - p.t_s).abs() < 1e-6)
            .unwrap_or_else(|| panic!("no blocked pulse at {} s", p.t_s));
        for (a, b) in [(p.period_s, q.period_s), (p.mean_khz, q.mean_khz), (p.variance_khz2, q.variance_khz2)]
        {
            assert!((a - b).abs() <= 1e-6, "pulse at {} s: {a} against {b}", p.t_s);
        }
        compared += 1;
    }
    assert!(compared as f64 > 0.75 * n_want, "only {compared} of {n_want} pulses away from forced cuts");
    // The pitch path passes through the cuts unchanged.
    assert_eq!(got.frames, want.frames);
    assert_eq!(got.segments, want.segments);
    if forced == 0 {
        assert_eq!(got, want, "no forced cut: the blocks must give the whole analysis exactly");
    }
}

#[test]
fn short_inputs_take_the_whole_signal_path() {
    let x = long_speech(8.0);
    let want = whole(&x);
    let mut a = Analyzer::new(AnalysisSettings::default()).unwrap();
    let mut b = BlockAnalysis::new(&mut a, RATE_HZ, x.len()).unwrap();
    assert_eq!(b.passes(), 1);
    for p in x.chunks(4_096) {
        b.push(&mut a, p).unwrap();
    }
    assert!(!b.wants_samples());
    assert_eq!(b.finish(&mut a).unwrap(), want);
}

#[test]
fn memory_held_does_not_grow_with_the_input() {
    let x = long_speech(120.0);
    let (_, _, _, held_short) = blocked(&x[..40 * RATE_HZ as usize], 4.0, 48_000);
    let (_, _, _, held_long) = blocked(&x, 4.0, 48_000);
    // Blocks of 4 s: about 5 s of signal at 10 and 5 kHz plus one piece at 48 kHz.
    assert!(held_long <= 300_000, "{held_long} samples held");
    assert!(
        held_long as f64 <= 1.1 * held_short as f64,
        "{held_long} against {held_short} for a third of the input"
    );
}

#[test]
fn feeding_mistakes_are_errors() {
    let x = long_speech(12.0);
    let mut a = Analyzer::new(AnalysisSettings::default()).unwrap();
    a.set_whole_max_s(0.0).unwrap();
    a.set_block_s(2.0).unwrap();
    let mut b = BlockAnalysis::new(&mut a, RATE_HZ, x.len()).unwrap();
    b.push(&mut a, &x[..1000]).unwrap();
    assert!(b.push(&mut a, &[f32::NAN]).unwrap_err().to_string().contains("sample 1000"));
    let b = BlockAnalysis::new(&mut a, RATE_HZ, x.len()).unwrap();
    assert!(b.finish(&mut a).is_err(), "finished before any sample");
    let mut b = BlockAnalysis::new(&mut a, RATE_HZ, 10).unwrap();
    assert!(b.push(&mut a, &[0.0; 11]).is_err(), "more samples than announced");
    assert!(BlockAnalysis::new(&mut a, 1_000, 10).is_err());
    assert!(BlockAnalysis::new(&mut a, RATE_HZ, 0).is_err());
    assert!(a.set_block_s(0.1).is_err() && a.set_whole_max_s(f64::NAN).is_err());
}
