//! The `--format` of multi-stream recordings, for clap.

use std::path::Path;

use anyhow::Result;
use manigraph::io::recording::{self, RecordingFormat as Format};
use manigraph::signals::Recording;

/// Multi-stream recording formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum RecordingFormat {
    /// MCAP with ROS 2 (or ROS 1) messages.
    Mcap,
    /// A ROS 1 bag.
    Bag,
    /// A folder of CSV files, one per stream.
    Csv,
    /// A HIRO trial folder.
    Hiro,
}

impl From<RecordingFormat> for Format {
    fn from(f: RecordingFormat) -> Self {
        match f {
            RecordingFormat::Mcap => Format::Mcap,
            RecordingFormat::Bag => Format::Bag,
            RecordingFormat::Csv => Format::CsvFolder,
            RecordingFormat::Hiro => Format::Hiro,
        }
    }
}

/// Reads the recording at `path` in `format` (inferred when `None`).
pub(crate) fn read_recording(path: &Path, format: Option<RecordingFormat>) -> Result<Recording> {
    Ok(recording::read(path, format.map(Format::from))?)
}
