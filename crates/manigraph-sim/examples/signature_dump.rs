//! Runs the evaluation of a task and writes its training and test observations — skill,
//! ground truth, mode (training only) and tactile signature — and the failed executions
//! drawn for the novelty test only, as JSON, for looking at which signature values tell the
//! contact states apart:
//! `cargo run --release -p manigraph-sim --example signature_dump -- TASK SEED OUT.json
//! [EVAL.json]` (the evaluation's scores, as `manigraph evaluate` writes them, too).
use manigraph_sim::evaluate::{Protocol, evaluate};
use manigraph_sim::scene::Scene;
use serde_json::json;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (task, seed, out, scores) = match args.as_slice() {
        [_, task, seed, out] => (task, seed, out, None),
        [_, task, seed, out, scores] => (task, seed, out, Some(scores)),
        _ => return Err("usage: signature_dump TASK SEED OUT.json [EVAL.json]".into()),
    };
    let scene = Scene::load(task)?;
    let protocol = Protocol::for_task(&scene.name, 20, 20, seed.parse()?);
    let (evaluation, models) = evaluate(&scene, &protocol)?;
    if let Some(path) = scores {
        std::fs::write(path, serde_json::to_string_pretty(&evaluation)?)?;
    }
    let labels = models.manipulation.modes.labels();
    let row = |o: &manigraph::manipulation::Observation, mode: Option<usize>| json!({"skill": o.skill, "truth": o.outcome, "mode": mode, "values": o.signature.values, "stop": o.stop.map(|s| s.mm)});
    let training: Vec<_> = models
        .training
        .iter()
        .zip(labels)
        .map(|(o, &m)| row(o, Some(m)))
        .collect();
    let tested: Vec<_> = models.tested.iter().map(|o| row(o, None)).collect();
    let drawn: Vec<_> = models.drawn.iter().map(|o| row(o, None)).collect();
    std::fs::write(
        out,
        serde_json::to_string(&json!({"training": training, "tested": tested, "drawn": drawn}))?,
    )?;
    Ok(())
}
