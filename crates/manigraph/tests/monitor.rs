//! The monitor judges a signature by the training signatures nearest to it after the same
//! skill, not by a ball around each mode's centre.

use manigraph::explore::{ArmStop, TactileSignature};
use manigraph::manipulation::{
    Assessment, ManipulationGraph, ManipulationGraphParams, NovelBy, Observation,
};

fn obs(skill: usize, values: [f64; 2], outcome: &str) -> Observation {
    Observation {
        skill,
        signature: TactileSignature {
            values: values.to_vec(),
        },
        stop: None,
        outcome: outcome.into(),
    }
}

/// Skill 0 succeeds along a line of responses (how hard a slide ends against a wall
/// varies), and fails ("slip") in a tight group away from it.
fn training() -> Vec<Vec<Observation>> {
    let mut executions: Vec<Vec<Observation>> = (0..41)
        .map(|i| vec![obs(0, [0.5 * i as f64, 0.0], "success")])
        .collect();
    executions.extend((0..10).map(|i| vec![obs(0, [0.01 * i as f64, 10.0], "slip")]));
    executions
}

#[test]
fn a_response_along_a_mode_is_known_and_one_beside_its_centre_is_novel() {
    let graph = ManipulationGraphParams::default()
        .learn(&training())
        .expect("learns");
    let at = |x: f64, y: f64| TactileSignature { values: vec![x, y] };
    // Between two training responses, at either end of the line or in its middle.
    for x in [0.25, 10.25, 19.75] {
        assert!(
            matches!(
                graph.monitor(0, &at(x, 0.0), None),
                Assessment::Success { .. }
            ),
            "{x}"
        );
    }
    assert_eq!(graph.monitor(0, &at(0.02, 10.0), None).label(), "slip");
    // Half-way between the line's centre and the slip: as near the success mode's centre
    // as its own ends are, but like no training response.
    let beside = graph.monitor(0, &at(10.0, 5.0), None);
    assert!(
        matches!(beside, Assessment::Novel { score, .. } if score > 1.0),
        "{beside:?}"
    );
    // Nothing was ever observed after skill 3.
    assert!(matches!(
        graph.monitor(3, &at(0.0, 0.0), None),
        Assessment::Novel { mode: None, score, .. } if score.is_infinite()
    ));
}

/// Skill 0 ends in twelve responses spread round a circle (radius 5, 2.6 apart: how it
/// ends varies a lot), skill 1 in a tight group on the circle halfway between two of them.
fn two_skills() -> Vec<Vec<Observation>> {
    let tau = std::f64::consts::TAU;
    let mut executions: Vec<Vec<Observation>> = (0..12)
        .map(|i| {
            let angle = tau * i as f64 / 12.0;
            vec![obs(0, [5.0 * angle.cos(), 5.0 * angle.sin()], "success")]
        })
        .collect();
    let between = tau / 24.0;
    executions.extend((0..40).map(|i| {
        let j = 0.001 * (i % 7) as f64;
        vec![obs(
            1,
            [5.0 * between.cos() + j, 5.0 * between.sin() - j],
            "success",
        )]
    }));
    executions
}

#[test]
fn a_response_by_a_mode_never_seen_after_the_skill_is_novel() {
    let graph = ManipulationGraphParams::default()
        .learn(&two_skills())
        .expect("learns");
    let at = |x: f64, y: f64| TactileSignature { values: vec![x, y] };
    let between = std::f64::consts::TAU / 24.0;
    let group = at(5.0 * between.cos(), 5.0 * between.sin());
    // After skill 1, the group is its success; after skill 0 it is a contact state never
    // seen there, though within the novelty distance of skill 0's nearest response (1.3
    // away): novel.
    assert!(matches!(
        graph.monitor(1, &group, None),
        Assessment::Success { .. }
    ));
    match graph.monitor(0, &group, None) {
        Assessment::Novel { score, .. } => assert!(score < 1.0, "{score}"),
        other => panic!("{other:?}"),
    }
    // Skill 0's own responses, and one 0.1 beside one of them, stay successes.
    for (i, r) in [(0, 5.0), (1, 5.1), (2, 5.0)] {
        let a = std::f64::consts::TAU * f64::from(i) / 12.0;
        let response = at(r * a.cos(), r * a.sin());
        assert!(
            matches!(
                graph.monitor(0, &response, None),
                Assessment::Success { .. }
            ),
            "{i}"
        );
    }
}

/// Skill 0 observed 100 times along a line 0.1 apart, skill 1 (the end of a chain, which
/// failed training executions never reach) 4 times along a parallel line 1.5 apart.
fn thin_last_skill() -> Vec<Vec<Observation>> {
    let mut executions: Vec<Vec<Observation>> = (0..100)
        .map(|i| vec![obs(0, [0.1 * i as f64, 0.0], "success")])
        .collect();
    executions.extend((0..4).map(|i| vec![obs(1, [1.5 * i as f64, 20.0], "success")]));
    executions
}

#[test]
fn a_thinly_observed_skill_gets_a_novelty_distance_of_its_own() {
    let graph = ManipulationGraphParams::default()
        .learn(&thin_last_skill())
        .expect("learns");
    let at = |x: f64, y: f64| TactileSignature { values: vec![x, y] };
    // Half-way between two of skill 1's responses, 0.75 from each: far beyond the spacing
    // of skill 0's, ordinary for skill 1's.
    assert!(
        matches!(
            graph.monitor(1, &at(2.25, 20.0), None),
            Assessment::Success { .. }
        ),
        "{:?} {:?}",
        graph.monitor(1, &at(2.25, 20.0), None),
        graph.novelty_distance
    );
    // The same offset from skill 0's responses is novel.
    assert_eq!(graph.monitor(0, &at(5.0, 0.75), None).label(), "novel");
    // And one far from skill 1's line too.
    assert_eq!(graph.monitor(1, &at(2.25, 26.0), None).label(), "novel");
    assert!(graph.novelty_distance[&1] > 5.0 * graph.novelty_distance[&0]);
}

/// Skill 0 observed 300 times along a line 0.1 apart; after skill 1, ten successes 1.0
/// apart along another line (a contact that varies: how a lifted object hangs) and three
/// faults of ten near-identical executions each.
fn spread_successes_among_tight_failures() -> Vec<Vec<Observation>> {
    let mut executions: Vec<Vec<Observation>> = (0..300)
        .map(|i| vec![obs(0, [0.1 * i as f64, 0.0], "success")])
        .collect();
    executions.extend((0..10).map(|i| vec![obs(1, [i as f64, 20.0], "success")]));
    for (fault, y) in [("slip", 30.0), ("drop", 35.0), ("tilt", 40.0)] {
        executions.extend((0..10).map(|i| vec![obs(1, [0.001 * i as f64, y], fault)]));
    }
    executions
}

#[test]
fn a_skill_whose_successes_spread_keeps_them_among_tight_failures() {
    let graph = ManipulationGraphParams::default()
        .learn(&spread_successes_among_tight_failures())
        .expect("learns");
    let at = |x: f64, y: f64| TactileSignature { values: vec![x, y] };
    // Half-way between two of skill 1's successes: as far from them as they lie apart.
    for x in [2.5, 4.5, 6.5] {
        let verdict = graph.monitor(1, &at(x, 20.0), None);
        assert!(
            matches!(verdict, Assessment::Success { .. }),
            "{x}: {verdict:?} {:?}",
            graph.novelty_distance
        );
    }
    // The faults are still known, and a response far from the successes' line novel.
    assert_eq!(graph.monitor(1, &at(0.002, 35.0), None).label(), "drop");
    assert_eq!(graph.monitor(1, &at(4.5, 26.0), None).label(), "novel");
}

/// Skill 0 succeeds in a tight group and fails ("jammed") in another group beside it, too
/// near for the contact modes to part them (they split the two along the first value
/// instead); a third group, far off, fails otherwise.
fn failures_inside_a_success_mode() -> Vec<Vec<Observation>> {
    let mut executions: Vec<Vec<Observation>> = (0..14)
        .map(|i| vec![obs(0, [0.01 * (i % 7) as f64, 0.0], "success")])
        .collect();
    executions.extend((0..8).map(|i| vec![obs(0, [0.01 * (i % 4) as f64, 0.3], "jammed")]));
    executions.extend((0..10).map(|i| vec![obs(0, [0.01 * (i % 5) as f64, 20.0], "slip")]));
    executions
}

#[test]
fn a_mode_holding_successes_and_failures_of_a_skill_goes_by_the_nearest_response() {
    let graph = ManipulationGraphParams::default()
        .learn(&failures_inside_a_success_mode())
        .expect("learns");
    // The premise: the modes mix the two outcomes of the skill.
    assert!(graph.states.iter().any(|s| s.mixed), "{:?}", graph.states);
    let at = |x: f64, y: f64| TactileSignature { values: vec![x, y] };
    assert_eq!(graph.monitor(0, &at(0.02, 0.3), None).label(), "jammed");
    assert_eq!(graph.monitor(0, &at(0.02, 0.0), None).label(), "success");
    assert_eq!(graph.monitor(0, &at(0.02, 20.0), None).label(), "slip");
}

/// Skill 0 succeeds in one contact state, its responses 0.1 apart along a short line, and
/// fails ("jammed") in responses that spread, 3 apart along a long one.
fn tight_successes_spread_failures() -> Vec<Vec<Observation>> {
    let mut executions: Vec<Vec<Observation>> = (0..20)
        .map(|i| vec![obs(0, [0.1 * i as f64, 0.0], "success")])
        .collect();
    executions.extend((0..20).map(|i| vec![obs(0, [3.0 * i as f64, 30.0], "jammed")]));
    executions
}

/// Beside the successes, a response is judged by how far their own spread reaches, not by
/// the distance the spread failures call for.
#[test]
fn beside_tight_successes_the_successes_spread_decides() {
    let graph = ManipulationGraphParams::default()
        .learn(&tight_successes_spread_failures())
        .expect("learns");
    let at = |x: f64, y: f64| TactileSignature { values: vec![x, y] };
    assert!(matches!(
        graph.monitor(0, &at(0.95, 0.0), None),
        Assessment::Success { .. }
    ));
    // 2 beside the successes' line: within the failures' spacing, beyond the successes'.
    let beside = graph.monitor(0, &at(0.95, 2.0), None);
    assert!(matches!(beside, Assessment::Novel { .. }), "{beside:?}");
    // 2 beside a failure it is that failure.
    assert_eq!(graph.monitor(0, &at(31.5, 32.0), None).label(), "jammed");
    assert!(graph.success_distance[&0] < 0.5 * graph.novelty_distance[&0]);
}

/// Skill 0 succeeds in 60 responses 0.1 apart along a line, and fails ("slip") twice, the
/// two responses 8 apart (a failure that presses one fingertip or the other).
fn two_far_slips() -> Vec<Vec<Observation>> {
    let mut executions: Vec<Vec<Observation>> = (0..60)
        .map(|i| vec![obs(0, [0.1 * i as f64, -10.0], "success")])
        .collect();
    executions.extend([[10.0, 0.0], [10.0, 8.0]].map(|v| vec![obs(0, v, "slip")]));
    executions
}

/// Far beyond the novelty distance, but between one training slip and the other (inside
/// the ball whose diameter joins them), a response is that slip; beyond either end, or
/// beside the line joining them, novel.
#[test]
fn between_two_observations_of_a_failure_lies_that_failure() {
    let graph = ManipulationGraphParams::default()
        .learn(&two_far_slips())
        .expect("learns");
    let at = |x: f64, y: f64| TactileSignature { values: vec![x, y] };
    for (x, y) in [(10.0, 3.0), (10.0, 6.5), (12.5, 4.0), (8.5, 2.5)] {
        assert_eq!(graph.monitor(0, &at(x, y), None).label(), "slip", "{x} {y}");
    }
    let score = |x, y| match graph.monitor(0, &at(x, y), None) {
        Assessment::Novel { score, .. } => score,
        other => panic!("{x} {y}: {other:?}"),
    };
    // Beyond one slip, or beside the middle of the two farther than half their distance
    // (distances in the standardised units the monitor measures in).
    for (x, y) in [(10.0, -3.0), (12.5, 8.0), (15.0, 4.0), (15.0, 0.0)] {
        assert!(score(x, y) > 1.0, "{x} {y}");
    }
}

/// Skill 0 presses a peg into a groove and succeeds, stopping at its goal; it fails
/// ("wall") against a groove wall, 2–4 mm short along x; and it fails ("surface") on the
/// top surface, 6 mm above the goal, where the fingertips feel what they feel in the groove.
fn stops_apart() -> Vec<Vec<Observation>> {
    let with_stop = |values: [f64; 2], stop: [f64; 3], outcome: &str| Observation {
        stop: Some(ArmStop { mm: stop }),
        ..obs(0, values, outcome)
    };
    let mut executions: Vec<Vec<Observation>> = (0..20)
        .map(|i| {
            let jitter = 0.01 * (i % 5) as f64;
            vec![with_stop([jitter, 0.0], [jitter, 0.0, -jitter], "success")]
        })
        .collect();
    executions.extend((0..10).map(|i| {
        vec![with_stop(
            [5.0 + 0.01 * i as f64, 0.0],
            [-2.0 - 0.2 * i as f64, 0.0, 0.0],
            "wall",
        )]
    }));
    executions.extend((0..10).map(|i| {
        vec![with_stop(
            [0.01 * (i % 5) as f64, 0.0],
            [0.0, 0.0, 6.0],
            "surface",
        )]
    }));
    executions
}

/// The touch names a state, and the arm's stop must agree: a success where the arm
/// stopped a groove's depth short is novel by its stop; within a class's spread of stops
/// it is that class, and without a stop the touch alone decides.
#[test]
fn a_known_touch_where_the_arm_stopped_elsewhere_is_novel() {
    let graph = ManipulationGraphParams::default()
        .learn(&stops_apart())
        .expect("learns");
    let touch = |x: f64| TactileSignature {
        values: vec![x, 0.0],
    };
    let at = |x: f64, z: f64| ArmStop { mm: [x, 0.0, z] };
    assert_eq!(
        graph.monitor(0, &touch(0.02), Some(&at(0.0, 0.0)),).label(),
        "success"
    );
    // The wall's stops lie from −2 to −3.8 mm along x (its range reaches 0.9 mm beyond):
    // one between them is the wall, one 3 mm beyond the last is not.
    assert_eq!(
        graph.monitor(0, &touch(5.05), Some(&at(-2.9, 0.0))).label(),
        "wall"
    );
    let beyond = graph.monitor(0, &touch(5.05), Some(&at(-6.8, 0.0)));
    assert!(
        matches!(beyond, Assessment::Novel { by: NovelBy::Stop, score, .. } if score > 1.0),
        "{beyond:?}"
    );
    // Feeling like the groove, stopped on neither the goal nor the surface: 3 mm up.
    let halfway = graph.monitor(0, &touch(0.02), Some(&at(0.0, 3.0)));
    assert!(
        matches!(
            halfway,
            Assessment::Novel {
                by: NovelBy::Stop,
                ..
            }
        ),
        "{halfway:?}"
    );
    assert_eq!(graph.monitor(0, &touch(0.02), None).label(), "success");
    // Far from every touch, novel by touch whatever the stop.
    let away = graph.monitor(0, &touch(-20.0), Some(&at(0.0, 0.0)));
    assert!(
        matches!(
            away,
            Assessment::Novel {
                by: NovelBy::Touch,
                ..
            }
        ),
        "{away:?}"
    );
}

/// A graph written and read back monitors as the one learned: every fixture above, probed
/// on a grid, gives the same verdicts.
#[test]
fn a_saved_graph_reads_back_and_monitors_the_same() {
    for training in [
        training(),
        two_skills(),
        thin_last_skill(),
        spread_successes_among_tight_failures(),
        failures_inside_a_success_mode(),
        tight_successes_spread_failures(),
        two_far_slips(),
        stops_apart(),
    ] {
        let graph = ManipulationGraphParams::default()
            .learn(&training)
            .expect("learns");
        let text = graph.to_json().expect("json");
        let read = ManipulationGraph::from_json(&text).expect("reads");
        assert_eq!(read, graph);
        assert_eq!(read.to_json().expect("json"), text);
        for skill in 0..3 {
            for x in (-4..=24).map(|i| i as f64) {
                for y in (-12..=12).map(|i| i as f64) {
                    let at = TactileSignature { values: vec![x, y] };
                    let stop = ArmStop {
                        mm: [x / 4.0, 0.0, y / 2.0],
                    };
                    for stop in [None, Some(&stop)] {
                        assert_eq!(
                            read.monitor(skill, &at, stop),
                            graph.monitor(skill, &at, stop)
                        );
                    }
                }
            }
        }
    }
}

/// The graph learned from `training` as JSON.
fn graph_json(training: &[Vec<Observation>]) -> serde_json::Value {
    let graph = ManipulationGraphParams::default()
        .learn(training)
        .expect("learns");
    serde_json::from_str(&graph.to_json().expect("json")).expect("valid JSON")
}

/// Why `from_json` refuses `json` after `edit`.
fn refusal(json: &serde_json::Value, edit: &dyn Fn(&mut serde_json::Value)) -> String {
    let mut doc = json.clone();
    edit(&mut doc);
    ManipulationGraph::from_json(&doc.to_string())
        .expect_err("refused")
        .to_string()
}

#[test]
fn a_broken_graph_file_names_its_field() {
    let json = graph_json(&two_far_slips());
    let broken = |edit: &dyn Fn(&mut serde_json::Value)| refusal(&json, edit);
    let e = broken(&|d| d["schema_version"] = 5.into());
    assert!(
        e.contains("schema_version 5") && e.contains("train the graph again"),
        "{e}"
    );
    let e = broken(&|d| d["states"][0]["mode"] = 99.into());
    assert!(e.starts_with("states[0].mode: 99"), "{e}");
    let e = broken(&|d| {
        d["edges"] = serde_json::json!([{"from": 0, "to": 99, "count": 1, "probability": 1.0}])
    });
    assert!(e.starts_with("edges[0].to: 99"), "{e}");
    let e = broken(&|d| d["novelty_distance"]["0"] = (-1.0).into());
    assert!(e.starts_with("novelty_distance.0"), "{e}");
    let e = broken(&|d| d["monitor"]["modes"]["members"][3] = serde_json::json!([1.0]));
    assert!(e.starts_with("monitor.modes.members[3]"), "{e}");
    let e = broken(&|d| {
        d["monitor"]["training"]
            .as_array_mut()
            .expect("training")
            .pop();
    });
    assert!(e.starts_with("monitor.training:"), "{e}");
    let slip = json["monitor"]["training"]
        .as_array()
        .expect("training")
        .iter()
        .position(|t| !t["failure_mate"].is_null())
        .expect("a slip has a mate");
    let e = broken(&|d| {
        d["monitor"]["training"][slip]["failure_mate"] = serde_json::json!([slip, 1.0])
    });
    assert!(
        e.starts_with(&format!("monitor.training[{slip}].failure_mate")),
        "{e}"
    );
    let e = broken(&|d| d["monitor"]["modes"]["labels"][0] = 50.into());
    assert!(e.starts_with("monitor.modes.labels[0]"), "{e}");
    // Stop ranges: the fixture above has none, one with stops has.
    let json = graph_json(&stops_apart());
    assert_eq!(json["stop_ranges"].as_array().map(Vec::len), Some(3));
    let broken = |edit: &dyn Fn(&mut serde_json::Value)| refusal(&json, edit);
    let e = broken(&|d| d["stop_ranges"][1]["margin"][2] = 0.0.into());
    assert!(e.starts_with("stop_ranges[1].margin: 0"), "{e}");
    let e = broken(&|d| d["stop_ranges"][0]["low"][0] = 99.0.into());
    assert!(e.starts_with("stop_ranges[0].low: 99"), "{e}");
    // A range that is not three numbers an axis is no range.
    let e = broken(&|d| d["stop_ranges"][2]["high"] = serde_json::json!([1.0]));
    assert!(e.contains("line"), "{e}");
}
