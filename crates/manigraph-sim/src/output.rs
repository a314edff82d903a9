//! Writing executions: `DIR/demos/NAME.mcap` for successful demonstrations,
//! `DIR/failures/NAME.mcap` for failed executions, each with `NAME.truth.json` beside it;
//! or, as CSV, a folder `NAME/` of one CSV per stream.

use std::path::{Path, PathBuf};

use manigraph::io::{csv_recording, mcap, write_atomic};

use crate::execution::Execution;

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
