"""Tests of the Python bindings (`bash scripts/test.sh` builds them with maturin and runs
these with pytest). `MANIGRAPH_BIN`, when set, is the `manigraph` command line, against
which the bindings' segmentation is checked and with which a skill graph is learned."""
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import manigraph

ROOT = pathlib.Path(__file__).resolve().parents[3]
FIXTURES = ROOT / "fixtures"
BIN = os.environ.get("MANIGRAPH_BIN")


def steps(seed=7):
    """Two channels whose means jump at rows 150 and 300, with noise."""
    rng = np.random.default_rng(seed)
    means = np.repeat([[0.0, 1.0], [2.0, -1.0], [-1.0, 0.5]], 150, axis=0)
    return means + 0.3 * rng.normal(size=means.shape)


def test_segment_finds_the_jumps():
    found = manigraph.segment(steps())
    assert found.dtype == np.int64
    assert len(found) == 2
    assert abs(found[0] - 150) <= 3 and abs(found[1] - 300) <= 3


def test_segment_reads_one_channel_and_lists():
    x = steps()[:, 0]
    assert list(manigraph.segment(x)) == list(manigraph.segment(x.tolist()))
    online = manigraph.segment(x, online=True)
    assert len(online) >= 1 and all(0 < c < len(x) for c in online)


def test_segment_with_times_takes_a_hazard_in_seconds():
    x = steps()
    times = np.arange(len(x)) * 0.01
    found = manigraph.segment(x, times=times, hazard="1.5s")
    assert len(found) == 2 and abs(found[1] - 300) <= 3


def test_segment_refuses_bad_input_by_name():
    with pytest.raises(ValueError, match="dimensions"):
        manigraph.segment(np.zeros((4, 3, 2)))
    with pytest.raises(ValueError, match="model"):
        manigraph.segment(steps(), model="gauss")
    with pytest.raises(ValueError, match="mean"):
        manigraph.segment(steps(), mean="quadratic")
    with pytest.raises(ValueError, match="infinite"):
        manigraph.segment([0.0, 1.0, float("inf")])
    with pytest.raises(ValueError, match="times"):
        manigraph.segment(steps(), times=np.zeros(len(steps())))
    with pytest.raises(ValueError, match="hazard"):
        manigraph.segment(steps(), hazard="soon")


def test_online_segmenter_decides_what_segment_decides_online():
    x = steps()
    times = np.arange(len(x)) * 0.01
    # Calibrated on the whole series, it z-scores and sets its prior as `segment` does.
    seg = manigraph.OnlineSegmenter(x, period=0.01, hazard="1.5s")
    decided = [(i, c) for i, row in enumerate(x) for c in seg.update(row)]
    batch = manigraph.segment(x, times=times, hazard="1.5s", online=True)
    assert [c for _, c in decided] == list(seg.changepoints) == list(batch)
    assert len(batch) == 2
    # Each decided the lag (10 samples) after it happened.
    assert all(i == c + 10 for i, c in decided)
    assert seg.samples == len(x) and seg.run_length == len(x) - 1 - batch[-1]
    # In blocks, the same; and the end of a stream gives the segment too recent to decide.
    blocks = manigraph.OnlineSegmenter(x, period=0.01, hazard="1.5s")
    found = np.concatenate([blocks.update_many(x[i:i + 64]) for i in range(0, len(x), 64)])
    assert list(found) == list(batch)
    cut = manigraph.OnlineSegmenter(x, period=0.01, hazard="1.5s")
    cut.update_many(x[:305])
    assert list(cut.changepoints) == [batch[0]]
    assert list(cut.finish()) == list(manigraph.segment(x[:305], times=times[:305],
                                                        hazard="1.5s", online=True))


def test_online_segmenter_calibrated_on_a_rest_finds_the_steps_after_it():
    x = steps(5)
    seg = manigraph.OnlineSegmenter(x[:100], hazard=150)
    found = seg.update_many(x)
    assert len(found) == 2 and abs(found[0] - 150) <= 3 and abs(found[1] - 300) <= 3


def test_online_segmenter_refuses_bad_input_by_name():
    seg = manigraph.OnlineSegmenter(steps())
    with pytest.raises(ValueError, match="row: a sample has 3 values, the detector expects 2"):
        seg.update([0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="row: sample 0: channel 1 is infinite"):
        seg.update([0.0, float("inf")])
    with pytest.raises(ValueError, match="rows: 3 columns, the calibration has 2"):
        seg.update_many(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="period: expected a time > 0 s"):
        manigraph.OnlineSegmenter(steps(), period=0.0)
    with pytest.raises(ValueError, match="model"):
        manigraph.OnlineSegmenter(steps(), model="gauss")


@pytest.mark.skipif(BIN is None, reason="MANIGRAPH_BIN not set")
def test_segment_agrees_with_the_command_line(tmp_path):
    x = steps(11)
    path = tmp_path / "steps.csv"
    np.savetxt(path, x, delimiter=",", header="a,b", comments="")
    out = subprocess.run([BIN, "segment", str(path), "--mean", "constant"], check=True,
                         capture_output=True, text=True).stdout
    assert list(manigraph.segment(x, mean="constant")) == json.loads(out)["changepoints"]


def test_read_recording_gives_numpy_streams():
    streams = manigraph.read_recording(FIXTURES / "hiro_snap/success/S-02")
    kinds = {s["kind"] for s in streams.values()}
    assert {"wrench", "pose"} <= kinds
    wrench = next(s for s in streams.values() if s["kind"] == "wrench")
    assert wrench["values"].shape == (6659, 6)
    assert wrench["times"].shape == (6659,)
    assert np.all(np.diff(wrench["times"]) > 0)
    assert len(wrench["channels"]) == 6


def test_read_recording_names_the_missing_file(tmp_path):
    with pytest.raises(OSError, match="nothing_here"):
        manigraph.read_recording(tmp_path / "nothing_here.mcap")
    with pytest.raises(ValueError, match="format"):
        manigraph.read_recording(tmp_path, format="rosbag1")


def test_read_recording_reads_a_lerobot_episode_as_the_trial_it_came_from():
    trial = manigraph.read_recording(FIXTURES / "hiro_snap/failure/E-06")
    kinds = {"observation.state": "pose", "observation.force_torque": "wrench"}
    streams = manigraph.read_recording(FIXTURES / "lerobot/v3.0", episode=1, column_kinds=kinds)
    assert set(streams) == {"observation/state", "observation/force_torque"}
    for kind in ("pose", "wrench"):
        ours = next(s for s in streams.values() if s["kind"] == kind)
        theirs = next(s for s in trial.values() if s["kind"] == kind)
        assert ours["values"].shape == theirs["values"].shape
        np.testing.assert_allclose(ours["times"], theirs["times"], atol=1e-9)
        np.testing.assert_allclose(ours["values"], theirs["values"], rtol=2e-6, atol=2e-6)
    with pytest.raises(OSError, match="2 episodes"):
        manigraph.read_recording(FIXTURES / "lerobot/v3.0")
    assert manigraph.lerobot_episodes(FIXTURES / "lerobot/v3.0") == [0, 1]
    assert manigraph.lerobot_episodes(FIXTURES / "lerobot/v2.1", task_index=1) == []
    with pytest.raises(ValueError, match="is not one of"):
        manigraph.read_recording(FIXTURES / "lerobot/v3.0", episode=1,
                                 column_kinds={"observation.state": "joints"})
    with pytest.raises(ValueError, match="for LeRobot datasets"):
        manigraph.read_recording(FIXTURES / "hiro_snap/failure/E-06", episode=0)


def test_read_recording_reads_a_ros2_bag_as_the_trial_it_came_from():
    trial = manigraph.read_recording(FIXTURES / "hiro_snap/success/S-02")
    # Compressed as a file (rosbags wrote it): folder and format inferred, or named.
    for streams in (manigraph.read_recording(FIXTURES / "rosbag2/sqlite3_file_zstd"),
                    manigraph.read_recording(FIXTURES / "rosbag2/sqlite3_file_zstd",
                                             format="rosbag2")):
        assert set(streams) == {"pose", "wrench"}
        for kind in ("pose", "wrench"):
            ours, theirs = streams[kind], trial[kind]
            assert ours["kind"] == kind
            np.testing.assert_allclose(ours["times"], theirs["times"], atol=1e-9)
            np.testing.assert_array_equal(ours["values"][:, :3], theirs["values"][:, :3])
        # The same rotations, whatever the quaternions' signs.
        dots = np.abs(np.sum(streams["pose"]["values"][:, 3:] * trial["pose"]["values"][:, 3:],
                             axis=1))
        np.testing.assert_allclose(dots, 1.0, atol=1e-12)
    with pytest.raises(OSError, match="no metadata.yaml and no .db3 files"):
        manigraph.read_recording(FIXTURES / "hiro_snap/success/S-02", format="rosbag2")


def test_read_recording_reads_the_biotac_drivers_hand_message():
    ros1 = manigraph.read_recording(FIXTURES / "rosbag1/biotac_hand.bag")
    assert sorted(ros1) == sorted(f"biotac_pub/bt{p}/{part}" for p in (1, 3) for part in
                                  ("electrodes", "pressure", "temperature", "vibration"))
    electrodes = ros1["biotac_pub/bt3/electrodes"]
    assert electrodes["kind"] == "electrodes" and electrodes["values"].shape == (200, 19)
    # Frame 0 of the BioTac at board position 3 is the fixture script's frame 1000.
    np.testing.assert_array_equal(electrodes["values"][0],
                                  [3000 + 17 * j + (1000 * (j + 1)) % 23 for j in range(19)])
    assert ros1["biotac_pub/bt1/vibration"]["values"].shape == (200 * 22, 1)
    ros2 = manigraph.read_recording(FIXTURES / "rosbag2/biotac_hand")
    for name, stream in ros1.items():
        np.testing.assert_array_equal(ros2[name]["values"], stream["values"])
        np.testing.assert_array_equal(ros2[name]["times"], stream["times"])


def test_read_recording_gives_each_publishers_joints_a_stream():
    # On /joint_states an arm's driver, a gripper's and an estimator of efforts only.
    streams = manigraph.read_recording(FIXTURES / "rosbag1/shared_topics.bag")
    assert list(streams) == ["joint_states/arm_joint_1", "joint_states/finger_left", "wrench"]
    arm = streams["joint_states/arm_joint_1"]
    assert arm["channels"] == [f"arm_joint_{j}" for j in range(1, 7)]
    k = np.arange(200)[:, None]
    np.testing.assert_allclose(arm["values"], 0.1 * np.arange(1, 7) + 0.001 * k, atol=1e-12)
    assert streams["joint_states/finger_left"]["values"].shape == (100, 2)
    # The estimator's efforts, where asked for.
    streams = manigraph.read_recording(FIXTURES / "rosbag1/shared_topics.bag",
                                       joint_fields=["position", "effort"])
    effort = streams["joint_states/arm_joint_1/effort"]
    np.testing.assert_array_equal(effort["values"][0], -np.arange(6.0))
    with pytest.raises(ValueError, match="joint_fields: `torque` is not a JointState field"):
        manigraph.read_recording(FIXTURES / "rosbag1/shared_topics.bag", joint_fields=["torque"])


def test_read_recording_places_the_robots_links_by_its_urdf():
    bag, urdf = FIXTURES / "rosbag2/shared_topics", FIXTURES / "urdf/arm.urdf"
    streams = manigraph.read_recording(bag, urdf=urdf, tf_tool="tool0")
    assert streams["tf/tool0"]["kind"] == "pose"
    assert streams["tf/tool0"]["values"].shape == (200, 7)
    # The left finger in the flange: its prismatic joint's shift alone, as the gripper's
    # driver publishes it (0.02 + 0.0001 g at 10.003 s + 20 ms × g), interpolated between.
    finger = manigraph.read_recording(bag, urdf=str(urdf), tf_tool="finger_left_link",
                                      tf_base="flange")["tf/finger_left_link"]
    t = finger["times"]
    np.testing.assert_allclose(finger["values"][:, 1], 0.02 + 0.0001 * (t - 10.003) / 0.02,
                               atol=1e-9)
    np.testing.assert_allclose(finger["values"][:, 2], 0.05, atol=1e-12)
    frames = {f["child"] for f in manigraph.inspect_recording(bag, urdf=urdf)["transforms"]}
    assert "tool0" in frames and "finger_right_link" in frames
    with pytest.raises(ValueError, match="urdf: .*no_such.urdf: cannot read"):
        manigraph.read_recording(bag, urdf=FIXTURES / "no_such.urdf")
    with pytest.raises(ValueError, match="urdf, ros_topics, stamps and joint_fields are for ROS"):
        manigraph.read_recording(FIXTURES / "hiro_snap/success/S-02", urdf=urdf)


def test_read_recording_reads_at_the_stamps_chosen():
    bag = FIXTURES / "rosbag2/unstamped"
    bag_times = 3.0 + 0.02 * np.arange(100)
    # The pose's stamps are unset: at the bag's times; the wrench at its stamps, 2 ms before.
    streams = manigraph.read_recording(bag)
    np.testing.assert_allclose(streams["tool_pose"]["times"], bag_times, atol=1e-9)
    np.testing.assert_allclose(streams["wrench"]["times"], bag_times - 0.002, atol=1e-9)
    assert manigraph.inspect_recording(bag)["unstamped_topics"] == [
        {"topic": "tool_pose", "messages": 100}]
    logged = manigraph.read_recording(bag, stamps="log")
    np.testing.assert_allclose(logged["wrench"]["times"], bag_times, atol=1e-9)
    assert manigraph.inspect_recording(bag, stamps="log")["unstamped_topics"] == []
    with pytest.raises(ValueError, match='stamps: "bag" is not "header" or "log"'):
        manigraph.read_recording(bag, stamps="bag")
    with pytest.raises(ValueError, match="stamps and joint_fields are for ROS recordings"):
        manigraph.read_recording(FIXTURES / "hiro_snap/success/S-02", stamps="log")


def test_read_recording_reads_chosen_topics_by_their_definitions():
    bag = FIXTURES / "rosbag2/topics_sqlite3"
    streams = manigraph.read_recording(bag, ros_topics={"/ft": "wrench", "odom": "pose"})
    assert list(streams) == ["ft", "odom"]
    ft = streams["ft"]
    assert ft["kind"] == "wrench" and ft["channels"] == ["Fx", "Fy", "Fz", "Mx", "My", "Mz"]
    # robotiq_ft_sensor/FtSensor has no header: its messages are at the bag's times.
    np.testing.assert_allclose(ft["times"], 5.0 + 0.02 * np.arange(100), atol=1e-9)
    np.testing.assert_array_equal(ft["values"][:, 0], np.float32(0.5 * np.arange(100)))
    odom = streams["odom"]
    assert odom["channels"] == ["x", "y", "z", "qw", "qx", "qy", "qz"]
    a = 0.01 * np.arange(100)
    np.testing.assert_allclose(odom["values"][:, 3], np.cos(a), atol=1e-12)
    contents = manigraph.inspect_recording(bag, ros_topics={"imu": "other"})
    assert list(contents["streams"]) == ["imu"]
    with pytest.raises(ValueError, match="is not a stream kind"):
        manigraph.read_recording(bag, ros_topics={"ft": "force"})
    with pytest.raises(OSError, match="is not in the recording"):
        manigraph.read_recording(bag, ros_topics={"joint_states": "other"})


def test_read_recording_reads_the_tool_pose_from_tf():
    bag = FIXTURES / "rosbag2/tf"
    assert set(manigraph.read_recording(bag)) == {"wrench"}
    streams = manigraph.read_recording(bag, tf_tool="tool", tf_base="camera")
    tool = streams["tf/tool"]
    assert tool["kind"] == "pose" and tool["values"].shape == (299, 7)
    # The same stream from the ROS 1 bag of the same transforms.
    ros1 = manigraph.read_recording(FIXTURES / "rosbag1/tf.bag", tf_tool="tool",
                                    tf_base="camera")
    np.testing.assert_array_equal(ros1["tf/tool"]["values"], tool["values"])
    # At 2 s: the link turned 0.5 rad, the tool 0.4 m out and 0.35 m up, seen from the
    # camera at (1, 0, 0.5) turned half a turn about z.
    i = int(np.argmin(np.abs(tool["times"] - 2.0)))
    assert abs(tool["times"][i] - 2.0) < 1e-9
    x, y, z = tool["values"][i, :3]
    np.testing.assert_allclose([x, y, z], [1 - 0.4 * np.cos(0.5), -0.4 * np.sin(0.5), -0.15],
                               atol=1e-12)
    with pytest.raises(OSError, match="frame gripper is not in"):
        manigraph.read_recording(bag, tf_tool="gripper")
    with pytest.raises(ValueError, match="are for ROS recordings"):
        manigraph.read_recording(FIXTURES / "hiro_snap/success/S-02", tf_tool="tool")


def test_inspect_recording_lists_streams_and_transforms():
    contents = manigraph.inspect_recording(FIXTURES / "rosbag2/tf", tf_tool="tool")
    assert list(contents["streams"]) == ["wrench", "tf/tool"]
    tool = contents["streams"]["tf/tool"]
    assert (tool["kind"], tool["samples"]) == ("pose", 299)
    assert abs(tool["start"] - 1.005) < 1e-9 and abs(tool["end"] - 2.995) < 1e-9
    moving = [(t["parent"], t["child"], t["samples"]) for t in contents["transforms"]
              if t["moving"]]
    assert moving == [("base", "link1", 101), ("link1", "link2", 200)]
    assert contents["skipped_topics"] == []
    # Of any recording: a HIRO trial has streams alone.
    trial = manigraph.inspect_recording(FIXTURES / "hiro_snap/success/S-02")
    assert trial["streams"]["wrench"]["samples"] == 6659 and trial["transforms"] == []
    with pytest.raises(ValueError, match="are for ROS recordings"):
        manigraph.inspect_recording(FIXTURES / "hiro_snap/success/S-02", tf_tool="tool")


def test_read_recording_reorders_a_pose_named_in_ros_order(tmp_path):
    pa = pytest.importorskip("pyarrow")
    pq = pytest.importorskip("pyarrow.parquet")
    root = tmp_path / "dataset"
    (root / "meta").mkdir(parents=True)
    (root / "data/chunk-000").mkdir(parents=True)
    half = np.sqrt(0.5)
    # x y z qx qy qz qw: a quarter turn about z, then none.
    pose = [[0.1, 0.2, 0.3, 0.0, 0.0, half, half], [0.1, 0.2, 0.4, 0.0, 0.0, 0.0, 1.0]]
    table = pa.table({
        "observation.pose": pa.array(pose, pa.list_(pa.float32(), 7)),
        "frame_index": pa.array([0, 1], pa.int64()),
        "episode_index": pa.array([3, 3], pa.int64()),
    })
    pq.write_table(table, root / "data/chunk-000/file-000.parquet")
    names = ["x", "y", "z", "qx", "qy", "qz", "qw"]
    (root / "meta/info.json").write_text(json.dumps({
        "codebase_version": "v3.0", "fps": 10,
        "features": {"observation.pose": {"dtype": "float32", "shape": [7], "names": names}},
    }))
    streams = manigraph.read_recording(root)
    pose = streams["observation/pose"]
    assert pose["kind"] == "pose"
    assert pose["channels"] == ["x", "y", "z", "qw", "qx", "qy", "qz"]
    np.testing.assert_allclose(pose["times"], [0.0, 0.1])
    np.testing.assert_allclose(pose["values"][0], [0.1, 0.2, 0.3, half, 0.0, 0.0, half], rtol=1e-6)
    np.testing.assert_allclose(pose["values"][1][3:], [1.0, 0.0, 0.0, 0.0])
    with pytest.raises(OSError, match="no episode 0"):
        manigraph.read_recording(root, episode=0)


def observation(skill, a, outcome, i):
    """Skill 0 succeeds near signature (0, 1) and fails ("slip") near (5, 1)."""
    return {
        "skill": skill,
        "signature": np.array([a + 0.01 * (i // 2 % 3), 1.0 - 0.01 * (i // 2 % 2)]),
        "stop": [0.0, 0.0, 0.01 * (i % 4)],
        "outcome": outcome,
    }


def training():
    return [[observation(0, 0.0, "success", i) if i % 2 == 0 else
             observation(0, 5.0, "slip", i)] for i in range(12)]


def test_manipulation_graph_monitors_success_known_failure_and_novel():
    graph = manigraph.ManipulationGraph.learn(training())
    assert graph.n_modes == 2
    assert {s["kind"] for s in graph.states} == {"success", "slip"}
    assert graph.monitor(0, [0.0, 1.0], stop=[0.0, 0.0, 0.0])["verdict"] == "success"
    assert graph.monitor(0, [5.0, 1.0])["verdict"] == "slip"
    far = graph.monitor(0, [-9.0, 1.0])
    assert far["verdict"] == "novel" and far["novel_by"] == "touch" and far["novelty_score"] > 1
    # The touch of a success, the arm stopped 6 mm short of its goal.
    short = graph.monitor(0, [0.0, 1.0], stop=[0.0, 0.0, -6.0])
    assert short["verdict"] == "novel" and short["novel_by"] == "stop"
    # A skill never observed.
    assert graph.monitor(1, [0.0, 1.0])["verdict"] == "novel"


def test_manipulation_graph_round_trips_through_its_file(tmp_path):
    graph = manigraph.ManipulationGraph.learn(training())
    path = tmp_path / "manipulation_graph.json"
    graph.save(path)
    again = manigraph.ManipulationGraph.load(path)
    assert again.to_json() == graph.to_json()
    for probe in ([0.0, 1.0], [5.0, 1.0], [2.5, 1.0], [-9.0, 1.0]):
        assert again.monitor(0, probe) == graph.monitor(0, probe)
    assert "digraph" in again.to_dot()
    assert not list(tmp_path.glob("*.tmp*"))


def test_manipulation_graph_refuses_bad_input_by_name(tmp_path):
    graph = manigraph.ManipulationGraph.learn(training())
    with pytest.raises(ValueError, match="3 values, the graph's signatures have 2"):
        graph.monitor(0, [0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="stop: 2 values"):
        graph.monitor(0, [0.0, 1.0], stop=[0.0, 1.0])
    broken = training()
    del broken[3][0]["outcome"]
    with pytest.raises(ValueError, match="execution 3, observation 0: no \"outcome\""):
        manigraph.ManipulationGraph.learn(broken)
    text = json.loads(graph.to_json())
    text["schema_version"] = 999
    path = tmp_path / "manipulation_graph.json"
    path.write_text(json.dumps(text))
    with pytest.raises(ValueError, match="schema_version"):
        manigraph.ManipulationGraph.load(path)


@pytest.mark.skipif(BIN is None, reason="MANIGRAPH_BIN not set")
def test_skill_graph_from_the_command_line(tmp_path):
    subprocess.run([BIN, "simulate", "--task", "grasp", "--demos", "4", "--seed", "3",
                    "--out", str(tmp_path / "sim")], check=True, capture_output=True)
    subprocess.run([BIN, "learn", str(tmp_path / "sim"), "--out", str(tmp_path / "model")],
                   check=True, capture_output=True)
    # The simulated demonstrations are MCAP files of ROS 2 messages.
    streams = manigraph.read_recording(next((tmp_path / "sim/demos").glob("*.mcap")))
    kinds = {s["kind"] for s in streams.values()}
    assert {"pose", "object_pose", "wrench", "electrodes", "pressure", "vibration"} <= kinds
    for s in streams.values():
        assert s["values"].shape == (len(s["times"]), len(s["channels"]))
    graph = manigraph.SkillGraph.load(tmp_path / "model/skill_graph.json")
    assert len(graph) >= 2
    goals = graph.goals()
    assert len(goals) == len(graph)
    for g in goals:
        assert len(g["position"]) == 3
        assert abs(np.linalg.norm(g["orientation"]) - 1) < 1e-9
    traversal = graph.sample_traversal(5)
    assert traversal == graph.sample_traversal(5)
    assert all(0 <= s < len(graph) for s in traversal)
    assert manigraph.SkillGraph.from_json(graph.to_json()).to_json() == graph.to_json()
    with pytest.raises(ValueError, match="skill_graph"):
        manigraph.SkillGraph.load(tmp_path / "model/skill_graph.dot")


def exploration_frames(tips=1):
    """One period (0.01 s) out, one held, one back, one held for each of the 8 movements:
    32 frames. The pressure climbs by 10 counts a frame; the fifth movement (+z) presses
    electrode 0 by 99 counts while held out (frame 17)."""
    n = 32
    electrodes = np.full((n, tips, 19), 3000.0)
    electrodes[17, :, 0] -= 99
    pdc = 2400.0 + 10.0 * np.arange(n)[:, None].repeat(tips, 1)
    pac = np.full((n, tips, 22), 2048.0)
    return electrodes, pdc, pac, np.full((tips, 19), 3000.0), np.full(tips, 2400.0)


def test_tactile_signature_of_an_exploration():
    values = manigraph.tactile_signature(*exploration_frames(), period=0.01,
                                         move_time=0.01, hold_time=0.01)
    assert values.shape == (9,)
    assert values[2] == pytest.approx(1.55)  # mean pressure above rest: 155 counts / 100
    assert values[3] == pytest.approx(3.1)  # its range: 310 counts / 100
    # The largest change one movement makes, held out against held back: the pressure
    # 20 counts (two frames of climbing), the electrodes 99 counts.
    assert values[7] == pytest.approx(np.log10(21))
    assert values[8] == pytest.approx(2.0)
    two = manigraph.tactile_signature(*exploration_frames(2), period=0.01,
                                      move_time=0.01, hold_time=0.01)
    assert np.allclose(two, np.r_[values, values])


def test_tactile_signature_refuses_bad_frames_by_name():
    e, p, a, re, rp = exploration_frames()
    short = dict(period=0.01, move_time=0.01, hold_time=0.01)
    with pytest.raises(ValueError, match="31 frames.*records 32"):
        manigraph.tactile_signature(e[1:], p[1:], a[1:], re, rp, **short)
    with pytest.raises(ValueError, match="pac: shape"):
        manigraph.tactile_signature(e, p, a[:, :, :20], re, rp, **short)
    bad = e.copy()
    bad[3, 0, 5] = 2.5
    with pytest.raises(ValueError, match=r"electrodes\[3, 0, 5\]"):
        manigraph.tactile_signature(bad, p, a, re, rp, **short)
    with pytest.raises(ValueError, match="move_time"):
        manigraph.tactile_signature(e, p, a, re, rp, period=0.01, move_time=0.0)
    # The default exploration at 100 Hz records 560 frames, not 32.
    with pytest.raises(ValueError, match="records 560"):
        manigraph.tactile_signature(e, p, a, re, rp)


def test_arm_stop_is_in_the_goal_frame_in_mm():
    down = [0.0, 1.0, 0.0, 0.0]  # the tool's z axis along the world's -z
    stop = manigraph.arm_stop([0.4, 0.0, 0.10], down, [0.4, 0.0, 0.104], down)
    assert stop == pytest.approx([0.0, 0.0, -4.0])  # 4 mm back along the tool's axis
    with pytest.raises(ValueError, match="goal_orientation: not a unit quaternion"):
        manigraph.arm_stop([0, 0, 0], [1, 1, 0, 0], [0, 0, 0], down)
    with pytest.raises(ValueError, match="reached_position: expected x y z"):
        manigraph.arm_stop([0, 0, 0], down, [0, 0], down)


EXAMPLE = BIN and pathlib.Path(BIN).parent / "examples" / "exploration_frames"


@pytest.mark.skipif(BIN is None, reason="MANIGRAPH_BIN not set")
@pytest.mark.parametrize("task, steps", [("peg", 4), ("grasp", 3), ("unscrew", 3)])
def test_tactile_signature_matches_the_simulator(tmp_path, task, steps):
    """The simulated robot's exploration, its frames passed as arrays: the signature the
    library makes of the frames themselves."""
    path = tmp_path / "frames.json"
    subprocess.run([str(EXAMPLE), task, str(steps), "5", str(path)], check=True)
    d = json.loads(path.read_text())
    values = manigraph.tactile_signature(d["electrodes"], d["pdc"], d["pac"],
                                         d["rest_electrodes"], d["rest_pdc"],
                                         period=d["period"])
    assert np.abs(np.asarray(d["signature"])).max() > 0.1  # the fingertips felt something
    assert np.allclose(values, d["signature"], rtol=1e-9, atol=1e-9)


@pytest.mark.skipif(BIN is None, reason="MANIGRAPH_BIN not set")
def test_a_recorded_execution_monitors_as_the_command_line_does(tmp_path):
    sim, model = tmp_path / "sim", tmp_path / "model"
    run = lambda *args: subprocess.run([BIN, *args], check=True, capture_output=True,
                                       text=True).stdout
    run("simulate", "--task", "grasp", "--demos", "15", "--seed", "11", "--out", str(sim))
    run("learn", str(sim), "--out", str(model))
    run("explore", "--task", "grasp", "--model", str(model), "--demos", str(sim))
    recorded = tmp_path / "ex.mcap"
    live = json.loads(run("monitor", "--task", "grasp", "--model", str(model), "--seed", "5",
                          "--record", str(recorded)))["skills"]
    graph = manigraph.ManipulationGraph.load(model / "manipulation_graph.json")
    skills = manigraph.recorded_skills(recorded)
    assert [s["skill"] for s in skills] == [s["skill"] for s in live]
    for s, expected in zip(skills, live):
        verdict = graph.monitor(s["skill"], s["signature"], stop=s["stop"])
        assert verdict["verdict"] == expected["verdict"]
        assert verdict["mode"] == expected["mode"]
        assert np.allclose(s["stop"], expected["stop_mm"], rtol=1e-9, atol=1e-9)
    with pytest.raises(ValueError, match="manigraph/skills"):
        manigraph.recorded_skills(next((sim / "demos").glob("*.mcap")))
    # Read as any recording, with read_recording's arguments.
    again = manigraph.recorded_skills(recorded, format="mcap")
    assert [s["skill"] for s in again] == [s["skill"] for s in skills]
    assert all(np.array_equal(a["signature"], b["signature"]) for a, b in zip(again, skills))
    with pytest.raises(OSError, match="is not in the recording"):
        manigraph.recorded_skills(recorded, ros_topics={"gripper/force": "wrench"})
    with pytest.raises(ValueError, match="are for ROS recordings"):
        manigraph.recorded_skills(FIXTURES / "hiro_snap/success/S-02", tf_tool="tool")
