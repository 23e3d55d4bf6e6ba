//! Analysis of arbitrary samples at arbitrary rates and settings, then the built-in
//! model's prediction and the default timeline: an error or finite output throughout.
//!
//! Bytes: rate selector, signal kind, settings, then the signal. Synthetic kinds (pulse
//! trains, tones with noise) reach the voiced paths that raw bytes rarely would; the
//! signal is at most 1.5 s so each input finishes quickly.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lipsurf_core::analysis::Analyzer;
use lipsurf_core::model::Model;
use lipsurf_core::timeline::{build_timeline, TimelineSettings};
use lipsurf_core::{AnalysisSettings, SpectrumDensity};
use lipsurf_fuzz::{check_analysis, check_params, Bytes};
use std::sync::OnceLock;

const RATES: [u32; 10] = [8_000, 11_025, 16_000, 22_050, 32_000, 44_100, 48_000, 96_000, 192_000, 10_000];

fn model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| Model::builtin().expect("built-in model"))
}

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes::new(data);
    let selector = b.u8();
    let rate =
        if (selector as usize) < RATES.len() * 24 { RATES[selector as usize % RATES.len()] } else { b.u32() };
    let kind = b.u8() % 4;
    let settings = if b.bool() {
        AnalysisSettings {
            min_f0_hz: b.f64_wild(30.0, 600.0),
            max_f0_hz: b.f64_wild(50.0, 1100.0),
            band_max_khz: b.f64_wild(0.0, 6.0),
            pre_emphasis: b.f64_wild(-0.5, 1.5),
            spectrum: if b.bool() { SpectrumDensity::Power } else { SpectrumDensity::Magnitude },
        }
    } else {
        AnalysisSettings::default()
    };
    let max_len = (rate.min(192_000) as usize * 3 / 2).max(1);
    let samples: Vec<f32> = match kind {
        // Raw 16-bit samples.
        0 => b.rest().chunks_exact(2).map(|c| i16::from_le_bytes([c[0], c[1]]) as f32 / 32_768.0).collect(),
        // Raw f32 bit patterns (NaN and inf included).
        1 => b.rest().chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect(),
        // A pulse train whose period, amplitude and noise the bytes choose, segment by segment.
        2 => {
            let mut out = Vec::new();
            let mut phase = 0.0f64;
            let mut noise = 0x1234_5678u32;
            while !b.is_empty() && out.len() < max_len {
                let f0_hz = b.f64_in(20.0, 1200.0);
                let amp = b.f64_in(0.0, 1.2) as f32;
                let noise_amp = b.f64_in(0.0, 0.5) as f32;
                let n = (b.u16() as usize % 8_000 + 1).min(max_len - out.len());
                for _ in 0..n {
                    phase += f0_hz / rate.max(1) as f64;
                    let pulse = if phase >= 1.0 {
                        phase -= phase.floor();
                        1.0
                    } else {
                        0.0
                    };
                    noise ^= noise << 13;
                    noise ^= noise >> 17;
                    noise ^= noise << 5;
                    let white = (noise as f32 / u32::MAX as f32) * 2.0 - 1.0;
                    out.push((amp * pulse + noise_amp * white).clamp(-1.0, 1.0));
                }
            }
            // A one-pole resonance so the pulses have a spectrum.
            let mut y = 0.0f32;
            for v in &mut out {
                y = 0.9 * y + *v;
                *v = (y * 0.1).clamp(-1.0, 1.0);
            }
            out
        }
        // A short pattern of bytes repeated: periodic signals of any shape.
        _ => {
            let pattern: Vec<f32> = b.rest().iter().map(|&v| (v as f32 - 128.0) / 128.0).collect();
            if pattern.is_empty() {
                Vec::new()
            } else {
                let n = max_len.min(pattern.len() * 400);
                (0..n).map(|i| pattern[i % pattern.len()]).collect()
            }
        }
    };
    let samples = &samples[..samples.len().min(max_len)];
    let Ok(mut analyzer) = Analyzer::new(settings) else { return };
    let Ok(analysis) = analyzer.analyze(samples, rate) else { return };
    check_analysis(&analysis);
    let params = model().predict(&analysis);
    assert_eq!(params.len(), analysis.pulses.len());
    check_params("prediction", &params);
    let timeline =
        build_timeline(&analysis, &params, &TimelineSettings::default()).expect("timeline of an analysis");
    check_params("frame", &timeline.frames.iter().map(|f| f.params).collect::<Vec<_>>());
});
