//! Learns a task's skill graph from simulated demonstrations, replays sampled traversals on
//! fresh draws of the scene and reports how many the simulator judges successful:
//! `cargo run --release -p manigraph-sim --example replay_probe -- TASK DEMOS REPLAYS [SEED]`;
//! `FAULT=STEP,DX,DY` displaces the goal of that traversal step (m, task frame); `STATES=1` prints the
//! simulator's contact state at the end of each skill.
use manigraph::replay::Replay;
use manigraph::skills::{DemoSegmentation, SkillGraphParams};
use manigraph_sim::execution::{derive_seed, judge, run_steps, simulate};
use manigraph_sim::scene::Scene;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scene = Scene::load(args.get(1).map_or("grasp", String::as_str))?;
    let demos: usize = args.get(2).map_or(Ok(8), |s| s.parse())?;
    let replays: u64 = args.get(3).map_or(Ok(5), |s| s.parse())?;
    let seed: u64 = args.get(4).map_or(Ok(4242), |s| s.parse())?;
    let executions = simulate(&scene, demos, 0, seed)?;
    let segmented = executions
        .iter()
        .map(|e| DemoSegmentation::default().segment(&e.name, &e.recording))
        .collect::<Result<Vec<_>, _>>()?;
    let graph = SkillGraphParams::default().learn(&segmented)?;
    for n in &graph.nodes {
        println!(
            "skill {}: goal {:?} aperture {:?} force {:?} {:.2} s",
            n.id,
            n.goal_pose.position.map(|x| (x * 1000.0).round() / 1000.0),
            n.goal_aperture.map(|a| (a * 1000.0).round() / 1000.0),
            n.goal_wrench.as_ref().map(|w| w.mean[..3]
                .iter()
                .map(|f| (f * 10.0).round() / 10.0)
                .collect::<Vec<_>>()),
            n.duration
        );
    }
    let mut ok = 0;
    for r in 0..replays {
        let s = derive_seed(seed, &[99, r]);
        let traversal = graph.sample_traversal(s, 20);
        let Some((mut robot, _)) = run_steps(&scene, s, None, 0) else {
            return Err("no scene".into());
        };
        // `FAULT=STEP,DX,DY`: a pose error at that step of the traversal.
        let fault = std::env::var("FAULT").ok().and_then(|v| {
            let f: Vec<f64> = v.split(',').filter_map(|x| x.parse().ok()).collect();
            (f.len() == 3).then(|| (f[0] as usize, nalgebra::Vector3::new(f[1], f[2], 0.0)))
        });
        let offsets: Vec<_> = fault.into_iter().collect();
        let runs = Replay::default().run_with_offsets(&mut robot, &graph, &traversal, &offsets)?;
        let (success, measure) = judge(&scene, &robot);
        ok += usize::from(success);
        println!(
            "replay {r}: traversal {traversal:?}, {} skills run, success {success} ({measure:.3})",
            runs.len()
        );
        if std::env::var("STATES").is_ok() {
            for run in &runs {
                let end = run.frames.last().map_or(0.0, |f| f.time);
                let state = robot.contact_state_at(end);
                let state = state.map_or("-".to_owned(), |s| s.to_string());
                println!("  skill {} ends {end:.2} s: {state}", run.skill);
            }
        }
    }
    println!("{ok} of {replays} replays succeeded");
    Ok(())
}
