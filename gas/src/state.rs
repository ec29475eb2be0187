//! Cell fields in structure-of-arrays layout.

/// Conserved variables of every cell, α-weighted and per unit *cell* volume:
/// `α ρ` (kg/m³), `α ρ u` and `α ρ v` (kg/(m²·s)), `α E` (J/m³). Index
/// `j * n_r + i` as in [`crate::grid::Grid::index`].
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ConservedField {
    /// α ρ, kg/m³.
    pub mass: Vec<f64>,
    /// α ρ u (radial / x momentum), kg/(m²·s).
    pub mom_r: Vec<f64>,
    /// α ρ v (azimuthal / y momentum), kg/(m²·s).
    pub mom_t: Vec<f64>,
    /// α E (total energy), J/m³.
    pub energy: Vec<f64>,
}

impl ConservedField {
    /// All zeros, `n` cells.
    pub fn zeros(n: usize) -> Self {
        ConservedField {
            mass: vec![0.0; n],
            mom_r: vec![0.0; n],
            mom_t: vec![0.0; n],
            energy: vec![0.0; n],
        }
    }
    /// Number of cells.
    pub fn len(&self) -> usize {
        self.mass.len()
    }
    /// True when there are no cells.
    pub fn is_empty(&self) -> bool {
        self.mass.is_empty()
    }
}

/// Per-cell source terms for coupling, per unit *cell* volume and time:
/// mass kg/(m³·s), momentum N/m³ (radial/x and azimuthal/y components),
/// energy W/m³. They are added to the α-weighted conserved variables every
/// stage: `d(αU)/dt = −∇·(αF) + p∇α + S`.
pub type CellSources = ConservedField;

/// Volume integrals of the conserved variables (per unit height).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Totals {
    /// Gas mass, kg/m.
    pub mass: f64,
    /// Cartesian x momentum, kg/s (per m of height).
    pub momentum_x: f64,
    /// Cartesian y momentum, kg/s (per m of height).
    pub momentum_y: f64,
    /// Total energy, J/m.
    pub energy: f64,
}
