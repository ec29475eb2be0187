//! The run's progress bar and its estimate of the time left.
//!
//! The bar counts DEM steps (the step is fixed for a run, so steps are
//! simulated time). indicatif's own `{eta}` is the steps left at its recent
//! rate (an exponential average over ~15 s); in a run the cost of a step is
//! not constant: it grows as the compaction front sets more of the ring in
//! motion (more contacts, more neighbour rows scanned, more rebuilds), then
//! levels off. [`Eta`] therefore extrapolates the cost per step: it fits the
//! wall time against the step over the recent part of the run (the last
//! half of the steps done) with a parabola, i.e. a cost per step that
//! changes linearly, and integrates that cost to the end; a growth is taken
//! at a quarter of its fitted rate ([`GROWTH_TAKEN`]: the growth stops when
//! the whole ring moves, which a straight line does not know), a fall not at
//! all (the cost is kept at its present value). docs/performance.md ("Output and memory at 10^6
//! grains") has the measured accuracy.
//!
//! `SHOCKJET_PROGRESS_LOG=FILE` writes one line per update of the estimate
//! (wall s, step, total steps, τ, the estimate of the time left in s,
//! indicatif's `{eta}` in s, the row updates so far), with or without a terminal, to check the
//! estimate against the time the run then really took.

use std::io::Write;
use std::time::{Duration, Instant};

/// Points of (step, wall s) kept for the fit; when full, every other one is
/// dropped (memory stays bounded however long the run).
const MAX_POINTS: usize = 4096;
/// Seconds between two points (and two updates of the estimate).
const EVERY_S: f64 = 0.5;
/// The share of the fitted growth of the cost per step that is carried to
/// the end of the run (see the module docs): chosen on a 148k-grain ring
/// whose cost grew 2.5× and levelled off (docs/performance.md).
const GROWTH_TAKEN: f64 = 0.25;

/// The estimate of the time left (see the module docs).
#[derive(Debug, Clone)]
pub(super) struct Eta {
    /// Steps at the end of the run.
    total: u64,
    /// (step, wall s since the start of this process's loop), ascending.
    points: Vec<(u64, f64)>,
}

impl Eta {
    /// A run at `step` of `total` steps, now.
    pub(super) fn new(step: u64, total: u64) -> Self {
        Self {
            total,
            points: vec![(step, 0.0)],
        }
    }

    /// Record that `step` was reached `wall_s` after the start.
    pub(super) fn record(&mut self, step: u64, wall_s: f64) {
        if self.points.last().is_some_and(|&(s, _)| s >= step) {
            return;
        }
        if self.points.len() == MAX_POINTS {
            // Keep the first point, then every other one.
            let kept: Vec<_> = self.points.iter().copied().step_by(2).collect();
            self.points = kept;
        }
        self.points.push((step, wall_s));
    }

    /// Seconds left, estimated at the last recorded point; `None` before two
    /// points.
    pub(super) fn seconds_left(&self) -> Option<f64> {
        let &(s_now, _) = self.points.last()?;
        let &(s_first, _) = self.points.first()?;
        if self.points.len() < 2 || s_now <= s_first {
            return None;
        }
        let left = self.total.saturating_sub(s_now) as f64;
        // The last half of the steps done.
        let from = s_now - (s_now - s_first) / 2;
        let start = self
            .points
            .iter()
            .rposition(|&(s, _)| s <= from)
            .unwrap_or(0);
        let window = &self.points[start..];
        let (cost, growth) = fit_cost(window, s_now);
        let growth = if growth > 0.0 {
            GROWTH_TAKEN * growth
        } else {
            0.0
        };
        Some((cost * left + 0.5 * growth * left * left).max(0.0))
    }
}

/// Least-squares fit of wall = a + b·x + c·x² (x = step − `at`) over
/// `points`: the cost per step at `at` (b) and its change per step (2c).
/// With three points or fewer, or a singular fit, the mean cost over the
/// points and no change.
fn fit_cost(points: &[(u64, f64)], at: u64) -> (f64, f64) {
    let (&(s0, w0), &(s1, w1)) = (
        points.first().expect("two points"),
        points.last().expect(""),
    );
    let mean = (w1 - w0) / (s1 - s0).max(1) as f64;
    if points.len() <= 3 {
        return (mean, 0.0);
    }
    // Scaled abscissae for conditioning: x in [-1, 0].
    let span = (at - s0).max(1) as f64;
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for &(s, w) in points {
        let x = (s as f64 - at as f64) / span;
        let basis = [1.0, x, x * x];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += basis[i] * basis[j];
            }
            r[i] += basis[i] * w;
        }
    }
    match solve3(m, r) {
        Some([_, b, c]) if b.is_finite() && c.is_finite() => {
            let cost = b / span;
            let change = 2.0 * c / (span * span);
            if cost > 0.0 {
                (cost, change)
            } else {
                (mean, 0.0)
            }
        }
        _ => (mean, 0.0),
    }
}

/// Solve the 3×3 system `m·x = r` (Gaussian elimination, partial pivoting).
fn solve3(mut m: [[f64; 3]; 3], mut r: [f64; 3]) -> Option<[f64; 3]> {
    for col in 0..3 {
        let pivot = (col..3).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        if m[pivot][col].abs() < 1e-300 {
            return None;
        }
        m.swap(col, pivot);
        r.swap(col, pivot);
        for row in col + 1..3 {
            let f = m[row][col] / m[col][col];
            let pivot_row = m[col];
            for (v, p) in m[row].iter_mut().zip(pivot_row).skip(col) {
                *v -= f * p;
            }
            r[row] -= f * r[col];
        }
    }
    let mut x = [0.0; 3];
    for row in (0..3).rev() {
        let sum: f64 = (row + 1..3).map(|k| m[row][k] * x[k]).sum();
        x[row] = (r[row] - sum) / m[row][row];
    }
    Some(x)
}

/// Peak resident memory of this process, MiB (Linux: `getrusage` max RSS);
/// `None` elsewhere or when the call fails.
pub(super) fn peak_rss_mib() -> Option<f64> {
    #[cfg(target_os = "linux")]
    {
        let mut usage = std::mem::MaybeUninit::<libc::rusage>::zeroed();
        // SAFETY: getrusage writes a rusage into the pointer it is given; the
        // value is read only when it reports success.
        let rc = unsafe { libc::getrusage(libc::RUSAGE_SELF, usage.as_mut_ptr()) };
        if rc == 0 {
            // SAFETY: initialised by the successful call above.
            let kib = unsafe { usage.assume_init() }.ru_maxrss;
            return Some(kib as f64 / 1024.0);
        }
        None
    }
    #[cfg(not(target_os = "linux"))]
    {
        None
    }
}

/// `H:MM:SS` (or `D days H:MM:SS`).
fn clock(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    let (d, h, m, s) = (s / 86_400, s / 3600 % 24, s / 60 % 60, s % 60);
    if d > 0 {
        format!("{d}d {h}:{m:02}:{s:02}")
    } else {
        format!("{h}:{m:02}:{s:02}")
    }
}

/// The bar (when shown), the estimate and its log.
pub(super) struct Progress {
    bar: Option<indicatif::ProgressBar>,
    log: Option<std::io::BufWriter<std::fs::File>>,
    start: Instant,
    last: f64,
    eta: Eta,
    /// The τ text of the last update ("1.5/140.0").
    tau: String,
}

impl Progress {
    /// From `step` of `total`; a bar on stderr with `show`.
    pub(super) fn new(show: bool, step: u64, total: u64) -> Self {
        let bar = show.then(|| {
            let bar = indicatif::ProgressBar::new(total);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {bar:40} τ {msg}",
                )
                .expect("valid template"),
            );
            bar.set_position(step);
            // Redraw (elapsed, the estimate counting down) between updates.
            bar.enable_steady_tick(Duration::from_secs(1));
            bar
        });
        let log = std::env::var_os("SHOCKJET_PROGRESS_LOG").and_then(|path| {
            std::fs::File::create(&path)
                .map_err(|e| {
                    eprintln!(
                        "SHOCKJET_PROGRESS_LOG: cannot create {}: {e}",
                        std::path::Path::new(&path).display()
                    )
                })
                .ok()
                .map(std::io::BufWriter::new)
        });
        Self {
            bar,
            log,
            start: Instant::now(),
            last: 0.0,
            eta: Eta::new(step, total),
            tau: String::new(),
        }
    }

    /// The loop is at `step`, simulated time `tau` of `end_tau`, after
    /// `rows_awake` row updates of this process's force passes
    /// ([`dem::StageTimings::rows_awake`]); `sample`: a sample was just taken
    /// (always updates the estimate).
    pub(super) fn update(
        &mut self,
        step: u64,
        tau: f64,
        end_tau: f64,
        rows_awake: u64,
        sample: bool,
    ) {
        let now = self.start.elapsed().as_secs_f64();
        if !sample && now - self.last < EVERY_S {
            return;
        }
        self.last = now;
        self.eta.record(step, now);
        let left = self.eta.seconds_left();
        self.tau = format!("{tau:.1}/{end_tau:.1}");
        if let Some(bar) = &self.bar {
            bar.set_position(step);
            bar.set_message(match left {
                Some(s) => format!("{} ETA {}", self.tau, clock(s)),
                None => self.tau.clone(),
            });
        }
        if let Some(log) = &mut self.log {
            let indicatif_eta = self
                .bar
                .as_ref()
                .map_or(f64::NAN, |b| b.eta().as_secs_f64());
            let _ = writeln!(
                log,
                "{now:.3} {step} {} {tau:.6} {:.3} {indicatif_eta:.3} {rows_awake}",
                self.eta.total,
                left.unwrap_or(f64::NAN)
            );
        }
    }

    /// Clear the bar, flush the log.
    pub(super) fn finish(mut self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        if let Some(log) = &mut self.log {
            let _ = log.flush();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points of a run whose cost per step is `cost(step)`, one every 10 steps.
    fn run(total: u64, upto: u64, cost: impl Fn(f64) -> f64) -> (Eta, f64) {
        let mut eta = Eta::new(0, total);
        let mut wall = 0.0;
        let mut wall_at = 0.0;
        for s in 1..=total {
            wall += cost(s as f64);
            if s <= upto && s % 10 == 0 {
                eta.record(s, wall);
            }
            if s == upto {
                wall_at = wall;
            }
        }
        (eta, wall - wall_at)
    }

    #[test]
    fn constant_cost_is_exact() {
        let (eta, left) = run(10_000, 2_500, |_| 1e-3);
        let est = eta.seconds_left().unwrap();
        assert!((est / left - 1.0).abs() < 1e-9, "{est} vs {left}");
    }

    #[test]
    fn growing_then_level_cost_is_within_20_percent() {
        // The cost per step doubles over the first 30 % of the run, then
        // stays: the steps-left-at-the-present-rate estimate is 31 % short
        // at 10 %.
        let cost = |s: f64| 1e-3 * (1.0 + (s / 10_000.0).min(0.3) / 0.3);
        for upto in [1_000, 2_500, 5_000, 7_500] {
            let (eta, left) = run(10_000, upto, cost);
            let est = eta.seconds_left().unwrap();
            assert!((est / left - 1.0).abs() < 0.2, "at {upto}: {est} vs {left}");
        }
        // Growing to the end: short, by less than the growth left.
        for upto in [1_000, 2_500, 5_000] {
            let (eta, left) = run(10_000, upto, |s| 1e-3 * (1.0 + s / 10_000.0));
            let est = eta.seconds_left().unwrap();
            assert!(
                (est / left - 1.0).abs() < 0.25,
                "at {upto}: {est} vs {left}"
            );
        }
    }

    #[test]
    fn no_estimate_before_two_points_and_none_negative() {
        let eta = Eta::new(5, 100);
        assert_eq!(eta.seconds_left(), None);
        let (eta, _) = run(1_000, 990, |s| 1e-3 * (2.0 - s / 1_000.0));
        assert!(eta.seconds_left().unwrap() >= 0.0);
    }

    #[test]
    fn points_stay_bounded() {
        let mut eta = Eta::new(0, u64::MAX);
        for s in 1..=3 * MAX_POINTS as u64 {
            eta.record(s, s as f64);
        }
        assert!(eta.points.len() <= MAX_POINTS);
        assert_eq!(eta.points[0], (0, 0.0));
    }

    #[test]
    fn clock_formats() {
        assert_eq!(clock(3_725.4), "1:02:05");
        assert_eq!(clock(2.0 * 86_400.0 + 61.0), "2d 0:01:01");
    }
}
