//! Reading a recording in any of the multi-stream formats: MCAP, a CSV folder, HIRO.

use std::path::Path;

use anyhow::{Result, bail};
use manigraph::io::{csv_recording, hiro, mcap};
use manigraph::signals::Recording;

/// Multi-stream recording formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum RecordingFormat {
    /// MCAP with ROS 2 messages.
    Mcap,
    /// A folder of CSV files, one per stream.
    Csv,
    /// A HIRO trial folder.
    Hiro,
}

impl RecordingFormat {
    /// The format of `path`: `.mcap` files, HIRO trial folders, folders holding CSV files.
    pub(crate) fn infer(path: &Path) -> Option<Self> {
        if path.is_file() {
            return path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
                .then_some(Self::Mcap);
        }
        if path.join(hiro::TORQUES).is_file() {
            return Some(Self::Hiro);
        }
        let has_csv = |dir: &Path| {
            std::fs::read_dir(dir).is_ok_and(|entries| {
                entries.filter_map(|e| e.ok()).any(|e| {
                    let p = e.path();
                    p.extension().is_some_and(|x| x.eq_ignore_ascii_case("csv"))
                        || (p.is_dir()
                            && std::fs::read_dir(&p).is_ok_and(|inner| {
                                inner.filter_map(|e| e.ok()).any(|e| {
                                    e.path()
                                        .extension()
                                        .is_some_and(|x| x.eq_ignore_ascii_case("csv"))
                                })
                            }))
                })
            })
        };
        (path.is_dir() && has_csv(path)).then_some(Self::Csv)
    }
}

/// Reads the recording at `path` in `format` (inferred when `None`).
pub(crate) fn read_recording(path: &Path, format: Option<RecordingFormat>) -> Result<Recording> {
    let Some(format) = format.or_else(|| RecordingFormat::infer(path)) else {
        bail!(
            "{}: not a recording this tool reads (an .mcap file, a HIRO trial folder, a folder of CSV streams)",
            path.display()
        );
    };
    Ok(match format {
        RecordingFormat::Mcap => mcap::read(path)?,
        RecordingFormat::Csv => csv_recording::read_dir(path)?,
        RecordingFormat::Hiro => hiro::read_trial(path)?,
    })
}
