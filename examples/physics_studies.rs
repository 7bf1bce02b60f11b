//! The protocol's physics studies on a sample of the paper design (every shape, size and
//! orientation, `--per-config` attempts each, seed 2024, no class balance), printed as the
//! Markdown tables committed in models/jaco2_3f/README.md:
//!
//! - `contacts`: which geom pairs ever touch (attempts and steps with a contact), so that pairs
//!   that never do can be dropped from collision detection;
//! - `rest`: the completion that ends at rest against the full `grasp_duration` (label
//!   agreement, steps saved);
//! - `solver`: MuJoCo solver settings against the current ones (label agreement, steps/s);
//! - `pairs`: the scene's collision exclusions against colliding every hand pair (label
//!   agreement, steps/s);
//! - `touching [EPISODES]`: of the recorded saved states of a finished run (default
//!   `results/paper/episodes.parquet`) that count a finger–object contact, how many have one
//!   at a distance ≤ 0 (overlapping) rather than only within the geoms' margins (2 × 1 mm),
//!   where MuJoCo already makes an active contact.
//!
//! Run with `cargo run --release --example physics_studies -- <study> [--per-config N]`.

use std::collections::BTreeMap;
use std::sync::Mutex;
use std::time::Instant;

use graspx::manifest::Manifest;
use graspx::simulate::attempt::{self, Completion, Episode, Protocol};
use graspx::simulate::design::Design;
use graspx::simulate::plan::AttemptKey;
use graspx::simulate::stage::SimulateStage;
use graspx::simulate::world::World;
use mujoco_rs::mujoco_c::{mjOption, mjtCone};
use mujoco_rs::prelude::*;
use rayon::prelude::*;

fn sample_design(per_config: u64) -> Design {
    let text = format!(
        "[experiment]\nname = \"physics_study\"\nseed = 2024\n[simulate]\nattempts_per_configuration = {per_config}\n"
    );
    let manifest = Manifest::from_str(&text, "physics_study.toml").expect("study manifest");
    SimulateStage::new(&manifest).design()
}

/// Every (shape, size, orientation, attempt) of the sample.
fn keys(design: &Design) -> Vec<AttemptKey> {
    let mut keys = Vec::new();
    for file in design.files() {
        for &orientation in &design.orientations {
            for attempt in 0..design.attempts_per_configuration {
                keys.push(AttemptKey {
                    shape: file.shape,
                    size: file.size,
                    orientation,
                    attempt,
                });
            }
        }
    }
    keys
}

/// Runs every attempt of the sample with `adjust` applied to the protocol and the world,
/// `observe` called after every step; returns the episodes in key order and the seconds taken.
fn run_sample(
    design: &Design,
    every_hand_pair: bool,
    adjust: &(dyn Fn(&mut Protocol, &mut World) + Sync),
    observe: &(dyn Fn(&World, &attempt::Data<'_>) + Sync),
) -> (Vec<Episode>, f64) {
    let keys = keys(design);
    let started = Instant::now();
    let episodes = keys
        .par_chunks(design.attempts_per_configuration as usize)
        .flat_map_iter(|chunk| {
            let first = chunk[0];
            let build = if every_hand_pair {
                World::colliding_every_hand_pair
            } else {
                World::new
            };
            let mut world =
                build(first.shape, first.size, design.timestep).expect("the scene compiles");
            chunk
                .iter()
                .map(|&key| {
                    let (plan, mut protocol) = design.setup(key);
                    adjust(&mut protocol, &mut world);
                    attempt::run_attempt_observed(
                        &mut world,
                        key.orientation,
                        &plan,
                        &protocol,
                        &mut |world, data| observe(world, data),
                    )
                })
                .collect::<Vec<_>>()
        })
        .collect();
    (episodes, started.elapsed().as_secs_f64())
}

fn geom_label(world: &World, geom: usize) -> String {
    if world.ids.is_object_geom(geom) {
        return "object".to_owned();
    }
    world
        .model
        .id_to_name(MjtObjBase::mjOBJ_GEOM, geom)
        .unwrap_or("?")
        .to_owned()
}

fn contacts_study(design: &Design) {
    // (pair) -> (steps with a contact, attempts with a contact); attempts counted by the
    // attempt's first step of each pair.
    let tally: Mutex<BTreeMap<(String, String), u64>> = Mutex::new(BTreeMap::new());
    let observe = |world: &World, data: &attempt::Data<'_>| {
        let mut seen = Vec::new();
        for contact in attempt::contacts(data) {
            let (a, b) = (contact.geom[0] as usize, contact.geom[1] as usize);
            let (mut x, mut y) = (geom_label(world, a), geom_label(world, b));
            if x > y {
                std::mem::swap(&mut x, &mut y);
            }
            if !seen.contains(&(x.clone(), y.clone())) {
                seen.push((x, y));
            }
        }
        if !seen.is_empty() {
            let mut tally = tally.lock().unwrap();
            for pair in seen {
                *tally.entry(pair).or_default() += 1;
            }
        }
    };
    let (episodes, seconds) = run_sample(design, true, &|_, _| {}, &observe);
    let steps: u64 = episodes.iter().map(|e| e.steps).sum();
    println!(
        "{} attempts, {steps} steps, {seconds:.1} s\n",
        episodes.len()
    );
    println!("| geom pair | steps with a contact |\n|---|---|");
    for ((a, b), n) in tally.into_inner().unwrap() {
        println!("| {a} – {b} | {n} |");
    }
}

fn agreement(a: &[Episode], b: &[Episode]) -> (usize, usize) {
    let same = a
        .iter()
        .zip(b)
        .filter(|(x, y)| x.success == y.success)
        .count();
    (same, a.len())
}

fn rest_study(design: &Design) {
    let none = |_: &World, _: &attempt::Data<'_>| {};
    let (at_rest, rest_s) = run_sample(design, false, &|_, _| {}, &none);
    let full_duration = |p: &mut Protocol, _: &mut World| {
        if let Completion::Common { rest, .. } = &mut p.completion {
            *rest = None;
        }
    };
    let (full, full_s) = run_sample(design, false, &full_duration, &none);
    let (same, n) = agreement(&at_rest, &full);
    let steps = |e: &[Episode]| e.iter().map(|e| e.steps).sum::<u64>() as f64 / e.len() as f64;
    let rate = |e: &[Episode]| e.iter().filter(|e| e.success).count() as f64 / e.len() as f64;
    let rested = at_rest
        .iter()
        .filter(|e| e.completion_end == attempt::CompletionEnd::Rest)
        .count();
    println!("| completion | success rate | label agreement | steps per attempt | seconds |");
    println!("|---|---|---|---|---|");
    println!(
        "| full grasp_duration | {:.4} | 1 | {:.0} | {full_s:.1} |",
        rate(&full),
        steps(&full)
    );
    println!(
        "| ends at rest | {:.4} | {:.4} ({same} of {n}) | {:.0} | {rest_s:.1} |",
        rate(&at_rest),
        same as f64 / n as f64,
        steps(&at_rest)
    );
    println!(
        "\n{rested} of {n} completions ended at rest; mean completion {:.2} s",
        at_rest.iter().map(|e| e.completion_time).sum::<f64>() / n as f64
    );
    for (a, b) in at_rest.iter().zip(&full) {
        if a.success != b.success {
            let k = a.plan.key;
            println!(
                "- differs: {} {} {} #{} (at rest {}, full {}), completion {:.2} s",
                k.shape, k.size, k.orientation, k.attempt, a.success, b.success, a.completion_time
            );
        }
    }
}

fn solver_study(design: &Design) {
    let none = |_: &World, _: &attempt::Data<'_>| {};
    let (base, base_s) = run_sample(design, false, &|_, _| {}, &none);
    let steps: u64 = base.iter().map(|e| e.steps).sum();
    println!("| setting | label agreement with the current | steps/s (one run, 2 threads) |");
    println!("|---|---|---|");
    println!("| current | 1 | {:.0} |", steps as f64 / base_s);
    type Adjust = Box<dyn Fn(&mut mjOption) + Sync>;
    let variants: Vec<(&str, Adjust)> = vec![
        ("tolerance 1e-6", Box::new(|o| o.tolerance = 1e-6)),
        ("iterations 20", Box::new(|o| o.iterations = 20)),
        ("ls_iterations 10", Box::new(|o| o.ls_iterations = 10)),
        (
            "elliptic cone",
            Box::new(|o| o.cone = mjtCone::mjCONE_ELLIPTIC as i32),
        ),
    ];
    for (name, adjust) in &variants {
        let apply = |_: &mut Protocol, world: &mut World| {
            for model in [&mut world.model, &mut world.sensing_model] {
                // SAFETY: only solver options change; the model's sizes stay as compiled.
                adjust(unsafe { &mut model.ffi_mut().opt });
            }
        };
        let (runs, s) = run_sample(design, false, &apply, &none);
        let (same, n) = agreement(&base, &runs);
        let steps: u64 = runs.iter().map(|e| e.steps).sum();
        println!(
            "| {name} | {:.4} ({same} of {n}) | {:.0} |",
            same as f64 / n as f64,
            steps as f64 / s
        );
    }
}

fn pairs_study(design: &Design) {
    let none = |_: &World, _: &attempt::Data<'_>| {};
    let (every, every_s) = run_sample(design, true, &|_, _| {}, &none);
    let (excluded, excluded_s) = run_sample(design, false, &|_, _| {}, &none);
    let (same, n) = agreement(&every, &excluded);
    let rate = |e: &[Episode], s: f64| e.iter().map(|e| e.steps).sum::<u64>() as f64 / s;
    println!("| hand self-collision | label agreement | steps/s (one run, 2 threads) |");
    println!("|---|---|---|");
    println!("| every pair | 1 | {:.0} |", rate(&every, every_s));
    println!(
        "| pairs that touched only | {:.4} ({same} of {n}) | {:.0} |",
        same as f64 / n as f64,
        rate(&excluded, excluded_s)
    );
}

/// Rebuilds each recorded saved state of `path` that counts a finger contact (the hand mounted
/// where the attempt had it, the stored positions, `mj_forward`) and sorts its finger–object
/// contacts by distance.
fn touching_study(path: &str, timestep: f64) {
    use graspx::engine::Table;
    use graspx::engine::parquet_io::read_parquet;
    use graspx::simulate::design::{NQ, NV};
    use graspx::simulate::table::read_stored_states;
    use graspx::vocabulary::{Shape, Size};
    let batch = read_parquet(std::path::Path::new(path)).expect("a readable episodes.parquet");
    let table = Table::new(path, &batch);
    let states = read_stored_states(&table, NQ, NV).expect("saved states");
    let recorded = table.bools("recorded").unwrap().values().unwrap();
    let success = table.bools("success").unwrap().values().unwrap();
    let contacts = table
        .u32s("closed.finger_contacts")
        .unwrap()
        .values()
        .unwrap();
    let shapes = table.strings("shape").unwrap().values().unwrap();
    let sizes = table.strings("size").unwrap().values().unwrap();
    let orientations = table.strings("orientation").unwrap().values().unwrap();
    let rows: Vec<usize> = (0..batch.num_rows())
        .filter(|&r| recorded[r] && contacts[r] > 0)
        .collect();
    let total = (0..batch.num_rows()).filter(|&r| recorded[r]).count();
    // (row, finger contacts found again, any at distance <= 0, smallest distance)
    let found: Vec<(usize, u32, bool, f64)> = rows
        .par_chunks(256)
        .flat_map_iter(|chunk| {
            let mut worlds: BTreeMap<(String, String), World> = BTreeMap::new();
            chunk
                .iter()
                .map(|&row| {
                    let key = (shapes[row].to_owned(), sizes[row].to_owned());
                    let world = worlds.entry(key).or_insert_with(|| {
                        let shape: Shape = shapes[row].parse().unwrap();
                        let size: Size = sizes[row].parse().unwrap();
                        World::new(shape, size, timestep).expect("the scene compiles")
                    });
                    attempt::mount_stored_hand(world, &states[row]);
                    let data = attempt::stored_state_data(world, &states[row]);
                    let mut count = 0;
                    let mut smallest = f64::INFINITY;
                    for contact in attempt::finger_object_contacts(world, &data) {
                        count += 1;
                        smallest = smallest.min(contact.dist);
                    }
                    (row, count, smallest <= 0.0, smallest)
                })
                .collect::<Vec<_>>()
        })
        .collect();
    let same = found.iter().filter(|f| f.1 == contacts[f.0]).count();
    let mut distances: Vec<f64> = found.iter().map(|f| f.3).collect();
    distances.sort_by(f64::total_cmp);
    let at = |q: f64| distances[((distances.len() - 1) as f64 * q) as usize] * 1000.0;
    println!(
        "smallest finger–object contact distance per row (mm): min {:.3}, median {:.3}, max {:.3}",
        at(0.0),
        at(0.5),
        at(1.0)
    );
    let touching = |pick: &dyn Fn(usize) -> bool| {
        let all = found.iter().filter(|f| pick(f.0)).count();
        let inside = found.iter().filter(|f| pick(f.0) && f.2).count();
        (all, inside)
    };
    println!(
        "{} of {total} recorded saved states count a finger contact; rebuilt, {same} of them give \
         the stored count again",
        rows.len()
    );
    println!(
        "\n| rows | finger contact counted | of which at distance ≤ 0 | share of all recorded, counted → ≤ 0 |"
    );
    println!("|---|---|---|---|");
    type RowFilter<'a> = Box<dyn Fn(usize) -> bool + 'a>;
    let groups: Vec<(String, RowFilter<'_>)> = vec![
        ("all".to_owned(), Box::new(|_| true)),
        ("failures".to_owned(), Box::new(|r| !success[r])),
        ("successes".to_owned(), Box::new(|r| success[r])),
        (
            "normal".to_owned(),
            Box::new(|r| orientations[r] == "normal"),
        ),
        (
            "top_down".to_owned(),
            Box::new(|r| orientations[r] == "top_down"),
        ),
        (
            "rotated".to_owned(),
            Box::new(|r| orientations[r] == "rotated"),
        ),
    ];
    for (name, pick) in &groups {
        let (all, inside) = touching(pick.as_ref());
        let of = (0..batch.num_rows())
            .filter(|&r| recorded[r] && pick(r))
            .count();
        println!(
            "| {name} | {all} | {inside} | {:.2} % → {:.2} % |",
            100.0 * all as f64 / of.max(1) as f64,
            100.0 * inside as f64 / of.max(1) as f64
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let study = args.first().map(String::as_str).unwrap_or("contacts");
    let per_config = args
        .iter()
        .position(|a| a == "--per-config")
        .and_then(|i| args.get(i + 1))
        .map(|v| v.parse().expect("--per-config takes a number"))
        .unwrap_or(28);
    let design = sample_design(per_config);
    if study == "touching" {
        let path = args.get(1).map(String::as_str);
        touching_study(
            path.unwrap_or("results/paper/episodes.parquet"),
            design.timestep,
        );
        return;
    }
    match study {
        "contacts" => contacts_study(&design),
        "rest" => rest_study(&design),
        "solver" => solver_study(&design),
        "pairs" => pairs_study(&design),
        other => {
            eprintln!("unknown study {other:?}: contacts, rest, solver, pairs or touching");
            std::process::exit(2);
        }
    }
}
