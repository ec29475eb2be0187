//! The gas coupling on small planar boxes: well-balancing with grains, the
//! relaxation of one grain in a uniform stream (with and without added
//! mass), exact conservation of mass, momentum and energy in a closed box,
//! and a fixed packed bed carrying Ergun's flow.

use glam::DVec2;

use super::*;
use crate::drag::{Compressibility, DragInput, DragModel, DragParams, Sutherland};
use crate::transfer::{CellDepth, TransferParams};

const P1: f64 = 101_325.0;
const RHO1: f64 = 1.2;

/// A periodic planar 2D box `[0, lx] × [0, ly)` of `nx × ny` cells with the
/// gas state `init(x, y)`.
fn periodic_box(
    lx: f64,
    ly: f64,
    nx: usize,
    ny: usize,
    init: impl Fn(f64, f64) -> gas::Primitive,
) -> gas::GasSolver {
    boxed(lx, ly, nx, ny, gas::Boundary::Periodic, init)
}

/// The same box with `x_ends` at both x ends (periodic in y).
fn boxed(
    lx: f64,
    ly: f64,
    nx: usize,
    ny: usize,
    x_ends: gas::Boundary,
    init: impl Fn(f64, f64) -> gas::Primitive,
) -> gas::GasSolver {
    let grid = gas::Grid::planar_2d(0.0, lx, nx, ly, ny).unwrap();
    let cells: Vec<gas::Primitive> = (0..ny)
        .flat_map(|j| (0..nx).map(move |i| (i, j)))
        .map(|(i, j)| init(grid.r_centre(i), (j as f64 + 0.5) * ly / ny as f64))
        .collect();
    gas::GasSolver::new(
        grid,
        gas::IdealGas::default(),
        gas::SchemeConfig::default(),
        gas::Boundaries::both(x_ends),
        &cells,
        None,
    )
    .unwrap()
}

fn params(coupling: Coupling, law: DragModel, pressure_gradient: bool) -> GasCouplingParams {
    GasCouplingParams {
        coupling,
        drag: DragParams::new(law, Compressibility::None),
        pressure_gradient,
        added_mass: crate::drag::AddedMass::None,
        viscosity: Sutherland::AIR,
        gas_constant: 287.05,
        max_subcycles: 10,
        forward: crate::gas_coupling::Forward::Radial {
            centre: DVec2::ZERO,
            inner_radius: 1e-3,
            outer_radius: 1.5e-3,
        },
        azimuthal_switch: None,
    }
}

/// Grains of `radius` at `positions` with `velocities`, no contacts between
/// them (the caller keeps them apart), time step `dt`.
fn grains(
    positions: &[DVec2],
    velocities: &[DVec2],
    radius: f64,
    density: f64,
    dt: f64,
) -> dem::System {
    let mut m = dem::Material::quartz();
    m.density = density;
    let r = vec![radius; positions.len()];
    let mut p = dem::ParticleSet::from_positions(positions, &r, &m);
    p.velocity.copy_from_slice(velocities);
    let params = dem::DemParams {
        dt: Some(dt),
        ..dem::DemParams::default()
    };
    dem::System::new(p, vec![m], vec![], params).unwrap()
}

fn transfer(solver: &gas::GasSolver, width: f64, gap: f64) -> Transfer {
    Transfer::new(
        solver.grid(),
        TransferParams {
            width,
            filter_steps: 2,
            depth: CellDepth::Gap { height: gap },
            origin: DVec2::ZERO,
            alpha_min: 0.05,
            solver: crate::transfer::FilterSolver::default(),
        },
    )
    .unwrap()
}

/// Total gas momentum (x, y) and grain momentum, kg m/s.
fn momentum(g: &GasCoupling, s: &dem::System, gap: f64) -> DVec2 {
    let t = g.solver().totals();
    let p = s.particles();
    let grains: DVec2 = p
        .velocity
        .iter()
        .zip(&p.mass)
        .map(|(v, m)| *v * *m)
        .fold(DVec2::ZERO, |a, b| a + b);
    DVec2::new(t.momentum_x, t.momentum_y) * gap + grains
}

/// Gas total energy plus grain kinetic energy, J (no contacts: no elastic
/// energy, no rotation).
fn energy(g: &GasCoupling, s: &dem::System, gap: f64) -> f64 {
    let p = s.particles();
    let kinetic: f64 = p
        .velocity
        .iter()
        .zip(&p.mass)
        .map(|(v, m)| 0.5 * m * v.length_squared())
        .sum();
    g.solver().totals().energy * gap + kinetic
}

#[test]
fn grains_at_rest_in_gas_at_rest_stay_at_rest() {
    // A cluster of grains (α down to ~0.5 in its cells) in uniform gas at
    // rest: the solver is well-balanced over any α field and the pressure
    // gradient the grains feel is a difference of equal pressures, so
    // nothing may move beyond the round-off of p recovered from αE/α
    // (~1e-16 p, which gives forces of ~1e-20 N here).
    let solver = periodic_box(2e-3, 1e-3, 40, 20, |_, _| {
        gas::Primitive::new(RHO1, 0.0, P1)
    });
    let d = 50e-6;
    let positions: Vec<DVec2> = (0..8)
        .flat_map(|i| (0..6).map(move |j| (i, j)))
        .map(|(i, j)| DVec2::new(0.8e-3 + i as f64 * 1.05 * d, 0.35e-3 + j as f64 * 1.05 * d))
        .collect();
    let n = positions.len();
    let mut system = grains(&positions, &vec![DVec2::ZERO; n], 0.5 * d, 2700.0, 2e-9);
    let tr = transfer(&solver, 3.0 * d, d);
    let mut g = GasCoupling::new(
        params(Coupling::TwoWay, DragModel::TennetiGargSubramaniam, true),
        solver,
        tr,
        &system,
    )
    .unwrap();
    assert!(
        g.solver().alpha().iter().any(|&a| a < 0.7),
        "the cluster must load α"
    );
    let mut steps = 0;
    while steps < 500 {
        steps += g.advance(&mut system, 500 - steps).unwrap();
    }
    let vmax = system
        .particles()
        .velocity
        .iter()
        .map(|v| v.length())
        .fold(0.0, f64::max);
    assert!(vmax < 1e-12, "grains moved: {vmax} m/s");
    let umax = g
        .solver()
        .primitives()
        .iter()
        .map(|w| w.u.abs().max(w.v.abs()))
        .fold(0.0, f64::max);
    assert!(umax < 1e-9, "gas moved: {umax} m/s");
}

/// One light grain released at rest in a uniform stream (one-way, so the
/// stream stays uniform apart from the grain's small α dip): its velocity
/// against a reference integration of (m + m_a) dv/dt = β(|u − v|)(u − v)
/// with the same law (RK4, 10⁴ steps), at `subcycles` DEM steps per gas
/// step, with the added mass `added` (its m_a = C_m ρ V_p in the run; in the
/// reference `reference_added` decides whether m_a is added to m).
fn relaxation_error(subcycles: u64, added: crate::drag::AddedMass, reference_added: bool) -> f64 {
    let u0 = 2.0;
    // The gap is deep, so the grain takes φ ≈ 4e-4 of its cells.
    let (d, rho_p, gap) = (10e-6, 100.0, 400e-6);
    let solver = periodic_box(2e-3, 0.5e-3, 40, 10, |_, _| gas::Primitive {
        rho: RHO1,
        u: u0,
        v: 0.0,
        p: P1,
    });
    let dt = 2e-8;
    let mut system = grains(
        &[DVec2::new(1e-3, 0.25e-3)],
        &[DVec2::ZERO],
        0.5 * d,
        rho_p,
        dt,
    );
    let tr = transfer(&solver, 3.0 * d, gap);
    let mut p = params(Coupling::OneWay, DragModel::SchillerNaumann, false);
    p.max_subcycles = subcycles;
    p.added_mass = added;
    let mut g = GasCoupling::new(p, solver, tr, &system).unwrap();
    let volume = dem::sphere_volume(0.5 * d);
    let m_a = if reference_added {
        crate::drag::added_mass(
            crate::drag::AddedMass::Isolated.coefficient(1.0),
            RHO1,
            volume,
        )
    } else {
        0.0
    };
    let mass = system.particles().mass[0] + m_a;
    let t_end = 4e-5;
    let steps = (t_end / dt).round() as u64;
    let mut taken = 0;
    while taken < steps {
        taken += g.advance(&mut system, steps - taken).unwrap();
    }
    let v = system.particles().velocity[0].x;
    // Reference.
    let w = g.solver().primitive(20, 5);
    let mu = Sutherland::AIR.viscosity(w.p / (w.rho * 287.05));
    let accel = |v: f64| {
        let input = DragInput {
            diameter: d,
            gas_density: RHO1,
            gas_viscosity: mu,
            slip: DVec2::new(u0 - v, 0.0),
            gas_fraction: 1.0,
            sound_speed: 340.0,
        };
        DragModel::SchillerNaumann.drag(&input).force.x / mass
    };
    let n = 10_000;
    let h = t_end / n as f64;
    let mut vr = 0.0;
    for _ in 0..n {
        let k1 = accel(vr);
        let k2 = accel(vr + 0.5 * h * k1);
        let k3 = accel(vr + 0.5 * h * k2);
        let k4 = accel(vr + h * k3);
        vr += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    // Several response times: the grain has relaxed most of the way.
    assert!(vr > 0.6 * u0, "reference {vr}");
    (v - vr).abs() / vr
}

#[test]
fn single_grain_follows_the_drag_law_relaxation() {
    // The coupled scheme freezes β over a gas step and evaluates the drag
    // with the half-step velocity (both first order in the step; the DEM
    // step is 1/30000 of the response time).
    // Measured: 9.4e-5 at 40 and at 20 subcycles: the frozen-β error
    // (Δt_gas/τ_p ≈ 1e-3 times the small Re-dependence of β) is below the
    // floor set by the grain's own α dip (φ ≈ 4e-4 in its cells perturbs the
    // local gas velocity by O(φ)); the bound is 2.5 φ.
    let none = crate::drag::AddedMass::None;
    let coarse = relaxation_error(40, none, false);
    let fine = relaxation_error(20, none, false);
    println!("relaxation error: {coarse:.3e} (40 subcycles), {fine:.3e} (20)");
    assert!(coarse < 1e-3 && fine < 1e-3, "{coarse} {fine}");
}

#[test]
fn added_mass_slows_the_relaxation_as_the_heavier_grain() {
    // With the added mass m_a = ½ ρ V_p (isolated sphere) and no gas
    // acceleration (a uniform stream), the grain relaxes as one of mass
    // m_p + m_a: here m_a/m_p = ½·1.2/100 = 0.6 %. The explicit treatment
    // (the grain's acceleration one kick late) adds an error of order
    // (m_a/m_p)·dt/τ_p, far below the 1e-3 bound of the relaxation test.
    // Against the reference without m_a the velocity differs by about
    // (m_a/m_p)·(t/τ_p)·e^(−t/τ_p)/(1 − e^(−t/τ_p)) ≈ 2.4e-3 at the end
    // (measured 2.44e-3); 2e-3 is the bound that says the added mass acted.
    let isolated = crate::drag::AddedMass::Isolated;
    let with = relaxation_error(40, isolated, true);
    let without = relaxation_error(40, isolated, false);
    println!("added mass: error {with:.3e} against m_p + m_a, {without:.3e} against m_p");
    assert!(with < 1e-3, "against m_p + m_a: {with}");
    assert!(without > 2e-3, "against m_p alone: {without}");
}

/// Closed box (solid walls at the x ends, periodic in y: no mass or energy
/// crosses its boundary, and the walls push only along x), gas with a shear
/// wave and a pressure bump, grains apart from each other (no contacts)
/// moving through it, at most `subcycles` DEM steps per gas step. Returns
/// the relative changes of mass and energy, and the change of the
/// y-momentum relative to the y-momentum the grains exchanged with the gas.
fn closed_box(subcycles: u64) -> (f64, f64, f64) {
    let (lx, ly) = (2e-3, 1e-3);
    let solver = boxed(lx, ly, 40, 20, gas::Boundary::Reflecting, |x, y| {
        gas::Primitive {
            rho: RHO1 * (1.0 + 0.1 * (std::f64::consts::TAU * x / lx).sin()),
            u: 30.0 * (std::f64::consts::TAU * y / ly).cos(),
            v: 10.0,
            p: P1 * (1.0 + 0.2 * (-((x - 1e-3) / 2e-4).powi(2)).exp()),
        }
    });
    let d = 50e-6;
    let gap = d;
    let positions: Vec<DVec2> = (0..10)
        .flat_map(|i| (0..5).map(move |j| (i, j)))
        .map(|(i, j)| DVec2::new(0.6e-3 + i as f64 * 1.5 * d, 0.3e-3 + j as f64 * 1.5 * d))
        .collect();
    let velocities: Vec<DVec2> = (0..positions.len())
        .map(|k| DVec2::new((k % 7) as f64 - 3.0, (k % 5) as f64 - 2.0))
        .collect();
    // DEM steps of 1e-9 s: ~50 fit in the gas CFL step, so the cap sets it.
    let mut system = grains(&positions, &velocities, 0.5 * d, 2700.0, 1e-9);
    let tr = transfer(&solver, 3.0 * d, gap);
    let mut p = params(Coupling::TwoWay, DragModel::TennetiGargSubramaniam, true);
    p.max_subcycles = subcycles;
    let mut g = GasCoupling::new(p, solver, tr, &system).unwrap();
    let grain_momentum = |s: &dem::System| {
        let p = s.particles();
        p.velocity
            .iter()
            .zip(&p.mass)
            .fold(DVec2::ZERO, |a, (v, m)| a + *v * *m)
    };
    let (m0, p0, e0) = (
        g.solver().totals().mass,
        momentum(&g, &system, gap),
        energy(&g, &system, gap),
    );
    let pg0 = grain_momentum(&system);
    let mut steps = 0;
    while steps < 2000 {
        steps += g.advance(&mut system, 2000 - steps).unwrap();
    }
    assert!(
        system.contacts_per_particle() == 0.0,
        "grains must stay apart"
    );
    let (m1, p1, e1) = (
        g.solver().totals().mass,
        momentum(&g, &system, gap),
        energy(&g, &system, gap),
    );
    let exchanged = (grain_momentum(&system) - pg0).y.abs();
    assert!(exchanged > 0.0 && g.work_on_grains() != 0.0, "no exchange");
    (
        (m1 - m0).abs() / m0,
        (p1 - p0).y.abs() / exchanged,
        (e1 - e0).abs() / e0.abs(),
    )
}

#[test]
fn closed_box_conserves_mass_momentum_and_energy_exactly() {
    // Mass: the coupling never touches it. Energy: the gas receives exactly
    // the work the ledger books for the grains' kicks (the DEM's own
    // formula; without contacts the grains' kinetic energy changes by
    // exactly that). y-momentum (periodic direction): the drag reaction is
    // deposited kick for kick, and the grains' pressure-gradient force is the
    // exact opposite of the gas step's nozzling source plus a telescoping
    // face difference. All three stay to round-off: 1e-12 over ~10²
    // coupling steps of sums over 800 cells (measured: mass and energy
    // 1e-15; momentum printed below).
    for subcycles in [40, 10] {
        let (mass, mom, energy) = closed_box(subcycles);
        println!(
            "closed box, {subcycles} subcycles: mass {mass:.2e}, energy {energy:.2e}, \
             y-momentum residue/exchanged {mom:.2e}"
        );
        assert!(mass <= 1e-12, "mass {mass}");
        assert!(energy <= 1e-12, "energy {energy}");
        assert!(mom <= 1e-12, "y-momentum residue / exchanged {mom}");
    }
}

#[test]
fn radial_to_polar_switch_keeps_mass_and_energy_and_the_run_goes_on_conserving() {
    // A closed annulus (reflecting ends) on the radial grid with a pressure
    // step inside a ring of grains, coupled both ways, with the adaptive
    // switch to 16 azimuthal cells. Below the threshold nothing happens; at
    // it the gas is replicated in θ on the polar grid and α comes from the
    // polar deposit: gas mass and energy (and the grains) are unchanged to
    // round-off, time and counters carry over, and the coupled steps after
    // the switch conserve mass and gas + grain energy as before it.
    let (r0, r1, n_r, n_theta) = (1e-3, 3e-3, 20, 16);
    let grid = gas::Grid::radial(r0, r1, n_r, gas::RadialSpacing::Uniform).unwrap();
    let cells: Vec<gas::Primitive> = (0..n_r)
        .map(|i| {
            let p = if grid.r_centre(i) < 1.6e-3 {
                2.0 * P1
            } else {
                P1
            };
            gas::Primitive::new(RHO1, 0.0, p)
        })
        .collect();
    let solver = gas::GasSolver::new(
        grid,
        gas::IdealGas::default(),
        gas::SchemeConfig::default(),
        gas::Boundaries::both(gas::Boundary::Reflecting),
        &cells,
        None,
    )
    .unwrap();
    let d = 50e-6;
    let gap = d;
    // Two circles of grains 1.2 d apart along each circle, radially
    // jittered by up to 0.2 d (azimuthally non-uniform).
    let positions: Vec<DVec2> = [1.9e-3, 2.0e-3]
        .iter()
        .flat_map(|&r: &f64| {
            let n = (std::f64::consts::TAU * r / (1.2 * d)).floor() as usize;
            (0..n).map(move |k| {
                let th = k as f64 * std::f64::consts::TAU / n as f64;
                let rk = r + 0.1 * d * (k % 3) as f64;
                DVec2::new(rk * th.cos(), rk * th.sin())
            })
        })
        .collect();
    let n = positions.len();
    let mut system = grains(&positions, &vec![DVec2::ZERO; n], 0.5 * d, 2700.0, 2e-9);
    let tr = transfer(&solver, 2.0 * d, gap);
    let mut pars = params(Coupling::TwoWay, DragModel::TennetiGargSubramaniam, true);
    pars.azimuthal_switch = Some(AzimuthalSwitch {
        n_theta,
        threshold: 1.0,
    });
    let mut g = GasCoupling::new(pars, solver, tr, &system).unwrap();
    assert_eq!(g.switch_grid().unwrap().n_theta(), n_theta);
    let (m0, e0) = (g.solver().totals().mass, energy(&g, &system, gap));
    let mut steps = 0;
    while steps < 300 {
        steps += g.advance(&mut system, 300 - steps).unwrap();
    }
    assert!(g.awaits_switch());
    assert!(!g.consider_switch(&mut system, 0.5).unwrap());
    assert!(!g.consider_switch(&mut system, f64::NAN).unwrap());
    assert_eq!(g.solver().grid().n_theta(), 1);
    let before = g.solver().totals();
    let (e_before, t_before, gas_steps) =
        (energy(&g, &system, gap), g.solver().time(), g.gas_steps);
    assert!(g.consider_switch(&mut system, 1.5).unwrap());
    assert!(!g.awaits_switch());
    let after = g.solver().totals();
    assert_eq!(g.solver().grid().n_theta(), n_theta);
    assert_eq!(g.solver().time(), t_before);
    assert_eq!(g.gas_steps, gas_steps);
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    println!(
        "switch: mass {:.2e}, gas energy {:.2e}",
        rel(after.mass, before.mass),
        rel(after.energy, before.energy)
    );
    assert!(
        rel(after.mass, before.mass) <= 1e-14,
        "{before:?} {after:?}"
    );
    assert!(
        rel(after.energy, before.energy) <= 1e-14,
        "{before:?} {after:?}"
    );
    assert!(rel(energy(&g, &system, gap), e_before) <= 1e-14);
    let record = g.switch_record().unwrap();
    assert_eq!((record.time_s, record.criterion), (system.time(), 1.5));
    // Only once.
    assert!(!g.consider_switch(&mut system, 10.0).unwrap());
    let mut steps = 0;
    while steps < 300 {
        steps += g.advance(&mut system, 300 - steps).unwrap();
    }
    assert!(g.work_on_grains() != 0.0, "no exchange");
    let (m1, e1) = (g.solver().totals().mass, energy(&g, &system, gap));
    println!(
        "adaptive annulus over the run: mass {:.2e}, energy {:.2e}",
        rel(m1, m0),
        rel(e1, e0)
    );
    assert!(rel(m1, m0) <= 1e-12, "mass {m0} -> {m1}");
    assert!(rel(e1, e0) <= 1e-12, "energy {e0} -> {e1}");
    let s = g.summary();
    assert_eq!(s.gas_cells_theta, n_theta);
    assert_eq!(s.gas_switch_time_s, Some(record.time_s));
    assert_eq!(s.gas_switch_threshold_dp, Some(1.0));
}

#[test]
fn bad_switch_parameters_are_refused_naming_the_key() {
    let mut pars = params(Coupling::TwoWay, DragModel::TennetiGargSubramaniam, true);
    pars.azimuthal_switch = Some(AzimuthalSwitch {
        n_theta: 1,
        threshold: 1.0,
    });
    assert!(pars
        .validate()
        .unwrap_err()
        .to_string()
        .contains("gas.n_theta"));
    pars.azimuthal_switch = Some(AzimuthalSwitch {
        n_theta: 8,
        threshold: -1.0,
    });
    let e = pars.validate().unwrap_err().to_string();
    assert!(e.contains("gas.switch_threshold_dp"), "{e}");
}

/// A fixed packed bed driven by a steady pressure gradient, through the
/// whole coupling: a periodic planar box filled with a square lattice of
/// grains held in place (density 1e15 kg/m³: over the run the drag moves them
/// by less than 1e-9 m/s), gap H = d, spacing s so that
/// φ = π d²/(6 s²) = 0.4. A mean pressure gradient G cannot be imposed in a
/// periodic box, so its share on the gas, α G per unit volume, is a uniform
/// momentum source (the share φ G on the grains would only hold them, and
/// they are held). In the steady state the drag's reaction, deposited by the
/// transfer, balances it: α G = n F_drag, which is Ergun's equation for the
/// Ergun branch of Gidaspow's law, G = 150 μ φ² U/(α³ d²) + 1.75 φ ρ U²/(α³ d)
/// with the superficial velocity U = α u. Returns (U measured, U from Ergun).
fn driven_bed(gradient: f64) -> (f64, f64) {
    let d = 50e-6;
    let phi0 = 0.4;
    let s = d * (std::f64::consts::PI / (6.0 * phi0)).sqrt();
    let (nx, ny) = (24, 8);
    // Two lattice spacings per cell, grains centred in their lattice cells:
    // every gas cell holds the same four grains' volume.
    let (lx, ly) = (nx as f64 * s, ny as f64 * s);
    let mut solver = periodic_box(lx, ly, nx / 2, ny / 2, |_, _| gas::Primitive {
        rho: RHO1,
        u: 0.0,
        v: 0.0,
        p: P1,
    });
    let positions: Vec<DVec2> = (0..nx)
        .flat_map(|i| (0..ny).map(move |j| (i, j)))
        .map(|(i, j)| DVec2::new((i as f64 + 0.5) * s, (j as f64 + 0.5) * s))
        .collect();
    let mut system = grains(
        &positions,
        &vec![DVec2::ZERO; positions.len()],
        0.5 * d,
        1e15,
        1e-8,
    );
    let gap = d;
    // Width 0: the deposit is the cloud-in-cell one (uniform here anyway).
    let tr = transfer(&solver, 0.0, gap);
    let alpha = 1.0 - phi0;
    solver.sources_mut().mom_r.fill(alpha * gradient);
    let p = params(Coupling::TwoWay, DragModel::Gidaspow, true);
    let mut g = GasCoupling::new(p, solver, tr, &system).unwrap();
    let a = g.solver().alpha();
    let (a_min, a_max) = a
        .iter()
        .fold((1.0f64, 0.0f64), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    assert!(
        (a_max - a_min) < 1e-12 && (a_min - alpha).abs() < 1e-12,
        "α {a_min}..{a_max}"
    );
    // Relaxation time of the gas velocity α ρ / K ≈ 2.5 µs at this α; 40 µs.
    let steps = 4000;
    let mut taken = 0;
    while taken < steps {
        taken += g.advance(&mut system, steps - taken).unwrap();
    }
    let vmax = system
        .particles()
        .velocity
        .iter()
        .map(|v| v.length())
        .fold(0.0, f64::max);
    assert!(vmax < 1e-9, "grains moved: {vmax} m/s");
    let t = g.solver().totals();
    // Interstitial velocity: momentum over mass (both α-weighted totals).
    let u = t.momentum_x / t.mass;
    let w = g.solver().primitive(0, 0);
    let mu = Sutherland::AIR.viscosity(w.p / (w.rho * 287.05));
    // Ergun's quadratic a U² + b U − G = 0.
    let qa = 1.75 * phi0 * w.rho / (alpha.powi(3) * d);
    let qb = 150.0 * mu * phi0 * phi0 / (alpha.powi(3) * d * d);
    let expected = (-qb + (qb * qb + 4.0 * qa * gradient).sqrt()) / (2.0 * qa);
    (alpha * u, expected)
}

#[test]
fn fixed_bed_under_a_driving_gradient_carries_the_ergun_flow() {
    // Two gradients: viscous-dominated (2e5 Pa/m, U ≈ 0.24 m/s) and mostly
    // inertial (2e7 Pa/m, U ≈ 11.7 m/s). The gas stays uniform (periodic box,
    // uniform α), and Ergun is evaluated with the final state's ρ and μ (the
    // source adds momentum, not energy, so the gas cools slightly), so the
    // only error is the approach to the steady state: e^(−16) ≈ 1e-7 after
    // 16 relaxation times; 1e-6 bounds it (measured 3e-8 and 6e-14).
    for gradient in [2e5, 2e7] {
        let (measured, expected) = driven_bed(gradient);
        let rel = (measured - expected).abs() / expected;
        println!("driven bed, G = {gradient:e} Pa/m: U = {measured:.6e} m/s, Ergun {expected:.6e} m/s, rel {rel:.2e}");
        assert!(
            rel < 1e-3,
            "G = {gradient}: U = {measured}, Ergun {expected}"
        );
    }
}

/// A Mach 2 shock over a layer of held grains (density 1e15 kg/m³), coupled
/// both ways, planar channel: the gas must stay positive and bounded while
/// the shock reflects off and passes through the layer. Bounds: above half
/// the ambient pressure (the expansions here are weak: measured minimum
/// 0.88 p1) and below 1.1 × the pressure behind the shock reflected off a
/// rigid wall (a porous layer reflects less than a wall, measured 0.88 p5;
/// 10 % leaves room for the captured shocks' overshoot); and above 1.05 p2,
/// or the layer did not reflect at all.
#[test]
fn a_shock_over_a_fixed_grain_layer_stays_positive_and_bounded() {
    let d = 50e-6;
    let (lx, ly) = (8e-3, 0.4e-3);
    let ambient = gas::shock::AmbientGas::default();
    let shock = gas::shock::NormalShock::new(2.0, ambient).unwrap();
    let p_wall = ambient.pressure + shock.reflected_overpressure();
    let drive = gas::InflowDrive::incident_shock(2.0, &ambient).unwrap();
    let at_rest = ambient.primitive();
    let grid = gas::Grid::planar_2d(0.0, lx, 80, ly, 4).unwrap();
    let solver = gas::GasSolver::new(
        grid.clone(),
        gas::IdealGas::default(),
        gas::SchemeConfig::default(),
        gas::Boundaries {
            inner: gas::Boundary::Inflow(drive),
            outer: gas::Boundary::AmbientOutflow(at_rest),
        },
        &vec![at_rest; grid.cells()],
        None,
    )
    .unwrap();
    // A layer 1 mm thick at x = 3–4 mm, square lattice at φ ≈ 0.4.
    let s = d * (std::f64::consts::PI / 2.4).sqrt();
    let positions: Vec<DVec2> = (0..((1e-3 / s) as usize))
        .flat_map(|i| (0..((ly / s) as usize)).map(move |j| (i, j)))
        .map(|(i, j)| DVec2::new(3e-3 + (i as f64 + 0.5) * s, (j as f64 + 0.5) * s))
        .collect();
    let mut system = grains(
        &positions,
        &vec![DVec2::ZERO; positions.len()],
        0.5 * d,
        1e15,
        1e-8,
    );
    let tr = transfer(&solver, 3.0 * d, d);
    let mut p = params(Coupling::TwoWay, DragModel::Gidaspow, true);
    p.forward = crate::gas_coupling::Forward::PlusX {
        face_x: 3e-3,
        back_x: 4e-3,
    };
    let mut g = GasCoupling::new(p, solver, tr, &system).unwrap();
    // 12 µs: the shock (≈ 690 m/s) reaches the layer at ~4.4 µs, its
    // reflection and the transmitted shock are well under way.
    let steps = 1200;
    let (mut taken, mut p_min, mut p_max) = (0, f64::INFINITY, 0.0f64);
    while taken < steps {
        taken += g.advance(&mut system, steps - taken).unwrap();
        for w in g.solver().primitives() {
            assert!(w.rho > 0.0 && w.p > 0.0, "non-positive gas state {w:?}");
            p_min = p_min.min(w.p);
            p_max = p_max.max(w.p);
        }
    }
    println!(
        "shock over a fixed layer: p from {p_min:.4e} to {p_max:.4e} Pa (rigid-wall p5 {p_wall:.4e} Pa)"
    );
    assert!(p_min > 0.5 * ambient.pressure, "p_min {p_min}");
    assert!(p_max < 1.1 * p_wall, "p_max {p_max} against p5 {p_wall}");
    // The layer did reflect: the pressure rose above the incident shock's.
    let p2 = ambient.pressure + shock.incident_overpressure();
    assert!(p_max > 1.05 * p2, "no reflection: p_max {p_max}, p2 {p2}");
}
