//! `occupant hic` and `occupant filter`: injury figures and J211 filtering
//! of any time-history CSV (test data as much as our own outputs), read by
//! the one history reader ([`crate::io::read_csv`]).
//!
//! Limits, checked before any work:
//! - the sample rate lies in [[`MIN_RATE_HZ`], [`MAX_RATE_HZ`]];
//! - under a CFC class, the rate carries the class (its design frequency
//!   2.0775·CFC below the Nyquist frequency);
//! - every filtered value and every figure is finite (values near
//!   ±1.8e308 overflow: an error, not an infinite HIC).

use super::cfc::{Cfc, Coefficients};
use super::hic::{G, HeadFigures};
use crate::history::Unit;
use crate::io::iso_mme::{self, Dataset, Encoding, MmeError, TextFile};
use crate::io::{
    CsvError, CsvSeries, CsvTime, OutputError, ReadError, ReadOptions, StatedClass, read_history,
    read_series, write_atomic, write_row,
};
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
        "{}: --unit {given} contradicts channel `{channel}`'s unit {stated:?}: drop --unit (a dataset's channel carries its unit)",
        file.display()
    )]
    UnitContradictsDataset {
        file: PathBuf,
        channel: String,
        given: &'static str,
        stated: String,
    },
    #[error(
        "{}: channel `{channel}` is in {unit}, not an acceleration",
        file.display()
    )]
    NotAcceleration {
        file: PathBuf,
        channel: String,
        unit: String,
    },
    #[error(
        "{}: channel `{channel}`: unit {unit:?} is not one the reader knows ({}), and the HIC needs the values in g",
        file.display(), iso_mme::KNOWN_UNITS
    )]
    UnknownUnit {
        file: PathBuf,
        channel: String,
        unit: String,
    },
    #[error(
        "{}: channel `{channel}` is {stated}, not CFC 1000: the regulation's HIC is computed on CFC 1000 data, and a channel filtered at another class cannot be brought to it. Give the unfiltered channel, or force the HIC on this one with --cfc none (a warning says so)",
        file.display()
    )]
    NotCfc1000 {
        file: PathBuf,
        channel: String,
        stated: String,
    },
    #[error(
        "{given} --channel given: the HIC takes one channel (a resultant) or two or three axes (each filtered, then the resultant)"
    )]
    AxisCount { given: usize },
    #[error(
        "{}: channel `{channel}` is a resultant (direction R): with more than one --channel each is an axis",
        file.display()
    )]
    ResultantAsAxis { file: PathBuf, channel: String },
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
    #[error(
        "{}: -o - writes a CSV to stdout, but a dataset's output is a dataset: give -o a folder",
        file.display()
    )]
    DatasetToStdout { file: PathBuf },
    #[error(
        "{}: channel `{channel}` cannot be filtered into a dataset: {why}; nothing is written",
        file.display()
    )]
    FilterChannel {
        file: PathBuf,
        channel: String,
        why: String,
    },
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

/// How `hic` treats the filter class of a channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HicFilter {
    /// The regulation's: a channel already at CFC 1000 is used as it is,
    /// an unfiltered one is filtered at CFC 1000, one at another class is
    /// refused.
    Auto,
    /// `--cfc CLASS`: filtered at this class, whatever it states (a warning
    /// when it states a class already, or when the class is not 1000).
    Apply(Cfc),
    /// `--cfc none`: used as it is (a warning when it is not at CFC 1000).
    Off,
}

/// What was done to one channel before the HIC, for the output.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ChannelFiltering {
    pub channel: String,
    /// The class the file states: `"unfiltered"`, `"CFC 1000"`, or why no
    /// class can be taken from it.
    pub stated: String,
    /// The filter applied: `"CFC 1000"` (or the class asked for), or
    /// `"none"`.
    pub applied: String,
    /// In words, for the printed output.
    pub reason: String,
}

/// What `occupant hic` reports: the figures, the unit the channels were
/// read in, what was done to each channel, and warnings for stderr.
#[derive(Clone, Debug, PartialEq)]
pub struct HicReport {
    pub figures: HeadFigures,
    pub unit: AccelUnit,
    /// The channels the HIC was computed from: one (a resultant), or the
    /// axes whose filtered resultant it is.
    pub channels: Vec<String>,
    pub filtering: Vec<ChannelFiltering>,
    /// Why the channels differ from those asked for, when they do (our own
    /// CSV's `head_a_g`, computed from its axes as `run` does).
    pub note: Option<String>,
    pub warnings: Vec<String>,
}

/// `hic --json`: the figures, and how they were obtained.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HicJson<'a> {
    #[serde(flatten)]
    pub figures: &'a HeadFigures,
    pub channels: &'a [String],
    /// `"resultant"`: one channel taken as the resultant; `"axes"`: each
    /// axis filtered, then the resultant (FMVSS 208).
    pub computed_from: &'static str,
    pub filtering: &'a [ChannelFiltering],
    pub note: Option<&'a str>,
}

impl HicReport {
    pub fn json(&self) -> HicJson<'_> {
        HicJson {
            figures: &self.figures,
            channels: &self.channels,
            computed_from: if self.channels.len() > 1 {
                "axes"
            } else {
                "resultant"
            },
            filtering: &self.filtering,
            note: self.note.as_deref(),
        }
    }

    /// The lines printed after the figures: what was filtered, and why.
    pub fn explanation(&self) -> String {
        let mut text = String::new();
        if let Some(note) = &self.note {
            text.push_str(&format!("{note}\n"));
        }
        for f in &self.filtering {
            text.push_str(&format!(
                "{}: stated {}; filter applied: {} ({})\n",
                f.channel, f.stated, f.applied, f.reason
            ));
        }
        if self.channels.len() > 1 {
            text.push_str(&format!(
                "HIC of the resultant of {} (each axis filtered first, FMVSS 208)\n",
                self.channels.join(", ")
            ));
        }
        text
    }
}

/// The most axes `hic` takes: x, y and z.
pub const MAX_AXES: usize = 3;

/// Our own CSV's resultant and the axes it is computed from: `run`'s HIC
/// filters each axis at CFC 1000 before the resultant, while `head_a_g` is
/// the resultant of the unfiltered axes.
const OWN_RESULTANT: (&str, [&str; 2]) = ("head_a_g", ["head_ax_m_per_s2", "head_ay_m_per_s2"]);

/// What to do with one channel's filter class; `Err` with the reason a HIC
/// cannot be computed on it.
fn filtering_of(
    file: &Path,
    channel: &str,
    class: &Option<StatedClass>,
    choice: HicFilter,
    warnings: &mut Vec<String>,
) -> Result<(Option<Cfc>, ChannelFiltering), ToolError> {
    let stated_class = class.clone().unwrap_or(StatedClass::Unfiltered);
    let stated = match &stated_class {
        StatedClass::Unfiltered if class.is_none() => "no class (a CSV column): unfiltered".into(),
        StatedClass::Unfiltered => "unfiltered".to_owned(),
        StatedClass::Cfc(c) => format!("CFC {c}"),
        StatedClass::Other(why) => format!("no CFC class: {why}"),
    };
    let one = |applied: Option<Cfc>, reason: String| {
        (
            applied,
            ChannelFiltering {
                channel: channel.to_owned(),
                stated: stated.clone(),
                applied: applied.map_or("none".to_owned(), |c| format!("CFC {}", c.class())),
                reason,
            },
        )
    };
    Ok(match (choice, &stated_class) {
        (HicFilter::Auto, StatedClass::Unfiltered) => one(
            Some(Cfc::Cfc1000),
            "unfiltered: filtered at CFC 1000, as the regulation's HIC asks".into(),
        ),
        (HicFilter::Auto, StatedClass::Cfc(1000)) => {
            one(None, "already at CFC 1000: not filtered again".into())
        }
        (HicFilter::Auto, _) => {
            return Err(ToolError::NotCfc1000 {
                file: file.to_owned(),
                channel: channel.to_owned(),
                stated,
            });
        }
        (HicFilter::Apply(cfc), _) => {
            if let StatedClass::Cfc(c) = stated_class {
                warnings.push(format!(
                    "channel `{channel}` is at CFC {c} already: filtered again at CFC {} as --cfc asks",
                    cfc.class()
                ));
            }
            if cfc != Cfc::Cfc1000 {
                warnings.push(format!(
                    "channel `{channel}`: HIC at CFC {} is not the regulation's (CFC 1000)",
                    cfc.class()
                ));
            }
            one(Some(cfc), "as --cfc asks".into())
        }
        (HicFilter::Off, StatedClass::Cfc(1000)) => {
            one(None, "--cfc none; the channel is at CFC 1000".into())
        }
        (HicFilter::Off, StatedClass::Unfiltered) if class.is_none() => {
            one(None, "--cfc none; a CSV column states no class".into())
        }
        (HicFilter::Off, _) => {
            warnings.push(format!(
                "channel `{channel}` ({stated}) is used unfiltered as --cfc none forces: the regulation's HIC is of CFC 1000 data"
            ));
            one(None, "forced by --cfc none".into())
        }
    })
}

/// The unit a dataset's channel is in, as an acceleration; `--unit` may
/// say the same, not something else.
fn dataset_unit(
    file: &Path,
    channel: &str,
    stated: Option<Unit>,
    unit_text: &str,
    given: Option<AccelUnit>,
) -> Result<AccelUnit, ToolError> {
    let unit = match stated {
        Some(Unit::G) => AccelUnit::G,
        Some(Unit::MPerS2) => AccelUnit::MPerS2,
        Some(other) => {
            return Err(ToolError::NotAcceleration {
                file: file.to_owned(),
                channel: channel.to_owned(),
                unit: other.mme().to_owned(),
            });
        }
        None => {
            return Err(ToolError::UnknownUnit {
                file: file.to_owned(),
                channel: channel.to_owned(),
                unit: unit_text.to_owned(),
            });
        }
    };
    match given {
        Some(g) if g != unit => Err(ToolError::UnitContradictsDataset {
            file: file.to_owned(),
            channel: channel.to_owned(),
            given: g.name(),
            stated: unit_text.to_owned(),
        }),
        _ => Ok(unit),
    }
}

/// HIC15, HIC36, the cumulative 3 ms figure and the peak of the head's
/// acceleration, in g: of one channel (a resultant), or of the resultant
/// of two or three axes (`channels`), each filtered first as FMVSS 208
/// asks. Each channel's filter class decides its filtering ([`HicFilter`]).
///
/// `path` is a CSV (its time column `time`; each column's unit `unit`, or
/// its suffix, see [`channel_unit`]) or an ISO-MME dataset (a `.mme` file
/// or its folder; channels by code), whose channels carry their unit and
/// class: `unit` may only agree with it. Our own CSV's `head_a_g` (the
/// resultant of the unfiltered axes) is computed from its axes, as `run`
/// computes its HIC, unless `--cfc none`.
pub fn hic_of(
    path: &Path,
    time: &CsvTime,
    channels: &[String],
    unit: Option<AccelUnit>,
    choice: HicFilter,
) -> Result<HicReport, ToolError> {
    for (i, name) in channels.iter().enumerate() {
        if channels[..i].contains(name) {
            return Err(ToolError::RepeatedChannel {
                channel: name.clone(),
            });
        }
    }
    if channels.is_empty() || channels.len() > MAX_AXES {
        return Err(ToolError::AxisCount {
            given: channels.len(),
        });
    }
    let history = read_history(
        path,
        &ReadOptions {
            time: time.clone(),
            channels: if iso_mme::is_dataset(path) {
                channels.to_vec()
            } else {
                Vec::new()
            },
        },
    )?;
    let series = &history.series;
    let mut note = None;
    let mut used: Vec<String> = channels.to_vec();
    if !history.dataset
        && channels.len() == 1
        && channels[0] == OWN_RESULTANT.0
        && choice != HicFilter::Off
        && OWN_RESULTANT.1.iter().all(|a| series.column(a).is_ok())
    {
        // the unit check of the channel asked for still applies
        channel_unit(path, &channels[0], unit)?;
        used = OWN_RESULTANT.1.iter().map(|s| (*s).to_owned()).collect();
        note = Some(format!(
            "`{}` is the resultant of the unfiltered axes: the HIC is computed as `run` computes it, from {} and {}, each filtered, then the resultant",
            OWN_RESULTANT.0, OWN_RESULTANT.1[0], OWN_RESULTANT.1[1]
        ));
    } else if channels.len() > 1 {
        for c in channels {
            if history.dataset && c.chars().nth(14).is_some_and(|d| d == 'R') {
                return Err(ToolError::ResultantAsAxis {
                    file: path.to_owned(),
                    channel: c.clone(),
                });
            }
        }
    }
    let dt = sample_period(series)?;
    let mut warnings: Vec<String> = Vec::new();
    let mut filtering = Vec::new();
    let mut axes_g: Vec<Vec<f64>> = Vec::new();
    for name in &used {
        let values = series.column(name)?;
        let accel = if history.dataset {
            let info = history.info_of(name).expect("a column read has its info");
            dataset_unit(
                info.file.as_deref().unwrap_or(path),
                name,
                series.unit_of(name),
                info.unit_text.as_deref().unwrap_or(""),
                unit,
            )?
        } else {
            // our own axes are named for their unit; --unit was checked
            // against the channel asked for
            let given = if note.is_some() { None } else { unit };
            let (u, unit_note) = channel_unit(path, name, given)?;
            warnings.extend(unit_note);
            u
        };
        let overflow = |what| ToolError::Overflow {
            file: path.to_owned(),
            channel: name.clone(),
            what,
            largest: largest(values),
        };
        let a: Vec<f64> = values.iter().map(|v| v * accel.to_g()).collect();
        if a.iter().any(|v| !v.is_finite()) {
            return Err(overflow("the conversion to g"));
        }
        let class = history.info_of(name).and_then(|i| i.class.clone());
        let class = if history.dataset { class } else { None };
        let file = history
            .info_of(name)
            .and_then(|i| i.file.as_deref())
            .unwrap_or(path);
        let (apply, what) = filtering_of(file, name, &class, choice, &mut warnings)?;
        filtering.push(what);
        if used.len() == 1 {
            sign_warnings(name, &a, &mut warnings);
        }
        let a = match apply {
            Some(cfc) => filtered(path, name, &coefficients(path, cfc, dt)?, &a)?,
            None => a,
        };
        axes_g.push(a);
    }
    let unit_read = if history.dataset {
        dataset_unit(
            path,
            &used[0],
            series.unit_of(&used[0]),
            history.unit_text(&used[0]),
            unit,
        )?
    } else {
        channel_unit(path, &channels[0], unit)?.0
    };
    let a: Vec<f64> = if axes_g.len() == 1 {
        axes_g.pop().expect("one axis")
    } else {
        (0..axes_g[0].len())
            .map(|k| axes_g.iter().map(|x| x[k] * x[k]).sum::<f64>().sqrt())
            .collect()
    };
    let figures = HeadFigures::of(series.times[0], dt, &a);
    for (what, v) in [
        ("HIC15", figures.hic15),
        ("HIC36", figures.hic36),
        ("the 3 ms figure", figures.a3ms_g),
        ("the peak", figures.peak_g),
    ] {
        if !v.is_finite() {
            return Err(ToolError::Overflow {
                file: path.to_owned(),
                channel: used.join(", "),
                what,
                largest: largest(&a),
            });
        }
    }
    Ok(HicReport {
        figures,
        unit: unit_read,
        channels: used,
        filtering,
        note,
        warnings,
    })
}

/// Warnings for one channel taken as the resultant that has negative
/// values.
fn sign_warnings(channel: &str, a: &[f64], warnings: &mut Vec<String>) {
    let (min, max) = a
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
    if max <= 0.0 && min < 0.0 {
        warnings.push(format!(
            "column `{channel}` is negative throughout (from {min} g to {max} g): HIC counts windows of positive mean only, so it is 0 here. HIC is defined on the resultant magnitude of the head acceleration: give the resultant channel (ours: head_a_g), or the axes (--channel X --channel Y [--channel Z])"
        ));
    } else if min < 0.0 {
        warnings.push(format!(
            "column `{channel}` has negative values (down to {min} g): HIC counts windows of positive mean only; the regulations' HIC is of the resultant magnitude, not of one signed axis (give the axes: --channel X --channel Y [--channel Z])"
        ));
    }
}

/// Writes `out`: the file with the named channels J211-filtered, every other
/// column as it was. Each channel may be named once. A CSV gives a CSV (its
/// time column `time`, written back under its name and unit); an ISO-MME
/// dataset gives a dataset in the folder `out` (see [`filter_dataset`]).
/// Returns what was not copied: for a dataset, the entries of its folders
/// that are not part of it; for a CSV, nothing.
pub fn filter_csv(
    path: &Path,
    time: &CsvTime,
    cfc: Cfc,
    channels: &[String],
    out: &Path,
) -> Result<Vec<PathBuf>, ToolError> {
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
    // never over the file read
    let inputs = [path];
    crate::io::not_an_input(
        out,
        &crate::io::Owner::new(crate::io::Command::Filter, &inputs),
    )?;
    // nor over a file it did not write: only an earlier filtered CSV of
    // the same columns is replaced
    let first_line = bytes.split(|&b| b == b'\n').next().unwrap_or(&[]);
    crate::io::claim_file(out, first_line)?;
    write_atomic(out, &bytes)?;
    Ok(Vec::new())
}

/// How the values of a channel file are written, so a rewritten channel
/// is written the same way.
#[derive(Clone, Copy, Debug, PartialEq)]
enum NumberStyle {
    /// `12.345`: this many decimals.
    Fixed { decimals: usize },
    /// `1.2345E+02`: this many mantissa decimals, `E` or `e`, a `+` on
    /// positive exponents, exponent digits padded to this width.
    Exponent {
        decimals: usize,
        upper: bool,
        plus: bool,
        width: usize,
    },
    /// The shortest form that reads back the same (our own exports').
    Shortest,
}

impl NumberStyle {
    /// The style of `values` (trimmed number texts).
    fn of<'a>(values: impl Iterator<Item = &'a str> + Clone) -> NumberStyle {
        let decimals = |t: &str| {
            let mantissa = t.split(['e', 'E']).next().unwrap_or("");
            mantissa.split_once('.').map_or(0, |(_, d)| d.len())
        };
        let exp = values.clone().filter(|t| t.contains(['e', 'E']));
        if exp.clone().next().is_none() {
            return NumberStyle::Fixed {
                decimals: values.map(decimals).max().unwrap_or(0),
            };
        }
        let exponents: Vec<&str> = exp
            .clone()
            .filter_map(|t| t.split(['e', 'E']).nth(1))
            .collect();
        let plus = exponents.iter().any(|e| e.starts_with('+'));
        let width = exponents
            .iter()
            .map(|e| e.trim_start_matches(['+', '-']).len())
            .min()
            .unwrap_or(1);
        let ds: Vec<usize> = exp.clone().map(decimals).collect();
        let same = ds.windows(2).all(|w| w[0] == w[1]);
        if !same && !plus && width == 1 {
            return NumberStyle::Shortest;
        }
        NumberStyle::Exponent {
            decimals: ds.into_iter().max().unwrap_or(0),
            upper: exp.clone().any(|t| t.contains('E')),
            plus,
            width,
        }
    }

    /// `v` in this style; a value that rounds to zero is written without
    /// a sign (`0.0000`, not `-0.0000`).
    fn format(self, v: f64) -> String {
        let text = self.format_signed(v);
        match text.strip_prefix('-') {
            Some(rest)
                if rest
                    .split(['e', 'E'])
                    .next()
                    .is_some_and(|m| m.bytes().all(|b| b == b'0' || b == b'.')) =>
            {
                rest.to_owned()
            }
            _ => text,
        }
    }

    fn format_signed(self, v: f64) -> String {
        match self {
            NumberStyle::Fixed { decimals } => format!("{v:.decimals$}"),
            NumberStyle::Shortest => iso_mme::number_text(v),
            NumberStyle::Exponent {
                decimals,
                upper,
                plus,
                width,
            } => {
                let text = format!("{v:.decimals$e}");
                let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
                let e: i32 = exponent.parse().unwrap_or(0);
                let sign = if e < 0 {
                    "-"
                } else if plus {
                    "+"
                } else {
                    ""
                };
                format!(
                    "{mantissa}{}{sign}{:0width$}",
                    if upper { 'E' } else { 'e' },
                    e.unsigned_abs()
                )
            }
        }
    }
}

/// `text` in the file's encoding (every character of a decoded file has a
/// byte in its encoding; what we write is ASCII).
fn encode(text: &str, encoding: Encoding) -> Vec<u8> {
    match encoding {
        Encoding::Utf8 => text.as_bytes().to_vec(),
        Encoding::Windows1252 => text
            .chars()
            .map(|c| {
                let u = c as u32;
                if u < 0x80 || (0xA0..=0xFF).contains(&u) {
                    u as u8
                } else {
                    (0x80u8..=0x9F)
                        .find(|b| {
                            let t = TextFile::decode(vec![*b]).expect("no NUL");
                            t.text.starts_with(c)
                        })
                        .unwrap_or(b'?')
                }
            })
            .collect(),
    }
}

/// The file rewritten: line `n` (from 1) replaced by `edit(n, line)` when
/// it returns a text, every other byte as it was (the byte-order mark, the
/// encoding, each line's end).
fn rewrite(
    file: &TextFile,
    mut edit: impl FnMut(usize, &str) -> Option<String>,
    mut insert_after: impl FnMut(usize) -> Option<String>,
) -> Vec<u8> {
    let mut out = Vec::with_capacity(file.bytes.len());
    if file.bom {
        out.extend_from_slice(b"\xEF\xBB\xBF");
    }
    let eol: &[u8] = if file.crlf { b"\r\n" } else { b"\n" };
    for (i, raw) in file.raw_lines().into_iter().enumerate() {
        let (body, end): (&[u8], &[u8]) = if let Some(b) = raw.strip_suffix(b"\r\n") {
            (b, b"\r\n")
        } else if let Some(b) = raw.strip_suffix(b"\n") {
            (b, b"\n")
        } else {
            (raw, b"")
        };
        let line = TextFile::decode(body.to_vec())
            .map(|t| t.text)
            .unwrap_or_default();
        match edit(i + 1, &line) {
            Some(new) => {
                out.extend(encode(&new, file.encoding));
                out.extend_from_slice(end);
            }
            None => out.extend_from_slice(raw),
        }
        if let Some(extra) = insert_after(i + 1) {
            if end.is_empty() {
                out.extend_from_slice(eol);
            }
            out.extend(encode(&extra, file.encoding));
            out.extend_from_slice(eol);
        }
    }
    out
}

/// A header line with a new value: the name, its padding, the colon and
/// the space after it kept.
fn with_value(line: &str, value: &str) -> String {
    match line.split_once(':') {
        Some((name, old)) => {
            let lead = &old[..old.len() - old.trim_start().len()];
            let trail = &old[old.trim_end().len()..];
            format!("{name}:{lead}{value}{trail}")
        }
        None => line.to_owned(),
    }
}

/// Filters channels of an ISO-MME dataset into a new dataset, the folder
/// `out` (replaced whole). Every file but the filtered channels' and the
/// channel list is copied byte for byte (each checked first: text, every
/// value a number or `NOVALUE`, as many as it says). A filtered channel's
/// file keeps its encoding, byte-order mark, line ends, padding and
/// number style (decimals, or exponent form); only its values (in the
/// file's own unit: the filter is linear), its `Channel frequency class`
/// and its `Channel code` change, the code's last character becoming the
/// class letter (A: CFC 1000, B: 600, C: 180, D: 60), also in the list.
/// What the dataset's folder or its `Channel/` folder holds beyond the
/// dataset (its .mme, the channel list and the channels listed) is not
/// copied: it is returned, relative to the dataset's folder, to be named.
pub fn filter_dataset(
    path: &Path,
    cfc: Cfc,
    channels: &[String],
    out: &Path,
) -> Result<Vec<PathBuf>, ToolError> {
    let mut dataset = Dataset::open(path)?;
    let series = dataset.read_stated(channels)?;
    let filter = coefficients(&series.file, cfc, sample_period(&series.series())?)?;
    let letter = iso_mme::filter_letter(cfc.class());
    let renamed = |code: &str| {
        let mut c: Vec<char> = code.chars().collect();
        if let Some(last) = c.last_mut() {
            *last = letter;
        }
        c.into_iter().collect::<String>()
    };
    // the output must state true classes and stay readable: no time
    // channel (others refer to it by its code), no class above the one
    // the data already has, no code that another channel holds
    for c in &series.channels {
        let refuse = |why: String| ToolError::FilterChannel {
            file: dataset.chn.clone(),
            channel: c.code.clone(),
            why,
        };
        if iso_mme::is_time_code(&c.code) {
            return Err(refuse("it is a time channel (dimension TI)".into()));
        }
        if let StatedClass::Cfc(stated) = c.class
            && f64::from(stated) < cfc.class()
        {
            return Err(refuse(format!(
                "it is already at CFC {stated}, and filtering at CFC {} cannot give back what that removed (its code would claim CFC {})",
                cfc.class(),
                cfc.class()
            )));
        }
        let new = renamed(&c.code);
        if let Some(other) = dataset
            .channels
            .iter()
            .find(|o| o.code == new && !channels.contains(&o.code))
        {
            return Err(refuse(format!(
                "its filtered code `{new}` is the code of line {} of the list",
                other.line
            )));
        }
        if let Some(other) = series
            .channels
            .iter()
            .find(|o| o.code != c.code && renamed(&o.code) == new)
        {
            return Err(refuse(format!(
                "its filtered code `{new}` is also that of `{}`",
                other.code
            )));
        }
    }
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    let base = dataset.mme.parent().unwrap_or(Path::new(".")).to_owned();
    let relative = |p: &Path| p.strip_prefix(&base).unwrap_or(p).to_owned();
    let mme = dataset.mme.clone();
    files.push((relative(&mme), dataset.read_file(&mme)?.bytes));
    let chn_path = dataset.chn.clone();
    let chn = dataset.read_file(&chn_path)?;
    let lines: Vec<(usize, String)> = dataset
        .channels
        .iter()
        .filter(|c| channels.contains(&c.code))
        .map(|c| (c.line, c.code.clone()))
        .collect();
    let chn_bytes = rewrite(
        &chn,
        |n, line| {
            let (_, code) = lines.iter().find(|(l, _)| *l == n)?;
            let (name, value) = line.split_once(':')?;
            Some(format!(
                "{name}:{}",
                value.replacen(code.as_str(), &renamed(code), 1)
            ))
        },
        |_| None,
    );
    files.push((relative(&chn_path), chn_bytes));
    for listed in dataset.channels.clone() {
        let code = &listed.code;
        if !channels.contains(code) {
            let text = dataset.check_copied(code)?;
            files.push((relative(&listed.file), text.bytes));
            continue;
        }
        let stated = series
            .channel(code)
            .expect("each filtered channel was read");
        let y = filtered(&stated.file, code, &filter, &stated.values)?;
        let (file, text, raw) = dataset.raw_channel(code)?;
        let style = NumberStyle::of(raw.values.iter().map(|(_, v)| v.as_str()));
        // values right-aligned to one width stay so
        let bodies: Vec<&str> = text.text.lines().collect();
        let value_lines: Vec<&str> = raw.values.iter().map(|(n, _)| bodies[n - 1]).collect();
        let width = value_lines.first().map(|l| l.chars().count());
        let aligned = width.is_some_and(|w| {
            value_lines.iter().all(|l| l.chars().count() == w)
                && value_lines.iter().any(|l| l.starts_with([' ', '\t']))
        });
        let by_line: std::collections::HashMap<usize, f64> = raw
            .values
            .iter()
            .zip(&y)
            .map(|((n, _), v)| (*n, *v))
            .collect();
        let header_at = |name: &str| {
            raw.header
                .lines
                .iter()
                .position(|(n, _)| n == name)
                .map(|i| raw.header_line_numbers[i])
        };
        let code_line = header_at("Channel code");
        let class_line = header_at("Channel frequency class");
        let last_header = raw.header_line_numbers.last().copied().unwrap_or(0);
        let class_text = format!("{}", cfc.class());
        let new_code = renamed(code);
        let padding_of_last = bodies
            .get(last_header.wrapping_sub(1))
            .and_then(|l| l.find(':'))
            .unwrap_or(28);
        let bytes = rewrite(
            &text,
            |n, line| {
                if Some(n) == code_line {
                    return Some(with_value(line, &new_code));
                }
                if Some(n) == class_line {
                    return Some(with_value(line, &class_text));
                }
                let v = by_line.get(&n)?;
                let number = style.format(*v);
                if aligned {
                    let w = width.unwrap_or(0);
                    return Some(format!("{number:>w$}"));
                }
                let trimmed = line.trim();
                let lead = &line[..line.len() - line.trim_start().len()];
                let trail = &line[line.trim_end().len()..];
                debug_assert!(!trimmed.is_empty());
                Some(format!("{lead}{number}{trail}"))
            },
            |n| {
                (class_line.is_none() && n == last_header).then(|| {
                    format!(
                        "{:<padding_of_last$}:{class_text}",
                        "Channel frequency class"
                    )
                })
            },
        );
        files.push((relative(&file), bytes));
    }
    // What the dataset's folder and its `Channel/` folder hold beyond the
    // dataset (its .mme, its channel list, the channels it lists) is not
    // copied, and named, so that nothing is dropped silently.
    let mut left_out: Vec<PathBuf> = Vec::new();
    let channel_dir = dataset.chn.parent().map(Path::to_owned);
    for dir in std::iter::once(base.clone()).chain(channel_dir.clone()) {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten().take(MAX_LEFT_OUT_LISTED) {
            let name = relative(&entry.path());
            let is_channel_dir = channel_dir.as_deref() == Some(entry.path().as_path());
            if !is_channel_dir && !files.iter().any(|(f, _)| *f == name) {
                left_out.push(name);
            }
        }
    }
    left_out.sort();
    // `out` must be new, empty or an earlier filter's output, and neither
    // be nor hold the dataset read.
    let inputs = [path, dataset.mme.as_path()];
    crate::io::replace_folder(
        out,
        &crate::io::Owner::new(crate::io::Command::Filter, &inputs),
        crate::io::OnError::KeepOld,
        |tmp| -> Result<(), OutputError> {
            for (name, bytes) in &files {
                // a name from the dataset's channel list never leaves the
                // output folder, whatever the reader let through
                let plain = name
                    .components()
                    .all(|c| matches!(c, std::path::Component::Normal(_)));
                if !plain {
                    return Err(OutputError::new(
                        name,
                        std::io::Error::new(
                            std::io::ErrorKind::InvalidInput,
                            "this file of the dataset would be written outside the output folder (its name, from the dataset, holds `..` or a root): refused",
                        ),
                    ));
                }
                let target = tmp.join(name);
                if let Some(parent) = target.parent() {
                    std::fs::create_dir_all(parent).map_err(|e| OutputError::new(parent, e))?;
                }
                write_atomic(&target, bytes)?;
            }
            Ok(())
        },
    )?;
    Ok(left_out)
}

/// The most entries of a dataset's folders [`filter_dataset`] looks at for
/// what it does not copy (a folder of a million files costs no more).
const MAX_LEFT_OUT_LISTED: usize = 10_000;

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
