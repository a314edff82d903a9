//! Skills: corresponding segments across demonstrations, found by spectral clustering of
//! their goal poses (Su et al. 2018, Sec. III-C), and the skill graph built from them.
//!
//! [`DemoSegments`] (segments of each demonstration with their goal pose and wrench) →
//! [`SkillGraphParams::learn`] → [`SkillGraph`] (nodes with goal statistics, edges with
//! transition probabilities, start distribution, the demonstrations' skill sequences) →
//! [`SkillGraph::to_json`] / [`SkillGraph::to_dot`].

mod goal;
mod graph;

use crate::signals::orientation::from_wxyz;
use crate::signals::{Recording, Stream, StreamKind};

pub use goal::{GoalPose, mean_orientation};
pub use graph::{
    AxisStats, Edge, SCHEMA_VERSION, SkillGraph, SkillGraphParams, SkillNode, WrenchStats,
};

/// One segment of a demonstration, with what it ended in.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Start time (s), inclusive.
    pub start: f64,
    /// End time (s), exclusive: the start of the next segment, or the end of the recording.
    pub end: f64,
    /// End-effector pose at the segment's last sample.
    pub goal: GoalPose,
    /// Wrench (Fx Fy Fz N, Mx My Mz N·m) at the segment's last sample, where recorded.
    pub goal_wrench: Option<[f64; 6]>,
    /// Tactile DC pressure at the segment's last sample above the recording's first sample,
    /// one value per pressure stream (fingertip) in its counts; empty where none is recorded.
    pub goal_pressure: Vec<f64>,
}

/// The segments of one demonstration, in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoSegments {
    /// The demonstration's id (recording file name without extension, or folder name).
    pub id: String,
    /// Its segments.
    pub segments: Vec<Segment>,
}

/// Cuts a recording at `changepoints` (indices into `times`, the time base it was segmented
/// on) into segments whose goal is the end-effector pose — and the wrench and tactile
/// pressure, where recorded — at each segment's last sample. `None` when the recording has no 7-channel pose stream.
pub fn demo_segments(
    id: &str,
    recording: &Recording,
    times: &[f64],
    changepoints: &[usize],
) -> Option<DemoSegments> {
    let pose = recording
        .stream(StreamKind::Pose)
        .filter(|s| s.dim() == 7)?;
    let wrench = recording
        .stream(StreamKind::Wrench)
        .filter(|s| s.dim() == 6);
    let pressures: Vec<&Stream> = recording
        .streams
        .iter()
        .filter(|s| s.kind == StreamKind::Pressure && s.dim() == 1 && !s.times.is_empty())
        .collect();
    let at = |stream: &Stream, t: f64| {
        let k = stream.times.partition_point(|&s| s <= t).saturating_sub(1);
        stream.row(k).to_vec()
    };
    let n = times.len();
    if n == 0 {
        return None;
    }
    let period = if n > 1 {
        times[n - 1] - times[n - 2]
    } else {
        0.0
    };
    let mut bounds: Vec<usize> = vec![0];
    bounds.extend(changepoints.iter().copied().filter(|&c| c > 0 && c < n));
    bounds.push(n);
    let segments = bounds
        .windows(2)
        .map(|w| {
            let last = times[w[1] - 1];
            let p = at(pose, last);
            Segment {
                start: times[w[0]],
                end: if w[1] < n { times[w[1]] } else { last + period },
                goal: GoalPose {
                    position: [p[0], p[1], p[2]],
                    orientation: from_wxyz([p[3], p[4], p[5], p[6]]),
                },
                goal_wrench: wrench.map(|s| {
                    let r = at(s, last);
                    [r[0], r[1], r[2], r[3], r[4], r[5]]
                }),
                goal_pressure: pressures
                    .iter()
                    .map(|s| at(s, last)[0] - s.values[0])
                    .collect(),
            }
        })
        .collect();
    Some(DemoSegments {
        id: id.to_owned(),
        segments,
    })
}

/// What can go wrong learning skills.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SkillError {
    /// No segments in any demonstration.
    #[error("no demonstrations with segments to learn skills from")]
    Empty,
    /// A demonstration has no segment.
    #[error("demonstration {0:?} has no segment")]
    EmptyDemo(String),
    /// Clustering failed.
    #[error("clustering the goal poses: {0}")]
    Cluster(#[from] crate::cluster::ClusterError),
}
