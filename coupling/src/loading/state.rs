//! The cusp loading's run state, for run checkpoints.
//!
//! Everything that changes while a run steps, bit for bit; not the
//! parameters (they come from the case, which a checkpoint is only resumed
//! with when it is the same) nor the detector's scratch buffers (cleared
//! before every use).

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::{ActiveGrain, CuspLoading};
use crate::error::{Error, Result};
use crate::exposure::{ExposureForce, ExposureReport};

/// The state of a [`CuspLoading`] between two DEM steps (see the module docs).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CuspLoadingState {
    /// Depth of the last exposed set (m), which sizes the next band.
    last_depth: Option<f64>,
    exposed_by_id: Vec<bool>,
    /// Wetted-perimeter integrals by id (net-pressure reading; else empty).
    wet_by_id: Vec<DVec2>,
    /// Time (s) the ring was first found breached.
    breach_time: Option<f64>,
    last_report: ExposureReport,
    evaluations: u64,
    recomputations: u64,
    active: Vec<ActiveGrain>,
    stored_ids: Vec<u32>,
    slot_of_id: Vec<u32>,
    /// Positions by id (m), NaN where unknown.
    snapshot_by_id: Vec<DVec2>,
    snapshot_evaluation: Option<u64>,
    /// Work (J) and radial impulses (N s) so far.
    work: f64,
    impulse_radial: f64,
    impulse_pending: f64,
}

impl CuspLoading {
    /// The run state now. Refused while an error of the force hook waits to
    /// be reported (a checkpoint is taken between steps, after it was).
    pub fn state(&self) -> Result<CuspLoadingState> {
        if let Some(e) = &self.error {
            return Err(Error::Run(format!("cusp loading checkpoint: {e}")));
        }
        Ok(CuspLoadingState {
            last_depth: self.detector.last_depth(),
            exposed_by_id: self.exposed_by_id.clone(),
            wet_by_id: self.wet_by_id.clone(),
            breach_time: self.breach_time,
            last_report: self.last_report.clone(),
            evaluations: self.evaluations,
            recomputations: self.recomputations,
            active: self.active.clone(),
            stored_ids: self.stored_ids.clone(),
            slot_of_id: self.slot_of_id.clone(),
            snapshot_by_id: self.snapshot_by_id.clone(),
            snapshot_evaluation: self.snapshot_evaluation,
            work: self.work,
            impulse_radial: self.impulse_radial,
            impulse_pending: self.impulse_pending,
        })
    }

    /// Continue from `state` (taken by [`Self::state`] of a loading built
    /// with the same parameters on the same packing). Refuses a state of
    /// another number of grains.
    pub fn restore(&mut self, state: CuspLoadingState) -> Result<()> {
        if state.exposed_by_id.len() != self.exposed_by_id.len() {
            return Err(Error::Invalid(format!(
                "cusp loading checkpoint: {} grains, this loading has {}",
                state.exposed_by_id.len(),
                self.exposed_by_id.len()
            )));
        }
        let net = self.params.exposure.force == ExposureForce::NetPressure;
        let wet_len = if net { state.exposed_by_id.len() } else { 0 };
        if state.wet_by_id.len() != wet_len {
            return Err(Error::Invalid(format!(
                "cusp loading checkpoint: {} wetted-perimeter entries, {wet_len} expected for \
                 loading.exposure.force = \"{}\"",
                state.wet_by_id.len(),
                if net { "net-pressure" } else { "paper" }
            )));
        }
        self.detector.set_last_depth(state.last_depth);
        self.exposed_by_id = state.exposed_by_id;
        self.wet_by_id = state.wet_by_id;
        self.breach_time = state.breach_time;
        self.last_report = state.last_report;
        self.evaluations = state.evaluations;
        self.recomputations = state.recomputations;
        self.active = state.active;
        self.stored_ids = state.stored_ids;
        self.slot_of_id = state.slot_of_id;
        self.snapshot_by_id = state.snapshot_by_id;
        self.snapshot_evaluation = state.snapshot_evaluation;
        self.work = state.work;
        self.impulse_radial = state.impulse_radial;
        self.impulse_pending = state.impulse_pending;
        self.error = None;
        self.layout_seen = None;
        Ok(())
    }
}
