//! Thin `main`: parse the command line, call the library, map the outcome to
//! an exit status (0 ok, 1 out of tolerance, 2 error). Errors are printed
//! once, to stderr.

mod cli;

use clap::Parser;
use cli::{Cli, Command, SolverChoice, UnitChoice};
use occupant::injury::tools::AccelUnit;
use occupant::report::table;
use occupant::run::{self, Error, Selection};
use occupant::scenario::{BUILT_IN_NAME, Scenario};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match execute(cli.command) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {}", chain(&e));
            ExitCode::from(2)
        }
    }
}

/// Runs a command; `Ok(false)` when a check or comparison is out of
/// tolerance.
fn execute(command: Command) -> Result<bool, Error> {
    match command {
        Command::Run {
            scenario,
            out,
            solver,
        } => {
            let (scenario, source) = load(scenario)?;
            let selection = match solver {
                SolverChoice::Analytic => Selection::Analytic,
                SolverChoice::Engine => Selection::Engine,
                SolverChoice::Both => Selection::Both,
            };
            let outcome = run::run_scenario(&scenario, &source, &out, selection)?;
            print!("{}", table::key_figures(&outcome.summary));
            print!("{}", table::comparison(&outcome.summary));
            println!("wrote {}", outcome.folder.display());
            Ok(true)
        }
        Command::Check { paths, out } => {
            let files = occupant::check::scenario_files(&paths)?;
            let bar = progress_bar(files.len() as u64);
            let outcome = occupant::check::check(&paths, &out, &|name| {
                bar.set_message(name.to_owned());
                bar.inc(1);
            })?;
            bar.finish_and_clear();
            print!("{}", table::check(&outcome));
            println!(
                "wrote {}",
                out.join(occupant::report::check::MARKDOWN_FILE).display()
            );
            Ok(outcome.pass())
        }
        Command::Compare {
            reference,
            candidate,
            channels,
            out,
            max_abs,
            max_rel_to_peak,
            iso18571_min,
        } => {
            let criteria = occupant::scenario::Tolerances {
                max_abs,
                max_rel_to_peak,
                iso18571_min,
                ..Default::default()
            };
            let outcome =
                occupant::check::compare_files(&reference, &candidate, &channels, &criteria, &out)?;
            print!("{}", table::check(&outcome));
            println!(
                "wrote {}",
                out.join(occupant::report::check::MARKDOWN_FILE).display()
            );
            Ok(outcome.pass())
        }
        Command::Hic {
            file,
            channel,
            unit,
            cfc,
            json,
        } => {
            let unit = match unit {
                UnitChoice::G => AccelUnit::G,
                UnitChoice::MPerS2 => AccelUnit::MPerS2,
            };
            let figures = occupant::injury::tools::hic_of_csv(&file, &channel, unit, cfc.0)?;
            if json {
                println!(
                    "{}",
                    serde_json::to_string(&figures).expect("figures serialize")
                );
            } else {
                print!("{}", table::head_figures(&figures));
            }
            Ok(true)
        }
        Command::Filter {
            file,
            cfc,
            channels,
            output,
        } => {
            occupant::injury::tools::filter_csv(&file, cfc, &channels, &output)?;
            println!("wrote {}", output.display());
            Ok(true)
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
            Ok(outcome.all_ok())
        }
        Command::Merge { parts, out } => {
            let outcome = occupant::sweep::merge::merge(&parts, &out)?;
            print!(
                "{}",
                occupant::sweep::report::printed(&outcome.summary, &outcome.folder, &[])
            );
            Ok(outcome.all_ok())
        }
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

/// The error and its causes on one line.
fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !s.contains(&text) {
            s.push_str(": ");
            s.push_str(&text);
        }
        cause = c.source();
    }
    s
}
