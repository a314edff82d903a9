//! Runs a task's teacher for its first STEPS steps (with a failure kind injected if given),
//! explores where it stopped as the replay does (the wrist force at the end fed forward),
//! and prints, movement by movement, the contact state, the wrist force (tool frame, N) and
//! the fingertips' DC pressure change while held out against held back — to see which
//! movements meet resistance in which contact state.
//!
//! `cargo run --release -p manigraph-sim --example explore_probe -- TASK STEPS [SEED] [FAILURE]`
use manigraph::explore::Exploration;
use manigraph::robot::Robot;
use manigraph_sim::execution::run_steps;
use manigraph_sim::scene::Scene;
use nalgebra::Vector3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scene = Scene::load(args.get(1).map_or("peg", String::as_str))?;
    let steps: usize = args.get(2).map_or(Ok(4), |s| s.parse())?;
    let seed: u64 = args.get(3).map_or(Ok(1), |s| s.parse())?;
    let failure = args.get(4).map(String::as_str);
    let (mut robot, frames) = run_steps(&scene, seed, failure, steps).ok_or("no such failure")?;
    let end = frames.last().ok_or("no frames")?;
    let state = robot.contact_state_at(end.time).map(|s| s.to_string());
    let home = end.world_from_tool;
    // The wrist force at the end, in the world frame: what the skill pressed with.
    let wrench = Vector3::new(end.wrench[0], end.wrench[1], end.wrench[2]);
    let force = -(home.rotation * wrench);
    println!("state {state:?}; fed forward {:.1?} N", force.as_slice());
    let exploration = Exploration::default();
    let explored = match exploration.run(&mut robot, &home, force) {
        Ok(f) => f,
        Err(never) => match never {},
    };
    let per = explored.len() / 8;
    let n_move = (exploration.move_time / robot.period()).round() as usize;
    let n_hold = (exploration.hold_time / robot.period()).round() as usize;
    let names = ["+x", "-x", "+y", "-y", "+z", "-z", "+turn", "-turn"];
    for (m, chunk) in explored.chunks_exact(per).enumerate() {
        let out = &chunk[n_move + n_hold - 1];
        let back = &chunk[per - 1];
        let pdc: Vec<i32> = (0..out.fingertips.len())
            .map(|t| i32::from(out.fingertips[t].pdc) - i32::from(back.fingertips[t].pdc))
            .collect();
        println!(
            "{:6} out: F {:6.2} {:6.2} {:6.2}  state {:?}  pdc change {:?}",
            names[m],
            out.wrench[0],
            out.wrench[1],
            out.wrench[2],
            robot.contact_state_at(out.time).map(|s| s.to_string()),
            pdc
        );
    }
    Ok(())
}
