//! Predictor surfaces (paper §3–4): one Delaunay triangulation over the representative
//! moment points of the training sounds, carrying the four mouth parameters per vertex.
//!
//! # Construction
//! * The moment space R is the bounding box of the data points plus a margin on each side
//!   ([`SurfaceSettings::margin_fraction`] of the box's extent, at least
//!   [`SurfaceSettings::min_margin`]), or a rectangle given by the caller.
//! * Points are placed evenly along the boundary of R. Each takes the values of its nearest
//!   data point, and the boundary values are then smoothed along the boundary (a few passes
//!   of a circular `[1, 2, 1] / 4` filter) so that the frame holds no steps where the nearest
//!   point changes. With the frame in place the triangulation covers all of R, so even one
//!   point or collinear points give a well defined surface.
//! * The triangulation is built in coordinates where R is the unit square. Moment means are
//!   in kHz and variances in kHz²; normalising makes the triangle shapes (and the nearest
//!   point of each boundary point) independent of that choice of units.
//!
//! # Interpolation: barycentric, not natural neighbour
//! Inside R a value is the barycentric (linear) interpolation over the containing triangle.
//! Spade also offers Sibson's natural-neighbour interpolation, which is smoother across
//! triangle edges; we chose barycentric because
//! * it is continuous (C0) everywhere and reproduces every vertex value exactly, which is all
//!   the paper asks of the DTI surface — the timeline smooths frames afterwards, so the kinks
//!   along triangle edges that natural neighbour would round off are never visible;
//! * it is a convex combination of three vertex values, so a surface can never leave the
//!   range of its table (natural neighbour is also convex, but needs many neighbours);
//! * it is about three times cheaper (spade's own figures: 103 ns vs 307 ns per value with a
//!   good hint), and it lets the track walk reuse the previous triangle.
//!
//! # Sequential evaluation
//! Spade builds the triangulation and answers fresh queries ([`PredictorSurfaces::evaluate`]
//! uses `locate`). Along a track, consecutive pulses are close, so the previous triangle is
//! the hint: the triangles are copied once into a flat array with each one's barycentric map,
//! values and neighbours, and a query walks from the hinted triangle towards the point
//! (crossing the edge opposite the most negative barycentric weight — a visibility walk,
//! which terminates on a Delaunay triangulation). A pulse in the same triangle costs one
//! 2×2 multiply; one a few triangles away, a few more. Spade's own `locate_with_hint`
//! restarts from a vertex with exact predicates and measured ~150 ns per pulse here, over the
//! 100 ns budget for all four parameters; the walk measured well under it (see
//! `benches/surfaces.rs`). Should a walk ever fail to settle, spade locates the point afresh.
//!
//! Outside R a query is clamped to R (the nearest point of R), which keeps the surface
//! continuous across the boundary. Non-finite queries evaluate at the centre of R.

use crate::{Error, Result};
use spade::{DelaunayTriangulation, HasPosition, Point2, PositionInTriangulation, Triangulation};
use std::sync::Arc;

/// One input point: a position in the moment plane and the four mouth parameters there
/// (in [`crate::PARAM_NAMES`] order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    pub mean_khz: f64,
    pub variance_khz2: f64,
    pub values: [f32; 4],
}

/// How the frame around the data is made.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SurfaceSettings {
    /// Margin added on each side of the data's bounding box, as a fraction of its extent.
    pub margin_fraction: f64,
    /// Smallest margin on each side, in the axis' units (kHz for the mean, kHz² for the variance),
    /// so a single point or a line of points still gets a proper rectangle.
    pub min_margin: f64,
    /// Boundary points per side of R, corners included.
    pub boundary_points_per_side: u32,
    /// Passes of the `[1, 2, 1] / 4` smoothing filter along the boundary.
    pub boundary_smoothing_passes: u32,
}

impl Default for SurfaceSettings {
    fn default() -> Self {
        SurfaceSettings {
            margin_fraction: 0.2,
            min_margin: 0.1,
            boundary_points_per_side: 12,
            boundary_smoothing_passes: 3,
        }
    }
}

impl SurfaceSettings {
    /// Checks that every setting is usable; the message names the bad one.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidInput(m));
        if !(self.margin_fraction.is_finite() && (0.0..=10.0).contains(&self.margin_fraction)) {
            return bad(format!("surface margin_fraction must be in 0..10, got {}", self.margin_fraction));
        }
        if !(self.min_margin.is_finite() && self.min_margin > 0.0 && self.min_margin <= 10.0) {
            return bad(format!("surface min_margin must be in (0, 10], got {}", self.min_margin));
        }
        if !(2..=1000).contains(&self.boundary_points_per_side) {
            return bad(format!(
                "surface boundary_points_per_side must be in 2..1000, got {}",
                self.boundary_points_per_side
            ));
        }
        if self.boundary_smoothing_passes > 1000 {
            return bad(format!(
                "surface boundary_smoothing_passes must be at most 1000, got {}",
                self.boundary_smoothing_passes
            ));
        }
        Ok(())
    }
}

/// The moment space R: a rectangle in the (mean, variance) plane.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MomentRect {
    pub mean_min_khz: f64,
    pub mean_max_khz: f64,
    pub variance_min_khz2: f64,
    pub variance_max_khz2: f64,
}

impl MomentRect {
    /// The rectangle, checked: finite and of positive extent on both axes.
    pub fn new(mean_khz: [f64; 2], variance_khz2: [f64; 2]) -> Result<MomentRect> {
        let r = MomentRect {
            mean_min_khz: mean_khz[0],
            mean_max_khz: mean_khz[1],
            variance_min_khz2: variance_khz2[0],
            variance_max_khz2: variance_khz2[1],
        };
        let ok = [r.mean_min_khz, r.mean_max_khz, r.variance_min_khz2, r.variance_max_khz2]
            .iter()
            .all(|v| v.is_finite())
            && r.mean_max_khz > r.mean_min_khz
            && r.variance_max_khz2 > r.variance_min_khz2;
        if !ok {
            return Err(Error::InvalidInput(format!(
                "moment rectangle must be finite with min < max on both axes, got mean {} to {} kHz, variance {} to {} kHz²",
                mean_khz[0], mean_khz[1], variance_khz2[0], variance_khz2[1]
            )));
        }
        Ok(r)
    }

    pub fn contains(&self, mean_khz: f64, variance_khz2: f64) -> bool {
        (self.mean_min_khz..=self.mean_max_khz).contains(&mean_khz)
            && (self.variance_min_khz2..=self.variance_max_khz2).contains(&variance_khz2)
    }

    /// The nearest point of R; non-finite coordinates go to the centre.
    pub fn clamp(&self, mean_khz: f64, variance_khz2: f64) -> (f64, f64) {
        let c = |v: f64, lo: f64, hi: f64| if v.is_finite() { v.clamp(lo, hi) } else { 0.5 * (lo + hi) };
        (
            c(mean_khz, self.mean_min_khz, self.mean_max_khz),
            c(variance_khz2, self.variance_min_khz2, self.variance_max_khz2),
        )
    }

    /// Position in coordinates where R is the unit square (no clamping).
    #[inline]
    fn unit_of(&self, mean_khz: f64, variance_khz2: f64) -> Point2<f64> {
        Point2::new(
            (mean_khz - self.mean_min_khz) / (self.mean_max_khz - self.mean_min_khz),
            (variance_khz2 - self.variance_min_khz2) / (self.variance_max_khz2 - self.variance_min_khz2),
        )
    }

    fn point_at(&self, p: Point2<f64>) -> (f64, f64) {
        (
            self.mean_min_khz + p.x * (self.mean_max_khz - self.mean_min_khz),
            self.variance_min_khz2 + p.y * (self.variance_max_khz2 - self.variance_min_khz2),
        )
    }
}

/// Where a vertex of the triangulation came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VertexOrigin {
    /// The data point with this index in the slice given to [`PredictorSurfaces::build`]
    /// (the first of them when several coincide).
    Data(usize),
    /// A point on the boundary of R.
    Boundary,
}

/// A vertex, for drawing the triangulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceVertex {
    pub mean_khz: f64,
    pub variance_khz2: f64,
    pub values: [f32; 4],
    pub origin: VertexOrigin,
}

#[derive(Debug, Clone, Copy)]
struct Vertex {
    /// Unit-square coordinates.
    position: Point2<f64>,
    values: [f32; 4],
    origin: VertexOrigin,
}

impl HasPosition for Vertex {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.position
    }
}

/// The four predictor surfaces over R.
#[derive(Debug, Clone)]
pub struct PredictorSurfaces {
    triangulation: DelaunayTriangulation<Vertex>,
    rect: MomentRect,
    data_points: usize,
    /// The inner faces, flat, for the hinted walk.
    faces: Vec<MeshFace>,
    /// Index into `faces` for each spade face index (`NO_FACE` for the outer face).
    face_of: Vec<u32>,
}

const NO_FACE: u32 = u32::MAX;

/// One triangle of the walk: barycentric map, vertex values and neighbours.
#[derive(Debug, Clone, Copy)]
struct MeshFace {
    /// Affine map from unit coordinates to the first two barycentric coordinates.
    origin: Point2<f64>,
    inv: [[f64; 2]; 2],
    values: [[f32; 4]; 3],
    /// The face across the edge opposite vertex k (`NO_FACE` on the hull).
    neighbours: [u32; 3],
}

/// State a sequential evaluation carries from one pulse to the next: the triangle of the
/// previous pulse, where the next search starts. One hint belongs to one surface set
/// (a hint from another set is detected by its range and ignored).
#[derive(Debug, Clone, Copy)]
pub struct TrackHint {
    face: u32,
}

impl Default for TrackHint {
    fn default() -> Self {
        TrackHint { face: NO_FACE }
    }
}

impl TrackHint {
    /// Forget the previous location (e.g. after a seek).
    pub fn reset(&mut self) {
        *self = TrackHint::default();
    }
}

/// Most cells [`PredictorSurfaces::sample_grid`] fills in one call (4096 × 4096).
pub const MAX_GRID_CELLS: usize = 1 << 24;

impl PredictorSurfaces {
    /// Build the surfaces with R = bounding box of `points` plus the settings' margin.
    ///
    /// Errors: no points, a non-finite coordinate or value, or two points at the same
    /// position with different values. Exact duplicates with equal values are merged.
    pub fn build(points: &[SurfacePoint], settings: &SurfaceSettings) -> Result<PredictorSurfaces> {
        settings.validate()?;
        check_points(points)?;
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points {
            for (k, v) in [p.mean_khz, p.variance_khz2].into_iter().enumerate() {
                lo[k] = lo[k].min(v);
                hi[k] = hi[k].max(v);
            }
        }
        let margin = |k: usize| ((hi[k] - lo[k]) * settings.margin_fraction).max(settings.min_margin);
        let rect =
            MomentRect::new([lo[0] - margin(0), hi[0] + margin(0)], [lo[1] - margin(1), hi[1] + margin(1)])?;
        Self::build_in(points, rect, settings)
    }

    /// Build the surfaces over a given R. Every point must lie strictly inside it.
    pub fn build_in(
        points: &[SurfacePoint],
        rect: MomentRect,
        settings: &SurfaceSettings,
    ) -> Result<PredictorSurfaces> {
        settings.validate()?;
        check_points(points)?;
        let rect = MomentRect::new(
            [rect.mean_min_khz, rect.mean_max_khz],
            [rect.variance_min_khz2, rect.variance_max_khz2],
        )?;
        let mut data: Vec<Vertex> = Vec::with_capacity(points.len());
        for (i, p) in points.iter().enumerate() {
            let inside = p.mean_khz > rect.mean_min_khz
                && p.mean_khz < rect.mean_max_khz
                && p.variance_khz2 > rect.variance_min_khz2
                && p.variance_khz2 < rect.variance_max_khz2;
            if !inside {
                return Err(Error::InvalidInput(format!(
                    "point {i} at ({}, {}) lies on or outside the moment rectangle (mean {} to {} kHz, variance {} to {} kHz²)",
                    p.mean_khz, p.variance_khz2, rect.mean_min_khz, rect.mean_max_khz, rect.variance_min_khz2, rect.variance_max_khz2
                )));
            }
            data.push(Vertex {
                position: rect.unit_of(p.mean_khz, p.variance_khz2),
                values: p.values,
                origin: VertexOrigin::Data(i),
            });
        }
        let data = merge_duplicates(data, points)?;
        let data_points = data.len();

        let boundary = boundary_vertices(&data, settings);
        let mut triangulation = DelaunayTriangulation::<Vertex>::new();
        for v in data.into_iter().chain(boundary) {
            triangulation
                .insert(v)
                .map_err(|e| Error::InvalidInput(format!("cannot triangulate the points: {e:?}")))?;
        }
        let (faces, face_of) = mesh_of(&triangulation);
        Ok(PredictorSurfaces { triangulation, rect, data_points, faces, face_of })
    }

    /// The moment space R the surfaces cover.
    pub fn rect(&self) -> MomentRect {
        self.rect
    }

    /// Number of distinct data points (after merging exact duplicates).
    pub fn data_point_count(&self) -> usize {
        self.data_points
    }

    /// The four values at a point, locating it from scratch with spade (use
    /// [`Self::evaluate_hinted`] or a [`SurfaceEvaluator`] along a track).
    pub fn evaluate(&self, mean_khz: f64, variance_khz2: f64) -> [f32; 4] {
        let (m, v) = self.rect.clamp(mean_khz, variance_khz2);
        let p = self.rect.unit_of(m, v);
        self.locate_and_interpolate(p, &mut TrackHint::default())
    }

    /// The four values at a point, walking from the triangle in `hint` and updating it.
    #[inline]
    pub fn evaluate_hinted(&self, mean_khz: f64, variance_khz2: f64, hint: &mut TrackHint) -> [f32; 4] {
        let (m, v) = self.rect.clamp(mean_khz, variance_khz2);
        let p = self.rect.unit_of(m, v);
        if (hint.face as usize) < self.faces.len() {
            if let Some((f, w)) = self.walk(p, hint.face) {
                hint.face = f;
                return self.faces[f as usize].combine(w);
            }
        }
        self.locate_and_interpolate(p, hint)
    }

    /// Visibility walk from face `start` to the face containing `p`: the face and the
    /// (clamped, normalised) barycentric weights, or `None` if it does not settle.
    #[inline]
    fn walk(&self, p: Point2<f64>, start: u32) -> Option<(u32, [f64; 3])> {
        let mut f = start;
        // A walk on a Delaunay triangulation visits each face at most once.
        for _ in 0..=self.faces.len() {
            let face = &self.faces[f as usize];
            let w = face.weights(p);
            let mut k = if w[0] < w[1] { 0 } else { 1 };
            if w[2] < w[k] {
                k = 2;
            }
            if w[k] >= -1e-12 {
                return Some((f, if w[k] < 0.0 { normalised(w) } else { w }));
            }
            match face.neighbours[k] {
                // Outside the hull only by rounding (queries are clamped to R): clamp.
                NO_FACE => return Some((f, normalised(w))),
                n => f = n,
            }
        }
        None
    }

    fn locate_and_interpolate(&self, p: Point2<f64>, hint: &mut TrackHint) -> [f32; 4] {
        let t = &self.triangulation;
        if p.x.is_nan() || p.y.is_nan() {
            return self.locate_and_interpolate(Point2::new(0.5, 0.5), hint);
        }
        match t.locate(p) {
            PositionInTriangulation::OnVertex(h) => {
                hint.face = t
                    .vertex(h)
                    .out_edges()
                    .find_map(|e| e.face().as_inner())
                    .map_or(NO_FACE, |f| self.face_of[f.fix().index()]);
                t.vertex(h).data().values
            }
            PositionInTriangulation::OnEdge(e) => {
                let edge = t.directed_edge(e);
                let [a, b] = edge.vertices();
                hint.face = edge
                    .face()
                    .as_inner()
                    .or_else(|| edge.rev().face().as_inner())
                    .map_or(NO_FACE, |f| self.face_of[f.fix().index()]);
                let (pa, pb) = (a.position(), b.position());
                let (dx, dy) = (pb.x - pa.x, pb.y - pa.y);
                let s = (((p.x - pa.x) * dx + (p.y - pa.y) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
                blend2(&a.data().values, &b.data().values, s)
            }
            PositionInTriangulation::OnFace(f) => {
                let i = self.face_of[f.index()];
                hint.face = i;
                let face = &self.faces[i as usize];
                face.combine(normalised(face.weights(p)))
            }
            // Cannot happen for a clamped query (R is the convex hull); answer with the
            // nearest vertex rather than fail.
            PositionInTriangulation::OutsideOfConvexHull(_) | PositionInTriangulation::NoTriangulation => {
                hint.face = NO_FACE;
                t.nearest_neighbor(p).map_or([0.0; 4], |v| v.data().values)
            }
        }
    }

    /// Evaluate a whole track of `(mean_khz, variance_khz2)` points with one hint.
    pub fn evaluate_track(&self, points: impl IntoIterator<Item = (f64, f64)>) -> Vec<[f32; 4]> {
        let mut hint = TrackHint::default();
        points.into_iter().map(|(m, v)| self.evaluate_hinted(m, v, &mut hint)).collect()
    }

    /// The surfaces sampled at the centres of an `nx` × `ny` grid of cells over R, row by
    /// row from the lowest variance up, each row from the lowest mean up
    /// (index `iy * nx + ix`). For heat maps. Errors past [`MAX_GRID_CELLS`].
    pub fn sample_grid(&self, nx: usize, ny: usize) -> Result<Vec<[f32; 4]>> {
        let cells = nx.checked_mul(ny).filter(|&c| c <= MAX_GRID_CELLS).ok_or_else(|| {
            Error::InvalidInput(format!("a {nx} × {ny} grid is larger than {MAX_GRID_CELLS} cells"))
        })?;
        let mut out = Vec::with_capacity(cells);
        let mut hint = TrackHint::default();
        for iy in 0..ny {
            let (_, v) = self.rect.point_at(Point2::new(0.0, (iy as f64 + 0.5) / ny as f64));
            for ix in 0..nx {
                let (m, _) = self.rect.point_at(Point2::new((ix as f64 + 0.5) / nx as f64, 0.0));
                out.push(self.evaluate_hinted(m, v, &mut hint));
            }
        }
        Ok(out)
    }

    /// Every vertex of the triangulation (data points and the boundary frame), in the order
    /// [`Self::triangles`] indexes them.
    pub fn vertices(&self) -> Vec<SurfaceVertex> {
        self.triangulation
            .vertices()
            .map(|v| {
                let d = v.data();
                let (mean_khz, variance_khz2) = self.rect.point_at(d.position);
                SurfaceVertex { mean_khz, variance_khz2, values: d.values, origin: d.origin }
            })
            .collect()
    }

    /// The triangles as counter-clockwise index triples into [`Self::vertices`].
    pub fn triangles(&self) -> Vec<[u32; 3]> {
        self.triangulation.inner_faces().map(|f| f.vertices().map(|v| v.fix().index() as u32)).collect()
    }
}

impl MeshFace {
    fn new(v: [&Vertex; 3], neighbours: [u32; 3]) -> MeshFace {
        let (a, b, c) = (v[0].position, v[1].position, v[2].position);
        // p = c + l0 (a - c) + l1 (b - c); solve for (l0, l1).
        let (m00, m01, m10, m11) = (a.x - c.x, b.x - c.x, a.y - c.y, b.y - c.y);
        let det = m00 * m11 - m01 * m10;
        // Spade never makes degenerate inner faces; guard anyway (weights stay finite).
        let det = if det == 0.0 { f64::MIN_POSITIVE } else { det };
        MeshFace {
            origin: c,
            inv: [[m11 / det, -m01 / det], [-m10 / det, m00 / det]],
            values: [v[0].values, v[1].values, v[2].values],
            neighbours,
        }
    }

    #[inline]
    fn weights(&self, p: Point2<f64>) -> [f64; 3] {
        let (dx, dy) = (p.x - self.origin.x, p.y - self.origin.y);
        let l0 = self.inv[0][0] * dx + self.inv[0][1] * dy;
        let l1 = self.inv[1][0] * dx + self.inv[1][1] * dy;
        [l0, l1, 1.0 - l0 - l1]
    }

    #[inline]
    fn combine(&self, w: [f64; 3]) -> [f32; 4] {
        // A weight within rounding of 1 is the vertex itself: reproduce its value exactly.
        if let Some(k) = w.iter().position(|&x| x >= 1.0 - 1e-12) {
            return self.values[k];
        }
        let [a, b, c] = &self.values;
        std::array::from_fn(|i| {
            let v = w[0] * a[i] as f64 + w[1] * b[i] as f64 + w[2] * c[i] as f64;
            // Keep rounding from leaving the range of the three vertex values.
            let lo = a[i].min(b[i]).min(c[i]);
            let hi = a[i].max(b[i]).max(c[i]);
            (v as f32).clamp(lo, hi)
        })
    }
}

/// Weights clamped to ≥ 0 and renormalised (for points on or a rounding error off an edge).
fn normalised(w: [f64; 3]) -> [f64; 3] {
    let w = w.map(|x| if x.is_finite() { x.max(0.0) } else { 0.0 });
    let s = w[0] + w[1] + w[2];
    if s > 0.0 {
        w.map(|x| x / s)
    } else {
        [1.0 / 3.0; 3]
    }
}

/// The inner faces as a flat array with neighbours, and the map from spade's face indices.
fn mesh_of(t: &DelaunayTriangulation<Vertex>) -> (Vec<MeshFace>, Vec<u32>) {
    let mut face_of = vec![NO_FACE; t.num_all_faces()];
    for (i, f) in t.inner_faces().enumerate() {
        face_of[f.fix().index()] = i as u32;
    }
    let faces = t
        .inner_faces()
        .map(|f| {
            let [v0, v1, v2] = f.vertices();
            // adjacent_edges()[i] runs from vertex i to vertex i+1, opposite vertex i+2.
            let edges = f.adjacent_edges();
            let across =
                |i: usize| edges[i].rev().face().as_inner().map_or(NO_FACE, |g| face_of[g.fix().index()]);
            MeshFace::new([v0.data(), v1.data(), v2.data()], [across(1), across(2), across(0)])
        })
        .collect();
    (faces, face_of)
}

fn blend2(a: &[f32; 4], b: &[f32; 4], s: f64) -> [f32; 4] {
    if s <= 0.0 {
        return *a;
    }
    if s >= 1.0 {
        return *b;
    }
    std::array::from_fn(|i| {
        let v = (1.0 - s) * a[i] as f64 + s * b[i] as f64;
        (v as f32).clamp(a[i].min(b[i]), a[i].max(b[i]))
    })
}

fn check_points(points: &[SurfacePoint]) -> Result<()> {
    if points.is_empty() {
        return Err(Error::InvalidInput("a predictor surface needs at least one point".into()));
    }
    for (i, p) in points.iter().enumerate() {
        if !(p.mean_khz.is_finite() && p.variance_khz2.is_finite()) {
            return Err(Error::InvalidInput(format!(
                "point {i} has a non-finite position ({}, {})",
                p.mean_khz, p.variance_khz2
            )));
        }
        if let Some(k) = p.values.iter().position(|v| !v.is_finite()) {
            return Err(Error::InvalidInput(format!(
                "point {i} has a non-finite {} value ({})",
                crate::PARAM_NAMES[k],
                p.values[k]
            )));
        }
    }
    Ok(())
}

/// Merge exact duplicate positions with equal values; refuse duplicates that disagree.
fn merge_duplicates(mut data: Vec<Vertex>, points: &[SurfacePoint]) -> Result<Vec<Vertex>> {
    crate::order::sort_by_keys(&mut data, |v| [v.position.x, v.position.y]);
    let mut out: Vec<Vertex> = Vec::with_capacity(data.len());
    for v in data {
        match out.last() {
            Some(prev) if prev.position == v.position => {
                if prev.values != v.values {
                    let (i, j) = (data_index(prev.origin), data_index(v.origin));
                    let (i, j) = (i.min(j), i.max(j));
                    return Err(Error::InvalidInput(format!(
                        "points {i} and {j} share the position ({}, {}) but have different values",
                        points[i].mean_khz, points[i].variance_khz2
                    )));
                }
            }
            _ => out.push(v),
        }
    }
    // Keep the caller's order (it decides vertex numbering and the lowest index names a merge).
    crate::order::sort_by_key(&mut out, |v| data_index(v.origin) as f64);
    Ok(out)
}

fn data_index(origin: VertexOrigin) -> usize {
    match origin {
        VertexOrigin::Data(i) => i,
        VertexOrigin::Boundary => usize::MAX,
    }
}

/// The frame on the unit square's boundary, counter-clockwise from (0, 0): values of the
/// nearest data point, then smoothed circularly.
fn boundary_vertices(data: &[Vertex], settings: &SurfaceSettings) -> Vec<Vertex> {
    let n = settings.boundary_points_per_side as usize - 1; // segments per side
    let mut positions = Vec::with_capacity(4 * n);
    for side in 0..4 {
        for k in 0..n {
            let s = k as f64 / n as f64;
            positions.push(match side {
                0 => Point2::new(s, 0.0),
                1 => Point2::new(1.0, s),
                2 => Point2::new(1.0 - s, 1.0),
                _ => Point2::new(0.0, 1.0 - s),
            });
        }
    }
    let mut values: Vec<[f64; 4]> = positions
        .iter()
        .map(|p| {
            let nearest = data
                .iter()
                .min_by(|a, b| dist2(a.position, *p).total_cmp(&dist2(b.position, *p)))
                .expect("at least one data point");
            nearest.values.map(f64::from)
        })
        .collect();
    let len = values.len();
    let mut next = values.clone();
    for _ in 0..settings.boundary_smoothing_passes {
        for i in 0..len {
            let (a, b, c) = (&values[(i + len - 1) % len], &values[i], &values[(i + 1) % len]);
            next[i] = std::array::from_fn(|k| 0.25 * a[k] + 0.5 * b[k] + 0.25 * c[k]);
        }
        std::mem::swap(&mut values, &mut next);
    }
    positions
        .into_iter()
        .zip(values)
        .map(|(position, v)| Vertex { position, values: v.map(|x| x as f32), origin: VertexOrigin::Boundary })
        .collect()
}

fn dist2(a: Point2<f64>, b: Point2<f64>) -> f64 {
    (a.x - b.x).powi(2) + (a.y - b.y).powi(2)
}

/// A sequential evaluator for live use: owns the surfaces (shared) and its hint, so it can
/// live in a long-lived handle (the WASM facade, an audio worker).
#[derive(Debug, Clone)]
pub struct SurfaceEvaluator {
    surfaces: Arc<PredictorSurfaces>,
    hint: TrackHint,
}

impl SurfaceEvaluator {
    pub fn new(surfaces: Arc<PredictorSurfaces>) -> SurfaceEvaluator {
        SurfaceEvaluator { surfaces, hint: TrackHint::default() }
    }

    pub fn surfaces(&self) -> &Arc<PredictorSurfaces> {
        &self.surfaces
    }

    /// The four values at the next point of a track.
    #[inline]
    pub fn evaluate(&mut self, mean_khz: f64, variance_khz2: f64) -> [f32; 4] {
        self.surfaces.evaluate_hinted(mean_khz, variance_khz2, &mut self.hint)
    }

    /// Forget the previous location.
    pub fn reset(&mut self) {
        self.hint.reset();
    }
}
