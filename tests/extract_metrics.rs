//! The metric formulas on hand-made inputs: degenerate cases, the miss conventions and the
//! silhouette geometry, plus the registry's constants against the hand model they describe.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use graspx::extract::metrics::{
    RANGE_LOCATION_MISS, align_in_plane, align_out_of_plane, box_silhouette_area, palm_hit_points,
    range_location, range_reading, triangle_area,
};
use graspx::geometry::{self, IDENTITY};
use graspx::vocabulary::hand;
use graspx::vocabulary::registry::{
    LINK_RANGEFINDER_POSITIONS, MetricGroup, PALM_RANGEFINDER_LIFT, PALM_RANGEFINDER_OFFSET_X,
    PALM_RANGEFINDER_OFFSET_Z, RANGEFINDER_MAX_RANGE,
};

fn close(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance
}

#[test]
fn alignment_angles_follow_the_paper_equations() {
    assert_eq!(align_in_plane([0.0, 0.1, 0.0]), 0.0);
    assert_eq!(align_out_of_plane([0.0, 0.1, 0.0]), 0.0);
    // 45° to the side in the X-Y plane; the Z component does not enter eq. 1.
    assert!(close(align_in_plane([0.1, 0.1, 0.3]), FRAC_PI_4, 1e-12));
    assert!(close(align_in_plane([-0.1, 0.1, -0.3]), FRAC_PI_4, 1e-12));
    // Eq. 2 ignores X.
    assert!(close(
        align_out_of_plane([0.3, 0.1, -0.1]),
        FRAC_PI_4,
        1e-12
    ));
    assert!(close(align_in_plane([0.2, 0.0, 0.0]), FRAC_PI_2, 1e-12));
    assert!(close(align_out_of_plane([0.0, -0.2, 0.0]), PI, 1e-12));
}

#[test]
fn alignment_of_a_zero_length_projection_is_zero() {
    // On the palm's Z axis: no in-plane direction; on its X axis: no out-of-plane direction.
    assert_eq!(align_in_plane([0.0, 0.0, 0.2]), 0.0);
    assert_eq!(align_out_of_plane([0.2, 0.0, 0.0]), 0.0);
    assert_eq!(align_in_plane([0.0; 3]), 0.0);
    assert_eq!(align_out_of_plane([0.0; 3]), 0.0);
}

#[test]
fn misses_and_far_readings_read_the_maximum_range() {
    assert_eq!(
        RANGEFINDER_MAX_RANGE, 6.0,
        "the reference's reading of a miss"
    );
    assert_eq!(range_reading(-1.0), RANGEFINDER_MAX_RANGE);
    assert_eq!(range_reading(7.3), RANGEFINDER_MAX_RANGE);
    assert_eq!(range_reading(0.73), 0.73);
    assert_eq!(range_reading(f64::NAN), RANGEFINDER_MAX_RANGE);
    assert_eq!(range_reading(0.123), 0.123);
    assert_eq!(range_reading(0.0), 0.0);
    assert_eq!(range_reading(RANGEFINDER_MAX_RANGE), RANGEFINDER_MAX_RANGE);
}

#[test]
fn range_location_is_the_mean_hit_point_or_the_declared_miss() {
    // Readings at or beyond the reference's 0.06 m threshold do not count.
    assert_eq!(
        range_location(&[-1.0, 0.06, 0.9, -1.0, 0.5]),
        RANGE_LOCATION_MISS
    );
    assert_eq!(RANGE_LOCATION_MISS, [0.2, 0.2, 0.2]);

    // Only the centre sensor sees the object, 0.01 m ahead of its site.
    let centre = range_location(&[0.01, -1.0, -1.0, -1.0, -1.0]);
    assert!(close(centre[0], 0.0, 1e-15));
    assert!(close(centre[1], 0.01 + PALM_RANGEFINDER_LIFT, 1e-15));
    assert!(close(centre[2], 0.0, 1e-15));

    // x_pos at 0.01 and z_neg at 0.02: the mean of their two hit points.
    let two = range_location(&[-1.0, 0.01, 0.7, -1.0, 0.02]);
    assert!(
        close(two[0], PALM_RANGEFINDER_OFFSET_X / 2.0, 1e-15),
        "{two:?}"
    );
    assert!(
        close(two[1], 0.015 + PALM_RANGEFINDER_LIFT, 1e-15),
        "{two:?}"
    );
    assert!(
        close(two[2], -PALM_RANGEFINDER_OFFSET_Z / 2.0, 1e-15),
        "{two:?}"
    );
    assert_eq!(palm_hit_points(&[-1.0, 0.01, 0.7, -1.0, 0.02]).len(), 2);
}

#[test]
fn box_silhouettes_are_face_areas_weighted_by_their_facing() {
    let dims = [0.05, 0.08, 0.12];
    // Along each axis an axis-aligned box shows its face across that axis.
    assert!(close(
        box_silhouette_area(dims, &IDENTITY, [1.0, 0.0, 0.0]),
        0.08 * 0.12,
        1e-15
    ));
    assert!(close(
        box_silhouette_area(dims, &IDENTITY, [0.0, 1.0, 0.0]),
        0.05 * 0.12,
        1e-15
    ));
    assert!(close(
        box_silhouette_area(dims, &IDENTITY, [0.0, 0.0, 1.0]),
        0.05 * 0.08,
        1e-15
    ));
    // A square prism turned 45° about its axis shows its diagonal: √2 times its face.
    let turned = geometry::axis_angle([0.0, 0.0, 1.0], FRAC_PI_4);
    let square = [0.05, 0.05, 0.12];
    let seen = box_silhouette_area(square, &turned, [1.0, 0.0, 0.0]);
    assert!(close(seen, 2f64.sqrt() * 0.05 * 0.12, 1e-12), "{seen}");
    // Turning the box by 90° swaps the faces seen along X and Y.
    let quarter = geometry::axis_angle([0.0, 0.0, 1.0], FRAC_PI_2);
    let swapped = box_silhouette_area(dims, &quarter, [1.0, 0.0, 0.0]);
    assert!(close(swapped, 0.05 * 0.12, 1e-12), "{swapped}");
}

#[test]
fn triangle_area_is_half_the_cross_product() {
    let area = triangle_area([0.0, 0.0, 0.0], [0.04, 0.0, 0.0], [0.0, 0.0, 0.05]);
    assert!(close(area, 0.001, 1e-15));
    assert_eq!(
        triangle_area([0.0; 3], [0.1, 0.0, 0.0], [0.2, 0.0, 0.0]),
        0.0
    );
}

#[test]
fn registry_sensor_constants_describe_the_hand_model() {
    assert_eq!(LINK_RANGEFINDER_POSITIONS, hand::LINK_RANGEFINDER_OFFSETS);
    let sites = hand::PALM_RANGEFINDERS;
    assert_eq!(
        sites.map(|(label, _)| label),
        ["centre", "x_pos", "x_neg", "z_pos", "z_neg"]
    );
    assert_eq!(sites[1].1, [PALM_RANGEFINDER_OFFSET_X, 0.0, 0.0]);
    assert_eq!(sites[2].1, [-PALM_RANGEFINDER_OFFSET_X, 0.0, 0.0]);
    assert_eq!(sites[3].1, [0.0, 0.0, PALM_RANGEFINDER_OFFSET_Z]);
    assert_eq!(sites[4].1, [0.0, 0.0, -PALM_RANGEFINDER_OFFSET_Z]);
    // The palm sites sit PALM_RANGEFINDER_LIFT in front of the palm face in the generated MJCF.
    let xml = graspx::scene::hand::body_xml([0.0; 3], [1.0, 0.0, 0.0, 0.0]);
    assert!(
        xml.contains(&format!(
            "name=\"range_palm_centre\" class=\"rangefinder\" pos=\"0 {PALM_RANGEFINDER_LIFT} 0\""
        )),
        "{xml}"
    );
    // The registry's rangefinder columns follow the saved readings' order.
    let names = hand::rangefinder_names();
    let columns: Vec<String> = [
        MetricGroup::RangePalm,
        MetricGroup::RangeProximal,
        MetricGroup::RangeDistal,
    ]
    .iter()
    .flat_map(|group| {
        group
            .columns()
            .iter()
            .map(|column| column.name.replace('.', "_"))
    })
    .collect();
    assert_eq!(columns.len(), names.len());
    assert_eq!(
        columns, names,
        "range_<link>.<item> is sensor range_<link>_<item>"
    );
}

#[test]
fn finger_positions_fit_the_declared_range_at_any_joint_angle() {
    // A link centre lies within base offset + proximal length + half the distal length of the
    // palm centre, whatever the joints do.
    let reach = hand::PROXIMAL_LENGTH + hand::DISTAL_LENGTH / 2.0;
    let (min, max) = MetricGroup::FingerPosDistal.columns()[0].range;
    for finger in 0..hand::FINGERS.len() {
        let farthest = geometry::norm(hand::finger_base(finger)) + reach;
        assert!(farthest < max && -farthest > min, "{farthest}");
    }
}
