//! `occupant check`: cases run, compared, judged against their tolerances,
//! and reported for CI (`occupant compare` is in [`super::compare`]).
//!
//! Exit-code contract (see `main.rs`): 0 when every case is within its
//! tolerances, 1 when any is not, 2 when any case errored or the check could
//! not run at all. A case whose run fails (a solver diverging, an output
//! that cannot be written) is reported as errored beside the others; only
//! invalid input (a scenario file, the paths) stops a check before it runs.

use super::Error;
use super::run;
use crate::compare::outcome::{Case, CaseError, JudgedCase, Outcome, Status};
use crate::history::{Channel, Sample};
use crate::io::{Command, Lock, OnError, OutputError, Owner, write_atomic};
use crate::report::{plots, table};
use crate::scenario::Scenario;
use crate::simulate::Keep;
use crate::solver::{SolverResult, Solvers};
use rayon::prelude::*;
use std::num::NonZeroUsize;
use std::path::{Path, PathBuf};

/// The lock a check holds on its output folder while it writes, so that two
/// checks never write one set of reports. (Scenario names cannot hold a
/// dot, so this never names a case's lock.)
pub const CHECK_LOCK: &str = ".check.reports.lock";

pub(crate) fn input_error(path: &Path, message: impl Into<String>) -> Error {
    Error::Input {
        path: path.to_owned(),
        message: message.into(),
    }
}

/// The scenario files named by `paths`: files as given, folders by their
/// `*.toml` files in name order; a file named more than once (by a folder
/// and by itself, or by two spellings of its path) counts once.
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
            // what it is, when it is something (a FIFO, a device, a loop of
            // links): the gate that reads every input says it
            let why = match crate::io::open_regular(path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    format!("cannot read it: {e}")
                }
                _ => "no such file or folder".to_owned(),
            };
            return Err(input_error(path, why));
        }
    }
    // One file named twice (a folder and a file in it, `./a.toml` and
    // `a.toml`, a link) is one case, kept where it first appears.
    let mut seen = std::collections::HashSet::new();
    let mut unique = Vec::with_capacity(files.len());
    for file in files {
        let key = std::fs::canonicalize(&file)
            .map_err(|e| input_error(&file, format!("cannot resolve the path: {e}")))?;
        if seen.insert(key) {
            unique.push(file);
        }
    }
    Ok(unique)
}

/// The number of worker threads `check` uses by default: one per core.
pub fn default_jobs() -> NonZeroUsize {
    std::thread::available_parallelism().unwrap_or(NonZeroUsize::MIN)
}

/// Runs every scenario with both solvers, `jobs` at a time, judges each
/// against its `[tolerance]`, and writes each case's outputs and figures
/// under `out_dir/<name>/` and the reports in `out_dir`. `progress` is
/// called once per finished scenario (from the worker threads).
///
/// Every file is read and validated before anything runs; an invalid one is
/// an error and nothing is written. After that, a case that fails to run is
/// an errored case in the reports, not an error of the check. The reports
/// of an earlier check are removed before the cases run and the new ones
/// written as a set at the end, so no report in `out_dir` ever speaks for
/// a check that did not make it. The outputs are the same bytes for any
/// `jobs`: cases are reported in the order given, never by completion.
pub fn check(
    paths: &[PathBuf],
    out_dir: &Path,
    jobs: NonZeroUsize,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Outcome, Error> {
    check_exporting(paths, out_dir, jobs, false, progress)
}

/// [`check`], with an ISO-MME dataset per case and solver when `iso_mme`
/// (`occupant check --iso-mme`: `<name>/iso-mme/<solver>/`, see
/// [`crate::report::iso_mme`]).
pub fn check_exporting(
    paths: &[PathBuf],
    out_dir: &Path,
    jobs: NonZeroUsize,
    iso_mme: bool,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Outcome, Error> {
    let files = scenario_files(paths)?;
    // Every file is read, validated and held against the solvers' limits
    // before anything runs.
    // Every bad file is named, not only the first.
    let mut scenarios: Vec<(Scenario, PathBuf)> = Vec::with_capacity(files.len());
    let mut invalid: Vec<Error> = Vec::new();
    for f in files {
        // the scenario's own run plan, as `occupant run` resolves it
        let loaded = Scenario::load(&f).and_then(|s| {
            let model = crate::model::Model::from_scenario(&s);
            crate::solver::limits::check(&s, &model, Solvers::Both.kinds())?;
            if iso_mme {
                crate::report::iso_mme::check_export_size(&s)?;
            }
            Ok(s)
        });
        match loaded {
            Ok(s) => scenarios.push((s, f)),
            Err(e) => invalid.push(e.into()),
        }
    }
    match invalid.len() {
        0 => {}
        1 => return Err(invalid.remove(0)),
        _ => return Err(Error::Several(invalid)),
    }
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
    // The folder must be new, empty or an earlier check's, and hold no input.
    let inputs: Vec<&Path> = paths
        .iter()
        .map(PathBuf::as_path)
        .chain(scenarios.iter().map(|(_, f)| f.as_path()))
        .collect();
    crate::io::prepare_folder(out_dir, &Owner::new(Command::Check, &inputs))?;
    let _lock = Lock::acquire(&out_dir.join(CHECK_LOCK), out_dir)?;
    crate::io::remove_stale_temporaries(out_dir, None);
    crate::report::check::remove_reports(out_dir)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.get())
        .thread_name(|i| format!("check-{i}"))
        .build()
        .map_err(|e| Error::Threads {
            jobs: jobs.get(),
            message: e.to_string(),
        })?;
    let cases = pool.install(|| {
        scenarios
            .par_iter()
            .map(|(scenario, file)| {
                let case = check_case(scenario, file, out_dir, iso_mme);
                progress(&scenario.name);
                case
            })
            .collect::<Vec<_>>()
    });
    let report = Outcome {
        title: crate::compare::outcome::CHECK_TITLE,
        cases,
    };
    crate::report::check::write_check_reports(&report, out_dir)?;
    Ok(report)
}

/// One case, never an error: a run that fails is an errored case (its old
/// folder removed, so nothing of an earlier check stands beside this
/// check's report). A panic is caught and reported the same way.
fn check_case(scenario: &Scenario, source: &Path, out_dir: &Path, iso_mme: bool) -> Case {
    let errored = |e: &dyn std::error::Error| {
        Case::Errored(CaseError::new(
            &scenario.name,
            &source.display().to_string(),
            e,
        ))
    };
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        judge_scenario(scenario, source, out_dir, OnError::RemoveOld, iso_mme)
    }));
    match run {
        Ok(Ok(judged)) => Case::Judged(judged),
        Ok(Err(e)) => errored(&e),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown cause".to_owned());
            errored(&*Box::<dyn std::error::Error>::from(format!(
                "panicked: {what}"
            )))
        }
    }
}

/// One scenario: run, write, rate, judge, plot, into `out_dir/<name>/`
/// (replaced as a whole; a failure leaves the old folder as it was). Returns
/// the verdict and the figures written.
pub fn check_scenario(
    scenario: &Scenario,
    source: &Path,
    out_dir: &Path,
) -> Result<JudgedCase, Error> {
    judge_scenario(scenario, source, out_dir, OnError::KeepOld, false)
}

fn judge_scenario(
    scenario: &Scenario,
    source: &Path,
    out_dir: &Path,
    on_error: OnError,
    iso_mme: bool,
) -> Result<JudgedCase, Error> {
    let folder = out_dir.join(&scenario.name);
    // the scenario and what it read (a pulse table inside the folder
    // would be deleted with it)
    let inputs: Vec<&Path> = std::iter::once(source)
        .chain(scenario.read_files.iter().map(PathBuf::as_path))
        .collect();
    let owner = Owner::new(Command::Check, &inputs);
    crate::io::replace_folder(&folder, &owner, on_error, |folder| {
        let (_, results, histories) = run::write_run(
            scenario,
            source,
            folder,
            Solvers::Both,
            Keep::Histories,
            iso_mme,
            &|_| {},
        )?;
        let (analytic, engine) = (&histories[0], &histories[1]);
        let verdict = crate::simulate::judge(scenario, source, &results, analytic, engine)?;
        let contact_of = |r: &Option<SolverResult>| r.as_ref().and_then(|r| r.contact.clone());
        let ca = contact_of(&results.analytic);
        // The figures in reading order: the paper's, the poses (written by
        // `write_run`), the differences, the head's acceleration.
        let mut figures =
            write_paper_figures(folder, analytic, engine, ca.as_ref().map(|c| c.t_s))?;
        figures.insert(plots::PAPER_FIGURES.len(), run::POSES_FILE.to_owned());
        // the occupant moving, both solvers, for report.html (after the
        // poses it animates)
        let ce = contact_of(&results.engine);
        let animation = crate::report::animation::Animation::new(
            &crate::model::Model::from_scenario(scenario),
            analytic,
            engine,
            (ca.as_ref(), ce.as_ref()),
        );
        write_atomic(
            &folder.join(crate::report::animation::ANIMATION_FILE),
            animation.to_json().as_bytes(),
        )?;
        figures.insert(
            plots::PAPER_FIGURES.len() + 1,
            crate::report::animation::ANIMATION_FILE.to_owned(),
        );
        let injury_of = |r: &Option<SolverResult>| r.as_ref().and_then(|r| r.injury.clone());
        if let (Some(a), Some(e)) = (injury_of(&results.analytic), injury_of(&results.engine)) {
            write_head_figure(folder, analytic, engine, &a, &e)?;
            figures.push(plots::HEAD_FIGURE.to_owned());
        }
        Ok(JudgedCase { verdict, figures })
    })
}

fn figure_error(folder: &Path, file: &str, message: String) -> Error {
    Error::Output(OutputError::new(
        &folder.join(file),
        std::io::Error::other(message),
    ))
}

/// The paper's figures and one difference plot per channel; returns the
/// files written, in that order.
fn write_paper_figures(
    folder: &Path,
    analytic: &[Sample],
    engine: &[Sample],
    contact_s: Option<f64>,
) -> Result<Vec<String>, Error> {
    let mut written = Vec::new();
    for figure in &plots::PAPER_FIGURES {
        let svg = plots::paper_figure(figure, analytic, engine, contact_s)
            .map_err(|e| figure_error(folder, figure.file, e))?;
        write_atomic(&folder.join(figure.file), svg.as_bytes())?;
        written.push(figure.file.to_owned());
    }
    for channel in Channel::ALL {
        let file = plots::difference_file(channel);
        let svg = plots::difference_figure(channel, analytic, engine, contact_s)
            .map_err(|e| figure_error(folder, &file, e))?;
        write_atomic(&folder.join(&file), svg.as_bytes())?;
        written.push(file);
    }
    Ok(written)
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

/// `occupant check`: checks the scenarios named by `paths` into `out`,
/// `jobs` at a time (default: one per core), prints each errored case and
/// the counts, appends the step summary; the status is the worst case's.
pub fn execute(
    paths: &[PathBuf],
    out: &Path,
    jobs: Option<NonZeroUsize>,
    iso_mme: bool,
) -> Result<Status, Error> {
    let files = scenario_files(paths)?;
    let bar = super::progress::scenarios_bar(files.len() as u64);
    let jobs = jobs.unwrap_or_else(default_jobs);
    let outcome = check_exporting(paths, out, jobs, iso_mme, &|name| {
        bar.set_message(name.to_owned());
        bar.inc(1);
    })?;
    bar.finish_and_clear();
    for case in &outcome.cases {
        if let Case::Errored(e) = case {
            eprintln!("error: {} ({}): {}", e.name, e.source, e.message);
        }
    }
    super::append_step_summary(&outcome);
    println!(
        "wrote {}",
        out.join(crate::report::check::MARKDOWN_FILE).display()
    );
    // the closing line counts the cases
    print!("{}", table::check_report(&outcome));
    Ok(outcome.status())
}
