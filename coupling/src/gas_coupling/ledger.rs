//! Per-grain state of the gas coupling over one coupling step: the frozen
//! force coefficients, and the ledger of the kicks the DEM applies.
//!
//! The DEM kicks a grain by `F·kick/m` several times per coupling step (see
//! `dem::PassKind`): a step's evaluation by dt, a synchronisation by dt/2,
//! and the first step after a synchronisation repeats the stored force for
//! dt/2 without calling the hook. The DEM's energy account books each kick's
//! work as `F·(v_before + v_after)/2·kick`. The ledger books the same: an
//! evaluation *opens* a kick with its force, the velocity it saw and its
//! length; the next evaluation (or the synchronised velocity at the end of
//! the step) *closes* it with the velocity after the kick. So the impulse
//! and work handed to the gas are exactly those the grains received.

use glam::DVec2;
use rayon::prelude::*;

use crate::error::{Error, Result};

/// Slots per rayon task.
const CHUNK: usize = 1024;

/// What [`Slot::freeze`] fixes for a coupling step.
pub(super) struct Frozen {
    /// Drag coefficient β (N s/m).
    pub beta: f64,
    /// Gas velocity at the grain (m/s).
    pub gas_velocity: DVec2,
    /// Gas pressure at the grain (Pa).
    pub pressure: f64,
    /// The grain is on the gas grid.
    pub on_grid: bool,
    /// C_m ρ V_p (kg).
    pub added_mass: f64,
}

impl Frozen {
    /// A grain off the gas grid: no gas force.
    pub const OFF_GRID: Frozen = Frozen {
        beta: 0.0,
        gas_velocity: DVec2::ZERO,
        pressure: 0.0,
        on_grid: false,
        added_mass: 0.0,
    };
}

/// One grain's coupling state (storage order of the DEM).
#[derive(Clone, Copy, Debug, Default, serde::Serialize, serde::Deserialize)]
pub(super) struct Slot {
    /// Drag coefficient β (N s/m), frozen over the coupling step.
    beta: f64,
    /// Gas velocity at the grain (m/s), frozen.
    gas_velocity: DVec2,
    /// Pressure-gradient force, the grain's share of the solid's `−φ∇p`
    /// (N), fixed over the coupling step.
    pressure_force: DVec2,
    /// The grain is on the gas grid (otherwise no gas force).
    on_grid: bool,
    /// Added mass m_a = C_m ρ V_p (kg), frozen; 0 when off.
    added_mass: f64,
    /// The gas's acceleration at the grain (m/s²), for the added-mass force:
    /// the change of the frozen gas velocity at the grain between the last
    /// two coupling steps over the step (0 at the first).
    gas_acceleration: DVec2,
    /// `gas_velocity` holds a frozen value from an earlier step.
    has_gas_velocity: bool,
    /// Force of the open kick (N) — also the force the DEM stores after a
    /// synchronisation.
    force: DVec2,
    /// Pressure-gradient part of `force` (N).
    force_pg: DVec2,
    /// Gas pressure interpolated to the grain at the start of the coupling
    /// step, with that step's weights (Pa).
    pub pressure_before: f64,
    /// Velocity before the open kick (m/s).
    velocity_before: DVec2,
    /// Length of the open kick (s); 0 when none is open.
    kick: f64,
    /// Impulse of the closed kicks this step, total (N s).
    pub impulse: DVec2,
    /// Part of `impulse` from the pressure-gradient force (N s).
    pub impulse_pg: DVec2,
    /// Work of the closed kicks this step (J).
    pub work: f64,
}

impl Slot {
    /// Set the frozen drag coefficients for the coming coupling step (the
    /// pressure-gradient force is set after the gas step,
    /// [`Self::set_pressure_force`]).
    /// `previous_step` (s) is the length of the coupling step since the
    /// last freeze (0 before the first).
    pub(super) fn freeze(&mut self, frozen: Frozen, previous_step: f64) {
        self.gas_acceleration =
            if frozen.added_mass > 0.0 && self.has_gas_velocity && previous_step > 0.0 {
                (frozen.gas_velocity - self.gas_velocity) / previous_step
            } else {
                DVec2::ZERO
            };
        self.has_gas_velocity = frozen.on_grid;
        self.pressure_before = frozen.pressure;
        self.beta = frozen.beta;
        self.gas_velocity = frozen.gas_velocity;
        self.pressure_force = DVec2::ZERO;
        self.added_mass = frozen.added_mass;
        self.on_grid = frozen.on_grid;
    }

    /// The added mass (kg).
    pub(super) fn added_mass(&self) -> f64 {
        self.added_mass
    }

    /// The pressure-gradient force of this coupling step (N).
    pub(super) fn pressure_force(&self) -> DVec2 {
        self.pressure_force
    }

    /// Set the pressure-gradient force (N) for the coming subcycles.
    pub(super) fn set_pressure_force(&mut self, force: DVec2) {
        self.pressure_force = if self.on_grid { force } else { DVec2::ZERO };
    }

    /// Forget the booked impulse and work (after the exchange).
    pub(super) fn clear_booked(&mut self) {
        self.impulse = DVec2::ZERO;
        self.impulse_pg = DVec2::ZERO;
        self.work = 0.0;
    }

    /// Close the open kick with the velocity after it.
    #[inline]
    fn close(&mut self, velocity_after: DVec2) {
        if self.kick > 0.0 {
            let vb = 0.5 * (self.velocity_before + velocity_after);
            self.work += self.force.dot(vb) * self.kick;
            self.impulse += self.force * self.kick;
            self.impulse_pg += self.force_pg * self.kick;
            self.kick = 0.0;
        }
    }

    /// The gas force at grain velocity `v` (N), the grain's acceleration
    /// being `grain_acceleration` (m/s², for the added mass).
    #[inline]
    fn gas_force(&self, v: DVec2, grain_acceleration: DVec2) -> DVec2 {
        if self.on_grid {
            self.beta * (self.gas_velocity - v)
                + self.pressure_force
                + crate::drag::added_mass_force(
                    self.added_mass,
                    self.gas_acceleration,
                    grain_acceleration,
                )
        } else {
            DVec2::ZERO
        }
    }

    /// The grain's acceleration over the open kick (m/s²): the velocity
    /// change since the kick opened over its length (0 when none is open).
    /// The added-mass force uses it one kick late (explicit), which is stable
    /// while m_a < m_p (checked when the slots are frozen).
    #[inline]
    fn grain_acceleration(&self, v: DVec2) -> DVec2 {
        if self.kick > 0.0 && self.added_mass > 0.0 {
            (v - self.velocity_before) / self.kick
        } else {
            DVec2::ZERO
        }
    }
}

/// The force hook: close each slot's open kick with the velocity seen now,
/// evaluate the gas force, add it to `force` and open a kick of `kick` s.
pub(super) fn apply(
    slots: &mut [Slot],
    velocity: &[DVec2],
    force: &mut [DVec2],
    kick: f64,
) -> Result<()> {
    if slots.len() != velocity.len() || force.len() != velocity.len() {
        return Err(Error::Run(format!(
            "gas coupling: {} slots for {} grains and {} force entries",
            slots.len(),
            velocity.len(),
            force.len()
        )));
    }
    let bad = slots
        .par_chunks_mut(CHUNK)
        .zip(velocity.par_chunks(CHUNK))
        .zip(force.par_chunks_mut(CHUNK))
        .enumerate()
        .map(|(c, ((s, v), f))| {
            let mut bad = None;
            for (k, ((s, &v), f)) in s.iter_mut().zip(v).zip(f.iter_mut()).enumerate() {
                let a = s.grain_acceleration(v);
                s.close(v);
                let g = s.gas_force(v, a);
                if !g.is_finite() && bad.is_none() {
                    bad = Some(c * CHUNK + k);
                }
                *f += g;
                s.force = g;
                s.force_pg = if s.on_grid {
                    s.pressure_force
                } else {
                    DVec2::ZERO
                };
                s.velocity_before = v;
                s.kick = kick;
            }
            bad
        })
        .reduce(|| None, |a, b| a.or(b));
    match bad {
        Some(k) => Err(Error::Run(format!(
            "non-finite gas force on the grain in slot {k} (velocity {:?} m/s)",
            velocity[k]
        ))),
        None => Ok(()),
    }
}

/// After a synchronisation: close the open kicks with the synchronised
/// velocities (the kick of the synchronisation pass itself).
pub(super) fn close_open_kicks(slots: &mut [Slot], velocity: &[DVec2]) {
    slots
        .par_chunks_mut(CHUNK)
        .zip(velocity.par_chunks(CHUNK))
        .for_each(|(s, v)| {
            for (s, &v) in s.iter_mut().zip(v) {
                s.close(v);
            }
        });
}

/// Before stepping from a synchronised state: the first step repeats the
/// stored force for dt/2 without calling the hook; open that kick.
pub(super) fn open_half_kicks(slots: &mut [Slot], velocity: &[DVec2], dt: f64) {
    slots
        .par_chunks_mut(CHUNK)
        .zip(velocity.par_chunks(CHUNK))
        .for_each(|(s, v)| {
            for (s, &v) in s.iter_mut().zip(v) {
                s.velocity_before = v;
                s.kick = 0.5 * dt;
            }
        });
}
