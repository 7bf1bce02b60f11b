//! Feature importances summed over named groups of features (the paper ranks metric groups,
//! not single metrics).

use crate::error::ForestError;

/// Sums `importances` (one per feature) by `group_of_feature` (same length), returning each
/// group once, in order of first appearance.
pub fn sum_by_group<G: Clone + PartialEq>(
    importances: &[f64],
    group_of_feature: &[G],
) -> Result<Vec<(G, f64)>, ForestError> {
    if importances.len() != group_of_feature.len() {
        return Err(ForestError::LengthMismatch {
            what: "importances against feature groups",
            left: importances.len(),
            right: group_of_feature.len(),
        });
    }
    let mut sums: Vec<(G, f64)> = Vec::new();
    for (importance, group) in importances.iter().zip(group_of_feature) {
        match sums.iter_mut().find(|(g, _)| g == group) {
            Some((_, sum)) => *sum += importance,
            None => sums.push((group.clone(), *importance)),
        }
    }
    Ok(sums)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_sum_in_first_appearance_order() {
        let sums = sum_by_group(&[0.1, 0.2, 0.3, 0.4], &["b", "a", "b", "c"]).unwrap();
        assert_eq!(sums.len(), 3);
        assert_eq!(sums[0].0, "b");
        assert!((sums[0].1 - 0.4).abs() < 1e-12);
        assert_eq!(sums[1], ("a", 0.2));
        assert_eq!(sums[2], ("c", 0.4));
        assert!(sum_by_group(&[0.1], &["a", "b"]).is_err());
    }
}
