//! Simulating and writing 20 peg-in-hole demonstrations of about 30 s each (the shipped
//! scene with the teacher at half speed), with 2200 Hz vibration on two fingertips.
//!
//! The baseline in the same process is the simulation alone; the ratio is what writing the
//! MCAP recordings adds. `cargo bench -p manigraph-bench --bench simulate`

use criterion::{Criterion, criterion_group, criterion_main};
use manigraph::io::mcap;
use manigraph_sim::execution::simulate;
use manigraph_sim::scene::{Action, Scene};

/// The peg scene with every speed halved: demonstrations of about 30 s.
fn slow_peg() -> Scene {
    let mut scene = Scene::load("peg").expect("shipped scene");
    for step in &mut scene.steps {
        for action in &mut step.actions {
            match action {
                Action::MoveTo { speed, .. }
                | Action::MoveBy { speed, .. }
                | Action::UntilContact { speed, .. }
                | Action::Slide { speed, .. }
                | Action::Twist { speed, .. } => *speed *= 0.5,
                _ => {}
            }
        }
    }
    scene.time_limit *= 2.0;
    scene
}

fn bench(c: &mut Criterion) {
    let scene = slow_peg();
    let demos = simulate(&scene, 20, 0, 1).expect("demos");
    let seconds: f64 = demos
        .iter()
        .map(|d| d.truth.primitives.last().map_or(0.0, |p| p.end))
        .sum();
    let bytes: usize = demos
        .iter()
        .map(|d| mcap::to_bytes(&d.recording).map_or(0, |b| b.len()))
        .sum();
    println!(
        "20 demonstrations: {seconds:.0} s recorded ({:.1} s each), {:.1} MB of MCAP",
        seconds / 20.0,
        bytes as f64 / 1e6
    );
    let mut group = c.benchmark_group("peg_20_demos");
    group.sample_size(10);
    group.bench_function("simulate", |b| {
        b.iter(|| simulate(&scene, 20, 0, 1).expect("demos"))
    });
    group.bench_function("simulate_and_write_mcap", |b| {
        b.iter(|| {
            let demos = simulate(&scene, 20, 0, 1).expect("demos");
            demos
                .iter()
                .map(|d| mcap::to_bytes(&d.recording).map_or(0, |b| b.len()))
                .sum::<usize>()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
