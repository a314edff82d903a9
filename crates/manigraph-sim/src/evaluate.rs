//! The paper's evaluation (Sec. IV-D) on fresh simulated data: demonstrations → segments →
//! skill graph → replays with exploration (successful and with injected faults) →
//! contact modes → manipulation graph → monitored test executions, scored per
//! ground-truth class, with each failure class also held out of training to test novelty.
//!
//! Training is [`crate::training`]'s: the same faults, the same labels. The successful test
//! executions are replayed before any failure is labelled, so that a skill's successes are
//! the contact states it ended in during the successful replays, training and test.
//! Faulty test executions are drawn as the training ones are, spread over the kinds and
//! sites that did harm in training; a faulty execution whose task failed although every
//! skill ended in a contact state seen in successes is counted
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

use manigraph::manipulation::{
    ManipulationGraph, ManipulationGraphParams, NOVEL, Observation, SUCCESS,
};
use manigraph::modes::ModeError;
use manigraph::skills::{DemoSegmentation, SkillError, SkillGraph, SkillGraphParams};
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};

use crate::execution::{SimulateError, derive_seed, simulate};
use crate::scene::Scene;
pub use crate::training::FaultSummary;
use crate::training::{
    FaultTraining, all_successes, fault_kinds, harmful_fault, in_parallel, nominal_states,
    skills_of_steps, successful_replays, train_faults, up_to_failure,
};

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
    let segmented = in_parallel(&demos, |e| {
        Ok(DemoSegmentation::default().segment(&e.name, &e.recording)?)
    })?;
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
    let steps = skills_of_steps(&graph, |name| {
        demos
            .iter()
            .find(|d| d.name == name)
            .map(|d| d.truth.primitives.as_slice())
    });
    let kinds = fault_kinds(scene, &graph, &chain, Some(&steps));

    // Training: successful traversals, the contact states they end their skills in, then
    // harmful faults of every kind.
    progress(&format!(
        "{} training replays",
        protocol.training_traversals
    ));
    let successes = successful_replays(
        scene,
        &graph,
        protocol.training_traversals,
        derive_seed(seed, &[3]),
    )?;
    if successes.is_empty() {
        return Err(EvaluateError::Empty(
            "no training replay of the learned skill graph succeeded".into(),
        ));
    }
    // The successful test executions, replayed now so that what success looks like is
    // known from every successful replay before any failure is labelled.
    progress(&format!("{} successful tests", protocol.test_successes));
    let test_successes = successful_replays(
        scene,
        &graph,
        protocol.test_successes,
        derive_seed(seed, &[5]),
    )?;
    let nominal = nominal_states(successes.iter().chain(&test_successes));
    let successes: Vec<Vec<Observation>> = successes.iter().map(all_successes).collect();
    let FaultTraining {
        failures,
        failure_kinds,
        harmful_sites,
        sources,
        mut summaries,
    } = train_faults(
        scene,
        &graph,
        &chain,
        &kinds,
        &nominal,
        protocol.training_failures,
        seed,
        progress,
    )?;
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
    // The kind, site and seed of each faulty test execution.
    let mut faulty_tests: Vec<(usize, Option<usize>, u64)> = Vec::new();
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
        faulty_tests.push((ki, site, derive_seed(seed, &[6, k as u64])));
    }
    progress(&format!("{} faulty tests", faulty_tests.len()));
    let replayed = in_parallel(&faulty_tests, |&(ki, site, s)| {
        harmful_fault(scene, &graph, &chain, &kinds[ki], site, s)
    })?;
    // The failed skill of each failed test execution, with its fault kind.
    let mut failed_by_kind: Vec<(usize, Observation)> = Vec::new();
    for (&(ki, _, _), r) in faulty_tests.iter().zip(replayed) {
        if let Some(r) = r {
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
    let labelled: Vec<&str> = labels.iter().copied().collect();
    let held_out: BTreeMap<&str, ManipulationGraph> = labelled
        .iter()
        .copied()
        .zip(in_parallel(&labelled, |&label| {
            Ok(params.learn(&training_of(Some(label)))?)
        })?)
        .collect();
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
        let attempts = protocol.novelty_executions.saturating_sub(have) * NOVELTY_ATTEMPTS;
        let mut next = 0;
        // In batches of as many draws as executions are still wanted, side by side, taken
        // in order up to the last one wanted: the draws a sequential loop would take.
        while next < attempts && have < protocol.novelty_executions {
            progress(&format!(
                "novelty: drawing executions that end in {label} ({have} of {})",
                protocol.novelty_executions
            ));
            let batch: Vec<usize> =
                (next..attempts.min(next + protocol.novelty_executions - have)).collect();
            next += batch.len();
            let replayed = in_parallel(&batch, |&attempt| {
                let (ki, site) = from[attempt % from.len()];
                let s = derive_seed(seed, &[7, li as u64, attempt as u64]);
                harmful_fault(scene, &graph, &chain, &kinds[ki], site, s)
            })?;
            for (&attempt, r) in batch.iter().zip(replayed) {
                if have >= protocol.novelty_executions {
                    break;
                }
                let Some(r) = r else { continue };
                let (ki, _) = from[attempt % from.len()];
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
    }
    let mut per_class: BTreeMap<(usize, String), (usize, usize, usize)> = BTreeMap::new();
    let mut confusion: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
    let (mut ok_successes, mut all_successes) = (0usize, 0usize);
    // Held-out class → (monitor label → count, executions drawn for the test only).
    let mut novel_counts: BTreeMap<String, (BTreeMap<String, usize>, usize)> = BTreeMap::new();
    for o in &tested {
        let assessment = manipulation.monitor(o.skill, &o.signature, o.stop.as_ref());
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
            let label = without
                .monitor(o.skill, &o.signature, o.stop.as_ref())
                .label()
                .to_owned();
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
                .entry(
                    graph
                        .monitor(o.skill, &o.signature, o.stop.as_ref())
                        .label()
                        .to_owned(),
                )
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
