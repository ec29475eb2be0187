//! Diagnostics of the paper (Xue et al. 2018) on plain data; their definitions,
//! with the thresholds and defaults a run uses, are in docs/diagnostics.md.
//!
//! Every function takes plain arrays — particle positions (m), velocities
//! (m/s), radii (m) as `&[DVec2]`/`&[f64]`, the ring centre (m), contact
//! lists `(i, j, f_n)` (N) — so the diagnostics depend on no engine type and
//! can be run on any snapshot. Each pass over particles is O(n) with binning
//! and runs in fixed-size chunks combined in fixed order, so results are
//! bitwise identical for any rayon thread count.
//!
//! | module | quantity | paper |
//! |---|---|---|
//! | [`radial`] | φ_area(R), φ_slab(R) = (2/3)φ_area, V_r(R); φ/φ*, V/V_max | Fig. 5a |
//! | [`fronts`] | jamming-front trailing/leading edges R_TJ, R_LJ | Fig. 5 |
//! | [`inner_surface`] | R_in(θ), R̄_in, ΔR̂_in(θ); `delta_r_in.csv` | Fig. 10 |
//! | [`kink`] | kink (unjamming onset) time of R_in, R_TJ, R_LJ histories | Fig. 5b |
//! | [`kink_test`] | the kink's window (before the front's arrival) and F-test | Fig. 5b |
//! | [`plateau`] | saturated plateau of a history (the jammed band's φ*) | Fig. 5a |
//! | [`stats`] | ln Γ, incomplete beta, F-distribution tail | — |
//! | [`azimuthal`] | V_r(θ), V_t(θ), ΔV̂_r(θ) in a band | Figs. 6a, 9b |
//! | [`correlation`] | zero-shift χ(τ1, τ2); Table-1 matrix | Eq. 2, Fig. 6b–c, Table 1 |
//! | [`contacts`] | contacts per area / per particle, strong-chain deflection δ | Figs. 7b, 8 |
//! | [`jets`] | N_jet (peaks), dominant mode, w_jet; Eq. 3–5 prediction | Figs. 10–12, Eqs. 3–5 |
//! | [`growth`] | jet length histories, mean/max growth rates | Fig. 4 |
//!
//! Errors are [`crate::Error::Invalid`] with a message naming the argument
//! and its allowed range.

pub mod azimuthal;
pub mod contacts;
pub mod correlation;
pub mod curtain;
pub mod fronts;
pub mod geometry;
pub mod growth;
pub mod inner_surface;
pub mod jets;
pub mod kink;
pub mod kink_test;
pub mod plateau;
pub mod radial;
pub mod stats;

pub use azimuthal::{azimuthal_velocity, AzimuthalVelocity, RadialBand};
pub use contacts::{
    contact_azimuthal_profile, contact_radial_profile, deflection_angle, Contact,
    ContactAzimuthalProfile, ContactRadialProfile,
};
pub use correlation::{correlation_matrix, shifted_correlation, zero_shift_correlation};
pub use fronts::{front_arrival, jamming_front, FrontThresholds, JammingFront};
pub use growth::{growth_rates, track_jets, GrowthRates, JetHistory};
pub use inner_surface::{
    inner_surface, inner_surface_vented, read_delta_r_in_csv, write_delta_r_in_csv, InnerSurface,
};
pub use jets::{count_jets, jet_spacing, JetCount, JetSpacing, JetSpacingModel, PeakCriteria};
pub use kink::{fit_common_kink, fit_kink, CommonKinkFit, KinkFit};
pub use kink_test::{
    test_common_kink, windowed_kink, KinkTest, WindowedKink, KINK_SIGNIFICANCE_LEVEL,
};
pub use plateau::{saturated_plateau, Plateau};
pub use radial::{radial_profile, RadialBins, RadialProfile};

/// Scaled time τ = t/t* with t* = w/D (paper §3): `t` (s), ring width
/// `ring_width` w = (D_out − D_in)/2 (m), sound speed of the sand packing
/// `sound_speed` D (m/s). How D is set is the case file's choice (a measured
/// or estimated bulk sound speed of the packing); it is an input here.
pub fn scaled_time(t: f64, ring_width: f64, sound_speed: f64) -> crate::Result<f64> {
    if !(ring_width > 0.0 && sound_speed > 0.0 && ring_width.is_finite() && sound_speed.is_finite())
    {
        return Err(crate::Error::Invalid(format!(
            "scaled time: ring_width ({ring_width} m) and sound_speed ({sound_speed} m/s) \
             must be finite and > 0"
        )));
    }
    Ok(t * sound_speed / ring_width)
}

#[cfg(test)]
pub(crate) mod test_support {
    //! Synthetic packings and the tests' seeded generator.
    use dem::random::{Draws, RngCore};
    use glam::DVec2;

    /// The project's PCG32 ([`dem::random::pcg32`]) with the draws the tests use.
    pub struct Rng {
        pcg: dem::random::Pcg32,
        /// Second deviate of the last Box–Muller pair, not yet returned.
        spare: Option<f64>,
    }

    impl Rng {
        pub fn new(seed: u64) -> Self {
            Self {
                pcg: dem::random::pcg32(seed),
                spare: None,
            }
        }
        pub fn next_u64(&mut self) -> u64 {
            self.pcg.next_u64()
        }
        /// Uniform in (lo, hi).
        pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.pcg.uniform()
        }
        /// Standard normal deviate.
        pub fn normal(&mut self) -> f64 {
            self.spare.take().unwrap_or_else(|| {
                let (a, b) = self.pcg.normal_pair();
                self.spare = Some(b);
                a
            })
        }
    }

    /// Hexagonal lattice points of spacing `a` (m) with centre radius in
    /// [r_inner, r_outer) about `centre`, all of radius `r` (m).
    pub fn hex_ring(
        centre: DVec2,
        r_inner: f64,
        r_outer: f64,
        a: f64,
        r: f64,
    ) -> (Vec<DVec2>, Vec<f64>) {
        let row = a * 3f64.sqrt() / 2.0;
        let nj = (r_outer / row).ceil() as i64 + 1;
        let ni = (r_outer / a).ceil() as i64 + 1;
        let mut pos = Vec::new();
        for j in -nj..=nj {
            let y = j as f64 * row;
            let shift = if j.rem_euclid(2) == 1 { 0.5 * a } else { 0.0 };
            for i in -ni..=ni {
                let p = DVec2::new(i as f64 * a + shift, y);
                let d = p.length();
                if d >= r_inner && d < r_outer {
                    pos.push(centre + p);
                }
            }
        }
        let radii = vec![r; pos.len()];
        (pos, radii)
    }

    /// A ring of grains (hex lattice a = 50 µm, positions jittered by
    /// ±`jitter`·a, radii uniform in 20–25 µm) whose inner surface follows
    /// R_s(θ) = R0(1 + A cos mθ): grains are kept where |x| − r ≥ R_s(θ) and
    /// |x| < R0 + 15a. R0 = 10 mm (D̂_in = 400), A = 0.02. Returns
    /// (positions, radii, R0, A).
    pub fn lobed_ring(rng: &mut Rng, m: usize, jitter: f64) -> (Vec<DVec2>, Vec<f64>, f64, f64) {
        let a = 50e-6;
        let r0 = 10e-3;
        let amp = 0.02;
        let (lattice, _) = hex_ring(DVec2::ZERO, r0 * (1.0 - amp) - a, r0 + 15.0 * a, a, 0.0);
        let mut pos = Vec::new();
        let mut radii = Vec::new();
        for p in lattice {
            let q = p + DVec2::new(rng.uniform(-jitter, jitter), rng.uniform(-jitter, jitter)) * a;
            let r = rng.uniform(20e-6, 25e-6);
            let surface = r0 * (1.0 + amp * (m as f64 * q.to_angle()).cos());
            if q.length() - r >= surface {
                pos.push(q);
                radii.push(r);
            }
        }
        (pos, radii, r0, amp)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn scaled_time_definition() {
        // τ = t D / w: w = 20 mm, D = 200 m/s → t* = 0.1 ms.
        assert!((super::scaled_time(1e-3, 0.02, 200.0).unwrap() - 10.0).abs() < 1e-12);
        let e = super::scaled_time(1.0, 0.0, 1.0).unwrap_err().to_string();
        assert!(e.contains("ring_width"), "{e}");
    }
}
