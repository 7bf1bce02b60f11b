//! Rules that span several keys, checked once the manifest has been deserialised (a single
//! value's own limits are checked while deserialising, see `checks`).

use toml::Spanned;
use toml::de::DeTable;

use super::diagnose::{self, KeyPath, Source};
use super::{Manifest, ManifestError};
use crate::extract::features::FeatureItem;
use crate::extract::registry::MetricGroup;
use crate::manifest::select::SelectRun;

/// A broken rule, before it is located in the file.
pub(crate) struct Inconsistency {
    path: KeyPath,
    message: String,
    allowed: String,
}

impl Inconsistency {
    pub(crate) fn locate(self, source: Source<'_>, root: &Spanned<DeTable<'_>>) -> ManifestError {
        diagnose::consistency_error(source, root, &self.path, self.message, self.allowed)
    }
}

pub(crate) fn check(manifest: &Manifest) -> Result<(), Inconsistency> {
    feature_sets_are_extracted(manifest)?;
    noise_step_fits(manifest)?;
    rangefinder_free_run_has_groups(manifest)
}

fn names(groups: &[MetricGroup]) -> String {
    groups
        .iter()
        .map(|group| group.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// A noise feature set can only use groups (or columns of groups) the extract stage computes.
fn feature_sets_are_extracted(manifest: &Manifest) -> Result<(), Inconsistency> {
    let extracted = &manifest.extract.groups;
    for (name, items) in &manifest.noise.feature_sets {
        if let Some(missing) = items.iter().find(|item| !extracted.contains(&item.group())) {
            let what = match missing {
                FeatureItem::Group(_) => format!("group \"{missing}\""),
                FeatureItem::Column(_) => {
                    format!("column \"{missing}\" of group \"{}\"", missing.group())
                }
            };
            return Err(Inconsistency {
                path: KeyPath::keys(&["noise", "feature_sets", name]),
                message: format!("feature set \"{name}\" uses {what}, which is not extracted"),
                allowed: format!("groups listed in extract.groups: {}", names(extracted)),
            });
        }
    }
    Ok(())
}

/// A step above a non-zero `max_level` would test only the clean level — almost surely a typo.
fn noise_step_fits(manifest: &Manifest) -> Result<(), Inconsistency> {
    let noise = &manifest.noise;
    if noise.max_level > 0.0 && noise.step > noise.max_level {
        return Err(Inconsistency {
            path: KeyPath::keys(&["noise", "step"]),
            message: "step larger than max_level".to_owned(),
            allowed: format!("a step in (0, {}] (noise.max_level)", noise.max_level),
        });
    }
    Ok(())
}

/// The "without rangefinders" run needs some extracted group that is not a rangefinder group.
fn rangefinder_free_run_has_groups(manifest: &Manifest) -> Result<(), Inconsistency> {
    let select = &manifest.select;
    let runs_without = select.runs.contains(&SelectRun::WithoutRangefinders);
    let any_left = manifest
        .extract
        .groups
        .iter()
        .any(|group| !select.rangefinder_groups.contains(group));
    if runs_without && !any_left {
        return Err(Inconsistency {
            path: KeyPath::keys(&["select", "runs"]),
            message: "the \"without_rangefinders\" run would have no groups".to_owned(),
            allowed: "runs = [\"all_groups\"], or extract.groups with a group outside select.rangefinder_groups"
                .to_owned(),
        });
    }
    Ok(())
}
