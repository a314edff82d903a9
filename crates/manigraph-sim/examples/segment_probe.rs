//! Segments simulated demonstrations with different stream subsets and segmenter settings
//! and reports how many of the true primitive boundaries lie within 0.5 s of a detected
//! changepoint, and the segments per demonstration.
//!
//! `cargo run --release -p manigraph-sim --example segment_probe -- TASK N [SETTING]`;
//! environment: `VEL=h` appends the tool velocity (central differences over ±h samples),
//! `MEAN=constant|linear` replaces the mixed mean, `DIAG=1` adds diagonal-covariance settings,
//! `EXACT=1` turns pruning off, `DPCS=a,b` and `SCALES=a,b` replace the grid's
//! `dof_per_channel` and noise scales, `NANS=1` reports missing or extreme channels, `SHOW=1`
//! prints every demonstration's changepoints beside the truth, `SUBSET=Pose,Wrench` segments
//! one subset of stream kinds, `EPC=k` keeps k electrode components (`EPC=all`: raw).
use manigraph::segment::Covariance;
use manigraph::segment::defaults::{Hazard, MeanModel, NoiseEstimate, SegmentSettings};
use manigraph::segment::map_segmentation;
use manigraph::signals::align::Alignment;
use manigraph::signals::{Recording, StreamKind};
use manigraph_sim::execution::simulate;
use manigraph_sim::scene::Scene;

/// Every kind of stream a simulated recording has.
const ALL_KINDS: [StreamKind; 7] = [
    StreamKind::Pose,
    StreamKind::ObjectPose,
    StreamKind::Wrench,
    StreamKind::Other,
    StreamKind::Electrodes,
    StreamKind::Pressure,
    StreamKind::Vibration,
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scene = Scene::load(args.get(1).map_or("grasp", String::as_str))?;
    let n: usize = args.get(2).map_or(Ok(6), |s| s.parse())?;
    let demos = simulate(&scene, n, 0, 555)?;
    let subsets: Vec<(&str, Vec<StreamKind>)> = vec![
        ("all", ALL_KINDS.to_vec()),
        (
            "no-electrodes",
            vec![
                StreamKind::Pose,
                StreamKind::Wrench,
                StreamKind::Other,
                StreamKind::Pressure,
                StreamKind::Vibration,
            ],
        ),
        ("pose+wrench", vec![StreamKind::Pose, StreamKind::Wrench]),
        ("pose", vec![StreamKind::Pose]),
        (
            "pose+wrench+pdc+pac",
            vec![
                StreamKind::Pose,
                StreamKind::Wrench,
                StreamKind::Pressure,
                StreamKind::Vibration,
            ],
        ),
    ];
    let subsets = match std::env::var("SUBSET") {
        // A custom subset: kinds by name, e.g. `SUBSET=Pose,Pressure`.
        Ok(names) => {
            let kinds = ALL_KINDS
                .into_iter()
                .filter(|k| names.split(',').any(|n| n == format!("{k:?}")))
                .collect();
            vec![("custom", kinds)]
        }
        Err(_) => subsets,
    };
    let which = args.get(3).cloned().unwrap_or_default();
    for (name, kinds) in subsets {
        let mut grid = vec![(
            "default".to_string(),
            NoiseEstimate::Global,
            0.3,
            Covariance::Full,
            2.0,
            2.0,
        )];
        if std::env::var("DIAG").is_ok() {
            for scale in [1.0, 4.0, 16.0] {
                grid.push((
                    format!("diag robust x{scale}"),
                    NoiseEstimate::RobustDifferences,
                    scale,
                    Covariance::Diagonal,
                    2.0,
                    2.0,
                ));
            }
        }
        let list = |var: &str, default: &[f64]| -> Vec<f64> {
            std::env::var(var).map_or(default.to_vec(), |v| {
                v.split(',').filter_map(|x| x.parse().ok()).collect()
            })
        };
        for dpc in list("DPCS", &[2.0, 10.0, 40.0]) {
            for scale in list("SCALES", &[1.0, 4.0, 16.0]) {
                grid.push((
                    format!("robust x{scale} dpc{dpc}"),
                    NoiseEstimate::RobustDifferences,
                    scale,
                    Covariance::Full,
                    2.0,
                    dpc,
                ));
            }
        }
        for (label, noise, scale, cov, hazard, dpc) in grid {
            let label = label.as_str();
            if !which.is_empty() && !label.starts_with(&which) {
                continue;
            }
            let (mut hit, mut total, mut segs) = (0, 0, 0);
            for d in &demos {
                let rec = Recording {
                    streams: d
                        .recording
                        .streams
                        .iter()
                        .filter(|s| kinds.contains(&s.kind))
                        .cloned()
                        .collect(),
                };
                let mut series = Alignment {
                    rate: None,
                    electrode_components: std::env::var("EPC")
                        .map_or(Alignment::default().electrode_components, |v| {
                            v.parse().ok()
                        }),
                    ..Alignment::default()
                }
                .align(&rec)
                .ok_or("align")?;
                if let Some(h) = std::env::var("VEL")
                    .ok()
                    .and_then(|v| v.parse::<usize>().ok())
                {
                    // Append the tool's velocity (central differences over ±h samples).
                    let d = series.dim();
                    let n = series.n_obs();
                    let times = series.times.clone().ok_or("t")?;
                    let mut values = Vec::with_capacity(n * (d + 3));
                    for i in 0..n {
                        values.extend_from_slice(series.row(i));
                        let (a, b) = (i.saturating_sub(h), (i + h).min(n - 1));
                        for j in 0..3 {
                            values.push(
                                (series.values[b * d + j] - series.values[a * d + j])
                                    / (times[b] - times[a]),
                            );
                        }
                    }
                    series.values = values;
                    series
                        .channels
                        .extend(["vx", "vy", "vz"].iter().map(|c| c.to_string()));
                }
                let series = series.standardized();
                if std::env::var("NANS").is_ok() {
                    let d = series.dim();
                    for j in 0..d {
                        let bad = (0..series.n_obs())
                            .filter(|&i| !series.values[i * d + j].is_finite())
                            .count();
                        let max = (0..series.n_obs())
                            .map(|i| series.values[i * d + j].abs())
                            .fold(0.0, f64::max);
                        if bad > 0 || max > 20.0 {
                            println!(
                                "  {name}: channel {} non-finite {bad}, max |z| {max:.1}",
                                series.channels[j]
                            );
                        }
                    }
                }
                let settings = SegmentSettings {
                    noise,
                    noise_scale: scale,
                    covariance: cov,
                    hazard: Hazard::Seconds(hazard),
                    dof_per_channel: dpc,
                    mean: match std::env::var("MEAN").as_deref() {
                        Ok("constant") => MeanModel::Constant,
                        Ok("linear") => MeanModel::Linear,
                        _ => MeanModel::Mixed,
                    },
                    pruning: if std::env::var("EXACT").is_ok() {
                        None
                    } else {
                        SegmentSettings::default_for(&series).pruning
                    },
                    ..SegmentSettings::default_for(&series)
                };
                let params = settings.params_for(&series)?;
                let cps = map_segmentation(&params, &series.values, series.dim())?;
                let times = series.times.as_deref().ok_or("t")?;
                let found: Vec<f64> = cps.iter().map(|&i| times[i]).collect();
                segs += found.len() + 1;
                if std::env::var("SHOW").is_ok() {
                    let truth: Vec<String> = d
                        .truth
                        .primitives
                        .iter()
                        .map(|p| format!("{}@{:.2}", p.name, p.start))
                        .collect();
                    println!(
                        "  {name} {label}: found {:?}\n    truth {:?}",
                        found
                            .iter()
                            .map(|t| (t * 100.0).round() / 100.0)
                            .collect::<Vec<_>>(),
                        truth
                    );
                }
                for p in d.truth.primitives.iter().skip(1) {
                    total += 1;
                    if found.iter().any(|t| (t - p.start).abs() <= 0.5) {
                        hit += 1;
                    }
                }
            }
            println!(
                "{name:<22} {label:<16} recall {hit}/{total}  segments/demo {:.1} (truth {})",
                segs as f64 / demos.len() as f64,
                scene.steps.len()
            );
        }
    }
    Ok(())
}
