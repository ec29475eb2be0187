//! Grain ↔ gas-cell transfer: deposition of per-grain quantities (solid
//! volume, exchanged momentum and energy) onto the gas grid, and
//! interpolation of gas fields (velocity, pressure gradient, density, sound
//! speed, α) to the grains, by one operator and its transpose.
//!
//! # The operator
//! Each gas step, [`Transfer::update`] locates the grains on the grid and
//! builds the compact **cloud-in-cell** weights `D` (`sprs` matrix, cells ×
//! grains, ≤ 4 entries per grain, each column summing to 1): bilinear in
//! (r, θ) between the four surrounding cell centres on cylindrical grids,
//! in (x, y) on planar ones, periodic in θ / y, one-sided (all weight in the
//! end column) between a grid end and its first cell centre. The grid-independent
//! smoothing is then an **implicit diffusion filter**: `m` backward-Euler steps
//! `S = A⁻¹M` of a conservative finite-volume diffusion with no-flux ends
//! (`A = M − L`, `M = diag(V_c)`, `L` the diffusion operator), factorised once
//! per grid (sparse Cholesky, `faer`) in [`Transfer::new`] and reused.
//!
//! The full weights are `W = M Sᵐ M⁻¹ D` (cells × grains, dense in principle,
//! never formed). With `V_c` the cell's gas volume (m³):
//! * deposition, per unit volume: `q_c = Σ_g W_cg Q_g / V_c` — computed as
//!   `Sᵐ (M⁻¹ D Q)` ([`Transfer::deposit`]);
//! * interpolation, a weighted average: `⟨q⟩_g = Σ_c W_cg q_c` — computed as
//!   `Dᵀ Sᵐ q` ([`Transfer::interpolate`]), the exact transpose because `A`
//!   is symmetric (`(M Sᵐ M⁻¹)ᵀ = Sᵐ`);
//! * `Σ_c W_cg = 1` for every grain inside the grid (`L·1 = 0` makes
//!   `1ᵀ M A⁻¹ = 1ᵀ`), so the deposited total `Σ_c V_c q_c` equals the grains'
//!   `Σ_g Q_g` and a constant field interpolates to itself, both to round-off;
//! * hence `Σ_g Q_g ⟨u⟩_g = Σ_c V_c q_c u_c`: the drag work the grains feel
//!   is the work the gas gives, term for term.
//!
//! # Smoothing width
//! One filter step `(1 − b∇²)⁻¹` adds the variance `2b` per direction, and the
//! cloud-in-cell deposit spreads a grain by `h²/6` on average (`h` the
//! centre spacing). On each face the `m` steps share the variance
//! `max(w, h)² − h²/6`, so the total kernel has the standard deviation `w` per
//! direction wherever the grid is finer than `w`, and one cell where it is
//! coarser. The default `w = 3 d_p` ([`DEFAULT_WIDTH_PER_DIAMETER`]) gives
//! "3 grain diameters or one cell, whichever is larger". `m = 2` by default:
//! one step's kernel (the 2D Green's function `K₀`) has a logarithmic peak that
//! the grid resolves differently; two steps give a bounded, nearly Gaussian
//! kernel at twice the solve cost. A direct Gaussian per grain would also be
//! conservative after normalisation, but needs many more weights per grain
//! (its support spans several cells each way) and cell integrals of a
//! Gaussian over annular sectors; the filter costs two sparse triangular
//! solves per quantity on the grid, whatever the number of grains.
//!
//! # Vectors
//! Cell vectors are in the gas solver's components: (x, y) on planar grids,
//! (u_r, u_θ) in the basis at the cell centre on cylindrical ones. A grain's
//! Cartesian vector is split in the basis at the grain ([`LocalBasis`]); the
//! radial component is transferred as a scalar and the azimuthal one as its
//! moment about the origin (`r F_θ` deposited and divided by the cell-centre
//! radius; `u_θ / r_c` interpolated and multiplied by the grain's radius).
//! This conserves exactly the radial force sum, the torque about the ring
//! centre (the gas's angular momentum) and the exchanged power
//! `Σ_g F_g·⟨u⟩_g = Σ_c V_c (f_r u_r + f_θ u_θ)_c`.
//!
//! # Grains outside the grid
//! A grain beyond the radial (x) extent `[r_min, r_max]` (inside the tube
//! radius `r_0` or past `r_far`) or with a non-finite position has an empty
//! column: it deposits nothing, interpolates to 0 and is counted in
//! [`Transfer::outside`]; [`Transfer::is_inside`] tells the caller to give it
//! no gas force, which keeps the exchange exact.
//!
//! # Gas fraction
//! The gas is averaged over the gap: a cell's gas volume is `A_c H` (the
//! grid's cell area times the gap height, [`CellDepth::Gap`]) or `Δx A_x` on a
//! planar 1D grid ([`CellDepth::CrossSection`]), and the grains' volume is the
//! sphere volume `4/3 π r³`, so `α = max(1 − Σ_g W_cg V_g / V_c, α_min)`
//! ([`Transfer::gas_fraction`]).
//!
//! # Cost
//! Measured with `cargo test --release -p coupling --lib transfer::tests::timing
//! -- --ignored --nocapture` (10⁴-cell polar grid, 10⁵ random grains, CPU time
//! of one thread on a 2-core machine shared with other builds, so an upper
//! bound): factorisation once per grid 40–75 ms; [`Transfer::update`] 27–34 ms,
//! of which all but the two counting passes (~3 ms) runs in parallel; one
//! filter pass 1–3 ms for 1–2 fields; a scalar deposit or interpolation 3–7 ms,
//! a vector one 6–12 ms. Several fields share a filter pass in
//! [`Transfer::deposit_many`] / [`Transfer::interpolate_many`].
//!
//! # Determinism
//! Grains are located in parallel, each by one task; each row of `D` is
//! assembled by one task and lists its grains in increasing index, the row
//! (cell) sums of the deposit run in that order and the filter solves are
//! sequential, so results are bitwise the same for any thread count.

mod filter;
mod map;
#[cfg(test)]
mod tests;

use crate::error::{Error, Result};
use filter::DiffusionFilter;
pub use filter::FilterSolver;
use gas::grid::{Geometry, Grid};
use glam::DVec2;
use map::{GrainFrame, GridGeometry};
use rayon::prelude::*;
use sprs::CsMat;

/// Default smoothing width in grain diameters (the width is `3 d_p`, or one
/// cell where the grid is coarser).
pub const DEFAULT_WIDTH_PER_DIAMETER: f64 = 3.0;
/// Default number of implicit filter steps.
pub const DEFAULT_FILTER_STEPS: usize = 2;
/// Default floor of the gas volume fraction α.
pub const DEFAULT_ALPHA_MIN: f64 = 0.2;
/// Largest number of filter steps accepted.
pub const MAX_FILTER_STEPS: usize = 8;

/// How a grid cell's measure becomes a gas volume (m³).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CellDepth {
    /// Hele-Shaw gap of height `height` (m): gas volume = cell area × H
    /// (planar 2D, radial and polar grids; on a planar 1D grid the cell is
    /// Δx × 1 m, so this is a 1 m wide channel of height H).
    Gap {
        /// Gap height H, m.
        height: f64,
    },
    /// Planar 1D (one row) only: gas volume = Δx × `area`.
    CrossSection {
        /// Cross-section area of the channel, m².
        area: f64,
    },
}

/// Parameters of the transfer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransferParams {
    /// Smoothing width `w` (m): the standard deviation per direction of the
    /// deposition kernel where the grid is finer; one cell where it is
    /// coarser. `[0, ∞)`; 0 means one cell everywhere.
    pub width: f64,
    /// Implicit filter steps sharing the width, `1..=8`.
    pub filter_steps: usize,
    /// Gas volume of a cell.
    pub depth: CellDepth,
    /// Position of the grid's origin in the grains' coordinates, m (the ring
    /// centre for cylindrical grids; x = 0, y = 0 for planar ones).
    pub origin: DVec2,
    /// Floor of the gas volume fraction α, in (0, 1).
    pub alpha_min: f64,
    /// How the filter's system is solved (the same system either way).
    pub solver: FilterSolver,
}

impl TransferParams {
    /// Defaults for grains of (mean) diameter `d_p` (m) in a gap of height
    /// `gap_height` (m): width `3 d_p`, two filter steps, origin at (0, 0),
    /// `α_min = 0.2`.
    pub fn for_grains(d_p: f64, gap_height: f64) -> Self {
        TransferParams {
            width: DEFAULT_WIDTH_PER_DIAMETER * d_p,
            filter_steps: DEFAULT_FILTER_STEPS,
            depth: CellDepth::Gap { height: gap_height },
            origin: DVec2::ZERO,
            alpha_min: DEFAULT_ALPHA_MIN,
            solver: FilterSolver::Spectral,
        }
    }

    /// Check the parameters against `grid`; the error names the field and
    /// its allowed range.
    pub fn validate(&self, grid: &Grid) -> Result<()> {
        if !(self.width.is_finite() && self.width >= 0.0) {
            return Err(Error::Invalid(format!(
                "transfer width = {} m: must be finite and >= 0 m",
                self.width
            )));
        }
        if !(1..=MAX_FILTER_STEPS).contains(&self.filter_steps) {
            return Err(Error::Invalid(format!(
                "transfer filter_steps = {}: must be an integer in [1, {MAX_FILTER_STEPS}]",
                self.filter_steps
            )));
        }
        match self.depth {
            CellDepth::Gap { height } => {
                if !(height.is_finite() && height > 0.0) {
                    return Err(Error::Invalid(format!(
                        "transfer gap height = {height} m: must be finite and > 0 m"
                    )));
                }
            }
            CellDepth::CrossSection { area } => {
                if !(area.is_finite() && area > 0.0) {
                    return Err(Error::Invalid(format!(
                        "transfer cross-section area = {area} m²: must be finite and > 0 m²"
                    )));
                }
                if grid.geometry() != Geometry::Planar || grid.n_theta() != 1 {
                    return Err(Error::Invalid(
                        "transfer depth: a cross-section area applies to a planar 1D grid only \
                         (use the gap height on 2D, radial and polar grids)"
                            .into(),
                    ));
                }
            }
        }
        if !(self.origin.x.is_finite() && self.origin.y.is_finite()) {
            return Err(Error::Invalid(format!(
                "transfer origin = ({}, {}) m: must be finite",
                self.origin.x, self.origin.y
            )));
        }
        if !(self.alpha_min > 0.0 && self.alpha_min < 1.0) {
            return Err(Error::Invalid(format!(
                "transfer alpha_min = {}: must be in (0, 1)",
                self.alpha_min
            )));
        }
        Ok(())
    }
}

/// Orthonormal basis at a point: radial and azimuthal unit vectors about the
/// origin on cylindrical grids, x̂ and ŷ on planar grids.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalBasis {
    /// r̂ (or x̂).
    pub radial: DVec2,
    /// θ̂ = ẑ × r̂ (or ŷ).
    pub azimuthal: DVec2,
}

impl LocalBasis {
    /// The Cartesian basis (planar grids).
    pub const CARTESIAN: LocalBasis = LocalBasis {
        radial: DVec2::X,
        azimuthal: DVec2::Y,
    };

    /// Basis at angle θ (rad): r̂ = (cos θ, sin θ).
    pub fn at_angle(theta: f64) -> Self {
        let (sin, cos) = theta.sin_cos();
        Self::from_cos_sin(cos, sin)
    }

    fn from_cos_sin(cos: f64, sin: f64) -> Self {
        LocalBasis {
            radial: DVec2::new(cos, sin),
            azimuthal: DVec2::new(-sin, cos),
        }
    }

    /// Components `(v_r, v_θ)` of the Cartesian vector `v` in this basis
    /// (same unit as `v`).
    #[inline]
    pub fn to_local(&self, v: DVec2) -> DVec2 {
        DVec2::new(v.dot(self.radial), v.dot(self.azimuthal))
    }

    /// Cartesian vector of the components `(v_r, v_θ)` in this basis.
    #[inline]
    pub fn to_cartesian(&self, local: DVec2) -> DVec2 {
        local.x * self.radial + local.y * self.azimuthal
    }
}

/// Volume of a sphere of radius `radius` (m), m³: a grain's solid volume
/// (the DEM's own formula, [`dem::sphere_volume`]).
pub use dem::sphere_volume;

/// Gas volume fraction of a cell with solid volume fraction `solid_fraction`:
/// `max(1 − φ, α_min)` (dimensionless).
#[inline]
pub fn gas_fraction_from_solid(solid_fraction: f64, alpha_min: f64) -> f64 {
    (1.0 - solid_fraction).max(alpha_min)
}

/// What [`Transfer::gas_fraction`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GasFractionReport {
    /// Cells where `1 − φ` fell below `α_min` and α was set to the floor.
    pub floored_cells: usize,
    /// Smallest `1 − φ` before the floor (1 when there are no grains).
    pub min_unfloored: f64,
}

/// The grain ↔ cell transfer on one gas grid.
#[derive(Debug)]
pub struct Transfer {
    params: TransferParams,
    geom: GridGeometry,
    filter: DiffusionFilter,
    /// Gas volume per unit grid measure, m (H, or A_x / Δy on planar 1D).
    depth_factor: f64,
    /// Compact weights, cells × grains, row (cell) major.
    csr: CsMat<f64>,
    /// The same, column (grain) major, in compact form.
    slots: map::Slots,
    frames: Vec<GrainFrame>,
    outside: usize,
    /// The positions of the last update (m): an update with the same
    /// positions, bit for bit, keeps the weights.
    positions: Vec<DVec2>,
}

/// Cell fields after the smoothing filter (`Sᵐ q`, per-volume or
/// intensive as given), from [`Transfer::smooth`]; evaluated at the grains
/// of any update by [`Transfer::at_grains`].
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Smoothed {
    cells: usize,
    /// The fields one after the other, `cells` values each.
    columns: Vec<f64>,
}

impl Smoothed {
    /// Number of fields.
    pub fn len(&self) -> usize {
        self.columns.len().checked_div(self.cells).unwrap_or(0)
    }
    /// True when no field was smoothed.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Smoothed field `k` (one value per cell), if there is one.
    pub fn field(&self, k: usize) -> Option<&[f64]> {
        self.columns.get(k * self.cells..(k + 1) * self.cells)
    }
}

/// Whether two position lists are equal bit for bit (NaN included, so a
/// non-finite position is compared as stored, not as a number).
fn same_bits(a: &[DVec2], b: &[DVec2]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(p, q)| p.x.to_bits() == q.x.to_bits() && p.y.to_bits() == q.y.to_bits())
}

fn check_len(name: &str, got: usize, want: usize, what: &str) -> Result<()> {
    if got == want {
        Ok(())
    } else {
        Err(Error::Invalid(format!(
            "transfer: {name} has {got} values, expected {want} ({what})"
        )))
    }
}

impl Transfer {
    /// Validate `params`, assemble and factorise the filter of `grid` (once
    /// per grid). No grains yet: call [`Self::update`].
    pub fn new(grid: &Grid, params: TransferParams) -> Result<Self> {
        params.validate(grid)?;
        let filter = DiffusionFilter::new(grid, params.width, params.filter_steps, params.solver)?;
        let depth_factor = match params.depth {
            CellDepth::Gap { height } => height,
            CellDepth::CrossSection { area } => area / grid.d_theta(),
        };
        let mut t = Transfer {
            params,
            geom: GridGeometry::new(grid, params.origin),
            filter,
            depth_factor,
            csr: CsMat::zero((grid.cells(), 0)),
            slots: map::Slots::default(),
            frames: Vec::new(),
            outside: 0,
            positions: vec![DVec2::NAN],
        };
        t.update(&[]);
        Ok(t)
    }

    /// Rebuild the grain → cell weights for the grain positions `positions`
    /// (m, the grains' coordinates); the filter is reused, and so are the
    /// buffers of the previous update. The same positions as last time (bit
    /// for bit; a reordering of the grains counts as new positions) keep
    /// the weights: the coupled step updates at the end of one gas step and
    /// again at the start of the next, where the grains have not moved.
    pub fn update(&mut self, positions: &[DVec2]) {
        if same_bits(positions, &self.positions) {
            return;
        }
        self.positions.clear();
        self.positions.extend_from_slice(positions);
        let shape = (self.geom.n_r * self.geom.n_theta, positions.len());
        let old = std::mem::replace(&mut self.csr, CsMat::zero((0, 0)));
        let mut csr = old.into_raw_storage();
        self.outside = map::build(
            &self.geom,
            positions,
            &mut self.frames,
            &mut self.slots,
            &mut csr,
        );
        // The checked constructor re-verifies the structure (O(nnz), a small
        // part of the build).
        self.csr = CsMat::new(shape, csr.0, csr.1, csr.2);
    }

    /// The grain positions of the last [`Self::update`] (m): with the grid
    /// and the parameters, all the operator depends on (a checkpoint keeps
    /// these and rebuilds the operator).
    pub fn positions(&self) -> &[DVec2] {
        &self.positions
    }

    /// The parameters.
    pub fn params(&self) -> &TransferParams {
        &self.params
    }
    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.csr.rows()
    }
    /// Number of grains of the last [`Self::update`].
    pub fn grains(&self) -> usize {
        self.csr.cols()
    }
    /// Grains outside the grid at the last update (deposit nothing,
    /// interpolate to 0).
    pub fn outside(&self) -> usize {
        self.outside
    }
    /// Whether grain `g` is on the grid (false also for an index past the end).
    pub fn is_inside(&self, g: usize) -> bool {
        g < self.grains() && self.slots.cic[g].is_inside()
    }
    /// The compact cloud-in-cell weights `D` (cells × grains, CSR; each
    /// inside grain's column sums to 1). The smoothing filter acts on top.
    pub fn compact_weights(&self) -> &CsMat<f64> {
        &self.csr
    }
    /// Gas volume per unit of the grid's cell measure (m): the gap height H,
    /// or `A_x / Δy` on a planar 1D grid.
    pub fn depth(&self) -> f64 {
        self.depth_factor
    }
    /// Gas volume of cell `c` (m³); `c < cells()` (indexes like a slice).
    pub fn gas_volume(&self, c: usize) -> f64 {
        self.filter.volume()[c] * self.depth_factor
    }
    /// Basis at grain `g` of the last update (radial/azimuthal about the
    /// origin, or Cartesian); `g < grains()` (indexes like a slice).
    pub fn grain_basis(&self, g: usize) -> LocalBasis {
        let f = self.frames[g];
        LocalBasis::from_cos_sin(f.cos, f.sin)
    }
    /// Basis at the point `position` (m, the grains' coordinates): about the
    /// grid's origin on cylindrical grids (r̂ = x̂ at the origin itself),
    /// Cartesian on planar ones.
    pub fn basis_at(&self, position: DVec2) -> LocalBasis {
        let (frame, _) = self.geom.locate(position);
        LocalBasis::from_cos_sin(frame.cos, frame.sin)
    }
    /// Basis of the components of cell `c`'s vectors (`c < cells()`), at the cell centre
    /// (on an axisymmetric grid, `n_θ = 1`, the components hold at every
    /// angle and this is the basis at the nominal centre θ = π).
    pub fn cell_basis(&self, c: usize) -> LocalBasis {
        match self.geom.geometry {
            Geometry::Planar => LocalBasis::CARTESIAN,
            Geometry::Cylindrical => {
                let j = c / self.geom.n_r;
                LocalBasis::at_angle((j as f64 + 0.5) * self.geom.d_theta)
            }
        }
    }

    /// Deposit the per-grain quantities `per_grain` (any unit U, one per
    /// grain) as per-volume cell values `out_per_cell` (U/m³):
    /// `q_c = Σ_g W_cg Q_g / V_c`.
    pub fn deposit(&self, per_grain: &[f64], out_per_cell: &mut [f64]) -> Result<()> {
        self.deposit_many(&[per_grain], &mut [out_per_cell])
    }

    /// [`Self::deposit`] of several quantities at once (one pass of the
    /// filter for all of them).
    pub fn deposit_many(
        &self,
        per_grain: &[&[f64]],
        out_per_cell: &mut [&mut [f64]],
    ) -> Result<()> {
        let (n_g, n_c) = (self.grains(), self.cells());
        check_len(
            "deposit outputs",
            out_per_cell.len(),
            per_grain.len(),
            "one per input",
        )?;
        for (q, o) in per_grain.iter().zip(out_per_cell.iter()) {
            check_len("deposit input", q.len(), n_g, "one per grain")?;
            check_len("deposit output", o.len(), n_c, "one per cell")?;
        }
        let k = per_grain.len();
        let mut work = vec![0.0; k * n_c];
        for (col, q) in work.chunks_exact_mut(n_c).zip(per_grain) {
            self.row_sums(q, col);
        }
        self.filter.apply(&mut work, k, true);
        let inv_depth = 1.0 / self.depth_factor;
        for (col, out) in work.chunks_exact(n_c).zip(out_per_cell.iter_mut()) {
            for (o, &y) in out.iter_mut().zip(col) {
                *o = y * inv_depth;
            }
        }
        Ok(())
    }

    /// Deposit Cartesian per-grain vectors (unit U each) as cell components
    /// per volume (U/m³): x, y on planar grids; r, θ at the cell centre on
    /// cylindrical ones (azimuthal part through its moment about the origin,
    /// see the module docs).
    pub fn deposit_vec(
        &self,
        per_grain: &[DVec2],
        out_r: &mut [f64],
        out_theta: &mut [f64],
    ) -> Result<()> {
        let (a, b) = self.vector_components(per_grain)?;
        self.deposit_many(&[&a, &b], &mut [out_r, &mut *out_theta])?;
        self.finish_vector_deposit(out_theta);
        Ok(())
    }

    /// The two scalar per-grain quantities that [`Self::deposit_vec`]
    /// deposits for Cartesian vectors `per_grain` (x and y on planar grids;
    /// the radial component and the moment `r v_θ` on cylindrical ones), for
    /// a caller that deposits them in one [`Self::deposit_many`] pass with
    /// other quantities and then calls [`Self::finish_vector_deposit`].
    pub fn vector_components(&self, per_grain: &[DVec2]) -> Result<(Vec<f64>, Vec<f64>)> {
        let n_g = self.grains();
        check_len(
            "vector deposit input",
            per_grain.len(),
            n_g,
            "one per grain",
        )?;
        let mut a = vec![0.0; n_g];
        let mut b = vec![0.0; n_g];
        let cyl = self.geom.geometry == Geometry::Cylindrical;
        a.par_chunks_mut(PAR_CHUNK)
            .zip(b.par_chunks_mut(PAR_CHUNK))
            .zip(per_grain.par_chunks(PAR_CHUNK))
            .zip(self.frames.par_chunks(PAR_CHUNK))
            .for_each(|(((a, b), v), f)| {
                for (((a, b), v), f) in a.iter_mut().zip(b.iter_mut()).zip(v).zip(f) {
                    if cyl {
                        let l = LocalBasis::from_cos_sin(f.cos, f.sin).to_local(*v);
                        *a = l.x;
                        *b = l.y * f.r;
                    } else {
                        *a = v.x;
                        *b = v.y;
                    }
                }
            });
        Ok((a, b))
    }

    /// Turn the deposited second component of [`Self::vector_components`]
    /// into the cell's θ (y) component: on cylindrical grids the deposited
    /// moment is divided by the cell-centre radius.
    pub fn finish_vector_deposit(&self, out_theta: &mut [f64]) {
        if self.geom.geometry == Geometry::Cylindrical {
            let n_r = self.geom.n_r;
            for (c, t) in out_theta.iter_mut().enumerate() {
                *t /= self.geom.r_centres[c % n_r];
            }
        }
    }

    /// Interpolate the cell field `per_cell` (any unit) to the grains as the
    /// weighted average `⟨q⟩_g = Σ_c W_cg q_c` (0 for grains outside).
    pub fn interpolate(&self, per_cell: &[f64], out_per_grain: &mut [f64]) -> Result<()> {
        self.interpolate_many(&[per_cell], &mut [out_per_grain])
    }

    /// [`Self::interpolate`] of several fields at once (one filter pass).
    pub fn interpolate_many(
        &self,
        per_cell: &[&[f64]],
        out_per_grain: &mut [&mut [f64]],
    ) -> Result<()> {
        check_len(
            "interpolate outputs",
            out_per_grain.len(),
            per_cell.len(),
            "one per input",
        )?;
        let smoothed = self.smooth(per_cell)?;
        for (k, out) in out_per_grain.iter_mut().enumerate() {
            self.at_grains(&smoothed, k, out)?;
        }
        Ok(())
    }

    /// The smoothing half of [`Self::interpolate_many`]: the filtered cell
    /// fields `Sᵐ q`, one filter pass for all of them. The filter does not
    /// depend on the grains, so the result can be evaluated at the grains of
    /// this update or of a later one ([`Self::at_grains`]) without solving
    /// again.
    pub fn smooth(&self, per_cell: &[&[f64]]) -> Result<Smoothed> {
        let n_c = self.cells();
        for q in per_cell {
            check_len("interpolate input", q.len(), n_c, "one per cell")?;
        }
        let k = per_cell.len();
        let mut work = Vec::with_capacity(k * n_c);
        for q in per_cell {
            work.extend_from_slice(q);
        }
        self.filter.apply(&mut work, k, false);
        Ok(Smoothed {
            cells: n_c,
            columns: work,
        })
    }

    /// Field `field` of `smoothed` at the grains of the last update:
    /// `⟨q⟩_g = (Dᵀ Sᵐ q)_g` (0 for grains outside).
    pub fn at_grains(&self, smoothed: &Smoothed, field: usize, out: &mut [f64]) -> Result<()> {
        check_len(
            "interpolate output",
            out.len(),
            self.grains(),
            "one per grain",
        )?;
        let col = smoothed.field(field).ok_or_else(|| {
            Error::Invalid(format!(
                "transfer: smoothed field {field} requested, {} smoothed on a grid of {} cells \
                 (this grid has {})",
                smoothed.len(),
                smoothed.cells,
                self.cells()
            ))
        })?;
        if smoothed.cells != self.cells() {
            return Err(Error::Invalid(format!(
                "transfer: fields smoothed on {} cells, this grid has {}",
                smoothed.cells,
                self.cells()
            )));
        }
        self.column_dots(col, out);
        Ok(())
    }

    /// Interpolate a cell vector field given in the cell components (x, y or
    /// r, θ at the cell centre) to Cartesian vectors at the grains (the
    /// transpose of [`Self::deposit_vec`]; zero for grains outside).
    pub fn interpolate_vec(
        &self,
        cell_r: &[f64],
        cell_theta: &[f64],
        out_per_grain: &mut [DVec2],
    ) -> Result<()> {
        let t_in = self.filter_input_theta(cell_theta)?;
        let smoothed = self.smooth(&[cell_r, &t_in])?;
        self.vector_at_grains(&smoothed, 0, out_per_grain)
    }

    /// The θ (y) component of a cell vector field as [`Self::smooth`] must
    /// take it for [`Self::vector_at_grains`]: on cylindrical grids the
    /// angular rate `u_θ / r_c`, on planar ones the component itself.
    pub fn filter_input_theta(&self, cell_theta: &[f64]) -> Result<Vec<f64>> {
        let n_c = self.cells();
        check_len(
            "interpolate_vec azimuthal input",
            cell_theta.len(),
            n_c,
            "one per cell",
        )?;
        let n_r = self.geom.n_r;
        Ok(match self.geom.geometry {
            Geometry::Cylindrical => cell_theta
                .iter()
                .enumerate()
                .map(|(c, &u)| u / self.geom.r_centres[c % n_r])
                .collect(),
            Geometry::Planar => cell_theta.to_vec(),
        })
    }

    /// The vector whose components are the smoothed fields `first` (r or x)
    /// and `first + 1` (the θ input of [`Self::filter_input_theta`]) as
    /// Cartesian vectors at the grains of the last update.
    pub fn vector_at_grains(
        &self,
        smoothed: &Smoothed,
        first: usize,
        out_per_grain: &mut [DVec2],
    ) -> Result<()> {
        let n_g = self.grains();
        check_len(
            "interpolate_vec output",
            out_per_grain.len(),
            n_g,
            "one per grain",
        )?;
        let mut a = vec![0.0; n_g];
        let mut b = vec![0.0; n_g];
        self.at_grains(smoothed, first, &mut a)?;
        self.at_grains(smoothed, first + 1, &mut b)?;
        let cyl = self.geom.geometry == Geometry::Cylindrical;
        out_per_grain
            .par_chunks_mut(PAR_CHUNK)
            .zip(a.par_chunks(PAR_CHUNK))
            .zip(b.par_chunks(PAR_CHUNK))
            .zip(self.frames.par_chunks(PAR_CHUNK))
            .for_each(|(((o, a), b), f)| {
                for (((o, &a), &b), f) in o.iter_mut().zip(a).zip(b).zip(f) {
                    *o = if cyl {
                        LocalBasis::from_cos_sin(f.cos, f.sin).to_cartesian(DVec2::new(a, b * f.r))
                    } else {
                        DVec2::new(a, b)
                    };
                }
            });
        Ok(())
    }

    /// Gas volume fraction per cell from the grains' solid volumes
    /// `grain_volumes` (m³ each, e.g. [`sphere_volume`]):
    /// `α_c = max(1 − Σ_g W_cg V_g / V_c, α_min)`.
    pub fn gas_fraction(
        &self,
        grain_volumes: &[f64],
        alpha: &mut [f64],
    ) -> Result<GasFractionReport> {
        self.deposit(grain_volumes, alpha)?;
        let mut report = GasFractionReport {
            floored_cells: 0,
            min_unfloored: 1.0,
        };
        for a in alpha.iter_mut() {
            let free = 1.0 - *a;
            report.min_unfloored = report.min_unfloored.min(free);
            if free < self.params.alpha_min {
                report.floored_cells += 1;
            }
            *a = gas_fraction_from_solid(*a, self.params.alpha_min);
        }
        Ok(report)
    }

    /// `out_c = Σ_g D_cg q_g` (extensive, per cell), parallel over cells,
    /// each row summed in grain order.
    fn row_sums(&self, q: &[f64], out: &mut [f64]) {
        let ptr = self.csr.indptr();
        let ptr = ptr.raw_storage();
        let idx = self.csr.indices();
        let dat = self.csr.data();
        out.par_chunks_mut(PAR_CHUNK)
            .enumerate()
            .for_each(|(chunk, out)| {
                let c0 = chunk * PAR_CHUNK;
                for (k, o) in out.iter_mut().enumerate() {
                    let c = c0 + k;
                    let mut s = 0.0;
                    for e in ptr[c]..ptr[c + 1] {
                        s += dat[e] * q[idx[e]];
                    }
                    *o = s;
                }
            });
    }

    /// `out_g = Σ_c D_cg y_c`, parallel over grains.
    fn column_dots(&self, y: &[f64], out: &mut [f64]) {
        let (n_r, n_t) = (self.geom.n_r, self.geom.n_theta);
        out.par_chunks_mut(PAR_CHUNK)
            .zip(self.slots.cic.par_chunks(PAR_CHUNK))
            .for_each(|(out, cic)| {
                for (o, w) in out.iter_mut().zip(cic) {
                    let (e, l) = w.entries(n_r, n_t);
                    let mut s = 0.0;
                    for &(c, w) in &e[..l] {
                        s += w * y[c];
                    }
                    *o = s;
                }
            });
    }
}

/// Items per parallel task in the per-grain and per-cell loops.
const PAR_CHUNK: usize = 2048;
