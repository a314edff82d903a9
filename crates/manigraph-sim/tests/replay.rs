//! Replaying a skill graph learned from simulated demonstrations on fresh draws of the
//! scene: the learned grasp lifts and places the cylinder, and the same chain without its
//! lifting skill does not.

mod common;

use manigraph::replay::Replay;
use manigraph::skills::{SkillGraph, SkillGraphParams};
use manigraph_sim::execution::{judge, run_steps};
use manigraph_sim::scene::Scene;

fn learned(scene: &Scene, demos: usize, seed: u64) -> SkillGraph {
    SkillGraphParams::default()
        .learn(&common::segmented_demonstrations(scene, demos, seed))
        .expect("skills")
}

fn replay(scene: &Scene, graph: &SkillGraph, traversal: &[usize], seed: u64) -> (bool, usize) {
    let (mut robot, _) = run_steps(scene, seed, None, 0).expect("scene");
    let runs = Replay::default()
        .run(&mut robot, graph, traversal)
        .expect("replay");
    assert!(runs.iter().all(|r| !r.exploration.is_empty()));
    (judge(scene, &robot).0, runs.len())
}

#[test]
fn a_learned_grasp_replays_and_lifts_the_cylinder() {
    let scene = Scene::load("grasp").expect("builtin");
    let graph = learned(&scene, 6, 31);
    let chain = graph.sample_traversal(5, 20);
    assert!(chain.len() >= 4, "{chain:?}");
    for seed in [1001, 1002] {
        assert_eq!(replay(&scene, &graph, &chain, seed), (true, chain.len()));
    }
    // Without the skill that ends highest (the lift) the cylinder is never lifted.
    let lift = (0..graph.nodes.len())
        .max_by(|&a, &b| {
            graph.nodes[a].goal_pose.position[2].total_cmp(&graph.nodes[b].goal_pose.position[2])
        })
        .expect("skills");
    let without: Vec<usize> = chain.iter().copied().filter(|&s| s != lift).collect();
    assert!(!replay(&scene, &graph, &without, 1001).0);
}

#[test]
fn the_hand_closes_from_the_start_of_the_skill_that_grasps() {
    let scene = Scene::load("grasp").expect("builtin");
    let graph = learned(&scene, 6, 31);
    let chain = graph.sample_traversal(5, 20);
    let (mut robot, _) = run_steps(&scene, 1001, None, 0).expect("scene");
    let runs = Replay::default()
        .run(&mut robot, &graph, &chain)
        .expect("replay");
    // The skill whose goal closes the hand: the fingers well on their way (2 cm) a
    // quarter of a second into it, not waiting for the arm to arrive.
    let close = runs
        .iter()
        .find(|r| {
            let first = r.frames[0].hand.aperture;
            graph.nodes[r.skill]
                .goal_aperture
                .is_some_and(|goal| goal < first - 0.01)
        })
        .expect("a skill that closes the hand");
    let period = close.frames[1].time - close.frames[0].time;
    let quarter = (0.25 / period).round() as usize;
    let start = close.frames[0].hand.aperture;
    let after = close.frames[quarter].hand.aperture;
    assert!(start - after > 0.02, "{start} → {after}");
}

/// Where a skill's motion stopped against its goal: at the goal when nothing is in the way,
/// short of it when the goal lies inside the table.
#[test]
fn a_skill_sent_into_the_table_stops_short_of_its_goal() {
    use manigraph::explore::ArmStop;
    use nalgebra::Vector3;
    let scene = Scene::load("grasp").expect("builtin");
    let graph = learned(&scene, 6, 31);
    let chain = graph.sample_traversal(5, 20);
    // The lowest goal of the chain: the fingers beside the cylinder, just above the table.
    let low = (0..chain.len())
        .min_by(|&a, &b| {
            let z = |i: usize| graph.nodes[chain[i]].goal_pose.position[2];
            z(a).total_cmp(&z(b))
        })
        .expect("skills");
    let stops = |offsets: &[(usize, Vector3<f64>)]| -> Vec<f64> {
        let (mut robot, _) = run_steps(&scene, 1001, None, 0).expect("scene");
        let runs = Replay::default()
            .run_with_offsets(&mut robot, &graph, &chain, offsets)
            .expect("replay");
        runs.iter()
            .map(|r| {
                let reached = r.frames.last().expect("frames").world_from_tool;
                ArmStop::between(&r.goal, &reached).distance(&ArmStop { mm: [0.0; 3] })
            })
            .collect()
    };
    // The moves through free space before it end at their goals (within the impedance
    // controller's lag); sent 10 cm into the table, it stops more than 1 cm short.
    let clean = stops(&[]);
    assert!(clean[..low].iter().all(|&mm| mm < 1.0), "{clean:?}");
    let pressed = stops(&[(low, Vector3::new(0.0, 0.0, -0.10))]);
    assert!(pressed[low] > clean[low] + 10.0, "{clean:?} {pressed:?}");
}
