//! Solver tests against exact answers: well-balancing, conservation,
//! Riemann problems, determinism, blow-up detection and input refusal.

mod common;
use common::hash01;

use gas::exact::riemann::{ExactRiemann, SelfSimilar};
use gas::exact::State1D;
use gas::problems::{riemann_planar, BlastConfig};
use gas::{
    Boundaries, Boundary, GasError, GasSolver, Grid, IdealGas, Limiter, Primitive, RadialSpacing,
    RiemannSolverKind, SchemeConfig, TimeIntegrator,
};

fn scheme(
    limiter: Limiter,
    riemann: RiemannSolverKind,
    integrator: TimeIntegrator,
) -> SchemeConfig {
    SchemeConfig {
        limiter,
        riemann,
        integrator,
        cfl: 0.4,
    }
}

fn l1_density_vs_exact_points(
    left: State1D,
    right: State1D,
    x0: f64,
    t: f64,
    n: usize,
    s: SchemeConfig,
) -> f64 {
    let prof = riemann_planar(
        Primitive::new(left.rho, left.u, left.p),
        Primitive::new(right.rho, right.u, right.p),
        x0,
        1.0,
        n,
        t,
        1.4,
        s,
        None,
    )
    .unwrap();
    let ex = ExactRiemann::new(left, right, 1.4).unwrap();
    let dx = 1.0 / n as f64;
    prof.x
        .iter()
        .zip(&prof.rho)
        .map(|(&x, &r)| (r - ex.sample_at(x, x0, t).rho).abs() * dx)
        .sum()
}

#[test]
fn sod_l1_density_beats_athena_at_400_cells() {
    // Athena++ (PLM + HLLC + VL2) on its Sod set-up (x0 = 0.5, t = 0.25,
    // N = 400): L1(ρ) = 1.44e-3 against point values at cell centres
    // (`gas::verify::riemann::ATHENA_SOD_L1`). The default scheme (MUSCL–Hancock
    // + HLLC + MC) must not be worse (measured 1.36e-3). SSP-RK2 with MC, a
    // different integrator from VL2, is 3 % worse (1.48e-3): held to 5 %.
    let athena = gas::verify::riemann::ATHENA_SOD_L1.0;
    let l = State1D::new(1.0, 0.0, 1.0);
    let r = State1D::new(0.125, 0.0, 0.1);
    for (s, bound) in [
        (SchemeConfig::default(), athena),
        (
            scheme(Limiter::Mc, RiemannSolverKind::Hllc, TimeIntegrator::SspRk2),
            1.05 * athena,
        ),
    ] {
        let e = l1_density_vs_exact_points(l, r, 0.5, 0.25, 400, s);
        eprintln!("{s:?}: L1 = {e:.4e}");
        assert!(e < bound, "{s:?}: L1 = {e}");
    }
}

#[test]
fn every_scheme_converges_on_sod() {
    // Each limiter × solver × integrator: L1(ρ) at N = 100 below a bound and
    // falling when N doubles. Measured: 4.7e-3 (MC + HLLC + MUSCL–Hancock) to
    // 9.6e-3 (minmod + Rusanov + SSP-RK2) at N = 100, so 1.2e-2 = 1.25× the
    // most diffusive combination; ratios 0.51–0.55 (order 0.87–0.97: Sod's
    // discontinuities cap it near 1), so 0.6 demands an order above 0.74.
    let l = State1D::new(1.0, 0.0, 1.0);
    let r = State1D::new(0.125, 0.0, 0.1);
    for lim in [Limiter::Minmod, Limiter::VanLeer, Limiter::Mc] {
        for rs in [
            RiemannSolverKind::Hllc,
            RiemannSolverKind::Hll,
            RiemannSolverKind::Rusanov,
        ] {
            for ti in [TimeIntegrator::MusclHancock, TimeIntegrator::SspRk2] {
                let s = scheme(lim, rs, ti);
                let e1 = l1_density_vs_exact_points(l, r, 0.5, 0.2, 100, s);
                let e2 = l1_density_vs_exact_points(l, r, 0.5, 0.2, 200, s);
                assert!(e1 < 1.2e-2, "{s:?}: {e1}");
                assert!(e2 < 0.6 * e1, "{s:?}: {e1} -> {e2}");
            }
        }
    }
}

fn rest_state_stays_at_rest(grid: Grid, boundaries: Boundaries, integrator: TimeIntegrator) {
    let n = grid.cells();
    let alpha: Vec<f64> = (0..n).map(|k| 0.3 + 0.7 * hash01(k)).collect();
    let s = scheme(Limiter::Mc, RiemannSolverKind::Hllc, integrator);
    let mut solver = GasSolver::from_fn(
        grid,
        IdealGas::default(),
        s,
        boundaries,
        |r, th| Primitive::new(1.0 + 0.5 * (3.0 * r + th).sin().abs(), 0.0, 2.5),
        Some(&alpha),
    )
    .unwrap();
    for _ in 0..50 {
        solver.step().unwrap();
    }
    // Round-off only: a few hundred ulps of c (≥ 2.6) and of p = 2.5 after 50
    // steps. A scheme that is not well-balanced leaves O(Δx·|∇α|·p/α) ≈ 1e-2
    // of p over these random α fields.
    let c = (1.4f64 * 2.5 / 0.5).sqrt();
    let g = solver.grid().clone();
    for j in 0..g.n_theta() {
        for i in 0..g.n_r() {
            let w = solver.primitive(i, j);
            assert!(
                w.u.abs() < 1e-13 * c && w.v.abs() < 1e-13 * c,
                "({i},{j}): {w:?}"
            );
            assert!((w.p - 2.5).abs() < 1e-13, "({i},{j}): {w:?}");
        }
    }
}

#[test]
fn well_balanced_over_random_alpha() {
    for ti in [TimeIntegrator::MusclHancock, TimeIntegrator::SspRk2] {
        rest_state_stays_at_rest(
            Grid::polar(0.05, 1.0, 24, 16, RadialSpacing::Geometric { ratio: 1.05 }).unwrap(),
            Boundaries {
                inner: Boundary::Reflecting,
                outer: Boundary::AmbientOutflow(Primitive::new(1.0, 0.0, 2.5)),
            },
            ti,
        );
        rest_state_stays_at_rest(
            Grid::radial(0.0, 1.0, 40, RadialSpacing::Uniform).unwrap(),
            Boundaries::both(Boundary::Reflecting),
            ti,
        );
        rest_state_stays_at_rest(
            Grid::planar(0.0, 1.0, 64).unwrap(),
            Boundaries::both(Boundary::Transmissive),
            ti,
        );
        rest_state_stays_at_rest(
            Grid::planar_2d(0.0, 1.0, 16, 0.5, 12).unwrap(),
            Boundaries::both(Boundary::Periodic),
            ti,
        );
    }
}

fn random_state(k: usize) -> Primitive {
    Primitive {
        rho: 0.5 + hash01(4 * k),
        u: hash01(4 * k + 1) - 0.5,
        v: hash01(4 * k + 2) - 0.5,
        p: 0.5 + 2.0 * hash01(4 * k + 3),
    }
}

/// Closed boxes conserve their totals to round-off: sums over a few hundred
/// cells, 100 steps, relative 1e-13 (≈ 500 ulps). A flux that is not
/// conservative, or a p∇α source that moves momentum around a closed annulus,
/// would change a total by O(Δt·flux) ≈ 1e-3 of it.
#[test]
fn closed_boxes_conserve_to_round_off() {
    for ti in [TimeIntegrator::MusclHancock, TimeIntegrator::SspRk2] {
        // Periodic planar box: mass, both momenta and energy.
        let grid = Grid::planar_2d(0.0, 1.0, 20, 1.0, 18).unwrap();
        let init: Vec<Primitive> = (0..grid.cells()).map(random_state).collect();
        let s = scheme(Limiter::Mc, RiemannSolverKind::Hllc, ti);
        let mut solver = GasSolver::new(
            grid,
            IdealGas::default(),
            s,
            Boundaries::both(Boundary::Periodic),
            &init,
            None,
        )
        .unwrap();
        let t0 = solver.totals();
        for _ in 0..100 {
            solver.step().unwrap();
        }
        let t1 = solver.totals();
        assert!((t1.mass - t0.mass).abs() < 1e-13 * t0.mass, "{t0:?} {t1:?}");
        assert!(
            (t1.energy - t0.energy).abs() < 1e-13 * t0.energy,
            "{t0:?} {t1:?}"
        );
        assert!(
            (t1.momentum_x - t0.momentum_x).abs() < 1e-13 * t0.mass,
            "{t0:?} {t1:?}"
        );
        assert!(
            (t1.momentum_y - t0.momentum_y).abs() < 1e-13 * t0.mass,
            "{t0:?} {t1:?}"
        );
        // Closed annulus with random α (walls at both radii): mass and energy.
        let grid = Grid::polar(0.2, 1.0, 16, 12, RadialSpacing::Uniform).unwrap();
        let init: Vec<Primitive> = (0..grid.cells()).map(random_state).collect();
        let alpha: Vec<f64> = (0..grid.cells())
            .map(|k| 0.4 + 0.6 * hash01(k + 999))
            .collect();
        let mut solver = GasSolver::new(
            grid,
            IdealGas::default(),
            s,
            Boundaries::both(Boundary::Reflecting),
            &init,
            Some(&alpha),
        )
        .unwrap();
        let t0 = solver.totals();
        for _ in 0..100 {
            solver.step().unwrap();
        }
        let t1 = solver.totals();
        assert!((t1.mass - t0.mass).abs() < 1e-13 * t0.mass, "{t0:?} {t1:?}");
        assert!(
            (t1.energy - t0.energy).abs() < 1e-13 * t0.energy,
            "{t0:?} {t1:?}"
        );
    }
}

#[test]
fn bitwise_identical_for_any_thread_count() {
    let cfg = BlastConfig::bench();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut s = cfg.solver(96, 96, SchemeConfig::default()).unwrap();
            for _ in 0..20 {
                s.step().unwrap();
            }
            s.conserved().clone()
        })
    };
    let a = run(1);
    let b = run(3);
    assert!(a == b, "results differ between 1 and 3 threads");
    // The portable kernel gives the same bits as the AVX2 one.
    for ti in [TimeIntegrator::MusclHancock, TimeIntegrator::SspRk2] {
        let sch = SchemeConfig {
            integrator: ti,
            ..Default::default()
        };
        let mut x = cfg.solver(64, 48, sch).unwrap();
        let mut y = cfg.solver(64, 48, sch).unwrap();
        y.set_portable_kernel(true);
        for _ in 0..20 {
            x.step().unwrap();
            y.step().unwrap();
        }
        assert!(
            x.conserved() == y.conserved(),
            "{ti:?}: AVX2 and portable kernels differ"
        );
    }
}

#[test]
fn polar_blast_stays_azimuthally_symmetric() {
    let mut cfg = BlastConfig::bench();
    cfg.t_end = 0.01;
    let f = gas::problems::cylindrical_blast_polar(&cfg, 64, 32, SchemeConfig::default()).unwrap();
    // Every column sees identical arithmetic, so the spread is exactly 0.
    assert_eq!(f.max_azimuthal_density_spread(), 0.0);
    assert!(f.v.iter().all(|&v| v == 0.0));
}

#[test]
fn bad_input_is_refused_with_the_range() {
    let grid = Grid::planar(0.0, 1.0, 10).unwrap();
    let bad = |s: SchemeConfig, w: Primitive| {
        GasSolver::from_fn(
            grid.clone(),
            IdealGas::default(),
            s,
            Boundaries::default(),
            |_, _| w,
            None,
        )
        .unwrap_err()
    };
    let ok = Primitive::new(1.0, 0.0, 1.0);
    let e = bad(
        SchemeConfig {
            cfl: 1.2,
            ..Default::default()
        },
        ok,
    );
    assert!(
        e.is_invalid_input() && e.to_string().contains("cfl") && e.to_string().contains("(0, 1]"),
        "{e}"
    );
    let e = bad(SchemeConfig::default(), Primitive::new(-1.0, 0.0, 1.0));
    assert!(
        e.to_string().contains("density") && e.to_string().contains("> 0"),
        "{e}"
    );
    let e = bad(SchemeConfig::default(), Primitive::new(1.0, 0.0, 0.0));
    assert!(e.to_string().contains("pressure"), "{e}");
    let alpha = vec![1.5; 10];
    let e = GasSolver::from_fn(
        grid,
        IdealGas::default(),
        SchemeConfig::default(),
        Boundaries::default(),
        |_, _| ok,
        Some(&alpha),
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("alpha") && e.to_string().contains("(0, 1]"),
        "{e}"
    );
}

#[test]
fn blow_up_reports_cell_step_and_time() {
    // A source that drains energy faster than the gas has it makes the
    // pressure negative in a known cell; even the first-order retry fails.
    let grid = Grid::planar(0.0, 1.0, 10).unwrap();
    let mut s = GasSolver::from_fn(
        grid,
        IdealGas::default(),
        SchemeConfig::default(),
        Boundaries::default(),
        |_, _| Primitive::new(1.0, 0.0, 1.0),
        None,
    )
    .unwrap();
    s.step().unwrap();
    s.sources_mut().energy[7] = -1.0e6;
    let e = s.step().unwrap_err();
    match &e {
        GasError::NonPhysical {
            quantity,
            i,
            j,
            step,
            time,
            ..
        } => {
            assert_eq!((*quantity, *i, *j, *step), ("pressure", 7, 0, 2));
            assert!(*time > 0.0);
        }
        other => panic!("{other}"),
    }
    assert!(e.to_string().contains("step 2"), "{e}");
    // The state is left as it was before the failed step.
    assert_eq!(s.steps(), 1);
    assert_eq!(s.primitive(7, 0).p, 1.0);
}

#[test]
fn toro_tests_and_hard_cases_stay_positive() {
    // Toro ch. 6 tests 1–5 (incl. the 123 near-vacuum problem and the
    // 10⁵ pressure ratio of test 3), both integrators, HLLC and HLL: no
    // blow-up, positive density and pressure, and L1(ρ) against point values
    // of the exact solution at N = 400 below a bound. Test 3's bound is
    // Athena++'s own 4.2e-2 on that problem; the others are ~1.5–2× our measured
    // values (toro1 1.6–1.9e-3, toro2 1.1–1.7e-3, toro4 0.13–0.15, toro5
    // 8.4e-3 HLLC / 2.7e-2 HLL), tight enough that a first-order or broken
    // scheme fails them.
    let bounds = [3.5e-3, 3.5e-3, 4.2e-2, 0.2, 4.0e-2];
    for (k, (name, l, r, x0, t)) in gas::exact::riemann::toro_tests().into_iter().enumerate() {
        for ti in [TimeIntegrator::MusclHancock, TimeIntegrator::SspRk2] {
            for rs in [RiemannSolverKind::Hllc, RiemannSolverKind::Hll] {
                let s = scheme(Limiter::Mc, rs, ti);
                let prof = riemann_planar(
                    Primitive::new(l.rho, l.u, l.p),
                    Primitive::new(r.rho, r.u, r.p),
                    x0,
                    1.0,
                    400,
                    t,
                    1.4,
                    s,
                    None,
                )
                .unwrap_or_else(|e| panic!("{name} {s:?}: {e}"));
                assert!(
                    prof.rho.iter().chain(&prof.p).all(|&x| x > 0.0),
                    "{name} {s:?}"
                );
                let ex = ExactRiemann::new(l, r, 1.4).unwrap();
                let e: f64 = prof
                    .x
                    .iter()
                    .zip(&prof.rho)
                    .map(|(&x, &rho)| (rho - ex.sample_at(x, x0, t).rho).abs() / 400.0)
                    .sum();
                eprintln!("{name} {ti:?} {rs:?}: L1 = {e:.3e}");
                assert!(e < bounds[k], "{name} {s:?}: L1 = {e}");
            }
        }
    }
}

#[test]
fn strong_blast_and_shock_into_porosity_step_stay_positive() {
    // Pressure ratio 10⁵ (1e5 | 1) and a Mach ≈ 3 shock running into an
    // α step 1 → 0.45: both must run to the end without non-positive states.
    let s = SchemeConfig::default();
    let p = riemann_planar(
        Primitive::new(1.0, 0.0, 1e5),
        Primitive::new(1.0, 0.0, 1.0),
        0.3,
        1.0,
        400,
        1.5e-3,
        1.4,
        s,
        None,
    )
    .unwrap();
    assert!(p.rho.iter().chain(&p.p).all(|&x| x > 0.0));
    let post =
        gas::boundary::post_shock_state(&Primitive::new(1.0, 0.0, 1.0), 9.0, &IdealGas::default());
    for ti in [TimeIntegrator::MusclHancock, TimeIntegrator::SspRk2] {
        let s = SchemeConfig {
            integrator: ti,
            ..Default::default()
        };
        let p = riemann_planar(
            post,
            Primitive::new(1.0, 0.0, 1.0),
            0.5,
            1.0,
            400,
            0.15,
            1.4,
            s,
            Some((1.0, 0.45)),
        )
        .unwrap();
        assert!(p.rho.iter().chain(&p.p).all(|&x| x > 0.0));
        assert_eq!(p.first_order_retries, 0);
    }
}

#[test]
fn smooth_wave_converges_at_second_order() {
    // ρ = 1 + 0.2 sin 2πx advected once around the periodic box. The
    // limiters clip the extrema to first order on O(Δx) of the domain, so the
    // L1 order is a little below 2; 1.8 separates second from first order.
    for ti in [TimeIntegrator::MusclHancock, TimeIntegrator::SspRk2] {
        let s = scheme(Limiter::Mc, RiemannSolverKind::Hllc, ti);
        let err = |n: usize| {
            let (p, exact) = gas::problems::smooth_wave_planar(n, 1.0, 0.2, s).unwrap();
            p.rho
                .iter()
                .zip(&exact)
                .map(|(a, b)| (a - b).abs())
                .sum::<f64>()
                / n as f64
        };
        let (e1, e2) = (err(64), err(128));
        let order = (e1 / e2).log2();
        eprintln!("smooth wave {ti:?}: {e1:.3e} -> {e2:.3e}, order {order:.3}");
        assert!(order > 1.8, "{ti:?}: {e1:e} -> {e2:e}, order {order}");
    }
}

#[test]
fn overpressure_inflow_drives_the_rankine_hugoniot_shock() {
    // Δp0 = 0.5 bar over 1 atm air at rest through the inner boundary of a
    // planar duct: the shock must run at the Rankine–Hugoniot speed
    // (M_s from p2/p1 = 1 + 2γ/(γ+1)(M² − 1)) and leave the post-shock state.
    let gas_ = IdealGas::default();
    let amb = Primitive::new(1.204, 0.0, 101_325.0);
    let dp = 0.5e5;
    let grid = Grid::planar(0.0, 1.0, 400).unwrap();
    let b = Boundaries {
        inner: Boundary::Inflow(gas::InflowDrive::Overpressure {
            history: gas::OverpressureHistory::step(dp).unwrap(),
            ambient: amb,
        }),
        outer: Boundary::AmbientOutflow(amb),
    };
    let mut s =
        GasSolver::from_fn(grid, gas_, SchemeConfig::default(), b, |_, _| amb, None).unwrap();
    let t = 1.5e-3;
    s.advance_to(t).unwrap();
    let c1 = gas_.sound_speed(amb.rho, amb.p);
    let m = (1.0 + (dp / amb.p) * 2.4 / 2.8).sqrt();
    let x_shock = m * c1 * t;
    // Shock position: the first cell centre past the mid pressure. The
    // captured shock spreads over 2–3 cells, so that cell lies within a cell
    // or two of the exact front (measured 0.8 cell ahead): 2 cells.
    let prim = s.primitives();
    let i = prim.iter().position(|w| w.p < amb.p + 0.5 * dp).unwrap();
    let x_num = s.grid().r_centre(i);
    assert!(
        (x_num - x_shock).abs() < 2.0 / 400.0,
        "shock at {x_num}, RH {x_shock}"
    );
    // Half-way to the shock the plateau is the Rankine–Hugoniot state, up to
    // the start-up transient the inflow left in it (measured 8e-6 in p, 2.1e-5
    // in u, 5e-6 in ρ): 1e-4.
    let post = gas::boundary::post_shock_state(&amb, dp, &gas_);
    let w = prim[i / 2];
    eprintln!("inflow: shock at {x_num} vs RH {x_shock}; {w:?} vs {post:?}");
    assert!((w.p - post.p).abs() < 1e-4 * post.p, "{w:?} vs {post:?}");
    assert!((w.u - post.u).abs() < 1e-4 * post.u, "{w:?} vs {post:?}");
    assert!(
        (w.rho - post.rho).abs() < 1e-4 * post.rho,
        "{w:?} vs {post:?}"
    );
}

#[test]
fn ambient_outflow_does_not_reflect_an_acoustic_pulse() {
    // A right-running acoustic pulse (p' = Z u', amplitude 1e-3 p) leaves
    // through the outer boundary. With the characteristic outflow almost
    // nothing comes back (< 1 % of the amplitude); a wall reflects it all,
    // which shows the measure can fail.
    let amb = Primitive::new(1.0, 0.0, 1.0);
    let g = IdealGas::default();
    let c = g.sound_speed(1.0, 1.0);
    let amp = 1e-3;
    let pulse = move |x: f64| {
        let s = ((x - 0.5) / 0.05).powi(2);
        let dp = amp * (-s).exp();
        // Simple wave: isentropic, u = dp / (ρ c).
        Primitive::new(1.0 + dp / (c * c), dp / c, 1.0 + dp)
    };
    let residual = |outer: Boundary| {
        let grid = Grid::planar(0.0, 1.0, 200).unwrap();
        let b = Boundaries {
            inner: Boundary::Transmissive,
            outer,
        };
        let mut s =
            GasSolver::from_fn(grid, g, SchemeConfig::default(), b, |x, _| pulse(x), None).unwrap();
        s.advance_to(1.0 / c).unwrap();
        s.primitives()
            .iter()
            .map(|w| (w.p - 1.0).abs())
            .fold(0.0, f64::max)
            / amp
    };
    let open = residual(Boundary::AmbientOutflow(amb));
    let wall = residual(Boundary::Reflecting);
    eprintln!("acoustic pulse residual: outflow {open:.3e}, wall {wall:.3}");
    assert!(open < 0.01, "outflow leaves {open} of the pulse");
    assert!(wall > 0.5, "wall keeps {wall} of the pulse");
}

#[test]
fn stretched_radial_grid_agrees_with_uniform_grid() {
    // The cylindrical explosion on a geometrically stretched grid (ratio
    // 1.002, finer at the centre) against a uniform grid twice as fine:
    // L1(ρ) of the difference (measured 1.6e-3) stays at the level of the
    // 400-cell discretisation error of this problem (a few 1e-3).
    let mut cfg = BlastConfig::toro_cylindrical();
    let fine =
        gas::problems::cylindrical_blast_radial(&cfg, 1600, SchemeConfig::default()).unwrap();
    cfg.spacing = RadialSpacing::Geometric { ratio: 1.002 };
    let st = gas::problems::cylindrical_blast_radial(&cfg, 400, SchemeConfig::default()).unwrap();
    let g = Grid::radial(0.0, 1.0, 400, cfg.spacing).unwrap();
    let mut l1 = 0.0;
    for (i, &x) in st.x.iter().enumerate() {
        let k = ((x * 1600.0) as usize).min(1599);
        l1 += (st.rho[i] - fine.rho[k]).abs() * g.dr(i);
    }
    eprintln!("stretched vs uniform: L1 = {l1:.3e}");
    assert!(l1 < 4e-3, "L1 = {l1}");
}

#[test]
fn cell_sources_add_exactly_what_they_say() {
    // Uniform gas in a periodic box with uniform sources: no fluxes
    // differ, so after time t the volume integrals grow by S·V·t (to
    // round-off) and the gas accelerates uniformly.
    let grid = Grid::planar_2d(0.0, 1.0, 8, 1.0, 8).unwrap();
    let v_total = grid.total_volume();
    let mut s = GasSolver::from_fn(
        grid,
        IdealGas::default(),
        SchemeConfig::default(),
        Boundaries::both(Boundary::Periodic),
        |_, _| Primitive::new(1.0, 0.0, 1.0),
        None,
    )
    .unwrap();
    // Totals are O(0.1); round-off of 64 cells over the run: 1e-13 absolute.
    let t0 = s.totals();
    {
        let src = s.sources_mut();
        src.mass.fill(0.1); // kg/(m³ s)
        src.mom_r.fill(0.2); // N/m³
        src.mom_t.fill(-0.3);
        src.energy.fill(0.5); // W/m³
    }
    s.advance_to(0.5).unwrap();
    let t1 = s.totals();
    let t = s.time();
    assert!((t1.mass - t0.mass - 0.1 * v_total * t).abs() < 1e-13);
    assert!((t1.momentum_x - 0.2 * v_total * t).abs() < 1e-13);
    assert!((t1.momentum_y + 0.3 * v_total * t).abs() < 1e-13);
    assert!((t1.energy - t0.energy - 0.5 * v_total * t).abs() < 1e-12);
    let w = s.primitive(3, 5);
    assert!((w.rho - (1.0 + 0.1 * t)).abs() < 1e-13, "{w:?}");
    s.clear_sources();
    let before = s.totals();
    s.step().unwrap();
    assert!((s.totals().mass - before.mass).abs() < 1e-14);
}

#[test]
fn set_alpha_keeps_gas_content_and_refuses_bad_values() {
    let grid = Grid::radial(0.1, 1.0, 20, RadialSpacing::Uniform).unwrap();
    let mut s = GasSolver::from_fn(
        grid,
        IdealGas::default(),
        SchemeConfig::default(),
        Boundaries::both(Boundary::Reflecting),
        |_, _| Primitive::new(1.0, 0.0, 1.0),
        None,
    )
    .unwrap();
    let before = s.totals();
    let alpha = vec![0.5; 20];
    s.set_alpha(&alpha).unwrap();
    assert_eq!(s.totals(), before);
    // Same gas mass in half the gas volume: twice the density.
    assert!((s.primitive(4, 0).rho - 2.0).abs() < 1e-15);
    assert!(s.set_alpha(&[0.0; 20]).is_err());
    assert!(s
        .set_alpha(&[0.5; 3])
        .unwrap_err()
        .to_string()
        .contains("length"));
}

#[test]
fn shock_tube_feed_state_equals_overpressure_step_and_drives_a_radial_blast() {
    // The prescribed-state inflow with the Rankine–Hugoniot state gives the
    // same run, bit for bit, as the overpressure step that computes it.
    let g = IdealGas::default();
    let amb = Primitive::new(1.204, 0.0, 101_325.0);
    let dp = 1.0e5;
    let feed = gas::boundary::post_shock_state(&amb, dp, &g);
    let run = |inner: Boundary, grid: Grid| {
        let b = Boundaries {
            inner,
            outer: Boundary::AmbientOutflow(amb),
        };
        let mut s =
            GasSolver::from_fn(grid, g, SchemeConfig::default(), b, |_, _| amb, None).unwrap();
        s.advance_to(3.0e-4).unwrap();
        s
    };
    let by_state = |grid| {
        run(
            Boundary::Inflow(gas::InflowDrive::State(gas::StateHistory::Constant(feed))),
            grid,
        )
    };
    let by_dp = |grid| {
        run(
            Boundary::Inflow(gas::InflowDrive::Overpressure {
                history: gas::OverpressureHistory::step(dp).unwrap(),
                ambient: amb,
            }),
            grid,
        )
    };
    let planar = Grid::planar(0.0, 0.5, 200).unwrap();
    assert!(by_state(planar.clone()).conserved() == by_dp(planar).conserved());
    // Radial blast from a tube of radius 5 mm. p2/p_amb ≈ 1.99 exceeds the
    // critical ratio, so the inlet chokes: near r_0 the flow is quasi-steady
    // (r_0/c ≈ 15 µs ≪ t) and the largest pressure is the sonic pressure of
    // the feed's stagnation state, p* = p0 (2/(γ+1))^(γ/(γ−1)) = 0.528 p0
    // with p0 = p2 (1 + (γ−1)/2 M2²)^(γ/(γ−1)); cell values sit half a cell
    // into the supersonic expansion, so up to 10 % below it (measured 3 %).
    let radial = Grid::radial(5e-3, 0.3, 300, RadialSpacing::Uniform).unwrap();
    let s = by_dp(radial);
    let m2 = feed.u / g.sound_speed(feed.rho, feed.p);
    let p0 = feed.p * (1.0 + 0.2 * m2 * m2).powf(3.5);
    let p_sonic = p0 * (2.0f64 / 2.4).powf(3.5);
    let prim = s.primitives();
    let p_max = prim.iter().map(|w| w.p).fold(0.0, f64::max);
    assert!(
        p_max <= p_sonic * (1.0 + 1e-3) && p_max > 0.9 * p_sonic,
        "p_max {p_max}, sonic {p_sonic}"
    );
    // The shock (outermost cell 1 % of Δp0 above ambient) has run past
    // r = 0.1 m, where its peak is well below the planar post-shock 2 bar.
    let front = prim.iter().rposition(|w| w.p > amb.p + 0.01 * dp).unwrap();
    assert!(
        s.grid().r_centre(front) > 0.1,
        "shock at {}",
        s.grid().r_centre(front)
    );
    let p_max_out = prim[100..].iter().map(|w| w.p).fold(0.0, f64::max);
    assert!(
        p_max_out < amb.p + 0.5 * dp,
        "divergent shock must weaken: {p_max_out}"
    );
    assert!(prim
        .iter()
        .all(|w| w.rho > 0.0 && w.p > 0.0 && w.u.abs() < 1e3));
}

#[test]
fn radial_gas_replicated_in_theta_keeps_totals_time_and_azimuthal_uniformity() {
    // A radial blast with a porous band, stepped a while, then replicated on
    // 16 azimuthal cells: same totals to round-off, same time and counters,
    // every azimuthal cell equal, and the next step stays uniform in θ with
    // the radial solver's totals.
    let grid = Grid::radial(0.05, 1.0, 40, RadialSpacing::Uniform).unwrap();
    let alpha: Vec<f64> = (0..40)
        .map(|i| if (15..22).contains(&i) { 0.6 } else { 1.0 })
        .collect();
    let mut s = GasSolver::from_fn(
        grid,
        IdealGas::default(),
        SchemeConfig::default(),
        Boundaries::both(Boundary::Reflecting),
        |r, _| Primitive::new(1.0, 0.0, if r < 0.3 { 10.0 } else { 1.0 }),
        Some(&alpha),
    )
    .unwrap();
    s.record_nozzling(true);
    for _ in 0..5 {
        s.step().unwrap();
    }
    let p = s.replicated_in_theta(16).unwrap();
    assert_eq!(p.grid().n_theta(), 16);
    assert_eq!(p.grid().r_faces(), s.grid().r_faces());
    assert_eq!((p.time(), p.steps()), (s.time(), s.steps()));
    let (a, b) = (s.totals(), p.totals());
    assert!((a.mass - b.mass).abs() <= 1e-14 * a.mass, "{a:?} {b:?}");
    assert!(
        (a.energy - b.energy).abs() <= 1e-14 * a.energy,
        "{a:?} {b:?}"
    );
    for j in 0..16 {
        assert_eq!(p.primitive(7, j), s.primitive(7, 0));
        assert_eq!(p.alpha()[j * 40 + 17], 0.6);
    }
    assert_eq!(p.stable_dt(), s.stable_dt());
    let mut p = p;
    let dt = s.step().unwrap();
    p.step_max(dt).unwrap();
    let w0 = p.primitive(20, 0);
    for j in 1..16 {
        let w = p.primitive(20, j);
        assert!((w.rho - w0.rho).abs() <= 1e-12 * w0.rho, "{w:?} {w0:?}");
    }
    let (a, b) = (s.totals(), p.totals());
    assert!((a.mass - b.mass).abs() <= 1e-12 * a.mass, "{a:?} {b:?}");
    assert!(p.solid_pressure_force().is_some());
    // Only a one-cell cylindrical grid is replicated.
    assert!(p.replicated_in_theta(4).is_err());
}
