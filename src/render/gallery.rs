//! The report's gallery: for each shape, its first successful and first failed stable attempt
//! (by attempt index), re-simulated and drawn at the saved moment from both cameras, with a
//! caption of the outcome and the closing speeds.

use std::fmt::Write as _;

use super::camera::CameraView;
use super::offscreen::{Offscreen, RenderError};
use super::state::{RenderMoment, attempt_state};
use crate::dataset::measured::LABEL_COLUMN;
use crate::engine::{Table, TableError};
use crate::geometry;

use crate::simulate::design::Design;
use crate::simulate::plan::{AttemptKey, AttemptPlan, FingerMotion};
use crate::vocabulary::{GraspOutcome, Shape};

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
        let outcome = GraspOutcome::of(self.success).name();
        format!(
            "figures/gallery/{}_{outcome}_{}.png",
            self.shape.name(),
            camera.name()
        )
    }
}

/// An attempt the gallery may show: a recorded, stable row of `episodes.parquet`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    pub episode: u64,
    pub key: AttemptKey,
    pub success: bool,
}

/// The recorded, stable attempts of an `episodes.parquet` batch, in episode order: the rows the
/// metrics table and the classifiers are made of.
pub fn candidates(table: &Table<'_>) -> Result<Vec<Candidate>, TableError> {
    let episode = table.u64s("episode")?;
    let (shape, size) = (table.strings("shape")?, table.strings("size")?);
    let orientation = table.strings("orientation")?;
    let attempt = table.u32s("attempt_in_config")?;
    let success = table.bools(LABEL_COLUMN)?;
    let unstable = table.bools("unstable")?;
    let recorded = table.bools("recorded")?;
    let mut out = Vec::new();
    for row in 0..table.rows() {
        if !recorded.get(row)? || unstable.get(row)? {
            continue;
        }
        out.push(Candidate {
            episode: episode.get(row)?,
            key: AttemptKey {
                shape: shape.parse(row)?,
                size: size.parse(row)?,
                orientation: orientation.parse(row)?,
                attempt: u64::from(attempt.get(row)?),
            },
            success: success.get(row)?,
        });
    }
    out.sort_by_key(|c| c.episode);
    Ok(out)
}

/// The gallery's attempts: for each shape of `shapes`, its first success and its first failure
/// among `candidates` (None where a shape has none).
pub fn pick(shapes: &[Shape], candidates: &[Candidate]) -> Vec<(Shape, bool, Option<Candidate>)> {
    let mut picked = Vec::new();
    for &shape in shapes {
        for success in [true, false] {
            let first = candidates
                .iter()
                .find(|c| c.key.shape == shape && c.success == success)
                .copied();
            picked.push((shape, success, first));
        }
    }
    picked
}

/// Re-simulates and draws the picked attempts, calling `tick` after each.
pub fn render(
    design: &Design,
    picked: &[(Shape, bool, Option<Candidate>)],
    tick: &dyn Fn(),
) -> Result<Vec<GalleryEntry>, RenderError> {
    let mut renderer: Option<Offscreen> = None;
    let mut entries = Vec::new();
    for &(shape, success, episode) in picked {
        let Some(Candidate { episode, key, .. }) = episode else {
            continue;
        };
        let state = attempt_state(design, key, RenderMoment::Saved).map_err(|error| {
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
        let mut caption = format!(
            "{}: {} {} {}, attempt {} (episode {episode}); the lift ended as {} (`{}`), the \
             object's centre peaked at {:.3} m above the table.",
            if state.episode.success {
                "Success"
            } else {
                "Failure"
            },
            shape.name(),
            key.size.name(),
            key.orientation.name(),
            key.attempt,
            state.episode.end.description(),
            state.episode.end.name(),
            state.episode.object_peak_height
        );
        let _ = write!(caption, " {}.", closing_speeds(&state.plan));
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

/// The closing speeds of `plan` as captions and `graspx render` print them.
pub fn closing_speeds(plan: &AttemptPlan) -> String {
    let speeds: Vec<String> = plan
        .closing
        .speed
        .iter()
        .map(|s| format!("{s:+.2}"))
        .collect();
    format!(
        "Closing speeds f1–f3 {} rad/s ({})",
        speeds.join(", "),
        match plan.closing.motion {
            FingerMotion::Closing => "closing",
            FingerMotion::Random => "random motion",
        }
    )
}
