//! What several test files share: the fixtures' folder, and the made-up BioTac frames the
//! fixture script (`scripts/make_ros_fixtures.py`) writes into the ROS bags.

use std::path::{Path, PathBuf};

/// The repository's `fixtures/` folder.
pub(crate) fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// The script's `biotac_frame`: electrodes, pdc, tac, tdc and the 22 pac samples of frame i.
#[allow(dead_code)] // Not every test file that shares the module uses it.
pub(crate) fn biotac_frame(i: usize) -> ([f64; 19], f64, f64, f64, [f64; 22]) {
    let electrodes = std::array::from_fn(|j| (3000 + 17 * j + (i * (j + 1)) % 23) as f64);
    let pac = std::array::from_fn(|k| (2048 + ((i * 22 + k) * 37) % 101) as f64 - 50.0);
    (
        electrodes,
        (1800 + 3 * i) as f64,
        (2100 + i % 11) as f64,
        (2500 - i) as f64,
        pac,
    )
}

/// `sensor_msgs/JointState` as a ROS 1 connection defines it.
#[allow(dead_code)]
pub(crate) const JOINT_STATE_ROS1: &str = "Header header\nstring[] name\nfloat64[] position\n\
    float64[] velocity\nfloat64[] effort\n===\nMSG: std_msgs/Header\nuint32 seq\ntime stamp\n\
    string frame_id\n";

/// `geometry_msgs/WrenchStamped` as a ROS 1 connection defines it.
#[allow(dead_code)]
pub(crate) const WRENCH_STAMPED_ROS1: &str = "Header header\nWrench wrench\n===\n\
    MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n===\n\
    MSG: geometry_msgs/Wrench\nVector3 force\nVector3 torque\n===\n\
    MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";

/// One channel of [`write_ros1_mcap`]: its topic, its schema's name, encoding and text.
#[allow(dead_code)]
pub(crate) struct Ros1Channel<'a> {
    pub(crate) topic: &'a str,
    pub(crate) schema: &'a str,
    pub(crate) encoding: &'a str,
    pub(crate) definition: &'a str,
}

/// Writes an MCAP file at `path` of ROS 1 serialised `messages`, each (its channel's index
/// in `channels`, log time in ns, the message), in order.
#[allow(dead_code)]
pub(crate) fn write_ros1_mcap<T: serde::Serialize>(
    path: &Path,
    channels: &[Ros1Channel<'_>],
    messages: &[(usize, u64, T)],
) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).expect("creates"));
    let mut writer = mcap::Writer::new(file).expect("writer");
    let ids: Vec<u16> = channels
        .iter()
        .map(|c| {
            let schema = writer
                .add_schema(c.schema, c.encoding, c.definition.as_bytes())
                .expect("schema");
            writer
                .add_channel(schema, c.topic, "ros1", &Default::default())
                .expect("channel")
        })
        .collect();
    for (k, (channel, log_time, message)) in messages.iter().enumerate() {
        let header = mcap::records::MessageHeader {
            channel_id: ids[*channel],
            sequence: k as u32,
            log_time: *log_time,
            publish_time: 0,
        };
        let data = manigraph::io::ros1::encode(message).expect("encodes");
        writer
            .write_to_known_channel(&header, &data)
            .expect("writes");
    }
    writer.finish().expect("finishes");
}

/// A ROS 1 header stamped at `secs` s and `nsecs` ns.
#[allow(dead_code)]
pub(crate) fn ros1_header(secs: u32, nsecs: u32) -> manigraph::io::ros1::Header {
    manigraph::io::ros1::Header {
        seq: 0,
        stamp: manigraph::io::ros1::Time { secs, nsecs },
        frame_id: String::new(),
    }
}
