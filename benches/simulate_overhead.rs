//! Benchmark: the simulate stage's physics steps per second per core against a bare `mj_step`
//! loop on the same scenes, measured side by side in one run (alternating, median of rounds).
//!
//! Target: the framework's overhead (placement, near-contact checks, state capture, Arrow and
//! Parquet, caching) is at most 10 % of the physics. Run with `cargo bench --bench simulate_overhead`.

use std::time::Instant;

use graspx::engine::{ProgressFactory, RunOptions, StageId};
use graspx::geometry;
use graspx::manifest::Manifest;
use graspx::pipeline;
use graspx::scene::{hand, pose};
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

/// Steps/s of a bare `mj_step` loop replaying the same attempts: the same start poses and finger
/// commands, the same step counts, none of the framework (no near-contact checks, no state
/// capture, no tables, no files).
fn bare_rate(manifest: &Manifest) -> f64 {
    let design = SimulateStage::new(manifest).design();
    let mut worlds: Vec<World> = manifest
        .configurations()
        .map(|c| World::new(c.shape, c.size, manifest.simulate.timestep).expect("scene"))
        .collect();
    let dt = manifest.simulate.timestep;
    let close_steps = (manifest.simulate.close_duration / dt).round() as u64;
    let lift_steps = (manifest.simulate.lift_duration / dt).round() as u64;
    let setups: Vec<_> = (0..design.total_attempts())
        .map(|g| design.setup(g))
        .collect();
    let mut steps = 0;
    let started = Instant::now();
    for setup in &setups {
        let world = &mut worlds[setup.config_index];
        let start = pose::place_palm(
            setup.orientation,
            world.object.dimensions,
            setup.plan.tilt,
            setup.plan.offset,
            setup.protocol.max_depth_offset,
        );
        let (hand, palm) = (world.ids.hand_body, world.ids.palm_body);
        world.model.body_pos_mut()[hand] = start.position;
        world.model.body_quat_mut()[palm] = geometry::mat_to_quat(&start.rotation);
        let ids = world.ids.clone();
        let mut data = MjData::new(&world.model);
        for (f, &a) in ids.finger_actuators.iter().enumerate() {
            data.ctrl_mut()[a] = setup.plan.finger_speed[f];
        }
        for _ in 0..close_steps {
            data.step();
        }
        for &a in &ids.finger_actuators {
            data.ctrl_mut()[a] = hand::FINGER_CTRL_LIMIT;
        }
        data.ctrl_mut()[ids.slide_actuators[2]] = manifest.simulate.lift_speed;
        for _ in 0..lift_steps {
            data.step();
        }
        steps += close_steps + lift_steps;
    }
    steps as f64 / started.elapsed().as_secs_f64()
}

/// Steps/s of the attempt loop alone (`Design::simulate`), without tables, files or caching.
fn loop_rate(manifest: &Manifest) -> f64 {
    let design = SimulateStage::new(manifest).design();
    let started = Instant::now();
    let rows = design
        .simulate(0..design.total_attempts(), &|| {})
        .expect("simulate");
    let steps: u64 = rows.iter().map(|r| r.episode.steps).sum();
    steps as f64 / started.elapsed().as_secs_f64()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let manifest = Manifest::from_str(MANIFEST, "bench.toml").expect("manifest");
    let rounds = 5;
    let (mut stage, mut bare, mut attempt_loop) = (Vec::new(), Vec::new(), Vec::new());
    for round in 0..rounds {
        let (rate, steps) = stage_rate(&manifest);
        stage.push(rate);
        assert!(steps > 0);
        bare.push(bare_rate(&manifest));
        attempt_loop.push(loop_rate(&manifest));
        eprintln!(
            "round {}: stage {:.0}, attempt loop {:.0}, bare mj_step {:.0} steps/s",
            round + 1,
            rate,
            attempt_loop[round],
            bare[round]
        );
    }
    let (s, b, l) = (median(stage), median(bare), median(attempt_loop));
    println!("simulate stage : {s:>9.0} physics steps/s per core (median of {rounds})");
    println!("attempt loop   : {l:>9.0} physics steps/s per core (no tables, files, cache)");
    println!("bare mj_step   : {b:>9.0} physics steps/s per core");
    println!(
        "ratio stage/bare = {:.3}; framework overhead = {:.1} % (target <= 10 %)",
        s / b,
        100.0 * (1.0 - s / b)
    );
}
