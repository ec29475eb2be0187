//! The verdict on the reference paper's claim that "hydrodynamics play a
//! minor role": a force-loaded run (the paper's cusp loading, no gas) against
//! a gas-mode run ("coupled" or "one-way") of the same packing and load.
//!
//! # The rule
//! The claim holds here ("minor") when all four criteria pass, measured
//! relative to the force run:
//!
//! | criterion | passes when |
//! |---|---|
//! | kink (unjamming onset) time | \|t_kink,gas − t_kink,force\| / t_kink,force < 15 % |
//! | jet count | \|N_jet,gas − N_jet,force\| ≤ max(2, 20 % of N_jet,force) |
//! | jet pattern | zero-shift correlation χ of ΔR̂_in(θ) between the runs ≥ 0.5 |
//! | inner-surface motion | \|ΔR_in,gas − ΔR_in,force\| / ΔR_in,force ≤ 10 %, ΔR_in = R_in(end) − R_in(0) |
//!
//! otherwise "not minor", with the failed criteria listed. The bounds are
//! judgement calls, stated so that a verdict can be reproduced and argued
//! with; every measured value is printed beside its bound. What they rest on:
//! - kink, 15 %: the reference paper finds that a higher Δp0 quickens the
//!   unjamming, and on ci-tiny the kink moves by +51 % from 5 to 1.7 bar
//!   (measured with the earlier whole-history kink, which today's windowed,
//!   tested kink replaces: docs/diagnostics.md "Kink");
//!   15 % is well below such a change of mechanism and well above the
//!   resolution of samples every 0.5 τ at the paper's τ_kink ≈ 30 (2 %).
//! - N_jet, max(2, 20 %): the paper sees no discernible change of N_jet with
//!   Δp0 or the gap; a count of peaks in a noisy profile moves by one or two
//!   between realisations, hence the absolute floor.
//! - χ ≥ 0.5: the paper's Table 1 gives χ = 0.30–0.57 between loads from 0.5
//!   to 10 bar on one packing (a pattern "barely" changed) and 0.14 for a
//!   changed gap (a "substantial mismatch"); 0.5 asks the gas to change the
//!   pattern less than most of the paper's load changes do.
//! - R_in, 10 %: the inner surface's displacement is used rather than R_in
//!   itself because R_in(0) is common to both runs and would hide any
//!   difference in motion behind the cavity radius (on ci-tiny the
//!   displacement differs by −67 % from 5 to 1.7 bar, R_in(end) by −18 %).
//!
//! The kink is compared in physical time
//! (τ_kink · t*), so two runs whose sound speed D was measured differently
//! are still compared like for like. Two runs that were both tested and both
//! show no significant kink before the front's arrival agree on it (the
//! criterion passes and says so); otherwise a criterion whose inputs are
//! missing (a kink in one run only, a window too short to test, no motion)
//! fails and says why.
//!
//! The criteria are evaluated for any pair (reference: the force run, else
//! RUN_A); the verdict on the claim is given only for a force run against a
//! gas-mode run.

use serde::Serialize;

/// Largest relative difference of the kink time for "minor" (strict).
pub const KINK_REL_LIMIT: f64 = 0.15;
/// Relative part of the N_jet tolerance: max(2, 20 % of the reference N_jet).
pub const N_JET_REL_LIMIT: f64 = 0.20;
/// Absolute floor of the N_jet tolerance.
pub const N_JET_ABS_LIMIT: f64 = 2.0;
/// Smallest zero-shift correlation χ of ΔR̂_in(θ) for "minor".
pub const CORRELATION_MIN: f64 = 0.5;
/// Largest relative difference of the inner-surface displacement for "minor".
pub const R_IN_DISPLACEMENT_REL_LIMIT: f64 = 0.10;

/// The rule in one line, printed with every verdict and stored in compare.json.
pub fn rule_text() -> String {
    format!(
        "minor if |Δt_kink|/t_kink < {:.0} %, |ΔN_jet| <= max({:.0}, {:.0} % of N_jet), \
         χ(ΔR̂_in) >= {}, and |Δ(R_in(end) − R_in(0))|/(R_in(end) − R_in(0)) <= {:.0} % \
         (relative to the force run); otherwise not minor",
        100.0 * KINK_REL_LIMIT,
        N_JET_ABS_LIMIT,
        100.0 * N_JET_REL_LIMIT,
        CORRELATION_MIN,
        100.0 * R_IN_DISPLACEMENT_REL_LIMIT
    )
}

/// The numbers a verdict reads from one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// Kink time τ_kink · t* (s), None when no kink was found.
    pub kink_time_s: Option<f64>,
    /// Whether the run's kink was tested (its window held enough samples).
    pub kink_tested: bool,
    /// Jet count.
    pub n_jet: usize,
    /// Inner-surface displacement R_in(end) − R_in(0) (m), None when undefined.
    pub r_in_displacement_m: Option<f64>,
}

/// One criterion of the rule, evaluated.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Criterion {
    /// "kink_time", "n_jet", "delta_r_in_correlation" or "r_in_displacement".
    pub name: &'static str,
    /// The measured value (relative difference, |ΔN_jet| or χ); None when
    /// it could not be measured.
    pub value: Option<f64>,
    /// The bound it is held against.
    pub limit: f64,
    pub pass: bool,
    /// The value against its bound in words, e.g. "+6.2 % (limit ±15 %)".
    pub detail: String,
}

/// The verdict on the claim.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Verdict {
    /// True when one run is "force" and the other a gas mode.
    pub applicable: bool,
    /// Which run the relative differences are taken against: "a" or "b".
    pub reference: &'static str,
    pub rule: String,
    pub criteria: Vec<Criterion>,
    /// The verdict: Some(true) "minor", Some(false) "not minor", None when
    /// not applicable.
    pub hydrodynamics_minor: Option<bool>,
    /// Names of the failed criteria.
    pub failed: Vec<&'static str>,
    /// The verdict in one or two sentences with its numbers.
    pub text: String,
}

/// Relative difference (other − reference)/|reference|: 0 when equal (also
/// both 0), ±∞ when only the reference is 0.
pub fn relative(reference: f64, other: f64) -> f64 {
    if other == reference {
        0.0
    } else {
        (other - reference) / reference.abs()
    }
}

fn percent(x: f64) -> String {
    format!("{:+.1} %", 100.0 * x)
}

/// Evaluate the rule. `reference` and `other` are the two runs' inputs (the
/// force run first when there is one); `correlation` is χ of their ΔR̂_in(θ).
pub fn judge(
    reference: &Inputs,
    other: &Inputs,
    correlation: f64,
    applicable: bool,
    reference_label: &'static str,
) -> Verdict {
    let mut criteria = Vec::with_capacity(4);

    criteria.push(match (reference.kink_time_s, other.kink_time_s) {
        (Some(r), Some(o)) if r > 0.0 => {
            let rel = relative(r, o);
            Criterion {
                name: "kink_time",
                value: Some(rel),
                limit: KINK_REL_LIMIT,
                pass: rel.abs() < KINK_REL_LIMIT,
                detail: format!(
                    "kink time {} (limit ±{:.0} %)",
                    percent(rel),
                    100.0 * KINK_REL_LIMIT
                ),
            }
        }
        (None, None) if reference.kink_tested && other.kink_tested => Criterion {
            name: "kink_time",
            value: None,
            limit: KINK_REL_LIMIT,
            pass: true,
            detail: "no significant kink before the front's arrival in either run (both tested)"
                .into(),
        },
        (r, o) => Criterion {
            name: "kink_time",
            value: None,
            limit: KINK_REL_LIMIT,
            pass: false,
            detail: format!(
                "kink time not comparable: no kink found in {}",
                match (r, o) {
                    (None, None) => "either run",
                    (None, _) => "the reference run",
                    _ => "the other run",
                }
            ),
        },
    });

    let n_ref = reference.n_jet as f64;
    let dn = (other.n_jet as f64 - n_ref).abs();
    let n_limit = N_JET_ABS_LIMIT.max(N_JET_REL_LIMIT * n_ref);
    criteria.push(Criterion {
        name: "n_jet",
        value: Some(dn),
        limit: n_limit,
        pass: dn <= n_limit,
        detail: format!(
            "N_jet {} → {} (|Δ| = {dn:.0}, limit {n_limit:.1})",
            reference.n_jet, other.n_jet
        ),
    });

    let chi_ok = correlation.is_finite();
    criteria.push(Criterion {
        name: "delta_r_in_correlation",
        value: chi_ok.then_some(correlation),
        limit: CORRELATION_MIN,
        pass: chi_ok && correlation >= CORRELATION_MIN,
        detail: format!("χ(ΔR̂_in) = {correlation:.3} (at least {CORRELATION_MIN})"),
    });

    criteria.push(
        match (reference.r_in_displacement_m, other.r_in_displacement_m) {
            (Some(r), Some(o)) if r > 0.0 => {
                let rel = relative(r, o);
                Criterion {
                    name: "r_in_displacement",
                    value: Some(rel),
                    limit: R_IN_DISPLACEMENT_REL_LIMIT,
                    pass: rel.abs() <= R_IN_DISPLACEMENT_REL_LIMIT,
                    detail: format!(
                        "R_in displacement {} (limit ±{:.0} %)",
                        percent(rel),
                        100.0 * R_IN_DISPLACEMENT_REL_LIMIT
                    ),
                }
            }
            (r, _) => Criterion {
                name: "r_in_displacement",
                value: None,
                limit: R_IN_DISPLACEMENT_REL_LIMIT,
                pass: false,
                detail: match r {
                    Some(r) => format!(
                        "R_in displacement not comparable: the reference run's inner surface \
                         moved {:.3e} m (not outward)",
                        r
                    ),
                    None => "R_in displacement not comparable: R_in missing at the start or \
                             the end"
                        .into(),
                },
            },
        },
    );

    let failed: Vec<&'static str> = criteria
        .iter()
        .filter(|c| !c.pass)
        .map(|c| c.name)
        .collect();
    let numbers = criteria
        .iter()
        .map(|c| c.detail.as_str())
        .collect::<Vec<_>>()
        .join("; ");
    let (minor, text) = if applicable {
        let minor = failed.is_empty();
        let text = if minor {
            format!("\"Hydrodynamics play a minor role\": holds here ({numbers}).")
        } else {
            let which: Vec<&str> = criteria
                .iter()
                .filter(|c| !c.pass)
                .map(|c| c.detail.as_str())
                .collect();
            format!(
                "\"Hydrodynamics play a minor role\": does not hold here; failed: {} \
                 (all: {numbers}).",
                which.join("; ")
            )
        };
        (Some(minor), text)
    } else {
        (
            None,
            format!(
                "No verdict on the claim: it needs one \"force\" run and one gas-mode run \
                 (\"coupled\" or \"one-way\"); the criteria against run {reference_label}: \
                 {numbers}."
            ),
        )
    };
    Verdict {
        applicable,
        reference: reference_label,
        rule: rule_text(),
        criteria,
        hydrodynamics_minor: minor,
        failed,
        text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs(kink_us: Option<f64>, n_jet: usize, moved_mm: Option<f64>) -> Inputs {
        Inputs {
            kink_time_s: kink_us.map(|t| t * 1e-6),
            kink_tested: true,
            n_jet,
            r_in_displacement_m: moved_mm.map(|r| r * 1e-3),
        }
    }

    #[test]
    fn each_criterion_fails_on_its_own_bound() {
        let force = inputs(Some(100.0), 12, Some(1.0));
        // Just inside every bound: kink +14 %, N_jet +2 (limit max(2, 20 % of 12) = 2.4),
        // χ = 0.5 (the bound is inclusive), displacement −9.5 %.
        let inside = inputs(Some(114.0), 14, Some(0.905));
        let v = judge(&force, &inside, 0.5, true, "a");
        assert_eq!(v.hydrodynamics_minor, Some(true), "{}", v.text);
        assert!(v.failed.is_empty());
        assert!(v.text.contains("holds here"), "{}", v.text);

        let cases = [
            (inputs(Some(115.0), 12, Some(1.0)), 0.9, "kink_time"),
            (inputs(Some(100.0), 15, Some(1.0)), 0.9, "n_jet"),
            (
                inputs(Some(100.0), 12, Some(1.0)),
                0.49,
                "delta_r_in_correlation",
            ),
            (
                inputs(Some(100.0), 12, Some(1.11)),
                0.9,
                "r_in_displacement",
            ),
            (inputs(None, 12, Some(1.0)), 0.9, "kink_time"),
            (inputs(Some(100.0), 12, None), 0.9, "r_in_displacement"),
            (
                inputs(Some(100.0), 12, Some(1.0)),
                f64::NAN,
                "delta_r_in_correlation",
            ),
        ];
        for (other, chi, name) in cases {
            let v = judge(&force, &other, chi, true, "a");
            assert_eq!(v.hydrodynamics_minor, Some(false), "{name}: {}", v.text);
            assert_eq!(v.failed, vec![name], "{}", v.text);
            assert!(v.text.contains("does not hold"), "{}", v.text);
        }
    }

    #[test]
    fn no_kink_in_both_tested_runs_agrees_but_untested_does_not() {
        let none = inputs(None, 12, Some(1.0));
        let v = judge(&none, &none, 0.9, true, "a");
        assert_eq!(v.hydrodynamics_minor, Some(true), "{}", v.text);
        assert!(
            v.criteria[0].detail.contains("either run"),
            "{:?}",
            v.criteria[0]
        );
        let untested = Inputs {
            kink_tested: false,
            ..none
        };
        let v = judge(&none, &untested, 0.9, true, "a");
        assert_eq!(v.failed, vec!["kink_time"], "{}", v.text);
        // A kink in one run only is a disagreement.
        let v = judge(&inputs(Some(100.0), 12, Some(1.0)), &none, 0.9, true, "a");
        assert_eq!(v.failed, vec!["kink_time"], "{}", v.text);
    }

    #[test]
    fn n_jet_tolerance_is_the_larger_of_two_and_twenty_percent() {
        // N_jet = 20: 20 % is 4 > 2.
        let force = inputs(Some(100.0), 20, Some(1.0));
        let four_more = inputs(Some(100.0), 24, Some(1.0));
        assert!(judge(&force, &four_more, 1.0, true, "a").failed.is_empty());
        let five_more = inputs(Some(100.0), 25, Some(1.0));
        assert_eq!(
            judge(&force, &five_more, 1.0, true, "a").failed,
            vec!["n_jet"]
        );
        // N_jet = 3: the floor of 2 applies.
        let few = inputs(Some(100.0), 3, Some(1.0));
        assert!(
            judge(&few, &inputs(Some(100.0), 5, Some(1.0)), 1.0, true, "a")
                .failed
                .is_empty()
        );
    }

    #[test]
    fn same_run_passes_and_no_verdict_without_a_force_gas_pair() {
        let a = inputs(Some(80.0), 9, Some(0.4));
        let v = judge(&a, &a, 1.0, false, "a");
        assert_eq!(v.hydrodynamics_minor, None);
        assert!(v.failed.is_empty());
        assert!(v
            .criteria
            .iter()
            .all(|c| c.value == Some(0.0) || c.name == "delta_r_in_correlation"));
        assert!(v.text.contains("No verdict"), "{}", v.text);
    }

    #[test]
    fn relative_difference_edge_cases() {
        assert_eq!(relative(2.0, 2.0), 0.0);
        assert_eq!(relative(0.0, 0.0), 0.0);
        assert_eq!(relative(-2.0, -1.0), 0.5);
        assert_eq!(relative(0.0, 1.0), f64::INFINITY);
    }
}
