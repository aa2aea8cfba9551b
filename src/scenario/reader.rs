//! Typed reading of one table's [`Leaf`] values: every error it raises
//! names the file (with the value's line and column when the value comes
//! from the file), the dotted key, the value and the rule.
//!
//! Unknown keys never get here: the raw structs deny them when the file is
//! deserialized ([`super::raw`]).

use super::ScenarioError;
use super::raw::Leaf;
use std::path::Path;
use toml::Value;

/// One key of a table: its value, if given, and its name. Made by
/// [`field!`](crate::scenario::field) from a raw struct's field, so the
/// key is spelled once, by the field.
pub(crate) type Field<'a> = (Option<&'a Leaf>, &'a str);

/// The [`Field`] of a raw struct's field: `field!(raw, mass_kg)`.
macro_rules! field {
    ($raw:expr, $name:ident) => {
        ($raw.$name.as_ref(), stringify!($name))
    };
}
pub(crate) use field;

/// One table being validated.
pub(crate) struct Section<'a> {
    file: &'a Path,
    /// The scenario text the values' spans point into.
    text: Option<&'a str>,
    path: String,
}

/// How a value is shown in a message: TOML-like, strings quoted, cut to
/// [`MAX_QUOTED_CHARS`](super::error::MAX_QUOTED_CHARS).
pub(crate) fn show(value: &Value) -> String {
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

/// 1-based line and column (in characters) of a byte offset.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = text.get(..offset.min(text.len())).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

impl<'a> Section<'a> {
    /// The table at dotted `path` (`""` for the top level) of the scenario
    /// `file`, whose text (when known) the values' spans point into.
    pub fn new(file: &'a Path, text: Option<&'a str>, path: &str) -> Self {
        Section {
            file,
            text,
            path: path.to_owned(),
        }
    }

    /// The table `key` below this one (`panel[i]` for an array's item).
    pub fn sub(&self, key: &str) -> Section<'a> {
        Section::new(self.file, self.text, &self.key(key))
    }

    fn key(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_owned()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// An error about `value` shown as given, at `key`, placed at `span`.
    pub fn invalid_shown(
        &self,
        key: &str,
        value: String,
        span: Option<&std::ops::Range<usize>>,
        rule: impl Into<String>,
    ) -> ScenarioError {
        let (file, key, rule) = (self.file.to_owned(), self.key(key), rule.into());
        match (self.text, span) {
            (Some(text), Some(span)) => {
                let (line, column) = line_column(text, span.start);
                ScenarioError::InvalidAt {
                    file,
                    line,
                    column,
                    key,
                    value,
                    rule,
                }
            }
            _ => ScenarioError::Invalid {
                file,
                key,
                value,
                rule,
            },
        }
    }

    /// An error about the value of `field`.
    pub fn invalid(&self, field: Field<'_>, rule: impl Into<String>) -> ScenarioError {
        let (leaf, key) = field;
        let value = leaf.map_or_else(|| "(default)".to_owned(), |l| show(&l.value));
        self.invalid_shown(key, value, leaf.and_then(|l| l.span.as_ref()), rule)
    }

    /// The scenario file these values come from.
    pub fn file(&self) -> &'a Path {
        self.file
    }

    /// An error for a required key that is absent.
    pub fn missing_key(&self, key: &str, rule: &str) -> ScenarioError {
        let rule = super::error::quoted(rule);
        ScenarioError::Missing {
            file: self.file.to_owned(),
            key: self.key(key),
            rule,
        }
    }

    /// A required table, as `table` holds it.
    pub fn required<'t, T>(&self, table: &'t Option<T>, key: &str) -> Result<&'t T, ScenarioError> {
        table
            .as_ref()
            .ok_or_else(|| self.missing_key(key, "a required table"))
    }

    /// A required list of finite 2-D points, `[[x, y], ...]`.
    pub fn points(&self, field: Field<'_>) -> Result<Vec<[f64; 2]>, ScenarioError> {
        const RULE: &str = "must be an array of [x, y] pairs of finite numbers";
        let items = match field.0.map(|l| &l.value) {
            None => return Err(self.missing_key(field.1, RULE)),
            Some(Value::Array(items)) => items,
            Some(_) => return Err(self.invalid(field, RULE)),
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
                    _ => Err(self.invalid(field, format!("point {i} {}: {RULE}", show(item)))),
                },
                _ => Err(self.invalid(field, format!("point {i} {}: {RULE}", show(item)))),
            })
            .collect()
    }

    fn number(&self, field: Field<'_>) -> Result<Option<f64>, ScenarioError> {
        match field.0.map(|l| &l.value) {
            None => Ok(None),
            Some(Value::Float(x)) => Ok(Some(*x)),
            // Integers are accepted where a number is wanted (`mass_kg = 1000`).
            Some(Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(_) => Err(self.invalid(field, "must be a number")),
        }
    }

    fn checked(&self, field: Field<'_>, x: f64, rule: Rule) -> Result<f64, ScenarioError> {
        if rule.admits(x) {
            Ok(x)
        } else {
            Err(self.invalid(field, rule.describe()))
        }
    }

    /// A required number obeying `rule`.
    pub fn require(&self, field: Field<'_>, rule: Rule) -> Result<f64, ScenarioError> {
        let x = self
            .number(field)?
            .ok_or_else(|| self.missing_key(field.1, &rule.describe()))?;
        self.checked(field, x, rule)
    }

    /// An optional number obeying `rule`.
    pub fn optional(&self, field: Field<'_>, rule: Rule) -> Result<Option<f64>, ScenarioError> {
        self.number(field)?
            .map(|x| self.checked(field, x, rule))
            .transpose()
    }

    /// An optional number in \[lo, hi\], else `default`.
    pub fn number_in(
        &self,
        field: Field<'_>,
        default: f64,
        lo: f64,
        hi: f64,
    ) -> Result<f64, ScenarioError> {
        match self.number(field)? {
            None => Ok(default),
            Some(x) if x.is_finite() && (lo..=hi).contains(&x) => Ok(x),
            Some(_) => Err(self.invalid(field, format!("must be a number from {lo:e} to {hi:e}"))),
        }
    }

    /// An optional number obeying `rule`, else `default`.
    pub fn number_or(
        &self,
        field: Field<'_>,
        default: f64,
        rule: Rule,
    ) -> Result<f64, ScenarioError> {
        match self.number(field)? {
            Some(x) => self.checked(field, x, rule),
            None => Ok(default),
        }
    }

    /// An optional integer in `lo..=hi`, else `default`.
    pub fn integer_in(
        &self,
        field: Field<'_>,
        default: u32,
        lo: u32,
        hi: u32,
    ) -> Result<u32, ScenarioError> {
        match field.0.map(|l| &l.value) {
            None => Ok(default),
            Some(Value::Integer(i)) if (i64::from(lo)..=i64::from(hi)).contains(i) => Ok(*i as u32),
            Some(_) => {
                Err(self.invalid(field, format!("must be a whole number from {lo} to {hi}")))
            }
        }
    }

    /// An optional boolean, else `default`.
    pub fn bool_or(&self, field: Field<'_>, default: bool) -> Result<bool, ScenarioError> {
        match field.0.map(|l| &l.value) {
            None => Ok(default),
            Some(Value::Boolean(b)) => Ok(*b),
            Some(_) => Err(self.invalid(field, "must be true or false")),
        }
    }

    /// An optional string.
    pub fn string<'v>(&self, field: Field<'v>) -> Result<Option<&'v str>, ScenarioError> {
        match field.0.map(|l| &l.value) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(_) => Err(self.invalid(field, "must be a string")),
        }
    }

    /// A required string.
    pub fn require_string<'v>(
        &self,
        field: Field<'v>,
        rule: &str,
    ) -> Result<&'v str, ScenarioError> {
        self.string(field)?
            .ok_or_else(|| self.missing_key(field.1, rule))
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
