//! `occupant filter`: the SAE J211 / ISO 6487 channel filter applied to
//! channels of a uniformly sampled CSV (every other column copied as it
//! is) or of an ISO-MME dataset (written as a dataset: the filtered
//! channels rewritten in their files' own format, every other file byte
//! for byte). The limits are `hic`'s ([`super::hic`]).

use super::hic::{ToolError, coefficients, filtered, sample_period};
use crate::compare::outcome::Status;
use crate::injury::cfc::Cfc;
use crate::io::iso_mme::{self, Dataset, Encoding, TextFile};
use crate::io::{CsvSeries, CsvTime, ReadOptions, StatedClass, read_series, write_row};
use crate::io::{OutputError, write_atomic};
use std::path::{Path, PathBuf};

/// Writes `out`: the file with the named channels J211-filtered, every other
/// column as it was. Each channel may be named once. A CSV gives a CSV (its
/// time column `time`, written back under its name and unit); an ISO-MME
/// dataset gives a dataset in the folder `out` (see [`filter_dataset`]).
/// Returns what was not copied: for a dataset, the entries of its folders
/// that are not part of it; for a CSV, nothing.
pub fn filter_csv(
    path: &Path,
    time: &CsvTime,
    cfc: Cfc,
    channels: &[String],
    out: &Path,
) -> Result<Vec<PathBuf>, ToolError> {
    for (i, name) in channels.iter().enumerate() {
        if channels[..i].contains(name) {
            return Err(ToolError::RepeatedChannel {
                channel: name.clone(),
            });
        }
    }
    if iso_mme::is_dataset(path) {
        return filter_dataset(path, cfc, channels, out);
    }
    let series = read_series(
        path,
        &ReadOptions {
            time: time.clone(),
            channels: Vec::new(),
        },
    )?;
    for name in channels {
        series.column(name)?;
    }
    let filter = coefficients(path, cfc, sample_period(&series)?)?;
    let CsvSeries {
        times, mut columns, ..
    } = series;
    for (name, values) in columns.iter_mut() {
        if channels.contains(name) {
            *values = filtered(path, name, &filter, values)?;
        }
    }
    let mut writer = csv::Writer::from_writer(Vec::new());
    let io = |e: csv::Error| OutputError::new(out, std::io::Error::other(e));
    let header = std::iter::once(time.name.as_str()).chain(columns.iter().map(|(n, _)| n.as_str()));
    writer.write_record(header).map_err(io)?;
    for (k, t) in times.iter().enumerate() {
        // back in the time column's own unit
        let t = if time.to_s == 1.0 { *t } else { t / time.to_s };
        write_row(
            &mut writer,
            std::iter::once(t).chain(columns.iter().map(|(_, v)| v[k])),
        )
        .map_err(io)?;
    }
    let bytes = writer
        .into_inner()
        .map_err(|e| OutputError::new(out, e.into_error()))?;
    // never over the file read
    let inputs = [path];
    crate::io::not_an_input(
        out,
        &crate::io::Owner::new(crate::io::Command::Filter, &inputs),
    )?;
    // nor over a file it did not write: only an earlier filtered CSV of
    // the same columns is replaced
    let first_line = bytes.split(|&b| b == b'\n').next().unwrap_or(&[]);
    crate::io::claim_file(out, first_line)?;
    write_atomic(out, &bytes)?;
    Ok(Vec::new())
}

/// How the values of a channel file are written, so a rewritten channel
/// is written the same way.
#[derive(Clone, Copy, Debug, PartialEq)]
enum NumberStyle {
    /// `12.345`: this many decimals.
    Fixed { decimals: usize },
    /// `1.2345E+02`: this many mantissa decimals, `E` or `e`, a `+` on
    /// positive exponents, exponent digits padded to this width.
    Exponent {
        decimals: usize,
        upper: bool,
        plus: bool,
        width: usize,
    },
    /// The shortest form that reads back the same (our own exports').
    Shortest,
}

impl NumberStyle {
    /// The style of `values` (trimmed number texts).
    fn of<'a>(values: impl Iterator<Item = &'a str> + Clone) -> NumberStyle {
        let decimals = |t: &str| {
            let mantissa = t.split(['e', 'E']).next().unwrap_or("");
            mantissa.split_once('.').map_or(0, |(_, d)| d.len())
        };
        let exp = values.clone().filter(|t| t.contains(['e', 'E']));
        if exp.clone().next().is_none() {
            return NumberStyle::Fixed {
                decimals: values.map(decimals).max().unwrap_or(0),
            };
        }
        let exponents: Vec<&str> = exp
            .clone()
            .filter_map(|t| t.split(['e', 'E']).nth(1))
            .collect();
        let plus = exponents.iter().any(|e| e.starts_with('+'));
        let width = exponents
            .iter()
            .map(|e| e.trim_start_matches(['+', '-']).len())
            .min()
            .unwrap_or(1);
        let ds: Vec<usize> = exp.clone().map(decimals).collect();
        let same = ds.windows(2).all(|w| w[0] == w[1]);
        if !same && !plus && width == 1 {
            return NumberStyle::Shortest;
        }
        NumberStyle::Exponent {
            decimals: ds.into_iter().max().unwrap_or(0),
            upper: exp.clone().any(|t| t.contains('E')),
            plus,
            width,
        }
    }

    /// `v` in this style; a value that rounds to zero is written without
    /// a sign (`0.0000`, not `-0.0000`).
    fn format(self, v: f64) -> String {
        let text = self.format_signed(v);
        match text.strip_prefix('-') {
            Some(rest)
                if rest
                    .split(['e', 'E'])
                    .next()
                    .is_some_and(|m| m.bytes().all(|b| b == b'0' || b == b'.')) =>
            {
                rest.to_owned()
            }
            _ => text,
        }
    }

    fn format_signed(self, v: f64) -> String {
        match self {
            NumberStyle::Fixed { decimals } => format!("{v:.decimals$}"),
            NumberStyle::Shortest => iso_mme::number_text(v),
            NumberStyle::Exponent {
                decimals,
                upper,
                plus,
                width,
            } => {
                let text = format!("{v:.decimals$e}");
                let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
                let e: i32 = exponent.parse().unwrap_or(0);
                let sign = if e < 0 {
                    "-"
                } else if plus {
                    "+"
                } else {
                    ""
                };
                format!(
                    "{mantissa}{}{sign}{:0width$}",
                    if upper { 'E' } else { 'e' },
                    e.unsigned_abs()
                )
            }
        }
    }
}

/// `text` in the file's encoding (every character of a decoded file has a
/// byte in its encoding; what we write is ASCII).
fn encode(text: &str, encoding: Encoding) -> Vec<u8> {
    match encoding {
        Encoding::Utf8 => text.as_bytes().to_vec(),
        Encoding::Windows1252 => text
            .chars()
            .map(|c| {
                let u = c as u32;
                if u < 0x80 || (0xA0..=0xFF).contains(&u) {
                    u as u8
                } else {
                    (0x80u8..=0x9F)
                        .find(|b| {
                            let t = TextFile::decode(vec![*b]).expect("no NUL");
                            t.text.starts_with(c)
                        })
                        .unwrap_or(b'?')
                }
            })
            .collect(),
    }
}

/// The file rewritten: line `n` (from 1) replaced by `edit(n, line)` when
/// it returns a text, every other byte as it was (the byte-order mark, the
/// encoding, each line's end).
fn rewrite(
    file: &TextFile,
    mut edit: impl FnMut(usize, &str) -> Option<String>,
    mut insert_after: impl FnMut(usize) -> Option<String>,
) -> Vec<u8> {
    let mut out = Vec::with_capacity(file.bytes.len());
    if file.bom {
        out.extend_from_slice(b"\xEF\xBB\xBF");
    }
    let eol: &[u8] = if file.crlf { b"\r\n" } else { b"\n" };
    for (i, raw) in file.raw_lines().into_iter().enumerate() {
        let (body, end): (&[u8], &[u8]) = if let Some(b) = raw.strip_suffix(b"\r\n") {
            (b, b"\r\n")
        } else if let Some(b) = raw.strip_suffix(b"\n") {
            (b, b"\n")
        } else {
            (raw, b"")
        };
        let line = TextFile::decode(body.to_vec())
            .map(|t| t.text)
            .unwrap_or_default();
        match edit(i + 1, &line) {
            Some(new) => {
                out.extend(encode(&new, file.encoding));
                out.extend_from_slice(end);
            }
            None => out.extend_from_slice(raw),
        }
        if let Some(extra) = insert_after(i + 1) {
            if end.is_empty() {
                out.extend_from_slice(eol);
            }
            out.extend(encode(&extra, file.encoding));
            out.extend_from_slice(eol);
        }
    }
    out
}

/// A header line with a new value: the name, its padding, the colon and
/// the space after it kept.
fn with_value(line: &str, value: &str) -> String {
    match line.split_once(':') {
        Some((name, old)) => {
            let lead = &old[..old.len() - old.trim_start().len()];
            let trail = &old[old.trim_end().len()..];
            format!("{name}:{lead}{value}{trail}")
        }
        None => line.to_owned(),
    }
}

/// Filters channels of an ISO-MME dataset into a new dataset, the folder
/// `out` (replaced whole). Every file but the filtered channels' and the
/// channel list is copied byte for byte (each checked first: text, every
/// value a number or `NOVALUE`, as many as it says). A filtered channel's
/// file keeps its encoding, byte-order mark, line ends, padding and
/// number style (decimals, or exponent form); only its values (in the
/// file's own unit: the filter is linear), its `Channel frequency class`
/// and its `Channel code` change, the code's last character becoming the
/// class letter (A: CFC 1000, B: 600, C: 180, D: 60), also in the list.
/// What the dataset's folder or its `Channel/` folder holds beyond the
/// dataset (its .mme, the channel list and the channels listed) is not
/// copied: it is returned, relative to the dataset's folder, to be named.
pub fn filter_dataset(
    path: &Path,
    cfc: Cfc,
    channels: &[String],
    out: &Path,
) -> Result<Vec<PathBuf>, ToolError> {
    let mut dataset = Dataset::open(path)?;
    let series = dataset.read_stated(channels)?;
    let filter = coefficients(&series.file, cfc, sample_period(&series.series())?)?;
    let letter = iso_mme::filter_letter(cfc.class());
    let renamed = |code: &str| {
        let mut c: Vec<char> = code.chars().collect();
        if let Some(last) = c.last_mut() {
            *last = letter;
        }
        c.into_iter().collect::<String>()
    };
    // the output must state true classes and stay readable: no time
    // channel (others refer to it by its code), no class above the one
    // the data already has, no code that another channel holds
    for c in &series.channels {
        let refuse = |why: String| ToolError::FilterChannel {
            file: dataset.chn.clone(),
            channel: c.code.clone(),
            why,
        };
        if iso_mme::is_time_code(&c.code) {
            return Err(refuse("it is a time channel (dimension TI)".into()));
        }
        if let StatedClass::Cfc(stated) = c.class
            && f64::from(stated) < cfc.class()
        {
            return Err(refuse(format!(
                "it is already at CFC {stated}, and filtering at CFC {} cannot give back what that removed (its code would claim CFC {})",
                cfc.class(),
                cfc.class()
            )));
        }
        let new = renamed(&c.code);
        if let Some(other) = dataset
            .channels
            .iter()
            .find(|o| o.code == new && !channels.contains(&o.code))
        {
            return Err(refuse(format!(
                "its filtered code `{new}` is the code of line {} of the list",
                other.line
            )));
        }
        if let Some(other) = series
            .channels
            .iter()
            .find(|o| o.code != c.code && renamed(&o.code) == new)
        {
            return Err(refuse(format!(
                "its filtered code `{new}` is also that of `{}`",
                other.code
            )));
        }
    }
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    let base = dataset.mme.parent().unwrap_or(Path::new(".")).to_owned();
    let relative = |p: &Path| p.strip_prefix(&base).unwrap_or(p).to_owned();
    let mme = dataset.mme.clone();
    files.push((relative(&mme), dataset.read_file(&mme)?.bytes));
    let chn_path = dataset.chn.clone();
    let chn = dataset.read_file(&chn_path)?;
    let lines: Vec<(usize, String)> = dataset
        .channels
        .iter()
        .filter(|c| channels.contains(&c.code))
        .map(|c| (c.line, c.code.clone()))
        .collect();
    let chn_bytes = rewrite(
        &chn,
        |n, line| {
            let (_, code) = lines.iter().find(|(l, _)| *l == n)?;
            let (name, value) = line.split_once(':')?;
            Some(format!(
                "{name}:{}",
                value.replacen(code.as_str(), &renamed(code), 1)
            ))
        },
        |_| None,
    );
    files.push((relative(&chn_path), chn_bytes));
    for listed in dataset.channels.clone() {
        let code = &listed.code;
        if !channels.contains(code) {
            let text = dataset.check_copied(code)?;
            files.push((relative(&listed.file), text.bytes));
            continue;
        }
        let stated = series
            .channel(code)
            .expect("each filtered channel was read");
        let y = filtered(&stated.file, code, &filter, &stated.values)?;
        let (file, text, raw) = dataset.raw_channel(code)?;
        let style = NumberStyle::of(raw.values.iter().map(|(_, v)| v.as_str()));
        // values right-aligned to one width stay so
        let bodies: Vec<&str> = text.text.lines().collect();
        let value_lines: Vec<&str> = raw.values.iter().map(|(n, _)| bodies[n - 1]).collect();
        let width = value_lines.first().map(|l| l.chars().count());
        let aligned = width.is_some_and(|w| {
            value_lines.iter().all(|l| l.chars().count() == w)
                && value_lines.iter().any(|l| l.starts_with([' ', '\t']))
        });
        let by_line: std::collections::HashMap<usize, f64> = raw
            .values
            .iter()
            .zip(&y)
            .map(|((n, _), v)| (*n, *v))
            .collect();
        let header_at = |name: &str| {
            raw.header
                .lines
                .iter()
                .position(|(n, _)| n == name)
                .map(|i| raw.header_line_numbers[i])
        };
        let code_line = header_at("Channel code");
        let class_line = header_at("Channel frequency class");
        let last_header = raw.header_line_numbers.last().copied().unwrap_or(0);
        let class_text = format!("{}", cfc.class());
        let new_code = renamed(code);
        let padding_of_last = bodies
            .get(last_header.wrapping_sub(1))
            .and_then(|l| l.find(':'))
            .unwrap_or(28);
        let bytes = rewrite(
            &text,
            |n, line| {
                if Some(n) == code_line {
                    return Some(with_value(line, &new_code));
                }
                if Some(n) == class_line {
                    return Some(with_value(line, &class_text));
                }
                let v = by_line.get(&n)?;
                let number = style.format(*v);
                if aligned {
                    let w = width.unwrap_or(0);
                    return Some(format!("{number:>w$}"));
                }
                let trimmed = line.trim();
                let lead = &line[..line.len() - line.trim_start().len()];
                let trail = &line[line.trim_end().len()..];
                debug_assert!(!trimmed.is_empty());
                Some(format!("{lead}{number}{trail}"))
            },
            |n| {
                (class_line.is_none() && n == last_header).then(|| {
                    format!(
                        "{:<padding_of_last$}:{class_text}",
                        "Channel frequency class"
                    )
                })
            },
        );
        files.push((relative(&file), bytes));
    }
    // What the dataset's folder and its `Channel/` folder hold beyond the
    // dataset (its .mme, its channel list, the channels it lists) is not
    // copied, and named, so that nothing is dropped silently.
    let mut left_out: Vec<PathBuf> = Vec::new();
    let channel_dir = dataset.chn.parent().map(Path::to_owned);
    for dir in std::iter::once(base.clone()).chain(channel_dir.clone()) {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten().take(MAX_LEFT_OUT_LISTED) {
            let name = relative(&entry.path());
            let is_channel_dir = channel_dir.as_deref() == Some(entry.path().as_path());
            if !is_channel_dir && !files.iter().any(|(f, _)| *f == name) {
                left_out.push(name);
            }
        }
    }
    left_out.sort();
    // `out` must be new, empty or an earlier filter's output, and neither
    // be nor hold the dataset read.
    let inputs = [path, dataset.mme.as_path()];
    crate::io::replace_folder(
        out,
        &crate::io::Owner::new(crate::io::Command::Filter, &inputs),
        crate::io::OnError::KeepOld,
        |tmp| -> Result<(), OutputError> {
            for (name, bytes) in &files {
                // a name from the dataset's channel list never leaves the
                // output folder, whatever the reader let through
                let plain = name
                    .components()
                    .all(|c| matches!(c, std::path::Component::Normal(_)));
                if !plain {
                    return Err(OutputError::new(
                        name,
                        std::io::Error::new(
                            std::io::ErrorKind::InvalidInput,
                            "this file of the dataset would be written outside the output folder (its name, from the dataset, holds `..` or a root): refused",
                        ),
                    ));
                }
                let target = tmp.join(name);
                if let Some(parent) = target.parent() {
                    std::fs::create_dir_all(parent).map_err(|e| OutputError::new(parent, e))?;
                }
                write_atomic(&target, bytes)?;
            }
            Ok(())
        },
    )?;
    Ok(left_out)
}

/// The most entries of a dataset's folders [`filter_dataset`] looks at for
/// what it does not copy (a folder of a million files costs no more).
const MAX_LEFT_OUT_LISTED: usize = 10_000;

/// `occupant filter`: filters `channels` of `file` at `cfc` into `output`
/// (a CSV, or a dataset's folder; `-` writes the CSV to stdout and nothing
/// else there), and names on stderr what a dataset's folders held that
/// was not copied.
pub fn execute(
    file: &Path,
    time: &CsvTime,
    cfc: Cfc,
    channels: &[String],
    output: &Path,
) -> Result<Status, Box<dyn std::error::Error>> {
    if output == Path::new("-") {
        if iso_mme::is_dataset(file) {
            return Err(ToolError::DatasetToStdout {
                file: file.to_owned(),
            }
            .into());
        }
        filter_to_stdout(file, time, cfc, channels)?;
    } else {
        let left_out = filter_csv(file, time, cfc, channels, output)?;
        println!("wrote {}", output.display());
        if !left_out.is_empty() {
            let names: Vec<String> = left_out.iter().map(|p| p.display().to_string()).collect();
            eprintln!(
                "note: not copied, as not part of the dataset (its .mme, its channel list and the channels listed): {}",
                names.join(", ")
            );
        }
    }
    Ok(Status::Pass)
}

/// `filter -o -`: the filtered CSV on stdout, and nothing else there. The
/// filter writes files only, so the CSV is written into a private
/// temporary folder first (removed afterwards), then copied out whole: an
/// error still prints nothing to stdout.
fn filter_to_stdout(
    file: &Path,
    time: &CsvTime,
    cfc: Cfc,
    channels: &[String],
) -> Result<(), Box<dyn std::error::Error>> {
    use std::io::Write as _;
    let dir = private_temporary_folder()?;
    let staged = dir.join("filtered.csv");
    let result = filter_csv(file, time, cfc, channels, &staged)
        .map_err(Box::<dyn std::error::Error>::from)
        .and_then(|_| Ok(std::fs::read(&staged)?));
    let _ = std::fs::remove_dir_all(&dir);
    let bytes = result?;
    let mut stdout = std::io::stdout().lock();
    stdout.write_all(&bytes)?;
    stdout.flush()?;
    Ok(())
}

/// A new folder of this process under the system's temporary folder,
/// created exclusively (never one that already exists, nor a link someone
/// else left under the name: `mkdir` refuses both), readable by its owner
/// only.
fn private_temporary_folder() -> std::io::Result<PathBuf> {
    let base = std::env::temp_dir();
    let pid = std::process::id();
    for n in 0..100 {
        let dir = base.join(format!(".occupant-filter.{pid}.{n}.tmp"));
        let mut builder = std::fs::DirBuilder::new();
        #[cfg(unix)]
        std::os::unix::fs::DirBuilderExt::mode(&mut builder, 0o700);
        match builder.create(&dir) {
            Ok(()) => return Ok(dir),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    Err(std::io::Error::other(format!(
        "{}: no new private folder could be made for `filter -o -`",
        base.display()
    )))
}
