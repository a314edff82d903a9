//! The simulated robot: a [`World`] and two [`BioTac`]s behind the [`Robot`] interface.

use std::convert::Infallible;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};

use manigraph::robot::{
    HandCommand, HandState, ImpedanceTarget, Robot, SensorFrame, downward_pose,
};

use crate::biotac::{BioTac, BioTacModel};
use crate::scene::Noise;
use crate::world::{ContactState, DT, FingertipLoad, ObjectState, PAIRS, World};

/// Shortest break between two contacts of a pair that the ground truth keeps (s).
pub const CONTACT_GAP: f64 = 0.03;

/// Physics steps per control period (10 ms at 1 kHz).
const SUBSTEPS: usize = 10;

/// A contact pair's on/off interval (s), half-open.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ContactInterval {
    /// Which pair, one of [`PAIRS`].
    pub pair: String,
    /// Onset (s).
    pub start: f64,
    /// Release (s), or the end of the recording.
    pub end: f64,
}

/// A simulated robot.
#[derive(Debug)]
pub struct SimRobot {
    world: World,
    tips: [BioTac; 2],
    noise: Noise,
    rng: StdRng,
    force_bias: Vector3<f64>,
    loads: [[FingertipLoad; 11]; 2],
    open: [Option<f64>; 5],
    /// Closed contact intervals so far.
    intervals: Vec<ContactInterval>,
    /// The contact state at each control step where it changed, with the time.
    states: Vec<(f64, ContactState)>,
}

impl SimRobot {
    /// A robot in `world` with sensors and noise drawn from `seed`.
    pub fn new(world: World, model: &BioTacModel, noise: Noise, seed: u64) -> Self {
        let mut rng = StdRng::seed_from_u64(seed);
        let bias = Normal::new(0.0, 0.2).map_or(Vector3::zeros(), |n| {
            Vector3::new(n.sample(&mut rng), n.sample(&mut rng), n.sample(&mut rng))
        });
        let tips = [
            BioTac::new(model.clone(), noise.clone(), seed ^ 0x7469_7030),
            BioTac::new(model.clone(), noise.clone(), seed ^ 0x7469_7031),
        ];
        let loads = [[world.loads[0]; 11], [world.loads[1]; 11]];
        Self {
            world,
            tips,
            noise,
            rng,
            force_bias: bias,
            loads,
            open: [None; 5],
            intervals: Vec::new(),
            states: Vec::new(),
        }
    }

    /// The simulated world (ground truth: never read by the teacher's decisions).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The contact state ([`World::contact_state`]) at the control step at or before time
    /// `t`, or `None` before the first step.
    pub fn contact_state_at(&self, t: f64) -> Option<ContactState> {
        let after = self.states.partition_point(|(time, _)| *time <= t);
        after.checked_sub(1).map(|i| self.states[i].1)
    }

    /// Contact intervals, the open ones closed at the current time. Breaks shorter than
    /// [`CONTACT_GAP`] (a peg rattling in its hole) are merged into one contact.
    pub fn contact_intervals(&self) -> Vec<ContactInterval> {
        let mut all = self.intervals.clone();
        for (i, start) in self.open.iter().enumerate() {
            if let Some(start) = start {
                all.push(ContactInterval {
                    pair: PAIRS[i].to_owned(),
                    start: *start,
                    end: self.world.time,
                });
            }
        }
        all.sort_by(|a, b| a.pair.cmp(&b.pair).then(a.start.total_cmp(&b.start)));
        let mut out: Vec<ContactInterval> = Vec::with_capacity(all.len());
        for interval in all {
            match out.last_mut() {
                Some(last)
                    if last.pair == interval.pair && interval.start - last.end < CONTACT_GAP =>
                {
                    last.end = last.end.max(interval.end);
                }
                _ => out.push(interval),
            }
        }
        out.sort_by(|a, b| a.start.total_cmp(&b.start).then(a.pair.cmp(&b.pair)));
        out
    }

    fn gauss(&mut self, sigma: f64) -> f64 {
        Normal::new(0.0, sigma.max(0.0)).map_or(0.0, |n| n.sample(&mut self.rng))
    }

    fn log_contacts(&mut self) {
        let t = self.world.time;
        for (i, &on) in self.world.contacts.iter().enumerate() {
            match (self.open[i], on) {
                (None, true) => self.open[i] = Some(t),
                (Some(start), false) => {
                    self.intervals.push(ContactInterval {
                        pair: PAIRS[i].to_owned(),
                        start,
                        end: t,
                    });
                    self.open[i] = None;
                }
                _ => {}
            }
        }
    }

    fn object_pose(&mut self) -> Isometry3<f64> {
        let (position, yaw) = match &self.world.object {
            ObjectState::Cylinder(c) => (c.position, c.yaw),
            ObjectState::Board(b) => (b.position, b.yaw),
            ObjectState::Screw(s) => (s.position, s.yaw),
        };
        let sp = self.noise.mocap_position;
        let noisy = position + self.gauss3(sp);
        let error = UnitQuaternion::from_scaled_axis(self.gauss3(self.noise.mocap_rotation));
        Isometry3::from_parts(
            Translation3::from(noisy),
            error * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
        )
    }

    /// Three independent draws of [`Self::gauss`].
    fn gauss3(&mut self, sigma: f64) -> Vector3<f64> {
        Vector3::new(self.gauss(sigma), self.gauss(sigma), self.gauss(sigma))
    }
}

/// Yaw of a tool orientation: the heading of its x axis in the world's xy plane.
pub fn yaw_of(rotation: &UnitQuaternion<f64>) -> f64 {
    let x = rotation * Vector3::x();
    x.y.atan2(x.x)
}

impl Robot for SimRobot {
    type Error = Infallible;

    fn period(&self) -> f64 {
        DT * SUBSTEPS as f64
    }

    fn command(&mut self, target: &ImpedanceTarget) -> Result<(), Infallible> {
        let pose = &target.world_from_tool_target;
        self.world.set_target(
            pose.translation.vector,
            yaw_of(&pose.rotation),
            target.force,
            target.stiffness,
            target.rotational_stiffness,
        );
        Ok(())
    }

    fn command_hand(&mut self, command: HandCommand) -> Result<(), Infallible> {
        self.world.set_hand(command);
        Ok(())
    }

    fn step(&mut self) -> Result<SensorFrame, Infallible> {
        for tip in 0..2 {
            self.loads[tip][0] = self.loads[tip][SUBSTEPS];
        }
        for k in 1..=SUBSTEPS {
            self.world.step();
            for tip in 0..2 {
                self.loads[tip][k] = self.world.loads[tip];
            }
            self.log_contacts();
        }
        let t = self.world.time;
        let state = self.world.contact_state();
        if self.states.last().is_none_or(|(_, last)| *last != state) {
            self.states.push((t, state));
        }
        let fingertips = vec![
            self.tips[0].frame(t, &self.loads[0]),
            self.tips[1].frame(t, &self.loads[1]),
        ];
        let sp = self.noise.tool_position;
        let measured = self.world.position + self.gauss3(sp);
        let mut world_from_tool = downward_pose(measured, self.world.yaw);
        let error = UnitQuaternion::from_scaled_axis(self.gauss3(self.noise.tool_rotation));
        world_from_tool.rotation = error * world_from_tool.rotation;
        let tool_from_world = world_from_tool.rotation.inverse();
        let force = tool_from_world * self.world.external_force;
        let torque = tool_from_world * self.world.external_torque;
        let (sf, st) = (self.noise.force, self.noise.torque);
        let bias = tool_from_world * self.force_bias;
        let wrench = [
            force.x + bias.x + self.gauss(sf),
            force.y + bias.y + self.gauss(sf),
            force.z + bias.z + self.gauss(sf),
            torque.x + self.gauss(st),
            torque.y + self.gauss(st),
            torque.z + self.gauss(st),
        ];
        let world_from_object = Some(self.object_pose());
        Ok(SensorFrame {
            time: t,
            world_from_tool,
            world_from_object,
            wrench,
            hand: HandState {
                aperture: self.world.aperture + self.gauss(self.noise.hand_aperture),
                velocity: self.world.aperture_velocity + self.gauss(self.noise.hand_aperture),
            },
            fingertips,
        })
    }
}
