//! Errors of a sweep: every one names the sweep file (or the part folder),
//! and where it applies the parameter, the value and the rule.

use crate::io::OutputError;
use crate::scenario::ScenarioError;
use std::path::{Path, PathBuf};

/// A sweep or merge that cannot go on (exit 2). A run that fails is not
/// one of these: it is a row with `status = error`.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("{file}: cannot read the sweep file: {source}")]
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
    /// A key of the sweep file itself with a value its rule refuses.
    #[error("{file}: `{key}` = {value}: {rule}")]
    Invalid {
        file: PathBuf,
        key: String,
        value: String,
        rule: String,
    },
    /// [`Invalid`](Self::Invalid) at the value's place in the file (a
    /// table given as something else).
    #[error("{file}:{line}:{column}: `{key}` = {value}: {rule}")]
    InvalidAt {
        file: PathBuf,
        line: usize,
        column: usize,
        key: String,
        value: String,
        rule: String,
    },
    /// A `[[parameter]]` that breaks a rule of the sweep file.
    #[error("{file}: parameter[{index}] `{key}`: {rule}")]
    Parameter {
        file: PathBuf,
        index: usize,
        key: String,
        rule: String,
    },
    /// The base scenario cannot be read or is invalid by itself.
    #[error("{file}: base scenario: {source}")]
    Base {
        file: PathBuf,
        #[source]
        source: Box<ScenarioError>,
    },
    /// A parameter's value that the scenario's rules refuse.
    #[error(
        "{file}: parameter[{index}] `{key}` = {value}: the varied scenario is invalid: {source}"
    )]
    Value {
        file: PathBuf,
        index: usize,
        key: String,
        value: String,
        #[source]
        source: Box<ScenarioError>,
    },
    /// A combination of values (one run) that the scenario's rules refuse.
    #[error("{file}: run {run} ({values}): the varied scenario is invalid: {source}")]
    Combination {
        file: PathBuf,
        run: u64,
        values: String,
        #[source]
        source: Box<ScenarioError>,
    },
    /// `--resume` on a folder that holds another sweep, or a damaged file.
    #[error("{path}: cannot resume: {message}")]
    Resume { path: PathBuf, message: String },
    /// `merge` on parts that do not make one sweep.
    #[error("{path}: cannot merge: {message}")]
    Merge { path: PathBuf, message: String },
    /// An input of the sweep that cannot be fingerprinted, or changed
    /// while the sweep ran.
    #[error("{file}: {message}")]
    Changed { file: PathBuf, message: String },
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl SweepError {
    /// The file or folder the error is about.
    pub fn path(&self) -> &Path {
        match self {
            SweepError::Read { file, .. }
            | SweepError::Syntax { file, .. }
            | SweepError::UnknownKey { file, .. }
            | SweepError::Missing { file, .. }
            | SweepError::Invalid { file, .. }
            | SweepError::InvalidAt { file, .. }
            | SweepError::Parameter { file, .. }
            | SweepError::Base { file, .. }
            | SweepError::Value { file, .. }
            | SweepError::Combination { file, .. }
            | SweepError::Changed { file, .. } => file,
            SweepError::Resume { path, .. } | SweepError::Merge { path, .. } => path,
            SweepError::Output(e) => &e.path,
        }
    }
}
