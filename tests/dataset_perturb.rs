//! Equation 3: m' = m + U(-0.5, 0.5) v p, v the training range, clamped to the physical range.

use graspx::dataset::{Perturbation, column_spans};
use ndarray::{Array2, s};

fn matrix() -> Array2<f64> {
    // Column 0 spans [0, 1]; column 1 sits at its physical floor for half the rows.
    Array2::from_shape_fn((1000, 2), |(i, j)| match j {
        0 => i as f64 / 999.0,
        _ => {
            if i % 2 == 0 {
                0.0
            } else {
                0.4
            }
        }
    })
}

fn perturbed(level: f64) -> (Array2<f64>, Array2<f64>, Vec<f64>) {
    let clean = matrix();
    let training: Vec<usize> = (0..1000).collect();
    let spans = column_spans(clean.view(), &training);
    let mut noisy = clean.clone();
    Perturbation {
        level,
        spans: spans.clone(),
        bounds: vec![(-10.0, 10.0), (0.0, 0.45)],
    }
    .apply(noisy.view_mut(), &[11, 12]);
    (clean, noisy, spans)
}

#[test]
fn v_is_the_training_rows_range() {
    let clean = matrix();
    assert_eq!(
        column_spans(clean.view(), &(0..1000).collect::<Vec<_>>()),
        vec![1.0, 0.4]
    );
    // Only rows 0..=499 train: column 0 then spans 499/999.
    let spans = column_spans(clean.view(), &(0..500).collect::<Vec<_>>());
    assert!((spans[0] - 499.0 / 999.0).abs() < 1e-12);
}

#[test]
fn noise_is_bounded_by_half_of_v_times_p_and_fills_that_band() {
    let level = 0.2;
    let (clean, noisy, spans) = perturbed(level);
    let deviation = (&noisy - &clean).mapv(f64::abs);
    let column = deviation.slice(s![.., 0]);
    let bound = 0.5 * spans[0] * level;
    let largest = column.fold(0.0f64, |a, &b| a.max(b));
    assert!(largest <= bound + 1e-12, "{largest} > {bound}");
    assert!(
        largest > 0.9 * bound,
        "uniform draws reach near the bound: {largest}"
    );
    let mean: f64 = (&noisy - &clean).slice(s![.., 0]).mean().unwrap();
    assert!(mean.abs() < 0.1 * bound, "zero-mean noise, got mean {mean}");
}

#[test]
fn noisy_values_are_clamped_to_the_physical_range() {
    let (_, noisy, _) = perturbed(0.5);
    let column = noisy.slice(s![.., 1]);
    assert!(column.iter().all(|&v| (0.0..=0.45).contains(&v)));
    assert!(
        column.iter().any(|&v| v == 0.0),
        "draws below the floor clamp to it"
    );
    assert!(
        column.iter().any(|&v| v == 0.45),
        "draws above the ceiling clamp to it"
    );
}

#[test]
fn level_zero_is_the_identity_and_seeds_fix_the_draw() {
    let (clean, noisy, _) = perturbed(0.0);
    assert_eq!(clean, noisy);
    assert_eq!(perturbed(0.1).1, perturbed(0.1).1);
    assert_ne!(perturbed(0.1).1, clean);
}
