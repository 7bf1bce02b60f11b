//! The attempt cache: every simulated attempt, stored per configuration, reusable by any manifest
//! whose physics match.
//!
//! An attempt depends on the experiment seed, its configuration, its number and the physics
//! settings, never on which other configurations or how many attempts a manifest asks for. So
//! attempts are stored under a key of those settings (`<physics>/<shape>_<size>_<orientation>/`),
//! in files `attempts-<start>-<end>.parquet` of consecutive attempt numbers. A request for a range
//! reads what is stored and simulates only the attempts not yet there, so adding a shape, an
//! orientation or attempts to a manifest simulates only the new ones, and the rows are the same
//! bytes as a run from scratch.
//!
//! Each file keeps what its attempts cost to simulate (a [`Cost`], as JSON under the Parquet
//! key-value key [`COST_KEY`]), so a result assembled from cached attempts still knows what it
//! would cost from scratch. The key is read apart from the rows, which leave the cache without
//! it: nothing published depends on how long anything took.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;

use arrow::record_batch::RecordBatch;
use rayon::prelude::*;

use crate::engine::Table;
use crate::engine::parquet_io::{read_parquet_with_metadata, write_parquet_atomic_with_metadata};
use crate::simulate::design::{Design, NQ, NV};
use crate::simulate::table;
use crate::simulate::tally::{Cost, FileTally};
use crate::vocabulary::{Orientation, Shape, Size};

/// The Parquet key-value key of what a file's attempts cost (a [`Cost`] as JSON).
pub const COST_KEY: &str = "graspx.cost";

/// `cost` as the key-value metadata of a working file.
pub fn cost_metadata(cost: &Cost) -> BTreeMap<String, String> {
    let json = serde_json::to_string(cost).unwrap_or_default();
    BTreeMap::from([(COST_KEY.to_owned(), json)])
}

/// The cost kept in a working file's `metadata`: `None` if it has none (an older graspx wrote
/// it) or it does not parse.
pub fn cost_from_metadata(metadata: &BTreeMap<String, String>) -> Option<Cost> {
    serde_json::from_str(metadata.get(COST_KEY)?).ok()
}

/// The total of column `steps` of `batch` (of the attempt or file layout).
pub fn steps_of(batch: &RecordBatch, file: &str) -> anyhow::Result<u64> {
    Ok(Table::new(file, batch)
        .u64s("steps")?
        .values()?
        .iter()
        .sum())
}

/// Attempts read or simulated, with what they cost.
pub struct Attempts {
    pub batch: RecordBatch,
    pub cost: Cost,
    /// Simulated by this call (else read from the cache).
    pub simulated: bool,
}

/// The cached attempts of one physics key.
#[derive(Debug, Clone)]
pub struct AttemptStore {
    dir: PathBuf,
}

/// A stored file of attempts `[start, end)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Stored {
    start: u64,
    end: u64,
}

fn file_name(range: &Range<u64>) -> String {
    format!("attempts-{:07}-{:07}.parquet", range.start, range.end)
}

fn parse_name(name: &str) -> Option<Stored> {
    let rest = name.strip_prefix("attempts-")?.strip_suffix(".parquet")?;
    let (start, end) = rest.split_once('-')?;
    let stored = Stored {
        start: start.parse().ok()?,
        end: end.parse().ok()?,
    };
    (stored.end > stored.start).then_some(stored)
}

impl AttemptStore {
    /// The store under `root` for physics settings hashed to `physics_key`.
    pub fn new(root: &Path, physics_key: &str) -> AttemptStore {
        AttemptStore {
            dir: root.join(physics_key),
        }
    }

    fn config_dir(&self, (shape, size, orientation): (Shape, Size, Orientation)) -> PathBuf {
        self.dir.join(format!("{shape}_{size}_{orientation}"))
    }

    fn stored(&self, dir: &Path) -> anyhow::Result<Vec<Stored>> {
        let entries = match std::fs::read_dir(dir) {
            Ok(entries) => entries,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
            Err(e) => return Err(anyhow::anyhow!("reading {}: {e}", dir.display())),
        };
        let mut stored = Vec::new();
        for entry in entries {
            let entry = entry?;
            if let Some(file) = entry.file_name().to_str().and_then(parse_name) {
                stored.push(file);
            }
        }
        stored.sort_by_key(|s| (s.start, std::cmp::Reverse(s.end)));
        Ok(stored)
    }

    /// Attempts `range` of configuration `config`, as consecutive batches: read where stored,
    /// simulated (in parallel pieces of at most `design.chunk_size`) and stored where not,
    /// each with its cost. `tally` counts them as loaded or simulated and times the pieces.
    pub fn attempts(
        &self,
        design: &Design,
        config: (Shape, Size, Orientation),
        range: Range<u64>,
        tally: &FileTally<'_>,
    ) -> anyhow::Result<Vec<Attempts>> {
        let dir = self.config_dir(config);
        let stored = self.stored(&dir)?;
        enum Piece {
            Read(Stored, Range<u64>),
            Simulate(Range<u64>),
        }
        let mut pieces = Vec::new();
        let mut at = range.start;
        while at < range.end {
            let covering = stored
                .iter()
                .filter(|s| s.start <= at && at < s.end)
                .max_by_key(|s| s.end);
            if let Some(&file) = covering {
                let end = file.end.min(range.end);
                pieces.push(Piece::Read(file, at..end));
                at = end;
            } else {
                let next_stored = stored
                    .iter()
                    .map(|s| s.start)
                    .filter(|&start| start > at)
                    .min()
                    .unwrap_or(u64::MAX);
                let end = range.end.min(at + design.chunk_size).min(next_stored);
                pieces.push(Piece::Simulate(at..end));
                at = end;
            }
        }
        let schema = table::attempt_schema(NQ, NV);
        pieces
            .into_par_iter()
            .map(|piece| -> anyhow::Result<Attempts> {
                match piece {
                    Piece::Read(file, wanted) => {
                        let path = dir.join(file_name(&(file.start..file.end)));
                        let (batch, metadata) = read_parquet_with_metadata(&path)?;
                        let offset = (wanted.start - file.start) as usize;
                        let rows = (wanted.end - wanted.start) as usize;
                        if batch.num_rows() < offset + rows {
                            anyhow::bail!(
                                "{} holds {} rows, fewer than its name says; delete it to have \
                                 those attempts simulated again",
                                path.display(),
                                batch.num_rows()
                            );
                        }
                        let batch = batch.slice(offset, rows);
                        let steps = steps_of(&batch, &path.display().to_string())?;
                        let stored = batch.num_rows() as u64;
                        let cost = match cost_from_metadata(&metadata) {
                            Some(cost) if cost.attempts == file.end - file.start => {
                                cost.part(stored, steps)
                            }
                            _ => Cost {
                                attempts: stored,
                                steps,
                                untimed: stored,
                                ..Cost::default()
                            },
                        };
                        tally.loaded(stored);
                        Ok(Attempts {
                            batch,
                            cost,
                            simulated: false,
                        })
                    }
                    Piece::Simulate(wanted) => {
                        let token = tally.shares().start();
                        let started = Instant::now();
                        let simulated =
                            design.simulate_range(config, wanted.clone(), &|| tally.simulated());
                        let thread_s = started.elapsed().as_secs_f64();
                        let wall_s = tally.shares().stop(token);
                        let rows = simulated?;
                        let batch = table::to_attempt_batch(&rows, NQ, NV)?;
                        let cost = Cost {
                            attempts: rows.len() as u64,
                            steps: rows.iter().map(|row| row.episode.steps).sum(),
                            thread_s,
                            wall_s,
                            untimed: 0,
                        };
                        std::fs::create_dir_all(&dir)?;
                        write_parquet_atomic_with_metadata(
                            &dir.join(file_name(&wanted)),
                            &schema,
                            std::slice::from_ref(&batch),
                            &cost_metadata(&cost),
                        )?;
                        Ok(Attempts {
                            batch,
                            cost,
                            simulated: true,
                        })
                    }
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_round_trip_and_reject_others() {
        let name = file_name(&(250..500));
        assert_eq!(name, "attempts-0000250-0000500.parquet");
        assert_eq!(
            parse_name(&name),
            Some(Stored {
                start: 250,
                end: 500
            })
        );
        assert_eq!(parse_name("attempts-0000250-0000250.parquet"), None);
        assert_eq!(parse_name("chunk-000001.parquet"), None);
        assert_eq!(parse_name("attempts-12-x.parquet"), None);
    }
}
