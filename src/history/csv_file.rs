//! A time history written as CSV while the run goes: one row per output
//! time, full round-trip float precision (shortest representation that reads
//! back to the same f64), renamed into place only when complete.

use super::{HistorySink, Sample, csv_header};
use crate::output::{AtomicFile, OutputError};
use std::path::Path;

pub struct CsvHistory {
    writer: csv::Writer<AtomicFile>,
    path: std::path::PathBuf,
}

impl CsvHistory {
    pub fn create(path: &Path) -> Result<CsvHistory, OutputError> {
        let file = AtomicFile::create(path)?;
        let mut writer = csv::Writer::from_writer(file);
        writer
            .write_record(csv_header())
            .map_err(|e| OutputError::new(path, e.into()))?;
        Ok(CsvHistory {
            writer,
            path: path.to_owned(),
        })
    }

    /// Flushes and renames the file into place.
    pub fn finish(self) -> Result<(), OutputError> {
        let path = self.path;
        let file = self
            .writer
            .into_inner()
            .map_err(|e| OutputError::new(&path, e.into_error()))?;
        file.commit()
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
        write_row(
            &mut self.writer,
            std::iter::once(sample.t_s).chain(sample.values()),
        )
        .map_err(|e| OutputError::new(&self.path, e.into()))
    }
}
