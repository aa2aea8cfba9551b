//! The commands, one file each: what `occupant <command>` does with what
//! the user typed (parsed by [`crate::cli`]): it calls the domain below,
//! writes the outputs, prints to stdout and stderr, and says the
//! [`Status`](crate::compare::outcome::Status) the binary exits with.
//! The domain modules never print; only these do.

pub mod check;
pub mod compare;
pub mod filter;
pub mod hic;
pub mod merge;
pub mod run;
pub mod sweep;

use crate::io::OutputError;
use crate::scenario::{BUILT_IN_NAME, Scenario, ScenarioError};
use crate::simulate::JudgeError;
use crate::solver::RunError;
use std::path::{Path, PathBuf};

/// Anything that can stop `occupant run` or `occupant check`.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scenario file that cannot be used.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A solver that failed, or a scenario beyond its limits.
    #[error(transparent)]
    Run(#[from] RunError),
    /// An output that cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The engine could not be judged against the analytic solver.
    #[error(transparent)]
    Judge(#[from] JudgeError),
    /// Any other input that cannot be used: a path, a CSV file.
    #[error("{path}: {message}")]
    Input {
        /// The input.
        path: PathBuf,
        /// Why it cannot be used.
        message: String,
    },
    /// Several inputs that cannot be used, each named with its own error
    /// (`occupant check` reads every file before it stops).
    #[error("{}", several(.0))]
    Several(Vec<Error>),
    /// The worker threads of a check could not be started.
    #[error("cannot start {jobs} worker threads: {message}")]
    Threads {
        /// The threads asked for.
        jobs: usize,
        /// Why they could not start.
        message: String,
    },
}

fn several(errors: &[Error]) -> String {
    let mut s = format!("{} inputs cannot be used:", errors.len());
    for e in errors {
        s.push_str("\n  ");
        s.push_str(&crate::error::error_chain(e));
    }
    s
}

/// The scenario at `path`, or the built-in paper scenario, with where it
/// came from.
pub fn load(path: Option<&Path>) -> Result<(Scenario, PathBuf), Error> {
    Ok(match path {
        Some(p) => (Scenario::load(p)?, p.to_owned()),
        None => (Scenario::built_in(), Path::new(BUILT_IN_NAME).to_owned()),
    })
}

/// Appends the step summary when `$GITHUB_STEP_SUMMARY` is set: a courtesy
/// to GitHub, so failing to write it warns and never hides the verdict.
pub fn append_step_summary(outcome: &crate::compare::outcome::Outcome) {
    if let Some(path) = crate::report::check::step_summary_path()
        && let Err(e) = crate::report::check::append_step_summary(&path, outcome)
    {
        eprintln!(
            "warning: $GITHUB_STEP_SUMMARY: {}; the reports and the verdict stand",
            crate::error::error_chain(&e)
        );
    }
}

/// The progress bars on stderr: shown only when stderr is a terminal and
/// `CI` is unset.
pub(crate) mod progress {
    use std::io::IsTerminal;

    /// Whether stderr may show a bar.
    fn allowed() -> bool {
        std::io::stderr().is_terminal() && std::env::var_os("CI").is_none()
    }

    /// The progress of one `run` on stderr: shown only when allowed and the
    /// run has taken more than a second.
    pub struct RunProgress {
        bar: indicatif::ProgressBar,
        start: std::time::Instant,
        shown: std::cell::Cell<bool>,
        allowed: bool,
    }

    impl RunProgress {
        /// A bar not shown yet, its clock started.
        pub fn start() -> RunProgress {
            let bar = indicatif::ProgressBar::hidden();
            bar.set_length(1000);
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{bar:30} {percent:>3}% of the run, {elapsed} elapsed, about {eta} left",
            ) {
                bar.set_style(style);
            }
            RunProgress {
                bar,
                start: std::time::Instant::now(),
                shown: std::cell::Cell::new(false),
                allowed: allowed(),
            }
        }

        /// The share of the run done, 0 to 1.
        pub fn update(&self, done: f64) {
            if self.allowed && !self.shown.get() && self.start.elapsed().as_secs_f64() > 1.0 {
                self.bar
                    .set_draw_target(indicatif::ProgressDrawTarget::stderr());
                self.shown.set(true);
            }
            self.bar.set_position((done * 1000.0) as u64);
        }

        /// Clears the bar.
        pub fn finish(&self) {
            self.bar.finish_and_clear();
        }
    }

    /// `check`'s bar: scenarios done of `len`, the last one's name.
    pub fn scenarios_bar(len: u64) -> indicatif::ProgressBar {
        if !allowed() {
            return indicatif::ProgressBar::hidden();
        }
        let bar = indicatif::ProgressBar::new(len);
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} scenarios, last: {msg}")
        {
            bar.set_style(style);
        }
        bar
    }

    /// The sweep's bar, with the rate and the time left.
    pub fn runs_bar() -> indicatif::ProgressBar {
        if !allowed() {
            return indicatif::ProgressBar::hidden();
        }
        let bar = indicatif::ProgressBar::new(0);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:30} {pos}/{len} runs, {per_sec}, ETA {eta}",
        ) {
            bar.set_style(style);
        }
        bar
    }
}
