//! Thin `main`: parse the command line, call the library, map the outcome to
//! an exit status (0 ok, 1 out of tolerance, 2 error: an error of the
//! command, or for `check` any case that errored). Errors are printed once,
//! to stderr.

mod cli;

use clap::Parser;
use cli::{Cli, Command, SolverChoice, UnitChoice};
use occupant::injury::tools::AccelUnit;
use occupant::report::table;
use occupant::results::{CaseOutcome, Status};
use occupant::run::{self, Error, Selection};
use occupant::scenario::{BUILT_IN_NAME, Scenario};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match execute(cli.command) {
        Ok(Status::Pass) => ExitCode::SUCCESS,
        Ok(Status::Fail) => ExitCode::from(1),
        Ok(Status::Error) => ExitCode::from(2),
        Err(e) => {
            eprintln!("error: {}", chain(e.as_ref()));
            ExitCode::from(2)
        }
    }
}

/// Runs a command; `Ok(Status::Fail)` when a check or comparison is out of
/// tolerance, `Ok(Status::Error)` when a case of a check errored (the check
/// itself ran and reported it). Each stage's typed error comes back as it
/// is.
fn execute(command: Command) -> Result<Status, Box<dyn std::error::Error>> {
    match command {
        Command::Run {
            scenario,
            out,
            solver,
            iso_mme,
        } => {
            let (scenario, source) = load(scenario)?;
            let selection = match solver {
                SolverChoice::Analytic => Selection::Analytic,
                SolverChoice::Engine => Selection::Engine,
                SolverChoice::Both => Selection::Both,
            };
            let bar = run_progress_bar();
            let outcome =
                run::run_scenario(&scenario, &source, &out, selection, iso_mme, &|done| {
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
            Ok(Status::Pass)
        }
        Command::Check {
            paths,
            out,
            jobs,
            iso_mme,
        } => {
            let files = occupant::check::scenario_files(&paths)?;
            let bar = progress_bar(files.len() as u64);
            let jobs = jobs.unwrap_or_else(occupant::check::default_jobs);
            let report = occupant::check::check_exporting(&paths, &out, jobs, iso_mme, &|name| {
                bar.set_message(name.to_owned());
                bar.inc(1);
            })?;
            bar.finish_and_clear();
            for case in &report.cases {
                if let CaseOutcome::Errored(e) = case {
                    eprintln!("error: {} ({}): {}", e.name, e.source, e.message);
                }
            }
            append_step_summary(&report);
            println!(
                "wrote {}",
                out.join(occupant::report::check::MARKDOWN_FILE).display()
            );
            // the closing line counts the cases
            print!("{}", table::check_report(&report));
            Ok(report.status())
        }
        Command::Compare {
            reference,
            candidate,
            channels,
            time,
            out,
            max_abs,
            max_rel_to_peak,
            iso18571_min,
            allow_partial,
        } => {
            // the flags alone: no default absolute bound for another file's
            // channels
            let criteria = occupant::scenario::Tolerances {
                max_abs: Vec::new(),
                max_rel_to_peak,
                iso18571_min,
                allow_partial,
                ..Default::default()
            };
            let report = occupant::compare_csv::compare_files(
                &reference,
                &candidate,
                &time.csv_time(),
                &channels,
                &max_abs,
                &criteria,
                &out,
            )?;
            for note in report
                .cases
                .iter()
                .filter_map(CaseOutcome::verdict)
                .flat_map(|c| c.notes())
            {
                eprintln!("note: {note}");
            }
            append_step_summary(&report);
            println!(
                "wrote {}",
                out.join(occupant::report::check::MARKDOWN_FILE).display()
            );
            print!("{}", table::check_report(&report));
            Ok(report.status())
        }
        Command::Hic {
            file,
            channels,
            unit,
            time,
            cfc,
            json,
        } => {
            use occupant::injury::tools::HicFilter;
            let unit = unit.map(|u| match u {
                UnitChoice::G => AccelUnit::G,
                UnitChoice::MPerS2 => AccelUnit::MPerS2,
            });
            let choice = match cfc {
                None => HicFilter::Auto,
                Some(cli::CfcOrNone(None)) => HicFilter::Off,
                Some(cli::CfcOrNone(Some(c))) => HicFilter::Apply(c),
            };
            let report =
                occupant::injury::tools::hic_of(&file, &time.csv_time(), &channels, unit, choice)?;
            for warning in &report.warnings {
                eprintln!("warning: {warning}");
            }
            if json {
                println!(
                    "{}",
                    serde_json::to_string(&report.json()).expect("figures serialize")
                );
            } else {
                print!("{}", table::head_figures(&report.figures));
                print!("{}", report.explanation());
            }
            Ok(Status::Pass)
        }
        Command::Filter {
            file,
            time,
            cfc,
            channels,
            output,
        } => {
            if output == Path::new("-") {
                if occupant::io::iso_mme::is_dataset(&file) {
                    return Err(occupant::injury::tools::ToolError::DatasetToStdout { file }.into());
                }
                filter_to_stdout(&file, &time.csv_time(), cfc, &channels)?;
            } else {
                let left_out = occupant::injury::tools::filter_csv(
                    &file,
                    &time.csv_time(),
                    cfc,
                    &channels,
                    &output,
                )?;
                println!("wrote {}", output.display());
                if !left_out.is_empty() {
                    let names: Vec<String> =
                        left_out.iter().map(|p| p.display().to_string()).collect();
                    eprintln!(
                        "note: not copied, as not part of the dataset (its .mme, its channel list and the channels listed): {}",
                        names.join(", ")
                    );
                }
            }
            Ok(Status::Pass)
        }
        Command::Sweep {
            sweep,
            out,
            jobs,
            shard,
            resume,
        } => {
            let options = occupant::sweep::Options {
                sweep,
                out,
                jobs: jobs.map(|j| j as usize),
                shard: shard.unwrap_or(occupant::sweep::Shard::WHOLE),
                resume,
            };
            let bar = runs_bar();
            let outcome = occupant::sweep::sweep(&options, &|p| {
                bar.set_length(p.total);
                bar.set_position(p.done);
            })?;
            bar.finish_and_clear();
            print!(
                "{}",
                occupant::sweep::report::printed(
                    &outcome.summary,
                    &outcome.folder,
                    &outcome.first_errors
                )
            );
            Ok(Status::from_pass(outcome.all_ok()))
        }
        Command::Merge { parts, out } => {
            let outcome = occupant::sweep::merge::merge(&parts, &out)?;
            print!(
                "{}",
                occupant::sweep::report::printed(&outcome.summary, &outcome.folder, &[])
            );
            Ok(Status::from_pass(outcome.all_ok()))
        }
    }
}

/// The progress of one `run` on stderr: shown only when stderr is a
/// terminal, `CI` is unset, and the run has taken more than a second.
struct RunProgress {
    bar: indicatif::ProgressBar,
    start: std::time::Instant,
    shown: std::cell::Cell<bool>,
    allowed: bool,
}

fn run_progress_bar() -> RunProgress {
    use std::io::IsTerminal;
    let bar = indicatif::ProgressBar::hidden();
    bar.set_length(1000);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:30} {percent:>3}% of the run, {elapsed} elapsed, about {eta} left",
    ) {
        bar.set_style(style);
    }
    RunProgress {
        bar,
        start: std::time::Instant::now(),
        shown: std::cell::Cell::new(false),
        allowed: std::io::stderr().is_terminal() && std::env::var_os("CI").is_none(),
    }
}

impl RunProgress {
    fn update(&self, done: f64) {
        if self.allowed && !self.shown.get() && self.start.elapsed().as_secs_f64() > 1.0 {
            self.bar
                .set_draw_target(indicatif::ProgressDrawTarget::stderr());
            self.shown.set(true);
        }
        self.bar.set_position((done * 1000.0) as u64);
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// A progress bar on stderr, hidden when stderr is not a terminal or `CI`
/// is set.
fn progress_bar(len: u64) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() || std::env::var_os("CI").is_some() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} scenarios, last: {msg}")
    {
        bar.set_style(style);
    }
    bar
}

/// `filter -o -`: the filtered CSV on stdout, and nothing else there. The
/// library writes files only, so the CSV is written into a private
/// temporary folder first (removed afterwards), then copied out whole: an
/// error still prints nothing to stdout.
fn filter_to_stdout(
    file: &Path,
    time: &occupant::io::CsvTime,
    cfc: occupant::injury::cfc::Cfc,
    channels: &[String],
) -> Result<(), Box<dyn std::error::Error>> {
    use std::io::Write as _;
    let dir = private_temporary_folder()?;
    let staged = dir.join("filtered.csv");
    let result = occupant::injury::tools::filter_csv(file, time, cfc, channels, &staged)
        .map_err(Box::<dyn std::error::Error>::from)
        .and_then(|_| Ok(std::fs::read(&staged)?));
    let _ = std::fs::remove_dir_all(&dir);
    let bytes = result?;
    let mut stdout = std::io::stdout().lock();
    stdout.write_all(&bytes)?;
    stdout.flush()?;
    Ok(())
}

/// A new folder of this process under the system's temporary folder,
/// created exclusively (never one that already exists, nor a link someone
/// else left under the name: `mkdir` refuses both), readable by its owner
/// only.
fn private_temporary_folder() -> std::io::Result<PathBuf> {
    let base = std::env::temp_dir();
    let pid = std::process::id();
    for n in 0..100 {
        let dir = base.join(format!(".occupant-filter.{pid}.{n}.tmp"));
        let mut builder = std::fs::DirBuilder::new();
        #[cfg(unix)]
        std::os::unix::fs::DirBuilderExt::mode(&mut builder, 0o700);
        match builder.create(&dir) {
            Ok(()) => return Ok(dir),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    Err(std::io::Error::other(format!(
        "{}: no new private folder could be made for `filter -o -`",
        base.display()
    )))
}

/// The sweep's progress bar on stderr, with the rate and the time left;
/// hidden when stderr is not a terminal or `CI` is set.
fn runs_bar() -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() || std::env::var_os("CI").is_some() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(0);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} runs, {per_sec}, ETA {eta}")
    {
        bar.set_style(style);
    }
    bar
}

fn load(path: Option<PathBuf>) -> Result<(Scenario, PathBuf), Error> {
    Ok(match path {
        Some(p) => (Scenario::load(&p)?, p),
        None => (Scenario::built_in(), Path::new(BUILT_IN_NAME).to_owned()),
    })
}

/// Appends the step summary when `$GITHUB_STEP_SUMMARY` is set: a courtesy
/// to GitHub, so failing to write it warns and never hides the verdict.
fn append_step_summary(report: &occupant::results::CheckReport) {
    if let Some(path) = occupant::report::check::step_summary_path()
        && let Err(e) = occupant::report::check::append_step_summary(&path, report)
    {
        eprintln!(
            "warning: $GITHUB_STEP_SUMMARY: {}; the reports and the verdict stand",
            chain(&e)
        );
    }
}

/// The error and its causes on one line.
fn chain(e: &dyn std::error::Error) -> String {
    occupant::results::error_chain(e)
}
