//! Where the metric count comes from: the paper says 76 values, we extract 75. The report
//! states the sources (Section III-A's sentence, Table I's groups, Table II's totals, the
//! authors' reference classifier script) and checks Table II's totals against our registry, so
//! the explanation cannot drift from the code.

use super::paper;
use crate::vocabulary::registry::MetricGroup;

/// One Table II row: its stated total and the sum of our counts for its groups.
#[derive(Debug, Clone, PartialEq)]
pub struct TotalCheck {
    pub groups: Vec<&'static str>,
    pub stated: u32,
    pub ours: u32,
}

/// Table II's totals against our per-group counts (a group name we do not know counts 0).
pub fn table_ii_checks() -> Vec<TotalCheck> {
    paper::TABLE_II_GROUPS
        .iter()
        .zip(paper::TABLE_II)
        .map(|(groups, row)| TotalCheck {
            groups: groups.to_vec(),
            stated: row.2,
            ours: groups
                .iter()
                .map(|name| {
                    name.parse::<MetricGroup>()
                        .map_or(0, |g| g.value_count() as u32)
                })
                .sum(),
        })
        .collect()
}

/// The report's explanation of 75 against 76.
pub fn metric_count_note() -> String {
    let ours: usize = MetricGroup::ALL.iter().map(|g| g.value_count()).sum();
    let checks = table_ii_checks();
    let mismatched: Vec<String> = checks
        .iter()
        .filter(|c| c.stated != c.ours)
        .map(|c| {
            format!(
                "{} ({} stated, {} ours)",
                c.groups.join(" + "),
                c.stated,
                c.ours
            )
        })
        .collect();
    let mut pinned: Vec<&str> = checks.iter().flat_map(|c| c.groups.clone()).collect();
    pinned.sort_unstable();
    pinned.dedup();
    let pinned: Vec<String> = pinned
        .iter()
        .filter_map(|name| name.parse::<MetricGroup>().ok())
        .map(|g| format!("`{}` {}", g.name(), g.value_count()))
        .collect();
    let totals: Vec<String> = checks.iter().map(|c| c.stated.to_string()).collect();
    let agreement = if mismatched.is_empty() {
        format!("ours give all {} of those totals", checks.len())
    } else {
        format!("ours differ for {}", mismatched.join("; "))
    };
    format!(
        "{ours} metrics, not {stated}: Section III-A of the paper says \"{groups} distinct feature groups built from {stated} total individual metric values\". Table I lists the {groups} groups without per-group counts. Table II's totals ({totals}) fix {n} of them ({pinned}), and {agreement}. The remaining counts follow the authors' reference classifier script (`rf_grasp_classifier.py` in OSUrobotics/KinovaGrasping, `gym-kinova-gripper/`), whose {groups} groups hold {ours} values as ours do (every group's count: docs/metrics.md). No source we have gives a {stated}th value.",
        stated = paper::STATED_METRICS,
        groups = paper::STATED_GROUPS,
        totals = totals.join(", "),
        n = pinned.len(),
        pinned = pinned.join(", "),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_ii_totals_match_our_group_counts_and_the_registry_holds_75() {
        for check in table_ii_checks() {
            assert_eq!(check.stated, check.ours, "{:?}", check.groups);
        }
        assert_eq!(MetricGroup::ALL.len(), paper::STATED_GROUPS);
        let note = metric_count_note();
        assert!(note.starts_with("75 metrics, not 76"), "{note}");
        assert!(note.contains("ours give all 6 of those totals"), "{note}");
        assert!(note.contains("`finger_pos_distal` 9"), "{note}");
        assert!(note.contains("rf_grasp_classifier.py"), "{note}");
    }
}
