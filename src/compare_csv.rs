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
use crate::compare::verdict::CaseVerdict;
use crate::compare::{SeriesComparison, iso18571_applies};
use crate::history::{
    Channel, CsvError, CsvSeries, CsvTime, ReadError, ReadOptions, Unit, read_series,
};
use crate::output::{Command, OutputError, Owner, write_atomic};
use crate::report::{escape, plots};
use crate::results::{COMPARE_TITLE, CaseOutcome, CheckReport, JudgedCase};
use crate::scenario::Tolerances;
use std::path::{Path, PathBuf};

/// The case's name, and the folder under the output directory that holds
/// its figures.
pub const CASE: &str = "compare";

/// Why two files cannot be compared.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error(transparent)]
    Csv(#[from] CsvError),
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error(
        "{}: channel `{candidate_channel}` is in {candidate_unit}, the reference's `{reference_channel}` in {reference_unit}: they do not measure the same thing",
        candidate.display()
    )]
    UnitMismatch {
        candidate: PathBuf,
        reference_channel: String,
        candidate_channel: String,
        reference_unit: &'static str,
        candidate_unit: &'static str,
    },
    #[error("{}: {source}", candidate.display())]
    Coverage {
        candidate: PathBuf,
        #[source]
        source: CoverageError,
    },
    #[error("{}: {source}", candidate.display())]
    Rating {
        candidate: PathBuf,
        #[source]
        source: RatingError,
    },
    #[error("--channel {0} is given twice: name each channel once")]
    RepeatedChannel(String),
    #[error("--max-abs {0}=… is given twice: give each channel one bound")]
    RepeatedMaxAbs(String),
    #[error(
        "--max-abs {name}=…: `{name}` is not a compared channel (compared: {compared}): name a compared channel, or add --channel {name}"
    )]
    MaxAbsNotCompared { name: String, compared: String },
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
    #[error(
        "{}: column `{channel}`: values up to {largest:e} overflow when resampled or subtracted from the reference's: rescale the channel",
        candidate.display()
    )]
    Overflow {
        candidate: PathBuf,
        channel: String,
        largest: f64,
    },
    #[error("{}: cannot draw the figure: {message}", path.display())]
    Figure { path: PathBuf, message: String },
}

/// A `--channel` value: `NAME` (the same in both files) or
/// `REF_NAME=CAND_NAME`, as (reference's, candidate's).
fn pair(channel: &str) -> (String, String) {
    match channel.split_once('=') {
        Some((r, c)) => (r.trim().to_owned(), c.trim().to_owned()),
        None => (channel.to_owned(), channel.to_owned()),
    }
}

/// The channels to compare as (reference's name, candidate's name): those
/// named (each once, in both files), or every column both files have, in
/// the reference's order.
fn channel_names(
    channels: &[String],
    r: &CsvSeries,
    c: &CsvSeries,
) -> Result<Vec<(String, String)>, CompareError> {
    if channels.is_empty() {
        let names: Vec<String> = r
            .names()
            .filter(|n| c.names().any(|m| m == *n))
            .map(str::to_owned)
            .collect();
        if names.is_empty() {
            let list = |s: &CsvSeries| s.names().collect::<Vec<_>>().join(", ");
            return Err(CompareError::NoCommonChannel {
                reference: r.file.clone(),
                candidate: c.file.clone(),
                reference_names: list(r),
                candidate_names: list(c),
            });
        }
        return Ok(names.into_iter().map(|n| (n.clone(), n)).collect());
    }
    let pairs: Vec<(String, String)> = channels.iter().map(|c| pair(c)).collect();
    for (rn, cn) in &pairs {
        r.column(rn)?;
        c.column(cn)?;
    }
    Ok(pairs)
}

/// The factor that brings the candidate's channel into the reference's
/// unit (1 when either unit is unknown or they agree).
fn unit_factor(
    candidate: &Path,
    r: &CsvSeries,
    c: &CsvSeries,
    (rn, cn): &(String, String),
) -> Result<f64, CompareError> {
    match (r.unit_of(rn), c.unit_of(cn)) {
        (Some(ru), Some(cu)) => cu.factor_to(ru).ok_or(CompareError::UnitMismatch {
            candidate: candidate.to_owned(),
            reference_channel: rn.clone(),
            candidate_channel: cn.clone(),
            reference_unit: ru.mme(),
            candidate_unit: cu.mme(),
        }),
        _ => Ok(1.0),
    }
}

/// Flags that contradict themselves, found before any file is read.
fn check_flags(channels: &[String], criteria: &Tolerances) -> Result<(), CompareError> {
    for (i, name) in channels.iter().enumerate() {
        if channels[..i].contains(name) {
            return Err(CompareError::RepeatedChannel(name.clone()));
        }
    }
    for (i, (name, _)) in criteria.max_abs.iter().enumerate() {
        if criteria.max_abs[..i].iter().any(|(n, _)| n == name) {
            return Err(CompareError::RepeatedMaxAbs(name.clone()));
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
/// `criteria` (its `max_abs` names compared channels only, its
/// `allow_partial` turns a partial span into a note), and writes the
/// figures under `out_dir/compare/` and the reports in `out_dir`.
///
/// Either file may be a CSV (its time column `time`) or an ISO-MME dataset
/// (a `.mme` file or its folder, its channels named by code). A channel
/// `REF_NAME=CAND_NAME` compares two differently named channels, under the
/// reference's name; when both units are known (a dataset's, a CSV name's
/// suffix) the candidate is converted into the reference's unit.
pub fn compare_files(
    reference: &Path,
    candidate: &Path,
    time: &CsvTime,
    channels: &[String],
    criteria: &Tolerances,
    out_dir: &Path,
) -> Result<CheckReport, CompareError> {
    check_flags(channels, criteria)?;
    let pairs: Vec<(String, String)> = channels.iter().map(|c| pair(c)).collect();
    let options = |names: Vec<String>| ReadOptions {
        time: time.clone(),
        channels: names,
    };
    let r = read_series(
        reference,
        &options(pairs.iter().map(|p| p.0.clone()).collect()),
    )?;
    let c = read_series(
        candidate,
        &options(pairs.iter().map(|p| p.1.clone()).collect()),
    )?;
    let pairs = channel_names(channels, &r, &c)?;
    let mut factors = Vec::with_capacity(pairs.len());
    for p in &pairs {
        factors.push(unit_factor(candidate, &r, &c, p)?);
    }
    let names: Vec<String> = pairs.iter().map(|p| p.0.clone()).collect();
    if let Some((name, _)) = criteria.max_abs.iter().find(|(n, _)| !names.contains(n)) {
        return Err(CompareError::MaxAbsNotCompared {
            name: name.clone(),
            compared: names.join(", "),
        });
    }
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
    let mut computed = Vec::with_capacity(names.len());
    for (((channel, cand_name), stem), factor) in pairs.iter().zip(&stems).zip(&factors) {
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
        let unit = Channel::from_name(channel)
            .map(|c| c.unit())
            .or_else(|| r.unit_of(channel).map(Unit::mme))
            .unwrap_or("");
        let rating = if iso18571_applies(channel) {
            iso18571::rate_sampled(times, rv, &cv).map_err(|source| CompareError::Rating {
                candidate: candidate.to_owned(),
                source,
            })?
        } else {
            None
        };
        let verdict = criteria.judge(series.result(channel, unit), rating);
        let svg = plots::pair_figure(channel, times, rv, &cv).map_err(|message| {
            CompareError::Figure {
                path: folder.join(format!("{stem}.svg")),
                message,
            }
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
    crate::output::prepare_folder(out_dir, &owner)?;
    crate::report::check::remove_reports(out_dir)?;
    let files: Vec<String> = stems.iter().map(|s| format!("{s}.svg")).collect();
    crate::output::replace_folder(
        &folder,
        &owner,
        crate::output::OnError::KeepOld,
        |tmp| -> Result<(), OutputError> {
            for (one, file) in computed.iter().zip(&files) {
                write_atomic(&tmp.join(file), one.svg.as_bytes())?;
            }
            Ok(())
        },
    )?;
    let case = CaseVerdict::new(
        CASE,
        &format!("{} against {}", candidate.display(), reference.display()),
        (
            &reference.display().to_string(),
            &candidate.display().to_string(),
        ),
        computed.into_iter().map(|c| c.verdict).collect(),
        None,
    )
    .with_coverage(coverage);
    let report = CheckReport {
        title: COMPARE_TITLE,
        cases: vec![CaseOutcome::Judged(JudgedCase {
            verdict: case,
            figures: files,
        })],
    };
    crate::report::check::write_check_reports(&report, out_dir)?;
    Ok(report)
}
