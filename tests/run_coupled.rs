//! The gas modes end to end on `cases/ci-tiny.toml` beside the force mode:
//! the coupled and one-way runs complete, the gas pushes the ring outward
//! through drag and the pressure gradient, results are bitwise identical for
//! one and two threads, the gas fields read back from run.h5 with their
//! units (and with h5py where present), and bad gas input is refused with
//! the key named.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use shockjet::output::h5::H5File;

mod common;
use common::{bin, number, root, summary};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("shockjet-coupled-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `shockjet --threads T run ci-tiny --out OUT --quiet --set output.plots=false EXTRA...`
/// (the shared coupled run turns the plots back on).
fn run(threads: usize, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(bin())
        .args(["--threads", &threads.to_string(), "run"])
        .arg(root().join("cases/ci-tiny.toml"))
        .arg("--out")
        .arg(out)
        .args([
            "--quiet",
            "--set",
            "output.plots=false",
            "--set",
            "time.end_tau=8",
        ])
        .args(extra)
        .output()
        .expect("spawn shockjet")
}

fn run_ok(threads: usize, tag: &str, extra: &[&str]) -> PathBuf {
    let out = scratch(tag);
    let o = run(threads, &out, extra);
    assert!(
        o.status.success(),
        "shockjet run {extra:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

fn coupled() -> &'static Path {
    static OUT: OnceLock<PathBuf> = OnceLock::new();
    OUT.get_or_init(|| {
        run_ok(
            2,
            "coupled-2",
            &["--loading", "coupled", "--set", "output.plots=true"],
        )
    })
}

#[test]
fn coupled_run_pushes_the_ring_out_and_books_its_costs_and_impulses() {
    let s = summary(coupled());
    assert_eq!(s["status"], "completed");
    assert_eq!(s["loading"], "coupled");
    assert_eq!(s["coupling"], "coupled");
    assert_eq!(s["overpressure_source"], "loading.overpressure");
    // The gas has stepped, each step holding a whole number ≥ 1 of DEM steps.
    let gas_steps = number(&s, "gas_steps");
    let steps = number(&s, "steps");
    assert!(gas_steps >= 10.0, "{gas_steps} gas steps");
    assert!(
        (number(&s, "subcycles_mean") * gas_steps - steps).abs() < 1e-6 * steps,
        "subcycles × gas steps = DEM steps"
    );
    // The blast flows outward through the ring: both forces push outward
    // (the drag along the outward flow, the pressure gradient down the
    // pressure drop across the ring).
    let drag = number(&s, "impulse_drag_radial_ns");
    let pg = number(&s, "impulse_pressure_gradient_radial_ns");
    assert!(
        drag > 0.0 && pg > 0.0,
        "drag {drag}, pressure gradient {pg}"
    );
    // The work the gas did is what the grains gained, less what their
    // contacts dissipated: positive, and the DEM's own account closes with
    // it as its external work (round-off plus the O(dt²) Verlet error of
    // the contacts, the force mode's 1e-4 bound).
    assert!(number(&s, "work_on_grains_j") > 0.0);
    assert!(number(&s, "energy_budget_error") < 1e-4);
    // Gas + grains: the gas's energy change less what crossed the grid's
    // ends equals minus the work on the grains, and its mass change what
    // crossed the ends, to round-off (sums over ~10³ cells and ~10² steps:
    // 1e-10 is far above it and far below any real leak).
    assert!(number(&s, "gas_energy_budget_error") < 1e-10);
    assert!(number(&s, "gas_mass_budget_error") < 1e-10);
    // The cost split is booked and inside the wall time.
    let parts = number(&s, "gas_seconds") + number(&s, "transfer_seconds");
    assert!(parts > 0.0 && parts < number(&s, "wall_time_s"));
    // R_in grows: the ring is pushed out.
    let f = H5File::open(&coupled().join("run.h5")).unwrap();
    let ts = f.timeseries().unwrap();
    let r = ts.column("r_inner_mean").unwrap();
    assert!(
        r.last().unwrap() > &r[0],
        "R_in {} -> {}",
        r[0],
        r.last().unwrap()
    );
    // The gas mass only changes through the boundaries: it grows as the
    // inflow fills the cell.
    let m = ts.column("gas_mass").unwrap();
    assert!(m.last().unwrap() > &m[0]);
    // The DEM's external work is the gas coupling's work on the grains
    // (the ledger books each kick as the DEM does): to round-off.
    let w_dem = *ts.column("external_work").unwrap().last().unwrap();
    let w_gas = *ts.column("work_on_grains").unwrap().last().unwrap();
    assert!(
        (w_dem - w_gas).abs() <= 1e-10 * w_gas.abs(),
        "DEM external work {w_dem} vs gas work on grains {w_gas}"
    );
}

/// φ* and the kink of the coupled run, recomputed from its time series and
/// held to their physical ranges (tests/common: check_kink_and_phi_star).
#[test]
fn coupled_phi_star_and_kink_follow_their_rules() {
    let d_p = 50e-6;
    common::check_kink_and_phi_star(
        coupled(),
        &common::RingDims {
            outer_radius: 18.0 * d_p,
            grain_diameter: d_p,
            bin_width: 2.0 * d_p,
        },
    );
}

#[test]
fn one_way_run_completes_and_names_its_mode() {
    let out = run_ok(2, "one-way", &["--loading", "one-way"]);
    let s = summary(&out);
    assert_eq!(s["status"], "completed");
    assert_eq!(s["loading"], "one-way");
    assert!(number(&s, "impulse_drag_radial_ns") > 0.0);
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn coupled_results_identical_for_one_and_two_threads() {
    let one = run_ok(1, "coupled-1", &["--loading", "coupled"]);
    let a = H5File::open(&one.join("run.h5")).unwrap();
    let b = H5File::open(&coupled().join("run.h5")).unwrap();
    let (ta, tb) = (a.timeseries().unwrap(), b.timeseries().unwrap());
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    assert_eq!(bits(ta.time_s()), bits(tb.time_s()));
    for name in ta.names() {
        let (x, y) = (ta.column(name).unwrap(), tb.column(name).unwrap());
        assert_eq!(
            bits(x),
            bits(y),
            "column {name} differs between 1 and 2 threads"
        );
    }
    let (ia, ib) = (a.snapshot_indices().unwrap(), b.snapshot_indices().unwrap());
    assert_eq!(ia, ib);
    let last = *ia.last().unwrap();
    let (sa, sb) = (a.snapshot(last).unwrap(), b.snapshot(last).unwrap());
    assert_eq!(sa.position, sb.position);
    assert_eq!(sa.velocity, sb.velocity);
    let g = format!("/snapshots/{last:06}/gas/pressure");
    assert_eq!(
        bits(&a.read::<f64>(&g).unwrap().0),
        bits(&b.read::<f64>(&g).unwrap().0)
    );
    let _ = std::fs::remove_dir_all(one);
}

#[test]
fn gas_fields_are_in_the_snapshots_with_units() {
    let f = H5File::open(&coupled().join("run.h5")).unwrap();
    let s = summary(coupled());
    let (n_r, n_t) = (
        s["gas_cells_r"].as_u64().unwrap() as usize,
        s["gas_cells_theta"].as_u64().unwrap() as usize,
    );
    let last = *f.snapshot_indices().unwrap().last().unwrap();
    let g = format!("/snapshots/{last:06}/gas");
    assert_eq!(f.read_1d::<f64>(&format!("{g}/r")).unwrap().len(), n_r);
    assert_eq!(f.read_1d::<f64>(&format!("{g}/theta")).unwrap().len(), n_t);
    for (name, unit) in [
        ("density", "kg/m^3"),
        ("velocity_r", "m/s"),
        ("velocity_theta", "m/s"),
        ("pressure", "Pa"),
        ("alpha", "1"),
    ] {
        let path = format!("{g}/{name}");
        let (v, shape) = f.read::<f64>(&path).unwrap();
        assert_eq!(shape, vec![n_t, n_r], "{path}");
        assert!(v.iter().all(|x| x.is_finite()), "{path}");
        assert_eq!(f.attr_text(&path, "unit").unwrap(), unit, "{path}");
    }
    // α lies in [α_min, 1]; the ring is in the grid, so some cells hold grains.
    let alpha = f.read::<f64>(&format!("{g}/alpha")).unwrap().0;
    assert!(alpha.iter().all(|&a| (0.2..=1.0).contains(&a)));
    assert!(alpha.iter().any(|&a| a < 0.9));
    // Pressure above ambient somewhere: the blast is in the cell.
    let p = f.read::<f64>(&format!("{g}/pressure")).unwrap().0;
    assert!(p.iter().any(|&p| p > 1.2e5));
}

#[test]
fn gas_fields_read_back_with_h5py() {
    let script = r#"
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
snaps = sorted(f["snapshots"].keys())
g = f["snapshots"][snaps[-1]]["gas"]
n_t, n_r = g["pressure"].shape
assert g["r"].shape == (n_r,) and g["theta"].shape == (n_t,)
for k in ("density", "velocity_r", "velocity_theta", "pressure", "alpha"):
    a = np.asarray(g[k])
    assert a.shape == (n_t, n_r) and np.all(np.isfinite(a)), k
u = g["pressure"].attrs["unit"]
u = u.decode() if isinstance(u, bytes) else str(u)
assert u == "Pa", u
print("ok")
"#;
    common::assert_h5py_reads(script, &coupled().join("run.h5"), "the gas fields");
}

#[test]
fn bad_gas_input_is_refused_with_the_key_named() {
    for (extra, key) in [
        // Cells wider than half the 6-grain ring cannot resolve it.
        (
            vec!["--loading", "coupled", "--set", "gas.cell_dp=4"],
            "gas.cell_dp",
        ),
        (
            vec!["--loading", "coupled", "--set", "gas.alpha_min=0"],
            "gas.alpha_min",
        ),
        (
            vec!["--loading", "coupled", "--set", "gas.tube_radius=1"],
            "gas.tube_radius",
        ),
        (
            vec!["--loading", "coupled", "--set", "gas.cfl=1.5"],
            "gas.cfl",
        ),
        (
            vec!["--loading", "coupled", "--set", "inflow.mach=0.5"],
            "inflow.mach",
        ),
        (vec!["--set", "inflow.mapping=\"bogus\""], "inflow.mapping"),
        (
            vec!["--loading", "coupled", "--set", "gas.drag.law=\"stokes\""],
            "law",
        ),
        (
            vec![
                "--loading",
                "coupled",
                "--set",
                "gas.azimuthal=\"axisymmetric\"",
                "--set",
                "gas.n_theta=64",
            ],
            "gas.n_theta",
        ),
        (
            vec![
                "--loading",
                "coupled",
                "--set",
                "gas.azimuthal=\"adaptive\"",
                "--set",
                "gas.switch_threshold_dp=0",
            ],
            "gas.switch_threshold_dp",
        ),
        (
            vec![
                "--loading",
                "coupled",
                "--set",
                "gas.azimuthal=\"adaptive\"",
                "--set",
                "gas.switch_threshold_dp=50",
            ],
            "gas.switch_threshold_dp",
        ),
        (
            vec!["--loading", "coupled", "--set", "gas.switch_threshold_dp=1"],
            "gas.switch_threshold_dp",
        ),
        (
            vec![
                "--loading",
                "coupled",
                "--set",
                "gas.azimuthal=\"sometimes\"",
            ],
            "azimuthal",
        ),
    ] {
        let o = run(1, &scratch("refused"), &extra);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(key), "{extra:?}: expected `{key}` in: {err}");
        assert!(!err.contains("panicked"), "{extra:?}: {err}");
    }
}

#[test]
fn incident_mach_sets_the_load_and_is_named() {
    // Mach 1.3 through Rankine–Hugoniot: Δp0 = p1·2γ/(γ+1)(M² − 1) = 0.807 bar.
    let out = run_ok(
        2,
        "mach",
        &["--set", "inflow.mach=1.3", "--set", "time.end_tau=2"],
    );
    let s = summary(&out);
    let dp = s["overpressure"]["overpressure"].as_f64().unwrap();
    let expect = 101_325.0 * 2.0 * 1.4 / 2.4 * (1.3f64 * 1.3 - 1.0);
    assert!((dp - expect).abs() < 1e-9 * expect, "{dp} vs {expect}");
    let source = s["overpressure_source"].as_str().unwrap();
    assert!(
        source.contains("inflow.mach = 1.3") && source.contains("rankine-hugoniot"),
        "{source}"
    );
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn run_xdmf_describes_the_particles_and_the_gas_of_every_snapshot() {
    let c = common::check_xdmf(coupled());
    assert!(c.steps >= 2, "{c:?}");
    assert_eq!(c.particle_grids, c.steps);
    assert_eq!(c.gas_grids, c.steps);
}

#[test]
fn run_xdmf_of_an_axisymmetric_gas_grid_is_a_polyline() {
    let out = run_ok(
        2,
        "axisymmetric",
        &[
            "--loading",
            "coupled",
            "--set",
            "gas.azimuthal=\"axisymmetric\"",
            "--set",
            "time.end_tau=2",
        ],
    );
    let c = common::check_xdmf(&out);
    assert_eq!(c.gas_grids, c.steps);
    let text = std::fs::read_to_string(out.join("run.xdmf")).unwrap();
    assert!(text.contains("TopologyType=\"Polyline\""));
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn gas_runs_plot_the_pressure_field_the_gas_profiles_and_the_impulses() {
    let plots = coupled().join("plots");
    for png in ["gas_pressure", "gas_profiles", "gas_impulse", "snapshot"] {
        let p = plots.join(format!("{png}.png"));
        let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!(&bytes[1..4], b"PNG", "{} is not a PNG", p.display());
        // A picture, not an empty canvas: 10 kB is far below any drawn plot.
        assert!(
            bytes.len() > 10_000,
            "{}: {} bytes",
            p.display(),
            bytes.len()
        );
    }
    // Only finished files (the plots are written atomically).
    assert!(common::listing(&plots).iter().all(|n| n.ends_with(".png")));
}

/// The adaptive gas grid with a threshold low enough to switch early in the
/// ci-tiny run (the inner surface's spread grows by 0.001 d_p within the
/// first few µs).
const ADAPTIVE: [&str; 6] = [
    "--loading",
    "coupled",
    "--set",
    "gas.azimuthal=\"adaptive\"",
    "--set",
    "gas.switch_threshold_dp=0.001",
];

#[test]
fn adaptive_gas_grid_switches_once_conserves_and_is_described_by_run_xdmf() {
    // Radial first (the t = 0 snapshot is 1 × n_r), polar after the switch
    // (n_θ × n_r, the same radial cells); summary.json says when and why;
    // the gas mass and energy columns are continuous across the switch
    // (the replication keeps them to round-off: the only change at the
    // switch's sample is the coupling step's own, bounded by the steps
    // around it); run.xdmf refers each snapshot to its grid.
    let two = run_ok(2, "adaptive-2", &ADAPTIVE);
    let s = summary(&two);
    assert_eq!(s["status"], "completed");
    let t_switch = number(&s, "gas_switch_time_s");
    assert!(number(&s, "gas_switch_criterion_dp") >= 0.001);
    assert_eq!(number(&s, "gas_switch_threshold_dp"), 0.001);
    let n_theta = s["gas_cells_theta"].as_u64().unwrap() as usize;
    let n_r = s["gas_cells_r"].as_u64().unwrap() as usize;
    assert!(n_theta >= 8, "{n_theta}");
    let h5 = H5File::open(&two.join("run.h5")).unwrap();
    let indices = h5.snapshot_indices().unwrap();
    let mut shapes = Vec::new();
    for &i in &indices {
        let g = format!("/snapshots/{i:06}");
        let t = h5.attr_f64(&g, "time_s").unwrap();
        let shape = h5.shape(&format!("{g}/gas/pressure")).unwrap();
        let want = if t < t_switch { 1 } else { n_theta };
        assert_eq!(
            shape,
            vec![want, n_r],
            "{g} at t = {t} s (switch at {t_switch} s)"
        );
        shapes.push(shape[0]);
    }
    assert!(
        shapes.contains(&1) && shapes.contains(&n_theta),
        "{shapes:?}"
    );
    let series = h5.timeseries().unwrap();
    let mass = series.column("gas_mass").unwrap();
    let k = series.time_s().iter().position(|&t| t >= t_switch).unwrap();
    // The sample at the switch: its jump is no larger than the sample
    // steps' changes around it (no extra mass from the replication).
    let step = |j: usize| (mass[j] - mass[j - 1]).abs();
    assert!(k >= 2 && k + 1 < mass.len());
    assert!(
        step(k) <= 3.0 * step(k - 1).max(step(k + 1)) + 1e-12 * mass[k],
        "gas mass jumps at the switch: {:?}",
        &mass[k - 2..k + 2]
    );
    let c = common::check_xdmf(&two);
    assert_eq!(c.gas_grids, c.steps);
    let text = std::fs::read_to_string(two.join("run.xdmf")).unwrap();
    assert!(text.contains("run.h5:/gas_grid/segments"));
    assert!(text.contains("run.h5:/gas_grid_polar/node_xy"));
    // Bitwise the same with one thread.
    let one = run_ok(1, "adaptive-1", &ADAPTIVE);
    let s1 = summary(&one);
    assert_eq!(s1["gas_switch_time_s"], s["gas_switch_time_s"]);
    assert_eq!(s1["gas_switch_criterion_dp"], s["gas_switch_criterion_dp"]);
    let a = H5File::open(&one.join("run.h5")).unwrap();
    let ta = a.timeseries().unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    for name in ta.names() {
        assert_eq!(
            bits(ta.column(name).unwrap()),
            bits(series.column(name).unwrap()),
            "column {name} differs between 1 and 2 threads"
        );
    }
    let last = *indices.last().unwrap();
    let (sa, sb) = (a.snapshot(last).unwrap(), h5.snapshot(last).unwrap());
    assert_eq!(sa.position, sb.position);
    let g = format!("/snapshots/{last:06}/gas/pressure");
    assert_eq!(
        bits(&a.read::<f64>(&g).unwrap().0),
        bits(&h5.read::<f64>(&g).unwrap().0)
    );
    let _ = std::fs::remove_dir_all(one);
    let _ = std::fs::remove_dir_all(two);
}

#[test]
fn polar_runs_say_they_never_switched() {
    let s = summary(coupled());
    assert!(
        s["gas_switch_time_s"].is_null(),
        "{}",
        s["gas_switch_time_s"]
    );
    assert!(s["gas_switch_threshold_dp"].is_null());
}
