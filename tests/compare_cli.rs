//! `shockjet compare` end to end: two force-loaded runs of ci-tiny (Δp0 = 5 bar
//! and 1.7 bar, same packing), compared; compare.json must hold the numbers of
//! both summary.json files unchanged, the differences and the correlation
//! recomputed here from the run files, and the verdict's criteria recomputed
//! from the rule. A run compared with itself gives χ = 1 and zero
//! differences. Summaries carrying the impulse keys (as the gas modes and the
//! force mode write them) are read in preference to the snapshot estimate.
//! Bad input is refused with the argument named, never a panic.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use common::TestDir;
use serde_json::Value;
use shockjet::output::h5::H5File;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_shockjet")
}

fn case() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("cases/ci-tiny.toml")
}

/// The two runs (5 bar, 1.7 bar), made once for all tests of this file.
struct Runs {
    _dir: TestDir,
    a: PathBuf,
    b: PathBuf,
}

fn runs() -> &'static Runs {
    static RUNS: OnceLock<Runs> = OnceLock::new();
    RUNS.get_or_init(|| {
        let dir = TestDir::new("compare", "runs");
        let spawn = |name: &str, extra: &[&str]| {
            let out = dir.path().join(name);
            let child = Command::new(bin())
                .args(["--threads", "1", "run"])
                .arg(case())
                .arg("--out")
                .arg(&out)
                .args(["--quiet", "--set", "output.plots=false"])
                .args(extra)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .expect("spawn shockjet run");
            (out, child)
        };
        // Both at once: each is single-threaded.
        let (a, ca) = spawn("a-5bar", &[]);
        let (b, cb) = spawn(
            "b-1.7bar",
            &["--set", "loading.overpressure.overpressure=1.7e5"],
        );
        for c in [ca, cb] {
            let o = c.wait_with_output().expect("wait for shockjet run");
            assert!(
                o.status.success(),
                "shockjet run failed: {}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
        Runs { _dir: dir, a, b }
    })
}

fn compare(args: &[&Path], extra: &[&str], cwd: Option<&Path>) -> Output {
    let mut cmd = Command::new(bin());
    cmd.arg("compare").args(args).args(extra);
    if let Some(d) = cwd {
        cmd.current_dir(d);
    }
    cmd.output().expect("spawn shockjet compare")
}

fn json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).expect("valid JSON")
}

fn f(v: &Value) -> Option<f64> {
    v.as_f64()
}

/// Copy a run directory's files (one level) to `to`.
fn copy_run(from: &Path, to: &Path, skip: &[&str]) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let name = e.file_name().to_string_lossy().into_owned();
        if e.path().is_file() && !skip.contains(&name.as_str()) {
            std::fs::copy(e.path(), to.join(&name)).unwrap();
        }
    }
}

fn edit_summary(dir: &Path, edit: impl FnOnce(&mut serde_json::Map<String, Value>)) {
    let path = dir.join("summary.json");
    let mut v = json(&path);
    edit(v.as_object_mut().unwrap());
    std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
}

/// R_in, R_TJ, R_LJ columns of a run's /timeseries.
fn column(dir: &Path, name: &str) -> Vec<f64> {
    let f = H5File::open(&dir.join("run.h5")).unwrap();
    f.timeseries().unwrap().column(name).unwrap().to_vec()
}

fn last_finite(v: &[f64]) -> Option<f64> {
    v.last().copied().filter(|x| x.is_finite())
}

/// compare.json's `run_x` against the run's own summary.json and run.h5.
fn check_run_block(block: &Value, dir: &Path) {
    let s = json(&dir.join("summary.json"));
    for key in [
        "case",
        "status",
        "loading",
        "overpressure",
        "n_particles",
        "packing_source",
        "kink_tau",
        "t_star_s",
        "n_jet",
        "w_jet",
        "jet_growth_rate_mean",
        "jet_growth_rate_max",
        "jammed_band_phi_slab",
        "end_tau",
        "end_time_s",
        "wall_time_s",
    ] {
        // Bit for bit: JSON numbers are read back exactly (float_roundtrip).
        assert_eq!(block[key], s[key], "{key} of {}", dir.display());
    }
    let kink_time = f(&s["kink_tau"]).map(|k| k * f(&s["t_star_s"]).unwrap());
    assert_eq!(f(&block["kink_time_s"]), kink_time);
    let r_in = column(dir, "r_inner_mean");
    assert_eq!(f(&block["r_in_start_m"]), Some(r_in[0]));
    assert_eq!(f(&block["r_in_end_m"]), last_finite(&r_in));
    assert_eq!(
        f(&block["r_in_displacement_m"]),
        Some(last_finite(&r_in).unwrap() - r_in[0])
    );
    assert_eq!(
        f(&block["r_trailing_edge_end_m"]),
        last_finite(&column(dir, "r_trailing_edge"))
    );
    assert_eq!(
        f(&block["r_leading_edge_end_m"]),
        last_finite(&column(dir, "r_leading_edge"))
    );
    // Today's force summaries carry no impulse key: the snapshot estimate is
    // used and said so.
    if s.get("impulse_radial_ns").is_none() && s.get("impulse_drag_radial_ns").is_none() {
        assert!(
            block["impulse_source"]
                .as_str()
                .unwrap()
                .contains("radial momentum"),
            "{}",
            block["impulse_source"]
        );
        assert_eq!(block["impulse_radial_ns"], block["radial_momentum_end_ns"]);
    }
    let p = f(&block["radial_momentum_end_ns"]).expect("momentum computed");
    assert!(p > 0.0, "the ring moves outward: Σ m v·r̂ = {p}");
}

/// The zero-shift correlation that `shockjet correlate` gives for the pair.
fn correlate(a: &Path, b: &Path) -> f64 {
    let o = Command::new(bin())
        .arg("correlate")
        .arg(a)
        .arg(b)
        .arg("--json")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    v["matrix"][0][1].as_f64().unwrap()
}

#[test]
fn compare_two_loads_matches_the_summaries() {
    let r = runs();
    let out = TestDir::new("compare", "two-loads");
    let o = compare(
        &[&r.a, &r.b],
        &["--out", out.path().join("cmp").to_str().unwrap()],
        None,
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for label in [
        "loading mode",
        "kink τ",
        "N_jet",
        "R_in end",
        "wall time",
        "χ(ΔR̂_in)",
        "verdict:",
        "rule:",
    ] {
        assert!(stdout.contains(label), "table lacks `{label}`:\n{stdout}");
    }
    let dir = out.path().join("cmp");
    let c = json(&dir.join("compare.json"));
    check_run_block(&c["run_a"], &r.a);
    check_run_block(&c["run_b"], &r.b);

    // Differences B − A, relative to A, for every row.
    let diffs = c["differences"].as_object().unwrap();
    for (key, d) in diffs {
        let (a, b) = (f(&c["run_a"][key]), f(&c["run_b"][key]));
        assert_eq!(f(&d["a"]), a, "{key}");
        assert_eq!(f(&d["b"]), b, "{key}");
        if let (Some(a), Some(b)) = (a, b) {
            assert_eq!(f(&d["b_minus_a"]), Some(b - a), "{key}");
            if a != 0.0 {
                assert_eq!(f(&d["relative"]), Some((b - a) / a.abs()), "{key}");
            }
        }
    }
    for key in [
        "kink_tau",
        "n_jet",
        "w_jet",
        "r_in_end_m",
        "impulse_radial_ns",
    ] {
        assert!(diffs.contains_key(key), "differences lack {key}");
    }
    let chi = correlate(&r.a, &r.b);
    assert_eq!(f(&c["delta_r_in_correlation"]), Some(chi));
    assert!(
        chi < 1.0 - 1e-6,
        "different loads give different profiles: χ = {chi}"
    );
    // Both are force runs: criteria, no verdict on the claim; a different load warned.
    assert_eq!(c["verdict"]["applicable"], false);
    assert!(c["verdict"]["hydrodynamics_minor"].is_null());
    assert!(c["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("overpressure")));
    // Only the finished files (atomic writes leave no temporary behind).
    assert_eq!(
        common::listing(&dir),
        [
            "compare.json",
            "compare_delta_r_in.png",
            "compare_fronts.png"
        ]
    );
    for png in ["compare_fronts.png", "compare_delta_r_in.png"] {
        let bytes = std::fs::read(dir.join(png)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{png} is not a PNG");
    }
}

#[test]
fn self_comparison_gives_unit_correlation_and_zero_differences() {
    let r = runs();
    let cwd = TestDir::new("compare", "self");
    // No --out: compare.json goes to the current directory.
    let o = compare(&[&r.a, &r.a], &["--no-plots"], Some(cwd.path()));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let c = json(&cwd.path().join("compare.json"));
    let chi = f(&c["delta_r_in_correlation"]).unwrap();
    // χ(a, a) = Σa²/√(Σa² Σa²): 1 up to the rounding of a few dozen products.
    assert!((chi - 1.0).abs() < 1e-12, "χ = {chi}");
    for (key, d) in c["differences"].as_object().unwrap() {
        if !d["a"].is_null() {
            assert_eq!(f(&d["b_minus_a"]), Some(0.0), "{key}");
            assert_eq!(f(&d["relative"]), Some(0.0), "{key}");
        }
    }
    // Every criterion passes against itself, but for the kink when the run
    // has none and was not tested (ci-tiny: too few samples before its
    // front's arrival): a missing input fails its criterion as "not
    // comparable" (verdict.rs); a tested run without a kink agrees with itself.
    let s = json(&r.a.join("summary.json"));
    if s["kink_tau"].is_null() && s["kink_p_value"].is_null() {
        assert_eq!(c["verdict"]["failed"], serde_json::json!(["kink_time"]));
        let detail = criterion(&c, "kink_time")["detail"].as_str().unwrap();
        assert!(detail.contains("not comparable"), "{detail}");
    } else {
        assert_eq!(c["verdict"]["failed"], serde_json::json!([]));
    }
    assert!(
        c["warnings"].as_array().unwrap().is_empty(),
        "{}",
        c["warnings"]
    );
}

/// A criterion of compare.json's verdict by name.
fn criterion<'a>(c: &'a Value, name: &str) -> &'a Value {
    c["verdict"]["criteria"]
        .as_array()
        .unwrap()
        .iter()
        .find(|k| k["name"] == name)
        .unwrap_or_else(|| panic!("no criterion {name}"))
}

#[test]
fn force_against_gas_mode_summary_gives_the_verdict_and_reads_impulse_keys() {
    let r = runs();
    let tmp = TestDir::new("compare", "verdict");
    // The same run files with the summary keys a gas-mode run writes
    // (loading and impulse split) and a force run with `impulse_radial_ns`:
    // this tests which keys compare reads, not any gas physics.
    let gas = tmp.path().join("gas");
    copy_run(&r.b, &gas, &[]);
    edit_summary(&gas, |s| {
        s.insert("loading".into(), "coupled".into());
        // A force run books `impulse_radial_ns`; a gas run has the split only.
        s.remove("impulse_radial_ns");
        s.insert("impulse_drag_radial_ns".into(), 1.25e-6.into());
        s.insert("impulse_pressure_gradient_radial_ns".into(), 0.5e-6.into());
        // ci-tiny has no kink (too few samples before its front's arrival):
        // kinks as runs with one would write them, 50 % apart (the earlier
        // whole-history kink of these two loads moved by +51 %).
        s.insert("kink_tau".into(), 6.0.into());
    });
    let force = tmp.path().join("force");
    copy_run(&r.a, &force, &[]);
    edit_summary(&force, |s| {
        s.insert("impulse_radial_ns".into(), 3.0e-6.into());
        s.insert("kink_tau".into(), 4.0.into());
    });
    // Gas run first: the reference is the force run, RUN_B.
    let o = compare(
        &[&gas, &force],
        &["--no-plots", "--out", tmp.path().to_str().unwrap()],
        None,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let c = json(&tmp.path().join("compare.json"));
    assert_eq!(f(&c["run_a"]["impulse_radial_ns"]), Some(1.25e-6 + 0.5e-6));
    assert!(c["run_a"]["impulse_source"]
        .as_str()
        .unwrap()
        .contains("impulse_drag_radial_ns"));
    assert_eq!(f(&c["run_b"]["impulse_radial_ns"]), Some(3.0e-6));
    assert!(c["run_b"]["impulse_source"]
        .as_str()
        .unwrap()
        .contains("impulse_radial_ns"));

    let v = &c["verdict"];
    assert_eq!(v["applicable"], true);
    assert_eq!(v["reference"], "b");
    // The criteria recomputed from the summaries and run.h5, reference = force run.
    let (sf, sg) = (
        json(&force.join("summary.json")),
        json(&gas.join("summary.json")),
    );
    let kink = |s: &Value| f(&s["kink_tau"]).unwrap() * f(&s["t_star_s"]).unwrap();
    let rel_kink = (kink(&sg) - kink(&sf)) / kink(&sf);
    assert_eq!(f(&criterion(&c, "kink_time")["value"]), Some(rel_kink));
    assert_eq!(criterion(&c, "kink_time")["pass"], rel_kink.abs() < 0.15);
    let (nf, ng) = (
        sf["n_jet"].as_u64().unwrap() as f64,
        sg["n_jet"].as_u64().unwrap() as f64,
    );
    assert_eq!(
        criterion(&c, "n_jet")["pass"],
        (ng - nf).abs() <= 2f64.max(0.2 * nf)
    );
    let chi = correlate(&gas, &force);
    assert_eq!(
        f(&criterion(&c, "delta_r_in_correlation")["value"]),
        Some(chi)
    );
    assert_eq!(criterion(&c, "delta_r_in_correlation")["pass"], chi >= 0.5);
    let moved = |d: &Path| {
        let r = column(d, "r_inner_mean");
        last_finite(&r).unwrap() - r[0]
    };
    let rel_moved = (moved(&gas) - moved(&force)) / moved(&force);
    assert_eq!(
        f(&criterion(&c, "r_in_displacement")["value"]),
        Some(rel_moved)
    );
    assert_eq!(
        criterion(&c, "r_in_displacement")["pass"],
        rel_moved.abs() <= 0.10
    );
    let failed: Vec<&Value> = v["criteria"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|k| k["pass"] == false)
        .map(|k| &k["name"])
        .collect();
    assert_eq!(
        v["failed"].as_array().unwrap().iter().collect::<Vec<_>>(),
        failed
    );
    assert_eq!(v["hydrodynamics_minor"], failed.is_empty());
    // The kinks written above are 50 % apart, far more than 15 %, so the
    // verdict must be "not minor" and say what failed.
    assert!(rel_kink.abs() > 0.15, "{rel_kink}");
    let text = v["text"].as_str().unwrap();
    assert!(
        text.contains("does not hold") && text.contains("kink time"),
        "{text}"
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("does not hold"), "{stdout}");
}

fn assert_refused(o: &Output, code: i32, words: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for w in words {
        assert!(err.contains(w), "stderr lacks `{w}`: {err}");
    }
}

#[test]
fn bad_input_is_refused_with_the_argument_named() {
    let r = runs();
    let tmp = TestDir::new("compare", "bad");
    let none = tmp.path().join("no-such-run");
    assert_refused(
        &compare(&[&r.a, &none], &[], Some(tmp.path())),
        4,
        &["RUN_B", "no such directory"],
    );
    assert_refused(
        &compare(&[&none, &r.a], &[], Some(tmp.path())),
        4,
        &["RUN_A", "no such directory"],
    );

    let partial = tmp.path().join("partial");
    copy_run(&r.a, &partial, &["delta_r_in.csv"]);
    assert_refused(
        &compare(&[&r.a, &partial], &[], Some(tmp.path())),
        4,
        &["RUN_B", "delta_r_in.csv missing"],
    );

    let broken = tmp.path().join("broken");
    copy_run(&r.a, &broken, &[]);
    std::fs::write(broken.join("summary.json"), "{ not json").unwrap();
    assert_refused(
        &compare(&[&broken, &r.a], &[], Some(tmp.path())),
        2,
        &["summary.json"],
    );
    std::fs::write(partial.join("summary.json"), "{\"case\": \"x\"}").unwrap();
    std::fs::copy(r.a.join("delta_r_in.csv"), partial.join("delta_r_in.csv")).unwrap();
    assert_refused(
        &compare(&[&partial, &r.a], &[], Some(tmp.path())),
        2,
        &["key `overpressure`"],
    );

    // Another packing (here: another grain count) is refused, or compared
    // with a warning when asked.
    let other = tmp.path().join("other");
    copy_run(&r.b, &other, &[]);
    edit_summary(&other, |s| {
        s.insert("n_particles".into(), 600.into());
    });
    assert_refused(
        &compare(&[&r.a, &other], &["--no-plots"], Some(tmp.path())),
        2,
        &["533 grains", "600", "--allow-different-packing"],
    );
    let o = compare(
        &[&r.a, &other],
        &["--no-plots", "--allow-different-packing"],
        Some(tmp.path()),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("warning: different packings"));
    let c = json(&tmp.path().join("compare.json"));
    assert!(c["warnings"][0]
        .as_str()
        .unwrap()
        .contains("different packings"));
}
