//! The data that flows between stages. Units are in the names.

use serde::{Deserialize, Serialize};

/// One glottal pulse: an interval `[t_s, t_s + period_s)` of voiced signal and the
/// first two moments of its normalised magnitude spectrum (the paper's track point).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pulse {
    /// Start of the pulse (its epoch), seconds from the start of the input.
    pub t_s: f64,
    /// Local glottal period.
    pub period_s: f64,
    /// `1 / period_s`, kept for readers of the JSON.
    pub f0_hz: f64,
    /// Spectral mean over the analysis band.
    pub mean_khz: f64,
    /// Spectral variance over the analysis band.
    pub variance_khz2: f64,
}

/// What a stretch of signal is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SegmentKind {
    Silence,
    Voiced,
    Unvoiced,
}

/// A maximal run of one [`SegmentKind`]. Segments tile `[0, duration_s)` without gaps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    pub start_s: f64,
    pub end_s: f64,
    pub kind: SegmentKind,
}

/// Acoustic features on a fixed 10 ms grid, for stages that need more than the pulses
/// (closure detection, unvoiced handling, level meters).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AcousticFrame {
    /// Centre of the frame.
    pub t_s: f64,
    /// Frame RMS level in dB relative to the loudest frame of the input (≤ 0).
    pub level_db: f64,
    /// Normalised autocorrelation peak of the best pitch candidate, 0‥1.
    pub periodicity: f64,
    /// Pitch of the frame, 0 when unvoiced.
    pub f0_hz: f64,
    /// Spectral centroid of the frame over 0 to half the analysis rate.
    pub centroid_khz: f64,
    /// Fraction of the frame's energy above 1 kHz.
    pub high_band_ratio: f64,
    /// Frame classification (the same as the segment that contains it).
    pub kind: SegmentKind,
}

/// Everything the analysis finds in one input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Analysis {
    /// Rate of the input as given (not the internal analysis rate).
    pub sample_rate_hz: u32,
    pub duration_s: f64,
    pub segments: Vec<Segment>,
    pub pulses: Vec<Pulse>,
    /// Not part of the JSON contract; skipped when serialising the timeline.
    #[serde(skip)]
    pub frames: Vec<AcousticFrame>,
}

/// The four mouth parameters of the paper (Figure 2, Table 1). Silence is all zero.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MouthParams {
    pub jaw: f32,
    pub flare: f32,
    pub edges: f32,
    pub corners: f32,
}

impl MouthParams {
    pub const CLOSED: MouthParams = MouthParams { jaw: 0.0, flare: 0.0, edges: 0.0, corners: 0.0 };

    pub const fn new(jaw: f32, flare: f32, edges: f32, corners: f32) -> Self {
        MouthParams { jaw, flare, edges, corners }
    }

    pub fn to_array(self) -> [f32; 4] {
        [self.jaw, self.flare, self.edges, self.corners]
    }

    pub fn from_array(a: [f32; 4]) -> Self {
        MouthParams::new(a[0], a[1], a[2], a[3])
    }
}

/// Names of the parameters in array order, as used in CSV headers and JSON.
pub const PARAM_NAMES: [&str; 4] = ["jaw", "flare", "edges", "corners"];

/// Settings of the voice analysis. Stored in models so a model is always applied with
/// the analysis it was trained with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AnalysisSettings {
    pub min_f0_hz: f64,
    pub max_f0_hz: f64,
    /// Upper edge of the moment band; the lower edge is 0 Hz.
    pub band_max_khz: f64,
    /// First-order pre-emphasis coefficient (0 disables it).
    pub pre_emphasis: f64,
    /// Which spectrum of a pulse is normalised into the density whose moments are taken.
    /// Absent from a model file = magnitude (what models made before the setting used).
    #[serde(default)]
    pub spectrum: SpectrumDensity,
}

/// The density of a pulse's spectrum that the moments describe (see [`crate::moments`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SpectrumDensity {
    /// |X(f)|, the paper's ADFT.
    #[default]
    Magnitude,
    /// |X(f)|²: weighs the formant peaks more against the harmonics' skirts and the floor.
    Power,
}

impl Default for AnalysisSettings {
    fn default() -> Self {
        AnalysisSettings {
            min_f0_hz: 60.0,
            max_f0_hz: 500.0,
            band_max_khz: 4.0,
            pre_emphasis: 0.97,
            spectrum: SpectrumDensity::Magnitude,
        }
    }
}
