//! `manigraph inspect`: what a recording holds — its streams, and of a ROS recording its
//! transforms and the topics that give no stream — to see which frame or option to choose.

use anyhow::Result;
use clap::Args;
use manigraph::io::recording::Contents;
use serde_json::json;

use crate::recordings::RecordingArgs;

#[derive(Debug, Args)]
pub(crate) struct InspectArgs {
    #[command(flatten)]
    recording: RecordingArgs,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
}

/// Samples per second over a stream's span, where it has two samples or more.
fn rate(times: &[f64]) -> Option<f64> {
    match times {
        [first, .., last] if last > first => Some((times.len() - 1) as f64 / (last - first)),
        _ => None,
    }
}

fn to_json(contents: &Contents) -> serde_json::Value {
    let streams: Vec<_> = contents
        .recording
        .streams
        .iter()
        .map(|s| {
            json!({
                "name": s.name,
                "kind": s.kind.name(),
                "channels": s.channels,
                "samples": s.times.len(),
                "start_s": s.times.first(),
                "end_s": s.times.last(),
                "rate_hz": rate(&s.times),
            })
        })
        .collect();
    let transforms: Vec<_> = contents
        .transforms
        .iter()
        .map(|t| {
            json!({
                "parent": t.parent,
                "child": t.child,
                "moving": t.moving,
                "samples": t.samples,
                "start_s": t.start,
                "end_s": t.end,
            })
        })
        .collect();
    let skipped: Vec<_> = contents
        .skipped
        .iter()
        .map(|t| json!({"topic": t.topic, "type": t.message_type, "messages": t.messages}))
        .collect();
    let unstamped: Vec<_> = contents
        .unstamped
        .iter()
        .map(|t| json!({"topic": t.topic, "messages": t.messages}))
        .collect();
    json!({
        "streams": streams,
        "transforms": transforms,
        "skipped_topics": skipped,
        "unstamped_topics": unstamped,
    })
}

fn table(contents: &Contents) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let streams = &contents.recording.streams;
    let _ = writeln!(out, "streams ({}):", streams.len());
    for s in streams {
        let span = match (s.times.first(), s.times.last()) {
            (Some(a), Some(b)) => format!("{a:.3} s to {b:.3} s"),
            _ => "no samples".into(),
        };
        let hz = rate(&s.times).map_or(String::new(), |r| format!(", {r:.1} Hz"));
        let mut channels = s
            .channels
            .iter()
            .take(8)
            .cloned()
            .collect::<Vec<_>>()
            .join(" ");
        if s.channels.len() > 8 {
            channels.push_str(" …");
        }
        let _ = writeln!(
            out,
            "  {}  {}  {} samples, {span}{hz}\n    {} channels: {channels}",
            s.name,
            s.kind.name(),
            s.times.len(),
            s.channels.len()
        );
    }
    if !contents.transforms.is_empty() {
        let _ = writeln!(
            out,
            "transforms ({}; a frame's pose is read with --tf-tool FRAME or --tf-object FRAME):",
            contents.transforms.len()
        );
        for t in &contents.transforms {
            let how = if t.moving {
                format!(
                    "moving, {} stamps, {:.3} s to {:.3} s",
                    t.samples, t.start, t.end
                )
            } else {
                "static".to_owned()
            };
            let _ = writeln!(out, "  {} → {}  {how}", t.parent, t.child);
        }
    }
    if !contents.skipped.is_empty() {
        let _ = writeln!(
            out,
            "topics without a stream ({}; --ros-topic TOPIC[=KIND] reads one by its definition):",
            contents.skipped.len()
        );
        for t in &contents.skipped {
            let _ = writeln!(
                out,
                "  {}  {}  {} messages",
                t.topic, t.message_type, t.messages
            );
        }
    }
    if !contents.unstamped.is_empty() {
        let _ = writeln!(
            out,
            "topics with unset header stamps ({}; those messages at the times the recording logged them):",
            contents.unstamped.len()
        );
        for t in &contents.unstamped {
            let _ = writeln!(out, "  {}  {} messages", t.topic, t.messages);
        }
    }
    out
}

pub(crate) fn run_inspect(args: &InspectArgs) -> Result<()> {
    let contents = args.recording.inspect()?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&to_json(&contents))?);
    } else {
        print!("{}", table(&contents));
    }
    Ok(())
}
