//! Varying the base scenario: a parameter's value is set on the base's raw
//! structs at its dotted key (or moves every point of a named panel), and
//! the result is validated by [`Scenario::from_raw`], the validation of any
//! scenario file, so every rule of the key reference applies to every run.
//! No TOML text is written or parsed per run.

use crate::scenario::{
    Leaf, RawScenario, Scenario, ScenarioError, TableCache, limits::MAX_SCENARIO_BYTES,
};
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// The base scenario: its raw structs, which every run varies.
#[derive(Clone, Debug)]
pub struct Base {
    /// Where it was read from; the varied scenarios' messages name it.
    pub path: PathBuf,
    /// Its text, which the raw values' spans point into.
    pub text: String,
    /// The file as its raw structs.
    pub raw: RawScenario,
    /// The file as a TOML table, which parameters are resolved against.
    pub table: Table,
    /// The table written back as TOML (no comments): what the fingerprint
    /// of the sweep covers.
    pub canonical: String,
    /// Its pulse table, read once for every run (and the digest of the
    /// bytes read, which the fingerprint takes).
    pub tables: std::sync::Arc<TableCache>,
}

impl Base {
    /// Reads the base scenario and validates it as it stands.
    pub fn load(path: &Path) -> Result<Base, ScenarioError> {
        let text = super::file::read_capped(path, MAX_SCENARIO_BYTES).map_err(|source| {
            ScenarioError::Read {
                file: path.to_owned(),
                what: "the scenario",
                source,
            }
        })?;
        // the scenario's own reader reports syntax and rules with lines
        let raw = RawScenario::parse(&text, path)?;
        let tables = std::sync::Arc::new(TableCache::default());
        Scenario::from_raw_with(&raw, path, Some(&text), Some(&tables))?;
        let table: Table = text
            .parse()
            .expect("the scenario parser accepted this TOML");
        let canonical = toml::to_string(&table).expect("a TOML table serializes");
        Ok(Base {
            path: path.to_owned(),
            text,
            raw,
            table,
            canonical,
            tables,
        })
    }

    /// The base's raw structs with `values[i]` set at `targets[i]`.
    pub fn varied(&self, targets: &[Target], values: &[f64]) -> Result<RawScenario, ScenarioError> {
        let mut raw = self.raw.clone();
        for (target, value) in targets.iter().zip(values) {
            target
                .apply(&mut raw, *value)
                .map_err(|(key, allowed)| ScenarioError::UnknownKey {
                    file: self.path.clone(),
                    key,
                    allowed,
                })?;
        }
        Ok(raw)
    }

    /// The base with `values[i]` set at `targets[i]`, validated.
    pub fn vary(&self, targets: &[Target], values: &[f64]) -> Result<Scenario, ScenarioError> {
        Scenario::from_raw_with(
            &self.varied(targets, values)?,
            &self.path,
            Some(&self.text),
            Some(&self.tables),
        )
    }

    /// The varied scenario as TOML text, for `occupant run` on one run:
    /// the base with the varied keys set, nothing else changed, so the run
    /// plan (analytic method, steps, tolerances, output grid) is the one
    /// `occupant run` resolves from that text, to the bit.
    pub fn varied_text(&self, targets: &[Target], values: &[f64]) -> Result<String, ScenarioError> {
        let raw = self.varied(targets, values)?;
        Ok(toml::to_string(&raw).expect("a raw scenario serializes"))
    }
}

/// Where a parameter's value goes.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// A key by its path of tables: `["occupant", "head_mass_kg"]`.
    Key(Vec<String>),
    /// `panel.<name>.dx_m` / `dy_m`: every point of the `index`-th
    /// `[[panel]]` moves by the value along `axis` (0: x, 1: y).
    PanelShift {
        /// The panel's position among the `[[panel]]` tables, from 0.
        index: usize,
        /// The axis it moves along: 0 for x, 1 for y.
        axis: usize,
    },
}

fn kind(value: &Value) -> &'static str {
    match value {
        Value::String(_) => "a string",
        Value::Integer(_) | Value::Float(_) => "a number",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

impl Target {
    /// Where `key` points in the base scenario; the rule it breaks
    /// otherwise. A key the base leaves out (an optional key at its
    /// default) is allowed here: whether the scenario knows it is the
    /// scenario parser's to say.
    pub fn resolve(key: &str, base: &Table) -> Result<Target, String> {
        if let Some(rest) = key.strip_prefix("panel.") {
            let rule = "a panel is moved by `panel.<name>.dx_m` or `panel.<name>.dy_m`";
            let Some((name, what)) = rest.rsplit_once('.') else {
                return Err(rule.to_owned());
            };
            let axis = match what {
                "dx_m" => 0,
                "dy_m" => 1,
                _ => return Err(format!("`{what}`: {rule}")),
            };
            let names: Vec<&str> = match base.get("panel") {
                Some(Value::Array(panels)) => panels
                    .iter()
                    .map(|p| p.get("name").and_then(Value::as_str).unwrap_or(""))
                    .collect(),
                _ => Vec::new(),
            };
            return match names.iter().position(|n| *n == name) {
                Some(index) => Ok(Target::PanelShift { index, axis }),
                None if names.is_empty() => Err(format!(
                    "the base scenario has no panels, so there is no panel {name:?} to move"
                )),
                None => Err(format!(
                    "the base scenario has no panel named {name:?} (its panels: {})",
                    names
                        .iter()
                        .map(|n| format!("{n:?}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )),
            };
        }
        let path: Vec<String> = key.split('.').map(str::to_owned).collect();
        if path.iter().any(|p| p.trim().is_empty()) {
            return Err(
                "must be a scenario key by its dotted path, e.g. \"occupant.head_mass_kg\""
                    .to_owned(),
            );
        }
        let mut table = base;
        for (depth, part) in path.iter().enumerate() {
            let last = depth + 1 == path.len();
            match table.get(part) {
                None => break,
                Some(Value::Integer(_) | Value::Float(_)) if last => {}
                Some(Value::Table(t)) if !last => table = t,
                Some(other) => {
                    let at = path[..=depth].join(".");
                    return Err(if last {
                        format!(
                            "`{at}` is {} in the base scenario, not a number: only numeric keys can be varied",
                            kind(other)
                        )
                    } else {
                        format!(
                            "`{at}` is {} in the base scenario, not a table",
                            kind(other)
                        )
                    });
                }
            }
        }
        Ok(Target::Key(path))
    }

    /// Sets `value` on `raw` (resolved against the same base); `Err`
    /// names a key the scenario does not know and the keys allowed beside it.
    pub fn apply(&self, raw: &mut RawScenario, value: f64) -> Result<(), (String, String)> {
        match self {
            Target::Key(path) => {
                let path: Vec<&str> = path.iter().map(String::as_str).collect();
                raw.set(&path, Leaf::number(value))
            }
            Target::PanelShift { index, axis } => {
                let points = raw
                    .panel
                    .as_mut()
                    .and_then(|panels| panels.get_mut(*index))
                    .and_then(|panel| panel.points_m.as_mut())
                    .expect("resolved: the panel exists");
                if let Value::Array(points) = &mut points.value {
                    for point in points.iter_mut() {
                        if let Some(c) = point.as_array_mut().and_then(|xy| xy.get_mut(*axis)) {
                            let x = match c {
                                Value::Float(x) => *x,
                                Value::Integer(i) => *i as f64,
                                // the base was validated: points are numbers
                                _ => continue,
                            };
                            *c = Value::Float(x + value);
                        }
                    }
                }
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> Table {
        crate::scenario::BUILT_IN_PAPER.parse().unwrap()
    }

    fn raw() -> RawScenario {
        RawScenario::parse(crate::scenario::BUILT_IN_PAPER, Path::new("paper.toml")).unwrap()
    }

    fn value(raw: &RawScenario, path: &[&str]) -> Value {
        raw.leaf(path).unwrap().unwrap().value
    }

    #[test]
    fn a_key_is_written_at_its_dotted_path() {
        let base = paper();
        let t = Target::resolve("occupant.neck_stiffness_n_m_per_rad", &base).unwrap();
        let mut raw = raw();
        let key = ["occupant", "neck_stiffness_n_m_per_rad"];
        t.apply(&mut raw, 400.0).unwrap();
        assert_eq!(value(&raw, &key).as_integer(), Some(400));
        t.apply(&mut raw, 412.5).unwrap();
        assert_eq!(value(&raw, &key).as_float(), Some(412.5));
        // a table the base leaves out is made
        let t = Target::resolve("initial.theta2_rad", &base).unwrap();
        t.apply(&mut raw, 0.25).unwrap();
        assert_eq!(
            value(&raw, &["initial", "theta2_rad"]).as_float(),
            Some(0.25)
        );
        // a key the scenario does not know is named, with its table's keys
        let t = Target::resolve("occupant.neck_stifness", &base).unwrap();
        let (key, allowed) = t.apply(&mut raw, 1.0).unwrap_err();
        assert_eq!(key, "occupant.neck_stifness");
        assert!(allowed.contains("neck_stiffness_n_m_per_rad"), "{allowed}");
    }

    /// Pins: each run's scenario was the base's TOML table edited, written
    /// as text and parsed again; now the value is set on the base's raw
    /// structs by its dotted path and validated once, with the same result
    /// as the edited file read as any scenario.
    #[test]
    fn regress_sweep_sets_values_by_dotted_path_on_the_typed_model() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("paper.toml");
        std::fs::write(&path, crate::scenario::BUILT_IN_PAPER).unwrap();
        let base = Base::load(&path).unwrap();
        let keys = [
            "occupant.neck_stiffness_n_m_per_rad",
            "initial.theta2_rad",
            "engine.substeps",
        ];
        let targets: Vec<Target> = keys
            .iter()
            .map(|k| Target::resolve(k, &base.table).unwrap())
            .collect();
        let values = [412.5, 0.05, 2.0];
        let varied = base.vary(&targets, &values).unwrap();
        assert_eq!(varied.occupant.neck_stiffness_n_m_per_rad, 412.5);
        assert_eq!(varied.initial.theta2_rad, 0.05);
        assert_eq!(varied.engine.substeps, 2);
        // the same scenario as the file with those values written by hand
        let by_hand = crate::scenario::BUILT_IN_PAPER
            .replace(
                "neck_stiffness_n_m_per_rad = 200.0",
                "neck_stiffness_n_m_per_rad = 412.5",
            )
            .replace("substeps = 4 ", "substeps = 2 ")
            .replace(
                "[environment]",
                "[initial]\ntheta2_rad = 0.05\n\n[environment]",
            );
        let expected = Scenario::parse(&by_hand, &path).unwrap();
        assert_eq!(varied, expected);
        // a refused value names the base file, the key, the value and the rule
        let e = base.vary(&targets[..1], &[-1.0]).unwrap_err().to_string();
        assert!(
            e.contains("paper.toml") && e.contains("`occupant.neck_stiffness_n_m_per_rad` = -1"),
            "{e}"
        );
    }

    #[test]
    fn a_panel_shift_moves_every_point() {
        let base = paper();
        let t = Target::resolve("panel.instrument_panel.dx_m", &base).unwrap();
        let mut raw = raw();
        t.apply(&mut raw, -0.05).unwrap();
        let points = raw.panel.as_ref().unwrap()[0].points_m.as_ref().unwrap();
        let points = points.value.as_array().unwrap();
        let x: Vec<f64> = points.iter().map(|p| p[0].as_float().unwrap()).collect();
        assert_eq!(x, vec![0.55 - 0.05, 0.80 - 0.05, 0.80 - 0.05, 0.55 - 0.05]);
        let y: Vec<f64> = points.iter().map(|p| p[1].as_float().unwrap()).collect();
        assert_eq!(y, vec![0.20, 0.20, 0.60, 0.60], "dx leaves y alone");
    }

    #[test]
    fn keys_that_cannot_be_varied_are_refused_with_the_rule() {
        let base = paper();
        let err = Target::resolve("panel.glovebox.dx_m", &base).unwrap_err();
        assert!(err.contains("no panel named \"glovebox\""), "{err}");
        assert!(
            err.contains("\"instrument_panel\""),
            "names the panels: {err}"
        );
        let err = Target::resolve("panel.instrument_panel.dz_m", &base).unwrap_err();
        assert!(err.contains("dx_m"), "{err}");
        let err = Target::resolve("name", &base).unwrap_err();
        assert!(err.contains("a string"), "{err}");
        let err = Target::resolve("vehicle.mass_kg.x", &base).unwrap_err();
        assert!(err.contains("not a table"), "{err}");
    }
}
