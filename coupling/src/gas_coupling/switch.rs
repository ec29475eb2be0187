//! The radial → polar switch of the gas (`gas.azimuthal = "adaptive"`).

use super::*;

impl GasCoupling {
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
}
