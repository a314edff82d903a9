//! The paper's evaluation (Sec. IV-D) on fresh simulated data: demonstrations → segments →
//! skill graph → replays with exploration (successful and with injected faults) →
//! contact modes → manipulation graph → monitored test executions, scored per
//! ground-truth class, with each failure class also held out of training to test novelty.
//!
//! Faults are the scene's failure kinds, injected into replays of the task's most frequent
//! traversal (the chain): a kind with an `object_error` is a pose error that arises at one
//! step of the chain at a time and stays for the rest of it — the goals from that step on
//! displaced by one distance drawn from that range, in a random horizontal direction, as if
//! the object were not where the robot believes from then on (the kind's yaw spread is not
//! used, goals keep their orientation); its `skip_steps` drop the learned skills standing
//! for those teacher steps (the skills whose demonstrated segments end in them, and the one
//! under way when they end), its `step_offsets` displace the goals of those skills and of
//! the ones after them until a skill of a later step that moves to a place again (as the
//! teacher's relative moves carry a displaced step's error on), and the skills after
//! skipped ones are displaced alike by the move the skipped ones would have made; its grip
//! and friction scales change the physics. A fault that leaves the task
//! successful was harmless and is drawn again (at most `FAULT_ATTEMPTS`, 6, times); a kind
//! or step where no drawn fault makes the task fail has no failure class.
//!
//! The ground truth of each executed skill is the simulator's contact state at its end
//! ([`ContactState`]), as an experimenter would label it: a skill of a faulty execution
//! failed when its contact state is not one the same skill ended in during the successful
//! replays, training and test (a skill's successes end in several states — a slide into a
//! groove with the peg touching its wall or not — and ten replays miss some). The first
//! skill that failed is labelled with the contact state it ended in — the failure class,
//! whatever fault led there — and the execution stops being monitored there; the skills
//! before it are successes. A faulty execution whose task failed although every skill ended
//! in a contact state seen in successes has no skill to blame: it is counted
//! ([`FaultSummary::unobserved`]), not scored.
//!
//! Each failure class is held out of training in turn and its failed test executions are
//! monitored without it; a class they reached fewer than
//! [`Protocol::novelty_executions`] times gets more, drawn for that test only, so that its
//! novelty rate is not a rate over one or two executions.
//!
//! Each fault kind of the scene is held out too ([`Evaluation::novel_kinds`]): every
//! training execution with it left out, its failed test executions monitored. Touch tells
//! contact states, not their causes, so a kind whose executions end where another kind's
//! do is recognised as that known failure there, not found novel.

use manigraph::explore::{TactileSignature, TipRest};
use manigraph::manipulation::{
    ManipulationGraph, ManipulationGraphParams, NOVEL, Observation, SUCCESS,
};
use manigraph::modes::ModeError;
use manigraph::replay::Replay;
use manigraph::robot::Robot;
use manigraph::skills::{DemoSegmentation, SkillError, SkillGraph, SkillGraphParams};
use nalgebra::Vector3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};

use crate::execution::{Execution, SimulateError, derive_seed, judge, run_steps, simulate};
use crate::scene::{Action, Range, Scene};
use crate::world::ContactState;

/// Frames at the start of a replay, before any contact, that give the fingertips' rest.
const REST_FRAMES: usize = 20;

/// Draws per skill before deciding that pose errors there are harmless.
const FAULT_ATTEMPTS: usize = 6;

/// Faulty executions drawn per execution a held-out failure class still wants for the
/// novelty test ([`Protocol::novelty_executions`]) before it makes do with fewer.
pub const NOVELTY_ATTEMPTS: usize = 4;

/// How many executions of each kind.
#[derive(Debug, Clone, PartialEq)]
pub struct Protocol {
    /// Demonstrations (the paper: grasp 15, unscrew 10, peg 20).
    pub demos: usize,
    /// Successful training traversals (default 10).
    pub training_traversals: usize,
    /// Failed training executions per skill where failures occur (default 10).
    pub training_failures: usize,
    /// Successful test executions.
    pub test_successes: usize,
    /// Failed test executions.
    pub test_failures: usize,
    /// Test executions each held-out failure class gets at least for the novelty test: a
    /// class the failed test executions reached fewer times gets more faulty executions,
    /// drawn from the kinds and sites that led to it in training and kept when they end in
    /// it (at most [`NOVELTY_ATTEMPTS`] draws per execution wanted), used for that test only
    /// (default 10; 0 scores only the failed test executions).
    pub novelty_executions: usize,
    /// Seed of everything.
    pub seed: u64,
}

impl Protocol {
    /// The paper's counts for a shipped task (`grasp` 15, `unscrew` 10, `peg` 20
    /// demonstrations, 10 by default), 10 training traversals and 10 failures per skill, and
    /// `successes` + `failures` test executions.
    pub fn for_task(task: &str, successes: usize, failures: usize, seed: u64) -> Self {
        let demos = match task {
            "grasp" => 15,
            "peg" => 20,
            _ => 10,
        };
        Self {
            demos,
            training_traversals: 10,
            training_failures: 10,
            test_successes: successes,
            test_failures: failures,
            novelty_executions: 10,
            seed,
        }
    }
}

/// Scores of one ground-truth class: a skill with one outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassScore {
    /// Skill id.
    pub skill: usize,
    /// `"success"` or the failure kind.
    pub truth: String,
    /// Monitored executions of the class.
    pub executions: usize,
    /// Those the monitor labelled with the truth.
    pub correct: usize,
    /// `correct / executions`.
    pub rate: f64,
    /// Those the monitor called a failure of any kind, known or novel (for a success
    /// class: its false alarms; for a failure class: the failures the robot would stop at).
    pub flagged: usize,
}

/// Novelty detection of one failure (a contact state) held out of training, at every skill.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NoveltyScore {
    /// The failure left out of training: its contact state.
    pub held_out: String,
    /// Test executions that ended in it, with those drawn for this test only.
    pub executions: usize,
    /// Of those, the ones drawn for this test only ([`Protocol::novelty_executions`]).
    pub drawn: usize,
    /// Those the monitor trained without it called novel.
    pub detected: usize,
    /// `detected / executions`.
    pub rate: f64,
    /// What the monitor trained without it called its executions: `"novel"`,
    /// `"success"` or a known failure kind → count.
    pub labels: BTreeMap<String, usize>,
}

/// How one failure kind was injected and how often it could be scored.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultSummary {
    /// The kind.
    pub kind: String,
    /// The chain steps where it did harm: the steps a pose error was harmful at (one at a
    /// time), or the steps a kind's offsets and skips touch (empty for a kind that changes
    /// only the physics, or was harmless: then `training` is 0).
    pub steps: Vec<usize>,
    /// Harmful training executions with it (the task failed).
    pub training: usize,
    /// Harmful test executions with it.
    pub test: usize,
    /// Harmful executions with it drawn for the novelty test only, whatever they ended in.
    pub novelty: usize,
    /// Harmful executions (training and test) where every skill ended in a contact state
    /// seen in successes: no skill to blame, not scored.
    pub unobserved: usize,
    /// The failures it caused: `"skill K: contact state"` → count (training and test).
    pub outcomes: BTreeMap<String, usize>,
}

impl FaultSummary {
    /// Counts one harmful execution's labelled observations (`None`: unobserved) and
    /// keeps them in `into`.
    fn record(&mut self, observed: Option<Vec<Observation>>, into: &mut Vec<Vec<Observation>>) {
        match observed {
            Some(o) => {
                if let Some(last) = o.last() {
                    *self
                        .outcomes
                        .entry(format!("skill {}: {}", last.skill, last.outcome))
                        .or_default() += 1;
                }
                into.push(o);
            }
            None => self.unobserved += 1,
        }
    }
}

/// The result of [`evaluate`], written as `EVAL.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// Task name.
    pub task: String,
    /// Per class.
    pub classes: Vec<ClassScore>,
    /// Truth label → monitor label → count, over every monitored skill.
    pub confusion: BTreeMap<String, BTreeMap<String, usize>>,
    /// Share of successful skills the monitor called anything but a success.
    pub false_alarm_rate: f64,
    /// Per failure class (contact state) held out of training.
    pub novel: Vec<NoveltyScore>,
    /// Per fault kind of the scene held out of training: every training execution with
    /// that fault left out, its failed test executions monitored ([`NoveltyScore::drawn`]
    /// is 0). A kind whose executions end where another kind's do is not novel there.
    pub novel_kinds: Vec<NoveltyScore>,
    /// Mean rate over the classes.
    pub overall_rate: f64,
    /// How each failure kind of the scene was injected and what came of it.
    pub faults: Vec<FaultSummary>,
    /// Skills learned.
    pub skills: usize,
    /// Contact modes found (all kinds trained).
    pub modes: usize,
}

/// What the evaluation produced besides its scores: the learned models.
#[derive(Debug, Clone)]
pub struct Models {
    /// The skill graph.
    pub skills: SkillGraph,
    /// The manipulation graph (every kind trained).
    pub manipulation: ManipulationGraph,
    /// The training observations, in the order of the manipulation graph's mode labels.
    pub training: Vec<Observation>,
    /// The monitored test observations (successful and failed, every kind trained).
    pub tested: Vec<Observation>,
    /// The failed executions drawn for the novelty test only: the last observation of each
    /// ([`Protocol::novelty_executions`]).
    pub drawn: Vec<Observation>,
}

/// What can go wrong.
#[derive(Debug, thiserror::Error)]
pub enum EvaluateError {
    /// Simulation failed.
    #[error("simulation: {0}")]
    Simulation(#[from] SimulateError),
    /// Skill learning failed.
    #[error("skills: {0}")]
    Skills(#[from] SkillError),
    /// Mode discovery failed.
    #[error("modes: {0}")]
    Modes(#[from] ModeError),
    /// A replay failed.
    #[error("replay: {0}")]
    Replay(String),
    /// Nothing to evaluate.
    #[error("{0}")]
    Empty(String),
}

/// One replayed execution: per executed skill its signature and the contact state at its
/// end, and whether the task succeeded.
struct Replayed {
    skills: Vec<(usize, Option<TactileSignature>, Option<ContactState>)>,
    success: bool,
}

/// A fault to inject: goal offsets at traversal steps and steps dropped.
#[derive(Debug, Clone, Default)]
struct Fault {
    offsets: Vec<(usize, Vector3<f64>)>,
    skipped: BTreeSet<usize>,
}

/// Replays `traversal` on a fresh draw from `seed` (with the physics of failure `kind` if
/// given) with `fault` injected.
fn replay_once(
    scene: &Scene,
    graph: &SkillGraph,
    traversal: &[usize],
    seed: u64,
    kind: Option<&str>,
    fault: &Fault,
) -> Result<Replayed, EvaluateError> {
    let (mut robot, _) = run_steps(scene, seed, kind, 0)
        .ok_or_else(|| EvaluateError::Empty("scene cannot be drawn".into()))?;
    // Dropped steps go; the offsets follow their steps to their new places.
    let kept: Vec<usize> = (0..traversal.len())
        .filter(|i| !fault.skipped.contains(i))
        .collect();
    let executed: Vec<usize> = kept.iter().map(|&i| traversal[i]).collect();
    let offsets: Vec<(usize, Vector3<f64>)> = fault
        .offsets
        .iter()
        .filter_map(|&(at, d)| kept.iter().position(|&i| i == at).map(|new| (new, d)))
        .collect();
    let replay = Replay::default();
    let exploration = replay.exploration.clone().unwrap_or_default();
    let period = robot.period();
    let runs = replay
        .run_with_offsets(&mut robot, graph, &executed, &offsets)
        .map_err(|e| EvaluateError::Replay(e.to_string()))?;
    let success = judge(scene, &robot).0;
    let rest = runs
        .first()
        .map(|r| TipRest::from_frames(&r.frames[..REST_FRAMES.min(r.frames.len())]))
        .unwrap_or_default();
    let skills = runs
        .iter()
        .map(|r| {
            let state = r.frames.last().and_then(|f| robot.contact_state_at(f.time));
            let signature =
                TactileSignature::from_exploration(&exploration, period, &r.exploration, &rest);
            (r.skill, signature, state)
        })
        .collect();
    Ok(Replayed { skills, success })
}

/// The contact states each skill ended in during successful replays.
type SuccessStates = BTreeMap<usize, BTreeSet<ContactState>>;

/// Observations of a replay whose every skill succeeded.
fn all_successes(replayed: &Replayed) -> Vec<Observation> {
    replayed
        .skills
        .iter()
        .filter_map(|(skill, signature, _)| {
            Some(Observation {
                skill: *skill,
                signature: signature.clone()?,
                outcome: SUCCESS.to_owned(),
            })
        })
        .collect()
}

/// Observations of a faulty replay up to its first failed skill, which is labelled with
/// the contact state it ended in; `None` when no skill ended in a contact state outside
/// `nominal` (or the failed one has no signature).
fn up_to_failure(replayed: &Replayed, nominal: &SuccessStates) -> Option<Vec<Observation>> {
    let mut out = Vec::new();
    for (skill, signature, state) in &replayed.skills {
        let failure = match (state, nominal.get(skill)) {
            (Some(state), Some(states)) if !states.contains(state) => Some(state.to_string()),
            _ => None,
        };
        out.push(Observation {
            skill: *skill,
            signature: signature.clone()?,
            outcome: failure.clone().unwrap_or_else(|| SUCCESS.to_owned()),
        });
        if failure.is_some() {
            return Some(out);
        }
    }
    None
}

/// How a failure kind of the scene is injected into the chain.
#[derive(Debug, Clone)]
struct FaultKind {
    kind: String,
    /// A pose error that arises at one step at a time and stays for the rest of the chain
    /// (`steps` long), its distance drawn from this range.
    per_step: Option<Range>,
    /// Length of the chain.
    steps: usize,
    /// Offsets (task frame; drawn within ± when random, once for all the steps they
    /// displace) over ranges of chain steps.
    offsets: Vec<(std::ops::Range<usize>, Vector3<f64>, bool)>,
    /// Chain steps dropped.
    skipped: BTreeSet<usize>,
}

impl FaultKind {
    /// The fault injected at `step` (for a per-step kind), drawn from `rng`.
    fn draw(&self, step: Option<usize>, rng: &mut StdRng) -> Fault {
        let mut offsets: Vec<(usize, Vector3<f64>)> = Vec::new();
        for (steps, v, random) in &self.offsets {
            let v = if *random {
                v.map(|half| {
                    if half > 0.0 {
                        rng.random_range(-half..=half)
                    } else {
                        0.0
                    }
                })
            } else {
                *v
            };
            offsets.extend(steps.clone().map(|at| (at, v)));
        }
        if let (Some(range), Some(step)) = (self.per_step, step) {
            let angle = rng.random_range(0.0..std::f64::consts::TAU);
            let r = rng.random_range(range.min..=range.max.max(range.min));
            let error = Vector3::new(r * angle.cos(), r * angle.sin(), 0.0);
            offsets.extend((step..self.steps).map(|at| (at, error)));
        }
        Fault {
            offsets,
            skipped: self.skipped.clone(),
        }
    }

    /// The steps where faults of this kind are tried: every step for a pose error, else
    /// the one fault as a whole (`None`).
    fn sites(&self) -> Vec<Option<usize>> {
        if self.per_step.is_some() {
            (0..self.steps).map(Some).collect()
        } else {
            vec![None]
        }
    }
}

/// How far (s) before its end a segment is judged to end in a teacher step: a learned
/// boundary lies where the next motion shows in the signals, up to about a tenth of a
/// second after the teacher began it (`scripts/score_sim_skills.py --lags`).
const END_TOLERANCE: f64 = 0.1;

/// The learned skills standing for each teacher step, from the demonstrations' ground
/// truth (learning never sees it): the skills whose segments end in the step (by majority
/// per skill; the end taken [`END_TOLERANCE`] early, at most half the segment), and the
/// skill whose segment is under way when the step ends (by majority per step) — the one
/// that finishes what the step does, or the longer skill it ends inside.
fn skills_of_steps(graph: &SkillGraph, demos: &[Execution]) -> BTreeMap<String, BTreeSet<usize>> {
    fn majority<K: Ord + Clone, V: Ord + Clone>(
        votes: BTreeMap<K, BTreeMap<V, usize>>,
    ) -> Vec<(K, V)> {
        votes
            .into_iter()
            .filter_map(|(k, v)| {
                let (best, _) = v
                    .into_iter()
                    .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))?;
                Some((k, best))
            })
            .collect()
    }
    let mut ends_in: BTreeMap<usize, BTreeMap<String, usize>> = BTreeMap::new();
    let mut under_way: BTreeMap<String, BTreeMap<usize, usize>> = BTreeMap::new();
    for (name, segments) in &graph.demos {
        let Some(demo) = demos.iter().find(|d| &d.name == name) else {
            continue;
        };
        let step_at = |t: f64| {
            demo.truth
                .primitives
                .iter()
                .find(|p| p.start <= t && t < p.end)
                .map(|p| p.name.clone())
        };
        let skill_at = |t: f64| {
            segments
                .iter()
                .find(|(s, _)| s.start <= t && t < s.end)
                .map(|(_, k)| *k)
        };
        for (segment, skill) in segments {
            let back = END_TOLERANCE.min(0.5 * (segment.end - segment.start));
            if let Some(step) = step_at(segment.end - back.max(1e-6)) {
                *ends_in.entry(*skill).or_default().entry(step).or_default() += 1;
            }
        }
        for p in &demo.truth.primitives {
            if let Some(skill) = skill_at(p.end - 1e-6) {
                *under_way
                    .entry(p.name.clone())
                    .or_default()
                    .entry(skill)
                    .or_default() += 1;
            }
        }
    }
    let mut out: BTreeMap<String, BTreeSet<usize>> = BTreeMap::new();
    for (skill, step) in majority(ends_in) {
        out.entry(step).or_default().insert(skill);
    }
    for (step, skill) in majority(under_way) {
        out.entry(step).or_default().insert(skill);
    }
    out
}

/// The scene's failure kinds as faults of `chain` (skills of `graph`).
///
/// A step offset displaces the goals from the first chain step standing for its teacher
/// step up to the first one standing only for a later teacher step that moves to an
/// absolute target ([`Action::MoveTo`]), or to the end of the chain: after the teacher's
/// displaced step, its relative moves (guarded moves, slides, lifts) start from where the
/// displaced one ended, so the error stays until something moves to a place again. The
/// replayed skills all move to goals, so an offset on one skill alone would be undone by
/// the next one (a grasp's descent 6 cm too high followed by a close at the right height).
/// Skipped steps likewise: the skills after them are displaced, over the same reach, by
/// the move the skipped skills would have made (the goal before them less the last of
/// theirs) — a twist after a skipped insertion turns where the tool hovered, as the
/// teacher's relative twist does, instead of going down to the seated goal.
fn fault_kinds(
    scene: &Scene,
    graph: &SkillGraph,
    chain: &[usize],
    skills: &BTreeMap<String, BTreeSet<usize>>,
) -> Vec<FaultKind> {
    let stands_for = |i: usize, name: &str| skills.get(name).is_some_and(|s| s.contains(&chain[i]));
    let at =
        |name: &str| -> Vec<usize> { (0..chain.len()).filter(|&i| stands_for(i, name)).collect() };
    // The first chain step from `from` on that stands only for a teacher step after `name`
    // that moves to a place again, or the chain's end.
    let placed_again = |from: usize, name: &str| -> usize {
        let later: Vec<&str> = scene
            .steps
            .iter()
            .skip_while(|s| s.name != name)
            .skip(1)
            .filter(|s| s.actions.iter().any(|a| matches!(a, Action::MoveTo { .. })))
            .map(|s| s.name.as_str())
            .collect();
        (from..chain.len())
            .find(|&i| !stands_for(i, name) && later.iter().any(|l| stands_for(i, l)))
            .unwrap_or(chain.len())
    };
    let goal = |i: usize| Vector3::from(graph.nodes[chain[i]].goal_pose.position);
    scene
        .failures
        .iter()
        .map(|f| {
            let mut offsets: Vec<(std::ops::Range<usize>, Vector3<f64>, bool)> = f
                .step_offsets
                .iter()
                .filter_map(|o| {
                    let first = *at(&o.step).first()?;
                    let reach = first..placed_again(first + 1, &o.step);
                    Some((reach, Vector3::from(o.offset), o.random))
                })
                .collect();
            let mut skipped = BTreeSet::new();
            for name in &f.skip_steps {
                let steps = at(name);
                skipped.extend(steps.iter().copied());
                // Each run of consecutive skipped chain steps, after the first step.
                let mut runs: Vec<(usize, usize)> = Vec::new();
                for &i in &steps {
                    match runs.last_mut() {
                        Some((_, end)) if *end == i => *end = i + 1,
                        _ => runs.push((i, i + 1)),
                    }
                }
                for (first, end) in runs.into_iter().filter(|&(first, _)| first > 0) {
                    let unmade = goal(first - 1) - goal(end - 1);
                    offsets.push((end..placed_again(end, name), unmade, false));
                }
            }
            FaultKind {
                kind: f.kind.clone(),
                per_step: f.object_error,
                steps: chain.len(),
                offsets,
                skipped,
            }
        })
        .collect()
}

/// A harmful fault of `kind` at `site`: the replay, or `None` after [`FAULT_ATTEMPTS`]
/// harmless draws.
fn harmful_fault(
    scene: &Scene,
    graph: &SkillGraph,
    chain: &[usize],
    kind: &FaultKind,
    site: Option<usize>,
    seed: u64,
) -> Result<Option<Replayed>, EvaluateError> {
    let mut rng = StdRng::seed_from_u64(seed);
    for attempt in 0..FAULT_ATTEMPTS {
        let fault = kind.draw(site, &mut rng);
        let draw = derive_seed(seed, &[attempt as u64]);
        let r = replay_once(scene, graph, chain, draw, Some(&kind.kind), &fault)?;
        if !r.success {
            return Ok(Some(r));
        }
    }
    Ok(None)
}

/// Those of `count` sampled traversals, each replayed on a fresh draw (seeds derived from
/// `seed`), that the simulator judges successful; `progress` hears the number (from 1) of
/// each replay before it runs.
fn successful_replays(
    scene: &Scene,
    graph: &SkillGraph,
    count: usize,
    seed: u64,
    progress: &mut dyn FnMut(usize),
) -> Result<Vec<Replayed>, EvaluateError> {
    let mut out = Vec::new();
    for k in 0..count {
        progress(k + 1);
        let s = derive_seed(seed, &[k as u64]);
        let traversal = graph.sample_traversal(s, 30);
        let r = replay_once(scene, graph, &traversal, s, None, &Fault::default())?;
        if r.success {
            out.push(r);
        }
    }
    Ok(out)
}

/// Runs the whole pipeline on fresh simulated data and scores the monitor.
pub fn evaluate(scene: &Scene, protocol: &Protocol) -> Result<(Evaluation, Models), EvaluateError> {
    evaluate_with_progress(scene, protocol, &mut |_| {})
}

/// The seed of the demonstrations an evaluation with `seed` learns from: `manigraph
/// simulate --seed` with it gives the same demonstrations (`examples/demo_seed.rs` prints
/// it).
///
/// ```
/// use manigraph_sim::evaluate::demonstration_seed;
/// assert_ne!(demonstration_seed(5772), 5772);
/// assert_eq!(demonstration_seed(5772), demonstration_seed(5772));
/// ```
pub fn demonstration_seed(seed: u64) -> u64 {
    derive_seed(seed, &[1])
}

/// [`evaluate`], telling `progress` what it is doing before each stage and replay.
pub fn evaluate_with_progress(
    scene: &Scene,
    protocol: &Protocol,
    progress: &mut dyn FnMut(&str),
) -> Result<(Evaluation, Models), EvaluateError> {
    let seed = protocol.seed;
    progress(&format!(
        "simulating and segmenting {} demonstrations",
        protocol.demos
    ));
    // Demonstrations → skills.
    let demos = simulate(scene, protocol.demos, 0, demonstration_seed(seed))?;
    let segmented = demos
        .iter()
        .map(|e| DemoSegmentation::default().segment(&e.name, &e.recording))
        .collect::<Result<Vec<_>, _>>()?;
    // A step a demonstration went without, where the others take it: the boundary the
    // detector missed, as `manigraph learn` restores it.
    let graph = SkillGraphParams::default()
        .learn(&segmented)?
        .restore_skipped(|step| {
            let demo = &demos[step.demo];
            DemoSegmentation::default().split_stretch(
                &demo.name,
                &demo.recording,
                step.start,
                step.end,
            )
        })?;
    // The most frequent traversal stands for the task; failures are injected into it.
    let chain = graph.sample_traversal(derive_seed(seed, &[2]), 30);
    let kinds = fault_kinds(scene, &graph, &chain, &skills_of_steps(&graph, &demos));

    // Training: successful traversals, the contact states they end their skills in, then
    // harmful faults of every kind.
    let successes = successful_replays(
        scene,
        &graph,
        protocol.training_traversals,
        derive_seed(seed, &[3]),
        &mut |k| {
            progress(&format!(
                "training replay {k} of {}",
                protocol.training_traversals
            ))
        },
    )?;
    if successes.is_empty() {
        return Err(EvaluateError::Empty(
            "no training replay of the learned skill graph succeeded".into(),
        ));
    }
    // The successful test executions, replayed now so that what success looks like is
    // known from every successful replay before any failure is labelled.
    let test_successes = successful_replays(
        scene,
        &graph,
        protocol.test_successes,
        derive_seed(seed, &[5]),
        &mut |k| {
            progress(&format!(
                "successful test {k} of {}",
                protocol.test_successes
            ))
        },
    )?;
    let mut nominal: SuccessStates = BTreeMap::new();
    for (skill, _, state) in successes
        .iter()
        .chain(&test_successes)
        .flat_map(|r| &r.skills)
    {
        if let Some(state) = state {
            nominal.entry(*skill).or_default().insert(*state);
        }
    }
    let successes: Vec<Vec<Observation>> = successes.iter().map(all_successes).collect();
    let mut summaries: Vec<FaultSummary> = kinds
        .iter()
        .map(|k| FaultSummary {
            kind: k.kind.clone(),
            steps: Vec::new(),
            training: 0,
            test: 0,
            novelty: 0,
            unobserved: 0,
            outcomes: BTreeMap::new(),
        })
        .collect();
    // The labelled training executions of every kind, and the sites where each did harm.
    let mut failures: Vec<Vec<Observation>> = Vec::new();
    // The fault kind (index into `kinds`) of each of `failures`.
    let mut failure_kinds: Vec<usize> = Vec::new();
    let mut harmful_sites: Vec<(usize, Option<usize>)> = Vec::new();
    // Failure class → the (kind, site) of each training execution that ended in it.
    let mut sources: BTreeMap<String, Vec<(usize, Option<usize>)>> = BTreeMap::new();
    for (ki, kind) in kinds.iter().enumerate() {
        for (si, site) in kind.sites().into_iter().enumerate() {
            progress(&format!(
                "training faults: {}{}",
                kind.kind,
                site.map_or(String::new(), |s| format!(
                    " at skill {} of {}",
                    s + 1,
                    chain.len()
                ))
            ));
            let mut found = 0;
            for k in 0..protocol.training_failures {
                let s = derive_seed(seed, &[4, ki as u64, si as u64, k as u64]);
                match harmful_fault(scene, &graph, &chain, kind, site, s)? {
                    Some(r) => {
                        found += 1;
                        let observed = up_to_failure(&r, &nominal);
                        if let Some(last) = observed.as_ref().and_then(|o| o.last()) {
                            sources
                                .entry(last.outcome.clone())
                                .or_default()
                                .push((ki, site));
                        }
                        summaries[ki].record(observed, &mut failures);
                        failure_kinds.resize(failures.len(), ki);
                    }
                    None if found == 0 && k == 0 => break,
                    None => {}
                }
            }
            summaries[ki].training += found;
            if found > 0 {
                harmful_sites.push((ki, site));
                summaries[ki].steps.extend(site.map_or_else(
                    || {
                        let mut touched: BTreeSet<usize> = kind.skipped.clone();
                        touched.extend(kind.offsets.iter().flat_map(|o| o.0.clone()));
                        touched.into_iter().collect::<Vec<_>>()
                    },
                    |s| vec![s],
                ));
            }
        }
    }
    let params = ManipulationGraphParams::default();
    // Training without the observations of one failure class, or with all of them.
    let training_of = |left_out: Option<&str>| -> Vec<Vec<Observation>> {
        successes
            .iter()
            .chain(&failures)
            .map(|e| {
                e.iter()
                    .filter(|o| Some(o.outcome.as_str()) != left_out)
                    .cloned()
                    .collect()
            })
            .collect()
    };
    let training = training_of(None);
    let manipulation = params.learn(&training)?;
    // Test executions: successes, then faults spread over the kinds that did harm in
    // training (round robin over the kinds, then over their sites).
    let mut tested: Vec<Observation> = test_successes.iter().flat_map(all_successes).collect();
    let harmful_kinds: Vec<usize> = harmful_sites
        .iter()
        .map(|&(ki, _)| ki)
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let mut turns = vec![0usize; kinds.len()];
    // The failed skill of each failed test execution, with its fault kind.
    let mut failed_by_kind: Vec<(usize, Observation)> = Vec::new();
    for k in 0..protocol.test_failures {
        let Some(&ki) = harmful_kinds.get(k % harmful_kinds.len().max(1)) else {
            break;
        };
        let sites: Vec<Option<usize>> = harmful_sites
            .iter()
            .filter(|(i, _)| *i == ki)
            .map(|&(_, site)| site)
            .collect();
        let site = sites[turns[ki] % sites.len()];
        turns[ki] += 1;
        progress(&format!(
            "faulty test {} of {} ({})",
            k + 1,
            protocol.test_failures,
            kinds[ki].kind
        ));
        let s = derive_seed(seed, &[6, k as u64]);
        if let Some(r) = harmful_fault(scene, &graph, &chain, &kinds[ki], site, s)? {
            summaries[ki].test += 1;
            let mut observed = Vec::new();
            summaries[ki].record(up_to_failure(&r, &nominal), &mut observed);
            if let Some(last) = observed.last().and_then(|o| o.last()) {
                failed_by_kind.push((ki, last.clone()));
            }
            tested.extend(observed.into_iter().flatten());
        }
    }
    // Each failure class held out of training in turn.
    progress("novelty: training without each failure class");
    let labels: BTreeSet<&str> = failures
        .iter()
        .flatten()
        .map(|o| o.outcome.as_str())
        .filter(|&l| l != SUCCESS)
        .collect();
    let mut held_out: BTreeMap<&str, ManipulationGraph> = BTreeMap::new();
    for &label in &labels {
        held_out.insert(label, params.learn(&training_of(Some(label)))?);
    }
    // Classes the failed test executions reached too rarely for a rate get more, for the
    // novelty test only.
    let mut reached: BTreeMap<&str, usize> = BTreeMap::new();
    for o in tested.iter().filter(|o| o.outcome != SUCCESS) {
        *reached.entry(o.outcome.as_str()).or_default() += 1;
    }
    let mut drawn: Vec<Observation> = Vec::new();
    for (li, &label) in labels.iter().enumerate() {
        // Every training failure class came from some kind and site.
        let Some(from) = sources.get(label).filter(|f| !f.is_empty()) else {
            continue;
        };
        let mut have = reached.get(label).copied().unwrap_or(0);
        let wanted = protocol.novelty_executions.saturating_sub(have);
        for attempt in 0..wanted * NOVELTY_ATTEMPTS {
            if have >= protocol.novelty_executions {
                break;
            }
            progress(&format!(
                "novelty: drawing executions that end in {label} ({have} of {})",
                protocol.novelty_executions
            ));
            let (ki, site) = from[attempt % from.len()];
            let s = derive_seed(seed, &[7, li as u64, attempt as u64]);
            let Some(r) = harmful_fault(scene, &graph, &chain, &kinds[ki], site, s)? else {
                continue;
            };
            summaries[ki].novelty += 1;
            if let Some(last) = up_to_failure(&r, &nominal)
                .and_then(|o| o.into_iter().last())
                .filter(|o| o.outcome == label)
            {
                drawn.push(last);
                have += 1;
            }
        }
    }
    let mut per_class: BTreeMap<(usize, String), (usize, usize, usize)> = BTreeMap::new();
    let mut confusion: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
    let (mut ok_successes, mut all_successes) = (0usize, 0usize);
    // Held-out class → (monitor label → count, executions drawn for the test only).
    let mut novel_counts: BTreeMap<String, (BTreeMap<String, usize>, usize)> = BTreeMap::new();
    for o in &tested {
        let assessment = manipulation.monitor(o.skill, &o.signature);
        let label = assessment.label().to_owned();
        let entry = per_class.entry((o.skill, o.outcome.clone())).or_default();
        entry.0 += 1;
        entry.1 += usize::from(label == o.outcome);
        entry.2 += usize::from(label != SUCCESS);
        *confusion
            .entry(o.outcome.clone())
            .or_default()
            .entry(label.clone())
            .or_default() += 1;
        if o.outcome == SUCCESS {
            all_successes += 1;
            ok_successes += usize::from(label == SUCCESS);
        }
    }
    let failed_tests = tested.iter().filter(|o| o.outcome != SUCCESS);
    for (o, extra) in failed_tests
        .map(|o| (o, false))
        .chain(drawn.iter().map(|o| (o, true)))
    {
        if let Some(without) = held_out.get(o.outcome.as_str()) {
            let label = without.monitor(o.skill, &o.signature).label().to_owned();
            let counts = novel_counts.entry(o.outcome.clone()).or_default();
            *counts.0.entry(label).or_default() += 1;
            counts.1 += usize::from(extra);
        }
    }
    let classes: Vec<ClassScore> = per_class
        .into_iter()
        .map(
            |((skill, truth), (executions, correct, flagged))| ClassScore {
                skill,
                truth,
                executions,
                correct,
                rate: correct as f64 / executions as f64,
                flagged,
            },
        )
        .collect();
    let overall_rate = if classes.is_empty() {
        0.0
    } else {
        classes.iter().map(|c| c.rate).sum::<f64>() / classes.len() as f64
    };
    let novel = novel_counts
        .into_iter()
        .map(|(held_out, (labels, drawn))| {
            let executions = labels.values().sum::<usize>();
            let detected = labels.get(NOVEL).copied().unwrap_or(0);
            NoveltyScore {
                held_out,
                executions,
                drawn,
                detected,
                rate: detected as f64 / executions as f64,
                labels,
            }
        })
        .collect();
    // Each fault kind held out of training in turn: its executions left out whole.
    progress("novelty: training without each fault kind");
    let mut novel_kinds = Vec::new();
    for (ki, kind) in kinds.iter().enumerate() {
        let tests: Vec<&Observation> = failed_by_kind
            .iter()
            .filter(|(k, _)| *k == ki)
            .map(|(_, o)| o)
            .collect();
        if tests.is_empty() || !failure_kinds.contains(&ki) {
            continue;
        }
        let without: Vec<Vec<Observation>> = successes
            .iter()
            .chain(
                failures
                    .iter()
                    .zip(&failure_kinds)
                    .filter(|(_, k)| **k != ki)
                    .map(|(e, _)| e),
            )
            .cloned()
            .collect();
        let graph = params.learn(&without)?;
        let mut labels: BTreeMap<String, usize> = BTreeMap::new();
        for o in &tests {
            *labels
                .entry(graph.monitor(o.skill, &o.signature).label().to_owned())
                .or_default() += 1;
        }
        let detected = labels.get(NOVEL).copied().unwrap_or(0);
        novel_kinds.push(NoveltyScore {
            held_out: kind.kind.clone(),
            executions: tests.len(),
            drawn: 0,
            detected,
            rate: detected as f64 / tests.len() as f64,
            labels,
        });
    }
    let evaluation = Evaluation {
        task: scene.name.clone(),
        classes,
        confusion,
        false_alarm_rate: if all_successes > 0 {
            1.0 - ok_successes as f64 / all_successes as f64
        } else {
            0.0
        },
        novel,
        novel_kinds,
        overall_rate,
        faults: summaries,
        skills: graph.nodes.len(),
        modes: manipulation.modes.n_modes(),
    };
    Ok((
        evaluation,
        Models {
            skills: graph,
            manipulation,
            training: training.into_iter().flatten().collect(),
            tested,
            drawn,
        },
    ))
}
