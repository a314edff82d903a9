//! Segment boundaries where the hand starts to move again after a pause: the teacher
//! pauses between steps, and a step begins when the next motion does. Without the move to
//! the motion onsets the detector puts many boundaries where a motion comes to rest (or
//! part-way into the next), and the pause goes to the wrong step.

use manigraph::skills::DemoSegmentation;
use manigraph_sim::execution::simulate;
use manigraph_sim::scene::Scene;

/// For every step after the first of every demonstration, the distance (s) from its start
/// to the nearest segment boundary.
fn lags(task: &str, n: usize, seed: u64, segmentation: &DemoSegmentation) -> Vec<f64> {
    let scene = Scene::load(task).expect("builtin");
    let mut lags = Vec::new();
    for demo in simulate(&scene, n, 0, seed).expect("demonstrations") {
        let segments = segmentation
            .segment(&demo.name, &demo.recording)
            .expect("segments")
            .segments;
        for step in &demo.truth.primitives[1..] {
            let nearest = segments[1..]
                .iter()
                .map(|s| (s.start - step.start).abs())
                .fold(f64::INFINITY, f64::min);
            lags.push(nearest);
        }
    }
    lags
}

fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

#[test]
fn boundaries_fall_where_the_next_motion_begins() {
    let joint_only = DemoSegmentation {
        rests: None,
        ..DemoSegmentation::default()
    };
    for (task, n) in [("grasp", 5), ("peg", 4)] {
        let moved = lags(task, n, 2024, &DemoSegmentation::default());
        let stayed = lags(task, n, 2024, &joint_only);
        eprintln!(
            "{task}: mean {:.3} s, without the move {:.3} s",
            mean(&moved),
            mean(&stayed)
        );
        // A tenth of a second: the motion has begun to show in the pose by then. Without
        // the move the boundaries lie further off (at this seed grasp 0.14 s, peg 0.11 s).
        assert!(
            mean(&moved) <= 0.1,
            "{task}: {moved:?} (without the move {stayed:?})"
        );
    }
}
