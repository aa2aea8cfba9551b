//! Thin `main`: parse the command line, hand the command to the library
//! ([`occupant::cli::execute`], one function of `occupant::commands` per
//! command), map the outcome to an exit status (0 ok, 1 out of tolerance,
//! 2 error: an error of the command, or for `check` any case that errored).
//! Errors are printed once, to stderr.

use clap::Parser;
use occupant::cli::Cli;
use occupant::compare::outcome::Status;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match occupant::cli::execute(cli.command) {
        Ok(Status::Pass) => ExitCode::SUCCESS,
        Ok(Status::Fail) => ExitCode::from(1),
        Ok(Status::Error) => ExitCode::from(2),
        Err(e) => {
            eprintln!("error: {}", occupant::error::error_chain(e.as_ref()));
            ExitCode::from(2)
        }
    }
}
