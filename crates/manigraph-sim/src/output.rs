//! Writing executions: `DIR/demos/NAME.mcap` for successful demonstrations,
//! `DIR/failures/NAME.mcap` for failed executions, each with `NAME.truth.json` beside it;
//! or, as CSV, a folder `NAME/` of one CSV per stream; and reading the teacher's steps back
//! from a `NAME.truth.json`.

use std::path::{Path, PathBuf};

use manigraph::io::{csv_recording, mcap, write_atomic};

use crate::execution::Execution;
use crate::teacher::PrimitiveInterval;

/// File format of the recordings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputFormat {
    /// One MCAP file per execution, ROS 2 messages.
    Mcap,
    /// One folder of CSV files per execution.
    Csv,
}

/// Why an execution could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The recording does not fit MCAP.
    #[error(transparent)]
    Mcap(#[from] mcap::WriteError),
    /// A file could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// Why a truth file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum TruthError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a truth file (with line and column).
    #[error("{path}: {source}")]
    Json {
        /// The file.
        path: PathBuf,
        /// Why.
        source: serde_json::Error,
    },
    /// A step's interval is not a finite, non-empty span.
    #[error(
        "{path}: primitives[{index}] ({name}): start {start} and end {end} are not finite with start < end"
    )]
    Interval {
        /// The file.
        path: PathBuf,
        /// Which step.
        index: usize,
        /// Its name.
        name: String,
        /// Its start (s).
        start: f64,
        /// Its end (s).
        end: f64,
    },
}

/// The teacher's steps of an execution, from its `NAME.truth.json` (only `primitives` is
/// read).
pub fn read_primitives(path: &Path) -> Result<Vec<PrimitiveInterval>, TruthError> {
    #[derive(serde::Deserialize)]
    struct Steps {
        primitives: Vec<PrimitiveInterval>,
    }
    let text = std::fs::read_to_string(path).map_err(|source| TruthError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let steps: Steps = serde_json::from_str(&text).map_err(|source| TruthError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    for (index, p) in steps.primitives.iter().enumerate() {
        if !(p.start.is_finite() && p.end.is_finite() && p.start < p.end) {
            return Err(TruthError::Interval {
                path: path.to_path_buf(),
                index,
                name: p.name.clone(),
                start: p.start,
                end: p.end,
            });
        }
    }
    Ok(steps.primitives)
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `execution` below `dir` and returns the recording's path.
pub fn write_execution(
    dir: &Path,
    execution: &Execution,
    format: OutputFormat,
) -> Result<PathBuf, OutputError> {
    let folder = dir.join(if execution.truth.outcome == "success" {
        "demos"
    } else {
        "failures"
    });
    std::fs::create_dir_all(&folder).map_err(io_error(&folder))?;
    let recording_path = match format {
        OutputFormat::Mcap => {
            let path = folder.join(format!("{}.mcap", execution.name));
            mcap::write(&path, &execution.recording)?;
            path
        }
        OutputFormat::Csv => {
            let path = folder.join(&execution.name);
            csv_recording::write_dir(&path, &execution.recording).map_err(io_error(&path))?;
            path
        }
    };
    let truth_path = folder.join(format!("{}.truth.json", execution.name));
    let mut json = serde_json::to_string_pretty(&execution.truth)
        .map_err(|e| std::io::Error::other(e.to_string()))
        .map_err(io_error(&truth_path))?;
    json.push('\n');
    write_atomic(&truth_path, json.as_bytes()).map_err(io_error(&truth_path))?;
    Ok(recording_path)
}
