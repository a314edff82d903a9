//! A robot's URDF description, turned into the transforms `robot_state_publisher` would
//! have published from the recording's joint states.
//!
//! A recording of `/joint_states` alone (the topics a bag was trimmed to, a bag recorded
//! without the state publisher running) has no `/tf`, so no tool pose. With the robot's
//! URDF, every joint of the description whose position the joint states give places its
//! child link in its parent link at each of its messages' times — its origin, then the
//! rotation about (revolute, continuous) or the shift along (prismatic) its axis by the
//! position — and every fixed joint places its child once. Those transforms join the
//! recording's own `/tf` tree, so that a link is a frame `--tf-tool`, `--tf-object` and
//! `--tf-base` can name, composed and interpolated as any other (`super::tf`).
//!
//! A mimic joint follows the joint it mimics (`multiplier × position + offset`) when the
//! joint states do not give it. Floating, planar and spherical joints are not given by joint
//! states: their child links come from the recording's `/tf` (an `odom → base_link` from
//! the robot's localisation) or are not placed. A link that the recording's own `/tf` or
//! `/tf_static` places already, in the parent the description gives it, keeps the
//! recording's transform (a bag of `/tf_static` and the joint states: the description
//! fills in the moving joints). Refused, naming the joint or link: a link placed by two
//! joints, or by the recording in another parent than the description's, a chosen frame
//! whose chain takes a moving joint that no joint state gives, a mimic of an unknown joint
//! or of a mimic, an axis of zero length, and xacro (expand it first, `xacro
//! robot.urdf.xacro > robot.urdf`).
//!
//! ```
//! use manigraph::io::tf::TfTree;
//! use manigraph::io::urdf::RobotDescription;
//! use manigraph::signals::{Stream, StreamKind};
//!
//! // A one-joint arm: `link` turns about z above `base`, `tool` 0.5 m out along its x axis.
//! let robot = RobotDescription::parse(r#"
//!   <robot name="arm">
//!     <link name="base"/> <link name="link"/> <link name="tool"/>
//!     <joint name="turn" type="revolute">
//!       <parent link="base"/> <child link="link"/>
//!       <origin xyz="0 0 0.2"/> <axis xyz="0 0 1"/>
//!       <limit lower="-3" upper="3" effort="1" velocity="1"/>
//!     </joint>
//!     <joint name="flange" type="fixed">
//!       <parent link="link"/> <child link="tool"/> <origin xyz="0.5 0 0"/>
//!     </joint>
//!   </robot>"#)?;
//! let mut states = Stream::empty("joint_states", StreamKind::Other, vec!["turn".into()]);
//! states.times = vec![0.0, 1.0];
//! states.values = vec![0.0, std::f64::consts::FRAC_PI_2];
//! let mut tree = TfTree::default();
//! robot.add_transforms(&mut tree, &[&states], &["tool"])?;
//! let tool = tree.pose_stream("tool", None, StreamKind::Pose)?;
//! let end = tool.row(1); // x y z qw qx qy qz at 1 s: the tool turned a quarter about z
//! assert!(end[0].abs() < 1e-12 && (end[1] - 0.5).abs() < 1e-12 && (end[2] - 0.2).abs() < 1e-12);
//! # Ok::<(), String>(())
//! ```

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use urdf_rs::JointType;

use super::ReadError;
use super::tf::TfTree;
use crate::signals::Stream;

/// How a joint moves its child link.
#[derive(Debug, Clone, PartialEq)]
enum Motion {
    /// Not at all.
    Fixed,
    /// About the axis (in the joint's frame), by the position (rad).
    Rotation(Unit<Vector3<f64>>),
    /// Along the axis, by the position (m).
    Shift(Unit<Vector3<f64>>),
    /// By more than one number (floating, planar, spherical): not read from joint states.
    Unread(&'static str),
}

/// One joint of the description.
#[derive(Debug, Clone, PartialEq)]
struct Joint {
    name: String,
    parent: String,
    child: String,
    /// The joint's frame in its parent link.
    origin: Isometry3<f64>,
    motion: Motion,
    /// The joint it mimics, its multiplier and offset.
    mimic: Option<(String, f64, f64)>,
}

impl Joint {
    /// The child link in the parent link at `position`.
    fn transform(&self, position: f64) -> Isometry3<f64> {
        let moved = match &self.motion {
            Motion::Rotation(axis) => Isometry3::from_parts(Translation3::identity(), {
                UnitQuaternion::from_axis_angle(axis, position)
            }),
            Motion::Shift(axis) => Isometry3::from_parts(
                Translation3::from(axis.into_inner() * position),
                UnitQuaternion::identity(),
            ),
            Motion::Fixed | Motion::Unread(_) => Isometry3::identity(),
        };
        self.origin * moved
    }

    fn moves(&self) -> bool {
        matches!(self.motion, Motion::Rotation(_) | Motion::Shift(_))
    }
}

/// A robot's kinematic tree, read from its URDF: which joint places each link, where, and
/// how it moves.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDescription {
    name: String,
    /// By child link.
    joints: BTreeMap<String, Joint>,
}

impl RobotDescription {
    /// Reads the URDF file at `path`.
    pub fn read(path: &Path) -> Result<Self, ReadError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ReadError::new(path, format!("cannot read: {e}")))?;
        Self::parse(&text).map_err(|e| ReadError::new(path, e))
    }

    /// Parses a URDF document.
    pub fn parse(text: &str) -> Result<Self, String> {
        if text.contains("<xacro:") || text.contains("xmlns:xacro") {
            return Err(
                "a xacro file, not URDF: expand it first (`xacro robot.urdf.xacro > robot.urdf`)"
                    .into(),
            );
        }
        let robot = urdf_rs::read_from_string(text).map_err(|e| format!("not URDF: {e}"))?;
        let mut joints: BTreeMap<String, Joint> = BTreeMap::new();
        let mut names: BTreeMap<&str, &str> = BTreeMap::new();
        for j in &robot.joints {
            if let Some(child) = names.insert(&j.name, &j.child.link) {
                return Err(format!(
                    "joint `{}` is defined twice (placing {child} and {})",
                    j.name, j.child.link
                ));
            }
            let axis = || {
                let [x, y, z] = *j.axis.xyz;
                Unit::try_new(Vector3::new(x, y, z), 1e-9).ok_or_else(|| {
                    format!(
                        "joint `{}`: its axis ({x} {y} {z}) has no direction",
                        j.name
                    )
                })
            };
            let motion = match j.joint_type {
                JointType::Fixed => Motion::Fixed,
                JointType::Revolute | JointType::Continuous => Motion::Rotation(axis()?),
                JointType::Prismatic => Motion::Shift(axis()?),
                JointType::Floating => Motion::Unread("floating"),
                JointType::Planar => Motion::Unread("planar"),
                JointType::Spherical => Motion::Unread("spherical"),
            };
            let [x, y, z] = *j.origin.xyz;
            let [roll, pitch, yaw] = *j.origin.rpy;
            if [x, y, z, roll, pitch, yaw].iter().any(|v| !v.is_finite()) {
                return Err(format!("joint `{}`: its origin is not finite", j.name));
            }
            // URDF's rpy: fixed axes x, then y, then z — nalgebra's roll, pitch, yaw.
            let origin = Isometry3::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_euler_angles(roll, pitch, yaw),
            );
            let mimic = j.mimic.as_ref().map(|m| {
                (
                    m.joint.clone(),
                    m.multiplier.unwrap_or(1.0),
                    m.offset.unwrap_or(0.0),
                )
            });
            let joint = Joint {
                name: j.name.clone(),
                parent: j.parent.link.clone(),
                child: j.child.link.clone(),
                origin,
                motion,
                mimic,
            };
            if joint.parent == joint.child {
                return Err(format!(
                    "joint `{}` places link {} in itself",
                    j.name, joint.child
                ));
            }
            if let Some(other) = joints.get(&joint.child) {
                return Err(format!(
                    "link {} is placed by two joints, `{}` and `{}`",
                    joint.child, other.name, joint.name
                ));
            }
            joints.insert(joint.child.clone(), joint);
        }
        let description = Self {
            name: robot.name,
            joints,
        };
        for joint in description.joints.values() {
            if let Some((source, _, _)) = &joint.mimic {
                match description.joint(source) {
                    None => {
                        return Err(format!(
                            "joint `{}` mimics `{source}`, which the description does not define",
                            joint.name
                        ));
                    }
                    Some(s) if s.mimic.is_some() => {
                        return Err(format!(
                            "joint `{}` mimics `{source}`, itself a mimic joint",
                            joint.name
                        ));
                    }
                    Some(_) => {}
                }
            }
            // Every link's chain ends at a root: a loop would place a link above itself.
            let mut at = joint.child.as_str();
            for _ in 0..=description.joints.len() {
                match description.joints.get(at) {
                    Some(j) => at = &j.parent,
                    None => break,
                }
            }
            if description.joints.contains_key(at) {
                return Err(format!("the joints above link {} form a loop", joint.child));
            }
        }
        Ok(description)
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    fn joint(&self, name: &str) -> Option<&Joint> {
        self.joints.values().find(|j| j.name == name)
    }

    /// Adds to `tree` the transforms of the description's joints: each fixed joint once, as
    /// a static transform, and each moving joint at every row of the joint-state stream
    /// (`states`: channels named by joint, positions in rad or m) that gives its position
    /// or, for a mimic joint, the position of the joint it mimics. `frames` are the frames
    /// to be looked up: each must be placed, link by link up to the description's root or
    /// to a link the recording's own transforms place, by joints that `states` give.
    pub fn add_transforms(
        &self,
        tree: &mut TfTree,
        states: &[&Stream],
        frames: &[&str],
    ) -> Result<(), String> {
        let mut given: BTreeMap<&str, (&Stream, usize)> = BTreeMap::new();
        for stream in states {
            for (column, joint) in stream.channels.iter().enumerate() {
                if self.joint(joint).is_none() {
                    continue;
                }
                if let Some((other, _)) = given.insert(joint, (stream, column)) {
                    return Err(format!(
                        "joint `{joint}` has positions in two joint-state streams, {} and {}",
                        other.name, stream.name
                    ));
                }
            }
        }
        // The stream and column a joint's position comes from, and the map from it.
        let source = |j: &Joint| -> Option<(&Stream, usize, f64, f64)> {
            if let Some(&(s, c)) = given.get(j.name.as_str()) {
                return Some((s, c, 1.0, 0.0));
            }
            let (of, multiplier, offset) = j.mimic.as_ref()?;
            given
                .get(of.as_str())
                .map(|&(s, c)| (s, c, *multiplier, *offset))
        };
        for frame in frames {
            let mut at = frame.trim_start_matches('/');
            while let Some(joint) = self.joints.get(at) {
                if tree.parent_of(at).is_some() {
                    break;
                }
                match &joint.motion {
                    Motion::Unread(kind) => {
                        return Err(format!(
                            "frame {frame}: link {at} is placed by `{}`, a {kind} joint, which joint states do not give, and the recording's /tf does not place it",
                            joint.name
                        ));
                    }
                    _ if joint.moves() && source(joint).is_none() => {
                        return Err(format!(
                            "frame {frame}: joint `{}` (placing link {at}) has no position in the recording's joint states ({})",
                            joint.name,
                            joint_state_list(states)
                        ));
                    }
                    _ => {}
                }
                at = &joint.parent;
            }
        }
        for joint in self.joints.values() {
            let source = source(joint);
            if !(matches!(joint.motion, Motion::Fixed) || joint.moves() && source.is_some()) {
                continue;
            }
            // What the recording has already stands, where it agrees with the description.
            match tree.parent_of(&joint.child) {
                Some(parent) if parent == joint.parent.trim_start_matches('/') => continue,
                Some(parent) => {
                    return Err(format!(
                        "link {} is placed in {parent} by the recording's /tf, but in {} by joint `{}` of the robot description",
                        joint.child, joint.parent, joint.name
                    ));
                }
                None => {}
            }
            let Some((stream, column, multiplier, offset)) = source else {
                let (t, r) = parts(&joint.origin);
                tree.add(&joint.parent, &joint.child, 0.0, t, r, true)?;
                continue;
            };
            let d = stream.channels.len();
            let mut samples = Vec::with_capacity(stream.times.len());
            for (row, &time) in stream.times.iter().enumerate() {
                let q = stream.values[row * d + column];
                if !q.is_finite() {
                    return Err(format!(
                        "joint `{}`: its position at {time:.9} s ({} row {row}) is {q}",
                        joint.name, stream.name
                    ));
                }
                samples.push((time, joint.transform(multiplier * q + offset)));
            }
            tree.add_moving(&joint.parent, &joint.child, samples)?;
        }
        Ok(())
    }
}

/// Translation x y z and rotation x y z w, as [`TfTree::add`] takes them.
fn parts(pose: &Isometry3<f64>) -> ([f64; 3], [f64; 4]) {
    let p = pose.translation.vector;
    let q = pose.rotation.into_inner();
    ([p.x, p.y, p.z], [q.i, q.j, q.k, q.w])
}

/// The joint-state streams and their joints, for an error.
fn joint_state_list(states: &[&Stream]) -> String {
    if states.is_empty() {
        return "it has none".into();
    }
    states
        .iter()
        .map(|s| format!("{}: {}", s.name, s.channels.join(", ")))
        .collect::<Vec<_>>()
        .join("; ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signals::StreamKind;
    use std::f64::consts::FRAC_PI_2;

    fn states(names: &[&str], times: &[f64], rows: &[&[f64]]) -> Stream {
        let mut s = Stream::empty(
            "joint_states",
            StreamKind::Other,
            names.iter().map(|n| n.to_string()).collect(),
        );
        s.times = times.to_vec();
        s.values = rows.concat();
        s
    }

    const ARM: &str = r#"<robot name="two">
      <link name="base"/><link name="upper"/><link name="fore"/><link name="tip"/>
      <link name="slide"/><link name="left"/><link name="right"/>
      <joint name="shoulder" type="continuous">
        <parent link="base"/><child link="upper"/>
        <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
      </joint>
      <joint name="elbow" type="revolute">
        <parent link="upper"/><child link="fore"/>
        <origin xyz="0.4 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
        <limit lower="-2" upper="2" effort="1" velocity="1"/>
      </joint>
      <joint name="wrist" type="fixed">
        <parent link="fore"/><child link="tip"/><origin xyz="0.3 0 0"/>
      </joint>
      <joint name="lift" type="prismatic">
        <parent link="tip"/><child link="slide"/><axis xyz="0 0 2"/>
        <limit lower="0" upper="0.1" effort="1" velocity="1"/>
      </joint>
      <joint name="finger_left" type="prismatic">
        <parent link="slide"/><child link="left"/><axis xyz="0 1 0"/>
        <limit lower="0" upper="0.04" effort="1" velocity="1"/>
      </joint>
      <joint name="finger_right" type="prismatic">
        <parent link="slide"/><child link="right"/><axis xyz="0 1 0"/>
        <mimic joint="finger_left" multiplier="-1" offset="0.001"/>
        <limit lower="-0.04" upper="0" effort="1" velocity="1"/>
      </joint>
    </robot>"#;

    #[test]
    fn a_chain_of_revolute_fixed_prismatic_and_mimic_joints_places_each_link() {
        let robot = RobotDescription::parse(ARM).expect("parses");
        let (a, b, s, f) = (0.7, -0.4, 0.05, 0.02);
        let js = states(
            &["shoulder", "elbow", "lift", "finger_left"],
            &[0.0, 1.0],
            &[&[0.0, 0.0, 0.0, 0.0], &[a, b, s, f]],
        );
        let mut tree = TfTree::default();
        robot
            .add_transforms(&mut tree, &[&js], &["left", "right"])
            .expect("adds");
        // Worked out by hand: the elbow's frame is the upper arm's turned +90° about x, so
        // its z axis is the upper arm's −y; the forearm turns by b about it.
        let upper = Vector3::new(a.cos(), a.sin(), 0.0);
        let down = Vector3::new(a.sin(), -a.cos(), 0.0); // the upper arm's −y in base
        let fore = upper * b.cos() + down.cross(&upper) * b.sin();
        let elbow = Vector3::new(0.0, 0.0, 0.1) + 0.4 * upper;
        let tip = elbow + 0.3 * fore;
        // The tip's z axis (lift's axis, scaled to unit) is the elbow frame's z, `down`; its
        // y axis is the elbow frame's y (base z) turned by b about it.
        let fore_y = Vector3::z() * b.cos() - upper * b.sin();
        let slide = tip + s * down;
        let left = slide + f * fore_y;
        let right = slide + (-f + 0.001) * fore_y;
        for (frame, want) in [
            ("tip", tip),
            ("slide", slide),
            ("left", left),
            ("right", right),
        ] {
            let got = tree
                .pose_stream(frame, None, StreamKind::Pose)
                .expect(frame);
            let end = got.row(1);
            let error = (Vector3::new(end[0], end[1], end[2]) - want).norm();
            assert!(error < 1e-12, "{frame}: {end:?} against {want:?}");
        }
    }

    #[test]
    fn a_document_cut_short_anywhere_is_refused_never_read_nor_a_panic() {
        // A file cut short (a copy stopped half-way) is refused, not read as a robot of
        // fewer joints.
        let read: Vec<usize> = (0..ARM.len())
            .filter(|&end| RobotDescription::parse(&ARM[..end]).is_ok())
            .collect();
        assert_eq!(read, Vec::<usize>::new());
        assert!(RobotDescription::parse(ARM).is_ok());
    }

    #[test]
    fn a_floating_base_comes_from_the_recordings_tf_and_the_arm_from_the_description() {
        // A mobile base: odom → base by the robot's localisation on /tf, the arm on it by
        // the description.
        let robot = RobotDescription::parse(
            r#"<robot name="mobile"><link name="odom"/><link name="base"/><link name="arm"/>
            <joint name="odom_base" type="floating"><parent link="odom"/><child link="base"/></joint>
            <joint name="turn" type="continuous"><parent link="base"/><child link="arm"/>
              <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/></joint></robot>"#,
        )
        .expect("parses");
        let js = states(&["turn"], &[0.0, 1.0], &[&[0.0], &[FRAC_PI_2]]);
        let err = robot
            .add_transforms(&mut TfTree::default(), &[&js], &["arm"])
            .expect_err("no base");
        assert!(
            err.contains("link base is placed by `odom_base`, a floating joint, which joint states do not give"),
            "{err}"
        );
        let mut tree = TfTree::default();
        for t in [0.0, 1.0] {
            tree.add(
                "odom",
                "base",
                t,
                [t, 0.0, 0.0],
                [0.0, 0.0, 0.0, 1.0],
                false,
            )
            .expect("adds");
        }
        robot
            .add_transforms(&mut tree, &[&js], &["arm"])
            .expect("adds");
        let arm = tree
            .pose_stream("arm", None, StreamKind::Pose)
            .expect("arm");
        let end = arm.row(1);
        let turned = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2);
        let got = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            end[3], end[4], end[5], end[6],
        ));
        assert!(
            (end[0] - 1.0).abs() < 1e-12 && (end[2] - 0.5).abs() < 1e-12,
            "{end:?}"
        );
        assert!(got.angle_to(&turned) < 1e-12);
    }

    #[test]
    fn refusals_name_the_joint_or_link() {
        let refused = |text: &str| RobotDescription::parse(text).expect_err("refused");
        assert!(
            refused(&ARM.replace("finger_left\" multiplier", "thumb\" multiplier"))
                .contains("joint `finger_right` mimics `thumb`")
        );
        assert!(
            refused(&ARM.replace("axis xyz=\"0 0 2\"", "axis xyz=\"0 0 0\""))
                .contains("joint `lift`: its axis (0 0 0) has no direction")
        );
        assert!(
            refused(&ARM.replace("<child link=\"right\"/>", "<child link=\"left\"/>"))
                .contains("link left is placed by two joints")
        );
        assert!(
            refused("<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\"/>")
                .contains("expand it first")
        );
        let robot = RobotDescription::parse(ARM).expect("parses");
        let js = states(&["shoulder", "lift", "finger_left"], &[0.0], &[&[0.0; 3]]);
        let err = robot
            .add_transforms(&mut TfTree::default(), &[&js], &["left"])
            .expect_err("no elbow");
        assert!(
            err.contains("frame left: joint `elbow` (placing link fore) has no position in the recording's joint states (joint_states: shoulder, lift, finger_left)"),
            "{err}"
        );
        // A link the recording's /tf places already: in another parent, refused; in the
        // description's, the recording's transform stands (here 1 m up, not the
        // description's 0.1 m).
        let mut tree = TfTree::default();
        tree.add("fore", "upper", 0.0, [0.0; 3], [0.0, 0.0, 0.0, 1.0], false)
            .expect("adds");
        let js = states(
            &["shoulder", "elbow"],
            &[0.0, 1.0],
            &[&[0.0, 0.0], &[0.0, 0.0]],
        );
        let err = robot
            .add_transforms(&mut tree, &[&js], &["tip"])
            .expect_err("two parents");
        assert!(
            err.contains(
                "link upper is placed in fore by the recording's /tf, but in base by joint `shoulder`"
            ),
            "{err}"
        );
        let mut tree = TfTree::default();
        for t in [0.0, 1.0] {
            tree.add(
                "base",
                "upper",
                t,
                [0.0, 0.0, 1.0],
                [0.0, 0.0, 0.0, 1.0],
                false,
            )
            .expect("adds");
        }
        robot
            .add_transforms(&mut tree, &[&js], &["tip"])
            .expect("the recording's upper arm");
        let tip = tree
            .pose_stream("tip", None, StreamKind::Pose)
            .expect("tip");
        assert!((tip.row(0)[2] - 1.0).abs() < 1e-12, "{:?}", tip.row(0));
    }
}
