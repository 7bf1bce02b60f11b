//! The manifest's JSON Schema, generated from the Rust types so editors can complete and check
//! manifests (keys, units, allowed names and ranges) without a copy kept in step by hand.

use super::Manifest;

/// The JSON Schema of [`Manifest`], pretty-printed with a trailing newline. Key order is
/// alphabetical, so the text is stable and can be checked into the repository.
pub fn json_schema() -> String {
    let schema = schemars::schema_for!(Manifest);
    format!("{:#}\n", schema.as_value())
}
