//! Command-line interface (clap). Each subcommand's arguments live beside its
//! implementation in [`crate::commands`]; this file only wires them together.

use clap::{Parser, Subcommand};

use crate::commands;

#[derive(Debug, Parser)]
#[command(
    name = "shockjet",
    version,
    about = "Coupled CFD-DEM simulation of shock-induced particle jetting"
)]
pub struct Cli {
    /// Worker threads for the rayon pool (default: all cores). Results are
    /// bitwise identical for any value.
    #[arg(long, global = true, value_name = "N")]
    pub threads: Option<usize>,

    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Binary impact (sphere-sphere or sphere-wall); prints one JSON object.
    Collide(commands::collide::CollideArgs),
    /// Two runs side by side (fronts, kink, jets, impulse, χ of ΔR̂_in) and the
    /// verdict on "hydrodynamics play a minor role"; writes compare.json and plots.
    Compare(commands::compare::CompareArgs),
    /// Zero-shift correlation matrix of ΔR̂_in(θ) between runs (paper Table 1).
    Correlate(commands::correlate::CorrelateArgs),
    /// Throughput benchmarks (DEM particle-steps/s, gas cell-updates/s).
    #[command(subcommand)]
    Bench(commands::bench::BenchCommand),
    /// Generate (and relax) a case's ring packing and save it to HDF5.
    Pack(commands::pack::PackArgs),
    /// Run a case end to end: HDF5, summary.json, plots.
    Run(commands::run::RunArgs),
    /// Error against cost of one setting (stiffness, dt, grid, subcycles)
    /// over a ladder of values.
    Study(commands::study::StudyArgs),
    /// Run a sweep file's members (axes of any case keys; shards, parallel
    /// members, skip what is done) and write the results table and plots.
    Sweep(commands::sweep::SweepArgs),
    /// Planar 1D Riemann problem, written as CSV.
    Riemann(commands::riemann::RiemannArgs),
    /// Verification suites against exact answers.
    #[command(subcommand)]
    Verify(commands::verify::VerifyCommand),
}

impl Cli {
    /// The rayon pool of `--threads` workers (default: one per core); refuse 0
    /// threads with a clear message.
    pub fn thread_pool(&self) -> crate::Result<rayon::ThreadPool> {
        if self.threads == Some(0) {
            return Err(crate::Error::Invalid(
                "--threads must be an integer >= 1".into(),
            ));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(self.threads.unwrap_or(0))
            .build()
            .map_err(|e| crate::Error::Invalid(format!("--threads: {e}")))
    }
}

/// Dispatch a parsed command line. The command runs on a worker of its pool,
/// not on the calling thread: a time step's parallel loops are then started by
/// a worker, and the caller is not put to sleep and woken again at every one of
/// them (thousands of steps per second in a bench).
pub fn dispatch(cli: Cli) -> crate::Result<()> {
    let pool = cli.thread_pool()?;
    let threads = cli.threads;
    pool.install(move || run_command(cli.command, threads))
}

fn run_command(command: Option<Command>, threads: Option<usize>) -> crate::Result<()> {
    match command {
        None => commands::default::run(),
        Some(Command::Collide(a)) => commands::collide::run(&a),
        Some(Command::Compare(a)) => commands::compare::run(&a),
        Some(Command::Correlate(a)) => commands::correlate::run(&a),
        Some(Command::Bench(b)) => commands::bench::run(&b),
        Some(Command::Pack(a)) => commands::pack::run(&a),
        Some(Command::Run(a)) => commands::run::run(&a),
        Some(Command::Riemann(a)) => commands::riemann::run(&a),
        // Members run on their own pools of `threads` workers each.
        Some(Command::Study(a)) => commands::study::run(&a, threads),
        Some(Command::Sweep(a)) => commands::sweep::run(&a, threads),
        Some(Command::Verify(v)) => commands::verify::run(&v),
    }
}
