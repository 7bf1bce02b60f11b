use graspx::simulate::{attempt::*, plan::*, world::World};
use graspx::vocabulary::*;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: u64 = a[1].parse().unwrap();
    let sizes: Vec<Size> = if a.len() > 2 { Size::ALL.into_iter().filter(|s| s.name() == a[2]).collect() } else { Size::ALL.to_vec() };
    let t0 = std::time::Instant::now();
    let mut steps = 0u64; let mut tot = 0; let mut succ = 0;
    for shape in Shape::ALL { for &size in &sizes {
        let mut world = World::new(shape, size, 0.002).unwrap();
        for o in Orientation::ALL {
            let s = size.scale();
            let ranges = PlanRanges { tilt_sigma: 0.0873, tilt_clip: 0.1745, offset_half: [0.03*s, 0.03*s, 0.0], closing_speed: [0.3, 0.8], random_motion_speed: 0.8, random_motion_fraction: 0.2 };
            let protocol = Protocol { close_duration: 1.0, lift_speed: 0.2, lift_duration: 1.5, success_height: 0.195, near_contact_distance: 0.05, max_depth_offset: 0.03*s };
            let mut k = 0; let mut uns = 0; let mut near = 0;
            for i in 0..n { let plan = AttemptPlan::draw(1, i, &ranges); let e = run_attempt(&mut world, o, &plan, &protocol); steps += e.steps; if e.success { k += 1 } if e.unstable { uns += 1 } if e.near_found { near += 1 } }
            tot += n; succ += k;
            println!("{:18} {:7} {:9} success {:.2} unstable {} near {}", shape.name(), size.name(), o.name(), k as f64 / n as f64, uns, near);
        }
    }}
    let dt = t0.elapsed().as_secs_f64();
    println!("overall {:.3}  {} attempts {:.1}s  {:.0} steps/s", succ as f64 / tot as f64, tot, dt, steps as f64 / dt);
}
