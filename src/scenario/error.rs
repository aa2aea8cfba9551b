//! Errors of the scenario stage: every one names the file, and where it
//! applies the dotted key, the offending value and the rule it broke.

use std::path::PathBuf;

/// An input file (a scenario, or a sweep file) that could not be read,
/// parsed or validated: the one set of shape and value errors both readers
/// give.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file cannot be read (`what` names it: "the scenario", "the
    /// sweep file").
    #[error("{file}: cannot read {what}: {source}")]
    Read {
        file: PathBuf,
        what: &'static str,
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid TOML.
    #[error("{file}:{line}:{column}: TOML syntax error: {message}")]
    Syntax {
        file: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    /// A key is not one the table allows.
    #[error("{file}: unknown key `{}` (allowed here: {allowed})", shown(.key))]
    UnknownKey {
        file: PathBuf,
        key: String,
        allowed: String,
    },
    /// A required key is missing.
    #[error("{file}: missing required key `{key}` ({rule})")]
    Missing {
        file: PathBuf,
        key: String,
        rule: String,
    },
    /// A key's value breaks its rule.
    #[error("{file}: `{key}` = {value}: {rule}")]
    Invalid {
        file: PathBuf,
        key: String,
        value: String,
        rule: String,
    },
    /// [`Invalid`](Self::Invalid) at the value's place in the file (a
    /// panel's name).
    #[error("{file}:{line}:{column}: `{key}` = {value}: {rule}")]
    InvalidAt {
        file: PathBuf,
        line: usize,
        column: usize,
        key: String,
        value: String,
        rule: String,
    },
}

impl ScenarioError {
    /// The file the error is about.
    pub fn file(&self) -> &std::path::Path {
        match self {
            ScenarioError::Read { file, .. }
            | ScenarioError::Syntax { file, .. }
            | ScenarioError::UnknownKey { file, .. }
            | ScenarioError::Missing { file, .. }
            | ScenarioError::Invalid { file, .. }
            | ScenarioError::InvalidAt { file, .. } => file,
        }
    }
}

/// The most characters of a value or rule an error message quotes: a
/// 30 000-point panel must not echo a megabyte.
pub const MAX_QUOTED_CHARS: usize = 200;

/// Text from a file as an error shows it: control characters escaped (a
/// newline as `\n`, an escape as `\u{1b}`, so a key cannot write on the
/// terminal or split a report's line), then cut as [`quoted`] cuts.
pub fn shown(text: &str) -> String {
    let mut escaped = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() {
            escaped.extend(c.escape_default());
        } else {
            escaped.push(c);
        }
    }
    quoted(&escaped)
}

/// `text`, cut to `MAX_QUOTED_CHARS` with the size of what was left out.
pub fn quoted(text: &str) -> String {
    let total = text.chars().count();
    if total <= MAX_QUOTED_CHARS {
        return text.to_owned();
    }
    let head: String = text.chars().take(MAX_QUOTED_CHARS).collect();
    format!("{head}… ({} more characters)", total - MAX_QUOTED_CHARS)
}

/// A number as a message shows it: plainly at ordinary sizes, with an
/// exponent beyond them (Rust would print 1e-300 with 300 zeros).
pub fn number(x: f64) -> String {
    if x == 0.0 || (1e-4..1e9).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}
