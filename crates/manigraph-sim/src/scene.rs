//! Scene files: a task as data.
//!
//! A scene is JSON: the tool in the hand, the object and its pose spread, friction and
//! noise ranges, the teacher's steps as parameterised primitives, how success is judged and
//! which failures can be injected. A new task of these kinds needs a scene file, not code.
//! The shipped scenes are in `scenes/` of this crate and documented in `docs/simulator.md`.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::terrain::Feature;

/// A closed interval `[min, max]` to draw a value from uniformly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Range {
    /// Lower end.
    pub min: f64,
    /// Upper end.
    pub max: f64,
}

/// A task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Short name, used in recording names.
    pub name: String,
    /// What the task is.
    #[serde(default)]
    pub description: String,
    /// What the hand holds or uses.
    pub tool: Tool,
    /// The hand.
    pub hand: Hand,
    /// Height of the table top (m).
    #[serde(default)]
    pub table_height: f64,
    /// Initial tool position (m, world) and its spread (± per axis).
    pub start: Placement,
    /// The object.
    pub object: Object,
    /// Where the object is (m, rad) and how much it varies between executions.
    pub object_pose: Placement,
    /// Coulomb friction coefficient between tool/fingers and object, drawn per execution.
    pub friction: Range,
    /// Sensor noise and drift.
    #[serde(default)]
    pub noise: Noise,
    /// The teacher's variability.
    pub teacher: TeacherStyle,
    /// The teacher's steps, one per primitive of the task.
    pub steps: Vec<Step>,
    /// How success is judged from the simulated outcome.
    pub success: Success,
    /// Failures that can be injected, each with its kind.
    #[serde(default)]
    pub failures: Vec<Failure>,
    /// Longest execution (s) before the teacher gives up.
    #[serde(default = "default_time_limit")]
    pub time_limit: f64,
}

fn default_time_limit() -> f64 {
    90.0
}

/// A pose on the table: position and yaw, each with a spread.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Placement {
    /// Nominal position (m).
    pub position: [f64; 3],
    /// Nominal yaw (rad).
    #[serde(default)]
    pub yaw: f64,
    /// Uniform spread of the position, ± per axis (m).
    #[serde(default)]
    pub position_spread: [f64; 3],
    /// Uniform spread of the yaw, ± (rad).
    #[serde(default)]
    pub yaw_spread: f64,
}

/// What the hand holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Tool {
    /// Bare fingers: the hand grasps the object.
    Fingers,
    /// A cylindrical peg held in a pinch grasp from the start.
    Peg {
        /// Peg radius (m).
        radius: f64,
        /// Distance from the wrist to the peg's bottom face (m).
        length: f64,
        /// Radius of the part the fingers hold (m).
        handle_radius: f64,
    },
    /// A flat-blade screwdriver held from the start.
    Screwdriver {
        /// Distance from the wrist to the blade tip (m).
        length: f64,
        /// Blade width (m).
        blade_width: f64,
        /// Blade thickness (m).
        blade_thickness: f64,
        /// Radius of the handle the fingers hold (m).
        handle_radius: f64,
    },
}

/// The hand: two fingers with tactile fingertips closing along the tool's y axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hand {
    /// Gap between the pads when fully open (m).
    pub open_aperture: f64,
    /// Closing speed of the gap at full motor speed (m/s).
    pub close_speed: f64,
    /// Distance from the wrist to the fingertip centres (m).
    pub finger_length: f64,
    /// Fingertip radius (m).
    pub tip_radius: f64,
    /// Fingertip skin stiffness (N/m).
    pub skin_stiffness: f64,
    /// Grip force of the closed hand holding a tool (N).
    #[serde(default = "default_grip")]
    pub grip_force: f64,
}

fn default_grip() -> f64 {
    6.0
}

/// The object of the task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Object {
    /// An upright cylinder standing on the table.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Height (m).
        height: f64,
        /// Mass (kg).
        mass: f64,
        /// Friction with the table.
        table_friction: f64,
    },
    /// A board fixed to the table: a top surface with terrain features.
    Board {
        /// Features relative to the top surface (height 0), in the board frame.
        features: Vec<Feature>,
    },
    /// A slotted screw head standing out of a fixed plate.
    Screw {
        /// Head radius (m).
        head_radius: f64,
        /// Head top above the plate (m).
        head_height: f64,
        /// Slot width (m).
        slot_width: f64,
        /// Slot depth (m).
        slot_depth: f64,
        /// Yaw of the slot in the plate frame (rad).
        slot_yaw: f64,
        /// Torque needed to break the screw loose (N·m).
        breakaway_torque: Range,
        /// Torque to keep it turning once loose (N·m).
        turning_torque: f64,
    },
}

/// Noise and drift of the sensors (1 σ unless said otherwise).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Noise {
    /// Electrode noise (counts).
    pub electrode: f64,
    /// DC pressure noise (counts).
    pub pdc: f64,
    /// AC pressure noise (counts).
    pub pac: f64,
    /// Thermal drift of electrodes and DC pressure (counts per minute, ±).
    pub drift_per_minute: f64,
    /// Wrist force noise (N).
    pub force: f64,
    /// Wrist torque noise (N·m).
    pub torque: f64,
    /// Tool position noise of the arm's kinematics (m).
    pub tool_position: f64,
    /// Motion-capture position noise (m).
    pub mocap_position: f64,
    /// Tool orientation noise of the arm's kinematics (rad, about each axis).
    pub tool_rotation: f64,
    /// Motion-capture orientation noise (rad, about each axis).
    pub mocap_rotation: f64,
    /// Finger joint encoder noise of the hand's aperture (m) and aperture speed (m/s).
    pub hand_aperture: f64,
}

impl Default for Noise {
    fn default() -> Self {
        Self {
            electrode: 0.5,
            pdc: 0.5,
            pac: 2.0,
            drift_per_minute: 3.0,
            force: 0.05,
            torque: 0.003,
            tool_position: 0.0001,
            mocap_position: 0.0002,
            tool_rotation: 0.0002,
            mocap_rotation: 0.002,
            hand_aperture: 0.00005,
        }
    }
}

/// How a demonstrating teacher varies from one demonstration to the next.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeacherStyle {
    /// Relative spread of speeds (σ of the log speed factor).
    pub speed_spread: f64,
    /// Longest pause before a step (s); pauses are uniform in `[0, pause_max]`.
    pub pause_max: f64,
    /// Amplitude of sideways wander of free motions (σ, m).
    pub path_noise: f64,
    /// Error of free-motion goals (σ per axis, m).
    pub goal_noise: f64,
}

/// One primitive of the task: a name and the actions that make it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    /// Name of the primitive (the ground-truth label).
    pub name: String,
    /// Actions, in order.
    pub actions: Vec<Action>,
}

/// Frame an action's positions and directions are given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Frame {
    /// The object's frame, at the pose the teacher believes it has.
    #[default]
    Object,
    /// The world.
    World,
}

/// When a slide ends.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Until {
    /// The tool has dropped by this much (m) since the slide began.
    Drop(f64),
    /// A force against the motion exceeds this (N).
    Contact(f64),
}

/// A parameterised teaching primitive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Action {
    /// Free motion to a pose (a minimum-jerk path), stopping early if the force exceeds
    /// `force_limit`.
    MoveTo {
        /// Frame of `position` and `yaw`.
        #[serde(default)]
        frame: Frame,
        /// Tool position (m).
        position: [f64; 3],
        /// Tool yaw relative to the frame (rad).
        #[serde(default)]
        yaw: f64,
        /// Mean speed (m/s).
        speed: f64,
        /// Force at which the teacher stops (N).
        #[serde(default = "default_force_limit")]
        force_limit: f64,
    },
    /// Relative free motion in the world frame, holding `press` newtons downwards if given.
    MoveBy {
        /// Displacement (m).
        offset: [f64; 3],
        /// Mean speed (m/s).
        speed: f64,
        /// Downward feed-forward force (N).
        #[serde(default)]
        press: f64,
    },
    /// Move along a direction until a force against it exceeds `threshold`, then press.
    UntilContact {
        /// Frame of `direction`.
        #[serde(default)]
        frame: Frame,
        /// Direction of motion.
        direction: [f64; 3],
        /// Speed (m/s).
        speed: f64,
        /// Contact force threshold (N).
        threshold: f64,
        /// Force kept along the direction after contact (N).
        press: f64,
        /// Farthest the teacher goes (m).
        max_distance: f64,
    },
    /// Slide along a horizontal direction pressing down, until a drop or a contact.
    Slide {
        /// Frame of `direction`.
        #[serde(default)]
        frame: Frame,
        /// Direction of motion (its vertical part is ignored).
        direction: [f64; 3],
        /// Speed (m/s).
        speed: f64,
        /// Downward force (N).
        press: f64,
        /// When to stop.
        until: Until,
        /// Farthest the teacher goes (m).
        max_distance: f64,
    },
    /// Close the hand with a grip force limit (N).
    Close {
        /// Grip force (N).
        force: f64,
    },
    /// Open the hand.
    Open,
    /// Rotate about the tool axis while pressing down.
    Twist {
        /// Angle (rad), positive counter-clockwise seen from above.
        angle: f64,
        /// Angular speed (rad/s).
        speed: f64,
        /// Downward force (N).
        press: f64,
    },
    /// Hold still.
    Wait {
        /// Duration (s).
        duration: f64,
    },
}

fn default_force_limit() -> f64 {
    15.0
}

/// How success is judged from the simulated outcome.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Success {
    /// The object was lifted at least `min_lift` and ends standing on the table, released.
    LiftedAndPlaced {
        /// Least lift (m).
        min_lift: f64,
    },
    /// The screw turned at least `min_angle` (rad).
    ScrewTurned {
        /// Least angle (rad).
        min_angle: f64,
    },
    /// The peg's bottom ends at least `min_depth` below the board's top surface.
    Inserted {
        /// Least depth (m).
        min_depth: f64,
    },
}

/// An injectable failure and its kind (the label written to `truth.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Failure {
    /// Failure kind, e.g. `"pose_error"`.
    pub kind: String,
    /// Relative frequency among the failures.
    #[serde(default = "one")]
    pub weight: f64,
    /// Error of the object pose the teacher acts on: horizontal distance (m), any direction.
    #[serde(default)]
    pub object_error: Option<Range>,
    /// Error of the believed object yaw (rad, ±).
    #[serde(default)]
    pub yaw_error: f64,
    /// Offsets added to the targets of named steps (m, object frame).
    #[serde(default)]
    pub step_offsets: Vec<StepOffset>,
    /// Steps skipped entirely.
    #[serde(default)]
    pub skip_steps: Vec<String>,
    /// Factor on every grip force.
    #[serde(default = "one")]
    pub grip_scale: f64,
    /// Factor on the friction coefficient.
    #[serde(default = "one")]
    pub friction_scale: f64,
}

/// An offset of a step's targets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepOffset {
    /// The step.
    pub step: String,
    /// Offset (m): each axis drawn uniformly from `[-v, v]` when `random`, else exactly `v`.
    pub offset: [f64; 3],
    /// Whether `offset` is a spread rather than a fixed value.
    #[serde(default)]
    pub random: bool,
}

fn one() -> f64 {
    1.0
}

/// A scene file that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// Neither a shipped task nor a readable file (the reason follows in the error's source).
    #[error("{path}: not a shipped task (grasp, unscrew, peg) and no scene file can be read there")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// The JSON is malformed or a field is wrong.
    #[error("{path}, line {line}, column {column}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A value is out of range.
    #[error("{path}: {field}: {message}")]
    Invalid {
        /// The file.
        path: String,
        /// The field at fault.
        field: String,
        /// What is wrong.
        message: String,
    },
}

/// The scenes shipped with the simulator.
pub const BUILTIN: [(&str, &str); 3] = [
    ("grasp", include_str!("../scenes/grasp.json")),
    ("unscrew", include_str!("../scenes/unscrew.json")),
    ("peg", include_str!("../scenes/peg.json")),
];

impl Scene {
    /// A shipped scene by name (`grasp`, `unscrew`, `peg`), or a scene file.
    pub fn load(name_or_path: &str) -> Result<Self, SceneError> {
        if let Some((name, text)) = BUILTIN.iter().find(|(n, _)| *n == name_or_path) {
            return Self::parse(&format!("<builtin {name}>"), text);
        }
        let path = Path::new(name_or_path);
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&path.display().to_string(), &text)
    }

    /// Parses and checks a scene; `origin` names it in errors.
    pub fn parse(origin: &str, text: &str) -> Result<Self, SceneError> {
        let scene: Scene = serde_json::from_str(text).map_err(|e| SceneError::Parse {
            path: origin.to_owned(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })?;
        scene.check(origin)?;
        Ok(scene)
    }

    fn check(&self, origin: &str) -> Result<(), SceneError> {
        let invalid = |field: &str, message: &str| SceneError::Invalid {
            path: origin.to_owned(),
            field: field.to_owned(),
            message: message.to_owned(),
        };
        if self.steps.is_empty() {
            return Err(invalid("steps", "a scene needs at least one step"));
        }
        if !(self.friction.min > 0.0 && self.friction.min <= self.friction.max) {
            return Err(invalid("friction", "needs 0 < min <= max"));
        }
        let h = &self.hand;
        for (field, v) in [
            ("hand.open_aperture", h.open_aperture),
            ("hand.close_speed", h.close_speed),
            ("hand.finger_length", h.finger_length),
            ("hand.tip_radius", h.tip_radius),
            ("hand.skin_stiffness", h.skin_stiffness),
            ("hand.grip_force", h.grip_force),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(field, "must be a positive number"));
            }
        }
        for step in &self.steps {
            for action in &step.actions {
                let speed = match action {
                    Action::MoveTo { speed, .. }
                    | Action::MoveBy { speed, .. }
                    | Action::UntilContact { speed, .. }
                    | Action::Slide { speed, .. }
                    | Action::Twist { speed, .. } => *speed,
                    _ => 1.0,
                };
                if !(speed.is_finite() && speed > 0.0) {
                    return Err(invalid(
                        &format!("steps.{}.speed", step.name),
                        "must be a positive number",
                    ));
                }
            }
        }
        for failure in &self.failures {
            for name in failure
                .skip_steps
                .iter()
                .chain(failure.step_offsets.iter().map(|o| &o.step))
            {
                if !self.steps.iter().any(|s| &s.name == name) {
                    return Err(invalid(
                        &format!("failures.{}", failure.kind),
                        &format!("no step named {name:?}"),
                    ));
                }
            }
        }
        Ok(())
    }
}
