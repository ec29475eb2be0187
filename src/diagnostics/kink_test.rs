//! Whether a kink is there: the shared-break hinge of [`super::kink`] tested
//! against straight lines, in the window before the compaction front
//! reaches the outer surface (docs/diagnostics.md "Kink").
//!
//! **Window.** A hinge fitted over a whole run of a thin ring lands on the
//! leading edge's arrival at the free outer surface, where R_LJ stops
//! (docs/reproduction.md §4.2): a finite-width event, not the unjamming the
//! paper dates. So the fit only sees the samples strictly before that arrival
//! ([`super::fronts::front_arrival`]); a break after it is never reported.
//!
//! **Test.** Null model: each of the S histories its own line a + b·τ
//! (2S parameters). Alternative: the hinge y = a + b·τ + c·max(0, τ − τ_k)
//! with the break τ_k shared (3S + 1 parameters, the break counted as one).
//! With N = S·n points and residual sums of squares SSE₀ ≥ SSE₁,
//!
//! ```text
//! F = ((SSE₀ − SSE₁)/(S + 1)) / (SSE₁/(N − 3S − 1)),   p = P(F_{S+1, N−3S−1} ≥ F)
//! ```
//!
//! and the kink is reported when p < [`KINK_SIGNIFICANCE_LEVEL`]. The F
//! distribution assumes independent residuals of one variance; the break is
//! chosen to minimise SSE₁, which makes the nominal p optimistic (Davies
//! 1987), hence the strict level 0.01 rather than 0.05.

use super::kink::{fit_common_kink, CommonKinkFit, MIN_POINTS_PER_SEGMENT};
use super::stats::f_distribution_survival;
use crate::{Error, Result};

/// Level of the F-test below which a kink is reported.
pub const KINK_SIGNIFICANCE_LEVEL: f64 = 0.01;

/// Fewest samples in the window: [`MIN_POINTS_PER_SEGMENT`] on each side of
/// the break and one more, so that the hinge has a residual degree of freedom
/// per series.
pub const MIN_WINDOW_SAMPLES: usize = 2 * MIN_POINTS_PER_SEGMENT + 1;

/// The hinge against the straight lines on one window.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct KinkTest {
    /// The best shared-break hinge.
    pub fit: CommonKinkFit,
    /// Residual sum of squares of the lines and of the hinge (value unit²).
    pub sse_lines: f64,
    pub sse_hinge: f64,
    /// F statistic and its degrees of freedom (S + 1, N − 3S − 1).
    pub f_statistic: f64,
    pub df_numerator: usize,
    pub df_denominator: usize,
    /// P(F ≥ f_statistic) under the null of no kink.
    pub p_value: f64,
    /// p < the level the test was asked at.
    pub significant: bool,
}

/// Residual sum of squares of the least-squares line through (t, y).
fn line_sse(t: &[f64], y: &[f64]) -> f64 {
    let n = t.len() as f64;
    let (mt, my) = (t.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut stt, mut sty, mut syy) = (0.0, 0.0, 0.0);
    for (&ti, &yi) in t.iter().zip(y) {
        let (dt, dy) = (ti - mt, yi - my);
        stt += dt * dt;
        sty += dt * dy;
        syy += dy * dy;
    }
    (syy - sty * sty / stt).max(0.0)
}

/// F-test of the shared-break hinge against one line per history, at
/// `level` ∈ (0, 1). The histories are in one unit (e.g. d_p) so that their
/// residuals share a variance.
pub fn test_common_kink(times: &[f64], series: &[&[f64]], level: f64) -> Result<KinkTest> {
    if !(level > 0.0 && level < 1.0) {
        return Err(Error::Invalid(format!(
            "kink test: level must be in (0, 1), got {level}"
        )));
    }
    // Validates the histories (length, order, finiteness) as the fit does.
    let fit = fit_common_kink(times, series)?;
    let n = times.len();
    let s = series.len();
    let sse_lines: f64 = series.iter().map(|y| line_sse(times, y)).sum();
    let sse_hinge: f64 = fit
        .fits
        .iter()
        .map(|f| f.rms_residual * f.rms_residual * n as f64)
        .sum();
    let (d1, d2) = (s + 1, s * n - 3 * s - 1);
    // The hinge nests the line (c = 0), so SSE₁ ≤ SSE₀ up to round-off.
    let gain = (sse_lines - sse_hinge).max(0.0);
    let f_statistic = if gain == 0.0 {
        0.0
    } else if sse_hinge <= 1e-28 * sse_lines {
        f64::INFINITY
    } else {
        (gain / d1 as f64) / (sse_hinge / d2 as f64)
    };
    let p_value = f_distribution_survival(f_statistic, d1 as f64, d2 as f64);
    Ok(KinkTest {
        fit,
        sse_lines,
        sse_hinge,
        f_statistic,
        df_numerator: d1,
        df_denominator: d2,
        p_value,
        significant: p_value < level,
    })
}

/// The kink analysis of a run: the window, the test on it and the verdict.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WindowedKink {
    /// Time of the front's arrival at the outer surface (input unit), None if
    /// it did not arrive during the run.
    pub front_arrival: Option<f64>,
    /// First and last sample time in the window, None if the window is empty.
    pub window_start: Option<f64>,
    pub window_end: Option<f64>,
    /// Samples in the window.
    pub window_samples: usize,
    /// The test, None with fewer than [`MIN_WINDOW_SAMPLES`] samples.
    pub test: Option<KinkTest>,
    /// The break when the test finds it significant.
    pub kink: Option<f64>,
    /// Why there is or is not a kink, in words.
    pub verdict: String,
}

/// The kink of histories `series` at `times` (all finite, increasing) in the
/// window of the samples before `front_arrival` (all samples when None),
/// tested at `level`.
pub fn windowed_kink(
    times: &[f64],
    series: &[&[f64]],
    front_arrival: Option<f64>,
    level: f64,
) -> Result<WindowedKink> {
    if !(level > 0.0 && level < 1.0) {
        return Err(Error::Invalid(format!(
            "kink test: level must be in (0, 1), got {level}"
        )));
    }
    let n = front_arrival.map_or(times.len(), |ta| {
        times.iter().take_while(|&&t| t < ta).count()
    });
    let window: Vec<&[f64]> = series.iter().map(|y| &y[..n.min(y.len())]).collect();
    let mut out = WindowedKink {
        front_arrival,
        window_start: times.first().filter(|_| n > 0).copied(),
        window_end: n.checked_sub(1).map(|k| times[k]),
        window_samples: n,
        test: None,
        kink: None,
        verdict: String::new(),
    };
    let before = match front_arrival {
        Some(_) => "before the front's arrival at the outer surface",
        None => "(the front did not reach the outer surface)",
    };
    if n < MIN_WINDOW_SAMPLES {
        out.verdict = format!(
            "not tested: {n} samples with all fronts {before}, the test needs {MIN_WINDOW_SAMPLES}"
        );
        return Ok(out);
    }
    // A fit that cannot be made (degenerate times) is "not tested", not a
    // failed run: the rest of the analysis stands without the kink.
    let test = match test_common_kink(&times[..n], &window, level) {
        Ok(t) => t,
        Err(e) => {
            out.verdict = format!("not tested: {e}");
            return Ok(out);
        }
    };
    out.verdict = if test.significant {
        out.kink = Some(test.fit.break_time);
        format!(
            "kink: the hinge beats the lines at p = {:.3e} < {level} over {n} samples {before}",
            test.p_value
        )
    } else {
        format!(
            "no significant kink: p = {:.3} ≥ {level} over {n} samples {before}",
            test.p_value
        )
    };
    out.test = Some(test);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::test_support::Rng;

    #[test]
    fn exact_line_has_no_kink_and_exact_hinge_has_one() {
        let t: Vec<f64> = (0..30).map(|k| k as f64).collect();
        let line: Vec<f64> = t.iter().map(|x| 2.0 + 0.5 * x).collect();
        let k = test_common_kink(&t, &[&line], 0.01).unwrap();
        assert!(!k.significant && k.p_value > 0.5, "{k:?}");
        let hinge: Vec<f64> = t
            .iter()
            .map(|x| 2.0 + 0.5 * x + 0.7 * (x - 12.3f64).max(0.0))
            .collect();
        let k = test_common_kink(&t, &[&hinge], 0.01).unwrap();
        assert!(k.significant && k.p_value < 1e-12, "{k:?}");
        assert!((k.fit.break_time - 12.3).abs() < 1e-6);
    }

    /// Under the null the test at 0.01 says "kink" in about 1 % of noisy
    /// lines, a little more for the searched break (Davies): of 200 seeds at
    /// most 10 (5 %, a binomial tail of 1e-3 for a true rate of 2 %).
    #[test]
    fn false_alarms_on_noisy_lines_are_rare() {
        let t: Vec<f64> = (0..25).map(|k| 0.5 * k as f64).collect();
        let mut alarms = 0;
        for seed in 1..=200 {
            let mut rng = Rng::new(seed);
            let mk = |rng: &mut Rng, a: f64, b: f64| -> Vec<f64> {
                t.iter().map(|x| a + b * x + 0.2 * rng.normal()).collect()
            };
            let (a, b, c) = (
                mk(&mut rng, 12.0, 0.1),
                mk(&mut rng, 14.0, 0.8),
                mk(&mut rng, 16.0, 1.5),
            );
            if test_common_kink(&t, &[&a, &b, &c], KINK_SIGNIFICANCE_LEVEL)
                .unwrap()
                .significant
            {
                alarms += 1;
            }
        }
        assert!(alarms <= 10, "{alarms} false kinks in 200");
    }

    #[test]
    fn window_ends_before_the_arrival_and_short_windows_are_not_tested() {
        let t: Vec<f64> = (0..40).map(|k| 0.5 * k as f64).collect();
        // A line up to the arrival at τ 10, a sharp break at τ 14 after it.
        let y: Vec<f64> = t
            .iter()
            .map(|x| 1.0 + 0.3 * x + 2.0 * (x - 14.0f64).max(0.0))
            .collect();
        let w = windowed_kink(&t, &[&y], Some(10.0), 0.01).unwrap();
        assert_eq!(w.window_samples, 20);
        assert_eq!(w.window_end, Some(9.5));
        assert_eq!(w.kink, None, "{}", w.verdict);
        // The whole history has the break.
        let w = windowed_kink(&t, &[&y], None, 0.01).unwrap();
        assert!((w.kink.unwrap() - 14.0).abs() < 1e-6, "{w:?}");
        let w = windowed_kink(&t, &[&y], Some(3.0), 0.01).unwrap();
        assert_eq!((w.window_samples, w.test.is_none()), (6, true));
        assert!(w.verdict.contains("needs 7"), "{}", w.verdict);
        // A history that does not fit the times is "not tested", not an error.
        let w = windowed_kink(&t, &[&y[..15]], None, 0.01).unwrap();
        assert!(
            w.kink.is_none() && w.verdict.contains("15 values"),
            "{}",
            w.verdict
        );
        let e = test_common_kink(&t, &[&y], 1.5).unwrap_err().to_string();
        assert!(e.contains("level"), "{e}");
    }
}
