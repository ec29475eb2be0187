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
}

impl Default for ExposureParams {
    fn default() -> Self {
        Self {
            throat_fraction: 0.3,
            reference_diameter: None,
            band_margin: Some(4.0),
        }
    }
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
mod tests {
    use super::*;
    use crate::test_support::*;

    fn params(throat_fraction: f64, band: Option<f64>) -> ExposureParams {
        ExposureParams {
            throat_fraction,
            reference_diameter: Some(SPACING),
            band_margin: band,
        }
    }

    #[test]
    fn intact_ring_exposes_exactly_the_inner_perimeter() {
        // Equal grains with 2 % clearance and a polydisperse ring like the
        // benchmark file (radii 0.40–0.50 of the spacing, gaps ≤ 0.2 d_p).
        for (seed, spread) in [(1, 0.0), (2, 0.1)] {
            let ring = HexRing::new(30.3, 40.0, DVec2::new(0.013, -0.021), seed, spread);
            let expected = ring.lattice_exposed(|site| ring.in_cavity(site));
            let n_expected = expected.iter().filter(|&&e| e).count();
            for band in [None, Some(8.0), Some(0.5)] {
                let (exposed, report) = detect_exposure(
                    &ring.positions,
                    &ring.radii,
                    ring.centre,
                    &params(ExposureParams::default().throat_fraction, band),
                )
                .unwrap();
                assert_eq!(exposed, expected, "spread {spread}, band {band:?}");
                assert_eq!(report.exposed_count, n_expected);
                assert!(!report.breached);
            }
            // The inner perimeter of a ring of 30.3 spacings: about
            // 2π·30.3 ≈ 190 grains, more because the lattice staircase.
            assert!((190..260).contains(&n_expected), "{n_expected}");
        }
    }

    #[test]
    fn synthetic_cusp_exposes_its_lining_not_the_grains_behind() {
        let mut ring = HexRing::new(30.3, 40.0, DVec2::ZERO, 3, 0.0);
        // A V-shaped notch opening into the cavity at θ = 0.6 rad: 6 spacings
        // deep, 5 spacings wide at the inner surface.
        let notch = Notch::new(0.6, 30.3, 6.0, 2.5);
        ring.remove_sites(|s| notch.contains(s));
        let expected = ring.lattice_exposed(|site| ring.in_cavity(site) || notch.contains(site));
        for band in [None, Some(8.0), Some(1.0)] {
            let (exposed, report) = detect_exposure(
                &ring.positions,
                &ring.radii,
                ring.centre,
                &params(ExposureParams::default().throat_fraction, band),
            )
            .unwrap();
            assert_eq!(exposed, expected, "band {band:?}");
            // The cusp reaches deeper than the intact inner perimeter.
            assert!(report.deepest_exposed > (30.3 + 5.0) * SPACING);
        }
        // Behind the notch walls (1.5–3 spacings beyond the wall, in the
        // notch's depth range) the grains are shadowed; on the walls they
        // are loaded.
        let (mut lining, mut shadowed) = (0, 0);
        for (k, &s) in ring.sites.iter().enumerate() {
            let (along, across) = notch.along_across(s);
            let wall = notch.half_width_at(along);
            if !(31.5..35.0).contains(&along) {
                continue;
            }
            if across > wall + 1.5 && across < wall + 3.0 {
                assert!(!expected[k], "shadowed grain at {along}, {across}");
                shadowed += 1;
            }
            if across > wall && across < wall + 0.6 {
                assert!(expected[k], "lining grain at {along}, {across}");
                lining += 1;
            }
        }
        assert!(lining >= 4 && shadowed >= 4, "{lining} {shadowed}");
    }

    #[test]
    fn crack_floods_only_when_wider_than_the_threshold() {
        // Open a crack along the lattice row direction θ = π/3, between two
        // rows, by pushing the grains on one side along the line's normal by
        // `opening·(1 − depth/10)·(1 − distance/6)` spacings (depth below the
        // inner surface, distance from the line, both in spacings): a cusp
        // whose mouth is widest at the inner surface. The throats across the
        // line (at 30° to the normal) open to ≈ 0.33 d_p at the mouth for
        // opening 0.6 (open to ~5 spacings deep), to ≈ 0.17 d_p for 0.2
        // (sealed); inside the pushed block neighbours shift by ≤ 0.16 d_p.
        let dir = DVec2::from_angle(std::f64::consts::FRAC_PI_3);
        let normal = dir.perp();
        for (opening, floods) in [(0.6, true), (0.2, false)] {
            let mut ring = HexRing::new(30.3, 40.0, DVec2::ZERO, 4, 0.0);
            for (x, &s) in ring.positions.iter_mut().zip(&ring.sites) {
                let off = s.dot(normal) / SPACING - 0.433;
                if off > 0.0 && s.dot(dir) > 0.0 {
                    let depth = s.length() / SPACING - 30.3;
                    let w = (1.0 - depth / 10.0).max(0.0) * (1.0 - off / 6.0).max(0.0);
                    *x += normal * opening * w * SPACING;
                }
            }
            let (exposed, report) = detect_exposure(
                &ring.positions,
                &ring.radii,
                ring.centre,
                &params(0.25, Some(4.0)),
            )
            .unwrap();
            // Is a grain well inside the ring (beyond the inner perimeter's
            // staircase) loaded?
            let deep: Vec<DVec2> = exposed
                .iter()
                .zip(&ring.sites)
                .filter(|(&e, &s)| e && s.length() > 32.0 * SPACING)
                .map(|(_, &s)| s)
                .collect();
            assert_eq!(!deep.is_empty(), floods, "opening {opening}");
            // The loaded grains line the crack: the two rows next to it.
            for s in &deep {
                assert!(s.dot(normal).abs() < 1.0 * SPACING, "{s}");
                assert!(s.length() < 37.0 * SPACING, "{s}");
            }
            assert!(!report.breached);
        }
    }

    #[test]
    fn exposed_set_shrinks_monotonically_with_threshold() {
        // Radii 0.35–0.45 spacings, centres moved by ≤ 0.03 spacings per
        // coordinate: every clearance is ≥ 0.1 − 2·√2·0.03 ≈ 0.015 d_p > 0.
        let mut ring = HexRing::new(20.3, 28.0, DVec2::ZERO, 5, 0.0);
        let mut k = 0.0_f64;
        for r in ring.radii.iter_mut() {
            k = (k + 0.618_033_988_749_895) % 1.0;
            *r = SPACING * (0.35 + 0.1 * k);
        }
        ring.jiggle(6, 0.03);
        let mut previous: Option<Vec<bool>> = None;
        let mut counts = Vec::new();
        for threshold in [0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 3.0, 1e3] {
            let (exposed, _) = detect_exposure(
                &ring.positions,
                &ring.radii,
                ring.centre,
                &params(threshold, None),
            )
            .unwrap();
            if let Some(prev) = &previous {
                assert!(
                    exposed.iter().zip(prev).all(|(&e, &p)| !e || p),
                    "{threshold}"
                );
            }
            counts.push(exposed.iter().filter(|&&e| e).count());
            previous = Some(exposed);
        }
        // Threshold 0: every positive clearance is open, and the jiggled
        // lattice has no touching pairs, so the whole ring is reached.
        // Threshold far above the cavity size: only the seed pore.
        assert_eq!(counts[0], ring.positions.len());
        assert_eq!(*counts.last().unwrap(), 3);
        assert!(counts.windows(2).all(|w| w[0] >= w[1]), "{counts:?}");
    }

    #[test]
    fn deterministic_and_independent_of_order_and_threads() {
        let mut ring = HexRing::new(30.3, 40.0, DVec2::new(-0.2, 0.1), 7, 0.1);
        let notch = Notch::new(2.0, 30.3, 5.0, 2.0);
        ring.remove_sites(|s| notch.contains(s));
        ring.jiggle(8, 0.03);
        let p = params(0.25, Some(8.0));
        let run = || detect_exposure(&ring.positions, &ring.radii, ring.centre, &p).unwrap();
        let (reference, report) = run();
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let (again, report_again) = pool.install(run);
            assert_eq!(again, reference);
            assert_eq!(report_again, report);
        }
        // Reversed input order: same grains exposed.
        let rev_x: Vec<_> = ring.positions.iter().rev().copied().collect();
        let rev_r: Vec<_> = ring.radii.iter().rev().copied().collect();
        let (rev, _) = detect_exposure(&rev_x, &rev_r, ring.centre, &p).unwrap();
        let unreversed: Vec<_> = rev.into_iter().rev().collect();
        assert_eq!(unreversed, reference);
    }

    #[test]
    fn band_state_carries_over_and_stays_exact_as_the_surface_deforms() {
        // Reuse one detector while a notch deepens: the band from the last
        // (shallower) exposure must widen itself to stay exact.
        let mut detector = ExposureDetector::new(params(0.25, Some(2.0))).unwrap();
        let mut exposed = Vec::new();
        for depth in [0.0, 3.0, 9.0] {
            let mut ring = HexRing::new(30.3, 45.0, DVec2::ZERO, 9, 0.05);
            let notch = Notch::new(-1.0, 30.3, depth, 2.5);
            ring.remove_sites(|s| notch.contains(s));
            let report = detector
                .detect(&ring.positions, &ring.radii, ring.centre, &mut exposed)
                .unwrap();
            let (full, _) = detect_exposure(
                &ring.positions,
                &ring.radii,
                ring.centre,
                &params(0.25, None),
            )
            .unwrap();
            assert_eq!(exposed, full, "depth {depth}");
            if depth == 9.0 {
                assert!(report.band_retries > 0, "{report:?}");
            }
        }
    }

    #[test]
    fn band_result_equals_full_result_on_disordered_packings() {
        // Strongly disordered rings (centres moved by up to 0.25 d_p) with a
        // low threshold, so the flood wanders deep and irregularly, and tiny
        // band margins, so the band edge cuts through flooded regions.
        for seed in 0..12u64 {
            let mut ring = HexRing::new(12.3, 20.0, DVec2::ZERO, 100 + seed, 0.15);
            ring.jiggle(200 + seed, 0.25);
            for (threshold, margin) in [(0.05, 0.3), (0.1, 0.7), (0.2, 1.5)] {
                let (full, _) = detect_exposure(
                    &ring.positions,
                    &ring.radii,
                    ring.centre,
                    &params(threshold, None),
                )
                .unwrap();
                let mut detector = ExposureDetector::new(params(threshold, Some(margin))).unwrap();
                let mut banded = Vec::new();
                // Twice: cold (band from the innermost grain) and warm.
                for _ in 0..2 {
                    detector
                        .detect(&ring.positions, &ring.radii, ring.centre, &mut banded)
                        .unwrap();
                    assert_eq!(banded, full, "seed {seed}, threshold {threshold}");
                }
            }
        }
    }

    #[test]
    fn circumdisk_containment() {
        // Right triangle: circumcentre (0.5, 0.5), radius √2/2, so the disk
        // reaches √2 ≈ 1.414 from the origin.
        let points = [
            Point { x: 0.0, y: 0.0 },
            Point { x: 1.0, y: 0.0 },
            Point { x: 0.0, y: 1.0 },
        ];
        let tri = delaunator::triangulate(&points);
        assert_eq!(tri.len(), 1);
        let reach = std::f64::consts::SQRT_2;
        assert!(circumdisk_inside(&points, &tri, 0, reach * 1.0001));
        assert!(!circumdisk_inside(&points, &tri, 0, reach * 0.9999));
    }

    #[test]
    fn breach_is_reported() {
        // A notch through the whole width connects the cavity to the outside.
        let mut ring = HexRing::new(15.3, 20.0, DVec2::ZERO, 10, 0.0);
        let channel = |s: DVec2| s.y.abs() < 1.2 * SPACING && s.x > 0.0;
        ring.remove_sites(channel);
        let (_, report) = detect_exposure(
            &ring.positions,
            &ring.radii,
            ring.centre,
            &params(0.25, Some(2.0)),
        )
        .unwrap();
        assert!(report.breached);
        let intact = HexRing::new(15.3, 20.0, DVec2::ZERO, 10, 0.0);
        let (_, report) = detect_exposure(
            &intact.positions,
            &intact.radii,
            intact.centre,
            &params(0.25, None),
        )
        .unwrap();
        assert!(!report.breached);
    }

    #[test]
    fn bad_input_is_refused_with_the_key_named() {
        let ring = HexRing::new(10.3, 13.0, DVec2::ZERO, 11, 0.0);
        let bad = |p: ExposureParams| match ExposureDetector::new(p) {
            Err(Error::Invalid(m)) => m,
            other => panic!("{other:?}"),
        };
        assert!(bad(params(-0.1, None)).contains("throat_fraction"));
        assert!(bad(params(f64::NAN, None)).contains("throat_fraction"));
        assert!(bad(params(0.2, Some(0.0))).contains("band_margin"));
        let mut p = params(0.2, None);
        p.reference_diameter = Some(-1.0);
        assert!(bad(p).contains("reference_diameter"));

        let p = params(0.25, None);
        let err = detect_exposure(&ring.positions, &ring.radii[1..], ring.centre, &p).unwrap_err();
        assert!(matches!(err, Error::Invalid(m) if m.contains("radii")));
        let mut radii = ring.radii.clone();
        radii[3] = 0.0;
        let err = detect_exposure(&ring.positions, &radii, ring.centre, &p).unwrap_err();
        assert!(matches!(err, Error::Invalid(m) if m.contains("grain 3 radius")));
        let far = DVec2::new(1.0, 1.0);
        let err = detect_exposure(&ring.positions, &ring.radii, far, &p).unwrap_err();
        assert!(matches!(err, Error::Invalid(m) if m.contains("convex hull")));
        // Degenerate packings are answered, not panicked on.
        let (e, _) = detect_exposure(&[], &[], DVec2::ZERO, &p).unwrap();
        assert!(e.is_empty());
        let two = [DVec2::new(1.0, 0.0), DVec2::new(-1.0, 0.0)];
        let (e, _) = detect_exposure(&two, &[0.1, 0.1], DVec2::ZERO, &p).unwrap();
        assert_eq!(e, vec![true, true]);
    }
}
