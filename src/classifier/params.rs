//! The manifest → forest mapping: every place that trains a forest gets its parameters here,
//! so `[classifier]` means the same thing in select, noise and `graspx train`.

use crate::forest::{self, RandomForestParams};
use crate::manifest::{self, ClassifierSection};

/// Forest parameters for a `[classifier]` section and a seed (the caller keys the seed by
/// experiment seed and item, so forests do not depend on scheduling).
pub fn forest_params(section: &ClassifierSection, seed: u64) -> RandomForestParams {
    RandomForestParams::new()
        .trees(section.trees)
        .max_features(max_features(section.max_features))
        .criterion(criterion(section.criterion))
        .max_depth(section.max_depth)
        .min_samples_split(section.min_samples_split)
        .min_samples_leaf(section.min_samples_leaf)
        .class_weight(class_weight(section.class_weight))
        .threads(section.threads)
        .seed(seed)
}

fn max_features(rule: manifest::MaxFeatures) -> forest::MaxFeatures {
    match rule {
        manifest::MaxFeatures::Sqrt => forest::MaxFeatures::Sqrt,
        manifest::MaxFeatures::Log2 => forest::MaxFeatures::Log2,
        manifest::MaxFeatures::All => forest::MaxFeatures::All,
        manifest::MaxFeatures::Fraction(fraction) => forest::MaxFeatures::Fraction(fraction),
    }
}

fn criterion(rule: manifest::Criterion) -> forest::Criterion {
    match rule {
        manifest::Criterion::Gini => forest::Criterion::Gini,
        manifest::Criterion::Entropy => forest::Criterion::Entropy,
    }
}

fn class_weight(rule: manifest::ClassWeight) -> forest::ClassWeight {
    match rule {
        manifest::ClassWeight::Uniform => forest::ClassWeight::Uniform,
        manifest::ClassWeight::Balanced => forest::ClassWeight::Balanced,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_section_is_the_default_forest() {
        let params = forest_params(&ClassifierSection::default(), 42);
        assert_eq!(params, RandomForestParams::new().seed(42));
    }

    #[test]
    fn every_setting_is_carried_over() {
        let section = ClassifierSection {
            trees: 7,
            max_features: manifest::MaxFeatures::Fraction(0.25),
            criterion: manifest::Criterion::Entropy,
            max_depth: Some(5),
            min_samples_split: 4,
            min_samples_leaf: 3,
            class_weight: manifest::ClassWeight::Balanced,
            threads: Some(2),
        };
        let expected = RandomForestParams::new()
            .trees(7)
            .max_features(forest::MaxFeatures::Fraction(0.25))
            .criterion(forest::Criterion::Entropy)
            .max_depth(Some(5))
            .min_samples_split(4)
            .min_samples_leaf(3)
            .class_weight(forest::ClassWeight::Balanced)
            .threads(Some(2))
            .seed(9);
        let params = forest_params(&section, 9);
        assert_eq!(params, expected);
        // threads is not serialised, so compare it explicitly too.
        assert_eq!(format!("{params:?}"), format!("{expected:?}"));
    }
}
