//! Prints, for simulated demonstrations, each segment the skill segmentation finds — its end,
//! the teacher's step 0.05 s before it, its goal position (mm, task frame), force (N), torque
//! (N·m) and DC pressures — so that the goals the skill clustering sees can be compared step
//! by step.
//!
//! `cargo run --release -p manigraph-sim --example goal_probe -- TASK [N] [SEED]`
use manigraph::skills::DemoSegmentation;
use manigraph_sim::execution::simulate;
use manigraph_sim::scene::Scene;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scene = Scene::load(args.get(1).map_or("peg", String::as_str))?;
    let n: usize = args.get(2).map_or(Ok(20), |s| s.parse())?;
    let seed: u64 = args.get(3).map_or(Ok(4242), |s| s.parse())?;
    for demo in simulate(&scene, n, 0, seed)? {
        let segmented = DemoSegmentation::default().segment(&demo.name, &demo.recording)?;
        println!("{}", demo.name);
        for s in &segmented.segments {
            let step = demo
                .truth
                .primitives
                .iter()
                .find(|p| p.start <= s.end - 0.05 && s.end - 0.05 < p.end)
                .map_or("?", |p| p.name.as_str());
            let p = s.goal.position.map(|x| x * 1000.0);
            let w = s.goal_wrench.unwrap_or([f64::NAN; 6]);
            println!(
                "  end {:6.2} {:10} pos {:7.1} {:7.1} {:7.1}  F {:5.1} {:5.1} {:5.1}  M {:6.3} {:6.3} {:6.3}  pdc {:?}",
                s.end,
                step,
                p[0],
                p[1],
                p[2],
                w[0],
                w[1],
                w[2],
                w[3],
                w[4],
                w[5],
                s.goal_pressure
                    .iter()
                    .map(|v| v.round())
                    .collect::<Vec<_>>()
            );
        }
    }
    Ok(())
}
