//! Running a sweep: validate every run of the folder, then run them in a
//! rayon pool and append each row to `runs.csv` in run order as soon as the
//! rows before it are written, so a killed sweep leaves the rows of a
//! prefix of its runs (a row cut by the kill itself is dropped on
//! `--resume`). `--resume` keeps that prefix and runs the rest.
//!
//! Workers take runs in order from a shared counter and never run more than
//! [`WINDOW`] runs ahead of the last row written: whatever the number of
//! runs, the rows waiting for their turn stay bounded, and no run's history
//! outlives its run.

use super::rows::{self, OK, RowReader};
use super::summary::{ShardSummary, SweepSummary, Timing};
use super::{RUNS_FILE, SUMMARY_FILE, Shard, Sweep, SweepError};
use crate::io::{Lock, OutputError, write_atomic};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Instant;

/// The most runs a worker may be ahead of the last row written.
pub const WINDOW: u64 = 1024;
/// How many failed runs the outcome quotes.
pub const QUOTED_ERRORS: usize = 5;

/// What `occupant sweep` was asked.
#[derive(Clone, Debug)]
pub struct Options {
    /// The sweep file.
    pub sweep: PathBuf,
    /// The output directory; the sweep writes `<out>/<name>/`.
    pub out: PathBuf,
    /// Worker threads; `None`: every core.
    pub jobs: Option<usize>,
    /// Which shard of the design to run.
    pub shard: Shard,
    /// Keep the rows a folder already holds and run the rest (`--resume`).
    pub resume: bool,
}

/// Rows written so far, of the folder's runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Rows written.
    pub done: u64,
    /// Rows the folder holds when complete.
    pub total: u64,
}

/// What a sweep wrote.
#[derive(Clone, Debug)]
pub struct SweepOutcome {
    /// The folder written.
    pub folder: PathBuf,
    /// Its `summary.json`.
    pub summary: SweepSummary,
    /// Rows kept from before (`--resume`).
    pub resumed: u64,
    /// The first failed runs: (run, message).
    pub first_errors: Vec<(u64, String)>,
}

impl SweepOutcome {
    /// Every run ok: exit 0, else 1.
    pub fn all_ok(&self) -> bool {
        self.summary.error == 0
    }
}

/// Counts of rows, and the first failures.
#[derive(Clone, Debug, Default)]
struct Tally {
    rows: u64,
    ok: u64,
    error: u64,
    first_errors: Vec<(u64, String)>,
}

impl Tally {
    fn count(&mut self, index: u64, ok: bool, message: Option<&str>) {
        self.rows += 1;
        if ok {
            self.ok += 1;
        } else {
            self.error += 1;
            if self.first_errors.len() < QUOTED_ERRORS {
                self.first_errors
                    .push((index, message.unwrap_or_default().to_owned()));
            }
        }
    }
}

fn resume_error(path: &Path, message: impl Into<String>) -> SweepError {
    SweepError::Resume {
        path: path.to_owned(),
        message: message.into(),
    }
}

/// Writes a sweep's report into its folder, from the complete `runs.csv`
/// and the summary, before the summary's timing is written: the command
/// gives the renderer (`report::sweep::write`); the core renders nothing.
/// It runs on the sweep's threads (`--jobs`), and may use them.
pub type WriteReport<'a> = &'a (dyn Fn(&Path, &SweepSummary) -> Result<(), SweepError> + Sync);

/// Runs the sweep (or its shard) and writes `runs.csv` and `summary.json`
/// into `<out>/<name>/`; no report (see [`sweep_with_report`]).
pub fn sweep(options: &Options, progress: &dyn Fn(Progress)) -> Result<SweepOutcome, SweepError> {
    sweep_with_report(options, progress, &|_, _| Ok(()))
}

/// [`sweep`], with the report written by `report` when the rows are
/// complete (`occupant sweep`'s `report.html` and its figures).
pub fn sweep_with_report(
    options: &Options,
    progress: &dyn Fn(Progress),
    report: WriteReport<'_>,
) -> Result<SweepOutcome, SweepError> {
    let started = Instant::now();
    let sweep = Sweep::load(&options.sweep)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(jobs) = options.jobs {
        pool = pool.num_threads(jobs);
    }
    let pool = pool
        .build()
        .map_err(|e| OutputError::new(&options.out, std::io::Error::other(e)))?;
    let jobs = pool.current_num_threads();
    let shard = options.shard;
    let folder = options.out.join(&sweep.file.name);
    // The folder is written by one process at a time: it holds the lock
    // `<out>/.<name>.lock` (as `run` and `check` lock theirs) from before
    // the first row is read or written to the end. Into an existing
    // `<out>` the lock is taken first, so a second sweep is refused at
    // once, not after validating every run; into a new one nothing is
    // written before the validation.
    let lock_file = options.out.join(format!(".{}.lock", sweep.file.name));
    // new, empty or a sweep's (or merge's) folder, holding no input: judged
    // before the lock (a refused folder gets no lock file beside it) and
    // again under it
    let inputs = [options.sweep.as_path()];
    let owner = crate::io::Owner::new(crate::io::Command::Sweep, &inputs);
    crate::io::claim(&folder, &owner, crate::io::Claim::InPlace)?;
    let mut lock = if options.out.is_dir() {
        Some(Lock::acquire(&lock_file, &folder)?)
    } else {
        None
    };
    // every run of this folder is validated before the first one runs,
    // and takes the scenario built then
    let validated = pool.install(|| sweep.validate(shard))?;
    let total = shard.len_of(sweep.len());
    std::fs::create_dir_all(&options.out).map_err(|e| OutputError::new(&options.out, e))?;
    if lock.is_none() {
        lock = Some(Lock::acquire(&lock_file, &folder)?);
    }
    let _lock = lock;
    crate::io::prepare_folder(&folder, &owner)?;
    let runs_path = folder.join(RUNS_FILE);
    let summary_path = folder.join(SUMMARY_FILE);
    let header = rows::csv_line(sweep.header());
    let mut summary = SweepSummary::of(&sweep.file, &sweep.fingerprint);
    summary.plan = sweep.base.vary(&[], &[]).ok().map(|s| s.plan());
    summary.shard = (!shard.is_whole()).then_some(ShardSummary {
        index: shard.index,
        count: shard.count,
    });
    summary.runs_here = total;

    let kept = if options.resume {
        kept_rows(&sweep, shard, &folder, &header)?
    } else {
        None
    };
    let (mut tally, kept_len) = kept.unwrap_or_default();
    let resumed = tally.rows;
    // The summary names the sweep before any row is written, so that
    // `--resume` can tell which sweep a folder's rows belong to.
    write_atomic(&summary_path, summary.to_json().as_bytes())?;
    let mut file = open_rows(&runs_path, &header, kept_len)?;
    progress(Progress {
        done: tally.rows,
        total,
    });

    let running = Instant::now();
    let start = tally.rows;
    execute(
        &pool,
        &sweep,
        &validated,
        shard,
        total,
        &mut file,
        &runs_path,
        &mut tally,
        &|done| progress(Progress { done, total }),
    )?;
    file.sync_all()
        .map_err(|e| OutputError::new(&runs_path, e))?;
    // the inputs must still be the bytes the fingerprint covers (the runs
    // took the pulse table as it was first read, whose digest the
    // fingerprint holds): a file edited meanwhile leaves the folder
    // incomplete (`--resume` then names the file)
    sweep.inputs_unchanged()?;
    let running_s = running.elapsed().as_secs_f64();
    let runs_run = tally.rows - start;

    summary.complete = tally.rows == total;
    summary.ok = tally.ok;
    summary.error = tally.error;
    pool.install(|| report(&folder, &summary))?;
    summary.timing = Timing {
        elapsed_s: started.elapsed().as_secs_f64(),
        running_s,
        runs_run,
        runs_per_s: if running_s > 0.0 {
            runs_run as f64 / running_s
        } else {
            0.0
        },
        jobs: Some(jobs),
        parts: None,
    };
    write_atomic(&summary_path, summary.to_json().as_bytes())?;
    Ok(SweepOutcome {
        folder,
        summary,
        resumed,
        first_errors: tally.first_errors,
    })
}

/// `runs.csv` ready to append to: cut to the `kept` bytes of rows kept by
/// `--resume`, or created with its header.
fn open_rows(path: &Path, header: &[u8], kept: u64) -> Result<std::fs::File, SweepError> {
    let err = |e| SweepError::Output(OutputError::new(path, e));
    if kept > 0 {
        let file = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(err)?;
        file.set_len(kept).map_err(err)?;
        drop(file);
        return std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(err);
    }
    let mut file = std::fs::File::create(path).map_err(err)?;
    file.write_all(header).map_err(err)?;
    Ok(file)
}

/// The rows `--resume` keeps: those of a prefix of the folder's runs, with
/// the byte length they end at. `None` when there is nothing to keep.
fn kept_rows(
    sweep: &Sweep,
    shard: Shard,
    folder: &Path,
    header: &[u8],
) -> Result<Option<(Tally, u64)>, SweepError> {
    let runs_path = folder.join(RUNS_FILE);
    let summary_path = folder.join(SUMMARY_FILE);
    let file = match crate::io::open_regular(&runs_path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(OutputError::new(&runs_path, e).into()),
        Ok(f) => f,
    };
    let previous: SweepSummary = crate::io::read_capped_text(&summary_path, crate::io::MAX_SUMMARY_BYTES)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .ok_or_else(|| {
            resume_error(
                &summary_path,
                "missing or unreadable, so the rows of runs.csv cannot be told to belong to this sweep: run without --resume to start again",
            )
        })?;
    if previous.fingerprint != sweep.fingerprint.value {
        let fp = &sweep.fingerprint;
        let what = super::fingerprint::difference(
            (&previous.platform, &previous.build, &previous.inputs),
            (&fp.platform, &fp.build, &fp.inputs),
        )
        .unwrap_or_else(|| "the sweep file's settings differ".to_owned());
        return Err(resume_error(
            &summary_path,
            format!(
                "the folder holds another sweep (fingerprint {}, this sweep's {}): {what} (the folder's first, this sweep's second); run without --resume to start again, or into another --out",
                previous.fingerprint, fp.value
            ),
        ));
    }
    let here = (!shard.is_whole()).then_some(ShardSummary {
        index: shard.index,
        count: shard.count,
    });
    if previous.shard != here {
        let name = |s: Option<ShardSummary>| {
            s.map_or("the whole sweep".to_owned(), |s| {
                format!("shard {}/{}", s.index, s.count)
            })
        };
        return Err(resume_error(
            &summary_path,
            format!(
                "the folder holds {}, not {}",
                name(previous.shard),
                name(here)
            ),
        ));
    }
    let total = shard.len_of(sweep.len());
    let params = sweep.file.parameters.len();
    let columns = sweep.header().len();
    drop(file);
    let mut reader = RowReader::open(&runs_path)
        .map_err(|e| resume_error(&runs_path, format!("cannot read it: {e}")))?;
    let at_row = |position: u64, why: String| {
        resume_error(
            &runs_path,
            format!(
                "row {position} (line {}): {why}; run without --resume to start again",
                position + 2
            ),
        )
    };
    let header_fields = match reader.next_record() {
        Err(why) => {
            return Err(resume_error(
                &runs_path,
                format!("its header: {why}; run without --resume to start again"),
            ));
        }
        // killed before the header was whole: nothing to keep
        Ok(None) => return Ok(None),
        Ok(Some((record, end))) => (record.iter().map(str::to_owned).collect::<Vec<_>>(), end),
    };
    let (found, mut offset) = header_fields;
    if rows::csv_line(&found) != header {
        return Err(resume_error(
            &runs_path,
            "its header is not this sweep's columns: run without --resume to start again",
        ));
    }
    let mut tally = Tally::default();
    loop {
        let position = tally.rows;
        let (record, end) = match reader.next_record() {
            Err(why) => return Err(at_row(position, why)),
            // the end; a row cut by the kill after it is dropped
            Ok(None) => break,
            Ok(Some(r)) => r,
        };
        let index = shard.run_index(position);
        let bad = |why: String| at_row(position, why);
        if position >= total {
            return Err(bad(format!(
                "more rows than the {total} runs of the folder"
            )));
        }
        if record.len() != columns {
            return Err(bad(format!(
                "{} fields, the header has {columns}",
                record.len()
            )));
        }
        if record[0] != *index.to_string() {
            return Err(bad(format!("run {} where run {index} belongs", &record[0])));
        }
        let point = sweep.point(index);
        for (p, v) in point.iter().enumerate() {
            if record[1 + p] != *rows::format_number(*v) {
                return Err(bad(format!(
                    "`{}` = {} where run {index} has {}",
                    sweep.file.parameters[p].key,
                    &record[1 + p],
                    rows::format_number(*v)
                )));
            }
        }
        let status = &record[1 + params];
        let message = &record[2 + params];
        if status != OK && status != rows::ERROR {
            return Err(bad(format!("status {status:?} is neither ok nor error")));
        }
        tally.count(index, status == OK, Some(message));
        offset = end;
    }
    Ok(Some((tally, offset)))
}

/// Validates every run of `shard` and runs them on `jobs` threads, writing
/// their rows, in run order, to `out`: the sweep's work without its files,
/// summary or report (what the benchmarks time). Returns the number of runs
/// that failed.
pub fn run_rows(
    sweep: &Sweep,
    shard: Shard,
    jobs: usize,
    out: &mut dyn Write,
) -> Result<u64, SweepError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| OutputError::new(Path::new("-"), std::io::Error::other(e)))?;
    let mut tally = Tally::default();
    let total = shard.len_of(sweep.len());
    let validated = pool.install(|| sweep.validate(shard))?;
    execute(
        &pool,
        sweep,
        &validated,
        shard,
        total,
        out,
        Path::new("-"),
        &mut tally,
        &|_| {},
    )?;
    Ok(tally.error)
}

/// Runs positions `start..total` of `shard` on every thread of `pool`,
/// appending rows to `file` in run order and counting them in `tally`.
#[allow(clippy::too_many_arguments)]
fn execute(
    pool: &rayon::ThreadPool,
    sweep: &Sweep,
    validated: &super::Validated,
    shard: Shard,
    total: u64,
    file: &mut dyn Write,
    path: &Path,
    tally: &mut Tally,
    progress: &dyn Fn(u64),
) -> Result<(), SweepError> {
    let start = tally.rows;
    if start >= total {
        return Ok(());
    }
    let next = AtomicU64::new(start);
    let written = Mutex::new(start);
    let advanced = Condvar::new();
    let abort = AtomicBool::new(false);
    let (tx, rx) = std::sync::mpsc::channel::<(u64, rows::Row)>();
    let worker = |tx: std::sync::mpsc::Sender<(u64, rows::Row)>| {
        while !abort.load(Ordering::Relaxed) {
            let position = next.fetch_add(1, Ordering::Relaxed);
            if position >= total {
                break;
            }
            {
                let mut w = written.lock().expect("not poisoned");
                while position >= *w + WINDOW && !abort.load(Ordering::Relaxed) {
                    w = advanced.wait(w).expect("not poisoned");
                }
            }
            let row = sweep.run_validated(shard.run_index(position), validated.take(position));
            if tx.send((position, row)).is_err() {
                break;
            }
        }
    };
    std::thread::scope(|scope| {
        scope.spawn(move || {
            pool.broadcast(|_| worker(tx.clone()));
        });
        let mut pending: BTreeMap<u64, rows::Row> = BTreeMap::new();
        let mut buffer = Vec::new();
        let result = (|| -> Result<(), SweepError> {
            // ends when every worker is done and their senders dropped
            while let Ok((position, row)) = rx.recv() {
                pending.insert(position, row);
                while let Ok((p, row)) = rx.try_recv() {
                    pending.insert(p, row);
                }
                while let Some(row) = pending.remove(&tally.rows) {
                    buffer.extend_from_slice(&row.line);
                    tally.count(row.index, row.ok, row.message.as_deref());
                }
                if buffer.is_empty() {
                    continue;
                }
                file.write_all(&buffer)
                    .map_err(|e| OutputError::new(path, e))?;
                buffer.clear();
                *written.lock().expect("not poisoned") = tally.rows;
                advanced.notify_all();
                progress(tally.rows);
            }
            Ok(())
        })();
        if result.is_err() {
            abort.store(true, Ordering::Relaxed);
            advanced.notify_all();
        }
        drop(rx);
        result
    })
}
