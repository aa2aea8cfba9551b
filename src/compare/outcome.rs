//! The outcome of a command that judges cases (`occupant check`, `occupant
//! compare`), as plain data: every [`Case`], judged (its [`CaseVerdict`]
//! and the figures it wrote) or errored, in the order given. Built by the
//! commands, rendered by the reports; neither uses the other's types.

use super::verdict::CaseVerdict;

/// A case that ran and was judged, with the figures it wrote.
#[derive(Clone, Debug)]
pub struct JudgedCase {
    /// The judgement.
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
    /// The case `name` from `source`, stopped by `error` (its causes on one
    /// line).
    pub fn new(name: &str, source: &str, error: &dyn std::error::Error) -> CaseError {
        CaseError {
            name: name.to_owned(),
            source: source.to_owned(),
            message: crate::error::error_chain(error),
        }
    }
}

/// One case of a check or a comparison, in the order the cases were given.
// A check holds a handful of cases: boxing the verdict would only make them
// harder to match on.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum Case {
    /// Ran, and was judged.
    Judged(JudgedCase),
    /// Did not run to a verdict.
    Errored(CaseError),
}

impl Case {
    /// The scenario's (or the comparison's) name.
    pub fn name(&self) -> &str {
        match self {
            Case::Judged(j) => &j.verdict.name,
            Case::Errored(e) => &e.name,
        }
    }

    /// Pass, fail or error.
    pub fn status(&self) -> Status {
        match self {
            Case::Judged(j) if j.verdict.pass => Status::Pass,
            Case::Judged(_) => Status::Fail,
            Case::Errored(_) => Status::Error,
        }
    }

    /// The verdict, when the case was judged.
    pub fn verdict(&self) -> Option<&CaseVerdict> {
        match self {
            Case::Judged(j) => Some(&j.verdict),
            Case::Errored(_) => None,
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

/// Everything the reports of a check or a comparison show: every case,
/// judged or errored, in the order given (never the order of completion).
#[derive(Clone, Debug)]
pub struct Outcome {
    /// What the reports are titled: [`CHECK_TITLE`] or [`COMPARE_TITLE`].
    pub title: &'static str,
    /// The cases, in the order given.
    pub cases: Vec<Case>,
}

/// The title of `occupant check`'s reports.
pub const CHECK_TITLE: &str = "occupant check";
/// The title of `occupant compare`'s reports.
pub const COMPARE_TITLE: &str = "occupant compare";

impl Outcome {
    fn count(&self, status: Status) -> usize {
        self.cases.iter().filter(|c| c.status() == status).count()
    }

    /// Cases within every tolerance.
    pub fn passed(&self) -> usize {
        self.count(Status::Pass)
    }

    /// Cases out of some tolerance.
    pub fn failed(&self) -> usize {
        self.count(Status::Fail)
    }

    /// Cases that did not run to a verdict.
    pub fn errored(&self) -> usize {
        self.count(Status::Error)
    }

    /// Error if any case errored, else fail if any failed, else pass (also
    /// for no case at all).
    pub fn status(&self) -> Status {
        self.cases
            .iter()
            .map(Case::status)
            .max()
            .unwrap_or(Status::Pass)
    }

    /// Every case passed.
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
