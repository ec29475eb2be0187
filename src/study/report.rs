//! A whole sweep's statistics and plots, from its table and its members'
//! folders: the 95 % intervals over replicates (`stats.{json,csv}`), a plot
//! per headline quantity against the x axis (incident Mach when it is an
//! axis) with one series per combination of the other axes, the paired
//! comparisons against a baseline (`compare.{json,csv}`, `compare_stats.json`:
//! the claim test of docs/claim-test.md) and the ΔR̂_in(θ) correlation matrix
//! between x values, averaged over replicates (`correlation.json`: the paper's
//! Table 1 with intervals).

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::{Map, Value};

use super::spec::Sweep;
use super::stats::Interval;
use super::table::Table;
use crate::output::atomic::write_atomic;
use crate::output::summary::write_json;
use crate::plot::{LinePlot, Series};
use crate::{Error, Result};

/// The quantities summarised over replicates and plotted: (column, axis label).
pub const METRICS: &[(&str, &str)] = &[
    ("n_jet", "N_jet"),
    ("w_jet", "ŵ_jet"),
    ("kink_tau", "kink τ"),
    ("kink_time_s", "kink time (s)"),
    ("front_arrival_tau", "front at the outer surface, τ"),
    ("jet_growth_rate_mean", "mean jet growth rate (m/s)"),
    ("jet_growth_rate_max", "max jet growth rate (m/s)"),
    (
        "inner_surface_speed_mean_m_s",
        "mean inner-surface speed (m/s)",
    ),
    ("jammed_band_phi_slab", "φ*"),
    ("impulse_radial_ns", "radial impulse (N·s)"),
];

/// The paired quantities: (key in compare.json `differences`, which part,
/// column name, label).
const PAIR_METRICS: &[(&str, &str, &str, &str)] = &[
    (
        "kink_tau",
        "relative",
        "kink_tau_relative",
        "kink τ, (B − A)/A",
    ),
    ("n_jet", "b_minus_a", "n_jet_difference", "N_jet, B − A"),
    ("w_jet", "relative", "w_jet_relative", "ŵ_jet, (B − A)/A"),
    (
        "impulse_radial_ns",
        "relative",
        "impulse_relative",
        "radial impulse, (B − A)/A",
    ),
    (
        "r_in_displacement_m",
        "relative",
        "r_in_displacement_relative",
        "R_in displacement, (B − A)/A",
    ),
];

/// One group of rows that differ only in the replicate axis.
#[derive(Debug, Clone, Serialize)]
pub struct Group {
    /// The group's axis values (every axis but the replicate one).
    pub values: Map<String, Value>,
    /// Per quantity: its interval over the group's completed members.
    pub metrics: Map<String, Value>,
}

/// The axis plotted along x: `inflow.mach` when it is an axis, else the
/// first non-replicate axis whose values are all numbers.
fn x_axis(table: &Table, replicate: Option<&str>) -> Option<String> {
    let numeric = |key: &str| {
        table
            .rows
            .iter()
            .all(|r| r.get(key).is_some_and(Value::is_number))
    };
    if table.axes.iter().any(|a| a == "inflow.mach") && numeric("inflow.mach") {
        return Some("inflow.mach".into());
    }
    table
        .axes
        .iter()
        .find(|a| Some(a.as_str()) != replicate && numeric(a))
        .cloned()
}

/// A table row.
type Row = Map<String, Value>;

/// Rows grouped by every axis but `skip` (keys in first-appearance order):
/// (the group's axis values, its rows).
fn groups_by<'t>(table: &'t Table, skip: &[&str]) -> Vec<(Row, Vec<&'t Row>)> {
    let mut groups: Vec<(Row, Vec<&Row>)> = Vec::new();
    for row in &table.rows {
        let key: Map<String, Value> = table
            .axes
            .iter()
            .filter(|a| !skip.contains(&a.as_str()))
            .map(|a| (a.clone(), row.get(a).cloned().unwrap_or(Value::Null)))
            .collect();
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, rows)) => rows.push(row),
            None => groups.push((key, vec![row])),
        }
    }
    groups
}

fn completed(row: &Map<String, Value>) -> bool {
    row.get("status").and_then(Value::as_str) == Some("completed")
}

/// Intervals of `metrics` over each group's completed rows.
fn group_stats(table: &Table, replicate: Option<&str>, metrics: &[&str]) -> Vec<Group> {
    let skip: Vec<&str> = replicate.into_iter().collect();
    groups_by(table, &skip)
        .into_iter()
        .map(|(values, rows)| {
            let mut m = Map::new();
            for &name in metrics {
                let sample: Vec<f64> = rows
                    .iter()
                    .filter(|r| completed(r))
                    .filter_map(|r| r.get(name).and_then(Value::as_f64))
                    .collect();
                let v = Interval::of(&sample)
                    .map(|i| serde_json::to_value(i).expect("plain numbers"))
                    .unwrap_or(Value::Null);
                m.insert(name.to_string(), v);
            }
            Group { values, metrics: m }
        })
        .collect()
}

/// `stats.csv`: the group's axis values, then mean, ci95 and n per quantity.
fn stats_csv(groups: &[Group], metrics: &[&str]) -> String {
    let Some(first) = groups.first() else {
        return String::new();
    };
    let mut cols: Vec<String> = first.values.keys().cloned().collect();
    for m in metrics {
        for part in ["mean", "ci95", "n"] {
            cols.push(format!("{m}_{part}"));
        }
    }
    let mut out = cols.join(",");
    out.push('\n');
    for g in groups {
        let mut fields: Vec<String> = g
            .values
            .values()
            .map(|v| match v {
                Value::String(s) => s.clone(),
                v => v.to_string(),
            })
            .collect();
        for m in metrics {
            let i = g.metrics.get(*m);
            for part in ["mean", "ci95", "n"] {
                let v = i.and_then(|i| i.get(part)).filter(|v| !v.is_null());
                fields.push(v.map(|v| v.to_string()).unwrap_or_default());
            }
        }
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

/// A number for a Markdown table: 4 significant digits.
pub fn fmt_number(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.fract() == 0.0 && x.abs() < 1e5 {
        format!("{x:.0}")
    } else if x.abs() >= 1e-3 && x.abs() < 1e5 {
        let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

/// A Markdown table cell: `|` escaped.
fn md_escape(text: &str) -> String {
    text.replace('|', "\\|")
}

/// A Markdown table: the header (escaped here) and the rows' cells.
pub fn markdown_table(header: &[&str], rows: &[Vec<String>]) -> String {
    let header: Vec<String> = header.iter().map(|h| md_escape(h)).collect();
    let mut out = format!(
        "| {} |\n|{}\n",
        header.join(" | "),
        "---|".repeat(header.len())
    );
    for cells in rows {
        out.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    out
}

/// `stats.md`: one row per group, "mean ± half-width (n)" per quantity.
fn stats_markdown(groups: &[Group], metrics: &[(&str, &str)]) -> String {
    let Some(first) = groups.first() else {
        return String::new();
    };
    let keys: Vec<&String> = first.values.keys().collect();
    let header: Vec<&str> = keys
        .iter()
        .map(|k| k.as_str())
        .chain(metrics.iter().map(|m| m.1))
        .collect();
    let rows: Vec<Vec<String>> = groups
        .iter()
        .map(|g| {
            let mut cells: Vec<String> = keys.iter().map(|k| plain(&g.values[*k])).collect();
            for (name, _) in metrics {
                cells.push(match g.metrics.get(*name).filter(|v| !v.is_null()) {
                    None => "–".to_string(),
                    Some(i) => {
                        let mean = i["mean"].as_f64().map(fmt_number).unwrap_or("–".into());
                        let n = i["n"].as_u64().unwrap_or(0);
                        match i["ci95"].as_f64() {
                            Some(ci) => format!("{mean} ± {} ({n})", fmt_number(ci)),
                            None => format!("{mean} ({n})"),
                        }
                    }
                });
            }
            cells
        })
        .collect();
    markdown_table(&header, &rows)
}

/// One PNG per quantity: the group means against x with their 95 %
/// intervals as error bars, one series per combination of the other axes.
fn plot_against_x(
    groups: &[Group],
    x: &str,
    metrics: &[(&str, &str)],
    prefix: &str,
    dir: &Path,
) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    for &(name, label) in metrics {
        // (label, points (x, mean), half-widths of the 95 % intervals)
        type Line = (String, Vec<(f64, f64)>, Vec<f64>);
        let mut series: Vec<Line> = Vec::new();
        for g in groups {
            let Some(xv) = g.values.get(x).and_then(Value::as_f64) else {
                continue;
            };
            let Some(i) = g.metrics.get(name).filter(|v| !v.is_null()) else {
                continue;
            };
            let mean = i["mean"].as_f64().unwrap_or(f64::NAN);
            let ci = i["ci95"].as_f64().unwrap_or(0.0);
            let others: Vec<String> = g
                .values
                .iter()
                .filter(|(k, _)| k.as_str() != x)
                .map(|(k, v)| format!("{}={}", k.rsplit('.').next().unwrap_or(k), plain(v)))
                .collect();
            let label = if others.is_empty() {
                "mean ± 95 % CI".to_string()
            } else {
                others.join(", ")
            };
            match series.iter_mut().find(|(l, _, _)| *l == label) {
                Some((_, pts, err)) => {
                    pts.push((xv, mean));
                    err.push(ci);
                }
                None => series.push((label, vec![(xv, mean)], vec![ci])),
            }
        }
        if series.iter().all(|(_, p, _)| p.is_empty()) {
            continue;
        }
        let mut plot = LinePlot::new(format!("{label} against {x}")).labels(x, label);
        for (k, (l, pts, err)) in series.into_iter().enumerate() {
            plot = plot.add(Series::new(l, pts).with_y_errors(err).with_colour(k));
        }
        let path = dir.join(format!("{prefix}{}.png", name));
        plot.write_png(&path)?;
        written.push(path);
    }
    Ok(written)
}

fn plain(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        v => v.to_string(),
    }
}

/// Each non-baseline member against the baseline member with the same other
/// axis values: `shockjet compare` of the two folders, reduced to one row.
fn pairs(sweep: &Sweep, table: &Table, root: &Path) -> Result<Option<Table>> {
    let Some(c) = &sweep.compare else {
        return Ok(None);
    };
    let baseline = super::table::toml_value_to_json(&c.baseline);
    let mut out = Table {
        rows: Vec::new(),
        axes: table.axes.clone(),
        ..table.clone()
    };
    for row in table.rows.iter().filter(|r| completed(r)) {
        if row.get(&c.key) == Some(&baseline) {
            continue;
        }
        let partner = table.rows.iter().find(|b| {
            b.get(&c.key) == Some(&baseline)
                && table
                    .axes
                    .iter()
                    .filter(|a| **a != c.key)
                    .all(|a| b.get(a) == row.get(a))
        });
        let mut r = Map::new();
        for a in &table.axes {
            r.insert(a.clone(), row.get(a).cloned().unwrap_or(Value::Null));
        }
        for k in ["index", "member", "dir"] {
            r.insert(k.into(), row.get(k).cloned().unwrap_or(Value::Null));
        }
        let Some(partner) = partner.filter(|b| completed(b)) else {
            r.insert(
                "error".into(),
                Value::from(format!(
                    "no completed baseline member ({} = {})",
                    c.key, c.baseline
                )),
            );
            out.rows.push(r);
            continue;
        };
        r.insert("baseline_member".into(), partner["member"].clone());
        let dir = |row: &Map<String, Value>| root.join(row["dir"].as_str().unwrap_or_default());
        match crate::commands::compare::compare(&dir(partner), &dir(row), false) {
            Ok(cmp) => {
                r.insert(
                    "delta_r_in_correlation".into(),
                    Value::from(cmp.delta_r_in_correlation),
                );
                for &(key, part, col, _) in PAIR_METRICS {
                    let v = cmp
                        .differences
                        .get(key)
                        .and_then(|d| d.get(part))
                        .cloned()
                        .unwrap_or(Value::Null);
                    r.insert(col.into(), v);
                }
                r.insert(
                    "verdict_failed".into(),
                    Value::from(cmp.verdict.failed.join(" ")),
                );
                // 1 when the verdict says the claim holds, 0 when not: its
                // mean over replicates is the share of pairs that agree.
                if let Some(minor) = cmp.verdict.hydrodynamics_minor {
                    r.insert(
                        "claim_holds".into(),
                        Value::from(if minor { 1.0 } else { 0.0 }),
                    );
                }
                r.insert(
                    "hydrodynamics_minor".into(),
                    cmp.verdict
                        .hydrodynamics_minor
                        .map(Value::from)
                        .unwrap_or(Value::Null),
                );
                r.insert("status".into(), Value::from("completed"));
            }
            Err(e) => {
                r.insert("error".into(), Value::from(e.to_string()));
            }
        }
        out.rows.push(r);
    }
    Ok(Some(out))
}

/// The distinct values of `key` over `rows`, in order of first appearance.
fn distinct(rows: &[&Row], key: &str) -> Vec<Value> {
    let mut values: Vec<Value> = Vec::new();
    for r in rows {
        if !values.contains(&r[key]) {
            values.push(r[key].clone());
        }
    }
    values
}

/// The ΔR̂_in(θ) correlation matrix between the x axis's values, for each
/// replicate and each combination of the other axes, then its entries'
/// intervals over the replicates.
fn correlations(table: &Table, x: &str, replicate: Option<&str>, root: &Path) -> Result<Value> {
    let mut skip = vec![x];
    skip.extend(replicate);
    let mut out = Vec::new();
    for (values, rows) in groups_by(table, &skip) {
        let xs = distinct(&rows, x);
        let reps = match replicate {
            Some(rep) => distinct(&rows, rep),
            None => vec![Value::Null],
        };
        let n = xs.len();
        let mut samples: Vec<Vec<Vec<f64>>> = vec![vec![Vec::new(); n]; n];
        for rep in &reps {
            let mut profiles = Vec::with_capacity(n);
            for xv in &xs {
                let row = rows.iter().find(|r| {
                    r[x] == *xv && replicate.is_none_or(|k| r[k] == *rep) && completed(r)
                });
                let profile = row.and_then(|r| {
                    let path = root
                        .join(r["dir"].as_str().unwrap_or_default())
                        .join("delta_r_in.csv");
                    crate::diagnostics::read_delta_r_in_csv(&path)
                        .ok()
                        .map(|p| p.1)
                });
                profiles.push(profile);
            }
            for i in 0..n {
                for j in 0..n {
                    if let (Some(a), Some(b)) = (&profiles[i], &profiles[j]) {
                        if let Ok(chi) =
                            crate::diagnostics::correlation::zero_shift_correlation(a, b)
                        {
                            samples[i][j].push(chi);
                        }
                    }
                }
            }
        }
        let entry = |f: fn(&Interval) -> f64| -> Vec<Vec<Value>> {
            samples
                .iter()
                .map(|row| {
                    row.iter()
                        .map(|s| {
                            Interval::of(s)
                                .map(|i| f(&i))
                                .filter(|v| v.is_finite())
                                .map(Value::from)
                                .unwrap_or(Value::Null)
                        })
                        .collect()
                })
                .collect()
        };
        out.push(serde_json::json!({
            "values": values,
            "x": x,
            "x_values": xs,
            "replicates": reps.len(),
            "mean": entry(|i| i.mean),
            "ci95": entry(|i| i.ci95),
        }));
    }
    Ok(Value::from(out))
}

/// Write the statistics, plots, pairs and correlations of a whole sweep into
/// `dir` (the folder the table's `dir` columns are relative to). Returns the
/// files written.
pub fn write(sweep: &Sweep, table: &Table, dir: &Path) -> Result<Vec<PathBuf>> {
    let replicate = sweep.replicate.as_deref();
    let names: Vec<&str> = METRICS.iter().map(|m| m.0).collect();
    let groups = group_stats(table, replicate, &names);
    let mut written = vec![
        dir.join("stats.json"),
        dir.join("stats.csv"),
        dir.join("stats.md"),
    ];
    write_json(&written[0], &groups)?;
    write_atomic(&written[1], stats_csv(&groups, &names).as_bytes())?;
    write_atomic(&written[2], stats_markdown(&groups, METRICS).as_bytes())?;
    let x = x_axis(table, replicate);
    let plots = dir.join("plots");
    if let Some(x) = &x {
        std::fs::create_dir_all(&plots).map_err(|e| Error::io(&plots, e))?;
        written.extend(plot_against_x(&groups, x, METRICS, "", &plots)?);
        let corr = correlations(table, x, replicate, dir)?;
        let path = dir.join("correlation.json");
        write_json(&path, &corr)?;
        written.push(path);
    }
    if let Some(p) = pairs(sweep, table, dir)? {
        p.write_named(dir, "compare")?;
        written.push(dir.join("compare.json"));
        let mut pair_names: Vec<&str> = vec!["delta_r_in_correlation"];
        pair_names.extend(PAIR_METRICS.iter().map(|m| m.2));
        pair_names.push("claim_holds");
        let pair_groups = group_stats(&p, replicate, &pair_names);
        let path = dir.join("compare_stats.json");
        write_json(&path, &pair_groups)?;
        written.push(path);
        let mut labels: Vec<(&str, &str)> = vec![("delta_r_in_correlation", "χ of ΔR̂_in(θ)")];
        labels.extend(PAIR_METRICS.iter().map(|m| (m.2, m.3)));
        labels.push(("claim_holds", "share of pairs where the claim holds"));
        let path = dir.join("compare_stats.md");
        write_atomic(&path, stats_markdown(&pair_groups, &labels).as_bytes())?;
        written.push(path);
        if let Some(x) = &x {
            std::fs::create_dir_all(&plots).map_err(|e| Error::io(&plots, e))?;
            written.extend(plot_against_x(
                &pair_groups,
                x,
                &labels,
                "compare_",
                &plots,
            )?);
        }
    }
    Ok(written)
}
