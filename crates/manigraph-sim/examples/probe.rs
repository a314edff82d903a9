//! Runs executions of a scene and prints their outcomes and primitive intervals.
use manigraph_sim::execution::{simulate_failure_kind, simulate_one};
use manigraph_sim::scene::Scene;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scene = Scene::load(args.get(1).map_or("grasp", |s| s.as_str()))?;
    let n: usize = args.get(2).map_or(Ok(3), |s| s.parse())?;
    let kind = args.get(3);
    for i in 0..n {
        let e = match kind {
            Some(k) => simulate_failure_kind(&scene, k, i as u64).ok_or("no such kind")??,
            None => simulate_one(&scene, 7, i, false)?,
        };
        let t = &e.truth;
        println!(
            "{} outcome={} measure={:.4} friction={:.2}",
            e.name, t.outcome, t.outcome_measure, t.friction
        );
        for p in &t.primitives {
            print!("  {}[{:.2},{:.2})", p.name, p.start, p.end);
        }
        println!();
        for c in &t.contacts {
            print!("  {}:{:.2}-{:.2}", c.pair, c.start, c.end);
        }
        println!();
    }
    Ok(())
}
