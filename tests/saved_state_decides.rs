//! The saved state alone decides the grasp: re-running the completion and the lift from each
//! stored saved state (the hand's mount, positions and velocities; no draw of the attempt) gives
//! the stored label for every attempt, under the `common` completion. Under `continue` the
//! attempt's own commands act after the save, so the same re-run misses some labels: the test
//! would catch a completion that let a draw act after the save. And ending the completion at
//! rest changes no label against running the whole `grasp_duration`.

use graspx::engine::Table;
use graspx::manifest::Manifest;
use graspx::simulate::attempt::{Completion, outcome_from_stored};
use graspx::simulate::design::{Design, NQ, NV};
use graspx::simulate::stage::SimulateStage;
use graspx::simulate::table::read_stored_states;
use graspx::simulate::world::World;
use graspx::vocabulary::{Shape, Size};

/// A small design that has both outcomes: every orientation, shapes that are often lifted and
/// one that rarely is.
fn design(completion: &str) -> Design {
    let text = format!(
        "[experiment]\nname = \"decides\"\nseed = 11\n[simulate]\nshapes = [\"box\", \"cylinder\", \"hourglass\", \"rectangular_bowl\"]\nsizes = [\"medium\"]\nattempts_per_configuration = 6\ncompletion = \"{completion}\"\n"
    );
    let manifest = Manifest::from_str(&text, "decides.toml").expect("a valid manifest");
    SimulateStage::new(&manifest).design()
}

/// (stored label, label re-run from the stored state with the default `common` completion)
/// for every attempt of `design`.
fn stored_and_rerun(design: &Design) -> Vec<(bool, bool)> {
    let episodes = design.simulate_all().expect("the design simulates");
    let table = Table::new("episodes.parquet", &episodes);
    let states = read_stored_states(&table, NQ, NV).expect("saved states");
    let labels = table.bools("success").unwrap().values().unwrap();
    let shapes = table.strings("shape").unwrap().values().unwrap();
    let sizes = table.strings("size").unwrap().values().unwrap();
    let common = self::design("common").protocol;
    states
        .iter()
        .enumerate()
        .map(|(row, state)| {
            let shape: Shape = shapes[row].parse().unwrap();
            let size: Size = sizes[row].parse().unwrap();
            let mut world = World::new(shape, size, design.timestep).unwrap();
            let rerun = outcome_from_stored(&mut world, state, &common);
            (labels[row], rerun.success)
        })
        .collect()
}

#[test]
fn every_label_follows_from_its_stored_saved_state() {
    let pairs = stored_and_rerun(&design("common"));
    let successes = pairs.iter().filter(|p| p.0).count();
    assert!(
        successes > 0 && successes < pairs.len(),
        "the sample needs both outcomes: {successes} of {}",
        pairs.len()
    );
    let differing: Vec<usize> = (0..pairs.len())
        .filter(|&i| pairs[i].0 != pairs[i].1)
        .collect();
    assert!(
        differing.is_empty(),
        "rows whose re-run differs: {differing:?}"
    );
}

#[test]
fn under_the_continued_commands_the_saved_state_does_not_decide() {
    let pairs = stored_and_rerun(&design("continue"));
    let differing = pairs.iter().filter(|p| p.0 != p.1).count();
    assert!(
        differing > 0,
        "all {} labels of the `continue` completion follow from the saved state alone",
        pairs.len()
    );
}

#[test]
fn ending_the_completion_at_rest_changes_no_label_and_saves_steps() {
    let at_rest = design("common");
    let mut full = at_rest.clone();
    match &mut full.protocol.completion {
        Completion::Common { rest, .. } => *rest = None,
        Completion::Continue => panic!("the default completion is common"),
    }
    let a = at_rest.simulate_all().unwrap();
    let b = full.simulate_all().unwrap();
    let (ta, tb) = (Table::new("a", &a), Table::new("b", &b));
    let labels = |t: &Table<'_>| t.bools("success").unwrap().values().unwrap();
    assert_eq!(labels(&ta), labels(&tb));
    let steps = |t: &Table<'_>| {
        t.u64s("steps")
            .unwrap()
            .array()
            .values()
            .iter()
            .sum::<u64>()
    };
    assert!(steps(&ta) < steps(&tb), "{} vs {}", steps(&ta), steps(&tb));
    let ends = ta.strings("completion_end").unwrap().values().unwrap();
    assert!(ends.contains(&"rest"), "no completion ended at rest");
}
