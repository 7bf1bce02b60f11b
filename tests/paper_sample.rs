//! A 2 % sample of the paper's design (experiments/paper.toml with 38 recorded attempts per
//! configuration instead of 1875, the class balance on): the saved states are near the object but
//! not grasping it, and the balance records a paper-like share of successes.

use std::collections::BTreeMap;

use arrow::array::{Array, BooleanArray, Float64Array, StringArray, UInt32Array};
use graspx::manifest::Manifest;
use graspx::simulate::stage::SimulateStage;
use graspx::simulate::store::AttemptStore;
use graspx::simulate::tally::RunTally;
use rayon::prelude::*;

fn typed<'a, T: 'static>(batch: &'a arrow::array::RecordBatch, name: &str) -> &'a T {
    batch
        .column_by_name(name)
        .unwrap_or_else(|| panic!("no column {name}"))
        .as_any()
        .downcast_ref::<T>()
        .unwrap_or_else(|| panic!("{name} has another type"))
}

#[test]
fn a_two_percent_sample_is_near_not_grasping_and_balanced_like_the_paper() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/paper.toml");
    let mut manifest = Manifest::load(&path).unwrap();
    assert_eq!(manifest.total_attempts(), 135_000);
    assert!(
        manifest.simulate.balance.enabled,
        "paper.toml records by the balance"
    );
    manifest.simulate.attempts_per_configuration = 38;
    let design = SimulateStage::new(&manifest).design();
    let dir = tempfile::tempdir().unwrap();
    let store = AttemptStore::new(dir.path(), "sample");
    let tally = RunTally::untracked();
    let files: Vec<_> = design
        .files()
        .into_par_iter()
        .map(|file| {
            design
                .run_file(file, &store, &tally.file(0))
                .expect("simulate")
        })
        .collect();

    let (mut recorded, mut successes, mut touching, mut near, mut unstable) = (0, 0, 0, 0, 0);
    let mut by: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    let target = design.file_target();
    for file in &files {
        // (attempts, recorded, recorded failures) of this (shape, size) file.
        let mut walk = (0usize, 0usize, 0usize);
        for batch in &file.batches {
            let kept = typed::<BooleanArray>(batch, "recorded");
            let success = typed::<BooleanArray>(batch, "success");
            let contacts = typed::<UInt32Array>(batch, "closed.finger_contacts");
            let gap = typed::<Float64Array>(batch, "closed.distal_gap");
            let shape = typed::<StringArray>(batch, "shape");
            let orientation = typed::<StringArray>(batch, "orientation");
            unstable += typed::<BooleanArray>(batch, "unstable").true_count();
            walk.0 += batch.num_rows();
            for row in (0..batch.num_rows()).filter(|&row| kept.value(row)) {
                walk.1 += 1;
                walk.2 += usize::from(!success.value(row));
                recorded += 1;
                successes += usize::from(success.value(row));
                touching += usize::from(contacts.value(row) > 0);
                near += usize::from(gap.value(row) < 0.05);
                for key in [
                    format!("shape {}", shape.value(row)),
                    format!("orientation {}", orientation.value(row)),
                ] {
                    let entry = by.entry(key).or_default();
                    entry.0 += usize::from(success.value(row));
                    entry.1 += 1;
                }
            }
        }
        // The balance (data_collection_modified_weight.py:245-255 @ 6e58e23, plus paper.toml's
        // success cap) records each class only while it is below its cap, and a file ends short
        // of its target only at its attempt limit.
        let (attempts, kept, failures) = walk;
        let cap = |fraction: f64| (fraction * target as f64).ceil() as usize;
        let balance = &manifest.simulate.balance;
        assert!(
            failures <= cap(balance.failure_fraction),
            "{failures} failures recorded of a {target}-row file"
        );
        assert!(
            kept - failures <= cap(balance.success_fraction),
            "{} successes recorded of a {target}-row file",
            kept - failures
        );
        assert!(
            kept as u64 == target || attempts as f64 >= balance.attempt_limit * target as f64,
            "a file recorded {kept} of {target} rows after only {attempts} attempts"
        );
    }
    let share = |n: usize| n as f64 / recorded as f64;
    let table: Vec<String> = by
        .iter()
        .map(|(k, (s, n))| format!("{k}: {s}/{n}"))
        .collect();
    println!(
        "recorded {recorded}, positives {:.3}, touching {:.3}, distal within 5 cm {:.3}\n{}",
        share(successes),
        share(touching),
        share(near),
        table.join("\n")
    );
    assert!(unstable * 100 <= recorded, "{unstable} unstable attempts");
    // The protocol issue's target is at most 5 % touching, which this protocol meets for
    // successes (0.8 % of them touch) but not for failures (8.0 %, rotated 9.3 %: the full run's
    // `episodes.parquet`), so the share of saved states that touch grows with the share of
    // failures recorded. With the paper's 76 % failures it is 5.8 % in the full run
    // (`simulated.touching_fraction`) and 5.9 % here (152 of 2587); the bound is that plus one
    // binomial sd of a 2590-row sample (0.5 points), so a protocol that touches more fails.
    assert!(
        share(touching) <= 0.064,
        "{touching} of {recorded} saved states touch"
    );
    assert!(
        share(near) >= 0.90,
        "{near} of {recorded} saved states are near"
    );
    // The paper records 24 % successes (Section III-C); paper.toml caps each file's failures at
    // 75 % and its successes at 25 % of its target (the reference capped failures only, which
    // here recorded 38 %: the manifest says why), so the files that fill their target record a
    // quarter and the bowls, which rarely lift, fewer: the protocol issue's 20-30 %.
    assert!(
        (0.20..=0.30).contains(&share(successes)),
        "recorded positives {:.3}",
        share(successes)
    );
    // Every orientation and every shape but the rectangular bowl has both outcomes. The
    // rectangular bowl, rebuilt from the reference's pieces, is lifted in 9 of 8442 attempts of
    // the quarter paper run (normal only), too rarely for this sample; the rounded bowl is lifted
    // from the normal start (models/jaco2_3f/README.md, "Bowls").
    for (key, (s, n)) in &by {
        if key == "shape rectangular_bowl" {
            assert!(s < n, "{key}: {s} of {n} succeeded");
        } else {
            assert!(*s > 0 && s < n, "{key}: {s} of {n} succeeded");
        }
    }
}
