//! `manigraph learn`: segment the successful demonstrations and build the skill graph.

use crate::recordings::{LeRobotArgs, RecordingFormat, RosArgs};
use crate::segment::ModelOptions;
use anyhow::{Context, Result, bail};
use clap::Args;
use manigraph::io::lerobot;
use manigraph::io::recording::{self, RecordingFormat as Format};
use manigraph::io::write_atomic;
use manigraph::segment::RestSettings;
use manigraph::segment::defaults::SegmentSettings;
use manigraph::signals::Recording;
use manigraph::skills::{DemoSegmentation, DemoSegments, SkillGraphParams};
use rayon::prelude::*;
use std::borrow::Cow;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub(crate) struct LearnArgs {
    /// Folder of demonstrations: simulator output (its `demos/` is used), one recording,
    /// ROS 2 bag folder or trial folder per demonstration directly inside, or a LeRobot
    /// dataset (each episode a demonstration).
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
    /// Number of skills (clusters, before those seen in too few demonstrations dissolve);
    /// by default chosen from the data (eigengap), and a cluster that repeats at once in
    /// most demonstrations is split in two.
    #[arg(long)]
    skills: Option<usize>,
    /// Kernel width of the goal clustering in feature units (m); by default from the data.
    #[arg(long)]
    bandwidth: Option<f64>,
    /// Segments shorter than this many seconds are merged into the next.
    #[arg(long, default_value_t = 0.2)]
    min_segment: f64,
    /// Each changepoint moves back to the earliest one a force or touch stream alone finds
    /// at most this many seconds before it; 0 (the default) leaves them
    /// (`DemoSegmentation::onset_window`).
    #[arg(long, default_value_t = 0.0)]
    onset_window: f64,
    /// Leave changepoints next to a rest of the arm and hand where the detector put them,
    /// instead of moving them to where the motion after the rest begins
    /// (`DemoSegmentation::rests`).
    #[arg(long)]
    no_motion_onsets: bool,
    /// A segment whose goal lies less than this many metres from the previous segment's
    /// goal (it only changed the force there), or that goes on with its hand motion, is
    /// merged into it; 0 keeps every segment. Default 0.0005
    /// (`SkillGraphParams::stationary_travel`).
    #[arg(long)]
    stationary_travel: Option<f64>,
    /// Smallest share of the demonstrations a skill must occur in; the segments of a
    /// cluster seen in fewer join the skill of the nearest goal. Default 0.5
    /// (`SkillGraphParams::min_support`).
    #[arg(long)]
    min_support: Option<f64>,
    /// Leave a demonstration that went without a step the others take as it is, instead of
    /// splitting the segment that took the step in (`SkillGraph::skipped_steps`,
    /// `SkillGraph::restore_skipped`).
    #[arg(long)]
    keep_skipped_steps: bool,
    /// Keep a cluster that repeats at once in almost every demonstration as one skill
    /// instead of splitting it in two (`SkillGraphParams::split_repeats`).
    #[arg(long)]
    no_split_repeats: bool,
    #[command(flatten)]
    model: ModelOptions,
    #[command(flatten)]
    columns: LeRobotArgs,
    #[command(flatten)]
    ros: RosArgs,
}

/// One demonstration: a recording file or folder, read when needed, or an episode of a
/// LeRobot dataset, read with the others.
enum Demo {
    File {
        path: PathBuf,
        format: Format,
    },
    Episode {
        id: String,
        dataset: PathBuf,
        recording: Recording,
    },
}

impl Demo {
    /// A recording file's name without its extension, a folder's name, an episode's name.
    fn id(&self) -> String {
        match self {
            Demo::File { path, .. } => trial_id(path),
            Demo::Episode { id, .. } => id.clone(),
        }
    }

    fn format(&self) -> Format {
        match self {
            Demo::File { format, .. } => *format,
            Demo::Episode { .. } => Format::LeRobot,
        }
    }

    /// Where it is, for messages.
    fn place(&self) -> String {
        match self {
            Demo::File { path, .. } => path.display().to_string(),
            Demo::Episode { id, dataset, .. } => format!("{} ({id})", dataset.display()),
        }
    }

    fn recording(&self, args: &LearnArgs) -> Result<Cow<'_, Recording>> {
        Ok(match self {
            Demo::File {
                path,
                format: Format::LeRobot,
            } => Cow::Owned(lerobot::read_single(path, &args.columns.options())?),
            Demo::File { path, format } => {
                let choice = recording::Choice {
                    tf: args.ros.tf(),
                    topics: args.ros.topics(),
                    ..recording::Choice::default()
                };
                Cow::Owned(recording::read_chosen(path, Some(*format), &choice)?)
            }
            Demo::Episode { recording, .. } => Cow::Borrowed(recording),
        })
    }
}

/// The demonstrations in `dir`: a LeRobot dataset's episodes, or the recordings directly
/// inside it ([`recordings`]).
fn demos(dir: &Path, args: &LearnArgs) -> Result<Vec<Demo>> {
    let lerobot_format = matches!(args.format, None | Some(RecordingFormat::Lerobot));
    if lerobot_format && lerobot::is_dataset(dir) {
        let episodes = lerobot::read_episodes(dir, &args.columns.options())?;
        return Ok(episodes
            .into_iter()
            .map(|e| Demo::Episode {
                id: e.name(),
                dataset: dir.to_path_buf(),
                recording: e.recording,
            })
            .collect());
    }
    let found = recordings(dir, args.format)?;
    if args.columns.is_set() && found.iter().all(|(_, f)| *f != Format::LeRobot) {
        bail!(
            "{}: --column-kind and --task-index are for LeRobot datasets and their .parquet files",
            dir.display()
        );
    }
    let mut demos = Vec::new();
    for (path, format) in found {
        // A Parquet episode of another task than the one asked for is no demonstration.
        if format == Format::LeRobot
            && args.columns.task().is_some()
            && lerobot::episode_indices(&path, &args.columns.options())?.is_empty()
        {
            continue;
        }
        demos.push(Demo::File { path, format });
    }
    Ok(demos)
}

/// Recordings directly inside `dir` in `format` (or any readable one), sorted; ground-truth
/// files (`*.truth.json`) and anything else are left alone.
fn recordings(dir: &Path, format: Option<RecordingFormat>) -> Result<Vec<(PathBuf, Format)>> {
    let wanted = format.map(Format::from);
    let mut found: Vec<(PathBuf, Format)> = std::fs::read_dir(dir)
        .with_context(|| format!("{}: cannot list", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter_map(|p| {
            let inferred = Format::infer(&p)?;
            wanted
                .is_none_or(|w| w == inferred)
                .then_some((p, inferred))
        })
        .collect();
    found.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(found)
}

/// How one recording is segmented: the segmenter options of `args` on the format's
/// default settings.
fn segmentation(format: Format, args: &LearnArgs) -> DemoSegmentation {
    let base = match format {
        Format::Mcap | Format::Bag | Format::Rosbag2 | Format::CsvFolder | Format::LeRobot => {
            SegmentSettings::recording_default()
        }
        Format::Hiro => SegmentSettings::timed_default(),
    };
    DemoSegmentation {
        settings: args.model.settings(base),
        min_segment: args.min_segment,
        onset_window: args.onset_window,
        rests: (!args.no_motion_onsets).then(RestSettings::default),
    }
}

fn segment_demo(demo: &Demo, args: &LearnArgs) -> Result<DemoSegments> {
    let recording = demo.recording(args)?;
    segmentation(demo.format(), args)
        .segment(&demo.id(), &recording)
        .with_context(|| match demo.format() {
            Format::Hiro => format!(
                "{} (a HIRO trial's pose log is {})",
                demo.place(),
                manigraph::io::hiro::CART_POS
            ),
            Format::LeRobot => format!(
                "{} (a LeRobot column is a pose by its name, e.g. observation.pose, or by --column-kind COLUMN=pose)",
                demo.place()
            ),
            f if f.is_ros() && args.ros.tf().tool.is_none() => {
                format!(
                    "{} (a ROS recording's tool pose is a PoseStamped topic, a /tf frame given by --tf-tool FRAME (a link of the robot's URDF, given by --urdf FILE, where only joint states were recorded), or a topic of another type given by --ros-topic TOPIC=pose)",
                    demo.place()
                )
            }
            _ => demo.place(),
        })
}

/// A recording file's name without its extension, or a folder's name.
fn trial_id(trial: &Path) -> String {
    if trial.is_file() {
        trial.file_stem()
    } else {
        trial.file_name()
    }
    .map(|n| n.to_string_lossy().into_owned())
    .unwrap_or_default()
}

pub(crate) fn run_learn(args: &LearnArgs) -> Result<()> {
    let dir = if args.dir.join("demos").is_dir() {
        args.dir.join("demos")
    } else {
        args.dir.clone()
    };
    if !(args.onset_window.is_finite() && args.onset_window >= 0.0) {
        bail!(
            "--onset-window must be a time ≥ 0 s, got {}",
            args.onset_window
        );
    }
    let trials = demos(&dir, args)?;
    if trials.is_empty() {
        bail!(
            "{}: no demonstrations found (.mcap, .bag, .db3 or .parquet files, ROS 2 bag folders, folders of CSV streams, HIRO trial folders, or a LeRobot dataset's episodes)",
            dir.display()
        );
    }
    // The demonstrations read and segmented side by side; the results, and the first
    // error, in the order of the files.
    let demos = trials
        .par_iter()
        .map(|demo| segment_demo(demo, args))
        .collect::<Vec<_>>()
        .into_iter()
        .collect::<Result<Vec<_>>>()?;
    let mut params = SkillGraphParams::default();
    params.clustering.seed = args.seed;
    params.clustering.bandwidth = args.bandwidth;
    if let Some(travel) = args.stationary_travel {
        if !(travel.is_finite() && travel >= 0.0) {
            bail!("--stationary-travel must be a distance ≥ 0 m, got {travel}");
        }
        params.stationary_travel = (travel > 0.0).then_some(travel);
    }
    if let Some(share) = args.min_support {
        if !(0.0..=1.0).contains(&share) {
            bail!("--min-support must be a share of the demonstrations in [0, 1], got {share}");
        }
        params.min_support = share;
    }
    params.split_repeats = !args.no_split_repeats;
    if let Some(k) = args.skills {
        params.clustering.clusters = manigraph::cluster::Clusters::Fixed(k);
    }
    // Where a demonstration went without a step the others take, the boundary the
    // detector missed: the best split of the segment that took the step in.
    let mut restored = Vec::new();
    let graph = params.learn(&demos)?;
    let graph = if args.keep_skipped_steps {
        graph
    } else {
        graph.restore_skipped(|step| {
            let demo = &trials[step.demo];
            let recording = demo.recording(args)?;
            let first = segmentation(demo.format(), args)
                .split_stretch(&demo.id(), &recording, step.start, step.end)
                .with_context(|| demo.place())?;
            if first.is_some() {
                restored.push(demo.id());
            }
            Ok::<_, anyhow::Error>(first)
        })?
    };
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
    if !restored.is_empty() {
        println!(
            "restored a step skipped in {} (the best split of the segment that took it in)",
            restored.join(", ")
        );
    }
    Ok(())
}
