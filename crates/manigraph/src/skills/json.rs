//! `skill_graph.json` (docs/skill_graph.md): the skill graph written and read back.

use super::graph::{AxisStats, Edge, SCHEMA_VERSION, SkillGraph, SkillNode, WrenchStats};
use super::{GoalFrame, GoalPose, Segment};
use nalgebra::{Quaternion, UnitQuaternion};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

#[derive(Serialize, Deserialize)]
struct PoseJson {
    position: [f64; 3],
    orientation: [f64; 4],
}

#[derive(Serialize, Deserialize)]
struct NodeJson {
    id: usize,
    goal_pose: PoseJson,
    position_spread_m: f64,
    orientation_spread_rad: f64,
    goal_wrench: Option<WrenchStats>,
    goal_pressure: Option<AxisStats>,
    goal_aperture_m: Option<f64>,
    duration_s: f64,
    count: usize,
}

#[derive(Serialize, Deserialize)]
struct SegmentJson {
    start: f64,
    end: f64,
    skill: usize,
    goal_pose: PoseJson,
    goal_wrench: Option<[f64; 6]>,
    goal_pressure: Vec<f64>,
    goal_aperture_m: Option<f64>,
}

#[derive(Serialize, Deserialize)]
struct DemoJson {
    id: String,
    segments: Vec<SegmentJson>,
}

#[derive(Serialize, Deserialize)]
struct GraphJson {
    schema_version: u32,
    goal_frame: GoalFrame,
    nodes: Vec<NodeJson>,
    edges: Vec<Edge>,
    start: BTreeMap<String, f64>,
    demos: Vec<DemoJson>,
}

/// Only the version, read first so that another layout is named as such.
#[derive(Deserialize)]
struct VersionJson {
    schema_version: u32,
}

/// Why a `skill_graph.json` cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum SkillGraphReadError {
    /// Not JSON of this layout (with line and column).
    #[error("{0}")]
    Json(#[from] serde_json::Error),
    /// Another layout version.
    #[error(
        "schema_version {0}: this build reads version {SCHEMA_VERSION}{hint}",
        hint = if *.0 == 1 { " (version 1 has no goals per segment; learn the graph again with `manigraph learn`)" } else { "" }
    )]
    Version(u32),
    /// A field holds a value the graph cannot have.
    #[error("{field}: {problem}")]
    Field {
        /// Where, e.g. `nodes[2].goal_pose.orientation`.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
}

fn bad(field: impl Into<String>, problem: impl Into<String>) -> SkillGraphReadError {
    SkillGraphReadError::Field {
        field: field.into(),
        problem: problem.into(),
    }
}

fn pose_json(pose: &GoalPose) -> PoseJson {
    PoseJson {
        position: pose.position,
        orientation: pose.wxyz(),
    }
}

/// Every value finite, or the field named.
fn finite(field: &str, values: &[f64]) -> Result<(), SkillGraphReadError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(bad(field, format!("{v} is not a finite number"))),
        None => Ok(()),
    }
}

/// A pose from its JSON: finite, and a unit quaternion (within 1e-6; renormalised).
fn pose_from(field: &str, pose: &PoseJson) -> Result<GoalPose, SkillGraphReadError> {
    finite(&format!("{field}.position"), &pose.position)?;
    let [w, x, y, z] = pose.orientation;
    let field = format!("{field}.orientation");
    finite(&field, &pose.orientation)?;
    let q = Quaternion::new(w, x, y, z);
    let norm = q.norm();
    if (norm - 1.0).abs() > 1e-6 {
        return Err(bad(
            field,
            format!("[w, x, y, z] must be a unit quaternion, its norm is {norm}"),
        ));
    }
    // A stored unit quaternion is taken as it is, so that a graph reads back bit for bit.
    let orientation = if (norm - 1.0).abs() < 1e-12 {
        UnitQuaternion::new_unchecked(q)
    } else {
        UnitQuaternion::from_quaternion(q)
    };
    Ok(GoalPose {
        position: pose.position,
        orientation,
    })
}

/// `value` lies in `[0, 1]`.
fn share(field: &str, value: f64) -> Result<(), SkillGraphReadError> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(bad(
            field,
            format!("{value} is not a probability in [0, 1]"),
        ))
    }
}

fn node_from(i: usize, n: NodeJson) -> Result<SkillNode, SkillGraphReadError> {
    let at = format!("nodes[{i}]");
    if n.id != i {
        return Err(bad(
            format!("{at}.id"),
            format!("{} where {i} was expected: ids are 0..n in order", n.id),
        ));
    }
    let goal_pose = pose_from(&format!("{at}.goal_pose"), &n.goal_pose)?;
    for (name, v) in [
        ("position_spread_m", n.position_spread_m),
        ("orientation_spread_rad", n.orientation_spread_rad),
        ("duration_s", n.duration_s),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(bad(format!("{at}.{name}"), format!("{v} is not ≥ 0")));
        }
    }
    if let Some(w) = &n.goal_wrench {
        finite(&format!("{at}.goal_wrench.mean"), &w.mean)?;
        finite(&format!("{at}.goal_wrench.std"), &w.std)?;
    }
    if let Some(p) = &n.goal_pressure {
        finite(&format!("{at}.goal_pressure.mean"), &p.mean)?;
        finite(&format!("{at}.goal_pressure.std"), &p.std)?;
        if p.mean.len() != p.std.len() {
            return Err(bad(
                format!("{at}.goal_pressure"),
                format!(
                    "{} means and {} standard deviations",
                    p.mean.len(),
                    p.std.len()
                ),
            ));
        }
    }
    if let Some(a) = n.goal_aperture_m {
        finite(&format!("{at}.goal_aperture_m"), &[a])?;
    }
    Ok(SkillNode {
        id: n.id,
        goal_pose,
        position_spread: n.position_spread_m,
        orientation_spread: n.orientation_spread_rad,
        goal_wrench: n.goal_wrench,
        goal_pressure: n.goal_pressure,
        goal_aperture: n.goal_aperture_m,
        duration: n.duration_s,
        count: n.count,
    })
}

fn segment_from(
    at: &str,
    s: SegmentJson,
    skills: usize,
) -> Result<(Segment, usize), SkillGraphReadError> {
    if s.skill >= skills {
        return Err(bad(
            format!("{at}.skill"),
            format!("{} but the graph has {skills} skills", s.skill),
        ));
    }
    if !(s.start.is_finite() && s.end.is_finite() && s.start < s.end) {
        return Err(bad(
            at,
            format!(
                "start {} and end {} must be finite times with start < end",
                s.start, s.end
            ),
        ));
    }
    let goal = pose_from(&format!("{at}.goal_pose"), &s.goal_pose)?;
    if let Some(w) = &s.goal_wrench {
        finite(&format!("{at}.goal_wrench"), w)?;
    }
    finite(&format!("{at}.goal_pressure"), &s.goal_pressure)?;
    if let Some(a) = s.goal_aperture_m {
        finite(&format!("{at}.goal_aperture_m"), &[a])?;
    }
    Ok((
        Segment {
            start: s.start,
            end: s.end,
            goal,
            goal_wrench: s.goal_wrench,
            goal_pressure: s.goal_pressure,
            goal_aperture: s.goal_aperture_m,
        },
        s.skill,
    ))
}

impl SkillGraph {
    /// The graph as `skill_graph.json` (docs/skill_graph.md).
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        let doc = GraphJson {
            schema_version: SCHEMA_VERSION,
            goal_frame: self.frame,
            nodes: self
                .nodes
                .iter()
                .map(|n| NodeJson {
                    id: n.id,
                    goal_pose: pose_json(&n.goal_pose),
                    position_spread_m: n.position_spread,
                    orientation_spread_rad: n.orientation_spread,
                    goal_wrench: n.goal_wrench.clone(),
                    goal_pressure: n.goal_pressure.clone(),
                    goal_aperture_m: n.goal_aperture,
                    duration_s: n.duration,
                    count: n.count,
                })
                .collect(),
            edges: self.edges.clone(),
            start: self
                .start
                .iter()
                .map(|(k, v)| (k.to_string(), *v))
                .collect(),
            demos: self
                .demos
                .iter()
                .map(|(id, segs)| DemoJson {
                    id: id.clone(),
                    segments: segs
                        .iter()
                        .map(|(s, skill)| SegmentJson {
                            start: s.start,
                            end: s.end,
                            skill: *skill,
                            goal_pose: pose_json(&s.goal),
                            goal_wrench: s.goal_wrench,
                            goal_pressure: s.goal_pressure.clone(),
                            goal_aperture_m: s.goal_aperture,
                        })
                        .collect(),
                })
                .collect(),
        };
        serde_json::to_string_pretty(&doc)
    }

    /// Reads a graph written by [`SkillGraph::to_json`], checking what the replay relies
    /// on: ids `0..n` in order, edges, starts and segments naming existing skills, finite
    /// numbers, unit quaternions, probabilities in `[0, 1]`. An error names the field.
    ///
    /// ```
    /// use manigraph::skills::SkillGraph;
    /// let text = r#"{"schema_version": 2, "goal_frame": "world", "edges": [], "demos": [],
    ///   "start": {"0": 1.0},
    ///   "nodes": [{"id": 0, "goal_pose": {"position": [0.1, 0.0, 0.2],
    ///     "orientation": [1.0, 0.0, 0.0, 0.0]}, "position_spread_m": 0.001,
    ///     "orientation_spread_rad": 0.01, "goal_wrench": null, "goal_pressure": null,
    ///     "goal_aperture_m": 0.06, "duration_s": 1.5, "count": 3}]}"#;
    /// let graph = SkillGraph::from_json(text).unwrap();
    /// assert_eq!(graph.nodes[0].goal_aperture, Some(0.06));
    /// let wrong = text.replace("\"0\": 1.0", "\"4\": 1.0");
    /// let error = SkillGraph::from_json(&wrong).unwrap_err().to_string();
    /// assert!(error.starts_with("start.4:"), "{error}");
    /// ```
    pub fn from_json(text: &str) -> Result<SkillGraph, SkillGraphReadError> {
        let version: VersionJson = serde_json::from_str(text)?;
        if version.schema_version != SCHEMA_VERSION {
            return Err(SkillGraphReadError::Version(version.schema_version));
        }
        let doc: GraphJson = serde_json::from_str(text)?;
        let nodes = doc
            .nodes
            .into_iter()
            .enumerate()
            .map(|(i, n)| node_from(i, n))
            .collect::<Result<Vec<_>, _>>()?;
        let n = nodes.len();
        if n == 0 {
            return Err(bad("nodes", "a skill graph has at least one skill"));
        }
        for (i, e) in doc.edges.iter().enumerate() {
            for (name, id) in [("from", e.from), ("to", e.to)] {
                if id >= n {
                    return Err(bad(
                        format!("edges[{i}].{name}"),
                        format!("{id} but the graph has {n} skills"),
                    ));
                }
            }
            share(&format!("edges[{i}].probability"), e.probability)?;
        }
        let mut start = BTreeMap::new();
        for (key, &p) in &doc.start {
            let field = format!("start.{key}");
            let id: usize = key.parse().map_err(|_| bad(&field, "keys are skill ids"))?;
            if id >= n {
                return Err(bad(
                    field,
                    format!("skill {id} but the graph has {n} skills"),
                ));
            }
            share(&field, p)?;
            start.insert(id, p);
        }
        if !start.values().any(|&p| p > 0.0) {
            return Err(bad("start", "no skill has a start probability above 0"));
        }
        let demos = doc
            .demos
            .into_iter()
            .enumerate()
            .map(|(d, demo)| {
                let segments = demo
                    .segments
                    .into_iter()
                    .enumerate()
                    .map(|(k, s)| segment_from(&format!("demos[{d}].segments[{k}]"), s, n))
                    .collect::<Result<Vec<_>, _>>()?;
                Ok((demo.id, segments))
            })
            .collect::<Result<Vec<_>, SkillGraphReadError>>()?;
        Ok(SkillGraph {
            frame: doc.goal_frame,
            nodes,
            edges: doc.edges,
            start,
            demos,
        })
    }
}
