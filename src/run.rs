//! One run of a scenario, end to end: model → solvers → histories → summary.
//! Every file lands in `<out>/<name>/` through a temporary name.

use crate::history::{CsvHistory, FigureAccumulator, HistorySink, KeyFigures};
use crate::model::Model;
use crate::output::OutputError;
use crate::report::summary::{RunSummary, SolverSummary};
use crate::scenario::{Scenario, ScenarioError};
use crate::solver::{self, AnalyticSolver, RunError, SolverKind};
use std::path::{Path, PathBuf};

/// Anything that can stop `occupant run`.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// What a run produced.
#[derive(Debug)]
pub struct RunOutcome {
    pub folder: PathBuf,
    pub summary: RunSummary,
}

/// The figures of one solver run, without any file written (benchmarks,
/// tests, sweeps).
pub fn solve_figures(
    scenario: &Scenario,
    kind: SolverKind,
    extra: &mut [&mut dyn HistorySink],
) -> Result<KeyFigures, RunError> {
    let model = Model::from_scenario(scenario);
    let grid = scenario.simulation.grid();
    let mut figures = FigureAccumulator::new();
    let mut sinks: Vec<&mut dyn HistorySink> = vec![&mut figures];
    sinks.extend(extra.iter_mut().map(|s| &mut **s as &mut dyn HistorySink));
    match kind {
        SolverKind::Analytic => {
            let mut s = AnalyticSolver::new(&model, scenario.analytic.dt_s);
            solver::run(&mut s, &grid, &mut sinks)?;
        }
    }
    Ok(figures
        .figures()
        .expect("the output grid always holds t = 0"))
}

/// Runs a scenario and writes `<out_dir>/<name>/analytic.csv` and
/// `summary.json`. `source` names where the scenario came from.
pub fn run_scenario(
    scenario: &Scenario,
    source: &Path,
    out_dir: &Path,
) -> Result<RunOutcome, Error> {
    let folder = out_dir.join(&scenario.name);
    let created = !folder.exists();
    std::fs::create_dir_all(&folder).map_err(|e| OutputError::new(&folder, e))?;
    let result = write_run(scenario, source, &folder);
    if result.is_err() && created {
        // Leave no trace of a failed run: the folder holds no file yet, since
        // every file is renamed into place only after its run succeeded.
        let _ = std::fs::remove_dir(&folder);
    }
    result.map(|summary| RunOutcome { folder, summary })
}

fn write_run(scenario: &Scenario, source: &Path, folder: &Path) -> Result<RunSummary, Error> {
    let mut csv = CsvHistory::create(&folder.join("analytic.csv"))?;
    let figures = solve_figures(scenario, SolverKind::Analytic, &mut [&mut csv])?;
    let summary = RunSummary::new(
        scenario,
        source,
        SolverSummary {
            dt_s: scenario.analytic.dt_s,
            figures,
        },
    );
    // Both files are complete before either is renamed into place.
    let json = summary.to_json();
    csv.finish()?;
    crate::output::write_atomic(&folder.join("summary.json"), json.as_bytes())?;
    Ok(summary)
}
