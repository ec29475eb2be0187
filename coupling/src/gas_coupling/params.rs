//! The gas coupling's parameters: the coupling kind, the forward direction
//! of the diagnostics, the radial → polar switch, and their range checks.

use glam::DVec2;
use serde::Serialize;

use crate::drag::{AddedMass, DragParams, Sutherland};
use crate::error::{Error, Result};

/// Time-series columns of the gas modes about a ring (name, unit).
pub const SERIES_COLUMNS: &[(&str, &str)] = &[
    ("impulse_drag_radial", "N s"),
    ("impulse_pressure_gradient_radial", "N s"),
    ("work_on_grains", "J"),
    ("gas_mass", "kg"),
    ("gas_energy", "J"),
    ("gas_pressure_inner_surface", "Pa"),
    ("gas_alpha_min", "1"),
    ("gas_mass_in", "kg"),
    ("gas_mass_past_ring", "kg"),
];

/// Time-series columns of the gas modes on a planar channel (forward = +x):
/// the impulses along +x and the gas pressure at the upstream face.
pub const SERIES_COLUMNS_PLANAR: &[(&str, &str)] = &[
    ("impulse_drag_x", "N s"),
    ("impulse_pressure_gradient_x", "N s"),
    ("work_on_grains", "J"),
    ("gas_mass", "kg"),
    ("gas_energy", "J"),
    ("gas_pressure_upstream_face", "Pa"),
    ("gas_alpha_min", "1"),
    ("gas_mass_in", "kg"),
    ("gas_mass_past_curtain", "kg"),
];

/// The forward direction of the impulse diagnostics, where the
/// front-surface pressure column samples the gas, and the surface behind the
/// grains through which the gas that got past them is counted
/// (`gas_mass_past_*`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Forward {
    /// Radially outward from the ring centre `centre` (m); the pressure
    /// column samples the gas at the ring's initial inner radius
    /// `inner_radius` (m), the leak is counted through its initial outer
    /// radius `outer_radius` (m).
    Radial {
        centre: DVec2,
        inner_radius: f64,
        outer_radius: f64,
    },
    /// Along +x (planar grids, the shock runs along +x); the pressure column
    /// samples the gas at `face_x` (m), e.g. a curtain's initial upstream
    /// face, the leak is counted through `back_x` (m), its downstream face.
    PlusX { face_x: f64, back_x: f64 },
}

impl Forward {
    /// Where the gas that got past the grains is counted (m; x on planar grids).
    pub(super) fn past(&self) -> f64 {
        match *self {
            Forward::Radial { outer_radius, .. } => outer_radius,
            Forward::PlusX { back_x, .. } => back_x,
        }
    }
}

/// What a gas mode does to the gas.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coupling {
    /// Both ways: the gas receives the reaction of the forces on the grains.
    TwoWay,
    /// The gas acts on the grains; the grains act on the gas only through α.
    OneWay,
}

/// Parameters of the gas coupling.
#[derive(Clone, Debug)]
pub struct GasCouplingParams {
    /// Two-way or one-way.
    pub coupling: Coupling,
    /// Drag law and compressibility correction.
    pub drag: DragParams,
    /// Apply the pressure-gradient force `−V_p ∇p` (default true).
    pub pressure_gradient: bool,
    /// The added-mass force `m_a (Du/Dt − dv/dt)`, `m_a = C_m ρ V_p`
    /// (default off); Du/Dt is the change of the gas velocity at the grain
    /// between coupling steps, dv/dt the grain's over the last kick.
    pub added_mass: AddedMass,
    /// Gas viscosity law.
    pub viscosity: Sutherland,
    /// Specific gas constant R (J/(kg K)), for T = p/(ρR) in the viscosity.
    pub gas_constant: f64,
    /// Most DEM steps per gas step, ≥ 1.
    pub max_subcycles: u64,
    /// The impulse diagnostics' direction and the front-surface pressure
    /// column's position.
    pub forward: Forward,
    /// Start on a radial grid and switch to a polar one once the ring is
    /// azimuthally non-uniform (`gas.azimuthal = "adaptive"`); `None` keeps
    /// the grid of the solver given to [`GasCoupling::new`].
    pub azimuthal_switch: Option<AzimuthalSwitch>,
}

/// The adaptive azimuthal resolution (docs/gas-model.md, "Coupled mode"): the
/// gas runs on the radial grid (one azimuthal cell) while the ring is
/// azimuthally uniform and is replicated once, at a coupling boundary, on
/// the polar grid of `n_theta` cells with the same radial faces when the
/// driver's criterion of azimuthal non-uniformity reaches `threshold`
/// ([`GasCoupling::consider_switch`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AzimuthalSwitch {
    /// Azimuthal cells of the polar grid, ≥ 2.
    pub n_theta: usize,
    /// The criterion's value at or above which the grid switches (its unit
    /// is the driver's; the ring driver's is grain diameters), finite, > 0.
    pub threshold: f64,
}

/// When and why the gas grid switched from radial to polar.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct SwitchRecord {
    /// Time of the switch (s).
    pub time_s: f64,
    /// The criterion's value that fired it.
    pub criterion: f64,
}

impl GasCouplingParams {
    /// Checks every field against its allowed range.
    pub fn validate(&self) -> Result<()> {
        if self.max_subcycles == 0 {
            return Err(Error::Invalid(
                "gas.max_subcycles = 0: must be >= 1 (DEM steps per gas step)".into(),
            ));
        }
        if !(self.gas_constant.is_finite() && self.gas_constant > 0.0) {
            return Err(Error::Invalid(format!(
                "gas.gas_constant = {} J/(kg K): must be finite and > 0",
                self.gas_constant
            )));
        }
        if let Some(sw) = self.azimuthal_switch {
            if sw.n_theta < 2 {
                return Err(Error::Invalid(format!(
                    "gas.n_theta = {}: the polar grid of gas.azimuthal = \"adaptive\" needs >= 2 \
                     azimuthal cells",
                    sw.n_theta
                )));
            }
            if !(sw.threshold.is_finite() && sw.threshold > 0.0) {
                return Err(Error::Invalid(format!(
                    "gas.switch_threshold_dp = {}: must be finite and > 0",
                    sw.threshold
                )));
            }
            if !matches!(self.forward, Forward::Radial { .. }) {
                return Err(Error::Invalid(
                    "gas.azimuthal = \"adaptive\": only a ring (radial forward direction) \
                     switches its gas grid"
                        .into(),
                ));
            }
        }
        match self.forward {
            Forward::Radial {
                inner_radius,
                outer_radius,
                ..
            } => {
                if !(inner_radius.is_finite() && inner_radius > 0.0 && outer_radius > inner_radius)
                {
                    return Err(Error::Invalid(format!(
                        "gas coupling radii inner = {inner_radius} m, outer = {outer_radius} m: \
                         must be finite with 0 < inner < outer"
                    )));
                }
            }
            Forward::PlusX { face_x, back_x } => {
                if !(face_x.is_finite() && back_x.is_finite() && back_x > face_x) {
                    return Err(Error::Invalid(format!(
                        "gas coupling faces x = {face_x} m, {back_x} m: must be finite with the \
                         back face downstream of the front face"
                    )));
                }
            }
        }
        Ok(())
    }
}
