//! `run.xdmf`: an XDMF 3 description of `run.h5` for ParaView's Xdmf3 reader
//! (and VisIt): the data stay in the HDF5 file, the XML says what they are.
//!
//! One temporal collection with a time step per snapshot (`<Time>` = the
//! snapshot's `time_s`, s); each step is a spatial collection of
//! - `particles`: Polyvertex topology, one vertex per grain; geometry XY
//!   from `/snapshots/NNNNNN/position` (m; the reader sets z = 0); node
//!   attributes radius (m), velocity (m/s, 2 components), angular velocity
//!   (rad/s) and, where the snapshot has it, the exposure flag (0/1);
//! - `gas` (gas modes): the grid of [`GAS_GRID`] with the cell-centred
//!   fields of `/snapshots/NNNNNN/gas/` (density kg/m³, velocity_r and
//!   velocity_theta m/s, pressure Pa, alpha 1). A polar grid is a 2DSMesh of
//!   its cell corners; an axisymmetric grid (one azimuthal cell) is the
//!   θ = 0 ray as a Polyline of its radial cells. A run whose gas grid
//!   changes (`gas.azimuthal = "adaptive"`: radial, then polar) writes each
//!   grid in its own group ([`GAS_GRID`], [`GAS_GRID_POLAR`]) and every
//!   snapshot refers to the grid of its fields' shape.
//!
//! Attribute names carry the unit (`pressure_Pa`) and an `Information`
//! element `unit` repeats it. The XDMF is written from what the run file
//! recorded ([`crate::output::h5::run::SnapshotLayout`]), never by reading
//! the (possibly huge) HDF5 file back, and atomically.

use std::fmt::Write as _;
use std::path::Path;

use crate::output::atomic::write_atomic;
use crate::output::h5::run::{SnapshotLayout, SNAPSHOTS};
use crate::output::h5::H5Tree;
use crate::{Error, Result};

/// Group of `run.h5` holding the gas grid's node coordinates (gas modes;
/// with `gas.azimuthal = "adaptive"` the radial grid the run starts on).
pub const GAS_GRID: &str = "gas_grid";

/// Group of the polar grid an adaptive run switches to.
pub const GAS_GRID_POLAR: &str = "gas_grid_polar";

/// A gas grid as written under `group`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GasGridLayout {
    /// The group of `run.h5` ([`GAS_GRID`] or [`GAS_GRID_POLAR`]).
    pub group: &'static str,
    /// Radial (planar: x) cells.
    pub n_r: usize,
    /// Azimuthal (planar: y) cells.
    pub n_theta: usize,
}

impl GasGridLayout {
    /// Node rows of `node_xy`: the `n_theta + 1` azimuthal cell edges, or
    /// one (the θ = 0 ray) when there is a single azimuthal cell.
    pub fn node_rows(&self) -> usize {
        if self.n_theta == 1 {
            1
        } else {
            self.n_theta + 1
        }
    }

    /// Number of nodes (rows of `node_xy`).
    pub fn nodes(&self) -> usize {
        self.node_rows() * (self.n_r + 1)
    }
}

/// Write `/group` (e.g. [`GAS_GRID`]) into the run file's header: `node_xy` (nodes × 2, m),
/// the cell corners in row-major (azimuthal, radial) order, radial fastest,
/// as the gas fields are; for a single azimuthal cell also `segments`
/// (n_r × 2, i64), the node pairs of the radial cells. Node (i, j) is the
/// face r_i at θ_j = j Δθ (planar: y_j = j Δy) placed by
/// [`gas::Grid::cartesian`] about `centre`, the grid origin (m).
pub fn write_gas_grid(
    t: &mut H5Tree,
    group: &'static str,
    grid: &gas::Grid,
    centre: [f64; 2],
) -> Result<GasGridLayout> {
    let layout = GasGridLayout {
        group,
        n_r: grid.n_r(),
        n_theta: grid.n_theta(),
    };
    let planar = grid.geometry() == gas::Geometry::Planar;
    let mut nodes = Vec::with_capacity(layout.nodes());
    for j in 0..layout.node_rows() {
        let s = j as f64 * grid.d_theta();
        for &r in grid.r_faces() {
            let [x, y] = grid.cartesian(r, s);
            nodes.push([centre[0] + x, centre[1] + y]);
        }
    }
    let path = format!("{group}/node_xy");
    t.write_vec2(&path, &nodes)?;
    t.set_attr(&path, "unit", "m")?;
    if layout.n_theta == 1 {
        let segments: Vec<i64> = (0..layout.n_r as i64).flat_map(|i| [i, i + 1]).collect();
        t.write(&format!("{group}/segments"), &[layout.n_r, 2], segments)?;
    }
    t.set_attr(group, "n_r", layout.n_r as i64)?;
    t.set_attr(group, "n_theta", layout.n_theta as i64)?;
    t.set_attr(
        group,
        "geometry",
        if planar { "planar" } else { "cylindrical" },
    )?;
    Ok(layout)
}

/// The particle attributes of a snapshot: dataset, XDMF name, unit, components.
const PARTICLE_ATTRIBUTES: [(&str, &str, &str, usize); 3] = [
    ("radius", "radius_m", "m", 1),
    ("velocity", "velocity_m_s", "m/s", 2),
    ("angular_velocity", "angular_velocity_rad_s", "rad/s", 1),
];

/// The gas fields of a snapshot: dataset, XDMF name, unit.
const GAS_ATTRIBUTES: [(&str, &str, &str); 5] = [
    ("density", "density_kg_m3", "kg/m^3"),
    ("velocity_r", "velocity_r_m_s", "m/s"),
    ("velocity_theta", "velocity_theta_m_s", "m/s"),
    ("pressure", "pressure_Pa", "Pa"),
    ("alpha", "alpha_1", "1"),
];

/// f64 data item of `dims` at `h5:/path`.
fn float_item(out: &mut String, indent: &str, dims: &str, h5: &str, path: &str) {
    let _ = writeln!(
        out,
        "{indent}<DataItem Dimensions=\"{dims}\" NumberType=\"Float\" Precision=\"8\" \
         Format=\"HDF\">{h5}:/{path}</DataItem>"
    );
}

fn attribute(out: &mut String, name: &str, kind: &str, centre: &str, unit: &str) {
    let _ = writeln!(
        out,
        "        <Attribute Name=\"{name}\" AttributeType=\"{kind}\" Center=\"{centre}\">"
    );
    let _ = writeln!(
        out,
        "          <Information Name=\"unit\" Value=\"{}\"/>",
        escape(unit)
    );
}

/// XML text with `&`, `<`, `>` and `"` escaped.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The XDMF document for the snapshots of `h5_name` (a file name in the same
/// directory, e.g. `run.h5`). A gas snapshot needs a grid of `grids` with
/// its fields' shape.
pub fn document(
    h5_name: &str,
    snapshots: &[SnapshotLayout],
    grids: &[GasGridLayout],
) -> Result<String> {
    let h5 = escape(h5_name);
    let mut doc = String::new();
    doc.push_str("<?xml version=\"1.0\" encoding=\"utf-8\"?>\n");
    doc.push_str("<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n");
    doc.push_str("<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n");
    doc.push_str("  <Domain>\n");
    doc.push_str("    <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    doc.push_str("      <Information Name=\"time_unit\" Value=\"s\"/>\n");
    for s in snapshots {
        let group = format!("{SNAPSHOTS}/{:06}", s.index);
        if !s.time_s.is_finite() {
            return Err(Error::Run(format!(
                "run.xdmf: snapshot /{group} has time_s = {}",
                s.time_s
            )));
        }
        // The snapshot's block, indented one level below the collection at the end.
        let mut out = String::new();
        let _ = writeln!(
            out,
            "    <Grid Name=\"snapshot_{:06}\" GridType=\"Collection\" CollectionType=\"Spatial\">",
            s.index
        );
        let _ = writeln!(out, "      <Time Value=\"{:e}\"/>", s.time_s);
        // Particles.
        let n = s.particles;
        out.push_str("      <Grid Name=\"particles\" GridType=\"Uniform\">\n");
        let _ = writeln!(
            out,
            "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\" NodesPerElement=\"1\"/>"
        );
        out.push_str("        <Geometry GeometryType=\"XY\">\n");
        float_item(
            &mut out,
            "          ",
            &format!("{n} 2"),
            &h5,
            &format!("{group}/position"),
        );
        out.push_str("        </Geometry>\n");
        for (name, xname, unit, comps) in PARTICLE_ATTRIBUTES {
            let (kind, dims) = if comps == 1 {
                ("Scalar", n.to_string())
            } else {
                ("Vector", format!("{n} {comps}"))
            };
            attribute(&mut out, xname, kind, "Node", unit);
            float_item(
                &mut out,
                "          ",
                &dims,
                &h5,
                &format!("{group}/{name}"),
            );
            out.push_str("        </Attribute>\n");
        }
        if s.exposed {
            attribute(&mut out, "exposed", "Scalar", "Node", "1");
            let _ = writeln!(
                out,
                "          <DataItem Dimensions=\"{n}\" NumberType=\"UChar\" Precision=\"1\" \
                 Format=\"HDF\">{h5}:/{group}/exposed</DataItem>"
            );
            out.push_str("        </Attribute>\n");
        }
        out.push_str("      </Grid>\n");
        // Gas.
        if let Some((n_theta, n_r)) = s.gas {
            if grids.is_empty() {
                return Err(Error::Run(format!(
                    "run.xdmf: snapshot /{group} has gas fields but run.h5 has no /{GAS_GRID}"
                )));
            }
            let g = grids
                .iter()
                .find(|g| (g.n_theta, g.n_r) == (n_theta, n_r))
                .ok_or_else(|| {
                    let have: Vec<String> = grids
                        .iter()
                        .map(|g| format!("/{} is {}×{}", g.group, g.n_theta, g.n_r))
                        .collect();
                    Error::Run(format!(
                        "run.xdmf: snapshot /{group} gas fields are {n_theta}×{n_r}, {}",
                        have.join(", ")
                    ))
                })?;
            let grid_group = g.group;
            out.push_str("      <Grid Name=\"gas\" GridType=\"Uniform\">\n");
            if n_theta == 1 {
                let _ = writeln!(
                    out,
                    "        <Topology TopologyType=\"Polyline\" NumberOfElements=\"{n_r}\" NodesPerElement=\"2\">"
                );
                let _ = writeln!(
                    out,
                    "          <DataItem Dimensions=\"{n_r} 2\" NumberType=\"Int\" Precision=\"8\" \
                     Format=\"HDF\">{h5}:/{grid_group}/segments</DataItem>"
                );
                out.push_str("        </Topology>\n");
            } else {
                let _ = writeln!(
                    out,
                    "        <Topology TopologyType=\"2DSMesh\" Dimensions=\"{} {}\"/>",
                    g.node_rows(),
                    n_r + 1
                );
            }
            out.push_str("        <Geometry GeometryType=\"XY\">\n");
            float_item(
                &mut out,
                "          ",
                &format!("{} 2", g.nodes()),
                &h5,
                &format!("{grid_group}/node_xy"),
            );
            out.push_str("        </Geometry>\n");
            for (name, xname, unit) in GAS_ATTRIBUTES {
                attribute(&mut out, xname, "Scalar", "Cell", unit);
                float_item(
                    &mut out,
                    "          ",
                    &format!("{n_theta} {n_r}"),
                    &h5,
                    &format!("{group}/gas/{name}"),
                );
                out.push_str("        </Attribute>\n");
            }
            out.push_str("      </Grid>\n");
        }
        out.push_str("    </Grid>\n");
        for line in out.lines() {
            doc.push_str("  ");
            doc.push_str(line);
            doc.push('\n');
        }
    }
    doc.push_str("    </Grid>\n  </Domain>\n</Xdmf>\n");
    Ok(doc)
}

/// Write [`document`] to `path` atomically.
pub fn write(
    path: &Path,
    h5_name: &str,
    snapshots: &[SnapshotLayout],
    grids: &[GasGridLayout],
) -> Result<()> {
    let text = document(h5_name, snapshots, grids)?;
    write_atomic(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn snap(index: usize, gas: Option<(usize, usize)>) -> SnapshotLayout {
        SnapshotLayout {
            index,
            time_s: index as f64 * 1e-6,
            particles: 3,
            exposed: gas.is_none(),
            gas,
        }
    }

    #[test]
    fn polar_and_axisymmetric_grids_get_their_topologies() {
        let polar = GasGridLayout {
            group: GAS_GRID,
            n_r: 4,
            n_theta: 8,
        };
        let doc = document("run.h5", &[snap(0, Some((8, 4)))], &[polar]).unwrap();
        assert!(doc.contains("TopologyType=\"2DSMesh\" Dimensions=\"9 5\""));
        assert!(doc.contains("Dimensions=\"45 2\""));
        assert!(doc.contains("run.h5:/snapshots/000000/gas/pressure"));
        let axi = GasGridLayout {
            group: GAS_GRID,
            n_r: 4,
            n_theta: 1,
        };
        let doc = document("run.h5", &[snap(1, Some((1, 4)))], &[axi]).unwrap();
        assert!(doc.contains("TopologyType=\"Polyline\" NumberOfElements=\"4\""));
        assert!(doc.contains("run.h5:/gas_grid/segments"));
    }

    #[test]
    fn an_adaptive_run_refers_each_snapshot_to_the_grid_of_its_shape() {
        let radial = GasGridLayout {
            group: GAS_GRID,
            n_r: 4,
            n_theta: 1,
        };
        let polar = GasGridLayout {
            group: GAS_GRID_POLAR,
            n_r: 4,
            n_theta: 8,
        };
        let snaps = [snap(0, Some((1, 4))), snap(1, Some((8, 4)))];
        let doc = document("run.h5", &snaps, &[radial, polar]).unwrap();
        assert!(doc.contains("run.h5:/gas_grid/segments"));
        assert!(doc.contains("run.h5:/gas_grid_polar/node_xy"));
        assert!(doc.contains("TopologyType=\"2DSMesh\" Dimensions=\"9 5\""));
    }

    #[test]
    fn grid_nodes_are_the_cell_corners_about_the_centre() {
        let grid = gas::Grid::polar(1e-3, 3e-3, 2, 4, gas::RadialSpacing::Uniform).unwrap();
        let centre = [0.5e-3, -0.25e-3];
        let mut t = H5Tree::new();
        let layout = write_gas_grid(&mut t, GAS_GRID, &grid, centre).unwrap();
        assert_eq!((layout.node_rows(), layout.nodes()), (5, 15));
        let bytes = t.to_bytes().unwrap();
        let f = crate::output::h5::H5File::from_bytes(Path::new("t.h5"), bytes).unwrap();
        let nodes = f.read_vec2("gas_grid/node_xy").unwrap();
        assert_eq!(nodes.len(), 15);
        for j in 0..5 {
            for (i, r) in [1e-3, 2e-3, 3e-3].iter().enumerate() {
                let theta = j as f64 * std::f64::consts::FRAC_PI_2;
                let [x, y] = nodes[j * 3 + i];
                assert!((x - centre[0] - r * theta.cos()).abs() < 1e-15);
                assert!((y - centre[1] - r * theta.sin()).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn gas_fields_without_a_matching_grid_are_refused() {
        let e = document("run.h5", &[snap(0, Some((8, 4)))], &[]).unwrap_err();
        assert!(e.to_string().contains("no /gas_grid"), "{e}");
        let g = GasGridLayout {
            group: GAS_GRID,
            n_r: 5,
            n_theta: 8,
        };
        let e = document("run.h5", &[snap(0, Some((8, 4)))], &[g]).unwrap_err();
        assert!(e.to_string().contains("8×4"), "{e}");
    }

    #[test]
    fn force_snapshots_carry_the_exposure_flag() {
        let doc = document("a&b.h5", &[snap(2, None)], &[]).unwrap();
        assert!(doc.contains("a&amp;b.h5:/snapshots/000002/exposed"));
        assert!(!doc.contains("Name=\"gas\""));
    }
}
