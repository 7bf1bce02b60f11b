//! `graspx render`: one attempt of an experiment, re-simulated and drawn offscreen by MuJoCo's
//! renderer at a chosen moment from a chosen camera, written as a PNG.

use std::path::PathBuf;

use anyhow::Context;

use super::Failure;
use super::experiment::load;
use super::output::OutputFile;
use crate::engine::atomic::write_file_atomic;
use crate::geometry;
use crate::render::gallery::closing_speeds;
use crate::render::{CameraView, Offscreen, RenderError, RenderMoment, attempt_state};
use crate::simulate::design::Design;
use crate::simulate::plan::AttemptKey;
use crate::simulate::stage::SimulateStage;
use crate::vocabulary::{GraspOutcome, Orientation, Shape, Size};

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
    /// The attempt within its configuration (0-based; attempt_in_config in episodes.parquet).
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
    let output = OutputFile::check("--output", &args.output, &[("MANIFEST", &args.manifest)])?;
    let manifest = load(&args.manifest)?;
    let design = SimulateStage::new(&manifest).design();
    let key = attempt_key(args, &design)?;
    let state = attempt_state(&design, key, args.moment)?;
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
    write_file_atomic(&output.target, &image.to_png())
        .with_context(|| format!("writing {}", output.target.display()))?;
    eprintln!(
        "wrote {}: {} {} {} attempt {}, {} moment, {} camera; {}: {} (`{}`), the object's centre \
         peaked at {:.3} m above the table; {}",
        output.describe(),
        key.shape.name(),
        key.size.name(),
        key.orientation.name(),
        key.attempt,
        args.moment.name(),
        args.camera.name(),
        GraspOutcome::of(state.episode.success).name(),
        state.episode.end.description(),
        state.episode.end.name(),
        state.episode.object_peak_height,
        closing_speeds(&state.plan)
    );
    Ok(())
}

/// The attempt asked for, if the manifest's design has it.
fn attempt_key(args: &RenderArgs, design: &Design) -> Result<AttemptKey, Failure> {
    let declared = |name: &str, list: Vec<&str>| {
        Failure::input(anyhow::anyhow!(
            "{}: [simulate] has no {name} {}; it declares: {} (give one of those, or add it to \
             [simulate] {name}s)",
            args.manifest.display(),
            match name {
                "shape" => args.shape.name(),
                "size" => args.size.name(),
                _ => args.orientation.name(),
            },
            list.join(", ")
        ))
    };
    if !design.shapes.contains(&args.shape) {
        return Err(declared(
            "shape",
            design.shapes.iter().map(|s| s.name()).collect(),
        ));
    }
    if !design.sizes.contains(&args.size) {
        return Err(declared(
            "size",
            design.sizes.iter().map(|s| s.name()).collect(),
        ));
    }
    if !design.orientations.contains(&args.orientation) {
        return Err(declared(
            "orientation",
            design.orientations.iter().map(|o| o.name()).collect(),
        ));
    }
    // With the class balance a stream may walk past attempts_per_configuration, up to its share
    // of the file's attempt limit.
    let attempts = match design.balance {
        None => design.attempts_per_configuration,
        Some(balance) => balance
            .limit(design.file_target())
            .div_ceil(design.orientations.len() as u64),
    };
    if args.attempt >= attempts {
        return Err(Failure::input(anyhow::anyhow!(
            "--attempt {}: {} simulates at most {attempts} attempts per configuration \
             ([simulate] attempts_per_configuration{}); give 0 to {}",
            args.attempt,
            args.manifest.display(),
            if design.balance.is_some() {
                " and the balance's attempt_limit"
            } else {
                ""
            },
            attempts.saturating_sub(1)
        )));
    }
    Ok(AttemptKey {
        shape: args.shape,
        size: args.size,
        orientation: args.orientation,
        attempt: args.attempt,
    })
}
