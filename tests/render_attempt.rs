//! Offscreen pictures of a smoke-experiment attempt by MuJoCo's renderer: the image is neither
//! empty nor uniform, and the object and the hand show where the camera's projection puts
//! them (the pixel at the projected object centre or palm changes when that body is moved out
//! of the scene). `graspx render` writes a PNG, refuses bad arguments with exit code 2, and
//! without EGL says what to install.
//!
//! Where no EGL is available the picture tests print SKIPPED, except in CI (CI=true), where
//! `.ci/run` installs it and they fail instead.

mod support;

use std::path::Path;
use std::process::Command;

use graspx::manifest::Manifest;
use graspx::render::{
    CameraView, INSTALL_HINT, Image, Offscreen, RenderError, RenderMoment, attempt_state,
};
use graspx::simulate::design::Design;
use graspx::simulate::plan::AttemptKey;
use graspx::simulate::stage::SimulateStage;
use graspx::vocabulary::{Orientation, Shape, Size};

const WIDTH: u32 = 320;
const HEIGHT: u32 = 240;

fn smoke() -> (Design, std::path::PathBuf) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/smoke.toml");
    let manifest = Manifest::load(&path).unwrap();
    (SimulateStage::new(&manifest).design(), path)
}

/// A renderer, or None (after saying why) where this machine has no EGL.
fn offscreen(model: &mujoco_rs::prelude::MjModel) -> Option<Offscreen> {
    match Offscreen::new(model, WIDTH, HEIGHT) {
        Ok(offscreen) => Some(offscreen),
        Err(error @ RenderError::Unavailable { .. }) => {
            support::skip(&error.to_string());
            None
        }
        Err(error) => panic!("{error}"),
    }
}

fn distinct_colours(image: &Image) -> usize {
    let mut colours: Vec<[u8; 3]> = image.rgb.chunks(3).map(|p| [p[0], p[1], p[2]]).collect();
    colours.sort_unstable();
    colours.dedup();
    colours.len()
}

/// Summed absolute channel difference of two images at (column, row), the largest over the
/// pixel's 3 × 3 neighbourhood's centre only (the projection is exact to well under a pixel).
fn difference_at(a: &Image, b: &Image, [x, y]: [f64; 2]) -> u32 {
    let (column, row) = (x.round() as u32, y.round() as u32);
    let (p, q) = (a.pixel(column, row), b.pixel(column, row));
    p.iter()
        .zip(q)
        .map(|(&u, v)| u32::from(u.abs_diff(v)))
        .sum()
}

fn inside(point: [f64; 2]) -> bool {
    (2.0..f64::from(WIDTH) - 2.0).contains(&point[0])
        && (2.0..f64::from(HEIGHT) - 2.0).contains(&point[1])
}

#[test]
fn pictures_show_hand_and_object_where_the_camera_projects_them() {
    let (design, _) = smoke();
    let key = AttemptKey {
        shape: Shape::Box,
        size: Size::Large,
        orientation: Orientation::Normal,
        attempt: 0,
    };
    let state = attempt_state(&design, key, RenderMoment::Saved).unwrap();
    let model = &state.world.model;
    let Some(mut offscreen) = offscreen(model) else {
        return;
    };
    let ids = &state.world.ids;
    let (palm, object) = state.palm_and_object();
    let diagonal = graspx::geometry::norm(state.world.object.dimensions);
    let fovy = f64::from(model.vis().global.fovy);
    // The same state with the object, or the whole hand, carried 10 m aside.
    let mut no_object = state.qpos.clone();
    no_object[ids.object_qpos] += 10.0;
    let mut no_hand = state.qpos.clone();
    no_hand[ids.slide_qpos[0]] += 10.0;

    for camera in CameraView::ALL {
        let view = camera.pose(palm, object, diagonal);
        let full = offscreen.render(model, &state.qpos, &view).unwrap();
        assert_eq!(full.rgb.len(), (WIDTH * HEIGHT * 3) as usize);
        assert!(full.rgb.iter().any(|&c| c > 0), "{camera:?}: black image");
        let colours = distinct_colours(&full);
        assert!(colours > 100, "{camera:?}: only {colours} colours");

        let object_pixel = view.project(object, fovy, WIDTH, HEIGHT).unwrap();
        assert!(
            inside(object_pixel),
            "{camera:?}: object at {object_pixel:?}"
        );
        let without_object = offscreen.render(model, &no_object, &view).unwrap();
        let change = difference_at(&full, &without_object, object_pixel);
        assert!(
            change > 30,
            "{camera:?}: removing the object changes its projected pixel by only {change}"
        );

        // From the front the object stands between camera and palm; from the side the palm
        // is in plain view.
        if camera == CameraView::Side {
            let palm_pixel = view.project(palm, fovy, WIDTH, HEIGHT).unwrap();
            assert!(inside(palm_pixel), "{camera:?}: palm at {palm_pixel:?}");
            let without_hand = offscreen.render(model, &no_hand, &view).unwrap();
            let change = difference_at(&full, &without_hand, palm_pixel);
            assert!(
                change > 30,
                "{camera:?}: removing the hand changes the palm's pixel by only {change}"
            );
        }
        // A corner of the image is far from both: the same with or without the object.
        assert_eq!(full.pixel(0, 0), without_object.pixel(0, 0));
    }
    // Re-rendering is deterministic (the report's pictures are compared byte for byte).
    let view = CameraView::Front.pose(palm, object, diagonal);
    let once = offscreen.render(model, &state.qpos, &view).unwrap();
    let again = offscreen.render(model, &state.qpos, &view).unwrap();
    assert_eq!(once, again);
}

#[test]
fn graspx_render_writes_a_png_and_refuses_bad_arguments() {
    let (_, manifest) = smoke();
    let dir = tempfile::tempdir().unwrap();
    let output = dir.path().join("a.png");
    let render = |extra: &[&str], env: Option<(&str, &str)>| {
        let mut command = Command::new(env!("CARGO_BIN_EXE_graspx"));
        command.arg("render").arg(&manifest).args([
            "--shape",
            "box",
            "--size",
            "large",
            "--orientation",
            "normal",
            "--output",
            output.to_str().unwrap(),
        ]);
        command.args(extra);
        if let Some((key, value)) = env {
            command.env(key, value);
        }
        command.output().unwrap()
    };

    let out = render(&["--attempt", "20"], None);
    assert_eq!(out.status.code(), Some(2));
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(text.contains("give 0 to 19"), "{text}");

    let out = render(&["--attempt", "0", "--width", "5000"], None);
    let text = String::from_utf8_lossy(&out.stderr);
    if !text.contains(INSTALL_HINT) {
        assert_eq!(out.status.code(), Some(2), "{text}");
        assert!(text.contains("1280"), "{text}");
    }

    // No EGL vendor library: the message says what to install.
    let out = render(
        &["--attempt", "0"],
        Some(("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent.json")),
    );
    let text = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains(INSTALL_HINT), "{text}");

    let out = render(
        &["--attempt", "3", "--moment", "lifted", "--camera", "side"],
        None,
    );
    let text = String::from_utf8_lossy(&out.stderr);
    if text.contains(INSTALL_HINT) {
        support::skip(&text);
        return;
    }
    assert!(out.status.success(), "{text}");
    assert!(text.contains("lifted moment, side camera"), "{text}");
    let decoder = png::Decoder::new(std::fs::File::open(&output).unwrap());
    let reader = decoder.read_info().unwrap();
    assert_eq!((reader.info().width, reader.info().height), (640, 480));
}
