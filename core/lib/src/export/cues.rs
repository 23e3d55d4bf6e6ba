//! Rhubarb Lip Sync compatible mouth cues, from the four parameters.
//!
//! Rhubarb's nine mouth shapes (A–F basic, G, H, X extended) are picked per frame from
//! the timeline's parameters by the rules below, in order (values as in Table 1 of the
//! paper: jaw 0‥1 open, flare/edges/corners −1‥1):
//!
//! | shape | Rhubarb's meaning                        | rule                                              | Table 1 sounds |
//! |-------|------------------------------------------|---------------------------------------------------|----------------|
//! | **A** | closed lips for P, B, M                  | a closure holds the lips (weight ≥ 0.5)           | —              |
//! | **X** | idle / rest                              | outside speech and every parameter below 0.12     | silence        |
//! | **F** | puckered (UW, OW, W)                     | corners ≥ 0.7 or edges ≤ −0.6                     | oo             |
//! | **E** | slightly rounded (AO, ER)                | corners ≥ 0.3                                     | o              |
//! | **D** | wide open (AA)                           | jaw ≥ 0.8 and edges < 0.5 (not spread)            | aa             |
//! | **H** | L: open between C and D, lips relaxed    | jaw ≥ 0.6, edges < 0.5 and flare ≥ −0.2           | —              |
//! | **C** | open (EH, AE)                            | jaw ≥ 0.35                                        | ey, ae         |
//! | **G** | F/V: upper teeth on the lower lip        | jaw ≤ 0.1, flare ≤ −0.85 and −0.5 ≤ edges ≤ 0.5   | —              |
//! | **B** | slightly open, teeth together (K, S, EE) | everything else                                   | ee, z, zh      |
//!
//! Inside speech a nearly closed mouth is B (a consonant), never X; the unvoiced pose
//! is B. The four parameters carry no tongue, so H marks the mouth opening of a long L
//! rather than the tongue itself, and G the pressed, tucked lower lip of F/V. Without
//! extended shapes, G becomes B, H becomes C and X becomes A, as in Rhubarb.
//!
//! Cues follow Rhubarb's conventions: each cue starts where the previous ends, the
//! first at 0.00 s, times in seconds with two decimals (centiseconds), the last cue
//! closed, and no cue shorter than one frame (above 100 fps, where a frame is shorter
//! than a centisecond, cues last at least two frames so none rounds to zero length).

use serde::{Deserialize, Serialize};

use super::number::Text;
use crate::timeline::Timeline;
use crate::{Error, MouthParams, Result};

/// Rhubarb's mouth shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum MouthShape {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
    X,
}

impl MouthShape {
    pub const ALL: [MouthShape; 9] = [
        MouthShape::A,
        MouthShape::B,
        MouthShape::C,
        MouthShape::D,
        MouthShape::E,
        MouthShape::F,
        MouthShape::G,
        MouthShape::H,
        MouthShape::X,
    ];

    /// Rhubarb's letter.
    pub fn letter(self) -> &'static str {
        match self {
            MouthShape::A => "A",
            MouthShape::B => "B",
            MouthShape::C => "C",
            MouthShape::D => "D",
            MouthShape::E => "E",
            MouthShape::F => "F",
            MouthShape::G => "G",
            MouthShape::H => "H",
            MouthShape::X => "X",
        }
    }

    /// The Preston Blair name (Rhubarb's `--datUsePrestonBlair`; OpenToonz needs these).
    pub fn preston_blair(self) -> &'static str {
        match self {
            MouthShape::A => "MBP",
            MouthShape::B => "etc",
            MouthShape::C => "E",
            MouthShape::D => "AI",
            MouthShape::E => "O",
            MouthShape::F => "U",
            MouthShape::G => "FV",
            MouthShape::H => "L",
            MouthShape::X => "rest",
        }
    }

    /// The shape from a letter (`"A"`‥`"H"`, `"X"`).
    pub fn from_letter(s: &str) -> Option<MouthShape> {
        MouthShape::ALL.into_iter().find(|m| m.letter() == s)
    }
}

/// Which of Rhubarb's optional shapes the artwork has (Rhubarb's `--extendedShapes`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExtendedShapes {
    pub g: bool,
    pub h: bool,
    pub x: bool,
}

impl Default for ExtendedShapes {
    fn default() -> Self {
        ExtendedShapes { g: true, h: true, x: true }
    }
}

impl ExtendedShapes {
    /// Parse Rhubarb's spelling: a string of the letters used, e.g. `"GHX"`, `"X"`, `""`.
    pub fn parse(letters: &str) -> Result<Self> {
        let mut e = ExtendedShapes { g: false, h: false, x: false };
        for c in letters.chars() {
            match c.to_ascii_uppercase() {
                'G' => e.g = true,
                'H' => e.h = true,
                'X' => e.x = true,
                other => {
                    return Err(Error::InvalidInput(format!(
                        "extended shapes: '{other}' is not one of G, H, X"
                    )))
                }
            }
        }
        Ok(e)
    }

    /// `shape`, replaced by its basic stand-in when the artwork lacks it.
    pub fn apply(self, shape: MouthShape) -> MouthShape {
        match shape {
            MouthShape::G if !self.g => MouthShape::B,
            MouthShape::H if !self.h => MouthShape::C,
            MouthShape::X if !self.x => MouthShape::A,
            s => s,
        }
    }
}

/// Below this on every parameter, a mouth outside speech is at rest (X).
pub const REST_OPENNESS: f32 = 0.12;
/// A frame whose closure weight is at least this shows closed lips (A).
pub const CLOSED_WEIGHT: f32 = 0.5;

/// The shape for one frame: `params` of the frame, whether it lies in speech, and how
/// far a closure holds the lips (see the module documentation for the rules).
pub fn shape_for(params: MouthParams, in_speech: bool, closure: f32) -> MouthShape {
    let MouthParams { jaw, flare, edges, corners } = params;
    let openness = params.to_array().iter().fold(0.0f32, |m, x| m.max(x.abs()));
    if closure >= CLOSED_WEIGHT {
        MouthShape::A
    } else if !in_speech && openness < REST_OPENNESS {
        MouthShape::X
    } else if corners >= 0.7 || edges <= -0.6 {
        MouthShape::F
    } else if corners >= 0.3 {
        MouthShape::E
    } else if jaw >= 0.8 && edges < 0.5 {
        MouthShape::D
    } else if jaw >= 0.6 && edges < 0.5 && flare >= -0.2 {
        MouthShape::H
    } else if jaw >= 0.35 {
        MouthShape::C
    } else if jaw <= 0.1 && flare <= -0.85 && edges.abs() <= 0.5 {
        MouthShape::G
    } else {
        MouthShape::B
    }
}

/// One mouth cue: a shape held from `start_frame` up to (not including) `end_frame`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MouthCue {
    pub start_frame: usize,
    pub end_frame: usize,
    pub shape: MouthShape,
}

/// Options of the cue exports.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CueSettings {
    pub extended: ExtendedShapes,
    /// Write Preston Blair shape names in `.dat` files (OpenToonz needs them).
    pub preston_blair: bool,
    /// Recorded as `soundFile` in Rhubarb JSON and XML.
    pub sound_file: String,
}

/// Cues for every frame of `timeline`, covering `[0, timeline.end_s()]`.
pub fn mouth_cues(timeline: &Timeline, extended: ExtendedShapes) -> Vec<MouthCue> {
    let fps = timeline.fps;
    let half = 0.5 / fps;
    let mut utterances = timeline.utterances.iter().peekable();
    let mut runs: Vec<MouthCue> = Vec::new();
    for (k, f) in timeline.frames.iter().enumerate() {
        while utterances.peek().is_some_and(|u| u.end_s + half < f.t_s) {
            utterances.next();
        }
        let in_speech = utterances.peek().is_some_and(|u| u.start_s - half <= f.t_s);
        let shape = extended.apply(shape_for(f.params, in_speech, f.closure));
        match runs.last_mut() {
            Some(c) if c.shape == shape => c.end_frame = k + 1,
            _ => runs.push(MouthCue { start_frame: k, end_frame: k + 1, shape }),
        }
    }
    let min_frames = (0.01 * fps - 1e-9).ceil().max(1.0) as usize;
    enforce_min_length(runs, min_frames)
}

/// Merge cues shorter than `min_frames` into a neighbour (a closure steals frames from
/// its neighbour instead, so closed lips are never dropped), then join equal neighbours.
fn enforce_min_length(mut cues: Vec<MouthCue>, min_frames: usize) -> Vec<MouthCue> {
    let len = |c: &MouthCue| c.end_frame - c.start_frame;
    // Each pass either removes a cue or lengthens a closure by a frame taken from a
    // neighbour that stays long enough, so the loop ends.
    while cues.len() > 1 {
        let Some(i) = cues.iter().position(|c| len(c) < min_frames) else { break };
        let closure = cues[i].shape == MouthShape::A;
        if closure && i + 1 < cues.len() && len(&cues[i + 1]) > min_frames {
            cues[i].end_frame += 1;
            cues[i + 1].start_frame += 1;
        } else if closure && i > 0 && len(&cues[i - 1]) > min_frames {
            cues[i].start_frame -= 1;
            cues[i - 1].end_frame -= 1;
        } else if i > 0 {
            cues[i - 1].end_frame = cues[i].end_frame;
            cues.remove(i);
        } else {
            cues[1].start_frame = cues[0].start_frame;
            cues.remove(0);
        }
        let mut j = 0;
        while j + 1 < cues.len() {
            if cues[j].shape == cues[j + 1].shape {
                cues[j].end_frame = cues[j + 1].end_frame;
                cues.remove(j + 1);
            } else {
                j += 1;
            }
        }
    }
    cues
}

fn push_time(out: &mut Text, frame: usize, fps: f64) {
    out.fixed::<2>(frame as f64 / fps);
}

fn closed_shape(extended: ExtendedShapes) -> MouthShape {
    extended.apply(MouthShape::X)
}

/// Rhubarb TSV: `start<TAB>shape` per cue, then the end time with the closed mouth.
pub fn rhubarb_tsv(cues: &[MouthCue], fps: f64, extended: ExtendedShapes) -> String {
    let mut out = Text::with_capacity(cues.len() * 8 + 16);
    for c in cues {
        push_time(&mut out, c.start_frame, fps);
        out.push(b'\t');
        out.push_str(c.shape.letter());
        out.push(b'\n');
    }
    let end = cues.last().map_or(0, |c| c.end_frame);
    push_time(&mut out, end, fps);
    out.push(b'\t');
    out.push_str(closed_shape(extended).letter());
    out.push(b'\n');
    out.into_string()
}

fn push_json_string(out: &mut Text, s: &str) {
    out.push(b'"');
    for c in s.chars() {
        match c {
            '"' => out.bytes(b"\\\""),
            '\\' => out.bytes(b"\\\\"),
            '\n' => out.bytes(b"\\n"),
            '\r' => out.bytes(b"\\r"),
            '\t' => out.bytes(b"\\t"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push_str(c.encode_utf8(&mut [0; 4])),
        }
    }
    out.push(b'"');
}

fn push_xml_text(out: &mut Text, s: &str) {
    for c in s.chars() {
        match c {
            '&' => out.bytes(b"&amp;"),
            '<' => out.bytes(b"&lt;"),
            '>' => out.bytes(b"&gt;"),
            '"' => out.bytes(b"&quot;"),
            '\'' => out.bytes(b"&apos;"),
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' && c != '\r' => {}
            c => out.push_str(c.encode_utf8(&mut [0; 4])),
        }
    }
}

/// Rhubarb JSON: `metadata` (soundFile, duration) and `mouthCues` with start, end, value.
pub fn rhubarb_json(cues: &[MouthCue], fps: f64, extended: ExtendedShapes, sound_file: &str) -> String {
    let cues = with_dummy_if_empty(cues, extended);
    let mut out = Text::with_capacity(cues.len() * 48 + 128);
    out.bytes(b"{\n  \"metadata\": {\n    \"soundFile\": ");
    push_json_string(&mut out, sound_file);
    out.bytes(b",\n    \"duration\": ");
    push_time(&mut out, cues.last().map_or(0, |c| c.end_frame), fps);
    out.bytes(b"\n  },\n  \"mouthCues\": [\n");
    for (i, c) in cues.iter().enumerate() {
        out.bytes(b"    { \"start\": ");
        push_time(&mut out, c.start_frame, fps);
        out.bytes(b", \"end\": ");
        push_time(&mut out, c.end_frame, fps);
        out.bytes(b", \"value\": \"");
        out.push_str(c.shape.letter());
        out.push_str(if i + 1 < cues.len() { "\" },\n" } else { "\" }\n" });
    }
    out.bytes(b"  ]\n}\n");
    out.into_string()
}

/// Rhubarb XML: `<rhubarbResult>` with `<metadata>` and `<mouthCues>` of `<mouthCue start end>`.
pub fn rhubarb_xml(cues: &[MouthCue], fps: f64, extended: ExtendedShapes, sound_file: &str) -> String {
    let cues = with_dummy_if_empty(cues, extended);
    let mut out = Text::with_capacity(cues.len() * 56 + 200);
    out.push_str(
        "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<rhubarbResult>\n  <metadata>\n    <soundFile>",
    );
    push_xml_text(&mut out, sound_file);
    out.bytes(b"</soundFile>\n    <duration>");
    push_time(&mut out, cues.last().map_or(0, |c| c.end_frame), fps);
    out.bytes(b"</duration>\n  </metadata>\n  <mouthCues>\n");
    for c in &cues {
        out.bytes(b"    <mouthCue start=\"");
        push_time(&mut out, c.start_frame, fps);
        out.bytes(b"\" end=\"");
        push_time(&mut out, c.end_frame, fps);
        out.bytes(b"\">");
        out.push_str(c.shape.letter());
        out.bytes(b"</mouthCue>\n");
    }
    out.bytes(b"  </mouthCues>\n</rhubarbResult>\n");
    out.into_string()
}

/// Moho / OpenToonz switch data: `MohoSwitch1`, then `frame shape` per cue with frames
/// counted from 1 at the timeline's frame rate, then the closed mouth at the end frame.
pub fn moho_dat(cues: &[MouthCue], extended: ExtendedShapes, preston_blair: bool) -> String {
    let name = |s: MouthShape| if preston_blair { s.preston_blair() } else { s.letter() };
    let mut out = Text::with_capacity(cues.len() * 10 + 16);
    out.bytes(b"MohoSwitch1\n");
    let mut last = 0;
    for c in cues {
        let frame = c.start_frame + 1;
        if frame == last {
            continue;
        }
        out.u64(frame as u64);
        out.push(b' ');
        out.push_str(name(c.shape));
        out.push(b'\n');
        last = frame;
    }
    let mut end = cues.last().map_or(0, |c| c.end_frame) + 1;
    if end == last {
        end += 1;
    }
    out.u64(end as u64);
    out.push(b' ');
    out.push_str(name(closed_shape(extended)));
    out.push(b'\n');
    out.into_string()
}

/// Rhubarb never writes an empty cue list: a zero-length closed mouth stands in.
fn with_dummy_if_empty(cues: &[MouthCue], extended: ExtendedShapes) -> Vec<MouthCue> {
    if cues.is_empty() {
        vec![MouthCue { start_frame: 0, end_frame: 0, shape: closed_shape(extended) }]
    } else {
        cues.to_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cue(a: usize, b: usize, shape: MouthShape) -> MouthCue {
        MouthCue { start_frame: a, end_frame: b, shape }
    }

    #[test]
    fn short_cues_merge_and_closures_survive() {
        use MouthShape::*;
        let cues = vec![cue(0, 5, X), cue(5, 6, C), cue(6, 7, A), cue(7, 12, D), cue(12, 13, B)];
        let out = enforce_min_length(cues, 2);
        assert!(out.iter().all(|c| c.end_frame - c.start_frame >= 2), "{out:?}");
        assert!(out.iter().any(|c| c.shape == A), "{out:?}");
        assert_eq!(out[0].start_frame, 0);
        assert_eq!(out.last().unwrap().end_frame, 13);
        assert!(out.windows(2).all(|w| w[0].end_frame == w[1].start_frame && w[0].shape != w[1].shape));
    }

    #[test]
    fn extended_shapes_parse_like_rhubarb() {
        assert_eq!(ExtendedShapes::parse("GHX").unwrap(), ExtendedShapes::default());
        let none = ExtendedShapes::parse("").unwrap();
        assert_eq!(none.apply(MouthShape::G), MouthShape::B);
        assert_eq!(none.apply(MouthShape::H), MouthShape::C);
        assert_eq!(none.apply(MouthShape::X), MouthShape::A);
        assert!(ExtendedShapes::parse("GQ").is_err());
    }
}
