//! shockjet: coupled CFD-DEM simulation of shock-induced particle jetting.
//!
//! The library half of the `shockjet` binary: command-line front end
//! ([`cli`]), one module per subcommand ([`commands`]) and the shared error
//! type ([`error`]). The physics lives in the workspace crates `dem`, `gas`
//! and `coupling`; see `docs/architecture.md` for the crate map.

pub mod alloc;
pub mod case;
pub mod cli;
pub mod commands;
pub mod diagnostics;
pub mod error;
pub mod output;
pub mod plot;
pub mod run;
pub mod study;

pub use error::{Error, Result};
