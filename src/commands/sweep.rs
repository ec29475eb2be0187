//! `shockjet sweep SWEEP.toml --out DIR [--jobs J] [--shard I/N]` and
//! `shockjet sweep --collect DIR... [--out DIR]`: run a sweep file's members
//! (see [`crate::study`]) and write the results table, statistics and plots.

use std::path::PathBuf;

use crate::study::execute::{run_sweep, SweepOptions};
use crate::study::spec::Sweep;
use crate::study::{report, table};
use crate::{Error, Result};

#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// Sweep file (TOML): a base case, fixed overrides and axes.
    #[arg(required_unless_present = "collect", conflicts_with = "collect")]
    pub sweep: Option<PathBuf>,
    /// Output folder (default: out/sweeps/<sweep name>); with --collect, where
    /// the merged table goes (default: the first collected folder).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Run only part I of N (1 ≤ I ≤ N): the members with index ≡ I − 1
    /// (mod N), e.g. `--shard $SLURM_ARRAY_TASK_ID/8` with `--array=1-8`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Merge the shard tables (results-shard-*.json) in these folders into
    /// one table, with its statistics and plots.
    #[arg(long, num_args = 1.., value_name = "DIR")]
    pub collect: Vec<PathBuf>,
    /// Members run at once (each with --threads workers; default threads:
    /// the cores divided among the jobs).
    #[arg(long, default_value_t = 1, value_name = "J")]
    pub jobs: usize,
    /// Run again the members that failed before (completed ones are always skipped).
    #[arg(long)]
    pub retry_failed: bool,
    /// Members write a checkpoint every TAU (scaled time); a member stopped
    /// before it finished (killed, a batch time limit) then continues from
    /// its checkpoint when the sweep is run again.
    #[arg(long, value_name = "TAU")]
    pub checkpoint_every: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// `I/N` with 1 ≤ I ≤ N.
pub fn parse_shard(text: &str) -> Result<[usize; 2]> {
    let bad = || {
        Error::Invalid(format!(
            "--shard {text:?}: expected I/N with whole numbers 1 <= I <= N (e.g. 2/4)"
        ))
    };
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let i: usize = i.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if i == 0 || n == 0 || i > n {
        return Err(bad());
    }
    Ok([i, n])
}

/// Worker threads per member: `--threads`, else the cores divided among the jobs.
pub fn threads_per_member(threads: Option<usize>, jobs: usize) -> usize {
    threads.unwrap_or_else(|| {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        (cores / jobs.max(1)).max(1)
    })
}

pub fn run(args: &SweepArgs, threads: Option<usize>) -> Result<()> {
    if !args.collect.is_empty() {
        return collect(args);
    }
    let path = args
        .sweep
        .as_ref()
        .expect("clap requires SWEEP without --collect");
    let sweep = Sweep::from_path(path)?;
    let shard = args.shard.as_deref().map(parse_shard).transpose()?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/sweeps").join(&sweep.name));
    let opts = SweepOptions {
        out: out.clone(),
        jobs: args.jobs,
        threads: threads_per_member(threads, args.jobs),
        shard,
        retry_failed: args.retry_failed,
        checkpoint_every_tau: args
            .checkpoint_every
            .map(crate::run::checkpoint::check_interval)
            .transpose()?,
        progress: !args.quiet,
    };
    let mut report = run_sweep(&sweep, &opts)?;
    if shard.is_none() {
        // The statistics and plots are part of the study layer's cost.
        let t = std::time::Instant::now();
        report::write(&sweep, &report.table, &out)?;
        let extra = t.elapsed().as_secs_f64();
        report.overhead_seconds += extra;
        report.wall_time_s += extra;
        report.overhead_fraction = report.overhead_seconds / report.wall_time_s;
    }
    let name = match shard {
        None => "sweep.json".to_string(),
        Some([i, n]) => format!("sweep-shard-{i}-of-{n}.json"),
    };
    crate::output::summary::write_json(&out.join(name), &report)?;
    println!(
        "{}",
        serde_json::to_string_pretty(&report)
            .map_err(|e| Error::Run(format!("report serialisation: {e}")))?
    );
    eprintln!(
        "sweep {}: {} ran, {} skipped, {} failed; table in {}",
        sweep.name,
        report.ran,
        report.skipped,
        report.failed,
        out.join(table::file_name(shard, "csv")).display()
    );
    if report.interrupted {
        return Err(Error::Interrupted(format!(
            "the sweep stopped; run the same command again to finish it ({})",
            out.display()
        )));
    }
    Ok(())
}

fn collect(args: &SweepArgs) -> Result<()> {
    let out = args.out.clone().unwrap_or_else(|| args.collect[0].clone());
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    let merged = table::collect(&args.collect, &out)?;
    let sweep = Sweep::from_saved(&args.collect[0])?;
    if sweep.fingerprint() != merged.fingerprint {
        return Err(Error::Invalid(format!(
            "--collect: {}/sweep.toml and base.toml describe another sweep than its tables \
             (fingerprint {} against {})",
            args.collect[0].display(),
            sweep.fingerprint(),
            merged.fingerprint
        )));
    }
    merged.write(&out)?;
    report::write(&sweep, &merged, &out)?;
    eprintln!(
        "collected {} members of sweep {} into {}",
        merged.rows.len(),
        merged.sweep,
        out.join("results.csv").display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_bad_ones_are_refused() {
        assert_eq!(parse_shard("2/4").unwrap(), [2, 4]);
        for bad in ["0/4", "5/4", "x/2", "3", "1/0"] {
            let e = parse_shard(bad).unwrap_err().to_string();
            assert!(e.contains("--shard"), "{e}");
        }
    }
}
