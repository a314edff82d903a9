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
    // One split where the joint detector saw one change among many: at this seed 38 of
    // the 44 boundaries come back within 0.1 s (most to the sample); of the rest, 2
    // stretches are better one segment than two, and 4 splits fall 0.4–0.9 s away, inside
    // a minimum-jerk motion that no single segment of the detector's models fits.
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
