//! The Turing Change Point Dataset's JSON layout.
//!
//! `{"name", "n_obs", "n_dim", "time": {"index": [...]}, "series": [{"label", "raw": [...]}]}`,
//! `null` marking a missing value. TCPD times are dates or indices, so the series has no time
//! base in seconds.

use super::{ReadError, read_text};
use crate::signals::Series;
use serde::Deserialize;
use std::path::Path;

#[derive(Deserialize)]
struct TcpdFile {
    n_obs: usize,
    n_dim: usize,
    series: Vec<TcpdSeries>,
}

#[derive(Deserialize)]
struct TcpdSeries {
    label: String,
    raw: Vec<Option<f64>>,
}

/// Reads a TCPD series file.
pub fn read(path: &Path) -> Result<Series, ReadError> {
    parse(path, &read_text(path)?)
}

/// Parses TCPD JSON text; `path` names the source in errors.
///
/// ```
/// use std::path::Path;
/// let text = r#"{"name":"x","n_obs":3,"n_dim":1,"time":{"index":[0,1,2]},"series":[{"label":"v","raw":[1.0,null,2.5]}]}"#;
/// let s = manigraph::io::tcpd::parse(Path::new("x.json"), text).unwrap();
/// assert_eq!(s.n_obs(), 3);
/// assert!(s.values[1].is_nan());
/// let err = manigraph::io::tcpd::parse(Path::new("x.json"), r#"{"n_obs":1,"n_dim":1,"series":[{"label":"v","raw":["a"]}]}"#).unwrap_err();
/// assert_eq!(err.line, Some(1));
/// ```
pub fn parse(path: &Path, text: &str) -> Result<Series, ReadError> {
    if text.trim().is_empty() {
        return Err(ReadError::new(path, "empty file"));
    }
    let file: TcpdFile = serde_json::from_str(text).map_err(|e| json_error(path, &e))?;
    if file.series.len() != file.n_dim {
        return Err(ReadError::new(
            path,
            format!(
                "field n_dim is {} but there are {} series",
                file.n_dim,
                file.series.len()
            ),
        ));
    }
    if file.n_obs == 0 {
        return Err(ReadError::new(path, "field n_obs is 0: no samples"));
    }
    for s in &file.series {
        if s.raw.len() != file.n_obs {
            return Err(ReadError::new(
                path,
                format!(
                    "series {:?}: field raw has {} values, n_obs is {}",
                    s.label,
                    s.raw.len(),
                    file.n_obs
                ),
            ));
        }
    }
    let d = file.n_dim;
    let mut values = vec![0.0; file.n_obs * d];
    for (j, s) in file.series.iter().enumerate() {
        for (i, v) in s.raw.iter().enumerate() {
            values[i * d + j] = v.unwrap_or(f64::NAN);
        }
    }
    Ok(Series {
        channels: file.series.into_iter().map(|s| s.label).collect(),
        values,
        times: None,
    })
}

/// Every annotator's changepoints, per series: `annotations.json` of the TCPD layout,
/// `{"series": {"annotator": [i, ...]}}`.
pub type Annotations =
    std::collections::BTreeMap<String, std::collections::BTreeMap<String, Vec<usize>>>;

/// Reads `annotations.json`.
pub fn read_annotations(path: &Path) -> Result<Annotations, ReadError> {
    let text = read_text(path)?;
    serde_json::from_str(&text).map_err(|e| json_error(path, &e))
}

/// A JSON syntax or type error, at its line and column.
fn json_error(path: &Path, e: &serde_json::Error) -> ReadError {
    let err = ReadError::new(path, e.to_string());
    if e.line() > 0 {
        err.at_line(e.line()).at_column(e.column(), None)
    } else {
        err
    }
}
