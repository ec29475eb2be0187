//! The DEM's force hook: which force evaluation a call belongs to
//! ([`PassKind`], [`ForcePass`]) and the trait an outside force implements
//! ([`ExternalForces`]).

use glam::DVec2;

use crate::ParticleSet;

/// Which force evaluation of the velocity-Verlet pipeline an
/// [`ExternalForces::apply`] call belongs to, and over which time the force
/// it returns acts on the grains.
///
/// A force evaluated at positions x(t) acts over [t − dt/2, t + dt/2] in
/// the staggered scheme. A [`PassKind::Step`] evaluation applies all of it at
/// once (the kick completes the previous half step and starts the next); a
/// [`PassKind::Synchronize`] applies the first half now and the stored force
/// applies the second half at the next step, if there is one (that step does
/// not call the hook again); a [`PassKind::Fresh`] evaluation at the start
/// acts over [t, t + dt/2] only. A coupling that books the reaction of its
/// forces on the gas uses these intervals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PassKind {
    /// The first evaluation at a fresh state (start, or after the particles
    /// were changed): acts over [t, t + dt/2].
    Fresh,
    /// A step's evaluation: acts over [t − dt/2, t + dt/2].
    Step,
    /// A synchronisation (velocities brought to t): acts over [t − dt/2, t],
    /// and over [t, t + dt/2] when stepping goes on.
    Synchronize,
}

/// What the force hook is told about the evaluation it is asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcePass {
    /// Time of the positions (s).
    pub time: f64,
    /// The integrator's step (s).
    pub dt: f64,
    /// Which evaluation this is (and so over which interval the force acts).
    pub kind: PassKind,
    /// The storage layout of the slots: changes whenever the engine reorders
    /// or replaces its particles (a spatial sort, [`crate::System::particles_mut`]).
    /// While it stays the same, slot k holds the same grain as at the last
    /// pass, so a hook can skip comparing `particles.id` with its own copy
    /// (an O(n) read per step). Values of two different systems mean nothing
    /// to each other.
    pub layout: u64,
}

/// The external-force buffer a hook writes into: one force (N) per storage
/// slot, zero at the call.
///
/// Writes go through [`ForceSlots::add`] (or [`ForceSlots::all_mut`], for a
/// hook that writes every slot), which note the chunks of slots written, so
/// that the engine zeroes just those before the next pass and the force
/// pass reads external forces only in chunks that have some. A ring loaded
/// on its inner surface touches a few hundred of a million slots: without
/// this, zeroing and reading the whole buffer each step would cost more than
/// the grains at rest ahead of the front.
pub struct ForceSlots<'a> {
    force: &'a mut [DVec2],
    /// Per chunk of 2^`shift` slots: written since the last zeroing.
    touched: &'a mut [bool],
    shift: u32,
}

impl<'a> ForceSlots<'a> {
    /// A view of `force` with one flag per chunk of `chunk` slots in
    /// `touched` (`chunk` a power of two, `touched.len() = ⌈len/chunk⌉`).
    pub(crate) fn new(force: &'a mut [DVec2], touched: &'a mut [bool], chunk: usize) -> Self {
        debug_assert!(chunk.is_power_of_two());
        debug_assert_eq!(touched.len(), force.len().div_ceil(chunk));
        ForceSlots {
            force,
            touched,
            shift: chunk.trailing_zeros(),
        }
    }

    /// Number of slots.
    pub fn len(&self) -> usize {
        self.force.len()
    }

    /// No slots at all.
    pub fn is_empty(&self) -> bool {
        self.force.is_empty()
    }

    /// The force (N) written to `slot` so far in this call.
    pub fn get(&self, slot: usize) -> DVec2 {
        self.force[slot]
    }

    /// Add `f` (N) to the force on `slot`.
    #[inline]
    pub fn add(&mut self, slot: usize, f: DVec2) {
        self.force[slot] += f;
        self.touched[slot >> self.shift] = true;
    }

    /// Every slot, for a hook that writes them all (marks every chunk).
    pub fn all_mut(&mut self) -> &mut [DVec2] {
        self.touched.fill(true);
        self.force
    }
}

/// Forces added to particles each step (loading modes, gas coupling).
pub trait ExternalForces {
    /// False only for [`NoExternalForces`]: lets the engine skip the buffer.
    const ACTIVE: bool = true;
    /// Add forces (N) for each stored slot into `force` (zeroed before the call,
    /// written only through [`ForceSlots`]), at `pass.time` (s) and the current positions. `particles.velocity` holds the
    /// integrator's velocities at that moment (half-step v(t − dt/2) while
    /// staggered, i.e. in [`PassKind::Step`] and [`PassKind::Synchronize`]
    /// passes). Use `particles.id` for stable identities.
    fn apply(&mut self, pass: &ForcePass, particles: &ParticleSet, force: &mut ForceSlots<'_>);
}

/// No external forces.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoExternalForces;

impl ExternalForces for NoExternalForces {
    const ACTIVE: bool = false;
    fn apply(&mut self, _: &ForcePass, _: &ParticleSet, _: &mut ForceSlots<'_>) {}
}
