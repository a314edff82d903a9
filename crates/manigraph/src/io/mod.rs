//! Readers (and writers) of recordings and series: MCAP with ROS 2 or ROS 1 messages, ROS 2
//! bags (sqlite3 or MCAP storage), ROS 1 bags, LeRobot datasets (Parquet), CSV, HIRO trial folders, TCPD JSON.
//!
//! Every reader returns a [`ReadError`] naming the file, and where it applies the line and
//! column, instead of panicking or returning partial data.

pub mod biotac_hand;
pub mod csv;
pub mod csv_recording;
pub mod hiro;
pub mod joint_states;
pub mod lerobot;
pub mod mcap;
pub mod recording;
pub mod ros1;
pub mod ros2;
pub mod rosbag;
pub mod rosbag2;
pub mod rosmsg;
pub mod tcpd;
pub mod tf;
pub mod urdf;

use std::fmt;
use std::path::{Path, PathBuf};

/// A file that could not be read, with the place at fault.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadError {
    /// The file (or folder).
    pub path: PathBuf,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// Column: 1-based index and, where known, its name.
    pub column: Option<(usize, Option<String>)>,
    /// What is wrong.
    pub message: String,
}

impl ReadError {
    pub(crate) fn new(path: &Path, message: impl Into<String>) -> Self {
        Self {
            path: path.to_path_buf(),
            line: None,
            column: None,
            message: message.into(),
        }
    }
    pub(crate) fn at_line(mut self, line: usize) -> Self {
        self.line = Some(line);
        self
    }
    pub(crate) fn at_column(mut self, index: usize, name: Option<&str>) -> Self {
        self.column = Some((index, name.map(str::to_owned)));
        self
    }
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some(line) = self.line {
            write!(f, ", line {line}")?;
        }
        match &self.column {
            Some((i, Some(name))) => write!(f, ", column {i} ({name})")?,
            Some((i, None)) => write!(f, ", column {i}")?,
            None => {}
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ReadError {}

/// Reads a whole file, naming it in the error.
pub(crate) fn read_text(path: &Path) -> Result<String, ReadError> {
    std::fs::read_to_string(path).map_err(|e| ReadError::new(path, format!("cannot read: {e}")))
}

/// Parses one numeric field; empty, `nan`, `NaN`, `NA` and `null` are missing (NaN).
pub(crate) fn parse_field(text: &str) -> Option<f64> {
    let t = text.trim();
    match t {
        "" | "nan" | "NaN" | "NAN" | "NA" | "null" => Some(f64::NAN),
        _ => t.parse::<f64>().ok().filter(|v| v.is_finite()),
    }
}

/// Every file below `dir`, in it or in folders within it, whose extension is `ext` (in any
/// case), sorted by path.
pub(crate) fn files_below(dir: &Path, ext: &str) -> Result<Vec<PathBuf>, ReadError> {
    fn walk(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) -> Result<(), ReadError> {
        let entries =
            std::fs::read_dir(dir).map_err(|e| ReadError::new(dir, format!("cannot list: {e}")))?;
        for path in entries.filter_map(|e| e.ok().map(|e| e.path())) {
            if path.is_dir() {
                walk(&path, ext, out)?;
            } else if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case(ext))
            {
                out.push(path);
            }
        }
        Ok(())
    }
    let mut files = Vec::new();
    walk(dir, ext, &mut files)?;
    files.sort();
    Ok(files)
}

/// Checks that times are finite and strictly increasing; `line_of(i)` gives row i's line.
pub(crate) fn check_times(
    path: &Path,
    times: &[f64],
    column: (usize, &str),
    line_of: impl Fn(usize) -> usize,
) -> Result<(), ReadError> {
    for (i, t) in times.iter().enumerate() {
        let at = |msg: String| {
            ReadError::new(path, msg)
                .at_line(line_of(i))
                .at_column(column.0, Some(column.1))
        };
        if t.is_nan() {
            return Err(at("time is missing".into()));
        }
        if i > 0 && *t <= times[i - 1] {
            return Err(at(format!(
                "time {t} does not increase (previous row: {})",
                times[i - 1]
            )));
        }
    }
    Ok(())
}

/// Formats a recording can be read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// TCPD JSON (`.json`).
    Tcpd,
    /// CSV with a header row (`.csv`).
    Csv,
    /// A HIRO trial folder (`R_Torques.dat`, optionally `R_CartPos.dat`).
    Hiro,
}

impl Format {
    /// Infers the format from a path: a folder with `R_Torques.dat` is HIRO, `.json` is
    /// TCPD, `.csv` is CSV.
    pub fn infer(path: &Path) -> Option<Self> {
        if path.is_dir() {
            return path.join(hiro::TORQUES).is_file().then_some(Self::Hiro);
        }
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "json" => Some(Self::Tcpd),
            "csv" => Some(Self::Csv),
            _ => None,
        }
    }
}

/// A temporary name in the same folder as `path` (`.NAME.tmp-PID`), so that renaming it
/// over `path` is atomic.
pub(crate) fn temporary_beside(path: &Path) -> PathBuf {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    dir.join(format!(".{name}.tmp-{}", std::process::id()))
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, flushed, then
/// renamed over `path`. On error nothing is left at `path` or beside it.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), std::io::Error> {
    use std::io::Write;
    let tmp = temporary_beside(path);
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
