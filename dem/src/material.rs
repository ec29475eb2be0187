//! Materials (paper Table 2) and per-pair contact properties.
//!
//! Pair properties are precomputed once per material pair so that the contact
//! kernel only multiplies by the overlap-dependent factors.

use crate::Error;

/// Elastic and contact constants of one material.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Material {
    /// Density ρ (kg/m³).
    pub density: f64,
    /// Young's modulus Y (Pa).
    pub young: f64,
    /// Poisson ratio ν (dimensionless, −1 < ν < 0.5).
    pub poisson: f64,
    /// Coefficient of restitution e (dimensionless, 0 < e ≤ 1).
    pub restitution: f64,
    /// Sliding friction coefficient μ (dimensionless, μ ≥ 0).
    pub friction: f64,
    /// True for wall materials: in a particle–wall pair the wall's `restitution`
    /// and `friction` are used (paper Table 2 lists them "of walls").
    pub is_wall: bool,
}

impl Material {
    /// Quartz sand particles of paper Table 2: ρ 2700 kg/m³, Y 71.9 GPa, ν 0.3, e 0.7, μ 0.7.
    pub const fn quartz() -> Self {
        Material {
            density: 2700.0,
            young: 71.9e9,
            poisson: 0.3,
            restitution: 0.7,
            friction: 0.7,
            is_wall: false,
        }
    }

    /// Steel walls of paper Table 2: ρ 7800 kg/m³, Y 200 GPa, ν 0.27, e 0.9, μ 0.3.
    pub const fn steel_wall() -> Self {
        Material {
            density: 7800.0,
            young: 200e9,
            poisson: 0.27,
            restitution: 0.9,
            friction: 0.3,
            is_wall: true,
        }
    }

    /// Shear modulus G = Y / (2(1+ν)) (Pa).
    pub fn shear_modulus(&self) -> f64 {
        self.young / (2.0 * (1.0 + self.poisson))
    }

    /// Check every constant; the error names the field and its allowed range.
    pub fn validate(&self, what: &str) -> Result<(), Error> {
        let chk = |ok: bool, key: &str, range: &str, v: f64| {
            if ok {
                Ok(())
            } else {
                Err(Error::Invalid(format!(
                    "{what}.{key} = {v} is out of range: must be {range}"
                )))
            }
        };
        chk(
            self.density.is_finite() && self.density > 0.0,
            "density",
            "finite and > 0 kg/m^3",
            self.density,
        )?;
        chk(
            self.young.is_finite() && self.young > 0.0,
            "young",
            "finite and > 0 Pa",
            self.young,
        )?;
        chk(
            self.poisson > -1.0 && self.poisson < 0.5,
            "poisson",
            "in (-1, 0.5)",
            self.poisson,
        )?;
        chk(
            self.restitution > 0.0 && self.restitution <= 1.0,
            "restitution",
            "in (0, 1]",
            self.restitution,
        )?;
        chk(
            self.friction.is_finite() && self.friction >= 0.0,
            "friction",
            "finite and >= 0",
            self.friction,
        )?;
        Ok(())
    }
}

/// Damping ratio factor β = ln e / √(ln²e + π²) (dimensionless, ≤ 0).
pub fn beta_from_restitution(e: f64) -> f64 {
    let l = e.ln();
    l / (l * l + std::f64::consts::PI * std::f64::consts::PI).sqrt()
}

/// Precomputed constants of one material pair (docs/model.md §Contact law).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairProps {
    /// Effective Young's modulus Y*, 1/Y* = (1−ν_i²)/Y_i + (1−ν_j²)/Y_j (Pa).
    pub young_eff: f64,
    /// Effective shear modulus G*, 1/G* = 2(2−ν_i)(1+ν_i)/Y_i + 2(2−ν_j)(1+ν_j)/Y_j (Pa).
    pub shear_eff: f64,
    /// Pair restitution e (dimensionless).
    pub restitution: f64,
    /// Pair friction μ (dimensionless).
    pub friction: f64,
    /// −2√(5/6) β ≥ 0: γ = damping_factor · √(S m*) (dimensionless).
    pub damping_factor: f64,
    /// √(8G*/(2Y*)) = γ_t/γ_n when S_t = 8G*√(R*δ) (dimensionless), precomputed
    /// so that the kernel takes one square root for both dampings.
    pub damping_ratio_8g: f64,
    /// √(2G*/(2Y*)) = γ_t/γ_n for the paper-printed S_t = 2G*√(R*δ).
    pub damping_ratio_2g: f64,
    /// μ Y*/(6 G*) (dimensionless): the sliding tangential displacement per unit
    /// overlap, |δ_t| = μ k_n δ_n / k_t = μ (4/3) Y* δ_n / (8 G*), precomputed so
    /// that the kernel rescales δ_t on sliding without a division.
    pub slip_per_overlap: f64,
}

impl PairProps {
    /// Pair constants from two materials and the pair's e and μ.
    pub fn new(a: &Material, b: &Material, restitution: f64, friction: f64) -> Self {
        let young_eff = 1.0
            / ((1.0 - a.poisson * a.poisson) / a.young + (1.0 - b.poisson * b.poisson) / b.young);
        let shear_eff = 1.0
            / (2.0 * (2.0 - a.poisson) * (1.0 + a.poisson) / a.young
                + 2.0 * (2.0 - b.poisson) * (1.0 + b.poisson) / b.young);
        let beta = beta_from_restitution(restitution);
        PairProps {
            young_eff,
            shear_eff,
            restitution,
            friction,
            damping_factor: -2.0 * (5.0f64 / 6.0).sqrt() * beta,
            damping_ratio_8g: (8.0 * shear_eff / (2.0 * young_eff)).sqrt(),
            damping_ratio_2g: (2.0 * shear_eff / (2.0 * young_eff)).sqrt(),
            slip_per_overlap: friction * young_eff / (6.0 * shear_eff),
        }
    }
}

/// Symmetric table of [`PairProps`] over all materials (particles and walls).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct PairTable {
    n: usize,
    props: Vec<PairProps>,
}

impl PairTable {
    /// Build with the default mixing rule: a particle–wall pair uses the wall's e and
    /// μ (Table 2 lists them for walls); two particle materials use the mean.
    pub fn new(materials: &[Material]) -> Self {
        let n = materials.len();
        let mut props = Vec::with_capacity(n * n);
        for a in materials {
            for b in materials {
                let (e, mu) = match (a.is_wall, b.is_wall) {
                    (true, false) => (a.restitution, a.friction),
                    (false, true) => (b.restitution, b.friction),
                    _ => (
                        0.5 * (a.restitution + b.restitution),
                        0.5 * (a.friction + b.friction),
                    ),
                };
                props.push(PairProps::new(a, b, e, mu));
            }
        }
        PairTable { n, props }
    }

    /// Override e and μ of one pair (both orders).
    pub fn set_pair(
        &mut self,
        materials: &[Material],
        i: usize,
        j: usize,
        restitution: f64,
        friction: f64,
    ) {
        let p = PairProps::new(&materials[i], &materials[j], restitution, friction);
        self.props[i * self.n + j] = p;
        self.props[j * self.n + i] = p;
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True when there are no materials.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Properties of pair (i, j).
    #[inline(always)]
    pub fn get(&self, i: usize, j: usize) -> &PairProps {
        &self.props[i * self.n + j]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quartz_pair_constants() {
        let q = Material::quartz();
        let p = PairProps::new(&q, &q, 0.7, 0.7);
        // Identical materials: Y* = Y / (2(1−ν²)), G* = Y / (4(2−ν)(1+ν)).
        let y = 71.9e9 / (2.0 * (1.0 - 0.09));
        let g = 71.9e9 / (4.0 * 1.7 * 1.3);
        // Closed forms for equal materials: round-off (here and below).
        assert!((p.young_eff / y - 1.0).abs() < 1e-14);
        assert!((p.shear_eff / g - 1.0).abs() < 1e-14);
        // 8G*/(2Y*) = 2(1−ν)/(2−ν): Mindlin's tangential/normal stiffness ratio.
        let ratio = 8.0 * p.shear_eff / (2.0 * p.young_eff);
        assert!((ratio - 2.0 * 0.7 / 1.7).abs() < 1e-14);
        assert!(beta_from_restitution(1.0) == 0.0);
        assert!(p.damping_factor > 0.0);
    }

    #[test]
    fn wall_pair_uses_wall_e_and_mu() {
        let m = [Material::quartz(), Material::steel_wall()];
        let t = PairTable::new(&m);
        assert_eq!(t.get(0, 1).restitution, 0.9);
        assert_eq!(t.get(1, 0).friction, 0.3);
        assert_eq!(t.get(0, 0).restitution, 0.7);
    }

    #[test]
    fn validation_names_key() {
        let mut q = Material::quartz();
        q.poisson = 0.5;
        let e = q.validate("particle").unwrap_err().to_string();
        assert!(
            e.contains("particle.poisson") && e.contains("(-1, 0.5)"),
            "{e}"
        );
    }
}
