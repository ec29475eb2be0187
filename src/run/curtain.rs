//! The shock-tube particle curtain (`geometry.kind = "curtain"`,
//! docs/curtain.md): a planar shock in a channel between two frictionless
//! side walls hits a curtain of grains, over the planar 1D gas.
//!
//! Coordinates: x along the shock from the curtain's initial upstream face
//! (the curtain fills 0 ≤ x ≤ L_c), y across the channel from one side wall
//! (0 ≤ y ≤ W). The monolayer lies in a gap of height H = d_p + `gas.gap_extra`,
//! so the gas cross-section is W·H and a cell's gas volume Δx·W·H.
//!
//! [`run_curtain`] is the curtain's run loop: grains placed at random
//! without overlap ([`place_grains`]), the DEM system with the two side
//! walls, the gas coupling on the planar grid ([`build_gas_coupling`]), the
//! same stepping as the ring's (the loading mode drives time and never steps
//! past the next sample), and at the end the curtain's diagnostics
//! (`crate::diagnostics::curtain`): the plateaus at the two probes and the
//! cloud's edges. Outputs: `run.h5` (the packing, the time series with both
//! probes, snapshots with the gas fields), `summary.json`, `plots/*.png`.
//! The ring diagnostics (fronts, kink, jets, χ) are not computed; the
//! summary says so in `ring_diagnostics`.

use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::Instant;

use dem::random::Draws;
use glam::DVec2;
use serde::Serialize;

use super::setup::{self, Packing};
use super::{ensure_dir, RunOptions, Stop, INTERRUPTED};
use crate::case::{Case, CurtainKeys, LoadingModeName, SizeDistribution};
use crate::diagnostics::curtain as cdiag;
use crate::output::h5::run::{RunFile, Snapshot, TimeSeries};
use crate::output::h5::H5Tree;
use crate::plot::{LinePlot, Series};
use crate::{Error, Result};

/// The curtain scene in SI units.
#[derive(Debug, Clone, Copy)]
pub struct Curtain {
    /// Mean grain diameter d_p (m).
    pub grain_diameter: f64,
    /// Thickness L_c along x (m).
    pub thickness: f64,
    /// Channel width W between the side walls (m).
    pub channel_width: f64,
    /// Gap height H = d_p + Δh (m).
    pub gap_height: f64,
    /// Target solid volume fraction φ of the curtain's slab L_c·W·H.
    pub solid_volume_fraction: f64,
    /// Upstream end of the gas, where the shock enters (m, < 0).
    pub x_min: f64,
    /// Downstream end of the gas, the non-reflecting outflow (m).
    pub x_max: f64,
    /// x of the upstream pressure probe (m, < 0).
    pub probe_upstream: f64,
    /// x of the downstream pressure probe (m, > L_c).
    pub probe_downstream: f64,
    /// Interval of the `cloud_edges` entries (s).
    pub cloud_interval: f64,
}

impl Curtain {
    /// The curtain a case describes (the keys' defaults in
    /// [`CurtainKeys`]).
    pub fn of(case: &Case) -> Curtain {
        let k = CurtainKeys::of(case);
        let d = case.geometry.grain_diameter;
        let thickness = k.thickness_dp * d;
        Curtain {
            grain_diameter: d,
            thickness,
            channel_width: k.height_dp * d,
            gap_height: d + case.gas.gap_extra,
            solid_volume_fraction: k.solid_volume_fraction,
            x_min: -k.upstream_dp * d,
            x_max: thickness + k.downstream_dp * d,
            probe_upstream: -k.probe_upstream_dp * d,
            probe_downstream: thickness + k.probe_downstream_dp * d,
            cloud_interval: k.cloud_interval_us * 1e-6,
        }
    }

    /// Gas cross-section W·H (m²).
    pub fn cross_section(&self) -> f64 {
        self.channel_width * self.gap_height
    }

    /// Volume of the curtain's slab L_c·W·H (m³).
    pub fn slab_volume(&self) -> f64 {
        self.thickness * self.cross_section()
    }
}

/// The incident shock of a curtain case (`inflow.mach` into the `[gas]`
/// ambient) and its rigid-wall reflection.
pub fn incident_shock(case: &Case) -> Result<gas::shock::NormalShock> {
    let mach = case.inflow.mach.ok_or_else(|| {
        Error::Invalid("key `inflow.mach`: required for geometry.kind = \"curtain\"".into())
    })?;
    gas::shock::NormalShock::new(mach, setup::ambient_gas(case))
        .map_err(|e| Error::Invalid(format!("key `inflow.mach` = {mach}: {e}")))
}

/// Most placement attempts per grain in [`place_grains`].
const MAX_TRIES: usize = 100_000;

/// The curtain's grains: diameters drawn from `geometry.size_distribution`
/// until the spheres' volume reaches φ·L_c·W·H (the last grain is kept when
/// that brings the volume closer to the target), then placed largest first
/// at uniform random positions inside the curtain (each grain wholly inside
/// 0 ≤ x ≤ L_c, 0 ≤ y ≤ W), a draw that overlaps a placed grain being
/// redrawn (random sequential addition). Deterministic from
/// `packing.seed` (PCG32, `dem::random`). For equal spheres in a gap H = d
/// the volume fraction is φ = (2/3)(d/H)·a with a the area fraction, so
/// φ = 0.21 is a = 0.315, well below the jamming of random sequential
/// addition (a ≈ 0.547).
pub fn place_grains(case: &Case, curtain: &Curtain) -> Result<Packing> {
    let mut rng = dem::random::pcg32(case.packing.seed);
    let d = curtain.grain_diameter;
    let spread = match case.geometry.size_distribution {
        SizeDistribution::Uniform { spread } => spread,
        SizeDistribution::Monodisperse => 0.0,
    };
    let r_max = 0.5 * d * (1.0 + spread);
    let (length, width) = (curtain.thickness, curtain.channel_width);
    if length <= 2.0 * r_max || width <= 2.0 * r_max {
        return Err(Error::Invalid(format!(
            "keys `geometry.thickness_dp`, `geometry.height_dp`: the curtain ({length:e} m × \
             {width:e} m) must be wider than the largest grain ({:e} m)",
            2.0 * r_max
        )));
    }
    let target = curtain.solid_volume_fraction * curtain.slab_volume();
    let mut radius = Vec::new();
    let mut volume = 0.0;
    loop {
        let r = if spread > 0.0 {
            0.5 * d * (1.0 + spread * (2.0 * rng.uniform() - 1.0))
        } else {
            0.5 * d
        };
        let v = dem::sphere_volume(r);
        if volume + 0.5 * v > target {
            break;
        }
        volume += v;
        radius.push(r);
    }
    if radius.is_empty() {
        return Err(Error::Invalid(format!(
            "key `geometry.solid_volume_fraction` = {}: the curtain holds no grain; raise it or \
             widen the curtain",
            curtain.solid_volume_fraction
        )));
    }
    radius.sort_by(|a, b| b.total_cmp(a));

    // Bins of side 2 r_max: a grain's overlaps lie in its bin's 3 × 3 block.
    let bin = 2.0 * r_max;
    let nx = (length / bin).ceil() as usize;
    let ny = (width / bin).ceil() as usize;
    let mut bins: Vec<Vec<usize>> = vec![Vec::new(); nx * ny];
    let index = |p: DVec2| -> (usize, usize) {
        (
            ((p.x / bin) as usize).min(nx - 1),
            ((p.y / bin) as usize).min(ny - 1),
        )
    };
    let mut position: Vec<DVec2> = Vec::with_capacity(radius.len());
    for (k, &r) in radius.iter().enumerate() {
        let mut placed = false;
        for _ in 0..MAX_TRIES {
            let p = DVec2::new(
                r + (length - 2.0 * r) * rng.uniform(),
                r + (width - 2.0 * r) * rng.uniform(),
            );
            let (ix, iy) = index(p);
            let clear = (ix.saturating_sub(1)..=(ix + 1).min(nx - 1)).all(|i| {
                (iy.saturating_sub(1)..=(iy + 1).min(ny - 1)).all(|j| {
                    bins[j * nx + i]
                        .iter()
                        .all(|&o| position[o].distance_squared(p) >= (r + radius[o]).powi(2))
                })
            });
            if clear {
                bins[iy * nx + ix].push(k);
                position.push(p);
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(Error::Invalid(format!(
                "key `geometry.solid_volume_fraction` = {}: grain {k} of {} found no place \
                 without overlap in {MAX_TRIES} draws; lower the fraction",
                curtain.solid_volume_fraction,
                radius.len()
            )));
        }
    }
    let area: f64 = radius.iter().map(|r| std::f64::consts::PI * r * r).sum();
    Ok(Packing {
        position,
        radius,
        area_fraction: area / (length * width),
        source: format!(
            "generated, seed {} (random sequential placement)",
            case.packing.seed
        ),
    })
}

/// The two side walls y = 0 and y = W (material 1, `materials.wall`; its
/// friction is the particle–wall friction, 0 for frictionless walls).
pub fn side_walls(curtain: &Curtain) -> Vec<dem::Wall> {
    vec![
        dem::Wall::plane(DVec2::ZERO, DVec2::Y, 1),
        dem::Wall::plane(DVec2::new(0.0, curtain.channel_width), DVec2::NEG_Y, 1),
    ]
}

/// The planar 1D gas on [x_min, x_max] with cells of `gas.cell_dp` grain
/// diameters: at rest at the ambient state, the inflow at x_min holding the
/// Rankine–Hugoniot state behind the incident shock of `inflow.mach`
/// (`gas::InflowDrive::incident_shock`), the non-reflecting ambient outflow
/// at x_max.
pub fn gas_solver(case: &Case, curtain: &Curtain) -> Result<gas::GasSolver> {
    let cell = case.gas.cell_dp * curtain.grain_diameter;
    let n = ((curtain.x_max - curtain.x_min) / cell).ceil().max(2.0) as usize;
    let grid = gas::Grid::planar(curtain.x_min, curtain.x_max, n)
        .map_err(|e| setup::gas_setup_error("grid", e))?;
    let drive = setup::incident_shock_inflow(case, incident_shock(case)?.mach)?;
    setup::gas_solver_at_rest(case, grid, drive)
}

/// The gas coupling of a curtain: [`gas_solver`], the transfer with the
/// cross-section W·H, forward = +x with the pressure column at the upstream
/// face x = 0.
pub fn build_gas_coupling(
    case: &Case,
    curtain: &Curtain,
    system: &dem::System,
) -> Result<coupling::GasCoupling> {
    let solver = gas_solver(case, curtain)?;
    let transfer = setup::transfer_for(
        case,
        solver.grid(),
        curtain.grain_diameter,
        coupling::transfer::CellDepth::CrossSection {
            area: curtain.cross_section(),
        },
        DVec2::ZERO,
    )?;
    let mode = match case.loading.mode {
        LoadingModeName::OneWay => coupling::Coupling::OneWay,
        _ => coupling::Coupling::TwoWay,
    };
    let forward = coupling::Forward::PlusX {
        face_x: 0.0,
        back_x: curtain.thickness,
    };
    let params = setup::coupling_params(case, mode, forward, None);
    coupling::GasCoupling::new(params, solver, transfer, system)
        .map_err(|e| Error::Invalid(format!("gas set-up: {e}")))
}

/// The curtain loop's own time-series columns (name, unit); the gas mode's
/// columns follow.
pub const COLUMNS: &[(&str, &str)] = &[
    ("tau", "1"),
    ("kinetic_energy", "J"),
    ("energy_budget_error", "1"),
    ("pressure_probe_upstream", "Pa"),
    ("pressure_probe_downstream", "Pa"),
    ("x_p01", "m"),
    ("x_p99", "m"),
    ("x_mean", "m"),
    ("velocity_x_mean", "m/s"),
];

/// One `cloud_edges` entry of `summary.json`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CloudEdge {
    /// Time after the shock's arrival at the curtain's upstream face (µs).
    pub t_us: f64,
    /// 1st percentile of the grains' x (mm from the initial upstream face).
    pub p01_mm: f64,
    /// 99th percentile of the grains' x (mm).
    pub p99_mm: f64,
}

/// The pressure plateaus of a curtain run (Pa and s, see
/// `crate::diagnostics::curtain`).
#[derive(Debug, Clone, Serialize)]
pub struct Plateaus {
    pub incident: Option<cdiag::Plateau>,
    pub reflected: Option<cdiag::Plateau>,
    pub transmitted: Option<cdiag::Plateau>,
    /// Lag after a passage and window length (s): 5 and 10 transit times
    /// L_c/W of the incident shock through the curtain.
    pub lag_s: f64,
    pub window_s: f64,
}

/// Lag of the plateau windows in transit times L_c/W (see docs/curtain.md).
pub const LAG_TRANSITS: f64 = 5.0;
/// Length of the plateau windows in transit times L_c/W.
pub const WINDOW_TRANSITS: f64 = 10.0;

/// `summary.json` of a curtain run.
#[derive(Debug, Clone, Serialize)]
pub struct CurtainSummary {
    pub case: String,
    /// "curtain".
    pub scene: &'static str,
    /// "completed", "interrupted" or "failed: <why>".
    pub status: String,
    /// "coupled" or "one-way".
    pub loading: &'static str,
    /// Incident shock Mach number.
    pub mach: f64,
    /// Ambient pressure p0 (Pa).
    pub ambient_pressure_pa: f64,
    /// Plateau behind the incident shock at the upstream probe over p0.
    pub incident_pressure_ratio: Option<f64>,
    /// Rankine–Hugoniot p2/p0 of the incident shock.
    pub incident_pressure_ratio_rankine_hugoniot: f64,
    /// Normal reflection off a rigid wall p5/p0 (the reflected ratio's
    /// upper bound).
    pub rigid_wall_reflected_pressure_ratio: f64,
    /// Plateau behind the reflected shock at the upstream probe over p0.
    pub reflected_pressure_ratio: Option<f64>,
    /// Plateau behind the transmitted shock at the downstream probe over p0.
    pub transmitted_pressure_ratio: Option<f64>,
    /// The plateaus with their passages and windows.
    pub plateaus: Plateaus,
    /// Shock arrival at the upstream face, t from the run's start (s): the
    /// crossing of p0 + ½(p2 − p0) by the gas pressure at x = 0.
    pub shock_arrival_s: Option<f64>,
    /// Probe positions, mm from the initial upstream face.
    pub probe_upstream_mm: f64,
    pub probe_downstream_mm: f64,
    /// The cloud's edges every `diagnostics.cloud_interval_us` after the
    /// arrival (at the first sample at or after each multiple).
    pub cloud_edges: Vec<CloudEdge>,
    /// The ring diagnostics are not computed for a curtain.
    pub ring_diagnostics: &'static str,
    pub n_particles: usize,
    pub packing_source: String,
    /// Σ sphere volumes / (L_c W H) as placed.
    pub solid_volume_fraction: f64,
    /// Σ π r² / (L_c W) as placed.
    pub packing_fraction_area: f64,
    pub curtain_thickness_m: f64,
    pub channel_width_m: f64,
    pub gap_height_m: f64,
    /// |E − E0 − W_ext + D| / scale at the end (see dem::EnergyAccount).
    pub energy_budget_error: f64,
    /// |W_ext − W_gas| / |W_gas| (see the ring summary).
    pub coupling_work_mismatch: f64,
    /// Time scale t* = L_c / W of τ (s).
    pub t_star_s: f64,
    pub dt_s: f64,
    pub steps: u64,
    pub end_time_s: f64,
    pub wall_time_s: f64,
    pub dem_seconds: f64,
    pub threads: usize,
    #[serde(flatten)]
    pub mode: coupling::ModeSummary,
}

/// The outcome of a curtain run.
#[derive(Debug, Clone)]
pub struct CurtainReport {
    pub summary: CurtainSummary,
    pub out_dir: PathBuf,
}

impl CurtainReport {
    /// `Err(Interrupted)` when stopped by Ctrl-C.
    pub fn interrupted_error(&self) -> Result<()> {
        if self.summary.status == "interrupted" {
            Err(Error::Interrupted(format!(
                "stopped at t = {:.1} µs; outputs up to there are in {}",
                self.summary.end_time_s * 1e6,
                self.out_dir.display()
            )))
        } else {
            Ok(())
        }
    }
}

/// What the loop samples: times (s) and the columns (`COLUMNS` then the
/// mode's).
struct Record {
    time_s: Vec<f64>,
    rows: Vec<Vec<f64>>,
    columns: Vec<(&'static str, &'static str)>,
}

impl Record {
    fn column(&self, name: &str) -> Vec<f64> {
        match self.columns.iter().position(|(n, _)| *n == name) {
            Some(k) => self.rows.iter().map(|r| r[k]).collect(),
            None => vec![f64::NAN; self.rows.len()],
        }
    }
}

/// Run a curtain case end to end.
pub fn run_curtain(case: &Case, opts: &RunOptions) -> Result<CurtainReport> {
    let wall = Instant::now();
    ensure_dir(&opts.out_dir)?;
    let curtain = Curtain::of(case);
    let shock = incident_shock(case)?;
    let t_star = curtain.thickness / shock.shock_speed;
    let end_time = match (case.time.end_tau, case.time.end_time) {
        (Some(tau), _) => tau * t_star,
        (_, Some(t)) => t,
        _ => return Err(Error::Invalid("key `time.end_time`: required".into())),
    };
    let packing = place_grains(case, &curtain)?;
    let mut system = setup::build_system_with_walls(case, &packing, side_walls(&curtain))?;
    let gas = build_gas_coupling(case, &curtain, &system)?;
    let mut loading = coupling::LoadingMode::Gas(Box::new(gas));
    let dt = system.dt();
    let steps_for = |tau: f64| ((tau * t_star / dt).round() as u64).max(1);
    let sample_every = steps_for(case.output.series_interval_tau);
    let snapshot_every = sample_every
        * (case.output.snapshot_interval_tau / case.output.series_interval_tau)
            .round()
            .max(1.0) as u64;
    let total_steps = (end_time / dt).ceil() as u64;

    let mut header = H5Tree::new();
    let pos: Vec<[f64; 2]> = packing.position.iter().map(|x| x.to_array()).collect();
    header.write_vec2("packing/position", &pos)?;
    header.write_1d("packing/radius", packing.radius.clone())?;
    header.set_attr("packing", "curtain_thickness_m", curtain.thickness)?;
    header.set_attr("packing", "channel_width_m", curtain.channel_width)?;
    header.set_attr("packing", "gap_height_m", curtain.gap_height)?;
    header.set_attr("packing", "grain_diameter_m", curtain.grain_diameter)?;
    header.set_attr("packing", "area_fraction", packing.area_fraction)?;
    header.set_attr("packing", "seed", case.packing.seed as i64)?;
    header.set_attr("packing", "source", packing.source.as_str())?;
    header.write_text("case/text", &case.source_text)?;
    header.set_attr("/", "scene", "curtain")?;
    header.set_attr("/", "loading", loading.name())?;
    header.set_attr("/", "mach", shock.mach)?;
    header.set_attr("/", "t_star_s", t_star)?;
    header.set_attr("/", "dt_s", dt)?;
    header.set_attr("/", "probe_upstream_x_m", curtain.probe_upstream)?;
    header.set_attr("/", "probe_downstream_x_m", curtain.probe_downstream)?;
    let columns: Vec<(&'static str, &'static str)> = COLUMNS
        .iter()
        .chain(loading.series_columns())
        .copied()
        .collect();
    let mut file = RunFile::create(
        &opts.out_dir.join("run.h5"),
        &header,
        TimeSeries::new(&columns)?,
    )?;
    let mut rec = Record {
        time_s: Vec::new(),
        rows: Vec::new(),
        columns,
    };
    let mut sample = |system: &mut dem::System,
                      loading: &mut coupling::LoadingMode,
                      file: &mut RunFile,
                      snapshot: bool|
     -> Result<()> {
        loading
            .synchronize(system)
            .map_err(|e| Error::Run(e.to_string()))?;
        let t = system.time();
        let p = system.particles();
        let gas = loading.gas().expect("a curtain runs a gas mode");
        let mut x: Vec<f64> = p.position.iter().map(|q| q.x).collect();
        x.sort_by(f64::total_cmp);
        let mass: f64 = p.mass.iter().sum();
        let mean_x = p.position.iter().map(|q| q.x).sum::<f64>() / p.len() as f64;
        let mean_v = p
            .velocity
            .iter()
            .zip(&p.mass)
            .map(|(v, m)| v.x * m)
            .sum::<f64>()
            / mass;
        let mut row = vec![
            t / t_star,
            system.kinetic_energy(),
            system.energy().budget_error(),
            gas.pressure_at(curtain.probe_upstream),
            gas.pressure_at(curtain.probe_downstream),
            cdiag::percentile(&x, 1.0),
            cdiag::percentile(&x, 99.0),
            mean_x,
            mean_v,
        ];
        loading.series_values(t, &mut row);
        file.push_timeseries(t, &row)?;
        rec.time_s.push(t);
        rec.rows.push(row);
        if snapshot {
            let to_rows = |v: &[DVec2]| -> Vec<[f64; 2]> {
                p.to_original_order(v)
                    .iter()
                    .map(|x| x.to_array())
                    .collect()
            };
            let fields = gas.fields();
            file.append_snapshot(&Snapshot {
                time_s: t,
                tau: t / t_star,
                step: system.steps(),
                position: &to_rows(&p.position),
                velocity: &to_rows(&p.velocity),
                angular_velocity: &p.to_original_order(&p.angular_velocity),
                radius: &p.to_original_order(&p.radius),
                exposed: None,
                gas: Some(&fields),
            })?;
            file.checkpoint()?;
        }
        Ok(())
    };
    sample(&mut system, &mut loading, &mut file, true)?;

    let bar = opts.progress.then(|| {
        let bar = indicatif::ProgressBar::new(total_steps);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} t {msg} µs ETA {eta}",
            )
            .expect("valid template"),
        );
        bar
    });
    super::install_interrupt_handler();
    let mut stop = Stop::Completed;
    let mut step = 0;
    while step < total_steps {
        if INTERRUPTED.load(Ordering::Relaxed) {
            stop = Stop::Interrupted;
            break;
        }
        let next_sample = ((step / sample_every + 1) * sample_every).min(total_steps);
        match loading.advance(&mut system, next_sample - step) {
            Ok(n) => step += n,
            Err(coupling::Error::Run(why)) | Err(coupling::Error::Invalid(why)) => {
                stop = Stop::Failed(why);
                break;
            }
        }
        let last = step == total_steps;
        if step.is_multiple_of(sample_every) || last {
            let snap = step.is_multiple_of(snapshot_every) || last;
            if let Err(e) = sample(&mut system, &mut loading, &mut file, snap) {
                stop = Stop::Failed(e.to_string());
                break;
            }
            if let Some(bar) = &bar {
                bar.set_position(step);
                bar.set_message(format!("{:.1}/{:.1}", system.time() * 1e6, end_time * 1e6));
            }
        }
    }
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }

    // Analysis.
    let p0 = case.gas.ambient_pressure;
    let refs = cdiag::ShockPressures {
        ambient: p0,
        incident: shock.post_shock.pressure,
        rigid_reflected: shock.reflected.pressure,
    };
    let window = cdiag::PlateauWindow {
        lag: LAG_TRANSITS * t_star,
        length: WINDOW_TRANSITS * t_star,
    };
    let t = &rec.time_s;
    let (incident, reflected) =
        cdiag::upstream_plateaus(t, &rec.column("pressure_probe_upstream"), refs, window);
    let transmitted =
        cdiag::transmitted_plateau(t, &rec.column("pressure_probe_downstream"), refs, window);
    let arrival = cdiag::first_crossing(
        t,
        &rec.column("gas_pressure_upstream_face"),
        f64::NEG_INFINITY,
        p0 + 0.5 * (refs.incident - p0),
    );
    let cloud_edges = match arrival {
        Some(t_a) => cloud_edges(
            t,
            &rec.column("x_p01"),
            &rec.column("x_p99"),
            t_a,
            curtain.cloud_interval,
        ),
        None => Vec::new(),
    };
    let status = match &stop {
        Stop::Failed(why) => format!("failed: {why}"),
        Stop::Interrupted => "interrupted".to_string(),
        Stop::Completed => "completed".to_string(),
    };
    file.set_group_attr("/", "status", status.as_str())?;
    file.finish()?;

    let energy = system.energy();
    let gas = loading.gas().expect("a curtain runs a gas mode");
    let ratio = |p: &Option<cdiag::Plateau>| p.map(|p| p.pressure / p0);
    let solid: f64 = packing.radius.iter().map(|&r| dem::sphere_volume(r)).sum();
    let summary = CurtainSummary {
        case: case.name.clone(),
        scene: "curtain",
        status,
        loading: loading.name(),
        mach: shock.mach,
        ambient_pressure_pa: p0,
        incident_pressure_ratio: ratio(&incident),
        incident_pressure_ratio_rankine_hugoniot: refs.incident / p0,
        rigid_wall_reflected_pressure_ratio: refs.rigid_reflected / p0,
        reflected_pressure_ratio: ratio(&reflected),
        transmitted_pressure_ratio: ratio(&transmitted),
        plateaus: Plateaus {
            incident,
            reflected,
            transmitted,
            lag_s: window.lag,
            window_s: window.length,
        },
        shock_arrival_s: arrival,
        probe_upstream_mm: curtain.probe_upstream * 1e3,
        probe_downstream_mm: curtain.probe_downstream * 1e3,
        cloud_edges,
        ring_diagnostics: "not computed: geometry.kind = \"curtain\"",
        n_particles: packing.radius.len(),
        packing_source: packing.source.clone(),
        solid_volume_fraction: solid / curtain.slab_volume(),
        packing_fraction_area: packing.area_fraction,
        curtain_thickness_m: curtain.thickness,
        channel_width_m: curtain.channel_width,
        gap_height_m: curtain.gap_height,
        energy_budget_error: energy.budget_error(),
        coupling_work_mismatch: (energy.external_work - gas.work_on_grains()).abs()
            / gas.work_on_grains().abs().max(f64::MIN_POSITIVE),
        t_star_s: t_star,
        dt_s: dt,
        steps: system.steps(),
        end_time_s: system.time(),
        wall_time_s: wall.elapsed().as_secs_f64(),
        dem_seconds: system.timings().force_integrate,
        threads: rayon::current_num_threads(),
        mode: loading.summary(),
    };
    if case.output.plots {
        write_plots(&opts.out_dir, &rec, &summary, arrival)?;
    }
    crate::output::summary::write_summary(&opts.out_dir, &summary)?;
    match stop {
        Stop::Failed(why) => Err(Error::Run(format!(
            "{why}; outputs so far are in {}",
            opts.out_dir.display()
        ))),
        _ => Ok(CurtainReport {
            summary,
            out_dir: opts.out_dir.clone(),
        }),
    }
}

/// The cloud's edges at the first sample at or after each multiple of
/// `interval` (s) from the arrival `t_a` (s); x in m → mm, t in s → µs
/// after the arrival.
pub fn cloud_edges(t: &[f64], p01: &[f64], p99: &[f64], t_a: f64, interval: f64) -> Vec<CloudEdge> {
    let mut out = Vec::new();
    let mut next = t_a;
    for (k, &tk) in t.iter().enumerate() {
        if tk >= next {
            out.push(CloudEdge {
                t_us: (tk - t_a) * 1e6,
                p01_mm: p01[k] * 1e3,
                p99_mm: p99[k] * 1e3,
            });
            while next <= tk {
                next += interval;
            }
        }
    }
    out
}

/// `plots/cloud_edges.png` (p01, p99 in mm against t in µs after the
/// arrival) and `plots/probes.png` (p/p0 at both probes, with the plateaus).
fn write_plots(
    dir: &std::path::Path,
    rec: &Record,
    s: &CurtainSummary,
    arrival: Option<f64>,
) -> Result<()> {
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).map_err(|e| Error::io(&plots, e))?;
    let t_a = arrival.unwrap_or(0.0);
    let t_us: Vec<f64> = rec.time_s.iter().map(|t| (t - t_a) * 1e6).collect();
    let pts = |y: &[f64], scale: f64| -> Vec<(f64, f64)> {
        t_us.iter()
            .zip(y)
            .filter(|(a, b)| **a >= 0.0 && a.is_finite() && b.is_finite())
            .map(|(a, b)| (*a, b * scale))
            .collect()
    };
    LinePlot::new(format!("{}: cloud edges, M = {}", s.case, s.mach))
        .labels("t after arrival (µs)", "x from initial upstream face (mm)")
        .add(Series::new(
            "1st percentile",
            pts(&rec.column("x_p01"), 1e3),
        ))
        .add(Series::new(
            "99th percentile",
            pts(&rec.column("x_p99"), 1e3),
        ))
        .write_png(&plots.join("cloud_edges.png"))?;
    let p0 = s.ambient_pressure_pa;
    let all = |y: &[f64]| -> Vec<(f64, f64)> {
        t_us.iter()
            .zip(y)
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .map(|(a, b)| (*a, b / p0))
            .collect()
    };
    let mut plot = LinePlot::new(format!("{}: pressure probes, M = {}", s.case, s.mach))
        .labels("t after arrival (µs)", "p / p0")
        .add(Series::new(
            format!("upstream probe ({:.1} mm)", s.probe_upstream_mm),
            all(&rec.column("pressure_probe_upstream")),
        ))
        .add(Series::new(
            format!("downstream probe ({:.1} mm)", s.probe_downstream_mm),
            all(&rec.column("pressure_probe_downstream")),
        ));
    for (name, p) in [
        ("reflected plateau", s.plateaus.reflected),
        ("transmitted plateau", s.plateaus.transmitted),
    ] {
        if let Some(p) = p {
            let y = p.pressure / p0;
            plot = plot.add(Series::new(
                name,
                vec![
                    ((p.window_s[0] - t_a) * 1e6, y),
                    ((p.window_s[1] - t_a) * 1e6, y),
                ],
            ));
        }
    }
    plot.write_png(&plots.join("probes.png"))
}
