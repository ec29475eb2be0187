//! HDF5 output: round trips through our reader (bitwise), the run file's
//! append/atomic behaviour, bad input, and read-back by the reference tools
//! (h5dump from hdf5-tools, Python h5py).
//!
//! The external-tool tests print `SKIPPED: ...` and pass when the tool is
//! absent, unless `SHOCKJET_REQUIRE_HDF5_TOOLS=1` (set by CI, which installs
//! them), where a missing tool fails the test.

use std::path::{Path, PathBuf};
use std::process::Command;

use shockjet::output::h5::{Attr, H5File, H5Tree, RunFile, Snapshot, TimeSeries};
use shockjet::Error;

mod common;
use common::{listing, TestDir};

/// Floats chosen to catch any lossy conversion: signed zero, subnormal,
/// extremes, non-finite, a value with all mantissa bits in use.
fn awkward_f64() -> Vec<f64> {
    vec![
        0.0,
        -0.0,
        f64::MIN_POSITIVE / 4.0,
        f64::MAX,
        f64::MIN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        0.1 + 0.2,
        std::f64::consts::PI,
        -2.5e-5,
        1.0 / 3.0,
    ]
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

const CASE_TEXT: &str = "# ring case\n[ring]\nd_in_over_dp = 400 # D̂_in\nname = \"ü-test\"\n";

fn sample_tree() -> H5Tree {
    let mut t = H5Tree::new();
    t.write_text("/case/text", CASE_TEXT).unwrap();
    t.write::<f64>("/packing/position", &[6, 2], awkward_f64())
        .unwrap();
    t.write_1d::<f32>(
        "/packing/radius_f32",
        vec![2.0e-5f32, 2.5e-5, f32::MIN_POSITIVE],
    )
    .unwrap();
    t.write::<i64>(
        "/packing/ids2d",
        &[2, 3],
        vec![i64::MIN, -1, 0, 1, 2, i64::MAX],
    )
    .unwrap();
    t.write_1d::<u32>("/packing/cell", vec![0u32, 7, u32::MAX])
        .unwrap();
    t.write_1d::<u8>("/packing/exposed", vec![0u8, 1, 1, 0, 255])
        .unwrap();
    t.write_vec2("/packing/xy", &[[1.0, 2.0], [3.0, 4.0]])
        .unwrap();
    t.set_attr("/packing", "seed", 42i64).unwrap();
    t.set_attr("/packing", "area_fraction", 0.8213).unwrap();
    t.set_attr("/packing", "method", "hex-jitter").unwrap();
    t.set_attr("/packing/position", "unit", "m").unwrap();
    t.set_attr("/packing", "bounds_m", vec![-1.0, 1.0]).unwrap();
    t.set_attr("/packing", "counts", vec![3i64, -4]).unwrap();
    t.set_attr("/", "shockjet_version", "0.1.0").unwrap();
    t.create_group("/empty/nested").unwrap();
    t
}

#[test]
fn tree_round_trips_bitwise_through_our_reader() {
    let dir = TestDir::new("output-h5", "roundtrip");
    let path = dir.path().join("pack.h5");
    sample_tree().write_atomic(&path).unwrap();
    assert_eq!(listing(dir.path()), ["pack.h5"]);

    let f = H5File::open(&path).unwrap();
    assert_eq!(f.read_text("/case/text").unwrap(), CASE_TEXT);
    let (pos, shape) = f.read::<f64>("/packing/position").unwrap();
    assert_eq!(shape, [6, 2]);
    assert_eq!(bits(&pos), bits(&awkward_f64()));
    assert_eq!(
        f.read_1d::<f32>("packing/radius_f32").unwrap(),
        [2.0e-5f32, 2.5e-5, f32::MIN_POSITIVE]
    );
    let (ids, shape) = f.read::<i64>("/packing/ids2d").unwrap();
    assert_eq!(shape, [2, 3]);
    assert_eq!(ids, [i64::MIN, -1, 0, 1, 2, i64::MAX]);
    assert_eq!(f.read_1d::<u32>("/packing/cell").unwrap(), [0, 7, u32::MAX]);
    assert_eq!(
        f.read_1d::<u8>("/packing/exposed").unwrap(),
        [0, 1, 1, 0, 255]
    );
    assert_eq!(
        f.read_vec2("/packing/xy").unwrap(),
        [[1.0, 2.0], [3.0, 4.0]]
    );

    let attrs = f.attrs("/packing").unwrap();
    assert_eq!(attrs["seed"], Attr::I64(42));
    assert_eq!(attrs["area_fraction"], Attr::F64(0.8213));
    assert_eq!(attrs["method"], Attr::Text("hex-jitter".into()));
    assert_eq!(attrs["bounds_m"], Attr::F64Array(vec![-1.0, 1.0]));
    assert_eq!(attrs["counts"], Attr::I64Array(vec![3, -4]));
    assert_eq!(f.attr_text("/packing/position", "unit").unwrap(), "m");
    assert_eq!(f.attr_f64("/packing", "seed").unwrap(), 42.0);
    assert_eq!(f.attr_text("/", "shockjet_version").unwrap(), "0.1.0");

    assert_eq!(f.groups("/").unwrap(), ["case", "empty", "packing"]);
    assert_eq!(f.groups("/empty").unwrap(), ["nested"]);
    assert_eq!(
        f.datasets("/packing").unwrap(),
        ["cell", "exposed", "ids2d", "position", "radius_f32", "xy"]
    );
    assert!(f.has_group("/empty/nested"));
    assert!(f.has_dataset("/packing/xy"));
    assert!(!f.has_dataset("/packing/nope"));
}

#[test]
fn same_tree_gives_identical_bytes() {
    let a = sample_tree().to_bytes().unwrap();
    let b = sample_tree().to_bytes().unwrap();
    assert_eq!(a, b);
}

#[test]
fn empty_datasets_round_trip() {
    let mut t = H5Tree::new();
    t.write::<f64>("/packing/position", &[0, 2], Vec::new())
        .unwrap();
    t.write_1d::<u8>("/packing/exposed", Vec::new()).unwrap();
    let f = H5File::from_bytes(Path::new("mem.h5"), t.to_bytes().unwrap()).unwrap();
    let (v, shape) = f.read::<f64>("/packing/position").unwrap();
    assert!(v.is_empty());
    assert_eq!(shape, [0, 2]);
    assert!(f.read_1d::<u8>("/packing/exposed").unwrap().is_empty());
}

#[test]
fn element_type_is_checked_on_read() {
    let f = H5File::from_bytes(Path::new("mem.h5"), sample_tree().to_bytes().unwrap()).unwrap();
    let err = f.read::<f32>("/packing/position").unwrap_err();
    assert!(matches!(err, Error::Invalid(_)), "{err}");
    let msg = err.to_string();
    assert!(
        msg.contains("/packing/position") && msg.contains("expected f32"),
        "{msg}"
    );
    // Shape checks of the convenience readers.
    assert!(f.read_1d::<f64>("/packing/position").is_err());
    assert!(f.read_vec2("/packing/ids2d").is_err());
}

#[test]
fn bad_tree_operations_are_refused_with_the_path() {
    let mut t = H5Tree::new();
    let err = t.write::<f64>("/a/b", &[2, 2], vec![1.0; 3]).unwrap_err();
    assert!(matches!(err, Error::Invalid(_)));
    assert!(err.to_string().contains("'/a/b'") && err.to_string().contains("4 elements but 3"));
    assert!(
        t.write::<f64>("/a/x", &[], vec![1.0]).is_err(),
        "rank 0 refused"
    );

    t.write_1d::<f64>("/a/b", vec![1.0]).unwrap();
    let err = t.write_1d::<f64>("/a/b/c", vec![1.0]).unwrap_err();
    assert!(err.to_string().contains("'b' is a dataset"), "{err}");
    let err = t.write_1d::<f64>("/a", vec![1.0]).unwrap_err();
    assert!(err.to_string().contains("is a group"), "{err}");
    assert!(
        t.write_1d::<f64>("/", vec![1.0]).is_err(),
        "root is a group"
    );
    assert!(t.write_1d::<f64>("/a//b", vec![1.0]).is_err());
    assert!(t.write_1d::<f64>("/a/../b", vec![1.0]).is_err());
    assert!(t.set_attr("/a", "", 1.0).is_err());
    // Rewriting a dataset keeps its attributes.
    t.set_attr("/a/b", "unit", "m").unwrap();
    t.write_1d::<f64>("/a/b", vec![2.0, 3.0]).unwrap();
    let f = H5File::from_bytes(Path::new("m.h5"), t.to_bytes().unwrap()).unwrap();
    assert_eq!(f.read_1d::<f64>("/a/b").unwrap(), [2.0, 3.0]);
    assert_eq!(f.attr_text("/a/b", "unit").unwrap(), "m");
}

#[test]
fn reading_bad_files_is_invalid_input_naming_the_file() {
    let dir = TestDir::new("output-h5", "badfiles");
    let not_h5 = dir.path().join("packing.xyr");
    std::fs::write(&not_h5, "1e-3 2e-3 2.5e-5\n").unwrap();
    let err = H5File::open(&not_h5).unwrap_err();
    assert!(matches!(err, Error::Invalid(_)), "{err}");
    assert!(err.to_string().contains("packing.xyr") && err.to_string().contains("not an HDF5"));

    // A file cut short (signature present, body missing): refused at open
    // with Invalid, or each read gives either the right values or Invalid;
    // never a panic, never wrong numbers.
    let bytes = sample_tree().to_bytes().unwrap();
    let truncated = dir.path().join("trunc.h5");
    std::fs::write(&truncated, &bytes[..64]).unwrap();
    let err = H5File::open(&truncated).unwrap_err();
    assert!(matches!(err, Error::Invalid(_)), "{err}");
    let n = bytes.len();
    for cut in [8, 48, 100, 300, n / 3, n / 2, 2 * n / 3, n - 100, n - 1] {
        match H5File::from_bytes(Path::new("cut.h5"), bytes[..cut].to_vec()) {
            Err(e) => assert!(matches!(e, Error::Invalid(_)), "cut {cut}: {e}"),
            Ok(f) => match f.read::<f64>("/packing/position") {
                Ok((v, _)) => assert_eq!(bits(&v), bits(&awkward_f64()), "cut {cut}"),
                Err(e) => assert!(matches!(e, Error::Invalid(_)), "cut {cut}: {e}"),
            },
        }
    }

    let err = H5File::open(&dir.path().join("absent.h5")).unwrap_err();
    assert!(matches!(err, Error::Io { .. }), "{err}");

    let good = dir.path().join("good.h5");
    sample_tree().write_atomic(&good).unwrap();
    let f = H5File::open(&good).unwrap();
    let err = f.read::<f64>("/packing/velocity").unwrap_err();
    assert!(matches!(err, Error::Invalid(_)), "{err}");
    assert!(err.to_string().contains("good.h5") && err.to_string().contains("/packing/velocity"));
    assert!(f.attr("/packing", "nope").is_err());
}

struct Particles {
    position: Vec<[f64; 2]>,
    velocity: Vec<[f64; 2]>,
    omega: Vec<f64>,
    radius: Vec<f64>,
    exposed: Vec<bool>,
}

fn particles(n: usize, k: usize) -> Particles {
    let kf = k as f64;
    Particles {
        position: (0..n)
            .map(|i| [1e-3 * i as f64 + kf, -2e-3 * i as f64])
            .collect(),
        velocity: (0..n).map(|i| [0.5 * kf, i as f64 / 7.0]).collect(),
        omega: (0..n).map(|i| (i as f64 - kf) * 1e3).collect(),
        radius: (0..n).map(|i| 2e-5 + 1e-7 * i as f64).collect(),
        exposed: (0..n).map(|i| (i + k).is_multiple_of(3)).collect(),
    }
}

fn snapshot(p: &Particles, k: usize) -> Snapshot<'_> {
    Snapshot {
        time_s: 1e-5 * k as f64,
        tau: 0.25 * k as f64,
        step: 100 * k as u64,
        position: &p.position,
        velocity: &p.velocity,
        angular_velocity: &p.omega,
        radius: &p.radius,
        exposed: Some(&p.exposed),
        gas: None,
    }
}

fn header() -> H5Tree {
    let mut h = H5Tree::new();
    h.write_text("/case/text", CASE_TEXT).unwrap();
    let p = particles(5, 0);
    h.write_vec2("/packing/position", &p.position).unwrap();
    h.write_1d::<f64>("/packing/radius", p.radius.clone())
        .unwrap();
    h.set_attr("/packing", "seed", 7i64).unwrap();
    h
}

fn series() -> TimeSeries {
    TimeSeries::new(&[("r_inner_mean", "m"), ("kinetic_energy", "J")]).unwrap()
}

/// Write a finished run file with `snapshots` snapshots of `n` particles and
/// time-series rows at t = 0, 1e-6, ...; returns its path.
fn write_run(dir: &Path, n: usize, snapshots: usize) -> PathBuf {
    let path = dir.join("run.h5");
    let mut run = RunFile::create(&path, &header(), series()).unwrap();
    for k in 0..snapshots {
        let p = particles(n, k);
        assert_eq!(run.append_snapshot(&snapshot(&p, k)).unwrap(), k);
        for j in 0..3 {
            let row = 3 * k + j;
            run.push_timeseries(
                1e-6 * row as f64,
                &[1e-2 + row as f64 * 1e-4, 0.5 * row as f64],
            )
            .unwrap();
        }
        run.checkpoint().unwrap();
    }
    run.set_group_attr("/", "stopped_by", "end_time").unwrap();
    let done = run.finish().unwrap();
    assert_eq!(done, path);
    path
}

#[test]
fn run_file_appends_snapshots_and_renames_when_finished() {
    let dir = TestDir::new("output-h5", "run");
    let path = write_run(dir.path(), 5, 3);
    assert_eq!(listing(dir.path()), ["run.h5"], "no staging file left");

    let f = H5File::open(&path).unwrap();
    assert_eq!(f.read_text("/case/text").unwrap(), CASE_TEXT);
    assert_eq!(f.attr("/packing", "seed").unwrap(), Attr::I64(7));
    assert_eq!(f.attr("/", "complete").unwrap(), Attr::I64(1));
    assert_eq!(f.attr("/", "snapshot_count").unwrap(), Attr::I64(3));
    assert_eq!(f.attr_text("/", "stopped_by").unwrap(), "end_time");
    assert_eq!(
        f.groups("/snapshots").unwrap(),
        ["000000", "000001", "000002"]
    );
    assert_eq!(f.snapshot_indices().unwrap(), [0, 1, 2]);
    for k in 0..3 {
        let s = f.snapshot(k).unwrap();
        let p = particles(5, k);
        assert_eq!(s.index, k);
        assert_eq!(s.time_s, 1e-5 * k as f64);
        assert_eq!(s.tau, 0.25 * k as f64);
        assert_eq!(s.step, 100 * k as u64);
        assert_eq!(s.position, p.position);
        assert_eq!(s.velocity, p.velocity);
        assert_eq!(s.angular_velocity, p.omega);
        assert_eq!(s.radius, p.radius);
        assert_eq!(s.exposed.as_deref(), Some(&p.exposed[..]));
    }
    let ts = f.timeseries().unwrap();
    assert_eq!(ts.len(), 9);
    assert_eq!(ts.names(), ["kinetic_energy", "r_inner_mean"]);
    assert_eq!(ts.unit("r_inner_mean"), Some("m"));
    assert_eq!(ts.unit("kinetic_energy"), Some("J"));
    let expect_t: Vec<f64> = (0..9).map(|r| 1e-6 * r as f64).collect();
    assert_eq!(ts.time_s(), expect_t);
    let expect_r: Vec<f64> = (0..9).map(|r| 1e-2 + r as f64 * 1e-4).collect();
    assert_eq!(ts.column("r_inner_mean").unwrap(), expect_r);
}

#[test]
fn run_file_bytes_are_deterministic() {
    let (a, b) = (
        TestDir::new("output-h5", "det-a"),
        TestDir::new("output-h5", "det-b"),
    );
    let fa = std::fs::read(write_run(a.path(), 7, 3)).unwrap();
    let fb = std::fs::read(write_run(b.path(), 7, 3)).unwrap();
    assert!(fa == fb, "same run, different bytes");
}

/// The Ctrl-C path may hand the run file to another thread to finish it.
#[test]
fn run_file_is_send() {
    fn assert_send<T: Send>() {}
    assert_send::<RunFile>();
    assert_send::<H5File>();
}

#[test]
fn interrupted_run_leaves_a_valid_staging_file_and_no_final_file() {
    let dir = TestDir::new("output-h5", "interrupted");
    let path = dir.path().join("run.h5");
    {
        let mut run = RunFile::create(&path, &header(), series()).unwrap();
        let p0 = particles(4, 0);
        run.append_snapshot(&snapshot(&p0, 0)).unwrap();
        run.push_timeseries(0.0, &[1.0, 2.0]).unwrap();
        run.checkpoint().unwrap();
        let p1 = particles(4, 1);
        run.append_snapshot(&snapshot(&p1, 1)).unwrap();
        // This row was never checkpointed: it is lost, the file stays valid.
        run.push_timeseries(1.0, &[3.0, 4.0]).unwrap();
        // Dropped without finish (a crash between checkpoints).
    }
    assert_eq!(listing(dir.path()), ["run.h5.tmp"]);
    let f = H5File::open(&dir.path().join("run.h5.tmp")).unwrap();
    assert_eq!(f.attr("/", "complete").unwrap(), Attr::I64(0));
    assert_eq!(f.snapshot_indices().unwrap(), [0, 1]);
    assert_eq!(f.snapshot(1).unwrap().position, particles(4, 1).position);
    let ts = f.timeseries().unwrap();
    assert_eq!(ts.time_s(), [0.0]);
    assert_eq!(ts.column("kinetic_energy").unwrap(), [2.0]);

    // A new run over the same path starts afresh and finishes normally.
    let path = write_run(dir.path(), 2, 1);
    assert_eq!(listing(dir.path()), ["run.h5"]);
    assert_eq!(
        H5File::open(&path).unwrap().snapshot_indices().unwrap(),
        [0]
    );
}

#[test]
fn run_file_refuses_bad_input() {
    let dir = TestDir::new("output-h5", "run-bad");
    let path = dir.path().join("run.h5");
    let mut run = RunFile::create(&path, &header(), series()).unwrap();
    let mut p = particles(3, 0);
    p.radius.pop();
    let err = run.append_snapshot(&snapshot(&p, 0)).unwrap_err();
    assert!(matches!(err, Error::Invalid(_)), "{err}");
    assert!(
        err.to_string()
            .contains("'radius' has 2 entries, position has 3"),
        "{err}"
    );
    assert_eq!(run.snapshot_count(), 0);
    let err = run.push_timeseries(0.0, &[1.0]).unwrap_err();
    assert!(err.to_string().contains("expected 2"), "{err}");
    assert!(run.push_timeseries(f64::NAN, &[1.0, 2.0]).is_err());
    drop(run);

    assert!(TimeSeries::new(&[("time_s", "s")]).is_err());
    assert!(TimeSeries::new(&[("a/b", "m")]).is_err());
    assert!(TimeSeries::new(&[("a", "m"), ("a", "m")]).is_err());

    let mut h = header();
    h.write_1d::<f64>("/timeseries/x", vec![1.0]).unwrap();
    let err = RunFile::create(&path, &h, series()).unwrap_err();
    assert!(err.to_string().contains("/timeseries"), "{err}");
}

// ---------------------------------------------------------------------------
// Reference readers.

fn require_tools() -> bool {
    std::env::var("SHOCKJET_REQUIRE_HDF5_TOOLS").is_ok_and(|v| v == "1")
}

/// `true` if the tool runs; otherwise prints the notice (or fails in CI).
fn tool_available(mut probe: Command, what: &str, install: &str) -> bool {
    let ok = probe.output().map(|o| o.status.success()).unwrap_or(false);
    if !ok {
        assert!(
            !require_tools(),
            "{what} is required (SHOCKJET_REQUIRE_HDF5_TOOLS=1) but not available; install: {install}"
        );
        eprintln!("SKIPPED: {what} not available (install: {install})");
    }
    ok
}

/// Numbers in an h5dump `DATA { ... }` block (the index prefixes like
/// `(0,0):` removed).
fn h5dump_numbers(out: &str) -> Vec<f64> {
    let data = &out[out.find("DATA {").expect("DATA block") + 6..];
    let data = &data[..data.find('}').unwrap()];
    data.split('\n')
        .map(|line| match line.find("):") {
            Some(i) => &line[i + 2..],
            None => line,
        })
        .flat_map(|line| line.split(','))
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<f64>()
                .unwrap_or_else(|_| panic!("not a number: {s:?}"))
        })
        .collect()
}

fn h5dump(args: &[&str], file: &Path) -> String {
    let out = Command::new("h5dump")
        .args(args)
        .arg(file)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "h5dump {args:?} failed: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

#[test]
fn h5dump_reads_run_file() {
    if !tool_available(
        {
            let mut c = Command::new("h5dump");
            c.arg("--version");
            c
        },
        "h5dump",
        "apt-get install -y hdf5-tools",
    ) {
        return;
    }
    let dir = TestDir::new("output-h5", "h5dump");
    let path = write_run(dir.path(), 4, 2);

    // Whole-file structural dump must succeed (every object parses).
    let all = h5dump(&[], &path);
    assert!(all.contains("GROUP \"000001\""), "{all}");

    // %.17g prints doubles exactly: compare bitwise.
    let fmt = ["-m", "%.17g", "-y", "-w", "0"];
    let pos = h5dump(
        &[&fmt[..], &["-d", "/snapshots/000001/position"]].concat(),
        &path,
    );
    assert!(
        pos.contains("H5T_IEEE_F64LE") && pos.contains("( 4, 2 )"),
        "{pos}"
    );
    let expect: Vec<f64> = particles(4, 1).position.concat();
    assert_eq!(bits(&h5dump_numbers(&pos)), bits(&expect));

    let exposed = h5dump(&["-y", "-w", "0", "-d", "/snapshots/000001/exposed"], &path);
    assert!(exposed.contains("H5T_STD_U8LE"), "{exposed}");
    let expect: Vec<f64> = particles(4, 1)
        .exposed
        .iter()
        .map(|&e| f64::from(u8::from(e)))
        .collect();
    assert_eq!(h5dump_numbers(&exposed), expect);

    let tau = h5dump(
        &[&fmt[..], &["-a", "/snapshots/000001/tau"]].concat(),
        &path,
    );
    assert_eq!(h5dump_numbers(&tau), [0.25]);

    let ts = h5dump(
        &[&fmt[..], &["-d", "/timeseries/r_inner_mean"]].concat(),
        &path,
    );
    let expect: Vec<f64> = (0..6).map(|r| 1e-2 + r as f64 * 1e-4).collect();
    assert_eq!(bits(&h5dump_numbers(&ts)), bits(&expect));

    let text = h5dump(&["-d", "/case/text"], &path);
    assert!(
        text.contains("STRSIZE H5T_VARIABLE") && text.contains("[ring]"),
        "{text}"
    );

    // The packing file layout with every element type.
    let pack = dir.path().join("pack.h5");
    sample_tree().write_atomic(&pack).unwrap();
    let ids = h5dump(&["-y", "-w", "0", "-d", "/packing/cell"], &pack);
    assert!(ids.contains("H5T_STD_U32LE"), "{ids}");
    assert_eq!(h5dump_numbers(&ids), [0.0, 7.0, f64::from(u32::MAX)]);
    let i64s = h5dump(&["-H", "-d", "/packing/ids2d"], &pack);
    assert!(
        i64s.contains("H5T_STD_I64LE") && i64s.contains("( 2, 3 )"),
        "{i64s}"
    );
    let f32s = h5dump(&["-H", "-d", "/packing/radius_f32"], &pack);
    assert!(f32s.contains("H5T_IEEE_F32LE"), "{f32s}");
}

/// Python script: prints one JSON object describing the run file.
const H5PY_SCRIPT: &str = r#"
import json, sys
import h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
s = f["snapshots/000001"]
out = {
    "complete": int(f.attrs["complete"]),
    "stopped_by": f.attrs["stopped_by"],
    "snapshots": sorted(f["snapshots"].keys()),
    "time_s": float(s.attrs["time_s"]),
    "tau": float(s.attrs["tau"]),
    "step": int(s.attrs["step"]),
    "position_shape": list(s["position"].shape),
    "position_dtype": str(s["position"].dtype),
    "position_hex": [float(x).hex() for x in s["position"][:].ravel()],
    "row1": [float(x).hex() for x in s["position"][1]],
    "exposed": [int(x) for x in s["exposed"][:]],
    "exposed_dtype": str(s["exposed"].dtype),
    "omega_hex": [float(x).hex() for x in s["angular_velocity"][:]],
    "ts_keys": sorted(f["timeseries"].keys()),
    "ts_unit": f["timeseries/r_inner_mean"].attrs["unit"],
    "ts_len": len(f["timeseries/time_s"]),
    "case": f["case/text"][()].decode("utf-8"),
    "seed": int(f["packing"].attrs["seed"]),
}
p = h5py.File(sys.argv[2], "r")
out["pack_awkward_hex"] = [float(x).hex() for x in p["packing/position"][:].ravel()]
out["pack_dtypes"] = {k: str(p["packing"][k].dtype) for k in p["packing"].keys()}
out["pack_method"] = p["packing"].attrs["method"]
out["pack_bounds"] = [float(x) for x in p["packing"].attrs["bounds_m"]]
out["pack_ids"] = [str(x) for x in p["packing/ids2d"][:].ravel()]
print(json.dumps(out))
"#;

/// Rust's equivalent of Python's `float.hex()` is awkward; compare through
/// parsing Python's hex instead.
fn parse_py_hex(s: &str) -> f64 {
    match s {
        "inf" => return f64::INFINITY,
        "-inf" => return f64::NEG_INFINITY,
        "nan" => return f64::NAN,
        _ => {}
    }
    let (neg, body) = match s.strip_prefix('-') {
        Some(b) => (true, b),
        None => (false, s),
    };
    let body = body.strip_prefix("0x").expect("hex float");
    let (mant, exp) = body.split_once('p').expect("exponent");
    let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
    let mut m: u64 = u64::from_str_radix(int, 16).unwrap();
    for c in frac.chars() {
        m = (m << 4) | u64::from(c.to_digit(16).unwrap());
    }
    let e: i32 = exp.parse::<i32>().unwrap() - 4 * frac.len() as i32;
    // Exact: m < 2^53 and scaling by a power of two (split to avoid overflow
    // of the intermediate for subnormals).
    let v = (m as f64) * 2f64.powi(e / 2) * 2f64.powi(e - e / 2);
    if neg {
        -v
    } else {
        v
    }
}

/// The JSON a Python `script` prints when run with `args`.
fn h5py_json(script: &str, args: &[&std::ffi::OsStr]) -> serde_json::Value {
    let out = Command::new("python3")
        .args(["-c", script])
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "h5py script failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Whether python3 with h5py and numpy is there (else the test says what to
/// install and passes over its h5py part).
fn h5py_available() -> bool {
    tool_available(
        {
            let mut c = Command::new("python3");
            c.args(["-c", "import h5py, numpy"]);
            c
        },
        "python3 with h5py",
        "pip install h5py numpy",
    )
}

#[test]
fn h5py_reads_run_and_packing_files() {
    if !h5py_available() {
        return;
    }
    let dir = TestDir::new("output-h5", "h5py");
    let run = write_run(dir.path(), 6, 2);
    let pack = dir.path().join("pack.h5");
    sample_tree().write_atomic(&pack).unwrap();
    let v = h5py_json(H5PY_SCRIPT, &[run.as_os_str(), pack.as_os_str()]);
    let hex = |key: &str| -> Vec<f64> {
        v[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| parse_py_hex(x.as_str().unwrap()))
            .collect()
    };
    let p = particles(6, 1);
    assert_eq!(v["complete"], 1);
    assert_eq!(v["stopped_by"], "end_time");
    assert_eq!(v["snapshots"], serde_json::json!(["000000", "000001"]));
    assert_eq!(v["time_s"].as_f64().unwrap(), 1e-5);
    assert_eq!(v["tau"].as_f64().unwrap(), 0.25);
    assert_eq!(v["step"], 100);
    assert_eq!(v["position_shape"], serde_json::json!([6, 2]));
    assert_eq!(v["position_dtype"], "float64");
    assert_eq!(bits(&hex("position_hex")), bits(&p.position.concat()));
    // Row-major: numpy's row 1 is particle 1's [x, y].
    assert_eq!(bits(&hex("row1")), bits(&p.position[1]));
    assert_eq!(bits(&hex("omega_hex")), bits(&p.omega));
    let exposed: Vec<u64> = p.exposed.iter().map(|&e| u64::from(e)).collect();
    assert_eq!(v["exposed"], serde_json::json!(exposed));
    assert_eq!(v["exposed_dtype"], "uint8");
    assert_eq!(
        v["ts_keys"],
        serde_json::json!(["kinetic_energy", "r_inner_mean", "time_s"])
    );
    assert_eq!(v["ts_unit"], "m");
    assert_eq!(v["ts_len"], 6);
    assert_eq!(v["case"], CASE_TEXT);
    assert_eq!(v["seed"], 7);

    assert_eq!(bits(&hex("pack_awkward_hex")), bits(&awkward_f64()));
    assert_eq!(
        v["pack_dtypes"],
        serde_json::json!({
            "cell": "uint32", "exposed": "uint8", "ids2d": "int64",
            "position": "float64", "radius_f32": "float32", "xy": "float64"
        })
    );
    assert_eq!(v["pack_method"], "hex-jitter");
    assert_eq!(v["pack_bounds"], serde_json::json!([-1.0, 1.0]));
    assert_eq!(
        v["pack_ids"],
        serde_json::json!([
            i64::MIN.to_string(),
            "-1",
            "0",
            "1",
            "2",
            i64::MAX.to_string()
        ])
    );
}

// ---------------------------------------------------------------------------
// Compressed snapshots.

/// A snapshot of `n` grains like a run's: a ring of jittered positions,
/// most grains at rest (velocity and spin exactly 0, as ahead of the
/// compaction front), radii from a narrow uniform law, a few grains exposed;
/// awkward floats at the start. Deterministic (a fixed LCG).
fn ring_particles(n: usize) -> Particles {
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut p = Particles {
        position: Vec::with_capacity(n),
        velocity: Vec::with_capacity(n),
        omega: Vec::with_capacity(n),
        radius: Vec::with_capacity(n),
        exposed: Vec::with_capacity(n),
    };
    for i in 0..n {
        let (r, theta) = (0.01 + 0.02 * uniform(), std::f64::consts::TAU * uniform());
        p.position.push([r * theta.cos(), r * theta.sin()]);
        let moving = i % 10 < 3;
        let v = if moving { 10.0 * uniform() - 5.0 } else { 0.0 };
        p.velocity
            .push([v, if moving { uniform() - 0.5 } else { 0.0 }]);
        p.omega.push(if moving { 1e4 * uniform() } else { 0.0 });
        p.radius.push(20e-6 + 10e-6 * uniform());
        p.exposed.push(i % 97 == 0);
    }
    for (slot, x) in p.omega.iter_mut().zip(awkward_f64()) {
        *slot = x;
    }
    p
}

/// Write one snapshot of `p` (at deflate `level`) to a finished run file in
/// `dir`; returns the file's path.
fn write_one(dir: &Path, name: &str, p: &Particles, level: Option<u32>) -> PathBuf {
    let path = dir.join(name);
    let mut run = RunFile::create(&path, &header(), series()).unwrap();
    run.set_snapshot_deflate(level).unwrap();
    run.append_snapshot(&snapshot(p, 1)).unwrap();
    run.finish().unwrap()
}

/// Python: the chunking and filters of the snapshot's datasets, and their
/// values as raw little-endian bytes in DIR/<name>.bin.
const H5PY_CHUNKS_SCRIPT: &str = r#"
import json, sys
import h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
s = f["snapshots/000000"]
out = {}
for name in ["position", "velocity", "angular_velocity", "radius", "exposed"]:
    d = s[name]
    out[name] = {"chunks": list(d.chunks), "compression": d.compression,
                 "shuffle": bool(d.shuffle), "shape": list(d.shape)}
    np.ascontiguousarray(d[()]).tofile(sys.argv[2] + "/" + name + ".bin")
print(json.dumps(out))
"#;

#[test]
fn compressed_snapshot_round_trips_exactly_and_deterministically() {
    // More grains than one chunk holds, with a partial last chunk.
    let n = 4 * 32_768 + 123;
    let p = ring_particles(n);
    let dir = TestDir::new("output-h5", "compressed");
    let path = write_one(dir.path(), "run.h5", &p, Some(1));
    let plain = write_one(dir.path(), "plain.h5", &p, None);

    for file in [&path, &plain] {
        let f = H5File::open(file).unwrap();
        let s = f.snapshot(0).unwrap();
        assert_eq!(bits(&s.position.concat()), bits(&p.position.concat()));
        assert_eq!(bits(&s.velocity.concat()), bits(&p.velocity.concat()));
        assert_eq!(bits(&s.angular_velocity), bits(&p.omega));
        assert_eq!(bits(&s.radius), bits(&p.radius));
        assert_eq!(s.exposed.as_deref(), Some(&p.exposed[..]));
    }
    let size = |f: &Path| std::fs::metadata(f).unwrap().len();
    assert!(
        size(&path) * 10 < size(&plain) * 9,
        "compressed {} B, plain {} B",
        size(&path),
        size(&plain)
    );
    // Same snapshot, same bytes.
    let again = write_one(dir.path(), "again.h5", &p, Some(1));
    assert_eq!(
        std::fs::read(&path).unwrap(),
        std::fs::read(&again).unwrap()
    );

    let mut bad = RunFile::create(&dir.path().join("bad.h5"), &header(), series()).unwrap();
    assert!(bad.set_snapshot_deflate(Some(10)).is_err());

    if !h5py_available() {
        return;
    }
    let v = h5py_json(
        H5PY_CHUNKS_SCRIPT,
        &[path.as_os_str(), dir.path().as_os_str()],
    );
    for (name, chunks) in [
        ("position", serde_json::json!([32_768, 2])),
        ("velocity", serde_json::json!([32_768, 2])),
        ("angular_velocity", serde_json::json!([32_768])),
        ("radius", serde_json::json!([32_768])),
        ("exposed", serde_json::json!([32_768])),
    ] {
        assert_eq!(v[name]["chunks"], chunks, "{name}");
        assert_eq!(v[name]["compression"], "gzip", "{name}");
        assert_eq!(v[name]["shuffle"], true, "{name}");
        assert_eq!(v[name]["shape"][0], n, "{name}");
    }
    let read = |name: &str| std::fs::read(dir.path().join(format!("{name}.bin"))).unwrap();
    let le = |v: &[f64]| -> Vec<u8> { v.iter().flat_map(|x| x.to_le_bytes()).collect() };
    assert_eq!(read("position"), le(&p.position.concat()));
    assert_eq!(read("velocity"), le(&p.velocity.concat()));
    assert_eq!(read("angular_velocity"), le(&p.omega));
    assert_eq!(read("radius"), le(&p.radius));
    let exposed: Vec<u8> = p.exposed.iter().map(|&e| u8::from(e)).collect();
    assert_eq!(read("exposed"), exposed);
}

/// The cost of a snapshot at 10^6 grains, per deflate level (not run by
/// default; docs/performance.md "Output and memory at 10^6 grains"):
///
/// ```sh
/// SHOCKJET_SNAPSHOT_SOURCE=out/run.h5 SHOCKJET_SNAPSHOT_GRAINS=1000000 \
///   cargo test --release --test output_h5 snapshot_write_cost -- --ignored --nocapture
/// ```
///
/// With `SHOCKJET_SNAPSHOT_SOURCE` (a run file), its last snapshot is tiled
/// to the grain count (copies of its grains in order; deflate's 32 KiB
/// window never sees a repeat); without, [`ring_particles`]. Prints the
/// wall time of each `append_snapshot` (write + fsync) and the bytes per
/// snapshot.
#[test]
#[ignore = "measurement: run by hand with --ignored --nocapture"]
fn snapshot_write_cost() {
    let grains: usize = std::env::var("SHOCKJET_SNAPSHOT_GRAINS")
        .map(|s| s.parse().unwrap())
        .unwrap_or(1_000_000);
    let count: usize = std::env::var("SHOCKJET_SNAPSHOT_COUNT")
        .map(|s| s.parse().unwrap())
        .unwrap_or(3);
    let p = match std::env::var_os("SHOCKJET_SNAPSHOT_SOURCE") {
        Some(source) => {
            let f = H5File::open(Path::new(&source)).unwrap();
            let last = *f.snapshot_indices().unwrap().last().expect("a snapshot");
            let s = f.snapshot(last).unwrap();
            let m = s.position.len();
            println!(
                "source: {} snapshot {last} ({m} grains, tau {})",
                source.to_string_lossy(),
                s.tau
            );
            let tile = |i: usize| i % m;
            Particles {
                position: (0..grains).map(|i| s.position[tile(i)]).collect(),
                velocity: (0..grains).map(|i| s.velocity[tile(i)]).collect(),
                omega: (0..grains).map(|i| s.angular_velocity[tile(i)]).collect(),
                radius: (0..grains).map(|i| s.radius[tile(i)]).collect(),
                exposed: (0..grains)
                    .map(|i| s.exposed.as_ref().is_some_and(|e| e[tile(i)]))
                    .collect(),
            }
        }
        None => ring_particles(grains),
    };
    let dir = std::env::var_os("SHOCKJET_SNAPSHOT_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(std::env::temp_dir);
    for level in [None, Some(1), Some(4), Some(6)] {
        let path = dir.join(format!("shockjet-snapshot-cost-{}.h5", std::process::id()));
        let mut run = RunFile::create(&path, &header(), series()).unwrap();
        run.set_snapshot_deflate(level).unwrap();
        let before = std::fs::metadata(run.staging_path()).unwrap().len();
        let mut times = Vec::new();
        for k in 0..count {
            let t0 = std::time::Instant::now();
            run.append_snapshot(&snapshot(&p, k)).unwrap();
            times.push(t0.elapsed().as_secs_f64());
        }
        let after = std::fs::metadata(run.staging_path()).unwrap().len();
        let done = run.finish().unwrap();
        std::fs::remove_file(done).unwrap();
        let per = (after - before) as f64 / count as f64;
        println!(
            "{grains} grains, deflate {level:?}: {:.1} MB per snapshot ({:.2} B/grain), \
             append {} s",
            per / 1e6,
            per / grains as f64,
            times
                .iter()
                .map(|t| format!("{t:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
}
