//! The grasp-success classifier as the rest of graspx sees it: the one mapping from the
//! manifest's `[classifier]` section to forest parameters, a trained forest bundled with its
//! feature columns and label (saved and loaded as JSON), and the table reader that feeds it.

mod error;
mod model;
mod params;
mod table;

pub use error::ClassifierError;
pub use model::TrainedClassifier;
pub use params::forest_params;
pub use table::FeatureTable;
pub(crate) use table::{as_floats, finite, label_values, number, read_batch};
