//! The command line, clap only: what the user typed, and [`execute`], which
//! hands each command to its function in [`crate::commands`]. Validation of
//! the scenario itself happens in the domain.

// The doc comments below are clap's `--help` text, written for the
// terminal (`[tolerance]`, `DIR/<name>/`), not for rustdoc.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]

use crate::compare::outcome::Status;
use crate::solver::Solvers;
use clap::builder::TypedValueParser as _;
use clap::{Parser, Subcommand, ValueEnum};
use std::num::NonZeroUsize;
use std::path::PathBuf;

/// Unbelted car occupant in a frontal impact: the planar three-body model of
/// "Study of the occupant's kinematics during the frontal impact", solved on
/// its Lagrange equations by RK4 or DOP853 and cross-checked in the Rapier
/// physics engine; with HIC, SAE J211 filtering and ISO/TS 18571 comparison
/// of CSVs and ISO-MME datasets.
///
/// Exit status: 0 success (for `check` and `compare`: every case within its
/// tolerances), 1 some case out of tolerance (`check`, `compare`), 2 error
/// (bad input, failed run, unwritable output, a folder another process is
/// writing, an output folder occupant did not write or another command
/// wrote; for `check`: any case that errored).
#[derive(Debug, Parser)]
#[command(name = "occupant", version, about, long_about)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands, as typed.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one scenario with the analytic solver and the Rapier cross-check,
    /// and write their time histories, comparison and summary.
    ///
    /// Writes into DIR/<name>/: analytic.csv and engine.csv (one row per output
    /// time: t_s and every channel, SI units in the column names, the same
    /// times in both), comparison.csv (one row per channel: max, relative and
    /// RMS difference, peaks in each solver) and summary.json; prints the key
    /// figures side by side and the comparison. The folder is built whole
    /// under a temporary name and swapped into place when the run succeeded,
    /// so it holds this run's files and nothing else, and a failed run leaves
    /// the old one as it was. A second process writing the same folder is
    /// refused (lock DIR/.<name>.lock). With both solvers it also prints
    /// the verdict `check` would give (the worst channel against the
    /// scenario's [tolerance]), for information: it does not change the
    /// exit status.
    ///
    /// Exit status: 0 success (whatever the verdict), 2 error (bad scenario,
    /// failed run, unwritable output, a folder another process is writing).
    Run {
        /// Scenario file (TOML; keys in docs/reference/scenario-keys.md). Without it, the
        /// built-in paper scenario (scenarios/paper.toml) runs.
        scenario: Option<PathBuf>,
        /// Output directory; the run writes into DIR/<scenario name>/ (a
        /// folder `run` wrote before, or new or empty: see
        /// docs/explanation/output-folders.md).
        #[arg(long, value_name = "DIR", default_value = "out")]
        out: PathBuf,
        /// Which solvers to run; `both` also compares them.
        #[arg(long, value_enum, default_value_t = Solvers::Both)]
        solver: Solvers,
        /// Also write an ISO-MME 1.6 dataset per solver in
        /// DIR/<name>/iso-mme/<solver>/ (<name>.mme, Channel/<name>.chn,
        /// Channel/<name>.001, …; channel codes in docs/reference/channels.md).
        #[arg(long)]
        iso_mme: bool,
    },

    /// Run scenarios with both solvers, judge the engine against the analytic
    /// solver by each scenario's [tolerance] table, and write CI reports.
    ///
    /// Writes DIR/report.md (also appended to $GITHUB_STEP_SUMMARY when set),
    /// DIR/report.html (self-contained), DIR/junit.xml and DIR/summary.json,
    /// and per scenario DIR/<name>/: what `run` writes, the paper's figures
    /// (fig4_x1.svg, fig4_v1.svg, fig4_a1.svg, fig5_theta.svg, fig5_omega.svg,
    /// fig5_eps.svg, fig6_v_cg3_rel.svg), a diff_<channel>.svg per channel,
    /// animation.json (both solvers' poses over time, played in report.html)
    /// and under a [contact] law head_acceleration.svg. A file named twice
    /// (by its folder and by itself) is checked once.
    /// Scenarios run in parallel. A scenario whose run fails is reported as
    /// errored beside the others. Exit 0 when all pass, 1 when any fails (and
    /// none errored), 2 when any errored or the check could not run (an
    /// invalid scenario file stops it before anything runs).
    Check {
        /// Scenario files, or folders of *.toml files.
        #[arg(value_name = "PATHS", default_value = "scenarios")]
        paths: Vec<PathBuf>,
        /// Output directory: new, empty, or one `check` wrote before.
        #[arg(long, value_name = "DIR", default_value = "out/check")]
        out: PathBuf,
        /// Scenarios run at a time; default: one per core. The outputs are
        /// the same bytes for any N.
        #[arg(long, value_name = "N", value_parser = parse_jobs)]
        jobs: Option<NonZeroUsize>,
        /// Also write an ISO-MME 1.6 dataset per case and solver in
        /// DIR/<name>/iso-mme/<solver>/, as `run --iso-mme` does.
        #[arg(long)]
        iso_mme: bool,
    },
    /// Compare two time histories, each a CSV with a t_s column or an
    /// ISO-MME dataset (a test against the model, two codes, two versions):
    /// per channel the differences and the ISO/TS 18571 rating, the
    /// candidate resampled linearly onto the reference's times, in the
    /// reference channel's unit as its file states it.
    ///
    /// The candidate must cover the reference's span to within one reference
    /// sample interval at each end, or the comparison fails (--allow-partial
    /// makes it a note); the span compared is in the reports. A channel zero
    /// throughout the reference can only be judged by --max-abs. The energy
    /// channel (energy_j) is not rated, as in `check`. Everything is checked
    /// before anything is written. Writes DIR/report.md, DIR/report.html,
    /// DIR/junit.xml, DIR/summary.json and one figure per channel under
    /// DIR/compare/ (earlier figures there are removed), named after the
    /// channel (made safe: other characters than letters, digits, '_', '-'
    /// and '.' give a sanitized name with a tag).
    ///
    /// Files: at most 64 MiB, unique non-empty column names, every row as
    /// long as the header, every value a finite number, t_s strictly
    /// increasing. The ISO/TS 18571 rating resamples to 10 kHz and rates at
    /// most 3 s (30 001 samples).
    ///
    /// Exit status: 0 every channel within tolerance, 1 some channel (or the
    /// span) out of tolerance, 2 error (bad file or flag, unwritable output).
    Compare {
        /// The reference: a CSV, or an ISO-MME dataset (a .mme file or its
        /// folder).
        reference: PathBuf,
        /// The candidate: a CSV, or an ISO-MME dataset.
        candidate: PathBuf,
        /// Channels (column names, or a dataset's channel codes) to compare,
        /// each once; REF_NAME=CAND_NAME compares two differently named
        /// channels (e.g. 11HEAD0000H3ACRA=head_a_g), the candidate
        /// converted into the reference's unit when both are known;
        /// REF_NAME=-CAND_NAME negates the candidate (e.g.
        /// theta3_rad=-11HEAD000000ANY0: our export's J211 sign undone);
        /// default: every channel both files have (a dataset's time
        /// channels, dimension TI, excepted).
        #[arg(long = "channel", value_name = "NAME")]
        channels: Vec<String>,
        #[command(flatten)]
        time: TimeArgs,
        /// Output directory: new, empty, or one `compare` wrote before.
        #[arg(long, value_name = "DIR", default_value = "out/compare")]
        out: PathBuf,
        /// Judge NAME, a compared channel, by its max |difference|: VALUE in
        /// the reference channel's unit as its file states it, or in the
        /// unit written after the number (=2g, =19.6m/s**2), converted
        /// (repeatable, once per channel). No channel has an absolute bound
        /// unless given here.
        #[arg(long = "max-abs", value_name = "NAME=VALUE[UNIT]", value_parser = parse_max_abs)]
        max_abs: Vec<crate::commands::compare::MaxAbs>,
        /// Every other channel: max |difference| / max |reference| at most this.
        #[arg(long, value_name = "X", default_value_t = crate::scenario::DEFAULT_MAX_REL_TO_PEAK, value_parser = parse_positive)]
        max_rel_to_peak: f64,
        /// Least ISO/TS 18571 overall rating of every rated channel, in [0, 1].
        #[arg(long, value_name = "X", default_value_t = crate::scenario::DEFAULT_ISO18571_MIN, value_parser = parse_unit_interval)]
        iso18571_min: f64,
        /// Accept a candidate that covers only part of the reference's span:
        /// the span compared becomes a note instead of a failure.
        #[arg(long)]
        allow_partial: bool,
    },
    /// HIC15 and HIC36 (exact, over every sub-window up to 15 / 36 ms, with
    /// their windows), the cumulative 3 ms acceleration and the peak, of the
    /// head acceleration in a uniformly sampled CSV with a t_s column or an
    /// ISO-MME dataset: one resultant channel, or two or three axes
    /// (--channel X --channel Y [--channel Z]: each axis filtered, then the
    /// resultant, as FMVSS 208 asks).
    ///
    /// A CSV channel's unit: --unit when given; otherwise its name's suffix
    /// (`_g`: g, `_m_per_s2`: m/s²); otherwise g, with a warning. A --unit
    /// that contradicts the suffix, or a dataset channel's unit, is an
    /// error. Filtering (default): a channel already at CFC 1000 (a
    /// dataset's letter A or class 1000) is not filtered again, an
    /// unfiltered one (every CSV column, letter 0 or P) is filtered at CFC
    /// 1000, one at another class is refused (--cfc none forces it, with a
    /// warning); the output says which. Our own CSV's head_a_g (the
    /// resultant of unfiltered axes) is computed from its axes, as `run`
    /// does. HIC is defined on the resultant magnitude: one channel with
    /// negative values is warned about on stderr.
    ///
    /// Files as for `compare` (at most 64 MiB, finite numbers only), sampled
    /// uniformly between 1 kHz and 1 MHz. Values whose HIC overflows a
    /// 64-bit float are an error.
    ///
    /// Exit status: 0 success, 2 error (bad file, channel, unit or rate).
    Hic {
        /// The CSV file, or an ISO-MME dataset (a .mme file or its folder).
        file: PathBuf,
        /// The acceleration channel (a resultant, for the regulations' HIC),
        /// or repeated, two or three axes; in a dataset, channel codes (e.g.
        /// 11HEAD000000ACRA).
        #[arg(long = "channel", value_name = "NAME", required = true)]
        channels: Vec<String>,
        /// The channel's unit; default: the column name's suffix, else g.
        /// With a dataset, whose channel carries its unit, it may only agree.
        #[arg(long, value_enum)]
        unit: Option<UnitChoice>,
        #[command(flatten)]
        time: TimeArgs,
        /// SAE J211 filter applied first to every channel, whatever class it
        /// states (a warning when it states one), or none; default: by the
        /// channel's class, as above.
        #[arg(
            long,
            value_name = "CLASS",
            value_parser = clap::builder::PossibleValuesParser::new(["1000", "600", "180", "60", "none"])
                .map(|s| parse_cfc(&s).expect("one of the possible values"))
        )]
        cfc: Option<CfcOrNone>,
        /// Print one JSON object: hic15, hic15_t1_s, hic15_t2_s, hic36,
        /// hic36_t1_s, hic36_t2_s, a3ms_g, peak_g, channels, computed_from,
        /// filtering (per channel: stated, applied, reason) and note.
        #[arg(long)]
        json: bool,
    },
    /// Apply the SAE J211 / ISO 6487 channel filter (zero-phase 2-pole
    /// Butterworth, forward and backward) to channels of a uniformly sampled
    /// CSV (every other column copied as it is) or of an ISO-MME dataset
    /// (written as a dataset, the folder OUT: the filtered channels
    /// rewritten in their files' own format, every other file byte for
    /// byte).
    ///
    /// Files as for `compare` (at most 64 MiB, finite numbers only; a NaN is
    /// refused, not spread by the filter), sampled uniformly between 1 kHz
    /// and 1 MHz, and fast enough for the class.
    ///
    /// Exit status: 0 success, 2 error (bad file, channel or rate; nothing
    /// is written).
    Filter {
        /// The CSV file, or an ISO-MME dataset (a .mme file or its folder):
        /// then the output is a dataset too, the folder OUT, each filtered
        /// channel's code ending in its class letter (A 1000, B 600, C 180,
        /// D 60).
        file: PathBuf,
        #[command(flatten)]
        time: TimeArgs,
        /// Channel frequency class.
        #[arg(
            long,
            value_name = "CLASS",
            value_parser = clap::builder::PossibleValuesParser::new(["1000", "600", "180", "60"])
                .map(|s| parse_cfc_class(&s).expect("one of the possible values"))
        )]
        cfc: crate::injury::cfc::Cfc,
        /// A channel to filter; repeat the flag for more (`--channel a
        /// --channel b`), each once, at least one.
        #[arg(long = "channel", value_name = "NAME", required = true)]
        channels: Vec<String>,
        /// The output: for a CSV, a CSV (written under a temporary name, then
        /// renamed; `-` writes it to stdout); for a dataset, the output
        /// dataset's folder (replaced whole: new, empty, or one `filter`
        /// wrote before).
        #[arg(short = 'o', long = "output", value_name = "OUT")]
        output: PathBuf,
    },
    /// Run a parameter study: every run of a design of experiments over a
    /// base scenario, in parallel, figures only (no histories).
    ///
    /// Writes into DIR/<name>/: runs.csv (one row per run in run order: run,
    /// one column per parameter, status, message, then the run's figures;
    /// with the engine the same prefixed engine_, and pass), summary.json
    /// (the design, the counts, the shard, the time taken) and report.html
    /// with its SVG figures under figures/. Rows are appended as runs finish;
    /// --resume keeps them and runs the rest. Exit 0 when every run is ok, 1
    /// when any run failed (its row says why; the rest still run), 2 when the
    /// sweep file is invalid.
    Sweep {
        /// The sweep file (TOML; keys in docs/reference/sweep-file.md).
        sweep: PathBuf,
        /// Output directory; the sweep writes into DIR/<sweep name>/ (new,
        /// empty, or a sweep folder: one `sweep` or `merge` wrote).
        #[arg(long, value_name = "DIR", default_value = "out/sweep")]
        out: PathBuf,
        /// Worker threads (default: every core). runs.csv is the same for any.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=4096))]
        jobs: Option<u32>,
        /// Run only shard K of N: the runs whose index ≡ K − 1 (mod N).
        /// `occupant merge` joins the shards' folders.
        #[arg(long, value_name = "K/N", value_parser = parse_shard)]
        shard: Option<crate::sweep::Shard>,
        /// Keep the rows an interrupted sweep already wrote and run the rest.
        #[arg(long)]
        resume: bool,
    },
    /// Merge the folders of a sharded sweep (each shard's DIR/<name>/) into
    /// DIR/<name>/: runs.csv, summary.json and the report, the same bytes as
    /// the unsharded sweep apart from the summary's timing. The parts must
    /// be complete, of one sweep, and cover it exactly. Exit 0 when every run
    /// is ok, 1 when any failed, 2 when the parts do not make one sweep.
    Merge {
        /// Each shard's output folder, DIR/<name>/ (any order).
        #[arg(value_name = "PART_DIR", required = true)]
        parts: Vec<PathBuf>,
        /// Output directory; the merge writes into DIR/<sweep name>/ (new,
        /// empty, or a sweep folder: one `sweep` or `merge` wrote; none of
        /// the parts).
        #[arg(long, value_name = "DIR", default_value = "out/sweep")]
        out: PathBuf,
    },
}

/// The time column of a CSV (not used for an ISO-MME dataset, whose time
/// axis is in its channel headers).
#[derive(Debug, clap::Args)]
pub struct TimeArgs {
    /// The CSV's time column.
    #[arg(long = "time", value_name = "NAME", default_value = "t_s")]
    pub time_name: String,
    /// Its unit; default: from the name's suffix (`_ms`: ms, else s).
    #[arg(long = "time-unit", value_enum)]
    pub time_unit: Option<TimeUnitChoice>,
}

/// `--time-unit`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TimeUnitChoice {
    /// seconds
    S,
    /// milliseconds
    Ms,
}

impl TimeArgs {
    /// The time column as the readers take it.
    pub fn csv_time(&self) -> crate::io::CsvTime {
        crate::io::CsvTime::named(
            &self.time_name,
            self.time_unit.map(|u| match u {
                TimeUnitChoice::S => 1.0,
                TimeUnitChoice::Ms => 1e-3,
            }),
        )
    }
}

/// `hic --unit`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum UnitChoice {
    /// standard gravities (9.80665 m/s²)
    G,
    /// m/s²
    #[value(name = "m_per_s2")]
    MPerS2,
}

fn parse_cfc_class(s: &str) -> Result<crate::injury::cfc::Cfc, String> {
    crate::injury::cfc::Cfc::from_class(s)
        .ok_or_else(|| format!("{s:?} is not a channel class: use 1000, 600, 180 or 60"))
}

/// A channel class, or `none` for no filter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CfcOrNone(pub Option<crate::injury::cfc::Cfc>);

fn parse_cfc(s: &str) -> Result<CfcOrNone, String> {
    if s == "none" {
        Ok(CfcOrNone(None))
    } else {
        parse_cfc_class(s)
            .map(|c| CfcOrNone(Some(c)))
            .map_err(|e| format!("{e}, or none"))
    }
}

fn parse_jobs(s: &str) -> Result<NonZeroUsize, String> {
    s.parse()
        .map_err(|_| format!("{s:?} must be a whole number of at least 1"))
}

fn parse_shard(s: &str) -> Result<crate::sweep::Shard, String> {
    s.parse()
}

fn parse_positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("{s:?} must be a finite number > 0")),
    }
}

fn parse_unit_interval(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if (0.0..=1.0).contains(&x) => Ok(x),
        _ => Err(format!("{s:?} must be a number from 0 to 1")),
    }
}

fn parse_max_abs(s: &str) -> Result<crate::commands::compare::MaxAbs, String> {
    crate::commands::compare::MaxAbs::parse(s)
}

/// Runs a command; `Ok(Status::Fail)` when a check or comparison is out of
/// tolerance, `Ok(Status::Error)` when a case of a check errored (the check
/// itself ran and reported it). Each command's typed error comes back as
/// it is.
pub fn execute(command: Command) -> Result<Status, Box<dyn std::error::Error>> {
    use crate::commands;
    Ok(match command {
        Command::Run {
            scenario,
            out,
            solver,
            iso_mme,
        } => commands::run::execute(scenario.as_deref(), &out, solver, iso_mme)?,
        Command::Check {
            paths,
            out,
            jobs,
            iso_mme,
        } => commands::check::execute(&paths, &out, jobs, iso_mme)?,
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
        } => commands::compare::execute(
            &reference,
            &candidate,
            &time.csv_time(),
            &channels,
            &max_abs,
            max_rel_to_peak,
            iso18571_min,
            allow_partial,
            &out,
        )?,
        Command::Hic {
            file,
            channels,
            unit,
            time,
            cfc,
            json,
        } => {
            use crate::commands::hic::AccelUnit;
            let unit = unit.map(|u| match u {
                UnitChoice::G => AccelUnit::G,
                UnitChoice::MPerS2 => AccelUnit::MPerS2,
            });
            let choice = commands::hic::hic_filter(cfc.map(|c| c.0));
            commands::hic::execute(&file, &time.csv_time(), &channels, unit, choice, json)?
        }
        Command::Filter {
            file,
            time,
            cfc,
            channels,
            output,
        } => commands::filter::execute(&file, &time.csv_time(), cfc, &channels, &output)?,
        Command::Sweep {
            sweep,
            out,
            jobs,
            shard,
            resume,
        } => commands::sweep::execute(&sweep, &out, jobs.map(|j| j as usize), shard, resume)?,
        Command::Merge { parts, out } => commands::merge::execute(&parts, &out)?,
    })
}
