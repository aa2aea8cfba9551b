//! What runs and checks produce, as plain data: the results of the solvers
//! (built by [`run`](crate::run), read by [`report::summary`](crate::report::summary))
//! and the outcomes of a check's cases (built by [`check`](crate::check),
//! read by [`report::check`](crate::report::check) and
//! [`report::table`](crate::report::table)). The runners and their reports
//! both use this module and neither uses the other's types.

use crate::compare::verdict::CaseVerdict;
use crate::compare::{ChannelComparison, ContactComparison, InjuryComparison};
use crate::contact::ContactEvent;
use crate::history::KeyFigures;
use crate::injury::InjuryFigures;

/// What one solver produced.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverResult {
    pub figures: KeyFigures,
    /// The head's first contact with a panel, if any.
    pub contact: Option<ContactEvent>,
    /// Under a `[contact]` law: HIC and the impact's figures.
    pub injury: Option<InjuryFigures>,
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

/// The outcome of a check or a comparison.
#[derive(Clone, Debug)]
pub struct CheckOutcome {
    pub cases: Vec<CaseVerdict>,
}

impl CheckOutcome {
    pub fn pass(&self) -> bool {
        self.cases.iter().all(|c| c.pass)
    }
}
