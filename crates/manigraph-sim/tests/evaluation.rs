//! The whole pipeline on a small simulated grasp: every class scored, the numbers
//! consistent with each other, and the same seed giving the same evaluation.

use manigraph_sim::evaluate::{POSE_ERROR, Protocol, evaluate};
use manigraph_sim::scene::Scene;

#[test]
fn a_small_grasp_evaluation_scores_every_class_and_repeats() {
    let scene = Scene::load("grasp").expect("builtin");
    let protocol = Protocol {
        demos: 6,
        training_traversals: 4,
        training_failures: 3,
        test_successes: 3,
        test_failures: 3,
        seed: 8,
    };
    let (evaluation, models) = evaluate(&scene, &protocol).expect("evaluates");
    assert_eq!(evaluation.task, "grasp");
    assert_eq!(evaluation.skills, models.skills.nodes.len());
    assert!(evaluation.modes >= 2, "{evaluation:?}");
    // Successful test traversals give a success class for every skill they run.
    assert!(
        evaluation
            .classes
            .iter()
            .filter(|c| c.truth == "success")
            .count()
            >= 4
    );
    // A pose error at the skill that closes the hand misses the cylinder: a failure class.
    assert!(evaluation.classes.iter().any(|c| c.truth == POSE_ERROR));
    for c in &evaluation.classes {
        assert!(c.correct <= c.executions && c.executions > 0);
        assert!((c.rate - c.correct as f64 / c.executions as f64).abs() < 1e-12);
    }
    let total: usize = evaluation.confusion.values().flat_map(|m| m.values()).sum();
    assert_eq!(
        total,
        evaluation
            .classes
            .iter()
            .map(|c| c.executions)
            .sum::<usize>()
    );
    assert!((0.0..=1.0).contains(&evaluation.false_alarm_rate));
    assert_eq!(evaluation.novel.len(), 1);
    // Determinism.
    let (again, _) = evaluate(&scene, &protocol).expect("evaluates");
    assert_eq!(again, evaluation);
}
