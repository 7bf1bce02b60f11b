//! The crate's layering, as `src/lib.rs` states it, holds: no module imports from its own layer
//! or from a layer below it. The layer list is read from `src/lib.rs`'s doc comment, so the doc
//! and the check are one list.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

/// `module → layer` from the numbered list under `# Layers` in `src/lib.rs`.
fn layers(lib: &str) -> BTreeMap<String, usize> {
    let mut layers = BTreeMap::new();
    let mut in_list = false;
    for line in lib.lines().filter_map(|l| l.strip_prefix("//!")) {
        let line = line.trim();
        if line == "# Layers" {
            in_list = true;
            continue;
        }
        if !in_list {
            continue;
        }
        let Some((number, rest)) = line.split_once(". ") else {
            continue;
        };
        let Ok(layer) = number.parse::<usize>() else {
            continue;
        };
        let names = rest.split(':').next().unwrap_or_default();
        for name in names.split('`').skip(1).step_by(2) {
            layers.insert(name.to_owned(), layer);
        }
    }
    layers
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The modules a source file names as `crate::<module>`, outside comments, with line numbers.
fn crate_paths(source: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (number, line) in source.lines().enumerate() {
        let code = line.split("//").next().unwrap_or_default();
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            let after = &rest[at + "crate::".len()..];
            let name: String = after
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            let preceded_by_path = rest[..at].ends_with("::") || rest[..at].ends_with('$');
            if !name.is_empty() && !preceded_by_path {
                found.push((number + 1, name));
            }
            rest = after;
        }
    }
    found
}

#[test]
fn no_module_imports_from_its_own_layer_or_below() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib = fs::read_to_string(root.join("lib.rs")).unwrap();
    let layers = layers(&lib);
    assert!(
        layers.len() >= 16,
        "the layer list in src/lib.rs was not found or is incomplete: {layers:?}"
    );

    let mut files = Vec::new();
    rust_files(&root, &mut files);
    let mut violations = Vec::new();
    for file in files {
        let relative = file.strip_prefix(&root).unwrap();
        let first = relative.components().next().unwrap().as_os_str();
        let module = first.to_string_lossy().trim_end_matches(".rs").to_owned();
        if module == "lib" || module == "main" {
            continue;
        }
        let Some(&own) = layers.get(&module) else {
            violations.push(format!(
                "src/{}: module `{module}` is in no layer of src/lib.rs",
                relative.display()
            ));
            continue;
        };
        let source = fs::read_to_string(&file).unwrap();
        for (line, used) in crate_paths(&source) {
            if used == module || used == "forest" {
                continue;
            }
            match layers.get(&used) {
                Some(&layer) if layer < own => {}
                Some(&layer) => violations.push(format!(
                    "src/{}:{line}: `{module}` (layer {own}) uses `crate::{used}` (layer {layer})",
                    relative.display()
                )),
                None => violations.push(format!(
                    "src/{}:{line}: `crate::{used}` is in no layer of src/lib.rs",
                    relative.display()
                )),
            }
        }
    }
    assert!(
        violations.is_empty(),
        "layering violations:\n{}",
        violations.join("\n")
    );
}

#[test]
fn the_checker_sees_an_upward_import() {
    let layers = layers("//! # Layers\n//! 1. `low`: below.\n//! 2. `high`, `beside`: above.\n");
    assert_eq!(layers["low"], 1);
    assert_eq!(layers["high"], 2);
    assert_eq!(layers["beside"], 2);
    let paths = crate_paths("use crate::high::X; // crate::ignored\nlet a = $crate::no;\n");
    assert_eq!(paths, vec![(1, "high".to_owned())]);
}
