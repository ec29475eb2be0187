//! `shockjet bench eta LOG... --grains N`: how right the progress bar's
//! estimate of the time left is, on runs that were logged.
//!
//! A run with `SHOCKJET_PROGRESS_LOG=FILE` writes one line per update of the
//! estimate (`run::progress`: wall s, step, total steps, τ, the estimate, indicatif's,
//! the row updates so far). This replays each log's points through this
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

use crate::run::progress::Eta;
use crate::{Error, Result};

#[derive(Debug, Clone, clap::Args)]
pub struct BenchEtaArgs {
    /// Progress logs (`SHOCKJET_PROGRESS_LOG`) of runs, with the row-update
    /// column (written since the estimator models awake rows).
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
    rows: u64,
}

fn read_log(path: &std::path::Path) -> Result<Vec<Line>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let lines: Vec<Line> = text
        .lines()
        .filter_map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            if f.len() < 7 {
                return None;
            }
            Some(Line {
                wall_s: f[0].parse().ok()?,
                step: f[1].parse().ok()?,
                total: f[2].parse().ok()?,
                logged_left_s: f[4].parse().ok()?,
                rows: f[6].parse().ok()?,
            })
        })
        .collect();
    if lines.len() < 8 {
        return Err(Error::Invalid(format!(
            "{}: {} complete lines with the row-update column (7 fields); a log of a run \
             with SHOCKJET_PROGRESS_LOG of this version has one per update",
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
        let mut eta = Eta::new(first.step, last.step, a.grains, first.rows);
        let complete = last.step == last.total;
        let mut replayed = Vec::new();
        let mut logged = Vec::new();
        let mut next = 0;
        for l in &lines[1..] {
            eta.record(l.step, l.wall_s - first.wall_s, l.rows);
            while next < AT.len() && l.step as f64 >= AT[next] * last.step as f64 {
                let actual = last.wall_s - l.wall_s;
                let left = eta.seconds_left().unwrap_or(f64::NAN);
                replayed.push((left - actual) / actual);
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
            "error_replayed": replayed,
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
            pct(&o["error_replayed"]),
            if o["error_logged"].is_null() {
                "– (the log stops before the planned end)".to_string()
            } else {
                pct(&o["error_logged"])
            },
        );
    }
    Ok(())
}
