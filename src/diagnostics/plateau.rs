//! The saturated plateau of a history (the jammed band's φ*, docs/diagnostics.md
//! "Jammed-band packing fraction φ*").
//!
//! **Rule.** Over the eligible samples (the jammed stage), in time order:
//! smooth by a centred running mean of 2h + 1 samples (truncated at the
//! ends); the peak is the largest smoothed value; the plateau is the
//! contiguous run of eligible samples around the peak whose smoothed value
//! stays at or above (1 − tol)·peak. The plateau value is the mean of the
//! *raw* values on it and the spread their sample standard deviation. The
//! smoothing keeps a single noisy sample from ending the plateau early or
//! from being its peak; the mean over the raw values has no smoothing bias.

use crate::{Error, Result};

/// Relative tolerance of the φ* plateau: within 1 % of the saturation value,
/// the resolution at which the paper's φ/φ* profiles read 1 (Fig. 5a); well
/// above the band's sample-to-sample noise (~0.2 % on ci-tiny) and well
/// below its rise during compaction (~6 % on ci-tiny).
pub const PHI_PLATEAU_TOLERANCE: f64 = 0.01;

/// Half width h of the running mean (samples): 5 samples, 2.5 τ at the
/// default series interval, shorter than the plateaus measured (≥ 4 τ).
pub const PHI_PLATEAU_SMOOTHING: usize = 2;

/// The plateau of a history.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Plateau {
    /// Mean of the values on the plateau (value unit).
    pub mean: f64,
    /// Sample standard deviation of those values (0 for one sample).
    pub spread: f64,
    /// Samples on the plateau.
    pub samples: usize,
    /// Times of its first and last sample (time unit).
    pub start_time: f64,
    pub end_time: f64,
    /// Largest smoothed value, the reference of the tolerance.
    pub smoothed_peak: f64,
}

/// The plateau of `values` at `times` over the samples with `eligible[k]`
/// and a finite value (rule in the module doc); None when there is no such
/// sample.
pub fn saturated_plateau(
    times: &[f64],
    values: &[f64],
    eligible: &[bool],
    tolerance: f64,
    half_width: usize,
) -> Result<Option<Plateau>> {
    if values.len() != times.len() || eligible.len() != times.len() {
        return Err(Error::Invalid(format!(
            "plateau: {} times, {} values, {} eligibility flags (must be equal)",
            times.len(),
            values.len(),
            eligible.len()
        )));
    }
    if !(tolerance > 0.0 && tolerance < 1.0) {
        return Err(Error::Invalid(format!(
            "plateau: tolerance must be in (0, 1), got {tolerance}"
        )));
    }
    let idx: Vec<usize> = (0..times.len())
        .filter(|&k| eligible[k] && values[k].is_finite() && times[k].is_finite())
        .collect();
    if idx.is_empty() {
        return Ok(None);
    }
    let v: Vec<f64> = idx.iter().map(|&k| values[k]).collect();
    let m = v.len();
    let smooth: Vec<f64> = (0..m)
        .map(|j| {
            let (lo, hi) = (j.saturating_sub(half_width), (j + half_width).min(m - 1));
            v[lo..=hi].iter().sum::<f64>() / (hi - lo + 1) as f64
        })
        .collect();
    let peak_j = (0..m).fold(0, |b, j| if smooth[j] > smooth[b] { j } else { b });
    let peak = smooth[peak_j];
    let floor = peak - tolerance * peak.abs();
    let mut lo = peak_j;
    while lo > 0 && smooth[lo - 1] >= floor {
        lo -= 1;
    }
    let mut hi = peak_j;
    while hi + 1 < m && smooth[hi + 1] >= floor {
        hi += 1;
    }
    let on = &v[lo..=hi];
    let n = on.len();
    let mean = on.iter().sum::<f64>() / n as f64;
    let spread = if n > 1 {
        (on.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        0.0
    };
    Ok(Some(Plateau {
        mean,
        spread,
        samples: n,
        start_time: times[idx[lo]],
        end_time: times[idx[hi]],
        smoothed_peak: peak,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_plateau_between_a_rise_and_a_fall() {
        // 0.50 → 0.55 over τ 0–5, 0.55 to τ 15, back to 0.50 at τ 20: the
        // smoothed ramp is within 1 % (0.0055) of 0.55 for the samples
        // within 0.55 τ of the corners plus the running mean's reach.
        let t: Vec<f64> = (0..=80).map(|k| 0.25 * k as f64).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&x| 0.50 + 0.01 * x.min(5.0) - 0.01 * (x - 15.0).max(0.0))
            .collect();
        let p = saturated_plateau(&t, &y, &vec![true; t.len()], 0.01, 2)
            .unwrap()
            .unwrap();
        assert!(
            (p.start_time - 5.0).abs() <= 1.0 && (p.end_time - 15.0).abs() <= 1.0,
            "{p:?}"
        );
        assert!((p.mean - 0.55).abs() < 5e-4 && p.spread < 2e-3, "{p:?}");
        // Ineligible samples are left out: only the rise → its top end.
        let early: Vec<bool> = t.iter().map(|&x| x <= 4.0).collect();
        let p = saturated_plateau(&t, &y, &early, 0.01, 2).unwrap().unwrap();
        assert!(p.end_time == 4.0 && p.mean < 0.55, "{p:?}");
        assert_eq!(
            saturated_plateau(&t, &y, &vec![false; t.len()], 0.01, 2).unwrap(),
            None
        );
        let e = saturated_plateau(&t, &y[1..], &early, 0.01, 2)
            .unwrap_err()
            .to_string();
        assert!(e.contains("80 values"), "{e}");
    }
}
