//! `[pulse]`: body 1's motion prescribed by the car's deceleration, a
//! standard shape or a measured table (read by [`read_table`]).

use super::ScenarioError;
use super::limits;
use super::raw::{KeyTable, RawPulse, RawScenario};
use super::reader::{Rule, Section, field};

/// The pulse's shape, as the scenario gives it (decelerations as positive
/// peaks; the table as the car's acceleration along +x).
#[derive(Clone, Debug, PartialEq)]
pub enum PulseShape {
    /// a1 = −A·sin(πt/T) on [0, T].
    HalfSine {
        /// A, the peak deceleration \[m/s²\], positive.
        peak_m_per_s2: f64,
        /// T, the pulse's duration \[s\].
        duration_s: f64,
    },
    /// a1 = −A·(1 − cos 2πt/T)/2 on [0, T].
    Haversine {
        /// A, the peak deceleration \[m/s²\], positive.
        peak_m_per_s2: f64,
        /// T, the pulse's duration \[s\].
        duration_s: f64,
    },
    /// a linear rise to −A, a plateau, a linear fall to 0 (a zero rise or
    /// fall is a step).
    Trapezoid {
        /// A, the plateau's deceleration \[m/s²\], positive.
        peak_m_per_s2: f64,
        /// The rise's duration \[s\].
        rise_s: f64,
        /// The plateau's duration \[s\].
        plateau_s: f64,
        /// The fall's duration \[s\].
        fall_s: f64,
    },
    /// Samples (t, a1) with t strictly increasing and t₀ ≤ 0, linear
    /// between them; only t ≥ 0 is used.
    Table {
        /// The samples (t \[s\], a1 \[m/s²\]), in time order.
        samples: Vec<(f64, f64)>,
    },
}

impl PulseShape {
    /// The shape's name as written in the `[pulse]` table's `shape` key.
    pub fn name(&self) -> &'static str {
        match self {
            PulseShape::HalfSine { .. } => "half_sine",
            PulseShape::Haversine { .. } => "haversine",
            PulseShape::Trapezoid { .. } => "trapezoid",
            PulseShape::Table { .. } => "table",
        }
    }
}

/// Standard gravity, for `peak_deceleration_g` and tables in g.
pub const G: f64 = 9.80665;

/// Pulse tables read once for the many scenarios built from one base (a
/// sweep's runs): a CSV by the path it was read from, an ISO-MME dataset's
/// channel by the dataset's path and the channel's code; each with the
/// SHA-256 of exactly the bytes parsed from every file read for it (a CSV's
/// one file; a dataset's `.mme`, `.chn` and channel files). The sweep's
/// fingerprint takes those digests for the files, so the runs' table is the
/// one the fingerprint covers, and a file edited after it was read is named
/// when the sweep checks its inputs at the end. At most
/// [`MAX_CACHED_TABLES`]; past that a table is read each time, as without a
/// cache.
#[derive(Debug, Default)]
pub struct TableCache {
    tables: std::sync::Mutex<Vec<CachedTable>>,
}

#[derive(Debug)]
struct CachedTable {
    /// The path the scenario named, and the channel's code for a dataset.
    key: (std::path::PathBuf, Option<String>),
    /// Every file read for it, with the SHA-256 of the bytes parsed.
    digests: Vec<(std::path::PathBuf, String)>,
    series: std::sync::Arc<crate::io::CsvSeries>,
}

/// The most tables a [`TableCache`] holds (a sweep's base names one).
pub const MAX_CACHED_TABLES: usize = 4;

/// A table read with the digests of the files it was parsed from.
type Digested = (crate::io::CsvSeries, Vec<(std::path::PathBuf, String)>);

impl TableCache {
    /// The CSV table at `path`: the one read before, or read now (and
    /// kept, while there is room).
    fn csv(
        &self,
        path: &std::path::Path,
    ) -> Result<std::sync::Arc<crate::io::CsvSeries>, crate::io::CsvError> {
        self.get_or_read((path.to_owned(), None), || {
            let (series, sha256) = crate::io::read_csv_with_sha256(path)?;
            Ok((series, vec![(path.to_owned(), sha256)]))
        })
    }

    /// The channel `code` of the dataset `path` names, as
    /// [`crate::io::iso_mme::read_dataset`] reads it: the one read before,
    /// or read now (and kept, while there is room).
    fn dataset(
        &self,
        path: &std::path::Path,
        code: &str,
    ) -> Result<std::sync::Arc<crate::io::CsvSeries>, crate::io::MmeError> {
        self.get_or_read((path.to_owned(), Some(code.to_owned())), || {
            crate::io::iso_mme::read_dataset_with_sha256(path, &[code.to_owned()])
        })
    }

    fn get_or_read<E>(
        &self,
        key: (std::path::PathBuf, Option<String>),
        read: impl FnOnce() -> Result<Digested, E>,
    ) -> Result<std::sync::Arc<crate::io::CsvSeries>, E> {
        let mut tables = self.tables.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(t) = tables.iter().find(|t| t.key == key) {
            return Ok(t.series.clone());
        }
        let (series, digests) = read()?;
        let series = std::sync::Arc::new(series);
        if tables.len() < MAX_CACHED_TABLES {
            tables.push(CachedTable {
                key,
                digests,
                series: series.clone(),
            });
        }
        Ok(series)
    }

    /// The SHA-256 of the bytes a table kept here was parsed from, if one
    /// was read from the file `path`.
    pub fn sha256_of(&self, path: &std::path::Path) -> Option<String> {
        let tables = self.tables.lock().unwrap_or_else(|e| e.into_inner());
        tables
            .iter()
            .flat_map(|t| &t.digests)
            .find(|(p, _)| p == path)
            .map(|(_, sha256)| sha256.clone())
    }
}

/// Reads `[pulse]` if present; a table through `tables` when given.
pub(super) fn parse(
    root: &Section<'_>,
    raw: &RawScenario,
    tables: Option<&TableCache>,
) -> Result<Option<PulseShape>, ScenarioError> {
    let Some(rp) = &raw.pulse else {
        return Ok(None);
    };
    let p = root.sub("pulse");
    let shape = p.require_string(
        field!(rp, shape),
        "one of \"half_sine\", \"haversine\", \"trapezoid\", \"table\"",
    )?;
    let own: &[&str] = match shape {
        "half_sine" | "haversine" => &[
            "peak_deceleration_g",
            "peak_deceleration_m_per_s2",
            "duration_s",
        ],
        "trapezoid" => &[
            "peak_deceleration_g",
            "peak_deceleration_m_per_s2",
            "rise_s",
            "plateau_s",
            "fall_s",
        ],
        "table" => &["file", "column", "unit", "cfc"],
        _ => {
            return Err(p.invalid(
                field!(rp, shape),
                "must be one of \"half_sine\", \"haversine\", \"trapezoid\", \"table\"",
            ));
        }
    };
    if let Some(key) = RawPulse::KEYS[1..]
        .iter()
        .find(|k| rp.get(k).is_some() && !own.contains(k))
    {
        return Err(p.invalid(
            (rp.get(key), key),
            format!(
                "does not apply to shape = \"{shape}\" (its keys: {})",
                own.join(", ")
            ),
        ));
    }
    let peak = || -> Result<f64, ScenarioError> {
        let (g, si) = (
            field!(rp, peak_deceleration_g),
            field!(rp, peak_deceleration_m_per_s2),
        );
        match (g.0.is_some(), si.0.is_some()) {
            (true, false) => Ok(p.require(g, Rule::Range(limits::PULSE_PEAK_G))? * G),
            (false, true) => p.require(si, Rule::Range(limits::PULSE_PEAK_M_PER_S2)),
            (true, true) => Err(p.invalid(
                si,
                "give exactly one of peak_deceleration_g and peak_deceleration_m_per_s2",
            )),
            (false, false) => Err(p.missing_key(
                "peak_deceleration_g",
                "the peak deceleration: exactly one of peak_deceleration_g and peak_deceleration_m_per_s2, > 0",
            )),
        }
    };
    Ok(Some(match shape {
        "half_sine" => PulseShape::HalfSine {
            peak_m_per_s2: peak()?,
            duration_s: p.require(
                field!(rp, duration_s),
                Rule::Range(limits::PULSE_DURATION_S),
            )?,
        },
        "haversine" => PulseShape::Haversine {
            peak_m_per_s2: peak()?,
            duration_s: p.require(
                field!(rp, duration_s),
                Rule::Range(limits::PULSE_DURATION_S),
            )?,
        },
        "trapezoid" => {
            let part = |f| p.require(f, Rule::Range(limits::PULSE_PART_S));
            let (rise_s, plateau_s, fall_s) = (
                part(field!(rp, rise_s))?,
                part(field!(rp, plateau_s))?,
                part(field!(rp, fall_s))?,
            );
            if rise_s + plateau_s + fall_s <= 0.0 {
                return Err(p.invalid(
                    field!(rp, plateau_s),
                    "rise_s + plateau_s + fall_s must be > 0: the pulse must last",
                ));
            }
            PulseShape::Trapezoid {
                peak_m_per_s2: peak()?,
                rise_s,
                plateau_s,
                fall_s,
            }
        }
        _ => read_table(&p, rp, t_end_of(raw), tables)?,
    }))
}

/// A `table` pulse: the CSV named by `file` (relative to the scenario
/// file), its `column` (default `a1_m_per_s2`) in `unit`, filtered by `cfc`
/// first if asked.
fn read_table(
    p: &Section<'_>,
    rp: &RawPulse,
    t_end: f64,
    tables: Option<&TableCache>,
) -> Result<PulseShape, ScenarioError> {
    let name = p.require_string(
        field!(rp, file),
        "the table's CSV file, relative to the scenario file",
    )?;
    // Relative to the scenario file, both to decide what it is (a dataset's
    // folder, a .mme file, a CSV) and to read it: deciding from the
    // current folder read a CSV where a dataset folder was named.
    let path = p
        .file()
        .parent()
        .unwrap_or(std::path::Path::new("."))
        .join(name);
    let dataset = crate::io::iso_mme::is_dataset(&path);
    let column = p.string(field!(rp, column))?.unwrap_or(if dataset {
        "10VEHC0000CGACX0"
    } else {
        "a1_m_per_s2"
    });
    let scale = match p.string(field!(rp, unit))? {
        // a dataset's channel carries its unit, converted when read
        Some(_) if dataset => {
            return Err(p.invalid(field!(rp, unit),
                "is not taken with an ISO-MME dataset (`file` ending in .mme): its channel carries its own unit",
            ));
        }
        None => 1.0,
        Some("m_per_s2") => 1.0,
        Some("g") => G,
        Some(_) => {
            return Err(p.invalid(
                field!(rp, unit),
                "must be \"m_per_s2\" or \"g\" (9.80665 m/s²)",
            ));
        }
    };
    const CFC_RULE: &str = "must be \"none\" or a channel class: 60, 180, 600 or 1000";
    let cfc = match rp.cfc.as_ref().map(|l| &l.value) {
        None => None,
        Some(toml::Value::String(s)) if s == "none" => None,
        Some(toml::Value::String(s)) => Some(
            crate::injury::cfc::Cfc::from_class(s)
                .ok_or_else(|| p.invalid(field!(rp, cfc), CFC_RULE))?,
        ),
        Some(toml::Value::Integer(i)) => Some(
            crate::injury::cfc::Cfc::from_class(&i.to_string())
                .ok_or_else(|| p.invalid(field!(rp, cfc), CFC_RULE))?,
        ),
        Some(_) => return Err(p.invalid(field!(rp, cfc), CFC_RULE)),
    };
    // the path once: a reader's error names it already
    let table_error = |message: String| {
        let shown = path.display().to_string();
        if message.starts_with(&shown) {
            p.invalid(field!(rp, file), message)
        } else {
            p.invalid(field!(rp, file), format!("{shown}: {message}"))
        }
    };
    let series = if dataset {
        let series = match tables {
            Some(tables) => tables.dataset(&path, column),
            None => crate::io::iso_mme::read_dataset(&path, &[column.to_owned()])
                .map(std::sync::Arc::new),
        }
        .map_err(|e| table_error(e.to_string()))?;
        if series.unit_of(column) != Some(crate::history::Unit::MPerS2) {
            return Err(p.invalid(
                field!(rp, column),
                format!(
                    "{}: channel `{column}` is not an acceleration",
                    path.display()
                ),
            ));
        }
        series
    } else {
        match tables {
            Some(tables) => tables.csv(&path),
            None => crate::io::read_csv(&path).map(std::sync::Arc::new),
        }
        .map_err(|e| table_error(e.to_string()))?
    };
    let values = series
        .column(column)
        .map_err(|e| p.invalid(field!(rp, column), e.to_string()))?;
    let t0 = series.times[0];
    if t0 > 0.0 {
        return Err(table_error(format!(
            "row 2: the table starts at t_s = {t0} s, after 0: it must start at or before the impact"
        )));
    }
    let mut values: Vec<f64> = values.iter().map(|a| a * scale).collect();
    if let Some(cfc) = cfc {
        let period = series.uniform_period().map_err(|e| {
            p.invalid(
                field!(rp, cfc),
                format!("filtering needs uniform sampling: {e}"),
            )
        })?;
        // the rule of `occupant filter`: a sampling too slow for the class
        // is refused, never filtered into a wrong or unstable pulse
        let filter = crate::injury::cfc::checked(cfc, period)
            .map_err(|slow| p.invalid(field!(rp, cfc), format!("{}: {slow}", path.display())))?;
        values = filter.filter(&values);
    }
    let bound = limits::PULSE_PEAK_M_PER_S2.hi;
    if let Some((row, a)) = values.iter().enumerate().find(|(_, a)| a.abs() > bound) {
        return Err(p.invalid(
            field!(rp, column),
            format!(
                "{}: row {}: {column} = {a} m/s² is beyond ±{bound:e} m/s² (a thousand g)",
                path.display(),
                row + 2
            ),
        ));
    }
    let samples = rows_the_run_uses(&series.times, &values, t_end);
    if samples.len() > limits::MAX_PULSE_TABLE_ROWS {
        let span = samples.last().map_or(0.0, |s| s.0) - t0;
        return Err(table_error(format!(
            "{} rows up to simulation.t_end_s (one every {:.3e} s on average), more than the {} a run keeps: every row is a corner the solvers step onto; resample the table coarser (10 kHz is ample for a crash pulse) or shorten simulation.t_end_s",
            samples.len(),
            span / (samples.len() - 1) as f64,
            limits::MAX_PULSE_TABLE_ROWS
        )));
    }
    Ok(PulseShape::Table { samples })
}

/// The run's end as the scenario gives it, for the rows a table needs; the
/// largest allowed when absent or not a number (`[simulation]`'s own
/// reading reports that).
fn t_end_of(raw: &RawScenario) -> f64 {
    raw.simulation
        .as_ref()
        .and_then(|s| s.t_end_s.as_ref())
        .and_then(|t| {
            t.value
                .as_float()
                .or_else(|| t.value.as_integer().map(|i| i as f64))
        })
        .filter(|t| t.is_finite() && *t > 0.0)
        .map_or(limits::T_END_S.hi, |t| t.min(limits::T_END_S.hi))
}

/// The rows of a table a run up to `t_end` uses: those up to `t_end`, and
/// the first past it (a1 is interpolated up to `t_end`); the rest are
/// dropped as they are read.
fn rows_the_run_uses(times: &[f64], values: &[f64], t_end: f64) -> Vec<(f64, f64)> {
    let past = times.partition_point(|t| *t < t_end);
    let kept = (past + 1).min(times.len());
    times[..kept]
        .iter()
        .copied()
        .zip(values[..kept].iter().copied())
        .collect()
}
