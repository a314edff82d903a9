//! ROS 1 messages as ROS 1 serialises them (little-endian, packed, strings and variable
//! arrays prefixed by their length), as MCAP files converted from ROS 1 bags hold them
//! (`mcap convert in.bag out.mcap`: message encoding `ros1`), read into the same messages
//! as their ROS 2 counterparts ([`super::ros2`]).
//!
//! The serialisation is `roslibrust_serde_rosmsg`'s; the messages are the ROS 2 ones with
//! the ROS 1 header, which carries a sequence number and a time of unsigned seconds.

use serde::{Deserialize, Serialize};

use super::ros2;

/// `time`: seconds and nanoseconds, unsigned.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub secs: u32,
    /// Nanoseconds.
    pub nsecs: u32,
}

/// `std_msgs/Header`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Sequence number.
    pub seq: u32,
    /// Sample time.
    pub stamp: Time,
    /// Frame name.
    pub frame_id: String,
}

/// `geometry_msgs/PoseStamped`.
pub type PoseStamped = ros2::PoseStamped<Header>;

/// `geometry_msgs/WrenchStamped`.
pub type WrenchStamped = ros2::WrenchStamped<Header>;

/// `sensor_msgs/JointState`.
pub type JointState = ros2::JointState<Header>;

/// `manigraph_msgs/BioTac`: one 10 ms frame of a BioTac, as [`ros2::BioTac`].
pub type BioTac = ros2::BioTac<Header>;

/// `tf2_msgs/TFMessage` (and `tf/tfMessage`, laid out alike).
pub type TfMessage = ros2::TfMessage<Header>;

/// The ROS 2 transforms of a ROS 1 `TFMessage`, each under a ROS 2 header.
pub fn tf_to_ros2(message: TfMessage) -> Result<ros2::TfMessage, String> {
    Ok(ros2::TfMessage {
        transforms: message
            .transforms
            .into_iter()
            .map(to_ros2)
            .collect::<Result<_, _>>()?,
    })
}

impl TryFrom<Header> for ros2::Header {
    type Error = String;
    /// A ROS 1 time is unsigned seconds since the epoch; ROS 2's are signed, which reach
    /// 2038: a later stamp is refused rather than wrapped.
    fn try_from(h: Header) -> Result<Self, String> {
        let sec = i32::try_from(h.stamp.secs)
            .map_err(|_| format!("stamp {} s is beyond a ROS 2 time", h.stamp.secs))?;
        Ok(ros2::Header {
            stamp: ros2::Time {
                sec,
                nanosec: h.stamp.nsecs,
            },
            frame_id: h.frame_id,
        })
    }
}

/// The ROS 2 message of a ROS 1 one: the same fields under a ROS 2 header (refused for a
/// stamp a ROS 2 time cannot hold).
pub fn to_ros2<M: ros2::Stamped<Header = Header>>(
    message: M,
) -> Result<M::With<ros2::Header>, String> {
    message.with_header(ros2::Header::try_from)
}

/// The ROS 2 name of a ROS 1 message type: `geometry_msgs/PoseStamped` →
/// `geometry_msgs/msg/PoseStamped`.
///
/// ```
/// assert_eq!(manigraph::io::ros1::ros2_name("sensor_msgs/JointState"), "sensor_msgs/msg/JointState");
/// ```
pub fn ros2_name(name: &str) -> String {
    match name.split_once('/') {
        Some((package, message)) if !message.contains('/') => format!("{package}/msg/{message}"),
        _ => name.to_owned(),
    }
}

/// A message from its ROS 1 serialisation (without the length prefix the wire adds), all
/// of the bytes.
pub fn decode<T: for<'de> Deserialize<'de>>(bytes: &[u8]) -> Result<T, String> {
    let length = u32::try_from(bytes.len()).map_err(|_| "message longer than 4 GiB".to_owned())?;
    let mut framed = Vec::with_capacity(bytes.len() + 4);
    framed.extend_from_slice(&length.to_le_bytes());
    framed.extend_from_slice(bytes);
    roslibrust_serde_rosmsg::from_slice(&framed).map_err(|e| format!("not ROS 1 serialised: {e}"))
}

/// The ROS 1 serialisation of a message (without the wire's length prefix).
pub fn encode<T: Serialize>(message: &T) -> Result<Vec<u8>, String> {
    let framed = roslibrust_serde_rosmsg::to_vec(message).map_err(|e| e.to_string())?;
    Ok(framed.get(4..).unwrap_or_default().to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `geometry_msgs/PoseStamped` laid out by hand as ROS 1 serialises it.
    fn pose_bytes() -> Vec<u8> {
        let mut b = Vec::new();
        b.extend_from_slice(&7u32.to_le_bytes()); // seq
        b.extend_from_slice(&12u32.to_le_bytes()); // stamp.secs
        b.extend_from_slice(&500_000_000u32.to_le_bytes()); // stamp.nsecs
        b.extend_from_slice(&5u32.to_le_bytes()); // frame_id: length, then bytes
        b.extend_from_slice(b"world");
        for v in [0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 1.0f64] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b
    }

    #[test]
    fn a_pose_reads_field_by_field_from_its_ros1_bytes() {
        let m: PoseStamped = decode(&pose_bytes()).expect("decodes");
        assert_eq!(m.header.seq, 7);
        assert_eq!(m.header.frame_id, "world");
        assert_eq!(m.position, [0.1, 0.2, 0.3]);
        assert_eq!(m.orientation, [0.0, 0.0, 0.0, 1.0]);
        let m: ros2::PoseStamped = to_ros2(m).expect("a time ROS 2 holds");
        assert!((m.header.stamp.seconds() - 12.5).abs() < 1e-12);
        assert_eq!(
            encode(&decode::<PoseStamped>(&pose_bytes()).expect("decodes")),
            Ok(pose_bytes())
        );
    }

    #[test]
    fn a_tf_message_reads_transform_by_transform_from_its_ros1_bytes() {
        // A tf2_msgs/TFMessage of two transforms, laid out by hand.
        let mut b = Vec::new();
        b.extend_from_slice(&2u32.to_le_bytes()); // transforms: length
        for (child, x) in [("link", 0.5f64), ("tool", -0.25)] {
            b.extend_from_slice(&3u32.to_le_bytes()); // seq
            b.extend_from_slice(&4u32.to_le_bytes()); // stamp.secs
            b.extend_from_slice(&250_000_000u32.to_le_bytes()); // stamp.nsecs
            b.extend_from_slice(&5u32.to_le_bytes());
            b.extend_from_slice(b"/base");
            b.extend_from_slice(&(child.len() as u32).to_le_bytes());
            b.extend_from_slice(child.as_bytes());
            for v in [x, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0] {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        let m = tf_to_ros2(decode::<TfMessage>(&b).expect("decodes")).expect("converts");
        assert_eq!(m.transforms.len(), 2);
        let t = &m.transforms[1];
        assert_eq!(
            (t.header.frame_id.as_str(), t.child_frame_id.as_str()),
            ("/base", "tool")
        );
        assert!((t.header.stamp.seconds() - 4.25).abs() < 1e-12);
        assert_eq!(t.translation, [-0.25, 0.0, 1.0]);
        assert_eq!(t.rotation, [0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn a_cut_message_is_refused() {
        let b = pose_bytes();
        assert!(decode::<PoseStamped>(&b[..b.len() - 3]).is_err());
        assert!(decode::<PoseStamped>(&[]).is_err());
        let mut longer = b.clone();
        longer.extend_from_slice(&[0, 0]);
        assert!(
            decode::<PoseStamped>(&longer).is_err(),
            "two bytes beyond the message"
        );
    }

    #[test]
    fn a_stamp_beyond_2038_is_refused_not_wrapped() {
        let mut m: PoseStamped = decode(&pose_bytes()).expect("decodes");
        m.header.stamp.secs = u32::MAX;
        let err = to_ros2(m).expect_err("refused");
        assert!(err.contains("4294967295 s"), "{err}");
    }
}
