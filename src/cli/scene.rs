//! `graspx scene`: writes a scene (or the hand alone) as MJCF for MuJoCo's viewer or Python.

use std::io::Write;

use crate::scene::{self, SceneSpec};
use crate::vocabulary::{Orientation, Shape, Size};

/// Arguments of `graspx scene`.
#[derive(Debug, clap::Args)]
pub struct SceneArgs {
    /// Object shape.
    #[arg(long, default_value = "cylinder")]
    pub shape: Shape,
    /// Object size.
    #[arg(long, default_value = "medium")]
    pub size: Size,
    /// Hand orientation at the start of the attempt.
    #[arg(long, default_value = "normal")]
    pub orientation: Orientation,
    /// Physics timestep (s).
    #[arg(long, default_value_t = scene::DEFAULT_TIMESTEP)]
    pub timestep: f64,
    /// Write the hand alone (models/jaco2_3f/jaco2_3f.xml) instead of a scene.
    #[arg(long)]
    pub hand_only: bool,
}

pub fn run(args: &SceneArgs) -> anyhow::Result<()> {
    let xml = if args.hand_only {
        scene::hand_only_xml()
    } else {
        SceneSpec {
            shape: args.shape,
            size: args.size,
            orientation: args.orientation,
            timestep: args.timestep,
        }
        .xml()
    };
    std::io::stdout().lock().write_all(xml.as_bytes())?;
    Ok(())
}
