//! `occupant merge`: shards' folders back into the one sweep they split.
//!
//! The parts must be complete, belong to one sweep (the same fingerprint:
//! the same sweep file, base scenario and tool), and be shards 1/N to N/N,
//! each once. Their rows interleave by run index (run i is shard
//! (i mod N) + 1's), and each row is copied byte for byte; the summary and
//! the report are then made exactly as an unsharded sweep makes them, so
//! only the summary's `timing` differs from the unsharded run.

use super::rows::{ERROR, OK};
use super::summary::{SweepSummary, Timing};
use super::{REPORT_FILE, RUNS_FILE, SUMMARY_FILE, Shard, SweepError};
use crate::output::{AtomicFile, OutputError, write_atomic};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What a merge wrote.
#[derive(Clone, Debug)]
pub struct MergeOutcome {
    pub folder: PathBuf,
    pub summary: SweepSummary,
}

impl MergeOutcome {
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
    let shard = summary.shard.map_or(Shard::WHOLE, |s| Shard {
        index: s.index,
        count: s.count,
    });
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
    })
}

/// Checks that `parts` are the shards of one sweep, each once, and puts
/// them in shard order.
fn arrange(mut parts: Vec<Part>) -> Result<Vec<Part>, SweepError> {
    let first = &parts[0];
    for p in &parts[1..] {
        if p.summary.fingerprint != first.summary.fingerprint {
            return Err(refuse(
                &p.folder,
                format!(
                    "it belongs to another sweep than {} (sweep {:?}, fingerprint {}, against {:?}, {}): every part must come from the same sweep file, base scenario and tool",
                    first.folder.display(),
                    p.summary.sweep,
                    p.summary.fingerprint,
                    first.summary.sweep,
                    first.summary.fingerprint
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

/// A part's `runs.csv`, read line by line.
struct Lines {
    path: PathBuf,
    reader: std::io::BufReader<std::fs::File>,
    line: Vec<u8>,
}

impl Lines {
    fn open(folder: &Path) -> Result<Lines, SweepError> {
        let path = folder.join(RUNS_FILE);
        let file = crate::io::open_regular(&path)
            .map_err(|e| refuse(&path, format!("cannot read it: {e}")))?;
        Ok(Lines {
            path,
            reader: std::io::BufReader::new(file),
            line: Vec::new(),
        })
    }

    /// The next whole line, newline included; `None` at the end.
    fn next(&mut self) -> Result<Option<&[u8]>, SweepError> {
        self.line.clear();
        self.reader
            .read_until(b'\n', &mut self.line)
            .map_err(|e| refuse(&self.path, format!("cannot read it: {e}")))?;
        match self.line.last() {
            None => Ok(None),
            Some(b'\n') => Ok(Some(&self.line)),
            Some(_) => Err(refuse(&self.path, "its last row is cut short")),
        }
    }
}

/// Merges the shards in `parts` (each a `<out>/<name>/` folder) into
/// `<out_dir>/<name>/`.
pub fn merge(parts: &[PathBuf], out_dir: &Path) -> Result<MergeOutcome, SweepError> {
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
    // one marker), and none of the parts
    let inputs: Vec<&Path> = parts.iter().map(|p| p.folder.as_path()).collect();
    crate::output::prepare_folder(
        &folder,
        &crate::output::Owner::new(crate::output::Command::Sweep, &inputs),
    )?;
    let target = folder.join(RUNS_FILE);
    let mut out = AtomicFile::create(&target)?;
    let mut lines: Vec<Lines> = parts
        .iter()
        .map(|p| Lines::open(&p.folder))
        .collect::<Result<_, _>>()?;
    let params = base.parameters.len();
    let mut header: Option<Vec<u8>> = None;
    for l in &mut lines {
        let path = l.path.clone();
        let h = l
            .next()?
            .ok_or_else(|| refuse(&path, "it is empty"))?
            .to_vec();
        match &header {
            None => header = Some(h),
            Some(first) if *first != h => {
                return Err(refuse(&path, "its columns differ from the other parts'"));
            }
            Some(_) => {}
        }
    }
    let header = header.expect("at least one part");
    out.write_all(&header)
        .map_err(|e| OutputError::new(&target, e))?;
    let n = parts.len() as u64;
    let (mut ok, mut error) = (0u64, 0u64);
    for index in 0..total {
        let part = (index % n) as usize;
        let l = &mut lines[part];
        let path = l.path.clone();
        let shard = parts[part].shard;
        let line = l.next()?.ok_or_else(|| {
            refuse(
                &path,
                format!("shard {shard} ends before run {index}: the part is missing runs"),
            )
        })?;
        let record = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(line)
            .into_records()
            .next()
            .and_then(Result::ok)
            .ok_or_else(|| refuse(&path, format!("the row of run {index} is not a CSV row")))?;
        if record.get(0) != Some(index.to_string().as_str()) {
            return Err(refuse(
                &path,
                format!(
                    "shard {shard} has run {} where run {index} belongs",
                    record.get(0).unwrap_or("")
                ),
            ));
        }
        match record.get(1 + params) {
            Some(OK) => ok += 1,
            Some(ERROR) => error += 1,
            other => {
                return Err(refuse(
                    &path,
                    format!("run {index}: status {other:?} is neither ok nor error"),
                ));
            }
        }
        out.write_all(line)
            .map_err(|e| OutputError::new(&target, e))?;
    }
    for (l, p) in lines.iter_mut().zip(&parts) {
        let path = l.path.clone();
        if l.next()?.is_some() {
            return Err(refuse(
                &path,
                format!("shard {} holds more rows than its runs", p.shard),
            ));
        }
    }
    out.commit()?;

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
    super::report::write(&folder, &summary)?;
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
    debug_assert!(folder.join(REPORT_FILE).exists());
    Ok(MergeOutcome { folder, summary })
}
