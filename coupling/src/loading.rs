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
//! * The switch between this and the gas coupling is [`crate::LoadingMode`]
//!   (`crate::mode`).
//!
//! The DEM engine may reorder its particle arrays (spatial sort), so every
//! per-grain state here is keyed by the grain's stable id.

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::exposure::{ExposureDetector, ExposureParams, ExposureReport};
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
        let report =
            self.detector
                .detect(positions, radii, self.centre, &mut self.exposed_scratch)?;
        let table_len = ids.iter().map(|&id| id as usize + 1).max().unwrap_or(0);
        self.exposed_by_id.clear();
        self.exposed_by_id.resize(table_len, false);
        for (&id, &e) in ids.iter().zip(&self.exposed_scratch) {
            self.exposed_by_id[id as usize] = e;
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
        let n = positions.len();
        if radii.len() != n || ids.len() != n || force.len() != n {
            self.error.get_or_insert(Error::Invalid(format!(
                "cusp loading: {n} positions, {} radii, {} ids and {} force slots; all must match",
                radii.len(),
                ids.len(),
                force.len()
            )));
            return 0.0;
        }
        let evaluation = self.evaluations;
        self.evaluations += 1;
        let mut grains_changed = false;
        if ids != self.stored_ids.as_slice() {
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

        let dp = self.params.pressure.overpressure(time);
        // Sequential over the loaded grains in a fixed order: same bits for
        // any thread count.
        let mut work = 0.0;
        let mut radial = 0.0;
        for a in self.active.iter_mut() {
            let k = a.index;
            let exposed = self.exposed_by_id.get(a.id as usize) == Some(&true);
            let f = if exposed {
                cusp_force(self.centre, dp, positions[k], radii[k])
            } else {
                DVec2::ZERO
            };
            force[k] += f;
            radial += f.length();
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
            self.snapshot_by_id.clear();
            self.snapshot_by_id.resize(len, DVec2::NAN);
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

/// The DEM force hook: called by `dem::System::step_with` once per force
/// pass at the new positions, with `force` zeroed.
impl dem::ExternalForces for CuspLoading {
    fn apply(&mut self, pass: &dem::ForcePass, particles: &dem::ParticleSet, force: &mut [DVec2]) {
        let radial = self.apply_forces(
            pass.time,
            &particles.position,
            &particles.radius,
            &particles.id,
            force,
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
mod tests {
    use super::*;
    use crate::test_support::*;
    use std::f64::consts::PI;

    fn ring_loading(ring: &HexRing, interval: u64, dp: f64) -> CuspLoading {
        let mut params =
            CuspLoadingParams::new(ring.centre, OverpressureHistory::step(dp).unwrap());
        params.exposure_interval = interval;
        params.exposure.reference_diameter = Some(SPACING);
        let ids: Vec<u32> = (0..ring.positions.len() as u32).collect();
        CuspLoading::new(params, &ring.positions, &ring.radii, &ids).unwrap()
    }

    #[test]
    fn exposed_grains_get_overpressure_times_cross_section_radially() {
        let ring = HexRing::new(20.3, 26.0, DVec2::new(0.01, 0.02), 1, 0.1);
        let dp = 4.2e5;
        let mut loading = ring_loading(&ring, 100, dp);
        let n = ring.positions.len();
        let ids: Vec<u32> = (0..n as u32).collect();
        let mut force = vec![DVec2::ZERO; n];
        loading.apply_forces(0.0, &ring.positions, &ring.radii, &ids, &mut force);
        let expected = ring.lattice_exposed(|s| ring.in_cavity(s));
        for k in 0..n {
            if expected[k] {
                let magnitude = dp * PI * ring.radii[k] * ring.radii[k];
                // Δp0·πr² along a unit vector: a few ulps.
                assert!((force[k].length() - magnitude).abs() <= 1e-14 * magnitude);
                let radial = (ring.positions[k] - ring.centre).normalize();
                // The same unit vector, normalised twice: a few ulps.
                assert!(force[k].normalize().dot(radial) > 1.0 - 1e-14);
            } else {
                assert_eq!(force[k], DVec2::ZERO);
            }
        }
    }

    #[test]
    fn isotropic_ring_feels_no_net_force() {
        // Equal grains on a lattice ring centred on a site: six-fold symmetric,
        // so the radial loads cancel to round-off.
        let ring = HexRing::new(20.3, 26.0, DVec2::new(-0.003, 0.004), 2, 0.0);
        let mut loading = ring_loading(&ring, 100, 1e5);
        let n = ring.positions.len();
        let ids: Vec<u32> = (0..n as u32).collect();
        let mut force = vec![DVec2::ZERO; n];
        loading.apply_forces(0.0, &ring.positions, &ring.radii, &ids, &mut force);
        let net: DVec2 = force.iter().sum();
        let total: f64 = force.iter().map(|f| f.length()).sum();
        assert!(total > 0.0);
        // Round-off of a few hundred forces that cancel by symmetry.
        assert!(net.length() < 1e-12 * total, "{net} vs {total}");
    }

    /// Velocity-Verlet on free (non-contacting) grains driven by the hook.
    fn verlet(
        loading: &mut CuspLoading,
        x: &mut [DVec2],
        v: &mut [DVec2],
        radii: &[f64],
        ids: &[u32],
        dt: f64,
        steps: usize,
    ) {
        let mass: Vec<f64> = radii
            .iter()
            .map(|r| 4.0 / 3.0 * PI * r * r * r * 2700.0)
            .collect();
        let mut f = vec![DVec2::ZERO; x.len()];
        loading.apply_forces(0.0, x, radii, ids, &mut f);
        for step in 0..steps {
            for k in 0..x.len() {
                v[k] += 0.5 * dt * f[k] / mass[k];
                x[k] += dt * v[k];
            }
            f.iter_mut().for_each(|f| *f = DVec2::ZERO);
            loading.apply_forces((step + 1) as f64 * dt, x, radii, ids, &mut f);
            for k in 0..x.len() {
                v[k] += 0.5 * dt * f[k] / mass[k];
            }
        }
    }

    #[test]
    fn work_equals_kinetic_energy_and_momentum_equals_impulse() {
        let ring = HexRing::new(15.3, 19.0, DVec2::ZERO, 3, 0.1);
        let dp = 2e5;
        // Exposure frozen: the force on each grain is constant in time
        // (radial motion keeps its direction), for which Verlet is exact.
        let mut loading = ring_loading(&ring, u64::MAX, dp);
        let n = ring.positions.len();
        let ids: Vec<u32> = (0..n as u32).collect();
        let (mut x, mut v) = (ring.positions.clone(), vec![DVec2::ZERO; n]);
        let (dt, steps) = (1e-8, 500);
        verlet(&mut loading, &mut x, &mut v, &ring.radii, &ids, dt, steps);
        let mass: Vec<f64> = ring
            .radii
            .iter()
            .map(|r| 4.0 / 3.0 * PI * r * r * r * 2700.0)
            .collect();
        let kinetic: f64 = (0..n).map(|k| 0.5 * mass[k] * v[k].length_squared()).sum();
        assert!(kinetic > 0.0);
        // Verlet is exact for constant forces: round-off over 500 steps.
        assert!(
            (loading.work() - kinetic).abs() < 1e-12 * kinetic,
            "{} {kinetic}",
            loading.work()
        );
        let t = steps as f64 * dt;
        let impulse = OverpressureHistory::step(dp).unwrap().impulse(0.0, t);
        for k in 0..n {
            if loading.is_exposed(k as u32) {
                let expected = impulse * PI * ring.radii[k] * ring.radii[k];
                let p = mass[k] * v[k].length();
                // Constant force: the impulse is exact, round-off only.
                assert!((p - expected).abs() < 1e-12 * expected);
            } else {
                assert_eq!(v[k], DVec2::ZERO);
            }
        }
    }

    #[test]
    fn exposure_is_recomputed_every_interval_and_follows_the_surface() {
        let ring = HexRing::new(20.3, 26.0, DVec2::ZERO, 4, 0.0);
        let mut loading = ring_loading(&ring, 10, 1e5);
        let n = ring.positions.len();
        let ids: Vec<u32> = (0..n as u32).collect();
        // Carve a notch by moving its grains far into the cavity (they stay
        // in the list): the grains lining it become exposed at the next update.
        let notch = Notch::new(0.3, 20.3, 3.0, 2.0);
        let mut x = ring.positions.clone();
        for (k, &s) in ring.sites.iter().enumerate() {
            if notch.contains(s) {
                x[k] = ring.centre + s * 0.3;
            }
        }
        let mut f = vec![DVec2::ZERO; n];
        let before = loading.last_report().exposed_count;
        let initially: Vec<bool> = (0..n).map(|k| loading.is_exposed(k as u32)).collect();
        for step in 0..35 {
            loading.apply_forces(step as f64 * 1e-8, &x, &ring.radii, &ids, &mut f);
        }
        // Initial detection + updates at evaluations 10, 20, 30.
        assert_eq!(loading.recomputations(), 4);
        let after = loading.last_report().exposed_count;
        assert!(after > before, "{before} -> {after}");
        // Grains lining the notch deep inside were shadowed and are loaded now.
        let lining: Vec<usize> = (0..n)
            .filter(|&k| {
                let (along, across) = notch.along_across(ring.sites[k]);
                let wall = notch.half_width_at(along);
                along > 21.5 && across > wall && across < wall + 1.0
            })
            .collect();
        assert!(!lining.is_empty());
        for &k in &lining {
            assert!(!initially[k] && loading.is_exposed(k as u32), "grain {k}");
        }
    }

    #[test]
    fn forces_follow_ids_when_the_engine_reorders_its_arrays() {
        let ring = HexRing::new(15.3, 19.0, DVec2::ZERO, 5, 0.1);
        let n = ring.positions.len();
        let ids: Vec<u32> = (0..n as u32).collect();
        let mut a = ring_loading(&ring, 100, 3e5);
        let mut fa = vec![DVec2::ZERO; n];
        a.apply_forces(0.0, &ring.positions, &ring.radii, &ids, &mut fa);
        // Same grains stored in reversed order, after the first detection.
        let mut b = ring_loading(&ring, 100, 3e5);
        let rid: Vec<u32> = ids.iter().rev().copied().collect();
        let rx: Vec<DVec2> = ring.positions.iter().rev().copied().collect();
        let rr: Vec<f64> = ring.radii.iter().rev().copied().collect();
        let mut fb = vec![DVec2::ZERO; n];
        b.apply_forces(0.0, &rx, &rr, &rid, &mut fb);
        for k in 0..n {
            assert_eq!(fb[n - 1 - k], fa[k]);
        }
    }

    #[test]
    fn loaded_list_matches_a_per_grain_reference_through_updates_and_reorders() {
        // Reference: the force law and trapezoidal work evaluated over every
        // grain by id, using the exposure each call reports.
        let ring = HexRing::new(20.3, 26.0, DVec2::ZERO, 8, 0.1);
        let n = ring.positions.len();
        let mut loading = ring_loading(&ring, 10, 3e5);
        let notch = Notch::new(1.0, 20.3, 4.0, 2.5);
        let mut x = ring.positions.clone();
        let mut ids: Vec<u32> = (0..n as u32).collect();
        let mut r = ring.radii.clone();
        let mut last: Vec<Option<(DVec2, DVec2)>> = vec![None; n];
        let mut reference_work = 0.0;
        let mut rng = dem::random::pcg32(1);
        let mut jitter = || {
            use dem::random::Draws;
            (rng.uniform() - 0.5) * 1e-3 * SPACING
        };
        for eval in 0..60 {
            // Outward drift plus noise, a notch opening at 25, a reversal
            // of the storage order at 33.
            for xk in x.iter_mut() {
                let radial = xk.normalize();
                *xk += radial * 1e-3 * SPACING + DVec2::new(jitter(), jitter());
            }
            if eval == 25 {
                for k in 0..n {
                    if notch.contains(ring.sites[ids[k] as usize]) {
                        x[k] *= 0.3;
                    }
                }
            }
            if eval == 33 {
                x.reverse();
                ids.reverse();
                r.reverse();
            }
            let t = eval as f64 * 1e-8;
            let mut f = vec![DVec2::ZERO; n];
            loading.apply_forces(t, &x, &r, &ids, &mut f);
            for k in 0..n {
                let id = ids[k] as usize;
                let expected = if loading.is_exposed(ids[k]) {
                    cusp_force(DVec2::ZERO, 3e5, x[k], r[k])
                } else {
                    DVec2::ZERO
                };
                assert_eq!(f[k], expected, "eval {eval}, grain {id}");
                if let Some((x_old, f_old)) = last[id] {
                    reference_work += 0.5 * (f_old + expected).dot(x[k] - x_old);
                }
                last[id] = Some((x[k], expected));
            }
        }
        assert!(loading.take_error().is_none());
        assert_eq!(loading.recomputations(), 6);
        let w = loading.work();
        // (Negative: the notch grains were moved inwards against the load.)
        assert!(w != 0.0);
        // Same terms summed in another order: round-off only.
        assert!(
            (w - reference_work).abs() < 1e-12 * w.abs(),
            "{w} vs {reference_work}"
        );
    }

    #[test]
    fn grains_appearing_mid_run_are_picked_up_without_spurious_work() {
        let ring = HexRing::new(15.3, 19.0, DVec2::ZERO, 7, 0.0);
        let mut loading = ring_loading(&ring, 100, 2e5);
        let (mut x, mut r) = (ring.positions.clone(), ring.radii.clone());
        let mut ids: Vec<u32> = (0..x.len() as u32).collect();
        let mut f = vec![DVec2::ZERO; x.len()];
        loading.apply_forces(0.0, &x, &r, &ids, &mut f);
        // A grain enters the cavity (new id): exposure is redone at once and
        // the newcomer is loaded; nothing moved, so no work is done.
        x.push(DVec2::new(5.0 * SPACING, 0.0));
        r.push(0.5 * SPACING);
        ids.push(x.len() as u32 - 1);
        f.push(DVec2::ZERO);
        f.iter_mut().for_each(|f| *f = DVec2::ZERO);
        loading.apply_forces(1e-8, &x, &r, &ids, &mut f);
        assert!(loading.take_error().is_none());
        assert_eq!(loading.recomputations(), 2);
        assert!(loading.is_exposed(ids[ids.len() - 1]));
        assert!(f.last().unwrap().x > 0.0);
        assert_eq!(loading.work(), 0.0);
    }

    #[test]
    fn failures_inside_the_hook_are_kept_for_the_driver() {
        let ring = HexRing::new(10.3, 13.0, DVec2::ZERO, 6, 0.0);
        let mut loading = ring_loading(&ring, 1, 1e5);
        let n = ring.positions.len();
        let ids: Vec<u32> = (0..n as u32).collect();
        let mut x = ring.positions.clone();
        x[7] = DVec2::new(f64::NAN, 0.0);
        let mut f = vec![DVec2::ZERO; n];
        loading.apply_forces(0.0, &x, &ring.radii, &ids, &mut f);
        loading.apply_forces(1e-8, &x, &ring.radii, &ids, &mut f);
        let err = loading.take_error().expect("error kept");
        assert!(matches!(err, Error::Invalid(m) if m.contains("grain 7")));
        assert!(loading.take_error().is_none());
    }

    #[test]
    fn bad_parameters_are_refused() {
        let ring = HexRing::new(10.3, 13.0, DVec2::ZERO, 6, 0.0);
        let ids: Vec<u32> = (0..ring.positions.len() as u32).collect();
        let mut p = CuspLoadingParams::new(DVec2::ZERO, OverpressureHistory::step(1e5).unwrap());
        p.exposure_interval = 0;
        let err = CuspLoading::new(p.clone(), &ring.positions, &ring.radii, &ids).unwrap_err();
        assert!(matches!(err, Error::Invalid(m) if m.contains("exposure_interval")));
        p.exposure_interval = 10;
        p.centre = [f64::INFINITY, 0.0];
        let err = CuspLoading::new(p, &ring.positions, &ring.radii, &ids).unwrap_err();
        assert!(matches!(err, Error::Invalid(m) if m.contains("loading.centre")));
    }

    #[test]
    fn parameters_read_from_a_case_file_fragment() {
        let json = r#"{"centre": [0.0, 0.0],
            "pressure": {"kind": "step-exponential", "overpressure": 3e5, "onset": 0.0, "decay_time": 1e-4},
            "exposure": {"throat_fraction": 0.3}}"#;
        let p: CuspLoadingParams = serde_json::from_str(json).unwrap();
        p.validate().unwrap();
        assert_eq!(p.exposure_interval, DEFAULT_EXPOSURE_INTERVAL);
        assert_eq!(p.exposure.throat_fraction, 0.3);
        assert_eq!(
            p.exposure.band_margin,
            ExposureParams::default().band_margin
        );
        let bad = r#"{"centre": [0.0, 0.0], "pressure": {"kind": "step", "overpressure": 1e5, "onset": 0.0}, "intervall": 3}"#;
        assert!(serde_json::from_str::<CuspLoadingParams>(bad).is_err());
    }
}
