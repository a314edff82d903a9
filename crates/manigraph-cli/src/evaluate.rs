//! `manigraph evaluate`: the whole pipeline on fresh simulated data, scored.

use anyhow::{Context, Result};
use clap::Args;
use manigraph::io::write_atomic;
use manigraph_sim::evaluate::{Models, Protocol, evaluate};
use manigraph_sim::scene::Scene;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub(crate) struct EvaluateArgs {
    /// A shipped task (grasp, unscrew, peg) or a scene file (JSON).
    #[arg(long)]
    task: String,
    /// Successful test executions.
    #[arg(long, default_value_t = 20)]
    successes: usize,
    /// Test executions with an injected failure.
    #[arg(long, default_value_t = 20)]
    failures: usize,
    /// Seed of every draw.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Where to write the scores (JSON).
    #[arg(long)]
    out: PathBuf,
    /// Keep the learned models here (skill_graph.json/.dot, manipulation_graph.json/.dot).
    #[arg(long)]
    model_dir: Option<PathBuf>,
    /// Demonstrations; by default the paper's count (grasp 15, unscrew 10, peg 20; 10 for
    /// a scene file).
    #[arg(long)]
    demos: Option<usize>,
    /// Successful training traversals of the skill graph (the paper: 10).
    #[arg(long, default_value_t = 10)]
    training_traversals: usize,
    /// Failed training executions per fault kind and site where failures occur (the
    /// paper: 10).
    #[arg(long, default_value_t = 10)]
    training_failures: usize,
}

/// Writes `skill_graph.json`, `skill_graph.dot`, `manipulation_graph.json` and
/// `manipulation_graph.dot` into `dir` (created if missing), each atomically.
pub(crate) fn write_models(dir: &Path, models: &Models) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
    let files = [
        ("skill_graph.json", models.skills.to_json()?),
        ("skill_graph.dot", models.skills.to_dot()),
        ("manipulation_graph.json", models.manipulation.to_json()?),
        ("manipulation_graph.dot", models.manipulation.to_dot()),
    ];
    for (name, text) in files {
        let path = dir.join(name);
        write_atomic(&path, text.as_bytes())
            .with_context(|| format!("{}: cannot write", path.display()))?;
    }
    Ok(())
}

pub(crate) fn run_evaluate(args: &EvaluateArgs) -> Result<()> {
    let scene = Scene::load(&args.task).context("--task")?;
    let mut protocol = Protocol::for_task(&scene.name, args.successes, args.failures, args.seed);
    if let Some(demos) = args.demos {
        anyhow::ensure!(demos > 0, "--demos: at least 1 demonstration is needed");
        protocol.demos = demos;
    }
    protocol.training_traversals = args.training_traversals;
    protocol.training_failures = args.training_failures;
    let (evaluation, models) = evaluate(&scene, &protocol)?;
    if let Some(dir) = &args.model_dir {
        write_models(dir, &models)?;
    }
    let text = serde_json::to_string_pretty(&evaluation)?;
    write_atomic(&args.out, text.as_bytes())
        .with_context(|| format!("{}: cannot write", args.out.display()))?;
    println!(
        "{}: {} skills, {} modes; overall rate {:.3} over {} classes, false alarms {:.3}, held-out failure classes found novel {}, held-out fault kinds {}; wrote {}",
        evaluation.task,
        evaluation.skills,
        evaluation.modes,
        evaluation.overall_rate,
        evaluation.classes.len(),
        evaluation.false_alarm_rate,
        evaluation
            .novel
            .iter()
            .map(|n| format!("{}/{}", n.detected, n.executions))
            .collect::<Vec<_>>()
            .join(" "),
        evaluation
            .novel_kinds
            .iter()
            .map(|n| format!("{} {}/{}", n.held_out, n.detected, n.executions))
            .collect::<Vec<_>>()
            .join(", "),
        args.out.display()
    );
    Ok(())
}
