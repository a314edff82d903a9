//! The quasi-static contact simulation: an impedance-controlled tool, a two-finger hand and
//! one object, stepped at 1 kHz.
//!
//! The arm is overdamped (no inertia): each step solves the linearised implicit update
//! `(b/dt + K + K_c) Δp = K (p* − p) + f_ff + f_contact`, where `K_c` is the stiffness of the
//! active contacts, so contacts 200 times stiffer than the controller stay stable. Contacts
//! are penalty springs with Coulomb friction through a tangential spring and a sliding
//! anchor (stick/slip). The tool stays vertical; it turns about its axis (yaw). All sensor
//! inputs ([`FingertipLoad`], the wrist wrench) are physical quantities computed here.

use nalgebra::{Matrix3, Rotation3, Vector2, Vector3};

use manigraph::robot::HandCommand;

use crate::scene::{Hand, Object, Tool};
use crate::terrain::Terrain;

/// Gravity (m/s²).
pub const GRAVITY: f64 = 9.81;
/// Physics step (s).
pub const DT: f64 = 0.001;
/// Translational damping of the arm (N·s/m).
const DAMPING: f64 = 20.0;
/// Rotational damping about the tool axis (N·m·s/rad).
const ROTATIONAL_DAMPING: f64 = 0.3;
/// Stiffness of rigid contacts: tool tip on board, plate or screw (N/m).
pub const RIGID_STIFFNESS: f64 = 5.0e5;
/// Tangential (stick) stiffness of rigid contacts (N/m).
const TANGENTIAL_STIFFNESS: f64 = 1.0e5;
/// Stiffness of a held object's contact with the table (N/m).
const OBJECT_TABLE_STIFFNESS: f64 = 5.0e4;
/// Torsional stiffness of a blade seated in a slot (N·m/rad).
const BLADE_STIFFNESS: f64 = 5.0;
/// Length of a fingertip's pad above its cap centre (m).
const PAD_LENGTH: f64 = 0.018;
/// Damping of an object sliding in the fingers (N·s/m): its speed per newton of weight
/// beyond what friction holds.
const SLIP_DAMPING: f64 = 2.0;
/// Least normal force of both fingers for a grasp to hold an object (N).
const GRASP_FORCE: f64 = 0.3;

/// What a fingertip's skin feels in one physics step: the inputs of the sensor model.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FingertipLoad {
    /// Normal force (N).
    pub normal: f64,
    /// Shear force on the skin in the sensor's x and y (N).
    pub shear: Vector2<f64>,
    /// Contact patch, a segment in the sensor frame (m): from, to.
    pub patch: Option<(Vector3<f64>, Vector3<f64>)>,
    /// Frictional power dissipated at sliding contacts felt through this finger (W).
    pub slip_power: f64,
    /// Finger motor speed, as a fraction of full speed.
    pub motor_speed: f64,
}

/// State of the task's object.
#[derive(Debug, Clone, PartialEq)]
pub enum ObjectState {
    /// An upright cylinder.
    Cylinder(Cylinder),
    /// A fixed board.
    Board(Board),
    /// A slotted screw in a fixed plate.
    Screw(Screw),
}

/// A free upright cylinder.
#[derive(Debug, Clone, PartialEq)]
pub struct Cylinder {
    /// Radius (m).
    pub radius: f64,
    /// Height (m).
    pub height: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Friction with the table.
    pub table_friction: f64,
    /// Bottom centre (m, world).
    pub position: Vector3<f64>,
    /// Yaw (rad).
    pub yaw: f64,
    /// The grasp, while held.
    pub held: Option<Held>,
    /// Greatest height of its bottom above the table so far (m).
    pub max_lift: f64,
    /// Whether it was ever let go more than 1 cm above the table.
    pub dropped: bool,
}

/// A grasp of the cylinder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Held {
    /// Object bottom centre relative to the tool, in the tool's yaw frame (m).
    pub offset: Vector3<f64>,
    /// Downward sliding speed of the object in the fingers (m/s).
    pub slip_velocity: f64,
}

/// A board with terrain features, fixed to the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Board {
    /// Top surface centre (m, world).
    pub position: Vector3<f64>,
    /// Yaw (rad).
    pub yaw: f64,
    terrain: Terrain,
}

/// A slotted screw head standing out of a plate.
#[derive(Debug, Clone, PartialEq)]
pub struct Screw {
    /// Plate top at the screw axis (m, world).
    pub position: Vector3<f64>,
    /// Plate yaw (rad).
    pub yaw: f64,
    head_radius: f64,
    head_height: f64,
    slot_width: f64,
    slot_depth: f64,
    slot_yaw: f64,
    breakaway_torque: f64,
    turning_torque: f64,
    blade_width: f64,
    blade_thickness: f64,
    /// How far the screw has turned, counter-clockwise seen from above (rad).
    pub angle: f64,
    /// Whether it has broken loose.
    pub loose: bool,
    /// While the blade is seated: tool yaw and screw angle when it seated.
    seated: Option<(f64, f64)>,
}

/// Drawn parameters of one execution.
#[derive(Debug, Clone, PartialEq)]
pub struct Physics {
    /// Friction coefficient of tool/fingers against the object.
    pub friction: f64,
    /// Factor on every grip force.
    pub grip_scale: f64,
}

/// Named contact pairs whose on/off state is logged for the ground truth: the held tool
/// with the object, each fingertip with the object, the fingertips with the table, the
/// object with the table.
pub const PAIRS: [&str; 5] = [
    "tool/object",
    "finger0/object",
    "finger1/object",
    "fingers/table",
    "object/table",
];

/// Height of the cylinder's bottom above the table from which it counts as lifted (m).
const LIFTED: f64 = 0.005;

/// A peg's tip less than this (5 mm, the exploration's reach) above the floor under it —
/// the top surface, or a pocket's floor — or down inside a pocket is near the board, and
/// the feature under it is part of the contact state; higher up, which feature it hovers
/// over is not: neither touch nor the exploratory movements could tell. (Over the groove,
/// 6 mm deep, a tip a few millimetres above the top surface reaches nothing.)
const WITHIN_REACH: f64 = 0.005;

/// The physical contact state of the world at one instant: what an experimenter labels when
/// judging whether a skill reached its goal. Which of [`PAIRS`] touch, and what the object
/// adds to that.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ContactState {
    /// On/off state of each of [`PAIRS`].
    pub pairs: [bool; 5],
    /// The object's part.
    pub object: ObjectContact,
}

/// The object's part of a [`ContactState`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ObjectContact {
    /// The cylinder: how the fingers hold it, whether its bottom is more than 5 mm above
    /// the table.
    Cylinder {
        /// The grip.
        grip: Grip,
        /// Off the table.
        lifted: bool,
    },
    /// The board: the feature the peg's tip is over while it is near the board (touching
    /// it, inside a pocket, or within 5 mm above the floor under the tip, the exploratory
    /// movements' reach; `None`: the top surface, or the peg higher up), whether the tip
    /// rests on a floor or chamfer there and whether it presses against a wall.
    Board {
        /// Index of the feature in the scene's list.
        feature: Option<usize>,
        /// Resting on the surface under it.
        supported: bool,
        /// Against a wall.
        wall: bool,
    },
    /// The screw: whether the blade sits in the slot, and whether the screw it sits in has
    /// broken loose (a blade beside the slot touches the head the same either way).
    Screw {
        /// Blade in the slot.
        seated: bool,
        /// Seated, in a screw broken loose.
        loose: bool,
    },
}

/// How the fingers hold the cylinder.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Grip {
    /// Not held.
    None,
    /// Held, with friction for less than its weight: it stays only while the table
    /// carries it (an off-centre or weak grasp).
    Weak,
    /// Held, with friction enough to carry its weight.
    Secure,
}

impl std::fmt::Display for ContactState {
    /// The pairs in touch joined by `+` (`none` for none), then the object's part:
    /// `finger0/object+finger1/object; held, on table`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let on: Vec<&str> = PAIRS
            .iter()
            .zip(self.pairs)
            .filter_map(|(p, on)| on.then_some(*p))
            .collect();
        let pairs = if on.is_empty() {
            "none".to_owned()
        } else {
            on.join("+")
        };
        let yes_no = |b: bool, yes: &'static str, no: &'static str| if b { yes } else { no };
        match self.object {
            ObjectContact::Cylinder { grip, lifted } => {
                let grip = match grip {
                    Grip::None => "not held",
                    Grip::Weak => "held weakly",
                    Grip::Secure => "held",
                };
                write!(
                    f,
                    "{pairs}; {grip}, {}",
                    yes_no(lifted, "lifted", "on table")
                )
            }
            ObjectContact::Board {
                feature,
                supported,
                wall,
            } => {
                let over = feature.map_or("surface".to_owned(), |i| format!("feature {i}"));
                write!(
                    f,
                    "{pairs}; over {over}, {}{}",
                    yes_no(supported, "resting", "above it"),
                    yes_no(wall, ", against a wall", "")
                )
            }
            ObjectContact::Screw { seated, loose } => match (seated, loose) {
                (false, _) => write!(f, "{pairs}; not seated"),
                (true, loose) => write!(f, "{pairs}; seated, {}", yes_no(loose, "loose", "tight")),
            },
        }
    }
}

/// The simulated world.
#[derive(Debug, Clone)]
pub struct World {
    tool: Tool,
    hand: Hand,
    table: f64,
    physics: Physics,
    /// The object.
    pub object: ObjectState,
    /// Time (s).
    pub time: f64,
    /// Tool (wrist) position (m, world).
    pub position: Vector3<f64>,
    /// Tool yaw (rad).
    pub yaw: f64,
    yaw_rate: f64,
    /// Gap between the pads (m).
    pub aperture: f64,
    /// Rate of change of the gap (m/s).
    pub aperture_velocity: f64,
    target_position: Vector3<f64>,
    target_yaw: f64,
    force: Vector3<f64>,
    stiffness: Vector3<f64>,
    rotational_stiffness: f64,
    hand_command: HandCommand,
    grip_limit: f64,
    anchor: Option<Vector3<f64>>,
    slip_speed: f64,
    /// External force on the hand and tool (N, world) at the last step.
    pub external_force: Vector3<f64>,
    /// External torque about the wrist (N·m, world) at the last step.
    pub external_torque: Vector3<f64>,
    /// What each fingertip felt at the last step.
    pub loads: [FingertipLoad; 2],
    /// On/off state of each of [`PAIRS`] at the last step.
    pub contacts: [bool; 5],
}

/// Contact forces on the hand assembly at one configuration.
#[derive(Debug, Default)]
struct ContactForces {
    force: Vector3<f64>,
    torque: Vector3<f64>,
    stiffness: Matrix3<f64>,
    /// Torque about the tool axis resisting its yaw (N·m) and its stiffness (N·m/rad).
    yaw_torque: f64,
    yaw_stiffness: f64,
    tip: Option<TipContact>,
    wall: bool,
}

#[derive(Debug, Clone, Copy)]
struct TipContact {
    normal_force: f64,
    normal: Vector3<f64>,
    point: Vector3<f64>,
}

fn rot_z(yaw: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), yaw)
}

/// The signed turn from yaw `from` to yaw `to` the short way round, in `[-π, π)`.
pub(crate) fn shortest_turn(from: f64, to: f64) -> f64 {
    let pi = std::f64::consts::PI;
    (to - from + pi).rem_euclid(2.0 * pi) - pi
}

/// `angle` wrapped into `(-π/2, π/2]`: a blade is symmetric under a half turn.
fn wrap_half_turn(angle: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let a = angle.rem_euclid(pi);
    if a > pi / 2.0 { a - pi } else { a }
}

impl World {
    /// A world with the tool at `position`/`yaw`, the object placed at `object_position`
    /// /`object_yaw`, and drawn physical parameters.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        tool: &Tool,
        hand: &Hand,
        table: f64,
        object: &Object,
        object_position: Vector3<f64>,
        object_yaw: f64,
        breakaway_torque: f64,
        physics: Physics,
        position: Vector3<f64>,
        yaw: f64,
    ) -> Self {
        let object = match object {
            Object::Cylinder {
                radius,
                height,
                mass,
                table_friction,
            } => ObjectState::Cylinder(Cylinder {
                radius: *radius,
                height: *height,
                mass: *mass,
                table_friction: *table_friction,
                position: Vector3::new(
                    object_position.x,
                    object_position.y,
                    table - mass * GRAVITY / OBJECT_TABLE_STIFFNESS,
                ),
                yaw: object_yaw,
                held: None,
                max_lift: 0.0,
                dropped: false,
            }),
            Object::Board { features } => {
                let radius = match tool {
                    Tool::Peg { radius, .. } => *radius,
                    _ => 0.0,
                };
                ObjectState::Board(Board {
                    position: object_position,
                    yaw: object_yaw,
                    terrain: Terrain::new(0.0, features, radius),
                })
            }
            Object::Screw {
                head_radius,
                head_height,
                slot_width,
                slot_depth,
                slot_yaw,
                turning_torque,
                ..
            } => ObjectState::Screw(Screw {
                position: object_position,
                yaw: object_yaw,
                head_radius: *head_radius,
                head_height: *head_height,
                slot_width: *slot_width,
                slot_depth: *slot_depth,
                slot_yaw: *slot_yaw,
                breakaway_torque,
                turning_torque: *turning_torque,
                blade_width: match tool {
                    Tool::Screwdriver { blade_width, .. } => *blade_width,
                    _ => 0.0,
                },
                blade_thickness: match tool {
                    Tool::Screwdriver {
                        blade_thickness, ..
                    } => *blade_thickness,
                    _ => 0.0,
                },
                angle: 0.0,
                loose: false,
                seated: None,
            }),
        };
        let holds_tool = !matches!(tool, Tool::Fingers);
        let grip = hand.grip_force * physics.grip_scale;
        let aperture = match tool {
            Tool::Fingers => hand.open_aperture,
            Tool::Peg { handle_radius, .. } | Tool::Screwdriver { handle_radius, .. } => {
                2.0 * handle_radius
            }
        };
        let mut world = World {
            tool: tool.clone(),
            hand: hand.clone(),
            table,
            physics,
            object,
            time: 0.0,
            position,
            yaw,
            yaw_rate: 0.0,
            aperture,
            aperture_velocity: 0.0,
            target_position: position,
            target_yaw: yaw,
            force: Vector3::zeros(),
            stiffness: Vector3::repeat(1000.0),
            rotational_stiffness: 20.0,
            hand_command: if holds_tool {
                HandCommand::Close { force: grip }
            } else {
                HandCommand::Hold
            },
            grip_limit: grip,
            anchor: None,
            slip_speed: 0.0,
            external_force: Vector3::zeros(),
            external_torque: Vector3::zeros(),
            loads: [FingertipLoad::default(); 2],
            contacts: [false; 5],
        };
        // What the sensors feel before the first step (a tool already in the hand).
        let forces = world.contact_forces(&position);
        world.update_loads(&forces);
        world
    }

    /// Sets the impedance target: position, yaw, feed-forward force and stiffnesses.
    pub fn set_target(
        &mut self,
        position: Vector3<f64>,
        yaw: f64,
        force: Vector3<f64>,
        stiffness: Vector3<f64>,
        rotational_stiffness: f64,
    ) {
        self.target_position = position;
        // The nearest equivalent of the target yaw: the controller never turns the long way.
        self.target_yaw = self.yaw + shortest_turn(self.yaw, yaw);
        self.force = force;
        self.stiffness = stiffness.map(|k| k.max(0.0));
        self.rotational_stiffness = rotational_stiffness.max(0.0);
    }

    /// Sets the hand command; grip forces are scaled by the execution's grip factor.
    pub fn set_hand(&mut self, command: HandCommand) {
        if let HandCommand::Close { force } = command {
            self.grip_limit = force * self.physics.grip_scale;
        }
        self.hand_command = command;
    }

    fn closing_axis(&self) -> Vector3<f64> {
        Vector3::new(-self.yaw.sin(), self.yaw.cos(), 0.0)
    }

    /// Centre of fingertip `i`'s cap (m, world) at wrist position `p`.
    fn fingertip(&self, i: usize, p: &Vector3<f64>) -> Vector3<f64> {
        let side = if i == 0 { 1.0 } else { -1.0 };
        p - self.hand.finger_length * Vector3::z()
            + side * (0.5 * self.aperture + self.hand.tip_radius) * self.closing_axis()
    }

    fn tool_length(&self) -> f64 {
        match self.tool {
            Tool::Fingers => self.hand.finger_length,
            Tool::Peg { length, .. } | Tool::Screwdriver { length, .. } => length,
        }
    }

    /// The contact state now (after the last [`World::step`]).
    pub fn contact_state(&self) -> ContactState {
        let object = match &self.object {
            ObjectState::Cylinder(c) => ObjectContact::Cylinder {
                grip: match c.held {
                    None => Grip::None,
                    Some(_) if self.grasp_load(c).1 >= c.mass * GRAVITY => Grip::Secure,
                    Some(_) => Grip::Weak,
                },
                lifted: c.position.z > self.table + LIFTED,
            },
            ObjectState::Board(board) => {
                let tip = self.position - self.tool_length() * Vector3::z();
                let c = rot_z(-board.yaw) * (tip - board.position);
                let at = Vector2::new(c.x, c.y);
                let [wall, support] = board.terrain.contacts(at, c.z);
                let near = wall.is_some()
                    || support.is_some()
                    || c.z < board.terrain.base()
                    || c.z < board.terrain.height_at(at) + WITHIN_REACH;
                // Pressed against a wall, the penalty contact lets the tip's axis into the
                // wall by the penetration; the tip stands where the wall pushes it back to.
                let stands = wall
                    .as_ref()
                    .map_or(at, |w| at + Vector2::new(w.normal.x, w.normal.y) * w.depth);
                ObjectContact::Board {
                    feature: near.then(|| board.terrain.feature_at(stands)).flatten(),
                    supported: support.is_some(),
                    wall: wall.is_some(),
                }
            }
            ObjectState::Screw(s) => ObjectContact::Screw {
                seated: s.seated.is_some(),
                loose: s.seated.is_some() && s.loose,
            },
        };
        ContactState {
            pairs: self.contacts,
            object,
        }
    }

    /// Advances the world by one physics step.
    pub fn step(&mut self) {
        self.step_hand();
        let before = self.contact_forces(&self.position.clone());
        // Implicit translational update. A fast motion that ends in contact is split into
        // sub-steps of at most a quarter of the rim tolerance, so the tip cannot tunnel
        // past a surface it should have landed on.
        let start = self.position;
        let mut p = self.solve_translation(start, DT, &before);
        let travel = (p - start).norm();
        let limit = 0.25 * crate::terrain::RIM;
        if travel > limit && self.touches(&p) {
            let n = ((travel / limit).ceil() as usize).min(32);
            p = start;
            for _ in 0..n {
                let here = self.contact_forces(&p);
                p = self.solve_translation(p, DT / n as f64, &here);
            }
        }
        self.position = p;
        // Implicit yaw update.
        let ka = self.rotational_stiffness;
        let drive = ka * (self.target_yaw - self.yaw);
        let denom = ROTATIONAL_DAMPING / DT + ka + before.yaw_stiffness;
        let mut dyaw = (drive - before.yaw_torque) / denom;
        if before.yaw_stiffness == 0.0 && before.yaw_torque != 0.0 {
            // Coulomb friction about the axis: sticks unless the drive overcomes it.
            let friction = before.yaw_torque.abs();
            dyaw = if drive.abs() <= friction {
                0.0
            } else {
                (drive - friction * drive.signum()) / denom
            };
        }
        self.yaw += dyaw;
        self.yaw_rate = dyaw / DT;
        self.update_screw();
        self.update_object();
        let after = self.contact_forces(&self.position.clone());
        self.update_anchor(after.tip);
        self.external_force = after.force;
        self.external_torque = after.torque + Vector3::z() * -after.yaw_torque;
        self.update_loads(&after);
        self.time += DT;
    }

    /// Newton's method on the backward-Euler residual
    /// `b (p − p₀)/dt − K (p* − p) − f_ff − f_c(p)`, so contacts made or lost within the
    /// step are felt in it (a linearisation at p₀ alone chatters in and out of contact).
    fn solve_translation(
        &self,
        start: Vector3<f64>,
        dt: f64,
        at_start: &ContactForces,
    ) -> Vector3<f64> {
        let k = Matrix3::from_diagonal(&self.stiffness);
        let residual = |p: &Vector3<f64>, force: &Vector3<f64>| {
            (p - start) * (DAMPING / dt) - (k * (self.target_position - p) + self.force + force)
        };
        let mut p = start;
        let mut contacts = (at_start.force, at_start.stiffness);
        let mut r = residual(&p, &contacts.0);
        for _ in 0..12 {
            let jacobian = Matrix3::identity() * (DAMPING / dt) + k + contacts.1;
            let step = jacobian
                .cholesky()
                .map_or_else(|| -r * (dt / DAMPING), |c| c.solve(&-r));
            // Backtracking: a full step across a contact's kink can overshoot into a
            // two-cycle (in, out, in…); halve it until the residual shrinks.
            let mut scale = 1.0;
            let (mut next, mut next_contacts, mut next_r);
            loop {
                next = p + step * scale;
                let c = self.contact_forces(&next);
                next_contacts = (c.force, c.stiffness);
                next_r = residual(&next, &next_contacts.0);
                if next_r.norm() < r.norm() || scale < 1.0 / 64.0 {
                    break;
                }
                scale *= 0.5;
            }
            let moved = (next - p).norm();
            p = next;
            contacts = next_contacts;
            r = next_r;
            if moved < 1e-10 || r.norm() < 1e-9 {
                break;
            }
        }
        p
    }

    /// Whether anything touches the hand, the tool or a held object with the wrist at `p`.
    fn touches(&self, p: &Vector3<f64>) -> bool {
        let c = self.contact_forces(p);
        c.tip.is_some() || c.wall || c.force.norm() > 0.0
    }

    fn step_hand(&mut self) {
        let speed = self.hand.close_speed;
        let max_normal = self.finger_normals().into_iter().fold(0.0, f64::max);
        let velocity = match self.hand_command {
            HandCommand::Hold => 0.0,
            HandCommand::Open => {
                if self.aperture < self.hand.open_aperture {
                    speed
                } else {
                    0.0
                }
            }
            HandCommand::Close { .. } => {
                if max_normal >= self.grip_limit || self.aperture <= 0.0 {
                    0.0
                } else {
                    -speed
                }
            }
        };
        let before = self.aperture;
        let limit = match self.tool {
            Tool::Fingers => self.hand.open_aperture,
            // A held tool's handle stays in the hand; opening it is not simulated.
            _ => before,
        };
        self.aperture = (self.aperture + velocity * DT).clamp(0.0, limit);
        self.aperture_velocity = (self.aperture - before) / DT;
        if matches!(self.object, ObjectState::Cylinder(_)) {
            self.push_cylinder();
        }
    }

    /// Side penetrations of the fingertips into the cylinder: (depth, normal from object
    /// to finger, vertical overlap range).
    fn side_contacts(&self, cyl: &Cylinder) -> [Option<(f64, Vector3<f64>)>; 2] {
        let r = self.hand.tip_radius;
        let mut out = [None, None];
        for (i, slot) in out.iter_mut().enumerate() {
            let f = self.fingertip(i, &self.position);
            if f.z > cyl.position.z + cyl.height || f.z + PAD_LENGTH < cyl.position.z {
                continue;
            }
            let v = Vector3::new(f.x - cyl.position.x, f.y - cyl.position.y, 0.0);
            let d = v.norm();
            let depth = cyl.radius + r - d;
            if depth > 0.0 && d > 1e-9 {
                *slot = Some((depth, v / d));
            }
        }
        out
    }

    fn finger_normals(&self) -> [f64; 2] {
        match &self.object {
            ObjectState::Cylinder(cyl) => {
                let sides = self.side_contacts(cyl);
                let k = self.hand.skin_stiffness;
                [
                    sides[0].map_or(0.0, |s| k * s.0),
                    sides[1].map_or(0.0, |s| k * s.0),
                ]
            }
            _ => {
                let grip = self.grip_limit;
                [grip, grip]
            }
        }
    }

    /// Quasi-static pushing of a free cylinder by the fingers, and grasp detection.
    fn push_cylinder(&mut self) {
        let ObjectState::Cylinder(mut cyl) = self.object.clone() else {
            return;
        };
        if cyl.held.is_none() {
            let k = self.hand.skin_stiffness;
            let allow = cyl.table_friction * cyl.mass * GRAVITY / k;
            for _ in 0..4 {
                let mut shift = Vector3::zeros();
                for (depth, normal) in self.side_contacts(&cyl).into_iter().flatten() {
                    shift -= normal * (depth - allow).max(0.0) * 0.5;
                }
                cyl.position += shift;
            }
            let sides = self.side_contacts(&cyl);
            let both = sides
                .iter()
                .all(|s| s.is_some_and(|(d, _)| k * d >= GRASP_FORCE));
            if both {
                let offset = rot_z(-self.yaw) * (cyl.position - self.position);
                cyl.held = Some(Held {
                    offset,
                    slip_velocity: 0.0,
                });
            }
        }
        self.object = ObjectState::Cylinder(cyl);
    }

    fn update_object(&mut self) {
        let ObjectState::Cylinder(mut cyl) = self.object.clone() else {
            return;
        };
        if let Some(mut held) = cyl.held {
            // Where the object would be if it stuck to the fingers.
            let stuck = self.position + rot_z(self.yaw) * held.offset;
            let normals = self.finger_normals();
            let weight = cyl.mass * GRAVITY;
            let rest = self.table - weight / OBJECT_TABLE_STIFFNESS;
            let mut candidate = cyl.clone();
            candidate.position = stuck;
            let (load, capacity) = self.grasp_load(&candidate);
            // Quasi-static slip of the object in the fingers.
            let z = if load < -capacity {
                // Pressed into the table harder than friction holds: the fingers slide
                // down the object until the table's push is what friction carries.
                self.table - (weight + capacity) / OBJECT_TABLE_STIFFNESS
            } else if load > capacity {
                // Too heavy for the grip: it slides down, stopped by the table.
                (stuck.z - (load - capacity) / SLIP_DAMPING * DT).max(rest.min(stuck.z))
            } else {
                stuck.z
            };
            held.slip_velocity = (stuck.z - z) / DT;
            held.offset.z -= stuck.z - z;
            cyl.position = self.position + rot_z(self.yaw) * held.offset;
            let f0 = self.fingertip(0, &self.position);
            let slid_out = f0.z > cyl.position.z + cyl.height;
            if normals[0].min(normals[1]) < 0.05 || slid_out {
                if cyl.position.z > self.table + 0.01 {
                    cyl.dropped = true;
                }
                cyl.position.z = self.table - cyl.mass * GRAVITY / OBJECT_TABLE_STIFFNESS;
                cyl.held = None;
            } else {
                cyl.held = Some(held);
            }
            cyl.max_lift = cyl.max_lift.max(cyl.position.z - self.table);
        }
        self.object = ObjectState::Cylinder(cyl);
    }

    /// Force of the table on a held cylinder: a stiff spring, in which a cylinder standing
    /// on the table rests at the depth that carries its weight (so a grasp carries nothing
    /// until the lift takes the weight off the table).
    fn table_support(&self, cyl: &Cylinder) -> f64 {
        OBJECT_TABLE_STIFFNESS * (self.table - cyl.position.z).max(0.0)
    }

    /// What the grasp must carry of a held cylinder standing at `cyl.position`: its weight
    /// less the table's push (N, up positive), and what friction can carry (2·μ·F_n).
    fn grasp_load(&self, cyl: &Cylinder) -> (f64, f64) {
        let normals = self.finger_normals();
        let capacity = 2.0 * self.physics.friction * normals[0].min(normals[1]);
        (cyl.mass * GRAVITY - self.table_support(cyl), capacity)
    }

    fn update_screw(&mut self) {
        let tip = self.position - self.tool_length() * Vector3::z();
        let yaw = self.yaw;
        let ObjectState::Screw(screw) = &mut self.object else {
            return;
        };
        let top = screw.position.z + screw.head_height;
        if let Some((yaw0, angle0)) = screw.seated {
            if tip.z > top {
                screw.seated = None;
                return;
            }
            let torque = BLADE_STIFFNESS * ((yaw - yaw0) - (screw.angle - angle0));
            if !screw.loose && torque > screw.breakaway_torque {
                screw.loose = true;
            }
            if screw.loose && torque.abs() > screw.turning_torque {
                let excess = (torque.abs() - screw.turning_torque) * torque.signum();
                screw.angle += excess / BLADE_STIFFNESS;
            }
        } else if tip.z < top - 0.3e-3 && screw.in_slot(tip, yaw) {
            screw.seated = Some((yaw, screw.angle));
        }
    }

    fn update_anchor(&mut self, tip: Option<TipContact>) {
        let Some(tip) = tip else {
            self.anchor = None;
            self.slip_speed = 0.0;
            return;
        };
        let anchor = self.anchor.unwrap_or(tip.point);
        let u = tip.point - anchor;
        let ut = u - tip.normal * u.dot(&tip.normal);
        let limit = self.physics.friction * tip.normal_force / TANGENTIAL_STIFFNESS;
        let norm = ut.norm();
        let moved = if norm > limit {
            tip.point - ut * (limit / norm)
        } else {
            anchor
        };
        self.slip_speed = (moved - anchor).norm() / DT;
        self.anchor = Some(moved);
    }

    /// External forces on the hand assembly with the wrist at `p`.
    fn contact_forces(&self, p: &Vector3<f64>) -> ContactForces {
        let mut out = ContactForces::default();
        match &self.object {
            ObjectState::Cylinder(cyl) => self.finger_forces(cyl, p, &mut out),
            ObjectState::Board(board) => {
                let tip = p - self.tool_length() * Vector3::z();
                let c = rot_z(-board.yaw) * (tip - board.position);
                let [wall, support] = board.terrain.contacts(Vector2::new(c.x, c.y), c.z);
                if let Some(wall) = wall {
                    let normal = rot_z(board.yaw) * wall.normal;
                    self.wall_force(tip, p, wall.depth, normal, &mut out);
                }
                if let Some(support) = support {
                    let normal = rot_z(board.yaw) * support.normal;
                    self.tip_force(tip, p, support.depth, normal, &mut out);
                }
            }
            ObjectState::Screw(screw) => {
                let tip = p - self.tool_length() * Vector3::z();
                let [wall, support] = screw.contacts(tip, self.yaw);
                if let Some((depth, normal)) = wall {
                    self.wall_force(tip, p, depth, normal, &mut out);
                }
                if let Some((depth, normal)) = support {
                    self.tip_force(tip, p, depth, normal, &mut out);
                }
                if let Some((yaw0, angle0)) = screw.seated {
                    out.yaw_torque = BLADE_STIFFNESS * ((self.yaw - yaw0) - (screw.angle - angle0));
                    out.yaw_stiffness = BLADE_STIFFNESS;
                } else if let (Some(tip), Tool::Screwdriver { blade_width, .. }) =
                    (out.tip, &self.tool)
                {
                    // The blade scrubs on the surface: Coulomb friction about the axis.
                    let torque = self.physics.friction * tip.normal_force * blade_width / 4.0;
                    out.yaw_torque = torque * self.yaw_rate.signum();
                    if self.yaw_rate == 0.0 {
                        out.yaw_torque = torque * (self.target_yaw - self.yaw).signum();
                    }
                }
            }
        }
        out
    }

    /// A frictionless sideways contact of the tool tip with a wall.
    fn wall_force(
        &self,
        tip: Vector3<f64>,
        p: &Vector3<f64>,
        depth: f64,
        normal: Vector3<f64>,
        out: &mut ContactForces,
    ) {
        let force = normal * (RIGID_STIFFNESS * depth);
        out.force += force;
        out.torque += (tip - p).cross(&force);
        out.stiffness += normal * normal.transpose() * RIGID_STIFFNESS;
        out.wall = true;
    }

    /// The supporting contact of the tool tip, with Coulomb friction.
    fn tip_force(
        &self,
        tip: Vector3<f64>,
        p: &Vector3<f64>,
        depth: f64,
        normal: Vector3<f64>,
        out: &mut ContactForces,
    ) {
        let fn_ = RIGID_STIFFNESS * depth;
        let anchor = self.anchor.unwrap_or(tip);
        let u = tip - anchor;
        let ut = u - normal * u.dot(&normal);
        let mut ft = -TANGENTIAL_STIFFNESS * ut;
        let limit = self.physics.friction * fn_;
        let sticking = ft.norm() <= limit;
        if !sticking {
            ft *= limit / ft.norm();
        }
        let force = normal * fn_ + ft;
        out.force += force;
        out.torque += (tip - p).cross(&force);
        let nn = normal * normal.transpose();
        out.stiffness += nn * RIGID_STIFFNESS;
        if sticking {
            out.stiffness += (Matrix3::identity() - nn) * TANGENTIAL_STIFFNESS;
        }
        out.tip = Some(TipContact {
            normal_force: fn_,
            normal,
            point: tip,
        });
    }

    fn finger_forces(&self, cyl: &Cylinder, p: &Vector3<f64>, out: &mut ContactForces) {
        let k = self.hand.skin_stiffness;
        let r = self.hand.tip_radius;
        for i in 0..2 {
            let f = self.fingertip(i, p);
            // On the table.
            let table_depth = self.table - (f.z - r);
            if table_depth > 0.0 {
                out.force.z += k * table_depth;
                out.torque += (f - p).cross(&Vector3::new(0.0, 0.0, k * table_depth));
                out.stiffness[(2, 2)] += k;
            }
            // On top of a free object.
            if cyl.held.is_none() {
                let v = Vector2::new(f.x - cyl.position.x, f.y - cyl.position.y);
                let top_depth = cyl.position.z + cyl.height - (f.z - r);
                if v.norm() < cyl.radius && f.z > cyl.position.z + cyl.height && top_depth > 0.0 {
                    out.force.z += k * top_depth;
                    out.torque += (f - p).cross(&Vector3::new(0.0, 0.0, k * top_depth));
                    out.stiffness[(2, 2)] += k;
                }
            }
        }
        if cyl.held.is_none() {
            // Pushing a free object: the fingers feel what the table's friction resists.
            for (i, side) in self.side_contacts(cyl).into_iter().enumerate() {
                if let Some((depth, normal)) = side {
                    let f = self.fingertip(i, p);
                    let force = normal * k * depth;
                    out.force += force;
                    out.torque += (f - p).cross(&force);
                }
            }
        } else if let Some(held) = cyl.held {
            // The held object goes where the wrist goes: its table contact depends on `p`.
            let mut moved = cyl.clone();
            moved.position = p + rot_z(self.yaw) * held.offset;
            let table_force = self.table_support(&moved);
            let (load, capacity) = self.grasp_load(&moved);
            let carried = load.clamp(-capacity, capacity);
            let force = Vector3::new(0.0, 0.0, -carried);
            out.force += force;
            let centre = moved.position + Vector3::new(0.0, 0.0, 0.5 * cyl.height);
            out.torque += (centre - p).cross(&force);
            if table_force > 0.0 && load.abs() < capacity {
                out.stiffness[(2, 2)] += OBJECT_TABLE_STIFFNESS;
            }
        }
    }

    fn update_loads(&mut self, forces: &ContactForces) {
        let axis = self.closing_axis();
        let motor = self.aperture_velocity.abs() / self.hand.close_speed;
        let x_s = -Vector3::z();
        let mut loads = [FingertipLoad::default(); 2];
        let mut contacts = [false; 5];
        match &self.object {
            ObjectState::Cylinder(cyl) => {
                let k = self.hand.skin_stiffness;
                let r = self.hand.tip_radius;
                let sides = self.side_contacts(cyl);
                let held = cyl.held;
                for i in 0..2 {
                    let side = if i == 0 { 1.0 } else { -1.0 };
                    let z_s = axis * side;
                    let y_s = z_s.cross(&x_s);
                    let f = self.fingertip(i, &self.position);
                    let load = &mut loads[i];
                    if let Some((depth, normal)) = sides[i] {
                        load.normal = k * depth;
                        // Overlap of the pad with the object's height, as sensor x.
                        let lo = cyl.position.z.max(f.z - 0.5 * r);
                        let hi = (cyl.position.z + cyl.height).min(f.z + PAD_LENGTH);
                        let y = (-normal).dot(&y_s) * r;
                        let z = -r * (-normal).dot(&-z_s).clamp(0.0, 1.0);
                        load.patch = Some((
                            Vector3::new(-(hi - f.z), y, z),
                            Vector3::new(-(lo - f.z), y, z),
                        ));
                        contacts[1 + i] = true;
                    }
                    let top_depth = cyl.position.z + cyl.height - (f.z - r);
                    let v = Vector2::new(f.x - cyl.position.x, f.y - cyl.position.y);
                    if held.is_none()
                        && v.norm() < cyl.radius
                        && f.z > cyl.position.z + cyl.height
                        && top_depth > 0.0
                    {
                        load.normal += k * top_depth;
                        let tip = Vector3::new(0.8 * r, 0.0, -0.4 * r);
                        load.patch = Some((tip, tip));
                        contacts[1 + i] = true;
                    }
                    let table_depth = self.table - (f.z - r);
                    if table_depth > 0.0 {
                        load.normal += k * table_depth;
                        let tip = Vector3::new(r, 0.0, -0.2 * r);
                        load.patch.get_or_insert((tip, tip));
                        contacts[3] = true;
                    }
                    if let Some(h) = held {
                        let (load_on_grasp, capacity) = self.grasp_load(cyl);
                        let carried = load_on_grasp.clamp(-capacity, capacity);
                        load.shear = Vector2::new(0.5 * carried, 0.0);
                        load.slip_power = 0.5 * capacity * h.slip_velocity.abs();
                    }
                    load.motor_speed = motor;
                }
                contacts[4] = held.is_none() || cyl.position.z <= self.table + 2e-4;
            }
            ObjectState::Board(_) | ObjectState::Screw(_) => {
                let handle = match self.tool {
                    Tool::Peg { handle_radius, .. } | Tool::Screwdriver { handle_radius, .. } => {
                        handle_radius
                    }
                    Tool::Fingers => self.hand.tip_radius,
                };
                let slip = forces.tip.map_or(0.0, |tip| {
                    let scrub = match (&self.object, &self.tool) {
                        (ObjectState::Screw(s), Tool::Screwdriver { blade_width, .. })
                            if s.seated.is_none() =>
                        {
                            self.yaw_rate.abs() * blade_width / 4.0
                        }
                        _ => 0.0,
                    };
                    self.physics.friction * tip.normal_force * (self.slip_speed + scrub)
                });
                let tool_force = forces.force;
                let twist = -forces.yaw_torque;
                for (i, load) in loads.iter_mut().enumerate() {
                    let side = if i == 0 { 1.0 } else { -1.0 };
                    let z_s = axis * side;
                    let y_s = z_s.cross(&x_s);
                    let t = Vector3::z().cross(&z_s);
                    load.normal = (self.grip_limit + 0.5 * tool_force.dot(&z_s)).max(0.0);
                    let shear = 0.5 * tool_force;
                    let twist_shear = t * (0.5 * twist / handle);
                    load.shear = Vector2::new(
                        shear.dot(&x_s) + twist_shear.dot(&x_s),
                        shear.dot(&y_s) + twist_shear.dot(&y_s),
                    );
                    let z = -0.9 * self.hand.tip_radius;
                    load.patch = Some((Vector3::new(-0.012, 0.0, z), Vector3::new(-0.003, 0.0, z)));
                    load.slip_power = 0.5 * slip;
                    load.motor_speed = motor;
                }
                // The fingers hold the tool throughout; what changes is the tool's contact.
                contacts[0] = forces.tip.is_some() || forces.wall;
            }
        }
        self.loads = loads;
        self.contacts = contacts;
    }
}

/// Whether a blade at `allowance` ([`Screw::slot_allowance`]) is within the slot's play.
fn within_play(allowance: Option<(f64, f64)>) -> bool {
    allowance.is_some_and(|(lateral, allowed)| lateral.abs() <= allowed)
}

impl Screw {
    /// Whether the blade tip at `tip` with tool yaw `yaw` lies inside the slot.
    fn in_slot(&self, tip: Vector3<f64>, yaw: f64) -> bool {
        within_play(self.slot_allowance(tip, yaw))
    }

    /// The slot's direction now (rad, world): the plate's yaw, the slot's on it, and how
    /// far the screw has turned.
    fn slot_angle(&self) -> f64 {
        self.yaw + self.slot_yaw + self.angle
    }

    /// The point of the blade's edge nearest the screw's axis, for the edge centred at `tip`
    /// with tool yaw `yaw`: the edge is a segment `blade_width` long along the tool's x axis,
    /// and a part of it over the head rests on the head or goes into the slot even when its
    /// centre is beyond the head's rim.
    fn edge_point_nearest_axis(&self, tip: Vector3<f64>, yaw: f64) -> Vector3<f64> {
        let along = Vector3::new(yaw.cos(), yaw.sin(), 0.0);
        let half = 0.5 * self.blade_width;
        tip + along * (-(tip - self.position).dot(&along)).clamp(-half, half)
    }

    /// Signed lateral offset of the blade from the slot's axis (in the slot's frame) and
    /// how far either way the blade allows; `None` when no part of the blade is over the
    /// head.
    fn slot_allowance(&self, tip: Vector3<f64>, yaw: f64) -> Option<(f64, f64)> {
        let slot = self.slot_angle();
        let d = rot_z(-slot) * (tip - self.position);
        let nearest = self.edge_point_nearest_axis(tip, yaw) - self.position;
        if nearest.xy().norm() > self.head_radius {
            return None;
        }
        let relative = match self.seated {
            Some((yaw0, angle0)) => wrap_half_turn(yaw0 - (self.yaw + self.slot_yaw + angle0)),
            None => wrap_half_turn(yaw - slot),
        };
        Some((d.y, self.blade_allowance(relative)))
    }

    /// Half the sideways play of the blade in the slot at a relative yaw: a turned blade
    /// needs more room.
    fn blade_allowance(&self, relative: f64) -> f64 {
        0.5 * (self.slot_width - self.blade_thickness)
            - relative.sin().abs() * 0.5 * self.blade_width
    }

    /// Contacts of the blade's edge, centred at `tip`, as (depth, world normal): a wall (the
    /// slot's side or the head's rim) and the support under it. The edge is over the head
    /// when any part of it is ([`Self::edge_point_nearest_axis`]).
    #[allow(clippy::type_complexity)]
    fn contacts(&self, tip: Vector3<f64>, yaw: f64) -> [Option<(f64, Vector3<f64>)>; 2] {
        let z = tip.z - self.position.z;
        let top = self.head_height;
        let offset = (self.edge_point_nearest_axis(tip, yaw) - self.position).xy();
        let r = offset.norm();
        let allowance = self.slot_allowance(tip, yaw);
        let in_slot = self.seated.is_some() || within_play(allowance);
        let floor = if r <= self.head_radius {
            if in_slot { top - self.slot_depth } else { top }
        } else {
            0.0
        };
        // The slot's sides hold a blade that is down in the slot, whether or not it
        // reaches the floor.
        let mut wall = None;
        if in_slot
            && z < top
            && let Some((lateral, allowed)) = allowance
        {
            let out = lateral.abs() - allowed;
            if out > 0.0 {
                let normal = rot_z(self.slot_angle()) * Vector3::new(0.0, -lateral.signum(), 0.0);
                wall = Some((out, normal));
            }
        }
        if z >= floor {
            return [wall, None];
        }
        let mut support_floor = floor;
        let beside = floor - z > crate::terrain::RIM;
        if beside
            && r <= self.head_radius
            && !in_slot
            && self.head_radius - r < floor - z
            && r > 1e-12
        {
            // Pushed sideways into the head: out through its side, onto the plate.
            let radial = offset / r;
            wall = Some((self.head_radius - r, Vector3::new(radial.x, radial.y, 0.0)));
            support_floor = 0.0;
        }
        let support = (z < support_floor).then(|| (support_floor - z, Vector3::z()));
        [wall, support]
    }
}
