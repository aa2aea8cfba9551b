//! Time histories: the typed channel list, units, samples on the output
//! grid, interpolation, and the sinks that consume samples as they are
//! produced (key figures here; the CSV files in the `io` module). Pure
//! data: nothing here reads or writes a file.

mod channel;
mod figures;
mod grid;
pub mod interp;
mod sample;
mod state;
mod unit;

pub use channel::{Channel, TIME_COLUMN};
pub use figures::{FigureAccumulator, KeyFigures};
pub use grid::{OutputGrid, grid_10khz};
pub use interp::{resample, resample_all};
pub use sample::{Sample, neck_axial_shear_n};
pub use state::{Accelerations, State};
pub use unit::{G, Unit};

use std::path::{Path, PathBuf};

/// An output that could not be written: a sink's file, or any file or
/// folder the tool writes (the `io` module writes them whole).
#[derive(Debug, thiserror::Error)]
#[error("{path}: cannot write: {source}")]
pub struct OutputError {
    /// The path the user named (never a temporary's).
    pub path: PathBuf,
    /// What the file system said.
    #[source]
    pub source: std::io::Error,
}

impl OutputError {
    /// The error of writing `path`.
    pub fn new(path: &Path, source: std::io::Error) -> OutputError {
        OutputError {
            path: path.to_owned(),
            source,
        }
    }
}

/// Something that consumes the samples of a run in time order.
pub trait HistorySink {
    /// Takes the next sample (later than the last one recorded).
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
