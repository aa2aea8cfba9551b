//! The sweep file: what the user wrote, checked against the sweep's own
//! rules (the scenario's rules are applied to every varied scenario in
//! `vary.rs`). Every key, its default and rule are in the README's
//! "Parameter studies" section.

use super::SweepError;
use super::design::{Design, Range, Spacing, range_values};
use crate::scenario::raw::{KeyTable, Leaf, leaf_table, parse_raw};
use crate::scenario::{ScenarioError, number};
use std::path::{Path, PathBuf};
use toml::Value;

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

/// Which solvers every run uses: the one selection enum of `run --solver`.
pub use crate::solver::Solvers;

/// How a parameter's values were given.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// `values = [...]` (grid only).
    List(Vec<f64>),
    /// `from`, `to`, and under a grid `steps`; `spacing`.
    Range {
        /// `from`: the range's first value.
        from: f64,
        /// `to`: the range's last value.
        to: f64,
        /// `steps`: the number of values, under a grid.
        steps: Option<u64>,
        /// `spacing`: how the values between are spaced.
        spacing: Spacing,
    },
}

/// One `[[parameter]]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// The scenario key by its dotted path, or `panel.<name>.dx_m` / `dy_m`.
    pub key: String,
    /// The values it takes.
    pub values: Values,
}

/// A sweep file, checked against the sweep's rules.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepFile {
    /// The file, as the user named it.
    pub path: PathBuf,
    /// The sweep's `name`: its output folder under `<out>`.
    pub name: String,
    /// `base` as written.
    pub base: String,
    /// `base` relative to the sweep file's folder.
    pub base_path: PathBuf,
    /// `solvers`: which solvers each run runs.
    pub solvers: Solvers,
    /// The `[[parameter]]` tables, in file order.
    pub parameters: Vec<Parameter>,
    /// Which values the runs take.
    pub design: Design,
}

/// A sweep file as written.
#[derive(Clone, Debug, Default, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawSweep {
    /// The sweep's name, which names its output folder. Required.
    #[serde(default)]
    pub name: Option<Leaf>,
    /// The scenario file every run varies, relative to the sweep file. Required.
    #[serde(default)]
    pub base: Option<Leaf>,
    /// "analytic" (default), "engine" or "both".
    #[serde(default)]
    pub solvers: Option<Leaf>,
    /// "grid" (default: every combination) or "latin_hypercube".
    #[serde(default)]
    pub design: Option<Leaf>,
    /// latin_hypercube: the number of runs, 1 to 1e8.
    #[serde(default)]
    pub samples: Option<Leaf>,
    /// latin_hypercube: the generator's seed, a whole number >= 0. Default 0.
    #[serde(default)]
    pub seed: Option<Leaf>,
    /// One table per varied key, 1 to 32.
    #[serde(default)]
    pub parameter: Option<Vec<RawParameter>>,
}

impl RawSweep {
    /// The top-level keys a sweep file may hold.
    pub const KEYS: &'static [&'static str] = &[
        "name",
        "base",
        "solvers",
        "design",
        "samples",
        "seed",
        "parameter",
    ];

    /// The keys the table at `table` allows (`""`: the top level).
    pub fn keys_of(table: &str) -> Option<Vec<&'static str>> {
        match table {
            "" => Some(Self::KEYS.to_vec()),
            "parameter" => Some(RawParameter::KEYS.to_vec()),
            _ => None,
        }
    }
}

leaf_table! {
    /// One `[[parameter]]`.
    RawParameter {
        /// The scenario key by its dotted path, or `panel.<name>.dx_m` / `dy_m`.
        key,
        /// Grid only: an explicit list of 1 to 1e6 finite numbers.
        values,
        /// The range's first end.
        from,
        /// The range's last end.
        to,
        /// Grid range: the number of values from `from` to `to` inclusive, 2 to 1e6.
        steps,
        /// "linear" (default) or "log".
        spacing,
    }
}

fn value(leaf: &Option<Leaf>) -> Option<&Value> {
    leaf.as_ref().map(|l| &l.value)
}

fn show(value: &Value) -> String {
    match value {
        Value::String(s) => format!("{s:?}"),
        Value::Float(x) => number(*x),
        Value::Table(_) => "a table".to_owned(),
        other => quoted(&other.to_string()),
    }
}

/// `text`, cut: a long list must not fill the screen.
pub(crate) fn quoted(text: &str) -> String {
    crate::scenario::quoted(text)
}

/// Reads a text file of at most `cap` bytes (so `/dev/zero` cannot grow
/// memory without bound), a regular file only.
pub(crate) fn read_capped(path: &Path, cap: u64) -> Result<String, std::io::Error> {
    crate::io::read_capped_text(path, cap)
}

impl SweepFile {
    /// Reads and checks a sweep file.
    pub fn load(path: &Path) -> Result<SweepFile, SweepError> {
        let text = read_capped(path, MAX_SWEEP_BYTES).map_err(|source| {
            SweepError::File(ScenarioError::Read {
                file: path.to_owned(),
                what: "the sweep file",
                source,
            })
        })?;
        SweepFile::parse(&text, path)
    }

    /// Parses and checks sweep text; `path` names it and anchors `base`.
    pub fn parse(text: &str, path: &Path) -> Result<SweepFile, SweepError> {
        // the same shape errors, and messages, as a scenario file's
        let raw: RawSweep = parse_raw(text, RawSweep::keys_of, "parameter")
            .map_err(|e| SweepError::File(e.of_scenario(path)))?;
        Reader { file: path }.sweep(&raw)
    }
}

struct Reader<'a> {
    file: &'a Path,
}

impl Reader<'_> {
    fn invalid(&self, key: &str, value: &Value, rule: impl Into<String>) -> SweepError {
        SweepError::File(ScenarioError::Invalid {
            file: self.file.to_owned(),
            key: key.to_owned(),
            value: show(value),
            rule: rule.into(),
        })
    }

    fn string<'t>(&self, leaf: &'t Option<Leaf>, key: &str) -> Result<Option<&'t str>, SweepError> {
        match value(leaf) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(v) => Err(self.invalid(key, v, "must be a string")),
        }
    }

    fn required_string<'t>(
        &self,
        leaf: &'t Option<Leaf>,
        key: &str,
        rule: &str,
    ) -> Result<&'t str, SweepError> {
        self.string(leaf, key)?.ok_or_else(|| {
            SweepError::File(ScenarioError::Missing {
                file: self.file.to_owned(),
                key: key.to_owned(),
                rule: rule.to_owned(),
            })
        })
    }

    fn integer(
        &self,
        leaf: &Option<Leaf>,
        key: &str,
        lo: u64,
        hi: u64,
    ) -> Result<Option<u64>, SweepError> {
        match value(leaf) {
            None => Ok(None),
            Some(Value::Integer(i)) if *i >= 0 && (lo..=hi).contains(&(*i as u64)) => {
                Ok(Some(*i as u64))
            }
            Some(v) => {
                Err(self.invalid(key, v, format!("must be a whole number from {lo} to {hi}")))
            }
        }
    }

    fn sweep(&self, raw: &RawSweep) -> Result<SweepFile, SweepError> {
        let name = self.required_string(
            &raw.name,
            "name",
            "the sweep's name, which names its output folder",
        )?;
        if let Err(rule) = name_rule(name) {
            return Err(self.invalid("name", &raw.name.as_ref().expect("given").value, rule));
        }
        let base = self.required_string(
            &raw.base,
            "base",
            "the scenario file every run varies, relative to this file",
        )?;
        let base_path = self
            .file
            .parent()
            .unwrap_or_else(|| Path::new(""))
            .join(base);
        let solvers = match self.string(&raw.solvers, "solvers")? {
            None | Some("analytic") => Solvers::Analytic,
            Some("engine") => Solvers::Engine,
            Some("both") => Solvers::Both,
            Some(_) => {
                return Err(self.invalid(
                    "solvers",
                    value(&raw.solvers).expect("given"),
                    "must be \"analytic\" (the default), \"engine\" or \"both\"",
                ));
            }
        };
        let lhs = match self.string(&raw.design, "design")? {
            None | Some("grid") => false,
            Some("latin_hypercube") => true,
            Some(_) => {
                return Err(self.invalid(
                    "design",
                    value(&raw.design).expect("given"),
                    "must be \"grid\" (the default: every combination) or \"latin_hypercube\"",
                ));
            }
        };
        let samples = self.integer(&raw.samples, "samples", 1, MAX_RUNS)?;
        let seed = self.integer(&raw.seed, "seed", 0, i64::MAX as u64)?;
        if !lhs {
            for (key, leaf) in [("samples", &raw.samples), ("seed", &raw.seed)] {
                if let Some(v) = value(leaf) {
                    return Err(self.invalid(
                        key,
                        v,
                        "applies to design = \"latin_hypercube\" only; a grid runs every combination of the values",
                    ));
                }
            }
        }
        let items = match &raw.parameter {
            None => {
                return Err(SweepError::File(ScenarioError::Missing {
                    file: self.file.to_owned(),
                    key: "parameter".to_owned(),
                    rule: "at least one [[parameter]] table, each with a `key`".to_owned(),
                }));
            }
            Some(items) => items,
        };
        if items.is_empty() || items.len() > MAX_PARAMETERS {
            let tables = Value::Array(vec![Value::Table(toml::Table::new()); items.len()]);
            return Err(self.invalid(
                "parameter",
                &tables,
                format!("must hold 1 to {MAX_PARAMETERS} [[parameter]] tables"),
            ));
        }
        let mut parameters: Vec<Parameter> = Vec::new();
        for (index, t) in items.iter().enumerate() {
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
            let samples = samples.ok_or_else(|| {
                SweepError::File(ScenarioError::Missing {
                    file: self.file.to_owned(),
                    key: "samples".to_owned(),
                    rule: format!(
                        "design = \"latin_hypercube\" needs the number of runs, 1 to {MAX_RUNS}"
                    ),
                })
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
                return Err(SweepError::File(ScenarioError::Invalid {
                    file: self.file.to_owned(),
                    key: "parameter".to_owned(),
                    value: format!("{} values", counts.join(" × ")),
                    rule: format!(
                        "the grid would hold more than {MAX_RUNS} runs, the most a sweep may hold: use fewer steps, or design = \"latin_hypercube\""
                    ),
                }));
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

    fn parameter(
        &self,
        index: usize,
        t: &RawParameter,
        lhs: bool,
    ) -> Result<Parameter, SweepError> {
        let key_name = match value(&t.key) {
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
        match value(&t.key) {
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
        let number = |name: &str, leaf: &Option<Leaf>| -> Result<Option<f64>, SweepError> {
            match value(leaf) {
                None => Ok(None),
                Some(Value::Float(x)) if x.is_finite() => Ok(Some(*x)),
                Some(Value::Integer(i)) => Ok(Some(*i as f64)),
                Some(v) => Err(fail(format!(
                    "`{name}` = {}: must be a finite number",
                    show(v)
                ))),
            }
        };
        let (from, to) = (number("from", &t.from)?, number("to", &t.to)?);
        let spacing = match value(&t.spacing) {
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
        if let Some(values) = value(&t.values) {
            if lhs {
                return Err(fail(
                    "`values` applies to a grid only: under design = \"latin_hypercube\" give the range by `from` and `to`".to_owned(),
                ));
            }
            if let Some(other) = ["from", "to", "steps", "spacing"]
                .into_iter()
                .find(|k| t.get(k).is_some())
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
            if let Some(v) = value(&t.steps) {
                return Err(fail(format!(
                    "`steps` = {}: applies to a grid only; under design = \"latin_hypercube\" the top-level `samples` sets the number of runs",
                    show(v)
                )));
            }
            None
        } else {
            match value(&t.steps) {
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
