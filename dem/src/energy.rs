//! Energy account of the particle system.

/// Energies at the last synchronised time and cumulative transfers since the start (J).
///
/// Dissipation is booked per velocity kick with the kick's mean velocity, which makes
/// `Σ F·v̄ Δt` equal to the kinetic-energy change exactly; what remains in
/// [`EnergyAccount::budget_error`] is the O(dt²) error of velocity-Verlet in the
/// elastic normal work.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnergyAccount {
    /// Translational kinetic energy Σ ½ m v² (J).
    pub kinetic: f64,
    /// Rotational kinetic energy Σ ½ I ω² (J).
    pub rotational: f64,
    /// Energy stored in the normal springs, Σ (8/15) Y* √R* δ^(5/2) (J).
    pub elastic_normal: f64,
    /// Energy stored in the tangential springs, Σ ½ k_t δ_t² (J).
    pub elastic_tangential: f64,
    /// Energy removed by normal viscous damping (J), cumulative.
    pub dissipated_normal_damping: f64,
    /// Energy removed by tangential viscous damping (J), cumulative: while
    /// sticking, and while sliding under `CoulombCap::TotalNormal`.
    pub dissipated_tangential_damping: f64,
    /// Tangential work not stored and not damped (J), cumulative: sliding friction,
    /// plus the energy released when k_t = 8G*√(R*δ) changes under a fixed δ_t
    /// (the incremental Mindlin spring is not a potential) or a contact opens.
    pub dissipated_friction: f64,
    /// Work done on the particles by external forces (J), cumulative.
    pub external_work: f64,
    /// Total energy E_0 = kinetic + rotational + elastic at the start (J).
    pub initial_total: f64,
}

impl EnergyAccount {
    /// Elastic energy stored in contacts (J).
    pub fn elastic(&self) -> f64 {
        self.elastic_normal + self.elastic_tangential
    }

    /// Mechanical energy now: kinetic + rotational + elastic (J).
    pub fn total(&self) -> f64 {
        self.kinetic + self.rotational + self.elastic()
    }

    /// All dissipation so far (J).
    pub fn dissipated(&self) -> f64 {
        self.dissipated_normal_damping
            + self.dissipated_tangential_damping
            + self.dissipated_friction
    }

    /// |E_now − E_0 − W_ext + D| / scale, with scale = max(E_0, E_now, |W_ext|, D)
    /// (dimensionless; 0 when nothing moves).
    pub fn budget_error(&self) -> f64 {
        let residual = self.total() - self.initial_total - self.external_work + self.dissipated();
        let scale = self
            .initial_total
            .abs()
            .max(self.total().abs())
            .max(self.external_work.abs())
            .max(self.dissipated().abs());
        if scale == 0.0 {
            0.0
        } else {
            residual.abs() / scale
        }
    }
}
