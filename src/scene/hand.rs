//! The Kinova JACO 2 three-finger gripper (KG-3) as MJCF, written from the hand's dimensions in
//! [`crate::vocabulary::hand`].
//!
//! The checked-in `models/jaco2_3f/jaco2_3f.xml` is this module's output (a test keeps them equal),
//! so the Rust constants are the single source of truth for the hand that every stage sees.

use crate::geometry;
use crate::vocabulary::hand::*;

fn fmt3(v: [f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

fn finger_xml(finger: usize, out: &mut String) {
    let (base, rotation) = finger_mount(finger);
    let quat = geometry::mat_to_quat(&rotation);
    let mut indent = String::from("        ");
    for link in 0..LINKS.len() {
        let name = link_name(finger, link);
        let length = link_length(link);
        let radius = link_radius(link);
        let (pos, orientation) = if link == 0 {
            (
                base,
                format!(" quat=\"{} {} {} {}\"", quat[0], quat[1], quat[2], quat[3]),
            )
        } else {
            (DISTAL_MOUNT, String::new())
        };
        out.push_str(&format!(
            "{indent}<body name=\"{name}\" pos=\"{}\"{orientation} gravcomp=\"1\">\n",
            fmt3(pos)
        ));
        out.push_str(&format!(
            "{indent}  <joint name=\"{name}\" axis=\"0 0 1\" range=\"{} {}\"/>\n",
            FINGER_RANGE[0], FINGER_RANGE[1]
        ));
        out.push_str(&format!(
            "{indent}  <geom name=\"{name}\" type=\"capsule\" fromto=\"0 0 0 {length} 0 0\" size=\"{radius}\" mass=\"0.01\"/>\n"
        ));
        out.push_str(&format!(
            "{indent}  <site name=\"{name}_centre\" pos=\"{} 0 0\"/>\n",
            length / 2.0
        ));
        out.push_str(&format!(
            "{indent}  <site name=\"{name}_tip\" pos=\"{} 0 0\"/>\n",
            length + radius
        ));
        for offset in LINK_RANGEFINDER_OFFSETS {
            let site = link_rangefinder_name(finger, link, offset);
            out.push_str(&format!(
                "{indent}  <site name=\"{site}\" class=\"rangefinder\" pos=\"{offset} {} 0\" zaxis=\"0 1 0\"/>\n",
                radius + 0.0005
            ));
        }
        indent.push_str("  ");
    }
    for _ in 0..LINKS.len() {
        indent.truncate(indent.len() - 2);
        out.push_str(&format!("{indent}</body>\n"));
    }
}

/// The hand's `<default>` classes, to be placed inside `<default>` of a scene.
pub fn defaults_xml() -> String {
    let f = HAND_FRICTION;
    format!(
        r#"    <default class="jaco2_3f">
      <joint type="hinge" damping="{FINGER_DAMPING}" armature="{FINGER_ARMATURE}"/>
      <geom condim="3" friction="{} {} {}" rgba="0.25 0.25 0.28 1"/>
      <site size="0.002" rgba="0.9 0.1 0.1 1" group="4"/>
      <default class="rangefinder">
        <site size="0.003" rgba="1 0 0 1" group="3"/>
      </default>
    </default>
"#,
        f[0], f[1], f[2]
    )
}

/// The hand's body tree. `mount` is the world position of the slide joints' zero and `palm_quat`
/// the palm frame's orientation in the world (w x y z).
pub fn body_xml(mount: [f64; 3], palm_quat: [f64; 4]) -> String {
    let mut out = String::new();
    out.push_str(&format!(
        "    <body name=\"hand\" pos=\"{}\" childclass=\"jaco2_3f\" gravcomp=\"1\">\n",
        fmt3(mount)
    ));
    // The carriage has no geometry of its own; a small inertia keeps its slide joints well posed.
    out.push_str("      <inertial pos=\"0 0 0\" mass=\"0.1\" diaginertia=\"1e-4 1e-4 1e-4\"/>\n");
    for (axis_index, axis) in ["x", "y", "z"].iter().enumerate() {
        let mut dir = [0.0; 3];
        dir[axis_index] = 1.0;
        let range = SLIDE_RANGES[axis_index];
        out.push_str(&format!(
            "      <joint name=\"hand_slide_{axis}\" type=\"slide\" axis=\"{}\" range=\"{} {}\" damping=\"0\" armature=\"0\"/>\n",
            fmt3(dir),
            range[0],
            range[1]
        ));
    }
    out.push_str(&format!(
        "      <body name=\"palm\" quat=\"{} {} {} {}\" gravcomp=\"1\">\n",
        palm_quat[0], palm_quat[1], palm_quat[2], palm_quat[3]
    ));
    out.push_str(&format!(
        "        <geom name=\"palm\" type=\"box\" size=\"{}\" pos=\"0 {} 0\" mass=\"{PALM_MASS}\"/>\n",
        fmt3(PALM_HALF),
        -PALM_HALF[1]
    ));
    out.push_str("        <site name=\"palm_frame\" pos=\"0 0 0\"/>\n");
    for (label, pos) in PALM_RANGEFINDERS {
        out.push_str(&format!(
            "        <site name=\"{}\" class=\"rangefinder\" pos=\"{} {} {}\" zaxis=\"0 1 0\"/>\n",
            palm_rangefinder_name(label),
            pos[0],
            pos[1] + 0.0005,
            pos[2]
        ));
    }
    for finger in 0..FINGERS.len() {
        finger_xml(finger, &mut out);
    }
    out.push_str("      </body>\n    </body>\n");
    out
}

/// The `<contact>` section excluding the hand's body pairs that never touch (see
/// [`self_collision_excludes`]).
pub fn contact_excludes_xml() -> String {
    let mut out = String::from("  <contact>\n");
    for (a, b) in self_collision_excludes() {
        out.push_str(&format!("    <exclude body1=\"{a}\" body2=\"{b}\"/>\n"));
    }
    out.push_str("  </contact>\n");
    out
}

/// Coupling tendons, their equalities, the actuators and the rangefinder sensors.
pub fn mechanics_xml() -> String {
    let mut tendons = String::from("  <tendon>\n");
    let mut equalities = String::from("  <equality>\n");
    let mut actuators = String::from("  <actuator>\n");
    let mut sensors = String::from("  <sensor>\n");
    for axis in ["x", "y", "z"] {
        actuators.push_str(&format!(
            "    <velocity name=\"hand_slide_{axis}\" joint=\"hand_slide_{axis}\" kv=\"{SLIDE_KV}\" ctrlrange=\"{} {SLIDE_CTRL_LIMIT}\"/>\n",
            -SLIDE_CTRL_LIMIT
        ));
    }
    for (finger, name) in FINGERS.iter().enumerate() {
        tendons.push_str(&format!(
            "    <fixed name=\"{name}_coupling\">\n      <joint joint=\"{}\" coef=\"1\"/>\n      <joint joint=\"{}\" coef=\"{}\"/>\n    </fixed>\n",
            link_name(finger, 1),
            link_name(finger, 0),
            -DISTAL_COUPLING
        ));
        equalities.push_str(&format!(
            "    <tendon name=\"{name}_coupling\" tendon1=\"{name}_coupling\" solref=\"0.005 1\"/>\n"
        ));
        actuators.push_str(&format!(
            "    <velocity name=\"{name}\" joint=\"{}\" kv=\"{FINGER_KV}\" ctrlrange=\"{} {FINGER_CTRL_LIMIT}\"/>\n",
            link_name(finger, 0),
            -FINGER_CTRL_LIMIT
        ));
    }
    for (label, _) in PALM_RANGEFINDERS {
        let name = palm_rangefinder_name(label);
        sensors.push_str(&format!(
            "    <rangefinder name=\"{name}\" site=\"{name}\"/>\n"
        ));
    }
    for link in 0..LINKS.len() {
        for finger in 0..FINGERS.len() {
            for offset in LINK_RANGEFINDER_OFFSETS {
                let name = link_rangefinder_name(finger, link, offset);
                sensors.push_str(&format!(
                    "    <rangefinder name=\"{name}\" site=\"{name}\"/>\n"
                ));
            }
        }
    }
    tendons.push_str("  </tendon>\n");
    equalities.push_str("  </equality>\n");
    actuators.push_str("  </actuator>\n");
    sensors.push_str("  </sensor>\n");
    format!("{tendons}{equalities}{actuators}{sensors}")
}
