//! Writing outputs so that what a reader finds is whole and current.
//!
//! - **Files** are written to a temporary sibling (`.<file>.<pid>.tmp`) and
//!   renamed into place on success ([`AtomicFile`], [`write_atomic`]).
//! - **Sets of files** that must agree (the four reports of a check) are
//!   staged in full, then renamed one after the other; if any rename fails,
//!   the ones already renamed are removed again: all of the set or none
//!   ([`write_set`]).
//! - **Folders** (a run's `<out>/<name>/`) are built whole under a
//!   temporary name beside them, `<out>/.<name>.<pid>.tmp/`, and swapped
//!   into place when complete ([`replace_folder`]). On Linux the swap is one
//!   atomic `renameat2(RENAME_EXCHANGE)`; where that is not supported it is
//!   two renames (the old folder aside to `<out>/.<name>.<pid>.old`, the new
//!   one in), between which, for the time of one system call, `<name>/` does
//!   not exist. Either way a reader sees the old folder or the new one,
//!   never a mixture, and a failed or interrupted run leaves the old one as
//!   it was.
//! - **Locks**: a folder is replaced only by the holder of
//!   `<out>/.<name>.lock` (an advisory `flock`, taken without waiting). A
//!   second writer of the same folder is refused with a message naming the
//!   lock. The kernel releases the lock when its holder exits, however it
//!   exits, so a dead process never blocks a later run. On a file system
//!   without locks the writer goes on unlocked. Lock files are empty
//!   and stay in place (removing them would race with a process about to
//!   lock them).
//! - **Stale temporaries**: a process killed while writing leaves its
//!   temporaries (`.<name>.<pid>.tmp`, `.<name>.<pid>.old`, files or
//!   folders) in `<out>`. Any later run or check into the same `<out>`
//!   removes those whose `<pid>` is not a live process; a live process's
//!   are left alone, and so is anything not named that way.
//! - **Ownership**: every output folder holds a marker, [`MARKER_FILE`]
//!   (`.occupant-output`), naming the command that wrote it. A folder is
//!   written, replaced or cleared only if it is new, empty, or marked by the
//!   same command (a sweep folder is marked `sweep` whether `sweep` or
//!   `merge` wrote it: they are one format, the same bytes); a non-empty
//!   folder without the marker, or
//!   marked by another command, is refused with the command named. A folder
//!   that is, or holds, one of the command's inputs is refused too
//!   ([`claim`]). So the tool never replaces or deletes what it did not
//!   write, and one command never replaces what another wrote.

use std::fs::File;
use std::io::{BufWriter, Read as _, Write};
use std::path::{Path, PathBuf};

/// An output that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{path}: cannot write: {source}")]
pub struct OutputError {
    pub path: PathBuf,
    #[source]
    pub source: std::io::Error,
}

impl OutputError {
    pub fn new(path: &Path, source: std::io::Error) -> OutputError {
        OutputError {
            path: path.to_owned(),
            source,
        }
    }
}

/// The environment variable of the fault hook, for the tests: a
/// comma-separated list of `write:<file name>` (the file fails to be
/// written, as on a full disk) and `swap:<folder name>` (the folder fails to
/// be swapped into place). Release builds keep it, since the test suite runs
/// on the release build; it can only make a write fail, with a message that
/// says it was simulated.
pub const FAULT_ENV: &str = "OCCUPANT_TEST_FAULT";

fn injected_fault(kind: &str, name: &str) -> Option<std::io::Error> {
    let spec = std::env::var(FAULT_ENV).ok()?;
    let wanted = format!("{kind}:{name}");
    spec.split(',').any(|s| s.trim() == wanted).then(|| {
        std::io::Error::other(format!(
            "no space left on device (simulated: {FAULT_ENV}={wanted})"
        ))
    })
}

fn file_name_of(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The temporary name of `target` for this process: `.<name>.<pid>.<suffix>`
/// beside it.
fn temporary_beside(target: &Path, suffix: &str) -> PathBuf {
    target.with_file_name(format!(
        ".{}.{}.{suffix}",
        file_name_of(target),
        std::process::id()
    ))
}

/// A file being written under a temporary name; [`AtomicFile::commit`]
/// renames it to its final name, dropping it uncommitted deletes it.
pub struct AtomicFile {
    target: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    pub fn create(target: &Path) -> Result<AtomicFile, OutputError> {
        let temp = temporary_beside(target, "tmp");
        // The error names the path the user gave, not the temporary (a
        // missing folder is the target's problem; the user never named
        // `.<file>.<pid>.tmp`).
        let file = File::create(&temp).map_err(|e| OutputError::new(target, e))?;
        Ok(AtomicFile {
            target: target.to_owned(),
            temp,
            writer: Some(BufWriter::new(file)),
        })
    }

    pub fn path(&self) -> &Path {
        &self.target
    }

    /// Flushes and syncs the file, still under its temporary name.
    pub fn stage(mut self) -> Result<StagedFile, OutputError> {
        let writer = self.writer.take().expect("not yet staged");
        // From here the temporary belongs to the staged file (or is removed
        // below on failure).
        let staged = StagedFile {
            target: self.target.clone(),
            temp: self.temp.clone(),
            armed: true,
        };
        let file = writer
            .into_inner()
            .map_err(|e| OutputError::new(&self.target, e.into_error()))?;
        if let Some(e) = injected_fault("write", &file_name_of(&self.target)) {
            return Err(OutputError::new(&self.target, e));
        }
        file.sync_all()
            .map_err(|e| OutputError::new(&self.target, e))?;
        Ok(staged)
    }

    /// Flushes, syncs and renames the file into place; on failure the
    /// temporary is removed and the old file, if any, is left as it was.
    pub fn commit(self) -> Result<(), OutputError> {
        self.stage()?.commit().map(|_| ())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer.as_mut().expect("not yet committed").write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.writer.as_mut().expect("not yet committed").flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// A whole file, synced under its temporary name, waiting to be renamed
/// into place; dropped uncommitted, it is deleted.
pub struct StagedFile {
    target: PathBuf,
    temp: PathBuf,
    armed: bool,
}

impl StagedFile {
    /// Renames the file into place; returns its final path. On failure the
    /// temporary is removed.
    pub fn commit(mut self) -> Result<PathBuf, OutputError> {
        std::fs::rename(&self.temp, &self.target).map_err(|e| OutputError::new(&self.target, e))?;
        self.armed = false;
        Ok(std::mem::take(&mut self.target))
    }
}

impl Drop for StagedFile {
    fn drop(&mut self) {
        if self.armed {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// Writes a whole file atomically.
pub fn write_atomic(target: &Path, contents: &[u8]) -> Result<(), OutputError> {
    let mut file = AtomicFile::create(target)?;
    file.write_all(contents)
        .map_err(|e| OutputError::new(target, e))?;
    file.commit()
}

/// Writes files that belong together into `dir`: every one is written and
/// synced under its temporary name first, then they are renamed into place
/// one after the other. If any fails, those already renamed are removed
/// again, so `dir` holds the whole new set or none of it (never part of the
/// new set beside part of an old one: remove the old set first with
/// [`remove_files`] if it must not survive a failure).
pub fn write_set(dir: &Path, files: &[(&str, &[u8])]) -> Result<(), OutputError> {
    let staged = files
        .iter()
        .map(|(name, contents)| {
            let target = dir.join(name);
            let mut file = AtomicFile::create(&target)?;
            file.write_all(contents)
                .map_err(|e| OutputError::new(&target, e))?;
            file.stage()
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut renamed = Vec::with_capacity(staged.len());
    for file in staged {
        match file.commit() {
            Ok(path) => renamed.push(path),
            Err(e) => {
                for path in renamed {
                    let _ = std::fs::remove_file(path);
                }
                return Err(e);
            }
        }
    }
    Ok(())
}

/// Removes the named files of `dir` that exist.
pub fn remove_files(dir: &Path, names: &[&str]) -> Result<(), OutputError> {
    for name in names {
        let path = dir.join(name);
        match std::fs::remove_file(&path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(OutputError::new(&path, e));
            }
            _ => {}
        }
    }
    Ok(())
}

/// Removes a file or a folder with everything in it; a missing path is not
/// an error.
fn remove_path(path: &Path) -> std::io::Result<()> {
    let result = match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => std::fs::remove_dir_all(path),
        Ok(_) => std::fs::remove_file(path),
        Err(e) => Err(e),
    };
    match result {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        other => other,
    }
}

/// Syncs a folder's entries to disk, where the platform allows it; a
/// failure only costs durability after a power loss, so it is not reported.
fn sync_folder(path: &Path) {
    if let Ok(dir) = File::open(path) {
        let _ = dir.sync_all();
    }
}

/// An advisory lock on a lock file, held until dropped (or until the
/// process ends, however it ends).
#[derive(Debug)]
pub struct Lock {
    _file: File,
}

impl Lock {
    /// Takes the lock `lock_file` without waiting. `guarded` is what it
    /// protects, for the message when another process holds it.
    pub fn acquire(lock_file: &Path, guarded: &Path) -> Result<Lock, OutputError> {
        let file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(lock_file)
            .map_err(|e| OutputError::new(lock_file, e))?;
        match try_lock(&file) {
            Ok(true) => Ok(Lock { _file: file }),
            Ok(false) => Err(OutputError::new(
                guarded,
                std::io::Error::new(
                    std::io::ErrorKind::WouldBlock,
                    format!(
                        "another occupant process is writing it now (it holds the lock {}); \
                         wait for it to finish, or use another --out",
                        lock_file.display()
                    ),
                ),
            )),
            Err(e) => Err(OutputError::new(lock_file, e)),
        }
    }
}

/// `Ok(false)` when another open file holds the lock.
#[cfg(unix)]
fn try_lock(file: &File) -> std::io::Result<bool> {
    use std::os::fd::AsRawFd;
    // SAFETY: flock on a file descriptor this `File` owns and keeps open.
    if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } == 0 {
        return Ok(true);
    }
    let e = std::io::Error::last_os_error();
    match e.raw_os_error() {
        _ if e.kind() == std::io::ErrorKind::WouldBlock => Ok(false),
        // A file system without locks (some network mounts): go on unlocked,
        // as without flock; each folder is still replaced whole.
        Some(code) if [libc::ENOLCK, libc::ENOSYS, libc::EOPNOTSUPP].contains(&code) => Ok(true),
        _ => Err(e),
    }
}

/// Without `flock`, no lock: concurrent writers are not refused (each
/// folder is still replaced whole).
#[cfg(not(unix))]
fn try_lock(_file: &File) -> std::io::Result<bool> {
    Ok(true)
}

/// Whether a process with this id exists (a zombie counts until reaped).
#[cfg(unix)]
fn process_alive(pid: u32) -> bool {
    let Ok(pid) = libc::pid_t::try_from(pid) else {
        return true; // not a pid this system hands out: leave it alone
    };
    if pid <= 0 {
        return true;
    }
    // SAFETY: signal 0 only checks that the process exists.
    if unsafe { libc::kill(pid, 0) } == 0 {
        return true;
    }
    std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
}

/// Without a way to ask, every process counts as alive: nothing is removed.
#[cfg(not(unix))]
fn process_alive(_pid: u32) -> bool {
    true
}

/// The base name and process id of a temporary's name,
/// `.<base>.<pid>.tmp` or `.<base>.<pid>.old`.
fn parse_temporary(file_name: &str) -> Option<(&str, u32)> {
    let rest = file_name.strip_prefix('.')?;
    let rest = rest
        .strip_suffix(".tmp")
        .or_else(|| rest.strip_suffix(".old"))?;
    let (base, pid) = rest.rsplit_once('.')?;
    if base.is_empty() || pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    Some((base, pid.parse().ok()?))
}

/// Removes the temporaries of dead processes in `dir` (see the module
/// documentation for the rule); only those of `base` when given. Returns
/// what it removed. Best effort: a temporary that cannot be removed now is
/// left for a later run.
pub fn remove_stale_temporaries(dir: &Path, base: Option<&str>) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut stale: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .filter(|e| {
            let name = e.file_name();
            let Some((b, pid)) = name.to_str().and_then(parse_temporary) else {
                return false;
            };
            base.is_none_or(|wanted| wanted == b) && !process_alive(pid)
        })
        .map(|e| e.path())
        .collect();
    stale.sort();
    stale.retain(|p| remove_path(p).is_ok());
    stale
}

/// The marker file of an output folder: the name of the command that wrote
/// it, on one line.
pub const MARKER_FILE: &str = ".occupant-output";

/// The most a marker file may hold (it holds one command name).
const MAX_MARKER_BYTES: u64 = 256;

/// The command that writes an output folder, as its marker records it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    Run,
    Check,
    Compare,
    Filter,
    /// `sweep`, and `merge`, which writes the same folder.
    Sweep,
}

impl Command {
    pub const ALL: [Command; 5] = [
        Command::Run,
        Command::Check,
        Command::Compare,
        Command::Filter,
        Command::Sweep,
    ];

    /// The command's name, as typed and as the marker holds it.
    pub fn name(self) -> &'static str {
        match self {
            Command::Run => "run",
            Command::Check => "check",
            Command::Compare => "compare",
            Command::Filter => "filter",
            Command::Sweep => "sweep",
        }
    }

    fn parse(text: &str) -> Option<Command> {
        Command::ALL.into_iter().find(|c| c.name() == text.trim())
    }
}

/// Who writes an output folder: the command, and the files and folders it
/// reads (which the folder must neither be nor hold).
#[derive(Clone, Copy, Debug)]
pub struct Owner<'a> {
    pub command: Command,
    pub inputs: &'a [&'a Path],
}

impl<'a> Owner<'a> {
    pub fn new(command: Command, inputs: &'a [&'a Path]) -> Owner<'a> {
        Owner { command, inputs }
    }
}

fn refused(folder: &Path, rule: String) -> OutputError {
    OutputError::new(
        folder,
        std::io::Error::new(std::io::ErrorKind::PermissionDenied, rule),
    )
}

/// The absolute, symlink-free form of `path`, which need not exist: its
/// deepest existing ancestor resolved, the rest appended.
fn resolved(path: &Path) -> PathBuf {
    let absolute = if path.is_absolute() {
        path.to_owned()
    } else {
        std::env::current_dir().unwrap_or_default().join(path)
    };
    let mut rest = Vec::new();
    let mut at = absolute.as_path();
    loop {
        if let Ok(real) = at.canonicalize() {
            return rest.into_iter().rev().fold(real, |p, c| p.join(c));
        }
        match (at.parent(), at.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_owned());
                at = parent;
            }
            _ => return absolute,
        }
    }
}

/// How a folder is written: replaced whole ([`replace_folder`]: its own
/// entry is swapped, so a symbolic link there is refused rather than
/// replaced), or written into where it is (a check's, a comparison's or a
/// sweep's folder: a symbolic link to a folder is followed).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Claim {
    Replace,
    InPlace,
}

/// The ownership rule (see the module documentation): `Ok` when `owner`
/// may write `folder`, else the refusal, naming the folder and the rule.
pub fn claim(folder: &Path, owner: &Owner<'_>, how: Claim) -> Result<(), OutputError> {
    let command = owner.command.name();
    not_an_input(folder, owner)?;
    let meta = match std::fs::symlink_metadata(folder) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(OutputError::new(folder, e)),
    };
    let meta = if meta.file_type().is_symlink() {
        if how == Claim::Replace {
            return Err(refused(
                folder,
                "it is a symbolic link: occupant replaces only folders it wrote, never a link; remove it or choose another output folder".to_owned(),
            ));
        }
        std::fs::metadata(folder).map_err(|e| OutputError::new(folder, e))?
    } else {
        meta
    };
    if !meta.is_dir() {
        return Err(refused(
            folder,
            format!(
                "it exists and is not a folder: occupant {command} writes a folder there and replaces nothing it did not write; choose another output folder"
            ),
        ));
    }
    let mut entries = std::fs::read_dir(folder).map_err(|e| OutputError::new(folder, e))?;
    if entries.next().is_none() {
        return Ok(());
    }
    let marker = folder.join(MARKER_FILE);
    let written_by = match crate::io::read_capped_text(&marker, MAX_MARKER_BYTES) {
        Ok(text) => Command::parse(&text).ok_or_else(|| {
            refused(
                folder,
                format!(
                    "its marker {MARKER_FILE} names no occupant command ({:?}): occupant replaces or deletes only folders it wrote; choose another output folder",
                    text.trim().chars().take(40).collect::<String>()
                ),
            )
        })?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(refused(
                folder,
                format!(
                    "it is not empty and holds no {MARKER_FILE} marker, so occupant did not write it: occupant {command} replaces or deletes only folders it wrote; choose a new or empty folder"
                ),
            ));
        }
        Err(e) => {
            return Err(refused(
                folder,
                format!(
                    "its marker {MARKER_FILE} cannot be read ({e}): occupant replaces or deletes only folders it wrote; choose another output folder"
                ),
            ));
        }
    };
    if owner.command != written_by {
        return Err(refused(
            folder,
            format!(
                "it was written by `occupant {}` (its {MARKER_FILE} says so): one command never replaces what another wrote; give `occupant {command}` another output folder",
                written_by.name()
            ),
        ));
    }
    Ok(())
}

/// Refuses an output `target` (a file or a folder) that is, or holds, one
/// of `owner`'s inputs (symbolic links resolved).
pub fn not_an_input(target: &Path, owner: &Owner<'_>) -> Result<(), OutputError> {
    let here = resolved(target);
    for input in owner.inputs {
        let input_real = resolved(input);
        if input_real.starts_with(&here) {
            let what = if input_real == here { "is" } else { "holds" };
            return Err(refused(
                target,
                format!(
                    "it {what} the input {}: occupant {} never writes over, replaces or deletes one of its inputs; choose another output",
                    input.display(),
                    owner.command.name()
                ),
            ));
        }
    }
    Ok(())
}

/// Writes the marker of `owner` into `folder`.
fn mark(folder: &Path, owner: &Owner<'_>) -> Result<(), OutputError> {
    write_atomic(
        &folder.join(MARKER_FILE),
        format!("{}\n", owner.command.name()).as_bytes(),
    )
}

/// The ownership rule for a single output file, which carries no marker:
/// `Ok` when `target` does not exist, or is a regular file whose first line
/// is `first_line` (an earlier output of the same kind: a filtered CSV of
/// the same columns). Anything else there — a file the tool did not write,
/// a folder, a FIFO — is refused, naming it, so `-o` never replaces a
/// user's file.
pub fn claim_file(target: &Path, first_line: &[u8]) -> Result<(), OutputError> {
    let refuse = |why: String| {
        OutputError::new(
            target,
            std::io::Error::new(std::io::ErrorKind::AlreadyExists, why),
        )
    };
    match std::fs::symlink_metadata(target) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(OutputError::new(target, e)),
        Ok(_) => {}
    }
    let file = crate::io::open_regular(target).map_err(|e| {
        refuse(format!(
            "it exists and is not a file occupant wrote ({e}): occupant replaces only its own outputs; choose a new file"
        ))
    })?;
    let mut head = Vec::with_capacity(first_line.len() + 2);
    file.take(first_line.len() as u64 + 2)
        .read_to_end(&mut head)
        .map_err(|e| OutputError::new(target, e))?;
    let ours = head
        .strip_prefix(first_line)
        .is_some_and(|rest| rest.first() == Some(&b'\n') || rest.starts_with(b"\r\n"));
    if ours {
        Ok(())
    } else {
        Err(refuse(
            "it exists and its first line is not the header this command writes, so occupant did not write it: occupant replaces only its own outputs; choose a new file or remove it".to_owned(),
        ))
    }
}

/// Makes `folder` ready to be written where it is (the folder of a check,
/// a comparison, a sweep, a merge): refused by the ownership rule
/// ([`claim`]), else created if missing and marked as `owner`'s.
pub fn prepare_folder(folder: &Path, owner: &Owner<'_>) -> Result<(), OutputError> {
    claim(folder, owner, Claim::InPlace)?;
    std::fs::create_dir_all(folder).map_err(|e| OutputError::new(folder, e))?;
    mark(folder, owner)
}

/// What [`replace_folder`] does with the old folder when the work fails.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnError {
    /// Leave it as it was (`occupant run`: a failed run keeps the last good
    /// output).
    KeepOld,
    /// Remove it, so that nothing from an earlier run stands beside a report
    /// of this one (`occupant check`). Only done while holding the lock: a
    /// folder another process is writing is never touched.
    RemoveOld,
}

/// A folder being built under its temporary name; removed on drop unless
/// swapped into place (so a failure or a panic leaves no trace).
struct TempFolder {
    path: PathBuf,
    armed: bool,
}

impl Drop for TempFolder {
    fn drop(&mut self) {
        if self.armed {
            let _ = remove_path(&self.path);
        }
    }
}

/// Replaces `folder` as a whole by what `work` writes: `work` gets a fresh,
/// empty folder beside it (`.<name>.<pid>.tmp`), and when it succeeds that
/// folder takes the place of the old one (see the module documentation).
/// Holds `.<name>.lock` beside the folder throughout, and first removes
/// stale temporaries of the same name. When `work` fails, its folder is
/// removed and the old one kept or removed as `on_error` says. The old
/// folder must be `owner`'s ([`claim`]), checked under the lock; the new
/// one is marked as `owner`'s before `work` starts.
pub fn replace_folder<T, E: From<OutputError>>(
    folder: &Path,
    owner: &Owner<'_>,
    on_error: OnError,
    work: impl FnOnce(&Path) -> Result<T, E>,
) -> Result<T, E> {
    let name = folder.file_name().and_then(|n| n.to_str()).ok_or_else(|| {
        OutputError::new(
            folder,
            std::io::Error::other("the output folder needs a plain name"),
        )
    })?;
    let parent = match folder.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    // Judged first without the lock, so that a refused folder gets no lock
    // file beside it; then again under the lock, which decides.
    claim(folder, owner, Claim::Replace)?;
    std::fs::create_dir_all(parent).map_err(|e| OutputError::new(parent, e))?;
    let _lock = Lock::acquire(&parent.join(format!(".{name}.lock")), folder)?;
    claim(folder, owner, Claim::Replace)?;
    remove_stale_temporaries(parent, Some(name));
    let mut temp = TempFolder {
        path: temporary_beside(folder, "tmp"),
        armed: true,
    };
    // A leftover of this very process (an earlier call that panicked).
    remove_path(&temp.path).map_err(|e| OutputError::new(&temp.path, e))?;
    std::fs::create_dir(&temp.path).map_err(|e| OutputError::new(&temp.path, e))?;
    mark(&temp.path, owner)?;
    match work(&temp.path) {
        Ok(value) => {
            sync_folder(&temp.path);
            swap_into_place(&temp.path, folder).map_err(|e| OutputError::new(folder, e))?;
            temp.armed = false;
            sync_folder(parent);
            Ok(value)
        }
        Err(e) => {
            drop(temp);
            if on_error == OnError::RemoveOld {
                let _ = remove_path(folder);
            }
            Err(e)
        }
    }
}

/// Puts the whole folder `new` in the place of `folder` and removes the old
/// one. On failure `folder` is as it was and `new` still exists.
fn swap_into_place(new: &Path, folder: &Path) -> std::io::Result<()> {
    if let Some(e) = injected_fault("swap", &file_name_of(folder)) {
        return Err(e);
    }
    match exchange(new, folder) {
        // `new` now holds the old folder.
        Ok(()) => {
            let _ = remove_path(new);
            return Ok(());
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            // No old folder: one rename. (A plain rename cannot replace a
            // folder that has files, so a racing creator makes this fail.)
            return std::fs::rename(new, folder);
        }
        Err(e) if !exchange_unsupported(&e) => return Err(e),
        Err(_) => {}
    }
    swap_by_renames(new, folder)
}

/// The portable swap: the old folder aside, the new one in, the old one
/// removed. Between the two renames, for the time of one system call,
/// `folder` does not exist. On failure `folder` is put back.
fn swap_by_renames(new: &Path, folder: &Path) -> std::io::Result<()> {
    let aside = temporary_beside(folder, "old");
    remove_path(&aside)?;
    let moved = match std::fs::rename(folder, &aside) {
        Ok(()) => true,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => false,
        Err(e) => return Err(e),
    };
    if let Err(e) = std::fs::rename(new, folder) {
        if moved {
            let _ = std::fs::rename(&aside, folder);
        }
        return Err(e);
    }
    if moved {
        // If this fails, the `.old` folder is a stale temporary for a later run.
        let _ = remove_path(&aside);
    }
    Ok(())
}

/// Swaps two paths atomically (`renameat2(RENAME_EXCHANGE)`).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let a = CString::new(a.as_os_str().as_bytes())?;
    let b = CString::new(b.as_os_str().as_bytes())?;
    // SAFETY: two NUL-terminated paths that outlive the call.
    let r = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            a.as_ptr(),
            libc::AT_FDCWD,
            b.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> std::io::Result<()> {
    Err(std::io::Error::from(std::io::ErrorKind::Unsupported))
}

/// The errors with which a kernel or file system says it cannot exchange.
fn exchange_unsupported(e: &std::io::Error) -> bool {
    #[cfg(target_os = "linux")]
    if let Some(code) = e.raw_os_error() {
        return [libc::EINVAL, libc::ENOSYS, libc::EOPNOTSUPP, libc::EPERM].contains(&code);
    }
    e.kind() == std::io::ErrorKind::Unsupported
}

#[cfg(test)]
mod tests {
    use super::*;

    const RUN: Owner<'static> = Owner {
        command: Command::Run,
        inputs: &[],
    };

    fn names(dir: &Path) -> Vec<String> {
        let mut n: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        n.sort();
        n
    }

    #[test]
    fn uncommitted_file_leaves_nothing_and_keeps_the_old_one() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("a.csv");
        std::fs::write(&target, "good").unwrap();
        {
            let mut f = AtomicFile::create(&target).unwrap();
            f.write_all(b"half").unwrap();
        }
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "good");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn committed_file_replaces_the_old_one() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("a.csv");
        std::fs::write(&target, "old").unwrap();
        write_atomic(&target, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    /// Regression: a rename that failed left its `.tmp` behind.
    #[test]
    fn a_failed_rename_removes_its_temporary() {
        let dir = tempfile::tempdir().unwrap();
        // a folder in the way: renaming a file onto it fails
        std::fs::create_dir(dir.path().join("a.csv")).unwrap();
        std::fs::write(dir.path().join("a.csv/keep"), "x").unwrap();
        assert!(write_atomic(&dir.path().join("a.csv"), b"new").is_err());
        assert_eq!(names(dir.path()), ["a.csv"], "no temporary left");
    }

    #[test]
    fn a_set_is_written_whole_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        write_set(dir.path(), &[("a", b"1"), ("b", b"2")]).unwrap();
        assert_eq!(names(dir.path()), ["a", "b"]);
        // the second rename fails: the first file of the set is removed again
        std::fs::remove_file(dir.path().join("a")).unwrap();
        std::fs::remove_file(dir.path().join("b")).unwrap();
        std::fs::create_dir(dir.path().join("b")).unwrap();
        std::fs::write(dir.path().join("b/in_the_way"), "x").unwrap();
        assert!(write_set(dir.path(), &[("a", b"1"), ("b", b"2")]).is_err());
        assert_eq!(names(dir.path()), ["b"], "neither file of the set");
    }

    /// Regression: files were renamed into place one at a time, so a failure
    /// part-way (a full disk at `summary.json`) left new files beside old.
    #[test]
    fn a_failed_build_keeps_the_old_folder_whole() {
        let dir = tempfile::tempdir().unwrap();
        let folder = dir.path().join("case");
        replace_folder::<_, OutputError>(&folder, &RUN, OnError::KeepOld, |f| {
            write_atomic(&f.join("a.csv"), b"old a")?;
            write_atomic(&f.join("summary.json"), b"old summary")
        })
        .unwrap();
        let result = replace_folder::<(), OutputError>(&folder, &RUN, OnError::KeepOld, |f| {
            write_atomic(&f.join("a.csv"), b"new a")?;
            Err(OutputError::new(
                &f.join("summary.json"),
                std::io::Error::other("disk full"),
            ))
        });
        assert!(result.is_err());
        assert_eq!(std::fs::read(folder.join("a.csv")).unwrap(), b"old a");
        assert_eq!(names(&folder), [MARKER_FILE, "a.csv", "summary.json"]);
        assert_eq!(names(dir.path()), [".case.lock", "case"], "no temporary");
        // with RemoveOld the old folder goes too
        let result = replace_folder::<(), OutputError>(&folder, &RUN, OnError::RemoveOld, |f| {
            Err(OutputError::new(f, std::io::Error::other("diverged")))
        });
        assert!(result.is_err());
        assert_eq!(names(dir.path()), [".case.lock"]);
    }

    #[test]
    fn a_replaced_folder_holds_only_the_new_files() {
        let dir = tempfile::tempdir().unwrap();
        let folder = dir.path().join("case");
        std::fs::create_dir(&folder).unwrap();
        std::fs::write(folder.join(MARKER_FILE), "run\n").unwrap();
        std::fs::write(folder.join("stale.svg"), "old").unwrap();
        replace_folder::<_, OutputError>(&folder, &RUN, OnError::KeepOld, |f| {
            write_atomic(&f.join("new.csv"), b"new")
        })
        .unwrap();
        assert_eq!(names(&folder), [MARKER_FILE, "new.csv"]);
        assert_eq!(names(dir.path()), [".case.lock", "case"]);
    }

    #[test]
    fn the_portable_swap_also_replaces_the_folder_whole() {
        // what runs where the atomic exchange is not supported
        let dir = tempfile::tempdir().unwrap();
        let folder = dir.path().join("case");
        let new = dir.path().join("new");
        std::fs::create_dir(&new).unwrap();
        std::fs::write(new.join("first"), "y").unwrap();
        swap_by_renames(&new, &folder).unwrap();
        assert_eq!(names(&folder), ["first"], "into a missing folder");
        std::fs::create_dir(&new).unwrap();
        std::fs::write(new.join("second"), "z").unwrap();
        swap_by_renames(&new, &folder).unwrap();
        assert_eq!(names(&folder), ["second"], "over an old folder");
        assert_eq!(names(dir.path()), ["case"], "the old one removed");
        // a failed second rename puts the old folder back
        let missing = dir.path().join("missing");
        assert!(swap_by_renames(&missing, &folder).is_err());
        assert_eq!(names(&folder), ["second"]);
        assert_eq!(names(dir.path()), ["case"]);
    }

    #[test]
    fn a_held_lock_refuses_a_second_writer_and_is_released_on_drop() {
        let dir = tempfile::tempdir().unwrap();
        let lock = dir.path().join(".case.lock");
        let first = Lock::acquire(&lock, &dir.path().join("case")).unwrap();
        let refused = Lock::acquire(&lock, &dir.path().join("case")).unwrap_err();
        let text = refused.to_string();
        assert!(
            text.contains("another occupant process") && text.contains(".case.lock"),
            "{text}"
        );
        drop(first);
        Lock::acquire(&lock, &dir.path().join("case")).unwrap();
    }

    #[test]
    fn temporaries_are_recognized_by_name() {
        assert_eq!(parse_temporary(".paper.123.tmp"), Some(("paper", 123)));
        assert_eq!(
            parse_temporary(".analytic.csv.77.tmp"),
            Some(("analytic.csv", 77))
        );
        assert_eq!(parse_temporary(".paper.9.old"), Some(("paper", 9)));
        for not in [
            "paper.123.tmp",
            ".paper.tmp",
            ".paper.12a.tmp",
            ".x.1.bak",
            "..1.tmp",
        ] {
            assert_eq!(parse_temporary(not), None, "{not}");
        }
    }

    #[test]
    fn only_temporaries_of_dead_processes_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        // a process that has exited and been reaped: its id is free
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let alive = std::process::id();
        let dead_dir = format!(".paper.{dead}.tmp");
        let dead_file = format!(".report.md.{dead}.tmp");
        let live_dir = format!(".paper.{alive}.tmp");
        for d in [&dead_dir, &live_dir] {
            std::fs::create_dir(dir.path().join(d)).unwrap();
            std::fs::write(dir.path().join(d).join("analytic.csv"), "x").unwrap();
        }
        std::fs::write(dir.path().join(&dead_file), "x").unwrap();
        std::fs::write(dir.path().join("notes.tmp"), "mine").unwrap();
        let removed = remove_stale_temporaries(dir.path(), Some("report.md"));
        assert_eq!(removed, [dir.path().join(&dead_file)], "only that base");
        let removed = remove_stale_temporaries(dir.path(), None);
        assert_eq!(removed, [dir.path().join(&dead_dir)]);
        assert_eq!(names(dir.path()), [live_dir, "notes.tmp".to_owned()]);
    }
}
