//! Output layer: atomic files, HDF5 (pure Rust), `summary.json`.
//!
//! - [`atomic`]: `<name>.tmp` + `fsync` + `rename`, so no reader ever sees a
//!   half-written file under its final name.
//! - [`h5`]: the project-facing HDF5 API over the `hdf5-pure` crate (no C
//!   library): an in-memory [`h5::H5Tree`] written atomically in one go
//!   (packings, small files), a reader [`h5::H5File`], and the run file
//!   [`h5::RunFile`] that appends snapshots and time series during a run and
//!   appears under its final name only when finished.
//! - [`summary`]: `summary.json` from any `serde::Serialize` value, atomically.
//! - [`xdmf`]: `run.xdmf`, the XDMF 3 description of `run.h5` for ParaView.
//! - [`fingerprint`]: the stable hash of identities written to files.
//!
//! Why pure Rust: the default build must work on a fresh machine with only
//! cargo; `hdf5-pure` needs no libhdf5, no build script and no C toolchain,
//! and its files are read by h5py and h5dump (checked by `tests/output_h5.rs`).

pub mod atomic;
pub mod fingerprint;
pub mod h5;
pub mod summary;
pub mod xdmf;

pub use atomic::{write_atomic, write_atomic_with, AtomicWriter};
