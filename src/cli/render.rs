//! `graspx render`: one attempt of an experiment, re-simulated and drawn offscreen by MuJoCo's
//! renderer at a chosen moment from a chosen camera, written as a PNG.

use std::path::PathBuf;

use anyhow::Context;

use super::Failure;
use super::experiment::load;
use crate::engine::atomic::write_file_atomic;
use crate::geometry;
use crate::render::{CameraView, Offscreen, RenderError, RenderMoment, attempt_state};
use crate::simulate::stage::SimulateStage;
use crate::vocabulary::{Orientation, Shape, Size};

#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// The experiment manifest (TOML) whose attempt to draw.
    pub manifest: PathBuf,
    /// Object shape of the attempt's configuration.
    #[arg(long)]
    pub shape: Shape,
    /// Object size of the attempt's configuration.
    #[arg(long)]
    pub size: Size,
    /// Hand orientation of the attempt's configuration.
    #[arg(long)]
    pub orientation: Orientation,
    /// The attempt within its configuration (0-based, below attempts_per_configuration).
    #[arg(long)]
    pub attempt: u64,
    /// When: the start, the saved state (after closing, before the lift), or after the lift.
    #[arg(long, value_enum, default_value = "saved")]
    pub moment: RenderMoment,
    /// From where: facing the palm (front) or across the approach (side).
    #[arg(long, value_enum, default_value = "front")]
    pub camera: CameraView,
    /// Image width (px, at most 1280).
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Image height (px, at most 960).
    #[arg(long, default_value_t = 480)]
    pub height: u32,
    /// The PNG to write.
    #[arg(long, value_name = "FILE")]
    pub output: PathBuf,
}

pub fn run(args: &RenderArgs) -> Result<(), Failure> {
    let manifest = load(&args.manifest)?;
    let design = SimulateStage::new(&manifest).design();
    let wanted = (args.shape, args.size, args.orientation);
    let Some(config_index) = design.configurations.iter().position(|c| *c == wanted) else {
        let declared: Vec<String> = design
            .configurations
            .iter()
            .map(|(s, z, o)| format!("{} {} {}", s.name(), z.name(), o.name()))
            .collect();
        return Err(Failure::input(anyhow::anyhow!(
            "{}: no configuration {} {} {} in [simulate]; it declares: {}",
            args.manifest.display(),
            args.shape.name(),
            args.size.name(),
            args.orientation.name(),
            declared.join(", ")
        )));
    };
    if args.attempt >= design.attempts_per_configuration {
        return Err(Failure::input(anyhow::anyhow!(
            "--attempt {}: {} has {} attempts per configuration (simulate.attempts_per_configuration); give 0 to {}",
            args.attempt,
            args.manifest.display(),
            design.attempts_per_configuration,
            design.attempts_per_configuration - 1
        )));
    }
    let global = config_index as u64 * design.attempts_per_configuration + args.attempt;
    let state = attempt_state(&design, global, args.moment)?;
    let size_error = |error: RenderError| match error {
        RenderError::Size { .. } => Failure::input(error),
        other => Failure::from(other),
    };
    let mut offscreen =
        Offscreen::new(&state.world.model, args.width, args.height).map_err(size_error)?;
    // Aim at the palm and object where they are at the moment drawn.
    let (palm, object) = state.palm_and_object();
    let view = args
        .camera
        .pose(palm, object, geometry::norm(state.world.object.dimensions));
    let image = offscreen.render(&state.world.model, &state.qpos, &view)?;
    write_file_atomic(&args.output, &image.to_png())
        .with_context(|| format!("writing {}", args.output.display()))?;
    let speeds: Vec<String> = state
        .setup
        .plan
        .finger_speed
        .iter()
        .map(|s| format!("{s:+.2}"))
        .collect();
    eprintln!(
        "wrote {}: episode {global} ({} {} {}, attempt {}), {} moment, {} camera; {} (object \
         rose {:.3} m), finger speeds {} rad/s",
        args.output.display(),
        args.shape.name(),
        args.size.name(),
        args.orientation.name(),
        args.attempt,
        args.moment.name(),
        args.camera.name(),
        if state.episode.success {
            "success"
        } else {
            "failure"
        },
        state.episode.object_rise,
        speeds.join(", ")
    );
    Ok(())
}
