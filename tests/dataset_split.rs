//! Train/test splits: stratified per (shape, size, label) cell, seeded, and exact partitions.

use std::collections::BTreeMap;

use graspx::dataset::{keyed_rng, keyed_seed, stratified_split};

fn data() -> (Vec<u32>, Vec<bool>) {
    // Three strata of different sizes and success rates.
    let mut strata = Vec::new();
    let mut labels = Vec::new();
    for (stratum, rows, successes) in [(0u32, 100, 30), (1, 57, 11), (2, 230, 200)] {
        for row in 0..rows {
            strata.push(stratum);
            labels.push(row < successes);
        }
    }
    (strata, labels)
}

#[test]
fn stratified_split_takes_the_fraction_of_every_stratum_and_label() {
    let (strata, labels) = data();
    let split = stratified_split(&strata, &labels, 0.2, true, &mut keyed_rng(5, &[&"t"]));
    let mut all: Vec<usize> = split.train.iter().chain(&split.test).copied().collect();
    all.sort_unstable();
    assert_eq!(
        all,
        (0..labels.len()).collect::<Vec<_>>(),
        "train and test partition the rows"
    );
    let count = |rows: &[usize]| {
        let mut cells: BTreeMap<(u32, bool), usize> = BTreeMap::new();
        for &row in rows {
            *cells.entry((strata[row], labels[row])).or_default() += 1;
        }
        cells
    };
    let totals = count(&all);
    let tested = count(&split.test);
    for (cell, total) in totals {
        let expected = (total as f64 * 0.2).round() as usize;
        assert_eq!(
            tested.get(&cell).copied().unwrap_or(0),
            expected,
            "cell {cell:?} of {total}"
        );
    }
}

#[test]
fn split_is_deterministic_in_its_seed() {
    let (strata, labels) = data();
    let split = |seed| {
        stratified_split(
            &strata,
            &labels,
            0.25,
            true,
            &mut keyed_rng(seed, &[&"split", &0]),
        )
    };
    assert_eq!(split(1), split(1));
    assert_ne!(split(1).test, split(2).test);
    assert!(
        split(1).test.windows(2).all(|w| w[0] < w[1]),
        "indices ascend"
    );
}

#[test]
fn unstratified_split_draws_the_fraction_from_all_rows() {
    let (strata, labels) = data();
    let split = stratified_split(&strata, &labels, 0.3, false, &mut keyed_rng(3, &[]));
    assert_eq!(
        split.test.len(),
        (labels.len() as f64 * 0.3).round() as usize
    );
    assert_eq!(split.train.len() + split.test.len(), labels.len());
}

#[test]
fn keyed_seeds_differ_by_every_part_and_by_part_boundaries() {
    let base = keyed_seed(7, &[&"select", &"search", &3]);
    assert_eq!(base, keyed_seed(7, &[&"select", &"search", &3]));
    assert_ne!(base, keyed_seed(8, &[&"select", &"search", &3]));
    assert_ne!(base, keyed_seed(7, &[&"select", &"search", &4]));
    assert_ne!(keyed_seed(7, &[&"ab", &"c"]), keyed_seed(7, &[&"a", &"bc"]));
}
