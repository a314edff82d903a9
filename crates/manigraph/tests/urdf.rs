//! The tool's pose from a robot's URDF and the recording's joint states (`io::urdf`): the
//! `shared_topics` bags (an arm's six joints at 100 Hz, a gripper's two at 50 Hz, no /tf)
//! with `fixtures/urdf/arm.urdf`, checked against the arm's geometry composed here axis by
//! axis; and what is refused.

mod common;

use std::f64::consts::FRAC_PI_2;
use std::path::PathBuf;

use common::fixtures;
use manigraph::io::recording::{self, Choice};
use manigraph::io::tf::TfChoice;
use manigraph::io::urdf::RobotDescription;
use manigraph::signals::{Recording, Stream, StreamKind};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

fn bags() -> [PathBuf; 2] {
    [
        fixtures().join("rosbag2/shared_topics"),
        fixtures().join("rosbag1/shared_topics.bag"),
    ]
}

fn arm() -> RobotDescription {
    RobotDescription::read(&fixtures().join("urdf/arm.urdf")).unwrap_or_else(|e| panic!("{e}"))
}

fn choice(robot: RobotDescription, tool: &str) -> Choice {
    Choice {
        tf: TfChoice {
            tool: Some(tool.to_owned()),
            robot: Some(robot),
            ..TfChoice::default()
        },
        ..Choice::default()
    }
}

fn read(path: &std::path::Path, choice: &Choice) -> Recording {
    recording::read_chosen(path, None, choice).unwrap_or_else(|e| panic!("{e}"))
}

fn stream<'a>(r: &'a Recording, name: &str) -> &'a Stream {
    r.streams
        .iter()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("no stream {name}"))
}

/// A shift, then a turn about `axis`.
fn joint(shift: [f64; 3], axis: Vector3<f64>, angle: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(shift[0], shift[1], shift[2]),
        UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle),
    )
}

fn turn(axis: Vector3<f64>, angle: f64) -> Isometry3<f64> {
    joint([0.0; 3], axis, angle)
}

/// The arm's joint positions at `t` (s) as the fixture script writes them: joint j at
/// 0.1 j + 0.001 k, message k at 10 s + k × 10 ms — linear in time, so that interpolation
/// between messages is exact.
fn arm_at(t: f64) -> [f64; 6] {
    let k = (t - 10.0) / 0.01;
    std::array::from_fn(|j| 0.1 * (j + 1) as f64 + 0.001 * k)
}

/// The left finger's position at `t`: 0.02 + 0.0001 g, message g at 10.003 s + g × 20 ms.
fn finger_left_at(t: f64) -> f64 {
    0.02 + 0.0001 * (t - 10.003) / 0.02
}

/// The flange in the base link, composed from the arm's geometry (fixtures/urdf/arm.urdf).
fn flange(q: [f64; 6]) -> Isometry3<f64> {
    let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
    joint([0.0, 0.0, 0.1], z, q[0])
        * joint([0.0, 0.0, 0.05], y, q[1])
        * joint([0.0, 0.0, 0.4], y, q[2])
        * joint([0.0, 0.0, 0.35], z, q[3])
        * joint([0.0, 0.0, 0.05], x, FRAC_PI_2)
        * turn(z, q[4])
        * joint([0.0, -0.06, 0.0], x, -FRAC_PI_2)
        * turn(z, q[5])
}

/// The tool in the flange: 0.1 m along z, turned 0.3 rad about y, then 0.2 about the fixed z.
fn tool_in_flange() -> Isometry3<f64> {
    joint([0.0, 0.0, 0.1], Vector3::z(), 0.2) * turn(Vector3::y(), 0.3)
}

fn pose_of(row: &[f64]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(row[0], row[1], row[2]),
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(row[3], row[4], row[5], row[6])),
    )
}

fn assert_near(got: &Isometry3<f64>, want: &Isometry3<f64>, what: &str) {
    let position = (got.translation.vector - want.translation.vector).norm();
    let angle = got.rotation.angle_to(&want.rotation);
    assert!(
        position < 1e-9 && angle < 1e-9,
        "{what}: {position} m, {angle} rad off ({got} against {want})"
    );
}

#[test]
fn the_tool_pose_is_the_arms_geometry_at_its_joint_states() {
    for bag in bags() {
        let r = read(&bag, &choice(arm(), "tool0"));
        let tool = stream(&r, "tf/tool0");
        assert_eq!(tool.kind, StreamKind::Pose);
        // At the arm driver's messages, every 10 ms (the gripper's joints are not in its chain).
        assert_eq!(tool.times.len(), 200, "{}", bag.display());
        for (i, &t) in tool.times.iter().enumerate() {
            assert!((t - (10.0 + 0.01 * i as f64)).abs() < 1e-9, "{t}");
            let want = flange(arm_at(t)) * tool_in_flange();
            assert_near(
                &pose_of(tool.row(i)),
                &want,
                &format!("{} at {t}", bag.display()),
            );
        }
        // The joint states are read as before, beside it.
        assert_eq!(stream(&r, "joint_states/arm_joint_1").times.len(), 200);
    }
}

#[test]
fn a_chain_through_two_drivers_joints_is_placed_at_both_drivers_times() {
    // The left finger hangs on the flange: the arm's joints (100 Hz) and the gripper's
    // (50 Hz, 3 ms later) place it, each interpolated at the other's times.
    let r = read(&bags()[0], &choice(arm(), "finger_left_link"));
    let finger = stream(&r, "tf/finger_left_link");
    // Within the span both cover, 10.003 s to 11.983 s: 198 arm stamps and 100 gripper ones.
    assert_eq!(finger.times.len(), 298);
    assert!((finger.times[0] - 10.003).abs() < 1e-9);
    for (i, &t) in finger.times.iter().enumerate() {
        let want = flange(arm_at(t))
            * Isometry3::translation(0.0, 0.0, 0.05)
            * Isometry3::translation(0.0, finger_left_at(t), 0.0);
        assert_near(&pose_of(finger.row(i)), &want, &format!("at {t}"));
    }
    // In the frame of the flange, only the finger's shift is left.
    let mut within = choice(arm(), "finger_left_link");
    within.tf.base = Some("flange".into());
    let r = read(&bags()[1], &within);
    let finger = stream(&r, "tf/finger_left_link");
    for (i, &t) in finger.times.iter().enumerate() {
        let row = finger.row(i);
        assert!((row[1] - finger_left_at(t)).abs() < 1e-9 && (row[2] - 0.05).abs() < 1e-9);
    }
}

#[test]
fn inspect_lists_the_robots_links_as_frames() {
    let contents = recording::inspect(
        &bags()[0],
        None,
        &Choice {
            tf: TfChoice {
                robot: Some(arm()),
                ..TfChoice::default()
            },
            ..Choice::default()
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let placed: Vec<(&str, &str, bool)> = contents
        .transforms
        .iter()
        .map(|t| (t.parent.as_str(), t.child.as_str(), t.moving))
        .collect();
    assert!(placed.contains(&("base_link", "shoulder_link", true)));
    assert!(placed.contains(&("flange", "tool0", false)));
    assert!(placed.contains(&("flange", "finger_right_link", true)));
    assert_eq!(placed.len(), 9);
}

#[test]
fn refusals_name_the_joint_the_frame_or_the_link() {
    // A joint no joint state gives, in the tool's chain.
    let renamed = std::fs::read_to_string(fixtures().join("urdf/arm.urdf"))
        .expect("reads")
        .replace("\"arm_joint_6\"", "\"arm_joint_7\"");
    let robot = RobotDescription::parse(&renamed).expect("parses");
    let err = recording::read_chosen(&bags()[0], None, &choice(robot.clone(), "tool0"))
        .expect_err("refused");
    assert!(
        err.message.contains(
            "robot description fixture_arm: frame tool0: joint `arm_joint_7` (placing link flange) has no position in the recording's joint states (joint_states/arm_joint_1: arm_joint_1, arm_joint_2"
        ),
        "{err}"
    );
    // Frames that do not need it are read.
    read(&bags()[0], &choice(robot, "wrist_2_link"));

    // A link that the recording's own /tf places too: in the description's parent, the
    // recording's transform stands; in another, refused.
    let mount = |parent: &str| {
        RobotDescription::parse(&format!(
            r#"<robot name="mounted"><link name="{parent}"/><link name="link1"/>
            <joint name="mount" type="fixed"><parent link="{parent}"/><child link="link1"/></joint>
            </robot>"#
        ))
        .expect("parses")
    };
    let tf_bag = fixtures().join("rosbag2/tf");
    let with = read(&tf_bag, &choice(mount("base"), "tool"));
    let without = read(
        &tf_bag,
        &Choice {
            tf: TfChoice {
                tool: Some("tool".into()),
                ..TfChoice::default()
            },
            ..Choice::default()
        },
    );
    assert_eq!(stream(&with, "tf/tool"), stream(&without, "tf/tool"));
    let err = recording::read_chosen(&tf_bag, None, &choice(mount("camera"), "tool"))
        .expect_err("refused");
    assert!(
        err.message.contains(
            "link link1 is placed in base by the recording's /tf, but in camera by joint `mount` of the robot description"
        ),
        "{err}"
    );
    let robot = mount("base");

    // A recording that is not ROS.
    let err = recording::read_chosen(
        &fixtures().join("hiro_snap/success/S-02"),
        None,
        &choice(robot, "tool"),
    )
    .expect_err("refused");
    assert!(
        err.message
            .contains("/tf frames and robot descriptions are for ROS recordings"),
        "{err}"
    );

    // A file that is not URDF, named.
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("robot.urdf");
    std::fs::write(
        &path,
        "<robot name=\"r\"><joint name=\"j\" type=\"hinge\"/></robot>",
    )
    .expect("writes");
    let err = RobotDescription::read(&path).expect_err("refused");
    assert!(
        err.to_string().contains("robot.urdf") && err.message.contains("not URDF"),
        "{err}"
    );
}
