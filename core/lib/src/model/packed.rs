//! The built-in model packed for the browser's first-load module.
//!
//! Reading the model document through serde links a visitor for every type in it — about
//! 14 KiB of the gzipped first-load WASM module, for one document that never changes. The
//! packed form is the same [`ModelDoc`] written field by field in a fixed order and read
//! back by straight-line code. Numbers are kept as their shortest decimal text (exact: Rust
//! prints the shortest string that parses back to the same bits), which compresses like the
//! JSON does. `core/lib/assets/builtin-model.packed` is made from `builtin-model.json` by
//! the test `packed::tests::asset_is_the_json_model` (`LIPSURF_REGENERATE=1` rewrites it),
//! so the two cannot drift apart.
//!
//! Layout: `LSPK`, a format byte, then the fields; a string is a little-endian u32 length
//! and UTF-8 bytes, a list a u32 count and its items, a number its decimal text.

use super::{AdaptationBlock, ModelDoc, Provenance, SoundCluster, TakeRecord};
use crate::model::{AdaptationMode, AdaptationSettings, SpeakerStats};
use crate::surface::SurfaceSettings;
use crate::{AnalysisSettings, Error, MouthParams, Result, SpectrumDensity};

const MAGIC: &[u8; 4] = b"LSPK";
const FORMAT: u8 = 1;

/// The packed built-in model (see the module notes).
pub const BUILTIN_MODEL_PACKED: &[u8] = include_bytes!("../../assets/builtin-model.packed");

/// `doc` in the packed form.
pub fn pack(doc: &ModelDoc) -> Vec<u8> {
    let mut w = Writer(MAGIC.to_vec());
    w.0.push(FORMAT);
    let ModelDoc { format, version, name, provenance, analysis, surface, adaptation, parameters, sounds } =
        doc;
    w.str(format);
    w.num(*version);
    w.str(name);
    let Provenance { tool, method, speakers, takes, notes } = provenance;
    w.str(tool);
    w.str(method);
    w.list(speakers, |w, s| w.str(s));
    w.list(takes, |w, t| {
        let TakeRecord { sound, source, speaker, pulses_used } = t;
        w.str(sound);
        w.str(source);
        w.str(speaker);
        w.num(*pulses_used);
    });
    w.list(notes, |w, s| w.str(s));
    let AnalysisSettings { min_f0_hz, max_f0_hz, band_max_khz, pre_emphasis, spectrum } = analysis;
    w.nums(&[*min_f0_hz, *max_f0_hz, *band_max_khz, *pre_emphasis]);
    w.str(match spectrum {
        SpectrumDensity::Magnitude => "magnitude",
        SpectrumDensity::Power => "power",
    });
    let SurfaceSettings { margin_fraction, min_margin, boundary_points_per_side, boundary_smoothing_passes } =
        surface;
    w.nums(&[*margin_fraction, *min_margin]);
    w.num(*boundary_points_per_side);
    w.num(*boundary_smoothing_passes);
    let AdaptationBlock { settings, reference } = adaptation;
    let AdaptationSettings { mode, prior_runs, max_mean_shift_khz, max_variance_shift_khz2, scale_range } =
        settings;
    w.str(match mode {
        AdaptationMode::None => "none",
        AdaptationMode::Shift => "shift",
        AdaptationMode::ShiftScale => "shift-scale",
    });
    w.nums(&[*prior_runs, *max_mean_shift_khz, *max_variance_shift_khz2, scale_range[0], scale_range[1]]);
    let SpeakerStats {
        mean_center_khz,
        mean_spread_khz,
        variance_center_khz2,
        variance_spread_khz2,
        voiced_runs,
        pulses,
    } = reference;
    w.nums(&[*mean_center_khz, *mean_spread_khz, *variance_center_khz2, *variance_spread_khz2, *voiced_runs]);
    w.num(*pulses);
    w.list(&parameters.iter().collect::<Vec<_>>(), |w, (id, p)| {
        let MouthParams { jaw, flare, edges, corners } = p;
        w.str(id);
        w.nums(&[*jaw, *flare, *edges, *corners]);
    });
    w.list(sounds, |w, s| {
        let SoundCluster { id, pulses, center, spread, points } = s;
        w.str(id);
        w.num(*pulses);
        w.nums(center);
        w.nums(spread);
        w.list(points, |w, p| w.nums(p));
    });
    w.0
}

/// The document in `bytes`; a damaged or foreign input is an error, never a panic.
pub fn unpack(bytes: &[u8]) -> Result<ModelDoc> {
    let mut r = Reader { bytes, at: 0 };
    if r.take(4)? != MAGIC || r.take(1)?[0] != FORMAT {
        return Err(r.bad("not a packed lipsurf model of format 1"));
    }
    let format = r.string()?;
    let version = r.num()?;
    let name = r.string()?;
    let provenance = Provenance {
        tool: r.string()?,
        method: r.string()?,
        speakers: r.list(|r| r.string())?,
        takes: r.list(|r| {
            Ok(TakeRecord {
                sound: r.string()?,
                source: r.string()?,
                speaker: r.string()?,
                pulses_used: r.num()?,
            })
        })?,
        notes: r.list(|r| r.string())?,
    };
    let [min_f0_hz, max_f0_hz, band_max_khz, pre_emphasis] = r.nums()?;
    let spectrum = match r.str()? {
        "magnitude" => SpectrumDensity::Magnitude,
        "power" => SpectrumDensity::Power,
        _ => return Err(r.bad("unknown spectrum")),
    };
    let analysis = AnalysisSettings { min_f0_hz, max_f0_hz, band_max_khz, pre_emphasis, spectrum };
    let [margin_fraction, min_margin] = r.nums()?;
    let surface = SurfaceSettings {
        margin_fraction,
        min_margin,
        boundary_points_per_side: r.num()?,
        boundary_smoothing_passes: r.num()?,
    };
    let mode = match r.str()? {
        "none" => AdaptationMode::None,
        "shift" => AdaptationMode::Shift,
        "shift-scale" => AdaptationMode::ShiftScale,
        _ => return Err(r.bad("unknown adaptation mode")),
    };
    let [prior_runs, max_mean_shift_khz, max_variance_shift_khz2, lo, hi] = r.nums()?;
    let settings = AdaptationSettings {
        mode,
        prior_runs,
        max_mean_shift_khz,
        max_variance_shift_khz2,
        scale_range: [lo, hi],
    };
    let [mean_center_khz, mean_spread_khz, variance_center_khz2, variance_spread_khz2, voiced_runs] =
        r.nums()?;
    let reference = SpeakerStats {
        mean_center_khz,
        mean_spread_khz,
        variance_center_khz2,
        variance_spread_khz2,
        voiced_runs,
        pulses: r.num()?,
    };
    let parameters = r
        .list(|r| {
            let id = r.string()?;
            let [jaw, flare, edges, corners] = r.nums()?;
            Ok((id, MouthParams { jaw, flare, edges, corners }))
        })?
        .into_iter()
        .collect();
    let sounds = r.list(|r| {
        Ok(SoundCluster {
            id: r.string()?,
            pulses: r.num()?,
            center: r.nums()?,
            spread: r.nums()?,
            points: r.list(|r| r.nums())?,
        })
    })?;
    if r.at != bytes.len() {
        return Err(r.bad("trailing bytes"));
    }
    let adaptation = AdaptationBlock { settings, reference };
    Ok(ModelDoc { format, version, name, provenance, analysis, surface, adaptation, parameters, sounds })
}

struct Writer(Vec<u8>);

impl Writer {
    fn len(&mut self, n: usize) {
        self.0.extend_from_slice(&(n as u32).to_le_bytes());
    }

    fn str(&mut self, s: &str) {
        self.len(s.len());
        self.0.extend_from_slice(s.as_bytes());
    }

    fn num(&mut self, x: impl std::fmt::Debug) {
        self.str(&format!("{x:?}"));
    }

    fn nums<T: std::fmt::Debug + Copy>(&mut self, xs: &[T]) {
        for &x in xs {
            self.num(x);
        }
    }

    fn list<T>(&mut self, items: &[T], mut item: impl FnMut(&mut Writer, &T)) {
        self.len(items.len());
        for x in items {
            item(self, x);
        }
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn bad(&self, what: &str) -> Error {
        Error::Model(format!("packed model: {what} at byte {}", self.at))
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        let end =
            self.at.checked_add(n).filter(|&e| e <= self.bytes.len()).ok_or_else(|| self.bad("truncated"))?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn len(&mut self) -> Result<usize> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
    }

    fn str(&mut self) -> Result<&'a str> {
        let n = self.len()?;
        let b = self.take(n)?;
        std::str::from_utf8(b).map_err(|_| self.bad("invalid UTF-8"))
    }

    fn string(&mut self) -> Result<String> {
        self.str().map(str::to_owned)
    }

    fn num<T: std::str::FromStr>(&mut self) -> Result<T> {
        let text = self.str()?;
        text.parse().map_err(|_| self.bad("invalid number"))
    }

    fn nums<T: std::str::FromStr, const N: usize>(&mut self) -> Result<[T; N]> {
        let mut out = Vec::with_capacity(N);
        for _ in 0..N {
            out.push(self.num()?);
        }
        out.try_into().map_err(|_| self.bad("invalid numbers"))
    }

    fn list<T>(&mut self, mut item: impl FnMut(&mut Self) -> Result<T>) -> Result<Vec<T>> {
        let n = self.len()?;
        // Every item takes at least four bytes: a count past the end is damage, not a reason
        // to reserve gigabytes.
        if n > (self.bytes.len() - self.at) / 4 {
            return Err(self.bad("list longer than the data"));
        }
        (0..n).map(|_| item(self)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Model, BUILTIN_MODEL_JSON};

    fn json_doc() -> ModelDoc {
        Model::from_json(BUILTIN_MODEL_JSON).unwrap().doc().clone()
    }

    /// The committed asset is the JSON model packed; `LIPSURF_REGENERATE=1` rewrites it.
    #[test]
    fn asset_is_the_json_model() {
        let packed = pack(&json_doc());
        if std::env::var_os("LIPSURF_REGENERATE").is_some() {
            let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/builtin-model.packed");
            std::fs::write(path, &packed).unwrap();
            return;
        }
        assert!(
            BUILTIN_MODEL_PACKED == packed.as_slice(),
            "core/lib/assets/builtin-model.packed is not builtin-model.json packed: \
             run LIPSURF_REGENERATE=1 cargo test -p lipsurf-core --lib packed"
        );
        assert!(unpack(BUILTIN_MODEL_PACKED).unwrap() == json_doc());
    }

    #[test]
    fn round_trips_every_bit() {
        let mut doc = json_doc();
        doc.sounds[0].points[0] = [0.1 + 0.2, f64::MIN_POSITIVE];
        doc.parameters
            .insert("x".into(), MouthParams { jaw: 1.0 / 3.0, flare: -0.0, edges: 1e-30, corners: 0.7 });
        doc.name = "ünïcode \" name".into();
        doc.analysis.spectrum = SpectrumDensity::Power;
        let back = unpack(&pack(&doc)).unwrap();
        assert!(back == doc);
        assert_eq!(back.sounds[0].points[0][0].to_bits(), (0.1f64 + 0.2).to_bits());
    }

    /// Every truncation and a sweep of corrupted bytes give an error or a document, never a panic.
    #[test]
    fn damage_is_an_error() {
        let packed = pack(&json_doc());
        for n in (0..packed.len()).step_by(7) {
            assert!(unpack(&packed[..n]).is_err(), "truncated at {n}");
        }
        for at in (0..packed.len()).step_by(13) {
            let mut bad = packed.clone();
            bad[at] ^= 0xA5;
            let _ = unpack(&bad);
        }
        let mut long = packed.clone();
        long.push(0);
        assert!(unpack(&long).is_err());
        assert!(unpack(b"{\"format\":1}").is_err());
    }
}
