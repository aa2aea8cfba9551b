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
//! - **Ownership**: a folder is replaced or cleared only if the tool wrote
//!   it (see [`super::ownership`]).
//!
//! The mechanisms are crates' and std's, not our own system calls: the
//! temporaries are created exclusively and removed on drop by `tempfile`
//! (with our names, `rand_bytes(0)`, which the stale-temporary clean-up
//! reads, and the permissions of a plain create), the lock is
//! [`File::try_lock`] (an exclusive `flock` on Linux), and the exchange and
//! the process check are `rustix`'s safe `renameat_with` and
//! `test_kill_process`. What is ours is the rule: which names, which
//! order, what is kept on failure.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use tempfile::{NamedTempFile, TempPath};

pub use crate::history::OutputError;

use super::ownership::{Claim, MARKER_FILE, Owner, claim};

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
    writer: Option<BufWriter<NamedTempFile>>,
}

/// Creates `.<name>.<pid>.tmp` beside `target`, exclusively (a leftover of
/// this very process under that name, from an earlier call that failed
/// half-way, is removed first), with the permissions a plain create gives.
fn create_temporary(target: &Path) -> std::io::Result<NamedTempFile> {
    let name = file_name_of(target);
    let prefix = format!(".{name}.{}", std::process::id());
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    // `make_in` with our own open keeps the operating system's error
    // as it is (no temporary's name in it) and the usual 0o666 & umask mode.
    let create = || {
        tempfile::Builder::new()
            .prefix(&prefix)
            .suffix(".tmp")
            .rand_bytes(0)
            .make_in(dir, |path| {
                std::fs::OpenOptions::new()
                    .write(true)
                    .create_new(true)
                    .open(path)
            })
    };
    match create() {
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            std::fs::remove_file(temporary_beside(target, "tmp"))?;
            create()
        }
        other => other,
    }
}

impl AtomicFile {
    /// Starts writing `target` under its temporary name beside it.
    pub fn create(target: &Path) -> Result<AtomicFile, OutputError> {
        // The error names the path the user gave, not the temporary (a
        // missing folder is the target's problem; the user never named
        // `.<file>.<pid>.tmp`).
        let file = create_temporary(target).map_err(|e| OutputError::new(target, e))?;
        Ok(AtomicFile {
            target: target.to_owned(),
            writer: Some(BufWriter::new(file)),
        })
    }

    /// The final path (not the temporary's).
    pub fn path(&self) -> &Path {
        &self.target
    }

    /// Flushes and syncs the file, still under its temporary name.
    pub fn stage(mut self) -> Result<StagedFile, OutputError> {
        let writer = self.writer.take().expect("not yet staged");
        // On failure the temporary is removed when the error drops it.
        let file = writer
            .into_inner()
            .map_err(|e| OutputError::new(&self.target, e.into_error()))?;
        if let Some(e) = injected_fault("write", &file_name_of(&self.target)) {
            return Err(OutputError::new(&self.target, e));
        }
        file.as_file()
            .sync_all()
            .map_err(|e| OutputError::new(&self.target, e))?;
        Ok(StagedFile {
            target: std::mem::take(&mut self.target),
            temp: file.into_temp_path(),
        })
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

/// A whole file, synced under its temporary name, waiting to be renamed
/// into place; dropped uncommitted, it is deleted.
pub struct StagedFile {
    target: PathBuf,
    temp: TempPath,
}

impl StagedFile {
    /// Renames the file into place; returns its final path. On failure the
    /// temporary is removed.
    pub fn commit(self) -> Result<PathBuf, OutputError> {
        // the error hands back the temporary, which is deleted as it drops
        self.temp
            .persist(&self.target)
            .map_err(|e| OutputError::new(&self.target, e.error))?;
        Ok(self.target)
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

/// `Ok(false)` when another open file holds the lock (an exclusive
/// `flock` on Linux, as [`File::try_lock`] takes it).
// `File::try_lock` is std since 1.89; the `rust-version` in Cargo.toml
// (1.86) is below the true minimum (the locked dependencies need 1.90), which
// issue 22 corrects separately.
#[allow(clippy::incompatible_msrv)]
fn try_lock(file: &File) -> std::io::Result<bool> {
    match file.try_lock() {
        Ok(()) => Ok(true),
        Err(std::fs::TryLockError::WouldBlock) => Ok(false),
        // A file system without locks (some network mounts), or a platform
        // without them: go on unlocked; each folder is still replaced whole.
        Err(std::fs::TryLockError::Error(e)) if locks_unsupported(&e) => Ok(true),
        Err(std::fs::TryLockError::Error(e)) => Err(e),
    }
}

/// The errors with which a platform or file system says it has no locks.
fn locks_unsupported(e: &std::io::Error) -> bool {
    #[cfg(unix)]
    {
        use rustix::io::Errno;
        if matches!(
            Errno::from_io_error(e),
            Some(Errno::NOLCK | Errno::NOSYS | Errno::OPNOTSUPP)
        ) {
            return true;
        }
    }
    e.kind() == std::io::ErrorKind::Unsupported
}

/// Whether a process with this id exists (a zombie counts until reaped).
#[cfg(unix)]
fn process_alive(pid: u32) -> bool {
    let Some(pid) = i32::try_from(pid)
        .ok()
        .and_then(rustix::process::Pid::from_raw)
    else {
        return true; // not a pid this system hands out: leave it alone
    };
    // signal 0: only asks whether the process exists (EPERM: it does, as
    // someone else's)
    !matches!(
        rustix::process::test_kill_process(pid),
        Err(rustix::io::Errno::SRCH)
    )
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

/// Makes `folder` ready to be written where it is (the folder of a check,
/// a comparison, a sweep, a merge): refused by the ownership rule
/// ([`claim`]), else created if missing and marked as `owner`'s.
pub fn prepare_folder(folder: &Path, owner: &Owner<'_>) -> Result<(), OutputError> {
    claim(folder, owner, Claim::InPlace)?;
    std::fs::create_dir_all(folder).map_err(|e| OutputError::new(folder, e))?;
    mark(folder, owner)
}

/// Writes the marker of `owner` into `folder`.
fn mark(folder: &Path, owner: &Owner<'_>) -> Result<(), OutputError> {
    write_atomic(
        &folder.join(MARKER_FILE),
        format!("{}\n", owner.command.name()).as_bytes(),
    )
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
    let temp_path = temporary_beside(folder, "tmp");
    // A leftover of this very process (an earlier call that panicked).
    remove_path(&temp_path).map_err(|e| OutputError::new(&temp_path, e))?;
    // Removed with everything in it when dropped, unless swapped into
    // place (so a failure or a panic leaves no trace).
    let temp = temp_folder(parent, name).map_err(|e| OutputError::new(&temp_path, e))?;
    mark(temp.path(), owner)?;
    match work(temp.path()) {
        Ok(value) => {
            sync_folder(temp.path());
            swap_into_place(temp.path(), folder).map_err(|e| OutputError::new(folder, e))?;
            // its name now holds nothing (the old folder was removed)
            let _ = temp.keep();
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

/// Creates the empty folder `.<name>.<pid>.tmp` in `parent`, exclusively,
/// with the permissions a plain `create_dir` gives.
fn temp_folder(parent: &Path, name: &str) -> std::io::Result<tempfile::TempDir> {
    let prefix = format!(".{name}.{}", std::process::id());
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp").rand_bytes(0);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        builder.permissions(std::fs::Permissions::from_mode(0o777));
    }
    builder.tempdir_in(parent)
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
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    Ok(renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE)?)
}

#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> std::io::Result<()> {
    Err(std::io::Error::from(std::io::ErrorKind::Unsupported))
}

/// The errors with which a kernel or file system says it cannot exchange.
fn exchange_unsupported(e: &std::io::Error) -> bool {
    #[cfg(target_os = "linux")]
    {
        use rustix::io::Errno;
        if let Some(code) = Errno::from_io_error(e) {
            return [Errno::INVAL, Errno::NOSYS, Errno::OPNOTSUPP, Errno::PERM].contains(&code);
        }
    }
    e.kind() == std::io::ErrorKind::Unsupported
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::ownership::Command;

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

    /// The temporaries keep their documented names (`.<name>.<pid>.tmp`,
    /// which the stale-temporary clean-up reads) and the outputs the
    /// permissions a plain create gives (tempfile's default is owner-only).
    #[cfg(unix)]
    #[test]
    fn temporaries_keep_their_names_and_outputs_their_permissions() {
        use std::os::unix::fs::PermissionsExt as _;
        let dir = tempfile::tempdir().unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        let plain_file = dir.path().join("plain");
        File::create(&plain_file).unwrap();
        let plain_dir = dir.path().join("plain_dir");
        std::fs::create_dir(&plain_dir).unwrap();

        let target = dir.path().join("a.csv");
        let file = AtomicFile::create(&target).unwrap();
        let temp = dir
            .path()
            .join(format!(".a.csv.{}.tmp", std::process::id()));
        assert!(temp.is_file(), "{:?}", names(dir.path()));
        file.commit().unwrap();
        assert_eq!(mode(&target), mode(&plain_file));

        let folder = dir.path().join("case");
        replace_folder::<_, OutputError>(&folder, &RUN, OnError::KeepOld, |f| {
            assert_eq!(
                f.file_name().unwrap().to_str().unwrap(),
                format!(".case.{}.tmp", std::process::id())
            );
            Ok(())
        })
        .unwrap();
        assert_eq!(mode(&folder), mode(&plain_dir));
    }

    /// A temporary of this very process left by an earlier write that
    /// failed half-way does not block the next write of the same file.
    #[test]
    fn a_leftover_temporary_of_this_process_is_written_over() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("a.csv");
        let temp = dir
            .path()
            .join(format!(".a.csv.{}.tmp", std::process::id()));
        std::fs::write(&temp, "half").unwrap();
        write_atomic(&target, b"new").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        assert_eq!(names(dir.path()), ["a.csv"]);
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
