//! ROS 1 bag files (format 2.0; chunks uncompressed, bz2 or lz4), read with the `rosbag`
//! crate: the messages of [`super::mcap`]'s table on their ROS 1 types
//! (`geometry_msgs/PoseStamped`, `geometry_msgs/WrenchStamped`, `sensor_msgs/JointState`,
//! `manigraph_msgs/BioTac`, the BioTac driver's `biotac_sensors/BioTacHand`, and `/tf` for
//! the frames a [`TfChoice`] names), one stream per topic as from an MCAP file (its
//! connections, one per publisher, read together), each message at the time the
//! [`TopicChoice`]'s stamps give (its header's, or an unset one's log time). Other topics are skipped, unless a [`TopicChoice`] names them (read
//! by their connections' message definitions, [`super::rosmsg`]); a bag with none of these
//! is an error. A connection's message definition is checked where a type's layout has
//! variants ([`super::biotac_hand::check_definition`]).

use std::collections::BTreeMap;
use std::path::Path;

use rosbag::{ChunkRecord, MessageRecord, RosBag};

use super::ReadError;
use super::mcap::RosStreams;
use super::ros1;
use super::rosmsg::TopicChoice;
use super::rosmsg::Wire;
use super::tf::TfChoice;
use crate::signals::Recording;

/// Reads the streams of the bag at `path`.
pub fn read(path: &Path) -> Result<Recording, ReadError> {
    read_with(path, &TfChoice::default())
}

/// Reads the streams of the bag at `path`, and the pose streams of the `/tf` frames `tf`
/// names.
pub fn read_with(path: &Path, tf: &TfChoice) -> Result<Recording, ReadError> {
    read_streams(path, &TopicChoice::default())?.finish_with(path, tf)
}

/// The messages of `path`, before the streams are put together ([`RosStreams`]), the
/// topics `topics` names read by their definitions.
pub(crate) fn read_streams(path: &Path, topics: &TopicChoice) -> Result<RosStreams, ReadError> {
    let bag =
        RosBag::new(path).map_err(|e| ReadError::new(path, format!("not a ROS 1 bag: {e}")))?;
    // Connection id → topic and ROS 2 message type.
    let mut connections: BTreeMap<u32, (String, String)> = BTreeMap::new();
    let mut streams = RosStreams::new(topics);
    let mut index = 0usize;
    for record in bag.chunk_records() {
        let record = record.map_err(|e| ReadError::new(path, format!("chunk: {e}")))?;
        let ChunkRecord::Chunk(chunk) = record else {
            continue;
        };
        for message in chunk.messages() {
            match message.map_err(|e| ReadError::new(path, format!("message {index}: {e}")))? {
                MessageRecord::Connection(c) => {
                    let message_type = ros1::ros2_name(c.tp);
                    let topic = c.topic.trim_start_matches('/');
                    let definition = c.message_definition.as_bytes();
                    streams
                        .register(c.id, topic, &message_type, Some(definition))
                        .map_err(|e| {
                            ReadError::new(path, format!("connection of topic {}: {e}", c.topic))
                        })?;
                    connections.insert(c.id, (c.topic.to_owned(), message_type));
                }
                MessageRecord::MessageData(m) => {
                    let Some((topic, message_type)) = connections.get(&m.conn_id) else {
                        return Err(ReadError::new(
                            path,
                            format!(
                                "message {index}: connection {} has no connection record before it",
                                m.conn_id
                            ),
                        ));
                    };
                    streams
                        .add(
                            m.conn_id,
                            topic.trim_start_matches('/'),
                            message_type,
                            Wire::Ros1,
                            None,
                            m.data,
                            m.time as f64 * 1e-9,
                        )
                        .map_err(|e| {
                            ReadError::new(path, format!("topic {topic}, message {index}: {e}"))
                        })?;
                    index += 1;
                }
            }
        }
    }
    Ok(streams)
}
