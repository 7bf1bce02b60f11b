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
pub const DEFAULT_TIMESTEP: f64 = 0.004;
/// The table: a plane at z = 0, drawn as a square of these half-extents (m) with this grid
/// spacing (the third value).
pub const TABLE_HALF: [f64; 3] = [0.6, 0.6, 0.02];

/// Everything a scene depends on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneSpec {
    pub shape: Shape,
    pub size: Size,
    pub orientation: Orientation,
    pub timestep: f64,
}

/// MuJoCo's `impratio` (frictional-to-normal constraint impedance) of the reference scenes,
/// `j2s7s300_end_effector_v1_mbox.xml`:10 @ d2a2f04; it makes grasps slip less.
pub const IMPRATIO: f64 = 5.0;
/// Contact margin (m) of every geom, the reference's default class (`…_mbox.xml`:39).
pub const CONTACT_MARGIN: f64 = 0.001;

fn header(model: &str, timestep: f64, sensor_stage: bool) -> String {
    let option = format!(
        "<option timestep=\"{timestep}\" integrator=\"implicitfast\" impratio=\"{IMPRATIO}\""
    );
    let option = if sensor_stage {
        format!("{option}/>")
    } else {
        format!("{option}>\n    <flag sensor=\"disable\"/>\n  </option>")
    };
    format!(
        r#"<mujoco model="{model}">
  <compiler angle="radian" autolimits="true"/>
  {option}
  <size memory="4M"/>
  <visual>
    <global offwidth="1280" offheight="960"/>
  </visual>
  <default>
    <geom margin="{CONTACT_MARGIN}"/>
{defaults}  </default>
"#,
        defaults = hand::defaults_xml()
    )
}

impl SceneSpec {
    /// The complete scene, with the hand at its nominal (untilted, zero-offset) start.
    pub fn xml(&self) -> String {
        self.xml_with(true, true)
    }

    /// The same scene with MuJoCo's sensor stage disabled: what attempts step, since sensors are
    /// read only at captured moments.
    pub fn xml_without_sensor_stage(&self) -> String {
        self.xml_with(false, true)
    }

    /// The scene as stepped, but colliding every pair of hand bodies that is not parent and
    /// child (MuJoCo's default): for the contact study and the benchmark of what the
    /// exclusions save, never for results.
    pub fn xml_colliding_every_hand_pair(&self) -> String {
        self.xml_with(false, false)
    }

    fn xml_with(&self, sensor_stage: bool, hand_excludes: bool) -> String {
        let object = ObjectGeometry::new(self.shape, self.size);
        let pose = pose::place_palm(self.orientation, &object, [0.0; 3], [0.0; 3], 0.0);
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
            sensor_stage,
        );
        xml.push_str(&object.asset_xml());
        xml.push_str("  <worldbody>\n");
        xml.push_str(
            "    <light name=\"top\" pos=\"0 0 1.5\" dir=\"0 0 -1\" directional=\"true\"/>\n",
        );
        // A plane, as the reference's ground (`…_mbox.xml`:47-49 @ d2a2f04): MuJoCo collides
        // planes analytically with every primitive, where a box needs the general convex test.
        xml.push_str(&format!(
            "    <geom name=\"table\" type=\"plane\" pos=\"0 0 0\" size=\"{} {} {}\" friction=\"{} {} {}\" rgba=\"0.55 0.55 0.58 1\"/>\n",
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
        if hand_excludes {
            xml.push_str(&hand::contact_excludes_xml());
        }
        xml.push_str(&hand::mechanics_xml());
        xml.push_str("</mujoco>\n");
        xml
    }
}

/// The hand alone, palm facing +Y at 0.3 m above the origin: `models/jaco2_3f/jaco2_3f.xml`.
pub fn hand_only_xml() -> String {
    let mut xml = header("jaco2_3f", DEFAULT_TIMESTEP, true);
    xml.push_str("  <worldbody>\n");
    xml.push_str(&hand::body_xml([0.0, 0.0, 0.3], [1.0, 0.0, 0.0, 0.0]));
    xml.push_str("  </worldbody>\n");
    xml.push_str(&hand::contact_excludes_xml());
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
