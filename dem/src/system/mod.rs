//! The stepping pipeline: velocity-Verlet NVE with neighbour lists, walls,
//! external forces and an energy account.
//!
//! # Time levels
//! The integrator keeps positions at t_n and, between calls to
//! [`System::synchronize`], *half-step* velocities v_{n−½}: each step is one fused
//! pass per particle that computes the contact force at (x_n, v_{n−½}) (as LAMMPS and
//! LIGGGHTS do, damping sees the half-step velocity), kicks by a full dt and
//! drifts — one read of the particle data per step instead of two. Positions in
//! [`System::particles`] are always current; velocities are the synchronised
//! v_n only when [`System::is_synchronized`] is true (call `synchronize` first,
//! which costs one force pass; it does not change the trajectory beyond rounding:
//! the next step reuses the force it computed).
//!
//! # Determinism
//! Each particle's row of the full neighbour list is processed by exactly one
//! task with fixed arithmetic; reductions are done per fixed-size chunk and summed
//! in chunk order. Results are bitwise identical for every rayon thread count.

use std::time::Instant;

use glam::DVec2;
use rayon::prelude::*;

use crate::contact::{ContactLaw, HertzMindlin};
use crate::kernel::{self, ChunkOut, Ctx, Sums};
use crate::kinematics::{self, Pair};
use crate::neighbour::{chunk_len, BlockReach, CellGrid, NeighbourList, BLOCK};
use crate::verlet::{self, ForceParts, KickWork, SpeedWatch};
use crate::{EnergyAccount, Error, Material, PairTable, ParticleSet, Wall};

mod hooks;
mod lists;
mod params;
mod views;

pub use hooks::{ExternalForces, ForcePass, ForceSlots, NoExternalForces, PassKind};
pub use params::{CellOrder, DemParams};
pub use views::{ContactView, StageTimings, WallContactView};

thread_local! {
    /// Working memory of the kernel, one per worker thread and kept between
    /// passes (it carries nothing from one chunk to the next).
    static SCRATCH: std::cell::RefCell<kernel::Scratch> = Default::default();
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
enum Phase {
    /// No force known yet (fresh system).
    Fresh,
    /// Velocities are v_n and `force`/`torque` hold F_n.
    Synced,
    /// Velocities are v_{n−½}.
    Staggered,
}

/// Hands out consecutive pieces of a slice, front to back.
struct Pieces<'a, T>(&'a mut [T]);

impl<'a, T> Pieces<'a, T> {
    /// The next `len` elements.
    fn take(&mut self, len: usize) -> &'a mut [T] {
        let (piece, rest) = std::mem::take(&mut self.0).split_at_mut(len);
        self.0 = rest;
        piece
    }
}

/// A DEM system: particles, materials, walls, contact law and integrator state.
///
/// Serialisable for run checkpoints, whole and bit for bit (storage order and
/// ids, both state buffers, neighbour list and histories, skip bounds,
/// counters) but the spare list, of which only the allocations are reused.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct System<L: ContactLaw = HertzMindlin> {
    particles: ParticleSet,
    materials: Vec<Material>,
    pairs: PairTable,
    law: L,
    walls: Vec<Wall>,
    params: DemParams,
    dt: f64,
    steps: u64,
    phase: Phase,
    inv_mass: Vec<f64>,
    inv_inertia: Vec<f64>,
    /// The material of every particle when they all share one (then every
    /// particle pair has the same constants).
    uniform_material: Option<u16>,
    next_pos: Vec<DVec2>,
    next_vel: Vec<DVec2>,
    next_omega: Vec<f64>,
    force: Vec<DVec2>,
    torque: Vec<f64>,
    external: Vec<DVec2>,
    /// Per block: some slot of `external` was written since it was last
    /// zeroed ([`ForceSlots`]); rebuilt (and `external` zeroed) after a resume.
    #[serde(skip)]
    external_blocks: Vec<bool>,
    /// Changes whenever the slots are reordered or replaced ([`ForcePass::layout`]).
    #[serde(skip)]
    layout: u64,
    wall_history: Vec<f64>,
    /// Per slot while energy tracking (else empty): the force parts of the last
    /// synchronising pass, whose work the half kick after it books.
    force_parts: Vec<ForceParts>,
    list: NeighbourList,
    /// The list before the current one, whose arrays the next build reuses.
    #[serde(skip)]
    spare_list: NeighbourList,
    /// The cell grid of the last build, whose arrays the next build reuses.
    #[serde(skip)]
    grid: CellGrid,
    displacement_bound: f64,
    /// Per block of [`BLOCK`] slots: Σ over the drifts since the last build of the
    /// largest speed in the blocks its rows' neighbours live in, × dt (+ position
    /// rounding) (m). A monotone bound on how far any particle of those blocks has
    /// moved, for the row skip; local, so that grains far from the moving ones
    /// keep being skipped.
    block_travel: Vec<f64>,
    /// Per block: the blocks its rows' neighbours live in.
    block_reach: BlockReach,
    /// Scratch of [`System::add_travel`]: per block, the largest squared speed
    /// over the blocks it reaches (m²/s²), zero between calls.
    #[serde(skip)]
    block_reach_speed2: Vec<f64>,
    /// Per block: the largest squared speed of the last drift (m²/s²).
    block_speed2: Vec<f64>,
    /// Per chunk: many of its rows had work in the last pass (the next pass asks
    /// for their partners' data ahead, see `kernel::chunk_pass`).
    chunk_busy: Vec<bool>,
    /// Largest rounding error of one drift's position update (m).
    position_ulp: f64,
    /// Per block: the block is *dormant* while its travel bound stays below
    /// this value (m), −∞ when it is not (see `kernel::chunk_pass`): its last
    /// drift pass left every grain exactly as it was, at rest, without contact
    /// or external force, so both state buffers hold the same bits for it and
    /// a pass can leave it alone. Set by drift passes only; every other change
    /// of the state (a synchronisation, a half kick, a build, an edit) clears
    /// it. Not checkpointed: a resumed run re-establishes it in two passes.
    #[serde(skip)]
    block_dormant: Vec<f64>,
    contacts: u64,
    energy: EnergyAccount,
    tangential_work: f64,
    initial_elastic_tangential: f64,
    /// Checkpointed too: the row counters feed the run summary.
    timings: StageTimings,
    builds_total: u64,
    /// Rows searched again (not kept) by the builds since the last spatial sort
    /// (when to sort in [`CellOrder::Tiles`]).
    rows_rebuilt_since_sort: u64,
    max_radius: f64,
}

impl System<HertzMindlin> {
    /// System with the default Hertz-Mindlin law.
    pub fn new(
        particles: ParticleSet,
        materials: Vec<Material>,
        walls: Vec<Wall>,
        params: DemParams,
    ) -> Result<Self, Error> {
        Self::with_law(particles, materials, walls, params, HertzMindlin::default())
    }
}

impl<L: ContactLaw> System<L> {
    /// System with a chosen contact law. Materials are softened by `params.softening`;
    /// the pair table uses [`PairTable::new`]'s mixing rule (see [`System::pairs_mut`]).
    pub fn with_law(
        particles: ParticleSet,
        mut materials: Vec<Material>,
        walls: Vec<Wall>,
        params: DemParams,
        law: L,
    ) -> Result<Self, Error> {
        params.validate()?;
        if materials.is_empty() || materials.len() > u16::MAX as usize {
            return Err(Error::Invalid(format!(
                "materials: need 1..={} entries, got {}",
                u16::MAX,
                materials.len()
            )));
        }
        for (k, m) in materials.iter().enumerate() {
            m.validate(&format!("material[{k}]"))?;
        }
        particles.validate(materials.len())?;
        for (k, w) in walls.iter().enumerate() {
            w.validate(k, materials.len())?;
        }
        for m in &mut materials {
            m.young /= params.softening;
        }
        let n = particles.len();
        let dt = match params.dt {
            Some(dt) => dt,
            None => {
                let t_r = (0..n)
                    .map(|i| {
                        let m = &materials[particles.material[i] as usize];
                        crate::rayleigh_time(particles.radius[i], m.density, m.young, m.poisson)
                    })
                    .fold(f64::INFINITY, f64::min);
                if !t_r.is_finite() {
                    return Err(Error::Invalid(
                        "dt: no particles to derive the Rayleigh time from; set dt".into(),
                    ));
                }
                params.dt_fraction * t_r
            }
        };
        let pairs = PairTable::new(&materials);
        let max_radius = particles.radius.iter().copied().fold(0.0, f64::max);
        let nw = walls.len();
        let mut s = System {
            inv_mass: Vec::new(),
            inv_inertia: Vec::new(),
            uniform_material: None,
            next_pos: vec![DVec2::ZERO; n],
            next_vel: vec![DVec2::ZERO; n],
            next_omega: vec![0.0; n],
            force: vec![DVec2::ZERO; n],
            torque: vec![0.0; n],
            external: Vec::new(),
            external_blocks: Vec::new(),
            layout: 0,
            wall_history: vec![0.0; n * nw],
            force_parts: Vec::new(),
            list: NeighbourList::default(),
            spare_list: NeighbourList::default(),
            grid: CellGrid::default(),
            displacement_bound: f64::INFINITY,
            block_travel: Vec::new(),
            block_reach: BlockReach::default(),
            block_reach_speed2: Vec::new(),
            block_speed2: Vec::new(),
            chunk_busy: Vec::new(),
            position_ulp: 0.0,
            block_dormant: Vec::new(),
            contacts: 0,
            energy: EnergyAccount::default(),
            tangential_work: 0.0,
            initial_elastic_tangential: 0.0,
            timings: StageTimings::default(),
            builds_total: 0,
            rows_rebuilt_since_sort: 0,
            particles,
            materials,
            pairs,
            law,
            walls,
            params,
            dt,
            steps: 0,
            phase: Phase::Fresh,
            max_radius,
        };
        s.refresh_derived();
        if params.track_energy {
            s.force_parts = vec![ForceParts::default(); n];
        }
        Ok(s)
    }

    /// Recompute cached inverse masses/inertias after editing `mass` or `inertia`.
    pub fn refresh_derived(&mut self) {
        self.inv_mass = self.particles.mass.iter().map(|m| 1.0 / m).collect();
        self.inv_inertia = self.particles.inertia.iter().map(|m| 1.0 / m).collect();
        let m = &self.particles.material;
        self.uniform_material = m.first().copied().filter(|&a| m.iter().all(|&b| b == a));
    }

    /// Particles (positions at [`System::time`]; see the module doc for velocities).
    pub fn particles(&self) -> &ParticleSet {
        &self.particles
    }

    /// Mutable particles, e.g. to set velocities. Call [`System::synchronize`]
    /// before and only change velocities, positions or spins; the next step
    /// recomputes forces at the edited state.
    pub fn particles_mut(&mut self) -> &mut ParticleSet {
        self.phase = Phase::Fresh;
        self.displacement_bound = f64::INFINITY;
        // Positions may change arbitrarily: every row must be scanned again, and no
        // particle is known to be at rest.
        for r in &mut self.list.rows {
            r.clear_until = f64::NEG_INFINITY;
        }
        self.block_dormant.clear();
        self.layout += 1;
        &mut self.particles
    }

    /// Materials after softening.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// Pair table, e.g. to override one pair's e and μ.
    pub fn pairs_mut(&mut self) -> &mut PairTable {
        &mut self.pairs
    }

    /// Walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// Parameters.
    pub fn params(&self) -> &DemParams {
        &self.params
    }

    /// Time step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// True when velocities are at the same time level as positions.
    pub fn is_synchronized(&self) -> bool {
        self.phase == Phase::Synced
    }

    /// Stage timings so far.
    pub fn timings(&self) -> StageTimings {
        self.timings
    }

    /// Reset stage timings (e.g. after a warm-up).
    pub fn reset_timings(&mut self) {
        self.timings = StageTimings::default();
    }

    /// Energy account at the last synchronisation (needs `track_energy`;
    /// all zero otherwise except kinetic and rotational).
    pub fn energy(&self) -> EnergyAccount {
        self.energy
    }

    /// Total contact force on each slot at the last synchronisation (N).
    pub fn forces(&self) -> &[DVec2] {
        &self.force
    }

    /// Contacts at the last force evaluation (particle pairs counted for both
    /// particles, wall contacts once) per particle: the coordination number.
    pub fn contacts_per_particle(&self) -> f64 {
        if self.particles.is_empty() {
            0.0
        } else {
            self.contacts as f64 / self.particles.len() as f64
        }
    }

    /// Entries in the (full) neighbour list: each listed pair counts twice.
    pub fn neighbour_entries(&self) -> usize {
        self.list.neighbours.len()
    }

    /// Translational kinetic energy Σ ½ m v² at the current velocities (J).
    pub fn kinetic_energy(&self) -> f64 {
        self.kinetic_sums().0
    }

    /// Rotational kinetic energy Σ ½ I ω² at the current velocities (J).
    pub fn rotational_energy(&self) -> f64 {
        self.kinetic_sums().1
    }

    fn kinetic_sums(&self) -> (f64, f64) {
        let p = &self.particles;
        let chunk = chunk_len(p.len());
        let parts: Vec<(f64, f64)> = (0..p.len().div_ceil(chunk))
            .into_par_iter()
            .map(|c| {
                let r = c * chunk..((c + 1) * chunk).min(p.len());
                r.fold((0.0, 0.0), |(k, w), i| {
                    (
                        k + 0.5 * p.mass[i] * p.velocity[i].length_squared(),
                        w + 0.5 * p.inertia[i] * p.angular_velocity[i] * p.angular_velocity[i],
                    )
                })
            })
            .collect();
        parts.iter().fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1))
    }

    /// Total linear momentum Σ m v (kg m/s) and angular momentum about the origin
    /// Σ (m x × v + I ω) (kg m²/s) at the current velocities.
    pub fn momentum(&self) -> (DVec2, f64) {
        let p = &self.particles;
        let mut lin = DVec2::ZERO;
        let mut ang = 0.0;
        for i in 0..p.len() {
            lin += p.mass[i] * p.velocity[i];
            ang += p.mass[i] * p.position[i].perp_dot(p.velocity[i])
                + p.inertia[i] * p.angular_velocity[i];
        }
        (lin, ang)
    }

    /// Advance one step without external forces.
    pub fn step(&mut self) -> Result<(), Error> {
        self.step_with(&mut NoExternalForces)
    }

    /// Advance `n` steps without external forces.
    pub fn advance(&mut self, n: u64) -> Result<(), Error> {
        for _ in 0..n {
            self.step_with(&mut NoExternalForces)?;
        }
        Ok(())
    }

    /// Bring velocities to the positions' time level (no external forces).
    pub fn synchronize(&mut self) -> Result<(), Error> {
        self.synchronize_with(&mut NoExternalForces)
    }

    /// Advance one step of dt with external forces `ext`.
    pub fn step_with<E: ExternalForces>(&mut self, ext: &mut E) -> Result<(), Error> {
        if self.phase == Phase::Fresh {
            self.fresh_pass(ext)?;
        }
        match self.phase {
            Phase::Synced => self.half_kick_drift(),
            _ => self.force_pass(ext, PassKind::Step, self.dt, true, self.dt)?,
        }
        self.steps += 1;
        self.phase = Phase::Staggered;
        Ok(())
    }

    /// Bring velocities to the positions' time level: one force pass and a half kick.
    pub fn synchronize_with<E: ExternalForces>(&mut self, ext: &mut E) -> Result<(), Error> {
        match self.phase {
            Phase::Synced => return Ok(()),
            Phase::Fresh => return self.fresh_pass(ext),
            Phase::Staggered => {
                self.force_pass(ext, PassKind::Synchronize, 0.5 * self.dt, false, self.dt)?
            }
        }
        self.phase = Phase::Synced;
        self.update_account();
        Ok(())
    }

    /// Forces at a fresh state (start, or after [`System::particles_mut`]); the
    /// history is not advanced (no time elapsed). The energy account restarts here:
    /// E_0 = the current energy, all transfers zero.
    fn fresh_pass<E: ExternalForces>(&mut self, ext: &mut E) -> Result<(), Error> {
        self.force_pass(ext, PassKind::Fresh, 0.0, false, 0.0)?;
        self.phase = Phase::Synced;
        let stored = (self.energy.elastic_normal, self.energy.elastic_tangential);
        self.energy = EnergyAccount {
            elastic_normal: stored.0,
            elastic_tangential: stored.1,
            ..EnergyAccount::default()
        };
        self.tangential_work = 0.0;
        self.initial_elastic_tangential = stored.1;
        self.update_account();
        self.energy.initial_total = self.energy.total();
        Ok(())
    }

    fn update_account(&mut self) {
        let (k, r) = self.kinetic_sums();
        self.energy.kinetic = k;
        self.energy.rotational = r;
        self.energy.dissipated_friction = self.tangential_work
            - self.energy.dissipated_tangential_damping
            - (self.energy.elastic_tangential - self.initial_elastic_tangential);
    }

    /// One fused pass: forces at the current state, kick by `kick` (s), drift by
    /// dt when `drift`, history advanced by `dt_history` (s).
    fn force_pass<E: ExternalForces>(
        &mut self,
        ext: &mut E,
        kind: PassKind,
        kick: f64,
        drift: bool,
        dt_history: f64,
    ) -> Result<(), Error> {
        self.ensure_neighbours();
        if E::ACTIVE {
            let t0 = Instant::now();
            let n = self.particles.len();
            if self.external.len() != n || self.external_blocks.len() != n.div_ceil(BLOCK) {
                self.external.clear();
                self.external.resize(n, DVec2::ZERO);
                self.external_blocks = vec![false; n.div_ceil(BLOCK)];
            } else {
                // Zero only what the last call wrote.
                for (f, touched) in self
                    .external
                    .chunks_mut(BLOCK)
                    .zip(&mut self.external_blocks)
                {
                    if std::mem::take(touched) {
                        f.fill(DVec2::ZERO);
                    }
                }
            }
            let pass = ForcePass {
                time: self.time(),
                dt: self.dt,
                kind,
                layout: self.layout,
            };
            let mut slots = ForceSlots::new(&mut self.external, &mut self.external_blocks, BLOCK);
            ext.apply(&pass, &self.particles, &mut slots);
            self.timings.external += t0.elapsed().as_secs_f64();
        }
        let t0 = Instant::now();
        let sums = if self.params.track_energy {
            self.fused::<E, true>(kick, drift, dt_history)
        } else {
            self.fused::<E, false>(kick, drift, dt_history)
        };
        self.timings.force_integrate += t0.elapsed().as_secs_f64();
        self.finish_pass(&sums, drift)?;
        self.energy.elastic_normal = sums.energy_normal;
        self.energy.elastic_tangential = sums.energy_tangential;
        Ok(())
    }

    fn finish_pass(&mut self, sums: &Sums, drift: bool) -> Result<(), Error> {
        if !sums.max_speed2.is_finite() {
            return Err(Error::Run(format!(
                "non-finite particle velocity at t = {:.6e} s (step {}): time step too large \
                 or an external force is not finite",
                self.time(),
                self.steps
            )));
        }
        if sums.max_overlap_ratio > self.params.max_overlap_ratio {
            let w = sums.worst as usize;
            return Err(Error::Run(format!(
                "overlap of particle id {} reached {:.3} of R* (limit {}) at t = {:.6e} s \
                 (step {}): the time step ({:.3e} s) is too large for the impact speeds",
                self.particles.id.get(w).copied().unwrap_or(0),
                sums.max_overlap_ratio,
                self.params.max_overlap_ratio,
                self.time(),
                self.steps,
                self.dt
            )));
        }
        self.contacts = sums.contacts;
        self.timings.rows_skipped += sums.skipped_rows;
        self.timings.rows_listed += sums.listed_rows;
        self.timings.listed_contacts_opened += sums.listed_opened;
        self.timings.resting_skipped += sums.resting_skipped;
        self.timings.rows_scanned += self.particles.len() as u64 - sums.skipped_rows;
        self.book_work(&sums.work);
        if drift {
            self.add_travel(sums.max_speed2);
        }
        Ok(())
    }

    /// Add the work of a pass's kicks to the energy account.
    fn book_work(&mut self, w: &KickWork) {
        self.energy.dissipated_normal_damping += w.dissipated_normal;
        self.energy.dissipated_tangential_damping += w.dissipated_tangential;
        self.energy.external_work += w.external_work;
        self.tangential_work += w.tangential_work;
    }

    fn fused<E: ExternalForces, const TRACK: bool>(
        &mut self,
        kick: f64,
        drift: bool,
        dt_history: f64,
    ) -> Sums {
        let n = self.particles.len();
        let nw = self.walls.len();
        let chunk = chunk_len(n);
        let n_chunks = n.div_ceil(chunk);
        let offsets = &self.list.offsets;
        // Each chunk's pieces of the per-slot buffers, of the histories (its
        // rows' list entries) and of the wall histories (nw per slot); of the
        // energy parts only while tracking.
        let mut pos = Pieces(&mut self.next_pos[..]);
        let mut vel = Pieces(&mut self.next_vel[..]);
        let mut omega = Pieces(&mut self.next_omega[..]);
        let mut force = Pieces(&mut self.force[..]);
        let mut torque = Pieces(&mut self.torque[..]);
        let mut hist = Pieces(&mut self.list.history[..]);
        let mut rows = Pieces(&mut self.list.rows[..]);
        let mut wall_hist = Pieces(&mut self.wall_history[..]);
        let mut force_parts = Pieces(&mut self.force_parts[..]);
        // Per block: the travel bounds, dormancy (in and out), the external
        // force flags, the speeds (out).
        let n_blocks = n.div_ceil(BLOCK);
        if self.block_dormant.len() != n_blocks {
            self.block_dormant = vec![f64::NEG_INFINITY; n_blocks];
        }
        self.block_speed2.resize(n_blocks, 0.0);
        if !E::ACTIVE || self.external_blocks.len() != n_blocks {
            // No hook: no external force anywhere.
            self.external_blocks = vec![false; n_blocks];
        }
        if self.block_travel.len() != n_blocks {
            // No bound known (cannot happen after a build): scan every row.
            self.block_travel = vec![f64::INFINITY; n_blocks];
        }
        let mut dormant = Pieces(&mut self.block_dormant[..]);
        let mut speed2 = Pieces(&mut self.block_speed2[..]);
        let (travel, external, busy) =
            (&self.block_travel, &self.external_blocks, &self.chunk_busy);
        // A chunk asleep as a whole is settled here, without a task: in a large
        // ring at rest most chunks are, and a task each cost more than their
        // blocks' check (what `kernel::chunk_pass` would do for it, exactly).
        let may_sleep =
            self.params.skip_resting && self.params.skip_separated_rows && drift && nw == 0;
        let mut asleep_rows = 0u64;
        let chunks: Vec<(usize, ChunkOut)> = (0..n_chunks)
            .filter_map(|c| {
                let (start, end) = (c * chunk, ((c + 1) * chunk).min(n));
                let len = end - start;
                let blocks = start / BLOCK..end.div_ceil(BLOCK);
                let out = ChunkOut {
                    start,
                    travel: &travel[blocks.clone()],
                    dormant: dormant.take(blocks.len()),
                    external: &external[blocks.clone()],
                    speed2: speed2.take(blocks.len()),
                    prefetch: busy.get(c).copied().unwrap_or(true),
                    pos: pos.take(len),
                    vel: vel.take(len),
                    omega: omega.take(len),
                    force: force.take(len),
                    torque: torque.take(len),
                    hist: hist.take((offsets[end] - offsets[start]) as usize),
                    rows: rows.take(len),
                    wall_hist: wall_hist.take(len * nw),
                    parts: force_parts.take(if TRACK { len } else { 0 }),
                };
                let asleep = may_sleep
                    && (0..blocks.len())
                        .all(|b| !(E::ACTIVE && out.external[b]) && out.dormant[b] > out.travel[b]);
                if asleep {
                    out.speed2.fill(0.0);
                    asleep_rows += len as u64;
                    return None;
                }
                Some((c, out))
            })
            .collect();
        let p = &self.particles;
        let ctx = Ctx {
            pos: &p.position,
            vel: &p.velocity,
            omega: &p.angular_velocity,
            radius: &p.radius,
            mass: &p.mass,
            inv_mass: &self.inv_mass,
            inv_inertia: &self.inv_inertia,
            material: &p.material,
            offsets,
            neighbours: &self.list.neighbours,
            pairs: &self.pairs,
            overlap_limit: self.params.max_overlap_ratio,
            walls: &self.walls,
            law: &self.law,
            external: if E::ACTIVE { &self.external } else { &[] },
            dt_history,
            kick,
            drift: drift.then_some(self.dt),
            skip_resting: self.params.skip_resting && self.params.skip_separated_rows,
            stream_min_grains: self.params.stream_min_grains,
            uniform_pair: self
                .uniform_material
                .map(|m| self.pairs.get(m as usize, m as usize)),
            inv_gap_scale: if self.params.skip_separated_rows {
                1.0 / (4.0 * self.max_radius + 2.0 * self.params.skin)
            } else {
                0.0
            },
        };
        let parts: Vec<(usize, Sums)> = chunks
            .into_par_iter()
            .map(|(c, ch)| {
                let s = SCRATCH
                    .with(|scr| kernel::chunk_pass::<L, E, TRACK>(&ctx, ch, &mut scr.borrow_mut()));
                (c, s)
            })
            .collect();
        self.chunk_busy.clear();
        self.chunk_busy.resize(n_chunks, false);
        for (c, p) in &parts {
            self.chunk_busy[*c] = p.busy;
        }
        // In chunk order; an asleep chunk's sums are +0 and its rows skipped.
        let mut sums = parts.iter().fold(Sums::default(), |a, (_, b)| a.merge(b));
        sums.skipped_rows += asleep_rows;
        sums.resting_skipped += asleep_rows;
        std::mem::swap(&mut self.particles.position, &mut self.next_pos);
        std::mem::swap(&mut self.particles.velocity, &mut self.next_vel);
        std::mem::swap(&mut self.particles.angular_velocity, &mut self.next_omega);
        sums
    }

    /// From a synchronised state: kick by dt/2 with the stored force, drift by dt
    /// (the second half of the synchronising pass's kick, [`verlet`]'s
    /// arithmetic as in the fused pass).
    fn half_kick_drift(&mut self) {
        let t0 = Instant::now();
        // In place, into the current buffer only (the synchronising pass before
        // it left no chunk dormant; this keeps it so).
        self.block_dormant.clear();
        let n = self.particles.len();
        let chunk = chunk_len(n);
        let half = 0.5 * self.dt;
        let dt = Some(self.dt);
        let track = self.params.track_energy;
        let ext_on = self.external.len() == n;
        let p = &mut self.particles;
        let (force, torque, im, ii) =
            (&self.force, &self.torque, &self.inv_mass, &self.inv_inertia);
        let (force_parts, external) = (&self.force_parts, &self.external);
        self.block_speed2.resize(n.div_ceil(BLOCK), 0.0);
        let parts: Vec<Sums> = p
            .position
            .par_chunks_mut(chunk)
            .zip(p.velocity.par_chunks_mut(chunk))
            .zip(p.angular_velocity.par_chunks_mut(chunk))
            .zip(self.block_speed2.par_chunks_mut(chunk / BLOCK))
            .enumerate()
            .map(|(c, (((x, v), w), speed2))| {
                let mut s = Sums::default();
                for (b, block_speed2) in speed2.iter_mut().enumerate() {
                    let mut watch = SpeedWatch::default();
                    for l in b * BLOCK..((b + 1) * BLOCK).min(x.len()) {
                        let i = c * chunk + l;
                        let (v0, o0) = (v[l], w[l]);
                        let (v1, o1) =
                            verlet::kick(v0, o0, force[i], torque[i], im[i], ii[i], half);
                        v[l] = v1;
                        w[l] = o1;
                        x[l] = verlet::drift(x[l], v1, dt);
                        watch.see(v1, o1);
                        if track {
                            let f_ext = ext_on.then(|| external[i]);
                            s.work.book(
                                &force_parts[i],
                                torque[i],
                                f_ext,
                                (v0, o0),
                                (v1, o1),
                                half,
                            );
                        }
                    }
                    *block_speed2 = watch.largest();
                }
                s.max_speed2 = verlet::largest_speed2(speed2);
                s
            })
            .collect();
        let sums = parts.iter().fold(Sums::default(), |a, b| a.merge(b));
        self.timings.force_integrate += t0.elapsed().as_secs_f64();
        // A half kick evaluates no contacts: the count of the last evaluation stays.
        self.book_work(&sums.work);
        self.add_travel(sums.max_speed2);
    }
}
