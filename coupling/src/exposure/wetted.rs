//! The wetted part of each grain's perimeter, from the flooded pores of one
//! exposure detection (docs/model.md "Net-pressure reading").
//!
//! A flooded Delaunay triangle `(i, j, k)` is void filled with cavity gas;
//! at its vertex `i` it covers the angular sector of grain `i`'s perimeter
//! between the directions to `j` and to `k` (the triangle's interior angle).
//! The triangles around a vertex partition the plane without overlap, so the
//! wetted part of grain `i` is the union of the sectors of its flooded
//! triangles, and an integral over that union is the sum of the integrals
//! over the sectors. Beyond the packing's convex hull there is no triangle:
//! that side of a hull grain is ambient gas (the flood stops at the hull,
//! as the detector's breach test does), so it is not wetted.
//!
//! What is accumulated per grain is the dimensionless vector
//! `W_i = ∫_wetted (−n(θ)) dθ`, `n(θ) = (cos θ, sin θ)` the outward unit
//! normal of the grain's perimeter. Over a sector from `a` to `b`
//! (counter-clockwise) `∫_a^b n dθ = (sin b − sin a, cos a − cos b)`; with
//! `u = (cos a, sin a)` and `v = (cos b, sin b)`, the unit vectors from
//! grain `i` towards the sector's two neighbours, that is `−(v − u).perp()`,
//! so the sector adds `(v − u).perp()` to `W_i` — no angles, no branch cut.
//! A grain wetted all round has `W = 0` (the sectors telescope), one
//! wetted on exactly the half-plane on the side `−m` has `W = 2 m`.

use delaunator::Triangulation;
use glam::DVec2;

/// Adds to `wet[band[v]]` the sector integral `∫ (−n) dθ` (dimensionless)
/// of every flooded triangle of `tri` at each of its three vertices `v`.
///
/// `band[v]` is the grain index of triangulation vertex `v`, `positions`
/// (m) the grains' centres; `wet` must hold one entry per grain. The
/// orientation of the triangles is taken from the sign of their total
/// signed area (the triangulator keeps one orientation for all; the sum is
/// ± the flooded area, far from zero, so a sliver cannot flip it).
pub(super) fn add_wetted_sectors(
    tri: &Triangulation,
    flooded: &[bool],
    band: &[usize],
    positions: &[DVec2],
    wet: &mut [DVec2],
) {
    let corners = |t: usize| {
        [0, 1, 2].map(|k| {
            let g = band[tri.triangles[3 * t + k]];
            (g, positions[g])
        })
    };
    let wet_triangles = || (0..tri.len()).filter(|&t| flooded[t]);
    // Sequential sums in triangle order: same bits for any thread count.
    let signed_area: f64 = wet_triangles()
        .map(|t| {
            let [(_, a), (_, b), (_, c)] = corners(t);
            (b - a).perp_dot(c - a)
        })
        .sum();
    let counter_clockwise = signed_area >= 0.0;
    for t in wet_triangles() {
        let c = corners(t);
        for k in 0..3 {
            let (g, x) = c[k];
            // The next two corners in the triangle's own order; in a
            // counter-clockwise triangle the sector at `g` runs from the
            // direction of the first to that of the second.
            let (_, p) = c[(k + 1) % 3];
            let (_, q) = c[(k + 2) % 3];
            let (from, to) = if counter_clockwise { (p, q) } else { (q, p) };
            let u = (from - x).normalize_or_zero();
            let v = (to - x).normalize_or_zero();
            wet[g] += (v - u).perp();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use delaunator::Point;
    use std::f64::consts::PI;

    /// A grain at the origin and its six lattice neighbours at angles
    /// 0°, 60°, …, 300°: six equilateral triangles around grain 0.
    fn hexagon() -> (Vec<DVec2>, Triangulation) {
        let mut x = vec![DVec2::ZERO];
        x.extend((0..6).map(|k| DVec2::from_angle(k as f64 * PI / 3.0)));
        let points: Vec<Point> = x.iter().map(|p| Point { x: p.x, y: p.y }).collect();
        let tri = delaunator::triangulate(&points);
        assert_eq!(tri.len(), 6);
        (x, tri)
    }

    /// The triangle at the origin between the neighbours at `k·60°` and
    /// `(k+1)·60°`.
    fn sector(tri: &Triangulation, x: &[DVec2], k: usize) -> usize {
        let mid = DVec2::from_angle((k as f64 + 0.5) * PI / 3.0) * 0.5;
        (0..tri.len())
            .find(|&t| {
                let c: Vec<DVec2> = (0..3).map(|m| x[tri.triangles[3 * t + m]]).collect();
                let s = |a: DVec2, b: DVec2| (b - a).perp_dot(mid - a);
                let (s1, s2, s3) = (s(c[0], c[1]), s(c[1], c[2]), s(c[2], c[0]));
                (s1 > 0.0 && s2 > 0.0 && s3 > 0.0) || (s1 < 0.0 && s2 < 0.0 && s3 < 0.0)
            })
            .unwrap()
    }

    fn wet_at_origin(wet_sectors: &[usize]) -> DVec2 {
        let (x, tri) = hexagon();
        let mut flooded = vec![false; tri.len()];
        for &k in wet_sectors {
            flooded[sector(&tri, &x, k)] = true;
        }
        let band: Vec<usize> = (0..x.len()).collect();
        let mut wet = vec![DVec2::ZERO; x.len()];
        add_wetted_sectors(&tri, &flooded, &band, &x, &mut wet);
        wet[0]
    }

    #[test]
    fn one_sector_integrates_the_inward_normal() {
        // Sector 0°–60°: ∫ −n dθ = (sin 0 − sin 60°, cos 60° − cos 0).
        let w = wet_at_origin(&[0]);
        let expected = DVec2::new(-(3f64.sqrt()) / 2.0, -0.5);
        assert!((w - expected).length() < 1e-14, "{w}");
    }

    #[test]
    fn sectors_of_a_channel_grain_are_the_difference_of_its_sides() {
        // Wet all round: nothing; the lower half (180°–360°): 2 ŷ, pushing
        // the grain from the wet side to the dry one.
        assert!(wet_at_origin(&[0, 1, 2, 3, 4, 5]).length() < 1e-14);
        let half = wet_at_origin(&[3, 4, 5]);
        assert!((half - DVec2::new(0.0, 2.0)).length() < 1e-14, "{half}");
        // A grain in a channel along x with its walls at ±60°…±120°: wet
        // behind (120°–240°) it gets √3 x̂; wet ahead as well (−60°–60°),
        // the two sides cancel; wet behind and on 0°–60° ahead, the
        // difference (√3 − √3/2, −1/2).
        let s3 = 3f64.sqrt();
        let behind = wet_at_origin(&[2, 3]);
        assert!((behind - DVec2::new(s3, 0.0)).length() < 1e-14, "{behind}");
        assert!(wet_at_origin(&[2, 3, 5, 0]).length() < 1e-14);
        let part = wet_at_origin(&[2, 3, 0]);
        let expected = DVec2::new(s3 - s3 / 2.0, -0.5);
        assert!((part - expected).length() < 1e-14, "{part}");
    }
}
