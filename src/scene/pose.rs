//! Where the hand starts: the three approach orientations, tilt noise and the object offset,
//! turned into the palm frame's world pose.
//!
//! The object stands on the table (top at z = 0) with its bounding-box centre above the origin.
//! The hand is placed so that a target point of the object lies straight ahead of the palm
//! (palm +Y), at a stand-off that keeps the palm clear of the object for every offset drawn; it is
//! then raised, if needed, so that no part of the open hand starts below the table. Top down, the
//! stand-off is the reference's: the palm starts at [`TOP_DOWN_PALM_HEIGHT`] whatever the object,
//! and the attempt backs the hand off only if that start touches the object
//! (`simulate::attempt`'s `place_hand`).

use super::objects::ObjectGeometry;
use crate::geometry::{self, Mat3, Vec3};
use crate::vocabulary::hand;
use crate::vocabulary::{Orientation, Size};

/// Gap between the palm face and the object's near side at zero offset (m).
pub const CLEARANCE: f64 = 0.01;
/// Lowest height any part of the open hand may start at (m above the table).
pub const TABLE_CLEARANCE: f64 = 0.004;

/// Height (m above the table) of the palm-frame origin at the reference's top-down start, by
/// size. The reference sets `Z` = 0.15, 0.14, 0.13 m for large, medium and small objects and
/// moves its hand's slides to `Tfw·[-0.005, -0.155, Z + 0.06]` (`kinova_gripper_env.py`:840-851
/// @ d2a2f04), which, run in MuJoCo on its bowl scenes with the top-down `[0, 0, 0]` pose,
/// puts the palm rangefinder site `palm` (our palm-frame origin, [`hand::REFERENCE_PALM_ORIGIN`])
/// at these heights, 0.8-0.9 mm below `Z`, the wrist 0.11 m above them. With the hand open the
/// reference's fingertips are then 3.8, 3.7 and 3.5 cm above its round bowl's rim.
pub const TOP_DOWN_PALM_HEIGHT: [f64; 3] = [0.1491, 0.1392, 0.1292];

/// The reference's top-down palm height for `size`.
pub fn top_down_palm_height(size: Size) -> f64 {
    match size {
        Size::Large => TOP_DOWN_PALM_HEIGHT[0],
        Size::Medium => TOP_DOWN_PALM_HEIGHT[1],
        Size::Small => TOP_DOWN_PALM_HEIGHT[2],
    }
}

/// How far (rad) the rotated approach points below the horizontal: the reference's rotated pose
/// is its top-down pose turned by 1.2 rad about the palm's Z axis, so π/2 − 1.2.
pub const ROTATED_PITCH: f64 = std::f64::consts::FRAC_PI_2 - 1.2;

/// The nominal palm orientation (palm axes as columns, in world coordinates). Normal and
/// top-down are the reference's `[-1.57, 0, -1.57]` and `[0, 0, 0]` Euler poses of
/// `j2s7s300_link_7` (`kinova_gripper_env.py`:823-830 @ d2a2f04), up to a turn of the world
/// about the vertical, which changes nothing for an object standing on the table.
pub fn nominal_rotation(orientation: Orientation) -> Mat3 {
    match orientation {
        // Side approach along world +Y, fingers opposing horizontally.
        Orientation::Normal => geometry::IDENTITY,
        // Palm facing down, fingers opposing along world X.
        Orientation::TopDown => {
            geometry::from_columns([1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0])
        }
        // Side approach rolled 90° about the approach axis (f1 below, f2/f3 above) and pitched
        // down: the reference's `[-1.2, 0, 0]` Euler pose (`kinova_gripper_env.py`:823-830 @
        // d2a2f04) tilts the approach ROTATED_PITCH below horizontal.
        Orientation::Rotated => {
            let (down, up) = (ROTATED_PITCH.sin(), ROTATED_PITCH.cos());
            geometry::from_columns([0.0, down, up], [0.0, up, -down], [-1.0, 0.0, 0.0])
        }
    }
}

/// The palm rotation after tilting the nominal pose about the palm's own x, y, z axes (rad).
pub fn tilted_rotation(orientation: Orientation, tilt: Vec3) -> Mat3 {
    let r = nominal_rotation(orientation);
    let tilt_x = geometry::axis_angle([1.0, 0.0, 0.0], tilt[0]);
    let tilt_y = geometry::axis_angle([0.0, 1.0, 0.0], tilt[1]);
    let tilt_z = geometry::axis_angle([0.0, 0.0, 1.0], tilt[2]);
    geometry::mat_mul(
        &r,
        &geometry::mat_mul(&tilt_x, &geometry::mat_mul(&tilt_y, &tilt_z)),
    )
}

/// Points of the open hand (palm box corners, finger joints and tips) in the palm frame.
fn open_hand_points() -> Vec<Vec3> {
    let mut points = Vec::new();
    let h = hand::PALM_HALF;
    for sx in [-1.0, 1.0] {
        for sy in [0.0, -2.0] {
            for sz in [-1.0, 1.0] {
                points.push([sx * h[0], sy * h[1], sz * h[2]]);
            }
        }
    }
    for finger in 0..hand::FINGERS.len() {
        let base = hand::finger_base(finger);
        let direction = hand::open_link_direction(finger);
        let reach = hand::PROXIMAL_LENGTH + hand::DISTAL_LENGTH + hand::PROXIMAL_RADIUS;
        points.push(base);
        points.push(geometry::add(base, geometry::scale(direction, reach)));
    }
    points
}

/// The starting pose of the palm frame in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PalmPose {
    /// World position of the palm frame's origin (the palm face centre), m.
    pub position: Vec3,
    /// Palm axes as columns, world coordinates.
    pub rotation: Mat3,
}

/// How far ahead of the palm (palm-frame y, m) the object's centre sits at an offset of zero.
/// Top down: from the reference's palm height ([`TOP_DOWN_PALM_HEIGHT`]) to the object's centre,
/// whatever the object (a tall one overlaps the hand there, which the attempt's back-off
/// resolves). Otherwise: half the bounding box's depth along the approach, plus [`CLEARANCE`].
pub fn nominal_depth(orientation: Orientation, object: &ObjectGeometry) -> f64 {
    let dimensions = object.dimensions;
    if orientation == Orientation::TopDown {
        return top_down_palm_height(object.size) - dimensions[2] / 2.0;
    }
    let approach = geometry::mat_vec(&nominal_rotation(orientation), [0.0, 1.0, 0.0]);
    let half_depth = 0.5
        * (approach[0].abs() * dimensions[0]
            + approach[1].abs() * dimensions[1]
            + approach[2].abs() * dimensions[2]);
    half_depth + CLEARANCE
}

/// Places the palm for `object` standing on the table. `offset` moves the object relative to
/// the nominal target, in the palm frame (m); `max_depth_offset` is the largest |offset.y| the
/// experiment can draw, which the stand-off absorbs.
pub fn place_palm(
    orientation: Orientation,
    object: &ObjectGeometry,
    tilt: Vec3,
    offset: Vec3,
    max_depth_offset: f64,
) -> PalmPose {
    let dimensions = object.dimensions;
    let rotation = tilted_rotation(orientation, tilt);
    let centre = [0.0, 0.0, dimensions[2] / 2.0];
    let target_in_palm = [
        offset[0],
        nominal_depth(orientation, object) + max_depth_offset + offset[1],
        offset[2],
    ];
    let mut position = geometry::sub(centre, geometry::mat_vec(&rotation, target_in_palm));
    let lowest = open_hand_points()
        .into_iter()
        .map(|p| geometry::add(position, geometry::mat_vec(&rotation, p))[2])
        .fold(f64::INFINITY, f64::min);
    if lowest < TABLE_CLEARANCE {
        position[2] += TABLE_CLEARANCE - lowest;
    }
    PalmPose { position, rotation }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nominal_rotations_are_proper_rotations() {
        for o in Orientation::ALL {
            let m = nominal_rotation(o);
            let det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6])
                + m[2] * (m[3] * m[7] - m[4] * m[6]);
            assert!((det - 1.0).abs() < 1e-12, "{o:?} det {det}");
        }
    }

    use crate::vocabulary::Shape;

    #[test]
    fn top_down_palm_faces_the_table_at_the_reference_height() {
        for size in Size::ALL {
            for shape in [Shape::Box, Shape::RoundedBowl, Shape::TallBottle] {
                let object = ObjectGeometry::new(shape, size);
                let pose = place_palm(Orientation::TopDown, &object, [0.0; 3], [0.0; 3], 0.0);
                let approach = geometry::mat_vec(&pose.rotation, [0.0, 1.0, 0.0]);
                assert!((approach[2] + 1.0).abs() < 1e-12);
                // The reference's Z (0.15, 0.14, 0.13 m) less its 0.8-0.9 mm palm-site offset.
                let z = top_down_palm_height(size);
                assert!((pose.position[2] - z).abs() < 1e-12, "{shape:?} {size:?}");
                let reference_z = match size {
                    Size::Large => 0.15,
                    Size::Medium => 0.14,
                    Size::Small => 0.13,
                };
                assert!((reference_z - z - 0.00085).abs() < 0.0001, "{size:?}: {z}");
            }
        }
    }

    #[test]
    fn no_part_of_the_open_hand_starts_below_the_table() {
        let object = ObjectGeometry::new(Shape::RectangularBowl, Size::Small);
        for o in Orientation::ALL {
            let pose = place_palm(o, &object, [0.1, -0.1, 0.1], [0.0; 3], 0.03);
            for p in open_hand_points() {
                let z = geometry::add(pose.position, geometry::mat_vec(&pose.rotation, p))[2];
                assert!(z >= TABLE_CLEARANCE - 1e-9, "{o:?}: point at z = {z}");
            }
        }
    }
}
