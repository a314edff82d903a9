//! CSV series: a header row, then one row per sample.
//!
//! If the first column is named `t` or `time` it is the time in seconds (finite, strictly
//! increasing); every other column is a channel. Empty fields and `nan`/`NA`/`null` are
//! missing values.

use super::{ReadError, check_times, parse_field, read_text};
use crate::signals::Series;
use std::path::Path;

/// Reads a CSV file.
pub fn read(path: &Path) -> Result<Series, ReadError> {
    parse(path, &read_text(path)?)
}

/// Parses CSV text; `path` names the source in errors.
///
/// ```
/// use std::path::Path;
/// let s = manigraph::io::csv::parse(Path::new("a.csv"), "t,a,b\n0.0,1,2\n0.5,3,\n").unwrap();
/// assert_eq!(s.times, Some(vec![0.0, 0.5]));
/// assert!(s.values[3].is_nan());
/// let err = manigraph::io::csv::parse(Path::new("a.csv"), "t,a\n0.0,1\n0.5,x\n").unwrap_err();
/// assert_eq!((err.line, err.column.map(|c| c.0)), (Some(3), Some(2)));
/// ```
pub fn parse(path: &Path, text: &str) -> Result<Series, ReadError> {
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(false)
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|e| csv_error(path, &e))?
        .iter()
        .map(|h| h.trim().to_owned())
        .collect::<Vec<_>>();
    if headers.is_empty() || headers.iter().all(String::is_empty) {
        return Err(ReadError::new(path, "empty file: no header row").at_line(1));
    }
    let has_time = matches!(headers[0].to_ascii_lowercase().as_str(), "t" | "time");
    let first = usize::from(has_time);
    if headers.len() == first {
        return Err(
            ReadError::new(path, "the header names no channel besides the time").at_line(1),
        );
    }
    let mut values = Vec::new();
    let mut times = Vec::new();
    let mut lines = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| csv_error(path, &e))?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        for (j, field) in record.iter().enumerate() {
            let v = parse_field(field).ok_or_else(|| {
                ReadError::new(path, format!("not a number: {field:?}"))
                    .at_line(line)
                    .at_column(j + 1, Some(&headers[j]))
            })?;
            if j < first {
                times.push(v)
            } else {
                values.push(v)
            }
        }
        lines.push(line);
    }
    if lines.is_empty() {
        return Err(ReadError::new(path, "no data rows after the header").at_line(2));
    }
    if has_time {
        check_times(path, &times, (1, &headers[0]), |i| lines[i])?;
    }
    Ok(Series {
        channels: headers[first..].to_vec(),
        values,
        times: has_time.then_some(times),
    })
}

/// The value of one CSV field as the readers take it: a finite number, or NaN (missing)
/// for an empty field and `nan`, `NA`, `null`; `None` for anything else.
///
/// ```
/// use manigraph::io::csv::field_value;
/// assert_eq!(field_value(" 2.5 "), Some(2.5));
/// assert!(field_value("NA").is_some_and(f64::is_nan));
/// assert_eq!(field_value("inf"), None);
/// ```
pub fn field_value(text: &str) -> Option<f64> {
    parse_field(text)
}

fn csv_error(path: &Path, e: &::csv::Error) -> ReadError {
    let mut err = match e.kind() {
        ::csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => ReadError::new(
            path,
            format!("ragged row: {len} fields, the header has {expected_len}"),
        ),
        _ => ReadError::new(path, e.to_string()),
    };
    if let Some(p) = e.position() {
        err = err.at_line(p.line() as usize);
    }
    err
}
