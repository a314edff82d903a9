#!/usr/bin/env python3
"""Make the LeRobot fixtures: the HIRO snap-assembly trials that have a pose log (S-02, a
success, and E-06, a failure) as two LeRobot datasets, written by pyarrow, so that the
Parquet reader is checked against files another implementation wrote.

    pip install pyarrow
    python3 scripts/make_lerobot_fixtures.py fixtures/hiro_snap fixtures/lerobot

- `v2.1/`: one Parquet file per episode (data/chunk-000/episode_00000K.parquet), float64,
  columns `observation.pose` (x y z roll pitch yaw, named in meta/info.json) and
  `observation.wrench` (names in an object, {"axes": [...]}), with `timestamp`; plain
  encoding, zstd-compressed.
- `v3.0/`: both episodes in one file (data/chunk-000/file-000.parquet), float32 as LeRobot
  writes them, the pose as `observation.state` and the wrench as
  `observation.force_torque` (names that do not tell their kind), no `timestamp` column
  (times from `frame_index` and the fps), an image column and a string column that are not
  streams; the floats byte-stream-split, zstd-compressed.

Episode 0 is S-02, episode 1 is E-06. The values are those of the .dat files, parsed as
float64 (and then rounded to float32 for v3.0).
"""
import json
import pathlib
import sys

import pyarrow as pa
import pyarrow.parquet as pq

TRIALS = ["success/S-02", "failure/E-06"]
FPS = 200
POSE_NAMES = ["x", "y", "z", "roll", "pitch", "yaw"]
WRENCH_NAMES = ["fx", "fy", "fz", "mx", "my", "mz"]


def table(path):
    rows = []
    for line in path.read_text().splitlines():
        if line.strip():
            rows.append([float(v) for v in line.split()])
    return rows


def episode(trial):
    pose = table(trial / "R_CartPos.dat")
    wrench = table(trial / "R_Torques.dat")
    assert [r[0] for r in pose] == [r[0] for r in wrench], trial
    return [r[0] for r in pose], [r[1:] for r in pose], [r[1:] for r in wrench]


def info(version, features, episodes, frames, data_path):
    return {
        "codebase_version": version,
        "robot_type": "hiro",
        "total_episodes": episodes,
        "total_frames": frames,
        "total_tasks": 1,
        "chunks_size": 1000,
        "fps": FPS,
        "data_path": data_path,
        "features": features,
    }


def bookkeeping(n, episode_index, start):
    return {
        "frame_index": pa.array(range(n), pa.int64()),
        "episode_index": pa.array([episode_index] * n, pa.int64()),
        "index": pa.array(range(start, start + n), pa.int64()),
        "task_index": pa.array([0] * n, pa.int64()),
    }


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    hiro, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    episodes = [episode(hiro / t) for t in TRIALS]
    frames = sum(len(t) for t, _, _ in episodes)

    # v2.1: a file per episode, float64, kinds told by the column names.
    root = out / "v2.1"
    (root / "data/chunk-000").mkdir(parents=True, exist_ok=True)
    (root / "meta").mkdir(parents=True, exist_ok=True)
    start = 0
    for k, (times, pose, wrench) in enumerate(episodes):
        n = len(times)
        columns = {
            "observation.pose": pa.array(pose, pa.list_(pa.float64())),
            "observation.wrench": pa.array(wrench, pa.list_(pa.float64())),
            "timestamp": pa.array(times, pa.float64()),
            **bookkeeping(n, k, start),
        }
        pq.write_table(pa.table(columns), root / f"data/chunk-000/episode_{k:06d}.parquet",
                       compression="zstd", compression_level=19, use_dictionary=False)
        start += n
    features = {
        "observation.pose": {"dtype": "float64", "shape": [6], "names": POSE_NAMES},
        "observation.wrench": {"dtype": "float64", "shape": [6], "names": {"axes": WRENCH_NAMES}},
        "timestamp": {"dtype": "float64", "shape": [1], "names": None},
        "frame_index": {"dtype": "int64", "shape": [1], "names": None},
        "episode_index": {"dtype": "int64", "shape": [1], "names": None},
        "index": {"dtype": "int64", "shape": [1], "names": None},
        "task_index": {"dtype": "int64", "shape": [1], "names": None},
    }
    path = "data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet"
    (root / "meta/info.json").write_text(
        json.dumps(info("v2.1", features, len(episodes), frames, path), indent=2) + "\n")

    # v3.0: one file, float32 fixed-size lists, no timestamps, other kinds of columns.
    root = out / "v3.0"
    (root / "data/chunk-000").mkdir(parents=True, exist_ok=True)
    (root / "meta").mkdir(parents=True, exist_ok=True)
    parts = []
    start = 0
    image = pa.struct([("bytes", pa.binary()), ("path", pa.string())])
    for k, (times, pose, wrench) in enumerate(episodes):
        n = len(times)
        columns = {
            "observation.state": pa.array(pose, pa.list_(pa.float32(), 6)),
            "observation.force_torque": pa.array(wrench, pa.list_(pa.float32(), 6)),
            "observation.images.wrist": pa.array([{"bytes": b"", "path": None}] * n, image),
            "language_instruction": pa.array(["snap the parts together"] * n, pa.string()),
            **bookkeeping(n, k, start),
        }
        parts.append(pa.table(columns))
        start += n
    pq.write_table(pa.concat_tables(parts), root / "data/chunk-000/file-000.parquet",
                   compression="zstd", compression_level=19,
                   use_dictionary=["language_instruction"],
                   column_encoding={f"{c}.list.element": "BYTE_STREAM_SPLIT"
                                    for c in ["observation.state", "observation.force_torque"]})
    features = {
        "observation.state": {"dtype": "float32", "shape": [6], "names": {"pose": POSE_NAMES}},
        "observation.force_torque": {"dtype": "float32", "shape": [6], "names": WRENCH_NAMES},
        "observation.images.wrist": {"dtype": "image", "shape": [0, 0, 3],
                                     "names": ["height", "width", "channels"]},
        "frame_index": {"dtype": "int64", "shape": [1], "names": None},
        "episode_index": {"dtype": "int64", "shape": [1], "names": None},
        "index": {"dtype": "int64", "shape": [1], "names": None},
        "task_index": {"dtype": "int64", "shape": [1], "names": None},
    }
    path = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
    (root / "meta/info.json").write_text(
        json.dumps(info("v3.0", features, len(episodes), frames, path), indent=2) + "\n")
    print(f"pyarrow {pa.__version__}: {len(episodes)} episodes, {frames} frames, into {out}")


if __name__ == "__main__":
    main()
