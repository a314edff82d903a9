//! `manigraph segment` and `manigraph score-tcpd`.

use crate::recordings::{RecordingChoice, RecordingFormat, read_recording};
use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use manigraph::io::{Format, csv, hiro, tcpd, write_atomic};
use manigraph::score::tcpd::{SeriesScore, counts_in_summary, evaluate};
use manigraph::segment::defaults::{Hazard, MeanModel, NoiseEstimate, SegmentSettings};
use manigraph::segment::{Bocpd, Covariance};
use manigraph::signals::align::Alignment;
use manigraph::signals::{Recording, Series};
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum FormatArg {
    Tcpd,
    Csv,
    Hiro,
    Mcap,
    Bag,
    Rosbag2,
    Lerobot,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum ModelArg {
    /// Full covariance: the multivariate Student-t of a Normal-Inverse-Wishart prior.
    Niw,
    /// Independent dimensions.
    Diag,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum MeanArg {
    Constant,
    Linear,
    Mixed,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum NoiseArg {
    /// The series' variance (1 after z-scoring).
    Global,
    /// From the median absolute first difference of each channel.
    Robust,
    /// From the median absolute second difference of each channel (the noise about a
    /// steady motion).
    Curvature,
}

/// Options shared by every command that segments.
#[derive(Args)]
pub(crate) struct ModelOptions {
    /// Expected segment length: samples (`250`) or seconds (`2.5s`). Default 30 samples
    /// without a time base, 2 s with one.
    #[arg(long, value_parser = Hazard::parse)]
    hazard: Option<Hazard>,
    /// Observation model.
    #[arg(long, value_enum, default_value = "niw")]
    model: ModelArg,
    /// Mean inside a segment: constant, linear trend, or either (mixed).
    #[arg(long, value_enum, default_value = "mixed")]
    mean: MeanArg,
    /// Prior noise variance of a segment: a share of the series' variance, or from each
    /// channel's sample-to-sample differences. Default: robust for multi-stream robot
    /// recordings (MCAP, CSV folders), global otherwise.
    #[arg(long, value_enum)]
    noise: Option<NoiseArg>,
    /// Multiplier on the prior noise variance (default 0.3 for global, 1 for robust).
    #[arg(long)]
    noise_scale: Option<f64>,
    /// Prior strength of a segment's mean, in pseudo-samples (default 0.1).
    #[arg(long)]
    kappa: Option<f64>,
    /// Prior strength of a segment's slope, in pseudo-samples (default 0.01).
    #[arg(long)]
    slope_kappa: Option<f64>,
    /// Run the exact recursion (no pruning of run-length hypotheses).
    #[arg(long)]
    exact: bool,
}

impl ModelOptions {
    pub(crate) fn settings(&self, base: SegmentSettings) -> SegmentSettings {
        SegmentSettings {
            hazard: self.hazard.unwrap_or(base.hazard),
            covariance: match self.model {
                ModelArg::Niw => Covariance::Full,
                ModelArg::Diag => Covariance::Diagonal,
            },
            mean: match self.mean {
                MeanArg::Constant => MeanModel::Constant,
                MeanArg::Linear => MeanModel::Linear,
                MeanArg::Mixed => MeanModel::Mixed,
            },
            noise: match self.noise {
                Some(NoiseArg::Global) => NoiseEstimate::Global,
                Some(NoiseArg::Robust) => NoiseEstimate::RobustDifferences,
                Some(NoiseArg::Curvature) => NoiseEstimate::RobustSecondDifferences,
                None => base.noise,
            },
            noise_scale: match (self.noise_scale, self.noise) {
                (Some(scale), _) => scale,
                (None, Some(NoiseArg::Global)) => SegmentSettings::index_default().noise_scale,
                (None, Some(NoiseArg::Robust | NoiseArg::Curvature)) => 1.0,
                (None, None) => base.noise_scale,
            },
            kappa: self.kappa.unwrap_or(base.kappa),
            slope_kappa: self.slope_kappa.unwrap_or(base.slope_kappa),
            pruning: if self.exact { None } else { base.pruning },
            ..base
        }
    }
}

#[derive(Args)]
pub(crate) struct SegmentArgs {
    /// A TCPD .json file, a .csv file, a HIRO trial folder, an .mcap, ROS 1 .bag or .db3
    /// recording, a ROS 2 bag folder, a folder of CSV streams, or a LeRobot dataset or one of
    /// its .parquet files.
    path: PathBuf,
    /// Input format; inferred from the extension or folder contents when not given.
    #[arg(long, value_enum)]
    format: Option<FormatArg>,
    #[command(flatten)]
    choice: RecordingChoice,
    #[command(flatten)]
    model: ModelOptions,
    /// Report the changepoints decided online (each a fixed lag after it happened) instead
    /// of the offline MAP segmentation.
    #[arg(long)]
    online: bool,
    /// Write the JSON here (atomically) instead of printing it.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Reads a series in any supported format, with the segmenter's default settings for it
/// (multi-stream recordings: [`SegmentSettings::recording_default`]).
pub(crate) fn read_series(
    path: &Path,
    format: Option<FormatArg>,
    choice: &RecordingChoice,
) -> Result<(Series, SegmentSettings)> {
    // A multi-stream recording, read with the choice, on its first stream's time base.
    let read_multi = |format: Option<RecordingFormat>| -> Result<(Series, SegmentSettings)> {
        let recording = read_recording(path, format, choice)?;
        Ok((
            native_series(path, &recording)?,
            SegmentSettings::recording_default(),
        ))
    };
    let format = match format {
        Some(FormatArg::Tcpd) => Format::Tcpd,
        Some(FormatArg::Csv) => Format::Csv,
        Some(FormatArg::Hiro) => Format::Hiro,
        Some(FormatArg::Mcap) => return read_multi(Some(RecordingFormat::Mcap)),
        Some(FormatArg::Bag) => return read_multi(Some(RecordingFormat::Bag)),
        Some(FormatArg::Rosbag2) => return read_multi(Some(RecordingFormat::Rosbag2)),
        Some(FormatArg::Lerobot) => return read_multi(Some(RecordingFormat::Lerobot)),
        None => match Format::infer(path) {
            Some(f) => f,
            // Multi-stream recordings: an MCAP or bag file, a folder of CSV streams.
            None if manigraph::io::recording::RecordingFormat::infer(path).is_some() => {
                return read_multi(None);
            }
            None if !path.exists() => bail!("{}: no such file or folder", path.display()),
            None => bail!(
                "{}: cannot tell the format (a .json, a .csv, or a folder with {}); give --format",
                path.display(),
                hiro::TORQUES
            ),
        },
    };
    choice.only_for(path, None)?;
    let series = match format {
        Format::Tcpd => tcpd::read(path)?,
        Format::Csv => csv::read(path)?,
        Format::Hiro => native_series(path, &hiro::read_trial(path)?)?,
    };
    let settings = SegmentSettings::default_for(&series);
    Ok((series, settings))
}

/// A recording's streams on the time base of its first stream (no resampling).
pub(crate) fn native_series(path: &Path, recording: &Recording) -> Result<Series> {
    Alignment {
        rate: None,
        ..Alignment::default()
    }
    .align(recording)
    .with_context(|| format!("{}: the streams share no time span", path.display()))
}

#[derive(serde::Serialize)]
struct SegmentOutput {
    n_obs: usize,
    changepoints: Vec<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    times: Option<Vec<f64>>,
}

pub(crate) fn run_segment(args: &SegmentArgs) -> Result<()> {
    let (series, base) = read_series(&args.path, args.format, &args.choice)?;
    let series = series.standardized();
    let settings = args.model.settings(base);
    let params = settings.params_for(&series).context("segment")?;
    let mut detector: Bocpd = params.build()?;
    for i in 0..series.n_obs() {
        detector
            .step(series.row(i))
            .with_context(|| format!("{}", args.path.display()))?;
    }
    let changepoints = if args.online {
        detector.finish_online()
    } else {
        detector.map_changepoints()
    };
    let times = series
        .times
        .as_ref()
        .map(|t| changepoints.iter().map(|&i| t[i]).collect());
    let output = SegmentOutput {
        n_obs: series.n_obs(),
        changepoints,
        times,
    };
    let json = serde_json::to_string(&output)?;
    match &args.out {
        Some(path) => write_atomic(path, format!("{json}\n").as_bytes())
            .with_context(|| format!("{}: cannot write", path.display()))?,
        None => println!("{json}"),
    }
    Ok(())
}

#[derive(Args)]
pub(crate) struct ScoreArgs {
    /// A folder with TCPD series (`*/NAME.json`) and `annotations.json`.
    dir: PathBuf,
    #[command(flatten)]
    model: ModelOptions,
    /// Also write the per-series scores as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
}

fn mean_of(scores: &[&SeriesScore]) -> (f64, f64) {
    let n = scores.len() as f64;
    (
        scores.iter().map(|s| s.f1).sum::<f64>() / n,
        scores.iter().map(|s| s.cover).sum::<f64>() / n,
    )
}

pub(crate) fn run_score(args: &ScoreArgs) -> Result<()> {
    let settings = args.model.settings(SegmentSettings::index_default());
    let scores = evaluate(&args.dir, &settings)?;
    println!(
        "{:<24} {:>6} {:>4} {:>6} {:>6}  changepoints",
        "series", "n_obs", "dim", "F1", "cover"
    );
    for s in &scores {
        println!(
            "{:<24} {:>6} {:>4} {:>6.3} {:>6.3}  {:?}",
            s.name, s.n_obs, s.n_dim, s.f1, s.cover, s.changepoints
        );
    }
    let univariate: Vec<&SeriesScore> = scores
        .iter()
        .filter(|s| s.n_dim == 1 && counts_in_summary(s))
        .collect();
    let multivariate: Vec<&SeriesScore> = scores.iter().filter(|s| s.n_dim > 1).collect();
    if !univariate.is_empty() {
        let (f, c) = mean_of(&univariate);
        println!(
            "mean over {} univariate series (quality_control_* excluded): F1 {f:.3} cover {c:.3}",
            univariate.len()
        );
    }
    if !multivariate.is_empty() {
        let (f, c) = mean_of(&multivariate);
        println!(
            "mean over {} multivariate series: F1 {f:.3} cover {c:.3}",
            multivariate.len()
        );
    }
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&scores)?;
        write_atomic(path, json.as_bytes())
            .with_context(|| format!("{}: cannot write", path.display()))?;
    }
    Ok(())
}
