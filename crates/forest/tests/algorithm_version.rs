//! A fitted forest is pinned to [`ALGORITHM_VERSION`]: a small forest fitted on a fixed table
//! must equal, byte for byte, the JSON stored for the current version in `tests/golden/`. A
//! change that alters forests fails here until the version is bumped (so that every stage's
//! cache key changes with it) and the new forest is stored:
//! `GRASPX_UPDATE_GOLDEN=1 cargo test -p graspx-forest --test algorithm_version`.

mod common;

use std::path::PathBuf;

use graspx_forest::{ALGORITHM_VERSION, Fit, MaxFeatures, RandomForestParams};
use linfa::Dataset;

fn golden_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("forest_v{ALGORITHM_VERSION}.json"))
}

#[test]
fn the_fitted_forest_is_the_one_stored_for_this_algorithm_version() {
    // Many more rows than bins, so cuts inside bins matter, in trees kept small by their depth.
    let (x, y) = common::synthetic(20_000, 30, 0, 11);
    let forest = RandomForestParams::new()
        .trees(3)
        .seed(5)
        .min_samples_leaf(150)
        .max_features(MaxFeatures::Sqrt)
        .fit(&Dataset::new(x, y))
        .expect("fit");
    let json = forest.to_json().expect("json");
    let path = golden_path();
    if std::env::var_os("GRASPX_UPDATE_GOLDEN").is_some() {
        std::fs::write(&path, &json).expect("write golden");
    }
    let stored = std::fs::read_to_string(&path).unwrap_or_else(|error| {
        panic!(
            "{}: {error}; a new ALGORITHM_VERSION needs its forest stored: GRASPX_UPDATE_GOLDEN=1 cargo test -p graspx-forest --test algorithm_version",
            path.display()
        )
    });
    assert!(
        json == stored,
        "the fitted forest differs from {}: if the change is meant to alter forests, bump graspx_forest::ALGORITHM_VERSION and store the new forest (GRASPX_UPDATE_GOLDEN=1 cargo test -p graspx-forest --test algorithm_version); if not, it is a bug",
        path.display()
    );
}
