//! Replaying skills on a robot: each skill a force-position controller towards its goal
//! (Su et al. 2018, Sec. III-D), an exploration after each.
//!
//! A skill's target is the goal pose of its node — in the world, or in the frame of the
//! object's pose as measured when the replay starts ([`GoalFrame::ObjectStart`]) — reached
//! along a minimum-jerk path over the skill's mean duration, with the negated goal wrench
//! fed forward (the force the demonstrations pressed with, or the weight they carried),
//! the hand driven towards the goal aperture from the skill's start (closing until the
//! grip force, or opening; waited for after the motion), then a settling hold. After each
//! skill [`Exploration`] runs if given, about the goal pose with the skill's force still
//! fed forward, and the frames of both are returned.

use crate::explore::{ArmStop, Exploration, TactileSignature, TipRest};
use crate::robot::recorded::{
    RecordedError, SAME_TIME, frames_from_recording, frames_to_recording, pose,
};
use crate::robot::{HandCommand, ImpedanceTarget, Robot, SensorFrame};
use crate::signals::{Recording, Stream, StreamKind};
use crate::skills::{GoalFrame, SkillGraph, mean_orientation};
use nalgebra::{Isometry3, Quaternion, Translation3, Vector3};

/// Settings of a replay.
#[derive(Debug, Clone, PartialEq)]
pub struct Replay {
    /// Exploration after each skill (default: [`Exploration::default`]); `None` for none.
    pub exploration: Option<Exploration>,
    /// Translational stiffness of the controller (N/m, default 1000).
    pub stiffness: f64,
    /// Rotational stiffness (N·m/rad, default 20).
    pub rotational_stiffness: f64,
    /// Grip force limit when the hand closes (N, default 5).
    pub grip_force: f64,
    /// The hand closes (opens) when the goal aperture is this much below (above) the
    /// current one (m, default 1 cm).
    pub aperture_margin: f64,
    /// Shortest motion (s, default 0.3).
    pub min_duration: f64,
    /// Hold after each skill before exploring (s, default 0.3).
    pub settle: f64,
    /// Longest wait after the motion for the hand to stop moving (s, default 3).
    pub hand_timeout: f64,
}

impl Default for Replay {
    fn default() -> Self {
        Self {
            exploration: Some(Exploration::default()),
            stiffness: 1000.0,
            rotational_stiffness: 20.0,
            grip_force: 5.0,
            aperture_margin: 0.01,
            min_duration: 0.3,
            settle: 0.3,
            hand_timeout: 3.0,
        }
    }
}

/// One replayed skill.
#[derive(Debug, Clone, PartialEq)]
pub struct SkillRun {
    /// The skill (node id).
    pub skill: usize,
    /// Frames measured while it ran (motion, hand, settling).
    pub frames: Vec<SensorFrame>,
    /// Frames measured during the exploration after it (empty without one).
    pub exploration: Vec<SensorFrame>,
    /// The pose the skill was sent to (world frame, `world_from_tool`): where it would have
    /// ended had nothing stopped it.
    pub goal: Isometry3<f64>,
}

/// What can go wrong in a replay.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError<E: std::error::Error + 'static> {
    /// The robot failed.
    #[error("robot: {0}")]
    Robot(#[source] E),
    /// The traversal names a skill the graph does not have.
    #[error("skill {0} is not in the skill graph ({1} skills)")]
    UnknownSkill(usize, usize),
    /// The goals are in the object's frame and the robot measures no object pose.
    #[error(
        "the skill graph's goals are in the object's frame, and the robot reports no object pose"
    )]
    NoObjectPose,
}

/// Frames averaged for the object's starting pose.
const OBJECT_FRAMES: usize = 20;

impl Replay {
    /// Replays `traversal` (skill ids of `graph`, in order) on `robot` from where it is.
    pub fn run<R: Robot>(
        &self,
        robot: &mut R,
        graph: &SkillGraph,
        traversal: &[usize],
    ) -> Result<Vec<SkillRun>, ReplayError<R::Error>> {
        self.run_with_offsets(robot, graph, traversal, &[])
    }

    /// Like [`Replay::run`], with the goal of each traversal step named in `offsets`
    /// displaced by its vector (m, in the frame of the graph's goals; summed if a step is
    /// named twice): pose errors injected into skills.
    pub fn run_with_offsets<R: Robot>(
        &self,
        robot: &mut R,
        graph: &SkillGraph,
        traversal: &[usize],
        offsets: &[(usize, Vector3<f64>)],
    ) -> Result<Vec<SkillRun>, ReplayError<R::Error>> {
        if let Some(&bad) = traversal.iter().find(|&&s| s >= graph.nodes.len()) {
            return Err(ReplayError::UnknownSkill(bad, graph.nodes.len()));
        }
        let period = robot.period();
        robot
            .command_hand(HandCommand::Hold)
            .map_err(ReplayError::Robot)?;
        // Where things are: a few frames held still.
        let mut start = Vec::with_capacity(OBJECT_FRAMES);
        for _ in 0..OBJECT_FRAMES {
            start.push(robot.step().map_err(ReplayError::Robot)?);
        }
        let task_frame = match graph.frame {
            GoalFrame::World => Isometry3::identity(),
            GoalFrame::ObjectStart => object_pose(&start).ok_or(ReplayError::NoObjectPose)?,
        };
        let mut last = start.last().cloned().ok_or(ReplayError::NoObjectPose)?;
        let mut target_pose = last.world_from_tool;
        let mut runs = Vec::with_capacity(traversal.len());
        for (step, &skill) in traversal.iter().enumerate() {
            let node = &graph.nodes[skill];
            let offset: Vector3<f64> = offsets
                .iter()
                .filter(|(at, _)| *at == step)
                .map(|(_, d)| d)
                .sum();
            let goal = task_frame
                * Isometry3::from_parts(
                    Translation3::from(Vector3::from(node.goal_pose.position) + offset),
                    node.goal_pose.orientation,
                );
            let force = node.goal_wrench.as_ref().map_or(Vector3::zeros(), |w| {
                // The wrench is the world's force on the tool, in the tool frame at the goal:
                // feeding its opposite forward presses (or carries) as the demonstrations did.
                -(goal.rotation * Vector3::new(w.mean[0], w.mean[1], w.mean[2]))
            });
            let mut frames = Vec::new();
            let duration = node.duration.max(self.min_duration);
            let n = (duration / period).ceil().max(1.0) as usize;
            let from = target_pose;
            // The hand moves with the arm, from the start of the skill, as the
            // demonstrations' fingers start to close when the skill does.
            let hand = node
                .goal_aperture
                .and_then(|aperture| self.hand_command(aperture, last.hand.aperture));
            if let Some(command) = hand {
                robot.command_hand(command).map_err(ReplayError::Robot)?;
            }
            for k in 1..=n {
                let tau = k as f64 / n as f64;
                let s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
                let pose = from.lerp_slerp(&goal, s);
                robot
                    .command(&self.target(pose, force * s))
                    .map_err(ReplayError::Robot)?;
                last = robot.step().map_err(ReplayError::Robot)?;
                frames.push(last.clone());
            }
            target_pose = goal;
            if hand.is_some() {
                // Until the hand has stopped (at the grip force, or open).
                let mut still = 0;
                let mut waited = 0.0;
                while waited < self.hand_timeout && (waited < 0.1 || still < 5) {
                    last = robot.step().map_err(ReplayError::Robot)?;
                    frames.push(last.clone());
                    waited += period;
                    still = if last.hand.velocity.abs() > 1e-4 {
                        0
                    } else {
                        still + 1
                    };
                }
                robot
                    .command_hand(HandCommand::Hold)
                    .map_err(ReplayError::Robot)?;
            }
            for _ in 0..(self.settle / period).round() as usize {
                last = robot.step().map_err(ReplayError::Robot)?;
                frames.push(last.clone());
            }
            let exploration = match &self.exploration {
                Some(e) => {
                    let explored = e.run(robot, &goal, force).map_err(ReplayError::Robot)?;
                    // Back to the skill's target with its force.
                    robot
                        .command(&self.target(goal, force))
                        .map_err(ReplayError::Robot)?;
                    explored
                }
                None => Vec::new(),
            };
            if let Some(f) = exploration.last() {
                last = f.clone();
            }
            runs.push(SkillRun {
                skill,
                frames,
                exploration,
                goal,
            });
        }
        Ok(runs)
    }

    /// Closing (opening) when the goal aperture is `aperture_margin` below (above) the
    /// current one.
    fn hand_command(&self, goal: f64, current: f64) -> Option<HandCommand> {
        if goal < current - self.aperture_margin {
            Some(HandCommand::Close {
                force: self.grip_force,
            })
        } else if goal > current + self.aperture_margin {
            Some(HandCommand::Open)
        } else {
            None
        }
    }

    fn target(&self, pose: Isometry3<f64>, force: Vector3<f64>) -> ImpedanceTarget {
        ImpedanceTarget {
            world_from_tool_target: pose,
            force,
            stiffness: Vector3::repeat(self.stiffness),
            rotational_stiffness: self.rotational_stiffness,
        }
    }
}

/// The mean object pose of `frames` (mean position, rotation mean), if every frame has one.
fn object_pose(frames: &[SensorFrame]) -> Option<Isometry3<f64>> {
    let poses: Vec<Isometry3<f64>> = frames
        .iter()
        .map(|f| f.world_from_object)
        .collect::<Option<_>>()?;
    let n = poses.len() as f64;
    let position = poses
        .iter()
        .fold(Vector3::zeros(), |a, p| a + p.translation.vector / n);
    let rotation = mean_orientation(&poses.iter().map(|p| p.rotation).collect::<Vec<_>>())?;
    Some(Isometry3::from_parts(
        Translation3::from(position),
        rotation,
    ))
}

/// The stream of a recorded execution that says when each skill began and when its
/// exploration did: one row at the first frame of each skill's motion (phase 0) and one at
/// the first frame of its exploration (phase 1), each with the skill and the goal pose it
/// was sent to (x y z m, qw qx qy qz).
pub const SKILL_EVENTS: &str = "manigraph/skills";

/// Channels of [`SKILL_EVENTS`].
pub const SKILL_EVENT_CHANNELS: [&str; 9] = [
    "skill", "phase", "goal_x", "goal_y", "goal_z", "goal_qw", "goal_qx", "goal_qy", "goal_qz",
];

/// Frames at the start of an execution — the first skill's first, before any contact —
/// whose mean is each fingertip's rest ([`TipRest`]).
pub const REST_FRAMES: usize = 20;

impl SkillRun {
    /// A recording of `runs` in order (a replay, as [`Replay::run`] returns it): their
    /// frames and explorations as [`frames_to_recording`] writes them, and the
    /// [`SKILL_EVENTS`] stream. [`SkillRun::from_recording`] reads it back.
    pub fn to_recording(runs: &[SkillRun]) -> Recording {
        let frames: Vec<SensorFrame> = runs
            .iter()
            .flat_map(|r| r.frames.iter().chain(&r.exploration).cloned())
            .collect();
        let mut recording = frames_to_recording(&frames);
        let mut events = Stream::empty(
            SKILL_EVENTS,
            StreamKind::Other,
            SKILL_EVENT_CHANNELS
                .iter()
                .map(|c| (*c).to_owned())
                .collect(),
        );
        for r in runs {
            let p = r.goal.translation.vector;
            let q = r.goal.rotation.quaternion();
            for (phase, first) in [(0.0, r.frames.first()), (1.0, r.exploration.first())] {
                if let Some(f) = first {
                    events.times.push(f.time);
                    events.values.extend_from_slice(&[
                        r.skill as f64,
                        phase,
                        p.x,
                        p.y,
                        p.z,
                        q.w,
                        q.i,
                        q.j,
                        q.k,
                    ]);
                }
            }
        }
        recording.streams.push(events);
        recording
    }

    /// The skill runs of a recorded execution: its frames ([`frames_from_recording`]) cut
    /// where its [`SKILL_EVENTS`] say, each skill's motion from its start to its
    /// exploration's (or the next skill's) start, and its exploration the
    /// `exploration_frames` frames from there ([`Exploration::frames`]). An error names the
    /// stream and the event at fault.
    ///
    /// ```
    /// use manigraph::replay::SkillRun;
    /// use manigraph::robot::{BioTacFrame, HandState, SensorFrame, ELECTRODES, PAC_PER_FRAME};
    /// use nalgebra::Isometry3;
    /// let frame = |i: usize| SensorFrame {
    ///     time: 0.01 * (i + 1) as f64,
    ///     world_from_tool: Isometry3::translation(0.001 * i as f64, 0.0, 0.3),
    ///     world_from_object: None,
    ///     wrench: [0.0; 6],
    ///     hand: HandState { aperture: 0.05, velocity: 0.0 },
    ///     fingertips: vec![BioTacFrame {
    ///         electrodes: [3000; ELECTRODES], pdc: 2400, tac: 0, tdc: 0, pac: [2048; PAC_PER_FRAME],
    ///     }],
    /// };
    /// // Two skills, each 5 frames of motion and an exploration of 3.
    /// let runs: Vec<SkillRun> = (0..2)
    ///     .map(|k| SkillRun {
    ///         skill: k,
    ///         frames: (8 * k..8 * k + 5).map(frame).collect(),
    ///         exploration: (8 * k + 5..8 * k + 8).map(frame).collect(),
    ///         goal: Isometry3::translation(0.01 * k as f64, 0.0, 0.3),
    ///     })
    ///     .collect();
    /// let back = SkillRun::from_recording(&SkillRun::to_recording(&runs), 3).unwrap();
    /// assert_eq!(back.len(), 2);
    /// assert_eq!(back[1].frames.len(), 5);
    /// assert_eq!(back[1].exploration, runs[1].exploration);
    /// assert!((back[1].goal.translation.x - 0.01).abs() < 1e-12);
    /// ```
    pub fn from_recording(
        recording: &Recording,
        exploration_frames: usize,
    ) -> Result<Vec<SkillRun>, RecordedError> {
        let bad = |message: String| RecordedError {
            stream: SKILL_EVENTS.to_owned(),
            message,
        };
        let events = recording
            .streams
            .iter()
            .find(|s| s.name == SKILL_EVENTS)
            .ok_or_else(|| bad("missing: the recording says nothing of its skills".into()))?;
        if events.dim() != SKILL_EVENT_CHANNELS.len() {
            return Err(bad(format!(
                "{} channels, expected {}",
                events.dim(),
                SKILL_EVENT_CHANNELS.join(" ")
            )));
        }
        let frames = frames_from_recording(recording)?;
        let index_at = |t: f64, k: usize| {
            let i = frames.partition_point(|f| f.time < t - SAME_TIME);
            match frames.get(i) {
                Some(f) if (f.time - t).abs() <= SAME_TIME => Ok(i),
                _ => Err(bad(format!("event {k} at {t} s: no frame at that time"))),
            }
        };
        // (skill, goal, start frame, exploration's first frame) per skill.
        let mut skills: Vec<(usize, Isometry3<f64>, usize, Option<usize>)> = Vec::new();
        for k in 0..events.times.len() {
            let row = events.row(k);
            let (skill, phase) = (row[0], row[1]);
            if !(skill >= 0.0 && skill.fract() == 0.0) {
                return Err(bad(format!("event {k}: skill {skill} is not a skill id")));
            }
            let skill = skill as usize;
            if (Quaternion::new(row[5], row[6], row[7], row[8]).norm() - 1.0).abs() > 1e-6 {
                return Err(bad(format!(
                    "event {k}: the goal's quaternion is not a unit one"
                )));
            }
            let goal = pose(&row[2..]);
            let at = index_at(events.times[k], k)?;
            match (phase, skills.last_mut()) {
                (0.0, _) => skills.push((skill, goal, at, None)),
                (1.0, Some(last)) if last.0 == skill && last.3.is_none() => last.3 = Some(at),
                (1.0, _) => {
                    return Err(bad(format!(
                        "event {k}: an exploration of skill {skill} that did not just run"
                    )));
                }
                _ => return Err(bad(format!("event {k}: phase {phase} is not 0 or 1"))),
            }
        }
        let mut runs = Vec::with_capacity(skills.len());
        for (n, &(skill, goal, start, explored)) in skills.iter().enumerate() {
            let next = skills.get(n + 1).map_or(frames.len(), |s| s.2);
            let motion_end = explored.unwrap_or(next);
            if start >= motion_end {
                return Err(bad(format!(
                    "skill {n} (id {skill}) has no frames of motion"
                )));
            }
            let exploration = match explored {
                Some(e) if e + exploration_frames <= next => {
                    frames[e..e + exploration_frames].to_vec()
                }
                Some(e) => {
                    return Err(bad(format!(
                        "skill {n} (id {skill}): the exploration from {} s has {} frames, \
                         expected {exploration_frames}",
                        frames[e].time,
                        next - e
                    )));
                }
                None => Vec::new(),
            };
            runs.push(SkillRun {
                skill,
                frames: frames[start..motion_end].to_vec(),
                exploration,
                goal,
            });
        }
        Ok(runs)
    }
}

/// What the monitor is given for one executed skill.
#[derive(Debug, Clone, PartialEq)]
pub struct Monitored {
    /// The skill.
    pub skill: usize,
    /// The tactile signature of its exploration (`None` without one, or when its frames
    /// make none).
    pub signature: Option<TactileSignature>,
    /// Where the arm stopped against its goal: the last frame of its motion.
    pub stop: Option<ArmStop>,
}

/// What the monitor is given for each skill of a replay, `exploration` run after each at
/// control period `period` (s): the signature of its exploration against the fingertips'
/// rest (the first [`REST_FRAMES`] frames of the first skill) and where the arm stopped.
/// The same for a replay on a robot and for one read back from its recording.
pub fn monitored(runs: &[SkillRun], exploration: &Exploration, period: f64) -> Vec<Monitored> {
    let rest = runs
        .first()
        .map(|r| TipRest::from_frames(&r.frames[..REST_FRAMES.min(r.frames.len())]))
        .unwrap_or_default();
    runs.iter()
        .map(|r| Monitored {
            skill: r.skill,
            signature: TactileSignature::from_exploration(
                exploration,
                period,
                &r.exploration,
                &rest,
            ),
            stop: r
                .frames
                .last()
                .map(|f| ArmStop::between(&r.goal, &f.world_from_tool)),
        })
        .collect()
}

/// What the monitor is given for each skill of a recorded execution
/// ([`SkillRun::from_recording`], then [`monitored`]), each skill explored with
/// `exploration` at the control period of the recording's tool pose stream.
pub fn monitored_recording(
    recording: &Recording,
    exploration: &Exploration,
) -> Result<Vec<Monitored>, RecordedError> {
    let period = recording
        .stream(StreamKind::Pose)
        .and_then(|s| s.rate())
        .map(|rate| 1.0 / rate)
        .ok_or_else(|| RecordedError {
            stream: "tool pose".into(),
            message: "no pose stream of two or more samples: no control period".into(),
        })?;
    let runs = SkillRun::from_recording(recording, exploration.frames(period))?;
    Ok(monitored(&runs, exploration, period))
}
