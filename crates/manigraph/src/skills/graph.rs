//! The skill graph: clusters of goal poses as nodes, observed successions as edges.

use super::goal::{GoalPose, mean_orientation, pose_features};
use super::{DemoSegments, GoalFrame, Segment, SkillError};
use crate::cluster::{Clusters, Embedding, SpectralParams, neighbour_scale};
use nalgebra::SVector;
use rand::{RngExt, SeedableRng, rngs::StdRng};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Settings of skill learning.
#[derive(Debug, Clone, PartialEq)]
pub struct SkillGraphParams {
    /// Metres of position that weigh as much as one radian of orientation in the goal
    /// features (default 0.1: 1 cm ≙ 5.7°).
    pub metres_per_radian: f64,
    /// Metres of position that weigh as much as one newton of force at the goal (default
    /// 0.001: 10 N ≙ 1 cm). The wrench joins the features when every segment has one:
    /// the controllers target pose *and* force, and goals that share a pose — pushing a part
    /// home, then holding it — differ in force. `None` leaves the wrench out.
    pub metres_per_newton: Option<f64>,
    /// Metres that weigh as much as one newton-metre of torque (default 0.01).
    pub metres_per_newton_metre: f64,
    /// Metres that weigh as much as a goal in contact against one in free space (default
    /// 0.005), joining the features with the wrench: the goal's force magnitude over
    /// [`CONTACT_FORCE`], at most 1, times this. The force enters linearly too, but a
    /// force-position controller that presses on something and one that holds the tool in
    /// the air are different targets even where they lie a few millimetres and a few
    /// newtons apart: the peg's slide into the groove ends falling off the edge, touching
    /// nothing, and the drop after it on the groove's floor with 4 N, 4.6–6.1 mm apart in
    /// position and force at seed 3040, where the two shared a cluster. (Measured with
    /// `bash scripts/sim_skills.sh` on the 24 seeds of the README and 40 more peg seeds,
    /// 3001–3040, and `scripts/score_hiro_skills.py`: at 5 mm the peg learns its 8 skills
    /// at all 40, least ARI 0.894 → 0.933; grasp and peg at the 24 seeds unchanged,
    /// unscrew least ARI 0.950 → 0.937; the HIRO chain, its boundaries and segments
    /// unchanged. 4 and 6 mm gave the same skill counts; at 3 mm 3040 keeps 7 skills, at
    /// 8 mm the unscrew at 3003 learns 2.) `None` leaves it out.
    pub metres_per_contact: Option<f64>,
    /// Metres that weigh as much as one count of tactile DC pressure above rest (default
    /// 2·10⁻⁵: 1000 counts ≙ 2 cm; a BioTac's PDC rises by about 150 counts per newton).
    /// The pressure joins the features when every segment has the same number of pressure
    /// streams: grasping an object and arriving beside it end at one pose, and only touch
    /// tells them apart. `None` leaves it out.
    pub metres_per_count: Option<f64>,
    /// Spectral clustering of the goal features (default: number of skills from the
    /// eigengap, at most 12; when no bandwidth is given, the median distance of a goal to
    /// its ⌈[`WIDTH_NEIGHBOUR_SHARE`]·D⌉-th nearest goal, D the number of demonstrations —
    /// a skill has a goal in about every demonstration; k-means in the row-normalised
    /// embedding, [`Embedding::RowNormalised`]: the eigengap often asks for more clusters
    /// than there are skills, clusters seen in too few demonstrations dissolve
    /// ([`Self::min_support`]), and in the random-walk embedding k-means then joined two
    /// tight, distant skills — the peg's slide to the corner and its insertion — rather
    /// than split a loose one; with the number from the eigengap, a cluster that repeats at
    /// once in most demonstrations is split in two, [`REPEAT_SHARE`]).
    pub clustering: SpectralParams,
    /// Smallest share of the demonstrations a skill must occur in (default 0.5). The
    /// segments of a cluster seen in fewer — a stray over-segmentation's goal somewhere
    /// along a motion — join the skill of the nearest goal outside such clusters. A step
    /// of the task is taken in every demonstration; a cluster in fewer than half of them is
    /// a piece of a step that the detector split only sometimes: at one seed, the
    /// unscrew's insert ending where the blade touches the slot, before it presses, and the
    /// twist's first degrees while the torque builds, each in 4 of 10 demonstrations.
    /// (Measured with `bash scripts/sim_skills.sh` and
    /// `bash scripts/evaluate_seeds.sh`, see the README: against 0.25, the unscrew's
    /// monitor met its bar on 5 instead of 1 of 11 evaluation seeds and on 3 instead of 1
    /// of 5 others.)
    pub min_support: f64,
    /// Travel (m) below which a segment counts as standing still (default 0.5 mm, five
    /// times the simulator's position noise; orientation weighs by `metres_per_radian`, the
    /// hand's aperture in metres). A segment whose goal lies this close to the previous
    /// segment's goal only changed the force there — a press after touching, a hold after a
    /// turn — and for a force-position controller it is the same target with the later
    /// force, so it is merged into the previous segment before clustering. So is a
    /// segment that goes on with the previous one's hand motion, like the fingers
    /// squeezing the object they closed on: both change the aperture by more than the arm
    /// travels, the same way, the first by at least this much. And so is a segment that
    /// is the tail of the previous one's motion, going on the same way by at most a tenth
    /// of it ([`TAIL_SHARE`], [`TAIL_ALIGNMENT`]), like the last degrees of a twist after a
    /// boundary where the turn eased off. `None` keeps every segment.
    pub stationary_travel: Option<f64>,
    /// Whether a cluster that labels two consecutive segments in at least
    /// [`REPEAT_SHARE`] of the demonstrations is split in two (default true; only with the
    /// number of skills from the eigengap).
    pub split_repeats: bool,
}

impl Default for SkillGraphParams {
    fn default() -> Self {
        Self {
            metres_per_radian: 0.1,
            metres_per_newton: Some(0.001),
            metres_per_newton_metre: 0.01,
            metres_per_contact: Some(0.005),
            metres_per_count: Some(2e-5),
            clustering: SpectralParams {
                embedding: Embedding::RowNormalised,
                ..SpectralParams::default()
            },
            min_support: 0.5,
            stationary_travel: Some(5e-4),
            split_repeats: true,
        }
    }
}

/// Mean and standard deviation of the wrench at a skill's goal, per axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WrenchStats {
    /// Fx Fy Fz (N), Mx My Mz (N·m).
    pub mean: [f64; 6],
    /// Standard deviation per axis.
    pub std: [f64; 6],
}

/// Mean and standard deviation of a vector quantity over a skill's goals, per component.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisStats {
    /// Mean per component.
    pub mean: Vec<f64>,
    /// Standard deviation per component.
    pub std: Vec<f64>,
}

/// A skill: the segments of one cluster.
#[derive(Debug, Clone, PartialEq)]
pub struct SkillNode {
    /// Node id, `0..n`, ordered by when the skill happens in the demonstrations.
    pub id: usize,
    /// Mean goal position and the rotation mean of the goal orientations.
    pub goal_pose: GoalPose,
    /// RMS distance of the goals from the mean position (m).
    pub position_spread: f64,
    /// RMS angle of the goals from the mean orientation (rad).
    pub orientation_spread: f64,
    /// Wrench at the goal, where recorded.
    pub goal_wrench: Option<WrenchStats>,
    /// Tactile DC pressure above rest at the goal, per fingertip (counts), where every goal
    /// has the same number of pressure streams.
    pub goal_pressure: Option<AxisStats>,
    /// Mean hand aperture at the goal (m), where recorded: the hand's target.
    pub goal_aperture: Option<f64>,
    /// Mean duration of the skill's (merged) segments (s): the pace of the motion.
    pub duration: f64,
    /// Number of (merged) segments in the skill.
    pub count: usize,
}

/// A directed edge: skill `from` was followed by skill `to`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Edge {
    /// Source node id.
    pub from: usize,
    /// Target node id.
    pub to: usize,
    /// Times observed.
    pub count: usize,
    /// `count` over all successions out of `from`.
    pub probability: f64,
}

impl Edge {
    /// Edges from succession counts `(from, to) → count`, each with its probability among
    /// the successions out of `from`.
    pub fn from_counts(counts: &BTreeMap<(usize, usize), usize>) -> Vec<Edge> {
        let mut out_total: BTreeMap<usize, usize> = BTreeMap::new();
        for (&(from, _), &c) in counts {
            *out_total.entry(from).or_default() += c;
        }
        counts
            .iter()
            .map(|(&(from, to), &count)| Edge {
                from,
                to,
                count,
                probability: count as f64 / out_total[&from] as f64,
            })
            .collect()
    }
}

/// A learned skill graph.
#[derive(Debug, Clone, PartialEq)]
pub struct SkillGraph {
    /// The frame of the goal poses.
    pub frame: GoalFrame,
    /// Skills.
    pub nodes: Vec<SkillNode>,
    /// Successions.
    pub edges: Vec<Edge>,
    /// Probability that a demonstration starts with each skill.
    pub start: BTreeMap<usize, f64>,
    /// Each demonstration's merged segments with their skill.
    pub demos: Vec<(String, Vec<(Segment, usize)>)>,
}

fn std_of(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    let m = values.iter().sum::<f64>() / n;
    (values.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / n).sqrt()
}

impl SkillGraphParams {
    /// Clusters the segments' goals into skills, merges consecutive segments of one skill
    /// within a demonstration, and builds the graph.
    ///
    /// Merging keeps the start of the first segment and the end and goal of the last: an
    /// over-segmented skill is one motion towards the goal where the last piece ends, so that
    /// goal (not the first piece's) is the controller's target. (The paper keeps the first
    /// segment and rejects the rest.)
    pub fn learn(&self, demos: &[DemoSegments]) -> Result<SkillGraph, SkillError> {
        if let Some(d) = demos.iter().find(|d| d.segments.is_empty()) {
            return Err(SkillError::EmptyDemo(d.id.clone()));
        }
        let frame = demos.first().map_or(GoalFrame::World, |d| d.frame);
        if let Some(d) = demos.iter().find(|d| d.frame != frame) {
            return Err(SkillError::MixedFrames(d.id.clone()));
        }
        if let Some(travel) = self
            .stationary_travel
            .filter(|t| !(t.is_finite() && *t >= 0.0))
        {
            return Err(SkillError::Setting(format!(
                "stationary_travel must be a distance ≥ 0 m, got {travel}"
            )));
        }
        let merged_still: Vec<DemoSegments>;
        let demos = match self.stationary_travel {
            Some(travel) => {
                merged_still = demos
                    .iter()
                    .map(|d| merge_stationary(d, travel, self.metres_per_radian))
                    .collect();
                &merged_still[..]
            }
            None => demos,
        };
        let all: Vec<&Segment> = demos.iter().flat_map(|d| &d.segments).collect();
        if all.is_empty() {
            return Err(SkillError::Empty);
        }
        let orientations: Vec<_> = all.iter().map(|s| s.goal.orientation).collect();
        let reference = mean_orientation(&orientations).ok_or(SkillError::Empty)?;
        let wrench_scale = self
            .metres_per_newton
            .filter(|_| all.iter().all(|s| s.goal_wrench.is_some()));
        let tips = all[0].goal_pressure.len();
        let pressure_scale = self
            .metres_per_count
            .filter(|_| tips > 0 && all.iter().all(|s| s.goal_pressure.len() == tips));
        let contact_scale = self.metres_per_contact.filter(|_| wrench_scale.is_some());
        let dim = 6
            + if wrench_scale.is_some() { 6 } else { 0 }
            + usize::from(contact_scale.is_some())
            + if pressure_scale.is_some() { tips } else { 0 };
        let mut points: Vec<f64> = Vec::with_capacity(all.len() * dim);
        for s in &all {
            points.extend(pose_features(&s.goal, &reference, self.metres_per_radian));
            if let (Some(per_newton), Some(w)) = (wrench_scale, s.goal_wrench) {
                points.extend(w[..3].iter().map(|f| f * per_newton));
                points.extend(w[3..].iter().map(|m| m * self.metres_per_newton_metre));
                if let Some(per_contact) = contact_scale {
                    points.push(per_contact * contact_share(&w));
                }
            }
            if let Some(per_count) = pressure_scale {
                points.extend(s.goal_pressure.iter().map(|p| p * per_count));
            }
        }
        let mut clustering = self.clustering.clone();
        if clustering.bandwidth.is_none() {
            // A skill has a goal in about every demonstration: the kernel width is the scale
            // at which a goal sees most (WIDTH_NEIGHBOUR_SHARE) of the demonstrations' goals
            // of its skill.
            let m = (demos.len() as f64 * WIDTH_NEIGHBOUR_SHARE).ceil() as usize;
            let width = neighbour_scale(&points, dim, m);
            clustering.bandwidth = (width > 0.0).then_some(width);
        }
        if let Clusters::Eigengap { max } = clustering.clusters {
            clustering.clusters = Clusters::Eigengap {
                max: max.min(all.len()),
            };
        }
        let fit = clustering.fit(&points, dim)?;
        let demo_of: Vec<usize> = demos
            .iter()
            .enumerate()
            .flat_map(|(d, demo)| std::iter::repeat_n(d, demo.segments.len()))
            .collect();
        let supported = dissolve_unsupported(
            fit.labels(),
            &demo_of,
            demos.len(),
            self.min_support,
            &points,
            dim,
        );
        // Only where the data chose the number of skills: a number given is not raised.
        let labels = &match clustering.clusters {
            Clusters::Eigengap { .. } if self.split_repeats => {
                split_repeated(&supported, &demo_of, demos.len(), &points, dim)
            }
            _ => supported,
        };
        // Merge consecutive same-cluster segments per demonstration.
        let mut merged: Vec<(String, Vec<(Segment, usize)>)> = Vec::new();
        let mut k = 0;
        for d in demos {
            let mut out: Vec<(Segment, usize)> = Vec::new();
            for s in &d.segments {
                let label = labels[k];
                k += 1;
                match out.last_mut() {
                    Some((last, l)) if *l == label => last.extend_to(s),
                    _ => out.push((s.clone(), label)),
                }
            }
            merged.push((d.id.clone(), out));
        }
        // Order skills by their mean relative time in the demonstrations.
        let n_clusters = labels.iter().max().map_or(0, |m| m + 1);
        let mut when = vec![(0.0, 0usize); n_clusters];
        for (_, segs) in &merged {
            let (t0, t1) = (segs[0].0.start, segs[segs.len() - 1].0.end);
            for (s, l) in segs {
                when[*l].0 += (0.5 * (s.start + s.end) - t0) / (t1 - t0).max(f64::MIN_POSITIVE);
                when[*l].1 += 1;
            }
        }
        let mut order: Vec<usize> = (0..n_clusters).filter(|&c| when[c].1 > 0).collect();
        order.sort_by(|&a, &b| {
            (when[a].0 / when[a].1 as f64).total_cmp(&(when[b].0 / when[b].1 as f64))
        });
        let mut relabel = vec![usize::MAX; n_clusters];
        for (new, &old) in order.iter().enumerate() {
            relabel[old] = new;
        }
        for (_, segs) in &mut merged {
            for (_, l) in segs.iter_mut() {
                *l = relabel[*l];
            }
        }
        Ok(assembled(frame, order.len(), merged))
    }
}

/// `step`'s segment in `demos` cut in two at the end of `first`: `first` in the skipped
/// skill, the rest in the segment's skill ([`SkillGraph::restore_step`]); nothing when no
/// segment matches the step or `first` does not end inside it.
fn cut(demos: &mut [(String, Vec<(Segment, usize)>)], step: &SkippedStep, first: Segment) {
    let Some((_, segments)) = demos.get_mut(step.demo) else {
        return;
    };
    let at = segments
        .iter()
        .position(|(s, _)| s.start == step.start && s.end == step.end);
    if let Some(i) = at.filter(|_| first.end > step.start && first.end < step.end) {
        let rest = Segment {
            start: first.end,
            ..segments[i].0.clone()
        };
        let skill = segments[i].1;
        segments.splice(i..=i, [(first, step.skipped), (rest, skill)]);
    }
}

/// The graph of `n` skills over the demonstrations' labelled segments: nodes, successions
/// and the start distribution.
fn assembled(
    frame: GoalFrame,
    n: usize,
    merged: Vec<(String, Vec<(Segment, usize)>)>,
) -> SkillGraph {
    let nodes = (0..n).map(|id| node(id, &merged)).collect();
    let mut counts: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    let mut starts: BTreeMap<usize, usize> = BTreeMap::new();
    for (_, segs) in &merged {
        *starts.entry(segs[0].1).or_default() += 1;
        for w in segs.windows(2) {
            *counts.entry((w[0].1, w[1].1)).or_default() += 1;
        }
    }
    let edges = Edge::from_counts(&counts);
    let start = starts
        .into_iter()
        .map(|(s, c)| (s, c as f64 / merged.len() as f64))
        .collect();
    SkillGraph {
        frame,
        nodes,
        edges,
        start,
        demos: merged,
    }
}

/// `demo` with each segment that stands still — its goal within `travel` of the previous
/// segment's goal in position, orientation (× `metres_per_radian`) and hand aperture —
/// merged into the previous segment, and with each segment that goes on with the previous
/// one's hand motion ([`hand_goes_on`]) or is the tail of its motion ([`motion_tails_off`])
/// merged into it.
fn merge_stationary(demo: &DemoSegments, travel: f64, metres_per_radian: f64) -> DemoSegments {
    let mut segments: Vec<Segment> = Vec::with_capacity(demo.segments.len());
    // Where each merged segment began: the goal of the one before it (none for the first).
    let mut began: Vec<Option<(GoalPose, Option<f64>)>> = Vec::with_capacity(demo.segments.len());
    for s in &demo.segments {
        let merge = match (segments.last(), began.last()) {
            (Some(last), Some(last_began)) => {
                goal_travel(last, s, metres_per_radian) < travel
                    || last_began.as_ref().is_some_and(|(pose, aperture)| {
                        let began = (pose, *aperture);
                        hand_goes_on(began, last, s, travel, metres_per_radian)
                            || motion_tails_off(began, last, s, travel, metres_per_radian)
                    })
            }
            _ => false,
        };
        let start = segments.last().map(|l| (l.goal, l.goal_aperture));
        match segments.last_mut() {
            Some(last) if merge => last.extend_to(s),
            _ => {
                segments.push(s.clone());
                began.push(start);
            }
        }
    }
    DemoSegments {
        id: demo.id.clone(),
        segments,
        frame: demo.frame,
    }
}

/// Whether `next` goes on with the hand motion of `last`, which began at `began` (pose and
/// aperture): both are hand motions — each changes the aperture by more than the arm
/// travels ([`arm_travel`]) — in the same direction, `last` by at least `travel`. The
/// fingers closing on an object and then squeezing it are one motion to the grip, also
/// when the detector puts a boundary where they touch and the arm has begun to move
/// before the next boundary.
fn hand_goes_on(
    began: (&GoalPose, Option<f64>),
    last: &Segment,
    next: &Segment,
    travel: f64,
    metres_per_radian: f64,
) -> bool {
    let (Some(a0), Some(a1), Some(a2)) = (began.1, last.goal_aperture, next.goal_aperture) else {
        return false;
    };
    let (first, second) = (a1 - a0, a2 - a1);
    first.abs() >= travel
        && first * second > 0.0
        && first.abs() > arm_travel(began.0, &last.goal, metres_per_radian)
        && second.abs() > arm_travel(&last.goal, &next.goal, metres_per_radian)
}

/// Share of the demonstrations whose goals of its own skill a goal sees within the
/// default kernel width of the goal clustering: the width is the median distance of a goal
/// to its ⌈share·D⌉-th nearest goal (D demonstrations). At a half the width came out finer
/// than the spread of one step's goals where the detector's boundaries catch a motion at
/// different points, and a step became two skills (the HIRO rotation, split where the
/// torque loads); at 1 neighbouring steps merge (the simulated unscrew had 2 skills at four
/// of eight seeds, the peg 7 at all eight). With the row-normalised embedding
/// ([`Embedding::RowNormalised`]) 0.75 merged the HIRO insertion into its neighbour (4
/// skills) and 0.6 split the rotation again (6); at 0.65 the HIRO chain has its 5 skills
/// and the simulated peg's slide into the groove and its drop to the bottom stay two at all
/// 64 seeds (at 3040, 4.6–6.1 mm apart in pose and force, they shared a cluster until the
/// goal's contact joined the features, [`SkillGraphParams::metres_per_contact`];
/// docs/skill_graph.md).
pub const WIDTH_NEIGHBOUR_SHARE: f64 = 0.65;

/// Force (N) from which a goal counts as fully in contact in the goal features
/// ([`SkillGraphParams::metres_per_contact`]): above the force sensor's noise at rest (the
/// simulator's 0.1–0.3 N), below the 2–4 N the scenes' touches stop at.
pub const CONTACT_FORCE: f64 = 1.0;

/// How much a goal with wrench `w` (Fx Fy Fz N, then torques) is in contact: its force
/// magnitude over [`CONTACT_FORCE`], at most 1.
fn contact_share(w: &[f64; 6]) -> f64 {
    (w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
        .sqrt()
        .min(CONTACT_FORCE)
        / CONTACT_FORCE
}

/// Largest share of the previous segment's travel that a segment going on the same way
/// may travel and still be the tail of that motion (the tail merge of
/// [`SkillGraphParams::stationary_travel`]).
pub const TAIL_SHARE: f64 = 0.1;

/// Least cosine between the travels of a motion and its tail (about 14°).
pub const TAIL_ALIGNMENT: f64 = 0.97;

/// Whether `next` is the tail of the motion of `last`, which began at `began` (pose and
/// aperture): `last` travelled at least `travel`, and `next` goes on the same way (the
/// cosine of their travels at least [`TAIL_ALIGNMENT`]) by at most [`TAIL_SHARE`] of it.
/// The detector can put a boundary where a motion slows down — the last few degrees of a
/// twist while the turn eases off — and the piece after it is no target of its own.
/// Travel is compared in position, rotation vector × `metres_per_radian` and aperture.
fn motion_tails_off(
    began: (&GoalPose, Option<f64>),
    last: &Segment,
    next: &Segment,
    travel: f64,
    metres_per_radian: f64,
) -> bool {
    let motion = displacement(began, (&last.goal, last.goal_aperture), metres_per_radian);
    let tail = displacement(
        (&last.goal, last.goal_aperture),
        (&next.goal, next.goal_aperture),
        metres_per_radian,
    );
    let (m, t) = (motion.norm(), tail.norm());
    m >= travel && t <= TAIL_SHARE * m && motion.dot(&tail) >= TAIL_ALIGNMENT * m * t
}

/// The travel from pose and aperture `a` to `b`: position (m), the world-frame rotation
/// vector × `metres_per_radian`, aperture (m; 0 where either is unknown).
fn displacement(
    a: (&GoalPose, Option<f64>),
    b: (&GoalPose, Option<f64>),
    metres_per_radian: f64,
) -> SVector<f64, 7> {
    let r = (b.0.orientation * a.0.orientation.inverse()).scaled_axis() * metres_per_radian;
    let aperture = match (a.1, b.1) {
        (Some(x), Some(y)) => y - x,
        _ => 0.0,
    };
    let (p, q) = (a.0.position, b.0.position);
    SVector::from([
        q[0] - p[0],
        q[1] - p[1],
        q[2] - p[2],
        r.x,
        r.y,
        r.z,
        aperture,
    ])
}

/// How far the goal moved from segment `a` to segment `b` (m): the largest of the arm's
/// travel ([`arm_travel`]) and the aperture change.
fn goal_travel(a: &Segment, b: &Segment, metres_per_radian: f64) -> f64 {
    let aperture = match (a.goal_aperture, b.goal_aperture) {
        (Some(x), Some(y)) => (x - y).abs(),
        _ => 0.0,
    };
    arm_travel(&a.goal, &b.goal, metres_per_radian).max(aperture)
}

/// The larger of the position distance and the rotation angle × `metres_per_radian` (m).
fn arm_travel(a: &GoalPose, b: &GoalPose, metres_per_radian: f64) -> f64 {
    let position = (0..3)
        .map(|k| (b.position[k] - a.position[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    position.max(a.orientation.angle_to(&b.orientation) * metres_per_radian)
}

/// Labels `0..k` after moving the points of clusters seen in fewer than
/// `⌈min_support · n_demos⌉` demonstrations to the cluster of their nearest point in a
/// supported one (all clusters stay when none is supported).
fn dissolve_unsupported(
    labels: &[usize],
    demo_of: &[usize],
    n_demos: usize,
    min_support: f64,
    points: &[f64],
    dim: usize,
) -> Vec<usize> {
    let k = labels.iter().max().map_or(0, |m| m + 1);
    let needed = (min_support * n_demos as f64).ceil().max(1.0) as usize;
    let supported: Vec<bool> = demos_seen(labels, demo_of, n_demos)
        .into_iter()
        .map(|seen| seen >= needed)
        .collect();
    if !supported.iter().any(|&s| s) {
        return labels.to_vec();
    }
    let row = |i: usize| &points[i * dim..(i + 1) * dim];
    let anchors: Vec<usize> = (0..labels.len())
        .filter(|&i| supported[labels[i]])
        .collect();
    let moved: Vec<usize> = (0..labels.len())
        .map(|i| {
            if supported[labels[i]] {
                return labels[i];
            }
            anchors
                .iter()
                .min_by(|&&a, &&b| {
                    crate::cluster::sq_dist(row(i), row(a))
                        .total_cmp(&crate::cluster::sq_dist(row(i), row(b)))
                })
                .map_or(labels[i], |&a| labels[a])
        })
        .collect();
    // Renumber the surviving clusters 0..k' in order of first appearance.
    let mut map = vec![usize::MAX; k];
    let mut next = 0;
    moved
        .iter()
        .map(|&l| {
            if map[l] == usize::MAX {
                map[l] = next;
                next += 1;
            }
            map[l]
        })
        .collect()
}

/// For each cluster `0..k` of `labels`, the number of demonstrations it labels a segment
/// of.
fn demos_seen(labels: &[usize], demo_of: &[usize], n_demos: usize) -> Vec<usize> {
    let k = labels.iter().max().map_or(0, |m| m + 1);
    let mut seen = vec![vec![false; n_demos]; k];
    for (&l, &d) in labels.iter().zip(demo_of) {
        seen[l][d] = true;
    }
    seen.iter()
        .map(|s| s.iter().filter(|&&x| x).count())
        .collect()
}

/// Demonstrations (as a per-demonstration flag) in which cluster `c` labels two
/// consecutive segments.
fn repeats(labels: &[usize], demo_of: &[usize], n_demos: usize, c: usize) -> Vec<bool> {
    let mut seen = vec![false; n_demos];
    for i in 1..labels.len() {
        if labels[i] == c && labels[i - 1] == c && demo_of[i] == demo_of[i - 1] {
            seen[demo_of[i]] = true;
        }
    }
    seen
}

/// Least share of the demonstrations in which a cluster must label two consecutive
/// segments, and in which each of its halves must then be seen, for the cluster to be
/// split in two (`split_repeated`). A step of the task is taken once in every
/// demonstration, so two steps that share a cluster repeat in about all of them: the peg's
/// slide into the groove and its drop in 20 of 20 at the evaluation seed 5772 (there five
/// stray goals took five of the eigengap's at most 12 clusters). A step the detector splits
/// often but not always repeats in fewer, and its pieces are not each in almost every
/// demonstration: the HIRO rotation in 10 of 15 trials, its halves in 10 and 14; the peg's
/// insertion at seed 5 in 12 of 20, its halves in 20 and 10.
pub const REPEAT_SHARE: f64 = 0.8;

/// Least distance between the centres of a split cluster's halves, in units of the RMS
/// distance of its goals from their half's centre (`split_repeated`): two steps lie apart,
/// while a motion split where only the hand or the force changed — the fingers' free
/// travel to the object after the arm's descent, at the descent's pose — gives two
/// halves of one blob of goals.
pub const SPLIT_SEPARATION: f64 = 2.0;

/// `labels` with each cluster that labels two consecutive segments of one demonstration
/// in at least [`REPEAT_SHARE`] of the demonstrations split in two: a step of the task is
/// taken once in a demonstration, and such a cluster holds two steps that follow each
/// other. The split is 2-means over the cluster's goal features, started from the mean
/// goal of the first and of the last segments of its repeats; it is kept when both halves
/// are seen in that share of the demonstrations, repeat in fewer than before and lie
/// [`SPLIT_SEPARATION`] apart. A single demonstration is left as it is: a repeat in it
/// says nothing about the others, and halves of one goal each have no spread to compare.
fn split_repeated(
    labels: &[usize],
    demo_of: &[usize],
    n_demos: usize,
    points: &[f64],
    dim: usize,
) -> Vec<usize> {
    if n_demos < 2 {
        return labels.to_vec();
    }
    let needed = (REPEAT_SHARE * n_demos as f64).ceil() as usize;
    let row = |i: usize| &points[i * dim..(i + 1) * dim];
    let mut labels = labels.to_vec();
    let mut tried = vec![false; labels.iter().max().map_or(0, |m| m + 1)];
    let count = |flags: Vec<bool>| flags.into_iter().filter(|&f| f).count();
    loop {
        let Some((c, before)) = (0..tried.len())
            .filter(|&c| !tried[c])
            .map(|c| (c, count(repeats(&labels, demo_of, n_demos, c))))
            .filter(|&(_, r)| r >= needed)
            .max_by_key(|&(_, r)| r)
        else {
            return labels;
        };
        tried[c] = true;
        // The first and the last segment of each run of `c` within a demonstration.
        let (mut first, mut last) = (Vec::new(), Vec::new());
        let mut i = 0;
        while i < labels.len() {
            let mut j = i;
            while labels[i] == c
                && j + 1 < labels.len()
                && labels[j + 1] == c
                && demo_of[j + 1] == demo_of[i]
            {
                j += 1;
            }
            if j > i {
                first.push(i);
                last.push(j);
            }
            i = j + 1;
        }
        let members: Vec<usize> = (0..labels.len()).filter(|&i| labels[i] == c).collect();
        let goals: Vec<f64> = members
            .iter()
            .flat_map(|&i| row(i).iter().copied())
            .collect();
        let mean = |idx: &[usize]| {
            let mut m = vec![0.0; dim];
            for &i in idx {
                for (a, b) in m.iter_mut().zip(row(i)) {
                    *a += b / idx.len() as f64;
                }
            }
            m
        };
        let halves = crate::cluster::lloyd(&goals, dim, [mean(&first), mean(&last)].concat());
        let new = tried.len();
        let mut split = labels.clone();
        for (&i, &half) in members.iter().zip(&halves.labels) {
            if half == 1 {
                split[i] = new;
            }
        }
        let seen = demos_seen(&split, demo_of, n_demos);
        let after = repeats(&split, demo_of, n_demos, c)
            .into_iter()
            .zip(repeats(&split, demo_of, n_demos, new))
            .filter(|(a, b)| *a || *b)
            .count();
        let spread = (halves.inertia / members.len() as f64).sqrt();
        let apart =
            crate::cluster::sq_dist(&halves.centroids[..dim], &halves.centroids[dim..]).sqrt();
        if seen[c] >= needed
            && seen.get(new).is_some_and(|&s| s >= needed)
            && after < before
            && apart >= SPLIT_SEPARATION * spread
        {
            labels = split;
            tried.push(false);
        }
    }
}

fn node(id: usize, merged: &[(String, Vec<(Segment, usize)>)]) -> SkillNode {
    let goals: Vec<&Segment> = merged
        .iter()
        .flat_map(|(_, s)| s)
        .filter(|(_, l)| *l == id)
        .map(|(s, _)| s)
        .collect();
    let count = goals.len() as f64;
    let mut position = [0.0; 3];
    for g in &goals {
        for (p, x) in position.iter_mut().zip(g.goal.position) {
            *p += x / count;
        }
    }
    let orientation =
        mean_orientation(&goals.iter().map(|g| g.goal.orientation).collect::<Vec<_>>())
            .unwrap_or_else(nalgebra::UnitQuaternion::identity);
    let position_spread = (goals
        .iter()
        .map(|g| {
            g.goal
                .position
                .iter()
                .zip(position)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
        })
        .sum::<f64>()
        / count)
        .sqrt();
    let orientation_spread = (goals
        .iter()
        .map(|g| g.goal.orientation.angle_to(&orientation).powi(2))
        .sum::<f64>()
        / count)
        .sqrt();
    let wrenches: Vec<[f64; 6]> = goals.iter().filter_map(|g| g.goal_wrench).collect();
    let goal_wrench = (!wrenches.is_empty()).then(|| {
        let mut mean = [0.0; 6];
        let mut std = [0.0; 6];
        for a in 0..6 {
            let axis: Vec<f64> = wrenches.iter().map(|w| w[a]).collect();
            mean[a] = axis.iter().sum::<f64>() / axis.len() as f64;
            std[a] = std_of(&axis);
        }
        WrenchStats { mean, std }
    });
    let tips = goals.first().map_or(0, |g| g.goal_pressure.len());
    let goal_pressure =
        (tips > 0 && goals.iter().all(|g| g.goal_pressure.len() == tips)).then(|| {
            let per_tip: Vec<Vec<f64>> = (0..tips)
                .map(|k| goals.iter().map(|g| g.goal_pressure[k]).collect())
                .collect();
            AxisStats {
                mean: per_tip
                    .iter()
                    .map(|v| v.iter().sum::<f64>() / v.len() as f64)
                    .collect(),
                std: per_tip.iter().map(|v| std_of(v)).collect(),
            }
        });
    let apertures: Vec<f64> = goals.iter().filter_map(|g| g.goal_aperture).collect();
    let goal_aperture =
        (!apertures.is_empty()).then(|| apertures.iter().sum::<f64>() / apertures.len() as f64);
    let duration = goals.iter().map(|g| g.end - g.start).sum::<f64>() / count;
    SkillNode {
        id,
        goal_pose: GoalPose {
            position,
            orientation,
        },
        goal_aperture,
        duration,
        position_spread,
        orientation_spread,
        goal_wrench,
        goal_pressure,
        count: goals.len(),
    }
}

/// Version of the `skill_graph.json` layout (docs/skill_graph.md).
pub const SCHEMA_VERSION: u32 = 2;

/// A segment of one demonstration that took in a step the others take on their own
/// ([`SkillGraph::skipped_steps`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SkippedStep {
    /// Index of the demonstration in [`SkillGraph::demos`].
    pub demo: usize,
    /// Start of the segment (s).
    pub start: f64,
    /// End of the segment (s).
    pub end: f64,
    /// The skill it went without.
    pub skipped: usize,
}

impl SkillGraph {
    /// The segments that went straight into skill `c` where most demonstrations take a
    /// step of their own first: from skill `a` where more than half of the successions out
    /// of `a` go to a skill `b` and more than half out of `b` go on to `c`; or as a
    /// demonstration's first segment where more than half of the demonstrations start with
    /// `b` and go on from it to `c`. The detector missed the boundary between `b` and `c`
    /// there, and the segment's goal, `c`'s, put the whole of it in `c`
    /// ([`DemoSegmentation::split_stretch`](super::DemoSegmentation::split_stretch) looks
    /// for it, [`Self::restore_skipped`] puts it back).
    ///
    /// ```
    /// use manigraph::cluster::Clusters;
    /// use manigraph::skills::{DemoSegments, GoalFrame, GoalPose, Segment, SkillGraphParams};
    /// use nalgebra::UnitQuaternion;
    /// let at = |x: f64, start: f64, end: f64| Segment {
    ///     start,
    ///     end,
    ///     goal: GoalPose { position: [x, 0.0, 0.0], orientation: UnitQuaternion::identity() },
    ///     goal_wrench: None,
    ///     goal_pressure: Vec::new(),
    ///     goal_aperture: None,
    /// };
    /// // Four demonstrations go to x = 0, 0.1 and 0.2; the last one misses the middle goal.
    /// let mut demos: Vec<DemoSegments> = (0..4)
    ///     .map(|i| DemoSegments {
    ///         id: format!("d{i}"),
    ///         segments: vec![at(0.0, 0.0, 1.0), at(0.1, 1.0, 2.0), at(0.2, 2.0, 3.0)],
    ///         frame: GoalFrame::World,
    ///     })
    ///     .collect();
    /// demos.push(DemoSegments {
    ///     id: "d4".into(),
    ///     segments: vec![at(0.0, 0.0, 1.0), at(0.2, 1.0, 3.0)],
    ///     frame: GoalFrame::World,
    /// });
    /// let mut params = SkillGraphParams::default();
    /// params.clustering.clusters = Clusters::Fixed(3);
    /// let graph = params.learn(&demos)?;
    /// let skipped = graph.skipped_steps();
    /// assert_eq!(skipped.len(), 1);
    /// assert_eq!((skipped[0].demo, skipped[0].start, skipped[0].end), (4, 1.0, 3.0));
    /// assert_eq!(skipped[0].skipped, 1);
    /// // Cut where the missed step ended: every demonstration goes 0 → 1 → 2.
    /// let graph = graph.restore_step(&skipped[0], at(0.1, 1.0, 2.0));
    /// let edges: Vec<_> = graph.edges.iter().map(|e| (e.from, e.to, e.count)).collect();
    /// assert_eq!(edges, vec![(0, 1, 5), (1, 2, 5)]);
    /// assert!(graph.skipped_steps().is_empty());
    /// assert_eq!(graph.nodes[1].count, 5);
    /// # Ok::<(), manigraph::skills::SkillError>(())
    /// ```
    pub fn skipped_steps(&self) -> Vec<SkippedStep> {
        let most_likely = |from: usize| {
            self.edges
                .iter()
                .find(|e| e.from == from && e.probability > 0.5)
                .map(|e| e.to)
        };
        let first = self
            .start
            .iter()
            .find(|&(_, &p)| p > 0.5)
            .map(|(&skill, _)| skill);
        let mut skipped = Vec::new();
        for (d, (_, segments)) in self.demos.iter().enumerate() {
            for (i, (segment, c)) in segments.iter().enumerate() {
                let before = match i {
                    0 => first,
                    _ => most_likely(segments[i - 1].1),
                };
                if let Some(b) = before.filter(|&b| b != *c && most_likely(b) == Some(*c)) {
                    skipped.push(SkippedStep {
                        demo: d,
                        start: segment.start,
                        end: segment.end,
                        skipped: b,
                    });
                }
            }
        }
        skipped
    }

    /// The graph with every one of its [`Self::skipped_steps`] restored where `split`
    /// finds the missed boundary (the first part of the step's segment, as
    /// [`DemoSegmentation::split_stretch`](super::DemoSegmentation::split_stretch) gives
    /// it; `None` leaves that segment whole): [`Self::restore_step`] for each, once.
    pub fn restore_skipped<E>(
        self,
        mut split: impl FnMut(&SkippedStep) -> Result<Option<Segment>, E>,
    ) -> Result<SkillGraph, E> {
        let steps = self.skipped_steps();
        let (n, frame, mut demos) = (self.nodes.len(), self.frame, self.demos);
        for step in &steps {
            if let Some(first) = split(step)? {
                cut(&mut demos, step, first);
            }
        }
        // The graph's statistics counted once, after every cut.
        Ok(assembled(frame, n, demos))
    }

    /// The graph with `step`'s segment cut in two at the end of `first`, a part of it from
    /// its start with its goal
    /// ([`DemoSegmentation::split_stretch`](super::DemoSegmentation::split_stretch)): the
    /// first part in the skipped skill, the rest in the skill the segment had; the nodes'
    /// goal statistics, the successions and the start distribution counted again. The goals
    /// are not clustered again: the other demonstrations have said which skill the missing
    /// step is. A step that matches no segment of its demonstration, or a `first` that does
    /// not end inside it, leaves the graph as it is.
    pub fn restore_step(self, step: &SkippedStep, first: Segment) -> SkillGraph {
        let (n, frame, mut demos) = (self.nodes.len(), self.frame, self.demos);
        cut(&mut demos, step, first);
        assembled(frame, n, demos)
    }

    /// The graph in Graphviz DOT (petgraph), edges labelled with their probability.
    pub fn to_dot(&self) -> String {
        let mut g = petgraph::graph::DiGraph::<String, String>::new();
        let ids: Vec<_> = self
            .nodes
            .iter()
            .map(|n| {
                let p = n.goal_pose.position;
                g.add_node(format!(
                    "skill {} (n={})\n[{:.3}, {:.3}, {:.3}] m",
                    n.id, n.count, p[0], p[1], p[2]
                ))
            })
            .collect();
        for e in &self.edges {
            g.add_edge(
                ids[e.from],
                ids[e.to],
                format!("{:.2} ({})", e.probability, e.count),
            );
        }
        format!("{}", petgraph::dot::Dot::new(&g))
    }

    /// Samples a traversal: a start skill by the start distribution, then successors by edge
    /// probability until a skill with no successor or `max_steps` skills. Seeded.
    ///
    /// Returns node ids.
    pub fn sample_traversal(&self, seed: u64, max_steps: usize) -> Vec<usize> {
        let mut rng = StdRng::seed_from_u64(seed);
        let pick = |rng: &mut StdRng, options: &[(usize, f64)]| -> Option<usize> {
            let total: f64 = options.iter().map(|o| o.1).sum();
            if total <= 0.0 {
                return None;
            }
            let mut u = rng.random_range(0.0..total);
            for &(id, p) in options {
                if u < p {
                    return Some(id);
                }
                u -= p;
            }
            options.last().map(|o| o.0)
        };
        let starts: Vec<(usize, f64)> = self.start.iter().map(|(k, v)| (*k, *v)).collect();
        let mut path = Vec::new();
        let mut current = pick(&mut rng, &starts);
        while let Some(node) = current {
            path.push(node);
            if path.len() >= max_steps {
                break;
            }
            let next: Vec<(usize, f64)> = self
                .edges
                .iter()
                .filter(|e| e.from == node)
                .map(|e| (e.to, e.probability))
                .collect();
            current = pick(&mut rng, &next);
        }
        path
    }
}
