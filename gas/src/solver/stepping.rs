//! Time stepping of the gas solver: one step of a chosen or the CFL length,
//! exact-length steps for a coupled driver, the first-order retry when a
//! step fails positivity, and the dispatch to the row kernel.

use super::*;

impl GasSolver {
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
    pub(super) fn refresh_primitives(&mut self) -> Result<(), GasError> {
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
