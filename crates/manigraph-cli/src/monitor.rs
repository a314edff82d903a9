//! `manigraph monitor`: one execution of a saved skill graph on the simulated robot, each
//! skill judged by touch with the saved manipulation graph as it ends, beside the truth as
//! training labelled it (from `exploration.json`, when `manigraph explore` wrote one); or
//! an execution a robot recorded (`--recording`), judged the same way after the fact.

use crate::explore::{read_skill_graph, steps_from_truth};
use crate::recordings::{RecordingChoice, RecordingFormat, read_recording};
use anyhow::{Context, Result};
use clap::Args;
use manigraph::explore::Exploration;
use manigraph::io::{csv_recording, mcap};
use manigraph::manipulation::{Assessment, ManipulationGraph, SUCCESS};
use manigraph::replay::{Monitored, monitored_recording};
use manigraph_sim::scene::Scene;
use manigraph_sim::training::execute;
use serde::Deserialize;
use serde_json::json;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub(crate) struct MonitorArgs {
    /// A shipped task (grasp, unscrew, peg) or a scene file (JSON): the simulated world.
    #[arg(long, required_unless_present = "recording")]
    task: Option<String>,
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
    /// Write the simulated execution as a robot records it — its frames and the
    /// `manigraph/skills` events (docs/manipulation_graph.md) — to this `.mcap` file, or
    /// to this folder of CSV streams.
    #[arg(long, conflicts_with = "recording")]
    record: Option<PathBuf>,
    /// Monitor a recorded execution instead of simulating one: a recording (an `.mcap`
    /// file, a ROS 1 or ROS 2 bag, a folder of CSV streams, …) with the robot's frames and
    /// the `manigraph/skills` events, as `--record` writes them.
    #[arg(long, conflicts_with_all = ["task", "fault", "demos"])]
    recording: Option<PathBuf>,
    /// The recording's format; inferred when not given.
    #[arg(long, value_enum, requires = "recording")]
    format: Option<RecordingFormat>,
    /// What to read of the recording beyond its own streams (`/tf` frames, topics of other
    /// types, a LeRobot episode): only with --recording.
    #[command(flatten)]
    choice: RecordingChoice,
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

/// The manipulation graph saved in the model folder.
fn read_manipulation_graph(model: &Path, task: &str) -> Result<ManipulationGraph> {
    let path = model.join("manipulation_graph.json");
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "{}: cannot read (train one with `manigraph explore --task {task} --model {}`)",
            path.display(),
            model.display()
        )
    })?;
    ManipulationGraph::from_json(&text).with_context(|| path.display().to_string())
}

/// The monitor's verdict on one executed skill, as printed.
fn verdict(manipulation: &ManipulationGraph, m: &Monitored) -> serde_json::Value {
    let Some(signature) = &m.signature else {
        return json!({"skill": m.skill, "verdict": null});
    };
    let assessment = manipulation.monitor(m.skill, signature, m.stop.as_ref());
    let (mode, score, novel_by) = match &assessment {
        Assessment::Success { mode } | Assessment::KnownFailure { mode, .. } => {
            (Some(*mode), None, None)
        }
        Assessment::Novel { mode, score, by } => {
            (*mode, score.is_finite().then_some(*score), Some(by.name()))
        }
    };
    json!({
        "skill": m.skill,
        "verdict": assessment.label(),
        "mode": mode,
        "novelty_score": score,
        "novel_by": novel_by,
        "stop_mm": m.stop.map(|stop| stop.mm),
    })
}

pub(crate) fn run_monitor(args: &MonitorArgs) -> Result<()> {
    match (&args.recording, &args.task) {
        (Some(path), _) => monitor_recording(args, path),
        (None, Some(_)) if !args.choice.is_empty() => anyhow::bail!(
            "--episode, --column-kind, --task-index, --tf-tool, --tf-object, --tf-base, --ros-topic, --stamps and --joint-fields choose what to read of a --recording"
        ),
        (None, Some(task)) => monitor_simulated(args, task),
        (None, None) => anyhow::bail!("give --task or --recording"),
    }
}

/// Monitors the execution recorded at `path`.
fn monitor_recording(args: &MonitorArgs, path: &Path) -> Result<()> {
    let (graph, _) = read_skill_graph(&args.model)?;
    let manipulation = read_manipulation_graph(&args.model, "TASK")?;
    let recorded = read_recording(path, args.format, &args.choice).context("--recording")?;
    let skills = monitored_recording(&recorded, &Exploration::default())
        .with_context(|| path.display().to_string())?;
    if let Some(m) = skills.iter().find(|m| m.skill >= graph.nodes.len()) {
        anyhow::bail!(
            "{}: the recording names skill {}, the model's skill graph has {}",
            path.display(),
            m.skill,
            graph.nodes.len()
        );
    }
    let skills: Vec<serde_json::Value> = skills.iter().map(|m| verdict(&manipulation, m)).collect();
    let report = json!({"recording": path.display().to_string(), "skills": skills});
    println!("{}", serde_json::to_string_pretty(&report)?);
    Ok(())
}

/// Executes the skill graph once on the simulated `task` and monitors it.
fn monitor_simulated(args: &MonitorArgs, task: &str) -> Result<()> {
    let scene = Scene::load(task).context("--task")?;
    let (graph, _) = read_skill_graph(&args.model)?;
    let manipulation = read_manipulation_graph(&args.model, task)?;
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
    if let (Some(out), Some(recorded)) = (&args.record, &executed.recording) {
        if out
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
        {
            mcap::write(out, recorded).context("--record")?;
        } else {
            csv_recording::write_dir(out, recorded)
                .with_context(|| format!("--record {}: cannot write", out.display()))?;
        }
    }
    let skills: Vec<serde_json::Value> = executed
        .skills
        .iter()
        .map(|s| {
            let contact_state = s.contact_state.map(|c| c.to_string());
            // The truth as training labels it: a success where the skill ended in a contact
            // state its successful replays ended in, else that contact state.
            let truth = match (&contact_state, &success_states) {
                (Some(state), Some(known)) => {
                    Some(if known.get(&s.skill).is_some_and(|k| k.contains(state)) {
                        SUCCESS.to_owned()
                    } else {
                        state.clone()
                    })
                }
                _ => None,
            };
            let mut out = verdict(
                &manipulation,
                &Monitored {
                    skill: s.skill,
                    signature: s.signature.clone(),
                    stop: s.stop,
                },
            );
            out["truth"] = json!(truth);
            out["contact_state"] = json!(contact_state);
            out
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
