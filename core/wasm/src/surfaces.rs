//! What the web views draw of a model: its training clusters, the Delaunay triangulation of
//! the predictor surfaces, the moment space R, heat-map grids of the four surfaces, and a
//! file's track mapped into the model's coordinates (speaker adaptation) with the surface
//! values along it.
//!
//! Everything leaves as flat typed arrays (interleaved `mean_khz, variance_khz2` pairs,
//! index triples, four values per point in `PARAM_NAMES` order), so the page builds no
//! object per point. [`ModelView`] holds a validated model; nothing here panics.
//!
//! ```js
//! const view = new ModelView();              // the built-in model, or new ModelView(json)
//! const grid = view.grid(96, 64);            // 4 planes of 96 × 64 values
//! const xy = view.adapt_track(t_s, period_s, mean_khz, variance_khz2);
//! const values = view.evaluate_track(xy);    // jaw, flare, edges, corners per pulse
//! ```

use lipsurf_core::model::{Model, SpeakerStats};
use lipsurf_core::surface::VertexOrigin;
use lipsurf_core::{Error, Pulse};
use wasm_bindgen::prelude::*;

use crate::js_error;

/// A model, read for drawing.
#[wasm_bindgen]
pub struct ModelView {
    model: Model,
}

#[wasm_bindgen]
impl ModelView {
    /// The built-in model when `model_json` is absent, else the given `lipsurf-model`
    /// document (validated; the error names what is wrong).
    #[wasm_bindgen(constructor)]
    pub fn new(model_json: Option<String>) -> Result<ModelView, JsError> {
        let model = match model_json.as_deref() {
            #[cfg(feature = "full")]
            Some(text) => Model::from_json(text),
            #[cfg(not(feature = "full"))]
            Some(_) => Err(Error::Model("this build of the module reads only the built-in model".into())),
            None => crate::model::builtin_model(),
        };
        model.map(|model| ModelView { model }).map_err(js_error)
    }

    /// The model's name.
    #[wasm_bindgen(getter)]
    pub fn name(&self) -> String {
        self.model.doc().name.clone()
    }

    /// Ids of the training sounds (`aa`, `ee`, …) in document order; the other per-sound
    /// arrays follow this order.
    pub fn sound_ids(&self) -> Vec<String> {
        self.model.doc().sounds.iter().map(|s| s.id.clone()).collect()
    }

    /// Robust centre of each sound's cluster, interleaved `mean_khz, variance_khz2`.
    pub fn sound_centers(&self) -> Vec<f64> {
        self.model.doc().sounds.iter().flat_map(|s| s.center).collect()
    }

    /// Robust spread (σ) of each sound's cluster on each axis, interleaved.
    pub fn sound_spreads(&self) -> Vec<f64> {
        self.model.doc().sounds.iter().flat_map(|s| s.spread).collect()
    }

    /// The mouth values of each sound (its row of the parameter table), four per sound.
    pub fn sound_values(&self) -> Vec<f32> {
        self.model.table().iter().flat_map(|(_, p)| p.to_array()).collect()
    }

    /// Every representative point of every cluster, interleaved `mean_khz, variance_khz2`.
    pub fn cluster_points(&self) -> Vec<f64> {
        self.model.doc().sounds.iter().flat_map(|s| s.points.iter().flatten().copied()).collect()
    }

    /// For each point of [`Self::cluster_points`], the index of its sound in [`Self::sound_ids`].
    pub fn cluster_point_sounds(&self) -> Vec<u8> {
        let sounds = &self.model.doc().sounds;
        // Models have at most the eight training sounds; saturate rather than wrap anyway.
        sounds
            .iter()
            .enumerate()
            .flat_map(|(i, s)| std::iter::repeat_n(u8::try_from(i).unwrap_or(u8::MAX), s.points.len()))
            .collect()
    }

    /// Vertices of the triangulation (data points and the frame on R's boundary),
    /// interleaved `mean_khz, variance_khz2`, in the order [`Self::triangles`] indexes.
    pub fn vertices(&self) -> Vec<f64> {
        self.model.surfaces().vertices().iter().flat_map(|v| [v.mean_khz, v.variance_khz2]).collect()
    }

    /// 1 for a vertex that is a data point, 0 for one of the boundary frame.
    pub fn vertex_is_data(&self) -> Vec<u8> {
        let vertices = self.model.surfaces().vertices();
        vertices.iter().map(|v| u8::from(matches!(v.origin, VertexOrigin::Data(_)))).collect()
    }

    /// The triangles, three vertex indices each (counter-clockwise).
    pub fn triangles(&self) -> Vec<u32> {
        self.model.surfaces().triangles().into_iter().flatten().collect()
    }

    /// The moment space R: `[mean_min_khz, mean_max_khz, variance_min_khz2, variance_max_khz2]`.
    pub fn rect(&self) -> Vec<f64> {
        let r = self.model.surfaces().rect();
        vec![r.mean_min_khz, r.mean_max_khz, r.variance_min_khz2, r.variance_max_khz2]
    }

    /// The four surfaces sampled at the centres of an `nx` × `ny` grid over R: four planes
    /// (jaw, flare, edges, corners) of `nx * ny` values, each row by row from the lowest
    /// variance up, each row from the lowest mean up (value `p * nx * ny + iy * nx + ix`).
    pub fn grid(&self, nx: u32, ny: u32) -> Result<Vec<f32>, JsError> {
        self.grid_planes(nx as usize, ny as usize).map_err(js_error)
    }

    /// A file's pulses in the model's coordinates: the speaker map fitted to these pulses
    /// (the model's adaptation settings; identity when adaptation is off) applied to each,
    /// interleaved `mean_khz, variance_khz2`. This is where the predictor reads each pulse,
    /// so it is what the surfaces are drawn against. Non-finite moments stay NaN.
    pub fn adapt_track(
        &self,
        t_s: &[f64],
        period_s: &[f64],
        mean_khz: &[f64],
        variance_khz2: &[f64],
    ) -> Result<Vec<f64>, JsError> {
        self.adapted(t_s, period_s, mean_khz, variance_khz2).map_err(js_error)
    }

    /// The four surface values at each interleaved `mean_khz, variance_khz2` point (as from
    /// [`Self::adapt_track`]), four per point; a NaN point gets NaN values.
    pub fn evaluate_track(&self, points: &[f64]) -> Result<Vec<f32>, JsError> {
        self.evaluated(points).map_err(js_error)
    }
}

/// The fallible parts in core terms, so they are tested natively (a `JsError` can only be
/// made on wasm32).
impl ModelView {
    fn grid_planes(&self, nx: usize, ny: usize) -> lipsurf_core::Result<Vec<f32>> {
        let cells = self.model.surfaces().sample_grid(nx, ny)?;
        let n = cells.len();
        // `sample_grid` refuses more than `MAX_GRID_CELLS` cells, so 4 n cannot overflow.
        let mut planes = vec![0.0f32; 4 * n];
        for (i, values) in cells.iter().enumerate() {
            for (p, v) in values.iter().enumerate() {
                planes[p * n + i] = *v;
            }
        }
        Ok(planes)
    }

    fn adapted(
        &self,
        t_s: &[f64],
        period_s: &[f64],
        mean_khz: &[f64],
        variance_khz2: &[f64],
    ) -> lipsurf_core::Result<Vec<f64>> {
        let n = t_s.len();
        if period_s.len() != n || mean_khz.len() != n || variance_khz2.len() != n {
            return Err(Error::InvalidInput(format!(
                "pulse columns differ in length (t_s {n}, period_s {}, mean_khz {}, variance_khz2 {})",
                period_s.len(),
                mean_khz.len(),
                variance_khz2.len()
            )));
        }
        let pulses: Vec<Pulse> = (0..n)
            .map(|i| Pulse {
                t_s: t_s[i],
                period_s: period_s[i],
                f0_hz: if period_s[i] > 0.0 { 1.0 / period_s[i] } else { f64::NAN },
                mean_khz: mean_khz[i],
                variance_khz2: variance_khz2[i],
            })
            .collect();
        let adaptation = self.model.adaptation_for(SpeakerStats::from_pulses(&pulses).as_ref());
        Ok(pulses
            .iter()
            .flat_map(|p| {
                if p.mean_khz.is_finite() && p.variance_khz2.is_finite() {
                    let (m, v) = adaptation.apply(p.mean_khz, p.variance_khz2);
                    [m, v]
                } else {
                    [f64::NAN; 2]
                }
            })
            .collect())
    }

    fn evaluated(&self, points: &[f64]) -> lipsurf_core::Result<Vec<f32>> {
        if !points.len().is_multiple_of(2) {
            return Err(Error::InvalidInput(format!(
                "points must be interleaved mean, variance pairs; got {} numbers",
                points.len()
            )));
        }
        let surfaces = self.model.surfaces();
        let values = surfaces.evaluate_track(points.chunks_exact(2).map(|p| (p[0], p[1])));
        Ok(points
            .chunks_exact(2)
            .zip(values)
            .flat_map(|(p, v)| if p[0].is_finite() && p[1].is_finite() { v } else { [f32::NAN; 4] })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn builtin() -> ModelView {
        ModelView { model: Model::builtin().expect("built-in model loads") }
    }

    #[test]
    fn arrays_agree_in_length() {
        let view = builtin();
        let sounds = view.sound_ids().len();
        assert!(sounds >= 2);
        assert_eq!(view.sound_centers().len(), 2 * sounds);
        assert_eq!(view.sound_spreads().len(), 2 * sounds);
        assert_eq!(view.sound_values().len(), 4 * sounds);
        let points = view.cluster_points().len() / 2;
        assert_eq!(view.cluster_point_sounds().len(), points);
        assert!(view.cluster_point_sounds().iter().all(|&s| (s as usize) < sounds));
        let vertices = view.vertices().len() / 2;
        assert_eq!(view.vertex_is_data().len(), vertices);
        let data_vertices = view.vertex_is_data().iter().filter(|&&d| d == 1).count();
        assert_eq!(data_vertices, view.model.surfaces().data_point_count());
        let triangles = view.triangles();
        assert_eq!(triangles.len() % 3, 0);
        assert!(triangles.iter().all(|&i| (i as usize) < vertices));
        // Euler: a triangulated rectangle with V vertices and h on the hull has 2V - h - 2 faces.
        let hull = vertices - data_vertices;
        assert_eq!(triangles.len() / 3, 2 * vertices - hull - 2);
    }

    #[test]
    fn grid_is_plane_major_and_matches_evaluate() {
        let view = builtin();
        let (nx, ny) = (7usize, 5usize);
        let grid = view.grid_planes(nx, ny).unwrap();
        assert_eq!(grid.len(), 4 * nx * ny);
        let r = view.model.surfaces().rect();
        for (ix, iy) in [(0, 0), (6, 0), (3, 2), (6, 4)] {
            let m = r.mean_min_khz + (ix as f64 + 0.5) / nx as f64 * (r.mean_max_khz - r.mean_min_khz);
            let v = r.variance_min_khz2
                + (iy as f64 + 0.5) / ny as f64 * (r.variance_max_khz2 - r.variance_min_khz2);
            let want = view.model.surfaces().evaluate(m, v);
            for (p, w) in want.iter().enumerate() {
                let got = grid[p * nx * ny + iy * nx + ix];
                assert!((got - w).abs() < 1e-5, "param {p} at ({ix}, {iy}): {got} vs {w}");
            }
        }
    }

    #[test]
    fn cluster_centres_evaluate_near_their_table_rows() {
        // Each sound's own points carry its table row, so its centre lands near that row.
        let view = builtin();
        let centers = view.sound_centers();
        let values = view.evaluated(&centers).unwrap();
        let table = view.sound_values();
        assert_eq!(values.len(), table.len());
        let mean_error: f32 =
            values.iter().zip(&table).map(|(a, b)| (a - b).abs()).sum::<f32>() / values.len() as f32;
        assert!(mean_error < 0.35, "mean |surface - table| at the centres is {mean_error}");
    }

    #[test]
    fn adapt_track_keeps_nan_and_length() {
        let view = builtin();
        let t: Vec<f64> = (0..40).map(|i| i as f64 * 0.008).collect();
        let period = vec![0.008; 40];
        let mut mean: Vec<f64> = (0..40).map(|i| 1.4 + 0.01 * i as f64).collect();
        let var = vec![1.2; 40];
        mean[7] = f64::NAN;
        let xy = view.adapted(&t, &period, &mean, &var).unwrap();
        assert_eq!(xy.len(), 80);
        assert!(xy[14].is_nan() && xy[15].is_nan());
        assert!(xy.iter().enumerate().filter(|(i, _)| i / 2 != 7).all(|(_, v)| v.is_finite()));
        let values = view.evaluated(&xy).unwrap();
        assert_eq!(values.len(), 160);
        assert!(values[28..32].iter().all(|v| v.is_nan()));
        assert!(values[..28].iter().all(|v| v.is_finite() && (-1.0..=1.0).contains(v)));
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let view = builtin();
        assert!(view.adapted(&[0.0], &[], &[1.5], &[1.2]).is_err());
        assert!(view.evaluated(&[1.5, 1.2, 1.3]).is_err());
        assert!(view.grid_planes(1 << 13, 1 << 13).is_err());
        assert_eq!(view.grid_planes(0, 3).unwrap().len(), 0);
        assert_eq!(view.adapted(&[], &[], &[], &[]).unwrap().len(), 0);
    }
}
