//! The `--format` of multi-stream recordings, and the options of LeRobot datasets, for clap.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use clap::Args;
use manigraph::io::joint_states::JointFields;
use manigraph::io::lerobot::LeRobotOptions;
use manigraph::io::recording::{self, Choice, LeRobotChoice, RecordingFormat as Format};
use manigraph::io::rosmsg::{Stamps, TopicChoice};
use manigraph::io::tf::TfChoice;
use manigraph::io::urdf::RobotDescription;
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

/// What of a ROS recording (MCAP, ROS 1 or ROS 2 bag) is read beyond its known messages:
/// `/tf` frames as pose streams, topics of any type by their definitions.
#[derive(Args, Debug, Clone, Default)]
pub(crate) struct RosArgs {
    /// ROS recordings: the tool's frame in /tf and /tf_static; its pose becomes the stream
    /// tf/FRAME, the recording's tool pose.
    #[arg(long = "tf-tool", value_name = "FRAME")]
    tool: Option<String>,
    /// ROS recordings: the object's frame in /tf; its pose becomes the object pose tf/FRAME.
    #[arg(long = "tf-object", value_name = "FRAME")]
    object: Option<String>,
    /// ROS recordings: the frame the /tf poses are expressed in (default: the root of the
    /// tool's transform tree).
    #[arg(long = "tf-base", value_name = "FRAME")]
    base: Option<String>,
    /// ROS recordings: the robot's URDF file; its joints, at the positions of the
    /// recording's sensor_msgs/JointState messages, place its links as robot_state_publisher
    /// would, as frames for --tf-tool, --tf-object and --tf-base (for a recording without
    /// the robot's /tf).
    #[arg(long, value_name = "FILE", value_parser = robot_description)]
    urdf: Option<RobotDescription>,
    /// ROS recordings: a topic of any message type to read by the definition the recording
    /// carries, as one stream of KIND (default other): every number of its messages a
    /// channel named by its field path; a pose takes position.x/y/z and orientation.w/x/y/z,
    /// a wrench force.x/y/z and torque.x/y/z (or six numbers). Repeatable.
    #[arg(long = "ros-topic", value_name = "TOPIC[=KIND]", value_parser = TopicChoice::parse)]
    topics: Vec<(String, StreamKind)>,
    /// ROS recordings: the time each message is read at: its header's stamp (a message
    /// without a header, or whose stamp is unset, at its log time), or the time the
    /// recording logged it, for publishers whose stamps are wrong.
    #[arg(long, value_enum, default_value_t = StampsArg::Header)]
    stamps: StampsArg,
    /// ROS recordings: the fields of sensor_msgs/JointState read, a comma-separated list of
    /// position, velocity, effort (e.g. `position,effort`: joint torques, as streams
    /// TOPIC/effort); positions always.
    #[arg(long = "joint-fields", value_name = "FIELDS", value_parser = JointFields::parse)]
    joint_fields: Option<JointFields>,
}

/// `--stamps`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum StampsArg {
    /// The header's stamp.
    #[default]
    Header,
    /// The time the recording logged the message.
    Log,
}

impl RosArgs {
    /// The frames chosen.
    pub(crate) fn tf(&self) -> TfChoice {
        TfChoice {
            tool: self.tool.clone(),
            object: self.object.clone(),
            base: self.base.clone(),
            robot: self.urdf.clone(),
        }
    }

    /// The topics chosen.
    pub(crate) fn topics(&self) -> TopicChoice {
        TopicChoice {
            kinds: self.topics.iter().cloned().collect(),
            stamps: match self.stamps {
                StampsArg::Header => Stamps::Header,
                StampsArg::Log => Stamps::Log,
            },
            joint_fields: self.joint_fields.unwrap_or_default(),
        }
    }

    /// Nothing chosen.
    fn is_empty(&self) -> bool {
        self.tf().is_empty() && self.topics().is_empty()
    }
}

/// `--urdf`: the description the file holds.
fn robot_description(path: &str) -> Result<RobotDescription, String> {
    RobotDescription::read(Path::new(path)).map_err(|e| e.to_string())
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
    #[command(flatten)]
    ros: RosArgs,
}

impl RecordingChoice {
    /// What the library reads by.
    fn choice(&self) -> Choice {
        Choice {
            lerobot: LeRobotChoice {
                episode: self.episode,
                options: self.columns.options(),
            },
            tf: self.ros.tf(),
            topics: self.ros.topics(),
        }
    }

    /// Nothing chosen.
    pub(crate) fn is_empty(&self) -> bool {
        self.episode.is_none() && !self.columns.is_set() && self.ros.is_empty()
    }

    /// An error unless nothing was chosen of what a recording in `format` does not hold:
    /// for a `path` that is not a LeRobot dataset, or not a ROS recording (`None`: neither).
    pub(crate) fn only_for(&self, path: &Path, format: Option<Format>) -> Result<()> {
        if format != Some(Format::LeRobot) && (self.episode.is_some() || self.columns.is_set()) {
            bail!(
                "{}: --episode, --column-kind and --task-index are for LeRobot datasets (give --format lerobot if it is one)",
                path.display()
            );
        }
        if !format.is_some_and(Format::is_ros) && !self.ros.is_empty() {
            bail!(
                "{}: --tf-tool, --tf-object, --tf-base, --urdf, --ros-topic, --stamps and --joint-fields are for ROS recordings (MCAP, ROS 1 and ROS 2 bags)",
                path.display()
            );
        }
        Ok(())
    }
}

/// A recording named on the command line, its format and what to choose of it.
#[derive(Args, Debug, Clone)]
pub(crate) struct RecordingArgs {
    /// The recording: an .mcap, ROS 1 .bag or .db3 file, a ROS 2 bag folder, a folder of CSV
    /// streams, a HIRO trial folder, or a LeRobot dataset or one of its .parquet files.
    recording: PathBuf,
    /// Recording format; inferred when not given.
    #[arg(long, value_enum)]
    format: Option<RecordingFormat>,
    #[command(flatten)]
    choice: RecordingChoice,
}

impl RecordingArgs {
    /// Its path.
    pub(crate) fn path(&self) -> &Path {
        &self.recording
    }

    /// Its streams ([`read_recording`]).
    pub(crate) fn read(&self) -> Result<Recording> {
        read_recording(&self.recording, self.format, &self.choice)
    }

    /// Everything it holds ([`inspect_recording`]).
    pub(crate) fn inspect(&self) -> Result<recording::Contents> {
        inspect_recording(&self.recording, self.format, &self.choice)
    }
}

/// Reads the recording at `path` in `format` (inferred when `None`), the episode `choice`
/// names of a LeRobot dataset, with the `/tf` frames it names of a ROS recording.
pub(crate) fn read_recording(
    path: &Path,
    format: Option<RecordingFormat>,
    choice: &RecordingChoice,
) -> Result<Recording> {
    let format = format.map(Format::from).or_else(|| Format::infer(path));
    choice.only_for(path, format)?;
    Ok(recording::read_chosen(path, format, &choice.choice())?)
}

/// Everything the recording at `path` holds ([`recording::inspect`]), read as
/// [`read_recording`] reads it.
fn inspect_recording(
    path: &Path,
    format: Option<RecordingFormat>,
    choice: &RecordingChoice,
) -> Result<recording::Contents> {
    let format = format.map(Format::from).or_else(|| Format::infer(path));
    choice.only_for(path, format)?;
    Ok(recording::inspect(path, format, &choice.choice())?)
}
