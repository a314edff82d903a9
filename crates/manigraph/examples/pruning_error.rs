//! Measures what pruning costs against the exact recursion, with the default settings:
//! the largest total-variation distance between the pruned and exact run-length posteriors
//! over all steps, the largest log-probability error on entries above −50 that pruning kept,
//! the largest mass dropped in one step, the most hypotheses kept, and whether the MAP
//! changepoints agree.
//!
//! `cargo run --release -p manigraph --example pruning_error -- fixtures/tcpd`

use manigraph::io::tcpd;
use manigraph::segment::Bocpd;
use manigraph::segment::defaults::SegmentSettings;
use manigraph::signals::Series;
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, Normal};
use std::path::PathBuf;

struct Report {
    tv: f64,
    log_err: f64,
    max_dropped: f64,
    max_kept: usize,
    same_changepoints: bool,
}

fn compare(series: &Series) -> Report {
    let settings = SegmentSettings::default_for(series);
    let pruned_params = settings.params_for(series).expect("params");
    let exact_params = SegmentSettings {
        pruning: None,
        ..settings
    }
    .params_for(series)
    .expect("params");
    let (mut exact, mut pruned): (Bocpd, Bocpd) = (
        exact_params.build().expect("build"),
        pruned_params.build().expect("build"),
    );
    let mut report = Report {
        tv: 0.0,
        log_err: 0.0,
        max_dropped: 0.0,
        max_kept: 0,
        same_changepoints: false,
    };
    for i in 0..series.n_obs() {
        let a = exact.step(series.row(i)).expect("step").to_dense();
        let b = pruned.step(series.row(i)).expect("step").to_dense();
        let tv: f64 = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x.exp() - y.exp()).abs())
            .sum::<f64>()
            / 2.0;
        report.tv = report.tv.max(tv);
        for (x, y) in a.iter().zip(&b) {
            if *x > -50.0 && y.is_finite() {
                report.log_err = report.log_err.max((x - y).abs());
            }
        }
        report.max_kept = report.max_kept.max(pruned.hypotheses());
    }
    report.max_dropped = pruned.max_pruned_mass();
    report.same_changepoints = exact.map_changepoints() == pruned.map_changepoints();
    report
}

fn synthetic(d: usize, n: usize) -> Series {
    let mut rng = StdRng::seed_from_u64(d as u64);
    let noise = Normal::new(0.0, 1.0).expect("valid");
    let values = (0..n * d)
        .map(|k| noise.sample(&mut rng) + if (k / d / 200) % 2 == 1 { 1.5 } else { 0.0 })
        .collect();
    Series {
        channels: (0..d).map(|j| format!("c{j}")).collect(),
        values,
        times: None,
    }
    .standardized()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "fixtures/tcpd".into()),
    );
    println!(
        "| series | n | d | max TV distance | max log error (kept, > −50) | max mass dropped in a step | max hypotheses | same changepoints |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut cases: Vec<(String, Series)> = Vec::new();
    let mut names: Vec<_> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .collect();
    names.sort();
    for p in names {
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        cases.push((
            name.clone(),
            tcpd::read(&p.join(format!("{name}.json")))?.standardized(),
        ));
    }
    for d in [1, 8, 32] {
        cases.push((format!("synthetic d={d}"), synthetic(d, 1000)));
    }
    for (name, series) in &cases {
        let r = compare(series);
        println!(
            "| {name} | {} | {} | {:.1e} | {:.1e} | {:.1e} | {} | {} |",
            series.n_obs(),
            series.dim(),
            r.tv,
            r.log_err,
            r.max_dropped,
            r.max_kept,
            if r.same_changepoints { "yes" } else { "**no**" }
        );
    }
    Ok(())
}
