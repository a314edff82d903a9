//! A recording as a folder of CSV files, one per stream: stream `tool/pose` is the file
//! `tool/pose.csv`, its first column `t` (s), then one column per channel.
//!
//! The file name tells the kind: `pose` (`object…/pose` is the object's), `wrench`,
//! `electrodes`, `pressure`, `vibration`, `temperature`; anything else is used as it is.

use std::fmt::Write as _;
use std::path::Path;

use super::ReadError;
use crate::signals::{Recording, Stream, StreamKind};

/// The kind of a stream from its name.
pub fn kind_from_name(name: &str) -> StreamKind {
    let (prefix, last) = name.rsplit_once('/').unwrap_or(("", name));
    match last {
        "pose" if prefix.contains("object") => StreamKind::ObjectPose,
        "pose" => StreamKind::Pose,
        "wrench" => StreamKind::Wrench,
        "electrodes" => StreamKind::Electrodes,
        "pressure" => StreamKind::Pressure,
        "vibration" => StreamKind::Vibration,
        "temperature" => StreamKind::Temperature,
        _ => StreamKind::Other,
    }
}

/// The CSV text of one stream.
pub fn stream_csv(stream: &Stream) -> String {
    let mut out = String::with_capacity(stream.values.len() * 12);
    out.push('t');
    for c in &stream.channels {
        out.push(',');
        out.push_str(c);
    }
    out.push('\n');
    for (i, t) in stream.times.iter().enumerate() {
        let _ = write!(out, "{t}");
        for v in stream.row(i) {
            let _ = write!(out, ",{v}");
        }
        out.push('\n');
    }
    out
}

/// Writes `recording` as the folder `dir`, atomically: into a temporary folder beside it,
/// renamed into place when complete.
pub fn write_dir(dir: &Path, recording: &Recording) -> Result<(), std::io::Error> {
    let tmp = super::temporary_beside(dir);
    let result = (|| {
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp)?;
        }
        for stream in &recording.streams {
            if stream
                .name
                .split('/')
                .any(|part| part.is_empty() || part == "..")
            {
                return Err(std::io::Error::other(format!(
                    "stream name {:?} cannot be a file path",
                    stream.name
                )));
            }
            let path = tmp.join(format!("{}.csv", stream.name));
            if let Some(p) = path.parent() {
                std::fs::create_dir_all(p)?;
            }
            std::fs::write(&path, stream_csv(stream))?;
        }
        if dir.exists() {
            std::fs::remove_dir_all(dir)?;
        }
        std::fs::rename(&tmp, dir)
    })();
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    result
}

/// Reads a folder written by [`write_dir`] (or made by hand the same way).
pub fn read_dir(dir: &Path) -> Result<Recording, ReadError> {
    let files = super::files_below(dir, "csv")?;
    if files.is_empty() {
        return Err(ReadError::new(dir, "no CSV files in the folder"));
    }
    let mut streams = Vec::with_capacity(files.len());
    for file in files {
        let series = super::csv::read(&file)?;
        let Some(times) = series.times.clone() else {
            return Err(
                ReadError::new(&file, "the first column must be the time, named t").at_line(1),
            );
        };
        let relative = file.strip_prefix(dir).unwrap_or(&file).with_extension("");
        let name = relative
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect::<Vec<_>>()
            .join("/");
        streams.push(Stream {
            kind: kind_from_name(&name),
            name,
            channels: series.channels,
            times,
            values: series.values,
        });
    }
    Ok(Recording { streams })
}
