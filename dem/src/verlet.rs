//! The velocity-Verlet update of one particle, written once: the kick, the
//! drift, the work the kick's force parts do (the energy account's transfers)
//! and the watch on the new speeds. Shared by the fused pass
//! ([`crate::kernel`], a full or half kick after the forces) and the half kick
//! with the stored force after a synchronisation (`System::half_kick_drift`), so
//! that both apply the same arithmetic to the bit. Everything is
//! `#[inline(always)]`, so that the kernel's loops run the arithmetic of the
//! copies these functions replaced, at their speed. The scheme and the energy account are described in
//! docs/model.md, §Integration and time step.

use glam::DVec2;

/// Velocity-Verlet kick by `dt_kick` (s): velocity `v` (m/s) and spin `omega`
/// (rad/s) of a particle with inverse mass `inv_mass` (1/kg) and inverse moment
/// of inertia `inv_inertia` (1/(kg m²)) under `force` (N) and `torque` (N m):
/// v + F (dt/m), ω + T (dt/I).
#[inline(always)]
pub(crate) fn kick(
    v: DVec2,
    omega: f64,
    force: DVec2,
    torque: f64,
    inv_mass: f64,
    inv_inertia: f64,
    dt_kick: f64,
) -> (DVec2, f64) {
    (
        v + force * (dt_kick * inv_mass),
        omega + torque * (dt_kick * inv_inertia),
    )
}

/// [`kick`] without any force or torque, for rows whose sums are exactly +0:
/// the same bits (+0 · dt/m is +0, as dt ≥ 0 and m > 0) without the loads and
/// multiplications.
#[inline(always)]
pub(crate) fn kick_free(v: DVec2, omega: f64) -> (DVec2, f64) {
    (v + DVec2::ZERO, omega + 0.0)
}

/// Drift of position `x` (m) at the kicked velocity `v` (m/s) by `dt` (s);
/// `None` keeps the position (a synchronisation).
#[inline(always)]
pub(crate) fn drift(x: DVec2, v: DVec2, dt: Option<f64>) -> DVec2 {
    match dt {
        Some(dt) => x + v * dt,
        None => x,
    }
}

/// The parts of the force on one particle that the energy account follows
/// (the sums over its contacts and walls, all on that particle).
#[derive(Debug, Clone, Copy, Default, serde::Serialize, serde::Deserialize)]
pub(crate) struct ForceParts {
    /// Normal damping force −n γ_n v_n (N).
    pub damp_normal: DVec2,
    /// Tangential force t f_t (N).
    pub tangential: DVec2,
    /// Its damping part t γ_t v_t (N) and that part's torque (N m).
    pub damp_tangential: DVec2,
    pub damp_torque: f64,
}

impl std::ops::AddAssign for ForceParts {
    #[inline(always)]
    fn add_assign(&mut self, o: ForceParts) {
        self.damp_normal += o.damp_normal;
        self.tangential += o.tangential;
        self.damp_tangential += o.damp_tangential;
        self.damp_torque += o.damp_torque;
    }
}

/// Work done by the force parts during kicks (J), summed over particles: the
/// energy account's transfers. Each kick books force · (mean of the velocities
/// before and after) × its duration, the midpoint rule that makes the
/// account of a velocity-Verlet step close to rounding for conservative forces.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct KickWork {
    /// Energy taken by the normal damping (J, ≥ 0 for a dissipative law).
    pub dissipated_normal: f64,
    /// Energy taken by the tangential damping (J).
    pub dissipated_tangential: f64,
    /// Work taken from the bodies by the whole tangential force and torque (J):
    /// damping, spring and sliding together (the friction share is what is left
    /// after the damping and the spring's stored energy).
    pub tangential_work: f64,
    /// Work of the external forces on the bodies (J).
    pub external_work: f64,
}

impl KickWork {
    /// Book one particle's kick of duration `dt_kick` (s) from velocity `v0`,
    /// spin `o0` to `v1`, `o1` (m/s, rad/s) under the contact parts `parts`, the
    /// whole torque `torque` (N m) and the external force `external` (N, `None`
    /// for none).
    #[inline(always)]
    pub fn book(
        &mut self,
        parts: &ForceParts,
        torque: f64,
        external: Option<DVec2>,
        (v0, o0): (DVec2, f64),
        (v1, o1): (DVec2, f64),
        dt_kick: f64,
    ) {
        let vb = 0.5 * (v0 + v1);
        let ob = 0.5 * (o0 + o1);
        self.dissipated_normal -= parts.damp_normal.dot(vb) * dt_kick;
        self.dissipated_tangential -=
            (parts.damp_tangential.dot(vb) + parts.damp_torque * ob) * dt_kick;
        self.tangential_work -= (parts.tangential.dot(vb) + torque * ob) * dt_kick;
        if let Some(f) = external {
            self.external_work += f.dot(vb) * dt_kick;
        }
    }

    /// Both sums, field by field.
    #[inline(always)]
    pub fn merge(&mut self, o: &KickWork) {
        self.dissipated_normal += o.dissipated_normal;
        self.dissipated_tangential += o.dissipated_tangential;
        self.tangential_work += o.tangential_work;
        self.external_work += o.external_work;
    }
}

/// The largest squared speed (m²/s²) among kicked velocities, and whether every
/// velocity and spin was finite: x − x is +0 for a finite x and NaN otherwise,
/// and a NaN stays in the probe sums (the running maximum alone would drop it, a
/// comparison with NaN being false). Cheaper per particle than testing
/// `is_finite` on each component.
#[derive(Debug, Default)]
pub(crate) struct SpeedWatch {
    max_speed2: f64,
    probe: DVec2,
    probe_spin: f64,
}

/// The largest of per-block squared speeds (m²/s²), NaN when one is NaN
/// (`f64::max` alone would drop it).
pub(crate) fn largest_speed2(speed2: &[f64]) -> f64 {
    speed2.iter().fold(0.0, |a: f64, &b| {
        if a.is_nan() || b.is_nan() {
            f64::NAN
        } else {
            a.max(b)
        }
    })
}

impl SpeedWatch {
    // x − x on purpose: it is NaN exactly when x is not finite.
    #[allow(clippy::eq_op)]
    #[inline(always)]
    pub fn see(&mut self, v: DVec2, omega: f64) {
        let speed2 = v.length_squared();
        self.max_speed2 = if speed2 > self.max_speed2 {
            speed2
        } else {
            self.max_speed2
        };
        self.probe += v - v;
        self.probe_spin += omega - omega;
    }

    /// The largest squared speed, NaN when something was not finite.
    pub fn largest(&self) -> f64 {
        if self.probe == DVec2::ZERO && self.probe_spin == 0.0 {
            self.max_speed2
        } else {
            f64::NAN
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Kick and drift against their definitions, with exactly representable
    /// numbers (so `==` is exact): v1 = v0 + F dt/m, ω1 = ω0 + T dt/I,
    /// x1 = x0 + v1 dt; a free kick is a kick with zero force, to the bit.
    #[test]
    fn kick_and_drift_are_velocity_verlet() {
        let (v1, o1) = kick(
            DVec2::new(1.0, -2.0),
            3.0,
            DVec2::new(4.0, 8.0),
            -2.0,
            0.5,
            0.25,
            0.5,
        );
        assert_eq!((v1, o1), (DVec2::new(2.0, 0.0), 2.75));
        assert_eq!(
            drift(DVec2::new(1.0, 1.0), v1, Some(0.25)),
            DVec2::new(1.5, 1.0)
        );
        assert_eq!(drift(DVec2::new(1.0, 1.0), v1, None), DVec2::new(1.0, 1.0));
        for (v, o) in [
            (DVec2::new(-0.0, 0.0), -0.0),
            (DVec2::new(1e-300, -3.0), 7.0),
        ] {
            let bits = |(v, o): (DVec2, f64)| (v.x.to_bits(), v.y.to_bits(), o.to_bits());
            assert_eq!(
                bits(kick_free(v, o)),
                bits(kick(v, o, DVec2::ZERO, 0.0, 2.0, 3.0, 1e-9))
            );
        }
    }

    /// The booked work is force · mean velocity × duration for each part; a
    /// damping force against the motion dissipates a positive amount.
    #[test]
    fn booked_work_is_force_times_mean_velocity() {
        let parts = ForceParts {
            damp_normal: DVec2::new(-2.0, 0.0),
            tangential: DVec2::new(0.0, 1.0),
            damp_tangential: DVec2::new(0.0, 0.5),
            damp_torque: 0.25,
        };
        let mut w = KickWork::default();
        let (v0, v1) = (DVec2::new(1.0, 2.0), DVec2::new(3.0, 0.0)); // mean (2, 1)
        let (o0, o1) = (1.0, 3.0); // mean 2
        w.book(
            &parts,
            0.5,
            Some(DVec2::new(1.0, 1.0)),
            (v0, o0),
            (v1, o1),
            0.5,
        );
        assert_eq!(w.dissipated_normal, 2.0 * 2.0 * 0.5);
        assert_eq!(w.dissipated_tangential, -(0.5 + 0.25 * 2.0) * 0.5);
        assert_eq!(w.tangential_work, -(1.0 + 0.5 * 2.0) * 0.5);
        assert_eq!(w.external_work, 3.0 * 0.5);
        let mut none = KickWork::default();
        none.book(&parts, 0.5, None, (v0, o0), (v1, o1), 0.5);
        assert_eq!(none.external_work.to_bits(), 0);
    }

    /// The watch reports the largest squared speed, and NaN for a NaN or an
    /// infinite velocity or spin anywhere among those seen.
    #[test]
    fn speed_watch_flags_non_finite_values() {
        let mut w = SpeedWatch::default();
        w.see(DVec2::new(3.0, 4.0), 1.0);
        w.see(DVec2::new(1.0, 0.0), -2.0);
        assert_eq!(w.largest(), 25.0);
        for (v, o) in [
            (DVec2::new(f64::NAN, 0.0), 0.0),
            (DVec2::new(0.0, f64::INFINITY), 0.0),
            (DVec2::ZERO, f64::NEG_INFINITY),
        ] {
            let mut w = SpeedWatch::default();
            w.see(DVec2::new(3.0, 4.0), 1.0);
            w.see(v, o);
            w.see(DVec2::new(1.0, 0.0), 0.0);
            assert!(w.largest().is_nan());
        }
    }
}
