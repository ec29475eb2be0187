//! Structure-of-arrays particle store.

use glam::DVec2;

use crate::{Error, Material};

/// Spheres with centres in the plane. All vectors have the same length.
///
/// Arrays may be reordered by the engine's spatial sort; `id[k]` is the original
/// index of the particle now stored at `k` (see [`ParticleSet::to_original_order`]).
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct ParticleSet {
    /// Centre position (m).
    pub position: Vec<DVec2>,
    /// Centre velocity (m/s).
    pub velocity: Vec<DVec2>,
    /// Angular velocity about the plane normal +z (rad/s).
    pub angular_velocity: Vec<f64>,
    /// Radius (m).
    pub radius: Vec<f64>,
    /// Mass of the 3D sphere, 4/3 π r³ ρ (kg).
    pub mass: Vec<f64>,
    /// Moment of inertia of the solid sphere, 2/5 m r² (kg m²).
    pub inertia: Vec<f64>,
    /// Index into the system's material list.
    pub material: Vec<u16>,
    /// Stable identity: original index at creation.
    pub id: Vec<u32>,
}

impl ParticleSet {
    /// Empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Append a sphere of `material` (index `material_index`) with 3D mass and inertia.
    /// Its id is its index at insertion.
    pub fn push(
        &mut self,
        position: DVec2,
        velocity: DVec2,
        radius: f64,
        material: &Material,
        material_index: u16,
    ) {
        let mass = sphere_volume(radius) * material.density;
        self.id.push(self.position.len() as u32);
        self.position.push(position);
        self.velocity.push(velocity);
        self.angular_velocity.push(0.0);
        self.radius.push(radius);
        self.mass.push(mass);
        self.inertia.push(0.4 * mass * radius * radius);
        self.material.push(material_index);
    }

    /// Build from positions and radii (all one material), zero velocity.
    pub fn from_positions(positions: &[DVec2], radii: &[f64], material: &Material) -> Self {
        let mut p = ParticleSet::new();
        for (x, r) in positions.iter().zip(radii) {
            p.push(*x, DVec2::ZERO, *r, material, 0);
        }
        p
    }

    /// Check lengths, finiteness, positive radius/mass/inertia and ids forming a permutation.
    pub fn validate(&self, n_materials: usize) -> Result<(), Error> {
        let n = self.len();
        let lens = [
            self.velocity.len(),
            self.angular_velocity.len(),
            self.radius.len(),
            self.mass.len(),
            self.inertia.len(),
            self.material.len(),
            self.id.len(),
        ];
        if lens.iter().any(|&l| l != n) {
            return Err(Error::Invalid(format!(
                "particle arrays have different lengths: position {n}, others {lens:?}"
            )));
        }
        if n > u32::MAX as usize / 2 {
            return Err(Error::Invalid(format!(
                "particle count {n} exceeds the supported maximum {}",
                u32::MAX / 2
            )));
        }
        for i in 0..n {
            let bad = |what: &str| {
                Err(Error::Invalid(format!(
                    "particle {i} (id {}): {what}",
                    self.id[i]
                )))
            };
            if !(self.position[i].is_finite() && self.velocity[i].is_finite()) {
                return bad("position and velocity must be finite");
            }
            if !self.angular_velocity[i].is_finite() {
                return bad("angular velocity must be finite");
            }
            if !(self.radius[i].is_finite() && self.radius[i] > 0.0) {
                return bad("radius must be finite and > 0 m");
            }
            let positive = |v: f64| v.is_finite() && v > 0.0;
            if !positive(self.mass[i]) || !positive(self.inertia[i]) {
                return bad("mass and inertia must be finite and > 0");
            }
            if self.material[i] as usize >= n_materials {
                return bad(&format!(
                    "material index {} must be < {n_materials}",
                    self.material[i]
                ));
            }
        }
        let mut seen = vec![false; n];
        for &k in &self.id {
            let k = k as usize;
            if k >= n || seen[k] {
                return Err(Error::Invalid(format!(
                    "particle ids must be a permutation of 0..{n}; id {k} repeats or is out of range"
                )));
            }
            seen[k] = true;
        }
        Ok(())
    }

    /// Reorder every array: new slot k takes old slot `perm[k]`.
    pub fn permute(&mut self, perm: &[u32]) {
        fn apply<T: Copy>(v: &mut Vec<T>, perm: &[u32]) {
            let out: Vec<T> = perm.iter().map(|&p| v[p as usize]).collect();
            *v = out;
        }
        apply(&mut self.position, perm);
        apply(&mut self.velocity, perm);
        apply(&mut self.angular_velocity, perm);
        apply(&mut self.radius, perm);
        apply(&mut self.mass, perm);
        apply(&mut self.inertia, perm);
        apply(&mut self.material, perm);
        apply(&mut self.id, perm);
    }

    /// A copy of `values` (one per stored slot) rearranged into original (id) order.
    pub fn to_original_order<T: Copy + Default>(&self, values: &[T]) -> Vec<T> {
        let mut out = vec![T::default(); values.len()];
        for (k, &id) in self.id.iter().enumerate() {
            out[id as usize] = values[k];
        }
        out
    }

    /// Slot currently holding original particle `id` (O(n) search-free inverse map).
    pub fn slots_by_id(&self) -> Vec<u32> {
        let mut slot = vec![0u32; self.len()];
        for (k, &id) in self.id.iter().enumerate() {
            slot[id as usize] = k as u32;
        }
        slot
    }
}

/// Volume of a spherical grain of radius `radius` (m): `4/3 π r³` (m³). The
/// one copy of the formula: the grains' mass here, their solid volume in the
/// gas coupling.
#[inline]
pub fn sphere_volume(radius: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * radius * radius * radius
}
