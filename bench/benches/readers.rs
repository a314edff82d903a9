//! Reading one real trial — the HIRO snap assembly S-02, 6659 rows of pose and wrench at
//! 200 Hz — from the text files it was published as, and from the LeRobot datasets made of
//! it (`fixtures/lerobot`, written by pyarrow): a float64 Parquet file of the one episode
//! (v2.1), and a float32 file of two episodes, byte-stream-split and zstd-compressed, from
//! which the episode is picked (v3.0); and from the ROS 2 bag made of it
//! (`fixtures/rosbag2/sqlite3_file_zstd`, written by `rosbags`): sqlite3 storage as it is
//! shipped, zstd-compressed as a file, and decompressed beforehand into an uncompressed bag;
//! and that uncompressed bag with its two topics read by the definitions it carries
//! (`io::rosmsg`, as `--ros-topic pose=pose --ros-topic wrench=wrench` reads them) instead of
//! by the typed decoders.
//!
//! The baseline in the same process is the HIRO text reader; the ratios are what the
//! Parquet and rosbag2 readers cost against it. The files are read from disk each time (the page
//! cache holds them). A second group reads a minute of joint states with and without the
//! tool pose a URDF makes of them (`joint_states`). `cargo bench -p manigraph-bench --bench
//! readers`

use criterion::{Criterion, criterion_group, criterion_main};
use manigraph::io::hiro;
use manigraph::io::lerobot::{self, LeRobotOptions};
use manigraph::io::recording::{self, Choice};
use manigraph::io::rosbag2;
use manigraph::io::rosmsg::TopicChoice;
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
    let bag = fixtures.join("rosbag2/sqlite3_file_zstd");
    // The same bag uncompressed: its database decompressed, its metadata saying so.
    let scratch = tempfile::tempdir().expect("tempdir");
    let compressed = std::fs::File::open(bag.join("sqlite3_file_zstd.db3.zstd")).expect("bag");
    let database = zstd::stream::decode_all(compressed).expect("zstd");
    std::fs::write(scratch.path().join("s02.db3"), database).expect("writes");
    let plain_bag = scratch.path().join("s02.db3");
    // The same rows from all of them.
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
    assert_eq!(rows(&rosbag2::read(&bag).expect("bag")), expected);
    assert_eq!(rows(&rosbag2::read(&plain_bag).expect("bag")), expected);
    let mut topics = TopicChoice::default();
    topics.add("pose=pose").expect("topic");
    topics.add("wrench=wrench").expect("topic");
    let by_definition = Choice {
        topics,
        ..Choice::default()
    };
    let generic = recording::read_chosen(&plain_bag, None, &by_definition).expect("bag");
    assert_eq!(rows(&generic), expected);
    // The same numbers as the typed decoders read.
    let typed = rosbag2::read(&plain_bag).expect("bag");
    for kind in [StreamKind::Pose, StreamKind::Wrench] {
        let values = |r: &manigraph::signals::Recording| r.stream(kind).map(|s| s.values.clone());
        assert_eq!(values(&generic), values(&typed), "{kind:?}");
    }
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
    group.bench_function("rosbag2_sqlite3", |b| {
        b.iter(|| rosbag2::read(&plain_bag).expect("bag"))
    });
    group.bench_function("rosbag2_sqlite3_by_definition", |b| {
        b.iter(|| recording::read_chosen(&plain_bag, None, &by_definition).expect("bag"))
    });
    group.bench_function("rosbag2_sqlite3_file_zstd", |b| {
        b.iter(|| rosbag2::read(&bag).expect("bag"))
    });
    group.finish();
}

/// A minute of an arm's six joint states at 500 Hz (30 000 messages, an MCAP file written
/// by the project's writer), read as it is — the baseline — and with the tool's pose made
/// from them by the fixture arm's URDF (`--urdf fixtures/urdf/arm.urdf --tf-tool tool0`):
/// what the robot description's transforms, composed at every message, cost.
fn joint_states(c: &mut Criterion) {
    use manigraph::io::tf::TfChoice;
    use manigraph::io::urdf::RobotDescription;
    use manigraph::signals::{Recording, Stream};
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures");
    let robot = RobotDescription::read(&fixtures.join("urdf/arm.urdf")).expect("urdf");
    let names: Vec<String> = (1..=6).map(|j| format!("arm_joint_{j}")).collect();
    let mut joints = Stream::empty("joint_states", StreamKind::Other, names);
    let n = 30_000;
    joints.times = (0..n).map(|i| i as f64 / 500.0).collect();
    joints.values = (0..n)
        .flat_map(|i| (0..6).map(move |j| (0.3 * i as f64 / 500.0 + j as f64).sin()))
        .collect();
    let scratch = tempfile::tempdir().expect("tempdir");
    let file = scratch.path().join("joints.mcap");
    manigraph::io::mcap::write(
        &file,
        &Recording {
            streams: vec![joints],
        },
    )
    .expect("writes");
    let with_pose = Choice {
        tf: TfChoice {
            tool: Some("tool0".into()),
            robot: Some(robot),
            ..TfChoice::default()
        },
        ..Choice::default()
    };
    let posed = recording::read_chosen(&file, None, &with_pose).expect("reads");
    assert_eq!(
        posed.stream(StreamKind::Pose).map(|s| s.times.len()),
        Some(n)
    );
    let mut group = c.benchmark_group("joint_states_60s");
    group.sample_size(20);
    group.bench_function("mcap", |b| {
        b.iter(|| recording::read(&file, None).expect("reads"))
    });
    group.bench_function("mcap_urdf_tool_pose", |b| {
        b.iter(|| recording::read_chosen(&file, None, &with_pose).expect("reads"))
    });
    group.finish();
}

criterion_group!(benches, bench, joint_states);
criterion_main!(benches);
