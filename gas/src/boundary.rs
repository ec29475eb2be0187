//! Radial (x) boundary conditions. The azimuthal (y) direction is always
//! periodic.
//!
//! Every condition is applied through one ghost cell per end whose state the
//! Riemann solver at the boundary face sees:
//! * [`Boundary::Transmissive`]: zero-gradient copy of the adjacent cell.
//! * [`Boundary::Reflecting`]: mirror image (normal velocity reversed); the
//!   face flux is then forced to carry no mass, energy or tangential momentum,
//!   so closed boxes conserve mass and energy to round-off.
//! * [`Boundary::Periodic`]: both ends must be periodic (planar grids).
//! * [`Boundary::AmbientOutflow`]: characteristic far-field condition: the
//!   outgoing Riemann invariant comes from the interior, the incoming one and
//!   (for inflow) the entropy and tangential velocity from the ambient state;
//!   supersonic outflow is transmissive. Waves leave with at most weak
//!   reflections, and the far field relaxes to the ambient pressure.
//! * [`Boundary::Inflow`]: a prescribed gas state history, either directly
//!   ([`InflowDrive::State`]) or from an overpressure history
//!   ([`InflowDrive::Overpressure`]). The ghost holds the exact solution at
//!   the face of the Riemann problem between that feed state and the
//!   adjacent cell (solved per row and stage), so what enters is what the
//!   exact wave pattern lets through, whatever approximate solver the
//!   interior uses; the interior acts back (reverse flow into the tube when
//!   the domain pressure exceeds the feed's, a sonic face when the exit
//!   chokes). Feeding the raw state to the approximate face solver instead
//!   was off by ~2.5 % in the delivered mass for subsonic feeds into the
//!   radial cell and launched the shock from a driver at rest 2.5 % too slow.
//!
//! # Which pressure the overpressure inflow fixes
//! [`InflowDrive::Overpressure`] fixes the **static** pressure of the feed gas
//! on the tube side of the face: at time t the ghost holds the
//! Rankine–Hugoniot state behind a normal shock that raises the ambient gas at
//! rest to `p_amb + Δp0(t)`, i.e. the gas behind the incident shock in the
//! tube (static pressure `p_amb + Δp0`, moving at the post-shock speed u2;
//! Δp0 = 0 gives the ambient gas at rest). Its stagnation pressure
//! `p2 (1 + (γ−1)/2 M2²)^(γ/(γ−1))` is higher and is not what Δp0 means.
//! Static, because Δp0 is the overpressure of the force loading (the cavity
//! gas's static push on the grains, `Δp0 π r²`) and what a wall transducer
//! at a tube exit reads; so a force run and a coupled run of the same Δp0(t)
//! are driven by the same pressure. Neither the face pressure nor the
//! pressure of the first cell is fixed: into a strongly divergent radial flow
//! the tube gas expands through the face's rarefaction, the inlet chokes
//! (sonic face) and the pressure next to r_0 falls below `p_amb + Δp0`, as a
//! real tube exit does. Imposing the static pressure at the face instead, with
//! the velocity from the interior wave curve, was tried and rejected: with
//! supersonic expansion downstream it feeds back on itself and the inlet
//! velocity runs away.
//!
//! # Inflow from a shock tube
//! * [`InflowDrive::incident_shock`]: the Rankine–Hugoniot state behind an
//!   incident shock of Mach M_s (the case key `inflow.mach`), for planar and
//!   radial grids alike. Above M_s ≈ 2.07 (γ = 1.4) this feed is supersonic:
//!   every characteristic enters and the interior cannot act back until its
//!   pressure stops the stream, which the Riemann solver also handles.
//! * [`InflowDrive::shock_tube_driver`]: the driver gas at rest (pressure
//!   `p1 + Δp0`, temperature T1): the face then solves the shock-tube problem
//!   itself (incident shock of the Mach number [`crate::shock::shock_tube_mach`]
//!   gives, contact, rarefaction into the driver), the reading of Δp0 under
//!   the `shock-tube-driver` mapping. A state at rest is subsonic for every
//!   p4, so this feed stays well posed at any Δp0: the exit state always comes
//!   from the face's Riemann problem (sonic at the face when the exit chokes).
//!
//! # Refused inflows
//! [`Boundaries::validate`] refuses, naming the end and the value, what the
//! boundary cannot deliver: a non-positive or non-finite density or pressure
//! (any history entry), a prescribed velocity pointing out of the domain
//! (u < 0 at the inner end, u > 0 at the outer end: that is an exit, not an
//! inflow, and it would leave the domain without the prescribed state ever
//! entering), and invalid overpressure histories (negative Δp0, see
//! [`OverpressureHistory::validate`]). The shock constructors refuse
//! M_s < 1 and negative driver overpressures.

use crate::eos::{IdealGas, Primitive};
use crate::error::GasError;
pub use crate::pressure_history::OverpressureHistory;
use crate::shock::{AmbientGas, NormalShock};

/// Prescribed inflow gas state history.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum StateHistory {
    /// The same state at all times.
    Constant(Primitive),
    /// Piecewise-linear in time (times s, strictly increasing), held
    /// constant outside the table.
    Table {
        /// Times, s.
        times: Vec<f64>,
        /// States at those times.
        states: Vec<Primitive>,
    },
}

impl StateHistory {
    /// State at time t (s).
    pub fn at(&self, t: f64) -> Primitive {
        match self {
            StateHistory::Constant(w) => *w,
            StateHistory::Table { times, states } => interpolate(
                times,
                t,
                |k| states[k],
                |a, b, s| Primitive {
                    rho: a.rho + (b.rho - a.rho) * s,
                    u: a.u + (b.u - a.u) * s,
                    v: a.v + (b.v - a.v) * s,
                    p: a.p + (b.p - a.p) * s,
                },
            ),
        }
    }

    /// Every state physical and its velocity pointing into the domain from
    /// `side` (an inflow whose gas leaves the domain cannot deliver it).
    fn validate(&self, side: Side) -> Result<(), GasError> {
        let states: &[Primitive] = match self {
            StateHistory::Constant(w) => std::slice::from_ref(w),
            StateHistory::Table { times, states } => {
                check_table("inflow state table", times, states.len())?;
                states
            }
        };
        let (end, allowed) = match side {
            Side::Inner => ("inner", "u >= 0 m/s (into the domain, along +r / +x)"),
            Side::Outer => ("outer", "u <= 0 m/s (into the domain, along -r / -x)"),
        };
        for (k, w) in states.iter().enumerate() {
            let name = format!("{end} inflow state {k}");
            w.validate(&name)?;
            let outward = match side {
                Side::Inner => w.u < 0.0,
                Side::Outer => w.u > 0.0,
            };
            if outward {
                return Err(GasError::invalid(
                    format!("{name} velocity u"),
                    format!("{} m/s (an exit, not an inflow)", w.u),
                    allowed,
                ));
            }
        }
        Ok(())
    }
}

fn check_table(name: &str, times: &[f64], n_values: usize) -> Result<(), GasError> {
    if times.is_empty() || times.len() != n_values {
        return Err(GasError::invalid(
            format!("{name} length"),
            format!("{} times, {} values", times.len(), n_values),
            "at least one entry and as many values as times",
        ));
    }
    if times.iter().any(|t| !t.is_finite()) || times.windows(2).any(|w| w[1] <= w[0]) {
        return Err(GasError::invalid(
            format!("{name} times"),
            format!("{times:?}"),
            "finite, strictly increasing",
        ));
    }
    Ok(())
}

fn interpolate<T: Copy>(
    times: &[f64],
    t: f64,
    value: impl Fn(usize) -> T,
    lerp: impl Fn(T, T, f64) -> T,
) -> T {
    let n = times.len();
    if t <= times[0] {
        return value(0);
    }
    if t >= times[n - 1] {
        return value(n - 1);
    }
    let k = times.partition_point(|&x| x <= t) - 1;
    let s = (t - times[k]) / (times[k + 1] - times[k]);
    lerp(value(k), value(k + 1), s)
}

/// What drives an inflow boundary.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum InflowDrive {
    /// Prescribed gas state history; `u` is the velocity along +r (+x), so an
    /// inflow at the inner boundary has u ≥ 0 and at the outer one u ≤ 0
    /// (the other sign is refused).
    State(StateHistory),
    /// Overpressure history over an ambient gas at rest: the ghost holds the
    /// Rankine–Hugoniot state behind a normal shock of pressure ratio
    /// `(p_amb + Δp0(t)) / p_amb` moving into the domain, so Δp0 fixes the
    /// feed's static pressure (see the module docs for why static).
    Overpressure {
        /// Δp0(t), Pa.
        history: OverpressureHistory,
        /// Ambient gas ahead of the shock (u, v ignored: at rest).
        ambient: Primitive,
    },
}

impl InflowDrive {
    /// Inflow at the inner end (r_0 or x_min) fed by the gas behind an
    /// incident shock of Mach number `mach` (≥ 1, dimensionless) running into
    /// `ambient` (p1 Pa, T1 K; [`AmbientGas::default`] is 1 atm, 293 K air):
    /// the constant Rankine–Hugoniot state 2 moving along +r (+x). At the
    /// outer end negate `u` of the state.
    pub fn incident_shock(mach: f64, ambient: &AmbientGas) -> Result<Self, GasError> {
        let s = NormalShock::new(mach, *ambient)?;
        Ok(InflowDrive::State(StateHistory::Constant(
            s.post_shock.primitive(),
        )))
    }

    /// Inflow from a shock tube's driver section: the driver gas at rest at
    /// pressure `p1 + driver_overpressure` (Pa, ≥ 0) and the ambient
    /// temperature T1 (the same gas, equal temperatures), so the face's
    /// Riemann problem against the ambient gas is the ideal shock tube and
    /// launches the incident shock of [`crate::shock::shock_tube_mach`].
    pub fn shock_tube_driver(
        driver_overpressure: f64,
        ambient: &AmbientGas,
    ) -> Result<Self, GasError> {
        let w = crate::shock::driver_state(driver_overpressure, ambient)?;
        Ok(InflowDrive::State(StateHistory::Constant(w)))
    }
}

/// Boundary condition at one radial (x) end.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub enum Boundary {
    /// Zero-gradient (supersonic-outflow style) extrapolation.
    #[default]
    Transmissive,
    /// Solid wall.
    Reflecting,
    /// Periodic (planar grids only; both ends).
    Periodic,
    /// Non-reflecting outflow to the given ambient state.
    AmbientOutflow(Primitive),
    /// Inflow from a prescribed history.
    Inflow(InflowDrive),
}

/// Boundary conditions of the two radial (x) ends.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Boundaries {
    /// At r_min (x_min).
    pub inner: Boundary,
    /// At r_max (x_max).
    pub outer: Boundary,
}

impl Boundaries {
    /// Same condition at both ends.
    pub fn both(b: Boundary) -> Self {
        Boundaries {
            inner: b.clone(),
            outer: b,
        }
    }

    /// Check the parameters and the periodic pairing; refuses inflows the
    /// boundary cannot deliver (see the module docs), naming the end.
    pub fn validate(&self, gas: &IdealGas) -> Result<(), GasError> {
        let _ = gas;
        let inner_p = matches!(self.inner, Boundary::Periodic);
        let outer_p = matches!(self.outer, Boundary::Periodic);
        if inner_p != outer_p {
            return Err(GasError::invalid(
                "boundaries",
                "periodic at one end only",
                "periodic at both ends or at neither",
            ));
        }
        for (b, side) in [(&self.inner, Side::Inner), (&self.outer, Side::Outer)] {
            match b {
                Boundary::AmbientOutflow(w) => w.validate("ambient outflow state")?,
                Boundary::Inflow(InflowDrive::State(h)) => h.validate(side)?,
                Boundary::Inflow(InflowDrive::Overpressure { history, ambient }) => {
                    history.validate()?;
                    ambient.validate("overpressure ambient state")?;
                }
                _ => {}
            }
        }
        Ok(())
    }
}

/// Rankine–Hugoniot state behind a normal shock of pressure ratio
/// `p2/p1 = (p1 + dp)/p1` running into gas `ahead` at rest (Toro 2009 §4.2):
/// `ρ2/ρ1 = ((γ+1)π + γ−1)/((γ−1)π + γ+1)`,
/// `u2 = (p2 − p1) sqrt(A/(p2 + B))`, `A = 2/((γ+1)ρ1)`, `B = (γ−1)p1/(γ+1)`.
/// Returns the state with the speed `u2 ≥ 0` along the shock motion.
pub fn post_shock_state(ahead: &Primitive, dp: f64, gas: &IdealGas) -> Primitive {
    let g = gas.gamma;
    let p1 = ahead.p;
    let p2 = p1 + dp.max(0.0);
    let pi = p2 / p1;
    let rho2 = ahead.rho * ((g + 1.0) * pi + (g - 1.0)) / ((g - 1.0) * pi + (g + 1.0));
    let a = 2.0 / ((g + 1.0) * ahead.rho);
    let b = (g - 1.0) / (g + 1.0) * p1;
    let u2 = (p2 - p1) * (a / (p2 + b)).sqrt();
    Primitive {
        rho: rho2,
        u: u2,
        v: 0.0,
        p: p2,
    }
}

/// Which end a ghost belongs to: the outward normal is −r at the inner end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    Inner,
    Outer,
}

/// Ghost state for the non-periodic, non-reflecting kinds (which are handled
/// by mirroring in the solver). `interior` is the adjacent interior cell.
pub(crate) fn ghost_state(
    b: &Boundary,
    side: Side,
    interior: Primitive,
    t: f64,
    gas: &IdealGas,
) -> Primitive {
    match b {
        Boundary::Transmissive | Boundary::Periodic | Boundary::Reflecting => interior,
        Boundary::Inflow(InflowDrive::State(h)) => exact_face(side, h.at(t), interior, gas),
        Boundary::Inflow(InflowDrive::Overpressure { history, ambient }) => {
            let mut w = post_shock_state(ambient, history.overpressure(t), gas);
            if side == Side::Outer {
                w.u = -w.u;
            }
            exact_face(side, w, interior, gas)
        }
        Boundary::AmbientOutflow(amb) => characteristic_outflow(side, interior, *amb, gas),
    }
}

/// Characteristic far-field state from the acoustic (linearised) invariants
/// with the interior impedance `Z = ρ_i c_i`: the outgoing invariant
/// `p + Z u_n` comes from the interior, the incoming `p − Z u_n` from the
/// ambient state; the density follows the interior isentrope for outflow and
/// the ambient one for inflow. A gas at rest at the ambient pressure gives
/// back exactly the interior state (no spurious flow at a contact).
fn characteristic_outflow(
    side: Side,
    interior: Primitive,
    ambient: Primitive,
    gas: &IdealGas,
) -> Primitive {
    let g = gas.gamma;
    let sgn = if side == Side::Outer { 1.0 } else { -1.0 };
    // Work in the outward-normal frame.
    let un_i = sgn * interior.u;
    let un_a = sgn * ambient.u;
    let c_i = gas.sound_speed(interior.rho, interior.p);
    if un_i >= c_i {
        return interior; // supersonic outflow: everything leaves
    }
    if un_i <= -c_i {
        return ambient; // supersonic inflow: everything enters
    }
    let z = interior.rho * c_i;
    let j_out = interior.p + z * un_i;
    let j_in = ambient.p - z * un_a;
    let p = (0.5 * (j_out + j_in)).max(1e-6 * ambient.p.min(interior.p));
    let un = (j_out - j_in) / (2.0 * z);
    let (rho, v) = if un >= 0.0 {
        (interior.rho * (p / interior.p).powf(1.0 / g), interior.v)
    } else {
        (ambient.rho * (p / ambient.p).powf(1.0 / g), ambient.v)
    };
    Primitive {
        rho,
        u: sgn * un,
        v,
        p,
    }
}

/// The exact Godunov state at the boundary face between the prescribed feed
/// (on the ghost side) and the adjacent interior cell: the exact Riemann
/// problem's solution at ξ = 0. Putting it in the ghost makes the face flux
/// what the exact solver would let through (any of the approximate solvers
/// returns the physical flux of a state against itself and nearly so at a
/// sonic face), instead of the approximate solver's answer for the whole
/// wave pattern: HLLC's own answer for a rarefaction through the face
/// (the driver gas at rest expanding into the tube, a feed accelerating
/// into a divergent flow) is off by a few per cent of the delivered mass
/// flux and launches the shock of a 6.67 bar driver 2.5 % too slow (M 1.49,
/// not 1.52). The tangential velocity is the feed's where gas enters (u*
/// into the domain), the interior's where it leaves.
fn exact_face(side: Side, feed: Primitive, interior: Primitive, gas: &IdealGas) -> Primitive {
    use crate::exact::{ExactRiemann, State1D};
    let (l, r) = match side {
        Side::Inner => (feed, interior),
        Side::Outer => (interior, feed),
    };
    let s1 = |w: Primitive| State1D::new(w.rho, w.u, w.p);
    match ExactRiemann::face_state(s1(l), s1(r), gas.gamma) {
        Ok((w, u_star)) if w.rho > 0.0 && w.p > 0.0 => Primitive {
            rho: w.rho,
            u: w.u,
            v: if u_star >= 0.0 { l.v } else { r.v },
            p: w.p,
        },
        // A vacuum at the face (or a non-finite interior cell, which the
        // step's own check reports): hand the feed to the face solver.
        _ => feed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn post_shock_state_satisfies_rankine_hugoniot() {
        let gas = IdealGas::default();
        let ahead = Primitive::new(1.204, 0.0, 101_325.0);
        let w = post_shock_state(&ahead, 0.5e5, &gas);
        // Shock speed from mass conservation, then momentum and energy jumps.
        let s = w.rho * w.u / (w.rho - ahead.rho);
        let mom_jump = (w.rho * w.u * (w.u - s) + w.p) - ahead.p;
        // Closed forms: the jumps are round-off of terms up to ~4 p·u; 1e-9 is loose, a wrong state is off by O(p·u).
        assert!(mom_jump.abs() < 1e-9 * ahead.p, "{mom_jump}");
        let e1 = gas.total_energy(&ahead);
        let e2 = gas.total_energy(&w);
        let en_jump = (e2 + w.p) * w.u - s * (e2 - e1);
        assert!(en_jump.abs() < 1e-9 * ahead.p * w.u, "{en_jump}");
        // Normal-shock Mach number: p2/p1 = 1 + 2γ/(γ+1)(M²−1).
        let m = s / gas.sound_speed(ahead.rho, ahead.p);
        let ratio = 1.0 + 2.0 * 1.4 / 2.4 * (m * m - 1.0);
        // Closed-form Rankine–Hugoniot: round-off.
        assert!((ratio - w.p / ahead.p).abs() < 1e-12);
    }

    #[test]
    fn outflow_of_ambient_is_ambient_and_histories_interpolate() {
        let gas = IdealGas::default();
        let amb = Primitive::new(1.0, 0.0, 1.0);
        let g = characteristic_outflow(Side::Outer, amb, amb, &gas);
        // Ambient in, ambient out: round-off of the characteristic relations.
        assert!((g.rho - 1.0).abs() < 1e-14 && g.u.abs() < 1e-14 && (g.p - 1.0).abs() < 1e-14);
        let h = OverpressureHistory::Table {
            times: vec![0.0, 1.0, 3.0],
            overpressures: vec![0.0, 2.0, 0.0],
        };
        assert_eq!(h.overpressure(0.5), 1.0);
        assert_eq!(h.overpressure(2.0), 1.0);
        assert_eq!(h.overpressure(5.0), 0.0);
        let e = OverpressureHistory::StepExponential {
            overpressure: 2.0,
            onset: 0.0,
            decay_time: 0.5,
        };
        // 2 e^(−1): round-off.
        assert!((e.overpressure(0.5) - 2.0 / std::f64::consts::E).abs() < 1e-15);
        assert!(OverpressureHistory::Table {
            times: vec![1.0, 0.5],
            overpressures: vec![1.0, 1.0]
        }
        .validate()
        .is_err());
        let s = StateHistory::Table {
            times: vec![0.0, 2.0],
            states: vec![
                Primitive::new(1.0, 0.0, 1.0),
                Primitive {
                    rho: 3.0,
                    u: 2.0,
                    v: -4.0,
                    p: 5.0,
                },
            ],
        };
        assert_eq!(
            s.at(1.0),
            Primitive {
                rho: 2.0,
                u: 1.0,
                v: -2.0,
                p: 3.0
            }
        );
    }

    #[test]
    fn inflows_the_boundary_cannot_deliver_are_refused_naming_the_end() {
        let gas = IdealGas::default();
        let amb = Primitive::new(1.2, 0.0, 1e5);
        let with = |inner: Boundary, outer: Boundary| Boundaries { inner, outer }.validate(&gas);
        let state = |w: Primitive| Boundary::Inflow(InflowDrive::State(StateHistory::Constant(w)));
        // Gas leaving through an inflow boundary: an exit, refused at either end.
        let e = with(
            state(Primitive::new(1.2, -50.0, 1e5)),
            Boundary::Transmissive,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("inner inflow state 0 velocity u") && e.contains("u >= 0"),
            "{e}"
        );
        let e = with(
            Boundary::Transmissive,
            state(Primitive::new(1.2, 50.0, 1e5)),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("outer inflow state 0 velocity u") && e.contains("u <= 0"),
            "{e}"
        );
        // Into the domain is fine at both ends, also supersonic (every
        // characteristic enters: the ghost imposes the whole state).
        with(
            state(Primitive::new(1.2, 900.0, 1e5)),
            state(Primitive::new(1.2, -900.0, 1e5)),
        )
        .unwrap();
        // Non-positive pressure or density anywhere in a table.
        let table = Boundary::Inflow(InflowDrive::State(StateHistory::Table {
            times: vec![0.0, 1.0],
            states: vec![amb, Primitive::new(1.2, 10.0, -1.0)],
        }));
        let e = with(table, Boundary::Transmissive).unwrap_err().to_string();
        assert!(e.contains("inner inflow state 1 pressure"), "{e}");
        assert!(with(state(Primitive::new(0.0, 1.0, 1e5)), Boundary::Transmissive).is_err());
        // Negative overpressure.
        let dp = |overpressure: f64| {
            Boundary::Inflow(InflowDrive::Overpressure {
                history: OverpressureHistory::Step {
                    overpressure,
                    onset: 0.0,
                },
                ambient: amb,
            })
        };
        let e = with(dp(-1e5), Boundary::Transmissive)
            .unwrap_err()
            .to_string();
        assert!(e.contains("overpressure.overpressure"), "{e}");
        with(dp(1e5), Boundary::Transmissive).unwrap();
        // Shock constructors: M < 1, negative driver overpressure.
        let air = AmbientGas::default();
        let e = InflowDrive::incident_shock(0.8, &air)
            .unwrap_err()
            .to_string();
        assert!(e.contains("Mach") && e.contains(">= 1"), "{e}");
        assert!(InflowDrive::shock_tube_driver(-1.0, &air).is_err());
        assert!(
            InflowDrive::incident_shock(1.5, &air).unwrap()
                != InflowDrive::shock_tube_driver(1e5, &air).unwrap()
        );
    }

    #[test]
    fn half_periodic_is_refused() {
        let b = Boundaries {
            inner: Boundary::Periodic,
            outer: Boundary::Transmissive,
        };
        assert!(b.validate(&IdealGas::default()).is_err());
    }
}
