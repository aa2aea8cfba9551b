//! What a run of the solvers produced, as plain data: each solver's
//! [`SolverResult`] and, when both ran, their [`Comparison`]. Built by
//! [`crate::simulate`], read by the verdicts, the sweep rows and the
//! reports.

use super::{ChannelComparison, ContactComparison, InjuryComparison};
use crate::solver::SolverResult;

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
    /// The analytic solver's, when it ran.
    pub analytic: Option<SolverResult>,
    /// The engine's, when it ran.
    pub engine: Option<SolverResult>,
    /// When both ran.
    pub comparison: Option<Comparison>,
}
