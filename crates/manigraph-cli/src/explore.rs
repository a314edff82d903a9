//! `manigraph explore`: replay a learned skill graph on the simulated robot with
//! exploratory movements, successful and with injected faults, and learn the contact modes
//! and the manipulation graph from the tactile responses.

use anyhow::{Context, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use manigraph::io::write_atomic;
use manigraph::skills::SkillGraph;
use manigraph_sim::output::read_primitives;
use manigraph_sim::scene::Scene;
use manigraph_sim::teacher::PrimitiveInterval;
use manigraph_sim::training::{ExploreProtocol, StepSkills, explore, skills_of_steps};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub(crate) struct ExploreArgs {
    /// A shipped task (grasp, unscrew, peg) or a scene file (JSON): the simulated world.
    #[arg(long)]
    task: String,
    /// The model folder: skill_graph.json is read from it (`manigraph learn --out`),
    /// manipulation_graph.json/.dot and exploration.json are written into it.
    #[arg(long)]
    model: PathBuf,
    /// Seed of every draw: traversals, scenes, faults.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The demonstrations the skill graph was learned from (simulator output or its
    /// demos/), for their NAME.truth.json: the teacher's steps, which place the failure
    /// kinds that skip or displace a step. Without it those kinds are left out.
    #[arg(long)]
    demos: Option<PathBuf>,
    /// Successful traversals of the skill graph, sampled by edge strength (the paper: 10).
    #[arg(long, default_value_t = 10)]
    traversals: usize,
    /// Failed executions per fault kind and site where failures occur (the paper: 10).
    #[arg(long, default_value_t = 10)]
    failures: usize,
}

/// `exploration.json`: what the manipulation graph was trained on.
#[derive(Serialize)]
struct ExplorationJson<'a> {
    schema_version: u32,
    task: &'a str,
    seed: u64,
    /// Sampled successful traversals, and how many of them succeeded.
    traversals: usize,
    successful_traversals: usize,
    failures_per_site: usize,
    /// The traversal faults were injected into (skill ids).
    chain: &'a [usize],
    /// Per failure kind: where it did harm and what it led to.
    faults: Vec<FaultJson<'a>>,
    /// Kinds that name teacher steps, left out for want of `--demos`.
    unplaced: &'a [String],
    /// Per skill, the contact states its successful replays ended in.
    success_states: BTreeMap<usize, Vec<String>>,
    training_observations: usize,
    modes: usize,
}

/// One failure kind in `exploration.json`: the training half of a
/// [`manigraph_sim::training::FaultSummary`].
#[derive(Serialize)]
struct FaultJson<'a> {
    kind: &'a str,
    steps: &'a [usize],
    training: usize,
    unobserved: usize,
    outcomes: &'a BTreeMap<String, usize>,
}

/// The map from teacher steps to the graph's skills, from the truth files beside the
/// demonstrations in `dir` (its `demos/` when it has one; `--demos`); `None` without one.
pub(crate) fn steps_from_truth(
    graph: &SkillGraph,
    dir: Option<&Path>,
) -> Result<Option<StepSkills>> {
    let Some(dir) = dir else {
        return Ok(None);
    };
    let dir = if dir.join("demos").is_dir() {
        dir.join("demos")
    } else {
        dir.to_path_buf()
    };
    let mut truths: BTreeMap<&str, Vec<PrimitiveInterval>> = BTreeMap::new();
    for (id, _) in &graph.demos {
        let path = dir.join(format!("{id}.truth.json"));
        if !path.is_file() {
            bail!(
                "--demos: {} is missing: the skill graph was learned from demonstration {id:?}, whose truth file should be there",
                path.display()
            );
        }
        truths.insert(id, read_primitives(&path).context("--demos")?);
    }
    Ok(Some(skills_of_steps(graph, |id| {
        truths.get(id).map(Vec::as_slice)
    })))
}

/// `model/skill_graph.json` and its path.
pub(crate) fn read_skill_graph(model: &Path) -> Result<(SkillGraph, PathBuf)> {
    let path = model.join("skill_graph.json");
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "{}: cannot read (learn one with `manigraph learn DIR --out {}`)",
            path.display(),
            model.display()
        )
    })?;
    let graph = SkillGraph::from_json(&text).with_context(|| path.display().to_string())?;
    Ok((graph, path))
}

pub(crate) fn run_explore(args: &ExploreArgs) -> Result<()> {
    if args.traversals == 0 {
        bail!(
            "--traversals: at least 1 successful traversal is needed to know what success feels like"
        );
    }
    let scene = Scene::load(&args.task).context("--task")?;
    let (graph, graph_path) = read_skill_graph(&args.model)?;
    let steps = steps_from_truth(&graph, args.demos.as_deref())?;
    let protocol = ExploreProtocol {
        traversals: args.traversals,
        failures: args.failures,
        seed: args.seed,
    };
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template("[{elapsed_precise}] {spinner} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    let explored = explore(&scene, &graph, steps.as_ref(), &protocol, &mut |stage| {
        bar.set_message(stage.to_owned());
        bar.tick();
    })
    .with_context(|| format!("exploring {} with {}", scene.name, graph_path.display()))?;
    bar.finish_and_clear();
    let summary = ExplorationJson {
        schema_version: 1,
        task: &scene.name,
        seed: args.seed,
        traversals: args.traversals,
        successful_traversals: explored.successes,
        failures_per_site: args.failures,
        chain: &explored.chain,
        faults: explored
            .faults
            .iter()
            .map(|f| FaultJson {
                kind: &f.kind,
                steps: &f.steps,
                training: f.training,
                unobserved: f.unobserved,
                outcomes: &f.outcomes,
            })
            .collect(),
        unplaced: &explored.unplaced,
        success_states: explored
            .success_states
            .iter()
            .map(|(skill, states)| (*skill, states.iter().map(|s| s.to_string()).collect()))
            .collect(),
        training_observations: explored.training.len(),
        modes: explored.manipulation.modes.n_modes(),
    };
    let files = [
        ("manipulation_graph.json", explored.manipulation.to_json()?),
        ("manipulation_graph.dot", explored.manipulation.to_dot()),
        ("exploration.json", serde_json::to_string_pretty(&summary)?),
    ];
    for (name, text) in files {
        let path = args.model.join(name);
        write_atomic(&path, text.as_bytes())
            .with_context(|| format!("{}: cannot write", path.display()))?;
    }
    let failed: usize = explored.faults.iter().map(|f| f.training).sum();
    println!(
        "{}: {} of {} traversals succeeded, {} failed executions; {} contact modes, {} states; wrote manipulation_graph.json, manipulation_graph.dot and exploration.json to {}",
        scene.name,
        explored.successes,
        args.traversals,
        failed,
        explored.manipulation.modes.n_modes(),
        explored.manipulation.states.len(),
        args.model.display()
    );
    if !explored.unplaced.is_empty() {
        eprintln!(
            "note: failure kinds naming teacher steps were not injected ({}); give --demos DIR with the demonstrations' truth files to place them",
            explored.unplaced.join(", ")
        );
    }
    Ok(())
}
