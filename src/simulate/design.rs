//! The experiment's attempts: which configurations, how many attempts each, and which of them
//! the class balance records.
//!
//! The unit of work is a *file*, one (shape, size), as in the reference's collection script,
//! which writes one file per shape and size; its attempts come from one stream per orientation,
//! taken in turn (orientation 0's attempt 0, orientation 1's attempt 0, …, orientation 0's
//! attempt 1, …), and every attempt's draws depend only on its (shape, size, orientation,
//! number), see [`crate::simulate::plan`]. Without the balance a file is every orientation's
//! first `attempts_per_configuration` attempts; with it, the walk of [`Balance`] decides how far
//! each stream goes and which attempts are recorded.
//!
//! Simulated attempts are cached per configuration in an [`AttemptStore`], so a manifest that
//! adds a shape or raises the attempt count reuses what is already there and simulates only the
//! new attempts. A file reports its progress and what its attempts cost (simulated now or
//! reused) through a [`FileTally`].

use std::ops::Range;

use arrow::record_batch::RecordBatch;

use crate::dataset::measured::LABEL_COLUMN;
use crate::engine::Table;
use crate::scene::objects::ObjectGeometry;
use crate::simulate::attempt::{self, Protocol};
use crate::simulate::plan::{AttemptKey, AttemptPlan, PlanRanges};
use crate::simulate::store::AttemptStore;
use crate::simulate::table::{self, EpisodeRow};
use crate::simulate::tally::{Cost, FileCost, FileTally};
use crate::simulate::world::{World, WorldError};
use crate::vocabulary::hand;
use crate::vocabulary::{Orientation, Shape, Size};

/// Positions and velocities of every scene: 3 slides + 6 finger joints + the object's free joint.
pub const NQ: usize = 3 + 2 * hand::FINGERS.len() + 7;
pub const NV: usize = 3 + 2 * hand::FINGERS.len() + 6;

/// The reference's class balance for one file (see `BalanceSection` in the manifest).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Balance {
    pub failure_fraction: f64,
    pub attempt_limit: f64,
    /// 1 for the reference's rule (successes uncapped).
    pub success_fraction: f64,
}

/// Where the walk over a file's outcomes stands.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Walk {
    /// Verdict per walked attempt, in walk order.
    pub recorded: Vec<bool>,
    pub recorded_count: u64,
    pub recorded_failures: u64,
    pub successes: u64,
    /// The walk has ended: the target is met or the attempt limit reached.
    pub finished: bool,
}

impl Balance {
    /// The largest number of attempts a file of `target` rows may take.
    pub fn limit(&self, target: u64) -> u64 {
        (self.attempt_limit * target as f64).floor() as u64
    }

    /// Whether a file of `target` rows still records (failures, successes), given `walk`.
    fn open(&self, target: u64, walk: &Walk) -> (bool, bool) {
        let share = |count: u64| count as f64 / target as f64;
        let recorded_successes = walk.recorded_count - walk.recorded_failures;
        (
            share(walk.recorded_failures) < self.failure_fraction,
            share(recorded_successes) < self.success_fraction,
        )
    }

    /// Walks `outcomes` (success per attempt, in walk order) by the reference's rule
    /// (`data_collection_modified_weight.py`:245-255 @ 6e58e23): an attempt is recorded if the
    /// failures recorded so far are fewer than `failure_fraction` of the target, or if it
    /// succeeded (and, with a success cap, the successes recorded so far are fewer than
    /// `success_fraction` of it); the walk stops once `target` rows are recorded or the limit
    /// is reached.
    pub fn walk(&self, target: u64, outcomes: impl IntoIterator<Item = bool>) -> Walk {
        let limit = self.limit(target);
        let mut walk = Walk::default();
        if target == 0 || limit == 0 {
            walk.finished = true;
            return walk;
        }
        for success in outcomes {
            let (failures_open, successes_open) = self.open(target, &walk);
            let record = if success {
                successes_open
            } else {
                failures_open
            };
            walk.recorded.push(record);
            walk.successes += u64::from(success);
            if record {
                walk.recorded_count += 1;
                walk.recorded_failures += u64::from(!success);
            }
            if walk.recorded_count >= target || walk.recorded.len() as u64 >= limit {
                walk.finished = true;
                break;
            }
        }
        walk
    }
}

/// Everything that determines the simulated rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    pub seed: u64,
    pub shapes: Vec<Shape>,
    pub sizes: Vec<Size>,
    pub orientations: Vec<Orientation>,
    pub attempts_per_configuration: u64,
    /// Attempts simulated (and cached) together at most.
    pub chunk_size: u64,
    pub timestep: f64,
    pub ranges: PlanRanges,
    /// The protocol; `finger_start_duration` and `max_depth_offset` are set per attempt.
    pub protocol: Protocol,
    pub finger_start_duration_bowls: f64,
    pub balance: Option<Balance>,
}

/// One (shape, size) file of the design.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct File {
    pub shape: Shape,
    pub size: Size,
}

/// A file's rows: every walked attempt of each orientation (in the manifest's orientation
/// order, attempts ascending), with the balance's verdict.
pub struct FileRows {
    pub batches: Vec<RecordBatch>,
    pub attempts: u64,
    pub recorded: u64,
    /// What every attempt the file loaded or simulated cost, walked or not (a run from
    /// scratch simulates the same ones).
    pub cost: FileCost,
}

impl Design {
    /// The files in the manifest's order (shapes, then sizes).
    pub fn files(&self) -> Vec<File> {
        self.shapes
            .iter()
            .flat_map(|&shape| self.sizes.iter().map(move |&size| File { shape, size }))
            .collect()
    }

    /// Rows recorded per file: the attempts of every orientation, or the balance's target.
    pub fn file_target(&self) -> u64 {
        self.attempts_per_configuration * self.orientations.len() as u64
    }

    /// The index of configuration (file, orientation) in the manifest's configuration order.
    pub fn config_index(&self, file: File, orientation: usize) -> u32 {
        let files = self.files();
        let position = files
            .iter()
            .position(|f| *f == file)
            .expect("the file belongs to the design");
        (position * self.orientations.len() + orientation) as u32
    }

    /// The draws and protocol of attempt `key`.
    pub fn setup(&self, key: AttemptKey) -> (AttemptPlan, Protocol) {
        let half_width = ObjectGeometry::new(key.shape, key.size).dimensions[0] / 2.0;
        let plan = AttemptPlan::draw(self.seed, key, half_width, &self.ranges);
        let mut protocol = self.protocol;
        if key.shape.is_bowl() {
            protocol.finger_start_duration = self.finger_start_duration_bowls;
        }
        protocol.max_depth_offset = self.ranges.offsets.max_depth(key.orientation, half_width);
        (plan, protocol)
    }

    /// Simulates attempts `range` of configuration (shape, size, orientation) in `world` (the
    /// scene of that shape and size), calling `tick` after each.
    pub fn simulate_attempts(
        &self,
        world: &mut World,
        orientation: Orientation,
        range: Range<u64>,
        tick: &(dyn Fn() + Sync),
    ) -> Vec<EpisodeRow> {
        let (shape, size) = (world.object.shape, world.object.size);
        range
            .map(|attempt| {
                let key = AttemptKey {
                    shape,
                    size,
                    orientation,
                    attempt,
                };
                let (plan, protocol) = self.setup(key);
                let episode = attempt::run_attempt(world, orientation, &plan, &protocol);
                tick();
                EpisodeRow {
                    shape: shape.name(),
                    size: size.name(),
                    orientation: orientation.name(),
                    attempt_in_config: attempt as u32,
                    object_size: world.object.dimensions,
                    episode,
                }
            })
            .collect()
    }

    /// Simulates attempts `range` of configuration (shape, size, orientation) in a scene of its
    /// own, calling `tick` after each.
    pub fn simulate_range(
        &self,
        (shape, size, orientation): (Shape, Size, Orientation),
        range: Range<u64>,
        tick: &(dyn Fn() + Sync),
    ) -> Result<Vec<EpisodeRow>, WorldError> {
        let mut world = World::new(shape, size, self.timestep)?;
        Ok(self.simulate_attempts(&mut world, orientation, range, tick))
    }

    /// Every attempt of every configuration, without the class balance, in the layout of
    /// `episodes.parquet`: for tests and small studies.
    pub fn simulate_all(&self) -> anyhow::Result<RecordBatch> {
        let mut files = Vec::new();
        for file in self.files() {
            for (o, &orientation) in self.orientations.iter().enumerate() {
                let rows = self.simulate_range(
                    (file.shape, file.size, orientation),
                    0..self.attempts_per_configuration,
                    &|| {},
                )?;
                let attempts = table::to_attempt_batch(&rows, NQ, NV)?;
                let recorded = vec![true; rows.len()];
                let config_index = self.config_index(file, o);
                files.push(table::to_file_batch(
                    &attempts,
                    config_index,
                    &recorded,
                    NQ,
                    NV,
                )?);
            }
        }
        let all = arrow::compute::concat_batches(&table::file_schema(NQ, NV), &files)?;
        Ok(table::to_episodes_batch(&all, 0, NQ, NV)?)
    }

    /// The file's rows, simulating into `store` whatever attempts it lacks; `tally` hears of
    /// every attempt, of what the walk expects to take and of the file's end.
    pub fn run_file(
        &self,
        file: File,
        store: &AttemptStore,
        tally: &FileTally<'_>,
    ) -> anyhow::Result<FileRows> {
        let rows = self.walk_file(file, store, tally)?;
        tally.finish();
        Ok(rows)
    }

    fn walk_file(
        &self,
        file: File,
        store: &AttemptStore,
        tally: &FileTally<'_>,
    ) -> anyhow::Result<FileRows> {
        let orientations = self.orientations.len() as u64;
        let target = self.file_target();
        let per_stream =
            |walked: u64, o: u64| walked / orientations + u64::from(walked % orientations > o);
        let mut streams: Vec<StreamOutcomes> = self
            .orientations
            .iter()
            .map(|&orientation| StreamOutcomes::new(file, orientation))
            .collect();
        let Some(balance) = self.balance else {
            for stream in &mut streams {
                stream.extend_to(self, store, self.attempts_per_configuration, tally)?;
            }
            let batches = self.file_batches(
                file,
                &streams,
                |_, _| true,
                |_| self.attempts_per_configuration,
            )?;
            return Ok(FileRows {
                batches,
                attempts: target,
                recorded: target,
                cost: file_cost(&streams),
            });
        };
        let limit = balance.limit(target);
        // First the attempts the target needs at least; then, while the walk is unfinished,
        // as many more as the observed success rate suggests, bounded by the limit.
        let mut wanted = target.min(limit);
        let walk = loop {
            for (o, stream) in streams.iter_mut().enumerate() {
                stream.extend_to(self, store, per_stream(wanted, o as u64), tally)?;
            }
            let outcomes = (0..wanted).map(|i| {
                let o = (i % orientations) as usize;
                streams[o].success[(i / orientations) as usize]
            });
            let walk = balance.walk(target, outcomes);
            if walk.finished || wanted >= limit {
                break walk;
            }
            let walked = walk.recorded.len() as u64;
            let missing = target - walk.recorded_count;
            // The share of attempts that will still be recorded: those of the open classes.
            let success_rate = walk.successes as f64 / walked.max(1) as f64;
            let rate = match balance.open(target, &walk) {
                (true, true) => 1.0,
                (true, false) => 1.0 - success_rate,
                _ => success_rate,
            }
            .max(0.02);
            let more = ((missing as f64 / rate).ceil() as u64).max(self.chunk_size);
            wanted = (wanted + more).min(limit);
            tally.expect(wanted);
        };
        let walked = walk.recorded.len() as u64;
        let verdict = |o: usize, k: u64| walk.recorded[(k * orientations + o as u64) as usize];
        let batches =
            self.file_batches(file, &streams, verdict, |o| per_stream(walked, o as u64))?;
        Ok(FileRows {
            batches,
            attempts: walked,
            recorded: walk.recorded_count,
            cost: file_cost(&streams),
        })
    }

    fn file_batches(
        &self,
        file: File,
        streams: &[StreamOutcomes],
        verdict: impl Fn(usize, u64) -> bool,
        length: impl Fn(usize) -> u64,
    ) -> anyhow::Result<Vec<RecordBatch>> {
        let mut batches = Vec::new();
        for (o, stream) in streams.iter().enumerate() {
            let config_index = self.config_index(file, o);
            let mut offset = 0u64;
            for batch in stream.take(length(o)) {
                let rows = batch.num_rows() as u64;
                let recorded: Vec<bool> = (offset..offset + rows).map(|k| verdict(o, k)).collect();
                batches.push(table::to_file_batch(
                    &batch,
                    config_index,
                    &recorded,
                    NQ,
                    NV,
                )?);
                offset += rows;
            }
        }
        Ok(batches)
    }
}

/// What the attempts of `streams` cost, stream by stream in order (so the sum is the same
/// whichever run adds it up).
fn file_cost(streams: &[StreamOutcomes]) -> FileCost {
    streams
        .iter()
        .fold(FileCost::default(), |sum, stream| FileCost {
            simulated: sum.simulated.plus(stream.cost.simulated),
            reused: sum.reused.plus(stream.cost.reused),
        })
}

/// The attempts of one configuration loaded so far, with their outcomes.
struct StreamOutcomes {
    file: File,
    orientation: Orientation,
    /// Consecutive attempt batches from attempt 0.
    batches: Vec<RecordBatch>,
    success: Vec<bool>,
    /// What they cost, in the order they came.
    cost: FileCost,
}

impl StreamOutcomes {
    fn new(file: File, orientation: Orientation) -> StreamOutcomes {
        StreamOutcomes {
            file,
            orientation,
            batches: Vec::new(),
            success: Vec::new(),
            cost: FileCost::default(),
        }
    }

    fn len(&self) -> u64 {
        self.success.len() as u64
    }

    /// Loads or simulates attempts until the stream holds at least `count`.
    fn extend_to(
        &mut self,
        design: &Design,
        store: &AttemptStore,
        count: u64,
        tally: &FileTally<'_>,
    ) -> anyhow::Result<()> {
        if self.len() >= count {
            return Ok(());
        }
        let key = (self.file.shape, self.file.size, self.orientation);
        let file = format!("the attempt cache of {} {} {}", key.0, key.1, key.2);
        for attempts in store.attempts(design, key, self.len()..count, tally)? {
            let success = Table::new(&file, &attempts.batch)
                .bools(LABEL_COLUMN)?
                .values()?;
            self.success.extend(success);
            self.batches.push(attempts.batch);
            let part: &mut Cost = if attempts.simulated {
                &mut self.cost.simulated
            } else {
                &mut self.cost.reused
            };
            *part = part.plus(attempts.cost);
        }
        Ok(())
    }

    /// The first `count` attempts, as batches.
    fn take(&self, count: u64) -> Vec<RecordBatch> {
        let mut out = Vec::new();
        let mut left = count as usize;
        for batch in &self.batches {
            if left == 0 {
                break;
            }
            let rows = batch.num_rows().min(left);
            out.push(batch.slice(0, rows));
            left -= rows;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn balance() -> Balance {
        Balance {
            failure_fraction: 0.75,
            attempt_limit: 2.0,
            success_fraction: 1.0,
        }
    }

    fn both_capped() -> Balance {
        Balance {
            success_fraction: 0.25,
            ..balance()
        }
    }

    /// A stream of outcomes with success rate `rate`, evenly spread.
    fn stream(rate: f64, n: usize) -> Vec<bool> {
        (0..n)
            .map(|i| ((i + 1) as f64 * rate).floor() > (i as f64 * rate).floor())
            .collect()
    }

    #[test]
    fn above_a_quarter_every_attempt_is_recorded() {
        let walk = balance().walk(100, stream(0.4, 1000));
        assert!(walk.finished);
        assert_eq!(walk.recorded.len(), 100);
        assert!(walk.recorded.iter().all(|&r| r));
        assert_eq!(walk.recorded_count, 100);
        assert_eq!(walk.successes, 40);
    }

    #[test]
    fn between_an_eighth_and_a_quarter_failures_stop_at_the_cap() {
        // 20 % natural: failures reach 75 of 100 after ~94 attempts, then only successes.
        let walk = balance().walk(100, stream(0.2, 1000));
        assert!(walk.finished);
        assert_eq!(walk.recorded_count, 100);
        assert_eq!(walk.recorded_failures, 75);
        assert_eq!(walk.recorded_count - walk.recorded_failures, 25);
        let walked = walk.recorded.len();
        assert!(walked > 100 && walked <= 200, "{walked} attempts");
    }

    #[test]
    fn below_an_eighth_the_limit_ends_the_file_short() {
        // 10 %: 25 successes would need 250 attempts, beyond the limit of 200.
        let walk = balance().walk(100, stream(0.1, 1000));
        assert!(walk.finished);
        assert_eq!(walk.recorded.len(), 200);
        assert_eq!(walk.recorded_failures, 75);
        assert_eq!(walk.successes, 20);
        assert_eq!(walk.recorded_count, 95);
    }

    #[test]
    fn a_success_cap_records_the_capped_share_of_a_file_that_succeeds_often() {
        // 40 %: successes fill 25 of 100 after ~63 attempts, then only failures until 75.
        let walk = both_capped().walk(100, stream(0.4, 1000));
        assert!(walk.finished);
        assert_eq!(walk.recorded_count, 100);
        assert_eq!(walk.recorded_failures, 75);
        let walked = walk.recorded.len();
        assert!(
            (120..=130).contains(&walked),
            "{walked} attempts (75 failures at 60 %)"
        );
        let skipped = walk.recorded.iter().filter(|&&r| !r).count();
        assert_eq!(
            skipped,
            walked - 100,
            "only successes past the cap are skipped"
        );
    }

    #[test]
    fn a_success_cap_changes_nothing_in_a_file_that_succeeds_rarely() {
        let capped = both_capped().walk(100, stream(0.1, 1000));
        assert_eq!(capped, balance().walk(100, stream(0.1, 1000)));
    }

    #[test]
    fn an_unfinished_walk_says_so() {
        let walk = balance().walk(100, stream(0.1, 50));
        assert!(!walk.finished);
        assert_eq!(walk.recorded.len(), 50);
    }
}
