//! `shockjet bench dem|gas|ring`: throughput benchmarks (the benchmark ring, the gas
//! blast, a case's loaded ring) and the benchmark ring's files.

use clap::Subcommand;

pub mod dem;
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
}

pub fn run(cmd: &BenchCommand) -> crate::Result<()> {
    match cmd {
        BenchCommand::Dem(a) => dem::run(a),
        BenchCommand::Gas(a) => gas::run(a),
        BenchCommand::Ring(a) => ring::run(a),
    }
}
