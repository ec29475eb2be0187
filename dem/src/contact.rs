//! Contact laws. The hot loop is generic over [`ContactLaw`] (static dispatch).
//!
//! Sign conventions for a contact between body i and body j (or a wall):
//! `n` is the unit vector from i's centre towards j's, `t = ẑ × n`. The relative
//! velocity of j's contact point with respect to i's, `Δv = v_j − v_i − (ω_i l_i + ω_j l_j) t`,
//! has normal part `v_n = Δv·n` (< 0 approaching) and tangential part `v_t = Δv·t`.
//! The force on i is `−f_n n + f_t t`, on j the opposite; torques about +z are
//! `l_i f_t` on i and `l_j f_t` on j with lever arms `l = r − δ_n/2` (to the middle
//! of the overlap, so that l_i + l_j = |x_j − x_i|, which conserves angular
//! momentum); `Δv` uses the same arms by default ([`SlipArm`]). The bodies lose
//! power `f_n δ̇ + f_t v_t` (with `SlipArm::Radius`, `v_t` is not the slip of the
//! torques' arms; the energy account books the work of the forces on the bodies,
//! so its budget closes either way).
//!
//! Two conventions differ between DEM codes and are switchable, so that a run
//! can be compared with a peer code term for term: the lever arm in
//! `Δv` ([`SlipArm`]) and the normal force that bounds the tangential one
//! ([`CoulombCap`]). With both set as LAMMPS's `pair_style granular`
//! (hertz/material, mindlin, coeff_restitution) sets them, `shockjet bench dem`
//! reproduces LAMMPS on the bench ring (`cases/peer/lammps`).

use crate::lanes::{F2, M2};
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

/// Lever arm of the spins in the tangential slip velocity of a contact,
/// `v_t = Δv·t − (ω_i a_i + ω_j a_j)`. The torques keep `l = r − δ_n/2` either way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum SlipArm {
    /// `a = r − δ_n/2`, the torque's arm: the slip of the contact point in the
    /// middle of the overlap (default).
    #[default]
    ContactPoint,
    /// `a = r`, the radius, as LAMMPS `pair_style granular` and LIGGGHTS take it.
    Radius,
}

impl SlipArm {
    /// The share of the overlap taken off the radius in `a` (0.5 or 0).
    #[inline(always)]
    pub fn overlap_share(self) -> f64 {
        match self {
            SlipArm::ContactPoint => 0.5,
            SlipArm::Radius => 0.0,
        }
    }
}

/// The normal force that bounds the tangential force, `|f_t| ≤ μ |·|`, and what a
/// sliding contact keeps as its tangential displacement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum CoulombCap {
    /// `μ |k_n δ_n|`, the elastic part (the paper's Eq. A.2, default; docs/model.md
    /// §Coulomb cap). On sliding δ_t is
    /// rescaled so that `k_t |δ_t|` equals the cap, and the tangential force has
    /// no damping part.
    #[default]
    ElasticNormal,
    /// `μ |f_n|`, the whole normal force with its damping, as LAMMPS `pair_style
    /// granular` (mindlin) bounds it. On sliding δ_t is rescaled so that the
    /// whole tangential force, `k_t δ_t + γ_t v_t`, equals the cap. Where the
    /// damping part alone exceeds the cap, δ_t then points against the slip (as
    /// in LAMMPS), and the friction term of the energy account can fall within a
    /// step. LAMMPS sets the force to zero where such a contact has no history
    /// yet (a contact already overlapping at a set-up); shockjet caps it. The
    /// general contact loop reads this choice per contact (2 % slower on the
    /// soft bench than the default's expanded loop).
    TotalNormal,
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
    /// Its damping part γ_t v_t (N); 0 while sliding under the elastic cap
    /// ([`CoulombCap::ElasticNormal`]), kept under [`CoulombCap::TotalNormal`].
    pub tangential_damping: f64,
    /// Elastic energy stored in the normal spring, (8/15) Y* √R* δ^(5/2) (J).
    pub energy_normal: f64,
    /// Elastic energy stored in the tangential spring, ½ k_t δ_t² (J).
    pub energy_tangential: f64,
    /// True when the Coulomb cap is active.
    pub sliding: bool,
}

/// Two [`ContactInput`]s, one per lane.
#[derive(Debug, Clone, Copy)]
pub struct ContactInputX2 {
    /// Overlap δ_n (m).
    pub overlap: F2,
    /// Effective radius R* (m).
    pub r_eff: F2,
    /// Effective mass m* (kg).
    pub m_eff: F2,
    /// Normal relative velocity v_n (m/s).
    pub v_n: F2,
    /// Tangential relative velocity v_t (m/s).
    pub v_t: F2,
    /// Time increment of the tangential displacement (s), shared.
    pub dt_history: f64,
}

impl ContactInputX2 {
    /// Lane `k` (0 or 1) as a [`ContactInput`].
    pub fn lane(&self, k: usize) -> ContactInput {
        ContactInput {
            overlap: self.overlap.lanes()[k],
            r_eff: self.r_eff.lanes()[k],
            m_eff: self.m_eff.lanes()[k],
            v_n: self.v_n.lanes()[k],
            v_t: self.v_t.lanes()[k],
            dt_history: self.dt_history,
        }
    }
}

/// Two [`ContactOutput`]s, one per lane.
#[derive(Debug, Clone, Copy)]
pub struct ContactOutputX2 {
    /// Total normal force f_n (N).
    pub normal: F2,
    /// Elastic normal part k_n δ_n (N).
    pub normal_elastic: F2,
    /// Normal damping part (N) as applied.
    pub normal_damping: F2,
    /// Tangential force f_t (N).
    pub tangential: F2,
    /// Its damping part (N); see [`ContactOutput::tangential_damping`].
    pub tangential_damping: F2,
    /// Elastic energy of the normal spring (J).
    pub energy_normal: F2,
    /// Elastic energy of the tangential spring (J).
    pub energy_tangential: F2,
}

impl ContactOutputX2 {
    /// Lane `k` (0 or 1) as a [`ContactOutput`] (`sliding` is not kept in lanes:
    /// false).
    pub fn lane(&self, k: usize) -> ContactOutput {
        ContactOutput {
            normal: self.normal.lanes()[k],
            normal_elastic: self.normal_elastic.lanes()[k],
            normal_damping: self.normal_damping.lanes()[k],
            tangential: self.tangential.lanes()[k],
            tangential_damping: self.tangential_damping.lanes()[k],
            energy_normal: self.energy_normal.lanes()[k],
            energy_tangential: self.energy_tangential.lanes()[k],
            sliding: false,
        }
    }

    /// Two outputs side by side.
    pub fn from_lanes(a: &ContactOutput, b: &ContactOutput) -> Self {
        let f = |x: fn(&ContactOutput) -> f64| F2::new(x(a), x(b));
        ContactOutputX2 {
            normal: f(|o| o.normal),
            normal_elastic: f(|o| o.normal_elastic),
            normal_damping: f(|o| o.normal_damping),
            tangential: f(|o| o.tangential),
            tangential_damping: f(|o| o.tangential_damping),
            energy_normal: f(|o| o.energy_normal),
            energy_tangential: f(|o| o.energy_tangential),
        }
    }
}

/// A normal + tangential contact force model with one scalar of history.
pub trait ContactLaw: Sync + Send + Clone {
    /// Forces for one contact; updates the tangential displacement `history` (m)
    /// by `v_t · dt_history` and applies the friction cap.
    fn force(&self, pair: &PairProps, c: &ContactInput, history: &mut f64) -> ContactOutput;

    /// The share of the overlap taken off each radius in the spins' lever arm of
    /// the slip velocity `v_t` ([`SlipArm`]): 0.5 (the contact point) unless the
    /// law says otherwise.
    #[inline(always)]
    fn slip_overlap_share(&self) -> f64 {
        0.5
    }

    /// True when the law has its default conventions (slip arm 0.5 and its
    /// default friction cap), so that the kernel may take its expansion for
    /// them, with [`force_x2_default`](Self::force_x2_default) and the arm
    /// known at compile time: read per contact, the conventions cost the soft
    /// bench 2 %. By default: whenever the slip arm's share is 0.5.
    #[inline(always)]
    fn default_conventions(&self) -> bool {
        self.slip_overlap_share() == 0.5
    }

    /// [`force_x2`](Self::force_x2) for a law with [`default_conventions`](Self::default_conventions):
    /// the same bits, without testing the conventions.
    #[inline(always)]
    fn force_x2_default(
        &self,
        pairs: [&PairProps; 2],
        c: &ContactInputX2,
        history: &mut F2,
    ) -> ContactOutputX2 {
        self.force_x2(pairs, c, history)
    }

    /// Two independent contacts, one per lane, with the bits of two calls to
    /// [`force`](Self::force) (the kernel relies on that). The default makes those
    /// two calls; a law written in lanes overlaps the two evaluations.
    #[inline(always)]
    fn force_x2(
        &self,
        pairs: [&PairProps; 2],
        c: &ContactInputX2,
        history: &mut F2,
    ) -> ContactOutputX2 {
        let [mut h0, mut h1] = history.lanes();
        let a = self.force(pairs[0], &c.lane(0), &mut h0);
        let b = self.force(pairs[1], &c.lane(1), &mut h1);
        *history = F2::new(h0, h1);
        ContactOutputX2::from_lanes(&a, &b)
    }
}

/// Which stiffness enters the tangential damping γ_t = −2√(5/6) β √(S_t m*).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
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
/// `f_t = k_t δ_t + γ_t v_t`, `k_t = 8G*√(R*δ)`; by default `|f_t| ≤ μ k_n δ` and
/// on sliding `δ_t` is rescaled so that `k_t |δ_t|` equals the cap (the other
/// cap, LAMMPS's, is [`CoulombCap::TotalNormal`]).
#[derive(Debug, Clone, Copy, Default, serde::Serialize, serde::Deserialize)]
pub struct HertzMindlin {
    /// Stiffness used in the tangential damping (paper vs LIGGGHTS).
    pub tangential_damping: TangentialDamping,
    /// Clamp the total normal force at zero (no attraction). Off by default: with
    /// the attractive tail the realised restitution equals e at every speed.
    pub clamp_attractive: bool,
    /// The normal force of the Coulomb cap (elastic part by default).
    pub coulomb_cap: CoulombCap,
    /// The spins' lever arm in the slip velocity (the contact point by default).
    pub slip_arm: SlipArm,
}

impl ContactLaw for HertzMindlin {
    #[inline(always)]
    fn force(&self, pair: &PairProps, c: &ContactInput, history: &mut f64) -> ContactOutput {
        match self.coulomb_cap {
            CoulombCap::ElasticNormal => self.force_one::<false>(pair, c, history),
            CoulombCap::TotalNormal => self.force_one::<true>(pair, c, history),
        }
    }

    #[inline(always)]
    fn force_x2(
        &self,
        pairs: [&PairProps; 2],
        c: &ContactInputX2,
        history: &mut F2,
    ) -> ContactOutputX2 {
        match self.coulomb_cap {
            CoulombCap::ElasticNormal => self.force_lanes::<false>(pairs, c, history),
            CoulombCap::TotalNormal => self.force_lanes::<true>(pairs, c, history),
        }
    }

    #[inline(always)]
    fn slip_overlap_share(&self) -> f64 {
        self.slip_arm.overlap_share()
    }

    #[inline(always)]
    fn default_conventions(&self) -> bool {
        self.coulomb_cap == CoulombCap::ElasticNormal && self.slip_arm == SlipArm::ContactPoint
    }

    #[inline(always)]
    fn force_x2_default(
        &self,
        pairs: [&PairProps; 2],
        c: &ContactInputX2,
        history: &mut F2,
    ) -> ContactOutputX2 {
        self.force_lanes::<false>(pairs, c, history)
    }
}

impl HertzMindlin {
    /// [`ContactLaw::force`] with the cap on the whole normal force (`TOTAL`) or
    /// on its elastic part.
    #[inline(always)]
    fn force_one<const TOTAL: bool>(
        &self,
        pair: &PairProps,
        c: &ContactInput,
        history: &mut f64,
    ) -> ContactOutput {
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
        let gamma_t = gamma_n * self.damping_ratio(pair);
        let stick_delta = *history + c.v_t * c.dt_history;
        let stick_damping = gamma_t * c.v_t;
        let trial = k_t * stick_delta + stick_damping;
        // Coulomb cap on the elastic normal part (docs/model.md §Coulomb cap; `TOTAL`: on the
        // whole normal force); on sliding δ_t is rescaled so that k_t |δ_t| equals
        // the cap: |δ_t| = μ k_n δ/k_t = `slip_per_overlap` δ (k_n/k_t = Y*/(6G*)
        // for Hertz-Mindlin, δ > 0).
        let cap = pair.friction * if TOTAL { normal } else { normal_elastic }.abs();
        let sliding = trial.abs() > cap;
        // Selects, not `if`: the compiler turns an `if` here into a branch, and
        // `sliding` is known only at the end of the contact's longest dependency
        // chain (three square roots), so each misprediction (about every other
        // contact in a colliding packing) discards that much work.
        // With the whole normal force as the cap, the whole tangential force
        // equals it on sliding: k_t δ_t = ±cap − γ_t v_t.
        let slid_delta = if TOTAL {
            (cap.copysign(trial) - stick_damping) / k_t
        } else {
            (pair.slip_per_overlap * c.overlap).copysign(trial)
        };
        let [tangential, delta_t] = select_gt(
            trial.abs(),
            cap,
            [cap.copysign(trial), slid_delta],
            [trial, stick_delta],
        );
        let tangential_damping = if sliding && !TOTAL {
            0.0
        } else {
            stick_damping
        };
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

impl HertzMindlin {
    /// γ_t/γ_n of a pair for this law's tangential damping.
    #[inline(always)]
    fn damping_ratio(&self, pair: &PairProps) -> f64 {
        match self.tangential_damping {
            TangentialDamping::Liggghts8G => pair.damping_ratio_8g,
            TangentialDamping::Paper2G => pair.damping_ratio_2g,
        }
    }
}

impl HertzMindlin {
    /// [`ContactLaw::force_x2`] in lanes: [`ContactLaw::force`]'s arithmetic, term
    /// for term in the same order (the lanes give the same bits; tested).
    #[inline(always)]
    fn force_lanes<const TOTAL: bool>(
        &self,
        pairs: [&PairProps; 2],
        c: &ContactInputX2,
        history: &mut F2,
    ) -> ContactOutputX2 {
        let [p, q] = pairs;
        let pp = |x: fn(&PairProps) -> f64| F2::new(x(p), x(q));
        let root = (c.r_eff * c.overlap).sqrt();
        let young = pp(|x| x.young_eff);
        let k_n = F2::splat(4.0 / 3.0) * young * root;
        let s_n = F2::splat(2.0) * young * root;
        let gamma_n = pp(|x| x.damping_factor) * (s_n * c.m_eff).sqrt();
        let normal_elastic = k_n * c.overlap;
        let damping = -gamma_n * c.v_n;
        let clamp =
            M2::splat(self.clamp_attractive).and((normal_elastic + damping).lt(F2::splat(0.0)));
        let normal = clamp.select(F2::splat(0.0), normal_elastic + damping);
        let normal_damping = clamp.select(-normal_elastic, damping);
        let k_t = F2::splat(8.0) * pp(|x| x.shear_eff) * root;
        let gamma_t = gamma_n * F2::new(self.damping_ratio(p), self.damping_ratio(q));
        let stick_delta = *history + c.v_t * F2::splat(c.dt_history);
        let stick_damping = gamma_t * c.v_t;
        let trial = k_t * stick_delta + stick_damping;
        let cap = pp(|x| x.friction) * if TOTAL { normal } else { normal_elastic }.abs();
        let sliding = trial.abs().gt(cap);
        let slid_delta = if TOTAL {
            (cap.copysign(trial) - stick_damping) / k_t
        } else {
            (pp(|x| x.slip_per_overlap) * c.overlap).copysign(trial)
        };
        let tangential = sliding.select(cap.copysign(trial), trial);
        let delta_t = sliding.select(slid_delta, stick_delta);
        let tangential_damping = if TOTAL {
            stick_damping
        } else {
            sliding.select(F2::splat(0.0), stick_damping)
        };
        *history = delta_t;
        ContactOutputX2 {
            normal,
            normal_elastic,
            normal_damping,
            tangential,
            tangential_damping,
            energy_normal: F2::splat(0.4) * normal_elastic * c.overlap,
            energy_tangential: F2::splat(0.5) * k_t * delta_t * delta_t,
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
        // The closed form, evaluated in another order: round-off.
        assert!((o.normal / want - 1.0).abs() < 1e-14);
        let e = 8.0 / 15.0 * p.young_eff * 12.5e-6f64.sqrt() * d.powf(2.5);
        // (8/15)Y*√R δ^(5/2) = (2/5) F δ: round-off.
        assert!((o.energy_normal / e - 1.0).abs() < 1e-14);
    }

    /// The two-lane law gives the bits of two scalar calls: sticking and sliding,
    /// approaching and separating (attractive tail), both tangential dampings,
    /// with and without the clamp, two different pairs side by side.
    #[test]
    fn two_lane_law_is_the_scalar_law_bit_for_bit() {
        let q = Material::quartz();
        let soft = Material {
            young: 71.9e6,
            ..Material::quartz()
        };
        let pairs = [
            PairProps::new(&q, &q, 0.7, 0.7),
            PairProps::new(&soft, &q, 0.3, 0.2),
        ];
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut slid = [0usize; 2];
        for law in [
            HertzMindlin::default(),
            HertzMindlin {
                tangential_damping: TangentialDamping::Paper2G,
                clamp_attractive: true,
                ..HertzMindlin::default()
            },
            HertzMindlin {
                coulomb_cap: CoulombCap::TotalNormal,
                slip_arm: SlipArm::Radius,
                ..HertzMindlin::default()
            },
        ] {
            for _ in 0..2000 {
                let mut draw = || {
                    let c = ContactInput {
                        overlap: 1e-9 * (0.01 + uniform()) * 100.0,
                        r_eff: 5e-6 + 20e-6 * uniform(),
                        m_eff: 1e-11 + 1e-10 * uniform(),
                        v_n: 4.0 * (uniform() - 0.5),
                        v_t: 4.0 * (uniform() - 0.5),
                        dt_history: 6.7e-9,
                    };
                    let h = 2e-8 * (uniform() - 0.5);
                    (c, h)
                };
                let ((a, ha), (b, hb)) = (draw(), draw());
                let (mut sa, mut sb) = (ha, hb);
                let oa = law.force(&pairs[0], &a, &mut sa);
                let ob = law.force(&pairs[1], &b, &mut sb);
                let x2 = ContactInputX2 {
                    overlap: F2::new(a.overlap, b.overlap),
                    r_eff: F2::new(a.r_eff, b.r_eff),
                    m_eff: F2::new(a.m_eff, b.m_eff),
                    v_n: F2::new(a.v_n, b.v_n),
                    v_t: F2::new(a.v_t, b.v_t),
                    dt_history: a.dt_history,
                };
                let mut h2 = F2::new(ha, hb);
                let o2 = law.force_x2([&pairs[0], &pairs[1]], &x2, &mut h2);
                let want = ContactOutputX2::from_lanes(&oa, &ob);
                let bits = |x: F2| x.lanes().map(f64::to_bits);
                for (got, want) in [
                    (o2.normal, want.normal),
                    (o2.normal_elastic, want.normal_elastic),
                    (o2.normal_damping, want.normal_damping),
                    (o2.tangential, want.tangential),
                    (o2.tangential_damping, want.tangential_damping),
                    (o2.energy_normal, want.energy_normal),
                    (o2.energy_tangential, want.energy_tangential),
                    (h2, F2::new(sa, sb)),
                ] {
                    assert_eq!(bits(got), bits(want));
                }
                slid[0] += oa.sliding as usize;
                slid[1] += (!oa.sliding) as usize;
            }
        }
        // Both branches of the friction cap were exercised.
        assert!(slid[0] > 100 && slid[1] > 100, "{slid:?}");
    }

    #[test]
    fn sliding_rescales_history_to_cap() {
        let q = Material::quartz();
        let p = PairProps::new(&q, &q, 0.7, 0.5);
        let mut h = 0.0;
        let d = 1e-8;
        let o = HertzMindlin::default().force(&p, &input(d, 0.0, -5.0, 1e-6), &mut h);
        assert!(o.sliding);
        // Sliding: |f_t| = μ k_n δ exactly, round-off only.
        assert!((o.tangential + 0.5 * o.normal_elastic).abs() < 1e-12 * o.normal_elastic);
        let k_t = 8.0 * p.shear_eff * (12.5e-6 * d).sqrt();
        // The rescaled spring holds the cap: round-off.
        assert!((k_t * h.abs() / (0.5 * o.normal_elastic) - 1.0).abs() < 1e-12);
        assert!(h < 0.0);
    }

    /// With the whole normal force as the cap (LAMMPS), a sliding contact's
    /// tangential force is μ|f_n|, damping included, and its new displacement
    /// gives that force back: k_t δ_t + γ_t v_t = f_t. The elastic cap bounds
    /// k_t δ_t alone by μ k_n δ and leaves no damping part.
    #[test]
    fn total_normal_cap_bounds_the_whole_tangential_force() {
        let q = Material::quartz();
        let p = PairProps::new(&q, &q, 0.7, 0.7);
        let total = HertzMindlin {
            coulomb_cap: CoulombCap::TotalNormal,
            ..Default::default()
        };
        // Approaching fast (damping adds to the normal force) and sliding.
        let c = input(1e-8, -2.0, 3.0, 1e-8);
        let mut h = 0.0;
        let o = total.force(&p, &c, &mut h);
        assert!(o.sliding);
        assert!(o.normal > o.normal_elastic);
        // The cap itself: round-off.
        assert!((o.tangential.abs() / (0.7 * o.normal.abs()) - 1.0).abs() < 1e-15);
        let root = (c.r_eff * c.overlap).sqrt();
        let k_t = 8.0 * p.shear_eff * root;
        // δ_t rescaled to (cap − γ_t v_t)/k_t: round-off.
        assert!(((k_t * h + o.tangential_damping) / o.tangential - 1.0).abs() < 1e-12);
        assert!(o.tangential_damping != 0.0);
        let mut h2 = 0.0;
        let e = HertzMindlin::default().force(&p, &c, &mut h2);
        assert!(e.sliding);
        // The cap itself: round-off.
        assert!((e.tangential.abs() / (0.7 * e.normal_elastic) - 1.0).abs() < 1e-15);
        // δ_t rescaled to cap/k_t: round-off.
        assert!(((k_t * h2) / e.tangential - 1.0).abs() < 1e-12);
        assert_eq!(e.tangential_damping, 0.0);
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
