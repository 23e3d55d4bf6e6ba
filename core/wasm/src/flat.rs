//! The settings documents of the first-load build, read and written field by field instead
//! of through serde's derives.
//!
//! The page hands the facade flat objects — a timeline settings patch (`{"fps":30,
//! "detect_closures":true,…}`) and the analysis settings it got from `Model` — and the derived
//! visitors of `TimelineSettings` (its closure detector, poses and markers included) and the
//! serde layer of `json.rs` were some 16 KiB of the gzipped first-load module. Here each
//! settings type lists its scalar fields once, as [`Slot`]s in the struct's order; a document
//! is read with `json.rs`'s parser and written from the same list. The full build keeps serde
//! (`json.rs`), which also reads the nested fields; the first-load build refuses those with a
//! message saying so, and its readings of the scalar fields are serde's (tests below).

use lipsurf_core::timeline::TimelineSettings;
use lipsurf_core::{AnalysisSettings, SpectrumDensity};
use std::fmt::Write as _;

use crate::json::Value;

/// The place of one scalar settings field.
pub(crate) enum Slot<'a> {
    Real(&'a mut f64),
    Real32(&'a mut f32),
    Count(&'a mut usize),
    Flag(&'a mut bool),
    Spectrum(&'a mut SpectrumDensity),
}

/// A settings struct whose scalar fields are read and written here.
pub(crate) trait FlatSettings: Default {
    /// Fields that are not scalars (read by the full build only).
    #[cfg_attr(feature = "full", allow(dead_code))] // the full build reads with serde
    const NESTED: &'static [&'static str];
    /// Every scalar field, by its JSON name, in the struct's order.
    fn slots(&mut self) -> Vec<(&'static str, Slot<'_>)>;
}

impl FlatSettings for TimelineSettings {
    const NESTED: &'static [&'static str] = &["neutral", "unvoiced", "detector", "closed"];

    fn slots(&mut self) -> Vec<(&'static str, Slot<'_>)> {
        use Slot::*;
        vec![
            ("fps", Real(&mut self.fps)),
            ("smoothing_s", Real(&mut self.smoothing_s)),
            ("median_pulses", Count(&mut self.median_pulses)),
            ("hold_s", Real(&mut self.hold_s)),
            ("hold_guide", Real(&mut self.hold_guide)),
            ("median_hold_s", Real(&mut self.median_hold_s)),
            ("median_hold_guide", Real(&mut self.median_hold_guide)),
            ("short_silence_s", Real(&mut self.short_silence_s)),
            ("lead_s", Real(&mut self.lead_s)),
            ("close_ramp_s", Real(&mut self.close_ramp_s)),
            ("unvoiced_strength", Real32(&mut self.unvoiced_strength)),
            ("unvoiced_ramp_s", Real(&mut self.unvoiced_ramp_s)),
            ("max_pulse_gap_s", Real(&mut self.max_pulse_gap_s)),
            ("min_speech_s", Real(&mut self.min_speech_s)),
            ("detect_closures", Flag(&mut self.detect_closures)),
            ("closure_ramp_s", Real(&mut self.closure_ramp_s)),
        ]
    }
}

impl FlatSettings for AnalysisSettings {
    const NESTED: &'static [&'static str] = &[];

    fn slots(&mut self) -> Vec<(&'static str, Slot<'_>)> {
        use Slot::*;
        vec![
            ("min_f0_hz", Real(&mut self.min_f0_hz)),
            ("max_f0_hz", Real(&mut self.max_f0_hz)),
            ("band_max_khz", Real(&mut self.band_max_khz)),
            ("pre_emphasis", Real(&mut self.pre_emphasis)),
            ("spectrum", Spectrum(&mut self.spectrum)),
        ]
    }
}

impl Slot<'_> {
    /// Stores `value`, converted as serde's primitive visitors convert it.
    #[cfg_attr(feature = "full", allow(dead_code))] // the full build reads with serde
    fn set(self, value: &Value) -> Result<(), String> {
        let invalid = |expected: &str| value.invalid(expected).to_string();
        match (self, value) {
            (Slot::Real(x), Value::F64(v)) => *x = *v,
            (Slot::Real(x), Value::U64(v)) => *x = *v as f64,
            (Slot::Real(x), Value::I64(v)) => *x = *v as f64,
            (Slot::Real(_), _) => return Err(invalid("f64")),
            (Slot::Real32(x), Value::F64(v)) => *x = *v as f32,
            (Slot::Real32(x), Value::U64(v)) => *x = *v as f32,
            (Slot::Real32(x), Value::I64(v)) => *x = *v as f32,
            (Slot::Real32(_), _) => return Err(invalid("f32")),
            (Slot::Count(x), Value::U64(v)) => {
                *x = usize::try_from(*v)
                    .map_err(|_| format!("invalid value: integer `{v}`, expected usize"))?
            }
            (Slot::Count(_), Value::I64(v)) => {
                return Err(format!("invalid value: integer `{v}`, expected usize"))
            }
            (Slot::Count(_), _) => return Err(invalid("usize")),
            (Slot::Flag(x), Value::Bool(v)) => *x = *v,
            (Slot::Flag(_), _) => return Err(invalid("a boolean")),
            (Slot::Spectrum(x), Value::Str(v)) => {
                *x = match v.as_str() {
                    "magnitude" => SpectrumDensity::Magnitude,
                    "power" => SpectrumDensity::Power,
                    _ => return Err(format!("unknown variant `{v}`, expected `magnitude` or `power`")),
                }
            }
            (Slot::Spectrum(_), _) => return Err(invalid("a spectrum density")),
        }
        Ok(())
    }
}

/// Reads a settings object: fields left out keep their defaults; unknown and repeated
/// fields and values of the wrong type are refused, as serde refuses them.
#[cfg_attr(feature = "full", allow(dead_code))]
pub(crate) fn from_str<T: FlatSettings>(text: &str) -> Result<T, String> {
    let Value::Object(members) = crate::json::parse(text).map_err(|e| e.to_string())? else {
        return Err("expected an object".into());
    };
    let mut settings = T::default();
    for (i, (name, value)) in members.iter().enumerate() {
        if members[..i].iter().any(|(earlier, _)| earlier == name) {
            return Err(format!("duplicate field `{name}`"));
        }
        let Some((_, slot)) = settings.slots().into_iter().find(|(n, _)| n == name) else {
            return Err(if T::NESTED.contains(&name.as_str()) {
                format!("field `{name}` is read by the full module only")
            } else {
                format!("unknown field `{name}`")
            });
        };
        slot.set(value)?;
    }
    Ok(settings)
}

/// The analysis settings as compact JSON, as serde writes them (both builds write with this).
pub(crate) fn analysis_settings_json(settings: &AnalysisSettings) -> String {
    let mut s = settings.clone();
    let mut out = String::from("{");
    for (i, (name, slot)) in s.slots().into_iter().enumerate() {
        let comma = if i == 0 { "" } else { "," };
        let _ = write!(out, "{comma}\"{name}\":");
        let _ = match slot {
            Slot::Real(x) if x.is_finite() => write!(out, "{x:?}"),
            Slot::Real32(x) if x.is_finite() => write!(out, "{x:?}"),
            Slot::Real(_) | Slot::Real32(_) => write!(out, "null"),
            Slot::Count(n) => write!(out, "{n}"),
            Slot::Flag(b) => write!(out, "{b}"),
            Slot::Spectrum(d) => {
                write!(out, "\"{}\"", if *d == SpectrumDensity::Power { "power" } else { "magnitude" })
            }
        };
    }
    out.push('}');
    out
}

/// Reads settings with the build's reader: serde's in the full build (every field), the
/// scalar fields' above in the first-load build.
pub(crate) fn read_settings<T>(text: &str) -> Result<T, String>
where
    T: FlatSettings + serde::de::DeserializeOwned,
{
    #[cfg(feature = "full")]
    return crate::json::from_str(text).map_err(|e| e.to_string());
    #[cfg(not(feature = "full"))]
    return from_str(text);
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::{json, Value as Json};

    /// The JSON members of `t` as serde writes them, in the struct's order (serde_json's map
    /// sorts them; `json.rs` writes them in order).
    fn members<T: serde::Serialize>(t: &T) -> Vec<(String, Json)> {
        let Ok(Value::Object(ordered)) = crate::json::parse(&crate::json::to_string(t).unwrap()) else {
            panic!("not an object");
        };
        let Json::Object(mut values) = serde_json::to_value(t).unwrap() else { panic!("not an object") };
        ordered.into_iter().map(|(k, _)| (k.clone(), values.remove(&k).unwrap())).collect()
    }

    /// A value of the same JSON type as `v`, different from it.
    fn changed(name: &str, v: &Json) -> Json {
        match v {
            Json::Bool(b) => json!(!b),
            Json::Number(n) if n.is_u64() => json!(n.as_u64().unwrap() + 2),
            Json::Number(n) => json!(n.as_f64().unwrap() * 0.5 + 0.001),
            Json::String(s) if name == "spectrum" => json!(if s == "power" { "magnitude" } else { "power" }),
            other => panic!("{name}: no changed value for {other}"),
        }
    }

    /// Every scalar member of serde's document is a slot, in the struct's order; every other
    /// member is NESTED. A field added to the core fails here until it is listed.
    fn lists_every_field<T: FlatSettings + serde::Serialize>() {
        let doc = members(&T::default());
        let scalars: Vec<&str> =
            doc.iter().filter(|(_, v)| !(v.is_object() || v.is_array())).map(|(k, _)| k.as_str()).collect();
        let nested: Vec<&str> =
            doc.iter().filter(|(_, v)| v.is_object() || v.is_array()).map(|(k, _)| k.as_str()).collect();
        let mut t = T::default();
        let slots: Vec<&str> = t.slots().into_iter().map(|(n, _)| n).collect();
        assert_eq!(slots, scalars);
        assert_eq!(T::NESTED, &nested[..]);
    }

    /// Each scalar field set alone reads as serde reads it.
    fn reads_each_field_as_serde<T>()
    where
        T: FlatSettings + serde::Serialize + serde::de::DeserializeOwned + PartialEq + std::fmt::Debug,
    {
        for (name, v) in members(&T::default()) {
            if v.is_object() || v.is_array() {
                continue;
            }
            let text = json!({ name.clone(): changed(&name, &v) }).to_string();
            let theirs: T = serde_json::from_str(&text).unwrap();
            assert_eq!(from_str::<T>(&text).unwrap(), theirs, "{text}");
            assert_ne!(theirs, T::default(), "{text} changed nothing");
        }
    }

    #[test]
    fn timeline_settings_fields_are_all_listed_and_read_as_serde_reads_them() {
        lists_every_field::<TimelineSettings>();
        reads_each_field_as_serde::<TimelineSettings>();
        let page = r#" { "fps": 24, "detect_closures": false, "smoothing_s": 0.02,
            "short_silence_s": 0.4, "min_speech_s": 1e-2 } "#;
        assert_eq!(from_str::<TimelineSettings>(page).unwrap(), serde_json::from_str(page).unwrap());
        assert_eq!(from_str::<TimelineSettings>("{}").unwrap(), TimelineSettings::default());
    }

    #[test]
    fn analysis_settings_fields_are_all_listed_and_read_as_serde_reads_them() {
        lists_every_field::<AnalysisSettings>();
        reads_each_field_as_serde::<AnalysisSettings>();
    }

    #[test]
    fn what_serde_refuses_is_refused() {
        for (text, says) in [
            (r#"{"fps":"30"}"#, "invalid type"),
            (r#"{"fps":null}"#, "invalid type"),
            (r#"{"median_pulses":5.0}"#, "invalid type"),
            (r#"{"median_pulses":-5}"#, "invalid value"),
            (r#"{"detect_closures":1}"#, "invalid type"),
            (r#"{"fps":30,"fps":24}"#, "duplicate field `fps`"),
            (r#"{"frames_per_second":30}"#, "unknown field `frames_per_second`"),
            ("30", "expected an object"),
            ("{", "expected a member name"),
            (r#"{"fps":30} x"#, "trailing"),
        ] {
            assert!(serde_json::from_str::<TimelineSettings>(text).is_err(), "serde reads {text}");
            let e = from_str::<TimelineSettings>(text).unwrap_err();
            assert!(e.contains(says), "{text}: {e}");
        }
        // serde reads the nested fields; this reader leaves them to the full build.
        let e = from_str::<TimelineSettings>(r#"{"detector":{}}"#).unwrap_err();
        assert!(e.contains("read by the full module only"), "{e}");
        let e = from_str::<AnalysisSettings>(r#"{"spectrum":"energy"}"#).unwrap_err();
        assert!(e.contains("unknown variant `energy`"), "{e}");
    }

    #[test]
    fn analysis_settings_are_written_as_serde_writes_them() {
        let odd = AnalysisSettings {
            min_f0_hz: 75.5,
            pre_emphasis: 1e-7,
            spectrum: SpectrumDensity::Power,
            ..AnalysisSettings::default()
        };
        for s in [AnalysisSettings::default(), odd] {
            let text = analysis_settings_json(&s);
            assert_eq!(text, crate::json::to_string(&s).unwrap());
            assert_eq!(text, serde_json::to_string(&s).unwrap());
            assert_eq!(from_str::<AnalysisSettings>(&text).unwrap(), s);
        }
    }
}
