//! What the gas coupling reports: time-series values, summary fields, the
//! cost split and the gas fields for snapshots.

use serde::Serialize;

use super::{fields, Forward, GasCoupling, SERIES_COLUMNS, SERIES_COLUMNS_PLANAR};

/// Wall time spent in the parts of the coupled step (s).
#[derive(Clone, Copy, Debug, Default, Serialize, serde::Deserialize)]
pub struct CostSplit {
    /// Gas steps.
    pub gas_seconds: f64,
    /// Operator builds, interpolation, drag coefficients, deposition, α.
    pub transfer_seconds: f64,
    /// DEM subcycles including the force hook.
    pub subcycle_seconds: f64,
}

/// Summary fields of a gas mode (flattened into `summary.json`).
#[derive(Clone, Debug, Serialize)]
pub struct GasSummary {
    /// "coupled" or "one-way".
    pub coupling: &'static str,
    /// Drag law and compressibility correction, as named in the case file.
    pub drag: String,
    /// Pressure-gradient force applied.
    pub pressure_gradient_force: bool,
    /// Gas grid: cells in r (x) and θ (y).
    pub gas_cells_r: usize,
    pub gas_cells_theta: usize,
    /// Gas steps taken.
    pub gas_steps: u64,
    /// Mean DEM steps per gas step.
    pub subcycles_mean: f64,
    /// First-order retries of the gas solver (positivity fallback).
    pub gas_first_order_retries: u64,
    /// Wall time in the gas steps (s).
    pub gas_seconds: f64,
    /// Wall time in the transfer: operator, interpolation, drag
    /// coefficients, deposition, α (s).
    pub transfer_seconds: f64,
    /// Wall time in the DEM subcycles, force hook included (s).
    pub subcycle_seconds: f64,
    /// Impulses delivered to the grains along the forward direction.
    #[serde(flatten)]
    pub impulse: ForwardImpulse,
    /// Work done on the grains by the gas forces (J).
    pub work_on_grains_j: f64,
    /// Cells whose α was raised to the floor α_min at the last update.
    pub alpha_floored_cells: usize,
    /// Grains off the gas grid at the last update (they get no gas force).
    pub grains_off_grid: usize,
    /// Gas mass that entered through the inner (upstream) end of the grid
    /// (kg; the `gas_mass_in` column at the end).
    pub gas_mass_in_kg: f64,
    /// Gas mass that crossed the surface behind the grains (the ring's
    /// initial outer radius, a curtain's downstream face) (kg).
    pub gas_mass_past_grains_kg: f64,
    /// The gas + grains energy account's relative error
    /// ([`GasCoupling::budget_errors`]): the gas's energy change less what
    /// crossed the grid's ends, plus the work on the grains. Round-off.
    pub gas_energy_budget_error: f64,
    /// The gas mass account's relative error (change less what crossed the
    /// ends, over the initial gas mass). Round-off.
    pub gas_mass_budget_error: f64,
    /// Threshold of the radial → polar switch (grain diameters; null
    /// unless `gas.azimuthal = "adaptive"`).
    pub gas_switch_threshold_dp: Option<f64>,
    /// Time of the radial → polar switch (s; null if the grid never switched).
    pub gas_switch_time_s: Option<f64>,
    /// The criterion's value that fired the switch (grain diameters; null
    /// if it never fired).
    pub gas_switch_criterion_dp: Option<f64>,
}

/// Impulse delivered to the grains along [`Forward`] (N s), named after the
/// direction in `summary.json`.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum ForwardImpulse {
    /// About a ring centre.
    Radial {
        /// Radial impulse delivered to the grains by drag, Σ J·r̂ (N s).
        impulse_drag_radial_ns: f64,
        /// Radial impulse delivered by the pressure-gradient force (N s).
        impulse_pressure_gradient_radial_ns: f64,
    },
    /// Along +x.
    PlusX {
        /// Impulse along +x delivered to the grains by drag, Σ J·x̂ (N s).
        impulse_drag_x_ns: f64,
        /// Impulse along +x delivered by the pressure-gradient force (N s).
        impulse_pressure_gradient_x_ns: f64,
    },
}

/// Gas fields on the grid (index `j * n_r + i`), SI units.
#[derive(Clone, Debug)]
pub struct GasFields {
    /// Cell-centre radii (planar: x), m.
    pub r: Vec<f64>,
    /// Cell-centre angles (rad; planar: y in m).
    pub theta: Vec<f64>,
    /// Gas density ρ, kg/m³.
    pub density: Vec<f64>,
    /// Radial (planar: x) velocity, m/s.
    pub velocity_r: Vec<f64>,
    /// Azimuthal (planar: y) velocity, m/s.
    pub velocity_theta: Vec<f64>,
    /// Pressure, Pa.
    pub pressure: Vec<f64>,
    /// Gas volume fraction α.
    pub alpha: Vec<f64>,
    /// True on planar grids (then `r` is x and `theta` is y).
    pub planar: bool,
}

impl GasCoupling {
    /// Values of [`SERIES_COLUMNS`], appended to `out`.
    pub fn series_values(&self, out: &mut Vec<f64>) {
        let (mass, energy) = self.gas_totals();
        out.push(self.impulse_drag_radial);
        out.push(self.impulse_pg_radial);
        out.push(self.work_on_grains);
        out.push(mass);
        out.push(energy);
        let front = match self.params.forward {
            Forward::Radial { inner_radius, .. } => inner_radius,
            Forward::PlusX { face_x, .. } => face_x,
        };
        out.push(fields::azimuthal_mean_pressure_at(&self.solver, front));
        out.push(self.alpha_min_now);
        out.push(self.mass_in);
        out.push(self.mass_past);
    }

    /// The time-series columns of [`Self::series_values`]:
    /// [`SERIES_COLUMNS`] about a ring, [`SERIES_COLUMNS_PLANAR`] along +x.
    pub fn series_columns(&self) -> &'static [(&'static str, &'static str)] {
        match self.params.forward {
            Forward::Radial { .. } => SERIES_COLUMNS,
            Forward::PlusX { .. } => SERIES_COLUMNS_PLANAR,
        }
    }

    /// Gas pressure (Pa) of the cell column containing `r` (m; x on planar
    /// grids), averaged over θ (y); the nearest end column outside the grid.
    pub fn pressure_at(&self, r: f64) -> f64 {
        fields::azimuthal_mean_pressure_at(&self.solver, r)
    }

    /// The gas fields on the grid, for snapshots.
    pub fn fields(&self) -> GasFields {
        let grid = self.solver.grid();
        let w = self.solver.primitives();
        GasFields {
            r: grid.r_centres(),
            theta: (0..grid.n_theta()).map(|j| grid.theta_centre(j)).collect(),
            density: w.iter().map(|w| w.rho).collect(),
            velocity_r: w.iter().map(|w| w.u).collect(),
            velocity_theta: w.iter().map(|w| w.v).collect(),
            pressure: w.iter().map(|w| w.p).collect(),
            alpha: self.solver.alpha().to_vec(),
            planar: grid.geometry() == gas::Geometry::Planar,
        }
    }

    /// The summary fields.
    pub fn summary(&self) -> GasSummary {
        let grid = self.solver.grid();
        let (mass_budget, energy_budget) = self.budget_errors();
        GasSummary {
            coupling: self.mode_name(),
            drag: self.params.drag.describe(),
            pressure_gradient_force: self.params.pressure_gradient,
            gas_cells_r: grid.n_r(),
            gas_cells_theta: grid.n_theta(),
            gas_steps: self.gas_steps,
            subcycles_mean: self.dem_substeps as f64 / self.gas_steps.max(1) as f64,
            gas_first_order_retries: self.solver.first_order_retries(),
            gas_seconds: self.cost.gas_seconds,
            transfer_seconds: self.cost.transfer_seconds,
            subcycle_seconds: self.cost.subcycle_seconds,
            impulse: match self.params.forward {
                Forward::Radial { .. } => ForwardImpulse::Radial {
                    impulse_drag_radial_ns: self.impulse_drag_radial,
                    impulse_pressure_gradient_radial_ns: self.impulse_pg_radial,
                },
                Forward::PlusX { .. } => ForwardImpulse::PlusX {
                    impulse_drag_x_ns: self.impulse_drag_radial,
                    impulse_pressure_gradient_x_ns: self.impulse_pg_radial,
                },
            },
            work_on_grains_j: self.work_on_grains,
            alpha_floored_cells: self.alpha_floored,
            grains_off_grid: self.transfer.outside(),
            gas_mass_in_kg: self.mass_in,
            gas_mass_past_grains_kg: self.mass_past,
            gas_energy_budget_error: energy_budget,
            gas_mass_budget_error: mass_budget,
            gas_switch_threshold_dp: self.params.azimuthal_switch.map(|s| s.threshold),
            gas_switch_time_s: self.switched.map(|s| s.time_s),
            gas_switch_criterion_dp: self.switched.map(|s| s.criterion),
        }
    }
}
