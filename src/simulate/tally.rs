//! What a simulate run counts while it works: attempts against each file's budget (for the
//! progress bar) and what each piece of attempts costs to simulate (kept beside the attempts
//! in the cache, so a result assembled from cached attempts still knows what it cost).
//!
//! **The bar.** Its position is the attempts simulated or loaded from the cache (loaded ones
//! are counted as found done, outside the rate and the ETA). Its total is a running estimate
//! that converges on the attempts the files really take ([`Budget::total`]): without the class
//! balance every file takes exactly its target; with it a file takes between its target and
//! its attempt limit, as its walk decides, so the bar no longer sits at 99 % while the tail
//! of the balance runs past the targets.
//!
//! **The cost.** Each piece of attempts (one `simulate_range` call) is timed twice: on its
//! thread (`thread_s`) and as its share of the wall clock (`wall_s`: every moment divided
//! among the pieces simulating at that moment, see [`WallShares`]). The wall shares of one
//! run add up to the time it spent simulating, which is what the attempts would cost again.

use std::collections::BTreeMap;
use std::sync::Mutex;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::engine::StageProgress;

/// What some attempts cost to simulate.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Cost {
    pub attempts: u64,
    /// Simulation steps of those attempts.
    pub steps: u64,
    /// Seconds on the threads that simulated them.
    pub thread_s: f64,
    /// Their share of the wall clock (s), see the module docs.
    pub wall_s: f64,
    /// Attempts stored without their cost (by an older graspx): counted in `attempts` and
    /// `steps`, not in the seconds.
    #[serde(default)]
    pub untimed: u64,
}

impl Cost {
    /// `self + other`.
    pub fn plus(self, other: Cost) -> Cost {
        Cost {
            attempts: self.attempts + other.attempts,
            steps: self.steps + other.steps,
            thread_s: self.thread_s + other.thread_s,
            wall_s: self.wall_s + other.wall_s,
            untimed: self.untimed + other.untimed,
        }
    }

    /// The cost of `attempts` of these attempts with `steps` steps: the seconds in proportion
    /// (exactly these seconds when it is all of them).
    pub fn part(self, attempts: u64, steps: u64) -> Cost {
        let fraction = |seconds: f64| {
            if attempts == self.attempts {
                seconds
            } else {
                seconds * attempts as f64 / self.attempts.max(1) as f64
            }
        };
        Cost {
            attempts,
            steps,
            thread_s: fraction(self.thread_s),
            wall_s: fraction(self.wall_s),
            untimed: if self.untimed > 0 { attempts } else { 0 },
        }
    }
}

/// What one file's attempts cost: those simulated in this run and those read from the cache.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FileCost {
    pub simulated: Cost,
    pub reused: Cost,
}

impl FileCost {
    pub fn total(self) -> Cost {
        self.simulated.plus(self.reused)
    }
}

/// Splits the wall clock among the pieces of work running at each moment: a piece alone gets
/// every second it runs, two at once get half each. The shares of everything measured add up
/// to the time during which at least one piece ran.
#[derive(Debug)]
pub struct WallShares {
    state: Mutex<SharesState>,
}

#[derive(Debug)]
struct SharesState {
    last: Instant,
    running: BTreeMap<u64, f64>,
    next: u64,
}

impl SharesState {
    fn advance(&mut self, now: Instant) {
        let elapsed = now.saturating_duration_since(self.last).as_secs_f64();
        let each = elapsed / self.running.len().max(1) as f64;
        for share in self.running.values_mut() {
            *share += each;
        }
        self.last = now;
    }
}

impl Default for WallShares {
    fn default() -> Self {
        WallShares {
            state: Mutex::new(SharesState {
                last: Instant::now(),
                running: BTreeMap::new(),
                next: 0,
            }),
        }
    }
}

impl WallShares {
    /// Starts timing a piece; pass the token to [`Self::stop`].
    pub fn start(&self) -> u64 {
        let mut state = self.state.lock().unwrap_or_else(|e| e.into_inner());
        state.advance(Instant::now());
        let token = state.next;
        state.next += 1;
        state.running.insert(token, 0.0);
        token
    }

    /// Stops timing the piece `token`; its share of the wall clock (s).
    pub fn stop(&self, token: u64) -> f64 {
        let mut state = self.state.lock().unwrap_or_else(|e| e.into_inner());
        state.advance(Instant::now());
        state.running.remove(&token).unwrap_or(0.0)
    }
}

/// Where one file of the bar stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct FileBudget {
    target: u64,
    limit: u64,
    /// Attempts simulated or loaded so far.
    counted: u64,
    /// What its walk expects to take in all, once it has seen outcomes.
    expected: Option<u64>,
    finished: bool,
}

impl FileBudget {
    /// Attempts this file takes, as far as known (exact once finished), within its limit.
    fn known(&self) -> Option<u64> {
        if self.finished {
            Some(self.counted)
        } else {
            self.expected.map(|expected| expected.min(self.limit))
        }
    }
}

/// The attempts the files of a run will take, estimated from what their walks have seen.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Budget {
    files: Vec<FileBudget>,
}

impl Budget {
    /// One entry per file: its target (attempts recorded) and its attempt limit (attempts it
    /// may take; equal to the target without the balance).
    pub fn new(files: impl IntoIterator<Item = (u64, u64)>) -> Budget {
        Budget {
            files: files
                .into_iter()
                .map(|(target, limit)| FileBudget {
                    target,
                    limit,
                    counted: 0,
                    expected: (target == limit).then_some(target),
                    finished: false,
                })
                .collect(),
        }
    }

    /// The bar's total: a finished file counts the attempts it took; any other counts what
    /// its walk expects (or, before it has seen outcomes, its target scaled by the mean ratio
    /// of taken-or-expected attempts to target over the files that know, and its limit while
    /// none knows), never less than it has counted nor more than its limit. When every file
    /// has finished, the total is the attempts counted.
    pub fn total(&self) -> u64 {
        let ratios: Vec<f64> = self
            .files
            .iter()
            .filter(|f| f.target > 0)
            .filter_map(|f| f.known().map(|known| known as f64 / f.target as f64))
            .collect();
        let mean_ratio =
            (!ratios.is_empty()).then(|| ratios.iter().sum::<f64>() / ratios.len() as f64);
        self.files
            .iter()
            .map(|f| {
                if f.finished {
                    return f.counted;
                }
                let guess = f.expected.unwrap_or_else(|| match mean_ratio {
                    Some(ratio) => (ratio * f.target as f64).round() as u64,
                    None => f.limit,
                });
                guess.clamp(f.target.min(f.limit), f.limit).max(f.counted)
            })
            .sum()
    }

    fn file(&mut self, slot: usize) -> Option<&mut FileBudget> {
        self.files.get_mut(slot)
    }

    /// File `slot` counted `n` more attempts.
    pub fn count(&mut self, slot: usize, n: u64) {
        if let Some(file) = self.file(slot) {
            file.counted += n;
        }
    }

    /// File `slot`'s walk now expects to take `attempts` in all.
    pub fn expect(&mut self, slot: usize, attempts: u64) {
        if let Some(file) = self.file(slot) {
            file.expected = Some(attempts);
        }
    }

    /// File `slot` is done.
    pub fn finish(&mut self, slot: usize) {
        if let Some(file) = self.file(slot) {
            file.finished = true;
        }
    }
}

/// The counts of one simulate run: the bar (if any), its budget and the wall clock's shares.
#[derive(Debug, Default)]
pub struct RunTally {
    bar: Option<StageProgress>,
    budget: Mutex<Budget>,
    shares: WallShares,
}

impl RunTally {
    /// A run of the files of `budget`, shown on `bar` (whose total it keeps up to date).
    pub fn new(bar: StageProgress, budget: Budget) -> RunTally {
        bar.set_total(budget.total());
        RunTally {
            bar: Some(bar),
            budget: Mutex::new(budget),
            shares: WallShares::default(),
        }
    }

    /// Counts nothing on any bar, still timing the attempts (for tests and studies).
    pub fn untracked() -> RunTally {
        RunTally::default()
    }

    /// The counter of the run's file number `slot` (in the order of the budget).
    pub fn file(&self, slot: usize) -> FileTally<'_> {
        FileTally { run: self, slot }
    }

    /// The bar, to print beside it and finish it.
    pub fn bar(&self) -> Option<&StageProgress> {
        self.bar.as_ref()
    }

    fn update(&self, change: impl FnOnce(&mut Budget)) {
        let mut budget = self.budget.lock().unwrap_or_else(|e| e.into_inner());
        change(&mut budget);
        if let Some(bar) = &self.bar {
            bar.set_total(budget.total());
        }
    }
}

/// What the work on one file reports to its run.
#[derive(Debug, Clone, Copy)]
pub struct FileTally<'a> {
    run: &'a RunTally,
    slot: usize,
}

impl FileTally<'_> {
    /// One attempt simulated.
    pub fn simulated(&self) {
        self.run.update(|b| b.count(self.slot, 1));
        if let Some(bar) = &self.run.bar {
            bar.inc(1);
        }
    }

    /// `n` attempts read from the cache.
    pub fn loaded(&self, n: u64) {
        self.run.update(|b| b.count(self.slot, n));
        if let Some(bar) = &self.run.bar {
            bar.inc_resumed(n);
        }
    }

    /// The file's walk now expects to take `attempts` in all.
    pub fn expect(&self, attempts: u64) {
        self.run.update(|b| b.expect(self.slot, attempts));
    }

    /// The file is done.
    pub fn finish(&self) {
        self.run.update(|b| b.finish(self.slot));
    }

    /// The run's wall-clock shares, to time a piece of attempts.
    pub fn shares(&self) -> &WallShares {
        &self.run.shares
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_the_balance_the_total_is_the_targets() {
        let budget = Budget::new([(40, 40), (40, 40), (20, 20)]);
        assert_eq!(budget.total(), 100);
    }

    #[test]
    fn the_balance_total_starts_at_the_limits_and_converges_on_the_attempts_taken() {
        // Three files of target 100 and limit 200.
        let mut budget = Budget::new([(100, 200); 3]);
        assert_eq!(budget.total(), 600, "nothing known: at most the limits");
        // File 0 takes its first 100 attempts; its walk then expects 150.
        budget.count(0, 100);
        budget.expect(0, 150);
        // The others are guessed at the same ratio (1.5 × target).
        assert_eq!(budget.total(), 150 + 150 + 150);
        // File 0 ends after 130 (the walk met the target early); file 1 expects more than the
        // limit allows, so it is held at the limit.
        budget.count(0, 30);
        budget.finish(0);
        budget.expect(1, 260);
        assert_eq!(
            budget.total(),
            130 + 200 + 165,
            "file 2: the mean of 1.3 and 2.6"
        );
        // A file never counts less than it has: file 2 took 180 before its walk said anything.
        budget.count(2, 180);
        assert_eq!(budget.total(), 130 + 200 + 180);
        // All finished: the total is exactly the attempts counted, the bar's final position.
        budget.count(1, 200);
        budget.finish(1);
        budget.count(2, 10);
        budget.finish(2);
        assert_eq!(budget.total(), 130 + 200 + 190);
    }

    #[test]
    fn a_file_is_never_guessed_below_its_target() {
        let mut budget = Budget::new([(100, 200), (100, 200)]);
        budget.count(0, 100);
        budget.finish(0);
        // File 0 took exactly its target; file 1 may not be guessed below its own.
        assert_eq!(budget.total(), 200);
    }

    #[test]
    fn the_bar_shows_the_budget_and_counts_loaded_attempts_as_found_done() {
        let (factory, lines) = crate::engine::ProgressFactory::capture();
        let run = RunTally::new(
            factory.bar("simulate", "attempts", 0),
            Budget::new([(4, 8), (4, 8)]),
        );
        let bar = run.bar().unwrap();
        assert_eq!(bar.total(), 16);
        let (first, second) = (run.file(0), run.file(1));
        first.loaded(4);
        first.expect(6);
        for _ in 0..2 {
            first.simulated();
        }
        first.finish();
        assert_eq!(bar.total(), 6 + 6);
        second.loaded(5);
        second.finish();
        assert_eq!((bar.position(), bar.resumed(), bar.total()), (11, 9, 11));
        bar.finish();
        let text = lines.text();
        let last = text.lines().last().unwrap();
        assert!(
            last.starts_with("simulate: 11/11 attempts done in")
                && last.ends_with("(9 from the cache)"),
            "{text}"
        );
    }

    #[test]
    fn wall_shares_of_one_piece_are_its_whole_time_and_never_exceed_the_clock() {
        let shares = WallShares::default();
        let started = Instant::now();
        let (a, b) = (shares.start(), shares.start());
        let b_share = shares.stop(b);
        let a_share = shares.stop(a);
        let elapsed = started.elapsed().as_secs_f64();
        assert!(a_share >= b_share, "a ran at least as long as b");
        assert!(
            a_share + b_share <= elapsed,
            "{a_share} + {b_share} > {elapsed}"
        );
    }

    #[test]
    fn costs_add_and_split_exactly_when_whole() {
        let cost = Cost {
            attempts: 3,
            steps: 30,
            thread_s: 0.7,
            wall_s: 0.35,
            untimed: 0,
        };
        assert_eq!(cost.part(3, 30), cost);
        let third = cost.part(1, 9);
        assert_eq!((third.attempts, third.steps), (1, 9));
        assert_eq!(third.thread_s, 0.7 / 3.0);
        assert_eq!(Cost::default().plus(cost), cost);
        let json = serde_json::to_string(&cost).unwrap();
        assert_eq!(serde_json::from_str::<Cost>(&json).unwrap(), cost);
    }
}
