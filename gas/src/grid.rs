//! Finite-volume grids: planar (x, optional periodic y), axisymmetric radial
//! and 2D polar (r, θ), with optional geometric radial stretching.
//!
//! All extents are per unit height of the Hele-Shaw gap (the solver is 2D):
//! face "areas" are lengths in m (area per metre of height), cell "volumes"
//! are areas in m². On cylindrical grids the radial face at radius `r` has
//! area `r Δθ` and the cell `[r₋, r₊] × Δθ` has volume `(r₊² − r₋²) Δθ / 2`
//! exactly, so `A₊ − A₋ = (r₊ − r₋) Δθ = ∫ dV / r` and the geometric source
//! `p ∫ dV/r` balances the flux difference of a uniform pressure to round-off.

use crate::error::GasError;
use std::f64::consts::TAU;

/// Coordinate system of the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Geometry {
    /// Cartesian x (and periodic y when the grid has more than one row).
    Planar,
    /// Cylindrical (r, θ): axisymmetric radial when `n_theta == 1`, polar otherwise.
    Cylindrical,
}

/// Radial (x) spacing of the cell faces.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum RadialSpacing {
    /// Equal widths.
    Uniform,
    /// Geometric stretching: `Δr_{i+1} = ratio · Δr_i` (ratio in [0.5, 2]).
    Geometric {
        /// Width ratio of neighbouring cells (dimensionless).
        ratio: f64,
    },
}

/// A structured grid of `n_r × n_theta` cells; cell (i, j) has linear index
/// `j * n_r + i` (radial index fastest).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Grid {
    geometry: Geometry,
    /// Radial (x) face positions, m, `n_r + 1` values, increasing.
    r_faces: Vec<f64>,
    n_theta: usize,
    /// Transverse cell width: Δθ in rad (cylindrical) or Δy in m (planar).
    d_theta: f64,
}

fn check_cells(name: &str, n: usize) -> Result<(), GasError> {
    if (1..=1 << 24).contains(&n) {
        Ok(())
    } else {
        Err(GasError::invalid(name, n, "an integer in [1, 16777216]"))
    }
}

fn faces(r_min: f64, r_max: f64, n: usize, spacing: RadialSpacing) -> Result<Vec<f64>, GasError> {
    if !(r_min.is_finite() && r_max.is_finite()) || r_max <= r_min {
        return Err(GasError::invalid(
            "grid extent (min, max)",
            format!("({r_min}, {r_max})"),
            "finite values with max > min (an empty or inverted grid is refused)",
        ));
    }
    let len = r_max - r_min;
    let f: Vec<f64> = match spacing {
        RadialSpacing::Uniform => (0..=n)
            .map(|k| {
                if k == n {
                    r_max
                } else {
                    r_min + len * (k as f64 / n as f64)
                }
            })
            .collect(),
        RadialSpacing::Geometric { ratio } => {
            if !(ratio.is_finite() && (0.5..=2.0).contains(&ratio)) {
                return Err(GasError::invalid("stretching ratio", ratio, "[0.5, 2]"));
            }
            if ratio == 1.0 {
                return faces(r_min, r_max, n, RadialSpacing::Uniform);
            }
            // Δr_0 (q^n − 1)/(q − 1) = len.
            let q = ratio;
            let dr0 = len * (q - 1.0) / (q.powi(n as i32) - 1.0);
            let mut out = Vec::with_capacity(n + 1);
            let mut r = r_min;
            let mut dr = dr0;
            for k in 0..=n {
                out.push(if k == n { r_max } else { r });
                r += dr;
                dr *= q;
            }
            out
        }
    };
    if f.windows(2).any(|w| w[1] <= w[0]) {
        return Err(GasError::invalid(
            "grid cells",
            n,
            "few enough cells that every cell has positive width in floating point",
        ));
    }
    Ok(f)
}

impl Grid {
    /// Planar 1D grid on `[x_min, x_max]` with `cells` equal cells.
    pub fn planar(x_min: f64, x_max: f64, cells: usize) -> Result<Self, GasError> {
        check_cells("cells", cells)?;
        Ok(Grid {
            geometry: Geometry::Planar,
            r_faces: faces(x_min, x_max, cells, RadialSpacing::Uniform)?,
            n_theta: 1,
            d_theta: 1.0,
        })
    }

    /// Planar 2D grid `[x_min, x_max] × [0, y_length)`, periodic in y.
    pub fn planar_2d(
        x_min: f64,
        x_max: f64,
        nx: usize,
        y_length: f64,
        ny: usize,
    ) -> Result<Self, GasError> {
        check_cells("nx", nx)?;
        check_cells("ny", ny)?;
        crate::error::check_positive("y_length", y_length)?;
        Ok(Grid {
            geometry: Geometry::Planar,
            r_faces: faces(x_min, x_max, nx, RadialSpacing::Uniform)?,
            n_theta: ny,
            d_theta: y_length / ny as f64,
        })
    }

    /// Axisymmetric radial 1D grid on `[r_min, r_max]`, r_min ≥ 0 (one cell in θ, Δθ = 2π).
    pub fn radial(
        r_min: f64,
        r_max: f64,
        cells: usize,
        spacing: RadialSpacing,
    ) -> Result<Self, GasError> {
        Self::polar(r_min, r_max, cells, 1, spacing)
    }

    /// 2D polar grid `[r_min, r_max] × [0, 2π)`, r_min ≥ 0, periodic in θ.
    pub fn polar(
        r_min: f64,
        r_max: f64,
        n_r: usize,
        n_theta: usize,
        spacing: RadialSpacing,
    ) -> Result<Self, GasError> {
        check_cells("n_r", n_r)?;
        check_cells("n_theta", n_theta)?;
        if r_min.is_nan() || r_min < 0.0 {
            return Err(GasError::invalid("r_min", r_min, "r_min >= 0 m"));
        }
        Ok(Grid {
            geometry: Geometry::Cylindrical,
            r_faces: faces(r_min, r_max, n_r, spacing)?,
            n_theta,
            d_theta: TAU / n_theta as f64,
        })
    }

    /// The cylindrical grid with the same radial faces and `n_theta`
    /// azimuthal cells over [0, 2π) (Δθ = 2π/n_theta): the polar grid of a
    /// radial one, or the radial grid (`n_theta = 1`) of a polar one.
    /// Refused on planar grids.
    pub fn with_n_theta(&self, n_theta: usize) -> Result<Self, GasError> {
        check_cells("n_theta", n_theta)?;
        if self.geometry != Geometry::Cylindrical {
            return Err(GasError::invalid(
                "geometry",
                "planar",
                "a cylindrical (radial or polar) grid",
            ));
        }
        Ok(Grid {
            geometry: Geometry::Cylindrical,
            r_faces: self.r_faces.clone(),
            n_theta,
            d_theta: TAU / n_theta as f64,
        })
    }

    /// Coordinate system.
    pub fn geometry(&self) -> Geometry {
        self.geometry
    }
    /// Number of radial (x) cells.
    pub fn n_r(&self) -> usize {
        self.r_faces.len() - 1
    }
    /// Number of azimuthal (y) cells.
    pub fn n_theta(&self) -> usize {
        self.n_theta
    }
    /// Total number of cells.
    pub fn cells(&self) -> usize {
        self.n_r() * self.n_theta
    }
    /// Linear index of cell (i, j).
    #[inline]
    pub fn index(&self, i: usize, j: usize) -> usize {
        j * self.n_r() + i
    }
    /// Radial (x) face positions, m (`n_r + 1` values).
    pub fn r_faces(&self) -> &[f64] {
        &self.r_faces
    }
    /// Inner radius (x_min), m.
    pub fn r_min(&self) -> f64 {
        self.r_faces[0]
    }
    /// Outer radius (x_max), m.
    pub fn r_max(&self) -> f64 {
        *self.r_faces.last().expect("grid has faces")
    }
    /// Radial width of cell column i, m.
    pub fn dr(&self, i: usize) -> f64 {
        self.r_faces[i + 1] - self.r_faces[i]
    }
    /// Cell-centre radius (x) of column i (face midpoint), m.
    pub fn r_centre(&self, i: usize) -> f64 {
        0.5 * (self.r_faces[i] + self.r_faces[i + 1])
    }
    /// All cell-centre radii (x), m.
    pub fn r_centres(&self) -> Vec<f64> {
        (0..self.n_r()).map(|i| self.r_centre(i)).collect()
    }
    /// Transverse width: Δθ in rad (cylindrical) or Δy in m (planar).
    pub fn d_theta(&self) -> f64 {
        self.d_theta
    }
    /// The point of radial coordinate `r` (m) and transverse coordinate `s`
    /// (θ in rad on a cylindrical grid, y in m on a planar one) in Cartesian
    /// coordinates relative to the grid origin, m: (r cos θ, r sin θ), or
    /// (x, y) on a planar grid.
    pub fn cartesian(&self, r: f64, s: f64) -> [f64; 2] {
        match self.geometry {
            Geometry::Planar => [r, s],
            Geometry::Cylindrical => [r * s.cos(), r * s.sin()],
        }
    }
    /// Cell-centre angle θ_j (rad) or y_j (m).
    pub fn theta_centre(&self, j: usize) -> f64 {
        (j as f64 + 0.5) * self.d_theta
    }
    /// Area (per unit height, m) of the radial face with index `f` (0..=n_r).
    pub fn radial_face_area(&self, f: usize) -> f64 {
        match self.geometry {
            Geometry::Planar => self.d_theta,
            Geometry::Cylindrical => self.r_faces[f] * self.d_theta,
        }
    }
    /// Area (per unit height, m) of the azimuthal faces of column i.
    pub fn theta_face_area(&self, i: usize) -> f64 {
        self.dr(i)
    }
    /// Volume (per unit height, m²) of a cell in column i.
    pub fn volume(&self, i: usize) -> f64 {
        match self.geometry {
            Geometry::Planar => self.dr(i) * self.d_theta,
            Geometry::Cylindrical => {
                let (a, b) = (self.r_faces[i], self.r_faces[i + 1]);
                0.5 * (b - a) * (b + a) * self.d_theta
            }
        }
    }
    /// `∫ dV / r` over a cell of column i (m), the weight of the geometric
    /// sources `p/r` and `ρv²/r`: `Δr Δθ` exactly. Zero on planar grids.
    pub fn inverse_radius_integral(&self, i: usize) -> f64 {
        match self.geometry {
            Geometry::Planar => 0.0,
            Geometry::Cylindrical => self.dr(i) * self.d_theta,
        }
    }
    /// Azimuthal cell width at the cell centre (m): `r_c Δθ` or Δy.
    pub fn transverse_width(&self, i: usize) -> f64 {
        match self.geometry {
            Geometry::Planar => self.d_theta,
            Geometry::Cylindrical => self.r_centre(i) * self.d_theta,
        }
    }
    /// Total volume of the grid (per unit height), m².
    pub fn total_volume(&self) -> f64 {
        (0..self.n_r()).map(|i| self.volume(i)).sum::<f64>() * self.n_theta as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polar_volumes_and_areas_are_exact() {
        let g = Grid::polar(0.1, 1.0, 50, 16, RadialSpacing::Geometric { ratio: 1.03 }).unwrap();
        let exact = std::f64::consts::PI * (1.0 - 0.01);
        // Sum of 800 exact cell volumes: round-off.
        assert!((g.total_volume() - exact).abs() < 1e-13 * exact);
        assert!((g.r_max() - 1.0).abs() == 0.0);
        for i in 0..g.n_r() {
            // A+ − A− = ∫ dV / r = Δr Δθ (exactly in exact arithmetic).
            let d = g.radial_face_area(i + 1) - g.radial_face_area(i);
            assert!((d - g.inverse_radius_integral(i)).abs() < 1e-15);
        }
        for i in 1..g.n_r() {
            // Δr ≈ 0.01 from face radii ≤ 1: ~1e-14 each; a wrong spacing is 3e-2 off.
            assert!((g.dr(i) / g.dr(i - 1) - 1.03).abs() < 1e-9);
        }
    }

    #[test]
    fn empty_or_inverted_grids_are_refused() {
        assert!(Grid::planar(1.0, 0.0, 10).is_err());
        assert!(Grid::planar(0.0, 1.0, 0).is_err());
        assert!(Grid::polar(-0.1, 1.0, 10, 4, RadialSpacing::Uniform).is_err());
        let e = Grid::planar(0.0, 0.0, 10).unwrap_err();
        assert!(e.to_string().contains("max > min"), "{e}");
        assert!(Grid::radial(0.0, 1.0, 10, RadialSpacing::Geometric { ratio: 3.0 }).is_err());
    }
}
