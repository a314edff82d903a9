//! ROS 2 messages as CDR (little-endian, with the 4-byte encapsulation header), and their
//! `ros2msg` schema texts for MCAP.

use serde::{Deserialize, Serialize};

/// `builtin_interfaces/msg/Time`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds.
    pub nanosec: u32,
}

impl Time {
    /// From seconds (rounded to the nanosecond).
    pub fn from_seconds(t: f64) -> Self {
        let ns = (t * 1e9).round() as i64;
        Self {
            sec: ns.div_euclid(1_000_000_000) as i32,
            nanosec: ns.rem_euclid(1_000_000_000) as u32,
        }
    }
    /// In seconds.
    pub fn seconds(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
    /// In nanoseconds (0 for times before the epoch).
    pub fn nanoseconds(&self) -> u64 {
        (i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)).max(0) as u64
    }
}

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Sample time.
    pub stamp: Time,
    /// Frame name.
    pub frame_id: String,
}

/// `geometry_msgs/msg/PoseStamped`: position and orientation (x y z w). The messages are
/// generic over their header, which is all that ROS 1's layout of them changes
/// ([`super::ros1`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped<H = Header> {
    /// Header.
    pub header: H,
    /// x y z.
    pub position: [f64; 3],
    /// Quaternion x y z w (the ROS order).
    pub orientation: [f64; 4],
}

/// `geometry_msgs/msg/WrenchStamped`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WrenchStamped<H = Header> {
    /// Header.
    pub header: H,
    /// Force (N).
    pub force: [f64; 3],
    /// Torque (N·m).
    pub torque: [f64; 3],
}

/// `sensor_msgs/msg/JointState`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointState<H = Header> {
    /// Header.
    pub header: H,
    /// Joint names.
    pub name: Vec<String>,
    /// Positions.
    pub position: Vec<f64>,
    /// Velocities.
    pub velocity: Vec<f64>,
    /// Efforts.
    pub effort: Vec<f64>,
}

/// `manigraph_msgs/msg/BioTac`: one 10 ms frame of a BioTac.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BioTac<H = Header> {
    /// Header; the stamp is the frame's time, that of its last AC-pressure sample.
    pub header: H,
    /// Electrode impedances (counts).
    pub electrodes: [u16; 19],
    /// DC pressure (counts).
    pub pdc: u16,
    /// AC temperature (counts).
    pub tac: u16,
    /// DC temperature (counts).
    pub tdc: u16,
    /// AC pressure at 2200 Hz, oldest first (counts).
    pub pac: [u16; 22],
}

/// `geometry_msgs/msg/TransformStamped`: where `child_frame_id` is in `header.frame_id`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped<H = Header> {
    /// Header; `frame_id` is the parent frame.
    pub header: H,
    /// The frame the transform places.
    pub child_frame_id: String,
    /// `transform.translation`: x y z (m).
    pub translation: [f64; 3],
    /// `transform.rotation`: x y z w.
    pub rotation: [f64; 4],
}

/// `tf2_msgs/msg/TFMessage`: the transforms of `/tf` and `/tf_static`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TfMessage<H = Header> {
    /// The transforms, each with its own stamp.
    pub transforms: Vec<TransformStamped<H>>,
}

/// A message with a header, which it can trade for another: the one place that lists each
/// message's other fields, so that a ROS 1 message ([`super::ros1`]) becomes its ROS 2
/// counterpart by its header alone.
pub trait Stamped: Sized {
    /// The header it has.
    type Header;
    /// The same message with a header of type `G`.
    type With<G>;
    /// The message with the header `f` makes of this one's.
    fn with_header<G, E>(
        self,
        f: impl FnOnce(Self::Header) -> Result<G, E>,
    ) -> Result<Self::With<G>, E>;
}

/// [`Stamped`] for a message type generic over its header: the fields other than the
/// header moved over as they are.
macro_rules! stamped {
    ($message:ident { $($field:ident),* }) => {
        impl<H> Stamped for $message<H> {
            type Header = H;
            type With<G> = $message<G>;
            fn with_header<G, E>(
                self,
                f: impl FnOnce(H) -> Result<G, E>,
            ) -> Result<$message<G>, E> {
                Ok($message {
                    header: f(self.header)?,
                    $($field: self.$field),*
                })
            }
        }
    };
}

stamped!(PoseStamped {
    position,
    orientation
});
stamped!(WrenchStamped { force, torque });
stamped!(JointState {
    name,
    position,
    velocity,
    effort
});
stamped!(BioTac {
    electrodes,
    pdc,
    tac,
    tdc,
    pac
});
stamped!(TransformStamped {
    child_frame_id,
    translation,
    rotation
});

/// Schema names.
pub const POSE_STAMPED: &str = "geometry_msgs/msg/PoseStamped";
/// Schema name of [`WrenchStamped`].
pub const WRENCH_STAMPED: &str = "geometry_msgs/msg/WrenchStamped";
/// Schema name of [`JointState`].
pub const JOINT_STATE: &str = "sensor_msgs/msg/JointState";
/// Schema name of [`BioTac`].
pub const BIOTAC: &str = "manigraph_msgs/msg/BioTac";
/// `tf2_msgs/msg/TFMessage`.
pub const TF_MESSAGE: &str = "tf2_msgs/msg/TFMessage";

const SEPARATOR: &str =
    "================================================================================\n";

fn header_dependencies() -> String {
    format!(
        "{SEPARATOR}MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n\
         {SEPARATOR}MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
    )
}

/// The `ros2msg` schema text of a message, with its dependencies.
pub fn schema(name: &str) -> Option<String> {
    let body = match name {
        POSE_STAMPED => format!(
            "std_msgs/Header header\ngeometry_msgs/Pose pose\n{}{SEPARATOR}MSG: geometry_msgs/Pose\n\
             Point position\nQuaternion orientation\n{SEPARATOR}MSG: geometry_msgs/Point\n\
             float64 x\nfloat64 y\nfloat64 z\n{SEPARATOR}MSG: geometry_msgs/Quaternion\n\
             float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
            header_dependencies()
        ),
        WRENCH_STAMPED => format!(
            "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n{}{SEPARATOR}MSG: geometry_msgs/Wrench\n\
             Vector3 force\nVector3 torque\n{SEPARATOR}MSG: geometry_msgs/Vector3\n\
             float64 x\nfloat64 y\nfloat64 z\n",
            header_dependencies()
        ),
        JOINT_STATE => format!(
            "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n\
             float64[] effort\n{}",
            header_dependencies()
        ),
        BIOTAC => format!(
            "# One 10 ms BioTac frame; pac[k] was sampled at stamp - (21 - k) / 2200 s.\n\
             std_msgs/Header header\nuint16[19] electrodes\nuint16 pdc\nuint16 tac\nuint16 tdc\n\
             uint16[22] pac\n{}",
            header_dependencies()
        ),
        _ => return None,
    };
    Some(body)
}

/// CDR bytes of a message, with the little-endian encapsulation header.
pub fn encode<T: Serialize>(message: &T) -> Result<Vec<u8>, String> {
    let body =
        cdr_encoding::to_vec::<T, byteorder::LittleEndian>(message).map_err(|e| e.to_string())?;
    let mut out = Vec::with_capacity(body.len() + 4);
    out.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
    out.extend_from_slice(&body);
    Ok(out)
}

/// A message from CDR bytes with their encapsulation header.
pub fn decode<T: for<'de> Deserialize<'de>>(bytes: &[u8]) -> Result<T, String> {
    match bytes {
        [0x00, 0x01, _, _, body @ ..] => {
            cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(body)
                .map(|(m, _)| m)
                .map_err(|e| e.to_string())
        }
        [0x00, 0x00, _, _, body @ ..] => cdr_encoding::from_bytes::<T, byteorder::BigEndian>(body)
            .map(|(m, _)| m)
            .map_err(|e| e.to_string()),
        _ => Err("not CDR: unknown encapsulation header".to_owned()),
    }
}
