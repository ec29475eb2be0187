//! `shockjet run CASE.toml [--out DIR] [--loading force|coupled] [--set key=value]...`

use std::path::PathBuf;

use crate::case::Case;
use crate::run::{run_case, RunOptions};

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Case file (TOML).
    pub case: PathBuf,
    /// Output directory (default: out/<case name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override `loading.mode` ("force" or "coupled").
    #[arg(long, value_name = "MODE")]
    pub loading: Option<String>,
    /// Override any case value: `--set key.path=value` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Print the summary as one JSON object on stdout.
pub fn print_summary(summary: &crate::run::Summary) -> crate::Result<()> {
    let text = serde_json::to_string_pretty(summary)
        .map_err(|e| crate::Error::Run(format!("summary serialisation: {e}")))?;
    println!("{text}");
    Ok(())
}

pub fn run(args: &RunArgs) -> crate::Result<()> {
    let mut sets = args.set.clone();
    if let Some(mode) = &args.loading {
        sets.push(format!("loading.mode={mode}"));
    }
    let case = Case::from_path(&args.case, &sets)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&case.name));
    let opts = RunOptions::new(out, !args.quiet);
    if case.geometry.kind == crate::case::SceneKind::Curtain {
        let report = crate::run::curtain::run_curtain(&case, &opts)?;
        let text = serde_json::to_string_pretty(&report.summary)
            .map_err(|e| crate::Error::Run(format!("summary serialisation: {e}")))?;
        println!("{text}");
        eprintln!("outputs in {}", report.out_dir.display());
        return report.interrupted_error();
    }
    let report = run_case(&case, &opts)?;
    print_summary(&report.summary)?;
    eprintln!("outputs in {}", report.out_dir.display());
    report.interrupted_error()
}
