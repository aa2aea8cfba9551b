//! `occupant sweep`: a parameter study run through the sweep domain
//! ([`crate::sweep`]: design, vary, runner), its report rendered by
//! [`crate::report::sweep`], its progress on stderr.

use crate::compare::outcome::Status;
use crate::sweep::{Options, Shard, SweepError};
use std::path::Path;

/// `occupant sweep`: runs the sweep file `sweep` (or its `shard`) into
/// `out/<name>/` on `jobs` threads (default: every core), keeping the rows
/// already written with `resume`; prints the counts and the first
/// failures. Passes when every run is ok.
pub fn execute(
    sweep: &Path,
    out: &Path,
    jobs: Option<usize>,
    shard: Option<Shard>,
    resume: bool,
) -> Result<Status, SweepError> {
    let options = Options {
        sweep: sweep.to_owned(),
        out: out.to_owned(),
        jobs,
        shard: shard.unwrap_or(Shard::WHOLE),
        resume,
    };
    let bar = super::progress::runs_bar();
    let outcome = crate::sweep::sweep_with_report(
        &options,
        &|p| {
            bar.set_length(p.total);
            bar.set_position(p.done);
        },
        &crate::report::sweep::write,
    )?;
    bar.finish_and_clear();
    print!(
        "{}",
        crate::report::sweep::printed(&outcome.summary, &outcome.folder, &outcome.first_errors)
    );
    Ok(Status::from_pass(outcome.all_ok()))
}

/// At the commands' boundary a sweep error is one of `run`'s: output
/// errors stay typed, the rest become an input error on the same path with
/// the same message.
impl From<SweepError> for super::Error {
    fn from(e: SweepError) -> Self {
        match e {
            SweepError::Output(o) => super::Error::Output(o),
            SweepError::File(crate::scenario::ScenarioError::Syntax {
                file,
                line,
                column,
                message,
            }) => super::Error::Input {
                path: std::path::PathBuf::from(format!("{}:{line}:{column}", file.display())),
                message: format!("TOML syntax error: {message}"),
            },
            other => {
                let path = other.path().to_owned();
                let text = crate::sweep::one_line(&other);
                let prefix = format!("{}: ", path.display());
                let message = text.strip_prefix(&prefix).unwrap_or(&text).to_owned();
                super::Error::Input { path, message }
            }
        }
    }
}
