//! The exact search inside bins: for features whose bins hold several raw values, only the
//! bins whose bound beats the node's best cut so far are sorted on raw values and searched.

use super::*;

impl Grower<'_> {
    /// Searches the cuts inside the bins of candidate `index` whose bound (the best any cut
    /// inside could score) beats `best`, by sorting the node's rows of those bins on raw values;
    /// updates `best`. Every other bin cannot hold a better cut, so this is exact.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn refine_bins(
        &mut self,
        start: usize,
        end: usize,
        index: usize,
        refinable: Refinable,
        stats: Stats,
        own: &HistogramSet,
        best: &mut Option<Best>,
    ) {
        let s = self.settings;
        let histogram = &own[refinable.slot].1;
        let limit = best.map_or(f64::INFINITY, |b| b.cut.score);
        let mut prefix = Stats::default();
        let mut any = false;
        for (bin, entry) in histogram.iter().enumerate() {
            if entry[2] <= 0.0 {
                continue;
            }
            let wanted =
                entry[2] >= 2.0 && inside_bin_bound(s.criterion, prefix, entry, stats) < limit;
            self.prefixes[bin] = (prefix, wanted);
            any |= wanted;
            prefix.add(entry);
        }
        if !any {
            return;
        }
        let data = self.data;
        let feature = self.candidates[index].feature;
        let f = feature as usize;
        let raw = data.raw_column(f);
        self.inside.clear();
        match refinable.local {
            Some(buffer) => {
                for (position, &bin) in self.local_bins[buffer][..end - start].iter().enumerate() {
                    if self.prefixes[bin as usize].1 {
                        let row = self.rows[start + position];
                        self.inside.push((bin, raw[row as usize], position as u32));
                    }
                }
            }
            None => {
                let column = data.column(f);
                for (position, &row) in self.rows[start..end].iter().enumerate() {
                    let bin = column[row as usize];
                    if self.prefixes[bin as usize].1 {
                        self.inside.push((bin, raw[row as usize], position as u32));
                    }
                }
            }
        }
        // A bin holds a range of raw values, so the raw values alone order the rows by bin too.
        self.inside.sort_unstable_by(|a, b| a.1.total_cmp(&b.1));
        let min_leaf = s.min_samples_leaf as f64;
        let mut left = Stats::default();
        for i in 0..self.inside.len() {
            let (bin, value, position) = self.inside[i];
            if i == 0 || self.inside[i - 1].0 != bin {
                left = self.prefixes[bin as usize].0;
            }
            let weight = self.class_weight[start + position as usize];
            left.add(&[weight[0], weight[1], 1.0]);
            let Some(&(next_bin, next, _)) = self.inside.get(i + 1) else {
                break;
            };
            // The cut after a bin's last row is a cut between bins, scored already.
            if next_bin != bin
                || next == value
                || left.rows < min_leaf
                || stats.rows - left.rows < min_leaf
            {
                continue;
            }
            let score = cut_score(s.criterion, left, stats);
            let better = match best {
                None => true,
                Some(b) => score < b.cut.score || (score == b.cut.score && index < b.index),
            };
            if better {
                *best = Some(Best {
                    index,
                    cut: Cut {
                        score,
                        low: bin,
                        high: bin,
                        boundary: Boundary::Raw(split_threshold(value, next)),
                        left,
                    },
                });
            }
        }
    }

    /// For a node whose rows all lie in one bin (`cut.low` = `cut.high`): sorts them by raw
    /// value and scans the cuts between distinct values. None if they all have one value (the
    /// feature is constant there).
    pub(super) fn refine_inside(
        &mut self,
        start: usize,
        end: usize,
        feature: u32,
        cut: Cut,
        local: Option<usize>,
        stats: Stats,
    ) -> Option<Sorted> {
        let (low, high) = (cut.low, cut.high);
        self.raw.clear();
        let data = self.data;
        let f = feature as usize;
        let raw = data.raw_column(f);
        match local {
            Some(buffer) => {
                for (position, &bin) in self.local_bins[buffer][..end - start].iter().enumerate() {
                    if bin == low || bin == high {
                        let row = self.rows[start + position];
                        self.raw.push((raw[row as usize], position as u32));
                    }
                }
            }
            None => {
                let column = data.column(f);
                for (position, &row) in self.rows[start..end].iter().enumerate() {
                    let bin = column[row as usize];
                    if bin == low || bin == high {
                        self.raw.push((raw[row as usize], position as u32));
                    }
                }
            }
        }
        self.raw.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let (first, last) = (self.raw.first()?.0, self.raw.last()?.0);
        if first == last {
            return None;
        }
        let s = self.settings;
        let min_leaf = s.min_samples_leaf as f64;
        let mut left = Stats::default();
        let mut best: Option<Cut> = None;
        for i in 0..self.raw.len() - 1 {
            let (value, position) = self.raw[i];
            let weight = self.class_weight[start + position as usize];
            left.add(&[weight[0], weight[1], 1.0]);
            let next = self.raw[i + 1].0;
            if next == value || left.rows < min_leaf || stats.rows - left.rows < min_leaf {
                continue;
            }
            let score = cut_score(s.criterion, left, stats);
            if best.is_none_or(|b| score < b.score) {
                best = Some(Cut {
                    score,
                    low,
                    high,
                    boundary: Boundary::Raw(split_threshold(value, next)),
                    left,
                });
            }
        }
        Some(Sorted { cut: best })
    }
}
