//! `manigraph monitor`: one execution of a saved skill graph on the simulated robot, each
//! skill judged by touch with the saved manipulation graph as it ends, beside the truth as
//! training labelled it (from `exploration.json`, when `manigraph explore` wrote one).

use crate::explore::{read_skill_graph, steps_from_truth};
use anyhow::{Context, Result};
use clap::Args;
use manigraph::manipulation::{Assessment, ManipulationGraph, NovelBy, SUCCESS};
use manigraph_sim::scene::Scene;
use manigraph_sim::training::execute;
use serde::Deserialize;
use serde_json::json;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub(crate) struct MonitorArgs {
    /// A shipped task (grasp, unscrew, peg) or a scene file (JSON): the simulated world.
    #[arg(long)]
    task: String,
    /// The model folder: skill_graph.json (`manigraph learn`) and manipulation_graph.json
    /// (`manigraph explore`).
    #[arg(long)]
    model: PathBuf,
    /// Seed of the execution: traversal, scene, fault.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Inject a failure kind of the scene (e.g. pose_error); by default none.
    #[arg(long)]
    fault: Option<String>,
    /// The demonstrations the skill graph was learned from, for their truth files: needed
    /// to place a fault kind that names a teacher step.
    #[arg(long)]
    demos: Option<PathBuf>,
}

/// Per skill, the contact states its successful training replays ended in, from the
/// `exploration.json` that `manigraph explore` wrote; `None` when there is none (a model
/// written by `manigraph evaluate`).
fn read_success_states(path: &Path) -> Result<Option<BTreeMap<usize, BTreeSet<String>>>> {
    #[derive(Deserialize)]
    struct Exploration {
        success_states: BTreeMap<usize, BTreeSet<String>>,
    }
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let e: Exploration = serde_json::from_str(&text).with_context(|| path.display().to_string())?;
    Ok(Some(e.success_states))
}

pub(crate) fn run_monitor(args: &MonitorArgs) -> Result<()> {
    let scene = Scene::load(&args.task).context("--task")?;
    let (graph, _) = read_skill_graph(&args.model)?;
    let path = args.model.join("manipulation_graph.json");
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "{}: cannot read (train one with `manigraph explore --task {} --model {}`)",
            path.display(),
            args.task,
            args.model.display()
        )
    })?;
    let manipulation =
        ManipulationGraph::from_json(&text).with_context(|| path.display().to_string())?;
    let success_states = read_success_states(&args.model.join("exploration.json"))?;
    let steps = steps_from_truth(&graph, args.demos.as_deref())?;
    let context = if args.fault.is_some() && args.demos.is_none() {
        "--fault (a kind that names teacher steps needs --demos DIR)"
    } else {
        "executing the skill graph"
    };
    let executed = execute(
        &scene,
        &graph,
        steps.as_ref(),
        args.fault.as_deref(),
        args.seed,
    )
    .context(context)?;
    let Some(executed) = executed else {
        anyhow::bail!(
            "--fault {}: no draw of it made the task fail at seed {}; try another seed",
            args.fault.as_deref().unwrap_or_default(),
            args.seed
        );
    };
    let skills: Vec<serde_json::Value> = executed
        .skills
        .iter()
        .map(|s| {
            let contact_state = s.contact_state.map(|c| c.to_string());
            // The truth as training labels it: a success where the skill ended in a contact
            // state its successful replays ended in, else that contact state.
            let truth = match (&contact_state, &success_states) {
                (Some(state), Some(known)) => Some(
                    if known.get(&s.skill).is_some_and(|k| k.contains(state)) {
                        SUCCESS.to_owned()
                    } else {
                        state.clone()
                    },
                ),
                _ => None,
            };
            let Some(signature) = &s.signature else {
                return json!({"skill": s.skill, "verdict": null, "truth": truth, "contact_state": contact_state});
            };
            let assessment = manipulation.monitor(s.skill, signature, s.stop.as_ref());
            let (mode, score, novel_by) = match &assessment {
                Assessment::Success { mode } | Assessment::KnownFailure { mode, .. } => {
                    (Some(*mode), None, None)
                }
                Assessment::Novel { mode, score, by } => (
                    *mode,
                    score.is_finite().then_some(*score),
                    Some(match by {
                        NovelBy::Touch => "touch",
                        NovelBy::Stop => "stop",
                    }),
                ),
            };
            json!({
                "skill": s.skill,
                "verdict": assessment.label(),
                "mode": mode,
                "novelty_score": score,
                "novel_by": novel_by,
                "stop_mm": s.stop.map(|stop| stop.mm),
                "truth": truth,
                "contact_state": contact_state,
            })
        })
        .collect();
    let report = json!({
        "task": scene.name,
        "seed": args.seed,
        "fault": args.fault,
        "task_success": executed.success,
        "skills": skills,
    });
    println!("{}", serde_json::to_string_pretty(&report)?);
    Ok(())
}
