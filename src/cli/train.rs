//! `graspx train`: fits the paper's random forest on a CSV/Parquet table and saves it, with its
//! feature columns and label, as a model JSON that `graspx predict` reads.

use std::path::PathBuf;

use anyhow::Context;
use linfa::Dataset;
use linfa::traits::Fit;

use super::Failure;
use super::output::OutputFile;
use crate::classifier::{ClassifierError, FeatureTable, TrainedClassifier, forest_params};
use crate::forest::ForestError;
use crate::manifest::{ClassifierSection, MaxFeatures};

#[derive(Debug, clap::Args)]
pub struct TrainArgs {
    /// Training table (.csv with a header row, or .parquet).
    #[arg(long, value_name = "TABLE")]
    pub input: PathBuf,
    /// The binary label column (true/false or 1/0), e.g. `success`.
    #[arg(long, value_name = "COLUMN")]
    pub label: String,
    /// Feature columns, comma-separated (default: every Float64 column but the label; integer
    /// columns, often ids such as `trial`, only when named).
    #[arg(long, value_name = "A,B,…", value_delimiter = ',')]
    pub features: Option<Vec<String>>,
    /// Number of trees (the manifest's `[classifier] trees` default).
    #[arg(long, default_value_t = ClassifierSection::default().trees)]
    pub trees: usize,
    /// Features per split: sqrt, log2, all, or a fraction in (0, 1].
    #[arg(long, default_value = "sqrt", value_parser = parse_max_features)]
    pub max_features: MaxFeatures,
    /// Seed of the forest's random draws.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Training threads (default: all cores; at most 4 per core); the model does not depend
    /// on it.
    #[arg(long, value_parser = super::jobs::parse_jobs)]
    pub threads: Option<usize>,
    /// Where to write the model JSON.
    #[arg(long, value_name = "MODEL")]
    pub output: PathBuf,
}

/// Parses `--max-features` with the manifest's own rules (one parser for both).
fn parse_max_features(text: &str) -> Result<MaxFeatures, String> {
    let value = match text.parse::<f64>() {
        Ok(number) => serde_json::Value::from(number),
        Err(_) => serde_json::Value::from(text),
    };
    serde_json::from_value(value).map_err(|e| e.to_string())
}

pub fn run(args: &TrainArgs) -> Result<(), Failure> {
    let section = ClassifierSection {
        trees: args.trees,
        max_features: args.max_features,
        threads: args.threads,
        ..ClassifierSection::default()
    };
    // The forest's own checks, before the table is read: one place says what is in range.
    forest_params(&section, args.seed)
        .validate()
        .map_err(|error| {
            Failure::input(match error {
                ForestError::InvalidParameter { name, reason } => {
                    anyhow::anyhow!("--{}: {reason}", name.replace('_', "-"))
                }
                other => other.into(),
            })
        })?;
    if args.threads == Some(0) {
        return Err(Failure::input(anyhow::anyhow!(
            "--threads must be at least 1"
        )));
    }
    let output = OutputFile::check("--output", &args.output, &[("--input", &args.input)])?;
    let table = FeatureTable::read(&args.input, args.features.as_deref(), Some(&args.label))
        .map_err(Failure::input)?;
    if args.features.is_none() {
        eprintln!(
            "features (every Float64 column): {}",
            table.columns.join(", ")
        );
        if !table.integers_left_out.is_empty() {
            eprintln!(
                "left out (integer columns, often ids; name them with --features to use them): {}",
                table.integers_left_out.join(", ")
            );
        }
    }
    let rows = table.records.nrows();
    let labels = table.labels.clone().unwrap_or_default();
    let forest = forest_params(&section, args.seed)
        .fit(&Dataset::new(table.records, labels))
        .map_err(|source| {
            Failure::input(ClassifierError::Forest {
                path: args.input.clone(),
                error: source,
            })
        })?;
    let model = TrainedClassifier {
        columns: table.columns,
        label: args.label.clone(),
        forest,
    };
    model
        .save(&output.target)
        .with_context(|| format!("saving the model to {}", output.target.display()))?;
    eprintln!(
        "trained {} trees on {} rows × {} features; wrote {}",
        model.forest.tree_count(),
        rows,
        model.columns.len(),
        output.describe()
    );
    Ok(())
}
