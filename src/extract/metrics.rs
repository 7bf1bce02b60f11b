//! The spatial metrics of one saved moment: a pure function from a [`SavedMoment`] (world frame)
//! and its attempt's [`RowContext`] to the registry's values, group by group.
//!
//! Every position is turned into the palm frame first, `p_palm = R_palmᵀ (p_world − palm_pos)`,
//! because that is the frame a hand-mounted sensor reports in. The values of a group are written
//! in the order of [`MetricGroup::columns`], so the registry's column names label them.

use crate::geometry::{self, Mat3, Vec3};
use crate::simulate::table::SavedMoment;
use crate::vocabulary::hand;
use crate::vocabulary::registry::{
    MetricGroup, PALM_RANGEFINDER_LIFT, RANGE_LOCATION_NONE, RANGE_LOCATION_THRESHOLD,
    RANGEFINDER_MAX_RANGE,
};

/// Number of palm rangefinders, which come first in the saved readings.
const PALM_RANGEFINDER_COUNT: usize = hand::PALM_RANGEFINDERS.len();
/// Readings per link kind (proximal or distal): two on each of the three fingers.
const LINK_RANGEFINDER_COUNT: usize = hand::FINGERS.len() * hand::LINK_RANGEFINDER_OFFSETS.len();

/// The floor of the finger triangle's area (m²) in the object ratios. The KG-3's geometry keeps
/// the real triangle above 9e-4 m²; the floor only keeps a degenerate hand-made input finite.
pub const TRIANGLE_AREA_FLOOR: f64 = 1e-6;

/// Where range_location points when no palm rangefinder reads under the threshold, palm frame.
pub const RANGE_LOCATION_MISS: Vec3 = RANGE_LOCATION_NONE;

/// What a row's metrics need besides its saved moment: fixed facts of the attempt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowContext {
    /// Full bounding-box extents of the object along its own axes (m).
    pub object_size: Vec3,
    /// The palm's pose when the attempt started (world frame; axes as columns).
    pub start_palm_pos: Vec3,
    pub start_palm_mat: Mat3,
}

/// A rangefinder reading as a sensor reports it: a miss (MuJoCo's −1), a reading beyond
/// [`RANGEFINDER_MAX_RANGE`] or a non-finite one reads the maximum range.
pub fn range_reading(raw: f64) -> f64 {
    if (0.0..=RANGEFINDER_MAX_RANGE).contains(&raw) {
        raw
    } else {
        RANGEFINDER_MAX_RANGE
    }
}

/// Angle (rad, in [0, π]) between palm +Y and `direction` projected onto the palm X–Y plane:
/// `acos([x, y, 0]·[0, 1, 0] / ‖[x, y, 0]‖)` (paper eq. 1); 0 when the projection is zero.
pub fn align_in_plane(direction: Vec3) -> f64 {
    angle_from_y(direction[0], direction[1])
}

/// Angle (rad, in [0, π]) between palm +Y and `direction` projected onto the palm Y–Z plane:
/// `acos([0, y, z]·[0, 1, 0] / ‖[0, y, z]‖)` (paper eq. 2); 0 when the projection is zero.
pub fn align_out_of_plane(direction: Vec3) -> f64 {
    angle_from_y(direction[2], direction[1])
}

fn angle_from_y(across: f64, along: f64) -> f64 {
    let length = across.hypot(along);
    if length == 0.0 {
        return 0.0;
    }
    // Rounding can push the cosine a hair past ±1.
    (along / length).clamp(-1.0, 1.0).acos()
}

/// The palm frame's hit point of each palm rangefinder that reads under the range_location
/// threshold.
pub fn palm_hit_points(readings: &[f64]) -> Vec<Vec3> {
    hand::PALM_RANGEFINDERS
        .iter()
        .zip(readings)
        .filter_map(|((_, site), &raw)| {
            let range = range_reading(raw);
            (range < RANGE_LOCATION_THRESHOLD)
                .then(|| [site[0], site[1] + PALM_RANGEFINDER_LIFT + range, site[2]])
        })
        .collect()
}

/// The object position estimated from the five palm rangefinders (palm frame): the mean of their
/// hit points, or [`RANGE_LOCATION_MISS`] when none reads under the threshold.
pub fn range_location(readings: &[f64]) -> Vec3 {
    let hits = palm_hit_points(readings);
    if hits.is_empty() {
        return RANGE_LOCATION_MISS;
    }
    let sum = hits
        .iter()
        .fold([0.0; 3], |acc, &hit| geometry::add(acc, hit));
    geometry::scale(sum, 1.0 / hits.len() as f64)
}

/// Orthographic silhouette area (m²) of a box with full extents `dims` along the unit axes
/// `axes` (the columns), seen along the unit direction `view` (all in one frame). A box's
/// silhouette is the sum of its three face areas, each weighted by how squarely it faces the
/// viewer.
pub fn box_silhouette_area(dims: Vec3, axes: &Mat3, view: Vec3) -> f64 {
    let faces = [dims[1] * dims[2], dims[0] * dims[2], dims[0] * dims[1]];
    (0..3)
        .map(|i| faces[i] * geometry::dot(view, [axes[i], axes[3 + i], axes[6 + i]]).abs())
        .sum()
}

/// Area (m²) of the triangle with corners `a`, `b`, `c`.
pub fn triangle_area(a: Vec3, b: Vec3, c: Vec3) -> f64 {
    0.5 * geometry::norm(geometry::cross(geometry::sub(b, a), geometry::sub(c, a)))
}

/// Joint readings clamped to their columns' ranges (the joint limits): a real joint stops at its
/// hard limit, where MuJoCo's soft limit lets it pass by a few mrad.
fn saturated(group: MetricGroup, joints: Vec3, out: &mut Vec<f64>) {
    out.extend(
        joints
            .iter()
            .zip(group.columns())
            .map(|(value, column)| value.clamp(column.range.0, column.range.1)),
    );
}

/// One moment seen from the palm.
struct PalmView<'a> {
    moment: &'a SavedMoment,
    context: &'a RowContext,
}

impl PalmView<'_> {
    fn to_palm(&self, world: Vec3) -> Vec3 {
        geometry::mat_t_vec(
            &self.moment.palm_mat,
            geometry::sub(world, self.moment.palm_pos),
        )
    }

    fn object(&self) -> Vec3 {
        self.to_palm(self.moment.object_pos)
    }

    /// Link `link` (0 proximal, 1 distal) centres of f1..f3 in the palm frame, flattened x, y, z.
    fn link_centres(&self, link: usize, out: &mut Vec<f64>) {
        for finger in &self.moment.link_centres {
            out.extend(self.to_palm(finger[link]));
        }
    }

    /// Centre-to-object and tip-to-object distances of link `link` of f1..f3.
    fn object_distances(&self, link: usize, out: &mut Vec<f64>) {
        let object = self.moment.object_pos;
        for (centres, tips) in self.moment.link_centres.iter().zip(&self.moment.link_tips) {
            out.push(geometry::norm(geometry::sub(centres[link], object)));
            out.push(geometry::norm(geometry::sub(tips[link], object)));
        }
    }

    /// The reference's top area (`kinova_gripper_env.py`:221-228 @ d2a2f04): seen from the palm
    /// centre, the triangles of f1's links with f2's (p1 d1, d1 d2, p2 d2) or with f3's (p1 d1,
    /// p3 d3, d1 d3), whichever pair spans more; p and d are link centres in the palm frame.
    fn top_area(&self) -> f64 {
        let link = |finger: usize, l: usize| self.to_palm(self.moment.link_centres[finger][l]);
        let origin = [0.0; 3];
        let (p1, d1) = (link(0, 0), link(0, 1));
        let (p2, d2) = (link(1, 0), link(1, 1));
        let (p3, d3) = (link(2, 0), link(2, 1));
        let shared = triangle_area(origin, p1, d1);
        let with_f2 = shared + triangle_area(origin, d1, d2) + triangle_area(origin, p2, d2);
        let with_f3 = shared + triangle_area(origin, p3, d3) + triangle_area(origin, d1, d3);
        with_f2.max(with_f3)
    }

    /// The object's silhouette seen along palm axis `axis`, over the proximal finger triangle
    /// (side, along X) or the reference's top area (top, along Z).
    fn object_ratio(&self, axis: usize) -> f64 {
        let object_axes = geometry::mat_mul(
            &geometry::transpose(&self.moment.palm_mat),
            &self.moment.object_mat,
        );
        let mut view = [0.0; 3];
        view[axis] = 1.0;
        let silhouette = box_silhouette_area(self.context.object_size, &object_axes, view);
        let area = if axis == 2 {
            self.top_area()
        } else {
            let [f1, f2, f3] = self.moment.link_centres.map(|finger| finger[0]);
            triangle_area(f1, f2, f3)
        };
        silhouette / area.max(TRIANGLE_AREA_FLOOR)
    }

    fn ranges(&self, readings: std::ops::Range<usize>, out: &mut Vec<f64>) {
        out.extend(
            self.moment.rangefinders[readings]
                .iter()
                .map(|&raw| range_reading(raw)),
        );
    }

    fn group(&self, group: MetricGroup, out: &mut Vec<f64>) {
        let m = self.moment;
        match group {
            MetricGroup::FingerPosProximal => self.link_centres(0, out),
            MetricGroup::FingerPosDistal => self.link_centres(1, out),
            MetricGroup::WristPos => {
                let moved = geometry::sub(m.palm_pos, self.context.start_palm_pos);
                out.extend(geometry::mat_t_vec(&self.context.start_palm_mat, moved));
            }
            MetricGroup::ObjPos => out.extend(self.object()),
            MetricGroup::HandSlides => saturated(group, m.slides, out),
            MetricGroup::JointProximal => saturated(group, m.proximal, out),
            MetricGroup::JointDistal => saturated(group, m.distal, out),
            MetricGroup::ObjSize => out.extend(self.context.object_size),
            MetricGroup::FingerObjDistProximal => self.object_distances(0, out),
            MetricGroup::FingerObjDistDistal => self.object_distances(1, out),
            MetricGroup::AlignInPlane => out.push(align_in_plane(self.object())),
            MetricGroup::AlignOutOfPlane => out.push(align_out_of_plane(self.object())),
            MetricGroup::RangePalm => self.ranges(0..PALM_RANGEFINDER_COUNT, out),
            MetricGroup::RangeProximal => {
                let start = PALM_RANGEFINDER_COUNT;
                self.ranges(start..start + LINK_RANGEFINDER_COUNT, out);
            }
            MetricGroup::RangeDistal => {
                let start = PALM_RANGEFINDER_COUNT + LINK_RANGEFINDER_COUNT;
                self.ranges(start..start + LINK_RANGEFINDER_COUNT, out);
            }
            MetricGroup::Gravity => {
                out.extend(geometry::mat_t_vec(&m.palm_mat, [0.0, 0.0, -1.0]));
            }
            MetricGroup::RangeLocation => {
                out.extend(range_location(&m.rangefinders[..PALM_RANGEFINDER_COUNT]));
            }
            MetricGroup::ObjRatioSide => out.push(self.object_ratio(0)),
            MetricGroup::ObjRatioTop => out.push(self.object_ratio(2)),
        }
    }
}

/// Appends the values of `groups` (in the order given; each group's values in its column
/// order) for one moment to `out`.
pub fn append_groups(
    groups: &[MetricGroup],
    moment: &SavedMoment,
    context: &RowContext,
    out: &mut Vec<f64>,
) {
    let view = PalmView { moment, context };
    for &group in groups {
        view.group(group, out);
    }
}

/// The values of one group for one moment, in the group's column order.
pub fn group_values(group: MetricGroup, moment: &SavedMoment, context: &RowContext) -> Vec<f64> {
    let mut out = Vec::with_capacity(group.value_count());
    append_groups(&[group], moment, context, &mut out);
    out
}

/// All 75 values for one moment, in registry order ([`crate::vocabulary::registry::all_columns`]).
pub fn compute(moment: &SavedMoment, context: &RowContext) -> Vec<f64> {
    let mut out = Vec::with_capacity(crate::vocabulary::registry::COLUMN_COUNT);
    append_groups(&MetricGroup::ALL, moment, context, &mut out);
    out
}
