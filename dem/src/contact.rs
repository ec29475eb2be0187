//! Contact laws. The hot loop is generic over [`ContactLaw`] (static dispatch).
//!
//! Sign conventions for a contact between body i and body j (or a wall):
//! `n` is the unit vector from i's centre towards j's, `t = ẑ × n`. The relative
//! velocity of j's contact point with respect to i's, `Δv = v_j − v_i − (ω_i l_i + ω_j l_j) t`,
//! has normal part `v_n = Δv·n` (< 0 approaching) and tangential part `v_t = Δv·t`.
//! The force on i is `−f_n n + f_t t`, on j the opposite; torques about +z are
//! `l_i f_t` on i and `l_j f_t` on j with lever arms `l = r − δ_n/2` (to the middle
//! of the overlap, so that l_i + l_j = |x_j − x_i|, which conserves angular
//! momentum); `Δv` uses the same arms. The bodies lose power `f_n δ̇ + f_t v_t`.

use crate::PairProps;

/// Kinematics of one contact, as the kernel sees it.
#[derive(Debug, Clone, Copy)]
pub struct ContactInput {
    /// Overlap δ_n = r_i + r_j − |x_j − x_i| (m), > 0 in contact.
    pub overlap: f64,
    /// Effective radius R* (m).
    pub r_eff: f64,
    /// Effective mass m* (kg).
    pub m_eff: f64,
    /// Normal relative velocity v_n (m/s), negative when approaching.
    pub v_n: f64,
    /// Tangential relative velocity v_t of the contact points (m/s).
    pub v_t: f64,
    /// Time increment used to integrate the tangential displacement (s); 0 keeps it.
    pub dt_history: f64,
}

/// Forces of one contact (scalars along n and t, see the module doc).
#[derive(Debug, Clone, Copy, Default)]
pub struct ContactOutput {
    /// Total normal force f_n (N), repulsive positive (may be < 0 without clamp).
    pub normal: f64,
    /// Elastic normal part k_n δ_n (N).
    pub normal_elastic: f64,
    /// Normal damping part −γ_n v_n (N) as applied (after any clamp).
    pub normal_damping: f64,
    /// Tangential force f_t on body i along t (N).
    pub tangential: f64,
    /// Its damping part γ_t v_t (N); 0 while sliding.
    pub tangential_damping: f64,
    /// Elastic energy stored in the normal spring, (8/15) Y* √R* δ^(5/2) (J).
    pub energy_normal: f64,
    /// Elastic energy stored in the tangential spring, ½ k_t δ_t² (J).
    pub energy_tangential: f64,
    /// True when the Coulomb cap is active.
    pub sliding: bool,
}

/// A normal + tangential contact force model with one scalar of history.
pub trait ContactLaw: Sync + Send + Clone {
    /// Forces for one contact; updates the tangential displacement `history` (m)
    /// by `v_t · dt_history` and applies the friction cap.
    fn force(&self, pair: &PairProps, c: &ContactInput, history: &mut f64) -> ContactOutput;
}

/// Which stiffness enters the tangential damping γ_t = −2√(5/6) β √(S_t m*).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TangentialDamping {
    /// S_t = 8 G* √(R* δ_n), as LIGGGHTS implements it (default).
    #[default]
    Liggghts8G,
    /// S_t = 2 G* √(R* δ_n), as printed in the paper's Eq. A.7.
    Paper2G,
}

/// `if x > y { a } else { b }` for every lane of `[a0, a1]`/`[b0, b1]`, computed
/// without a branch: a compare mask and bit operations (SSE2 on x86_64, where a
/// plain `if`, even a bit blend or `select_unpredictable`, compiles to a branch).
#[inline(always)]
fn select_gt(x: f64, y: f64, a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of the x86_64 baseline, so every x86_64 CPU has it.
        unsafe {
            let mask = _mm_cmpgt_pd(_mm_set1_pd(x), _mm_set1_pd(y));
            let (va, vb) = (_mm_set_pd(a[1], a[0]), _mm_set_pd(b[1], b[0]));
            let r = _mm_or_pd(_mm_and_pd(mask, va), _mm_andnot_pd(mask, vb));
            [_mm_cvtsd_f64(r), _mm_cvtsd_f64(_mm_unpackhi_pd(r, r))]
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        if x > y {
            a
        } else {
            b
        }
    }
}

/// Hertz-Mindlin with viscous damping and Coulomb friction (paper Appendix A):
/// `f_n = k_n δ − γ_n v_n`, `k_n = 4/3 Y*√(R*δ)`, `S_n = 2Y*√(R*δ)`;
/// `f_t = k_t δ_t + γ_t v_t`, `k_t = 8G*√(R*δ)`; `|f_t| ≤ μ k_n δ` and on sliding
/// `δ_t` is rescaled so that `k_t |δ_t|` equals the cap.
#[derive(Debug, Clone, Copy, Default)]
pub struct HertzMindlin {
    /// Stiffness used in the tangential damping (paper vs LIGGGHTS).
    pub tangential_damping: TangentialDamping,
    /// Clamp the total normal force at zero (no attraction). Off by default: with
    /// the attractive tail the realised restitution equals e at every speed.
    pub clamp_attractive: bool,
}

impl ContactLaw for HertzMindlin {
    #[inline(always)]
    fn force(&self, pair: &PairProps, c: &ContactInput, history: &mut f64) -> ContactOutput {
        let root = (c.r_eff * c.overlap).sqrt(); // √(R* δ_n) (m)
        let k_n = 4.0 / 3.0 * pair.young_eff * root;
        let s_n = 2.0 * pair.young_eff * root; // S_n (N/m)
        let gamma_n = pair.damping_factor * (s_n * c.m_eff).sqrt();
        let normal_elastic = k_n * c.overlap;
        // Written with selects, not branches: the engine evaluates contacts in
        // batches that the compiler vectorises (see `kernel`).
        let damping = -gamma_n * c.v_n;
        let clamp = self.clamp_attractive & (normal_elastic + damping < 0.0);
        let normal = if clamp { 0.0 } else { normal_elastic + damping };
        let normal_damping = if clamp { -normal_elastic } else { damping };
        // Tangential stiffness: Mindlin's 8 G* √(R*δ) (ratio 2(1−ν)/(2−ν) to S_n).
        let k_t = 8.0 * pair.shear_eff * root;
        // γ_t = −2√(5/6)β√(S_t m*) = γ_n √(S_t/S_n), the ratio precomputed per pair.
        let gamma_t = gamma_n
            * match self.tangential_damping {
                TangentialDamping::Liggghts8G => pair.damping_ratio_8g,
                TangentialDamping::Paper2G => pair.damping_ratio_2g,
            };
        let stick_delta = *history + c.v_t * c.dt_history;
        let stick_damping = gamma_t * c.v_t;
        let trial = k_t * stick_delta + stick_damping;
        // Coulomb cap on the elastic normal part (DESIGN.md §1); on sliding δ_t is
        // rescaled so that k_t |δ_t| equals the cap: |δ_t| = μ k_n δ/k_t =
        // `slip_per_overlap` δ (k_n/k_t = Y*/(6G*) for Hertz-Mindlin, δ > 0).
        let cap = pair.friction * normal_elastic.abs();
        let sliding = trial.abs() > cap;
        // Selects, not `if`: the compiler turns an `if` here into a branch, and
        // `sliding` is known only at the end of the contact's longest dependency
        // chain (three square roots), so each misprediction (about every other
        // contact in a colliding packing) discards that much work.
        let slid_delta = (pair.slip_per_overlap * c.overlap).copysign(trial);
        let [tangential, delta_t] = select_gt(
            trial.abs(),
            cap,
            [cap.copysign(trial), slid_delta],
            [trial, stick_delta],
        );
        let tangential_damping = if sliding { 0.0 } else { stick_damping };
        *history = delta_t;
        ContactOutput {
            normal,
            normal_elastic,
            normal_damping,
            tangential,
            tangential_damping,
            energy_normal: 0.4 * normal_elastic * c.overlap,
            energy_tangential: 0.5 * k_t * delta_t * delta_t,
            sliding,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Material;

    fn input(overlap: f64, v_n: f64, v_t: f64, dt: f64) -> ContactInput {
        ContactInput {
            overlap,
            r_eff: 12.5e-6,
            m_eff: 8.8e-11,
            v_n,
            v_t,
            dt_history: dt,
        }
    }

    #[test]
    fn normal_force_and_energy_are_hertz() {
        let q = Material::quartz();
        let p = PairProps::new(&q, &q, 1.0, 0.7);
        let mut h = 0.0;
        let d = 1e-8;
        let o = HertzMindlin::default().force(&p, &input(d, 0.0, 0.0, 0.0), &mut h);
        let want = 4.0 / 3.0 * p.young_eff * 12.5e-6f64.sqrt() * d.powf(1.5);
        assert!((o.normal / want - 1.0).abs() < 1e-14);
        let e = 8.0 / 15.0 * p.young_eff * 12.5e-6f64.sqrt() * d.powf(2.5);
        assert!((o.energy_normal / e - 1.0).abs() < 1e-14);
    }

    #[test]
    fn sliding_rescales_history_to_cap() {
        let q = Material::quartz();
        let p = PairProps::new(&q, &q, 0.7, 0.5);
        let mut h = 0.0;
        let d = 1e-8;
        let o = HertzMindlin::default().force(&p, &input(d, 0.0, -5.0, 1e-6), &mut h);
        assert!(o.sliding);
        assert!((o.tangential + 0.5 * o.normal_elastic).abs() < 1e-12 * o.normal_elastic);
        let k_t = 8.0 * p.shear_eff * (12.5e-6 * d).sqrt();
        assert!((k_t * h.abs() / (0.5 * o.normal_elastic) - 1.0).abs() < 1e-12);
        assert!(h < 0.0);
    }

    #[test]
    fn clamp_removes_attraction() {
        let q = Material::quartz();
        let p = PairProps::new(&q, &q, 0.3, 0.5);
        let law = HertzMindlin {
            clamp_attractive: true,
            ..Default::default()
        };
        let mut h = 0.0;
        // Fast separation at small overlap: damping exceeds the elastic force.
        let o = law.force(&p, &input(1e-12, 10.0, 0.0, 0.0), &mut h);
        assert_eq!(o.normal, 0.0);
        let o2 = HertzMindlin::default().force(&p, &input(1e-12, 10.0, 0.0, 0.0), &mut h);
        assert!(o2.normal < 0.0);
    }
}
