//! Makes MuJoCo 3.17.0 available to every binary this package links, and compiles the ONNX
//! protobuf schema (`proto/onnx.proto`) into Rust message types for `graspx export`.
//!
//! Either the user points `MUJOCO_DYNAMIC_LINK_DIR` at their own MuJoCo, or we fetch the pinned
//! library from the PyPI wheel (`.mujoco/fetch.py`, hash-checked) into `.mujoco/lib`, where the
//! checked-in `.mujoco/mujoco.pc` already told mujoco-rs to link it. Either way the binaries get
//! an rpath to that folder, so they run without `LD_LIBRARY_PATH`, also after `cargo install`.
use std::path::PathBuf;
use std::process::Command;

fn main() {
    compile_onnx_proto();
    record_commit();
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    println!("cargo::rerun-if-changed=.mujoco/fetch.py");
    if std::env::var_os("DOCS_RS").is_some() {
        return;
    }
    let lib_dir = match std::env::var_os("MUJOCO_DYNAMIC_LINK_DIR") {
        Some(dir) => PathBuf::from(dir),
        None => fetch_pinned_library(),
    };
    println!("cargo::rustc-link-arg=-Wl,-rpath,{}", lib_dir.display());
}

fn fetch_pinned_library() -> PathBuf {
    let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let lib_dir = root.join(".mujoco").join("lib");
    println!(
        "cargo::rerun-if-changed={}",
        lib_dir.join("libmujoco.so.3.17.0").display()
    );
    let python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".to_owned());
    let status = Command::new(&python)
        .arg(root.join(".mujoco").join("fetch.py"))
        .status()
        .unwrap_or_else(|e| {
            panic!(
                "could not run `{python}` to fetch MuJoCo 3.17.0 ({e}); install python3 with pip, \
                 or set MUJOCO_DYNAMIC_LINK_DIR to a folder holding MuJoCo 3.17.0's libmujoco.so"
            )
        });
    if !status.success() {
        panic!(
            "fetching MuJoCo 3.17.0 failed (see the message above); or set \
             MUJOCO_DYNAMIC_LINK_DIR to a folder holding MuJoCo 3.17.0's libmujoco.so"
        );
    }
    lib_dir
}

/// The commit built, for `graspx --version` (GRASPX_COMMIT; "unknown" outside a git checkout,
/// with "-modified" when the work tree differs from it).
fn record_commit() {
    let git = |args: &[&str]| {
        Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
    };
    let commit = match git(&["rev-parse", "--short=12", "HEAD"]) {
        Some(hash) if !hash.is_empty() => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|changes| !changes.is_empty());
            if dirty {
                format!("{hash}-modified")
            } else {
                hash
            }
        }
        _ => "unknown".to_owned(),
    };
    println!("cargo::rustc-env=GRASPX_COMMIT={commit}");
    if let Some(head) = git(&["rev-parse", "--git-path", "HEAD"]) {
        println!("cargo::rerun-if-changed={head}");
    }
    if let Some(index) = git(&["rev-parse", "--git-path", "index"]) {
        println!("cargo::rerun-if-changed={index}");
    }
}

/// `proto/onnx.proto` → `$OUT_DIR/onnx.rs`, with protox parsing it so no `protoc` is needed.
fn compile_onnx_proto() {
    println!("cargo::rerun-if-changed=proto/onnx.proto");
    let descriptors = protox::compile(["onnx.proto"], ["proto"])
        .unwrap_or_else(|e| panic!("proto/onnx.proto does not compile: {e}"));
    prost_build::Config::new()
        .compile_fds(descriptors)
        .unwrap_or_else(|e| panic!("generating the ONNX message types failed: {e}"));
}
