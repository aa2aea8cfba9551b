//! The scenario file as written: serde structs that deny unknown keys, one
//! per table, each key a [`Leaf`] (its TOML value and its place in the
//! file). [`super::Scenario::from_raw`] turns a [`RawScenario`] into a [`super::Scenario`];
//! a sweep sets a [`Leaf`] by its dotted path ([`RawScenario::set`])
//! and validates again, with no TOML text written or parsed.
//!
//! Each key is written once, here: its field (the name in the file), its
//! doc comment (unit, default and rule), which `keys::reference_markdown`
//! turns into `docs/reference/scenario-keys.md`, and its place in
//! [`RawScenario::set`]. A value's type is checked by the validation,
//! which knows the rule to name (a string where a number is wanted is
//! "`vehicle.mass_kg` = "heavy": must be a number", not a serde message).

use super::ScenarioError;
use super::reader::line_column;
use serde::{Deserialize, Serialize};
use std::ops::Range;
use std::path::Path;

/// One value as the file gives it, or as a sweep set it.
#[derive(Clone, Debug, PartialEq)]
pub struct Leaf {
    /// The value, of whatever TOML type the file gave.
    pub value: toml::Value,
    /// Its byte range in the scenario file; `None` for a value a sweep set.
    pub span: Option<Range<usize>>,
}

impl Leaf {
    /// A number set by a sweep: whole numbers as integers (an integer is
    /// taken wherever a number is wanted, and integer keys such as
    /// `engine.substeps` need one), everything else as a float.
    pub fn number(value: f64) -> Leaf {
        const EXACT: f64 = 9_007_199_254_740_992.0; // 2^53
        let value = if value.fract() == 0.0
            && value.abs() <= EXACT
            && !(value == 0.0 && value.is_sign_negative())
        {
            toml::Value::Integer(value as i64)
        } else {
            toml::Value::Float(value)
        };
        Leaf { value, span: None }
    }
}

impl<'de> Deserialize<'de> for Leaf {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Leaf, D::Error> {
        let spanned = toml::Spanned::<toml::Value>::deserialize(d)?;
        Ok(Leaf {
            span: Some(spanned.span()),
            value: spanned.into_inner(),
        })
    }
}

impl Serialize for Leaf {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.value.serialize(s)
    }
}

/// One table's keys and their documentation, for messages and the key
/// reference.
pub trait KeyTable {
    /// The keys the table allows, in the order of the reference.
    const KEYS: &'static [&'static str];
    /// Each key's doc comment (unit, default, rule), in the order of `KEYS`.
    const DOCS: &'static [&'static str];
    /// The value at `key`, when the table knows the key.
    fn leaf_mut(&mut self, key: &str) -> Option<&mut Option<Leaf>>;
    /// The value the file gives at `key`, if any.
    fn get(&self, key: &str) -> Option<&Leaf>;
}

/// A table whose every key is a [`Leaf`]: its struct, its `KEYS` and `DOCS`
/// from the fields' names and doc comments, and `leaf_mut`.
macro_rules! leaf_table {
    ($(#[doc = $tdoc:literal])* $name:ident { $($(#[doc = $doc:literal])* $field:ident,)* }) => {
        $(#[doc = $tdoc])*
        #[derive(Clone, Debug, Default, PartialEq, ::serde::Deserialize, ::serde::Serialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $(
                $(#[doc = $doc])*
                #[serde(default, skip_serializing_if = "Option::is_none")]
                pub $field: Option<$crate::scenario::raw::Leaf>,
            )*
        }

        impl $crate::scenario::raw::KeyTable for $name {
            const KEYS: &'static [&'static str] = &[$(stringify!($field)),*];
            const DOCS: &'static [&'static str] = &[$(concat!($($doc, "\n"),*)),*];
            fn leaf_mut(&mut self, key: &str) -> Option<&mut Option<$crate::scenario::raw::Leaf>> {
                match key {
                    $(stringify!($field) => Some(&mut self.$field),)*
                    _ => None,
                }
            }
            fn get(&self, key: &str) -> Option<&$crate::scenario::raw::Leaf> {
                match key {
                    $(stringify!($field) => self.$field.as_ref(),)*
                    _ => None,
                }
            }
        }
    };
}
pub(crate) use leaf_table;

leaf_table! {
    /// `[vehicle]`: body 1 (car, legs and pelvis).
    RawVehicle {
        /// kg. Required without `[pulse]`, refused with one. From 0.001 to 1e18: the
        /// engine treats a heavier body as immovable.
        mass_kg,
        /// N/m, the front structure's linear spring. Required without `[pulse]`,
        /// refused with one. > 0 and at most 1e15.
        front_stiffness_n_per_m,
        /// N·s/m, c01: the front structure's damper beside its spring, force
        /// −c01·v1. Default 0 (the paper's model); refused with `[pulse]`.
        /// Finite, >= 0.
        front_damping_n_s_per_m,
        /// m/s, the speed at t = 0, when car and occupant move together. Required.
        /// From -100 to 100.
        speed_m_per_s,
    }
}

leaf_table! {
    /// `[occupant]`: body 2 (torso) and body 3 (neck and head), every key required.
    RawOccupant {
        /// kg. From 0.001 to 1e18.
        torso_mass_kg,
        /// m, hip to neck. From 0.001 to 100.
        torso_length_m,
        /// kg. From 0.001 to 1e18.
        head_mass_kg,
        /// m, neck to the head's centre of mass. From 0.001 to 100.
        head_length_m,
        /// N·m/rad, the hip's torsion spring. > 0 and at most 1e15.
        hip_stiffness_n_m_per_rad,
        /// N·m/rad, the neck's torsion spring. > 0 and at most 1e15.
        neck_stiffness_n_m_per_rad,
        /// N·m·s/rad, c12: the hip's damper beside its spring, moment −c12·ω2
        /// on the torso. Default 0 (the paper's model). Finite, >= 0.
        hip_damping_n_m_s_per_rad,
        /// N·m·s/rad, c23: the neck's damper beside its spring, moment
        /// −c23·(ω3 − ω2) on the head and its reaction on the torso. Default 0
        /// (the paper's model). Finite, >= 0.
        neck_damping_n_m_s_per_rad,
    }
}

leaf_table! {
    /// `[initial]`: the state at t = 0 besides body 1's speed.
    RawInitial {
        /// m, body 1's displacement. Default 0; from -100 to 100.
        x1_m,
        /// rad, the torso's angle from upright. Default 0; from -1000 to 1000.
        theta2_rad,
        /// rad, the head's angle from upright. Default 0; from -1000 to 1000.
        theta3_rad,
        /// rad/s, the torso's rate. Default 0; from -1000 to 1000.
        omega2_rad_per_s,
        /// rad/s, the head's rate. Default 0; from -1000 to 1000.
        omega3_rad_per_s,
    }
}

leaf_table! {
    /// `[environment]`.
    RawEnvironment {
        /// m/s². Default 9.81 (the paper's); from 0 to 1000.
        gravity_m_per_s2,
    }
}

leaf_table! {
    /// `[simulation]`: the time span and the output sampling.
    RawSimulation {
        /// s, the run's end. Required; from 1e-6 to 10000.
        t_end_s,
        /// s, the interval of the written histories. Default 1e-4 (10 kHz); from 1e-9
        /// to 10000, at most `t_end_s`, at most 1e7 rows; under a `[contact]` law p/q
        /// of 1e-4 s with q at most 100.
        output_interval_s,
        /// true or false: end both runs at the head's first contact with a panel.
        /// Default false; refused under a `[contact]` law.
        stop_at_contact,
    }
}

leaf_table! {
    /// `[analytic]`: how the analytic solver integrates the equations of motion.
    RawAnalytic {
        /// "rk4" (fixed step `dt_s`) or "dop853" (adaptive, `rtol` and `atol`). Default:
        /// RK4 when `dt_s` is given, DOP853 when `rtol` or `atol` is, else DOP853.
        method,
        /// s, RK4's step. Default 1e-4 (at most `t_end_s`); from 1e-9 to 10000, at most
        /// `simulation.t_end_s`; refused with method = "dop853".
        dt_s,
        /// DOP853's relative tolerance. Default 1e-11; from 1e-14 to 1e-2; refused with
        /// method = "rk4".
        rtol,
        /// DOP853's absolute tolerance. Default 1e-13; from 1e-16 to 1; refused with
        /// method = "rk4".
        atol,
    }
}

leaf_table! {
    /// `[engine]`: the Rapier cross-check.
    RawEngine {
        /// s, Rapier's step. Default 1e-4, or 1.25e-5 under a `[contact]` law (at most
        /// `t_end_s`); from 1e-9 to 10000, at most `simulation.t_end_s`.
        dt_s,
        /// Solver substeps per step, a whole number. Default 4, or 1 under a
        /// `[contact]` law; from 1 to 64.
        substeps,
        /// true or false: combine runs at dt and dt/2 as 2·y(dt/2) − y(dt). Default true.
        richardson,
    }
}

leaf_table! {
    /// `[head]`: the head as a circle on body 3; required with `[[panel]]`.
    RawHead {
        /// m. Required; from 0.001 to 10.
        radius_m,
        /// m, from the neck along body 3. Required; from 0 to `occupant.head_length_m`.
        center_from_neck_m,
    }
}

leaf_table! {
    /// `[[panel]]`: a convex polygon fixed to body 1 (x forward, y up, origin at the hip).
    RawPanel {
        /// The panel's name, unique in the scenario. Required; 1 to 64 characters, not
        /// all blank, only ASCII letters, digits, space, '-', '_' and '.'.
        name,
        /// m, the corners `[[x, y], ...]` in body 1's frame. Required; 3 to 1000 finite
        /// points of a convex polygon, none the same, each within 100 m of the hip in x
        /// and y, clear of the occupant at t = 0. At most 100 panels.
        points_m,
    }
}

leaf_table! {
    /// `[contact]`: the compliant head–panel law; needs a `[[panel]]`.
    RawContact {
        /// N/m^exponent. Required; > 0 and at most 1e15.
        stiffness_n_per_m,
        /// The force's power of the penetration. Default 1; from 1 to 10.
        exponent,
        /// N·s/m. Default 0; from 0 to 1e12.
        damping_n_s_per_m,
        /// The unloading force's fraction of the loading one. Default 1; in (0, 1].
        unloading,
        /// Coulomb friction coefficient. Default 0; from 0 to 10.
        friction,
    }
}

leaf_table! {
    /// `[pulse]`: body 1's motion prescribed by the car's deceleration.
    RawPulse {
        /// "half_sine", "haversine", "trapezoid" or "table". Required.
        shape,
        /// g (9.80665 m/s²). half_sine, haversine, trapezoid: exactly one of this and
        /// `peak_deceleration_m_per_s2`; > 0 and at most 1000.
        peak_deceleration_g,
        /// m/s². half_sine, haversine, trapezoid: exactly one of this and
        /// `peak_deceleration_g`; > 0 and at most 1e4.
        peak_deceleration_m_per_s2,
        /// s. half_sine, haversine: required; > 0 and at most 10.
        duration_s,
        /// s. trapezoid: required, from 0 to 10.
        rise_s,
        /// s. trapezoid: required, from 0 to 10; rise + plateau + fall > 0.
        plateau_s,
        /// s. trapezoid: required, from 0 to 10.
        fall_s,
        /// table: required, a CSV file (`t_s` and the column) or an ISO-MME dataset
        /// (`.mme`), relative to the scenario file.
        file,
        /// table: the column or channel. Default `a1_m_per_s2` (a CSV) or
        /// `10VEHC0000CGACX0` (a dataset).
        column,
        /// table, CSV only: "m_per_s2" (default) or "g".
        unit,
        /// table: "none" (default) or a channel class filtering the column first: 60,
        /// 180, 600 or 1000.
        cfc,
    }
}

leaf_table! {
    /// `[tolerance]`: what `occupant check` accepts between the engine and the
    /// analytic solver.
    RawTolerance {
        /// A table of bounds per channel (by column name, in its unit), e.g.
        /// `{ head_a_g = 0.5 }`; each overrides its own channel's default (x1_m 1e-4,
        /// v1_m_per_s 5e-3, theta2_rad 2e-4, theta3_rad 5e-4); > 0.
        max_abs,
        /// Every other channel's bound on max |difference| / max |reference|. Default
        /// 5e-4; > 0.
        max_rel_to_peak,
        /// s, |first contact time difference|. Default 1e-5; > 0.
        contact_time_s,
        /// |closing speed difference| / reference. Default 2e-3; > 0.
        closing_speed_rel,
        /// Least ISO/TS 18571 overall rating of every rated channel. Default 0.94; from
        /// 0 to 1.
        iso18571_min,
        /// Under a `[contact]` law: |HIC15 and HIC36 difference| / reference. Default
        /// 0.02; > 0.
        hic_rel,
        /// |peak head acceleration difference| / reference. Default 0.02; > 0.
        peak_head_accel_rel,
        /// s, |contact duration difference|. Default 1e-4; > 0.
        contact_duration_s,
        /// true or false: a candidate that does not cover the reference's span is a
        /// note, not a failure. Default false.
        allow_partial,
    }
}

/// A whole scenario file as written.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawScenario {
    /// The output folder's name. Required; 1 to 64 characters, only letters, digits,
    /// '-' and '_'.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<Leaf>,
    /// Free text for reports. Optional.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<Leaf>,
    /// `[vehicle]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<RawVehicle>,
    /// `[occupant]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub occupant: Option<RawOccupant>,
    /// `[initial]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<RawInitial>,
    /// `[environment]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub environment: Option<RawEnvironment>,
    /// `[simulation]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub simulation: Option<RawSimulation>,
    /// `[analytic]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub analytic: Option<RawAnalytic>,
    /// `[engine]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub engine: Option<RawEngine>,
    /// `[head]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub head: Option<RawHead>,
    /// The `[[panel]]` tables.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub panel: Option<Vec<RawPanel>>,
    /// `[tolerance]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<RawTolerance>,
    /// `[contact]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<RawContact>,
    /// `[pulse]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pulse: Option<RawPulse>,
}

impl RawScenario {
    /// The top-level keys a file may hold.
    pub const KEYS: &'static [&'static str] = &[
        "name",
        "description",
        "vehicle",
        "occupant",
        "initial",
        "environment",
        "simulation",
        "analytic",
        "engine",
        "head",
        "panel",
        "tolerance",
        "contact",
        "pulse",
    ];

    /// The keys the table at `table` (a top-level key; `tolerance.max_abs`)
    /// allows, for messages; `None` when there is no such table.
    pub fn keys_of(table: &str) -> Option<Vec<&'static str>> {
        Some(match table {
            "" => Self::KEYS.to_vec(),
            "vehicle" => RawVehicle::KEYS.to_vec(),
            "occupant" => RawOccupant::KEYS.to_vec(),
            "initial" => RawInitial::KEYS.to_vec(),
            "environment" => RawEnvironment::KEYS.to_vec(),
            "simulation" => RawSimulation::KEYS.to_vec(),
            "analytic" => RawAnalytic::KEYS.to_vec(),
            "engine" => RawEngine::KEYS.to_vec(),
            "head" => RawHead::KEYS.to_vec(),
            "panel" => RawPanel::KEYS.to_vec(),
            "tolerance" => RawTolerance::KEYS.to_vec(),
            "tolerance.max_abs" => crate::history::Channel::ALL
                .iter()
                .map(|c| c.name())
                .collect(),
            "contact" => RawContact::KEYS.to_vec(),
            "pulse" => RawPulse::KEYS.to_vec(),
            _ => return None,
        })
    }

    /// The value at a dotted path of one table and one key
    /// (`occupant.neck_stiffness_n_m_per_rad`, `tolerance.max_abs.head_a_g`);
    /// `Ok(None)` when the file leaves the key out. `Err` holds the unknown
    /// key's dotted path and the keys allowed beside it.
    pub fn leaf(&self, path: &[&str]) -> Result<Option<Leaf>, (String, String)> {
        let mut copy = self.clone();
        Ok(match copy.slot(path)? {
            Slot::Leaf(leaf) => leaf.clone(),
            Slot::Channel(map, channel) => map.get(&channel).map(|value| Leaf {
                value: value.clone(),
                span: None,
            }),
        })
    }

    /// Sets the value at a dotted path (see [`leaf`](Self::leaf)), making
    /// the table when the file left it out.
    pub fn set(&mut self, path: &[&str], value: Leaf) -> Result<(), (String, String)> {
        match self.slot(path)? {
            Slot::Leaf(leaf) => *leaf = Some(value),
            Slot::Channel(map, channel) => {
                map.insert(channel, value.value);
            }
        }
        Ok(())
    }

    fn slot(&mut self, path: &[&str]) -> Result<Slot<'_>, (String, String)> {
        fn of<'a, T: KeyTable + Default>(table: &'a mut Option<T>, key: &str) -> Option<Slot<'a>> {
            table
                .get_or_insert_with(T::default)
                .leaf_mut(key)
                .map(Slot::Leaf)
        }
        // the unknown key is the first part of the path below the deepest
        // table the scenario knows
        let unknown = |path: &[&str]| {
            (0..path.len())
                .rev()
                .find_map(|i| {
                    let allowed = Self::keys_of(&path[..i].join("."))?;
                    Some((path[..=i].join("."), allowed.join(", ")))
                })
                .unwrap_or_default()
        };
        let found = match path {
            ["name"] => Some(Slot::Leaf(&mut self.name)),
            ["description"] => Some(Slot::Leaf(&mut self.description)),
            ["vehicle", k] => of(&mut self.vehicle, k),
            ["occupant", k] => of(&mut self.occupant, k),
            ["initial", k] => of(&mut self.initial, k),
            ["environment", k] => of(&mut self.environment, k),
            ["simulation", k] => of(&mut self.simulation, k),
            ["analytic", k] => of(&mut self.analytic, k),
            ["engine", k] => of(&mut self.engine, k),
            ["head", k] => of(&mut self.head, k),
            ["contact", k] => of(&mut self.contact, k),
            ["pulse", k] => of(&mut self.pulse, k),
            ["tolerance", "max_abs", channel]
                if crate::history::Channel::ALL
                    .iter()
                    .any(|c| c.name() == *channel) =>
            {
                let max_abs = &mut self
                    .tolerance
                    .get_or_insert_with(RawTolerance::default)
                    .max_abs;
                let leaf = max_abs.get_or_insert_with(|| Leaf {
                    value: toml::Value::Table(toml::Table::new()),
                    span: None,
                });
                // a max_abs that is no table is the validation's to refuse
                match &mut leaf.value {
                    toml::Value::Table(map) => Some(Slot::Channel(map, (*channel).to_owned())),
                    _ => None,
                }
            }
            ["tolerance", k] => of(&mut self.tolerance, k),
            _ => None,
        };
        found.ok_or_else(|| unknown(path))
    }
}

/// Where a dotted path's value lives.
enum Slot<'a> {
    Leaf(&'a mut Option<Leaf>),
    Channel(&'a mut toml::Table, String),
}

impl RawScenario {
    /// Parses scenario text into its raw structs; `file` names it in errors.
    /// A syntax error, an unknown key or a table of the wrong shape is an
    /// error naming the file and its line and column (the key and the keys
    /// allowed beside an unknown one); values are checked by the validation.
    pub fn parse(text: &str, file: &Path) -> Result<RawScenario, ScenarioError> {
        parse_raw(text, RawScenario::keys_of, "panel").map_err(|e| e.of_scenario(file))
    }
}

/// What keeps a TOML file from its raw structs, before any value is
/// checked (the scenario and the sweep file alike).
#[derive(Debug, PartialEq)]
pub enum ShapeError {
    /// Not TOML.
    Syntax {
        line: usize,
        column: usize,
        message: String,
    },
    /// A key the table does not allow.
    UnknownKey { key: String, allowed: String },
    /// A table (or array of tables) given as something else.
    Invalid {
        line: usize,
        column: usize,
        key: String,
        value: String,
        rule: String,
    },
}

impl ShapeError {
    /// As an error of the scenario `file`.
    pub fn of_scenario(self, file: &Path) -> ScenarioError {
        let file = file.to_owned();
        match self {
            ShapeError::Syntax {
                line,
                column,
                message,
            } => ScenarioError::Syntax {
                file,
                line,
                column,
                message,
            },
            ShapeError::UnknownKey { key, allowed } => {
                ScenarioError::UnknownKey { file, key, allowed }
            }
            ShapeError::Invalid {
                line,
                column,
                key,
                value,
                rule,
            } => ScenarioError::InvalidAt {
                file,
                line,
                column,
                key,
                value,
                rule,
            },
        }
    }
}

/// Parses `text` into the raw structs `T`. `keys_of` names the keys each
/// table allows (by dotted path, `""` the top level) for an unknown key's
/// message; `array` is the top-level key that holds an array of tables.
pub fn parse_raw<T: serde::de::DeserializeOwned>(
    text: &str,
    keys_of: fn(&str) -> Option<Vec<&'static str>>,
    array: &str,
) -> Result<T, ShapeError> {
    let root = toml::de::DeTable::parse(text).map_err(|e| {
        let (line, column) = e
            .span()
            .map_or((1, 1), |span| line_column(text, span.start));
        ShapeError::Syntax {
            line,
            column,
            message: e.message().trim().to_owned(),
        }
    })?;
    let de = toml::de::Deserializer::from(root.clone());
    T::deserialize(de).map_err(|e| shape_error(&e, root.get_ref(), text, keys_of, array))
}

/// The error of a file that parses but does not fit the raw structs: an
/// unknown key, or a table (or array of tables) given as something else.
fn shape_error(
    e: &toml::de::Error,
    root: &toml::de::DeTable<'_>,
    text: &str,
    keys_of: fn(&str) -> Option<Vec<&'static str>>,
    array: &str,
) -> ShapeError {
    let at = e.span().map_or(0, |s| s.start);
    let (line, column) = line_column(text, at);
    let mut path = Vec::new();
    path_at(root, at, &mut path);
    let key = path
        .iter()
        .map(|p| match p {
            Part::Key(k) => format!(".{k}"),
            Part::Index(i) => format!("[{i}]"),
        })
        .collect::<String>()
        .trim_start_matches('.')
        .to_owned();
    let message = e.message();
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let name = rest.split('`').next().unwrap_or_default();
        // the key's table: the path without its last key (and index)
        let table: Vec<&str> = path
            .iter()
            .filter_map(|p| match p {
                Part::Key(k) => Some(k.as_str()),
                Part::Index(_) => None,
            })
            .collect();
        let table = table
            .split_last()
            .map_or(String::new(), |(_, t)| t.join("."));
        let key = if key.ends_with(name) {
            key
        } else if key.is_empty() {
            name.to_owned()
        } else {
            format!("{key}.{name}")
        };
        return ShapeError::UnknownKey {
            key,
            allowed: keys_of(&table).map(|k| k.join(", ")).unwrap_or_default(),
        };
    }
    let top = match path.first() {
        Some(Part::Key(k)) => k.as_str(),
        _ => "",
    };
    let rule = if top == array {
        format!("must be an array of tables ([[{array}]])")
    } else if path.len() == 1 && keys_of(top).is_some() {
        "must be a table".to_owned()
    } else {
        message.trim().to_owned()
    };
    // as the user wrote it: the value's text, cut
    let value = e
        .span()
        .and_then(|s| text.get(s))
        .map_or_else(String::new, |v| super::error::shown(v.trim()));
    let key = if top == array { array.to_owned() } else { key };
    ShapeError::Invalid {
        line,
        column,
        key,
        value,
        rule,
    }
}

enum Part {
    Key(String),
    Index(usize),
}

/// The keys (and array indices) down to the deepest value or key whose
/// span holds `at` (tables and arrays of tables are searched whatever
/// their own span: an array of tables is spread over the file).
fn path_at(table: &toml::de::DeTable<'_>, at: usize, path: &mut Vec<Part>) {
    if let Some(found) = table_path_at(table, at) {
        path.extend(found);
    }
}

fn table_path_at(table: &toml::de::DeTable<'_>, at: usize) -> Option<Vec<Part>> {
    table.iter().find_map(|(key, value)| {
        let here = || Part::Key(key.get_ref().to_string());
        if key.span().contains(&at) {
            return Some(vec![here()]);
        }
        match value_path_at(value.get_ref(), at) {
            Some(mut below) => {
                below.insert(0, here());
                Some(below)
            }
            None => value.span().contains(&at).then(|| vec![here()]),
        }
    })
}

fn value_path_at(value: &toml::de::DeValue<'_>, at: usize) -> Option<Vec<Part>> {
    match value {
        toml::de::DeValue::Table(t) => table_path_at(t, at),
        toml::de::DeValue::Array(items) => items.iter().enumerate().find_map(|(i, v)| {
            let mut below =
                value_path_at(v.get_ref(), at).or_else(|| v.span().contains(&at).then(Vec::new))?;
            below.insert(0, Part::Index(i));
            Some(below)
        }),
        _ => None,
    }
}
