//! `occupant hic` and `occupant filter`: injury figures and J211 filtering
//! of any time-history CSV (test data as much as our own outputs).

use super::cfc::{Cfc, Coefficients};
use super::hic::{G, HeadFigures};
use crate::check::input_error;
use crate::history::{CsvSeries, read_csv, write_row};
use crate::output::{OutputError, write_atomic};
use crate::run::Error;
use std::path::Path;

/// The unit of an acceleration channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AccelUnit {
    G,
    MPerS2,
}

/// Checks the sample rate carries the class: the filter's design frequency
/// 2.0775·CFC must lie below the Nyquist frequency (J211 asks for ≥ 10·CFC).
fn coefficients(path: &Path, cfc: Cfc, dt: f64) -> Result<Coefficients, Error> {
    let design = 2.0775 * cfc.class();
    if design * dt >= 0.5 {
        return Err(input_error(
            path,
            format!(
                "sampled at {:.0} Hz, too slow for CFC {}: the filter needs more than {:.0} Hz (J211 asks for at least {:.0} Hz)",
                1.0 / dt,
                cfc.class(),
                2.0 * design,
                10.0 * cfc.class()
            ),
        ));
    }
    Ok(Coefficients::new(cfc, dt))
}

/// HIC15, HIC36, the cumulative 3 ms figure and the peak of one channel,
/// after converting to g and filtering with `cfc` (or not).
pub fn hic_of_csv(
    path: &Path,
    channel: &str,
    unit: AccelUnit,
    cfc: Option<Cfc>,
) -> Result<HeadFigures, Error> {
    let series = read_csv(path)?;
    let dt = series.uniform_period(path)?;
    let scale = match unit {
        AccelUnit::G => 1.0,
        AccelUnit::MPerS2 => 1.0 / G,
    };
    let a: Vec<f64> = series
        .column(path, channel)?
        .iter()
        .map(|v| v * scale)
        .collect();
    if let Some(i) = a.iter().position(|v| !v.is_finite()) {
        return Err(input_error(
            path,
            format!("row {}: `{channel}` is not finite", i + 2),
        ));
    }
    let a = match cfc {
        Some(cfc) => coefficients(path, cfc, dt)?.filter(&a),
        None => a,
    };
    Ok(HeadFigures::of(series.times[0], dt, &a))
}

/// Writes `out`: the file with the named channels J211-filtered, every other
/// column as it was.
pub fn filter_csv(path: &Path, cfc: Cfc, channels: &[String], out: &Path) -> Result<(), Error> {
    let series = read_csv(path)?;
    let filter = coefficients(path, cfc, series.uniform_period(path)?)?;
    for name in channels {
        series.column(path, name)?;
    }
    let CsvSeries { times, mut columns } = series;
    for (name, values) in columns.iter_mut() {
        if channels.contains(name) {
            *values = filter.filter(values);
        }
    }
    let mut writer = csv::Writer::from_writer(Vec::new());
    let io = |e: csv::Error| Error::Output(OutputError::new(out, std::io::Error::other(e)));
    let header =
        std::iter::once(crate::history::TIME_COLUMN).chain(columns.iter().map(|(n, _)| n.as_str()));
    writer.write_record(header).map_err(io)?;
    for (k, t) in times.iter().enumerate() {
        write_row(
            &mut writer,
            std::iter::once(*t).chain(columns.iter().map(|(_, v)| v[k])),
        )
        .map_err(io)?;
    }
    let bytes = writer
        .into_inner()
        .map_err(|e| Error::Output(OutputError::new(out, e.into_error())))?;
    write_atomic(out, &bytes)?;
    Ok(())
}
