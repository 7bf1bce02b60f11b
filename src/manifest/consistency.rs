//! Rules that span several keys, checked once the manifest has been deserialised (a single
//! value's own limits are checked while deserialising, see `checks`).

use toml::Spanned;
use toml::de::DeTable;

use super::diagnose::{self, KeyPath, Source};
use super::evaluate::DEFAULT_EVALUATE_FEATURE_SET;
use super::{Manifest, ManifestError};
use crate::manifest::select::SelectRun;
use crate::suggest::did_you_mean;
use crate::vocabulary::features::FeatureItem;
use crate::vocabulary::hand::{SLIDE_CTRL_LIMIT, SLIDE_RANGES};
use crate::vocabulary::registry::MetricGroup;

/// A broken rule, before it is located in the file.
pub(crate) struct Inconsistency {
    path: KeyPath,
    /// Other keys of the rule, pointed at instead when the file writes them and not `path`.
    also: Vec<KeyPath>,
    message: String,
    allowed: String,
    suggestion: Option<String>,
}

impl Inconsistency {
    fn new(path: KeyPath, message: String, allowed: String) -> Inconsistency {
        Inconsistency {
            path,
            also: Vec::new(),
            message,
            allowed,
            suggestion: None,
        }
    }

    pub(crate) fn locate(self, source: Source<'_>, root: &Spanned<DeTable<'_>>) -> ManifestError {
        let path = std::iter::once(&self.path)
            .chain(&self.also)
            .find(|path| diagnose::is_written(root, path))
            .unwrap_or(&self.path);
        diagnose::consistency_error(
            source,
            root,
            path,
            self.message,
            self.allowed,
            self.suggestion,
        )
    }
}

pub(crate) fn check(manifest: &Manifest) -> Result<(), Inconsistency> {
    feature_sets_are_extracted(manifest)?;
    noise_step_fits(manifest)?;
    rangefinder_free_run_has_groups(manifest)?;
    lift_reaches_success_height(manifest)?;
    balance_caps_leave_room_for_the_target(manifest)?;
    evaluate_feature_sets_exist(manifest)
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
            return Err(Inconsistency::new(
                KeyPath::keys(&["noise", "feature_sets", name]),
                format!("feature set \"{name}\" uses {what}, which is not extracted"),
                format!("groups listed in extract.groups: {}", names(extracted)),
            ));
        }
    }
    Ok(())
}

/// A step above a non-zero `max_level` would test only the clean level — almost surely a typo.
fn noise_step_fits(manifest: &Manifest) -> Result<(), Inconsistency> {
    let noise = &manifest.noise;
    if noise.max_level > 0.0 && noise.step > noise.max_level {
        return Err(Inconsistency::new(
            KeyPath::keys(&["noise", "step"]),
            "step larger than max_level".to_owned(),
            format!("a step in (0, {}] (noise.max_level)", noise.max_level),
        ));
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
        return Err(Inconsistency::new(
            KeyPath::keys(&["select", "runs"]),
            "the \"without_rangefinders\" run would have no groups".to_owned(),
            "runs = [\"all_groups\"], or extract.groups with a group outside select.rangefinder_groups"
                .to_owned(),
        ));
    }
    Ok(())
}

/// The hand must be able to raise the object by `success_height`, or every attempt fails: it
/// rises at `lift_speed` (at most the slide actuator's limit) for `lift_duration`, and no
/// further than the vertical slide's range above its start (the slide starts at 0).
fn lift_reaches_success_height(manifest: &Manifest) -> Result<(), Inconsistency> {
    let simulate = &manifest.simulate;
    let speed = simulate.lift_speed.min(SLIDE_CTRL_LIMIT);
    let travel = SLIDE_RANGES[2][1];
    let reach = (speed * simulate.lift_duration).min(travel);
    if simulate.success_height <= reach {
        return Ok(());
    }
    let limit = if simulate.lift_speed > SLIDE_CTRL_LIMIT {
        format!(
            "lift_speed {} m/s is capped at the slide actuator's limit of {SLIDE_CTRL_LIMIT} m/s",
            simulate.lift_speed
        )
    } else {
        format!("lift_speed {} m/s", simulate.lift_speed)
    };
    Err(Inconsistency {
        also: vec![
            KeyPath::keys(&["simulate", "lift_duration"]),
            KeyPath::keys(&["simulate", "lift_speed"]),
        ],
        ..Inconsistency::new(
            KeyPath::keys(&["simulate", "success_height"]),
            format!(
                "the hand can lift the object at most {reach:.3} m ({limit} × lift_duration {} s, \
                 and the hand's vertical slide travels {travel} m), less than success_height {} m, \
                 so every attempt would fail",
                simulate.lift_duration, simulate.success_height
            ),
            format!(
                "success_height ≤ {reach:.3} m, or a lift_speed × lift_duration of at least \
                 success_height (lift_speed ≤ {SLIDE_CTRL_LIMIT} m/s; at most {travel} m of travel)"
            ),
        )
    })
}

/// With both classes capped, the caps must cover a file's target rows, or no file could ever
/// reach it and every file would run to its attempt limit.
fn balance_caps_leave_room_for_the_target(manifest: &Manifest) -> Result<(), Inconsistency> {
    let balance = &manifest.simulate.balance;
    let room = balance.failure_fraction + balance.success_fraction;
    if !balance.enabled || room >= 1.0 {
        return Ok(());
    }
    // The success cap is below 1 only where the file writes it, so the error points there.
    Err(Inconsistency::new(
        KeyPath::keys(&["simulate", "balance", "success_fraction"]),
        format!(
            "success_fraction {} + failure_fraction {} = {room:.3} < 1: a file could record at \
             most that share of its target, so every file would run to its attempt limit",
            balance.success_fraction, balance.failure_fraction
        ),
        format!(
            "success_fraction ≥ {:.3} (1 − failure_fraction)",
            1.0 - balance.failure_fraction
        ),
    ))
}

/// `[evaluate]`'s feature-set names must be sets this experiment makes: the select stage's
/// `<run>.<role>` for its runs, or (for the external dataset) a `[noise.feature_sets]` name.
/// The default name may name a run that is not selected: evaluate then uses the first forward
/// set and says so in the report.
fn evaluate_feature_sets_exist(manifest: &Manifest) -> Result<(), Inconsistency> {
    let evaluate = &manifest.evaluate;
    let selected = manifest.select.feature_set_names();
    let noise_sets: Vec<&str> = manifest
        .noise
        .feature_sets
        .keys()
        .map(String::as_str)
        .collect();
    let keys = [
        (
            "reference_feature_set",
            &evaluate.reference_feature_set,
            false,
        ),
        ("external_feature_set", &evaluate.external_feature_set, true),
    ];
    for (key, name, noise_sets_too) in keys {
        let known = selected.contains(name)
            || (noise_sets_too && noise_sets.contains(&name.as_str()))
            || name == DEFAULT_EVALUATE_FEATURE_SET;
        if known {
            continue;
        }
        let mut candidates: Vec<&str> = selected.iter().map(String::as_str).collect();
        let mut allowed = format!(
            "a feature set of the select stage's runs (select.runs): {}",
            candidates.join(", ")
        );
        if noise_sets_too {
            candidates.extend(&noise_sets);
            allowed.push_str(&if noise_sets.is_empty() {
                "; or a name defined in [noise.feature_sets] (none are)".to_owned()
            } else {
                format!(
                    "; or one of [noise.feature_sets]: {}",
                    noise_sets.join(", ")
                )
            });
        }
        return Err(Inconsistency {
            suggestion: did_you_mean(name, candidates).map(str::to_owned),
            ..Inconsistency::new(
                KeyPath::keys(&["evaluate", key]),
                format!("feature set \"{name}\" is not made by this experiment"),
                allowed,
            )
        });
    }
    Ok(())
}
