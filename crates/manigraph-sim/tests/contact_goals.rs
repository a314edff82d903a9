//! The peg's slide into the groove ends falling off the edge, touching nothing, a few
//! millimetres above the drop's goal on the groove's floor, which presses with 4 N: by pose
//! and force alone the two can share a cluster (they do at seed 3040); whether the goal is
//! in contact keeps them two skills. (So does the split of a cluster that repeats at once
//! in almost every demonstration, `skills::REPEAT_SHARE`: this test leaves it out.)

mod common;

use manigraph::skills::SkillGraphParams;
use manigraph_sim::scene::Scene;

#[test]
fn the_slide_off_the_edge_and_the_drop_to_the_floor_stay_two_skills() {
    let scene = Scene::load("peg").expect("builtin");
    let segmented = common::segmented_demonstrations(&scene, 20, 3040);
    let graph = SkillGraphParams::default()
        .learn(&segmented)
        .expect("learns");
    assert_eq!(graph.nodes.len(), 8);
    let no_split = SkillGraphParams {
        split_repeats: false,
        ..SkillGraphParams::default()
    };
    assert_eq!(no_split.learn(&segmented).expect("learns").nodes.len(), 8);
    // Without the contact term the two goals join.
    let without = SkillGraphParams {
        metres_per_contact: None,
        ..no_split
    };
    assert_eq!(without.learn(&segmented).expect("learns").nodes.len(), 7);
}
