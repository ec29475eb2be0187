//! `shockjet bench ring CASE --steps N`: particle-steps per second of a
//! case's ring *under its load*, as `shockjet run` steps it: the case's
//! packing (generated and relaxed, or `packing.file`), its DEM system and its
//! loading mode (the cusp loading of the force mode, or the gas coupling),
//! with the load applied from t = 0. Unlike `bench dem` (a free-standing
//! lattice with random velocities) the contacts, the exposure updates and the
//! loading hook are those of a real run. No diagnostics or output files:
//! what is timed is `LoadingMode::advance`, the run loop's stepping.
//!
//! Warm-up steps first (the ring starts at rest: the first steps set the
//! contact network moving), then N timed steps, then one synchronisation
//! (not timed). The cost split is the DEM system's own stage timers:
//! neighbour checks/builds and the fused force + integration passes
//! (`dem_seconds`), the external-force hook (the loading's forces), and the
//! rest of the wall time (the mode's own work between DEM steps: gas steps
//! and transfers in the gas modes, bookkeeping in the force mode).

use std::path::Path;
use std::time::Instant;

use crate::case::Case;
use crate::run::setup;

/// Most timed or warm-up steps (a benchmark, not a run).
pub const MAX_STEPS: u64 = 10_000_000;

/// What `bench ring CASE` was asked for.
#[derive(Debug, Clone)]
pub struct LoadedBench<'a> {
    pub case: &'a Path,
    pub sets: &'a [String],
    pub steps: u64,
    pub warmup: u64,
    pub json: bool,
}

/// The timed stepping of one loaded ring, SI units.
#[derive(Debug, Clone, serde::Serialize)]
pub struct LoadedBenchReport {
    pub case: String,
    pub loading: &'static str,
    pub particles: usize,
    pub steps: u64,
    pub warmup_steps: u64,
    /// DEM time step (s).
    pub dt: f64,
    /// Scaled time τ = t/(w/D) at the start and the end of the timed steps
    /// (the case's D; `scaling.sound_speed = "measured"` uses the default
    /// 300 m/s): the stage of the run that was timed. Past the case's
    /// `time.end_tau` the ring has flown apart and the rate is not a run's.
    pub tau_start: f64,
    pub tau_end: f64,
    pub threads: usize,
    /// Grains × timed steps / wall time of the timed steps (1/s).
    pub particle_steps_per_second: f64,
    /// Wall time of the timed steps (s) and its split.
    pub wall_seconds: f64,
    /// Neighbour checks/builds + force and integration passes (s).
    pub dem_seconds: f64,
    pub neighbour_seconds: f64,
    pub force_integrate_seconds: f64,
    /// The loading's force hook inside the DEM steps (s).
    pub loading_hook_seconds: f64,
    /// Wall time outside the DEM stages (s): the mode's work between steps.
    pub other_seconds: f64,
    pub neighbour_builds: u64,
    /// Set-up before the warm-up: packing (generation + relaxation or file),
    /// system and loading (s), not part of the rate.
    pub setup_seconds: f64,
    pub contacts_per_particle: f64,
    /// Work done by the load up to the end (J): shows the load was applied.
    pub loading_work_j: f64,
}

fn check_steps(flag: &str, n: u64, min: u64) -> crate::Result<()> {
    if !(min..=MAX_STEPS).contains(&n) {
        return Err(crate::Error::Invalid(format!(
            "--{flag} {n}: allowed range [{min}, {MAX_STEPS}]"
        )));
    }
    Ok(())
}

/// Advance by exactly `steps` DEM steps (the mode may take several per call).
fn advance(
    loading: &mut coupling::LoadingMode,
    system: &mut dem::System,
    steps: u64,
) -> crate::Result<()> {
    let mut done = 0;
    while done < steps {
        done += loading
            .advance(system, steps - done)
            .map_err(|e| crate::Error::Run(e.to_string()))?;
    }
    Ok(())
}

/// Time the loaded ring of `b.case`.
pub fn measure(b: &LoadedBench<'_>) -> crate::Result<LoadedBenchReport> {
    check_steps("steps", b.steps, 1)?;
    check_steps("warmup", b.warmup, 0)?;
    let case = Case::from_path(b.case, b.sets)?;
    setup::require_ring(&case)?;
    let t_setup = Instant::now();
    let packing = setup::packing_for(&case)?;
    let mut system = setup::build_system(&case, &packing)?;
    let mut loading = setup::build_loading(&case, &system)?;
    let setup_seconds = t_setup.elapsed().as_secs_f64();
    let t_star = setup::Ring::of(&case).width() / setup::Scale::of(&case).sound_speed;
    advance(&mut loading, &mut system, b.warmup)?;
    let tau_start = system.time() / t_star;
    system.reset_timings();
    let t0 = Instant::now();
    advance(&mut loading, &mut system, b.steps)?;
    let wall = t0.elapsed().as_secs_f64();
    let timings = system.timings();
    loading
        .synchronize(&mut system)
        .map_err(|e| crate::Error::Run(e.to_string()))?;
    let n = system.particles().len();
    let dem_seconds = timings.neighbour + timings.force_integrate;
    Ok(LoadedBenchReport {
        case: case.name.clone(),
        loading: loading.name(),
        particles: n,
        steps: b.steps,
        warmup_steps: b.warmup,
        dt: system.dt(),
        tau_start,
        tau_end: system.time() / t_star,
        threads: rayon::current_num_threads(),
        particle_steps_per_second: n as f64 * b.steps as f64 / wall,
        wall_seconds: wall,
        dem_seconds,
        neighbour_seconds: timings.neighbour,
        force_integrate_seconds: timings.force_integrate,
        loading_hook_seconds: timings.external,
        other_seconds: (wall - dem_seconds - timings.external).max(0.0),
        neighbour_builds: timings.builds,
        setup_seconds,
        contacts_per_particle: system.contacts_per_particle(),
        loading_work_j: loading.work(),
    })
}

pub fn run(b: &LoadedBench<'_>) -> crate::Result<()> {
    let r = measure(b)?;
    if b.json {
        let text = serde_json::to_string(&r)
            .map_err(|e| crate::Error::Run(format!("bench ring report: {e}")))?;
        println!("{text}");
        return Ok(());
    }
    let pct = |t: f64| 100.0 * t / r.wall_seconds;
    println!(
        "bench ring {}: {} grains, {} loading, {} timed steps after {} warm-up (τ {:.2}–{:.2}), dt = {:.4e} s, {} threads",
        r.case, r.particles, r.loading, r.steps, r.warmup_steps, r.tau_start, r.tau_end, r.dt, r.threads
    );
    println!(
        "  particle-steps/s        {:.4e}",
        r.particle_steps_per_second
    );
    println!("  wall time               {:.3} s", r.wall_seconds);
    println!(
        "  DEM (neighbour + force) {:.3} s ({:.1} %), {} builds",
        r.dem_seconds,
        pct(r.dem_seconds),
        r.neighbour_builds
    );
    println!(
        "  loading hook            {:.3} s ({:.1} %)",
        r.loading_hook_seconds,
        pct(r.loading_hook_seconds)
    );
    println!(
        "  other                   {:.3} s ({:.1} %)",
        r.other_seconds,
        pct(r.other_seconds)
    );
    println!("  set-up (not timed)      {:.3} s", r.setup_seconds);
    println!("  contacts per particle   {:.4}", r.contacts_per_particle);
    println!("  loading work            {:.4e} J", r.loading_work_j);
    Ok(())
}
