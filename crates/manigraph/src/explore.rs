//! Exploratory movements at the end of a skill and the tactile signature they leave
//! (Su et al. 2018, Sec. III-D).
//!
//! After a skill, the robot moves its end effector ±5 mm along each of the tool's three axes
//! and turns it ±5° about the palm normal (the tool's z axis), returning to where it was
//! after each movement, while the hand holds. How the fingertips answer — electrodes
//! pressed or relieved, pressure rising or not, vibration from slip — tells a held object
//! from empty fingers, a peg in its hole from one on the rim. [`Exploration::run`] drives a
//! [`Robot`]; [`TactileSignature::from_exploration`] turns what it measured into a fixed-length
//! vector per execution. [`ArmStop`] is where the skill's motion stopped against its goal,
//! which the monitor checks beside the touch.

use crate::robot::{
    ELECTRODES, HandCommand, ImpedanceTarget, PAC_PER_FRAME, PAC_RATE, Robot, SensorFrame,
};
use crate::signals::vibration::VibrationFeatures;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// The exploratory movements.
#[derive(Debug, Clone, PartialEq)]
pub struct Exploration {
    /// Displacement along each tool axis (m; default 5 mm).
    pub step: f64,
    /// Rotation about the palm normal, the tool's z axis (rad; default 5°).
    pub angle: f64,
    /// Time to move out, and again to move back (s; default 0.25 s).
    pub move_time: f64,
    /// Time held at each extreme and after returning (s; default 0.1 s).
    pub hold_time: f64,
    /// Translational stiffness of the impedance controller during the movements (N/m,
    /// default 1000: a 5 mm push against a rigid surface presses with about 5 N).
    pub stiffness: f64,
    /// Rotational stiffness (N·m/rad, default 20).
    pub rotational_stiffness: f64,
}

impl Default for Exploration {
    fn default() -> Self {
        Self {
            step: 0.005,
            angle: 5f64.to_radians(),
            move_time: 0.25,
            hold_time: 0.1,
            stiffness: 1000.0,
            rotational_stiffness: 20.0,
        }
    }
}

/// One exploratory movement: a displacement in the tool frame and a turn about tool z.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Movement {
    offset: Vector3<f64>,
    turn: f64,
}

impl Exploration {
    /// The eight movements in order: +x, −x, +y, −y, +z, −z (tool frame), then +angle and
    /// −angle about tool z.
    fn movements(&self) -> Vec<Movement> {
        let mut out = Vec::with_capacity(8);
        for axis in 0..3 {
            for sign in [1.0, -1.0] {
                let mut offset = Vector3::zeros();
                offset[axis] = sign * self.step;
                out.push(Movement { offset, turn: 0.0 });
            }
        }
        for sign in [1.0, -1.0] {
            out.push(Movement {
                offset: Vector3::zeros(),
                turn: sign * self.angle,
            });
        }
        out
    }

    /// Control periods of each move out or back, and of each hold, at `period` seconds.
    fn ticks(&self, period: f64) -> (usize, usize) {
        let ticks = |seconds: f64| (seconds / period).round().max(1.0) as usize;
        (ticks(self.move_time), ticks(self.hold_time))
    }

    /// Frames the exploration records at control period `period` (s): every movement
    /// out, held, back and held again.
    ///
    /// ```
    /// use manigraph::explore::Exploration;
    /// // 25 periods out, 10 held, 25 back, 10 held, for each of the 8 movements.
    /// assert_eq!(Exploration::default().frames(0.01), 8 * 70);
    /// ```
    pub fn frames(&self, period: f64) -> usize {
        let (n_move, n_hold) = self.ticks(period);
        2 * (n_move + n_hold) * self.movements().len()
    }

    /// Runs the movements about the tool pose `home` (normally the skill's goal), the hand
    /// holding, with `force` (N, world frame) fed forward throughout, and returns every
    /// frame measured, in order.
    ///
    /// Each movement goes out along a straight line (linear in time over
    /// [`Exploration::move_time`]), holds, comes back and holds again. `force` is the
    /// skill's goal force, as [`crate::replay::Replay`] passes it: the contact the skill
    /// pressed into is the one the movements probe. Without it a tool resting where the
    /// skill pressed it touches by micrometres or not at all, and a movement across a
    /// surface answers like one in the air. Zero explores by position alone.
    pub fn run<R: Robot>(
        &self,
        robot: &mut R,
        home: &Isometry3<f64>,
        force: Vector3<f64>,
    ) -> Result<Vec<SensorFrame>, R::Error> {
        robot.command_hand(HandCommand::Hold)?;
        let (n_move, n_hold) = self.ticks(robot.period());
        let mut frames = Vec::new();
        let target = |m: &Movement, s: f64| {
            let rotation =
                home.rotation * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), s * m.turn);
            let translation = home.translation.vector + home.rotation * (s * m.offset);
            ImpedanceTarget {
                world_from_tool_target: Isometry3::from_parts(
                    Translation3::from(translation),
                    rotation,
                ),
                force,
                stiffness: Vector3::repeat(self.stiffness),
                rotational_stiffness: self.rotational_stiffness,
            }
        };
        for m in self.movements() {
            for (from, to) in [(0.0, 1.0), (1.0, 0.0)] {
                for k in 1..=n_move {
                    let s = from + (to - from) * k as f64 / n_move as f64;
                    robot.command(&target(&m, s))?;
                    frames.push(robot.step()?);
                }
                for _ in 0..n_hold {
                    frames.push(robot.step()?);
                }
            }
        }
        Ok(frames)
    }
}

/// Resting values of one fingertip, against which a signature is measured.
#[derive(Debug, Clone, PartialEq)]
pub struct TipRest {
    /// Electrode values at rest (counts).
    pub electrodes: [f64; ELECTRODES],
    /// DC pressure at rest (counts).
    pub pdc: f64,
}

impl TipRest {
    /// The rest of every fingertip of `frames`: the mean of each value over them (frames
    /// without contact: the start of an execution).
    pub fn from_frames(frames: &[SensorFrame]) -> Vec<TipRest> {
        let tips = frames.first().map_or(0, |f| f.fingertips.len());
        (0..tips)
            .map(|tip| {
                let n = frames.len() as f64;
                let mut electrodes = [0.0; ELECTRODES];
                let mut pdc = 0.0;
                for f in frames {
                    let b = &f.fingertips[tip];
                    for (e, &v) in electrodes.iter_mut().zip(&b.electrodes) {
                        *e += f64::from(v) / n;
                    }
                    pdc += f64::from(b.pdc) / n;
                }
                TipRest { electrodes, pdc }
            })
            .collect()
    }
}

/// Values per fingertip in a signature: size and mean of the electrode deltas, mean and
/// range of the DC pressure above rest, mean log power in the three vibration bands, and
/// the largest change of the DC pressure and of the electrodes that one movement makes.
pub const VALUES_PER_TIP: usize = 2 + 2 + 3 + 2;

/// Counts per unit of a signature's electrode and pressure values: 100 counts, about 0.7 N
/// on a BioTac's DC pressure, weigh like one decade of vibration power.
pub const COUNTS_PER_UNIT: f64 = 100.0;

/// The tactile response to an exploration, per fingertip: of the 19 electrodes' mean deltas
/// from rest their size (Euclidean norm) and their mean, the mean and the range (max − min)
/// of the DC pressure above rest — all in units of [`COUNTS_PER_UNIT`] counts — and the mean
/// log₁₀ vibration band power in 10–100, 100–400 and 400–1040 Hz ([`VibrationFeatures`]);
/// then the largest change one movement makes while held out, against the hold after it
/// came back, of the DC pressure and of the electrodes (size of the change of the 19 mean
/// values), each as log₁₀(1 + counts): [`VALUES_PER_TIP`] values for each fingertip,
/// concatenated, on one scale so that distances between signatures mean something.
///
/// Why the movements one by one: whether anything resists a movement shows while it is
/// held out, and the means over the whole exploration dilute one movement's answer among
/// eight. A screwdriver resting unseated on the screw head moves the electrodes 19–24
/// counts when pushed along its shaft, one touching nothing 1 count (the noise), a seated
/// blade about 250 on the turns — in the means over the whole exploration 0.02–0.03 units
/// for both of the first two. Why log₁₀(1 + counts): those answers lie decades apart, as
/// the vibration powers do. (Measured with `scripts/evaluate_seeds.sh`, see docs/evaluation.md.)
///
/// The electrodes enter as size and mean, not one by one: which electrodes a contact
/// presses depends on where on the fingertip it lands, which differs between executions of
/// one contact state; how much they are pressed does not. (Measured with `manigraph
/// evaluate --task grasp --seed 2018`, pose errors then confined to one skill and modes on
/// unscaled values: the grasp's classes recognised at 0.70 overall with the 19 deltas one
/// by one, at 0.88 with their size and mean.)
#[derive(Debug, Clone, PartialEq)]
pub struct TactileSignature {
    /// The values, fingertip by fingertip.
    pub values: Vec<f64>,
}

impl TactileSignature {
    /// The signature of the exploration `frames`, run by `exploration` at control period
    /// `period` (s), measured against `rest` (one per fingertip). `None` when there are no
    /// frames, the fingertips do not match `rest`, or the frames are not that many
    /// movements long.
    ///
    /// ```
    /// use manigraph::explore::{Exploration, TactileSignature, TipRest, VALUES_PER_TIP};
    /// use manigraph::robot::{BioTacFrame, HandState, SensorFrame, ELECTRODES, PAC_PER_FRAME};
    /// use nalgebra::Isometry3;
    /// let frame = |t: f64, pdc: u16, pressed: u16| {
    ///     let mut electrodes = [3000; ELECTRODES];
    ///     electrodes[0] -= pressed;
    ///     SensorFrame {
    ///         time: t,
    ///         world_from_tool: Isometry3::identity(),
    ///         world_from_object: None,
    ///         wrench: [0.0; 6],
    ///         hand: HandState { aperture: 0.05, velocity: 0.0 },
    ///         fingertips: vec![BioTacFrame {
    ///             electrodes, pdc, tac: 0, tdc: 0, pac: [2048; PAC_PER_FRAME],
    ///         }],
    ///     }
    /// };
    /// // One control period (0.01 s) out, one held, one back, one held: 4 per movement.
    /// let exploration = Exploration { move_time: 0.01, hold_time: 0.01, ..Exploration::default() };
    /// let rest = TipRest::from_frames(&[frame(0.0, 2400, 0)]);
    /// // The pressure climbs throughout; the fifth movement (+z) presses electrode 0 by 99
    /// // counts while held out.
    /// let frames: Vec<_> = (0..32)
    ///     .map(|i| frame(0.01 * i as f64, 2400 + 10 * i as u16, if i == 17 { 99 } else { 0 }))
    ///     .collect();
    /// let s = TactileSignature::from_exploration(&exploration, 0.01, &frames, &rest).unwrap();
    /// assert_eq!(s.values.len(), VALUES_PER_TIP);
    /// assert!((s.values[2] - 1.55).abs() < 1e-12); // mean PDC above rest, /100
    /// assert!((s.values[3] - 3.1).abs() < 1e-12); // its range
    /// assert!((s.values[7] - 21f64.log10()).abs() < 1e-12); // held out 20 counts above back
    /// assert!((s.values[8] - 2.0).abs() < 1e-12); // log10(1 + 99)
    /// ```
    pub fn from_exploration(
        exploration: &Exploration,
        period: f64,
        frames: &[SensorFrame],
        rest: &[TipRest],
    ) -> Option<Self> {
        let first = frames.first()?;
        if first.fingertips.len() != rest.len()
            || frames.iter().any(|f| f.fingertips.len() != rest.len())
        {
            return None;
        }
        let (n_move, n_hold) = exploration.ticks(period);
        let per_movement = 2 * (n_move + n_hold);
        if frames.len() != per_movement * exploration.movements().len() {
            return None;
        }
        // Each movement's mean values while held out and while held back.
        let holds: Vec<(Vec<TipRest>, Vec<TipRest>)> = frames
            .chunks_exact(per_movement)
            .map(|movement| {
                (
                    TipRest::from_frames(&movement[n_move..n_move + n_hold]),
                    TipRest::from_frames(&movement[2 * n_move + n_hold..]),
                )
            })
            .collect();
        let n = frames.len() as f64;
        let vibration = VibrationFeatures::default();
        let mut values = Vec::with_capacity(rest.len() * VALUES_PER_TIP);
        for (tip, r) in rest.iter().enumerate() {
            let mut deltas = [0.0; ELECTRODES];
            let (mut sum, mut lo, mut hi) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
            for f in frames {
                let b = &f.fingertips[tip];
                for ((d, &v), &r0) in deltas.iter_mut().zip(&b.electrodes).zip(&r.electrodes) {
                    *d += (f64::from(v) - r0) / (n * COUNTS_PER_UNIT);
                }
                let p = (f64::from(b.pdc) - r.pdc) / COUNTS_PER_UNIT;
                sum += p;
                lo = lo.min(p);
                hi = hi.max(p);
            }
            values.push(deltas.iter().map(|d| d * d).sum::<f64>().sqrt());
            values.push(deltas.iter().sum::<f64>() / ELECTRODES as f64);
            values.push(sum / n);
            values.push(hi - lo);
            values.extend(vibration_means(frames, tip, &vibration));
            // The largest change one movement makes, held out against held back.
            let (mut pressure, mut electrodes) = (0.0f64, 0.0f64);
            for (out, back) in &holds {
                let (out, back) = (&out[tip], &back[tip]);
                pressure = pressure.max((out.pdc - back.pdc).abs());
                let change = out
                    .electrodes
                    .iter()
                    .zip(&back.electrodes)
                    .map(|(a, b)| (a - b).powi(2))
                    .sum::<f64>()
                    .sqrt();
                electrodes = electrodes.max(change);
            }
            values.push(pressure.ln_1p() / std::f64::consts::LN_10);
            values.push(electrodes.ln_1p() / std::f64::consts::LN_10);
        }
        Some(Self { values })
    }
}

/// Where the arm stopped against the goal its skill was sent to: the tool's position at the
/// end of the skill (before any exploration) in the frame of the goal pose, x y z in mm.
/// A skill whose motion nothing stopped ends at its goal, within the impedance
/// controller's lag (a tenth of a millimetre); a peg pressed onto the board's top surface
/// where the groove should have been stops a groove's depth short of it, while the
/// fingertips holding it feel the same press either way. The manipulation graph's monitor
/// checks it against where each contact state was reached in training
/// ([`crate::manipulation::StopRange`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ArmStop {
    /// x y z (mm) in the goal's frame.
    pub mm: [f64; 3],
}

impl ArmStop {
    /// The stop of a tool measured at `reached` when sent to `goal` (both
    /// `world_from_tool`).
    ///
    /// ```
    /// use manigraph::explore::ArmStop;
    /// use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
    /// // A tool pointing down (its z axis along the world's −z), stopped 4 mm above its goal.
    /// let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    /// let goal = Isometry3::from_parts(Translation3::new(0.4, 0.0, 0.10), down);
    /// let reached = Isometry3::from_parts(Translation3::new(0.4, 0.0, 0.104), down);
    /// let stop = ArmStop::between(&goal, &reached);
    /// assert!((stop.mm[2] + 4.0).abs() < 1e-9); // 4 mm back along the tool's axis
    /// assert!(stop.distance(&ArmStop { mm: [0.0, 0.0, 0.0] }) > 3.99);
    /// ```
    pub fn between(goal: &Isometry3<f64>, reached: &Isometry3<f64>) -> Self {
        let v = (goal.inverse() * reached).translation.vector * 1000.0;
        Self {
            mm: [v.x, v.y, v.z],
        }
    }

    /// The distance to `other` (mm).
    pub fn distance(&self, other: &ArmStop) -> f64 {
        self.mm
            .iter()
            .zip(&other.mm)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt()
    }
}

/// Mean log band powers of one fingertip's AC pressure over `frames`, one window per frame
/// (frames before the first full window left out; 0 where no window is full).
fn vibration_means(frames: &[SensorFrame], tip: usize, features: &VibrationFeatures) -> Vec<f64> {
    let nb = features.bands.len();
    let mut times = Vec::with_capacity(frames.len() * PAC_PER_FRAME);
    let mut samples = Vec::with_capacity(frames.len() * PAC_PER_FRAME);
    for f in frames {
        for (k, &v) in f.fingertips[tip].pac.iter().enumerate() {
            // The frame's samples end at its time.
            times.push(f.time - (PAC_PER_FRAME - 1 - k) as f64 / PAC_RATE);
            samples.push(f64::from(v));
        }
    }
    let frame_times: Vec<f64> = frames.iter().map(|f| f.time).collect();
    let powers = features.band_powers(&times, &samples, &frame_times);
    let mut means = vec![0.0; nb];
    let mut counted = 0usize;
    for row in powers.chunks_exact(nb) {
        if row.iter().all(|v| v.is_finite()) {
            counted += 1;
            for (m, v) in means.iter_mut().zip(row) {
                *m += v;
            }
        }
    }
    if counted > 0 {
        means.iter_mut().for_each(|m| *m /= counted as f64);
    }
    means
}
