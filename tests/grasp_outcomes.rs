//! Known poses give the expected outcome, the protocol's rules hold, and the loop's shortcuts
//! (sensors read only when captured, lifts that end once decided) change no result.

use graspx::simulate::attempt::{LiftEnd, Protocol, run_attempt};
use graspx::simulate::plan::{AttemptKey, AttemptPlan, FingerCommand, FingerMotion};
use graspx::simulate::world::World;
use graspx::vocabulary::{Orientation, Shape, Size};

mod support;
use support::default_design as design;

fn key(shape: Shape, size: Size, orientation: Orientation, attempt: u64) -> AttemptKey {
    AttemptKey {
        shape,
        size,
        orientation,
        attempt,
    }
}

/// A plan without noise whose fingers all close at `speed` (rad/s).
fn steady(shape: Shape, offset: [f64; 3], speed: f64) -> (AttemptPlan, Protocol) {
    let design = design();
    let (mut plan, protocol) = design.setup(key(shape, Size::Medium, Orientation::Normal, 0));
    plan.tilt = [0.0; 3];
    plan.offset = offset;
    let closing = FingerCommand {
        motion: FingerMotion::Closing,
        speed: [speed; 3],
    };
    plan.start = closing;
    plan.closing = closing;
    (plan, protocol)
}

#[test]
fn a_centred_medium_cylinder_closed_steadily_is_lifted_and_the_lift_stops_at_the_height() {
    let (plan, protocol) = steady(Shape::Cylinder, [0.0; 3], 0.4);
    let mut world = World::new(Shape::Cylinder, Size::Medium, design().timestep).unwrap();
    let e = run_attempt(&mut world, Orientation::Normal, &plan, &protocol);
    assert!(!e.unstable, "warnings: {}", e.warnings);
    assert!(e.success, "object peaked at {:.3} m", e.object_peak_height);
    assert_eq!(e.end, LiftEnd::Success);
    // The attempt ends on the step the centre first reaches the height, not at the lift's end.
    assert!(
        (protocol.success_height..protocol.success_height + 0.002).contains(&e.object_peak_height),
        "peak {:.4} m",
        e.object_peak_height
    );
    assert!(
        e.lift_time < 0.8 * protocol.lift_duration,
        "{} s",
        e.lift_time
    );
    // Saved before the grasp completes: the palm is still clear of the cylinder.
    assert_eq!(e.closed.palm_contacts, 0);
}

#[test]
fn open_fingers_far_from_the_object_touch_nothing_and_closed_ones_touch_the_box() {
    let design = design();
    let mut world = World::new(Shape::Box, Size::Medium, design.timestep).unwrap();
    // Fingers that never move, 30 cm beside the box: no contact, the gap is large.
    let (mut plan, protocol) = design.setup(key(Shape::Box, Size::Medium, Orientation::Normal, 0));
    plan.tilt = [0.0; 3];
    plan.offset = [0.3, 0.0, 0.0];
    let still = FingerCommand {
        motion: FingerMotion::Closing,
        speed: [0.0; 3],
    };
    plan.start = still;
    plan.closing = still;
    let far = run_attempt(&mut world, Orientation::Normal, &plan, &protocol);
    assert_eq!(far.closed.finger_contacts + far.closed.palm_contacts, 0);
    assert!(far.closed.distal_gap > 0.05, "{}", far.closed.distal_gap);
    assert!(!far.success);
    // The same box centred, fingers closing fast for the whole measured second: they are on it.
    let mut closing = protocol;
    closing.close_duration = 3.0;
    let (plan, _) = steady(Shape::Box, [0.0; 3], 0.8);
    let on = run_attempt(&mut world, Orientation::Normal, &plan, &closing);
    assert!(
        on.closed.finger_contacts > 0,
        "{:?}",
        on.closed.finger_contacts
    );
    assert!(on.closed.distal_gap < 0.002, "{}", on.closed.distal_gap);
}

#[test]
fn sensors_read_only_when_captured_give_the_same_attempt_bit_for_bit() {
    let design = design();
    for (shape, orientation, attempt) in [
        (Shape::Hourglass, Orientation::Normal, 3),
        (Shape::Box, Orientation::TopDown, 5),
        (Shape::Vase, Orientation::Rotated, 1),
    ] {
        let (plan, protocol) = design.setup(key(shape, Size::Large, orientation, attempt));
        let mut lean = World::new(shape, Size::Large, design.timestep).unwrap();
        let mut sensing = World::sensing_every_step(shape, Size::Large, design.timestep).unwrap();
        let a = run_attempt(&mut lean, orientation, &plan, &protocol);
        let b = run_attempt(&mut sensing, orientation, &plan, &protocol);
        assert_eq!(a, b, "{shape} {orientation} attempt {attempt}");
        assert!(
            a.closed.rangefinders.iter().any(|&r| r >= 0.0),
            "some ray hits"
        );
    }
}

#[test]
fn ending_a_lift_once_decided_never_changes_a_label() {
    let design = design();
    let mut decided = 0;
    for shape in [Shape::Box, Shape::Hourglass, Shape::TallBottle] {
        let mut world = World::new(shape, Size::Small, design.timestep).unwrap();
        for orientation in Orientation::ALL {
            for attempt in 0..6 {
                let (plan, early) = design.setup(key(shape, Size::Small, orientation, attempt));
                let mut full = early;
                full.end_when_decided = false;
                let a = run_attempt(&mut world, orientation, &plan, &early);
                let b = run_attempt(&mut world, orientation, &plan, &full);
                assert_eq!(a.success, b.success, "{shape} {orientation} {attempt}");
                assert_eq!(a.closed, b.closed);
                assert!(a.steps <= b.steps);
                if a.end == LiftEnd::Decided {
                    decided += 1;
                    assert!(a.steps < b.steps);
                }
            }
        }
    }
    assert!(decided > 0, "the sample has lifts that end early");
}
