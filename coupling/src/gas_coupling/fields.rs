//! The gas quantities the grains' drag needs: per-cell fields from the
//! solver's state, and their interpolation to the grains by the transfer
//! operator. (The pressure-gradient force comes from the solver's own
//! nozzling pressure instead, see `GasCoupling::set_pressure_forces`.)

use glam::DVec2;

use super::GasCouplingParams;
use crate::error::{Error, Result};
use crate::transfer::{Smoothed, Transfer};

/// Per-cell gas fields (index `j * n_r + i`), SI units; vectors in the
/// solver's components (r, θ at the cell centre, or x, y on planar grids).
pub(super) struct CellFields {
    pub pressure: Vec<f64>,
    density: Vec<f64>,
    /// Ratio of specific heats γ and gas constant R (J/(kg K)), for the
    /// sound speed and the temperature at the grains.
    gamma: f64,
    gas_constant: f64,
    viscosity_law: crate::drag::Sutherland,
    velocity_r: Vec<f64>,
    velocity_t: Vec<f64>,
    alpha: Vec<f64>,
}

/// The gas at one grain.
#[derive(Clone, Copy, Debug)]
pub(super) struct AtGrain {
    pub density: f64,
    pub viscosity: f64,
    pub sound_speed: f64,
    pub alpha: f64,
    pub pressure: f64,
    /// Cartesian, m/s.
    pub velocity: DVec2,
}

/// The gas fields interpolated to every grain (storage order).
pub(super) struct GrainFields {
    density: Vec<f64>,
    viscosity: Vec<f64>,
    sound_speed: Vec<f64>,
    alpha: Vec<f64>,
    pressure: Vec<f64>,
    velocity: Vec<DVec2>,
}

impl GrainFields {
    pub fn get(&self, k: usize) -> AtGrain {
        AtGrain {
            density: self.density[k],
            viscosity: self.viscosity[k],
            sound_speed: self.sound_speed[k],
            alpha: self.alpha[k],
            pressure: self.pressure[k],
            velocity: self.velocity[k],
        }
    }
}

impl CellFields {
    pub fn of(solver: &gas::GasSolver, params: &GasCouplingParams) -> Result<Self> {
        let grid = solver.grid();
        let n_r = grid.n_r();
        let w = solver.primitives();
        if let Some(c) = w.iter().position(|w| !(w.rho > 0.0 && w.p > 0.0)) {
            let (i, j) = (c % n_r, c / n_r);
            return Err(Error::Run(format!(
                "gas cell (i = {i}, j = {j}) at r = {:.4e} m: ρ = {} kg/m³, p = {} Pa",
                grid.r_centre(i),
                w[c].rho,
                w[c].p
            )));
        }
        Ok(CellFields {
            pressure: w.iter().map(|w| w.p).collect(),
            density: w.iter().map(|w| w.rho).collect(),
            gamma: solver.gas().gamma,
            gas_constant: params.gas_constant,
            viscosity_law: params.viscosity,
            velocity_r: w.iter().map(|w| w.u).collect(),
            velocity_t: w.iter().map(|w| w.v).collect(),
            alpha: solver.alpha().to_vec(),
        })
    }

    /// Interpolate to the grains of the transfer's last update, in one
    /// filter pass for all five fields. Also returns the smoothed fields,
    /// whose pressure ([`SMOOTHED_PRESSURE`]) the exchange evaluates at the
    /// grains' new positions without another solve.
    pub fn at_grains(&self, transfer: &Transfer) -> Result<(GrainFields, Smoothed)> {
        let n = transfer.grains();
        let mut g = GrainFields {
            density: vec![0.0; n],
            viscosity: vec![0.0; n],
            sound_speed: vec![0.0; n],
            alpha: vec![0.0; n],
            pressure: vec![0.0; n],
            velocity: vec![DVec2::ZERO; n],
        };
        let velocity_t = transfer.filter_input_theta(&self.velocity_t)?;
        let smoothed = transfer.smooth(&[
            &self.density,
            &self.alpha,
            &self.pressure,
            &self.velocity_r,
            &velocity_t,
        ])?;
        transfer.at_grains(&smoothed, 0, &mut g.density)?;
        transfer.at_grains(&smoothed, 1, &mut g.alpha)?;
        transfer.at_grains(&smoothed, SMOOTHED_PRESSURE, &mut g.pressure)?;
        transfer.vector_at_grains(&smoothed, 3, &mut g.velocity)?;
        // Viscosity and sound speed from the interpolated state (two filter
        // columns fewer than interpolating them).
        for k in 0..n {
            let (rho, p) = (g.density[k], g.pressure[k]);
            if transfer.is_inside(k) && !(rho > 0.0 && p > 0.0) {
                return Err(Error::Run(format!(
                    "gas at grain slot {k}: interpolated ρ = {rho} kg/m³, p = {p} Pa"
                )));
            }
            g.viscosity[k] = self.viscosity_law.viscosity(p / (rho * self.gas_constant));
            g.sound_speed[k] = (self.gamma * p / rho).sqrt();
        }
        // The smoothed α can dip below the cells' floor only by round-off.
        for a in g.alpha.iter_mut() {
            *a = a.clamp(f64::MIN_POSITIVE, 1.0);
        }
        Ok((g, smoothed))
    }
}

/// Index of the pressure among the fields [`CellFields::at_grains`] smooths.
pub(super) const SMOOTHED_PRESSURE: usize = 2;

/// Azimuthal mean of the cell pressure in the radial column containing `r`
/// (Pa); the nearest end column outside the grid.
pub(super) fn azimuthal_mean_pressure_at(solver: &gas::GasSolver, r: f64) -> f64 {
    let grid = solver.grid();
    let faces = grid.r_faces();
    let n_r = grid.n_r();
    let i = faces
        .partition_point(|&f| f <= r)
        .saturating_sub(1)
        .min(n_r - 1);
    let n_t = grid.n_theta();
    let sum: f64 = (0..n_t).map(|j| solver.primitive(i, j).p).sum();
    sum / n_t as f64
}

/// Gas mass fluxes (kg/s) of the current state: in through the grid's inner
/// (upstream) end, and out through the face at or just past `past` (m; x on
/// planar grids), each summed over θ (y): `Σ_j (αρu)_f A_f H` with `(αρu)_f`
/// the end cell's value at the inner end and the mean of the two cells at an
/// interior face, `A_f` the face area per unit depth and `H` the transfer's
/// depth (gas volume per grid measure). A diagnostic of where the gas goes
/// (`gas_mass_in`, `gas_mass_past_*`), not part of the coupling.
pub(super) fn mass_fluxes(solver: &gas::GasSolver, transfer: &Transfer, past: f64) -> (f64, f64) {
    let grid = solver.grid();
    let (n_r, n_t) = (grid.n_r(), grid.n_theta());
    let depth = transfer.depth();
    let faces = grid.r_faces();
    let f = faces
        .partition_point(|&x| x < past)
        .clamp(1, n_r.saturating_sub(1).max(1));
    let mom = &solver.conserved().mom_r;
    let (mut inflow, mut outflow) = (0.0, 0.0);
    for j in 0..n_t {
        inflow += mom[j * n_r] * grid.radial_face_area(0);
        if n_r > 1 {
            let (a, b) = (mom[j * n_r + f - 1], mom[j * n_r + f]);
            outflow += 0.5 * (a + b) * grid.radial_face_area(f);
        }
    }
    (inflow * depth, outflow * depth)
}
