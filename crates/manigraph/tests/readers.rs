//! Readers: every real fixture reads; malformed files give an error naming file, line and
//! column, never a panic.

use manigraph::io::{ReadError, csv, hiro, tcpd};
use manigraph::signals::StreamKind;
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// `text` written to `name` in a fresh folder, removed when the returned guard drops.
fn temp_file(name: &str, text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join(name);
    std::fs::write(&path, text).expect("write");
    (dir, path)
}

#[test]
fn every_tcpd_fixture_reads() {
    let mut count = 0;
    for entry in std::fs::read_dir(fixtures().join("tcpd")).expect("fixtures") {
        let dir = entry.expect("entry").path();
        if !dir.is_dir() {
            continue;
        }
        let name = dir
            .file_name()
            .expect("name")
            .to_string_lossy()
            .into_owned();
        let series = tcpd::read(&dir.join(format!("{name}.json"))).expect("reads");
        assert!(series.n_obs() >= 15 && series.dim() >= 1, "{name}");
        assert!(series.times.is_none());
        count += 1;
    }
    assert_eq!(count, 16);
    let annotations =
        tcpd::read_annotations(&fixtures().join("tcpd/annotations.json")).expect("reads");
    assert_eq!(annotations["brent_spot"]["6"], vec![219, 230, 288]);
}

#[test]
fn hiro_trials_read_with_both_separator_styles() {
    // S-02: tabs plus spaces with trailing tabs; pose present.
    let s02 = hiro::read_trial(&fixtures().join("hiro_snap/success/S-02")).expect("reads");
    let wrench = s02.stream(StreamKind::Wrench).expect("wrench");
    let pose = s02.stream(StreamKind::Pose).expect("pose");
    assert_eq!(wrench.times.len(), 6659);
    assert_eq!(pose.times, wrench.times);
    assert_eq!(pose.dim(), 7);
    // E-02: single spaces, torques only.
    let e02 = hiro::read_trial(&fixtures().join("hiro_snap/failure/E-02")).expect("reads");
    assert!(e02.stream(StreamKind::Pose).is_none());
    assert_eq!(
        e02.stream(StreamKind::Wrench).expect("wrench").times.len(),
        3354
    );
    hiro::read_trial(&fixtures().join("hiro_snap/failure/E-06")).expect("reads");
}

/// The real data outside the repository, when it is there (a development checkout).
#[test]
fn shared_data_reads_when_present() {
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data");
    if !shared.is_dir() {
        eprintln!("../shared/data is absent: nothing more to read");
        return;
    }
    for group in ["success", "failure"] {
        for entry in std::fs::read_dir(shared.join("hiro_snap").join(group)).expect("list") {
            let dir = entry.expect("entry").path();
            hiro::read_trial(&dir).unwrap_or_else(|e| panic!("{e}"));
        }
    }
}

fn assert_points_at(err: &ReadError, path: &Path, line: Option<usize>, column: Option<usize>) {
    assert_eq!(err.path, path);
    assert_eq!(err.line, line, "{err}");
    assert_eq!(err.column.as_ref().map(|c| c.0), column, "{err}");
    let text = err.to_string();
    assert!(text.contains(&path.display().to_string()), "{text}");
}

#[test]
fn csv_bad_number_names_line_and_column() {
    let (_dir, path) = temp_file("bad_number.csv", "t,a,b\n0,1,2\n1,1,2x\n");
    let err = csv::read(&path).expect_err("bad number");
    assert_points_at(&err, &path, Some(3), Some(3));
    assert!(err.to_string().contains("(b)"));
}

#[test]
fn csv_ragged_row_names_line() {
    let (_dir, path) = temp_file("ragged.csv", "a,b\n1,2\n3\n");
    let err = csv::read(&path).expect_err("ragged");
    assert_points_at(&err, &path, Some(3), None);
    assert!(err.message.contains("ragged"));
}

#[test]
fn csv_empty_file_is_an_error() {
    let (_dir, path) = temp_file("empty.csv", "");
    let err = csv::read(&path).expect_err("empty");
    assert!(err.message.contains("empty"), "{err}");
    let (_dir, path) = temp_file("header_only.csv", "t,a\n");
    assert!(
        csv::read(&path)
            .expect_err("no rows")
            .message
            .contains("no data rows")
    );
}

#[test]
fn csv_non_increasing_time_names_line_and_time_column() {
    let (_dir, path) = temp_file("time.csv", "time,a\n0.0,1\n0.1,1\n0.1,2\n");
    let err = csv::read(&path).expect_err("time");
    assert_points_at(&err, &path, Some(4), Some(1));
}

#[test]
fn tcpd_bad_number_names_line_and_column() {
    let (_dir, path) = temp_file(
        "bad.json",
        "{\"n_obs\": 2, \"n_dim\": 1,\n \"series\": [{\"label\": \"v\",\n \"raw\": [1.0, 1.0.5]}]}",
    );
    let err = tcpd::read(&path).expect_err("bad");
    assert_eq!(err.line, Some(3), "{err}");
    assert!(err.column.is_some());
    let (_dir, path) = temp_file("empty.json", "");
    assert!(
        tcpd::read(&path)
            .expect_err("empty")
            .message
            .contains("empty")
    );
    let (_dir, path) = temp_file(
        "short.json",
        r#"{"n_obs": 3, "n_dim": 1, "series": [{"label": "v", "raw": [1.0]}]}"#,
    );
    assert!(
        tcpd::read(&path)
            .expect_err("short")
            .message
            .contains("raw")
    );
}

#[test]
fn hiro_malformed_files_name_line_and_column() {
    let scratch = tempfile::tempdir().expect("temp dir");
    let dir = scratch.path();
    let torques = dir.join(hiro::TORQUES);
    std::fs::write(&torques, "0\t1 2 3 4 5 6\n0.005 1 2 3 4 5 abc\n").expect("write");
    let err = hiro::read_trial(dir).expect_err("bad number");
    assert_points_at(&err, &torques, Some(2), Some(7));
    std::fs::write(&torques, "0 1 2 3 4 5 6\n0.005 1 2 3\n").expect("write");
    assert_points_at(
        &hiro::read_trial(dir).expect_err("ragged"),
        &torques,
        Some(2),
        None,
    );
    std::fs::write(&torques, "0 1 2 3 4 5 6\n0 1 2 3 4 5 6").expect("write");
    assert_points_at(
        &hiro::read_trial(dir).expect_err("time"),
        &torques,
        Some(2),
        Some(1),
    );
    std::fs::write(&torques, "").expect("write");
    assert!(
        hiro::read_trial(dir)
            .expect_err("empty")
            .message
            .contains("empty")
    );
    let missing = dir.join("no-such-trial");
    assert!(
        hiro::read_trial(&missing)
            .expect_err("missing")
            .message
            .contains(hiro::TORQUES)
    );
}
