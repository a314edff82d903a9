//! Topics that several publishers share, as a robot's drivers do: the fixtures
//! `fixtures/rosbag2/shared_topics` (sqlite3, one topic each) and
//! `fixtures/rosbag1/shared_topics.bag` (a connection per topic and publisher), written by
//! the `rosbags` library (`scripts/make_ros_fixtures.py`, `shared_topic_messages`), read
//! back as the script made them; and what is refused (`io::joint_states`).

mod common;

use std::path::{Path, PathBuf};

use common::{
    JOINT_STATE_ROS1, Ros1Channel, WRENCH_STAMPED_ROS1, fixtures, ros1_header, write_ros1_mcap,
};
use manigraph::io::joint_states::JointFields;
use manigraph::io::recording::{self, Choice};
use manigraph::io::rosmsg::TopicChoice;
use manigraph::io::{ReadError, ros1};
use manigraph::signals::{Recording, Stream};

fn bags() -> [PathBuf; 2] {
    [
        fixtures().join("rosbag2/shared_topics"),
        fixtures().join("rosbag1/shared_topics.bag"),
    ]
}

fn read(path: &Path) -> Result<Recording, ReadError> {
    recording::read(path, None)
}

fn stream<'a>(r: &'a Recording, name: &str) -> &'a Stream {
    r.streams
        .iter()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("no stream {name}"))
}

/// The script's `wrench_at`.
fn wrench_at(t: f64) -> [f64; 6] {
    [t.sin(), 0.5 * t, -2.0, 0.0, 0.01 * t, 0.0]
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

#[test]
fn each_publishers_joints_are_a_stream_of_their_own() {
    for bag in bags() {
        let r = read(&bag).unwrap_or_else(|e| panic!("{e}"));
        let names: Vec<&str> = r.streams.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "joint_states/arm_joint_1",
                "joint_states/finger_left",
                "wrench"
            ],
            "{}",
            bag.display()
        );
        // The arm's six joints every 10 ms, in the order of its first message, also where a
        // message names them in reverse; the efforts-only messages add nothing.
        let arm = stream(&r, "joint_states/arm_joint_1");
        let joints: Vec<String> = (1..=6).map(|j| format!("arm_joint_{j}")).collect();
        assert_eq!(arm.channels, joints);
        assert_eq!(arm.times.len(), 200);
        for k in 0..200 {
            assert!(close(arm.times[k], 10.0 + 0.01 * k as f64), "{k}");
            for j in 0..6 {
                let expected = 0.1 * (j + 1) as f64 + 0.001 * k as f64;
                assert!(
                    close(arm.row(k)[j], expected),
                    "arm {k} {j}: {:?}",
                    arm.row(k)
                );
            }
        }
        let gripper = stream(&r, "joint_states/finger_left");
        assert_eq!(gripper.channels, ["finger_left", "finger_right"]);
        assert_eq!(gripper.times.len(), 100);
        for g in 0..100 {
            assert!(close(gripper.times[g], 10.003 + 0.02 * g as f64), "{g}");
            let open = 0.02 + 0.0001 * g as f64;
            assert!(close(gripper.row(g)[0], open) && close(gripper.row(g)[1], -open));
        }
        // One wrench stream across the driver's restart (in the ROS 1 bag two connections).
        let wrench = stream(&r, "wrench");
        assert_eq!(wrench.times.len(), 100);
        for (g, &t) in wrench.times.iter().enumerate() {
            assert!(close(t, 10.001 + 0.02 * g as f64), "{g}");
            let w = wrench_at(t);
            for (value, expected) in wrench.row(g).iter().zip(w) {
                assert!(
                    (value - expected).abs() < 1e-9,
                    "wrench {g}: {:?}",
                    wrench.row(g)
                );
            }
        }
    }
    let [ros2, ros1] = bags().map(|b| read(&b).expect("reads"));
    assert_eq!(ros2, ros1);
}

#[test]
fn a_topic_chosen_reads_every_publishers_messages_into_one_stream() {
    let mut topics = TopicChoice::default();
    topics.add("wrench=wrench").expect("a topic");
    let choice = Choice {
        topics,
        ..Choice::default()
    };
    for bag in bags() {
        let r = recording::read_chosen(&bag, None, &choice).unwrap_or_else(|e| panic!("{e}"));
        let typed = read(&bag).expect("reads");
        assert_eq!(r.streams.iter().filter(|s| s.name == "wrench").count(), 1);
        let chosen = stream(&r, "wrench");
        assert_eq!(chosen.times.len(), 100);
        assert_eq!(chosen.times, stream(&typed, "wrench").times);
        assert_eq!(chosen.values, stream(&typed, "wrench").values);
    }
}

/// An MCAP file of ROS 1 JointState messages (stamp in s, names, positions) on
/// `/joint_states`, one channel.
fn joint_states(dir: &Path, messages: &[(u32, &[&str], &[f64])]) -> PathBuf {
    let path = dir.join("joints.mcap");
    let channel = Ros1Channel {
        topic: "/joint_states",
        schema: "sensor_msgs/JointState",
        encoding: "ros1msg",
        definition: JOINT_STATE_ROS1,
    };
    let messages: Vec<_> = messages
        .iter()
        .map(|&(secs, names, positions)| {
            let message = ros1::JointState {
                header: ros1_header(secs, 0),
                name: names.iter().map(|n| n.to_string()).collect(),
                position: positions.to_vec(),
                velocity: Vec::new(),
                effort: Vec::new(),
            };
            (0, 1_000_000_000 * u64::from(secs), message)
        })
        .collect();
    write_ros1_mcap(&path, &[channel], &messages);
    path
}

#[test]
fn joints_in_two_sets_are_refused_by_name() {
    let dir = tempfile::tempdir().expect("tempdir");
    let read_joints = |messages: &[(u32, &[&str], &[f64])]| {
        read(&joint_states(dir.path(), messages)).map_err(|e| e.to_string())
    };
    // As read before: one set, one stream named by the topic.
    let r = read_joints(&[(1, &["a", "b"], &[1.0, 2.0]), (2, &["b", "a"], &[3.0, 4.0])])
        .expect("reads");
    assert_eq!(r.streams.len(), 1);
    assert_eq!(r.streams[0].name, "joint_states");
    assert_eq!(r.streams[0].values, [1.0, 2.0, 4.0, 3.0]);

    let err = read_joints(&[(1, &["a", "b"], &[1.0, 2.0]), (2, &["b", "c"], &[3.0, 4.0])])
        .expect_err("refused");
    assert!(err.contains("topic /joint_states, message 1"), "{err}");
    assert!(
        err.contains("joint `b` is published in two sets of joints, [a, b] and [b, c]"),
        "{err}"
    );
    let err =
        read_joints(&[(1, &["a", "b"], &[1.0, 2.0]), (2, &["a"], &[3.0])]).expect_err("refused");
    assert!(err.contains("joint `a` is published in two sets"), "{err}");
    let err = read_joints(&[(1, &["a", "a"], &[1.0, 2.0])]).expect_err("refused");
    assert!(err.contains("joint `a` is named twice (name[1])"), "{err}");
    let err = read_joints(&[(1, &["a", "b"], &[1.0])]).expect_err("refused");
    assert!(err.contains("1 positions for 2 joint names"), "{err}");
}

/// An MCAP file of ROS 1 WrenchStamped messages on `/wrench`, the first from a channel of
/// the message's definition, the second from one of `second_definition`.
fn two_wrench_channels(dir: &Path, second_definition: &str) -> PathBuf {
    let path = dir.join("wrench.mcap");
    let channels = [WRENCH_STAMPED_ROS1, second_definition].map(|definition| Ros1Channel {
        topic: "/wrench",
        schema: "geometry_msgs/WrenchStamped",
        encoding: "ros1msg",
        definition,
    });
    let messages: Vec<_> = (0..2)
        .map(|k| {
            let message = ros1::WrenchStamped {
                header: ros1_header(1 + k as u32, 0),
                force: [1.0, 2.0, 3.0],
                torque: [4.0, 5.0, 6.0],
            };
            (k, 1_000_000_000 * (1 + k as u64), message)
        })
        .collect();
    write_ros1_mcap(&path, &channels, &messages);
    path
}

#[test]
fn a_chosen_topic_whose_channels_define_it_differently_is_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut topics = TopicChoice::default();
    topics.add("wrench=wrench").expect("a topic");
    let choice = Choice {
        topics,
        ..Choice::default()
    };
    // The same definition, spelt with a comment: one stream of both channels' messages.
    let commented = WRENCH_STAMPED_ROS1.replace("Vector3 torque", "Vector3 torque  # N m");
    let path = two_wrench_channels(dir.path(), &commented);
    let r = recording::read_chosen(&path, None, &choice).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.streams.len(), 1);
    assert_eq!(r.streams[0].times, [1.0, 2.0]);
    assert_eq!(r.streams[0].row(1), [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    // Another layout under the same name.
    let float32 = WRENCH_STAMPED_ROS1.replace("float64", "float32");
    let path = two_wrench_channels(dir.path(), &float32);
    let err = recording::read_chosen(&path, None, &choice)
        .expect_err("refused")
        .to_string();
    assert!(
        err.contains("topic /wrench, message 1: the topic's channels (a ROS 1 bag's connections) carry different definitions of geometry_msgs/msg/WrenchStamped"),
        "{err}"
    );
}

#[test]
fn velocities_and_efforts_are_streams_of_their_own_where_chosen() {
    let choice = |fields: &str| Choice {
        topics: TopicChoice {
            joint_fields: JointFields::parse(fields).expect("fields"),
            ..TopicChoice::default()
        },
        ..Choice::default()
    };
    for bag in bags() {
        let r = recording::read_chosen(&bag, None, &choice("position,effort"))
            .unwrap_or_else(|e| panic!("{e}"));
        let names: Vec<&str> = r.streams.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "joint_states/arm_joint_1",
                "joint_states/arm_joint_1/effort",
                "joint_states/finger_left",
                "wrench"
            ]
        );
        // The estimator's efforts of the arm's joints, at its own times; the positions as
        // without them.
        let effort = stream(&r, "joint_states/arm_joint_1/effort");
        assert_eq!(
            effort.channels,
            stream(&r, "joint_states/arm_joint_1").channels
        );
        assert_eq!(effort.times.len(), 200);
        for k in 0..200 {
            assert!(close(effort.times[k], 10.005 + 0.01 * k as f64), "{k}");
            assert_eq!(effort.row(k), [0.0, -1.0, -2.0, -3.0, -4.0, -5.0]);
        }
        let plain = read(&bag).expect("reads");
        assert_eq!(
            stream(&r, "joint_states/arm_joint_1"),
            stream(&plain, "joint_states/arm_joint_1")
        );
        // No message carries velocities.
        let r = recording::read_chosen(&bag, None, &choice("velocity")).expect("reads");
        assert_eq!(r.streams.len(), 3);
    }
}
