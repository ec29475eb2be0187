//! Checkpoint and resume of a run on `cases/ci-tiny.toml`: a run stopped
//! after a checkpoint (by `--stop-after-checkpoints` or a real SIGKILL) and
//! resumed with `--resume` writes the outputs of a run never stopped, bit for
//! bit (summary.json but its wall-clock fields, analysis.json,
//! delta_r_in.csv, run.xdmf, every dataset and attribute of run.h5), in the
//! force and the coupled mode; checkpoints of another case, another version
//! or a damaged file are refused with messages that say which and what to do.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use shockjet::output::h5::H5File;

mod common;
use common::{bin, root, summary, TestDir};

/// Settings of the force runs: ci-tiny as shipped (20 τ), no plots.
const FORCE: [&str; 2] = ["--set", "output.plots=false"];
/// Settings of the force runs in the net-pressure reading of the exposure
/// force (its wetted-perimeter integrals are part of the loading's state).
const NET: [&str; 4] = [
    "--set",
    "output.plots=false",
    "--set",
    "loading.exposure.force=\"net-pressure\"",
];
/// Settings of the coupled runs: 3 τ of the coupled mode, no plots.
const COUPLED: [&str; 6] = [
    "--set",
    "output.plots=false",
    "--set",
    "time.end_tau=3",
    "--loading",
    "coupled",
];

fn case() -> PathBuf {
    root().join("cases/ci-tiny.toml")
}

/// `shockjet --threads 1 run ARGS...`, waited for.
fn shockjet(args: &[&str]) -> Output {
    Command::new(bin())
        .args(["--threads", "1", "run", "--quiet"])
        .args(args)
        .output()
        .expect("spawn shockjet")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// `shockjet run ci-tiny --out DIR SETTINGS... EXTRA...`.
fn run_case(out: &Path, settings: &[&str], extra: &[&str]) -> Output {
    let case = case();
    let mut args = vec![case.to_str().unwrap(), "--out", out.to_str().unwrap()];
    args.extend_from_slice(settings);
    args.extend_from_slice(extra);
    shockjet(&args)
}

fn assert_ok(o: &Output, what: &str) {
    assert!(o.status.success(), "{what} failed: {}", text(o));
}

/// The uninterrupted run of `settings` (no checkpoints), once per test binary.
fn uninterrupted(settings: &'static [&'static str], tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("shockjet-ckpt-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    assert_ok(&run_case(&dir, settings, &[]), "uninterrupted run");
    dir
}

fn force_reference() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| uninterrupted(&FORCE, "force-reference"))
}

fn coupled_reference() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| uninterrupted(&COUPLED, "coupled-reference"))
}

/// Every group, dataset and attribute of two HDF5 files, compared bit for bit
/// (values through their Debug text, which is exact for f64).
fn assert_same_h5(a: &Path, b: &Path) {
    let (fa, fb) = (H5File::open(a).unwrap(), H5File::open(b).unwrap());
    let mut groups = vec![String::from("/")];
    let mut datasets = 0;
    while let Some(g) = groups.pop() {
        let attrs = |f: &H5File| format!("{:?}", f.attrs(&g).unwrap());
        assert_eq!(attrs(&fa), attrs(&fb), "attributes of {g}");
        let (ga, gb) = (fa.groups(&g).unwrap(), fb.groups(&g).unwrap());
        assert_eq!(ga, gb, "groups in {g}");
        let (da, db) = (fa.datasets(&g).unwrap(), fb.datasets(&g).unwrap());
        assert_eq!(da, db, "datasets in {g}");
        let join = |n: &str| {
            if g == "/" {
                n.to_string()
            } else {
                format!("{g}/{n}")
            }
        };
        for d in &da {
            let p = join(d);
            let read = |f: &H5File| match f.read::<f64>(&p) {
                Ok(v) => format!("{v:?}"),
                Err(_) => match f.read::<u8>(&p) {
                    Ok(v) => format!("{v:?}"),
                    Err(_) => f.read_text(&p).unwrap(),
                },
            };
            assert!(read(&fa) == read(&fb), "dataset {p} differs");
            let attrs = |f: &H5File| format!("{:?}", f.attrs(&p).unwrap());
            assert_eq!(attrs(&fa), attrs(&fb), "attributes of {p}");
            datasets += 1;
        }
        groups.extend(ga.iter().map(|n| join(n)));
    }
    assert!(datasets > 10, "{datasets} datasets compared");
}

/// The outputs of `got` are those of `reference`, bit for bit, but the
/// wall-clock fields of summary.json and its peak memory.
fn assert_same_outputs(reference: &Path, got: &Path) {
    for f in ["analysis.json", "delta_r_in.csv", "run.xdmf"] {
        let (a, b) = (
            std::fs::read(reference.join(f)).unwrap(),
            std::fs::read(got.join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs");
    }
    let (mut a, mut b) = (summary(reference), summary(got));
    for s in [&mut a, &mut b] {
        let map = s.as_object_mut().unwrap();
        map.retain(|k, _| !(k == "wall_time_s" || k.ends_with("_seconds") || k == "peak_rss_mib"));
    }
    assert_eq!(a, b, "summary.json but its wall-clock and memory fields");
    assert_eq!(a["status"], "completed");
    assert_same_h5(&reference.join("run.h5"), &got.join("run.h5"));
    assert!(
        !got.join("checkpoint.bin").exists(),
        "a completed run removes its checkpoint"
    );
}

/// Run `settings` with a checkpoint every `every` τ, stopped after `n`
/// checkpoints; the directory holds the checkpoint and the staging file only.
fn stopped_run(dir: &Path, settings: &[&str], every: &str, n: &str) {
    let o = run_case(
        dir,
        settings,
        &["--checkpoint-every", every, "--stop-after-checkpoints", n],
    );
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    assert!(text(&o).contains("--resume"), "{}", text(&o));
    assert!(dir.join("checkpoint.bin").is_file());
    assert!(dir.join("run.h5.tmp").is_file());
    assert!(!dir.join("summary.json").exists() && !dir.join("run.h5").exists());
}

#[test]
fn force_run_stopped_at_a_checkpoint_resumes_to_the_same_bits() {
    let dir = TestDir::new("ckpt", "force-stopped");
    let d = dir.path().to_str().unwrap();
    // Stopped at the 1st checkpoint (τ = 2), kept aside; resumed and stopped
    // again at τ = 6, after the snapshot of τ = 5; then the τ = 2 checkpoint
    // is put back, as a kill between that snapshot and the next checkpoint
    // would leave it: the resume must cut the snapshot of τ = 5 away.
    stopped_run(dir.path(), &FORCE, "2", "1");
    let first = std::fs::read(dir.path().join("checkpoint.bin")).unwrap();
    let o = shockjet(&["--resume", d, "--stop-after-checkpoints", "2"]);
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    let snapshots = |f: &Path| H5File::open(f).unwrap().snapshot_indices().unwrap().len();
    assert_eq!(snapshots(&dir.path().join("run.h5.tmp")), 2, "τ = 0 and 5");
    std::fs::write(dir.path().join("checkpoint.bin"), first).unwrap();
    // The case and its --set are given again: the same case.
    let mut args = vec![
        case().to_string_lossy().into_owned(),
        "--resume".into(),
        d.into(),
    ];
    args.extend(FORCE.iter().map(|s| s.to_string()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    assert_ok(&shockjet(&args), "resume");
    assert_same_outputs(force_reference(), dir.path());
}

#[test]
fn net_pressure_force_run_stopped_at_a_checkpoint_resumes_to_the_same_bits() {
    let dir = TestDir::new("ckpt", "net-stopped");
    // Stopped at τ = 3, between exposure updates (every 100 steps, τ = 0.21).
    stopped_run(dir.path(), &NET, "3", "1");
    let o = shockjet(&["--resume", dir.path().to_str().unwrap()]);
    assert_ok(&o, "resume");
    let reference = TestDir::new("ckpt", "net-reference");
    assert_ok(&run_case(reference.path(), &NET, &[]), "uninterrupted run");
    assert_same_outputs(reference.path(), dir.path());
    // The reading did change the run: not the paper reading's outputs.
    let (net, paper) = (summary(reference.path()), summary(force_reference()));
    assert_ne!(net["impulse_radial_ns"], paper["impulse_radial_ns"]);
}

#[test]
fn coupled_run_stopped_at_a_checkpoint_resumes_to_the_same_bits() {
    let dir = TestDir::new("ckpt", "coupled-stopped");
    stopped_run(dir.path(), &COUPLED, "1", "2");
    let o = shockjet(&["--resume", dir.path().to_str().unwrap()]);
    assert_ok(&o, "resume");
    assert_same_outputs(coupled_reference(), dir.path());
}

#[test]
fn run_killed_with_sigkill_resumes_to_the_same_bits() {
    let dir = TestDir::new("ckpt", "sigkill");
    let mut child = Command::new(bin())
        .args(["--threads", "1", "run", "--quiet"])
        .arg(case())
        .arg("--out")
        .arg(dir.path())
        .args(FORCE)
        .args(["--checkpoint-every", "0.5"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("spawn shockjet");
    // Kill once the second checkpoint is out (its file is renamed into place
    // over the first, so a change of the file's contents says so), at
    // whatever the run is doing then.
    let ckpt = dir.path().join("checkpoint.bin");
    let start = Instant::now();
    let mut first: Option<Vec<u8>> = None;
    loop {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it was killed"
        );
        if let Ok(bytes) = std::fs::read(&ckpt) {
            match &first {
                None => first = Some(bytes),
                Some(f) if *f != bytes => break,
                Some(_) => {}
            }
        }
        assert!(start.elapsed() < Duration::from_secs(60), "no checkpoint");
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(!status.success(), "killed: {status:?}");
    assert!(!dir.path().join("summary.json").exists());
    let o = shockjet(&["--resume", dir.path().to_str().unwrap()]);
    assert_ok(&o, "resume after SIGKILL");
    assert_same_outputs(force_reference(), dir.path());
}

/// A stopped ci-tiny run (τ = 4, one checkpoint at τ = 1) to tamper with.
fn stopped_tiny(tag: &str) -> TestDir {
    let dir = TestDir::new("ckpt", tag);
    stopped_run(
        dir.path(),
        &["--set", "output.plots=false", "--set", "time.end_tau=4"],
        "1",
        "1",
    );
    dir
}

/// `--resume DIR EXTRA...` is refused with exit 2 (no panic); its message.
fn refused(dir: &Path, extra: &[&str]) -> String {
    let mut args = vec!["--resume", dir.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = shockjet(&args);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(!t.contains("panicked"), "{t}");
    t
}

#[test]
fn checkpoints_of_another_case_version_or_damaged_are_refused() {
    let dir = stopped_tiny("refusals");
    let path = dir.path().join("checkpoint.bin");
    let good = std::fs::read(&path).unwrap();
    let tiny = case();
    let tiny = tiny.to_str().unwrap();

    // Another case: other --set values, or the case file without the run's.
    for extra in [
        vec!["--set", "time.end_tau=4", "--set", "contact.softening=50"],
        vec![tiny],
    ] {
        let t = refused(dir.path(), &extra);
        assert!(
            t.contains("another case") && t.contains("--resume alone"),
            "{t}"
        );
    }

    // Another version, another format: both named, and what to do.
    let version = env!("CARGO_PKG_VERSION");
    let at = 14;
    assert_eq!(&good[at..at + version.len()], version.as_bytes());
    let mut other = good.clone();
    other[at] = if other[at] == b'9' { b'8' } else { b'9' };
    std::fs::write(&path, &other).unwrap();
    let t = refused(dir.path(), &[]);
    let written = String::from_utf8_lossy(&other[at..at + version.len()]).into_owned();
    assert!(
        t.contains(&format!("written by shockjet {written}"))
            && t.contains(&format!("this is shockjet {version}"))
            && t.contains("start the run again"),
        "{t}"
    );
    let mut other = good.clone();
    other[8..12].copy_from_slice(&99u32.to_le_bytes());
    std::fs::write(&path, &other).unwrap();
    let t = refused(dir.path(), &[]);
    assert!(t.contains("checkpoint format 99"), "{t}");

    // Truncated, corrupt, not a checkpoint.
    std::fs::write(&path, &good[..good.len() / 2]).unwrap();
    assert!(refused(dir.path(), &[]).contains("truncated"));
    let mut other = good.clone();
    let last = other.len() - 1;
    other[last] ^= 0x5a;
    std::fs::write(&path, &other).unwrap();
    assert!(refused(dir.path(), &[]).contains("CRC-32"));
    std::fs::write(&path, b"x y r\n").unwrap();
    assert!(refused(dir.path(), &[]).contains("not a shockjet checkpoint"));
    std::fs::remove_file(&path).unwrap();
    assert!(refused(dir.path(), &[]).contains("no checkpoint"));

    // The untouched checkpoint still resumes, with the same case given again.
    std::fs::write(&path, &good).unwrap();
    let o = shockjet(&[
        "--resume",
        dir.path().to_str().unwrap(),
        tiny,
        "--set",
        "output.plots=false",
        "--set",
        "time.end_tau=4",
    ]);
    assert_ok(&o, "resume of the untouched checkpoint");
    assert_eq!(summary(dir.path())["status"], "completed");
}

#[test]
fn bad_checkpoint_intervals_are_refused_with_the_flag_or_key_named() {
    let dir = TestDir::new("ckpt", "bad-interval");
    let o = run_case(dir.path(), &FORCE, &["--checkpoint-every", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("--checkpoint-every = 0") && text(&o).contains("> 0"));
    let o = run_case(
        dir.path(),
        &["--set", "output.checkpoint_interval_tau=-1"],
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("output.checkpoint_interval_tau") && text(&o).contains("> 0"),
        "{}",
        text(&o)
    );
}

#[test]
fn case_key_writes_checkpoints_and_a_finished_file_is_continued() {
    // output.checkpoint_interval_tau alone writes checkpoints. A run that
    // finished its file early (Ctrl-C, a failure: run.h5 renamed into place)
    // is continued from run.h5, moved back to the staging name.
    const KEY: [&str; 6] = [
        "--set",
        "output.plots=false",
        "--set",
        "time.end_tau=4",
        "--set",
        "output.checkpoint_interval_tau=1",
    ];
    let dir = TestDir::new("ckpt", "case-key");
    let o = run_case(dir.path(), &KEY, &["--stop-after-checkpoints", "2"]);
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    std::fs::rename(dir.path().join("run.h5.tmp"), dir.path().join("run.h5")).unwrap();
    let o = shockjet(&["--resume", dir.path().to_str().unwrap()]);
    assert_ok(&o, "resume from run.h5");
    let reference = TestDir::new("ckpt", "case-key-reference");
    assert_ok(&run_case(reference.path(), &KEY, &[]), "run with the key");
    assert_same_outputs(reference.path(), dir.path());
}

#[test]
fn a_run_is_extended_by_resuming_it_with_a_later_end() {
    // Planned to τ = 10, stopped at its 2nd checkpoint (τ = 4), resumed to
    // τ = 20: the outputs are those of the run planned to τ = 20 (the case
    // text then equals its text too, so run.h5 compares bit for bit).
    let dir = TestDir::new("ckpt", "extended");
    let d = dir.path().to_str().unwrap();
    stopped_run(
        dir.path(),
        &["--set", "output.plots=false", "--set", "time.end_tau=10.0"],
        "2",
        "2",
    );
    // An end before the checkpoint is refused, naming the key.
    let t = refused(dir.path(), &["--set", "time.end_tau=3.0"]);
    assert!(
        t.contains("time.end_tau") && t.contains("before its checkpoint"),
        "{t}"
    );
    // So is any other change made with the later end.
    let t = refused(
        dir.path(),
        &[
            "--set",
            "time.end_tau=20.0",
            "--set",
            "contact.softening=50",
        ],
    );
    assert!(
        t.contains("only time.end_tau or time.end_time may differ"),
        "{t}"
    );
    assert_ok(
        &shockjet(&["--resume", d, "--set", "time.end_tau=20.0"]),
        "resume to a later end",
    );
    assert_same_outputs(force_reference(), dir.path());
}
