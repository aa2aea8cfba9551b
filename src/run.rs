//! One run of a scenario, end to end: model → solvers (in lockstep on the
//! output grid) → histories → comparison → summary. Every file lands in
//! `<out>/<name>/` through a temporary name, after every solver succeeded.

use crate::compare::{ChannelComparison, ComparisonAccumulator};
use crate::history::{CsvHistory, FigureAccumulator, KeyFigures, Sample};
use crate::model::Model;
use crate::output::OutputError;
use crate::report::summary::{RunSummary, SolverSummary};
use crate::scenario::{Scenario, ScenarioError};
use crate::solver::{AnalyticSolver, EngineSolver, RunError, Solver, SolverKind};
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

/// Which solvers a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Selection {
    Analytic,
    Engine,
    Both,
}

impl Selection {
    pub fn kinds(self) -> &'static [SolverKind] {
        match self {
            Selection::Analytic => &[SolverKind::Analytic],
            Selection::Engine => &[SolverKind::Engine],
            Selection::Both => &[SolverKind::Analytic, SolverKind::Engine],
        }
    }
}

/// File names inside `<out>/<name>/`.
pub const SUMMARY_FILE: &str = "summary.json";
pub const COMPARISON_FILE: &str = "comparison.csv";

/// The history file of a solver.
pub fn history_file(kind: SolverKind) -> String {
    format!("{}.csv", kind.name())
}

/// What the solvers produced.
#[derive(Clone, Debug, PartialEq)]
pub struct Results {
    pub analytic: Option<KeyFigures>,
    pub engine: Option<KeyFigures>,
    /// Analytic (reference) against engine (candidate), when both ran.
    pub comparison: Option<Vec<ChannelComparison>>,
}

/// What a run wrote.
#[derive(Debug)]
pub struct RunOutcome {
    pub folder: PathBuf,
    pub summary: RunSummary,
}

fn make_solver<'m>(
    kind: SolverKind,
    model: &'m Model,
    scenario: &Scenario,
) -> Box<dyn Solver + 'm> {
    match kind {
        SolverKind::Analytic => Box::new(AnalyticSolver::new(model, scenario.analytic.dt_s)),
        SolverKind::Engine => Box::new(EngineSolver::new(
            model,
            &scenario.engine,
            scenario.simulation.grid(),
        )),
    }
}

/// Runs the selected solvers side by side over the output grid. With a
/// `folder`, each solver's history streams to `<folder>/<solver>.csv`
/// (under a temporary name until [`finish`](Self)); without, nothing is
/// written (benchmarks, tests, sweeps).
pub fn simulate(
    scenario: &Scenario,
    selection: Selection,
    folder: Option<&Path>,
) -> Result<(Results, Vec<CsvHistory>), RunError> {
    let model = Model::from_scenario(scenario);
    let grid = scenario.simulation.grid();
    let kinds = selection.kinds();
    let mut solvers: Vec<Box<dyn Solver + '_>> = kinds
        .iter()
        .map(|k| make_solver(*k, &model, scenario))
        .collect();
    let mut figures: Vec<FigureAccumulator> =
        kinds.iter().map(|_| FigureAccumulator::new()).collect();
    let mut csvs = match folder {
        Some(dir) => kinds
            .iter()
            .map(|k| CsvHistory::create(&dir.join(history_file(*k))))
            .collect::<Result<Vec<_>, _>>()?,
        None => Vec::new(),
    };
    let mut comparison = (kinds.len() == 2).then(ComparisonAccumulator::new);
    let mut samples: Vec<Sample> = Vec::with_capacity(kinds.len());
    for t in grid.times() {
        samples.clear();
        for (i, solver) in solvers.iter_mut().enumerate() {
            let sample = solver.advance_to(t)?;
            figures[i].push(&sample);
            if let Some(csv) = csvs.get_mut(i) {
                crate::history::HistorySink::record(csv, &sample)?;
            }
            samples.push(sample);
        }
        if let Some(c) = &mut comparison {
            c.push(&samples[0], &samples[1]);
        }
    }
    let figures_of = |kind: SolverKind| {
        kinds
            .iter()
            .position(|k| *k == kind)
            .and_then(|i| figures[i].figures())
    };
    let results = Results {
        analytic: figures_of(SolverKind::Analytic),
        engine: figures_of(SolverKind::Engine),
        comparison: comparison.map(|c| c.result()),
    };
    Ok((results, csvs))
}

/// The key figures of one solver, nothing written.
pub fn solve_figures(scenario: &Scenario, kind: SolverKind) -> Result<KeyFigures, RunError> {
    let selection = match kind {
        SolverKind::Analytic => Selection::Analytic,
        SolverKind::Engine => Selection::Engine,
    };
    let (results, _) = simulate(scenario, selection, None)?;
    Ok(match kind {
        SolverKind::Analytic => results.analytic,
        SolverKind::Engine => results.engine,
    }
    .expect("the selected solver ran"))
}

/// Runs a scenario and writes into `<out_dir>/<name>/`: a history per solver,
/// `comparison.csv` when both ran, and `summary.json`. Outputs of a solver
/// not selected this time are removed, so the folder never mixes runs.
/// `source` names where the scenario came from.
pub fn run_scenario(
    scenario: &Scenario,
    source: &Path,
    out_dir: &Path,
    selection: Selection,
) -> Result<RunOutcome, Error> {
    let folder = out_dir.join(&scenario.name);
    let created = !folder.exists();
    std::fs::create_dir_all(&folder).map_err(|e| OutputError::new(&folder, e))?;
    let result = write_run(scenario, source, &folder, selection);
    if result.is_err() && created {
        // Leave no trace of a failed run: the folder holds no file yet, since
        // every file is renamed into place only after the run succeeded.
        let _ = std::fs::remove_dir(&folder);
    }
    result.map(|summary| RunOutcome { folder, summary })
}

fn write_run(
    scenario: &Scenario,
    source: &Path,
    folder: &Path,
    selection: Selection,
) -> Result<RunSummary, Error> {
    let (results, csvs) = simulate(scenario, selection, Some(folder))?;
    let summary = RunSummary::new(
        scenario,
        source,
        results
            .analytic
            .map(|figures| SolverSummary::analytic(scenario, figures)),
        results
            .engine
            .map(|figures| SolverSummary::engine(scenario, figures)),
        results.comparison.clone(),
    );
    // Everything is computed before anything is renamed into place.
    let json = summary.to_json();
    let comparison_csv = results
        .comparison
        .as_deref()
        .map(crate::report::comparison::to_csv)
        .transpose()
        .map_err(|e| OutputError::new(&folder.join(COMPARISON_FILE), e))?;
    for csv in csvs {
        csv.finish()?;
    }
    let comparison_path = folder.join(COMPARISON_FILE);
    match comparison_csv {
        Some(text) => crate::output::write_atomic(&comparison_path, text.as_bytes())?,
        None => remove_stale(&comparison_path)?,
    }
    for kind in [SolverKind::Analytic, SolverKind::Engine] {
        if !selection.kinds().contains(&kind) {
            remove_stale(&folder.join(history_file(kind)))?;
        }
    }
    crate::output::write_atomic(&folder.join(SUMMARY_FILE), json.as_bytes())?;
    Ok(summary)
}

fn remove_stale(path: &Path) -> Result<(), OutputError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(OutputError::new(path, e)),
        _ => Ok(()),
    }
}
