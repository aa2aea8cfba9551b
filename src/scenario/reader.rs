//! A typed reader over one parsed TOML table that knows its dotted path, so
//! every error it raises names the file, the key, the value and the rule.
//!
//! Each table is opened with the full list of keys it allows: an unknown key
//! is reported before anything is read from the table, since a misspelt key
//! is the likeliest cause of a "missing" one.

use super::ScenarioError;
use std::path::Path;
use toml::{Table, Value};

pub(crate) struct Section<'a> {
    file: &'a Path,
    path: String,
    table: &'a Table,
}

/// How a value is shown in a message: TOML-like, strings quoted, cut to
/// [`MAX_QUOTED_CHARS`](super::error::MAX_QUOTED_CHARS).
fn show(value: &Value) -> String {
    super::error::quoted(&show_whole(value))
}

fn show_whole(value: &Value) -> String {
    match value {
        Value::String(s) => format!("{s:?}"),
        Value::Table(_) => "a table".to_owned(),
        // Rust prints 1e-300 as 300 zeros: use exponents beyond ordinary sizes.
        Value::Float(x) if x.is_finite() && *x != 0.0 && !(1e-4..1e9).contains(&x.abs()) => {
            super::error::number(*x)
        }
        Value::Array(items) => {
            let inner: Vec<String> = items.iter().map(show_whole).collect();
            format!("[{}]", inner.join(", "))
        }
        other => other.to_string(),
    }
}

impl<'a> Section<'a> {
    /// Opens the top-level table.
    pub fn root(file: &'a Path, table: &'a Table, allowed: &[&str]) -> Result<Self, ScenarioError> {
        let section = Section {
            file,
            path: String::new(),
            table,
        };
        section.check_keys(allowed)?;
        Ok(section)
    }

    fn key(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_owned()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    fn check_keys(&self, allowed: &[&str]) -> Result<(), ScenarioError> {
        match self.table.keys().find(|k| !allowed.contains(&k.as_str())) {
            Some(unknown) => Err(ScenarioError::UnknownKey {
                file: self.file.to_owned(),
                key: self.key(unknown),
                allowed: allowed.join(", "),
            }),
            None => Ok(()),
        }
    }

    /// An error about the value stored at `key`.
    pub fn invalid(&self, key: &str, rule: impl Into<String>) -> ScenarioError {
        let value = self
            .table
            .get(key)
            .map_or_else(|| "(default)".to_owned(), show);
        ScenarioError::Invalid {
            file: self.file.to_owned(),
            key: self.key(key),
            value,
            rule: rule.into(),
        }
    }

    /// The scenario file these values come from.
    pub fn file(&self) -> &'a Path {
        self.file
    }

    /// Whether `key` is given.
    pub fn has(&self, key: &str) -> bool {
        self.table.contains_key(key)
    }

    /// An error for a required key that is absent.
    pub fn missing_key(&self, key: &str, rule: &str) -> ScenarioError {
        self.missing(key, rule)
    }

    /// The raw value at `key`, if any.
    pub fn value(&self, key: &str) -> Option<&'a Value> {
        self.table.get(key)
    }

    fn missing(&self, key: &str, rule: &str) -> ScenarioError {
        let rule = super::error::quoted(rule);
        ScenarioError::Missing {
            file: self.file.to_owned(),
            key: self.key(key),
            rule,
        }
    }

    /// An optional sub-table; `None` when absent.
    pub fn table(&self, key: &str, allowed: &[&str]) -> Result<Option<Section<'a>>, ScenarioError> {
        match self.table.get(key) {
            None => Ok(None),
            Some(Value::Table(table)) => {
                let section = Section {
                    file: self.file,
                    path: self.key(key),
                    table,
                };
                section.check_keys(allowed)?;
                Ok(Some(section))
            }
            Some(_) => Err(self.invalid(key, "must be a table")),
        }
    }

    /// An optional array of tables (`[[key]]`), each opened with `allowed`;
    /// the i-th is named `key[i]` in messages.
    pub fn tables(&self, key: &str, allowed: &[&str]) -> Result<Vec<Section<'a>>, ScenarioError> {
        let items = match self.table.get(key) {
            None => return Ok(Vec::new()),
            Some(Value::Array(items)) => items,
            Some(_) => {
                return Err(self.invalid(key, format!("must be an array of tables ([[{key}]])")));
            }
        };
        items
            .iter()
            .enumerate()
            .map(|(i, item)| match item {
                Value::Table(table) => {
                    let section = Section {
                        file: self.file,
                        path: format!("{}[{i}]", self.key(key)),
                        table,
                    };
                    section.check_keys(allowed)?;
                    Ok(section)
                }
                _ => Err(self.invalid(key, format!("must be an array of tables ([[{key}]])"))),
            })
            .collect()
    }

    /// A required list of finite 2-D points, `[[x, y], ...]`.
    pub fn points(&self, key: &str) -> Result<Vec<[f64; 2]>, ScenarioError> {
        const RULE: &str = "must be an array of [x, y] pairs of finite numbers";
        let items = match self.table.get(key) {
            None => return Err(self.missing(key, RULE)),
            Some(Value::Array(items)) => items,
            Some(_) => return Err(self.invalid(key, RULE)),
        };
        let number = |v: &Value| match v {
            Value::Float(x) if x.is_finite() => Some(*x),
            Value::Integer(i) => Some(*i as f64),
            _ => None,
        };
        items
            .iter()
            .enumerate()
            .map(|(i, item)| match item {
                Value::Array(xy) if xy.len() == 2 => match (number(&xy[0]), number(&xy[1])) {
                    (Some(x), Some(y)) => Ok([x, y]),
                    _ => Err(self.invalid(key, format!("point {i} {}: {RULE}", show(item)))),
                },
                _ => Err(self.invalid(key, format!("point {i} {}: {RULE}", show(item)))),
            })
            .collect()
    }

    /// A required sub-table.
    pub fn required_table(
        &self,
        key: &str,
        allowed: &[&str],
    ) -> Result<Section<'a>, ScenarioError> {
        self.table(key, allowed)?
            .ok_or_else(|| self.missing(key, "a required table"))
    }

    fn number(&self, key: &str) -> Result<Option<f64>, ScenarioError> {
        match self.table.get(key) {
            None => Ok(None),
            Some(Value::Float(x)) => Ok(Some(*x)),
            // Integers are accepted where a number is wanted (`mass_kg = 1000`).
            Some(Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(_) => Err(self.invalid(key, "must be a number")),
        }
    }

    fn checked(&self, key: &str, x: f64, rule: Rule) -> Result<f64, ScenarioError> {
        if rule.admits(x) {
            Ok(x)
        } else {
            Err(self.invalid(key, rule.describe()))
        }
    }

    /// A required number obeying `rule`.
    pub fn require(&self, key: &str, rule: Rule) -> Result<f64, ScenarioError> {
        let x = self
            .number(key)?
            .ok_or_else(|| self.missing(key, &rule.describe()))?;
        self.checked(key, x, rule)
    }

    /// An optional number obeying `rule`.
    pub fn optional(&self, key: &str, rule: Rule) -> Result<Option<f64>, ScenarioError> {
        self.number(key)?
            .map(|x| self.checked(key, x, rule))
            .transpose()
    }

    /// An optional number in \[lo, hi\], else `default`.
    pub fn number_in(
        &self,
        key: &str,
        default: f64,
        lo: f64,
        hi: f64,
    ) -> Result<f64, ScenarioError> {
        match self.number(key)? {
            None => Ok(default),
            Some(x) if x.is_finite() && (lo..=hi).contains(&x) => Ok(x),
            Some(_) => Err(self.invalid(key, format!("must be a number from {lo:e} to {hi:e}"))),
        }
    }

    /// An optional number obeying `rule`, else `default`.
    pub fn number_or(&self, key: &str, default: f64, rule: Rule) -> Result<f64, ScenarioError> {
        match self.number(key)? {
            Some(x) => self.checked(key, x, rule),
            None => Ok(default),
        }
    }

    /// An optional integer in `lo..=hi`, else `default`.
    pub fn integer_in(
        &self,
        key: &str,
        default: u32,
        lo: u32,
        hi: u32,
    ) -> Result<u32, ScenarioError> {
        match self.table.get(key) {
            None => Ok(default),
            Some(Value::Integer(i)) if (i64::from(lo)..=i64::from(hi)).contains(i) => Ok(*i as u32),
            Some(_) => Err(self.invalid(key, format!("must be a whole number from {lo} to {hi}"))),
        }
    }

    /// An optional boolean, else `default`.
    pub fn bool_or(&self, key: &str, default: bool) -> Result<bool, ScenarioError> {
        match self.table.get(key) {
            None => Ok(default),
            Some(Value::Boolean(b)) => Ok(*b),
            Some(_) => Err(self.invalid(key, "must be true or false")),
        }
    }

    /// An optional string.
    pub fn string(&self, key: &str) -> Result<Option<&'a str>, ScenarioError> {
        match self.table.get(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(_) => Err(self.invalid(key, "must be a string")),
        }
    }

    /// A required string.
    pub fn require_string(&self, key: &str, rule: &str) -> Result<&'a str, ScenarioError> {
        self.string(key)?.ok_or_else(|| self.missing(key, rule))
    }
}

/// The rule a number must obey.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Rule {
    /// finite and > 0
    Positive,
    /// finite and >= 0
    NonNegative,
    /// in \[lo, hi\] (`lo` excluded when `open_lo`), for the reason given
    Range(Range),
}

/// The range a value must lie in to be represented (see [`super::limits`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Range {
    pub lo: f64,
    pub open_lo: bool,
    pub hi: f64,
    pub why: &'static str,
}

impl Rule {
    fn admits(self, x: f64) -> bool {
        x.is_finite()
            && match self {
                Rule::Positive => x > 0.0,
                Rule::NonNegative => x >= 0.0,
                Rule::Range(r) => (if r.open_lo { x > r.lo } else { x >= r.lo }) && x <= r.hi,
            }
    }

    fn describe(self) -> String {
        match self {
            Rule::Positive => "must be a finite number > 0".to_owned(),
            Rule::NonNegative => "must be a finite number >= 0".to_owned(),
            Rule::Range(r) if r.open_lo => format!(
                "must be a finite number > {} and at most {}: {}",
                super::error::number(r.lo),
                super::error::number(r.hi),
                r.why
            ),
            Rule::Range(r) => format!(
                "must be a finite number from {} to {}: {}",
                super::error::number(r.lo),
                super::error::number(r.hi),
                r.why
            ),
        }
    }
}
