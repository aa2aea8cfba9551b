//! `occupant sweep` and `occupant merge`: parameter studies over a base
//! scenario, run in parallel on one machine or split into shards that merge
//! back into exactly the single-machine result.
//!
//! The flow: the sweep file ([`file`](mod@file)) names a base scenario and the
//! parameters; the [`design`] says which values run i takes; [`vary`]
//! sets them on the base scenario's raw structs and validates the result as
//! any scenario; every run of the folder is validated before the first one
//! starts, and a run takes the scenario its validation built. The runs go
//! through [`simulate::solve`] (figures only, nothing written, no history
//! kept) in a rayon pool, and their rows
//! ([`rows`]) are appended to `runs.csv` in run order as they finish
//! ([`runner`]). [`summary`] and the report (rendered by the command) are
//! written last, from `runs.csv` itself, so a merge ([`merge`]) of shards writes the same bytes.

pub mod design;
mod error;
pub mod file;
pub mod fingerprint;
pub mod merge;
pub mod rows;
pub mod runner;
pub mod summary;
pub mod vary;

pub use error::SweepError;
pub use file::{Solvers, SweepFile};
pub use fingerprint::Fingerprint;
pub use runner::{Options, Progress, SweepOutcome, WriteReport, sweep, sweep_with_report};

use crate::scenario::{Scenario, ScenarioError};
use crate::simulate::{self, Keep};
use crate::solver::SolverKind;
use design::Design;
use file::Values;
use rows::{Outcome, Row};
use std::fmt::Write as _;
use std::path::Path;
use vary::{Base, Target};

/// File names inside `<out>/<name>/`.
pub const RUNS_FILE: &str = "runs.csv";
/// The sweep's summary (counts of runs by status, and the figures' spread).
pub const SUMMARY_FILE: &str = "summary.json";
/// The sweep's HTML report.
pub const REPORT_FILE: &str = "report.html";
/// The report's SVG figures, one folder.
pub const FIGURES_DIR: &str = "figures";

/// An error and its causes on one line (a row's `message`).
pub fn one_line(e: &dyn std::error::Error) -> String {
    crate::error::error_chain(e)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// `--shard K/N`: the runs whose index ≡ K − 1 (mod N).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K, from 1.
    pub index: u64,
    /// N.
    pub count: u64,
}

impl Shard {
    /// The whole sweep (1/1).
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// How many of `total` runs are this shard's.
    pub fn len_of(self, total: u64) -> u64 {
        let first = self.index - 1;
        if first >= total {
            0
        } else {
            (total - 1 - first) / self.count + 1
        }
    }

    /// The run index of the shard's `position`-th run.
    pub fn run_index(self, position: u64) -> u64 {
        self.index - 1 + position * self.count
    }

    /// Whether this shard is the whole sweep (one shard of one).
    pub fn is_whole(self) -> bool {
        self.count == 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Shard, String> {
        let rule = || format!("{s:?}: a shard is K/N with 1 ≤ K ≤ N, e.g. 2/8");
        let (k, n) = s.split_once('/').ok_or_else(rule)?;
        let (k, n): (u64, u64) = (
            k.trim().parse().map_err(|_| rule())?,
            n.trim().parse().map_err(|_| rule())?,
        );
        if k < 1 || k > n {
            return Err(rule());
        }
        Ok(Shard { index: k, count: n })
    }
}

/// A sweep file with its base scenario, every parameter resolved and its
/// values checked one by one against the scenario's rules.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep file.
    pub file: SweepFile,
    /// Its base scenario.
    pub base: Base,
    /// Per parameter, where its value goes.
    pub targets: Vec<Target>,
    /// What tells this sweep from another: see [`Fingerprint`].
    pub fingerprint: Fingerprint,
}

/// The most runs of a shard whose scenarios [`Sweep::validate`] keeps for
/// the runs (a slot each, so bounded whatever the design's size).
pub const MAX_HELD_RUNS: u64 = 1 << 16;

/// The most bytes the kept scenarios take together (by
/// [`Scenario::held_bytes`]: a pulse table is copied into each).
pub const MAX_HELD_BYTES: usize = 64 << 20;

/// The scenarios [`Sweep::validate`] built, by position in the shard, kept
/// for the runs so that each is validated once; a run whose scenario was not
/// kept (past [`MAX_HELD_RUNS`] or [`MAX_HELD_BYTES`]) builds it again.
#[derive(Debug, Default)]
pub struct Validated {
    held: Vec<std::sync::Mutex<Option<Box<Scenario>>>>,
}

impl Validated {
    /// The scenario of the run at `position` of the shard, if kept: given
    /// up to the caller (each run is run once), so its memory goes with it.
    pub fn take(&self, position: u64) -> Option<Scenario> {
        let slot = self.held.get(usize::try_from(position).ok()?)?;
        let scenario = slot.lock().unwrap_or_else(|e| e.into_inner()).take()?;
        Some(*scenario)
    }

    /// How many scenarios are kept.
    pub fn kept(&self) -> usize {
        self.held
            .iter()
            .filter(|s| s.lock().unwrap_or_else(|e| e.into_inner()).is_some())
            .count()
    }
}

impl Sweep {
    /// Reads the sweep file and its base scenario; resolves every parameter
    /// and checks each of its values alone on the base (every grid value,
    /// a range's two ends), so a value a rule refuses is named with its
    /// parameter. Combinations are checked by [`validate`](Self::validate).
    pub fn load(path: &Path) -> Result<Sweep, SweepError> {
        // every file read from here on (the sweep file, the base scenario,
        // its pulse table or dataset) is one the runs depend on
        let (loaded, opened) = crate::io::recording_opens(|| {
            let file = SweepFile::load(path)?;
            let base = Base::load(&file.base_path).map_err(|source| SweepError::Base {
                file: path.to_owned(),
                source: Box::new(source),
            })?;
            Ok::<_, SweepError>((file, base))
        });
        let (file, base) = loaded?;
        let mut targets = Vec::new();
        for (index, p) in file.parameters.iter().enumerate() {
            let target =
                Target::resolve(&p.key, &base.table).map_err(|rule| SweepError::Parameter {
                    file: path.to_owned(),
                    index,
                    key: p.key.clone(),
                    rule,
                })?;
            targets.push(target);
        }
        for (index, p) in file.parameters.iter().enumerate() {
            let values: Vec<f64> = match (&file.design, &p.values) {
                (Design::Grid { values }, _) => values[index].clone(),
                (_, Values::Range { from, to, .. }) => vec![*from, *to],
                (_, Values::List(v)) => v.clone(),
            };
            for v in values {
                if let Err(source) = base.vary(std::slice::from_ref(&targets[index]), &[v]) {
                    return Err(SweepError::Value {
                        file: path.to_owned(),
                        index,
                        key: p.key.clone(),
                        value: rows::format_number(v),
                        source: Box::new(source),
                    });
                }
            }
        }
        let fingerprint = fingerprint_of(&file, &base, opened)?;
        Ok(Sweep {
            file,
            base,
            targets,
            fingerprint,
        })
    }

    /// Checks that every input still has the bytes the fingerprint covers
    /// (the runs took the pulse table as it was first read, the digest of
    /// which the fingerprint holds): a file edited while the sweep ran is
    /// named, and the folder stays incomplete.
    pub fn inputs_unchanged(&self) -> Result<(), SweepError> {
        for (input, path) in self.fingerprint.inputs.iter().zip(&self.fingerprint.paths) {
            let now = fingerprint::sha256_file(path).map_err(|e| e.to_string());
            if now.as_deref() != Ok(input.sha256.as_str()) {
                return Err(SweepError::Changed {
                    file: path.clone(),
                    message: match now {
                        Err(e) => format!("cannot read it again: {e}"),
                        Ok(_) => "its bytes changed while the sweep ran".to_owned(),
                    },
                });
            }
        }
        Ok(())
    }

    /// Runs in the whole design.
    pub fn len(&self) -> u64 {
        self.file.design.len()
    }

    /// Whether the design holds no run.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The parameters' keys, in file order.
    pub fn keys(&self) -> Vec<String> {
        self.file.parameters.iter().map(|p| p.key.clone()).collect()
    }

    /// The columns of `runs.csv`.
    pub fn header(&self) -> Vec<String> {
        rows::header(&self.keys(), self.file.solvers)
    }

    /// The parameters' values in run `index`.
    pub fn point(&self, index: u64) -> Vec<f64> {
        self.file.design.point(index)
    }

    /// The scenario of run `index`, validated.
    pub fn scenario(&self, index: u64) -> Result<Scenario, ScenarioError> {
        self.base.vary(&self.targets, &self.point(index))
    }

    /// The scenario of run `index` as TOML text (what `occupant run` would
    /// be given to reproduce the run).
    pub fn scenario_text(&self, index: u64) -> Result<String, ScenarioError> {
        self.base.varied_text(&self.targets, &self.point(index))
    }

    /// Validates every run of `shard` (in parallel on the current rayon
    /// pool); the error of the lowest run refused. The scenarios built are
    /// kept for the runs ([`Validated`]), so that a run is validated once,
    /// while the shard holds at most [`MAX_HELD_RUNS`] runs and their
    /// scenarios [`MAX_HELD_BYTES`] together; past that, the runs beyond
    /// build theirs again.
    pub fn validate(&self, shard: Shard) -> Result<Validated, SweepError> {
        self.validate_within(shard, MAX_HELD_RUNS, MAX_HELD_BYTES)
    }

    fn validate_within(
        &self,
        shard: Shard,
        max_runs: u64,
        max_bytes: usize,
    ) -> Result<Validated, SweepError> {
        use rayon::prelude::*;
        let total = shard.len_of(self.len());
        let refused = |run: u64, source: ScenarioError| SweepError::Combination {
            file: self.file.path.clone(),
            run,
            values: self.describe(run),
            source: Box::new(source),
        };
        if total > max_runs {
            // nothing kept: a slot per run would grow with the design
            let found = (0..total).into_par_iter().find_map_first(|position| {
                let index = shard.run_index(position);
                self.scenario(index).err().map(|e| (index, e))
            });
            return match found {
                None => Ok(Validated::default()),
                Some((run, source)) => Err(refused(run, source)),
            };
        }
        let room = std::sync::atomic::AtomicUsize::new(max_bytes);
        // boxed, so that a slot is two words whatever is kept
        let built: Vec<Result<Option<Box<Scenario>>, Box<ScenarioError>>> = (0..total)
            .into_par_iter()
            .map(|position| {
                let scenario = self.scenario(shard.run_index(position))?;
                let bytes = scenario.held_bytes();
                let kept = room
                    .fetch_update(
                        std::sync::atomic::Ordering::Relaxed,
                        std::sync::atomic::Ordering::Relaxed,
                        |left| left.checked_sub(bytes),
                    )
                    .is_ok();
                Ok(kept.then(|| Box::new(scenario)))
            })
            .collect();
        let mut held = Vec::with_capacity(built.len());
        for (position, scenario) in (0u64..).zip(built) {
            match scenario {
                Ok(s) => held.push(std::sync::Mutex::new(s)),
                Err(source) => return Err(refused(shard.run_index(position), *source)),
            }
        }
        Ok(Validated { held })
    }

    /// `key = value, ...` of run `index`, for messages.
    pub fn describe(&self, index: u64) -> String {
        self.keys()
            .iter()
            .zip(self.point(index))
            .map(|(k, v)| format!("{k} = {}", rows::format_number(v)))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Runs run `index` and makes its row. A failed run, even a panic in a
    /// solver, is a row with `status = error`.
    pub fn run(&self, index: u64) -> Row {
        self.run_validated(index, None)
    }

    /// [`run`](Self::run), on `scenario` when the validation kept it (run
    /// `index`'s, as [`scenario`](Self::scenario) builds it).
    pub fn run_validated(&self, index: u64, scenario: Option<Scenario>) -> Row {
        let values = self.point(index);
        let scenario = match scenario {
            Some(s) => Ok(s),
            None => self.base.vary(&self.targets, &values),
        };
        let outcome = match scenario {
            Err(e) => Outcome::Error(one_line(&e)),
            Ok(scenario) => {
                let solvers = self.file.solvers;
                std::panic::catch_unwind(|| outcome_of(&scenario, solvers)).unwrap_or_else(
                    |panic| {
                        let what = panic
                            .downcast_ref::<&str>()
                            .map(|s| (*s).to_owned())
                            .or_else(|| panic.downcast_ref::<String>().cloned())
                            .unwrap_or_default();
                        Outcome::Error(format!("internal error: the run panicked: {what}"))
                    },
                )
            }
        };
        rows::row(index, &values, self.file.solvers, &outcome)
    }
}

/// A run of `scenario` with the selected solvers: the figures only, as
/// [`simulate::solve`] computes them for `occupant run` (no file written, no
/// history kept); with both, the engine judged against the analytic
/// solver as `occupant check` judges it.
pub fn outcome_of(scenario: &Scenario, solvers: Solvers) -> Outcome {
    let result = match solvers {
        Solvers::Analytic => simulate::solve(scenario, SolverKind::Analytic).map(|a| Outcome::Ok {
            analytic: Some(a),
            engine: None,
            pass: None,
        }),
        Solvers::Engine => simulate::solve(scenario, SolverKind::Engine).map(|e| Outcome::Ok {
            analytic: None,
            engine: Some(e),
            pass: None,
        }),
        Solvers::Both => {
            // the engine judged by the one judge `run` and `check` use
            let judged = simulate::simulate(scenario, Solvers::Both, None, Keep::Histories)
                .map_err(|e| one_line(&e))
                .and_then(|s| {
                    let verdict = simulate::judge(
                        scenario,
                        &scenario.file,
                        &s.results,
                        &s.histories[0],
                        &s.histories[1],
                    )
                    .map_err(|e| one_line(&e))?;
                    Ok(Outcome::Ok {
                        analytic: s.results.analytic,
                        engine: s.results.engine,
                        pass: Some(verdict.pass),
                    })
                });
            return judged.unwrap_or_else(Outcome::Error);
        }
    };
    result.unwrap_or_else(|e| Outcome::Error(one_line(&e)))
}

/// The fingerprint of a sweep: the platform, the build, the bytes of every file in
/// `opened` (read while loading, in that order), every setting of the
/// sweep file that changes a row (values to the bit), and the base
/// scenario's TOML; SHA-256 over all of it.
fn fingerprint_of(
    file: &SweepFile,
    base: &Base,
    opened: Vec<std::path::PathBuf>,
) -> Result<Fingerprint, SweepError> {
    let build = fingerprint::build().map_err(|message| SweepError::Changed {
        file: std::path::PathBuf::from("the executable"),
        message,
    })?;
    let platform = fingerprint::platform();
    let root = file.path.parent().unwrap_or_else(|| Path::new(""));
    let mut paths: Vec<std::path::PathBuf> = Vec::new();
    for p in opened {
        if !paths.contains(&p) {
            paths.push(p);
        }
    }
    let inputs = paths
        .iter()
        .map(|p| {
            // a pulse table the runs take as it was read: the digest of
            // those bytes, not of the file as it is now
            let sha256 = match base.tables.sha256_of(p) {
                Some(sha256) => sha256,
                None => fingerprint::sha256_file(p).map_err(|e| SweepError::Changed {
                    file: p.clone(),
                    message: format!("cannot read it again to fingerprint the sweep: {e}"),
                })?,
            };
            Ok(fingerprint::Input {
                file: fingerprint::input_name(p, root),
                sha256,
            })
        })
        .collect::<Result<Vec<_>, SweepError>>()?;
    let mut s = String::new();
    let _ = writeln!(s, "occupant {}", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(s, "platform {platform}");
    let _ = writeln!(s, "build {build}");
    for input in &inputs {
        let _ = writeln!(s, "input {} {}", input.sha256, input.file);
    }
    let _ = writeln!(
        s,
        "{}\n{}\n{}",
        file.name,
        file.solvers.name(),
        file.design.name()
    );
    match &file.design {
        Design::Grid { values } => {
            for (p, vs) in file.parameters.iter().zip(values) {
                let _ = write!(s, "{}:", p.key);
                for v in vs {
                    let _ = write!(s, " {:016x}", v.to_bits());
                }
                s.push('\n');
            }
        }
        Design::LatinHypercube {
            samples,
            seed,
            ranges,
        } => {
            let _ = writeln!(s, "{samples} {seed}");
            for (p, r) in file.parameters.iter().zip(ranges) {
                let _ = writeln!(
                    s,
                    "{}: {:016x} {:016x} {}",
                    p.key,
                    r.from.to_bits(),
                    r.to.to_bits(),
                    r.spacing.name()
                );
            }
        }
    }
    s.push_str(&base.canonical);
    Ok(Fingerprint {
        value: fingerprint::sha256_hex(s.as_bytes()),
        platform,
        build,
        inputs,
        paths,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sweep in `dir` over `base` (a scenario with a pulse table) is
    /// loaded; then `input`, one of the table's files, is edited by `edit`
    /// after the read and before the fingerprint: the runs' scenario is the
    /// one read (a fresh read would give another), the fingerprint holds the
    /// digest of the bytes parsed from every file read (not of the file as
    /// it is when fingerprinted), and the check at the end names `input`.
    fn assert_read_once(dir: &Path, base: &str, input: &str, edit: fn(&str) -> String) {
        std::fs::write(dir.join("base.toml"), base).unwrap();
        let sweep_path = dir.join("sweep.toml");
        std::fs::write(
            &sweep_path,
            "name = \"once\"\nbase = \"base.toml\"\n[[parameter]]\nkey = \"occupant.head_mass_kg\"\nvalues = [5.0, 6.0]\n",
        )
        .unwrap();
        let (loaded, opened) = crate::io::recording_opens(|| {
            let file = SweepFile::load(&sweep_path).unwrap();
            let base = Base::load(&file.base_path).unwrap();
            (file, base)
        });
        let (file, base) = loaded;
        let path = opened
            .iter()
            .find(|p| p.ends_with(input))
            .expect("the table's file was opened while loading")
            .clone();
        let before = base.vary(&[], &[]).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let edited = edit(&text);
        assert_ne!(edited, text, "the edit changes the file");
        // the same base with a new cache reads the file as it is now
        let reading_now = || {
            let mut b = base.clone();
            b.tables = Default::default();
            b.vary(&[], &[]).unwrap()
        };
        assert_eq!(reading_now(), before);
        std::fs::write(&path, &edited).unwrap();
        assert_ne!(
            reading_now(),
            before,
            "read again, the edited file gives another scenario"
        );
        // edited after it was read, before the fingerprint: a run takes
        // the table as it was read
        assert_eq!(base.vary(&[], &[]).unwrap(), before);
        let fingerprint = fingerprint_of(&file, &base, opened.clone()).unwrap();
        let held = |p: &Path| {
            fingerprint
                .inputs
                .iter()
                .zip(&fingerprint.paths)
                .find(|(_, q)| *q == p)
                .map(|(i, _)| i.sha256.clone())
                .expect("every file read is an input")
        };
        assert_eq!(held(&path), fingerprint::sha256_hex(text.as_bytes()));
        assert_ne!(held(&path), fingerprint::sha256_hex(edited.as_bytes()));
        for p in opened.iter().filter(|p| **p != path) {
            assert_eq!(
                held(p),
                fingerprint::sha256_file(p).unwrap(),
                "{}",
                p.display()
            );
        }
        let sweep = Sweep {
            targets: Vec::new(),
            file,
            base,
            fingerprint,
        };
        let e = sweep.inputs_unchanged().unwrap_err().to_string();
        assert!(e.contains(input) && e.contains("changed"), "{e}");
    }

    /// A base's CSV pulse table is read once, when the sweep loads.
    #[test]
    fn regress_a_pulse_table_is_read_once_and_fingerprinted_as_read() {
        let dir = tempfile::tempdir().unwrap();
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        std::fs::copy(
            root.join("scenarios/pulses/barrier_like.csv"),
            dir.path().join("pulse.csv"),
        )
        .unwrap();
        let base = std::fs::read_to_string(root.join("scenarios/pulse_table.toml"))
            .unwrap()
            .replace("file = \"pulses/barrier_like.csv\"", "file = \"pulse.csv\"")
            .replace("t_end_s = 0.1", "t_end_s = 0.01");
        // a value within the rows the run uses (t = 5 ms of 10)
        assert_read_once(dir.path(), &base, "pulse.csv", |table| {
            table
                .lines()
                .map(|l| match l.strip_prefix("0.0050,") {
                    Some(v) => format!("0.0050,{}\n", 2.0 * v.parse::<f64>().unwrap() - 1.0),
                    None => format!("{l}\n"),
                })
                .collect()
        });
    }

    /// So is an ISO-MME dataset's channel: the fingerprint holds the
    /// digest of the bytes parsed from each of the dataset's files.
    #[test]
    fn regress_a_pulse_dataset_is_read_once_and_fingerprinted_as_read() {
        let dir = tempfile::tempdir().unwrap();
        crate::io::iso_mme::copy_lab01(&dir.path().join("LAB01"));
        let base = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/pulse_table.toml"),
        )
        .unwrap()
        .replace(
            "file = \"pulses/barrier_like.csv\"",
            "file = \"LAB01/LAB01.mme\"",
        )
        .replace("column = \"a1_m_per_s2\"", "column = \"11HEAD0000H3ACXP\"")
        .replace("unit = \"m_per_s2\"\n", "")
        .replace("t_end_s = 0.1", "t_end_s = 0.02");
        // a value within the rows the run uses (t ≈ 10 ms of 20)
        assert_read_once(dir.path(), &base, "LAB01.002", |channel| {
            channel
                .lines()
                .enumerate()
                .map(|(i, l)| match (i, l.parse::<f64>()) {
                    (120, Ok(v)) => format!("{}\n", 2.0 * v + 1.0),
                    _ => format!("{l}\n"),
                })
                .collect()
        });
    }

    /// A sweep over the paper's scenario in `dir`: t_end_s × output
    /// interval × head mass, 3 × 2 × 2 = 12 runs, of which those with
    /// t_end_s = 0.01 and an output interval of 0.05 s are refused (each
    /// value alone is valid on the base).
    fn combinations(dir: &Path) -> Sweep {
        let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml");
        let text = format!(
            "name = \"held\"\nbase = {:?}\n\
             [[parameter]]\nkey = \"simulation.t_end_s\"\nvalues = [0.1, 0.01, 0.02]\n\
             [[parameter]]\nkey = \"simulation.output_interval_s\"\nvalues = [0.001, 0.05]\n\
             [[parameter]]\nkey = \"occupant.head_mass_kg\"\nvalues = [5.0, 6.0]\n",
            base.display().to_string()
        );
        let path = dir.join("held.toml");
        std::fs::write(&path, text).unwrap();
        Sweep::load(&path).unwrap()
    }

    /// The validation keeps the scenario of every run of the shard, and a
    /// run on it gives the row a run that builds its own gives, byte for
    /// byte: a run is validated once.
    #[test]
    fn val_a_run_takes_the_scenario_its_validation_built() {
        let dir = tempfile::tempdir().unwrap();
        let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml");
        let text = format!(
            "name = \"held\"\nbase = {:?}\n\
             [[parameter]]\nkey = \"simulation.t_end_s\"\nvalues = [0.004, 0.006]\n\
             [[parameter]]\nkey = \"occupant.head_mass_kg\"\nvalues = [5.0, 6.0, 7.0]\n",
            base.display().to_string()
        );
        std::fs::write(dir.path().join("s.toml"), text).unwrap();
        let sweep = Sweep::load(&dir.path().join("s.toml")).unwrap();
        for shard in [Shard::WHOLE, Shard { index: 2, count: 4 }] {
            let validated = sweep.validate(shard).unwrap();
            let total = shard.len_of(sweep.len());
            assert_eq!(validated.kept() as u64, total);
            for position in 0..total {
                let index = shard.run_index(position);
                let held = validated.take(position).expect("kept");
                assert_eq!(held, sweep.scenario(index).unwrap(), "run {index}");
                assert_eq!(
                    sweep.run_validated(index, Some(held)).line,
                    sweep.run(index).line,
                    "run {index}"
                );
                assert!(validated.take(position).is_none(), "taken once");
            }
            assert!(validated.take(total).is_none());
        }
    }

    /// Past either bound nothing more is kept (those runs build their
    /// scenario again); within or past them, the refused run named is the
    /// lowest one.
    #[test]
    fn regress_kept_scenarios_stay_within_their_bounds() {
        let dir = tempfile::tempdir().unwrap();
        let sweep = combinations(dir.path());
        let lowest = (0..sweep.len())
            .find(|i| sweep.scenario(*i).is_err())
            .expect("a combination is refused");
        for (runs, bytes) in [
            (MAX_HELD_RUNS, MAX_HELD_BYTES),
            (3, MAX_HELD_BYTES),
            (12, 1),
        ] {
            match sweep.validate_within(Shard::WHOLE, runs, bytes) {
                Err(SweepError::Combination { run, .. }) => assert_eq!(run, lowest),
                other => panic!("{other:?}"),
            }
        }
        // the valid runs alone: a shard of them
        let valid = Shard {
            index: 1,
            count: 12,
        };
        assert!(sweep.scenario(0).is_ok());
        let one = sweep.scenario(0).unwrap().held_bytes();
        assert!(one > std::mem::size_of::<Scenario>());
        let kept = |runs, bytes| sweep.validate_within(valid, runs, bytes).unwrap().kept();
        assert_eq!(kept(MAX_HELD_RUNS, MAX_HELD_BYTES), 1);
        assert_eq!(kept(0, MAX_HELD_BYTES), 0, "more runs than the bound");
        assert_eq!(kept(MAX_HELD_RUNS, one - 1), 0, "more bytes than the bound");
        assert_eq!(kept(MAX_HELD_RUNS, one), 1);
        let grid = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper.toml");
        let text = format!(
            "name = \"bytes\"\nbase = {:?}\n[[parameter]]\nkey = \"occupant.head_mass_kg\"\nfrom = 5.0\nto = 6.0\nsteps = 10\n",
            grid.display().to_string()
        );
        std::fs::write(dir.path().join("b.toml"), text).unwrap();
        let ten = Sweep::load(&dir.path().join("b.toml")).unwrap();
        let v = ten
            .validate_within(Shard::WHOLE, MAX_HELD_RUNS, one * 3 + one / 2)
            .unwrap();
        assert_eq!(v.kept(), 3, "as many as the bytes hold");
        let rows: Vec<Vec<u8>> = (0..10)
            .map(|i| ten.run_validated(i, v.take(i)).line)
            .collect();
        let fresh: Vec<Vec<u8>> = (0..10).map(|i| ten.run(i).line).collect();
        assert_eq!(rows, fresh, "kept or built again, the same rows");
    }

    #[test]
    fn shards_split_the_runs_by_index_modulo_their_count() {
        let total = 10;
        let shards: Vec<Shard> = (1..=3).map(|k| Shard { index: k, count: 3 }).collect();
        let runs: Vec<Vec<u64>> = shards
            .iter()
            .map(|s| (0..s.len_of(total)).map(|p| s.run_index(p)).collect())
            .collect();
        assert_eq!(runs, vec![vec![0, 3, 6, 9], vec![1, 4, 7], vec![2, 5, 8]]);
        assert_eq!(
            Shard { index: 5, count: 8 }.len_of(3),
            0,
            "a shard past the runs is empty"
        );
        assert_eq!(Shard::WHOLE.len_of(total), total);
    }

    #[test]
    fn a_shard_is_k_of_n_with_k_from_1_to_n() {
        assert_eq!("2/8".parse(), Ok(Shard { index: 2, count: 8 }));
        for bad in ["0/3", "4/3", "3", "1/0", "-1/2", "a/b"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
