//! The study layer end to end on `cases/ci-tiny.toml`-sized members:
//! `shockjet sweep` runs every member, shares the packing, writes the table,
//! intervals and plots, skips finished members on rerun and records a failed
//! member without stopping; two shards plus `--collect` give the table of one
//! unsharded sweep; a compare section pairs each coupled member with its
//! force member; `shockjet study` measures a ladder against its most accurate
//! rung.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

mod common;
use common::{bin, root, TestDir};

/// Columns that time the machine (shockjet::study::table::TIMING_COLUMNS).
const TIMING: &[&str] = shockjet::study::table::TIMING_COLUMNS;

/// A sweep file in `dir` over ci-tiny (absolute base path), short runs, no
/// per-member plots; `body` adds axes and options.
fn sweep_file(dir: &Path, body: &str) -> PathBuf {
    let base = root().join("cases/ci-tiny.toml");
    let text = format!(
        "name = \"t\"\nbase = \"{}\"\nset = [\"time.end_tau=6\", \"output.plots=false\"]\n{body}",
        base.display()
    );
    let path = dir.join("sweep.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// `shockjet --threads 2 ARGS...`
fn shockjet(args: &[&str]) -> Output {
    Command::new(bin())
        .args(["--threads", "2"])
        .args(args)
        .output()
        .expect("spawn shockjet")
}

/// `shockjet --threads 2 sweep FILE --quiet EXTRA... --out OUT`
fn sweep(file: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["sweep", s(file), "--quiet"];
    args.extend_from_slice(extra);
    args.extend(["--out", s(out)]);
    shockjet(&args)
}

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 temp path")
}

fn ok(o: &Output) -> Value {
    assert!(
        o.status.success(),
        "shockjet failed: {}\n{}",
        String::from_utf8_lossy(&o.stderr),
        String::from_utf8_lossy(&o.stdout)
    );
    serde_json::from_slice(&o.stdout).unwrap_or(Value::Null)
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn rows(table: &Value) -> Vec<serde_json::Map<String, Value>> {
    table["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_object()
                .unwrap()
                .iter()
                .filter(|(k, _)| !TIMING.contains(&k.as_str()))
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect()
        })
        .collect()
}

const MACH_SEED: &str = "replicate = \"packing.seed\"\n\
    [[axis]]\nkey = \"inflow.mach\"\nvalues = [1.22, 1.48]\n\
    [[axis]]\nkey = \"packing.seed\"\nvalues = [7, 8]\n";

#[test]
fn sweep_table_rerun_skips_and_two_shards_collect_to_the_same_table() {
    let t = TestDir::new("sweep", "shards");
    let file = sweep_file(t.path(), MACH_SEED);
    let a = t.path().join("a");
    let report = ok(&sweep(&file, &a, &[]));
    assert_eq!(report["ran"], 4);
    assert_eq!(report["failed"], 0);
    let table = json(&a.join("results.json"));
    let r = rows(&table);
    assert_eq!(r.len(), 4);
    for (k, row) in r.iter().enumerate() {
        assert_eq!(row["index"], k);
        assert_eq!(row["status"], "completed", "{row:?}");
        assert!(row["n_particles"].as_u64().unwrap() > 400);
        assert!(row["n_jet"].as_u64().unwrap() >= 1);
        // The Mach number sets the load: the inflow source is named.
        assert!(row["overpressure_source"]
            .as_str()
            .unwrap()
            .contains("inflow.mach"));
        assert!(row["inner_surface_speed_mean_m_s"].as_f64().unwrap() > 0.0);
    }
    // Product order: the seed (last axis) varies fastest; one packing per seed.
    assert_eq!(r[1]["inflow.mach"], 1.22);
    assert_eq!(r[1]["packing.seed"], 8);
    assert_eq!(r[0]["packing_source"], r[2]["packing_source"]);
    assert_ne!(r[0]["packing_source"], r[1]["packing_source"]);
    assert_eq!(std::fs::read_dir(a.join("packings")).unwrap().count(), 2);
    // A stronger shock moves the inner surface faster (same seed).
    assert!(
        r[2]["inner_surface_speed_mean_m_s"].as_f64().unwrap()
            > r[0]["inner_surface_speed_mean_m_s"].as_f64().unwrap()
    );
    // Intervals over the two seeds, per Mach number.
    let stats = json(&a.join("stats.json"));
    let groups = stats.as_array().unwrap();
    assert_eq!(groups.len(), 2);
    assert_eq!(groups[0]["metrics"]["n_jet"]["n"], 2);
    let speed = &groups[1]["metrics"]["inner_surface_speed_mean_m_s"];
    let (s2, s3) = (
        r[2]["inner_surface_speed_mean_m_s"].as_f64().unwrap(),
        r[3]["inner_surface_speed_mean_m_s"].as_f64().unwrap(),
    );
    assert!((speed["mean"].as_f64().unwrap() - 0.5 * (s2 + s3)).abs() < 1e-12 * s2);
    // t_{0.975,1} = 12.706: half-width 12.706 · |s2 − s3| / 2 for two values.
    let ci = 12.706 * (s2 - s3).abs() / 2.0;
    assert!((speed["ci95"].as_f64().unwrap() - ci).abs() < 1e-9 * ci.max(1e-300));
    // No kink plot: the tiny ring has no tested kink before its front arrives.
    for plot in [
        "n_jet",
        "front_arrival_tau",
        "w_jet",
        "jet_growth_rate_mean",
        "inner_surface_speed_mean_m_s",
    ] {
        assert!(a.join(format!("plots/{plot}.png")).exists(), "{plot}");
    }
    let corr = json(&a.join("correlation.json"));
    assert_eq!(corr[0]["replicates"], 2);
    assert_eq!(corr[0]["mean"][0][0], 1.0);

    // Rerun: everything is finished, nothing runs, the members are untouched.
    let stamp = std::fs::metadata(a.join(format!(
        "members/{}/summary.json",
        r[0]["member"].as_str().unwrap()
    )))
    .unwrap()
    .modified()
    .unwrap();
    let again = ok(&sweep(&file, &a, &[]));
    assert_eq!(again["ran"], 0);
    assert_eq!(again["skipped"], 4);
    let stamp2 = std::fs::metadata(a.join(format!(
        "members/{}/summary.json",
        r[0]["member"].as_str().unwrap()
    )))
    .unwrap()
    .modified()
    .unwrap();
    assert_eq!(stamp, stamp2);

    // Two shards into another folder, then --collect: the same table.
    let b = t.path().join("b");
    let s1 = ok(&sweep(&file, &b, &["--shard", "1/2"]));
    assert_eq!(s1["ran"], 2);
    // One shard alone cannot be collected.
    let missing = shockjet(&["sweep", "--collect", s(&b)]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("2/2"));
    ok(&sweep(&file, &b, &["--shard", "2/2"]));
    let collected = shockjet(&["sweep", "--collect", s(&b)]);
    assert!(
        collected.status.success(),
        "{}",
        String::from_utf8_lossy(&collected.stderr)
    );
    assert_eq!(rows(&json(&b.join("results.json"))), r);
    assert!(b.join("stats.json").exists() && b.join("plots/n_jet.png").exists());
}

#[test]
fn a_failed_member_is_recorded_and_the_sweep_goes_on() {
    let t = TestDir::new("sweep", "failed");
    // 200 bar on the tiny ring: the overlap bound trips within ~100 steps.
    let file = sweep_file(
        t.path(),
        "[[axis]]\nkey = \"loading.overpressure.overpressure\"\nvalues = [2e7, 5e5]\n",
    );
    let out = t.path().join("out");
    let report = ok(&sweep(&file, &out, &[]));
    assert_eq!(report["ran"], 2);
    assert_eq!(report["failed"], 1);
    let r = rows(&json(&out.join("results.json")));
    assert_eq!(r[0]["status"], "failed");
    assert!(
        r[0]["error"].as_str().unwrap().contains("overlap"),
        "{:?}",
        r[0]["error"]
    );
    assert_eq!(r[1]["status"], "completed");
    // Failed members are finished too: not rerun without --retry-failed.
    let again = ok(&sweep(&file, &out, &[]));
    assert_eq!(again["skipped"], 2);
    let retry = ok(&sweep(&file, &out, &["--retry-failed"]));
    assert_eq!(retry["ran"], 1);
}

#[test]
fn compare_pairs_each_coupled_member_with_its_force_member() {
    let t = TestDir::new("sweep", "pairs");
    let file = sweep_file(
        t.path(),
        "replicate = \"packing.seed\"\n\
         [[axis]]\nkey = \"loading.mode\"\nvalues = [\"force\", \"coupled\"]\n\
         [[axis]]\nkey = \"packing.seed\"\nvalues = [7]\n\
         [compare]\nkey = \"loading.mode\"\nbaseline = \"force\"\n",
    );
    let out = t.path().join("out");
    ok(&sweep(&file, &out, &[]));
    let pairs = rows(&json(&out.join("compare.json")));
    assert_eq!(pairs.len(), 1);
    let p = &pairs[0];
    assert_eq!(p["loading.mode"], "coupled");
    assert_eq!(
        p["baseline_member"].as_str().unwrap(),
        "0000_mode-force_seed-7"
    );
    let chi = p["delta_r_in_correlation"].as_f64().unwrap();
    assert!(chi > -1.0 && chi <= 1.0 && chi.is_finite(), "{chi}");
    assert!(p["impulse_relative"].as_f64().unwrap().is_finite());
    assert!(out.join("compare_stats.json").exists());
}

#[test]
fn study_measures_the_ladder_against_its_most_accurate_rung() {
    let t = TestDir::new("sweep", "study");
    let out = t.path().join("dt");
    let o = Command::new(bin())
        .args(["--threads", "2", "study", "dt"])
        .arg(root().join("cases/ci-tiny.toml"))
        .args([
            "--values",
            "0.01,0.005",
            "--quiet",
            "--set",
            "time.end_tau=4",
        ])
        .args(["--set", "output.plots=false", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let study = rows(&json(&out.join("study.json")));
    assert_eq!(study.len(), 2);
    // The smallest step is the reference: its errors are zero.
    let (coarse, fine) = (&study[0], &study[1]);
    assert_eq!(fine["reference"], true);
    assert_eq!(fine["r_in_error_dp"], 0.0);
    assert_eq!(fine["n_jet_error"], 0.0);
    assert!(fine["correlation_error"].as_f64().unwrap().abs() < 1e-12);
    // Twice the step: a measurable but small difference in R_in(t), and
    // half the particle-steps.
    let e = coarse["r_in_error_dp"].as_f64().unwrap();
    assert!(e > 0.0 && e < 0.5, "R_in error {e} d_p");
    let ratio =
        fine["particle_steps"].as_f64().unwrap() / coarse["particle_steps"].as_f64().unwrap();
    assert!((ratio - 2.0).abs() < 0.01, "{ratio}");
    assert!(out.join("plots/r_in_error_dp.png").exists());
}

#[test]
fn bad_sweep_files_are_refused_with_the_key() {
    let t = TestDir::new("sweep", "bad");
    let file = sweep_file(
        t.path(),
        "[[axis]]\nkey = \"inflow.mach\"\nvalues = [0.9]\n",
    );
    let o_dir = t.path().join("o");
    let o = sweep(&file, &o_dir, &[]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("inflow.mach") && e.contains("(1, 5]"), "{e}");
    let good = sweep_file(t.path(), MACH_SEED);
    let o = sweep(&good, &o_dir, &["--jobs", "0"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_killed_sweep_continues_its_member_from_the_checkpoint() {
    let t = TestDir::new("sweep", "killed");
    // One member long enough (ci-tiny to τ 40, ~2 s) to be killed mid-run.
    let file = sweep_file(
        t.path(),
        "[[axis]]\nkey = \"time.end_tau\"\nvalues = [40.0]\n",
    );
    let whole = t.path().join("whole");
    ok(&sweep(&file, &whole, &["--checkpoint-every", "2"]));
    let killed = t.path().join("killed");
    let mut child = Command::new(bin())
        .args(["--threads", "2", "sweep", s(&file), "--quiet"])
        .args(["--checkpoint-every", "2", "--out", s(&killed)])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let member = killed.join("members/0000_end_tau-40.0");
    let start = std::time::Instant::now();
    while !member.join("checkpoint.bin").exists() {
        assert!(start.elapsed().as_secs() < 60, "no checkpoint appeared");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before a checkpoint"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert_eq!(json(&member.join("member.json"))["status"], "running");
    // Rerun: the member continues from its checkpoint, to the same outputs.
    let again = ok(&sweep(&file, &killed, &["--checkpoint-every", "2"]));
    assert_eq!(again["ran"], 1);
    let record = json(&member.join("member.json"));
    assert_eq!(record["resumed"], true);
    assert_eq!(record["status"], "completed");
    assert_eq!(
        rows(&json(&killed.join("results.json"))),
        rows(&json(&whole.join("results.json")))
    );
    let csv = |d: &Path| std::fs::read(d.join("members/0000_end_tau-40.0/delta_r_in.csv")).unwrap();
    assert_eq!(csv(&killed), csv(&whole));
}
