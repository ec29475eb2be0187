//! The paper's force-loaded mode end to end on `cases/ci-tiny.toml`: the
//! binary runs, a compaction band forms and moves outward, R_in grows, the
//! energy budget closes, results are identical across thread counts, the
//! HDF5 file reads back (here, with h5dump and with h5py), and broken case
//! files are refused with messages naming the key.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use shockjet::output::h5::H5File;

mod common;
use common::{bin, number, root, summary};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("shockjet-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `shockjet --threads T run CASE --out OUT --quiet EXTRA...`, waited for.
fn shockjet_run(threads: usize, case: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(bin())
        .args(["--threads", &threads.to_string(), "run"])
        .arg(case)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .args(extra)
        .output()
        .expect("spawn shockjet")
}

/// Run ci-tiny with `threads` workers into a fresh directory.
fn run_tiny(threads: usize, tag: &str) -> PathBuf {
    let out = scratch(tag);
    let o = shockjet_run(threads, &root().join("cases/ci-tiny.toml"), &out, &[]);
    assert!(
        o.status.success(),
        "shockjet run failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// The two-thread run, shared by the tests that only read it.
fn tiny() -> &'static Path {
    static OUT: OnceLock<PathBuf> = OnceLock::new();
    OUT.get_or_init(|| run_tiny(2, "two-threads"))
}

// ci-tiny as its case file states it: grains of mean diameter d_p, uniform
// ±20 % in diameter, in a ring of inner diameter 24 d_p and width 6 d_p at area
// fraction 0.75, Δp0 = 5 bar, D = 300 m/s, end τ = 20, quartz softened 100×.
const D_P: f64 = 50e-6;
const SPREAD: f64 = 0.2;
const R_IN: f64 = 12.0 * D_P;
const R_OUT: f64 = 18.0 * D_P;
const RING_WIDTH: f64 = R_OUT - R_IN;
const TARGET_AREA_FRACTION: f64 = 0.75;
/// Diagnostics sectors: the default ⌊π·D̂_in/2⌋ for D̂_in = 24.
const SECTORS: u64 = 37;

/// `s[key]` as a non-negative integer.
fn count(s: &serde_json::Value, key: &str) -> u64 {
    s[key]
        .as_u64()
        .unwrap_or_else(|| panic!("summary.json: {key} = {} is not a count", s[key]))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Every summary field holds a value of its type, in the range its physics or
/// its definition allows, and agrees with the run file it summarises.
#[test]
fn summary_fields_hold_values_in_their_physical_ranges() {
    let s = summary(tiny());
    assert_eq!(s["status"], "completed");
    assert_eq!(s["loading"], "force");
    assert_eq!(s["case"], "ci-tiny");
    let f = H5File::open(&tiny().join("run.h5")).unwrap();
    let radius = f.read_1d::<f64>("/packing/radius").unwrap();
    let ts = f.timeseries().unwrap();
    let last = |name: &str| *ts.column(name).unwrap().last().unwrap();
    let pi = std::f64::consts::PI;
    let annulus = pi * (R_OUT * R_OUT - R_IN * R_IN);

    // Grain count: the generator draws diameters uniform in d_p(1 ± 0.2) until
    // Σπr² covers 0.75 of the annulus, so N ≈ 0.75 A / (π d_p²/4 (1 + s²/3)) =
    // 532.9, with a spread of √N·σ(r²)/⟨r²⟩ = 5.3 grains from the draw: 4σ.
    let n = count(&s, "n_particles");
    assert_eq!(n as usize, radius.len());
    let mean_area = pi * D_P * D_P / 4.0 * (1.0 + SPREAD * SPREAD / 3.0);
    let n_expected = TARGET_AREA_FRACTION * annulus / mean_area;
    assert!(
        (n as f64 - n_expected).abs() < 21.0,
        "{n} grains, expected {n_expected:.1}"
    );

    // Packing fractions: Σπr²/A and Σ(4/3)πr³/(A d_p) (a slab one grain thick)
    // of the grains in the file, to round-off; the draw stops at the first grain
    // past the target, so 0.75 ≤ φ < 0.75 + π(0.6 d_p)²/A = 0.752.
    let area = number(&s, "packing_fraction_area");
    let slab = number(&s, "packing_fraction_slab");
    let sum_area: f64 = radius.iter().map(|r| pi * r * r).sum();
    let sum_volume: f64 = radius.iter().map(|r| 4.0 / 3.0 * pi * r.powi(3)).sum();
    assert!(
        rel(area, sum_area / annulus) < 1e-12,
        "area fraction {area}"
    );
    assert!(
        rel(slab, sum_volume / (annulus * D_P)) < 1e-12,
        "slab fraction {slab}"
    );
    let largest = pi * (0.5 * D_P * (1.0 + SPREAD)).powi(2) / annulus;
    assert!(
        (TARGET_AREA_FRACTION..TARGET_AREA_FRACTION + largest).contains(&area),
        "area fraction {area}"
    );
    // slab/area = (2/3)⟨x³⟩/⟨x²⟩ for x = d/d_p uniform in 1 ± s:
    // (2/3)(1 + s²)/(1 + s²/3) = 0.6842 (2/3 for equal spheres), with a spread
    // of 0.0033 from 533 draws: 4σ.
    let slab_over_area = 2.0 / 3.0 * (1.0 + SPREAD * SPREAD) / (1.0 + SPREAD * SPREAD / 3.0);
    assert!(
        (slab / area - slab_over_area).abs() < 0.013,
        "slab/area {} vs {slab_over_area}",
        slab / area
    );

    // φ* and the kink, recomputed from the time series and held to their
    // physical ranges (tests/common: check_kink_and_phi_star).
    let end_tau = number(&s, "end_tau");
    common::check_kink_and_phi_star(
        tiny(),
        &common::RingDims {
            outer_radius: R_OUT,
            grain_diameter: D_P,
            bin_width: 2.0 * D_P,
        },
    );
    // Under the cusp loading the band is compacted beyond the densest bin of
    // the packing at rest (the τ = 0 profile of analysis.json; measured
    // 0.543 against 0.524).
    let analysis: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tiny().join("analysis.json")).unwrap())
            .unwrap();
    let first = &analysis["profiles"][0];
    assert_eq!(first["tau"].as_f64(), Some(0.0));
    let densest_at_rest = first["slab_fraction"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .fold(0.0, f64::max);
    let phi = number(&s, "jammed_band_phi_slab");
    assert!(
        phi > densest_at_rest,
        "φ* {phi} vs {densest_at_rest} at rest"
    );
    // ci-tiny's front crosses its 6 d_p ring by τ ≈ 1.5: three samples
    // before, too few to test for a kink.
    assert!(
        number(&s, "front_arrival_tau") < 2.0,
        "{}",
        s["front_arrival_tau"]
    );
    assert!(s["kink_tau"].is_null(), "{}", s["kink_verdict"]);

    // Jets: peaks of a 37-sector profile need a lower sector on each side, so
    // at most 18; the dominant Fourier mode is at most the Nyquist mode 18. The
    // arcs between peaks tile the inner circle: N_jet·ŵ_jet·d_p = 2π R̄_in.
    let n_jet = count(&s, "n_jet");
    let mode = count(&s, "dominant_mode");
    assert!(n_jet <= SECTORS / 2, "{n_jet} jets");
    assert!((1..=SECTORS / 2).contains(&mode), "mode {mode}");
    // Any non-constant profile has a peak: its maximum, whose prominence
    // max − min is at least 2σ (the criterion asks 1σ).
    assert!(n_jet >= 1, "no jet on a disturbed inner surface");
    let w_jet = number(&s, "w_jet");
    let circumference = 2.0 * pi * last("r_inner_mean");
    assert!(
        rel(n_jet as f64 * w_jet * D_P, circumference) < 1e-12,
        "ŵ_jet {w_jet}"
    );
    let (g_mean, g_max) = (
        number(&s, "jet_growth_rate_mean"),
        number(&s, "jet_growth_rate_max"),
    );
    assert!(g_mean <= g_max, "mean growth {g_mean} > max {g_max}");
    if n_jet == 1 {
        assert_eq!(g_mean, g_max);
    }

    // The energy account at the end, as the time series has it.
    let err = number(&s, "energy_budget_error");
    assert!((0.0..1e-4).contains(&err), "energy budget error {err}");
    // (serde_json reads the last bit of a float back only to within 1 ulp.)
    assert!(rel(err, last("energy_budget_error")) < 1e-15);

    // Time: D as set, t* = w/D, whole steps of dt up to τ = 20.
    let d = number(&s, "sound_speed");
    assert_eq!(d, 300.0);
    assert!(
        s["sound_speed_source"].as_str().unwrap().contains("300"),
        "{s}"
    );
    let t_star = number(&s, "t_star_s");
    assert!(rel(t_star, RING_WIDTH / d) < 1e-12, "t* {t_star}");
    let (dt, steps) = (number(&s, "dt_s"), count(&s, "steps"));
    let end_time = number(&s, "end_time_s");
    assert!(rel(steps as f64 * dt, end_time) < 1e-12);
    assert!(rel(end_tau, end_time / t_star) < 1e-12);
    assert!(
        end_tau >= 20.0 && end_tau < 20.0 + dt / t_star,
        "end τ {end_tau}"
    );
    // The paper's stability criterion: dt ≤ 1 % of the Rayleigh time
    // π r √(ρ/G)/(0.1631 ν + 0.8766) of the smallest grain, with the softened
    // G = Y/(100 · 2(1 + ν)) of Table 2 quartz.
    let r_min = radius.iter().copied().fold(f64::INFINITY, f64::min);
    let shear: f64 = 71.9e9 / 100.0 / (2.0 * 1.3);
    let rayleigh = pi * r_min * (2700.0 / shear).sqrt() / (0.1631 * 0.3 + 0.8766);
    assert!(
        dt <= 0.01 * rayleigh * (1.0 + 1e-12),
        "dt {dt} vs Rayleigh {rayleigh}"
    );
    assert_eq!(number(&s, "softening"), 100.0);
    // Exposure: found at the start, then every `loading.exposure_interval`
    // (default 100) steps.
    assert_eq!(count(&s, "exposure_recomputations"), 1 + steps / 100);

    // Bookkeeping of the run itself.
    let wall = number(&s, "wall_time_s");
    let dem = number(&s, "dem_seconds");
    assert!(
        wall > 0.0 && dem > 0.0 && dem <= wall,
        "wall {wall} s, DEM {dem} s"
    );
    for key in ["dem_rows_skipped_fraction", "dem_resting_skipped_fraction"] {
        let x = number(&s, key);
        assert!((0.0..=1.0).contains(&x), "{key} {x}");
    }
    assert_eq!(count(&s, "threads"), 2);

    for png in [
        "fronts",
        "profiles",
        "delta_v_r",
        "delta_r_in",
        "energy",
        "snapshot",
    ] {
        let p = tiny().join("plots").join(format!("{png}.png"));
        let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!(&bytes[1..4], b"PNG", "{} is not a PNG", p.display());
    }
    // No gas, no gas figures.
    for png in ["gas_pressure", "gas_profiles", "gas_impulse"] {
        assert!(!tiny().join("plots").join(format!("{png}.png")).exists());
    }
}

#[test]
fn compaction_band_forms_moves_outward_and_inner_surface_grows() {
    let f = H5File::open(&tiny().join("run.h5")).unwrap();
    // ci-tiny: end τ 20, snapshots every τ 5 → τ = 0, 5, 10, 15, 20.
    assert_eq!(f.snapshot_indices().unwrap().len(), 5);
    let ts = f.timeseries().unwrap();
    let r_in = ts.column("r_inner_mean").unwrap();
    let r_tj = ts.column("r_trailing_edge").unwrap();
    let phi = ts.column("phi_star_slab").unwrap();
    // R_in(t) grows: the loaded inner grains move out by more than a grain
    // (measured 4.6 d_p by τ = 20), and it does not fall back: sample to
    // sample it may dip by the rattling of the few grains that set a sector's
    // innermost edge, allowed 0.05 d_p (measured: it rises at every sample).
    assert!(r_in.last().unwrap() - r_in[0] > D_P, "R_in {:?}", r_in);
    assert!(r_in.windows(2).skip(2).all(|w| w[1] >= w[0] - 0.05 * D_P));
    // A band denser than the packing forms behind the front: its peak slab
    // fraction exceeds the densest bin of the initial profile (τ = 0, in
    // analysis.json) by more than the scatter of one bin. A 2 d_p bin in the
    // band holds ~180 grains, whose areas scatter by 23 %: 1.7 % of φ, 0.009.
    // Required: 0.01 above it at five or more samples (measured: 12 samples,
    // up to 0.021 above).
    let text = std::fs::read_to_string(tiny().join("analysis.json")).unwrap();
    let analysis: serde_json::Value = serde_json::from_str(&text).unwrap();
    let initial = analysis["profiles"][0]["slab_fraction"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|x| x.as_f64())
        .fold(0.0, f64::max);
    assert!(initial > 0.4, "initial profile peak {initial}");
    let first_front = r_tj
        .iter()
        .position(|x| x.is_finite())
        .expect("a front forms");
    let denser = phi[first_front..]
        .iter()
        .filter(|&&p| p > initial + 0.01)
        .count();
    assert!(
        denser >= 5,
        "no band denser than the packing ({initial}): {phi:?}"
    );
    // The trailing edge moves outward over the run (measured 10 d_p).
    let last_tj = r_tj.iter().rev().find(|x| x.is_finite()).unwrap();
    assert!(last_tj - r_tj[first_front] > 2.0 * D_P, "R_TJ {:?}", r_tj);
}

#[test]
fn energy_budget_closes() {
    // Velocity-Verlet conserves the budget to O(dt²) per unit time; with
    // dt = 1 % of the Rayleigh time the measured error is ≤ 1.1e-6 of the work
    // done. 1e-4 leaves room for that and is far below any term of the account:
    // each transfer is ≥ 0.5 % of the work here (checked; the smallest, the
    // tangential damping, 0.77 %), so a term left out or booked twice would
    // show 50× above the tolerance.
    let s = summary(tiny());
    let err = s["energy_budget_error"].as_f64().unwrap();
    assert!(err < 1e-4, "energy budget error {err}");
    let f = H5File::open(&tiny().join("run.h5")).unwrap();
    let ts = f.timeseries().unwrap();
    let last = |name: &str| *ts.column(name).unwrap().last().unwrap();
    let work = last("external_work");
    assert!(work > 0.0, "the loading did no work");
    for term in [
        "kinetic_energy",
        "dissipated_normal_damping",
        "dissipated_tangential_damping",
        "dissipated_friction",
    ] {
        assert!(
            last(term) > 5e-3 * work,
            "{term} {} vs work {work}",
            last(term)
        );
    }
    for e in ts.column("energy_budget_error").unwrap() {
        assert!(*e < 1e-4, "budget error {e} during the run");
    }
}

#[test]
fn results_identical_for_one_and_two_threads() {
    let one = run_tiny(1, "one-thread");
    let a = H5File::open(&one.join("run.h5")).unwrap();
    let b = H5File::open(&tiny().join("run.h5")).unwrap();
    let (ta, tb) = (a.timeseries().unwrap(), b.timeseries().unwrap());
    assert_eq!(ta.time_s(), tb.time_s());
    for name in ta.names() {
        let (x, y) = (ta.column(name).unwrap(), tb.column(name).unwrap());
        // Bitwise: compare the bit patterns so NaN == NaN.
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
        assert_eq!(
            bits(x),
            bits(y),
            "column {name} differs between 1 and 2 threads"
        );
    }
    let (ia, ib) = (a.snapshot_indices().unwrap(), b.snapshot_indices().unwrap());
    assert_eq!(ia, ib);
    let (sa, sb) = (
        a.snapshot(*ia.last().unwrap()).unwrap(),
        b.snapshot(*ib.last().unwrap()).unwrap(),
    );
    assert_eq!(sa.position, sb.position);
    assert_eq!(sa.velocity, sb.velocity);
    assert_eq!(sa.angular_velocity, sb.angular_velocity);
    let _ = std::fs::remove_dir_all(one);
}

#[test]
fn run_file_reads_back_with_h5dump() {
    if !common::have("h5dump", "--version") {
        common::skip("h5dump");
        return;
    }
    let o = Command::new("h5dump")
        .args(["-A", "-d", "/timeseries/r_inner_mean"])
        .arg(tiny().join("run.h5"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("r_inner_mean"), "{text}");
}

#[test]
fn run_file_reads_back_with_h5py() {
    let script = r#"
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
ts = f["timeseries"]
r = np.asarray(ts["r_inner_mean"])
t = np.asarray(ts["time_s"])
assert r.shape == t.shape and r.size > 10, (r.shape, t.shape)
assert r[-1] > r[0]
snaps = sorted(f["snapshots"].keys())
last = f["snapshots"][snaps[-1]]
n = last["position"].shape[0]
assert last["position"].shape == (n, 2)
assert last["radius"].shape == (n,)
assert f["packing"]["position"].shape == (n, 2)
text = f["case"]["text"][()]
text = text.decode() if isinstance(text, bytes) else str(text)
assert "ci-tiny" in text
print("ok", n, len(snaps))
"#;
    common::assert_h5py_reads(script, &tiny().join("run.h5"), "the run file");
}

#[test]
fn broken_case_files_are_refused_with_the_key_named() {
    let dir = root().join("tests/bad_cases");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 15, "corpus has {} files", files.len());
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{}: first line must be `# expect: ...`", f.display()));
        let o = shockjet_run(1, &f, &scratch("bad"), &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{}: {err}", f.display());
        assert!(
            err.contains(expect),
            "{}: expected `{expect}` in: {err}",
            f.display()
        );
        assert!(!err.contains("panicked"), "{}: {err}", f.display());
    }
}

#[test]
fn set_overrides_and_the_coupled_switch_are_checked() {
    let tiny = root().join("cases/ci-tiny.toml");
    for (extra, key) in [
        (["--set", "contact.softening=0.1"], "contact.softening"),
        (["--loading", "two-way"], "loading.mode"),
    ] {
        let o = shockjet_run(1, &tiny, &scratch("refused"), &extra);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(key),
            "{extra:?}"
        );
    }
}

#[test]
fn a_saved_packing_reproduces_the_generated_run() {
    // `shockjet pack` + `packing.file` must give the run that generating the
    // packing in place gives, so several loads can share one packing.
    let dir = scratch("pack");
    let file = dir.join("packing.h5");
    let o = Command::new(bin())
        .arg("pack")
        .arg(root().join("cases/ci-tiny.toml"))
        .arg("--out")
        .arg(&file)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.join("run");
    let set = format!("packing.file={:?}", file.display().to_string());
    let o = shockjet_run(
        2,
        &root().join("cases/ci-tiny.toml"),
        &out,
        &["--set", &set],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (a, b) = (summary(tiny()), summary(&out));
    for key in [
        "n_particles",
        "packing_fraction_area",
        "kink_tau",
        "n_jet",
        "energy_budget_error",
    ] {
        assert_eq!(a[key], b[key], "{key}");
    }
    let fa = H5File::open(&tiny().join("run.h5")).unwrap();
    let fb = H5File::open(&out.join("run.h5")).unwrap();
    assert_eq!(
        fa.timeseries().unwrap().column("r_inner_mean"),
        fb.timeseries().unwrap().column("r_inner_mean")
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn ctrl_c_stops_cleanly_and_keeps_the_outputs() {
    let out = scratch("interrupt");
    let child = Command::new(bin())
        .arg("run")
        .arg(root().join("cases/default.toml"))
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run has started writing (the staging file exists), then
    // send SIGINT as a terminal's Ctrl-C would.
    let staging = out.join("run.h5.tmp");
    let t0 = std::time::Instant::now();
    while !staging.exists() {
        assert!(
            t0.elapsed().as_secs() < 120,
            "the run never started writing"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    std::thread::sleep(std::time::Duration::from_millis(500));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    let s = summary(&out);
    assert_eq!(s["status"], "interrupted");
    assert!(
        !staging.exists(),
        "the staging file was not renamed into place"
    );
    let f = H5File::open(&out.join("run.h5")).unwrap();
    assert!(!f.timeseries().unwrap().is_empty());
    assert!(out.join("plots/fronts.png").exists());
    // run.xdmf describes the snapshots the interrupted run.h5 holds.
    let c = common::check_xdmf(&out);
    assert_eq!(c.particle_grids, c.steps);
    assert!(!out.join("run.xdmf.tmp").exists());
    let _ = std::fs::remove_dir_all(out);
}

/// Least-squares slope of y(x) (unit of y per unit of x).
fn fitted_slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

#[test]
fn measured_sound_speed_is_taken_from_the_compaction_wave_and_named() {
    // scaling.sound_speed = "measured": the end is given in seconds, D is the
    // speed of the leading edge while it is inside the ring, and τ follows.
    let dir = scratch("measured");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(root().join("cases/ci-tiny.toml"))
        .unwrap()
        .replace("end_tau = 20.0", "end_time = 2.0e-5")
        .replace("sound_speed = 300.0", "sound_speed = \"measured\"");
    let case = dir.join("measured.toml");
    std::fs::write(&case, text).unwrap();
    let out = dir.join("run");
    let o = shockjet_run(1, &case, &out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    assert!(
        s["sound_speed_source"]
            .as_str()
            .unwrap()
            .contains("measured"),
        "{s}"
    );
    let d = number(&s, "sound_speed");

    // D is the leading edge's speed: fit R_LJ(t) from the run file here, over
    // the samples before it first reaches R_out − d_p (beyond, the free outer
    // surface stops it). Same samples, same estimator: round-off apart.
    let f = H5File::open(&out.join("run.h5")).unwrap();
    let ts = f.timeseries().unwrap();
    let (time, r_lj, v_max) = (
        ts.time_s(),
        ts.column("r_leading_edge").unwrap(),
        ts.column("v_max").unwrap(),
    );
    let inside = (0..time.len())
        .take_while(|&k| r_lj[k].is_nan() || r_lj[k] < R_OUT - D_P)
        .filter(|&k| r_lj[k].is_finite());
    let (t, r): (Vec<f64>, Vec<f64>) = inside.clone().map(|k| (time[k], r_lj[k])).unzip();
    assert!(
        t.len() >= 3,
        "leading edge inside the ring at {} samples",
        t.len()
    );
    let fitted = fitted_slope(&t, &r);
    println!(
        "measured D {d} m/s, fitted here {fitted} m/s over {} samples",
        t.len()
    );
    assert!(rel(d, fitted) < 1e-12, "D {d} vs fit {fitted}");

    // Physical range. A compaction front outruns the grains it sets moving (it
    // compacts the packing: mass conservation across it gives D = u φ₁/(φ₁ − φ₀)
    // > u), so D exceeds the fastest coarse-grained speed V_max while it is
    // measured. And it is subsonic with respect to the compacted grains behind
    // it (Lax's condition), whose sound speed is about that of a chain of the
    // softened Hertz contacts under the largest contact force, the load on one
    // inner grain F = Δp0 π (d_p/2)²: c = d_p √(K/m) with K = 2Y*√(R*δ) at
    // F = (4/3)Y*√R* δ^(3/2), 178 m/s (c ∝ F^(1/6): a force off by 2× moves it
    // 12 %; a hexagonal packing's longitudinal speed is √(9/8) = 1.06 chains',
    // a disordered one's lower). Measured: D = 90 m/s, V_max ≤ 3 m/s.
    let u_max = inside.map(|k| v_max[k]).fold(0.0, f64::max);
    let pi = std::f64::consts::PI;
    let young_eff = 71.9e9 / 100.0 / (2.0 * (1.0 - 0.3 * 0.3));
    let r_eff = 0.25 * D_P;
    let load = 5.0e5 * pi * 0.25 * D_P * D_P;
    let overlap = (0.75 * load / (young_eff * r_eff.sqrt())).powf(2.0 / 3.0);
    let stiffness = 2.0 * young_eff * (r_eff * overlap).sqrt();
    let mass = 2700.0 * pi / 6.0 * D_P.powi(3);
    let chain = D_P * (stiffness / mass).sqrt();
    println!("V_max {u_max} m/s < D {d} m/s < Hertz chain {chain} m/s");
    assert!(
        u_max < d && d < chain,
        "D {d} outside ({u_max}, {chain}) m/s"
    );

    // The physics does not depend on D: this run is ci-tiny with the same end
    // time and the same output cadence (the provisional D is the default
    // 300 m/s), so its τ are the fixed run's scaled by D/300 m/s.
    let fixed = summary(tiny());
    for key in ["end_tau", "kink_tau"] {
        if key == "kink_tau" && fixed[key].is_null() {
            assert!(s[key].is_null(), "{key}: {} vs null", s[key]);
            continue;
        }
        let (a, b) = (number(&s, key), number(&fixed, key));
        // end τ: round-off; the kink: the same fit in rescaled units (7e-6).
        assert!(rel(a / b, d / 300.0) < 1e-4, "{key}: {a} vs {b}·D/300");
    }
    for key in ["n_jet", "w_jet", "energy_budget_error", "steps"] {
        assert_eq!(s[key], fixed[key], "{key}");
    }
    assert!(rel(number(&s, "t_star_s"), RING_WIDTH / d) < 1e-12);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn run_xdmf_describes_the_particles_of_every_snapshot() {
    let c = common::check_xdmf(tiny());
    assert!(c.steps >= 2, "{c:?}");
    assert_eq!(c.particle_grids, c.steps);
    assert_eq!(c.gas_grids, 0, "no gas in the force mode");
    let text = std::fs::read_to_string(tiny().join("run.xdmf")).unwrap();
    assert!(text.contains("/exposed</DataItem>"));
}

#[test]
fn a_ring_that_vents_runs_on_past_the_breach() {
    // ci-tiny at 5 bar in the net-pressure reading vents at τ ≈ 17 and then
    // empties azimuthal sectors of grains: the inner surface there is the
    // outermost grain (diagnostics::inner_surface_vented), not an error that
    // fails the run, as it did before.
    let out = scratch("vented");
    let o = shockjet_run(
        2,
        &root().join("cases/ci-tiny.toml"),
        &out,
        &[
            "--set",
            "loading.exposure.force=\"net-pressure\"",
            "--set",
            "time.end_tau=80",
            "--set",
            "output.plots=false",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    assert_eq!(s["status"], "completed");
    let breach = number(&s, "breach_time_s");
    assert!(
        breach > 0.0 && breach < number(&s, "end_time_s"),
        "{breach}"
    );
    assert!(number(&s, "end_tau") > 79.9);
    let _ = std::fs::remove_dir_all(&out);
}
