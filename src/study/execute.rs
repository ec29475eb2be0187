//! Running a sweep's members: shared packings, parallel members, skipping
//! what is done, recording what failed, one progress bar.
//!
//! Output folder:
//! ```text
//! DIR/sweep.toml, DIR/base.toml     the sweep file and base case as run
//! DIR/packings/<key>.h5             one packing per (geometry, packing) tables
//! DIR/members/<name>/               each member's `shockjet run` outputs
//! DIR/members/<name>/member.json    its overrides, case hash, status, error
//! DIR/results.{json,csv}            the table (a shard: results-shard-I-of-N)
//! DIR/sweep.json                    wall time, overhead, counts
//! ```
//! A member whose `member.json` says completed (or failed, unless
//! `--retry-failed`) for the same resolved case text is not run again; an
//! interrupted or never-finished member is. Members run on `jobs` worker
//! threads, each with its own rayon pool of `threads` workers; results do not
//! depend on either (each run is bitwise the same for any thread count).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use super::spec::{Member, Sweep};
use super::table::{member_row, Table};
use crate::case::Case;
use crate::output::fingerprint::fnv1a;
use crate::output::summary::{read_json, write_json};
use crate::run::checkpoint::Checkpoint;
use crate::run::{interrupt_requested, resume_run, run_case, setup, RunOptions};
use crate::{Error, Result};

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// Output folder (created).
    pub out: PathBuf,
    /// Members run at once (≥ 1).
    pub jobs: usize,
    /// rayon workers per member (≥ 1).
    pub threads: usize,
    /// Run only the i-th of N parts (1-based): members with index ≡ i − 1 (mod N).
    pub shard: Option<[usize; 2]>,
    /// Run again members that failed before.
    pub retry_failed: bool,
    /// Members write a checkpoint every this many τ, and a member that was
    /// stopped (killed, time limit, Ctrl-C) continues from its checkpoint
    /// on rerun instead of starting again (bitwise the same outputs).
    pub checkpoint_every_tau: Option<f64>,
    /// Show the overall progress bar.
    pub progress: bool,
}

/// `member.json`: what a member is and how its last run ended.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MemberRecord {
    pub index: usize,
    pub name: String,
    /// The overrides applied to the base case (the shared packing's file last).
    pub overrides: Vec<String>,
    /// FNV-1a of the resolved case text: a member is only skipped when the
    /// case it would run now is the one that ran.
    pub case_hash: String,
    /// "running", "completed", "interrupted", "failed" or "not run".
    pub status: String,
    pub error: Option<String>,
    /// Wall time of the member's run (s): of its last part when it was resumed.
    pub wall_time_s: Option<f64>,
    /// The last run continued from the member's checkpoint.
    #[serde(default)]
    pub resumed: bool,
}

/// What a sweep (or shard) did.
#[derive(Debug, Clone, Serialize)]
pub struct SweepReport {
    pub sweep: String,
    pub shard: Option<[usize; 2]>,
    pub members_in_shard: usize,
    pub ran: usize,
    pub skipped: usize,
    pub failed: usize,
    pub interrupted: bool,
    pub jobs: usize,
    pub threads: usize,
    /// Wall time of the whole sweep command (s).
    pub wall_time_s: f64,
    /// Making the shared packings (s).
    pub packing_seconds: f64,
    /// Sum of the members' run wall times (s).
    pub members_seconds: f64,
    /// The study layer's own time (s): set-up, the per-member bookkeeping
    /// (skip checks, records) divided among the workers, and the table,
    /// statistics and plots at the end.
    pub overhead_seconds: f64,
    /// overhead_seconds / wall_time_s.
    pub overhead_fraction: f64,
    #[serde(skip)]
    pub table: Table,
}

/// The hash written to `member.json` for a resolved case.
fn case_hash(case: &Case) -> String {
    format!("{:016x}", fnv1a(case.source_text.as_bytes()))
}

/// The packing key of a case: the hash of its `geometry` and `packing`
/// tables (without `packing.file`), as resolved; None when the case brings
/// its own packing file or is not a ring.
fn packing_key(case: &Case) -> Option<String> {
    if case.packing.file.is_some() || case.geometry.kind != crate::case::SceneKind::Ring {
        return None;
    }
    let mut v: toml::Value = toml::from_str(&case.source_text).ok()?;
    let t = v.as_table_mut()?;
    let mut part = toml::Table::new();
    for k in ["geometry", "packing"] {
        if let Some(x) = t.remove(k) {
            part.insert(k.into(), x);
        }
    }
    if let Some(p) = part.get_mut("packing").and_then(toml::Value::as_table_mut) {
        p.remove("file");
    }
    let text = toml::to_string(&part).ok()?;
    Some(format!("{:016x}", fnv1a(text.as_bytes())))
}

fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))
}

/// Make the shared packings the `selected` members need. A packing is made
/// (and relaxed) with the case of the first member of the whole sweep that
/// uses it, so that every shard makes the same file. Returns, per selected
/// member, the override that points it at its packing.
fn shared_packings(sweep: &Sweep, selected: &[Member], out: &Path) -> Result<Vec<Option<String>>> {
    let all = sweep.members();
    // Every member's packing key, from one parse of its case.
    let keys: Vec<Option<String>> = all
        .iter()
        .map(|m| sweep.case_of(m).map(|c| packing_key(&c)))
        .collect::<Result<_>>()?;
    let dir = out.join("packings");
    let mut overrides = Vec::with_capacity(selected.len());
    for m in selected {
        let Some(key) = &keys[m.index] else {
            overrides.push(None);
            continue;
        };
        let path = dir.join(format!("{key}.h5"));
        if !path.exists() {
            ensure_dir(&dir)?;
            let maker = keys
                .iter()
                .position(|k| k.as_ref() == Some(key))
                .expect("the member itself has this key");
            let case = sweep.case_of(&all[maker])?;
            let mut packing = setup::generate_packing(&case)?;
            setup::relax_packing(&case, &mut packing)?;
            setup::save_packing(&path, &case, &packing)?;
        }
        let abs = std::path::absolute(&path).map_err(|e| Error::io(&path, e))?;
        // TOML basic strings: escape backslashes and quotes of the path.
        let quoted = abs
            .display()
            .to_string()
            .replace('\\', "\\\\")
            .replace('"', "\\\"");
        overrides.push(Some(format!("packing.file=\"{quoted}\"")));
    }
    Ok(overrides)
}

/// Whether `dir` holds a finished run of `hash` that need not run again.
fn finished(dir: &Path, hash: &str, retry_failed: bool) -> Option<MemberRecord> {
    let record: MemberRecord = read_json(&dir.join("member.json")).ok()?;
    if record.case_hash != hash {
        return None;
    }
    match record.status.as_str() {
        "completed" if dir.join("summary.json").exists() => Some(record),
        "failed" if !retry_failed => Some(record),
        _ => None,
    }
}

/// Run one member in `dir` on `pool`; a panic is caught and recorded like
/// an error, so that one member cannot stop the sweep.
fn run_member(
    member: &Member,
    overrides: Vec<String>,
    case: &Case,
    dir: &Path,
    pool: &rayon::ThreadPool,
    checkpoint_every_tau: Option<f64>,
) -> MemberRecord {
    let mut record = MemberRecord {
        index: member.index,
        name: member.name.clone(),
        overrides,
        case_hash: case_hash(case),
        status: "running".into(),
        error: None,
        wall_time_s: None,
        resumed: false,
    };
    // A checkpoint of this very case (a member stopped before it finished)
    // is continued; any other (another case, another version) is ignored and
    // the member starts again, overwriting it.
    let checkpoint = checkpoint_every_tau
        .and_then(|_| Checkpoint::read(dir).ok())
        .filter(|c| c.check_case(case).is_ok());
    record.resumed = checkpoint.is_some();
    if let Err(e) = ensure_dir(dir).and_then(|_| write_json(&dir.join("member.json"), &record)) {
        record.status = "failed".into();
        record.error = Some(e.to_string());
        return record;
    }
    let start = Instant::now();
    let opts = RunOptions {
        checkpoint_every_tau,
        ..RunOptions::new(dir, false)
    };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        pool.install(|| match checkpoint {
            Some(c) => resume_run(case, c, &opts),
            None => run_case(case, &opts),
        })
    }));
    record.wall_time_s = Some(start.elapsed().as_secs_f64());
    match outcome {
        Ok(Ok(report)) => record.status = report.summary.status.clone(),
        Ok(Err(e)) => {
            record.status = "failed".into();
            record.error = Some(e.to_string());
        }
        Err(panic) => {
            let why = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            record.status = "failed".into();
            record.error = Some(format!("panic: {why}"));
        }
    }
    if let Err(e) = write_json(&dir.join("member.json"), &record) {
        record.error = Some(format!(
            "{}; and member.json could not be written: {e}",
            record.error.clone().unwrap_or_default()
        ));
    }
    record
}

/// Quantities derived from a member's files for the table (not in its
/// summary): the kink time in seconds, the radial impulse on the ring and
/// its source, and the inner surface's displacement and mean speed.
fn derived_columns(dir: &Path) -> Map<String, Value> {
    let mut m = Map::new();
    let Ok(r) = crate::commands::compare::read_run(dir, "member") else {
        return m;
    };
    let num = |x: Option<f64>| x.map(Value::from).unwrap_or(Value::Null);
    m.insert("kink_time_s".into(), num(r.kink_time_s));
    m.insert("impulse_radial_ns".into(), num(r.impulse_radial_ns));
    m.insert(
        "impulse_source".into(),
        Value::from(r.impulse_source.clone()),
    );
    m.insert("r_in_displacement_m".into(), num(r.r_in_displacement_m));
    m.insert(
        "inner_surface_speed_mean_m_s".into(),
        num(r
            .r_in_displacement_m
            .filter(|_| r.end_time_s > 0.0)
            .map(|d| d / r.end_time_s)),
    );
    m
}

/// The table of `members` from their folders under `out`.
pub fn table_of(sweep: &Sweep, members: &[Member], shard: Option<[usize; 2]>, out: &Path) -> Table {
    let mut table = Table::new(sweep, shard);
    for m in members {
        let dir = out.join("members").join(&m.name);
        let record = read_json::<MemberRecord>(&dir.join("member.json")).unwrap_or(MemberRecord {
            index: m.index,
            name: m.name.clone(),
            overrides: m.overrides.clone(),
            case_hash: String::new(),
            status: "not run".into(),
            error: None,
            wall_time_s: None,
            resumed: false,
        });
        let summary: Option<Value> = read_json(&dir.join("summary.json")).ok();
        let derived = if summary.is_some() {
            derived_columns(&dir)
        } else {
            Map::new()
        };
        let mut row = member_row(m, &record, summary.as_ref(), &derived);
        // The shared packing's path relative to the sweep folder: the table
        // of a sweep does not depend on where it ran (shards, --collect).
        if let (Some(Value::String(src)), Ok(root)) =
            (row.get("packing_source"), std::path::absolute(out))
        {
            if let Ok(rel) = Path::new(src).strip_prefix(&root) {
                let rel = rel.display().to_string();
                row.insert("packing_source".into(), Value::from(rel));
            }
        }
        table.rows.push(row);
    }
    table
}

/// Run a sweep (or one shard of it) and write its table; the statistics and
/// plots of a whole sweep are the caller's (see [`super::report`]).
pub fn run_sweep(sweep: &Sweep, opts: &SweepOptions) -> Result<SweepReport> {
    let wall = Instant::now();
    if opts.jobs == 0 || opts.threads == 0 {
        return Err(Error::Invalid(
            "--jobs and --threads must be integers >= 1".into(),
        ));
    }
    let out = &opts.out;
    ensure_dir(&out.join("members"))?;
    crate::output::atomic::write_atomic(&out.join("sweep.toml"), sweep.text.as_bytes())?;
    crate::output::atomic::write_atomic(&out.join("base.toml"), sweep.base_text.as_bytes())?;
    let selected: Vec<Member> = sweep
        .members()
        .into_iter()
        .filter(|m| opts.shard.is_none_or(|[i, n]| m.index % n == i - 1))
        .collect();
    let setup_seconds = wall.elapsed().as_secs_f64();

    let t_pack = Instant::now();
    let packing_overrides = shared_packings(sweep, &selected, out)?;
    let packing_seconds = t_pack.elapsed().as_secs_f64();

    // Members to run (with their full overrides and cases) and members to skip.
    let t_plan = Instant::now();
    let mut to_run = Vec::new();
    let mut skipped = 0;
    for (m, pack) in selected.iter().zip(packing_overrides) {
        let extra: Vec<String> = pack.into_iter().collect();
        let case = sweep.case_with(m, &extra)?;
        let overrides: Vec<String> = m.overrides.iter().chain(&extra).cloned().collect();
        let dir = out.join("members").join(&m.name);
        if finished(&dir, &case_hash(&case), opts.retry_failed).is_some() {
            skipped += 1;
        } else {
            to_run.push((m.clone(), overrides, case, dir));
        }
    }
    let mut bookkeeping = t_plan.elapsed().as_secs_f64();

    let bar = opts.progress.then(|| {
        let bar = indicatif::ProgressBar::new(to_run.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} members ETA {eta} {msg}",
            )
            .expect("valid template"),
        );
        if skipped > 0 {
            bar.println(format!("{skipped} member(s) already finished: skipped"));
        }
        bar
    });
    crate::run::install_interrupt_handler();
    let next = AtomicUsize::new(0);
    let records: Mutex<Vec<MemberRecord>> = Mutex::new(Vec::new());
    let worker_overhead: Mutex<f64> = Mutex::new(0.0);
    let workers = opts.jobs.min(to_run.len()).max(1);
    let pool_error: Mutex<Option<String>> = Mutex::new(None);
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                let pool = match rayon::ThreadPoolBuilder::new()
                    .num_threads(opts.threads)
                    .build()
                {
                    Ok(p) => p,
                    Err(e) => {
                        *pool_error.lock().expect("not poisoned") = Some(e.to_string());
                        return;
                    }
                };
                let mut own = 0.0;
                loop {
                    if interrupt_requested() {
                        break;
                    }
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    let Some((m, overrides, case, dir)) = to_run.get(k) else {
                        break;
                    };
                    let t = Instant::now();
                    let record = run_member(
                        m,
                        overrides.clone(),
                        case,
                        dir,
                        &pool,
                        opts.checkpoint_every_tau,
                    );
                    own += t.elapsed().as_secs_f64() - record.wall_time_s.unwrap_or(0.0);
                    if let Some(bar) = &bar {
                        bar.inc(1);
                        bar.set_message(format!("{} {}", m.name, record.status));
                        if let Some(e) = &record.error {
                            bar.println(format!("{}: failed: {e}", m.name));
                        }
                    }
                    records.lock().expect("not poisoned").push(record);
                }
                *worker_overhead.lock().expect("not poisoned") += own;
            });
        }
    });
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    if let Some(e) = pool_error.into_inner().expect("not poisoned") {
        return Err(Error::Invalid(format!("--threads: {e}")));
    }
    let records = records.into_inner().expect("not poisoned");
    bookkeeping += worker_overhead.into_inner().expect("not poisoned") / workers as f64;

    let t_table = Instant::now();
    let table = table_of(sweep, &selected, opts.shard, out);
    table.write(out)?;
    let table_seconds = t_table.elapsed().as_secs_f64();

    let members_seconds = records
        .iter()
        .filter_map(|r| r.wall_time_s)
        .fold(0.0, |a, t| a + t);
    let wall_time_s = wall.elapsed().as_secs_f64();
    let overhead_seconds = setup_seconds + bookkeeping + table_seconds;
    Ok(SweepReport {
        sweep: sweep.name.clone(),
        shard: opts.shard,
        members_in_shard: selected.len(),
        ran: records.len(),
        skipped,
        failed: records.iter().filter(|r| r.status == "failed").count(),
        interrupted: interrupt_requested(),
        jobs: opts.jobs,
        threads: opts.threads,
        wall_time_s,
        packing_seconds,
        members_seconds,
        overhead_seconds,
        overhead_fraction: overhead_seconds / wall_time_s.max(f64::MIN_POSITIVE),
        table,
    })
}
