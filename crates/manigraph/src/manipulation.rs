//! The manipulation graph (Su et al. 2018, Sec. III-E): states are (skill, contact mode)
//! pairs, edges the observed successions, and each state is a success or a known failure
//! of its skill; and the monitor that uses it after every executed skill.
//!
//! Training executions are sequences of [`Observation`]s — a skill, the tactile signature
//! of the exploration after it and what really happened (success or a failure kind, from
//! whoever labels the training executions). [`ManipulationGraphParams::learn`] discovers
//! the modes from every signature ([`crate::modes`]), labels each (skill, mode) state by the
//! majority of its observations, and counts successions. [`ManipulationGraph::monitor`]
//! judges one new signature after a skill by the training signature nearest to it among
//! those measured after the same skill: its state — the success of the skill or a known
//! failure; in a state whose observations had more than one outcome, that signature's own
//! outcome — or, when even that nearest one lies farther than a calibrated distance (the
//! skill's, or where that one is a success, its successes' own) and it lies between no
//! training failure and the nearest other of its kind, a failure never seen; also when the
//! nearest of all training signatures lies in a mode never seen after that skill and far
//! nearer ([`UNSEEN_MODE_SHARE`]). Where the arm stopped must agree with the touch: a
//! state the touch names holds only where the arm stopped within the range its training
//! executions stopped in ([`StopRange`]); elsewhere it is novel. A mode is a set of
//! contact responses, not a ball around a centre: one contact state answers the
//! exploration in ways that vary from one execution to the next (how hard a slide ends
//! against a wall), so a mode's members, not its mean, tell where it reaches. (Measured with `bash scripts/evaluate_seeds.sh`, see
//! docs/evaluation.md.)

use crate::explore::{ArmStop, TactileSignature};
use crate::modes::{ModeError, ModeParams, Modes, calibrated_threshold};
use crate::skills::Edge;
use crate::stats::median_in_place;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The outcome label of a successful skill.
pub const SUCCESS: &str = "success";

/// The monitor's label for a signature unlike every training signature after its skill.
pub const NOVEL: &str = "novel";

/// A signature within the novelty distance of those seen after its skill is still novel
/// when a training signature of a mode never seen after that skill lies nearer than this
/// share (0.3) of that distance. Responses after one skill can spread so far (how hard a
/// slide ends against a wall) that the novelty distance reaches another skill's contact
/// state, and a failure in that state would pass for a success.
/// (Measured with `bash scripts/evaluate_seeds.sh`, eleven seeds: the unscrew's held-out
/// "not seated" found novel 16 instead of 3 times of 20 at 4711, 12 instead of 5 at 3141,
/// its bar met on 6 seeds instead of 5; the grasp unchanged, the peg's held-out failures
/// found novel 1–2 times more at three seeds, nothing else changed but the unscrew's overall
/// rate at 31337 and 4711, 0.012 and 0.009 lower. With 0.5 the peg's false alarms rose by
/// up to 2.6 points.)
pub const UNSEEN_MODE_SHARE: f64 = 0.3;

/// One executed skill of a training execution.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// The skill (node id of the skill graph).
    pub skill: usize,
    /// The tactile signature of the exploration after it.
    pub signature: TactileSignature,
    /// Where the arm stopped against the skill's goal, if recorded.
    pub stop: Option<ArmStop>,
    /// What happened: [`SUCCESS`] or a failure kind.
    pub outcome: String,
}

/// A state of the manipulation graph.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// The skill.
    pub skill: usize,
    /// The contact mode observed after it.
    pub mode: usize,
    /// [`SUCCESS`] or the failure kind most of its training observations had.
    pub kind: String,
    /// Training observations in this state.
    pub count: usize,
    /// Whether they had more than one outcome: the monitor then goes by the nearest one's.
    /// Why: the modes are found without the outcomes, and a mode can hold a skill's
    /// successes and some of its failures alike; by the majority, those failures were all
    /// called successes (the peg's missed groove, pressing on the board's surface instead of
    /// the groove's floor, 0 of 12 at seed 1618; measured with `bash
    /// scripts/evaluate_seeds.sh`, sixteen seeds: the peg's known failures recognised 277 →
    /// 289 of 317, the grasp's and the unscrew's scores unchanged).
    pub mixed: bool,
}

/// Settings of manipulation-graph learning.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ManipulationGraphParams {
    /// Mode discovery.
    pub modes: ModeParams,
}

/// The learned manipulation graph.
#[derive(Debug, Clone, PartialEq)]
pub struct ManipulationGraph {
    /// The contact modes.
    pub modes: Modes,
    /// (skill, mode) states.
    pub states: Vec<State>,
    /// Successions of states (indices into `states`) in the training executions.
    pub transitions: Vec<Edge>,
    /// The training signatures (indices as in `modes.labels()`) measured after each skill.
    pub observed_after: BTreeMap<usize, Vec<usize>>,
    /// What each training signature's skill did ([`SUCCESS`] or a failure kind; indices as
    /// in `modes.labels()`).
    pub outcomes: Vec<String>,
    /// Per skill, the distance (standardised units) to the nearest training signature of
    /// that skill beyond which a signature is novel: calibrated so that `false_alarm` of
    /// the training signatures, each measured without itself, would be, larger for a
    /// skill whose signatures lie farther apart ([`novelty_distances`]), and never less
    /// than a tenth of the modes' kernel width.
    pub novelty_distance: BTreeMap<usize, f64>,
    /// Per skill with [`OWN_SUCCESSES`] or more successful training signatures, the
    /// distance that replaces `novelty_distance` when the nearest training signature is a
    /// success: as far as the successes' own spread reaches ([`success_distances`]).
    pub success_distance: BTreeMap<usize, f64>,
    /// Per training signature (indices as in `modes.labels()`) of a failed skill, the
    /// nearest other one of the same skill and failure kind and its distance (`None` for a
    /// success or a kind seen once): a new signature between the two is that failure even
    /// beyond the novelty distance ([`ManipulationGraph::monitor`]).
    pub failure_mates: Vec<Option<(usize, f64)>>,
    /// Per (skill, outcome) class with stops, where its training executions stopped: a new
    /// execution the touch puts in that class must have stopped within the range
    /// ([`StopRange`]).
    pub stop_ranges: Vec<StopRange>,
}

/// Least margin (mm) of a stop range on each axis: five times the spread of the stops of a
/// skill that nothing stopped (about 0.1 mm, the impedance controller's lag), so that the
/// stop tells apart contact states a millimetre or more apart, not the controller's jitter.
pub const STOP_MARGIN_FLOOR_MM: f64 = 0.5;

/// Margin of a stop range on each axis as a share of the range the training stops cover on
/// it: a class seen over 4 mm is taken as reaching 2 mm beyond either end.
pub const STOP_MARGIN_SHARE: f64 = 0.5;

/// Where the training executions of one (skill, outcome) class stopped, axis by axis in
/// the goal's frame: from `low` to `high` (mm), widened on each side by `margin` —
/// [`STOP_MARGIN_SHARE`] of the range, at least [`STOP_MARGIN_FLOOR_MM`].
///
/// Why axis by axis: a contact state spreads along what it rests against and not into
/// it. A peg sliding to a stop against a groove's wall stops anywhere along the wall
/// (over 9 mm at seed 2018) but at the groove's floor within a tenth of a millimetre,
/// and the same press on the board's top surface stops a groove's depth higher; a ball
/// large enough for the slide takes in the surface. Why a margin that grows with the
/// range: a failure's stops spread as its pose errors do, and the next execution can
/// stop beyond the training's farthest (the unscrew's blade resting unseated on the screw
/// head, 2.6 mm out along x where training spread 0.6 mm about its mean, seed 1234).
/// (Measured offline on the sixteen development seeds with `python3
/// scripts/monitor_model.py own_between+stop DUMPS`; share 1 gave the same bars, 0.25
/// one unscrew seed fewer; against a ball about each training stop, as large as the class's largest gap
/// between neighbouring stops: the peg's held-out failures found novel 89.7 → 93.5 %,
/// bars met unscrew 13 → 14, peg 1 → 2; docs/evaluation.md.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StopRange {
    /// The skill.
    pub skill: usize,
    /// [`SUCCESS`] or the failure kind.
    pub outcome: String,
    /// The least stop on each axis (mm).
    pub low: [f64; 3],
    /// The greatest stop on each axis (mm).
    pub high: [f64; 3],
    /// How far beyond `low` and `high` the range reaches on each axis (mm).
    pub margin: [f64; 3],
}

impl StopRange {
    /// The range of `stops` of the class (`skill`, `outcome`); `None` without a stop.
    ///
    /// ```
    /// use manigraph::explore::ArmStop;
    /// use manigraph::manipulation::StopRange;
    /// // Stops along a wall (x from 0 to 4 mm), all at one height.
    /// let stops: Vec<ArmStop> = (0..5).map(|i| ArmStop { mm: [i as f64, 0.0, 0.0] }).collect();
    /// let range = StopRange::of(0, "wall", &stops).unwrap();
    /// assert_eq!(range.margin, [2.0, 0.5, 0.5]);
    /// assert!(range.outside(&ArmStop { mm: [5.5, 0.0, 0.0] }) <= 1.0); // along the wall
    /// assert!(range.outside(&ArmStop { mm: [2.0, 0.0, 3.0] }) > 1.0); // 3 mm higher
    /// ```
    pub fn of(skill: usize, outcome: &str, stops: &[ArmStop]) -> Option<StopRange> {
        let first = stops.first()?;
        let mut low = first.mm;
        let mut high = first.mm;
        for s in stops {
            for a in 0..3 {
                low[a] = low[a].min(s.mm[a]);
                high[a] = high[a].max(s.mm[a]);
            }
        }
        let margin = std::array::from_fn(|a| {
            (STOP_MARGIN_SHARE * (high[a] - low[a])).max(STOP_MARGIN_FLOOR_MM)
        });
        Some(StopRange {
            skill,
            outcome: outcome.to_owned(),
            low,
            high,
            margin,
        })
    }

    /// How far `stop` lies outside the stops seen, in margins: the largest over the axes
    /// of its distance beyond `low` or `high` over that axis's margin (0 within; above 1
    /// beyond the range).
    pub fn outside(&self, stop: &ArmStop) -> f64 {
        (0..3)
            .map(|a| {
                let v = stop.mm[a];
                let beyond = (self.low[a] - v).max(v - self.high[a]).max(0.0);
                beyond / self.margin[a]
            })
            .fold(0.0, f64::max)
    }

    /// The ranges of every (skill, outcome) class among `observations` that has stops, in
    /// the order of (skill, outcome).
    pub fn of_classes(observations: &[&Observation]) -> Vec<StopRange> {
        let mut classes: BTreeMap<(usize, &str), Vec<ArmStop>> = BTreeMap::new();
        for o in observations {
            if let Some(stop) = o.stop {
                classes
                    .entry((o.skill, o.outcome.as_str()))
                    .or_default()
                    .push(stop);
            }
        }
        classes
            .iter()
            .filter_map(|(&(skill, outcome), stops)| StopRange::of(skill, outcome, stops))
            .collect()
    }
}

/// The monitor's verdict on one executed skill.
#[derive(Debug, Clone, PartialEq)]
pub enum Assessment {
    /// The skill reached a mode it reaches when it succeeds.
    Success {
        /// The mode.
        mode: usize,
    },
    /// The skill ended in a mode known as one of its failures.
    KnownFailure {
        /// The mode.
        mode: usize,
        /// The failure kind of that state.
        kind: String,
    },
    /// A contact state never seen after this skill: farther from every training signature
    /// measured after it than the novelty distance (the success distance where the
    /// nearest one is a success), and outside every training failure's reach.
    Novel {
        /// The mode of the nearest training signature after this skill, if there is one.
        mode: Option<usize>,
        /// How far outside: for [`NovelBy::Touch`], the distance to that signature over
        /// the novelty distance (> 1; infinite when the skill was never observed); for
        /// [`NovelBy::Stop`], how far the stop lies outside the range of the state the
        /// touch named, in that range's margins ([`StopRange::outside`], > 1).
        score: f64,
        /// What was never seen.
        by: NovelBy,
    },
}

/// What made a verdict novel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NovelBy {
    /// The fingertips' answer: unlike every training signature after the skill.
    Touch,
    /// Where the arm stopped: the touch is that of a known state, but the arm stopped
    /// where no training execution in that state did.
    Stop,
}

impl NovelBy {
    /// `"touch"` or `"stop"`, as the command line and the bindings print it.
    pub fn name(self) -> &'static str {
        match self {
            NovelBy::Touch => "touch",
            NovelBy::Stop => "stop",
        }
    }
}

impl Assessment {
    /// `"success"`, the failure kind, or `"novel"`.
    pub fn label(&self) -> &str {
        match self {
            Assessment::Success { .. } => SUCCESS,
            Assessment::KnownFailure { kind, .. } => kind,
            Assessment::Novel { .. } => NOVEL,
        }
    }
}

impl ManipulationGraphParams {
    /// Learns the graph from training executions (each a sequence of observations).
    pub fn learn(&self, executions: &[Vec<Observation>]) -> Result<ManipulationGraph, ModeError> {
        let all: Vec<&Observation> = executions.iter().flatten().collect();
        let signatures: Vec<TactileSignature> = all.iter().map(|o| o.signature.clone()).collect();
        let modes = self.modes.discover(&signatures)?;
        let labels = modes.labels().to_vec();
        // Outcomes per (skill, mode).
        let mut tallies: BTreeMap<(usize, usize), BTreeMap<&str, usize>> = BTreeMap::new();
        for (o, &m) in all.iter().zip(&labels) {
            *tallies
                .entry((o.skill, m))
                .or_default()
                .entry(o.outcome.as_str())
                .or_default() += 1;
        }
        let mut index: BTreeMap<(usize, usize), usize> = BTreeMap::new();
        let states: Vec<State> = tallies
            .iter()
            .enumerate()
            .map(|(i, (&(skill, mode), outcomes))| {
                index.insert((skill, mode), i);
                // Majority outcome; ties go to the alphabetically first, "success" before
                // a failure only by count.
                let (kind, _) = outcomes
                    .iter()
                    .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0)))
                    .map_or((SUCCESS, &0), |(k, c)| (*k, c));
                State {
                    skill,
                    mode,
                    kind: kind.to_owned(),
                    count: outcomes.values().sum(),
                    mixed: outcomes.len() > 1,
                }
            })
            .collect();
        let mut counts: BTreeMap<(usize, usize), usize> = BTreeMap::new();
        let mut k = 0;
        for execution in executions {
            let ids: Vec<usize> = execution
                .iter()
                .map(|o| {
                    let id = index[&(o.skill, labels[k])];
                    k += 1;
                    id
                })
                .collect();
            for w in ids.windows(2) {
                *counts.entry((w[0], w[1])).or_default() += 1;
            }
        }
        let transitions = Edge::from_counts(&counts);
        let mut observed_after: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        for (i, o) in all.iter().enumerate() {
            observed_after.entry(o.skill).or_default().push(i);
        }
        let nearest: Vec<NearestOther> = all
            .iter()
            .enumerate()
            .map(|(i, o)| NearestOther {
                skill: o.skill,
                distance: modes
                    .nearest_other(i, &observed_after[&o.skill])
                    .map_or(f64::INFINITY, |(_, d)| d),
                success: o.outcome == SUCCESS,
            })
            .collect();
        let failure_mates: Vec<Option<(usize, f64)>> = all
            .iter()
            .enumerate()
            .map(|(i, o)| {
                if o.outcome == SUCCESS {
                    return None;
                }
                let mates: Vec<usize> = observed_after[&o.skill]
                    .iter()
                    .copied()
                    .filter(|&j| all[j].outcome == o.outcome)
                    .collect();
                modes.nearest_other(i, &mates)
            })
            .collect();
        let floor = 0.1 * modes.bandwidth();
        let novelty_distance = novelty_distances(&nearest, self.modes.false_alarm, floor);
        let success_distance = success_distances(&nearest, self.modes.false_alarm, floor);
        let stop_ranges = StopRange::of_classes(&all);
        Ok(ManipulationGraph {
            modes,
            states,
            transitions,
            observed_after,
            outcomes: all.iter().map(|o| o.outcome.clone()).collect(),
            novelty_distance,
            success_distance,
            failure_mates,
            stop_ranges,
        })
    }
}

/// A training signature's distance (standardised units) to the nearest other one measured
/// after the same skill.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearestOther {
    /// The skill it was measured after.
    pub skill: usize,
    /// The distance (infinite when it is the skill's only one).
    pub distance: f64,
    /// Whether the skill succeeded.
    pub success: bool,
}

/// A skill with at least this many successful training signatures gets at least the
/// distance their own spread calls for: the median of their nearest-neighbour distances
/// times the factor that `false_alarm` of all training signatures exceed, each in units of
/// its own skill's median.
///
/// Why: the pooled distance is set mostly by the tight, well-observed skills and by failure
/// signatures that come in near-identical groups (ten executions of one fault at one
/// site), and a skill whose successful contact varies from one execution to the next (how
/// the cylinder hangs in the grasp after the lift) then has its successes called novel —
/// at seed 27182, 6 of 20 after the lift, each 1.05–1.27 times the distance. Why their
/// median and not the distance `false_alarm` of them exceed: with fewer than 39 successes
/// that is the largest of their distances, which one odd success sets, and the skill's
/// distance then reached over failures beside its successes (measured with `bash
/// scripts/evaluate_seeds.sh`, eleven seeds and five new ones: held-out failures found
/// novel grasp 93.1 → 96.4 %, unscrew 86.4 → 88.6 %, peg 71.0 → 77.9 %; bars 7, 2, 1 →
/// 9, 2, 1 of 11 and 2, 3, 0 → 4, 4, 0 of 5; see docs/evaluation.md). Why from 5 and not only
/// from 10: a skill that few executions succeed in can still be observed often, failing
/// in tight groups that set its median — the unscrew's press into the twist at 4711, 6
/// successes 0.29–0.65 from each other among 10 failures within 0.17, its distance the
/// pooled 0.61, and test successes called novel 6 of 16 times (from 5: unscrew bars 7 → 9
/// of 11, false alarms 2.7 → 1.5 %, the grasp and the peg unchanged; 3 gave the same). Why
/// not from 2: one or two distances say nothing about a spread.
pub const OWN_SUCCESSES: usize = 5;

/// The novelty distance of each skill, from every training signature's distance to the
/// nearest other one measured after the same skill. The pooled distance is the one that
/// `false_alarm` of all of them exceed; a skill whose signatures lie farther apart gets
/// more: its median distance times the factor that `false_alarm` of all distances exceed,
/// each in units of its own skill's median; and a skill with [`OWN_SUCCESSES`] or more
/// successful signatures at least their median distance times that factor. Never less than
/// `floor`.
///
/// Why per skill: the nearest-neighbour distance grows as a sample thins out, and the last
/// skills of a chain are observed least (a failed training execution stops at its failure:
/// in the peg, 10 signatures after the insert against 80 after the approach). One distance
/// calibrated on all of them is set by the well-observed skills and calls the successes
/// of the thinly observed ones novel. Why never less than the pooled distance: a skill's
/// median can be small because most of its signatures come in tight groups while the
/// rest spread (the grasp's lift: median 0.28, the largest 1.44), and a distance below
/// the pooled one then calls its ordinary successes novel. (Measured: see docs/evaluation.md,
/// the monitor.)
///
/// ```
/// use manigraph::manipulation::{NearestOther, novelty_distances};
/// let at = |skill, distance, success| NearestOther { skill, distance, success };
/// // 50 signatures after skill 0 lie about 1 apart, 2 after skill 1 about 4, and 10
/// // after skill 2 about 0.1.
/// let spread = |i: usize| 1.0 + 0.01 * i as f64;
/// let mut nearest: Vec<NearestOther> = (0..50)
///     .map(|i| at(0, spread(i), true))
///     .chain((0..2).map(|i| at(1, 4.0 * spread(i), true)))
///     .chain((0..10).map(|i| at(2, 0.1 * spread(i), false)))
///     .collect();
/// let d = novelty_distances(&nearest, 0.05, 0.0);
/// assert!(d[&1] > 3.0 * d[&0]);
/// // The tight skill keeps the pooled distance.
/// assert_eq!(d[&2], d[&0]);
/// assert!(d[&0] > 1.0 && d[&0] < 1.5);
/// // Ten successes after skill 2 that lie 0.2 to 2 apart (median 1.2): skill 2 reaches as
/// // far as its median calls for, at the factor skill 1 gets for its median of 4.04.
/// nearest.extend((0..10).map(|i| at(2, 0.2 * (i + 1) as f64, true)));
/// let d = novelty_distances(&nearest, 0.05, 0.0);
/// assert!(d[&2] > 2.0);
/// assert!((d[&2] / 1.2 - d[&1] / 4.04).abs() < 1e-9);
/// ```
pub fn novelty_distances(
    nearest: &[NearestOther],
    false_alarm: f64,
    floor: f64,
) -> BTreeMap<usize, f64> {
    let spreads = Spreads::of(nearest, false_alarm);
    let pooled = calibrated_threshold(nearest.iter().map(|n| n.distance).collect(), false_alarm);
    spreads
        .median
        .iter()
        .map(|(&skill, m)| {
            let spread = m.map_or(0.0, |m| spreads.factor * m);
            let own = spreads.own(skill).unwrap_or(0.0);
            (skill, spread.max(own).max(pooled).max(floor))
        })
        .collect()
}

/// The distance of each skill with [`OWN_SUCCESSES`] or more successful training
/// signatures within which a signature whose nearest training signature is one of those
/// successes is that success: their median nearest-neighbour distance times the factor of
/// [`novelty_distances`], never less than `floor`: the distance [`novelty_distances`] gives
/// the skill without the pooled distance and the spread of all the skill's signatures.
///
/// Why: a skill's successes end in one contact state and answer the exploration alike,
/// while failures spread (how hard a slide ends against a wall), and the pooled
/// distance, set by all signatures, reaches from a success over a failure beside it that
/// was never seen: held out of training, the peg resting on the board's top surface after
/// the drop, where the groove's floor was its goal, passed for the drop's success 76 of
/// 213 times over the sixteen seeds of the README. Beside a training failure the skill's
/// whole distance still holds. (Measured with `bash scripts/evaluate_seeds.sh`, sixteen
/// seeds: the peg's held-out failures found novel 67.5 → 76.0 %, that one 108 → 173 of
/// 213; false alarms 0.6 → 1.1 % on average, at most 1.8 %; the grasp's and the unscrew's
/// scores unchanged. What it costs: one skill's successes fall below 0.9 at three seeds,
/// at worst 16 of 20; see docs/evaluation.md.)
///
/// ```
/// use manigraph::manipulation::{NearestOther, novelty_distances, success_distances};
/// let at = |skill, distance, success| NearestOther { skill, distance, success };
/// // After skill 0, 20 successes about 0.1 apart; after skill 1, 20 failures about 1
/// // apart: the pooled distance, and so skill 0's novelty distance, is about 1.
/// let nearest: Vec<NearestOther> = (0..20)
///     .map(|i| at(0, 0.1 + 0.001 * i as f64, true))
///     .chain((0..20).map(|i| at(1, 1.0 + 0.01 * i as f64, false)))
///     .collect();
/// assert!(novelty_distances(&nearest, 0.05, 0.0)[&0] > 1.0);
/// let within_successes = success_distances(&nearest, 0.05, 0.0);
/// assert!(within_successes[&0] > 0.1 && within_successes[&0] < 0.15);
/// // Skill 1 has no successes, and 4 are too few for a distance of their own.
/// assert!(!within_successes.contains_key(&1));
/// assert!(success_distances(&nearest[16..], 0.05, 0.0).is_empty());
/// ```
pub fn success_distances(
    nearest: &[NearestOther],
    false_alarm: f64,
    floor: f64,
) -> BTreeMap<usize, f64> {
    let spreads = Spreads::of(nearest, false_alarm);
    spreads
        .median
        .keys()
        .filter_map(|&skill| Some((skill, spreads.own(skill)?.max(floor))))
        .collect()
}

/// Each skill's median nearest-neighbour distance, its successes' (from
/// [`OWN_SUCCESSES`] of them) and the factor that `false_alarm` of all distances exceed,
/// each in units of its own skill's median.
struct Spreads {
    median: BTreeMap<usize, Option<f64>>,
    success_median: BTreeMap<usize, f64>,
    factor: f64,
}

impl Spreads {
    fn of(nearest: &[NearestOther], false_alarm: f64) -> Self {
        let mut per_skill: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
        let mut successes: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
        for n in nearest {
            per_skill.entry(n.skill).or_default().push(n.distance);
            if n.success {
                successes.entry(n.skill).or_default().push(n.distance);
            }
        }
        let median: BTreeMap<usize, Option<f64>> = per_skill
            .into_iter()
            .map(|(skill, ds)| (skill, finite_median(ds).filter(|&m| m > 0.0)))
            .collect();
        let ratios: Vec<f64> = nearest
            .iter()
            .map(|n| median[&n.skill].map_or(f64::INFINITY, |m| n.distance / m))
            .collect();
        let success_median = successes
            .into_iter()
            .filter(|(_, ds)| ds.len() >= OWN_SUCCESSES)
            .filter_map(|(skill, ds)| Some((skill, finite_median(ds)?)))
            .collect();
        Self {
            median,
            success_median,
            factor: calibrated_threshold(ratios, false_alarm),
        }
    }

    /// The distance the successes of `skill` call for, if it has enough of them.
    fn own(&self, skill: usize) -> Option<f64> {
        self.success_median.get(&skill).map(|m| self.factor * m)
    }
}

/// The median of the finite distances among `ds`, if there is one.
fn finite_median(ds: Vec<f64>) -> Option<f64> {
    let mut finite: Vec<f64> = ds.into_iter().filter(|d| d.is_finite()).collect();
    (!finite.is_empty()).then(|| median_in_place(&mut finite))
}

/// Version of the `manipulation_graph.json` layout.
pub const SCHEMA_VERSION: u32 = 7;

#[derive(Serialize, Deserialize)]
struct ModeJson {
    id: usize,
    count: usize,
}

/// One training signature as the monitor keeps it.
#[derive(Serialize, Deserialize)]
struct TrainingJson {
    skill: usize,
    outcome: String,
    failure_mate: Option<(usize, f64)>,
}

/// What the monitor measures against: the modes (with the standardised training
/// signatures) and each training signature's skill, outcome and failure mate.
#[derive(Serialize, Deserialize)]
struct MonitorJson {
    modes: Modes,
    training: Vec<TrainingJson>,
}

#[derive(Serialize, Deserialize)]
struct GraphJson {
    schema_version: u32,
    modes: Vec<ModeJson>,
    novelty_distance: BTreeMap<usize, f64>,
    success_distance: BTreeMap<usize, f64>,
    states: Vec<State>,
    edges: Vec<Edge>,
    stop_ranges: Vec<StopRange>,
    monitor: MonitorJson,
}

/// Only the version, read first so that another layout is named as such.
#[derive(Deserialize)]
struct VersionJson {
    schema_version: u32,
}

/// Why a `manipulation_graph.json` cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ManipulationGraphReadError {
    /// Not JSON of this layout (with line and column).
    #[error("{0}")]
    Json(#[from] serde_json::Error),
    /// Another layout version.
    #[error(
        "schema_version {0}: this build reads version {SCHEMA_VERSION}{hint}",
        hint = if *.0 < 7 { " (before version 7 the file had no arm stops to monitor against; train the graph again)" } else { "" }
    )]
    Version(u32),
    /// A field holds a value the graph cannot have.
    #[error("{field}: {problem}")]
    Field {
        /// Where, e.g. `states[3].mode`.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
}

fn bad(field: impl Into<String>, problem: impl Into<String>) -> ManipulationGraphReadError {
    ManipulationGraphReadError::Field {
        field: field.into(),
        problem: problem.into(),
    }
}

impl ManipulationGraph {
    /// The verdict on `signature`, measured after executing `skill`, and on where the arm
    /// stopped against the skill's goal (`stop`, if recorded). The touch names a state —
    /// the skill's success or a known failure — by the nearest training signatures after
    /// the skill (beyond the calibrated distance, and between no two observations of a
    /// failure, novel by touch); with a stop, that state holds only if the arm stopped
    /// within the range the state's training executions stopped in ([`StopRange`]), else
    /// it is novel by its stop. One call per executed skill; nothing is re-fitted.
    ///
    /// ```
    /// use manigraph::explore::{ArmStop, TactileSignature};
    /// use manigraph::manipulation::{Assessment, ManipulationGraphParams, NovelBy, Observation};
    /// let obs = |skill, a: f64, outcome: &str, i: usize| Observation {
    ///     skill,
    ///     signature: TactileSignature {
    ///         values: vec![a + 0.01 * (i / 2 % 3) as f64, 1.0 - 0.01 * (i / 2 % 2) as f64],
    ///     },
    ///     stop: Some(ArmStop { mm: [0.0, 0.0, 0.01 * (i % 4) as f64] }),
    ///     outcome: outcome.into(),
    /// };
    /// // Skill 0 succeeds with the signature near 0 and fails ("slip") near 5, the arm
    /// // stopping at its goal either way.
    /// let training: Vec<Vec<Observation>> = (0..12)
    ///     .map(|i| vec![if i % 2 == 0 { obs(0, 0.0, "success", i) } else { obs(0, 5.0, "slip", i) }])
    ///     .collect();
    /// let graph = ManipulationGraphParams::default().learn(&training).unwrap();
    /// let at_goal = ArmStop { mm: [0.0, 0.0, 0.0] };
    /// let success = obs(0, 0.0, "", 1).signature;
    /// assert!(matches!(graph.monitor(0, &success, Some(&at_goal)), Assessment::Success { .. }));
    /// assert_eq!(graph.monitor(0, &obs(0, 5.0, "", 2).signature, Some(&at_goal)).label(), "slip");
    /// assert_eq!(graph.monitor(0, &obs(0, -9.0, "", 0).signature, None).label(), "novel");
    /// // A known mode never seen after skill 1.
    /// assert_eq!(graph.monitor(1, &success, None).label(), "novel");
    /// // The touch of a success, the arm stopped 6 mm short of its goal: never seen.
    /// let short = ArmStop { mm: [0.0, 0.0, -6.0] };
    /// assert!(matches!(
    ///     graph.monitor(0, &success, Some(&short)),
    ///     Assessment::Novel { by: NovelBy::Stop, .. }
    /// ));
    /// ```
    pub fn monitor(
        &self,
        skill: usize,
        signature: &TactileSignature,
        stop: Option<&ArmStop>,
    ) -> Assessment {
        let by_touch = self.by_touch(skill, signature);
        let (mode, kind) = match &by_touch {
            Assessment::Success { mode } => (*mode, SUCCESS),
            Assessment::KnownFailure { mode, kind } => (*mode, kind.as_str()),
            Assessment::Novel { .. } => return by_touch,
        };
        match stop.and_then(|stop| self.stop_outside(skill, kind, stop)) {
            Some(score) => Assessment::Novel {
                mode: Some(mode),
                score,
                by: NovelBy::Stop,
            },
            None => by_touch,
        }
    }

    /// How far `stop` lies outside where the training executions of `skill` that ended in
    /// `outcome` stopped ([`StopRange::outside`]), when beyond their range; `None` when
    /// within it, or when none of them has a stop.
    fn stop_outside(&self, skill: usize, outcome: &str, stop: &ArmStop) -> Option<f64> {
        let range = self
            .stop_ranges
            .iter()
            .find(|r| r.skill == skill && r.outcome == outcome)?;
        let score = range.outside(stop);
        (score > 1.0).then_some(score)
    }

    /// The verdict by the fingertips' answer alone.
    fn by_touch(&self, skill: usize, signature: &TactileSignature) -> Assessment {
        // Distances to every training signature after the skill, measured once: the
        // nearest decides, and beyond the novelty distance the failures among them do.
        let measured = self.observed_after.get(&skill).and_then(|after| {
            let distances = self.modes.distances_to(signature, after)?;
            let (j, distance) = after
                .iter()
                .copied()
                .zip(distances.iter().copied())
                .min_by(|a, b| a.1.total_cmp(&b.1))?;
            Some((after, distances, j, distance))
        });
        let Some((after, distances, j, distance)) = measured else {
            return Assessment::Novel {
                mode: None,
                score: f64::INFINITY,
                by: NovelBy::Touch,
            };
        };
        let mode = self.modes.labels()[j];
        let nearest_succeeded = self.outcomes.get(j).is_some_and(|o| o == SUCCESS);
        let limit = match self.success_distance.get(&skill) {
            Some(within) if nearest_succeeded => Some(within),
            _ => self.novelty_distance.get(&skill),
        };
        let score = limit.map_or(f64::INFINITY, |limit| distance / limit);
        if score > 1.0 || score.is_nan() {
            return match self.between_failures(after, &distances) {
                Some(j) => Assessment::KnownFailure {
                    mode: self.modes.labels()[j],
                    kind: self.outcomes[j].clone(),
                },
                None => Assessment::Novel {
                    mode: Some(mode),
                    score,
                    by: NovelBy::Touch,
                },
            };
        }
        // Far closer to a contact mode never seen after this skill than to anything seen
        // after it: a state the graph does not have.
        if let Some((k, elsewhere)) = self.modes.nearest_of_all(signature) {
            let other = self.modes.labels()[k];
            let seen = self
                .states
                .iter()
                .any(|s| s.skill == skill && s.mode == other);
            if !seen && elsewhere < UNSEEN_MODE_SHARE * distance {
                return Assessment::Novel {
                    mode: Some(other),
                    score,
                    by: NovelBy::Touch,
                };
            }
        }
        let Some(state) = self
            .states
            .iter()
            .find(|s| s.skill == skill && s.mode == mode)
        else {
            // Every training signature after `skill` is in one of its states.
            return Assessment::Novel {
                mode: Some(mode),
                score,
                by: NovelBy::Touch,
            };
        };
        // A state whose training observations disagree (a mode that holds successes and
        // failures of the skill alike) is decided by the nearest one's own outcome.
        let kind = if state.mixed {
            self.outcomes.get(j).unwrap_or(&state.kind)
        } else {
            &state.kind
        };
        if kind == SUCCESS {
            Assessment::Success { mode }
        } else {
            Assessment::KnownFailure {
                mode,
                kind: kind.clone(),
            }
        }
    }

    /// The training failure among `after` (the training signatures after one skill, in
    /// ascending order as `observed_after` holds them) that a signature at `distances` from
    /// them lies between, with the nearest other one of its kind, if any: inside the ball
    /// whose diameter joins the two — seen from the signature they lie at least a right
    /// angle apart, `d₁² + d₂² ≤ d₁₂²` — the one whose ball's centre is nearest.
    ///
    /// Between two observations of one failure lies that failure. A failure's responses
    /// can spread in a few directions (the unscrew's blade resting unseated on the head
    /// presses one fingertip or the other), and where training saw one or two of a
    /// direction their neighbours were found novel. The ball reaches no farther than the
    /// two observations do: a ball about each of them, of half their distance, took in
    /// unseen failures beside a failure whose observations lie far apart (the grasp's weak
    /// grip, held out, beside one finger on the cylinder). (Measured with `bash
    /// scripts/evaluate_seeds.sh`, see docs/evaluation.md.)
    fn between_failures(&self, after: &[usize], distances: &[f64]) -> Option<usize> {
        // A mate is a training signature after the same skill: it is among `after`.
        let to = |j: usize| after.binary_search(&j).ok().map(|k| distances[k]);
        after
            .iter()
            .zip(distances)
            .filter_map(|(&i, &a)| {
                let (j, apart) = (*self.failure_mates.get(i)?)?;
                let b = to(j)?;
                let sum = a * a + b * b;
                // Squared distance to the centre of the ball: (d₁² + d₂²)/2 − d₁₂²/4.
                (sum <= apart * apart).then_some((i, 0.5 * sum - 0.25 * apart * apart))
            })
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .map(|(i, _)| i)
    }

    /// The graph as `manipulation_graph.json` (docs/manipulation_graph.md):
    /// `schema_version`, `modes` (`id`, `count` of training signatures),
    /// `novelty_distance`, `success_distance`, `states` (`skill`, `mode`, `kind`, `count`,
    /// `mixed`), `edges` (`from`, `to` state indices, `count`, `probability`), and
    /// `monitor`: what [`ManipulationGraph::monitor`] measures against, so that
    /// [`ManipulationGraph::from_json`] gives back the same graph.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        let modes = (0..self.modes.n_modes())
            .map(|id| ModeJson {
                id,
                count: self.modes.labels().iter().filter(|&&l| l == id).count(),
            })
            .collect();
        let mut skill_of = vec![0; self.outcomes.len()];
        for (&skill, after) in &self.observed_after {
            for &i in after {
                if let Some(s) = skill_of.get_mut(i) {
                    *s = skill;
                }
            }
        }
        let training = skill_of
            .into_iter()
            .zip(&self.outcomes)
            .zip(&self.failure_mates)
            .map(|((skill, outcome), mate)| TrainingJson {
                skill,
                outcome: outcome.clone(),
                failure_mate: *mate,
            })
            .collect();
        serde_json::to_string_pretty(&GraphJson {
            schema_version: SCHEMA_VERSION,
            modes,
            novelty_distance: self.novelty_distance.clone(),
            success_distance: self.success_distance.clone(),
            states: self.states.clone(),
            edges: self.transitions.clone(),
            stop_ranges: self.stop_ranges.clone(),
            monitor: MonitorJson {
                modes: self.modes.clone(),
                training,
            },
        })
    }

    /// Reads a graph written by [`ManipulationGraph::to_json`]: it monitors as the graph
    /// that was written (another process can monitor with the graph an exploration
    /// learned). Checks that lengths agree, numbers are finite, distances positive, and
    /// states, edges and failure mates name what exists; an error names the field.
    ///
    /// ```
    /// use manigraph::explore::TactileSignature;
    /// use manigraph::manipulation::{ManipulationGraph, ManipulationGraphParams, Observation};
    /// let obs = |a: f64, outcome: &str, i: usize| Observation {
    ///     skill: 0,
    ///     signature: TactileSignature { values: vec![a + 0.01 * (i % 3) as f64, 1.0] },
    ///     stop: None,
    ///     outcome: outcome.into(),
    /// };
    /// let training: Vec<Vec<Observation>> = (0..12)
    ///     .map(|i| vec![if i % 2 == 0 { obs(0.0, "success", i) } else { obs(5.0, "slip", i) }])
    ///     .collect();
    /// let graph = ManipulationGraphParams::default().learn(&training).unwrap();
    /// let read = ManipulationGraph::from_json(&graph.to_json().unwrap()).unwrap();
    /// assert_eq!(read, graph);
    /// assert_eq!(read.monitor(0, &obs(5.0, "", 1).signature, None).label(), "slip");
    /// ```
    pub fn from_json(text: &str) -> Result<ManipulationGraph, ManipulationGraphReadError> {
        let version: VersionJson = serde_json::from_str(text)?;
        if version.schema_version != SCHEMA_VERSION {
            return Err(ManipulationGraphReadError::Version(version.schema_version));
        }
        let doc: GraphJson = serde_json::from_str(text)?;
        let modes = doc.monitor.modes;
        modes
            .check()
            .map_err(|(field, problem)| bad(format!("monitor.modes.{field}"), problem))?;
        let n = modes.labels().len();
        if doc.monitor.training.len() != n {
            return Err(bad(
                "monitor.training",
                format!(
                    "{} entries for {n} training signatures in monitor.modes",
                    doc.monitor.training.len()
                ),
            ));
        }
        let mut observed_after: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        for (i, t) in doc.monitor.training.iter().enumerate() {
            observed_after.entry(t.skill).or_default().push(i);
            if let Some((j, d)) = t.failure_mate {
                let mate_of_skill = doc
                    .monitor
                    .training
                    .get(j)
                    .is_some_and(|m| m.skill == t.skill);
                if !mate_of_skill || j == i || !(d.is_finite() && d >= 0.0) {
                    return Err(bad(
                        format!("monitor.training[{i}].failure_mate"),
                        format!(
                            "[{j}, {d}] is no other training signature of skill {} at a finite distance",
                            t.skill
                        ),
                    ));
                }
            }
        }
        for (name, distances) in [
            ("novelty_distance", &doc.novelty_distance),
            ("success_distance", &doc.success_distance),
        ] {
            if let Some((skill, d)) = distances
                .iter()
                .find(|(_, d)| !(d.is_finite() && **d > 0.0))
            {
                return Err(bad(
                    format!("{name}.{skill}"),
                    format!("{d} is not a positive distance"),
                ));
            }
        }
        for (i, r) in doc.stop_ranges.iter().enumerate() {
            let numbers = r.low.iter().chain(&r.high).chain(&r.margin);
            if let Some(x) = numbers.clone().find(|x| !x.is_finite()) {
                return Err(bad(
                    format!("stop_ranges[{i}]"),
                    format!("{x} is not finite"),
                ));
            }
            if let Some(a) = (0..3).find(|&a| r.low[a] > r.high[a]) {
                return Err(bad(
                    format!("stop_ranges[{i}].low"),
                    format!("{} above high {} on axis {a}", r.low[a], r.high[a]),
                ));
            }
            if let Some(m) = r.margin.iter().find(|m| **m <= 0.0) {
                return Err(bad(
                    format!("stop_ranges[{i}].margin"),
                    format!("{m} is not a positive distance"),
                ));
            }
        }
        for (i, state) in doc.states.iter().enumerate() {
            if state.mode >= modes.n_modes() {
                return Err(bad(
                    format!("states[{i}].mode"),
                    format!("{} but there are {} modes", state.mode, modes.n_modes()),
                ));
            }
        }
        for (i, e) in doc.edges.iter().enumerate() {
            for (name, id) in [("from", e.from), ("to", e.to)] {
                if id >= doc.states.len() {
                    return Err(bad(
                        format!("edges[{i}].{name}"),
                        format!("{id} but there are {} states", doc.states.len()),
                    ));
                }
            }
            if !(0.0..=1.0).contains(&e.probability) {
                return Err(bad(
                    format!("edges[{i}].probability"),
                    format!("{} is not a probability in [0, 1]", e.probability),
                ));
            }
        }
        let (outcomes, failure_mates) = doc
            .monitor
            .training
            .into_iter()
            .map(|t| (t.outcome, t.failure_mate))
            .unzip();
        Ok(ManipulationGraph {
            modes,
            states: doc.states,
            transitions: doc.edges,
            observed_after,
            outcomes,
            novelty_distance: doc.novelty_distance,
            success_distance: doc.success_distance,
            failure_mates,
            stop_ranges: doc.stop_ranges,
        })
    }

    /// The graph in Graphviz DOT: one node per state (`skill k / mode m`, green for a
    /// success, red for a failure with its kind), edges labelled `probability (count)`.
    pub fn to_dot(&self) -> String {
        let mut out = String::from("digraph manipulation {\n  rankdir=LR;\n");
        for (i, s) in self.states.iter().enumerate() {
            let colour = if s.kind == SUCCESS {
                "palegreen"
            } else {
                "lightpink"
            };
            out.push_str(&format!(
                "  s{i} [label=\"skill {} / mode {}\\n{}\", style=filled, fillcolor={colour}];\n",
                s.skill, s.mode, s.kind
            ));
        }
        for t in &self.transitions {
            out.push_str(&format!(
                "  s{} -> s{} [label=\"{:.2} ({})\"];\n",
                t.from, t.to, t.probability, t.count
            ));
        }
        out.push_str("}\n");
        out
    }
}
