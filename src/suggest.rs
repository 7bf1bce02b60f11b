//! "Did you mean": the closest of a list of names to one that is not in it, for every message
//! about an unknown name (vocabulary names, manifest keys, table columns).
//!
//! It sits at the crate's root, below the vocabulary and the engine, so that both can use it.

/// The candidate most likely meant by `found`, if any is close enough to suggest.
///
/// Close means a small edit distance (one edit per three characters, at least one) or a high
/// Jaro–Winkler similarity (which favours shared prefixes, e.g. `attempts` for
/// `attempts_per_configuration`). Comparison ignores ASCII case, since `Box` for `box` is a
/// typo worth pointing out.
pub fn did_you_mean<'a>(
    found: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    const MIN_SIMILARITY: f64 = 0.85;
    let found = found.to_ascii_lowercase();
    candidates
        .into_iter()
        .filter_map(|candidate| {
            let lowered = candidate.to_ascii_lowercase();
            let edits = strsim::osa_distance(&found, &lowered);
            let similarity = strsim::jaro_winkler(&found, &lowered);
            let max_edits = (lowered.chars().count() / 3).max(1);
            (edits <= max_edits || similarity >= MIN_SIMILARITY)
                .then_some((candidate, edits, similarity))
        })
        .min_by(|a, b| a.1.cmp(&b.1).then(b.2.total_cmp(&a.2)))
        .map(|(candidate, _, _)| candidate)
}
