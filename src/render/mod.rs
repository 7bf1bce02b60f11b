//! Pictures of grasp attempts, so a researcher sees what the numbers describe: an attempt is
//! re-simulated deterministically (its draws depend only on the experiment seed and its index)
//! to the moment asked for ([`state`]), viewed from a named camera ([`camera`]) and drawn by
//! MuJoCo's own renderer offscreen ([`offscreen`]: mujoco-rs's `MjRenderer` on a headless EGL
//! context, which Mesa's software rasteriser provides on machines without a GPU).
//! `graspx render` draws one attempt; the evaluate stage draws a gallery ([`gallery`]).

pub mod camera;
pub mod gallery;
pub mod offscreen;
pub mod state;

pub use camera::{CameraView, ViewPose};
pub use offscreen::{INSTALL_HINT, Image, Offscreen, RenderError};
pub use state::{AttemptState, RenderMoment, attempt_state};
