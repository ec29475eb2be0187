//! The few distribution functions the analysis' significance tests need:
//! ln Γ (Lanczos), the regularised incomplete beta function I_x(a, b)
//! (Lentz's continued fraction) and the upper tail of Fisher's F
//! distribution, `P(F ≥ f)` for (d1, d2) degrees of freedom. Double
//! precision to ~1e-13 relative over the ranges a kink test meets
//! (d1 ≤ 10, d2 ≤ 10⁵); the tests check closed forms.

/// ln Γ(x) for x > 0 (Lanczos, g = 7, 9 terms: ~1e-15 relative).
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection keeps the series in its accurate range.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (k, c) in C.iter().enumerate().skip(1) {
        a += c / (x + k as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Continued fraction of I_x(a, b) (modified Lentz), valid for x < (a+1)/(a+b+2).
fn beta_continued_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=1000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// Regularised incomplete beta function I_x(a, b), a, b > 0, x ∈ [0, 1].
pub fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    let front = ln_front.exp();
    // The fraction converges fast on its own side; the symmetry
    // I_x(a, b) = 1 − I_{1−x}(b, a) covers the other.
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_continued_fraction(a, b, x) / a
    } else {
        1.0 - front * beta_continued_fraction(b, a, 1.0 - x) / b
    }
}

/// Upper tail `P(F ≥ f)` of Fisher's F distribution with `d1`, `d2` > 0
/// degrees of freedom: I_{d2/(d2 + d1 f)}(d2/2, d1/2). 1 for f ≤ 0, 0 for f = ∞.
pub fn f_distribution_survival(f: f64, d1: f64, d2: f64) -> f64 {
    if f.is_nan() || f <= 0.0 {
        return 1.0;
    }
    if f.is_infinite() {
        return 0.0;
    }
    incomplete_beta(0.5 * d2, 0.5 * d1, d2 / (d2 + d1 * f))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ln_gamma_of_integers_and_a_half() {
        // Γ(n) = (n − 1)!, Γ(1/2) = √π; Lanczos g = 7 is good to ~1e-15.
        let mut fact = 1.0f64;
        for n in 1..20 {
            assert!(
                (ln_gamma(n as f64) - fact.ln()).abs() < 1e-12 * fact.ln().abs().max(1.0),
                "{n}"
            );
            fact *= n as f64;
        }
        let half = 0.5 * std::f64::consts::PI.ln();
        assert!((ln_gamma(0.5) - half).abs() < 1e-14);
    }

    /// Closed forms: with d1 = 2, P(F ≥ f) = (d2/(d2 + 2f))^(d2/2); with
    /// d2 = 2, P(F ≥ f) = 1 − (d1 f/(d1 f + 2))^(d1/2). Both exercise the two
    /// branches of the continued fraction; 1e-12 is the fraction's accuracy
    /// with a margin.
    #[test]
    fn f_tail_matches_the_closed_forms() {
        for &d2 in &[1.0f64, 3.0, 11.0, 40.0, 500.0] {
            for &f in &[0.01, 0.3, 1.0, 2.5, 7.0, 40.0] {
                let exact = (d2 / (d2 + 2.0 * f)).powf(0.5 * d2);
                let got = f_distribution_survival(f, 2.0, d2);
                assert!(
                    (got - exact).abs() < 1e-12 * exact.max(1e-3),
                    "d2 {d2} f {f}: {got} vs {exact}"
                );
            }
        }
        for &d1 in &[1.0f64, 4.0, 9.0] {
            for &f in &[0.05, 0.5, 2.0, 10.0] {
                let exact = 1.0 - (d1 * f / (d1 * f + 2.0)).powf(0.5 * d1);
                let got = f_distribution_survival(f, d1, 2.0);
                assert!(
                    (got - exact).abs() < 1e-12,
                    "d1 {d1} f {f}: {got} vs {exact}"
                );
            }
        }
        assert_eq!(f_distribution_survival(0.0, 4.0, 11.0), 1.0);
        assert_eq!(f_distribution_survival(f64::INFINITY, 4.0, 11.0), 0.0);
        // A tabulated critical value: F_0.01(4, 11) = 5.67 (Fisher–Yates tables, 3 digits).
        let p = f_distribution_survival(5.67, 4.0, 11.0);
        assert!((p - 0.01).abs() < 2e-4, "{p}");
    }
}
