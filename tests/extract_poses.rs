//! Metrics of hand-placed poses: the hand put at a known pose in a real MuJoCo scene (nothing
//! simulated, only MuJoCo's kinematics and rangefinders), and the metrics checked against the
//! geometry of the pose.

use graspx::extract::metrics::{RowContext, compute, triangle_area};
use graspx::geometry;
use graspx::scene::pose;
use graspx::simulate::attempt::{Protocol, start_state};
use graspx::simulate::plan::{AttemptKey, AttemptPlan, FingerCommand, FingerMotion};
use graspx::simulate::table::SavedMoment;
use graspx::simulate::world::World;
use graspx::vocabulary::registry::{
    MetricGroup, PALM_RANGEFINDER_LIFT, RANGEFINDER_MAX_RANGE, all_columns,
};
use graspx::vocabulary::{Orientation, Shape, Size};

mod support;

/// The large tall bottle: a 0.066 m wide cylinder whose bounding-box centre sits in its body,
/// tall enough that the hand needs no lifting off the table in the side approaches.
const BOTTLE_RADIUS: f64 = 0.033;

/// The paper's protocol with the hand placed exactly where the test puts it (no back-off).
fn protocol() -> Protocol {
    let mut protocol = support::default_design().protocol;
    protocol.start_clearance = 0.0;
    protocol
}

/// A placed pose: the saved moment at the start and its metrics by column name.
struct Placed {
    moment: SavedMoment,
    values: Vec<f64>,
}

impl Placed {
    fn get(&self, name: &str) -> f64 {
        let index = all_columns()
            .iter()
            .position(|column| column.name == name)
            .unwrap_or_else(|| panic!("no column {name}"));
        self.values[index]
    }

    fn group(&self, group: MetricGroup) -> Vec<f64> {
        group
            .columns()
            .iter()
            .map(|column| self.get(column.name))
            .collect()
    }
}

/// Places the hand so that the object's centre is `ahead` metres in front of the palm face and
/// `across` metres along palm X, with the palm tilted by `tilt` (rad about palm x, y, z). The
/// top-down approach looks at the bottle's 0.135 m half-height, so it needs `ahead` > 0.135.
fn place(
    shape: Shape,
    orientation: Orientation,
    ahead: f64,
    across: f64,
    tilt: [f64; 3],
) -> Placed {
    let mut world = World::new(shape, Size::Large, 0.002).expect("scene compiles");
    let dims = world.object.dimensions;
    let depth = pose::nominal_depth(orientation, &world.object);
    let still = FingerCommand {
        motion: FingerMotion::Closing,
        speed: [0.0; 3],
    };
    let plan = AttemptPlan {
        seed: 0,
        key: AttemptKey {
            shape,
            size: Size::Large,
            orientation,
            attempt: 0,
        },
        tilt,
        offset: [across, ahead - depth, 0.0],
        start: still,
        closing: still,
    };
    let moment = SavedMoment::from(&start_state(&mut world, orientation, &plan, &protocol()));
    let context = RowContext {
        object_size: dims,
        start_palm_pos: moment.palm_pos,
        start_palm_mat: moment.palm_mat,
    };
    let values = compute(&moment, &context);
    Placed { moment, values }
}

fn assert_close(found: f64, expected: f64, tolerance: f64, what: &str) {
    assert!(
        (found - expected).abs() <= tolerance,
        "{what}: {found} vs {expected} (tolerance {tolerance})"
    );
}

#[test]
fn an_object_straight_ahead_is_aligned_at_its_distance() {
    let placed = place(Shape::TallBottle, Orientation::Normal, 0.10, 0.0, [0.0; 3]);
    assert_close(placed.get("obj_pos.x"), 0.0, 1e-9, "obj_pos.x");
    assert_close(placed.get("obj_pos.y"), 0.10, 1e-9, "obj_pos.y");
    assert_close(placed.get("obj_pos.z"), 0.0, 1e-9, "obj_pos.z");
    assert_close(
        placed.get("align_in_plane.angle"),
        0.0,
        1e-9,
        "in-plane angle",
    );
    assert_close(
        placed.get("align_out_of_plane.angle"),
        0.0,
        1e-9,
        "out-of-plane angle",
    );
    assert_eq!(
        placed.group(MetricGroup::WristPos),
        [0.0; 3],
        "the wrist has not moved"
    );
    assert_eq!(placed.group(MetricGroup::ObjSize), [0.066, 0.066, 0.27]);
}

#[test]
fn an_object_to_the_side_is_misaligned_by_its_bearing() {
    let placed = place(Shape::TallBottle, Orientation::Normal, 0.10, 0.05, [0.0; 3]);
    let bearing = (0.05f64 / 0.10).atan();
    assert_close(
        placed.get("align_in_plane.angle"),
        bearing,
        1e-9,
        "in-plane angle",
    );
    assert_close(
        placed.get("align_out_of_plane.angle"),
        0.0,
        1e-9,
        "out-of-plane angle",
    );
}

#[test]
fn palm_rangefinders_read_the_distance_to_the_near_face() {
    // 10 cm ahead of the open hand (its fingers lean out, clear of the rays): the centre ray and
    // the ±Z rays (along the bottle's axis) meet the near face at 0.10 m minus its radius.
    // 8 cm ahead, so the readings fall under range_location's 0.06 m threshold.
    let far = place(Shape::TallBottle, Orientation::Normal, 0.08, 0.0, [0.0; 3]);
    for name in ["range_palm.centre", "range_palm.z_pos", "range_palm.z_neg"] {
        assert_close(far.get(name), 0.08 - BOTTLE_RADIUS, 1e-3, name);
        assert_close(
            far.get(name),
            0.08 - BOTTLE_RADIUS - PALM_RANGEFINDER_LIFT,
            1e-6,
            name,
        );
    }
    // The ±X rays meet the curved face 2 cm off its crest, a little farther away, symmetrically.
    let offset = far.get("range_palm.x_pos");
    assert_close(offset, far.get("range_palm.x_neg"), 1e-6, "±X symmetry");
    assert!(
        offset > far.get("range_palm.centre") && offset < 0.08,
        "x ray: {offset}"
    );
    // The five hits average to a point straight ahead, between the crest and the centre.
    let location = far.group(MetricGroup::RangeLocation);
    assert!(
        location[0].abs() < 1e-6 && location[2].abs() < 1e-6,
        "{location:?}"
    );
    assert!(
        location[1] >= 0.08 - BOTTLE_RADIUS - 1e-6 && location[1] < 0.08,
        "{location:?}"
    );
}

#[test]
fn rays_that_hit_nothing_in_range_read_the_maximum_range() {
    // The object 15 cm to the side: the horizontal ±Z rays between the fingers see nothing.
    let placed = place(Shape::TallBottle, Orientation::Normal, 0.10, 0.15, [0.0; 3]);
    for (index, name) in [(3, "range_palm.z_pos"), (4, "range_palm.z_neg")] {
        let raw = placed.moment.rangefinders[index];
        assert!(
            !(0.0..=RANGEFINDER_MAX_RANGE).contains(&raw),
            "{name} raw {raw}"
        );
        assert_eq!(placed.get(name), RANGEFINDER_MAX_RANGE, "{name}");
    }
    // Every reading, palm or link: in-range raw values pass through, the rest read the maximum.
    let readings: Vec<f64> = [
        MetricGroup::RangePalm,
        MetricGroup::RangeProximal,
        MetricGroup::RangeDistal,
    ]
    .into_iter()
    .flat_map(|group| placed.group(group))
    .collect();
    for (raw, reading) in placed.moment.rangefinders.iter().zip(readings) {
        let expected = if (0.0..=RANGEFINDER_MAX_RANGE).contains(raw) {
            *raw
        } else {
            RANGEFINDER_MAX_RANGE
        };
        assert_eq!(reading, expected, "raw {raw}");
    }
}

#[test]
fn gravity_turns_with_the_hand() {
    let expected = [
        (Orientation::Normal, [0.0, 0.0, -1.0]),
        // Palm facing down: gravity points along the approach.
        (Orientation::TopDown, [0.0, 1.0, 0.0]),
        // Rolled 90° about the approach and pitched down: palm X points almost up, the approach
        // a little down, so gravity lies between −X and +Y.
        (
            Orientation::Rotated,
            [-pose::ROTATED_PITCH.cos(), pose::ROTATED_PITCH.sin(), 0.0],
        ),
    ];
    for (orientation, gravity) in expected {
        let placed = place(Shape::TallBottle, orientation, 0.20, 0.0, [0.0; 3]);
        let found = placed.group(MetricGroup::Gravity);
        for axis in 0..3 {
            assert_close(
                found[axis],
                gravity[axis],
                1e-12,
                &format!("{orientation} gravity[{axis}]"),
            );
        }
    }
    // Tilting the palm by 0.3 rad about its X axis turns gravity by 0.3 rad about palm X.
    let level = place(Shape::TallBottle, Orientation::Normal, 0.10, 0.0, [0.0; 3])
        .group(MetricGroup::Gravity);
    let tilted = place(
        Shape::TallBottle,
        Orientation::Normal,
        0.10,
        0.0,
        [0.3, 0.0, 0.0],
    )
    .group(MetricGroup::Gravity);
    let (level, tilted) = (
        [level[0], level[1], level[2]],
        [tilted[0], tilted[1], tilted[2]],
    );
    assert_close(geometry::norm(tilted), 1.0, 1e-12, "unit gravity");
    assert_close(
        geometry::dot(level, tilted).acos(),
        0.3,
        1e-9,
        "turned angle",
    );
    assert_close(tilted[0], 0.0, 1e-12, "gravity stays in the palm Y-Z plane");
}

#[test]
fn distances_match_positions_of_links_and_object() {
    let placed = place(
        Shape::TallBottle,
        Orientation::Rotated,
        0.09,
        0.02,
        [0.05, -0.05, 0.1],
    );
    let object = placed.group(MetricGroup::ObjPos);
    for (link, positions, distances) in [
        (
            0,
            MetricGroup::FingerPosProximal,
            MetricGroup::FingerObjDistProximal,
        ),
        (
            1,
            MetricGroup::FingerPosDistal,
            MetricGroup::FingerObjDistDistal,
        ),
    ] {
        let positions = placed.group(positions);
        let distances = placed.group(distances);
        for finger in 0..3 {
            let centre = [
                positions[3 * finger],
                positions[3 * finger + 1],
                positions[3 * finger + 2],
            ];
            let mid = geometry::norm(geometry::sub(centre, [object[0], object[1], object[2]]));
            let tip = geometry::norm(geometry::sub(
                placed.moment.link_tips[finger][link],
                placed.moment.object_pos,
            ));
            assert!(distances[2 * finger] >= 0.0 && distances[2 * finger + 1] >= 0.0);
            assert_close(
                distances[2 * finger],
                mid,
                1e-12,
                "mid distance from palm-frame positions",
            );
            assert_close(
                distances[2 * finger + 1],
                tip,
                1e-12,
                "tip distance from world positions",
            );
        }
    }
}

#[test]
fn object_ratios_compare_side_and_top_silhouettes_with_the_finger_triangle() {
    let [d, h] = [2.0 * BOTTLE_RADIUS, 0.27];
    for (orientation, side, top) in [
        // Side approach: along palm X (world X) the bottle shows depth × height; along palm Z
        // (world up) its footprint.
        (Orientation::Normal, d * h, d * d),
        // Top-down: palm X is world X, palm Z is world Y; both are side views of the bottle.
        (Orientation::TopDown, d * h, d * h),
        // Rolled and pitched: along palm X (nearly up) the footprint and a little of the side;
        // palm Z is world −X (a side view).
        (
            Orientation::Rotated,
            d * d * pose::ROTATED_PITCH.cos() + d * h * pose::ROTATED_PITCH.sin(),
            d * h,
        ),
    ] {
        let placed = place(Shape::TallBottle, orientation, 0.20, 0.0, [0.0; 3]);
        let [f1, f2, f3] = placed.moment.link_centres.map(|finger| finger[0]);
        let triangle = triangle_area(f1, f2, f3);
        assert!(triangle > 5e-4, "{orientation}: finger triangle {triangle}");
        assert_close(
            placed.get("obj_ratio_side.ratio"),
            side / triangle,
            1e-9,
            "side ratio",
        );
        // The top ratio's area is the reference's: the triangles of f1's links with f2's or
        // f3's seen from the palm centre, whichever pair spans more.
        let palm = |p: [f64; 3]| {
            geometry::mat_t_vec(
                &placed.moment.palm_mat,
                geometry::sub(p, placed.moment.palm_pos),
            )
        };
        let link = |f: usize, l: usize| palm(placed.moment.link_centres[f][l]);
        let o = [0.0; 3];
        let shared = triangle_area(o, link(0, 0), link(0, 1));
        let with_f2 = shared
            + triangle_area(o, link(0, 1), link(1, 1))
            + triangle_area(o, link(1, 0), link(1, 1));
        let with_f3 = shared
            + triangle_area(o, link(2, 0), link(2, 1))
            + triangle_area(o, link(0, 1), link(2, 1));
        assert_close(
            placed.get("obj_ratio_top.ratio"),
            top / with_f2.max(with_f3),
            1e-9,
            "top ratio",
        );
    }
}
