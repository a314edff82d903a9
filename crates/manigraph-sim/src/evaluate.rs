//! The paper's evaluation (Sec. IV-D) on fresh simulated data: demonstrations → segments →
//! skill graph → replays with exploration (successful and with injected faults) →
//! contact modes → manipulation graph → monitored test executions, scored per
//! ground-truth class, with each failure kind also held out of training to test novelty.
//!
//! Faults are injected into replays as pose errors: the goal of one skill displaced by
//! 1.5–3 cm in a random horizontal direction. A fault that leaves the task successful
//! (the simulator judges the whole traversal, run to its end) was harmless and is drawn
//! again; a skill where no drawn fault makes the task fail has no failure class. The
//! monitored signature of a faulty execution is the one after the faulty skill; the skills
//! before it are successes.

use manigraph::explore::{TactileSignature, TipRest};
use manigraph::manipulation::{
    Assessment, ManipulationGraph, ManipulationGraphParams, Observation, SUCCESS,
};
use manigraph::modes::ModeError;
use manigraph::replay::{Replay, SkillRun};
use manigraph::skills::{DemoSegmentation, SkillError, SkillGraph, SkillGraphParams};
use nalgebra::Vector3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde::Serialize;
use std::collections::BTreeMap;

use crate::execution::{SimulateError, derive_seed, judge, run_steps, simulate};
use crate::scene::Scene;

/// The failure kind of an injected pose error.
pub const POSE_ERROR: &str = "pose_error";

/// Frames at the start of a replay, before any contact, that give the fingertips' rest.
const REST_FRAMES: usize = 20;

/// Draws per skill before deciding that pose errors there are harmless.
const FAULT_ATTEMPTS: usize = 6;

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
}

/// Novelty detection of one held-out failure kind.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NoveltyScore {
    /// The kind left out of training.
    pub held_out: String,
    /// Test executions with it.
    pub executions: usize,
    /// Those the monitor called novel.
    pub detected: usize,
    /// `detected / executions`.
    pub rate: f64,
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
    /// Per held-out failure kind.
    pub novel: Vec<NoveltyScore>,
    /// Mean rate over the classes.
    pub overall_rate: f64,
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
    /// The training signatures, in the order of the manipulation graph's mode labels.
    pub signatures: Vec<TactileSignature>,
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

/// One replayed execution, observed.
struct Replayed {
    observations: Vec<Observation>,
    success: bool,
}

/// Replays `traversal` on a fresh draw from `seed`, a pose error `offset` at traversal step
/// `fault.0` if given; observations are labelled success, the faulty step `POSE_ERROR`, and
/// stop after the faulty step.
fn replay_once(
    scene: &Scene,
    graph: &SkillGraph,
    traversal: &[usize],
    seed: u64,
    fault: Option<(usize, Vector3<f64>)>,
) -> Result<Replayed, EvaluateError> {
    let (mut robot, _) = run_steps(scene, seed, None, 0)
        .ok_or_else(|| EvaluateError::Empty("scene cannot be drawn".into()))?;
    let runs: Vec<SkillRun> = Replay::default()
        .run_with_offset(&mut robot, graph, traversal, fault)
        .map_err(|e| EvaluateError::Replay(e.to_string()))?;
    let success = judge(scene, &robot).0;
    let rest = runs
        .first()
        .map(|r| TipRest::from_frames(&r.frames[..REST_FRAMES.min(r.frames.len())]))
        .unwrap_or_default();
    let last = fault.map_or(runs.len(), |(at, _)| (at + 1).min(runs.len()));
    let observations = runs[..last]
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let signature = TactileSignature::from_frames(&r.exploration, &rest)?;
            let outcome = match fault {
                Some((at, _)) if at == i => POSE_ERROR,
                _ => SUCCESS,
            };
            Some(Observation {
                skill: r.skill,
                signature,
                outcome: outcome.to_owned(),
            })
        })
        .collect();
    Ok(Replayed {
        observations,
        success,
    })
}

fn pose_error(rng: &mut StdRng) -> Vector3<f64> {
    let angle = rng.random_range(0.0..std::f64::consts::TAU);
    let r = rng.random_range(0.015..=0.03);
    Vector3::new(r * angle.cos(), r * angle.sin(), 0.0)
}

/// A harmful pose error at `step` of `traversal`: `(seed, offset, replay)`, or `None`
/// after [`FAULT_ATTEMPTS`] harmless draws.
fn harmful_fault(
    scene: &Scene,
    graph: &SkillGraph,
    traversal: &[usize],
    step: usize,
    seed: u64,
) -> Result<Option<Replayed>, EvaluateError> {
    let mut rng = StdRng::seed_from_u64(seed);
    for attempt in 0..FAULT_ATTEMPTS {
        let offset = pose_error(&mut rng);
        let draw = derive_seed(seed, &[attempt as u64]);
        let r = replay_once(scene, graph, traversal, draw, Some((step, offset)))?;
        if !r.success {
            return Ok(Some(r));
        }
    }
    Ok(None)
}

/// The observations of those of `count` sampled traversals, each replayed on a fresh draw
/// (seeds derived from `seed`), that the simulator judges successful; `progress` hears the
/// number (from 1) of each replay before it runs.
fn successful_replays(
    scene: &Scene,
    graph: &SkillGraph,
    count: usize,
    seed: u64,
    progress: &mut dyn FnMut(usize),
) -> Result<Vec<Vec<Observation>>, EvaluateError> {
    let mut out = Vec::new();
    for k in 0..count {
        progress(k + 1);
        let s = derive_seed(seed, &[k as u64]);
        let r = replay_once(scene, graph, &graph.sample_traversal(s, 30), s, None)?;
        if r.success {
            out.push(r.observations);
        }
    }
    Ok(out)
}

/// Runs the whole pipeline on fresh simulated data and scores the monitor.
pub fn evaluate(scene: &Scene, protocol: &Protocol) -> Result<(Evaluation, Models), EvaluateError> {
    evaluate_with_progress(scene, protocol, &mut |_| {})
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
    let demos = simulate(scene, protocol.demos, 0, derive_seed(seed, &[1]))?;
    let segmented = demos
        .iter()
        .map(|e| DemoSegmentation::default().segment(&e.name, &e.recording))
        .collect::<Result<Vec<_>, _>>()?;
    let graph = SkillGraphParams::default().learn(&segmented)?;
    // The most frequent traversal stands for the task; failures are injected into it.
    let chain = graph.sample_traversal(derive_seed(seed, &[2]), 30);
    // Training: successful traversals, then harmful pose errors per skill.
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
    let mut failures: Vec<Vec<Observation>> = Vec::new();
    let mut failing_steps: Vec<usize> = Vec::new();
    for step in 0..chain.len() {
        progress(&format!(
            "training faults at skill {} of {}",
            step + 1,
            chain.len()
        ));
        let mut found = 0;
        for k in 0..protocol.training_failures {
            let s = derive_seed(seed, &[4, step as u64, k as u64]);
            match harmful_fault(scene, &graph, &chain, step, s)? {
                Some(r) => {
                    failures.push(r.observations);
                    found += 1;
                }
                None if found == 0 && k == 0 => break,
                None => {}
            }
        }
        if found > 0 {
            failing_steps.push(step);
        }
    }
    let params = ManipulationGraphParams::default();
    let training: Vec<Vec<Observation>> = successes.iter().chain(&failures).cloned().collect();
    let manipulation = params.learn(&training)?;
    let held_out = params.learn(&successes)?;
    // Test executions.
    let mut tested: Vec<Observation> = successful_replays(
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
    )?
    .into_iter()
    .flatten()
    .collect();
    if !failing_steps.is_empty() {
        for k in 0..protocol.test_failures {
            progress(&format!(
                "faulty test {} of {}",
                k + 1,
                protocol.test_failures
            ));
            let step = failing_steps[k % failing_steps.len()];
            let s = derive_seed(seed, &[6, k as u64]);
            if let Some(r) = harmful_fault(scene, &graph, &chain, step, s)? {
                tested.extend(r.observations);
            }
        }
    }
    let mut per_class: BTreeMap<(usize, String), (usize, usize)> = BTreeMap::new();
    let mut confusion: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
    let (mut ok_successes, mut all_successes) = (0usize, 0usize);
    let (mut novel_hits, mut novel_total) = (0usize, 0usize);
    for o in &tested {
        let assessment = manipulation.monitor(o.skill, &o.signature);
        let label = assessment.label().to_owned();
        let entry = per_class.entry((o.skill, o.outcome.clone())).or_default();
        entry.0 += 1;
        entry.1 += usize::from(label == o.outcome);
        *confusion
            .entry(o.outcome.clone())
            .or_default()
            .entry(label.clone())
            .or_default() += 1;
        if o.outcome == SUCCESS {
            all_successes += 1;
            ok_successes += usize::from(label == SUCCESS);
        } else {
            novel_total += 1;
            novel_hits += usize::from(matches!(
                held_out.monitor(o.skill, &o.signature),
                Assessment::Novel { .. }
            ));
        }
    }
    let classes: Vec<ClassScore> = per_class
        .into_iter()
        .map(|((skill, truth), (executions, correct))| ClassScore {
            skill,
            truth,
            executions,
            correct,
            rate: correct as f64 / executions as f64,
        })
        .collect();
    let overall_rate = if classes.is_empty() {
        0.0
    } else {
        classes.iter().map(|c| c.rate).sum::<f64>() / classes.len() as f64
    };
    let novel = if novel_total > 0 {
        vec![NoveltyScore {
            held_out: POSE_ERROR.to_owned(),
            executions: novel_total,
            detected: novel_hits,
            rate: novel_hits as f64 / novel_total as f64,
        }]
    } else {
        Vec::new()
    };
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
        overall_rate,
        skills: graph.nodes.len(),
        modes: manipulation.modes.n_modes(),
    };
    Ok((
        evaluation,
        Models {
            skills: graph,
            manipulation,
            signatures: training
                .iter()
                .flatten()
                .map(|o| o.signature.clone())
                .collect(),
        },
    ))
}
