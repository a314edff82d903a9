//! MCAP recordings with ROS 2 (CDR) messages: one channel per stream, each with its schema,
//! readable by Foxglove, `ros2 bag` and the official `mcap` libraries. Read with their
//! chunks uncompressed or compressed by zstd or lz4, as those write them.
//!
//! | stream kind | topic | message |
//! |---|---|---|
//! | [`StreamKind::Pose`], [`StreamKind::ObjectPose`] | `/NAME` | `geometry_msgs/msg/PoseStamped` |
//! | [`StreamKind::Wrench`] | `/NAME` | `geometry_msgs/msg/WrenchStamped` |
//! | [`StreamKind::Other`] | `/NAME` | `sensor_msgs/msg/JointState` (positions, and where chosen velocities and efforts as `NAME/velocity`, `NAME/effort`; where publishers share the topic, each with joints of its own, a stream `NAME/JOINT` per set of joints: [`super::joint_states`]) |
//! | `P/electrodes`, `P/pressure`, `P/temperature`, `P/vibration` | `/P/biotac` | `manigraph_msgs/msg/BioTac`, one per 10 ms frame |
//! | the same four per BioTac of a hand, `T/btN/…` for board position N | `/T` | `biotac_sensors/msg/BioTacHand` (read only: the SynTouch driver's message, [`super::biotac_hand`]) |
//!
//! Each channel's metadata carries `manigraph.kind`, so that a pose is read back as the
//! tool's or the object's; files from elsewhere fall back on the topic name.
//!
//! `tf2_msgs/msg/TFMessage` on `/tf` and `/tf_static` is read too: the frames a
//! [`TfChoice`] names become pose streams ([`super::tf`]).
//!
//! Topics of any other type are read when a [`TopicChoice`] names them, by the definition
//! the file carries in its schemas ([`super::rosmsg`]).
//!
//! A message is at its header's stamp; one without a header, or whose stamp is unset, at
//! its log time; every message at its log time where the [`TopicChoice`] asks for
//! [`Stamps::Log`].
//!
//! The reader also takes the same messages ROS 1 serialised (message encoding `ros1`,
//! schema names without `/msg/`, e.g. `geometry_msgs/PoseStamped`), as `mcap convert`
//! writes a ROS 1 bag ([`super::ros1`]).

use std::borrow::Cow;
use std::collections::{BTreeMap, BTreeSet};
use std::io::Cursor;
use std::path::Path;

use super::ReadError;
use super::biotac_hand;
use super::joint_states::JointTopic;
use super::ros1;
use super::ros2::{self, BioTac, Header, JointState, PoseStamped, Time, WrenchStamped};
use super::rosmsg::{self, ChosenTopic, Stamps, TopicChoice, Wire};
use super::tf::{TfChoice, TfTree, TransformSummary};
use crate::robot::{BioTacFrame, PAC_PER_FRAME, PAC_RATE};
use crate::signals::{Recording, Stream, StreamKind};

const KIND_KEY: &str = "manigraph.kind";

/// A recording that cannot be written as MCAP, or a failed write.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// A stream does not fit its message type.
    #[error("stream {stream}: {message}")]
    Stream {
        /// The stream.
        stream: String,
        /// Why.
        message: String,
    },
    /// The MCAP writer failed.
    #[error("mcap: {0}")]
    Mcap(String),
    /// The file could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
}

fn stream_error(stream: &Stream, message: impl Into<String>) -> WriteError {
    WriteError::Stream {
        stream: stream.name.clone(),
        message: message.into(),
    }
}

fn header(t: f64, frame: &str) -> Header {
    Header {
        stamp: Time::from_seconds(t),
        frame_id: frame.to_owned(),
    }
}

/// A message to write: time (ns), channel, bytes.
type Pending = (u64, u16, Vec<u8>);

struct Channels<W: std::io::Write + std::io::Seek> {
    writer: mcap::Writer<W>,
    schemas: BTreeMap<&'static str, u16>,
}

impl<W: std::io::Write + std::io::Seek> Channels<W> {
    fn add(&mut self, schema: &'static str, topic: &str, kind: &str) -> Result<u16, WriteError> {
        let id = match self.schemas.get(schema) {
            Some(&id) => id,
            None => {
                let text = ros2::schema(schema).unwrap_or_default();
                let id = self
                    .writer
                    .add_schema(schema, "ros2msg", text.as_bytes())
                    .map_err(|e| WriteError::Mcap(e.to_string()))?;
                self.schemas.insert(schema, id);
                id
            }
        };
        let metadata = BTreeMap::from([(KIND_KEY.to_owned(), kind.to_owned())]);
        self.writer
            .add_channel(id, topic, "cdr", &metadata)
            .map_err(|e| WriteError::Mcap(e.to_string()))
    }
}

fn encode<T: serde::Serialize>(stream: &Stream, message: &T) -> Result<Vec<u8>, WriteError> {
    ros2::encode(message).map_err(|e| stream_error(stream, e))
}

/// The MCAP bytes of `recording` (deterministic: same recording, same bytes).
pub fn to_bytes(recording: &Recording) -> Result<Vec<u8>, WriteError> {
    let options = mcap::WriteOptions::new()
        .compression(None)
        .profile("ros2")
        .library("manigraph");
    let writer = options
        .create(Cursor::new(Vec::new()))
        .map_err(|e| WriteError::Mcap(e.to_string()))?;
    let mut channels = Channels {
        writer,
        schemas: BTreeMap::new(),
    };
    let mut pending: Vec<Pending> = Vec::new();
    let mut biotacs: BTreeMap<String, [Option<&Stream>; 4]> = BTreeMap::new();
    for stream in &recording.streams {
        let topic = format!("/{}", stream.name);
        match stream.kind {
            StreamKind::Pose | StreamKind::ObjectPose => {
                if stream.dim() != 7 {
                    return Err(stream_error(
                        stream,
                        "a pose needs 7 channels: x y z qw qx qy qz",
                    ));
                }
                let id = channels.add(ros2::POSE_STAMPED, &topic, stream.kind.name())?;
                for (i, &t) in stream.times.iter().enumerate() {
                    let r = stream.row(i);
                    let message = PoseStamped {
                        header: header(t, "world"),
                        position: [r[0], r[1], r[2]],
                        orientation: [r[4], r[5], r[6], r[3]],
                    };
                    pending.push((
                        Time::from_seconds(t).nanoseconds(),
                        id,
                        encode(stream, &message)?,
                    ));
                }
            }
            StreamKind::Wrench => {
                if stream.dim() != 6 {
                    return Err(stream_error(stream, "a wrench needs 6 channels"));
                }
                let id = channels.add(ros2::WRENCH_STAMPED, &topic, "wrench")?;
                for (i, &t) in stream.times.iter().enumerate() {
                    let r = stream.row(i);
                    let message = WrenchStamped {
                        header: header(t, "tool"),
                        force: [r[0], r[1], r[2]],
                        torque: [r[3], r[4], r[5]],
                    };
                    pending.push((
                        Time::from_seconds(t).nanoseconds(),
                        id,
                        encode(stream, &message)?,
                    ));
                }
            }
            StreamKind::Other => {
                let id = channels.add(ros2::JOINT_STATE, &topic, "other")?;
                for (i, &t) in stream.times.iter().enumerate() {
                    let message = JointState {
                        header: header(t, ""),
                        name: stream.channels.clone(),
                        position: stream.row(i).to_vec(),
                        velocity: Vec::new(),
                        effort: Vec::new(),
                    };
                    pending.push((
                        Time::from_seconds(t).nanoseconds(),
                        id,
                        encode(stream, &message)?,
                    ));
                }
            }
            StreamKind::Electrodes
            | StreamKind::Pressure
            | StreamKind::Temperature
            | StreamKind::Vibration => {
                let Some((prefix, _)) = stream.name.rsplit_once('/') else {
                    return Err(stream_error(
                        stream,
                        "BioTac streams are named SENSOR/electrodes, SENSOR/pressure, …",
                    ));
                };
                let slot = match stream.kind {
                    StreamKind::Electrodes => 0,
                    StreamKind::Pressure => 1,
                    StreamKind::Temperature => 2,
                    _ => 3,
                };
                biotacs.entry(prefix.to_owned()).or_default()[slot] = Some(stream);
            }
        }
    }
    for (prefix, [electrodes, pressure, temperature, vibration]) in &biotacs {
        let (Some(e), Some(p), Some(v)) = (electrodes, pressure, vibration) else {
            return Err(WriteError::Stream {
                stream: prefix.clone(),
                message: "a BioTac needs electrodes, pressure and vibration streams".into(),
            });
        };
        let n = e.times.len();
        if e.dim() != 19 || p.dim() != 1 || v.dim() != 1 {
            return Err(stream_error(
                e,
                "a BioTac has 19 electrodes, 1 pressure, 1 vibration channel",
            ));
        }
        if p.times.len() != n || v.times.len() != n * PAC_PER_FRAME {
            return Err(stream_error(
                e,
                "BioTac streams must share frames: one pressure and 22 vibration samples per electrode row",
            ));
        }
        let id = channels.add(ros2::BIOTAC, &format!("/{prefix}/biotac"), "biotac")?;
        let count = |x: f64| x.round().clamp(0.0, 65535.0) as u16;
        for i in 0..n {
            let t = e.times[i];
            let (tac, tdc) = match temperature {
                Some(s) if s.dim() == 2 && s.times.len() == n => {
                    (count(s.row(i)[0]), count(s.row(i)[1]))
                }
                _ => (0, 0),
            };
            let message = BioTac {
                header: header(t, prefix),
                electrodes: std::array::from_fn(|j| count(e.row(i)[j])),
                pdc: count(p.row(i)[0]),
                tac,
                tdc,
                pac: std::array::from_fn(|k| count(v.values[i * PAC_PER_FRAME + k])),
            };
            pending.push((
                Time::from_seconds(t).nanoseconds(),
                id,
                encode(e, &message)?,
            ));
        }
    }
    pending.sort_by_key(|(t, id, _)| (*t, *id));
    for (sequence, (time, channel_id, data)) in pending.into_iter().enumerate() {
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: sequence as u32,
            log_time: time,
            publish_time: time,
        };
        channels
            .writer
            .write_to_known_channel(&header, &data)
            .map_err(|e| WriteError::Mcap(e.to_string()))?;
    }
    channels
        .writer
        .finish()
        .map_err(|e| WriteError::Mcap(e.to_string()))?;
    Ok(channels.writer.into_inner().into_inner())
}

/// Writes `recording` to `path` atomically.
pub fn write(path: &Path, recording: &Recording) -> Result<(), WriteError> {
    let bytes = to_bytes(recording)?;
    super::write_atomic(path, &bytes).map_err(|source| WriteError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// Reads the streams of an MCAP file. Channels with a schema it does not know are skipped;
/// a file with none it knows is an error.
pub fn read(path: &Path) -> Result<Recording, ReadError> {
    read_with(path, &TfChoice::default())
}

/// Reads the streams of an MCAP file, and the pose streams of the `/tf` frames `tf` names.
pub fn read_with(path: &Path, tf: &TfChoice) -> Result<Recording, ReadError> {
    read_streams(path, &TopicChoice::default())?.finish_with(path, tf)
}

/// The messages of `path`, before the streams are put together ([`RosStreams`]), the
/// topics `topics` names read by their definitions.
pub(crate) fn read_streams(path: &Path, topics: &TopicChoice) -> Result<RosStreams, ReadError> {
    let bytes = std::fs::read(path).map_err(|e| ReadError::new(path, e.to_string()))?;
    streams_of(path, &bytes, topics)
}

/// The messages of MCAP `bytes`, each stream under its channel's id.
fn streams_of(path: &Path, bytes: &[u8], topics: &TopicChoice) -> Result<RosStreams, ReadError> {
    let mut streams = RosStreams::new(topics);
    add_messages(path, bytes, &mut streams, |channel, _| u32::from(channel))?;
    Ok(streams)
}

fn strings(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| (*s).to_owned()).collect()
}

/// A message as its ROS 2 type `T`, decoded from CDR or from the ROS 1 layout `R`.
fn decode<T, R>(encoding: Wire, data: &[u8]) -> Result<T, String>
where
    T: for<'de> serde::Deserialize<'de>,
    R: for<'de> serde::Deserialize<'de>
        + ros2::Stamped<Header = ros1::Header, With<ros2::Header> = T>,
{
    match encoding {
        Wire::Cdr => ros2::decode(data),
        Wire::Ros1 => ros1::to_ros2(ros1::decode::<R>(data)?),
    }
}

/// The streams of ROS messages as they are read, one entry per topic and message type,
/// under its first channel (an MCAP channel, a bag's connection; a ROS 1 bag has one per
/// publisher): the messages this project writes, from CDR or ROS 1 bytes.
#[derive(Default)]
pub(crate) struct RosStreams {
    streams: BTreeMap<u32, Vec<Stream>>,
    tf: TfTree,
    skipped: BTreeMap<String, SkippedTopic>,
    /// The channels seen ([`Self::register`]).
    checked: BTreeSet<u32>,
    /// The topics to read by their definitions.
    topics: TopicChoice,
    /// Those of them seen, by channel.
    chosen: BTreeMap<u32, ChosenTopic>,
    /// Every topic seen.
    seen: BTreeSet<String>,
    /// The JointState topics, by channel ([`super::joint_states`]).
    joints: BTreeMap<u32, JointTopic>,
    /// The first channel of each topic and message type: a topic's later channels (a ROS 1
    /// bag's connections of other publishers) are read into its streams.
    firsts: BTreeMap<(String, String), u32>,
    /// The channels read into an earlier one's streams, and that one.
    merged: BTreeMap<u32, u32>,
    /// The topics of messages whose header stamps were unset, read at their log times: the
    /// messages of each.
    unstamped: BTreeMap<String, usize>,
}

/// The time a message of `topic` is read at by `stamps`, its header's `stamp` (s; `None`
/// without a header) and `log_time` (s), counting it in `unstamped` where its stamp is unset.
fn read_time(
    stamps: Stamps,
    unstamped: &mut BTreeMap<String, usize>,
    topic: &str,
    stamp: Option<f64>,
    log_time: f64,
) -> f64 {
    let (t, unset) = stamps.time(stamp, log_time);
    if unset {
        match unstamped.get_mut(topic) {
            Some(n) => *n += 1,
            None => {
                unstamped.insert(topic.to_owned(), 1);
            }
        }
    }
    t
}

/// The four streams of one BioTac, named `PREFIX/electrodes`, `…/pressure`,
/// `…/temperature`, `…/vibration`, empty.
pub(crate) fn biotac_streams(prefix: &str) -> Vec<Stream> {
    vec![
        Stream::empty(
            &format!("{prefix}/electrodes"),
            StreamKind::Electrodes,
            (1..=19).map(|i| format!("e{i}")).collect(),
        ),
        Stream::empty(
            &format!("{prefix}/pressure"),
            StreamKind::Pressure,
            strings(&["pdc"]),
        ),
        Stream::empty(
            &format!("{prefix}/temperature"),
            StreamKind::Temperature,
            strings(&["tac", "tdc"]),
        ),
        Stream::empty(
            &format!("{prefix}/vibration"),
            StreamKind::Vibration,
            strings(&["pac"]),
        ),
    ]
}

/// Appends `frame` at `t` to the four streams of [`biotac_streams`]: its AC pressure's 22
/// samples end at `t`, 1/2200 s apart.
pub(crate) fn push_biotac(s: &mut [Stream], t: f64, frame: &BioTacFrame) {
    s[0].times.push(t);
    s[0].values
        .extend(frame.electrodes.iter().map(|&e| f64::from(e)));
    s[1].times.push(t);
    s[1].values.push(f64::from(frame.pdc));
    s[2].times.push(t);
    s[2].values
        .extend_from_slice(&[f64::from(frame.tac), f64::from(frame.tdc)]);
    for (k, &v) in frame.pac.iter().enumerate() {
        s[3].times
            .push(t - (PAC_PER_FRAME - 1 - k) as f64 / PAC_RATE);
        s[3].values.push(f64::from(v));
    }
}

/// A topic that gave no stream, as [`Contents`] lists it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SkippedTopic {
    /// The topic (without its leading `/`).
    pub topic: String,
    /// Its message type, as the recording names it (with its encoding where that is
    /// neither CDR nor ROS 1's).
    pub message_type: String,
    /// Its messages.
    pub messages: usize,
}

/// Everything a ROS recording holds: the streams it gives, its transforms, the topics it
/// skips ([`super::recording::inspect`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Contents {
    /// The streams (none where no topic is of a type read).
    pub recording: Recording,
    /// Its `/tf` and `/tf_static` transforms.
    pub transforms: Vec<TransformSummary>,
    /// The topics that gave no stream.
    pub skipped: Vec<SkippedTopic>,
    /// The topics of messages whose header stamps were unset, read at their log times.
    pub unstamped: Vec<UnstampedTopic>,
}

/// A topic of messages whose header stamps were unset (zero), as [`Contents`] lists it:
/// those messages are at the times the recording logged them ([`Stamps::Header`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnstampedTopic {
    /// The topic (without its leading `/`).
    pub topic: String,
    /// Its messages whose stamps were unset.
    pub messages: usize,
}

impl RosStreams {
    /// Adds one message of `channel` on `topic` (without its leading `/`), logged at
    /// `log_time` (s): `message_type` is its ROS 2 name, `kind_hint` the `manigraph.kind`
    /// its channel carries. A topic chosen ([`Self::register`]) is read by its definition;
    /// of the others, a type it does not know is skipped. The message is at the time the
    /// [`TopicChoice`]'s [`Stamps`] give.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn add(
        &mut self,
        channel: u32,
        topic: &str,
        message_type: &str,
        encoding: Wire,
        kind_hint: Option<&str>,
        data: &[u8],
        log_time: f64,
    ) -> Result<(), String> {
        let channel = self.merged.get(&channel).copied().unwrap_or(channel);
        let (stamps, unstamped) = (self.topics.stamps, &mut self.unstamped);
        let mut time = |stamp: f64| read_time(stamps, unstamped, topic, Some(stamp), log_time);
        if let Some(chosen) = self.chosen.get_mut(&channel) {
            return chosen.add(topic, encoding, data, |stamp| {
                read_time(stamps, unstamped, topic, stamp, log_time)
            });
        }
        let streams = &mut self.streams;
        match message_type {
            ros2::POSE_STAMPED => {
                let m = decode::<PoseStamped, ros1::PoseStamped>(encoding, data)?;
                let kind = match kind_hint {
                    Some("object_pose") => StreamKind::ObjectPose,
                    Some(_) => StreamKind::Pose,
                    None if topic.contains("object") => StreamKind::ObjectPose,
                    None => StreamKind::Pose,
                };
                let s = streams.entry(channel).or_insert_with(|| {
                    vec![Stream::empty(
                        topic,
                        kind,
                        strings(&["x", "y", "z", "qw", "qx", "qy", "qz"]),
                    )]
                });
                let o = m.orientation;
                s[0].times.push(time(m.header.stamp.seconds()));
                s[0].values.extend_from_slice(&[
                    m.position[0],
                    m.position[1],
                    m.position[2],
                    o[3],
                    o[0],
                    o[1],
                    o[2],
                ]);
            }
            ros2::WRENCH_STAMPED => {
                let m = decode::<WrenchStamped, ros1::WrenchStamped>(encoding, data)?;
                let s = streams.entry(channel).or_insert_with(|| {
                    vec![Stream::empty(
                        topic,
                        StreamKind::Wrench,
                        strings(&["fx", "fy", "fz", "mx", "my", "mz"]),
                    )]
                });
                s[0].times.push(time(m.header.stamp.seconds()));
                s[0].values.extend_from_slice(&m.force);
                s[0].values.extend_from_slice(&m.torque);
            }
            ros2::JOINT_STATE => {
                let m = decode::<JointState, ros1::JointState>(encoding, data)?;
                let fields = self.topics.joint_fields;
                self.joints
                    .entry(channel)
                    .or_insert_with(|| JointTopic::new(topic, fields))
                    .add(
                        time(m.header.stamp.seconds()),
                        &m.name,
                        [&m.position, &m.velocity, &m.effort],
                    )?;
            }
            ros2::BIOTAC => {
                let m = decode::<BioTac, ros1::BioTac>(encoding, data)?;
                let prefix = topic.strip_suffix("/biotac").unwrap_or(topic);
                let s = streams
                    .entry(channel)
                    .or_insert_with(|| biotac_streams(prefix));
                let frame = BioTacFrame {
                    electrodes: m.electrodes,
                    pdc: m.pdc,
                    tac: m.tac,
                    tdc: m.tdc,
                    pac: m.pac,
                };
                push_biotac(s, time(m.header.stamp.seconds()), &frame);
            }
            biotac_hand::BIOTAC_HAND => {
                let (stamp, biotacs) = biotac_hand::decode(encoding, data)?;
                biotac_hand::add_frame(
                    streams.entry(channel).or_default(),
                    topic,
                    time(stamp),
                    &biotacs,
                )?;
            }
            ros2::TF_MESSAGE | "tf/msg/tfMessage" => {
                let m = match encoding {
                    Wire::Cdr => ros2::decode::<ros2::TfMessage>(data)?,
                    Wire::Ros1 => ros1::tf_to_ros2(ros1::decode::<ros1::TfMessage>(data)?)?,
                };
                let fixed = topic.ends_with("tf_static");
                for t in m.transforms {
                    let stamp = t.header.stamp.seconds();
                    self.tf.add(
                        &t.header.frame_id,
                        &t.child_frame_id,
                        // A static transform holds at every time.
                        if fixed { stamp } else { time(stamp) },
                        t.translation,
                        t.rotation,
                        fixed,
                    )?;
                }
            }
            _ => self.skip(topic, message_type)?,
        }
        Ok(())
    }

    /// No messages yet; the topics `topics` names are to be read by their definitions.
    pub(crate) fn new(topics: &TopicChoice) -> Self {
        Self {
            topics: topics.clone(),
            ..Self::default()
        }
    }

    /// Notes `channel`, of `topic` (without its leading `/`) and `message_type` (its ROS 2
    /// name), with the definition the recording carries of its messages if any, before its
    /// messages are added; only the first call per channel counts. A topic the
    /// [`TopicChoice`] names is read by that definition (it needs one); a type whose layout
    /// has variants is checked against the one read ([`biotac_hand::check_definition`]).
    pub(crate) fn register(
        &mut self,
        channel: u32,
        topic: &str,
        message_type: &str,
        definition: Option<&[u8]>,
    ) -> Result<(), String> {
        if !self.checked.insert(channel) {
            return Ok(());
        }
        self.seen.insert(topic.to_owned());
        let first = *self
            .firsts
            .entry((topic.to_owned(), message_type.to_owned()))
            .or_insert(channel);
        if first != channel {
            self.merged.insert(channel, first);
        }
        if let Some(&kind) = self.topics.kinds.get(topic) {
            let Some(definition) = definition.filter(|d| !d.is_empty()) else {
                return Err(format!(
                    "the recording holds no .msg definition of {message_type}, which reading the topic needs (ROS 1 bags and MCAP files of ros1msg or ros2msg schemas carry one, ROS 2 bags since Iron)"
                ));
            };
            let chosen = ChosenTopic::new(message_type, definition, kind)?;
            match self.chosen.get(&first) {
                Some(earlier) if !earlier.reads_like(&chosen) => {
                    return Err(format!(
                        "the topic's channels (a ROS 1 bag's connections) carry different definitions of {message_type}"
                    ));
                }
                Some(_) => {}
                None => {
                    self.chosen.insert(channel, chosen);
                }
            }
            return Ok(());
        }
        if let Some(definition) = definition.filter(|_| message_type == biotac_hand::BIOTAC_HAND) {
            let text = std::str::from_utf8(definition)
                .map_err(|_| format!("the definition of {message_type} is not UTF-8 text"))?;
            biotac_hand::check_definition(text)?;
        }
        Ok(())
    }

    /// Notes a message of `topic` that gives no stream: its type is not one read, or its
    /// serialisation is none read (then `message_type` says which). A topic chosen to be
    /// read is an error instead.
    pub(crate) fn skip(&mut self, topic: &str, message_type: &str) -> Result<(), String> {
        if self.topics.kinds.contains_key(topic) {
            return Err(format!(
                "the topic was chosen to be read, but its messages ({message_type}) are not CDR or ROS 1 serialised with a definition"
            ));
        }
        self.seen.insert(topic.to_owned());
        self.skipped
            .entry(topic.to_owned())
            .or_insert_with(|| SkippedTopic {
                topic: topic.to_owned(),
                message_type: message_type.to_owned(),
                messages: 0,
            })
            .messages += 1;
        Ok(())
    }

    /// The recording of `path`: its streams in the order of their channels, each with
    /// strictly increasing times.
    pub(crate) fn finish(self, path: &Path) -> Result<Recording, ReadError> {
        self.finish_with(path, &TfChoice::default())
    }

    /// As [`Self::finish`], with the pose streams of the `/tf` frames `tf` names (see
    /// [`Self::contents`]); a recording without any stream is an error.
    pub(crate) fn finish_with(self, path: &Path, tf: &TfChoice) -> Result<Recording, ReadError> {
        let tf_hint = if self.tf.is_empty() {
            String::new()
        } else {
            format!(
                "; its /tf transforms give a pose when a frame is chosen (frames: {})",
                self.tf.frames().join(", ")
            )
        };
        let topic_hint = if self.skipped.is_empty() {
            String::new()
        } else {
            let topics: Vec<String> = self
                .skipped
                .values()
                .map(|t| format!("/{} ({})", t.topic, t.message_type))
                .collect();
            format!(
                "; its topics of other types give streams when chosen, read by their definitions: {}",
                topics.join(", ")
            )
        };
        let contents = self.contents(path, tf)?;
        if contents.recording.streams.is_empty() {
            return Err(ReadError::new(
                path,
                format!(
                    "no topic with a known ROS 2 or ROS 1 message (PoseStamped, WrenchStamped, JointState, manigraph_msgs/BioTac, biotac_sensors/BioTacHand){tf_hint}{topic_hint}"
                ),
            ));
        }
        Ok(contents.recording)
    }

    /// Everything read of `path`: the streams in the order of their channels, each with
    /// strictly increasing times, with the pose streams of the `/tf` frames `tf` names each
    /// just before the first topic's stream of its kind (so that it is the recording's pose
    /// of that kind), or after them all; the transforms; the topics skipped.
    pub(crate) fn contents(mut self, path: &Path, tf: &TfChoice) -> Result<Contents, ReadError> {
        if let Some(topic) = self.topics.kinds.keys().find(|t| !self.seen.contains(*t)) {
            return Err(rosmsg::missing_topic(path, topic, &self.seen));
        }
        for (channel, chosen) in std::mem::take(&mut self.chosen) {
            self.streams
                .entry(channel)
                .or_default()
                .extend(chosen.into_stream());
        }
        let joints: Vec<(u32, Vec<(usize, Stream)>)> = std::mem::take(&mut self.joints)
            .into_iter()
            .map(|(channel, joints)| (channel, joints.into_fields()))
            .collect();
        if let Some(robot) = &tf.robot {
            let positions: Vec<&Stream> = joints
                .iter()
                .flat_map(|(_, fields)| fields.iter().filter(|(f, _)| *f == 0).map(|(_, s)| s))
                .collect();
            let frames: Vec<&str> = [&tf.tool, &tf.object, &tf.base]
                .into_iter()
                .flatten()
                .map(String::as_str)
                .collect();
            robot
                .add_transforms(&mut self.tf, &positions, &frames)
                .map_err(|e| {
                    ReadError::new(path, format!("robot description {}: {e}", robot.name()))
                })?;
        }
        for (channel, fields) in joints {
            self.streams
                .entry(channel)
                .or_default()
                .extend(fields.into_iter().map(|(_, s)| s));
        }
        let mut streams: Vec<Stream> = self.streams.into_values().flatten().collect();
        if tf.base.is_some() && tf.tool.is_none() && tf.object.is_none() {
            return Err(ReadError::new(
                path,
                "a /tf base frame was given without a tool or object frame to place in it",
            ));
        }
        for (frame, kind) in [
            (&tf.tool, StreamKind::Pose),
            (&tf.object, StreamKind::ObjectPose),
        ] {
            if let Some(frame) = frame {
                let stream = self
                    .tf
                    .pose_stream(frame, tf.base.as_deref(), kind)
                    .map_err(|e| ReadError::new(path, e))?;
                let at = streams
                    .iter()
                    .position(|s| s.kind == kind)
                    .unwrap_or(streams.len());
                streams.insert(at, stream);
            }
        }
        for s in &streams {
            if let Some(i) = s.times.windows(2).position(|w| w[1] <= w[0]) {
                let hint = match self.topics.stamps {
                    Stamps::Header => {
                        "; read at their header stamps: log stamps (`--stamps log`) read each message at the time the recording logged it"
                    }
                    Stamps::Log => "",
                };
                return Err(ReadError::new(
                    path,
                    format!(
                        "stream {}: its time at row {} ({:.9} s) is not after the one before ({:.9} s){hint}",
                        s.name,
                        i + 1,
                        s.times[i + 1],
                        s.times[i]
                    ),
                ));
            }
        }
        Ok(Contents {
            recording: Recording { streams },
            transforms: self.tf.transforms(),
            skipped: self.skipped.into_values().collect(),
            unstamped: self
                .unstamped
                .into_iter()
                .map(|(topic, messages)| UnstampedTopic { topic, messages })
                .collect(),
        })
    }
}

/// Parses MCAP bytes; `path` names the file in errors.
pub fn parse(path: &Path, bytes: &[u8]) -> Result<Recording, ReadError> {
    streams_of(path, bytes, &TopicChoice::default())?.finish(path)
}

/// Adds the messages of MCAP `bytes` to `streams`, each under the key `key(channel id,
/// topic)` gives its channel.
pub(crate) fn add_messages(
    path: &Path,
    bytes: &[u8],
    streams: &mut RosStreams,
    mut key: impl FnMut(u16, &str) -> u32,
) -> Result<(), ReadError> {
    let messages = mcap::MessageStream::new(bytes)
        .map_err(|e| ReadError::new(path, format!("not MCAP: {e}")))?;
    for (index, message) in messages.enumerate() {
        let message = message.map_err(|e| ReadError::new(path, format!("message {index}: {e}")))?;
        let channel = &message.channel;
        let topic = channel.topic.trim_start_matches('/');
        let in_place = |e: String| {
            ReadError::new(
                path,
                format!("topic {}, message {index}: {e}", channel.topic),
            )
        };
        let Some(schema) = &channel.schema else {
            streams
                .skip(topic, &format!("(no schema, {})", channel.message_encoding))
                .map_err(in_place)?;
            continue;
        };
        let log_time = message.log_time as f64 * 1e-9;
        let (encoding, message_type) = match channel.message_encoding.as_str() {
            "cdr" => (Wire::Cdr, schema.name.clone()),
            "ros1" => (Wire::Ros1, ros1::ros2_name(&schema.name)),
            other => {
                streams
                    .skip(topic, &format!("{} ({other})", schema.name))
                    .map_err(in_place)?;
                continue;
            }
        };
        let data: &Cow<[u8]> = &message.data;
        let key = key(channel.id, topic);
        // A definition in .msg text (not, say, ros2idl).
        let definition = matches!(schema.encoding.as_str(), "ros1msg" | "ros2msg")
            .then_some(schema.data.as_ref());
        streams
            .register(key, topic, &message_type, definition)
            .map_err(in_place)?;
        streams
            .add(
                key,
                topic,
                &message_type,
                encoding,
                channel.metadata.get(KIND_KEY).map(String::as_str),
                data,
                log_time,
            )
            .map_err(in_place)?;
    }
    Ok(())
}
