//! `occupant merge`: shards' folders back into the one sweep they split.
//!
//! The parts must be complete, belong to one sweep (the same fingerprint:
//! the same build of the tool, the same bytes of every file the sweep
//! reads, the same settings), and be shards 1/N to N/N, each once. Every
//! part is untrusted: its `summary.json` is checked against the sweep
//! file's rules (the name, the keys, the design) before anything is
//! written, and its `runs.csv` is read by CSV records; each row must be the
//! run its place says with the design's values for that run, exactly as
//! written. Their rows interleave by run index (run i is shard
//! (i mod N) + 1's) and are written as the sweep writes them; the summary
//! and the report are then made exactly as an unsharded sweep makes them,
//! so only the summary's `timing` differs from the unsharded run.

use super::design::{Design, Range, Spacing};
use super::file::{self, Solvers};
use super::rows::{self, ERROR, OK, RowReader};
use super::summary::{SweepSummary, Timing};
use super::{RUNS_FILE, SUMMARY_FILE, Shard, SweepError};
use crate::io::{AtomicFile, Lock, OutputError, write_atomic};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What a merge wrote.
#[derive(Clone, Debug)]
pub struct MergeOutcome {
    /// The folder written.
    pub folder: PathBuf,
    /// Its `summary.json`.
    pub summary: SweepSummary,
}

impl MergeOutcome {
    /// Whether every merged run ended `ok` (no row has status `error`).
    pub fn all_ok(&self) -> bool {
        self.summary.error == 0
    }
}

fn refuse(path: &Path, message: impl Into<String>) -> SweepError {
    SweepError::Merge {
        path: path.to_owned(),
        message: message.into(),
    }
}

/// One part: its folder, summary and shard.
struct Part {
    folder: PathBuf,
    summary: SweepSummary,
    shard: Shard,
    /// The design its summary describes.
    design: Design,
}

fn read_part(folder: &Path) -> Result<Part, SweepError> {
    let path = folder.join(SUMMARY_FILE);
    let text = crate::io::read_capped_text(&path, crate::io::MAX_SUMMARY_BYTES).map_err(|e| {
        refuse(
            folder,
            format!(
                "no readable {SUMMARY_FILE} ({e}): give each shard's <out>/<name>/ folder, as `occupant sweep --shard K/N` wrote it"
            ),
        )
    })?;
    let summary: SweepSummary = serde_json::from_str(&text)
        .map_err(|e| refuse(&path, format!("not a sweep's summary: {e}")))?;
    let shard = match summary.shard {
        None => Shard::WHOLE,
        Some(s) if s.index >= 1 && s.index <= s.count => Shard {
            index: s.index,
            count: s.count,
        },
        Some(s) => {
            return Err(refuse(
                &path,
                format!(
                    "`shard` = {}/{}: a shard is K/N with 1 ≤ K ≤ N",
                    s.index, s.count
                ),
            ));
        }
    };
    let design = design_of(&summary).map_err(|rule| refuse(&path, rule))?;
    if summary.runs != design.len() {
        return Err(refuse(
            &path,
            format!(
                "`runs` = {}: the design holds {} runs",
                summary.runs,
                design.len()
            ),
        ));
    }
    if !summary.complete {
        return Err(refuse(
            folder,
            format!(
                "shard {shard} is incomplete ({} of {} runs have rows): finish it with `occupant sweep --shard {shard} --resume`",
                summary.ok + summary.error,
                summary.runs_here
            ),
        ));
    }
    Ok(Part {
        folder: folder.to_owned(),
        summary,
        shard,
        design,
    })
}

/// The design a part's summary describes, checked by the sweep file's
/// rules (a summary is data: its name becomes a folder, its keys columns
/// and file names, its counts loops); the rule broken otherwise.
fn design_of(s: &SweepSummary) -> Result<Design, String> {
    file::name_rule(&s.sweep).map_err(|rule| format!("`sweep` = {:?}: {rule}", s.sweep))?;
    if Solvers::named(&s.solvers).is_none() {
        return Err(format!(
            "`solvers` = {:?}: must be \"analytic\", \"engine\" or \"both\"",
            s.solvers
        ));
    }
    if s.parameters.is_empty() || s.parameters.len() > file::MAX_PARAMETERS {
        return Err(format!(
            "{} parameters: a sweep has 1 to {}",
            s.parameters.len(),
            file::MAX_PARAMETERS
        ));
    }
    for (i, p) in s.parameters.iter().enumerate() {
        file::key_rule(&p.key).map_err(|rule| format!("parameters[{i}]: {rule}"))?;
        if s.parameters[..i].iter().any(|q| q.key == p.key) {
            return Err(format!(
                "parameters[{i}]: `key` = {:?} is given twice",
                p.key
            ));
        }
    }
    let finite = |i: usize, what: &str, x: f64| {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(format!("parameters[{i}].{what} = {x}: must be finite"))
        }
    };
    match s.design.as_str() {
        "grid" => {
            if s.samples.is_some() || s.seed.is_some() {
                return Err("`samples` and `seed` apply to a latin_hypercube only".to_owned());
            }
            let mut values = Vec::new();
            for (i, p) in s.parameters.iter().enumerate() {
                let v = p.values.as_ref().ok_or_else(|| {
                    format!(
                        "parameters[{i}] (`{}`): a grid parameter lists its `values`",
                        p.key
                    )
                })?;
                if v.is_empty() || v.len() as u64 > file::MAX_VALUES {
                    return Err(format!(
                        "parameters[{i}] (`{}`): {} values, a grid parameter has 1 to {}",
                        p.key,
                        v.len(),
                        file::MAX_VALUES
                    ));
                }
                for x in v {
                    finite(i, "values", *x)?;
                }
                values.push(v.clone());
            }
            let runs = values
                .iter()
                .try_fold(1u64, |n, v| n.checked_mul(v.len() as u64))
                .filter(|n| *n <= file::MAX_RUNS);
            if runs.is_none() {
                return Err(format!(
                    "the grid holds more than {} runs, the most a sweep may hold",
                    file::MAX_RUNS
                ));
            }
            Ok(Design::Grid { values })
        }
        "latin_hypercube" => {
            let samples = s
                .samples
                .filter(|n| (1..=file::MAX_RUNS).contains(n))
                .ok_or_else(|| {
                    format!(
                        "`samples`: a latin_hypercube has 1 to {} samples",
                        file::MAX_RUNS
                    )
                })?;
            let seed = s.seed.ok_or("`seed`: a latin_hypercube has its seed")?;
            let mut ranges = Vec::new();
            for (i, p) in s.parameters.iter().enumerate() {
                let (Some(from), Some(to)) = (p.from, p.to) else {
                    return Err(format!(
                        "parameters[{i}] (`{}`): a latin_hypercube parameter has `from` and `to`",
                        p.key
                    ));
                };
                let (from, to) = (finite(i, "from", from)?, finite(i, "to", to)?);
                let spacing = match p.spacing.as_deref() {
                    Some("linear") => Spacing::Linear,
                    Some("log") if from > 0.0 && to > 0.0 => Spacing::Log,
                    other => {
                        return Err(format!(
                            "parameters[{i}].spacing = {other:?}: must be \"linear\", or \"log\" with both ends > 0"
                        ));
                    }
                };
                if from == to {
                    return Err(format!(
                        "parameters[{i}] (`{}`): `from` = `to`: a range has two different ends",
                        p.key
                    ));
                }
                ranges.push(Range { from, to, spacing });
            }
            Ok(Design::LatinHypercube {
                samples,
                seed,
                ranges,
            })
        }
        other => Err(format!(
            "`design` = {other:?}: must be \"grid\" or \"latin_hypercube\""
        )),
    }
}

/// Checks that `parts` are the shards of one sweep, each once, and puts
/// them in shard order.
fn arrange(mut parts: Vec<Part>) -> Result<Vec<Part>, SweepError> {
    let first = &parts[0];
    for p in &parts[1..] {
        if p.summary.fingerprint != first.summary.fingerprint {
            let what = super::fingerprint::difference(
                (&p.summary.platform, &p.summary.build, &p.summary.inputs),
                (
                    &first.summary.platform,
                    &first.summary.build,
                    &first.summary.inputs,
                ),
            )
            .unwrap_or_else(|| "the sweep file's settings differ".to_owned());
            return Err(refuse(
                &p.folder,
                format!(
                    "it belongs to another sweep than {} (sweep {:?}, fingerprint {}, against {:?}, {}): {what} (this part's first); every part must come from the same sweep file, inputs, platform and build of the tool",
                    first.folder.display(),
                    p.summary.sweep,
                    p.summary.fingerprint,
                    first.summary.sweep,
                    first.summary.fingerprint
                ),
            ));
        }
        if p.summary.inputs != first.summary.inputs
            || p.summary.platform != first.summary.platform
            || p.summary.build != first.summary.build
            || p.design != first.design
        {
            // the same fingerprint, yet a summary that says otherwise
            return Err(refuse(
                &p.folder,
                format!(
                    "its summary's inputs, platform, build or design differ from {}'s under the same fingerprint: the summary was edited",
                    first.folder.display()
                ),
            ));
        }
    }
    let n = first.shard.count;
    if let Some(p) = parts.iter().find(|p| p.shard.count != n) {
        return Err(refuse(
            &p.folder,
            format!(
                "it is shard {} but {} is shard {}: the parts must split the sweep the same way",
                p.shard,
                first.folder.display(),
                first.shard
            ),
        ));
    }
    parts.sort_by_key(|p| p.shard.index);
    for pair in parts.windows(2) {
        if pair[0].shard == pair[1].shard {
            return Err(refuse(
                &pair[1].folder,
                format!(
                    "shard {} is given twice ({} and {}): the parts overlap",
                    pair[1].shard,
                    pair[0].folder.display(),
                    pair[1].folder.display()
                ),
            ));
        }
    }
    if parts.len() as u64 != n {
        let missing: Vec<String> = (1..=n)
            .filter(|k| !parts.iter().any(|p| p.shard.index == *k))
            .map(|k| format!("{k}/{n}"))
            .collect();
        return Err(refuse(
            &parts[0].folder,
            format!(
                "the parts do not cover the sweep: shard{} {} {} missing",
                if missing.len() == 1 { "" } else { "s" },
                missing.join(", "),
                if missing.len() == 1 { "is" } else { "are" }
            ),
        ));
    }
    Ok(parts)
}

/// A part's `runs.csv`, read by CSV records.
struct Rows {
    path: PathBuf,
    reader: RowReader,
}

impl Rows {
    fn open(folder: &Path) -> Result<Rows, SweepError> {
        let path = folder.join(RUNS_FILE);
        let reader =
            RowReader::open(&path).map_err(|e| refuse(&path, format!("cannot read it: {e}")))?;
        if reader.cut > 0 {
            return Err(refuse(&path, "its last row is cut short"));
        }
        Ok(Rows { path, reader })
    }

    /// The next record; `None` at the end.
    fn next(&mut self, what: &str) -> Result<Option<&csv::StringRecord>, SweepError> {
        let path = &self.path;
        self.reader
            .next_record()
            .map(|r| r.map(|(record, _)| record))
            .map_err(|why| refuse(path, format!("{what}: {why}")))
    }
}

/// Merges the shards in `parts` (each a `<out>/<name>/` folder) into
/// `<out_dir>/<name>/`: `runs.csv` and `summary.json`, no report (see
/// [`merge_with_report`]).
pub fn merge(parts: &[PathBuf], out_dir: &Path) -> Result<MergeOutcome, SweepError> {
    merge_with_report(parts, out_dir, &|_, _| Ok(()))
}

/// [`merge`], with the report written by `report` as an unsharded sweep
/// writes it (`occupant merge`).
pub fn merge_with_report(
    parts: &[PathBuf],
    out_dir: &Path,
    report: super::runner::WriteReport<'_>,
) -> Result<MergeOutcome, SweepError> {
    let started = Instant::now();
    if parts.is_empty() {
        return Err(refuse(out_dir, "no part to merge"));
    }
    let parts = arrange(
        parts
            .iter()
            .map(|p| read_part(p))
            .collect::<Result<Vec<_>, _>>()?,
    )?;
    let base = parts[0].summary.clone();
    let total = base.runs;
    for p in &parts {
        let want = p.shard.len_of(total);
        if p.summary.runs_here != want || p.summary.ok + p.summary.error != want {
            return Err(refuse(
                &p.folder,
                format!(
                    "shard {} of {total} runs holds {want} runs, but its summary counts {}",
                    p.shard,
                    p.summary.ok + p.summary.error
                ),
            ));
        }
    }
    let folder = out_dir.join(&base.sweep);
    // new, empty or a sweep folder (a sweep's or a merge's: one format,
    // one marker), and none of the parts: judged before the lock (a
    // refused folder gets no lock file beside it) and again under it
    let inputs: Vec<&Path> = parts.iter().map(|p| p.folder.as_path()).collect();
    let owner = crate::io::Owner::new(crate::io::Command::Sweep, &inputs);
    crate::io::claim(&folder, &owner, crate::io::Claim::InPlace)?;
    std::fs::create_dir_all(out_dir).map_err(|e| OutputError::new(out_dir, e))?;
    // one writer of the merged folder at a time, as for a sweep
    let _lock = Lock::acquire(&out_dir.join(format!(".{}.lock", base.sweep)), &folder)?;
    // a refused part leaves no folder of its own behind: the rows are
    // checked while they are copied, into a temporary
    let created = !folder.exists();
    crate::io::prepare_folder(&folder, &owner)?;
    let merged = (|| -> Result<(u64, u64), SweepError> {
        let target = folder.join(RUNS_FILE);
        let mut out = AtomicFile::create(&target)?;
        let mut lines: Vec<Rows> = parts
            .iter()
            .map(|p| Rows::open(&p.folder))
            .collect::<Result<_, _>>()?;
        let params = base.parameters.len();
        let keys: Vec<String> = base.parameters.iter().map(|p| p.key.clone()).collect();
        let solvers = Solvers::named(&base.solvers).expect("checked in design_of");
        let header = rows::header(&keys, solvers);
        let columns = header.len();
        for l in &mut lines {
            let path = l.path.clone();
            let h = l
                .next("its header")?
                .ok_or_else(|| refuse(&path, "it is empty"))?;
            if h.iter().ne(header.iter().map(String::as_str)) {
                return Err(refuse(
                    &path,
                    "its columns are not those its summary's parameters and solvers give",
                ));
            }
        }
        out.write_all(&rows::csv_line(&header))
            .map_err(|e| OutputError::new(&target, e))?;
        let design = &parts[0].design;
        let n = parts.len() as u64;
        let (mut ok, mut error) = (0u64, 0u64);
        for index in 0..total {
            let part = (index % n) as usize;
            let l = &mut lines[part];
            let path = l.path.clone();
            let shard = parts[part].shard;
            let record = l.next(&format!("the row of run {index}"))?.ok_or_else(|| {
                refuse(
                    &path,
                    format!("shard {shard} ends before run {index}: the part is missing runs"),
                )
            })?;
            let row = |why: String| refuse(&path, format!("the row of run {index}: {why}"));
            if record.len() != columns {
                return Err(row(format!(
                    "{} fields, the header has {columns}",
                    record.len()
                )));
            }
            if &record[0] != index.to_string().as_str() {
                return Err(refuse(
                    &path,
                    format!(
                        "shard {shard} has run {} where run {index} belongs",
                        &record[0]
                    ),
                ));
            }
            // the values the design gives this run, exactly as the sweep
            // writes them
            for (p, v) in design.point(index).iter().enumerate() {
                let want = rows::format_number(*v);
                if record[1 + p] != *want {
                    return Err(row(format!(
                        "`{}` = {} where the design's run {index} has {want}",
                        keys[p],
                        &record[1 + p]
                    )));
                }
            }
            match &record[1 + params] {
                OK => ok += 1,
                ERROR => error += 1,
                other => {
                    return Err(row(format!("status {other:?} is neither ok nor error")));
                }
            }
            out.write_all(&rows::csv_line(record))
                .map_err(|e| OutputError::new(&target, e))?;
        }
        for (l, p) in lines.iter_mut().zip(&parts) {
            let path = l.path.clone();
            if l.next("a row after the last run")?.is_some() {
                return Err(refuse(
                    &path,
                    format!("shard {} holds more rows than its runs", p.shard),
                ));
            }
        }
        out.commit()?;
        Ok((ok, error))
    })();
    let (ok, error) = match merged {
        Ok(counts) => counts,
        Err(e) => {
            if created {
                // only the marker, as the temporary is gone: removes
                // nothing else
                let _ = std::fs::remove_file(folder.join(crate::io::MARKER_FILE));
                let _ = std::fs::remove_dir(&folder);
            }
            return Err(e);
        }
    };

    let timings: Vec<Timing> = parts.iter().map(|p| p.summary.timing.clone()).collect();
    let most = |f: fn(&Timing) -> f64| timings.iter().map(f).fold(0.0, f64::max);
    let runs_run: u64 = timings.iter().map(|t| t.runs_run).sum();
    let running_s = most(|t| t.running_s);
    let mut summary = SweepSummary {
        shard: None,
        runs_here: total,
        complete: true,
        ok,
        error,
        ..base
    };
    report(&folder, &summary)?;
    summary.timing = Timing {
        // the parts ran side by side: the longest part is the wall time
        elapsed_s: most(|t| t.elapsed_s) + started.elapsed().as_secs_f64(),
        running_s,
        runs_run,
        runs_per_s: if running_s > 0.0 {
            runs_run as f64 / running_s
        } else {
            0.0
        },
        jobs: None,
        parts: Some(timings),
    };
    write_atomic(&folder.join(SUMMARY_FILE), summary.to_json().as_bytes())?;
    Ok(MergeOutcome { folder, summary })
}
