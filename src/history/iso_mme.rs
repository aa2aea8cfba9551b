//! ISO/TS 13499 (ISO-MME 1.6) datasets: the writer of our exports and the
//! strict reader that turns a dataset into the same [`CsvSeries`] a CSV
//! gives (times in s, values converted to SI, each column's unit known).
//!
//! Layout: `<dir>/<test>.mme` (the test header), `<dir>/Channel/<test>.chn`
//! (the channel list: `Name of channel 001 :<code> / <name>`, …) and
//! `<dir>/Channel/<test>.001`, `.002`, … (one channel each: `Name :value`
//! header lines, the name padded to column 29, then one value per line).
//!
//! What the reader refuses (each a [`MmeErrorKind`] naming the file, the
//! channel and the rule): more than [`MAX_DATASET_BYTES`] read in all; a
//! folder without exactly one `.mme` file; no channel list; a channel not
//! in the list; a `NOVALUE` sample, or one that is not a finite number; a
//! unit it does not know ([`Unit::from_mme`]); a count of values that
//! disagrees with `Number of samples`; an implicit time axis without
//! `Time of first sample` and a positive `Sampling interval`; an explicit
//! one whose `Reference channel name` cannot be resolved to a time channel
//! of the dataset in s or ms, as long as the channel, strictly increasing;
//! channels read together on different time axes.

use super::csv_read::CsvSeries;
use super::unit::Unit;
use crate::output::{AtomicFile, OutputError};
use std::io::Read;
use std::path::{Path, PathBuf};

/// The most a dataset may hold, all its files together: the same 64 MiB a
/// CSV history may have ([`super::MAX_CSV_BYTES`]), for the same reasons.
pub const MAX_DATASET_BYTES: u64 = super::MAX_CSV_BYTES;

/// The folder of a dataset's channel files.
pub const CHANNEL_FOLDER: &str = "Channel";

/// A dataset that cannot be used: the file, and the rule it breaks.
#[derive(Debug, thiserror::Error)]
#[error("{}: {kind}", file.display())]
pub struct MmeError {
    pub file: PathBuf,
    pub kind: MmeErrorKind,
}

/// Which rule a dataset breaks. Lines count from 1.
#[derive(Debug, thiserror::Error)]
pub enum MmeErrorKind {
    #[error("cannot read: {0}")]
    Io(#[source] std::io::Error),
    #[error(
        "more than the {limit} bytes a dataset may have (all its files together): not a time history?"
    )]
    TooLarge { limit: u64 },
    #[error("not UTF-8 text (or holds a NUL byte): an ISO-MME file is text")]
    NotText,
    #[error("the folder holds {found} `.mme` files: a dataset folder holds exactly one")]
    MmeFiles { found: usize },
    #[error("no channel list `{CHANNEL_FOLDER}/<test>.chn` beside the `.mme` file")]
    NoChannelList,
    #[error(
        "`Number of channels` says {declared}, the list names {found}: the list must name every channel"
    )]
    ChannelCount { declared: usize, found: usize },
    #[error("no channel `{code}` in the dataset (it has: {available})")]
    NoChannel { code: String, available: String },
    #[error("channel `{code}`, line {line}: NOVALUE: a missing sample cannot be used")]
    NoValue { code: String, line: usize },
    #[error("channel `{code}`, line {line}: {value:?} is not a finite number")]
    NotANumber {
        code: String,
        line: usize,
        value: String,
    },
    #[error(
        "channel `{code}`: unit {unit:?} is not one the reader knows (g, m/s**2, m, mm, m/s, km/h, rad, deg, rad/s, deg/s, N, kN, Nm, s, ms, J)"
    )]
    UnknownUnit { code: String, unit: String },
    #[error("channel `{code}`: no `{field}` line: {why}")]
    MissingField {
        code: String,
        field: &'static str,
        why: &'static str,
    },
    #[error("channel `{code}`: `{field}` = {value:?} is not {what}")]
    BadField {
        code: String,
        field: &'static str,
        value: String,
        what: &'static str,
    },
    #[error(
        "channel `{code}`: {found} values, but `Number of samples` says {declared}: the count must agree"
    )]
    CountMismatch {
        code: String,
        declared: usize,
        found: usize,
    },
    #[error("channel `{code}`: the explicit time channel {reference:?} cannot be resolved: {why}")]
    UnresolvedTimeChannel {
        code: String,
        reference: String,
        why: String,
    },
    #[error(
        "channels `{first}` and `{other}` have different time axes: channels read together must share one"
    )]
    DifferentTimeAxes { first: String, other: String },
    #[error("channel `{code}`: {found} samples, fewer than the 2 a history needs")]
    TooFewSamples { code: String, found: usize },
}

impl MmeErrorKind {
    /// The rule broken, without the values.
    pub fn rule(&self) -> &'static str {
        match self {
            MmeErrorKind::Io(_) => "io",
            MmeErrorKind::TooLarge { .. } => "too large",
            MmeErrorKind::NotText => "not text",
            MmeErrorKind::MmeFiles { .. } => "not one .mme file",
            MmeErrorKind::NoChannelList => "no channel list",
            MmeErrorKind::ChannelCount { .. } => "channel count",
            MmeErrorKind::NoChannel { .. } => "no such channel",
            MmeErrorKind::NoValue { .. } => "NOVALUE sample",
            MmeErrorKind::NotANumber { .. } => "not a number",
            MmeErrorKind::UnknownUnit { .. } => "unknown unit",
            MmeErrorKind::MissingField { .. } => "missing field",
            MmeErrorKind::BadField { .. } => "bad field",
            MmeErrorKind::CountMismatch { .. } => "count mismatch",
            MmeErrorKind::UnresolvedTimeChannel { .. } => "unresolved time channel",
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

/// `Name<padding>:value` lines, in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Header {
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

/// One channel file: its header, and its value lines (trimmed, with their
/// 1-based line numbers), trailing blank lines dropped.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelFile {
    pub header: Header,
    pub values: Vec<(usize, String)>,
}

fn parse_channel_file(text: &str) -> ChannelFile {
    let mut header = Header::default();
    let mut values = Vec::new();
    let mut in_header = true;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if in_header {
            if let Some(pair) = parse_header_line(line) {
                header.lines.push(pair);
                continue;
            }
            in_header = false;
        }
        values.push((i + 1, line.to_owned()));
    }
    while values.last().is_some_and(|(_, v)| v.is_empty()) {
        values.pop();
    }
    ChannelFile { header, values }
}

/// A dataset opened: where its files are, and its channel list.
#[derive(Clone, Debug)]
pub struct Dataset {
    /// The `.mme` file.
    pub mme: PathBuf,
    /// The `.chn` file.
    pub chn: PathBuf,
    /// (code, name, file) per channel, in list order.
    pub channels: Vec<(String, String, PathBuf)>,
    read: u64,
}

fn err(file: &Path, kind: MmeErrorKind) -> MmeError {
    MmeError {
        file: file.to_owned(),
        kind,
    }
}

impl Dataset {
    /// Opens the dataset `path` names (its `.mme` file, or its folder) and
    /// reads its channel list.
    pub fn open(path: &Path) -> Result<Dataset, MmeError> {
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
        };
        // the test header must be there and text
        dataset.read_text(&mme)?;
        let stem = mme.file_stem().unwrap_or_default().to_owned();
        let folder = mme.parent().unwrap_or(Path::new(".")).join(CHANNEL_FOLDER);
        let chn = folder.join(Path::new(&stem).with_extension("chn"));
        if !chn.is_file() {
            return Err(err(&mme, MmeErrorKind::NoChannelList));
        }
        let text = dataset.read_text(&chn)?;
        let mut declared = None;
        for line in text.lines() {
            let Some((name, value)) = parse_header_line(line) else {
                continue;
            };
            if name == "Number of channels" {
                declared = value.parse::<usize>().ok();
            } else if let Some(number) = name.strip_prefix("Name of channel ") {
                let (code, label) = match value.split_once('/') {
                    Some((c, l)) => (c.trim(), l.trim()),
                    None => (value.trim(), ""),
                };
                let file = folder.join(format!("{}.{}", stem.to_string_lossy(), number.trim()));
                dataset
                    .channels
                    .push((code.to_owned(), label.to_owned(), file));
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

    /// Reads one file of the dataset as text, within the dataset's bound.
    fn read_text(&mut self, path: &Path) -> Result<String, MmeError> {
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
        if bytes.contains(&0) {
            return Err(err(path, MmeErrorKind::NotText));
        }
        String::from_utf8(bytes).map_err(|_| err(path, MmeErrorKind::NotText))
    }

    /// The file of the channel `code`; the error lists the codes there are.
    pub fn channel_file(&self, code: &str) -> Result<&Path, MmeError> {
        self.channels
            .iter()
            .find(|(c, _, _)| c == code)
            .map(|(_, _, f)| f.as_path())
            .ok_or_else(|| {
                err(
                    &self.chn,
                    MmeErrorKind::NoChannel {
                        code: code.to_owned(),
                        available: self
                            .channels
                            .iter()
                            .map(|(c, _, _)| c.as_str())
                            .collect::<Vec<_>>()
                            .join(", "),
                    },
                )
            })
    }

    /// The raw channel file of `code`, parsed but not checked.
    pub fn raw_channel(&mut self, code: &str) -> Result<(PathBuf, ChannelFile), MmeError> {
        let path = self.channel_file(code)?.to_owned();
        let text = self.read_text(&path)?;
        Ok((path, parse_channel_file(&text)))
    }

    /// The channel `code`: its times \[s\], its values converted to SI, and
    /// that SI unit.
    pub fn channel(&mut self, code: &str) -> Result<(Vec<f64>, Vec<f64>, Unit), MmeError> {
        let (path, file) = self.raw_channel(code)?;
        let e = |kind| err(&path, kind);
        let unit_text = file.header.get("Unit").ok_or_else(|| {
            e(MmeErrorKind::MissingField {
                code: code.to_owned(),
                field: "Unit",
                why: "every channel needs its unit",
            })
        })?;
        let unit = Unit::from_mme(unit_text).ok_or_else(|| {
            e(MmeErrorKind::UnknownUnit {
                code: code.to_owned(),
                unit: unit_text.to_owned(),
            })
        })?;
        let raw = values(code, &file).map_err(e)?;
        let declared = file.header.get("Number of samples").ok_or_else(|| {
            e(MmeErrorKind::MissingField {
                code: code.to_owned(),
                field: "Number of samples",
                why: "the count the values are checked against",
            })
        })?;
        let declared: usize = declared.parse().map_err(|_| {
            e(MmeErrorKind::BadField {
                code: code.to_owned(),
                field: "Number of samples",
                value: declared.to_owned(),
                what: "a whole number",
            })
        })?;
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
        let factor = unit.to_si();
        Ok((times, raw.iter().map(|v| v * factor).collect(), unit.si()))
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
        match header.get("Reference channel").map(str::to_ascii_lowercase) {
            Some(r) if r == "explicit" => {
                let reference = header
                    .get("Reference channel name")
                    .unwrap_or("")
                    .to_owned();
                let unresolved = |why: String| {
                    e(MmeErrorKind::UnresolvedTimeChannel {
                        code: code.to_owned(),
                        reference: reference.clone(),
                        why,
                    })
                };
                if reference.is_empty() || reference == "NOVALUE" {
                    return Err(unresolved("no `Reference channel name`".into()));
                }
                if reference == code {
                    return Err(unresolved("it names the channel itself".into()));
                }
                let (tpath, tfile) = self
                    .raw_channel(&reference)
                    .map_err(|x| unresolved(x.to_string()))?;
                let to_s = match tfile.header.get("Unit").and_then(Unit::from_mme) {
                    Some(Unit::S) => 1.0,
                    Some(Unit::Ms) => 1e-3,
                    _ => {
                        return Err(unresolved(format!(
                            "{}: its unit is not s or ms",
                            tpath.display()
                        )));
                    }
                };
                let t = values(&reference, &tfile).map_err(|x| unresolved(x.to_string()))?;
                if t.len() != n {
                    return Err(unresolved(format!("{} times for {n} values", t.len())));
                }
                if t.windows(2).any(|w| w[1] <= w[0]) {
                    return Err(unresolved("its times do not strictly increase".into()));
                }
                Ok(t.iter().map(|v| v * to_s).collect())
            }
            None => implicit(number, n, &|dt| {
                e(MmeErrorKind::BadField {
                    code: code.to_owned(),
                    field: "Sampling interval",
                    value: dt.to_string(),
                    what: "a positive number of seconds",
                })
            }),
            Some(r) if r == "implicit" => implicit(number, n, &|dt| {
                e(MmeErrorKind::BadField {
                    code: code.to_owned(),
                    field: "Sampling interval",
                    value: dt.to_string(),
                    what: "a positive number of seconds",
                })
            }),
            Some(r) => Err(e(MmeErrorKind::BadField {
                code: code.to_owned(),
                field: "Reference channel",
                value: r,
                what: "`implicit` or `explicit`",
            })),
        }
    }
}

/// t0 + k·dt from `Time of first sample` and `Sampling interval`.
fn implicit(
    number: impl Fn(&'static str) -> Result<f64, MmeError>,
    n: usize,
    not_positive: &dyn Fn(f64) -> MmeError,
) -> Result<Vec<f64>, MmeError> {
    let t0 = number("Time of first sample")?;
    let dt = number("Sampling interval")?;
    if dt <= 0.0 {
        return Err(not_positive(dt));
    }
    Ok((0..n).map(|k| t0 + k as f64 * dt).collect())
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

/// Reads the channels `codes` of the dataset `path` names (every channel
/// on the first channel's time axis when `codes` is empty) as a series:
/// times in s, values in SI, the columns named by their codes.
pub fn read_dataset(path: &Path, codes: &[String]) -> Result<CsvSeries, MmeError> {
    let mut dataset = Dataset::open(path)?;
    let all: Vec<String> = dataset.channels.iter().map(|c| c.0.clone()).collect();
    let wanted: &[String] = if codes.is_empty() { &all } else { codes };
    let mut times: Option<(String, Vec<f64>)> = None;
    let mut columns = Vec::new();
    let mut units = Vec::new();
    for code in wanted {
        let (t, v, unit) = dataset.channel(code)?;
        match &times {
            None => times = Some((code.clone(), t)),
            Some((first, t0)) if *t0 != t => {
                if codes.is_empty() {
                    continue;
                }
                return Err(err(
                    &dataset.mme,
                    MmeErrorKind::DifferentTimeAxes {
                        first: first.clone(),
                        other: code.clone(),
                    },
                ));
            }
            Some(_) => {}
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
    Ok(CsvSeries {
        file: dataset.mme.clone(),
        times,
        columns,
        units,
    })
}

/// One channel to write: uniformly sampled from `t0_s` every `dt_s`.
#[derive(Clone, Debug, PartialEq)]
pub struct MmeChannel {
    /// The 16-character ISO code.
    pub code: String,
    pub name: String,
    /// The values' unit, as written.
    pub unit: Unit,
    /// `0` unfiltered, else the CFC class.
    pub cfc: &'static str,
    pub t0_s: f64,
    pub dt_s: f64,
    pub values: Vec<f64>,
}

/// A dataset to write: the test's name (the files' stem), the test header
/// and the channels. Every channel file also gets `Data source`.
#[derive(Clone, Debug, PartialEq)]
pub struct MmeTest {
    pub name: String,
    pub header: Header,
    pub data_source: String,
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
