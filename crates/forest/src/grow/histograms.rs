//! A node's class histograms over a feature's bins: filled from the node's rows, or as the
//! parent's minus the sibling's, recycled between nodes; and the scan of a histogram for the
//! feature's best cut between bins.

use super::*;

impl Grower<'_> {
    /// A feature's candidate from its histogram; None if it is constant in the node.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn scan_binned(
        &mut self,
        start: usize,
        end: usize,
        feature: u32,
        stats: Stats,
        own: &mut HistogramSet,
        parent: Option<&HistogramSet>,
        sibling: Option<&mut Sibling<'_>>,
    ) -> Option<Candidate> {
        let s = self.settings;
        let (slot, local) = self.histogram(start, end, feature, own, parent, sibling);
        let histogram = &own[slot].1;
        let exact_bins = self.data.levels(feature as usize).is_some();
        match scan_histogram(histogram, stats, s.criterion, s.min_samples_leaf as f64) {
            HistogramScan::OneBin(_) if exact_bins => None,
            HistogramScan::OneBin(bin) => {
                // Every row in one bin: only raw values can cut it (or show it constant).
                let whole = Cut {
                    score: f64::INFINITY,
                    low: bin,
                    high: bin,
                    boundary: Boundary::Bins,
                    left: Stats::default(),
                };
                let cut = self.refine_inside(start, end, feature, whole, local, stats)?;
                Some(Candidate {
                    feature,
                    cut: cut.cut,
                    refinable: None,
                })
            }
            HistogramScan::Cuts(best) => {
                let cut = best.map(|c: BinCut| Cut {
                    score: c.score,
                    low: c.low,
                    high: c.high,
                    boundary: Boundary::Bins,
                    left: c.left,
                });
                let refinable = (!exact_bins).then_some(Refinable { slot, local });
                Some(Candidate {
                    feature,
                    cut,
                    refinable,
                })
            }
        }
    }

    /// The node's histogram of `feature` (its index in `own`, and where the node's bins were
    /// written if it was filled from the node's rows), built as parent − sibling when the
    /// parent has it and the sibling is (or can cheaply be made) available.
    pub(super) fn histogram(
        &mut self,
        start: usize,
        end: usize,
        feature: u32,
        own: &mut HistogramSet,
        parent: Option<&HistogramSet>,
        sibling: Option<&mut Sibling<'_>>,
    ) -> (usize, Option<usize>) {
        if let Some(slot) = find_histogram(own, feature) {
            return (slot, None);
        }
        let from_parent = parent.and_then(|p| find_histogram(p, feature).map(|i| &p[i].1));
        // Zeroed only if filled: a subtraction writes every entry.
        let mut histogram = self.spare_histogram();
        let mut local = None;
        let subtracted = match (from_parent, sibling) {
            (Some(parent_histogram), Some(sibling)) => {
                let sibling_rows = sibling.end - sibling.start;
                let sibling_slot = match find_histogram(sibling.histograms, feature) {
                    Some(slot) => Some(slot),
                    None if sibling_rows < end - start => {
                        let mut built = self.fresh_histogram();
                        self.fill(&mut built, sibling.start, sibling.end, feature, None);
                        sibling.histograms.push((feature, built));
                        Some(sibling.histograms.len() - 1)
                    }
                    None => None,
                };
                if let Some(slot) = sibling_slot {
                    let sibling_histogram = &sibling.histograms[slot].1;
                    for ((out, p), q) in histogram
                        .iter_mut()
                        .zip(parent_histogram.iter())
                        .zip(sibling_histogram.iter())
                    {
                        for k in 0..3 {
                            out[k] = p[k] - q[k];
                        }
                    }
                }
                sibling_slot.is_some()
            }
            _ => false,
        };
        if !subtracted {
            histogram.fill([0.0; 3]);
            let buffer = self.local_used;
            self.local_used += 1;
            if self.local_bins.len() < self.local_used {
                self.local_bins.push(Vec::new());
            }
            self.fill(&mut histogram, start, end, feature, Some(buffer));
            local = Some(buffer);
        }
        own.push((feature, histogram));
        (own.len() - 1, local)
    }

    /// Adds rows `start..end` to `histogram`, writing their bins to local buffer `local`.
    pub(super) fn fill(
        &mut self,
        histogram: &mut Histogram,
        start: usize,
        end: usize,
        feature: u32,
        local: Option<usize>,
    ) {
        let column = self.data.column(feature as usize);
        let rows = &self.rows[start..end];
        let weights = &self.class_weight[start..end];
        match local {
            Some(buffer) => {
                let out = &mut self.local_bins[buffer];
                out.clear();
                out.resize(rows.len(), 0);
                for ((&row, weight), slot) in rows.iter().zip(weights).zip(out.iter_mut()) {
                    let bin = column[row as usize];
                    *slot = bin;
                    let entry = &mut histogram[bin as usize];
                    entry[0] += weight[0];
                    entry[1] += weight[1];
                    entry[2] += 1.0;
                }
            }
            None => {
                for (&row, weight) in rows.iter().zip(weights) {
                    let entry = &mut histogram[column[row as usize] as usize];
                    entry[0] += weight[0];
                    entry[1] += weight[1];
                    entry[2] += 1.0;
                }
            }
        }
    }

    pub(super) fn fresh_histogram(&mut self) -> Histogram {
        let mut histogram = self.spare_histogram();
        histogram.fill([0.0; 3]);
        histogram
    }

    /// A recycled histogram with whatever it held (or a new, zeroed one).
    pub(super) fn spare_histogram(&mut self) -> Histogram {
        self.spare
            .pop()
            .unwrap_or_else(|| Box::new([[0.0; 3]; MAX_BINS]))
    }

    pub(super) fn recycle(&mut self, set: HistogramSet) {
        self.spare.extend(set.into_iter().map(|(_, h)| h));
    }
}
