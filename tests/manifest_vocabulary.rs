//! The shared vocabulary: names, order, parsing with did-you-mean, size scales.

use graspx::suggest::did_you_mean;
use graspx::vocabulary::{Orientation, Shape, Size};

#[test]
fn shapes_sizes_and_orientations_have_the_papers_names_in_order() {
    assert_eq!(
        Shape::NAMES,
        [
            "box",
            "cylinder",
            "rectangular_bowl",
            "rounded_bowl",
            "tall_bottle",
            "short_bottle",
            "vase",
            "hourglass"
        ]
    );
    assert_eq!(Size::NAMES, ["large", "medium", "small"]);
    assert_eq!(Orientation::NAMES, ["normal", "top_down", "rotated"]);
    for (shape, name) in Shape::ALL.iter().zip(Shape::NAMES) {
        assert_eq!(shape.name(), name);
        assert_eq!(shape.to_string(), name);
        assert_eq!(name.parse::<Shape>(), Ok(*shape));
        assert_eq!(
            serde_json::to_string(shape).expect("json"),
            format!("\"{name}\"")
        );
    }
}

#[test]
fn sizes_scale_the_nominal_dimensions() {
    let scales: Vec<f64> = Size::ALL.iter().map(|size| size.scale()).collect();
    assert_eq!(scales, [1.0, 0.85, 0.70]);
}

#[test]
fn unknown_shapes_suggest_the_closest_name() {
    let error = "cylindr".parse::<Shape>().expect_err("typo");
    assert_eq!(error.kind, "shape");
    assert_eq!(error.found, "cylindr");
    assert_eq!(error.suggestion, Some("cylinder"));
    assert_eq!(
        error.to_string(),
        "unknown shape \"cylindr\" (allowed: box, cylinder, rectangular_bowl, rounded_bowl, \
         tall_bottle, short_bottle, vase, hourglass); did you mean \"cylinder\"?"
    );
    assert_eq!(
        "bowl_round".parse::<Shape>().expect_err("typo").suggestion,
        None
    );
    assert_eq!(
        "Vase".parse::<Shape>().expect_err("case").suggestion,
        Some("vase")
    );
    assert_eq!(
        "tall-bottle".parse::<Shape>().expect_err("dash").suggestion,
        Some("tall_bottle")
    );
}

#[test]
fn did_you_mean_prefers_the_fewest_edits() {
    let candidates = ["short_bottle", "tall_bottle"];
    assert_eq!(
        did_you_mean("shrt_bottle", candidates),
        Some("short_bottle")
    );
    assert_eq!(did_you_mean("tal_bottle", candidates), Some("tall_bottle"));
    assert_eq!(did_you_mean("cup", candidates), None);
    assert_eq!(
        did_you_mean("attempts", ["attempts_per_configuration", "chunk_size"]),
        Some("attempts_per_configuration")
    );
}

#[test]
fn deserialising_an_unknown_name_names_its_kind() {
    let error = serde_json::from_str::<Orientation>("\"sideways\"").expect_err("unknown");
    assert!(
        error
            .to_string()
            .starts_with("unknown orientation `sideways`, expected one of `normal`")
    );
    let wrong_type = serde_json::from_str::<Orientation>("3").expect_err("not a string");
    assert!(
        wrong_type
            .to_string()
            .contains("expected one of the orientation names"),
        "{wrong_type}"
    );
}
