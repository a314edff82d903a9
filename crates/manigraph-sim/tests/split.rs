//! A boundary the detector found, hidden by joining the two segments around it, is found
//! again by the best split of the joined stretch (`DemoSegmentation::split_stretch`): the
//! repair of a demonstration that went without a step the others take.

use manigraph::skills::DemoSegmentation;
use manigraph_sim::execution::simulate;
use manigraph_sim::scene::Scene;

#[test]
fn the_split_of_two_joined_segments_mostly_finds_their_boundary() {
    let segmentation = DemoSegmentation::default();
    let (mut found, mut pairs) = (0, 0);
    for task in ["grasp", "peg"] {
        let scene = Scene::load(task).expect("builtin");
        for demo in &simulate(&scene, 2, 0, 77).expect("demonstrations") {
            let segments = segmentation
                .segment(&demo.name, &demo.recording)
                .expect("segments")
                .segments;
            for pair in segments.windows(2) {
                let (a, b) = (&pair[0], &pair[1]);
                pairs += 1;
                let split = segmentation
                    .split_stretch(&demo.name, &demo.recording, a.start, b.end)
                    .expect("split");
                if let Some(first) = split {
                    assert_eq!(first.start, a.start);
                    assert!(first.end > a.start && first.end < b.end);
                    found += usize::from((first.end - b.start).abs() < 0.1);
                }
            }
        }
    }
    // One split where the joint detector saw one change among many, moved to the motion
    // onset next to a rest as the segmentation's boundaries are: at this seed 30 of the 31
    // boundaries come back within 0.1 s. (Before the move to motion onsets, 38 of 44: 4
    // stretches got none — one segment explains them better, or the best split lies at an
    // end, a transient — and 2 splits fell 0.4–0.5 s away, inside a minimum-jerk motion
    // that no single segment of the detector's models fits.)
    assert!(pairs >= 30, "{pairs} boundaries");
    assert!(4 * found >= 3 * pairs, "{found} of {pairs}");
}

#[test]
fn a_stretch_too_short_for_two_parts_is_left_whole() {
    let scene = Scene::load("grasp").expect("builtin");
    let demo = &simulate(&scene, 1, 0, 5).expect("demonstration")[0];
    // 0.3 s cannot hold two segments of the 0.2 s minimum.
    let split = DemoSegmentation::default()
        .split_stretch(&demo.name, &demo.recording, 1.0, 1.3)
        .expect("split");
    assert!(split.is_none());
    // Nor can an empty or reversed one.
    for (start, end) in [(2.0, 2.0), (3.0, 1.0)] {
        let split = DemoSegmentation::default()
            .split_stretch(&demo.name, &demo.recording, start, end)
            .expect("split");
        assert!(split.is_none());
    }
}

/// The repair end to end: one demonstration's boundary between two skills hidden, the
/// graph learned again flags the step it went without, and the split puts it back where
/// the detector had it.
#[test]
fn a_hidden_step_is_restored_where_it_was() {
    use manigraph::skills::{Segment, SkillGraphParams};
    let scene = Scene::load("grasp").expect("builtin");
    let demos = simulate(&scene, 8, 0, 31).expect("demonstrations");
    let segmentation = DemoSegmentation::default();
    let mut segmented: Vec<_> = demos
        .iter()
        .map(|d| {
            segmentation
                .segment(&d.name, &d.recording)
                .expect("segments")
        })
        .collect();
    let params = SkillGraphParams::default();
    let graph = params.learn(&segmented).expect("graph");
    let sequence = |g: &manigraph::skills::SkillGraph, d: usize| -> Vec<usize> {
        g.demos[d].1.iter().map(|(_, skill)| *skill).collect()
    };
    let path = sequence(&graph, 0);
    assert!(path.len() >= 3, "{path:?}");
    assert!((1..demos.len()).all(|d| sequence(&graph, d) == path));
    assert!(graph.skipped_steps().is_empty());
    // Hide the boundary where demonstration 0's last skill begins: the raw segments of the
    // skill before it and of the last one joined into one, which ends at the last goal.
    let last = path.len() - 1;
    let (before, hidden) = (
        graph.demos[0].1[last - 1].0.start,
        graph.demos[0].1[last].0.start,
    );
    let raw = &mut segmented[0].segments;
    let from = raw
        .iter()
        .position(|s| s.start == before)
        .expect("raw start");
    let joined = Segment {
        start: before,
        ..raw[raw.len() - 1].clone()
    };
    raw.splice(from.., [joined]);
    let graph = params.learn(&segmented).expect("graph");
    let skipped = graph.skipped_steps();
    assert_eq!(skipped.len(), 1, "{skipped:?}");
    assert_eq!((skipped[0].demo, skipped[0].skipped), (0, path[last - 1]));
    let graph = graph
        .restore_skipped(|step| {
            let demo = &demos[step.demo];
            segmentation.split_stretch(&demo.name, &demo.recording, step.start, step.end)
        })
        .expect("restored");
    assert_eq!(sequence(&graph, 0), path);
    // Within a quarter of a second of where the detector had it (0.15 s before it here:
    // the lift eases into the place, a boundary inside one smooth motion).
    let restored = graph.demos[0].1[last].0.start;
    assert!((restored - hidden).abs() < 0.25, "{restored} vs {hidden}");
}
