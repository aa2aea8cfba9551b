//! `runs.csv`: the typed list of figures a run reports, the columns, and
//! one row per run. Numbers are written at full round-trip precision (the
//! shortest text that reads back to the same f64, as in the histories).

use super::file::Solvers;
use crate::solver::SolverResult;

/// A figure of one solver's run, under its name in `runs.csv`. They are the
/// figures of the run's `summary.json` (`peak_head_g` is its
/// `injury.peak_g`, `contact_*` its `contact.panel` and `contact.t_s`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Figure {
    /// `max_x1_m`: body 1's largest displacement \[m\] (the crush).
    MaxX1,
    /// `t_v1_zero_s`: when the car first stops (v1 changes sign) \[s\].
    TV1Zero,
    /// `theta2_end_rad`: θ2 at the run's end \[rad\].
    Theta2End,
    /// `theta3_end_rad`: θ3 at the run's end \[rad\].
    Theta3End,
    /// `max_v_cg3_rel_m_per_s`: the largest speed of CG3 relative to body 1 \[m/s\].
    MaxVCg3Rel,
    /// `contact_panel`: the panel the head first touches.
    ContactPanel,
    /// `contact_t_s`: when the head first touches a panel \[s\].
    ContactT,
    /// `closing_speed_m_per_s`: the head's normal approach speed at the first
    /// contact \[m/s\], positive when approaching.
    ClosingSpeed,
    /// `head_speed_rel_m_per_s`: the head centre's speed relative to body 1 at
    /// the first contact \[m/s\].
    HeadSpeedRel,
    /// `hic15`: HIC15.
    Hic15,
    /// `hic36`: HIC36.
    Hic36,
    /// `a3ms_g`: the head's 3 ms clip acceleration \[g\].
    A3ms,
    /// `peak_head_g`: the head's peak resultant acceleration \[g\].
    PeakHeadG,
    /// `chest_a3ms_g`: the chest's cumulative 3 ms acceleration \[g\] (CFC 180).
    ChestA3ms,
    /// `chest_peak_g`: the chest's peak resultant acceleration \[g\] (CFC 180).
    ChestPeakG,
    /// `neck_tension_max_n`: the neck's largest tension \[N\] (CFC 600).
    NeckTension,
    /// `neck_compression_max_n`: the neck's largest compression \[N\].
    NeckCompression,
    /// `neck_moment_flexion_max_n_m`: the neck's largest flexion moment \[N·m\].
    NeckFlexion,
    /// `neck_moment_extension_max_n_m`: the neck's largest extension moment \[N·m\].
    NeckExtension,
    /// `nij`: Nij, with the mid-size male's intercepts.
    Nij,
    /// `head_excursion_max_m`: the head CG's largest forward excursion
    /// relative to the car \[m\].
    HeadExcursion,
    /// `fmvss208_exceeded`: the FMVSS 208 criteria the run exceeds,
    /// separated by `;` (`HIC15;neck tension`), or `none`: the occupant against the
    /// standard's limits, not the solvers' agreement (that is `pass`).
    Fmvss208Exceeded,
}

/// One cell of a row.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell<'a> {
    /// The figure does not apply (no contact, no contact law, never
    /// stops).
    Empty,
    /// A number.
    Number(f64),
    /// A text (a panel's name).
    Text(&'a str),
}

impl Figure {
    /// Every figure, in the column order of `runs.csv`.
    pub const ALL: [Figure; 22] = [
        Figure::MaxX1,
        Figure::TV1Zero,
        Figure::Theta2End,
        Figure::Theta3End,
        Figure::MaxVCg3Rel,
        Figure::ContactPanel,
        Figure::ContactT,
        Figure::ClosingSpeed,
        Figure::HeadSpeedRel,
        Figure::Hic15,
        Figure::Hic36,
        Figure::A3ms,
        Figure::PeakHeadG,
        Figure::ChestA3ms,
        Figure::ChestPeakG,
        Figure::NeckTension,
        Figure::NeckCompression,
        Figure::NeckFlexion,
        Figure::NeckExtension,
        Figure::Nij,
        Figure::HeadExcursion,
        Figure::Fmvss208Exceeded,
    ];

    /// The figure's column name in `runs.csv`, with its unit (e.g. `max_x1_m`).
    pub const fn name(self) -> &'static str {
        match self {
            Figure::MaxX1 => "max_x1_m",
            Figure::TV1Zero => "t_v1_zero_s",
            Figure::Theta2End => "theta2_end_rad",
            Figure::Theta3End => "theta3_end_rad",
            Figure::MaxVCg3Rel => "max_v_cg3_rel_m_per_s",
            Figure::ContactPanel => "contact_panel",
            Figure::ContactT => "contact_t_s",
            Figure::ClosingSpeed => "closing_speed_m_per_s",
            Figure::HeadSpeedRel => "head_speed_rel_m_per_s",
            Figure::Hic15 => "hic15",
            Figure::Hic36 => "hic36",
            Figure::A3ms => "a3ms_g",
            Figure::PeakHeadG => "peak_head_g",
            Figure::ChestA3ms => "chest_a3ms_g",
            Figure::ChestPeakG => "chest_peak_g",
            Figure::NeckTension => "neck_tension_max_n",
            Figure::NeckCompression => "neck_compression_max_n",
            Figure::NeckFlexion => "neck_moment_flexion_max_n_m",
            Figure::NeckExtension => "neck_moment_extension_max_n_m",
            Figure::Nij => "nij",
            Figure::HeadExcursion => "head_excursion_max_m",
            Figure::Fmvss208Exceeded => "fmvss208_exceeded",
        }
    }

    /// Whether the figure is a number (all but the panel's name).
    pub const fn numeric(self) -> bool {
        !matches!(self, Figure::ContactPanel | Figure::Fmvss208Exceeded)
    }

    /// The figure's value in a solver's result.
    pub fn of(self, r: &SolverResult) -> Cell<'_> {
        let f = &r.figures;
        let num = |x: Option<f64>| x.map_or(Cell::Empty, Cell::Number);
        let contact = r.contact.as_ref();
        let injury = r.injury.as_ref();
        let head = injury.map(|i| &i.head);
        let of_injury = |f: fn(&crate::injury::InjuryFigures) -> f64| num(injury.map(f));
        match self {
            Figure::MaxX1 => Cell::Number(f.max_x1_m),
            Figure::TV1Zero => num(f.t_v1_zero_s),
            Figure::Theta2End => Cell::Number(f.theta2_end_rad),
            Figure::Theta3End => Cell::Number(f.theta3_end_rad),
            Figure::MaxVCg3Rel => Cell::Number(f.max_v_cg3_rel_m_per_s),
            Figure::ContactPanel => contact.map_or(Cell::Empty, |c| Cell::Text(&c.panel)),
            Figure::ContactT => num(contact.map(|c| c.t_s)),
            Figure::ClosingSpeed => num(contact.map(|c| c.closing_speed_m_per_s)),
            Figure::HeadSpeedRel => num(contact.map(|c| c.head_speed_rel_m_per_s)),
            Figure::Hic15 => num(head.map(|h| h.hic15)),
            Figure::Hic36 => num(head.map(|h| h.hic36)),
            Figure::A3ms => num(head.map(|h| h.a3ms_g)),
            Figure::PeakHeadG => num(head.map(|h| h.peak_g)),
            Figure::ChestA3ms => of_injury(|i| i.chest_a3ms_g),
            Figure::ChestPeakG => of_injury(|i| i.chest_peak_g),
            Figure::NeckTension => of_injury(|i| i.neck_tension_max_n),
            Figure::NeckCompression => of_injury(|i| i.neck_compression_max_n),
            Figure::NeckFlexion => of_injury(|i| i.neck_moment_flexion_max_n_m),
            Figure::NeckExtension => of_injury(|i| i.neck_moment_extension_max_n_m),
            Figure::Nij => of_injury(|i| i.nij),
            Figure::HeadExcursion => of_injury(|i| i.head_excursion_max_m),
            Figure::Fmvss208Exceeded => {
                injury.map_or(Cell::Empty, |i| Cell::Text(&i.fmvss208_exceeded))
            }
        }
    }
}

/// The prefix of the engine's figures.
pub const ENGINE_PREFIX: &str = "engine_";
/// The column of the run's number.
pub const RUN_COLUMN: &str = "run";
/// The column of the run's status, `ok` or `error`.
pub const STATUS_COLUMN: &str = "status";
/// The column of the error message (empty for `ok`).
pub const MESSAGE_COLUMN: &str = "message";
/// The column saying whether the engine passed the `[tolerance]` against the
/// analytic solver.
pub const PASS_COLUMN: &str = "pass";
/// The status of a run that completed.
pub const OK: &str = "ok";
/// The status of a run that failed.
pub const ERROR: &str = "error";

/// The columns of `runs.csv`: `run`, one per parameter (its key), `status`,
/// `message`, then the analytic solver's figures, and with the engine its
/// figures prefixed `engine_` and `pass` (the engine against the analytic
/// solver by the base scenario's `[tolerance]`; empty when only the engine
/// ran).
pub fn header(parameters: &[String], solvers: Solvers) -> Vec<String> {
    let mut h = vec![RUN_COLUMN.to_owned()];
    h.extend(parameters.iter().cloned());
    h.push(STATUS_COLUMN.to_owned());
    h.push(MESSAGE_COLUMN.to_owned());
    if solvers.analytic() {
        h.extend(Figure::ALL.iter().map(|f| f.name().to_owned()));
    }
    if solvers.engine() {
        h.extend(
            Figure::ALL
                .iter()
                .map(|f| format!("{ENGINE_PREFIX}{}", f.name())),
        );
        h.push(PASS_COLUMN.to_owned());
    }
    h
}

/// What one run produced.
// One at a time per worker, turned into a row at once: its size is no cost.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// The run completed: each solver's result, if it ran.
    Ok {
        /// The analytic solver's result, when it ran.
        analytic: Option<SolverResult>,
        /// The engine's result, when it ran.
        engine: Option<SolverResult>,
        /// With both solvers: the engine within the `[tolerance]`.
        pass: Option<bool>,
    },
    /// The run failed (a limit, the energy guard, a non-finite state); the
    /// message on one line.
    Error(String),
}

/// One finished row: the CSV line, and what the summary counts.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The run's number (the `run` column).
    pub index: u64,
    /// Whether the run completed (`status = ok`).
    pub ok: bool,
    /// The error message when it failed.
    pub message: Option<String>,
    /// The CSV line, newline included.
    pub line: Vec<u8>,
}

/// A number as `runs.csv` writes it.
pub fn format_number(x: f64) -> String {
    crate::io::Shortest::text(x)
}

/// The row of run `index` with the parameters' `values`.
pub fn row(index: u64, values: &[f64], solvers: Solvers, outcome: &Outcome) -> Row {
    let mut fields: Vec<String> = Vec::with_capacity(4 + values.len() + 2 * Figure::ALL.len() + 1);
    fields.push(index.to_string());
    fields.extend(values.iter().map(|v| format_number(*v)));
    let cells = |r: Option<&SolverResult>, fields: &mut Vec<String>| {
        for f in Figure::ALL {
            fields.push(match r.map(|r| f.of(r)) {
                None | Some(Cell::Empty) => String::new(),
                Some(Cell::Number(x)) => format_number(x),
                Some(Cell::Text(s)) => text_cell(s),
            });
        }
    };
    let (ok, message) = match outcome {
        Outcome::Ok {
            analytic,
            engine,
            pass,
        } => {
            fields.push(OK.to_owned());
            fields.push(String::new());
            if solvers.analytic() {
                cells(analytic.as_ref(), &mut fields);
            }
            if solvers.engine() {
                cells(engine.as_ref(), &mut fields);
                fields.push(pass.map_or(String::new(), |p| p.to_string()));
            }
            (true, None)
        }
        Outcome::Error(message) => {
            let message = text_cell(message);
            fields.push(ERROR.to_owned());
            fields.push(message.clone());
            let empty = header(&[], solvers).len() - 3;
            fields.extend(std::iter::repeat_n(String::new(), empty));
            (false, Some(message))
        }
    };
    Row {
        index,
        ok,
        message,
        line: csv_line(&fields),
    }
}

/// Text from data (a panel's name, a run's message) as a cell of
/// `runs.csv`: one line, no control character, and never read as a formula
/// by a spreadsheet: a leading `=`, `+`, `-` or `@` gets a `'` before it
/// (OWASP's CSV-injection rule).
pub fn text_cell(text: &str) -> String {
    let mut cell: String = text
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    if cell.starts_with(['=', '+', '-', '@']) {
        cell.insert(0, '\'');
    }
    cell
}

/// The longest line of a `runs.csv` read back \[bytes\]: a row the tool
/// writes is a few kilobytes at most (its fields hold no line break), so a
/// longer line is not one of its rows, and reading it stops there instead
/// of holding it in memory.
pub const MAX_ROW_BYTES: u64 = 1 << 20;

/// `runs.csv` read back record by record with the `csv` crate (never by
/// lines). Only the bytes up to the file's last newline are read: what
/// follows is a row cut short by a kill. No field of a row the tool writes
/// holds a line break, so a record that does is refused.
pub struct RowReader {
    reader: csv::Reader<LineBound<std::io::Take<std::fs::File>>>,
    record: csv::StringRecord,
    /// The bytes after the last newline (a row cut short), if any.
    pub cut: u64,
}

impl RowReader {
    /// Opens a `runs.csv` to read back its rows, skipping a last line cut short
    /// (a sweep that was stopped; its length is kept in `cut`).
    pub fn open(path: &std::path::Path) -> std::io::Result<RowReader> {
        use std::io::{Read as _, Seek as _, SeekFrom};
        let mut file = crate::io::open_regular(path)?;
        let len = file.metadata()?.len();
        // the end of the last whole line, looked for within one row's
        // length of the end
        let mut whole = None;
        let mut end = len;
        let mut buffer = vec![0u8; 1 << 16];
        while end > 0 && len - end <= MAX_ROW_BYTES {
            let start = end.saturating_sub(buffer.len() as u64);
            let n = (end - start) as usize;
            file.seek(SeekFrom::Start(start))?;
            file.read_exact(&mut buffer[..n])?;
            if let Some(i) = buffer[..n].iter().rposition(|b| *b == b'\n') {
                whole = Some(start + i as u64 + 1);
                break;
            }
            end = start;
        }
        let whole = match whole {
            Some(w) => w,
            None if len <= MAX_ROW_BYTES => 0,
            None => {
                return Err(std::io::Error::other(format!(
                    "its last {MAX_ROW_BYTES} bytes hold no line end: it is not a runs.csv the tool wrote"
                )));
            }
        };
        file.seek(SeekFrom::Start(0))?;
        let reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .terminator(csv::Terminator::Any(b'\n'))
            .from_reader(LineBound {
                inner: file.take(whole),
                line: 0,
            });
        Ok(RowReader {
            reader,
            record: csv::StringRecord::new(),
            cut: len - whole,
        })
    }

    /// The next record (the header first) and the byte offset just past
    /// it; `None` at the end of the whole lines. The error says why the
    /// record is not one of the tool's.
    pub fn next_record(&mut self) -> Result<Option<(&csv::StringRecord, u64)>, String> {
        match self.reader.read_record(&mut self.record) {
            Err(e) => Err(match e.kind() {
                csv::ErrorKind::Io(io) => io.to_string(),
                _ => format!("not a CSV record of the tool's: {e}"),
            }),
            Ok(false) => Ok(None),
            Ok(true) => {
                if let Some(i) = self.record.iter().position(|f| f.contains(['\n', '\r'])) {
                    return Err(format!(
                        "field {} holds a line break, which no row the tool writes does",
                        i + 1
                    ));
                }
                Ok(Some((&self.record, self.reader.position().byte())))
            }
        }
    }
}

/// A reader that refuses a line longer than [`MAX_ROW_BYTES`], so that a
/// hostile `runs.csv` (one quoted field of gigabytes) cannot grow the CSV
/// reader's record without bound.
struct LineBound<R> {
    inner: R,
    /// Bytes since the last newline.
    line: u64,
}

impl<R: std::io::Read> std::io::Read for LineBound<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        let mut longest = self.line;
        for b in &buf[..n] {
            self.line = if *b == b'\n' { 0 } else { self.line + 1 };
            longest = longest.max(self.line);
        }
        if longest > MAX_ROW_BYTES {
            return Err(std::io::Error::other(format!(
                "a line longer than {MAX_ROW_BYTES} bytes: no row the tool writes is"
            )));
        }
        Ok(n)
    }
}

/// One CSV record, as the `csv` crate quotes it, with its newline.
pub fn csv_line<I, S>(fields: I) -> Vec<u8>
where
    I: IntoIterator<Item = S>,
    S: AsRef<[u8]>,
{
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    w.write_record(fields).expect("writing to memory");
    w.into_inner().expect("writing to memory")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regress_text_cells_never_begin_with_a_formula_sign() {
        for (text, cell) in [
            ("=HYPERLINK(\"x\")", "'=HYPERLINK(\"x\")"),
            ("+1", "'+1"),
            ("-2+3", "'-2+3"),
            ("@SUM(A1)", "'@SUM(A1)"),
            ("a\tb\u{7}c", "a b c"),
            ("base.toml: rule", "base.toml: rule"),
        ] {
            assert_eq!(text_cell(text), cell, "{text:?}");
        }
    }

    #[test]
    fn row_reader_reads_records_drops_a_cut_row_and_refuses_a_line_break() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("runs.csv");
        // a quoted comma is one field; the last row was cut by a kill
        std::fs::write(&path, "run,message\n0,\"a, b\"\n1,cut sho").unwrap();
        let mut r = RowReader::open(&path).unwrap();
        assert_eq!(r.cut, 9);
        let (h, end) = r.next_record().unwrap().unwrap();
        assert_eq!((h.len(), end), (2, 12));
        let (row, end) = r.next_record().unwrap().unwrap();
        assert_eq!((&row[1], end), ("a, b", 21));
        assert!(
            r.next_record().unwrap().is_none(),
            "the cut row is not read"
        );
        std::fs::write(&path, "run,message\n0,\"a\nb\"\n").unwrap();
        let mut r = RowReader::open(&path).unwrap();
        r.next_record().unwrap();
        let e = r.next_record().unwrap_err();
        assert!(e.contains("field 2 holds a line break"), "{e}");
        // a line longer than any row, read no further than the bound
        let long = format!("run\n\"{}\"\n", "x".repeat(MAX_ROW_BYTES as usize + 10));
        std::fs::write(&path, long).unwrap();
        let mut r = RowReader::open(&path).unwrap();
        r.next_record().unwrap();
        let e = r.next_record().map(|_| ()).unwrap_err();
        assert!(e.contains("a line longer than"), "{e}");
    }
}
