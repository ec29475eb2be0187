//! `shockjet run CASE.toml [--out DIR] [--loading force|coupled] [--set key=value]...
//! [--checkpoint-every TAU]` and `shockjet run --resume DIR [CASE.toml] [--set ...]`

use std::path::PathBuf;

use crate::case::Case;
use crate::run::checkpoint::Checkpoint;
use crate::run::{resume_run, run_case, RunOptions};
use crate::{Error, Result};

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Case file (TOML); optional with --resume (the checkpoint holds its case).
    #[arg(required_unless_present = "resume")]
    pub case: Option<PathBuf>,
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
    /// Write the whole run state to DIR/checkpoint.bin every TAU of scaled
    /// time (at samples; overrides output.checkpoint_interval_tau). A run
    /// killed at any moment loses at most one interval: see --resume.
    #[arg(long, value_name = "TAU")]
    pub checkpoint_every: Option<f64>,
    /// Continue the stopped run in DIR from its checkpoint, to the same
    /// outputs as a run never stopped. A CASE and --set given with it must
    /// give the checkpoint's case.
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// For tests: stop like a kill right after N checkpoints.
    #[arg(long, value_name = "N", hide = true)]
    pub stop_after_checkpoints: Option<u64>,
}

/// Print the summary as one JSON object on stdout.
pub fn print_summary(summary: &crate::run::Summary) -> Result<()> {
    let text = serde_json::to_string_pretty(summary)
        .map_err(|e| Error::Run(format!("summary serialisation: {e}")))?;
    println!("{text}");
    Ok(())
}

/// The options of the run beyond the case.
fn options(args: &RunArgs, out: PathBuf) -> RunOptions {
    let mut opts = RunOptions::new(out, !args.quiet);
    opts.checkpoint_every_tau = args.checkpoint_every;
    opts.stop_after_checkpoints = args.stop_after_checkpoints;
    opts
}

pub fn run(args: &RunArgs) -> Result<()> {
    let mut sets = args.set.clone();
    if let Some(mode) = &args.loading {
        sets.push(format!("loading.mode={mode}"));
    }
    if let Some(dir) = &args.resume {
        return resume(args, dir, &sets);
    }
    let Some(path) = &args.case else {
        return Err(Error::Invalid(
            "run: give a CASE file, or --resume DIR".into(),
        ));
    };
    let case = Case::from_path(path, &sets)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&case.name));
    let opts = options(args, out);
    if case.geometry.kind == crate::case::SceneKind::Curtain {
        if opts.checkpoint_every_tau.is_some() {
            return Err(Error::Invalid(
                "--checkpoint-every: only ring runs (geometry.kind = \"ring\") are \
                 checkpointed"
                    .into(),
            ));
        }
        let report = crate::run::curtain::run_curtain(&case, &opts)?;
        let text = serde_json::to_string_pretty(&report.summary)
            .map_err(|e| Error::Run(format!("summary serialisation: {e}")))?;
        println!("{text}");
        eprintln!("outputs in {}", report.out_dir.display());
        return report.interrupted_error();
    }
    let report = run_case(&case, &opts)?;
    print_summary(&report.summary)?;
    eprintln!("outputs in {}", report.out_dir.display());
    report.interrupted_error()
}

/// `--resume DIR`: the case from the checkpoint, or the CASE and --set
/// given, which must resolve to the same text.
fn resume(args: &RunArgs, dir: &std::path::Path, sets: &[String]) -> Result<()> {
    if let Some(out) = &args.out {
        if out != dir {
            return Err(Error::Invalid(format!(
                "--out {} with --resume {}: a resumed run writes to the directory it \
                 continues (leave --out out)",
                out.display(),
                dir.display()
            )));
        }
    }
    let checkpoint = Checkpoint::read(dir)?;
    let case = match &args.case {
        Some(path) => Case::from_path(path, sets)?,
        None => {
            let origin = format!("case text of {}", checkpoint.path.display());
            let mut case = Case::from_toml_str(&checkpoint.state.case_text, &origin, sets)?;
            if sets.is_empty() {
                // The text as the run recorded it (it is already resolved).
                case.source_text = checkpoint.state.case_text.clone();
            }
            case
        }
    };
    let report = resume_run(&case, checkpoint, &options(args, dir.to_path_buf()))?;
    print_summary(&report.summary)?;
    eprintln!("outputs in {}", report.out_dir.display());
    report.interrupted_error()
}
