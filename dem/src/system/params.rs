//! The parameters of a [`super::System`], in one documented struct with its
//! range checks.

use crate::Error;

/// The storage order a spatial sort puts the particles in.
///
/// Both are equally exact; they differ in which grains share a chunk of
/// slots, hence in the order of floating-point sums (results differ in the
/// last bits, not in the physics) and in how many chunks can sleep
/// ([`DemParams::skip_resting`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum CellOrder {
    /// Cells row-major over the whole box: a chunk is a strip one or two cells
    /// high across the box. The default, which the committed results used.
    #[default]
    Rows,
    /// Cells in square tiles of [`CellOrder::TILE`] cells a side (tiles
    /// row-major, cells row-major within a tile): a chunk is a compact patch.
    /// A large ring loaded from inside then has whole chunks at rest ahead of
    /// its compaction front, where a strip across the ring always crosses the
    /// moving inner region.
    Tiles,
}

impl CellOrder {
    /// Tile side in cells: 32² cells hold about 1400 grains at the packings'
    /// area fractions, about one chunk of 1024 slots.
    pub const TILE: usize = 32;
}

/// Numerical parameters of a [`System`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DemParams {
    /// Time step (s). `None`: `dt_fraction` × the smallest particle Rayleigh time.
    pub dt: Option<f64>,
    /// Fraction of the smallest Rayleigh time used when `dt` is `None`
    /// (dimensionless, default 0.01 as in the paper).
    pub dt_fraction: f64,
    /// Verlet skin (m): pairs closer than r_i + r_j + skin are listed.
    pub skin: f64,
    /// Stiffness softening κ ≥ 1: every Young's modulus is divided by κ
    /// (dimensionless, default 1 = real stiffness).
    pub softening: f64,
    /// Keep the [`EnergyAccount`] (costs ~20 % per step). Default true.
    pub track_energy: bool,
    /// Reorder particles by cell at the first neighbour build and then every this
    /// many builds (0 = never; default 20). Measured on the 139 386-grain ring:
    /// 2.3× faster stepping for a randomly ordered input, neutral for an input
    /// already in lattice order. Storage order changes; `ParticleSet::id` keeps
    /// identities.
    pub sort_every_rebuilds: u32,
    /// The order of that sort ([`CellOrder`]; default rows). In the tiled order
    /// "every this many builds" is counted in rows searched again: a build that
    /// keeps the rows of blocks at rest counts only the rows it searched.
    pub cell_order: CellOrder,
    /// Stop with [`Error::Run`] when an overlap exceeds this fraction of R*
    /// (dimensionless, default 0.5): a sign the time step is far too large.
    pub max_overlap_ratio: f64,
    /// Skip the contact scan of a neighbour row while none of its listed pairs
    /// that were apart at the row's last scan can have closed its gap (bounded by
    /// the distance travelled since): such a row evaluates just its contacts, or
    /// nothing when it has none. Exact: results are bitwise the same with it off
    /// (tested). Default true; off only to measure what it saves.
    pub skip_separated_rows: bool,
    /// Leave *dormant* blocks of [`crate::neighbour::BLOCK`] slots alone: a
    /// block whose last drift pass found every grain at rest (velocity and spin
    /// exactly +0, position unchanged to the bit) without contacts, walls or
    /// external force, while the travel bound of its neighbours stays below the
    /// gaps of its rows: grains ahead of a compaction front. A list build keeps
    /// the rows and dormancy of blocks nothing near moved. Exact (both state
    /// buffers already hold its bits; tested against runs without it), and it
    /// costs a moving block a few comparisons, so on by default. Needs
    /// `skip_separated_rows`. (How many blocks sleep depends on how compact
    /// they are in space: see [`DemParams::cell_order`].)
    pub skip_resting: bool,
    /// Systems of at least this many grains write the next state of a pass with
    /// non-temporal stores, which skip reading each line into the cache first:
    /// for a state far beyond the last-level cache, which the next pass reads
    /// from memory anyway (default 65 536 grains, ~16 MB of state). Speed only:
    /// results are bitwise the same for any value (tested).
    pub stream_min_grains: usize,
}

impl Default for DemParams {
    fn default() -> Self {
        DemParams {
            dt: None,
            dt_fraction: 0.01,
            skin: 5e-6,
            softening: 1.0,
            track_energy: true,
            sort_every_rebuilds: 20,
            cell_order: CellOrder::Rows,
            max_overlap_ratio: 0.5,
            skip_separated_rows: true,
            skip_resting: true,
            stream_min_grains: 65536,
        }
    }
}

impl DemParams {
    /// Check every field; the message names it and the allowed range.
    pub fn validate(&self) -> Result<(), Error> {
        if let Some(dt) = self.dt {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(Error::Invalid(format!(
                    "dt = {dt} must be finite and > 0 s"
                )));
            }
        }
        if !(self.dt_fraction.is_finite() && self.dt_fraction > 0.0) {
            return Err(Error::Invalid(format!(
                "dt_fraction = {} must be finite and > 0",
                self.dt_fraction
            )));
        }
        if !(self.skin.is_finite() && self.skin > 0.0) {
            return Err(Error::Invalid(format!(
                "skin = {} must be finite and > 0 m",
                self.skin
            )));
        }
        if !(self.softening.is_finite() && self.softening >= 1.0) {
            return Err(Error::Invalid(format!(
                "softening = {} must be finite and >= 1",
                self.softening
            )));
        }
        if self.max_overlap_ratio.is_nan() || self.max_overlap_ratio <= 0.0 {
            return Err(Error::Invalid(format!(
                "max_overlap_ratio = {} must be > 0",
                self.max_overlap_ratio
            )));
        }
        Ok(())
    }
}
