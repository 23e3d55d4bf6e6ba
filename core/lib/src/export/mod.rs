//! Exports of a timeline, shared by the CLI and the web app:
//!
//! - `lipsurf-timeline` JSON: the analysis contract (format, version, sample_rate_hz,
//!   duration_s, segments, pulses — each pulse with its jaw/flare/edges/corners when
//!   mouth values are given) plus `fps`, `frames` (`t_s`, jaw, flare, edges, corners)
//!   and the `closures` applied;
//! - CSV: `t_s,jaw,flare,edges,corners`, one row per frame;
//! - Rhubarb Lip Sync compatible TSV, JSON and XML, and Moho/OpenToonz `.dat` switch
//!   data, in Rhubarb's documented layouts (see [`cues`] for the shape mapping).
//!
//! Numbers are written to the precision they carry — times, periods and moments to
//! 1e-6 (µs, mHz), f0 to 1e-3 Hz, mouth values to 1e-4 — by a small integer formatter
//! that writes digits in place (`number.rs`), and JSON records are compact (one per line,
//! no spaces), so the 11 MB JSON of a 10-minute file is written in about 7 ms and the cue
//! formats in well under one.

pub mod cues;
mod number;

use std::str::FromStr;

use cues::{moho_dat, mouth_cues, rhubarb_json, rhubarb_tsv, rhubarb_xml, CueSettings};
use number::Text;

use crate::timeline::{ClosureSource, Timeline};
use crate::{Analysis, Error, MouthParams, Result, SegmentKind};

/// The export formats, by their command-line names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ExportFormat {
    /// `json`: the lipsurf-timeline document.
    TimelineJson,
    /// `csv`: one row of parameters per frame.
    Csv,
    /// `rhubarb-tsv`
    RhubarbTsv,
    /// `rhubarb-json`
    RhubarbJson,
    /// `rhubarb-xml`
    RhubarbXml,
    /// `dat`: Moho / OpenToonz switch data.
    MohoDat,
}

impl ExportFormat {
    pub const ALL: [ExportFormat; 6] = [
        ExportFormat::TimelineJson,
        ExportFormat::Csv,
        ExportFormat::RhubarbTsv,
        ExportFormat::RhubarbJson,
        ExportFormat::RhubarbXml,
        ExportFormat::MohoDat,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            ExportFormat::TimelineJson => "json",
            ExportFormat::Csv => "csv",
            ExportFormat::RhubarbTsv => "rhubarb-tsv",
            ExportFormat::RhubarbJson => "rhubarb-json",
            ExportFormat::RhubarbXml => "rhubarb-xml",
            ExportFormat::MohoDat => "dat",
        }
    }

    /// A file name ending for downloads and `--out` defaults.
    pub fn extension(self) -> &'static str {
        match self {
            ExportFormat::TimelineJson => "timeline.json",
            ExportFormat::Csv => "csv",
            ExportFormat::RhubarbTsv => "tsv",
            ExportFormat::RhubarbJson => "rhubarb.json",
            ExportFormat::RhubarbXml => "xml",
            ExportFormat::MohoDat => "dat",
        }
    }

    /// MIME type for downloads.
    pub fn mime_type(self) -> &'static str {
        match self {
            ExportFormat::TimelineJson | ExportFormat::RhubarbJson => "application/json",
            ExportFormat::Csv => "text/csv",
            ExportFormat::RhubarbTsv => "text/tab-separated-values",
            ExportFormat::RhubarbXml => "application/xml",
            ExportFormat::MohoDat => "text/plain",
        }
    }
}

impl FromStr for ExportFormat {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        ExportFormat::ALL.into_iter().find(|f| f.name() == s).ok_or_else(|| {
            let names: Vec<&str> = ExportFormat::ALL.iter().map(|f| f.name()).collect();
            Error::InvalidInput(format!("unknown export format '{s}' (use one of {})", names.join(", ")))
        })
    }
}

/// Everything an export may need.
#[derive(Debug, Clone, Copy)]
pub struct ExportInput<'a> {
    pub analysis: &'a Analysis,
    /// One mouth value per pulse, written into the JSON pulses when given.
    pub pulse_params: Option<&'a [MouthParams]>,
    pub timeline: &'a Timeline,
    pub cues: &'a CueSettings,
}

/// Write `input` in `format`.
pub fn export(format: ExportFormat, input: &ExportInput) -> Result<String> {
    let t = input.timeline;
    let ext = input.cues.extended;
    let cue_list = || mouth_cues(t, ext);
    Ok(match format {
        ExportFormat::TimelineJson => timeline_json(input.analysis, input.pulse_params, Some(t))?,
        ExportFormat::Csv => timeline_csv(t),
        ExportFormat::RhubarbTsv => rhubarb_tsv(&cue_list(), t.fps, ext),
        ExportFormat::RhubarbJson => rhubarb_json(&cue_list(), t.fps, ext, &input.cues.sound_file),
        ExportFormat::RhubarbXml => rhubarb_xml(&cue_list(), t.fps, ext, &input.cues.sound_file),
        ExportFormat::MohoDat => moho_dat(&cue_list(), ext, input.cues.preston_blair),
    })
}

/// CSV with header `t_s,jaw,flare,edges,corners`: times to the microsecond, values to 1e-4.
pub fn timeline_csv(timeline: &Timeline) -> String {
    let mut out = Text::with_capacity(timeline.frames.len() * 40 + 32);
    out.bytes(b"t_s,jaw,flare,edges,corners\n");
    for f in &timeline.frames {
        out.fixed::<6>(f.t_s);
        for v in f.params.to_array() {
            out.push(b',');
            out.fixed::<4>(f64::from(v));
        }
        out.push(b'\n');
    }
    out.into_string()
}

fn key(out: &mut Text, name: &str) {
    out.push(b'"');
    out.push_str(name);
    out.bytes(b"\":");
}

/// `,"jaw":…,"flare":…,"edges":…,"corners":…` (keys as constant byte strings, each
/// written with its number: this runs for every pulse and frame).
fn push_params(out: &mut Text, p: MouthParams) {
    out.field::<4>(b",\"jaw\":", f64::from(p.jaw));
    out.field::<4>(b",\"flare\":", f64::from(p.flare));
    out.field::<4>(b",\"edges\":", f64::from(p.edges));
    out.field::<4>(b",\"corners\":", f64::from(p.corners));
}

/// The lipsurf-timeline JSON document (one record per line). Without a timeline it is
/// the analysis contract alone; without mouth values the pulses carry only their timing
/// and moments.
pub fn timeline_json(
    analysis: &Analysis,
    pulse_params: Option<&[MouthParams]>,
    timeline: Option<&Timeline>,
) -> Result<String> {
    if let Some(p) = pulse_params {
        if p.len() != analysis.pulses.len() {
            return Err(Error::InvalidInput(format!(
                "{} mouth values for {} pulses: need one per pulse",
                p.len(),
                analysis.pulses.len()
            )));
        }
    }
    let frames = timeline.map_or(0, |t| t.frames.len());
    let mut out =
        Text::with_capacity(256 + analysis.segments.len() * 64 + analysis.pulses.len() * 170 + frames * 80);
    out.bytes(b"{\n");
    out.bytes(b"\"format\":\"lipsurf-timeline\",\n\"version\":1,\n");
    key(&mut out, "sample_rate_hz");
    out.u64(u64::from(analysis.sample_rate_hz));
    out.bytes(b",\n");
    key(&mut out, "duration_s");
    out.trimmed::<6>(analysis.duration_s);
    out.bytes(b",\n\"segments\":[");
    for (i, s) in analysis.segments.iter().enumerate() {
        out.push_str(if i == 0 { "\n  {" } else { ",\n  {" });
        key(&mut out, "start_s");
        out.trimmed::<6>(s.start_s);
        out.push(b',');
        key(&mut out, "end_s");
        out.trimmed::<6>(s.end_s);
        out.push(b',');
        key(&mut out, "kind");
        out.push_str(match s.kind {
            SegmentKind::Silence => "\"silence\"}",
            SegmentKind::Voiced => "\"voiced\"}",
            SegmentKind::Unvoiced => "\"unvoiced\"}",
        });
    }
    out.bytes(b"\n],\n\"pulses\":[");
    for (i, p) in analysis.pulses.iter().enumerate() {
        out.field::<6>(if i == 0 { b"\n  {\"t_s\":" } else { b",\n  {\"t_s\":" }, p.t_s);
        out.field::<6>(b",\"period_s\":", p.period_s);
        out.field::<3>(b",\"f0_hz\":", p.f0_hz);
        out.field::<6>(b",\"mean_khz\":", p.mean_khz);
        out.field::<6>(b",\"variance_khz2\":", p.variance_khz2);
        if let Some(params) = pulse_params {
            push_params(&mut out, params[i]);
        }
        out.push(b'}');
    }
    out.bytes(b"\n]");
    if let Some(t) = timeline {
        out.bytes(b",\n");
        key(&mut out, "fps");
        out.trimmed::<6>(t.fps);
        out.bytes(b",\n\"frames\":[");
        for (i, f) in t.frames.iter().enumerate() {
            out.field::<6>(if i == 0 { b"\n  {\"t_s\":" } else { b",\n  {\"t_s\":" }, f.t_s);
            push_params(&mut out, f.params);
            out.push(b'}');
        }
        out.bytes(b"\n],\n\"closures\":[");
        for (i, c) in t.closures.iter().enumerate() {
            out.push_str(if i == 0 { "\n  {" } else { ",\n  {" });
            key(&mut out, "start_s");
            out.trimmed::<6>(c.start_s);
            out.push(b',');
            key(&mut out, "end_s");
            out.trimmed::<6>(c.end_s);
            out.push(b',');
            key(&mut out, "source");
            out.push_str(match c.source {
                ClosureSource::Marker => "\"marker\"}",
                ClosureSource::Detected => "\"detected\"}",
            });
        }
        out.bytes(b"\n]");
    }
    out.bytes(b"\n}\n");
    Ok(out.into_string())
}
