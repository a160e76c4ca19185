//! Pictures written by the report commands.

use super::Failure;
use rotorphase::validate::NasaCase;
use std::path::Path;

/// `cases.json` of the NASA validation; the polar plots come with the SVG writer.
pub fn nasa(dir: &Path, cases: &[NasaCase]) -> Result<(), Failure> {
    std::fs::create_dir_all(dir).map_err(|e| Failure::bad_input(format!("{}: {e}", dir.display())))?;
    let json =
        serde_json::to_string_pretty(&serde_json::json!({ "cases": cases })).map_err(|e| Failure::other(e.into()))?;
    std::fs::write(dir.join("cases.json"), json).map_err(|e| Failure::bad_input(format!("{}: {e}", dir.display())))
}
