//! Errors of the scenario stage: every one names the file, and where it
//! applies the dotted key, the offending value and the rule it broke.

use std::path::PathBuf;

/// A scenario that could not be read, parsed or validated.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{file}: cannot read the scenario: {source}")]
    Read {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}:{column}: TOML syntax error: {message}")]
    Syntax {
        file: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{file}: unknown key `{key}` (allowed here: {allowed})")]
    UnknownKey {
        file: PathBuf,
        key: String,
        allowed: String,
    },
    #[error("{file}: missing required key `{key}` ({rule})")]
    Missing {
        file: PathBuf,
        key: String,
        rule: String,
    },
    #[error("{file}: `{key}` = {value}: {rule}")]
    Invalid {
        file: PathBuf,
        key: String,
        value: String,
        rule: String,
    },
}
