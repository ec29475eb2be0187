//! `shockjet compare RUN_A RUN_B [--out DIR]`: two runs side by side, and
//! the verdict on the reference paper's claim that "hydrodynamics play a
//! minor role" when one run is force-loaded and the other a gas mode.
//!
//! RUN_A and RUN_B are output directories of `shockjet run`. From each the
//! command reads `summary.json` (headline numbers), `run.h5` (the
//! `/timeseries` columns `r_inner_mean`, `r_trailing_edge`,
//! `r_leading_edge`; the packing; the last particle snapshot; the case text)
//! and `delta_r_in.csv` (the end-of-run profile ΔR̂_in(θ), correlated with
//! [`correlate`](super::correlate::correlate)). It prints a table, and writes
//! into `--out` (default: the current directory) `compare.json` (every number
//! of the table, SI units, written atomically), `compare_fronts.png`
//! (R_in, R_TJ, R_LJ of both runs against t in µs) and
//! `compare_delta_r_in.png` (both profiles).
//!
//! # The impulse delivered to the ring
//! The radial impulse ∫ Σ F·r̂ dt of the load is read from `summary.json`
//! when the run wrote it: `impulse_radial_ns`, else the gas modes' split
//! `impulse_drag_radial_ns` + `impulse_pressure_gradient_radial_ns`. When
//! neither is there, the grains' radial momentum Σ m v·r̂ at the last
//! snapshot stands in for it (m = 4/3 π r³ ρ from the snapshot radii and the
//! case's particle density, r̂ from the ring centre). That stand-in is not the
//! impulse: contact forces between grains at different azimuths change
//! Σ m v·r̂ too, and collisions dissipate it, so it is an estimate, and the
//! output says which was used. `radial_momentum_end_ns` is always given
//! for both runs, so the two can be compared like for like whatever their
//! summaries hold.
//!
//! # Same case and packing
//! The comparison is meant for one packing under two loadings: runs with
//! different grain counts or a different packing (`/packing` in run.h5,
//! compared exactly) are refused unless `--allow-different-packing` is
//! given; then they are compared with a warning. Different end times,
//! overpressures or incomplete runs are compared with a warning.
//!
//! The verdict's rule is in [`verdict`].

mod read;
pub mod verdict;

pub use read::{read_run, Fronts, RunDiagnostics};

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::Value;

use crate::plot::{LinePlot, Series, SeriesStyle};
use crate::{Error, Result};
use read::finite;

#[derive(Debug, clap::Args)]
#[command(after_help = format!("Verdict rule (a \"force\" run against a \"coupled\" or \"one-way\" run): {}.", verdict::rule_text()))]
pub struct CompareArgs {
    /// First run directory (output of `shockjet run`).
    #[arg(value_name = "RUN_A")]
    pub run_a: PathBuf,
    /// Second run directory.
    #[arg(value_name = "RUN_B")]
    pub run_b: PathBuf,
    /// Directory for compare.json and the plots (default: the current directory; created).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Compare runs of different packings (different grain counts or
    /// positions) with a warning instead of refusing.
    #[arg(long)]
    pub allow_different_packing: bool,
    /// Do not write the PNG plots.
    #[arg(long)]
    pub no_plots: bool,
}

/// Differences of one quantity: B − A and (B − A)/|A|.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Difference {
    pub a: Option<f64>,
    pub b: Option<f64>,
    pub b_minus_a: Option<f64>,
    /// (B − A)/|A|; None when either is missing or A = 0 ≠ B.
    pub relative: Option<f64>,
}

impl Difference {
    fn of(a: Option<f64>, b: Option<f64>) -> Self {
        let (b_minus_a, relative) = match (a, b) {
            (Some(a), Some(b)) => (Some(b - a), finite(verdict::relative(a, b))),
            _ => (None, None),
        };
        Self {
            a,
            b,
            b_minus_a,
            relative,
        }
    }
}

/// One row of the table: its label, the key in compare.json, how to show it.
struct Row {
    label: &'static str,
    key: &'static str,
    /// Factor from SI to the shown unit (1e3: m → mm, 1e6: s → µs); 0 for
    /// a count (shown as an integer).
    shown: f64,
    value: fn(&RunDiagnostics) -> Option<f64>,
}

const ROWS: &[Row] = &[
    Row {
        label: "Δp0 peak (bar)",
        key: "overpressure_peak_pa",
        shown: 1e-5,
        value: |r| Some(r.overpressure_peak_pa),
    },
    Row {
        label: "grains",
        key: "n_particles",
        shown: 0.0,
        value: |r| Some(r.n_particles as f64),
    },
    Row {
        label: "kink τ",
        key: "kink_tau",
        shown: 1.0,
        value: |r| r.kink_tau,
    },
    Row {
        label: "kink time (µs)",
        key: "kink_time_s",
        shown: 1e6,
        value: |r| r.kink_time_s,
    },
    Row {
        label: "N_jet",
        key: "n_jet",
        shown: 0.0,
        value: |r| Some(r.n_jet as f64),
    },
    Row {
        label: "ŵ_jet (d_p)",
        key: "w_jet",
        shown: 1.0,
        value: |r| r.w_jet,
    },
    Row {
        label: "growth rate mean (m/s)",
        key: "jet_growth_rate_mean",
        shown: 1.0,
        value: |r| r.jet_growth_rate_mean,
    },
    Row {
        label: "growth rate max (m/s)",
        key: "jet_growth_rate_max",
        shown: 1.0,
        value: |r| r.jet_growth_rate_max,
    },
    Row {
        label: "φ* jammed band",
        key: "jammed_band_phi_slab",
        shown: 1.0,
        value: |r| r.jammed_band_phi_slab,
    },
    Row {
        label: "R_in start (mm)",
        key: "r_in_start_m",
        shown: 1e3,
        value: |r| r.r_in_start_m,
    },
    Row {
        label: "R_in end (mm)",
        key: "r_in_end_m",
        shown: 1e3,
        value: |r| r.r_in_end_m,
    },
    Row {
        label: "R_in end − start (mm)",
        key: "r_in_displacement_m",
        shown: 1e3,
        value: |r| r.r_in_displacement_m,
    },
    Row {
        label: "R_TJ end (mm)",
        key: "r_trailing_edge_end_m",
        shown: 1e3,
        value: |r| r.r_trailing_edge_end_m,
    },
    Row {
        label: "R_LJ end (mm)",
        key: "r_leading_edge_end_m",
        shown: 1e3,
        value: |r| r.r_leading_edge_end_m,
    },
    Row {
        label: "end τ",
        key: "end_tau",
        shown: 1.0,
        value: |r| Some(r.end_tau),
    },
    Row {
        label: "end time (µs)",
        key: "end_time_s",
        shown: 1e6,
        value: |r| Some(r.end_time_s),
    },
    Row {
        label: "wall time (s)",
        key: "wall_time_s",
        shown: 1.0,
        value: |r| Some(r.wall_time_s),
    },
    Row {
        label: "impulse, radial (N·s)",
        key: "impulse_radial_ns",
        shown: 1.0,
        value: |r| r.impulse_radial_ns,
    },
    Row {
        label: "Σ m v·r̂ at end (N·s)",
        key: "radial_momentum_end_ns",
        shown: 1.0,
        value: |r| r.radial_momentum_end_ns,
    },
];

/// The comparison: both runs, the differences, χ, the verdict, warnings.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    pub run_a: RunDiagnostics,
    pub run_b: RunDiagnostics,
    /// Per quantity of the table (keys as in the runs): A, B, B − A, (B − A)/|A|.
    pub differences: serde_json::Map<String, Value>,
    /// Zero-shift correlation χ of the two runs' ΔR̂_in(θ) (paper Table 1).
    pub delta_r_in_correlation: f64,
    pub n_theta: usize,
    pub verdict: verdict::Verdict,
    pub warnings: Vec<String>,
}

fn is_gas_mode(loading: &str) -> bool {
    matches!(loading, "coupled" | "one-way")
}

/// Compare two run directories (reads only; nothing is written).
pub fn compare(a_dir: &Path, b_dir: &Path, allow_different_packing: bool) -> Result<Comparison> {
    let a = read_run(a_dir, "RUN_A")?;
    let b = read_run(b_dir, "RUN_B")?;
    let mut warnings = Vec::new();

    let same_packing = a.packing == b.packing;
    if a.n_particles != b.n_particles || !same_packing {
        let why = if a.n_particles != b.n_particles {
            format!(
                "RUN_A has {} grains ({}), RUN_B {} ({})",
                a.n_particles, a.packing_source, b.n_particles, b.packing_source
            )
        } else {
            format!(
                "the packings differ (RUN_A: {}, RUN_B: {}; /packing in run.h5 compared exactly)",
                a.packing_source, b.packing_source
            )
        };
        if !allow_different_packing {
            return Err(Error::Invalid(format!(
                "compare: {why}; the comparison is meant for one packing under two loadings \
                 (give --allow-different-packing to compare anyway)"
            )));
        }
        warnings.push(format!("different packings: {why}"));
    }
    if a.case != b.case {
        warnings.push(format!(
            "different case names: `{}` and `{}`",
            a.case, b.case
        ));
    }
    for r in [&a, &b] {
        if r.status != "completed" {
            warnings.push(format!(
                "{} did not complete (status: {}); its end values are from the stopping time",
                r.dir, r.status
            ));
        }
    }
    if verdict::relative(a.end_time_s, b.end_time_s).abs() > 1e-6 {
        warnings.push(format!(
            "end times differ ({:.4} µs and {:.4} µs): end values are compared at different times",
            a.end_time_s * 1e6,
            b.end_time_s * 1e6
        ));
    }
    if a.overpressure != b.overpressure {
        warnings.push(format!(
            "different overpressure histories ({} and {}): differences include the load's",
            describe_overpressure(&a),
            describe_overpressure(&b)
        ));
    }
    if a.impulse_source != b.impulse_source {
        warnings.push(
            "the impulses come from different sources (see impulse_source); \
             radial_momentum_end_ns is the like-for-like figure"
                .into(),
        );
    }

    let (matrix, n_theta) = super::correlate::correlate(
        &[a_dir.to_path_buf(), b_dir.to_path_buf()],
        "delta_r_in.csv",
    )?;
    let chi = matrix[0][1];

    let mut differences = serde_json::Map::new();
    for row in ROWS {
        let d = Difference::of((row.value)(&a), (row.value)(&b));
        differences.insert(
            row.key.to_string(),
            serde_json::to_value(d).map_err(|e| Error::Run(format!("compare.json: {e}")))?,
        );
    }

    let inputs = |r: &RunDiagnostics| verdict::Inputs {
        kink_time_s: r.kink_time_s,
        kink_tested: r.kink_tested,
        n_jet: r.n_jet as usize,
        r_in_displacement_m: r.r_in_displacement_m,
    };
    let force_vs_gas =
        |x: &RunDiagnostics, y: &RunDiagnostics| x.loading == "force" && is_gas_mode(&y.loading);
    let verdict = if force_vs_gas(&b, &a) {
        verdict::judge(&inputs(&b), &inputs(&a), chi, true, "b")
    } else {
        verdict::judge(&inputs(&a), &inputs(&b), chi, force_vs_gas(&a, &b), "a")
    };

    Ok(Comparison {
        run_a: a,
        run_b: b,
        differences,
        delta_r_in_correlation: chi,
        n_theta,
        verdict,
        warnings,
    })
}

fn describe_overpressure(r: &RunDiagnostics) -> String {
    use coupling::OverpressureHistory as H;
    let kind = match &r.overpressure {
        H::Step { .. } => "step",
        H::StepExponential { .. } => "step-exponential",
        H::Table { .. } => "table",
    };
    format!("{kind} {:.3} bar", r.overpressure_peak_pa * 1e-5)
}

/// A number for the table: 4 significant digits, exponent outside 1e-3..1e5.
fn num(v: Option<f64>) -> String {
    match v {
        None => "—".into(),
        Some(0.0) => "0".into(),
        Some(x) if (1e-3..1e5).contains(&x.abs()) => {
            let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
            format!("{x:.digits$}")
        }
        Some(x) => format!("{x:.3e}"),
    }
}

/// The side-by-side table.
pub fn format_table(c: &Comparison) -> String {
    let (a, b) = (&c.run_a, &c.run_b);
    let w: [usize; 5] = [24, 22, 22, 14, 10];
    let mut s = String::new();
    let mut line = |cells: [&str; 5]| {
        let mut l = String::new();
        for (k, (cell, width)) in cells.iter().zip(w).enumerate() {
            let pad = width.saturating_sub(cell.chars().count());
            if k == 0 {
                l.push_str(cell);
                l.push_str(&" ".repeat(pad));
            } else {
                l.push_str("  ");
                l.push_str(&" ".repeat(pad));
                l.push_str(cell);
            }
        }
        s.push_str(l.trim_end());
        s.push('\n');
    };
    line(["", "RUN_A", "RUN_B", "B − A", "(B − A)/A"]);
    line(["loading mode", &a.loading, &b.loading, "", ""]);
    line([
        "Δp0",
        &describe_overpressure(a),
        &describe_overpressure(b),
        "",
        "",
    ]);
    let source = |r: &RunDiagnostics| {
        r.overpressure_source
            .clone()
            .unwrap_or("not recorded".into())
    };
    line(["Δp0 source", &source(a), &source(b), "", ""]);
    line(["status", &a.status, &b.status, "", ""]);
    for row in ROWS {
        let d = Difference::of((row.value)(a), (row.value)(b));
        let shown = |v: Option<f64>| match v {
            Some(n) if row.shown == 0.0 => format!("{n:.0}"),
            _ => num(v.map(|x| x * row.shown)),
        };
        let rel = d
            .relative
            .map_or("—".into(), |r| format!("{:+.1} %", 100.0 * r));
        line([
            row.label,
            &shown(d.a),
            &shown(d.b),
            &shown(d.b_minus_a),
            &rel,
        ]);
    }
    s.push_str(&format!(
        "χ(ΔR̂_in) between the runs ({} sectors): {:.4}\n",
        c.n_theta, c.delta_r_in_correlation
    ));
    s.push_str(&format!("impulse source A: {}\n", a.impulse_source));
    s.push_str(&format!("impulse source B: {}\n", b.impulse_source));
    s
}

fn points(x: &[f64], y: &[f64], sx: f64, sy: f64) -> Vec<(f64, f64)> {
    x.iter()
        .zip(y)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (a * sx, b * sy))
        .collect()
}

/// compare_fronts.png and compare_delta_r_in.png into `dir`.
pub fn write_plots(c: &Comparison, dir: &Path) -> Result<()> {
    let mut fronts = LinePlot::new("Inner surface and jamming front: RUN_A lines, RUN_B markers")
        .labels("t (µs)", "R (mm)");
    for (tag, r, style) in [
        ("A", &c.run_a, SeriesStyle::Line),
        ("B", &c.run_b, SeriesStyle::Markers),
    ] {
        let f = &r.fronts;
        for (k, (name, y)) in [("R_in", &f.r_in), ("R_TJ", &f.r_tj), ("R_LJ", &f.r_lj)]
            .into_iter()
            .enumerate()
        {
            fronts = fronts.add(
                Series::new(
                    format!("{name} {tag} ({})", r.loading),
                    points(&f.time_s, y, 1e6, 1e3),
                )
                .with_style(style)
                .with_colour(k),
            );
        }
    }
    fronts.write_png(&dir.join("compare_fronts.png"))?;

    let mut profiles = LinePlot::new(format!(
        "Inner surface ΔR_in(θ)/R_in at the end, χ = {:.3}",
        c.delta_r_in_correlation
    ))
    .labels("θ (deg)", "ΔR_in / R_in");
    for (k, (tag, r)) in [("A", &c.run_a), ("B", &c.run_b)].into_iter().enumerate() {
        let (theta, v) = &r.profile;
        profiles = profiles.add(
            Series::new(
                format!("{tag} ({}), N_jet = {}", r.loading, r.n_jet),
                points(theta, v, 180.0 / std::f64::consts::PI, 1.0),
            )
            .with_colour(k),
        );
    }
    profiles.write_png(&dir.join("compare_delta_r_in.png"))
}

pub fn run(args: &CompareArgs) -> Result<()> {
    let c = compare(&args.run_a, &args.run_b, args.allow_different_packing)?;
    for w in &c.warnings {
        eprintln!("warning: {w}");
    }
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("."));
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    println!("RUN_A: {}\nRUN_B: {}", c.run_a.dir, c.run_b.dir);
    print!("{}", format_table(&c));
    println!("verdict: {}", c.verdict.text);
    println!("rule: {}", c.verdict.rule);
    crate::output::summary::write_json(&out.join("compare.json"), &c)?;
    if !args.no_plots {
        write_plots(&c, &out)?;
    }
    eprintln!(
        "compare.json{} in {}",
        if args.no_plots { "" } else { " and plots" },
        out.display()
    );
    Ok(())
}
