//! The sweep file: what the user wrote, checked against the sweep's own
//! rules (the scenario's rules are applied to every varied scenario in
//! `vary.rs`). Every key, its default and rule are in the README's
//! "Parameter studies" section.

use super::SweepError;
use super::design::{Design, Range, Spacing, range_values};
use crate::scenario::number;
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// The most runs a sweep may hold: 1e8 is about six hours at 5 000 runs/s;
/// a larger count is almost always a slip (`steps = 1e6` on three axes).
pub const MAX_RUNS: u64 = 100_000_000;
/// The most parameters a sweep may vary.
pub const MAX_PARAMETERS: usize = 32;
/// The most values one grid parameter may take.
pub const MAX_VALUES: u64 = 1_000_000;
/// The largest sweep file read \[bytes\] (a list of values may be long).
pub const MAX_SWEEP_BYTES: u64 = 16 << 20;
/// The longest sweep name: it names the output folder.
pub const MAX_NAME_CHARS: usize = 64;

/// The longest parameter key: it names a column of `runs.csv` and figure
/// files (a panel's name is at most 64 characters).
pub const MAX_KEY_CHARS: usize = 128;

/// The rule of a sweep's name, which names its output folder.
pub fn name_rule(name: &str) -> Result<(), String> {
    if name.is_empty()
        || name.chars().count() > MAX_NAME_CHARS
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    {
        return Err(format!(
            "must be 1 to {MAX_NAME_CHARS} characters, only letters, digits, '-' and '_' (it names the output folder)"
        ));
    }
    Ok(())
}

/// The rule of a parameter's key as text (whether the scenario knows it is
/// the scenario's to say): it heads a column of `runs.csv` and names figure
/// files, so it holds what a dotted path of keys and panel names needs, and
/// begins with a letter.
pub fn key_rule(key: &str) -> Result<(), String> {
    let plain = |c: char| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-' | ' ');
    if key.chars().count() > MAX_KEY_CHARS
        || !key.starts_with(|c: char| c.is_ascii_alphabetic())
        || !key.chars().all(plain)
    {
        return Err(format!(
            "`key` = {}: must be 1 to {MAX_KEY_CHARS} characters, beginning with a letter, only ASCII letters, digits, '.', '_', '-' and space: a scenario key by its dotted path, e.g. \"occupant.head_mass_kg\", or `panel.<name>.dx_m`",
            quoted(&format!("{key:?}"))
        ));
    }
    Ok(())
}

/// Which solvers every run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Solvers {
    Analytic,
    Engine,
    Both,
}

impl Solvers {
    /// The solvers by their name in files.
    pub fn named(name: &str) -> Option<Solvers> {
        [Solvers::Analytic, Solvers::Engine, Solvers::Both]
            .into_iter()
            .find(|s| s.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self {
            Solvers::Analytic => "analytic",
            Solvers::Engine => "engine",
            Solvers::Both => "both",
        }
    }

    pub fn analytic(self) -> bool {
        self != Solvers::Engine
    }

    pub fn engine(self) -> bool {
        self != Solvers::Analytic
    }
}

/// How a parameter's values were given.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// `values = [...]` (grid only).
    List(Vec<f64>),
    /// `from`, `to`, and under a grid `steps`; `spacing`.
    Range {
        from: f64,
        to: f64,
        steps: Option<u64>,
        spacing: Spacing,
    },
}

/// One `[[parameter]]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// The scenario key by its dotted path, or `panel.<name>.dx_m` / `dy_m`.
    pub key: String,
    pub values: Values,
}

/// A sweep file, checked against the sweep's rules.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepFile {
    /// The file, as the user named it.
    pub path: PathBuf,
    pub name: String,
    /// `base` as written.
    pub base: String,
    /// `base` relative to the sweep file's folder.
    pub base_path: PathBuf,
    pub solvers: Solvers,
    pub parameters: Vec<Parameter>,
    pub design: Design,
}

const ROOT_KEYS: [&str; 7] = [
    "name",
    "base",
    "solvers",
    "design",
    "samples",
    "seed",
    "parameter",
];
const PARAMETER_KEYS: [&str; 6] = ["key", "values", "from", "to", "steps", "spacing"];

fn show(value: &Value) -> String {
    match value {
        Value::String(s) => format!("{s:?}"),
        Value::Float(x) => number(*x),
        Value::Table(_) => "a table".to_owned(),
        other => quoted(&other.to_string()),
    }
}

/// The most characters of a value a message quotes.
const MAX_QUOTED_CHARS: usize = 200;

/// `text`, cut to [`MAX_QUOTED_CHARS`]: a long list must not fill the screen.
pub(crate) fn quoted(text: &str) -> String {
    let total = text.chars().count();
    if total <= MAX_QUOTED_CHARS {
        return text.to_owned();
    }
    let head: String = text.chars().take(MAX_QUOTED_CHARS).collect();
    format!("{head}… ({} more characters)", total - MAX_QUOTED_CHARS)
}

/// 1-based line and column (in characters) of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Reads a text file of at most `cap` bytes (so `/dev/zero` cannot grow
/// memory without bound), a regular file only.
pub(crate) fn read_capped(path: &Path, cap: u64) -> Result<String, std::io::Error> {
    crate::io::read_capped_text(path, cap)
}

impl SweepFile {
    /// Reads and checks a sweep file.
    pub fn load(path: &Path) -> Result<SweepFile, SweepError> {
        let text = read_capped(path, MAX_SWEEP_BYTES).map_err(|source| SweepError::Read {
            file: path.to_owned(),
            source,
        })?;
        SweepFile::parse(&text, path)
    }

    /// Parses and checks sweep text; `path` names it and anchors `base`.
    pub fn parse(text: &str, path: &Path) -> Result<SweepFile, SweepError> {
        let table: Table = text.parse().map_err(|e: toml::de::Error| {
            let (line, column) = e
                .span()
                .map_or((1, 1), |span| line_column(text, span.start));
            SweepError::Syntax {
                file: path.to_owned(),
                line,
                column,
                message: e.message().trim().to_owned(),
            }
        })?;
        Reader { file: path }.sweep(&table)
    }
}

struct Reader<'a> {
    file: &'a Path,
}

impl Reader<'_> {
    fn invalid(&self, key: &str, value: &Value, rule: impl Into<String>) -> SweepError {
        SweepError::Invalid {
            file: self.file.to_owned(),
            key: key.to_owned(),
            value: show(value),
            rule: rule.into(),
        }
    }

    fn check_keys(&self, table: &Table, prefix: &str, allowed: &[&str]) -> Result<(), SweepError> {
        match table.keys().find(|k| !allowed.contains(&k.as_str())) {
            Some(unknown) => Err(SweepError::UnknownKey {
                file: self.file.to_owned(),
                key: format!("{prefix}{unknown}"),
                allowed: allowed.join(", "),
            }),
            None => Ok(()),
        }
    }

    fn string<'t>(&self, table: &'t Table, key: &str) -> Result<Option<&'t str>, SweepError> {
        match table.get(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(v) => Err(self.invalid(key, v, "must be a string")),
        }
    }

    fn required_string<'t>(
        &self,
        table: &'t Table,
        key: &str,
        rule: &str,
    ) -> Result<&'t str, SweepError> {
        self.string(table, key)?.ok_or_else(|| SweepError::Missing {
            file: self.file.to_owned(),
            key: key.to_owned(),
            rule: rule.to_owned(),
        })
    }

    fn integer(
        &self,
        table: &Table,
        key: &str,
        lo: u64,
        hi: u64,
    ) -> Result<Option<u64>, SweepError> {
        match table.get(key) {
            None => Ok(None),
            Some(Value::Integer(i)) if *i >= 0 && (lo..=hi).contains(&(*i as u64)) => {
                Ok(Some(*i as u64))
            }
            Some(v) => {
                Err(self.invalid(key, v, format!("must be a whole number from {lo} to {hi}")))
            }
        }
    }

    fn sweep(&self, table: &Table) -> Result<SweepFile, SweepError> {
        self.check_keys(table, "", &ROOT_KEYS)?;
        let name = self.required_string(
            table,
            "name",
            "the sweep's name, which names its output folder",
        )?;
        if let Err(rule) = name_rule(name) {
            return Err(self.invalid("name", &table["name"], rule));
        }
        let base = self.required_string(
            table,
            "base",
            "the scenario file every run varies, relative to this file",
        )?;
        let base_path = self
            .file
            .parent()
            .unwrap_or_else(|| Path::new(""))
            .join(base);
        let solvers = match self.string(table, "solvers")? {
            None | Some("analytic") => Solvers::Analytic,
            Some("engine") => Solvers::Engine,
            Some("both") => Solvers::Both,
            Some(_) => {
                return Err(self.invalid(
                    "solvers",
                    &table["solvers"],
                    "must be \"analytic\" (the default), \"engine\" or \"both\"",
                ));
            }
        };
        let lhs = match self.string(table, "design")? {
            None | Some("grid") => false,
            Some("latin_hypercube") => true,
            Some(_) => {
                return Err(self.invalid(
                    "design",
                    &table["design"],
                    "must be \"grid\" (the default: every combination) or \"latin_hypercube\"",
                ));
            }
        };
        let samples = self.integer(table, "samples", 1, MAX_RUNS)?;
        let seed = self.integer(table, "seed", 0, i64::MAX as u64)?;
        if !lhs {
            for key in ["samples", "seed"] {
                if let Some(v) = table.get(key) {
                    return Err(self.invalid(
                        key,
                        v,
                        "applies to design = \"latin_hypercube\" only; a grid runs every combination of the values",
                    ));
                }
            }
        }
        let items = match table.get("parameter") {
            None => {
                return Err(SweepError::Missing {
                    file: self.file.to_owned(),
                    key: "parameter".to_owned(),
                    rule: "at least one [[parameter]] table, each with a `key`".to_owned(),
                });
            }
            Some(Value::Array(items)) => items,
            Some(v) => {
                return Err(self.invalid(
                    "parameter",
                    v,
                    "must be an array of tables ([[parameter]])",
                ));
            }
        };
        if items.is_empty() || items.len() > MAX_PARAMETERS {
            return Err(self.invalid(
                "parameter",
                &table["parameter"],
                format!("must hold 1 to {MAX_PARAMETERS} [[parameter]] tables"),
            ));
        }
        let mut parameters: Vec<Parameter> = Vec::new();
        for (index, item) in items.iter().enumerate() {
            let Value::Table(t) = item else {
                return Err(self.invalid(
                    "parameter",
                    item,
                    "must be an array of tables ([[parameter]])",
                ));
            };
            let parameter = self.parameter(index, t, lhs)?;
            if parameters.iter().any(|p| p.key == parameter.key) {
                return Err(SweepError::Parameter {
                    file: self.file.to_owned(),
                    index,
                    key: parameter.key,
                    rule: "another parameter varies the same key: each key may be varied once"
                        .to_owned(),
                });
            }
            parameters.push(parameter);
        }
        let design = if lhs {
            let samples = samples.ok_or_else(|| SweepError::Missing {
                file: self.file.to_owned(),
                key: "samples".to_owned(),
                rule: format!(
                    "design = \"latin_hypercube\" needs the number of runs, 1 to {MAX_RUNS}"
                ),
            })?;
            let ranges = parameters
                .iter()
                .map(|p| match p.values {
                    Values::Range {
                        from, to, spacing, ..
                    } => Range { from, to, spacing },
                    Values::List(_) => unreachable!("refused in `parameter`"),
                })
                .collect();
            Design::LatinHypercube {
                samples,
                seed: seed.unwrap_or(0),
                ranges,
            }
        } else {
            let values: Vec<Vec<f64>> = parameters
                .iter()
                .map(|p| match &p.values {
                    Values::List(v) => v.clone(),
                    Values::Range {
                        from,
                        to,
                        steps,
                        spacing,
                    } => range_values(*from, *to, steps.expect("a grid range has steps"), *spacing),
                })
                .collect();
            let runs = values
                .iter()
                .try_fold(1u64, |n, v| n.checked_mul(v.len() as u64))
                .filter(|n| *n <= MAX_RUNS);
            if runs.is_none() {
                let counts: Vec<String> = values.iter().map(|v| v.len().to_string()).collect();
                return Err(SweepError::Invalid {
                    file: self.file.to_owned(),
                    key: "parameter".to_owned(),
                    value: format!("{} values", counts.join(" × ")),
                    rule: format!(
                        "the grid would hold more than {MAX_RUNS} runs, the most a sweep may hold: use fewer steps, or design = \"latin_hypercube\""
                    ),
                });
            }
            Design::Grid { values }
        };
        Ok(SweepFile {
            path: self.file.to_owned(),
            name: name.to_owned(),
            base: base.to_owned(),
            base_path,
            solvers,
            parameters,
            design,
        })
    }

    fn parameter(&self, index: usize, t: &Table, lhs: bool) -> Result<Parameter, SweepError> {
        let key_name = match t.get("key") {
            Some(Value::String(s)) if key_rule(s).is_ok() => s.clone(),
            // a key refused by its rule is shown escaped (no line break)
            Some(Value::String(s)) if !s.trim().is_empty() => quoted(&format!("{s:?}")),
            _ => "?".to_owned(),
        };
        let fail = |rule: String| SweepError::Parameter {
            file: self.file.to_owned(),
            index,
            key: key_name.clone(),
            rule,
        };
        let prefix = format!("parameter[{index}].");
        self.check_keys(t, &prefix, &PARAMETER_KEYS)?;
        match t.get("key") {
            Some(Value::String(s)) if !s.trim().is_empty() => key_rule(s).map_err(&fail)?,
            Some(v) => {
                return Err(fail(format!(
                    "`key` = {}: must be a scenario key by its dotted path, e.g. \"occupant.head_mass_kg\"",
                    show(v)
                )));
            }
            None => {
                return Err(fail(
                    "missing `key`: the scenario key to vary, by its dotted path, e.g. \"occupant.head_mass_kg\"".to_owned(),
                ));
            }
        }
        let number = |name: &str| -> Result<Option<f64>, SweepError> {
            match t.get(name) {
                None => Ok(None),
                Some(Value::Float(x)) if x.is_finite() => Ok(Some(*x)),
                Some(Value::Integer(i)) => Ok(Some(*i as f64)),
                Some(v) => Err(fail(format!(
                    "`{name}` = {}: must be a finite number",
                    show(v)
                ))),
            }
        };
        let (from, to) = (number("from")?, number("to")?);
        let spacing = match t.get("spacing") {
            None => None,
            Some(Value::String(s)) if s == "linear" => Some(Spacing::Linear),
            Some(Value::String(s)) if s == "log" => Some(Spacing::Log),
            Some(v) => {
                return Err(fail(format!(
                    "`spacing` = {}: must be \"linear\" (the default) or \"log\"",
                    show(v)
                )));
            }
        };
        if let Some(values) = t.get("values") {
            if lhs {
                return Err(fail(
                    "`values` applies to a grid only: under design = \"latin_hypercube\" give the range by `from` and `to`".to_owned(),
                ));
            }
            if let Some(other) = ["from", "to", "steps", "spacing"]
                .into_iter()
                .find(|k| t.contains_key(*k))
            {
                return Err(fail(format!(
                    "`values` and `{other}` together: give either explicit `values` or a range (`from`, `to`, `steps`, `spacing`), not both"
                )));
            }
            let rule = format!(
                "`values` must be a list of 1 to {MAX_VALUES} finite numbers, e.g. [100.0, 200.0, 400.0]"
            );
            let Value::Array(items) = values else {
                return Err(fail(format!("`values` = {}: {rule}", show(values))));
            };
            if items.is_empty() || items.len() as u64 > MAX_VALUES {
                return Err(fail(format!("{} values: {rule}", items.len())));
            }
            let list = items
                .iter()
                .enumerate()
                .map(|(i, v)| match v {
                    Value::Float(x) if x.is_finite() => Ok(*x),
                    Value::Integer(n) => Ok(*n as f64),
                    other => Err(fail(format!("`values[{i}]` = {}: {rule}", show(other)))),
                })
                .collect::<Result<Vec<f64>, _>>()?;
            return Ok(Parameter {
                key: key_name.clone(),
                values: Values::List(list),
            });
        }
        let (Some(from), Some(to)) = (from, to) else {
            let missing = if from.is_none() { "from" } else { "to" };
            return Err(fail(if lhs {
                format!(
                    "missing `{missing}`: a latin_hypercube parameter is given by `from` and `to`"
                )
            } else {
                format!("missing `{missing}`: give explicit `values`, or `from`, `to` and `steps`")
            }));
        };
        if from == to {
            return Err(fail(format!(
                "`from` = `to` = {}: a range needs two different ends (a single value is `values = [{}]`)",
                number_text(from),
                number_text(from)
            )));
        }
        let spacing = spacing.unwrap_or(Spacing::Linear);
        if spacing == Spacing::Log && (from <= 0.0 || to <= 0.0) {
            return Err(fail(format!(
                "spacing = \"log\" from {} to {}: both ends must be > 0",
                number_text(from),
                number_text(to)
            )));
        }
        let steps = if lhs {
            if let Some(v) = t.get("steps") {
                return Err(fail(format!(
                    "`steps` = {}: applies to a grid only; under design = \"latin_hypercube\" the top-level `samples` sets the number of runs",
                    show(v)
                )));
            }
            None
        } else {
            match t.get("steps") {
                Some(Value::Integer(i)) if *i >= 2 && (*i as u64) <= MAX_VALUES => Some(*i as u64),
                Some(v) => {
                    return Err(fail(format!(
                        "`steps` = {}: must be a whole number from 2 to {MAX_VALUES} (the values run from `from` to `to` inclusive)",
                        show(v)
                    )));
                }
                None => {
                    return Err(fail(
                        "missing `steps`: a grid range needs the number of values from `from` to `to` inclusive".to_owned(),
                    ));
                }
            }
        };
        Ok(Parameter {
            key: key_name.clone(),
            values: Values::Range {
                from,
                to,
                steps,
                spacing,
            },
        })
    }
}

fn number_text(x: f64) -> String {
    number(x)
}
