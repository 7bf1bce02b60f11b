//! The generated MJCF loads in MuJoCo for every configuration, and the checked-in models under
//! `models/` are exactly what the generator writes.

mod support;

use graspx::scene::{self, SceneSpec};
use graspx::vocabulary::{Orientation, Shape, Size};
use mujoco_rs::prelude::*;

#[test]
fn every_configuration_compiles_with_17_rangefinders() {
    for shape in Shape::ALL {
        for size in Size::ALL {
            for orientation in Orientation::ALL {
                let spec = SceneSpec {
                    shape,
                    size,
                    orientation,
                    timestep: scene::DEFAULT_TIMESTEP,
                };
                let model = MjModel::from_xml_string(&spec.xml())
                    .unwrap_or_else(|e| panic!("{shape:?} {size:?} {orientation:?}: {e}"));
                assert_eq!(model.ffi().nsensordata, 17);
                assert_eq!(model.ffi().nu, 6);
                let mut data = MjData::new(&model);
                data.forward();
                assert!(data.qpos().iter().all(|v| v.is_finite()));
            }
        }
    }
}

fn repo_file(path: &str) -> String {
    let full = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{}: {e}", full.display()))
}

#[test]
fn checked_in_models_match_the_generator() {
    assert_eq!(
        repo_file("models/jaco2_3f/jaco2_3f.xml"),
        scene::hand_only_xml(),
        "regenerate with `graspx scene --hand-only`"
    );
    assert_eq!(
        repo_file("models/jaco2_3f/scene.xml"),
        scene::reference_scene().xml(),
        "regenerate with `graspx scene`"
    );
    for shape in Shape::ALL {
        let spec = scene::gallery_scene(shape);
        let path = format!("models/grasp_objects/{}.xml", shape.name());
        assert_eq!(
            repo_file(&path),
            spec.xml(),
            "{path}: regenerate with `graspx scene --shape {}`",
            shape.name()
        );
    }
}

#[test]
fn python_mujoco_loads_a_generated_scene_where_python_has_it() {
    let Some(python) = support::python_with("mujoco") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.xml");
    let spec = SceneSpec {
        shape: Shape::Hourglass,
        size: Size::Small,
        orientation: Orientation::Rotated,
        timestep: 0.002,
    };
    std::fs::write(&path, spec.xml()).unwrap();
    let script = "import mujoco,sys; m=mujoco.MjModel.from_xml_path(sys.argv[1]); d=mujoco.MjData(m); mujoco.mj_step(m,d); print(m.nsensordata)";
    let out = std::process::Command::new(&python)
        .args(["-c", script, path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "17");
}

fn graspx_scene(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    support::graspx(dir, &[&["scene"], args].concat())
}

#[test]
fn graspx_scene_of_a_manifest_uses_its_settings_and_its_configurations() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("m.toml"),
        "[experiment]\nname = \"s\"\n[simulate]\nshapes = [\"box\", \"vase\"]\nsizes = [\"small\"]\ntimestep = 0.001\n",
    )
    .unwrap();
    let chosen = graspx_scene(
        dir.path(),
        &[
            "m.toml",
            "--shape",
            "vase",
            "--size",
            "small",
            "--orientation",
            "rotated",
        ],
    );
    assert!(
        chosen.status.success(),
        "{}",
        String::from_utf8_lossy(&chosen.stderr)
    );
    let expected = SceneSpec {
        shape: Shape::Vase,
        size: Size::Small,
        orientation: Orientation::Rotated,
        timestep: 0.001,
    };
    assert_eq!(String::from_utf8(chosen.stdout).unwrap(), expected.xml());

    // Without options: the manifest's first configuration.
    let first = graspx_scene(dir.path(), &["m.toml"]);
    let expected = SceneSpec {
        shape: Shape::Box,
        orientation: Orientation::Normal,
        ..expected
    };
    assert_eq!(String::from_utf8(first.stdout).unwrap(), expected.xml());

    // A configuration the experiment does not simulate is bad input, named.
    let other = graspx_scene(dir.path(), &["m.toml", "--size", "large"]);
    assert_eq!(other.status.code(), Some(2));
    let message = String::from_utf8_lossy(&other.stderr);
    assert!(
        message.contains("--size large") && message.contains("[small]"),
        "{message}"
    );

    // Without a manifest, the defaults and --timestep, as before.
    let plain = graspx_scene(dir.path(), &["--shape", "box", "--timestep", "0.004"]);
    let expected = SceneSpec {
        shape: Shape::Box,
        size: Size::Medium,
        orientation: Orientation::Normal,
        timestep: 0.004,
    };
    assert_eq!(String::from_utf8(plain.stdout).unwrap(), expected.xml());
    let both = graspx_scene(dir.path(), &["m.toml", "--timestep", "0.004"]);
    assert_eq!(
        both.status.code(),
        Some(2),
        "a manifest brings its own timestep"
    );
}
