//! `manigraph stream`: changepoints decided as CSV rows come in, for a robot's live signals
//! piped in (`segment::StreamSegmenter`).

use std::io::{BufRead, Write};
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use manigraph::io::csv::field_value;
use manigraph::segment::StreamSegmenter;
use manigraph::segment::defaults::SegmentSettings;
use manigraph::signals::Series;

use crate::segment::ModelOptions;

#[derive(Args)]
pub(crate) struct StreamArgs {
    /// CSV rows, read as they come: a file, or `-` for standard input (a pipe). A first
    /// line that is not all numbers is a header; a first column it names `t` or `time` is
    /// the time in seconds. Empty fields and nan, NA, null are missing values.
    input: PathBuf,
    /// The first rows, which set the z-score and the prior before anything is decided:
    /// rows (`200`) or seconds (`2s`, by the time column).
    #[arg(long, default_value = "200", value_parser = Calibration::parse)]
    calibrate: Calibration,
    #[command(flatten)]
    model: ModelOptions,
    /// Samples after a changepoint at which it is decided.
    #[arg(long, default_value_t = 10)]
    lag: usize,
}

/// `--calibrate`.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Calibration {
    Rows(usize),
    Seconds(f64),
}

impl Calibration {
    fn parse(text: &str) -> Result<Self, String> {
        let bad =
            || format!("expected rows (200) or seconds (2s) of at least two rows, got {text:?}");
        match text.trim().strip_suffix('s') {
            Some(s) => s
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|s| s.is_finite() && *s > 0.0)
                .map(Calibration::Seconds)
                .ok_or_else(bad),
            None => text
                .trim()
                .parse::<usize>()
                .ok()
                .filter(|&n| n >= 2)
                .map(Calibration::Rows)
                .ok_or_else(bad),
        }
    }
}

/// A changepoint as it is decided: its row and time, and the row (and time) it was
/// decided at.
#[derive(serde::Serialize)]
struct Decided {
    changepoint: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    time: Option<f64>,
    decided_at: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    decided_time: Option<f64>,
}

/// The last line: `manigraph segment --online`'s output for the rows read.
#[derive(serde::Serialize)]
struct Finished {
    n_obs: usize,
    changepoints: Vec<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    times: Option<Vec<f64>>,
}

/// The rows read so far, and the detector once the calibration is in.
struct Rows {
    channels: Vec<String>,
    has_time: bool,
    times: Vec<f64>,
    /// The rows not yet fed to the detector (all of them until it is calibrated).
    pending: Vec<Vec<f64>>,
    fed: usize,
    detector: Option<StreamSegmenter>,
}

pub(crate) fn run_stream(args: &StreamArgs) -> Result<()> {
    let source = args.input.display().to_string();
    let reader: Box<dyn BufRead> = if args.input.as_os_str() == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        let file =
            std::fs::File::open(&args.input).with_context(|| format!("{source}: cannot open"))?;
        Box::new(std::io::BufReader::new(file))
    };
    let source = if source == "-" {
        "standard input".to_owned()
    } else {
        source
    };
    let mut out = std::io::stdout().lock();
    let mut rows: Option<Rows> = None;
    for (index, line) in reader.lines().enumerate() {
        let number = index + 1;
        let line = line.with_context(|| format!("{source}, line {number}: cannot read"))?;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        let state = match &mut rows {
            Some(state) => state,
            None => {
                let header = fields.iter().any(|f| field_value(f).is_none());
                let names: Vec<String> = if header {
                    fields.iter().map(|f| f.trim().to_owned()).collect()
                } else {
                    (1..=fields.len()).map(|j| format!("c{j}")).collect()
                };
                let has_time =
                    header && matches!(names[0].to_ascii_lowercase().as_str(), "t" | "time");
                if names.len() == usize::from(has_time) {
                    bail!("{source}, line {number}: no channel besides the time");
                }
                let state = rows.insert(Rows {
                    channels: names,
                    has_time,
                    times: Vec::new(),
                    pending: Vec::new(),
                    fed: 0,
                    detector: None,
                });
                if header {
                    continue;
                }
                state
            }
        };
        if fields.len() != state.channels.len() {
            bail!(
                "{source}, line {number}: {} fields, the first line has {}",
                fields.len(),
                state.channels.len()
            );
        }
        let mut values = Vec::with_capacity(fields.len());
        for (j, field) in fields.iter().enumerate() {
            let v = field_value(field).with_context(|| {
                format!(
                    "{source}, line {number}, column {} ({}): not a number: {field:?}",
                    j + 1,
                    state.channels[j]
                )
            })?;
            values.push(v);
        }
        if state.has_time {
            let t = values.remove(0);
            match state.times.last() {
                _ if t.is_nan() => bail!("{source}, line {number}: the time is missing"),
                Some(&last) if t <= last => bail!(
                    "{source}, line {number}: time {t} does not increase (previous row: {last})"
                ),
                _ => state.times.push(t),
            }
        }
        state.pending.push(values);
        let calibrated = match args.calibrate {
            Calibration::Rows(n) => state.pending.len() >= n,
            Calibration::Seconds(s) => {
                if !state.has_time {
                    bail!(
                        "{source}: --calibrate {s}s needs a time column (a header naming the first column t or time)"
                    );
                }
                state
                    .times
                    .last()
                    .zip(state.times.first())
                    .is_some_and(|(l, f)| l - f >= s)
            }
        };
        if state.detector.is_none() && calibrated {
            state.detector = Some(calibrate(state, args)?);
        }
        feed(state, &mut out)?;
    }
    let Some(mut state) = rows else {
        bail!("{source}: no rows");
    };
    if state.detector.is_none() {
        if state.pending.len() < 2 {
            bail!(
                "{source}: {} rows, too few to calibrate on",
                state.pending.len()
            );
        }
        state.detector = Some(calibrate(&state, args)?);
        feed(&mut state, &mut out)?;
    }
    let detector = state
        .detector
        .as_ref()
        .context("the detector is calibrated by now")?;
    let changepoints = detector.finish();
    let finished = Finished {
        n_obs: state.fed,
        times: state
            .has_time
            .then(|| changepoints.iter().map(|&c| state.times[c]).collect()),
        changepoints,
    };
    writeln!(out, "{}", serde_json::to_string(&finished)?)?;
    Ok(())
}

/// The detector calibrated on the rows read so far.
fn calibrate(state: &Rows, args: &StreamArgs) -> Result<StreamSegmenter> {
    let first = usize::from(state.has_time);
    let calibration = Series {
        channels: state.channels[first..].to_vec(),
        values: state.pending.concat(),
        times: state.has_time.then(|| state.times.clone()),
    };
    let settings = SegmentSettings {
        decision_lag: args.lag,
        ..args
            .model
            .settings(SegmentSettings::default_for(&calibration))
    };
    StreamSegmenter::new(&calibration, &settings).context("calibrating")
}

/// Feeds the pending rows to the detector, if calibrated, printing each changepoint as it
/// is decided.
fn feed(state: &mut Rows, out: &mut impl Write) -> Result<()> {
    let Some(detector) = state.detector.as_mut() else {
        return Ok(());
    };
    for row in std::mem::take(&mut state.pending) {
        let at = state.fed;
        let decided = detector.update(&row).with_context(|| format!("row {at}"))?;
        state.fed += 1;
        for &c in decided {
            let time = |i: usize| state.times.get(i).copied();
            let line = Decided {
                changepoint: c,
                time: time(c),
                decided_at: at,
                decided_time: time(at),
            };
            writeln!(out, "{}", serde_json::to_string(&line)?)?;
        }
        if !decided.is_empty() {
            out.flush()?;
        }
    }
    Ok(())
}
