//! The whole evaluation of one task (`manigraph evaluate --task unscrew --successes 20
//! --failures 20 --seed 2018`: demonstrations, skills, training replays with exploration,
//! modes, the manipulation graph, the monitored test executions and the novelty tests),
//! its independent replays side by side on rayon's threads.
//!
//! The baseline in the same process is the same call inside a rayon pool of one thread:
//! everything in turn. Both give the same evaluation (asserted). `cargo bench -p
//! manigraph-bench --bench evaluate`

use criterion::{Criterion, criterion_group, criterion_main};
use manigraph_sim::evaluate::{Protocol, evaluate};
use manigraph_sim::scene::Scene;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let scene = Scene::load("unscrew").expect("shipped scene");
    let protocol = Protocol::for_task("unscrew", 20, 20, 2018);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool of one thread");
    let run = || evaluate(&scene, &protocol).expect("evaluation").0;
    let alone = one.install(run);
    let side_by_side = run();
    assert_eq!(
        serde_json::to_string(&alone).expect("json"),
        serde_json::to_string(&side_by_side).expect("json"),
        "the evaluation depends on the threads"
    );
    println!(
        "unscrew at seed 2018: {} classes, overall rate {:.3}; {} threads",
        side_by_side.classes.len(),
        side_by_side.overall_rate,
        rayon::current_num_threads()
    );
    let mut group = c.benchmark_group("evaluate_unscrew");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(40));
    group.bench_function("one_thread", |b| b.iter(|| one.install(run)));
    group.bench_function("all_threads", |b| b.iter(run));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
