//! `manigraph learn`: segment the successful demonstrations and build the skill graph.

use crate::segment::{ModelOptions, native_series};
use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use manigraph::io::{Format, hiro, write_atomic};
use manigraph::segment::defaults::SegmentSettings;
use manigraph::segment::map_segmentation;
use manigraph::skills::{DemoSegments, SkillGraphParams, demo_segments};
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum RecordingFormat {
    Mcap,
    Csv,
    Hiro,
}

#[derive(Args)]
pub(crate) struct LearnArgs {
    /// Folder of demonstrations: simulator output (its `demos/` is used) or one recording or
    /// trial folder per demonstration directly inside.
    dir: PathBuf,
    /// Recording format; inferred when not given.
    #[arg(long, value_enum)]
    format: Option<RecordingFormat>,
    /// Where to write skill_graph.json and skill_graph.dot.
    #[arg(long)]
    out: PathBuf,
    /// Seed of the clustering.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Number of skills; by default chosen from the data (eigengap).
    #[arg(long)]
    skills: Option<usize>,
    /// Kernel width of the goal clustering in feature units (m); by default from the data.
    #[arg(long)]
    bandwidth: Option<f64>,
    #[command(flatten)]
    model: ModelOptions,
}

/// Trial folders (HIRO) directly inside `dir`, sorted.
fn hiro_trials(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut trials: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("{}: cannot list", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| Format::infer(p) == Some(Format::Hiro))
        .collect();
    trials.sort();
    Ok(trials)
}

fn segment_trial(trial: &Path, model: &ModelOptions) -> Result<DemoSegments> {
    let recording = hiro::read_trial(trial)?;
    let series = native_series(trial, &recording)?.standardized();
    let settings = model.settings(SegmentSettings::default_for(&series));
    let params = settings
        .params_for(&series)
        .with_context(|| trial.display().to_string())?;
    let changepoints = map_segmentation(&params, &series.values, series.dim())
        .with_context(|| trial.display().to_string())?;
    let times = series.times.as_deref().unwrap_or_default();
    let id = trial
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    demo_segments(&id, &recording, times, &changepoints).with_context(|| {
        format!(
            "{}: no end-effector pose ({} is missing); goal poses need it",
            trial.display(),
            hiro::CART_POS
        )
    })
}

pub(crate) fn run_learn(args: &LearnArgs) -> Result<()> {
    let dir = if args.dir.join("demos").is_dir() {
        args.dir.join("demos")
    } else {
        args.dir.clone()
    };
    let trials = match args.format {
        Some(RecordingFormat::Hiro) | None => hiro_trials(&dir)?,
        Some(RecordingFormat::Mcap) | Some(RecordingFormat::Csv) => {
            bail!("--format mcap and csv recordings are not readable yet; HIRO trial folders are")
        }
    };
    if trials.is_empty() {
        bail!(
            "{}: no demonstrations found (HIRO trial folders with {})",
            dir.display(),
            hiro::TORQUES
        );
    }
    let demos = trials
        .iter()
        .map(|t| segment_trial(t, &args.model))
        .collect::<Result<Vec<_>>>()?;
    let mut params = SkillGraphParams::default();
    params.clustering.seed = args.seed;
    params.clustering.bandwidth = args.bandwidth;
    if let Some(k) = args.skills {
        params.clustering.clusters = manigraph::cluster::Clusters::Fixed(k);
    }
    let graph = params.learn(&demos)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create", args.out.display()))?;
    let json = graph.to_json()?;
    for (name, text) in [
        ("skill_graph.json", json),
        ("skill_graph.dot", graph.to_dot()),
    ] {
        let path = args.out.join(name);
        write_atomic(&path, text.as_bytes())
            .with_context(|| format!("{}: cannot write", path.display()))?;
    }
    let segments: usize = graph.demos.iter().map(|(_, s)| s.len()).sum();
    println!(
        "{} demonstrations, {} skills, {} edges, {:.1} segments per demonstration; wrote {}",
        graph.demos.len(),
        graph.nodes.len(),
        graph.edges.len(),
        segments as f64 / graph.demos.len() as f64,
        args.out.display()
    );
    Ok(())
}
