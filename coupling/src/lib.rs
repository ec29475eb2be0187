//! Gas <-> particle coupling and the loading switch (force/cusp vs coupled gas).
//!
//! * [`exposure`]: which grains the pressurised cavity gas reaches (pore
//!   network flood through open throats).
//! * [`pressure_history`]: overpressure histories `Δp0(t)` (Pa).
//! * [`loading`]: the loading modes; the paper's cusp loading
//!   `F_i = Δp0(t)·π r_i²` along the local radial direction on exposed grains.
//! * [`drag`]: forces of the gas on one grain (drag laws behind the
//!   [`DragLaw`] trait, Parmar's compressibility correction, pressure-gradient
//!   and added-mass forces, Sutherland viscosity).
//! * [`transfer`]: grain ↔ gas-cell transfer (deposition with a grid-independent
//!   implicit filter, interpolation as its transpose, α per cell).
//! * [`mode`]: the loading-mode switch (force or gas) that drives time;
//!   [`gas_coupling`]: the coupled and one-way gas modes.

pub mod drag;
pub mod error;
pub mod exposure;
pub mod gas_coupling;
pub mod loading;
pub mod mode;
pub mod pressure_history;
pub mod transfer;

#[cfg(test)]
mod test_support;

pub use drag::{Compressibility, DragInput, DragLaw, DragModel, DragParams};
pub use error::{Error, Result};
pub use exposure::{
    detect_exposure, ExposureDetector, ExposureForce, ExposureParams, ExposureReport,
};
pub use gas_coupling::{
    AzimuthalSwitch, Coupling, Forward, ForwardImpulse, GasCoupling, GasCouplingParams,
    GasCouplingState, GasFields, GasSummary, SwitchRecord,
};
pub use loading::{CuspLoading, CuspLoadingParams, CuspLoadingState};
pub use mode::{LoadingMode, LoadingState, ModeSummary};
pub use pressure_history::OverpressureHistory;
pub use transfer::{
    gas_fraction_from_solid, sphere_volume, CellDepth, GasFractionReport, LocalBasis, Transfer,
    TransferParams,
};
