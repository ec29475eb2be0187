//! `shockjet bench ring CASE --steps N --json`: the loaded ring of
//! `cases/ci-tiny.toml` timed in its force and coupled modes (values sane and
//! consistent with each other; no timing is asserted), and bad input refused
//! with the flag or key named.

use std::process::{Command, Output};

mod common;
use common::root;

fn bench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shockjet"))
        .args(["--threads", "2", "bench", "ring"])
        .args(args)
        .output()
        .expect("binary runs")
}

fn tiny() -> String {
    root().join("cases/ci-tiny.toml").display().to_string()
}

fn report(args: &[&str]) -> serde_json::Value {
    let o = bench(args);
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

fn num(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} = {} is not a number: {v}", v[key]))
}

/// The report's own arithmetic and the stage times inside the wall time.
fn check_consistent(r: &serde_json::Value, steps: u64, warmup: u64) {
    assert_eq!(r["steps"], steps, "{r}");
    assert_eq!(r["warmup_steps"], warmup, "{r}");
    assert_eq!(r["threads"], 2, "{r}");
    let n = num(r, "particles");
    // ci-tiny's generator fills 0.75 of its annulus with grains of d_p(1 ± 0.2):
    // 532.9 expected, ± 21 (4σ of the draw; as tests/run_force.rs).
    assert!((n - 532.9).abs() < 21.0, "{n} grains");
    let wall = num(r, "wall_seconds");
    let rate = num(r, "particle_steps_per_second");
    assert!(wall > 0.0 && rate.is_finite() && rate > 0.0, "{r}");
    assert!(
        (rate * wall / (n * steps as f64) - 1.0).abs() < 1e-12,
        "{r}"
    );
    let (dem, nb, fi) = (
        num(r, "dem_seconds"),
        num(r, "neighbour_seconds"),
        num(r, "force_integrate_seconds"),
    );
    assert!((dem - nb - fi).abs() <= 1e-12 * dem.max(1e-9), "{r}");
    let hook = num(r, "loading_hook_seconds");
    let other = num(r, "other_seconds");
    assert!(fi > 0.0 && nb >= 0.0 && hook >= 0.0 && other >= 0.0, "{r}");
    // The stage timers run inside the timed window (1 µs for the clock reads).
    assert!(dem + hook <= wall + 1e-6, "{r}");
    assert!((dem + hook + other - wall).abs() <= 1e-6, "{r}");
    // ci-tiny's dt: 1 % of the Rayleigh time of its smallest softened grain, ~2 ns.
    let dt = num(r, "dt");
    assert!(dt > 1e-10 && dt < 1e-8, "dt {dt}");
    assert!(num(r, "setup_seconds") > 0.0, "{r}");
    // The timed stage of the run: τ = steps·dt/t*, t* = w/D = 6 d_p / 300 m/s
    // = 1 µs for ci-tiny (round-off of the summed time steps: 1e-9).
    let t_star = 6.0 * 50e-6 / 300.0;
    let tau = |k: u64| k as f64 * dt / t_star;
    let (t0, t1) = (num(r, "tau_start"), num(r, "tau_end"));
    assert!((t0 / tau(warmup) - 1.0).abs() < 1e-9, "{r}");
    assert!((t1 / tau(warmup + steps) - 1.0).abs() < 1e-9, "{r}");
}

#[test]
fn the_loaded_tiny_ring_reports_sane_rates_in_both_modes() {
    let force = report(&[&tiny(), "--steps", "300", "--warmup", "20", "--json"]);
    assert_eq!(force["case"], "ci-tiny");
    assert_eq!(force["loading"], "force");
    check_consistent(&force, 300, 20);
    // The load is on: the cusp loading did work on the grains, and the ring
    // is in contact (the relaxed 0.75 packing is loose, Z = 0 at rest for
    // most grains; measured Z 0.74 after these 320 steps, 2.4 after 2200).
    assert!(num(&force, "loading_work_j") > 0.0, "{force}");
    assert!(num(&force, "contacts_per_particle") > 0.0, "{force}");

    // The coupled mode: gas steps outside the DEM stages, the same grains.
    let gas = report(&[
        &tiny(),
        "--steps",
        "200",
        "--warmup",
        "20",
        "--set",
        "loading.mode=coupled",
        "--json",
    ]);
    assert_eq!(gas["loading"], "coupled");
    check_consistent(&gas, 200, 20);
    assert_eq!(gas["particles"], force["particles"]);
    assert_eq!(gas["dt"], force["dt"]);
    assert!(num(&gas, "other_seconds") > 0.0, "gas steps: {gas}");
}

#[test]
fn bad_bench_ring_input_is_refused_by_name() {
    let curtain = root().join("cases/curtain-p100.toml").display().to_string();
    let t = tiny();
    for (args, expect) in [
        (vec![t.as_str(), "--steps", "0"], "--steps 0"),
        (vec![t.as_str()], "--steps"),
        (
            vec![t.as_str(), "--steps", "5", "--warmup", "20000000"],
            "--warmup",
        ),
        (
            vec![t.as_str(), "--steps", "5", "--set", "contact.softening=0.1"],
            "contact.softening",
        ),
        (vec![curtain.as_str(), "--steps", "5"], "geometry.kind"),
        (vec![t.as_str(), "--steps", "5", "--out", "x"], "--out"),
        (vec![], "<CASE>"),
    ] {
        let o = bench(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(expect),
            "{args:?}: expected `{expect}` in {err}"
        );
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}
