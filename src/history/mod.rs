//! Time histories: the typed channel list, samples on the output grid, and
//! the sinks that consume them as they are produced (CSV files, key figures).

mod channel;
mod csv_file;
mod csv_read;
mod figures;
mod grid;
pub mod interp;
pub mod iso_mme;
mod sample;
mod unit;

pub use channel::{Channel, TIME_COLUMN};
pub use csv_file::{CsvHistory, PanelCsv, panel_csv_header, write_row};
pub use csv_read::{
    CsvError, CsvErrorKind, CsvSeries, CsvTime, MAX_CSV_BYTES, read_csv, read_csv_from,
    read_csv_timed,
};
pub use figures::{FigureAccumulator, KeyFigures};
pub use grid::OutputGrid;
pub use iso_mme::{MmeError, MmeErrorKind};
pub use sample::Sample;
pub use unit::Unit;

use crate::output::OutputError;
use std::path::Path;

/// How [`read_series`] reads a file: the time column of a CSV, and the
/// channels of a dataset to load (empty: every channel on the first one's
/// time axis).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReadOptions {
    pub time: CsvTime,
    pub channels: Vec<String>,
}

/// A history file that cannot be read: a CSV's error or a dataset's.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error(transparent)]
    Csv(#[from] CsvError),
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

/// The one entry point for reading a time history: an ISO-MME dataset
/// (a `.mme` file or its folder, see [`iso_mme`]) or a CSV.
pub fn read_series(path: &Path, options: &ReadOptions) -> Result<CsvSeries, ReadError> {
    if iso_mme::is_dataset(path) {
        Ok(iso_mme::read_dataset(path, &options.channels)?)
    } else {
        Ok(read_csv_timed(path, &options.time)?)
    }
}

/// Something that consumes the samples of a run in time order.
pub trait HistorySink {
    fn record(&mut self, sample: &Sample) -> Result<(), OutputError>;
}

/// Collecting into memory, for tests and small comparisons.
impl HistorySink for Vec<Sample> {
    fn record(&mut self, sample: &Sample) -> Result<(), OutputError> {
        self.push(*sample);
        Ok(())
    }
}

/// The CSV header: `t_s` then every channel.
pub fn csv_header() -> Vec<&'static str> {
    std::iter::once(TIME_COLUMN)
        .chain(Channel::ALL.iter().map(|c| c.name()))
        .collect()
}
