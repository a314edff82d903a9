//! Skills: corresponding segments across demonstrations, found by spectral clustering of
//! their goal poses (Su et al. 2018, Sec. III-C), and the skill graph built from them.
//!
//! [`DemoSegments`] (segments of each demonstration with their goal pose and wrench) →
//! [`SkillGraphParams::learn`] → [`SkillGraph`] (nodes with goal statistics, edges with
//! transition probabilities, start distribution, the demonstrations' skill sequences) →
//! [`SkillGraph::to_json`] / [`SkillGraph::to_dot`], read back by [`SkillGraph::from_json`].

mod goal;
mod graph;
mod json;

use crate::segment::defaults::SegmentSettings;
use crate::segment::{
    BocpdParams, RestSettings, best_split, drop_short_segments, earliest_onsets, map_segmentation,
    motion_onsets,
};
use crate::signals::align::Alignment;
use crate::signals::orientation::from_wxyz;
use crate::signals::{Recording, Series, Stream, StreamKind};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

pub use goal::{GoalPose, mean_orientation};
pub use graph::{
    AxisStats, CONTACT_FORCE, Edge, REPEAT_SHARE, SCHEMA_VERSION, SPLIT_SEPARATION, SkillGraph,
    SkillGraphParams, SkillNode, SkippedStep, TAIL_ALIGNMENT, TAIL_SHARE, WIDTH_NEIGHBOUR_SHARE,
    WrenchStats,
};
pub use json::SkillGraphReadError;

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
    /// The hand's aperture (m) at the segment's last sample, where a stream has a channel
    /// named `aperture` (the simulator's `hand/joints`).
    pub goal_aperture: Option<f64>,
}

impl Segment {
    /// Takes in the segment `next` that follows: the start stays, the end and the goal are
    /// `next`'s.
    pub(crate) fn extend_to(&mut self, next: &Segment) {
        self.end = next.end;
        self.goal = next.goal;
        self.goal_wrench = next.goal_wrench;
        self.goal_pressure.clone_from(&next.goal_pressure);
        self.goal_aperture = next.goal_aperture;
    }
}

/// The frame goal poses are expressed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalFrame {
    /// The world (robot base) frame.
    World,
    /// The frame of the object's pose at the start of the demonstration (motion capture,
    /// averaged over its first samples): the task's own frame, so that a demonstration
    /// with the object placed or turned differently has the same goals.
    ObjectStart,
}

/// The segments of one demonstration, in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoSegments {
    /// The demonstration's id (recording file name without extension, or folder name).
    pub id: String,
    /// Its segments.
    pub segments: Vec<Segment>,
    /// The frame of their goal poses.
    pub frame: GoalFrame,
}

/// Object-pose samples averaged for the task frame.
const OBJECT_START_SAMPLES: usize = 20;

/// The object's pose at the start of a recording: the mean position and the rotation mean
/// of the first [`OBJECT_START_SAMPLES`] samples of its 7-channel object pose stream.
fn object_start(recording: &Recording) -> Option<Isometry3<f64>> {
    let stream = recording
        .stream(StreamKind::ObjectPose)
        .filter(|s| s.dim() == 7 && !s.times.is_empty())?;
    let n = stream.times.len().min(OBJECT_START_SAMPLES);
    let mut position = Vector3::zeros();
    let mut rotations = Vec::with_capacity(n);
    for i in 0..n {
        let r = stream.row(i);
        position += Vector3::new(r[0], r[1], r[2]) / n as f64;
        rotations.push(from_wxyz([r[3], r[4], r[5], r[6]]));
    }
    let rotation = mean_orientation(&rotations)?;
    Some(Isometry3::from_parts(
        Translation3::from(position),
        rotation,
    ))
}

/// Cuts a recording at `changepoints` (indices into `times`, the time base it was segmented
/// on) into segments whose goal is the end-effector pose — and the wrench and tactile
/// pressure, where recorded — at each segment's last sample. The pose is in the frame of the
/// object's starting pose when the recording has an object pose stream
/// ([`GoalFrame::ObjectStart`]), in the world frame otherwise. `None` when the recording has no 7-channel pose stream.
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
    let aperture = recording.streams.iter().find_map(|s| {
        let j = s.channels.iter().position(|c| c == "aperture")?;
        (!s.times.is_empty()).then_some((s, j))
    });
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
    let task_frame = object_start(recording);
    let to_task = |position: Vector3<f64>, orientation: UnitQuaternion<f64>| match task_frame {
        Some(frame) => {
            let inverse = frame.inverse();
            (
                inverse * Point3::from(position),
                inverse.rotation * orientation,
            )
        }
        None => (Point3::from(position), orientation),
    };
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
            let (position, orientation) = to_task(
                Vector3::new(p[0], p[1], p[2]),
                from_wxyz([p[3], p[4], p[5], p[6]]),
            );
            Segment {
                start: times[w[0]],
                end: if w[1] < n { times[w[1]] } else { last + period },
                goal: GoalPose {
                    position: [position.x, position.y, position.z],
                    orientation,
                },
                goal_wrench: wrench.map(|s| {
                    let r = at(s, last);
                    [r[0], r[1], r[2], r[3], r[4], r[5]]
                }),
                goal_pressure: pressures
                    .iter()
                    .map(|s| at(s, last)[0] - s.values[0])
                    .collect(),
                goal_aperture: aperture.map(|(s, j)| at(s, last)[j]),
            }
        })
        .collect();
    Some(DemoSegments {
        id: id.to_owned(),
        segments,
        frame: if task_frame.is_some() {
            GoalFrame::ObjectStart
        } else {
            GoalFrame::World
        },
    })
}

/// How a demonstration is segmented for skill learning.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoSegmentation {
    /// Settings of the detector (default [`SegmentSettings::recording_default`]).
    pub settings: SegmentSettings,
    /// Segments shorter than this (s) are merged into the next ([`drop_short_segments`];
    /// default 0.2 s, a fifth of a second: contact bursts and release jolts last less).
    pub min_segment: f64,
    /// Each changepoint moves back to the earliest one that a force or touch stream's own
    /// detector places at most this long (s) before it ([`earliest_onsets`] over the
    /// wrench, each electrode array and each pressure; not the poses, whose slowing down at
    /// the end of a motion is that motion's, nor the vibration, whose band powers alone
    /// change all the time). Default 0: changepoints stay where the joint detector put
    /// them. At 0.3 s the simulated grasp's *close* ends where the wrist force starts to
    /// build up for the lift, not 0.2–0.3 s later with the cylinder's weight carried, and
    /// the skills match the teacher's steps better; the monitor built on them did worse on
    /// the unscrew (docs/skill_graph.md).
    pub onset_window: f64,
    /// Each changepoint next to a rest of the arm, the hand and the wrist force (the
    /// tool and object poses, the wrench and the hand's joints all still) moves to where
    /// the motion after the rest begins ([`motion_onsets`]), so that a pause belongs to
    /// the step before it. `None` leaves changepoints where the detector (and the onsets)
    /// put them. Default [`RestSettings::default`].
    pub rests: Option<RestSettings>,
}

/// Columns of an aligned recording (`sources`: each column's stream index) that stand
/// still in a rest ([`DemoSegmentation::rests`]): the tool and object poses, the wrench
/// and any stream with an `aperture` channel (the hand's joints). Not the tactile
/// streams, whose vibration band powers change all the time.
pub fn rest_columns(recording: &Recording, sources: &[usize]) -> Vec<usize> {
    sources
        .iter()
        .enumerate()
        .filter(|&(_, &stream)| {
            recording.streams.get(stream).is_some_and(|s| {
                matches!(
                    s.kind,
                    StreamKind::Pose | StreamKind::ObjectPose | StreamKind::Wrench
                ) || s.channels.iter().any(|c| c == "aperture")
            })
        })
        .map(|(column, _)| column)
        .collect()
}

/// Column groups of an aligned recording (`sources`: each column's stream index) whose
/// own onsets [`DemoSegmentation::onset_window`] looks for: one per wrench, electrode or
/// pressure stream.
fn contact_groups(recording: &Recording, sources: &[usize]) -> Vec<Vec<usize>> {
    let mut groups: Vec<(usize, Vec<usize>)> = Vec::new();
    for (column, &stream) in sources.iter().enumerate() {
        let contact = recording.streams.get(stream).is_some_and(|s| {
            matches!(
                s.kind,
                StreamKind::Wrench | StreamKind::Electrodes | StreamKind::Pressure
            )
        });
        if !contact {
            continue;
        }
        match groups.iter_mut().find(|(s, _)| *s == stream) {
            Some((_, columns)) => columns.push(column),
            None => groups.push((stream, vec![column])),
        }
    }
    groups.into_iter().map(|(_, columns)| columns).collect()
}

impl Default for DemoSegmentation {
    fn default() -> Self {
        Self {
            settings: SegmentSettings::recording_default(),
            min_segment: 0.2,
            onset_window: 0.0,
            rests: Some(RestSettings::default()),
        }
    }
}

impl DemoSegmentation {
    /// Segments one demonstration: its streams on the time base of the first
    /// non-vibration stream ([`Alignment`] at the default settings, no resampling),
    /// z-scored, MAP changepoints (moved back to the onset a force or touch stream saw, if
    /// [`Self::onset_window`] is set, then to where the motion after a rest begins, if
    /// [`Self::rests`] is set), short segments merged, goals taken ([`demo_segments`]).
    pub fn segment(&self, id: &str, recording: &Recording) -> Result<DemoSegments, SkillError> {
        let (series, sources, params) = self.prepared(id, recording)?;
        let changepoints = map_segmentation(&params, &series.values, series.dim())
            .map_err(|e| SkillError::Recording(id.to_owned(), e.to_string()))?;
        let times = series.times.as_deref().unwrap_or_default();
        let changepoints = if self.onset_window > 0.0 {
            let groups = contact_groups(recording, &sources);
            earliest_onsets(
                &self.settings,
                &series,
                &groups,
                &changepoints,
                self.onset_window,
            )
            .map_err(|e| SkillError::Recording(id.to_owned(), e.to_string()))?
        } else {
            changepoints
        };
        let changepoints = match &self.rests {
            Some(rests) => motion_onsets(
                &series,
                &rest_columns(recording, &sources),
                &changepoints,
                rests,
            )
            .map_err(|e| SkillError::Recording(id.to_owned(), e.to_string()))?,
            None => changepoints,
        };
        let changepoints = drop_short_segments(&changepoints, times, self.min_segment);
        demo_segments(id, recording, times, &changepoints).ok_or_else(|| no_pose_stream(id))
    }

    /// The recording aligned on the time base of its first non-vibration stream, z-scored,
    /// each column's stream, and the detector's settings for it.
    fn prepared(
        &self,
        id: &str,
        recording: &Recording,
    ) -> Result<(Series, Vec<usize>, BocpdParams), SkillError> {
        if !(self.min_segment.is_finite() && self.min_segment >= 0.0) {
            return Err(SkillError::Recording(
                id.to_owned(),
                format!("min_segment must be ≥ 0 s, got {}", self.min_segment),
            ));
        }
        if !(self.onset_window.is_finite() && self.onset_window >= 0.0) {
            return Err(SkillError::Recording(
                id.to_owned(),
                format!("onset_window must be ≥ 0 s, got {}", self.onset_window),
            ));
        }
        let (series, sources) = Alignment {
            rate: None,
            ..Alignment::default()
        }
        .align_by_stream(recording)
        .ok_or_else(|| {
            SkillError::Recording(id.to_owned(), "the streams share no time span".into())
        })?;
        let series = series.standardized();
        let params = self
            .settings
            .params_for(&series)
            .map_err(|e| SkillError::Recording(id.to_owned(), e.to_string()))?;
        Ok((series, sources, params))
    }

    /// The first part of the stretch `start..end` (seconds on the recording's clock,
    /// half-open) split where two segments explain its samples best ([`best_split`], under
    /// the detector's own segment models and prior, neither part shorter than
    /// [`Self::min_segment`]), with its goal: the boundary the detector missed where a
    /// demonstration went without a step the others take ([`SkillGraph::skipped_steps`],
    /// [`SkillGraph::restore_step`]). Next to a rest the split moves to the motion onset
    /// as [`Self::segment`]'s changepoints do ([`Self::rests`]). `None` when the stretch is
    /// too short for two parts (or empty), or when one segment explains it better.
    pub fn split_stretch(
        &self,
        id: &str,
        recording: &Recording,
        start: f64,
        end: f64,
    ) -> Result<Option<Segment>, SkillError> {
        let (series, sources, params) = self.prepared(id, recording)?;
        let times = series.times.as_deref().unwrap_or_default();
        let d = series.dim();
        let period = match times {
            [.., a, b] => b - a,
            _ => 0.0,
        };
        let shortest = if period > 0.0 {
            (self.min_segment / period).ceil() as usize
        } else {
            1
        };
        let from = times.partition_point(|&t| t < start);
        let to = times.partition_point(|&t| t < end);
        if to <= from {
            return Ok(None);
        }
        let split = best_split(&params, &series.values[from * d..to * d], d, shortest)
            .map_err(|e| SkillError::Recording(id.to_owned(), e.to_string()))?;
        let Some(c) = split else { return Ok(None) };
        // Next to a rest, the split moves to where the motion after it begins, as
        // `segment`'s changepoints do — if it stays a minimum segment inside the stretch.
        let mut cut_at = from + c;
        if let Some(rests) = &self.rests {
            let moved = motion_onsets(
                &series,
                &rest_columns(recording, &sources),
                &[cut_at],
                rests,
            )
            .map_err(|e| SkillError::Recording(id.to_owned(), e.to_string()))?;
            if let Some(&m) = moved
                .first()
                .filter(|&&m| m >= from + shortest && m + shortest <= to)
            {
                cut_at = m;
            }
        }
        let cut =
            demo_segments(id, recording, times, &[cut_at]).ok_or_else(|| no_pose_stream(id))?;
        Ok(cut.segments.into_iter().next().map(|first| Segment {
            start: times[from],
            ..first
        }))
    }
}

/// The error for a recording without the end-effector pose that goals are taken from.
fn no_pose_stream(id: &str) -> SkillError {
    SkillError::Recording(
        id.to_owned(),
        "no end-effector pose stream (x y z qw qx qy qz); goal poses need it".into(),
    )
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
    /// A demonstration's recording cannot be segmented.
    #[error("demonstration {0:?}: {1}")]
    Recording(String, String),
    /// Demonstrations whose goals are in different frames.
    #[error(
        "demonstration {0:?} has its goals in another frame than the first (some recordings have an object pose stream and some do not)"
    )]
    MixedFrames(String),
    /// Clustering failed.
    #[error("clustering the goal poses: {0}")]
    Cluster(#[from] crate::cluster::ClusterError),
    /// A setting is out of range.
    #[error("invalid setting: {0}")]
    Setting(String),
}
