//! Benchmark, side by side in one run (alternating rounds, medians): the attempt loop's attempts
//! per second per core and steps per attempt against the same loop before this round (the
//! completion continuing each attempt's commands for the whole `grasp_duration`, every hand
//! body pair collided) and without the older shortcuts (sensors only at captured moments,
//! failed lifts ending once decided), and the framework's overhead: the
//! simulate stage and the attempt loop against bare physics on the same attempts (each attempt
//! placed as the loop places it, then `mj_step` with the same finger and lift commands for the
//! same number of steps the loop took, without its per-step checks, captures, tables, files or
//! caching; target ≤ 10 %).
//! Run with `cargo bench --bench simulate_overhead`.

use std::time::Instant;

use graspx::engine::{ProgressFactory, RunOptions, StageId};
use graspx::manifest::Manifest;
use graspx::pipeline;
use graspx::simulate::attempt::{Completion, run_attempt, start_state};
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
    graspx::engine::Table::new("episodes.parquet", &batch)
        .u64s("steps")
        .expect("steps column")
        .array()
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
fn loop_rate(manifest: &Manifest, shortcuts: bool) -> (f64, f64, Vec<u64>) {
    loop_rate_of(manifest, shortcuts, false)
}

/// The loop as it was before this round: the completion continues each attempt's own commands
/// for the whole `grasp_duration` and every hand body pair is collided.
fn loop_rate_before_round(manifest: &Manifest) -> (f64, f64, Vec<u64>) {
    loop_rate_of(manifest, true, true)
}

fn loop_rate_of(manifest: &Manifest, shortcuts: bool, before_round: bool) -> (f64, f64, Vec<u64>) {
    let design = SimulateStage::new(manifest).design();
    let keys = keys(manifest);
    let started = Instant::now();
    let mut per_attempt = Vec::with_capacity(keys.len());
    let mut world: Option<World> = None;
    for key in &keys {
        let fits = world
            .as_ref()
            .is_some_and(|w| w.object.shape == key.shape && w.object.size == key.size);
        if !fits {
            world = Some(if before_round {
                World::colliding_every_hand_pair(key.shape, key.size, design.timestep)
                    .expect("scene")
            } else if shortcuts {
                World::new(key.shape, key.size, design.timestep).expect("scene")
            } else {
                World::sensing_every_step(key.shape, key.size, design.timestep).expect("scene")
            });
        }
        let (plan, mut protocol) = design.setup(*key);
        protocol.end_when_decided = shortcuts;
        if before_round {
            protocol.completion = Completion::Continue;
        }
        let w = world.as_mut().expect("set above");
        per_attempt.push(run_attempt(w, key.orientation, &plan, &protocol).steps);
    }
    let seconds = started.elapsed().as_secs_f64();
    let steps: u64 = per_attempt.iter().sum();
    (
        keys.len() as f64 / seconds,
        steps as f64 / seconds,
        per_attempt,
    )
}

/// Steps/s of bare physics on the attempts of `loop_steps` (the loop's step count per attempt,
/// in `keys` order): the loop's placement, then only `mj_step` under the protocol's commands.
fn bare_rate(manifest: &Manifest, loop_steps: &[u64]) -> f64 {
    let design = SimulateStage::new(manifest).design();
    let keys = keys(manifest);
    let started = Instant::now();
    let mut world: Option<World> = None;
    for (key, &steps) in keys.iter().zip(loop_steps) {
        let fits = world
            .as_ref()
            .is_some_and(|w| w.object.shape == key.shape && w.object.size == key.size);
        if !fits {
            world = Some(World::new(key.shape, key.size, design.timestep).expect("scene"));
        }
        let w = world.as_mut().expect("set above");
        let (plan, protocol) = design.setup(*key);
        start_state(w, key.orientation, &plan, &protocol);
        let ids = &w.ids;
        let mut data = MjData::new(&w.model);
        data.forward();
        for (f, &v) in plan.closing.speed.iter().enumerate() {
            data.ctrl_mut()[ids.finger_actuators[f]] = v;
        }
        // The measured motion, then the completion's common command (the loop's completion
        // may end at rest sooner; the bare loop spends those steps lifting instead).
        let save = (protocol.close_duration / design.timestep).round() as u64;
        for _ in 0..save.min(steps) {
            data.step();
        }
        if let Completion::Common { finger_speed, .. } = protocol.completion {
            for &a in &ids.finger_actuators {
                data.ctrl_mut()[a] = finger_speed;
            }
        }
        let before_lift =
            ((protocol.close_duration + protocol.grasp_duration) / design.timestep).round() as u64;
        for _ in save.min(steps)..before_lift.min(steps) {
            data.step();
        }
        for &a in &ids.finger_actuators {
            data.ctrl_mut()[a] = protocol.lift_finger_speed;
        }
        data.ctrl_mut()[ids.slide_actuators[2]] = protocol.lift_speed;
        for _ in before_lift.min(steps)..steps {
            data.step();
        }
    }
    loop_steps.iter().sum::<u64>() as f64 / started.elapsed().as_secs_f64()
}

fn mean(steps: &[u64]) -> f64 {
    steps.iter().sum::<u64>() as f64 / steps.len().max(1) as f64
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
    let (mut round_attempts, mut round_steps, mut round_per_attempt) =
        (Vec::new(), Vec::new(), Vec::new());
    let mut new_per_attempt = Vec::new();
    let mut bare = Vec::new();
    for round in 0..rounds {
        let (rate, steps) = stage_rate(&manifest);
        assert!(steps > 0);
        stage.push(rate);
        let (a, s, per_attempt) = loop_rate(&manifest, true);
        new_attempts.push(a);
        new_steps.push(s);
        new_per_attempt.push(mean(&per_attempt));
        let (a, s, before) = loop_rate_before_round(&manifest);
        round_attempts.push(a);
        round_steps.push(s);
        round_per_attempt.push(mean(&before));
        let (a, s, _) = loop_rate(&manifest, false);
        old_attempts.push(a);
        old_steps.push(s);
        bare.push(bare_rate(&manifest, &per_attempt));
        eprintln!(
            "round {}: loop {:.1} attempts/s, loop without shortcuts {:.1} attempts/s, stage {:.0} \
             steps/s, bare physics {:.0} steps/s",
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
    let (r, rs) = (median(round_attempts), median(round_steps));
    let (np, rp) = (median(new_per_attempt), median(round_per_attempt));
    println!(
        "attempt loop, this version      : {n:>7.2} attempts/s per core ({ns:.0} steps/s, {np:.0} steps per attempt)"
    );
    println!(
        "attempt loop, before this round : {r:>7.2} attempts/s per core ({rs:.0} steps/s, {rp:.0} steps per attempt: completion continued, every hand pair collided)"
    );
    println!(
        "this round: {:.2}x attempts/s, {:.2}x steps/s, {:.2}x steps per attempt",
        n / r,
        ns / rs,
        np / rp
    );
    println!("attempt loop, before its shortcuts: {o:>7.2} attempts/s per core ({os:.0} steps/s)");
    println!(
        "speed-up of the loop = {:.2}x (median of {rounds} alternating rounds)",
        n / o
    );
    println!("simulate stage : {s:>9.0} physics steps/s per core");
    println!("attempt loop   : {ns:>9.0} physics steps/s per core");
    println!(
        "bare physics   : {b:>9.0} physics steps/s per core (same attempts, placements and commands)"
    );
    println!(
        "overhead: stage {:.1} %, loop {:.1} % of bare physics (target <= 10 %)",
        100.0 * (1.0 - s / b),
        100.0 * (1.0 - ns / b)
    );
}
