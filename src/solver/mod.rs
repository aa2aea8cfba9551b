//! The solvers: each advances the one [`Model`](crate::model::Model) to the
//! output times and hands back [`Sample`]s. They never print or write files.

pub mod analytic;
pub mod engine;
pub mod ode;

pub use analytic::AnalyticSolver;
pub use engine::EngineSolver;

use crate::contact::ContactEvent;
use crate::history::{HistorySink, OutputGrid, Sample};
use crate::output::OutputError;

/// Which solver, as named on the command line and in outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SolverKind {
    Analytic,
    Engine,
}

impl SolverKind {
    pub const fn name(self) -> &'static str {
        match self {
            SolverKind::Analytic => "analytic",
            SolverKind::Engine => "engine",
        }
    }

    /// The scenario key that sets this solver's step.
    pub const fn step_key(self) -> &'static str {
        match self {
            SolverKind::Analytic => "analytic.dt_s",
            SolverKind::Engine => "engine.dt_s",
        }
    }
}

/// A solver failure.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SolveError {
    #[error(
        "{} solver: the state became non-finite at t = {t_s} s; the step {dt_s} s is too large for this scenario: try a smaller `{}`",
        .solver.name(), .solver.step_key()
    )]
    NonFinite {
        solver: SolverKind,
        t_s: f64,
        dt_s: f64,
    },
}

/// A time-stepping solver of the occupant model.
pub trait Solver {
    fn kind(&self) -> SolverKind;

    /// Advances to `t_s` (not earlier than the last time asked for) and
    /// returns the sample there; `None` once the run has stopped at a
    /// contact before `t_s` (with `stop_at_contact`). The first call may ask
    /// for t = 0.
    fn advance_to(&mut self, t_s: f64) -> Result<Option<Sample>, SolveError>;

    /// The head's first contact with a panel, once it has happened.
    fn contact(&self) -> Option<&ContactEvent>;

    /// Under a `[contact]` law: (onset, release) of every contact so far,
    /// release `None` while still touching.
    fn contact_intervals(&self) -> Vec<(f64, Option<f64>)> {
        Vec::new()
    }
}

/// Why a run stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Solve(#[from] SolveError),
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Runs a solver over the output grid, feeding every sample to every sink.
pub fn run(
    solver: &mut dyn Solver,
    grid: &OutputGrid,
    sinks: &mut [&mut dyn HistorySink],
) -> Result<(), RunError> {
    for t in grid.times() {
        let Some(sample) = solver.advance_to(t)? else {
            break;
        };
        for sink in sinks.iter_mut() {
            sink.record(&sample)?;
        }
    }
    Ok(())
}
