//! Who may write an output: the marker rule.
//!
//! Every output folder holds a marker, [`MARKER_FILE`]
//! (`.occupant-output`), naming the command that wrote it. A folder is
//! written, replaced or cleared only if it is new, empty, or marked by the
//! same command (a sweep folder is marked `sweep` whether `sweep` or
//! `merge` wrote it: they are one format, the same bytes); a non-empty
//! folder without the marker, or
//! marked by another command, is refused with the command named. A folder
//! that is, or holds, one of the command's inputs is refused too
//! ([`claim`]). So the tool never replaces or deletes what it did not
//! write, and one command never replaces what another wrote.

use crate::history::OutputError;
use std::io::Read as _;
use std::path::{Path, PathBuf};

/// The marker file of an output folder: the name of the command that wrote
/// it, on one line.
pub const MARKER_FILE: &str = ".occupant-output";

/// The most a marker file may hold (it holds one command name).
pub(super) const MAX_MARKER_BYTES: u64 = 256;

/// The command that writes an output folder, as its marker records it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    /// `run`.
    Run,
    /// `check`.
    Check,
    /// `compare`.
    Compare,
    /// `filter`.
    Filter,
    /// `sweep`, and `merge`, which writes the same folder.
    Sweep,
}

impl Command {
    /// Every command that writes a folder.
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
    /// The command writing.
    pub command: Command,
    /// The files and folders it reads.
    pub inputs: &'a [&'a Path],
}

impl<'a> Owner<'a> {
    /// `command`, reading `inputs`.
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

/// How a folder is written: replaced whole
/// ([`replace_folder`](super::atomic::replace_folder): its own entry is
/// swapped, so a symbolic link there is refused rather than replaced), or
/// written into where it is (a check's, a comparison's or a
/// sweep's folder: a symbolic link to a folder is followed).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Claim {
    /// Replaced whole: its own entry is swapped.
    Replace,
    /// Written into where it is.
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
