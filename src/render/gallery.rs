//! The report's gallery: for each shape, its first successful and first failed stable attempt
//! (by attempt index), re-simulated and drawn at the saved moment from both cameras, with a
//! caption of the outcome and the closing speeds.

use std::fmt::Write as _;

use super::camera::CameraView;
use super::offscreen::{Offscreen, RenderError};
use super::state::{RenderMoment, attempt_state};
use crate::geometry;
use crate::simulate::design::Design;
use crate::simulate::plan::FingerMotion;
use crate::vocabulary::Shape;

/// Image size of the gallery's pictures (px).
pub const WIDTH: u32 = 320;
pub const HEIGHT: u32 = 240;

/// The gallery as the report shows it: drawn, or omitted with the reason (no OpenGL here).
#[derive(Debug, Clone, PartialEq)]
pub enum Gallery {
    Drawn(Vec<GalleryEntry>),
    Omitted(String),
}

/// One attempt in the gallery, its pictures as PNG bytes by camera.
#[derive(Debug, Clone, PartialEq)]
pub struct GalleryEntry {
    pub shape: Shape,
    pub success: bool,
    pub caption: String,
    pub pictures: Vec<(CameraView, Vec<u8>)>,
}

impl GalleryEntry {
    /// The file of one picture, relative to the report: `figures/gallery/<shape>_<outcome>_<camera>.png`.
    pub fn file(&self, camera: CameraView) -> String {
        let outcome = if self.success { "success" } else { "failure" };
        format!(
            "figures/gallery/{}_{outcome}_{}.png",
            self.shape.name(),
            camera.name()
        )
    }
}

/// The gallery's attempts: for each shape of `shapes`, the first stable success and the first
/// stable failure among `(episode, success)` in index order (None where a shape has none).
pub fn pick(
    design: &Design,
    shapes: &[Shape],
    attempts: impl Iterator<Item = (u64, bool)> + Clone,
) -> Vec<(Shape, bool, Option<u64>)> {
    let mut picked = Vec::new();
    for &shape in shapes {
        for success in [true, false] {
            let first = attempts
                .clone()
                .filter(|&(episode, s)| {
                    let (configuration, _) = design.locate(episode);
                    s == success && design.configurations[configuration].0 == shape
                })
                .map(|(episode, _)| episode)
                .min();
            picked.push((shape, success, first));
        }
    }
    picked
}

/// Re-simulates and draws the picked attempts, calling `tick` after each.
pub fn render(
    design: &Design,
    picked: &[(Shape, bool, Option<u64>)],
    tick: &dyn Fn(),
) -> Result<Vec<GalleryEntry>, RenderError> {
    let mut renderer: Option<Offscreen> = None;
    let mut entries = Vec::new();
    for &(shape, success, episode) in picked {
        let Some(episode) = episode else { continue };
        let state = attempt_state(design, episode, RenderMoment::Saved).map_err(|error| {
            RenderError::Render(format!("re-simulating attempt {episode}: {error}"))
        })?;
        if renderer.is_none() {
            renderer = Some(Offscreen::new(&state.world.model, WIDTH, HEIGHT)?);
        }
        let offscreen = renderer.as_mut().expect("created above");
        let (palm, object) = state.palm_and_object();
        let diagonal = geometry::norm(state.world.object.dimensions);
        let mut pictures = Vec::new();
        for camera in CameraView::ALL {
            let view = camera.pose(palm, object, diagonal);
            let image = offscreen.render(&state.world.model, &state.qpos, &view)?;
            pictures.push((camera, image.to_png()));
        }
        let setup = &state.setup;
        let mut caption = format!(
            "{}: attempt {} of {} {} {} (episode {episode}); object rose {:.3} m.",
            if state.episode.success {
                "Success"
            } else {
                "Failure"
            },
            setup.attempt_in_config,
            shape.name(),
            setup.size.name(),
            setup.orientation.name(),
            state.episode.object_rise
        );
        let speeds: Vec<String> = setup
            .plan
            .finger_speed
            .iter()
            .map(|s| format!("{s:+.2}"))
            .collect();
        let _ = write!(
            caption,
            " Finger speeds f1–f3 {} rad/s ({}).",
            speeds.join(", "),
            match setup.plan.motion {
                FingerMotion::Closing => "closing",
                FingerMotion::Random => "random motion",
            }
        );
        if state.episode.success != success {
            let _ = write!(
                caption,
                " (Re-simulated with a different outcome from the table's: the simulation is not \
                 reproducing the stored run.)"
            );
        }
        entries.push(GalleryEntry {
            shape,
            success,
            caption,
            pictures,
        });
        tick();
    }
    Ok(entries)
}
