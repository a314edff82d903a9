//! The scripted teacher: executes a scene's steps on a [`Robot`], with human-like
//! variability (speed, pauses, path wander, goal error), deciding only from what the robot
//! measures.

use nalgebra::{Rotation3, Vector3};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal};

use manigraph::robot::{HandCommand, ImpedanceTarget, Robot, SensorFrame, downward_pose};

use crate::robot::yaw_of;
use crate::scene::{Action, Frame, Scene, Step, TeacherStyle, Until};
use crate::world::shortest_turn;

/// Default translational stiffness (N/m).
const STIFFNESS: f64 = 1000.0;
/// Sideways stiffness while inserting compliantly (N/m).
const COMPLIANT: f64 = 300.0;
/// Time the teacher holds still after a contact or a hand motion (s).
const SETTLE: f64 = 0.3;

/// One executed primitive: its name and interval (s), half-open.
///
/// The interval runs from the teacher's first command of the step to the first command of
/// the next one, so it ends with the teacher's pause before the next step; `reached` is
/// when the step's own actions were done, the sensory event it ends in (the moment the
/// pause begins).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PrimitiveInterval {
    /// The step's name.
    pub name: String,
    /// Start (s).
    pub start: f64,
    /// End (s).
    pub end: f64,
    /// When the step's actions were done (s), in `[start, end]`.
    pub reached: f64,
}

/// How an execution deviates from a clean demonstration.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Deviation {
    /// Error of the believed object position (m, world).
    pub position_error: Vector3<f64>,
    /// Error of the believed object yaw (rad).
    pub yaw_error: f64,
    /// Offsets of named steps' targets (m, object frame).
    pub step_offsets: Vec<(String, Vector3<f64>)>,
    /// Steps left out.
    pub skip_steps: Vec<String>,
}

/// The teacher.
#[derive(Debug)]
pub struct Teacher {
    style: TeacherStyle,
    time_limit: f64,
    object_position: Vector3<f64>,
    object_yaw: f64,
    deviation: Deviation,
    rng: StdRng,
    target_position: Vector3<f64>,
    target_yaw: f64,
    force: Vector3<f64>,
    stiffness: Vector3<f64>,
    last: Option<SensorFrame>,
    tare: Vector3<f64>,
    step_offset: Vector3<f64>,
    speed_factor: f64,
}

fn normal(rng: &mut StdRng, sigma: f64) -> f64 {
    Normal::new(0.0, sigma.max(0.0)).map_or(0.0, |n| n.sample(rng))
}

impl Teacher {
    /// A teacher who believes the object is at `object_position`/`object_yaw` plus the
    /// deviation's errors, with variability drawn from `seed`.
    pub fn new(
        scene: &Scene,
        object_position: Vector3<f64>,
        object_yaw: f64,
        deviation: Deviation,
        seed: u64,
    ) -> Self {
        Self {
            style: scene.teacher.clone(),
            time_limit: scene.time_limit,
            object_position: object_position + deviation.position_error,
            object_yaw: object_yaw + deviation.yaw_error,
            deviation,
            rng: StdRng::seed_from_u64(seed),
            target_position: Vector3::zeros(),
            target_yaw: 0.0,
            force: Vector3::zeros(),
            stiffness: Vector3::repeat(STIFFNESS),
            last: None,
            tare: Vector3::zeros(),
            step_offset: Vector3::zeros(),
            speed_factor: 1.0,
        }
    }

    fn out_of_time(&self) -> bool {
        self.last
            .as_ref()
            .is_some_and(|f| f.time >= self.time_limit)
    }

    fn measured_position(&self) -> Vector3<f64> {
        self.last.as_ref().map_or(self.target_position, |f| {
            f.world_from_tool.translation.vector
        })
    }

    /// External force on the tool in the world frame, as measured.
    fn measured_force(&self) -> Vector3<f64> {
        self.last.as_ref().map_or(Vector3::zeros(), |f| {
            f.world_from_tool.rotation * Vector3::new(f.wrench[0], f.wrench[1], f.wrench[2])
        })
    }

    fn to_world(&self, frame: Frame, v: [f64; 3], is_point: bool) -> Vector3<f64> {
        let v = Vector3::from(v);
        match frame {
            Frame::World => v,
            Frame::Object => {
                let r = Rotation3::from_axis_angle(&Vector3::z_axis(), self.object_yaw);
                if is_point {
                    self.object_position + r * (v + self.step_offset)
                } else {
                    r * v
                }
            }
        }
    }

    fn tick<R: Robot>(
        &mut self,
        robot: &mut R,
        frames: &mut Vec<SensorFrame>,
    ) -> Result<(), R::Error> {
        let target = ImpedanceTarget {
            world_from_tool_target: downward_pose(self.target_position, self.target_yaw),
            force: self.force,
            stiffness: self.stiffness,
            rotational_stiffness: 20.0,
        };
        robot.command(&target)?;
        let frame = robot.step()?;
        frames.push(frame.clone());
        self.last = Some(frame);
        Ok(())
    }

    fn hold<R: Robot>(
        &mut self,
        robot: &mut R,
        frames: &mut Vec<SensorFrame>,
        duration: f64,
    ) -> Result<(), R::Error> {
        let n = (duration / robot.period()).round() as usize;
        for _ in 0..n {
            self.tick(robot, frames)?;
        }
        Ok(())
    }

    /// Stops where the tool is: position control at the measured pose, no force.
    fn stop_here(&mut self) {
        self.target_position = self.measured_position();
        self.force = Vector3::zeros();
        self.stiffness = Vector3::repeat(STIFFNESS);
    }

    /// Runs every step of `scene` on `robot`, appending what it measured to `frames`, and
    /// returns the primitives' intervals.
    pub fn demonstrate<R: Robot>(
        &mut self,
        scene: &Scene,
        robot: &mut R,
        frames: &mut Vec<SensorFrame>,
    ) -> Result<Vec<PrimitiveInterval>, R::Error> {
        robot.command_hand(HandCommand::Hold)?;
        // First reading, holding the robot's own target: where the tool starts.
        let first = robot.step()?;
        frames.push(first.clone());
        self.last = Some(first);
        self.target_position = self.measured_position();
        self.target_yaw = self
            .last
            .as_ref()
            .map_or(0.0, |f| yaw_of(&f.world_from_tool.rotation));
        let mut intervals: Vec<PrimitiveInterval> = Vec::new();
        for (i, step) in scene.steps.iter().enumerate() {
            if self.deviation.skip_steps.contains(&step.name) {
                continue;
            }
            if i > 0 {
                let pause = self.rng.random_range(0.0..=self.style.pause_max.max(0.0));
                self.hold(robot, frames, pause)?;
            }
            let start = if intervals.is_empty() {
                0.0
            } else {
                self.last.as_ref().map_or(0.0, |f| f.time)
            };
            if let Some(previous) = intervals.last_mut() {
                previous.end = start;
            }
            intervals.push(PrimitiveInterval {
                name: step.name.clone(),
                start,
                end: start,
                reached: start,
            });
            self.run_step(step, robot, frames)?;
            if let Some(current) = intervals.last_mut() {
                current.reached = self.last.as_ref().map_or(start, |f| f.time);
            }
            if self.out_of_time() {
                break;
            }
        }
        self.hold(robot, frames, 0.5)?;
        let end = self.last.as_ref().map_or(0.0, |f| f.time);
        if let Some(last) = intervals.last_mut() {
            last.end = end;
        }
        Ok(intervals)
    }

    fn run_step<R: Robot>(
        &mut self,
        step: &Step,
        robot: &mut R,
        frames: &mut Vec<SensorFrame>,
    ) -> Result<(), R::Error> {
        self.speed_factor = normal(&mut self.rng, self.style.speed_spread).exp();
        self.step_offset = self
            .deviation
            .step_offsets
            .iter()
            .filter(|(name, _)| name == &step.name)
            .map(|(_, v)| *v)
            .sum();
        for action in &step.actions {
            if self.out_of_time() {
                break;
            }
            self.run_action(action, robot, frames)?;
        }
        Ok(())
    }

    fn run_action<R: Robot>(
        &mut self,
        action: &Action,
        robot: &mut R,
        frames: &mut Vec<SensorFrame>,
    ) -> Result<(), R::Error> {
        let period = robot.period();
        match *action {
            Action::MoveTo {
                frame,
                position,
                yaw,
                speed,
                force_limit,
            } => {
                let noise = self.style.goal_noise;
                let goal = self.to_world(frame, position, true)
                    + Vector3::new(
                        normal(&mut self.rng, noise),
                        normal(&mut self.rng, noise),
                        normal(&mut self.rng, noise),
                    );
                let goal_yaw = match frame {
                    Frame::Object => self.object_yaw + yaw,
                    Frame::World => yaw,
                };
                self.free_motion(robot, frames, goal, goal_yaw, speed, 0.0, force_limit)?;
            }
            Action::MoveBy {
                offset,
                speed,
                press,
            } => {
                let goal = self.target_position + Vector3::from(offset);
                let yaw = self.target_yaw;
                self.free_motion(robot, frames, goal, yaw, speed, press, f64::INFINITY)?;
            }
            Action::UntilContact {
                frame,
                direction,
                speed,
                threshold,
                press,
                max_distance,
            } => {
                let dir = self.to_world(frame, direction, false).normalize();
                self.tare = self.measured_force();
                let start = self.measured_position();
                let v = speed * self.speed_factor;
                self.target_position = start;
                loop {
                    self.target_position += dir * v * period;
                    self.tick(robot, frames)?;
                    let against = -(self.measured_force() - self.tare).dot(&dir);
                    let travelled = (self.target_position - start).dot(&dir);
                    if against > threshold || travelled > max_distance || self.out_of_time() {
                        break;
                    }
                }
                self.target_position = self.measured_position() + dir * (press / STIFFNESS);
                self.hold(robot, frames, SETTLE)?;
            }
            Action::Slide {
                frame,
                direction,
                speed,
                press,
                until,
                max_distance,
            } => {
                let mut dir = self.to_world(frame, direction, false);
                dir.z = 0.0;
                let dir = dir.normalize();
                self.tare = self.measured_force();
                let start = self.measured_position();
                let v = speed * self.speed_factor;
                self.target_position = start;
                self.stiffness = Vector3::new(STIFFNESS, STIFFNESS, 0.0);
                self.force = Vector3::new(0.0, 0.0, -press);
                loop {
                    self.target_position += dir * v * period;
                    self.tick(robot, frames)?;
                    let now = self.measured_position();
                    let done = match until {
                        Until::Drop(d) => start.z - now.z > d,
                        Until::Contact(f) => -(self.measured_force() - self.tare).dot(&dir) > f,
                    };
                    let travelled = (self.target_position - start).dot(&dir);
                    if done || travelled > max_distance || self.out_of_time() {
                        break;
                    }
                }
                self.stop_here();
                self.hold(robot, frames, 0.1)?;
            }
            Action::Close { force } => {
                robot.command_hand(HandCommand::Close { force })?;
                self.wait_for_hand(robot, frames)?;
            }
            Action::Open => {
                robot.command_hand(HandCommand::Open)?;
                self.wait_for_hand(robot, frames)?;
            }
            Action::Twist {
                angle,
                speed,
                press,
            } => {
                let v = speed * self.speed_factor;
                let n = (angle.abs() / v / period).ceil().max(1.0) as usize;
                let start = self.target_yaw;
                // Press only when touching something; in the air, hold the height.
                let touching = self.measured_force().z > 1.0;
                if touching {
                    self.stiffness = Vector3::new(STIFFNESS, STIFFNESS, 0.0);
                    self.force = Vector3::new(0.0, 0.0, -press);
                } else {
                    self.stop_here();
                }
                for k in 1..=n {
                    self.target_yaw = start + angle * k as f64 / n as f64;
                    self.tick(robot, frames)?;
                }
                self.hold(robot, frames, SETTLE)?;
            }
            Action::Wait { duration } => self.hold(robot, frames, duration)?,
        }
        Ok(())
    }

    /// A minimum-jerk motion with sideways wander, stopping early on a large force.
    #[allow(clippy::too_many_arguments)]
    fn free_motion<R: Robot>(
        &mut self,
        robot: &mut R,
        frames: &mut Vec<SensorFrame>,
        goal: Vector3<f64>,
        goal_yaw: f64,
        speed: f64,
        press: f64,
        force_limit: f64,
    ) -> Result<(), R::Error> {
        let start = self.target_position;
        let start_yaw = self.target_yaw;
        let pi = std::f64::consts::PI;
        let dyaw = shortest_turn(start_yaw, goal_yaw);
        let path = goal - start;
        let v = speed * self.speed_factor;
        let duration = (path.norm() / v).max(dyaw.abs() / 1.0).max(0.2);
        let n = (duration / robot.period()).ceil() as usize;
        // Sideways wander, zero at both ends.
        let side = {
            let t = if path.norm() > 1e-9 {
                path.normalize()
            } else {
                Vector3::x()
            };
            let mut s = t.cross(&Vector3::z());
            if s.norm() < 1e-6 {
                s = t.cross(&Vector3::x());
            }
            s.normalize()
        };
        let a1 = normal(&mut self.rng, self.style.path_noise);
        let a2 = normal(&mut self.rng, 0.5 * self.style.path_noise);
        self.tare = self.measured_force();
        if press > 0.0 {
            self.stiffness = Vector3::new(COMPLIANT, COMPLIANT, STIFFNESS);
            self.force = Vector3::new(0.0, 0.0, -press);
        } else {
            self.stiffness = Vector3::repeat(STIFFNESS);
            self.force = Vector3::zeros();
        }
        for k in 1..=n {
            let tau = k as f64 / n as f64;
            let s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
            let wander = a1 * (pi * tau).sin() + a2 * (2.0 * pi * tau).sin();
            self.target_position = start + path * s + side * wander;
            self.target_yaw = start_yaw + dyaw * s;
            self.tick(robot, frames)?;
            if (self.measured_force() - self.tare).norm() > force_limit || self.out_of_time() {
                self.stop_here();
                break;
            }
        }
        Ok(())
    }

    fn wait_for_hand<R: Robot>(
        &mut self,
        robot: &mut R,
        frames: &mut Vec<SensorFrame>,
    ) -> Result<(), R::Error> {
        let period = robot.period();
        let mut still = 0;
        let mut elapsed = 0.0;
        while elapsed < 3.0 {
            self.tick(robot, frames)?;
            elapsed += period;
            let moving = self
                .last
                .as_ref()
                .is_some_and(|f| f.hand.velocity.abs() > 1e-4);
            still = if moving { 0 } else { still + 1 };
            if elapsed > 0.1 && still >= 5 {
                break;
            }
        }
        self.hold(robot, frames, SETTLE)
    }
}
