//! MuJoCo's renderer without a window: mujoco-rs's `MjRenderer` on a headless EGL context
//! (Mesa's llvmpipe software rasteriser where there is no GPU), drawing a scene's state from a
//! [`ViewPose`] into an RGB [`Image`].
//!
//! Without EGL the renderer cannot start; the error says what to install ([`INSTALL_HINT`]) and
//! everything else in graspx runs as before.

use std::sync::{Mutex, MutexGuard};

use mujoco_rs::prelude::*;
use mujoco_rs::renderer::{MjRenderer, RendererError};

use super::camera::ViewPose;

/// What makes offscreen rendering work on Debian/Ubuntu (EGL, Mesa's EGL driver and its
/// software rasteriser); the scenes ask for nothing beyond OpenGL 2.
pub const INSTALL_HINT: &str = "apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri";

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "offscreen rendering is not available here ({reason}); install EGL with Mesa: \
         `{INSTALL_HINT}`"
    )]
    Unavailable { reason: String },
    #[error("an image of {width} × {height} pixels is outside 1 × 1 to {max_width} × {max_height}")]
    Size {
        width: u32,
        height: u32,
        max_width: u32,
        max_height: u32,
    },
    #[error("MuJoCo's renderer failed: {0}")]
    Render(String),
}

/// An 8-bit RGB image, rows from the top.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

impl Image {
    /// The pixel at (column, row).
    pub fn pixel(&self, column: u32, row: u32) -> [u8; 3] {
        let at = 3 * (row as usize * self.width as usize + column as usize);
        [self.rgb[at], self.rgb[at + 1], self.rgb[at + 2]]
    }

    /// The image as PNG bytes.
    pub fn to_png(&self) -> Vec<u8> {
        let mut bytes = Vec::new();
        let mut encoder = png::Encoder::new(&mut bytes, self.width, self.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Default);
        // Writing into a Vec cannot fail, and the buffer's size matches the header.
        let mut writer = encoder.write_header().expect("PNG header into memory");
        writer
            .write_image_data(&self.rgb)
            .expect("PNG data into memory");
        writer.finish().expect("PNG end into memory");
        bytes
    }
}

/// One renderer at a time per process: MuJoCo loads its OpenGL functions per context, and
/// tests run stages on several threads at once.
static RENDERING: Mutex<()> = Mutex::new(());

/// An offscreen renderer of one image size, for models of any scene.
pub struct Offscreen {
    // Dropped before the guard: the GL context goes while the lock is still held.
    renderer: MjRenderer,
    width: u32,
    height: u32,
    _exclusive: MutexGuard<'static, ()>,
}

fn render_error(error: RendererError) -> RenderError {
    RenderError::Render(format!("{error}: {error:?}"))
}

impl Offscreen {
    /// A renderer for `width` × `height` images of `model`'s scene (at most the scene's
    /// offscreen buffer, 1280 × 960 for graspx scenes).
    pub fn new(model: &MjModel, width: u32, height: u32) -> Result<Offscreen, RenderError> {
        let global = &model.vis().global;
        let (max_width, max_height) = (global.offwidth as u32, global.offheight as u32);
        if width == 0 || height == 0 || width > max_width || height > max_height {
            return Err(RenderError::Size {
                width,
                height,
                max_width,
                max_height,
            });
        }
        // A panic elsewhere while rendering leaves nothing half-done that the lock protects.
        let exclusive = RENDERING
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        let renderer = MjRenderer::builder()
            .width(width)
            .height(height)
            .rgb(true)
            .depth(false)
            .build(model)
            .map_err(|error| match error {
                RendererError::GlutinError(inner) => RenderError::Unavailable {
                    reason: inner.to_string(),
                },
                other => render_error(other),
            })?;
        Ok(Offscreen {
            renderer,
            width,
            height,
            _exclusive: exclusive,
        })
    }

    /// Draws `model` with joint positions `qpos` (kinematics only: nothing is simulated) as
    /// seen from `view`.
    pub fn render(
        &mut self,
        model: &MjModel,
        qpos: &[f64],
        view: &ViewPose,
    ) -> Result<Image, RenderError> {
        let mut data = MjData::new(model);
        data.qpos_mut().copy_from_slice(qpos);
        data.forward();
        self.renderer.set_camera(view.camera());
        self.renderer.sync_data(&mut data).map_err(render_error)?;
        self.renderer.render().map_err(render_error)?;
        let rgb = self
            .renderer
            .rgb_flat()
            .ok_or_else(|| RenderError::Render("no RGB buffer".into()))?
            .to_vec();
        Ok(Image {
            width: self.width,
            height: self.height,
            rgb,
        })
    }
}
