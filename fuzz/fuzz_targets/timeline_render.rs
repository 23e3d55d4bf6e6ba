//! Timeline building, every export and the renderer on arbitrary parameters: an analysis
//! of up to 60 s with arbitrary segments and pulses (NaN and inf included), arbitrary
//! mouth values and settings. `build_timeline` refuses with a message or gives finite
//! frames within the parameter ranges; every export writes; the renderer draws any
//! values (NaN included) at any accepted size without panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lipsurf_core::export::cues::CueSettings;
use lipsurf_core::export::{export, ExportFormat, ExportInput};
use lipsurf_core::render::{MouthRenderer, MouthStyle};
use lipsurf_core::timeline::{build_timeline, TimeRange, TimelineSettings, PARAM_RANGES};
use lipsurf_core::{Analysis, Pulse, Segment, SegmentKind};
use lipsurf_fuzz::Bytes;

const KINDS: [SegmentKind; 3] = [SegmentKind::Silence, SegmentKind::Voiced, SegmentKind::Unvoiced];

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes::new(data);
    let duration_s = b.f64_wild(0.0, 60.0);
    let mut segments = Vec::new();
    let mut t = 0.0;
    for _ in 0..b.u8() % 32 {
        // Mostly a tiling of the file; sometimes overlapping or out of order.
        let (start_s, end_s) = if b.u8() < 230 {
            let end = t + b.f64_in(0.0, 3.0);
            (std::mem::replace(&mut t, end), end)
        } else {
            (b.f64_wild(-1.0, 61.0), b.f64_wild(-1.0, 61.0))
        };
        segments.push(Segment { start_s, end_s, kind: KINDS[b.u8() as usize % 3] });
    }
    let mut pulses = Vec::new();
    let mut params = Vec::new();
    let mut t = b.f64_in(0.0, 5.0);
    for _ in 0..b.u16() % 2000 {
        let period_s = if b.u8() < 240 { b.f64_in(0.001, 0.03) } else { b.f64_wild(-1.0, 5.0) };
        let t_s = if b.u8() < 240 { t } else { b.f64_wild(-1.0, 61.0) };
        t += period_s.abs().min(1.0);
        pulses.push(Pulse {
            t_s,
            period_s,
            f0_hz: 1.0 / period_s,
            mean_khz: b.f64_wild(0.5, 3.0),
            variance_khz2: b.f64_wild(0.3, 2.0),
        });
        params.push(b.params_wild());
    }
    let analysis = Analysis { sample_rate_hz: 16_000, duration_s, segments, pulses, frames: Vec::new() };
    let mut settings = TimelineSettings::default();
    if b.bool() {
        settings.fps = b.f64_wild(10.0, 125.0);
        settings.smoothing_s = b.f64_wild(0.0, 0.6);
        settings.median_pulses = b.u8() as usize % 40;
        settings.hold_s = b.f64_wild(0.0, 1.2);
        settings.hold_guide = b.f64_wild(0.0, 11.0);
        settings.short_silence_s = b.f64_wild(0.0, 11.0);
        settings.lead_s = b.f64_wild(0.0, 2.2);
        settings.close_ramp_s = b.f64_wild(0.0, 2.2);
        settings.neutral = b.params_wild();
        settings.unvoiced = b.params_wild();
        settings.unvoiced_strength = b.f32_wild(0.0, 1.1);
        settings.unvoiced_ramp_s = b.f64_wild(0.0, 2.2);
        settings.max_pulse_gap_s = b.f64_wild(0.0, 1.1);
        settings.min_speech_s = b.f64_wild(0.0, 1.1);
        settings.detect_closures = b.bool();
        settings.closure_ramp_s = b.f64_wild(0.0, 1.1);
        for _ in 0..b.u8() % 6 {
            let start_s = b.f64_wild(-1.0, 61.0);
            let end_s = start_s + b.f64_wild(-0.1, 2.0);
            settings.closed.push(TimeRange { start_s, end_s });
        }
    }
    let size_px = 16 + b.u8() as u32 % 49;
    let sheet_fps = b.bool();
    if let Ok(timeline) = build_timeline(&analysis, &params, &settings) {
        assert!(timeline.frames.len() as f64 >= duration_s * timeline.fps - 1.0);
        for (k, f) in timeline.frames.iter().enumerate() {
            let v = f.params.to_array();
            for (i, x) in v.iter().enumerate() {
                let (lo, hi) = PARAM_RANGES[i];
                assert!(x.is_finite() && *x >= lo && *x <= hi, "frame {k}: {v:?}");
            }
            assert!(f.t_s.is_finite() && (0.0..=1.0).contains(&f.closure), "frame {k}: {f:?}");
        }
        let cues = CueSettings::default();
        let input = ExportInput {
            analysis: &analysis,
            pulse_params: Some(&params),
            timeline: &timeline,
            cues: &cues,
        };
        for format in ExportFormat::ALL {
            // The analysis may hold NaN moments (the timeline skips them); JSON refuses them.
            if let Ok(text) = export(format, &input) {
                assert!(!text.contains("NaN") && !text.contains("nan"), "{format:?} wrote a non-number");
            }
        }
        if sheet_fps && timeline.frames.len() <= 64 {
            let mut renderer = MouthRenderer::new(size_px, MouthStyle::default()).expect("renderer");
            for f in &timeline.frames {
                renderer.render(f.params);
            }
        }
    }
    // The renderer on raw values, NaN and inf included.
    let mut renderer = MouthRenderer::new(size_px, MouthStyle::default()).expect("renderer");
    for _ in 0..4 {
        let p = b.params_wild();
        let pixels = renderer.render(p);
        assert_eq!(pixels.len(), (size_px * size_px * 4) as usize);
        let c = renderer.curves();
        assert!(c.half_width().is_finite() && c.chin_y().is_finite(), "curves of {p:?}");
    }
    // A style from the remaining bytes.
    if let Ok(text) = std::str::from_utf8(b.rest()) {
        if let Ok(style) = MouthStyle::from_json(text) {
            if let Ok(mut r) = MouthRenderer::new(size_px, style) {
                r.render(lipsurf_core::MouthParams::new(1.0, 0.15, 0.0, 0.0));
            }
        }
    }
});
