//! ROS 2 bags: the fixtures (`fixtures/rosbag2`, written by the `rosbags` library,
//! `scripts/make_ros_fixtures.py`) read back as the HIRO trials they were made of and as
//! the BioTac frames the script made; split bags, lone files and bad bags.

mod common;
use common::{biotac_frame, fixtures};

use std::path::{Path, PathBuf};

use manigraph::io::hiro;
use manigraph::io::recording::{self, RecordingFormat};
use manigraph::io::rosbag2::{self, Compression, Storage};
use manigraph::signals::{Recording, Stream, StreamKind};
use rusqlite::Connection;

fn bag(name: &str) -> PathBuf {
    fixtures().join("rosbag2").join(name)
}

fn trial(name: &str) -> Recording {
    hiro::read_trial(&fixtures().join("hiro_snap").join(name)).expect("HIRO trial")
}

fn stream<'a>(r: &'a Recording, name: &str) -> &'a Stream {
    r.streams
        .iter()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("no stream {name}"))
}

/// The bag's pose and wrench against the trial's: the same times to the nanosecond the
/// stamps hold, the wrench's and the position's numbers unchanged (CDR carries float64),
/// the orientation the same rotation (a quaternion's sign is free).
fn assert_same_as_trial(bag: &Recording, trial: &Recording) {
    let names: Vec<&str> = bag.streams.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["pose", "wrench"]);
    for kind in [StreamKind::Pose, StreamKind::Wrench] {
        let (ours, theirs) = (
            bag.stream(kind).expect("bag stream"),
            trial.stream(kind).expect("trial stream"),
        );
        assert_eq!(ours.times.len(), theirs.times.len(), "{kind:?} rows");
        for (a, b) in ours.times.iter().zip(&theirs.times) {
            assert!((a - b).abs() < 1e-9, "{kind:?}: time {a} against {b}");
        }
        for i in 0..ours.times.len() {
            let (a, b) = (ours.row(i), theirs.row(i));
            if kind == StreamKind::Wrench {
                assert_eq!(a, b, "wrench row {i}");
                continue;
            }
            assert_eq!(a[..3], b[..3], "position row {i}");
            let dot: f64 = (3..7).map(|j| a[j] * b[j]).sum();
            assert!(
                (dot.abs() - 1.0).abs() < 1e-12,
                "orientation row {i}: {a:?} {b:?}"
            );
        }
    }
}

#[test]
fn a_sqlite3_bag_reads_as_the_trial_it_was_written_from() {
    let r = rosbag2::read(&bag("sqlite3")).expect("reads");
    assert_same_as_trial(&r, &trial("failure/E-06"));
    let pose = r.stream(StreamKind::Pose).expect("pose");
    assert_eq!(pose.channels, ["x", "y", "z", "qw", "qx", "qy", "qz"]);
    // One of its files alone reads the same.
    let file = bag("sqlite3").join("sqlite3.db3");
    assert_eq!(rosbag2::read(&file).expect("reads"), r);
}

#[test]
fn a_bag_compressed_as_a_file_reads_as_its_trial() {
    let info = rosbag2::read_metadata(&bag("sqlite3_file_zstd")).expect("metadata");
    assert_eq!(info.storage, Storage::Sqlite3);
    assert_eq!(info.compression, Compression::File);
    assert_eq!(info.files, [PathBuf::from("sqlite3_file_zstd.db3.zstd")]);
    let r = rosbag2::read(&bag("sqlite3_file_zstd")).expect("reads");
    assert_same_as_trial(&r, &trial("success/S-02"));
}

fn assert_biotac_bag(r: &Recording) {
    let names: Vec<&str> = r.streams.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "finger/electrodes",
            "finger/pressure",
            "finger/temperature",
            "finger/vibration",
            "gripper/joints"
        ]
    );
    let (electrodes, pressure, temperature, vibration, joints) = (
        stream(r, "finger/electrodes"),
        stream(r, "finger/pressure"),
        stream(r, "finger/temperature"),
        stream(r, "finger/vibration"),
        stream(r, "gripper/joints"),
    );
    assert_eq!(electrodes.kind, StreamKind::Electrodes);
    assert_eq!(joints.kind, StreamKind::Other);
    assert_eq!(joints.channels, ["finger_a", "finger_b"]);
    assert_eq!(electrodes.times.len(), 300);
    assert_eq!(vibration.times.len(), 300 * 22);
    for i in 0..300 {
        let t = 1.0 + 0.01 * i as f64;
        let (e, pdc, tac, tdc, pac) = biotac_frame(i);
        assert!((electrodes.times[i] - t).abs() < 1e-9, "frame {i} at {t}");
        assert_eq!(electrodes.row(i), e, "electrodes of frame {i}");
        assert_eq!(pressure.row(i), [pdc]);
        assert_eq!(temperature.row(i), [tac, tdc]);
        assert_eq!(vibration.values[22 * i..22 * (i + 1)], pac);
        // The last vibration sample of a frame is at its stamp, 1/2200 s apart.
        assert!((vibration.times[22 * i + 21] - t).abs() < 1e-9);
        assert!((vibration.times[22 * i] - (t - 21.0 / 2200.0)).abs() < 1e-9);
        assert_eq!(joints.row(i), [0.01 * i as f64, -0.5 + 0.002 * i as f64]);
    }
}

#[test]
fn bags_compressed_by_message_and_in_mcap_storage_read_their_tactile_frames() {
    let sqlite = rosbag2::read(&bag("sqlite3_message_zstd")).expect("reads");
    assert_biotac_bag(&sqlite);
    // Alone, the .db3 is still decompressed message by message, as the metadata beside
    // it says.
    let file = bag("sqlite3_message_zstd").join("sqlite3_message_zstd.db3");
    assert_eq!(rosbag2::read(&file).expect("reads"), sqlite);
    let info = rosbag2::read_metadata(&bag("mcap_file_zstd")).expect("metadata");
    assert_eq!(
        (info.storage, info.compression),
        (Storage::Mcap, Compression::File)
    );
    assert_eq!(
        rosbag2::read(&bag("mcap_file_zstd")).expect("reads"),
        sqlite
    );
    // Files compressed as a whole, given alone: read as the metadata beside them lists them.
    let file = bag("mcap_file_zstd").join("mcap_file_zstd.mcap.zstd");
    assert_eq!(rosbag2::read(&file).expect("reads"), sqlite);
    let file = bag("sqlite3_file_zstd").join("sqlite3_file_zstd.db3.zstd");
    assert_same_as_trial(
        &rosbag2::read(&file).expect("reads"),
        &trial("success/S-02"),
    );
}

#[test]
fn bags_and_their_files_are_recordings_by_their_path() {
    for path in [
        bag("sqlite3"),
        bag("mcap_file_zstd"),
        bag("sqlite3/sqlite3.db3"),
    ] {
        assert_eq!(
            RecordingFormat::infer(&path),
            Some(RecordingFormat::Rosbag2),
            "{}",
            path.display()
        );
    }
    let r = recording::read(&bag("sqlite3"), None).expect("reads");
    assert_eq!(r.streams.len(), 2);
    // A metadata.yaml of something else does not make a folder of CSV streams a bag.
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::write(dir.path().join("metadata.yaml"), "operator: me\n").expect("writes");
    std::fs::write(dir.path().join("wrench.csv"), "t,fx\n0,1\n0.1,2\n").expect("writes");
    assert_eq!(
        RecordingFormat::infer(dir.path()),
        Some(RecordingFormat::CsvFolder)
    );
}

/// A copy of the E-06 bag's rows, split at `split` (a bag timestamp, ns) into two files
/// written by SQLite here, each with its own topics table — ids swapped in the second, as
/// a file need not number them as the one before did.
fn split_bag(dir: &Path, split: i64) -> [PathBuf; 2] {
    let source = Connection::open(bag("sqlite3").join("sqlite3.db3")).expect("opens");
    let mut rows = source
        .prepare("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id")
        .expect("prepares");
    let rows: Vec<(i64, i64, Vec<u8>)> = rows
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))
        .expect("queries")
        .map(|r| r.expect("row"))
        .collect();
    let topics: Vec<(i64, String, String)> = source
        .prepare("SELECT id, name, type FROM topics ORDER BY id")
        .expect("prepares")
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))
        .expect("queries")
        .map(|r| r.expect("row"))
        .collect();
    let files = [dir.join("split_0.db3"), dir.join("split_1.db3")];
    for (part, file) in files.iter().enumerate() {
        let db = Connection::open(file).expect("creates");
        db.execute_batch(
            "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
                 serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
             CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,
                 timestamp INTEGER NOT NULL, data BLOB NOT NULL);",
        )
        .expect("tables");
        let new_id = |id: i64| if part == 1 { 3 - id } else { id };
        for (id, name, message_type) in &topics {
            db.execute(
                "INSERT INTO topics VALUES (?1, ?2, ?3, 'cdr', '')",
                rusqlite::params![new_id(*id), name, message_type],
            )
            .expect("topic");
        }
        for (topic, t, data) in rows.iter().filter(|r| (r.1 >= split) == (part == 1)) {
            db.execute(
                "INSERT INTO messages (topic_id, timestamp, data) VALUES (?1, ?2, ?3)",
                rusqlite::params![new_id(*topic), t, data],
            )
            .expect("message");
        }
    }
    files
}

#[test]
fn a_bag_split_into_files_is_one_recording() {
    let whole = rosbag2::read(&bag("sqlite3")).expect("reads");
    let dir = tempfile::tempdir().expect("tempdir");
    split_bag(dir.path(), 4_000_000_000);
    // Without its metadata.yaml (a recording stopped before writing it): the .db3 files
    // in the order of their names.
    assert_eq!(rosbag2::read(dir.path()).expect("reads"), whole);
    // With it, in the order it lists them, under the folder's name as ROS before Humble
    // wrote them.
    let metadata = "rosbag2_bagfile_information:\n  version: 4\n  storage_identifier: sqlite3\n  \
                    relative_file_paths:\n    - bag/split_0.db3\n    - bag/split_1.db3\n  \
                    compression_format: \"\"\n  compression_mode: \"\"\n";
    std::fs::write(dir.path().join("metadata.yaml"), metadata).expect("writes");
    assert_eq!(rosbag2::read(dir.path()).expect("reads"), whole);
    // Listed the other way round, the second file's times come first: not increasing.
    let swapped = metadata
        .replace("split_0", "split_x")
        .replace("split_1", "split_0")
        .replace("split_x", "split_1");
    std::fs::write(dir.path().join("metadata.yaml"), swapped).expect("writes");
    let err = rosbag2::read(dir.path()).expect_err("times go back");
    assert!(err.message.contains("is not after the one before"), "{err}");
}

fn with_metadata(text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::copy(
        bag("sqlite3").join("sqlite3.db3"),
        dir.path().join("sqlite3.db3"),
    )
    .expect("copies");
    std::fs::write(dir.path().join("metadata.yaml"), text).expect("writes");
    let path = dir.path().to_path_buf();
    (dir, path)
}

#[test]
fn bad_metadata_is_refused_by_field_and_line() {
    let good = std::fs::read_to_string(bag("sqlite3").join("metadata.yaml")).expect("reads");
    let cases = [
        (
            good.replace("storage_identifier: sqlite3", "storage_identifier: rocksdb"),
            "storage_identifier: \"rocksdb\" is not a storage this reader knows",
        ),
        (
            good.replace("compression_mode: ''", "compression_mode: chunk"),
            "compression_mode: \"chunk\" is not FILE, MESSAGE or empty",
        ),
        (
            good.replace("compression_mode: ''", "compression_mode: message")
                .replace("compression_format: ''", "compression_format: lz4"),
            "compression_format: \"lz4\" is not a compression this reader knows (zstd)",
        ),
        (
            good.replace("- sqlite3.db3", "- missing.db3"),
            "relative_file_paths: missing.db3 is not a file in",
        ),
        (
            good.replace("storage_identifier: sqlite3", "storage_identifier: mcap")
                .replace("compression_mode: ''", "compression_mode: MESSAGE")
                .replace("compression_format: ''", "compression_format: zstd"),
            "MESSAGE compression of MCAP storage is not read",
        ),
        (
            good.replace("rosbag2_bagfile_information:", "bagfile:"),
            "no rosbag2_bagfile_information mapping",
        ),
    ];
    for (text, expected) in cases {
        let (_dir, path) = with_metadata(&text);
        let err = rosbag2::read(&path).expect_err(expected);
        assert_eq!(err.path, path.join("metadata.yaml"), "{err}");
        assert!(err.message.contains(expected), "{err}");
        let key = expected.split(':').next().unwrap_or_default();
        if let Some(line) = text
            .lines()
            .position(|l| l.trim_start().starts_with(&format!("{key}:")))
        {
            assert_eq!(err.line, Some(line + 1), "{err}");
        }
    }
    let (_dir, path) = with_metadata("rosbag2_bagfile_information: [unclosed\n");
    let err = rosbag2::read(&path).expect_err("not YAML");
    assert!(err.message.starts_with("not YAML"), "{err}");
    assert!(err.line.is_some(), "{err}");
    // Said to be compressed by message when it is not: the message is named.
    let (_dir, path) = with_metadata(
        &good
            .replace("compression_mode: ''", "compression_mode: MESSAGE")
            .replace("compression_format: ''", "compression_format: zstd"),
    );
    let err = rosbag2::read(&path).expect_err("not compressed");
    assert_eq!(err.path, path.join("sqlite3.db3"));
    assert!(
        err.message.starts_with("message 0: not zstd-compressed"),
        "{err}"
    );
}

#[test]
fn bad_storage_files_are_refused_by_file_and_message() {
    let dir = tempfile::tempdir().expect("tempdir");
    // Not a database at all.
    let junk = dir.path().join("junk.db3");
    std::fs::write(
        &junk,
        b"these bytes are no SQLite database, whatever their name says",
    )
    .expect("writes");
    let err = rosbag2::read(&junk).expect_err("not SQLite");
    assert_eq!(err.path, junk);
    assert!(err.message.contains("not a rosbag2 sqlite3 file"), "{err}");
    // A database without the tables of a bag.
    let empty = dir.path().join("empty.db3");
    Connection::open(&empty)
        .and_then(|db| db.execute_batch("CREATE TABLE other(x INTEGER);"))
        .expect("creates");
    let err = rosbag2::read(&empty).expect_err("no topics table");
    assert!(err.message.contains("its topics table"), "{err}");
    // A message of a topic the file does not list, and a message whose bytes are no CDR.
    let [first, _] = split_bag(dir.path(), i64::MAX);
    let db = Connection::open(&first).expect("opens");
    db.execute("UPDATE messages SET topic_id = 9 WHERE id = 5", [])
        .expect("updates");
    let err = rosbag2::read(&first).expect_err("unknown topic");
    assert_eq!(
        err.message,
        "message 4: topic id 9 is not in the topics table"
    );
    db.execute(
        "UPDATE messages SET topic_id = 1, data = x'0001' WHERE id = 5",
        [],
    )
    .expect("updates");
    let err = rosbag2::read(&first).expect_err("not CDR");
    assert!(err.message.starts_with("message 4: topic /pose: "), "{err}");
    // A folder that is no bag.
    let none = tempfile::tempdir().expect("tempdir");
    let err = rosbag2::read(none.path()).expect_err("no bag");
    assert!(
        err.message.contains("no metadata.yaml and no .db3 files"),
        "{err}"
    );
}
