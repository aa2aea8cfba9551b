//! Errors of a sweep: every one names the sweep file (or the part folder),
//! and where it applies the parameter, the value and the rule.

use crate::io::OutputError;
use crate::scenario::ScenarioError;
use std::path::{Path, PathBuf};

/// A sweep or merge that cannot go on (exit 2). A run that fails is not
/// one of these: it is a row with `status = error`.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file cannot be read, or breaks a rule of its shape or a
    /// key's value: the same errors, and messages, as a scenario file's.
    #[error(transparent)]
    File(ScenarioError),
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
    /// The sweep's output cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl SweepError {
    /// The file or folder the error is about.
    pub fn path(&self) -> &Path {
        match self {
            SweepError::File(e) => e.file(),
            SweepError::Parameter { file, .. }
            | SweepError::Base { file, .. }
            | SweepError::Value { file, .. }
            | SweepError::Combination { file, .. }
            | SweepError::Changed { file, .. } => file,
            SweepError::Resume { path, .. } | SweepError::Merge { path, .. } => path,
            SweepError::Output(e) => &e.path,
        }
    }
}
