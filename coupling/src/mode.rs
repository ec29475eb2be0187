//! The loading-mode switch: how the blast acts on the grains, and who drives
//! time.
//!
//! A run loop asks the mode to [`LoadingMode::advance`] the DEM system by at
//! most a number of steps; the mode takes whole DEM steps up to its next
//! *coupling boundary* and returns how many it took:
//!
//! * `Force` (the paper's cusp loading, [`crate::CuspLoading`]): every DEM
//!   step is a boundary; the loading adds its forces inside the DEM force
//!   pass.
//! * `Gas` (`"coupled"` and `"one-way"`, [`crate::GasCoupling`]): one gas step
//!   outside, the DEM subcycles inside it with the gas frozen, the exchange
//!   booked exactly over the subcycles and handed to the gas at the boundary.
//!
//! Samples and snapshots are taken at boundaries only (the run loop never
//! asks for more steps than remain to its next sample). Each mode owns its
//! time-series columns, its per-grain snapshot flags and its summary fields,
//! so the run loop does not know which mode runs.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::gas_coupling::{GasCoupling, GasCouplingState, GasSummary};
use crate::loading::{CuspLoading, CuspLoadingState};

/// The loading modes; statically dispatched in the DEM step.
// One value per run: the size of the inline force variant does not matter,
// and boxing it would put a pointer chase in the force mode's hook.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
pub enum LoadingMode {
    /// The paper's cusp loading (`loading.mode = "force"`).
    Force(CuspLoading),
    /// The gas solver coupled to the grains (`"coupled"`: both ways;
    /// `"one-way"`: the gas acts on the grains, the grains act on the gas
    /// only through the volume fraction α).
    Gas(Box<GasCoupling>),
}

/// The run state of a loading mode at a coupling boundary, for run
/// checkpoints ([`LoadingMode::state`], [`LoadingMode::restore`]).
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum LoadingState {
    /// Force mode: the exposure and the work and impulse books.
    Force(CuspLoadingState),
    /// Gas modes: the gas solver, the ledger and the books.
    Gas(Box<GasCouplingState>),
}

/// Summary fields a mode adds to the run's `summary.json` (flattened).
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum ModeSummary {
    /// Force mode.
    Force {
        /// Exposure detections so far (the initial one included).
        exposure_recomputations: u64,
        /// Work done by the cusp loading on the grains (J).
        loading_work_j: f64,
        /// Radial impulse delivered to the grains, ∫ Σ F·r̂ dt (N s).
        impulse_radial_ns: f64,
        /// Time (s) at which the exposure flood first reached the packing's
        /// convex hull (the ring vented); null while it never did.
        breach_time_s: Option<f64>,
    },
    /// Gas modes.
    Gas(Box<GasSummary>),
}

/// Time-series columns of the force mode (name, unit).
const FORCE_COLUMNS: &[(&str, &str)] = &[
    ("exposed_count", "1"),
    ("overpressure", "Pa"),
    ("impulse_radial", "N s"),
];

impl LoadingMode {
    /// The mode's name as written in the case file.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Force(_) => "force",
            Self::Gas(g) => g.mode_name(),
        }
    }

    /// Advance `system` by whole DEM steps, at least one and at most
    /// `max_steps` (≥ 1), up to the mode's next coupling boundary; returns
    /// the steps taken. An error says at which step and why; the state is
    /// then the one reached.
    pub fn advance(&mut self, system: &mut dem::System, max_steps: u64) -> Result<u64> {
        if max_steps == 0 {
            return Err(Error::Invalid(
                "advance: max_steps = 0; at least one step must be allowed".into(),
            ));
        }
        match self {
            Self::Force(cusp) => {
                system
                    .step_with(cusp)
                    .map_err(|e| Error::Run(format!("DEM step {}: {e}", system.steps())))?;
                if let Some(e) = cusp.take_error() {
                    return Err(Error::Run(format!(
                        "loading at step {}: {e}",
                        system.steps()
                    )));
                }
                Ok(1)
            }
            Self::Gas(g) => g.advance(system, max_steps),
        }
    }

    /// Bring the DEM velocities to the positions' time level (for a sample).
    pub fn synchronize(&mut self, system: &mut dem::System) -> Result<()> {
        match self {
            Self::Force(cusp) => system
                .synchronize_with(cusp)
                .map_err(|e| Error::Run(e.to_string())),
            Self::Gas(g) => g.synchronize(system),
        }
    }

    /// The mode's time-series columns (name, unit), appended after the run
    /// loop's own.
    pub fn series_columns(&self) -> &'static [(&'static str, &'static str)] {
        match self {
            Self::Force(_) => FORCE_COLUMNS,
            Self::Gas(g) => g.series_columns(),
        }
    }

    /// Values of [`Self::series_columns`] at time `t` (s), appended to `out`.
    pub fn series_values(&self, t: f64, out: &mut Vec<f64>) {
        match self {
            Self::Force(cusp) => {
                out.push(cusp.last_report().exposed_count as f64);
                out.push(cusp.params().pressure.overpressure(t));
                out.push(cusp.impulse_radial());
            }
            Self::Gas(g) => g.series_values(out),
        }
    }

    /// Per-grain flags kept in snapshots, by stable id: the exposure of the
    /// force mode.
    pub fn exposed_by_id(&self) -> Option<&[bool]> {
        match self {
            Self::Force(cusp) => Some(cusp.exposed_by_id()),
            Self::Gas(_) => None,
        }
    }

    /// The gas coupling, in the gas modes.
    pub fn gas(&self) -> Option<&GasCoupling> {
        match self {
            Self::Force(_) => None,
            Self::Gas(g) => Some(g),
        }
    }

    /// The gas coupling, mutably (gas modes).
    pub fn gas_mut(&mut self) -> Option<&mut GasCoupling> {
        match self {
            Self::Force(_) => None,
            Self::Gas(g) => Some(g),
        }
    }

    /// The cusp loading, in the force mode.
    pub fn as_cusp(&self) -> Option<&CuspLoading> {
        match self {
            Self::Force(cusp) => Some(cusp),
            Self::Gas(_) => None,
        }
    }

    /// Work done on the grains by the loading (J), cumulative.
    pub fn work(&self) -> f64 {
        match self {
            Self::Force(cusp) => cusp.work(),
            Self::Gas(g) => g.work_on_grains(),
        }
    }

    /// The run state now (at a coupling boundary, e.g. after a sample).
    pub fn state(&self) -> Result<LoadingState> {
        Ok(match self {
            Self::Force(cusp) => LoadingState::Force(cusp.state()?),
            Self::Gas(g) => LoadingState::Gas(Box::new(g.state()?)),
        })
    }

    /// Continue from `state`, taken by [`Self::state`] of a mode built from
    /// the same case; a state of the other mode is refused.
    pub fn restore(&mut self, state: LoadingState) -> Result<()> {
        match (self, state) {
            (Self::Force(cusp), LoadingState::Force(s)) => cusp.restore(s),
            (Self::Gas(g), LoadingState::Gas(s)) => g.restore(*s),
            (me, s) => Err(Error::Invalid(format!(
                "checkpoint of the {} mode, this run is in the {} mode",
                match s {
                    LoadingState::Force(_) => "force",
                    LoadingState::Gas(_) => "gas",
                },
                me.name()
            ))),
        }
    }

    /// The summary fields of the mode.
    pub fn summary(&self) -> ModeSummary {
        match self {
            Self::Force(cusp) => ModeSummary::Force {
                exposure_recomputations: cusp.recomputations(),
                loading_work_j: cusp.work(),
                impulse_radial_ns: cusp.impulse_radial(),
                breach_time_s: cusp.breach_time(),
            },
            Self::Gas(g) => ModeSummary::Gas(Box::new(g.summary())),
        }
    }
}

impl dem::ExternalForces for LoadingMode {
    fn apply(
        &mut self,
        pass: &dem::ForcePass,
        particles: &dem::ParticleSet,
        force: &mut dem::ForceSlots<'_>,
    ) {
        match self {
            Self::Force(cusp) => dem::ExternalForces::apply(cusp, pass, particles, force),
            Self::Gas(g) => dem::ExternalForces::apply(g.as_mut(), pass, particles, force),
        }
    }
}
