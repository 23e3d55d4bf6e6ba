//! `lipsurf analyze IN.wav`: the analysis contract as JSON, and — through the model and
//! the animation timeline — mouth frames in the formats animation pipelines read.
//!
//! ```text
//! lipsurf analyze IN.wav [--out FILE] [--fps 30]
//!     [--format json|csv|rhubarb-tsv|rhubarb-json|rhubarb-xml|dat]
//!     [--closed 1.20-1.28,2.05-2.11] [--model MODEL.json] [--settings TIMELINE.json]
//!     [--no-detect-closures] [--extended-shapes GHX] [--preston-blair]
//!     [--whole-max-s 1200] [--progress]
//! ```
//!
//! Inputs longer than `--whole-max-s` seconds are streamed from disk and analysed in blocks
//! (memory independent of their length); `--progress` prints percent done on stderr (it is
//! shown anyway when stderr is a terminal).
//!
//! `json` (the default) is the lipsurf-timeline document: format, version,
//! sample_rate_hz, duration_s, segments, pulses (each with its jaw, flare, edges and
//! corners), then fps, frames and closures.
//!
//! The contract's segments and pulses come from the analysis with its default settings
//! (the moment space of the paper: 0–4 kHz with pre-emphasis). A model may have been
//! trained with other analysis settings (the built-in one uses a narrower band); then
//! the file is analysed a second time with the model's settings, that analysis drives
//! the mouth (predictions, timeline, closures), and each contract pulse carries the
//! model's values interpolated at its centre.

use crate::args::{Args, CliError};
use crate::classify_cmd::load_model;
use lipsurf_core::analysis::Analyzer;
use lipsurf_core::export::cues::{CueSettings, ExtendedShapes};
use lipsurf_core::export::{export, ExportFormat, ExportInput};
use lipsurf_core::stream::{BlockAnalysis, DEFAULT_WHOLE_MAX_S, READ_BLOCK};
use lipsurf_core::timeline::{build_timeline, parse_time_ranges, TimelineSettings, MAX_FPS, MIN_FPS};
use lipsurf_core::{wav, Analysis, AnalysisSettings, MouthParams, Pulse};
use std::path::Path;

const VALUE_FLAGS: [&str; 8] =
    ["out", "fps", "format", "closed", "model", "settings", "extended-shapes", "whole-max-s"];
const SWITCH_FLAGS: [&str; 3] = ["no-detect-closures", "preston-blair", "progress"];

pub fn run(raw: &[String]) -> Result<(), CliError> {
    let args = Args::parse(raw, &VALUE_FLAGS, &SWITCH_FLAGS)?;
    let text = document(&args)?;
    write_output(args.value("out"), text.trim_end())
}

/// The export document `analyze` would write for these arguments; `lipsurf render IN.wav`
/// uses it to turn a voice into frames through exactly the same pipeline.
pub fn document_from(raw: &[String]) -> Result<String, CliError> {
    document(&Args::parse(raw, &VALUE_FLAGS, &SWITCH_FLAGS)?)
}

fn document(args: &Args) -> Result<String, CliError> {
    let [input] = args.positionals.as_slice() else {
        return Err(CliError::Usage("analyze takes exactly one input file".into()));
    };
    let format: ExportFormat = args
        .value("format")
        .unwrap_or("json")
        .parse()
        .map_err(|e: lipsurf_core::Error| CliError::Usage(e.to_string()))?;
    let settings = timeline_settings(args)?;
    let cues = CueSettings {
        extended: match args.value("extended-shapes") {
            Some(letters) => ExtendedShapes::parse(letters).map_err(|e| CliError::Usage(e.to_string()))?,
            None => ExtendedShapes::default(),
        },
        preston_blair: args.switch("preston-blair"),
        // Rhubarb records the recording's full path.
        sound_file: std::fs::canonicalize(input).map_or_else(|_| input.clone(), |p| p.display().to_string()),
    };
    let model = load_model(args.value("model"))?;

    let whole_max_s: f64 = args.number("whole-max-s", DEFAULT_WHOLE_MAX_S)?;
    let mut progress = Progress::new(input, args.switch("progress"));
    let own_settings = model.analysis_settings() != &AnalysisSettings::default();
    progress.parts = if own_settings { 2 } else { 1 };
    let path = Path::new(input);
    let contract = analyze_file(path, &AnalysisSettings::default(), whole_max_s, &mut progress)?;
    let (driving, driving_params, contract_params) = if !own_settings {
        let params = model.predict(&contract);
        (None, params.clone(), params)
    } else {
        progress.part = 1;
        let own = analyze_file(path, model.analysis_settings(), whole_max_s, &mut progress)?;
        let params = model.predict(&own);
        let at_contract_pulses = values_at(&own.pulses, &params, &contract.pulses);
        (Some(own), params, at_contract_pulses)
    };
    progress.done();
    let timeline = build_timeline(driving.as_ref().unwrap_or(&contract), &driving_params, &settings)?;
    let input = ExportInput {
        analysis: &contract,
        pulse_params: Some(&contract_params),
        timeline: &timeline,
        cues: &cues,
    };
    Ok(export(format, &input)?)
}

/// Analyse the WAV file at `path`. Files longer than `whole_max_s` are read from disk a
/// block at a time, twice (see `lipsurf_core::stream`), so memory does not grow with their
/// length; shorter ones are read and analysed whole, as `Analyzer::analyze` does.
fn analyze_file(
    path: &Path,
    settings: &AnalysisSettings,
    whole_max_s: f64,
    progress: &mut Progress,
) -> Result<Analysis, CliError> {
    let mut analyzer = Analyzer::new(settings.clone())?;
    analyzer.set_whole_max_s(whole_max_s).map_err(|e| CliError::Usage(format!("--whole-max-s: {e}")))?;
    let mut reader = wav::WavReader::open(path)?;
    let mut blocks = BlockAnalysis::new(&mut analyzer, reader.sample_rate_hz(), reader.frames())?;
    let mut block = Vec::new();
    while blocks.wants_samples() {
        reader.rewind()?;
        loop {
            reader.read(&mut block, READ_BLOCK)?;
            if block.is_empty() {
                break;
            }
            blocks.push(&mut analyzer, &block)?;
            progress.show(blocks.fraction_done());
        }
    }
    Ok(blocks.finish(&mut analyzer)?)
}

/// Percent done on stderr, when it is a terminal or `--progress` asks for it.
struct Progress {
    label: String,
    on: bool,
    shown: Option<u32>,
    /// Analyses this run makes, and which one is running.
    parts: u32,
    part: u32,
}

impl Progress {
    fn new(input: &str, asked: bool) -> Progress {
        use std::io::IsTerminal;
        let on = asked || std::io::stderr().is_terminal();
        Progress { label: input.to_string(), on, shown: None, parts: 1, part: 0 }
    }

    fn show(&mut self, fraction: f64) {
        let percent = ((self.part as f64 + fraction.clamp(0.0, 1.0)) / self.parts as f64 * 100.0) as u32;
        if self.on && self.shown != Some(percent) {
            eprint!("\ranalysing {}: {percent:3} %", self.label);
            self.shown = Some(percent);
        }
    }

    fn done(&mut self) {
        if self.on && self.shown.is_some() {
            self.show(1.0);
            eprintln!();
        }
    }
}

/// The per-pulse values `params` of `pulses`, linearly interpolated at the centres of
/// `targets` (held beyond the first and last pulse; closed where there are no pulses).
fn values_at(pulses: &[Pulse], params: &[MouthParams], targets: &[Pulse]) -> Vec<MouthParams> {
    let centre = |p: &Pulse| p.t_s + 0.5 * p.period_s;
    targets
        .iter()
        .map(|t| {
            let c = centre(t);
            let i = pulses.partition_point(|p| centre(p) <= c);
            match (i.checked_sub(1), pulses.get(i)) {
                (Some(a), Some(b)) => {
                    let (ca, cb) = (centre(&pulses[a]), centre(b));
                    let f = if cb > ca { ((c - ca) / (cb - ca)) as f32 } else { 0.0 };
                    let (pa, pb) = (params[a].to_array(), params[i].to_array());
                    MouthParams::from_array(std::array::from_fn(|k| pa[k] + (pb[k] - pa[k]) * f))
                }
                (Some(a), None) => params[a],
                (None, Some(_)) => params[0],
                (None, None) => MouthParams::CLOSED,
            }
        })
        .collect()
}

/// Timeline settings: `--settings FILE` (a JSON object with any subset of the fields)
/// or the defaults, then `--fps`, `--closed` and `--no-detect-closures` on top.
fn timeline_settings(args: &Args) -> Result<TimelineSettings, CliError> {
    let mut s = match args.value("settings") {
        None => TimelineSettings::default(),
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| CliError::Failed(format!("cannot read {path}: {e}")))?;
            serde_json::from_str(&text).map_err(|e| CliError::Failed(format!("{path}: {e}")))?
        }
    };
    if args.value("fps").is_some() {
        let fps: f64 = args.number("fps", s.fps)?;
        if !(MIN_FPS..=MAX_FPS).contains(&fps) {
            return Err(CliError::Usage(format!("--fps must be between {MIN_FPS} and {MAX_FPS}, got {fps}")));
        }
        s.fps = fps;
    }
    for spec in args.values("closed") {
        s.closed.extend(parse_time_ranges(spec).map_err(|e| CliError::Usage(format!("--closed: {e}")))?);
    }
    if args.switch("no-detect-closures") {
        s.detect_closures = false;
    }
    s.validate()?;
    Ok(s)
}

/// Write `text` to `--out` or stdout.
pub fn write_output(out: Option<&str>, text: &str) -> Result<(), CliError> {
    match out {
        Some(path) => std::fs::write(path, format!("{text}\n"))
            .map_err(|e| CliError::Failed(format!("cannot write {path}: {e}"))),
        None => {
            use std::io::Write;
            let mut stdout = std::io::stdout().lock();
            // A closed pipe (`| head`) is not an error worth a panic.
            let _ = writeln!(stdout, "{text}").and_then(|_| stdout.flush());
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn fixture(name: &str) -> String {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests/fixtures")
            .join(name)
            .display()
            .to_string()
    }

    /// Run `analyze` with `extra` arguments into a scratch file and return its text.
    fn analyze(input: &str, extra: &[&str]) -> Result<String, CliError> {
        let out = std::env::temp_dir().join(format!(
            "lipsurf-analyze-{}-{}.out",
            std::process::id(),
            extra.join("_").replace(['/', ' '], "")
        ));
        let mut raw: Vec<String> = vec![input.to_string(), "--out".into(), out.display().to_string()];
        raw.extend(extra.iter().map(|s| s.to_string()));
        run(&raw)?;
        let text = std::fs::read_to_string(&out).unwrap();
        std::fs::remove_file(out).ok();
        Ok(text)
    }

    #[test]
    fn json_adds_mouth_values_and_frames_to_the_contract() {
        let text = analyze(&fixture("real/arctic_a0007.wav"), &["--fps", "24"]).unwrap();
        let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(doc["format"], "lipsurf-timeline");
        assert_eq!(doc["fps"], 24);
        let pulse = &doc["pulses"][0];
        for key in
            ["t_s", "period_s", "f0_hz", "mean_khz", "variance_khz2", "jaw", "flare", "edges", "corners"]
        {
            assert!(pulse[key].is_number(), "pulse field {key}");
        }
        let frames = doc["frames"].as_array().unwrap();
        assert!(frames.len() >= 96, "4 s at 24 fps");
        assert!((frames[1]["t_s"].as_f64().unwrap() - 1.0 / 24.0).abs() < 1e-6);
        // Real speech opens the mouth.
        let widest = frames.iter().map(|f| f["jaw"].as_f64().unwrap()).fold(0.0, f64::max);
        assert!(widest > 0.3, "jaw never opens: {widest}");
    }

    #[test]
    fn every_format_is_written_and_markers_close_the_mouth() {
        let input = fixture("real/arctic_a0007.wav");
        let tsv = analyze(&input, &["--format", "rhubarb-tsv", "--closed", "1.20-1.28"]).unwrap();
        let rows: Vec<(f64, &str)> = tsv
            .lines()
            .map(|l| {
                let (t, s) = l.split_once('\t').unwrap();
                (t.parse().unwrap(), s)
            })
            .collect();
        assert_eq!(rows[0].0, 0.0);
        assert_eq!(rows.last().unwrap().1, "X");
        let at = |t: f64| rows.iter().rev().find(|r| r.0 <= t).unwrap().1;
        assert_eq!(at(1.24), "A", "the marker closes the lips");
        for (format, starts_with) in [
            ("csv", "t_s,jaw,flare,edges,corners\n"),
            ("rhubarb-json", "{\n  \"metadata\": {\n    \"soundFile\": "),
            ("rhubarb-xml", "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<rhubarbResult>"),
            ("dat", "MohoSwitch1\n1 "),
        ] {
            let text = analyze(&input, &["--format", format, "--fps", "30"]).unwrap();
            assert!(text.starts_with(starts_with), "{format}: {}", &text[..text.len().min(80)]);
        }
        let blair = analyze(&input, &["--format", "dat", "--preston-blair"]).unwrap();
        assert!(blair.lines().last().unwrap().ends_with(" rest"));
    }

    #[test]
    fn values_are_interpolated_at_other_pulses() {
        let pulse = |t_s: f64| Pulse { t_s, period_s: 0.01, f0_hz: 100.0, mean_khz: 1.0, variance_khz2: 1.0 };
        let pulses = [pulse(0.0), pulse(0.1)];
        let params = [MouthParams::new(0.0, 0.0, 0.0, 0.0), MouthParams::new(1.0, -1.0, 0.5, 0.0)];
        let got = values_at(&pulses, &params, &[pulse(0.05), pulse(-1.0), pulse(9.0)]);
        assert!((got[0].jaw - 0.5).abs() < 1e-6 && (got[0].flare + 0.5).abs() < 1e-6);
        assert_eq!(got[1], params[0]);
        assert_eq!(got[2], params[1]);
        assert_eq!(values_at(&[], &[], &[pulse(0.0)]), vec![MouthParams::CLOSED]);
    }

    #[test]
    fn bad_options_are_usage_errors() {
        let input = fixture("real/arctic_a0007.wav");
        for extra in [
            &["--format", "mp4"][..],
            &["--fps", "240"],
            &["--fps", "fast"],
            &["--closed", "1.3-1.2"],
            &["--closed", "soon"],
            &["--extended-shapes", "Q"],
        ] {
            match analyze(&input, extra) {
                Err(CliError::Usage(m)) => assert!(!m.is_empty()),
                other => panic!("{extra:?}: expected a usage error, got {other:?}"),
            }
        }
        assert!(matches!(analyze(&input, &["--model", "/nonexistent/model.json"]), Err(CliError::Failed(_))));
    }
}
