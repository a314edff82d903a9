//! Reading one real trial — the HIRO snap assembly S-02, 6659 rows of pose and wrench at
//! 200 Hz — from the text files it was published as, and from the LeRobot datasets made of
//! it (`fixtures/lerobot`, written by pyarrow): a float64 Parquet file of the one episode
//! (v2.1), and a float32 file of two episodes, byte-stream-split and zstd-compressed, from
//! which the episode is picked (v3.0).
//!
//! The baseline in the same process is the HIRO text reader; the ratios are what the
//! Parquet reader costs against it. The files are read from disk each time (the page
//! cache holds them). `cargo bench -p manigraph-bench --bench readers`

use criterion::{Criterion, criterion_group, criterion_main};
use manigraph::io::hiro;
use manigraph::io::lerobot::{self, LeRobotOptions};
use manigraph::signals::StreamKind;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures");
    let trial = fixtures.join("hiro_snap/success/S-02");
    let v2 = fixtures.join("lerobot/v2.1/data/chunk-000/episode_000000.parquet");
    let v3 = fixtures.join("lerobot/v3.0");
    let plain = LeRobotOptions::default();
    let kinds = LeRobotOptions {
        kinds: [
            ("observation.state".to_owned(), StreamKind::Pose),
            ("observation.force_torque".to_owned(), StreamKind::Wrench),
        ]
        .into(),
        ..LeRobotOptions::default()
    };
    // The same rows from all three.
    let rows =
        |r: &manigraph::signals::Recording| r.stream(StreamKind::Wrench).map(|s| s.times.len());
    let expected = rows(&hiro::read_trial(&trial).expect("trial"));
    assert_eq!(
        rows(&lerobot::read_single(&v2, &plain).expect("v2.1")),
        expected
    );
    assert_eq!(
        rows(&lerobot::read_episode(&v3, 0, &kinds).expect("v3.0")),
        expected
    );
    let mut group = c.benchmark_group("s02_trial");
    group.sample_size(30);
    group.bench_function("hiro_text", |b| {
        b.iter(|| hiro::read_trial(&trial).expect("trial"))
    });
    group.bench_function("lerobot_v2_float64", |b| {
        b.iter(|| lerobot::read_single(&v2, &plain).expect("v2.1"))
    });
    group.bench_function("lerobot_v3_float32_pick_episode", |b| {
        b.iter(|| lerobot::read_episode(&v3, 0, &kinds).expect("v3.0"))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
