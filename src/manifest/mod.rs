//! The experiment manifest: the TOML file a researcher edits to say what `graspx run` does.
//!
//! [`Manifest::load`] parses and validates a manifest in one step. Every section except
//! `[experiment]` (which must give `name`) has defaults reproducing the paper, so a manifest
//! only states what differs. Problems come back as a [`ManifestError`] naming the file, line,
//! column and key, what was found and what is allowed, with a did-you-mean for near-miss names.
//!
//! The types serialise canonically — defaults filled in, sets sorted into the vocabulary's
//! order — because each stage's cache key is a hash of its section's JSON serialisation: two
//! manifests that mean the same thing must hash the same.

mod checks;
mod classifier;
mod consistency;
mod diagnose;
mod error;
mod evaluate;
mod experiment;
mod extract;
mod noise;
mod origin;
mod schema;
mod select;
mod simulate;

use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use toml::de::DeTable;

pub use classifier::{ClassWeight, ClassifierSection, Criterion, MaxFeatures};
pub use error::{Diagnostic, ErrorKind, ManifestError};
pub use evaluate::{DEFAULT_EVALUATE_FEATURE_SET, EvaluateSection, PlotFormat};
pub use experiment::ExperimentSection;
pub use extract::{ExtractSection, Moment};
pub use noise::{NoiseMode, NoiseSection};
pub use origin::{ManifestOrigin, PROJECT_MARKER, project_root};
pub use schema::json_schema;
pub use select::{CandidateScoring, SelectRun, SelectSection, SetRole};
pub use simulate::{
    CompletionMode, ObjectOffsetSection, PAPER_TILT_NOISE_CLIP, PAPER_TILT_NOISE_SIGMA,
    ReplaySection, SimulateSection,
};

use crate::vocabulary::Configuration;
use diagnose::Source;

/// A graspx experiment manifest (one TOML file). Only `experiment.name` is required.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Name, seed and output directory of the experiment.
    pub experiment: ExperimentSection,
    /// Which configurations to simulate and how each grasp attempt runs.
    #[serde(default)]
    pub simulate: SimulateSection,
    /// Which metric groups to extract, and when.
    #[serde(default)]
    pub extract: ExtractSection,
    /// Feature-group selection by AUC.
    #[serde(default)]
    pub select: SelectSection,
    /// Noise-robustness experiment.
    #[serde(default)]
    pub noise: NoiseSection,
    /// Random-forest settings.
    #[serde(default)]
    pub classifier: ClassifierSection,
    /// Reports, plots and the optional external dataset.
    #[serde(default)]
    pub evaluate: EvaluateSection,
    /// Where the manifest was read from (its text and project root); not part of its meaning.
    #[serde(skip)]
    #[schemars(skip)]
    pub origin: ManifestOrigin,
}

impl Manifest {
    /// Reads and validates the manifest at `path` (labelled in messages as the path given); its
    /// relative paths resolve against its project root ([`project_root`]).
    pub fn load(path: &Path) -> Result<Manifest, ManifestError> {
        let label = path.display().to_string();
        let unreadable = |message: String| {
            ManifestError::new(Diagnostic {
                kind: ErrorKind::Unreadable,
                file: label.clone(),
                line: 0,
                column: 0,
                key: String::new(),
                message,
                found: None,
                allowed: None,
                suggestion: None,
            })
        };
        // Only a regular file of bounded size: `/dev/zero` or a FIFO would never end.
        let bytes = crate::bounded_read::read_regular(
            path,
            "the manifest",
            crate::bounded_read::MANIFEST_LIMIT,
        )
        .map_err(|error| unreadable(error.to_string()))?;
        let text = String::from_utf8(bytes).map_err(|error| {
            unreadable(format!(
                "the manifest is not UTF-8 text (byte {}); give a TOML file",
                error.utf8_error().valid_up_to()
            ))
        })?;
        let mut manifest = Manifest::from_str(&text, &label)?;
        manifest.origin.root = project_root(path).unwrap_or_default();
        Ok(manifest)
    }

    /// Parses and validates manifest `text`; `file_label` names it in messages.
    pub fn from_str(text: &str, file_label: &str) -> Result<Manifest, ManifestError> {
        let source = Source {
            label: file_label,
            text,
        };
        let root = DeTable::parse(text).map_err(|error| diagnose::syntax_error(source, &error))?;
        let mut manifest = Manifest::deserialize(toml::de::Deserializer::from(root.clone()))
            .map_err(|error| diagnose::deserialize_error(source, &root, &error))?;
        manifest
            .experiment
            .output
            .get_or_insert_with(|| ExperimentSection::default_output(&manifest.experiment.name));
        consistency::check(&manifest).map_err(|problem| problem.locate(source, &root))?;
        manifest.origin = ManifestOrigin {
            label: file_label.to_owned(),
            text: text.to_owned(),
            root: PathBuf::new(),
        };
        Ok(manifest)
    }

    /// The output directory (`experiment.output`, default `results/<name>`), resolved against
    /// the project root.
    pub fn output_dir(&self) -> PathBuf {
        self.resolve(
            self.experiment
                .output
                .as_deref()
                .unwrap_or(&ExperimentSection::default_output(&self.experiment.name)),
        )
    }

    /// A path the manifest gives, resolved against its project root (an absolute path stays
    /// as it is; without a root, relative to the current directory).
    pub fn resolve(&self, path: &Path) -> PathBuf {
        self.origin.root.join(path)
    }

    /// Number of grasp attempts the simulate stage runs (135 000 for the paper's design).
    pub fn total_attempts(&self) -> u64 {
        self.configurations().count() as u64 * self.simulate.attempts_per_configuration
    }

    /// The configurations to simulate, shape-major: for each shape (canonical order), each
    /// size, each orientation — e.g. box/large/normal, box/large/top_down, box/large/rotated,
    /// box/medium/normal, …
    pub fn configurations(&self) -> impl Iterator<Item = Configuration> + '_ {
        Manifest::configurations_of(&self.simulate)
    }

    /// The configurations a `[simulate]` section declares, in the order of [`Self::configurations`].
    pub fn configurations_of(
        simulate: &SimulateSection,
    ) -> impl Iterator<Item = Configuration> + '_ {
        simulate.shapes.iter().flat_map(move |&shape| {
            simulate.sizes.iter().flat_map(move |&size| {
                simulate
                    .orientations
                    .iter()
                    .map(move |&orientation| Configuration {
                        shape,
                        size,
                        orientation,
                    })
            })
        })
    }

    /// The canonical TOML text of this manifest (every default written out).
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string(self)
    }
}
