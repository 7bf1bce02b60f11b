//! Small nodes (fewer than `SMALL_NODE` rows): the rows sorted by bin and raw value instead of
//! a histogram, which would cost more to zero and scan than a few rows cost to sort.

use super::*;

impl Grower<'_> {
    /// A small node's candidate: its rows sorted by bin, and by raw value inside a bin (bins
    /// of a feature with > 256 values hold several); None if the feature is constant here.
    pub(super) fn scan_sorted(
        &mut self,
        start: usize,
        end: usize,
        feature: u32,
        stats: Stats,
    ) -> Option<Candidate> {
        let f = feature as usize;
        let data = self.data;
        let column = data.column(f);
        let exact_bins = data.levels(f).is_some();
        // (bin << 16 | position in the node, raw value or NaN where the bin alone orders it).
        // The keys are distinct, so sorting them alone gives the one order there is.
        let order = &mut self.order_keys;
        order.clear();
        order.extend(
            self.rows[start..end]
                .iter()
                .enumerate()
                .map(|(position, &row)| u32::from(column[row as usize]) << 16 | position as u32),
        );
        order.sort_unstable();
        let keys = &mut self.keys;
        keys.clear();
        keys.extend(order.iter().map(|&key| (key, f64::NAN)));
        let bin = |key: u32| (key >> 16) as u8;
        let position = |key: u32| (key & 0xFFFF) as usize;
        let n = keys.len();
        let rows = &self.rows[start..end];
        if !exact_bins {
            let raw = data.raw_column(f);
            let mut run = 0;
            while run < n {
                let run_bin = keys[run].0 >> 16;
                let mut run_end = run + 1;
                while run_end < n && keys[run_end].0 >> 16 == run_bin {
                    run_end += 1;
                }
                if run_end - run > 1 {
                    for entry in &mut keys[run..run_end] {
                        entry.1 = raw[rows[position(entry.0)] as usize];
                    }
                    keys[run..run_end].sort_unstable_by(|a, b| a.1.total_cmp(&b.1));
                }
                run = run_end;
            }
        }
        // Sorted, so the feature is constant here when the first and last entries are equal.
        let (first, last) = (keys[0], keys[n - 1]);
        if bin(first.0) == bin(last.0) && (exact_bins || first.1 == last.1) {
            return None;
        }
        let s = self.settings;
        let min_leaf = s.min_samples_leaf as f64;
        let weights = &self.class_weight[start..end];
        let mut left = Stats::default();
        let mut best: Option<(f64, usize, Stats)> = None;
        for i in 0..n - 1 {
            let (key, value) = keys[i];
            let (next_key, next_value) = keys[i + 1];
            let weight = weights[position(key)];
            left.add(&[weight[0], weight[1], 1.0]);
            // Rows sharing a bin have raw values; other neighbours differ by bin.
            let distinct = key >> 16 != next_key >> 16 || (!exact_bins && value != next_value);
            if !distinct || left.rows < min_leaf || stats.rows - left.rows < min_leaf {
                continue;
            }
            let score = cut_score(s.criterion, left, stats);
            if best.is_none_or(|(b, ..)| score < b) {
                best = Some((score, i, left));
            }
        }
        let cut = best.map(|(score, i, left)| {
            let boundary = if exact_bins {
                Boundary::Bins
            } else {
                let value = |k: usize| match keys[k].1 {
                    v if v.is_nan() => data.value(f, rows[position(keys[k].0)]),
                    v => v,
                };
                Boundary::Raw(split_threshold(value(i), value(i + 1)))
            };
            Cut {
                score,
                low: bin(keys[i].0),
                high: bin(keys[i + 1].0),
                boundary,
                left,
            }
        });
        Some(Candidate {
            feature,
            cut,
            refinable: None,
        })
    }
}

/// The result of sorting rows on raw values: the best valid cut among them, if any.
pub(super) struct Sorted {
    pub(super) cut: Option<Cut>,
}
