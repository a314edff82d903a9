//! At the evaluation seed 5772 every one of the peg's 20 demonstrations has each step
//! boundary, and five demonstrations one stray segment more: the five stray goals take
//! five of the eigengap's at most 12 clusters, and k-means joins the slide into the groove
//! and the drop to its floor to fit the other steps into the rest. That cluster repeats at
//! once in every demonstration, so it holds two steps and is split
//! (`skills::REPEAT_SHARE`).

mod common;

use manigraph::skills::SkillGraphParams;
use manigraph_sim::evaluate::demonstration_seed;
use manigraph_sim::scene::Scene;

#[test]
fn stray_goals_leave_the_peg_its_eight_skills() {
    let scene = Scene::load("peg").expect("builtin");
    // The demonstrations of `manigraph evaluate --task peg --seed 5772`.
    let seed = demonstration_seed(5772);
    let segmented = common::segmented_demonstrations(&scene, 20, seed);
    let graph = SkillGraphParams::default()
        .learn(&segmented)
        .expect("learns");
    assert_eq!(graph.nodes.len(), 8);
    assert!(graph.demos.iter().all(|(_, s)| s.len() >= 8));
    let no_split = SkillGraphParams {
        split_repeats: false,
        ..SkillGraphParams::default()
    };
    assert_eq!(no_split.learn(&segmented).expect("learns").nodes.len(), 7);
}
