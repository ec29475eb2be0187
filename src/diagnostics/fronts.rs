//! Jamming-front edges R_TJ (trailing) and R_LJ (leading) from the radial
//! profiles (paper Fig. 5).
//!
//! The paper describes the compacted band as moving "with a uniform velocity
//! across the width of the band" (a plateau of V/V_max at 1) with φ saturated
//! at φ*, and "the normalized velocity smoothly transits from the maximum
//! value behind the trailing edge of the jamming front to almost zero beyond
//! the leading edge". The text gives no numeric thresholds, so we fix them
//! here (all configurable in [`FrontThresholds`]):
//! - **trailing edge R_TJ**: walking outwards from the bin of V_max, the first
//!   radius where V_r falls below `trailing_velocity_fraction`·V_max
//!   (default 0.9: the end of the plateau);
//! - **leading edge R_LJ**: continuing outwards, the first radius where V_r
//!   falls below `leading_velocity_fraction`·V_max (default 0.1: "almost zero");
//! - **packing trailing edge R_TJ,φ** (reported alongside as a cross-check):
//!   walking outwards from the bin of peak φ, the first radius where φ falls
//!   below `trailing_packing_fraction`·φ* (default 0.95) with φ* the peak of
//!   the profile.
//!
//! Walking outwards from the maximum (rather than taking the outermost radius
//! above the threshold) keeps a noisy far field from moving the edges. The
//! crossing radius is interpolated linearly between the two bin mid radii that
//! bracket it, so edges are resolved below the bin width.

use super::radial::RadialProfile;

/// Threshold fractions defining the front edges (dimensionless, in (0, 1)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontThresholds {
    /// V_r/V_max below which the jammed plateau has ended (R_TJ). Default 0.9.
    pub trailing_velocity_fraction: f64,
    /// V_r/V_max below which grains count as not yet set in motion (R_LJ). Default 0.1.
    pub leading_velocity_fraction: f64,
    /// φ/φ* below which the band is no longer saturated (R_TJ,φ). Default 0.95.
    pub trailing_packing_fraction: f64,
}

impl Default for FrontThresholds {
    fn default() -> Self {
        Self {
            trailing_velocity_fraction: 0.9,
            leading_velocity_fraction: 0.1,
            trailing_packing_fraction: 0.95,
        }
    }
}

impl FrontThresholds {
    /// Check 0 < leading < trailing < 1 and 0 < packing < 1.
    pub fn validate(&self) -> crate::Result<()> {
        let ok = |f: f64| f > 0.0 && f < 1.0;
        if !(ok(self.trailing_velocity_fraction)
            && ok(self.leading_velocity_fraction)
            && self.leading_velocity_fraction < self.trailing_velocity_fraction
            && ok(self.trailing_packing_fraction))
        {
            return Err(crate::Error::Invalid(format!(
                "front thresholds: need 0 < leading_velocity_fraction ({}) < \
                 trailing_velocity_fraction ({}) < 1 and 0 < trailing_packing_fraction ({}) < 1",
                self.leading_velocity_fraction,
                self.trailing_velocity_fraction,
                self.trailing_packing_fraction
            )));
        }
        Ok(())
    }
}

/// Jamming-front position at one instant.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct JammingFront {
    /// Maximum coarse-grained radial velocity V_max (m/s).
    pub v_max: f64,
    /// Trailing edge R_TJ from the velocity profile (m).
    pub trailing_edge: f64,
    /// Leading edge R_LJ from the velocity profile (m).
    pub leading_edge: f64,
    /// Peak slab fraction φ* of the profile (dimensionless).
    pub phi_star: f64,
    /// Trailing edge from the packing profile R_TJ,φ (m); None if φ never
    /// drops below the threshold inside the binned range.
    pub trailing_edge_packing: Option<f64>,
}

impl JammingFront {
    /// Width of the jamming front R_LJ − R_TJ (m), paper ŵ_jamming·d_p.
    pub fn width(&self) -> f64 {
        self.leading_edge - self.trailing_edge
    }
}

/// First radius outwards from bin `start` where `values` falls below `level`,
/// linearly interpolated between bin mid radii `r`.
fn first_crossing_below(r: &[f64], values: &[f64], start: usize, level: f64) -> Option<f64> {
    (start + 1..values.len())
        .find(|&k| values[k] < level)
        .map(|k| {
            let (v0, v1) = (values[k - 1], values[k]);
            let s = if v0 > v1 {
                (v0 - level) / (v0 - v1)
            } else {
                0.0
            };
            r[k - 1] + s * (r[k] - r[k - 1])
        })
}

fn argmax(values: &[f64]) -> usize {
    let mut best = 0;
    for (k, v) in values.iter().enumerate() {
        if *v > values[best] {
            best = k;
        }
    }
    best
}

/// Front edges of `profile`; None when there is no outward motion
/// (V_max ≤ 0) or the velocity has not dropped below the leading threshold
/// inside the binned range (extend the bins outwards).
pub fn jamming_front(
    profile: &RadialProfile,
    thresholds: &FrontThresholds,
) -> crate::Result<Option<JammingFront>> {
    thresholds.validate()?;
    let v = &profile.radial_velocity;
    if v.is_empty() {
        return Ok(None);
    }
    let k_v = argmax(v);
    let v_max = v[k_v];
    if v_max.is_nan() || v_max <= 0.0 {
        return Ok(None);
    }
    let Some(trailing_edge) = first_crossing_below(
        &profile.r,
        v,
        k_v,
        thresholds.trailing_velocity_fraction * v_max,
    ) else {
        return Ok(None);
    };
    let k_t = profile.bins.bin_of(trailing_edge).unwrap_or(k_v);
    let Some(leading_edge) = first_crossing_below(
        &profile.r,
        v,
        k_t,
        thresholds.leading_velocity_fraction * v_max,
    ) else {
        return Ok(None);
    };
    let phi = &profile.slab_fraction;
    let k_phi = argmax(phi);
    let phi_star = phi[k_phi];
    let trailing_edge_packing = first_crossing_below(
        &profile.r,
        phi,
        k_phi,
        thresholds.trailing_packing_fraction * phi_star,
    );
    Ok(Some(JammingFront {
        v_max,
        trailing_edge,
        leading_edge: leading_edge.max(trailing_edge),
        phi_star,
        trailing_edge_packing,
    }))
}

/// When the compaction front reaches the ring's outer surface: the first
/// time the leading edge R_LJ (m) stands at or beyond `limit` (m; a run uses
/// R_out − d_p, as `scaling.sound_speed = "measured"` does, since the 0.1 V_max
/// crossing of a front touching the free surface sits within a grain of it),
/// interpolated linearly between that sample and the sample before it when
/// that one has a front; `times` in any unit (s or τ). Samples without a
/// front (NaN) are skipped; None if the front never gets there.
pub fn front_arrival(times: &[f64], leading_edge: &[f64], limit: f64) -> Option<f64> {
    let k = (0..times.len().min(leading_edge.len()))
        .find(|&k| leading_edge[k].is_finite() && leading_edge[k] >= limit)?;
    match k.checked_sub(1).map(|j| (times[j], leading_edge[j])) {
        Some((t0, r0)) if r0.is_finite() && leading_edge[k] > r0 => {
            let s = (limit - r0) / (leading_edge[k] - r0);
            Some(t0 + s * (times[k] - t0))
        }
        _ => Some(times[k]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::radial::{radial_profile, RadialBins};
    use crate::diagnostics::test_support::hex_ring;
    use glam::DVec2;

    /// Piecewise-linear synthetic profile: plateau V0 up to R_a, linear decay
    /// to 0 at R_b, with packing 1 inside R_c, 0.8 beyond. The 0.9 and 0.1
    /// crossings of a linear ramp are at R_a + 0.1(R_b − R_a) and
    /// R_a + 0.9(R_b − R_a); bin-centre interpolation of a linear function is
    /// exact when both bracketing centres lie on the ramp.
    #[test]
    fn edges_of_a_linear_ramp_are_exact() {
        let bins = RadialBins::new(0.0, 1.0, 100).unwrap();
        let (ra, rb) = (30.0, 60.0);
        let r = bins.centres();
        let v: Vec<f64> = r
            .iter()
            .map(|&x| {
                if x < ra {
                    5.0
                } else if x < rb {
                    5.0 * (rb - x) / (rb - ra)
                } else {
                    0.0
                }
            })
            .collect();
        let phi: Vec<f64> = r
            .iter()
            .map(|&x| if x < 40.0 { 0.55 } else { 0.44 })
            .collect();
        let prof = RadialProfile {
            bins,
            r: r.clone(),
            area_fraction: phi.iter().map(|p| p * 1.5).collect(),
            slab_fraction: phi,
            sphere_volume_per_area: vec![0.0; 100],
            radial_velocity: v,
        };
        let f = jamming_front(&prof, &FrontThresholds::default())
            .unwrap()
            .unwrap();
        // Interpolating a linear ramp between centres is exact: round-off (here and below).
        assert!(
            (f.trailing_edge - 33.0).abs() < 1e-12,
            "{}",
            f.trailing_edge
        );
        assert!((f.leading_edge - 57.0).abs() < 1e-12, "{}", f.leading_edge);
        assert!((f.width() - 24.0).abs() < 1e-12);
        assert_eq!(f.v_max, 5.0);
        assert_eq!(f.phi_star, 0.55);
        // φ drops between centres 39.5 and 40.5: linear interpolation puts
        // 0.95·0.55 = 0.5225 at 39.5 + (0.55 − 0.5225)/(0.11) = 39.75.
        assert!((f.trailing_edge_packing.unwrap() - 39.75).abs() < 1e-12);
    }

    #[test]
    fn particle_band_with_known_edges() {
        // Grains on a hex lattice from 100a to 200a; v_r = V0 for R < 130a,
        // linear ramp to 0 at 160a: the particle-level pipeline must find the
        // ramp's 0.9/0.1 crossings (133a, 157a) to within the bin width.
        let a = 50e-6;
        let (pos, radii) = hex_ring(DVec2::ZERO, 100.0 * a, 200.0 * a, a, 22e-6);
        let vel: Vec<DVec2> = pos
            .iter()
            .map(|p| {
                let rr = p.length() / a;
                let s = ((160.0 - rr) / 30.0).clamp(0.0, 1.0);
                p.normalize() * 20.0 * s
            })
            .collect();
        let bins = RadialBins::new(100.0 * a, 2.0 * a, 50).unwrap();
        let prof = radial_profile(DVec2::ZERO, &pos, &radii, &vel, &bins).unwrap();
        let f = jamming_front(&prof, &FrontThresholds::default())
            .unwrap()
            .unwrap();
        // One 2a bin: where grains sample the ramp the coarse profile is exact to ~a bin.
        assert!(
            (f.trailing_edge / a - 133.0).abs() < 2.0,
            "{}",
            f.trailing_edge / a
        );
        assert!(
            (f.leading_edge / a - 157.0).abs() < 2.0,
            "{}",
            f.leading_edge / a
        );
    }

    #[test]
    fn no_motion_gives_none_and_bad_thresholds_error() {
        let bins = RadialBins::new(0.0, 1.0, 4).unwrap();
        let prof = RadialProfile {
            bins,
            r: bins.centres(),
            area_fraction: vec![0.5; 4],
            slab_fraction: vec![0.3; 4],
            sphere_volume_per_area: vec![0.0; 4],
            radial_velocity: vec![0.0; 4],
        };
        assert_eq!(
            jamming_front(&prof, &FrontThresholds::default()).unwrap(),
            None
        );
        let bad = FrontThresholds {
            leading_velocity_fraction: 0.95,
            ..Default::default()
        };
        let e = jamming_front(&prof, &bad).unwrap_err().to_string();
        assert!(e.contains("leading_velocity_fraction"), "{e}");
    }

    #[test]
    fn arrival_is_the_interpolated_crossing_of_the_limit() {
        let t = [0.0, 0.5, 1.0, 1.5, 2.0];
        let r = [f64::NAN, 14.0, 15.0, 17.0, 17.0];
        // 16 between 15 (τ 1) and 17 (τ 1.5): τ 1.25, exactly.
        assert_eq!(front_arrival(&t, &r, 16.0), Some(1.25));
        assert_eq!(front_arrival(&t, &r, 17.5), None);
        // Already there at the first front: that sample's time.
        assert_eq!(front_arrival(&t, &r, 13.0), Some(0.5));
    }
}
