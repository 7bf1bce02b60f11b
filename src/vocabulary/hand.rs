//! The Kinova JACO 2 three-finger gripper (KG-3): its dimensions, finger layout and sensor names.
//!
//! Vocabulary, not a stage: the manifest's limits, the metric registry's ranges and the MJCF
//! writer ([`crate::scene::hand`]) all read these constants, so they sit below all of them.
//!
//! Palm frame (every spatial metric is expressed in it): origin at the centre of the palm's front
//! face; +Y out of the palm along the approach direction; +X the axis along which finger 1 opposes
//! fingers 2 and 3 (f1 at −X, f2 and f3 at +X); +Z = X × Y (f2 at −Z, f3 at +Z). Units: m, rad.
//!
//! The finger layout, open angle, actuators and sensors are the reference implementation's
//! (OSUrobotics/KinovaGrasping, `gym-kinova-gripper/gym_kinova_gripper/envs/kinova_description/
//! j2s7s300_end_effector_v1_mbox.xml` @ d2a2f04, cited per constant); the links are capsules
//! where the reference has meshes.

use crate::geometry::{self, Mat3, Vec3};

/// Half-extents of the palm box (x, y, z). The palm is 10.5 × 9.3 × 12.1 cm; its front face is
/// the palm frame's XZ plane, so the box centre sits at −PALM_HALF.1 along Y.
pub const PALM_HALF: [f64; 3] = [0.0525, 0.0465, 0.0605];
/// Mass of the palm (kg). Gravity compensation makes it irrelevant for placing, not for contacts.
pub const PALM_MASS: f64 = 0.5;
/// The reference MJCF's palm frame, the body `j2s7s300_link_7`, seen from ours: our palm-frame
/// axes X, Y, Z are its −y, −z and +x, and our origin is its palm rangefinder site
/// `palm` at (0, 0, −0.11) (`j2s7s300_end_effector_v1_mbox.xml`:68 @ d2a2f04).
pub const REFERENCE_TO_PALM: [f64; 9] = [0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0];
/// The reference's palm rangefinder site in its `j2s7s300_link_7` frame (m).
pub const REFERENCE_PALM_ORIGIN: [f64; 3] = [0.0, 0.0, -0.11];
/// The finger bodies of the reference MJCF in its `j2s7s300_link_7` frame: position (m) and
/// orientation (w x y z), `j2s7s300_end_effector_v1_mbox.xml`:82, 105, 126 @ d2a2f04. In each
/// finger body the link runs along +x, the joint turns about +z and closing swings the link
/// toward +y. Listed in our finger order: the reference's finger 2 sits at palm +Z, which is our
/// f3 (the convention of the real-robot table, experiments/real-robot/README.md).
pub const REFERENCE_FINGER_MOUNTS: [([f64; 3], [f64; 4]); 3] = [
    (
        [0.00279, 0.03126, -0.11467],
        [0.379408, -0.662973, -0.245899, 0.596699],
    ),
    (
        [-0.02226, -0.02707, -0.11482],
        [0.601679, -0.254671, 0.659653, -0.37146],
    ),
    (
        [0.02226, -0.02707, -0.11482],
        [0.659653, -0.37146, 0.601679, -0.254671],
    ),
];
/// The reference's wrist point in its `j2s7s300_link_7` frame (m): `wrist_pose`, the palm mesh's
/// centre plus the reference's offset (`kinova_gripper_env.py`:190-208 @ d2a2f04), whose height
/// ends a failed lift (`obs[20]`, :394-405). Re-run in MuJoCo it sits at (0.0002, 0.0001,
/// −0.1096), 0.4 mm behind the palm site, not at the link's origin 0.11 m behind it
/// (models/jaco2_3f/README.md, "Bowls").
pub const REFERENCE_WRIST_POINT: [f64; 3] = [0.0002, 0.0001, -0.1096];
/// How far (m) the reference's wrist point sits behind our palm-frame origin along the approach
/// axis: 0.4 mm.
pub const WRIST_BEHIND_PALM: f64 = REFERENCE_WRIST_POINT[2] - REFERENCE_PALM_ORIGIN[2];
/// The distal body's offset in its proximal body (m), `…_mbox.xml`:91 @ d2a2f04; the distal
/// body keeps the proximal body's orientation.
pub const DISTAL_MOUNT: [f64; 3] = [0.044, -0.003, 0.0];
/// Distance from the proximal joint to the distal joint (m), as on the KG-3.
pub const PROXIMAL_LENGTH: f64 = 0.044;
/// Length of the distal link's capsule axis (m); with its radius the link is ≈ 5.3 cm long.
pub const DISTAL_LENGTH: f64 = 0.045;
/// Capsule radii of the proximal and distal links (m).
pub const PROXIMAL_RADIUS: f64 = 0.009;
pub const DISTAL_RADIUS: f64 = 0.008;
/// Finger joint range (rad): 0 = open, 2 = fully closed.
pub const FINGER_RANGE: [f64; 2] = [0.0, 2.0];
/// Underactuation of the KG-3: the distal angle follows this fraction of the proximal angle.
pub const DISTAL_COUPLING: f64 = 0.5;
/// Finger joint damping (N·m·s/rad) and armature (kg·m²).
pub const FINGER_DAMPING: f64 = 0.2;
pub const FINGER_ARMATURE: f64 = 0.01;
/// Velocity-actuator gains and control limits: kv 2.5 and ±0.8 rad/s on the proximal joints
/// (`…_mbox.xml`:220-222 @ d2a2f04), kv 150 and ±0.5 m/s on the slides (:214-219).
pub const FINGER_KV: f64 = 2.5;
pub const FINGER_CTRL_LIMIT: f64 = 0.8;
pub const SLIDE_KV: f64 = 150.0;
pub const SLIDE_CTRL_LIMIT: f64 = 0.5;
/// Ranges of the hand's world-axis slide joints (m): x, y, z. ±0.5 m as in 32 of the reference's
/// 33 object scenes (e.g. `j2s7s300_end_effector_v1_bbox.xml`:60-62 @ d2a2f04; only the medium
/// box's file has ±0.2 / 0–0.2), so the lift can carry the palm to the reference's 0.4 m end.
pub const SLIDE_RANGES: [[f64; 2]; 3] = [[-0.5, 0.5], [-0.5, 0.5], [0.0, 0.5]];
/// Friction of the palm and finger links against the object (sliding, torsional, rolling).
pub const HAND_FRICTION: [f64; 3] = [1.0, 0.005, 0.0001];
/// Rangefinder sites on each link, measured along the link from its joint (m).
pub const LINK_RANGEFINDER_OFFSETS: [f64; 2] = [0.02, 0.03];
/// Palm rangefinder sites in the palm frame, all looking +Y: the reference's `palm`, `palm_3`,
/// `palm_4` (±1.5 cm along the finger-opposition axis X) and `palm_1`, `palm_2` (±2 cm along Z),
/// `…_mbox.xml`:68-72 @ d2a2f04.
pub const PALM_RANGEFINDERS: [(&str, [f64; 3]); 5] = [
    ("centre", [0.0, 0.0, 0.0]),
    ("x_pos", [0.015, 0.0, 0.0]),
    ("x_neg", [-0.015, 0.0, 0.0]),
    ("z_pos", [0.0, 0.0, 0.02]),
    ("z_neg", [0.0, 0.0, -0.02]),
];

/// The two link kinds of a finger, proximal first.
pub const LINKS: [&str; 2] = ["proximal", "distal"];
/// Finger names: f1 opposes f2 and f3.
pub const FINGERS: [&str; 3] = ["f1", "f2", "f3"];

/// Sign of a finger's closing direction along palm X: f1 closes toward +X, f2/f3 toward −X.
pub fn closing_sign(finger: usize) -> f64 {
    if finger == 0 { 1.0 } else { -1.0 }
}

/// Finger `finger`'s proximal body in the palm frame: the position of its joint (m) and its
/// axes as columns (link direction at joint angle 0, closing direction, joint axis), converted
/// from [`REFERENCE_FINGER_MOUNTS`]. At angle 0 each link leans 0.92 rad (52.8°) away from the
/// approach axis, which opens the tips about 21 cm wide.
pub fn finger_mount(finger: usize) -> (Vec3, Mat3) {
    let (position, quat) = REFERENCE_FINGER_MOUNTS[finger];
    let from_reference = |v: Vec3| geometry::mat_vec(&REFERENCE_TO_PALM, v);
    let rotation = geometry::mat_mul(&REFERENCE_TO_PALM, &geometry::quat_to_mat(quat));
    (
        from_reference(geometry::sub(position, REFERENCE_PALM_ORIGIN)),
        rotation,
    )
}

/// Where each finger's proximal joint sits (palm frame, m).
pub fn finger_base(finger: usize) -> Vec3 {
    finger_mount(finger).0
}

/// The direction (palm frame, unit) of finger `finger`'s links when the hand is open.
pub fn open_link_direction(finger: usize) -> Vec3 {
    let (_, r) = finger_mount(finger);
    [r[0], r[3], r[6]]
}

/// Capsule length (joint to tip, without the end cap) of a link.
pub fn link_length(link: usize) -> f64 {
    if link == 0 {
        PROXIMAL_LENGTH
    } else {
        DISTAL_LENGTH
    }
}

/// Capsule radius of a link.
pub fn link_radius(link: usize) -> f64 {
    if link == 0 {
        PROXIMAL_RADIUS
    } else {
        DISTAL_RADIUS
    }
}

/// Name of a MuJoCo element of a finger link, e.g. `f2_distal`.
pub fn link_name(finger: usize, link: usize) -> String {
    format!("{}_{}", FINGERS[finger], LINKS[link])
}

/// Name of a link rangefinder site/sensor, e.g. `range_distal_f1_20mm`.
pub fn link_rangefinder_name(finger: usize, link: usize, offset: f64) -> String {
    format!(
        "range_{}_{}_{:.0}mm",
        LINKS[link],
        FINGERS[finger],
        offset * 1000.0
    )
}

/// Name of a palm rangefinder site/sensor, e.g. `range_palm_centre`.
pub fn palm_rangefinder_name(label: &str) -> String {
    format!("range_palm_{label}")
}

/// Names of the 17 rangefinder sensors in sensordata order: palm (5), proximal f1..f3 × 2,
/// distal f1..f3 × 2.
pub fn rangefinder_names() -> Vec<String> {
    let mut names: Vec<String> = PALM_RANGEFINDERS
        .iter()
        .map(|(label, _)| palm_rangefinder_name(label))
        .collect();
    for link in 0..LINKS.len() {
        for finger in 0..FINGERS.len() {
            for offset in LINK_RANGEFINDER_OFFSETS {
                names.push(link_rangefinder_name(finger, link, offset));
            }
        }
    }
    names
}

/// The pairs of hand bodies (not parent and child, which MuJoCo never collides) that touched
/// each other in the contact study of models/jaco2_3f/README.md ("Collision pairs"): only they
/// are collided. Every other pair never produced a contact in that sample, so it is excluded
/// (`<contact><exclude>`), which spares MuJoCo's narrow phase the test at every step.
pub const SELF_CONTACT_PAIRS: &[(&str, &str)] = &[
    ("f1_distal", "f2_distal"),
    ("f1_distal", "f3_distal"),
    ("f1_proximal", "f2_distal"),
    ("f1_proximal", "f3_distal"),
];

/// The hand's bodies that carry geometry: the palm, then each finger's links from the palm.
pub fn geom_bodies() -> Vec<String> {
    let mut bodies = vec!["palm".to_owned()];
    for finger in 0..FINGERS.len() {
        for link in 0..LINKS.len() {
            bodies.push(link_name(finger, link));
        }
    }
    bodies
}

/// Whether body `a` is `b`'s parent or child in the hand's tree.
fn parent_and_child(a: &str, b: &str) -> bool {
    let parent_of = |body: &str| -> Option<String> {
        for finger in 0..FINGERS.len() {
            if body == link_name(finger, 0) {
                return Some("palm".to_owned());
            }
            if body == link_name(finger, 1) {
                return Some(link_name(finger, 0));
            }
        }
        None
    };
    parent_of(a).as_deref() == Some(b) || parent_of(b).as_deref() == Some(a)
}

/// The hand body pairs excluded from collision: every pair of geometry-carrying bodies that is
/// neither parent and child nor in [`SELF_CONTACT_PAIRS`], in a fixed order.
pub fn self_collision_excludes() -> Vec<(String, String)> {
    let bodies = geom_bodies();
    let kept = |a: &str, b: &str| {
        SELF_CONTACT_PAIRS
            .iter()
            .any(|&(x, y)| (x == a && y == b) || (x == b && y == a))
    };
    let mut pairs = Vec::new();
    for (i, a) in bodies.iter().enumerate() {
        for b in &bodies[i + 1..] {
            if !parent_and_child(a, b) && !kept(a, b) {
                pairs.push((a.clone(), b.clone()));
            }
        }
    }
    pairs
}
