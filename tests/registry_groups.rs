//! The metric-group registry: 19 groups, 75 uniquely named columns, consistent metadata.

use std::collections::HashSet;

use graspx::vocabulary::registry::{
    COLUMN_COUNT, MetricGroup, RANGEFINDER_GROUPS, RANGEFINDER_MAX_RANGE, Unit, all_columns,
    group_of, markdown_table,
};

#[test]
fn there_are_19_groups_and_75_columns() {
    assert_eq!(MetricGroup::ALL.len(), 19);
    assert_eq!(all_columns().len(), 75);
    assert_eq!(COLUMN_COUNT, 75);
    let counted: usize = MetricGroup::ALL
        .iter()
        .map(|group| group.columns().len())
        .sum();
    assert_eq!(counted, 75);
}

#[test]
fn value_counts_match_the_paper() {
    let expected = [
        ("finger_pos_proximal", 9),
        ("finger_pos_distal", 9),
        ("wrist_pos", 3),
        ("obj_pos", 3),
        ("hand_slides", 3),
        ("joint_proximal", 3),
        ("joint_distal", 3),
        ("obj_size", 3),
        ("finger_obj_dist_proximal", 6),
        ("finger_obj_dist_distal", 6),
        ("align_in_plane", 1),
        ("align_out_of_plane", 1),
        ("range_palm", 5),
        ("range_proximal", 6),
        ("range_distal", 6),
        ("gravity", 3),
        ("range_location", 3),
        ("obj_ratio_side", 1),
        ("obj_ratio_top", 1),
    ];
    let actual: Vec<(&str, usize)> = MetricGroup::ALL
        .iter()
        .map(|group| (group.name(), group.columns().len()))
        .collect();
    assert_eq!(actual, expected);
}

#[test]
fn the_column_table_lists_each_group_once_in_canonical_order() {
    // Groups' columns are found as runs of the table: a group split in two, or out of order,
    // would silently lose columns.
    let mut runs: Vec<&str> = all_columns().iter().map(|c| c.group_name()).collect();
    runs.dedup();
    assert_eq!(runs, MetricGroup::NAMES);
}

#[test]
fn column_names_are_unique_and_prefixed_by_their_group() {
    let mut seen = HashSet::new();
    for group in MetricGroup::ALL {
        for column in group.columns() {
            assert!(seen.insert(column.name), "duplicate column {}", column.name);
            let (prefix, item) = column.name.split_once('.').expect("group.item");
            assert_eq!(prefix, group.name(), "{}", column.name);
            assert_eq!(column.item(), item);
            assert!(!item.is_empty() && !item.contains('.'), "{}", column.name);
            assert_eq!(group_of(column.name), Some(group));
        }
    }
    let in_order: Vec<&str> = MetricGroup::ALL
        .iter()
        .flat_map(|group| group.columns().iter().map(|column| column.name))
        .collect();
    let all: Vec<&str> = all_columns().iter().map(|column| column.name).collect();
    assert_eq!(all, in_order, "all_columns is in group order");
}

#[test]
fn group_of_rejects_unknown_columns() {
    assert_eq!(group_of("range_palm.centre"), Some(MetricGroup::RangePalm));
    assert_eq!(group_of("range_palm.nowhere"), None);
    assert_eq!(group_of("nothing.x"), None);
    assert_eq!(group_of("wrist_pos"), None);
}

#[test]
fn named_columns_follow_the_documented_scheme() {
    let names: HashSet<&str> = all_columns().iter().map(|column| column.name).collect();
    for name in [
        "finger_pos_proximal.f1_x",
        "finger_pos_distal.f3_z",
        "wrist_pos.z",
        "hand_slides.y",
        "joint_proximal.f2",
        "joint_distal.f3",
        "finger_obj_dist_proximal.f1_mid",
        "finger_obj_dist_distal.f3_tip",
        "align_in_plane.angle",
        "align_out_of_plane.angle",
        "range_palm.centre",
        "range_palm.x_pos",
        "range_palm.z_neg",
        "range_proximal.f1_20mm",
        "range_distal.f3_30mm",
        "gravity.x",
        "range_location.y",
        "obj_ratio_side.ratio",
        "obj_ratio_top.ratio",
    ] {
        assert!(names.contains(name), "missing {name}");
    }
}

#[test]
fn every_column_has_a_proper_range_unit_frame_and_description() {
    let frames = ["palm", "world", "object", "joint", "none"];
    for column in all_columns() {
        let (min, max) = column.range;
        assert!(
            min.is_finite() && max.is_finite() && min < max,
            "{}",
            column.name
        );
        assert!(
            frames.contains(&column.frame),
            "{}: frame {}",
            column.name,
            column.frame
        );
        assert!(column.description.ends_with('.'), "{}", column.name);
        if column.unit == Unit::Radian {
            assert!(min >= 0.0, "{}", column.name);
        }
    }
    for group in RANGEFINDER_GROUPS
        .into_iter()
        .filter(|group| *group != MetricGroup::RangeLocation)
    {
        for column in group.columns() {
            assert_eq!(
                column.range,
                (0.0, RANGEFINDER_MAX_RANGE),
                "{}",
                column.name
            );
            assert_eq!(column.unit, Unit::Metre);
        }
    }
    for column in MetricGroup::Gravity.columns() {
        assert_eq!(column.unit, Unit::UnitVector);
        assert_eq!(column.range, (-1.0, 1.0));
    }
}

#[test]
fn rangefinder_groups_are_the_four_range_groups() {
    let names: Vec<&str> = RANGEFINDER_GROUPS
        .iter()
        .map(|group| group.name())
        .collect();
    assert_eq!(
        names,
        [
            "range_palm",
            "range_proximal",
            "range_distal",
            "range_location"
        ]
    );
    let flagged: Vec<MetricGroup> = MetricGroup::ALL
        .into_iter()
        .filter(|group| group.is_rangefinder())
        .collect();
    assert_eq!(flagged, RANGEFINDER_GROUPS);
}

#[test]
fn every_group_is_described() {
    for group in MetricGroup::ALL {
        let description = group.description();
        assert!(
            description.ends_with('.') && !description.contains('\n'),
            "{group}"
        );
    }
}

#[test]
fn group_names_parse_with_a_suggestion_for_typos() {
    assert_eq!(
        "obj_ratio_top".parse::<MetricGroup>(),
        Ok(MetricGroup::ObjRatioTop)
    );
    let unknown = "gravty".parse::<MetricGroup>().expect_err("typo");
    assert_eq!(unknown.kind, "metric group");
    assert_eq!(unknown.suggestion, Some("gravity"));
    assert_eq!(unknown.allowed.len(), 19);
    let far = "xyz".parse::<MetricGroup>().expect_err("unknown");
    assert_eq!(far.suggestion, None);
}

#[test]
fn markdown_table_has_a_row_per_column() {
    let table = markdown_table();
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(
        lines[0],
        "| group | column | unit | frame | range | description |"
    );
    assert_eq!(lines.len(), 2 + 75);
    assert!(table.ends_with('\n'));
    assert!(lines.contains(
        &"| range_palm | `range_palm.centre` | m | palm | [0, 6] | Rangefinder at the palm centre, along +Y. |"
    ));
    assert!(lines.iter().any(|line| {
        line.starts_with("| align_in_plane | `align_in_plane.angle` | rad | palm | [0, 3.1416] |")
    }));
}
