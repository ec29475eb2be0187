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
}

/// Forces added to particles each step (loading modes, gas coupling).
pub trait ExternalForces {
    /// False only for [`NoExternalForces`]: lets the engine skip the buffer.
    const ACTIVE: bool = true;
    /// Add forces (N) for each stored slot into `force` (zeroed before the call),
    /// at `pass.time` (s) and the current positions. `particles.velocity` holds the
    /// integrator's velocities at that moment (half-step v(t − dt/2) while
    /// staggered, i.e. in [`PassKind::Step`] and [`PassKind::Synchronize`]
    /// passes). Use `particles.id` for stable identities.
    fn apply(&mut self, pass: &ForcePass, particles: &ParticleSet, force: &mut [DVec2]);
}

/// No external forces.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoExternalForces;

impl ExternalForces for NoExternalForces {
    const ACTIVE: bool = false;
    fn apply(&mut self, _: &ForcePass, _: &ParticleSet, _: &mut [DVec2]) {}
}
