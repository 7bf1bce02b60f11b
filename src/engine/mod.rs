//! The cached stage engine: runs `simulate → extract → select → noise → evaluate` as pure
//! functions of (parameters, input keys, code version), stores each result under its content
//! key in `<output>/.cache/`, skips stages whose key is already stored, publishes the latest
//! results into the output directory, and makes every write atomic so interruption is safe.
//!
//! Entry point: [`Pipeline`] built from [`Stage`] implementations.

pub mod atomic;
pub mod canonical_json;
pub mod chunks;
pub mod clean;
pub mod columns;
pub mod cutoff;
pub mod error;
pub mod key;
pub mod lock;
pub mod parquet_io;
pub mod plan;
pub mod progress;
pub mod publication;
pub mod publish;
pub mod record;
pub mod runner;
pub mod shard;
pub mod stage;
pub mod stage_id;
pub mod status;
pub mod store;
pub mod table;
pub mod timestamp;
pub mod verify;

pub use chunks::ChunkSet;
pub use clean::{CleanOptions, CleanReport, clean_output, collect_garbage};
pub use error::EngineError;
pub use key::Key;
pub use lock::OutputLock;
pub use progress::{ProgressFactory, StageProgress};
pub use publish::PublishedState;
pub use record::StageRecord;
pub use runner::{
    ChunksReady, Outcome, Pipeline, RunOptions, RunReport, ShardOutcome, StageReport,
};
pub use shard::{Shard, ShardMarker};
pub use stage::{Chunking, InputFile, Stage, StageContext, StageOutput};
pub use stage_id::StageId;
pub use status::{ParameterChange, StageStatus, StaleReason, StatusLine};
pub use store::{ArtifactStore, Lookup};
pub use table::{Column, Table, TableError};
pub use verify::{ArtifactDigest, Corruption, Damage, Verifier};
