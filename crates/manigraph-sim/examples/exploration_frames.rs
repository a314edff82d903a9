//! Runs a task's teacher for its first STEPS steps, explores where it stopped as the replay
//! does (the wrist force at the end fed forward), and writes the exploration's fingertip
//! frames as arrays — `electrodes` (frames × fingertips × 19), `pdc`, `pac` (× 22) — with
//! the fingertips' rest (the first 20 frames of the execution), the control period and the
//! tactile signature `TactileSignature::from_exploration` makes of them, as JSON: the
//! Python bindings' tests check `manigraph.tactile_signature` against it.
//!
//! `cargo run --release -p manigraph-sim --example exploration_frames -- TASK STEPS SEED OUT.json`
use manigraph::explore::{Exploration, TactileSignature, TipRest};
use manigraph::robot::Robot;
use manigraph_sim::execution::run_steps;
use manigraph_sim::scene::Scene;
use nalgebra::Vector3;
use serde_json::json;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, task, steps, seed, out] = args.as_slice() else {
        return Err("usage: exploration_frames TASK STEPS SEED OUT.json".into());
    };
    let scene = Scene::load(task)?;
    let (mut robot, frames) = run_steps(&scene, seed.parse()?, None, steps.parse()?)
        .ok_or("the scene cannot be drawn")?;
    let end = frames.last().ok_or("no frames")?;
    let home = end.world_from_tool;
    let wrench = Vector3::new(end.wrench[0], end.wrench[1], end.wrench[2]);
    let force = -(home.rotation * wrench);
    let exploration = Exploration::default();
    let explored = match exploration.run(&mut robot, &home, force) {
        Ok(f) => f,
        Err(never) => match never {},
    };
    let rest = TipRest::from_frames(&frames[..20.min(frames.len())]);
    let period = robot.period();
    let signature = TactileSignature::from_exploration(&exploration, period, &explored, &rest)
        .ok_or("the exploration's frames make no signature")?;
    let per_tip = |f: &dyn Fn(&manigraph::robot::BioTacFrame) -> serde_json::Value| {
        explored
            .iter()
            .map(|frame| frame.fingertips.iter().map(f).collect::<Vec<_>>())
            .collect::<Vec<_>>()
    };
    let dump = json!({
        "period": period,
        "electrodes": per_tip(&|b| json!(b.electrodes)),
        "pdc": per_tip(&|b| json!(b.pdc)),
        "pac": per_tip(&|b| json!(b.pac)),
        "rest_electrodes": rest.iter().map(|r| r.electrodes.to_vec()).collect::<Vec<_>>(),
        "rest_pdc": rest.iter().map(|r| r.pdc).collect::<Vec<_>>(),
        "signature": signature.values,
    });
    std::fs::write(out, serde_json::to_string(&dump)?)?;
    Ok(())
}
