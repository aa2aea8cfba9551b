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
use crate::history::{Channel, CsvError, CsvSeries, read_csv};
use crate::output::{OutputError, write_atomic};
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
    Output(#[from] OutputError),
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

/// The channels to compare: those named (each once, in both files), or
/// every column both files have, in the reference's order.
fn channel_names(
    channels: &[String],
    r: &CsvSeries,
    c: &CsvSeries,
) -> Result<Vec<String>, CompareError> {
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
        return Ok(names);
    }
    for name in channels {
        r.column(name)?;
        c.column(name)?;
    }
    Ok(channels.to_vec())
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
pub fn compare_files(
    reference: &Path,
    candidate: &Path,
    channels: &[String],
    criteria: &Tolerances,
    out_dir: &Path,
) -> Result<CheckReport, CompareError> {
    check_flags(channels, criteria)?;
    let (r, c) = (read_csv(reference)?, read_csv(candidate)?);
    let names = channel_names(channels, &r, &c)?;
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
    for (channel, stem) in names.iter().zip(&stems) {
        let rv = &r.column(channel)?[coverage.rows.clone()];
        let cv = iso18571::resample(&c.times, c.column(channel)?, times);
        if cv
            .iter()
            .zip(rv)
            .any(|(b, a)| !b.is_finite() || !(a - b).is_finite())
        {
            let largest = c
                .column(channel)?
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
        let unit = Channel::from_name(channel).map_or("", |c| c.unit());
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
    crate::report::check::remove_reports(out_dir)?;
    let files: Vec<String> = stems.iter().map(|s| format!("{s}.svg")).collect();
    crate::output::replace_folder(
        &folder,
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
