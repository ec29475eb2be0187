//! The finite-volume solver: volume-averaged Euler equations with a fixed (or
//! externally updated) gas volume fraction α,
//!
//! ```text
//! ∂(αρ)/∂t  + ∇·(αρu)          = S_m
//! ∂(αρu)/∂t + ∇·(αρuu + αp I)  = p∇α + S_u      (+ cylindrical terms)
//! ∂(αE)/∂t  + ∇·(α(E+p)u)      = S_E
//! ```
//!
//! on the grids of [`crate::grid`].
//!
//! # Discretisation
//! * MUSCL reconstruction of the primitive variables (ρ, u, v, p) with the
//!   chosen limiter; on stretched grids the one-sided differences are scaled
//!   to the cell width.
//! * Face flux `α_f A_f F(W_L, W_R)` with `α_f` the arithmetic mean of the two
//!   cells (the boundary cell's own α at a domain end) and `F` the chosen
//!   Riemann solver.
//! * Radial momentum source (geometric + nozzling, they combine exactly):
//!   `p_i (α_{i+½} A_{i+½} − α_{i−½} A_{i−½}) + α ρ v² ∫dV/r`, azimuthal
//!   momentum `p_i (α_{j+½} − α_{j−½}) Δr − S_uv`. The Coriolis-type term
//!   `S_uv ≈ α ρ u v ∫dV/r` is built from the radial-face fluxes of θ-momentum
//!   themselves, `S_uv = [F₋ (r_g − r₋) + F₊ (r₊ − r_g)] / r_g` (`F±` the
//!   α_f A_f-weighted fluxes, `r_g = ∫r dV / V` the cell's centroid radius):
//!   then `r_g` times the update telescopes to `r₋F₋ − r₊F₊`, so the axial
//!   angular momentum `Σ αρv ∫r dV` ([`GasSolver::angular_momentum`]) changes
//!   only through the domain ends (not at all between walls) and the θ-faces'
//!   `p∇α` torque, to round-off; the cell-centre product `αρuv ∫dV/r` it
//!   replaces agrees to second order but lost 0.13 % of the angular momentum
//!   of a closed annulus in 300 steps. The same products
//!   `p · α_f A_f` appear in the flux of a fluid at rest (all three Riemann
//!   solvers return exactly `(0, p, 0, 0)` for equal states at rest), so a
//!   uniform pressure at rest over any α field gives a zero update
//!   (well-balanced to round-off; the only round-off is in `p` recovered from
//!   `αE / α`).
//! * MUSCL–Hancock: half-step predictor of the primitive variables including
//!   the quasi-1D/cylindrical source terms (with `𝒜 = α A`), one Riemann solve
//!   per face. SSP-RK2: two forward-Euler stages averaged.
//! * External sources (persistent: [`GasSolver::sources_mut`]; for one step:
//!   [`GasSolver::step_exact_with_sources`]) enter every stage's update
//!   (`+ dt S`), so a step adds exactly `dt S V` to each cell; the Hancock
//!   predictor does not see them (first order in the source coupling, exact
//!   for sources constant over the step).
//!
//! # Positivity
//! 1. The limiters keep face values between neighbouring averages; after the
//!    Hancock predictor every face value of a cell is checked and the cell
//!    falls back to first order (no slope, no predictor) if any density or
//!    pressure would be ≤ 0.
//! 2. HLL/HLLC use Einfeldt–Batten speed bounds and Rusanov the maximal
//!    speed, which makes the first-order update positivity preserving under
//!    the CFL condition.
//! 3. Every new state (each RK stage too) is checked before it is accepted.
//!    If any cell has a non-positive density or pressure or is not finite,
//!    the whole step is redone from the old state at first order with the
//!    same dt (counted in [`GasSolver::first_order_retries`]); if that fails
//!    too the step returns [`GasError::NonPhysical`] with the cell, step and
//!    time, and the state is left unchanged.
//!
//! # Implementation (performance)
//! One fused pass per stage, parallel over blocks of 4–32 rows (θ lines): each
//! block reconstructs its rows (plus one halo row, recomputed), solves the
//! azimuthal and radial faces in structure-of-arrays batches with a
//! branch-free HLLC that the compiler vectorises, updates the conserved
//! variables and recovers the new primitives and CFL rate in the same sweep,
//! so only `U`, `W` and the geometry stream through memory. On x86-64 with
//! AVX2 the block code is compiled a second time with AVX2 enabled and chosen
//! at run time; without FMA contraction both copies give identical bits.
//!
//! # Determinism
//! Every parallel loop writes per-row outputs; the only reduction is the
//! maximum signal speed (exact, order independent). Results are bitwise
//! identical for any rayon thread count.

use rayon::prelude::*;

use crate::boundary::{ghost_state, Boundaries, Boundary, Side};
use crate::eos::{IdealGas, Primitive};
use crate::error::GasError;
use crate::grid::{Geometry, Grid};
use crate::riemann::{GasConstants, Hll, Hllc, RiemannFlux, Rusanov};
use crate::scheme::{
    Limiter, McLimiter, MinmodLimiter, RiemannSolverKind, SchemeConfig, SlopeLimiter,
    TimeIntegrator, VanLeerLimiter,
};
use crate::state::{CellSources, ConservedField, Totals};

mod kernel;
mod stepping;

use kernel::{primitives_pass, Recon, Stage};

type W4 = [f64; 4];
/// The four conserved-variable slices of a block of rows, as rayon zips them.
type Rows4<'a> = (
    ((&'a mut [f64], &'a mut [f64]), &'a mut [f64]),
    &'a mut [f64],
);

/// Relative slack on the CFL-stable step for a step that lands on a target
/// time or that a caller chose ([`GasSolver::step_exact`]): round-off only.
const CFL_ROUND_OFF: f64 = 1e-12;

/// Which sources a step applies.
#[derive(Clone, Copy)]
enum SourceChoice<'a> {
    /// The persistent ones of [`GasSolver::sources_mut`] (if any).
    Kept,
    /// These, for this step only.
    Given(&'a CellSources),
}

/// Items per rayon task at least: rows in the simple passes, blocks of
/// rows ([`rows_per_block`]) in the fused pass (bounds the scratch set-ups).
const MIN_ROWS_PER_TASK: usize = 2;
/// Below this many cells the passes run serially (rayon overhead dominates).
const PARALLEL_MIN_CELLS: usize = 8192;

/// First cell found unphysical in a row.
#[derive(Debug, Clone, Copy)]
struct BadCell {
    i: usize,
    j: usize,
    quantity: &'static str,
    value: f64,
}

/// Geometry factors per radial column, precomputed.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct ColumnGeometry {
    /// 1/Δr, 1/m.
    inv_dr: Vec<f64>,
    /// 1/(r_c Δθ) or 1/Δy, 1/m.
    inv_width_t: Vec<f64>,
    /// 1/V, 1/m².
    inv_volume: Vec<f64>,
    /// ∫dV/r, m (0 on planar grids).
    inv_r_integral: Vec<f64>,
    /// 1/r_c for the predictor's v²/r and uv/r terms (0 on planar grids), 1/m.
    inv_rc: Vec<f64>,
    /// Weights of the inner / outer radial-face θ-momentum fluxes in the
    /// uv/r source, `(r_g − r₋)/r_g` and `(r₊ − r_g)/r_g` with the centroid
    /// radius `r_g` (0 on planar grids; see the module docs).
    uv_weight_lo: Vec<f64>,
    uv_weight_hi: Vec<f64>,
    /// Scale of the left / right one-sided difference to the cell width
    /// (1 on uniform grids), per padded column (n_r + 2 entries; ghosts 1).
    diff_scale_l: Vec<f64>,
    diff_scale_r: Vec<f64>,
}

impl ColumnGeometry {
    fn new(grid: &Grid) -> Self {
        let nr = grid.n_r();
        let cyl = grid.geometry() == Geometry::Cylindrical;
        let mut g = ColumnGeometry {
            inv_dr: (0..nr).map(|i| 1.0 / grid.dr(i)).collect(),
            inv_width_t: (0..nr).map(|i| 1.0 / grid.transverse_width(i)).collect(),
            inv_volume: (0..nr).map(|i| 1.0 / grid.volume(i)).collect(),
            inv_r_integral: (0..nr).map(|i| grid.inverse_radius_integral(i)).collect(),
            inv_rc: (0..nr)
                .map(|i| if cyl { 1.0 / grid.r_centre(i) } else { 0.0 })
                .collect(),
            uv_weight_lo: vec![0.0; nr],
            uv_weight_hi: vec![0.0; nr],
            diff_scale_l: vec![1.0; nr],
            diff_scale_r: vec![1.0; nr],
        };
        if cyl {
            for i in 0..nr {
                let (a, b) = (grid.r_faces()[i], grid.r_faces()[i + 1]);
                let r_g = radial_moment(grid, i) / grid.volume(i);
                g.uv_weight_lo[i] = (r_g - a) / r_g;
                g.uv_weight_hi[i] = (b - r_g) / r_g;
            }
        }
        // Centre spacing with mirrored ghosts (ghost width = boundary cell width).
        for i in 0..nr {
            let dx = grid.dr(i);
            let left = if i == 0 {
                dx
            } else {
                0.5 * (dx + grid.dr(i - 1))
            };
            let right = if i + 1 == nr {
                dx
            } else {
                0.5 * (dx + grid.dr(i + 1))
            };
            // Exactly 1 on uniform grids, so uniform results are unaffected.
            g.diff_scale_l[i] = if left == dx { 1.0 } else { dx / left };
            g.diff_scale_r[i] = if right == dx { 1.0 } else { dx / right };
        }
        g
    }
}

/// α-dependent face and cell factors.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct PorosityGeometry {
    alpha: Vec<f64>,
    inv_alpha: Vec<f64>,
    /// α_f A_f of radial faces, `(n_r + 1)` per row, m.
    alpha_area_r: Vec<f64>,
    /// α_f A_f of the lower azimuthal face (j − ½) of each cell, m.
    alpha_area_t: Vec<f64>,
    /// (α_{i+½}A_{i+½} − α_{i−½}A_{i−½}) / (α V): d ln(αA)/dr, 1/m.
    log_grad_r: Vec<f64>,
    /// Same in θ (per metre of arc), 1/m.
    log_grad_t: Vec<f64>,
}

impl PorosityGeometry {
    fn new(grid: &Grid, alpha: Vec<f64>) -> Self {
        let nr = grid.n_r();
        let nt = grid.n_theta();
        let mut alpha_area_r = vec![0.0; (nr + 1) * nt];
        let mut alpha_area_t = vec![0.0; nr * nt];
        for j in 0..nt {
            for f in 0..=nr {
                let a = if f == 0 {
                    alpha[grid.index(0, j)]
                } else if f == nr {
                    alpha[grid.index(nr - 1, j)]
                } else {
                    0.5 * (alpha[grid.index(f - 1, j)] + alpha[grid.index(f, j)])
                };
                alpha_area_r[j * (nr + 1) + f] = a * grid.radial_face_area(f);
            }
            let jm = (j + nt - 1) % nt;
            for i in 0..nr {
                let a = 0.5 * (alpha[grid.index(i, jm)] + alpha[grid.index(i, j)]);
                alpha_area_t[j * nr + i] = a * grid.theta_face_area(i);
            }
        }
        let mut log_grad_r = vec![0.0; nr * nt];
        let mut log_grad_t = vec![0.0; nr * nt];
        for j in 0..nt {
            let jp = (j + 1) % nt;
            for i in 0..nr {
                let c = grid.index(i, j);
                let av = alpha[c] * grid.volume(i);
                let rr = j * (nr + 1);
                log_grad_r[c] = (alpha_area_r[rr + i + 1] - alpha_area_r[rr + i]) / av;
                log_grad_t[c] = if nt > 1 {
                    (alpha_area_t[jp * nr + i] - alpha_area_t[j * nr + i]) / av
                } else {
                    0.0
                };
            }
        }
        PorosityGeometry {
            inv_alpha: alpha.iter().map(|a| 1.0 / a).collect(),
            alpha,
            alpha_area_r,
            alpha_area_t,
            log_grad_r,
            log_grad_t,
        }
    }
}

/// Work buffers of one step.
/// Primitive-variable buffers `[ρ, u, v, p]` per cell (index `j * n_r + i`):
/// the current state and the one being built.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct Work {
    w: Vec<W4>,
    w_next: Vec<W4>,
    /// The pressure each stage's nozzling source `p ∇(αA)` used per cell
    /// (written only while [`GasSolver::record_nozzling`] is on), Pa.
    nozzling_pressure: [Vec<f64>; 2],
}

/// Everything the row kernels read.
struct Kernel<'a> {
    nr: usize,
    nt: usize,
    k: GasConstants,
    col: &'a ColumnGeometry,
    por: &'a PorosityGeometry,
    sources: Option<&'a CellSources>,
    inner: &'a Boundary,
    outer: &'a Boundary,
    gas: &'a IdealGas,
    /// Write the nozzling pressure of every cell (see [`Work`]).
    record_nozzling: bool,
    /// The CPU has AVX2 (run the AVX2-compiled copy of the fused pass).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    avx2: bool,
}

/// Serialisable for run checkpoints: the whole state (conserved and work
/// buffers, sources, α geometry, counters), so a solver read back steps on to
/// the same bits.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct GasSolver {
    grid: Grid,
    gas: IdealGas,
    scheme: SchemeConfig,
    /// Not in checkpoints: configuration from the case, whose overpressure
    /// history is an internally tagged serde enum that a binary encoding
    /// cannot read back; the reader sets them with [`Self::set_boundaries`].
    #[serde(skip)]
    boundaries: Boundaries,
    col: ColumnGeometry,
    por: PorosityGeometry,
    u: ConservedField,
    u_next: ConservedField,
    sources: Option<CellSources>,
    work: Work,
    /// Maximum of (|u_d| + c)/Δx_d over cells for the current state, 1/s.
    max_rate: f64,
    time: f64,
    steps: u64,
    cell_updates: u64,
    retries: u64,
    /// Run the AVX2-compiled kernel (when the CPU has it). Detected again
    /// when a checkpointed solver is read back (the machine may differ; both
    /// kernels give the same bits).
    #[serde(skip, default = "has_avx2")]
    use_avx2: bool,
    /// Record the nozzling pressure of each step ([`Self::record_nozzling`]).
    record_nozzling: bool,
    /// Step mean of the nozzling pressure of the last step, per cell (Pa),
    /// while recording.
    nozzling_pressure: Option<Vec<f64>>,
}

fn par_ok(nr: usize, nt: usize) -> bool {
    nt > 1 && nr * nt >= PARALLEL_MIN_CELLS
}

/// Run `f` over rows `(j, chunk)` of `data` in parallel or serially, collect
/// per-row results in row order.
fn rows_mut<T: Send, R: Send>(
    parallel: bool,
    data: &mut [T],
    row_len: usize,
    f: impl Fn(usize, &mut [T]) -> R + Sync + Send,
) -> Vec<R> {
    if parallel {
        data.par_chunks_mut(row_len)
            .with_min_len(MIN_ROWS_PER_TASK)
            .enumerate()
            .map(|(j, c)| f(j, c))
            .collect()
    } else {
        data.chunks_mut(row_len)
            .enumerate()
            .map(|(j, c)| f(j, c))
            .collect()
    }
}

impl GasSolver {
    /// Build a solver from an initial primitive field (`grid.cells()` values,
    /// index `j * n_r + i`, gas values not multiplied by α) and an optional
    /// gas volume fraction per cell (default 1 everywhere, each in (0, 1]).
    pub fn new(
        grid: Grid,
        gas: IdealGas,
        scheme: SchemeConfig,
        boundaries: Boundaries,
        initial: &[Primitive],
        alpha: Option<&[f64]>,
    ) -> Result<Self, GasError> {
        gas.validate()?;
        scheme.validate()?;
        boundaries.validate(&gas)?;
        let n = grid.cells();
        if initial.len() != n {
            return Err(GasError::invalid(
                "initial field length",
                initial.len(),
                format!("exactly {n} (the number of cells)"),
            ));
        }
        if matches!(boundaries.inner, Boundary::Periodic) && grid.geometry() != Geometry::Planar {
            return Err(GasError::invalid(
                "boundaries",
                "periodic in r",
                "periodic radial ends only on planar grids",
            ));
        }
        for (c, w) in initial.iter().enumerate() {
            w.validate(&format!("initial cell {c}"))?;
        }
        let alpha = match alpha {
            Some(a) => {
                check_alpha(a, n)?;
                a.to_vec()
            }
            None => vec![1.0; n],
        };
        let nr = grid.n_r();
        let nt = grid.n_theta();
        let mut u = ConservedField::zeros(n);
        for (c, w) in initial.iter().enumerate() {
            let q = gas.conserved(w);
            u.mass[c] = alpha[c] * q.mass;
            u.mom_r[c] = alpha[c] * q.mom_r;
            u.mom_t[c] = alpha[c] * q.mom_t;
            u.energy[c] = alpha[c] * q.energy;
        }
        let mut s = GasSolver {
            col: ColumnGeometry::new(&grid),
            por: PorosityGeometry::new(&grid, alpha),
            u_next: u.clone(),
            u,
            sources: None,
            work: Work {
                w: vec![[0.0; 4]; nr * nt],
                w_next: vec![[0.0; 4]; nr * nt],
                nozzling_pressure: [vec![0.0; nr * nt], vec![0.0; nr * nt]],
            },
            record_nozzling: false,
            nozzling_pressure: None,
            grid,
            gas,
            scheme,
            boundaries,
            max_rate: 0.0,
            time: 0.0,
            steps: 0,
            cell_updates: 0,
            retries: 0,
            use_avx2: has_avx2(),
        };
        s.refresh_primitives()?;
        Ok(s)
    }

    /// Build from a function of the cell centre `(r or x, θ or y) -> Primitive`
    /// (point values at cell centres).
    pub fn from_fn(
        grid: Grid,
        gas: IdealGas,
        scheme: SchemeConfig,
        boundaries: Boundaries,
        init: impl Fn(f64, f64) -> Primitive,
        alpha: Option<&[f64]>,
    ) -> Result<Self, GasError> {
        let mut field = Vec::with_capacity(grid.cells());
        for j in 0..grid.n_theta() {
            for i in 0..grid.n_r() {
                field.push(init(grid.r_centre(i), grid.theta_centre(j)));
            }
        }
        Self::new(grid, gas, scheme, boundaries, &field, alpha)
    }

    // ----- accessors -------------------------------------------------------

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }
    /// The gas.
    pub fn gas(&self) -> &IdealGas {
        &self.gas
    }
    /// The scheme.
    pub fn scheme(&self) -> &SchemeConfig {
        &self.scheme
    }
    /// The boundary conditions.
    pub fn boundaries(&self) -> &Boundaries {
        &self.boundaries
    }

    /// Set the boundary conditions, e.g. those of a solver built from the
    /// case on a solver read back from a checkpoint (which stores none).
    pub fn set_boundaries(&mut self, boundaries: Boundaries) -> Result<(), GasError> {
        boundaries.validate(&self.gas)?;
        if matches!(boundaries.inner, Boundary::Periodic)
            && self.grid.geometry() != Geometry::Planar
        {
            return Err(GasError::invalid(
                "boundaries",
                "periodic",
                "transmissive, reflecting, ambient outflow or inflow on a cylindrical grid",
            ));
        }
        self.boundaries = boundaries;
        Ok(())
    }
    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Accepted steps so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Cell updates so far (cells × accepted steps; RK stages not counted
    /// separately, the Athena++ "zone-cycle" convention).
    pub fn cell_updates(&self) -> u64 {
        self.cell_updates
    }
    /// Steps that had to be redone at first order to stay positive.
    pub fn first_order_retries(&self) -> u64 {
        self.retries
    }
    /// Gas volume fraction per cell (dimensionless).
    pub fn alpha(&self) -> &[f64] {
        &self.por.alpha
    }
    /// α-weighted conserved variables per unit cell volume.
    pub fn conserved(&self) -> &ConservedField {
        &self.u
    }
    /// Primitive gas state of cell (i, j) (gas values, not multiplied by α).
    pub fn primitive(&self, i: usize, j: usize) -> Primitive {
        let w = self.work.w[j * self.grid.n_r() + i];
        Primitive {
            rho: w[0],
            u: w[1],
            v: w[2],
            p: w[3],
        }
    }
    /// All primitive states, index `j * n_r + i`.
    pub fn primitives(&self) -> Vec<Primitive> {
        let (nr, nt) = (self.grid.n_r(), self.grid.n_theta());
        let mut out = Vec::with_capacity(nr * nt);
        for j in 0..nt {
            for i in 0..nr {
                out.push(self.primitive(i, j));
            }
        }
        out
    }
    /// Cell centre `(r or x, θ or y)` of cell (i, j).
    pub fn cell_centre(&self, i: usize, j: usize) -> (f64, f64) {
        (self.grid.r_centre(i), self.grid.theta_centre(j))
    }
    /// Use the portable (SSE2) kernel even where AVX2 exists; results are
    /// bitwise identical either way (this switch exists to test that).
    #[doc(hidden)]
    pub fn set_portable_kernel(&mut self, portable: bool) {
        self.use_avx2 = !portable && has_avx2();
    }

    /// Largest stable time step of the current state, s.
    pub fn stable_dt(&self) -> f64 {
        self.scheme.cfl / self.max_rate
    }

    /// Volume integrals of mass, Cartesian momentum and energy (fixed-order sum).
    pub fn totals(&self) -> Totals {
        let (nr, nt) = (self.grid.n_r(), self.grid.n_theta());
        let cyl = self.grid.geometry() == Geometry::Cylindrical;
        let mut t = Totals::default();
        for j in 0..nt {
            let th = self.grid.theta_centre(j);
            let (s, c) = if cyl { th.sin_cos() } else { (0.0, 1.0) };
            for i in 0..nr {
                let v = self.grid.volume(i);
                let k = j * nr + i;
                t.mass += v * self.u.mass[k];
                t.energy += v * self.u.energy[k];
                t.momentum_x += v * (c * self.u.mom_r[k] - s * self.u.mom_t[k]);
                t.momentum_y += v * (s * self.u.mom_r[k] + c * self.u.mom_t[k]);
            }
        }
        t
    }

    /// Angular momentum of the gas about the axis, `Σ (αρu_θ) ∫ r dV` over
    /// the cells (kg·m²/s per m of height; the cell values times the exact
    /// `∫ r dV = Δθ (r₊³ − r₋³)/3`, summed in a fixed order), the quantity a
    /// closed annulus conserves to round-off; `None` on planar grids.
    pub fn angular_momentum(&self) -> Option<f64> {
        if self.grid.geometry() != Geometry::Cylindrical {
            return None;
        }
        let (nr, nt) = (self.grid.n_r(), self.grid.n_theta());
        let moment: Vec<f64> = (0..nr).map(|i| radial_moment(&self.grid, i)).collect();
        let mut l = 0.0;
        for j in 0..nt {
            for (i, m) in moment.iter().enumerate() {
                l += m * self.u.mom_t[j * nr + i];
            }
        }
        Some(l)
    }

    // ----- coupling interface ----------------------------------------------

    /// Replace the gas volume fraction (each value in (0, 1]). The α-weighted
    /// conserved variables are kept (gas mass, momentum and energy in each
    /// cell are unchanged, so ρ = αρ/α changes); the compression work
    /// `−p ∂α/∂t` belongs to the caller's energy source.
    pub fn set_alpha(&mut self, alpha: &[f64]) -> Result<(), GasError> {
        check_alpha(alpha, self.grid.cells())?;
        self.por = PorosityGeometry::new(&self.grid, alpha.to_vec());
        self.refresh_primitives()
    }

    /// Record, from the next step on, the pressure each step's nozzling
    /// source used (off by default; a coupled driver turns it on to give the
    /// grains the exact opposite of that source, [`Self::solid_pressure_force`]).
    pub fn record_nozzling(&mut self, on: bool) {
        self.record_nozzling = on;
        if !on {
            self.nozzling_pressure = None;
        }
    }

    /// The pressure force the gas exerted on the solid in each cell over the
    /// last step, while [`Self::record_nozzling`] is on (None before the
    /// first recorded step): `(F_r, F_θ)` per cell in the cell's components
    /// (x, y on planar grids), N per metre of the grid's depth (multiply by
    /// the gap height for newtons).
    ///
    /// The gas update holds the nozzling source `p̄ (α_f A_f)|±` (p̄ the
    /// step's mean of the stage pressures that multiply it, see the module
    /// docs), the part of `−α∇p` that the solid surfaces exert on the gas.
    /// With the solid face measures `φA_f = A_f − α_f A_f` and the face
    /// pressures `p̄_f` (the mean of the two cells; the end cell's own at a
    /// domain end), the solid's force is the discrete `−φ∇p`:
    ///
    /// ```text
    /// F_c = −[(φA p̄)_{f+} − (φA p̄)_{f−}] + p̄_c [(φA)_{f+} − (φA)_{f−}]
    /// ```
    ///
    /// per direction. Its second part is minus the gas's nozzling source
    /// (the geometric part `p̄ (A₊ − A₋)` cancels), and its first part is a
    /// face difference that telescopes: summed over a periodic direction,
    /// gas + solid receive no net pressure force from each other, to
    /// round-off. A uniform pressure gives no force.
    pub fn solid_pressure_force(&self) -> Option<[Vec<f64>; 2]> {
        let p = self.nozzling_pressure.as_ref()?;
        let (nr, nt) = (self.grid.n_r(), self.grid.n_theta());
        let mut force_r = vec![0.0; nr * nt];
        let mut force_t = vec![0.0; nr * nt];
        let por = &self.por;
        for j in 0..nt {
            let row = &p[j * nr..(j + 1) * nr];
            let aar = &por.alpha_area_r[j * (nr + 1)..][..nr + 1];
            let solid_r = |f: usize| self.grid.radial_face_area(f) - aar[f];
            let face_p = |f: usize| {
                if f == 0 {
                    row[0]
                } else if f == nr {
                    row[nr - 1]
                } else {
                    0.5 * (row[f - 1] + row[f])
                }
            };
            for i in 0..nr {
                let (lo, hi) = (solid_r(i), solid_r(i + 1));
                force_r[j * nr + i] = -(hi * face_p(i + 1) - lo * face_p(i)) + row[i] * (hi - lo);
            }
            if nt > 1 {
                let (jm, jp) = ((j + nt - 1) % nt, (j + 1) % nt);
                for i in 0..nr {
                    let a = self.grid.theta_face_area(i);
                    let c = j * nr + i;
                    let lo = a - por.alpha_area_t[c];
                    let hi = a - por.alpha_area_t[jp * nr + i];
                    let p_lo = 0.5 * (p[jm * nr + i] + p[c]);
                    let p_hi = 0.5 * (p[c] + p[jp * nr + i]);
                    force_t[c] = -(hi * p_hi - lo * p_lo) + p[c] * (hi - lo);
                }
            }
        }
        Some([force_r, force_t])
    }

    /// Per-cell sources (per unit cell volume and time), created as zeros on
    /// first use; they are applied every step until [`Self::clear_sources`].
    /// For sources of one step only (a coupled exchange) use
    /// [`Self::step_exact_with_sources`].
    pub fn sources_mut(&mut self) -> &mut CellSources {
        let n = self.grid.cells();
        self.sources.get_or_insert_with(|| ConservedField::zeros(n))
    }

    /// Remove the sources.
    pub fn clear_sources(&mut self) {
        self.sources = None;
    }

    /// Overwrite the α-weighted conserved state (e.g. after a coupling
    /// exchange). Refused if a cell is unphysical.
    pub fn set_conserved(&mut self, u: ConservedField) -> Result<(), GasError> {
        let n = self.grid.cells();
        if u.mass.len() != n || u.mom_r.len() != n || u.mom_t.len() != n || u.energy.len() != n {
            return Err(GasError::invalid(
                "conserved field length",
                u.len(),
                format!("exactly {n}"),
            ));
        }
        let old = std::mem::replace(&mut self.u, u);
        if let Err(e) = self.refresh_primitives() {
            self.u = old;
            self.refresh_primitives()?;
            return Err(e);
        }
        Ok(())
    }

    /// The same gas on the polar grid of `n_theta` azimuthal cells with this
    /// (radial, one-cell) grid's radial faces ([`Grid::with_n_theta`]): every
    /// azimuthal cell of column i takes column i's α and α-weighted conserved
    /// variables (mass, radial and azimuthal momentum, energy per unit
    /// volume), so the totals of mass, energy and radial momentum are kept to
    /// round-off (the cells' volumes are 1/n_theta of the ring cell's). Time,
    /// step and retry counters, the scheme, the boundaries and the nozzling
    /// recording carry over; the sources do not (a coupled driver sets them
    /// per step). Refused unless this grid is cylindrical with one azimuthal
    /// cell.
    pub fn replicated_in_theta(&self, n_theta: usize) -> Result<GasSolver, GasError> {
        if self.grid.geometry() != Geometry::Cylindrical || self.grid.n_theta() != 1 {
            return Err(GasError::invalid(
                "grid",
                format!("{} azimuthal cells", self.grid.n_theta()),
                "a radial grid (cylindrical, one azimuthal cell) to replicate in θ",
            ));
        }
        let grid = self.grid.with_n_theta(n_theta)?;
        let nr = grid.n_r();
        let rep =
            |v: &[f64]| -> Vec<f64> { (0..n_theta).flat_map(|_| v.iter().copied()).collect() };
        let alpha = rep(self.alpha());
        let initial: Vec<Primitive> = (0..n_theta).flat_map(|_| self.primitives()).collect();
        let mut s = GasSolver::new(
            grid,
            self.gas,
            self.scheme,
            self.boundaries.clone(),
            &initial,
            Some(&alpha),
        )?;
        let mut u = ConservedField::zeros(nr * n_theta);
        u.mass = rep(&self.u.mass);
        u.mom_r = rep(&self.u.mom_r);
        u.mom_t = rep(&self.u.mom_t);
        u.energy = rep(&self.u.energy);
        s.set_conserved(u)?;
        s.time = self.time;
        s.steps = self.steps;
        s.cell_updates = self.cell_updates;
        s.retries = self.retries;
        s.use_avx2 = self.use_avx2;
        s.record_nozzling(self.record_nozzling);
        Ok(s)
    }
}

/// `∫ r dV` over a cell of column i of a cylindrical grid, m³ per m of
/// height: `Δθ (r₊³ − r₋³)/3`.
fn radial_moment(grid: &Grid, i: usize) -> f64 {
    let (a, b) = (grid.r_faces()[i], grid.r_faces()[i + 1]);
    grid.d_theta() * (b - a) * (a * a + a * b + b * b) / 3.0
}

fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

fn check_alpha(a: &[f64], n: usize) -> Result<(), GasError> {
    if a.len() != n {
        return Err(GasError::invalid(
            "alpha field length",
            a.len(),
            format!("exactly {n} (the number of cells)"),
        ));
    }
    for (c, &x) in a.iter().enumerate() {
        if !(x > 0.0 && x <= 1.0) {
            return Err(GasError::invalid(format!("alpha of cell {c}"), x, "(0, 1]"));
        }
    }
    Ok(())
}

/// Rows per block of the fused pass: a block reconstructs two halo rows and
/// one row of azimuthal faces redundantly, so larger blocks waste less and
/// smaller ones balance better: about four blocks per thread, 4 to 32 rows.
/// Every cell's arithmetic is the same for any partition, so results never
/// depend on it (nor on the thread count).
fn rows_per_block(n_theta: usize) -> usize {
    (n_theta / (4 * rayon::current_num_threads()))
        .clamp(4, 32)
        .min(n_theta)
}
