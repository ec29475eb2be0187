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
#[derive(Debug, Clone)]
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
#[derive(Debug, Clone)]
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
#[derive(Debug, Clone)]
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

#[derive(Debug, Clone)]
pub struct GasSolver {
    grid: Grid,
    gas: IdealGas,
    scheme: SchemeConfig,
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
    /// Run the AVX2-compiled kernel (when the CPU has it).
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

    // ----- time stepping ---------------------------------------------------

    /// One step with the CFL time step; returns dt (s).
    pub fn step(&mut self) -> Result<f64, GasError> {
        self.step_max(f64::INFINITY)
    }

    /// One step with `dt = min(CFL dt, dt_max)`; returns dt (s).
    pub fn step_max(&mut self, dt_max: f64) -> Result<f64, GasError> {
        if dt_max.is_nan() || dt_max <= 0.0 {
            return Err(GasError::invalid("dt_max", dt_max, "> 0 s"));
        }
        self.step_dt(self.stable_dt().min(dt_max))
    }

    /// One step of exactly `dt` (s), for a driver that chooses the step (a
    /// coupled driver takes gas steps of its own dt and subcycles the grains
    /// inside). `dt` must be finite, > 0 and at most [`Self::stable_dt`] (to
    /// round-off, a relative 1e-12, the same slack [`Self::advance_to`] gives
    /// its landing step); otherwise [`GasError::Invalid`] names `dt`, its
    /// value and the CFL-stable step, and the state is unchanged. The sources
    /// of [`Self::sources_mut`], if any, apply as in [`Self::step`]. On a
    /// [`GasError::NonPhysical`] failure the state is unchanged too.
    pub fn step_exact(&mut self, dt: f64) -> Result<(), GasError> {
        self.check_exact_dt(dt)?;
        self.step_dt(dt).map(|_| ())
    }

    /// [`Self::step_exact`] with per-cell sources that act during this step
    /// only (the exchange a coupled driver accumulated over the subcycles):
    /// `sources` (per unit cell volume and time: mass kg/(m³·s), momentum
    /// N/m³, energy W/m³, index `j * n_r + i`, `grid().cells()` finite values
    /// in each field) is added to every stage's update like the persistent
    /// sources, so over the step each cell receives exactly `dt · S` per unit
    /// volume (the volume integrals change by `dt Σ S V` plus the fluxes,
    /// which cancel in a closed box). Nothing is kept for the next step. The
    /// persistent sources of [`Self::sources_mut`], if any, apply on top
    /// (summed into a scratch field first). Bad lengths or non-finite values
    /// are refused with [`GasError::Invalid`] naming the field and cell.
    pub fn step_exact_with_sources(
        &mut self,
        dt: f64,
        sources: &CellSources,
    ) -> Result<(), GasError> {
        self.check_exact_dt(dt)?;
        let n = self.grid.cells();
        for (name, f) in [
            ("sources.mass", &sources.mass),
            ("sources.mom_r", &sources.mom_r),
            ("sources.mom_t", &sources.mom_t),
            ("sources.energy", &sources.energy),
        ] {
            if f.len() != n {
                return Err(GasError::invalid(
                    format!("{name} length"),
                    f.len(),
                    format!("exactly {n} (the number of cells)"),
                ));
            }
            if let Some(c) = f.iter().position(|x| !x.is_finite()) {
                return Err(GasError::invalid(
                    format!("{name} of cell {c}"),
                    f[c],
                    "a finite source per unit volume and time",
                ));
            }
        }
        match &self.sources {
            None => self.step_dt_with(dt, SourceChoice::Given(sources)),
            Some(kept) => {
                let mut sum = kept.clone();
                for (a, b) in [
                    (&mut sum.mass, &sources.mass),
                    (&mut sum.mom_r, &sources.mom_r),
                    (&mut sum.mom_t, &sources.mom_t),
                    (&mut sum.energy, &sources.energy),
                ] {
                    a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
                }
                self.step_dt_with(dt, SourceChoice::Given(&sum))
            }
        }
        .map(|_| ())
    }

    /// Refuse a requested step that is not finite and positive or above the
    /// CFL-stable step (to the round-off slack of [`Self::advance_to`]).
    fn check_exact_dt(&self, dt: f64) -> Result<(), GasError> {
        let stable = self.stable_dt();
        if dt.is_finite() && dt > 0.0 && dt <= stable * (1.0 + CFL_ROUND_OFF) {
            return Ok(());
        }
        Err(GasError::invalid(
            "dt",
            format!("{dt:e} s"),
            format!(
                "(0, {stable:e}] s, the CFL-stable step of the current state (CFL number {}); \
                 take shorter steps",
                self.scheme.cfl
            ),
        ))
    }

    /// One step of exactly `dt` with the persistent sources (callers keep
    /// dt within the CFL limit).
    fn step_dt(&mut self, dt: f64) -> Result<f64, GasError> {
        self.step_dt_with(dt, SourceChoice::Kept)
    }

    /// One step of exactly `dt` with the chosen sources.
    fn step_dt_with(&mut self, dt: f64, sources: SourceChoice<'_>) -> Result<f64, GasError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(GasError::NonPhysical {
                quantity: "time step",
                value: dt,
                i: 0,
                j: 0,
                r: self.grid.r_min(),
                theta: 0.0,
                step: self.steps + 1,
                time: self.time,
            });
        }
        match self.try_step(dt, false, sources) {
            Ok(()) => {}
            Err(_) => {
                // Restore the primitives of the old state, redo at first order.
                self.refresh_primitives()?;
                self.retries += 1;
                if let Err(bad) = self.try_step(dt, true, sources) {
                    self.refresh_primitives()?;
                    return Err(self.nonphysical(bad));
                }
            }
        }
        std::mem::swap(&mut self.u, &mut self.u_next);
        self.time += dt;
        self.steps += 1;
        self.cell_updates += self.grid.cells() as u64;
        Ok(dt)
    }

    /// Step until `time() == t_end` (the last step is shortened to land on it).
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), GasError> {
        if !(t_end.is_finite() && t_end >= self.time) {
            return Err(GasError::invalid(
                "t_end",
                t_end,
                format!("a finite time >= the current time {} s", self.time),
            ));
        }
        while self.time < t_end {
            let remaining = t_end - self.time;
            let dt = self.stable_dt();
            // Land exactly on t_end: the last step takes the remainder when it
            // is within round-off of (or below) the CFL step.
            if remaining <= dt * (1.0 + CFL_ROUND_OFF) {
                self.step_dt(remaining)?;
                self.time = t_end;
            } else {
                self.step_dt(dt)?;
            }
        }
        Ok(())
    }

    fn nonphysical(&self, b: BadCell) -> GasError {
        GasError::NonPhysical {
            quantity: b.quantity,
            value: b.value,
            i: b.i,
            j: b.j,
            r: self.grid.r_centre(b.i),
            theta: self.grid.theta_centre(b.j),
            step: self.steps + 1,
            time: self.time,
        }
    }

    /// Recompute `work.w` and `max_rate` from `u`.
    fn refresh_primitives(&mut self) -> Result<(), GasError> {
        match primitives_pass(
            &self.grid,
            &self.gas,
            &self.col,
            &self.por,
            &self.u,
            &mut self.work.w,
        ) {
            Ok(rate) => {
                self.max_rate = rate;
                Ok(())
            }
            Err(b) => Err(self.nonphysical(b)),
        }
    }

    /// Advance `u` by dt into `u_next`, leaving the new primitives in
    /// `work.w`; on failure `work.w` is garbage and `u` untouched.
    fn try_step(
        &mut self,
        dt: f64,
        first_order: bool,
        sources: SourceChoice<'_>,
    ) -> Result<(), BadCell> {
        match (self.scheme.limiter, self.scheme.riemann) {
            (Limiter::Minmod, RiemannSolverKind::Hllc) => {
                self.step_generic::<MinmodLimiter, Hllc>(dt, first_order, sources)
            }
            (Limiter::Minmod, RiemannSolverKind::Hll) => {
                self.step_generic::<MinmodLimiter, Hll>(dt, first_order, sources)
            }
            (Limiter::Minmod, RiemannSolverKind::Rusanov) => {
                self.step_generic::<MinmodLimiter, Rusanov>(dt, first_order, sources)
            }
            (Limiter::VanLeer, RiemannSolverKind::Hllc) => {
                self.step_generic::<VanLeerLimiter, Hllc>(dt, first_order, sources)
            }
            (Limiter::VanLeer, RiemannSolverKind::Hll) => {
                self.step_generic::<VanLeerLimiter, Hll>(dt, first_order, sources)
            }
            (Limiter::VanLeer, RiemannSolverKind::Rusanov) => {
                self.step_generic::<VanLeerLimiter, Rusanov>(dt, first_order, sources)
            }
            (Limiter::Mc, RiemannSolverKind::Hllc) => {
                self.step_generic::<McLimiter, Hllc>(dt, first_order, sources)
            }
            (Limiter::Mc, RiemannSolverKind::Hll) => {
                self.step_generic::<McLimiter, Hll>(dt, first_order, sources)
            }
            (Limiter::Mc, RiemannSolverKind::Rusanov) => {
                self.step_generic::<McLimiter, Rusanov>(dt, first_order, sources)
            }
        }
    }

    fn step_generic<L: SlopeLimiter, R: RiemannFlux>(
        &mut self,
        dt: f64,
        first_order: bool,
        sources: SourceChoice<'_>,
    ) -> Result<(), BadCell> {
        let kern = Kernel {
            nr: self.grid.n_r(),
            nt: self.grid.n_theta(),
            k: GasConstants::new(self.gas.gamma),
            col: &self.col,
            por: &self.por,
            sources: match sources {
                SourceChoice::Kept => self.sources.as_ref(),
                SourceChoice::Given(s) => Some(s),
            },
            inner: &self.boundaries.inner,
            outer: &self.boundaries.outer,
            gas: &self.gas,
            record_nozzling: self.record_nozzling,
            avx2: self.use_avx2,
        };
        let work = &mut self.work;
        let hancock = self.scheme.integrator == TimeIntegrator::MusclHancock;
        let mode = match (first_order, hancock) {
            (true, _) => Recon::FirstOrder,
            (false, true) => Recon::Hancock,
            (false, false) => Recon::Muscl,
        };
        let [ph_first, ph_second] = &mut work.nozzling_pressure;
        if hancock {
            let t_half = self.time + 0.5 * dt;
            self.max_rate = kern.pass::<L, R>(
                mode,
                &work.w,
                &mut work.w_next,
                t_half,
                dt,
                Stage::Euler { from: &self.u },
                &mut self.u_next,
                ph_first,
            )?;
            std::mem::swap(&mut work.w, &mut work.w_next);
        } else {
            kern.pass::<L, R>(
                mode,
                &work.w,
                &mut work.w_next,
                self.time,
                dt,
                Stage::Euler { from: &self.u },
                &mut self.u_next,
                ph_first,
            )?;
            self.max_rate = kern.pass::<L, R>(
                mode,
                &work.w_next,
                &mut work.w,
                self.time + dt,
                dt,
                Stage::Average { base: &self.u },
                &mut self.u_next,
                ph_second,
            )?;
        }
        if self.record_nozzling {
            // The step's update weighs the stages' sources by 1 (Hancock) or
            // ½, ½ (SSP-RK2), so its nozzling impulse is dt p̄ ∇(αA) with
            // this p̄ (to round-off).
            let mean = if hancock {
                ph_first.clone()
            } else {
                ph_first
                    .iter()
                    .zip(ph_second.iter())
                    .map(|(a, b)| 0.5 * a + 0.5 * b)
                    .collect()
            };
            self.nozzling_pressure = Some(mean);
        }
        Ok(())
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

/// Primitive state of conserved values `(αρ, αρu, αρv, αE)` with 1/α given;
/// the signal rate `max((|u|+c)/Δr, (|v|+c)/(rΔθ))` or the failing quantity.
#[inline(always)]
fn primitive_of(
    q: [f64; 4],
    alpha: f64,
    inv_alpha: f64,
    gamma: f64,
    inv_dr: f64,
    inv_wt: f64,
    two_d: bool,
) -> Result<(W4, f64), (&'static str, f64)> {
    let m = q[0];
    let inv_m = 1.0 / m;
    let vel_u = q[1] * inv_m;
    let vel_v = q[2] * inv_m;
    let rho = m * inv_alpha;
    let p = (gamma - 1.0) * (q[3] - 0.5 * (q[1] * vel_u + q[2] * vel_v)) * inv_alpha;
    // Comparisons are false for NaN, so NaN states fail here too.
    if !(m > 0.0 && m < f64::INFINITY) {
        return Err((
            if m.is_nan() {
                "non-finite state"
            } else {
                "density"
            },
            rho,
        ));
    }
    if !(p > 0.0 && p < f64::INFINITY && vel_u.is_finite() && vel_v.is_finite()) {
        let what = if p.is_nan() || !vel_u.is_finite() || !vel_v.is_finite() {
            "non-finite state"
        } else {
            "pressure"
        };
        return Err((what, p));
    }
    // c² = γ p / ρ = γ p α / (αρ).
    let c_s = (gamma * p * alpha * inv_m).sqrt();
    let mut rate = (vel_u.abs() + c_s) * inv_dr;
    if two_d {
        rate = rate.max((vel_v.abs() + c_s) * inv_wt);
    }
    Ok(([rho, vel_u, vel_v, p], rate))
}

/// Primitives of `u` into `w` and the maximum signal rate; the first
/// unphysical cell (lowest j, then i) on failure.
fn primitives_pass(
    grid: &Grid,
    gas: &IdealGas,
    col: &ColumnGeometry,
    por: &PorosityGeometry,
    u: &ConservedField,
    w: &mut [W4],
) -> Result<f64, BadCell> {
    let nr = grid.n_r();
    let nt = grid.n_theta();
    let res = rows_mut(par_ok(nr, nt), w, nr, |j, row| {
        let mut rate: f64 = 0.0;
        for (i, out) in row.iter_mut().enumerate() {
            let c = j * nr + i;
            let q = [u.mass[c], u.mom_r[c], u.mom_t[c], u.energy[c]];
            match primitive_of(
                q,
                por.alpha[c],
                por.inv_alpha[c],
                gas.gamma,
                col.inv_dr[i],
                col.inv_width_t[i],
                nt > 1,
            ) {
                Ok((wp, r)) => {
                    *out = wp;
                    rate = rate.max(r);
                }
                Err((quantity, value)) => {
                    return Err(BadCell {
                        i,
                        j,
                        quantity,
                        value,
                    })
                }
            }
        }
        Ok(rate)
    });
    let mut rate: f64 = 0.0;
    for r in res {
        rate = rate.max(r?);
    }
    Ok(rate)
}

enum Stage<'a> {
    /// target = from + dt L.
    Euler { from: &'a ConservedField },
    /// target = ½ base + ½ (target + dt L)   (second SSP-RK2 stage, in place).
    Average { base: &'a ConservedField },
}

/// Reconstruction mode.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Recon {
    /// Piecewise constant (the positivity retry).
    FirstOrder,
    /// MUSCL slopes at the current time (SSP-RK2 stages).
    Muscl,
    /// MUSCL slopes plus the half-step predictor.
    Hancock,
}

/// Reconstruction of one row: cell-centre (predicted) state and half slopes,
/// with one ghost entry at each radial end (`n_r + 2`).
struct RowRecon {
    centre: Vec<W4>,
    half_r: Vec<W4>,
    half_t: Vec<W4>,
}

impl RowRecon {
    fn new(nr: usize) -> Self {
        RowRecon {
            centre: vec![[0.0; 4]; nr + 2],
            half_r: vec![[0.0; 4]; nr + 2],
            half_t: vec![[0.0; 4]; nr],
        }
    }
}

/// Structure-of-arrays face states and fluxes of one row of faces (the
/// batched Riemann solve vectorises on these).
struct FaceScratch {
    l: [Vec<f64>; 4],
    r: [Vec<f64>; 4],
    f: [Vec<f64>; 4],
}

impl FaceScratch {
    fn new(n: usize) -> Self {
        let z = || [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        FaceScratch {
            l: z(),
            r: z(),
            f: z(),
        }
    }

    /// Solve the `n` faces stored in `l`, `r` into `f`.
    #[inline(always)]
    fn solve<R: RiemannFlux>(&mut self, n: usize, k: &GasConstants) {
        let [f0, f1, f2, f3] = &mut self.f;
        R::flux_batch(
            [
                &self.l[0][..n],
                &self.l[1][..n],
                &self.l[2][..n],
                &self.l[3][..n],
            ],
            [
                &self.r[0][..n],
                &self.r[1][..n],
                &self.r[2][..n],
                &self.r[3][..n],
            ],
            [&mut f0[..n], &mut f1[..n], &mut f2[..n], &mut f3[..n]],
            k,
        );
    }
}

#[inline(always)]
fn mirror(w: W4) -> W4 {
    [w[0], -w[1], w[2], w[3]]
}

/// Mirror image of a half slope: space reversal flips every slope, the
/// normal velocity flips once more.
#[inline(always)]
fn mirror_slope(s: W4) -> W4 {
    [-s[0], s[1], -s[2], -s[3]]
}

#[inline(always)]
fn to_prim(x: W4) -> Primitive {
    Primitive {
        rho: x[0],
        u: x[1],
        v: x[2],
        p: x[3],
    }
}

impl Kernel<'_> {
    /// Ghost primitives at the inner and outer end of a row, for time t.
    #[inline(always)]
    fn ghosts(&self, row: &[W4], t: f64) -> (W4, W4) {
        let nr = self.nr;
        let (first, last) = (row[0], row[nr - 1]);
        let from_prim = |p: Primitive| [p.rho, p.u, p.v, p.p];
        let lo = match self.inner {
            Boundary::Reflecting => mirror(first),
            Boundary::Periodic => last,
            Boundary::Transmissive => first,
            b => from_prim(ghost_state(b, Side::Inner, to_prim(first), t, self.gas)),
        };
        let hi = match self.outer {
            Boundary::Reflecting => mirror(last),
            Boundary::Periodic => first,
            Boundary::Transmissive => last,
            b => from_prim(ghost_state(b, Side::Outer, to_prim(last), t, self.gas)),
        };
        (lo, hi)
    }

    /// Limited slopes and (Hancock) the half-step predictor of row j.
    #[inline(always)]
    fn reconstruct_row<L: SlopeLimiter>(
        &self,
        mode: Recon,
        w: &[W4],
        j: usize,
        t: f64,
        dt: f64,
        out: &mut RowRecon,
    ) {
        let (nr, nt) = (self.nr, self.nt);
        let row = &w[j * nr..(j + 1) * nr];
        let (g_lo, g_hi) = self.ghosts(row, t);
        let cen = &mut out.centre[..nr + 2];
        let hr = &mut out.half_r[..nr + 2];
        let ht = &mut out.half_t[..nr];
        if mode == Recon::FirstOrder {
            cen[1..=nr].copy_from_slice(row);
            hr.fill([0.0; 4]);
            ht.fill([0.0; 4]);
        } else {
            let two_d = nt > 1;
            let down = &w[((j + nt - 1) % nt) * nr..][..nr];
            let up = &w[((j + 1) % nt) * nr..][..nr];
            let col = self.col;
            let por = self.por;
            let gamma = self.k.gamma;
            let half_dt = 0.5 * dt;
            let lg_r = &por.log_grad_r[j * nr..][..nr];
            let lg_t = &por.log_grad_t[j * nr..][..nr];
            for i in 0..nr {
                let wc = row[i];
                let wl = if i == 0 { g_lo } else { row[i - 1] };
                let wr = if i + 1 == nr { g_hi } else { row[i + 1] };
                let sl = col.diff_scale_l[i];
                let sr = col.diff_scale_r[i];
                let mut dr = [0.0; 4];
                let mut dtn = [0.0; 4];
                for n in 0..4 {
                    dr[n] = L::slope((wc[n] - wl[n]) * sl, (wr[n] - wc[n]) * sr);
                }
                if two_d {
                    let wd = down[i];
                    let wu = up[i];
                    for n in 0..4 {
                        dtn[n] = L::slope(wc[n] - wd[n], wu[n] - wc[n]);
                    }
                }
                let mut c = wc;
                if mode == Recon::Hancock {
                    // Primitive-form predictor with the quasi-1D / cylindrical
                    // sources: d ln(αA)/dr and the v²/r, uv/r terms.
                    let [rho, u, v, p] = wc;
                    let inv_rho = 1.0 / rho;
                    let ir = col.inv_dr[i];
                    let it = col.inv_width_t[i];
                    let div = u * lg_r[i] + v * lg_t[i];
                    let irc = col.inv_rc[i];
                    let gp = gamma * p;
                    let d_rho = -(u * dr[0] + rho * dr[1]) * ir
                        - (v * dtn[0] + rho * dtn[2]) * it
                        - rho * div;
                    let d_u = -(u * dr[1] + dr[3] * inv_rho) * ir - v * dtn[1] * it + v * v * irc;
                    let d_v =
                        -(u * dr[2]) * ir - (v * dtn[2] + dtn[3] * inv_rho) * it - u * v * irc;
                    let d_p =
                        -(u * dr[3] + gp * dr[1]) * ir - (v * dtn[3] + gp * dtn[2]) * it - gp * div;
                    c = [
                        rho + half_dt * d_rho,
                        u + half_dt * d_u,
                        v + half_dt * d_v,
                        p + half_dt * d_p,
                    ];
                }
                let h_r = [0.5 * dr[0], 0.5 * dr[1], 0.5 * dr[2], 0.5 * dr[3]];
                let h_t = [0.5 * dtn[0], 0.5 * dtn[1], 0.5 * dtn[2], 0.5 * dtn[3]];
                // Positivity of all four face values (NaN fails too).
                let ok = c[0] > h_r[0].abs()
                    && c[0] > h_t[0].abs()
                    && c[3] > h_r[3].abs()
                    && c[3] > h_t[3].abs();
                if ok {
                    cen[i + 1] = c;
                    hr[i + 1] = h_r;
                    ht[i] = h_t;
                } else {
                    cen[i + 1] = wc;
                    hr[i + 1] = [0.0; 4];
                    ht[i] = [0.0; 4];
                }
            }
        }
        // Ghost reconstructions.
        let (c0, h0, cl, hl) = (cen[1], hr[1], cen[nr], hr[nr]);
        (cen[0], hr[0]) = match self.inner {
            Boundary::Reflecting => (mirror(c0), mirror_slope(h0)),
            Boundary::Periodic => (cl, hl),
            Boundary::Transmissive => (c0, [0.0; 4]),
            _ => (g_lo, [0.0; 4]),
        };
        (cen[nr + 1], hr[nr + 1]) = match self.outer {
            Boundary::Reflecting => (mirror(cl), mirror_slope(hl)),
            Boundary::Periodic => (c0, h0),
            Boundary::Transmissive => (cl, [0.0; 4]),
            _ => (g_hi, [0.0; 4]),
        };
    }

    /// α_f A_f-scaled fluxes through the azimuthal faces between row
    /// `below` and row `above` (whose lower faces they are, row index `j`).
    #[inline(always)]
    fn azimuthal_fluxes<R: RiemannFlux>(
        &self,
        below: &RowRecon,
        above: &RowRecon,
        j: usize,
        sc: &mut FaceScratch,
        out: &mut [W4],
    ) {
        let nr = self.nr;
        let area = &self.por.alpha_area_t[j * nr..][..nr];
        let (cb, hb) = (&below.centre[1..=nr], &below.half_t[..nr]);
        let (ca, ha) = (&above.centre[1..=nr], &above.half_t[..nr]);
        // Face frame: normal = θ (v), tangential = r (u).
        const FRAME: [usize; 4] = [0, 2, 1, 3];
        for (n, &q) in FRAME.iter().enumerate() {
            let (l, r) = (&mut sc.l[n][..nr], &mut sc.r[n][..nr]);
            for i in 0..nr {
                l[i] = cb[i][q] + hb[i][q];
                r[i] = ca[i][q] - ha[i][q];
            }
        }
        sc.solve::<R>(nr, &self.k);
        let f = &sc.f;
        let (f0, f1, f2, f3) = (&f[0][..nr], &f[1][..nr], &f[2][..nr], &f[3][..nr]);
        for i in 0..nr {
            let s = area[i];
            out[i] = [s * f0[i], s * f2[i], s * f1[i], s * f3[i]];
        }
    }

    /// Radial fluxes along row j, the conservative update of its cells into
    /// the target rows and their new primitives into `w_out`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn update_row<R: RiemannFlux>(
        &self,
        rec: &RowRecon,
        g_lo: &[W4],
        g_hi: &[W4],
        j: usize,
        dt: f64,
        stage: &Stage<'_>,
        sc: &mut FaceScratch,
        target: [&mut [f64]; 4],
        out: RowOut<'_>,
    ) -> Result<f64, BadCell> {
        let RowOut {
            w: w_out,
            nozzling_pressure,
        } = out;
        let (nr, nt) = (self.nr, self.nt);
        let two_d = nt > 1;
        let por = self.por;
        let col = self.col;
        let k = self.k;
        let jp = (j + 1) % nt;
        let aar = &por.alpha_area_r[j * (nr + 1)..][..nr + 1];
        let aat_lo = &por.alpha_area_t[j * nr..][..nr];
        let aat_hi = &por.alpha_area_t[jp * nr..][..nr];
        let refl_in = matches!(self.inner, Boundary::Reflecting);
        let refl_out = matches!(self.outer, Boundary::Reflecting);
        let cen = &rec.centre[..nr + 2];
        let hr = &rec.half_r[..nr + 2];
        // All radial faces of the row in one batch.
        for n in 0..4 {
            let (l, r) = (&mut sc.l[n][..nr + 1], &mut sc.r[n][..nr + 1]);
            for f in 0..=nr {
                l[f] = cen[f][n] + hr[f][n];
                r[f] = cen[f + 1][n] - hr[f + 1][n];
            }
        }
        sc.solve::<R>(nr + 1, &k);
        {
            let [f0, f1, f2, f3] = &mut sc.f;
            for f in 0..=nr {
                let s = aar[f];
                f0[f] *= s;
                f1[f] *= s;
                f2[f] *= s;
                f3[f] *= s;
            }
            // Solid walls: only the pressure force crosses them.
            for (wall, f) in [(refl_in, 0), (refl_out, nr)] {
                if wall {
                    f0[f] = 0.0;
                    f2[f] = 0.0;
                    f3[f] = 0.0;
                }
            }
        }
        let fl = &sc.f;
        let radial_flux = |f: usize| -> W4 { [fl[0][f], fl[1][f], fl[2][f], fl[3][f]] };
        let [m, mr, mt, e] = target;
        let (m, mr, mt, e) = (&mut m[..nr], &mut mr[..nr], &mut mt[..nr], &mut e[..nr]);
        let w_out = &mut w_out[..nr];
        let gamma = k.gamma;
        let mut rate: f64 = 0.0;
        let (uv_lo, uv_hi) = (&col.uv_weight_lo[..nr], &col.uv_weight_hi[..nr]);
        let mut f_lo = radial_flux(0);
        for i in 0..nr {
            let f_hi = radial_flux(i + 1);
            let c = j * nr + i;
            let h = cen[i + 1];
            let ph = h[3];
            if self.record_nozzling {
                nozzling_pressure[i] = ph;
            }
            let mut d = [
                f_lo[0] - f_hi[0],
                f_lo[1] - f_hi[1],
                f_lo[2] - f_hi[2],
                f_lo[3] - f_hi[3],
            ];
            if two_d {
                let (a, b) = (g_lo[i], g_hi[i]);
                for n in 0..4 {
                    d[n] += a[n] - b[n];
                }
            }
            // Geometric + nozzling sources (see module docs); the pressure
            // products match the rest-state fluxes bit for bit.
            let arho_w = por.alpha[c] * h[0] * col.inv_r_integral[i];
            d[1] += (ph * aar[i + 1] - ph * aar[i]) + arho_w * h[2] * h[2];
            // uv/r from the radial θ-momentum fluxes: angular momentum
            // conserving (module docs).
            let s_uv = uv_lo[i] * f_lo[2] + uv_hi[i] * f_hi[2];
            if two_d {
                d[2] += (ph * aat_hi[i] - ph * aat_lo[i]) - s_uv;
            } else {
                d[2] -= s_uv;
            }
            let iv = col.inv_volume[i] * dt;
            let mut l = [d[0] * iv, d[1] * iv, d[2] * iv, d[3] * iv];
            if let Some(s) = self.sources {
                l[0] += dt * s.mass[c];
                l[1] += dt * s.mom_r[c];
                l[2] += dt * s.mom_t[c];
                l[3] += dt * s.energy[c];
            }
            let q = match stage {
                Stage::Euler { from } => [
                    from.mass[c] + l[0],
                    from.mom_r[c] + l[1],
                    from.mom_t[c] + l[2],
                    from.energy[c] + l[3],
                ],
                Stage::Average { base } => [
                    0.5 * base.mass[c] + 0.5 * (m[i] + l[0]),
                    0.5 * base.mom_r[c] + 0.5 * (mr[i] + l[1]),
                    0.5 * base.mom_t[c] + 0.5 * (mt[i] + l[2]),
                    0.5 * base.energy[c] + 0.5 * (e[i] + l[3]),
                ],
            };
            m[i] = q[0];
            mr[i] = q[1];
            mt[i] = q[2];
            e[i] = q[3];
            f_lo = f_hi;
        }
        // New primitives and signal rate, branch-free (vectorises); the
        // first bad cell is looked up only if the row has one.
        let (alpha, inv_alpha) = (&por.alpha[j * nr..][..nr], &por.inv_alpha[j * nr..][..nr]);
        let (inv_dr, inv_wt) = (&col.inv_dr[..nr], &col.inv_width_t[..nr]);
        let mut all_good = true;
        for i in 0..nr {
            let inv_m = 1.0 / m[i];
            let vel_u = mr[i] * inv_m;
            let vel_v = mt[i] * inv_m;
            let p = (gamma - 1.0) * (e[i] - 0.5 * (mr[i] * vel_u + mt[i] * vel_v)) * inv_alpha[i];
            let good = (m[i] > 0.0) & (m[i] < f64::INFINITY) & (p > 0.0) & (p < f64::INFINITY);
            all_good &= good;
            let c_s = (gamma * p * alpha[i] * inv_m).sqrt();
            let mut r = (vel_u.abs() + c_s) * inv_dr[i];
            if two_d {
                r = r.max((vel_v.abs() + c_s) * inv_wt[i]);
            }
            rate = rate.max(r);
            w_out[i] = [m[i] * inv_alpha[i], vel_u, vel_v, p];
        }
        if !all_good {
            for i in 0..nr {
                let c = j * nr + i;
                let q = [m[i], mr[i], mt[i], e[i]];
                if let Err((quantity, value)) = primitive_of(
                    q,
                    por.alpha[c],
                    por.inv_alpha[c],
                    gamma,
                    col.inv_dr[i],
                    col.inv_width_t[i],
                    two_d,
                ) {
                    return Err(BadCell {
                        i,
                        j,
                        quantity,
                        value,
                    });
                }
            }
        }
        Ok(rate)
    }

    /// One forward-Euler (or RK-average) stage over all rows, fused per
    /// block of rows: reconstruct, azimuthal fluxes, radial fluxes, update,
    /// new primitives. Returns the new maximum signal rate.
    #[allow(clippy::too_many_arguments)]
    fn pass<L: SlopeLimiter, R: RiemannFlux>(
        &self,
        mode: Recon,
        w: &[W4],
        w_out: &mut [W4],
        t: f64,
        dt: f64,
        stage: Stage<'_>,
        target: &mut ConservedField,
        nozzling_pressure: &mut [f64],
    ) -> Result<f64, BadCell> {
        let (nr, nt) = (self.nr, self.nt);
        let two_d = nt > 1;
        let block = rows_per_block(nt);
        let stage = &stage;
        let body = |buf: &mut BlockBuffers,
                    b: usize,
                    (((m, mr), mt), e): Rows4<'_>,
                    (wo, po): (&mut [W4], &mut [f64])| {
            let args = BlockArgs {
                mode,
                w,
                t,
                dt,
                stage,
                b,
                block,
            };
            #[cfg(target_arch = "x86_64")]
            if self.avx2 {
                // SAFETY: `avx2` is set only when the CPU reports AVX2.
                return unsafe { self.block_avx2::<L, R>(args, [m, mr, mt, e], wo, po, buf) };
            }
            self.block_plain::<L, R>(args, [m, mr, mt, e], wo, po, buf)
        };
        let chunk = block * nr;
        let res: Vec<Result<f64, BadCell>> = if par_ok(nr, nt) {
            target
                .mass
                .par_chunks_mut(chunk)
                .zip(target.mom_r.par_chunks_mut(chunk))
                .zip(target.mom_t.par_chunks_mut(chunk))
                .zip(target.energy.par_chunks_mut(chunk))
                .zip(
                    w_out
                        .par_chunks_mut(chunk)
                        .zip(nozzling_pressure.par_chunks_mut(chunk)),
                )
                .with_min_len(MIN_ROWS_PER_TASK)
                .enumerate()
                .map_init(
                    || BlockBuffers::new(nr, two_d),
                    |buf, (b, (t4, wo))| body(buf, b, t4, wo),
                )
                .collect()
        } else {
            let mut buf = BlockBuffers::new(nr, two_d);
            target
                .mass
                .chunks_mut(chunk)
                .zip(target.mom_r.chunks_mut(chunk))
                .zip(target.mom_t.chunks_mut(chunk))
                .zip(target.energy.chunks_mut(chunk))
                .zip(
                    w_out
                        .chunks_mut(chunk)
                        .zip(nozzling_pressure.chunks_mut(chunk)),
                )
                .enumerate()
                .map(|(b, (t4, wo))| body(&mut buf, b, t4, wo))
                .collect()
        };
        let mut rate: f64 = 0.0;
        for r in res {
            rate = rate.max(r?);
        }
        Ok(rate)
    }
}

/// What one row's update writes besides the conserved state.
struct RowOut<'a> {
    /// New primitives of the row.
    w: &'a mut [W4],
    /// The nozzling pressure of each cell (written while recording), Pa.
    nozzling_pressure: &'a mut [f64],
}

/// Scratch of one block (reused across the blocks a rayon job runs; every
/// entry is written before it is read, so reuse cannot change results).
struct BlockBuffers {
    cur: RowRecon,
    next: RowRecon,
    g_lo: Vec<W4>,
    g_hi: Vec<W4>,
    sc: FaceScratch,
}

impl BlockBuffers {
    fn new(nr: usize, two_d: bool) -> Self {
        let g = vec![[0.0; 4]; if two_d { nr } else { 0 }];
        BlockBuffers {
            cur: RowRecon::new(nr),
            next: RowRecon::new(nr),
            g_lo: g.clone(),
            g_hi: g,
            sc: FaceScratch::new(nr + 1),
        }
    }
}

/// Arguments of one block of the fused pass.
#[derive(Clone, Copy)]
struct BlockArgs<'a, 'b> {
    mode: Recon,
    w: &'a [W4],
    t: f64,
    dt: f64,
    stage: &'a Stage<'b>,
    b: usize,
    block: usize,
}

impl Kernel<'_> {
    /// Rows `[b·block, b·block + rows)` of the fused pass.
    #[inline(always)]
    fn block_body<L: SlopeLimiter, R: RiemannFlux>(
        &self,
        args: BlockArgs<'_, '_>,
        target: [&mut [f64]; 4],
        wo: &mut [W4],
        po: &mut [f64],
        buf: &mut BlockBuffers,
    ) -> Result<f64, BadCell> {
        let BlockArgs {
            mode,
            w,
            t,
            dt,
            b,
            block,
            ..
        } = args;
        let (nr, nt) = (self.nr, self.nt);
        let two_d = nt > 1;
        let [m, mr, mt, e] = target;

        let j0 = b * block;
        let rows = m.len() / nr;
        let BlockBuffers {
            cur,
            next,
            g_lo,
            g_hi,
            sc,
        } = buf;
        self.reconstruct_row::<L>(mode, w, j0, t, dt, cur);
        if two_d {
            let jm = (j0 + nt - 1) % nt;
            self.reconstruct_row::<L>(mode, w, jm, t, dt, next);
            self.azimuthal_fluxes::<R>(next, cur, j0, sc, g_lo);
        }
        let mut rate: f64 = 0.0;
        for r in 0..rows {
            let j = j0 + r;
            if two_d {
                let jp = (j + 1) % nt;
                self.reconstruct_row::<L>(mode, w, jp, t, dt, next);
                self.azimuthal_fluxes::<R>(cur, next, jp, sc, g_hi);
            }
            let span = r * nr..(r + 1) * nr;
            let tgt = [
                &mut m[span.clone()],
                &mut mr[span.clone()],
                &mut mt[span.clone()],
                &mut e[span.clone()],
            ];
            let out = RowOut {
                w: &mut wo[span.clone()],
                nozzling_pressure: &mut po[span],
            };
            let rr = self.update_row::<R>(cur, g_lo, g_hi, j, dt, args.stage, sc, tgt, out)?;
            rate = rate.max(rr);
            std::mem::swap(cur, next);
            std::mem::swap(g_lo, g_hi);
        }
        Ok(rate)
    }

    #[inline(never)]
    fn block_plain<L: SlopeLimiter, R: RiemannFlux>(
        &self,
        args: BlockArgs<'_, '_>,
        target: [&mut [f64]; 4],
        wo: &mut [W4],
        po: &mut [f64],
        buf: &mut BlockBuffers,
    ) -> Result<f64, BadCell> {
        self.block_body::<L, R>(args, target, wo, po, buf)
    }

    /// The same code compiled with AVX2 (4-wide batched Riemann solves and
    /// primitive recovery). IEEE add/mul/div/sqrt/min/max give the same bits
    /// at any vector width and no FMA contraction is enabled, so results are
    /// identical to [`Self::block_plain`].
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn block_avx2<L: SlopeLimiter, R: RiemannFlux>(
        &self,
        args: BlockArgs<'_, '_>,
        target: [&mut [f64]; 4],
        wo: &mut [W4],
        po: &mut [f64],
        buf: &mut BlockBuffers,
    ) -> Result<f64, BadCell> {
        self.block_body::<L, R>(args, target, wo, po, buf)
    }
}
