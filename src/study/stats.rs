//! Ensemble statistics over replicates (packing seeds): the mean, the sample
//! standard deviation and the 95 % confidence interval of the mean from
//! Student's t distribution, which is the right interval for a handful of
//! seeds whose spread is estimated from the same seeds (with 3 seeds the
//! half-width is 2.48 s, against 1.13 s for the normal approximation).

use serde::Serialize;

/// Two-sided 97.5 % quantiles t_{0.975, ν} of Student's t for ν = 1…30
/// (standard tables; Abramowitz & Stegun Table 26.10).
const T975: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
    2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
    2.052, 2.048, 2.045, 2.042,
];

/// t_{0.975, ν}: the table for ν ≤ 30, beyond it the Cornish–Fisher
/// expansion about the normal quantile z = 1.959964 (A&S 26.7.5), which
/// agrees with the tables to 1e-3 from ν = 31 on and improves with ν.
pub fn t975(dof: usize) -> f64 {
    match dof {
        0 => f64::NAN,
        1..=30 => T975[dof - 1],
        _ => {
            let z: f64 = 1.959_963_985;
            let n = dof as f64;
            let g1 = (z.powi(3) + z) / 4.0;
            let g2 = (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / 96.0;
            let g3 = (3.0 * z.powi(7) + 19.0 * z.powi(5) + 17.0 * z.powi(3) - 15.0 * z) / 384.0;
            z + g1 / n + g2 / (n * n) + g3 / (n * n * n)
        }
    }
}

/// Mean, spread and 95 % interval of the mean of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Interval {
    /// Values in the sample (non-finite values are left out).
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation (n − 1 in the denominator); NaN for n < 2.
    pub std: f64,
    /// Half-width of the 95 % confidence interval of the mean,
    /// t_{0.975, n−1} · std / √n; NaN for n < 2.
    pub ci95: f64,
}

impl Interval {
    /// The interval of the finite values of `sample`; None when there are none.
    pub fn of(sample: &[f64]) -> Option<Interval> {
        let x: Vec<f64> = sample.iter().copied().filter(|v| v.is_finite()).collect();
        let n = x.len();
        if n == 0 {
            return None;
        }
        // Fixed summation order (the sample's order): bitwise reproducible.
        let mean = x.iter().sum::<f64>() / n as f64;
        let (std, ci95) = if n < 2 {
            (f64::NAN, f64::NAN)
        } else {
            let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            let std = var.sqrt();
            (std, t975(n - 1) * std / (n as f64).sqrt())
        };
        Some(Interval { n, mean, std, ci95 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interval_of_three_seeds_uses_students_t() {
        let i = Interval::of(&[1.0, 2.0, 3.0]).unwrap();
        assert_eq!(i.n, 3);
        assert_eq!(i.mean, 2.0);
        assert!((i.std - 1.0).abs() < 1e-15);
        // t_{0.975,2} = 4.303: half-width 4.303 / √3.
        assert!((i.ci95 - 4.303 / 3f64.sqrt()).abs() < 1e-12);
        let one = Interval::of(&[5.0, f64::NAN]).unwrap();
        assert_eq!(one.n, 1);
        assert!(one.ci95.is_nan());
        assert!(Interval::of(&[]).is_none());
    }

    #[test]
    fn t_quantile_joins_the_table_and_tends_to_the_normal() {
        // Just past the table, the expansion against the tables' ν = 31: 2.040.
        assert!((t975(31) - 2.040).abs() < 1e-3, "{}", t975(31));
        // ν = 40 and 120 (tables: 2.021, 1.980).
        assert!((t975(40) - 2.021).abs() < 1e-3);
        assert!((t975(120) - 1.980).abs() < 1e-3);
        assert!(t975(31) < t975(30));
    }
}
