//! LeRobot datasets: the fixtures (`fixtures/lerobot`, two HIRO trials written by pyarrow,
//! `scripts/make_lerobot_fixtures.py`) read back as the HIRO reader reads the trials, and
//! bad tables are refused by file, row and column.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::builder::{FixedSizeListBuilder, Float64Builder, ListBuilder};
use arrow_array::{ArrayRef, Float64Array, Int64Array, RecordBatch};
use manigraph::io::lerobot::{self, LeRobotOptions};
use manigraph::io::recording::{self, RecordingFormat};
use manigraph::io::{ReadError, hiro};
use manigraph::signals::{Recording, Stream, StreamKind};
use parquet::arrow::ArrowWriter;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// The HIRO trials the fixtures hold, in the order of their episodes.
fn trials() -> [Recording; 2] {
    ["success/S-02", "failure/E-06"]
        .map(|t| hiro::read_trial(&fixtures().join("hiro_snap").join(t)).expect("HIRO trial"))
}

fn kinds(pairs: &[(&str, StreamKind)]) -> LeRobotOptions {
    LeRobotOptions {
        kinds: pairs.iter().map(|(c, k)| (c.to_string(), *k)).collect(),
        ..LeRobotOptions::default()
    }
}

fn assert_close(a: &Stream, b: &Stream, values: f64, times: f64) {
    assert_eq!(a.times.len(), b.times.len(), "{} rows", a.name);
    assert_eq!(a.dim(), b.dim(), "{} channels", a.name);
    for (x, y) in a.times.iter().zip(&b.times) {
        assert!((x - y).abs() <= times, "{}: time {x} against {y}", a.name);
    }
    for (x, y) in a.values.iter().zip(&b.values) {
        assert!(
            (x - y).abs() <= values * (1.0 + y.abs()),
            "{}: {x} against {y}",
            a.name
        );
    }
}

#[test]
fn a_v2_dataset_reads_as_the_trials_it_was_written_from() {
    let root = fixtures().join("lerobot/v2.1");
    let episodes = lerobot::read_episodes(&root, &LeRobotOptions::default()).expect("reads");
    assert_eq!(episodes.iter().map(|e| e.index).collect::<Vec<_>>(), [0, 1]);
    assert_eq!(episodes[1].name(), "episode_000001");
    for (episode, trial) in episodes.iter().zip(trials()) {
        let r = &episode.recording;
        assert_eq!(
            r.streams.len(),
            2,
            "pose and wrench, no bookkeeping columns"
        );
        let pose = r
            .stream(StreamKind::Pose)
            .expect("observation.pose is a pose");
        let wrench = r.stream(StreamKind::Wrench).expect("observation.wrench");
        assert_eq!(pose.name, "observation/pose");
        assert_eq!(pose.channels, ["x", "y", "z", "qw", "qx", "qy", "qz"]);
        // Channel names from an object holding one list.
        assert_eq!(wrench.channels, ["fx", "fy", "fz", "mx", "my", "mz"]);
        // float64 columns: the same numbers as the text the trial was parsed from.
        let hiro_wrench = trial.stream(StreamKind::Wrench).expect("wrench");
        assert_eq!(wrench.times, hiro_wrench.times);
        assert_eq!(wrench.values, hiro_wrench.values);
        assert_close(
            pose,
            trial.stream(StreamKind::Pose).expect("pose"),
            1e-12,
            0.0,
        );
    }
}

#[test]
fn a_v3_file_of_float32_episodes_reads_with_the_kinds_given() {
    let root = fixtures().join("lerobot/v3.0");
    let options = kinds(&[
        ("observation.state", StreamKind::Pose),
        ("observation.force_torque", StreamKind::Wrench),
    ]);
    let episodes = lerobot::read_episodes(&root, &options).expect("reads");
    assert_eq!(episodes.len(), 2);
    for (episode, trial) in episodes.iter().zip(trials()) {
        let r = &episode.recording;
        // The image and the string columns are not streams.
        let names: Vec<&str> = r.streams.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["observation/state", "observation/force_torque"]);
        // Times from frame_index / fps (200); float32 values to float32's precision.
        for kind in [StreamKind::Pose, StreamKind::Wrench] {
            let ours = r.stream(kind).expect("stream");
            assert_close(ours, trial.stream(kind).expect("trial stream"), 2e-6, 1e-9);
        }
    }
    // Without the kinds, the state is what its name says: six values, named.
    let plain = lerobot::read_episode(&root, 1, &LeRobotOptions::default()).expect("reads");
    let state = &plain.streams[0];
    assert_eq!(state.kind, StreamKind::Other);
    assert_eq!(state.channels, ["x", "y", "z", "roll", "pitch", "yaw"]);
    assert_eq!(state.times.len(), 2001);
}

#[test]
fn one_episode_is_picked_from_a_file_of_several() {
    let root = fixtures().join("lerobot/v3.0");
    let file = root.join("data/chunk-000/file-000.parquet");
    let err = lerobot::read_single(&root, &LeRobotOptions::default()).expect_err("two episodes");
    assert_eq!(err.path, root);
    assert!(err.message.contains("2 episodes (0 … 1)"), "{err}");
    let one = lerobot::read_episode(&file, 0, &LeRobotOptions::default()).expect("episode 0");
    assert_eq!(one.streams[0].times.len(), 6659);
    let err = lerobot::read_episode(&root, 7, &LeRobotOptions::default()).expect_err("none");
    assert!(err.message.contains("no episode 7"), "{err}");
}

#[test]
fn datasets_and_their_files_are_recordings_by_their_path() {
    let root = fixtures().join("lerobot/v2.1");
    let file = root.join("data/chunk-000/episode_000001.parquet");
    assert_eq!(
        RecordingFormat::infer(&root),
        Some(RecordingFormat::LeRobot)
    );
    assert_eq!(
        RecordingFormat::infer(&file),
        Some(RecordingFormat::LeRobot)
    );
    // A file alone still finds its dataset's info.json two folders up: names and kinds.
    let r = recording::read(&file, None).expect("reads");
    let wrench = r.stream(StreamKind::Wrench).expect("wrench");
    assert_eq!(wrench.channels[0], "fx");
    assert_eq!(wrench.times.len(), 2001);
    // An episode chosen of a dataset by its path; a choice made of a recording of another
    // format is refused.
    let choice = recording::Choice {
        lerobot: recording::LeRobotChoice {
            episode: Some(1),
            options: kinds(&[("observation.state", StreamKind::Pose)]),
        },
        ..recording::Choice::default()
    };
    let v3 = fixtures().join("lerobot/v3.0");
    let r = recording::read_chosen(&v3, None, &choice).expect("episode 1");
    assert_eq!(r.stream(StreamKind::Pose).expect("pose").times.len(), 2001);
    let trial = fixtures().join("hiro_snap/failure/E-06");
    let err = recording::read_chosen(&trial, None, &choice).expect_err("not LeRobot");
    assert!(err.message.contains("are for LeRobot datasets"), "{err}");
}

#[test]
fn a_lerobot_episode_segments_as_the_trial_does() {
    use manigraph::segment::defaults::SegmentSettings;
    use manigraph::skills::DemoSegmentation;
    let episode = lerobot::read_episode(
        &fixtures().join("lerobot/v2.1"),
        0,
        &LeRobotOptions::default(),
    )
    .expect("reads");
    let [trial, _] = trials();
    // The same streams in the order the HIRO reader gives them.
    let reordered = Recording {
        streams: vec![episode.streams[1].clone(), episode.streams[0].clone()],
    };
    let segmentation = DemoSegmentation {
        settings: SegmentSettings::timed_default(),
        ..DemoSegmentation::default()
    };
    let ours = segmentation.segment("S-02", &reordered).expect("segments");
    let theirs = segmentation.segment("S-02", &trial).expect("segments");
    assert!(ours.segments.len() > 2);
    assert_eq!(ours.segments, theirs.segments);
}

// Tables written here, for what the fixtures do not hold.

/// A table of `timestamp` and the list column `column` with the rows `values` (`None`: a
/// null), written to a temporary `episode.parquet`.
fn write_table(
    timestamps: &[f64],
    column: &str,
    values: &[Option<Vec<f64>>],
) -> (tempfile::TempDir, PathBuf) {
    let mut list = ListBuilder::new(Float64Builder::new());
    for row in values {
        match row {
            Some(v) => {
                list.values().append_slice(v);
                list.append(true);
            }
            None => list.append(false),
        }
    }
    let batch = RecordBatch::try_from_iter([
        (
            "timestamp",
            Arc::new(Float64Array::from(timestamps.to_vec())) as ArrayRef,
        ),
        (column, Arc::new(list.finish()) as ArrayRef),
    ])
    .expect("batch");
    write_batch(&batch)
}

fn write_batch(batch: &RecordBatch) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("episode.parquet");
    let file = std::fs::File::create(&path).expect("create");
    let mut writer = ArrowWriter::try_new(file, batch.schema(), None).expect("writer");
    writer.write(batch).expect("write");
    writer.close().expect("close");
    (dir, path)
}

fn refused(path: &Path) -> ReadError {
    lerobot::read_single(path, &LeRobotOptions::default()).expect_err("refused")
}

#[test]
fn bad_tables_are_refused_by_file_row_and_column() {
    let row = Some(vec![0.0, 1.0, 2.0]);
    let (_d, path) = write_table(
        &[0.0, 0.1, 0.1],
        "observation.state",
        &[row.clone(), row.clone(), row.clone()],
    );
    let err = refused(&path);
    assert_eq!(err.path, path);
    assert!(
        err.message
            .starts_with("row 3: time 0.1 s does not increase"),
        "{err}"
    );

    let (_d, path) = write_table(
        &[0.0, 0.1],
        "observation.state",
        &[row.clone(), Some(vec![1.0])],
    );
    let err = refused(&path);
    assert!(
        err.message.contains(
            "row 2: column observation.state has 1 values, 3 in the episode's rows before"
        ),
        "{err}"
    );

    let (_d, path) = write_table(&[0.0, 0.1], "observation.state", &[row.clone(), None]);
    assert!(
        refused(&path)
            .message
            .contains("row 2: column observation.state is empty (null)")
    );

    let (_d, path) = write_table(
        &[0.0, 0.1],
        "observation.state",
        &[row.clone(), Some(vec![0.0, f64::NAN, 1.0])],
    );
    assert!(
        refused(&path)
            .message
            .contains("row 2: column observation.state holds NaN")
    );

    let (_d, path) = write_table(&[0.0], "observation.pose", &[Some(vec![0.0; 5])]);
    let err = refused(&path);
    assert!(
        err.message
            .contains("column observation.pose: a pose has 7 values"),
        "{err}"
    );

    // A quaternion of zeros has no rotation to read.
    let (_d, path) = write_table(&[0.0], "observation.pose", &[Some(vec![0.0; 7])]);
    assert!(
        refused(&path).message.contains("has no direction"),
        "{}",
        refused(&path)
    );

    let (_d, path) = write_table(&[0.0], "observation.wrench", &[Some(vec![0.0; 5])]);
    assert!(refused(&path).message.contains("a wrench has 6 values"));

    // No timestamps, and no info.json to give the frame rate.
    let batch = RecordBatch::try_from_iter([
        (
            "frame_index",
            Arc::new(Int64Array::from(vec![0, 1])) as ArrayRef,
        ),
        (
            "observation.state",
            Arc::new(Float64Array::from(vec![0.5, 0.7])) as ArrayRef,
        ),
    ])
    .expect("batch");
    let (_d, path) = write_batch(&batch);
    assert!(
        refused(&path).message.contains("no timestamp column"),
        "{}",
        refused(&path)
    );

    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("not.parquet");
    std::fs::write(&path, "timestamp,x\n0,1\n").expect("write");
    assert!(refused(&path).message.starts_with("not a Parquet file"));
}

#[test]
fn unnamed_quaternion_poses_and_scalar_columns_read() {
    let mut list = FixedSizeListBuilder::new(Float64Builder::new(), 7);
    for x in [0.0, 1.0] {
        // Unnamed: x y z qw qx qy qz, the quaternion not yet of unit length.
        list.values()
            .append_slice(&[x, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0]);
        list.append(true);
    }
    let batch = RecordBatch::try_from_iter([
        (
            "timestamp",
            Arc::new(Float64Array::from(vec![0.0, 0.5])) as ArrayRef,
        ),
        ("observation.pose", Arc::new(list.finish()) as ArrayRef),
        (
            "gripper",
            Arc::new(Float64Array::from(vec![0.04, 0.02])) as ArrayRef,
        ),
        // A decimal column, which the reader does not convert: left out, not an error.
        (
            "price",
            Arc::new(
                arrow_array::Decimal128Array::from(vec![150_i128, 275])
                    .with_precision_and_scale(10, 2)
                    .expect("decimal"),
            ) as ArrayRef,
        ),
    ])
    .expect("batch");
    let (_d, path) = write_batch(&batch);
    let r = lerobot::read_single(&path, &LeRobotOptions::default()).expect("reads");
    let pose = r.stream(StreamKind::Pose).expect("pose");
    assert_eq!(pose.row(1), [1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    assert_eq!(
        r.streams.len(),
        2,
        "pose and gripper, not the decimal column"
    );
    let gripper = &r.streams[1];
    assert_eq!((gripper.name.as_str(), gripper.dim()), ("gripper", 1));
    assert_eq!(gripper.values, [0.04, 0.02]);
}

#[test]
fn outcomes_are_not_streams_and_one_task_is_kept() {
    use arrow_array::BooleanArray;
    // Episodes 4 and 5 of tasks 0 and 1, each two rows, with a done flag.
    let batch = RecordBatch::try_from_iter([
        (
            "timestamp",
            Arc::new(Float64Array::from(vec![0.0, 0.1, 0.0, 0.1])) as ArrayRef,
        ),
        (
            "episode_index",
            Arc::new(Int64Array::from(vec![4, 4, 5, 5])) as ArrayRef,
        ),
        (
            "task_index",
            Arc::new(Int64Array::from(vec![0, 0, 1, 1])) as ArrayRef,
        ),
        (
            "action",
            Arc::new(Float64Array::from(vec![1.0, 2.0, 3.0, 4.0])) as ArrayRef,
        ),
        (
            "next.done",
            Arc::new(BooleanArray::from(vec![false, true, false, true])) as ArrayRef,
        ),
    ])
    .expect("batch");
    let (_d, path) = write_batch(&batch);
    let all = lerobot::read_episodes(&path, &LeRobotOptions::default()).expect("reads");
    assert_eq!(all.iter().map(|e| e.index).collect::<Vec<_>>(), [4, 5]);
    let names: Vec<&str> = all[0]
        .recording
        .streams
        .iter()
        .map(|s| s.name.as_str())
        .collect();
    assert_eq!(
        names,
        ["action"],
        "next.done labels the episode, it is no signal"
    );
    let task = LeRobotOptions {
        task: Some(1),
        ..LeRobotOptions::default()
    };
    assert_eq!(
        lerobot::episode_indices(&path, &LeRobotOptions::default()).expect("indices"),
        [4, 5]
    );
    assert_eq!(
        lerobot::episode_indices(&path, &task).expect("indices"),
        [5]
    );
    let kept = lerobot::read_episodes(&path, &task).expect("reads");
    assert_eq!(kept.len(), 1);
    assert_eq!(
        (kept[0].index, kept[0].recording.streams[0].values.clone()),
        (5, vec![3.0, 4.0])
    );
    // A task asked of a table without task indices.
    let (_d, path) = write_table(&[0.0], "action", &[Some(vec![1.0])]);
    let err = lerobot::read_episodes(&path, &task).expect_err("no task_index");
    assert!(err.message.contains("no task_index column"), "{err}");
    let err = lerobot::episode_indices(&path, &task).expect_err("no task_index");
    assert!(err.message.contains("no task_index column"), "{err}");
    // Without episode indices, the rows are episode 0's.
    let plain = LeRobotOptions::default();
    assert_eq!(
        lerobot::episode_indices(&path, &plain).expect("indices"),
        [0]
    );
}

#[test]
fn an_episode_is_read_from_its_row_groups_alone() {
    use parquet::file::properties::WriterProperties;
    // Episodes 0, 1, 2 in row groups of two rows: file rows 1–2, 3–4, 5–6. Row 4 holds a
    // NaN, row 6 has no episode index.
    let batch = RecordBatch::try_from_iter([
        (
            "timestamp",
            Arc::new(Float64Array::from(vec![0.0, 0.1, 0.0, 0.1, 0.0, 0.1])) as ArrayRef,
        ),
        (
            "episode_index",
            Arc::new(Int64Array::from(vec![
                Some(0),
                Some(0),
                Some(1),
                Some(1),
                Some(2),
                None,
            ])) as ArrayRef,
        ),
        (
            "action",
            Arc::new(Float64Array::from(vec![1.0, 2.0, 3.0, f64::NAN, 5.0, 6.0])) as ArrayRef,
        ),
    ])
    .expect("batch");
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("file-000.parquet");
    let properties = WriterProperties::builder()
        .set_max_row_group_row_count(Some(2))
        .build();
    let file = std::fs::File::create(&path).expect("create");
    let mut writer = ArrowWriter::try_new(file, batch.schema(), Some(properties)).expect("writer");
    writer.write(&batch).expect("write");
    writer.close().expect("close");
    let plain = LeRobotOptions::default();
    // Episode 0 alone: the later groups, with their faults, are not read.
    let first = lerobot::read_episode(&path, 0, &plain).expect("episode 0");
    assert_eq!(first.streams[0].values, [1.0, 2.0]);
    // Episode 1: its fault named by the file's row.
    let err = lerobot::read_episode(&path, 1, &plain).expect_err("NaN");
    assert!(
        err.message.starts_with("row 4: column action holds NaN"),
        "{err}"
    );
    let err = lerobot::read_episodes(&path, &plain).expect_err("faults");
    assert!(err.message.starts_with("row 4:"), "{err}");
}
