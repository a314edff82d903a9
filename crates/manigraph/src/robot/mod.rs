//! The robot interface: what a real robot driver, or the simulator, implements.
//!
//! A [`Robot`] is driven at its control period: the caller sets an [`ImpedanceTarget`] for
//! the end effector (a Cartesian force-position target) and a [`HandCommand`], calls
//! [`Robot::step`], and reads a [`SensorFrame`] of everything the robot measured during
//! that period. Replay, exploration and monitoring are written against this trait only.

pub mod recorded;

use nalgebra::{Isometry3, UnitQuaternion, Vector3};

/// Number of electrodes of a BioTac.
pub const ELECTRODES: usize = 19;
/// AC-pressure (vibration) samples in one 10 ms BioTac frame (2200 Hz).
pub const PAC_PER_FRAME: usize = 22;
/// Sampling rate of a BioTac's AC pressure (Hz).
pub const PAC_RATE: f64 = 2200.0;

/// A Cartesian impedance target for the end effector, in the world frame.
///
/// The controller pulls the tool towards `world_from_tool_target` with the given
/// stiffnesses and adds the feed-forward `force` (N): pushing on a surface is a target below
/// it, a force, or both.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpedanceTarget {
    /// Target pose of the tool (`world_from_tool`).
    pub world_from_tool_target: Isometry3<f64>,
    /// Feed-forward force on the tool (N, world frame).
    pub force: Vector3<f64>,
    /// Translational stiffness per world axis (N/m).
    pub stiffness: Vector3<f64>,
    /// Rotational stiffness (N·m/rad).
    pub rotational_stiffness: f64,
}

impl ImpedanceTarget {
    /// A target pose with a default stiffness of 1000 N/m and 20 N·m/rad and no
    /// feed-forward force.
    pub fn at(world_from_tool_target: Isometry3<f64>) -> Self {
        Self {
            world_from_tool_target,
            force: Vector3::zeros(),
            stiffness: Vector3::repeat(1000.0),
            rotational_stiffness: 20.0,
        }
    }
}

/// What the hand should do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HandCommand {
    /// Keep the fingers where they are.
    Hold,
    /// Close the fingers until each presses with at most `force` (N), the motor's limit.
    Close {
        /// Grip force limit (N).
        force: f64,
    },
    /// Open the fingers fully.
    Open,
}

/// One BioTac frame: 19 electrodes, DC pressure, temperatures once, 22 AC-pressure samples.
///
/// All values are raw 12-bit counts (0–4095). `pac[k]` was sampled at
/// `frame time − (21 − k) / 2200 s`: the frame closes with its last vibration sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BioTacFrame {
    /// Electrode impedances.
    pub electrodes: [u16; ELECTRODES],
    /// DC pressure.
    pub pdc: u16,
    /// AC temperature.
    pub tac: u16,
    /// DC temperature.
    pub tdc: u16,
    /// AC pressure samples, oldest first.
    pub pac: [u16; PAC_PER_FRAME],
}

/// State of the hand's fingers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandState {
    /// Distance between the fingertip pads (m).
    pub aperture: f64,
    /// Its rate of change (m/s), negative while closing.
    pub velocity: f64,
}

/// Everything the robot measured during one control period.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorFrame {
    /// Time at the end of the period (s).
    pub time: f64,
    /// Measured tool pose (`world_from_tool`).
    pub world_from_tool: Isometry3<f64>,
    /// Object pose from motion capture (`world_from_object`), when tracked.
    pub world_from_object: Option<Isometry3<f64>>,
    /// Wrist force/torque in the tool frame: Fx Fy Fz (N), Mx My Mz (N·m).
    pub wrench: [f64; 6],
    /// Hand state.
    pub hand: HandState,
    /// One frame per fingertip sensor.
    pub fingertips: Vec<BioTacFrame>,
}

/// A robot arm with a hand and tactile fingertips, driven one control period at a time.
///
/// A real driver implements it over its middleware; the simulator in `manigraph-sim`
/// implements it over a contact simulation.
pub trait Robot {
    /// What can go wrong talking to the robot.
    type Error: std::error::Error + Send + Sync + 'static;

    /// The control period (s).
    fn period(&self) -> f64;
    /// Sets the end-effector target, held until the next call.
    fn command(&mut self, target: &ImpedanceTarget) -> Result<(), Self::Error>;
    /// Sets the hand command, held until the next call.
    fn command_hand(&mut self, command: HandCommand) -> Result<(), Self::Error>;
    /// Runs one control period and returns what was measured during it.
    fn step(&mut self) -> Result<SensorFrame, Self::Error>;
}

/// A raw sensor count read back as a number: `Some` for a whole number from 0 to 65535,
/// the range of a [`BioTacFrame`]'s values.
///
/// ```
/// use manigraph::robot::sensor_count;
/// assert_eq!(sensor_count(2400.0), Some(2400));
/// assert_eq!(sensor_count(2400.5), None);
/// assert_eq!(sensor_count(-1.0), None);
/// ```
pub fn sensor_count(v: f64) -> Option<u16> {
    (v.fract() == 0.0 && (0.0..=f64::from(u16::MAX)).contains(&v)).then_some(v as u16)
}

/// A pose from a position and a rotation about the world z axis of a tool pointing down
/// (tool z along world −z): the convention of the shipped tasks.
///
/// ```
/// use manigraph::robot::downward_pose;
/// use nalgebra::Vector3;
/// let pose = downward_pose(Vector3::new(0.1, 0.0, 0.3), 0.0);
/// let tool_z = pose.rotation * Vector3::z();
/// assert!((tool_z.z + 1.0).abs() < 1e-12);
/// ```
pub fn downward_pose(position: Vector3<f64>, yaw: f64) -> Isometry3<f64> {
    let rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    Isometry3::from_parts(position.into(), rotation)
}
