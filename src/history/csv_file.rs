//! A time history written as CSV while the run goes: one row per output
//! time, full round-trip float precision (shortest representation that reads
//! back to the same f64), renamed into place only when complete.

use super::{HistorySink, Sample, csv_header};
use crate::output::{AtomicFile, OutputError};
use std::path::Path;

pub struct CsvHistory(AtomicCsv);

/// A CSV file being written under its temporary name: its header on
/// creation, rows of numbers, renamed into place by `finish`.
struct AtomicCsv {
    writer: csv::Writer<AtomicFile>,
    path: std::path::PathBuf,
}

impl AtomicCsv {
    fn create<I, T>(path: &Path, header: I) -> Result<AtomicCsv, OutputError>
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        let file = AtomicFile::create(path)?;
        let mut writer = csv::Writer::from_writer(file);
        writer
            .write_record(header)
            .map_err(|e| OutputError::new(path, e.into()))?;
        Ok(AtomicCsv {
            writer,
            path: path.to_owned(),
        })
    }

    fn row(&mut self, values: impl IntoIterator<Item = f64>) -> Result<(), OutputError> {
        write_row(&mut self.writer, values).map_err(|e| OutputError::new(&self.path, e.into()))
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
    let mut buffer = ryu::Buffer::new();
    for v in values {
        writer.write_field(buffer.format(v))?;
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
    std::iter::once(super::TIME_COLUMN.to_owned())
        .chain(names.into_iter().flat_map(|n| {
            [
                format!("{n}.{}", super::Channel::Penetration.name()),
                format!("{n}.{}", super::Channel::ContactForce.name()),
            ]
        }))
        .collect()
}

impl PanelCsv {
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
