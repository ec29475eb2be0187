//! The typed case-file schema. Every table rejects unknown keys; every field
//! not given takes the documented default (the paper's value where one exists).

use serde::{Deserialize, Serialize};

/// A whole run description. See `cases/*.toml` for annotated examples.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Free-form case name, copied into every output.
    #[serde(default = "default_name")]
    pub name: String,
    pub geometry: Geometry,
    #[serde(default)]
    pub packing: Packing,
    #[serde(default)]
    pub materials: Materials,
    #[serde(default)]
    pub contact: Contact,
    pub time: TimeControl,
    pub loading: Loading,
    /// Incident shock: an optional Mach number and how it maps to Δp0.
    #[serde(default)]
    pub inflow: Inflow,
    /// The gas solver of the gas modes (`loading.mode = "coupled"`,
    /// `"one-way"`); ignored in the force mode.
    #[serde(default)]
    pub gas: GasSection,
    #[serde(default)]
    pub scaling: Scaling,
    #[serde(default)]
    pub output: Output,
    #[serde(default)]
    pub diagnostics: Diagnostics,
    /// The resolved case text (after `--set` overrides); filled by the loader.
    #[serde(skip)]
    pub source_text: String,
}

fn default_name() -> String {
    "case".into()
}

/// The scene: a ring (paper Sec. 2; D_in = D̂_in·d_p, w = ŵ·d_p, the
/// default) or a planar particle curtain in a shock tube (`kind =
/// "curtain"`, docs/curtain.md). Ring keys are refused for a curtain and
/// curtain keys for a ring.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// "ring" (default) or "curtain".
    #[serde(default)]
    pub kind: SceneKind,
    /// D̂_in: ring inner diameter in grain diameters (paper: 200–1600);
    /// required for a ring (NaN when not given).
    #[serde(default = "unset")]
    pub inner_diameter_dp: f64,
    /// ŵ: ring width (D_out − D_in)/2 in grain diameters (paper: 400);
    /// required for a ring (NaN when not given).
    #[serde(default = "unset")]
    pub width_dp: f64,
    /// d_p: mean grain diameter, m (paper ≈ 50 µm).
    #[serde(default = "default_grain_diameter")]
    pub grain_diameter: f64,
    /// Grain size distribution.
    #[serde(default)]
    pub size_distribution: SizeDistribution,
    /// Curtain: thickness along the shock (x) in d_p, in [1, 1e4]
    /// (default 20).
    #[serde(default)]
    pub thickness_dp: Option<f64>,
    /// Curtain: channel width between the two frictionless side walls (y)
    /// in d_p, in [4, 1e4] (default 80: about 640 grains at 21 %, so the
    /// 1st and 99th percentiles of x each have ~6 grains beyond them).
    #[serde(default)]
    pub height_dp: Option<f64>,
    /// Curtain: solid volume fraction φ of the spheres in the curtain's slab
    /// (thickness × channel width × gap H), in (0, 0.5] (default 0.21).
    #[serde(default)]
    pub solid_volume_fraction: Option<f64>,
    /// Curtain: gas length upstream of the curtain (x_min = −upstream) in
    /// d_p, in [20, 1e5] (default 400).
    #[serde(default)]
    pub upstream_dp: Option<f64>,
    /// Curtain: gas length downstream of the curtain's downstream face in
    /// d_p, in [20, 1e5] (default 600).
    #[serde(default)]
    pub downstream_dp: Option<f64>,
}

/// The scene of a case.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SceneKind {
    /// The paper's granular ring in a radial Hele-Shaw cell.
    #[default]
    Ring,
    /// A planar particle curtain in a shock tube (planar 1D gas).
    Curtain,
}

fn unset() -> f64 {
    f64::NAN
}

fn default_grain_diameter() -> f64 {
    50e-6
}

/// Grain diameter distribution around d_p.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "kebab-case")]
pub enum SizeDistribution {
    /// Uniform in d ∈ [d_p(1 − spread), d_p(1 + spread)] (default ±20 %, docs/model.md "Geometry and scales").
    Uniform { spread: f64 },
    /// All grains of diameter d_p.
    Monodisperse,
}

impl Default for SizeDistribution {
    fn default() -> Self {
        SizeDistribution::Uniform { spread: 0.2 }
    }
}

/// How the initial ring packing is made (or where it is read from).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Packing {
    /// Seed of the random packing generator (radii and positions).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Target area fraction of the relaxed packing (must be looser than the
    /// shock-jammed band, φ*_area ≈ 0.82 for a monolayer).
    #[serde(default = "default_target_area_fraction")]
    pub target_area_fraction: f64,
    /// A packing saved by `shockjet pack` (HDF5); when set, geometry and seed
    /// are taken from it and must match the case.
    #[serde(default)]
    pub file: Option<std::path::PathBuf>,
    /// Relaxation stops when the kinetic energy has not decreased for this many
    /// checks (paper: "until the kinetic energy ceases to decrease").
    #[serde(default = "default_relax_patience")]
    pub relax_patience: u32,
    /// Upper bound on relaxation steps.
    #[serde(default = "default_relax_max_steps")]
    pub relax_max_steps: u64,
}

fn default_seed() -> u64 {
    1
}
fn default_target_area_fraction() -> f64 {
    0.75
}
fn default_relax_patience() -> u32 {
    5
}
fn default_relax_max_steps() -> u64 {
    200_000
}

impl Default for Packing {
    fn default() -> Self {
        Packing {
            seed: default_seed(),
            target_area_fraction: default_target_area_fraction(),
            file: None,
            relax_patience: default_relax_patience(),
            relax_max_steps: default_relax_max_steps(),
        }
    }
}

/// Material constants (paper Table 2). Any field left out of the case file
/// keeps its Table 2 value, so `[materials.particle] young = 7.19e9` changes
/// only Y.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(from = "MaterialsInput", into = "MaterialsInput")]
pub struct Materials {
    pub particle: MaterialSpec,
    pub wall: MaterialSpec,
}

impl Default for Materials {
    fn default() -> Self {
        Materials {
            particle: MaterialSpec::quartz(),
            wall: MaterialSpec::steel(),
        }
    }
}

/// The `[materials]` table as written: every field optional.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialsInput {
    #[serde(default)]
    particle: MaterialInput,
    #[serde(default)]
    wall: MaterialInput,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialInput {
    density: Option<f64>,
    young: Option<f64>,
    poisson: Option<f64>,
    restitution: Option<f64>,
    friction: Option<f64>,
}

impl MaterialInput {
    fn over(self, base: MaterialSpec) -> MaterialSpec {
        MaterialSpec {
            density: self.density.unwrap_or(base.density),
            young: self.young.unwrap_or(base.young),
            poisson: self.poisson.unwrap_or(base.poisson),
            restitution: self.restitution.unwrap_or(base.restitution),
            friction: self.friction.unwrap_or(base.friction),
        }
    }
}

impl From<MaterialSpec> for MaterialInput {
    fn from(m: MaterialSpec) -> Self {
        MaterialInput {
            density: Some(m.density),
            young: Some(m.young),
            poisson: Some(m.poisson),
            restitution: Some(m.restitution),
            friction: Some(m.friction),
        }
    }
}

impl From<MaterialsInput> for Materials {
    fn from(m: MaterialsInput) -> Self {
        Materials {
            particle: m.particle.over(MaterialSpec::quartz()),
            wall: m.wall.over(MaterialSpec::steel()),
        }
    }
}

impl From<Materials> for MaterialsInput {
    fn from(m: Materials) -> Self {
        MaterialsInput {
            particle: m.particle.into(),
            wall: m.wall.into(),
        }
    }
}

/// One material.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Density ρ, kg/m³.
    pub density: f64,
    /// Young's modulus Y, Pa.
    pub young: f64,
    /// Poisson ratio ν, −1 < ν < 0.5.
    pub poisson: f64,
    /// Coefficient of restitution e, 0 < e ≤ 1.
    pub restitution: f64,
    /// Sliding friction coefficient μ ≥ 0.
    pub friction: f64,
}

impl MaterialSpec {
    /// Quartz sand, paper Table 2.
    pub fn quartz() -> Self {
        MaterialSpec {
            density: 2700.0,
            young: 71.9e9,
            poisson: 0.3,
            restitution: 0.7,
            friction: 0.7,
        }
    }
    /// Steel walls, paper Table 2.
    pub fn steel() -> Self {
        MaterialSpec {
            density: 7800.0,
            young: 200e9,
            poisson: 0.27,
            restitution: 0.9,
            friction: 0.3,
        }
    }
}

/// Contact-law options (docs/model.md "Contact law").
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    /// Stiffness softening κ ≥ 1: Y → Y/κ for all materials. Speeds up runs
    /// (dt ∝ Y^(−1/2) for the Rayleigh estimate); its effect is measured in
    /// docs/reproduction.md.
    #[serde(default = "one")]
    pub softening: f64,
    /// Tangential damping stiffness S_t: "8g" (LIGGGHTS, default) or "2g"
    /// (as printed in the paper's Eq. A.7).
    #[serde(default)]
    pub tangential_damping: TangentialDamping,
    /// Clamp the normal force at zero (no attractive tail). Off by default so
    /// that the realised restitution equals `e` exactly.
    #[serde(default)]
    pub clamp_attractive: bool,
    /// Normal force of the Coulomb cap: "elastic" (μ|k_n δ_n|, the paper's, docs/model.md "Coulomb cap",
    /// default) or "total" (μ|f_n| with its damping, as LAMMPS `pair granular`).
    #[serde(default)]
    pub coulomb_cap: CoulombCapName,
    /// The spins' lever arm in the slip velocity: "contact-point" (r − δ/2, the
    /// torque's arm, default) or "radius" (r, as LAMMPS and LIGGGHTS).
    #[serde(default)]
    pub slip_arm: SlipArmName,
    /// Verlet skin as a fraction of d_p.
    #[serde(default = "default_skin")]
    pub skin_dp: f64,
    /// Leave whole chunks of grains that are exactly at rest with no possible
    /// contact alone (ahead of the compaction front): they cost nothing. Exact:
    /// the run is bitwise the same without it (tested); on by default.
    #[serde(default = "yes")]
    pub skip_resting: bool,
    /// Storage order of the grains after a spatial sort: "rows" (cells row-major
    /// across the box, default) or "tiles" (square patches of 32² cells, so that
    /// a chunk of grains ahead of the front sleeps as a whole; for large rings).
    /// Both exact; the order of floating-point sums differs.
    #[serde(default)]
    pub cell_order: CellOrderName,
}

/// Names of [`dem::CellOrder`] in case files.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CellOrderName {
    #[default]
    Rows,
    Tiles,
}

impl From<CellOrderName> for dem::CellOrder {
    fn from(o: CellOrderName) -> Self {
        match o {
            CellOrderName::Rows => dem::CellOrder::Rows,
            CellOrderName::Tiles => dem::CellOrder::Tiles,
        }
    }
}

fn one() -> f64 {
    1.0
}
fn default_skin() -> f64 {
    0.1
}

impl Default for Contact {
    fn default() -> Self {
        Contact {
            softening: 1.0,
            tangential_damping: TangentialDamping::default(),
            clamp_attractive: false,
            coulomb_cap: CoulombCapName::default(),
            slip_arm: SlipArmName::default(),
            skin_dp: default_skin(),
            skip_resting: true,
            cell_order: CellOrderName::default(),
        }
    }
}

/// Choice of S_t in the tangential damping coefficient.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum TangentialDamping {
    /// S_t = 8 G* √(R* δ_n) (LIGGGHTS).
    #[default]
    #[serde(rename = "8g")]
    EightG,
    /// S_t = 2 G* √(R* δ_n) (paper's Eq. A.7 as printed).
    #[serde(rename = "2g")]
    TwoG,
}

/// Choice of the normal force in the Coulomb cap (`contact.coulomb_cap`, and
/// `--coulomb-cap` of `bench dem` and `collide`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
pub enum CoulombCapName {
    /// μ |k_n δ_n| (paper; docs/model.md "Coulomb cap").
    #[default]
    #[serde(rename = "elastic")]
    Elastic,
    /// μ |f_n|, damping included (LAMMPS `pair granular`).
    #[serde(rename = "total")]
    Total,
}

/// Choice of the spins' lever arm in the slip velocity (`contact.slip_arm`, and
/// `--slip-arm` of `bench dem` and `collide`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
pub enum SlipArmName {
    /// r − δ_n/2, the contact point in the middle of the overlap.
    #[default]
    #[serde(rename = "contact-point")]
    ContactPoint,
    /// r, the radius (LAMMPS, LIGGGHTS).
    #[serde(rename = "radius")]
    Radius,
}

impl From<CoulombCapName> for dem::CoulombCap {
    fn from(c: CoulombCapName) -> Self {
        match c {
            CoulombCapName::Elastic => dem::CoulombCap::ElasticNormal,
            CoulombCapName::Total => dem::CoulombCap::TotalNormal,
        }
    }
}

impl From<SlipArmName> for dem::SlipArm {
    fn from(a: SlipArmName) -> Self {
        match a {
            SlipArmName::ContactPoint => dem::SlipArm::ContactPoint,
            SlipArmName::Radius => dem::SlipArm::Radius,
        }
    }
}

/// Time control.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeControl {
    /// dt as a fraction of min(Rayleigh, Hertz) time (paper: < 1 %).
    #[serde(default = "default_dt_fraction")]
    pub dt_fraction: f64,
    /// End of the run in scaled time τ (exclusive with `end_time`).
    #[serde(default)]
    pub end_tau: Option<f64>,
    /// End of the run in seconds (exclusive with `end_tau`).
    #[serde(default)]
    pub end_time: Option<f64>,
    /// Maximum relative collision speed used in the Hertz time estimate, m/s.
    #[serde(default = "default_v_max")]
    pub hertz_v_max: f64,
}

fn default_dt_fraction() -> f64 {
    0.01
}
fn default_v_max() -> f64 {
    10.0
}

/// Loading: the switch between the paper's force (cusp) loading and the
/// coupled gas solver. Both modes read the same overpressure history, so a
/// comparison changes `mode` and nothing else.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Loading {
    /// "force" (paper's cusp loading), "coupled" (gas solver, both ways) or
    /// "one-way" (the gas acts on the grains, the grains on the gas only
    /// through α).
    pub mode: LoadingModeName,
    /// Overpressure history Δp0(t) at the cavity / tube exit, Pa
    /// (`kind = "step" | "step-exponential" | "table"`, see
    /// `coupling::OverpressureHistory`); required for a ring, refused for a
    /// curtain (its shock is `inflow.mach`).
    #[serde(default)]
    pub overpressure: Option<coupling::OverpressureHistory>,
    /// Recompute the exposed set every this many DEM steps (force mode).
    #[serde(default = "default_exposure_interval")]
    pub exposure_interval: u64,
    /// Exposure model of the cusp loading (`coupling::ExposureParams`:
    /// `throat_fraction`, `reference_diameter`, `band_margin`, and `force`,
    /// what an exposed grain is pushed with: `"paper"`, the default, or
    /// `"net-pressure"`).
    #[serde(default)]
    pub exposure: coupling::ExposureParams,
}

fn default_exposure_interval() -> u64 {
    coupling::loading::DEFAULT_EXPOSURE_INTERVAL
}

/// Loading mode name as written in the case file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LoadingModeName {
    Force,
    Coupled,
    OneWay,
}

impl LoadingModeName {
    pub fn as_str(&self) -> &'static str {
        match self {
            LoadingModeName::Force => "force",
            LoadingModeName::Coupled => "coupled",
            LoadingModeName::OneWay => "one-way",
        }
    }
}

/// The incident shock. With `mach` set, it defines the load of every mode:
/// the force mode's Δp0 is `mapping(mach)` (a step; `loading.overpressure`
/// is then not used, and every output says so), and the gas modes' inflow
/// at the tube radius is the Rankine–Hugoniot state behind a shock of that
/// Mach number. Without it, both modes take `loading.overpressure`: the
/// force mode as the load, the gas modes as the static overpressure behind
/// the shock entering at the tube radius.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inflow {
    /// Incident shock Mach number (–), in (1, 5].
    #[serde(default)]
    pub mach: Option<f64>,
    /// Mach → Δp0 reading: "rankine-hugoniot" (default; p2 − p1 behind the
    /// incident shock), "rankine-hugoniot-reflected", "xue2018-measured"
    /// (the paper's quoted pairs), "shock-tube-driver" (Δp0 read as the
    /// driver overpressure of the ideal shock tube); see docs/model.md.
    #[serde(default = "default_mapping")]
    pub mapping: String,
}

fn default_mapping() -> String {
    "rankine-hugoniot".into()
}

impl Default for Inflow {
    fn default() -> Self {
        Inflow {
            mach: None,
            mapping: default_mapping(),
        }
    }
}

/// The gas solver of the gas modes. Lengths in grain diameters d_p unless
/// the key says m.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GasSection {
    /// Radial cell size in d_p (unresolved CFD-DEM wants a few d_p), in
    /// [0.5, 100].
    #[serde(default = "default_cell_dp")]
    pub cell_dp: f64,
    /// "polar" (2D r-θ), "axisymmetric" (1D radial, n_θ = 1) or "adaptive"
    /// (1D radial while the ring is azimuthally uniform, then polar; see
    /// `switch_threshold_dp`).
    #[serde(default)]
    pub azimuthal: Azimuthal,
    /// Azimuthal cells of the polar grid; default: cells about `cell_dp`
    /// wide at the ring's inner radius, ⌈π D̂_in / cell_dp⌉, in [8, 8192].
    #[serde(default)]
    pub n_theta: Option<u32>,
    /// With `azimuthal = "adaptive"`: the growth of the RMS sector spread of
    /// the ring's inner radius, σ(R_in,k)(t) − σ(R_in,k)(0) over the
    /// diagnostics' sectors, in grain diameters d_p, at which the gas
    /// switches from the radial to the polar grid (docs/gas-model.md, "Coupled
    /// mode"); default 0.25, in (0, 20].
    #[serde(default)]
    pub switch_threshold_dp: Option<f64>,
    /// Tube radius r_0 (m), the gas domain's inner edge where the shock
    /// enters; default half the ring's inner radius. In (0, D_in/2).
    #[serde(default)]
    pub tube_radius: Option<f64>,
    /// The outer edge r_far = D_out/2 + far_field_widths · w, in [0.5, 100]
    /// (default 3: the outflow boundary's reflections of the transmitted
    /// wave stay out of the ring for the run; docs/gas-model.md).
    #[serde(default = "default_far_field_widths")]
    pub far_field_widths: f64,
    /// Δh (m): gap between the grains' top and the top plate; the gap is
    /// H = d_p + Δh (monolayer). In [0, 1] m.
    #[serde(default)]
    pub gap_extra: f64,
    /// Ambient pressure p1 (Pa) of the cell and the far field.
    #[serde(default = "default_ambient_pressure")]
    pub ambient_pressure: f64,
    /// Ambient temperature T1 (K).
    #[serde(default = "default_ambient_temperature")]
    pub ambient_temperature: f64,
    /// Specific gas constant R (J/(kg K)); air 287.05.
    #[serde(default = "default_gas_constant")]
    pub gas_constant: f64,
    /// Ratio of specific heats γ; air 1.4.
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// Courant number of the gas step, in (0, 1] (≤ 0.5 on polar grids).
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// Drag law and compressibility correction (`coupling::drag::DragParams`:
    /// `law = "tenneti-garg-subramaniam" | "di-felice" | "gidaspow" |
    /// "schiller-naumann"`, `compressibility = "parmar" | "none"`).
    #[serde(default)]
    pub drag: coupling::drag::DragParams,
    /// Apply the pressure-gradient force −V_p ∇p.
    #[serde(default = "yes")]
    pub pressure_gradient_force: bool,
    /// Added-mass force `C_m ρ V_p (Du/Dt − dv/dt)`: `"none"` (default),
    /// `"isolated"` (C_m = ½) or `"zuber"` (C_m(α); a dilute-suspension
    /// formula, 6.5 at α = 0.2).
    #[serde(default)]
    pub added_mass: coupling::drag::AddedMass,
    /// Smoothing width of the grain ↔ cell transfer in d_p (one cell where
    /// the grid is coarser), in [0, 100].
    #[serde(default = "default_filter_width_dp")]
    pub filter_width_dp: f64,
    /// Floor of the gas volume fraction α, in (0, 1).
    #[serde(default = "default_alpha_min")]
    pub alpha_min: f64,
    /// Most DEM steps per gas step, ≥ 1.
    #[serde(default = "default_max_subcycles")]
    pub max_subcycles: u64,
}

/// The gas grid's azimuthal resolution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Azimuthal {
    /// 2D polar grid.
    #[default]
    Polar,
    /// 1D radial (axisymmetric) grid, n_θ = 1.
    Axisymmetric,
    /// The radial grid until the ring is azimuthally non-uniform, then the
    /// polar grid (same radial faces).
    Adaptive,
}

/// Default of `gas.switch_threshold_dp` (grain diameters).
pub const DEFAULT_SWITCH_THRESHOLD_DP: f64 = 0.25;

impl GasSection {
    /// `gas.switch_threshold_dp` or its default (grain diameters).
    pub fn switch_threshold_dp(&self) -> f64 {
        self.switch_threshold_dp
            .unwrap_or(DEFAULT_SWITCH_THRESHOLD_DP)
    }
}

fn default_cell_dp() -> f64 {
    2.0
}
fn default_far_field_widths() -> f64 {
    3.0
}
fn default_ambient_pressure() -> f64 {
    101_325.0
}
fn default_ambient_temperature() -> f64 {
    293.0
}
fn default_gas_constant() -> f64 {
    287.05
}
fn default_gamma() -> f64 {
    1.4
}
fn default_cfl() -> f64 {
    0.4
}
fn default_filter_width_dp() -> f64 {
    coupling::transfer::DEFAULT_WIDTH_PER_DIAMETER
}
fn default_alpha_min() -> f64 {
    coupling::transfer::DEFAULT_ALPHA_MIN
}
fn default_max_subcycles() -> u64 {
    10_000
}

impl Default for GasSection {
    fn default() -> Self {
        GasSection {
            cell_dp: default_cell_dp(),
            azimuthal: Azimuthal::default(),
            n_theta: None,
            switch_threshold_dp: None,
            tube_radius: None,
            far_field_widths: default_far_field_widths(),
            gap_extra: 0.0,
            ambient_pressure: default_ambient_pressure(),
            ambient_temperature: default_ambient_temperature(),
            gas_constant: default_gas_constant(),
            gamma: default_gamma(),
            cfl: default_cfl(),
            drag: coupling::drag::DragParams::default(),
            pressure_gradient_force: true,
            added_mass: coupling::drag::AddedMass::None,
            filter_width_dp: default_filter_width_dp(),
            alpha_min: default_alpha_min(),
            max_subcycles: default_max_subcycles(),
        }
    }
}

/// How the sound speed D in τ = t/(w/D) is set.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scaling {
    /// D, m/s: a number, or "measured" to take the speed of the compaction
    /// wave measured in the run (R_LJ vs t fit). Every output states which.
    #[serde(default)]
    pub sound_speed: SoundSpeed,
}

/// Sound speed of the sand packing.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum SoundSpeed {
    /// Given value, m/s.
    Fixed(f64),
    /// A keyword: only "measured" is accepted.
    Keyword(String),
}

impl Default for SoundSpeed {
    fn default() -> Self {
        SoundSpeed::Fixed(DEFAULT_SOUND_SPEED)
    }
}

/// Default D, m/s: a bulk sound speed typical of loose dry quartz sand.
pub const DEFAULT_SOUND_SPEED: f64 = 300.0;

/// Output cadence.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Particle snapshot every this many τ.
    #[serde(default = "default_snapshot_tau")]
    pub snapshot_interval_tau: f64,
    /// Diagnostics time-series sample every this many τ.
    #[serde(default = "default_series_tau")]
    pub series_interval_tau: f64,
    /// Write a run checkpoint every this many τ (at the first sample at or
    /// after each multiple of the interval, in whole series intervals); none
    /// when absent. `shockjet run --checkpoint-every` overrides it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint_interval_tau: Option<f64>,
    /// Write PNG plots at the end of the run.
    #[serde(default = "yes")]
    pub plots: bool,
}

fn default_snapshot_tau() -> f64 {
    10.0
}
fn default_series_tau() -> f64 {
    0.5
}
fn yes() -> bool {
    true
}

impl Default for Output {
    fn default() -> Self {
        Output {
            snapshot_interval_tau: default_snapshot_tau(),
            series_interval_tau: default_series_tau(),
            checkpoint_interval_tau: None,
            plots: true,
        }
    }
}

impl Case {
    /// Azimuthal sectors used by the diagnostics.
    pub fn sectors(&self) -> usize {
        self.diagnostics
            .sectors
            .map(|s| s as usize)
            .unwrap_or_else(|| {
                ((std::f64::consts::PI * self.geometry.inner_diameter_dp / 2.0).floor() as usize)
                    .clamp(8, 720)
            })
    }
}

/// Diagnostics options (docs/diagnostics.md; the curtain's in
/// docs/curtain.md).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Diagnostics {
    /// Radial bin width for φ(R), V(R), in grain diameters.
    #[serde(default = "default_bin_dp")]
    pub radial_bin_dp: f64,
    /// Azimuthal sectors for R_in(θ), ΔV̂_r(θ); default: about two inner-
    /// perimeter grains per sector, ⌊π·D̂_in/2⌋, at most 720. At most
    /// π·D̂_in/1.5, so that no sector of the inner perimeter is empty.
    #[serde(default)]
    pub sectors: Option<u32>,
    /// Curtain: distance of the upstream pressure probe ahead of the
    /// curtain's upstream face, in d_p, in (0, upstream_dp) (default 50).
    #[serde(default)]
    pub probe_upstream_dp: Option<f64>,
    /// Curtain: distance of the downstream pressure probe behind the
    /// curtain's downstream face, in d_p, in (0, downstream_dp) (default 50).
    #[serde(default)]
    pub probe_downstream_dp: Option<f64>,
    /// Curtain: interval of the `cloud_edges` entries after the shock's
    /// arrival, µs, in (0, 1e6] (default 10).
    #[serde(default)]
    pub cloud_interval_us: Option<f64>,
}

fn default_bin_dp() -> f64 {
    2.0
}

impl Default for Diagnostics {
    fn default() -> Self {
        Diagnostics {
            radial_bin_dp: default_bin_dp(),
            sectors: None,
            probe_upstream_dp: None,
            probe_downstream_dp: None,
            cloud_interval_us: None,
        }
    }
}
