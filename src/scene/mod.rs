//! MuJoCo scenes: the KG-3 hand, a table and one grasp object, as MJCF text.
//!
//! `simulate` compiles one scene per (shape, size) and moves the hand per attempt; `graspx scene`
//! writes the same text for MuJoCo's viewer or the Python `mujoco` package, and
//! `models/jaco2_3f/` holds the hand alone, generated from here.

pub mod hand;
pub mod objects;
pub mod pose;

use crate::vocabulary::{Orientation, Shape, Size};
use objects::ObjectGeometry;

/// Default physics timestep (s); see models/jaco2_3f/README.md for the choice.
pub const DEFAULT_TIMESTEP: f64 = 0.002;
/// Half-extents of the table top (m); its top surface is z = 0.
pub const TABLE_HALF: [f64; 3] = [0.6, 0.6, 0.02];

/// Everything a scene depends on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneSpec {
    pub shape: Shape,
    pub size: Size,
    pub orientation: Orientation,
    pub timestep: f64,
}

fn header(model: &str, timestep: f64) -> String {
    format!(
        r#"<mujoco model="{model}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep}" integrator="implicitfast"/>
  <size memory="4M"/>
  <visual>
    <global offwidth="1280" offheight="960"/>
  </visual>
  <default>
{defaults}  </default>
"#,
        defaults = hand::defaults_xml()
    )
}

impl SceneSpec {
    /// The complete scene, with the hand at its nominal (untilted, zero-offset) start.
    pub fn xml(&self) -> String {
        let object = ObjectGeometry::new(self.shape, self.size);
        let pose = pose::place_palm(self.orientation, object.dimensions, [0.0; 3], [0.0; 3], 0.0);
        let quat = crate::geometry::mat_to_quat(&pose.rotation);
        let t = TABLE_HALF;
        let mut xml = header(
            &format!(
                "graspx_{}_{}_{}",
                self.shape.name(),
                self.size.name(),
                self.orientation.name()
            ),
            self.timestep,
        );
        xml.push_str("  <worldbody>\n");
        xml.push_str(
            "    <light name=\"top\" pos=\"0 0 1.5\" dir=\"0 0 -1\" directional=\"true\"/>\n",
        );
        xml.push_str(&format!(
            "    <geom name=\"table\" type=\"box\" pos=\"0 0 {}\" size=\"{} {} {}\" friction=\"{} {} {}\" rgba=\"0.55 0.55 0.58 1\"/>\n",
            -t[2],
            t[0],
            t[1],
            t[2],
            objects::OBJECT_FRICTION[0],
            objects::OBJECT_FRICTION[1],
            objects::OBJECT_FRICTION[2]
        ));
        xml.push_str(&hand::body_xml(pose.position, quat));
        xml.push_str(&object.body_xml([0.0, 0.0, object.dimensions[2] / 2.0]));
        xml.push_str("  </worldbody>\n");
        xml.push_str(&hand::mechanics_xml());
        xml.push_str("</mujoco>\n");
        xml
    }
}

/// The hand alone, palm facing +Y at 0.3 m above the origin: `models/jaco2_3f/jaco2_3f.xml`.
pub fn hand_only_xml() -> String {
    let mut xml = header("jaco2_3f", DEFAULT_TIMESTEP);
    xml.push_str("  <worldbody>\n");
    xml.push_str(&hand::body_xml([0.0, 0.0, 0.3], [1.0, 0.0, 0.0, 0.0]));
    xml.push_str("  </worldbody>\n");
    xml.push_str(&hand::mechanics_xml());
    xml.push_str("</mujoco>\n");
    xml
}

/// The scene in `models/jaco2_3f/scene.xml`: a medium cylinder, normal approach.
pub fn reference_scene() -> SceneSpec {
    SceneSpec {
        shape: Shape::Cylinder,
        size: Size::Medium,
        orientation: Orientation::Normal,
        timestep: DEFAULT_TIMESTEP,
    }
}

/// The scenes in `models/grasp_objects/<shape>.xml`: each shape at its large size, normal approach.
pub fn gallery_scene(shape: Shape) -> SceneSpec {
    SceneSpec {
        shape,
        size: Size::Large,
        orientation: Orientation::Normal,
        timestep: DEFAULT_TIMESTEP,
    }
}
