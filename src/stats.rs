//! Mean ± standard deviation over repeats: the one summary statistic of every table and error
//! bar in the report, and of the selection search's repeated AUCs.

use serde::Serialize;

/// Mean and sample standard deviation (n − 1 in the denominator; 0 for a single value) of
/// `n` values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeanSd {
    pub mean: f64,
    pub sd: f64,
    pub n: usize,
}

impl MeanSd {
    /// The summary of `values`; `None` when there are none.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<MeanSd> {
        let values: Vec<f64> = values.into_iter().collect();
        let n = values.len();
        if n == 0 {
            return None;
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let sd = if n > 1 {
            let squares: f64 = values.iter().map(|v| (v - mean).powi(2)).sum();
            (squares / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        Some(MeanSd { mean, sd, n })
    }

    /// Both numbers multiplied by `factor` (e.g. 100 for a fraction shown in %).
    pub fn scaled(self, factor: f64) -> MeanSd {
        MeanSd {
            mean: self.mean * factor,
            sd: self.sd * factor,
            n: self.n,
        }
    }
}

/// The 95 % Wilson score interval of a proportion `p` observed over `n` trials: where the
/// true rate lies, given only `n` trials (e.g. an accuracy on 80 real grasps). Wilson rather
/// than the normal approximation, which leaves [0, 1] near the ends and is too narrow there.
pub fn wilson_95(p: f64, n: usize) -> (f64, f64) {
    const Z: f64 = 1.959_963_984_540_054;
    if n == 0 {
        return (0.0, 1.0);
    }
    let n = n as f64;
    let z2 = Z * Z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_interval_of_known_proportions() {
        // 48 of 80: R's prop.test(48, 80, correct = FALSE)$conf.int = 0.4905 – 0.7004.
        let (low, high) = wilson_95(0.6, 80);
        assert!(
            (low - 0.4905).abs() < 1e-4 && (high - 0.7004).abs() < 1e-4,
            "{low} {high}"
        );
        let (low, high) = wilson_95(1.0, 10);
        assert!(
            high <= 1.0 && high > 0.9999 && (low - 0.7225).abs() < 1e-4,
            "{low}"
        );
    }

    #[test]
    fn sample_standard_deviation_of_known_values() {
        let summary = MeanSd::of([2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).unwrap();
        assert_eq!(summary.mean, 5.0);
        assert!((summary.sd - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert_eq!(summary.n, 8);
    }

    #[test]
    fn single_value_has_zero_spread_and_empty_has_none() {
        assert_eq!(MeanSd::of([0.5]).unwrap().sd, 0.0);
        assert_eq!(MeanSd::of(Vec::<f64>::new()), None);
        assert_eq!(MeanSd::of([0.25, 0.75]).unwrap().scaled(100.0).mean, 50.0);
    }
}
