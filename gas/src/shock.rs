//! Normal-shock (Rankine–Hugoniot) relations for the incident shock leaving
//! the shock tube, its reflection off an end wall, the ideal shock-tube
//! relation between the driver pressure and the incident Mach number, and the
//! named mappings between incident Mach number and the loading overpressure
//! Δp0 used by shockjet (both directions).
//!
//! Incident shock of Mach number M_s = W/c1 running into quiescent gas
//! (state 1) of an ideal gas with ratio of specific heats γ (e.g. Anderson,
//! *Modern Compressible Flow*, 3rd ed., §7.2; Toro §3.1.3):
//! ```text
//! p2/p1 = 1 + 2γ/(γ+1) (M_s² − 1)
//! ρ2/ρ1 = (γ+1) M_s² / ((γ−1) M_s² + 2)
//! T2/T1 = (p2/p1) / (ρ2/ρ1)
//! u2    = 2 c1/(γ+1) (M_s − 1/M_s)        (gas velocity behind the shock)
//! ```
//! Reflection off a closed end wall brings the gas to rest (state 5). In the
//! frame of the gas behind the incident shock the reflected shock must stop a
//! stream of speed u2, i.e. u2 = f_2(p5) with Toro's shock function
//! `f_2(p) = (p − p2) √(A2/(p + B2))`, A2 = 2/((γ+1)ρ2), B2 = (γ−1)/(γ+1) p2.
//! Eliminating u2 and ρ2 with the incident relations gives the classical
//! closed form (e.g. Gaydon & Hurle, *The Shock Tube in High-Temperature
//! Chemical Physics*, 1963, ch. 2; Anderson §7.6):
//! ```text
//! p5/p2 = ((3γ−1) p2/p1 − (γ−1)) / ((γ−1) p2/p1 + (γ+1))
//! ```
//! with limits p5/p2 → 1 + 2(p2/p1 − 1) (acoustic doubling) for weak shocks and
//! p5/p2 → (3γ−1)/(γ−1) = 8 for γ = 1.4 for strong ones. The reflected-shock
//! Mach number relative to gas 2 follows from the normal-shock pressure ratio.
//!
//! The ideal shock tube (driver gas 4 at rest, same gas and temperature as the
//! driven gas 1, diaphragm removed at t = 0; Anderson §7.8, Gaydon & Hurle
//! ch. 2) matches the pressure and velocity behind the incident shock with the
//! driver's rarefaction, `u2 = 2c4/(γ−1) (1 − (p2/p4)^((γ−1)/2γ))`; with
//! c4 = c1 and u2, p2 from the incident relations:
//! ```text
//! p4/p1 = (1 + 2γ/(γ+1)(M_s² − 1)) · (1 − (γ−1)/(γ+1) (M_s − 1/M_s))^(−2γ/(γ−1))
//! ```
//! M_s grows with p4/p1 without bound in p4 but below the limit
//! `M_s − 1/M_s = (γ+1)/(γ−1)` (M_s < 6.16 for γ = 1.4). Read as the driver
//! overpressure, the paper's Δp0 = 1.52 and 6.67 bar give M_s ≈ 1.22 and 1.52
//! over 1 atm, close to the Mach numbers 1.07–1.48 measured at the tube exit
//! (real tubes lose strength to wall friction, heat loss and diaphragm
//! opening), which is why `shock-tube-driver` is the reading under which the
//! paper's two quotes agree.

use std::fmt;

use crate::eos::Primitive;

/// Standard atmosphere pressure p1 (Pa).
pub const P_ATM: f64 = 101_325.0;
/// Default ambient temperature T1 (K).
pub const T_AMBIENT: f64 = 293.0;
/// Specific gas constant of dry air R (J/(kg K)).
pub const R_AIR: f64 = 287.05;
/// Ratio of specific heats of air γ.
pub const GAMMA_AIR: f64 = 1.4;

/// Errors of the shock relations: always bad input, named and with its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShockError {
    #[error("{name} = {value}: allowed range {range}")]
    OutOfRange {
        name: &'static str,
        value: f64,
        range: String,
    },
}

impl From<ShockError> for crate::GasError {
    /// Refused input of the solver's own kind ([`crate::GasError::Invalid`]).
    fn from(e: ShockError) -> Self {
        match e {
            ShockError::OutOfRange { name, value, range } => {
                crate::GasError::invalid(name, value, range)
            }
        }
    }
}

fn check(name: &'static str, value: f64, ok: bool, range: &str) -> Result<(), ShockError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(ShockError::OutOfRange {
            name,
            value,
            range: range.to_string(),
        })
    }
}

/// The quiescent gas ahead of the incident shock (state 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AmbientGas {
    /// Pressure p1 (Pa).
    pub pressure: f64,
    /// Temperature T1 (K).
    pub temperature: f64,
    /// Specific gas constant R (J/(kg K)).
    pub gas_constant: f64,
    /// Ratio of specific heats γ.
    pub gamma: f64,
}

impl Default for AmbientGas {
    /// Air at 1 atm and 293 K.
    fn default() -> Self {
        Self {
            pressure: P_ATM,
            temperature: T_AMBIENT,
            gas_constant: R_AIR,
            gamma: GAMMA_AIR,
        }
    }
}

impl AmbientGas {
    /// Check every field is physical.
    pub fn validate(&self) -> Result<(), ShockError> {
        check(
            "ambient pressure (Pa)",
            self.pressure,
            self.pressure > 0.0,
            "> 0",
        )?;
        check(
            "ambient temperature (K)",
            self.temperature,
            self.temperature > 0.0,
            "> 0",
        )?;
        check(
            "gas constant (J/(kg K))",
            self.gas_constant,
            self.gas_constant > 0.0,
            "> 0",
        )?;
        check("gamma", self.gamma, self.gamma > 1.0, "> 1")
    }

    /// Density ρ1 = p1/(R T1) (kg/m³).
    pub fn density(&self) -> f64 {
        self.pressure / (self.gas_constant * self.temperature)
    }

    /// Sound speed c1 = √(γ R T1) (m/s).
    pub fn sound_speed(&self) -> f64 {
        (self.gamma * self.gas_constant * self.temperature).sqrt()
    }

    /// The gas at rest as a solver state (ρ1 kg/m³, u = v = 0, p1 Pa).
    pub fn primitive(&self) -> Primitive {
        Primitive::new(self.density(), 0.0, self.pressure)
    }
}

/// A uniform gas state behind a shock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShockedGas {
    /// Pressure (Pa).
    pub pressure: f64,
    /// Density (kg/m³).
    pub density: f64,
    /// Temperature (K).
    pub temperature: f64,
    /// Gas velocity in the laboratory frame (m/s), positive along the incident shock.
    pub velocity: f64,
    /// Sound speed (m/s).
    pub sound_speed: f64,
}

impl ShockedGas {
    /// As a solver state: ρ (kg/m³), u = `velocity` along the incident shock
    /// (m/s), v = 0, p (Pa).
    pub fn primitive(&self) -> Primitive {
        Primitive::new(self.density, self.velocity, self.pressure)
    }
}

/// Incident shock and its end-wall reflection for one incident Mach number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalShock {
    /// Incident shock Mach number M_s = W/c1.
    pub mach: f64,
    /// Gas ahead of the shock (state 1).
    pub ambient: AmbientGas,
    /// Incident shock speed W (m/s).
    pub shock_speed: f64,
    /// State 2 behind the incident shock.
    pub post_shock: ShockedGas,
    /// Reflected shock Mach number relative to state 2, M_R = (W_R + u2)/c2.
    pub reflected_mach: f64,
    /// Reflected shock speed in the laboratory frame W_R (m/s), moving against the incident one.
    pub reflected_shock_speed: f64,
    /// State 5 behind the reflected shock (at rest).
    pub reflected: ShockedGas,
}

impl NormalShock {
    /// Incident shock of Mach `mach` (≥ 1; M = 1 is the acoustic limit)
    /// into `ambient` gas, and its reflection off a closed end wall.
    pub fn new(mach: f64, ambient: AmbientGas) -> Result<Self, ShockError> {
        ambient.validate()?;
        check("shock Mach number", mach, mach >= 1.0, ">= 1")?;
        let g = ambient.gamma;
        let (p1, r) = (ambient.pressure, ambient.gas_constant);
        let rho1 = ambient.density();
        let c1 = ambient.sound_speed();
        let m2 = mach * mach;
        let p2 = p1 * (1.0 + 2.0 * g / (g + 1.0) * (m2 - 1.0));
        let rho2 = rho1 * (g + 1.0) * m2 / ((g - 1.0) * m2 + 2.0);
        let t2 = p2 / (rho2 * r);
        let u2 = 2.0 * c1 / (g + 1.0) * (mach - 1.0 / mach);
        let c2 = (g * p2 / rho2).sqrt();
        let y = p2 / p1;
        let p5 = p2 * ((3.0 * g - 1.0) * y - (g - 1.0)) / ((g - 1.0) * y + (g + 1.0));
        // Reflected shock Mach number from its own pressure ratio p5/p2.
        let mr = (1.0 + (g + 1.0) / (2.0 * g) * (p5 / p2 - 1.0)).sqrt();
        let rho5 = rho2 * (g + 1.0) * mr * mr / ((g - 1.0) * mr * mr + 2.0);
        let t5 = p5 / (rho5 * r);
        Ok(Self {
            mach,
            ambient,
            shock_speed: mach * c1,
            post_shock: ShockedGas {
                pressure: p2,
                density: rho2,
                temperature: t2,
                velocity: u2,
                sound_speed: c2,
            },
            reflected_mach: mr,
            reflected_shock_speed: mr * c2 - u2,
            reflected: ShockedGas {
                pressure: p5,
                density: rho5,
                temperature: t5,
                velocity: 0.0,
                sound_speed: (g * p5 / rho5).sqrt(),
            },
        })
    }

    /// Overpressure behind the incident shock p2 − p1 (Pa).
    pub fn incident_overpressure(&self) -> f64 {
        self.post_shock.pressure - self.ambient.pressure
    }

    /// Overpressure behind the reflected shock p5 − p1 (Pa).
    pub fn reflected_overpressure(&self) -> f64 {
        self.reflected.pressure - self.ambient.pressure
    }
}

/// Driver-to-driven pressure ratio p4/p1 of the ideal shock tube (same gas,
/// equal temperatures) that launches an incident shock of Mach `mach` (≥ 1)
/// in a gas of ratio of specific heats `gamma` (> 1); +∞ at and beyond the
/// limiting Mach number [`shock_tube_mach_limit`].
pub fn driver_pressure_ratio(mach: f64, gamma: f64) -> f64 {
    let g = gamma;
    let p21 = 1.0 + 2.0 * g / (g + 1.0) * (mach * mach - 1.0);
    let expansion = 1.0 - (g - 1.0) / (g + 1.0) * (mach - 1.0 / mach);
    if expansion <= 0.0 {
        return f64::INFINITY;
    }
    p21 * expansion.powf(-2.0 * g / (g - 1.0))
}

/// Limiting incident Mach number of the ideal shock tube as p4/p1 → ∞:
/// the root of `M − 1/M = (γ+1)/(γ−1)` (6.16 for γ = 1.4).
pub fn shock_tube_mach_limit(gamma: f64) -> f64 {
    let x = (gamma + 1.0) / (gamma - 1.0);
    0.5 * (x + (x * x + 4.0).sqrt())
}

/// Incident Mach number of the ideal shock tube with driver-to-driven
/// pressure ratio `p4_over_p1` (≥ 1; same gas, equal temperatures): the root
/// of [`driver_pressure_ratio`] by Brent's method on `ln(p4/p1)`, bracketed
/// by M = 1 and the limit Mach number (the function is monotone there, so the
/// bracket cannot fail). Relative accuracy ~1e-14.
pub fn shock_tube_mach(p4_over_p1: f64, gamma: f64) -> Result<f64, ShockError> {
    check("gamma", gamma, gamma > 1.0, "> 1")?;
    check(
        "driver pressure ratio p4/p1",
        p4_over_p1,
        p4_over_p1 >= 1.0,
        ">= 1 (the driver at or above the driven pressure)",
    )?;
    if p4_over_p1 == 1.0 {
        return Ok(1.0);
    }
    let g = gamma;
    let k = (g - 1.0) / (g + 1.0);
    let target = p4_over_p1.ln();
    // ln(p4/p1) without overflow near the limit Mach number.
    let ln_ratio = |m: f64| {
        let p21 = 1.0 + 2.0 * g / (g + 1.0) * (m * m - 1.0);
        p21.ln() - 2.0 * g / (g - 1.0) * (1.0 - k * (m - 1.0 / m)).ln()
    };
    // Upper end where the expansion factor is 1e-12: ln(p4/p1) ≈ 197 there
    // for γ = 1.4 (p4/p1 ≈ 1e85, 138 or 1e60 for γ = 5/3), far beyond any
    // physical driver; a larger ratio is refused with the bracket's range.
    let x = (1.0 - 1e-12) / k;
    let m_hi = 0.5 * (x + (x * x + 4.0).sqrt());
    crate::exact::root::brent(|m| ln_ratio(m) - target, 1.0, m_hi, 1e-15).ok_or(
        ShockError::OutOfRange {
            name: "driver pressure ratio p4/p1",
            value: p4_over_p1,
            range: format!("[1, {:e}]", ln_ratio(m_hi).exp()),
        },
    )
}

/// The shock-tube driver gas at rest: pressure `ambient.pressure +
/// driver_overpressure` (Pa; the overpressure ≥ 0 and finite), the ambient
/// temperature and gas, so ρ4 = p4/(R T1).
pub fn driver_state(
    driver_overpressure: f64,
    ambient: &AmbientGas,
) -> Result<Primitive, ShockError> {
    ambient.validate()?;
    check(
        "driver overpressure (Pa)",
        driver_overpressure,
        driver_overpressure >= 0.0,
        ">= 0",
    )?;
    let p4 = ambient.pressure + driver_overpressure;
    Ok(Primitive::new(
        p4 / (ambient.gas_constant * ambient.temperature),
        0.0,
        p4,
    ))
}

/// Incident Mach number range of the experiments of Xue et al. (2018), and the
/// overpressures "measured at the tube exit" quoted with it (Pa). The paper
/// (Sec. 2, citing its Ref. 12) gives only the two end points: M 1.07 → 1.52 bar
/// and M 1.48 → 6.67 bar; in between we interpolate linearly in M, the only
/// assumption-free choice with two points. Outside [1.07, 1.48] it is refused.
pub const XUE2018_MEASURED: [(f64, f64); 2] = [(1.07, 1.52e5), (1.48, 6.67e5)];

/// How an incident Mach number becomes the loading overpressure Δp0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MachToOverpressure {
    /// Δp0 = p2 − p1 behind the incident shock (Rankine–Hugoniot).
    RankineHugoniot,
    /// Δp0 = p5 − p1 behind the shock reflected off a closed end wall.
    Reflected,
    /// The overpressures Xue et al. (2018) quote for their shock tube exit
    /// (table [`XUE2018_MEASURED`], linear in M, refused outside its range).
    Xue2018Measured,
    /// Δp0 = p4 − p1, the overpressure of the shock tube's driver section that
    /// launches the incident shock (ideal shock tube, same gas at equal
    /// temperature: [`driver_pressure_ratio`]).
    ShockTubeDriver,
}

impl MachToOverpressure {
    /// All mappings, in the order of [`Self::name`] listings.
    pub const ALL: [Self; 4] = [
        Self::RankineHugoniot,
        Self::Reflected,
        Self::Xue2018Measured,
        Self::ShockTubeDriver,
    ];

    /// Name used in every output and accepted by [`Self::from_name`].
    pub fn name(&self) -> &'static str {
        match self {
            Self::RankineHugoniot => "rankine-hugoniot",
            Self::Reflected => "rankine-hugoniot-reflected",
            Self::Xue2018Measured => "xue2018-measured",
            Self::ShockTubeDriver => "shock-tube-driver",
        }
    }

    /// Parse a name; the error lists the allowed names.
    pub fn from_name(name: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                let names: Vec<_> = Self::ALL.iter().map(|m| m.name()).collect();
                format!(
                    "unknown Mach -> overpressure mapping '{name}': allowed {}",
                    names.join(", ")
                )
            })
    }

    /// Loading overpressure Δp0 (Pa) for incident Mach `mach` into `ambient`.
    pub fn overpressure(&self, mach: f64, ambient: AmbientGas) -> Result<f64, ShockError> {
        match self {
            Self::RankineHugoniot => Ok(NormalShock::new(mach, ambient)?.incident_overpressure()),
            Self::Reflected => Ok(NormalShock::new(mach, ambient)?.reflected_overpressure()),
            Self::Xue2018Measured => {
                let [(m0, p0), (m1, p1)] = XUE2018_MEASURED;
                check(
                    "shock Mach number (xue2018-measured table)",
                    mach,
                    (m0..=m1).contains(&mach),
                    &format!("[{m0}, {m1}] (the paper's measured range)"),
                )?;
                Ok(p0 + (p1 - p0) * (mach - m0) / (m1 - m0))
            }
            Self::ShockTubeDriver => {
                ambient.validate()?;
                check("shock Mach number", mach, mach >= 1.0, ">= 1")?;
                let limit = shock_tube_mach_limit(ambient.gamma);
                check(
                    "shock Mach number (shock-tube-driver)",
                    mach,
                    mach < limit,
                    &format!("[1, {limit}) (the ideal shock tube's limit as p4/p1 -> inf)"),
                )?;
                Ok(ambient.pressure * (driver_pressure_ratio(mach, ambient.gamma) - 1.0))
            }
        }
    }

    /// The inverse: incident Mach number for the loading overpressure
    /// `overpressure` (Pa, ≥ 0) over `ambient`. Closed forms for
    /// `rankine-hugoniot` (`M² = 1 + (γ+1)/(2γ) Δp0/p1`), the reflected shock
    /// (the quadratic for p2/p1 of the reflected-shock relation) and the
    /// measured table (linear, refused outside [1.52, 6.67] bar); a bracketed
    /// root find for `shock-tube-driver` ([`shock_tube_mach`]).
    pub fn mach(&self, overpressure: f64, ambient: AmbientGas) -> Result<f64, ShockError> {
        ambient.validate()?;
        check(
            "loading overpressure (Pa)",
            overpressure,
            overpressure >= 0.0,
            ">= 0",
        )?;
        let g = ambient.gamma;
        let mach_of_p21 = |y: f64| (1.0 + (g + 1.0) / (2.0 * g) * (y - 1.0)).sqrt();
        match self {
            Self::RankineHugoniot => Ok(mach_of_p21(1.0 + overpressure / ambient.pressure)),
            Self::Reflected => {
                // p5/p1 = y((3γ−1)y − (γ−1))/((γ−1)y + γ+1) with y = p2/p1:
                // (3γ−1)y² − (γ−1)(1+R)y − (γ+1)R = 0, positive root.
                let r = 1.0 + overpressure / ambient.pressure;
                let (a, b) = (3.0 * g - 1.0, (g - 1.0) * (1.0 + r));
                let y = (b + (b * b + 4.0 * a * (g + 1.0) * r).sqrt()) / (2.0 * a);
                Ok(mach_of_p21(y))
            }
            Self::Xue2018Measured => {
                let [(m0, p0), (m1, p1)] = XUE2018_MEASURED;
                check(
                    "loading overpressure (xue2018-measured table, Pa)",
                    overpressure,
                    (p0..=p1).contains(&overpressure),
                    &format!("[{p0:e}, {p1:e}] (the paper's quoted range)"),
                )?;
                Ok(m0 + (m1 - m0) * (overpressure - p0) / (p1 - p0))
            }
            Self::ShockTubeDriver => shock_tube_mach(1.0 + overpressure / ambient.pressure, g),
        }
    }
}

impl std::str::FromStr for MachToOverpressure {
    type Err = String;

    /// Same as [`MachToOverpressure::from_name`].
    fn from_str(s: &str) -> Result<Self, String> {
        Self::from_name(s)
    }
}

impl fmt::Display for MachToOverpressure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exact::riemann::SelfSimilar;
    use crate::exact::{ExactRiemann, State1D};

    fn air() -> AmbientGas {
        AmbientGas::default()
    }

    /// Normal-shock table for γ = 1.4 (NACA Report 1135, 1953; any gas-dynamics
    /// text): M = 2: p2/p1 = 4.500, ρ2/ρ1 = 2.667, T2/T1 = 1.688.
    #[test]
    fn mach_2_matches_normal_shock_table() {
        let s = NormalShock::new(2.0, air()).unwrap();
        let a = air();
        // Table values are exact fractions at M = 2: round-off.
        assert!((s.post_shock.pressure / a.pressure - 4.5).abs() < 1e-12);
        assert!((s.post_shock.density / a.density() - 8.0 / 3.0).abs() < 1e-12);
        assert!((s.post_shock.temperature / a.temperature - 1.6875).abs() < 1e-12);
        // u2 = 2c1/(γ+1)(M − 1/M) = 1.25 c1 for M = 2.
        assert!((s.post_shock.velocity / a.sound_speed() - 1.25).abs() < 1e-12);
        // Mass flux through the shock: ρ1 W = ρ2 (W − u2).
        let w = s.shock_speed;
        // Closed forms: the flux difference is round-off of terms ~ρ1 W; 1e-9 is loose, a wrong state is off by O(1).
        assert!(
            (a.density() * w - s.post_shock.density * (w - s.post_shock.velocity)).abs()
                < 1e-9 * a.density() * w
        );
    }

    /// Reflected shock: p5/p2 = 10/3 and M_R = √3 for M_s = 2, γ = 1.4 (from the
    /// closed form above), and independently the end wall as the symmetric Riemann
    /// problem (ρ2, u2, p2) | (ρ2, −u2, p2), whose exact star state is state 5.
    #[test]
    fn reflected_shock_matches_closed_form_and_wall_riemann_problem() {
        for mach in [1.07, 1.3, 1.48, 2.0, 3.0, 5.0] {
            let s = NormalShock::new(mach, air()).unwrap();
            let b = s.post_shock;
            let wall = ExactRiemann::new(
                State1D::new(b.density, b.velocity, b.pressure),
                State1D::new(b.density, -b.velocity, b.pressure),
                GAMMA_AIR,
            )
            .unwrap();
            let p5 = wall.p_star().unwrap();
            // The exact Riemann solver's p* (root tolerance 1e-15) against the closed form: 1e-10.
            assert!(
                (p5 - s.reflected.pressure).abs() < 1e-10 * p5,
                "M={mach}: {p5} vs {}",
                s.reflected.pressure
            );
            let (rho5, _) = wall.star_densities().unwrap();
            assert!((rho5 - s.reflected.density).abs() < 1e-10 * rho5);
            // Reflected shock speed: the wall problem's left shock moves at −W_R.
            let left_shock = wall.kinks()[0];
            // The shock speed from p* (1e-10) through √ and differences: 1e-9.
            assert!((left_shock + s.reflected_shock_speed).abs() < 1e-9 * s.reflected_shock_speed);
        }
        let s = NormalShock::new(2.0, air()).unwrap();
        // Exact fractions at M = 2: round-off (here and below).
        assert!((s.reflected.pressure / s.post_shock.pressure - 10.0 / 3.0).abs() < 1e-12);
        assert!((s.reflected_mach - 3f64.sqrt()).abs() < 1e-12);
        // T5/T1 = 2.5 exactly for M_s = 2 (p5/p1 = 15, ρ5/ρ1 = 6).
        assert!((s.reflected.temperature / T_AMBIENT - 2.5).abs() < 1e-12);
        // Strong-shock limit p5/p2 → (3γ−1)/(γ−1) = 8; at M = 1e4 the closed
        // form is 8 − 19.6/(0.4 p2/p1 + 2.4) = 8 − 4.2e-7.
        let s = NormalShock::new(1.0e4, air()).unwrap();
        // 8 − 4.2e-7 at M = 1e4 (see above): 1e-6.
        assert!((s.reflected.pressure / s.post_shock.pressure - 8.0).abs() < 1e-6);
        // Weak-shock limit: the reflected overpressure doubles the incident one.
        let s = NormalShock::new(1.0001, air()).unwrap();
        let ratio = s.reflected_overpressure() / s.incident_overpressure();
        // The ratio is 2 + O(M − 1), M − 1 = 1e-4 here: 1e-3.
        assert!((ratio - 2.0).abs() < 1e-3, "{ratio}");
    }

    /// The design figures (docs/gas-model.md, gas model): Rankine–Hugoniot gives
    /// 0.17–1.41 bar behind the incident shock and 0.37–4.2 bar reflected for
    /// M 1.07–1.48 (rounded as printed there).
    #[test]
    fn design_overpressure_ranges() {
        let rh = MachToOverpressure::RankineHugoniot;
        let rf = MachToOverpressure::Reflected;
        let bar = 1e5;
        let near = |v: f64, want: f64, half_unit: f64| (v / bar - want).abs() <= half_unit;
        assert!(near(rh.overpressure(1.07, air()).unwrap(), 0.17, 0.005));
        assert!(near(rh.overpressure(1.48, air()).unwrap(), 1.41, 0.005));
        assert!(near(rf.overpressure(1.07, air()).unwrap(), 0.37, 0.005));
        assert!(near(rf.overpressure(1.48, air()).unwrap(), 4.2, 0.05));
    }

    #[test]
    fn xue2018_table_interpolates_and_refuses_outside() {
        let m = MachToOverpressure::Xue2018Measured;
        assert_eq!(m.overpressure(1.07, air()).unwrap(), 1.52e5);
        assert_eq!(m.overpressure(1.48, air()).unwrap(), 6.67e5);
        let mid = m.overpressure(1.275, air()).unwrap();
        // Linear interpolation at the midpoint: round-off (1e-6 Pa of 4e5 Pa).
        assert!((mid - 0.5 * (1.52e5 + 6.67e5)).abs() < 1e-6);
        let err = m.overpressure(1.5, air()).unwrap_err().to_string();
        assert!(err.contains("1.07") && err.contains("1.48"), "{err}");
        assert!(m.overpressure(1.0, air()).is_err());
    }

    /// The issue's check values: read as the driver overpressure over 1 atm,
    /// 1.52 bar gives M ≈ 1.22 and 6.67 bar M ≈ 1.52 (quoted to two decimals,
    /// so within 0.005), and the forward map inverts the root find to
    /// round-off.
    #[test]
    fn shock_tube_driver_mapping_matches_the_quoted_mach_numbers() {
        let m = MachToOverpressure::ShockTubeDriver;
        let lo = m.mach(1.52e5, air()).unwrap();
        let hi = m.mach(6.67e5, air()).unwrap();
        assert!((lo - 1.22).abs() <= 0.005, "{lo}");
        assert!((hi - 1.52).abs() <= 0.005, "{hi}");
        for dp in [1.0, 1.52e5, 6.67e5, 1e7] {
            let mach = m.mach(dp, air()).unwrap();
            let back = m.overpressure(mach, air()).unwrap();
            assert!(
                (back - dp).abs() <= 1e-11 * (dp + P_ATM),
                "{dp} -> {mach} -> {back}"
            );
        }
        assert_eq!(m.mach(0.0, air()).unwrap(), 1.0);
        // Monotone and bounded by the limit Mach number (6.16 for γ = 1.4).
        let limit = shock_tube_mach_limit(GAMMA_AIR);
        assert!((limit - (3.0 + 10f64.sqrt())).abs() < 1e-14);
        let strong = shock_tube_mach(1e30, GAMMA_AIR).unwrap();
        assert!(strong < limit && strong > 5.0, "{strong}");
        assert!(m.overpressure(limit, air()).is_err());
        assert!(m.mach(-1.0, air()).is_err());
        assert!(shock_tube_mach(0.5, GAMMA_AIR)
            .unwrap_err()
            .to_string()
            .contains("p4/p1"));
    }

    /// The exact Riemann solver on the shock-tube problem (driver at rest at
    /// p4, T1 | driven gas at rest at p1, T1) gives the incident shock of the
    /// mapping's Mach number; its star pressure is the Rankine–Hugoniot p2.
    #[test]
    fn shock_tube_mach_agrees_with_the_exact_riemann_solver() {
        let a = air();
        let c1 = a.sound_speed();
        for dp in [0.2e5, 1.52e5, 6.67e5, 30e5] {
            let w4 = driver_state(dp, &a).unwrap();
            let tube = ExactRiemann::new(
                State1D::new(w4.rho, 0.0, w4.p),
                State1D::new(a.density(), 0.0, a.pressure),
                GAMMA_AIR,
            )
            .unwrap();
            let shock_speed = *tube.kinks().last().unwrap();
            let mach = MachToOverpressure::ShockTubeDriver.mach(dp, a).unwrap();
            assert!(
                (shock_speed / c1 - mach).abs() < 1e-9 * mach,
                "dp {dp}: exact {} vs {mach}",
                shock_speed / c1
            );
            let p2 = NormalShock::new(mach, a).unwrap().post_shock.pressure;
            assert!((tube.p_star().unwrap() - p2).abs() < 1e-9 * p2);
        }
    }

    #[test]
    fn every_mapping_inverts_its_forward_direction() {
        for m in MachToOverpressure::ALL {
            for mach in [1.07, 1.2, 1.48] {
                let dp = m.overpressure(mach, air()).unwrap();
                let back = m.mach(dp, air()).unwrap();
                assert!((back - mach).abs() < 1e-12, "{m}: {mach} -> {dp} -> {back}");
            }
        }
        // The reflected-shock quadratic: Mach 2 reflects to p5/p1 = 15.
        let r = MachToOverpressure::Reflected
            .mach(14.0 * P_ATM, air())
            .unwrap();
        assert!((r - 2.0).abs() < 1e-12, "{r}");
        assert!(MachToOverpressure::Xue2018Measured
            .mach(7e5, air())
            .is_err());
    }

    #[test]
    fn names_round_trip_and_bad_input_is_refused() {
        for m in MachToOverpressure::ALL {
            assert_eq!(MachToOverpressure::from_name(m.name()).unwrap(), m);
        }
        assert!(MachToOverpressure::from_name("bogus")
            .unwrap_err()
            .contains("xue2018-measured"));
        assert!(NormalShock::new(0.9, air()).is_err());
        assert!(NormalShock::new(f64::NAN, air()).is_err());
        let bad = AmbientGas {
            temperature: -1.0,
            ..air()
        };
        assert!(NormalShock::new(1.2, bad)
            .unwrap_err()
            .to_string()
            .contains("temperature"));
    }
}
