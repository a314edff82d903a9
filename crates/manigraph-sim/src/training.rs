//! Training the manipulation graph on the simulated robot (Sec. III-D, III-E of the paper):
//! a skill graph's traversals replayed with exploratory movements at the end of every
//! skill, successful and with the scene's failure kinds injected, each executed skill
//! labelled with the simulator's contact state at its end, and the contact modes and the
//! manipulation graph learned from the labelled tactile signatures ([`explore`]).
//! [`crate::evaluate`] trains the same way before it scores fresh test executions.
//!
//! Faults are the scene's failure kinds, injected into replays of the task's most frequent
//! traversal (the chain): a kind with an `object_error` is a pose error that arises at one
//! step of the chain at a time and stays for the rest of it — the goals from that step on
//! displaced by one distance drawn from that range, in a random horizontal direction, as if
//! the object were not where the robot believes from then on (the kind's yaw spread is not
//! used, goals keep their orientation); its `skip_steps` drop the learned skills standing
//! for those teacher steps (the skills whose demonstrated segments end in them, and the one
//! under way when they end: [`skills_of_steps`], from the demonstrations' ground truth), its
//! `step_offsets` displace the goals of those skills and of
//! the ones after them until a skill of a later step that moves to a place again (as the
//! teacher's relative moves carry a displaced step's error on), and the skills after
//! skipped ones are displaced alike by the move the skipped ones would have made; its grip
//! and friction scales change the physics. A fault that leaves the task
//! successful was harmless and is drawn again (at most `FAULT_ATTEMPTS`, 6, times); a kind
//! or step where no drawn fault makes the task fail has no failure class. Without the
//! demonstrations' ground truth, the kinds that name teacher steps are not injected
//! ([`Explored::unplaced`]).
//!
//! The ground truth of each executed skill is the simulator's contact state at its end
//! ([`ContactState`]), as an experimenter would label it: a skill of a faulty execution
//! failed when its contact state is not one the same skill ended in during the successful
//! replays (a skill's successes end in several states — a slide into a
//! groove with the peg touching its wall or not — and ten replays miss some). The first
//! skill that failed is labelled with the contact state it ended in — the failure class,
//! whatever fault led there — and the execution stops being monitored there; the skills
//! before it are successes. A faulty execution whose task failed although every skill ended
//! in a contact state seen in successes has no skill to blame: it is counted
//! ([`FaultSummary::unobserved`]), not used.

use manigraph::explore::{ArmStop, TactileSignature};
use manigraph::manipulation::{ManipulationGraph, ManipulationGraphParams, Observation, SUCCESS};
use manigraph::replay::{Replay, SkillRun, monitored};
use manigraph::robot::Robot;
use manigraph::signals::Recording;
use manigraph::skills::SkillGraph;
use nalgebra::Vector3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};

use crate::evaluate::EvaluateError;
use crate::execution::{derive_seed, judge, run_steps};
use crate::scene::{Action, Range, Scene};
use crate::teacher::PrimitiveInterval;
use crate::world::ContactState;

/// Draws per skill before deciding that pose errors there are harmless.
const FAULT_ATTEMPTS: usize = 6;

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
    /// Nothing counted yet for `kind`.
    pub(crate) fn new(kind: &str) -> Self {
        Self {
            kind: kind.to_owned(),
            steps: Vec::new(),
            training: 0,
            test: 0,
            novelty: 0,
            unobserved: 0,
            outcomes: BTreeMap::new(),
        }
    }

    /// Counts one harmful execution's labelled observations (`None`: unobserved) and
    /// keeps them in `into`.
    pub(crate) fn record(
        &mut self,
        observed: Option<Vec<Observation>>,
        into: &mut Vec<Vec<Observation>>,
    ) {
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

/// One executed skill: what the monitor is given, and the simulator's truth.
#[derive(Debug, Clone)]
pub struct ExecutedSkill {
    /// The skill (node id).
    pub skill: usize,
    /// The tactile signature of the exploration after it (`None` when the exploration
    /// recorded no tactile frames).
    pub signature: Option<TactileSignature>,
    /// Where the arm stopped against the skill's goal (`None` when the skill ran no frames).
    pub stop: Option<ArmStop>,
    /// The simulator's contact state at its end.
    pub contact_state: Option<ContactState>,
}

/// An execution of a skill graph on the simulated robot (a replay in training, or
/// [`execute`]).
#[derive(Debug, Clone)]
pub struct Executed {
    /// The skills in the order executed.
    pub skills: Vec<ExecutedSkill>,
    /// Whether the simulator judges the task done.
    pub success: bool,
    /// The execution as a robot driver records it ([`SkillRun::to_recording`]): kept by
    /// [`execute`], not in training.
    pub recording: Option<Recording>,
}

/// A fault to inject: goal offsets at traversal steps and steps dropped.
#[derive(Debug, Clone, Default)]
struct Fault {
    offsets: Vec<(usize, Vector3<f64>)>,
    skipped: BTreeSet<usize>,
}

/// Replays `traversal` on a fresh draw from `seed` (with the physics of failure `kind` if
/// given) with `fault` injected: what was executed, and the skill runs themselves.
fn replay_once(
    scene: &Scene,
    graph: &SkillGraph,
    traversal: &[usize],
    seed: u64,
    kind: Option<&str>,
    fault: &Fault,
) -> Result<(Executed, Vec<SkillRun>), EvaluateError> {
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
    let skills = monitored(&runs, &exploration, period)
        .into_iter()
        .zip(&runs)
        .map(|(m, r)| ExecutedSkill {
            skill: m.skill,
            signature: m.signature,
            stop: m.stop,
            contact_state: r.frames.last().and_then(|f| robot.contact_state_at(f.time)),
        })
        .collect();
    Ok((
        Executed {
            skills,
            success,
            recording: None,
        },
        runs,
    ))
}

/// The contact states each skill ended in during successful replays.
pub type SuccessStates = BTreeMap<usize, BTreeSet<ContactState>>;

/// Observations of a replay whose every skill succeeded.
pub(crate) fn all_successes(replayed: &Executed) -> Vec<Observation> {
    replayed
        .skills
        .iter()
        .filter_map(|s| {
            Some(Observation {
                skill: s.skill,
                signature: s.signature.clone()?,
                stop: s.stop,
                outcome: SUCCESS.to_owned(),
            })
        })
        .collect()
}

/// Observations of a faulty replay up to its first failed skill, which is labelled with
/// the contact state it ended in; `None` when no skill ended in a contact state outside
/// `nominal` (or the failed one has no signature).
pub(crate) fn up_to_failure(
    replayed: &Executed,
    nominal: &SuccessStates,
) -> Option<Vec<Observation>> {
    let mut out = Vec::new();
    for s in &replayed.skills {
        let failure = match (&s.contact_state, nominal.get(&s.skill)) {
            (Some(state), Some(states)) if !states.contains(state) => Some(state.to_string()),
            _ => None,
        };
        out.push(Observation {
            skill: s.skill,
            signature: s.signature.clone()?,
            stop: s.stop,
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
pub(crate) struct FaultKind {
    pub(crate) kind: String,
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
    /// The kind names teacher steps and no map from steps to skills was given: it is not
    /// injected ([`FaultKind::sites`] is empty).
    unplaced: bool,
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
    /// the one fault as a whole (`None`); none for an unplaced kind.
    pub(crate) fn sites(&self) -> Vec<Option<usize>> {
        if self.unplaced {
            Vec::new()
        } else if self.per_step.is_some() {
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

/// The learned skills of each teacher step (step name → skill ids).
pub type StepSkills = BTreeMap<String, BTreeSet<usize>>;

/// The learned skills standing for each teacher step, from the demonstrations' ground
/// truth (learning never sees it; `truth_of` gives a demonstration's teacher steps by its
/// id in [`SkillGraph::demos`], `None` for one without): the skills whose segments end in
/// the step (by majority per skill; the end taken [`END_TOLERANCE`] early, at most half the
/// segment), and the skill whose segment is under way when the step ends (by majority per
/// step) — the one that finishes what the step does, or the longer skill it ends inside.
pub fn skills_of_steps<'a>(
    graph: &SkillGraph,
    truth_of: impl Fn(&str) -> Option<&'a [PrimitiveInterval]>,
) -> StepSkills {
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
        let Some(primitives) = truth_of(name) else {
            continue;
        };
        let step_at = |t: f64| {
            primitives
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
        for p in primitives {
            if let Some(skill) = skill_at(p.end - 1e-6) {
                *under_way
                    .entry(p.name.clone())
                    .or_default()
                    .entry(skill)
                    .or_default() += 1;
            }
        }
    }
    let mut out = StepSkills::new();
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
///
/// Without `skills` (no ground truth of the demonstrations), a kind that names teacher
/// steps is unplaced: it is not injected.
pub(crate) fn fault_kinds(
    scene: &Scene,
    graph: &SkillGraph,
    chain: &[usize],
    skills: Option<&StepSkills>,
) -> Vec<FaultKind> {
    let placed = skills.is_some();
    let none = StepSkills::new();
    let skills = skills.unwrap_or(&none);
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
                unplaced: !(placed || f.skip_steps.is_empty() && f.step_offsets.is_empty()),
            }
        })
        .collect()
}

/// A harmful fault of `kind` at `site`: the replay, or `None` after [`FAULT_ATTEMPTS`]
/// harmless draws.
pub(crate) fn harmful_fault(
    scene: &Scene,
    graph: &SkillGraph,
    chain: &[usize],
    kind: &FaultKind,
    site: Option<usize>,
    seed: u64,
) -> Result<Option<Executed>, EvaluateError> {
    Ok(harmful_replay(scene, graph, chain, kind, site, seed)?.map(|(executed, _)| executed))
}

/// [`harmful_fault`] with the skill runs of the replay.
fn harmful_replay(
    scene: &Scene,
    graph: &SkillGraph,
    chain: &[usize],
    kind: &FaultKind,
    site: Option<usize>,
    seed: u64,
) -> Result<Option<(Executed, Vec<SkillRun>)>, EvaluateError> {
    let mut rng = StdRng::seed_from_u64(seed);
    for attempt in 0..FAULT_ATTEMPTS {
        let fault = kind.draw(site, &mut rng);
        let draw = derive_seed(seed, &[attempt as u64]);
        let r = replay_once(scene, graph, chain, draw, Some(&kind.kind), &fault)?;
        if !r.0.success {
            return Ok(Some(r));
        }
    }
    Ok(None)
}

/// `f` of each of `items` on rayon's threads, the results — or the first error — in the
/// order of `items` (each replay draws from its own seed, so the order they run in
/// changes nothing).
pub(crate) fn in_parallel<T: Sync, R: Send>(
    items: &[T],
    f: impl Fn(&T) -> Result<R, EvaluateError> + Sync + Send,
) -> Result<Vec<R>, EvaluateError> {
    items
        .par_iter()
        .map(f)
        .collect::<Vec<_>>()
        .into_iter()
        .collect()
}

/// Those of `count` sampled traversals, each replayed on a fresh draw (seeds derived from
/// `seed`), that the simulator judges successful (the replays side by side, on rayon's
/// threads).
pub(crate) fn successful_replays(
    scene: &Scene,
    graph: &SkillGraph,
    count: usize,
    seed: u64,
) -> Result<Vec<Executed>, EvaluateError> {
    let seeds: Vec<u64> = (0..count).map(|k| derive_seed(seed, &[k as u64])).collect();
    let replays = in_parallel(&seeds, |&s| {
        let traversal = graph.sample_traversal(s, 30);
        Ok(replay_once(scene, graph, &traversal, s, None, &Fault::default())?.0)
    })?;
    Ok(replays.into_iter().filter(|r| r.success).collect())
}

/// The labelled training executions with injected faults, and where each kind did harm.
pub(crate) struct FaultTraining {
    /// The labelled executions of every kind, each up to its first failed skill.
    pub(crate) failures: Vec<Vec<Observation>>,
    /// The fault kind (index into the kinds) of each of `failures`.
    pub(crate) failure_kinds: Vec<usize>,
    /// The (kind, site) pairs where some drawn fault did harm.
    pub(crate) harmful_sites: Vec<(usize, Option<usize>)>,
    /// Failure class → the (kind, site) of each training execution that ended in it.
    pub(crate) sources: BTreeMap<String, Vec<(usize, Option<usize>)>>,
    /// Per kind.
    pub(crate) summaries: Vec<FaultSummary>,
}

/// Injects every kind at every site of `chain`, `per_site` times (seeds derived from
/// `seed`), and labels the harmful executions against the `nominal` contact states.
#[allow(clippy::too_many_arguments)]
pub(crate) fn train_faults(
    scene: &Scene,
    graph: &SkillGraph,
    chain: &[usize],
    kinds: &[FaultKind],
    nominal: &SuccessStates,
    per_site: usize,
    seed: u64,
    progress: &mut dyn FnMut(&str),
) -> Result<FaultTraining, EvaluateError> {
    let mut out = FaultTraining {
        failures: Vec::new(),
        failure_kinds: Vec::new(),
        harmful_sites: Vec::new(),
        sources: BTreeMap::new(),
        summaries: kinds.iter().map(|k| FaultSummary::new(&k.kind)).collect(),
    };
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
            let seeds: Vec<u64> = (0..per_site)
                .map(|k| derive_seed(seed, &[4, ki as u64, si as u64, k as u64]))
                .collect();
            let fault = |&s: &u64| harmful_fault(scene, graph, chain, kind, site, s);
            // A site where the first fault drawn does no harm is not tried further; the
            // others run side by side.
            let Some((first, rest)) = seeds.split_first() else {
                continue;
            };
            let Some(first) = fault(first)? else {
                continue;
            };
            let mut found = 0;
            for r in std::iter::once(Some(first)).chain(in_parallel(rest, fault)?) {
                let Some(r) = r else { continue };
                found += 1;
                let observed = up_to_failure(&r, nominal);
                if let Some(last) = observed.as_ref().and_then(|o| o.last()) {
                    out.sources
                        .entry(last.outcome.clone())
                        .or_default()
                        .push((ki, site));
                }
                out.summaries[ki].record(observed, &mut out.failures);
                out.failure_kinds.resize(out.failures.len(), ki);
            }
            out.summaries[ki].training += found;
            if found > 0 {
                out.harmful_sites.push((ki, site));
                out.summaries[ki].steps.extend(site.map_or_else(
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
    Ok(out)
}

/// The contact states each skill ended in during `replays`.
pub(crate) fn nominal_states<'a>(replays: impl IntoIterator<Item = &'a Executed>) -> SuccessStates {
    let mut nominal: SuccessStates = BTreeMap::new();
    for s in replays.into_iter().flat_map(|r| &r.skills) {
        if let Some(state) = s.contact_state {
            nominal.entry(s.skill).or_default().insert(state);
        }
    }
    nominal
}

/// How many training executions [`explore`] replays (the paper: 10 and 10).
#[derive(Debug, Clone, PartialEq)]
pub struct ExploreProtocol {
    /// Successful traversals of the skill graph sampled by edge strength.
    pub traversals: usize,
    /// Failed executions per fault kind and site where failures occur.
    pub failures: usize,
    /// Seed of every draw: the traversals, the scenes, the faults.
    pub seed: u64,
}

impl Default for ExploreProtocol {
    fn default() -> Self {
        Self {
            traversals: 10,
            failures: 10,
            seed: 0,
        }
    }
}

/// What [`explore`] learned, and from what.
#[derive(Debug, Clone)]
pub struct Explored {
    /// The manipulation graph.
    pub manipulation: ManipulationGraph,
    /// The labelled training observations, in the order of the graph's mode labels.
    pub training: Vec<Observation>,
    /// The chain the faults were injected into: the most frequent traversal.
    pub chain: Vec<usize>,
    /// Successful training replays (of [`ExploreProtocol::traversals`]).
    pub successes: usize,
    /// The contact states each skill ended in during the successful replays: a skill that
    /// ends in another has failed, as the training labels it.
    pub success_states: SuccessStates,
    /// How each failure kind was injected and what came of it (`test` and `novelty` 0).
    pub faults: Vec<FaultSummary>,
    /// Failure kinds that name teacher steps and were not injected, for want of the map
    /// from teacher steps to skills.
    pub unplaced: Vec<String>,
}

/// Trains the manipulation graph of `graph` on the simulated robot of `scene`: successful
/// traversals sampled from the graph, and faults of every kind of the scene injected into
/// its chain ([`ExploreProtocol`]), each skill explored at its end. `steps` maps the
/// teacher's steps to skills ([`skills_of_steps`]); without it the kinds that name steps
/// are left out. `progress` hears what is done before each replay.
///
/// ```no_run
/// use manigraph::skills::SkillGraph;
/// use manigraph_sim::scene::Scene;
/// use manigraph_sim::training::{ExploreProtocol, explore};
/// let scene = Scene::load("grasp").unwrap();
/// let graph = SkillGraph::from_json(&std::fs::read_to_string("model/skill_graph.json").unwrap()).unwrap();
/// let explored = explore(&scene, &graph, None, &ExploreProtocol::default(), &mut |_| {}).unwrap();
/// println!("{} modes", explored.manipulation.modes.n_modes());
/// ```
pub fn explore(
    scene: &Scene,
    graph: &SkillGraph,
    steps: Option<&StepSkills>,
    protocol: &ExploreProtocol,
    progress: &mut dyn FnMut(&str),
) -> Result<Explored, EvaluateError> {
    let seed = protocol.seed;
    let chain = graph.sample_traversal(derive_seed(seed, &[2]), 30);
    let kinds = fault_kinds(scene, graph, &chain, steps);
    progress(&format!("{} training replays", protocol.traversals));
    let replays = successful_replays(scene, graph, protocol.traversals, derive_seed(seed, &[3]))?;
    if replays.is_empty() {
        return Err(EvaluateError::Empty(
            "no training replay of the skill graph succeeded".into(),
        ));
    }
    let nominal = nominal_states(&replays);
    let faults = train_faults(
        scene,
        graph,
        &chain,
        &kinds,
        &nominal,
        protocol.failures,
        seed,
        progress,
    )?;
    let executions: Vec<Vec<Observation>> = replays
        .iter()
        .map(all_successes)
        .chain(faults.failures)
        .collect();
    progress("learning the contact modes and the manipulation graph");
    let manipulation = ManipulationGraphParams::default().learn(&executions)?;
    Ok(Explored {
        manipulation,
        training: executions.into_iter().flatten().collect(),
        chain,
        successes: replays.len(),
        success_states: nominal,
        faults: faults.summaries,
        unplaced: kinds
            .iter()
            .filter(|k| k.unplaced)
            .map(|k| k.kind.clone())
            .collect(),
    })
}

/// Executes a traversal of `graph` sampled from `seed` on a fresh draw of `scene`, each
/// skill explored at its end, with a fault of the scene's kind `fault` injected when given
/// (at a site chosen from `seed`; drawn again while harmless, as in training, at most 6
/// times: `Ok(None)` when no draw did harm). `steps` places the kinds that name teacher
/// steps ([`skills_of_steps`]). An unknown kind, or one that names steps without `steps`,
/// is an error. The execution's recording is kept ([`Executed::recording`]).
pub fn execute(
    scene: &Scene,
    graph: &SkillGraph,
    steps: Option<&StepSkills>,
    fault: Option<&str>,
    seed: u64,
) -> Result<Option<Executed>, EvaluateError> {
    let traversal = graph.sample_traversal(derive_seed(seed, &[2]), 30);
    let replayed = match fault {
        None => Some(replay_once(
            scene,
            graph,
            &traversal,
            seed,
            None,
            &Fault::default(),
        )?),
        Some(name) => {
            let kinds = fault_kinds(scene, graph, &traversal, steps);
            let Some(kind) = kinds.iter().find(|k| k.kind == name) else {
                let known: Vec<&str> = kinds.iter().map(|k| k.kind.as_str()).collect();
                return Err(EvaluateError::Empty(format!(
                    "scene {} has no failure kind {name:?} (it has {})",
                    scene.name,
                    known.join(", ")
                )));
            };
            let sites = kind.sites();
            if sites.is_empty() {
                return Err(EvaluateError::Empty(format!(
                    "failure kind {name:?} names teacher steps: the map from steps to skills (the demonstrations' truth) is needed to place it"
                )));
            }
            let mut rng = StdRng::seed_from_u64(derive_seed(seed, &[8]));
            let site = sites[rng.random_range(0..sites.len())];
            harmful_replay(scene, graph, &traversal, kind, site, seed)?
        }
    };
    Ok(replayed.map(|(executed, runs)| Executed {
        recording: Some(SkillRun::to_recording(&runs)),
        ..executed
    }))
}
