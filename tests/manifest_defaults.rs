//! Defaults, canonical serialisation and the design iterator of the manifest.

use std::path::{Path, PathBuf};

use graspx::manifest::{
    ClassWeight, Criterion, Manifest, MaxFeatures, Moment, NoiseMode, PlotFormat, SelectRun,
};
use graspx::vocabulary::features::FeatureItem;
use graspx::vocabulary::registry::{MetricGroup, RANGEFINDER_GROUPS};
use graspx::vocabulary::{Configuration, Orientation, Shape, Size};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/manifests")
        .join(name)
}

fn minimal() -> Manifest {
    Manifest::from_str("[experiment]\nname = \"paper\"\n", "minimal.toml")
        .expect("minimal manifest")
}

#[test]
fn a_name_alone_gets_the_papers_values() {
    let manifest = minimal();
    assert_eq!(manifest.experiment.seed, 0);
    assert_eq!(
        manifest.experiment.output,
        Some(PathBuf::from("results/paper"))
    );
    assert_eq!(manifest.experiment.description, None);

    let simulate = &manifest.simulate;
    assert_eq!(simulate.shapes, Shape::ALL);
    assert_eq!(simulate.sizes, Size::ALL);
    assert_eq!(simulate.orientations, Orientation::ALL);
    assert_eq!(simulate.attempts_per_configuration, 1875);
    assert_eq!(simulate.chunk_size, 250);
    assert_eq!(simulate.timestep, 0.004);
    assert_eq!(simulate.finger_start_duration, 0.0);
    assert_eq!(simulate.settle_duration, 0.0);
    assert_eq!(simulate.close_duration, 1.0);
    assert_eq!(simulate.grasp_duration, 6.04);
    assert_eq!(simulate.random_motion_fraction, 0.2);
    assert_eq!(simulate.closing_speed, [0.0, 0.4]);
    assert_eq!(simulate.random_motion_speed, 0.4);
    assert_eq!(simulate.lift_speed, 0.15);
    assert_eq!(simulate.lift_finger_speed, 0.05);
    assert_eq!(simulate.lift_duration, 3.0);
    assert_eq!(simulate.success_height, 0.195);
    assert_eq!(simulate.lift_end_height, 0.4);
    assert!(simulate.end_when_decided);
    assert!((simulate.tilt_noise_sigma - 0.087).abs() < 1e-12);
    assert!((simulate.tilt_noise_clip - 0.0873).abs() < 1e-4);
    assert_eq!(simulate.object_offset.across, 0.08);
    assert_eq!(simulate.object_offset.depth, 0.03);
    assert_eq!(simulate.object_offset.depth_taper, 0.07);
    assert_eq!(simulate.object_offset.top_down_radius, 0.5);
    assert_eq!(simulate.near_contact_distance, 0.05);
    assert_eq!(simulate.start_clearance, 0.03);
    assert!(!simulate.balance.enabled);
    assert_eq!(simulate.balance.failure_fraction, 0.75);
    assert_eq!(simulate.balance.attempt_limit, 2.0);

    assert_eq!(manifest.extract.groups, MetricGroup::ALL);
    assert_eq!(manifest.extract.moment, Moment::AfterClosing);

    let select = &manifest.select;
    assert_eq!(select.test_fraction, 0.2);
    assert!(select.stratify);
    assert_eq!(select.rangefinder_groups, RANGEFINDER_GROUPS);
    assert_eq!(select.forward_min_gain, 0.01);
    assert_eq!(select.repeats, 15);
    assert_eq!(
        select.runs,
        [SelectRun::AllGroups, SelectRun::WithoutRangefinders]
    );

    let noise = &manifest.noise;
    assert_eq!(noise.max_level, 0.30);
    assert_eq!(noise.step, 0.025);
    assert_eq!(noise.modes, [NoiseMode::TrainAndTest, NoiseMode::TestOnly]);
    assert!(noise.feature_sets.is_empty());
    assert!(noise.include_selected);
    assert_eq!(noise.repeats, 10);

    let classifier = &manifest.classifier;
    assert_eq!(classifier.trees, 20);
    assert_eq!(classifier.max_features, MaxFeatures::Sqrt);
    assert_eq!(classifier.criterion, Criterion::Gini);
    assert_eq!(classifier.max_depth, None);
    assert_eq!(classifier.min_samples_split, 2);
    assert_eq!(classifier.min_samples_leaf, 1);
    assert_eq!(classifier.class_weight, ClassWeight::Uniform);
    assert_eq!(classifier.threads, None);

    assert_eq!(manifest.evaluate.external_dataset, None);
    assert_eq!(
        manifest.evaluate.plot_formats,
        [PlotFormat::Svg, PlotFormat::Png]
    );
    assert!(manifest.evaluate.external_filter.is_empty());
    assert!(!manifest.evaluate.fill_object_size);
    assert!(manifest.evaluate.external_include_selected);
}

#[test]
fn the_full_design_has_135_000_attempts() {
    let manifest = Manifest::load(&fixture("paper.toml")).expect("paper fixture");
    assert_eq!(manifest.total_attempts(), 135_000);
    assert_eq!(manifest.configurations().count(), 72);
}

#[test]
fn configurations_run_shape_major_in_canonical_order() {
    let text = "[experiment]\nname = \"x\"\n[simulate]\nshapes = [\"vase\", \"box\"]\n\
                sizes = [\"small\", \"large\"]\norientations = [\"rotated\", \"normal\"]\n\
                attempts_per_configuration = 3\n";
    let manifest = Manifest::from_str(text, "x.toml").expect("valid");
    let order: Vec<String> = manifest.configurations().map(|c| c.to_string()).collect();
    assert_eq!(
        order,
        [
            "box/large/normal",
            "box/large/rotated",
            "box/small/normal",
            "box/small/rotated",
            "vase/large/normal",
            "vase/large/rotated",
            "vase/small/normal",
            "vase/small/rotated",
        ]
    );
    assert_eq!(manifest.total_attempts(), 8 * 3);
    assert_eq!(
        manifest.configurations().next(),
        Some(Configuration {
            shape: Shape::Box,
            size: Size::Large,
            orientation: Orientation::Normal
        })
    );
}

#[test]
fn listing_a_set_in_another_order_serialises_identically() {
    let a = Manifest::from_str(
        "[experiment]\nname = \"x\"\n[extract]\ngroups = [\"gravity\", \"obj_pos\"]\n",
        "a.toml",
    )
    .expect("valid");
    let b = Manifest::from_str(
        "[experiment]\nname = \"x\"\n[extract]\ngroups = [\"obj_pos\", \"gravity\"]\n",
        "b.toml",
    )
    .expect("valid");
    assert_eq!(
        a.extract.groups,
        [MetricGroup::ObjPos, MetricGroup::Gravity]
    );
    assert_eq!(
        serde_json::to_string(&a.extract).expect("json"),
        serde_json::to_string(&b.extract).expect("json")
    );
}

#[test]
fn an_explicit_output_is_kept() {
    let manifest = Manifest::load(&fixture("full.toml")).expect("full fixture");
    assert_eq!(manifest.output_dir(), PathBuf::from("out/full"));
    assert_eq!(minimal().output_dir(), PathBuf::from("results/paper"));
}

#[test]
fn every_key_of_the_full_fixture_is_read() {
    let manifest = Manifest::load(&fixture("full.toml")).expect("full fixture");
    assert_eq!(manifest.experiment.name, "full-check_2");
    assert_eq!(manifest.experiment.seed, 42);
    assert_eq!(manifest.simulate.shapes, [Shape::Box, Shape::Vase]);
    assert_eq!(manifest.simulate.sizes, [Size::Large, Size::Small]);
    assert_eq!(manifest.simulate.object_offset.across, 0.07);
    assert_eq!(manifest.simulate.object_offset.top_down_radius, 0.25);
    assert!(manifest.simulate.balance.enabled);
    assert_eq!(manifest.total_attempts(), 2 * 2 * 40);
    assert_eq!(manifest.extract.moment, Moment::NearContact);
    assert_eq!(manifest.select.runs, [SelectRun::WithoutRangefinders]);
    assert_eq!(
        manifest.noise.feature_sets["pose"],
        [
            FeatureItem::Group(MetricGroup::WristPos),
            FeatureItem::Group(MetricGroup::ObjPos)
        ]
    );
    // Groups first, then single columns, each in registry order.
    let names: Vec<&str> = manifest.noise.feature_sets["sensing"]
        .iter()
        .map(|item| item.name())
        .collect();
    assert_eq!(
        names,
        ["range_palm", "gravity", "obj_pos.z", "range_palm.x_pos"]
    );
    assert_eq!(
        manifest.evaluate.external_filter,
        std::collections::BTreeMap::from([
            ("moment".to_owned(), "after_closing".to_owned()),
            ("trial".to_owned(), "3".to_owned()),
        ])
    );
    assert_eq!(manifest.classifier.max_features, MaxFeatures::Fraction(0.5));
    assert_eq!(manifest.classifier.max_depth, Some(12));
    assert_eq!(manifest.classifier.threads, Some(2));
    assert_eq!(
        manifest.evaluate.external_dataset,
        Some(PathBuf::from("data/measured.parquet"))
    );
    // Nothing in the fixture may be left at its default, or the round trip below proves less.
    let defaults =
        Manifest::from_str("[experiment]\nname = \"full-check_2\"\n", "d.toml").expect("valid");
    assert_ne!(manifest.simulate, defaults.simulate);
    assert_ne!(manifest.extract, defaults.extract);
    assert_ne!(manifest.select, defaults.select);
    assert_ne!(manifest.noise, defaults.noise);
    assert_ne!(manifest.classifier, defaults.classifier);
    assert_ne!(manifest.evaluate, defaults.evaluate);
}

#[test]
fn a_full_manifest_round_trips_through_toml_and_json() {
    for name in ["full.toml", "paper.toml"] {
        let manifest = Manifest::load(&fixture(name)).expect("fixture");
        let toml_text = manifest.to_toml().expect("serialise to TOML");
        let again = Manifest::from_str(&toml_text, "round-trip.toml").expect("re-read TOML");
        assert_eq!(again, manifest, "{name} via TOML:\n{toml_text}");

        let json = serde_json::to_string(&manifest).expect("serialise to JSON");
        let from_json: Manifest = serde_json::from_str(&json).expect("re-read JSON");
        assert_eq!(from_json, manifest, "{name} via JSON");
    }
}

#[test]
fn noise_levels_are_multiples_of_the_step_up_to_the_maximum() {
    let levels = minimal().noise.levels();
    assert_eq!(levels.len(), 13);
    assert_eq!(levels[0], 0.0);
    assert_eq!(levels[1], 0.025);
    assert!((levels[12] - 0.30).abs() < 1e-12);
}

#[test]
fn max_features_resolves_to_a_count() {
    // The manifest's rule reaches the forest unchanged; the forest counts (sklearn's rules).
    let count = |rule: MaxFeatures| {
        let mut section = minimal().classifier;
        section.max_features = rule;
        graspx::classifier::forest_params(&section, 0)
            .max_features_rule()
            .count(75)
    };
    assert_eq!(count(MaxFeatures::Sqrt), 8);
    assert_eq!(count(MaxFeatures::Log2), 6);
    assert_eq!(count(MaxFeatures::All), 75);
    assert_eq!(count(MaxFeatures::Fraction(0.5)), 37);
    assert_eq!(count(MaxFeatures::Fraction(0.001)), 1);
    let one = Manifest::from_str(
        "[experiment]\nname = \"x\"\n[classifier]\nmax_features = 1\n",
        "x",
    )
    .expect("integer 1 is the fraction 1.0");
    assert_eq!(one.classifier.max_features, MaxFeatures::Fraction(1.0));
}

#[test]
fn the_quarter_paper_differs_from_the_paper_only_in_its_size_and_names() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let paper = Manifest::load(&root.join("experiments/paper.toml")).expect("paper.toml");
    let mut quarter =
        Manifest::load(&root.join("experiments/paper_quarter.toml")).expect("paper_quarter.toml");
    assert_eq!(quarter.simulate.attempts_per_configuration, 469);
    assert_eq!(paper.simulate.attempts_per_configuration, 1875);
    quarter.experiment.name = paper.experiment.name.clone();
    quarter.experiment.description = paper.experiment.description.clone();
    quarter.experiment.output = paper.experiment.output.clone();
    quarter.simulate.attempts_per_configuration = paper.simulate.attempts_per_configuration;
    quarter.evaluate.discussion = paper.evaluate.discussion.clone();
    assert_eq!(
        quarter.to_toml().expect("serialises"),
        paper.to_toml().expect("serialises"),
        "experiments/paper_quarter.toml drifted from experiments/paper.toml"
    );
}
