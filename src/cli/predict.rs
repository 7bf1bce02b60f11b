//! `graspx predict`: applies a model from `graspx train` (or the select stage's
//! `model_<run>.json`) to a table, picking the model's feature columns by name, and writes
//! one P(label) per row as CSV (stdout or a file) or Parquet.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::Context;
use arrow::array::{Float64Array, RecordBatch};
use arrow::datatypes::{DataType, Field, Schema};

use super::Failure;
use super::output::OutputFile;
use crate::classifier::{ClassifierError, FeatureTable, TrainedClassifier};
use crate::engine::atomic::write_file_atomic;
use crate::engine::parquet_io::write_parquet_atomic;

/// Name of the output column.
pub const PROBABILITY_COLUMN: &str = "probability";

#[derive(Debug, clap::Args)]
pub struct PredictArgs {
    /// A model JSON written by `graspx train`.
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// The table to score (.csv or .parquet) holding the model's feature columns.
    #[arg(long, value_name = "TABLE")]
    pub input: PathBuf,
    /// Write the probabilities here (.csv or .parquet) instead of printing CSV to stdout.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

pub fn run(args: &PredictArgs) -> Result<(), Failure> {
    let output = match &args.output {
        None => None,
        Some(path) => Some(OutputFile::check(
            "--output",
            path,
            &[("--model", &args.model), ("--input", &args.input)],
        )?),
    };
    let model = TrainedClassifier::load(&args.model).map_err(Failure::input)?;
    let table =
        FeatureTable::read(&args.input, Some(&model.columns), None).map_err(Failure::input)?;
    let probabilities = model
        .forest
        .try_predict_proba(table.records.view())
        .map_err(|source| {
            Failure::input(ClassifierError::Forest {
                path: args.input.clone(),
                error: source,
            })
        })?
        .to_vec();
    let count = probabilities.len();
    match &output {
        None => print!("{}", csv_text(&probabilities)),
        Some(output) => match output.given.extension().and_then(|e| e.to_str()) {
            Some("csv") => write_file_atomic(&output.target, csv_text(&probabilities).as_bytes())
                .with_context(|| format!("writing {}", output.target.display()))?,
            Some("parquet") => {
                let schema = Arc::new(Schema::new(vec![Field::new(
                    PROBABILITY_COLUMN,
                    DataType::Float64,
                    false,
                )]));
                let batch = RecordBatch::try_new(
                    Arc::clone(&schema),
                    vec![Arc::new(Float64Array::from(probabilities))],
                )?;
                write_parquet_atomic(&output.target, &schema, &[batch])
                    .with_context(|| format!("writing {}", output.target.display()))?;
            }
            _ => {
                return Err(Failure::input(anyhow::anyhow!(
                    "--output {}: give a .csv or .parquet file name",
                    output.given.display()
                )));
            }
        },
    }
    if let Some(output) = &output {
        eprintln!("wrote {}: {} probabilities", output.describe(), count);
    }
    Ok(())
}

/// One `probability` column, shortest round-trip formatting.
fn csv_text(probabilities: &[f64]) -> String {
    let mut text = String::with_capacity(probabilities.len() * 8 + 16);
    text.push_str(PROBABILITY_COLUMN);
    text.push('\n');
    for p in probabilities {
        text.push_str(&p.to_string());
        text.push('\n');
    }
    text
}
