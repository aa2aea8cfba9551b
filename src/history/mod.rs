//! Time histories: the typed channel list, samples on the output grid, and
//! the sinks that consume them as they are produced (CSV files, key figures).

mod channel;
mod csv_file;
mod csv_read;
mod figures;
mod grid;
pub mod interp;
mod sample;

pub use channel::{Channel, TIME_COLUMN};
pub use csv_file::{CsvHistory, write_row};
pub use csv_read::{CsvError, CsvErrorKind, CsvSeries, MAX_CSV_BYTES, read_csv, read_csv_from};
pub use figures::{FigureAccumulator, KeyFigures};
pub use grid::OutputGrid;
pub use sample::Sample;

use crate::output::OutputError;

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
