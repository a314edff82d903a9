//! Prints, for simulated demonstrations, the teacher's primitives beside the rests of the
//! arm and hand (`segment::rests` over the tool and object poses, wrench and hand joints)
//! and the changepoints the skill segmentation keeps without and with the move to the
//! motion onsets (`DemoSegmentation::rests`).
//!
//! `cargo run --release -p manigraph-sim --example rest_probe -- TASK [N] [SEED]`
use manigraph::segment::{RestSettings, rests};
use manigraph::signals::align::Alignment;
use manigraph::skills::{DemoSegmentation, rest_columns};
use manigraph_sim::execution::simulate;
use manigraph_sim::scene::Scene;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scene = Scene::load(args.get(1).map_or("unscrew", String::as_str))?;
    let n: usize = args.get(2).map_or(Ok(3), |s| s.parse())?;
    let seed: u64 = args.get(3).map_or(Ok(4242), |s| s.parse())?;
    for demo in simulate(&scene, n, 0, seed)? {
        println!("{}", demo.name);
        let truth: Vec<String> = demo
            .truth
            .primitives
            .iter()
            .map(|p| format!("{}@{:.2}(r{:.2})", p.name, p.start, p.reached))
            .collect();
        println!("  truth  {}", truth.join(" "));
        let (series, sources) = Alignment {
            rate: None,
            ..Alignment::default()
        }
        .align_by_stream(&demo.recording)
        .ok_or("no common time span")?;
        let series = series.standardized();
        let columns = rest_columns(&demo.recording, &sources);
        let times = series.times.clone().unwrap_or_default();
        let at = |i: usize| times.get(i).or(times.last()).copied().unwrap_or(0.0);

        let found = rests(&series, &columns, &RestSettings::default())?;
        let shown: Vec<String> = found
            .iter()
            .map(|r| format!("{:.2}-{:.2}", at(r.start), at(r.end)))
            .collect();
        println!("  rests  {}", shown.join(" "));
        for (label, rests) in [("joint", None), ("moved", Some(RestSettings::default()))] {
            let segmentation = DemoSegmentation {
                rests,
                ..DemoSegmentation::default()
            };
            let segments = segmentation.segment(&demo.name, &demo.recording)?;
            let starts: Vec<String> = segments.segments[1..]
                .iter()
                .map(|s| format!("{:.2}", s.start))
                .collect();
            println!("  {label}  {}", starts.join(" "));
        }
    }
    Ok(())
}
