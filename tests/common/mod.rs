//! Helpers shared by the integration tests (each test file includes this
//! module with `mod common;`).

// Each test file uses a subset of these helpers.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// A fresh, empty directory for one test, removed on drop. `suite` keeps
/// directories of different test files apart; the process id keeps
/// concurrent runs apart.
pub struct TestDir(PathBuf);

impl TestDir {
    pub fn new(suite: &str, name: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("shockjet-{suite}-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TestDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// File names in `dir`, sorted.
pub fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// The `shockjet` binary under test.
pub fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_shockjet")
}

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Whether `tool arg` runs and succeeds.
pub fn have(tool: &str, arg: &str) -> bool {
    std::process::Command::new(tool)
        .arg(arg)
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

/// A missing reader is a skip with a notice, unless CI demands the tools
/// (`SHOCKJET_REQUIRE_HDF5_TOOLS=1`, set by `.ci/run`): then it fails.
pub fn skip(what: &str) {
    if std::env::var_os("SHOCKJET_REQUIRE_HDF5_TOOLS").is_some_and(|v| v == "1") {
        panic!("{what} is required (SHOCKJET_REQUIRE_HDF5_TOOLS=1) but not available");
    }
    eprintln!("NOTICE: {what} not available; skipped (.ci/run installs it)");
}

/// Run the Python `script` with `file` as `sys.argv[1]` and assert that it
/// succeeds (the failure message names `what` and shows Python's stderr).
/// Skips (see [`skip`]) where python3 with h5py and numpy is missing.
pub fn assert_h5py_reads(script: &str, file: &Path, what: &str) {
    let probe = std::process::Command::new("python3")
        .args(["-c", "import h5py, numpy"])
        .output();
    if !probe.map(|o| o.status.success()).unwrap_or(false) {
        skip("python3 with h5py");
        return;
    }
    let o = std::process::Command::new("python3")
        .args(["-c", script])
        .arg(file)
        .output()
        .expect("spawn python3");
    assert!(
        o.status.success(),
        "h5py could not read {what}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// What [`check_xdmf`] found: time steps, and grids of each kind over all steps.
#[derive(Debug, Default, PartialEq)]
pub struct XdmfCounts {
    pub steps: usize,
    pub particle_grids: usize,
    pub gas_grids: usize,
}

fn dims(node: roxmltree::Node, key: &str) -> Vec<usize> {
    let text = node
        .attribute(key)
        .unwrap_or_else(|| panic!("<{}> without {key}", node.tag_name().name()));
    text.split_whitespace()
        .map(|d| {
            d.parse()
                .unwrap_or_else(|e| panic!("{key}=\"{text}\": {e}"))
        })
        .collect()
}

fn child<'a, 'i>(node: roxmltree::Node<'a, 'i>, tag: &str) -> roxmltree::Node<'a, 'i> {
    node.children()
        .find(|c| c.has_tag_name(tag))
        .unwrap_or_else(|| panic!("<{}> has no <{tag}>", node.tag_name().name()))
}

/// Parse `dir/run.xdmf` and check it against `dir/run.h5` with the project's
/// own reader: one time step per snapshot at the snapshot's `time_s`; every
/// `run.h5:/path` data item names a dataset of exactly the declared
/// dimensions and element type; topologies agree with their geometry (a
/// Polyvertex has one vertex per geometry point, a 2DSMesh of nodes
/// n₀ × n₁ has n₀ n₁ points and (n₀−1)(n₁−1) cells); attributes have one
/// value (or vector) per node or cell as centred.
pub fn check_xdmf(dir: &Path) -> XdmfCounts {
    use shockjet::output::h5::H5File;
    let text = std::fs::read_to_string(dir.join("run.xdmf")).expect("run.xdmf");
    let xml = roxmltree::Document::parse_with_options(
        &text,
        roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        },
    )
    .expect("run.xdmf is XML");
    let h5 = H5File::open(&dir.join("run.h5")).expect("run.h5");
    let root = xml.root_element();
    assert!(root.has_tag_name("Xdmf") && root.attribute("Version") == Some("3.0"));
    let temporal = child(child(root, "Domain"), "Grid");
    assert_eq!(temporal.attribute("CollectionType"), Some("Temporal"));
    let indices = h5.snapshot_indices().unwrap();
    let steps: Vec<_> = temporal
        .children()
        .filter(|c| c.has_tag_name("Grid"))
        .collect();
    assert_eq!(steps.len(), indices.len(), "one time step per snapshot");
    let mut counts = XdmfCounts {
        steps: steps.len(),
        ..Default::default()
    };
    // Every HDF data item: the dataset exists with the declared shape and type.
    let check_item = |item: roxmltree::Node| -> Vec<usize> {
        assert_eq!(item.attribute("Format"), Some("HDF"));
        let reference = item.text().unwrap().trim();
        let (file, path) = reference.split_once(':').expect("FILE:/path");
        assert_eq!(file, "run.h5", "{reference}");
        let want = dims(item, "Dimensions");
        assert_eq!(h5.shape(path).unwrap(), want, "{reference}");
        match (item.attribute("NumberType"), item.attribute("Precision")) {
            (Some("Float"), Some("8")) => drop(h5.read::<f64>(path).unwrap()),
            (Some("UChar"), Some("1")) => drop(h5.read::<u8>(path).unwrap()),
            (Some("Int"), Some("8")) => drop(h5.read::<i64>(path).unwrap()),
            other => panic!("{reference}: unexpected type {other:?}"),
        }
        want
    };
    for (step, &index) in steps.iter().zip(&indices) {
        let t: f64 = child(*step, "Time")
            .attribute("Value")
            .unwrap()
            .parse()
            .unwrap();
        let g = format!("/snapshots/{index:06}");
        assert_eq!(t, h5.attr_f64(&g, "time_s").unwrap(), "time of {g}");
        for grid in step.children().filter(|c| c.has_tag_name("Grid")) {
            let geometry = child(grid, "Geometry");
            assert_eq!(geometry.attribute("GeometryType"), Some("XY"));
            let points = check_item(child(geometry, "DataItem"));
            assert_eq!(points.len(), 2);
            assert_eq!(points[1], 2);
            let topology = child(grid, "Topology");
            let cells = match topology.attribute("TopologyType").unwrap() {
                "Polyvertex" => {
                    assert_eq!(dims(topology, "NumberOfElements"), vec![points[0]]);
                    points[0]
                }
                "2DSMesh" => {
                    let n = dims(topology, "Dimensions");
                    assert_eq!(n[0] * n[1], points[0]);
                    (n[0] - 1) * (n[1] - 1)
                }
                "Polyline" => {
                    let n = dims(topology, "NumberOfElements")[0];
                    assert_eq!(check_item(child(topology, "DataItem")), vec![n, 2]);
                    assert_eq!(points[0], n + 1);
                    n
                }
                other => panic!("unexpected topology {other}"),
            };
            for attr in grid.children().filter(|c| c.has_tag_name("Attribute")) {
                let shape = check_item(child(attr, "DataItem"));
                let per = match attr.attribute("Center") {
                    Some("Node") => points[0],
                    Some("Cell") => cells,
                    other => panic!("unexpected centring {other:?}"),
                };
                let components = match attr.attribute("AttributeType") {
                    Some("Vector") => 2,
                    _ => 1,
                };
                let len: usize = shape.iter().product();
                assert_eq!(len, per * components, "{:?}", attr.attribute("Name"));
            }
            match grid.attribute("Name") {
                Some("particles") => counts.particle_grids += 1,
                Some("gas") => counts.gas_grids += 1,
                other => panic!("unexpected grid {other:?}"),
            }
        }
    }
    counts
}

/// The run's `summary.json` in `dir`.
pub fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("summary is JSON")
}

/// `s[key]` as a finite number, or a failure naming the key (a JSON null, a
/// string or a missing key all fail).
pub fn number(s: &serde_json::Value, key: &str) -> f64 {
    s[key]
        .as_f64()
        .filter(|x| x.is_finite())
        .unwrap_or_else(|| panic!("summary.json: {key} = {} is not a finite number", s[key]))
}

/// The ring of a run, for [`check_kink_and_phi_star`] (m).
pub struct RingDims {
    pub outer_radius: f64,
    pub grain_diameter: f64,
    /// Width of the diagnostics' radial bins (`diagnostics.radial_bin_dp` · d_p).
    pub bin_width: f64,
}

/// The analysis' kink and φ* in `dir`'s summary.json, recomputed from its
/// `/timeseries` by the rules of docs/diagnostics.md ("Kink", "Jammed-band packing
/// fraction φ*") and held to physical ranges; fails on a broken analysis.
pub fn check_kink_and_phi_star(dir: &Path, ring: &RingDims) {
    let s = summary(dir);
    let f = shockjet::output::h5::H5File::open(&dir.join("run.h5")).unwrap();
    let ts = f.timeseries().unwrap();
    let col = |n: &str| ts.column(n).unwrap().to_vec();
    let (tau, r_in, r_tj, r_lj, phi) = (
        col("tau"),
        col("r_inner_mean"),
        col("r_trailing_edge"),
        col("r_leading_edge"),
        col("phi_star_slab"),
    );
    let end_tau = number(&s, "end_tau");

    // φ*: between the initial packing fraction, (2/3)·φ_area in the
    // profile's slab convention φ_slab = (2/3)·φ_area (the band is compacted
    // from it), and random close packing of discs (area fraction 0.84 for
    // polydisperse and bidisperse discs: O'Hern et al. 2003) with the softened
    // contacts' overlaps (≤ 2 % of a radius: +4 % in area), (2/3)·0.84·1.04
    // = 0.582.
    let phi_star = number(&s, "jammed_band_phi_slab");
    let phi_0 = 2.0 / 3.0 * number(&s, "packing_fraction_area");
    assert!(
        phi_star > phi_0 && phi_star < 2.0 / 3.0 * 0.84 * 1.04,
        "φ* {phi_star} outside ({phi_0}, 0.582)"
    );
    // The plateau: a τ range inside the run whose eligible samples (front,
    // band at least a bin wide) average to φ*, the values within 1 % of it.
    let (t0, t1) = (
        number(&s, "jammed_band_phi_plateau_start_tau"),
        number(&s, "jammed_band_phi_plateau_end_tau"),
    );
    assert!(0.0 < t0 && t0 <= t1 && t1 <= end_tau, "plateau τ {t0}–{t1}");
    let on: Vec<f64> = (0..tau.len())
        .filter(|&k| tau[k] >= t0 && tau[k] <= t1)
        .filter(|&k| r_tj[k].is_finite() && r_tj[k] - r_in[k] >= ring.bin_width)
        .map(|k| phi[k])
        .collect();
    assert_eq!(
        on.len() as u64,
        s["jammed_band_phi_plateau_samples"].as_u64().unwrap()
    );
    let mean = on.iter().sum::<f64>() / on.len() as f64;
    assert!(
        (mean - phi_star).abs() <= 1e-12 * phi_star,
        "φ* {phi_star} vs {mean}"
    );
    let spread = number(&s, "jammed_band_phi_slab_spread");
    // The samples sit in a 1 % band of the smoothed peak, plus their noise.
    assert!((0.0..0.01 * phi_star).contains(&spread), "spread {spread}");

    // Front arrival: R_LJ first at R_out − d_p, between the bracketing samples.
    let limit = ring.outer_radius - ring.grain_diameter;
    let k = (0..tau.len()).find(|&k| r_lj[k].is_finite() && r_lj[k] >= limit);
    let arrival = s["front_arrival_tau"].as_f64();
    match k {
        Some(k) => {
            let a = arrival.expect("front_arrival_tau");
            assert!(a <= tau[k] && (k == 0 || a > tau[k - 1]), "arrival τ {a}");
        }
        None => assert!(arrival.is_none(), "arrival {arrival:?} without a crossing"),
    }
    // The window: the samples with all three fronts before the arrival.
    let window: Vec<usize> = (0..tau.len())
        .filter(|&k| r_in[k].is_finite() && r_tj[k].is_finite() && r_lj[k].is_finite())
        .filter(|&k| arrival.is_none_or(|a| tau[k] < a))
        .collect();
    assert_eq!(
        s["kink_window_samples"].as_u64().unwrap(),
        window.len() as u64
    );
    assert_eq!(
        s["kink_window_end_tau"].as_f64(),
        window.last().map(|&k| tau[k])
    );
    // The test runs on 7 samples or more, and the kink is reported exactly
    // when it is significant, inside the window.
    let level = number(&s, "kink_significance_level");
    let p = s["kink_p_value"].as_f64();
    assert_eq!(p.is_some(), window.len() >= 7, "{}", s["kink_verdict"]);
    match (p, s["kink_tau"].as_f64()) {
        (Some(p), Some(kink)) => {
            assert!((0.0..level).contains(&p), "p {p}");
            let (w0, w1) = (tau[window[0]], tau[*window.last().unwrap()]);
            assert!(w0 < kink && kink < w1, "kink τ {kink} outside {w0}–{w1}");
        }
        (Some(p), None) => assert!((level..=1.0).contains(&p), "p {p}"),
        (None, kink) => assert!(kink.is_none(), "kink {kink:?} untested"),
    }
    assert!(!s["kink_verdict"].as_str().unwrap().is_empty());
}
