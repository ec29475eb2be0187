//! The run loop: case → packing → DEM system + loading mode → steps with
//! diagnostics samples and particle snapshots → `run.h5` (and `run.xdmf`
//! describing it), `summary.json`, `delta_r_in.csv`, PNG plots.
//!
//! [`run_case`] is three parts: [`Run::set_up`] (packing, DEM system, loading
//! mode, output file, recorder), [`Run::step_loop`] and [`Run::finish`]
//! (analysis and outputs, whatever stopped the loop).
//!
//! The loading mode drives time: the loop asks it to advance the DEM by at
//! most the steps left to the next sample (`coupling::LoadingMode::advance`);
//! the mode takes whole DEM steps up to its next coupling boundary (one DEM
//! step in the force mode, one gas step of DEM subcycles in the gas modes).
//! The cadence is counted in DEM steps (the DEM step is fixed for a run), so
//! samples fall on coupling boundaries: every `series_interval_tau` the
//! velocities are synchronised and the diagnostics sampled; every
//! `snapshot_interval_tau` a particle snapshot is appended to the staging
//! HDF5 file and checkpointed. The mode's own columns, snapshot flags and
//! summary fields come from the mode, so this loop does not know which
//! mode runs.
//!
//! With a checkpoint interval (`--checkpoint-every`,
//! `output.checkpoint_interval_tau`) the whole run state is written to
//! `checkpoint.bin` at samples ([`checkpoint`]); [`resume_run`] continues a
//! stopped run from it to the same bits as a run never stopped.
//!
//! Nothing is lost on failure: a blow-up (NaN, runaway overlap), an
//! exposure error or Ctrl-C ends the loop, and the outputs so far are
//! finished and written atomically before the error is returned.

pub mod checkpoint;
pub mod curtain;
pub mod plots;
pub(crate) mod progress;
pub mod record;
pub mod setup;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::Serialize;

use crate::case::Case;
use crate::output::h5::run::{RunFile, Snapshot, TimeSeries};
use crate::output::h5::H5Tree;
use crate::output::xdmf;
use crate::{Error, Result};
use record::{Recorder, State};
use setup::{Ring, Scale};

/// Options of one run beyond the case.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output directory (created).
    pub out_dir: PathBuf,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Write a checkpoint every this many τ (at samples); `None`: the
    /// case's `output.checkpoint_interval_tau` (none when absent), or on a
    /// resume the interval of the checkpoint.
    pub checkpoint_every_tau: Option<f64>,
    /// For tests: stop the run like a kill (no outputs finished, the staging
    /// file left as it is) right after this many checkpoints of this
    /// process (`shockjet run --stop-after-checkpoints`, hidden).
    pub stop_after_checkpoints: Option<u64>,
}

impl RunOptions {
    /// Write to `out_dir`, with or without a progress bar; every other
    /// option at its default.
    pub fn new(out_dir: impl Into<PathBuf>, progress: bool) -> Self {
        RunOptions {
            out_dir: out_dir.into(),
            progress,
            checkpoint_every_tau: None,
            stop_after_checkpoints: None,
        }
    }
}

/// `summary.json`: the run's headline numbers (named as in docs/diagnostics.md).
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub case: String,
    /// "completed", "interrupted" or "failed: <why>".
    pub status: String,
    /// Loading mode: "force", "coupled" or "one-way".
    pub loading: &'static str,
    /// The overpressure history Δp0(t) of the load (force mode) or of the
    /// inflow (gas modes without `inflow.mach`).
    pub overpressure: coupling::OverpressureHistory,
    /// Where Δp0 came from: "loading.overpressure" or "inflow.mach = M via
    /// MAPPING".
    pub overpressure_source: String,
    pub n_particles: usize,
    pub packing_source: String,
    pub packing_fraction_area: f64,
    pub packing_fraction_slab: f64,
    pub jammed_band_phi_slab: Option<f64>,
    pub kink_tau: Option<f64>,
    /// φ*'s spread and plateau, the kink's window, test and verdict.
    #[serde(flatten)]
    pub analysis: record::AnalysisSummary,
    pub n_jet: usize,
    pub dominant_mode: usize,
    pub w_jet: Option<f64>,
    pub jet_growth_rate_mean: Option<f64>,
    pub jet_growth_rate_max: Option<f64>,
    /// |E − E0 − W_ext + D| / max(W_ext, E scale) at the end (see dem::EnergyAccount).
    pub energy_budget_error: f64,
    /// Gas modes: |W_ext − W_gas| / |W_gas|, the DEM account's external work
    /// against the work the gas coupling booked (and took from the gas): the
    /// two halves of the gas + grains energy account agree to round-off.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coupling_work_mismatch: Option<f64>,
    pub sound_speed: f64,
    pub sound_speed_source: String,
    pub t_star_s: f64,
    pub softening: f64,
    pub dt_s: f64,
    pub steps: u64,
    pub end_time_s: f64,
    pub end_tau: f64,
    pub wall_time_s: f64,
    /// Wall time inside the DEM force + integration passes (s).
    pub dem_seconds: f64,
    /// Share of neighbour rows whose contact scan was skipped (no listed pair could
    /// have closed its gap), and share of particle updates skipped because the
    /// grain stays at rest (`contact.skip_resting`).
    pub dem_rows_skipped_fraction: f64,
    pub dem_resting_skipped_fraction: f64,
    /// Wall time of this process's writes to `run.h5` (snapshots, time
    /// series, end attributes), s.
    pub output_seconds: f64,
    /// Peak resident memory of the process (Linux `getrusage` max RSS), MiB;
    /// `null` where the OS does not say.
    pub peak_rss_mib: Option<f64>,
    pub threads: usize,
    /// The loading mode's fields (force: `exposure_recomputations`,
    /// `loading_work_j`; gas modes: the gas cost split and impulses).
    #[serde(flatten)]
    pub mode: coupling::ModeSummary,
}

/// Set by the Ctrl-C handler; the loop polls it every step.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Install the Ctrl-C handler once (later calls are no-ops).
pub fn install_interrupt_handler() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // If a handler cannot be installed the run still works; Ctrl-C then
        // kills the process and leaves the valid staging file `run.h5.tmp`.
        let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));
    });
}

/// Whether Ctrl-C was pressed in this process. The flag is never cleared: a
/// sweep that runs members one after another (or several at once) must stop
/// them all and start no more, and no run may clear another's request.
pub fn interrupt_requested() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// The outcome of a run: its summary and where the outputs are.
#[derive(Debug, Clone)]
pub struct RunReport {
    pub summary: Summary,
    pub out_dir: PathBuf,
}

impl RunReport {
    /// `Err(Interrupted)` when the run was stopped by Ctrl-C (its outputs are
    /// complete up to that point), so that the process exits non-zero.
    pub fn interrupted_error(&self) -> Result<()> {
        if self.summary.status == "interrupted" {
            Err(Error::Interrupted(format!(
                "stopped at τ = {:.2}; outputs up to there are in {}",
                self.summary.end_tau,
                self.out_dir.display()
            )))
        } else {
            Ok(())
        }
    }
}

fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))
}

/// Run a case end to end: set-up, loop, finish.
pub fn run_case(case: &Case, opts: &RunOptions) -> Result<RunReport> {
    let wall = Instant::now();
    let run = Run::set_up(case, opts)?;
    drive(run, opts, wall)
}

/// Continue the run of a checkpoint (read with
/// [`checkpoint::Checkpoint::read`] from `opts.out_dir`) to its end; `case`
/// must be the checkpoint's (checked here).
pub fn resume_run(
    case: &Case,
    checkpoint: checkpoint::Checkpoint,
    opts: &RunOptions,
) -> Result<RunReport> {
    let wall = Instant::now();
    checkpoint.check_case(case)?;
    let run = Run::resume(case, opts, checkpoint.state)?;
    drive(run, opts, wall)
}

/// The loop and the finish of a set-up or resumed run.
fn drive(mut run: Run<'_>, opts: &RunOptions, wall: Instant) -> Result<RunReport> {
    let stop = run.step_loop(opts.progress);
    if run.checkpoints.halted {
        // As a kill would: the staging file and the checkpoint stay as they are.
        return Err(Error::Interrupted(format!(
            "stopped after {} checkpoints (--stop-after-checkpoints); continue with \
             `shockjet run --resume {}`",
            run.checkpoints.written,
            run.out_dir.display()
        )));
    }
    run.finish(stop, wall)
}

/// The ring, its τ scale, t* = w/D (s) and the run's end time (s): the
/// frame a set-up and a resume share.
fn frame(case: &Case) -> Result<(Ring, Scale, f64, f64)> {
    let ring = Ring::of(case);
    let scale = Scale::of(case);
    let t_star = ring.width() / scale.sound_speed;
    let end = end_time(case, &scale, t_star)?;
    Ok((ring, scale, t_star, end))
}

/// The diagnostics recorder of a case, with the loading mode's columns.
fn recorder(
    case: &Case,
    ring: Ring,
    t_star: f64,
    loading: &coupling::LoadingMode,
) -> Result<Recorder> {
    Recorder::new(
        ring,
        t_star,
        case.diagnostics.radial_bin_dp,
        case.sectors(),
        loading.series_columns(),
    )
}

/// End time of a run (s): `time.end_tau` × t* or `time.end_time`.
fn end_time(case: &Case, scale: &Scale, t_star: f64) -> Result<f64> {
    match (case.time.end_tau, case.time.end_time) {
        (Some(tau), _) if !scale.measured => Ok(tau * t_star),
        (_, Some(t)) => Ok(t),
        _ => Err(Error::Invalid(
            "key `time.end_time`: with scaling.sound_speed = \"measured\" the end of the \
             run must be given in seconds (τ is only known afterwards)"
                .into(),
        )),
    }
}

/// Write the gas grids of a gas mode to `header` (`/gas_grid`, and
/// `/gas_grid_polar` with the adaptive switch); their layouts for `run.xdmf`.
fn gas_grids(
    header: &mut H5Tree,
    ring: &Ring,
    loading: &coupling::LoadingMode,
) -> Result<Vec<xdmf::GasGridLayout>> {
    let mut grids = Vec::new();
    if let Some(g) = loading.gas() {
        let centre = ring.centre.to_array();
        grids.push(xdmf::write_gas_grid(
            header,
            xdmf::GAS_GRID,
            g.solver().grid(),
            centre,
        )?);
        if let Some(polar) = g.switch_grid() {
            grids.push(xdmf::write_gas_grid(
                header,
                xdmf::GAS_GRID_POLAR,
                &polar,
                centre,
            )?);
        }
    }
    Ok(grids)
}

/// Why the step loop ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Stop {
    /// Reached the end time.
    Completed,
    /// Ctrl-C.
    Interrupted,
    /// A blow-up, a loading error or an output error; the message says
    /// where and why.
    Failed(String),
}

/// Cadence of a run in DEM steps.
#[derive(Debug, Clone, Copy)]
struct Cadence {
    sample_every: u64,
    snapshot_every: u64,
    total_steps: u64,
}

impl Cadence {
    /// The cadence of `case` for t* = `t_star` (s), DEM step `dt` (s) and
    /// end time `end_time` (s).
    fn of(case: &Case, t_star: f64, dt: f64, end_time: f64) -> Self {
        let steps_for = |tau: f64| ((tau * t_star / dt).round() as u64).max(1);
        let sample_every = steps_for(case.output.series_interval_tau);
        // Snapshots fall on sample steps: a whole number of sample intervals.
        let samples_per_snapshot = (case.output.snapshot_interval_tau
            / case.output.series_interval_tau)
            .round()
            .max(1.0) as u64;
        Cadence {
            sample_every,
            snapshot_every: sample_every * samples_per_snapshot,
            total_steps: (end_time / dt).ceil() as u64,
        }
    }
}

/// When a run writes checkpoints and how many it wrote.
#[derive(Debug, Clone, Copy, Default)]
struct CheckpointPlan {
    /// Interval (τ) and the same in DEM steps; `None`: no checkpoints.
    every: Option<(f64, u64)>,
    /// Stop after this many (tests).
    stop_after: Option<u64>,
    /// Written by this process.
    written: u64,
    /// The loop stopped at `stop_after`.
    halted: bool,
}

/// A run between set-up and finish: everything the loop drives.
pub struct Run<'c> {
    case: &'c Case,
    out_dir: PathBuf,
    ring: Ring,
    scale: Scale,
    t_star: f64,
    end_time: f64,
    packing: setup::Packing,
    system: dem::System,
    loading: coupling::LoadingMode,
    file: RunFile,
    /// The gas grids written to `/gas_grid` (gas modes) and, in an adaptive
    /// run, `/gas_grid_polar`, for `run.xdmf`.
    gas_grid: Vec<xdmf::GasGridLayout>,
    /// Adaptive gas grid: the RMS spread of the sectors' inner radius at
    /// t = 0 (m), the reference of the switch criterion.
    switch_reference: Option<f64>,
    rec: Recorder,
    cadence: Cadence,
    /// Δp0(t) and its source (see [`setup::effective_overpressure`]).
    overpressure: (coupling::OverpressureHistory, String),
    /// DEM steps taken by this run.
    step: u64,
    checkpoints: CheckpointPlan,
}

impl<'c> Run<'c> {
    /// Packing, DEM system, loading mode, staging output file and recorder;
    /// takes the first sample (t = 0) and snapshot.
    pub fn set_up(case: &'c Case, opts: &RunOptions) -> Result<Self> {
        ensure_dir(&opts.out_dir)?;
        let interval = match opts.checkpoint_every_tau {
            Some(tau) => Some(checkpoint::check_interval(tau)?),
            None => case.output.checkpoint_interval_tau,
        };
        let (ring, scale, t_star, end_time) = frame(case)?;

        let packing = setup::packing_for(case)?;
        let system = setup::build_system(case, &packing)?;
        let loading = setup::build_loading(case, &system)?;
        let overpressure = setup::effective_overpressure(case)?;
        let dt = system.dt();
        let cadence = Cadence::of(case, t_star, dt, end_time);

        let mut header = H5Tree::new();
        setup::write_packing_group(&mut header, case, &packing)?;
        header.set_attr("/", "loading", loading.name())?;
        header.set_attr("/", "overpressure_source", overpressure.1.as_str())?;
        header.set_attr("/", "sound_speed_m_s", scale.sound_speed)?;
        header.set_attr("/", "sound_speed_source", scale.describe().as_str())?;
        header.set_attr("/", "t_star_s", t_star)?;
        header.set_attr("/", "dt_s", dt)?;
        let gas_grid = gas_grids(&mut header, &ring, &loading)?;
        let switch_reference = match loading.gas().and_then(|g| g.switch_grid()) {
            Some(_) => Some(inner_spread(case, &system)?),
            None => None,
        };
        let rec = recorder(case, ring, t_star, &loading)?;
        let h5_path = opts.out_dir.join("run.h5");
        let file = RunFile::create(&h5_path, &header, TimeSeries::new(&rec.columns)?)?;
        let mut run = Run {
            case,
            out_dir: opts.out_dir.clone(),
            ring,
            scale,
            t_star,
            end_time,
            packing,
            system,
            loading,
            file,
            gas_grid,
            switch_reference,
            rec,
            cadence,
            overpressure,
            step: 0,
            checkpoints: CheckpointPlan::default(),
        };
        run.plan_checkpoints(interval, opts.stop_after_checkpoints);
        run.take_sample(true)?;
        Ok(run)
    }

    /// Checkpoint every `interval` τ (none with `None`); stop after
    /// `stop_after` of them (tests).
    fn plan_checkpoints(&mut self, interval: Option<f64>, stop_after: Option<u64>) {
        let series_tau = self.case.output.series_interval_tau;
        let sample_every = self.cadence.sample_every;
        self.checkpoints = CheckpointPlan {
            every: interval.map(|tau| {
                (
                    tau,
                    checkpoint::steps_between(tau, series_tau, sample_every),
                )
            }),
            stop_after,
            written: 0,
            halted: false,
        };
    }

    /// After the sample at `self.step`: write the checkpoint when one is due
    /// (never at the end, which finishes the outputs instead).
    fn checkpoint_if_due(&mut self, last: bool) -> Result<()> {
        let Some((tau, every)) = self.checkpoints.every else {
            return Ok(());
        };
        if last || !self.step.is_multiple_of(every) {
            return Ok(());
        }
        self.write_checkpoint(tau)?;
        self.checkpoints.written += 1;
        if self.checkpoints.stop_after == Some(self.checkpoints.written) {
            self.checkpoints.halted = true;
        }
        Ok(())
    }

    /// At a coupling boundary of an adaptive gas grid (`gas.azimuthal =
    /// "adaptive"`) still radial: the criterion, the growth of the RMS
    /// spread of the sectors' inner radius since t = 0 in grain diameters,
    /// `(σ_Rin(t) − σ_Rin(0)) / d_p`, handed to the coupling, which switches
    /// the gas to the polar grid at its threshold. O(grains), one pass.
    fn consider_gas_switch(&mut self) -> Result<()> {
        let Some(reference) = self.switch_reference else {
            return Ok(());
        };
        if !self.loading.gas().is_some_and(|g| g.awaits_switch()) {
            return Ok(());
        }
        let criterion =
            (inner_spread(self.case, &self.system)? - reference) / self.ring.grain_diameter;
        if let Some(g) = self.loading.gas_mut() {
            g.consider_switch(&mut self.system, criterion)
                .map_err(|e| Error::Run(e.to_string()))?;
        }
        Ok(())
    }

    /// Synchronise, sample the diagnostics and (with `snapshot`) append a
    /// particle snapshot and checkpoint the staging file.
    fn take_sample(&mut self, snapshot: bool) -> Result<()> {
        let system = &mut self.system;
        self.loading
            .synchronize(system)
            .map_err(|e| Error::Run(e.to_string()))?;
        let t = system.time();
        let tau = t / self.t_star;
        // Force chains are read from the elastic normal force k_n δ_n ≥ 0: the
        // total includes the damping term, which is attractive while a contact
        // opens (no clamp by default) and says nothing about the load it carries.
        let contacts: Option<Vec<crate::diagnostics::contacts::Contact>> = snapshot.then(|| {
            system
                .contacts()
                .map(|c| (c.i, c.j, c.normal_force_elastic))
                .collect()
        });
        let mut mode_values = Vec::new();
        self.loading.series_values(t, &mut mode_values);
        let p = system.particles();
        let state = State {
            time_s: t,
            tau,
            position: &p.position,
            velocity: &p.velocity,
            radius: &p.radius,
            energy: system.energy(),
            contacts_per_particle: system.contacts_per_particle(),
            mode_values: &mode_values,
            contacts: contacts.as_deref(),
        };
        self.rec.sample(&state, snapshot)?;
        self.file
            .push_timeseries(t, &self.rec.rows.last().expect("just sampled")[..])?;
        if snapshot {
            let pos: Vec<[f64; 2]> = p
                .to_original_order(&p.position)
                .iter()
                .map(|x| x.to_array())
                .collect();
            let vel: Vec<[f64; 2]> = p
                .to_original_order(&p.velocity)
                .iter()
                .map(|x| x.to_array())
                .collect();
            let exposed: Option<Vec<bool>> = self.loading.exposed_by_id().map(|by_id| {
                (0..p.len())
                    .map(|id| by_id.get(id).copied().unwrap_or(false))
                    .collect()
            });
            let gas = self.loading.gas().map(|g| g.fields());
            if let Some(fields) = &gas {
                self.rec
                    .gas_profiles
                    .push(record::GasProfileAt::of(t, fields)?);
            }
            self.file.append_snapshot(&Snapshot {
                time_s: t,
                tau,
                step: system.steps(),
                position: &pos,
                velocity: &vel,
                angular_velocity: &p.to_original_order(&p.angular_velocity),
                radius: &p.to_original_order(&p.radius),
                exposed: exposed.as_deref(),
                gas: gas.as_ref(),
            })?;
            self.file.checkpoint()?;
        }
        Ok(())
    }

    /// Step to the end time (or Ctrl-C, or a failure), sampling on the way.
    pub fn step_loop(&mut self, progress: bool) -> Stop {
        let Cadence {
            sample_every,
            snapshot_every,
            total_steps,
        } = self.cadence;
        let mut bar = progress::Progress::new(
            progress,
            self.step,
            total_steps,
            self.system.particles().len(),
            &self.system.timings(),
        );
        let end_tau = self.end_time / self.t_star;
        install_interrupt_handler();
        let mut stop = Stop::Completed;
        while self.step < total_steps {
            if INTERRUPTED.load(Ordering::Relaxed) {
                stop = Stop::Interrupted;
                break;
            }
            // Never past the next sample (nor the end): samples fall on
            // coupling boundaries.
            let next_sample = ((self.step / sample_every + 1) * sample_every).min(total_steps);
            match self
                .loading
                .advance(&mut self.system, next_sample - self.step)
            {
                Ok(n) => self.step += n,
                Err(coupling::Error::Run(why)) | Err(coupling::Error::Invalid(why)) => {
                    stop = Stop::Failed(why);
                    break;
                }
            }
            if let Err(e) = self.consider_gas_switch() {
                stop = Stop::Failed(e.to_string());
                break;
            }
            let last = self.step == total_steps;
            let sampled = self.step.is_multiple_of(sample_every) || last;
            if sampled {
                let snap = self.step.is_multiple_of(snapshot_every) || last;
                if let Err(e) = self.take_sample(snap) {
                    stop = Stop::Failed(e.to_string());
                    break;
                }
                if let Err(e) = self.checkpoint_if_due(last) {
                    stop = Stop::Failed(e.to_string());
                    break;
                }
                if self.checkpoints.halted {
                    stop = Stop::Interrupted;
                    break;
                }
            }
            bar.update(
                self.step,
                self.system.time() / self.t_star,
                end_tau,
                &self.system.timings(),
                sampled,
            );
        }
        bar.finish();
        stop
    }

    /// The analysis and outputs, written whatever stopped the loop; the
    /// error of a failed run comes back after its outputs are written.
    pub fn finish(mut self, stop: Stop, wall: Instant) -> Result<RunReport> {
        let case = self.case;
        let scale = self.scale;
        let (sound_speed, source, tau_scale) = if scale.measured {
            match self.rec.leading_edge_speed() {
                Some(v) => (v, scale.describe(), v / scale.sound_speed),
                None => (
                    scale.sound_speed,
                    format!(
                        "measurement failed (no leading edge found); default {} m/s used",
                        scale.sound_speed
                    ),
                    1.0,
                ),
            }
        } else {
            (scale.sound_speed, scale.describe(), 1.0)
        };
        let analysis = self.rec.analyse(sound_speed, source, tau_scale)?;
        let status = match &stop {
            Stop::Failed(why) => format!("failed: {why}"),
            Stop::Interrupted => "interrupted".to_string(),
            Stop::Completed => "completed".to_string(),
        };
        let system = &self.system;
        let energy = system.energy();
        self.file.set_group_attr("/", "status", status.as_str())?;
        self.file
            .set_group_attr("/", "sound_speed_final_m_s", sound_speed)?;
        let layouts = self.file.snapshot_layouts().to_vec();
        let (h5_path, output_seconds) = self.file.finish_timed()?;
        let h5_name = h5_path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "run.h5".into());
        xdmf::write(
            &self.out_dir.join("run.xdmf"),
            &h5_name,
            &layouts,
            &self.gas_grid,
        )?;

        let final_t_star = self.ring.width() / sound_speed;
        let timings = system.timings();
        let rows = (timings.rows_scanned + timings.rows_skipped).max(1) as f64;
        let summary = Summary {
            case: case.name.clone(),
            status,
            loading: self.loading.name(),
            overpressure: self.overpressure.0.clone(),
            overpressure_source: self.overpressure.1.clone(),
            n_particles: self.packing.radius.len(),
            packing_source: self.packing.source.clone(),
            packing_fraction_area: self.packing.area_fraction,
            packing_fraction_slab: self.packing.slab_fraction(&self.ring),
            jammed_band_phi_slab: analysis.jammed_band_phi_slab,
            kink_tau: analysis.kink_tau,
            analysis: analysis.summary.clone(),
            n_jet: analysis.n_jet,
            dominant_mode: analysis.dominant_mode,
            w_jet: analysis.w_jet,
            jet_growth_rate_mean: analysis.jet_growth_rate_mean,
            jet_growth_rate_max: analysis.jet_growth_rate_max,
            energy_budget_error: energy.budget_error(),
            coupling_work_mismatch: self.loading.gas().map(|g| {
                (energy.external_work - g.work_on_grains()).abs()
                    / g.work_on_grains().abs().max(f64::MIN_POSITIVE)
            }),
            sound_speed,
            sound_speed_source: analysis.sound_speed_source.clone(),
            t_star_s: final_t_star,
            softening: case.contact.softening,
            dt_s: system.dt(),
            steps: system.steps(),
            end_time_s: system.time(),
            end_tau: system.time() / final_t_star,
            wall_time_s: wall.elapsed().as_secs_f64(),
            dem_seconds: timings.force_integrate,
            dem_rows_skipped_fraction: timings.rows_skipped as f64 / rows,
            dem_resting_skipped_fraction: timings.resting_skipped as f64 / rows,
            output_seconds,
            peak_rss_mib: progress::peak_rss_mib(),
            threads: rayon::current_num_threads(),
            mode: self.loading.summary(),
        };
        let out_dir = &self.out_dir;
        crate::diagnostics::write_delta_r_in_csv(
            &out_dir.join("delta_r_in.csv"),
            &analysis.theta,
            &analysis.delta_r_in,
        )?;
        crate::output::summary::write_json(&out_dir.join("analysis.json"), &analysis)?;
        if case.output.plots {
            let gas = self.loading.gas().map(|g| (g.solver().grid(), g.fields()));
            let gas = gas.as_ref().map(|(grid, fields)| plots::GasNow {
                grid,
                fields,
                time_s: system.time(),
            });
            plots::write_all(
                out_dir, &self.rec, &analysis, system, tau_scale, &self.ring, gas,
            )?;
        }
        crate::output::summary::write_summary(out_dir, &summary)?;
        if stop == Stop::Completed {
            // Nothing left to resume; a stale checkpoint would only mislead.
            let path = out_dir.join(checkpoint::FILE_NAME);
            match std::fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(Error::io(&path, e))
                }
                _ => {}
            }
        }

        match stop {
            Stop::Failed(why) => Err(Error::Run(format!(
                "{why}; outputs so far are in {}",
                out_dir.display()
            ))),
            _ => Ok(RunReport {
                summary,
                out_dir: self.out_dir.clone(),
            }),
        }
    }
}

/// RMS spread of the ring's inner radius over the diagnostics' sectors (m),
/// [`crate::diagnostics::inner_surface::InnerSurface::rms_spread`] of the
/// system's grains now (a vented sector counts at the outermost grain, as
/// in the samples; the first sample refuses empty sectors at t = 0).
fn inner_spread(case: &Case, system: &dem::System) -> Result<f64> {
    let p = system.particles();
    let ring = Ring::of(case);
    Ok(crate::diagnostics::inner_surface::inner_surface_vented(
        ring.centre,
        &p.position,
        &p.radius,
        case.sectors(),
    )?
    .0
    .rms_spread())
}
