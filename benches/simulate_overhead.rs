//! Benchmark, side by side in one run (alternating rounds, medians): the attempt loop's attempts
//! per second per core against the same loop without this version's shortcuts (sensors only at
//! captured moments, failed lifts ending once decided), and the simulate stage's physics steps
//! per second against a bare `mj_step` loop on the same scenes (the framework's overhead:
//! placement, checks, captures, Arrow and Parquet, caching; target ≤ 10 %).
//! Run with `cargo bench --bench simulate_overhead`.

use std::time::Instant;

use graspx::engine::{ProgressFactory, RunOptions, StageId};
use graspx::manifest::Manifest;
use graspx::pipeline;
use graspx::simulate::attempt::run_attempt;
use graspx::simulate::plan::AttemptKey;
use graspx::simulate::stage::SimulateStage;
use graspx::simulate::world::World;
use mujoco_rs::prelude::*;

const MANIFEST: &str = r#"
[experiment]
name = "bench"
seed = 3
output = "out"

[simulate]
shapes = ["box", "hourglass", "rounded_bowl"]
sizes = ["medium"]
attempts_per_configuration = 12
chunk_size = 36
"#;

/// Steps/s of the whole stage on one thread (a fresh output directory each round).
fn stage_rate(manifest: &Manifest) -> (f64, u64) {
    let dir = tempfile::tempdir().expect("temp dir");
    let p = pipeline::pipeline(manifest, dir.path(), ProgressFactory::silent()).expect("pipeline");
    let started = Instant::now();
    p.run(&RunOptions {
        // The simulate stage alone: the later stages are not physics.
        until: Some(StageId::Simulate),
        force: vec![],
        jobs: 1,
    })
    .expect("run");
    let seconds = started.elapsed().as_secs_f64();
    let steps = total_steps(&dir.path().join("out/episodes.parquet"));
    (steps as f64 / seconds, steps)
}

fn total_steps(path: &std::path::Path) -> u64 {
    let batch = graspx::engine::parquet_io::read_parquet(path).expect("episodes");
    graspx::simulate::table::u64_column(&batch, "steps")
        .expect("steps column")
        .values()
        .iter()
        .sum()
}

/// The attempts of the benchmark design, in order.
fn keys(manifest: &Manifest) -> Vec<AttemptKey> {
    let s = &manifest.simulate;
    let mut keys = Vec::new();
    for &shape in &s.shapes {
        for &size in &s.sizes {
            for &orientation in &s.orientations {
                for attempt in 0..s.attempts_per_configuration {
                    keys.push(AttemptKey {
                        shape,
                        size,
                        orientation,
                        attempt,
                    });
                }
            }
        }
    }
    keys
}

/// (attempts/s, steps/s) of the attempt loop on one thread, without tables, files or caching.
/// `shortcuts` = this version's loop (sensors read only when captured, failed lifts ending once
/// decided); without, the loop as it was before them (sensors at every step, every failed lift
/// run until the wrist limit or the time limit).
fn loop_rate(manifest: &Manifest, shortcuts: bool) -> (f64, f64) {
    let design = SimulateStage::new(manifest).design();
    let keys = keys(manifest);
    let started = Instant::now();
    let mut steps = 0;
    let mut world: Option<World> = None;
    for key in &keys {
        let fits = world
            .as_ref()
            .is_some_and(|w| w.object.shape == key.shape && w.object.size == key.size);
        if !fits {
            world = Some(if shortcuts {
                World::new(key.shape, key.size, design.timestep).expect("scene")
            } else {
                World::sensing_every_step(key.shape, key.size, design.timestep).expect("scene")
            });
        }
        let (plan, mut protocol) = design.setup(*key);
        protocol.end_when_decided = shortcuts;
        let w = world.as_mut().expect("set above");
        steps += run_attempt(w, key.orientation, &plan, &protocol).steps;
    }
    let seconds = started.elapsed().as_secs_f64();
    (keys.len() as f64 / seconds, steps as f64 / seconds)
}

/// Steps/s of a bare `mj_step` loop on the same scenes: no checks, no captures, no files.
fn bare_rate(manifest: &Manifest) -> f64 {
    let design = SimulateStage::new(manifest).design();
    let keys = keys(manifest);
    let steps_each = 2000;
    let started = Instant::now();
    for key in &keys {
        let world = World::new(key.shape, key.size, design.timestep).expect("scene");
        let mut data = MjData::new(&world.model);
        for &a in &world.ids.finger_actuators {
            data.ctrl_mut()[a] = 0.2;
        }
        for _ in 0..steps_each {
            data.step();
        }
    }
    (keys.len() * steps_each) as f64 / started.elapsed().as_secs_f64()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let manifest = Manifest::from_str(MANIFEST, "bench.toml").expect("manifest");
    let rounds = 3;
    let mut stage = Vec::new();
    let (mut new_attempts, mut new_steps) = (Vec::new(), Vec::new());
    let (mut old_attempts, mut old_steps) = (Vec::new(), Vec::new());
    let mut bare = Vec::new();
    for round in 0..rounds {
        let (rate, steps) = stage_rate(&manifest);
        assert!(steps > 0);
        stage.push(rate);
        let (a, s) = loop_rate(&manifest, true);
        new_attempts.push(a);
        new_steps.push(s);
        let (a, s) = loop_rate(&manifest, false);
        old_attempts.push(a);
        old_steps.push(s);
        bare.push(bare_rate(&manifest));
        eprintln!(
            "round {}: loop {:.1} attempts/s, loop without shortcuts {:.1} attempts/s, stage {:.0} \
             steps/s, bare mj_step {:.0} steps/s",
            round + 1,
            new_attempts[round],
            old_attempts[round],
            rate,
            bare[round]
        );
    }
    let (n, o) = (median(new_attempts), median(old_attempts));
    let (ns, os) = (median(new_steps), median(old_steps));
    let (s, b) = (median(stage), median(bare));
    println!("attempt loop, this version      : {n:>7.2} attempts/s per core ({ns:.0} steps/s)");
    println!("attempt loop, before its shortcuts: {o:>7.2} attempts/s per core ({os:.0} steps/s)");
    println!(
        "speed-up of the loop = {:.2}x (median of {rounds} alternating rounds)",
        n / o
    );
    println!("simulate stage : {s:>9.0} physics steps/s per core");
    println!("bare mj_step   : {b:>9.0} physics steps/s per core");
    println!(
        "ratio stage/bare = {:.3}; framework overhead = {:.1} % (target <= 10 %)",
        s / b,
        100.0 * (1.0 - s / b)
    );
}
