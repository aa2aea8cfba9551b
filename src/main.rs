//! Thin `main`: parse the command line, call the library, map the outcome to
//! an exit status (0 ok, 2 error). Errors are printed once, to stderr.

mod cli;

use clap::Parser;
use cli::{Cli, Command, SolverChoice};
use occupant::report::table;
use occupant::run::{self, Error, Selection};
use occupant::scenario::{BUILT_IN_NAME, Scenario};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match execute(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", chain(&e));
            ExitCode::from(2)
        }
    }
}

fn execute(command: Command) -> Result<(), Error> {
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
            Ok(())
        }
    }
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
