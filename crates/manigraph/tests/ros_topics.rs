//! Topics of any message type read by the definitions the recordings carry
//! (`io::rosmsg`): the fixtures `fixtures/rosbag2/topics_sqlite3`, `topics_mcap` and
//! `fixtures/rosbag1/topics.bag`, written by the `rosbags` library
//! (`scripts/make_ros_fixtures.py`), read back as the messages the script made, in CDR and
//! in ROS 1's serialisation; and what is refused.

use std::path::{Path, PathBuf};

mod common;

use common::{JOINT_STATE_ROS1, Ros1Channel, fixtures, ros1_header, write_ros1_mcap};
use manigraph::io::recording::{self, Choice};
use manigraph::io::rosmsg::TopicChoice;
use manigraph::io::{ReadError, ros1};
use manigraph::signals::{Recording, Stream, StreamKind};
use rusqlite::Connection;

fn sqlite3_bag() -> PathBuf {
    fixtures().join("rosbag2/topics_sqlite3")
}

fn choice(specs: &[&str]) -> Choice {
    let mut topics = TopicChoice::default();
    for spec in specs {
        topics.add(spec).expect("a topic");
    }
    Choice {
        topics,
        ..Choice::default()
    }
}

fn read(path: &Path, specs: &[&str]) -> Result<Recording, ReadError> {
    recording::read_chosen(path, None, &choice(specs))
}

fn stream<'a>(r: &'a Recording, name: &str) -> &'a Stream {
    r.streams
        .iter()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("no stream {name}"))
}

fn column(s: &Stream, channel: &str) -> Vec<f64> {
    let j = s
        .channels
        .iter()
        .position(|c| c == channel)
        .unwrap_or_else(|| panic!("no channel {channel} in {:?}", s.channels));
    (0..s.times.len()).map(|i| s.row(i)[j]).collect()
}

const ALL: [&str; 4] = ["imu", "/ft=wrench", "odom=pose", "mixed"];

/// The script's `topic_messages`, channel by channel.
fn assert_topics(r: &Recording) {
    let names: Vec<&str> = r.streams.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["imu", "ft", "odom", "mixed"]);
    let bag_time = |k: usize| 5.0 + 0.02 * k as f64;
    let close = |a: &[f64], b: &[f64], what: &str| {
        assert_eq!(a.len(), b.len(), "{what}");
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!((x - y).abs() < 1e-9, "{what}[{i}]: {x} against {y}");
        }
    };
    let ks: Vec<f64> = (0..100).map(f64::from).collect();

    let imu = stream(r, "imu");
    assert_eq!(imu.kind, StreamKind::Other);
    assert_eq!(imu.channels.len(), 4 + 9 + 3 + 9 + 3 + 9);
    assert_eq!(
        imu.channels[..4],
        [
            "orientation.x",
            "orientation.y",
            "orientation.z",
            "orientation.w"
        ]
    );
    assert_eq!(imu.channels[4], "orientation_covariance[0]");
    // Placed at the header's stamps, 2 ms before the bag's times.
    let stamps: Vec<f64> = (0..100).map(|k| bag_time(k) - 0.002).collect();
    close(&imu.times, &stamps, "imu times");
    let angle = |k: &f64| 0.01 * k;
    close(
        &column(imu, "orientation.z"),
        &ks.iter()
            .map(|k| (angle(k) / 2.0).sin())
            .collect::<Vec<_>>(),
        "orientation.z",
    );
    close(
        &column(imu, "orientation_covariance[8]"),
        &[0.08; 100],
        "covariance",
    );
    close(
        &column(imu, "angular_velocity.x"),
        &ks.iter().map(|k| 0.1 * k).collect::<Vec<_>>(),
        "angular_velocity.x",
    );
    close(
        &column(imu, "linear_acceleration.z"),
        &ks.iter().map(|k| 9.81 + 0.001 * k).collect::<Vec<_>>(),
        "linear_acceleration.z",
    );

    // No header: at the bag's times; six float32 as the wrench, in their order.
    let ft = stream(r, "ft");
    assert_eq!(ft.kind, StreamKind::Wrench);
    assert_eq!(ft.channels, ["Fx", "Fy", "Fz", "Mx", "My", "Mz"]);
    close(
        &ft.times,
        &(0..100).map(bag_time).collect::<Vec<_>>(),
        "ft times",
    );
    let f32_of = |v: f64| f64::from(v as f32);
    for k in 0..100 {
        let k64 = k as f64;
        let expected = [0.5 * k64, -1.0, 2.0 + 0.1 * k64, 0.01 * k64, 0.0, -0.02].map(f32_of);
        assert_eq!(ft.row(k), expected, "ft message {k}");
    }

    // The pose of an odometry message: its pose.pose, x y z qw qx qy qz.
    let odom = stream(r, "odom");
    assert_eq!(odom.kind, StreamKind::Pose);
    assert_eq!(odom.channels, ["x", "y", "z", "qw", "qx", "qy", "qz"]);
    for k in 0..100 {
        let a = 0.01 * k as f64;
        let expected = [0.1 * k as f64, 0.0, 0.5, a.cos(), 0.0, 0.0, a.sin()];
        close(odom.row(k), &expected, &format!("odom message {k}"));
    }

    // CDR pads the numbers after a string of varying length differently each message.
    let mixed = stream(r, "mixed");
    assert_eq!(
        mixed.channels,
        [
            "flag",
            "xy[0]",
            "xy[1]",
            "items[0].id",
            "items[0].v",
            "items[1].id",
            "items[1].v",
            "ok",
            "count",
            "t",
            "d"
        ]
    );
    for k in 0..100 {
        let k64 = k as f64;
        let expected = [
            (k % 256) as f64,
            k64,
            -k64 / 2.0,
            -k64,
            k64 + 0.5,
            k64,
            -0.25,
            (k % 2) as f64,
            1e12 + k64,
            k64 + 0.5,
            -0.75,
        ];
        close(mixed.row(k), &expected, &format!("mixed message {k}"));
    }
}

#[test]
fn topics_of_any_type_read_by_their_definitions_in_a_sqlite3_bag() {
    let r = read(&sqlite3_bag(), &ALL).expect("reads");
    assert_topics(&r);
}

#[test]
fn the_mcap_and_ros1_bags_of_the_same_messages_read_the_same() {
    let sqlite3 = read(&sqlite3_bag(), &ALL).expect("reads");
    let mcap = read(&fixtures().join("rosbag2/topics_mcap"), &ALL).expect("reads");
    assert_topics(&mcap);
    let ros1 = read(&fixtures().join("rosbag1/topics.bag"), &ALL).expect("reads");
    assert_topics(&ros1);
    assert_eq!(mcap, sqlite3);
    assert_eq!(ros1, sqlite3);
}

#[test]
fn a_topic_of_a_known_type_chosen_gives_all_its_numbers() {
    // sensor_msgs/JointState, read by its definition: positions, and its empty velocity and
    // effort arrays, which give no channels.
    let bag = fixtures().join("rosbag2/mcap_file_zstd");
    let r = read(&bag, &["gripper/joints"]).expect("reads");
    let joints = stream(&r, "gripper/joints");
    assert_eq!(joints.channels, ["position[0]", "position[1]"]);
    let known = recording::read(&bag, None).expect("reads");
    assert_eq!(joints.values, stream(&known, "gripper/joints").values);
    assert_eq!(joints.times, stream(&known, "gripper/joints").times);
}

#[test]
fn unreadable_choices_are_refused_by_topic() {
    let bag = sqlite3_bag();
    let err = read(&bag, &["joint_states"])
        .expect_err("refused")
        .to_string();
    assert!(
        err.contains("topic /joint_states, chosen to be read, is not in the recording (its topics: /ft, /imu, /mixed, /odom)"),
        "{err}"
    );
    let err = read(&bag, &["imu=pose"]).expect_err("refused").to_string();
    assert!(err.contains("topic /imu"), "{err}");
    assert!(
        err.contains("a pose needs the fields position.x, position.y"),
        "{err}"
    );
    let err = read(&bag, &["imu=wrench"])
        .expect_err("refused")
        .to_string();
    assert!(err.contains("force.x"), "{err}");
    let hiro = fixtures().join("hiro_snap/success/S-02");
    let err = read(&hiro, &["imu"]).expect_err("refused").to_string();
    assert!(
        err.contains("topics, stamps and joint fields are for ROS recordings"),
        "{err}"
    );
}

/// A copy of the sqlite3 bag's database, changed by `sql`.
fn changed_db3(dir: &Path, sql: &str) -> PathBuf {
    let path = dir.join("topics.db3");
    std::fs::copy(sqlite3_bag().join("topics_sqlite3.db3"), &path).expect("copies");
    Connection::open(&path)
        .and_then(|db| db.execute_batch(sql))
        .expect("changes");
    path
}

#[test]
fn a_bag_without_definitions_or_with_cut_messages_is_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    // A bag of ROS 2 before Iron holds no definitions.
    let db3 = changed_db3(dir.path(), "DELETE FROM message_definitions;");
    let err = read(&db3, &["mixed"]).expect_err("refused").to_string();
    assert!(err.contains("topics.db3"), "{err}");
    assert!(
        err.contains("holds no .msg definition of manigraph_test/msg/Mixed"),
        "{err}"
    );
    // Without the choice it reads as before: the topic is skipped.
    assert!(
        recording::read(&db3, None).is_err(),
        "nothing of a known type"
    );
    // A message cut short is refused by the field it ends in.
    let db3 = changed_db3(
        dir.path(),
        "UPDATE messages SET data = substr(data, 1, length(data) - 12) WHERE id = \
         (SELECT MIN(id) FROM messages WHERE topic_id = 4);",
    );
    let err = read(&db3, &["mixed"]).expect_err("refused").to_string();
    assert!(err.contains("topic /mixed"), "{err}");
    assert!(err.contains("field "), "{err}");
    assert!(err.contains("the message ends at byte"), "{err}");
}

/// An MCAP file of two ROS 1 JointState messages of `positions[k]` positions each, its
/// schema of `encoding`.
fn joint_states(dir: &Path, encoding: &str, positions: [usize; 2]) -> PathBuf {
    let path = dir.join("joints.mcap");
    let channel = Ros1Channel {
        topic: "/joints",
        schema: "sensor_msgs/JointState",
        encoding,
        definition: JOINT_STATE_ROS1,
    };
    let messages: Vec<_> = positions
        .into_iter()
        .enumerate()
        .map(|(k, n)| {
            let message = ros1::JointState {
                header: ros1_header(1 + k as u32, 0),
                name: (0..n).map(|j| format!("j{j}")).collect(),
                position: vec![0.5; n],
                velocity: Vec::new(),
                effort: Vec::new(),
            };
            (0, 1_000_000_000 * (1 + k as u64), message)
        })
        .collect();
    write_ros1_mcap(&path, &[channel], &messages);
    path
}

#[test]
fn a_variable_length_array_that_changes_length_is_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = joint_states(dir.path(), "ros1msg", [2, 2]);
    assert_eq!(read(&path, &["joints"]).expect("reads").streams[0].dim(), 2);
    let path = joint_states(dir.path(), "ros1msg", [2, 3]);
    let err = read(&path, &["joints"]).expect_err("refused").to_string();
    assert!(err.contains("message 1"), "{err}");
    assert!(
        err.contains("lengths [3, 3, 0, 0] where the first message's had [2, 2, 0, 0]"),
        "{err}"
    );
}

#[test]
fn a_definition_that_is_not_msg_text_is_none() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = joint_states(dir.path(), "ros2idl", [2, 2]);
    let err = read(&path, &["joints"]).expect_err("refused").to_string();
    assert!(
        err.contains("holds no .msg definition of sensor_msgs/msg/JointState"),
        "{err}"
    );
    // Unchosen, the topic is read as a JointState, as ever.
    assert_eq!(
        recording::read(&path, None).expect("reads").streams[0].dim(),
        2
    );
}
