//! The `--format` of multi-stream recordings, and the options of LeRobot datasets, for clap.

use std::path::Path;

use anyhow::{Result, bail};
use clap::Args;
use manigraph::io::lerobot::LeRobotOptions;
use manigraph::io::recording::{self, LeRobotChoice, RecordingFormat as Format};
use manigraph::signals::{Recording, StreamKind};

/// Multi-stream recording formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum RecordingFormat {
    /// MCAP with ROS 2 (or ROS 1) messages.
    Mcap,
    /// A ROS 1 bag.
    Bag,
    /// A ROS 2 bag (its folder, or one of its .db3 files).
    Rosbag2,
    /// A folder of CSV files, one per stream.
    Csv,
    /// A HIRO trial folder.
    Hiro,
    /// A LeRobot dataset (its root folder) or one of its Parquet files.
    Lerobot,
}

impl From<RecordingFormat> for Format {
    fn from(f: RecordingFormat) -> Self {
        match f {
            RecordingFormat::Mcap => Format::Mcap,
            RecordingFormat::Bag => Format::Bag,
            RecordingFormat::Rosbag2 => Format::Rosbag2,
            RecordingFormat::Csv => Format::CsvFolder,
            RecordingFormat::Hiro => Format::Hiro,
            RecordingFormat::Lerobot => Format::LeRobot,
        }
    }
}

/// How the columns of a LeRobot dataset become streams, and which task's episodes are read.
#[derive(Args, Debug, Clone, Default)]
pub(crate) struct LeRobotArgs {
    /// LeRobot datasets: the kind of a column's stream where its name does not tell it, as
    /// COLUMN=KIND, KIND one of pose, object_pose, wrench, electrodes, pressure, vibration,
    /// temperature, other (e.g. `--column-kind observation.state=pose`); repeatable. A pose
    /// is x y z qw qx qy qz, or x y z roll pitch yaw when so named in meta/info.json.
    #[arg(long = "column-kind", value_name = "COLUMN=KIND", value_parser = column_kind)]
    kinds: Vec<(String, StreamKind)>,
    /// LeRobot datasets: only the episodes of this task (its task_index, as
    /// meta/tasks.jsonl or meta/tasks.parquet numbers the tasks).
    #[arg(long)]
    task_index: Option<i64>,
}

impl LeRobotArgs {
    /// The reader's options.
    pub(crate) fn options(&self) -> LeRobotOptions {
        LeRobotOptions {
            kinds: self.kinds.iter().cloned().collect(),
            task: self.task_index,
        }
    }

    /// Whether any of these options was given.
    pub(crate) fn is_set(&self) -> bool {
        !self.kinds.is_empty() || self.task_index.is_some()
    }

    /// The task asked for.
    pub(crate) fn task(&self) -> Option<i64> {
        self.task_index
    }
}

fn column_kind(text: &str) -> Result<(String, StreamKind), String> {
    let (column, kind) = text
        .split_once('=')
        .ok_or_else(|| format!("expected COLUMN=KIND, got {text:?}"))?;
    let kind = StreamKind::from_name(kind.trim()).ok_or_else(|| {
        let names: Vec<_> = StreamKind::ALL.iter().map(|k| k.name()).collect();
        format!("unknown kind {kind:?}: one of {}", names.join(", "))
    })?;
    Ok((column.trim().to_owned(), kind))
}

/// Which recording of a path, for formats that hold several.
#[derive(Args, Debug, Clone, Default)]
pub(crate) struct RecordingChoice {
    /// LeRobot datasets: the episode to read (its episode_index); needed where the dataset
    /// or file holds more than one.
    #[arg(long)]
    episode: Option<i64>,
    #[command(flatten)]
    columns: LeRobotArgs,
}

impl RecordingChoice {
    /// An error unless nothing was chosen: for a `path` that is not a LeRobot dataset.
    pub(crate) fn only_for_lerobot(&self, path: &Path) -> Result<()> {
        if self.episode.is_some() || self.columns.is_set() {
            bail!(
                "{}: --episode, --column-kind and --task-index are for LeRobot datasets (give --format lerobot if it is one)",
                path.display()
            );
        }
        Ok(())
    }
}

/// Reads the recording at `path` in `format` (inferred when `None`), the episode `choice`
/// names of a LeRobot dataset.
pub(crate) fn read_recording(
    path: &Path,
    format: Option<RecordingFormat>,
    choice: &RecordingChoice,
) -> Result<Recording> {
    let format = format.map(Format::from).or_else(|| Format::infer(path));
    if format != Some(Format::LeRobot) {
        choice.only_for_lerobot(path)?;
    }
    let chosen = LeRobotChoice {
        episode: choice.episode,
        options: choice.columns.options(),
    };
    Ok(recording::read_chosen(path, format, &chosen)?)
}
