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

impl HistorySink for CsvHistory {
    fn record(&mut self, sample: &Sample) -> Result<(), OutputError> {
        let mut buffer = ryu::Buffer::new();
        std::iter::once(sample.t_s)
            .chain(sample.values())
            .try_for_each(|v| self.writer.write_field(buffer.format(v)))
            .and_then(|()| self.writer.write_record(std::iter::empty::<&[u8]>()))
            .map_err(|e| OutputError::new(&self.path, e.into()))
    }
}
