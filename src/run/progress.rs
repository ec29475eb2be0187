//! The run's progress bar and its estimate of the time left.
//!
//! The bar counts DEM steps (the step is fixed for a run, so steps are
//! simulated time). indicatif's own `{eta}` is the steps left at its recent
//! rate (an exponential average over ~15 s); in a run the cost of a step is
//! not constant: it grows as the compaction front sets more of the ring in
//! motion, because grains at rest cost nothing (dormant blocks,
//! `dem::DemParams::skip_resting`) and every grain set moving costs its row
//! update. [`Eta`] therefore models the cost where it comes from, with
//! what the DEM system measures of itself:
//!
//! - the row work (the force passes and the list upkeep,
//!   [`dem::StageTimings::row_work_seconds`]) costs b per row update, the
//!   rows of the blocks that are awake ([`dem::StageTimings::rows_awake`]);
//!   the rest of a step (the loading, the gas of a coupled run, the
//!   diagnostics and output) costs a per step; a and b are the ratios over
//!   the recent part of the run (the last half of the steps done), measured,
//!   not fitted;
//! - the awake rows per step are a straight line in the step over the same
//!   window, its growth carried to the end but never past every row of the
//!   ring (the front cannot set more grains moving than there are), a fall
//!   not carried (the count is kept at its present value);
//! - the time left is a · steps left + b · the integral of that line.
//!
//! docs/performance.md ("Output and memory at 10^6 grains") has the measured
//! accuracy; `shockjet bench eta` replays logged runs through it.
//!
//! `SHOCKJET_PROGRESS_LOG=FILE` writes one line per update of the estimate
//! (wall s, step, total steps, τ, the estimate of the time left in s,
//! indicatif's `{eta}` in s, the row updates so far, the seconds of row work
//! so far), with or without a terminal, to check the estimate against the
//! time the run then really took.

use std::io::Write;
use std::time::{Duration, Instant};

/// Points kept for the estimate; when full, every other one is dropped
/// (memory stays bounded however long the run).
const MAX_POINTS: usize = 4096;
/// Seconds between two points (and two updates of the estimate).
const EVERY_S: f64 = 0.5;

/// One record of the run's progress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Point {
    /// DEM steps taken.
    pub(crate) step: u64,
    /// Wall time since the start of this process's loop (s).
    pub(crate) wall_s: f64,
    /// Row updates so far ([`dem::StageTimings::rows_awake`]).
    pub(crate) rows: u64,
    /// Seconds of row work so far ([`dem::StageTimings::row_work_seconds`]);
    /// NaN where unknown (logs written before it was logged: then all of
    /// the wall time is taken as row work).
    pub(crate) row_s: f64,
}

impl Point {
    /// At `step`, `wall_s` after the start, the DEM's counters at `timings`.
    fn of(step: u64, wall_s: f64, timings: &dem::StageTimings) -> Self {
        Self {
            step,
            wall_s,
            rows: timings.rows_awake(),
            row_s: timings.row_work_seconds(),
        }
    }
}

/// The estimate of the time left (see the module docs).
#[derive(Debug, Clone)]
pub(crate) struct Eta {
    /// Steps at the end of the run.
    total: u64,
    /// Rows of the system: the most a step can update.
    rows_per_step_max: f64,
    /// Ascending in step.
    points: Vec<Point>,
}

impl Eta {
    /// A run of `total` steps of a system of `rows` rows (grains), now at
    /// `start` (its wall time is the origin).
    pub(crate) fn new(start: Point, total: u64, rows: usize) -> Self {
        Self {
            total,
            rows_per_step_max: rows as f64,
            points: vec![Point {
                wall_s: 0.0,
                ..start
            }],
        }
    }

    /// Record a point (its wall time since the start).
    pub(crate) fn record(&mut self, p: Point) {
        if self.points.last().is_some_and(|q| q.step >= p.step) {
            return;
        }
        if self.points.len() == MAX_POINTS {
            // Keep the first point, then every other one.
            let kept: Vec<_> = self.points.iter().copied().step_by(2).collect();
            self.points = kept;
        }
        self.points.push(p);
    }

    /// Seconds left, estimated at the last recorded point; `None` before two
    /// points.
    pub(crate) fn seconds_left(&self) -> Option<f64> {
        let now = *self.points.last()?;
        let first = *self.points.first()?;
        if self.points.len() < 2 || now.step <= first.step {
            return None;
        }
        let left = self.total.saturating_sub(now.step) as f64;
        // The last half of the steps done.
        let from = now.step - (now.step - first.step) / 2;
        let start = self
            .points
            .iter()
            .rposition(|p| p.step <= from)
            .unwrap_or(0);
        let window = &self.points[start..];
        let (per_step, per_row) = costs(window[0], now);
        let (rows_now, growth) = fit_rows(window, now.step);
        let rows_now = rows_now.clamp(0.0, self.rows_per_step_max);
        let rows_left = integral_capped(rows_now, growth.max(0.0), self.rows_per_step_max, left);
        Some((per_step * left + per_row * rows_left).max(0.0))
    }
}

/// a (s per step) and b (s per row update) between two points (module docs).
fn costs(from: Point, to: Point) -> (f64, f64) {
    let steps = (to.step - from.step).max(1) as f64;
    let rows = to.rows.saturating_sub(from.rows) as f64;
    let wall = to.wall_s - from.wall_s;
    let row_s = if (to.row_s - from.row_s).is_finite() {
        (to.row_s - from.row_s).clamp(0.0, wall.max(0.0))
    } else {
        wall
    };
    if rows > 0.0 {
        ((wall - row_s).max(0.0) / steps, row_s / rows)
    } else {
        (wall.max(0.0) / steps, 0.0)
    }
}

/// The awake rows per step as a line in the step, fitted over the
/// intervals between the points (each weighted by its steps): its value at
/// `at` and its slope (rows per step, per step).
fn fit_rows(points: &[Point], at: u64) -> (f64, f64) {
    let (mut w, mut wx, mut wy, mut wxx, mut wxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for pair in points.windows(2) {
        let ds = (pair[1].step - pair[0].step) as f64;
        let y = pair[1].rows.saturating_sub(pair[0].rows) as f64 / ds;
        let x = 0.5 * (pair[0].step + pair[1].step) as f64 - at as f64;
        w += ds;
        wx += ds * x;
        wy += ds * y;
        wxx += ds * x * x;
        wxy += ds * x * y;
    }
    if w <= 0.0 {
        return (0.0, 0.0);
    }
    let var = wxx - wx * wx / w;
    if var <= 0.0 {
        return (wy / w, 0.0);
    }
    let slope = (wxy - wx * wy / w) / var;
    let mean_x = wx / w;
    (wy / w - slope * mean_x, slope)
}

/// ∫₀^left min(cap, r0 + g·k) dk for r0 ≤ cap, g ≥ 0.
fn integral_capped(r0: f64, g: f64, cap: f64, left: f64) -> f64 {
    if g <= 0.0 {
        return r0 * left;
    }
    let reach = ((cap - r0) / g).max(0.0);
    if reach >= left {
        r0 * left + 0.5 * g * left * left
    } else {
        r0 * reach + 0.5 * g * reach * reach + cap * (left - reach)
    }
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
    /// From `step` of `total`, in a system of `rows` rows (grains) whose
    /// counters stand at `timings`; a bar on stderr with `show`.
    pub(super) fn new(
        show: bool,
        step: u64,
        total: u64,
        rows: usize,
        timings: &dem::StageTimings,
    ) -> Self {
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
            eta: Eta::new(Point::of(step, 0.0, timings), total, rows),
            tau: String::new(),
        }
    }

    /// The loop is at `step`, simulated time `tau` of `end_tau`, the DEM's
    /// counters at `timings`; `sample`: a sample was just taken
    /// (always updates the estimate).
    pub(super) fn update(
        &mut self,
        step: u64,
        tau: f64,
        end_tau: f64,
        timings: &dem::StageTimings,
        sample: bool,
    ) {
        let now = self.start.elapsed().as_secs_f64();
        if !sample && now - self.last < EVERY_S {
            return;
        }
        self.last = now;
        let point = Point::of(step, now, timings);
        self.eta.record(point);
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
                "{now:.3} {step} {} {tau:.6} {:.3} {indicatif_eta:.3} {} {:.3}",
                self.eta.total,
                left.unwrap_or(f64::NAN),
                point.rows,
                point.row_s
            );
            // Line by line: a run killed at any moment keeps its log whole.
            let _ = log.flush();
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

    /// Rows of the systems of the tests.
    const ROWS: usize = 100_000;

    fn at(step: u64, wall_s: f64, rows: u64, row_s: f64) -> Point {
        Point {
            step,
            wall_s,
            rows,
            row_s,
        }
    }

    /// A run of `total` steps whose step `s` updates `awake(s)` rows and
    /// costs `per_step` + `per_row`·awake(s) seconds (the second part row
    /// work), recorded every 10 steps up to `upto`: the estimate there and
    /// the time really left.
    fn run(
        total: u64,
        upto: u64,
        per_step: f64,
        per_row: f64,
        awake: impl Fn(f64) -> f64,
    ) -> (Eta, f64) {
        let mut eta = Eta::new(at(0, 0.0, 0, 0.0), total, ROWS);
        let (mut wall, mut rows, mut row_s, mut wall_at) = (0.0, 0.0, 0.0, 0.0);
        for s in 1..=total {
            let m = awake(s as f64).round();
            wall += per_step + per_row * m;
            row_s += per_row * m;
            rows += m;
            if s <= upto && s % 10 == 0 {
                eta.record(at(s, wall, rows as u64, row_s));
            }
            if s == upto {
                wall_at = wall;
            }
        }
        (eta, wall - wall_at)
    }

    fn error(eta: &Eta, left: f64) -> f64 {
        eta.seconds_left().unwrap() / left - 1.0
    }

    #[test]
    fn constant_cost_is_exact() {
        let (eta, left) = run(10_000, 2_500, 1e-3, 0.0, |_| 0.0);
        assert!(error(&eta, left).abs() < 1e-9);
        let (eta, left) = run(10_000, 2_500, 0.0, 1e-8, |_| 5e4);
        assert!(error(&eta, left).abs() < 1e-9);
    }

    #[test]
    fn a_front_that_sets_the_ring_moving_then_levels_is_followed() {
        // The awake rows grow linearly from 5 % of the ring until all move
        // at 40 % of the run (the front has crossed), then stay: the
        // estimate carries the growth and stops it at the ring's rows.
        // Steps-left-at-the-present-rate would be 40-60 % short early.
        let awake = |s: f64| (ROWS as f64 * (0.05 + 0.95 * (s / 4_000.0))).min(ROWS as f64);
        for upto in [1_000, 2_500, 5_000, 7_500] {
            let (eta, left) = run(10_000, upto, 2e-4, 1e-8, awake);
            let e = error(&eta, left);
            assert!(e.abs() < 0.02, "at {upto}: {e:+.3}");
        }
        // Growing to the end without reaching the cap: exact for a line.
        let awake = |s: f64| 1e3 + 5.0 * s;
        for upto in [1_000, 2_500, 5_000] {
            let (eta, left) = run(10_000, upto, 2e-4, 1e-8, awake);
            let e = error(&eta, left);
            assert!(e.abs() < 0.01, "at {upto}: {e:+.3}");
        }
    }

    #[test]
    fn the_costs_per_step_and_per_row_are_the_measured_ratios() {
        let awake = |s: f64| 1e3 + 5.0 * s;
        let (eta, _) = run(10_000, 5_000, 2e-4, 1e-8, awake);
        let window = &eta.points[eta.points.len() / 2..];
        let (a, b) = costs(window[0], *window.last().unwrap());
        assert!((a / 2e-4 - 1.0).abs() < 1e-9, "{a}");
        assert!((b / 1e-8 - 1.0).abs() < 1e-9, "{b}");
        let (r, g) = fit_rows(window, 5_000);
        assert!((r / 26_000.0 - 1.0).abs() < 1e-3 && (g / 5.0 - 1.0).abs() < 1e-3);
        // Without the row work known, all of the wall time is row work.
        let (a, b) = costs(at(0, 0.0, 0, f64::NAN), at(10, 2.0, 100, f64::NAN));
        assert_eq!((a, b), (0.0, 0.02));
        // No row awake: all of it is per step.
        let (a, b) = costs(at(0, 0.0, 0, 0.0), at(10, 2.0, 0, 0.5));
        assert_eq!((a, b), (0.2, 0.0));
    }

    #[test]
    fn the_capped_integral() {
        assert_eq!(integral_capped(2.0, 0.0, 10.0, 5.0), 10.0);
        assert_eq!(integral_capped(2.0, 1.0, 10.0, 4.0), 16.0);
        // Reaches the cap after 8: 2·8 + 32 + 10·2.
        assert_eq!(integral_capped(2.0, 1.0, 10.0, 10.0), 68.0);
    }

    #[test]
    fn no_estimate_before_two_points_and_none_negative() {
        let eta = Eta::new(at(5, 0.0, 0, 0.0), 100, ROWS);
        assert_eq!(eta.seconds_left(), None);
        // Falling rows: the fall is not carried, and nothing is negative.
        let (eta, _) = run(1_000, 990, 1e-4, 1e-8, |s| 1e4 * (2.0 - s / 1_000.0));
        assert!(eta.seconds_left().unwrap() >= 0.0);
    }

    #[test]
    fn points_stay_bounded() {
        let mut eta = Eta::new(at(0, 0.0, 0, 0.0), u64::MAX, ROWS);
        for s in 1..=3 * MAX_POINTS as u64 {
            eta.record(at(s, s as f64, s, 0.5 * s as f64));
        }
        assert!(eta.points.len() <= MAX_POINTS);
        assert_eq!(eta.points[0], at(0, 0.0, 0, 0.0));
    }

    #[test]
    fn clock_formats() {
        assert_eq!(clock(3_725.4), "1:02:05");
        assert_eq!(clock(2.0 * 86_400.0 + 61.0), "2d 0:01:01");
    }
}
