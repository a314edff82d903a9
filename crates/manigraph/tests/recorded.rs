//! Executions as a robot driver records them, and back: frames, skill events, and what the
//! monitor takes from them.

use manigraph::explore::{ArmStop, Exploration};
use manigraph::replay::{SKILL_EVENTS, SkillRun, monitored};
use manigraph::robot::recorded::{frames_from_recording, frames_to_recording};
use manigraph::robot::{BioTacFrame, ELECTRODES, HandState, PAC_PER_FRAME, SensorFrame};
use manigraph::signals::{Recording, Stream};
use nalgebra::Isometry3;

/// Frame `i` (at (i + 1) × 10 ms): the tool 1 mm further along x each frame, two
/// fingertips, tip 1 pressing harder from frame 57 (the second skill) on.
fn frame(i: usize) -> SensorFrame {
    let tip = |pressed: u16| BioTacFrame {
        electrodes: std::array::from_fn(|k| 3000 - pressed - k as u16),
        pdc: 2400 + pressed,
        tac: 2000,
        tdc: 2100,
        pac: std::array::from_fn(|k| 2048 + ((i * PAC_PER_FRAME + k) % 7) as u16),
    };
    SensorFrame {
        time: 0.01 * (i + 1) as f64,
        world_from_tool: Isometry3::translation(0.001 * i as f64, 0.0, 0.3),
        world_from_object: Some(Isometry3::translation(0.5, 0.0, 0.05)),
        wrench: [0.0, 0.0, -0.1 * i as f64, 0.0, 0.0, 0.0],
        hand: HandState {
            aperture: 0.05,
            velocity: 0.0,
        },
        fingertips: vec![tip(0), tip(if i >= 57 { 200 } else { 0 })],
    }
}

/// Two skills of 25 frames of motion, each followed by an exploration of 32 frames (one
/// period out, held, back, held per movement at 10 ms).
fn runs() -> Vec<SkillRun> {
    (0..2)
        .map(|k| {
            let start = 57 * k;
            SkillRun {
                skill: 3 - k,
                frames: (start..start + 25).map(frame).collect(),
                exploration: (start + 25..start + 57).map(frame).collect(),
                goal: Isometry3::translation(0.001 * (start + 26) as f64, 0.0, 0.3),
            }
        })
        .collect()
}

/// The stream of `recording` named `name`, to break.
fn stream<'a>(recording: &'a mut Recording, name: &str) -> &'a mut Stream {
    recording
        .streams
        .iter_mut()
        .find(|s| s.name == name)
        .expect("the stream")
}

fn short_exploration() -> Exploration {
    Exploration {
        move_time: 0.01,
        hold_time: 0.01,
        ..Exploration::default()
    }
}

#[test]
fn frames_come_back_from_their_recording() {
    let frames: Vec<SensorFrame> = (0..40).map(frame).collect();
    let back = frames_from_recording(&frames_to_recording(&frames)).expect("frames");
    assert_eq!(back, frames);
}

#[test]
fn a_replay_comes_back_from_its_recording_and_monitors_alike() {
    let runs = runs();
    let exploration = short_exploration();
    assert_eq!(exploration.frames(0.01), 32);
    let back = SkillRun::from_recording(&SkillRun::to_recording(&runs), 32).expect("runs");
    assert_eq!(back, runs);
    let live = monitored(&runs, &exploration, 0.01);
    assert_eq!(monitored(&back, &exploration, 0.01), live);
    // The stop: the last frame of the motion (x = 24 mm, then 81 mm) against the goal,
    // 2 mm beyond it.
    for m in &live {
        let stop = m.stop.expect("stop");
        assert!(
            stop.distance(&ArmStop {
                mm: [-2.0, 0.0, 0.0]
            }) < 1e-9,
            "{stop:?}"
        );
        assert!(m.signature.is_some());
    }
    // The second skill's exploration pressed tip 1 harder than the rest (the first 20
    // frames): its pressure above rest shows, the first skill's does not.
    let pressure = |k: usize| live[k].signature.as_ref().expect("signature").values[9 + 2];
    assert!(pressure(0).abs() < 1e-12 && (pressure(1) - 2.0).abs() < 1e-12);
}

#[test]
fn broken_recordings_are_refused_naming_the_stream() {
    let good = SkillRun::to_recording(&runs());
    let refused = |change: &dyn Fn(&mut Recording), expected: &str| {
        let mut recording = good.clone();
        change(&mut recording);
        let error = SkillRun::from_recording(&recording, 32).expect_err(expected);
        assert!(
            error.to_string().contains(expected),
            "{error} lacks {expected:?}"
        );
    };
    let without =
        |name: &'static str| move |r: &mut Recording| r.streams.retain(|s| s.name != name);
    refused(&without(SKILL_EVENTS), "manigraph/skills: missing");
    refused(
        &without("tip1/pressure"),
        "tip1/pressure: missing beside tip1/electrodes",
    );
    refused(&without("tool/pose"), "no pose stream");
    // A frame's electrodes lost.
    refused(
        &|r| {
            let s = stream(r, "tip0/electrodes");
            s.times.remove(40);
            s.values.drain(40 * ELECTRODES..41 * ELECTRODES);
        },
        "tip0/electrodes: no sample at 0.41",
    );
    // An object pose that is none.
    refused(
        &|r| {
            let s = stream(r, "object/pose");
            s.channels.truncate(3);
            let rows = s.times.len();
            s.values.truncate(3 * rows);
        },
        "object/pose: not x y z qw qx qy qz",
    );
    // A count that is none.
    refused(
        &|r| {
            stream(r, "tip0/pressure").values[7] = 2400.5;
        },
        "tip0/pressure: at 0.08 s: 2400.5 is not a sensor count",
    );
    // An exploration cut short by the next skill.
    refused(
        &|r| {
            let s = stream(r, SKILL_EVENTS);
            s.times[2] = s.times[1] + 0.1;
        },
        "expected 32",
    );
    // An exploration event for a skill that did not just run.
    refused(
        &|r| {
            let s = stream(r, SKILL_EVENTS);
            s.values[9] = 7.0;
        },
        "event 1: an exploration of skill 7 that did not just run",
    );
}
