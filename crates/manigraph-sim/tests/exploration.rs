//! Exploratory movements after a simulated grasp: the tactile signatures of a held
//! cylinder and of fingers that closed on nothing fall into different contact modes, and a
//! contact state never trained on comes out as novel.

use manigraph::explore::{Exploration, TactileSignature, TipRest};
use manigraph::modes::ModeParams;
use manigraph::robot::Robot;
use manigraph_sim::execution::run_steps;
use manigraph_sim::scene::Scene;
use nalgebra::Vector3;

/// The signature of exploring after the grasp's first three steps (reach, descend, close).
fn signature_after_close(scene: &Scene, seed: u64, failure: Option<&str>) -> TactileSignature {
    let (mut robot, frames) = run_steps(scene, seed, failure, 3).expect("failure kind exists");
    let rest = TipRest::from_frames(&frames[..20]);
    let home = frames.last().expect("frames").world_from_tool;
    let explored = match Exploration::default().run(&mut robot, &home, Vector3::zeros()) {
        Ok(f) => f,
        Err(never) => match never {},
    };
    TactileSignature::from_exploration(&Exploration::default(), robot.period(), &explored, &rest)
        .expect("signature")
}

#[test]
fn held_and_missed_grasps_are_different_modes_and_a_slipping_grip_is_novel() {
    let scene = Scene::load("grasp").expect("builtin");
    let held: Vec<_> = (0..20)
        .map(|s| signature_after_close(&scene, 100 + s, None))
        .collect();
    let missed: Vec<_> = (0..20)
        .map(|s| signature_after_close(&scene, 200 + s, Some("missed_grasp")))
        .collect();
    let training: Vec<_> = held.iter().chain(&missed).cloned().collect();
    let modes = ModeParams::default().discover(&training).expect("modes");
    let labels = modes.labels();
    // The held grasps share one mode, which no missed grasp is in (a missed grasp whose
    // fingers answer the movements unlike the others may be an outlier mode of its own).
    assert!(labels[..20].iter().all(|&l| l == labels[0]), "{labels:?}");
    assert!(labels[20..].iter().all(|&l| l != labels[0]), "{labels:?}");
    assert!(modes.n_modes() <= 3, "{labels:?}");
    // Fresh executions of both kinds are recognised, not novel.
    let fresh_held = modes.classify(&signature_after_close(&scene, 300, None));
    assert_eq!(fresh_held.mode, labels[0]);
    assert!(!fresh_held.novel, "{fresh_held:?}");
    let fresh_missed = modes.classify(&signature_after_close(&scene, 301, Some("missed_grasp")));
    assert!(
        labels[20..].contains(&fresh_missed.mode),
        "{fresh_missed:?}"
    );
    assert!(!fresh_missed.novel, "{fresh_missed:?}");
    // A grip at a fifth of its force, never trained on.
    let slipping: Vec<_> = (0..4)
        .map(|s| {
            modes.classify(&signature_after_close(
                &scene,
                400 + s,
                Some("slipping_grasp"),
            ))
        })
        .collect();
    assert!(
        slipping.iter().filter(|v| v.novel).count() >= 3,
        "{slipping:?}"
    );
}

/// The simulator's contact state — the ground truth each replayed skill is judged by — tells
/// a secure grip from a weak one and from a miss, after the teacher closes the hand.
#[test]
fn the_contact_state_after_closing_tells_secure_weak_and_missed_grips_apart() {
    use manigraph_sim::world::{Grip, ObjectContact};
    let scene = Scene::load("grasp").expect("builtin");
    let grip_after_close = |seed: u64, failure: Option<&str>| {
        let (robot, frames) = run_steps(&scene, seed, failure, 3).expect("scene has the kind");
        let t = frames.last().expect("frames").time;
        let state = robot
            .contact_state_at(t)
            .expect("a state after the first step");
        match state.object {
            ObjectContact::Cylinder { grip, lifted } => {
                assert!(!lifted, "{state}");
                (grip, state.pairs[1] && state.pairs[2], state.to_string())
            }
            other => panic!("not a cylinder: {other:?}"),
        }
    };
    for seed in [3, 4] {
        let (grip, both, text) = grip_after_close(seed, None);
        assert_eq!(grip, Grip::Secure, "{text}");
        assert!(both, "{text}");
        assert!(text.contains("held, on table"), "{text}");
        let (weak, both, text) = grip_after_close(seed, Some("slipping_grasp"));
        assert_eq!(weak, Grip::Weak, "{text}");
        assert!(both, "{text}");
        let (missed, both, text) = grip_after_close(seed, Some("missed_grasp"));
        assert_eq!(missed, Grip::None, "{text}");
        assert!(!both, "{text}");
    }
    // Before the first control step there is no state.
    let (robot, _) = run_steps(&scene, 3, None, 0).expect("scene");
    assert!(robot.contact_state_at(-1.0).is_none());
}

/// Where a movement meets resistance shows in the signature: a screwdriver resting on the
/// screw head beside the slot and one hovering 1 cm above it hold the tool alike, but the
/// push along the shaft moves the electrodes only when something stops it.
#[test]
fn a_blade_resting_on_the_head_answers_a_movement_and_one_in_the_air_does_not() {
    use manigraph::explore::VALUES_PER_TIP;
    let scene = Scene::load("unscrew").expect("builtin");
    let explore = |seed: u64, failure: Option<&str>, steps: usize| {
        let (mut robot, frames) = run_steps(&scene, seed, failure, steps).expect("kind exists");
        let end = frames.last().expect("frames");
        let state = robot
            .contact_state_at(end.time)
            .expect("a state")
            .to_string();
        let rest = TipRest::from_frames(&frames[..20]);
        let home = end.world_from_tool;
        let explored = match Exploration::default().run(&mut robot, &home, Vector3::zeros()) {
            Ok(f) => f,
            Err(never) => match never {},
        };
        let signature = TactileSignature::from_exploration(
            &Exploration::default(),
            robot.period(),
            &explored,
            &rest,
        )
        .expect("signature");
        // The electrodes' largest answer to one movement, per fingertip.
        let answers: Vec<f64> = signature
            .values
            .chunks(VALUES_PER_TIP)
            .map(|tip| tip[VALUES_PER_TIP - 1])
            .collect();
        (state, answers)
    };
    for seed in 0..3 {
        let (state, hovering) = explore(seed, None, 1);
        assert!(state.starts_with("none;"), "{state}");
        let (state, resting) = explore(seed, Some("tip_beside_slot"), 2);
        assert_eq!(state, "tool/object; not seated");
        for (air, head) in hovering.iter().zip(&resting) {
            // log10(1 + counts): about 1 count in the air, tens on the head.
            assert!(
                *air < 0.6 && *head > 1.0,
                "seed {seed}: {hovering:?} {resting:?}"
            );
        }
    }
}

/// Movements (of the eight) during whose hold out the tool touches the screw, exploring a
/// blade the insert pressed onto the head beside the slot with `force` fed forward.
fn movements_touching(seed: u64, force: Vector3<f64>) -> usize {
    let scene = Scene::load("unscrew").expect("builtin");
    let (mut robot, frames) =
        run_steps(&scene, seed, Some("tip_beside_slot"), 2).expect("kind exists");
    let home = frames.last().expect("frames").world_from_tool;
    let exploration = Exploration::default();
    let explored = match exploration.run(&mut robot, &home, force) {
        Ok(f) => f,
        Err(never) => match never {},
    };
    let per_movement = explored.len() / 8;
    let (out, hold) = (
        (exploration.move_time / robot.period()).round() as usize,
        (exploration.hold_time / robot.period()).round() as usize,
    );
    explored
        .chunks_exact(per_movement)
        .filter(|m| {
            let held_out = &m[out + hold / 2];
            robot
                .contact_state_at(held_out.time)
                .is_some_and(|s| s.to_string().starts_with("tool/object"))
        })
        .count()
}

/// The insert pressed with 6 N: explored with that press kept on, the blade stays on the
/// head through every movement; by position alone it rests there by micrometres, and half
/// the movements or more lift it off (4, 7 and 4 of 8 at these seeds).
#[test]
fn exploring_with_the_skills_force_keeps_the_contact_it_probes() {
    for seed in 0..3 {
        let pressed = movements_touching(seed, Vector3::new(0.0, 0.0, -6.0));
        let unpressed = movements_touching(seed, Vector3::zeros());
        assert_eq!(pressed, 8, "seed {seed}");
        assert!(unpressed < 8, "seed {seed}: {unpressed}");
    }
}
