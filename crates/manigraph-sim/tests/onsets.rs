//! Segment boundaries at the onset of a contact change: when the arm starts to lift a
//! grasped cylinder, the wrist force builds up to its weight before the hand moves; the
//! grasp's segment must end where that begins, not once the weight is carried — with the
//! onsets of the force streams, and with the move to where the rest before the lift ends.

use manigraph::skills::{DemoSegmentation, DemoSegments};
use manigraph_sim::execution::{Execution, simulate};
use manigraph_sim::scene::Scene;

/// |Fz| (N) at the goal of the segment that ends nearest the start of the lift, and how far
/// that end lies from it (s).
fn grasp_goal_force(execution: &Execution, segmentation: &DemoSegmentation) -> (f64, f64) {
    let lift = execution
        .truth
        .primitives
        .iter()
        .find(|p| p.name == "lift")
        .expect("a lift")
        .start;
    let DemoSegments { segments, .. } = segmentation
        .segment(&execution.name, &execution.recording)
        .expect("segments");
    let grasp = segments
        .iter()
        .min_by(|a, b| (a.end - lift).abs().total_cmp(&(b.end - lift).abs()))
        .expect("a segment");
    let wrench = grasp.goal_wrench.expect("a wrist wrench");
    (wrench[2].abs(), grasp.end - lift)
}

#[test]
fn the_grasp_ends_before_the_wrist_carries_the_cylinders_weight() {
    let scene = Scene::load("grasp").expect("builtin");
    let weight = 0.3 * 9.81;
    let demos = simulate(&scene, 6, 0, 2024).expect("demonstrations");
    // The joint detector alone, with the onsets, and with the move to motion onsets (the
    // default: the rest after closing ends where the lift's force starts to build).
    let joint_only = DemoSegmentation {
        rests: None,
        ..DemoSegmentation::default()
    };
    let with_onsets = DemoSegmentation {
        onset_window: 0.3,
        ..joint_only.clone()
    };
    let mut late = 0;
    for demo in &demos {
        for segmentation in [&with_onsets, &DemoSegmentation::default()] {
            let (force, lag) = grasp_goal_force(demo, segmentation);
            assert!(force < 0.5 * weight, "{}: {force} N, {lag} s", demo.name);
            assert!(lag.abs() < 0.3, "{}: {lag} s", demo.name);
        }
        let (force, _) = grasp_goal_force(demo, &joint_only);
        late += usize::from(force >= 0.5 * weight);
    }
    // The joint detector alone takes half of these boundaries (3 of 6) late.
    assert!(2 * late >= demos.len(), "{late} of {}", demos.len());
}
