//! The eight grasp objects as unions of convex pieces, at the three sizes.
//!
//! Concave shapes (bowls, the vase's neck, the hourglass's waist) are built from several convex
//! geoms so that the concavity is real for MuJoCo's collision detection, not a convex hull.
//! Every object's body frame sits at the centre of its axis-aligned bounding box, with +Z up, so
//! "object position" is the bounding-box centre. Dimensions below are the large size (m);
//! medium and small scale every length by 0.85 and 0.70.
//!
//! The two bowls are the reference's own pieces (OSUrobotics/KinovaGrasping,
//! `gym-kinova-gripper/gym_kinova_gripper/envs/kinova_description/`, `j2s7s300_end_effector_v1_
//! {b,m,s}RoundBowl.xml`:33-41, 161-188 and `…_{b,m,s}RectBowl.xml`:34-38, 157-171 @ d2a2f04;
//! meshes `meshes/RoundBowl{Bottom,Side*of4,Lip*of4}.STL`, `meshes/RectBowl{Base,Side1-4}.STL`
//! at the same commit), one geom per reference piece with that piece's mass and friction. MuJoCo
//! collides a mesh as its convex hull, so what the reference's fingers met was each piece's hull:
//! a quarter of the round bowl's wall or lip fills in to the chord between its ends, leaving a
//! square cavity turned 45° inside the round rim. We give MuJoCo hulls of the same pieces, each
//! from a few dozen vertices sampled on the piece's outer surface (the STL profiles, measured
//! with the reference's scale and `euler="1.57 0 0"`), and the flat bases as a cylinder and a box.

use crate::geometry::Vec3;
use crate::vocabulary::{Shape, Size};

/// Mass of every object but the bowls (kg); a bowl's mass is its pieces' (see [`Part::mass`]).
pub const OBJECT_MASS: f64 = 0.1;
/// Damping (N·s/m, N·m·s/rad) and armature of the object's free joint: the reference scenes'
/// default joint class applies to the object too (`j2s7s300_end_effector_v1_mbox.xml`:40 @
/// d2a2f04), which damps a released or slipping object.
pub const OBJECT_DAMPING: f64 = 0.2;
pub const OBJECT_ARMATURE: f64 = 0.01;
/// Friction of the object (sliding, torsional, rolling). MuJoCo takes the larger of two geoms'
/// frictions, so this gives 0.3 against the table and the hand's 1.0 against the fingers.
pub const OBJECT_FRICTION: [f64; 3] = [0.3, 0.005, 0.0001];
/// Friction of a bowl's wall and lip pieces. The reference's explicit contact pairs (0.3 with the
/// ground, 1.0 with the hand; `…_bRoundBowl.xml`:193-201 @ d2a2f04) name only the base geom
/// `object`; the other pieces set no friction, so they collide with MuJoCo's default 1.0 against
/// the ground and the hand alike.
pub const BOWL_PIECE_FRICTION: [f64; 3] = [1.0, 0.005, 0.0001];

/// One convex piece of an object.
#[derive(Debug, Clone, PartialEq)]
pub enum Piece {
    /// An axis-aligned box: centre and half-extents.
    Box { centre: [f64; 3], half: [f64; 3] },
    /// A vertical cylinder: centre, radius and half-height.
    Cylinder {
        centre: [f64; 3],
        radius: f64,
        half_height: f64,
    },
    /// The convex hull of these vertices (object frame), written as an MJCF mesh: MuJoCo
    /// collides any mesh as its hull.
    Hull { vertices: Vec<Vec3> },
}

/// A piece with its mass and friction.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    pub piece: Piece,
    /// Mass (kg). Zero on every part of an object whose mass is [`OBJECT_MASS`] spread over its
    /// bounding box; the bowls carry the reference's per-piece masses instead.
    pub mass: f64,
    pub friction: [f64; 3],
}

impl Part {
    fn plain(piece: Piece) -> Self {
        Part {
            piece,
            mass: 0.0,
            friction: OBJECT_FRICTION,
        }
    }
}

/// A scaled object: its parts and bounding-box size, relative to its bounding-box centre.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectGeometry {
    pub shape: Shape,
    pub size: Size,
    pub parts: Vec<Part>,
    /// Bounding-box dimensions (x, y, z) in the object's frame (m).
    pub dimensions: [f64; 3],
}

/// Stacked vertical cylinders, given bottom-up as (radius, height): bottles, vases, hourglasses.
fn stack(sections: &[(f64, f64)]) -> (Vec<Part>, [f64; 3]) {
    let height: f64 = sections.iter().map(|s| s.1).sum();
    let radius = sections.iter().map(|s| s.0).fold(0.0, f64::max);
    let mut z = -height / 2.0;
    let pieces = sections
        .iter()
        .map(|&(r, h)| {
            let piece = Piece::Cylinder {
                centre: [0.0, 0.0, z + h / 2.0],
                radius: r,
                half_height: h / 2.0,
            };
            z += h;
            Part::plain(piece)
        })
        .collect();
    (pieces, [2.0 * radius, 2.0 * radius, height])
}

/// The round bowl (large), in the reference's pieces. Profiles are (radius from the axis, height
/// above the table) in m, measured on the STL meshes at the large scale 0.0005.
mod round_bowl {
    /// `RoundBowlBottom.STL`: a disc of radius 0.050, 1.6 mm thick.
    pub const FLOOR_RADIUS: f64 = 0.050;
    pub const FLOOR_THICKNESS: f64 = 0.0016;
    /// `RoundBowlSide*of4.STL`: the wall's outer surface flares along a quarter circle of radius
    /// 0.025 centred at (0.050, 0.025), from the floor's edge to r 0.075 at 0.025 high, then
    /// rises straight to 0.0514.
    pub const FLARE_RADIUS: f64 = 0.025;
    pub const WALL_RADIUS: f64 = 0.075;
    pub const WALL_TOP: f64 = 0.0514;
    /// `RoundBowlLip*of4.STL`: the lip leaves the wall at 0.050, widens under a chamfer to its
    /// rim, r 0.089 from 0.054 to 0.057, and tops out at 0.0591 (outer and inner edges rounded).
    pub const LIP: [(f64, f64); 7] = [
        (0.0735, 0.0501),
        (0.0751, 0.0501),
        (0.0890, 0.0540),
        (0.0890, 0.0570),
        (0.0874, 0.0588),
        (0.0809, 0.0591),
        (0.0740, 0.0531),
    ];
    /// Masses (kg): `…_bRoundBowl.xml`:163 (bottom) and 165-186 (each side and lip quarter), the
    /// same in the medium and small files.
    pub const FLOOR_MASS: f64 = 0.06;
    pub const QUARTER_MASS: f64 = 0.005;
    /// Angles sampled on each quarter's arc (every 15°): the hull then departs from the round
    /// surface by at most 0.8 mm at the lip.
    pub const ARC_SAMPLES: usize = 7;
    /// Points sampled on the flare's quarter circle (every 15°).
    pub const FLARE_SAMPLES: usize = 7;
}

/// The rectangular bowl (large), in the reference's pieces: distances out from the axis and
/// heights above the table in m, measured on the STL meshes at the large scale 0.001, heights
/// less the 1.3 mm the meshes float above the body origin.
mod rect_bowl {
    /// `RectBowlBase.STL`: a 0.0745 m square plate, 4 mm thick.
    pub const BASE_HALF: f64 = 0.03725;
    pub const BASE_THICKNESS: f64 = 0.004;
    /// `RectBowlSide1-4.STL`: each wall is a plate leaning 45° out, given by three horizontal
    /// edges: the bottom (height 0), 0.0125 up, and the rim (0.0501). Per edge: the inner face's
    /// distance, the outer face's distance at the wall's middle, and how the outer face bows in
    /// along the wall, `k` in d = d_out − k·x² (1/m, x along the wall). The outer face rises at
    /// 45° from 0.0363 to the 0.0864 rim; the inner from 0.0305 to 0.0716, so the wall thickens
    /// from 4 to 10.5 mm (measured normal to it); the bow takes the rim's corners in to 0.075.
    /// Neighbouring walls meet on the diagonals (mitred ends). `RectBowlSide4.STL` also has three
    /// stray vertices near (0.036, 0.011, 0.003) from the axis whose hull reaches a wedge into
    /// the cavity; we build that wall like the other three.
    pub const WALL: [WallEdge; 3] = [
        WallEdge {
            height: 0.0,
            inner: 0.0305,
            outer: 0.0363,
            bow: 2.56,
        },
        WallEdge {
            height: 0.0125,
            inner: 0.0397,
            outer: 0.0488,
            bow: 2.5,
        },
        WallEdge {
            height: 0.0501,
            inner: 0.0716,
            outer: 0.0864,
            bow: 2.04,
        },
    ];
    /// Points sampled on each edge's bowed outer face, from corner to corner.
    pub const BOW_SAMPLES: usize = 9;
    /// Masses (kg): `…_bRectBowl.xml`:159 (base) and 161-170 (each side), the same in the
    /// medium and small files.
    pub const BASE_MASS: f64 = 0.08;
    pub const WALL_MASS: f64 = 0.01;

    /// One horizontal edge of a wall (see [`WALL`]).
    pub struct WallEdge {
        pub height: f64,
        pub inner: f64,
        pub outer: f64,
        pub bow: f64,
    }

    impl WallEdge {
        /// Points (along the wall, out from the axis, height) of this edge: the inner face's two
        /// mitred ends and the bowed outer face, which meets the diagonal where x = d.
        pub fn points(&self) -> Vec<[f64; 3]> {
            let (k, d) = (self.bow, self.outer);
            let corner = ((1.0 + 4.0 * k * d).sqrt() - 1.0) / (2.0 * k);
            let mut points = vec![
                [-self.inner, self.inner, self.height],
                [self.inner, self.inner, self.height],
            ];
            points.extend((0..BOW_SAMPLES).map(|i| {
                let x = corner * (2.0 * i as f64 / (BOW_SAMPLES - 1) as f64 - 1.0);
                [x, d - k * x * x, self.height]
            }));
            points
        }
    }
}

/// Points of a surface of revolution: `profile` (radius, height) swept over `angles` (rad).
fn swept(profile: &[(f64, f64)], angles: impl Iterator<Item = f64> + Clone) -> Vec<Vec3> {
    angles
        .flat_map(|a| {
            profile
                .iter()
                .map(move |&(r, z)| [r * a.cos(), r * a.sin(), z])
        })
        .collect()
}

fn round_bowl_parts() -> Vec<Part> {
    use round_bowl::*;
    use std::f64::consts::FRAC_PI_2;
    let mut parts = vec![Part {
        piece: Piece::Cylinder {
            centre: [0.0, 0.0, FLOOR_THICKNESS / 2.0],
            radius: FLOOR_RADIUS,
            half_height: FLOOR_THICKNESS / 2.0,
        },
        mass: FLOOR_MASS,
        friction: OBJECT_FRICTION,
    }];
    let mut side: Vec<(f64, f64)> = (0..FLARE_SAMPLES)
        .map(|i| {
            let a = FRAC_PI_2 * i as f64 / (FLARE_SAMPLES - 1) as f64;
            (
                FLOOR_RADIUS + FLARE_RADIUS * a.sin(),
                FLARE_RADIUS * (1.0 - a.cos()),
            )
        })
        .collect();
    side.push((WALL_RADIUS, WALL_TOP));
    // The reference's quarters join on the body's x and y axes (`RoundBowlSide1of4` spans the
    // third quadrant).
    for profile in [&side[..], &LIP[..]] {
        for quarter in 0..4 {
            let start = FRAC_PI_2 * quarter as f64;
            let angles = (0..ARC_SAMPLES)
                .map(move |i| start + FRAC_PI_2 * i as f64 / (ARC_SAMPLES - 1) as f64);
            parts.push(Part {
                piece: Piece::Hull {
                    vertices: swept(profile, angles),
                },
                mass: QUARTER_MASS,
                friction: BOWL_PIECE_FRICTION,
            });
        }
    }
    parts
}

fn rect_bowl_parts() -> Vec<Part> {
    use rect_bowl::*;
    let mut parts = vec![Part {
        piece: Piece::Box {
            centre: [0.0, 0.0, BASE_THICKNESS / 2.0],
            half: [BASE_HALF, BASE_HALF, BASE_THICKNESS / 2.0],
        },
        mass: BASE_MASS,
        friction: OBJECT_FRICTION,
    }];
    // Each wall in its own frame: outward `n`, along the wall `t`.
    for (n, t) in [
        ([0.0, -1.0], [1.0, 0.0]),
        ([-1.0, 0.0], [0.0, 1.0]),
        ([1.0, 0.0], [0.0, 1.0]),
        ([0.0, 1.0], [1.0, 0.0]),
    ] {
        let vertices = WALL
            .iter()
            .flat_map(|edge| edge.points())
            .map(|[x, d, z]| [d * n[0] + x * t[0], d * n[1] + x * t[1], z])
            .collect();
        parts.push(Part {
            piece: Piece::Hull { vertices },
            mass: WALL_MASS,
            friction: BOWL_PIECE_FRICTION,
        });
    }
    parts
}

/// Moves parts built standing on the table (z from 0) so that the bounding-box centre is the
/// origin, and returns them with the bounding box's dimensions.
fn centred(parts: Vec<Part>) -> (Vec<Part>, [f64; 3]) {
    let (lo, hi) = extent(&parts);
    let centre = [
        0.5 * (lo[0] + hi[0]),
        0.5 * (lo[1] + hi[1]),
        0.5 * (lo[2] + hi[2]),
    ];
    let parts = parts
        .into_iter()
        .map(|p| Part {
            piece: map_piece(p.piece, |v| crate::geometry::sub(v, centre), 1.0),
            ..p
        })
        .collect();
    (parts, [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]])
}

/// The axis-aligned bounds (low and high corners) of `parts`.
pub fn extent(parts: &[Part]) -> (Vec3, Vec3) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut add = |v: Vec3| {
        for k in 0..3 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    };
    for part in parts {
        match &part.piece {
            Piece::Box { centre: c, half: h } => {
                add(crate::geometry::sub(*c, *h));
                add(crate::geometry::add(*c, *h));
            }
            Piece::Cylinder {
                centre: c,
                radius: r,
                half_height: hh,
            } => {
                add([c[0] - r, c[1] - r, c[2] - hh]);
                add([c[0] + r, c[1] + r, c[2] + hh]);
            }
            Piece::Hull { vertices } => vertices.iter().for_each(|&v| add(v)),
        }
    }
    (lo, hi)
}

fn large(shape: Shape) -> (Vec<Part>, [f64; 3]) {
    match shape {
        Shape::Box => (
            vec![Part::plain(Piece::Box {
                centre: [0.0; 3],
                half: [0.025, 0.025, 0.06],
            })],
            [0.05, 0.05, 0.12],
        ),
        Shape::Cylinder => stack(&[(0.025, 0.12)]),
        // Body, shoulder, narrow neck and flared lip inside the box's 5 × 5 × 12 cm.
        Shape::Vase => stack(&[(0.025, 0.055), (0.019, 0.015), (0.013, 0.03), (0.02, 0.02)]),
        // 8.5 cm wide ends, a 4 cm waist, 18.65 cm tall.
        Shape::Hourglass => stack(&[
            (0.0425, 0.04),
            (0.032, 0.03),
            (0.02, 0.0465),
            (0.032, 0.03),
            (0.0425, 0.04),
        ]),
        Shape::ShortBottle => stack(&[(0.0315, 0.14), (0.022, 0.03), (0.012, 0.046)]),
        Shape::TallBottle => stack(&[(0.033, 0.18), (0.022, 0.03), (0.013, 0.06)]),
        Shape::RectangularBowl => centred(rect_bowl_parts()),
        Shape::RoundedBowl => centred(round_bowl_parts()),
    }
}

/// `piece` with every point moved by `f` and every size scaled by `s` (`f` must scale by `s` too).
fn map_piece(piece: Piece, f: impl Fn(Vec3) -> Vec3, s: f64) -> Piece {
    match piece {
        Piece::Box { centre, half } => Piece::Box {
            centre: f(centre),
            half: half.map(|h| h * s),
        },
        Piece::Cylinder {
            centre,
            radius,
            half_height,
        } => Piece::Cylinder {
            centre: f(centre),
            radius: radius * s,
            half_height: half_height * s,
        },
        Piece::Hull { vertices } => Piece::Hull {
            vertices: vertices.into_iter().map(f).collect(),
        },
    }
}

/// A number for MJCF, rounded to 0.1 µm so that generated files stay legible.
fn num(v: f64) -> f64 {
    let r = (v * 1e7).round() / 1e7;
    if r == 0.0 { 0.0 } else { r }
}

impl ObjectGeometry {
    /// The object of `shape` at `size`.
    pub fn new(shape: Shape, size: Size) -> Self {
        let s = size.scale();
        let (parts, dims) = large(shape);
        ObjectGeometry {
            shape,
            size,
            parts: parts
                .into_iter()
                .map(|p| Part {
                    piece: map_piece(p.piece, |v| v.map(|x| x * s), s),
                    ..p
                })
                .collect(),
            dimensions: dims.map(|d| d * s),
        }
    }

    /// Total mass (kg).
    pub fn mass(&self) -> f64 {
        if self.masses_in_parts() {
            self.parts.iter().map(|p| p.mass).sum()
        } else {
            OBJECT_MASS
        }
    }

    /// Whether the parts carry the mass (the bowls), so MuJoCo computes the inertia from them.
    fn masses_in_parts(&self) -> bool {
        self.parts.iter().any(|p| p.mass > 0.0)
    }

    /// Radius (m) of the sphere about the bounding-box centre that holds the whole object.
    pub fn bounding_radius(&self) -> f64 {
        let [x, y, z] = self.dimensions;
        0.5 * (x * x + y * y + z * z).sqrt()
    }

    /// The `<asset>` section holding the object's hull meshes; empty when it has none.
    pub fn asset_xml(&self) -> String {
        let meshes: Vec<String> = self
            .parts
            .iter()
            .enumerate()
            .filter_map(|(i, part)| match &part.piece {
                Piece::Hull { vertices } => {
                    let coords: Vec<String> = vertices
                        .iter()
                        .flat_map(|v| v.map(|x| num(x).to_string()))
                        .collect();
                    Some(format!(
                        "    <mesh name=\"object_{i}\" vertex=\"{}\"/>\n",
                        coords.join(" ")
                    ))
                }
                _ => None,
            })
            .collect();
        if meshes.is_empty() {
            String::new()
        } else {
            format!("  <asset>\n{}  </asset>\n", meshes.concat())
        }
    }

    /// The object's body (free joint, geoms) resting on the table with its bounding-box centre at
    /// `centre`. Its inertia is that of a solid bounding box of [`OBJECT_MASS`], or, for the
    /// bowls, what MuJoCo computes from the parts' masses and shapes (as the reference's did).
    pub fn body_xml(&self, centre: [f64; 3]) -> String {
        let mut out = format!(
            "    <body name=\"object\" pos=\"{} {} {}\">\n      <joint name=\"object\" type=\"free\" damping=\"{OBJECT_DAMPING}\" armature=\"{OBJECT_ARMATURE}\"/>\n",
            centre[0], centre[1], centre[2]
        );
        if !self.masses_in_parts() {
            let [dx, dy, dz] = self.dimensions;
            let m = OBJECT_MASS;
            let inertia = [
                m * (dy * dy + dz * dz) / 12.0,
                m * (dx * dx + dz * dz) / 12.0,
                m * (dx * dx + dy * dy) / 12.0,
            ];
            out.push_str(&format!(
                "      <inertial pos=\"0 0 0\" mass=\"{m}\" diaginertia=\"{} {} {}\"/>\n",
                inertia[0], inertia[1], inertia[2]
            ));
        }
        for (i, part) in self.parts.iter().enumerate() {
            let f = part.friction;
            let common = format!(
                "name=\"object_{i}\" condim=\"3\" friction=\"{} {} {}\" rgba=\"0.85 0.55 0.2 1\" mass=\"{}\"",
                f[0], f[1], f[2], part.mass
            );
            let geom = match &part.piece {
                Piece::Box { centre: c, half: h } => format!(
                    "<geom {common} type=\"box\" pos=\"{} {} {}\" size=\"{} {} {}\"/>",
                    c[0], c[1], c[2], h[0], h[1], h[2]
                ),
                Piece::Cylinder {
                    centre: c,
                    radius,
                    half_height,
                } => format!(
                    "<geom {common} type=\"cylinder\" pos=\"{} {} {}\" size=\"{radius} {half_height}\"/>",
                    c[0], c[1], c[2]
                ),
                Piece::Hull { .. } => format!("<geom {common} type=\"mesh\" mesh=\"object_{i}\"/>"),
            };
            out.push_str("      ");
            out.push_str(&geom);
            out.push('\n');
        }
        out.push_str("    </body>\n");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hull_points(object: &ObjectGeometry) -> Vec<Vec3> {
        object
            .parts
            .iter()
            .filter_map(|p| match &p.piece {
                Piece::Hull { vertices } => Some(vertices.clone()),
                _ => None,
            })
            .flatten()
            .collect()
    }

    /// A point in the bowl's table frame: radius from the axis and height above the table.
    fn radius_height(object: &ObjectGeometry, v: Vec3) -> (f64, f64) {
        (v[0].hypot(v[1]), v[2] + object.dimensions[2] / 2.0)
    }

    #[test]
    fn every_object_sits_centred_in_its_bounding_box() {
        for shape in Shape::ALL {
            for size in Size::ALL {
                let object = ObjectGeometry::new(shape, size);
                let (lo, hi) = extent(&object.parts);
                for k in 0..3 {
                    assert!(
                        (hi[k] - lo[k] - object.dimensions[k]).abs() < 1e-12,
                        "{shape:?}"
                    );
                    assert!((hi[k] + lo[k]).abs() < 1e-12, "{shape:?} {size:?} axis {k}");
                }
            }
        }
    }

    #[test]
    fn round_bowl_has_the_reference_rim_lip_wall_and_floor() {
        let bowl = ObjectGeometry::new(Shape::RoundedBowl, Size::Large);
        // `RoundBowl*.STL` at scale 0.0005: lip to r 0.089, 0.0591 tall.
        assert!((bowl.dimensions[0] - 0.178).abs() < 1e-9);
        assert!((bowl.dimensions[2] - 0.0591).abs() < 1e-9);
        let points: Vec<(f64, f64)> = hull_points(&bowl)
            .into_iter()
            .map(|v| radius_height(&bowl, v))
            .collect();
        // The lip overhangs to 0.089 between 0.054 and 0.057 high; nothing below 0.050 reaches
        // past the wall's 0.075.
        let rim: Vec<&(f64, f64)> = points.iter().filter(|p| p.0 > 0.0889).collect();
        assert!(!rim.is_empty());
        assert!(
            rim.iter().all(|p| (0.0539..=0.0571).contains(&p.1)),
            "{rim:?}"
        );
        assert!(
            points
                .iter()
                .filter(|p| p.1 < 0.050)
                .all(|p| p.0 <= 0.075 + 1e-9)
        );
        // The wall flares from the floor's edge (r 0.050 at the table) to 0.075 at 0.025.
        let lowest = points.iter().filter(|p| p.1 < 1e-9).map(|p| p.0);
        assert!(lowest.clone().all(|r| (r - 0.050).abs() < 1e-9));
        let flare_top = points.iter().find(|p| (p.1 - 0.025).abs() < 1e-9).unwrap();
        assert!((flare_top.0 - 0.075).abs() < 1e-9);
        // The floor disc, then four wall quarters and four lip quarters, 0.1 kg in all.
        let Piece::Cylinder { radius, .. } = bowl.parts[0].piece else {
            panic!("floor first")
        };
        assert!((radius - 0.050).abs() < 1e-12);
        assert_eq!(bowl.parts.len(), 9);
        assert!((bowl.mass() - 0.1).abs() < 1e-12);
        assert_eq!(bowl.parts[0].mass, 0.06);
        assert_eq!(bowl.parts[0].friction, OBJECT_FRICTION);
        assert!(
            bowl.parts[1..]
                .iter()
                .all(|p| p.friction == BOWL_PIECE_FRICTION)
        );
    }

    #[test]
    fn rect_bowl_has_the_reference_base_rim_and_lean() {
        let bowl = ObjectGeometry::new(Shape::RectangularBowl, Size::Large);
        // `RectBowl*.STL` at scale 0.001: a 0.173 m rim, 0.050 tall, on a 0.0745 m base.
        assert!((bowl.dimensions[0] - 0.1728).abs() < 1e-9);
        assert!((bowl.dimensions[1] - 0.1728).abs() < 1e-9);
        assert!((bowl.dimensions[2] - 0.0501).abs() < 1e-9);
        let Piece::Box { half, .. } = bowl.parts[0].piece else {
            panic!("base first")
        };
        assert!((half[0] - 0.03725).abs() < 1e-12 && (half[1] - 0.03725).abs() < 1e-12);
        // The wall facing -y: its outer face at the wall's middle (x = 0) leans 45° out.
        let Piece::Hull { vertices } = &bowl.parts[1].piece else {
            panic!("walls after the base")
        };
        let outer: Vec<(f64, f64)> = vertices
            .iter()
            .filter(|v| v[0].abs() < 1e-12)
            .map(|v| (-v[1], v[2] + bowl.dimensions[2] / 2.0))
            .collect();
        let (bottom, top) = (outer[0], outer[outer.len() - 1]);
        let lean = ((top.0 - bottom.0) / (top.1 - bottom.1))
            .atan()
            .to_degrees();
        assert!((lean - 45.0).abs() < 0.5, "lean {lean}°");
        assert!((bowl.mass() - 0.12).abs() < 1e-12);
        assert_eq!(bowl.parts[0].friction, OBJECT_FRICTION);
        assert!(
            bowl.parts[1..]
                .iter()
                .all(|p| p.friction == BOWL_PIECE_FRICTION)
        );
    }

    #[test]
    fn bowls_scale_like_the_other_objects_and_keep_their_masses() {
        for shape in [Shape::RoundedBowl, Shape::RectangularBowl] {
            let large = ObjectGeometry::new(shape, Size::Large);
            for size in [Size::Medium, Size::Small] {
                let scaled = ObjectGeometry::new(shape, size);
                for k in 0..3 {
                    let ratio = scaled.dimensions[k] / large.dimensions[k];
                    assert!((ratio - size.scale()).abs() < 1e-12);
                }
                // The reference's medium and small files give the pieces the same masses.
                assert_eq!(scaled.mass(), large.mass());
            }
        }
    }
}
