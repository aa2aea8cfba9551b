//! `occupant hic` and `occupant filter`: injury figures and J211 filtering
//! of any time-history CSV (test data as much as our own outputs), read by
//! the one history reader ([`crate::history::read_csv`]).
//!
//! Limits, checked before any work:
//! - the sample rate lies in [[`MIN_RATE_HZ`], [`MAX_RATE_HZ`]];
//! - under a CFC class, the rate carries the class (its design frequency
//!   2.0775·CFC below the Nyquist frequency);
//! - every filtered value and every figure is finite (values near
//!   ±1.8e308 overflow: an error, not an infinite HIC).

use super::cfc::{Cfc, Coefficients};
use super::hic::{G, HeadFigures};
use crate::history::iso_mme::{self, Dataset, MmeError, MmeErrorKind};
use crate::history::{
    CsvError, CsvSeries, CsvTime, ReadError, ReadOptions, Unit, read_series, write_row,
};
use crate::output::{OutputError, write_atomic};
use std::path::{Path, PathBuf};

/// The slowest sampling `hic` and `filter` accept: 1 kHz, 15 samples in
/// the HIC15 window (crash data are sampled at 10 kHz and more; slower, the
/// windows are too coarse to mean anything).
pub const MIN_RATE_HZ: f64 = 1e3;
/// The fastest: 1 MHz, 36 000 samples in the HIC36 window. Beyond it the
/// time column is almost certainly in the wrong unit, and the exact HIC
/// search (O(samples × window)) would take hours.
pub const MAX_RATE_HZ: f64 = 1e6;

/// Why `hic` or `filter` cannot work on a file.
#[derive(Debug, thiserror::Error)]
pub enum ToolError {
    #[error(transparent)]
    Csv(#[from] CsvError),
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error(transparent)]
    Mme(#[from] MmeError),
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error(
        "{}: --unit is not taken with an ISO-MME dataset: channel `{channel}` carries its own unit",
        file.display()
    )]
    UnitFromDataset { file: PathBuf, channel: String },
    #[error(
        "{}: channel `{channel}` is in {unit}, not an acceleration",
        file.display()
    )]
    NotAcceleration {
        file: PathBuf,
        channel: String,
        unit: &'static str,
    },
    #[error(
        "{}: sampled at {rate_hz:.3e} Hz (every {dt_s:.3e} s), outside the {MIN_RATE_HZ:e} Hz to {MAX_RATE_HZ:e} Hz the tools accept: is `t_s` in seconds?",
        file.display()
    )]
    SampleRate {
        file: PathBuf,
        rate_hz: f64,
        dt_s: f64,
    },
    #[error(
        "{}: sampled at {rate_hz:.0} Hz, too slow for CFC {class}: the filter needs more than {needed:.0} Hz (J211 asks for at least {advised:.0} Hz)",
        file.display()
    )]
    TooSlowForCfc {
        file: PathBuf,
        rate_hz: f64,
        class: f64,
        needed: f64,
        advised: f64,
    },
    #[error(
        "{}: --unit {given} contradicts the unit suffix of column `{channel}` ({suffix}): drop --unit, or name the column for its unit",
        file.display()
    )]
    UnitContradicts {
        file: PathBuf,
        channel: String,
        given: &'static str,
        suffix: &'static str,
    },
    #[error(
        "{}: column `{channel}`: {what} overflows a 64-bit float (values up to {largest:e}): far beyond any acceleration; is the column in the unit said?",
        file.display()
    )]
    Overflow {
        file: PathBuf,
        channel: String,
        what: &'static str,
        largest: f64,
    },
    #[error("--channel {channel} is given twice: name each channel once")]
    RepeatedChannel { channel: String },
}

/// The unit of an acceleration channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AccelUnit {
    G,
    MPerS2,
}

impl AccelUnit {
    /// As written on the command line.
    pub fn name(self) -> &'static str {
        match self {
            AccelUnit::G => "g",
            AccelUnit::MPerS2 => "m_per_s2",
        }
    }

    /// The unit a column name says by its suffix, as our own columns do
    /// (`head_a_g`, `head_ax_m_per_s2`); `None` for any other name.
    pub fn from_suffix(column: &str) -> Option<AccelUnit> {
        if column.ends_with("_m_per_s2") {
            Some(AccelUnit::MPerS2)
        } else if column.ends_with("_g") {
            Some(AccelUnit::G)
        } else {
            None
        }
    }

    fn suffix(self) -> &'static str {
        match self {
            AccelUnit::G => "_g",
            AccelUnit::MPerS2 => "_m_per_s2",
        }
    }

    /// The factor to g.
    fn to_g(self) -> f64 {
        match self {
            AccelUnit::G => 1.0,
            AccelUnit::MPerS2 => 1.0 / G,
        }
    }
}

/// The unit a channel is read in: its suffix decides when `--unit` is not
/// given (g, with a warning, when it has none); `--unit` against the suffix
/// is an error.
pub fn channel_unit(
    file: &Path,
    channel: &str,
    given: Option<AccelUnit>,
) -> Result<(AccelUnit, Option<String>), ToolError> {
    match (given, AccelUnit::from_suffix(channel)) {
        (Some(g), Some(s)) if g != s => Err(ToolError::UnitContradicts {
            file: file.to_owned(),
            channel: channel.to_owned(),
            given: g.name(),
            suffix: s.suffix(),
        }),
        (Some(u), _) | (None, Some(u)) => Ok((u, None)),
        (None, None) => Ok((
            AccelUnit::G,
            Some(format!(
                "column `{channel}` has no unit suffix (`_g` or `_m_per_s2`) and no --unit was given: it is read in g"
            )),
        )),
    }
}

/// The sample period, checked against the tools' bounds.
fn sample_period(series: &CsvSeries) -> Result<f64, ToolError> {
    let dt = series.uniform_period()?;
    let rate_hz = 1.0 / dt;
    // the bounds as periods, with room for times written in decimal
    let slack = 1e-9;
    let within = dt <= (1.0 + slack) / MIN_RATE_HZ && dt >= (1.0 - slack) / MAX_RATE_HZ;
    if !within {
        return Err(ToolError::SampleRate {
            file: series.file.clone(),
            rate_hz,
            dt_s: dt,
        });
    }
    Ok(dt)
}

/// Checks the sample rate carries the class: the filter's design frequency
/// 2.0775·CFC must lie below the Nyquist frequency (J211 asks for ≥ 10·CFC).
fn coefficients(file: &Path, cfc: Cfc, dt: f64) -> Result<Coefficients, ToolError> {
    crate::injury::cfc::checked(cfc, dt).map_err(|slow| ToolError::TooSlowForCfc {
        file: file.to_owned(),
        rate_hz: slow.rate_hz,
        class: slow.class,
        needed: slow.needed_hz,
        advised: slow.advised_hz,
    })
}

fn largest(values: &[f64]) -> f64 {
    values.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// Filters one column; an error when the filter overflows.
fn filtered(
    file: &Path,
    channel: &str,
    filter: &Coefficients,
    values: &[f64],
) -> Result<Vec<f64>, ToolError> {
    let y = filter.filter(values);
    if y.iter().all(|v| v.is_finite()) {
        Ok(y)
    } else {
        Err(ToolError::Overflow {
            file: file.to_owned(),
            channel: channel.to_owned(),
            what: "the CFC filter",
            largest: largest(values),
        })
    }
}

/// What `occupant hic` reports: the figures, the unit the channel was read
/// in, and warnings for stderr.
#[derive(Clone, Debug, PartialEq)]
pub struct HicReport {
    pub figures: HeadFigures,
    pub unit: AccelUnit,
    pub warnings: Vec<String>,
}

/// HIC15, HIC36, the cumulative 3 ms figure and the peak of one channel,
/// after converting to g (`unit`, or the column's suffix, see
/// [`channel_unit`]) and filtering with `cfc` (or not).
///
/// `path` is a CSV (its time column `time`) or an ISO-MME dataset (a `.mme`
/// file or its folder; `channel` a channel code), whose channel carries its
/// unit: `unit` must then be `None`.
pub fn hic_of_csv(
    path: &Path,
    time: &CsvTime,
    channel: &str,
    unit: Option<AccelUnit>,
    cfc: Option<Cfc>,
) -> Result<HicReport, ToolError> {
    let dataset = iso_mme::is_dataset(path);
    let series = read_series(
        path,
        &ReadOptions {
            time: time.clone(),
            channels: vec![channel.to_owned()],
        },
    )?;
    let values = series.column(channel)?;
    let (unit, unit_note) = if dataset {
        if unit.is_some() {
            return Err(ToolError::UnitFromDataset {
                file: path.to_owned(),
                channel: channel.to_owned(),
            });
        }
        match series.unit_of(channel) {
            Some(Unit::MPerS2) => (AccelUnit::MPerS2, None),
            other => {
                return Err(ToolError::NotAcceleration {
                    file: path.to_owned(),
                    channel: channel.to_owned(),
                    unit: other.map_or("no unit", Unit::mme),
                });
            }
        }
    } else {
        channel_unit(path, channel, unit)?
    };
    let dt = sample_period(&series)?;
    let mut warnings: Vec<String> = unit_note.into_iter().collect();
    let a: Vec<f64> = values.iter().map(|v| v * unit.to_g()).collect();
    let overflow = |what| ToolError::Overflow {
        file: path.to_owned(),
        channel: channel.to_owned(),
        what,
        largest: largest(values),
    };
    if a.iter().any(|v| !v.is_finite()) {
        return Err(overflow("the conversion to g"));
    }
    let (min, max) = a
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
    if max <= 0.0 && min < 0.0 {
        warnings.push(format!(
            "column `{channel}` is negative throughout (from {min} g to {max} g): HIC counts windows of positive mean only, so it is 0 here. HIC is defined on the resultant magnitude of the head acceleration: give the resultant channel (ours: head_a_g)"
        ));
    } else if min < 0.0 {
        warnings.push(format!(
            "column `{channel}` has negative values (down to {min} g): HIC counts windows of positive mean only; the regulations' HIC is of the resultant magnitude, not of one signed axis"
        ));
    }
    let a = match cfc {
        Some(cfc) => filtered(path, channel, &coefficients(path, cfc, dt)?, &a)?,
        None => a,
    };
    let figures = HeadFigures::of(series.times[0], dt, &a);
    for (what, v) in [
        ("HIC15", figures.hic15),
        ("HIC36", figures.hic36),
        ("the 3 ms figure", figures.a3ms_g),
        ("the peak", figures.peak_g),
    ] {
        if !v.is_finite() {
            return Err(overflow(what));
        }
    }
    Ok(HicReport {
        figures,
        unit,
        warnings,
    })
}

/// Writes `out`: the file with the named channels J211-filtered, every other
/// column as it was. Each channel may be named once. A CSV gives a CSV (its
/// time column `time`, written back under its name and unit); an ISO-MME
/// dataset gives a dataset in the folder `out` (see [`filter_dataset`]).
pub fn filter_csv(
    path: &Path,
    time: &CsvTime,
    cfc: Cfc,
    channels: &[String],
    out: &Path,
) -> Result<(), ToolError> {
    for (i, name) in channels.iter().enumerate() {
        if channels[..i].contains(name) {
            return Err(ToolError::RepeatedChannel {
                channel: name.clone(),
            });
        }
    }
    if iso_mme::is_dataset(path) {
        return filter_dataset(path, cfc, channels, out);
    }
    let series = read_series(
        path,
        &ReadOptions {
            time: time.clone(),
            channels: Vec::new(),
        },
    )?;
    for name in channels {
        series.column(name)?;
    }
    let filter = coefficients(path, cfc, sample_period(&series)?)?;
    let CsvSeries {
        times, mut columns, ..
    } = series;
    for (name, values) in columns.iter_mut() {
        if channels.contains(name) {
            *values = filtered(path, name, &filter, values)?;
        }
    }
    let mut writer = csv::Writer::from_writer(Vec::new());
    let io = |e: csv::Error| OutputError::new(out, std::io::Error::other(e));
    let header = std::iter::once(time.name.as_str()).chain(columns.iter().map(|(n, _)| n.as_str()));
    writer.write_record(header).map_err(io)?;
    for (k, t) in times.iter().enumerate() {
        // back in the time column's own unit
        let t = if time.to_s == 1.0 { *t } else { t / time.to_s };
        write_row(
            &mut writer,
            std::iter::once(t).chain(columns.iter().map(|(_, v)| v[k])),
        )
        .map_err(io)?;
    }
    let bytes = writer
        .into_inner()
        .map_err(|e| OutputError::new(out, e.into_error()))?;
    write_atomic(out, &bytes)?;
    Ok(())
}

/// Filters channels of an ISO-MME dataset into a new dataset, the folder
/// `out` (replaced whole): every file copied as it is, but each filtered
/// channel's values (in the file's own unit: the filter is linear), its
/// `Channel frequency class`, and its code's last character, the filter
/// class letter (A: CFC 1000, B: 600, C: 180, D: 60), also in the channel
/// list. The dataset is read and checked whole first, as `hic` reads it.
pub fn filter_dataset(
    path: &Path,
    cfc: Cfc,
    channels: &[String],
    out: &Path,
) -> Result<(), ToolError> {
    let series = iso_mme::read_dataset(path, channels)?;
    let filter = coefficients(&series.file, cfc, sample_period(&series)?)?;
    let mut dataset = Dataset::open(path)?;
    let letter = iso_mme::filter_letter(cfc.class());
    let renamed = |code: &str| {
        let mut c: Vec<char> = code.chars().collect();
        if let Some(last) = c.last_mut() {
            *last = letter;
        }
        c.into_iter().collect::<String>()
    };
    let read = |p: &Path| {
        crate::io::read_capped_text(p, iso_mme::MAX_DATASET_BYTES).map_err(|e| MmeError {
            file: p.to_owned(),
            kind: MmeErrorKind::Io(e),
        })
    };
    let mut files: Vec<(PathBuf, String)> = Vec::new();
    let base = dataset.mme.parent().unwrap_or(Path::new(".")).to_owned();
    let relative = |p: &Path| p.strip_prefix(&base).unwrap_or(p).to_owned();
    files.push((relative(&dataset.mme), read(&dataset.mme)?));
    let mut chn = read(&dataset.chn)?;
    for code in channels {
        // the list's line `… :<code> / <name>`
        chn = chn
            .lines()
            .map(|line| match line.split_once(':') {
                Some((name, value))
                    if name.trim().starts_with("Name of channel")
                        && value.trim().split('/').next().map(str::trim) == Some(code) =>
                {
                    format!(
                        "{name}:{}",
                        value.replacen(code.as_str(), &renamed(code), 1)
                    )
                }
                _ => line.to_owned(),
            })
            .collect::<Vec<_>>()
            .join("\n")
            + "\n";
    }
    files.push((relative(&dataset.chn), chn));
    for (code, _, file) in dataset.channels.clone() {
        if !channels.contains(&code) {
            files.push((relative(&file), read(&file)?));
            continue;
        }
        let (file, mut raw) = dataset.raw_channel(&code)?;
        let values: Vec<f64> = raw
            .values
            .iter()
            .map(|(_, v)| v.parse::<f64>().unwrap_or(f64::NAN))
            .collect();
        let y = filtered(&file, &code, &filter, &values)?;
        raw.header.set("Channel code", &renamed(&code));
        raw.header
            .set("Channel frequency class", &format!("{}", cfc.class()));
        files.push((relative(&file), iso_mme::channel_text(&raw.header, &y)));
    }
    crate::output::replace_folder(
        out,
        crate::output::OnError::KeepOld,
        |tmp| -> Result<(), OutputError> {
            for (name, text) in &files {
                let target = tmp.join(name);
                if let Some(parent) = target.parent() {
                    std::fs::create_dir_all(parent).map_err(|e| OutputError::new(parent, e))?;
                }
                write_atomic(&target, text.as_bytes())?;
            }
            Ok(())
        },
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_suffix_decides_the_unit_and_contradictions_are_errors() {
        let f = Path::new("x.csv");
        assert_eq!(
            channel_unit(f, "head_ax_m_per_s2", None).unwrap(),
            (AccelUnit::MPerS2, None)
        );
        assert_eq!(
            channel_unit(f, "head_a_g", None).unwrap(),
            (AccelUnit::G, None)
        );
        let (unit, note) = channel_unit(f, "a", None).unwrap();
        assert_eq!(unit, AccelUnit::G);
        assert!(note.unwrap().contains("read in g"));
        assert_eq!(
            channel_unit(f, "a", Some(AccelUnit::MPerS2)).unwrap(),
            (AccelUnit::MPerS2, None)
        );
        let e = channel_unit(f, "head_m_per_s2", Some(AccelUnit::G))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--unit g contradicts") && e.contains("`head_m_per_s2` (_m_per_s2)"),
            "{e}"
        );
    }
}
