//! The one reader of time-history CSVs from elsewhere (tests, other codes,
//! our own outputs), for `compare`, `hic`, `filter` and anything else that
//! reads a history: validated, bounded in size, with errors that name the
//! file, the row and the column.
//!
//! What a history must be:
//! - at most [`MAX_CSV_BYTES`] bytes, text (no NUL byte);
//! - a header of unique, non-empty column names without control
//!   characters, one of them [`TIME_COLUMN`](crate::history::TIME_COLUMN);
//! - every row as many fields as the header;
//! - every field a finite number (no `nan`, no `inf`, nothing beyond
//!   ±1.8e308 such as `1e400`), the times strictly increasing;
//! - at least two rows of data.
//!
//! The error is [`CsvError`]: the file and a [`CsvErrorKind`] that says
//! which rule broke, where.
//!
//! The writers of our own histories are here too: [`CsvHistory`] (a
//! solver's history, one row per output time) and [`PanelCsv`] (each
//! panel's contact), both at round-trip float precision and renamed into
//! place only when complete ([`crate::io::AtomicFile`]).

use super::atomic::AtomicFile;
use crate::history::{Channel, HistorySink, OutputError, Sample, TIME_COLUMN, Unit, csv_header};
use std::io::Read;
use std::path::{Path, PathBuf};

/// The largest history read, in bytes: 64 MiB. A history at 10 kHz with
/// the 17 columns of our own outputs takes about 3.7 MB per simulated
/// second, so this holds about 17 s, far more than a crash event; beyond it
/// the input is almost certainly not a history (`/dev/zero`, a FIFO that
/// never ends), and reading on would only grow memory. Checked on the
/// file's metadata before reading and again while reading, so the values
/// held stay below 16 bytes per byte read (0.5 GiB at most, for rows as
/// short as `0,1`).
pub const MAX_CSV_BYTES: u64 = 64 * 1024 * 1024;

/// A history file that cannot be used: the file, and the rule it breaks.
#[derive(Debug, thiserror::Error)]
#[error("{}: {kind}", file.display())]
pub struct CsvError {
    /// The file read.
    pub file: PathBuf,
    /// The rule broken, and where.
    pub kind: CsvErrorKind,
}

/// Which rule a history breaks, and where. Rows count from 1 at the header,
/// so row 2 is the first row of data.
#[derive(Debug, thiserror::Error)]
pub enum CsvErrorKind {
    /// The file cannot be read.
    #[error("cannot read: {0}")]
    Io(#[source] std::io::Error),
    /// The file is larger than a history may be.
    #[error(
        "larger than the {limit} bytes a history may have (the file is {size} bytes): not a time history?"
    )]
    TooLarge { size: u64, limit: u64 },
    /// The file grew past the size limit while being read.
    #[error(
        "more than the {limit} bytes a history may have were read, and it goes on: not a time history?"
    )]
    TooLargeWhileReading { limit: u64 },
    /// The file holds a NUL byte (it is binary).
    #[error("byte {offset} is NUL: a CSV history is text")]
    Binary { offset: u64 },
    /// A row is not valid CSV.
    #[error("row {row}: {message}")]
    Syntax { row: u64, message: String },
    /// A field is not UTF-8.
    #[error("row {row}, column {column}: not UTF-8 text")]
    NotUtf8 { row: u64, column: usize },
    /// The header has no time column of that name.
    #[error("no `{name}` column in the header (name the time column with --time)")]
    NoTimeColumn { name: String },
    /// A header column has an empty name.
    #[error("header, column {column}: the column name is empty: every column needs a name")]
    EmptyName { column: usize },
    /// A header column's name holds a control character.
    #[error(
        "header, column {column}: the name {name:?} holds a control character: names must be printable"
    )]
    ControlCharacter { column: usize, name: String },
    /// Two header columns share a name.
    #[error(
        "header, column {second}: the name `{name}` is also column {first}: column names must be unique"
    )]
    DuplicateName {
        name: String,
        first: usize,
        second: usize,
    },
    /// A row's field count differs from the header's.
    #[error(
        "row {row} has {found} fields, the header has {expected}: every row needs one per column"
    )]
    Ragged {
        row: u64,
        found: usize,
        expected: usize,
    },
    /// A field is not a number.
    #[error("row {row}, column `{column}`: {value:?} is not a number")]
    NotANumber {
        row: u64,
        column: String,
        value: String,
    },
    /// A field is NaN or infinite.
    #[error(
        "row {row}, column `{column}`: {value:?} is not finite: NaN and infinities are refused (a history must hold measured or computed values)"
    )]
    NotFinite {
        row: u64,
        column: String,
        value: String,
    },
    /// A field overflows a 64-bit float.
    #[error("row {row}, column `{column}`: {value:?} overflows a 64-bit float (beyond ±1.8e308)")]
    Overflow {
        row: u64,
        column: String,
        value: String,
    },
    /// The time does not strictly increase.
    #[error(
        "row {row}: {column} = {value} does not increase (previous {previous}): times must strictly increase"
    )]
    TimeNotIncreasing {
        row: u64,
        column: String,
        value: f64,
        previous: f64,
    },
    /// Fewer than two rows of data.
    #[error("{rows} rows of data, fewer than the 2 a history needs")]
    TooFewRows { rows: usize },
    /// The header has no channel of that name.
    #[error("no channel `{name}` in the header (it has: {available})")]
    NoChannel { name: String, available: String },
    /// The time is not uniformly sampled.
    #[error(
        "row {row}: {TIME_COLUMN} = {value} is {step} s after the row before, not {dt} s: the time must be uniformly sampled"
    )]
    NotUniform {
        row: u64,
        value: f64,
        step: f64,
        dt: f64,
    },
}

impl CsvErrorKind {
    /// The rule broken, without the values: one name per kind of error (for
    /// counting which rules a test reached).
    pub fn rule(&self) -> &'static str {
        match self {
            CsvErrorKind::Io(_) => "io",
            CsvErrorKind::TooLarge { .. } => "too large",
            CsvErrorKind::TooLargeWhileReading { .. } => "too large while reading",
            CsvErrorKind::Binary { .. } => "binary",
            CsvErrorKind::Syntax { .. } => "syntax",
            CsvErrorKind::NotUtf8 { .. } => "not UTF-8",
            CsvErrorKind::NoTimeColumn { .. } => "no time column",
            CsvErrorKind::EmptyName { .. } => "empty name",
            CsvErrorKind::ControlCharacter { .. } => "control character in a name",
            CsvErrorKind::DuplicateName { .. } => "duplicate name",
            CsvErrorKind::Ragged { .. } => "ragged row",
            CsvErrorKind::NotANumber { .. } => "not a number",
            CsvErrorKind::NotFinite { .. } => "not finite",
            CsvErrorKind::Overflow { .. } => "overflow",
            CsvErrorKind::TimeNotIncreasing { .. } => "time does not increase",
            CsvErrorKind::TooFewRows { .. } => "too few rows",
            CsvErrorKind::NoChannel { .. } => "no such channel",
            CsvErrorKind::NotUniform { .. } => "not uniformly sampled",
        }
    }
}

/// A time history as read from a file (a CSV, or an ISO-MME dataset read
/// by [`super::iso_mme`]): the times in seconds, any columns, every value
/// finite.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvSeries {
    /// The file it came from, for messages.
    pub file: PathBuf,
    /// In seconds (a CSV's time column converted from its unit).
    pub times: Vec<f64>,
    /// Every column but the time, in header order.
    pub columns: Vec<(String, Vec<f64>)>,
    /// The unit each column's values are in, in `columns` order: for a CSV
    /// the unit its name's suffix says (`None` without one, the values as
    /// written); for a dataset the SI unit its values were converted to.
    pub units: Vec<Option<Unit>>,
}

/// The time column of a CSV: its name and the factor of its unit to
/// seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvTime {
    /// The column's name.
    pub name: String,
    /// The factor of its unit to seconds.
    pub to_s: f64,
}

impl Default for CsvTime {
    /// `t_s`, in seconds: our own outputs.
    fn default() -> Self {
        CsvTime {
            name: TIME_COLUMN.to_owned(),
            to_s: 1.0,
        }
    }
}

impl CsvTime {
    /// The column `name` in `unit` (`s` or `ms`), or when no unit is
    /// given, the unit its suffix says (`_ms`: ms, otherwise s).
    pub fn named(name: &str, unit_to_s: Option<f64>) -> CsvTime {
        let to_s = unit_to_s.unwrap_or(if name.ends_with("_ms") { 1e-3 } else { 1.0 });
        CsvTime {
            name: name.to_owned(),
            to_s,
        }
    }
}

/// Reads a history file (see the module's rules).
pub fn read_csv(path: &Path) -> Result<CsvSeries, CsvError> {
    read_csv_timed(path, &CsvTime::default())
}

/// Reads a history file whose time column is `time`.
pub fn read_csv_timed(path: &Path, time: &CsvTime) -> Result<CsvSeries, CsvError> {
    read_bounded(open_csv(path)?, path, MAX_CSV_BYTES, time)
}

/// A history file opened for reading: a regular file (through the gate),
/// its size first held to [`MAX_CSV_BYTES`].
fn open_csv(path: &Path) -> Result<std::fs::File, CsvError> {
    let error = |kind| CsvError {
        file: path.to_owned(),
        kind,
    };
    let file = crate::io::open_regular(path).map_err(|e| error(CsvErrorKind::Io(e)))?;
    let meta = file.metadata().map_err(|e| error(CsvErrorKind::Io(e)))?;
    if meta.is_file() && meta.len() > MAX_CSV_BYTES {
        return Err(error(CsvErrorKind::TooLarge {
            size: meta.len(),
            limit: MAX_CSV_BYTES,
        }));
    }
    Ok(file)
}

/// [`read_csv`], and the SHA-256 (lowercase hex) of exactly the bytes it
/// parsed: the same checks and errors, the bytes hashed as they are read,
/// so a digest always describes the series returned with it.
pub fn read_csv_with_sha256(path: &Path) -> Result<(CsvSeries, String), CsvError> {
    use sha2::Digest as _;
    /// A reader that hashes what passes through it.
    struct Hashing<R> {
        inner: R,
        hasher: sha2::Sha256,
    }
    impl<R: Read> Read for Hashing<R> {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            let n = self.inner.read(buf)?;
            self.hasher.update(&buf[..n]);
            Ok(n)
        }
    }
    let mut reader = Hashing {
        inner: open_csv(path)?,
        hasher: sha2::Sha256::new(),
    };
    // the parser reads to the end of the file it is given: every byte it
    // saw, and only those, went through the hasher
    let series = read_bounded(&mut reader, path, MAX_CSV_BYTES, &CsvTime::default())?;
    let digest = reader.hasher.finalize();
    Ok((series, crate::io::hex(&digest)))
}

/// Reads a history from any byte stream, at most [`MAX_CSV_BYTES`] of it;
/// `file` names it in errors.
pub fn read_csv_from(input: impl Read, file: &Path) -> Result<CsvSeries, CsvError> {
    read_bounded(input, file, MAX_CSV_BYTES, &CsvTime::default())
}

/// Why the bounded reader stopped: carried through the CSV parser as the
/// payload of an `io::Error`.
#[derive(Debug)]
enum Stop {
    TooLarge,
    Nul(u64),
}

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{self:?}")
    }
}

impl std::error::Error for Stop {}

/// A reader that fails once more than `limit` bytes have come, or at the
/// first NUL byte.
struct Bounded<R> {
    inner: R,
    read: u64,
    limit: u64,
}

impl<R: Read> Read for Bounded<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        // one byte beyond the limit tells "exactly at the limit" from "more"
        let room = (self.limit + 1).saturating_sub(self.read);
        let want = buf.len().min(usize::try_from(room).unwrap_or(usize::MAX));
        if want == 0 {
            return Err(std::io::Error::other(Stop::TooLarge));
        }
        let n = self.inner.read(&mut buf[..want])?;
        if let Some(k) = buf[..n].iter().position(|&b| b == 0) {
            return Err(std::io::Error::other(Stop::Nul(self.read + k as u64)));
        }
        self.read += n as u64;
        if self.read > self.limit {
            return Err(std::io::Error::other(Stop::TooLarge));
        }
        Ok(n)
    }
}

/// The kind of a CSV parser error, the bounded reader's stops unwrapped.
fn parse_error(e: csv::Error, row: u64, limit: u64) -> CsvErrorKind {
    if let csv::ErrorKind::Io(io) = e.kind()
        && let Some(stop) = io.get_ref().and_then(|s| s.downcast_ref::<Stop>())
    {
        return match stop {
            Stop::TooLarge => CsvErrorKind::TooLargeWhileReading { limit },
            Stop::Nul(offset) => CsvErrorKind::Binary { offset: *offset },
        };
    }
    let message = e.to_string();
    match e.into_kind() {
        csv::ErrorKind::Io(io) => CsvErrorKind::Io(io),
        _ => CsvErrorKind::Syntax { row, message },
    }
}

/// Parses a field: finite numbers only.
fn number(field: &[u8], row: u64, column: usize, name: &str) -> Result<f64, CsvErrorKind> {
    let text = std::str::from_utf8(field)
        .map_err(|_| CsvErrorKind::NotUtf8 {
            row,
            column: column + 1,
        })?
        .trim();
    let value: f64 = text.parse().map_err(|_| CsvErrorKind::NotANumber {
        row,
        column: name.to_owned(),
        value: text.to_owned(),
    })?;
    if value.is_finite() {
        return Ok(value);
    }
    // "nan", "inf", "infinity" written out, or a finite literal too large
    let lower = text.trim_start_matches(['+', '-']).to_ascii_lowercase();
    let spelled = lower.starts_with("nan") || lower.starts_with("inf");
    let (row, column, value) = (row, name.to_owned(), text.to_owned());
    Err(if spelled {
        CsvErrorKind::NotFinite { row, column, value }
    } else {
        CsvErrorKind::Overflow { row, column, value }
    })
}

/// The header's names, checked: unique, non-empty, printable, `t_s` among
/// them. Returns the names and the time column's index.
fn header_names(
    record: &csv::ByteRecord,
    time: &str,
) -> Result<(Vec<String>, usize), CsvErrorKind> {
    let mut names: Vec<String> = Vec::with_capacity(record.len());
    for (i, field) in record.iter().enumerate() {
        let name = std::str::from_utf8(field)
            .map_err(|_| CsvErrorKind::NotUtf8 {
                row: 1,
                column: i + 1,
            })?
            .trim()
            .to_owned();
        if name.is_empty() {
            return Err(CsvErrorKind::EmptyName { column: i + 1 });
        }
        if name.chars().any(char::is_control) {
            return Err(CsvErrorKind::ControlCharacter {
                column: i + 1,
                name,
            });
        }
        if let Some(first) = names.iter().position(|n| *n == name) {
            return Err(CsvErrorKind::DuplicateName {
                name,
                first: first + 1,
                second: i + 1,
            });
        }
        names.push(name);
    }
    let time = names
        .iter()
        .position(|h| h == time)
        .ok_or_else(|| CsvErrorKind::NoTimeColumn {
            name: time.to_owned(),
        })?;
    Ok((names, time))
}

fn read_bounded(
    input: impl Read,
    file: &Path,
    limit: u64,
    time: &CsvTime,
) -> Result<CsvSeries, CsvError> {
    let error = |kind| CsvError {
        file: file.to_owned(),
        kind,
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_reader(Bounded {
            inner: input,
            read: 0,
            limit,
        });
    let header = reader
        .byte_headers()
        .map_err(|e| error(parse_error(e, 1, limit)))?
        .clone();
    let (names, time_col) = header_names(&header, &time.name).map_err(error)?;
    let mut times: Vec<f64> = Vec::new();
    let mut columns: Vec<(String, Vec<f64>)> = names
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != time_col)
        .map(|(_, h)| (h.clone(), Vec::new()))
        .collect();
    let mut record = csv::ByteRecord::new();
    let mut row: u64 = 1;
    loop {
        row += 1;
        match reader.read_byte_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(error(parse_error(e, row, limit))),
        }
        if record.len() != names.len() {
            return Err(error(CsvErrorKind::Ragged {
                row,
                found: record.len(),
                expected: names.len(),
            }));
        }
        let mut k = 0;
        for (i, field) in record.iter().enumerate() {
            let value = number(field, row, i, &names[i]).map_err(error)?;
            if i == time_col {
                if let Some(&previous) = times.last()
                    && value <= previous
                {
                    return Err(error(CsvErrorKind::TimeNotIncreasing {
                        row,
                        column: time.name.clone(),
                        value,
                        previous,
                    }));
                }
                times.push(value);
            } else {
                columns[k].1.push(value);
                k += 1;
            }
        }
    }
    if times.len() < 2 {
        return Err(error(CsvErrorKind::TooFewRows { rows: times.len() }));
    }
    // in seconds; the order survives a positive factor
    if time.to_s != 1.0 {
        for t in &mut times {
            *t *= time.to_s;
        }
    }
    let units = columns.iter().map(|(n, _)| Unit::from_suffix(n)).collect();
    Ok(CsvSeries {
        file: file.to_owned(),
        times,
        columns,
        units,
    })
}

impl CsvSeries {
    fn error(&self, kind: CsvErrorKind) -> CsvError {
        CsvError {
            file: self.file.clone(),
            kind,
        }
    }

    /// The names of the columns besides the time, in header order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.columns.iter().map(|(n, _)| n.as_str())
    }

    /// The unit of the named column's values, when known.
    pub fn unit_of(&self, name: &str) -> Option<Unit> {
        let i = self.columns.iter().position(|(n, _)| n == name)?;
        self.units.get(i).copied().flatten()
    }

    /// The named column; the error lists the columns there are.
    pub fn column(&self, name: &str) -> Result<&[f64], CsvError> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
            .ok_or_else(|| {
                self.error(CsvErrorKind::NoChannel {
                    name: name.to_owned(),
                    available: self.names().collect::<Vec<_>>().join(", "),
                })
            })
    }

    /// The sample period of a uniformly sampled file (steps equal to 1e-6 of
    /// the first, allowing for rounded decimal times); the error names the
    /// first row that breaks it.
    pub fn uniform_period(&self) -> Result<f64, CsvError> {
        let dt = self.times[1] - self.times[0];
        for (k, w) in self.times.windows(2).enumerate() {
            let step = w[1] - w[0];
            // false for a step that is not finite (times near ±1.8e308)
            let uniform = (step - dt).abs() <= 1e-6 * dt;
            if !uniform {
                return Err(self.error(CsvErrorKind::NotUniform {
                    row: k as u64 + 3,
                    value: w[1],
                    step,
                    dt,
                }));
            }
        }
        Ok(dt)
    }
}

/// The text every file of the tool writes a number as: the shortest
/// decimal that reads back to the same f64 (correctly rounded; `NaN`,
/// `inf`, `-inf` for the others), in the form the files have always had:
/// `0.0001`, `1.5`, `1e16`, `1.2345e-7`. By the `zmij` algorithm (3/5 of
/// `ryu`'s instructions a number, measured: 186 against 318), whose one
/// difference of form, the `+` of a positive exponent (`1e+16`), is
/// dropped; `tests` hold it to `ryu`'s text, byte for byte.
pub struct Shortest(zmij::Buffer);

impl Default for Shortest {
    fn default() -> Self {
        Self::new()
    }
}

impl Shortest {
    /// A formatter (its buffer on the stack).
    pub fn new() -> Shortest {
        Shortest(zmij::Buffer::new())
    }

    /// Appends the text of `v` to `out`.
    pub fn append(&mut self, v: f64, out: &mut Vec<u8>) {
        let text = self.0.format(v).as_bytes();
        // only a magnitude of 1e16 or more is written with a positive
        // exponent; NaN compares false and has no sign to drop
        if v.abs() >= 1e16
            && let Some(plus) = text.iter().position(|&b| b == b'+')
        {
            out.extend_from_slice(&text[..plus]);
            out.extend_from_slice(&text[plus + 1..]);
        } else {
            out.extend_from_slice(text);
        }
    }

    /// The text of `v`.
    pub fn text(v: f64) -> String {
        let mut out = Vec::with_capacity(32);
        Shortest::new().append(v, &mut out);
        String::from_utf8(out).expect("a number's text is ASCII")
    }
}

/// A time history written as CSV while the run goes: one row per output
/// time, full round-trip float precision (shortest representation that reads
/// back to the same f64), renamed into place only when complete.
pub struct CsvHistory(AtomicCsv);

/// A CSV file being written under its temporary name: its header on
/// creation (through the csv crate, which quotes a name that needs it),
/// rows of numbers, renamed into place by `finish`. A row is numbers only,
/// each the shortest text that reads back to the same f64 ([`Shortest`]:
/// digits, `.`, `e`, `-`, never a character a CSV quotes), so it is written
/// straight into the buffer: the csv crate's scan of every byte for
/// quoting was a third of a paper run's instructions.
struct AtomicCsv {
    writer: std::io::BufWriter<AtomicFile>,
    path: std::path::PathBuf,
    line: Vec<u8>,
}

impl AtomicCsv {
    fn create<I, T>(path: &Path, header: I) -> Result<AtomicCsv, OutputError>
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        let file = AtomicFile::create(path)?;
        let mut head = csv::Writer::from_writer(Vec::new());
        let error = |e: csv::Error| OutputError::new(path, e.into());
        head.write_record(header).map_err(error)?;
        let head = head
            .into_inner()
            .map_err(|e| error(e.into_error().into()))?;
        let mut writer = std::io::BufWriter::with_capacity(1 << 16, file);
        std::io::Write::write_all(&mut writer, &head).map_err(|e| OutputError::new(path, e))?;
        Ok(AtomicCsv {
            writer,
            path: path.to_owned(),
            line: Vec::with_capacity(1024),
        })
    }

    fn row(&mut self, values: impl IntoIterator<Item = f64>) -> Result<(), OutputError> {
        let mut text = Shortest::new();
        self.line.clear();
        for (i, v) in values.into_iter().enumerate() {
            if i > 0 {
                self.line.push(b',');
            }
            text.append(v, &mut self.line);
        }
        self.line.push(b'\n');
        std::io::Write::write_all(&mut self.writer, &self.line)
            .map_err(|e| OutputError::new(&self.path, e))
    }

    /// Flushes and renames the file into place.
    fn finish(self) -> Result<(), OutputError> {
        let path = self.path;
        let file = self
            .writer
            .into_inner()
            .map_err(|e| OutputError::new(&path, e.into_error()))?;
        file.commit()
    }
}

impl CsvHistory {
    /// Starts `path` (under its temporary name) with the header.
    pub fn create(path: &Path) -> Result<CsvHistory, OutputError> {
        AtomicCsv::create(path, csv_header()).map(CsvHistory)
    }

    /// Flushes and renames the file into place.
    pub fn finish(self) -> Result<(), OutputError> {
        self.0.finish()
    }
}

/// Writes one CSV record of numbers at round-trip precision.
pub fn write_row<W: std::io::Write>(
    writer: &mut csv::Writer<W>,
    values: impl IntoIterator<Item = f64>,
) -> csv::Result<()> {
    let mut text = Shortest::new();
    let mut field = Vec::with_capacity(32);
    for v in values {
        field.clear();
        text.append(v, &mut field);
        writer.write_field(&field)?;
    }
    writer.write_record(std::iter::empty::<&[u8]>())
}

impl HistorySink for CsvHistory {
    fn record(&mut self, sample: &Sample) -> Result<(), OutputError> {
        self.0
            .row(std::iter::once(sample.t_s).chain(sample.values()))
    }
}

/// Each panel's contact as a time history, beside a solver's history when
/// a scenario has two or more panels under a `[contact]` law (with one, the
/// history's `penetration_m` and `contact_force_n` are the panel's): `t_s`,
/// then per panel in the scenario's order `<panel>.penetration_m` (its
/// penetration δ) and `<panel>.contact_force_n` (the magnitude of its force
/// on the head), on the same rows.
pub struct PanelCsv(AtomicCsv);

/// The column names of a [`PanelCsv`] for panels named `names`.
pub fn panel_csv_header<'a>(names: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    std::iter::once(TIME_COLUMN.to_owned())
        .chain(names.into_iter().flat_map(|n| {
            [
                format!("{n}.{}", Channel::Penetration.name()),
                format!("{n}.{}", Channel::ContactForce.name()),
            ]
        }))
        .collect()
}

impl PanelCsv {
    /// Starts `path` (under its temporary name) with the columns of the
    /// panels `names`.
    pub fn create<'a>(
        path: &Path,
        names: impl IntoIterator<Item = &'a str>,
    ) -> Result<PanelCsv, OutputError> {
        AtomicCsv::create(path, panel_csv_header(names)).map(PanelCsv)
    }

    /// One row: the panels' (penetration, force magnitude) at `t_s`, in
    /// panel order.
    pub fn record(&mut self, t_s: f64, panels: &[(f64, f64)]) -> Result<(), OutputError> {
        let values = panels.iter().flat_map(|c| [c.0, c.1]);
        self.0.row(std::iter::once(t_s).chain(values))
    }

    /// Flushes and renames the file into place.
    pub fn finish(self) -> Result<(), OutputError> {
        self.0.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reader that hashes what it parses takes the same files and
    /// refuses the same ones, with the same message, as `read_csv`: a FIFO
    /// with no writer, a directory, a symlink loop, a device, a file past
    /// the size limit (sparse), NUL bytes, a bad row, an empty file; and on
    /// a good one gives the same series with the SHA-256 of its bytes.
    #[cfg(unix)]
    #[test]
    fn hostile_the_hashing_reader_is_read_csvs_with_a_digest() {
        use std::os::unix::fs::symlink;
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        rustix::fs::mknodat(
            rustix::fs::CWD,
            d.join("fifo.csv"),
            rustix::fs::FileType::Fifo,
            rustix::fs::Mode::from_raw_mode(0o600),
            0,
        )
        .unwrap();
        std::fs::create_dir(d.join("dir.csv")).unwrap();
        symlink("loop.csv", d.join("loop.csv")).unwrap();
        let big = std::fs::File::create(d.join("big.csv")).unwrap();
        big.set_len(MAX_CSV_BYTES + 1).unwrap();
        std::fs::write(d.join("nul.csv"), b"t_s,a\n0,1\n0.1,\x002\n").unwrap();
        std::fs::write(d.join("bad.csv"), "t_s,a\n0,1\n0.1,x\n").unwrap();
        std::fs::write(d.join("empty.csv"), "").unwrap();
        let good = "t_s,a1_m_per_s2\n0,1.5\n0.001,-2\n0.002,3e2\n";
        std::fs::write(d.join("good.csv"), good).unwrap();
        let paths = [
            d.join("fifo.csv"),
            d.join("dir.csv"),
            d.join("loop.csv"),
            std::path::PathBuf::from("/dev/zero"),
            d.join("big.csv"),
            d.join("nul.csv"),
            d.join("bad.csv"),
            d.join("empty.csv"),
            d.join("missing.csv"),
        ];
        for p in &paths {
            let want = read_csv(p).expect_err("refused").to_string();
            let got = read_csv_with_sha256(p).expect_err("refused").to_string();
            assert_eq!(got, want, "{}", p.display());
        }
        let (series, sha256) = read_csv_with_sha256(&d.join("good.csv")).unwrap();
        assert_eq!(series, read_csv(&d.join("good.csv")).unwrap());
        assert_eq!(sha256, crate::io::sha256_hex(good.as_bytes()));
    }

    /// Appends through [`Shortest`] and returns the text.
    fn shortest(v: f64) -> String {
        Shortest::text(v)
    }

    /// `ryu`, an independent shortest round-trip algorithm (Adams 2018), and
    /// the text the files were written with before: the same bytes for
    /// every kind of double, and each reads back to the same bits.
    #[test]
    fn val_shortest_is_ryus_text_and_reads_back() {
        let mut ryu = ryu::Buffer::new();
        let mut check = |v: f64| {
            let ours = shortest(v);
            assert_eq!(ours, ryu.format(v), "{v:e}");
            if v.is_finite() {
                let back: f64 = ours.parse().unwrap();
                assert_eq!(back.to_bits(), v.to_bits(), "{ours}");
            }
        };
        for v in [
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            f64::from_bits(1), // the least subnormal
            f64::EPSILON,
            1e16,
            -1e16,
            9_999_999_999_999_998.0,
            1e15,
            1e21,
            1e22,
            1e-5,
            1e-7,
            0.1,
            0.3,
            1.0,
            100.0,
            123_456_789_012_345_680.0,
            2.0f64.powi(53),
            2.0f64.powi(-1074),
        ] {
            check(v);
        }
        // every bit pattern's kind (xorshift over the whole range), decimal
        // magnitudes the channels take, steps of a time grid, integers
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        for i in 0..300_000u64 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            check(f64::from_bits(x));
            let m = (x >> 11) as f64 / (1u64 << 53) as f64;
            check(m * 10f64.powi((x % 61) as i32 - 30));
            check(i as f64 * 1e-4);
            check((x % 1_000_000) as f64);
        }
    }

    fn read(text: &str) -> Result<CsvSeries, CsvErrorKind> {
        read_csv_from(text.as_bytes(), Path::new("x.csv")).map_err(|e| e.kind)
    }

    #[test]
    fn a_clean_history_loads() {
        let s = read("t_s, a ,b\n0,1,2\n0.1,3,4\n").unwrap();
        assert_eq!(s.times, vec![0.0, 0.1]);
        assert_eq!(s.names().collect::<Vec<_>>(), vec!["a", "b"]);
        assert_eq!(s.column("b").unwrap(), &[2.0, 4.0]);
        assert_eq!(s.uniform_period().unwrap(), 0.1);
    }

    #[test]
    fn regress_non_finite_values_are_refused_naming_row_and_column() {
        for (text, rule, needle) in [
            (
                "t_s,a\n0,1\n0.1,nan\n",
                "not finite",
                "row 3, column `a`: \"nan\"",
            ),
            ("t_s,a\n0,1\n0.1,-inf\n", "not finite", "\"-inf\""),
            ("t_s,a\n0,1\n0.1,1e400\n", "overflow", "\"1e400\" overflows"),
            ("t_s,a\n0,1\nNaN,2\n", "not finite", "column `t_s`"),
        ] {
            let e = read(text).unwrap_err();
            assert_eq!(e.rule(), rule, "{text}");
            assert!(e.to_string().contains(needle), "{e}");
        }
    }

    #[test]
    fn regress_bad_headers_are_refused() {
        for (text, rule, needle) in [
            (
                "t_s,a,a\n0,1,2\n0.1,1,2\n",
                "duplicate name",
                "column 3: the name `a` is also column 2",
            ),
            ("t_s,t_s\n0,1\n0.1,1\n", "duplicate name", "`t_s`"),
            ("t_s,,a\n0,1,2\n0.1,1,2\n", "empty name", "column 2"),
            ("t_s,\" \"\n0,1\n0.1,1\n", "empty name", "column 2"),
            (
                "t_s,\"a\nb\"\n0,1\n0.1,1\n",
                "control character in a name",
                "column 2",
            ),
            ("time,a\n0,1\n0.1,1\n", "no time column", "no `t_s` column"),
            ("", "no time column", "t_s"),
        ] {
            let e = read(text).unwrap_err();
            assert_eq!(e.rule(), rule, "{text:?}: {e}");
            assert!(e.to_string().contains(needle), "{e}");
        }
    }

    #[test]
    fn regress_ragged_rows_are_refused_naming_the_row() {
        let e = read("t_s,a\n0,1\n0.1,1,5\n").unwrap_err();
        assert_eq!(e.rule(), "ragged row");
        assert!(
            e.to_string()
                .starts_with("row 3 has 3 fields, the header has 2"),
            "{e}"
        );
        let e = read("t_s,a,b\n0,1,2\n0.1,1\n").unwrap_err();
        assert!(e.to_string().starts_with("row 3 has 2 fields"), "{e}");
    }

    #[test]
    fn regress_input_is_bounded_and_binary_refused() {
        // a stream that never ends stops at the bound, not at memory's end
        let endless = std::io::repeat(b'1');
        let e = read_bounded(endless, Path::new("fifo"), 1000, &CsvTime::default()).unwrap_err();
        assert_eq!(e.kind.rule(), "too large while reading", "{e}");
        // zeros stop at the first byte
        let e = read_csv_from(std::io::repeat(0), Path::new("/dev/zero")).unwrap_err();
        assert_eq!(e.kind.rule(), "binary");
        assert!(e.to_string().starts_with("/dev/zero: byte 0 is NUL"), "{e}");
        // exactly at the bound is fine
        let text = "t_s,a\n0,1\n0.1,2\n";
        let t = CsvTime::default();
        assert!(read_bounded(text.as_bytes(), Path::new("x"), text.len() as u64, &t).is_ok());
        assert!(read_bounded(text.as_bytes(), Path::new("x"), text.len() as u64 - 1, &t).is_err());
    }

    #[test]
    fn times_must_increase_and_there_must_be_two_rows() {
        let e = read("t_s,a\n0,1\n0.1,2\n0.1,3\n").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("row 4: t_s = 0.1 does not increase"),
            "{e}"
        );
        assert_eq!(read("t_s,a\n0,1\n").unwrap_err().rule(), "too few rows");
        assert_eq!(read("t_s,a\n0,x\n").unwrap_err().rule(), "not a number");
    }

    #[test]
    fn missing_channels_list_the_columns_there_are() {
        let s = read("t_s,a,b\n0,1,2\n0.1,3,4\n").unwrap();
        let e = s.column("z").unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.csv: no channel `z` in the header (it has: a, b)"
        );
    }
}
