//! `manigraph demo`: the three tasks end to end on fresh simulated data, and a report.

use crate::evaluate::write_models;
use anyhow::{Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use manigraph::io::write_atomic;
use manigraph::manipulation::NOVEL;
use manigraph::skills::{DemoSegmentation, Edge};
use manigraph_report::rates::{self, Bar};
use manigraph_report::recording::{self, Annotations};
use manigraph_report::timeline;
use manigraph_report::{graph, heatmap};
use manigraph_sim::evaluate::{Evaluation, Models, NoveltyScore, Protocol, evaluate_with_progress};
use manigraph_sim::execution::simulate;
use manigraph_sim::scene::Scene;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The paper's skill counts (Sec. IV-C).
const PAPER_SKILLS: [(&str, usize); 3] = [("grasp", 5), ("unscrew", 3), ("peg", 8)];

#[derive(Args)]
pub(crate) struct DemoArgs {
    /// Folder of the report (index.html, figures, scores and models per task).
    #[arg(long, default_value = "manigraph-report")]
    out: PathBuf,
    /// Seed of every draw.
    #[arg(long, default_value_t = 2018)]
    seed: u64,
    /// Successful and failed test executions per task.
    #[arg(long, default_value_t = 20)]
    executions: usize,
}

fn write(path: &Path, text: &str) -> Result<()> {
    write_atomic(path, text.as_bytes()).with_context(|| format!("{}: cannot write", path.display()))
}

/// One table row per held-out failure: what was held out, its executions (with those drawn
/// for the test in brackets if `with_drawn`), how many were found novel, the rate, and what
/// the rest were called.
fn novelty_rows(html: &mut String, scores: &[NoveltyScore], with_drawn: bool) {
    for n in scores {
        let executions = if with_drawn {
            format!("{} ({})", n.executions, n.drawn)
        } else {
            n.executions.to_string()
        };
        let _ = writeln!(
            html,
            "<tr><td>{}</td><td>{executions}</td><td>{}</td><td>{:.3}</td><td style=\"text-align:left\">{}</td></tr>",
            escape(&n.held_out),
            n.detected,
            n.rate,
            otherwise_called(n)
        );
    }
}

/// What the monitor called a held-out failure's executions besides novel: `label × count`,
/// or `–`.
fn otherwise_called(n: &NoveltyScore) -> String {
    let others: Vec<String> = n
        .labels
        .iter()
        .filter(|(label, _)| label.as_str() != NOVEL)
        .map(|(label, k)| format!("{} × {k}", escape(label)))
        .collect();
    if others.is_empty() {
        "–".to_owned()
    } else {
        others.join(", ")
    }
}

/// Edges as arrows labelled with their probability.
fn arrows(edges: &[Edge]) -> Vec<graph::Arrow> {
    edges
        .iter()
        .map(|e| graph::Arrow {
            from: e.from,
            to: e.to,
            label: format!("{:.2}", e.probability),
        })
        .collect()
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// One demonstration of `scene` drawn with its truth and the detected changepoints.
fn demonstration_figure(scene: &Scene, seed: u64) -> Result<String> {
    let demo = simulate(scene, 1, 0, seed)?
        .into_iter()
        .next()
        .context("no demonstration")?;
    let segments = DemoSegmentation::default().segment(&demo.name, &demo.recording)?;
    let annotations = Annotations {
        primitives: demo
            .truth
            .primitives
            .iter()
            .map(|p| (p.name.clone(), p.start, p.end))
            .collect(),
        events: demo
            .truth
            .events
            .iter()
            .map(|e| (e.time, e.pair.clone(), e.kind == "onset"))
            .collect(),
        detected: segments.segments.iter().skip(1).map(|s| s.start).collect(),
    };
    Ok(recording::plot(
        &demo.recording,
        &annotations,
        &format!(
            "{}: one simulated demonstration, true primitives shaded, detected changepoints in black",
            scene.name
        ),
    )?)
}

fn section(task: &str, evaluation: &Evaluation, models: &Models, seconds: f64) -> String {
    let paper = PAPER_SKILLS
        .iter()
        .find(|(t, _)| *t == task)
        .map_or(0, |p| p.1);
    let mut html = String::new();
    let _ = write!(
        html,
        "<h2>{task}</h2>\n<p>{} skills learned (the paper: {paper}), {} contact modes; \
         overall detection rate {:.3} over {} classes (the paper: above 0.9); successes \
         flagged as failures {:.3}; {} s.</p>\n",
        evaluation.skills,
        evaluation.modes,
        evaluation.overall_rate,
        evaluation.classes.len(),
        evaluation.false_alarm_rate,
        seconds.round()
    );
    let _ = write!(
        html,
        "<figure><img src=\"{task}/demonstration.svg\" alt=\"{task} demonstration\"><figcaption>Fig. 6 A–C: \
         every modality of one demonstration, its true primitives and contacts, and the \
         changepoints the segmenter found.</figcaption></figure>\n\
         <figure><img src=\"{task}/segments.svg\" alt=\"{task} segments by skill\"><figcaption>Fig. 6 D–F: \
         the segments of every demonstration, coloured by the skill their goal was clustered \
         into (consecutive segments of one skill merged).</figcaption></figure>\n\
         <figure><img src=\"{task}/skill_graph.svg\" alt=\"{task} skill graph\"><figcaption>Fig. 6 D–F: \
         the skill graph; edges carry the share of successions out of their skill.</figcaption></figure>\n\
         <figure><img src=\"{task}/manipulation_graph.svg\" alt=\"{task} manipulation graph\"><figcaption>Fig. 9: \
         the manipulation graph — a state per (skill, contact mode) seen in training, blue where \
         it is the skill's success, orange where it is a failure; one mode can be both.</figcaption></figure>\n\
         <figure><img src=\"{task}/similarity.svg\" alt=\"{task} signature similarity\"><figcaption>Fig. 7: \
         similarity of the tactile signatures of every training exploration (successful and \
         faulty), grouped by the contact mode they were clustered into (each mode a red square \
         on the diagonal).</figcaption></figure>\n\
         <figure><img src=\"{task}/rates.svg\" alt=\"{task} detection rates\"><figcaption>Fig. 10: \
         share of test executions of each (skill, truth) class the monitor labelled correctly.</figcaption></figure>\n"
    );
    let key = failure_key(evaluation);
    html.push_str("<table><tr><th>skill</th><th>truth</th><th>in Fig. 10</th><th>executions</th><th>correct</th><th>rate</th><th>called a failure</th></tr>\n");
    for c in &evaluation.classes {
        let _ = writeln!(
            html,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.3}</td><td>{}</td></tr>",
            c.skill,
            escape(&c.truth),
            short_truth(&key, &c.truth),
            c.executions,
            c.correct,
            c.rate,
            c.flagged
        );
    }
    html.push_str("</table>\n");
    html.push_str("<p>Each failure class held out of training in turn: how many of its test executions the monitor then called novel (the bar: 0.8). A class that fewer than 10 failed test executions reached gets more, drawn from the faults that led to it in training, for this test only.</p>\n<table><tr><th>held-out failure</th><th>executions (drawn for this test)</th><th>novel</th><th>rate</th><th>otherwise called</th></tr>\n");
    novelty_rows(&mut html, &evaluation.novel, true);
    html.push_str("</table>\n<p>Each fault kind of the scene held out of training in turn (every training execution with it left out): what the monitor then called the skill its failed test executions first went wrong in. Touch tells contact states, not their causes: a kind that ends where another kind's faults end is that known failure, not novel.</p>\n<table><tr><th>held-out fault kind</th><th>executions</th><th>novel</th><th>rate</th><th>otherwise called</th></tr>\n");
    novelty_rows(&mut html, &evaluation.novel_kinds, false);
    html.push_str("</table>\n<p>The scene's failure kinds, injected into replays of the chain (harmful: the task failed), and the skill and contact state each first went wrong in.</p>\n<table><tr><th>kind</th><th>chain steps</th><th>harmful training / test / drawn for the novelty test</th><th>no skill to blame</th><th>first failure</th></tr>\n");
    for f in &evaluation.faults {
        let outcomes: Vec<String> = f
            .outcomes
            .iter()
            .map(|(o, k)| format!("{} × {k}", escape(o)))
            .collect();
        let _ = writeln!(
            html,
            "<tr><td>{}</td><td>{:?}</td><td>{} / {} / {}</td><td>{}</td><td style=\"text-align:left\">{}</td></tr>",
            escape(&f.kind),
            f.steps,
            f.training,
            f.test,
            f.novelty,
            f.unobserved,
            if outcomes.is_empty() {
                "– (harmless in replays)".to_owned()
            } else {
                outcomes.join("<br>")
            }
        );
    }
    html.push_str("</table>\n");
    html.push_str("<h3>Skill graph</h3>\n<table><tr><th>skill</th><th>goal position (m, task frame)</th><th>goal aperture (m)</th><th>segments</th><th>duration (s)</th></tr>\n");
    for n in &models.skills.nodes {
        let p = n.goal_pose.position;
        let _ = writeln!(
            html,
            "<tr><td>{}</td><td>{:.3} {:.3} {:.3}</td><td>{}</td><td>{}</td><td>{:.2}</td></tr>",
            n.id,
            p[0],
            p[1],
            p[2],
            n.goal_aperture.map_or("–".into(), |a| format!("{a:.3}")),
            n.count,
            n.duration
        );
    }
    html.push_str("</table>\n<h3>Manipulation graph (Fig. 9)</h3>\n<table><tr><th>state</th><th>skill</th><th>mode</th><th>kind</th><th>training observations</th></tr>\n");
    for (i, s) in models.manipulation.states.iter().enumerate() {
        let _ = writeln!(
            html,
            "<tr><td>{i}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            s.skill,
            s.mode,
            escape(&s.kind),
            s.count
        );
    }
    let _ = writeln!(
        html,
        "</table>\n<p>Graphviz sources: <a href=\"{task}/skill_graph.dot\">skill graph</a>, \
         <a href=\"{task}/manipulation_graph.dot\">manipulation graph</a>; scores: \
         <a href=\"{task}/eval.json\">eval.json</a>.</p>"
    );
    html
}

/// A letter for each failure class of `evaluation` (its truth is a contact state, too
/// long for an axis label), in the order of first appearance.
fn failure_key(evaluation: &Evaluation) -> Vec<&str> {
    let mut key: Vec<&str> = Vec::new();
    for c in &evaluation.classes {
        if c.truth != manigraph::manipulation::SUCCESS && !key.contains(&c.truth.as_str()) {
            key.push(&c.truth);
        }
    }
    key
}

/// `success`, or `failure A`, `failure B`, … by `key`.
fn short_truth(key: &[&str], truth: &str) -> String {
    match key.iter().position(|k| *k == truth) {
        Some(i) => format!("failure {}", char::from(b'A' + (i % 26) as u8)),
        None => truth.to_owned(),
    }
}

pub(crate) fn run_demo(args: &DemoArgs) -> Result<()> {
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create", args.out.display()))?;
    let mut body = String::new();
    let started = Instant::now();
    let bar = ProgressBar::new(PAPER_SKILLS.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("[{elapsed_precise}] {bar:30} {pos}/{len} tasks  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    // The three evaluations are independent: one thread each, the report in task order.
    let evaluated: Vec<Result<(Scene, Evaluation, Models, f64)>> = std::thread::scope(|scope| {
        let handles: Vec<_> = PAPER_SKILLS
            .iter()
            .map(|&(task, _)| {
                let bar = &bar;
                scope.spawn(move || -> Result<(Scene, Evaluation, Models, f64)> {
                    let t0 = Instant::now();
                    let scene = Scene::load(task)?;
                    let protocol =
                        Protocol::for_task(task, args.executions, args.executions, args.seed);
                    let (evaluation, models) =
                        evaluate_with_progress(&scene, &protocol, &mut |stage| {
                            bar.set_message(format!("{task}: {stage}"));
                        })
                        .with_context(|| task.to_string())?;
                    Ok((scene, evaluation, models, t0.elapsed().as_secs_f64()))
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(anyhow::anyhow!("an evaluation thread panicked")))
            })
            .collect()
    });
    for ((task, _), result) in PAPER_SKILLS.iter().zip(evaluated) {
        let t0 = Instant::now();
        let (scene, evaluation, models, evaluating) = result?;
        let dir = args.out.join(task);
        write_models(&dir, &models)?;
        write(
            &dir.join("eval.json"),
            &serde_json::to_string_pretty(&evaluation)?,
        )?;
        write(
            &dir.join("demonstration.svg"),
            &demonstration_figure(&scene, args.seed)?,
        )?;
        // Fig. 6 D–F: each demonstration's segments coloured by skill.
        let rows: Vec<timeline::Row> = models
            .skills
            .demos
            .iter()
            .map(|(_, segments)| {
                let t0 = segments.first().map_or(0.0, |s| s.0.start);
                segments
                    .iter()
                    .map(|(s, skill)| (s.start - t0, s.end - t0, *skill))
                    .collect()
            })
            .collect();
        write(
            &dir.join("segments.svg"),
            &timeline::plot(
                &rows,
                &format!("{task}: segments of each demonstration, by skill"),
            )?,
        )?;
        // Fig. 6 D–F, right: the skill graph; Fig. 9: the manipulation graph.
        let skill_nodes: Vec<graph::Node> = models
            .skills
            .nodes
            .iter()
            .map(|n| graph::Node {
                column: n.id,
                row: 0,
                label: n.id.to_string(),
                class: 0,
            })
            .collect();
        write(
            &dir.join("skill_graph.svg"),
            &graph::plot(
                &skill_nodes,
                &arrows(&models.skills.edges),
                &["skill (node id)"],
                ("skill, in the order the skills happen", ""),
                &format!("{task}: skill graph, edges with their transition probabilities"),
            )?,
        )?;
        let state_nodes: Vec<graph::Node> = models
            .manipulation
            .states
            .iter()
            .map(|s| graph::Node {
                column: s.skill,
                row: s.mode,
                label: s.mode.to_string(),
                class: usize::from(s.kind != manigraph::manipulation::SUCCESS),
            })
            .collect();
        write(
            &dir.join("manipulation_graph.svg"),
            &graph::plot(
                &state_nodes,
                &arrows(&models.manipulation.transitions),
                &["success of the skill", "failure of the skill"],
                ("skill", "contact mode"),
                &format!("{task}: manipulation graph, states (skill, mode)"),
            )?,
        )?;
        // Fig. 7: the training signatures' similarities, grouped by mode.
        let labels = models.manipulation.modes.labels();
        let mut order: Vec<usize> = (0..labels.len()).collect();
        order.sort_by_key(|&i| labels[i]);
        let sorted: Vec<_> = order
            .iter()
            .map(|&i| models.training[i].signature.clone())
            .collect();
        let groups: Vec<usize> = order.iter().map(|&i| labels[i]).collect();
        write(
            &dir.join("similarity.svg"),
            &heatmap::plot(
                &models.manipulation.modes.similarity(&sorted),
                &groups,
                &format!("{task}: similarity of the exploration signatures, by contact mode"),
            )?,
        )?;
        let key = failure_key(&evaluation);
        let bars: Vec<Bar> = evaluation
            .classes
            .iter()
            .map(|c| Bar {
                label: format!("{}: {}", c.skill, short_truth(&key, &c.truth)),
                rate: c.rate,
                executions: c.executions,
                success: c.truth == manigraph::manipulation::SUCCESS,
            })
            .collect();
        write(
            &dir.join("rates.svg"),
            &rates::plot(&bars, 0.9, &format!("{task}: detection rate per class"))?,
        )?;
        let seconds = evaluating + t0.elapsed().as_secs_f64();
        bar.inc(1);
        let summary = format!(
            "{task}: {} skills, {} modes, overall rate {:.3}, false alarms {:.3} ({:.0} s)",
            evaluation.skills,
            evaluation.modes,
            evaluation.overall_rate,
            evaluation.false_alarm_rate,
            seconds
        );
        // The bar draws only on a terminal; elsewhere the summaries go to stderr as lines.
        if bar.is_hidden() {
            eprintln!("{summary}");
        } else {
            bar.println(summary);
        }
        body.push_str(&section(task, &evaluation, &models, seconds));
    }
    let html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>manigraph report</title>\n\
         <style>body{{font-family:sans-serif;max-width:1250px;margin:auto;padding:1em}}\
         img{{max-width:100%}}table{{border-collapse:collapse;margin:0.5em 0}}\
         td,th{{border:1px solid #ccc;padding:2px 8px;text-align:right}}</style></head><body>\n\
         <h1>Manipulation graphs from simulated demonstrations</h1>\n\
         <p>Each task end to end on fresh simulated data (seed {}): demonstrations segmented \
         by Bayesian online changepoint detection over pose, force/torque and tactile \
         signals; skills from spectral clustering of the segments' goals; each skill \
         replayed as a force-position controller with exploratory movements after it; \
         contact modes from the tactile responses; the manipulation graph; and the monitor \
         scored on {} successful and {} faulty test executions per task (faults: the \
         scene's failure kinds — pose errors of one skill's goal at a time, offsets and \
         skips of named steps, weak grips; each executed skill's truth is the simulator's \
         contact state at its end: a skill of a faulty execution failed when it ended in a \
         contact state never seen after it in successful replays). Total {:.0} s.</p>\n{body}</body></html>\n",
        args.seed,
        args.executions,
        args.executions,
        started.elapsed().as_secs_f64()
    );
    bar.finish_and_clear();
    let index = args.out.join("index.html");
    write(&index, &html)?;
    println!("wrote {}", index.display());
    Ok(())
}
