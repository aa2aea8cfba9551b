//! The JSON renderer of the report model: `summary.json`, the model's
//! record as serde writes it (pretty, one trailing line break).

use serde::Serialize;

/// The file a check's or a comparison's JSON record is written to.
pub const FILE: &str = "summary.json";

/// `record` as pretty JSON.
pub fn render<R: Serialize>(record: &R) -> Result<String, serde_json::Error> {
    Ok(serde_json::to_string_pretty(record)? + "\n")
}
