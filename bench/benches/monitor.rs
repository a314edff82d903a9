//! Monitoring a recorded execution after the fact: one grasp execution of the skill graph
//! (five skills, each explored at its end) recorded as MCAP, read back, cut into skills
//! and explorations, each skill's signature and stop taken and judged by the manipulation
//! graph.
//!
//! The baseline in the same process is reading the MCAP alone; the ratio is what cutting,
//! the signatures and the monitor add. `cargo bench -p manigraph-bench --bench monitor`

use criterion::{Criterion, criterion_group, criterion_main};
use manigraph::explore::Exploration;
use manigraph::io::mcap;
use manigraph::replay::monitored_recording;
use manigraph_sim::evaluate::{Protocol, evaluate};
use manigraph_sim::scene::Scene;
use manigraph_sim::training::execute;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let scene = Scene::load("grasp").expect("shipped scene");
    let (_, models) = evaluate(&scene, &Protocol::for_task("grasp", 2, 2, 2018)).expect("models");
    let executed = execute(&scene, &models.skills, None, None, 5)
        .expect("execution")
        .expect("no fault asked");
    let recording = executed.recording.expect("execute keeps the recording");
    let bytes = mcap::to_bytes(&recording).expect("mcap");
    let path = Path::new("grasp-execution.mcap");
    let seconds = recording
        .streams
        .iter()
        .filter_map(|s| Some(s.times.last()? - s.times.first()?))
        .fold(0.0, f64::max);
    let exploration = Exploration::default();
    let judge = |bytes: &[u8]| {
        let recording = mcap::parse(path, bytes).expect("parse");
        monitored_recording(&recording, &exploration)
            .expect("skills")
            .iter()
            .filter_map(|m| {
                let s = m.signature.as_ref()?;
                Some(models.manipulation.monitor(m.skill, s, m.stop.as_ref()))
            })
            .count()
    };
    println!(
        "one grasp execution: {seconds:.1} s recorded, {} skills judged, {:.1} MB of MCAP",
        judge(&bytes),
        bytes.len() as f64 / 1e6
    );
    let mut group = c.benchmark_group("grasp_execution");
    group.sample_size(20);
    group.bench_function("read_mcap", |b| {
        b.iter(|| mcap::parse(path, &bytes).expect("parse"))
    });
    group.bench_function("read_and_monitor", |b| b.iter(|| judge(&bytes)));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
