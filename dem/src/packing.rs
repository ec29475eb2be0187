//! Ring packings: random polydisperse ones for the cases ([`generate_ring`])
//! and the hexagonal-lattice benchmark ring ([`lattice_ring`]).
//!
//! For the random packings: the paper settles grains by gravity in an annular box and relaxes them
//! "until the kinetic energy of assembly ceases to decrease". A monolayer in
//! the plane has no gravity direction, so the equivalent here is a loose
//! random packing at a prescribed area fraction, made free of overlaps:
//!
//! 1. radii are drawn from the size distribution until the grains cover
//!    `target_area_fraction` of the annulus area;
//! 2. centres are placed uniformly at random in the annulus (overlaps allowed);
//! 3. the radii are inflated from a small fraction of their size to full size
//!    in stages (Lubachevsky–Stillinger style); after each stage overlaps are
//!    removed by Jacobi sweeps that move each grain by half of each of its
//!    overlaps along the centre line, clamped to the annulus;
//! 4. the final stage runs until the largest overlap is below
//!    `overlap_tolerance`·d_p.
//!
//! The result is random (no lattice memory), loose (below the 2D jamming
//! fraction ≈ 0.82–0.84, so the shock has something to compact) and force
//! free: a DEM relaxation of it starts and stays at rest, which is the
//! paper's criterion. The run loop performs that relaxation and reports it.
//!
//! Determinism: a seeded PCG generator and sweeps in which every grain sums
//! its own displacement in a fixed neighbour order, so the packing is the same
//! for any thread count. The sweeps read the grains in cell order for speed
//! (see `Grid`), which keeps that order: the layout does not change a bit.

use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;

use crate::Error;

/// Diameter distribution of the grains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Diameters {
    /// Uniform in [d(1 − spread), d(1 + spread)].
    Uniform { mean: f64, spread: f64 },
    /// All grains of diameter `d`.
    Monodisperse { d: f64 },
}

impl Diameters {
    /// Mean diameter d_p, m.
    pub fn mean(&self) -> f64 {
        match *self {
            Diameters::Uniform { mean, .. } => mean,
            Diameters::Monodisperse { d } => d,
        }
    }
    /// Largest diameter, m.
    pub fn max(&self) -> f64 {
        match *self {
            Diameters::Uniform { mean, spread } => mean * (1.0 + spread),
            Diameters::Monodisperse { d } => d,
        }
    }
    fn sample(&self, rng: &mut Pcg64Mcg) -> f64 {
        match *self {
            Diameters::Uniform { mean, spread } => {
                if spread > 0.0 {
                    rng.gen_range(mean * (1.0 - spread)..=mean * (1.0 + spread))
                } else {
                    mean
                }
            }
            Diameters::Monodisperse { d } => d,
        }
    }
}

/// What ring to pack.
#[derive(Debug, Clone, Copy)]
pub struct RingSpec {
    /// Ring centre, m.
    pub centre: DVec2,
    /// Inner radius D_in/2, m.
    pub inner_radius: f64,
    /// Outer radius D_out/2, m.
    pub outer_radius: f64,
    /// Grain diameters.
    pub diameters: Diameters,
    /// Area fraction of the annulus covered by grains, (0, 0.84].
    pub target_area_fraction: f64,
    /// Seed of the generator.
    pub seed: u64,
    /// Largest overlap left at the end, in units of d_p.
    pub overlap_tolerance: f64,
}

/// A generated packing.
#[derive(Debug, Clone)]
pub struct RingPacking {
    /// Grain centres, m.
    pub position: Vec<DVec2>,
    /// Grain radii, m.
    pub radius: Vec<f64>,
    /// Area fraction actually achieved: Σπr² / annulus area.
    pub area_fraction: f64,
    /// Largest remaining overlap, m; negative: the smallest gap between
    /// neighbouring grains (no overlaps at all).
    pub max_overlap: f64,
    /// Jacobi sweeps used in total.
    pub sweeps: usize,
}

impl RingSpec {
    /// Check the specification; messages name the field and allowed range.
    pub fn validate(&self) -> Result<(), Error> {
        let d = self.diameters.mean();
        if !(d.is_finite() && d > 0.0) {
            return Err(Error::Invalid(format!(
                "grain diameter {d} m: must be finite and > 0"
            )));
        }
        if let Diameters::Uniform { spread, .. } = self.diameters {
            if !(0.0..0.9).contains(&spread) {
                return Err(Error::Invalid(format!(
                    "size spread {spread}: must be in [0, 0.9)"
                )));
            }
        }
        if !(self.inner_radius.is_finite() && self.inner_radius > 0.0) {
            return Err(Error::Invalid(format!(
                "inner radius {} m: must be finite and > 0",
                self.inner_radius
            )));
        }
        if !(self.outer_radius.is_finite()
            && self.outer_radius >= self.inner_radius + self.diameters.max())
        {
            return Err(Error::Invalid(format!(
                "outer radius {} m: must exceed the inner radius {} m by at least one grain diameter",
                self.outer_radius, self.inner_radius
            )));
        }
        if !(self.target_area_fraction > 0.0 && self.target_area_fraction <= 0.84) {
            return Err(Error::Invalid(format!(
                "target area fraction {}: must be in (0, 0.84] (random 2D packings jam near 0.84)",
                self.target_area_fraction
            )));
        }
        if self.overlap_tolerance.is_nan() || self.overlap_tolerance <= 0.0 {
            return Err(Error::Invalid(format!(
                "overlap tolerance {}: must be > 0",
                self.overlap_tolerance
            )));
        }
        Ok(())
    }

    fn annulus_area(&self) -> f64 {
        std::f64::consts::PI * (self.outer_radius.powi(2) - self.inner_radius.powi(2))
    }
}

/// Uniform grid of square cells for overlap search (cell size ≥ largest
/// diameter), with the grains' centres and radii copied in cell order.
///
/// Grain indices follow the random placement order, so neighbours in space
/// are scattered in memory; a sweep over a 10⁶-grain ring that reads them by
/// index waits on memory for most of its time. The sweep therefore reads the
/// copies in `position` and `radius`, where a cell's grains are contiguous
/// and a grain's neighbours lie in three short runs. Within a cell grains
/// stay in ascending index order, so every grain meets its neighbours in the
/// same order as when they are read by index: the sums, and so the packing,
/// do not depend on this layout.
struct Grid {
    origin: DVec2,
    cell: f64,
    nx: usize,
    ny: usize,
    /// Start of each cell's slice in the slot arrays (length nx·ny + 1).
    start: Vec<u32>,
    /// Grain index of each slot: sorted by cell, ascending within a cell.
    members: Vec<u32>,
    /// Slot of each grain (inverse of `members`).
    slot: Vec<u32>,
    /// Centre of the grain in each slot, m.
    position: Vec<DVec2>,
    /// Radius of the grain in each slot, m.
    radius: Vec<f64>,
    /// Scratch of `rebuild`, kept to avoid reallocating every sweep: the cell
    /// of each grain and the next free slot of each cell.
    cell_of_grain: Vec<u32>,
    fill: Vec<u32>,
}

impl Grid {
    fn new(spec: &RingSpec) -> Grid {
        let cell = spec.diameters.max();
        let extent = spec.outer_radius + cell;
        let n = ((2.0 * extent / cell).ceil() as usize).max(1);
        Grid {
            origin: spec.centre - DVec2::splat(extent),
            cell,
            nx: n,
            ny: n,
            start: vec![0; n * n + 1],
            members: Vec::new(),
            slot: Vec::new(),
            position: Vec::new(),
            radius: Vec::new(),
            cell_of_grain: Vec::new(),
            fill: Vec::new(),
        }
    }

    fn cell_of(&self, x: DVec2) -> (usize, usize) {
        let c = (x - self.origin) / self.cell;
        (
            (c.x.max(0.0) as usize).min(self.nx - 1),
            (c.y.max(0.0) as usize).min(self.ny - 1),
        )
    }

    /// Counting sort of the grains into cells (stable, so a cell's grains are
    /// in ascending index order), then copy centres and radii into slot order.
    fn rebuild(&mut self, position: &[DVec2], radius: &[f64]) {
        let mut cells = std::mem::take(&mut self.cell_of_grain);
        let this = &*self;
        position
            .par_iter()
            .map(|&x| {
                let (i, j) = this.cell_of(x);
                (j * this.nx + i) as u32
            })
            .collect_into_vec(&mut cells);
        self.start.iter_mut().for_each(|s| *s = 0);
        for &c in &cells {
            self.start[c as usize + 1] += 1;
        }
        for k in 0..self.nx * self.ny {
            self.start[k + 1] += self.start[k];
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.start);
        self.members.resize(position.len(), 0);
        self.slot.resize(position.len(), 0);
        for (p, &c) in cells.iter().enumerate() {
            let k = self.fill[c as usize];
            self.members[k as usize] = p as u32;
            self.slot[p] = k;
            self.fill[c as usize] = k + 1;
        }
        self.cell_of_grain = cells;
        let members = &self.members;
        members
            .par_iter()
            .map(|&p| position[p as usize])
            .collect_into_vec(&mut self.position);
        members
            .par_iter()
            .map(|&p| radius[p as usize])
            .collect_into_vec(&mut self.radius);
    }
}

/// Generate a ring packing. Errors if the target fraction cannot be reached
/// without overlaps within the sweep budget.
pub fn generate_ring(spec: &RingSpec) -> Result<RingPacking, Error> {
    generate_ring_with(spec, relax_sweep)
}

/// A sweep function: [`relax_sweep`] or, in the tests, the plain version it
/// must agree with bitwise.
type Sweep = fn(&mut [DVec2], &[f64], &RingSpec, &mut Grid, Option<&mut [DVec2]>) -> f64;

fn generate_ring_with(spec: &RingSpec, relax_sweep: Sweep) -> Result<RingPacking, Error> {
    spec.validate()?;
    let mut rng = Pcg64Mcg::seed_from_u64(spec.seed);
    let target_area = spec.target_area_fraction * spec.annulus_area();

    // 1. Radii until the target area is covered.
    let mut radius = Vec::new();
    let mut area = 0.0;
    while area < target_area {
        let r = 0.5 * spec.diameters.sample(&mut rng);
        area += std::f64::consts::PI * r * r;
        radius.push(r);
    }

    // 2. Uniform random centres in the annulus the centre may occupy.
    let position: Vec<DVec2> = radius
        .iter()
        .map(|&r| {
            let (a, b) = (spec.inner_radius + r, spec.outer_radius - r);
            let rho = rng.gen_range(a * a..=b * b).sqrt();
            let theta = rng.gen_range(0.0..std::f64::consts::TAU);
            spec.centre + rho * DVec2::new(theta.cos(), theta.sin())
        })
        .collect();

    // 3–4. Staged inflation with overlap removal.
    let mut packing = RingPacking {
        position,
        radius: radius.clone(),
        area_fraction: area / spec.annulus_area(),
        max_overlap: 0.0,
        sweeps: 0,
    };
    let d = spec.diameters.mean();
    let mut grid = Grid::new(spec);
    const STAGES: usize = 24;
    // Jacobi overlap removal converges slowly in its tail, so the last stage
    // relaxes radii inflated by MARGIN and stops once every inflated overlap is
    // below half the inflation of the smallest pair: the true overlaps are then
    // all negative (gaps of at most ~MARGIN·d remain).
    const MARGIN: f64 = 1e-3;
    let d_min = 2.0 * radius.iter().cloned().fold(f64::INFINITY, f64::min);
    let s0 = (0.35 / spec.target_area_fraction).sqrt().min(1.0);
    let mut scaled = vec![0.0; radius.len()];
    let mut momentum = vec![DVec2::ZERO; radius.len()];
    for stage in 0..=STAGES {
        let last = stage == STAGES;
        let s = if last {
            1.0 + MARGIN
        } else {
            s0 + (1.0 - s0) * stage as f64 / STAGES as f64
        };
        for (k, r) in radius.iter().enumerate() {
            scaled[k] = s * r;
        }
        let (tol, budget) = if last {
            (0.5 * MARGIN * d_min, 20_000)
        } else {
            (0.02 * d, 400)
        };
        let mut converged = false;
        let mut previous = f64::INFINITY;
        momentum.iter_mut().for_each(|m| *m = DVec2::ZERO);
        for _ in 0..budget {
            packing.sweeps += 1;
            let worst = relax_sweep(
                &mut packing.position,
                &scaled,
                spec,
                &mut grid,
                Some(&mut momentum),
            );
            if worst <= tol {
                converged = true;
                break;
            }
            // Heavy-ball restart: when the worst overlap grows, drop the momentum.
            if worst > previous {
                momentum.iter_mut().for_each(|m| *m = DVec2::ZERO);
            }
            previous = worst;
        }
        if last && !converged {
            return Err(Error::Invalid(format!(
                "ring packing: could not remove overlaps at area fraction {:.3} after {} \
                 sweeps; lower the target area fraction",
                spec.target_area_fraction, packing.sweeps
            )));
        }
    }
    // Measure (without moving) the true largest overlap; negative means gaps only.
    packing.max_overlap = relax_sweep(&mut packing.position, &radius, spec, &mut grid, None);
    if packing.max_overlap > spec.overlap_tolerance * d {
        return Err(Error::Invalid(format!(
            "ring packing: largest overlap {:.2e} d_p exceeds the tolerance {:.2e} d_p",
            packing.max_overlap / d,
            spec.overlap_tolerance
        )));
    }
    Ok(packing)
}

/// One Jacobi sweep: every grain moves by half of each overlap with its
/// neighbours, then is clamped into the annulus. With `momentum` (heavy-ball
/// acceleration: each move adds `BETA` times the previous move, which turns
/// the diffusive O(L²) convergence of plain Jacobi sweeps over a cluster of L
/// grains into roughly O(L)) the grains move; without it the sweep only
/// measures.
///
/// Returns the largest overlap found before the move, m. A measuring sweep
/// returns it exactly, negative (the smallest gap) when no pair overlaps, and
/// `-inf` if no pair is within the search range. A moving sweep returns it
/// exactly when it is positive, and otherwise some value ≤ 0: its caller
/// compares it only with a positive tolerance and, above that, with the
/// previous sweep's value, so the gaps need not be measured.
fn relax_sweep(
    position: &mut [DVec2],
    radius: &[f64],
    spec: &RingSpec,
    grid: &mut Grid,
    momentum: Option<&mut [DVec2]>,
) -> f64 {
    const BETA: f64 = 0.7;
    let moving = momentum.is_some();
    grid.rebuild(position, radius);
    let grid = &*grid;
    // Per slot (cell order, see `Grid`): displacement and largest overlap.
    let mut moves: Vec<(DVec2, f64)> = Vec::new();
    (0..grid.members.len())
        .into_par_iter()
        .map(|k| {
            let xi = grid.position[k];
            let ri = grid.radius[k];
            let (ci, cj) = grid.cell_of(xi);
            let mut disp = DVec2::ZERO;
            let mut worst = f64::NEG_INFINITY;
            for cy in cj.saturating_sub(1)..=(cj + 1).min(grid.ny - 1) {
                let row = cy * grid.nx;
                let (c0, c1) = (row + ci.saturating_sub(1), row + (ci + 1).min(grid.nx - 1));
                // The cells of a row are contiguous slots: one run of neighbours.
                for q in grid.start[c0] as usize..grid.start[c1 + 1] as usize {
                    if q == k {
                        continue;
                    }
                    let dx = xi - grid.position[q];
                    let reach = ri + grid.radius[q];
                    let d2 = dx.length_squared();
                    // A moving sweep needs only the positive overlaps: skip the
                    // square root for pairs clearly apart. The margin exceeds
                    // the rounding of reach², so every pair with a positive
                    // overlap below is kept.
                    if moving && d2 > reach * reach * (1.0 + 1e-12) {
                        continue;
                    }
                    let dist = d2.sqrt();
                    let overlap = reach - dist;
                    worst = worst.max(overlap);
                    if overlap <= 0.0 {
                        continue;
                    }
                    // Coincident centres: separate along a direction fixed by the pair.
                    let n = if dist > 0.0 {
                        dx / dist
                    } else {
                        apart_direction(grid.members[k] as usize, grid.members[q] as usize)
                    };
                    disp += 0.5 * overlap * n;
                }
            }
            (disp, worst)
        })
        .collect_into_vec(&mut moves);
    let worst = moves.iter().fold(f64::NEG_INFINITY, |a, m| a.max(m.1));
    let Some(momentum) = momentum else {
        return worst;
    };
    let slot = &grid.slot;
    position
        .par_iter_mut()
        .zip(momentum.par_iter_mut())
        .enumerate()
        .for_each(|(i, (x_i, m_i))| {
            let step = moves[slot[i] as usize].0 + BETA * *m_i;
            let old = *x_i;
            let x = old + step - spec.centre;
            let rho = x.length();
            let (a, b) = (spec.inner_radius + radius[i], spec.outer_radius - radius[i]);
            let clamped = rho.clamp(a, b);
            *x_i = if rho > 0.0 {
                spec.centre + x * (clamped / rho)
            } else {
                spec.centre + DVec2::new(a, 0.0)
            };
            *m_i = *x_i - old;
        });
    worst
}

/// A ring of grains on a hexagonal lattice, the benchmark packing of
/// `shockjet bench dem`.
///
/// Centres are the points of a hexagonal lattice of spacing `spacing` (rows
/// `spacing`·√3/2 apart along y, odd rows shifted by `spacing`/2 along x, one
/// point at `centre`) whose distance from `centre` lies in [D̂_in/2, D̂_in/2 + ŵ]
/// lattice spacings, both ends included. The test is made exactly, on integer
/// lattice coordinates, so points on the two circles are kept on every
/// machine. Radii are uniform between [`radius_min`] and [`radius_max`]; with
/// `radius_max` ≤ `spacing`/2 no two grains overlap. Velocity components are
/// Gaussian with standard deviation `velocity_sigma`. The draws come from
/// [`crate::random::pcg32`] of `seed`: every radius in lattice order, then every
/// velocity; the lattice itself has no randomness.
///
/// [`radius_min`]: LatticeRingSpec::radius_min
/// [`radius_max`]: LatticeRingSpec::radius_max
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeRingSpec {
    /// Ring centre, m.
    pub centre: DVec2,
    /// Lattice spacing (centre distance of neighbours), m, > 0.
    pub spacing: f64,
    /// Inner diameter of the centres' annulus in lattice spacings, D̂_in ≥ 0.
    pub inner_diameter_spacings: f64,
    /// Radial width of the centres' annulus in lattice spacings, ŵ > 0.
    pub width_spacings: f64,
    /// Smallest grain radius, m, > 0.
    pub radius_min: f64,
    /// Largest grain radius, m, in [`radius_min`, `spacing`/2].
    ///
    /// [`radius_min`]: LatticeRingSpec::radius_min
    pub radius_max: f64,
    /// Standard deviation of each velocity component, m/s, ≥ 0.
    pub velocity_sigma: f64,
    /// Seed of the generator.
    pub seed: u64,
}

/// Seed of the benchmark ring ([`LatticeRingSpec::benchmark`]).
pub const BENCH_RING_SEED: u64 = 12345;

/// At most this many lattice points are generated (about 10 GB of particle data).
const LATTICE_RING_MAX_GRAINS: f64 = 1e8;

impl LatticeRingSpec {
    /// The benchmark ring: lattice spacing 50 µm, D̂_in = 400 and ŵ = 80 in
    /// spacings (centres between 10 mm and 14 mm from the origin), radii
    /// 20–25 µm, σ = 1 m/s: 139 386 grains covering ≈ 0.738 of the annulus
    /// 10–14 mm.
    pub fn benchmark(seed: u64) -> Self {
        LatticeRingSpec {
            centre: DVec2::ZERO,
            spacing: 50e-6,
            inner_diameter_spacings: 400.0,
            width_spacings: 80.0,
            radius_min: 20e-6,
            radius_max: 25e-6,
            velocity_sigma: 1.0,
            seed,
        }
    }

    /// Inner radius of the centres' annulus, m.
    pub fn inner_radius(&self) -> f64 {
        0.5 * self.inner_diameter_spacings * self.spacing
    }

    /// Outer radius of the centres' annulus, m.
    pub fn outer_radius(&self) -> f64 {
        (0.5 * self.inner_diameter_spacings + self.width_spacings) * self.spacing
    }

    /// Check the specification; messages name the field and allowed range.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |what: &str, v: f64, range: &str| {
            Err(Error::Invalid(format!(
                "lattice ring: {what} {v}: must be {range}"
            )))
        };
        if !(self.centre.is_finite()) {
            return Err(Error::Invalid(format!(
                "lattice ring: centre {} m: must be finite",
                self.centre
            )));
        }
        if !(self.spacing.is_finite() && self.spacing > 0.0) {
            return bad("spacing", self.spacing, "finite and > 0 (m)");
        }
        if !(self.inner_diameter_spacings.is_finite() && self.inner_diameter_spacings >= 0.0) {
            return bad(
                "inner diameter",
                self.inner_diameter_spacings,
                "finite and >= 0 (lattice spacings)",
            );
        }
        if !(self.width_spacings.is_finite() && self.width_spacings > 0.0) {
            return bad(
                "width",
                self.width_spacings,
                "finite and > 0 (lattice spacings)",
            );
        }
        if !(self.radius_min.is_finite() && self.radius_min > 0.0) {
            return bad("smallest radius", self.radius_min, "finite and > 0 (m)");
        }
        if !(self.radius_max >= self.radius_min && self.radius_max <= 0.5 * self.spacing) {
            return Err(Error::Invalid(format!(
                "lattice ring: largest radius {} m: must be in [{} m, {} m] (the smallest \
                 radius to half the spacing, so that no grains overlap)",
                self.radius_max,
                self.radius_min,
                0.5 * self.spacing
            )));
        }
        if !(self.velocity_sigma.is_finite() && self.velocity_sigma >= 0.0) {
            return bad(
                "velocity sigma",
                self.velocity_sigma,
                "finite and >= 0 (m/s)",
            );
        }
        // Lattice points per area: 2/(√3 a²); the annulus in spacings.
        let (ri, ro) = (
            0.5 * self.inner_diameter_spacings,
            0.5 * self.inner_diameter_spacings + self.width_spacings,
        );
        let estimate = std::f64::consts::PI * (ro * ro - ri * ri) * 2.0 / 3f64.sqrt();
        if estimate > LATTICE_RING_MAX_GRAINS {
            return Err(Error::Invalid(format!(
                "lattice ring: inner diameter {} and width {} (lattice spacings) give about \
                 {estimate:.2e} grains: at most {LATTICE_RING_MAX_GRAINS:e}",
                self.inner_diameter_spacings, self.width_spacings
            )));
        }
        Ok(())
    }
}

/// A generated lattice ring: centres (m), radii (m), velocities (m/s), in
/// lattice order (rows of increasing y, each of increasing x).
#[derive(Debug, Clone, PartialEq)]
pub struct LatticeRing {
    /// Grain centres, m.
    pub position: Vec<DVec2>,
    /// Grain radii, m.
    pub radius: Vec<f64>,
    /// Grain velocities, m/s.
    pub velocity: Vec<DVec2>,
}

/// Generate the lattice ring of `spec` (see [`LatticeRingSpec`]).
pub fn lattice_ring(spec: &LatticeRingSpec) -> Result<LatticeRing, Error> {
    use crate::random::Draws;
    spec.validate()?;
    let a = spec.spacing;
    let row = a * 3f64.sqrt() / 2.0;
    // A point of row j, column i sits at ((2i + (j mod 2))·a/2, j·a·√3/2): its
    // squared distance in units of (a/2)² is the integer X² + 3j², X = 2i + (j mod 2).
    // The bounds are (2·distance/a)²: D̂_in² and (D̂_in + 2ŵ)².
    let lo = spec.inner_diameter_spacings.powi(2);
    let hi = (spec.inner_diameter_spacings + 2.0 * spec.width_spacings).powi(2);
    let outer = 0.5 * spec.inner_diameter_spacings + spec.width_spacings;
    let nj = (outer / 0.75f64.sqrt()).ceil() as i64 + 1;
    let ni = outer.ceil() as i64 + 1;
    let mut position = Vec::new();
    for j in -nj..=nj {
        let parity = j.rem_euclid(2);
        let shift = 0.5 * parity as f64;
        let y = j as f64 * row;
        for i in -ni..=ni {
            let x2 = 2 * i + parity;
            let q = (x2 * x2 + 3 * j * j) as f64;
            if q >= lo && q <= hi {
                position.push(spec.centre + DVec2::new((i as f64 + shift) * a, y));
            }
        }
    }
    if position.is_empty() {
        return Err(Error::Invalid(format!(
            "lattice ring: no lattice point between {} and {} m from the centre; \
             widen the width",
            spec.inner_radius(),
            spec.outer_radius()
        )));
    }
    let mut rng = crate::random::pcg32(spec.seed);
    let span = spec.radius_max - spec.radius_min;
    let radius: Vec<f64> = position
        .iter()
        .map(|_| (spec.radius_min + span * rng.uniform()).min(spec.radius_max))
        .collect();
    let velocity = position
        .iter()
        .map(|_| {
            let (a, b) = rng.normal_pair();
            spec.velocity_sigma * DVec2::new(a, b)
        })
        .collect();
    Ok(LatticeRing {
        position,
        radius,
        velocity,
    })
}

/// Direction (unit) along which grain i moves away from grain j when their
/// centres coincide (no centre line): fixed by the pair, opposite for j.
fn apart_direction(i: usize, j: usize) -> DVec2 {
    let a = (i.min(j) * 7919 + i.max(j)) as f64;
    let s = if i < j { 1.0 } else { -1.0 };
    s * DVec2::new(a.cos(), a.sin())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(phi: f64, seed: u64) -> RingSpec {
        let d = 50e-6;
        RingSpec {
            centre: DVec2::ZERO,
            inner_radius: 12.0 * d,
            outer_radius: 18.0 * d,
            diameters: Diameters::Uniform {
                mean: d,
                spread: 0.2,
            },
            target_area_fraction: phi,
            seed,
            overlap_tolerance: 1e-6,
        }
    }

    fn max_overlap_brute(p: &RingPacking) -> f64 {
        let mut worst: f64 = 0.0;
        for i in 0..p.radius.len() {
            for j in i + 1..p.radius.len() {
                let ov = p.radius[i] + p.radius[j] - (p.position[i] - p.position[j]).length();
                worst = worst.max(ov);
            }
        }
        worst
    }

    #[test]
    fn reaches_target_fraction_without_overlaps_inside_the_annulus() {
        let s = spec(0.75, 3);
        let p = generate_ring(&s).unwrap();
        // The radius draw stops once the target is covered: overshoot is at most one grain.
        let one_grain = std::f64::consts::PI * (0.6 * 50e-6f64).powi(2) / s.annulus_area();
        assert!(p.area_fraction >= 0.75 && p.area_fraction < 0.75 + one_grain);
        // Brute-force check, independent of the cell grid used to build it.
        assert!(max_overlap_brute(&p) <= 0.0, "{}", max_overlap_brute(&p));
        assert!(p.max_overlap <= 0.0);
        for (x, r) in p.position.iter().zip(&p.radius) {
            let rho = x.length();
            assert!(rho >= s.inner_radius + r - 1e-15 && rho <= s.outer_radius - r + 1e-15);
        }
    }

    #[test]
    fn same_seed_same_packing_other_seed_differs() {
        let a = generate_ring(&spec(0.7, 11)).unwrap();
        let b = generate_ring(&spec(0.7, 11)).unwrap();
        let c = generate_ring(&spec(0.7, 12)).unwrap();
        assert_eq!(a.position, b.position);
        assert_eq!(a.radius, b.radius);
        assert_ne!(a.position, c.position);
    }

    /// The sweep as first written: grains read by index, every pair's
    /// overlap measured. [`relax_sweep`] must give the same packings bitwise.
    fn plain_sweep(
        position: &mut [DVec2],
        radius: &[f64],
        spec: &RingSpec,
        grid: &mut Grid,
        momentum: Option<&mut [DVec2]>,
    ) -> f64 {
        grid.rebuild(position, radius);
        let pos = &*position;
        let moves: Vec<(DVec2, f64)> = (0..pos.len())
            .map(|i| {
                let (ci, cj) = grid.cell_of(pos[i]);
                let mut disp = DVec2::ZERO;
                let mut worst = f64::NEG_INFINITY;
                for cy in cj.saturating_sub(1)..=(cj + 1).min(grid.ny - 1) {
                    for cx in ci.saturating_sub(1)..=(ci + 1).min(grid.nx - 1) {
                        let c = cy * grid.nx + cx;
                        for &j in &grid.members[grid.start[c] as usize..grid.start[c + 1] as usize]
                        {
                            let j = j as usize;
                            if j == i {
                                continue;
                            }
                            let dx = pos[i] - pos[j];
                            let dist = dx.length();
                            let overlap = radius[i] + radius[j] - dist;
                            worst = worst.max(overlap);
                            if overlap <= 0.0 {
                                continue;
                            }
                            let n = if dist > 0.0 {
                                dx / dist
                            } else {
                                super::apart_direction(i, j)
                            };
                            disp += 0.5 * overlap * n;
                        }
                    }
                }
                (disp, worst)
            })
            .collect();
        let worst = moves.iter().fold(f64::NEG_INFINITY, |a, m| a.max(m.1));
        let Some(momentum) = momentum else {
            return worst;
        };
        for (i, (disp, _)) in moves.into_iter().enumerate() {
            let step = disp + 0.7 * momentum[i];
            let old = position[i];
            let x = old + step - spec.centre;
            let rho = x.length();
            let (a, b) = (spec.inner_radius + radius[i], spec.outer_radius - radius[i]);
            let clamped = rho.clamp(a, b);
            position[i] = if rho > 0.0 {
                spec.centre + x * (clamped / rho)
            } else {
                spec.centre + DVec2::new(a, 0.0)
            };
            momentum[i] = position[i] - old;
        }
        worst
    }

    #[test]
    fn cell_ordered_sweep_gives_the_plain_sweeps_packing_bitwise() {
        // A wider ring than `spec` (≈ 2400 grains), off-centre so that the
        // clamp's centre arithmetic is exercised, and monodisperse too.
        for (diameters, centre) in [
            (
                Diameters::Uniform {
                    mean: 50e-6,
                    spread: 0.2,
                },
                DVec2::ZERO,
            ),
            (
                Diameters::Monodisperse { d: 50e-6 },
                DVec2::new(3e-4, -1e-4),
            ),
        ] {
            let s = RingSpec {
                inner_radius: 40.0 * 50e-6,
                outer_radius: 50.0 * 50e-6,
                diameters,
                centre,
                ..spec(0.75, 5)
            };
            let fast = generate_ring(&s).unwrap();
            let plain = generate_ring_with(&s, plain_sweep).unwrap();
            assert!(fast.sweeps > 100, "{}", fast.sweeps);
            assert_eq!(fast.sweeps, plain.sweeps);
            assert_eq!(fast.max_overlap.to_bits(), plain.max_overlap.to_bits());
            let bits = |p: &RingPacking| {
                p.position
                    .iter()
                    .flat_map(|x| [x.x.to_bits(), x.y.to_bits()])
                    .collect::<Vec<u64>>()
            };
            assert_eq!(bits(&fast), bits(&plain));
        }
    }

    #[test]
    fn refuses_impossible_targets() {
        assert!(generate_ring(&spec(0.9, 1)).is_err());
        let mut s = spec(0.7, 1);
        s.outer_radius = s.inner_radius;
        assert!(generate_ring(&s).is_err());
    }

    /// Largest r_i + r_j − |x_i − x_j| over all pairs closer than two of the
    /// largest radius, found with a hash grid (independent of the lattice).
    fn max_overlap_hashed(x: &[DVec2], r: &[f64]) -> f64 {
        use std::collections::HashMap;
        let cell = 2.0 * r.iter().cloned().fold(0.0, f64::max);
        let key = |p: DVec2| ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64);
        let mut cells: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
        for (k, &p) in x.iter().enumerate() {
            cells.entry(key(p)).or_default().push(k);
        }
        let mut worst = f64::NEG_INFINITY;
        for (k, &p) in x.iter().enumerate() {
            let (cx, cy) = key(p);
            for dy in -1..=1 {
                for dx in -1..=1 {
                    for &m in cells.get(&(cx + dx, cy + dy)).map_or(&[][..], |v| &v[..]) {
                        if m != k {
                            worst = worst.max(r[k] + r[m] - (p - x[m]).length());
                        }
                    }
                }
            }
        }
        worst
    }

    #[test]
    fn benchmark_ring_has_the_statistics_of_the_distributed_one() {
        let spec = LatticeRingSpec::benchmark(BENCH_RING_SEED);
        let ring = lattice_ring(&spec).unwrap();
        let n = ring.position.len();
        // The benchmark ring first shipped as a file (139 386 grains, area
        // fraction 0.738011, radii 20.0000026–24.9999971 µm, first and last
        // lines below) had its radii and velocities drawn by another generator;
        // its centres are the same lattice points in the same order, bitwise.
        assert_eq!(n, 139_386);
        assert_eq!(
            ring.position[0],
            DVec2::new(-0.000575, -0.013986310271118685)
        );
        assert_eq!(
            ring.position[n - 1],
            DVec2::new(0.000575, 0.013986310271118685)
        );
        // Centres in [10 mm, 14 mm] (points on the circles included: to round-off).
        for x in &ring.position {
            let rho = x.length();
            assert!(
                (0.01 * (1.0 - 1e-15)..=0.014 * (1.0 + 1e-15)).contains(&rho),
                "{rho}"
            );
        }
        assert!(ring
            .position
            .iter()
            .any(|x| (x.length() - 0.014).abs() < 1e-15));
        // Radii: inside [20, 25] µm and, with 1.4e5 draws, within 0.01 µm of
        // both ends (a miss has probability (1 − 0.002)^n ≈ e⁻²⁷⁹).
        let (rmin, rmax) = ring
            .radius
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
        assert!((20e-6..20.01e-6).contains(&rmin), "{rmin}");
        assert!(rmax <= 25e-6 && rmax > 24.99e-6, "{rmax}");
        // Area fraction of the annulus 10–14 mm: expected n π E[r²]/A with
        // E[r²] = (a² + ab + b²)/3 for r uniform on [a, b]; its standard
        // deviation is φ σ(r²)/(E[r²] √n) ≈ 2.5e-4. Allow 5σ from the
        // expectation, and 5√2 σ from the distributed file's value (two draws).
        let (a, b) = (20e-6f64, 25e-6f64);
        let er2 = (a * a + a * b + b * b) / 3.0;
        let er4 = (b.powi(5) - a.powi(5)) / (5.0 * (b - a));
        let annulus = std::f64::consts::PI * (0.014f64.powi(2) - 0.01f64.powi(2));
        let phi_expected = n as f64 * std::f64::consts::PI * er2 / annulus;
        let sigma = phi_expected * (er4 - er2 * er2).sqrt() / (er2 * (n as f64).sqrt());
        let phi = ring
            .radius
            .iter()
            .map(|r| std::f64::consts::PI * r * r)
            .sum::<f64>()
            / annulus;
        assert!(
            (phi - phi_expected).abs() < 5.0 * sigma,
            "{phi} {phi_expected} {sigma}"
        );
        assert!((phi - 0.738011).abs() < 5.0 * 2f64.sqrt() * sigma, "{phi}");
        // No overlaps: spacing 50 µm ≥ 2 × the largest radius; checked on the
        // generated coordinates, so a rounding slip would show.
        let worst = max_overlap_hashed(&ring.position, &ring.radius);
        assert!(worst < 0.0, "{worst}");
        // Velocities: Gaussian, σ = 1 m/s per component. Standard errors of the
        // mean 1/√(2n) ≈ 1.9e-3 and of the variance √(2/(2n)) ≈ 2.7e-3; 5σ.
        let m = 2.0 * n as f64;
        let mean = ring.velocity.iter().map(|v| v.x + v.y).sum::<f64>() / m;
        let var = ring
            .velocity
            .iter()
            .map(|v| (v.x - mean).powi(2) + (v.y - mean).powi(2))
            .sum::<f64>()
            / m;
        assert!(mean.abs() < 5.0 / m.sqrt(), "{mean}");
        assert!((var - 1.0).abs() < 5.0 * (2.0 / m).sqrt(), "{var}");
    }

    #[test]
    fn lattice_ring_is_fixed_by_its_seed() {
        let mut spec = LatticeRingSpec::benchmark(1);
        spec.inner_diameter_spacings = 40.0;
        spec.width_spacings = 5.0;
        let a = lattice_ring(&spec).unwrap();
        assert_eq!(a, lattice_ring(&spec).unwrap());
        spec.seed = 2;
        let b = lattice_ring(&spec).unwrap();
        assert_eq!(a.position, b.position);
        assert_ne!(a.radius, b.radius);
        assert_ne!(a.velocity, b.velocity);
        // Monodisperse and at rest are allowed.
        spec.radius_min = spec.radius_max;
        spec.velocity_sigma = 0.0;
        let c = lattice_ring(&spec).unwrap();
        assert!(c.radius.iter().all(|&r| r == spec.radius_max));
        assert!(c.velocity.iter().all(|&v| v == DVec2::ZERO));
    }

    #[test]
    fn lattice_ring_refuses_bad_specs_by_name() {
        let good = LatticeRingSpec::benchmark(1);
        type Edit = fn(&mut LatticeRingSpec);
        let cases: [(&str, Edit); 6] = [
            ("largest radius", |s| s.radius_max = 26e-6),
            ("largest radius", |s| s.radius_max = 19e-6),
            ("smallest radius", |s| s.radius_min = 0.0),
            ("spacing", |s| s.spacing = f64::NAN),
            ("width", |s| s.width_spacings = 0.0),
            ("velocity sigma", |s| s.velocity_sigma = -1.0),
        ];
        for (name, edit) in cases {
            let mut s = good;
            edit(&mut s);
            let e = lattice_ring(&s).unwrap_err().to_string();
            assert!(e.contains(name), "{name}: {e}");
        }
        let mut s = good;
        s.inner_diameter_spacings = 1e6;
        assert!(lattice_ring(&s).unwrap_err().to_string().contains("grains"));
    }
}
