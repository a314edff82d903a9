//! Python bindings of manigraph (`import manigraph`), built with maturin: segmentation of
//! numpy arrays by Bayesian online changepoint detection, robot recordings (MCAP, CSV
//! folders, HIRO trials) read into numpy arrays, skill graphs, and manipulation graphs —
//! learned from observations or read from `manipulation_graph.json` — with the execution
//! monitor, one call per executed skill.
//!
//! ```python
//! import numpy as np, manigraph
//! x = np.r_[np.zeros(100), np.full(100, 3.0)] + 0.1 * np.random.default_rng(0).normal(size=200)
//! manigraph.segment(x)  # array([100])
//! ```
//!
//! Every error is a Python exception naming what was wrong: `ValueError` for bad arguments
//! or a model file that does not check, `OSError` for files that cannot be read or written.

use manigraph::explore::{ArmStop, TactileSignature};
use manigraph::io::tf::TfChoice;
use manigraph::io::urdf::RobotDescription;
use manigraph::io::write_atomic;
use manigraph::manipulation::{
    Assessment, ManipulationGraph, ManipulationGraphParams, Observation,
};
use manigraph::segment::defaults::{Hazard, MeanModel, SegmentSettings};
use manigraph::segment::{Bocpd, Covariance, StreamSegmenter};
use manigraph::signals::{Series, StreamKind};
use manigraph::skills::SkillGraph;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn value_error(message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}

/// The floats of `obj` — a 1-D numpy array or any sequence of numbers — or a `ValueError`
/// naming `what`.
fn floats(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    if let Ok(array) = obj.extract::<PyReadonlyArray1<'_, f64>>() {
        return Ok(array.as_array().to_vec());
    }
    obj.extract::<Vec<f64>>().map_err(|_| {
        value_error(format!(
            "{what}: expected a 1-D array or sequence of numbers"
        ))
    })
}

/// The rows of `values` (a 1-D array: one channel; 2-D: rows are samples) as a [`Series`].
fn series_of(values: &Bound<'_, PyAny>, times: Option<&Bound<'_, PyAny>>) -> PyResult<Series> {
    let readonly = float_array(values, "values")?;
    let view = readonly.as_array();
    let (n, d) = match *view.shape() {
        [n] => (n, 1),
        [n, d] => (n, d),
        _ => {
            return Err(value_error(format!(
                "values: expected a 1-D or 2-D array, got {} dimensions",
                view.ndim()
            )));
        }
    };
    if n == 0 || d == 0 {
        return Err(value_error("values: the array is empty"));
    }
    if let Some(bad) = view.iter().position(|v| v.is_infinite()) {
        return Err(value_error(format!(
            "values: row {}, column {} is infinite (NaN marks a missing value)",
            bad / d,
            bad % d
        )));
    }
    let times = times
        .map(|t| floats(t, "times"))
        .transpose()?
        .map(|t| {
            if t.len() != n {
                return Err(value_error(format!(
                    "times: {} values for {n} rows",
                    t.len()
                )));
            }
            if let Some(i) = t
                .windows(2)
                .position(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
            {
                return Err(value_error(format!(
                    "times: not increasing at row {} ({} after {})",
                    i + 1,
                    t[i + 1],
                    t[i]
                )));
            }
            Ok(t)
        })
        .transpose()?;
    Ok(Series {
        channels: (0..d).map(|j| format!("x{j}")).collect(),
        values: view.iter().copied().collect(),
        times,
    })
}

/// The hazard argument: a number of samples, or text as `manigraph segment --hazard` takes
/// it (`"250"`, `"2.5s"`).
fn hazard_of(obj: &Bound<'_, PyAny>) -> PyResult<Hazard> {
    let text = match obj.extract::<String>() {
        Ok(text) => text,
        Err(_) => obj
            .extract::<f64>()
            .map_err(|_| {
                value_error("hazard: expected a number of samples or text such as \"2.5s\"")
            })?
            .to_string(),
    };
    Hazard::parse(&text).map_err(|e| value_error(format!("hazard: {e}")))
}

/// The segmenter's settings for `series`: its defaults (with times, the hazard in seconds)
/// with the keywords of `segment` over them.
fn settings_of(
    series: &Series,
    hazard: Option<&Bound<'_, PyAny>>,
    model: &str,
    mean: &str,
    exact: bool,
) -> PyResult<SegmentSettings> {
    let base = SegmentSettings::default_for(series);
    Ok(SegmentSettings {
        hazard: hazard.map(hazard_of).transpose()?.unwrap_or(base.hazard),
        covariance: match model {
            "niw" => Covariance::Full,
            "diag" => Covariance::Diagonal,
            other => {
                return Err(value_error(format!(
                    "model: {other:?} is not \"niw\" or \"diag\""
                )));
            }
        },
        mean: match mean {
            "constant" => MeanModel::Constant,
            "linear" => MeanModel::Linear,
            "mixed" => MeanModel::Mixed,
            other => {
                return Err(value_error(format!(
                    "mean: {other:?} is not \"constant\", \"linear\" or \"mixed\""
                )));
            }
        },
        pruning: if exact { None } else { base.pruning },
        ..base
    })
}

/// Sample indices (changepoints) as a numpy array of int64.
fn indices<'py>(py: Python<'py>, c: &[usize]) -> Bound<'py, PyArray1<i64>> {
    c.iter()
        .map(|&c| c as i64)
        .collect::<Vec<_>>()
        .into_pyarray(py)
}

/// Changepoints of `values` by Bayesian online changepoint detection, as
/// `manigraph segment` finds them: the series z-scored, the segmenter's defaults for it
/// (with `times`, the hazard in seconds), the offline MAP segmentation — or with
/// `online=True`, the changepoints decided online, each a fixed lag after it happened.
///
/// `values`: 1-D (one channel) or 2-D (rows are samples), NaN for missing values.
/// `hazard`: expected segment length, samples (`250`) or seconds (`"2.5s"`, needs `times`).
/// `model`: `"niw"` (full covariance, multivariate Student-t) or `"diag"`.
/// `mean`: `"constant"`, `"linear"` or `"mixed"` within a segment.
/// `exact`: run the recursion without pruning. Returns the indices where segments begin.
#[pyfunction]
// One Rust argument per Python keyword argument.
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (values, times=None, hazard=None, model="niw", mean="mixed", exact=false, online=false))]
fn segment<'py>(
    py: Python<'py>,
    values: &Bound<'py, PyAny>,
    times: Option<&Bound<'py, PyAny>>,
    hazard: Option<&Bound<'py, PyAny>>,
    model: &str,
    mean: &str,
    exact: bool,
    online: bool,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    let series = series_of(values, times)?.standardized();
    let settings = settings_of(&series, hazard, model, mean, exact)?;
    let params = settings.params_for(&series).map_err(value_error)?;
    let mut detector: Bocpd = params.build().map_err(value_error)?;
    let changepoints = py
        .detach(|| {
            for i in 0..series.n_obs() {
                detector.step(series.row(i))?;
            }
            Ok::<_, manigraph::segment::SegmentError>(if online {
                detector.finish_online()
            } else {
                detector.map_changepoints()
            })
        })
        .map_err(value_error)?;
    Ok(indices(py, &changepoints))
}

/// The streams of a robot recording — an `.mcap` file of ROS 2 or ROS 1 messages, a ROS 1
/// `.bag`, a ROS 2 bag (its folder or a `.db3` file), a folder of CSV streams, a HIRO trial
/// folder, or a LeRobot dataset or one of its `.parquet` files (`format`: `"mcap"`, `"bag"`,
/// `"rosbag2"`, `"csv"`, `"hiro"`, `"lerobot"`; inferred when `None`) — as a dict from stream name to a dict of `kind` (`StreamKind::name`:
/// `"pose"`, `"object_pose"`, `"electrodes"`, `"pressure"`, `"vibration"`, `"wrench"`,
/// `"temperature"` or `"other"`), `channels` (names), `times` (seconds, 1-D) and `values`
/// (rows × channels). Of a LeRobot dataset, `episode` picks the episode (needed where it
/// holds several) and `column_kinds` gives the kind of a column's stream where its name does
/// not tell it (`{"observation.state": "pose"}`). Of a ROS recording (MCAP, ROS 1 or ROS 2
/// bag), `tf_tool` and `tf_object` name `/tf` frames whose poses become the streams
/// `tf/FRAME` (the tool's pose, the object's), in the frame `tf_base` (the root of the
/// tool's transform tree when `None`), and `ros_topics` names topics of any message type to
/// read by the definition the recording carries, each as a stream of the kind given
/// (`{"/imu": "other", "/ft": "wrench"}`): every number a channel named by its field path;
/// `stamps` is the time each message is read at: `"header"`, its header's stamp (a message
/// without a header, or whose stamp is unset, at its log time), or `"log"`, the time the
/// recording logged it; `joint_fields` lists the fields of `sensor_msgs/JointState` read
/// beside the positions (`["velocity", "effort"]`: the streams `TOPIC/velocity`,
/// `TOPIC/effort`); `urdf` is the robot's URDF file, whose joints, at the joint states'
/// positions, place its links as frames for `tf_tool`, `tf_object` and `tf_base` (as
/// robot_state_publisher would, for a recording without the robot's `/tf`).
#[pyfunction]
#[pyo3(signature = (path, format=None, episode=None, column_kinds=None, tf_tool=None, tf_object=None, tf_base=None, ros_topics=None, stamps="header", joint_fields=None, urdf=None))]
// One argument per Python keyword.
#[allow(clippy::too_many_arguments)]
fn read_recording<'py>(
    py: Python<'py>,
    path: PathBuf,
    format: Option<&str>,
    episode: Option<i64>,
    column_kinds: Option<BTreeMap<String, String>>,
    tf_tool: Option<String>,
    tf_object: Option<String>,
    tf_base: Option<String>,
    ros_topics: Option<BTreeMap<String, String>>,
    stamps: &str,
    joint_fields: Option<Vec<String>>,
    urdf: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let (format, choice) = RecordingKeywords {
        format,
        episode,
        column_kinds,
        tf_tool,
        tf_object,
        tf_base,
        ros_topics,
        stamps,
        joint_fields,
        urdf,
    }
    .choice(&path)?;
    let recording = py
        .detach(|| manigraph::io::recording::read_chosen(&path, format, &choice))
        .map_err(|e| PyOSError::new_err(e.to_string()))?;
    let out = PyDict::new(py);
    for stream in recording.streams {
        let d = stream.dim();
        let n = stream.times.len();
        let values = Array2::from_shape_vec((n, d), stream.values)
            .map_err(|e| value_error(format!("{}: stream {}: {e}", path.display(), stream.name)))?;
        let entry = PyDict::new(py);
        entry.set_item("kind", stream.kind.name())?;
        entry.set_item("channels", PyList::new(py, &stream.channels)?)?;
        entry.set_item("times", stream.times.into_pyarray(py))?;
        entry.set_item::<_, Bound<'_, PyArray2<f64>>>("values", values.into_pyarray(py))?;
        out.set_item(stream.name, entry)?;
    }
    Ok(out)
}

/// What a recording holds, read as `read_recording` reads it (the same arguments): a dict
/// of `streams` (a dict per stream of `kind`, `channels`, `samples`, `start` and `end`
/// (s), without the values), `transforms` (of a ROS recording's `/tf` and `/tf_static`: a
/// dict each of `parent`, `child`, `moving`, `samples`, `start` and `end`) and
/// `skipped_topics` (a dict each of `topic`, `type` and `messages`, for the topics whose
/// types give no stream) and `unstamped_topics` (a dict each of `topic` and `messages`, for
/// the topics of messages whose header stamps were unset, read at their log times) — also
/// where no topic gives a stream, to see which frame to name.
#[pyfunction]
#[pyo3(signature = (path, format=None, episode=None, column_kinds=None, tf_tool=None, tf_object=None, tf_base=None, ros_topics=None, stamps="header", joint_fields=None, urdf=None))]
// One argument per Python keyword.
#[allow(clippy::too_many_arguments)]
fn inspect_recording<'py>(
    py: Python<'py>,
    path: PathBuf,
    format: Option<&str>,
    episode: Option<i64>,
    column_kinds: Option<BTreeMap<String, String>>,
    tf_tool: Option<String>,
    tf_object: Option<String>,
    tf_base: Option<String>,
    ros_topics: Option<BTreeMap<String, String>>,
    stamps: &str,
    joint_fields: Option<Vec<String>>,
    urdf: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let (format, choice) = RecordingKeywords {
        format,
        episode,
        column_kinds,
        tf_tool,
        tf_object,
        tf_base,
        ros_topics,
        stamps,
        joint_fields,
        urdf,
    }
    .choice(&path)?;
    let contents = py
        .detach(|| manigraph::io::recording::inspect(&path, format, &choice))
        .map_err(|e| PyOSError::new_err(e.to_string()))?;
    let streams = PyDict::new(py);
    for s in &contents.recording.streams {
        let entry = PyDict::new(py);
        entry.set_item("kind", s.kind.name())?;
        entry.set_item("channels", PyList::new(py, &s.channels)?)?;
        entry.set_item("samples", s.times.len())?;
        entry.set_item("start", s.times.first())?;
        entry.set_item("end", s.times.last())?;
        streams.set_item(&s.name, entry)?;
    }
    let transforms = PyList::empty(py);
    for t in &contents.transforms {
        let entry = PyDict::new(py);
        entry.set_item("parent", &t.parent)?;
        entry.set_item("child", &t.child)?;
        entry.set_item("moving", t.moving)?;
        entry.set_item("samples", t.samples)?;
        entry.set_item("start", t.start)?;
        entry.set_item("end", t.end)?;
        transforms.append(entry)?;
    }
    let skipped = PyList::empty(py);
    for t in &contents.skipped {
        let entry = PyDict::new(py);
        entry.set_item("topic", &t.topic)?;
        entry.set_item("type", &t.message_type)?;
        entry.set_item("messages", t.messages)?;
        skipped.append(entry)?;
    }
    let out = PyDict::new(py);
    out.set_item("streams", streams)?;
    out.set_item("transforms", transforms)?;
    out.set_item("skipped_topics", skipped)?;
    let unstamped = PyList::empty(py);
    for t in &contents.unstamped {
        let entry = PyDict::new(py);
        entry.set_item("topic", &t.topic)?;
        entry.set_item("messages", t.messages)?;
        unstamped.append(entry)?;
    }
    out.set_item("unstamped_topics", unstamped)?;
    Ok(out)
}

/// The keyword arguments of `read_recording` (and of the functions that read as it does).
struct RecordingKeywords<'a> {
    format: Option<&'a str>,
    episode: Option<i64>,
    column_kinds: Option<BTreeMap<String, String>>,
    tf_tool: Option<String>,
    tf_object: Option<String>,
    tf_base: Option<String>,
    ros_topics: Option<BTreeMap<String, String>>,
    stamps: &'a str,
    joint_fields: Option<Vec<String>>,
    urdf: Option<PathBuf>,
}

impl RecordingKeywords<'_> {
    /// The format and the choice they name for `path`, checked against each other (a
    /// `ValueError` for a choice the format cannot hold).
    fn choice(
        self,
        path: &Path,
    ) -> PyResult<(
        Option<manigraph::io::recording::RecordingFormat>,
        manigraph::io::recording::Choice,
    )> {
        use manigraph::io::joint_states::JointFields;
        use manigraph::io::lerobot::LeRobotOptions;
        use manigraph::io::recording::{Choice, LeRobotChoice, RecordingFormat};
        use manigraph::io::rosmsg::{Stamps, TopicChoice};
        let RecordingKeywords {
            format,
            episode,
            column_kinds,
            tf_tool,
            tf_object,
            tf_base,
            ros_topics,
            stamps,
            joint_fields,
            urdf,
        } = self;
        let robot = urdf
            .map(|file| RobotDescription::read(&file))
            .transpose()
            .map_err(|e| value_error(format!("urdf: {e}")))?;
        let tf = TfChoice {
            tool: tf_tool,
            object: tf_object,
            base: tf_base,
            robot,
        };
        let format = match format {
            None => RecordingFormat::infer(path),
            Some("mcap") => Some(RecordingFormat::Mcap),
            Some("bag") => Some(RecordingFormat::Bag),
            Some("rosbag2") => Some(RecordingFormat::Rosbag2),
            Some("csv") => Some(RecordingFormat::CsvFolder),
            Some("hiro") => Some(RecordingFormat::Hiro),
            Some("lerobot") => Some(RecordingFormat::LeRobot),
            Some(other) => {
                return Err(value_error(format!(
                    "format: {other:?} is not \"mcap\", \"bag\", \"rosbag2\", \"csv\", \"hiro\" or \"lerobot\""
                )));
            }
        };
        let mut options = LeRobotOptions::default();
        for (column, kind) in column_kinds.unwrap_or_default() {
            let Some(k) = StreamKind::from_name(&kind) else {
                let names: Vec<_> = StreamKind::ALL.iter().map(|k| k.name()).collect();
                return Err(value_error(format!(
                    "column_kinds[{column:?}]: {kind:?} is not one of {}",
                    names.join(", ")
                )));
            };
            options.kinds.insert(column, k);
        }
        if format != Some(RecordingFormat::LeRobot)
            && (episode.is_some() || !options.kinds.is_empty())
        {
            return Err(value_error(format!(
                "{}: episode and column_kinds are for LeRobot datasets",
                path.display()
            )));
        }
        let mut topics = TopicChoice {
            stamps: Stamps::from_name(stamps).ok_or_else(|| {
                value_error(format!("stamps: {stamps:?} is not \"header\" or \"log\""))
            })?,
            joint_fields: match joint_fields {
                None => JointFields::POSITIONS,
                Some(fields) => JointFields::parse(&fields.join(","))
                    .map_err(|e| value_error(format!("joint_fields: {e}")))?,
            },
            ..TopicChoice::default()
        };
        for (topic, kind) in ros_topics.unwrap_or_default() {
            topics
                .add(&format!("{topic}={kind}"))
                .map_err(|e| value_error(format!("ros_topics[{topic:?}]: {e}")))?;
        }
        let chosen_ros = !tf.is_empty() || !topics.is_empty();
        if chosen_ros && !format.is_some_and(RecordingFormat::is_ros) {
            return Err(value_error(format!(
                "{}: tf_tool, tf_object, tf_base, urdf, ros_topics, stamps and joint_fields are for ROS recordings (MCAP, ROS 1 and ROS 2 bags)",
                path.display()
            )));
        }
        let choice = Choice {
            lerobot: LeRobotChoice { episode, options },
            tf,
            topics,
        };
        Ok((format, choice))
    }
}

/// The `episode_index` of every episode of a LeRobot dataset (its root folder) or of one of
/// its `.parquet` files, of task `task_index` if given, ascending: what
/// `read_recording(path, episode=...)` takes.
#[pyfunction]
#[pyo3(signature = (path, task_index=None))]
fn lerobot_episodes(py: Python<'_>, path: PathBuf, task_index: Option<i64>) -> PyResult<Vec<i64>> {
    let options = manigraph::io::lerobot::LeRobotOptions {
        task: task_index,
        ..Default::default()
    };
    py.detach(|| manigraph::io::lerobot::episode_indices(&path, &options))
        .map_err(|e| PyOSError::new_err(e.to_string()))
}

/// Any array-like of numbers as numpy reads it: a float64 array of it, copied only when it
/// is not one already; else a `ValueError` naming `what`.
fn float_array<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<numpy::PyReadonlyArrayDyn<'py, f64>> {
    obj.py()
        .import("numpy")?
        .call_method1("asarray", (obj, "float64"))
        .and_then(|a| Ok(a.extract::<numpy::PyReadonlyArrayDyn<'py, f64>>()?))
        .map_err(|_| value_error(format!("{what}: expected an array of numbers")))
}

/// A float64 array of `obj` with `ndim` dimensions, or a `ValueError` naming `what`.
fn array_of<'py>(
    obj: &Bound<'py, PyAny>,
    ndim: usize,
    what: &str,
) -> PyResult<numpy::PyReadonlyArrayDyn<'py, f64>> {
    let array = float_array(obj, what)?;
    let got = array.as_array().ndim();
    if got != ndim {
        return Err(value_error(format!(
            "{what}: expected {ndim} dimensions, got {got}"
        )));
    }
    Ok(array)
}

/// A BioTac count: a whole number from 0 to 65535.
fn count(v: f64, what: &str) -> PyResult<u16> {
    manigraph::robot::sensor_count(v)
        .ok_or_else(|| value_error(format!("{what}: {v} is not a sensor count (0 to 65535)")))
}

/// The tactile signature of one exploration (the eight movements of
/// `manigraph::explore::Exploration`: ±5 mm along the tool's axes, ±5° about its z axis),
/// from the BioTac frames recorded during it, one per control period of `period` seconds:
/// `electrodes` (frames × fingertips × 19), `pdc` (frames × fingertips) and `pac` (frames
/// × fingertips × 22, the frame's AC-pressure samples, oldest first), all raw counts;
/// measured against each fingertip's rest, `rest_electrodes` (fingertips × 19) and
/// `rest_pdc` (fingertips), the means over frames without contact. `move_time` and
/// `hold_time` (s) are the exploration's, as the robot ran it. Returns the values
/// `ManipulationGraph.monitor` takes.
#[pyfunction]
#[pyo3(signature = (electrodes, pdc, pac, rest_electrodes, rest_pdc, period=0.01, move_time=0.25, hold_time=0.1))]
// One Rust argument per Python keyword argument.
#[allow(clippy::too_many_arguments)]
fn tactile_signature<'py>(
    py: Python<'py>,
    electrodes: &Bound<'py, PyAny>,
    pdc: &Bound<'py, PyAny>,
    pac: &Bound<'py, PyAny>,
    rest_electrodes: &Bound<'py, PyAny>,
    rest_pdc: &Bound<'py, PyAny>,
    period: f64,
    move_time: f64,
    hold_time: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    use manigraph::explore::{Exploration, TipRest};
    use manigraph::robot::{BioTacFrame, ELECTRODES, HandState, PAC_PER_FRAME, SensorFrame};
    for (name, v) in [
        ("period", period),
        ("move_time", move_time),
        ("hold_time", hold_time),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(value_error(format!(
                "{name}: {v} is not a positive number of seconds"
            )));
        }
    }
    let electrodes = array_of(electrodes, 3, "electrodes")?;
    let pdc = array_of(pdc, 2, "pdc")?;
    let pac = array_of(pac, 3, "pac")?;
    let rest_electrodes = array_of(rest_electrodes, 2, "rest_electrodes")?;
    let rest_pdc = array_of(rest_pdc, 1, "rest_pdc")?;
    let (electrodes, pdc, pac) = (electrodes.as_array(), pdc.as_array(), pac.as_array());
    let (rest_electrodes, rest_pdc) = (rest_electrodes.as_array(), rest_pdc.as_array());
    let (n, tips) = (electrodes.shape()[0], electrodes.shape()[1]);
    let shapes = [
        (
            "electrodes",
            electrodes.shape().to_vec(),
            vec![n, tips, ELECTRODES],
        ),
        ("pdc", pdc.shape().to_vec(), vec![n, tips]),
        ("pac", pac.shape().to_vec(), vec![n, tips, PAC_PER_FRAME]),
        (
            "rest_electrodes",
            rest_electrodes.shape().to_vec(),
            vec![tips, ELECTRODES],
        ),
        ("rest_pdc", rest_pdc.shape().to_vec(), vec![tips]),
    ];
    for (name, got, want) in shapes {
        if got != want {
            return Err(value_error(format!(
                "{name}: shape {got:?}, expected {want:?}"
            )));
        }
    }
    let exploration = Exploration {
        move_time,
        hold_time,
        ..Exploration::default()
    };
    let expected = exploration.frames(period);
    if n != expected {
        return Err(value_error(format!(
            "electrodes, pdc, pac: {n} frames; an exploration at period {period} s with \
             move_time {move_time} s and hold_time {hold_time} s records {expected}"
        )));
    }
    let mut frames = Vec::with_capacity(n);
    for i in 0..n {
        let mut fingertips = Vec::with_capacity(tips);
        for tip in 0..tips {
            let mut e = [0u16; ELECTRODES];
            for (k, slot) in e.iter_mut().enumerate() {
                *slot = count(
                    electrodes[[i, tip, k]],
                    &format!("electrodes[{i}, {tip}, {k}]"),
                )?;
            }
            let mut p = [0u16; PAC_PER_FRAME];
            for (k, slot) in p.iter_mut().enumerate() {
                *slot = count(pac[[i, tip, k]], &format!("pac[{i}, {tip}, {k}]"))?;
            }
            fingertips.push(BioTacFrame {
                electrodes: e,
                pdc: count(pdc[[i, tip]], &format!("pdc[{i}, {tip}]"))?,
                tac: 0,
                tdc: 0,
                pac: p,
            });
        }
        frames.push(SensorFrame {
            time: (i + 1) as f64 * period,
            world_from_tool: nalgebra::Isometry3::identity(),
            world_from_object: None,
            wrench: [0.0; 6],
            hand: HandState {
                aperture: 0.0,
                velocity: 0.0,
            },
            fingertips,
        });
    }
    let rest: Vec<TipRest> = (0..tips)
        .map(|tip| TipRest {
            electrodes: std::array::from_fn(|k| rest_electrodes[[tip, k]]),
            pdc: rest_pdc[tip],
        })
        .collect();
    let signature = TactileSignature::from_exploration(&exploration, period, &frames, &rest)
        .ok_or_else(|| value_error("the frames do not make an exploration"))?;
    Ok(signature.values.into_pyarray(py))
}

/// A pose from a position (m, x y z) and a unit quaternion (w x y z), or a `ValueError`
/// naming `what`.
fn pose_of(
    position: &Bound<'_, PyAny>,
    orientation: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<nalgebra::Isometry3<f64>> {
    let p = floats(position, &format!("{what}_position"))?;
    let q = floats(orientation, &format!("{what}_orientation"))?;
    let [x, y, z] = <[f64; 3]>::try_from(p.as_slice())
        .map_err(|_| value_error(format!("{what}_position: expected x y z")))?;
    let [w, i, j, k] = <[f64; 4]>::try_from(q.as_slice())
        .map_err(|_| value_error(format!("{what}_orientation: expected w x y z")))?;
    let norm = (w * w + i * i + j * j + k * k).sqrt();
    if (norm - 1.0).abs() >= 1e-3 || norm.is_nan() {
        return Err(value_error(format!(
            "{what}_orientation: not a unit quaternion (norm {norm})"
        )));
    }
    Ok(nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(x, y, z),
        nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, i, j, k)),
    ))
}

/// Where the arm stopped against the goal its skill was sent to: the tool's position
/// `reached` in the frame of the goal pose, x y z in mm — the `stop`
/// `ManipulationGraph.monitor` takes. Positions in m, orientations unit quaternions
/// (w x y z), both `world_from_tool`.
#[pyfunction]
fn arm_stop<'py>(
    goal_position: &Bound<'py, PyAny>,
    goal_orientation: &Bound<'py, PyAny>,
    reached_position: &Bound<'py, PyAny>,
    reached_orientation: &Bound<'py, PyAny>,
) -> PyResult<[f64; 3]> {
    let goal = pose_of(goal_position, goal_orientation, "goal")?;
    let reached = pose_of(reached_position, reached_orientation, "reached")?;
    Ok(ArmStop::between(&goal, &reached).mm)
}

/// What the monitor takes from each skill of an execution recorded as
/// `manigraph monitor --record` writes it (an `.mcap` file or a folder of CSV streams with
/// the robot's frames and the `manigraph/skills` events, docs/manipulation_graph.md), or in
/// any recording `read_recording` reads, with its arguments: a list of dicts of `skill`,
/// `signature` (the tactile signature of its exploration, or None) and `stop` (where the
/// arm stopped against its goal, mm, or None), in the order executed — each ready for
/// `ManipulationGraph.monitor`.
#[pyfunction]
#[pyo3(signature = (path, format=None, episode=None, column_kinds=None, tf_tool=None, tf_object=None, tf_base=None, ros_topics=None, stamps="header", joint_fields=None, urdf=None))]
// One argument per Python keyword.
#[allow(clippy::too_many_arguments)]
fn recorded_skills<'py>(
    py: Python<'py>,
    path: PathBuf,
    format: Option<&str>,
    episode: Option<i64>,
    column_kinds: Option<BTreeMap<String, String>>,
    tf_tool: Option<String>,
    tf_object: Option<String>,
    tf_base: Option<String>,
    ros_topics: Option<BTreeMap<String, String>>,
    stamps: &str,
    joint_fields: Option<Vec<String>>,
    urdf: Option<PathBuf>,
) -> PyResult<Bound<'py, PyList>> {
    let (format, choice) = RecordingKeywords {
        format,
        episode,
        column_kinds,
        tf_tool,
        tf_object,
        tf_base,
        ros_topics,
        stamps,
        joint_fields,
        urdf,
    }
    .choice(&path)?;
    let recording = py
        .detach(|| manigraph::io::recording::read_chosen(&path, format, &choice))
        .map_err(|e| PyOSError::new_err(e.to_string()))?;
    let skills = manigraph::replay::monitored_recording(
        &recording,
        &manigraph::explore::Exploration::default(),
    )
    .map_err(|e| value_error(format!("{}: {e}", path.display())))?;
    let list = PyList::empty(py);
    for m in skills {
        let entry = PyDict::new(py);
        entry.set_item("skill", m.skill)?;
        entry.set_item("signature", m.signature.map(|s| s.values.into_pyarray(py)))?;
        entry.set_item("stop", m.stop.map(|s| s.mm.to_vec()))?;
        list.append(entry)?;
    }
    Ok(list)
}

fn read_text(path: &Path) -> PyResult<String> {
    std::fs::read_to_string(path)
        .map_err(|e| PyOSError::new_err(format!("{}: cannot read: {e}", path.display())))
}

/// A model read from the JSON file at `path` by `from_json`, its errors naming the file.
fn load_json<T>(path: &Path, from_json: impl FnOnce(&str) -> PyResult<T>) -> PyResult<T> {
    from_json(&read_text(path)?).map_err(|e| value_error(format!("{}: {e}", path.display())))
}

fn save_text(path: &Path, text: &str) -> PyResult<()> {
    write_atomic(path, text.as_bytes())
        .map_err(|e| PyOSError::new_err(format!("{}: cannot write: {e}", path.display())))
}

/// Changepoints decided as the samples come, for a robot's live streams: one `update` per
/// sample (or `update_many` per block of them), each returning the changepoints decided
/// with it — each `lag` samples after it happened, when the most probable segment then began
/// exactly that long ago, as `segment(..., online=True)` decides them.
///
/// `calibration` (rows are samples, the channels of the stream to come) sets what a batch
/// segmentation takes from the whole series: each channel's mean and scale for the z-score,
/// and the prior's noise — a few seconds of the robot's typical signals (not fed to the
/// detector). `period` (s) gives the calibration a time base, so that `hazard` may be in
/// seconds (`"2.5s"`); `hazard`, `model`, `mean` and `exact` are `segment`'s.
///
/// ```python
/// seg = manigraph.OnlineSegmenter(calibration, period=0.01, hazard="1.5s")
/// for row in stream:          # each a 1-D array of the calibration's channels
///     for c in seg.update(row):
///         print("a new segment began at sample", c)
/// ```
#[pyclass(name = "OnlineSegmenter", module = "manigraph")]
struct PyOnlineSegmenter {
    stream: StreamSegmenter,
}

#[pymethods]
impl PyOnlineSegmenter {
    #[new]
    #[pyo3(signature = (calibration, period=None, hazard=None, model="niw", mean="mixed", exact=false, lag=10))]
    // One Rust argument per Python keyword argument.
    #[allow(clippy::too_many_arguments)]
    fn new(
        calibration: &Bound<'_, PyAny>,
        period: Option<f64>,
        hazard: Option<&Bound<'_, PyAny>>,
        model: &str,
        mean: &str,
        exact: bool,
        lag: usize,
    ) -> PyResult<Self> {
        let mut series = series_of(calibration, None)?;
        if let Some(period) = period {
            if !(period.is_finite() && period > 0.0) {
                return Err(value_error(format!(
                    "period: expected a time > 0 s, got {period}"
                )));
            }
            series.times = Some((0..series.n_obs()).map(|i| i as f64 * period).collect());
        }
        let settings = SegmentSettings {
            decision_lag: lag,
            ..settings_of(&series, hazard, model, mean, exact)?
        };
        let stream = StreamSegmenter::new(&series, &settings).map_err(value_error)?;
        Ok(Self { stream })
    }

    /// Takes one sample (a 1-D array of the calibration's channels, NaN for a missing
    /// value); returns the changepoints decided with it (sample indices from 0, the first
    /// sample given), usually none.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        row: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let values = floats(row, "row")?;
        let decided = self
            .stream
            .update(&values)
            .map_err(|e| value_error(format!("row: {e}")))?;
        Ok(indices(py, decided))
    }

    /// Takes a block of samples (rows are samples); returns the changepoints decided with
    /// them. On a bad row, the rows before it have been taken (their changepoints are in
    /// `changepoints`).
    fn update_many<'py>(
        &mut self,
        py: Python<'py>,
        rows: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let block = float_array(rows, "rows")?;
        let view = block.as_array();
        let d = self.stream.dim();
        let [n, width] = match *view.shape() {
            [n] if d == 1 => [n, 1],
            [n, width] => [n, width],
            _ => {
                return Err(value_error(format!(
                    "rows: expected a 2-D array of {d} columns, got shape {:?}",
                    view.shape()
                )));
            }
        };
        if width != d {
            return Err(value_error(format!(
                "rows: {width} columns, the calibration has {d}"
            )));
        }
        let values: Vec<f64> = view.iter().copied().collect();
        let mut decided = Vec::new();
        for i in 0..n {
            let new = self
                .stream
                .update(&values[i * d..(i + 1) * d])
                .map_err(|e| value_error(format!("rows[{i}]: {e}")))?;
            decided.extend_from_slice(new);
        }
        Ok(indices(py, &decided))
    }

    /// Every changepoint decided so far.
    #[getter]
    fn changepoints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        indices(py, self.stream.changepoints())
    }

    /// The changepoints decided so far and, at the end of a stream, the start of the
    /// current segment where it began too recently to be decided yet.
    fn finish<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        indices(py, &self.stream.finish())
    }

    /// How many samples it has taken.
    #[getter]
    fn samples(&self) -> usize {
        self.stream.samples()
    }

    /// How long ago (in samples) the most probable current segment began.
    #[getter]
    fn run_length(&self) -> usize {
        self.stream.run_length()
    }
}

/// A skill graph, as `manigraph learn` writes it (`skill_graph.json`).
#[pyclass(name = "SkillGraph", module = "manigraph", frozen)]
struct PySkillGraph {
    graph: SkillGraph,
}

#[pymethods]
impl PySkillGraph {
    /// Reads `skill_graph.json` at `path` (checked: an error names the field at fault).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        load_json(&path, Self::from_json)
    }

    /// The graph in `text` (the JSON of `skill_graph.json`).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Ok(Self {
            graph: SkillGraph::from_json(text).map_err(value_error)?,
        })
    }

    /// The JSON `load` reads.
    fn to_json(&self) -> PyResult<String> {
        self.graph.to_json().map_err(value_error)
    }

    /// Graphviz DOT of the skills and their transitions.
    fn to_dot(&self) -> String {
        self.graph.to_dot()
    }

    /// Number of skills.
    fn __len__(&self) -> usize {
        self.graph.nodes.len()
    }

    /// Per skill its goal: `position` (m, x y z), `orientation` (unit quaternion w x y z),
    /// `aperture` (m, or None) and how many demonstration segments it gathers (`count`).
    fn goals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for node in &self.graph.nodes {
            let q = node.goal_pose.orientation;
            let entry = PyDict::new(py);
            entry.set_item("skill", node.id)?;
            entry.set_item("position", node.goal_pose.position.to_vec())?;
            entry.set_item("orientation", vec![q.w, q.i, q.j, q.k])?;
            entry.set_item("aperture", node.goal_aperture)?;
            entry.set_item("count", node.count)?;
            list.append(entry)?;
        }
        Ok(list)
    }

    /// A traversal of the graph sampled by edge strength from `seed` (at most `max_steps`
    /// skills): skill ids in order.
    #[pyo3(signature = (seed, max_steps=50))]
    fn sample_traversal(&self, seed: u64, max_steps: usize) -> Vec<usize> {
        self.graph.sample_traversal(seed, max_steps)
    }
}

/// One training observation from a Python dict: `skill`, `signature`, `outcome` and, if
/// recorded, `stop` (x y z, mm in the goal's frame).
fn observation(obj: &Bound<'_, PyAny>, at: &str) -> PyResult<Observation> {
    let field = |name: &str| {
        obj.get_item(name)
            .map_err(|_| value_error(format!("{at}: no {name:?}")))
    };
    let skill = field("skill")?
        .extract::<usize>()
        .map_err(|_| value_error(format!("{at}: \"skill\" is not a skill id")))?;
    let signature = floats(&field("signature")?, &format!("{at}: \"signature\""))?;
    let outcome = field("outcome")?
        .extract::<String>()
        .map_err(|_| value_error(format!("{at}: \"outcome\" is not text")))?;
    let stop = match obj.get_item("stop") {
        Ok(stop) if !stop.is_none() => Some(stop_of(&stop, &format!("{at}: \"stop\""))?),
        _ => None,
    };
    Ok(Observation {
        skill,
        signature: TactileSignature { values: signature },
        stop,
        outcome,
    })
}

fn stop_of(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<ArmStop> {
    let v = floats(obj, what)?;
    let mm: [f64; 3] = v
        .try_into()
        .map_err(|v: Vec<f64>| value_error(format!("{what}: {} values, not x y z", v.len())))?;
    Ok(ArmStop { mm })
}

/// A manipulation graph: contact modes, (skill, mode) states with their kind, transitions,
/// and the monitor. Learned from observations (`learn`) or read from the
/// `manipulation_graph.json` that `manigraph explore` or `manigraph evaluate --model-dir`
/// writes (`load`).
#[pyclass(name = "ManipulationGraph", module = "manigraph", frozen)]
struct PyManipulationGraph {
    graph: ManipulationGraph,
}

#[pymethods]
impl PyManipulationGraph {
    /// Learns the graph from training executions: a list of executions, each a list of
    /// observations in the order executed, each a dict of `skill` (id), `signature` (the
    /// tactile signature's values, all of one length), `outcome` (`"success"` or the
    /// failure kind) and optionally `stop` (where the arm stopped, x y z mm in the goal's
    /// frame). Modes, distances and ranges as `manigraph explore` learns them.
    #[staticmethod]
    fn learn(py: Python<'_>, executions: &Bound<'_, PyAny>) -> PyResult<Self> {
        let mut all = Vec::new();
        for (e, execution) in executions.try_iter()?.enumerate() {
            let mut observations = Vec::new();
            for (k, o) in execution?.try_iter()?.enumerate() {
                observations.push(observation(
                    &o?,
                    &format!("execution {e}, observation {k}"),
                )?);
            }
            all.push(observations);
        }
        let graph = py
            .detach(|| ManipulationGraphParams::default().learn(&all))
            .map_err(value_error)?;
        Ok(Self { graph })
    }

    /// Reads `manipulation_graph.json` at `path` (checked: an error names the field at
    /// fault).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        load_json(&path, Self::from_json)
    }

    /// The graph in `text` (the JSON of `manipulation_graph.json`).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Ok(Self {
            graph: ManipulationGraph::from_json(text).map_err(value_error)?,
        })
    }

    /// The JSON `load` reads.
    fn to_json(&self) -> PyResult<String> {
        self.graph.to_json().map_err(value_error)
    }

    /// Writes the JSON to `path` atomically: the file is whole or not there.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        save_text(&path, &self.to_json()?)
    }

    /// Graphviz DOT of the states and transitions (paper Fig. 9).
    fn to_dot(&self) -> String {
        self.graph.to_dot()
    }

    /// Number of contact modes.
    #[getter]
    fn n_modes(&self) -> usize {
        self.graph.modes.n_modes()
    }

    /// The (skill, mode) states: dicts of `skill`, `mode`, `kind` (`"success"` or the
    /// failure kind) and `count` (training observations).
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for s in &self.graph.states {
            let entry = PyDict::new(py);
            entry.set_item("skill", s.skill)?;
            entry.set_item("mode", s.mode)?;
            entry.set_item("kind", &s.kind)?;
            entry.set_item("count", s.count)?;
            list.append(entry)?;
        }
        Ok(list)
    }

    /// The verdict on one executed skill: `signature`, the tactile signature of the
    /// exploration after it, and `stop`, where the arm stopped against its goal (x y z mm,
    /// optional). Returns a dict of `verdict` (`"success"`, the known failure's kind, or
    /// `"novel"`), `mode`, `novelty_score` (for a novel verdict: how far outside, > 1) and
    /// `novel_by` (`"touch"` or `"stop"`), as `manigraph monitor` prints them. One call per
    /// executed skill; nothing is re-fitted.
    #[pyo3(signature = (skill, signature, stop=None))]
    fn monitor<'py>(
        &self,
        py: Python<'py>,
        skill: usize,
        signature: &Bound<'py, PyAny>,
        stop: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let values = floats(signature, "signature")?;
        let expected = self.graph.modes.dim();
        if values.len() != expected {
            return Err(value_error(format!(
                "signature: {} values, the graph's signatures have {expected}",
                values.len()
            )));
        }
        let stop = stop.map(|s| stop_of(s, "stop")).transpose()?;
        let assessment = self
            .graph
            .monitor(skill, &TactileSignature { values }, stop.as_ref());
        let out = PyDict::new(py);
        out.set_item("verdict", assessment.label())?;
        match &assessment {
            Assessment::Success { mode } | Assessment::KnownFailure { mode, .. } => {
                out.set_item("mode", *mode)?;
                out.set_item("novelty_score", py.None())?;
                out.set_item("novel_by", py.None())?;
            }
            Assessment::Novel { mode, score, by } => {
                out.set_item("mode", *mode)?;
                out.set_item("novelty_score", score.is_finite().then_some(*score))?;
                out.set_item("novel_by", by.name())?;
            }
        }
        Ok(out)
    }
}

/// The Python module `manigraph`.
#[pymodule]
#[pyo3(name = "manigraph")]
fn manigraph_py(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(segment, m)?)?;
    m.add_function(wrap_pyfunction!(read_recording, m)?)?;
    m.add_function(wrap_pyfunction!(inspect_recording, m)?)?;
    m.add_function(wrap_pyfunction!(lerobot_episodes, m)?)?;
    m.add_function(wrap_pyfunction!(tactile_signature, m)?)?;
    m.add_function(wrap_pyfunction!(arm_stop, m)?)?;
    m.add_function(wrap_pyfunction!(recorded_skills, m)?)?;
    m.add_class::<PyOnlineSegmenter>()?;
    m.add_class::<PySkillGraph>()?;
    m.add_class::<PyManipulationGraph>()?;
    Ok(())
}
