//! Executions: a scene drawn, demonstrated by the teacher on the simulated robot, judged
//! from the simulated outcome, and turned into a recording and its ground truth.

use nalgebra::Vector3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde::Serialize;

use manigraph::robot::SensorFrame;
use manigraph::robot::recorded::frames_to_recording;
use manigraph::signals::Recording;

use crate::biotac::BioTacModel;
use crate::robot::{ContactInterval, SimRobot};
use crate::scene::{Object, Placement, Scene, Success};
use crate::teacher::{Deviation, PrimitiveInterval, Teacher};
use crate::world::{ObjectState, Physics, World};

/// Attempts per requested execution before giving up on a scene.
const ATTEMPTS: u64 = 100;

/// One simulated execution.
#[derive(Debug, Clone)]
pub struct Execution {
    /// Name, e.g. `peg-demo-003`.
    pub name: String,
    /// What the robot measured.
    pub recording: Recording,
    /// The ground truth, for scoring only.
    pub truth: Truth,
}

/// Ground truth of an execution, written as `NAME.truth.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Truth {
    /// Schema version of this file.
    pub schema_version: u32,
    /// Task name.
    pub task: String,
    /// `"success"` or the failure kind.
    pub outcome: String,
    /// The teacher's primitives and their intervals (s).
    pub primitives: Vec<PrimitiveInterval>,
    /// Contact intervals per pair (s).
    pub contacts: Vec<ContactInterval>,
    /// Contact onsets and releases, in time order.
    pub events: Vec<ContactEvent>,
    /// The true object pose: position (m) and yaw (rad).
    pub object_position: [f64; 3],
    /// The true object yaw (rad).
    pub object_yaw: f64,
    /// Drawn friction coefficient.
    pub friction: f64,
    /// What was measured of the outcome (lift, screw angle or insertion depth).
    pub outcome_measure: f64,
}

/// A contact onset or release.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactEvent {
    /// Time (s).
    pub time: f64,
    /// Contact pair.
    pub pair: String,
    /// `"onset"` or `"release"`.
    pub kind: String,
}

/// A scene that cannot produce what was asked.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    /// No attempt gave the wanted outcome.
    #[error(
        "scene {scene}: no {wanted} execution in {ATTEMPTS} attempts (the scene's noise or failures do not give one)"
    )]
    Unreachable {
        /// Scene name.
        scene: String,
        /// What was wanted.
        wanted: String,
    },
    /// Failures were asked of a scene that defines none.
    #[error("scene {0}: failures were asked for but the scene defines none")]
    NoFailures(String),
}

/// SplitMix64: independent seeds from one seed and a path of indices.
pub fn derive_seed(seed: u64, path: &[u64]) -> u64 {
    let mut x = seed;
    for &p in path {
        x ^= p
            .wrapping_add(0x9E37_79B9_7F4A_7C15)
            .wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        x ^= x >> 31;
    }
    x
}

fn spread(rng: &mut StdRng, half: f64) -> f64 {
    if half > 0.0 {
        rng.random_range(-half..=half)
    } else {
        0.0
    }
}

/// What a failure injects, drawn.
#[derive(Debug, Clone)]
struct Injected {
    kind: String,
    deviation: Deviation,
    grip_scale: f64,
    friction_scale: f64,
}

fn draw_failure(scene: &Scene, rng: &mut StdRng) -> Option<Injected> {
    let total: f64 = scene.failures.iter().map(|f| f.weight.max(0.0)).sum();
    if scene.failures.is_empty() || total <= 0.0 {
        return None;
    }
    let mut pick = rng.random_range(0.0..total);
    let failure = scene
        .failures
        .iter()
        .find(|f| {
            pick -= f.weight.max(0.0);
            pick < 0.0
        })
        .unwrap_or(&scene.failures[scene.failures.len() - 1]);
    Some(draw_injection(failure, rng))
}

fn draw_injection(failure: &crate::scene::Failure, rng: &mut StdRng) -> Injected {
    let mut deviation = Deviation::default();
    if let Some(range) = failure.object_error {
        let distance = rng.random_range(range.min..=range.max.max(range.min));
        let angle = rng.random_range(0.0..std::f64::consts::TAU);
        deviation.position_error =
            Vector3::new(distance * angle.cos(), distance * angle.sin(), 0.0);
    }
    deviation.yaw_error = spread(rng, failure.yaw_error);
    for offset in &failure.step_offsets {
        let v = if offset.random {
            Vector3::new(
                spread(rng, offset.offset[0]),
                spread(rng, offset.offset[1]),
                spread(rng, offset.offset[2]),
            )
        } else {
            Vector3::from(offset.offset)
        };
        deviation.step_offsets.push((offset.step.clone(), v));
    }
    deviation.skip_steps = failure.skip_steps.clone();
    Injected {
        kind: failure.kind.clone(),
        deviation,
        grip_scale: failure.grip_scale,
        friction_scale: failure.friction_scale,
    }
}

/// A position and yaw drawn within a placement's spread (x, y, z, then yaw).
fn draw_placement(rng: &mut StdRng, place: &Placement) -> (Vector3<f64>, f64) {
    let position =
        Vector3::from_fn(|i, _| place.position[i] + spread(rng, place.position_spread[i]));
    (position, place.yaw + spread(rng, place.yaw_spread))
}

/// A scene drawn from a seed: the robot in its starting state and the teacher who will
/// demonstrate on it.
struct Prepared {
    robot: SimRobot,
    teacher: Teacher,
    object_position: Vector3<f64>,
    object_yaw: f64,
    friction: f64,
}

/// Draws `scene` from `seed`, with a failure injected if given.
fn prepare(scene: &Scene, seed: u64, injected: Option<&Injected>) -> Prepared {
    let mut rng = StdRng::seed_from_u64(seed);
    let (object_position, object_yaw) = draw_placement(&mut rng, &scene.object_pose);
    let (tool_position, tool_yaw) = draw_placement(&mut rng, &scene.start);
    let friction = rng.random_range(scene.friction.min..=scene.friction.max)
        * injected.map_or(1.0, |i| i.friction_scale);
    let breakaway = match &scene.object {
        Object::Screw {
            breakaway_torque, ..
        } => rng.random_range(breakaway_torque.min..=breakaway_torque.max),
        _ => 0.0,
    };
    let physics = Physics {
        friction,
        grip_scale: injected.map_or(1.0, |i| i.grip_scale),
    };
    let world = World::new(
        &scene.tool,
        &scene.hand,
        scene.table_height,
        &scene.object,
        object_position,
        object_yaw,
        breakaway,
        physics,
        tool_position,
        tool_yaw,
    );
    let robot = SimRobot::new(
        world,
        &BioTacModel::default(),
        scene.noise.clone(),
        derive_seed(seed, &[1]),
    );
    let deviation = injected.map(|i| i.deviation.clone()).unwrap_or_default();
    let teacher = Teacher::new(
        scene,
        object_position,
        object_yaw,
        deviation,
        derive_seed(seed, &[2]),
    );
    Prepared {
        robot,
        teacher,
        object_position,
        object_yaw,
        friction,
    }
}

/// The failure of kind `failure` of `scene`, drawn for `seed`; `Some(None)` for no failure,
/// `None` when the scene has no such kind.
fn injected_for(scene: &Scene, seed: u64, failure: Option<&str>) -> Option<Option<Injected>> {
    match failure {
        Some(kind) => {
            let failure = scene.failures.iter().find(|f| f.kind == kind)?;
            let mut rng = StdRng::seed_from_u64(derive_seed(seed, &[3]));
            Some(Some(draw_injection(failure, &mut rng)))
        }
        None => Some(None),
    }
}

/// The teacher's first `steps` steps of `scene` drawn from `seed` (the same draw as
/// [`execute`] with the same seed and failure), on the simulated robot; returns the robot in
/// the state they left it, for exploring or replaying from there, and the frames measured.
/// `None` when the scene has no failure of kind `failure`.
pub fn run_steps(
    scene: &Scene,
    seed: u64,
    failure: Option<&str>,
    steps: usize,
) -> Option<(SimRobot, Vec<SensorFrame>)> {
    let injected = injected_for(scene, seed, failure)?;
    let Prepared {
        mut robot,
        mut teacher,
        ..
    } = prepare(scene, seed, injected.as_ref());
    let mut partial = scene.clone();
    partial.steps.truncate(steps);
    let mut frames = Vec::new();
    match teacher.demonstrate(&partial, &mut robot, &mut frames) {
        Ok(_) => {}
        Err(never) => match never {},
    }
    Some((robot, frames))
}

/// Runs one execution of `scene` from `seed`, with a failure injected if given.
fn run(scene: &Scene, seed: u64, injected: Option<&Injected>) -> (Recording, Truth, bool) {
    let Prepared {
        mut robot,
        mut teacher,
        object_position,
        object_yaw,
        friction,
    } = prepare(scene, seed, injected);
    let mut frames = Vec::new();
    let primitives = match teacher.demonstrate(scene, &mut robot, &mut frames) {
        Ok(p) => p,
        Err(never) => match never {},
    };
    let (succeeded, measure) = judge(scene, &robot);
    let contacts = robot.contact_intervals();
    let mut events: Vec<ContactEvent> = contacts
        .iter()
        .flat_map(|c| {
            let release = (c.end < robot.world().time).then(|| ContactEvent {
                time: c.end,
                pair: c.pair.clone(),
                kind: "release".into(),
            });
            std::iter::once(ContactEvent {
                time: c.start,
                pair: c.pair.clone(),
                kind: "onset".into(),
            })
            .chain(release)
        })
        .collect();
    events.sort_by(|a, b| a.time.total_cmp(&b.time).then(a.pair.cmp(&b.pair)));
    let outcome = match (succeeded, injected) {
        (true, _) => "success".to_owned(),
        (false, Some(i)) => i.kind.clone(),
        (false, None) => "teacher_error".to_owned(),
    };
    let truth = Truth {
        schema_version: 1,
        task: scene.name.clone(),
        outcome,
        primitives,
        contacts,
        events,
        object_position: object_position.into(),
        object_yaw,
        friction,
        outcome_measure: measure,
    };
    (frames_to_recording(&frames), truth, succeeded)
}

/// Height above the table (m) below which a cylinder counts as standing on it.
const PLACED_TOLERANCE: f64 = 0.001;

/// Success of an execution from the simulated outcome, and the measured quantity.
///
/// Grasp: the cylinder's highest lift (m), placed means standing on the table again, held
/// or let go, never dropped; unscrew: the screw's turn (rad); peg: the peg's depth below the
/// board's top (m).
pub fn judge(scene: &Scene, robot: &SimRobot) -> (bool, f64) {
    let world = robot.world();
    let board_top = match &world.object {
        ObjectState::Board(b) => b.position.z,
        _ => 0.0,
    };
    match (scene.success, &world.object) {
        (Success::LiftedAndPlaced { min_lift }, ObjectState::Cylinder(c)) => {
            // Back on the table, let go of or still held (the paper's demonstrations end
            // with the cylinder placed and still in the grasp).
            let placed = !c.dropped && c.position.z <= scene.table_height + PLACED_TOLERANCE;
            (c.max_lift >= min_lift && placed, c.max_lift)
        }
        (Success::ScrewTurned { min_angle }, ObjectState::Screw(s)) => {
            (s.angle >= min_angle, s.angle)
        }
        (Success::Inserted { min_depth }, ObjectState::Board(_)) => {
            let length = match scene.tool {
                crate::scene::Tool::Peg { length, .. } => length,
                _ => 0.0,
            };
            let depth = board_top - (world.position.z - length);
            (depth >= min_depth, depth)
        }
        // A success rule that does not fit the object never holds.
        _ => (false, 0.0),
    }
}

/// One execution from `seed` whatever its outcome, with the failure of kind `failure`
/// injected if given (`None` when the scene has no such kind).
pub fn execute(scene: &Scene, seed: u64, failure: Option<&str>) -> Option<Execution> {
    let injected = injected_for(scene, seed, failure)?;
    let (recording, truth, _) = run(scene, seed, injected.as_ref());
    Some(Execution {
        name: format!("{}-{}-{seed}", scene.name, failure.unwrap_or("demo")),
        recording,
        truth,
    })
}

/// Simulates `demos` successful demonstrations and `failures` failed executions.
///
/// Each execution draws its object pose, friction and sensors from a seed derived from
/// `seed`; an attempt whose outcome is not the one wanted (a demonstration that failed, a
/// failure that succeeded anyway) is discarded and redrawn, up to 100 times.
pub fn simulate(
    scene: &Scene,
    demos: usize,
    failures: usize,
    seed: u64,
) -> Result<Vec<Execution>, SimulateError> {
    let mut out = Vec::with_capacity(demos + failures);
    for i in 0..demos {
        out.push(simulate_one(scene, seed, i, false)?);
    }
    if failures > 0 && scene.failures.is_empty() {
        return Err(SimulateError::NoFailures(scene.name.clone()));
    }
    for i in 0..failures {
        out.push(simulate_one(scene, seed, i, true)?);
    }
    Ok(out)
}

/// The `index`-th demonstration (or failed execution) of `scene` under `seed`.
pub fn simulate_one(
    scene: &Scene,
    seed: u64,
    index: usize,
    failure: bool,
) -> Result<Execution, SimulateError> {
    for attempt in 0..ATTEMPTS {
        let sub = derive_seed(seed, &[failure as u64, index as u64, attempt]);
        let injected = if failure {
            let mut rng = StdRng::seed_from_u64(derive_seed(sub, &[3]));
            draw_failure(scene, &mut rng)
        } else {
            None
        };
        let (recording, truth, succeeded) = run(scene, sub, injected.as_ref());
        if succeeded != failure {
            let kind = if failure { "failure" } else { "demo" };
            return Ok(Execution {
                name: format!("{}-{kind}-{index:03}", scene.name),
                recording,
                truth,
            });
        }
    }
    Err(SimulateError::Unreachable {
        scene: scene.name.clone(),
        wanted: if failure { "failed" } else { "successful" }.to_owned(),
    })
}

/// One execution with a named failure kind injected (for tests and evaluation).
pub fn simulate_failure_kind(
    scene: &Scene,
    kind: &str,
    seed: u64,
) -> Option<Result<Execution, SimulateError>> {
    let failure = scene.failures.iter().find(|f| f.kind == kind)?;
    for attempt in 0..ATTEMPTS {
        let sub = derive_seed(seed, &[7, attempt]);
        let mut rng = StdRng::seed_from_u64(derive_seed(sub, &[3]));
        let injected = draw_injection(failure, &mut rng);
        let (recording, truth, succeeded) = run(scene, sub, Some(&injected));
        if !succeeded {
            return Some(Ok(Execution {
                name: format!("{}-{kind}-{seed}", scene.name),
                recording,
                truth,
            }));
        }
    }
    Some(Err(SimulateError::Unreachable {
        scene: scene.name.clone(),
        wanted: format!("{kind} failed"),
    }))
}
