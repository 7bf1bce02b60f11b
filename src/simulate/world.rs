//! A compiled MuJoCo scene and the ids of everything an attempt reads or drives.
//!
//! Ids are resolved once per scene by name, so the attempt loop indexes plain arrays. Each scene
//! is compiled twice: a stepping model with MuJoCo's sensor stage disabled, and a sensing model
//! with it enabled for the moments an attempt captures.

use mujoco_rs::prelude::*;

use crate::scene::{SceneSpec, objects::ObjectGeometry};
use crate::simulate::design::Design;
use crate::vocabulary::hand;
use crate::vocabulary::{Orientation, Shape, Size};

/// Why a scene could not be built.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    #[error("MuJoCo rejected the generated scene for {shape} {size}: {message}")]
    Compile {
        shape: &'static str,
        size: &'static str,
        message: String,
    },
    #[error("the generated scene has no {kind} named {name:?}")]
    MissingName { kind: &'static str, name: String },
}

/// qpos/qvel addresses and element ids used by an attempt.
#[derive(Debug, Clone)]
pub struct WorldIds {
    pub hand_body: usize,
    pub palm_body: usize,
    pub palm_site: usize,
    pub palm_geom: usize,
    pub object_body: usize,
    /// dof address of the object's free joint (linear velocity x, y, z first).
    pub object_dof: usize,
    /// qpos address of the object's free joint (xyz, then quaternion wxyz).
    pub object_qpos: usize,
    /// qpos addresses of the hand's x, y, z slides.
    pub slide_qpos: [usize; 3],
    /// qpos addresses of proximal (f1..f3) and distal (f1..f3) joints.
    pub proximal_qpos: [usize; 3],
    pub distal_qpos: [usize; 3],
    /// dof (qvel) addresses of the same joints.
    pub proximal_dof: [usize; 3],
    pub distal_dof: [usize; 3],
    /// Actuator indices: slides x, y, z and fingers f1..f3.
    pub slide_actuators: [usize; 3],
    pub finger_actuators: [usize; 3],
    /// Sites of each link's centre and tip, indexed [finger][link].
    pub link_centre_sites: [[usize; 2]; 3],
    pub link_tip_sites: [[usize; 2]; 3],
    /// Geom ids of the distal links (near-contact test), of every finger link, of every hand
    /// geom (palm and links), and of the object's pieces.
    pub distal_geoms: [usize; 3],
    pub finger_geoms: [usize; 6],
    pub hand_geoms: [usize; 7],
    pub object_geoms: Vec<usize>,
    /// sensordata addresses of the 17 rangefinders, in `hand::rangefinder_names()` order.
    pub rangefinder_adr: Vec<usize>,
}

impl WorldIds {
    pub fn is_object_geom(&self, geom: usize) -> bool {
        self.object_geoms.contains(&geom)
    }
}

/// A scene compiled for one (shape, size); the orientation is set per attempt.
pub struct World {
    /// The model attempts step (sensors disabled unless the world was made to sense always).
    pub model: MjModel,
    /// The same scene with sensors enabled, for captured moments.
    pub sensing_model: MjModel,
    pub ids: WorldIds,
    pub object: ObjectGeometry,
    /// Radius (m) of the sphere around the object's centre that holds all of it.
    pub object_bounding_radius: f64,
}

fn id(
    model: &MjModel,
    kind: MjtObjBase,
    label: &'static str,
    name: &str,
) -> Result<usize, WorldError> {
    model
        .name_to_id(kind, name)
        .ok_or_else(|| WorldError::MissingName {
            kind: label,
            name: name.to_owned(),
        })
}

/// The scene `design` simulates for one configuration, with the hand at the nominal start of
/// `orientation`: what `graspx scene M` writes. [`World::new`] compiles the same scene (at the
/// normal orientation; each attempt then moves the hand), so both follow the design's settings.
pub fn scene_of(design: &Design, shape: Shape, size: Size, orientation: Orientation) -> SceneSpec {
    scene_spec(shape, size, orientation, design.timestep)
}

fn scene_spec(shape: Shape, size: Size, orientation: Orientation, timestep: f64) -> SceneSpec {
    SceneSpec {
        shape,
        size,
        orientation,
        timestep,
    }
}

impl World {
    /// The scene of `shape` at `size`, stepping without sensors.
    pub fn new(shape: Shape, size: Size, timestep: f64) -> Result<World, WorldError> {
        Self::build(shape, size, timestep, false)
    }

    /// The same scene, but evaluating every sensor at every step (as MuJoCo does by default):
    /// the reference the sensor-free stepping is tested against.
    pub fn sensing_every_step(
        shape: Shape,
        size: Size,
        timestep: f64,
    ) -> Result<World, WorldError> {
        Self::build(shape, size, timestep, true)
    }

    /// The same scene, but colliding every pair of hand bodies (MuJoCo's default): for the
    /// contact study and the benchmark of what the scene's exclusions save.
    pub fn colliding_every_hand_pair(
        shape: Shape,
        size: Size,
        timestep: f64,
    ) -> Result<World, WorldError> {
        let mut world = Self::build(shape, size, timestep, false)?;
        let spec = scene_spec(shape, size, Orientation::Normal, timestep);
        world.model =
            MjModel::from_xml_string(&spec.xml_colliding_every_hand_pair()).map_err(|e| {
                WorldError::Compile {
                    shape: shape.name(),
                    size: size.name(),
                    message: e.to_string(),
                }
            })?;
        Ok(world)
    }

    fn build(
        shape: Shape,
        size: Size,
        timestep: f64,
        sense_every_step: bool,
    ) -> Result<World, WorldError> {
        let spec = scene_spec(shape, size, Orientation::Normal, timestep);
        let compile = |xml: &str| {
            MjModel::from_xml_string(xml).map_err(|e| WorldError::Compile {
                shape: shape.name(),
                size: size.name(),
                message: e.to_string(),
            })
        };
        let sensing_xml = spec.xml();
        let sensing_model = compile(&sensing_xml)?;
        let model = if sense_every_step {
            compile(&sensing_xml)?
        } else {
            compile(&spec.xml_without_sensor_stage())?
        };
        let ids = Self::resolve(&model)?;
        let object = ObjectGeometry::new(shape, size);
        let object_bounding_radius = object.bounding_radius();
        Ok(World {
            model,
            sensing_model,
            ids,
            object,
            object_bounding_radius,
        })
    }

    /// Moves the hand's mount to `position` and turns the palm to `quat` (w x y z), in both
    /// models.
    pub fn set_hand_pose(&mut self, position: [f64; 3], quat: [f64; 4]) {
        let (hand_body, palm_body) = (self.ids.hand_body, self.ids.palm_body);
        for model in [&mut self.model, &mut self.sensing_model] {
            model.body_pos_mut()[hand_body] = position;
            model.body_quat_mut()[palm_body] = quat;
        }
    }

    fn resolve(model: &MjModel) -> Result<WorldIds, WorldError> {
        use MjtObjBase as O;
        let body = |n: &str| id(model, O::mjOBJ_BODY, "body", n);
        let site = |n: &str| id(model, O::mjOBJ_SITE, "site", n);
        let geom = |n: &str| id(model, O::mjOBJ_GEOM, "geom", n);
        let actuator = |n: &str| id(model, O::mjOBJ_ACTUATOR, "actuator", n);
        let joint_qpos = |n: &str| -> Result<usize, WorldError> {
            let j = id(model, O::mjOBJ_JOINT, "joint", n)?;
            Ok(model.jnt_qposadr()[j] as usize)
        };
        let joint_dof = |n: &str| -> Result<usize, WorldError> {
            let j = id(model, O::mjOBJ_JOINT, "joint", n)?;
            Ok(model.jnt_dofadr()[j] as usize)
        };
        let sensor_adr = |n: &str| -> Result<usize, WorldError> {
            let s = id(model, O::mjOBJ_SENSOR, "sensor", n)?;
            Ok(model.sensor_adr()[s] as usize)
        };
        let axes = ["x", "y", "z"];
        let mut slide_qpos = [0; 3];
        let mut slide_actuators = [0; 3];
        for (i, a) in axes.iter().enumerate() {
            slide_qpos[i] = joint_qpos(&format!("hand_slide_{a}"))?;
            slide_actuators[i] = actuator(&format!("hand_slide_{a}"))?;
        }
        let mut proximal_qpos = [0; 3];
        let mut distal_qpos = [0; 3];
        let mut proximal_dof = [0; 3];
        let mut distal_dof = [0; 3];
        let mut finger_actuators = [0; 3];
        let mut link_centre_sites = [[0; 2]; 3];
        let mut link_tip_sites = [[0; 2]; 3];
        let mut distal_geoms = [0; 3];
        let mut finger_geoms = [0; 6];
        for f in 0..3 {
            proximal_qpos[f] = joint_qpos(&hand::link_name(f, 0))?;
            distal_qpos[f] = joint_qpos(&hand::link_name(f, 1))?;
            proximal_dof[f] = joint_dof(&hand::link_name(f, 0))?;
            distal_dof[f] = joint_dof(&hand::link_name(f, 1))?;
            finger_actuators[f] = actuator(hand::FINGERS[f])?;
            distal_geoms[f] = geom(&hand::link_name(f, 1))?;
            finger_geoms[2 * f] = geom(&hand::link_name(f, 0))?;
            finger_geoms[2 * f + 1] = distal_geoms[f];
            for l in 0..2 {
                link_centre_sites[f][l] = site(&format!("{}_centre", hand::link_name(f, l)))?;
                link_tip_sites[f][l] = site(&format!("{}_tip", hand::link_name(f, l)))?;
            }
        }
        let object_body = body("object")?;
        let object_geoms = (0..model.ffi().ngeom as usize)
            .filter(|&g| model.geom_bodyid()[g] as usize == object_body)
            .collect();
        let rangefinder_adr = hand::rangefinder_names()
            .iter()
            .map(|n| sensor_adr(n))
            .collect::<Result<_, _>>()?;
        let palm_geom = geom("palm")?;
        let mut hand_geoms = [palm_geom; 7];
        hand_geoms[1..].copy_from_slice(&finger_geoms);
        let object_joint = id(model, O::mjOBJ_JOINT, "joint", "object")?;
        Ok(WorldIds {
            hand_body: body("hand")?,
            palm_body: body("palm")?,
            palm_site: site("palm_frame")?,
            palm_geom,
            object_body,
            object_dof: model.jnt_dofadr()[object_joint] as usize,
            object_qpos: joint_qpos("object")?,
            slide_qpos,
            proximal_qpos,
            distal_qpos,
            proximal_dof,
            distal_dof,
            slide_actuators,
            finger_actuators,
            link_centre_sites,
            link_tip_sites,
            distal_geoms,
            finger_geoms,
            hand_geoms,
            object_geoms,
            rangefinder_adr,
        })
    }
}
