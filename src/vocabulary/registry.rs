//! The metric-group registry: the single source of truth for the 19 feature groups the extract
//! stage computes, and for the 75 named columns (values) they hold, with each column's unit,
//! frame and physical range (the noise stage clamps noisy values to that range).
//!
//! # Frames
//! - **palm**: origin at the centre of the palm's front face. +Y points out of the palm along
//!   the approach direction (toward the grasped object); +X is the axis along which finger 1
//!   opposes fingers 2 and 3 (finger 1 sits at −X, fingers 2 and 3 at +X); +Z = X × Y, so
//!   finger 2 sits at −Z and finger 3 at +Z. Right-handed. A world point maps into it as
//!   `R_palmᵀ (p − palm_pos)`. The hand moves only along its slides, so the palm keeps its
//!   starting orientation through an attempt; `wrist_pos` uses the palm frame at the start.
//! - **world**: the simulation's world frame (+Z up, the table top at z = 0).
//! - **object**: origin at the object centre, along the object's own axes (its bounding box is
//!   axis-aligned in it; Z is the object's vertical axis as it stands on the table).
//! - **joint**: a joint angle, measured from the open hand (0 rad) toward closing.
//! - **none**: a frame-independent scalar (distance, angle, ratio).
//!
//! # Fingers and sensors
//! Fingers are `f1` (the single opposing finger), `f2` and `f3`. Each finger has a proximal
//! and a distal link; "mid" is the link's centre and "tip" its far end. Rangefinders report the
//! distance along their ray to the first surface hit, and [`RANGEFINDER_MAX_RANGE`] on a miss or
//! beyond that range (never −1, so every column stays a finite physical quantity). The five palm
//! rangefinders look along +Y from the palm centre and from the offsets
//! ±[`PALM_RANGEFINDER_OFFSET_X`] along X and ±[`PALM_RANGEFINDER_OFFSET_Z`] along Z; the link
//! rangefinders sit [`LINK_RANGEFINDER_POSITIONS`] along each link from its joint and look along
//! the link's inner normal (toward the grasp).

use std::f64::consts::PI;
use std::fmt::Write as _;

use super::hand;
use super::named_enum;

/// The reading of a rangefinder whose ray hits nothing (m); also its maximum reading. The
/// reference replaces MuJoCo's −1 by 6 (`kinova_gripper_env.py`:359-368 @ d2a2f04); it keeps
/// any longer reading as it is, which we clamp to 6 m so that every column has a physical range
/// (Equation 3's clamp needs one); a ray that long grazes the far table.
pub const RANGEFINDER_MAX_RANGE: f64 = 6.0;
/// range_location counts a palm rangefinder as seeing the object when it reads under this many
/// metres (the reference's `< 0.06`, `kinova_gripper_env.py`:231-252 @ d2a2f04).
pub const RANGE_LOCATION_THRESHOLD: f64 = 0.06;
/// range_location when no palm rangefinder reads under the threshold (palm frame, m): the
/// reference's `[0.2, 0.2, 0.2]` (same lines).
pub const RANGE_LOCATION_NONE: [f64; 3] = [0.2, 0.2, 0.2];
/// Offset of the ±X palm rangefinders from the palm centre (m), from the hand model.
pub const PALM_RANGEFINDER_OFFSET_X: f64 = hand::PALM_RANGEFINDERS[1].1[0];
/// Offset of the ±Z palm rangefinders from the palm centre (m), from the hand model.
pub const PALM_RANGEFINDER_OFFSET_Z: f64 = hand::PALM_RANGEFINDERS[3].1[2];
/// How far in front of the palm face (+Y, m) the palm rangefinder sites sit, so that their
/// rays start outside the palm box; a reading is measured from the site.
pub const PALM_RANGEFINDER_LIFT: f64 = 0.0005;
/// Distances of the two rangefinders on each finger link from the link's joint (m).
pub const LINK_RANGEFINDER_POSITIONS: [f64; 2] = hand::LINK_RANGEFINDER_OFFSETS;

/// Link centres in the palm frame (m). A link centre is at most the finger base's offset from
/// the palm centre (≤ 0.047 m) plus the proximal length and half the distal length (0.0665 m)
/// away, 0.114 m: every component lies within ±0.12 m.
pub const FINGER_POSITION_RANGE: (f64, f64) = (-0.12, 0.12);
/// The object centre in the palm frame (m). The object starts within 0.25 m of the palm, but a
/// knocked-over object rolls and may leave the 1.2 m table during closing; the table's far
/// corner (0.85 m from its centre) plus the palm's distance from the table centre stays under
/// 1.5 m.
pub const OBJECT_POSITION_RANGE: (f64, f64) = (-1.5, 1.5);
/// The wrist's displacement from its start (m): the slides move it at most
/// ‖(0.5, 0.5, 0.5)‖ = 0.87 m (their limits); ±0.9 m leaves room for the soft limits' give.
pub const WRIST_POSITION_RANGE: (f64, f64) = (-0.9, 0.9);
/// The hand's horizontal slide joints (m): their limits in the scene. Slide readings saturate
/// at the limits, as a real axis's would at its end stop (MuJoCo's soft limits let a joint pass
/// its limit by a fraction of a millimetre, which a hard stop does not).
pub const HAND_SLIDE_XY_RANGE: (f64, f64) = (hand::SLIDE_RANGES[0][0], hand::SLIDE_RANGES[0][1]);
/// The hand's vertical (lift) slide joint (m): it only moves up, at most 0.5 m; saturated at
/// its limits as the horizontal slides are.
pub const HAND_SLIDE_Z_RANGE: (f64, f64) = (hand::SLIDE_RANGES[2][0], hand::SLIDE_RANGES[2][1]);
/// Finger joints (rad): the KG-3's joint limit from open (0) to fully closed (2). Readings
/// saturate at the limits, as a real encoder's would at the hard stop (MuJoCo's soft limits let
/// a finger driven open pass 0 by a few mrad). The distal joint has the same limit; its
/// coupling normally holds it at half the proximal angle.
pub const JOINT_RANGE: (f64, f64) = (hand::FINGER_RANGE[0], hand::FINGER_RANGE[1]);
/// Object bounding-box extents (m): the tallest object (the large tall bottle) is 0.27 m.
pub const OBJECT_SIZE_RANGE: (f64, f64) = (0.0, 0.3);
/// Link-to-object distances (m): an object within [`OBJECT_POSITION_RANGE`] of the palm and a
/// link point within 0.15 m of it are under 2 m apart (an object still on the table is far
/// closer).
pub const DISTANCE_RANGE: (f64, f64) = (0.0, 2.0);
/// Angles between two directions (rad).
pub const ANGLE_RANGE: (f64, f64) = (0.0, PI);
/// Rangefinder readings (m): a miss reads the maximum.
pub const RANGEFINDER_RANGE: (f64, f64) = (0.0, RANGEFINDER_MAX_RANGE);
/// Components of a unit vector.
pub const UNIT_VECTOR_RANGE: (f64, f64) = (-1.0, 1.0);
/// range_location X (m): a mean of the palm rangefinders' X offsets, or the reference's 0.2 when
/// none sees the object.
pub const RANGE_LOCATION_X_RANGE: (f64, f64) = (-PALM_RANGEFINDER_OFFSET_X, RANGE_LOCATION_NONE[0]);
/// range_location Y (m): a hit lies between the sites and the threshold ahead of them, or the
/// reference's 0.2 when none sees the object.
pub const RANGE_LOCATION_Y_RANGE: (f64, f64) = (0.0, RANGE_LOCATION_NONE[1]);
/// range_location Z (m): a mean of the palm rangefinders' Z offsets, or the reference's 0.2 when
/// none sees the object.
pub const RANGE_LOCATION_Z_RANGE: (f64, f64) = (-PALM_RANGEFINDER_OFFSET_Z, RANGE_LOCATION_NONE[2]);
/// Object silhouette over finger-triangle area: the largest silhouette of any object's bounding
/// box (0.035 m², the large rounded bowl) over the smallest triangle the proximal link centres
/// can span (9.0e-4 m²) is under 39; the smallest ratio is above 0.4.
/// The top ratio's denominator, the reference's top area, stays above 1e-3 m², so it is under 35.
pub const RATIO_RANGE: (f64, f64) = (0.0, 50.0);

const PALM: &str = "palm";
const WORLD: &str = "world";
const OBJECT: &str = "object";
const JOINT: &str = "joint";
const NONE: &str = "none";

/// The physical unit of a metric column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Unit {
    Metre,
    Radian,
    Dimensionless,
    /// A component of a unit vector (dimensionless, in [−1, 1]).
    UnitVector,
}

impl Unit {
    /// The unit's symbol as shown in tables.
    pub const fn symbol(self) -> &'static str {
        match self {
            Unit::Metre => "m",
            Unit::Radian => "rad",
            Unit::Dimensionless => "1",
            Unit::UnitVector => "unit vector",
        }
    }
}

/// One value (column) the extract stage writes for every grasp attempt.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MetricColumn {
    /// `group.item`, e.g. `finger_pos_proximal.f1_x`.
    pub name: &'static str,
    pub unit: Unit,
    /// The frame the value is expressed in: "palm", "world", "object", "joint" or "none".
    pub frame: &'static str,
    /// The physical range `(min, max)`; the noise stage clamps noisy values to it.
    pub range: (f64, f64),
    pub description: &'static str,
}

impl MetricColumn {
    /// The part of the name before the dot: the group's name, e.g. `finger_pos_proximal`.
    pub fn group_name(&self) -> &'static str {
        self.name
            .split_once('.')
            .map_or(self.name, |(group, _)| group)
    }

    /// The part of the name after the group, e.g. `f1_x`.
    pub fn item(&self) -> &'static str {
        self.name
            .split_once('.')
            .map_or(self.name, |(_, item)| item)
    }
}

named_enum! {
    /// A feature group: the unit of feature selection (groups are kept or dropped whole).
    pub enum MetricGroup ("metric group") {
        /// Centre of each finger's proximal link, palm frame.
        FingerPosProximal = "finger_pos_proximal",
        /// Centre of each finger's distal link, palm frame.
        FingerPosDistal = "finger_pos_distal",
        /// Wrist (palm origin) displacement from its start, starting palm frame.
        WristPos = "wrist_pos",
        /// Object centre, palm frame.
        ObjPos = "obj_pos",
        /// The hand's three slide joints, world axes.
        HandSlides = "hand_slides",
        /// Proximal joint angle of each finger.
        JointProximal = "joint_proximal",
        /// Distal joint angle of each finger.
        JointDistal = "joint_distal",
        /// Extents of the object's bounding box.
        ObjSize = "obj_size",
        /// Distances from each proximal link's centre and tip to the object centre.
        FingerObjDistProximal = "finger_obj_dist_proximal",
        /// Distances from each distal link's centre and tip to the object centre.
        FingerObjDistDistal = "finger_obj_dist_distal",
        /// Approach-to-object angle within the palm's X–Y plane.
        AlignInPlane = "align_in_plane",
        /// Approach-to-object angle within the palm's Y–Z plane.
        AlignOutOfPlane = "align_out_of_plane",
        /// Five palm rangefinders looking along the approach axis.
        RangePalm = "range_palm",
        /// Two rangefinders on each proximal link.
        RangeProximal = "range_proximal",
        /// Two rangefinders on each distal link.
        RangeDistal = "range_distal",
        /// Gravity direction in the palm frame.
        Gravity = "gravity",
        /// Object position estimated from the five palm rangefinders, palm frame.
        RangeLocation = "range_location",
        /// Object silhouette seen along palm X over the finger triangle's area.
        ObjRatioSide = "obj_ratio_side",
        /// Object silhouette seen along palm Z over the finger triangle's area.
        ObjRatioTop = "obj_ratio_top",
    }
}

/// The groups that come from rangefinders: the default set the select stage drops in its
/// "without rangefinders" run, to measure what the rangefinders add.
pub const RANGEFINDER_GROUPS: [MetricGroup; 4] = [
    MetricGroup::RangePalm,
    MetricGroup::RangeProximal,
    MetricGroup::RangeDistal,
    MetricGroup::RangeLocation,
];

impl MetricGroup {
    /// A one-line description of what the group measures.
    pub const fn description(self) -> &'static str {
        match self {
            MetricGroup::FingerPosProximal => {
                "Centre of each finger's proximal link in the palm frame."
            }
            MetricGroup::FingerPosDistal => {
                "Centre of each finger's distal link in the palm frame."
            }
            MetricGroup::WristPos => {
                "Wrist (palm-frame origin) displacement from its starting position, in the starting palm frame."
            }
            MetricGroup::ObjPos => "Object centre in the palm frame.",
            MetricGroup::HandSlides => {
                "The hand's x, y and z slide joints (world axes), saturated at their limits."
            }
            MetricGroup::JointProximal => {
                "Proximal joint angle of each finger, saturated at the joint limits."
            }
            MetricGroup::JointDistal => {
                "Distal joint angle of each finger (coupled to half the proximal angle), saturated at the joint limits."
            }
            MetricGroup::ObjSize => "Full extents of the object's bounding box along its axes.",
            MetricGroup::FingerObjDistProximal => {
                "Distance from each proximal link's centre and tip to the object centre."
            }
            MetricGroup::FingerObjDistDistal => {
                "Distance from each distal link's centre and tip to the object centre."
            }
            MetricGroup::AlignInPlane => {
                "Angle between the approach axis and the palm-to-object direction in the palm's X-Y plane."
            }
            MetricGroup::AlignOutOfPlane => {
                "Angle between the approach axis and the palm-to-object direction in the palm's Y-Z plane."
            }
            MetricGroup::RangePalm => "Five palm rangefinders looking along the approach axis.",
            MetricGroup::RangeProximal => {
                "Rangefinders 20 mm and 30 mm along each proximal link, looking toward the grasp."
            }
            MetricGroup::RangeDistal => {
                "Rangefinders 20 mm and 30 mm along each distal link, looking toward the grasp."
            }
            MetricGroup::Gravity => "Direction of gravity as a unit vector in the palm frame.",
            MetricGroup::RangeLocation => {
                "Object position estimated from the palm rangefinders: the mean of their hit points in the palm frame, or (0, max range, 0) when none hits."
            }
            MetricGroup::ObjRatioSide => {
                "Object bounding-box silhouette seen along palm X (onto the palm Y-Z plane) over the area of the proximal-link triangle."
            }
            MetricGroup::ObjRatioTop => {
                "Object bounding-box silhouette seen along palm Z (onto the palm X-Y plane) over the area of the proximal-link triangle."
            }
        }
    }

    /// How many values (columns) the group holds, counted in the column table.
    pub fn value_count(self) -> usize {
        self.columns().len()
    }

    /// The group's columns, in their fixed order: the run of the column table whose names
    /// start with the group's name (the table lists the groups in [`MetricGroup::ALL`]'s order,
    /// which `tests/registry_groups.rs` checks).
    pub fn columns(self) -> &'static [MetricColumn] {
        let in_group = |column: &MetricColumn| column.group_name() == self.name();
        let start = COLUMNS.iter().position(in_group).unwrap_or(COLUMNS.len());
        let count = COLUMNS[start..].iter().take_while(|c| in_group(c)).count();
        &COLUMNS[start..start + count]
    }

    /// Whether the group comes from rangefinders (see [`RANGEFINDER_GROUPS`]).
    pub fn is_rangefinder(self) -> bool {
        RANGEFINDER_GROUPS.contains(&self)
    }
}

/// Total number of metric values per attempt.
pub const COLUMN_COUNT: usize = 75;

/// Every column, in group order (the order of [`MetricGroup::ALL`]).
pub fn all_columns() -> &'static [MetricColumn] {
    &COLUMNS
}

/// The group a column belongs to, or `None` if no such column exists.
pub fn group_of(column: &str) -> Option<MetricGroup> {
    let (group, _) = column.split_once('.')?;
    let group: MetricGroup = group.parse().ok()?;
    group
        .columns()
        .iter()
        .any(|known| known.name == column)
        .then_some(group)
}

/// The registry as a Markdown table (group, column, unit, frame, range, description), so the
/// documentation is generated from this file rather than kept in step by hand.
pub fn markdown_table() -> String {
    let mut table = String::from(
        "| group | column | unit | frame | range | description |\n|---|---|---|---|---|---|\n",
    );
    for group in MetricGroup::ALL {
        for column in group.columns() {
            // Writing to a String cannot fail.
            let _ = writeln!(
                table,
                "| {} | `{}` | {} | {} | [{}, {}] | {} |",
                group.name(),
                column.name,
                column.unit.symbol(),
                column.frame,
                format_bound(column.range.0),
                format_bound(column.range.1),
                column.description,
            );
        }
    }
    table
}

/// A range bound as the docs print it: at most four decimals, no trailing zeros.
pub fn format_bound(value: f64) -> String {
    let text = format!("{value:.4}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".to_owned()
    } else {
        text.to_owned()
    }
}

const fn column(
    name: &'static str,
    unit: Unit,
    frame: &'static str,
    range: (f64, f64),
    description: &'static str,
) -> MetricColumn {
    MetricColumn {
        name,
        unit,
        frame,
        range,
        description,
    }
}

use Unit::{Dimensionless, Metre, Radian, UnitVector};

// One line per column keeps the registry readable as a table.
#[rustfmt::skip]
static COLUMNS: [MetricColumn; COLUMN_COUNT] = [
    // finger_pos_proximal
    column("finger_pos_proximal.f1_x", Metre, PALM, FINGER_POSITION_RANGE, "Finger 1 proximal link centre, X."),
    column("finger_pos_proximal.f1_y", Metre, PALM, FINGER_POSITION_RANGE, "Finger 1 proximal link centre, Y."),
    column("finger_pos_proximal.f1_z", Metre, PALM, FINGER_POSITION_RANGE, "Finger 1 proximal link centre, Z."),
    column("finger_pos_proximal.f2_x", Metre, PALM, FINGER_POSITION_RANGE, "Finger 2 proximal link centre, X."),
    column("finger_pos_proximal.f2_y", Metre, PALM, FINGER_POSITION_RANGE, "Finger 2 proximal link centre, Y."),
    column("finger_pos_proximal.f2_z", Metre, PALM, FINGER_POSITION_RANGE, "Finger 2 proximal link centre, Z."),
    column("finger_pos_proximal.f3_x", Metre, PALM, FINGER_POSITION_RANGE, "Finger 3 proximal link centre, X."),
    column("finger_pos_proximal.f3_y", Metre, PALM, FINGER_POSITION_RANGE, "Finger 3 proximal link centre, Y."),
    column("finger_pos_proximal.f3_z", Metre, PALM, FINGER_POSITION_RANGE, "Finger 3 proximal link centre, Z."),
    // finger_pos_distal
    column("finger_pos_distal.f1_x", Metre, PALM, FINGER_POSITION_RANGE, "Finger 1 distal link centre, X."),
    column("finger_pos_distal.f1_y", Metre, PALM, FINGER_POSITION_RANGE, "Finger 1 distal link centre, Y."),
    column("finger_pos_distal.f1_z", Metre, PALM, FINGER_POSITION_RANGE, "Finger 1 distal link centre, Z."),
    column("finger_pos_distal.f2_x", Metre, PALM, FINGER_POSITION_RANGE, "Finger 2 distal link centre, X."),
    column("finger_pos_distal.f2_y", Metre, PALM, FINGER_POSITION_RANGE, "Finger 2 distal link centre, Y."),
    column("finger_pos_distal.f2_z", Metre, PALM, FINGER_POSITION_RANGE, "Finger 2 distal link centre, Z."),
    column("finger_pos_distal.f3_x", Metre, PALM, FINGER_POSITION_RANGE, "Finger 3 distal link centre, X."),
    column("finger_pos_distal.f3_y", Metre, PALM, FINGER_POSITION_RANGE, "Finger 3 distal link centre, Y."),
    column("finger_pos_distal.f3_z", Metre, PALM, FINGER_POSITION_RANGE, "Finger 3 distal link centre, Z."),
    // wrist_pos
    column("wrist_pos.x", Metre, PALM, WRIST_POSITION_RANGE, "Wrist displacement from its start, X of the starting palm frame."),
    column("wrist_pos.y", Metre, PALM, WRIST_POSITION_RANGE, "Wrist displacement from its start, Y of the starting palm frame (along the approach)."),
    column("wrist_pos.z", Metre, PALM, WRIST_POSITION_RANGE, "Wrist displacement from its start, Z of the starting palm frame."),
    // obj_pos
    column("obj_pos.x", Metre, PALM, OBJECT_POSITION_RANGE, "Object centre, X."),
    column("obj_pos.y", Metre, PALM, OBJECT_POSITION_RANGE, "Object centre, Y (distance ahead of the palm)."),
    column("obj_pos.z", Metre, PALM, OBJECT_POSITION_RANGE, "Object centre, Z."),
    // hand_slides
    column("hand_slides.x", Metre, WORLD, HAND_SLIDE_XY_RANGE, "Hand slide joint along world X, saturated at its limits."),
    column("hand_slides.y", Metre, WORLD, HAND_SLIDE_XY_RANGE, "Hand slide joint along world Y, saturated at its limits."),
    column("hand_slides.z", Metre, WORLD, HAND_SLIDE_Z_RANGE, "Hand lift slide joint along world Z, saturated at its limits."),
    // joint_proximal
    column("joint_proximal.f1", Radian, JOINT, JOINT_RANGE, "Finger 1 proximal joint angle, saturated at the joint limits."),
    column("joint_proximal.f2", Radian, JOINT, JOINT_RANGE, "Finger 2 proximal joint angle, saturated at the joint limits."),
    column("joint_proximal.f3", Radian, JOINT, JOINT_RANGE, "Finger 3 proximal joint angle, saturated at the joint limits."),
    // joint_distal
    column("joint_distal.f1", Radian, JOINT, JOINT_RANGE, "Finger 1 distal joint angle, saturated at the joint limits."),
    column("joint_distal.f2", Radian, JOINT, JOINT_RANGE, "Finger 2 distal joint angle, saturated at the joint limits."),
    column("joint_distal.f3", Radian, JOINT, JOINT_RANGE, "Finger 3 distal joint angle, saturated at the joint limits."),
    // obj_size
    column("obj_size.x", Metre, OBJECT, OBJECT_SIZE_RANGE, "Object extent along its X axis."),
    column("obj_size.y", Metre, OBJECT, OBJECT_SIZE_RANGE, "Object extent along its Y axis."),
    column("obj_size.z", Metre, OBJECT, OBJECT_SIZE_RANGE, "Object extent along its Z (vertical) axis."),
    // finger_obj_dist_proximal
    column("finger_obj_dist_proximal.f1_mid", Metre, NONE, DISTANCE_RANGE, "Finger 1 proximal link centre to object centre."),
    column("finger_obj_dist_proximal.f1_tip", Metre, NONE, DISTANCE_RANGE, "Finger 1 proximal link tip to object centre."),
    column("finger_obj_dist_proximal.f2_mid", Metre, NONE, DISTANCE_RANGE, "Finger 2 proximal link centre to object centre."),
    column("finger_obj_dist_proximal.f2_tip", Metre, NONE, DISTANCE_RANGE, "Finger 2 proximal link tip to object centre."),
    column("finger_obj_dist_proximal.f3_mid", Metre, NONE, DISTANCE_RANGE, "Finger 3 proximal link centre to object centre."),
    column("finger_obj_dist_proximal.f3_tip", Metre, NONE, DISTANCE_RANGE, "Finger 3 proximal link tip to object centre."),
    // finger_obj_dist_distal
    column("finger_obj_dist_distal.f1_mid", Metre, NONE, DISTANCE_RANGE, "Finger 1 distal link centre to object centre."),
    column("finger_obj_dist_distal.f1_tip", Metre, NONE, DISTANCE_RANGE, "Finger 1 distal link tip to object centre."),
    column("finger_obj_dist_distal.f2_mid", Metre, NONE, DISTANCE_RANGE, "Finger 2 distal link centre to object centre."),
    column("finger_obj_dist_distal.f2_tip", Metre, NONE, DISTANCE_RANGE, "Finger 2 distal link tip to object centre."),
    column("finger_obj_dist_distal.f3_mid", Metre, NONE, DISTANCE_RANGE, "Finger 3 distal link centre to object centre."),
    column("finger_obj_dist_distal.f3_tip", Metre, NONE, DISTANCE_RANGE, "Finger 3 distal link tip to object centre."),
    // align_in_plane, align_out_of_plane
    column("align_in_plane.angle", Radian, PALM, ANGLE_RANGE, "Angle from +Y to the palm-to-object direction projected on the palm X-Y plane."),
    column("align_out_of_plane.angle", Radian, PALM, ANGLE_RANGE, "Angle from +Y to the palm-to-object direction projected on the palm Y-Z plane."),
    // range_palm
    column("range_palm.centre", Metre, PALM, RANGEFINDER_RANGE, "Rangefinder at the palm centre, along +Y."),
    column("range_palm.x_pos", Metre, PALM, RANGEFINDER_RANGE, "Rangefinder 0.02 m toward +X from the palm centre, along +Y."),
    column("range_palm.x_neg", Metre, PALM, RANGEFINDER_RANGE, "Rangefinder 0.02 m toward -X from the palm centre, along +Y."),
    column("range_palm.z_pos", Metre, PALM, RANGEFINDER_RANGE, "Rangefinder 0.015 m toward +Z from the palm centre, along +Y."),
    column("range_palm.z_neg", Metre, PALM, RANGEFINDER_RANGE, "Rangefinder 0.015 m toward -Z from the palm centre, along +Y."),
    // range_proximal
    column("range_proximal.f1_20mm", Metre, NONE, RANGEFINDER_RANGE, "Rangefinder 0.02 m along finger 1's proximal link."),
    column("range_proximal.f1_30mm", Metre, NONE, RANGEFINDER_RANGE, "Rangefinder 0.03 m along finger 1's proximal link."),
    column("range_proximal.f2_20mm", Metre, NONE, RANGEFINDER_RANGE, "Rangefinder 0.02 m along finger 2's proximal link."),
    column("range_proximal.f2_30mm", Metre, NONE, RANGEFINDER_RANGE, "Rangefinder 0.03 m along finger 2's proximal link."),
    column("range_proximal.f3_20mm", Metre, NONE, RANGEFINDER_RANGE, "Rangefinder 0.02 m along finger 3's proximal link."),
    column("range_proximal.f3_30mm", Metre, NONE, RANGEFINDER_RANGE, "Rangefinder 0.03 m along finger 3's proximal link."),
    // range_distal
    column("range_distal.f1_20mm", Metre, NONE, RANGEFINDER_RANGE, "Rangefinder 0.02 m along finger 1's distal link."),
    column("range_distal.f1_30mm", Metre, NONE, RANGEFINDER_RANGE, "Rangefinder 0.03 m along finger 1's distal link."),
    column("range_distal.f2_20mm", Metre, NONE, RANGEFINDER_RANGE, "Rangefinder 0.02 m along finger 2's distal link."),
    column("range_distal.f2_30mm", Metre, NONE, RANGEFINDER_RANGE, "Rangefinder 0.03 m along finger 2's distal link."),
    column("range_distal.f3_20mm", Metre, NONE, RANGEFINDER_RANGE, "Rangefinder 0.02 m along finger 3's distal link."),
    column("range_distal.f3_30mm", Metre, NONE, RANGEFINDER_RANGE, "Rangefinder 0.03 m along finger 3's distal link."),
    // gravity
    column("gravity.x", UnitVector, PALM, UNIT_VECTOR_RANGE, "Gravity direction, X component."),
    column("gravity.y", UnitVector, PALM, UNIT_VECTOR_RANGE, "Gravity direction, Y component."),
    column("gravity.z", UnitVector, PALM, UNIT_VECTOR_RANGE, "Gravity direction, Z component."),
    // range_location
    column("range_location.x", Metre, PALM, RANGE_LOCATION_X_RANGE, "Mean X of the hit points of the palm rangefinders reading under 0.06 m (0.2 when none does)."),
    column("range_location.y", Metre, PALM, RANGE_LOCATION_Y_RANGE, "Mean Y of the hit points of the palm rangefinders reading under 0.06 m (0.2 when none does)."),
    column("range_location.z", Metre, PALM, RANGE_LOCATION_Z_RANGE, "Mean Z of the hit points of the palm rangefinders reading under 0.06 m (0.2 when none does)."),
    // obj_ratio_side, obj_ratio_top
    column("obj_ratio_side.ratio", Dimensionless, PALM, RATIO_RANGE, "Object bounding-box silhouette seen along palm X, over the proximal-link triangle's area."),
    column("obj_ratio_top.ratio", Dimensionless, PALM, RATIO_RANGE, "Object bounding-box silhouette seen along palm Z, over the open area the links span seen from the palm (the reference's top area)."),
];
