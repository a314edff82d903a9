//! Skill graphs from segments with known correspondence.

use manigraph::skills::{DemoSegments, GoalFrame, GoalPose, Segment, SkillGraph, SkillGraphParams};
use nalgebra::{UnitQuaternion, Vector3};
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, Normal};

/// Goal of skill `k` of a three-skill task, with millimetre noise: reach above (no contact),
/// press down (10 N), lift with a quarter turn.
fn goal(k: usize, rng: &mut StdRng) -> (GoalPose, [f64; 6]) {
    let mm = Normal::new(0.0, 0.001).expect("valid");
    let centres = [[0.4, 0.0, 0.3], [0.4, 0.0, 0.2], [0.4, 0.1, 0.35]];
    let angle = [0.0, 0.0, std::f64::consts::FRAC_PI_2][k] + mm.sample(rng);
    let force = [0.0, 10.0, 0.0][k] + 10.0 * mm.sample(rng);
    let c = centres[k];
    (
        GoalPose {
            position: [
                c[0] + mm.sample(rng),
                c[1] + mm.sample(rng),
                c[2] + mm.sample(rng),
            ],
            orientation: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle),
        },
        [0.0, 0.0, force, 0.0, 0.0, 0.0],
    )
}

fn demos(n: usize, seed: u64) -> Vec<DemoSegments> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n)
        .map(|d| {
            let mut segments = Vec::new();
            let mut t = 0.0;
            for k in 0..3 {
                // Demonstration 0 over-segments skill 1 into two pieces ending at its goal.
                let pieces = if d == 0 && k == 1 { 2 } else { 1 };
                for _ in 0..pieces {
                    let (goal, wrench) = goal(k, &mut rng);
                    segments.push(Segment {
                        start: t,
                        end: t + 1.0,
                        goal,
                        goal_wrench: Some(wrench),
                        goal_pressure: Vec::new(),
                        goal_aperture: None,
                    });
                    t += 1.0;
                }
            }
            DemoSegments {
                id: format!("demo{d}"),
                segments,
                frame: GoalFrame::World,
            }
        })
        .collect()
}

#[test]
fn three_skills_become_a_chain_with_merged_over_segmentation() {
    let graph = SkillGraphParams::default()
        .learn(&demos(8, 1))
        .expect("learns");
    assert_eq!(graph.nodes.len(), 3);
    // Ordered by time: skill 0 first.
    assert_eq!(graph.start.get(&0), Some(&1.0));
    let edges: Vec<(usize, usize, usize)> = graph
        .edges
        .iter()
        .map(|e| (e.from, e.to, e.count))
        .collect();
    assert_eq!(edges, vec![(0, 1, 8), (1, 2, 8)]);
    assert!(graph.edges.iter().all(|e| e.probability == 1.0));
    // The over-segmented skill was merged: start of the first piece, end of the last.
    let (id, first) = &graph.demos[0];
    assert_eq!(id, "demo0");
    assert_eq!(first.len(), 3);
    assert_eq!((first[1].0.start, first[1].0.end), (1.0, 3.0));
    // Goal statistics: mean position within a few mm, the quarter turn recovered.
    let last = &graph.nodes[2];
    assert!((last.goal_pose.position[1] - 0.1).abs() < 0.002);
    let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
    assert!(last.goal_pose.orientation.angle_to(&turn) < 0.01);
    let press = graph.nodes[1].goal_wrench.as_ref().expect("wrench");
    assert!((press.mean[2] - 10.0).abs() < 0.05);
    assert_eq!(graph.nodes.iter().map(|n| n.count).sum::<usize>(), 24);
}

#[test]
fn model_files_carry_the_schema() {
    let graph = SkillGraphParams::default()
        .learn(&demos(5, 2))
        .expect("learns");
    let json: serde_json::Value =
        serde_json::from_str(&graph.to_json().expect("json")).expect("valid JSON");
    assert_eq!(json["schema_version"], 2);
    let node = &json["nodes"][0];
    assert_eq!(
        node["goal_pose"]["position"].as_array().expect("xyz").len(),
        3
    );
    assert_eq!(
        node["goal_pose"]["orientation"]
            .as_array()
            .expect("wxyz")
            .len(),
        4
    );
    assert!(json["edges"][0]["probability"].is_number());
    assert_eq!(json["start"]["0"], 1.0);
    let segment = &json["demos"][0]["segments"][0];
    assert!(
        segment["start"].is_number() && segment["end"].is_number() && segment["skill"].is_number()
    );
    assert_eq!(
        segment["goal_pose"]["orientation"].as_array().map(Vec::len),
        Some(4)
    );
    assert_eq!(segment["goal_wrench"].as_array().map(Vec::len), Some(6));
    let dot = graph.to_dot();
    assert!(dot.starts_with("digraph") && dot.contains("skill 2"));
}

#[test]
fn a_written_graph_reads_back_as_it_was() {
    let graph = SkillGraphParams::default()
        .learn(&demos(5, 7))
        .expect("learns");
    let text = graph.to_json().expect("json");
    let read = SkillGraph::from_json(&text).expect("reads");
    assert_eq!(read.nodes.len(), graph.nodes.len());
    assert_eq!(read.edges, graph.edges);
    assert_eq!(read.start, graph.start);
    for (a, b) in read.nodes.iter().zip(&graph.nodes) {
        assert_eq!(a.goal_pose.position, b.goal_pose.position);
        assert!(a.goal_pose.orientation.angle_to(&b.goal_pose.orientation) < 1e-12);
        assert_eq!(a.goal_wrench, b.goal_wrench);
        assert_eq!((a.duration, a.count), (b.duration, b.count));
    }
    for ((ida, sa), (idb, sb)) in read.demos.iter().zip(&graph.demos) {
        assert_eq!(ida, idb);
        assert_eq!(sa.len(), sb.len());
        for ((a, ka), (b, kb)) in sa.iter().zip(sb) {
            assert_eq!((a.start, a.end, ka), (b.start, b.end, kb));
            assert_eq!(a.goal.position, b.goal.position);
            assert_eq!(a.goal_wrench, b.goal_wrench);
        }
    }
    // Written again, the text is the same.
    assert_eq!(read.to_json().expect("json"), text);
    // The same traversals are drawn from it.
    assert_eq!(read.sample_traversal(3, 10), graph.sample_traversal(3, 10));
}

#[test]
fn a_broken_graph_file_names_its_field() {
    let graph = SkillGraphParams::default()
        .learn(&demos(5, 7))
        .expect("learns");
    let json: serde_json::Value =
        serde_json::from_str(&graph.to_json().expect("json")).expect("valid JSON");
    let broken = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut doc = json.clone();
        edit(&mut doc);
        SkillGraph::from_json(&doc.to_string())
            .expect_err("refused")
            .to_string()
    };
    let e = broken(&|d| d["schema_version"] = 1.into());
    assert!(
        e.contains("schema_version 1") && e.contains("manigraph learn"),
        "{e}"
    );
    let e = broken(&|d| d["edges"][0]["to"] = 9.into());
    assert!(e.starts_with("edges[0].to: 9"), "{e}");
    let e = broken(&|d| {
        d["nodes"][1]["goal_pose"]["orientation"] = serde_json::json!([0.5, 0.0, 0.0, 0.0])
    });
    assert!(
        e.starts_with("nodes[1].goal_pose.orientation") && e.contains("unit quaternion"),
        "{e}"
    );
    let e = broken(&|d| d["nodes"][0]["id"] = 1.into());
    assert!(e.starts_with("nodes[0].id"), "{e}");
    let e = broken(&|d| d["demos"][2]["segments"][0]["skill"] = 7.into());
    assert!(e.starts_with("demos[2].segments[0].skill"), "{e}");
    let e = broken(&|d| d["edges"][0]["probability"] = 1.5.into());
    assert!(e.starts_with("edges[0].probability"), "{e}");
    let e = broken(&|d| {
        d["nodes"][0]
            .as_object_mut()
            .expect("object")
            .remove("duration_s");
    });
    assert!(e.contains("duration_s") && e.contains("line"), "{e}");
}

#[test]
fn traversals_follow_edges_and_repeat_for_a_seed() {
    let graph = SkillGraphParams::default()
        .learn(&demos(6, 3))
        .expect("learns");
    let path = graph.sample_traversal(11, 10);
    assert_eq!(path, vec![0, 1, 2]);
    assert_eq!(graph.sample_traversal(11, 10), path);
}

#[test]
fn one_demonstration_and_empty_input() {
    let one = SkillGraphParams::default()
        .learn(&demos(1, 4))
        .expect("one demonstration learns");
    assert!(!one.nodes.is_empty());
    assert!(SkillGraphParams::default().learn(&[]).is_err());
    let empty = DemoSegments {
        id: "x".into(),
        segments: vec![],
        frame: GoalFrame::World,
    };
    assert!(SkillGraphParams::default().learn(&[empty]).is_err());
}

/// A segment after the third skill, ending 0.15 m beyond its goal (a changepoint in the
/// middle of a motion).
fn stray() -> Segment {
    Segment {
        start: 3.0,
        end: 3.5,
        goal: GoalPose {
            position: [0.4, 0.12, 0.45],
            orientation: UnitQuaternion::from_axis_angle(
                &Vector3::z_axis(),
                std::f64::consts::FRAC_PI_2,
            ),
        },
        goal_wrench: Some([0.0; 6]),
        goal_pressure: Vec::new(),
        goal_aperture: None,
    }
}

/// A stray segment in one demonstration, ending far from every skill's goal (a changepoint
/// in the middle of a motion), is no skill of its own: it joins the nearest skill.
#[test]
fn a_goal_seen_in_one_demonstration_only_joins_the_nearest_skill() {
    let mut demos = demos(8, 5);
    demos[3].segments.push(stray());
    let graph = SkillGraphParams::default().learn(&demos).expect("learns");
    assert_eq!(graph.nodes.len(), 3);
    // Nearest is the third skill's goal (the quarter turn at 0.35 m): merged into it.
    let (_, segments) = &graph.demos[3];
    assert_eq!(segments.len(), 3);
    assert_eq!(segments[2].0.end, 3.5);
    // With no support required it is a skill.
    let lenient = SkillGraphParams {
        min_support: 0.0,
        ..SkillGraphParams::default()
    };
    assert_eq!(lenient.learn(&demos).expect("learns").nodes.len(), 4);
}

/// A goal in three of eight demonstrations is a piece of a step the detector split only
/// sometimes: under the default (half the demonstrations) it joins the nearest skill, with
/// a quarter it is a skill.
#[test]
fn a_goal_seen_in_fewer_than_half_the_demonstrations_is_no_skill() {
    let mut demos = demos(8, 6);
    for d in [1, 4, 6] {
        demos[d].segments.push(stray());
    }
    let graph = SkillGraphParams::default().learn(&demos).expect("learns");
    assert_eq!(graph.nodes.len(), 3);
    let quarter = SkillGraphParams {
        min_support: 0.25,
        ..SkillGraphParams::default()
    };
    assert_eq!(quarter.learn(&demos).expect("learns").nodes.len(), 4);
}

/// The `k`-th one-second segment of a demonstration, ending at `position` plus `noise`,
/// unturned, with no force, pressure or aperture.
fn second_at(k: usize, position: [f64; 3], noise: &Normal<f64>, rng: &mut StdRng) -> Segment {
    Segment {
        start: k as f64,
        end: k as f64 + 1.0,
        goal: GoalPose {
            position: position.map(|x| x + noise.sample(rng)),
            orientation: UnitQuaternion::identity(),
        },
        goal_wrench: Some([0.0; 6]),
        goal_pressure: Vec::new(),
        goal_aperture: None,
    }
}

/// `n` demonstrations, one one-second segment per entry of `goals`, each made by
/// `segment` from its index, its goal and the noise (σ 0.05 mm) drawn from `seed`.
fn demonstrations<G>(
    n: usize,
    seed: u64,
    goals: &[G],
    segment: impl Fn(usize, &G, &Normal<f64>, &mut StdRng) -> Segment,
) -> Vec<DemoSegments> {
    let mut rng = StdRng::seed_from_u64(seed);
    let noise = Normal::new(0.0, 5e-5).expect("valid");
    (0..n)
        .map(|d| DemoSegments {
            id: format!("demo{d}"),
            segments: goals
                .iter()
                .enumerate()
                .map(|(k, g)| segment(k, g, &noise, &mut rng))
                .collect(),
            frame: GoalFrame::World,
        })
        .collect()
}

/// Demonstrations of reach → touch (2 N) → press (6 N) where the press does not move the
/// tool: its goal is 0.1 mm from the touch's.
fn touch_then_press(n: usize, seed: u64) -> Vec<DemoSegments> {
    let goals = [
        ([0.4, 0.0, 0.3], 0.0),
        ([0.4, 0.0, 0.2], 2.0),
        ([0.4, 0.0, 0.1999], 6.0),
    ];
    demonstrations(n, seed, &goals, |k, (p, force), noise, rng| {
        let segment = second_at(k, *p, noise, rng);
        Segment {
            goal_wrench: Some([0.0, 0.0, force + noise.sample(rng), 0.0, 0.0, 0.0]),
            ..segment
        }
    })
}

#[test]
fn a_segment_that_stands_still_joins_the_one_before_with_its_force() {
    let demos = touch_then_press(8, 3);
    let graph = SkillGraphParams::default().learn(&demos).expect("learns");
    assert_eq!(graph.nodes.len(), 2);
    for (_, segments) in &graph.demos {
        assert_eq!(segments.len(), 2);
        // Touch and press are one segment: the touch's start, the press's end and force.
        assert_eq!((segments[1].0.start, segments[1].0.end), (1.0, 3.0));
        let force = segments[1].0.goal_wrench.expect("wrench")[2];
        assert!((force - 6.0).abs() < 0.01, "{force}");
    }
    // Kept apart, the press is a skill of its own (its force differs by 4 N).
    let params = SkillGraphParams {
        stationary_travel: None,
        ..SkillGraphParams::default()
    };
    assert_eq!(params.learn(&demos).expect("learns").nodes.len(), 3);
    for bad in [-1e-3, f64::NAN] {
        let err = SkillGraphParams {
            stationary_travel: Some(bad),
            ..SkillGraphParams::default()
        }
        .learn(&demos)
        .expect_err("bad travel");
        assert!(err.to_string().contains("stationary_travel"), "{err}");
    }
}

/// Demonstrations of reach → twist 1.6 rad about the tool axis → retreat 5 cm up; in the
/// first `split` of them the twist has a boundary `tail` rad before its end (where the
/// turn eases off).
fn reach_twist_retreat(n: usize, split: usize, tail: f64, seed: u64) -> Vec<DemoSegments> {
    let turn = 1.6;
    let long = [
        ([0.4, 0.0, 0.2], 0.0),
        ([0.4, 0.0, 0.2], turn),
        ([0.4, 0.0, 0.25], turn),
    ];
    let mut short = long.to_vec();
    short.insert(1, ([0.4, 0.0, 0.2], turn - tail));
    let make = |count: usize, goals: &[([f64; 3], f64)], seed: u64| {
        demonstrations(count, seed, goals, |k, (p, angle), noise, rng| {
            let mut segment = second_at(k, *p, noise, rng);
            segment.goal.orientation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), *angle);
            segment
        })
    };
    let mut demos = make(split, &short, seed);
    demos.extend(
        make(n - split, &long, seed + 1)
            .into_iter()
            .map(|d| DemoSegments {
                id: format!("{}-whole", d.id),
                ..d
            }),
    );
    demos
}

#[test]
fn the_end_of_a_twist_after_a_boundary_where_it_eased_off_stays_with_the_twist() {
    // 0.12 rad after 1.48: a twelfth of the turn, the same way.
    let graph = SkillGraphParams::default()
        .learn(&reach_twist_retreat(8, 4, 0.12, 9))
        .expect("learns");
    assert_eq!(graph.nodes.len(), 3);
    for (id, segments) in &graph.demos {
        let bounds: Vec<(f64, f64)> = segments.iter().map(|(s, _)| (s.start, s.end)).collect();
        let expected: &[(f64, f64)] = if id.ends_with("whole") {
            &[(0.0, 1.0), (1.0, 2.0), (2.0, 3.0)]
        } else {
            &[(0.0, 1.0), (1.0, 3.0), (3.0, 4.0)]
        };
        assert_eq!(bounds, expected, "{id}");
    }
    // Kept apart, the 1.48 rad goals are a skill of their own.
    let params = SkillGraphParams {
        stationary_travel: None,
        ..SkillGraphParams::default()
    };
    let kept = params
        .learn(&reach_twist_retreat(8, 4, 0.12, 9))
        .expect("learns");
    assert_eq!(kept.nodes.len(), 4);
    // A second motion the same way longer than a tenth of the first is a step of its own.
    let graph = SkillGraphParams::default()
        .learn(&reach_twist_retreat(8, 4, 0.3, 9))
        .expect("learns");
    assert_eq!(graph.nodes.len(), 4);
}

/// Demonstrations of descend → close (the fingers travel to the object, the arm still) →
/// squeeze (the grip builds while the arm already rises `rise` m) → lift, with the hand's
/// aperture.
fn descend_close_squeeze_lift(n: usize, seed: u64, rise: f64) -> Vec<DemoSegments> {
    // Goal position, aperture, fingertip pressure (counts).
    let goals = [
        ([0.4, 0.0, 0.2], 0.12, 0.0),
        ([0.4, 0.0, 0.2], 0.06, 0.0),
        ([0.4, 0.0, 0.2 + rise], 0.053, 300.0),
        ([0.4, 0.0, 0.3], 0.053, 300.0),
    ];
    demonstrations(n, seed, &goals, |k, (p, aperture, pressure), noise, rng| {
        let segment = second_at(k, *p, noise, rng);
        Segment {
            goal_pressure: vec![pressure + 100.0 * noise.sample(rng)],
            goal_aperture: Some(aperture + noise.sample(rng)),
            ..segment
        }
    })
}

#[test]
fn the_fingers_closing_and_then_squeezing_are_one_segment() {
    // The squeeze changes the aperture by 7 mm while the arm rises 3 mm: a hand motion
    // going on with the closing before it.
    let graph = SkillGraphParams::default()
        .learn(&descend_close_squeeze_lift(8, 5, 0.003))
        .expect("learns");
    assert_eq!(graph.nodes.len(), 3);
    for (_, segments) in &graph.demos {
        let bounds: Vec<(f64, f64)> = segments.iter().map(|(s, _)| (s.start, s.end)).collect();
        // Descend, then close from where the fingers start to move to the full grip, lift.
        assert_eq!(bounds, [(0.0, 1.0), (1.0, 3.0), (3.0, 4.0)], "{bounds:?}");
        let grip = segments[1].0.goal_aperture.expect("aperture");
        assert!((grip - 0.053).abs() < 1e-3, "{grip}");
    }
    // Where the arm travels farther (12 mm) than the fingers close, the piece is no hand
    // motion: the fingers' free travel shares descend's goal pose and joins it.
    let graph = SkillGraphParams::default()
        .learn(&descend_close_squeeze_lift(8, 5, 0.012))
        .expect("learns");
    for (_, segments) in &graph.demos {
        assert_eq!(segments[1].0.start, 2.0, "{segments:?}");
    }
}

/// Demonstrations of four steps down a line, 2 cm apart: reach, approach, touch (3 N),
/// press (8 N); in demonstrations `pieced` the reach is also cut at a stray point 5 mm
/// past its goal.
fn four_steps(n: usize, pieced: &[usize], seed: u64) -> Vec<DemoSegments> {
    let goals = [
        ([0.40, 0.0, 0.30], 0.0),
        ([0.40, 0.0, 0.28], 0.0),
        ([0.40, 0.0, 0.26], 3.0),
        ([0.40, 0.0, 0.24], 8.0),
    ];
    let mut demos = demonstrations(n, seed, &goals, |k, (p, force), noise, rng| Segment {
        goal_wrench: Some([0.0, 0.0, force + noise.sample(rng), 0.0, 0.0, 0.0]),
        ..second_at(k, *p, noise, rng)
    });
    for &d in pieced {
        let mut piece = demos[d].segments[0].clone();
        piece.goal.position[2] = 0.295;
        demos[d].segments.insert(1, piece);
    }
    demos
}

/// With the eigengap allowed fewer clusters than the task has steps, k-means joins two
/// steps that follow each other; a cluster that repeats at once in (about) every
/// demonstration holds two steps and is split. One that repeats in some demonstrations only
/// is a step the detector sometimes cut, and stays one. A number of skills given is not
/// raised.
#[test]
fn a_cluster_repeating_in_every_demonstration_is_two_skills() {
    use manigraph::cluster::Clusters;
    let mut params = SkillGraphParams::default();
    params.clustering.clusters = Clusters::Eigengap { max: 3 };
    let graph = params.learn(&four_steps(10, &[], 7)).expect("learns");
    assert_eq!(graph.nodes.len(), 4);
    assert!(graph.demos.iter().all(|(_, s)| s.len() == 4));
    // A single demonstration's repeat says nothing of the others: not split.
    let alone = params.learn(&four_steps(1, &[], 7)).expect("learns");
    assert!(alone.nodes.len() < 4, "{}", alone.nodes.len());
    params.clustering.clusters = Clusters::Fixed(3);
    assert_eq!(
        params
            .learn(&four_steps(10, &[], 7))
            .expect("learns")
            .nodes
            .len(),
        3
    );
    // The reach cut in 6 of 10 demonstrations, the piece in the reach's cluster: no split.
    params.clustering.clusters = Clusters::Eigengap { max: 4 };
    let pieced = params
        .learn(&four_steps(10, &[0, 2, 3, 5, 7, 8], 7))
        .expect("learns");
    assert_eq!(pieced.nodes.len(), 4);
    assert!(pieced.demos.iter().all(|(_, s)| s.len() == 4));
    // Cut in all ten, the piece is a step of its own.
    let everywhere: Vec<usize> = (0..10).collect();
    let graph = params
        .learn(&four_steps(10, &everywhere, 7))
        .expect("learns");
    assert_eq!(graph.nodes.len(), 5);
}
