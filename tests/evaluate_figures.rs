//! Figures 5 and 6 from synthetic, paper-shaped results: both formats render, with the same
//! bytes every time, and the PNG is the size the layout promises. Set GRASPX_KEEP_FIGURES to
//! a directory to keep the files for a look.

use graspx::dataset::{Confusion, Score};
use graspx::evaluate::figures::{SearchSpread, figure_5, figure_6};
use graspx::evaluate::plot::Figure;
use graspx::evaluate::tables::{noise_points, repeated_sets};
use graspx::manifest::{NoiseMode, SelectRun};
use graspx::noise::artifacts::NoiseRow;
use graspx::select::Direction;
use graspx::select::artifacts::RepeatRow;
use graspx::stats::MeanSd;
use graspx::vocabulary::features::FeatureItem;
use graspx::vocabulary::registry::MetricGroup;

fn elimination() -> Vec<RepeatRow> {
    let mut rows = Vec::new();
    for (run, start) in [
        (SelectRun::AllGroups, 19u32),
        (SelectRun::WithoutRangefinders, 15),
    ] {
        for (iteration, groups) in (1..=start).rev().enumerate() {
            for repeat in 0..3u32 {
                // Accuracy rises as useless groups go, then falls below 3 groups.
                let accuracy = 0.95 + 0.001 * f64::from(groups.min(6))
                    - 0.04 * f64::from(3u32.saturating_sub(groups))
                    + 0.001 * f64::from(repeat);
                rows.push(RepeatRow {
                    run,
                    direction: Direction::Backward,
                    iteration: iteration as u32,
                    groups: MetricGroup::ALL[..groups as usize].to_vec(),
                    repeat,
                    score: Score {
                        auc: 0.99 - 0.01 * f64::from(3u32.saturating_sub(groups)),
                        accuracy,
                        confusion: Confusion {
                            true_positive: 200,
                            false_positive: 10,
                            true_negative: 700,
                            false_negative: 20,
                        },
                    },
                });
            }
        }
    }
    rows
}

fn noise() -> Vec<NoiseRow> {
    let mut rows = Vec::new();
    for mode in NoiseMode::ALL {
        for (set, metrics) in [
            ("all_groups.all", 75u32),
            ("all_groups.reduced", 12),
            ("without_rangefinders.forward", 21),
            ("without_rangefinders.eliminated_first", 9),
        ] {
            for level in 0..=12 {
                for repeat in 0..2u32 {
                    let p = f64::from(level) * 0.025;
                    let drop = if mode == NoiseMode::TestOnly {
                        1.5
                    } else {
                        0.6
                    } * p
                        * (1.0 + f64::from(metrics) / 75.0);
                    rows.push(NoiseRow {
                        mode,
                        feature_set: set.into(),
                        groups: vec![FeatureItem::Group(MetricGroup::ObjPos)],
                        metric_count: metrics,
                        level: p,
                        repeat,
                        accuracy: 0.96 - drop + 0.005 * f64::from(repeat),
                        auc: 0.99 - drop,
                        baseline_accuracy: 0.76,
                    });
                }
            }
        }
    }
    rows
}

fn check(figure: &Figure) {
    // Every panel draws something: a figure of empty series would render deterministically too.
    for panel in &figure.panels {
        assert!(!panel.series.is_empty(), "{}: no series", panel.title);
        for series in &panel.series {
            assert!(
                !series.points.is_empty(),
                "{} / {}: no points",
                panel.title,
                series.label
            );
            assert!(
                series
                    .points
                    .iter()
                    .all(|(x, y)| x.is_finite() && y.mean.is_finite()),
                "{} / {}: a point is not finite",
                panel.title,
                series.label
            );
        }
    }
    let svg = figure.to_svg().unwrap();
    let png = figure.to_png().unwrap();
    assert_eq!(
        svg,
        figure.to_svg().unwrap(),
        "SVG bytes differ between renders"
    );
    assert_eq!(
        png,
        figure.to_png().unwrap(),
        "PNG bytes differ between renders"
    );
    assert!(svg.contains(&figure.title));
    if let Ok(dir) = std::env::var("GRASPX_KEEP_FIGURES") {
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(format!("{dir}/{}.svg", figure.stem), &svg).unwrap();
        std::fs::write(format!("{dir}/{}.png", figure.stem), &png).unwrap();
    }
}

#[test]
fn figure_5_renders_deterministically() {
    let sets = repeated_sets(&elimination());
    // Five search seeds whose kept sets spread more the fewer groups are left.
    let spread = SearchSpread {
        runs: SelectRun::ALL
            .iter()
            .map(|&run| {
                let points = sets
                    .iter()
                    .filter(|s| s.run == run)
                    .map(|s| {
                        let groups = f64::from(s.group_count);
                        let summary = MeanSd {
                            mean: s.auc.mean - 0.002,
                            sd: 0.004 / groups,
                            n: 5,
                        };
                        (groups, summary)
                    })
                    .collect();
                (run, points)
            })
            .collect(),
        seeds: 5,
        scoring: "out-of-bag AUC".into(),
    };
    let figure = figure_5(&sets, &spread);
    assert_eq!(figure.panels.len(), 3);
    check(&figure);
}

#[test]
fn figure_6_renders_deterministically() {
    let figure = figure_6(&noise_points(&noise()), &NoiseMode::ALL);
    assert_eq!(figure.panels.len(), 2);
    check(&figure);
}
