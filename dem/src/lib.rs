//! Discrete element method engine: Hertz-Mindlin spheres in a plane.
//!
//! Spheres whose centres stay in the (x, y) plane: 2D positions and velocities
//! (`glam::DVec2`), one angular velocity about the plane normal, 3D sphere mass
//! and moment of inertia, Hertz-Mindlin contacts (paper Appendix A; docs/model.md
//! §Contact law).
//!
//! * [`ParticleSet`]: structure-of-arrays particle store with stable ids.
//! * [`Material`], [`PairTable`]: Table 2 constants, precomputed pair constants.
//! * [`HertzMindlin`]: the contact law behind the small [`ContactLaw`] trait.
//! * [`System`]: velocity-Verlet NVE stepping with cell + Verlet neighbour lists,
//!   walls, external forces and an [`EnergyAccount`].
//! * [`io`]: `x y r` packing and `vx vy` velocity files.
//! * [`random`]: the seeded generator (`rand_pcg`) and its uniform and Gaussian draws.

pub mod contact;
pub mod energy;
pub mod impact;
pub mod io;
mod kernel;
mod kinematics;
pub mod lanes;
pub mod material;
pub mod neighbour;
pub mod packing;
pub mod particles;
pub mod random;
pub mod system;
pub mod timestep;
mod verlet;
pub mod walls;

pub use contact::{
    ContactInput, ContactLaw, ContactOutput, CoulombCap, HertzMindlin, SlipArm, TangentialDamping,
};
pub use energy::EnergyAccount;
pub use material::{Material, PairProps, PairTable};
pub use particles::{sphere_volume, ParticleSet};
pub use system::{
    CellOrder, ContactView, DemParams, ExternalForces, ForcePass, ForceSlots, NoExternalForces,
    PassKind, StageTimings, System,
};
pub use timestep::{hertz_time, rayleigh_time};
pub use walls::Wall;

use std::path::PathBuf;

/// Errors of the DEM engine.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter out of range; the message names it and the allowed range.
    #[error("{0}")]
    Invalid(String),
    /// A file could not be read.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A malformed line in an input file.
    #[error("{path}:{line}: {message}")]
    Parse {
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        message: String,
    },
    /// The simulation became unphysical (NaN, runaway overlap); says where and why.
    #[error("{0}")]
    Run(String),
}
