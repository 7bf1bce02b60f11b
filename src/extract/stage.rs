//! The extract stage for the cached engine: `episodes.parquet` of the simulate stage in,
//! `metrics.parquet` out, for the groups and moment of the manifest's `[extract]` section.

use anyhow::Context;
use serde_json::json;

use crate::engine::parquet_io::{read_parquet, write_parquet_atomic};
use crate::engine::{InputFile, Stage, StageContext, StageId, StageOutput, Table};
use crate::extract::table::{canonical_groups, metrics_batch, metrics_schema};
use crate::manifest::{ExtractSection, Moment};

/// The file the simulate stage writes and this stage reads.
pub const EPISODES_FILE: &str = "episodes.parquet";
/// The file this stage writes.
pub const METRICS_FILE: &str = "metrics.parquet";

/// The extract stage, configured by the manifest's `[extract]` section.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtractStage {
    pub section: ExtractSection,
}

impl ExtractStage {
    pub fn new(section: ExtractSection) -> ExtractStage {
        ExtractStage { section }
    }
}

impl Stage for ExtractStage {
    fn id(&self) -> StageId {
        StageId::Extract
    }

    /// 2: metric columns carry the registry's field metadata.
    fn code_version(&self) -> u32 {
        2
    }

    fn reads(&self) -> Option<Vec<InputFile>> {
        Some(vec![InputFile::new(StageId::Simulate, EPISODES_FILE)])
    }

    fn parameters(&self) -> serde_json::Value {
        // A struct of names and enums always serialises.
        serde_json::to_value(&self.section).unwrap_or_default()
    }

    fn run(&self, ctx: &StageContext) -> anyhow::Result<StageOutput> {
        let input = ctx.input_file(StageId::Simulate, EPISODES_FILE)?;
        let all = read_parquet(&input)?;
        // Attempts the class balance did not record are kept in episodes.parquet for the
        // natural success rates; they are not data.
        let file = input.display().to_string();
        let recorded = Table::new(&file, &all).bools("recorded")?;
        let episodes = arrow::compute::filter_record_batch(&all, recorded.array())?;
        let metrics = metrics_batch(&episodes, &self.section.groups, self.section.moment)
            .with_context(|| format!("computing metrics from {}", input.display()))?;
        let schema = metrics_schema(&self.section.groups);
        let rows = write_parquet_atomic(&ctx.output_file(METRICS_FILE), &schema, &[metrics])?;
        let near_missing = Table::new(&file, &episodes)
            .bools("near_found")?
            .array()
            .false_count();
        if self.section.moment == Moment::NearContact && near_missing > 0 {
            ctx.note(&format!(
                "extract: {near_missing} of {rows} attempts never came within the near-contact \
                 distance; their rows hold the closed state (near_found = false)"
            ));
        }
        let groups = canonical_groups(&self.section.groups);
        let columns: usize = groups.iter().map(|group| group.value_count()).sum();
        Ok(StageOutput::new()
            .with_file(METRICS_FILE, rows)
            .with_extra(json!({
                "rows": rows,
                "moment": self.section.moment.name(),
                "groups": groups.len(),
                "metric_columns": columns,
                "near_not_found": near_missing,
            })))
    }
}
