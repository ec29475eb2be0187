//! The gas coupling (`loading.mode = "coupled"` and `"one-way"`): the
//! finite-volume gas solver and the DEM ring, coupled through drag and
//! pressure-gradient forces. See docs/model.md ("Coupled mode") for the
//! equations.
//!
//! # One coupling step (`GasCoupling::advance`)
//! At a coupling boundary t the DEM is synchronised (positions x(t),
//! velocities v(t)).
//! 1. **Freeze**: the gas state at t is interpolated to the grains by the
//!    transfer operator ([`crate::transfer::Transfer`]): gas velocity u,
//!    density, viscosity, sound speed, α. Each grain's drag coefficient β
//!    (`F_drag = β (u − v)`) is computed once from them.
//! 2. **Gas step** of Δt = N·dt_DEM, N the largest whole number of DEM steps
//!    within the gas CFL step (at most `max_subcycles`, and not past the
//!    run loop's next sample), with α(t). The gas's `−α∇p` holds the
//!    nozzling source `p∇α`, the push of the solid surfaces on the gas.
//! 3. **Pressure-gradient force**: the solid in each cell receives the exact
//!    opposite of that source plus a telescoping face difference, the
//!    discrete `−φ∇p` of the step ([`gas::GasSolver::solid_pressure_force`]),
//!    shared among the cell's grains by the transfer operator in proportion
//!    to their deposited volume: `F_pg,g = V_g ⟨F/(φV)⟩_g`.
//! 4. **DEM subcycles**: N velocity-Verlet steps; the force hook adds
//!    `β (u − v) + F_pg` with the grain's current (half-step) velocity, and
//!    books the impulse and the work of every kick exactly as the DEM
//!    applies them (see `ledger`), then the DEM is synchronised at t + Δt.
//! 5. **Exchange** (`"coupled"` only): the gas receives the opposite
//!    momentum of the grains' kicks less the pressure-gradient impulse its
//!    step already gave, `−Σ (F·kick) + F_pg Δt` (the drag reaction, and the
//!    DEM's first half-kick repeating the previous step's stored F_pg), and
//!    the energy `−Σ F·v̄·kick` of all the kicks, deposited by the same
//!    operator; the energy is split into the local compression work `p Δφ`
//!    of the grains' displaced volume and the rest at the grains, so that the
//!    sum is exactly the work on the grains. Then α is recomputed from the
//!    new grain positions (both gas modes).
//!
//! Gas + grains therefore conserve momentum and energy to round-off (the
//! DEM's own account books the same kicks with the same formula), and mass
//! trivially. In `"one-way"` the grains act on the gas only through α (and
//! so through the nozzling source).

mod fields;
mod ledger;
#[cfg(test)]
mod tests;

use std::time::Instant;

use glam::DVec2;
use serde::Serialize;

use crate::drag::{DragLaw, DragParams, Sutherland};
use crate::error::{Error, Result};
use crate::transfer::{sphere_volume, Transfer};
use fields::CellFields;
use ledger::Slot;

/// Deposited solid fraction at or below which a cell has no grains to take
/// its share of the pressure force (the filter's tails make φ tiny but
/// positive far from the grains; below this the share per unit solid volume
/// would be meaningless).
const SOLID_FRACTION_EMPTY: f64 = 1e-12;

/// Time-series columns of the gas modes about a ring (name, unit).
pub const SERIES_COLUMNS: &[(&str, &str)] = &[
    ("impulse_drag_radial", "N s"),
    ("impulse_pressure_gradient_radial", "N s"),
    ("work_on_grains", "J"),
    ("gas_mass", "kg"),
    ("gas_energy", "J"),
    ("gas_pressure_inner_surface", "Pa"),
    ("gas_alpha_min", "1"),
    ("gas_mass_in", "kg"),
    ("gas_mass_past_ring", "kg"),
];

/// Time-series columns of the gas modes on a planar channel (forward = +x):
/// the impulses along +x and the gas pressure at the upstream face.
pub const SERIES_COLUMNS_PLANAR: &[(&str, &str)] = &[
    ("impulse_drag_x", "N s"),
    ("impulse_pressure_gradient_x", "N s"),
    ("work_on_grains", "J"),
    ("gas_mass", "kg"),
    ("gas_energy", "J"),
    ("gas_pressure_upstream_face", "Pa"),
    ("gas_alpha_min", "1"),
    ("gas_mass_in", "kg"),
    ("gas_mass_past_curtain", "kg"),
];

/// The forward direction of the impulse diagnostics, where the
/// front-surface pressure column samples the gas, and the surface behind the
/// grains through which the gas that got past them is counted
/// (`gas_mass_past_*`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Forward {
    /// Radially outward from the ring centre `centre` (m); the pressure
    /// column samples the gas at the ring's initial inner radius
    /// `inner_radius` (m), the leak is counted through its initial outer
    /// radius `outer_radius` (m).
    Radial {
        centre: DVec2,
        inner_radius: f64,
        outer_radius: f64,
    },
    /// Along +x (planar grids, the shock runs along +x); the pressure column
    /// samples the gas at `face_x` (m), e.g. a curtain's initial upstream
    /// face, the leak is counted through `back_x` (m), its downstream face.
    PlusX { face_x: f64, back_x: f64 },
}

impl Forward {
    /// Where the gas that got past the grains is counted (m; x on planar grids).
    fn past(&self) -> f64 {
        match *self {
            Forward::Radial { outer_radius, .. } => outer_radius,
            Forward::PlusX { back_x, .. } => back_x,
        }
    }
}

/// What a gas mode does to the gas.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coupling {
    /// Both ways: the gas receives the reaction of the forces on the grains.
    TwoWay,
    /// The gas acts on the grains; the grains act on the gas only through α.
    OneWay,
}

/// Parameters of the gas coupling.
#[derive(Clone, Debug)]
pub struct GasCouplingParams {
    /// Two-way or one-way.
    pub coupling: Coupling,
    /// Drag law and compressibility correction.
    pub drag: DragParams,
    /// Apply the pressure-gradient force `−V_p ∇p` (default true).
    pub pressure_gradient: bool,
    /// Gas viscosity law.
    pub viscosity: Sutherland,
    /// Specific gas constant R (J/(kg K)), for T = p/(ρR) in the viscosity.
    pub gas_constant: f64,
    /// Most DEM steps per gas step, ≥ 1.
    pub max_subcycles: u64,
    /// The impulse diagnostics' direction and the front-surface pressure
    /// column's position.
    pub forward: Forward,
    /// Start on a radial grid and switch to a polar one once the ring is
    /// azimuthally non-uniform (`gas.azimuthal = "adaptive"`); `None` keeps
    /// the grid of the solver given to [`GasCoupling::new`].
    pub azimuthal_switch: Option<AzimuthalSwitch>,
}

/// The adaptive azimuthal resolution (docs/model.md, "Coupled mode"): the
/// gas runs on the radial grid (one azimuthal cell) while the ring is
/// azimuthally uniform and is replicated once, at a coupling boundary, on
/// the polar grid of `n_theta` cells with the same radial faces when the
/// driver's criterion of azimuthal non-uniformity reaches `threshold`
/// ([`GasCoupling::consider_switch`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AzimuthalSwitch {
    /// Azimuthal cells of the polar grid, ≥ 2.
    pub n_theta: usize,
    /// The criterion's value at or above which the grid switches (its unit
    /// is the driver's; the ring driver's is grain diameters), finite, > 0.
    pub threshold: f64,
}

/// When and why the gas grid switched from radial to polar.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SwitchRecord {
    /// Time of the switch (s).
    pub time_s: f64,
    /// The criterion's value that fired it.
    pub criterion: f64,
}

impl GasCouplingParams {
    /// Checks every field against its allowed range.
    pub fn validate(&self) -> Result<()> {
        if self.max_subcycles == 0 {
            return Err(Error::Invalid(
                "gas.max_subcycles = 0: must be >= 1 (DEM steps per gas step)".into(),
            ));
        }
        if !(self.gas_constant.is_finite() && self.gas_constant > 0.0) {
            return Err(Error::Invalid(format!(
                "gas.gas_constant = {} J/(kg K): must be finite and > 0",
                self.gas_constant
            )));
        }
        if let Some(sw) = self.azimuthal_switch {
            if sw.n_theta < 2 {
                return Err(Error::Invalid(format!(
                    "gas.n_theta = {}: the polar grid of gas.azimuthal = \"adaptive\" needs >= 2 \
                     azimuthal cells",
                    sw.n_theta
                )));
            }
            if !(sw.threshold.is_finite() && sw.threshold > 0.0) {
                return Err(Error::Invalid(format!(
                    "gas.switch_threshold_dp = {}: must be finite and > 0",
                    sw.threshold
                )));
            }
            if !matches!(self.forward, Forward::Radial { .. }) {
                return Err(Error::Invalid(
                    "gas.azimuthal = \"adaptive\": only a ring (radial forward direction) \
                     switches its gas grid"
                        .into(),
                ));
            }
        }
        match self.forward {
            Forward::Radial {
                inner_radius,
                outer_radius,
                ..
            } => {
                if !(inner_radius.is_finite() && inner_radius > 0.0 && outer_radius > inner_radius)
                {
                    return Err(Error::Invalid(format!(
                        "gas coupling radii inner = {inner_radius} m, outer = {outer_radius} m: \
                         must be finite with 0 < inner < outer"
                    )));
                }
            }
            Forward::PlusX { face_x, back_x } => {
                if !(face_x.is_finite() && back_x.is_finite() && back_x > face_x) {
                    return Err(Error::Invalid(format!(
                        "gas coupling faces x = {face_x} m, {back_x} m: must be finite with the \
                         back face downstream of the front face"
                    )));
                }
            }
        }
        Ok(())
    }
}

/// Wall time spent in the parts of the coupled step (s).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct CostSplit {
    /// Gas steps.
    pub gas_seconds: f64,
    /// Operator builds, interpolation, drag coefficients, deposition, α.
    pub transfer_seconds: f64,
    /// DEM subcycles including the force hook.
    pub subcycle_seconds: f64,
}

/// Summary fields of a gas mode (flattened into `summary.json`).
#[derive(Clone, Debug, Serialize)]
pub struct GasSummary {
    /// "coupled" or "one-way".
    pub coupling: &'static str,
    /// Drag law and compressibility correction, as named in the case file.
    pub drag: String,
    /// Pressure-gradient force applied.
    pub pressure_gradient_force: bool,
    /// Gas grid: cells in r (x) and θ (y).
    pub gas_cells_r: usize,
    pub gas_cells_theta: usize,
    /// Gas steps taken.
    pub gas_steps: u64,
    /// Mean DEM steps per gas step.
    pub subcycles_mean: f64,
    /// First-order retries of the gas solver (positivity fallback).
    pub gas_first_order_retries: u64,
    /// Wall time in the gas steps (s).
    pub gas_seconds: f64,
    /// Wall time in the transfer: operator, interpolation, drag
    /// coefficients, deposition, α (s).
    pub transfer_seconds: f64,
    /// Wall time in the DEM subcycles, force hook included (s).
    pub subcycle_seconds: f64,
    /// Impulses delivered to the grains along the forward direction.
    #[serde(flatten)]
    pub impulse: ForwardImpulse,
    /// Work done on the grains by the gas forces (J).
    pub work_on_grains_j: f64,
    /// Cells whose α was raised to the floor α_min at the last update.
    pub alpha_floored_cells: usize,
    /// Grains off the gas grid at the last update (they get no gas force).
    pub grains_off_grid: usize,
    /// Gas mass that entered through the inner (upstream) end of the grid
    /// (kg; the `gas_mass_in` column at the end).
    pub gas_mass_in_kg: f64,
    /// Gas mass that crossed the surface behind the grains (the ring's
    /// initial outer radius, a curtain's downstream face) (kg).
    pub gas_mass_past_grains_kg: f64,
    /// Threshold of the radial → polar switch (grain diameters; null
    /// unless `gas.azimuthal = "adaptive"`).
    pub gas_switch_threshold_dp: Option<f64>,
    /// Time of the radial → polar switch (s; null if the grid never switched).
    pub gas_switch_time_s: Option<f64>,
    /// The criterion's value that fired the switch (grain diameters; null
    /// if it never fired).
    pub gas_switch_criterion_dp: Option<f64>,
}

/// Impulse delivered to the grains along [`Forward`] (N s), named after the
/// direction in `summary.json`.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum ForwardImpulse {
    /// About a ring centre.
    Radial {
        /// Radial impulse delivered to the grains by drag, Σ J·r̂ (N s).
        impulse_drag_radial_ns: f64,
        /// Radial impulse delivered by the pressure-gradient force (N s).
        impulse_pressure_gradient_radial_ns: f64,
    },
    /// Along +x.
    PlusX {
        /// Impulse along +x delivered to the grains by drag, Σ J·x̂ (N s).
        impulse_drag_x_ns: f64,
        /// Impulse along +x delivered by the pressure-gradient force (N s).
        impulse_pressure_gradient_x_ns: f64,
    },
}

/// The gas coupling: gas solver, transfer operator, per-grain ledger.
#[derive(Debug)]
pub struct GasCoupling {
    params: GasCouplingParams,
    solver: gas::GasSolver,
    transfer: Transfer,
    /// Per grain, in the DEM's storage order of `ids`.
    slots: Vec<Slot>,
    /// Stable ids in the order of `slots`.
    ids: Vec<u32>,
    /// Cell pressure frozen at the start of the coupling step (Pa).
    frozen_pressure: Vec<f64>,
    /// The frozen gas fields after the smoothing filter (the pressure among
    /// them is evaluated again at the grains' new positions in the exchange).
    frozen_smoothed: Option<crate::transfer::Smoothed>,
    /// Deposited solid fraction φ per cell at the start of the step (no floor).
    solid_fraction: Vec<f64>,
    /// Sphere volume of each grain (m³), slot order.
    grain_volume: Vec<f64>,
    /// The solid's pressure force of cells without deposited solid, handed
    /// back to the gas: momentum per unit cell volume (r, θ components).
    unclaimed_r: Vec<f64>,
    unclaimed_t: Vec<f64>,
    impulse_drag_radial: f64,
    impulse_pg_radial: f64,
    work_on_grains: f64,
    gas_steps: u64,
    dem_substeps: u64,
    cost: CostSplit,
    alpha_floored: usize,
    alpha_min_now: f64,
    /// Gas mass that entered through the inner (upstream) boundary and that
    /// crossed the surface behind the grains ([`Forward`]) so far (kg).
    mass_in: f64,
    mass_past: f64,
    /// The two mass fluxes (kg/s) of the current gas state.
    fluxes_now: (f64, f64),
    /// First error met inside the force hook.
    error: Option<Error>,
    /// The radial → polar switch, once it happened.
    switched: Option<SwitchRecord>,
}

impl GasCoupling {
    /// Couple `solver` to the grains of `system` through `transfer` (built
    /// on the solver's grid). Sets the gas volume fraction from the grains.
    pub fn new(
        params: GasCouplingParams,
        mut solver: gas::GasSolver,
        mut transfer: Transfer,
        system: &dem::System,
    ) -> Result<Self> {
        params.validate()?;
        if transfer.cells() != solver.grid().cells() {
            return Err(Error::Invalid(format!(
                "gas coupling: transfer built for {} cells, the gas grid has {}",
                transfer.cells(),
                solver.grid().cells()
            )));
        }
        solver.record_nozzling(params.pressure_gradient);
        let p = system.particles();
        transfer.update(&p.position);
        let grain_volume: Vec<f64> = p.radius.iter().map(|&r| sphere_volume(r)).collect();
        let n_c = solver.grid().cells();
        let mut solid_fraction = vec![0.0; n_c];
        transfer.deposit(&grain_volume, &mut solid_fraction)?;
        let mut alpha = vec![0.0; n_c];
        let report = transfer.gas_fraction(&grain_volume, &mut alpha)?;
        // The initial gas state is given per unit gas volume (ρ, u, p): keep
        // it where the grains now take volume (set_alpha alone keeps the
        // α-weighted totals, right for a later update, not for the start).
        let w = solver.primitives();
        solver
            .set_alpha(&alpha)
            .map_err(|e| Error::Invalid(format!("gas coupling: initial α: {e}")))?;
        let eos = *solver.gas();
        let mut u = gas::ConservedField::zeros(n_c);
        for (c, (w, &a)) in w.iter().zip(&alpha).enumerate() {
            let q = eos.conserved(w);
            u.mass[c] = a * q.mass;
            u.mom_r[c] = a * q.mom_r;
            u.mom_t[c] = a * q.mom_t;
            u.energy[c] = a * q.energy;
        }
        solver
            .set_conserved(u)
            .map_err(|e| Error::Invalid(format!("gas coupling: initial state with α: {e}")))?;
        let fluxes_now = fields::mass_fluxes(&solver, &transfer, params.forward.past());
        Ok(Self {
            mass_in: 0.0,
            mass_past: 0.0,
            fluxes_now,
            slots: vec![Slot::default(); p.len()],
            ids: p.id.clone(),
            frozen_pressure: vec![0.0; n_c],
            frozen_smoothed: None,
            solid_fraction,
            grain_volume,
            unclaimed_r: vec![0.0; n_c],
            unclaimed_t: vec![0.0; n_c],
            params,
            solver,
            transfer,
            impulse_drag_radial: 0.0,
            impulse_pg_radial: 0.0,
            work_on_grains: 0.0,
            gas_steps: 0,
            dem_substeps: 0,
            cost: CostSplit::default(),
            alpha_floored: report.floored_cells,
            alpha_min_now: alpha.iter().copied().fold(1.0, f64::min),
            error: None,
            switched: None,
        })
    }

    /// True while the gas waits on its radial grid for the switch to polar
    /// (`gas.azimuthal = "adaptive"`, not switched yet).
    pub fn awaits_switch(&self) -> bool {
        self.params.azimuthal_switch.is_some() && self.switched.is_none()
    }

    /// The polar grid of the radial → polar switch (`gas.azimuthal =
    /// "adaptive"`; before or after the switch), None without the switch.
    pub fn switch_grid(&self) -> Option<gas::Grid> {
        let sw = self.params.azimuthal_switch?;
        self.solver.grid().with_n_theta(sw.n_theta).ok()
    }

    /// When and why the grid switched (None before, or without the switch).
    pub fn switch_record(&self) -> Option<SwitchRecord> {
        self.switched
    }

    /// At a coupling boundary: switch the gas from its radial grid to the
    /// polar one if [`Self::awaits_switch`] and `criterion` (the driver's
    /// measure of azimuthal non-uniformity) is at or above the threshold.
    /// Returns whether it switched now.
    ///
    /// The switch replicates the radial gas in θ
    /// ([`gas::GasSolver::replicated_in_theta`]: α-weighted conserved
    /// variables per cell, so the totals of mass, energy and radial momentum
    /// are kept, with time and counters), builds the transfer operator on the
    /// polar grid with the same parameters, deposits the grains on it and
    /// applies that α like the regular update (`set_alpha` keeps the
    /// α-weighted content of every cell). The grains' stored forces are per
    /// grain and carry over; the nozzling pressure is recorded from the next
    /// gas step on.
    pub fn consider_switch(&mut self, system: &mut dem::System, criterion: f64) -> Result<bool> {
        let Some(sw) = self.params.azimuthal_switch else {
            return Ok(false);
        };
        // A NaN criterion never fires.
        let fires = criterion >= sw.threshold;
        if self.switched.is_some() || !fires {
            return Ok(false);
        }
        self.synchronize(system)?;
        let t0 = Instant::now();
        let t = system.time();
        let mut solver = self.solver.replicated_in_theta(sw.n_theta).map_err(|e| {
            Error::Run(format!(
                "t = {t:.6e} s: radial -> polar gas grid switch: {e}"
            ))
        })?;
        let mut transfer = Transfer::new(solver.grid(), *self.transfer.params())?;
        let p = system.particles();
        self.follow_order(&p.id);
        transfer.update(&p.position);
        let n_c = solver.grid().cells();
        let mut solid = vec![0.0; n_c];
        transfer.deposit(&self.grain_volume, &mut solid)?;
        let alpha_min = transfer.params().alpha_min;
        let alpha: Vec<f64> = solid
            .iter()
            .map(|&phi| crate::transfer::gas_fraction_from_solid(phi, alpha_min))
            .collect();
        solver
            .set_alpha(&alpha)
            .map_err(|e| Error::Run(format!("t = {t:.6e} s: α on the polar gas grid: {e}")))?;
        self.alpha_floored = solid.iter().filter(|&&phi| 1.0 - phi < alpha_min).count();
        self.alpha_min_now = alpha.iter().copied().fold(1.0, f64::min);
        self.solid_fraction = solid;
        self.frozen_pressure = vec![0.0; n_c];
        self.frozen_smoothed = None;
        self.unclaimed_r = vec![0.0; n_c];
        self.unclaimed_t = vec![0.0; n_c];
        self.solver = solver;
        self.transfer = transfer;
        self.switched = Some(SwitchRecord {
            time_s: t,
            criterion,
        });
        self.cost.transfer_seconds += t0.elapsed().as_secs_f64();
        Ok(true)
    }

    /// "coupled" or "one-way".
    pub fn mode_name(&self) -> &'static str {
        match self.params.coupling {
            Coupling::TwoWay => "coupled",
            Coupling::OneWay => "one-way",
        }
    }

    /// The gas solver.
    pub fn solver(&self) -> &gas::GasSolver {
        &self.solver
    }

    /// The parameters.
    pub fn params(&self) -> &GasCouplingParams {
        &self.params
    }

    /// Work done on the grains by the gas forces so far (J).
    pub fn work_on_grains(&self) -> f64 {
        self.work_on_grains
    }

    /// Impulses delivered to the grains so far along [`Forward`], (drag,
    /// pressure gradient) (N s).
    pub fn radial_impulses(&self) -> (f64, f64) {
        (self.impulse_drag_radial, self.impulse_pg_radial)
    }

    /// Wall-time split so far.
    pub fn cost(&self) -> CostSplit {
        self.cost
    }

    /// Synchronise the DEM at the current time and close the ledger's open
    /// kicks with the synchronised velocities.
    pub fn synchronize(&mut self, system: &mut dem::System) -> Result<()> {
        if system.is_synchronized() {
            return Ok(());
        }
        system.synchronize_with(self).map_err(|e| {
            Error::Run(format!(
                "DEM synchronisation at step {}: {e}",
                system.steps()
            ))
        })?;
        self.check_hook(system)?;
        let p = system.particles();
        ledger::close_open_kicks(&mut self.slots, &p.velocity);
        Ok(())
    }

    /// One coupling step (see the module docs): at most `max_steps` DEM
    /// steps; returns the DEM steps taken.
    pub fn advance(&mut self, system: &mut dem::System, max_steps: u64) -> Result<u64> {
        self.synchronize(system)?;
        let dt = system.dt();
        let t_start = system.time();
        let gas_dt = self.solver.stable_dt();
        let fit = (gas_dt / dt).floor();
        if fit.is_nan() || fit < 1.0 {
            return Err(Error::Run(format!(
                "t = {t_start:.6e} s: the gas CFL step {gas_dt:.3e} s is shorter than the DEM \
                 step {dt:.3e} s; coarsen the gas grid (gas.cell_dp) or lower time.dt_fraction"
            )));
        }
        let n = (fit as u64).min(max_steps).min(self.params.max_subcycles);

        // 1. Freeze the gas at t and set each grain's force coefficients.
        let t0 = Instant::now();
        let cells = CellFields::of(&self.solver, &self.params)?;
        self.frozen_pressure.copy_from_slice(&cells.pressure);
        self.prepare_slots(system, &cells)?;
        self.cost.transfer_seconds += t0.elapsed().as_secs_f64();

        // 2. The gas step of exactly n DEM steps.
        let t0 = Instant::now();
        let step = n as f64 * dt;
        let taken = self.solver.step_max(step).map_err(|e| {
            Error::Run(format!("gas step at t = {:.6e} s: {e}", self.solver.time()))
        })?;
        if taken != step {
            return Err(Error::Run(format!(
                "gas step at t = {:.6e} s took {taken:.6e} s instead of {step:.6e} s",
                self.solver.time()
            )));
        }
        self.gas_steps += 1;
        self.cost.gas_seconds += t0.elapsed().as_secs_f64();

        // 3. The pressure-gradient force of this gas step.
        let t0 = Instant::now();
        self.set_pressure_forces(system, step)?;
        self.cost.transfer_seconds += t0.elapsed().as_secs_f64();

        // 4. DEM subcycles with the frozen gas, then synchronise at t + Δt.
        let t0 = Instant::now();
        ledger::open_half_kicks(&mut self.slots, &system.particles().velocity, dt);
        for _ in 0..n {
            system
                .step_with(self)
                .map_err(|e| Error::Run(format!("DEM step {}: {e}", system.steps())))?;
            self.check_hook(system)?;
        }
        self.synchronize(system)?;
        self.dem_substeps += n;
        self.cost.subcycle_seconds += t0.elapsed().as_secs_f64();

        // 5. Exchange and α at the new grain positions.
        let t0 = Instant::now();
        self.exchange(system, step)?;
        // The leak diagnostics: trapezoid in time of the fluxes at the step's ends.
        let before = self.fluxes_now;
        self.fluxes_now =
            fields::mass_fluxes(&self.solver, &self.transfer, self.params.forward.past());
        self.mass_in += 0.5 * step * (before.0 + self.fluxes_now.0);
        self.mass_past += 0.5 * step * (before.1 + self.fluxes_now.1);
        self.cost.transfer_seconds += t0.elapsed().as_secs_f64();
        Ok(n)
    }

    fn check_hook(&mut self, system: &dem::System) -> Result<()> {
        match self.error.take() {
            Some(e) => Err(Error::Run(format!(
                "gas force at DEM step {}: {e}",
                system.steps()
            ))),
            None => Ok(()),
        }
    }

    /// Share the solid's pressure force of the last gas step (of length
    /// `step`, s) among the grains: `F_pg,g = V_g ⟨f⟩_g` with the force per
    /// unit solid volume `f_c = F_c / (φ_c V_c)`; since `Σ_g W_cg V_g = φ_c V_c`
    /// (the deposit that set the step's α), the grains' total is exactly
    /// `Σ_c F_c`. A cell with no deposited solid (φ_c ≤ 1e-12) gives its
    /// force to the gas instead (booked in `unclaimed`), so nothing is lost.
    fn set_pressure_forces(&mut self, system: &dem::System, step: f64) -> Result<()> {
        let n_c = self.solver.grid().cells();
        self.unclaimed_r.clear();
        self.unclaimed_t.clear();
        self.unclaimed_r.resize(n_c, 0.0);
        self.unclaimed_t.resize(n_c, 0.0);
        if !self.params.pressure_gradient {
            return Ok(());
        }
        let [force_r, force_t] = self.solver.solid_pressure_force().ok_or_else(|| {
            Error::Run("gas coupling: the gas step recorded no nozzling pressure".into())
        })?;
        let grid = self.solver.grid();
        let n_r = grid.n_r();
        let mut f_r = vec![0.0; n_c];
        let mut f_t = vec![0.0; n_c];
        for c in 0..n_c {
            let phi = self.solid_fraction[c];
            let volume = grid.volume(c % n_r);
            if phi > SOLID_FRACTION_EMPTY {
                f_r[c] = force_r[c] / (phi * volume);
                f_t[c] = force_t[c] / (phi * volume);
            } else {
                // Momentum per unit volume (per unit depth of the grid).
                self.unclaimed_r[c] = force_r[c] * step / volume;
                self.unclaimed_t[c] = force_t[c] * step / volume;
            }
        }
        let f_t = self.transfer.filter_input_theta(&f_t)?;
        let smoothed = self.transfer.smooth(&[&f_r, &f_t])?;
        let mut per_volume = vec![DVec2::ZERO; self.slots.len()];
        self.transfer
            .vector_at_grains(&smoothed, 0, &mut per_volume)?;
        for ((slot, f), &v) in self
            .slots
            .iter_mut()
            .zip(&per_volume)
            .zip(&self.grain_volume)
        {
            slot.set_pressure_force(*f * v);
        }
        if let Some(k) = per_volume.iter().position(|f| !f.is_finite()) {
            let p = system.particles();
            return Err(Error::Run(format!(
                "t = {:.6e} s: pressure-gradient force on grain {} at {:?} m is not finite",
                system.time(),
                p.id[k],
                p.position[k]
            )));
        }
        Ok(())
    }

    /// Interpolate the frozen gas to the grains and set β per slot.
    fn prepare_slots(&mut self, system: &dem::System, cells: &CellFields) -> Result<()> {
        let p = system.particles();
        self.follow_order(&p.id);
        self.transfer.update(&p.position);
        let (grains, smoothed) = cells.at_grains(&self.transfer)?;
        self.frozen_smoothed = Some(smoothed);
        let coefficients = self.params.drag.visit(Coefficients {
            grains: &grains,
            transfer: &self.transfer,
            radius: &p.radius,
            velocity: &p.velocity,
            slots: &mut self.slots,
        });
        if let Some(k) = coefficients {
            return Err(Error::Run(format!(
                "t = {:.6e} s: gas force on grain {} at {:?} m is not finite",
                system.time(),
                p.id[k],
                p.position[k]
            )));
        }
        Ok(())
    }

    /// Permute the per-slot arrays when the DEM reordered its grains.
    fn follow_order(&mut self, ids: &[u32]) {
        if ids == self.ids.as_slice() {
            return;
        }
        let table = ids.iter().map(|&i| i as usize + 1).max().unwrap_or(0);
        let mut slot_of = vec![usize::MAX; table.max(self.ids.len() + 1)];
        for (k, &id) in self.ids.iter().enumerate() {
            if (id as usize) < slot_of.len() {
                slot_of[id as usize] = k;
            }
        }
        let old_slots = std::mem::take(&mut self.slots);
        let old_vol = std::mem::take(&mut self.grain_volume);
        for &id in ids {
            let k = slot_of.get(id as usize).copied().unwrap_or(usize::MAX);
            if k == usize::MAX {
                self.error.get_or_insert(Error::Run(format!(
                    "gas coupling: grain id {id} appeared during the run; the gas modes need a \
                     fixed set of grains"
                )));
                self.slots.push(Slot::default());
                self.grain_volume.push(0.0);
            } else {
                self.slots.push(old_slots[k]);
                self.grain_volume.push(old_vol[k]);
            }
        }
        self.ids = ids.to_vec();
    }

    /// Hand the closed kicks' momentum and energy to the gas (two-way), and
    /// set α from the new positions; `step` is the coupling step's length (s).
    fn exchange(&mut self, system: &dem::System, step: f64) -> Result<()> {
        let p = system.particles();
        self.follow_order(&p.id);
        let n_c = self.solver.grid().cells();
        self.transfer.update(&p.position);
        let frozen = self.frozen_smoothed.take().ok_or_else(|| {
            Error::Run("gas coupling: exchange without a frozen gas state".into())
        })?;
        let mut p_new = vec![0.0; p.len()];
        self.transfer
            .at_grains(&frozen, fields::SMOOTHED_PRESSURE, &mut p_new)?;
        let mut solid_new = vec![0.0; n_c];

        // Totals for the diagnostics.
        let forward = self.params.forward;
        let (mut j_drag_r, mut j_pg_r, mut work) = (0.0, 0.0, 0.0);
        for (k, s) in self.slots.iter().enumerate() {
            let radial = match forward {
                Forward::Radial { centre, .. } => (p.position[k] - centre).normalize_or_zero(),
                Forward::PlusX { .. } => DVec2::X,
            };
            j_pg_r += s.impulse_pg.dot(radial);
            j_drag_r += (s.impulse - s.impulse_pg).dot(radial);
            work += s.work;
        }
        self.impulse_drag_radial += j_drag_r;
        self.impulse_pg_radial += j_pg_r;
        self.work_on_grains += work;

        if self.params.coupling == Coupling::TwoWay {
            // The reaction of the grains' kicks, less the pressure-gradient
            // impulse F_pg Δt that the gas step's nozzling source already
            // took from the gas. (Not only the drag kicks: the DEM's first
            // half-kick of a step repeats the force stored at the last
            // synchronisation, the previous step's F_pg; the difference is
            // handed over here.)
            let momentum: Vec<DVec2> = self
                .slots
                .iter()
                .map(|s| -(s.impulse - s.pressure_force() * step))
                .collect();
            let (mom_a, mom_b) = self.transfer.vector_components(&momentum)?;
            // Energy left at the grains: −(W + V_p (p̄_new − p̄_old)), both
            // p̄ from the frozen pressure (old and new weights); the
            // compression work p Δφ goes to the cells it happens in.
            let energy: Vec<f64> = self
                .slots
                .iter()
                .zip(&self.grain_volume)
                .zip(&p_new)
                .map(|((s, &v), &b)| -(s.work + v * (b - s.pressure_before)))
                .collect();
            // One filter pass for the solid volume and the three exchanged
            // quantities.
            let mut d_mom_r = vec![0.0; n_c];
            let mut d_mom_t = vec![0.0; n_c];
            let mut d_energy = vec![0.0; n_c];
            self.transfer.deposit_many(
                &[&self.grain_volume, &mom_a, &mom_b, &energy],
                &mut [&mut solid_new, &mut d_mom_r, &mut d_mom_t, &mut d_energy],
            )?;
            self.transfer.finish_vector_deposit(&mut d_mom_t);
            let mut u = self.solver.conserved().clone();
            for c in 0..n_c {
                u.mom_r[c] += d_mom_r[c] + self.unclaimed_r[c];
                u.mom_t[c] += d_mom_t[c] + self.unclaimed_t[c];
                u.energy[c] +=
                    d_energy[c] + self.frozen_pressure[c] * (solid_new[c] - self.solid_fraction[c]);
            }
            self.solver.set_conserved(u).map_err(|e| {
                Error::Run(format!(
                    "t = {:.6e} s: the exchange with the grains left the gas unphysical ({e}); \
                     lower gas.max_subcycles or refine the gas grid",
                    system.time()
                ))
            })?;
        } else {
            self.transfer.deposit(&self.grain_volume, &mut solid_new)?;
        }
        for s in self.slots.iter_mut() {
            s.clear_booked();
        }
        let alpha_min = self.transfer.params().alpha_min;
        let alpha: Vec<f64> = solid_new
            .iter()
            .map(|&phi| crate::transfer::gas_fraction_from_solid(phi, alpha_min))
            .collect();
        self.alpha_floored = solid_new
            .iter()
            .filter(|&&phi| 1.0 - phi < alpha_min)
            .count();
        self.alpha_min_now = alpha.iter().copied().fold(1.0, f64::min);
        self.solid_fraction = solid_new;
        self.solver
            .set_alpha(&alpha)
            .map_err(|e| Error::Run(format!("t = {:.6e} s: gas α update: {e}", system.time())))?;
        Ok(())
    }

    /// Values of [`SERIES_COLUMNS`], appended to `out`.
    pub fn series_values(&self, out: &mut Vec<f64>) {
        let totals = self.solver.totals();
        // The solver's totals are per unit depth of its 2D grid; times the
        // transfer's depth (the gap height, or the channel's cross-section
        // per unit width) they are the gas's mass and energy.
        let depth = self.transfer.gas_volume(0) / self.solver.grid().volume(0);
        out.push(self.impulse_drag_radial);
        out.push(self.impulse_pg_radial);
        out.push(self.work_on_grains);
        out.push(totals.mass * depth);
        out.push(totals.energy * depth);
        let front = match self.params.forward {
            Forward::Radial { inner_radius, .. } => inner_radius,
            Forward::PlusX { face_x, .. } => face_x,
        };
        out.push(fields::azimuthal_mean_pressure_at(&self.solver, front));
        out.push(self.alpha_min_now);
        out.push(self.mass_in);
        out.push(self.mass_past);
    }

    /// The time-series columns of [`Self::series_values`]:
    /// [`SERIES_COLUMNS`] about a ring, [`SERIES_COLUMNS_PLANAR`] along +x.
    pub fn series_columns(&self) -> &'static [(&'static str, &'static str)] {
        match self.params.forward {
            Forward::Radial { .. } => SERIES_COLUMNS,
            Forward::PlusX { .. } => SERIES_COLUMNS_PLANAR,
        }
    }

    /// Gas pressure (Pa) of the cell column containing `r` (m; x on planar
    /// grids), averaged over θ (y); the nearest end column outside the grid.
    pub fn pressure_at(&self, r: f64) -> f64 {
        fields::azimuthal_mean_pressure_at(&self.solver, r)
    }

    /// The gas fields on the grid, for snapshots.
    pub fn fields(&self) -> GasFields {
        let grid = self.solver.grid();
        let w = self.solver.primitives();
        GasFields {
            r: grid.r_centres(),
            theta: (0..grid.n_theta()).map(|j| grid.theta_centre(j)).collect(),
            density: w.iter().map(|w| w.rho).collect(),
            velocity_r: w.iter().map(|w| w.u).collect(),
            velocity_theta: w.iter().map(|w| w.v).collect(),
            pressure: w.iter().map(|w| w.p).collect(),
            alpha: self.solver.alpha().to_vec(),
            planar: grid.geometry() == gas::Geometry::Planar,
        }
    }

    /// The summary fields.
    pub fn summary(&self) -> GasSummary {
        let grid = self.solver.grid();
        GasSummary {
            coupling: self.mode_name(),
            drag: self.params.drag.describe(),
            pressure_gradient_force: self.params.pressure_gradient,
            gas_cells_r: grid.n_r(),
            gas_cells_theta: grid.n_theta(),
            gas_steps: self.gas_steps,
            subcycles_mean: self.dem_substeps as f64 / self.gas_steps.max(1) as f64,
            gas_first_order_retries: self.solver.first_order_retries(),
            gas_seconds: self.cost.gas_seconds,
            transfer_seconds: self.cost.transfer_seconds,
            subcycle_seconds: self.cost.subcycle_seconds,
            impulse: match self.params.forward {
                Forward::Radial { .. } => ForwardImpulse::Radial {
                    impulse_drag_radial_ns: self.impulse_drag_radial,
                    impulse_pressure_gradient_radial_ns: self.impulse_pg_radial,
                },
                Forward::PlusX { .. } => ForwardImpulse::PlusX {
                    impulse_drag_x_ns: self.impulse_drag_radial,
                    impulse_pressure_gradient_x_ns: self.impulse_pg_radial,
                },
            },
            work_on_grains_j: self.work_on_grains,
            alpha_floored_cells: self.alpha_floored,
            grains_off_grid: self.transfer.outside(),
            gas_mass_in_kg: self.mass_in,
            gas_mass_past_grains_kg: self.mass_past,
            gas_switch_threshold_dp: self.params.azimuthal_switch.map(|s| s.threshold),
            gas_switch_time_s: self.switched.map(|s| s.time_s),
            gas_switch_criterion_dp: self.switched.map(|s| s.criterion),
        }
    }
}

/// The per-grain coefficient pass of [`GasCoupling::prepare_slots`], run
/// with the concrete drag law (static dispatch) and in parallel over fixed
/// chunks of slots (each slot written by one task: the same bits for any
/// thread count). Returns the first slot whose force is not finite.
struct Coefficients<'a> {
    grains: &'a fields::GrainFields,
    transfer: &'a Transfer,
    radius: &'a [f64],
    velocity: &'a [DVec2],
    slots: &'a mut [Slot],
}

impl crate::drag::DragLawVisitor for Coefficients<'_> {
    type Output = Option<usize>;

    fn visit<L: DragLaw>(self, law: L) -> Option<usize> {
        use rayon::prelude::*;
        const CHUNK: usize = 512;
        let Coefficients {
            grains,
            transfer,
            radius,
            velocity,
            slots,
        } = self;
        slots
            .par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, chunk)| {
                let mut bad = None;
                for (l, slot) in chunk.iter_mut().enumerate() {
                    let k = c * CHUNK + l;
                    if !transfer.is_inside(k) {
                        slot.freeze(0.0, DVec2::ZERO, 0.0, false);
                        continue;
                    }
                    let g = grains.get(k);
                    let input = crate::drag::DragInput {
                        diameter: 2.0 * radius[k],
                        gas_density: g.density,
                        gas_viscosity: g.viscosity,
                        slip: g.velocity - velocity[k],
                        gas_fraction: g.alpha,
                        sound_speed: g.sound_speed,
                    };
                    let beta = law.drag(&input).coefficient;
                    if !beta.is_finite() && bad.is_none() {
                        bad = Some(k);
                    }
                    slot.freeze(beta, g.velocity, g.pressure, true);
                }
                bad
            })
            .reduce(|| None, |a, b| a.or(b))
    }
}

/// Gas fields on the grid (index `j * n_r + i`), SI units.
#[derive(Clone, Debug)]
pub struct GasFields {
    /// Cell-centre radii (planar: x), m.
    pub r: Vec<f64>,
    /// Cell-centre angles (rad; planar: y in m).
    pub theta: Vec<f64>,
    /// Gas density ρ, kg/m³.
    pub density: Vec<f64>,
    /// Radial (planar: x) velocity, m/s.
    pub velocity_r: Vec<f64>,
    /// Azimuthal (planar: y) velocity, m/s.
    pub velocity_theta: Vec<f64>,
    /// Pressure, Pa.
    pub pressure: Vec<f64>,
    /// Gas volume fraction α.
    pub alpha: Vec<f64>,
    /// True on planar grids (then `r` is x and `theta` is y).
    pub planar: bool,
}

impl dem::ExternalForces for GasCoupling {
    fn apply(&mut self, pass: &dem::ForcePass, particles: &dem::ParticleSet, force: &mut [DVec2]) {
        self.follow_order(&particles.id);
        let kick = match pass.kind {
            dem::PassKind::Fresh => 0.0,
            dem::PassKind::Step => pass.dt,
            dem::PassKind::Synchronize => 0.5 * pass.dt,
        };
        if let Err(e) = ledger::apply(&mut self.slots, &particles.velocity, force, kick) {
            self.error.get_or_insert(e);
        }
    }
}
