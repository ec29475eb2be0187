//! The HDF5 file of one run: header (case text, packing), particle snapshots
//! appended as the run goes, time series of the diagnostics.
//!
//! # Atomicity and appending: the trade-off
//! A run cannot rewrite its whole file at every snapshot: at paper scale a
//! snapshot is ~50 MB (10^6 grains × 49 bytes), so rewriting would cost
//! O(snapshots²) bytes, and keeping all snapshots in memory would cost
//! gigabytes. Instead [`RunFile`] writes a *staging* file `<name>.tmp` next to
//! the final path and edits it in place with `hdf5-pure`'s crash-consistent
//! commits (new data and headers are appended, the superblock is repointed
//! last, `fsync` at each barrier): after every [`RunFile::append_snapshot`]
//! and [`RunFile::checkpoint`] the staging file is a complete, valid HDF5 file
//! that h5py can open (see the lock note below). [`RunFile::finish`] — called at the normal end, on a
//! `Run` error and from the Ctrl-C path — writes the time series, marks the
//! file `complete = 1`, closes it and renames it to the final name. So:
//! - the final name only ever holds a finished file (atomic rename);
//! - a killed process (SIGKILL, power loss) leaves `<name>.tmp`, valid up to
//!   its last commit, with `complete = 0`; it can be renamed by hand;
//! - cost per snapshot is proportional to the snapshot, plus a few fsync
//!   barriers and a `/snapshots` header that grows with the count (small
//!   snapshots: ~12 ms each at the start, ~18 ms at the 2000th);
//! - the per-particle datasets are chunked by [`SNAPSHOT_CHUNK_ROWS`]
//!   particles, byte-shuffled and deflated ([`SNAPSHOT_DEFLATE_LEVEL`]):
//!   21 B per grain for a ring at rest, 43 B once every grain moves, against
//!   49 B uncompressed; the deflate (single-threaded, in the run's thread)
//!   is most of the cost, ~0.5 s per snapshot at 10^6 grains against hours of
//!   stepping between the paper case's snapshots (docs/performance.md,
//!   "Output and memory at 10^6 grains", which is also why the write is not
//!   moved to a background thread);
//! - while the run holds the staging file it keeps an exclusive OS lock on
//!   it (two runs can never write one file); to peek at it with h5py or
//!   h5dump meanwhile, set `HDF5_USE_FILE_LOCKING=FALSE` (libhdf5 otherwise
//!   refuses: "unable to lock file"). The finished file has no lock;
//! - the time series are held in memory (a few MB: rows × columns × 8 B) and
//!   rewritten whole at each checkpoint, which the run loop calls at its own
//!   cadence (e.g. with each snapshot).

use std::path::{Path, PathBuf};

use hdf5_pure::{AttrValue, FileAccessProperties, MemoryStrategy};

use crate::output::atomic::{sync_parent_dir, tmp_path};
use crate::output::h5::{H5File, H5Tree};
use crate::{Error, Result};

/// Group holding the snapshots.
pub const SNAPSHOTS: &str = "snapshots";
/// Group holding the time series.
pub const TIMESERIES: &str = "timeseries";

/// One particle snapshot, borrowed from the run's state. All slices have one
/// entry per particle, in the same order.
#[derive(Debug, Clone, Copy)]
pub struct Snapshot<'a> {
    /// Physical time, s.
    pub time_s: f64,
    /// Scaled time τ = t/(w/D), dimensionless.
    pub tau: f64,
    /// Solver step number at which the snapshot was taken.
    pub step: u64,
    /// Particle centres `[x, y]`, m (stored n×2, row i = particle i). Write
    /// particles in their original (packing) order so rows match across
    /// snapshots even if the DEM sorts particles internally.
    pub position: &'a [[f64; 2]],
    /// Particle velocities `[vx, vy]`, m/s (stored n×2).
    pub velocity: &'a [[f64; 2]],
    /// In-plane angular velocity ω_z, rad/s.
    pub angular_velocity: &'a [f64],
    /// Particle radii, m.
    pub radius: &'a [f64],
    /// Whether each particle is exposed to the cavity gas (force mode:
    /// inner-perimeter / cusp particles); stored as u8 0/1. `None` in the
    /// gas modes (no dataset written).
    pub exposed: Option<&'a [bool]>,
    /// Gas fields on the grid (gas modes): written under `gas/` as
    /// (n_θ, n_r) arrays with a `unit` attribute each.
    pub gas: Option<&'a coupling::GasFields>,
}

/// A snapshot read back from a file (owned).
#[derive(Debug, Clone, PartialEq)]
pub struct SnapshotData {
    /// Index in `/snapshots` (the group name as a number).
    pub index: usize,
    /// Physical time, s.
    pub time_s: f64,
    /// Scaled time τ, dimensionless.
    pub tau: f64,
    /// Solver step number.
    pub step: u64,
    /// Particle centres, m.
    pub position: Vec<[f64; 2]>,
    /// Particle velocities, m/s.
    pub velocity: Vec<[f64; 2]>,
    /// Angular velocity, rad/s.
    pub angular_velocity: Vec<f64>,
    /// Radii, m.
    pub radius: Vec<f64>,
    /// Exposure flags (force mode), `None` when the snapshot has none.
    pub exposed: Option<Vec<bool>>,
}

/// What one appended snapshot holds (for `run.xdmf`, which describes the
/// file without reading it back).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SnapshotLayout {
    /// Index in `/snapshots` (group `NNNNNN`).
    pub index: usize,
    /// Physical time, s.
    pub time_s: f64,
    /// Number of particles (rows of `position`).
    pub particles: usize,
    /// Whether the `exposed` dataset was written.
    pub exposed: bool,
    /// Shape (n_θ, n_r) of the `gas/` fields, when written.
    pub gas: Option<(usize, usize)>,
}

/// Diagnostic time series: one time column and named f64 columns with units.
/// Missing values are NaN (say so where a diagnostic can be undefined).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct TimeSeries {
    names: Vec<String>,
    units: Vec<String>,
    time_s: Vec<f64>,
    columns: Vec<Vec<f64>>,
}

impl TimeSeries {
    /// Columns as `(name, unit)`, e.g. `("r_inner_mean", "m")`. Names must be
    /// non-empty, unique, without '/', and not `time_s` (that column is
    /// implicit).
    pub fn new(columns: &[(&str, &str)]) -> Result<Self> {
        let mut names = Vec::with_capacity(columns.len());
        for (name, _) in columns {
            if name.is_empty() || name.contains('/') || *name == "time_s" {
                return Err(Error::Invalid(format!(
                    "time series column '{name}': names must be non-empty, without '/', and not 'time_s'"
                )));
            }
            if names.iter().any(|n: &String| n == name) {
                return Err(Error::Invalid(format!(
                    "time series column '{name}' given twice"
                )));
            }
            names.push((*name).to_owned());
        }
        Ok(Self {
            names,
            units: columns.iter().map(|(_, u)| (*u).to_owned()).collect(),
            time_s: Vec::new(),
            columns: vec![Vec::new(); columns.len()],
        })
    }

    /// Append one row: time in s and one value per column, in column order.
    pub fn push(&mut self, time_s: f64, values: &[f64]) -> Result<()> {
        if values.len() != self.names.len() {
            return Err(Error::Invalid(format!(
                "time series row has {} values, expected {} ({})",
                values.len(),
                self.names.len(),
                self.names.join(", ")
            )));
        }
        if !time_s.is_finite() {
            return Err(Error::Run(format!(
                "time series row at time_s = {time_s}: time is not finite"
            )));
        }
        self.time_s.push(time_s);
        for (col, &v) in self.columns.iter_mut().zip(values) {
            col.push(v);
        }
        Ok(())
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// True when no row was pushed.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Column names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Unit of a column.
    pub fn unit(&self, name: &str) -> Option<&str> {
        let i = self.names.iter().position(|n| n == name)?;
        Some(&self.units[i])
    }

    /// Times of the rows, s.
    pub fn time_s(&self) -> &[f64] {
        &self.time_s
    }

    /// Values of a column.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let i = self.names.iter().position(|n| n == name)?;
        Some(&self.columns[i])
    }
}

/// What a run checkpoint keeps of a [`RunFile`]: how many snapshots the
/// staging file held when it was taken (what they hold, for `run.xdmf`) and
/// the time series in memory. The snapshots themselves stay in the staging
/// file, which [`RunFile::resume`] cuts back to them.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct RunFileState {
    layouts: Vec<SnapshotLayout>,
    series: TimeSeries,
}

/// Root attributes that only [`RunFile::finish`] and the end of a run set;
/// a resumed file must not keep those of an earlier, stopped end.
const END_ATTRS: &[&str] = &["status", "snapshot_count", "sound_speed_final_m_s"];

/// The HDF5 output of one run (see the module docs for the atomicity model).
///
/// Dropping a `RunFile` without [`finish`](Self::finish) closes the staging
/// file and leaves it as `<name>.tmp` (valid, `complete = 0`).
pub struct RunFile {
    final_path: PathBuf,
    staging_path: PathBuf,
    file: Option<hdf5_pure::File>,
    snapshot_count: usize,
    layouts: Vec<SnapshotLayout>,
    series: TimeSeries,
    /// Whether `/timeseries` exists in the staging file (must be deleted
    /// before it is rewritten).
    series_written: bool,
    /// Deflate level of the snapshots' per-particle datasets; `None`:
    /// contiguous, uncompressed.
    deflate: Option<u32>,
    /// Wall time spent in committed batches of edits (writes + fsync), s.
    write_seconds: f64,
}

impl std::fmt::Debug for RunFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunFile")
            .field("final_path", &self.final_path)
            .field("snapshot_count", &self.snapshot_count)
            .field("series_rows", &self.series.len())
            .finish()
    }
}

impl RunFile {
    /// Start the run file for `path` from `header` (e.g. `/case/text`,
    /// `/packing/...`, root attributes) and the time-series columns. The header
    /// must not already hold `/snapshots` or `/timeseries`. Writes
    /// `<name>.tmp`; the parent directory must exist.
    pub fn create(path: &Path, header: &H5Tree, series: TimeSeries) -> Result<Self> {
        for reserved in [SNAPSHOTS, TIMESERIES] {
            if header.root().children.contains_key(reserved) {
                return Err(Error::Invalid(format!(
                    "run file header must not contain '/{reserved}' (RunFile writes it)"
                )));
            }
        }
        if !series.is_empty() {
            return Err(Error::Invalid(
                "RunFile::create takes an empty TimeSeries (rows are pushed during the run)".into(),
            ));
        }
        let staging_path = tmp_path(path)?;
        let mut tree = header.clone();
        tree.create_group(SNAPSHOTS)?;
        tree.set_attr("/", "complete", 0i64)?;
        let bytes = tree.to_bytes()?;
        {
            use std::io::Write;
            let mut f =
                std::fs::File::create(&staging_path).map_err(|e| Error::io(&staging_path, e))?;
            f.write_all(&bytes)
                .and_then(|()| f.sync_all())
                .map_err(|e| Error::io(&staging_path, e))?;
        }
        // Bounded: never mirror the whole file in memory (files of GBs).
        let props = FileAccessProperties::default().with_memory_strategy(MemoryStrategy::Bounded);
        let file = hdf5_pure::File::open_rw_with_options(&staging_path, props)
            .map_err(|e| h5_io(&staging_path, "open for appending", e))?;
        Ok(Self {
            final_path: path.to_path_buf(),
            staging_path,
            file: Some(file),
            snapshot_count: 0,
            layouts: Vec::new(),
            series,
            series_written: false,
            deflate: Some(SNAPSHOT_DEFLATE_LEVEL),
            write_seconds: 0.0,
        })
    }

    /// The state a run checkpoint keeps (see [`RunFileState`]); call it
    /// right after a commit (a snapshot, [`Self::checkpoint`]): the
    /// snapshots it counts must be in the staging file.
    pub fn state(&self) -> RunFileState {
        RunFileState {
            layouts: self.layouts.clone(),
            series: self.series.clone(),
        }
    }

    /// Continue the run file for `path` from a checkpoint's `state`: open
    /// the staging file `<name>.tmp` left by the stopped run (or, when the
    /// run ended by Ctrl-C or a failure and so renamed it, the finished file,
    /// moved back to the staging name) and cut it back to what it held at the
    /// checkpoint: snapshots appended after it are deleted, `/timeseries`
    /// (rewritten from `state` at the next commit) and the end-of-run
    /// attributes are removed, `complete = 0`. Refused when the file lacks a
    /// snapshot the checkpoint counts.
    pub fn resume(path: &Path, state: RunFileState) -> Result<Self> {
        let staging_path = tmp_path(path)?;
        if !staging_path.exists() {
            if !path.exists() {
                return Err(Error::Invalid(format!(
                    "--resume: neither {} nor {} exists: the checkpoint's snapshots are \
                     kept there, so the run cannot be resumed (start it again)",
                    staging_path.display(),
                    path.display()
                )));
            }
            std::fs::rename(path, &staging_path).map_err(|e| Error::io(&staging_path, e))?;
            sync_parent_dir(&staging_path)?;
        }
        let props = FileAccessProperties::default().with_memory_strategy(MemoryStrategy::Bounded);
        let file = hdf5_pure::File::open_rw_with_options(&staging_path, props)
            .map_err(|e| h5_io(&staging_path, "open for resuming", e))?;
        let count = state.layouts.len();
        let mut run = Self {
            final_path: path.to_path_buf(),
            staging_path,
            file: Some(file),
            snapshot_count: count,
            layouts: state.layouts,
            series: state.series,
            series_written: false,
            deflate: Some(SNAPSHOT_DEFLATE_LEVEL),
            write_seconds: 0.0,
        };
        let (names, has_series, attrs) = run.edit("list the staging file", |file| {
            let root = file.root();
            let names = file.group(SNAPSHOTS)?.groups()?;
            let has_series = root.groups()?.iter().any(|g| g == TIMESERIES);
            Ok((names, has_series, root.attrs()?))
        })?;
        let mut present = vec![false; count];
        let mut extra = Vec::new();
        for name in names {
            match name.parse::<usize>() {
                Ok(i) if i < count => present[i] = true,
                _ => extra.push(name),
            }
        }
        if let Some(missing) = present.iter().position(|p| !p) {
            return Err(Error::Invalid(format!(
                "--resume: {} lacks /{SNAPSHOTS}/{missing:06}, which the checkpoint counts \
                 ({count} snapshots): the file is not the one of this checkpoint",
                run.staging_path.display()
            )));
        }
        run.edit("cut back to the checkpoint", |file| {
            let root = file.root();
            for name in &extra {
                root.delete(&format!("{SNAPSHOTS}/{name}"))?;
            }
            if has_series {
                root.delete(TIMESERIES)?;
            }
            for name in END_ATTRS {
                if attrs.contains_key(*name) {
                    root.remove_attr(name)?;
                }
            }
            root.set_attr("complete", AttrValue::I64(0))?;
            file.commit()
        })?;
        Ok(run)
    }

    /// How the snapshots appended from now on store their per-particle
    /// datasets: `Some(level)` (the default, [`SNAPSHOT_DEFLATE_LEVEL`]):
    /// chunked by [`SNAPSHOT_CHUNK_ROWS`] particles, shuffled and deflated at
    /// `level` (0–9); `None`: contiguous and uncompressed, the layout of
    /// the files written before snapshots were compressed (for
    /// measurements). Readers see the same values either way.
    pub fn set_snapshot_deflate(&mut self, level: Option<u32>) -> Result<()> {
        if level.is_some_and(|l| l > 9) {
            return Err(Error::Invalid(format!(
                "snapshot deflate level {level:?}: must be 0..=9"
            )));
        }
        self.deflate = level;
        Ok(())
    }

    /// The path the finished file will have.
    pub fn final_path(&self) -> &Path {
        &self.final_path
    }

    /// The staging file being written (`<name>.tmp`).
    pub fn staging_path(&self) -> &Path {
        &self.staging_path
    }

    /// Snapshots appended so far.
    pub fn snapshot_count(&self) -> usize {
        self.snapshot_count
    }

    /// What each snapshot appended so far holds, in order.
    pub fn snapshot_layouts(&self) -> &[SnapshotLayout] {
        &self.layouts
    }

    /// The time series held in memory (written at checkpoints).
    pub fn timeseries(&self) -> &TimeSeries {
        &self.series
    }

    /// Append one time-series row (memory only; see [`checkpoint`](Self::checkpoint)).
    pub fn push_timeseries(&mut self, time_s: f64, values: &[f64]) -> Result<()> {
        self.series.push(time_s, values)
    }

    /// Run one batch of staged edits that ends in a commit.
    ///
    /// On error the run file is abandoned: edits staged but not committed
    /// (say half a snapshot) must never reach the file, and `hdf5-pure` can
    /// neither discard them nor close without committing them, so the handle
    /// is leaked (the OS closes it at exit). The staging file stays valid as of
    /// its last successful commit; later calls return an error.
    fn edit<R>(
        &mut self,
        what: &str,
        batch: impl FnOnce(&hdf5_pure::File) -> std::result::Result<R, hdf5_pure::Error>,
    ) -> Result<R> {
        let Some(file) = self.file.as_ref() else {
            return Err(Error::io(
                &self.staging_path,
                std::io::Error::other(format!(
                    "{what}: run file unusable (finished, or an earlier write failed)"
                )),
            ));
        };
        let t0 = std::time::Instant::now();
        let result = batch(file);
        self.write_seconds += t0.elapsed().as_secs_f64();
        match result {
            Ok(r) => Ok(r),
            Err(e) => {
                std::mem::forget(self.file.take());
                Err(h5_io(&self.staging_path, what, e))
            }
        }
    }

    /// Write `/snapshots/NNNNNN` (N = [`snapshot_count`](Self::snapshot_count)
    /// before the call, 6 digits) and commit. Returns the index.
    pub fn append_snapshot(&mut self, s: &Snapshot<'_>) -> Result<usize> {
        let n = s.position.len();
        for (name, len) in [
            ("velocity", s.velocity.len()),
            ("angular_velocity", s.angular_velocity.len()),
            ("radius", s.radius.len()),
            ("exposed", s.exposed.map_or(n, <[bool]>::len)),
        ] {
            if len != n {
                return Err(Error::Invalid(format!(
                    "snapshot at time_s = {}: '{name}' has {len} entries, position has {n}",
                    s.time_s
                )));
            }
        }
        let index = self.snapshot_count;
        let group = format!("{SNAPSHOTS}/{index:06}");
        let exposed: Option<Vec<u8>> = s
            .exposed
            .map(|flags| flags.iter().map(|&e| u8::from(e)).collect());
        let position = s.position.as_flattened();
        let velocity = s.velocity.as_flattened();
        let (time_s, tau, step) = (s.time_s, s.tau, s.step);
        let shape2 = [n as u64, 2];
        let rows = chunk_rows(n);
        let deflate = self.deflate;
        self.edit(&format!("append /{group}"), |file| {
            let root = file.root();
            root.create_group_with(&group, |g| {
                g.set_attr("time_s", AttrValue::F64(time_s));
                g.set_attr("tau", AttrValue::F64(tau));
                g.set_attr("step", AttrValue::U64(step));
            })?;
            root.create_dataset(&format!("{group}/position"), |b| {
                compressed(
                    b.with_f64_data(position).with_shape(&shape2),
                    &[rows, 2],
                    deflate,
                );
            })?;
            root.create_dataset(&format!("{group}/velocity"), |b| {
                compressed(
                    b.with_f64_data(velocity).with_shape(&shape2),
                    &[rows, 2],
                    deflate,
                );
            })?;
            root.create_dataset(&format!("{group}/angular_velocity"), |b| {
                compressed(b.with_f64_data(s.angular_velocity), &[rows], deflate);
            })?;
            root.create_dataset(&format!("{group}/radius"), |b| {
                compressed(b.with_f64_data(s.radius), &[rows], deflate);
            })?;
            if let Some(exposed) = &exposed {
                root.create_dataset(&format!("{group}/exposed"), |b| {
                    compressed(b.with_u8_data(exposed), &[rows], deflate);
                })?;
            }
            if let Some(g) = s.gas {
                let shape = [g.theta.len() as u64, g.r.len() as u64];
                let (r_unit, t_unit, t_name) = if g.planar {
                    ("m", "m", "y")
                } else {
                    ("m", "rad", "theta")
                };
                root.create_group(&format!("{group}/gas"))?;
                let axes: [(&str, &[f64], &str); 2] = [
                    (if g.planar { "x" } else { "r" }, &g.r, r_unit),
                    (t_name, &g.theta, t_unit),
                ];
                for (name, values, unit) in axes {
                    root.create_dataset(&format!("{group}/gas/{name}"), |b| {
                        b.with_f64_data(values)
                            .set_attr("unit", AttrValue::VarLenString(unit.into()));
                    })?;
                }
                let fields: [(&str, &[f64], &str); 5] = [
                    ("density", &g.density, "kg/m^3"),
                    ("velocity_r", &g.velocity_r, "m/s"),
                    ("velocity_theta", &g.velocity_theta, "m/s"),
                    ("pressure", &g.pressure, "Pa"),
                    ("alpha", &g.alpha, "1"),
                ];
                for (name, values, unit) in fields {
                    root.create_dataset(&format!("{group}/gas/{name}"), |b| {
                        b.with_f64_data(values)
                            .with_shape(&shape)
                            .set_attr("unit", AttrValue::VarLenString(unit.into()));
                    })?;
                }
            }
            file.commit()
        })?;
        self.layouts.push(SnapshotLayout {
            index,
            time_s,
            particles: n,
            exposed: s.exposed.is_some(),
            gas: s.gas.map(|g| (g.theta.len(), g.r.len())),
        });
        self.snapshot_count += 1;
        Ok(index)
    }

    /// Replace the scalar UTF-8 string dataset at `path` (e.g. `/case/text`
    /// when a resumed run is extended to a later end); committed at once.
    pub fn replace_text(&mut self, path: &str, text: &str) -> Result<()> {
        let path = super::split_path(path)?.join("/");
        self.edit(&format!("replace /{path}"), |file| {
            let root = file.root();
            root.delete(&path)?;
            root.create_dataset(&path, |b| {
                b.with_vlen_strings(&[text]).with_shape(&[]);
            })?;
            file.commit()
        })
    }

    /// Set an attribute on an existing group of the staging file (e.g. on "/"
    /// at the end of a run: `stopped_by = "ctrl-c"`); committed at once.
    pub fn set_group_attr(
        &mut self,
        group: &str,
        name: &str,
        value: impl Into<super::Attr>,
    ) -> Result<()> {
        let parts = super::split_path(group)?;
        let value = value.into().to_h5();
        self.edit(&format!("attribute '{name}' on '{group}'"), |file| {
            let handle = if parts.is_empty() {
                file.root()
            } else {
                file.group(&parts.join("/"))?
            };
            handle.set_attr(name, value)?;
            file.commit()
        })
    }

    /// Write the time series held in memory to `/timeseries` (replacing the
    /// previous copy) and commit. After this the staging file holds everything
    /// recorded so far.
    pub fn checkpoint(&mut self) -> Result<()> {
        if self.series_written {
            // Delete and re-create in separate commits, so no batch both
            // frees and re-links one path. In between the file is valid, just
            // without /timeseries; the freed space is reused by the rewrite.
            self.edit("replace /timeseries", |file| {
                file.root().delete(TIMESERIES)?;
                file.commit()
            })?;
            self.series_written = false;
        }
        let series = std::mem::take(&mut self.series);
        let result = self.edit("write /timeseries", |file| {
            let root = file.root();
            root.create_group(TIMESERIES)?;
            root.create_dataset(&format!("{TIMESERIES}/time_s"), |b| {
                b.with_f64_data(&series.time_s)
                    .set_attr("unit", AttrValue::VarLenString("s".into()));
            })?;
            for ((name, unit), values) in
                series.names.iter().zip(&series.units).zip(&series.columns)
            {
                root.create_dataset(&format!("{TIMESERIES}/{name}"), |b| {
                    b.with_f64_data(values)
                        .set_attr("unit", AttrValue::VarLenString(unit.clone()));
                })?;
            }
            file.commit()
        });
        self.series = series;
        result?;
        self.series_written = true;
        Ok(())
    }

    /// Wall time spent writing to the staging file so far (snapshots, time
    /// series, attributes; the edits, their commits and fsyncs), s.
    pub fn write_seconds(&self) -> f64 {
        self.write_seconds
    }

    /// [`finish`](Self::finish), and the wall time of all writes to the file
    /// by this `RunFile`, the finish included (s).
    pub fn finish_timed(self) -> Result<(PathBuf, f64)> {
        let t0 = std::time::Instant::now();
        let before = self.write_seconds;
        let path = self.finish()?;
        Ok((path, before + t0.elapsed().as_secs_f64()))
    }

    /// Checkpoint, mark the file `complete = 1` with its `snapshot_count`,
    /// close it and rename it to the final path. Returns the final path.
    pub fn finish(mut self) -> Result<PathBuf> {
        self.checkpoint()?;
        let count = i64::try_from(self.snapshot_count).unwrap_or(i64::MAX);
        self.edit("mark complete", |file| {
            let root = file.root();
            root.set_attr("snapshot_count", AttrValue::I64(count))?;
            root.set_attr("complete", AttrValue::I64(1))?;
            file.commit()
        })?;
        if let Some(file) = self.file.take() {
            file.close()
                .map_err(|e| h5_io(&self.staging_path, "close", e))?;
        }
        std::fs::rename(&self.staging_path, &self.final_path)
            .map_err(|e| Error::io(&self.final_path, e))?;
        sync_parent_dir(&self.final_path)?;
        Ok(self.final_path.clone())
    }
}

impl Drop for RunFile {
    fn drop(&mut self) {
        if let Some(file) = self.file.take() {
            // Not finished: keep the staging file, valid up to its last commit.
            let _ = file.close();
        }
    }
}

/// Rows (particles) per chunk of a snapshot's per-particle datasets: 2^15,
/// 512 KiB of an n×2 f64 array, 256 KiB of a 1D one (fewer for a smaller
/// snapshot: one chunk of n rows, at least 1).
///
/// Kept ≤ 65 535: `hdf5-pure` 0.47 encodes a larger chunk dimension in 4
/// bytes where libhdf5 ≥ 1.14 computes 3 and refuses to open the dataset
/// ("stored chunk dimension encoding length does not match", h5py 3.16);
/// up to 0xFFFF both agree on 2 bytes.
pub const SNAPSHOT_CHUNK_ROWS: u64 = 1 << 15;

/// Deflate (zlib) level of the snapshots' per-particle datasets, after the
/// byte shuffle. 1 is the fastest level; higher levels shrink the files by a
/// few per cent more at 2–4× the time (docs/performance.md, "Output and
/// memory at 10^6 grains").
pub const SNAPSHOT_DEFLATE_LEVEL: u32 = 1;

/// Chunk rows for a snapshot of `n` particles.
fn chunk_rows(n: usize) -> u64 {
    (n as u64).clamp(1, SNAPSHOT_CHUNK_ROWS)
}

/// Store a per-particle dataset chunked along the particles (`chunk` = rows,
/// then the full width of the other axes), byte-shuffled and deflated: the
/// filters h5py and h5dump read without plugins. Lossless, and deterministic
/// (the same values give the same bytes).
/// `None`: contiguous and uncompressed (see [`RunFile::set_snapshot_deflate`]).
fn compressed(b: &mut hdf5_pure::DatasetBuilder, chunk: &[u64], level: Option<u32>) {
    if let Some(level) = level {
        b.with_chunks(chunk).with_shuffle().with_deflate(level);
    }
}

fn h5_io(path: &Path, what: &str, e: hdf5_pure::Error) -> Error {
    match e {
        hdf5_pure::Error::Io(io) => Error::io(path, io),
        other => Error::io(path, std::io::Error::other(format!("{what}: {other}"))),
    }
}

impl H5File {
    /// Indices of the snapshots in `/snapshots`, ascending.
    pub fn snapshot_indices(&self) -> Result<Vec<usize>> {
        let mut indices = Vec::new();
        for name in self.groups(SNAPSHOTS)? {
            let index = name.parse::<usize>().map_err(|_| {
                Error::Invalid(format!(
                    "{}: snapshot group '/{SNAPSHOTS}/{name}' is not a number",
                    self.path().display()
                ))
            })?;
            indices.push(index);
        }
        indices.sort_unstable();
        Ok(indices)
    }

    /// Read `/snapshots/NNNNNN`.
    pub fn snapshot(&self, index: usize) -> Result<SnapshotData> {
        let g = format!("{SNAPSHOTS}/{index:06}");
        let step = match self.attr(&g, "step")? {
            super::Attr::I64(i) if i >= 0 => i as u64,
            other => {
                return Err(Error::Invalid(format!(
                    "{}: '/{g}' attribute step = {other:?}, expected an integer >= 0",
                    self.path().display()
                )))
            }
        };
        Ok(SnapshotData {
            index,
            time_s: self.attr_f64(&g, "time_s")?,
            tau: self.attr_f64(&g, "tau")?,
            step,
            position: self.read_vec2(&format!("{g}/position"))?,
            velocity: self.read_vec2(&format!("{g}/velocity"))?,
            angular_velocity: self.read_1d(&format!("{g}/angular_velocity"))?,
            radius: self.read_1d(&format!("{g}/radius"))?,
            exposed: if self.datasets(&g)?.iter().any(|d| d == "exposed") {
                Some(
                    self.read_1d::<u8>(&format!("{g}/exposed"))?
                        .into_iter()
                        .map(|e| e != 0)
                        .collect(),
                )
            } else {
                None
            },
        })
    }

    /// Read `/timeseries` back (columns in name order, units from the `unit`
    /// attributes).
    pub fn timeseries(&self) -> Result<TimeSeries> {
        let time_s = self.read_1d::<f64>(&format!("{TIMESERIES}/time_s"))?;
        let mut series = TimeSeries::default();
        for name in self.datasets(TIMESERIES)? {
            if name == "time_s" {
                continue;
            }
            let path = format!("{TIMESERIES}/{name}");
            let values = self.read_1d::<f64>(&path)?;
            if values.len() != time_s.len() {
                return Err(Error::Invalid(format!(
                    "{}: '/{path}' has {} rows, time_s has {}",
                    self.path().display(),
                    values.len(),
                    time_s.len()
                )));
            }
            let unit = self.attr_text(&path, "unit").unwrap_or_default();
            series.names.push(name);
            series.units.push(unit);
            series.columns.push(values);
        }
        series.time_s = time_s;
        Ok(series)
    }
}
