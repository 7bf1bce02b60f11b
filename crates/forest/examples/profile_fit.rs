//! Fits one forest on a raw table with one thread, to profile or time a fit outside the
//! benchmarks: `cargo run --release -p graspx-forest --example profile_fit -- X Y COLUMNS
//! [TREES]`, where X holds the records as little-endian f64, row-major, and Y one byte per
//! row (0 or 1). Prints the fit time and a checksum of the predicted probabilities on the
//! training rows, so two builds can be checked to grow identical forests; `SEED` sets the
//! forest's seed (default 0) and `NO_PREDICT` skips the checksum (for profilers).
use std::time::Instant;

use graspx_forest::{Fit, RandomForestParams};
use linfa::Dataset;
use ndarray::{Array1, Array2};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 4 {
        eprintln!("usage: profile_fit X.f64 Y.u8 COLUMNS [TREES]");
        std::process::exit(2);
    }
    let bytes = std::fs::read(&args[1]).expect("X file");
    let labels: Vec<bool> = std::fs::read(&args[2])
        .expect("Y file")
        .iter()
        .map(|&b| b != 0)
        .collect();
    let columns: usize = args[3].parse().expect("COLUMNS");
    let trees: usize = args.get(4).map_or(20, |t| t.parse().expect("TREES"));
    let seed: u64 = std::env::var("SEED").map_or(0, |s| s.parse().expect("SEED"));
    let values: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    let rows = values.len() / columns;
    let x = Array2::from_shape_vec((rows, columns), values).expect("X holds rows × COLUMNS");
    let data = Dataset::new(x.clone(), Array1::from(labels));
    let params = RandomForestParams::new()
        .trees(trees)
        .seed(seed)
        .threads(Some(1));
    let start = Instant::now();
    let forest = params.fit(&data).expect("fit");
    let seconds = start.elapsed().as_secs_f64();
    if std::env::var_os("NO_PREDICT").is_some() {
        println!("fit {seconds:.3} s, checksum skipped");
        return;
    }
    let p = forest.predict_proba(x.view());
    let checksum: f64 = p
        .iter()
        .enumerate()
        .map(|(i, v)| v * (1.0 + (i % 97) as f64))
        .sum();
    println!("fit {seconds:.3} s, checksum {checksum:.12}");
}
