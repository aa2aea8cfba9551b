//! `occupant check`: cases run, compared, judged against their tolerances,
//! and reported for CI (`occupant compare` is in [`crate::compare_csv`]).
//!
//! Exit-code contract (see `main.rs`): 0 when every case is within its
//! tolerances, 1 when any is not, 2 on an error.

use crate::compare::rate_histories;
use crate::compare::verdict::CaseVerdict;
use crate::history::{Channel, Sample};
use crate::output::{OutputError, write_atomic};
use crate::report::plots;
use crate::run::{self, Error, Keep, Selection};
use crate::scenario::Scenario;
use crate::solver::SolverKind;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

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

pub(crate) fn input_error(path: &Path, message: impl Into<String>) -> Error {
    Error::Input {
        path: path.to_owned(),
        message: message.into(),
    }
}

/// The scenario files named by `paths`: files as given, folders by their
/// `*.toml` files in name order.
pub fn scenario_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>, Error> {
    let mut files = Vec::new();
    for path in paths {
        if path.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(path)
                .map_err(|e| input_error(path, format!("cannot read the folder: {e}")))?
                .filter_map(|entry| entry.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml") && p.is_file())
                .collect();
            if found.is_empty() {
                return Err(input_error(path, "the folder holds no *.toml scenario"));
            }
            found.sort();
            files.extend(found);
        } else if path.is_file() {
            files.push(path.clone());
        } else {
            return Err(input_error(path, "no such file or folder"));
        }
    }
    Ok(files)
}

/// Runs every scenario with both solvers (in parallel), judges each against
/// its `[tolerance]`, and writes the per-scenario outputs and figures under
/// `out_dir/<name>/` and the reports in `out_dir`. `progress` is called once
/// per finished scenario.
pub fn check(
    paths: &[PathBuf],
    out_dir: &Path,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<CheckOutcome, Error> {
    let files = scenario_files(paths)?;
    // Every file is read and validated before anything runs.
    let scenarios: Vec<(Scenario, PathBuf)> = files
        .into_iter()
        .map(|f| Scenario::load(&f).map(|s| (s, f)))
        .collect::<Result<_, _>>()?;
    for (i, (s, f)) in scenarios.iter().enumerate() {
        if let Some((_, other)) = scenarios[..i].iter().find(|(o, _)| o.name == s.name) {
            return Err(input_error(
                f,
                format!(
                    "scenario name {:?} is also used by {}: names must differ, they name the output folders",
                    s.name,
                    other.display()
                ),
            ));
        }
    }
    std::fs::create_dir_all(out_dir).map_err(|e| OutputError::new(out_dir, e))?;
    let cases = scenarios
        .par_iter()
        .map(|(scenario, file)| {
            let verdict = check_scenario(scenario, file, out_dir);
            progress(&scenario.name);
            verdict
        })
        .collect::<Result<Vec<_>, _>>()?;
    let outcome = CheckOutcome { cases };
    crate::report::check::write_reports(&outcome, out_dir)?;
    Ok(outcome)
}

/// One scenario: run, write, rate, judge, plot.
pub fn check_scenario(
    scenario: &Scenario,
    source: &Path,
    out_dir: &Path,
) -> Result<CaseVerdict, Error> {
    let folder = out_dir.join(&scenario.name);
    run::in_folder(&folder, |folder| {
        let (_, results, histories) =
            run::write_run(scenario, source, folder, Selection::Both, Keep::Histories)?;
        let (analytic, engine) = (&histories[0], &histories[1]);
        let criteria = &scenario.tolerance;
        let comparison = results.comparison.expect("both solvers ran");
        let channels = comparison
            .channels
            .into_iter()
            .zip(rate_histories(analytic, engine))
            .map(|(c, r)| criteria.judge(c, r))
            .collect();
        let contact_of = |r: &Option<run::SolverResult>| r.as_ref().and_then(|r| r.contact.clone());
        let (ca, ce) = (contact_of(&results.analytic), contact_of(&results.engine));
        let contact =
            (!scenario.panels.is_empty()).then(|| criteria.judge_contact(ca.as_ref(), ce.as_ref()));
        write_figures(folder, analytic, engine, ca.as_ref().map(|c| c.t_s))?;
        let injury_of = |r: &Option<run::SolverResult>| r.as_ref().and_then(|r| r.injury.clone());
        let injury = match (injury_of(&results.analytic), injury_of(&results.engine)) {
            (Some(a), Some(e)) => {
                write_head_figure(folder, analytic, engine, &a, &e)?;
                Some(criteria.judge_injury(&a, &e))
            }
            _ => None,
        };
        Ok(CaseVerdict::new(
            &scenario.name,
            &source.display().to_string(),
            (SolverKind::Analytic.name(), SolverKind::Engine.name()),
            channels,
            contact,
        )
        .with_injury(injury))
    })
}

fn figure_error(folder: &Path, file: &str, message: String) -> Error {
    Error::Output(OutputError::new(
        &folder.join(file),
        std::io::Error::other(message),
    ))
}

/// The paper's figures and one difference plot per channel.
fn write_figures(
    folder: &Path,
    analytic: &[Sample],
    engine: &[Sample],
    contact_s: Option<f64>,
) -> Result<(), Error> {
    for figure in &plots::PAPER_FIGURES {
        let svg = plots::paper_figure(figure, analytic, engine, contact_s)
            .map_err(|e| figure_error(folder, figure.file, e))?;
        write_atomic(&folder.join(figure.file), svg.as_bytes())?;
    }
    for channel in Channel::ALL {
        let file = plots::difference_file(channel);
        let svg = plots::difference_figure(channel, analytic, engine, contact_s)
            .map_err(|e| figure_error(folder, &file, e))?;
        write_atomic(&folder.join(&file), svg.as_bytes())?;
    }
    Ok(())
}

/// The CFC 1000 head acceleration of both solvers with the HIC windows and
/// the FMVSS 208 limits.
fn write_head_figure(
    folder: &Path,
    analytic: &[Sample],
    engine: &[Sample],
    a: &crate::injury::InjuryFigures,
    e: &crate::injury::InjuryFigures,
) -> Result<(), Error> {
    let filtered = |h: &[Sample]| {
        let mut acc = crate::injury::InjuryAccumulator::default();
        h.iter().for_each(|s| acc.push(s));
        acc.filtered_resultant()
    };
    let svg = plots::head_acceleration_figure(&filtered(analytic), &filtered(engine), a, e)
        .map_err(|m| figure_error(folder, plots::HEAD_FIGURE, m))?;
    write_atomic(&folder.join(plots::HEAD_FIGURE), svg.as_bytes())?;
    Ok(())
}
