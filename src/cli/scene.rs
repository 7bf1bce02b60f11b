//! `graspx scene [M]`: writes a scene (or the hand alone) as MJCF for MuJoCo's viewer or Python.
//! With a manifest, the scene is the one that experiment simulates (its timestep and physics
//! settings), for a configuration it declares; without, the defaults.

use std::io::Write;
use std::path::PathBuf;

use anyhow::anyhow;

use super::Failure;
use super::experiment::load;
use crate::scene::{self, SceneSpec};
use crate::simulate::stage::SimulateStage;
use crate::simulate::world::scene_of;
use crate::vocabulary::{Orientation, Shape, Size};

/// Arguments of `graspx scene`.
#[derive(Debug, clap::Args)]
pub struct SceneArgs {
    /// An experiment manifest: the scene of its simulation (default: graspx's defaults).
    pub manifest: Option<PathBuf>,
    /// Object shape (default: cylinder, or the manifest's first shape).
    #[arg(long)]
    pub shape: Option<Shape>,
    /// Object size (default: medium, or the manifest's first size).
    #[arg(long)]
    pub size: Option<Size>,
    /// Hand orientation at the start of the attempt (default: normal, or the manifest's first).
    #[arg(long)]
    pub orientation: Option<Orientation>,
    /// Physics timestep in s (without a manifest; a manifest gives its own).
    #[arg(long, conflicts_with = "manifest")]
    pub timestep: Option<f64>,
    /// Write the hand alone (models/jaco2_3f/jaco2_3f.xml) instead of a scene.
    #[arg(long, conflicts_with_all = ["manifest", "shape", "size", "orientation", "timestep"])]
    pub hand_only: bool,
}

pub fn run(args: &SceneArgs) -> Result<(), Failure> {
    let xml = if args.hand_only {
        scene::hand_only_xml()
    } else {
        spec(args)?.xml()
    };
    std::io::stdout().lock().write_all(xml.as_bytes())?;
    Ok(())
}

fn spec(args: &SceneArgs) -> Result<SceneSpec, Failure> {
    let Some(path) = &args.manifest else {
        return Ok(SceneSpec {
            shape: args.shape.unwrap_or(Shape::Cylinder),
            size: args.size.unwrap_or(Size::Medium),
            orientation: args.orientation.unwrap_or(Orientation::Normal),
            timestep: args.timestep.unwrap_or(scene::DEFAULT_TIMESTEP),
        });
    };
    let manifest = load(path)?;
    let simulate = &manifest.simulate;
    let shape = declared(path, "--shape", "shapes", args.shape, &simulate.shapes)?;
    let size = declared(path, "--size", "sizes", args.size, &simulate.sizes)?;
    let orientation = declared(
        path,
        "--orientation",
        "orientations",
        args.orientation,
        &simulate.orientations,
    )?;
    let design = SimulateStage::new(&manifest).design();
    Ok(scene_of(&design, shape, size, orientation))
}

/// `chosen` if the manifest's `simulate.<key>` lists it, else the first it lists.
fn declared<T: Copy + PartialEq + std::fmt::Display>(
    path: &std::path::Path,
    option: &str,
    key: &str,
    chosen: Option<T>,
    listed: &[T],
) -> Result<T, Failure> {
    match chosen {
        None => Ok(listed[0]),
        Some(value) if listed.contains(&value) => Ok(value),
        Some(value) => Err(Failure::input(anyhow!(
            "{option} {value}: {} does not simulate it (simulate.{key} = [{}]); pick one of those, \
             or leave out the manifest for a scene with graspx's defaults",
            path.display(),
            listed
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}
