//! `/tf` frames as pose streams: the fixture `fixtures/rosbag2/tf` (written by the `rosbags`
//! library, `scripts/make_ros_fixtures.py`) holds a chain base → link1 → link2 → tool
//! whose two moving transforms are stamped apart; the tool's pose read from it is checked
//! against the motions the script gave them.

use std::path::{Path, PathBuf};

use manigraph::io::recording::{self, Choice};
use manigraph::io::tf::{TfChoice, TfTree};
use manigraph::io::{rosbag, rosbag2};
use manigraph::signals::{Recording, StreamKind};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rusqlite::Connection;

fn bag() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/rosbag2/tf")
}

fn chosen(tool: Option<&str>, object: Option<&str>, base: Option<&str>) -> TfChoice {
    TfChoice {
        tool: tool.map(str::to_owned),
        object: object.map(str::to_owned),
        base: base.map(str::to_owned),
        robot: None,
    }
}

/// The tool in `base` at `t` as the script moves the links: base → link1 turns about z at
/// 0.5 rad/s and rises from 0.2 m at 5 cm/s, link1 → link2 slides along x from 0.3 m at
/// 0.1 m/s, link2 → tool is 0.1 m along z turned 90° about x.
fn tool_in_base(t: f64) -> Isometry3<f64> {
    let tau = t - 1.0;
    let link1 = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.2 + 0.05 * tau),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.5 * tau),
    );
    let link2 = Isometry3::translation(0.3 + 0.1 * tau, 0.0, 0.0);
    let tool = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.1),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
    );
    link1 * link2 * tool
}

fn assert_poses(r: &Recording, name: &str, expected: impl Fn(f64) -> Isometry3<f64>) {
    let s = r
        .streams
        .iter()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("no stream {name}"));
    assert_eq!(s.channels, ["x", "y", "z", "qw", "qx", "qy", "qz"]);
    // The union of both moving transforms' stamps within the span both cover, 1.005 s to
    // 2.995 s: link2's 200, and base → link1's 99 between them.
    assert_eq!(s.times.len(), 299);
    assert!((s.times[0] - 1.005).abs() < 1e-9 && (s.times[298] - 2.995).abs() < 1e-9);
    for (i, &t) in s.times.iter().enumerate() {
        let want = expected(t);
        let r = s.row(i);
        let p = want.translation.vector;
        let got = Vector3::new(r[0], r[1], r[2]);
        assert!(
            (got - p).norm() < 1e-9,
            "{name} at {t}: {got:?} against {p:?}"
        );
        let q = want.rotation.into_inner();
        let dot = r[3] * q.w + r[4] * q.i + r[5] * q.j + r[6] * q.k;
        assert!(
            (dot.abs() - 1.0).abs() < 1e-9,
            "{name} at {t}: rotation {r:?} against {q:?}"
        );
    }
}

#[test]
fn the_tools_frame_is_its_pose_through_moving_and_static_transforms() {
    let r = rosbag2::read_with(&bag(), &chosen(Some("tool"), None, None)).expect("reads");
    let names: Vec<&str> = r.streams.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["wrench", "tf/tool"]);
    assert_eq!(
        r.stream(StreamKind::Pose).map(|s| s.name.as_str()),
        Some("tf/tool")
    );
    // Base defaults to the root of the tool's tree, `base`.
    assert_poses(&r, "tf/tool", tool_in_base);
    // In the camera's frame, a branch of its own off the base; the object's frame too.
    let camera = Isometry3::from_parts(
        Translation3::new(1.0, 0.0, 0.5),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
    );
    let choice = chosen(Some("tool"), Some("/link2"), Some("camera"));
    let r = rosbag2::read_with(&bag(), &choice).expect("reads");
    assert_poses(&r, "tf/tool", |t| camera.inverse() * tool_in_base(t));
    let link2_in_camera = |t: f64| {
        let tool = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 0.1),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
        );
        camera.inverse() * tool_in_base(t) * tool.inverse()
    };
    assert_poses(&r, "tf/link2", link2_in_camera);
    assert_eq!(
        r.stream(StreamKind::ObjectPose).map(|s| s.name.as_str()),
        Some("tf/link2")
    );
    // Without a frame chosen, the transforms are no stream.
    let plain = rosbag2::read(&bag()).expect("reads");
    assert_eq!(plain.streams.len(), 1);
}

#[test]
fn a_chosen_frame_is_the_recordings_pose_before_a_pose_topic() {
    // The tf bag with the HIRO trial E-06's /pose topic added to it, by SQLite here.
    let dir = tempfile::tempdir().expect("tempdir");
    let file = dir.path().join("both.db3");
    std::fs::copy(bag().join("tf.db3"), &file).expect("copies");
    let db = Connection::open(&file).expect("opens");
    let hiro = bag().join("../sqlite3/sqlite3.db3");
    db.execute(
        "ATTACH DATABASE ?1 AS hiro",
        [hiro.to_str().expect("utf-8")],
    )
    .expect("attaches");
    db.execute_batch(
        "INSERT INTO topics (id, name, type, serialization_format, offered_qos_profiles,
                             type_description_hash)
             SELECT 100, name, type, serialization_format, '', '' FROM hiro.topics
             WHERE name = '/pose';
         INSERT INTO messages (topic_id, timestamp, data)
             SELECT 100, m.timestamp, m.data FROM hiro.messages m
             JOIN hiro.topics t ON t.id = m.topic_id WHERE t.name = '/pose';",
    )
    .expect("adds the pose topic");
    let names =
        |r: &Recording| -> Vec<String> { r.streams.iter().map(|s| s.name.clone()).collect() };
    let plain = rosbag2::read(&file).expect("reads");
    assert_eq!(names(&plain), ["wrench", "pose"]);
    let r = rosbag2::read_with(&file, &chosen(Some("tool"), None, None)).expect("reads");
    assert_eq!(names(&r), ["wrench", "tf/tool", "pose"]);
    assert_eq!(
        r.stream(StreamKind::Pose).map(|s| s.name.as_str()),
        Some("tf/tool")
    );
}

#[test]
fn inspecting_a_bag_lists_its_transforms_and_the_topics_it_skips() {
    // The tf bag without its wrench, and with a topic of a type that is not read.
    let dir = tempfile::tempdir().expect("tempdir");
    let file = dir.path().join("skips.db3");
    std::fs::copy(bag().join("tf.db3"), &file).expect("copies");
    let db = Connection::open(&file).expect("opens");
    db.execute_batch(
        "DELETE FROM messages WHERE topic_id = (SELECT id FROM topics WHERE name = '/wrench');
         INSERT INTO topics (id, name, type, serialization_format, offered_qos_profiles,
                             type_description_hash)
             VALUES (50, '/imu', 'sensor_msgs/msg/Imu', 'cdr', '', '');
         INSERT INTO messages (topic_id, timestamp, data) VALUES (50, 1, x'00010000'),
             (50, 2, x'00010000'), (50, 3, x'00010000');",
    )
    .expect("edits");
    let contents = recording::inspect(&file, None, &Choice::default()).expect("inspects");
    assert!(contents.recording.streams.is_empty());
    assert_eq!(contents.skipped.len(), 1);
    let imu = &contents.skipped[0];
    assert_eq!(
        (imu.topic.as_str(), imu.message_type.as_str(), imu.messages),
        ("imu", "sensor_msgs/msg/Imu", 3)
    );
    let summary: Vec<(&str, &str, bool, usize)> = contents
        .transforms
        .iter()
        .map(|t| (t.parent.as_str(), t.child.as_str(), t.moving, t.samples))
        .collect();
    assert_eq!(
        summary,
        [
            ("base", "camera", false, 1),
            ("base", "link1", true, 101),
            ("link1", "link2", true, 200),
            ("link2", "tool", false, 1)
        ]
    );
    // Read, it has no stream: the error names the frames to choose from.
    let err = rosbag2::read(&file).expect_err("no stream");
    assert!(
        err.message.contains(
            "give a pose when a frame is chosen (frames: base, camera, link1, link2, tool)"
        ),
        "{err}"
    );
    let r = rosbag2::read_with(&file, &chosen(Some("tool"), None, None)).expect("reads");
    assert_eq!(r.streams.len(), 1);
}

#[test]
fn a_ros1_bag_of_the_same_transforms_gives_the_same_poses() {
    // Written by rosbags too, ROS 1 serialised, its parent frames named with ROS 1's `/`.
    let ros1 = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/rosbag1/tf.bag");
    let choice = chosen(Some("tool"), Some("link2"), Some("/camera"));
    assert_eq!(
        rosbag::read_with(&ros1, &choice).expect("reads"),
        rosbag2::read_with(&bag(), &choice).expect("reads")
    );
}

#[test]
fn frames_that_cannot_be_placed_are_refused_by_name() {
    let read = |choice: TfChoice| rosbag2::read_with(&bag(), &choice).expect_err("refused");
    let err = read(chosen(Some("gripper"), None, None));
    assert!(
        err.message
            .contains("frame gripper is not in the recording's transforms (frames: base, camera, link1, link2, tool)"),
        "{err}"
    );
    let err = read(chosen(Some("tool"), None, Some("link2")));
    assert!(
        err.message.contains("from link2 to tool are all static"),
        "{err}"
    );
    let err = read(chosen(None, None, Some("camera")));
    assert!(
        err.message.contains("without a tool or object frame"),
        "{err}"
    );
    // Frames are for ROS recordings.
    let trial = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/hiro_snap/failure/E-06");
    let choice = Choice {
        tf: chosen(Some("tool"), None, None),
        ..Choice::default()
    };
    let err = recording::read_chosen(&trial, None, &choice).expect_err("not ROS");
    assert!(
        err.message
            .contains("/tf frames and robot descriptions are for ROS recordings"),
        "{err}"
    );
    // Through the reading of any recording, the same as the bag reader's.
    let ros = Choice {
        tf: chosen(Some("tool"), None, None),
        ..Choice::default()
    };
    assert_eq!(
        recording::read_chosen(&bag(), None, &ros).expect("reads"),
        rosbag2::read_with(&bag(), &ros.tf).expect("reads")
    );
}

#[test]
fn a_tree_refuses_two_parents_a_loop_and_frames_it_cannot_join() {
    let identity = [0.0, 0.0, 0.0, 1.0];
    let mut tree = TfTree::default();
    tree.add("a", "b", 0.0, [0.0; 3], identity, false)
        .expect("adds");
    let err = tree
        .add("c", "b", 0.1, [0.0; 3], identity, false)
        .expect_err("two parents");
    assert!(err.contains("frame b has two parents"), "{err}");
    let err = tree
        .add("a", "b", 0.1, [0.0; 3], [0.0; 4], false)
        .expect_err("no rotation");
    assert!(err.contains("is no rigid transform"), "{err}");
    let err = tree
        .add("a", "b", 0.1, [0.0; 3], identity, true)
        .expect_err("static and moving");
    assert!(err.contains("on both /tf and /tf_static"), "{err}");
    tree.add("x", "y", 0.0, [0.0; 3], identity, false)
        .expect("adds");
    let err = tree
        .pose_stream("b", Some("y"), StreamKind::Pose)
        .expect_err("two trees");
    assert!(
        err.contains("no chain of transforms joins y and b"),
        "{err}"
    );
    // Transforms whose stamps do not overlap.
    tree.add("b", "d", 5.0, [0.0; 3], identity, false)
        .expect("adds");
    let err = tree
        .pose_stream("d", None, StreamKind::Pose)
        .expect_err("no span");
    assert!(err.contains("share no span of time"), "{err}");
    let mut looped = TfTree::default();
    looped
        .add("p", "q", 0.0, [0.0; 3], identity, false)
        .expect("adds");
    looped
        .add("q", "p", 0.0, [0.0; 3], identity, false)
        .expect("adds");
    let err = looped
        .pose_stream("q", None, StreamKind::Pose)
        .expect_err("loop");
    assert!(err.contains("form a loop"), "{err}");
}

#[test]
fn a_rotation_interpolates_the_short_way_whatever_the_quaternions_signs() {
    let mut tree = TfTree::default();
    // 170° and 190° about z, the second written as its negative quaternion −q: halfway is
    // 180°, not 0°.
    let half = |deg: f64| (deg.to_radians() / 2.0).sin_cos();
    let (s, c) = half(170.0);
    tree.add("w", "f", 0.0, [0.0; 3], [0.0, 0.0, s, c], false)
        .expect("adds");
    let (s, c) = half(190.0);
    tree.add("w", "f", 2.0, [0.0; 3], [0.0, 0.0, -s, -c], false)
        .expect("adds");
    tree.add("w", "g", 1.0, [0.0; 3], [0.0, 0.0, 0.0, 1.0], false)
        .expect("adds");
    tree.add("g", "h", 1.0, [0.0; 3], [0.0, 0.0, 0.0, 1.0], true)
        .expect("adds");
    let f = tree.pose_stream("f", None, StreamKind::Pose).expect("pose");
    assert_eq!(f.times, [0.0, 2.0]);
    // f in g: g exists only at 1 s, so only 1 s is within both spans.
    let f_in_h = tree
        .pose_stream("f", Some("h"), StreamKind::Pose)
        .expect("pose");
    assert_eq!(f_in_h.times, [1.0]);
    let r = f_in_h.row(0);
    let angle = 2.0 * r[6].atan2(r[3]);
    assert!((angle.abs() - std::f64::consts::PI).abs() < 1e-9, "{r:?}");
}
