//! `lipsurf train --out MODEL.json aa=A1.wav aa=A2.wav ee=E.wav …`: build a speaker model
//! from labelled takes and print the trainer's report.
//!
//! A take is `SOUND=FILE`, or `SPEAKER:SOUND=FILE` to pool several speakers (each is
//! normalised by its own moment statistics; this is how the built-in model is made).

use crate::args::{Args, CliError};
use lipsurf_core::model::{AdaptationMode, AdaptationSettings, Sound};
use lipsurf_core::train::{analyse_take, build_model, Take, TrainSettings};
use lipsurf_core::wav::read_wav_file;
use lipsurf_core::{analysis::Analyzer, AnalysisSettings, SpectrumDensity};
use std::path::Path;

const USAGE: &str = "lipsurf train --out MODEL.json [--name NAME] [--adaptation none|shift|shift-scale]
      [--pre-emphasis P] [--band-khz B] [--spectrum power|magnitude] [--max-points N] [--method TEXT] [--note TEXT]...
      [SPEAKER:]SOUND=FILE.wav ...      (sounds: aa ee oo ey ae o z zh)";

pub fn run(raw: &[String]) -> Result<(), CliError> {
    let args = Args::parse(
        raw,
        &[
            "out",
            "name",
            "adaptation",
            "pre-emphasis",
            "band-khz",
            "spectrum",
            "max-points",
            "method",
            "note",
        ],
        &["quiet"],
    )?;
    let out = args.value("out").ok_or_else(|| CliError::Usage(format!("train needs --out\n{USAGE}")))?;
    if args.positionals.is_empty() {
        return Err(CliError::Usage(format!("train needs takes (SOUND=FILE.wav)\n{USAGE}")));
    }
    let defaults = TrainSettings::default().analysis;
    let spectrum = match args.value("spectrum") {
        None => defaults.spectrum,
        Some("power") => SpectrumDensity::Power,
        Some("magnitude") => SpectrumDensity::Magnitude,
        Some(other) => {
            return Err(CliError::Usage(format!("--spectrum: '{other}' is not power or magnitude")))
        }
    };
    let analysis = AnalysisSettings {
        pre_emphasis: args.number("pre-emphasis", defaults.pre_emphasis)?,
        band_max_khz: args.number("band-khz", defaults.band_max_khz)?,
        spectrum,
        ..defaults
    };
    let adaptation = match args.value("adaptation").unwrap_or("none") {
        "none" => AdaptationSettings::none(),
        "shift" => AdaptationSettings { mode: AdaptationMode::Shift, ..Default::default() },
        "shift-scale" => AdaptationSettings::default(),
        other => {
            return Err(CliError::Usage(format!("--adaptation: '{other}' is not none, shift or shift-scale")))
        }
    };
    let mut settings = TrainSettings {
        analysis,
        adaptation,
        max_points_per_sound: args.number("max-points", TrainSettings::default().max_points_per_sound)?,
        name: args.value("name").unwrap_or("trained").to_string(),
        notes: args.values("note").to_vec(),
        ..TrainSettings::default()
    };
    if let Some(m) = args.value("method") {
        settings.method = m.to_string();
    }

    let mut analyzer = Analyzer::new(settings.analysis.clone())?;
    let mut analysed = Vec::with_capacity(args.positionals.len());
    for spec in &args.positionals {
        let (speaker, sound, file) = parse_take(spec)?;
        let audio = read_wav_file(Path::new(file)).map_err(|e| CliError::Failed(format!("{file}: {e}")))?;
        let take = Take {
            sound,
            samples: audio.samples,
            sample_rate_hz: audio.sample_rate_hz,
            source: file.to_string(),
            speaker: speaker.to_string(),
        };
        analysed.push(analyse_take(&mut analyzer, &take));
    }
    let (model, report) = build_model(&analysed, &settings)?;
    std::fs::write(out, model.to_json()).map_err(|e| CliError::Failed(format!("cannot write {out}: {e}")))?;
    if !args.switch("quiet") {
        print!("{}", report.to_text());
        println!(
            "wrote {out}: {} sounds, {} points",
            model.table().len(),
            model.surfaces().data_point_count()
        );
    }
    Ok(())
}

/// `[SPEAKER:]SOUND=FILE` → (speaker, sound, file).
fn parse_take(spec: &str) -> Result<(&str, Sound, &str), CliError> {
    let (label, file) = spec.split_once('=').ok_or_else(|| {
        CliError::Usage(format!("'{spec}' is not a take: write SOUND=FILE.wav (e.g. aa=calm.wav)"))
    })?;
    let (speaker, sound) = label.rsplit_once(':').unwrap_or(("", label));
    let sound = Sound::from_id(sound).map_err(|e| CliError::Usage(format!("'{spec}': {e}")))?;
    if file.is_empty() {
        return Err(CliError::Usage(format!("'{spec}': no file after '='")));
    }
    Ok((speaker, sound, file))
}
