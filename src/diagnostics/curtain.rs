//! Diagnostics of the shock-tube particle curtain (docs/curtain.md): the
//! pressure plateaus behind the incident, reflected and transmitted shocks
//! read from the probes' time series, and the cloud's edges as percentiles
//! of the grains' x.
//!
//! # Plateau detection
//! A probe signal p(t) (Pa, at the sample times t, s) sees the gas at rest at
//! p1, then each shock as a rise. A shock's *passage* is the first time, at
//! or after a start time, that p reaches a threshold, linearly interpolated
//! between the two samples around the crossing. The *plateau* behind it is
//! the median of the samples in the window `[passage + lag, passage + lag +
//! length]`: the lag skips the shock's own rise (a few cells of numerical
//! width, and for the reflected and transmitted waves the time the incident
//! shock takes to cross the curtain, over which they build up), the median
//! ignores single samples of a wave crossing the window's ends. A window that
//! reaches past the last sample gives no plateau (`None`): the run was too
//! short to see it.
//!
//! * Upstream probe: the incident shock passes at the crossing of
//!   p1 + ½(p2 − p1) (p2 its Rankine–Hugoniot pressure), the reflected wave
//!   at the crossing of p2 + 0.1(p5 − p2) after that (p5 the rigid-wall
//!   reflection, the strongest possible: 10 % of the span between the two
//!   ideal limits is far above the solver's overshoot at a captured shock,
//!   < 1 % of p2, and low enough to mark the foot of a weak reflection).
//!   The incident plateau is the median over the middle 60 % of the time
//!   between the two passages (the first and last 20 % hold the two rises).
//! * Downstream probe: the transmitted shock passes at the crossing of
//!   p1 + 0.1(p2 − p1) (it is weaker than the incident one; ahead of it the
//!   gas is at rest at p1 exactly).

use serde::Serialize;

/// Fraction of the span (p5 − p2) above p2 that marks the reflected wave's
/// passage at the upstream probe.
pub const REFLECTED_THRESHOLD: f64 = 0.1;
/// Fraction of the incident jump (p2 − p1) above p1 that marks the
/// transmitted shock's passage at the downstream probe.
pub const TRANSMITTED_THRESHOLD: f64 = 0.1;
/// Share of the time between the incident and the reflected passage cut at
/// each end of the incident plateau's window.
pub const INCIDENT_TRIM: f64 = 0.2;

/// Percentile `q` (in [0, 100]) of `sorted` (ascending, non-empty) by linear
/// interpolation between order statistics at the rank (n − 1)·q/100 (the
/// "linear" rule of NumPy's `percentile`). NaN for an empty slice.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    let h = (n - 1) as f64 * q.clamp(0.0, 100.0) / 100.0;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Time (s) at which `p` first reaches `threshold` at or after `t_from`,
/// interpolated linearly between the samples around the crossing; `None`
/// if it never does. `t` ascending, one entry per `p`.
pub fn first_crossing(t: &[f64], p: &[f64], t_from: f64, threshold: f64) -> Option<f64> {
    let start = t.partition_point(|&x| x < t_from);
    (start..t.len()).find(|&k| p[k] >= threshold).map(|k| {
        if k == start || k == 0 {
            t[k]
        } else {
            let (a, b) = (p[k - 1], p[k]);
            let s = if b > a {
                (threshold - a) / (b - a)
            } else {
                1.0
            };
            t[k - 1] + s.clamp(0.0, 1.0) * (t[k] - t[k - 1])
        }
    })
}

/// Median of the samples of `p` with `t` in `[a, b]`; `None` when `b` is
/// past the last sample or the window holds no sample.
pub fn window_median(t: &[f64], p: &[f64], a: f64, b: f64) -> Option<f64> {
    if t.last().is_none_or(|&last| b > last) || b < a {
        return None;
    }
    let mut w: Vec<f64> = t
        .iter()
        .zip(p)
        .filter(|(&x, _)| x >= a && x <= b)
        .map(|(_, &v)| v)
        .collect();
    if w.is_empty() {
        return None;
    }
    w.sort_by(f64::total_cmp);
    let n = w.len();
    Some(if n % 2 == 1 {
        w[n / 2]
    } else {
        0.5 * (w[n / 2 - 1] + w[n / 2])
    })
}

/// A pressure plateau behind a shock at a probe.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Plateau {
    /// Passage of the shock at the probe (s).
    pub passage_s: f64,
    /// The window the median was taken over (s).
    pub window_s: [f64; 2],
    /// Median pressure over the window (Pa).
    pub pressure: f64,
}

/// The window after a passage: `lag` and `length` in s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateauWindow {
    /// Delay after the passage (s).
    pub lag: f64,
    /// Length (s).
    pub length: f64,
}

fn plateau_after(t: &[f64], p: &[f64], passage: f64, w: PlateauWindow) -> Option<Plateau> {
    let a = passage + w.lag;
    let b = a + w.length;
    window_median(t, p, a, b).map(|pressure| Plateau {
        passage_s: passage,
        window_s: [a, b],
        pressure,
    })
}

/// The reference pressures of the plateau thresholds (Pa): ambient p1,
/// behind the incident shock p2, behind its rigid-wall reflection p5
/// (Rankine–Hugoniot, `gas::shock::NormalShock`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShockPressures {
    pub ambient: f64,
    pub incident: f64,
    pub rigid_reflected: f64,
}

/// Incident and reflected plateaus at the upstream probe (see the module
/// docs). Without a reflected passage the incident plateau is taken over
/// `window` after the incident passage.
pub fn upstream_plateaus(
    t: &[f64],
    p: &[f64],
    refs: ShockPressures,
    window: PlateauWindow,
) -> (Option<Plateau>, Option<Plateau>) {
    let ShockPressures {
        ambient: p1,
        incident: p2,
        rigid_reflected: p5,
    } = refs;
    let Some(t_i) = first_crossing(t, p, f64::NEG_INFINITY, p1 + 0.5 * (p2 - p1)) else {
        return (None, None);
    };
    let t_r = first_crossing(t, p, t_i, p2 + REFLECTED_THRESHOLD * (p5 - p2));
    let incident = match t_r {
        Some(t_r) => {
            let cut = INCIDENT_TRIM * (t_r - t_i);
            window_median(t, p, t_i + cut, t_r - cut).map(|pressure| Plateau {
                passage_s: t_i,
                window_s: [t_i + cut, t_r - cut],
                pressure,
            })
        }
        None => plateau_after(t, p, t_i, window),
    };
    let reflected = t_r.and_then(|t_r| plateau_after(t, p, t_r, window));
    (incident, reflected)
}

/// The transmitted plateau at the downstream probe (see the module docs).
pub fn transmitted_plateau(
    t: &[f64],
    p: &[f64],
    refs: ShockPressures,
    window: PlateauWindow,
) -> Option<Plateau> {
    let threshold = refs.ambient + TRANSMITTED_THRESHOLD * (refs.incident - refs.ambient);
    first_crossing(t, p, f64::NEG_INFINITY, threshold)
        .and_then(|t_t| plateau_after(t, p, t_t, window))
}
