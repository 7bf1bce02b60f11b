//! Every class of manifest mistake is reported at the right place with what was found, what
//! is allowed and, for near-miss names, a suggestion.

use std::path::Path;

use graspx::manifest::{ErrorKind, Manifest, ManifestError};

const HEADER: &str = "[experiment]\nname = \"x\"\n";

fn error_in(text: &str) -> ManifestError {
    match Manifest::from_str(text, "experiments/x.toml") {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(error) => error,
    }
}

/// An error for `body` appended after a valid `[experiment]` header (lines 1–2).
fn error_after_header(body: &str) -> ManifestError {
    error_in(&format!("{HEADER}{body}"))
}

fn assert_at(error: &ManifestError, kind: ErrorKind, line: usize, column: usize, key: &str) {
    assert_eq!(error.kind, kind, "{error}");
    assert_eq!((error.line, error.column), (line, column), "{error}");
    assert_eq!(error.key, key, "{error}");
    assert_eq!(error.file, "experiments/x.toml");
}

#[test]
fn unknown_shape_reads_like_a_compiler_diagnostic() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/manifests/unknown_shape.toml");
    let error = Manifest::load(&path).expect_err("typo in a shape");
    assert_eq!(error.kind, ErrorKind::UnknownName);
    assert_eq!((error.line, error.column), (7, 26));
    assert_eq!(error.key, "simulate.shapes[2]");
    assert_eq!(error.found.as_deref(), Some("cylindr"));
    assert_eq!(error.suggestion.as_deref(), Some("cylinder"));
    assert_eq!(
        error.to_string(),
        format!(
            "error: unknown shape \"cylindr\" in {}:7:26 (key simulate.shapes[2])\n  \
             allowed: box, cylinder, rectangular_bowl, rounded_bowl, tall_bottle, short_bottle, vase, hourglass\n  \
             help: did you mean \"cylinder\"?",
            path.display()
        )
    );
}

#[test]
fn unknown_size_and_orientation_are_named_as_such() {
    let size = error_after_header("[simulate]\nsizes = [\"large\", \"medum\"]\n");
    assert_at(&size, ErrorKind::UnknownName, 4, 19, "simulate.sizes[1]");
    assert_eq!(size.message, "unknown size \"medum\"");
    assert_eq!(size.allowed.as_deref(), Some("large, medium, small"));
    assert_eq!(size.suggestion.as_deref(), Some("medium"));

    let orientation = error_after_header("[simulate]\norientations = [\"topdown\"]\n");
    assert_at(
        &orientation,
        ErrorKind::UnknownName,
        4,
        17,
        "simulate.orientations[0]",
    );
    assert_eq!(orientation.message, "unknown orientation \"topdown\"");
    assert_eq!(orientation.suggestion.as_deref(), Some("top_down"));
}

#[test]
fn unknown_group_suggests_the_closest_group() {
    let error = error_after_header("[extract]\ngroups = [\"obj_pos\", \"range_plam\"]\n");
    assert_at(&error, ErrorKind::UnknownName, 4, 22, "extract.groups[1]");
    assert_eq!(error.message, "unknown metric group \"range_plam\"");
    assert_eq!(error.suggestion.as_deref(), Some("range_palm"));
    assert!(
        error
            .allowed
            .as_deref()
            .expect("allowed")
            .starts_with("finger_pos_proximal, finger_pos_distal")
    );

    let in_feature_set = error_after_header("[noise.feature_sets]\nmine = [\"wrist\"]\n");
    assert_at(
        &in_feature_set,
        ErrorKind::UnknownName,
        4,
        9,
        "noise.feature_sets.mine[0]",
    );
    assert_eq!(in_feature_set.suggestion.as_deref(), Some("wrist_pos"));
    assert_eq!(
        in_feature_set.message,
        "unknown metric group or column \"wrist\""
    );
}

#[test]
fn a_feature_set_may_list_columns_and_a_misspelt_column_is_located() {
    let manifest = Manifest::from_str(
        &format!("{HEADER}[noise.feature_sets]\nreal = [\"obj_pos\", \"finger_obj_dist_distal.f1_mid\"]\n"),
        "experiments/x.toml",
    )
    .expect("a group and a column");
    assert_eq!(manifest.noise.feature_sets["real"].len(), 2);

    let typo = error_after_header(
        "[noise.feature_sets]\nreal = [\"obj_pos\", \"finger_obj_dist_distal.f1_mdi\"]\n",
    );
    assert_at(
        &typo,
        ErrorKind::UnknownName,
        4,
        20,
        "noise.feature_sets.real[1]",
    );
    assert_eq!(
        typo.suggestion.as_deref(),
        Some("finger_obj_dist_distal.f1_mid")
    );
    assert!(
        typo.allowed
            .as_deref()
            .expect("allowed")
            .contains("obj_pos, hand_slides"),
        "groups and columns are both listed: {typo}"
    );

    // A column of a group the extract stage does not compute.
    let unextracted = error_after_header(
        "[extract]\ngroups = [\"obj_pos\"]\n[noise.feature_sets]\nmine = [\"obj_pos.x\", \"range_palm.centre\"]\n",
    );
    assert_at(
        &unextracted,
        ErrorKind::InvalidValue,
        6,
        8,
        "noise.feature_sets.mine",
    );
    assert_eq!(
        unextracted.message,
        "feature set \"mine\" uses column \"range_palm.centre\" of group \"range_palm\", which is not extracted"
    );
}

#[test]
fn a_row_filter_takes_text_integers_and_booleans_and_rejects_tables() {
    let manifest = Manifest::from_str(
        &format!("{HEADER}[evaluate]\nexternal_filter = {{ source = \"real_robot\", trial = 3, success = true }}\n"),
        "experiments/x.toml",
    )
    .expect("a valid filter");
    let filter = &manifest.evaluate.external_filter;
    assert_eq!(filter["source"], "real_robot");
    assert_eq!(filter["trial"], "3");
    assert_eq!(filter["success"], "true");

    let nested = error_after_header("[evaluate]\nexternal_filter = { source = { a = 1 } }\n");
    assert_eq!(nested.kind, ErrorKind::InvalidValue, "{nested}");
    assert_eq!(nested.key, "evaluate.external_filter");
    assert_eq!(nested.line, 4);
    assert!(
        nested
            .allowed
            .as_deref()
            .expect("allowed")
            .starts_with("`column = value` pairs"),
        "{nested}"
    );
}

#[test]
fn a_name_far_from_every_allowed_one_gets_no_suggestion() {
    let error = error_after_header("[simulate]\nshapes = [\"teapot\"]\n");
    assert_eq!(error.kind, ErrorKind::UnknownName);
    assert_eq!(error.suggestion, None);
    assert!(!error.to_string().contains("help:"));
}

#[test]
fn unknown_key_suggests_a_key_of_the_same_section() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/manifests/unknown_key.toml");
    let error = Manifest::load(&path).expect_err("typo in a key");
    assert_eq!(error.kind, ErrorKind::UnknownKey);
    assert_eq!((error.line, error.column), (6, 1));
    assert_eq!(error.key, "select.stratfy");
    assert_eq!(error.message, "unknown key \"stratfy\"");
    assert_eq!(error.found.as_deref(), Some("stratfy"));
    assert_eq!(
        error.allowed.as_deref(),
        Some(
            "test_fraction, stratify, rangefinder_groups, forward_min_gain, repeats, runs, candidate_scoring, search_seeds"
        )
    );
    assert_eq!(error.suggestion.as_deref(), Some("stratify"));
}

#[test]
fn unknown_section_suggests_a_section() {
    let error = error_after_header("[simulat]\ntimestep = 0.001\n");
    assert_at(&error, ErrorKind::UnknownKey, 3, 2, "simulat");
    assert_eq!(error.suggestion.as_deref(), Some("simulate"));
    assert_eq!(
        error.allowed.as_deref(),
        Some("experiment, simulate, extract, select, noise, classifier, evaluate")
    );
}

#[test]
fn unknown_key_in_an_inline_table_points_at_the_key() {
    let error = error_in("experiment = { name = \"x\", sed = 2 }\n");
    assert_at(&error, ErrorKind::UnknownKey, 1, 28, "experiment.sed");
    assert_eq!(error.suggestion.as_deref(), Some("seed"));
}

#[test]
fn wrong_types_say_what_was_found_and_what_belongs() {
    let number = error_after_header("[simulate]\ntimestep = \"fast\"\n");
    assert_at(&number, ErrorKind::WrongType, 4, 12, "simulate.timestep");
    assert_eq!(number.found.as_deref(), Some("\"fast\""));
    assert_eq!(number.allowed.as_deref(), Some("a number"));
    assert_eq!(
        number.to_string(),
        "error: wrong type in experiments/x.toml:4:12 (key simulate.timestep)\n  \
         found: \"fast\"\n  allowed: a number"
    );

    let boolean = error_after_header("[select]\nstratify = 1\n");
    assert_at(&boolean, ErrorKind::WrongType, 4, 12, "select.stratify");
    assert_eq!(boolean.allowed.as_deref(), Some("true or false"));

    let list = error_after_header("[simulate]\nshapes = \"box\"\n");
    assert_at(&list, ErrorKind::WrongType, 4, 10, "simulate.shapes");
    assert_eq!(list.allowed.as_deref(), Some("an array"));

    let section = error_after_header("[noise]\nmodes = [\"test_only\"]\nrepeats = 2.5\n");
    assert_at(&section, ErrorKind::WrongType, 5, 11, "noise.repeats");
    assert_eq!(section.allowed.as_deref(), Some("an integer"));
}

#[test]
fn out_of_range_numbers_state_the_allowed_interval() {
    let cases: [(&str, usize, usize, &str, &str, &str); 9] = [
        (
            "[simulate]\nattempts_per_configuration = 0\n",
            4,
            30,
            "simulate.attempts_per_configuration",
            "0",
            "an integer ≥ 1",
        ),
        (
            "[simulate]\nchunk_size = -250\n",
            4,
            14,
            "simulate.chunk_size",
            "-250",
            "an integer ≥ 1",
        ),
        (
            "[simulate]\ntimestep = 0.5\n",
            4,
            12,
            "simulate.timestep",
            "0.5",
            "a number in [0.0005, 0.01] s",
        ),
        (
            "[simulate]\nlift_speed = 0.0\n",
            4,
            14,
            "simulate.lift_speed",
            "0.0",
            "a number > 0 m/s",
        ),
        (
            "[simulate]\nrandom_motion_fraction = 1.5\n",
            4,
            26,
            "simulate.random_motion_fraction",
            "1.5",
            "a number in [0, 1]",
        ),
        (
            "[noise]\nmax_level = -0.1\n",
            4,
            13,
            "noise.max_level",
            "-0.1",
            "a number in [0, 1]",
        ),
        (
            "[select]\ntest_fraction = 1.0\n",
            4,
            17,
            "select.test_fraction",
            "1.0",
            "a number in (0, 1)",
        ),
        (
            "[simulate]\nsuccess_height = nan\n",
            4,
            18,
            "simulate.success_height",
            "nan",
            "a number > 0 m",
        ),
        (
            "[classifier]\nmax_features = 1.5\n",
            4,
            16,
            "classifier.max_features",
            "1.5",
            "a number in (0, 1]",
        ),
    ];
    for (body, line, column, key, found, allowed) in cases {
        let error = error_after_header(body);
        assert_at(&error, ErrorKind::InvalidValue, line, column, key);
        assert_eq!(error.message, "out of range", "{error}");
        assert_eq!(error.found.as_deref(), Some(found), "{error}");
        assert_eq!(error.allowed.as_deref(), Some(allowed), "{error}");
    }
}

#[test]
fn a_range_pair_must_be_ordered_and_have_two_ends() {
    let reversed = error_after_header("[simulate]\nclosing_speed = [0.9, 0.3]\n");
    assert_at(
        &reversed,
        ErrorKind::InvalidValue,
        4,
        17,
        "simulate.closing_speed",
    );
    assert_eq!(reversed.message, "minimum above maximum");
    assert_eq!(reversed.found.as_deref(), Some("[0.9, 0.3]"));
    assert_eq!(
        reversed.allowed.as_deref(),
        Some("[min, max] with 0 ≤ min ≤ max ≤ 0.8, in rad/s")
    );

    // Faster than the finger actuators can go would saturate silently.
    let too_fast = error_after_header("[simulate]\nclosing_speed = [0.5, 0.9]\n");
    assert_at(
        &too_fast,
        ErrorKind::InvalidValue,
        4,
        17,
        "simulate.closing_speed",
    );
    assert_eq!(too_fast.message, "out of range");
    let too_fast = error_after_header("[simulate]\nrandom_motion_speed = 3.0\n");
    assert_eq!(too_fast.message, "out of range", "{too_fast}");
    assert_eq!(
        too_fast.allowed.as_deref(),
        Some("a number in [0, 0.8] rad/s"),
        "{too_fast}"
    );

    let three = error_after_header("[simulate]\nclosing_speed = [0.3, 0.5, 0.8]\n");
    assert_eq!(three.message, "3 numbers where 2 belong");

    let negative = error_after_header("[simulate.object_offset]\ndepth = -0.01\n");
    assert_at(
        &negative,
        ErrorKind::InvalidValue,
        4,
        9,
        "simulate.object_offset.depth",
    );
    assert_eq!(negative.allowed.as_deref(), Some("a number in [0, 0.3] m"));
}

#[test]
fn lists_must_be_non_empty_without_repeats() {
    let repeated = error_after_header("[simulate]\nsizes = [\"large\", \"small\", \"large\"]\n");
    assert_at(&repeated, ErrorKind::InvalidValue, 4, 9, "simulate.sizes");
    assert_eq!(repeated.message, "\"large\" is listed twice");

    let empty = error_after_header("[noise]\nmodes = []\n");
    assert_at(&empty, ErrorKind::InvalidValue, 4, 9, "noise.modes");
    assert_eq!(empty.message, "empty list");
}

#[test]
fn names_must_be_safe_for_file_names() {
    let error = error_in("[experiment]\nname = \"My Paper\"\n");
    assert_at(&error, ErrorKind::InvalidValue, 2, 8, "experiment.name");
    assert_eq!(error.found.as_deref(), Some("\"My Paper\""));
    assert_eq!(
        error.allowed.as_deref(),
        Some("lowercase letters, digits, '_' and '-' (at least one character)")
    );

    let set = error_after_header("[noise.feature_sets]\n\"My Set\" = [\"obj_pos\"]\n");
    assert_at(
        &set,
        ErrorKind::InvalidValue,
        4,
        1,
        "noise.feature_sets.\"My Set\"",
    );
}

#[test]
fn a_missing_required_key_points_at_its_section() {
    let name = error_in("# no name\n[experiment]\nseed = 3\n");
    assert_at(&name, ErrorKind::MissingKey, 2, 1, "experiment.name");
    assert_eq!(name.message, "missing required key \"name\"");
    assert_eq!(name.found, None);

    let section = error_in("[simulate]\ntimestep = 0.001\n");
    assert_at(&section, ErrorKind::MissingKey, 1, 1, "experiment");
    assert_eq!(
        section.to_string(),
        "error: missing required key \"experiment\" in experiments/x.toml:1:1 (key experiment)\n  \
         allowed: a value here; this key has no default"
    );
}

#[test]
fn toml_syntax_errors_are_located() {
    let unclosed = error_after_header("[simulate]\nshapes = [\"box\",\n");
    assert_eq!(unclosed.kind, ErrorKind::Syntax);
    assert_eq!(unclosed.message, "invalid TOML: unclosed array");
    assert_eq!(unclosed.allowed.as_deref(), Some("`]`"));
    assert_eq!((unclosed.line, unclosed.column), (4, 17));

    let no_equals = error_in("[experiment]\nname \"x\"\n");
    assert_eq!(no_equals.kind, ErrorKind::Syntax);
    assert_eq!((no_equals.line, no_equals.column), (2, 6));
    assert_eq!(no_equals.key, "");
    assert!(
        no_equals
            .to_string()
            .starts_with("error: invalid TOML: key with no value in experiments/x.toml:2:6")
    );

    let duplicate = error_in("[experiment]\nname = \"x\"\nname = \"y\"\n");
    assert_eq!(duplicate.kind, ErrorKind::Syntax);
    assert_eq!((duplicate.line, duplicate.column), (3, 1));
}

#[test]
fn unsupported_dataset_types_are_rejected() {
    let error = error_after_header("[evaluate]\nexternal_dataset = \"measured.xlsx\"\n");
    assert_at(
        &error,
        ErrorKind::InvalidValue,
        4,
        20,
        "evaluate.external_dataset",
    );
    assert_eq!(
        error.allowed.as_deref(),
        Some("a path ending in .csv or .parquet")
    );
}

#[test]
fn unknown_mode_names_say_which_list_they_belong_to() {
    let criterion = error_after_header("[classifier]\ncriterion = \"gin\"\n");
    assert_eq!(criterion.message, "unknown split criterion \"gin\"");
    assert_eq!(criterion.suggestion.as_deref(), Some("gini"));

    let rule = error_after_header("[classifier]\nmax_features = \"sqr\"\n");
    assert_at(
        &rule,
        ErrorKind::UnknownName,
        4,
        16,
        "classifier.max_features",
    );
    assert_eq!(rule.suggestion.as_deref(), Some("sqrt"));

    let mode = error_after_header("[noise]\nmodes = [\"test\"]\n");
    assert_eq!(mode.message, "unknown noise mode \"test\"");
    assert_eq!(mode.suggestion.as_deref(), Some("test_only"));
}

#[test]
fn rules_across_keys_are_checked_and_located() {
    let unextracted = error_after_header(
        "[extract]\ngroups = [\"obj_pos\"]\n[noise.feature_sets]\nmine = [\"wrist_pos\"]\n",
    );
    assert_at(
        &unextracted,
        ErrorKind::InvalidValue,
        6,
        8,
        "noise.feature_sets.mine",
    );
    assert_eq!(
        unextracted.allowed.as_deref(),
        Some("groups listed in extract.groups: obj_pos")
    );

    let step = error_after_header("[noise]\nstep = 0.5\n");
    assert_at(&step, ErrorKind::InvalidValue, 4, 8, "noise.step");
    assert_eq!(step.message, "step larger than max_level");

    // The run is left at its default, so the error points at the section that empties it.
    let nothing_left = error_after_header("[extract]\ngroups = [\"range_palm\"]\n");
    assert_eq!(nothing_left.key, "select.runs");
    assert_eq!((nothing_left.line, nothing_left.column), (1, 1));
}

#[test]
fn a_lift_that_cannot_reach_the_success_height_is_located_at_the_key_written() {
    // 0.15 m/s for 0.5 s lifts 0.075 m, short of the default 0.195 m: the error is at the key
    // the file writes.
    let short = error_after_header("[simulate]\nlift_duration = 0.5\n");
    assert_at(
        &short,
        ErrorKind::InvalidValue,
        4,
        17,
        "simulate.lift_duration",
    );
    assert!(
        short.message.contains("at most 0.075 m")
            && short.message.contains("success_height 0.195 m"),
        "{short}"
    );
    assert!(
        short
            .allowed
            .as_deref()
            .is_some_and(|a| a.starts_with("success_height ≤ 0.075 m")),
        "{short}"
    );

    // Faster than the slide actuator's limit does not help: 0.5 m/s × 0.3 s = 0.15 m.
    let capped = error_after_header("[simulate]\nlift_speed = 2.0\nlift_duration = 0.3\n");
    assert_eq!(capped.key, "simulate.lift_duration", "{capped}");
    assert!(
        capped
            .message
            .contains("capped at the slide actuator's limit of 0.5 m/s")
            && capped.message.contains("at most 0.150 m"),
        "{capped}"
    );

    // The slide travels 0.5 m at most, whatever the speed and duration.
    let beyond = error_after_header("[simulate]\nlift_speed = 0.5\nsuccess_height = 0.55\n");
    assert_at(
        &beyond,
        ErrorKind::InvalidValue,
        5,
        18,
        "simulate.success_height",
    );
    assert!(beyond.message.contains("at most 0.500 m"), "{beyond}");

    // Reachable is fine: 0.15 m/s × 3 s = 0.45 m ≥ 0.195 m (the defaults), and 0.4 m.
    Manifest::from_str(
        &format!("{HEADER}[simulate]\nsuccess_height = 0.4\n"),
        "x.toml",
    )
    .unwrap();
}

#[test]
fn balance_caps_that_cannot_fill_a_file_are_located_at_the_cap_written() {
    let short = error_after_header(
        "[simulate.balance]\nenabled = true\nfailure_fraction = 0.6\nsuccess_fraction = 0.3\n",
    );
    assert_at(
        &short,
        ErrorKind::InvalidValue,
        6,
        20,
        "simulate.balance.success_fraction",
    );
    assert!(
        short.message.contains("0.3 + failure_fraction 0.6"),
        "{short}"
    );
    assert!(
        short
            .allowed
            .as_deref()
            .is_some_and(|a| a.starts_with("success_fraction ≥ 0.400")),
        "{short}"
    );
    // The default failure cap (0.75) with too small a success cap.
    let low = error_after_header("[simulate.balance]\nenabled = true\nsuccess_fraction = 0.2\n");
    assert_at(
        &low,
        ErrorKind::InvalidValue,
        5,
        20,
        "simulate.balance.success_fraction",
    );
    // Off, the caps are not checked; 0.75 + 0.25 fills a file exactly.
    for body in [
        "[simulate.balance]\nfailure_fraction = 0.5\nsuccess_fraction = 0.1\n",
        "[simulate.balance]\nenabled = true\nsuccess_fraction = 0.25\n",
    ] {
        Manifest::from_str(&format!("{HEADER}{body}"), "x.toml").unwrap();
    }
}

#[test]
fn evaluate_feature_set_names_must_be_sets_of_this_experiment() {
    let typo = error_after_header("[evaluate]\nreference_feature_set = \"all_groups.fowrard\"\n");
    assert_at(
        &typo,
        ErrorKind::InvalidValue,
        4,
        25,
        "evaluate.reference_feature_set",
    );
    assert_eq!(
        typo.message,
        "feature set \"all_groups.fowrard\" is not made by this experiment"
    );
    assert_eq!(typo.suggestion.as_deref(), Some("all_groups.forward"));
    assert!(
        typo.allowed
            .as_deref()
            .is_some_and(|a| a.contains("without_rangefinders.reduced")),
        "{typo}"
    );

    // A run that is not selected makes no sets.
    let unselected = error_after_header(
        "[select]\nruns = [\"all_groups\"]\n[evaluate]\nreference_feature_set = \"without_rangefinders.reduced\"\n",
    );
    assert_eq!(unselected.key, "evaluate.reference_feature_set");
    assert_eq!(unselected.line, 6);

    // The external set may also be a [noise.feature_sets] name, but only a defined one.
    let external = error_after_header("[evaluate]\nexternal_feature_set = \"mine\"\n");
    assert_at(
        &external,
        ErrorKind::InvalidValue,
        4,
        24,
        "evaluate.external_feature_set",
    );
    assert!(
        external
            .allowed
            .as_deref()
            .is_some_and(|a| a.contains("[noise.feature_sets] (none are)")),
        "{external}"
    );
    let with_set = format!(
        "{HEADER}[noise.feature_sets]\nmine = [\"obj_pos\"]\n[evaluate]\nexternal_feature_set = \"mine\"\n"
    );
    Manifest::from_str(&with_set, "x.toml").unwrap();
    // ... which the reference set may not be.
    let reference = error_in(&with_set.replace("external_feature_set", "reference_feature_set"));
    assert_eq!(reference.key, "evaluate.reference_feature_set");

    // The default names a run that may not be selected: evaluate falls back, so it is accepted.
    Manifest::from_str(
        &format!("{HEADER}[select]\nruns = [\"all_groups\"]\n"),
        "x.toml",
    )
    .unwrap();
}

#[test]
fn an_unreadable_file_names_the_path() {
    let directory = tempfile::tempdir().expect("temporary directory");
    let path = directory.path().join("missing.toml");
    let error = Manifest::load(&path).expect_err("no such file");
    assert_eq!(error.kind, ErrorKind::Unreadable);
    assert_eq!(error.file, path.display().to_string());
    assert!(
        error
            .to_string()
            .starts_with("error: cannot read the manifest: ")
    );
}

#[test]
fn a_manifest_on_disk_loads() {
    let directory = tempfile::tempdir().expect("temporary directory");
    let path = directory.path().join("mine.toml");
    std::fs::write(&path, "[experiment]\nname = \"mine\"\nseed = 7\n").expect("write");
    assert_eq!(Manifest::load(&path).expect("valid").experiment.seed, 7);
}

#[test]
fn candidate_scoring_and_search_seeds_are_checked_where_they_are_written() {
    let scoring = error_after_header("[select]\ncandidate_scoring = \"out_of_bags\"\n");
    assert_at(
        &scoring,
        ErrorKind::UnknownName,
        4,
        21,
        "select.candidate_scoring",
    );
    assert_eq!(scoring.suggestion.as_deref(), Some("out_of_bag"));
    assert!(scoring.to_string().contains("inner_split"), "{scoring}");
    let seeds = error_after_header("[select]\nsearch_seeds = 0\n");
    assert_at(
        &seeds,
        ErrorKind::InvalidValue,
        4,
        16,
        "select.search_seeds",
    );
}
