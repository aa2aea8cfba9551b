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
pub use iso_mme::{MmeError, MmeErrorKind, StatedClass};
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

/// What a column of a history states beyond its values.
#[derive(Clone, Debug, PartialEq)]
pub struct ColumnInfo {
    /// The unit as the file writes it (a dataset's `Unit` line, a CSV
    /// name's suffix as `g`, `m/s**2`, …); `None` for a CSV column without
    /// a unit suffix.
    pub unit_text: Option<String>,
    /// The filter class a dataset's channel states; `None` for a CSV
    /// column, which states none.
    pub class: Option<iso_mme::StatedClass>,
    /// The file that holds it: a dataset's channel file; `None` for a CSV
    /// column (the CSV is the series' file).
    pub file: Option<std::path::PathBuf>,
}

/// A history as its file states it: the values in the file's own units
/// (`series.units`: the unit of each column, `None` where unknown or not
/// stated), and what each column states.
#[derive(Clone, Debug, PartialEq)]
pub struct History {
    pub series: CsvSeries,
    pub info: Vec<ColumnInfo>,
    /// Read from an ISO-MME dataset.
    pub dataset: bool,
}

impl History {
    /// What the column `name` states.
    pub fn info_of(&self, name: &str) -> Option<&ColumnInfo> {
        let i = self.series.names().position(|n| n == name)?;
        self.info.get(i)
    }

    /// The unit of `name` as written, for reports (`""` when none).
    pub fn unit_text(&self, name: &str) -> &str {
        self.info_of(name)
            .and_then(|i| i.unit_text.as_deref())
            .unwrap_or("")
    }
}

/// Reads a history as its file states it (see [`History`]): a dataset's
/// channels `options.channels` (every channel but the time channels when
/// empty, on one time axis), or a CSV whole.
pub fn read_history(path: &Path, options: &ReadOptions) -> Result<History, ReadError> {
    if iso_mme::is_dataset(path) {
        let mut dataset = iso_mme::Dataset::open(path)?;
        let codes = if options.channels.is_empty() {
            dataset.data_codes()
        } else {
            options.channels.clone()
        };
        let stated = dataset.read_stated(&codes)?;
        let info = stated
            .channels
            .iter()
            .map(|c| ColumnInfo {
                unit_text: Some(c.unit_text.clone()),
                class: Some(c.class.clone()),
                file: Some(c.file.clone()),
            })
            .collect();
        Ok(History {
            series: stated.series(),
            info,
            dataset: true,
        })
    } else {
        let series = read_csv_timed(path, &options.time)?;
        let info = series
            .units
            .iter()
            .map(|u| ColumnInfo {
                unit_text: u.map(|u| u.mme().to_owned()),
                class: None,
                file: None,
            })
            .collect();
        Ok(History {
            series,
            info,
            dataset: false,
        })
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
