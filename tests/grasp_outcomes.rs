//! Known poses give the expected outcome: the physics of the hand is not a coin toss.

use graspx::simulate::attempt::{Protocol, run_attempt};
use graspx::simulate::plan::{AttemptPlan, FingerMotion};
use graspx::simulate::world::World;
use graspx::vocabulary::{Orientation, Shape, Size};

fn protocol() -> Protocol {
    Protocol {
        close_duration: 1.0,
        lift_speed: 0.2,
        lift_duration: 1.5,
        success_height: 0.195,
        near_contact_distance: 0.05,
        max_depth_offset: 0.0255,
    }
}

fn steady(offset: [f64; 3]) -> AttemptPlan {
    AttemptPlan {
        seed: 0,
        attempt: 0,
        tilt: [0.0; 3],
        offset,
        motion: FingerMotion::Closing,
        finger_speed: [1.0; 3],
    }
}

#[test]
fn a_centred_medium_cylinder_closed_steadily_is_lifted() {
    let mut world = World::new(Shape::Cylinder, Size::Medium, 0.002).unwrap();
    let e = run_attempt(
        &mut world,
        Orientation::Normal,
        &steady([0.0; 3]),
        &protocol(),
    );
    assert!(!e.unstable, "warnings: {}", e.warnings);
    assert!(e.success, "object rose only {:.3} m", e.object_rise);
    assert!(
        e.object_rise > 0.25,
        "held objects follow the 0.3 m lift: {:.3}",
        e.object_rise
    );
}

#[test]
fn an_object_out_of_reach_stays_on_the_table() {
    let mut world = World::new(Shape::Cylinder, Size::Medium, 0.002).unwrap();
    // 15 cm to the side of the grasp axis: no finger can touch it.
    let e = run_attempt(
        &mut world,
        Orientation::Normal,
        &steady([0.15, 0.0, 0.0]),
        &protocol(),
    );
    assert!(!e.success);
    assert!(
        e.object_rise.abs() < 0.01,
        "untouched object moved {:.3} m",
        e.object_rise
    );
}

#[test]
fn fingers_closing_for_one_second_move_by_their_commanded_speed() {
    let mut world = World::new(Shape::Cylinder, Size::Medium, 0.002).unwrap();
    let e = run_attempt(
        &mut world,
        Orientation::Normal,
        &steady([0.15, 0.0, 0.0]),
        &protocol(),
    );
    for f in 0..3 {
        // Free fingers (object out of reach) approach 1.0 rad/s within the actuator's lag.
        assert!(
            (0.8..1.02).contains(&e.closed.proximal[f]),
            "f{}: {}",
            f + 1,
            e.closed.proximal[f]
        );
        assert!(
            (e.closed.distal[f] - 0.5 * e.closed.proximal[f]).abs() < 0.02,
            "coupling"
        );
    }
}
