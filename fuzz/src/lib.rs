//! Shared by the fuzz targets: a reader that turns the fuzzer's bytes into numbers (zeros
//! once the bytes run out, so every input is usable), and the output checks every target
//! applies — whatever comes out must be finite.

use lipsurf_core::{Analysis, MouthParams};

/// Reads numbers off the front of the fuzzer's bytes.
pub struct Bytes<'a> {
    data: &'a [u8],
}

impl<'a> Bytes<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        Bytes { data }
    }

    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// What has not been read yet.
    pub fn rest(&self) -> &'a [u8] {
        self.data
    }

    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        let n = N.min(self.data.len());
        out[..n].copy_from_slice(&self.data[..n]);
        self.data = &self.data[n..];
        out
    }

    pub fn u8(&mut self) -> u8 {
        self.take::<1>()[0]
    }

    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.take())
    }

    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }

    pub fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }

    /// A value in `lo..=hi` in 65 536 steps.
    pub fn f64_in(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.u16() as f64 / u16::MAX as f64
    }

    /// Mostly a value in `lo..=hi`; one time in eight a hostile one (NaN, ±inf, huge,
    /// tiny, negative zero, or any bit pattern).
    pub fn f64_wild(&mut self, lo: f64, hi: f64) -> f64 {
        match self.u8() {
            0..=223 => self.f64_in(lo, hi),
            224..=227 => f64::NAN,
            228..=230 => f64::INFINITY,
            231..=233 => f64::NEG_INFINITY,
            234..=236 => 1e300,
            237..=239 => -1e300,
            240..=242 => 1e-310,
            243..=245 => -0.0,
            _ => f64::from_le_bytes(self.take()),
        }
    }

    pub fn f32_wild(&mut self, lo: f32, hi: f32) -> f32 {
        self.f64_wild(lo as f64, hi as f64) as f32
    }

    pub fn params_wild(&mut self) -> MouthParams {
        MouthParams::new(
            self.f32_wild(0.0, 1.0),
            self.f32_wild(-1.0, 1.0),
            self.f32_wild(-1.0, 1.0),
            self.f32_wild(-1.0, 1.0),
        )
    }
}

/// Every number of an analysis is finite and in order.
pub fn check_analysis(a: &Analysis) {
    assert!(a.duration_s.is_finite() && a.duration_s >= 0.0, "duration {}", a.duration_s);
    for (i, s) in a.segments.iter().enumerate() {
        assert!(s.start_s.is_finite() && s.end_s.is_finite() && s.start_s <= s.end_s, "segment {i}: {s:?}");
    }
    for (i, p) in a.pulses.iter().enumerate() {
        assert!(
            p.t_s.is_finite()
                && p.period_s.is_finite()
                && p.period_s > 0.0
                && p.f0_hz.is_finite()
                && p.mean_khz.is_finite()
                && p.variance_khz2.is_finite(),
            "pulse {i}: {p:?}"
        );
    }
    for (i, f) in a.frames.iter().enumerate() {
        assert!(
            f.t_s.is_finite() && !f.level_db.is_nan() && !f.periodicity.is_nan() && !f.centroid_khz.is_nan(),
            "acoustic frame {i}: {f:?}"
        );
    }
}

/// Mouth values are finite.
pub fn check_params(what: &str, params: &[MouthParams]) {
    for (i, p) in params.iter().enumerate() {
        assert!(p.to_array().iter().all(|v| v.is_finite()), "{what} {i}: {p:?}");
    }
}

/// A loaded model's surfaces are finite over a grid of R and beyond it, and so are its
/// predictions for a short steady vowel.
pub fn check_model(model: &lipsurf_core::model::Model) {
    let grid = model.surfaces().sample_grid(9, 7).expect("a small grid");
    for (i, v) in grid.iter().enumerate() {
        assert!(v.iter().all(|x| x.is_finite()), "grid cell {i}: {v:?}");
    }
    let r = model.surfaces().rect();
    for (m, v) in [
        (r.mean_min_khz - 1.0, r.variance_min_khz2 - 1.0),
        (r.mean_max_khz + 1.0, r.variance_max_khz2 + 1.0),
        (0.0, 0.0),
        (1e6, -1e6),
    ] {
        let values = model.surfaces().evaluate(m, v);
        assert!(values.iter().all(|x| x.is_finite()), "surfaces at ({m}, {v}): {values:?}");
    }
    let pulses: Vec<lipsurf_core::Pulse> = (0..40)
        .map(|i| lipsurf_core::Pulse {
            t_s: 0.1 + i as f64 * 0.005,
            period_s: 0.005,
            f0_hz: 200.0,
            mean_khz: 1.3 + 0.02 * (i % 5) as f64,
            variance_khz2: 1.1 + 0.01 * (i % 3) as f64,
        })
        .collect();
    let analysis = Analysis {
        sample_rate_hz: 16_000,
        duration_s: 0.5,
        segments: vec![lipsurf_core::Segment {
            start_s: 0.0,
            end_s: 0.5,
            kind: lipsurf_core::SegmentKind::Voiced,
        }],
        pulses,
        frames: Vec::new(),
    };
    check_params("prediction", &model.predict(&analysis));
}
