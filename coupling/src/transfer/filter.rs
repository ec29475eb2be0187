//! The implicit diffusion filter of the transfer: `m` backward-Euler steps of
//! a conservative finite-volume diffusion on the gas grid, prepared once per
//! grid and reused every gas step.
//!
//! One step maps a per-volume cell field `q` to `y` with
//!
//! ```text
//! V_c y_c − Σ_faces T_f (y_nb − y_c) = V_c q_c,      T_f = b_f A_f / d_f,
//! ```
//!
//! i.e. `A y = M q` with `M = diag(V)` and `A = M − L` symmetric positive
//! definite (`L` the diffusion operator with no-flux ends and periodic θ/y).
//! `b_f` (m²) is the diffusivity × "time" of one step on face `f`, `A_f` the
//! face area and `d_f` the distance of the two cell centres it joins. Since
//! `L·1 = 0` and `A` is symmetric, `1ᵀ M A⁻¹ = 1ᵀ`: every step keeps
//! `Σ_c V_c y_c = Σ_c V_c q_c` and maps a constant to itself.
//!
//! # Two solvers of the same system
//! * [`FilterSolver::Spectral`] (default): every grid of this project is
//!   uniform in θ (y) and periodic there, and the cell volumes and face
//!   coefficients depend on the column `i` only, so `A` is block-circulant in
//!   the row `j`. A discrete Fourier transform along θ splits it into `n_θ`
//!   independent tridiagonal systems in r, one per azimuthal mode `m`, whose
//!   θ coupling becomes the eigenvalue `λ_m = 2 (1 − cos 2πm/n_θ)` of the
//!   periodic second difference. Two real fields are solved at once as the
//!   real and imaginary parts of one complex field (the system is real).
//!   Cost per pair of fields: two FFTs of every ring (`rustfft`) and `n_θ`
//!   Thomas sweeps, O(N log n_θ). The systems are strictly diagonally
//!   dominant (`V_c > 0`), so the sweeps need no pivoting. `rustfft` picks
//!   its AVX kernels at run time where the CPU has them (2.4× fewer
//!   instructions than its scalar kernels on the laptop-scale grid, measured
//!   with callgrind): results are the same bits for any thread count, but
//!   may differ in the last bits between a machine with AVX and one without.
//! * [`FilterSolver::Cholesky`]: sparse Cholesky of the assembled `A`
//!   (`faer`, AMD ordering), the general method for any grid, kept as the
//!   reference the spectral solve is tested against. On the laptop-scale
//!   ring's 65 × 315 polar grid its two triangular solves cost about six
//!   times the spectral solve (the periodic θ direction makes the factor fill
//!   in), and the filter was then most of the coupled step's transfer time.

use crate::error::{Error, Result};
use faer::dyn_stack::{GlobalPodBuffer, PodStack};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::SparseColMat;
use faer::{Conj, Parallelism, Side};
use gas::grid::Grid;
use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// How the filter's linear system is solved (both solve the same system;
/// see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FilterSolver {
    /// FFT along θ (y), tridiagonal in r (x). Default.
    #[default]
    Spectral,
    /// Sparse Cholesky (`faer`) of the assembled matrix.
    Cholesky,
}

/// The prepared filter of one grid.
pub(crate) struct DiffusionFilter {
    solver: Prepared,
    /// Grid cell measure `V_c` (m² per unit height; m² with a 1 m width on planar 1D), all cells.
    volume: Vec<f64>,
    /// Number of backward-Euler steps.
    steps: usize,
}

enum Prepared {
    Spectral(Spectral),
    Cholesky(Cholesky),
}

/// The Cholesky factor of `A`.
struct Cholesky {
    symbolic: SymbolicCholesky<usize>,
    /// Numerical values of the factor.
    factor: Vec<f64>,
}

/// The per-mode tridiagonal factors of the spectral solve.
struct Spectral {
    n_r: usize,
    n_t: usize,
    /// Thomas factors per mode `m` and column `i` (index `m * n_r + i`):
    /// the reciprocal pivot and the eliminated upper coefficient.
    inv_pivot: Vec<f64>,
    upper: Vec<f64>,
    /// Coupling to the column below, `−T` of the face between `i − 1` and
    /// `i` (index `i`; 0 at `i = 0`).
    lower: Vec<f64>,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
}

impl std::fmt::Debug for DiffusionFilter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let solver = match &self.solver {
            Prepared::Spectral(_) => "spectral",
            Prepared::Cholesky(_) => "cholesky",
        };
        f.debug_struct("DiffusionFilter")
            .field("cells", &self.volume.len())
            .field("solver", &solver)
            .field("steps", &self.steps)
            .finish()
    }
}

/// Per-step diffusivity × time `b` (m²) on a face whose two cell centres are
/// `d` apart: the target variance per direction is `max(w, d)²` (the width,
/// or one cell where the grid is coarser), less the variance `d²/6` that the
/// cloud-in-cell deposit already spreads a grain over (its mean over the
/// grain's offset in the cell), shared equally by the `steps` steps (one
/// backward-Euler step `(1 − b∇²)⁻¹` adds the variance `2b`).
pub(crate) fn step_diffusivity(width: f64, d: f64, steps: usize) -> f64 {
    let target = width.max(d);
    (target * target - d * d / 6.0) / (2.0 * steps as f64)
}

/// The face coefficients `T_f` of one filter step on `grid`: radial faces
/// between columns `i − 1` and `i` (index `i`, 0 at both ends, which carry no
/// flux; `n_r + 1` values) and azimuthal (y) faces of column `i` (`n_r`
/// values, 0 when `n_θ = 1`). They depend on the column only.
fn face_couplings(grid: &Grid, width: f64, steps: usize) -> (Vec<f64>, Vec<f64>) {
    let n_r = grid.n_r();
    let centres = grid.r_centres();
    let mut radial = vec![0.0; n_r + 1];
    for i in 1..n_r {
        let d = centres[i] - centres[i - 1];
        radial[i] = step_diffusivity(width, d, steps) * grid.radial_face_area(i) / d;
    }
    let azimuthal = (0..n_r)
        .map(|i| {
            if grid.n_theta() > 1 {
                let d = grid.transverse_width(i);
                step_diffusivity(width, d, steps) * grid.theta_face_area(i) / d
            } else {
                0.0
            }
        })
        .collect();
    (radial, azimuthal)
}

impl DiffusionFilter {
    /// Assemble and prepare the filter of `grid` for smoothing width
    /// `width` (m) in `steps` steps, solved by `solver`.
    pub(crate) fn new(grid: &Grid, width: f64, steps: usize, solver: FilterSolver) -> Result<Self> {
        let n_r = grid.n_r();
        let n = grid.cells();
        let volume: Vec<f64> = (0..n).map(|c| grid.volume(c % n_r)).collect();
        let (radial, azimuthal) = face_couplings(grid, width, steps);
        let solver = match solver {
            FilterSolver::Spectral => {
                Prepared::Spectral(Spectral::new(grid, &volume, &radial, &azimuthal)?)
            }
            FilterSolver::Cholesky => {
                Prepared::Cholesky(Cholesky::new(grid, &volume, &radial, &azimuthal)?)
            }
        };
        Ok(DiffusionFilter {
            solver,
            volume,
            steps,
        })
    }

    /// Cell measure `V_c` of every cell (the grid's `volume`).
    pub(crate) fn volume(&self) -> &[f64] {
        &self.volume
    }

    /// Apply the `steps` filter steps to `k` per-volume fields stored column
    /// by column in `fields` (`k · cells` values). When `extensive` is true the
    /// input is the extensive field `V_c q_c` instead (the first step's
    /// right-hand side as it is). Sequential (deterministic); the columns
    /// share each pass over the factor.
    pub(crate) fn apply(&self, fields: &mut [f64], k: usize, extensive: bool) {
        let n = self.volume.len();
        debug_assert_eq!(fields.len(), n * k);
        if k == 0 || n == 0 {
            return;
        }
        for step in 0..self.steps {
            if step > 0 || !extensive {
                for col in fields.chunks_exact_mut(n) {
                    for (q, v) in col.iter_mut().zip(&self.volume) {
                        *q *= v;
                    }
                }
            }
            match &self.solver {
                Prepared::Spectral(s) => s.solve(fields),
                Prepared::Cholesky(c) => c.solve(fields, n, k),
            }
        }
    }
}

impl Cholesky {
    fn new(grid: &Grid, volume: &[f64], radial: &[f64], azimuthal: &[f64]) -> Result<Self> {
        let (n_r, n_t) = (grid.n_r(), grid.n_theta());
        let n = grid.cells();
        // Lower triangle (row ≥ col) of A; duplicates are summed by faer (two
        // θ faces join the same pair of cells when n_θ = 2).
        let mut triplets: Vec<(usize, usize, f64)> = Vec::with_capacity(3 * n);
        let mut diag = volume.to_vec();
        let mut couple = |a: usize, b: usize, t: f64, diag: &mut [f64]| {
            diag[a] += t;
            diag[b] += t;
            triplets.push((a.max(b), a.min(b), -t));
        };
        for j in 0..n_t {
            for (i, &t) in radial.iter().enumerate().take(n_r).skip(1) {
                couple(grid.index(i - 1, j), grid.index(i, j), t, &mut diag);
            }
            if n_t > 1 {
                let jn = (j + 1) % n_t;
                for (i, &t) in azimuthal.iter().enumerate() {
                    couple(grid.index(i, j), grid.index(i, jn), t, &mut diag);
                }
            }
        }
        triplets.extend(diag.iter().enumerate().map(|(c, &v)| (c, c, v)));
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets)
            .map_err(|e| Error::Run(format!("transfer filter: assembling the matrix: {e:?}")))?;
        let symbolic = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            // Simplicial: on these 5-point grids the factor's columns are too
            // short for supernodes to pay; measured (10⁴-cell polar grid, one
            // thread) the solve is 3× faster, the one-off factorisation 1.5×
            // slower.
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
                ..Default::default()
            },
        )
        .map_err(|e| Error::Run(format!("transfer filter: symbolic factorisation: {e:?}")))?;
        let mut factor = vec![0.0; symbolic.len_values()];
        let req = symbolic
            .factorize_numeric_llt_req::<f64>(Parallelism::None)
            .map_err(|e| Error::Run(format!("transfer filter: workspace size: {e:?}")))?;
        let mut mem = GlobalPodBuffer::new(req);
        symbolic
            .factorize_numeric_llt::<f64>(
                &mut factor,
                a.as_ref(),
                Side::Lower,
                Default::default(),
                Parallelism::None,
                PodStack::new(&mut mem),
            )
            .map_err(|e| {
                Error::Run(format!(
                    "transfer filter: Cholesky factorisation failed ({e:?}); the grid's cells \
                     must have positive volumes"
                ))
            })?;
        Ok(Cholesky { symbolic, factor })
    }

    /// Solve `A y = b` in place for the `k` columns of `fields`.
    fn solve(&self, fields: &mut [f64], n: usize, k: usize) {
        let llt = LltRef::<usize, f64>::new(&self.symbolic, &self.factor);
        let req = self
            .symbolic
            .solve_in_place_req::<f64>(k)
            .expect("solve workspace of a few cell columns fits in memory");
        let mut mem = GlobalPodBuffer::new(req);
        let rhs = faer::mat::from_column_major_slice_mut::<f64, usize, usize>(fields, n, k);
        llt.solve_in_place_with_conj(Conj::No, rhs, Parallelism::None, PodStack::new(&mut mem));
    }
}

impl Spectral {
    fn new(grid: &Grid, volume: &[f64], radial: &[f64], azimuthal: &[f64]) -> Result<Self> {
        let (n_r, n_t) = (grid.n_r(), grid.n_theta());
        let mut planner = FftPlanner::<f64>::new();
        let forward = planner.plan_fft_forward(n_t);
        let inverse = planner.plan_fft_inverse(n_t);
        let lower: Vec<f64> = (0..n_r).map(|i| -radial[i]).collect();
        let mut inv_pivot = vec![0.0; n_t * n_r];
        let mut upper = vec![0.0; n_t * n_r];
        for m in 0..n_t {
            // Eigenvalue of the periodic second difference −(S − 2 + S⁻¹)
            // for mode m.
            let lambda = 2.0 * (1.0 - (std::f64::consts::TAU * m as f64 / n_t as f64).cos());
            let row = m * n_r..(m + 1) * n_r;
            let (inv, up) = (&mut inv_pivot[row.clone()], &mut upper[row]);
            let mut previous_upper = 0.0;
            for i in 0..n_r {
                let diag = volume[i] + radial[i] + radial[i + 1] + lambda * azimuthal[i];
                let pivot = diag - lower[i] * previous_upper;
                if !(pivot.is_finite() && pivot > 0.0) {
                    return Err(Error::Run(format!(
                        "transfer filter: pivot {pivot} at column {i}, mode {m}; the grid's \
                         cells must have positive volumes"
                    )));
                }
                inv[i] = 1.0 / pivot;
                up[i] = -radial[i + 1] * inv[i];
                previous_upper = up[i];
            }
        }
        Ok(Spectral {
            n_r,
            n_t,
            inv_pivot,
            upper,
            lower,
            forward,
            inverse,
        })
    }

    /// Solve `A y = b` in place for every column of `fields` (`n_r n_θ`
    /// values each), two columns per complex solve, the pairs in parallel
    /// (each pair by one task: the same bits for any thread count).
    fn solve(&self, fields: &mut [f64]) {
        let n = self.n_r * self.n_t;
        fields
            .par_chunks_mut(2 * n)
            .for_each(|pair| self.solve_pair(pair));
    }

    /// One or two columns (`pair.len()` is `n` or `2n`).
    fn solve_pair(&self, pair: &mut [f64]) {
        let (n_r, n_t) = (self.n_r, self.n_t);
        let n = n_r * n_t;
        let (a, b) = pair.split_at_mut(n);
        // Ring-major (θ contiguous) complex buffer: z = a + i b.
        let mut z = vec![Complex64::new(0.0, 0.0); n];
        for j in 0..n_t {
            for i in 0..n_r {
                let c = j * n_r + i;
                z[i * n_t + j] = Complex64::new(a[c], b.get(c).copied().unwrap_or(0.0));
            }
        }
        let mut scratch = vec![
            Complex64::new(0.0, 0.0);
            self.forward
                .get_inplace_scratch_len()
                .max(self.inverse.get_inplace_scratch_len())
        ];
        if n_t > 1 {
            self.forward.process_with_scratch(&mut z, &mut scratch);
        }
        for m in 0..n_t {
            let inv = &self.inv_pivot[m * n_r..(m + 1) * n_r];
            let up = &self.upper[m * n_r..(m + 1) * n_r];
            // Forward elimination, then back substitution.
            let mut previous = Complex64::new(0.0, 0.0);
            for i in 0..n_r {
                let x = &mut z[i * n_t + m];
                *x = (*x - previous * self.lower[i]) * inv[i];
                previous = *x;
            }
            for i in (0..n_r.saturating_sub(1)).rev() {
                let next = z[(i + 1) * n_t + m];
                z[i * n_t + m] -= next * up[i];
            }
        }
        if n_t > 1 {
            self.inverse.process_with_scratch(&mut z, &mut scratch);
        }
        let scale = 1.0 / n_t as f64;
        for j in 0..n_t {
            for i in 0..n_r {
                let c = j * n_r + i;
                let v = z[i * n_t + j] * scale;
                a[c] = v.re;
                if let Some(bc) = b.get_mut(c) {
                    *bc = v.im;
                }
            }
        }
    }
}
