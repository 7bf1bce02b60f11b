//! The committed paper run against the prose that quotes it: every number of the run that
//! README.md quotes (between `<!-- quote {{…}} -->` markers) must be the one in
//! `results/paper/summary.json` and `results/paper/tables/*.csv`, and every relative link of
//! README.md and `results/paper/report.md` must point at a committed file. (The report's own
//! discussion is filled by the evaluate stage, which fails on a number the run lacks.)
//!
//! `GRASPX_UPDATE_README=1 cargo test --test report_quotes` rewrites the README's quoted
//! numbers from the committed run instead of failing.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use graspx::evaluate::quote::Sources;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn readme_quotes_the_committed_paper_run() {
    let sources = Sources::read(&root().join("results/paper")).unwrap();
    let path = root().join("README.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let (fresh, stale) = match sources.requote("README.md", &text) {
        Ok(checked) => checked,
        Err(errors) => panic!(
            "README.md quotes what results/paper does not hold:\n{errors}\n  help: re-run experiments/paper.toml, or fix the quote"
        ),
    };
    if std::env::var_os("GRASPX_UPDATE_README").is_some() {
        std::fs::write(&path, fresh).unwrap();
        return;
    }
    let lines: Vec<String> = stale
        .iter()
        .map(|s| {
            format!(
                "README.md:{}: {{{{{}}}}} quotes {:?}, the run has {:?}",
                s.line, s.placeholder, s.quoted, s.run
            )
        })
        .collect();
    assert!(
        lines.is_empty(),
        "stale numbers in README.md:\n{}\n  help: GRASPX_UPDATE_README=1 cargo test --test report_quotes",
        lines.join("\n")
    );
    assert!(
        text.contains("<!-- quote {{summary:simulated.simulated|int}} -->"),
        "the README's count of simulated attempts is quoted"
    );
}

/// The repository's committed files, or None outside a git checkout.
fn committed() -> Option<BTreeSet<String>> {
    let output = std::process::Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(root())
        .output()
        .ok()?;
    output.status.success().then(|| {
        String::from_utf8_lossy(&output.stdout)
            .split('\0')
            .filter(|f| !f.is_empty())
            .map(str::to_owned)
            .collect()
    })
}

/// The targets of the Markdown links `[…](target)` and images `![…](target)` in `text`.
fn link_targets(text: &str) -> Vec<&str> {
    let mut targets = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find("](") {
        let after = &rest[at + 2..];
        let end = after.find([')', ' ', '\n']).unwrap_or(after.len());
        targets.push(&after[..end]);
        rest = &after[end..];
    }
    targets
}

/// `path` with `.` and `..` resolved, as git names files.
fn normalise(path: &Path) -> String {
    let mut parts: Vec<String> = Vec::new();
    for part in path.components() {
        match part {
            std::path::Component::ParentDir => {
                parts.pop();
            }
            std::path::Component::Normal(p) => parts.push(p.to_string_lossy().into_owned()),
            _ => {}
        }
    }
    parts.join("/")
}

#[test]
fn relative_links_point_at_committed_files() {
    let files = committed();
    let mut broken = Vec::new();
    for document in ["README.md", "results/paper/report.md"] {
        let text = std::fs::read_to_string(root().join(document)).unwrap();
        let dir = Path::new(document).parent().unwrap_or(Path::new(""));
        for target in link_targets(&text) {
            let target = target.split('#').next().unwrap_or_default();
            if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let path = normalise(&dir.join(target));
            let found = match &files {
                Some(files) => {
                    files.contains(&path)
                        || files.iter().any(|f| f.starts_with(&format!("{path}/")))
                }
                None => root().join(&path).exists(),
            };
            if !found {
                broken.push(format!("{document}: ({target}) → {path}"));
            }
        }
    }
    assert!(
        broken.is_empty(),
        "links to files that are not committed:\n{}\n  help: commit the file, or name it without a link",
        broken.join("\n")
    );
}

#[test]
fn link_targets_are_read_from_links_and_images() {
    let text = "see [a](x/a.md) and ![b](../b.png \"t\"), not (c) or [d]";
    assert_eq!(link_targets(text), ["x/a.md", "../b.png"]);
    assert_eq!(
        normalise(Path::new("results/paper/../x/./y.md")),
        "results/x/y.md"
    );
}
