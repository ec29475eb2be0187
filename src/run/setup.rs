//! From a case to the objects the step loop drives: the ring packing, the
//! DEM system and the loading mode.

use std::path::Path;

use glam::DVec2;

use crate::case::{Case, LoadingModeName, SizeDistribution, SoundSpeed, DEFAULT_SOUND_SPEED};
use crate::output::h5::{H5File, H5Tree};
use crate::{Error, Result};

/// Ring geometry in metres, centred at the origin.
#[derive(Debug, Clone, Copy)]
pub struct Ring {
    /// Ring centre (m).
    pub centre: DVec2,
    /// D_in/2 (m).
    pub inner_radius: f64,
    /// D_out/2 (m).
    pub outer_radius: f64,
    /// Mean grain diameter d_p (m).
    pub grain_diameter: f64,
}

impl Ring {
    /// The ring a case describes.
    pub fn of(case: &Case) -> Ring {
        let d = case.geometry.grain_diameter;
        let inner = 0.5 * case.geometry.inner_diameter_dp * d;
        Ring {
            centre: DVec2::ZERO,
            inner_radius: inner,
            outer_radius: inner + case.geometry.width_dp * d,
            grain_diameter: d,
        }
    }
    /// Ring width w (m).
    pub fn width(&self) -> f64 {
        self.outer_radius - self.inner_radius
    }
    /// Annulus area (m²).
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * (self.outer_radius.powi(2) - self.inner_radius.powi(2))
    }
}

/// The sound speed D used for τ = t/(w/D), m/s, and how it was set.
#[derive(Debug, Clone, Copy)]
pub struct Scale {
    /// D (m/s).
    pub sound_speed: f64,
    /// True when D is to be measured from the compaction wave at the end of
    /// the run; `sound_speed` is then the provisional default used for the
    /// output cadence only.
    pub measured: bool,
}

impl Scale {
    pub fn of(case: &Case) -> Scale {
        match case.scaling.sound_speed {
            SoundSpeed::Fixed(v) => Scale {
                sound_speed: v,
                measured: false,
            },
            SoundSpeed::Keyword(_) => Scale {
                sound_speed: DEFAULT_SOUND_SPEED,
                measured: true,
            },
        }
    }
    /// How D was set, for outputs.
    pub fn describe(&self) -> String {
        if self.measured {
            "measured from the compaction-wave leading edge R_LJ(t)".into()
        } else {
            format!("fixed by the case: {} m/s", self.sound_speed)
        }
    }
}

/// A ring packing: grain centres and radii, plus where it came from.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Packing {
    /// Grain centres (m), in id order.
    pub position: Vec<DVec2>,
    /// Grain radii (m), in id order.
    pub radius: Vec<f64>,
    /// Σπr² / annulus area.
    pub area_fraction: f64,
    /// Where it came from ("generated, seed 7" or the file path).
    pub source: String,
}

impl Packing {
    /// Slab volume fraction: sphere volume over the slab one grain thick,
    /// Σ(4/3 π r³) / (A · d_p) (docs/model.md "Monolayer and the φ* check").
    pub fn slab_fraction(&self, ring: &Ring) -> f64 {
        let v: f64 = self
            .radius
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
            .sum();
        v / (ring.area() * ring.grain_diameter)
    }
}

/// Refuse a curtain case where only rings are handled (ring packings, the
/// ring run loop).
pub fn require_ring(case: &Case) -> Result<()> {
    match case.geometry.kind {
        crate::case::SceneKind::Ring => Ok(()),
        crate::case::SceneKind::Curtain => Err(Error::Invalid(
            "key `geometry.kind` = \"curtain\": this needs a ring; a curtain places its grains \
             when it runs (`shockjet run`, docs/curtain.md)"
                .into(),
        )),
    }
}

/// Generate the case's packing (without DEM relaxation).
pub fn generate_packing(case: &Case) -> Result<Packing> {
    require_ring(case)?;
    let ring = Ring::of(case);
    let d = ring.grain_diameter;
    let diameters = match case.geometry.size_distribution {
        SizeDistribution::Uniform { spread } => {
            dem::packing::Diameters::Uniform { mean: d, spread }
        }
        SizeDistribution::Monodisperse => dem::packing::Diameters::Monodisperse { d },
    };
    let spec = dem::packing::RingSpec {
        centre: ring.centre,
        inner_radius: ring.inner_radius,
        outer_radius: ring.outer_radius,
        diameters,
        target_area_fraction: case.packing.target_area_fraction,
        seed: case.packing.seed,
        overlap_tolerance: 1e-6,
    };
    let p =
        dem::packing::generate_ring(&spec).map_err(|e| Error::Invalid(format!("packing: {e}")))?;
    Ok(Packing {
        position: p.position,
        radius: p.radius,
        area_fraction: p.area_fraction,
        source: format!("generated, seed {}", case.packing.seed),
    })
}

/// The packing a run uses: the case's `packing.file` if set (made by
/// `shockjet pack`, already relaxed), else generated and relaxed now.
pub fn packing_for(case: &Case) -> Result<Packing> {
    require_ring(case)?;
    match &case.packing.file {
        Some(path) => load_packing(path, case),
        None => {
            let mut p = generate_packing(case)?;
            relax_packing(case, &mut p)?;
            Ok(p)
        }
    }
}

/// What the DEM relaxation did.
#[derive(Debug, Clone, Copy)]
pub struct Relaxation {
    /// DEM steps run.
    pub steps: u64,
    /// Translational + rotational kinetic energy at the end (J).
    pub kinetic_energy: f64,
    /// Coordination number at the end.
    pub contacts_per_particle: f64,
}

/// DEM steps between kinetic-energy checks in [`relax_packing`].
const RELAX_CHECK_STEPS: u64 = 200;

/// Relax a packing with the case's DEM model and no load "until the kinetic
/// energy of assembly ceases to decrease" (paper Sec. 2): run in chunks of
/// `RELAX_CHECK_STEPS`, stop once the kinetic energy has not reached a new
/// minimum for `packing.relax_patience` chunks (or is exactly zero), or after
/// `packing.relax_max_steps`. The generator leaves no overlaps, so this
/// usually confirms a force-free state; with residual overlaps it lets them
/// push apart and dissipate. Positions are updated in place.
pub fn relax_packing(case: &Case, packing: &mut Packing) -> Result<Relaxation> {
    let mut system = build_system(case, packing)?;
    let mut best = f64::INFINITY;
    let mut since_best = 0;
    let mut steps = 0;
    let mut kinetic;
    loop {
        system
            .advance(RELAX_CHECK_STEPS)
            .map_err(|e| Error::Run(format!("packing relaxation: {e}")))?;
        system
            .synchronize()
            .map_err(|e| Error::Run(format!("packing relaxation: {e}")))?;
        steps += RELAX_CHECK_STEPS;
        kinetic = system.kinetic_energy() + system.rotational_energy();
        if kinetic < best {
            best = kinetic;
            since_best = 0;
        } else {
            since_best += 1;
        }
        if kinetic == 0.0
            || since_best >= case.packing.relax_patience
            || steps >= case.packing.relax_max_steps
        {
            break;
        }
    }
    let p = system.particles();
    packing.position = p.to_original_order(&p.position);
    Ok(Relaxation {
        steps,
        kinetic_energy: kinetic,
        contacts_per_particle: system.contacts_per_particle(),
    })
}

/// Add the `/packing` group (positions, radii, ring geometry attributes) to
/// an HDF5 tree: shared by packing files and run files, so that a run file's
/// `/packing` can be read back with [`load_packing`].
pub fn write_packing_group(t: &mut H5Tree, case: &Case, packing: &Packing) -> Result<()> {
    let ring = Ring::of(case);
    let pos: Vec<[f64; 2]> = packing.position.iter().map(|x| x.to_array()).collect();
    t.write_vec2("packing/position", &pos)?;
    t.write_1d("packing/radius", packing.radius.clone())?;
    t.set_attr("packing", "inner_radius_m", ring.inner_radius)?;
    t.set_attr("packing", "outer_radius_m", ring.outer_radius)?;
    t.set_attr("packing", "grain_diameter_m", ring.grain_diameter)?;
    t.set_attr("packing", "area_fraction", packing.area_fraction)?;
    t.set_attr("packing", "slab_fraction", packing.slab_fraction(&ring))?;
    t.set_attr("packing", "seed", case.packing.seed as i64)?;
    t.set_attr("packing", "source", packing.source.as_str())?;
    t.write_text("case/text", &case.source_text)
}

/// Write a packing to an HDF5 file (`/packing/...`, `/case/text`), atomically.
pub fn save_packing(path: &Path, case: &Case, packing: &Packing) -> Result<()> {
    let mut t = H5Tree::new();
    write_packing_group(&mut t, case, packing)?;
    t.write_atomic(path)
}

/// Read a packing written by [`save_packing`] (or the `/packing` group of a
/// run file) and check it matches the case's ring.
pub fn load_packing(path: &Path, case: &Case) -> Result<Packing> {
    let f = H5File::open(path)?;
    let pos = f.read_vec2("packing/position")?;
    let radius = f.read_1d::<f64>("packing/radius")?;
    if pos.len() != radius.len() || pos.is_empty() {
        return Err(Error::Invalid(format!(
            "{}: /packing/position has {} rows and /packing/radius {} entries; need equal, non-zero",
            path.display(),
            pos.len(),
            radius.len()
        )));
    }
    let ring = Ring::of(case);
    for (name, want) in [
        ("inner_radius_m", ring.inner_radius),
        ("outer_radius_m", ring.outer_radius),
    ] {
        let got = f.attr_f64("packing", name)?;
        if (got - want).abs() > 1e-9 * want {
            return Err(Error::Invalid(format!(
                "{}: packing attribute {name} = {got} m does not match the case geometry ({want} m)",
                path.display()
            )));
        }
    }
    let position: Vec<DVec2> = pos.iter().map(|p| DVec2::from(*p)).collect();
    let area: f64 = radius.iter().map(|r| std::f64::consts::PI * r * r).sum();
    Ok(Packing {
        position,
        radius,
        area_fraction: area / ring.area(),
        source: path.display().to_string(),
    })
}

/// Case material → DEM material.
fn material(m: &crate::case::MaterialSpec, wall: bool) -> dem::Material {
    dem::Material {
        density: m.density,
        young: m.young,
        poisson: m.poisson,
        restitution: m.restitution,
        friction: m.friction,
        is_wall: wall,
    }
}

/// Time step: `dt_fraction` × min(Rayleigh time of the smallest grain,
/// Hertz time of a self-collision of the smallest grain at `hertz_v_max`),
/// with the softened Young's modulus (paper Eq. A.9).
pub fn time_step(case: &Case, radius: &[f64]) -> f64 {
    let m = &case.materials.particle;
    let young = m.young / case.contact.softening;
    let r_min = radius.iter().cloned().fold(f64::INFINITY, f64::min);
    let rayleigh = dem::rayleigh_time(r_min, m.density, young, m.poisson);
    let mass = 4.0 / 3.0 * std::f64::consts::PI * r_min.powi(3) * m.density;
    let young_eff = young / (2.0 * (1.0 - m.poisson * m.poisson));
    let hertz = dem::hertz_time(0.5 * mass, 0.5 * r_min, young_eff, case.time.hertz_v_max);
    case.time.dt_fraction * rayleigh.min(hertz)
}

/// The DEM system of a case on a packing: particles at rest, no walls (the
/// monolayer lies between frictionless plates, which exert no in-plane force).
pub fn build_system(case: &Case, packing: &Packing) -> Result<dem::System> {
    build_system_with_walls(case, packing, vec![])
}

/// The DEM system of a case on a packing with `walls` (material index 1 is
/// `materials.wall`, 0 the particles'): particles at rest.
pub fn build_system_with_walls(
    case: &Case,
    packing: &Packing,
    walls: Vec<dem::walls::Wall>,
) -> Result<dem::System> {
    let particle = material(&case.materials.particle, false);
    let wall = material(&case.materials.wall, true);
    let particles = dem::ParticleSet::from_positions(&packing.position, &packing.radius, &particle);
    let law = dem::HertzMindlin {
        tangential_damping: match case.contact.tangential_damping {
            crate::case::TangentialDamping::EightG => dem::TangentialDamping::Liggghts8G,
            crate::case::TangentialDamping::TwoG => dem::TangentialDamping::Paper2G,
        },
        clamp_attractive: case.contact.clamp_attractive,
        coulomb_cap: case.contact.coulomb_cap.into(),
        slip_arm: case.contact.slip_arm.into(),
    };
    let params = dem::DemParams {
        dt: Some(time_step(case, &packing.radius)),
        dt_fraction: case.time.dt_fraction,
        skin: case.contact.skin_dp * case.geometry.grain_diameter,
        softening: case.contact.softening,
        track_energy: true,
        skip_resting: case.contact.skip_resting,
        cell_order: case.contact.cell_order.into(),
        ..dem::DemParams::default()
    };
    dem::System::with_law(particles, vec![particle, wall], walls, params, law)
        .map_err(|e| Error::Invalid(format!("DEM set-up: {e}")))
}

/// The overpressure history Δp0(t) a case loads with, and where it came
/// from: `inflow.mach` through `inflow.mapping` (a step) when given, else
/// `loading.overpressure`.
pub fn effective_overpressure(case: &Case) -> Result<(coupling::OverpressureHistory, String)> {
    match case.inflow.mach {
        None => Ok((
            case.loading.overpressure.clone().ok_or_else(|| {
                Error::Invalid("key `loading.overpressure`: required for a ring".into())
            })?,
            "loading.overpressure".to_string(),
        )),
        Some(mach) => {
            let mapping = gas::shock::MachToOverpressure::from_name(&case.inflow.mapping)
                .map_err(|e| Error::Invalid(format!("key `inflow.mapping`: {e}")))?;
            let dp = mapping
                .overpressure(mach, ambient_gas(case))
                .map_err(|e| Error::Invalid(format!("key `inflow.mach` = {mach}: {e}")))?;
            let h = coupling::OverpressureHistory::step(dp)
                .map_err(|e| Error::Invalid(format!("key `inflow.mach` = {mach}: {e}")))?;
            Ok((
                h,
                format!(
                    "inflow.mach = {mach} via {} (loading.overpressure not used)",
                    mapping.name()
                ),
            ))
        }
    }
}

/// The ambient gas of the case's `[gas]` table.
pub fn ambient_gas(case: &Case) -> gas::shock::AmbientGas {
    gas::shock::AmbientGas {
        pressure: case.gas.ambient_pressure,
        temperature: case.gas.ambient_temperature,
        gas_constant: case.gas.gas_constant,
        gamma: case.gas.gamma,
    }
}

/// The loading mode of a case (the switch between the paper's cusp loading
/// and the gas solver; docs/model.md "Cusp loading and exposure", docs/gas-model.md
/// "Coupled mode").
pub fn build_loading(case: &Case, system: &dem::System) -> Result<coupling::LoadingMode> {
    let (pressure, _) = effective_overpressure(case)?;
    match case.loading.mode {
        LoadingModeName::Force => {
            let ring = Ring::of(case);
            let mut params = coupling::CuspLoadingParams::new(ring.centre, pressure);
            params.exposure_interval = case.loading.exposure_interval;
            params.exposure = case.loading.exposure.clone();
            let p = system.particles();
            let cusp = coupling::CuspLoading::new(params, &p.position, &p.radius, &p.id)
                .map_err(|e| Error::Invalid(format!("loading: {e}")))?;
            Ok(coupling::LoadingMode::Force(cusp))
        }
        LoadingModeName::Coupled | LoadingModeName::OneWay => {
            let coupling = if case.loading.mode == LoadingModeName::Coupled {
                coupling::Coupling::TwoWay
            } else {
                coupling::Coupling::OneWay
            };
            let g = build_gas_coupling(case, system, pressure, coupling)?;
            Ok(coupling::LoadingMode::Gas(Box::new(g)))
        }
    }
}

/// The gas domain of a ring case: r_0, r_far (m), cells in r and θ.
#[derive(Debug, Clone, Copy)]
pub struct GasDomain {
    pub tube_radius: f64,
    pub far_radius: f64,
    pub n_r: usize,
    /// Azimuthal cells of the polar grid (1 when axisymmetric; with
    /// `gas.azimuthal = "adaptive"` the grid after the switch).
    pub n_theta: usize,
    /// `gas.azimuthal = "adaptive"`: the run starts on the radial grid
    /// (n_θ = 1, the same radial faces) and switches to `n_theta`.
    pub adaptive: bool,
    /// Gap height H = d_p + Δh (m).
    pub gap_height: f64,
}

impl GasDomain {
    pub fn of(case: &Case) -> GasDomain {
        let ring = Ring::of(case);
        let gs = &case.gas;
        let d = ring.grain_diameter;
        let tube_radius = gs.tube_radius.unwrap_or(0.5 * ring.inner_radius);
        let far_radius = ring.outer_radius + gs.far_field_widths * ring.width();
        let cell = gs.cell_dp * d;
        let n_r = ((far_radius - tube_radius) / cell).ceil().max(2.0) as usize;
        let n_theta = match gs.azimuthal {
            crate::case::Azimuthal::Axisymmetric => 1,
            crate::case::Azimuthal::Polar | crate::case::Azimuthal::Adaptive => {
                gs.n_theta.map(|n| n as usize).unwrap_or_else(|| {
                    ((std::f64::consts::PI * case.geometry.inner_diameter_dp / gs.cell_dp).ceil()
                        as usize)
                        .clamp(8, 8192)
                })
            }
        };
        GasDomain {
            tube_radius,
            far_radius,
            n_r,
            n_theta,
            adaptive: gs.azimuthal == crate::case::Azimuthal::Adaptive,
            gap_height: d + gs.gap_extra,
        }
    }
}

/// The error of a gas set-up step `what` (a case key or a part of the set-up).
pub(crate) fn gas_setup_error(what: &str, e: impl std::fmt::Display) -> Error {
    Error::Invalid(format!("gas set-up ({what}): {e}"))
}

/// The inflow of `inflow.mach = M`: the constant Rankine–Hugoniot state
/// behind an incident shock of Mach M into the case's ambient gas.
pub(crate) fn incident_shock_inflow(case: &Case, mach: f64) -> Result<gas::InflowDrive> {
    gas::InflowDrive::incident_shock(mach, &ambient_gas(case))
        .map_err(|e| Error::Invalid(format!("key `inflow.mach` = {mach}: {e}")))
}

/// The gas solver of a gas mode on `grid`: the gas at rest at the ambient
/// state, the inflow `drive` at the inner end, the non-reflecting ambient
/// outflow at the outer end, `gas.cfl` and `gas.gamma`.
pub(crate) fn gas_solver_at_rest(
    case: &Case,
    grid: gas::Grid,
    drive: gas::InflowDrive,
) -> Result<gas::GasSolver> {
    let gs = &case.gas;
    let at_rest = ambient_gas(case).primitive();
    let boundaries = gas::Boundaries {
        inner: gas::Boundary::Inflow(drive),
        outer: gas::Boundary::AmbientOutflow(at_rest),
    };
    let scheme = gas::SchemeConfig {
        cfl: gs.cfl,
        ..gas::SchemeConfig::default()
    };
    let gamma = gas::IdealGas::new(gs.gamma).map_err(|e| gas_setup_error("gas.gamma", e))?;
    let initial = vec![at_rest; grid.cells()];
    gas::GasSolver::new(grid, gamma, scheme, boundaries, &initial, None)
        .map_err(|e| gas_setup_error("solver", e))
}

/// The transfer operator on `grid` for grains of mean diameter `d_p` (m),
/// cells of gas volume `depth`, grid origin `origin` (m), with the case's
/// smoothing width and α floor.
pub(crate) fn transfer_for(
    case: &Case,
    grid: &gas::Grid,
    d_p: f64,
    depth: coupling::transfer::CellDepth,
    origin: DVec2,
) -> Result<coupling::transfer::Transfer> {
    let gs = &case.gas;
    let params = coupling::transfer::TransferParams {
        width: gs.filter_width_dp * d_p,
        filter_steps: coupling::transfer::DEFAULT_FILTER_STEPS,
        depth,
        origin,
        alpha_min: gs.alpha_min,
        solver: coupling::transfer::FilterSolver::default(),
    };
    coupling::transfer::Transfer::new(grid, params)
        .map_err(|e| gas_setup_error("transfer, gas.filter_width_dp", e))
}

/// The coupling parameters of the case's `[gas]` table for `mode`, the
/// diagnostics' direction `forward` and the radial → polar `switch`.
pub(crate) fn coupling_params(
    case: &Case,
    mode: coupling::Coupling,
    forward: coupling::Forward,
    switch: Option<coupling::AzimuthalSwitch>,
) -> coupling::GasCouplingParams {
    let gs = &case.gas;
    coupling::GasCouplingParams {
        coupling: mode,
        drag: gs.drag,
        pressure_gradient: gs.pressure_gradient_force,
        added_mass: gs.added_mass,
        viscosity: coupling::drag::Sutherland::AIR,
        gas_constant: gs.gas_constant,
        max_subcycles: gs.max_subcycles,
        forward,
        azimuthal_switch: switch,
    }
}

/// Gas solver, transfer operator and coupling parameters of a gas mode.
fn build_gas_coupling(
    case: &Case,
    system: &dem::System,
    pressure: coupling::OverpressureHistory,
    mode: coupling::Coupling,
) -> Result<coupling::GasCoupling> {
    let gs = &case.gas;
    let ring = Ring::of(case);
    let dom = GasDomain::of(case);
    // The adaptive run starts on the radial grid of the same radial faces.
    let grid = gas::Grid::polar(
        dom.tube_radius,
        dom.far_radius,
        dom.n_r,
        if dom.adaptive { 1 } else { dom.n_theta },
        gas::RadialSpacing::Uniform,
    )
    .map_err(|e| gas_setup_error("grid", e))?;
    let drive = match case.inflow.mach {
        Some(mach) => incident_shock_inflow(case, mach)?,
        None => gas::InflowDrive::Overpressure {
            history: pressure,
            ambient: ambient_gas(case).primitive(),
        },
    };
    let solver = gas_solver_at_rest(case, grid.clone(), drive)?;
    let transfer = transfer_for(
        case,
        &grid,
        ring.grain_diameter,
        coupling::transfer::CellDepth::Gap {
            height: dom.gap_height,
        },
        ring.centre,
    )?;
    let forward = coupling::Forward::Radial {
        centre: ring.centre,
        inner_radius: ring.inner_radius,
        outer_radius: ring.outer_radius,
    };
    let switch = dom.adaptive.then(|| coupling::AzimuthalSwitch {
        n_theta: dom.n_theta,
        threshold: gs.switch_threshold_dp(),
    });
    let params = coupling_params(case, mode, forward, switch);
    coupling::GasCoupling::new(params, solver, transfer, system)
        .map_err(|e| Error::Invalid(format!("gas set-up: {e}")))
}
