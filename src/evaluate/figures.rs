//! The paper's figures as [`Figure`] specifications built from summarised rows: Figure 5
//! (AUC and accuracy during backward elimination), Figure 6 (accuracy under noise, one panel
//! per noise mode) and Figure 7 (accuracy on an external dataset of classifiers trained at
//! each noise level).

use super::external::ExternalResult;
use super::plot::{Figure, Panel, RefLine, Series};
use super::tables::{NoisePoint, RepeatedSet, mode_label, run_label};
use crate::manifest::{NoiseMode, SelectRun};
use crate::select::Direction;
use crate::stats::{MeanSd, wilson_95};

/// The groups-remaining mark of Figure 5: the paper's 3-group, 12-metric models.
pub const MARKED_GROUP_COUNT: f64 = 3.0;

const ACCURACY_AXIS: &str = "Accuracy (%)";
const NOISE_AXIS: &str = "Noise level p (% of each metric's training range)";
const BASELINE_LABEL: &str = "always predict failure";

/// The search's AUC of its kept set at each group count, per run, mean ± sd over the search
/// seeds (see `stability::search_spread`), and how many seeds and how they scored.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchSpread {
    pub runs: Vec<(SelectRun, Vec<(f64, MeanSd)>)>,
    pub seeds: u32,
    /// E.g. "out-of-bag AUC".
    pub scoring: String,
}

/// Figure 5: AUC (left) and accuracy (middle) of the kept set at each backward iteration, one
/// curve per selection run, error bars = sd over repeats; with two or more search seeds, a
/// right panel of the search's own score of its kept sets, error bars = sd over the seeds.
pub fn figure_5(sets: &[RepeatedSet], spread: &SearchSpread) -> Figure {
    let backward: Vec<&RepeatedSet> = sets
        .iter()
        .filter(|s| s.direction == Direction::Backward)
        .collect();
    let mut runs: Vec<SelectRun> = Vec::new();
    for set in &backward {
        if !runs.contains(&set.run) {
            runs.push(set.run);
        }
    }
    let series = |value: fn(&RepeatedSet) -> MeanSd| -> Vec<Series> {
        runs.iter()
            .map(|run| {
                Series::new(
                    run_label(*run),
                    backward
                        .iter()
                        .filter(|s| s.run == *run)
                        .map(|s| (f64::from(s.group_count), value(s)))
                        .collect(),
                )
            })
            .collect()
    };
    let panel = |title: &str, y_label: &str, series: Vec<Series>| Panel {
        title: title.to_owned(),
        x_label: "Feature groups remaining".to_owned(),
        y_label: y_label.to_owned(),
        x_reversed: true,
        x_integer: true,
        series,
        horizontal: Vec::new(),
        vertical: vec![RefLine {
            label: "3 groups (the paper's 12-metric models)".to_owned(),
            value: MARKED_GROUP_COUNT,
        }],
    };
    let mut panels = vec![
        panel("AUC", "AUC (area under the ROC curve)", series(|s| s.auc)),
        panel(
            "Accuracy",
            ACCURACY_AXIS,
            series(|s| s.accuracy.scaled(100.0)),
        ),
    ];
    if spread.seeds >= 2 {
        panels.push(panel(
            &format!("Spread over {} search seeds", spread.seeds),
            &format!("Search score of the kept set ({})", spread.scoring),
            spread
                .runs
                .iter()
                .map(|(run, points)| Series::new(run_label(*run), points.clone()))
                .collect(),
        ));
    }
    Figure {
        stem: "figure_5".to_owned(),
        title: "Figure 5: backward elimination of feature groups".to_owned(),
        panels,
    }
}

/// Legend label of a feature set: its name and size.
fn set_label(name: &str, metric_count: u32) -> String {
    format!("{name} ({metric_count} metrics)")
}

/// Figure 6: accuracy against noise level, one panel per noise mode (in `modes` order), one
/// curve per feature set, and the always-failure baseline (mean over the mode's test splits).
pub fn figure_6(points: &[NoisePoint], modes: &[NoiseMode]) -> Figure {
    let panels = modes
        .iter()
        .filter(|&&mode| points.iter().any(|p| p.mode == mode))
        .map(|&mode| {
            let of_mode: Vec<&NoisePoint> = points.iter().filter(|p| p.mode == mode).collect();
            let mut series: Vec<Series> = Vec::new();
            for point in &of_mode {
                let label = set_label(&point.feature_set, point.metric_count);
                let xy = (point.level * 100.0, point.accuracy.scaled(100.0));
                match series.iter_mut().find(|s| s.label == label) {
                    Some(existing) => existing.points.push(xy),
                    None => series.push(Series::new(label, vec![xy])),
                }
            }
            let baseline =
                MeanSd::of(of_mode.iter().map(|p| p.baseline.mean)).map_or(Vec::new(), |b| {
                    vec![RefLine {
                        label: BASELINE_LABEL.to_owned(),
                        value: b.mean * 100.0,
                    }]
                });
            Panel {
                title: format!("Noise on {}", mode_label(mode)),
                x_label: NOISE_AXIS.to_owned(),
                y_label: ACCURACY_AXIS.to_owned(),
                x_reversed: false,
                x_integer: false,
                series,
                horizontal: baseline,
                vertical: Vec::new(),
            }
        })
        .collect();
    Figure {
        stem: "figure_6".to_owned(),
        title: "Figure 6: accuracy under noise (Equation 3)".to_owned(),
        panels,
    }
}

/// Accuracy and AUC on the external dataset of the classifiers trained at one noise level.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalPoint {
    pub level: f64,
    pub accuracy: MeanSd,
    pub auc: MeanSd,
}

/// Figure 7: accuracy (left) and AUC (right) on the external dataset against the training
/// noise level, one curve per feature set (labelled with the columns it used), with the
/// accuracy of always predicting success and always predicting failure, and chance AUC.
pub fn figure_7(result: &ExternalResult, dataset: &str) -> Figure {
    let series = |value: fn(&ExternalPoint) -> MeanSd| -> Vec<Series> {
        result
            .sets
            .iter()
            .map(|set| {
                Series::new(
                    set_label(&set.name, set.used.len() as u32),
                    set.points
                        .iter()
                        .map(|p| (p.level * 100.0, value(p)))
                        .collect(),
                )
            })
            .collect()
    };
    // Accuracy's bars: the 95 % Wilson interval of each mean accuracy over the dataset's rows
    // (how far 80 grasps can pin an accuracy down), not the sd over repeats.
    let accuracy: Vec<Series> = series(|p| p.accuracy.scaled(100.0))
        .into_iter()
        .map(|mut s| {
            s.intervals = s
                .points
                .iter()
                .map(|(_, y)| {
                    let (low, high) = wilson_95(y.mean / 100.0, result.rows);
                    (low * 100.0, high * 100.0)
                })
                .collect();
            s
        })
        .collect();
    let panel = |title: &str, y_label: &str, series, horizontal| Panel {
        title: title.to_owned(),
        x_label: "Training noise level p (% of each metric's training range)".to_owned(),
        y_label: y_label.to_owned(),
        x_reversed: false,
        x_integer: false,
        series,
        horizontal,
        vertical: Vec::new(),
    };
    Figure {
        stem: "figure_7".to_owned(),
        title: format!(
            "Figure 7: classifiers trained with noise, scored on {} ({} rows)",
            std::path::Path::new(dataset)
                .file_name()
                .map_or(dataset.into(), |name| name.to_string_lossy()),
            result.rows
        ),
        panels: vec![
            panel(
                "Accuracy",
                "Accuracy on the external dataset (%)",
                accuracy,
                vec![
                    // The value in the label tells the two dashed lines apart.
                    RefLine {
                        label: format!(
                            "always predict success ({:.1} %)",
                            result.always_success * 100.0
                        ),
                        value: result.always_success * 100.0,
                    },
                    RefLine {
                        label: format!("{BASELINE_LABEL} ({:.1} %)", result.always_failure * 100.0),
                        value: result.always_failure * 100.0,
                    },
                ],
            ),
            panel(
                "AUC",
                "AUC on the external dataset",
                series(|p| p.auc),
                vec![RefLine {
                    label: "chance (AUC 0.5)".to_owned(),
                    value: 0.5,
                }],
            ),
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(run: SelectRun, direction: Direction, group_count: u32, accuracy: f64) -> RepeatedSet {
        let summary = |mean| MeanSd {
            mean,
            sd: 0.01,
            n: 3,
        };
        RepeatedSet {
            run,
            direction,
            iteration: 10 - group_count,
            groups: vec![crate::vocabulary::registry::MetricGroup::ObjPos],
            group_count,
            metric_count: group_count * 3,
            auc: summary(accuracy + 0.02),
            accuracy: summary(accuracy),
            accuracy_at_paper_mix: None,
        }
    }

    #[test]
    fn figure_5_has_one_curve_per_run_without_forward_sets_and_marks_three_groups() {
        let sets = vec![
            set(SelectRun::AllGroups, Direction::Backward, 3, 0.9),
            set(SelectRun::AllGroups, Direction::Backward, 2, 0.8),
            set(SelectRun::AllGroups, Direction::Forward, 3, 0.95),
            set(SelectRun::WithoutRangefinders, Direction::Backward, 3, 0.85),
        ];
        let one_seed = SearchSpread {
            runs: vec![],
            seeds: 1,
            scoring: "out-of-bag AUC".into(),
        };
        let figure = figure_5(&sets, &one_seed);
        assert_eq!(figure.panels.len(), 2);
        let accuracy = &figure.panels[1];
        assert_eq!(accuracy.series.len(), 2);
        assert_eq!(accuracy.series[0].points.len(), 2);
        assert!((accuracy.series[0].points[1].1.mean - 80.0).abs() < 1e-9);
        assert_eq!(accuracy.vertical[0].value, 3.0);
        assert!(accuracy.x_reversed);

        // Two search seeds add a panel of the search's score, error bars over the seeds.
        let spread = SearchSpread {
            runs: vec![(
                SelectRun::AllGroups,
                vec![(
                    3.0,
                    MeanSd {
                        mean: 0.98,
                        sd: 0.002,
                        n: 2,
                    },
                )],
            )],
            seeds: 2,
            scoring: "out-of-bag AUC".into(),
        };
        let figure = figure_5(&sets, &spread);
        assert_eq!(figure.panels.len(), 3);
        let seeds = &figure.panels[2];
        assert_eq!(seeds.title, "Spread over 2 search seeds");
        assert_eq!(seeds.series[0].label, "With rangefinders");
        assert_eq!(seeds.series[0].points[0].1.sd, 0.002);
        assert!(seeds.y_label.contains("out-of-bag AUC"));
    }

    #[test]
    fn figure_6_has_a_panel_per_mode_and_the_mean_baseline() {
        let point = |mode: NoiseMode, set: &str, level: f64, baseline: f64| NoisePoint {
            mode,
            feature_set: set.into(),
            metric_count: 12,
            level,
            accuracy: MeanSd {
                mean: 0.9,
                sd: 0.01,
                n: 2,
            },
            auc: MeanSd {
                mean: 0.95,
                sd: 0.01,
                n: 2,
            },
            baseline: MeanSd {
                mean: baseline,
                sd: 0.0,
                n: 2,
            },
        };
        let points = vec![
            point(NoiseMode::TrainAndTest, "x", 0.0, 0.7),
            point(NoiseMode::TrainAndTest, "x", 0.05, 0.8),
            point(NoiseMode::TrainAndTest, "y", 0.0, 0.75),
            point(NoiseMode::TestOnly, "x", 0.0, 0.7),
        ];
        let figure = figure_6(&points, &NoiseMode::ALL);
        assert_eq!(figure.panels.len(), 2);
        assert_eq!(figure.panels[0].series.len(), 2);
        assert_eq!(figure.panels[0].series[0].points[1].0, 5.0);
        assert!((figure.panels[0].horizontal[0].value - 75.0).abs() < 1e-9);
        assert_eq!(figure.panels[0].series[0].label, "x (12 metrics)");
    }
}
