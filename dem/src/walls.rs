//! Fixed walls: a plane (a line in the simulation plane) and a circle.
//!
//! Walls do not move; the wall body has infinite mass, so m* = m_i, and its
//! curvature enters R*. Each (wall, particle) pair keeps its own tangential history.

use glam::DVec2;

use crate::Error;

/// A fixed wall made of material `material` (index into the system's materials).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Wall {
    /// Half-plane boundary through `point` with unit `normal` pointing into the
    /// region where particles live.
    Plane {
        /// A point on the wall (m).
        point: DVec2,
        /// Unit normal into the particle side.
        normal: DVec2,
        /// Material index.
        material: u16,
    },
    /// Circle of `radius` (m) around `centre` (m); particles live inside when
    /// `inside` (a drum), else outside (a post).
    Circle {
        /// Centre (m).
        centre: DVec2,
        /// Radius (m), > 0.
        radius: f64,
        /// Particles inside the circle (true) or outside (false).
        inside: bool,
        /// Material index.
        material: u16,
    },
}

/// Geometry of a particle–wall contact.
#[derive(Debug, Clone, Copy)]
pub struct WallContact {
    /// Overlap (m), > 0 in contact.
    pub overlap: f64,
    /// Unit vector from the particle centre towards the wall.
    pub normal: DVec2,
    /// Effective radius R* (m).
    pub r_eff: f64,
}

impl Wall {
    /// Plane wall through `point` with normal `normal` (normalised here).
    pub fn plane(point: DVec2, normal: DVec2, material: u16) -> Self {
        Wall::Plane {
            point,
            normal: normal.normalize_or_zero(),
            material,
        }
    }

    /// Material index of the wall.
    pub fn material(&self) -> u16 {
        match *self {
            Wall::Plane { material, .. } | Wall::Circle { material, .. } => material,
        }
    }

    /// Check geometry; the message names the field and its allowed range.
    pub fn validate(&self, k: usize, n_materials: usize) -> Result<(), Error> {
        let ok = match *self {
            Wall::Plane { point, normal, .. } => {
                point.is_finite() && normal.is_finite() && (normal.length() - 1.0).abs() < 1e-9
            }
            Wall::Circle { centre, radius, .. } => {
                centre.is_finite() && radius.is_finite() && radius > 0.0
            }
        };
        if !ok {
            return Err(Error::Invalid(format!(
                "wall {k}: point/centre must be finite, normal a unit vector, radius > 0 m"
            )));
        }
        if self.material() as usize >= n_materials {
            return Err(Error::Invalid(format!(
                "wall {k}: material index {} must be < {n_materials}",
                self.material()
            )));
        }
        Ok(())
    }

    /// Contact geometry with a sphere at `x` of radius `r`, if overlapping.
    #[inline(always)]
    pub fn contact(&self, x: DVec2, r: f64) -> Option<WallContact> {
        match *self {
            Wall::Plane { point, normal, .. } => {
                let overlap = r - (x - point).dot(normal);
                (overlap > 0.0).then_some(WallContact {
                    overlap,
                    normal: -normal,
                    r_eff: r,
                })
            }
            Wall::Circle {
                centre,
                radius,
                inside,
                ..
            } => {
                let d = x - centre;
                let dist = d.length();
                if inside {
                    let overlap = dist + r - radius;
                    if overlap <= 0.0 || dist == 0.0 {
                        return None;
                    }
                    // Concave wall: 1/R* = 1/r − 1/R (R > r for a sphere inside).
                    let r_eff = if radius > r {
                        r * radius / (radius - r)
                    } else {
                        r
                    };
                    Some(WallContact {
                        overlap,
                        normal: d / dist,
                        r_eff,
                    })
                } else {
                    let overlap = radius + r - dist;
                    if overlap <= 0.0 || dist == 0.0 {
                        return None;
                    }
                    Some(WallContact {
                        overlap,
                        normal: -d / dist,
                        r_eff: r * radius / (radius + r),
                    })
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_and_circle_geometry() {
        let w = Wall::plane(DVec2::ZERO, DVec2::new(0.0, 2.0), 1);
        let c = w.contact(DVec2::new(3.0, 0.5), 1.0).unwrap();
        assert_eq!(c.overlap, 0.5);
        assert_eq!(c.normal, DVec2::new(0.0, -1.0));
        assert!(w.contact(DVec2::new(0.0, 1.5), 1.0).is_none());
        let drum = Wall::Circle {
            centre: DVec2::ZERO,
            radius: 10.0,
            inside: true,
            material: 1,
        };
        let c = drum.contact(DVec2::new(9.5, 0.0), 1.0).unwrap();
        assert!((c.overlap - 0.5).abs() < 1e-15);
        assert_eq!(c.normal, DVec2::new(1.0, 0.0));
        assert!((c.r_eff - 10.0 / 9.0).abs() < 1e-15);
        let post = Wall::Circle {
            centre: DVec2::ZERO,
            radius: 1.0,
            inside: false,
            material: 1,
        };
        let c = post.contact(DVec2::new(1.5, 0.0), 1.0).unwrap();
        assert!((c.overlap - 0.5).abs() < 1e-15);
        assert_eq!(c.normal, DVec2::new(-1.0, 0.0));
        assert!((c.r_eff - 0.5).abs() < 1e-15);
    }
}
