//! The non-drag forces of the gas on a grain (pressure gradient, added mass)
//! and the exact update of a grain's velocity under a frozen linear drag.

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// The pressure-gradient force `F = −V_p ∇p` (N) on a grain of volume
/// `volume` (m³) in a gas pressure gradient `pressure_gradient` (Pa/m): the
/// resolved-scale pressure acting on the grain's surface (in a fluid at rest
/// under gravity, `∇p = ρ g` and this is Archimedes' buoyancy).
#[inline]
pub fn pressure_gradient_force(volume: f64, pressure_gradient: DVec2) -> DVec2 {
    -volume * pressure_gradient
}

/// Zuber's (1964) added-mass coefficient of a sphere in a suspension,
/// `C_m = ½ (1 + 2φ)/(1 − φ) = ½ (3 − 2α)/α` (–), `φ = 1 − α`: ½ for an
/// isolated sphere, rising as the neighbours crowd the displaced gas.
#[inline]
pub fn zuber_added_mass_coefficient(gas_fraction: f64) -> f64 {
    0.5 * (3.0 - 2.0 * gas_fraction) / gas_fraction
}

/// Whether and how the added-mass force is included (names as in the case
/// file). Default: off: the added mass is `C_m ρ/ρ_p` of the grain's mass,
/// 2·10⁻⁴ for sand in ambient air and below 10⁻³ behind this problem's
/// shocks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AddedMass {
    /// No added-mass force.
    #[default]
    None,
    /// Isolated sphere, `C_m = ½`.
    Isolated,
    /// Zuber's volume-fraction dependent [`zuber_added_mass_coefficient`].
    Zuber,
}

impl AddedMass {
    /// The added-mass coefficient `C_m` (–) at gas volume fraction
    /// `gas_fraction` ∈ (0, 1]; 0 when off.
    #[inline]
    pub fn coefficient(self, gas_fraction: f64) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Isolated => 0.5,
            Self::Zuber => zuber_added_mass_coefficient(gas_fraction),
        }
    }
}

/// The added mass `m_a = C_m ρ V_p` (kg) of a grain of volume `volume` (m³)
/// in gas of density `gas_density` (kg/m³), coefficient `coefficient` (–).
#[inline]
pub fn added_mass(coefficient: f64, gas_density: f64, volume: f64) -> f64 {
    coefficient * gas_density * volume
}

/// The added-mass force `F = m_a (Du/Dt − dv/dt)` (N): `added_mass` (kg) from
/// [`added_mass`], `gas_acceleration` the gas's material acceleration
/// `Du/Dt` at the grain (m/s²), `grain_acceleration` the grain's `dv/dt`
/// (m/s²).
///
/// The force depends on the grain's own acceleration. Implicitly, moving
/// `m_a dv/dt` to the left, `(m_p + m_a) dv/dt = F_other + m_a Du/Dt` is
/// stable for any density ratio; the explicit form (dv/dt one step late) is
/// stable only while `m_a < m_p`. The coupled mode uses the explicit form
/// through the DEM's force hook (the hook cannot change a grain's mass) and
/// refuses a grain whose `m_a` exceeds `m_p/2`; for sand in air `m_a/m_p` is
/// below 10⁻², even with Zuber's coefficient in a packing.
#[inline]
pub fn added_mass_force(
    added_mass: f64,
    gas_acceleration: DVec2,
    grain_acceleration: DVec2,
) -> DVec2 {
    added_mass * (gas_acceleration - grain_acceleration)
}

/// Particle response time of Stokes drag, `τ_p = ρ_p d² / (18 μ)` (s), for
/// grain density `grain_density` (kg/m³), diameter `diameter` (m) and gas
/// viscosity `gas_viscosity` (Pa·s): `m_p / (3π μ d)`.
#[inline]
pub fn response_time(grain_density: f64, diameter: f64, gas_viscosity: f64) -> f64 {
    grain_density * diameter * diameter / (18.0 * gas_viscosity)
}

/// The exact solution over `dt` (s) of `m dv/dt = β (u − v)` with the
/// exchange coefficient `coefficient` `β` (N·s/m), the gas velocity `u`
/// (m/s) and the mass `mass` (kg) frozen:
/// `v(dt) = u + (v − u) exp(−β dt / m)` (m/s). Unconditionally stable and
/// never overshoots `u`, however stiff the drag (`β dt/m ≫ 1` in the dense
/// packing); the momentum the gas gives up is `m (v(dt) − v)`. With added
/// mass, pass `m_p + m_a` and add `m_a Du/Dt` as a separate force.
#[inline]
pub fn relax_velocity(
    grain_velocity: DVec2,
    gas_velocity: DVec2,
    coefficient: f64,
    mass: f64,
    dt: f64,
) -> DVec2 {
    // exp_m1 keeps the small-step update accurate: 1 − e^−x = −expm1(−x).
    let approach = -(-coefficient * dt / mass).exp_m1();
    grain_velocity + (gas_velocity - grain_velocity) * approach
}
