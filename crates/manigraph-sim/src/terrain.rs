//! Height-field terrain for a tool tip, in configuration space.
//!
//! A terrain is a base height and a list of features painted in order (the last feature
//! containing a point wins): raised bosses, rectangular pockets, round holes with a chamfer.
//! Feature shapes are given in the object's frame for a tool tip of zero radius; a tool of
//! radius `r` sees each pocket shrunk and each boss grown by `r` (the Minkowski sum), so the
//! tip is a point in configuration space and contact is a penetration depth and a normal.

use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// Depth below a level within which a tip is taken to rest on it rather than to stand
/// beside it (m): more than any pressing force's penetration, so that a penalty contact
/// near an edge never pushes a supported tip over the edge.
pub const RIM: f64 = 2e-4;

/// A terrain feature in the object frame (metres).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Feature {
    /// An axis-aligned rectangular pocket (or boss) with a flat floor at `height`.
    Rect {
        /// Lower corner (x, y).
        min: [f64; 2],
        /// Upper corner (x, y).
        max: [f64; 2],
        /// Floor height.
        height: f64,
    },
    /// A round hole (or boss) with a flat floor at `height` and an optional chamfer.
    Disc {
        /// Centre (x, y).
        center: [f64; 2],
        /// Radius.
        radius: f64,
        /// Floor height.
        height: f64,
        /// Chamfer: how far it reaches out from the rim (m).
        #[serde(default)]
        chamfer_width: f64,
        /// Chamfer: how far it drops at the rim (m), from the height around the hole.
        #[serde(default)]
        chamfer_depth: f64,
    },
}

/// Configuration-space form of a feature for a tool of some radius.
#[derive(Debug, Clone, PartialEq)]
enum Shape {
    Rect {
        min: Vector2<f64>,
        max: Vector2<f64>,
    },
    Disc {
        center: Vector2<f64>,
        radius: f64,
        /// Outer radius of the chamfer (== radius without one).
        outer: f64,
        /// Height at the chamfer's inner edge (its outer edge meets the surroundings).
        chamfer_low: f64,
    },
}

#[derive(Debug, Clone, PartialEq)]
struct Region {
    shape: Shape,
    height: f64,
}

/// A terrain seen by a tool tip of a given radius.
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    base: f64,
    regions: Vec<Region>,
}

/// A contact of the tip with the terrain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerrainContact {
    /// Penetration depth (m), > 0.
    pub depth: f64,
    /// Unit normal pointing out of the terrain, in the object frame.
    pub normal: Vector3<f64>,
}

impl Terrain {
    /// The terrain of `features` over a base at `base`, for a tip of radius `tool_radius`.
    /// A pocket (a feature below the height around it) shrinks by the radius, a boss grows.
    pub fn new(base: f64, features: &[Feature], tool_radius: f64) -> Self {
        let mut terrain = Terrain {
            base,
            regions: Vec::with_capacity(features.len()),
        };
        for feature in features {
            let region = match *feature {
                Feature::Rect { min, max, height } => {
                    let around = terrain.height_at(Vector2::new(
                        0.5 * (min[0] + max[0]),
                        0.5 * (min[1] + max[1]),
                    ));
                    let grow = if height > around {
                        tool_radius
                    } else {
                        -tool_radius
                    };
                    Region {
                        shape: Shape::Rect {
                            min: Vector2::new(min[0] - grow, min[1] - grow),
                            max: Vector2::new(max[0] + grow, max[1] + grow),
                        },
                        height,
                    }
                }
                Feature::Disc {
                    center,
                    radius,
                    height,
                    chamfer_width,
                    chamfer_depth,
                } => {
                    let c = Vector2::new(center[0], center[1]);
                    let around = terrain.height_at(c);
                    let grow = if height > around {
                        tool_radius
                    } else {
                        -tool_radius
                    };
                    let radius = (radius + grow).max(0.0);
                    Region {
                        shape: Shape::Disc {
                            center: c,
                            radius,
                            outer: radius + chamfer_width.max(0.0),
                            chamfer_low: around - chamfer_depth.max(0.0),
                        },
                        height,
                    }
                }
            };
            let empty = match region.shape {
                Shape::Rect { min, max } => min.x > max.x || min.y > max.y,
                Shape::Disc { outer, .. } => outer <= 0.0,
            };
            // A pocket narrower than the tool is out of its reach: no region at all.
            if !empty {
                terrain.regions.push(region);
            }
        }
        terrain
    }

    /// Height under configuration-space point `c`, and the index of the region that set it.
    fn top(&self, c: Vector2<f64>) -> (f64, Option<usize>) {
        let mut result = (self.base, None);
        for (i, region) in self.regions.iter().enumerate() {
            match region.shape {
                Shape::Rect { min, max } => {
                    if c.x >= min.x && c.x <= max.x && c.y >= min.y && c.y <= max.y {
                        result = (region.height, Some(i));
                    }
                }
                Shape::Disc {
                    center,
                    radius,
                    outer,
                    chamfer_low,
                } => {
                    let rho = (c - center).norm();
                    if rho <= radius {
                        result = (region.height, Some(i));
                    } else if rho < outer {
                        let around = result.0;
                        let s = (rho - radius) / (outer - radius);
                        let h = chamfer_low + s * (around - chamfer_low);
                        if h < around {
                            result = (h, Some(i));
                        }
                    }
                }
            }
        }
        result
    }

    /// The feature (index into the features it was built from) whose surface is under
    /// configuration-space point `c`, or `None` over the base.
    pub fn feature_at(&self, c: Vector2<f64>) -> Option<usize> {
        self.top(c).1
    }

    /// Height of the base, the top surface the features are cut into.
    pub fn base(&self) -> f64 {
        self.base
    }

    /// Height of the terrain under configuration-space point `c`.
    pub fn height_at(&self, c: Vector2<f64>) -> f64 {
        self.top(c).0
    }

    /// Nearest point of region `i`'s shape to `c` when `c` is outside it (with a small step
    /// inside), or the nearest point just outside it when `c` is inside.
    fn boundary_step(&self, i: usize, c: Vector2<f64>, inward: bool) -> Option<Vector2<f64>> {
        const STEP: f64 = 1e-6;
        match self.regions[i].shape {
            Shape::Rect { min, max } => {
                let inside = c.x >= min.x && c.x <= max.x && c.y >= min.y && c.y <= max.y;
                if inward && !inside {
                    Some(Vector2::new(
                        c.x.clamp(min.x + STEP, max.x - STEP),
                        c.y.clamp(min.y + STEP, max.y - STEP),
                    ))
                } else if !inward && inside {
                    let exits = [
                        (c.x - min.x, Vector2::new(min.x - STEP, c.y)),
                        (max.x - c.x, Vector2::new(max.x + STEP, c.y)),
                        (c.y - min.y, Vector2::new(c.x, min.y - STEP)),
                        (max.y - c.y, Vector2::new(c.x, max.y + STEP)),
                    ];
                    exits
                        .into_iter()
                        .min_by(|a, b| a.0.total_cmp(&b.0))
                        .map(|e| e.1)
                } else {
                    None
                }
            }
            Shape::Disc {
                center,
                radius,
                outer,
                ..
            } => {
                let d = c - center;
                let rho = d.norm();
                let dir = if rho > 1e-12 {
                    d / rho
                } else {
                    Vector2::new(1.0, 0.0)
                };
                if inward && rho > radius {
                    Some(center + dir * (radius - STEP).max(0.0))
                } else if !inward && rho <= outer {
                    Some(center + dir * (outer + STEP))
                } else {
                    None
                }
            }
        }
    }

    /// Contacts of the configuration-space tip at `c` (object frame), height `z`: a
    /// sideways contact with a wall, when the shortest way out is sideways into a lower
    /// region, and the support under the tip (a floor, or a chamfer's slope).
    pub fn contacts(&self, c: Vector2<f64>, z: f64) -> [Option<TerrainContact>; 2] {
        let (h, _) = self.top(c);
        if z >= h {
            return [None, None];
        }
        if h - z < RIM {
            // Resting on this level, pressed into it: a support, never a wall.
            return [None, self.support(c, z)];
        }
        // Sideways: into a lower region, or out of the one that is too high.
        let mut wall: Option<(f64, Vector2<f64>)> = None;
        for i in 0..self.regions.len() {
            for inward in [true, false] {
                if let Some(p) = self.boundary_step(i, c, inward) {
                    let dist = (p - c).norm();
                    let better = wall.is_none_or(|(d, _)| dist < d);
                    if dist < h - z && better && self.height_at(p) < h {
                        wall = Some((dist, p));
                    }
                }
            }
        }
        let (lateral, support_at) = match wall {
            Some((dist, p)) => {
                let dir = (p - c) / dist.max(1e-12);
                let contact = TerrainContact {
                    depth: dist,
                    normal: Vector3::new(dir.x, dir.y, 0.0),
                };
                (Some(contact), p)
            }
            None => (None, c),
        };
        [lateral, self.support(support_at, z)]
    }

    /// The floor (or chamfer) under the tip at `c`, if the tip is below it.
    fn support(&self, c: Vector2<f64>, z: f64) -> Option<TerrainContact> {
        let (h, top) = self.top(c);
        if z >= h {
            return None;
        }
        if let Some(i) = top
            && let Shape::Disc {
                center,
                radius,
                outer,
                chamfer_low,
            } = self.regions[i].shape
        {
            let d = c - center;
            let rho = d.norm();
            if rho > radius && rho < outer && rho > 1e-12 {
                let around = self.height_outside(i, c);
                let slope = (around - chamfer_low) / (outer - radius);
                let n = Vector3::new(-slope * d.x / rho, -slope * d.y / rho, 1.0);
                let norm = n.norm();
                return Some(TerrainContact {
                    depth: (h - z) / norm,
                    normal: n / norm,
                });
            }
        }
        Some(TerrainContact {
            depth: h - z,
            normal: Vector3::z(),
        })
    }

    /// Height around region `i` at `c`, ignoring region `i` and later ones.
    fn height_outside(&self, i: usize, c: Vector2<f64>) -> f64 {
        let partial = Terrain {
            base: self.base,
            regions: self.regions[..i].to_vec(),
        };
        partial.height_at(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn board() -> Terrain {
        let features = [
            Feature::Rect {
                min: [0.0, -0.007],
                max: [0.05, 0.007],
                height: -0.003,
            },
            Feature::Disc {
                center: [0.06, 0.0],
                radius: 0.00625,
                height: -0.03,
                chamfer_width: 0.001,
                chamfer_depth: 0.001,
            },
        ];
        Terrain::new(0.0, &features, 0.006)
    }

    #[test]
    fn pocket_shrinks_by_the_tool_radius() {
        let t = board();
        // The groove is 14 mm wide: a 12 mm peg's centre has ±1 mm of play in it.
        assert_eq!(t.height_at(Vector2::new(0.02, 0.0009)), -0.003);
        assert_eq!(t.height_at(Vector2::new(0.02, 0.0011)), 0.0);
    }

    #[test]
    fn pocket_narrower_than_the_tool_is_out_of_reach() {
        let narrow = [Feature::Rect {
            min: [0.0, -0.005],
            max: [0.05, 0.005],
            height: -0.003,
        }];
        let t = Terrain::new(0.0, &narrow, 0.006);
        assert_eq!(t.height_at(Vector2::new(0.02, 0.0)), 0.0);
        assert_eq!(
            t.contacts(Vector2::new(0.02, 0.0), -0.001)[1].map(|c| c.depth),
            Some(0.001)
        );
    }

    #[test]
    fn hole_admits_the_peg_only_within_the_clearance() {
        let t = board();
        assert_eq!(t.height_at(Vector2::new(0.06, 0.0)), -0.03);
        assert_eq!(t.height_at(Vector2::new(0.06 + 0.0002, 0.0)), -0.03);
        // Beyond the 0.25 mm radial clearance the peg sits on the chamfer.
        assert!(t.height_at(Vector2::new(0.06 + 0.0004, 0.0)) > -0.0011);
    }

    #[test]
    fn wall_contact_pushes_sideways() {
        let t = board();
        // In the hole, 1 mm deep, pressed 0.1 mm into the wall.
        let [wall, floor] = t.contacts(Vector2::new(0.06 + 0.00035, 0.0), -0.01);
        let wall = wall.expect("wall contact");
        assert!((wall.depth - 0.0001).abs() < 1e-5);
        assert!(wall.normal.x < -0.99);
        assert!(floor.is_none(), "10 mm above the hole's floor");
    }

    #[test]
    fn corner_gives_wall_and_floor() {
        let t = board();
        // At the groove's end wall (x = 0.05 − 6 mm), pressed 0.1 mm into both.
        let [wall, floor] = t.contacts(Vector2::new(0.0441, 0.0), -0.0031);
        assert!(wall.expect("wall").normal.x < -0.99);
        let floor = floor.expect("floor");
        assert!((floor.depth - 0.0001).abs() < 1e-6);
        assert!(floor.normal.z > 0.99);
    }
}
