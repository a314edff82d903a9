//! LeRobot datasets: Parquet tables of episodes, format v2.x
//! (`data/chunk-000/episode_000000.parquet`, one episode a file) and v3.0
//! (`data/chunk-000/file-000.parquet`, many episodes a file, told apart by their
//! `episode_index`), with `meta/info.json` beside them.
//!
//! Each episode becomes a [`Recording`]: every numeric column — a number, or a list or
//! fixed-size list of numbers — is one stream, except the bookkeeping columns
//! (`timestamp`, `frame_index`, `episode_index`, `index`, `task_index`) and the outcomes of
//! reinforcement learning (`next.reward`, `next.done`, `next.success`: every column under
//! [`OUTCOMES`]), which label a demonstration rather than measure it. Columns of other types
//! (images, strings) are left out. [`LeRobotOptions::task`] keeps the episodes of one task.
//! Times are the `timestamp` column (s), or `frame_index / fps` where a file has no
//! timestamps; within an episode they must increase.
//!
//! A column's stream is named after it with `.` as `/` (`observation.state` →
//! `observation/state`), and its kind follows from that name as for a folder of CSV
//! streams ([`super::csv_recording::kind_from_name`]: `observation.pose` is the tool's pose,
//! `observation.object.pose` the object's, `observation.wrench` a wrench), or from
//! [`LeRobotOptions::kinds`]. Channel names are the feature's `names` in `meta/info.json`
//! (a list, or an object holding one list), else the channel's index.
//!
//! A pose column is read in the layout of [`crate::signals::StreamKind::Pose`], `x y z qw
//! qx qy qz`: seven values in that order when unnamed, or named `x y z` and `qw qx qy qz`
//! in any order; or six named `x y z roll pitch yaw` (fixed-axis angles, `R = Rz(yaw)
//! Ry(pitch) Rx(roll)`), turned into a quaternion once. A wrench column has six values,
//! force (N) then torque (N·m).

use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};

use arrow_array::cast::AsArray;
use arrow_array::types::{
    Float32Type, Float64Type, Int8Type, Int16Type, Int32Type, Int64Type, UInt8Type, UInt16Type,
    UInt32Type, UInt64Type,
};
use arrow_array::{Array, RecordBatch};
use arrow_schema::DataType;
use parquet::arrow::ProjectionMask;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use serde::Deserialize;

use super::ReadError;
use super::csv_recording::kind_from_name;
use crate::signals::orientation::from_fixed_rpy;
use crate::signals::{Recording, Stream, StreamKind};

/// The dataset's description, relative to its root.
pub const INFO: &str = "meta/info.json";

/// Columns that number rows, episodes and tasks: never streams.
pub const BOOKKEEPING: [&str; 5] = [
    "timestamp",
    "frame_index",
    "episode_index",
    "index",
    "task_index",
];

/// The prefix of the columns that hold outcomes (rewards, done and success flags): never
/// streams.
pub const OUTCOMES: &str = "next.";

/// How columns become streams, and which episodes are read.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LeRobotOptions {
    /// Column name → the kind of its stream, where its name does not tell it
    /// (`observation.state` → [`StreamKind::Pose`] for a state that is the tool's pose).
    pub kinds: BTreeMap<String, StreamKind>,
    /// Only the rows of this task (their `task_index`; the dataset's `meta/tasks.jsonl` or
    /// `meta/tasks.parquet` names the tasks); all when `None`.
    pub task: Option<i64>,
}

/// One episode of a dataset.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    /// Its `episode_index` (0 where the file has no such column).
    pub index: i64,
    /// Its streams.
    pub recording: Recording,
}

impl Episode {
    /// The episode's name in LeRobot's file names: `episode_000012`.
    pub fn name(&self) -> String {
        format!("episode_{:06}", self.index)
    }
}

#[derive(Debug, Deserialize)]
struct Info {
    #[serde(default)]
    fps: Option<f64>,
    #[serde(default)]
    features: BTreeMap<String, FeatureInfo>,
}

#[derive(Debug, Deserialize)]
struct FeatureInfo {
    #[serde(default)]
    names: Option<serde_json::Value>,
}

impl FeatureInfo {
    /// The channel names, where `names` is a list of strings or an object holding one.
    fn channel_names(&self) -> Option<Vec<String>> {
        let list = match self.names.as_ref()? {
            serde_json::Value::Array(a) => a,
            serde_json::Value::Object(o) if o.len() == 1 => o.values().next()?.as_array()?,
            _ => return None,
        };
        list.iter().map(|v| v.as_str().map(str::to_owned)).collect()
    }
}

/// Whether `path` is the root of a LeRobot dataset (it holds [`INFO`]).
pub fn is_dataset(path: &Path) -> bool {
    path.join(INFO).is_file()
}

/// The dataset a Parquet file belongs to: the nearest folder above it holding [`INFO`].
fn root_of(file: &Path) -> Option<&Path> {
    file.ancestors().skip(1).take(4).find(|p| is_dataset(p))
}

fn read_info(root: &Path) -> Result<Info, ReadError> {
    let path = root.join(INFO);
    let text = super::read_text(&path)?;
    let info: Info = serde_json::from_str(&text).map_err(|e| {
        ReadError::new(&path, format!("not a LeRobot info.json: {e}")).at_line(e.line())
    })?;
    if let Some(fps) = info.fps
        && !(fps.is_finite() && fps > 0.0)
    {
        return Err(ReadError::new(&path, format!("fps must be > 0, got {fps}")));
    }
    Ok(info)
}

/// The data files of the dataset at `root`, sorted.
fn dataset_files(root: &Path) -> Result<Vec<PathBuf>, ReadError> {
    if !is_dataset(root) {
        return Err(ReadError::new(
            root,
            format!("not a LeRobot dataset (no {INFO})"),
        ));
    }
    data_files(root)
}

fn open_table(file: &Path) -> Result<ParquetRecordBatchReaderBuilder<File>, ReadError> {
    let opened = File::open(file).map_err(|e| ReadError::new(file, format!("cannot open: {e}")))?;
    ParquetRecordBatchReaderBuilder::try_new(opened)
        .map_err(|e| ReadError::new(file, format!("not a Parquet file: {e}")))
}

fn no_task_column(file: &Path, task: i64) -> ReadError {
    ReadError::new(
        file,
        format!("no task_index column to keep task {task}'s rows by"),
    )
}

fn data_files(root: &Path) -> Result<Vec<PathBuf>, ReadError> {
    let data = root.join("data");
    let files = if data.is_dir() {
        super::files_below(&data, "parquet")?
    } else {
        Vec::new()
    };
    if files.is_empty() {
        return Err(ReadError::new(
            root,
            "a LeRobot dataset without Parquet files under data/",
        ));
    }
    Ok(files)
}

/// Every episode at `path` — a dataset's root, or one Parquet file of one — in the order
/// of their `episode_index`.
///
/// ```
/// use manigraph::io::lerobot::{LeRobotOptions, read_episodes};
/// use manigraph::signals::StreamKind;
/// use std::path::Path;
/// // Two HIRO snap-assembly trials as a LeRobot v2.1 dataset (the repository's fixtures).
/// let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/lerobot/v2.1");
/// let episodes = read_episodes(&root, &LeRobotOptions::default())?;
/// assert_eq!(episodes.len(), 2);
/// let pose = episodes[0].recording.stream(StreamKind::Pose).expect("observation.pose");
/// assert_eq!(pose.channels, ["x", "y", "z", "qw", "qx", "qy", "qz"]);
/// # Ok::<(), manigraph::io::ReadError>(())
/// ```
pub fn read_episodes(path: &Path, options: &LeRobotOptions) -> Result<Vec<Episode>, ReadError> {
    read_selected(path, options, None)
}

/// The episode `index` at `path` (a dataset's root or one of its Parquet files). Row
/// groups whose statistics show no row of it (pyarrow writes them by default) are not read.
pub fn read_episode(
    path: &Path,
    index: i64,
    options: &LeRobotOptions,
) -> Result<Recording, ReadError> {
    let mut found = read_selected(path, options, Some(index))?;
    match found.pop() {
        Some(e) => Ok(e.recording),
        None => Err(ReadError::new(path, format!("no episode {index}"))),
    }
}

/// The `episode_index` of every episode at `path` (a dataset's root or one of its Parquet
/// files), of [`LeRobotOptions::task`] if set, ascending; only those columns are read.
///
/// ```
/// use manigraph::io::lerobot::{LeRobotOptions, episode_indices};
/// use std::path::Path;
/// let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/lerobot/v3.0");
/// assert_eq!(episode_indices(&root, &LeRobotOptions::default())?, [0, 1]);
/// # Ok::<(), manigraph::io::ReadError>(())
/// ```
pub fn episode_indices(path: &Path, options: &LeRobotOptions) -> Result<Vec<i64>, ReadError> {
    let files = if path.is_dir() {
        dataset_files(path)?
    } else {
        vec![path.to_path_buf()]
    };
    let mut found = std::collections::BTreeSet::new();
    for file in &files {
        let builder = open_table(file)?;
        let schema = builder.schema().clone();
        let task_at = match (options.task, schema.index_of("task_index").ok()) {
            (Some(k), None) => return Err(no_task_column(file, k)),
            (task, at) => task.and(at),
        };
        // Without episode indices, every row is of episode 0.
        let episode_at = schema.index_of("episode_index").ok();
        if episode_at.is_none() && task_at.is_none() {
            if builder.metadata().file_metadata().num_rows() > 0 {
                found.insert(0);
            }
            continue;
        }
        let mask = ProjectionMask::roots(
            builder.parquet_schema(),
            episode_at.into_iter().chain(task_at),
        );
        let reader = builder
            .with_projection(mask)
            .build()
            .map_err(|e| ReadError::new(file, format!("cannot read: {e}")))?;
        for batch in reader {
            let batch = batch.map_err(|e| ReadError::new(file, format!("cannot read: {e}")))?;
            let column = |name: &str| {
                batch
                    .column_by_name(name)
                    .and_then(|c| numbers(c.as_ref()))
                    .ok_or_else(|| ReadError::new(file, format!("column {name} is not numeric")))
            };
            let episodes = match episode_at {
                Some(_) => column("episode_index")?,
                None => vec![Some(0.0); batch.num_rows()],
            };
            let tasks = task_at.map(|_| column("task_index")).transpose()?;
            for (r, episode) in episodes.iter().enumerate() {
                let of_task = tasks
                    .as_ref()
                    .is_none_or(|t| t[r].map(|t| t as i64) == options.task);
                if let Some(e) = episode
                    && of_task
                {
                    found.insert(*e as i64);
                }
            }
        }
    }
    Ok(found.into_iter().collect())
}

/// The single episode at `path` (a dataset's root or one of its Parquet files); an error
/// names the episodes when it holds several.
pub fn read_single(path: &Path, options: &LeRobotOptions) -> Result<Recording, ReadError> {
    let mut episodes = read_episodes(path, options)?;
    if episodes.len() > 1 {
        let first = episodes.first().map_or(0, |e| e.index);
        let last = episodes.last().map_or(0, |e| e.index);
        return Err(ReadError::new(
            path,
            format!(
                "holds {} episodes ({first} … {last}); choose one by its episode_index",
                episodes.len()
            ),
        ));
    }
    episodes
        .pop()
        .map(|e| e.recording)
        .ok_or_else(|| ReadError::new(path, "no rows"))
}

fn read_selected(
    path: &Path,
    options: &LeRobotOptions,
    wanted: Option<i64>,
) -> Result<Vec<Episode>, ReadError> {
    let (root, files) = if path.is_dir() {
        (Some(path), dataset_files(path)?)
    } else {
        (root_of(path), vec![path.to_path_buf()])
    };
    let info = root.map(read_info).transpose()?;
    let mut episodes: BTreeMap<i64, Builder> = BTreeMap::new();
    for file in &files {
        read_table(file, info.as_ref(), options.task, wanted, &mut episodes)?;
    }
    let mut out = Vec::with_capacity(episodes.len());
    for (index, builder) in episodes {
        out.push(Episode {
            index,
            recording: builder.finish(options)?,
        });
    }
    Ok(out)
}

/// An episode's rows gathered from one or more files.
struct Builder {
    /// The file its first row came from, for messages.
    file: PathBuf,
    /// Column names and their channel names from `meta/info.json`.
    columns: Vec<(String, Option<Vec<String>>)>,
    times: Vec<f64>,
    values: Vec<Vec<f64>>,
    /// Values per row of each column, from its first row.
    dims: Vec<Option<usize>>,
}

impl Builder {
    fn finish(self, options: &LeRobotOptions) -> Result<Recording, ReadError> {
        let file = &self.file;
        let mut streams = Vec::with_capacity(self.columns.len());
        for (((column, names), values), dim) in self
            .columns
            .iter()
            .zip(self.values)
            .zip(self.dims.iter().map(|d| d.unwrap_or(0)))
        {
            let name = column.replace('.', "/");
            let kind = options
                .kinds
                .get(column)
                .copied()
                .unwrap_or_else(|| kind_from_name(&name));
            let names = names.clone().filter(|n| n.len() == dim);
            let channels: Vec<String> = names
                .clone()
                .unwrap_or_else(|| (0..dim).map(|i| i.to_string()).collect());
            let stream = Stream {
                name,
                kind,
                channels,
                times: self.times.clone(),
                values,
            };
            let stream = match kind {
                StreamKind::Pose | StreamKind::ObjectPose => as_pose(stream, names.as_deref())
                    .map_err(|m| ReadError::new(file, format!("column {column}: {m}")))?,
                StreamKind::Wrench if dim != 6 => {
                    return Err(ReadError::new(
                        file,
                        format!(
                            "column {column}: a wrench has 6 values (force, torque), got {dim}"
                        ),
                    ));
                }
                _ => stream,
            };
            streams.push(stream);
        }
        if streams.is_empty() {
            return Err(ReadError::new(
                file,
                "no numeric columns besides the bookkeeping ones",
            ));
        }
        Ok(Recording { streams })
    }
}

/// A pose stream in the layout `x y z qw qx qy qz` (see the module's documentation).
fn as_pose(stream: Stream, names: Option<&[String]>) -> Result<Stream, String> {
    let dim = stream.dim();
    let lower: Option<Vec<String>> =
        names.map(|n| n.iter().map(|s| s.trim().to_ascii_lowercase()).collect());
    let find = |wanted: &[&str]| -> Option<Vec<usize>> {
        let lower = lower.as_ref()?;
        wanted
            .iter()
            .map(|w| lower.iter().position(|n| n == w))
            .collect()
    };
    enum Layout {
        Quaternion([usize; 7]),
        Rpy([usize; 6]),
    }
    let layout = match dim {
        7 => match find(&["x", "y", "z", "qw", "qx", "qy", "qz"]) {
            Some(i) => Layout::Quaternion([i[0], i[1], i[2], i[3], i[4], i[5], i[6]]),
            None if lower.is_none() => Layout::Quaternion([0, 1, 2, 3, 4, 5, 6]),
            None => {
                return Err(format!(
                    "a pose of 7 values is x y z qw qx qy qz, named so or unnamed; named {:?}",
                    names.unwrap_or_default()
                ));
            }
        },
        6 => match find(&["x", "y", "z", "roll", "pitch", "yaw"]) {
            Some(i) => Layout::Rpy([i[0], i[1], i[2], i[3], i[4], i[5]]),
            None => {
                return Err(format!(
                    "a pose of 6 values must be named x y z roll pitch yaw; named {:?}",
                    names.unwrap_or_default()
                ));
            }
        },
        _ => {
            return Err(format!(
                "a pose has 7 values (x y z qw qx qy qz) or 6 (x y z roll pitch yaw), got {dim}"
            ));
        }
    };
    let mut values = Vec::with_capacity(stream.times.len() * 7);
    for r in 0..stream.times.len() {
        let row = stream.row(r);
        let (p, q) = match layout {
            Layout::Quaternion(i) => {
                let q = [row[i[3]], row[i[4]], row[i[5]], row[i[6]]];
                let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
                if !(norm.is_finite() && norm > 1e-9) {
                    return Err(format!(
                        "row {}: the quaternion {q:?} has no direction",
                        r + 1
                    ));
                }
                ([row[i[0]], row[i[1]], row[i[2]]], q.map(|v| v / norm))
            }
            Layout::Rpy(i) => {
                let u = from_fixed_rpy(row[i[3]], row[i[4]], row[i[5]]);
                ([row[i[0]], row[i[1]], row[i[2]]], [u.w, u.i, u.j, u.k])
            }
        };
        values.extend_from_slice(&p);
        values.extend_from_slice(&q);
    }
    Ok(Stream {
        channels: ["x", "y", "z", "qw", "qx", "qy", "qz"]
            .map(str::to_owned)
            .to_vec(),
        values,
        ..stream
    })
}

/// The values of a numeric array as f64, `None` for a null; `None` for another type.
fn numbers(array: &dyn Array) -> Option<Vec<Option<f64>>> {
    macro_rules! primitive {
        ($($t:ty),*) => {
            $(if let Some(a) = array.as_primitive_opt::<$t>() {
                return Some(a.iter().map(|v| v.map(|v| v as f64)).collect());
            })*
        };
    }
    primitive!(
        Float64Type,
        Float32Type,
        Int64Type,
        Int32Type,
        Int16Type,
        Int8Type,
        UInt64Type,
        UInt32Type,
        UInt16Type,
        UInt8Type
    );
    array
        .as_boolean_opt()
        .map(|a| a.iter().map(|v| v.map(f64::from)).collect())
}

/// Whether [`numbers`] reads a column of this type (Arrow's `is_numeric` also takes
/// decimals and half floats, which it does not).
fn is_number(t: &DataType) -> bool {
    use DataType::*;
    matches!(
        t,
        Float64
            | Float32
            | Int64
            | Int32
            | Int16
            | Int8
            | UInt64
            | UInt32
            | UInt16
            | UInt8
            | Boolean
    )
}

/// Whether a column of this type becomes a stream: a number, or a list of numbers.
fn is_stream_type(t: &DataType) -> bool {
    match t {
        DataType::List(f) | DataType::LargeList(f) | DataType::FixedSizeList(f, _) => {
            is_number(f.data_type())
        }
        t => is_number(t),
    }
}

/// A numeric or list column of one batch, converted once: row `r`'s values are
/// `values[offsets[r]..offsets[r + 1]]` unless the row is null.
struct ColumnRows {
    values: Vec<Option<f64>>,
    offsets: Vec<usize>,
    /// Whether each row is null.
    null_rows: Vec<bool>,
}

impl ColumnRows {
    fn of(array: &dyn Array) -> Option<Self> {
        let n = array.len();
        let list = |child: &dyn Array, offsets: Vec<usize>| {
            Some(Self {
                values: numbers(child)?,
                offsets,
                null_rows: (0..n).map(|r| array.is_null(r)).collect(),
            })
        };
        if let Some(l) = array.as_list_opt::<i32>() {
            list(
                l.values().as_ref(),
                l.value_offsets().iter().map(|&o| o as usize).collect(),
            )
        } else if let Some(l) = array.as_list_opt::<i64>() {
            list(
                l.values().as_ref(),
                l.value_offsets().iter().map(|&o| o as usize).collect(),
            )
        } else if let Some(l) = array.as_fixed_size_list_opt() {
            let size = l.value_length() as usize;
            let first = l.value_offset_at(0);
            list(
                l.values().as_ref(),
                (0..=n).map(|i| first + i * size).collect(),
            )
        } else {
            list(array, (0..=n).collect())
        }
    }

    /// Row `r`'s values, `Err` naming what is wrong.
    fn row(&self, r: usize) -> Result<&[Option<f64>], &'static str> {
        if self.null_rows[r] {
            return Err("is empty (null)");
        }
        let values = &self.values[self.offsets[r]..self.offsets[r + 1]];
        if values.iter().any(Option::is_none) {
            return Err("holds an empty (null) value");
        }
        Ok(values)
    }
}

/// Whether the row group `group` may hold the value `v` in the integer column `name`: not
/// when its statistics bound the column's values away from `v`.
fn may_hold(group: &parquet::file::metadata::RowGroupMetaData, name: &str, v: i64) -> bool {
    use parquet::file::statistics::Statistics;
    let Some(column) = group
        .columns()
        .iter()
        .find(|c| c.column_path().string() == name)
    else {
        return true;
    };
    let (min, max) = match column.statistics() {
        Some(Statistics::Int64(s)) => (s.min_opt().copied(), s.max_opt().copied()),
        Some(Statistics::Int32(s)) => (
            s.min_opt().map(|&m| i64::from(m)),
            s.max_opt().map(|&m| i64::from(m)),
        ),
        _ => (None, None),
    };
    min.is_none_or(|m| m <= v) && max.is_none_or(|m| v <= m)
}

/// Where a file's rows take their time from.
enum Clock {
    /// Column index of `timestamp`.
    Timestamp(usize),
    /// Column index of `frame_index`, and the frame rate.
    Frames(usize, f64),
}

fn read_table(
    file: &Path,
    info: Option<&Info>,
    task: Option<i64>,
    wanted: Option<i64>,
    episodes: &mut BTreeMap<i64, Builder>,
) -> Result<(), ReadError> {
    let builder = open_table(file)?;
    // Row groups whose statistics say they hold no row of the wanted episode are not read:
    // an episode picked out of a large dataset costs its own rows.
    let metadata = builder.metadata().clone();
    let groups = metadata.row_groups();
    let holding: Vec<usize> = (0..groups.len())
        .filter(|&g| wanted.is_none_or(|w| may_hold(&groups[g], "episode_index", w)))
        .collect();
    if holding.is_empty() {
        return Ok(());
    }
    // The file's row number (1-based) of each row read: the rows of the groups read, in
    // their order.
    let size = |g: usize| usize::try_from(groups[g].num_rows()).unwrap_or(0);
    let spans: Vec<(usize, usize)> = holding
        .iter()
        .map(|&g| ((0..g).map(size).sum::<usize>(), size(g)))
        .collect();
    let mut file_rows = spans
        .into_iter()
        .flat_map(|(before, n)| (before + 1)..=(before + n));
    let builder = if holding.len() < groups.len() {
        builder.with_row_groups(holding)
    } else {
        builder
    };
    let schema = builder.schema().clone();
    let columns: Vec<String> = schema
        .fields()
        .iter()
        .filter(|f| {
            !BOOKKEEPING.contains(&f.name().as_str())
                && !f.name().starts_with(OUTCOMES)
                && is_stream_type(f.data_type())
        })
        .map(|f| f.name().clone())
        .collect();
    let position = |name: &str| schema.index_of(name).ok();
    let clock = match (
        position("timestamp"),
        position("frame_index"),
        info.and_then(|i| i.fps),
    ) {
        (Some(t), _, _) => Clock::Timestamp(t),
        (None, Some(f), Some(fps)) => Clock::Frames(f, fps),
        _ => {
            return Err(ReadError::new(
                file,
                "no timestamp column, and no frame_index with the fps of meta/info.json",
            ));
        }
    };
    let episode_at = position("episode_index");
    let task_at = match (task, position("task_index")) {
        (Some(k), None) => return Err(no_task_column(file, k)),
        (_, at) => task.and(at),
    };
    let reader = builder
        .build()
        .map_err(|e| ReadError::new(file, format!("cannot read: {e}")))?;
    let mut row = 0usize;
    let mut next_row = || file_rows.next().unwrap_or(0);
    // Episodes whose columns were compared with this file's.
    let mut checked = std::collections::BTreeSet::new();
    for batch in reader {
        let batch: RecordBatch =
            batch.map_err(|e| ReadError::new(file, format!("row {}: {e}", row + 1)))?;
        let scalar = |i: usize| -> Result<Vec<Option<f64>>, ReadError> {
            numbers(batch.column(i).as_ref()).ok_or_else(|| {
                ReadError::new(
                    file,
                    format!("column {} is not numeric", schema.field(i).name()),
                )
            })
        };
        let (clock_values, time_scale) = match clock {
            Clock::Timestamp(i) => (scalar(i)?, 1.0),
            Clock::Frames(i, fps) => (scalar(i)?, 1.0 / fps),
        };
        let indices = episode_at.map(scalar).transpose()?;
        let tasks = task_at.map(scalar).transpose()?;
        let arrays = columns
            .iter()
            .map(|c| {
                let array = batch
                    .column_by_name(c)
                    .ok_or_else(|| ReadError::new(file, format!("column {c} is missing")))?;
                ColumnRows::of(array.as_ref())
                    .ok_or_else(|| ReadError::new(file, format!("column {c} is not numeric")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        for r in 0..batch.num_rows() {
            row = next_row();
            let at = |m: String| ReadError::new(file, format!("row {row}: {m}"));
            let index = match &indices {
                Some(v) => v[r].ok_or_else(|| at("episode_index is empty (null)".into()))? as i64,
                None => 0,
            };
            if wanted.is_some_and(|w| w != index) {
                continue;
            }
            if let (Some(tasks), Some(k)) = (&tasks, task)
                && tasks[r].ok_or_else(|| at("task_index is empty (null)".into()))? as i64 != k
            {
                continue;
            }
            let time =
                clock_values[r].ok_or_else(|| at("its time is empty (null)".into()))? * time_scale;
            if !time.is_finite() {
                return Err(at(format!("time {time} is not finite")));
            }
            let episode = episodes.entry(index).or_insert_with(|| Builder {
                file: file.to_path_buf(),
                columns: columns
                    .iter()
                    .map(|c| {
                        let names = info
                            .and_then(|i| i.features.get(c))
                            .and_then(FeatureInfo::channel_names);
                        (c.clone(), names)
                    })
                    .collect(),
                times: Vec::new(),
                values: vec![Vec::new(); columns.len()],
                dims: vec![None; columns.len()],
            });
            if checked.insert(index)
                && (episode.columns.len() != columns.len()
                    || episode.columns.iter().zip(&columns).any(|(a, b)| &a.0 != b))
            {
                return Err(ReadError::new(
                    file,
                    format!(
                        "episode {index} has other columns here than in {}",
                        episode.file.display()
                    ),
                ));
            }
            if let Some(&last) = episode.times.last()
                && time <= last
            {
                return Err(at(format!(
                    "time {time} s does not increase (previous row of the episode: {last} s)"
                )));
            }
            episode.times.push(time);
            for (j, array) in arrays.iter().enumerate() {
                let name = &columns[j];
                let values = array.row(r).map_err(|m| at(format!("column {name} {m}")))?;
                match episode.dims[j] {
                    _ if values.is_empty() => {
                        return Err(at(format!("column {name} is an empty list")));
                    }
                    None => episode.dims[j] = Some(values.len()),
                    Some(d) if d != values.len() => {
                        return Err(at(format!(
                            "column {name} has {} values, {d} in the episode's rows before",
                            values.len()
                        )));
                    }
                    Some(_) => {}
                }
                let column = &mut episode.values[j];
                for v in values.iter().flatten() {
                    if !v.is_finite() {
                        return Err(at(format!("column {name} holds {v}")));
                    }
                    column.push(*v);
                }
            }
        }
    }
    Ok(())
}
