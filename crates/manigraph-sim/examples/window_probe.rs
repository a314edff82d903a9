//! Segments a time window of one simulated grasp with every stream and the default
//! settings, standardised over the window only:
//! `cargo run --release -p manigraph-sim --example window_probe -- FROM TO` (seconds).
use manigraph::segment::defaults::SegmentSettings;
use manigraph::segment::map_segmentation;
use manigraph::signals::Series;
use manigraph::signals::align::Alignment;
use manigraph_sim::execution::simulate_one;
use manigraph_sim::scene::Scene;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let t0: f64 = args.get(1).map_or(Ok(0.0), |a| a.parse())?;
    let t1: f64 = args.get(2).map_or(Ok(f64::INFINITY), |a| a.parse())?;
    let scene = Scene::load("grasp")?;
    let d = simulate_one(&scene, 555, 0, false)?;
    let full = Alignment {
        rate: None,
        ..Alignment::default()
    }
    .align(&d.recording)
    .ok_or("align")?;
    let times = full.times.clone().ok_or("t")?;
    let keep: Vec<usize> = (0..times.len())
        .filter(|&i| times[i] >= t0 && times[i] < t1)
        .collect();
    let dim = full.dim();
    let series = Series {
        channels: full.channels.clone(),
        values: keep.iter().flat_map(|&i| full.row(i).to_vec()).collect(),
        times: Some(keep.iter().map(|&i| times[i]).collect()),
    }
    .standardized();
    let params = SegmentSettings::default_for(&series).params_for(&series)?;
    let cps = map_segmentation(&params, &series.values, dim)?;
    let st = series.times.as_deref().ok_or("t")?;
    println!(
        "dim {dim}: {:?}",
        cps.iter()
            .map(|&i| (st[i] * 100.0).round() / 100.0)
            .collect::<Vec<_>>()
    );
    println!(
        "truth {:?}",
        d.truth
            .primitives
            .iter()
            .map(|p| (p.name.clone(), (p.start * 100.0).round() / 100.0))
            .collect::<Vec<_>>()
    );
    Ok(())
}
