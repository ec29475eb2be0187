//! `shockjet study KIND CASE --out DIR [--values a,b,c]`: one setting at a
//! ladder of values, errors against the most accurate rung, against cost
//! (see [`crate::study::ladder`]).

use std::path::PathBuf;

use serde_json::Value;

use crate::study::execute::SweepOptions;
use crate::study::ladder::{run_study, StudyKind, ERRORS};
use crate::study::report::fmt_number;
use crate::Result;

#[derive(Debug, clap::Args)]
pub struct StudyArgs {
    /// What to vary: stiffness (κ), dt (time-step fraction), grid (gas cells
    /// per grain), subcycles (DEM steps per gas step).
    #[arg(value_enum)]
    pub kind: StudyKind,
    /// Case file (TOML).
    pub case: PathBuf,
    /// Output folder (default: out/studies/<kind>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The ladder (comma-separated; default: the kind's ladder). The smallest
    /// value is the most accurate and is the reference.
    #[arg(long, value_delimiter = ',', value_name = "V,V,...")]
    pub values: Option<Vec<f64>>,
    /// Override any case value: `--set key.path=value` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Rungs run at once.
    #[arg(long, default_value_t = 1, value_name = "J")]
    pub jobs: usize,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(args: &StudyArgs, threads: Option<usize>) -> Result<()> {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/studies").join(args.kind.name()));
    let opts = SweepOptions {
        out: out.clone(),
        jobs: args.jobs,
        threads: super::sweep::threads_per_member(threads, args.jobs),
        shard: None,
        retry_failed: false,
        checkpoint_every_tau: None,
        progress: !args.quiet,
    };
    let study = run_study(args.kind, &args.case, &args.set, args.values.clone(), &opts)?;
    let (key, _) = args.kind.key_and_ladder();
    let mut cols = vec![key, "wall_time_s", "particle_steps"];
    cols.extend(ERRORS.iter().map(|e| e.0));
    println!("{}", cols.join("\t"));
    for r in &study.rows {
        let line: Vec<String> = cols
            .iter()
            .map(|c| match r.get(*c) {
                Some(Value::Number(n)) => fmt_number(n.as_f64().unwrap_or(f64::NAN)),
                Some(Value::Null) | None => "-".into(),
                Some(v) => v.to_string(),
            })
            .collect();
        println!("{}", line.join("\t"));
    }
    eprintln!("study table in {}", out.join("study.csv").display());
    Ok(())
}
