//! `occupant compare`: two time-history CSVs (a test against the model, two
//! codes, two versions) compared channel by channel, rated, judged, and
//! reported for CI.
//!
//! Everything is read, validated and computed before anything is written:
//! an error leaves the output folder as it was. The candidate is resampled
//! linearly onto the reference's times within their common span; that span
//! is judged by [`Coverage`]. Figures are named by
//! [`crate::report::escape::file_stems`], so a column name cannot reach
//! outside the output folder.
//!
//! Exit-code contract (see `main.rs`): 0 when every channel is within its
//! tolerances, 1 when any is not, 2 on an error.

use crate::compare::coverage::{Coverage, CoverageError};
use crate::compare::iso18571::{self, RatingError};
use crate::compare::outcome::{COMPARE_TITLE, Case, JudgedCase, Outcome, Status};
use crate::compare::verdict::CaseVerdict;
use crate::compare::{SeriesComparison, iso18571_applies};
use crate::history::{Channel, Unit};
use crate::io::iso_mme::{self, Dataset};
use crate::io::{
    Command, CsvError, CsvTime, History, OutputError, Owner, ReadError, ReadOptions, read_history,
    write_atomic,
};
use crate::report::{escape, plots};
use crate::scenario::Tolerances;
use std::path::{Path, PathBuf};

/// The case's name, and the folder under the output directory that holds
/// its figures.
pub const CASE: &str = "compare";

/// Why two files cannot be compared.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A CSV history cannot be read.
    #[error(transparent)]
    Csv(#[from] CsvError),
    /// A history file (CSV or ISO-MME dataset) cannot be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The output cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A paired channel is in a unit of another dimension than the reference's.
    #[error(
        "{}: channel `{candidate_channel}` is in {candidate_unit}, the reference's `{reference_channel}` in {reference_unit}: they do not measure the same thing",
        candidate.display()
    )]
    UnitMismatch {
        candidate: PathBuf,
        reference_channel: String,
        candidate_channel: String,
        reference_unit: String,
        candidate_unit: String,
    },
    /// A channel's unit is unknown and differs from the other file's.
    #[error(
        "{}: channel `{channel}`: unit {unit:?} is not one the reader knows ({}), and the other file's channel is in {other:?}: the values cannot be brought to one unit",
        file.display(), iso_mme::KNOWN_UNITS
    )]
    UnknownUnit {
        file: PathBuf,
        channel: String,
        unit: String,
        other: String,
    },
    /// A `--max-abs` bound's unit does not fit its channel.
    #[error("--max-abs {name}={value}{unit}: {why}")]
    MaxAbsUnit {
        name: String,
        value: f64,
        unit: &'static str,
        why: String,
    },
    /// An ISO-MME dataset cannot be read.
    #[error(transparent)]
    Mme(#[from] crate::io::MmeError),
    /// The candidate's time span cannot be compared with the reference's.
    #[error("{}: {source}", candidate.display())]
    Coverage {
        candidate: PathBuf,
        #[source]
        source: CoverageError,
    },
    /// The ISO/TS 18571 rating cannot be computed.
    #[error("{}: {source}", candidate.display())]
    Rating {
        candidate: PathBuf,
        #[source]
        source: RatingError,
    },
    /// A `--channel` is given twice.
    #[error("--channel {0} is given twice: name each channel once")]
    RepeatedChannel(String),
    /// A `--max-abs` channel is given twice.
    #[error("--max-abs {0}=… is given twice: give each channel one bound")]
    RepeatedMaxAbs(String),
    /// A `--max-abs` names a channel that is not compared.
    #[error(
        "--max-abs {name}=…: `{name}` is not a compared channel (compared: {compared}): name a compared channel, or add --channel {name}"
    )]
    MaxAbsNotCompared { name: String, compared: String },
    /// The two files share no channel name.
    #[error(
        "{}: no channel in common with the reference {} (reference: {reference_names}; candidate: {candidate_names})",
        candidate.display(), reference.display()
    )]
    NoCommonChannel {
        reference: PathBuf,
        candidate: PathBuf,
        reference_names: String,
        candidate_names: String,
    },
    /// A channel's values overflow when resampled or subtracted.
    #[error(
        "{}: column `{channel}`: values up to {largest:e} overflow when resampled or subtracted from the reference's: rescale the channel",
        candidate.display()
    )]
    Overflow {
        candidate: PathBuf,
        channel: String,
        largest: f64,
    },
    /// The comparison's figure cannot be drawn.
    #[error("{}: cannot draw the figure: {message}", path.display())]
    Figure { path: PathBuf, message: String },
}

/// A `--channel` value: `NAME` (the same in both files),
/// `REF_NAME=CAND_NAME`, or `REF_NAME=-CAND_NAME` (the candidate negated:
/// a J211 export's sign undone), as (reference's, candidate's, negated).
fn pair(channel: &str) -> Pair {
    match channel.split_once('=') {
        Some((r, c)) => {
            let c = c.trim();
            let (c, negated) = match c.strip_prefix('-') {
                Some(rest) => (rest.trim(), true),
                None => (c, false),
            };
            Pair {
                reference: r.trim().to_owned(),
                candidate: c.to_owned(),
                negated,
            }
        }
        None => Pair {
            reference: channel.to_owned(),
            candidate: channel.to_owned(),
            negated: false,
        },
    }
}

/// One channel to compare: its name in each file, and whether the
/// candidate is negated.
#[derive(Clone, Debug, PartialEq)]
struct Pair {
    reference: String,
    candidate: String,
    negated: bool,
}

/// `--max-abs NAME=VALUE[UNIT]`: a bound on the max |difference| of a
/// compared channel, in the reference channel's unit as its file states
/// it, or in `unit` when one follows the number (`=2g`, `=19.6m/s**2`).
#[derive(Clone, Debug, PartialEq)]
pub struct MaxAbs {
    /// The compared channel's name (the reference's).
    pub name: String,
    /// The bound.
    pub value: f64,
    /// The bound's unit, when one follows the number; `None`: the reference
    /// channel's own unit.
    pub unit: Option<Unit>,
}

impl MaxAbs {
    /// Parses `NAME=VALUE[UNIT]`: VALUE a finite number > 0, UNIT one of
    /// the spellings [`Unit::from_mme`] knows.
    pub fn parse(s: &str) -> Result<MaxAbs, String> {
        let (name, value) = s.split_once('=').ok_or_else(|| {
            format!("{s:?} must be NAME=VALUE or NAME=VALUE UNIT, e.g. theta2_rad=2e-4 or 11HEAD0000H3ACRA=2g")
        })?;
        let value = value.trim();
        // the longest leading part that is a number; the rest the unit
        let split = (1..=value.len())
            .rev()
            .filter(|&i| value.is_char_boundary(i))
            .find(|&i| value[..i].parse::<f64>().is_ok())
            .ok_or_else(|| format!("{value:?} must begin with a finite number > 0"))?;
        let number: f64 = value[..split].parse().expect("found above");
        // `2e` followed by a unit letter: the parse above took `2` only
        if !(number.is_finite() && number > 0.0) {
            return Err(format!("{value:?} must be a finite number > 0"));
        }
        let rest = value[split..].trim();
        let unit = if rest.is_empty() {
            None
        } else {
            Some(Unit::from_mme(rest).ok_or_else(|| {
                format!(
                    "{rest:?} after the number is not a unit the tool knows ({})",
                    iso_mme::KNOWN_UNITS
                )
            })?)
        };
        Ok(MaxAbs {
            name: name.trim().to_owned(),
            value: number,
            unit,
        })
    }
}

/// The names of the channels of a file, without reading its values for a
/// dataset (every channel but the time channels), or from the CSV read.
fn listed_names(path: &Path, csv: &Option<History>) -> Result<Vec<String>, CompareError> {
    match csv {
        Some(h) => Ok(h.series.names().map(str::to_owned).collect()),
        None => Ok(Dataset::open(path)?.data_codes()),
    }
}

/// The factor that brings the candidate's channel into the reference's
/// unit: by their units when both are known; 1 when one states none (a
/// CSV column without a unit suffix) or both write the same unknown unit.
fn unit_factor(
    reference: &Path,
    candidate: &Path,
    r: &History,
    c: &History,
    pair: &Pair,
) -> Result<f64, CompareError> {
    let (rn, cn) = (&pair.reference, &pair.candidate);
    let sign = if pair.negated { -1.0 } else { 1.0 };
    let (rt, ct) = (r.unit_text(rn), c.unit_text(cn));
    match (r.series.unit_of(rn), c.series.unit_of(cn)) {
        (Some(ru), Some(cu)) => {
            cu.factor_to(ru)
                .map(|f| f * sign)
                .ok_or(CompareError::UnitMismatch {
                    candidate: candidate.to_owned(),
                    reference_channel: rn.clone(),
                    candidate_channel: cn.clone(),
                    reference_unit: rt.to_owned(),
                    candidate_unit: ct.to_owned(),
                })
        }
        _ if rt.is_empty() || ct.is_empty() || rt == ct => Ok(sign),
        (None, _) => Err(CompareError::UnknownUnit {
            file: reference.to_owned(),
            channel: rn.clone(),
            unit: rt.to_owned(),
            other: ct.to_owned(),
        }),
        (_, None) => Err(CompareError::UnknownUnit {
            file: candidate.to_owned(),
            channel: cn.clone(),
            unit: ct.to_owned(),
            other: rt.to_owned(),
        }),
    }
}

/// `; candidate negated: CAND (as REF), …` for the pairs compared negated,
/// so the reports say so; empty when none is.
fn negated_note(pairs: &[Pair]) -> String {
    let negated: Vec<String> = pairs
        .iter()
        .filter(|p| p.negated)
        .map(|p| format!("{} (as {})", p.candidate, p.reference))
        .collect();
    if negated.is_empty() {
        String::new()
    } else {
        format!("; candidate negated: {}", negated.join(", "))
    }
}

/// The bounds in the reference channels' units.
fn bounds_in_reference_units(
    bounds: &[MaxAbs],
    r: &History,
) -> Result<Vec<(String, f64)>, CompareError> {
    bounds
        .iter()
        .map(|b| {
            let Some(unit) = b.unit else {
                return Ok((b.name.clone(), b.value));
            };
            let error = |why: String| CompareError::MaxAbsUnit {
                name: b.name.clone(),
                value: b.value,
                unit: unit.mme(),
                why,
            };
            let stated = r.unit_text(&b.name);
            match r.series.unit_of(&b.name) {
                Some(ru) => unit
                    .factor_to(ru)
                    .map(|f| (b.name.clone(), b.value * f))
                    .ok_or_else(|| {
                        error(format!(
                            "the reference channel is in {stated}, which {} does not measure",
                            unit.mme()
                        ))
                    }),
                None if stated.is_empty() => Err(error(
                    "the reference channel states no unit: write the bound in its values' unit, without a unit".into(),
                )),
                None => Err(error(format!(
                    "the reference channel's unit {stated:?} is not one the tool knows: write the bound in it, without a unit"
                ))),
            }
        })
        .collect()
}

/// Flags that contradict themselves, found before any file is read.
fn check_flags(channels: &[String], bounds: &[MaxAbs]) -> Result<(), CompareError> {
    for (i, name) in channels.iter().enumerate() {
        if channels[..i].contains(name) {
            return Err(CompareError::RepeatedChannel(name.clone()));
        }
    }
    for (i, b) in bounds.iter().enumerate() {
        if bounds[..i].iter().any(|o| o.name == b.name) {
            return Err(CompareError::RepeatedMaxAbs(b.name.clone()));
        }
    }
    Ok(())
}

/// One channel, computed: its verdict and its figure.
struct Compared {
    verdict: crate::compare::verdict::ChannelVerdict,
    svg: String,
}

/// Compares `candidate` against `reference` (see the module), judged by
/// `criteria` (its `allow_partial` turns a partial span into a note) with
/// the absolute bounds `max_abs` (compared channels only; each in the
/// reference channel's unit, or its own, converted; `criteria.max_abs` is
/// not used), and writes the figures under `out_dir/compare/` and the
/// reports in `out_dir`.
///
/// Either file may be a CSV (its time column `time`) or an ISO-MME dataset
/// (a `.mme` file or its folder, its channels named by code). Values are
/// compared in the reference channel's unit as its file states it (a
/// dataset's `Unit` line, a CSV name's suffix): the reports and figures
/// show it. A channel `REF_NAME=CAND_NAME` compares two differently named
/// channels, under the reference's name, `REF_NAME=-CAND_NAME` the
/// candidate negated; when both units are known the candidate is converted
/// into the reference's. Without `channels`, every channel both files
/// hold, the time channels of a dataset (dimension `TI`) excepted.
pub fn compare_files(
    reference: &Path,
    candidate: &Path,
    time: &CsvTime,
    channels: &[String],
    max_abs: &[MaxAbs],
    criteria: &Tolerances,
    out_dir: &Path,
) -> Result<Outcome, CompareError> {
    check_flags(channels, max_abs)?;
    let options = |names: Vec<String>| ReadOptions {
        time: time.clone(),
        channels: names,
    };
    // a CSV is read whole once; a dataset's channels as they are needed
    let csv = |path: &Path| -> Result<Option<History>, CompareError> {
        if iso_mme::is_dataset(path) {
            Ok(None)
        } else {
            Ok(Some(read_history(path, &options(Vec::new()))?))
        }
    };
    let (r_csv, c_csv) = (csv(reference)?, csv(candidate)?);
    let pairs: Vec<Pair> = if channels.is_empty() {
        let r_names = listed_names(reference, &r_csv)?;
        let c_names = listed_names(candidate, &c_csv)?;
        let common: Vec<Pair> = r_names
            .iter()
            .filter(|n| c_names.contains(n))
            // a name from a file is a name, never a `REF=CAND` directive
            .map(|n| Pair {
                reference: n.clone(),
                candidate: n.clone(),
                negated: false,
            })
            .collect();
        if common.is_empty() {
            return Err(CompareError::NoCommonChannel {
                reference: reference.to_owned(),
                candidate: candidate.to_owned(),
                reference_names: r_names.join(", "),
                candidate_names: c_names.join(", "),
            });
        }
        common
    } else {
        channels.iter().map(|c| pair(c)).collect()
    };
    let read = |path: &Path, csv: Option<History>, names: Vec<String>| match csv {
        Some(h) => Ok::<History, CompareError>(h),
        None => Ok(read_history(path, &options(names))?),
    };
    let r = read(
        reference,
        r_csv,
        pairs.iter().map(|p| p.reference.clone()).collect(),
    )?;
    let c = read(
        candidate,
        c_csv,
        pairs.iter().map(|p| p.candidate.clone()).collect(),
    )?;
    for p in &pairs {
        r.series.column(&p.reference)?;
        c.series.column(&p.candidate)?;
    }
    let mut factors = Vec::with_capacity(pairs.len());
    for p in &pairs {
        factors.push(unit_factor(reference, candidate, &r, &c, p)?);
    }
    let names: Vec<String> = pairs.iter().map(|p| p.reference.clone()).collect();
    if let Some(b) = max_abs.iter().find(|b| !names.contains(&b.name)) {
        return Err(CompareError::MaxAbsNotCompared {
            name: b.name.clone(),
            compared: names.join(", "),
        });
    }
    let criteria = Tolerances {
        max_abs: bounds_in_reference_units(max_abs, &r)?,
        ..criteria.clone()
    };
    let (r_units, r_dataset) = (&r, r.dataset);
    let (r, c) = (&r.series, &c.series);
    let coverage =
        Coverage::judge(&r.times, &c.times, criteria.allow_partial).map_err(|source| {
            CompareError::Coverage {
                candidate: candidate.to_owned(),
                source,
            }
        })?;
    let times = &r.times[coverage.rows.clone()];
    if names.iter().any(|n| iso18571_applies(n)) {
        iso18571::check_span(times[0], times[times.len() - 1]).map_err(|source| {
            CompareError::Rating {
                candidate: candidate.to_owned(),
                source,
            }
        })?;
    }
    let stems = escape::file_stems(&names);
    let folder = out_dir.join(CASE);
    // the neck force's components against the largest peak of the four, as
    // `check` judges them, when the reference is one of our histories
    let neck_force_peak = crate::compare::NECK_FORCE
        .iter()
        .filter(|_| !r_dataset)
        .filter_map(|c| r.column(c.name()).ok())
        .flat_map(|v| v[coverage.rows.clone()].iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let mut computed = Vec::with_capacity(names.len());
    for ((pair, stem), factor) in pairs.iter().zip(&stems).zip(&factors) {
        let (channel, cand_name) = (&pair.reference, &pair.candidate);
        let rv = &r.column(channel)?[coverage.rows.clone()];
        let scaled: Vec<f64>;
        let cand_values = if *factor == 1.0 {
            c.column(cand_name)?
        } else {
            scaled = c.column(cand_name)?.iter().map(|v| v * factor).collect();
            &scaled
        };
        let cv = iso18571::resample(&c.times, cand_values, times);
        if cv
            .iter()
            .zip(rv)
            .any(|(b, a)| !b.is_finite() || !(a - b).is_finite())
        {
            let largest = cand_values
                .iter()
                .chain(rv)
                .fold(0.0f64, |m, v| m.max(v.abs()));
            return Err(CompareError::Overflow {
                candidate: candidate.to_owned(),
                channel: channel.clone(),
                largest,
            });
        }
        let mut series = SeriesComparison::default();
        for ((t, a), b) in times.iter().zip(rv).zip(&cv) {
            series.push(*t, *a, *b);
        }
        let unit = match Channel::from_name(channel) {
            Some(ours) if !r_dataset => ours.unit(),
            _ => r_units.unit_text(channel),
        };
        let rating = if iso18571_applies(channel) {
            iso18571::rate_sampled(times, rv, &cv).map_err(|source| CompareError::Rating {
                candidate: candidate.to_owned(),
                source,
            })?
        } else {
            None
        };
        let mut result = series.result(channel, unit);
        if !r_dataset
            && Channel::from_name(channel).is_some_and(|c| crate::compare::NECK_FORCE.contains(&c))
        {
            result.judge_against_peak(neck_force_peak);
        }
        let verdict = criteria.judge(result, rating);
        let label = if unit.is_empty() {
            channel.clone()
        } else {
            format!("{channel} [{unit}]")
        };
        let svg =
            plots::pair_figure(&label, times, rv, &cv).map_err(|message| CompareError::Figure {
                path: folder.join(format!("{stem}.svg")),
                message,
            })?;
        computed.push(Compared { verdict, svg });
    }

    // Everything is known: now write. The figures' folder is replaced as a
    // whole, and the reports as a set, so nothing of an earlier comparison
    // survives beside this one.
    // The folder must be new, empty or an earlier comparison's, and hold
    // neither file compared.
    let inputs = [reference, candidate];
    let owner = Owner::new(Command::Compare, &inputs);
    crate::io::prepare_folder(out_dir, &owner)?;
    crate::report::check::remove_reports(out_dir)?;
    let files: Vec<String> = stems.iter().map(|s| format!("{s}.svg")).collect();
    crate::io::replace_folder(
        &folder,
        &owner,
        crate::io::OnError::KeepOld,
        |tmp| -> Result<(), OutputError> {
            for (one, file) in computed.iter().zip(&files) {
                write_atomic(&tmp.join(file), one.svg.as_bytes())?;
            }
            Ok(())
        },
    )?;
    let case = CaseVerdict::new(
        CASE,
        &format!(
            "{} against {}{}",
            candidate.display(),
            reference.display(),
            negated_note(&pairs)
        ),
        (
            &reference.display().to_string(),
            &candidate.display().to_string(),
        ),
        computed.into_iter().map(|c| c.verdict).collect(),
        None,
    )
    .with_coverage(coverage);
    let report = Outcome {
        title: COMPARE_TITLE,
        cases: vec![Case::Judged(JudgedCase {
            verdict: case,
            figures: files,
        })],
    };
    crate::report::check::write_check_reports(&report, out_dir)?;
    Ok(report)
}

/// `occupant compare`: compares `candidate` against `reference` (see
/// [`compare_files`]) with the flags' criteria only (no default absolute
/// bound for another file's channels), prints the notes and the counts,
/// appends the step summary; the status is the comparison's.
#[allow(clippy::too_many_arguments)]
pub fn execute(
    reference: &Path,
    candidate: &Path,
    time: &CsvTime,
    channels: &[String],
    max_abs: &[MaxAbs],
    max_rel_to_peak: f64,
    iso18571_min: f64,
    allow_partial: bool,
    out: &Path,
) -> Result<Status, CompareError> {
    let criteria = Tolerances {
        max_abs: Vec::new(),
        max_rel_to_peak,
        iso18571_min,
        allow_partial,
        ..Default::default()
    };
    let outcome = compare_files(
        reference, candidate, time, channels, max_abs, &criteria, out,
    )?;
    for note in outcome
        .cases
        .iter()
        .filter_map(Case::verdict)
        .flat_map(|c| c.notes())
    {
        eprintln!("note: {note}");
    }
    super::append_step_summary(&outcome);
    println!(
        "wrote {}",
        out.join(crate::report::check::MARKDOWN_FILE).display()
    );
    print!("{}", crate::report::table::check_report(&outcome));
    Ok(outcome.status())
}
