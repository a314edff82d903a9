//! The times ROS messages are read at (`io::rosmsg::Stamps`): their header stamps, the
//! log times where a stamp is unset, or the log times throughout. The fixtures
//! `fixtures/rosbag2/unstamped` and `fixtures/rosbag1/unstamped.bag`, written by the
//! `rosbags` library (`scripts/make_ros_fixtures.py`, `unstamped_messages`), and an MCAP file
//! made here of a driver that repeats its stamps.

mod common;

use std::path::{Path, PathBuf};

use common::{Ros1Channel, WRENCH_STAMPED_ROS1, fixtures, ros1_header, write_ros1_mcap};
use manigraph::io::recording::{self, Choice};
use manigraph::io::ros1;
use manigraph::io::rosmsg::{Stamps, TopicChoice};
use manigraph::signals::{Recording, Stream};

fn bags() -> [PathBuf; 2] {
    [
        fixtures().join("rosbag2/unstamped"),
        fixtures().join("rosbag1/unstamped.bag"),
    ]
}

fn choice(stamps: Stamps, specs: &[&str]) -> Choice {
    let mut topics = TopicChoice {
        stamps,
        ..TopicChoice::default()
    };
    for spec in specs {
        topics.add(spec).expect("a topic");
    }
    Choice {
        topics,
        ..Choice::default()
    }
}

fn stream<'a>(r: &'a Recording, name: &str) -> &'a Stream {
    r.streams
        .iter()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("no stream {name}"))
}

/// The bag's time of message k of each topic (s).
fn bag_time(k: usize) -> f64 {
    3.0 + 0.02 * k as f64
}

fn assert_times(times: &[f64], expected: impl Fn(usize) -> f64, what: &str) {
    assert_eq!(times.len(), 100, "{what}");
    for (k, &t) in times.iter().enumerate() {
        assert!((t - expected(k)).abs() < 1e-9, "{what} {k}: {t}");
    }
}

#[test]
fn an_unset_stamp_is_read_at_the_log_time_and_a_set_one_at_itself() {
    let mut read = Vec::new();
    for bag in bags() {
        let contents = recording::inspect(&bag, None, &choice(Stamps::Header, &[]))
            .unwrap_or_else(|e| panic!("{e}"));
        let r = &contents.recording;
        assert_times(&stream(r, "tool_pose").times, bag_time, "tool_pose");
        let pose = stream(r, "tool_pose");
        for k in 0..100 {
            assert!((pose.row(k)[1] - 0.01 * k as f64).abs() < 1e-12, "pose {k}");
        }
        // The wrench at its stamps, 2 ms before the bag's times.
        let wrench = stream(r, "wrench");
        assert_times(&wrench.times, |k| bag_time(k) - 0.002, "wrench");
        for (k, &t) in wrench.times.iter().enumerate() {
            assert!((wrench.row(k)[0] - t.sin()).abs() < 1e-9, "wrench {k}");
        }
        assert_eq!(contents.unstamped.len(), 1);
        assert_eq!(contents.unstamped[0].topic, "tool_pose");
        assert_eq!(contents.unstamped[0].messages, 100);
        // Read by its definition, the same.
        let chosen =
            recording::read_chosen(&bag, None, &choice(Stamps::Header, &["tool_pose=pose"]))
                .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(stream(&chosen, "tool_pose").times, pose.times);
        read.push(contents.recording);
    }
    assert_eq!(read[0], read[1]);
}

#[test]
fn log_stamps_read_every_message_at_its_log_time() {
    for bag in bags() {
        for specs in [&[][..], &["wrench=wrench", "tool_pose=pose"][..]] {
            let contents = recording::inspect(&bag, None, &choice(Stamps::Log, specs))
                .unwrap_or_else(|e| panic!("{e}"));
            let r = &contents.recording;
            assert_times(&stream(r, "tool_pose").times, bag_time, "tool_pose");
            assert_times(&stream(r, "wrench").times, bag_time, "wrench");
            assert!(contents.unstamped.is_empty());
        }
    }
    // Not for a recording that has no log times.
    let err = recording::read_chosen(
        &fixtures().join("hiro_snap/success/S-02"),
        None,
        &choice(Stamps::Log, &[]),
    )
    .expect_err("refused")
    .to_string();
    assert!(
        err.contains("topics, stamps and joint fields are for ROS recordings"),
        "{err}"
    );
}

/// An MCAP file of ROS 1 WrenchStamped messages on `/wrench` logged every 10 ms from 1 s,
/// stamped in pairs, as a driver that stamps two readings at once.
fn repeated_stamps(dir: &Path) -> PathBuf {
    let path = dir.join("wrench.mcap");
    let channel = Ros1Channel {
        topic: "/wrench",
        schema: "geometry_msgs/WrenchStamped",
        encoding: "ros1msg",
        definition: WRENCH_STAMPED_ROS1,
    };
    let messages: Vec<_> = (0..6u32)
        .map(|k| {
            let message = ros1::WrenchStamped {
                header: ros1_header(1, 20_000_000 * (k / 2)),
                force: [f64::from(k), 0.0, 0.0],
                torque: [0.0; 3],
            };
            (0, 1_000_000_000 + 10_000_000 * u64::from(k), message)
        })
        .collect();
    write_ros1_mcap(&path, &[channel], &messages);
    path
}

#[test]
fn repeated_stamps_are_refused_with_the_way_round_them() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = repeated_stamps(dir.path());
    let err = recording::read(&path, None)
        .expect_err("refused")
        .to_string();
    assert!(
        err.contains("stream wrench: its time at row 1 (1.000000000 s) is not after the one before (1.000000000 s)"),
        "{err}"
    );
    assert!(err.contains("`--stamps log`"), "{err}");
    let r = recording::read_chosen(&path, None, &choice(Stamps::Log, &[]))
        .unwrap_or_else(|e| panic!("{e}"));
    let wrench = stream(&r, "wrench");
    let expected: Vec<f64> = (0..6).map(|k| 1.0 + 0.01 * f64::from(k)).collect();
    for (t, e) in wrench.times.iter().zip(&expected) {
        assert!((t - e).abs() < 1e-9, "{:?}", wrench.times);
    }
    assert_eq!(wrench.times.len(), 6);
}
