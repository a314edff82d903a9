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

use crate::explore::Exploration;
use crate::robot::{HandCommand, ImpedanceTarget, Robot, SensorFrame};
use crate::skills::{GoalFrame, SkillGraph, mean_orientation};
use nalgebra::{Isometry3, Translation3, Vector3};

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
