//! The command line, clap only: what the user typed. Validation of the
//! scenario itself happens in the library.

use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Unbelted car occupant in a frontal impact: the planar three-body model of
/// "Study of the occupant's kinematics during the frontal impact", solved by
/// RK4 on its Lagrange equations.
///
/// Exit status: 0 success, 2 error (bad input, failed run, unwritable output).
#[derive(Debug, Parser)]
#[command(name = "occupant", version, about, long_about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one scenario with the analytic solver and the Rapier cross-check,
    /// and write their time histories, comparison and summary.
    ///
    /// Writes into DIR/<name>/: analytic.csv and engine.csv (one row per output
    /// time: t_s and every channel, SI units in the column names, the same
    /// times in both), comparison.csv (one row per channel: max, relative and
    /// RMS difference, peaks in each solver) and summary.json; prints the key
    /// figures side by side and the comparison. Files are renamed into place
    /// only when the whole run succeeded; outputs of a solver not run this time
    /// are removed.
    Run {
        /// Scenario file (TOML; keys in scenarios/README.md). Without it, the
        /// built-in paper scenario (scenarios/paper.toml) runs.
        scenario: Option<PathBuf>,
        /// Output directory; the run writes into DIR/<scenario name>/.
        #[arg(long, value_name = "DIR", default_value = "out")]
        out: PathBuf,
        /// Which solvers to run; `both` also compares them.
        #[arg(long, value_enum, default_value_t = SolverChoice::Both)]
        solver: SolverChoice,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SolverChoice {
    /// RK4 on the paper's equations of motion
    Analytic,
    /// Rapier multibody (rigid bodies, prismatic and revolute joints with springs)
    Engine,
    /// both, side by side, with the comparison
    Both,
}
