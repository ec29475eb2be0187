//! The gas coupling (`loading.mode = "coupled"` and `"one-way"`): the
//! finite-volume gas solver and the DEM ring, coupled through drag and
//! pressure-gradient forces. See docs/gas-model.md ("Coupled mode") for the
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
mod outputs;
mod params;
mod state;
mod switch;
#[cfg(test)]
mod tests;

pub use outputs::{CostSplit, ForwardImpulse, GasFields, GasSummary};
pub use params::{
    AzimuthalSwitch, Coupling, Forward, GasCouplingParams, SwitchRecord, SERIES_COLUMNS,
    SERIES_COLUMNS_PLANAR,
};
pub use state::GasCouplingState;

use std::time::Instant;

use glam::DVec2;

use crate::drag::DragLaw;
use crate::error::{Error, Result};
use crate::transfer::{sphere_volume, Transfer};
use fields::CellFields;
use ledger::{Frozen, Slot};

/// Deposited solid fraction at or below which a cell has no grains to take
/// its share of the pressure force (the filter's tails make φ tiny but
/// positive far from the grains; below this the share per unit solid volume
/// would be meaningless).
const SOLID_FRACTION_EMPTY: f64 = 1e-12;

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
    /// Length of the last coupling step (s; 0 before the first), for the
    /// gas acceleration of the added-mass force.
    last_step: f64,
    /// The gas's mass and energy at the start (kg, J), and what its own
    /// steps changed them by since (kg, J): the gas steps are conservative,
    /// so that change is what crossed the grid's ends.
    initial_totals: (f64, f64),
    boundary_net: (f64, f64),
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
        let mut coupling = Self {
            mass_in: 0.0,
            mass_past: 0.0,
            last_step: 0.0,
            initial_totals: (0.0, 0.0),
            boundary_net: (0.0, 0.0),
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
        };
        coupling.initial_totals = coupling.gas_totals();
        Ok(coupling)
    }

    /// The gas's mass (kg) and total energy (J): the solver's totals are per
    /// unit depth of its 2D grid; times the transfer's depth (the gap height,
    /// or the channel's cross-section per unit width) they are the gas's.
    fn gas_totals(&self) -> (f64, f64) {
        let t = self.solver.totals();
        let depth = self.transfer.depth();
        (t.mass * depth, t.energy * depth)
    }

    /// The gas + grains energy account: the gas's energy change since the
    /// start, less what crossed the grid's ends, plus the work the gas did on
    /// the grains (which the DEM's own account books as its external work),
    /// over the larger of those two (0 before anything happened; in
    /// `"one-way"` the gas gives no work, and the account is the gas's
    /// alone). The gas steps are conservative and the exchange hands the gas
    /// exactly minus the grains' work, so this is round-off; the mass account
    /// likewise (the change less what crossed the ends, over the gas mass).
    pub fn budget_errors(&self) -> (f64, f64) {
        let (m, e) = self.gas_totals();
        let (m0, e0) = self.initial_totals;
        let mass = (m - m0 - self.boundary_net.0).abs() / m0.abs().max(f64::MIN_POSITIVE);
        // One-way: the gas gives the grains no energy (their work comes from
        // outside the account by design), so its own account has no W.
        let work = match self.params.coupling {
            Coupling::TwoWay => self.work_on_grains,
            Coupling::OneWay => 0.0,
        };
        let scale = self.boundary_net.1.abs().max(work.abs());
        let energy = if scale > 0.0 {
            (e - e0 - self.boundary_net.1 + work).abs() / scale
        } else {
            0.0
        };
        (mass, energy)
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
        let before = self.gas_totals();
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
        let after = self.gas_totals();
        self.boundary_net.0 += after.0 - before.0;
        self.boundary_net.1 += after.1 - before.1;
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
        self.last_step = step;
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
        // The added-mass force is explicit (the grain's acceleration one kick
        // late): stable while m_a < m_p; ask for half of that.
        if self.params.added_mass != crate::drag::AddedMass::None {
            let p = system.particles();
            if let Some(k) = (0..p.len()).find(|&k| self.slots[k].added_mass() > 0.5 * p.mass[k]) {
                return Err(Error::Run(format!(
                    "t = {:.6e} s: grain {}'s added mass {:.3e} kg exceeds half its mass {:.3e} kg; \
                     the explicit added-mass force needs m_a < m_p/2 (gas.added_mass = \"none\")",
                    system.time(),
                    p.id[k],
                    self.slots[k].added_mass(),
                    p.mass[k]
                )));
            }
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
            volume: &self.grain_volume,
            added_mass: self.params.added_mass,
            previous_step: self.last_step,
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
    volume: &'a [f64],
    added_mass: crate::drag::AddedMass,
    /// Length of the coupling step since the last freeze (s; 0 at the first).
    previous_step: f64,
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
            volume,
            added_mass,
            previous_step,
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
                        slot.freeze(Frozen::OFF_GRID, previous_step);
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
                    slot.freeze(
                        Frozen {
                            beta,
                            gas_velocity: g.velocity,
                            pressure: g.pressure,
                            on_grid: true,
                            added_mass: crate::drag::added_mass(
                                added_mass.coefficient(g.alpha),
                                g.density,
                                volume[k],
                            ),
                        },
                        previous_step,
                    );
                }
                bad
            })
            .reduce(|| None, |a, b| a.or(b))
    }
}

impl dem::ExternalForces for GasCoupling {
    fn apply(
        &mut self,
        pass: &dem::ForcePass,
        particles: &dem::ParticleSet,
        force: &mut dem::ForceSlots<'_>,
    ) {
        self.follow_order(&particles.id);
        let kick = match pass.kind {
            dem::PassKind::Fresh => 0.0,
            dem::PassKind::Step => pass.dt,
            dem::PassKind::Synchronize => 0.5 * pass.dt,
        };
        // Every grain has a slot with its gas force (zero where the gas is at
        // rest): all chunks are written.
        if let Err(e) = ledger::apply(&mut self.slots, &particles.velocity, force.all_mut(), kick) {
            self.error.get_or_insert(e);
        }
    }
}
