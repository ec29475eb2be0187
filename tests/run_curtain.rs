//! The shock-tube particle curtain (`geometry.kind = "curtain"`,
//! docs/curtain.md): the plateau detector on synthetic signals, the planar
//! gas against the exact shock relations (the incident shock of an inert
//! channel, the normal reflection off a rigid wall), a small curtain at
//! Mach 1.5 through the binary with `--set inflow.mach=1.5`, and the
//! curtain's refusals of ring keys and modes.

use std::process::Command;

use shockjet::case::Case;
use shockjet::diagnostics::curtain::{
    percentile, transmitted_plateau, upstream_plateaus, PlateauWindow, ShockPressures,
};
use shockjet::run::curtain::{gas_solver, incident_shock, Curtain};

mod common;
use common::{bin, number, root, summary, TestDir};

fn sand_case(sets: &[&str]) -> Case {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Case::from_path(&root().join("cases/curtain-sand50.toml"), &sets).expect("case parses")
}

#[test]
fn percentiles_follow_the_linear_rule() {
    let v = [1.0, 2.0, 3.0, 4.0, 5.0];
    assert_eq!(percentile(&v, 0.0), 1.0);
    assert_eq!(percentile(&v, 50.0), 3.0);
    assert_eq!(percentile(&v, 100.0), 5.0);
    // rank (n − 1)·q/100 = 0.04 → 1 + 0.04.
    assert!((percentile(&v, 1.0) - 1.04).abs() < 1e-12);
    assert!(percentile(&[], 1.0).is_nan());
}

/// A synthetic upstream signal: p1, the incident jump with a 1 % overshoot
/// sample, the incident plateau, a reflected rise spread over 4 µs, a
/// plateau with ±0.5 % alternating noise, then a slow decay (the
/// curtain opening up) that a window placed too late would catch.
#[test]
fn plateau_detector_finds_synthetic_plateaus() {
    let (p1, p2, p5, pr) = (1.0e5, 2.0e5, 4.0e5, 3.0e5);
    let dt = 0.25e-6;
    let t: Vec<f64> = (0..800).map(|k| k as f64 * dt).collect();
    let up: Vec<f64> = t
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            let us = t * 1e6;
            let noise = if k % 2 == 0 { 1.005 } else { 0.995 };
            if us < 10.0 {
                p1
            } else if us < 10.5 {
                1.01 * p2
            } else if us < 30.0 {
                p2
            } else if us < 34.0 {
                p2 + (pr - p2) * (us - 30.0) / 4.0
            } else if us < 80.0 {
                pr * noise
            } else {
                pr * noise * (1.0 - 0.01 * (us - 80.0))
            }
        })
        .collect();
    let refs = ShockPressures {
        ambient: p1,
        incident: p2,
        rigid_reflected: p5,
    };
    let window = PlateauWindow {
        lag: 10e-6,
        length: 20e-6,
    };
    let (inc, refl) = upstream_plateaus(&t, &up, refs, window);
    let (inc, refl) = (inc.expect("incident"), refl.expect("reflected"));
    // The crossings, interpolated between samples: p1 + ½(p2 − p1) at 10 µs
    // (the rise is one sample wide), p2 + 0.1(p5 − p2) = 2.2e5 at 30.8 µs.
    assert!((inc.passage_s - 10e-6).abs() <= dt, "{inc:?}");
    assert!((refl.passage_s - 30.8e-6).abs() < 1e-9, "{refl:?}");
    assert_eq!(inc.pressure, p2, "the median drops the overshoot sample");
    // The median of alternating ±0.5 % samples lies between them.
    assert!((refl.pressure / pr - 1.0).abs() <= 0.005, "{refl:?}");
    assert!(refl.window_s[1] < 80e-6, "window inside the plateau");

    // Downstream: a weaker shock at 20 µs to 1.5e5, flat.
    let down: Vec<f64> = t
        .iter()
        .map(|&t| if t < 20e-6 { p1 } else { 1.5e5 })
        .collect();
    let tr = transmitted_plateau(&t, &down, refs, window).expect("transmitted");
    assert_eq!(tr.pressure, 1.5e5);
    // A run ending inside the window gives no plateau.
    let short = &t[..150];
    assert!(transmitted_plateau(short, &down[..150], refs, window).is_none());
}

/// Probe samples of a bare planar gas (no grains) of the curtain case,
/// every `every` s up to `t_end` s.
fn probe_history(
    solver: &mut gas::GasSolver,
    x: f64,
    every: f64,
    t_end: f64,
) -> (Vec<f64>, Vec<f64>) {
    let grid = solver.grid().clone();
    let i = grid.r_faces().partition_point(|&f| f <= x) - 1;
    let (mut t, mut p) = (vec![0.0], vec![solver.primitive(i, 0).p]);
    while solver.time() < t_end {
        let next = solver.time() + every;
        solver.advance_to(next).expect("gas step");
        t.push(solver.time());
        p.push(solver.primitive(i, 0).p);
    }
    (t, p)
}

#[test]
fn inert_channel_and_rigid_wall_match_the_shock_relations() {
    let case = sand_case(&["inflow.mach=1.5"]);
    let curtain = Curtain::of(&case);
    let shock = incident_shock(&case).unwrap();
    let p1 = case.gas.ambient_pressure;
    let refs = ShockPressures {
        ambient: p1,
        incident: shock.post_shock.pressure,
        rigid_reflected: shock.reflected.pressure,
    };
    let t_star = curtain.thickness / shock.shock_speed;
    let window = PlateauWindow {
        lag: 5.0 * t_star,
        length: 10.0 * t_star,
    };

    // Inert: the curtain's gas without grains; the incident plateau at the
    // upstream probe is the Rankine–Hugoniot p2. The scheme is conservative
    // and the inflow ghost holds state 2 exactly, so behind the captured
    // shock the gas is state 2 up to the start-up wave of the first steps;
    // measured 1.9e-5, so 1e-4 (five times that) catches any real error
    // (a wrong state in the ghost or a wrong flux is off by percents).
    let mut solver = gas_solver(&case, &curtain).unwrap();
    let (t, p) = probe_history(&mut solver, curtain.probe_upstream, 0.5e-6, 80e-6);
    let (inc, refl) = upstream_plateaus(&t, &p, refs, window);
    let inc = inc.expect("incident plateau");
    let want = shock.post_shock.pressure;
    eprintln!(
        "inert: incident plateau / RH − 1 = {:e}",
        inc.pressure / want - 1.0
    );
    assert!(
        (inc.pressure / want - 1.0).abs() < 1e-4,
        "incident plateau {} Pa vs Rankine–Hugoniot {want} Pa",
        inc.pressure
    );
    assert!(refl.is_none(), "nothing reflects in an inert channel");

    // Rigid wall at the curtain's upstream face: the reflected plateau at
    // the probe is the normal-reflection p5. The captured reflection leaves
    // the wall-heating error in ρ and T near the wall, not in p: measured
    // 1.1e-5, bound 1e-4 as for the incident plateau.
    let grid = gas::Grid::planar(curtain.x_min, 0.0, solver.grid().n_r() / 2).unwrap();
    let ambient = shockjet::run::setup::ambient_gas(&case);
    let boundaries = gas::Boundaries {
        inner: gas::Boundary::Inflow(
            gas::InflowDrive::incident_shock(shock.mach, &ambient).unwrap(),
        ),
        outer: gas::Boundary::Reflecting,
    };
    let cells = grid.cells();
    let mut wall = gas::GasSolver::new(
        grid,
        gas::IdealGas::new(case.gas.gamma).unwrap(),
        gas::SchemeConfig {
            cfl: case.gas.cfl,
            ..gas::SchemeConfig::default()
        },
        boundaries,
        &vec![ambient.primitive(); cells],
        None,
    )
    .unwrap();
    let (t, p) = probe_history(&mut wall, curtain.probe_upstream, 0.5e-6, 90e-6);
    let (inc, refl) = upstream_plateaus(&t, &p, refs, window);
    assert!((inc.expect("incident").pressure / want - 1.0).abs() < 1e-4);
    let refl = refl.expect("reflected plateau");
    let want5 = shock.reflected.pressure;
    eprintln!(
        "rigid wall: reflected plateau / RH − 1 = {:e}",
        refl.pressure / want5 - 1.0
    );
    assert!(
        (refl.pressure / want5 - 1.0).abs() < 1e-4,
        "reflected plateau {} Pa vs rigid-wall {want5} Pa",
        refl.pressure
    );
}

/// A small curtain: 40 d_p wide (about 320 grains), 200 d_p of gas ahead
/// and 300 behind, 120 µs: the shock arrives after ~20 µs, both plateau
/// windows close by ~70 µs.
const SMALL: &[&str] = &[
    "--set",
    "inflow.mach=1.5",
    "--set",
    "geometry.height_dp=40",
    "--set",
    "geometry.upstream_dp=200",
    "--set",
    "geometry.downstream_dp=300",
    "--set",
    "time.end_time=120e-6",
    "--set",
    "output.plots=false",
];

#[test]
fn small_curtain_at_mach_1_5_reflects_transmits_and_spreads() {
    let dir = TestDir::new("curtain", "small");
    let o = Command::new(bin())
        .args(["--threads", "2", "run"])
        .arg(root().join("cases/curtain-sand50.toml"))
        .arg("--out")
        .arg(dir.path())
        .arg("--quiet")
        .args(SMALL)
        .output()
        .expect("spawn shockjet");
    assert!(
        o.status.success(),
        "shockjet run failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let s = summary(dir.path());
    assert_eq!(s["status"], "completed");
    assert_eq!(s["scene"], "curtain");
    assert_eq!(s["mach"], 1.5);
    assert!(s.get("kink_tau").is_none(), "no ring diagnostics");
    let incident_rh = number(&s, "incident_pressure_ratio_rankine_hugoniot");
    let incident = number(&s, "incident_pressure_ratio");
    let reflected = number(&s, "reflected_pressure_ratio");
    let transmitted = number(&s, "transmitted_pressure_ratio");
    let rigid = number(&s, "rigid_wall_reflected_pressure_ratio");
    // The probe's incident plateau is the Rankine–Hugoniot one (the grains
    // are downstream of it; 1e-4 as in the inert test).
    assert!(
        (incident / incident_rh - 1.0).abs() < 1e-4,
        "{incident} vs {incident_rh}"
    );
    assert!(
        incident_rh < reflected && reflected < rigid,
        "reflected {reflected} not between incident {incident_rh} and rigid wall {rigid}"
    );
    assert!(
        1.0 < transmitted && transmitted < incident_rh,
        "transmitted {transmitted} not between 1 and the incident {incident_rh}"
    );
    let edges = s["cloud_edges"].as_array().expect("cloud_edges");
    assert!(
        edges.len() >= 9,
        "{} cloud_edges entries in 100 µs",
        edges.len()
    );
    let d_mm = 0.05;
    let mut last_width = 0.0;
    for e in edges {
        let (t, p01, p99) = (number(e, "t_us"), number(e, "p01_mm"), number(e, "p99_mm"));
        assert!(t >= 0.0 && p01 >= 0.0 && p99 > p01, "{e}");
        let width = p99 - p01;
        // Non-decreasing up to 0.1 d_p: over the first ~20 µs the upstream
        // grains move before the downstream ones, so the curtain first
        // compacts, by at most 0.05 d_p in the six runs of docs/curtain.md
        // (2.5 µm here), before it spreads.
        assert!(
            width >= last_width - 0.1 * d_mm,
            "width {width} mm after {last_width} mm"
        );
        last_width = width;
    }
    let first = &edges[0];
    let final_width = last_width;
    let initial_width = number(first, "p99_mm") - number(first, "p01_mm");
    assert!(final_width > initial_width, "the cloud spreads");
    let n = number(&s, "n_particles");
    assert!((250.0..400.0).contains(&n), "{n} grains");
    let phi = number(&s, "solid_volume_fraction");
    assert!((phi - 0.21).abs() < 0.002, "placed φ = {phi}");
}

fn refused(sets: &[&str]) -> String {
    let mut cmd = Command::new(bin());
    cmd.arg("run")
        .arg(root().join("cases/curtain-sand50.toml"))
        .args(["--out", "/nonexistent/never-written", "--quiet"]);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let o = cmd.output().expect("spawn shockjet");
    assert!(!o.status.success(), "{sets:?} was accepted");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn curtain_refuses_the_force_mode_and_ring_keys_naming_the_key() {
    let e = refused(&["loading.mode=\"force\""]);
    assert!(e.contains("loading.mode") && e.contains("coupled"), "{e}");
    let e = refused(&["geometry.width_dp=20"]);
    assert!(e.contains("geometry.width_dp"), "{e}");
    let e = refused(&["geometry.solid_volume_fraction=0.7"]);
    assert!(
        e.contains("geometry.solid_volume_fraction") && e.contains("0.5"),
        "{e}"
    );
    let e = refused(&["diagnostics.probe_upstream_dp=500"]);
    assert!(e.contains("diagnostics.probe_upstream_dp"), "{e}");
    // A ring case refuses curtain keys.
    let o = Command::new(bin())
        .arg("run")
        .arg(root().join("cases/ci-tiny.toml"))
        .args(["--out", "/nonexistent/never-written", "--quiet"])
        .args(["--set", "geometry.thickness_dp=20"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("geometry.thickness_dp") && e.contains("curtain"),
        "{e}"
    );
}
