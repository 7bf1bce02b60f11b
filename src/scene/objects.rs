//! The eight grasp objects as unions of convex primitives, at the three sizes.
//!
//! Concave shapes (bowls, the vase's neck, the hourglass's waist) are built from several convex
//! geoms so that the concavity is real for MuJoCo's collision detection, not a convex hull.
//! Every object's body frame sits at the centre of its axis-aligned bounding box, with +Z up, so
//! "object position" is the bounding-box centre. Dimensions below are the large size (m);
//! medium and small scale every length by 0.85 and 0.70.

use crate::vocabulary::{Shape, Size};

/// Mass of every object (kg).
pub const OBJECT_MASS: f64 = 0.1;
/// Damping (N·s/m, N·m·s/rad) and armature of the object's free joint: the reference scenes'
/// default joint class applies to the object too (`j2s7s300_end_effector_v1_mbox.xml`:40 @
/// d2a2f04), which damps a released or slipping object.
pub const OBJECT_DAMPING: f64 = 0.2;
pub const OBJECT_ARMATURE: f64 = 0.01;
/// Friction of the object (sliding, torsional, rolling). MuJoCo takes the larger of two geoms'
/// frictions, so this gives 0.3 against the table and the hand's 1.0 against the fingers.
pub const OBJECT_FRICTION: [f64; 3] = [0.3, 0.005, 0.0001];

/// One convex piece of an object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Piece {
    /// An axis-aligned box: centre and half-extents.
    Box { centre: [f64; 3], half: [f64; 3] },
    /// A vertical cylinder: centre, radius and half-height.
    Cylinder {
        centre: [f64; 3],
        radius: f64,
        half_height: f64,
    },
    /// A box rotated about the vertical axis by `yaw` (rad).
    YawedBox {
        centre: [f64; 3],
        half: [f64; 3],
        yaw: f64,
    },
}

/// A scaled object: its pieces and bounding-box size, relative to its bounding-box centre.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectGeometry {
    pub shape: Shape,
    pub size: Size,
    pub pieces: Vec<Piece>,
    /// Bounding-box dimensions (x, y, z) in the object's frame (m).
    pub dimensions: [f64; 3],
}

/// Stacked vertical cylinders, given bottom-up as (radius, height): bottles, vases, hourglasses.
fn stack(sections: &[(f64, f64)]) -> (Vec<Piece>, [f64; 3]) {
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
            piece
        })
        .collect();
    (pieces, [2.0 * radius, 2.0 * radius, height])
}

/// A bowl with a flat floor and `walls` straight wall segments around a circle or a square.
fn bowl(width: f64, height: f64, wall: f64, round: bool) -> (Vec<Piece>, [f64; 3]) {
    let floor = wall;
    let mut pieces = Vec::new();
    let bottom = -height / 2.0;
    let wall_half_height = (height - floor) / 2.0;
    let wall_z = bottom + floor + wall_half_height;
    if round {
        pieces.push(Piece::Cylinder {
            centre: [0.0, 0.0, bottom + floor / 2.0],
            radius: width / 2.0,
            half_height: floor / 2.0,
        });
        let segments = 16;
        let radius = width / 2.0 - wall / 2.0;
        // Each segment covers its arc's chord plus a little overlap, so the ring has no gaps.
        let half_length = radius * (std::f64::consts::PI / segments as f64).tan() + wall / 2.0;
        for i in 0..segments {
            let angle = 2.0 * std::f64::consts::PI * i as f64 / segments as f64;
            pieces.push(Piece::YawedBox {
                centre: [radius * angle.cos(), radius * angle.sin(), wall_z],
                half: [wall / 2.0, half_length, wall_half_height],
                yaw: angle,
            });
        }
    } else {
        let half = width / 2.0;
        pieces.push(Piece::Box {
            centre: [0.0, 0.0, bottom + floor / 2.0],
            half: [half, half, floor / 2.0],
        });
        let inner = half - wall / 2.0;
        for (cx, cy, hx, hy) in [
            (inner, 0.0, wall / 2.0, half),
            (-inner, 0.0, wall / 2.0, half),
            (0.0, inner, half, wall / 2.0),
            (0.0, -inner, half, wall / 2.0),
        ] {
            pieces.push(Piece::Box {
                centre: [cx, cy, wall_z],
                half: [hx, hy, wall_half_height],
            });
        }
    }
    (pieces, [width, width, height])
}

fn large(shape: Shape) -> (Vec<Piece>, [f64; 3]) {
    match shape {
        Shape::Box => (
            vec![Piece::Box {
                centre: [0.0; 3],
                half: [0.025, 0.025, 0.06],
            }],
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
        Shape::RectangularBowl => bowl(0.173, 0.05, 0.006, false),
        Shape::RoundedBowl => bowl(0.178, 0.059, 0.006, true),
    }
}

fn scale_piece(piece: Piece, s: f64) -> Piece {
    let m = |v: [f64; 3]| [v[0] * s, v[1] * s, v[2] * s];
    match piece {
        Piece::Box { centre, half } => Piece::Box {
            centre: m(centre),
            half: m(half),
        },
        Piece::Cylinder {
            centre,
            radius,
            half_height,
        } => Piece::Cylinder {
            centre: m(centre),
            radius: radius * s,
            half_height: half_height * s,
        },
        Piece::YawedBox { centre, half, yaw } => Piece::YawedBox {
            centre: m(centre),
            half: m(half),
            yaw,
        },
    }
}

impl ObjectGeometry {
    /// The object of `shape` at `size`.
    pub fn new(shape: Shape, size: Size) -> Self {
        let s = size.scale();
        let (pieces, dims) = large(shape);
        ObjectGeometry {
            shape,
            size,
            pieces: pieces.into_iter().map(|p| scale_piece(p, s)).collect(),
            dimensions: [dims[0] * s, dims[1] * s, dims[2] * s],
        }
    }

    /// Radius (m) of the sphere about the bounding-box centre that holds the whole object.
    pub fn bounding_radius(&self) -> f64 {
        let [x, y, z] = self.dimensions;
        0.5 * (x * x + y * y + z * z).sqrt()
    }

    /// The object's body (free joint, inertia of a solid bounding cylinder/box, geoms) resting on
    /// the table with its bounding-box centre at `centre`.
    pub fn body_xml(&self, centre: [f64; 3]) -> String {
        let [dx, dy, dz] = self.dimensions;
        let m = OBJECT_MASS;
        let inertia = [
            m * (dy * dy + dz * dz) / 12.0,
            m * (dx * dx + dz * dz) / 12.0,
            m * (dx * dx + dy * dy) / 12.0,
        ];
        let f = OBJECT_FRICTION;
        let mut out = format!(
            "    <body name=\"object\" pos=\"{} {} {}\">\n      <joint name=\"object\" type=\"free\" damping=\"{OBJECT_DAMPING}\" armature=\"{OBJECT_ARMATURE}\"/>\n      <inertial pos=\"0 0 0\" mass=\"{m}\" diaginertia=\"{} {} {}\"/>\n",
            centre[0], centre[1], centre[2], inertia[0], inertia[1], inertia[2]
        );
        for (i, piece) in self.pieces.iter().enumerate() {
            let common = format!(
                "name=\"object_{i}\" condim=\"3\" friction=\"{} {} {}\" rgba=\"0.85 0.55 0.2 1\" mass=\"0\"",
                f[0], f[1], f[2]
            );
            let geom = match *piece {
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
                Piece::YawedBox {
                    centre: c,
                    half: h,
                    yaw,
                } => format!(
                    "<geom {common} type=\"box\" pos=\"{} {} {}\" size=\"{} {} {}\" euler=\"0 0 {yaw}\"/>",
                    c[0], c[1], c[2], h[0], h[1], h[2]
                ),
            };
            out.push_str("      ");
            out.push_str(&geom);
            out.push('\n');
        }
        out.push_str("    </body>\n");
        out
    }
}
