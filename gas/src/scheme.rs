//! Scheme choices: slope limiter, Riemann solver, time integrator, CFL number.
//!
//! Each choice is an enum at set-up; the hot loops are monomorphised over the
//! limiter and Riemann solver (static dispatch through the small traits
//! [`SlopeLimiter`] and [`crate::riemann::RiemannFlux`]).

use crate::error::GasError;
use std::fmt;
use std::str::FromStr;

/// Slope limiter of the MUSCL reconstruction of primitive variables.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Limiter {
    /// Most diffusive TVD limiter.
    Minmod,
    /// van Leer's harmonic limiter.
    VanLeer,
    /// Monotonised central (van Leer 1977), least diffusive of the three.
    #[default]
    Mc,
}

/// Approximate Riemann solver for the face fluxes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum RiemannSolverKind {
    /// HLLC (Toro, Spruce & Speares 1994) with Einfeldt/Batten wave speeds.
    #[default]
    Hllc,
    /// HLL (Harten, Lax & van Leer 1983) with Einfeldt wave speeds (HLLE).
    Hll,
    /// Rusanov / local Lax–Friedrichs.
    Rusanov,
}

/// Time integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum TimeIntegrator {
    /// Two-stage strong-stability-preserving Runge–Kutta (Shu & Osher), two
    /// Riemann solves per face per step.
    SspRk2,
    /// Unsplit MUSCL–Hancock (van Leer 1984; Toro §14.4): a half-step
    /// predictor of the primitive variables, one Riemann solve per face per step.
    #[default]
    MusclHancock,
}

/// Complete scheme configuration.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SchemeConfig {
    /// Slope limiter.
    pub limiter: Limiter,
    /// Riemann solver.
    pub riemann: RiemannSolverKind,
    /// Time integrator.
    pub integrator: TimeIntegrator,
    /// Courant number in (0, 1]: `dt = cfl · min over cells and directions of
    /// Δx_d / (|u_d| + c)` (the Athena++ convention). In 1D any value in
    /// (0, 1] is stable; in 2D the directions add up, so keep cfl ≤ 0.5
    /// (measured: a circular Sod explosion runs clean at 0.6, shows
    /// undershoots with MUSCL–Hancock at 0.8 and fails even at first order
    /// at 1.0, which then stops with [`crate::GasError::NonPhysical`]).
    pub cfl: f64,
}

impl Default for SchemeConfig {
    /// MC limiter, HLLC, MUSCL–Hancock, CFL 0.4.
    fn default() -> Self {
        SchemeConfig {
            limiter: Limiter::default(),
            riemann: RiemannSolverKind::default(),
            integrator: TimeIntegrator::default(),
            cfl: 0.4,
        }
    }
}

impl fmt::Display for SchemeConfig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} + {} + {}, CFL {}",
            self.limiter, self.riemann, self.integrator, self.cfl
        )
    }
}

impl SchemeConfig {
    /// Check the CFL number lies in (0, 1].
    pub fn validate(&self) -> Result<(), GasError> {
        if self.cfl.is_finite() && self.cfl > 0.0 && self.cfl <= 1.0 {
            Ok(())
        } else {
            Err(GasError::invalid("cfl", self.cfl, "(0, 1]"))
        }
    }
}

macro_rules! text_enum {
    ($ty:ty, $what:literal, [$($name:literal $(| $alias:literal)* => $v:expr),+ $(,)?]) => {
        impl FromStr for $ty {
            type Err = GasError;
            fn from_str(s: &str) -> Result<Self, GasError> {
                match s.to_ascii_lowercase().as_str() {
                    $($name $(| $alias)* => Ok($v),)+
                    _ => Err(GasError::invalid($what, s, concat!("one of:" $(, " ", $name)+))),
                }
            }
        }
        impl fmt::Display for $ty {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                $(if *self == $v { return f.write_str($name); })+
                unreachable!()
            }
        }
    };
}

text_enum!(Limiter, "limiter", ["minmod" => Limiter::Minmod, "vanleer" | "van-leer" | "vl" => Limiter::VanLeer, "mc" => Limiter::Mc]);
text_enum!(RiemannSolverKind, "solver", ["hllc" => RiemannSolverKind::Hllc, "hll" | "hlle" => RiemannSolverKind::Hll, "rusanov" | "llf" => RiemannSolverKind::Rusanov]);
text_enum!(TimeIntegrator, "integrator", ["hancock" | "muscl-hancock" => TimeIntegrator::MusclHancock, "rk2" | "ssp-rk2" => TimeIntegrator::SspRk2]);

/// A slope limiter: given the one-sided differences `a = w_i − w_{i−1}` and
/// `b = w_{i+1} − w_i` (already scaled to the cell width on stretched grids),
/// return the limited undivided slope `Δw` of cell i.
///
/// All three keep the face values `w_i ± Δw/2` between the neighbouring cell
/// averages, so reconstructed densities and pressures stay positive.
pub trait SlopeLimiter: Send + Sync + Copy + 'static {
    /// Limited slope.
    fn slope(a: f64, b: f64) -> f64;
}

/// minmod(a, b).
#[derive(Clone, Copy)]
pub struct MinmodLimiter;
/// van Leer: 2ab/(a+b) for ab > 0.
#[derive(Clone, Copy)]
pub struct VanLeerLimiter;
/// MC: minmod(2a, 2b, (a+b)/2).
#[derive(Clone, Copy)]
pub struct McLimiter;

// Branch-free forms (selects), so the per-variable loops vectorise.

impl SlopeLimiter for MinmodLimiter {
    #[inline(always)]
    fn slope(a: f64, b: f64) -> f64 {
        let m = a.abs().min(b.abs());
        if a * b > 0.0 {
            m.copysign(a)
        } else {
            0.0
        }
    }
}

impl SlopeLimiter for VanLeerLimiter {
    #[inline(always)]
    fn slope(a: f64, b: f64) -> f64 {
        let ab = a * b;
        // a + b ≠ 0 whenever ab > 0; the other lane is discarded by the select.
        let s = 2.0 * ab / (a + b);
        if ab > 0.0 {
            s
        } else {
            0.0
        }
    }
}

impl SlopeLimiter for McLimiter {
    #[inline(always)]
    fn slope(a: f64, b: f64) -> f64 {
        let m = (0.5 * (a + b)).abs().min(2.0 * a.abs()).min(2.0 * b.abs());
        if a * b > 0.0 {
            m.copysign(a)
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limiters_match_definitions() {
        for (a, b) in [
            (1.0f64, 3.0f64),
            (3.0, 1.0),
            (-1.0, -0.2),
            (1.0, -1.0),
            (0.0, 2.0),
        ] {
            let mm = if a * b <= 0.0 {
                0.0
            } else {
                a.signum() * f64::min(a.abs(), b.abs())
            };
            assert_eq!(MinmodLimiter::slope(a, b), mm);
            let vl = if a * b <= 0.0 {
                0.0
            } else {
                2.0 * a * b / (a + b)
            };
            assert_eq!(VanLeerLimiter::slope(a, b), vl);
            let mc = if a * b <= 0.0 {
                0.0
            } else {
                a.signum() * f64::min(f64::min(2.0 * a.abs(), 2.0 * b.abs()), 0.5 * (a + b).abs())
            };
            // The same minimum, evaluated in another order: round-off.
            assert!((McLimiter::slope(a, b) - mc).abs() < 1e-15);
        }
        // TVD bound: |Δw|/2 never exceeds either one-sided difference's reach.
        assert_eq!(McLimiter::slope(1.0, 100.0), 2.0);
        assert_eq!(VanLeerLimiter::slope(1.0, 1.0), 1.0);
    }

    #[test]
    fn parse_and_validate() {
        assert_eq!("MC".parse::<Limiter>().unwrap(), Limiter::Mc);
        assert_eq!(
            "hll".parse::<RiemannSolverKind>().unwrap(),
            RiemannSolverKind::Hll
        );
        assert!("roe"
            .parse::<RiemannSolverKind>()
            .unwrap_err()
            .to_string()
            .contains("hllc"));
        assert_eq!(Limiter::VanLeer.to_string(), "vanleer");
        let mut s = SchemeConfig {
            cfl: 1.5,
            ..Default::default()
        };
        assert!(s.validate().unwrap_err().to_string().contains("(0, 1]"));
        s.cfl = 0.0;
        assert!(s.validate().is_err());
    }
}
