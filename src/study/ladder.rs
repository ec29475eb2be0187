//! `shockjet study KIND CASE`: one case at a ladder of values of one
//! setting, each rung measured against the most accurate rung, so that a
//! user can pick a setting from its error against its cost.
//!
//! | KIND        | case key              | default ladder          | most accurate |
//! |-------------|-----------------------|-------------------------|---------------|
//! | `stiffness` | `contact.softening` κ | 10, 30, 100, 300        | smallest κ    |
//! | `dt`        | `time.dt_fraction`    | 0.0025, 0.005, 0.01, 0.02 | smallest    |
//! | `grid`      | `gas.cell_dp`         | 0.75, 1.5, 3, 6         | smallest      |
//! | `subcycles` | `gas.max_subcycles`   | 1, 4, 16, 64            | smallest      |
//!
//! The rungs run as a sweep (shared packing, skip what is done, parallel
//! with `--jobs`); the errors of each rung against the reference are
//! - `r_in_error_dp`: the RMS over the reference's samples of
//!   |R_in(t) − R_in,ref(t)| in grain diameters (the rung's R_in linearly
//!   interpolated to the reference's times, over the common time range);
//! - `n_jet_error`: |N_jet − N_jet,ref|;
//! - `phi_star_error`: |φ* − φ*_ref|;
//! - `kink_tau_error`: |τ_kink − τ_kink,ref| (null when either has no kink);
//! - `correlation_error`: 1 − χ(ΔR̂_in, ΔR̂_in,ref), the paper's zero-shift
//!   correlation (0: the same jet pattern);
//! - `impulse_error`: |I − I_ref| / |I_ref| of the radial impulse on the ring;
//!
//! and the cost is the wall time and the particle-steps (grains × DEM steps).

use std::path::{Path, PathBuf};

use serde_json::{Map, Value};

use super::execute::{run_sweep, SweepOptions};
use super::report::{fmt_number, markdown_table};
use super::spec::Sweep;
use super::table::Table;
use crate::case::LoadingModeName;
use crate::output::summary::write_json;
use crate::plot::{AxisScale, LinePlot, Series};
use crate::{Error, Result};

/// What a study varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StudyKind {
    /// Softening κ of Young's modulus (`contact.softening`).
    Stiffness,
    /// DEM time-step fraction (`time.dt_fraction`).
    Dt,
    /// Gas cell size in grain diameters (`gas.cell_dp`; gas modes).
    Grid,
    /// Most DEM steps per gas step (`gas.max_subcycles`; gas modes).
    Subcycles,
}

impl StudyKind {
    /// The case key and the default ladder.
    pub fn key_and_ladder(self) -> (&'static str, Vec<toml::Value>) {
        let f = |v: &[f64]| v.iter().map(|&x| toml::Value::Float(x)).collect();
        match self {
            StudyKind::Stiffness => ("contact.softening", f(&[10.0, 30.0, 100.0, 300.0])),
            StudyKind::Dt => ("time.dt_fraction", f(&[0.0025, 0.005, 0.01, 0.02])),
            StudyKind::Grid => ("gas.cell_dp", f(&[0.75, 1.5, 3.0, 6.0])),
            StudyKind::Subcycles => (
                "gas.max_subcycles",
                [1, 4, 16, 64]
                    .iter()
                    .map(|&n| toml::Value::Integer(n))
                    .collect(),
            ),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            StudyKind::Stiffness => "stiffness",
            StudyKind::Dt => "dt",
            StudyKind::Grid => "grid",
            StudyKind::Subcycles => "subcycles",
        }
    }
}

/// The error columns of a study table, with their plot labels.
pub const ERRORS: &[(&str, &str)] = &[
    ("r_in_error_dp", "RMS error of R_in(t) (d_p)"),
    ("n_jet_error", "|N_jet − N_jet,ref|"),
    ("phi_star_error", "|φ* − φ*_ref|"),
    ("kink_tau_error", "|τ_kink − τ_kink,ref|"),
    ("correlation_error", "1 − χ(ΔR̂_in, ΔR̂_in,ref)"),
    ("impulse_error", "relative error of the radial impulse"),
];

/// The sweep of a study: the case (with `sets`) and one axis.
pub fn sweep_of(
    kind: StudyKind,
    case: &Path,
    sets: &[String],
    values: Option<Vec<f64>>,
) -> Result<Sweep> {
    let (key, ladder) = kind.key_and_ladder();
    let values = match values {
        None => ladder,
        Some(v) if v.len() >= 2 => v
            .into_iter()
            .map(|x| {
                if kind == StudyKind::Subcycles {
                    toml::Value::Integer(x.round() as i64)
                } else {
                    toml::Value::Float(x)
                }
            })
            .collect(),
        Some(_) => {
            return Err(Error::Invalid(
                "--values: give at least two values (the most accurate is the reference)".into(),
            ))
        }
    };
    let base_text = std::fs::read_to_string(case).map_err(|e| Error::io(case, e))?;
    let base = crate::case::Case::from_toml_str(&base_text, &case.display().to_string(), sets)?;
    if matches!(kind, StudyKind::Grid | StudyKind::Subcycles)
        && base.loading.mode == LoadingModeName::Force
    {
        return Err(Error::Invalid(format!(
            "study {}: `{key}` is a gas setting; the case runs loading.mode = \"force\" \
             (give --set loading.mode=coupled)",
            kind.name()
        )));
    }
    // The study as a sweep file (written to DIR/sweep.toml like any sweep's,
    // so the folder can be read back with `sweep --collect`), parsed and
    // checked as one.
    let base_path = std::path::absolute(case).map_err(|e| Error::io(case, e))?;
    let mut file = toml::Table::new();
    file.insert("name".into(), format!("study-{}", kind.name()).into());
    file.insert("base".into(), base_path.display().to_string().into());
    file.insert(
        "set".into(),
        toml::Value::Array(sets.iter().map(|s| s.clone().into()).collect()),
    );
    let mut axis = toml::Table::new();
    axis.insert("key".into(), key.into());
    axis.insert("values".into(), toml::Value::Array(values));
    file.insert("axis".into(), toml::Value::Array(vec![axis.into()]));
    let text = format!(
        "# shockjet study {} {}\n{}",
        kind.name(),
        case.display(),
        toml::to_string(&file).map_err(|e| Error::Invalid(format!("study: {e}")))?
    );
    Sweep::from_text(text, &format!("study {}", kind.name()), |_| {
        base_path.clone()
    })
}

/// The rung of the most accurate value: the smallest.
fn reference_row(table: &Table, key: &str) -> Option<usize> {
    table
        .rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.get("status").and_then(Value::as_str) == Some("completed"))
        .filter_map(|(k, r)| Some((k, r.get(key)?.as_f64()?)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(k, _)| k)
}

/// RMS of |a(t) − b(t)| over b's samples inside a's time range, with a
/// linearly interpolated (m); None without overlap.
fn rms_difference(ta: &[f64], a: &[f64], tb: &[f64], b: &[f64]) -> Option<f64> {
    let (first, last) = (*ta.first()?, *ta.last()?);
    let mut sum = 0.0;
    let mut n = 0usize;
    let mut k = 0;
    for (&t, &y) in tb.iter().zip(b) {
        if t < first || t > last {
            continue;
        }
        while k + 1 < ta.len() && ta[k + 1] < t {
            k += 1;
        }
        let v = if k + 1 < ta.len() && ta[k + 1] > ta[k] {
            let w = (t - ta[k]) / (ta[k + 1] - ta[k]);
            a[k] + w.clamp(0.0, 1.0) * (a[k + 1] - a[k])
        } else {
            a[k]
        };
        sum += (v - y) * (v - y);
        n += 1;
    }
    (n > 0).then(|| (sum / n as f64).sqrt())
}

/// The study table: each rung's value, cost and errors against the reference.
pub fn errors(table: &Table, key: &str, root: &Path, grain_diameter: f64) -> Result<Table> {
    let reference = reference_row(table, key).ok_or_else(|| {
        Error::Run(format!(
            "study: no rung completed, so there is no reference; see {}",
            root.join("results.csv").display()
        ))
    })?;
    let dir = |r: &Map<String, Value>| root.join(r["dir"].as_str().unwrap_or_default());
    let ref_row = &table.rows[reference];
    let ref_run = crate::commands::compare::read_run(&dir(ref_row), "reference")?;
    let ref_profile =
        crate::diagnostics::read_delta_r_in_csv(&dir(ref_row).join("delta_r_in.csv"))?;
    let mut out = Table {
        rows: Vec::new(),
        ..table.clone()
    };
    for row in &table.rows {
        let mut r = Map::new();
        for k in ["index", "member", "dir", key, "status", "error"] {
            r.insert(k.into(), row.get(k).cloned().unwrap_or(Value::Null));
        }
        r.insert(
            "reference".into(),
            Value::from(row["index"] == ref_row["index"]),
        );
        let num = |x: Option<f64>| {
            x.filter(|v| v.is_finite())
                .map(Value::from)
                .unwrap_or(Value::Null)
        };
        let wall = row.get("wall_time_s").and_then(Value::as_f64);
        let particle_steps = match (
            row.get("n_particles").and_then(Value::as_f64),
            row.get("steps").and_then(Value::as_f64),
        ) {
            (Some(n), Some(s)) => Some(n * s),
            _ => None,
        };
        r.insert("wall_time_s".into(), num(wall));
        r.insert("particle_steps".into(), num(particle_steps));
        r.insert(
            "cost_relative".into(),
            num(wall.map(|w| w / ref_run.wall_time_s)),
        );
        if row.get("status").and_then(Value::as_str) == Some("completed") {
            let run = crate::commands::compare::read_run(&dir(row), "rung")?;
            let f = &run.fronts;
            let rf = &ref_run.fronts;
            r.insert(
                "r_in_error_dp".into(),
                num(rms_difference(&f.time_s, &f.r_in, &rf.time_s, &rf.r_in)
                    .map(|e| e / grain_diameter)),
            );
            r.insert(
                "n_jet_error".into(),
                Value::from((run.n_jet as f64 - ref_run.n_jet as f64).abs()),
            );
            let abs_diff = |a: Option<f64>, b: Option<f64>| a.zip(b).map(|(a, b)| (a - b).abs());
            r.insert(
                "phi_star_error".into(),
                num(abs_diff(
                    run.jammed_band_phi_slab,
                    ref_run.jammed_band_phi_slab,
                )),
            );
            r.insert(
                "kink_tau_error".into(),
                num(abs_diff(run.kink_tau, ref_run.kink_tau)),
            );
            let profile =
                crate::diagnostics::read_delta_r_in_csv(&dir(row).join("delta_r_in.csv"))?;
            let chi =
                crate::diagnostics::correlation::zero_shift_correlation(&profile.1, &ref_profile.1)
                    .ok();
            r.insert("correlation_error".into(), num(chi.map(|c| 1.0 - c)));
            r.insert(
                "impulse_error".into(),
                num(run
                    .impulse_radial_ns
                    .zip(ref_run.impulse_radial_ns)
                    .map(|(i, i0)| (i - i0).abs() / i0.abs())),
            );
        }
        out.rows.push(r);
    }
    Ok(out)
}

/// `study.md`: the rungs with their cost and errors as a Markdown table.
fn markdown(study: &Table, key: &str) -> String {
    let mut cols: Vec<(&str, &str)> = vec![
        (key, key),
        ("wall_time_s", "wall (s)"),
        ("cost_relative", "cost / reference"),
        ("particle_steps", "particle-steps"),
    ];
    cols.extend(ERRORS.iter().copied());
    cols.push(("status", "status"));
    let rows: Vec<Vec<String>> = study
        .rows
        .iter()
        .map(|r| {
            let mut cells: Vec<String> = cols
                .iter()
                .map(|(c, _)| match r.get(*c) {
                    Some(Value::Number(n)) => fmt_number(n.as_f64().unwrap_or(f64::NAN)),
                    Some(Value::String(s)) => s.clone(),
                    _ => "–".into(),
                })
                .collect();
            if r.get("reference") == Some(&Value::Bool(true)) {
                cells[0].push_str(" (reference)");
            }
            cells
        })
        .collect();
    let header: Vec<&str> = cols.iter().map(|c| c.1).collect();
    markdown_table(&header, &rows)
}

/// Error against cost in particle-steps, one PNG per error (log–log; the
/// reference, whose errors are 0, falls off the log axis). Particle-steps,
/// not wall time: they are the same on every machine and in every load,
/// where the wall time of a shared machine drifts by tens of percent.
fn plots(study: &Table, key: &str, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut written = Vec::new();
    for &(name, label) in ERRORS {
        let pts: Vec<(f64, f64)> = study
            .rows
            .iter()
            .filter_map(|r| Some((r.get("particle_steps")?.as_f64()?, r.get(name)?.as_f64()?)))
            .collect();
        if pts.iter().all(|p| p.1 <= 0.0) {
            continue;
        }
        let values: Vec<String> = study
            .rows
            .iter()
            .filter(|r| r.get(name).and_then(Value::as_f64).is_some_and(|v| v > 0.0))
            .map(|r| r[key].to_string())
            .collect();
        let path = dir.join(format!("{name}.png"));
        LinePlot::new(format!(
            "{label} against cost ({key} = {})",
            values.join(", ")
        ))
        .labels("wall time (s)", label)
        .scales(AxisScale::Log10, AxisScale::Log10)
        .add(Series::new(key, pts))
        .write_png(&path)?;
        written.push(path);
    }
    Ok(written)
}

/// Run a study and write `study.{json,csv}` and its plots beside the
/// sweep's own table; returns the study table.
pub fn run_study(
    kind: StudyKind,
    case: &Path,
    sets: &[String],
    values: Option<Vec<f64>>,
    opts: &SweepOptions,
) -> Result<Table> {
    let sweep = sweep_of(kind, case, sets, values)?;
    let grain_diameter = sweep.case_of(&sweep.members()[0])?.geometry.grain_diameter;
    let report = run_sweep(&sweep, opts)?;
    let (key, _) = kind.key_and_ladder();
    let study = errors(&report.table, key, &opts.out, grain_diameter)?;
    study.write_named(&opts.out, "study")?;
    crate::output::atomic::write_atomic(
        &opts.out.join("study.md"),
        markdown(&study, key).as_bytes(),
    )?;
    plots(&study, key, &opts.out.join("plots"))?;
    write_json(&opts.out.join("sweep.json"), &report)?;
    Ok(study)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rms_difference_interpolates_inside_the_common_range() {
        // a(t) = t on [0, 2]; b = a + 0.5 at t = 0.5, 1.5 and a sample at 3
        // outside a's range, which is left out.
        let ta = [0.0, 1.0, 2.0];
        let a = [0.0, 1.0, 2.0];
        let tb = [0.5, 1.5, 3.0];
        let b = [1.0, 2.0, 99.0];
        assert_eq!(rms_difference(&ta, &a, &tb, &b), Some(0.5));
        assert_eq!(rms_difference(&ta, &a, &[5.0], &[1.0]), None);
    }
}
