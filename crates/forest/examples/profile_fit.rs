//! Fits one forest on a raw table, to profile the fit: `profile_fit X.f64 Y.u8 COLUMNS [TREES]`
//! (X little-endian f64, row-major; Y one byte per row). Prints the fit time and a checksum
//! of the predicted probabilities, so two builds can be compared for identical output.
use std::time::Instant;

use graspx_forest::{Fit, RandomForestParams};
use linfa::Dataset;
use ndarray::{Array1, Array2};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let bytes = std::fs::read(&args[1]).expect("X file");
    let labels: Vec<bool> = std::fs::read(&args[2]).expect("Y file").iter().map(|&b| b != 0).collect();
    let columns: usize = args[3].parse().expect("COLUMNS");
    let trees: usize = args.get(4).map_or(20, |t| t.parse().expect("TREES"));
    let values: Vec<f64> = bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect();
    let rows = values.len() / columns;
    let x = Array2::from_shape_vec((rows, columns), values).unwrap();
    let y = Array1::from(labels);
    let data = Dataset::new(x.clone(), y);
    let params = RandomForestParams::new().trees(trees).seed(std::env::var("SEED").map_or(0, |s| s.parse().unwrap())).threads(Some(1));
    let start = Instant::now();
    let forest = params.fit(&data).expect("fit");
    let seconds = start.elapsed().as_secs_f64();
    let p = forest.predict_proba(x.view());
    let checksum: f64 = p.iter().enumerate().map(|(i, v)| v * (1.0 + (i % 97) as f64)).sum();
    println!("fit {seconds:.3} s, checksum {checksum:.12}");
}
