//! `shockjet bench dem|gas|ring|eta`: throughput benchmarks (the benchmark ring, the gas
//! blast, a case's loaded ring), the benchmark ring's files, and the accuracy of
//! the progress bar's estimate of the time left on logged runs.

use clap::Subcommand;

pub mod dem;
pub mod eta;
pub mod gas;
pub mod loaded;
pub mod ring;

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// DEM particle-steps per second on the benchmark ring or a packing file.
    Dem(dem::BenchDemArgs),
    /// Gas cell-updates per second on the polar cylindrical blast.
    Gas(gas::BenchGasArgs),
    /// Particle-steps per second of a case's loaded ring (`bench ring CASE --steps N`),
    /// or write the benchmark ring of `bench dem` as `x y r` and `vx vy` files (`--out DIR`).
    Ring(ring::BenchRingArgs),
    /// The progress bar's estimate of the time left against the time runs
    /// really took: replays progress logs (`SHOCKJET_PROGRESS_LOG`).
    Eta(eta::BenchEtaArgs),
}

pub fn run(cmd: &BenchCommand) -> crate::Result<()> {
    match cmd {
        BenchCommand::Dem(a) => dem::run(a),
        BenchCommand::Gas(a) => gas::run(a),
        BenchCommand::Ring(a) => ring::run(a),
        BenchCommand::Eta(a) => eta::run(a),
    }
}
