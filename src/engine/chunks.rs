//! Resumable chunked work: `n` items split into fixed-size chunks, each written atomically
//! as `chunk-000042.parquet` into a directory that outlives an interrupted run, so the next
//! run computes only the chunks still missing. Which items a chunk covers, and which shard
//! a chunk belongs to, depend on its index alone, never on timing or thread count.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use arrow::datatypes::SchemaRef;
use arrow::record_batch::RecordBatch;

use super::error::EngineError;
use super::parquet_io::{read_parquet, write_parquet_atomic, write_parquet_atomic_with_metadata};
use super::shard::Shard;

/// The chunks of one chunked stage run, stored in one directory.
#[derive(Debug, Clone)]
pub struct ChunkSet {
    dir: PathBuf,
    items: u64,
    chunk_size: u64,
}

impl ChunkSet {
    /// `items` items in chunks of `chunk_size` (the last may be shorter), stored in `dir`
    /// (created if missing; normally `StageContext::chunks_dir()`).
    pub fn new(dir: &Path, items: u64, chunk_size: u64) -> Result<ChunkSet, EngineError> {
        if chunk_size == 0 {
            return Err(EngineError::InvalidChunkSize {
                dir: dir.to_path_buf(),
            });
        }
        std::fs::create_dir_all(dir).map_err(|e| EngineError::io("create directory", dir, e))?;
        Ok(ChunkSet {
            dir: dir.to_path_buf(),
            items,
            chunk_size,
        })
    }

    pub fn items(&self) -> u64 {
        self.items
    }

    pub fn chunk_count(&self) -> u64 {
        self.items.div_ceil(self.chunk_size)
    }

    /// Items covered by chunk `index`: `[index·size, min((index+1)·size, items))`.
    pub fn range(&self, index: u64) -> Result<Range<u64>, EngineError> {
        self.check(index)?;
        let start = index * self.chunk_size;
        Ok(start..(start + self.chunk_size).min(self.items))
    }

    /// Where chunk `index` lives once done.
    pub fn path(&self, index: u64) -> PathBuf {
        self.dir.join(format!("chunk-{index:06}.parquet"))
    }

    pub fn is_done(&self, index: u64) -> bool {
        self.path(index).is_file()
    }

    /// Indices of chunks not yet written, ascending.
    pub fn pending_chunks(&self) -> Vec<u64> {
        (0..self.chunk_count())
            .filter(|&i| !self.is_done(i))
            .collect()
    }

    /// Chunks of `shard` (those with `index % shard.count == shard.index`), ascending.
    pub fn shard(&self, shard: Shard) -> Vec<u64> {
        (shard.index..self.chunk_count())
            .step_by(shard.count as usize)
            .collect()
    }

    /// Writes chunk `index` atomically; returns its row count.
    pub fn write_chunk(
        &self,
        index: u64,
        schema: &SchemaRef,
        batches: &[RecordBatch],
    ) -> Result<u64, EngineError> {
        self.check(index)?;
        write_parquet_atomic(&self.path(index), schema, batches)
    }

    /// [`Self::write_chunk`] with file key-value `metadata` about the chunk (what it cost,
    /// say), read back with `parquet_io::read_parquet_with_metadata`; the stage must not carry
    /// it into a published file.
    pub fn write_chunk_with_metadata(
        &self,
        index: u64,
        schema: &SchemaRef,
        batches: &[RecordBatch],
        metadata: &BTreeMap<String, String>,
    ) -> Result<u64, EngineError> {
        self.check(index)?;
        write_parquet_atomic_with_metadata(&self.path(index), schema, batches, metadata)
    }

    /// Concatenates all chunks in index order into one Parquet file at `dest`, atomically;
    /// returns the total row count. The bytes depend only on the chunks' contents.
    pub fn merge(&self, dest: &Path, schema: &SchemaRef) -> Result<u64, EngineError> {
        let pending = self.pending_chunks();
        if let Some(&first) = pending.first() {
            return Err(EngineError::ChunksIncomplete {
                dir: self.dir.clone(),
                missing: pending.len() as u64,
                total: self.chunk_count(),
                first,
            });
        }
        let mut batches = Vec::with_capacity(self.chunk_count() as usize);
        for index in 0..self.chunk_count() {
            batches.push(read_parquet(&self.path(index))?);
        }
        write_parquet_atomic(dest, schema, &batches)
    }

    fn check(&self, index: u64) -> Result<(), EngineError> {
        if index < self.chunk_count() {
            Ok(())
        } else {
            Err(EngineError::ChunkOutOfRange {
                index,
                count: self.chunk_count(),
                dir: self.dir.clone(),
            })
        }
    }
}
