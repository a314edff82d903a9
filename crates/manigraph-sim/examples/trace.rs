//! Prints the tool and tip state of one failed execution at a few times.
use manigraph_sim::execution::execute;
use manigraph_sim::scene::Scene;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scene = Scene::load(&args[1])?;
    let kind = (args[2] != "demo").then_some(args[2].as_str());
    let e = execute(&scene, args[3].parse()?, kind).ok_or("kind")?;
    println!(
        "outcome {} measure {:.4}",
        e.truth.outcome, e.truth.outcome_measure
    );
    for p in &e.truth.primitives {
        println!("{} [{:.2}, {:.2})", p.name, p.start, p.end);
    }
    let pose = e
        .recording
        .streams
        .iter()
        .find(|s| s.name == "tool/pose")
        .ok_or("pose")?;
    let wrench = e
        .recording
        .streams
        .iter()
        .find(|s| s.name == "wrist/wrench")
        .ok_or("w")?;
    let step: usize = args.get(4).map_or(Ok(20), |s| s.parse())?;
    for i in (0..pose.times.len()).step_by(step) {
        let p = pose.row(i);
        let w = wrench.row(i);
        println!(
            "t={:.2} p=({:.4},{:.4},{:.4}) f=({:.2},{:.2},{:.2}) mz={:.3}",
            pose.times[i], p[0], p[1], p[2], w[0], w[1], w[2], w[5]
        );
    }
    println!("{:?}", e.truth.object_position);
    Ok(())
}
