//! How often each kind of execution of a scene succeeds, before any redrawing: the
//! teacher's own success rate and how often each injected failure really fails.
use manigraph_sim::execution::execute;
use manigraph_sim::scene::Scene;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scene = Scene::load(args.get(1).map_or("grasp", |s| s.as_str()))?;
    let n: u64 = args.get(2).map_or(Ok(20), |s| s.parse())?;
    let mut kinds: Vec<Option<String>> = vec![None];
    kinds.extend(scene.failures.iter().map(|f| Some(f.kind.clone())));
    for kind in kinds {
        let mut ok = 0;
        let mut duration = 0.0;
        for seed in 0..n {
            let e = execute(&scene, 1000 + seed, kind.as_deref()).ok_or("kind")?;
            ok += usize::from(e.truth.outcome == "success");
            duration += e.truth.primitives.last().map_or(0.0, |p| p.end);
        }
        println!(
            "{:<16} succeeded {ok}/{n}, mean duration {:.1} s",
            kind.as_deref().unwrap_or("demonstration"),
            duration / n as f64
        );
    }
    Ok(())
}
