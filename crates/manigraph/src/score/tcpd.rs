//! Runs the segmenter over a folder of TCPD series and scores each against its annotations.

use crate::io::{ReadError, tcpd};
use crate::segment::defaults::SegmentSettings;
use crate::segment::{SegmentError, map_segmentation};
use std::path::{Path, PathBuf};

/// The score of one series.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SeriesScore {
    /// Series name (the file stem).
    pub name: String,
    /// Number of samples.
    pub n_obs: usize,
    /// Number of channels.
    pub n_dim: usize,
    /// Predicted changepoints.
    pub changepoints: Vec<usize>,
    /// TCPD F1.
    pub f1: f64,
    /// TCPD cover.
    pub cover: f64,
}

/// What can go wrong scoring a folder.
#[derive(Debug, thiserror::Error)]
pub enum ScoreError {
    /// A file could not be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// Segmentation failed on a series.
    #[error("{path}: {source}")]
    Segment {
        /// The series file.
        path: PathBuf,
        /// Why.
        source: SegmentError,
    },
    /// A series has no annotations.
    #[error("{0}: no annotations for this series in annotations.json")]
    Unannotated(PathBuf),
    /// The folder holds no series.
    #[error("{0}: no TCPD series (*.json beside annotations.json) found")]
    Empty(PathBuf),
}

/// Series files below `dir`: every `*.json` except `annotations.json`, sorted.
fn series_files(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), ReadError> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| ReadError::new(dir, format!("cannot list: {e}")))?;
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() {
            series_files(&p, out)?;
        } else if p.extension().is_some_and(|e| e == "json")
            && p.file_name().is_some_and(|n| n != "annotations.json")
        {
            out.push(p);
        }
    }
    Ok(())
}

/// Segments every series below `dir` with `settings` (z-scoring each first) and scores it
/// against `dir/annotations.json`.
pub fn evaluate(dir: &Path, settings: &SegmentSettings) -> Result<Vec<SeriesScore>, ScoreError> {
    let annotations = tcpd::read_annotations(&dir.join("annotations.json"))?;
    let mut files = Vec::new();
    series_files(dir, &mut files)?;
    if files.is_empty() {
        return Err(ScoreError::Empty(dir.to_path_buf()));
    }
    let mut out = Vec::new();
    for path in files {
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let annotators = annotations
            .get(&name)
            .ok_or_else(|| ScoreError::Unannotated(path.clone()))?;
        let truth: Vec<Vec<usize>> = annotators.values().cloned().collect();
        let series = tcpd::read(&path)?.standardized();
        let wrap = |source| ScoreError::Segment {
            path: path.clone(),
            source,
        };
        let params = settings.params_for(&series).map_err(wrap)?;
        let changepoints = map_segmentation(&params, &series.values, series.dim()).map_err(wrap)?;
        let n = series.n_obs();
        out.push(SeriesScore {
            f1: super::f1(&truth, &changepoints, n),
            cover: super::cover(&truth, &changepoints, n),
            name,
            n_obs: n,
            n_dim: series.dim(),
            changepoints,
        });
    }
    Ok(out)
}

/// Whether a series counts in the univariate summary: not the synthetic `quality_control_*`.
pub fn counts_in_summary(score: &SeriesScore) -> bool {
    !score.name.starts_with("quality_control")
}
