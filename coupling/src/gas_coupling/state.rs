//! The gas coupling's run state, for run checkpoints.
//!
//! Kept: the gas solver (all its state but the boundaries, which come from
//! the case), the per-grain ledger, the frozen fields and the cell buffers
//! the next step reads, the impulses, work, mass and energy books, the
//! counters and the switch record. Not kept: the parameters (from the case)
//! and the transfer operator, which is a pure function of the grid, its
//! parameters and the grains' positions at its last update: it is rebuilt
//! from those (the weights are computed afresh at every update, so the
//! rebuilt operator is bitwise the one that was running).

use serde::{Deserialize, Serialize};

use super::*;

/// The state of a [`GasCoupling`] at a coupling boundary (see the module docs).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct GasCouplingState {
    solver: gas::GasSolver,
    /// Grain positions of the transfer's last update (m).
    transfer_positions: Vec<DVec2>,
    slots: Vec<Slot>,
    ids: Vec<u32>,
    frozen_pressure: Vec<f64>,
    frozen_smoothed: Option<crate::transfer::Smoothed>,
    solid_fraction: Vec<f64>,
    grain_volume: Vec<f64>,
    unclaimed_r: Vec<f64>,
    unclaimed_t: Vec<f64>,
    impulse_drag_radial: f64,
    impulse_pg_radial: f64,
    work_on_grains: f64,
    gas_steps: u64,
    dem_substeps: u64,
    /// Wall times so far (s): kept so that the summary's cost split covers
    /// the whole run, not only the part after a resume.
    cost: CostSplit,
    alpha_floored: usize,
    alpha_min_now: f64,
    mass_in: f64,
    mass_past: f64,
    fluxes_now: (f64, f64),
    last_step: f64,
    initial_totals: (f64, f64),
    boundary_net: (f64, f64),
    switched: Option<SwitchRecord>,
}

impl GasCoupling {
    /// The run state now. Refused while an error of the force hook waits to
    /// be reported.
    pub fn state(&self) -> Result<GasCouplingState> {
        if let Some(e) = &self.error {
            return Err(Error::Run(format!("gas coupling checkpoint: {e}")));
        }
        Ok(GasCouplingState {
            solver: self.solver.clone(),
            transfer_positions: self.transfer.positions().to_vec(),
            slots: self.slots.clone(),
            ids: self.ids.clone(),
            frozen_pressure: self.frozen_pressure.clone(),
            frozen_smoothed: self.frozen_smoothed.clone(),
            solid_fraction: self.solid_fraction.clone(),
            grain_volume: self.grain_volume.clone(),
            unclaimed_r: self.unclaimed_r.clone(),
            unclaimed_t: self.unclaimed_t.clone(),
            impulse_drag_radial: self.impulse_drag_radial,
            impulse_pg_radial: self.impulse_pg_radial,
            work_on_grains: self.work_on_grains,
            gas_steps: self.gas_steps,
            dem_substeps: self.dem_substeps,
            cost: self.cost,
            alpha_floored: self.alpha_floored,
            alpha_min_now: self.alpha_min_now,
            mass_in: self.mass_in,
            mass_past: self.mass_past,
            fluxes_now: self.fluxes_now,
            last_step: self.last_step,
            initial_totals: self.initial_totals,
            boundary_net: self.boundary_net,
            switched: self.switched,
        })
    }

    /// Continue from `state` (taken by [`Self::state`] of a coupling built
    /// from the same case): the solver gets this coupling's boundaries and
    /// the transfer is rebuilt on the solver's grid (the polar one after an
    /// adaptive switch). Refuses a state of another size.
    pub fn restore(&mut self, state: GasCouplingState) -> Result<()> {
        if state.slots.len() != self.slots.len() {
            return Err(Error::Invalid(format!(
                "gas coupling checkpoint: {} grains, this coupling has {}",
                state.slots.len(),
                self.slots.len()
            )));
        }
        let mut solver = state.solver;
        solver
            .set_boundaries(self.solver.boundaries().clone())
            .map_err(|e| Error::Invalid(format!("gas coupling checkpoint: {e}")))?;
        let mut transfer = Transfer::new(solver.grid(), *self.transfer.params())?;
        transfer.update(&state.transfer_positions);
        let n_c = solver.grid().cells();
        for (name, len) in [
            ("frozen pressure", state.frozen_pressure.len()),
            ("solid fraction", state.solid_fraction.len()),
            ("unclaimed force", state.unclaimed_r.len()),
        ] {
            if len != n_c {
                return Err(Error::Invalid(format!(
                    "gas coupling checkpoint: {name} has {len} cells, the gas grid {n_c}"
                )));
            }
        }
        self.solver = solver;
        self.transfer = transfer;
        self.slots = state.slots;
        self.ids = state.ids;
        self.frozen_pressure = state.frozen_pressure;
        self.frozen_smoothed = state.frozen_smoothed;
        self.solid_fraction = state.solid_fraction;
        self.grain_volume = state.grain_volume;
        self.unclaimed_r = state.unclaimed_r;
        self.unclaimed_t = state.unclaimed_t;
        self.impulse_drag_radial = state.impulse_drag_radial;
        self.impulse_pg_radial = state.impulse_pg_radial;
        self.work_on_grains = state.work_on_grains;
        self.gas_steps = state.gas_steps;
        self.dem_substeps = state.dem_substeps;
        self.cost = state.cost;
        self.alpha_floored = state.alpha_floored;
        self.alpha_min_now = state.alpha_min_now;
        self.mass_in = state.mass_in;
        self.mass_past = state.mass_past;
        self.fluxes_now = state.fluxes_now;
        self.last_step = state.last_step;
        self.initial_totals = state.initial_totals;
        self.boundary_net = state.boundary_net;
        self.switched = state.switched;
        self.error = None;
        Ok(())
    }
}
