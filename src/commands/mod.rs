//! One module per subcommand. A new subcommand adds a file here and a variant
//! in [`crate::cli::Command`]; nothing else changes.

pub mod bench;
pub mod collide;
pub mod compare;
pub mod correlate;
pub mod default;
pub mod pack;
pub mod riemann;
pub mod run;
pub mod study;
pub mod sweep;
pub mod verify;
