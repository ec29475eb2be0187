//! Equation of state and the primitive/conserved variables of one cell.

use crate::error::{check_positive, GasError};

/// Calorically perfect (ideal) gas `p = (γ − 1) ρ e`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IdealGas {
    /// Ratio of specific heats γ = c_p/c_v (dimensionless, > 1; air 1.4).
    pub gamma: f64,
}

impl Default for IdealGas {
    /// Air, γ = 1.4.
    fn default() -> Self {
        IdealGas { gamma: 1.4 }
    }
}

impl IdealGas {
    /// Validated constructor: γ must lie in (1, 3] (monatomic gas is 5/3;
    /// values above 3 are not gases this solver is meant for).
    pub fn new(gamma: f64) -> Result<Self, GasError> {
        let g = IdealGas { gamma };
        g.validate()?;
        Ok(g)
    }

    /// Check γ ∈ (1, 3].
    pub fn validate(&self) -> Result<(), GasError> {
        if self.gamma.is_finite() && self.gamma > 1.0 && self.gamma <= 3.0 {
            Ok(())
        } else {
            Err(GasError::invalid("gamma", self.gamma, "(1, 3]"))
        }
    }

    /// Sound speed `c = sqrt(γ p / ρ)` in m/s for density kg/m³ and pressure Pa.
    #[inline]
    pub fn sound_speed(&self, rho: f64, p: f64) -> f64 {
        (self.gamma * p / rho).sqrt()
    }

    /// Total energy per unit volume `E = p/(γ−1) + ρ(u²+v²)/2`, J/m³.
    #[inline]
    pub fn total_energy(&self, w: &Primitive) -> f64 {
        w.p / (self.gamma - 1.0) + 0.5 * w.rho * (w.u * w.u + w.v * w.v)
    }

    /// Conserved gas variables per unit *gas* volume (not multiplied by α).
    pub fn conserved(&self, w: &Primitive) -> Conserved {
        Conserved {
            mass: w.rho,
            mom_r: w.rho * w.u,
            mom_t: w.rho * w.v,
            energy: self.total_energy(w),
        }
    }

    /// Primitive variables from conserved ones (per unit gas volume).
    pub fn primitive(&self, q: &Conserved) -> Primitive {
        let u = q.mom_r / q.mass;
        let v = q.mom_t / q.mass;
        Primitive {
            rho: q.mass,
            u,
            v,
            p: (self.gamma - 1.0) * (q.energy - 0.5 * (q.mom_r * u + q.mom_t * v)),
        }
    }

    /// Specific entropy function `s = p/ρ^γ` (Pa·(m³/kg)^γ), constant along
    /// smooth isentropic flow.
    #[inline]
    pub fn entropy_function(&self, w: &Primitive) -> f64 {
        w.p / w.rho.powf(self.gamma)
    }
}

/// Primitive gas state of one cell (gas values, not multiplied by α).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Primitive {
    /// Gas density, kg/m³.
    pub rho: f64,
    /// Radial (planar: x) velocity, m/s.
    pub u: f64,
    /// Azimuthal (planar: y, transverse) velocity, m/s.
    pub v: f64,
    /// Pressure, Pa.
    pub p: f64,
}

impl Primitive {
    /// State with zero transverse velocity.
    pub const fn new(rho: f64, u: f64, p: f64) -> Self {
        Primitive { rho, u, v: 0.0, p }
    }

    /// Refuse non-positive / non-finite density or pressure and non-finite
    /// velocities; `name` is used in the message (e.g. "--left").
    pub fn validate(&self, name: &str) -> Result<(), GasError> {
        check_positive(&format!("{name} density"), self.rho)?;
        check_positive(&format!("{name} pressure"), self.p)?;
        crate::error::check_finite(&format!("{name} velocity u"), self.u)?;
        crate::error::check_finite(&format!("{name} velocity v"), self.v)?;
        Ok(())
    }
}

/// Conserved gas variables of one cell, per unit volume: mass kg/m³,
/// momentum kg/(m²·s), total energy J/m³.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Conserved {
    /// Mass density, kg/m³.
    pub mass: f64,
    /// Radial (x) momentum density, kg/(m²·s).
    pub mom_r: f64,
    /// Azimuthal (y) momentum density, kg/(m²·s).
    pub mom_t: f64,
    /// Total energy density, J/m³.
    pub energy: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitive_conserved_round_trip() {
        let g = IdealGas::default();
        let w = Primitive {
            rho: 1.3,
            u: -20.0,
            v: 3.5,
            p: 1.0e5,
        };
        let back = g.primitive(&g.conserved(&w));
        // Primitive → conserved → primitive: round-off (u, v from ρu/ρ; p from E − ½ρu²).
        assert!((back.rho - w.rho).abs() < 1e-15 * w.rho);
        assert!((back.u - w.u).abs() < 1e-13);
        assert!((back.v - w.v).abs() < 1e-13);
        assert!((back.p - w.p).abs() < 1e-12 * w.p);
        // Air at 1 atm, 293 K: c ≈ 343 m/s (ρ = 1.204 kg/m³).
        let c = g.sound_speed(1.204, 101_325.0);
        // √(γp/ρ) = 343.25 m/s here; the textbook 343.1 at 293 K differs by ρ's rounding: 0.5.
        assert!((c - 343.1).abs() < 0.5, "c = {c}");
    }

    #[test]
    fn gamma_out_of_range_is_refused() {
        assert!(IdealGas::new(1.0).is_err());
        assert!(IdealGas::new(f64::NAN).is_err());
        assert!(IdealGas::new(1.4).is_ok());
    }
}
