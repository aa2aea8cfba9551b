//! The command line, clap only: what the user typed. Validation of the
//! scenario itself happens in the library.

use clap::{Parser, Subcommand};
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
    /// Run one scenario and write its time histories and summary.
    ///
    /// Writes DIR/<name>/analytic.csv (one row per output time: t_s and every
    /// channel, SI units in the column names) and DIR/<name>/summary.json, and
    /// prints the key figures. Files are renamed into place only when complete.
    Run {
        /// Scenario file (TOML; keys in scenarios/README.md). Without it, the
        /// built-in paper scenario (scenarios/paper.toml) runs.
        scenario: Option<PathBuf>,
        /// Output directory; the run writes into DIR/<scenario name>/.
        #[arg(long, value_name = "DIR", default_value = "out")]
        out: PathBuf,
    },
}
