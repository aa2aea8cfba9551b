//! ISO/TS 13499 (ISO-MME 1.6) datasets: the writer of our exports and the
//! strict reader that turns a dataset into the same [`CsvSeries`] a CSV
//! gives (times in s, each column's unit known).
//!
//! Hand-written because there is no maintained Rust crate for the format
//! (the maintained readers are Python's, such as pyisomme), and because a
//! lab's dataset is untrusted input: each count, channel number and file
//! name from a header is checked here before it reaches an allocation or a
//! path, which a general-purpose reader would not do for us.
//!
//! Layout: `<dir>/<test>.mme` (the test header), `<dir>/Channel/<test>.chn`
//! (the channel list: `Name of channel 001 :<code> / <name>`, …) and
//! `<dir>/Channel/<test>.001`, `.002`, … (one channel each: `Name :value`
//! header lines, the name padded to column 29, then one value per line).
//!
//! Files as labs write them are read: UTF-8 with or without a byte-order
//! mark, or, where a file is not valid UTF-8, windows-1252 (which covers
//! ISO-8859-1's printable range; as pyisomme reads them); CRLF or LF line
//! ends; names padded by spaces or tabs; empty and `NOVALUE` header values.
//! [`TextFile`] keeps how a file was written, so `filter` rewrites a
//! channel in its own encoding, line ends and number style.
//!
//! What the reader refuses (each a [`MmeErrorKind`] naming the file, the
//! channel or line, and the rule): more than [`MAX_DATASET_BYTES`] read in
//! all; a NUL byte; a folder without exactly one `.mme` file; no channel
//! list; in the list, a channel number that is not three digits `001`…`999`
//! (it names the channel's file), a number or a code listed twice; a
//! channel not in the list. Of a channel a command uses: a `NOVALUE`
//! sample, or one that is not a finite number; a count of values that
//! disagrees with `Number of samples`; an implicit time axis without
//! `Time of first sample` and a positive `Sampling interval`, or whose
//! times t0 + k·dt do not strictly increase; an explicit one whose
//! `Reference channel name` cannot be resolved to a time channel of the
//! dataset in s or ms, as long as the channel, strictly increasing;
//! channels read together on different time axes (two axes are one when
//! every time agrees within [`SAME_AXIS_FRACTION`] of the sampling
//! interval). A unit the reader does not know ([`Unit::from_mme`]) is
//! refused only by what needs it (a conversion, a comparison with another
//! unit), naming the channel and the unit.

use super::atomic::AtomicFile;
use super::csv::CsvSeries;
use crate::history::{OutputError, Unit};
use std::io::Read;
use std::path::{Path, PathBuf};

/// The most a dataset may hold, all its files together: the same 64 MiB a
/// CSV history may have ([`super::MAX_CSV_BYTES`]), for the same reasons.
pub const MAX_DATASET_BYTES: u64 = super::MAX_CSV_BYTES;

/// The folder of a dataset's channel files.
pub const CHANNEL_FOLDER: &str = "Channel";

/// Two time axes are one when every time agrees within this fraction of
/// the sampling interval: an explicit time channel written in decimal and
/// an implicit t0 + k·dt on the same grid differ by rounding only (1e-6
/// of 0.1 ms is 0.1 ns), while a grid shifted by a sample differs by 1.
pub const SAME_AXIS_FRACTION: f64 = 1e-6;

/// A dataset that cannot be used: the file, and the rule it breaks.
#[derive(Debug, thiserror::Error)]
#[error("{}: {kind}", file.display())]
pub struct MmeError {
    /// The dataset's file read.
    pub file: PathBuf,
    /// The rule broken, and where.
    pub kind: MmeErrorKind,
}

/// Which rule a dataset breaks. Lines count from 1.
#[derive(Debug, thiserror::Error)]
pub enum MmeErrorKind {
    /// A file of the dataset cannot be read.
    #[error("cannot read: {0}")]
    Io(#[source] std::io::Error),
    /// The dataset is larger than a dataset may be.
    #[error(
        "more than the {limit} bytes a dataset may have (all its files together): not a time history?"
    )]
    TooLarge { limit: u64 },
    /// A file holds a NUL byte (it is binary).
    #[error("byte {offset} is NUL: an ISO-MME file is text")]
    NotText { offset: usize },
    /// The folder holds no `.mme` file, or more than one.
    #[error("the folder holds {found} `.mme` files: a dataset folder holds exactly one")]
    MmeFiles { found: usize },
    /// The channel list file is missing.
    #[error("no channel list `{CHANNEL_FOLDER}/<test>.chn` beside the `.mme` file")]
    NoChannelList,
    /// The channel count declared differs from the list's.
    #[error(
        "`Number of channels` says {declared}, the list names {found}: the list must name every channel"
    )]
    ChannelCount { declared: usize, found: usize },
    /// A channel number is not three digits.
    #[error(
        "line {line}: channel number {number:?} is not three digits 001…999: the number names the channel's file `<test>.NNN`"
    )]
    BadChannelNumber { line: usize, number: String },
    /// Two channels share a number.
    #[error(
        "line {second}: channel number {number} is also on line {first}: each channel has its own number"
    )]
    DuplicateNumber {
        number: String,
        first: usize,
        second: usize,
    },
    /// Two channels share a code.
    #[error(
        "line {second}: channel code `{code}` is also listed on line {first}: each code names one channel"
    )]
    DuplicateCode {
        code: String,
        first: usize,
        second: usize,
    },
    /// A channel code holds a control character.
    #[error(
        "line {line}: channel code {code:?} holds a control character: a code names the channel in reports, figures and messages, and must be printable"
    )]
    ControlInCode { line: usize, code: String },
    /// The dataset has no channel of that code.
    #[error("no channel `{code}` in the dataset (it has: {available})")]
    NoChannel { code: String, available: String },
    /// A sample is `NOVALUE`.
    #[error("channel `{code}`, line {line}: NOVALUE: a missing sample cannot be used")]
    NoValue { code: String, line: usize },
    /// A sample is not a finite number.
    #[error("channel `{code}`, line {line}: {value:?} is not a finite number")]
    NotANumber {
        code: String,
        line: usize,
        value: String,
    },
    /// A channel's unit is unknown where it must be known.
    #[error(
        "channel `{code}`: unit {unit:?} is not one the reader knows ({KNOWN_UNITS}), and {why}"
    )]
    UnknownUnit {
        code: String,
        unit: String,
        why: &'static str,
    },
    /// A channel lacks a header field it needs.
    #[error("channel `{code}`: no `{field}` line: {why}")]
    MissingField {
        code: String,
        field: &'static str,
        why: &'static str,
    },
    /// A channel's header field has an invalid value.
    #[error("channel `{code}`: `{field}` = {value:?} is not {what}")]
    BadField {
        code: String,
        field: &'static str,
        value: String,
        what: &'static str,
    },
    /// A channel's value count differs from its declared sample count.
    #[error(
        "channel `{code}`: {found} values, but `Number of samples` says {declared}: the count must agree"
    )]
    CountMismatch {
        code: String,
        declared: usize,
        found: usize,
    },
    /// A channel's explicit time channel cannot be found or read.
    #[error("channel `{code}`: the explicit time channel {reference:?} cannot be resolved: {why}")]
    UnresolvedTimeChannel {
        code: String,
        reference: String,
        why: String,
    },
    /// A channel's implicit time axis does not strictly increase in 64-bit floats.
    #[error(
        "channel `{code}`: the implicit time axis does not strictly increase: sample {sample} is at {value:e} s, the one before at {previous:e} s (`Time of first sample` {t0:e} s and `Sampling interval` {dt:e} s cannot be told apart in 64-bit floats): times must strictly increase"
    )]
    TimeNotIncreasing {
        code: String,
        sample: usize,
        value: f64,
        previous: f64,
        t0: f64,
        dt: f64,
    },
    /// Channels read together have different time axes.
    #[error(
        "channels `{first}` and `{other}` have different time axes ({detail}): channels read together must share one"
    )]
    DifferentTimeAxes {
        first: String,
        other: String,
        detail: String,
    },
    /// A channel has fewer than two samples.
    #[error("channel `{code}`: {found} samples, fewer than the 2 a history needs")]
    TooFewSamples { code: String, found: usize },
}

/// The unit spellings [`Unit::from_mme`] knows, for messages.
pub const KNOWN_UNITS: &str = "g, G, m/s**2, m/s^2, m, mm, µm, um, cm, m/s, km/h, rad, deg, rad/s, deg/s, rad/s**2, N, kN, Nm, N*m, N.m, kNm, s, ms, µs, J, kg";

impl MmeErrorKind {
    /// The rule broken, without the values.
    pub fn rule(&self) -> &'static str {
        match self {
            MmeErrorKind::Io(_) => "io",
            MmeErrorKind::TooLarge { .. } => "too large",
            MmeErrorKind::NotText { .. } => "not text",
            MmeErrorKind::MmeFiles { .. } => "not one .mme file",
            MmeErrorKind::NoChannelList => "no channel list",
            MmeErrorKind::ChannelCount { .. } => "channel count",
            MmeErrorKind::BadChannelNumber { .. } => "bad channel number",
            MmeErrorKind::DuplicateNumber { .. } => "duplicate channel number",
            MmeErrorKind::DuplicateCode { .. } => "duplicate channel code",
            MmeErrorKind::ControlInCode { .. } => "control character in a code",
            MmeErrorKind::NoChannel { .. } => "no such channel",
            MmeErrorKind::NoValue { .. } => "NOVALUE sample",
            MmeErrorKind::NotANumber { .. } => "not a number",
            MmeErrorKind::UnknownUnit { .. } => "unknown unit",
            MmeErrorKind::MissingField { .. } => "missing field",
            MmeErrorKind::BadField { .. } => "bad field",
            MmeErrorKind::CountMismatch { .. } => "count mismatch",
            MmeErrorKind::UnresolvedTimeChannel { .. } => "unresolved time channel",
            MmeErrorKind::TimeNotIncreasing { .. } => "time does not increase",
            MmeErrorKind::DifferentTimeAxes { .. } => "different time axes",
            MmeErrorKind::TooFewSamples { .. } => "too few samples",
        }
    }
}

/// Whether `path` names a dataset: a `.mme` file, or a folder holding one.
pub fn is_dataset(path: &Path) -> bool {
    if path.is_dir() {
        return mme_files(path).is_ok_and(|f| !f.is_empty());
    }
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("mme"))
}

fn mme_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e.eq_ignore_ascii_case("mme")))
        .collect();
    found.sort();
    Ok(found)
}

/// The text encoding a file was read in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// Read as UTF-8.
    Utf8,
    /// Read as windows-1252 because it was not valid UTF-8.
    Windows1252,
}

/// windows-1252's bytes 0x80–0x9F; the five it leaves undefined map to the
/// C1 control of the same number, as the WHATWG decoder does.
const CP1252_80_9F: [char; 32] = [
    '€', '\u{81}', '‚', 'ƒ', '„', '…', '†', '‡', 'ˆ', '‰', 'Š', '‹', 'Œ', '\u{8D}', 'Ž', '\u{8F}',
    '\u{90}', '‘', '’', '“', '”', '•', '–', '—', '˜', '™', 'š', '›', 'œ', '\u{9D}', 'ž', 'Ÿ',
];

/// A file of a dataset as read: its bytes, its text, and how it was
/// written (a byte-order mark, the encoding, the line ends).
#[derive(Clone, Debug, PartialEq)]
pub struct TextFile {
    /// The file as read.
    pub bytes: Vec<u8>,
    /// Without the byte-order mark.
    pub text: String,
    /// It began with a UTF-8 byte-order mark.
    pub bom: bool,
    /// How its bytes decode.
    pub encoding: Encoding,
    /// The first line ends in CR LF.
    pub crlf: bool,
}

impl TextFile {
    /// Decodes `bytes`: UTF-8 (a byte-order mark dropped) or, where it is
    /// not valid UTF-8, windows-1252. A NUL byte is not text.
    pub fn decode(bytes: Vec<u8>) -> Result<TextFile, MmeErrorKind> {
        if let Some(offset) = bytes.iter().position(|&b| b == 0) {
            return Err(MmeErrorKind::NotText { offset });
        }
        let (bom, body) = match bytes.strip_prefix(b"\xEF\xBB\xBF") {
            Some(rest) => (true, rest),
            None => (false, &bytes[..]),
        };
        let (text, encoding) = match std::str::from_utf8(body) {
            Ok(t) => (t.to_owned(), Encoding::Utf8),
            Err(_) => (
                body.iter()
                    .map(|&b| match b {
                        0x80..=0x9F => CP1252_80_9F[usize::from(b - 0x80)],
                        _ => char::from(b),
                    })
                    .collect(),
                Encoding::Windows1252,
            ),
        };
        let crlf = text
            .find('\n')
            .is_some_and(|i| i > 0 && text.as_bytes()[i - 1] == b'\r');
        Ok(TextFile {
            bytes,
            text,
            bom,
            encoding,
            crlf,
        })
    }

    /// The file's lines as raw bytes, each with its line end, in order
    /// (the first without the byte-order mark).
    pub fn raw_lines(&self) -> Vec<&[u8]> {
        let start = if self.bom { 3 } else { 0 };
        self.bytes[start..]
            .split_inclusive(|&b| b == b'\n')
            .collect()
    }
}

/// `Name<padding>:value` lines, in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Header {
    /// (name, value), trimmed.
    pub lines: Vec<(String, String)>,
}

impl Header {
    /// The value of the first line named `name`, trimmed.
    pub fn get(&self, name: &str) -> Option<&str> {
        self.lines
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    /// The value of `name`, unless empty or `NOVALUE`.
    pub fn stated(&self, name: &str) -> Option<&str> {
        self.get(name)
            .filter(|v| !v.is_empty() && !v.eq_ignore_ascii_case("NOVALUE"))
    }

    /// Replaces the value of `name` (or adds the line).
    pub fn set(&mut self, name: &str, value: &str) {
        match self.lines.iter_mut().find(|(n, _)| n == name) {
            Some(line) => line.1 = value.to_owned(),
            None => self.lines.push((name.to_owned(), value.to_owned())),
        }
    }

    fn text(&self) -> String {
        self.lines.iter().map(|(n, v)| header_line(n, v)).collect()
    }
}

/// One header line, the name padded to column 29 as the format's files do.
fn header_line(name: &str, value: &str) -> String {
    format!("{name:<28}:{value}\n")
}

/// A header line, or `None` for a line that is not `name :value`.
fn parse_header_line(line: &str) -> Option<(String, String)> {
    let (name, value) = line.split_once(':')?;
    let name = name.trim();
    (!name.is_empty()).then(|| (name.to_owned(), value.trim().to_owned()))
}

/// One channel file: its header (with each line's 1-based number), and
/// its value lines (trimmed, with their 1-based line numbers), trailing
/// blank lines dropped.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelFile {
    /// The `Name :value` lines.
    pub header: Header,
    /// The 1-based line of each header line.
    pub header_line_numbers: Vec<usize>,
    /// (1-based line, trimmed text) of each value line.
    pub values: Vec<(usize, String)>,
}

fn parse_channel_file(text: &str) -> ChannelFile {
    let mut header = Header::default();
    let mut header_line_numbers = Vec::new();
    let mut values = Vec::new();
    let mut in_header = true;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if in_header {
            if let Some(pair) = parse_header_line(line) {
                header.lines.push(pair);
                header_line_numbers.push(i + 1);
                continue;
            }
            in_header = false;
        }
        values.push((i + 1, line.to_owned()));
    }
    while values.last().is_some_and(|(_, v)| v.is_empty()) {
        values.pop();
    }
    ChannelFile {
        header,
        header_line_numbers,
        values,
    }
}

/// The filter class a channel states: by its code's last character (`0`,
/// `P`: unfiltered; `A`…`D`: CFC 1000, 600, 180, 60) and its `Channel
/// frequency class` line (empty, `NOVALUE` or `0`: none stated).
#[derive(Clone, Debug, PartialEq)]
pub enum StatedClass {
    /// Neither says it is filtered.
    Unfiltered,
    /// Filtered at this CFC class, by the letter, the header or both.
    Cfc(u32),
    /// What the two say cannot be taken as a class: a letter such as `X`
    /// (calculated) or `S`, a class that is not a CFC, or the letter and
    /// the header disagreeing.
    Other(String),
}

impl StatedClass {
    /// The class of the channel `code` with header `header`.
    pub fn of(code: &str, header: &Header) -> StatedClass {
        let letter = code.chars().last();
        let by_letter = match letter {
            Some('0' | 'P' | 'p') | None => None,
            Some('A' | 'a') => Some(Ok(1000)),
            Some('B' | 'b') => Some(Ok(600)),
            Some('C' | 'c') => Some(Ok(180)),
            Some('D' | 'd') => Some(Ok(60)),
            Some(other) => Some(Err(other)),
        };
        let by_header = header
            .stated("Channel frequency class")
            .filter(|v| v.trim() != "0")
            .map(|v| {
                match v
                    .trim()
                    .trim_start_matches(['C', 'F', 'c', 'f'])
                    .trim()
                    .parse::<f64>()
                {
                    Ok(x) if [1000.0, 600.0, 180.0, 60.0].contains(&x) => Ok(x as u32),
                    _ => Err(v.to_owned()),
                }
            });
        match (by_letter, by_header) {
            (None, None) => StatedClass::Unfiltered,
            (Some(Ok(a)), None) | (None, Some(Ok(a))) => StatedClass::Cfc(a),
            (Some(Ok(a)), Some(Ok(b))) if a == b => StatedClass::Cfc(a),
            (Some(Ok(a)), Some(Ok(b))) => StatedClass::Other(format!(
                "its code's letter says CFC {a}, its `Channel frequency class` {b}"
            )),
            (Some(Err(l)), _) => StatedClass::Other(format!(
                "its code's filter letter `{l}` is not a CFC class (A 1000, B 600, C 180, D 60; 0 or P unfiltered)"
            )),
            (_, Some(Err(v))) => StatedClass::Other(format!(
                "its `Channel frequency class` {v:?} is not a CFC class (1000, 600, 180, 60)"
            )),
        }
    }
}

/// One channel of a dataset as its file states it: the times \[s\], the
/// values in the file's own unit, that unit (`None` when the reader does
/// not know the spelling `unit_text`) and the filter class.
#[derive(Clone, Debug, PartialEq)]
pub struct StatedChannel {
    /// The channel's code in the list.
    pub code: String,
    /// Its channel file.
    pub file: PathBuf,
    /// Its time axis \[s\].
    pub times: Vec<f64>,
    /// Its values, in `unit_text`.
    pub values: Vec<f64>,
    /// The `Unit` line as written.
    pub unit_text: String,
    /// That unit, when the reader knows the spelling.
    pub unit: Option<Unit>,
    /// The filter class it states.
    pub class: StatedClass,
}

/// Channels read together: one time axis, each channel as stated.
#[derive(Clone, Debug, PartialEq)]
pub struct StatedSeries {
    /// The `.mme` file.
    pub file: PathBuf,
    /// The one time axis \[s\].
    pub times: Vec<f64>,
    /// The channels, in the order asked.
    pub channels: Vec<StatedChannel>,
}

impl StatedSeries {
    /// As a [`CsvSeries`] in the files' own units (`units`: `None` for a
    /// spelling the reader does not know).
    pub fn series(&self) -> CsvSeries {
        CsvSeries {
            file: self.file.clone(),
            times: self.times.clone(),
            columns: self
                .channels
                .iter()
                .map(|c| (c.code.clone(), c.values.clone()))
                .collect(),
            units: self.channels.iter().map(|c| c.unit).collect(),
        }
    }

    /// The channel `code`, if read.
    pub fn channel(&self, code: &str) -> Option<&StatedChannel> {
        self.channels.iter().find(|c| c.code == code)
    }
}

/// One entry of the channel list.
#[derive(Clone, Debug, PartialEq)]
pub struct ListedChannel {
    /// The channel's code.
    pub code: String,
    /// The channel's name, after ` / ` in the list.
    pub name: String,
    /// `Channel/<test>.NNN`.
    pub file: PathBuf,
    /// Its line in the `.chn` file.
    pub line: usize,
}

/// A dataset opened: where its files are, and its channel list.
#[derive(Clone, Debug)]
pub struct Dataset {
    /// The `.mme` file.
    pub mme: PathBuf,
    /// The `.chn` file.
    pub chn: PathBuf,
    /// The channels, in list order.
    pub channels: Vec<ListedChannel>,
    read: u64,
    /// Explicit time channels read, by code, their times in s (each read
    /// and counted against the bound once, however many channels refer
    /// to it).
    time_channels: Vec<(String, Vec<f64>)>,
    /// When asked for (`Dataset::open_hashing`): each file read, with the
    /// SHA-256 of exactly the bytes read from it, in reading order.
    digests: Option<Vec<(PathBuf, String)>>,
}

fn err(file: &Path, kind: MmeErrorKind) -> MmeError {
    MmeError {
        file: file.to_owned(),
        kind,
    }
}

/// Whether a channel code names a time channel (dimension `TI`, the code's
/// characters 13–14).
pub fn is_time_code(code: &str) -> bool {
    code.get(12..14)
        .is_some_and(|d| d.eq_ignore_ascii_case("TI"))
}

/// A channel number of the list: exactly three ASCII digits, not `000`.
fn valid_number(number: &str) -> bool {
    number.len() == 3 && number.bytes().all(|b| b.is_ascii_digit()) && number != "000"
}

impl Dataset {
    /// Opens the dataset `path` names (its `.mme` file, or its folder) and
    /// reads its channel list.
    pub fn open(path: &Path) -> Result<Dataset, MmeError> {
        Dataset::open_with(path, None)
    }

    /// [`open`](Self::open), and every file read from here on is hashed as
    /// read (into `digests`).
    fn open_hashing(path: &Path) -> Result<Dataset, MmeError> {
        Dataset::open_with(path, Some(Vec::new()))
    }

    fn open_with(
        path: &Path,
        digests: Option<Vec<(PathBuf, String)>>,
    ) -> Result<Dataset, MmeError> {
        let mme = if path.is_dir() {
            let found = mme_files(path).map_err(|e| err(path, MmeErrorKind::Io(e)))?;
            if found.len() != 1 {
                return Err(err(path, MmeErrorKind::MmeFiles { found: found.len() }));
            }
            found.into_iter().next().expect("one file")
        } else {
            path.to_owned()
        };
        let mut dataset = Dataset {
            chn: PathBuf::new(),
            mme: mme.clone(),
            channels: Vec::new(),
            read: 0,
            time_channels: Vec::new(),
            digests,
        };
        // the test header must be there and text
        dataset.read_file(&mme)?;
        let stem = mme.file_stem().unwrap_or_default().to_owned();
        let folder = mme.parent().unwrap_or(Path::new(".")).join(CHANNEL_FOLDER);
        let chn = folder.join(Path::new(&stem).with_extension("chn"));
        // a list that is there but not a regular file (a FIFO, a folder)
        // is refused by the gate below, its kind named
        if std::fs::symlink_metadata(&chn).is_err() {
            return Err(err(&mme, MmeErrorKind::NoChannelList));
        }
        let text = dataset.read_file(&chn)?.text;
        let mut declared = None;
        let mut numbers: Vec<(String, usize)> = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let Some((name, value)) = parse_header_line(line) else {
                continue;
            };
            let line = i + 1;
            if name == "Number of channels" {
                declared = value.parse::<usize>().ok();
            } else if let Some(number) = name.strip_prefix("Name of channel") {
                let number = number.trim();
                if !valid_number(number) {
                    return Err(err(
                        &chn,
                        MmeErrorKind::BadChannelNumber {
                            line,
                            number: number.to_owned(),
                        },
                    ));
                }
                if let Some((_, first)) = numbers.iter().find(|(n, _)| n == number) {
                    return Err(err(
                        &chn,
                        MmeErrorKind::DuplicateNumber {
                            number: number.to_owned(),
                            first: *first,
                            second: line,
                        },
                    ));
                }
                numbers.push((number.to_owned(), line));
                let (code, label) = match value.split_once('/') {
                    Some((c, l)) => (c.trim(), l.trim()),
                    None => (value.trim(), ""),
                };
                if code.chars().any(char::is_control) {
                    return Err(err(
                        &chn,
                        MmeErrorKind::ControlInCode {
                            line,
                            code: code.to_owned(),
                        },
                    ));
                }
                if let Some(first) = dataset.channels.iter().find(|c| c.code == code) {
                    return Err(err(
                        &chn,
                        MmeErrorKind::DuplicateCode {
                            code: code.to_owned(),
                            first: first.line,
                            second: line,
                        },
                    ));
                }
                // three digits: the file stays in the channel folder
                let file = folder.join(format!("{}.{number}", stem.to_string_lossy()));
                dataset.channels.push(ListedChannel {
                    code: code.to_owned(),
                    name: label.to_owned(),
                    file,
                    line,
                });
            }
        }
        if let Some(declared) = declared
            && declared != dataset.channels.len()
        {
            return Err(err(
                &chn,
                MmeErrorKind::ChannelCount {
                    declared,
                    found: dataset.channels.len(),
                },
            ));
        }
        dataset.chn = chn;
        Ok(dataset)
    }

    /// The codes of the channels that are not time channels
    /// ([`is_time_code`]), in list order.
    pub fn data_codes(&self) -> Vec<String> {
        self.channels
            .iter()
            .filter(|c| !is_time_code(&c.code))
            .map(|c| c.code.clone())
            .collect()
    }

    /// Reads one file of the dataset, within the dataset's bound.
    pub fn read_file(&mut self, path: &Path) -> Result<TextFile, MmeError> {
        let file = crate::io::open_regular(path).map_err(|e| err(path, MmeErrorKind::Io(e)))?;
        let room = MAX_DATASET_BYTES.saturating_sub(self.read);
        let mut bytes = Vec::new();
        file.take(room + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| err(path, MmeErrorKind::Io(e)))?;
        self.read += bytes.len() as u64;
        if self.read > MAX_DATASET_BYTES {
            return Err(err(
                path,
                MmeErrorKind::TooLarge {
                    limit: MAX_DATASET_BYTES,
                },
            ));
        }
        if let Some(digests) = &mut self.digests {
            digests.push((path.to_owned(), crate::io::sha256_hex(&bytes)));
        }
        TextFile::decode(bytes).map_err(|kind| err(path, kind))
    }

    /// The entry of the channel `code`; the error lists the codes there are.
    pub fn listed(&self, code: &str) -> Result<&ListedChannel, MmeError> {
        self.channels
            .iter()
            .find(|c| c.code == code)
            .ok_or_else(|| {
                err(
                    &self.chn,
                    MmeErrorKind::NoChannel {
                        code: code.to_owned(),
                        available: self
                            .channels
                            .iter()
                            .map(|c| c.code.as_str())
                            .collect::<Vec<_>>()
                            .join(", "),
                    },
                )
            })
    }

    /// The file of the channel `code`; the error lists the codes there are.
    pub fn channel_file(&self, code: &str) -> Result<&Path, MmeError> {
        Ok(self.listed(code)?.file.as_path())
    }

    /// The raw channel file of `code`, decoded and parsed but not checked.
    pub fn raw_channel(
        &mut self,
        code: &str,
    ) -> Result<(PathBuf, TextFile, ChannelFile), MmeError> {
        let path = self.channel_file(code)?.to_owned();
        let text = self.read_file(&path)?;
        let parsed = parse_channel_file(&text.text);
        Ok((path, text, parsed))
    }

    /// Checks the channel `code` as a file to copy: text, every value a
    /// finite number or `NOVALUE`, as many as `Number of samples` says.
    /// Its unit and time axis are not needed to copy it.
    pub fn check_copied(&mut self, code: &str) -> Result<TextFile, MmeError> {
        let (path, text, file) = self.raw_channel(code)?;
        let e = |kind| err(&path, kind);
        for (line, v) in &file.values {
            if v.eq_ignore_ascii_case("NOVALUE") {
                continue;
            }
            if !v.parse::<f64>().is_ok_and(f64::is_finite) {
                return Err(e(MmeErrorKind::NotANumber {
                    code: code.to_owned(),
                    line: *line,
                    value: v.clone(),
                }));
            }
        }
        declared_count(code, &file, &path)?;
        Ok(text)
    }

    /// The channel `code` as its file states it: times \[s\], the values
    /// in the file's unit, the unit (known or not) and the filter class.
    pub fn stated(&mut self, code: &str) -> Result<StatedChannel, MmeError> {
        let (path, _, file) = self.raw_channel(code)?;
        let e = |kind| err(&path, kind);
        let unit_text = file.header.get("Unit").ok_or_else(|| {
            e(MmeErrorKind::MissingField {
                code: code.to_owned(),
                field: "Unit",
                why: "every channel needs its unit",
            })
        })?;
        if unit_text.chars().any(char::is_control) {
            return Err(e(MmeErrorKind::BadField {
                code: code.to_owned(),
                field: "Unit",
                value: unit_text.to_owned(),
                what: "printable text (it goes into reports and figures)",
            }));
        }
        let raw = values(code, &file).map_err(e)?;
        let declared = declared_count(code, &file, &path)?;
        if declared != raw.len() {
            return Err(e(MmeErrorKind::CountMismatch {
                code: code.to_owned(),
                declared,
                found: raw.len(),
            }));
        }
        if raw.len() < 2 {
            return Err(e(MmeErrorKind::TooFewSamples {
                code: code.to_owned(),
                found: raw.len(),
            }));
        }
        let times = self.time_axis(code, &path, &file.header, raw.len())?;
        Ok(StatedChannel {
            code: code.to_owned(),
            file: path.clone(),
            times,
            values: raw,
            unit_text: unit_text.to_owned(),
            unit: Unit::from_mme(unit_text),
            class: StatedClass::of(code, &file.header),
        })
    }

    /// The channel `code`: its times \[s\], its values converted to SI, and
    /// that SI unit (an unknown unit is an error here: SI needs it).
    pub fn channel(&mut self, code: &str) -> Result<(Vec<f64>, Vec<f64>, Unit), MmeError> {
        let c = self.stated(code)?;
        let unit = c.unit.ok_or_else(|| {
            err(
                &c.file,
                MmeErrorKind::UnknownUnit {
                    code: code.to_owned(),
                    unit: c.unit_text.clone(),
                    why: "its values must be converted to SI",
                },
            )
        })?;
        let factor = unit.to_si();
        Ok((
            c.times,
            c.values.iter().map(|v| v * factor).collect(),
            unit.si(),
        ))
    }

    fn time_axis(
        &mut self,
        code: &str,
        path: &Path,
        header: &Header,
        n: usize,
    ) -> Result<Vec<f64>, MmeError> {
        let e = |kind| err(path, kind);
        let number = |field: &'static str| -> Result<f64, MmeError> {
            let text = header.get(field).ok_or_else(|| {
                e(MmeErrorKind::MissingField {
                    code: code.to_owned(),
                    field,
                    why: "an implicit time axis is t0 + k·dt",
                })
            })?;
            text.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    e(MmeErrorKind::BadField {
                        code: code.to_owned(),
                        field,
                        value: text.to_owned(),
                        what: "a finite number",
                    })
                })
        };
        let reference_kind = header
            .stated("Reference channel")
            .map(str::to_ascii_lowercase);
        match reference_kind.as_deref() {
            Some("explicit") => {
                let reference = header
                    .stated("Reference channel name")
                    .unwrap_or("")
                    .to_owned();
                let unresolved = |why: String| {
                    e(MmeErrorKind::UnresolvedTimeChannel {
                        code: code.to_owned(),
                        reference: reference.clone(),
                        why,
                    })
                };
                if reference.is_empty() {
                    return Err(unresolved("no `Reference channel name`".into()));
                }
                if reference == code {
                    return Err(unresolved("it names the channel itself".into()));
                }
                if let Some((_, t)) = self.time_channels.iter().find(|(r, _)| *r == reference) {
                    if t.len() != n {
                        return Err(unresolved(format!("{} times for {n} values", t.len())));
                    }
                    return Ok(t.clone());
                }
                let (tpath, _, tfile) = self
                    .raw_channel(&reference)
                    .map_err(|x| unresolved(x.to_string()))?;
                let to_s = match tfile.header.get("Unit").and_then(Unit::from_mme) {
                    Some(u) if u.si() == Unit::S => u.to_si(),
                    _ => {
                        return Err(unresolved(format!(
                            "{}: its unit is not s, ms or µs",
                            tpath.display()
                        )));
                    }
                };
                let t = values(&reference, &tfile).map_err(|x| unresolved(x.to_string()))?;
                if t.windows(2).any(|w| w[1] <= w[0]) {
                    return Err(unresolved("its times do not strictly increase".into()));
                }
                let t: Vec<f64> = t.iter().map(|v| v * to_s).collect();
                self.time_channels.push((reference.clone(), t.clone()));
                if t.len() != n {
                    return Err(unresolved(format!("{} times for {n} values", t.len())));
                }
                Ok(t)
            }
            None | Some("implicit") => {
                let t0 = number("Time of first sample")?;
                let dt = number("Sampling interval")?;
                if dt <= 0.0 {
                    return Err(e(MmeErrorKind::BadField {
                        code: code.to_owned(),
                        field: "Sampling interval",
                        value: dt.to_string(),
                        what: "a positive number of seconds",
                    }));
                }
                let times: Vec<f64> = (0..n).map(|k| t0 + k as f64 * dt).collect();
                if let Some(k) = times
                    .windows(2)
                    .position(|w| w[1] <= w[0] || !w[1].is_finite())
                {
                    return Err(e(MmeErrorKind::TimeNotIncreasing {
                        code: code.to_owned(),
                        sample: k + 2,
                        value: times[k + 1],
                        previous: times[k],
                        t0,
                        dt,
                    }));
                }
                Ok(times)
            }
            Some(r) => Err(e(MmeErrorKind::BadField {
                code: code.to_owned(),
                field: "Reference channel",
                value: r.to_owned(),
                what: "`implicit` or `explicit`",
            })),
        }
    }

    /// The channels `codes` read together, on one time axis (see
    /// [`same_axis`]).
    pub fn read_stated(&mut self, codes: &[String]) -> Result<StatedSeries, MmeError> {
        let mut channels: Vec<StatedChannel> = Vec::with_capacity(codes.len());
        for code in codes {
            let c = self.stated(code)?;
            if let Some(first) = channels.first()
                && let Err(detail) = same_axis(&first.times, &c.times)
            {
                return Err(err(
                    &self.mme,
                    MmeErrorKind::DifferentTimeAxes {
                        first: first.code.clone(),
                        other: code.clone(),
                        detail,
                    },
                ));
            }
            channels.push(c);
        }
        let Some(first) = channels.first() else {
            return Err(err(
                &self.chn,
                MmeErrorKind::NoChannel {
                    code: "(any)".into(),
                    available: String::new(),
                },
            ));
        };
        Ok(StatedSeries {
            file: self.mme.clone(),
            times: first.times.clone(),
            channels,
        })
    }
}

/// `Number of samples` of a channel file, a whole number.
fn declared_count(code: &str, file: &ChannelFile, path: &Path) -> Result<usize, MmeError> {
    let e = |kind| err(path, kind);
    let declared = file.header.get("Number of samples").ok_or_else(|| {
        e(MmeErrorKind::MissingField {
            code: code.to_owned(),
            field: "Number of samples",
            why: "the count the values are checked against",
        })
    })?;
    let n: usize = declared.parse().map_err(|_| {
        e(MmeErrorKind::BadField {
            code: code.to_owned(),
            field: "Number of samples",
            value: declared.to_owned(),
            what: "a whole number",
        })
    })?;
    if n != file.values.len() {
        return Err(e(MmeErrorKind::CountMismatch {
            code: code.to_owned(),
            declared: n,
            found: file.values.len(),
        }));
    }
    Ok(n)
}

/// Whether two time axes are one: as many times, each pair within
/// [`SAME_AXIS_FRACTION`] of the sampling interval; else what differs.
pub fn same_axis(a: &[f64], b: &[f64]) -> Result<(), String> {
    if a.len() != b.len() {
        return Err(format!("{} samples against {}", a.len(), b.len()));
    }
    let n = a.len();
    let dt = if n > 1 {
        (a[n - 1] - a[0]) / (n - 1) as f64
    } else {
        0.0
    };
    let bound = SAME_AXIS_FRACTION * dt;
    let apart = |x: f64, y: f64| {
        let d = (x - y).abs();
        d.is_nan() || d > bound
    };
    match a.iter().zip(b).position(|(x, y)| apart(*x, *y)) {
        None => Ok(()),
        Some(k) => Err(format!(
            "sample {}: {:e} s against {:e} s, more than {SAME_AXIS_FRACTION:e} of the {dt:e} s interval apart",
            k + 1,
            a[k],
            b[k]
        )),
    }
}

/// The values of a channel file, every one a finite number.
fn values(code: &str, file: &ChannelFile) -> Result<Vec<f64>, MmeErrorKind> {
    file.values
        .iter()
        .map(|(line, text)| {
            if text.eq_ignore_ascii_case("NOVALUE") {
                return Err(MmeErrorKind::NoValue {
                    code: code.to_owned(),
                    line: *line,
                });
            }
            text.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| MmeErrorKind::NotANumber {
                    code: code.to_owned(),
                    line: *line,
                    value: text.clone(),
                })
        })
        .collect()
}

/// Reads the channels `codes` of the dataset `path` names (when `codes` is
/// empty, every channel but the time channels that is on the first one's
/// time axis) as a series: times in s, values in SI, the columns named by
/// their codes.
pub fn read_dataset(path: &Path, codes: &[String]) -> Result<CsvSeries, MmeError> {
    series_of(Dataset::open(path)?, codes).map(|(series, _)| series)
}

/// [`read_dataset`], with each file read and the SHA-256 of exactly the
/// bytes parsed from it, in reading order (what a sweep's fingerprint takes
/// for a dataset its runs share).
pub fn read_dataset_with_sha256(
    path: &Path,
    codes: &[String],
) -> Result<(CsvSeries, Vec<(PathBuf, String)>), MmeError> {
    let (series, dataset) = series_of(Dataset::open_hashing(path)?, codes)?;
    Ok((series, dataset.digests.unwrap_or_default()))
}

/// The channels `codes` of an opened dataset as a series (see
/// [`read_dataset`]), and the dataset as it stands after reading them.
fn series_of(mut dataset: Dataset, codes: &[String]) -> Result<(CsvSeries, Dataset), MmeError> {
    let all = dataset.data_codes();
    let wanted: &[String] = if codes.is_empty() { &all } else { codes };
    let mut times: Option<(String, Vec<f64>)> = None;
    let mut columns = Vec::new();
    let mut units = Vec::new();
    for code in wanted {
        let (t, v, unit) = dataset.channel(code)?;
        match &times {
            None => times = Some((code.clone(), t)),
            Some((first, t0)) => {
                if let Err(detail) = same_axis(t0, &t) {
                    if codes.is_empty() {
                        continue;
                    }
                    return Err(err(
                        &dataset.mme,
                        MmeErrorKind::DifferentTimeAxes {
                            first: first.clone(),
                            other: code.clone(),
                            detail,
                        },
                    ));
                }
            }
        }
        columns.push((code.clone(), v));
        units.push(Some(unit));
    }
    let times = match times {
        Some((_, t)) => t,
        None => {
            return Err(err(
                &dataset.chn,
                MmeErrorKind::NoChannel {
                    code: "(any)".into(),
                    available: String::new(),
                },
            ));
        }
    };
    let series = CsvSeries {
        file: dataset.mme.clone(),
        times,
        columns,
        units,
    };
    Ok((series, dataset))
}

/// One channel to write: uniformly sampled from `t0_s` every `dt_s`.
#[derive(Clone, Debug, PartialEq)]
pub struct MmeChannel {
    /// The 16-character ISO code.
    pub code: String,
    /// The channel's name.
    pub name: String,
    /// The values' unit, as written.
    pub unit: Unit,
    /// `0` unfiltered, else the CFC class.
    pub cfc: &'static str,
    /// The time of the first sample \[s\].
    pub t0_s: f64,
    /// The sampling interval \[s\].
    pub dt_s: f64,
    /// The samples, in `unit`.
    pub values: Vec<f64>,
}

/// A dataset to write: the test's name (the files' stem), the test header
/// and the channels. Every channel file also gets `Data source`.
#[derive(Clone, Debug, PartialEq)]
pub struct MmeTest {
    /// The files' stem.
    pub name: String,
    /// The `.mme` file's lines.
    pub header: Header,
    /// Every channel file's `Data source`.
    pub data_source: String,
    /// The channels, numbered 001, 002, … in this order.
    pub channels: Vec<MmeChannel>,
}

/// A number with every digit it needs to read back the same (`{:e}`, the
/// shortest round-trip form: 17 significant digits at most).
pub fn number_text(v: f64) -> String {
    format!("{v:e}")
}

/// The channel file's text: its header lines, then one value per line.
pub fn channel_text(header: &Header, values: &[f64]) -> String {
    let mut text = header.text();
    for v in values {
        text.push_str(&number_text(*v));
        text.push('\n');
    }
    text
}

/// The files of `test`, as (path relative to the dataset folder, text).
pub fn dataset_files(test: &MmeTest) -> Vec<(PathBuf, String)> {
    dataset_parts(test)
        .into_iter()
        .map(|(path, header, values)| {
            let mut text = header;
            for v in values {
                text.push_str(&number_text(*v));
                text.push('\n');
            }
            (path, text)
        })
        .collect()
}

/// The files of `test`, as (path relative to the dataset folder, header
/// text, the values that follow it, one a line).
fn dataset_parts(test: &MmeTest) -> Vec<(PathBuf, String, &[f64])> {
    let mut files = vec![(
        PathBuf::from(format!("{}.mme", test.name)),
        test.header.text(),
        &[][..],
    )];
    let mut chn = Header::default();
    chn.set("Instrumentation standard", "SAE J211 / ISO 6487");
    chn.set("Number of channels", &test.channels.len().to_string());
    for (i, c) in test.channels.iter().enumerate() {
        chn.set(
            &format!("Name of channel {:03}", i + 1),
            &format!("{} / {}", c.code, c.name),
        );
    }
    let folder = Path::new(CHANNEL_FOLDER);
    files.push((
        folder.join(format!("{}.chn", test.name)),
        chn.text(),
        &[][..],
    ));
    for (i, c) in test.channels.iter().enumerate() {
        let mut h = Header::default();
        for (name, value) in [
            ("Name of the channel", c.name.clone()),
            ("Laboratory channel code", "NOVALUE".into()),
            ("Customer channel code", "NOVALUE".into()),
            ("Channel code", c.code.clone()),
            (
                "Name of the dimension",
                c.code.get(12..14).unwrap_or("NOVALUE").to_owned(),
            ),
            (
                "Direction",
                c.code.get(14..15).unwrap_or("NOVALUE").to_owned(),
            ),
            ("Channel frequency class", c.cfc.to_owned()),
            ("Unit", c.unit.mme().to_owned()),
            ("Reference system", "SAE J211".into()),
            ("Transducer type", "NOVALUE".into()),
            ("Pre-filter type", "NOVALUE".into()),
            ("Cut off frequency", "NOVALUE".into()),
            ("Channel amplitude class", "NOVALUE".into()),
            ("Sampling interval", number_text(c.dt_s)),
            ("Bit resolution", "NOVALUE".into()),
            ("Time of first sample", number_text(c.t0_s)),
            ("Number of samples", c.values.len().to_string()),
            ("Reference channel", "implicit".into()),
            ("Data source", test.data_source.clone()),
        ] {
            h.set(name, &value);
        }
        files.push((
            folder.join(format!("{}.{:03}", test.name, i + 1)),
            h.text(),
            &c.values[..],
        ));
    }
    files
}

/// Writes `test` into the folder `dir` (created), each file written whole
/// (under a temporary name, then renamed). A channel's values are streamed
/// into its file as they are formatted, never held as text.
pub fn write_dataset(dir: &Path, test: &MmeTest) -> Result<(), OutputError> {
    use std::io::Write as _;
    let channel_dir = dir.join(CHANNEL_FOLDER);
    std::fs::create_dir_all(&channel_dir).map_err(|e| OutputError::new(&channel_dir, e))?;
    for (path, header, values) in dataset_parts(test) {
        let target = dir.join(path);
        let mut file = AtomicFile::create(&target)?;
        let written = file.write_all(header.as_bytes()).and_then(|()| {
            values
                .iter()
                .try_for_each(|v| writeln!(file, "{}", NumberText(*v)))
        });
        written.map_err(|e| OutputError::new(&target, e))?;
        file.commit()?;
    }
    Ok(())
}

/// [`number_text`] without a string of its own.
struct NumberText(f64);

impl std::fmt::Display for NumberText {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:e}", self.0)
    }
}

/// The filter-class letter of a CFC class (ISO-MME code's last character).
pub fn filter_letter(class: f64) -> char {
    match class as u32 {
        1000 => 'A',
        600 => 'B',
        180 => 'C',
        60 => 'D',
        _ => 'X',
    }
}

/// A copy of the lab fixture `tests/fixtures/lab/LAB01` in `dir`; its
/// `.mme` file (for tests that edit or spoil a dataset's files).
#[cfg(test)]
pub(crate) fn copy_lab01(dir: &Path) -> PathBuf {
    let from = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/lab/LAB01");
    std::fs::create_dir_all(dir.join(CHANNEL_FOLDER)).unwrap();
    for entry in ["LAB01.mme", "Channel/LAB01.chn"]
        .into_iter()
        .map(str::to_owned)
        .chain((1..=7).map(|i| format!("Channel/LAB01.{i:03}")))
    {
        std::fs::copy(from.join(&entry), dir.join(&entry)).unwrap();
    }
    dir.join("LAB01.mme")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(class: &str) -> Header {
        let mut h = Header::default();
        h.set("Channel frequency class", class);
        h
    }

    #[test]
    fn the_class_is_the_letters_and_the_headers_when_they_agree() {
        let of = |code: &str, class: &str| StatedClass::of(code, &header(class));
        assert_eq!(of("11HEAD0000H3ACXP", "NOVALUE"), StatedClass::Unfiltered);
        assert_eq!(of("11HEAD0000H3ACX0", ""), StatedClass::Unfiltered);
        assert_eq!(of("11HEAD0000H3ACX0", "0"), StatedClass::Unfiltered);
        assert_eq!(of("11HEAD0000H3ACXA", "NOVALUE"), StatedClass::Cfc(1000));
        assert_eq!(of("11HEAD0000H3ACX0", "1000"), StatedClass::Cfc(1000));
        assert_eq!(of("11HEAD0000H3ACXA", "CFC 1000"), StatedClass::Cfc(1000));
        assert_eq!(of("11HEAD0000H3ACXC", "180"), StatedClass::Cfc(180));
        for (code, class) in [
            ("11HEAD0000H3ACXA", "180"),
            ("11HEAD0000H3ACXX", ""),
            ("11HEAD0000H3ACX0", "250"),
        ] {
            assert!(
                matches!(of(code, class), StatedClass::Other(_)),
                "{code} {class}"
            );
        }
    }

    #[test]
    fn windows_1252_decodes_and_a_bom_is_not_text() {
        let t = TextFile::decode(b"\xEF\xBB\xBFUnit :g\r\n".to_vec()).unwrap();
        assert!(t.bom && t.crlf && t.encoding == Encoding::Utf8);
        assert_eq!(t.text, "Unit :g\r\n");
        let t = TextFile::decode(b"Unit :\xB5m\n\x80".to_vec()).unwrap();
        assert_eq!(t.encoding, Encoding::Windows1252);
        assert_eq!(t.text, "Unit :µm\n€");
        assert!(matches!(
            TextFile::decode(b"a\0".to_vec()),
            Err(MmeErrorKind::NotText { offset: 1 })
        ));
    }

    /// The dataset reader that hashes what it reads refuses what
    /// [`read_dataset`] refuses, with the same message, whatever the
    /// hostile file (a FIFO, a directory, a symlink loop, an oversize
    /// sparse file, a NUL, a list or channel file missing, a code not
    /// listed); on a good dataset it gives the same series, and for every
    /// file it opened (the same files, in the same order) the SHA-256 of
    /// the file's bytes.
    #[test]
    fn hostile_the_hashing_dataset_reader_is_read_dataset_with_digests() {
        use std::os::unix::fs::symlink;
        let code = "11HEAD0000H3ACXP".to_owned();
        let dir = tempfile::tempdir().unwrap();
        fn channel(d: &Path) -> PathBuf {
            d.join("Channel/LAB01.002")
        }
        type Spoil = Box<dyn Fn(&Path)>;
        let cases: Vec<(&str, Spoil)> = vec![
            (
                "fifo",
                Box::new(|d| {
                    std::fs::remove_file(channel(d)).unwrap();
                    rustix::fs::mknodat(
                        rustix::fs::CWD,
                        channel(d),
                        rustix::fs::FileType::Fifo,
                        rustix::fs::Mode::from_raw_mode(0o600),
                        0,
                    )
                    .unwrap();
                }),
            ),
            (
                "directory",
                Box::new(|d| {
                    std::fs::remove_file(channel(d)).unwrap();
                    std::fs::create_dir(channel(d)).unwrap();
                }),
            ),
            (
                "loop",
                Box::new(|d| {
                    std::fs::remove_file(channel(d)).unwrap();
                    symlink("LAB01.002", channel(d)).unwrap();
                }),
            ),
            (
                "oversize",
                Box::new(|d| {
                    let f = std::fs::File::create(channel(d)).unwrap();
                    f.set_len(MAX_DATASET_BYTES + 1).unwrap();
                }),
            ),
            (
                "nul",
                Box::new(|d| {
                    let mut bytes = std::fs::read(channel(d)).unwrap();
                    let at = bytes.len() - 3;
                    bytes[at] = 0;
                    std::fs::write(channel(d), bytes).unwrap();
                }),
            ),
            (
                "no list",
                Box::new(|d| std::fs::remove_file(d.join("Channel/LAB01.chn")).unwrap()),
            ),
            (
                "no channel file",
                Box::new(|d| std::fs::remove_file(channel(d)).unwrap()),
            ),
            (
                "no header",
                Box::new(|d| std::fs::remove_file(d.join("LAB01.mme")).unwrap()),
            ),
        ];
        for (i, (what, spoil)) in cases.iter().enumerate() {
            let d = dir.path().join(i.to_string());
            let mme = copy_lab01(&d);
            spoil(&d);
            let want = read_dataset(&mme, std::slice::from_ref(&code))
                .expect_err(what)
                .to_string();
            let got = read_dataset_with_sha256(&mme, std::slice::from_ref(&code))
                .expect_err(what)
                .to_string();
            assert_eq!(got, want, "{what}");
        }
        let d = dir.path().join("good");
        let mme = copy_lab01(&d);
        let unlisted = read_dataset_with_sha256(&mme, &["11HEAD0000H3ACXQ".to_owned()])
            .expect_err("not listed")
            .to_string();
        assert_eq!(
            unlisted,
            read_dataset(&mme, &["11HEAD0000H3ACXQ".to_owned()])
                .unwrap_err()
                .to_string()
        );
        let ((series, digests), opened) = crate::io::recording_opens(|| {
            read_dataset_with_sha256(&mme, std::slice::from_ref(&code)).unwrap()
        });
        assert_eq!(
            series,
            read_dataset(&mme, std::slice::from_ref(&code)).unwrap()
        );
        let files: Vec<PathBuf> = digests.iter().map(|(p, _)| p.clone()).collect();
        assert_eq!(
            files, opened,
            "every file opened, and only those, is hashed"
        );
        assert!(files.len() >= 3, "{files:?}");
        for (path, sha256) in &digests {
            let bytes = std::fs::read(path).unwrap();
            assert_eq!(*sha256, crate::io::sha256_hex(&bytes), "{}", path.display());
        }
    }
}
