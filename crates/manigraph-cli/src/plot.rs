//! `manigraph plot`: a recording over time as SVG.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use manigraph::io::write_atomic;
use manigraph_report::recording::{Annotations, plot};

use crate::recordings::RecordingArgs;

#[derive(Debug, Args)]
pub(crate) struct PlotArgs {
    #[command(flatten)]
    recording: RecordingArgs,
    /// Ground truth to draw over it (a simulator's NAME.truth.json).
    #[arg(long)]
    truth: Option<PathBuf>,
    /// The SVG file to write.
    #[arg(long)]
    out: PathBuf,
}

fn annotations(path: &PathBuf) -> Result<Annotations> {
    let text = std::fs::read_to_string(path).with_context(|| path.display().to_string())?;
    let json: serde_json::Value =
        serde_json::from_str(&text).with_context(|| path.display().to_string())?;
    let field = |v: &serde_json::Value, k: &str| v.get(k).and_then(serde_json::Value::as_f64);
    let mut out = Annotations::default();
    for p in json["primitives"].as_array().into_iter().flatten() {
        let (Some(name), Some(start), Some(end)) =
            (p["name"].as_str(), field(p, "start"), field(p, "end"))
        else {
            anyhow::bail!("{}: a primitive needs name, start and end", path.display());
        };
        out.primitives.push((name.to_owned(), start, end));
    }
    for e in json["events"].as_array().into_iter().flatten() {
        let (Some(time), Some(pair), Some(kind)) =
            (field(e, "time"), e["pair"].as_str(), e["kind"].as_str())
        else {
            anyhow::bail!("{}: an event needs time, pair and kind", path.display());
        };
        out.events.push((time, pair.to_owned(), kind == "onset"));
    }
    Ok(out)
}

pub(crate) fn run_plot(args: &PlotArgs) -> Result<()> {
    let recording = args.recording.read()?;
    let annotations = match &args.truth {
        Some(path) => annotations(path)?,
        None => Annotations::default(),
    };
    let title = args
        .recording
        .path()
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let svg = plot(&recording, &annotations, &title)?;
    write_atomic(&args.out, svg.as_bytes()).with_context(|| args.out.display().to_string())?;
    Ok(())
}
