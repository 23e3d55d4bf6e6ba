//! Analysis speed, native, one core: a 10-minute 44.1 kHz file through WAV read, resampling,
//! pitch, pulses and moments (issue 2's target: ≥ 2000× real time, under 0.3 s).
//!
//! The input is the committed real-speech clip (CMU ARCTIC), raised to 44.1 kHz and repeated
//! to ten minutes, so pauses and voicing are those of real speech.

use criterion::{Criterion, Throughput};
use lipsurf_core::analysis::Analyzer;
use lipsurf_core::resample::Resampler;
use lipsurf_core::{wav, AnalysisSettings};
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

const RATE_HZ: u32 = 44_100;

fn speech_wav(seconds: usize) -> Vec<u8> {
    let clip = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/real/arctic_a0007.wav");
    let clip = wav::read_wav_file(&clip).expect("fixture");
    let up = Resampler::new(clip.sample_rate_hz, RATE_HZ, 7_000.0).expect("resampler");
    let mut x = Vec::new();
    up.process(&clip.samples, &mut x);
    let n = seconds * RATE_HZ as usize;
    let long: Vec<f32> = x.iter().copied().cycle().take(n).collect();
    wav::encode_wav_i16(&long, RATE_HZ)
}

/// Read and analyse `bytes` once with `analyzer`; returns the pulse count.
fn run(analyzer: &mut Analyzer, bytes: &[u8]) -> usize {
    let audio = wav::decode_wav(bytes).expect("wav");
    analyzer.analyze(&audio.samples, audio.sample_rate_hz).expect("analysis").pulses.len()
}

fn main() {
    let mut c =
        Criterion::default().configure_from_args().sample_size(10).measurement_time(Duration::from_secs(8));
    let ten_min = speech_wav(600);
    let mut analyzer = Analyzer::new(AnalysisSettings::default()).expect("analyzer");
    let mut group = c.benchmark_group("analysis");
    group.throughput(Throughput::Elements(600 * RATE_HZ as u64));
    group.bench_function("10 min 44.1 kHz: wav read + resample + pitch + moments", |b| {
        b.iter(|| black_box(run(&mut analyzer, black_box(&ten_min))))
    });
    group.finish();
    c.final_summary();

    // The figure the issue asks for: best and median of seven runs, with the machine's load
    // beside them (the machine is shared; the best run is the one least disturbed).
    let mut times = Vec::new();
    let mut pulses = 0;
    for _ in 0..7 {
        let t = Instant::now();
        pulses = run(&mut analyzer, &ten_min);
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let (best, median) = (times[0], times[times.len() / 2]);
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "FIGURE analysis native: 600 s of 44.1 kHz speech in {:.1} ms = {:.0}x real time ({pulses} pulses), \
         best of 7; median {:.1} ms = {:.0}x; load average {}",
        best * 1e3,
        600.0 / best,
        median * 1e3,
        600.0 / median,
        load.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    );
}
