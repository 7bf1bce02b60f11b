//! How often the bowls are lifted: 20 attempts (or the first argument) per bowl, size and
//! orientation with the paper's draws and protocol, printing the success count, the open hand's
//! start above the rim and the highest the bowl's centre rose. The numbers of
//! models/jaco2_3f/README.md's "Bowls" section; run with
//! `cargo run --release --example bowl_lift -- 20 top_down normal rotated`. With
//! `BOWL_LIFT_END=<m>` the failed lift ends at that wrist height instead of the protocol's.

use graspx::manifest::Manifest;
use graspx::simulate::stage::SimulateStage;
use graspx::vocabulary::{Orientation, Shape, Size};
use rayon::prelude::*;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let attempts: u64 = args.next().map(|a| a.parse()).transpose()?.unwrap_or(20);
    let orientations: Vec<Orientation> = args
        .map(|name| {
            Orientation::ALL
                .into_iter()
                .find(|o| o.name() == name)
                .ok_or_else(|| anyhow::anyhow!("no orientation {name}"))
        })
        .collect::<Result<_, _>>()?;
    let manifest = Manifest::from_str("[experiment]\nname = \"bowl_lift\"\n", "bowl_lift.toml")?;
    let mut design = SimulateStage::new(&manifest).design();
    if let Ok(end) = std::env::var("BOWL_LIFT_END") {
        design.protocol.lift_end_height = end.parse()?;
    }
    let configs: Vec<(Shape, Size, Orientation)> = [Shape::RoundedBowl, Shape::RectangularBowl]
        .into_iter()
        .flat_map(|shape| Size::ALL.into_iter().map(move |size| (shape, size)))
        .flat_map(|(shape, size)| orientations.iter().map(move |&o| (shape, size, o)))
        .collect();
    let rows: Vec<_> = configs
        .par_iter()
        .map(|&config| design.simulate_range(config, 0..attempts, &|| {}))
        .collect::<Result<_, _>>()?;
    println!(
        "| bowl | size | orientation | lifted | palm start above rim, median (m) | peak centre height, median / max (m) |"
    );
    println!("|---|---|---|---|---|---|");
    for (&(shape, size, orientation), rows) in configs.iter().zip(&rows) {
        let lifted = rows.iter().filter(|r| r.episode.success).count();
        let rim = rows[0].object_size[2];
        let median = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let above = median(
            rows.iter()
                .map(|r| r.episode.start_palm_pos[2] - rim)
                .collect(),
        );
        let peaks: Vec<f64> = rows.iter().map(|r| r.episode.object_peak_height).collect();
        let max = peaks.iter().cloned().fold(f64::MIN, f64::max);
        println!(
            "| {} | {} | {} | {lifted} / {} | {above:.3} | {:.3} / {max:.3} |",
            shape.name(),
            size.name(),
            orientation.name(),
            rows.len(),
            median(peaks)
        );
    }
    Ok(())
}
