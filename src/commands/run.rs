//! `occupant run`: one scenario run end to end ([`crate::simulate`]) and
//! written whole: histories, comparison, poses, summary, and on request an
//! ISO-MME dataset per solver. The folder `<out>/<name>/` is built whole
//! under a temporary name and swapped into place only after everything
//! succeeded ([`crate::io::replace_folder`]).

use super::Error;
use crate::compare::Results;
use crate::compare::verdict::CaseVerdict;
use crate::history::Sample;
use crate::io::{OnError, OutputError};
use crate::model::Model;
use crate::report::summary::{RunSummary, SolverSummary};
use crate::report::table;
use crate::scenario::Scenario;
use crate::simulate::{Keep, Simulated, StateTrace, judge, simulate_reporting};
use crate::solver::{SolverKind, Solvers};
use std::path::{Path, PathBuf};

/// File names inside `<out>/<name>/`.
pub const SUMMARY_FILE: &str = "summary.json";
/// The comparison of the two solvers' histories, one row per channel.
pub const COMPARISON_FILE: &str = "comparison.csv";
/// The SVG figure of the occupant's poses over the run.
pub const POSES_FILE: &str = "poses.svg";

/// The folder of the ISO-MME datasets inside `<out>/<name>/`: one per
/// solver, `iso-mme/<solver>/`.
pub const ISO_MME_FOLDER: &str = "iso-mme";

/// What a run wrote.
#[derive(Debug)]
pub struct RunOutcome {
    /// `<out>/<name>/`.
    pub folder: PathBuf,
    /// What `summary.json` holds.
    pub summary: RunSummary,
    /// When both solvers ran: the verdict `check` would give, the engine
    /// against the analytic solver by the scenario's `[tolerance]`.
    pub verdict: Option<CaseVerdict>,
}

/// Runs a scenario and writes into `<out_dir>/<name>/`: a history per solver,
/// `comparison.csv` when both ran, `poses.svg` and `summary.json`. The
/// folder is replaced as a whole, so it holds this run's files and nothing
/// else (no output of another solver selection, contact setting or command
/// survives); a failed run leaves the old folder as it was. Refused while
/// another process writes the same folder. Stale temporaries of dead
/// processes in `out_dir` are removed first. `source` names where the
/// scenario came from.
pub fn run_scenario(
    scenario: &Scenario,
    source: &Path,
    out_dir: &Path,
    solvers: Solvers,
    iso_mme: bool,
    progress: &dyn Fn(f64),
) -> Result<RunOutcome, Error> {
    let folder = out_dir.join(&scenario.name);
    // A scenario beyond the solvers' limits is refused before anything is
    // created (simulate checks again, for every other caller).
    let model = Model::from_scenario(scenario);
    crate::solver::limits::check(scenario, &model, solvers.kinds())?;
    if iso_mme {
        crate::report::iso_mme::check_export_size(scenario)?;
    }
    crate::io::remove_stale_temporaries(out_dir, None);
    // Both solvers: the histories are kept for the verdict `check` would
    // give (printed, never the exit status).
    let keep = if solvers == Solvers::Both {
        Keep::Histories
    } else {
        Keep::Figures
    };
    // the scenario and what it read (a pulse table inside the folder
    // would be deleted with it)
    let inputs: Vec<&Path> = std::iter::once(source)
        .chain(scenario.read_files.iter().map(PathBuf::as_path))
        .collect();
    let owner = crate::io::Owner::new(crate::io::Command::Run, &inputs);
    in_folder(&folder, &owner, |folder| {
        let (summary, results, histories) =
            write_run(scenario, source, folder, solvers, keep, iso_mme, progress)?;
        let verdict = match histories.as_slice() {
            [analytic, engine] if keep == Keep::Histories => {
                Some(judge(scenario, source, &results, analytic, engine)?)
            }
            _ => None,
        };
        Ok((summary, verdict))
    })
    .map(|(summary, verdict)| RunOutcome {
        folder,
        summary,
        verdict,
    })
}

/// Runs and writes everything `occupant run` writes into `folder` (which
/// exists, and is empty: the temporary folder of [`in_folder`]); returns the
/// summary and what [`simulate`](crate::simulate::simulate) produced. With `iso_mme`, also an ISO-MME
/// dataset per solver in `iso-mme/<solver>/` ([`crate::report::iso_mme`]):
/// the histories are then kept in memory whatever `keep` says, as the
/// dataset's channel files need every sample of a channel at once.
pub fn write_run(
    scenario: &Scenario,
    source: &Path,
    folder: &Path,
    solvers: Solvers,
    keep: Keep,
    iso_mme: bool,
    progress: &dyn Fn(f64),
) -> Result<(RunSummary, Results, Vec<Vec<Sample>>), Error> {
    let keep = if iso_mme { Keep::Histories } else { keep };
    let Simulated {
        results,
        csvs,
        panel_csvs,
        histories,
        heads,
        traces,
    } = simulate_reporting(scenario, solvers, Some(folder), keep, progress)?;
    let summary = RunSummary::new(
        scenario,
        source,
        results
            .analytic
            .clone()
            .map(|r| SolverSummary::analytic(scenario, r)),
        results
            .engine
            .clone()
            .map(|r| SolverSummary::engine(scenario, r)),
        results.comparison.clone(),
    );
    // Everything is computed before anything is renamed into place.
    let json = summary.to_json();
    let poses_svg = poses_figure(scenario, solvers, &results, &traces)?;
    let comparison_csv = results
        .comparison
        .as_ref()
        .map(|c| crate::report::comparison::to_csv(&c.channels))
        .transpose()
        .map_err(|e| OutputError::new(&folder.join(COMPARISON_FILE), e))?;
    for csv in csvs {
        csv.finish()?;
    }
    for csv in panel_csvs {
        csv.finish()?;
    }
    if let Some(text) = comparison_csv {
        crate::io::write_atomic(&folder.join(COMPARISON_FILE), text.as_bytes())?;
    }
    crate::io::write_atomic(&folder.join(POSES_FILE), poses_svg.as_bytes())?;
    crate::io::write_atomic(&folder.join(SUMMARY_FILE), json.as_bytes())?;
    if iso_mme {
        for ((kind, history), head) in solvers.kinds().iter().zip(&histories).zip(&heads) {
            let info = crate::report::iso_mme::RunInfo {
                scenario: &scenario.name,
                source: &source.display().to_string(),
                solver: kind.name(),
                output_interval_s: scenario.simulation.output_interval_s,
            };
            let test = crate::report::iso_mme::run_dataset(&info, history, head);
            crate::io::iso_mme::write_dataset(
                &folder.join(ISO_MME_FOLDER).join(kind.name()),
                &test,
            )?;
        }
    }
    Ok((summary, results, histories))
}

/// Fig. 3: the analytic poses up to the analytic contact (or the engine's,
/// when only the engine ran), else to the end of the run: the run's own
/// states (`traces`, per solver in `solvers`' order), never a second run.
fn poses_figure(
    scenario: &Scenario,
    solvers: Solvers,
    results: &Results,
    traces: &[StateTrace],
) -> Result<String, Error> {
    let model = Model::from_scenario(scenario);
    let contact = [&results.analytic, &results.engine]
        .into_iter()
        .flatten()
        .find_map(|r| r.contact.as_ref());
    // drawn by the analytic solver when it ran, else by the engine: a run
    // of one solver never depends on the other
    let kind = if results.analytic.is_some() {
        SolverKind::Analytic
    } else {
        SolverKind::Engine
    };
    let t_last = match contact {
        Some(c) => c.t_s,
        None => [&results.analytic, &results.engine]
            .into_iter()
            .flatten()
            .map(|r| r.figures.t_end_s)
            .fold(0.0, f64::max),
    };
    let title = match contact {
        Some(c) => format!(
            "{}: poses up to contact with {} at {:.2} ms ({} solver)",
            scenario.name,
            c.panel,
            c.t_s * 1e3,
            kind.name()
        ),
        None => format!(
            "{}: poses up to {:.1} ms, {} ({} solver)",
            scenario.name,
            t_last * 1e3,
            if scenario.panels.is_empty() {
                "no panels"
            } else {
                "no contact"
            },
            kind.name()
        ),
    };
    let trace = solvers
        .kinds()
        .iter()
        .position(|k| *k == kind)
        .and_then(|i| traces.get(i))
        .expect("the drawing solver ran and was traced");
    let poses = crate::report::poses::poses_to_contact(trace, t_last, contact);
    crate::report::poses::svg(&model, &poses, &title).map_err(|e| {
        Error::Output(OutputError::new(
            &std::path::PathBuf::from(POSES_FILE),
            std::io::Error::other(e),
        ))
    })
}

/// Replaces `folder` as a whole by what `work` writes into the (empty,
/// temporary) folder it is given; a failure leaves the old folder as it was
/// and no trace of the new one. Refused while another process writes the
/// same folder, and when the folder is not `owner`'s to replace. See
/// [`crate::io::replace_folder`].
pub fn in_folder<T>(
    folder: &Path,
    owner: &crate::io::Owner<'_>,
    work: impl FnOnce(&Path) -> Result<T, Error>,
) -> Result<T, Error> {
    crate::io::replace_folder(folder, owner, OnError::KeepOld, work)
}

/// `occupant run`: runs `scenario` (the built-in paper scenario when
/// `None`) with `solvers` into `out/<name>/`, prints the key figures, the
/// comparison and (both solvers) the verdict `check` would give, for
/// information only: a run that wrote its folder passes.
pub fn execute(
    scenario: Option<&Path>,
    out: &Path,
    solvers: Solvers,
    iso_mme: bool,
) -> Result<crate::compare::outcome::Status, Error> {
    let (scenario, source) = super::load(scenario)?;
    let bar = super::progress::RunProgress::start();
    let outcome = run_scenario(&scenario, &source, out, solvers, iso_mme, &|done| {
        bar.update(done)
    })?;
    bar.finish();
    for warning in &outcome.summary.warnings {
        eprintln!("warning: {warning}");
    }
    print!("{}", table::key_figures(&outcome.summary));
    print!("{}", table::comparison(&outcome.summary));
    if let Some(verdict) = &outcome.verdict {
        print!("{}", table::run_verdict(verdict));
        for note in verdict.notes() {
            eprintln!("note: {note}");
        }
    }
    println!("wrote {}", outcome.folder.display());
    Ok(crate::compare::outcome::Status::Pass)
}
