//! `occupant hic`: the injury figures of any time history (test data as
//! much as our own outputs: a CSV read by the one history reader
//! ([`crate::io::read_csv`]), or an ISO-MME dataset), and what it
//! shares with `occupant filter` ([`super::filter`]): the error type, the
//! sample-rate bounds and the checked J211 filter.
//!
//! Limits, checked before any work:
//! - the sample rate lies in [[`MIN_RATE_HZ`], [`MAX_RATE_HZ`]];
//! - under a CFC class, the rate carries the class (its design frequency
//!   2.0775·CFC below the Nyquist frequency);
//! - every filtered value and every figure is finite (values near
//!   ±1.8e308 overflow: an error, not an infinite HIC).

use crate::compare::outcome::Status;
use crate::history::Unit;
use crate::injury::cfc::{Cfc, Coefficients};
use crate::injury::hic::{G, HeadFigures};
use crate::io::OutputError;
use crate::io::iso_mme::{self, MmeError};
use crate::io::{CsvError, CsvSeries, CsvTime, ReadError, ReadOptions, StatedClass, read_history};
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
    /// A CSV history cannot be read.
    #[error(transparent)]
    Csv(#[from] CsvError),
    /// A history file (CSV or ISO-MME dataset) cannot be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// An ISO-MME dataset cannot be read.
    #[error(transparent)]
    Mme(#[from] MmeError),
    /// The output cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// `--unit` contradicts the unit a dataset's channel states.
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
    /// A channel is not an acceleration.
    #[error(
        "{}: channel `{channel}` is in {unit}, not an acceleration",
        file.display()
    )]
    NotAcceleration {
        file: PathBuf,
        channel: String,
        unit: String,
    },
    /// A channel's unit is unknown, so it cannot be brought to g.
    #[error(
        "{}: channel `{channel}`: unit {unit:?} is not one the reader knows ({}), and the HIC needs the values in g",
        file.display(), iso_mme::KNOWN_UNITS
    )]
    UnknownUnit {
        file: PathBuf,
        channel: String,
        unit: String,
    },
    /// A channel was filtered at another class than CFC 1000.
    #[error(
        "{}: channel `{channel}` is {stated}, not CFC 1000: the regulation's HIC is computed on CFC 1000 data, and a channel filtered at another class cannot be brought to it. Give the unfiltered channel, or force the HIC on this one with --cfc none (a warning says so)",
        file.display()
    )]
    NotCfc1000 {
        file: PathBuf,
        channel: String,
        stated: String,
    },
    /// Neither one channel nor two or three axes were given.
    #[error(
        "{given} --channel given: the HIC takes one channel (a resultant) or two or three axes (each filtered, then the resultant)"
    )]
    AxisCount { given: usize },
    /// A resultant channel is given as one of several axes.
    #[error(
        "{}: channel `{channel}` is a resultant (direction R): with more than one --channel each is an axis",
        file.display()
    )]
    ResultantAsAxis { file: PathBuf, channel: String },
    /// The sampling rate is outside the range the tools accept.
    #[error(
        "{}: sampled at {rate_hz:.3e} Hz (every {dt_s:.3e} s), outside the {MIN_RATE_HZ:e} Hz to {MAX_RATE_HZ:e} Hz the tools accept: is `t_s` in seconds?",
        file.display()
    )]
    SampleRate {
        file: PathBuf,
        rate_hz: f64,
        dt_s: f64,
    },
    /// The sampling rate is too low for the CFC filter asked for.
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
    /// `--unit` contradicts a CSV column's unit suffix.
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
    /// A channel's values overflow in the filter or the resultant.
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
    /// A `--channel` is given twice.
    #[error("--channel {channel} is given twice: name each channel once")]
    RepeatedChannel { channel: String },
    /// A dataset's output is asked for on stdout (`-o -`).
    #[error(
        "{}: -o - writes a CSV to stdout, but a dataset's output is a dataset: give -o a folder",
        file.display()
    )]
    DatasetToStdout { file: PathBuf },
    /// A channel cannot be written into the filtered dataset.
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
    /// In standard gravities, g (9.80665 m/s²).
    G,
    /// In m/s².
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
pub(super) fn sample_period(series: &CsvSeries) -> Result<f64, ToolError> {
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
pub(super) fn coefficients(file: &Path, cfc: Cfc, dt: f64) -> Result<Coefficients, ToolError> {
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
pub(super) fn filtered(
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
    /// The channel's name.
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
    /// The head figures computed.
    pub figures: HeadFigures,
    /// The unit the acceleration channels were read in.
    pub unit: AccelUnit,
    /// The channels the HIC was computed from: one (a resultant), or the
    /// axes whose filtered resultant it is.
    pub channels: Vec<String>,
    /// What was done to each channel before the HIC.
    pub filtering: Vec<ChannelFiltering>,
    /// Why the channels differ from those asked for, when they do (our own
    /// CSV's `head_a_g`, computed from its axes as `run` does).
    pub note: Option<String>,
    /// The warnings to print (e.g. a channel not at CFC 1000 used with `--cfc none`).
    pub warnings: Vec<String>,
}

/// `hic --json`: the figures, and how they were obtained.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HicJson<'a> {
    /// The head figures computed.
    #[serde(flatten)]
    pub figures: &'a HeadFigures,
    /// The channels the HIC was computed from.
    pub channels: &'a [String],
    /// `"resultant"`: one channel taken as the resultant; `"axes"`: each
    /// axis filtered, then the resultant (FMVSS 208).
    pub computed_from: &'static str,
    /// What was done to each channel before the HIC.
    pub filtering: &'a [ChannelFiltering],
    /// Why the channels differ from those asked for, when they do.
    pub note: Option<&'a str>,
}

impl HicReport {
    /// The report as the JSON the `hic` command writes: the figures, the channels
    /// read and whether they were computed from the axes or a resultant.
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

/// How `--cfc` was given to `hic`: not at all, `none`, or a class.
pub fn hic_filter(cfc: Option<Option<Cfc>>) -> HicFilter {
    match cfc {
        None => HicFilter::Auto,
        Some(None) => HicFilter::Off,
        Some(Some(c)) => HicFilter::Apply(c),
    }
}

/// `occupant hic`: the head figures of `file` (see [`hic_of`]), printed
/// as a table with what was filtered and why, or as one JSON object; the
/// warnings on stderr.
pub fn execute(
    file: &Path,
    time: &CsvTime,
    channels: &[String],
    unit: Option<AccelUnit>,
    choice: HicFilter,
    json: bool,
) -> Result<Status, ToolError> {
    let report = hic_of(file, time, channels, unit, choice)?;
    for warning in &report.warnings {
        eprintln!("warning: {warning}");
    }
    if json {
        println!(
            "{}",
            serde_json::to_string(&report.json()).expect("figures serialize")
        );
    } else {
        print!("{}", crate::report::table::head_figures(&report.figures));
        print!("{}", report.explanation());
    }
    Ok(Status::Pass)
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
