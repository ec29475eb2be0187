//! `shockjet bench ring`: either time a case's loaded ring (`bench ring CASE
//! --steps N`, [`super::loaded`]) or write the benchmark ring of `bench dem`
//! to files (`bench ring --out DIR`).
//!
//! The ring is generated, not shipped: [`dem::packing::lattice_ring`] of
//! [`LatticeRingSpec::benchmark`] (hexagonal lattice of spacing 50 µm, centres
//! 10–14 mm from the origin, radii 20–25 µm, Gaussian velocities σ = 1 m/s per
//! component, 139 386 grains). `bench dem` without `--packing` steps the same
//! ring; the files serve a peer code (`cases/peer/lammps/compare.py`) or a
//! variant with another `--seed`.

use std::path::PathBuf;

use dem::packing::{lattice_ring, LatticeRing, LatticeRingSpec, BENCH_RING_SEED};

use crate::commands::collide::dem_error;

/// File stem of the written ring: `<stem>.xyr` and `<stem>.vel`.
pub const RING_STEM: &str = "ring_d400_w80";

#[derive(Debug, Clone, clap::Args)]
pub struct BenchRingArgs {
    /// Case file (TOML) whose ring to time under its load: its packing, its
    /// loading mode and its load (particle-steps/s over `--steps`).
    #[arg(conflicts_with_all = ["out", "seed"], required_unless_present = "out")]
    pub case: Option<PathBuf>,
    /// Timed DEM steps of the loaded ring, in [1, 10000000] (with CASE).
    #[arg(long, requires = "case", allow_negative_numbers = true)]
    pub steps: Option<u64>,
    /// Warm-up DEM steps before timing, in [0, 10000000] (with CASE).
    #[arg(
        long,
        default_value_t = 200,
        requires = "case",
        allow_negative_numbers = true
    )]
    pub warmup: u64,
    /// Override a case value, `key.path=value` (repeatable; with CASE).
    #[arg(long = "set", value_name = "KEY=VALUE", requires = "case")]
    pub set: Vec<String>,
    /// Print one JSON object instead of text (with CASE).
    #[arg(long, requires = "case")]
    pub json: bool,
    /// Folder to write `ring_d400_w80.xyr` (`x y r`, m) and `ring_d400_w80.vel`
    /// (`vx vy`, m/s) of the benchmark ring into; created if missing.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Seed of the benchmark ring's radii and velocities (the lattice has no
    /// randomness; with --out).
    #[arg(long, default_value_t = BENCH_RING_SEED)]
    pub seed: u64,
}

/// The benchmark ring of `seed`.
pub fn benchmark_ring(seed: u64) -> crate::Result<LatticeRing> {
    lattice_ring(&LatticeRingSpec::benchmark(seed)).map_err(dem_error)
}

pub fn run(a: &BenchRingArgs) -> crate::Result<()> {
    match (&a.case, &a.out) {
        (Some(case), _) => {
            let steps = a.steps.ok_or_else(|| {
                crate::Error::Invalid(
                    "bench ring CASE: --steps N (timed steps, in [1, 10000000]) is required".into(),
                )
            })?;
            super::loaded::run(&super::loaded::LoadedBench {
                case,
                sets: &a.set,
                steps,
                warmup: a.warmup,
                json: a.json,
            })
        }
        (None, Some(out)) => write_benchmark_ring(out, a.seed),
        (None, None) => Err(crate::Error::Invalid(
            "bench ring: give a CASE to time (with --steps N) or --out DIR to write the \
             benchmark ring"
                .into(),
        )),
    }
}

/// Write the benchmark ring of `seed` into folder `out`.
fn write_benchmark_ring(out: &std::path::Path, seed: u64) -> crate::Result<()> {
    let spec = LatticeRingSpec::benchmark(seed);
    let ring = benchmark_ring(seed)?;
    std::fs::create_dir_all(out).map_err(|source| crate::Error::Io {
        path: out.to_path_buf(),
        source,
    })?;
    let n = ring.position.len();
    let about = format!(
        "shockjet bench ring --seed {}: {n} grains on a hexagonal lattice of spacing {:e} m,\n\
         centres {:e} to {:e} m from the origin, radii uniform in [{:e}, {:e}] m",
        seed,
        spec.spacing,
        spec.inner_radius(),
        spec.outer_radius(),
        spec.radius_min,
        spec.radius_max
    );
    let xyr = out.join(format!("{RING_STEM}.xyr"));
    let vel = out.join(format!("{RING_STEM}.vel"));
    dem::io::write_xyr(
        &xyr,
        &format!("x y r (m)\n{about}"),
        &ring.position,
        &ring.radius,
    )
    .map_err(dem_error)?;
    dem::io::write_velocities(
        &vel,
        &format!(
            "vx vy (m/s)\nGaussian components, standard deviation {} m/s, drawn after the radii\n{about}",
            spec.velocity_sigma
        ),
        &ring.velocity,
    )
    .map_err(dem_error)?;
    let grain_area: f64 = ring
        .radius
        .iter()
        .map(|r| std::f64::consts::PI * r * r)
        .sum();
    let annulus =
        std::f64::consts::PI * ((spec.outer_radius()).powi(2) - (spec.inner_radius()).powi(2));
    println!(
        "{n} grains, area fraction {:.4} of the annulus {:e}–{:e} m",
        grain_area / annulus,
        spec.inner_radius(),
        spec.outer_radius()
    );
    println!("{}\n{}", xyr.display(), vel.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_ring_is_the_ring_bench_dem_steps() {
        let dir = std::env::temp_dir().join(format!("shockjet-bench-ring-{}", std::process::id()));
        write_benchmark_ring(&dir, BENCH_RING_SEED).unwrap();
        let ring = benchmark_ring(BENCH_RING_SEED).unwrap();
        let p = dem::io::read_xyr(dir.join(format!("{RING_STEM}.xyr"))).unwrap();
        let v = dem::io::read_velocities(dir.join(format!("{RING_STEM}.vel"))).unwrap();
        // Bitwise: the files give `bench dem --packing --velocities` the same start.
        assert_eq!(p.position, ring.position);
        assert_eq!(p.radius, ring.radius);
        assert_eq!(v, ring.velocity);
        // A velocity file that does not fit the ring is refused by name.
        let short = dir.join("short.vel");
        dem::io::write_velocities(&short, "", &v[..10]).unwrap();
        use clap::Parser;
        let cli = crate::cli::Cli::try_parse_from([
            "shockjet",
            "bench",
            "dem",
            "--steps",
            "1",
            "--velocities",
            short.to_str().unwrap(),
        ])
        .unwrap();
        let Some(crate::cli::Command::Bench(crate::commands::bench::BenchCommand::Dem(args))) =
            cli.command
        else {
            panic!("not bench dem: {cli:?}");
        };
        let e = crate::commands::bench::dem::run(&args)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--velocities") && e.contains("benchmark ring"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
