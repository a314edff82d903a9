//! Transform trees as ROS recordings carry them on `/tf` and `/tf_static`
//! (`tf2_msgs/msg/TFMessage`; ROS 1's `tf2_msgs/TFMessage` and `tf/tfMessage`): the pose of
//! a chosen frame in another at every stamp of the moving transforms between them, each
//! transform between its stamps interpolated as tf2 does (translation linearly, rotation by
//! slerp), never extrapolated beyond them.
//!
//! Most robots publish the tool's pose only this way (`robot_state_publisher` turns the
//! joint states into the links' transforms), so a recording's tool or object pose can be
//! read from it: [`TfChoice`] names the frames.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

use super::urdf::RobotDescription;
use crate::signals::{Stream, StreamKind};

/// Which frames of a recording's transform tree become pose streams, named `tf/FRAME`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TfChoice {
    /// The tool's frame: a [`StreamKind::Pose`] stream.
    pub tool: Option<String>,
    /// The object's frame: a [`StreamKind::ObjectPose`] stream.
    pub object: Option<String>,
    /// The frame both are expressed in; the root of the tool's tree when `None`.
    pub base: Option<String>,
    /// The robot's description: its joints' transforms, from the recording's joint states,
    /// join the recording's `/tf` ([`super::urdf`]), as `robot_state_publisher` would
    /// have published them.
    pub robot: Option<RobotDescription>,
}

impl TfChoice {
    /// Whether nothing was chosen.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

/// One transform of the tree: its parent, and its samples by time (or its one value, for a
/// static transform).
#[derive(Debug, Clone)]
struct Edge {
    parent: String,
    fixed: bool,
    samples: Vec<(f64, Isometry3<f64>)>,
}

impl Edge {
    /// An error unless more samples of the transform placing `child` in `parent` (static
    /// if `fixed`) belong to this edge: a frame has one parent, and a transform is on `/tf`
    /// or on `/tf_static`, not both.
    fn joins(&self, parent: &str, child: &str, fixed: bool) -> Result<(), String> {
        if self.parent != parent {
            return Err(format!(
                "frame {child} has two parents in the transforms, {} and {parent}",
                self.parent
            ));
        }
        if self.fixed != fixed {
            return Err(format!(
                "the transform {parent} → {child} is on both /tf and /tf_static"
            ));
        }
        Ok(())
    }
}

/// One transform of a tree, as [`TfTree::transforms`] sums it up.
#[derive(Debug, Clone, PartialEq)]
pub struct TransformSummary {
    /// The frame it places the child in.
    pub parent: String,
    /// The frame it places.
    pub child: String,
    /// On `/tf` (moving) rather than `/tf_static`.
    pub moving: bool,
    /// How many times it was sent.
    pub samples: usize,
    /// Its first stamp (s).
    pub start: f64,
    /// Its last stamp (s).
    pub end: f64,
}

/// The transforms of a recording, by the frame each places (its child frame).
#[derive(Debug, Clone, Default)]
pub struct TfTree {
    edges: BTreeMap<String, Edge>,
}

/// A frame's name as tf2 compares them: without ROS 1's leading `/`.
fn frame_name(name: &str) -> &str {
    name.trim_start_matches('/')
}

impl TfTree {
    /// Whether it holds no transform.
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }

    /// Each transform, by child frame.
    pub fn transforms(&self) -> Vec<TransformSummary> {
        self.edges
            .iter()
            .map(|(child, e)| {
                let times = e.samples.iter().map(|(t, _)| *t);
                TransformSummary {
                    parent: e.parent.clone(),
                    child: child.clone(),
                    moving: !e.fixed,
                    samples: e.samples.len(),
                    start: times.clone().fold(f64::INFINITY, f64::min),
                    end: times.fold(f64::NEG_INFINITY, f64::max),
                }
            })
            .collect()
    }

    /// The frame a transform places `frame` in, if one does.
    pub fn parent_of(&self, frame: &str) -> Option<&str> {
        self.edges.get(frame_name(frame)).map(|e| e.parent.as_str())
    }

    /// Every frame named, sorted.
    pub fn frames(&self) -> Vec<&str> {
        let mut frames: Vec<&str> = self
            .edges
            .iter()
            .flat_map(|(child, e)| [child.as_str(), e.parent.as_str()])
            .collect();
        frames.sort_unstable();
        frames.dedup();
        frames
    }

    /// Adds the transform placing `child` in `parent` at time `t` (s): `translation` x y z,
    /// `rotation` x y z w as ROS orders it; `fixed` for `/tf_static`.
    pub fn add(
        &mut self,
        parent: &str,
        child: &str,
        t: f64,
        translation: [f64; 3],
        rotation: [f64; 4],
        fixed: bool,
    ) -> Result<(), String> {
        let (parent, child) = (frame_name(parent), frame_name(child));
        let [x, y, z, w] = rotation;
        let q = Quaternion::new(w, x, y, z);
        let norm = q.norm();
        if !(norm.is_finite() && norm > 1e-6) || translation.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "transform {parent} → {child} at {t} s: translation {translation:?}, rotation {rotation:?} (x y z w) is no rigid transform"
            ));
        }
        let pose = Isometry3::from_parts(
            Translation3::new(translation[0], translation[1], translation[2]),
            UnitQuaternion::from_quaternion(q),
        );
        // Looked up before inserting: a recording sends each transform many times, and the
        // key is allocated only for a frame not seen before.
        let Some(edge) = self.edges.get_mut(child) else {
            let edge = Edge {
                parent: parent.to_owned(),
                fixed,
                samples: vec![(t, pose)],
            };
            self.edges.insert(child.to_owned(), edge);
            return Ok(());
        };
        edge.joins(parent, child, fixed)?;
        edge.samples.push((t, pose));
        Ok(())
    }

    /// Adds the moving transform placing `child` in `parent` at each of `samples` (time in
    /// s, transform), in one go: for a transform computed, not read, so with no check of
    /// each sample (a URDF joint's, [`super::urdf`]).
    pub(crate) fn add_moving(
        &mut self,
        parent: &str,
        child: &str,
        samples: Vec<(f64, Isometry3<f64>)>,
    ) -> Result<(), String> {
        let (parent, child) = (frame_name(parent), frame_name(child));
        match self.edges.get_mut(child) {
            None => {
                self.edges.insert(
                    child.to_owned(),
                    Edge {
                        parent: parent.to_owned(),
                        fixed: false,
                        samples,
                    },
                );
            }
            Some(edge) => {
                edge.joins(parent, child, false)?;
                edge.samples.extend(samples);
            }
        }
        Ok(())
    }

    /// The edges from `frame` up to the root of its tree (each named by its child frame).
    fn chain<'a>(&'a self, frame: &'a str) -> Result<Vec<&'a str>, String> {
        let mut chain = Vec::new();
        let mut at = frame;
        while let Some(edge) = self.edges.get(at) {
            chain.push(at);
            if chain.len() > self.edges.len() {
                return Err(format!("the transforms above {frame} form a loop"));
            }
            at = &edge.parent;
        }
        Ok(chain)
    }

    /// The root of `frame`'s tree.
    fn root<'a>(&'a self, chain: &[&'a str], frame: &'a str) -> &'a str {
        chain
            .last()
            .and_then(|c| self.edges.get(*c))
            .map_or(frame, |e| e.parent.as_str())
    }

    /// The pose of `frame` in `base` (the root of `frame`'s tree when `None`) at every stamp
    /// of the moving transforms between them within the span they all cover, as a stream
    /// `tf/FRAME` of `kind` (x y z qw qx qy qz).
    ///
    /// ```
    /// use manigraph::io::tf::TfTree;
    /// use manigraph::signals::StreamKind;
    /// let mut tree = TfTree::default();
    /// // A link turning about z, 0.1 rad/s, and a tool 0.5 m along its x axis.
    /// for i in 0..=10 {
    ///     let (s, c) = (0.05 * i as f64).sin_cos();
    ///     tree.add("base", "link", i as f64, [0.0; 3], [0.0, 0.0, s, c], false)?;
    /// }
    /// tree.add("link", "tool", 0.0, [0.5, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0], true)?;
    /// let tool = tree.pose_stream("tool", None, StreamKind::Pose)?;
    /// assert_eq!((tool.name.as_str(), tool.times.len()), ("tf/tool", 11));
    /// let end = tool.row(10);
    /// assert!((end[0] - 0.5 * 1f64.cos()).abs() < 1e-12 && (end[1] - 0.5 * 1f64.sin()).abs() < 1e-12);
    /// # Ok::<(), String>(())
    /// ```
    pub fn pose_stream(
        &self,
        frame: &str,
        base: Option<&str>,
        kind: StreamKind,
    ) -> Result<Stream, String> {
        let frame = frame_name(frame);
        let frames = || self.frames().join(", ");
        if self.edges.is_empty() {
            return Err(format!(
                "frame {frame} was asked for, but the recording has no /tf transforms"
            ));
        }
        let named =
            |f: &str| self.edges.contains_key(f) || self.edges.values().any(|e| e.parent == f);
        if !named(frame) {
            return Err(format!(
                "frame {frame} is not in the recording's transforms (frames: {})",
                frames()
            ));
        }
        let mut up = self.chain(frame)?;
        let base = match base.map(frame_name) {
            Some(b) if !named(b) => {
                return Err(format!(
                    "base frame {b} is not in the recording's transforms (frames: {})",
                    frames()
                ));
            }
            Some(b) => b,
            None => self.root(&up, frame),
        };
        let mut down = self.chain(base)?;
        if self.root(&up, frame) != self.root(&down, base) {
            return Err(format!(
                "no chain of transforms joins {base} and {frame} (their roots are {} and {})",
                self.root(&down, base),
                self.root(&up, frame)
            ));
        }
        // The transforms above their lowest common ancestor are not needed.
        while let (Some(a), Some(b)) = (up.last(), down.last()) {
            if a != b {
                break;
            }
            up.pop();
            down.pop();
        }
        let path: Vec<&Edge> = up.iter().chain(&down).map(|c| &self.edges[*c]).collect();
        let moving: Vec<Vec<(f64, Isometry3<f64>)>> = path
            .iter()
            .filter(|e| !e.fixed)
            .map(|e| {
                let mut s = e.samples.clone();
                s.sort_by(|a, b| a.0.total_cmp(&b.0));
                s.dedup_by(|later, earlier| {
                    let same = later.0 == earlier.0;
                    if same {
                        *earlier = *later;
                    }
                    same
                });
                s
            })
            .collect();
        if moving.is_empty() {
            return Err(format!(
                "the transforms from {base} to {frame} are all static: nothing moves"
            ));
        }
        let start = moving.iter().map(|s| s[0].0).fold(f64::MIN, f64::max);
        let end = moving
            .iter()
            .map(|s| s[s.len() - 1].0)
            .fold(f64::MAX, f64::min);
        let mut times: Vec<f64> = moving
            .iter()
            .flatten()
            .map(|(t, _)| *t)
            .filter(|t| (start..=end).contains(t))
            .collect();
        times.sort_by(f64::total_cmp);
        times.dedup();
        if times.is_empty() {
            return Err(format!(
                "the moving transforms from {base} to {frame} share no span of time"
            ));
        }
        // `moving` holds the moving edges of `up`, then those of `down`, each chain from its
        // frame up to the common ancestor.
        let (moving_up, moving_down) =
            moving.split_at(up.iter().filter(|c| !self.edges[**c].fixed).count());
        let mut values = Vec::with_capacity(times.len() * 7);
        // Where each moving edge's samples stand at the time before: the times ascend.
        let (mut cursors_up, mut cursors_down) =
            (vec![0; moving_up.len()], vec![0; moving_down.len()]);
        for &t in &times {
            let frame_in_ancestor = compose(&up, &self.edges, moving_up, &mut cursors_up, t);
            let base_in_ancestor = compose(&down, &self.edges, moving_down, &mut cursors_down, t);
            let pose = base_in_ancestor.inverse() * frame_in_ancestor;
            let (p, q) = (pose.translation.vector, pose.rotation.into_inner());
            values.extend_from_slice(&[p.x, p.y, p.z, q.w, q.i, q.j, q.k]);
        }
        let mut stream = Stream::empty(
            &format!("tf/{frame}"),
            kind,
            ["x", "y", "z", "qw", "qx", "qy", "qz"]
                .map(str::to_owned)
                .to_vec(),
        );
        stream.times = times;
        stream.values = values;
        Ok(stream)
    }
}

/// The pose of a chain's first frame in its ancestor at `t`: its edges (frame first)
/// composed from the ancestor down, the moving ones' samples taken from `moving` in chain
/// order (each with its cursor, [`interpolate`]), the static ones' last value.
fn compose(
    chain: &[&str],
    edges: &BTreeMap<String, Edge>,
    moving: &[Vec<(f64, Isometry3<f64>)>],
    cursors: &mut [usize],
    t: f64,
) -> Isometry3<f64> {
    let mut next_moving = moving.iter().zip(cursors.iter_mut());
    let transforms: Vec<Isometry3<f64>> = chain
        .iter()
        .map(|child| {
            let edge = &edges[*child];
            if edge.fixed {
                edge.samples[edge.samples.len() - 1].1
            } else {
                next_moving
                    .next()
                    .map_or(Isometry3::identity(), |(s, cursor)| {
                        interpolate(s, t, cursor)
                    })
            }
        })
        .collect();
    transforms
        .iter()
        .rev()
        .fold(Isometry3::identity(), |acc, x| acc * x)
}

/// The transform at `t` from samples sorted by time with `t` within their span: the sample
/// itself at its stamp, else the two about it interpolated. `cursor` is the number of
/// samples at or before the time asked for last, no later than `t`: it moves on from there,
/// so that a stream of ascending times walks the samples once instead of searching them
/// each time.
fn interpolate(samples: &[(f64, Isometry3<f64>)], t: f64, cursor: &mut usize) -> Isometry3<f64> {
    while *cursor < samples.len() && samples[*cursor].0 <= t {
        *cursor += 1;
    }
    let i = *cursor;
    if i == 0 {
        return samples[0].1;
    }
    let (t0, a) = samples[i - 1];
    if t0 == t || i == samples.len() {
        return a;
    }
    let (t1, b) = samples[i];
    let s = (t - t0) / (t1 - t0);
    let translation = a.translation.vector.lerp(&b.translation.vector, s);
    // nalgebra's slerp goes the shorter way round (q and −q are one rotation); it has no
    // answer only for two rotations half a turn apart, where `a` stands.
    let rotation = a
        .rotation
        .try_slerp(&b.rotation, s, 1e-12)
        .unwrap_or(a.rotation);
    Isometry3::from_parts(Translation3::from(translation), rotation)
}
