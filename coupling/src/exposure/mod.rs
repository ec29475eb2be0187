//! Exposure detection for the paper's cusp loading: which grains the
//! pressurised gas trapped inside the ring can reach.
//!
//! # Physical model
//! In the radial Hele-Shaw cell the gas behind the blast front is confined
//! between the plates, so it can only move *in the plane*, through the gaps
//! between neighbouring grains. The paper (Xue et al. 2018, Sec. 2 and
//! Fig. 1b) loads "the particles residing along the internal perimeter" and,
//! as the inner surface deforms, "particles clustering around the cusps",
//! i.e. the grains that the gas penetrating the bulk can reach. Its Ref. 13
//! (Xue, Sun, Bai, PRE 94, 022903, 2016) has the original algorithm, which is
//! not available here, so exposure is modelled directly as gas access through
//! the pore network of the packing:
//!
//! * **Pores** are the triangles of the Delaunay triangulation of the grain
//!   centres; **throats** are the triangle edges. The clearance of the throat
//!   between grains `i` and `j` is `g_ij = |x_i − x_j| − r_i − r_j` (m): the
//!   narrowest passage the gas has to squeeze through to go from one pore to
//!   the next across that edge.
//! * The **cavity** is the pore containing the ring centre `c`. For an intact
//!   ring the triangles spanning the open interior have edges of ring-diameter
//!   length, so the flood fills the whole region inside the inner surface.
//! * The gas **floods** from the cavity through every throat whose clearance
//!   exceeds `g_min = throat_fraction · d_p` (strictly). Narrower throats are
//!   treated as sealed: the flow through a slit scales with the cube of its
//!   width, so over the loading a near-contact passes essentially no gas,
//!   whereas an opened gap fills with cavity gas almost at once.
//! * A grain is **exposed** if it is a vertex of a flooded pore, i.e. it
//!   borders void that carries cavity pressure.
//!
//! The default `throat_fraction = 0.3` sits in the middle of the window the
//! geometry allows: (i) above the clearances of an as-poured lattice
//! packing (radii 20–25 µm on a 50 µm lattice in the benchmark ring,
//! `dem::packing::LatticeRingSpec::benchmark`: gaps ≤ 10 µm ≈ 0.22 of the 45 µm mean
//! diameter), so an intact ring is sealed and exactly its inner perimeter is
//! loaded; (ii) below the Delaunay diagonal of a square pore of touching
//! grains, `(√2 − 1) d_p ≈ 0.41 d_p`, so a pore that the triangulation
//! splits in two still floods as one pore. The threshold is a model
//! parameter: the tests show the exposed set shrinks monotonically as it
//! grows. (Case files set it as `loading.exposure.throat_fraction`.)
//!
//! Once the flood reaches the convex hull of the packing through an open
//! throat the ring is **breached** (the gas vents to the ambient outside).
//! The flood stops at the hull; [`ExposureReport::breached`] tells the caller
//! that the trapped-gas premise of the model no longer holds.
//!
//! Limits of the model: gas reaches grains only through in-plane gaps of the
//! monolayer (the paper's 2–3 grain high band would also leak over and under
//! grains; a lower `throat_fraction` mimics that). Delaunay triangulation of
//! the centres (rather than the radius-weighted regular one) is used: the exact
//! pore partition for equal grains and a close approximation for the ±20 %
//! size spreads used here; grains whose centres coincide to 4e-16 (relative
//! to `d_p`) are merged by the triangulator (physically impossible in DEM).
//!
//! # Wetted perimeter (the net-pressure reading)
//! [`ExposureDetector::detect_wetted`] also returns, per grain, the integral
//! of the inward normal over the part of its perimeter that flooded pores
//! touch (`wetted.rs`): the union of the angular sectors at the grain of its
//! flooded triangles. It uses the flood's own triangles, so a grain has a
//! wetted part exactly when the detector calls it exposed, and the band
//! restriction below leaves it exact (every flooded triangle is verified to
//! be a Delaunay triangle of the full packing). The paper's reading of the
//! load does not use it.
//!
//! # Cost and exactness of the band restriction
//! The triangulation is `O(n log n)` (`delaunator`, robust orientation
//! predicates) and the flood `O(n)`. Only the grains near the inner surface
//! can be reached, so by default only the band `|x − c| < R_band` is
//! triangulated, with `R_band` the distance of the deepest grain exposed
//! last time plus `band_margin · d_p`. The result is verified to equal the one on the full
//! packing: every flooded triangle's circumdisk must lie inside the band disk
//! (then no excluded grain can lie in it, so the triangle is a Delaunay
//! triangle of the full packing) and no open throat of the flood may lie on
//! the band's hull. If either check fails the margin is doubled and the band
//! redone, ending at the full packing at worst. The only freedom left is the
//! choice among equivalent triangulations of co-circular grains, which both
//! paths share with any Delaunay code.

use delaunator::{Point, Triangulation, EMPTY};
use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

mod wetted;

/// Parameters of the exposure model (see the module documentation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExposureParams {
    /// Smallest throat clearance that lets the cavity gas through, as a
    /// fraction of the reference diameter (dimensionless). Allowed: finite, ≥ 0.
    /// Default 0.3.
    pub throat_fraction: f64,
    /// Reference grain diameter `d_p` (m). `None`: the mean diameter of the
    /// packing, `2·mean(r)`, recomputed at every detection. Allowed: finite, > 0.
    pub reference_diameter: Option<f64>,
    /// Radial width of the triangulated band beyond the deepest grain exposed
    /// at the previous detection, in reference diameters (dimensionless).
    /// `None`: triangulate the whole packing every time. Allowed: finite, > 0.
    /// The result does not depend on it (see module docs), only the cost.
    /// Default 4.
    pub band_margin: Option<f64>,
    /// What an exposed grain is pushed with (case `loading.exposure.force`):
    /// `"paper"` (default) or `"net-pressure"`; see [`ExposureForce`].
    pub force: ExposureForce,
}

impl Default for ExposureParams {
    fn default() -> Self {
        Self {
            throat_fraction: 0.3,
            reference_diameter: None,
            band_margin: Some(4.0),
            force: ExposureForce::Paper,
        }
    }
}

/// The force on an exposed grain (docs/model.md "Cusp loading and exposure").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExposureForce {
    /// The paper's cusp loading: `Δp0·π r²` (N) along the radial direction
    /// from the ring centre, whatever part of the grain the gas wets. The
    /// default, because it is what Xue et al. (2018) apply.
    #[default]
    Paper,
    /// The pressure on the wetted part of the grain's perimeter:
    /// `Δp0 · (π r²/2) · ∫_wetted (−n) dθ` (N), zero for a grain wetted all
    /// round, `Δp0·π r²` along the normal for one wetted on exactly half
    /// ([`ExposureDetector::detect_wetted`] gives the integral).
    NetPressure,
}

impl ExposureParams {
    /// Checks every field against its allowed range.
    pub fn validate(&self) -> Result<()> {
        if !(self.throat_fraction.is_finite() && self.throat_fraction >= 0.0) {
            return Err(Error::Invalid(format!(
                "exposure.throat_fraction = {}: must be finite and >= 0 (fraction of d_p)",
                self.throat_fraction
            )));
        }
        if let Some(d) = self.reference_diameter {
            if !(d.is_finite() && d > 0.0) {
                return Err(Error::Invalid(format!(
                    "exposure.reference_diameter = {d} m: must be finite and > 0"
                )));
            }
        }
        if let Some(m) = self.band_margin {
            if !(m.is_finite() && m > 0.0) {
                return Err(Error::Invalid(format!(
                    "exposure.band_margin = {m}: must be finite and > 0 (in d_p), or absent to triangulate everything"
                )));
            }
        }
        Ok(())
    }
}

/// What one exposure detection found and what it cost.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExposureReport {
    /// Number of exposed grains.
    pub exposed_count: usize,
    /// Number of flooded pores (Delaunay triangles).
    pub flooded_pores: usize,
    /// Number of grains in the triangulation that gave the result.
    pub triangulated: usize,
    /// Radius of the triangulated band around the centre (m); infinite when
    /// the whole packing was triangulated.
    pub band_radius: f64,
    /// How many times the band had to be widened before the result was exact.
    pub band_retries: usize,
    /// Distance from the centre of the deepest exposed grain (m); 0 if none.
    pub deepest_exposed: f64,
    /// The flood reached the convex hull of the packing through an open
    /// throat: the ring is breached and the gas vents to the outside.
    pub breached: bool,
    /// Reference diameter used (m).
    pub reference_diameter: f64,
}

/// Reusable exposure detector: keeps the scratch buffers and the depth of the
/// last exposed set (which sizes the next band) between detections.
#[derive(Clone, Debug)]
pub struct ExposureDetector {
    params: ExposureParams,
    /// Distance (m) of the deepest exposed grain at the last detection.
    last_depth: Option<f64>,
    /// Scratch: squared distance of each grain from the centre (m²).
    dist2: Vec<f64>,
    band: Vec<usize>,
    points: Vec<Point>,
    flooded: Vec<bool>,
    queue: Vec<usize>,
}

/// Outcome of one flood on one triangulation.
enum FloodOutcome {
    /// The result on this triangulation is the result on the full packing.
    Exact { breached: bool },
    /// The band was too narrow: widen and redo.
    Widen,
}

impl ExposureDetector {
    /// New detector; refuses parameters out of range.
    pub fn new(params: ExposureParams) -> Result<Self> {
        params.validate()?;
        Ok(Self {
            params,
            last_depth: None,
            dist2: Vec::new(),
            band: Vec::new(),
            points: Vec::new(),
            flooded: Vec::new(),
            queue: Vec::new(),
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &ExposureParams {
        &self.params
    }

    /// Distance (m) of the deepest exposed grain at the last detection, which
    /// sizes the next band (part of a run checkpoint: the band changes the
    /// triangulation, and so may change the bits of the next result).
    pub fn last_depth(&self) -> Option<f64> {
        self.last_depth
    }

    /// Restore [`Self::last_depth`] (from a run checkpoint).
    pub fn set_last_depth(&mut self, depth: Option<f64>) {
        self.last_depth = depth;
    }

    /// Forgets the depth of the last exposed set (e.g. after the packing was
    /// replaced); the next band starts from the innermost grain.
    pub fn reset(&mut self) {
        self.last_depth = None;
    }

    /// Finds the grains reachable by the cavity gas.
    ///
    /// `positions` (m) and `radii` (m) describe the grains, `centre` (m) is
    /// the ring centre, which must lie inside the packing's convex hull.
    /// On return `exposed[i]` tells whether grain `i` is exposed (the vector
    /// is resized to the number of grains).
    pub fn detect(
        &mut self,
        positions: &[DVec2],
        radii: &[f64],
        centre: DVec2,
        exposed: &mut Vec<bool>,
    ) -> Result<ExposureReport> {
        self.detect_into(positions, radii, centre, exposed, None)
    }

    /// [`Self::detect`], and the wetted part of every grain's perimeter:
    /// `wet[i] = ∫_wetted (−n(θ)) dθ` (dimensionless), over the union of the
    /// angular sectors at grain `i` of the flooded pores (`coupling/src/
    /// exposure/wetted.rs`). Zero for a grain the gas does not reach and
    /// for one it wets all round; `2 m` for one wetted on exactly the
    /// half-plane on its side `−m`. A packing too small to hold a pore
    /// (fewer than three grains, or collinear) is wetted all round.
    pub fn detect_wetted(
        &mut self,
        positions: &[DVec2],
        radii: &[f64],
        centre: DVec2,
        exposed: &mut Vec<bool>,
        wet: &mut Vec<DVec2>,
    ) -> Result<ExposureReport> {
        self.detect_into(positions, radii, centre, exposed, Some(wet))
    }

    fn detect_into(
        &mut self,
        positions: &[DVec2],
        radii: &[f64],
        centre: DVec2,
        exposed: &mut Vec<bool>,
        mut wet: Option<&mut Vec<DVec2>>,
    ) -> Result<ExposureReport> {
        let n = positions.len();
        validate_packing(positions, radii, centre)?;
        let d_ref = match self.params.reference_diameter {
            Some(d) => d,
            // Sequential sum: same bits for any thread count.
            None if n > 0 => 2.0 * radii.iter().sum::<f64>() / n as f64,
            None => 1.0,
        };
        let gap_min = self.params.throat_fraction * d_ref;
        exposed.clear();
        exposed.resize(n, false);
        if let Some(w) = wet.as_deref_mut() {
            w.clear();
            w.resize(n, DVec2::ZERO);
        }
        let mut report = ExposureReport {
            band_radius: f64::INFINITY,
            reference_diameter: d_ref,
            ..ExposureReport::default()
        };
        if n == 0 {
            return Ok(report);
        }

        // Distances from the centre bound the band; the farthest grain tells
        // when the band already holds everything.
        self.dist2.clear();
        self.dist2
            .extend(positions.iter().map(|&x| (x - centre).length_squared()));
        let (min2, max2) = self
            .dist2
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(lo, hi), &d| {
                (lo.min(d), hi.max(d))
            });
        let (min_dist, max_dist) = (min2.sqrt(), max2.sqrt());
        let base = self.last_depth.unwrap_or(min_dist);
        let mut margin = self.params.band_margin.map(|m| m * d_ref);

        loop {
            let band_radius = match margin {
                Some(m) if base + m <= max_dist => base + m,
                _ => f64::INFINITY,
            };
            let full = band_radius.is_infinite();
            self.band.clear();
            if full {
                self.band.extend(0..n);
            } else {
                let r2 = band_radius * band_radius;
                self.band.extend(
                    self.dist2
                        .iter()
                        .enumerate()
                        .filter(|(_, &d2)| d2 < r2)
                        .map(|(i, _)| i),
                );
            }
            // Coordinates relative to the centre in units of d_p keep the
            // triangulator's floating-point predicates well conditioned.
            self.points.clear();
            self.points.extend(self.band.iter().map(|&i| {
                let q = (positions[i] - centre) / d_ref;
                Point { x: q.x, y: q.y }
            }));
            let tri = delaunator::triangulate(&self.points);
            let outcome = if tri.is_empty() {
                if full {
                    // Fewer than three grains or all collinear: no pore
                    // encloses anything, the gas reaches every grain.
                    exposed.iter_mut().for_each(|e| *e = true);
                    report.exposed_count = n;
                    report.triangulated = n;
                    report.deepest_exposed = max_dist;
                    self.last_depth = Some(max_dist);
                    return Ok(report);
                }
                FloodOutcome::Widen
            } else {
                match locate_origin(&tri, &self.points) {
                    Some(seed) => self.flood(
                        &tri,
                        seed,
                        positions,
                        radii,
                        gap_min,
                        (!full).then_some(band_radius / d_ref),
                    ),
                    None if full => {
                        return Err(Error::Invalid(format!(
                            "exposure: ring centre ({}, {}) m lies outside the convex hull of the {n} grains; \
                             the centre must lie inside the ring's cavity",
                            centre.x, centre.y
                        )))
                    }
                    None => FloodOutcome::Widen,
                }
            };
            match outcome {
                FloodOutcome::Widen => {
                    report.band_retries += 1;
                    margin = margin.map(|m| 2.0 * m);
                }
                FloodOutcome::Exact { breached } => {
                    let mut deepest: f64 = 0.0;
                    let mut count = 0;
                    for (t, _) in self.flooded.iter().enumerate().filter(|(_, &f)| f) {
                        for k in 0..3 {
                            let i = self.band[tri.triangles[3 * t + k]];
                            if !exposed[i] {
                                exposed[i] = true;
                                count += 1;
                                deepest = deepest.max((positions[i] - centre).length());
                            }
                        }
                    }
                    if let Some(w) = wet.as_deref_mut() {
                        wetted::add_wetted_sectors(&tri, &self.flooded, &self.band, positions, w);
                    }
                    report.exposed_count = count;
                    report.flooded_pores = self.flooded.iter().filter(|&&f| f).count();
                    report.triangulated = self.band.len();
                    report.band_radius = band_radius;
                    report.deepest_exposed = deepest;
                    report.breached = breached;
                    self.last_depth = Some(deepest);
                    return Ok(report);
                }
            }
        }
    }

    /// Breadth-first flood of the pores from `seed` through open throats.
    /// `band_radius` (in d_p, relative to the centre) is `Some` when the
    /// triangulation holds only a band and the result must be verified.
    fn flood(
        &mut self,
        tri: &Triangulation,
        seed: usize,
        positions: &[DVec2],
        radii: &[f64],
        gap_min: f64,
        band_radius: Option<f64>,
    ) -> FloodOutcome {
        let n_tri = tri.len();
        self.flooded.clear();
        self.flooded.resize(n_tri, false);
        self.queue.clear();
        self.flooded[seed] = true;
        self.queue.push(seed);
        let mut breached = false;
        let mut head = 0;
        while head < self.queue.len() {
            let t = self.queue[head];
            head += 1;
            if let Some(rb) = band_radius {
                if !circumdisk_inside(&self.points, tri, t, rb) {
                    return FloodOutcome::Widen;
                }
            }
            for e in 3 * t..3 * t + 3 {
                let a = self.band[tri.triangles[e]];
                let b = self.band[tri.triangles[delaunator::next_halfedge(e)]];
                let gap = (positions[a] - positions[b]).length() - radii[a] - radii[b];
                if gap <= gap_min {
                    continue; // sealed throat
                }
                let twin = tri.halfedges[e];
                if twin == EMPTY {
                    // Open throat on the hull of what was triangulated.
                    if band_radius.is_some() {
                        return FloodOutcome::Widen;
                    }
                    breached = true;
                    continue;
                }
                let u = twin / 3;
                if !self.flooded[u] {
                    self.flooded[u] = true;
                    self.queue.push(u);
                }
            }
        }
        FloodOutcome::Exact { breached }
    }
}

/// One-shot convenience wrapper around [`ExposureDetector`]: returns the
/// exposure flags and the report.
pub fn detect_exposure(
    positions: &[DVec2],
    radii: &[f64],
    centre: DVec2,
    params: &ExposureParams,
) -> Result<(Vec<bool>, ExposureReport)> {
    let mut detector = ExposureDetector::new(params.clone())?;
    let mut exposed = Vec::new();
    let report = detector.detect(positions, radii, centre, &mut exposed)?;
    Ok((exposed, report))
}

fn validate_packing(positions: &[DVec2], radii: &[f64], centre: DVec2) -> Result<()> {
    if positions.len() != radii.len() {
        return Err(Error::Invalid(format!(
            "exposure: {} positions but {} radii; one radius per grain is required",
            positions.len(),
            radii.len()
        )));
    }
    if !centre.is_finite() {
        return Err(Error::Invalid(format!(
            "exposure: ring centre ({}, {}) m must be finite",
            centre.x, centre.y
        )));
    }
    for (i, (x, &r)) in positions.iter().zip(radii).enumerate() {
        if !x.is_finite() {
            return Err(Error::Invalid(format!(
                "exposure: grain {i} position ({}, {}) m is not finite",
                x.x, x.y
            )));
        }
        if !(r.is_finite() && r > 0.0) {
            return Err(Error::Invalid(format!(
                "exposure: grain {i} radius {r} m must be finite and > 0"
            )));
        }
    }
    Ok(())
}

/// First triangle (in index order, hence deterministic) that contains the
/// origin, boundary included.
fn locate_origin(tri: &Triangulation, points: &[Point]) -> Option<usize> {
    // Twice the signed area of (p, q, origin).
    let side = |p: &Point, q: &Point| p.x * q.y - p.y * q.x;
    (0..tri.len()).find(|&t| {
        let a = &points[tri.triangles[3 * t]];
        let b = &points[tri.triangles[3 * t + 1]];
        let c = &points[tri.triangles[3 * t + 2]];
        let (s1, s2, s3) = (side(a, b), side(b, c), side(c, a));
        (s1 >= 0.0 && s2 >= 0.0 && s3 >= 0.0) || (s1 <= 0.0 && s2 <= 0.0 && s3 <= 0.0)
    })
}

/// Whether the circumdisk of triangle `t` lies inside the disk of radius
/// `band_radius` around the origin (all in the triangulation's units), with a
/// relative safety margin far above the rounding error of well-shaped
/// triangles; ill-conditioned (near-degenerate) triangles fail and only cost
/// a wider band.
fn circumdisk_inside(points: &[Point], tri: &Triangulation, t: usize, band_radius: f64) -> bool {
    let a = &points[tri.triangles[3 * t]];
    let b = &points[tri.triangles[3 * t + 1]];
    let c = &points[tri.triangles[3 * t + 2]];
    let (bx, by) = (b.x - a.x, b.y - a.y);
    let (cx, cy) = (c.x - a.x, c.y - a.y);
    let det = 2.0 * (bx * cy - by * cx);
    if det == 0.0 {
        return false;
    }
    let (b2, c2) = (bx * bx + by * by, cx * cx + cy * cy);
    let ux = (cy * b2 - by * c2) / det;
    let uy = (bx * c2 - cx * b2) / det;
    let rho = ux.hypot(uy);
    let dist = (a.x + ux).hypot(a.y + uy);
    let reach = dist + rho;
    reach.is_finite() && reach <= band_radius * (1.0 - 1e-9)
}

#[cfg(test)]
mod tests;
