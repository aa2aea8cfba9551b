//! The file formats and the file system: everything the tool reads or
//! writes goes through here.
//!
//! - [`csv`]: the strict reader of time-history CSVs and the writers of
//!   our own; [`iso_mme`]: ISO/TS 13499 (ISO-MME) datasets, read and
//!   written; [`read_history`] and [`read_series`] pick one by the path.
//! - [`atomic`]: whole writes (files, sets of files, folders swapped into
//!   place, locks, stale temporaries); [`ownership`]: the marker rule that
//!   keeps the tool from replacing what it did not write.
//! - This file: the gate for what is read. Every file the tool reads is
//!   untrusted (see `SECURITY.md`): a scenario, a pulse table, a dataset's
//!   header and channel files, a sweep file, a sweep part's `runs.csv` and
//!   `summary.json`. Each is opened here, by [`open_regular`], so that a
//!   FIFO with no writer cannot hang a command, a device cannot stream
//!   without end, and a directory or a symlink loop is refused with its
//!   kind named rather than read; and the one hex form of a SHA-256 the
//!   files and fingerprints record ([`sha256_hex`], [`hex`]).

pub mod atomic;
/// Time-history CSVs, read and written.
pub mod csv;
pub mod iso_mme;
/// The ownership marker.
pub mod ownership;

pub use self::csv::{
    CsvError, CsvErrorKind, CsvHistory, CsvSeries, CsvTime, MAX_CSV_BYTES, PanelCsv, Shortest,
    panel_csv_header, read_csv, read_csv_from, read_csv_timed, read_csv_with_sha256, write_row,
};
pub use atomic::{
    AtomicFile, FAULT_ENV, Lock, OnError, OutputError, StagedFile, prepare_folder, remove_files,
    remove_stale_temporaries, replace_folder, write_atomic, write_set,
};
pub use iso_mme::{MmeError, MmeErrorKind, StatedClass};
pub use ownership::{Claim, Command, MARKER_FILE, Owner, claim, claim_file, not_an_input};

use std::fs::File;
use std::io::Read;
use std::path::Path;

/// The most a `summary.json` the tool reads back (a sweep part's, at a
/// merge or a resume) may hold: far above what a sweep writes.
pub const MAX_SUMMARY_BYTES: u64 = 64 << 20;

/// Opens `path` for reading if, and only if, it is a regular file (a
/// symlink to one is followed). Never blocks: the open is non-blocking, so
/// a FIFO with no writer is seen for what it is instead of waiting for one.
///
/// A FIFO, socket, device or directory gives an
/// [`std::io::ErrorKind::InvalidInput`] error that names its kind.
pub fn open_regular(path: &Path) -> std::io::Result<File> {
    let file = open_nonblocking(path)?;
    let kind = file.metadata()?.file_type();
    if kind.is_file() {
        OPENED.with(|o| {
            if let Some(list) = o.borrow_mut().as_mut() {
                list.push(path.to_owned());
            }
        });
        return Ok(file);
    }
    Err(std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        format!(
            "it is {}, not a regular file: only regular files are read",
            describe(&kind)
        ),
    ))
}

#[cfg(unix)]
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt as _;
    // O_NONBLOCK makes opening a FIFO return at once; on a regular file it
    // changes nothing (reads of regular files never block in that sense).
    std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(rustix::fs::OFlags::NONBLOCK.bits() as i32)
        .open(path)
}

#[cfg(not(unix))]
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    File::open(path)
}

thread_local! {
    /// The files [`open_regular`] opened on this thread inside
    /// [`recording_opens`]; `None` outside it.
    static OPENED: std::cell::RefCell<Option<Vec<std::path::PathBuf>>> =
        const { std::cell::RefCell::new(None) };
}

/// Bytes as lower-case hex, two digits each: how every digest the tool
/// records is written.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The SHA-256 of `bytes` in lower-case hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest as _;
    hex(&sha2::Sha256::digest(bytes))
}

/// Runs `f` and lists the regular files it opened through this module on
/// this thread, in order (a sweep's fingerprint covers every file its base
/// scenario reads: the scenario, a pulse table, a dataset's files).
pub fn recording_opens<T>(f: impl FnOnce() -> T) -> (T, Vec<std::path::PathBuf>) {
    let outer = OPENED.with(|o| o.borrow_mut().replace(Vec::new()));
    let value = f();
    let opened = OPENED.with(|o| {
        let mut o = o.borrow_mut();
        let inner = std::mem::replace(&mut *o, outer).unwrap_or_default();
        // an enclosing recording sees these files too
        if let Some(list) = o.as_mut() {
            list.extend(inner.iter().cloned());
        }
        inner
    });
    (value, opened)
}

/// What a file that is not regular is, in words for an error message.
fn describe(kind: &std::fs::FileType) -> &'static str {
    if kind.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        if kind.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if kind.is_socket() {
            return "a socket";
        }
        if kind.is_char_device() {
            return "a character device";
        }
        if kind.is_block_device() {
            return "a block device";
        }
    }
    "not a regular file"
}

/// Reads a regular file of at most `cap` bytes whole. A larger file is
/// refused by its size before anything is read (a sparse 10 GB file costs
/// nothing), and the read itself stops one byte past the cap in case the
/// file grows meanwhile.
pub fn read_capped(path: &Path, cap: u64) -> std::io::Result<Vec<u8>> {
    let file = open_regular(path)?;
    let too_large = || {
        std::io::Error::other(format!(
            "the file is larger than {cap} bytes, the most allowed"
        ))
    };
    if file.metadata()?.len() > cap {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    file.take(cap + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > cap {
        return Err(too_large());
    }
    Ok(bytes)
}

/// [`read_capped`] as UTF-8 text.
pub fn read_capped_text(path: &Path, cap: u64) -> std::io::Result<String> {
    String::from_utf8(read_capped(path, cap)?)
        .map_err(|_| std::io::Error::other("the file is not UTF-8 text"))
}

/// How [`read_series`] reads a file: the time column of a CSV, and the
/// channels of a dataset to load (empty: every channel on the first one's
/// time axis).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReadOptions {
    /// A CSV's time column.
    pub time: CsvTime,
    /// A dataset's channel codes to read.
    pub channels: Vec<String>,
}

/// A history file that cannot be read: a CSV's error or a dataset's.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The CSV history cannot be read.
    #[error(transparent)]
    Csv(#[from] CsvError),
    /// The ISO-MME dataset cannot be read.
    #[error(transparent)]
    Mme(#[from] MmeError),
}

impl ReadError {
    /// The rule broken, without the values.
    pub fn rule(&self) -> &'static str {
        match self {
            ReadError::Csv(e) => e.kind.rule(),
            ReadError::Mme(e) => e.kind.rule(),
        }
    }
}

/// What a column of a history states beyond its values.
#[derive(Clone, Debug, PartialEq)]
pub struct ColumnInfo {
    /// The unit as the file writes it (a dataset's `Unit` line, a CSV
    /// name's suffix as `g`, `m/s**2`, …); `None` for a CSV column without
    /// a unit suffix.
    pub unit_text: Option<String>,
    /// The filter class a dataset's channel states; `None` for a CSV
    /// column, which states none.
    pub class: Option<iso_mme::StatedClass>,
    /// The file that holds it: a dataset's channel file; `None` for a CSV
    /// column (the CSV is the series' file).
    pub file: Option<std::path::PathBuf>,
}

/// A history as its file states it: the values in the file's own units
/// (`series.units`: the unit of each column, `None` where unknown or not
/// stated), and what each column states.
#[derive(Clone, Debug, PartialEq)]
pub struct History {
    /// The values.
    pub series: CsvSeries,
    /// What each column states, in `series.columns` order.
    pub info: Vec<ColumnInfo>,
    /// Read from an ISO-MME dataset.
    pub dataset: bool,
}

impl History {
    /// What the column `name` states.
    pub fn info_of(&self, name: &str) -> Option<&ColumnInfo> {
        let i = self.series.names().position(|n| n == name)?;
        self.info.get(i)
    }

    /// The unit of `name` as written, for reports (`""` when none).
    pub fn unit_text(&self, name: &str) -> &str {
        self.info_of(name)
            .and_then(|i| i.unit_text.as_deref())
            .unwrap_or("")
    }
}

/// Reads a history as its file states it (see [`History`]): a dataset's
/// channels `options.channels` (every channel but the time channels when
/// empty, on one time axis), or a CSV whole.
pub fn read_history(path: &Path, options: &ReadOptions) -> Result<History, ReadError> {
    if iso_mme::is_dataset(path) {
        let mut dataset = iso_mme::Dataset::open(path)?;
        let codes = if options.channels.is_empty() {
            dataset.data_codes()
        } else {
            options.channels.clone()
        };
        let stated = dataset.read_stated(&codes)?;
        let info = stated
            .channels
            .iter()
            .map(|c| ColumnInfo {
                unit_text: Some(c.unit_text.clone()),
                class: Some(c.class.clone()),
                file: Some(c.file.clone()),
            })
            .collect();
        Ok(History {
            series: stated.series(),
            info,
            dataset: true,
        })
    } else {
        let series = read_csv_timed(path, &options.time)?;
        let info = series
            .units
            .iter()
            .map(|u| ColumnInfo {
                unit_text: u.map(|u| u.mme().to_owned()),
                class: None,
                file: None,
            })
            .collect();
        Ok(History {
            series,
            info,
            dataset: false,
        })
    }
}

/// The one entry point for reading a time history: an ISO-MME dataset
/// (a `.mme` file or its folder, see [`iso_mme`]) or a CSV.
pub fn read_series(path: &Path, options: &ReadOptions) -> Result<CsvSeries, ReadError> {
    if iso_mme::is_dataset(path) {
        Ok(iso_mme::read_dataset(path, &options.channels)?)
    } else {
        Ok(read_csv_timed(path, &options.time)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_files_open_and_others_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a.txt");
        std::fs::write(&file, "x").unwrap();
        assert!(open_regular(&file).is_ok());
        let e = open_regular(dir.path()).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput);
        assert!(e.to_string().contains("a directory"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_with_no_writer_is_refused_at_once() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("p");
        rustix::fs::mknodat(
            rustix::fs::CWD,
            &fifo,
            rustix::fs::FileType::Fifo,
            rustix::fs::Mode::from_raw_mode(0o600),
            0,
        )
        .unwrap();
        let e = open_regular(&fifo).unwrap_err();
        assert!(e.to_string().contains("FIFO"), "{e}");
        assert!(read_capped(Path::new("/dev/zero"), 10).is_err());
    }

    #[test]
    fn the_cap_is_judged_by_size_first() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("big");
        let f = File::create(&file).unwrap();
        f.set_len(10 * 1024 * 1024 * 1024).unwrap(); // sparse 10 GiB
        let e = read_capped(&file, 1 << 20).unwrap_err();
        assert!(e.to_string().contains("larger than"), "{e}");
    }
}
