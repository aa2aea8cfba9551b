//! What runs and checks produce, as plain data: the results of the solvers
//! (built by [`run`](crate::run), read by [`report::summary`](crate::report::summary))
//! and the outcomes of a check's cases (built by [`check`](crate::check),
//! read by [`report::check`](crate::report::check) and
//! [`report::table`](crate::report::table)). The runners and their reports
//! both use this module and neither uses the other's types.

use crate::compare::verdict::CaseVerdict;
use crate::compare::{ChannelComparison, ContactComparison, InjuryComparison};
use crate::history::KeyFigures;
use crate::injury::InjuryFigures;
use crate::model::contact::ContactEvent;

/// What one solver produced.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverResult {
    pub figures: KeyFigures,
    /// The head's first contact with a panel, if any.
    pub contact: Option<ContactEvent>,
    /// Under a `[contact]` law: HIC and the impact's figures.
    pub injury: Option<InjuryFigures>,
    /// The engine with Richardson extrapolation: where it stopped
    /// extrapolating (its pair parted) and went on with the run at dt/2
    /// alone; `None` when it held throughout (and for one run).
    pub richardson_stop: Option<crate::solver::RichardsonStop>,
}

/// Analytic (reference) against engine (candidate), when both ran.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// Per channel, over the output times both histories have.
    pub channels: Vec<ChannelComparison>,
    /// When both solvers saw a contact.
    pub contact: Option<ContactComparison>,
    /// Under a `[contact]` law.
    pub injury: Option<InjuryComparison>,
}

/// What the solvers produced.
#[derive(Clone, Debug, PartialEq)]
pub struct Results {
    pub analytic: Option<SolverResult>,
    pub engine: Option<SolverResult>,
    pub comparison: Option<Comparison>,
}

/// The verdicts of cases that all ran, without the files they wrote: what
/// `occupant compare` builds. [`CheckReport::from_verdicts`] joins them to
/// the reports.
#[derive(Clone, Debug)]
pub struct CheckOutcome {
    pub cases: Vec<CaseVerdict>,
}

impl CheckOutcome {
    pub fn pass(&self) -> bool {
        self.cases.iter().all(|c| c.pass)
    }
}

/// A case that ran and was judged, with the figures it wrote.
#[derive(Clone, Debug)]
pub struct JudgedCase {
    pub verdict: CaseVerdict,
    /// The figures this run wrote into `<out>/<name>/`, in reading order:
    /// file names, relative to that folder. Reports show exactly these.
    pub figures: Vec<String>,
}

/// A case that could not be judged: its run or its outputs failed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CaseError {
    /// The scenario's name.
    pub name: String,
    /// Where the scenario came from, as given.
    pub source: String,
    /// The error and its causes, on one line.
    pub message: String,
}

impl CaseError {
    pub fn new(name: &str, source: &str, error: &dyn std::error::Error) -> CaseError {
        CaseError {
            name: name.to_owned(),
            source: source.to_owned(),
            message: error_chain(error),
        }
    }
}

/// One case of a check, in the order the cases were given.
// A check holds a handful of cases: boxing the verdict would only make them
// harder to match on.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum CaseOutcome {
    Judged(JudgedCase),
    Errored(CaseError),
}

impl CaseOutcome {
    pub fn name(&self) -> &str {
        match self {
            CaseOutcome::Judged(j) => &j.verdict.name,
            CaseOutcome::Errored(e) => &e.name,
        }
    }

    pub fn status(&self) -> Status {
        match self {
            CaseOutcome::Judged(j) if j.verdict.pass => Status::Pass,
            CaseOutcome::Judged(_) => Status::Fail,
            CaseOutcome::Errored(_) => Status::Error,
        }
    }

    pub fn verdict(&self) -> Option<&CaseVerdict> {
        match self {
            CaseOutcome::Judged(j) => Some(&j.verdict),
            CaseOutcome::Errored(_) => None,
        }
    }
}

/// A case's, or a whole check's, verdict. Ordered: a check is as bad as
/// its worst case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// Within every tolerance.
    Pass,
    /// Ran, and out of some tolerance.
    Fail,
    /// Did not run to a verdict.
    Error,
}

impl Status {
    /// Pass or fail.
    pub fn from_pass(pass: bool) -> Status {
        if pass { Status::Pass } else { Status::Fail }
    }

    /// As `summary.json` spells it.
    pub fn name(self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Fail => "fail",
            Status::Error => "error",
        }
    }
}

/// Everything the reports of a check show: every case, judged or errored,
/// in the order given (never the order of completion).
#[derive(Clone, Debug)]
pub struct CheckReport {
    /// What the reports are titled: [`CHECK_TITLE`] or [`COMPARE_TITLE`].
    pub title: &'static str,
    pub cases: Vec<CaseOutcome>,
}

/// The reports' titles, by the command that wrote them.
pub const CHECK_TITLE: &str = "occupant check";
pub const COMPARE_TITLE: &str = "occupant compare";

impl CheckReport {
    /// Cases that all ran, each with the figures named by `figures`.
    pub fn from_verdicts(
        title: &'static str,
        outcome: CheckOutcome,
        figures: impl Fn(&CaseVerdict) -> Vec<String>,
    ) -> CheckReport {
        CheckReport {
            title,
            cases: outcome
                .cases
                .into_iter()
                .map(|verdict| {
                    CaseOutcome::Judged(JudgedCase {
                        figures: figures(&verdict),
                        verdict,
                    })
                })
                .collect(),
        }
    }

    fn count(&self, status: Status) -> usize {
        self.cases.iter().filter(|c| c.status() == status).count()
    }

    pub fn passed(&self) -> usize {
        self.count(Status::Pass)
    }

    pub fn failed(&self) -> usize {
        self.count(Status::Fail)
    }

    pub fn errored(&self) -> usize {
        self.count(Status::Error)
    }

    /// Error if any case errored, else fail if any failed, else pass (also
    /// for no case at all).
    pub fn status(&self) -> Status {
        self.cases
            .iter()
            .map(CaseOutcome::status)
            .max()
            .unwrap_or(Status::Pass)
    }

    pub fn pass(&self) -> bool {
        self.status() == Status::Pass
    }

    /// "3 passed, 1 failed, 1 errored".
    pub fn counts(&self) -> String {
        format!(
            "{} passed, {} failed, {} errored",
            self.passed(),
            self.failed(),
            self.errored()
        )
    }
}

/// An error and its causes on one line, each cause once.
pub fn error_chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !s.contains(&text) {
            s.push_str(": ");
            s.push_str(&text);
        }
        cause = c.source();
    }
    s
}
