//! Reading time-history CSVs from elsewhere (tests, other codes, our own
//! outputs) for `compare`, `hic` and `filter`: validated, with errors that
//! name the file and the row.

use crate::check::input_error;
use crate::run::Error;
use std::path::Path;

/// A time-history CSV as read from a file: any columns, one named `t_s`.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvSeries {
    pub times: Vec<f64>,
    pub columns: Vec<(String, Vec<f64>)>,
}

/// Reads a CSV with a `t_s` column, strictly increasing, every other column
/// numeric.
pub fn read_csv(path: &Path) -> Result<CsvSeries, Error> {
    let mut reader =
        csv::Reader::from_path(path).map_err(|e| input_error(path, format!("cannot read: {e}")))?;
    let headers: Vec<String> = reader
        .headers()
        .map_err(|e| input_error(path, format!("cannot read the header: {e}")))?
        .iter()
        .map(|h| h.trim().to_owned())
        .collect();
    let time_col = headers
        .iter()
        .position(|h| h == crate::history::TIME_COLUMN)
        .ok_or_else(|| {
            input_error(
                path,
                format!("no `{}` column in the header", crate::history::TIME_COLUMN),
            )
        })?;
    let mut times = Vec::new();
    let mut columns: Vec<(String, Vec<f64>)> = headers
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != time_col)
        .map(|(_, h)| (h.clone(), Vec::new()))
        .collect();
    for (row, record) in reader.records().enumerate() {
        let line = row + 2; // 1-based, after the header
        let record = record.map_err(|e| input_error(path, format!("row {line}: {e}")))?;
        let mut k = 0;
        for (i, field) in record.iter().enumerate() {
            let value: f64 = field.trim().parse().map_err(|_| {
                input_error(
                    path,
                    format!(
                        "row {line}, column `{}`: {field:?} is not a number",
                        headers[i]
                    ),
                )
            })?;
            if i == time_col {
                if !value.is_finite() {
                    return Err(input_error(
                        path,
                        format!("row {line}: t_s = {value} is not finite"),
                    ));
                }
                if let Some(&last) = times.last()
                    && value <= last
                {
                    return Err(input_error(
                        path,
                        format!(
                            "row {line}: t_s = {value} does not increase (previous {last}): times must strictly increase"
                        ),
                    ));
                }
                times.push(value);
            } else {
                columns[k].1.push(value);
                k += 1;
            }
        }
    }
    if times.len() < 2 {
        return Err(input_error(path, "fewer than 2 rows of data"));
    }
    Ok(CsvSeries { times, columns })
}

impl CsvSeries {
    /// The named column.
    pub fn column(&self, path: &Path, name: &str) -> Result<&[f64], Error> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
            .ok_or_else(|| input_error(path, format!("no channel `{name}` in the header")))
    }

    /// The sample period of a uniformly sampled file (steps equal to 1e-6 of
    /// the first, allowing for rounded decimal times); the error names the
    /// first row that breaks it.
    pub fn uniform_period(&self, path: &Path) -> Result<f64, Error> {
        let dt = self.times[1] - self.times[0];
        for (k, w) in self.times.windows(2).enumerate() {
            let step = w[1] - w[0];
            if (step - dt).abs() > 1e-6 * dt {
                return Err(input_error(
                    path,
                    format!(
                        "row {}: t_s = {} is {step} s after the row before, not {dt} s: the time must be uniformly sampled",
                        k + 3,
                        w[1]
                    ),
                ));
            }
        }
        Ok(dt)
    }
}
