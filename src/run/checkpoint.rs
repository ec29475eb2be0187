//! Run checkpoints: the whole state of a ring run at a sample, written
//! atomically to `checkpoint.bin` in the output directory every
//! `--checkpoint-every` τ, and the resumed run that continues from one to
//! the same bits as a run that was never stopped.
//!
//! # What is kept, and why
//! Everything a later floating-point result depends on, and nothing that is
//! a pure function of the case: the case itself comes back from its text
//! (kept in the checkpoint, identified by a hash), and with it the
//! parameters of every part.
//! - the DEM [`dem::System`] whole: particles in their storage order with
//!   their ids (the spatial sort's permutation), both state buffers, the
//!   neighbour list (tangential histories, row states, skin reference), the
//!   row-skip bounds, the energy account, the step and rebuild counters. The
//!   list is stored, not rebuilt: a rebuild at another step would carry the
//!   histories over at another moment and change the next sort's timing;
//! - the loading mode's state ([`coupling::LoadingState`]): force mode, the
//!   exposure and the work and impulse books; gas modes, the gas solver, the
//!   per-grain ledger, the frozen fields, the books and the switch record
//!   (the transfer operator is rebuilt from the grid and the positions of
//!   its last update, of which it is a pure function);
//! - the recorder's samples and the profiles [`Recorder::analyse`] reads;
//! - the staging `run.h5.tmp`: the snapshots stay in the file, the
//!   checkpoint counts them and holds the time series;
//!   [`RunFile::resume`] cuts the file back to that count;
//! - the packing (for the summary; regenerating it would cost its
//!   relaxation) and the adaptive switch's reference spread.
//!
//! Wall-clock timings are not restored.
//!
//! # Encoding
//! A fixed header that later formats keep readable — magic, checkpoint
//! format number, the writing shockjet version, the case text's FNV-1a hash,
//! the payload length and its CRC-32 — then the payload in bincode 1.3 (the
//! serde data model as plain little-endian bytes: every f64 bit for bit,
//! compact, no schema to keep in step). The header is read first, so a
//! checkpoint of another version or another case is refused with what to
//! do, and a truncated or corrupt one by its length or CRC before decoding.

use std::path::{Path, PathBuf};
use std::time::Instant;

use bincode::Options;
use serde::{Deserialize, Serialize};

use super::record::RecorderState;
use super::setup::{self, Packing};
use super::{ensure_dir, Cadence, Run, RunOptions};
use crate::case::Case;
use crate::output::h5::run::{RunFile, RunFileState};
use crate::{Error, Result};

/// The checkpoint's file name in the output directory.
pub const FILE_NAME: &str = "checkpoint.bin";
/// First bytes of every checkpoint.
const MAGIC: &[u8; 8] = b"SJCKPT\r\n";
/// Version of the payload's layout; raised whenever a saved type changes.
pub const FORMAT: u32 = 3;
/// The shockjet version that writes (and alone reads) checkpoints.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// FNV-1a (64 bit) of the case text: the case's identity in a checkpoint
/// (stable across Rust versions and machines, unlike std's hasher).
pub fn case_hash(text: &str) -> u64 {
    crate::output::fingerprint::fnv1a(text.as_bytes())
}

/// The payload's encoding: bincode's defaults (variable-length integers,
/// little endian), no trailing bytes.
fn encoding() -> impl Options {
    bincode::DefaultOptions::new()
}

/// The run state, borrowed for writing (the same fields, in the same order,
/// as [`RunState`], which reads it back).
#[derive(Serialize)]
struct RunStateRef<'a> {
    case_text: &'a str,
    interval_tau: f64,
    step: u64,
    packing: &'a Packing,
    switch_reference: Option<f64>,
    system: &'a dem::System,
    loading: coupling::LoadingState,
    recorder: RecorderState,
    file: RunFileState,
}

/// A checkpoint read back (see the module docs for what it holds).
#[derive(Deserialize)]
pub struct RunState {
    /// The resolved case text (`Case::source_text`) of the run.
    pub case_text: String,
    /// The checkpoint interval the run had (τ).
    pub interval_tau: f64,
    /// DEM steps taken.
    pub step: u64,
    packing: Packing,
    switch_reference: Option<f64>,
    system: dem::System,
    loading: coupling::LoadingState,
    recorder: RecorderState,
    file: RunFileState,
}

/// The checkpoint of a run directory: its path, the case hash of its header
/// and the state.
pub struct Checkpoint {
    /// Where it was read from.
    pub path: PathBuf,
    /// FNV-1a of the case text ([`case_hash`]).
    pub case_hash: u64,
    /// The state.
    pub state: RunState,
}

/// Bytes of the fixed header before the version text.
const HEAD: usize = 8 + 4 + 2;
/// Bytes of the fixed header after the version text: hash, length, CRC.
const TAIL: usize = 8 + 8 + 4;

impl Checkpoint {
    /// Read `DIR/checkpoint.bin`. Refuses (naming the file and what to do) a
    /// missing file, another file type, another checkpoint format or
    /// shockjet version, and a truncated or corrupt payload.
    pub fn read(dir: &Path) -> Result<Self> {
        let path = dir.join(FILE_NAME);
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(Error::Invalid(format!(
                    "--resume {}: no checkpoint {} (a run writes one with --checkpoint-every \
                     TAU or output.checkpoint_interval_tau; a completed run removes it)",
                    dir.display(),
                    path.display()
                )))
            }
            Err(e) => return Err(Error::io(&path, e)),
        };
        let bad = |why: String| Error::Invalid(format!("checkpoint {}: {why}", path.display()));
        let truncated = || {
            bad(format!(
                "truncated ({} bytes); the run cannot be resumed from it (start it again)",
                bytes.len()
            ))
        };
        if bytes.len() < 8 || &bytes[..8] != MAGIC {
            return Err(bad("not a shockjet checkpoint (wrong first bytes)".into()));
        }
        if bytes.len() < HEAD {
            return Err(truncated());
        }
        let format = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
        let version_len = usize::from(u16::from_le_bytes(
            bytes[12..14].try_into().expect("2 bytes"),
        ));
        let Some(version) = bytes.get(HEAD..HEAD + version_len) else {
            return Err(truncated());
        };
        let version = String::from_utf8_lossy(version).into_owned();
        if format != FORMAT || version != VERSION {
            return Err(bad(format!(
                "written by shockjet {version} (checkpoint format {format}); this is shockjet \
                 {VERSION} (format {FORMAT}), which cannot continue it: resume with shockjet \
                 {version}, or start the run again"
            )));
        }
        let tail = HEAD + version_len;
        let Some(fixed) = bytes.get(tail..tail + TAIL) else {
            return Err(truncated());
        };
        let case_hash = u64::from_le_bytes(fixed[..8].try_into().expect("8 bytes"));
        let len = u64::from_le_bytes(fixed[8..16].try_into().expect("8 bytes"));
        let crc = u32::from_le_bytes(fixed[16..20].try_into().expect("4 bytes"));
        let payload = &bytes[tail + TAIL..];
        if payload.len() as u64 != len {
            return if (payload.len() as u64) < len {
                Err(truncated())
            } else {
                Err(bad(format!(
                    "{} payload bytes, the header says {len}: corrupt (start the run again)",
                    payload.len()
                )))
            };
        }
        if crc32fast::hash(payload) != crc {
            return Err(bad(
                "its payload does not match its CRC-32: corrupt (start the run again)".into(),
            ));
        }
        let state: RunState = encoding()
            .with_limit(len)
            .deserialize(payload)
            .map_err(|e| bad(format!("cannot be decoded ({e}): corrupt")))?;
        Ok(Checkpoint {
            path,
            case_hash,
            state,
        })
    }

    /// Refuse to continue this checkpoint with `case` unless its resolved
    /// text is the checkpoint's, or differs from it only in the end of the
    /// run (`time.end_tau`, `time.end_time`): a run is extended by resuming
    /// it with a later end (one that has not passed is checked by
    /// [`Run::resume`]).
    pub fn check_case(&self, case: &Case) -> Result<()> {
        let hash = case_hash(&case.source_text);
        if hash == self.case_hash || same_but_the_end(&self.state.case_text, &case.source_text) {
            return Ok(());
        }
        Err(Error::Invalid(format!(
            "checkpoint {} is of another case (case text hash {:016x}; the case given, with \
             its --set/--loading, has {hash:016x}; only time.end_tau or time.end_time may \
             differ): resume with --resume alone to continue the checkpointed case, or write \
             this case elsewhere with --out",
            self.path.display(),
            self.case_hash
        )))
    }
}

/// Whether two resolved case texts are the same case once the end of the
/// run (`time.end_tau`, `time.end_time`) is taken out of both.
fn same_but_the_end(a: &str, b: &str) -> bool {
    let without_end = |text: &str| -> Option<toml::Value> {
        let mut value: toml::Value = toml::from_str(text).ok()?;
        if let Some(time) = value.get_mut("time").and_then(|t| t.as_table_mut()) {
            time.remove("end_tau");
            time.remove("end_time");
        }
        Some(value)
    };
    matches!((without_end(a), without_end(b)), (Some(a), Some(b)) if a == b)
}

/// Write `bytes` of a checkpoint atomically: temporary file, fsync, rename,
/// fsync of the directory (so a kill at any moment leaves the previous
/// checkpoint or this one, whole).
fn write_file(path: &Path, case_text: &str, payload: &[u8]) -> Result<()> {
    let version = VERSION.as_bytes();
    let mut bytes = Vec::with_capacity(HEAD + version.len() + TAIL + payload.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&FORMAT.to_le_bytes());
    bytes.extend_from_slice(&(version.len() as u16).to_le_bytes());
    bytes.extend_from_slice(version);
    bytes.extend_from_slice(&case_hash(case_text).to_le_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&crc32fast::hash(payload).to_le_bytes());
    bytes.extend_from_slice(payload);
    crate::output::atomic::write_atomic(path, &bytes)
}

/// Steps between checkpoints for an interval of `tau` (τ): whole sample
/// intervals, at least one.
pub(super) fn steps_between(tau: f64, series_tau: f64, sample_every: u64) -> u64 {
    sample_every * ((tau / series_tau).round().max(1.0) as u64)
}

/// The interval of `--checkpoint-every` (τ), refused unless finite and > 0.
pub fn check_interval(tau: f64) -> Result<f64> {
    if tau.is_finite() && tau > 0.0 {
        Ok(tau)
    } else {
        Err(Error::Invalid(format!(
            "--checkpoint-every = {tau}: must be a finite number of τ > 0 (checkpoints fall \
             on samples, at most one per output.series_interval_tau)"
        )))
    }
}

impl<'c> Run<'c> {
    /// Write the checkpoint of the run now (right after a sample, so the
    /// staging file holds every snapshot it counts). Returns its size (bytes).
    pub(super) fn write_checkpoint(&self, interval_tau: f64) -> Result<usize> {
        let t0 = Instant::now();
        let state = RunStateRef {
            case_text: &self.case.source_text,
            interval_tau,
            step: self.step,
            packing: &self.packing,
            switch_reference: self.switch_reference,
            system: &self.system,
            loading: self
                .loading
                .state()
                .map_err(|e| Error::Run(e.to_string()))?,
            recorder: self.rec.state(),
            file: self.file.state(),
        };
        let payload = encoding()
            .serialize(&state)
            .map_err(|e| Error::Run(format!("checkpoint encoding: {e}")))?;
        write_file(&self.out_dir.join(FILE_NAME), state.case_text, &payload)?;
        if std::env::var_os("SHOCKJET_CHECKPOINT_TIMING").is_some() {
            eprintln!(
                "checkpoint at step {}: {} bytes in {:.3} s",
                self.step,
                payload.len(),
                t0.elapsed().as_secs_f64()
            );
        }
        Ok(payload.len())
    }

    /// Continue the run of `case` from `state` (of a checkpoint whose case
    /// was checked with [`Checkpoint::check_case`]), in `opts.out_dir`.
    pub fn resume(case: &'c Case, opts: &RunOptions, state: RunState) -> Result<Self> {
        ensure_dir(&opts.out_dir)?;
        let (ring, scale, t_star, end_time) = super::frame(case)?;
        let packing = state.packing;
        // The loading is built as at set-up, on the initial system of the
        // packing, for its parameters and the grids; then its state is set.
        let initial = setup::build_system(case, &packing)?;
        let mut loading = setup::build_loading(case, &initial)?;
        let system = state.system;
        if system.particles().len() != initial.particles().len()
            || system.dt().to_bits() != initial.dt().to_bits()
        {
            return Err(Error::Invalid(format!(
                "checkpoint: {} grains with dt = {} s, the case gives {} with dt = {} s",
                system.particles().len(),
                system.dt(),
                initial.particles().len(),
                initial.dt()
            )));
        }
        let gas_grid = super::gas_grids(&mut crate::output::h5::H5Tree::new(), &ring, &loading)?;
        loading
            .restore(state.loading)
            .map_err(|e| Error::Invalid(e.to_string()))?;
        let overpressure = setup::effective_overpressure(case)?;
        let cadence = Cadence::of(case, t_star, system.dt(), end_time);
        if cadence.total_steps < state.step {
            return Err(Error::Invalid(format!(
                "key `time.end_tau` (or `time.end_time`): the run ends at t = {end_time:.6e} s \
                 (τ = {:.4}), before its checkpoint at t = {:.6e} s (τ = {:.4}); a resume may \
                 only keep or move the end later",
                end_time / t_star,
                system.time(),
                system.time() / t_star
            )));
        }
        let mut rec = super::recorder(case, ring, t_star, &loading)?;
        rec.restore(state.recorder)?;
        let mut file = RunFile::resume(&opts.out_dir.join("run.h5"), state.file)?;
        if case.source_text != state.case_text {
            // Extended to a later end (all else is the same: `check_case`):
            // the file records the case that now runs.
            file.replace_text("case/text", &case.source_text)?;
        }
        let interval = match opts.checkpoint_every_tau {
            Some(tau) => check_interval(tau)?,
            None => state.interval_tau,
        };
        let mut run = Run {
            case,
            out_dir: opts.out_dir.clone(),
            ring,
            scale,
            t_star,
            end_time,
            packing,
            system,
            loading,
            file,
            gas_grid,
            switch_reference: state.switch_reference,
            rec,
            cadence,
            overpressure,
            step: state.step,
            checkpoints: Default::default(),
        };
        run.plan_checkpoints(Some(interval), opts.stop_after_checkpoints);
        Ok(run)
    }
}
