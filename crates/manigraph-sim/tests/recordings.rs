//! Recordings: same seed same bytes, MCAP and CSV round trips, bad input.

use std::path::Path;

use manigraph::io::{csv_recording, mcap};
use manigraph::signals::{Recording, StreamKind};
use manigraph_sim::execution::{simulate, simulate_one};
use manigraph_sim::output::{OutputFormat, write_execution};
use manigraph_sim::scene::Scene;

fn scene(name: &str) -> Scene {
    Scene::load(name).expect("shipped scene")
}

#[test]
fn same_seed_same_bytes_other_seed_other_bytes() {
    let s = scene("unscrew");
    let a = simulate_one(&s, 11, 0, false).expect("demo");
    let b = simulate_one(&s, 11, 0, false).expect("demo");
    let c = simulate_one(&s, 12, 0, false).expect("demo");
    let bytes =
        |e: &manigraph_sim::execution::Execution| mcap::to_bytes(&e.recording).expect("mcap");
    assert_eq!(bytes(&a), bytes(&b));
    assert_ne!(bytes(&a), bytes(&c));
    assert_eq!(
        serde_json::to_string(&a.truth).expect("json"),
        serde_json::to_string(&b.truth).expect("json")
    );
}

fn assert_same(a: &Recording, b: &Recording, time_tolerance: f64) {
    assert_eq!(a.streams.len(), b.streams.len());
    for sa in &a.streams {
        let sb = b
            .streams
            .iter()
            .find(|s| s.name == sa.name)
            .unwrap_or_else(|| panic!("stream {} lost", sa.name));
        assert_eq!(sa.kind, sb.kind, "{}", sa.name);
        assert_eq!(sa.channels, sb.channels, "{}", sa.name);
        assert_eq!(sa.times.len(), sb.times.len(), "{}", sa.name);
        for (x, y) in sa.times.iter().zip(&sb.times) {
            assert!(
                (x - y).abs() <= time_tolerance,
                "{}: time {x} vs {y}",
                sa.name
            );
        }
        assert_eq!(sa.values, sb.values, "{}", sa.name);
    }
}

#[test]
fn mcap_round_trip_keeps_every_stream() {
    let e = simulate_one(&scene("grasp"), 5, 0, false).expect("demo");
    let bytes = mcap::to_bytes(&e.recording).expect("write");
    let back = mcap::parse(Path::new("grasp.mcap"), &bytes).expect("read");
    // Times go through nanoseconds.
    assert_same(&e.recording, &back, 1e-9);
    let kinds: Vec<StreamKind> = back.streams.iter().map(|s| s.kind).collect();
    for kind in [
        StreamKind::Pose,
        StreamKind::ObjectPose,
        StreamKind::Wrench,
        StreamKind::Electrodes,
        StreamKind::Pressure,
        StreamKind::Vibration,
    ] {
        assert!(kinds.contains(&kind), "{kind:?} missing");
    }
}

#[test]
fn csv_round_trip_is_exact_and_the_layout_is_as_documented() {
    let scratch = tempfile::tempdir().expect("temp dir");
    let dir = scratch.path();
    let s = scene("peg");
    let executions = simulate(&s, 1, 1, 21).expect("simulate");
    for e in &executions {
        let path = write_execution(dir, e, OutputFormat::Csv).expect("write");
        let back = csv_recording::read_dir(&path).expect("read");
        assert_same(&e.recording, &back, 0.0);
        assert!(path.join("tool/pose.csv").is_file());
        assert!(path.join("tip0/vibration.csv").is_file());
    }
    assert!(dir.join("demos/peg-demo-000.truth.json").is_file());
    assert!(dir.join("failures/peg-failure-000.truth.json").is_file());
    let truth: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("demos/peg-demo-000.truth.json")).expect("truth"),
    )
    .expect("json");
    assert_eq!(truth["outcome"], "success");
    assert_eq!(truth["primitives"].as_array().map(Vec::len), Some(8));
}

#[test]
fn bad_mcap_gives_an_error_naming_the_file() {
    let e = simulate_one(&scene("unscrew"), 2, 0, false).expect("demo");
    let bytes = mcap::to_bytes(&e.recording).expect("write");
    for (what, data) in [
        ("garbage", b"not an mcap file at all".to_vec()),
        ("truncated", bytes[..bytes.len() / 2].to_vec()),
        ("empty", Vec::new()),
    ] {
        let err = mcap::parse(Path::new("x.mcap"), &data).expect_err(what);
        assert!(err.to_string().starts_with("x.mcap"), "{what}: {err}");
    }
}

#[test]
fn bad_scene_files_name_the_line_or_the_field() {
    let err = Scene::parse("s.json", "{\n  \"name\": 3\n}").expect_err("bad type");
    assert!(err.to_string().starts_with("s.json, line 2"), "{err}");
    let text = include_str!("../scenes/grasp.json").replace("\"speed\": 0.15", "\"speed\": -1");
    let err = Scene::parse("s.json", &text).expect_err("negative speed");
    assert!(err.to_string().contains("steps.reach.speed"), "{err}");
    let text =
        include_str!("../scenes/grasp.json").replace("\"step\": \"descend\"", "\"step\": \"nope\"");
    let err = Scene::parse("s.json", &text).expect_err("unknown step");
    assert!(err.to_string().contains("nope"), "{err}");
    let err = Scene::load("no/such/scene.json").expect_err("missing file");
    assert!(err.to_string().starts_with("no/such/scene.json"), "{err}");
}

#[test]
fn each_shipped_task_has_the_papers_primitive_count_and_its_failures_fail() {
    for (name, primitives) in [("grasp", 5), ("unscrew", 3), ("peg", 8)] {
        let s = scene(name);
        assert_eq!(s.steps.len(), primitives, "{name}");
        for failure in &s.failures {
            let e = manigraph_sim::execution::simulate_failure_kind(&s, &failure.kind, 1)
                .expect("kind")
                .expect("a failed execution");
            assert_eq!(e.truth.outcome, failure.kind);
        }
        let demo = simulate_one(&s, 1, 0, false).expect("demo");
        let names: Vec<&str> = demo
            .truth
            .primitives
            .iter()
            .map(|p| p.name.as_str())
            .collect();
        let expected: Vec<&str> = s.steps.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, expected);
        // Primitives tile the recording.
        for w in demo.truth.primitives.windows(2) {
            assert!(w[0].end == w[1].start && w[0].start < w[0].end);
        }
    }
}

/// The ROS 1 bytes of the ROS 2 message `M` in CDR `data`, its header given the
/// sequence number `seq`.
fn reheader<M>(data: &[u8], seq: u32) -> Vec<u8>
where
    M: for<'de> serde::Deserialize<'de>
        + manigraph::io::ros2::Stamped<Header = manigraph::io::ros2::Header>,
    M::With<manigraph::io::ros1::Header>: serde::Serialize,
{
    use manigraph::io::{ros1, ros2};
    let m: M = ros2::decode(data).expect("cdr");
    let m = m
        .with_header(|h: ros2::Header| {
            Ok::<_, std::num::TryFromIntError>(ros1::Header {
                seq,
                stamp: ros1::Time {
                    secs: u32::try_from(h.stamp.sec)?,
                    nsecs: h.stamp.nanosec,
                },
                frame_id: h.frame_id,
            })
        })
        .expect("after the epoch");
    ros1::encode(&m).expect("ros1")
}

/// `bytes` (an MCAP of ROS 2 messages, as the project writes it) with every message
/// re-serialised as ROS 1 (message encoding `ros1`, schema names without `/msg/`, headers
/// with a sequence number): what `mcap convert` makes of a ROS 1 bag of the same messages.
fn as_ros1(bytes: &[u8]) -> Vec<u8> {
    use manigraph::io::ros2;
    use std::collections::BTreeMap;
    let mut writer = ::mcap::WriteOptions::new()
        .compression(None)
        .profile("ros1")
        .create(std::io::Cursor::new(Vec::new()))
        .expect("writer");
    let mut channels: BTreeMap<u16, u16> = BTreeMap::new();
    for (seq, message) in ::mcap::MessageStream::new(bytes).expect("mcap").enumerate() {
        let message = message.expect("message");
        let channel = &message.channel;
        let schema = channel.schema.as_ref().expect("schema");
        let ros1_name = schema.name.replace("/msg/", "/");
        let seq = seq as u32;
        let data = &message.data;
        let data = match schema.name.as_str() {
            ros2::POSE_STAMPED => reheader::<ros2::PoseStamped>(data, seq),
            ros2::WRENCH_STAMPED => reheader::<ros2::WrenchStamped>(data, seq),
            ros2::JOINT_STATE => reheader::<ros2::JointState>(data, seq),
            ros2::BIOTAC => reheader::<ros2::BioTac>(data, seq),
            other => panic!("unexpected schema {other}"),
        };
        let id = match channels.get(&channel.id) {
            Some(&id) => id,
            None => {
                let schema_id = writer
                    .add_schema(&ros1_name, "ros1msg", &schema.data)
                    .expect("schema");
                let id = writer
                    .add_channel(schema_id, &channel.topic, "ros1", &channel.metadata)
                    .expect("channel");
                channels.insert(channel.id, id);
                id
            }
        };
        let header = ::mcap::records::MessageHeader {
            channel_id: id,
            sequence: seq,
            log_time: message.log_time,
            publish_time: message.publish_time,
        };
        writer
            .write_to_known_channel(&header, &data)
            .expect("write");
    }
    writer.finish().expect("finish");
    writer.into_inner().into_inner()
}

#[test]
fn an_mcap_converted_from_a_ros1_bag_reads_as_its_ros2_twin() {
    let e = simulate_one(&scene("grasp"), 5, 0, false).expect("demo");
    let ros2_bytes = mcap::to_bytes(&e.recording).expect("write");
    let ros1_bytes = as_ros1(&ros2_bytes);
    let ros2 = mcap::parse(Path::new("grasp.mcap"), &ros2_bytes).expect("read ROS 2");
    let ros1 = mcap::parse(Path::new("grasp-ros1.mcap"), &ros1_bytes).expect("read ROS 1");
    assert_same(&ros2, &ros1, 0.0);
    assert!(
        ros1.streams
            .iter()
            .any(|s| s.kind == StreamKind::Electrodes)
    );
}

#[test]
fn a_cut_ros1_message_is_refused_by_its_topic_and_index() {
    let e = simulate_one(&scene("grasp"), 5, 0, false).expect("demo");
    let ros1_bytes = as_ros1(&mcap::to_bytes(&e.recording).expect("write"));
    // The same file with the first wrench message two bytes short.
    let mut writer = ::mcap::WriteOptions::new()
        .compression(None)
        .create(std::io::Cursor::new(Vec::new()))
        .expect("writer");
    let mut cut = false;
    let mut ids = std::collections::BTreeMap::new();
    for message in ::mcap::MessageStream::new(&ros1_bytes).expect("mcap") {
        let mut message = message.expect("message");
        if !cut && message.channel.topic == "/wrist/wrench" {
            let n = message.data.len();
            message.data = message.data[..n - 2].to_vec().into();
            cut = true;
        }
        let channel = &message.channel;
        let id = *ids.entry(channel.id).or_insert_with(|| {
            let schema = channel.schema.as_ref().expect("schema");
            let s = writer
                .add_schema(&schema.name, &schema.encoding, &schema.data)
                .expect("schema");
            writer
                .add_channel(
                    s,
                    &channel.topic,
                    &channel.message_encoding,
                    &channel.metadata,
                )
                .expect("channel")
        });
        let header = ::mcap::records::MessageHeader {
            channel_id: id,
            sequence: message.sequence,
            log_time: message.log_time,
            publish_time: message.publish_time,
        };
        writer
            .write_to_known_channel(&header, &message.data)
            .expect("write");
    }
    writer.finish().expect("finish");
    let bytes = writer.into_inner().into_inner();
    let err = mcap::parse(Path::new("cut.mcap"), &bytes).expect_err("refused");
    let text = err.to_string();
    assert!(
        text.starts_with("cut.mcap")
            && text.contains("topic /wrist/wrench, message ")
            && text.contains("ROS 1"),
        "{text}"
    );
}

/// A ROS 1 bag (format 2.0, one uncompressed chunk) of the messages of `ros1_mcap`, an
/// MCAP of ROS 1 messages: as `rosbag record` would have written them. The layout is the
/// bag format's: records of a header (length-prefixed `name=value` fields) and data.
fn as_bag(ros1_mcap: &[u8]) -> Vec<u8> {
    fn fields(fields: &[(&str, &[u8])]) -> Vec<u8> {
        let mut out = Vec::new();
        for (name, value) in fields {
            out.extend_from_slice(&((name.len() + 1 + value.len()) as u32).to_le_bytes());
            out.extend_from_slice(name.as_bytes());
            out.push(b'=');
            out.extend_from_slice(value);
        }
        out
    }
    fn record(header: &[(&str, &[u8])], data: &[u8]) -> Vec<u8> {
        let header = fields(header);
        let mut out = (header.len() as u32).to_le_bytes().to_vec();
        out.extend_from_slice(&header);
        out.extend_from_slice(&(data.len() as u32).to_le_bytes());
        out.extend_from_slice(data);
        out
    }
    let mut connections: Vec<Vec<u8>> = Vec::new();
    let mut chunk = Vec::new();
    let mut seen = std::collections::BTreeMap::new();
    for message in ::mcap::MessageStream::new(ros1_mcap).expect("mcap") {
        let message = message.expect("message");
        let channel = &message.channel;
        let conn = u32::from(channel.id).to_le_bytes();
        if seen.insert(channel.id, ()).is_none() {
            let schema = channel.schema.as_ref().expect("schema");
            let info = fields(&[
                ("topic", channel.topic.as_bytes()),
                ("type", schema.name.as_bytes()),
                ("md5sum", &[b'0'; 32]),
                ("message_definition", &schema.data),
            ]);
            let c = record(
                &[
                    ("op", &[0x07]),
                    ("conn", &conn),
                    ("topic", channel.topic.as_bytes()),
                ],
                &info,
            );
            chunk.extend_from_slice(&c);
            connections.push(c);
        }
        let t = message.log_time;
        let mut time = ((t / 1_000_000_000) as u32).to_le_bytes().to_vec();
        time.extend_from_slice(&((t % 1_000_000_000) as u32).to_le_bytes());
        chunk.extend_from_slice(&record(
            &[("op", &[0x02]), ("conn", &conn), ("time", &time)],
            &message.data,
        ));
    }
    let size = (chunk.len() as u32).to_le_bytes();
    let chunk = record(
        &[("op", &[0x05]), ("compression", b"none"), ("size", &size)],
        &chunk,
    );
    let header = |index_pos: u64| {
        record(
            &[
                ("op", &[0x03]),
                ("index_pos", &index_pos.to_le_bytes()),
                ("conn_count", &(connections.len() as u32).to_le_bytes()),
                ("chunk_count", &1u32.to_le_bytes()),
            ],
            &[b' '; 64],
        )
    };
    let magic = b"#ROSBAG V2.0\n";
    let index_pos = (magic.len() + header(0).len() + chunk.len()) as u64;
    let mut out = magic.to_vec();
    out.extend_from_slice(&header(index_pos));
    out.extend_from_slice(&chunk);
    for c in &connections {
        out.extend_from_slice(c);
    }
    out
}

#[test]
fn a_ros1_bag_reads_as_the_mcap_of_the_same_messages() {
    let e = simulate_one(&scene("grasp"), 5, 0, false).expect("demo");
    let ros2_bytes = mcap::to_bytes(&e.recording).expect("write");
    let dir = tempfile::tempdir().expect("dir");
    let bag = dir.path().join("grasp.bag");
    std::fs::write(&bag, as_bag(&as_ros1(&ros2_bytes))).expect("write bag");
    let from_bag = manigraph::io::recording::read(&bag, None).expect("read bag");
    let from_mcap = mcap::parse(Path::new("grasp.mcap"), &ros2_bytes).expect("read");
    assert_same(&from_mcap, &from_bag, 0.0);
    // Not a bag: named, and said so.
    let fake = dir.path().join("fake.bag");
    std::fs::write(&fake, b"#ROSBAG V1.2\nnothing").expect("write");
    let err = manigraph::io::recording::read(&fake, None).expect_err("refused");
    assert!(
        err.to_string().contains("fake.bag") && err.to_string().contains("not a ROS 1 bag"),
        "{err}"
    );
}
