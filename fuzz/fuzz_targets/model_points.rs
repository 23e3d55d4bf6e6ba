//! The built-in model's document with its point sets, parameter table and surface
//! settings replaced by arbitrary ones (collinear, single, duplicate, huge, NaN points…):
//! `Model::from_doc` refuses the document with a message, or builds surfaces that give
//! finite values everywhere, inside R and out.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lipsurf_core::model::{Model, ModelDoc, Sound};
use lipsurf_fuzz::Bytes;
use std::sync::OnceLock;

fn builtin_doc() -> &'static ModelDoc {
    static DOC: OnceLock<ModelDoc> = OnceLock::new();
    DOC.get_or_init(|| Model::builtin().expect("built-in model").doc().clone())
}

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes::new(data);
    let mut doc = builtin_doc().clone();
    let sounds = (b.u8() % 9) as usize;
    doc.sounds.truncate(sounds);
    for cluster in &mut doc.sounds {
        if b.bool() {
            let id = Sound::ALL[b.u8() as usize % Sound::ALL.len()];
            cluster.id = id.id().to_string();
        }
        let n = (b.u8() % 12) as usize;
        cluster.points.clear();
        // Points on a small lattice collide and line up often; wild ones hit the edges.
        let lattice = b.bool();
        for _ in 0..n {
            let p = if lattice {
                [0.5 + 0.25 * (b.u8() % 8) as f64, 0.5 + 0.25 * (b.u8() % 8) as f64]
            } else {
                [b.f64_wild(-1.0, 5.0), b.f64_wild(-1.0, 5.0)]
            };
            cluster.points.push(p);
        }
        if b.bool() {
            cluster.center = [b.f64_wild(0.0, 4.0), b.f64_wild(0.0, 4.0)];
            cluster.spread = [b.f64_wild(0.0, 1.0), b.f64_wild(0.0, 1.0)];
        }
    }
    if b.bool() {
        for params in doc.parameters.values_mut() {
            *params = b.params_wild();
        }
    }
    if b.bool() {
        doc.surface.margin_fraction = b.f64_wild(0.0, 2.0);
        doc.surface.min_margin = b.f64_wild(0.0, 1.0);
        doc.surface.boundary_points_per_side = b.u16() as u32 % 64;
        doc.surface.boundary_smoothing_passes = b.u16() as u32 % 64;
    }
    if b.bool() {
        doc.analysis.band_max_khz = b.f64_wild(0.0, 8.0);
    }
    let Ok(model) = Model::from_doc(doc) else { return };
    lipsurf_fuzz::check_model(&model);
    // And wherever a pulse may land.
    for _ in 0..8 {
        let (m, v) = (b.f64_wild(-2.0, 8.0), b.f64_wild(-2.0, 8.0));
        let values = model.surfaces().evaluate(m, v);
        if m.is_finite() && v.is_finite() {
            assert!(values.iter().all(|x| x.is_finite()), "surfaces at ({m}, {v}): {values:?}");
        }
    }
});
