//! `biotac_sensors/BioTacHand`, the SynTouch BioTac ROS driver's message: the fixtures
//! (`fixtures/rosbag1/biotac_hand.bag` and `fixtures/rosbag2/biotac_hand/`, written by the
//! `rosbags` library, `scripts/make_ros_fixtures.py`) read back as the frames the script
//! made, and definitions other than the driver's are refused in every container.

mod common;
use common::{biotac_frame, fixtures};

use std::path::{Path, PathBuf};

use manigraph::io::biotac_hand::{BioTacData, BioTacHand, BioTacTime};
use manigraph::io::recording;
use manigraph::io::{ros2, rosbag, rosbag2};
use manigraph::signals::{Recording, Stream, StreamKind};
use rusqlite::Connection;

fn ros1_bag() -> PathBuf {
    fixtures().join("rosbag1/biotac_hand.bag")
}

fn ros2_bag() -> PathBuf {
    fixtures().join("rosbag2/biotac_hand")
}

fn stream<'a>(r: &'a Recording, name: &str) -> &'a Stream {
    r.streams
        .iter()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("no stream {name}"))
}

/// The hand's 200 frames: two BioTacs, at board positions 1 and 3, each with its four
/// streams, frame i stamped at 2.01 + i / 100 s with BioTac p's values those of the script's
/// frame i + 500 (p − 1).
fn assert_hand(r: &Recording) {
    let names: Vec<&str> = r.streams.iter().map(|s| s.name.as_str()).collect();
    let mut expected = Vec::new();
    for p in ["bt1", "bt3"] {
        for part in ["electrodes", "pressure", "temperature", "vibration"] {
            expected.push(format!("biotac_pub/{p}/{part}"));
        }
    }
    assert_eq!(names, expected);
    for position in [1usize, 3] {
        let name = |part: &str| format!("biotac_pub/bt{position}/{part}");
        let (electrodes, pressure, temperature, vibration) = (
            stream(r, &name("electrodes")),
            stream(r, &name("pressure")),
            stream(r, &name("temperature")),
            stream(r, &name("vibration")),
        );
        assert_eq!(electrodes.kind, StreamKind::Electrodes);
        assert_eq!(pressure.kind, StreamKind::Pressure);
        assert_eq!(temperature.kind, StreamKind::Temperature);
        assert_eq!(vibration.kind, StreamKind::Vibration);
        assert_eq!(electrodes.channels.len(), 19);
        assert_eq!(electrodes.times.len(), 200);
        assert_eq!(vibration.times.len(), 200 * 22);
        for i in 0..200 {
            let t = 2.01 + 0.01 * i as f64;
            let (e, pdc, tac, tdc, pac) = biotac_frame(i + 500 * (position - 1));
            assert!((electrodes.times[i] - t).abs() < 1e-9, "frame {i} at {t}");
            assert_eq!(electrodes.row(i), e, "BioTac {position}, frame {i}");
            assert_eq!(pressure.row(i), [pdc]);
            assert_eq!(temperature.row(i), [tac, tdc]);
            assert_eq!(vibration.values[22 * i..22 * (i + 1)], pac);
            // The frame's AC pressure ends at its stamp, 1/2200 s apart.
            assert!((vibration.times[22 * i + 21] - t).abs() < 1e-9);
            assert!((vibration.times[22 * i] - (t - 21.0 / 2200.0)).abs() < 1e-9);
        }
    }
}

#[test]
fn the_drivers_ros1_bag_reads_as_the_frames_it_was_written_from() {
    let r = rosbag::read(&ros1_bag()).expect("reads");
    assert_hand(&r);
    assert_eq!(recording::read(&ros1_bag(), None).expect("reads"), r);
}

#[test]
fn a_ros2_bag_of_the_ported_message_reads_as_the_ros1_bag() {
    let r = rosbag2::read(&ros2_bag()).expect("reads");
    assert_hand(&r);
    assert_eq!(r, rosbag::read(&ros1_bag()).expect("reads"));
    // Its MCAP file alone reads the same.
    let file = ros2_bag().join("biotac_hand.mcap");
    assert_eq!(recording::read(&file, None).expect("reads"), r);
}

/// The fixture bag with every `from` in it (its definition, in the connection records of
/// its chunk and of its index) replaced by `to`, of the same length.
fn patched_bag(dir: &Path, from: &str, to: &str) -> PathBuf {
    assert_eq!(from.len(), to.len());
    let bytes = std::fs::read(ros1_bag()).expect("fixture");
    let mut out = Vec::with_capacity(bytes.len());
    let mut rest = &bytes[..];
    let mut found = 0;
    while let Some(at) = rest.windows(from.len()).position(|w| w == from.as_bytes()) {
        out.extend_from_slice(&rest[..at]);
        out.extend_from_slice(to.as_bytes());
        rest = &rest[at + from.len()..];
        found += 1;
    }
    out.extend_from_slice(rest);
    assert!(found > 0, "{from} is in the fixture");
    let path = dir.join("patched.bag");
    std::fs::write(&path, out).expect("writes");
    path
}

#[test]
fn a_ros1_bag_whose_definition_is_not_the_drivers_is_refused_by_field() {
    let dir = tempfile::tempdir().expect("tempdir");
    let bag = patched_bag(dir.path(), "uint16 pdc_data", "uint16 pdc_volt");
    let err = rosbag::read(&bag).expect_err("refused").to_string();
    assert!(err.contains("patched.bag"), "{err}");
    assert!(err.contains("/biotac_pub"), "{err}");
    assert!(
        err.contains("BioTacData has `uint16 pdc_volt` where the driver has `uint16 pdc_data`"),
        "{err}"
    );
    let bag = patched_bag(
        dir.path(),
        "uint16[19] electrode_data",
        "uint16[24] electrode_data",
    );
    let err = rosbag::read(&bag).expect_err("refused").to_string();
    assert!(
        err.contains(
            "`uint16[24] electrode_data` where the driver has `uint16[19] electrode_data`"
        ),
        "{err}"
    );
}

/// An MCAP file of one BioTacHand message in ROS 1's layout with `schema` as its
/// definition.
fn mcap_with_schema(dir: &Path, schema: &str) -> PathBuf {
    let hand = manigraph::io::biotac_hand::Ros1BioTacHand {
        header: manigraph::io::ros1::Header {
            seq: 0,
            stamp: manigraph::io::ros1::Time { secs: 3, nsecs: 0 },
            frame_id: String::new(),
        },
        hand_id: "h".into(),
        bt_data: vec![biotac(1)],
        bt_time: BioTacTime {
            frame_start_time: manigraph::io::ros1::Time { secs: 2, nsecs: 0 },
            frame_end_time: manigraph::io::ros1::Time { secs: 3, nsecs: 0 },
            tdc_ns_offset: 0,
            tac_ns_offset: 0,
            pdc_ns_offset: 0,
            pac_ns_offset: [0; 22],
            electrode_ns_offset: [0; 19],
        },
    };
    let data = manigraph::io::ros1::encode(&hand).expect("encodes");
    let path = dir.join("hand.mcap");
    let file = std::io::BufWriter::new(std::fs::File::create(&path).expect("creates"));
    let mut writer = mcap::Writer::new(file).expect("writer");
    let schema = writer
        .add_schema("biotac_sensors/BioTacHand", "ros1msg", schema.as_bytes())
        .expect("schema");
    let channel = writer
        .add_channel(schema, "/hand", "ros1", &Default::default())
        .expect("channel");
    writer
        .write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: channel,
                sequence: 0,
                log_time: 3_000_000_000,
                publish_time: 3_000_000_000,
            },
            &data,
        )
        .expect("writes");
    writer.finish().expect("finishes");
    path
}

fn biotac(position: u16) -> BioTacData {
    BioTacData {
        bt_serial: "s".into(),
        bt_position: position,
        tdc_data: 1,
        tac_data: 2,
        pdc_data: 3,
        pac_data: [4; 22],
        electrode_data: [5; 19],
    }
}

/// The driver's definition as the fixture bag carries it.
fn driver_definition() -> String {
    let bytes = std::fs::read(ros1_bag()).expect("fixture");
    let text = String::from_utf8_lossy(&bytes);
    let start = text.find("std_msgs/Header header").expect("definition");
    let end = text[start..]
        .find("uint32[19] electrode_ns_offset\n")
        .expect("its end");
    text[start..start + end + "uint32[19] electrode_ns_offset\n".len()].to_owned()
}

#[test]
fn an_mcap_schema_other_than_the_drivers_is_refused_and_the_drivers_reads() {
    let dir = tempfile::tempdir().expect("tempdir");
    let driver = driver_definition();
    let r = recording::read(&mcap_with_schema(dir.path(), &driver), None).expect("reads");
    assert_eq!(stream(&r, "hand/bt1/pressure").row(0), [3.0]);
    let extra = driver.replace(
        "uint16[19] electrode_data\n",
        "uint16[19] electrode_data\nfloat32 force\n",
    );
    let err = recording::read(&mcap_with_schema(dir.path(), &extra), None)
        .expect_err("refused")
        .to_string();
    assert!(err.contains("hand.mcap"), "{err}");
    assert!(
        err.contains("BioTacData has `float32 force` beyond the driver's fields"),
        "{err}"
    );
    let no_time = driver.replace("MSG: biotac_sensors/BioTacTime", "MSG: other/BioTacTime");
    let err = recording::read(&mcap_with_schema(dir.path(), &no_time), None)
        .expect_err("refused")
        .to_string();
    assert!(
        err.contains("biotac_sensors/BioTacTime is used but not defined"),
        "{err}"
    );
}

/// A sqlite3 storage file of ROS 2 Iron and later (with its message_definitions table) of
/// one BioTacHand frame, with `definition` as the message's definition.
fn db3_with_definition(dir: &Path, definition: &str) -> PathBuf {
    let path = dir.join("hand.db3");
    let _ = std::fs::remove_file(&path);
    let db = Connection::open(&path).expect("creates");
    db.execute_batch(
        "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
           serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL,
           type_description_hash TEXT NOT NULL);
         CREATE TABLE message_definitions(id INTEGER PRIMARY KEY, topic_type TEXT NOT NULL,
           encoding TEXT NOT NULL, encoded_message_definition TEXT NOT NULL,
           type_description_hash TEXT NOT NULL);
         CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,
           timestamp INTEGER NOT NULL, data BLOB NOT NULL);
         INSERT INTO topics VALUES (1, '/hand', 'biotac_sensors/msg/BioTacHand', 'cdr', '', '');",
    )
    .expect("tables");
    db.execute(
        "INSERT INTO message_definitions VALUES (1, 'biotac_sensors/msg/BioTacHand', 'ros2msg', ?1, '')",
        [definition],
    )
    .expect("definition");
    let hand = BioTacHand {
        header: ros2::Header {
            stamp: ros2::Time::from_seconds(3.0),
            frame_id: String::new(),
        },
        hand_id: "h".into(),
        bt_data: vec![biotac(2), biotac(1)],
        bt_time: BioTacTime {
            frame_start_time: ros2::Time::from_seconds(2.99),
            frame_end_time: ros2::Time::from_seconds(3.0),
            tdc_ns_offset: 0,
            tac_ns_offset: 0,
            pdc_ns_offset: 0,
            pac_ns_offset: [0; 22],
            electrode_ns_offset: [0; 19],
        },
    };
    let data = ros2::encode(&hand).expect("encodes");
    db.execute("INSERT INTO messages VALUES (1, 1, 3000000000, ?1)", [data])
        .expect("message");
    path
}

#[test]
fn a_sqlite3_bags_own_definition_is_checked_too() {
    let dir = tempfile::tempdir().expect("tempdir");
    let driver = driver_definition().replace("time frame_", "builtin_interfaces/Time frame_");
    let r = rosbag2::read(&db3_with_definition(dir.path(), &driver)).expect("reads");
    // The BioTacs' streams in the order they first appear, each named by its position.
    let names: Vec<&str> = r.streams.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names[0], "hand/bt2/electrodes");
    assert_eq!(names[4], "hand/bt1/electrodes");
    let forked = driver.replace("uint16 bt_position", "uint32 bt_position");
    let err = rosbag2::read(&db3_with_definition(dir.path(), &forked))
        .expect_err("refused")
        .to_string();
    assert!(err.contains("hand.db3"), "{err}");
    assert!(
        err.contains("`uint32 bt_position` where the driver has `uint16 bt_position`"),
        "{err}"
    );
}
