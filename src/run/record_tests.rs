//! `Recorder::analyse` on synthetic histories with known answers: the kink
//! (a hinge found, a noisy line not, a break after the front's arrival not
//! reported) and φ* (a noisy plateau's mean and spread).

use super::*;
use crate::diagnostics::test_support::Rng;

/// A laptop-d200-like ring: d_p = 50 µm, R_in = 100 d_p, R_out = 120 d_p.
const D: f64 = 50e-6;
const SOUND_SPEED: f64 = 300.0;
/// Samples every 0.25 τ from 0 to 20.
const DTAU: f64 = 0.25;
const SAMPLES: usize = 81;

fn ring() -> Ring {
    Ring {
        centre: DVec2::ZERO,
        inner_radius: 100.0 * D,
        outer_radius: 120.0 * D,
        grain_diameter: D,
    }
}

/// Histories in d_p (R_in, R_TJ, R_LJ; NaN for no front) and φ of each τ.
struct History {
    r_in: fn(f64) -> f64,
    r_tj: fn(f64) -> f64,
    r_lj: fn(f64) -> f64,
    phi: fn(f64) -> f64,
    /// Noise σ (d_p) on the radii and (1) on φ.
    sigma_r: f64,
    sigma_phi: f64,
}

/// A recorder holding `h` sampled every [`DTAU`], with a lobed inner surface
/// (mode 5, 0.5 %) so that the jets' part of the analysis has a pattern.
fn recorder(h: &History, seed: u64) -> Recorder {
    let ring = ring();
    let t_star = ring.width() / SOUND_SPEED;
    let sectors = 157;
    let mut rec = Recorder::new(ring, t_star, 2.0, sectors, &[]).unwrap();
    let mut rng = Rng::new(seed);
    for k in 0..SAMPLES {
        let tau = k as f64 * DTAU;
        let mut noisy = |f: fn(f64) -> f64, s: f64| f(tau) + s * rng.normal();
        let (r_in, r_tj, r_lj) = (
            noisy(h.r_in, h.sigma_r) * D,
            noisy(h.r_tj, h.sigma_r) * D,
            noisy(h.r_lj, h.sigma_r) * D,
        );
        let phi = if r_tj.is_finite() {
            noisy(h.phi, h.sigma_phi)
        } else {
            f64::NAN
        };
        let mut row = vec![0.0; COLUMNS.len()];
        row[0] = tau;
        row[9] = r_in;
        row[10] = r_tj;
        row[11] = r_lj;
        row[12] = phi;
        rec.time_s.push(tau * t_star);
        rec.tau.push(tau);
        rec.rows.push(row);
        rec.r_in.push(
            rec.theta
                .iter()
                .map(|th| r_in * (1.0 + 0.005 * (5.0 * th).cos()))
                .collect(),
        );
        rec.dv_r.push(None);
    }
    rec
}

fn analyse(h: &History, seed: u64) -> Analysis {
    recorder(h, seed)
        .analyse(SOUND_SPEED, "test".into(), 1.0)
        .unwrap()
}

fn hinge(t: f64, y0: f64, s: f64, ds: f64, tk: f64) -> f64 {
    y0 + s * t + ds * (t - tk).max(0.0)
}

/// No front at τ = 0 (as in a run: the first sample is at rest).
fn front(t: f64, r: f64) -> f64 {
    if t == 0.0 {
        f64::NAN
    } else {
        r
    }
}

/// The leading edge moving at 1 d_p per τ from 106 d_p, stopped by the outer
/// surface at 120 d_p: it crosses R_out − d_p = 119 d_p at τ = 13.
fn leading_edge_to_the_surface(t: f64) -> f64 {
    front(t, (106.0 + t).min(120.0))
}

const PLATEAU: fn(f64) -> f64 = |_| 0.55;

/// A shared kink at τ_k = 6, well before the arrival at τ 13.
#[test]
fn a_hinge_before_the_arrival_is_found() {
    let h = History {
        r_in: |t| hinge(t, 100.0, 0.2, 0.8, 6.0),
        r_tj: |t| front(t, hinge(t, 104.0, 0.6, 0.6, 6.0)),
        r_lj: leading_edge_to_the_surface,
        phi: PLATEAU,
        sigma_r: 0.05,
        sigma_phi: 1e-3,
    };
    for seed in 1..=5 {
        let a = analyse(&h, seed);
        let s = &a.summary;
        // Arrival: the crossing of 119 d_p, interpolated between samples whose
        // noise (0.05 d_p on a 0.25 d_p step) moves it by ≲ 0.05 τ.
        let arrival = s.front_arrival_tau.unwrap();
        assert!(
            (arrival - 13.0).abs() < 0.1,
            "seed {seed}: arrival {arrival}"
        );
        assert!(s.kink_window_end_tau.unwrap() < arrival);
        // The window: the samples with a front (τ > 0) before the arrival,
        // τ 0.25 … 12.75 or … 13.0 as the noise puts the crossing.
        let before = (1..SAMPLES)
            .filter(|&k| (k as f64) * DTAU < arrival)
            .count();
        assert!((51..=52).contains(&before), "arrival {arrival}");
        assert_eq!(s.kink_window_samples, before);
        // Tolerance one sample interval (0.25 τ): the break's linearised
        // standard error for R_in alone is σ/|Δb|·√(12/n_after)/(span after)
        // ≈ 0.05/0.8·√(12/27)/6.75 ≈ 0.006 τ, less for the shared fit, so
        // this is ≳ 40 standard errors and still fails a break off by a sample.
        let k = a
            .kink_tau
            .unwrap_or_else(|| panic!("seed {seed}: {}", s.kink_verdict));
        assert!((k - 6.0).abs() < DTAU, "seed {seed}: kink at τ {k}");
        assert!(s.kink_p_value.unwrap() < 1e-6, "{:?}", s.kink_p_value);
        assert!(s.kink_verdict.starts_with("kink"), "{}", s.kink_verdict);
    }
}

/// Straight lines plus noise and no arrival during the run: no kink.
#[test]
fn a_noisy_line_has_no_kink() {
    let h = History {
        r_in: |t| 100.0 + 0.3 * t,
        r_tj: |t| front(t, 104.0 + 0.8 * t),
        r_lj: |t| front(t, 106.0 + 0.5 * t),
        phi: PLATEAU,
        sigma_r: 0.05,
        sigma_phi: 1e-3,
    };
    // The test's level is 1 %: these five seeds must all pass (a false alarm
    // rate of a few % would fail one of five with probability ~10 %; the
    // rate itself is checked in diagnostics::kink_test).
    for seed in 1..=5 {
        let a = analyse(&h, seed);
        let s = &a.summary;
        assert_eq!(s.front_arrival_tau, None);
        assert_eq!(s.kink_window_samples, SAMPLES - 1);
        assert_eq!(a.kink_tau, None, "seed {seed}: {}", s.kink_verdict);
        assert!(
            s.kink_p_value.unwrap() >= KINK_LEVEL,
            "{:?}",
            s.kink_p_value
        );
        assert!(
            s.kink_verdict.starts_with("no significant kink"),
            "{}",
            s.kink_verdict
        );
    }
}

const KINK_LEVEL: f64 = crate::diagnostics::KINK_SIGNIFICANCE_LEVEL;

/// Lines up to the arrival at τ 13; then R_LJ stops at the surface and R_in
/// kinks at τ 16. The old whole-history hinge finds a break after the
/// arrival; the windowed analysis reports none.
#[test]
fn a_break_after_the_arrival_is_not_reported() {
    let h = History {
        r_in: |t| hinge(t, 100.0, 0.3, 1.0, 16.0),
        r_tj: |t| front(t, hinge(t, 104.0, 0.8, 0.5, 16.0)),
        r_lj: leading_edge_to_the_surface,
        phi: PLATEAU,
        sigma_r: 0.05,
        sigma_phi: 1e-3,
    };
    for seed in 1..=5 {
        let rec = recorder(&h, seed);
        let a = rec.analyse(SOUND_SPEED, "test".into(), 1.0).unwrap();
        let s = &a.summary;
        let arrival = s.front_arrival_tau.unwrap();
        assert!((arrival - 13.0).abs() < 0.1, "arrival {arrival}");
        assert_eq!(a.kink_tau, None, "seed {seed}: {}", s.kink_verdict);
        // The whole history has a strong break, after the arrival.
        let t: Vec<f64> = rec.tau[1..].to_vec();
        let col = |name: &str| {
            rec.column(name)[1..]
                .iter()
                .map(|r| r / D)
                .collect::<Vec<f64>>()
        };
        let (ri, rt, rl) = (
            col("r_inner_mean"),
            col("r_trailing_edge"),
            col("r_leading_edge"),
        );
        let all =
            crate::diagnostics::windowed_kink(&t, &[&ri, &rt, &rl], None, KINK_LEVEL).unwrap();
        assert!(all.kink.unwrap() > arrival, "{all:?}");
    }
}

/// φ rising 0.52 → 0.55 over τ 2–4, saturated to τ 14, relaxing to 0.51 by
/// τ 20, with noise σ = 0.001: φ* and its spread are the plateau's.
#[test]
fn the_phi_plateau_is_found_with_its_spread() {
    let sigma = 1e-3;
    let h = History {
        r_in: |t| 100.0 + 0.3 * t,
        r_tj: |t| front(t, 104.0 + 0.8 * t),
        r_lj: |t| front(t, 106.0 + 0.5 * t),
        phi: |t| 0.52 + 0.015 * (t - 2.0).clamp(0.0, 2.0) - 0.04 / 6.0 * (t - 14.0).max(0.0),
        sigma_r: 0.05,
        sigma_phi: sigma,
    };
    for seed in 1..=5 {
        let a = analyse(&h, seed);
        let s = &a.summary;
        let p = a.jammed_band_phi_plateau.clone().unwrap();
        let phi = a.jammed_band_phi_slab.unwrap();
        assert_eq!(phi, p.mean);
        // The plateau holds the 41 samples of τ 4–14 and the few ramp samples
        // within the 1 % band (0.0055): ≤ 1 τ either side.
        assert!(
            (p.start_time - 4.0).abs() <= 1.0 && (p.end_time - 14.0).abs() <= 1.0,
            "{p:?}"
        );
        assert!(p.samples >= 37, "{p:?}");
        // Mean: 3 standard errors σ/√41 = 4.7e-4, plus the ramp samples'
        // pull, ≤ 6 samples · 0.0055 / 41 = 8e-4 (a bound): 1.3e-3.
        assert!((phi - 0.55).abs() < 1.3e-3, "seed {seed}: φ* {phi}");
        // Spread: σ to 3 relative standard errors 1/√(2n) = 0.11 below, and
        // above by the ramp samples too, variance ≤ 6·0.0055²/41 (+4.4e-6):
        // between 0.67σ and √(1.33²σ² + 4.4e-6) = 2.5σ.
        let spread = s.jammed_band_phi_slab_spread.unwrap();
        assert!(
            (0.67 * sigma..2.5 * sigma).contains(&spread),
            "seed {seed}: spread {spread}"
        );
        assert_eq!(s.jammed_band_phi_plateau_samples, p.samples);
    }
}
