//! The whole pipeline on a small simulated grasp: every class scored, the numbers
//! consistent with each other, and the same seed giving the same evaluation on one thread
//! or many.

use manigraph_sim::evaluate::{Protocol, evaluate};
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
        novelty_executions: 4,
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
    // Faults make some skill end in a contact state never seen in successes: a failure
    // class named by that state.
    let failures: Vec<&str> = evaluation
        .classes
        .iter()
        .filter(|c| c.truth != "success")
        .map(|c| c.truth.as_str())
        .collect();
    assert!(!failures.is_empty(), "{evaluation:?}");
    assert!(failures.iter().all(|t| t.contains("; ")), "{failures:?}");
    // Every kind of the scene is reported; a pose error of the closing skill does harm.
    let kinds: Vec<&str> = evaluation.faults.iter().map(|f| f.kind.as_str()).collect();
    let scene_kinds: Vec<&str> = scene.failures.iter().map(|f| f.kind.as_str()).collect();
    assert_eq!(kinds, scene_kinds);
    let pose = &evaluation.faults[0];
    assert!(pose.training > 0 && !pose.steps.is_empty(), "{pose:?}");
    // Every kind does harm: the missed grasp's descent 6 cm too high stays through the
    // close that follows (it is not undone by the close's own goal), so the fingers close
    // above the cylinder.
    for f in &evaluation.faults {
        assert!(f.training > 0, "{f:?}");
    }
    let missed = evaluation
        .faults
        .iter()
        .find(|f| f.kind == "missed_grasp")
        .expect("the scene's missed grasp");
    assert!(missed.steps.len() >= 2, "{missed:?}");
    // Each failure class a kind caused is one of the outcomes it reports.
    for f in &evaluation.faults {
        for o in f.outcomes.keys() {
            assert!(o.starts_with("skill "), "{o}");
        }
    }
    for c in &evaluation.classes {
        assert!(c.correct <= c.executions && c.executions > 0);
        assert!(c.flagged <= c.executions);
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
    // The false alarms are the success classes' flagged executions.
    let (flagged, successes) = evaluation
        .classes
        .iter()
        .filter(|c| c.truth == "success")
        .fold((0, 0), |(f, n), c| (f + c.flagged, n + c.executions));
    assert!((evaluation.false_alarm_rate - flagged as f64 / successes as f64).abs() < 1e-12);
    // Novelty is scored for failure classes seen in training, on their failed test
    // executions and on those drawn for the test when these were fewer than 4.
    for n in &evaluation.novel {
        let tested: usize = evaluation
            .classes
            .iter()
            .filter(|c| c.truth == n.held_out)
            .map(|c| c.executions)
            .sum();
        assert_eq!(n.executions, tested + n.drawn, "{n:?}");
        assert!(n.drawn == 0 || n.executions <= 4, "{n:?}");
        assert!(n.detected <= n.executions && n.executions > 0);
        // Every held-out execution got one label; the novel ones are the detected.
        assert_eq!(n.labels.values().sum::<usize>(), n.executions, "{n:?}");
        assert_eq!(n.labels.get("novel").copied().unwrap_or(0), n.detected);
        assert!(!n.labels.contains_key(n.held_out.as_str()), "{n:?}");
    }
    // Three faulty tests reach no class 4 times: every class wants more, and the draws
    // made for it are counted with their kinds.
    let drawn: usize = evaluation.novel.iter().map(|n| n.drawn).sum();
    assert!(drawn > 0, "{:?}", evaluation.novel);
    assert!(evaluation.faults.iter().map(|f| f.novelty).sum::<usize>() >= drawn);
    // Each fault kind held out in turn is scored on its failed test executions only: at
    // most one per failed test observation, every kind a scene kind, each once.
    let failed_tests: usize = evaluation
        .classes
        .iter()
        .filter(|c| c.truth != "success")
        .map(|c| c.executions)
        .sum();
    let by_kind: usize = evaluation.novel_kinds.iter().map(|n| n.executions).sum();
    assert!(
        by_kind > 0 && by_kind <= failed_tests,
        "{:?}",
        evaluation.novel_kinds
    );
    let mut held: Vec<&str> = Vec::new();
    for n in &evaluation.novel_kinds {
        assert!(scene_kinds.contains(&n.held_out.as_str()), "{n:?}");
        assert!(!held.contains(&n.held_out.as_str()), "{n:?}");
        held.push(&n.held_out);
        assert_eq!(n.drawn, 0);
        assert!(n.detected <= n.executions && n.executions > 0);
        assert_eq!(n.labels.values().sum::<usize>(), n.executions, "{n:?}");
        assert_eq!(n.labels.get("novel").copied().unwrap_or(0), n.detected);
        let test = evaluation.faults.iter().find(|f| f.kind == n.held_out);
        assert!(test.is_some_and(|f| n.executions <= f.test), "{n:?}");
    }
    // The models keep what was trained and tested: one training observation per mode
    // label, one test observation per scored execution, one draw per execution drawn.
    assert_eq!(
        models.training.len(),
        models.manipulation.modes.labels().len()
    );
    assert_eq!(models.tested.len(), total);
    for c in &evaluation.classes {
        let n = models
            .tested
            .iter()
            .filter(|o| o.skill == c.skill && o.outcome == c.truth)
            .count();
        assert_eq!(n, c.executions, "{c:?}");
    }
    assert_eq!(models.drawn.len(), drawn);
    // Determinism, on any number of threads: the replays run side by side on rayon's
    // pool (as many threads as cores), and here one after the other.
    let (again, _) = evaluate(&scene, &protocol).expect("evaluates");
    assert_eq!(again, evaluation);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool of one thread");
    let (in_turn, in_turn_models) = one.install(|| evaluate(&scene, &protocol).expect("evaluates"));
    assert_eq!(in_turn, evaluation);
    assert_eq!(in_turn_models.tested, models.tested);
    assert_eq!(in_turn_models.drawn, models.drawn);
}

/// A skipped insertion leaves the screwdriver where it hovered: the twist after it turns
/// in the air (as the teacher's relative twist does), not down at the seated goal.
#[test]
fn a_twist_after_a_skipped_insertion_turns_in_the_air() {
    let scene = Scene::load("unscrew").expect("builtin");
    let protocol = Protocol {
        demos: 6,
        training_traversals: 3,
        training_failures: 3,
        test_successes: 1,
        test_failures: 3,
        novelty_executions: 0,
        seed: 8,
    };
    let (evaluation, _) = evaluate(&scene, &protocol).expect("evaluates");
    let skipped = evaluation
        .faults
        .iter()
        .find(|f| f.kind == "no_insertion")
        .expect("the scene's skipped insertion");
    assert!(skipped.training > 0, "{skipped:?}");
    // The tool touches nothing where the failure is seen.
    assert!(
        skipped.outcomes.keys().all(|o| o.contains(": none;")),
        "{skipped:?}"
    );
}
