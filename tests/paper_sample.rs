//! A 2 % sample of the paper's design (every 50th attempt of experiments/paper.toml): the hand
//! neither never nor always lifts — the success rate lies in 10–45 % and every shape and every
//! orientation has both successes and failures.

use std::collections::BTreeMap;

use graspx::manifest::Manifest;
use graspx::simulate::stage::SimulateStage;
use rayon::prelude::*;

#[test]
fn a_two_percent_sample_of_the_paper_design_has_a_plausible_success_rate() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/paper.toml");
    let manifest = Manifest::load(&path).unwrap();
    assert_eq!(manifest.total_attempts(), 135_000);
    let design = SimulateStage::new(&manifest).design();
    let sample: Vec<u64> = (0..design.total_attempts()).step_by(50).collect();
    assert_eq!(sample.len(), 2700);
    let rows: Vec<_> = sample
        .par_chunks(90)
        .flat_map_iter(|chunk| {
            design
                .simulate(chunk.iter().copied(), &|| {})
                .expect("simulate")
        })
        .collect();
    let unstable = rows.iter().filter(|r| r.episode.unstable).count();
    assert!(unstable * 100 <= rows.len(), "{unstable} unstable attempts");
    let rate = rows.iter().filter(|r| r.episode.success).count() as f64 / rows.len() as f64;
    let mut by: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    for r in &rows {
        for key in [
            format!("shape {}", r.shape),
            format!("orientation {}", r.orientation),
        ] {
            let entry = by.entry(key).or_default();
            entry.0 += r.episode.success as usize;
            entry.1 += 1;
        }
    }
    let table: Vec<String> = by
        .iter()
        .map(|(k, (s, n))| format!("{k}: {s}/{n}"))
        .collect();
    println!("success rate {rate:.3}\n{}", table.join("\n"));
    assert!(
        (0.10..=0.45).contains(&rate),
        "success rate {rate:.3}\n{}",
        table.join("\n")
    );
    for (key, (successes, n)) in &by {
        assert!(
            *successes > 0 && successes < n,
            "{key}: {successes} of {n} succeeded"
        );
    }
}
