//! Loading modes: how the blast acts on the grains.
//!
//! * [`CuspLoading`] (`loading = "force"`, docs/model.md "Cusp loading and exposure"): the paper's
//!   constant-force cusp loading. Every grain the cavity gas reaches (see
//!   [`crate::exposure`]) gets `F_i = Δp0(t) · π r_i² · (x_i − c)/|x_i − c|`:
//!   the overpressure times the grain's cross-section, along the local radial
//!   direction from the ring centre `c`. Exposure is recomputed every
//!   `exposure_interval` force evaluations (DEM steps) as the inner surface
//!   deforms; in between the exposed set is frozen (the surface moves by a
//!   small fraction of a grain in 100 steps).
//!   With `exposure.force = "net-pressure"` an exposed grain gets instead
//!   the pressure on the wetted part of its perimeter,
//!   `F_i = Δp0(t) · (π r_i²/2) · ∫_wetted (−n) dθ`, the integral frozen
//!   between exposure updates like the exposed set ([`ExposureForce`]).
//! * The switch between this and the gas coupling is [`crate::LoadingMode`]
//!   (`crate::mode`).
//!
//! The DEM engine may reorder its particle arrays (spatial sort), so every
//! per-grain state here is keyed by the grain's stable id.

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::exposure::{ExposureDetector, ExposureForce, ExposureParams, ExposureReport};
use crate::pressure_history::OverpressureHistory;

mod state;
pub use state::CuspLoadingState;

/// Default number of DEM steps between exposure recomputations.
pub const DEFAULT_EXPOSURE_INTERVAL: u64 = 100;

fn default_exposure_interval() -> u64 {
    DEFAULT_EXPOSURE_INTERVAL
}

/// Parameters of the cusp loading.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CuspLoadingParams {
    /// Ring centre `c` (m), `[x, y]`; the radial direction is taken from it.
    pub centre: [f64; 2],
    /// Overpressure history `Δp0(t)`.
    pub pressure: OverpressureHistory,
    /// Force evaluations (DEM steps) between exposure recomputations, ≥ 1.
    #[serde(default = "default_exposure_interval")]
    pub exposure_interval: u64,
    /// Exposure model parameters.
    #[serde(default)]
    pub exposure: ExposureParams,
}

impl CuspLoadingParams {
    /// Parameters with the default exposure model and interval.
    pub fn new(centre: DVec2, pressure: OverpressureHistory) -> Self {
        Self {
            centre: centre.to_array(),
            pressure,
            exposure_interval: DEFAULT_EXPOSURE_INTERVAL,
            exposure: ExposureParams::default(),
        }
    }

    /// Checks every field against its allowed range.
    pub fn validate(&self) -> Result<()> {
        if !DVec2::from(self.centre).is_finite() {
            return Err(Error::Invalid(format!(
                "loading.centre = {:?} m: must be finite",
                self.centre
            )));
        }
        if self.exposure_interval == 0 {
            return Err(Error::Invalid(
                "loading.exposure_interval = 0: must be >= 1 (DEM steps)".into(),
            ));
        }
        self.pressure.validate()?;
        self.exposure.validate()
    }
}

/// A loaded grain and what the work bookkeeping needs of its last step.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
struct ActiveGrain {
    /// Storage index at the last evaluation.
    index: usize,
    id: u32,
    /// Position at the last evaluation (m); NaN when unknown.
    last_position: DVec2,
    /// Force applied at the last evaluation (N).
    last_force: DVec2,
}

/// The paper's cusp loading: radial forces `Δp0(t)·π r²` on exposed grains.
#[derive(Clone, Debug)]
pub struct CuspLoading {
    params: CuspLoadingParams,
    centre: DVec2,
    detector: ExposureDetector,
    /// Exposure flag per stable id.
    exposed_by_id: Vec<bool>,
    /// Scratch: exposure flag per storage index from the detector.
    exposed_scratch: Vec<bool>,
    /// Net-pressure reading: the wetted-perimeter integral `∫_wetted (−n) dθ`
    /// (dimensionless) per stable id at the last detection; empty in the
    /// paper's reading, which does not need it.
    wet_by_id: Vec<DVec2>,
    /// Scratch: the same per storage index from the detector.
    wet_scratch: Vec<DVec2>,
    /// Time (s) of the first evaluation that found the ring breached.
    breach_time: Option<f64>,
    last_report: ExposureReport,
    evaluations: u64,
    recomputations: u64,
    /// Grains that are loaded, or were at the last evaluation; the force
    /// loop runs over these only, so a step costs O(exposed), not O(n).
    active: Vec<ActiveGrain>,
    /// Ids in storage order at the last evaluation: when they differ the
    /// engine has reordered (or changed) its grains.
    stored_ids: Vec<u32>,
    /// Scratch map from stable id to a slot (storage index or list entry).
    slot_of_id: Vec<u32>,
    /// Positions (m) by stable id taken one evaluation before a scheduled
    /// exposure update, so newly exposed grains get their first step's work
    /// booked; NaN where unknown.
    snapshot_by_id: Vec<DVec2>,
    /// Evaluation at which `snapshot_by_id` was taken.
    snapshot_evaluation: Option<u64>,
    /// Work done on the grains (J), cumulative.
    work: f64,
    /// Radial impulse Σ F·r̂ dt of the evaluations so far (N s), each
    /// evaluation counted over the dt it acts (dt/2 for the first).
    impulse_radial: f64,
    /// Half the radial impulse of the last evaluation when it was a
    /// synchronisation (its second half acts only if stepping goes on).
    impulse_pending: f64,
    /// First error met while recomputing exposure inside the force hook.
    error: Option<Error>,
    /// The engine's storage layout at the last force hook call
    /// ([`dem::ForcePass::layout`]): while it stays, `stored_ids` is known
    /// to match without comparing (not checkpointed: the first call after a
    /// restore compares once).
    layout_seen: Option<u64>,
}

impl CuspLoading {
    /// Validates the parameters and detects the initial exposure of the
    /// packing (`positions`, `radii` in m; `ids` the grains' stable ids,
    /// the per-id tables are sized to the largest id).
    pub fn new(
        params: CuspLoadingParams,
        positions: &[DVec2],
        radii: &[f64],
        ids: &[u32],
    ) -> Result<Self> {
        params.validate()?;
        let mut loading = Self {
            centre: DVec2::from(params.centre),
            detector: ExposureDetector::new(params.exposure.clone())?,
            params,
            exposed_by_id: Vec::new(),
            exposed_scratch: Vec::new(),
            wet_by_id: Vec::new(),
            wet_scratch: Vec::new(),
            breach_time: None,
            last_report: ExposureReport::default(),
            evaluations: 0,
            recomputations: 0,
            active: Vec::new(),
            stored_ids: Vec::new(),
            slot_of_id: Vec::new(),
            snapshot_by_id: Vec::new(),
            snapshot_evaluation: None,
            work: 0.0,
            impulse_radial: 0.0,
            impulse_pending: 0.0,
            error: None,
            layout_seen: None,
        };
        loading.recompute_exposure(positions, radii, ids)?;
        Ok(loading)
    }

    /// The parameters in use.
    pub fn params(&self) -> &CuspLoadingParams {
        &self.params
    }

    /// Recomputes the exposed set now from the given state.
    pub fn recompute_exposure(
        &mut self,
        positions: &[DVec2],
        radii: &[f64],
        ids: &[u32],
    ) -> Result<&ExposureReport> {
        if ids.len() != positions.len() {
            return Err(Error::Invalid(format!(
                "cusp loading: {} ids for {} grains; one id per grain is required",
                ids.len(),
                positions.len()
            )));
        }
        let net = self.params.exposure.force == ExposureForce::NetPressure;
        let report = if net {
            self.detector.detect_wetted(
                positions,
                radii,
                self.centre,
                &mut self.exposed_scratch,
                &mut self.wet_scratch,
            )?
        } else {
            self.detector
                .detect(positions, radii, self.centre, &mut self.exposed_scratch)?
        };
        let table_len = ids.iter().map(|&id| id as usize + 1).max().unwrap_or(0);
        self.exposed_by_id.clear();
        self.exposed_by_id.resize(table_len, false);
        for (&id, &e) in ids.iter().zip(&self.exposed_scratch) {
            self.exposed_by_id[id as usize] = e;
        }
        if net {
            self.wet_by_id.clear();
            self.wet_by_id.resize(table_len, DVec2::ZERO);
            for (&id, &w) in ids.iter().zip(&self.wet_scratch) {
                self.wet_by_id[id as usize] = w;
            }
        }
        self.rebuild_active(ids, table_len);
        self.last_report = report;
        self.recomputations += 1;
        Ok(&self.last_report)
    }

    /// Whether the grain with stable id `id` is exposed.
    pub fn is_exposed(&self, id: u32) -> bool {
        self.exposed_by_id
            .get(id as usize)
            .copied()
            .unwrap_or(false)
    }

    /// Exposure flags indexed by stable id.
    pub fn exposed_by_id(&self) -> &[bool] {
        &self.exposed_by_id
    }

    /// The wetted-perimeter integral `∫_wetted (−n) dθ` (dimensionless) of
    /// the grain with stable id `id` at the last detection, in the
    /// net-pressure reading; `None` in the paper's reading.
    pub fn wetted_integral(&self, id: u32) -> Option<DVec2> {
        self.wet_by_id.get(id as usize).copied()
    }

    /// Time (s) of the first force evaluation at which the last detection
    /// had found the ring breached (the flood reached the packing's convex
    /// hull); `None` while it never was.
    pub fn breach_time(&self) -> Option<f64> {
        self.breach_time
    }

    /// Report of the last exposure detection (counts, band, breach).
    pub fn last_report(&self) -> &ExposureReport {
        &self.last_report
    }

    /// Number of exposure detections so far (the initial one included).
    pub fn recomputations(&self) -> u64 {
        self.recomputations
    }

    /// Work done by the loading on the grains since the start (J), booked
    /// per step with the trapezoidal rule `½(F_old + F_new)·(x_new − x_old)`,
    /// which is exact for a force constant over the step (the paper's load
    /// between exposure updates).
    pub fn work(&self) -> f64 {
        self.work
    }

    /// Radial impulse delivered to the grains up to the current time (N s),
    /// `∫ Σ F·r̂ dt` with each force acting over the interval the
    /// velocity-Verlet kicks give it (see `dem::PassKind`); exact for the
    /// piecewise-constant cusp load. Counted by the DEM force hook only.
    pub fn impulse_radial(&self) -> f64 {
        self.impulse_radial - self.impulse_pending
    }

    /// Takes the first error met while recomputing exposure inside the
    /// force hook (the hook cannot return it); the previous exposed set was
    /// kept when it happened. The driver should check this after each step.
    pub fn take_error(&mut self) -> Option<Error> {
        self.error.take()
    }

    /// The force hook on plain slices: adds the cusp loading at time `t` (s)
    /// for the grains at `positions` (m) with `radii` (m) and stable `ids`
    /// to `force` (N). Counts one evaluation; recomputes the exposure first
    /// when `exposure_interval` evaluations have passed since the last one,
    /// or when the set of grains changed; returns the sum of the radial
    /// force components Σ F·r̂ (N). Between updates a call costs
    /// O(exposed grains) plus one comparison of the id array (to follow the
    /// engine's reorderings); mismatched slice lengths are kept as an error
    /// for [`CuspLoading::take_error`] and add no force.
    pub fn apply_forces(
        &mut self,
        time: f64,
        positions: &[DVec2],
        radii: &[f64],
        ids: &[u32],
        force: &mut [DVec2],
    ) -> f64 {
        if force.len() != positions.len() {
            self.error.get_or_insert(Error::Invalid(format!(
                "cusp loading: {} positions and {} force slots; all must match",
                positions.len(),
                force.len()
            )));
            return 0.0;
        }
        self.load(time, positions, radii, ids, false, |k, f| force[k] += f)
    }

    /// The body of [`CuspLoading::apply_forces`], handing each loaded grain's
    /// force to `add(storage index, F)`; `same_layout` says the storage order
    /// is known to be the last call's (the comparison of `ids` is skipped).
    fn load(
        &mut self,
        time: f64,
        positions: &[DVec2],
        radii: &[f64],
        ids: &[u32],
        same_layout: bool,
        mut add: impl FnMut(usize, DVec2),
    ) -> f64 {
        let n = positions.len();
        if radii.len() != n || ids.len() != n {
            self.error.get_or_insert(Error::Invalid(format!(
                "cusp loading: {n} positions, {} radii and {} ids; all must match",
                radii.len(),
                ids.len(),
            )));
            return 0.0;
        }
        let evaluation = self.evaluations;
        self.evaluations += 1;
        let mut grains_changed = false;
        if !(same_layout && ids.len() == self.stored_ids.len()) && ids != self.stored_ids.as_slice()
        {
            grains_changed = n != self.stored_ids.len()
                || ids
                    .iter()
                    .any(|&id| id as usize >= self.exposed_by_id.len());
            self.follow_reorder(ids);
        }
        let interval = self.params.exposure_interval;
        let due = evaluation > 0 && evaluation.is_multiple_of(interval);
        if due || grains_changed {
            if let Err(e) = self.recompute_exposure(positions, radii, ids) {
                self.error.get_or_insert(e);
            }
        }

        if self.breach_time.is_none() && self.last_report.breached {
            self.breach_time = Some(time);
        }

        let dp = self.params.pressure.overpressure(time);
        let reading = self.params.exposure.force;
        // Sequential over the loaded grains in a fixed order: same bits for
        // any thread count.
        let mut work = 0.0;
        let mut radial = 0.0;
        for a in self.active.iter_mut() {
            let k = a.index;
            let exposed = self.exposed_by_id.get(a.id as usize) == Some(&true);
            let f = match (exposed, reading) {
                (false, _) => DVec2::ZERO,
                (true, ExposureForce::Paper) => cusp_force(self.centre, dp, positions[k], radii[k]),
                (true, ExposureForce::NetPressure) => {
                    let wet = self.wet_by_id.get(a.id as usize).copied();
                    net_pressure_force(dp, radii[k], wet.unwrap_or(DVec2::ZERO))
                }
            };
            add(k, f);
            radial += match reading {
                // The paper's force is radial: its length is F·r̂.
                ExposureForce::Paper => f.length(),
                ExposureForce::NetPressure => {
                    f.dot((positions[k] - self.centre).normalize_or_zero())
                }
            };
            if a.last_position.is_finite() {
                work += 0.5 * (a.last_force + f).dot(positions[k] - a.last_position);
            }
            a.last_position = positions[k];
            a.last_force = f;
        }
        self.work += work;
        // Grains unloaded by the last update have had their final step booked.
        let exposed_by_id = &self.exposed_by_id;
        self.active
            .retain(|a| exposed_by_id.get(a.id as usize) == Some(&true));

        // The next evaluation updates the exposure: remember where every
        // grain is now, for the first-step work of newly exposed ones.
        if (evaluation + 1).is_multiple_of(interval) {
            let len = self.exposed_by_id.len();
            // Ids are distinct, so n ids below a table of n cover it whole and
            // every slot is written below: the NaN fill (a pass over 16 MB at
            // 10⁶ grains every `interval` steps) is needed only for gaps.
            if ids.len() != len || self.snapshot_by_id.len() != len {
                self.snapshot_by_id.clear();
                self.snapshot_by_id.resize(len, DVec2::NAN);
            }
            for (&id, &x) in ids.iter().zip(positions) {
                if let Some(slot) = self.snapshot_by_id.get_mut(id as usize) {
                    *slot = x;
                }
            }
            self.snapshot_evaluation = Some(evaluation);
        }
        radial
    }

    /// Rebuilds the loaded-grain list for the grains `ids` (storage order)
    /// from the new exposure flags: keeps the bookkeeping of grains already
    /// listed, adds the newly exposed ones (with their snapshot position when
    /// it was taken at the previous evaluation), and keeps for one more step
    /// the grains that lost their exposure but still carry last step's force.
    fn rebuild_active(&mut self, ids: &[u32], table_len: usize) {
        let old = std::mem::take(&mut self.active);
        self.slot_of_id.clear();
        self.slot_of_id.resize(table_len, u32::MAX);
        for (j, a) in old.iter().enumerate() {
            if let Some(slot) = self.slot_of_id.get_mut(a.id as usize) {
                *slot = j as u32;
            }
        }
        // Fresh: taken at the evaluation just before the current one (inside
        // `apply_forces` the counter already includes the current one).
        let snapshot_fresh = self.snapshot_evaluation.map(|e| e + 2) == Some(self.evaluations);
        for (k, &id) in ids.iter().enumerate() {
            let j = self.slot_of_id[id as usize];
            let previous = (j != u32::MAX).then(|| old[j as usize]);
            let exposed = self.exposed_by_id[id as usize];
            let carries_force = previous.is_some_and(|a| a.last_force != DVec2::ZERO);
            if !(exposed || carries_force) {
                continue;
            }
            let entry = match previous {
                Some(a) => ActiveGrain { index: k, ..a },
                None => ActiveGrain {
                    index: k,
                    id,
                    last_position: if snapshot_fresh {
                        self.snapshot_by_id
                            .get(id as usize)
                            .copied()
                            .unwrap_or(DVec2::NAN)
                    } else {
                        DVec2::NAN
                    },
                    last_force: DVec2::ZERO,
                },
            };
            self.active.push(entry);
        }
        self.stored_ids.clear();
        self.stored_ids.extend_from_slice(ids);
    }

    /// Follows a reordering (or change) of the engine's arrays: moves every
    /// listed grain to its new storage index, drops grains that are gone.
    fn follow_reorder(&mut self, ids: &[u32]) {
        let len = ids.iter().map(|&id| id as usize + 1).max().unwrap_or(0);
        self.slot_of_id.clear();
        self.slot_of_id.resize(len, u32::MAX);
        for (k, &id) in ids.iter().enumerate() {
            self.slot_of_id[id as usize] = k as u32;
        }
        let slot_of_id = &self.slot_of_id;
        self.active
            .retain_mut(|a| match slot_of_id.get(a.id as usize) {
                Some(&k) if k != u32::MAX => {
                    a.index = k as usize;
                    true
                }
                _ => false,
            });
        self.stored_ids.clear();
        self.stored_ids.extend_from_slice(ids);
    }
}

/// Net radial force of the cusp loading on a grain at `position` (m) of
/// radius `radius` (m): `Δp0·π r²` (N) along `(x − c)/|x − c|`, zero at the
/// centre itself, where the direction is undefined.
#[inline]
fn cusp_force(centre: DVec2, overpressure: f64, position: DVec2, radius: f64) -> DVec2 {
    let radial = (position - centre).normalize_or_zero();
    radial * (overpressure * std::f64::consts::PI * radius * radius)
}

/// Force of the net-pressure reading on a grain of radius `radius` (m)
/// whose wetted perimeter integrates to `wet = ∫_wetted (−n) dθ`
/// (dimensionless, [`ExposureDetector::detect_wetted`]):
/// `Δp0 · (π r²/2) · wet` (N). The pressure on a wetted arc of a disc of
/// height h is `Δp0 · r h · ∫ (−n) dθ`; the paper's cross-section `π r²`
/// in place of the `2 r h` of a half-wetted disc makes the half-wetted
/// grain get exactly the paper's `Δp0·π r²`, so the two readings differ
/// only where the wetted part is not half the perimeter.
#[inline]
fn net_pressure_force(overpressure: f64, radius: f64, wet: DVec2) -> DVec2 {
    wet * (overpressure * 0.5 * std::f64::consts::PI * radius * radius)
}

/// The DEM force hook: called by `dem::System::step_with` once per force
/// pass at the new positions, with `force` zeroed.
impl dem::ExternalForces for CuspLoading {
    fn apply(
        &mut self,
        pass: &dem::ForcePass,
        particles: &dem::ParticleSet,
        force: &mut dem::ForceSlots<'_>,
    ) {
        let same_layout = self.layout_seen == Some(pass.layout);
        self.layout_seen = Some(pass.layout);
        let radial = self.load(
            pass.time,
            &particles.position,
            &particles.radius,
            &particles.id,
            same_layout,
            |k, f| force.add(k, f),
        );
        // The force of an evaluation acts over [t − dt/2, t + dt/2] (the
        // first one over [t, t + dt/2]); the half after a synchronisation
        // (or the first evaluation) counts once stepping goes on.
        self.impulse_pending = 0.0;
        match pass.kind {
            dem::PassKind::Fresh => {
                self.impulse_radial += radial * 0.5 * pass.dt;
                self.impulse_pending = radial * 0.5 * pass.dt;
            }
            dem::PassKind::Step => self.impulse_radial += radial * pass.dt,
            dem::PassKind::Synchronize => {
                self.impulse_radial += radial * pass.dt;
                self.impulse_pending = radial * 0.5 * pass.dt;
            }
        }
    }
}

#[cfg(test)]
mod exposure_net_pressure;
#[cfg(test)]
mod tests;
