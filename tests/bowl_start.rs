//! The bowls as MuJoCo builds them (the reference's per-piece masses) and the top-down start at
//! the reference's height: kept where the open hand does not touch the object, backed off to the
//! start clearance where it would.

use graspx::scene::{self, SceneSpec, pose};
use graspx::simulate::attempt::start_state;
use graspx::simulate::plan::{AttemptKey, AttemptPlan, FingerCommand, FingerMotion};
use graspx::simulate::table::SavedMoment;
use graspx::simulate::world::World;
use graspx::vocabulary::{Orientation, Shape, Size};
use mujoco_rs::prelude::*;

mod support;

fn plan(shape: Shape, size: Size) -> AttemptPlan {
    let still = FingerCommand {
        motion: FingerMotion::Closing,
        speed: [0.0; 3],
    };
    AttemptPlan {
        seed: 0,
        key: AttemptKey {
            shape,
            size,
            orientation: Orientation::TopDown,
            attempt: 0,
        },
        tilt: [0.0; 3],
        offset: [0.0; 3],
        start: still,
        closing: still,
    }
}

/// The palm's start position (world, m) top down, under the paper's protocol.
fn top_down_start(shape: Shape, size: Size) -> ([f64; 3], World) {
    let protocol = support::default_design().protocol;
    let mut world = World::new(shape, size, scene::DEFAULT_TIMESTEP).expect("scene compiles");
    let moment = start_state(
        &mut world,
        Orientation::TopDown,
        &plan(shape, size),
        &protocol,
    );
    (SavedMoment::from(&moment).palm_pos, world)
}

#[test]
fn bowls_weigh_what_the_reference_pieces_weigh() {
    for (shape, mass) in [(Shape::RoundedBowl, 0.1), (Shape::RectangularBowl, 0.12)] {
        for size in Size::ALL {
            let spec = SceneSpec {
                shape,
                size,
                orientation: Orientation::TopDown,
                timestep: scene::DEFAULT_TIMESTEP,
            };
            let model = MjModel::from_xml_string(&spec.xml()).expect("scene compiles");
            let body = model.ffi().nbody as usize - 1;
            let found = unsafe { *model.ffi().body_mass.add(body) };
            assert!(
                (found - mass).abs() < 1e-9,
                "{shape:?} {size:?}: {found} kg"
            );
        }
    }
}

#[test]
fn a_top_down_bowl_start_is_the_reference_height() {
    let protocol = support::default_design().protocol;
    assert!(
        protocol.start_clearance > 0.01,
        "the back-off would otherwise hide nothing"
    );
    for shape in [Shape::RoundedBowl, Shape::RectangularBowl] {
        for size in Size::ALL {
            let (palm, world) = top_down_start(shape, size);
            let expected = pose::top_down_palm_height(size);
            assert!(
                (palm[2] - expected).abs() < 1e-9,
                "{shape:?} {size:?}: palm at {} m, the reference's {expected} m",
                palm[2]
            );
            // The open hand starts closer to the rim than the clearance other starts keep.
            let rim = world.object.dimensions[2];
            assert!(palm[2] - rim < 0.10, "{shape:?} {size:?}");
        }
    }
}

#[test]
fn a_top_down_start_that_would_touch_backs_off_to_the_clearance() {
    // The tall bottle (0.27 m) rises through the reference's 0.149 m palm height.
    let protocol = support::default_design().protocol;
    let (palm, world) = top_down_start(Shape::TallBottle, Size::Large);
    let top = world.object.dimensions[2];
    assert!(
        palm[2] > top + protocol.start_clearance - 1e-3,
        "palm at {} m",
        palm[2]
    );
    assert!(palm[2] > pose::top_down_palm_height(Size::Large) + 0.1);
}
