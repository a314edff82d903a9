//! Multi-stream recordings in any readable format, by name or inferred from the path.

use std::path::Path;

pub use super::mcap::{Contents, SkippedTopic};
use super::rosmsg::TopicChoice;
use super::tf::TfChoice;
use super::{ReadError, csv_recording, hiro, lerobot, mcap, rosbag, rosbag2};
use crate::signals::Recording;

/// Formats a multi-stream [`Recording`] is read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecordingFormat {
    /// An `.mcap` file with ROS 2 or ROS 1 messages ([`mcap`]).
    Mcap,
    /// A ROS 1 `.bag` file ([`rosbag`]).
    Bag,
    /// A ROS 2 bag: its folder, or one of its `.db3` files ([`rosbag2`]).
    Rosbag2,
    /// A folder of CSV files, one per stream ([`csv_recording`]).
    CsvFolder,
    /// A HIRO trial folder ([`hiro`]).
    Hiro,
    /// A LeRobot dataset holding one episode, or one of its `.parquet` files
    /// ([`lerobot`]; [`lerobot::read_episode`] picks one of several).
    LeRobot,
}

fn has_csv(dir: &Path, depth: usize) -> bool {
    std::fs::read_dir(dir).is_ok_and(|entries| {
        entries.filter_map(|e| e.ok()).any(|e| {
            let p = e.path();
            p.extension().is_some_and(|x| x.eq_ignore_ascii_case("csv"))
                || (depth > 0 && p.is_dir() && has_csv(&p, depth - 1))
        })
    })
}

impl RecordingFormat {
    /// Whether it holds ROS messages (MCAP, ROS 1 or ROS 2 bag), and so can hold `/tf`.
    pub fn is_ros(self) -> bool {
        matches!(self, Self::Mcap | Self::Bag | Self::Rosbag2)
    }

    /// The format of `path`: an `.mcap`, `.bag`, `.db3` or `.parquet` file, a HIRO trial
    /// folder (`R_Torques.dat`), a LeRobot dataset (`meta/info.json`), a ROS 2 bag folder
    /// (`metadata.yaml`, or `.db3` files), a folder holding CSV files (directly or one level
    /// down); `None` otherwise.
    pub fn infer(path: &Path) -> Option<Self> {
        if path.is_file() {
            let is = |ext: &str| {
                path.extension()
                    .is_some_and(|e| e.eq_ignore_ascii_case(ext))
            };
            return if is("mcap") {
                Some(Self::Mcap)
            } else if is("bag") {
                Some(Self::Bag)
            } else if is("db3") {
                Some(Self::Rosbag2)
            } else if is("parquet") {
                Some(Self::LeRobot)
            } else {
                None
            };
        }
        if path.join(hiro::TORQUES).is_file() {
            return Some(Self::Hiro);
        }
        if lerobot::is_dataset(path) {
            return Some(Self::LeRobot);
        }
        if rosbag2::is_bag(path) {
            return Some(Self::Rosbag2);
        }
        (path.is_dir() && has_csv(path, 1)).then_some(Self::CsvFolder)
    }
}

/// Which episode of a LeRobot dataset to read, and how its columns become streams.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LeRobotChoice {
    /// The episode (its `episode_index`); needed where the dataset or file holds several.
    pub episode: Option<i64>,
    /// How its columns become streams.
    pub options: lerobot::LeRobotOptions,
}

impl LeRobotChoice {
    /// Whether nothing was chosen.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

/// What to read of a recording beyond its own streams: a LeRobot dataset's episode and
/// column kinds, a ROS recording's `/tf` frames.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Choice {
    /// Of a LeRobot dataset.
    pub lerobot: LeRobotChoice,
    /// Of an MCAP file or a ROS 1 or ROS 2 bag: its `/tf` frames to read as poses.
    pub tf: TfChoice,
    /// Of an MCAP file or a ROS 1 or ROS 2 bag: its topics to read by their definitions.
    pub topics: TopicChoice,
}

/// Reads the recording at `path` in `format` (inferred when `None`).
pub fn read(path: &Path, format: Option<RecordingFormat>) -> Result<Recording, ReadError> {
    read_chosen(path, format, &Choice::default())
}

/// Reads the recording at `path` in `format` (inferred when `None`): of a LeRobot dataset
/// the episode `choice` names (the only one where it names none) read as it says, of a ROS
/// recording also the pose streams of the `/tf` frames it names and the topics it names read
/// by their definitions; a choice for a recording of another format is an error.
pub fn read_chosen(
    path: &Path,
    format: Option<RecordingFormat>,
    choice: &Choice,
) -> Result<Recording, ReadError> {
    let lerobot = &choice.lerobot;
    match checked_format(path, format, choice)? {
        RecordingFormat::Mcap => {
            mcap::read_streams(path, &choice.topics)?.finish_with(path, &choice.tf)
        }
        RecordingFormat::Bag => {
            rosbag::read_streams(path, &choice.topics)?.finish_with(path, &choice.tf)
        }
        RecordingFormat::Rosbag2 => {
            rosbag2::read_streams(path, &choice.topics)?.finish_with(path, &choice.tf)
        }
        RecordingFormat::CsvFolder => csv_recording::read_dir(path),
        RecordingFormat::Hiro => hiro::read_trial(path),
        RecordingFormat::LeRobot => match lerobot.episode {
            Some(episode) => lerobot::read_episode(path, episode, &lerobot.options),
            None => lerobot::read_single(path, &lerobot.options),
        },
    }
}

/// Everything the recording at `path` holds, read as [`read_chosen`] reads it: its
/// streams, and of a ROS recording its transforms and the topics that gave no stream —
/// also where none did, to see which frame or topic to choose.
///
/// ```
/// use manigraph::io::recording::{Choice, inspect};
/// use std::path::Path;
/// let bag = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/rosbag2/tf");
/// let contents = inspect(&bag, None, &Choice::default())?;
/// assert_eq!(contents.recording.streams[0].name, "wrench");
/// let moving: Vec<_> = contents.transforms.iter().filter(|t| t.moving).map(|t| &t.child).collect();
/// assert_eq!(moving, ["link1", "link2"]);
/// # Ok::<(), manigraph::io::ReadError>(())
/// ```
pub fn inspect(
    path: &Path,
    format: Option<RecordingFormat>,
    choice: &Choice,
) -> Result<Contents, ReadError> {
    let contents = match checked_format(path, format, choice)? {
        RecordingFormat::Mcap => {
            mcap::read_streams(path, &choice.topics)?.contents(path, &choice.tf)?
        }
        RecordingFormat::Bag => {
            rosbag::read_streams(path, &choice.topics)?.contents(path, &choice.tf)?
        }
        RecordingFormat::Rosbag2 => {
            rosbag2::read_streams(path, &choice.topics)?.contents(path, &choice.tf)?
        }
        other => Contents {
            recording: read_chosen(path, Some(other), choice)?,
            transforms: Vec::new(),
            skipped: Vec::new(),
            unstamped: Vec::new(),
        },
    };
    Ok(contents)
}

/// The format of `path` (`format`, or inferred), checked against what `choice` asks of it.
fn checked_format(
    path: &Path,
    format: Option<RecordingFormat>,
    choice: &Choice,
) -> Result<RecordingFormat, ReadError> {
    let Some(format) = format.or_else(|| RecordingFormat::infer(path)) else {
        return Err(ReadError::new(
            path,
            if path.exists() {
                "not a recording (an .mcap, .bag, .db3 or .parquet file, a ROS 2 bag folder, a HIRO trial folder, a LeRobot dataset, a folder of CSV streams)"
            } else {
                "no such file or folder"
            },
        ));
    };
    if format != RecordingFormat::LeRobot && !choice.lerobot.is_empty() {
        return Err(ReadError::new(
            path,
            "an episode, column kinds and a task are for LeRobot datasets, and this is none",
        ));
    }
    if !format.is_ros() && !choice.topics.is_empty() {
        return Err(ReadError::new(
            path,
            "topics, stamps and joint fields are for ROS recordings (MCAP, ROS 1 and ROS 2 bags), and this is none",
        ));
    }
    if !format.is_ros() && !choice.tf.is_empty() {
        return Err(ReadError::new(
            path,
            "/tf frames and robot descriptions are for ROS recordings (MCAP, ROS 1 and ROS 2 bags), and this is none",
        ));
    }
    Ok(format)
}
