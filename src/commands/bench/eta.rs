//! `shockjet bench eta LOG... --grains N`: how right the progress bar's
//! estimate of the time left is, on runs that were logged.
//!
//! A run with `SHOCKJET_PROGRESS_LOG=FILE` writes one line per update of the
//! estimate (`run::progress`: wall s, step, total steps, τ, the estimate, indicatif's,
//! the row updates so far, the seconds of row work so far). This replays each log's points through this
//! build's estimator ([`crate::run::progress::Eta`], the one the bar shows)
//! and prints, at 10, 25, 50 and 75 % of the steps the log reached, its
//! relative error against the time the run then really took, beside the
//! error of the estimate the run itself logged (the estimator of the build
//! that ran). The replay's run ends at the log's last line: a log of a run
//! that was stopped early still measures the estimator, over the part that
//! ran (the logged estimate, made for the planned end, is then not
//! comparable and left out). Lines cut short (a run killed mid-write) are
//! skipped.

use std::path::PathBuf;

use crate::run::progress::{Eta, Point};
use crate::{Error, Result};

#[derive(Debug, Clone, clap::Args)]
pub struct BenchEtaArgs {
    /// Progress logs (`SHOCKJET_PROGRESS_LOG`) of runs. Logs without the
    /// row-update column (written before it was) give the logged estimate's
    /// errors only.
    #[arg(required = true)]
    pub logs: Vec<PathBuf>,
    /// Grains of the runs' rings: the most rows a step can update (the
    /// estimator's cap), e.g. 947175 for cases/paper-d400.toml.
    #[arg(long)]
    pub grains: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// One update of a log.
struct Line {
    wall_s: f64,
    step: u64,
    total: u64,
    logged_left_s: f64,
    /// Row updates so far; `None` in logs written before they were logged.
    rows: Option<u64>,
    /// Seconds of row work so far; NaN in logs written before it was logged
    /// (the estimator then takes all of the wall time as row work).
    row_s: f64,
}

fn read_log(path: &std::path::Path) -> Result<Vec<Line>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut lines: Vec<Line> = text
        .lines()
        .filter_map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            if f.len() < 6 {
                return None;
            }
            Some(Line {
                wall_s: f[0].parse().ok()?,
                step: f[1].parse().ok()?,
                total: f[2].parse().ok()?,
                logged_left_s: f[4].parse().ok()?,
                rows: match f.get(6) {
                    Some(r) => Some(r.parse().ok()?),
                    None => None,
                },
                row_s: match f.get(7) {
                    Some(r) => r.parse().ok()?,
                    None => f64::NAN,
                },
            })
        })
        .collect();
    // A last line cut short by a kill mid-write may have lost its last columns.
    if let [first, .., last] = &lines[..] {
        if (first.rows.is_some() && last.rows.is_none())
            || (first.row_s.is_finite() && !last.row_s.is_finite())
        {
            lines.pop();
        }
    }
    if lines.len() < 8 {
        return Err(Error::Invalid(format!(
            "{}: {} complete lines (6 to 8 fields); a run with SHOCKJET_PROGRESS_LOG writes \
             one per update of its estimate",
            path.display(),
            lines.len()
        )));
    }
    Ok(lines)
}

/// The fractions of the steps at which the errors are taken.
const AT: [f64; 4] = [0.10, 0.25, 0.50, 0.75];

pub fn run(a: &BenchEtaArgs) -> Result<()> {
    if a.grains == 0 {
        return Err(Error::Invalid("--grains must be an integer >= 1".into()));
    }
    let mut out = Vec::new();
    for path in &a.logs {
        let lines = read_log(path)?;
        let (first, last) = (&lines[0], &lines[lines.len() - 1]);
        // The replayed run ends where the log does.
        let replay = lines.iter().all(|l| l.rows.is_some());
        let point = |l: &Line| Point {
            step: l.step,
            wall_s: l.wall_s - first.wall_s,
            rows: l.rows.unwrap_or(0),
            row_s: l.row_s,
        };
        let mut eta = Eta::new(point(first), last.step, a.grains);
        let complete = last.step == last.total;
        let mut replayed = Vec::new();
        let mut logged = Vec::new();
        let mut next = 0;
        for l in &lines[1..] {
            eta.record(point(l));
            while next < AT.len() && l.step as f64 >= AT[next] * last.step as f64 {
                let actual = last.wall_s - l.wall_s;
                if replay {
                    let left = eta.seconds_left().unwrap_or(f64::NAN);
                    replayed.push((left - actual) / actual);
                }
                if complete {
                    logged.push((l.logged_left_s - actual) / actual);
                }
                next += 1;
            }
        }
        out.push(serde_json::json!({
            "log": path.display().to_string(),
            "steps": last.step,
            "total_steps": last.total,
            "wall_s": last.wall_s,
            "at_fraction_of_steps": AT,
            "error_replayed": if replay { serde_json::json!(replayed) } else { serde_json::Value::Null },
            "error_logged": if complete { serde_json::json!(logged) } else { serde_json::Value::Null },
        }));
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&out).expect("json"));
        return Ok(());
    }
    let pct = |v: &serde_json::Value| -> String {
        v.as_array()
            .into_iter()
            .flatten()
            .map(|e| format!("{:+.0} %", e.as_f64().unwrap_or(f64::NAN) * 100.0))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!("error of the time left at 10 / 25 / 50 / 75 % of the steps:");
    for o in &out {
        println!(
            "{}: {} of {} steps in {:.0} s\n  this build's estimator: {}\n  as the run logged it: {}",
            o["log"].as_str().unwrap_or_default(),
            o["steps"],
            o["total_steps"],
            o["wall_s"].as_f64().unwrap_or(f64::NAN),
            if o["error_replayed"].is_null() {
                "– (the log has no row updates)".to_string()
            } else {
                pct(&o["error_replayed"])
            },
            if o["error_logged"].is_null() {
                "– (the log stops before the planned end)".to_string()
            } else {
                pct(&o["error_logged"])
            },
        );
    }
    Ok(())
}
