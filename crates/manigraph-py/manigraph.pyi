"""Manipulation graphs from demonstrations: BOCPD segmentation, skill and contact-mode
graphs, execution monitoring by touch (type stubs of the compiled module; checked against
it by `python -m mypy.stubtest manigraph` in the tests)."""

import os
from typing import Literal, Mapping, Optional, Sequence, TypedDict, Union, final, type_check_only

import numpy as np
import numpy.typing as npt

__all__ = [
    "__version__",
    "segment",
    "OnlineSegmenter",
    "read_recording",
    "inspect_recording",
    "lerobot_episodes",
    "tactile_signature",
    "arm_stop",
    "recorded_skills",
    "SkillGraph",
    "ManipulationGraph",
]

__version__: str

_Path = Union[str, "os.PathLike[str]"]
_Floats = npt.ArrayLike

_StreamKind = Literal[
    "pose",
    "object_pose",
    "electrodes",
    "pressure",
    "vibration",
    "wrench",
    "temperature",
    "other",
]

@type_check_only
class Stream(TypedDict):
    """One stream of a recording, as `read_recording` gives it."""

    kind: _StreamKind
    channels: list[str]
    times: npt.NDArray[np.float64]
    values: npt.NDArray[np.float64]

@type_check_only
class StreamSummary(TypedDict):
    """One stream of a recording, as `inspect_recording` sums it up."""

    kind: _StreamKind
    channels: list[str]
    samples: int
    start: Optional[float]
    end: Optional[float]

@type_check_only
class TransformSummary(TypedDict):
    """One `/tf` or `/tf_static` transform of a ROS recording."""

    parent: str
    child: str
    moving: bool
    samples: int
    start: float
    end: float

@type_check_only
class SkippedTopic(TypedDict):
    """A topic of a ROS recording whose type gives no stream."""

    topic: str
    type: str
    messages: int

@type_check_only
class UnstampedTopic(TypedDict):
    """A topic of a ROS recording whose messages' header stamps were unset (read at their
    log times)."""

    topic: str
    messages: int

@type_check_only
class Contents(TypedDict):
    """What a recording holds, as `inspect_recording` gives it."""

    streams: dict[str, StreamSummary]
    transforms: list[TransformSummary]
    skipped_topics: list[SkippedTopic]
    unstamped_topics: list[UnstampedTopic]

@type_check_only
class RecordedSkill(TypedDict):
    """One executed skill of a recording, as `recorded_skills` gives it."""

    skill: int
    signature: Optional[npt.NDArray[np.float64]]
    stop: Optional[list[float]]

@type_check_only
class Goal(TypedDict):
    """One skill's goal, as `SkillGraph.goals` gives it."""

    skill: int
    position: list[float]
    orientation: list[float]
    aperture: Optional[float]
    count: int

@type_check_only
class State(TypedDict):
    """One (skill, mode) state, as `ManipulationGraph.states` gives it."""

    skill: int
    mode: int
    kind: str
    count: int

@type_check_only
class Verdict(TypedDict):
    """The monitor's verdict on one executed skill."""

    verdict: str
    mode: Optional[int]
    novelty_score: Optional[float]
    novel_by: Optional[Literal["touch", "stop"]]

@type_check_only
class _Observation(TypedDict):
    skill: int
    signature: _Floats
    outcome: str

@type_check_only
class Observation(_Observation, total=False):
    """One training observation for `ManipulationGraph.learn` (`stop` optional)."""

    stop: _Floats

def segment(
    values: _Floats,
    times: Optional[_Floats] = None,
    hazard: Union[int, float, str, None] = None,
    model: Literal["niw", "diag"] = "niw",
    mean: Literal["constant", "linear", "mixed"] = "mixed",
    exact: bool = False,
    online: bool = False,
) -> npt.NDArray[np.int64]:
    """The indices where segments begin, as `manigraph segment` finds them."""

@final
class OnlineSegmenter:
    """Changepoints decided as the samples come (one `update` per sample), each `lag`
    samples after it happened, as `segment(..., online=True)` decides them; `calibration`
    (a few seconds of the stream's channels) sets the z-score and the prior."""

    def __new__(
        cls,
        calibration: _Floats,
        period: Optional[float] = None,
        hazard: Union[int, float, str, None] = None,
        model: Literal["niw", "diag"] = "niw",
        mean: Literal["constant", "linear", "mixed"] = "mixed",
        exact: bool = False,
        lag: int = 10,
    ) -> "OnlineSegmenter": ...
    def update(self, row: _Floats) -> npt.NDArray[np.int64]:
        """Takes one sample; the changepoints decided with it."""
    def update_many(self, rows: _Floats) -> npt.NDArray[np.int64]:
        """Takes a block of samples (rows); the changepoints decided with them."""
    @property
    def changepoints(self) -> npt.NDArray[np.int64]:
        """Every changepoint decided so far."""
    def finish(self) -> npt.NDArray[np.int64]:
        """The changepoints so far and the current segment's start if not yet decided."""
    @property
    def samples(self) -> int:
        """How many samples it has taken."""
    @property
    def run_length(self) -> int:
        """How long ago (samples) the most probable current segment began."""

def read_recording(
    path: _Path,
    format: Optional[Literal["mcap", "bag", "rosbag2", "csv", "hiro", "lerobot"]] = None,
    episode: Optional[int] = None,
    column_kinds: Optional[Mapping[str, _StreamKind]] = None,
    tf_tool: Optional[str] = None,
    tf_object: Optional[str] = None,
    tf_base: Optional[str] = None,
    ros_topics: Optional[Mapping[str, _StreamKind]] = None,
    stamps: Literal["header", "log"] = "header",
    joint_fields: Optional[Sequence[Literal["position", "velocity", "effort"]]] = None,
    urdf: Optional[_Path] = None,
) -> dict[str, Stream]:
    """The streams of a robot recording (MCAP of ROS 2 or ROS 1 messages, ROS 1 bag, ROS 2
    bag folder or .db3 file, CSV folder, HIRO trial, LeRobot dataset or Parquet file); of a
    LeRobot dataset, `episode` picks the episode and `column_kinds` gives a column's kind;
    of a ROS recording, `tf_tool` and `tf_object` name /tf frames whose poses become the
    streams `tf/FRAME`, in the frame `tf_base` (the root of the tool's tree by default),
    `ros_topics` maps topics of any message type to the kind of the stream each gives,
    read by the definition the recording carries, `stamps` is the time each message is read
    at: its header's stamp (unset: its log time) or the time the recording logged it,
    `joint_fields` lists the JointState fields read beside the positions, and `urdf` is the
    robot's URDF file, whose joints at the joint states' positions place its links as
    frames for `tf_tool`, `tf_object` and `tf_base`."""

def inspect_recording(
    path: _Path,
    format: Optional[Literal["mcap", "bag", "rosbag2", "csv", "hiro", "lerobot"]] = None,
    episode: Optional[int] = None,
    column_kinds: Optional[Mapping[str, _StreamKind]] = None,
    tf_tool: Optional[str] = None,
    tf_object: Optional[str] = None,
    tf_base: Optional[str] = None,
    ros_topics: Optional[Mapping[str, _StreamKind]] = None,
    stamps: Literal["header", "log"] = "header",
    joint_fields: Optional[Sequence[Literal["position", "velocity", "effort"]]] = None,
    urdf: Optional[_Path] = None,
) -> Contents:
    """What a recording holds, read as `read_recording` reads it: its streams (without their
    values), and of a ROS recording its /tf transforms, the topics that give no stream and
    those whose header stamps were unset."""

def lerobot_episodes(path: _Path, task_index: Optional[int] = None) -> list[int]:
    """The episode indices of a LeRobot dataset or Parquet file (of one task if given)."""

def tactile_signature(
    electrodes: _Floats,
    pdc: _Floats,
    pac: _Floats,
    rest_electrodes: _Floats,
    rest_pdc: _Floats,
    period: float = 0.01,
    move_time: float = 0.25,
    hold_time: float = 0.1,
) -> npt.NDArray[np.float64]:
    """The tactile signature of one exploration from its BioTac frames (raw counts)."""

def arm_stop(
    goal_position: _Floats,
    goal_orientation: _Floats,
    reached_position: _Floats,
    reached_orientation: _Floats,
) -> list[float]:
    """Where the arm stopped against its goal: x y z (mm) in the goal's frame."""

def recorded_skills(
    path: _Path,
    format: Optional[Literal["mcap", "bag", "rosbag2", "csv", "hiro", "lerobot"]] = None,
    episode: Optional[int] = None,
    column_kinds: Optional[Mapping[str, _StreamKind]] = None,
    tf_tool: Optional[str] = None,
    tf_object: Optional[str] = None,
    tf_base: Optional[str] = None,
    ros_topics: Optional[Mapping[str, _StreamKind]] = None,
    stamps: Literal["header", "log"] = "header",
    joint_fields: Optional[Sequence[Literal["position", "velocity", "effort"]]] = None,
    urdf: Optional[_Path] = None,
) -> list[RecordedSkill]:
    """What the monitor takes from each skill of a recorded execution, read as
    `read_recording` reads it (the same arguments)."""

@final
class SkillGraph:
    """The skills and their transitions (`skill_graph.json`)."""

    @staticmethod
    def load(path: _Path) -> "SkillGraph":
        """Reads `skill_graph.json` at `path`."""

    @staticmethod
    def from_json(text: str) -> "SkillGraph":
        """The graph in `text`."""

    def to_json(self) -> str:
        """The JSON `load` reads."""

    def to_dot(self) -> str:
        """Graphviz DOT of the skills and their transitions."""

    def __len__(self) -> int:
        """Number of skills."""

    def goals(self) -> list[Goal]:
        """Per skill its goal."""

    def sample_traversal(self, seed: int, max_steps: int = 50) -> list[int]:
        """A traversal sampled by edge strength from `seed`: skill ids in order."""

@final
class ManipulationGraph:
    """Skills × contact modes, and the monitor (`manipulation_graph.json`)."""

    @staticmethod
    def learn(executions: Sequence[Sequence[Observation]]) -> "ManipulationGraph":
        """Learns the graph from training executions."""

    @staticmethod
    def load(path: _Path) -> "ManipulationGraph":
        """Reads `manipulation_graph.json` at `path`."""

    @staticmethod
    def from_json(text: str) -> "ManipulationGraph":
        """The graph in `text`."""

    def to_json(self) -> str:
        """The JSON `load` reads."""

    def save(self, path: _Path) -> None:
        """Writes the JSON to `path` atomically."""

    def to_dot(self) -> str:
        """Graphviz DOT of the states and transitions."""

    @property
    def n_modes(self) -> int:
        """Number of contact modes."""

    @property
    def states(self) -> list[State]:
        """The (skill, mode) states."""

    def monitor(
        self, skill: int, signature: _Floats, stop: Optional[_Floats] = None
    ) -> Verdict:
        """The verdict on one executed skill."""
