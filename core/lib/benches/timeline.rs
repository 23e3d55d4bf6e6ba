//! Timeline and exports for 10 minutes of speech (target: both under 20 ms natively).
//!
//! The input is constructed to look like dialogue: utterances of 1–4 s with pauses of
//! 0.1–1.2 s, pulses at 90–220 Hz with jittery mouth values, unvoiced stretches and
//! /m/-like murmurs in the 10 ms acoustic frames so the closure detector works too.
//!
//! Each benchmark runs twice: as wall time (criterion's default) and as the thread's CPU
//! time, which is the "one core" figure the issue asks for and holds on a busy machine.
//!
//! Measured (CPU time, load average 1–2 on the 2-core machine): timeline 30 fps 10.8 ms
//! (22.1 ms before the robust hold kept its windows sorted as they slide), timeline +
//! rhubarb-json + csv 11.5 ms (23.9), timeline + lipsurf json with the 64 148 pulses
//! 20.3 ms (35.4), of which the JSON export alone is 9.9 ms.
//!
//! Then the exports wrote digits in place into spare capacity (JSON export 128.8M ->
//! 95.6M instructions, callgrind) and the robust hold's guides got a running median
//! (+0.1–0.3 ms). Measured old and new binaries alternately, load average 1.1–1.2:
//! timeline 30 fps 10.3–12.7 -> 10.9–11.7 ms, JSON export 9.4–12.6 -> 6.9–7.8 ms,
//! timeline + rhubarb-json + csv 12.2–14.9 -> 11.5–11.6 ms, timeline + lipsurf json
//! 20.7–22.4 -> 19.0–20.9 ms (at load 5.5–6: 22.4–25.6 -> 20.8–21.6).
//!
//! Then the closure detector read the frames once or twice instead of five times (block
//! maxima for the local peak, the hop from counts of the few distinct steps), the knots
//! were checked as they were built and no longer copied per span, the robust hold's four
//! weighted medians ran side by side, fast_exp lost its saturating conversion, and the
//! export writer checked its room once per key and number. Instructions (callgrind):
//! timeline 97.2M -> 92.6M, JSON export 94.2M -> 74.2M per call. The machine was busier
//! than before (the same old binary gave 24–32 ms for the last row); old and new
//! binaries alternately, CPU time, load 1–2: timeline + lipsurf json 23.8–32.2 -> 18.8–21.4
//! ms; at load 4–6: timeline 15.4–16.6 -> 10.9–13.7, JSON export 9.6–11.2 -> 6.4–8.1,
//! timeline + rhubarb-json + csv 16.0–16.8 -> 14.5–15.4, timeline + lipsurf json
//! 23.6–28.7 -> 20.5–21.2 ms. Outputs byte-identical throughout.

#[path = "support/cpu_time.rs"]
mod cpu_time;

use std::hint::black_box;

use criterion::measurement::Measurement;
use criterion::{criterion_group, criterion_main, Criterion};
use lipsurf_core::export::cues::CueSettings;
use lipsurf_core::export::{export, ExportFormat, ExportInput};
use lipsurf_core::timeline::{build_timeline, TimelineSettings};
use lipsurf_core::{AcousticFrame, Analysis, MouthParams, Pulse, Segment, SegmentKind};

const DURATION_S: f64 = 600.0;

/// Deterministic xorshift, to keep the bench free of extra crates.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn ten_minutes_of_dialogue() -> (Analysis, Vec<MouthParams>) {
    let table = [
        MouthParams::new(1.0, 0.15, 0.0, 0.0),
        MouthParams::new(0.0, -0.75, 1.0, 0.0),
        MouthParams::new(0.25, 0.75, -1.0, 1.0),
        MouthParams::new(0.5, -0.75, 0.75, 0.0),
        MouthParams::new(1.0, -0.75, 1.0, 0.0),
        MouthParams::new(0.5, 0.4, -0.25, 0.5),
    ];
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (mut segments, mut pulses, mut params) = (Vec::new(), Vec::new(), Vec::new());
    let mut t = 0.3;
    segments.push(Segment { start_s: 0.0, end_s: t, kind: SegmentKind::Silence });
    while t < DURATION_S - 5.0 {
        let end = t + 1.0 + 3.0 * rng.uniform();
        let f0 = 90.0 + 130.0 * rng.uniform();
        while t < end {
            // A syllable: 80–250 ms voiced, sometimes an unvoiced consonant after it.
            let v_end = (t + 0.08 + 0.17 * rng.uniform()).min(end);
            segments.push(Segment { start_s: t, end_s: v_end, kind: SegmentKind::Voiced });
            let pose = table[(rng.uniform() * table.len() as f64) as usize % table.len()].to_array();
            while t + 1.0 / f0 <= v_end {
                let jitter = |x: f32, r: &mut Rng| x + (0.1 * (r.uniform() - 0.5)) as f32;
                pulses.push(Pulse {
                    t_s: t,
                    period_s: 1.0 / f0,
                    f0_hz: f0,
                    mean_khz: 1.6,
                    variance_khz2: 1.2,
                });
                params.push(MouthParams::from_array(pose.map(|x| jitter(x, &mut rng))));
                t += 1.0 / f0;
            }
            t = v_end;
            if rng.uniform() < 0.3 && t < end {
                let u_end = (t + 0.04 + 0.08 * rng.uniform()).min(end);
                segments.push(Segment { start_s: t, end_s: u_end, kind: SegmentKind::Unvoiced });
                t = u_end;
            }
        }
        let pause = 0.1 + 1.1 * rng.uniform();
        segments.push(Segment { start_s: t, end_s: t + pause, kind: SegmentKind::Silence });
        t += pause;
    }
    segments.push(Segment { start_s: t, end_s: DURATION_S, kind: SegmentKind::Silence });
    let n = (DURATION_S / 0.01) as usize;
    let mut seg = 0;
    let frames = (0..n)
        .map(|i| {
            let t = (i as f64 + 0.5) * 0.01;
            while segments[seg].end_s <= t && seg + 1 < segments.len() {
                seg += 1;
            }
            let kind = segments[seg].kind;
            let murmur = kind == SegmentKind::Voiced && (i / 7) % 9 == 0;
            AcousticFrame {
                t_s: t,
                level_db: match kind {
                    SegmentKind::Voiced if murmur => -14.0,
                    SegmentKind::Voiced => -3.0 - 4.0 * rng.uniform(),
                    SegmentKind::Unvoiced => -22.0,
                    SegmentKind::Silence => -65.0,
                },
                periodicity: if kind == SegmentKind::Voiced { 0.9 } else { 0.2 },
                f0_hz: if kind == SegmentKind::Voiced { 150.0 } else { 0.0 },
                centroid_khz: if murmur { 0.3 } else { 0.9 + rng.uniform() },
                high_band_ratio: if murmur { 0.08 } else { 0.35 },
                kind,
            }
        })
        .collect();
    (Analysis { sample_rate_hz: 44_100, duration_s: DURATION_S, segments, pulses, frames }, params)
}

fn bench_wall(c: &mut Criterion) {
    bench(c, "10 min of speech");
}

fn bench_cpu(c: &mut Criterion<cpu_time::CpuTime>) {
    bench(c, "10 min of speech, cpu time");
}

fn bench<M: Measurement>(c: &mut Criterion<M>, group: &str) {
    let (analysis, params) = ten_minutes_of_dialogue();
    let settings = TimelineSettings::default();
    let timeline = build_timeline(&analysis, &params, &settings).unwrap();
    eprintln!(
        "10 min input: {} pulses, {} segments, {} acoustic frames -> {} frames, {} closures",
        analysis.pulses.len(),
        analysis.segments.len(),
        analysis.frames.len(),
        timeline.frames.len(),
        timeline.closures.len()
    );
    let cues = CueSettings { sound_file: "dialogue.wav".into(), ..CueSettings::default() };
    let input =
        ExportInput { analysis: &analysis, pulse_params: Some(&params), timeline: &timeline, cues: &cues };

    let mut g = c.benchmark_group(group);
    g.sample_size(20);
    g.bench_function("timeline 30 fps", |b| {
        b.iter(|| build_timeline(black_box(&analysis), &params, &settings))
    });
    for format in ExportFormat::ALL {
        g.bench_function(format!("export {}", format.name()), |b| {
            b.iter(|| export(format, black_box(&input)))
        });
    }
    g.bench_function("timeline + rhubarb-json + csv", |b| {
        b.iter(|| {
            let t = build_timeline(black_box(&analysis), &params, &settings).unwrap();
            let input =
                ExportInput { analysis: &analysis, pulse_params: Some(&params), timeline: &t, cues: &cues };
            (export(ExportFormat::RhubarbJson, &input), export(ExportFormat::Csv, &input))
        })
    });
    g.bench_function("timeline + lipsurf json (with 10 min of pulses)", |b| {
        b.iter(|| {
            let t = build_timeline(black_box(&analysis), &params, &settings).unwrap();
            let input =
                ExportInput { analysis: &analysis, pulse_params: Some(&params), timeline: &t, cues: &cues };
            export(ExportFormat::TimelineJson, &input)
        })
    });
    g.finish();
}

criterion_group!(wall, bench_wall);
criterion_group! {
    name = cpu;
    config = Criterion::default().with_measurement(cpu_time::CpuTime);
    targets = bench_cpu
}
criterion_main!(wall, cpu);
