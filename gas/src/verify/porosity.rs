//! Porosity (gas volume fraction α) checks.
//!
//! * Well-balanced rest state: uniform pressure at rest over a sharp α step
//!   and over an irregular α field (planar and 2D polar) stays at rest to
//!   round-off.
//! * A shock running into a porosity step α 1 → 0.45: the numerical solution
//!   against the exact α-step Riemann solution ([`crate::exact::alpha_step`]),
//!   positivity and no oscillation growth.
//!
//! The exact solution defines the non-conservative product at the step as the
//! limit of a smooth step (isentropic steady flow through it). A finite-volume
//! `p∇α` discretisation at a *sharp* step (one face) realises a different path
//! through the step and so converges to slightly different plateau states next
//! to it; the solver is therefore also run with the step smoothed (a linear
//! ramp over a width that shrinks like √Δx, so it is resolved by more and more
//! cells while vanishing), which does converge to the exact solution. Both
//! are measured; see [`shock_into_porosity_step`] for what is checked.

use super::riemann::fitted_order;
use super::{CheckRow, ConvergenceRecord, SuiteReport};
use crate::boundary::{Boundaries, Boundary};
use crate::eos::{IdealGas, Primitive};
use crate::error::GasError;
use crate::exact::riemann::SelfSimilar;
use crate::exact::{AlphaStepSolution, State1D};
use crate::grid::{Grid, RadialSpacing};
use crate::scheme::SchemeConfig;
use crate::solver::GasSolver;
use crate::verify::{edges, fill_orders};

/// Gas volume fraction left and right of the step.
pub const ALPHA_STEP: (f64, f64) = (1.0, 0.45);
/// Incident shock Mach number of the porosity-step test.
pub const STEP_SHOCK_MACH: f64 = 1.5;

/// Deterministic irregular α field in [0.3, 1): uniform numbers from a fixed
/// seed of the project's one generator family (PCG32, `rand_pcg`).
fn irregular_alpha(n: usize) -> Vec<f64> {
    use rand::Rng;
    let mut rng = rand_pcg::Pcg32::new(0x5EED, 54);
    (0..n).map(|_| 0.3 + 0.7 * rng.gen::<f64>()).collect()
}

fn rest_deviation(s: &GasSolver, p0: f64) -> (f64, f64) {
    let mut du: f64 = 0.0;
    let mut dp: f64 = 0.0;
    for w in s.primitives() {
        let c = (s.gas().gamma * w.p / w.rho).sqrt();
        du = du.max(w.u.hypot(w.v) / c);
        dp = dp.max((w.p - p0).abs() / p0);
    }
    (du, dp)
}

/// Rest state with uniform pressure over α fields, 400 steps each.
pub fn well_balanced_rest() -> Result<SuiteReport, GasError> {
    let gas = IdealGas::new(1.4)?;
    let scheme = SchemeConfig::default();
    let p0 = 1.0e5;
    let steps = 400;
    let mut report = SuiteReport::default();
    // Planar: sharp step 1 → 0.45 with a density jump (a contact at rest) and an irregular field.
    let n = 200;
    let grid = Grid::planar(0.0, 1.0, n)?;
    let step: Vec<f64> = grid
        .r_centres()
        .iter()
        .map(|&x| if x < 0.5 { ALPHA_STEP.0 } else { ALPHA_STEP.1 })
        .collect();
    let cases: Vec<(&str, Grid, Vec<f64>)> = vec![
        ("planar sharp step 1->0.45", grid.clone(), step),
        ("planar irregular alpha", grid, irregular_alpha(n)),
        (
            "polar 64x16 irregular alpha",
            Grid::polar(0.1, 1.0, 64, 16, RadialSpacing::Uniform)?,
            irregular_alpha(64 * 16),
        ),
    ];
    for (name, grid, alpha) in cases {
        let mut s = GasSolver::from_fn(
            grid,
            gas,
            scheme,
            Boundaries::both(Boundary::Reflecting),
            |x, _| Primitive::new(if x < 0.5 { 1.2 } else { 0.5 }, 0.0, p0),
            Some(&alpha),
        )?;
        for _ in 0..steps {
            s.step()?;
        }
        let (du, dp) = rest_deviation(&s, p0);
        // Round-off: p is recovered from αE/α each step, ~1e-16 relative; 400
        // steps of random-walk round-off stay far below 1e-12.
        report.rows.push(CheckRow::at_most(
            format!("well-balanced/{name}"),
            format!("max |u|/c after {steps} steps"),
            du,
            1e-12,
        ));
        report.rows.push(CheckRow::at_most(
            format!("well-balanced/{name}"),
            format!("max |p-p0|/p0 after {steps} steps"),
            dp,
            1e-12,
        ));
    }
    Ok(report)
}

/// The state behind a Mach `mach` shock into still gas (ρ, u, p) = (1, 0, 1).
pub fn post_shock_state(mach: f64, gamma: f64) -> State1D {
    let m2 = mach * mach;
    let p2 = 1.0 + 2.0 * gamma / (gamma + 1.0) * (m2 - 1.0);
    let rho2 = (gamma + 1.0) * m2 / ((gamma - 1.0) * m2 + 2.0);
    let u2 = 2.0 / (gamma + 1.0) * (mach - 1.0 / mach) * gamma.sqrt();
    State1D::new(rho2, u2, p2)
}

/// How the α step is represented on the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepShape {
    /// α jumps at one face.
    Sharp,
    /// Linear ramp of width `k·√Δx` (m) centred on the step.
    SqrtRamp { k: f64 },
}

/// Result of one α-step run.
#[derive(Debug, Clone, PartialEq)]
pub struct AlphaStepRun {
    pub cells: usize,
    /// L1(ρ) against the exact cell averages outside |x − x0| < exclusion (kg/m³).
    pub l1_rho_away: f64,
    /// L1(u) likewise (m/s).
    pub l1_u_away: f64,
    /// L1(p) likewise (Pa).
    pub l1_p_away: f64,
    /// Relative error of the mean pressure in the middle of the region between
    /// the reflected wave and the step (state A) against p_A.
    pub rel_err_p_upstream: f64,
    /// Relative error of the mean density in the middle of the region between
    /// the step and the contact (state B) against ρ_B.
    pub rel_err_rho_downstream: f64,
    /// Peak-to-peak density oscillation in the state-A window, (max − min)/mean.
    pub oscillation_upstream: f64,
    pub min_rho: f64,
    pub min_p: f64,
    pub wall_seconds: f64,
    pub cell_updates: u64,
    pub steps: u64,
    /// Cell centres (m), numerical density and exact averaged density (kg/m³).
    pub profile: Vec<(f64, f64, f64)>,
}

/// Exclusion half-width around the step for the "away from the step" error (m).
pub const STEP_EXCLUSION: f64 = 0.05;

/// Run the shock-into-porosity-step problem on [0, 1] with the step at 0.5.
pub fn run_alpha_step(
    cells: usize,
    shape: StepShape,
    scheme: SchemeConfig,
) -> Result<(AlphaStepRun, AlphaStepSolution, f64), GasError> {
    let gamma = 1.4;
    let (al, ar) = ALPHA_STEP;
    let x0 = 0.5;
    let left = post_shock_state(STEP_SHOCK_MACH, gamma);
    let right = State1D::new(1.0, 0.0, 1.0);
    let exact = AlphaStepSolution::new(left, right, al, ar, gamma).map_err(|e| {
        GasError::invalid(
            "alpha-step exact solution",
            e,
            "a supported wave configuration",
        )
    })?;
    let t_end = 0.35 / exact.kinks().iter().fold(0.0_f64, |m, s| m.max(s.abs()));
    let grid = Grid::planar(0.0, 1.0, cells)?;
    let dx = 1.0 / cells as f64;
    let alpha_of = |x: f64| match shape {
        StepShape::Sharp => {
            if x < x0 {
                al
            } else {
                ar
            }
        }
        StepShape::SqrtRamp { k } => {
            let half = 0.5 * k * dx.sqrt();
            let s = ((x - x0 + half) / (2.0 * half)).clamp(0.0, 1.0);
            al + (ar - al) * s
        }
    };
    let alpha: Vec<f64> = grid.r_centres().iter().map(|&x| alpha_of(x)).collect();
    let gas = IdealGas::new(gamma)?;
    let mut s = GasSolver::from_fn(
        grid,
        gas,
        scheme,
        Boundaries::both(Boundary::Transmissive),
        |x, _| {
            if x < x0 {
                Primitive::new(left.rho, left.u, left.p)
            } else {
                Primitive::new(right.rho, right.u, right.p)
            }
        },
        Some(&alpha),
    )?;
    let t0 = std::time::Instant::now();
    s.advance_to(t_end)?;
    let wall = t0.elapsed().as_secs_f64();
    let prim = s.primitives();
    let xc = s.grid().r_centres();
    let reference: Vec<State1D> = exact
        .cell_averages(&edges(1.0, cells), x0, t_end)
        .iter()
        .map(|c| c.primitive(gamma))
        .collect();
    let mut l1 = [0.0; 3];
    for (k, x) in xc.iter().enumerate() {
        if (x - x0).abs() >= STEP_EXCLUSION {
            l1[0] += (prim[k].rho - reference[k].rho).abs();
            l1[1] += (prim[k].u - reference[k].u).abs();
            l1[2] += (prim[k].p - reference[k].p).abs();
        }
    }
    // Normalised by the whole domain length (excluded cells contribute zero).
    let [l1_rho_away, l1_u_away, l1_p_away] = l1.map(|v| v / cells as f64);
    // Plateau windows: middle half of [x0 + s1 t, x0] and of [x0, x0 + u_c t].
    let kinks = exact.kinks();
    let s1 = kinks
        .iter()
        .copied()
        .filter(|&v| v < 0.0)
        .fold(0.0_f64, f64::min);
    let a_state = exact.step_left_state();
    let b_state = exact.step_right_state();
    let uc = kinks
        .iter()
        .copied()
        .filter(|&v| v > 0.0)
        .fold(f64::INFINITY, f64::min);
    let window_mean = |lo: f64, hi: f64, f: &dyn Fn(&Primitive) -> f64| {
        let v: Vec<f64> = xc
            .iter()
            .zip(&prim)
            .filter(|(x, _)| **x > lo && **x < hi)
            .map(|(_, w)| f(w))
            .collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    let p_up = window_mean(x0 + 0.75 * s1 * t_end, x0 + 0.25 * s1 * t_end, &|w| w.p);
    let rho_down = window_mean(x0 + 0.25 * uc * t_end, x0 + 0.75 * uc * t_end, &|w| w.rho);
    let (a_lo, a_hi) = (x0 + 0.75 * s1 * t_end, x0 + 0.25 * s1 * t_end);
    let window_a: Vec<f64> = xc
        .iter()
        .zip(&prim)
        .filter(|(x, _)| **x > a_lo && **x < a_hi)
        .map(|(_, w)| w.rho)
        .collect();
    let (lo, hi) = window_a
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let mean_a = window_a.iter().sum::<f64>() / window_a.len().max(1) as f64;
    let run = AlphaStepRun {
        cells,
        l1_rho_away,
        l1_u_away,
        l1_p_away,
        rel_err_p_upstream: (p_up - a_state.p).abs() / a_state.p,
        rel_err_rho_downstream: (rho_down - b_state.rho).abs() / b_state.rho,
        oscillation_upstream: (hi - lo) / mean_a,
        min_rho: prim.iter().fold(f64::INFINITY, |m, w| m.min(w.rho)),
        min_p: prim.iter().fold(f64::INFINITY, |m, w| m.min(w.p)),
        wall_seconds: wall,
        cell_updates: s.cell_updates(),
        steps: s.steps(),
        profile: xc
            .iter()
            .zip(prim.iter().zip(&reference))
            .map(|(x, (w, e))| (*x, w.rho, e.rho))
            .collect(),
    };
    Ok((run, exact, t_end))
}

/// Bound on the peak-to-peak density noise behind the slowly moving reflected shock.
pub const OSCILLATION_BOUND: f64 = 0.02;
/// Bound on the growth of that noise from the coarsest to the finest N.
pub const OSCILLATION_GROWTH_BOUND: f64 = 2.0;

/// Expected L1 order with the √Δx ramp is 1/2 (the ramp width sets the error
/// of the wave positions); measured 0.50–0.51 for N = 100..3200. Bound with 20 % slack.
pub const RAMP_MIN_ORDER: f64 = 0.4;

/// Width factor of the √Δx ramp: width = 0.5·√Δx (0.05 m at N = 100, 0.0125 m at N = 1600).
pub const RAMP_K: f64 = 0.5;

/// Shock (Mach 1.5) into the porosity step α 1 → 0.45 at every resolution,
/// sharp and √Δx-ramped. Checks: positivity; the peak-to-peak density noise
/// behind the slowly moving reflected shock (a known start-up/slow-shock
/// artefact of MUSCL schemes) below 2 % and not growing with N; for the ramped
/// step, convergence of L1(ρ) away from the step (fitted order ≥
/// [`RAMP_MIN_ORDER`]) and the plateau states next to the step within 1 %.
/// For the sharp step the plateau errors at the finest N are reported against
/// a bound of 3 %: they converge to a non-zero limit, measured (N = 400..3200)
/// as 1.24 % in p_A and 1.61 % in ρ_B (the sharp-step discretisation of p∇α
/// follows another path through the step than the smooth-step limit).
pub fn shock_into_porosity_step(cells: &[usize]) -> Result<SuiteReport, GasError> {
    let scheme = SchemeConfig::default();
    let mut report = SuiteReport::default();
    for (label, shape) in [
        ("sharp", StepShape::Sharp),
        ("ramp", StepShape::SqrtRamp { k: RAMP_K }),
    ] {
        let mut recs = Vec::new();
        let mut runs = Vec::new();
        for &n in cells {
            let (run, _, _) = run_alpha_step(n, shape, scheme)?;
            recs.push(ConvergenceRecord {
                test: format!("alpha-step-{label}"),
                scheme: "hllc-mc".into(),
                cells: n,
                l1_rho: run.l1_rho_away,
                l1_u: run.l1_u_away,
                l1_p: run.l1_p_away,
                order_rho: None,
                wall_seconds: run.wall_seconds,
                cell_updates: run.cell_updates,
                steps: run.steps,
            });
            runs.push(run);
        }
        fill_orders(&mut recs);
        let name = format!("alpha-step {label} M1.5 1->0.45/hllc-mc");
        let last = runs.last().expect("at least one resolution");
        let min_rho = runs.iter().fold(f64::INFINITY, |m, r| m.min(r.min_rho));
        let min_p = runs.iter().fold(f64::INFINITY, |m, r| m.min(r.min_p));
        let first = runs.first().expect("at least one resolution");
        report.rows.push(CheckRow::at_least(
            name.clone(),
            "min rho over all N (positivity)",
            min_rho,
            f64::MIN_POSITIVE,
        ));
        report.rows.push(CheckRow::at_least(
            name.clone(),
            "min p over all N (positivity)",
            min_p,
            f64::MIN_POSITIVE,
        ));
        report.rows.push(CheckRow::at_most(
            name.clone(),
            format!("rho oscillation (max-min)/mean in A, N={}", last.cells),
            last.oscillation_upstream,
            OSCILLATION_BOUND,
        ));
        report.rows.push(CheckRow::at_most(
            name.clone(),
            format!("oscillation growth N={} / N={}", last.cells, first.cells),
            last.oscillation_upstream / first.oscillation_upstream.max(f64::MIN_POSITIVE),
            OSCILLATION_GROWTH_BOUND,
        ));
        match shape {
            StepShape::Sharp => {
                report.rows.push(CheckRow::at_most(
                    name.clone(),
                    format!("|p_A - exact|/p_A N={} (sharp-step limit)", last.cells),
                    last.rel_err_p_upstream,
                    0.03,
                ));
                report.rows.push(CheckRow::at_most(
                    name.clone(),
                    format!("|rho_B - exact|/rho_B N={} (sharp-step limit)", last.cells),
                    last.rel_err_rho_downstream,
                    0.03,
                ));
            }
            StepShape::SqrtRamp { .. } => {
                if recs.len() >= 2 {
                    let refs: Vec<&ConvergenceRecord> = recs.iter().collect();
                    report.rows.push(CheckRow::at_least(
                        name.clone(),
                        format!(
                            "L1(rho) |x-x0|>{STEP_EXCLUSION} order N={}..{}",
                            cells[0], last.cells
                        ),
                        fitted_order(&refs),
                        RAMP_MIN_ORDER,
                    ));
                }
                report.rows.push(CheckRow::at_most(
                    name.clone(),
                    format!("|p_A - exact|/p_A N={}", last.cells),
                    last.rel_err_p_upstream,
                    0.01,
                ));
                report.rows.push(CheckRow::at_most(
                    name.clone(),
                    format!("|rho_B - exact|/rho_B N={}", last.cells),
                    last.rel_err_rho_downstream,
                    0.01,
                ));
            }
        }
        report.convergence.extend(recs);
    }
    Ok(report)
}
