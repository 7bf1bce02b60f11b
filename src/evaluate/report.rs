//! `report.md`: every table and figure of an experiment in one Markdown page, with the
//! configuration it ran and the wall time of each stage, our numbers beside the paper's.
//!
//! The wall times sit between [`TIMINGS_BEGIN`] and [`TIMINGS_END`], the only part of the
//! published results that differs between two runs of the same manifest; the reproducibility
//! check removes that block before hashing.

use std::fmt::Write as _;

use super::assemble::Evaluation;
use super::plot::Figure;
use super::table::Table;
use crate::manifest::PlotFormat;
use crate::render::CameraView;
use crate::render::gallery::Gallery;
use crate::vocabulary::GraspOutcome;

/// Opens the block of wall times.
pub const TIMINGS_BEGIN: &str = "<!-- timings:begin (differs between runs) -->";
/// Closes the block of wall times.
pub const TIMINGS_END: &str = "<!-- timings:end -->";

/// What the report shows besides the evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportContext<'a> {
    pub experiment: &'a str,
    pub description: &'a str,
    /// Setting → value (the manifest summary).
    pub configuration: Table,
    /// Stage → wall time (see [`TIMINGS_BEGIN`]).
    pub timings: Table,
    pub plot_formats: &'a [PlotFormat],
    /// The `[evaluate] discussion` file's Markdown (placeholders filled), shown after the
    /// headline numbers.
    pub discussion: Option<&'a str>,
    /// Its part after the wall-time marker, shown under the wall-time table (it quotes times,
    /// which differ between runs).
    pub wall_time_discussion: Option<&'a str>,
    /// Pictures of attempts (None: not asked for).
    pub gallery: Option<&'a Gallery>,
}

/// Captions under the figures, by stem.
fn caption(stem: &str) -> &'static str {
    match stem {
        "figure_5" => {
            "AUC and accuracy of the best set at each backward-elimination iteration of search seed 0 (mean ± sd over the repeats: fresh resplits of one dataset). With several search seeds, the right panel shows each run's search score of its kept set, mean ± sd over the seeds: how much the path itself moves when the search is re-run. The dashed line marks 3 groups remaining, the paper's 12-metric models. Paper: 96.7 ± 0.1 % with and 96.2 ± 0.1 % without rangefinders at 3 groups."
        }
        "figure_6" => {
            "Accuracy against the noise level p of Equation 3, noise on training and test data (left) and on test data only (right); mean ± sd over repeats. Every feature set has its own colour and marker. The dashed line is the accuracy of always predicting failure. Paper: all classifiers trained with noise beat that line up to 25 % noise; about 90 % at 10 %."
        }
        "figure_7" => {
            "Accuracy (left) and AUC (right) on the external dataset of forests trained on the simulation with noise of level p on their training data, one curve per feature set restricted to the columns the dataset holds (mean over repeats). Accuracy's error bars are the 95 % Wilson score interval of the mean accuracy over the dataset's rows (how closely that many grasps pin an accuracy down); AUC's are ± sd over repeats. The overview table below gives each set's best single forest beside its best mean. The dashed lines are the accuracy of always predicting success and of always predicting failure, and chance AUC. Paper: best 76 % (the best of the networks it tried) on its 80 real-robot grasps, 51 of them successes, trained at 7.5 % noise."
        }
        _ => "",
    }
}

fn figure_section(out: &mut String, figure: &Figure, formats: &[PlotFormat]) {
    let _ = writeln!(out, "### {}\n", figure.title);
    let shown = if formats.contains(&PlotFormat::Png) {
        "png"
    } else {
        "svg"
    };
    let _ = writeln!(
        out,
        "![{}](figures/{}.{shown})\n",
        figure.title, figure.stem
    );
    let links: Vec<String> = formats
        .iter()
        .map(|f| format!("[{0}](figures/{1}.{0})", f.name(), figure.stem))
        .collect();
    let _ = writeln!(out, "{} ({})\n", caption(&figure.stem), links.join(", "));
}

fn table_section(out: &mut String, table: Option<&Table>) {
    if let Some(table) = table {
        let _ = writeln!(out, "{}", table.to_markdown());
        let _ = writeln!(
            out,
            "Files: [tables/{0}.md](tables/{0}.md), [tables/{0}.csv](tables/{0}.csv)\n",
            table.stem
        );
    }
}

/// Per shape, a table with one column per attempt and one row per camera, captions below.
fn gallery_section(out: &mut String, gallery: &Gallery) {
    let _ = writeln!(out, "## Gallery\n");
    let entries = match gallery {
        Gallery::Omitted(reason) => {
            let _ = writeln!(
                out,
                "> Note: no pictures: {reason}. Then `graspx run --force evaluate` draws them.\n"
            );
            return;
        }
        Gallery::Drawn(entries) => entries,
    };
    let _ = writeln!(
        out,
        "For each shape, its first successful and first failed attempt, drawn by MuJoCo's renderer at the saved moment (after closing, before the lift), facing the palm (front) and across the approach (side). Any attempt: `graspx render`.\n"
    );
    let mut shapes: Vec<_> = entries.iter().map(|e| e.shape).collect();
    shapes.dedup();
    for shape in shapes {
        let of_shape: Vec<_> = entries.iter().filter(|e| e.shape == shape).collect();
        let _ = writeln!(out, "### {}\n", shape.name());
        let header: Vec<&str> = of_shape
            .iter()
            .map(|e| GraspOutcome::of(e.success).name())
            .collect();
        let _ = writeln!(out, "| camera | {} |", header.join(" | "));
        let _ = writeln!(out, "|---|{}", "---|".repeat(of_shape.len()));
        for camera in CameraView::ALL {
            let cells: Vec<String> = of_shape
                .iter()
                .map(|e| {
                    format!(
                        "![{} {}]({})",
                        GraspOutcome::of(e.success).name(),
                        camera.name(),
                        e.file(camera)
                    )
                })
                .collect();
            let _ = writeln!(out, "| {} | {} |", camera.name(), cells.join(" | "));
        }
        let _ = writeln!(out);
        for entry in &of_shape {
            let _ = writeln!(out, "- {}", entry.caption);
        }
        if of_shape.len() < 2 {
            let _ = writeln!(
                out,
                "- No {} attempt of this shape.",
                if of_shape.iter().any(|e| e.success) {
                    "failed"
                } else {
                    "successful"
                }
            );
        }
        let _ = writeln!(out);
    }
}

/// The report's Markdown.
pub fn report_markdown(evaluation: &Evaluation, context: &ReportContext<'_>) -> String {
    let mut out = format!("# Results: {}\n\n", context.experiment);
    if !context.description.is_empty() {
        let _ = writeln!(out, "{}\n", context.description);
    }
    let _ = writeln!(
        out,
        "Reproduction of *Improving Grasp Classification through Spatial Metrics Available from Sensors*: MuJoCo grasp attempts → spatial metrics → random forests. Machine-readable numbers: [summary.json](summary.json).\n"
    );
    let _ = writeln!(out, "## Headline numbers\n");
    table_section(&mut out, Some(&evaluation.headline));
    for note in &evaluation.notes {
        let _ = writeln!(out, "> Note: {note}\n");
    }
    if let Some(discussion) = context.discussion {
        let _ = writeln!(out, "## Where and why ours differ from the paper\n");
        let _ = writeln!(out, "{}\n", discussion.trim_end());
    }
    let _ = writeln!(out, "## Configuration\n");
    let _ = writeln!(out, "{}", context.configuration.to_markdown());

    let figure = |stem: &str| evaluation.figures.iter().find(|f| f.stem == stem);
    let table = |stem: &str| evaluation.tables.get(stem);

    let _ = writeln!(out, "## Feature selection (Section IV-A)\n");
    if let Some(f) = figure("figure_5") {
        figure_section(&mut out, f, context.plot_formats);
    }
    for stem in [
        "table_ii",
        "table_iii",
        "importances",
        "selection_path",
        "survival",
        "margins",
        "feature_sets",
    ] {
        table_section(&mut out, table(stem));
    }
    if let Some(f) = figure("figure_6") {
        let _ = writeln!(out, "## Noise (Section IV-B)\n");
        figure_section(&mut out, f, context.plot_formats);
        table_section(&mut out, table("noise_overview"));
        let _ = writeln!(
            out,
            "Every noise level with sd, AUC and the baseline: [tables/noise.md](tables/noise.md), [tables/noise.csv](tables/noise.csv)\n"
        );
    }
    let _ = writeln!(out, "## External dataset (Section IV-C)\n");
    match figure("figure_7") {
        Some(f) => {
            figure_section(&mut out, f, context.plot_formats);
            table_section(&mut out, table("external_overview"));
            table_section(&mut out, table("external_columns"));
            let _ = writeln!(
                out,
                "Every training noise level with AUC: [tables/external.md](tables/external.md), [tables/external.csv](tables/external.csv); every forest's prediction for every row: `external_predictions.parquet` beside this report (a run's Parquet files are not committed)\n"
            );
        }
        None => {
            let _ = writeln!(
                out,
                "No `[evaluate] external_dataset` was given, so Figure 7 was not made.\n"
            );
        }
    }
    table_section(&mut out, table("replays"));
    if let Some(rates) = table("success_rates") {
        let _ = writeln!(out, "## Simulated attempts\n");
        table_section(&mut out, Some(rates));
        if let Some(by_configuration) = table("success_rates_by_configuration") {
            let _ = writeln!(
                out,
                "Per (shape, size, orientation): [tables/{0}.md](tables/{0}.md), [tables/{0}.csv](tables/{0}.csv)\n",
                by_configuration.stem
            );
        }
    }
    if let Some(gallery) = context.gallery {
        gallery_section(&mut out, gallery);
    }
    let _ = writeln!(out, "## Wall time per stage\n");
    let _ = writeln!(out, "{TIMINGS_BEGIN}");
    let _ = writeln!(out, "{}", context.timings.to_markdown());
    if let Some(text) = context.wall_time_discussion {
        let _ = writeln!(out, "{}\n", text.trim());
    }
    let _ = writeln!(out, "{TIMINGS_END}");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate::table::{Cell, Column};

    #[test]
    fn timings_sit_between_the_markers_at_the_end() {
        let timings = Table {
            stem: "timings".into(),
            title: "Wall time".into(),
            note: String::new(),
            columns: vec![
                Column::new("Stage", "stage"),
                Column::new("Wall time (s)", "seconds"),
            ],
            rows: vec![vec![Cell::text("simulate"), Cell::text("12.3")]],
        };
        let context = ReportContext {
            experiment: "smoke",
            description: "",
            configuration: timings.clone(),
            timings,
            plot_formats: &[PlotFormat::Png],
            discussion: None,
            wall_time_discussion: None,
            gallery: None,
        };
        let evaluation = crate::evaluate::assemble::assemble(
            "smoke",
            &Default::default(),
            crate::evaluate::summary::AttemptCounts {
                analysed: 0,
                unstable_dropped: 0,
                successes: 0,
                positive_fraction: 0.0,
            },
            "x.forward",
            None,
        );
        // No feature sets at all: the reference set cannot resolve.
        assert!(evaluation.is_err());
        let empty = Evaluation {
            headline: context.configuration.clone(),
            tables: Default::default(),
            figures: Vec::new(),
            summary: crate::evaluate::summary::Summary {
                experiment: "smoke".into(),
                attempts: crate::evaluate::summary::AttemptCounts {
                    analysed: 0,
                    unstable_dropped: 0,
                    successes: 0,
                    positive_fraction: 0.0,
                },
                reduced: Default::default(),
                forward: Default::default(),
                reference_feature_set: None,
                confusion: None,
                accuracy_at_10_percent_noise: None,
                selection: Default::default(),
                external: None,
                simulated: None,
                without_bowls: Default::default(),
                replays: None,
                paper: Default::default(),
            },
            notes: vec![],
        };
        let markdown = report_markdown(&empty, &context);
        let begin = markdown.find(TIMINGS_BEGIN).unwrap();
        let end = markdown.find(TIMINGS_END).unwrap();
        assert!(markdown[begin..end].contains("| simulate | 12.3 |"));
        assert!(markdown[end..].trim_end() == TIMINGS_END);
        assert!(markdown.contains("Figure 7 was not made"));
        assert!(!markdown.contains("Where and why"));

        let discussed = report_markdown(
            &empty,
            &ReportContext {
                discussion: Some("Our hand is not the paper's.\n\n"),
                ..context.clone()
            },
        );
        let heading = discussed
            .find("## Where and why ours differ from the paper\n\nOur hand is not the paper's.\n\n## Configuration")
            .expect("the discussion sits between the headline numbers and the configuration");
        assert!(heading > discussed.find("## Headline numbers").unwrap());

        let omitted = Gallery::Omitted("offscreen rendering is not available here".into());
        let without_pictures = report_markdown(
            &empty,
            &ReportContext {
                gallery: Some(&omitted),
                ..context.clone()
            },
        );
        assert!(without_pictures.contains(
            "## Gallery\n\n> Note: no pictures: offscreen rendering is not available here. Then \
             `graspx run --force evaluate` draws them."
        ));
        assert!(!markdown.contains("## Gallery"));
    }
}
