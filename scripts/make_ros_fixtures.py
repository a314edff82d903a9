#!/usr/bin/env python3
"""Make the ROS bag fixtures, written by the `rosbags` library (an implementation of
rosbag2, ROS 1 bags, CDR and the ROS 1 serialisation independent of this project's), so
that the bag readers are checked against bags another writer made.

    pip install rosbags
    python3 scripts/make_ros_fixtures.py fixtures/hiro_snap fixtures

Into `fixtures/rosbag2/`:

- `sqlite3/`: the HIRO trial E-06 as `/pose` (geometry_msgs/msg/PoseStamped, the logged
  roll pitch yaw turned into a quaternion, fixed axes: R = Rz(yaw) Ry(pitch) Rx(roll)) and
  `/wrench` (geometry_msgs/msg/WrenchStamped), sqlite3 storage, uncompressed, metadata
  version 8.
- `sqlite3_file_zstd/`: the trial S-02 the same way, the database zstd-compressed as a
  whole (compression mode FILE, `*.db3.zstd`), metadata version 9.
- `sqlite3_message_zstd/` and `mcap_file_zstd/`: 300 frames of a made-up BioTac on
  `/finger/biotac` (manigraph_msgs/msg/BioTac, registered from its message definition
  below) and a two-joint `/gripper/joints` (sensor_msgs/msg/JointState); the first in
  sqlite3 storage with each message zstd-compressed (compression mode MESSAGE), the second
  in MCAP storage with the file zstd-compressed (FILE). Their values follow `biotac_frame`
  and `joint_positions`, which the tests repeat.
- `tf/`: a transform tree as a robot publishes it, sqlite3 storage: on `/tf`, `base` →
  `link1` every 20 ms from 1 s to 3 s (turning about z at 0.5 rad/s and rising 5 cm/s from
  0.2 m) and `link1` → `link2` every 10 ms from 1.005 s to 2.995 s (sliding along x at
  0.1 m/s from 0.3 m), bundled into one TFMessage per 10 ms; on `/tf_static` once, `link2`
  → `tool` (0.1 m along z, turned 90° about x) and `base` → `camera` (at 1 0 0.5, turned
  180° about z); and a `/wrench` at the `link2` stamps (`wrench_at`). The tests repeat
  these motions.
- `biotac_hand/`: 200 frames of a hand with two BioTacs, at board positions 1 and 3, on
  `/biotac_pub` (biotac_sensors/msg/BioTacHand, the message of the SynTouch BioTac ROS
  driver's `biotac_sensors` package, ported to ROS 2: its `time` fields
  builtin_interfaces/Time), MCAP storage, uncompressed. Values `biotac_frame(i + 500 ·
  (position − 1))`; each frame stamped at its end, 10 ms after the one before from 2.01 s,
  with the driver's frame times and channel offsets (`hand_frame`).
- `topics_sqlite3/` and `topics_mcap/`: messages of types the readers know only by the
  definitions the bags carry, 100 of each at 50 Hz from 5 s (`topic_messages`): `/imu`
  (sensor_msgs/msg/Imu, its header stamped 2 ms before the bag's time), `/ft`
  (robotiq_ft_sensor/msg/FtSensor, six float32 and no header: at the bag's time), `/odom`
  (nav_msgs/msg/Odometry) and `/mixed` (manigraph_test/msg/Mixed, a string of varying
  length before its numbers so that CDR pads them differently message by message, a
  nested array, an int64, a time and a negative duration); sqlite3 storage (its
  `message_definitions` table holding the definitions) and MCAP storage.
- `shared_topics/`: topics that several publishers share, as a robot's drivers do
  (`shared_topic_messages`): `/joint_states` from an arm's driver, a gripper's and an
  estimator of efforts without positions, and a `/wrench` whose driver restarts under
  another name; sqlite3 storage.
- `unstamped/`: a `/tool_pose` whose header stamps are unset (zero) beside a `/wrench`
  stamped 2 ms before the bag's times (`unstamped_messages`); sqlite3 storage.

Into `fixtures/rosbag1/`:
- `tf.bag`: the same messages as `tf/` in a ROS 1 bag (ROS 1 serialisation, frame names with
  ROS 1's leading `/`, uncompressed chunks).
- `topics.bag`: the messages of `topics_sqlite3/` in a ROS 1 bag.
- `biotac_hand.bag`: the messages of `biotac_hand/` in a ROS 1 bag, as the driver defines
  them (`time` fields; the definition's MD5 is the driver's, d96f900cbfb096d61de125081e11dcab).
- `shared_topics.bag`: the messages of `shared_topics/` in a ROS 1 bag, a connection per
  topic and publisher (five).
- `unstamped.bag`: the messages of `unstamped/` in a ROS 1 bag.

Header stamps and bag timestamps are the trials' times (to the nanosecond).
"""
import math
import pathlib
import shutil
import sys

import numpy as np
from rosbags.rosbag1 import Writer as Ros1Writer
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

TRIALS = {"sqlite3": "failure/E-06", "sqlite3_file_zstd": "success/S-02"}

BIOTAC = """\
std_msgs/Header header
uint16[19] electrodes
uint16 pdc
uint16 tac
uint16 tdc
uint16[22] pac
"""


def table(path):
    return [[float(v) for v in line.split()] for line in path.read_text().splitlines()
            if line.strip()]


def quaternion(roll, pitch, yaw):
    """w x y z of Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)


def biotac_frame(i):
    """Electrodes, pdc, tac, tdc and the 22 pac samples of frame i."""
    electrodes = [3000 + 17 * j + (i * (j + 1)) % 23 for j in range(19)]
    pac = [2048 + ((i * 22 + k) * 37) % 101 - 50 for k in range(22)]
    return electrodes, 1800 + 3 * i, 2100 + i % 11, 2500 - i, pac


def joint_positions(i):
    return [0.01 * i, -0.5 + 0.002 * i]


TF_MESSAGE = "geometry_msgs/TransformStamped[] transforms\n"

# The biotac_sensors messages, field for field as the SynTouch driver's package defines them.
BIOTAC_DATA = """\
string bt_serial
uint16 bt_position
uint16 tdc_data
uint16 tac_data
uint16 pdc_data
uint16[22] pac_data
uint16[19] electrode_data
"""
BIOTAC_TIME = """\
time frame_start_time
time frame_end_time
uint32 tdc_ns_offset
uint32 tac_ns_offset
uint32 pdc_ns_offset
uint32[22] pac_ns_offset
uint32[19] electrode_ns_offset
"""
BIOTAC_HAND = """\
Header header
string hand_id
BioTacData[] bt_data
BioTacTime bt_time
"""
FT_SENSOR = """\
float32 Fx
float32 Fy
float32 Fz
float32 Mx
float32 My
float32 Mz
"""
MIXED = """\
Header header
string label
uint8 flag
float64[2] xy
Item[2] items
bool ok
int64 count
time t
duration d
"""
ITEM = """\
int16 id
float32 v
"""


def register_topic_types(store, ros1):
    """Registers the two message types of the `topics` bags that no distribution has."""
    time = (lambda text: text) if ros1 else (
        lambda text: text.replace("time t", "builtin_interfaces/Time t")
                         .replace("duration d", "builtin_interfaces/Duration d"))
    types = {}
    for name, text in [("robotiq_ft_sensor/msg/FtSensor", FT_SENSOR),
                       ("manigraph_test/msg/Item", ITEM),
                       ("manigraph_test/msg/Mixed", time(MIXED))]:
        types.update(get_types_from_msg(text, name))
    store.register(types)


def topic_messages(store):
    """The `topics` bags' messages in order: (topic, type, bag time in ns, message)."""
    types = store.types
    vector, quat = types["geometry_msgs/msg/Vector3"], types["geometry_msgs/msg/Quaternion"]
    duration = types["builtin_interfaces/msg/Duration"]
    out = []
    for k in range(100):
        ns = 5_000_000_000 + k * 20_000_000
        a = 0.01 * k
        out.append(("/imu", "sensor_msgs/msg/Imu", ns, types["sensor_msgs/msg/Imu"](
            header=header(types, ns - 2_000_000, "imu"),
            orientation=quat(x=0.0, y=0.0, z=math.sin(a / 2), w=math.cos(a / 2)),
            orientation_covariance=np.array([0.01 * i for i in range(9)], np.float64),
            angular_velocity=vector(x=0.1 * k, y=-0.2, z=0.3),
            angular_velocity_covariance=np.zeros(9, np.float64),
            linear_acceleration=vector(x=0.0, y=0.0, z=9.81 + 0.001 * k),
            linear_acceleration_covariance=np.full(9, -1.0, np.float64))))
        out.append(("/ft", "robotiq_ft_sensor/msg/FtSensor", ns,
                    types["robotiq_ft_sensor/msg/FtSensor"](
                        Fx=0.5 * k, Fy=-1.0, Fz=2.0 + 0.1 * k, Mx=0.01 * k, My=0.0, Mz=-0.02)))
        pose = types["geometry_msgs/msg/Pose"](
            position=types["geometry_msgs/msg/Point"](x=0.1 * k, y=0.0, z=0.5),
            orientation=quat(x=0.0, y=0.0, z=math.sin(a), w=math.cos(a)))
        twist = types["geometry_msgs/msg/Twist"](linear=vector(x=5.0, y=0.0, z=0.0),
                                                  angular=vector(x=0.0, y=0.0, z=1.0))
        out.append(("/odom", "nav_msgs/msg/Odometry", ns, types["nav_msgs/msg/Odometry"](
            header=header(types, ns, "odom"), child_frame_id="base",
            pose=types["geometry_msgs/msg/PoseWithCovariance"](
                pose=pose, covariance=np.zeros(36, np.float64)),
            twist=types["geometry_msgs/msg/TwistWithCovariance"](
                twist=twist, covariance=np.zeros(36, np.float64)))))
        item = types["manigraph_test/msg/Item"]
        out.append(("/mixed", "manigraph_test/msg/Mixed", ns, types["manigraph_test/msg/Mixed"](
            header=header(types, ns, "m"), label="a" * (k % 5), flag=k % 256,
            xy=np.array([float(k), -k / 2], np.float64),
            items=[item(id=-k, v=k + 0.5), item(id=k, v=-0.25)], ok=k % 2 == 1,
            count=10**12 + k, t=stamp(types, 1_000_000_000 * k + 500_000_000),
            d=duration(sec=-1, nanosec=250_000_000))))
    return out


HAND_POSITIONS = {1: "BT-11-24.1.0-A-15-E-0001", 3: "BT-11-24.1.0-A-15-E-0007"}


def register_biotac_sensors(store, ros1):
    """Registers the three biotac_sensors messages; in ROS 2 a `time` is a
    builtin_interfaces/Time."""
    time = BIOTAC_TIME if ros1 else BIOTAC_TIME.replace("time ", "builtin_interfaces/Time ")
    types = {}
    for name, text in [("BioTacData", BIOTAC_DATA), ("BioTacTime", time),
                       ("BioTacHand", BIOTAC_HAND)]:
        types.update(get_types_from_msg(text, f"biotac_sensors/msg/{name}"))
    store.register(types)


def hand_frame(store, i):
    """Frame i of the hand (bag time in ns, message): the driver's 44 slots a frame, E1, PAC,
    E2, PAC, ..., E19, PAC, PDC, PAC, TAC, PAC, TDC, PAC, each slot's offset from the frame's
    start; the frame stamped at its end."""
    types = store.types
    end = 2_010_000_000 + i * 10_000_000
    slot = 10_000_000 // 44
    data = []
    for position, serial in HAND_POSITIONS.items():
        electrodes, pdc, tac, tdc, pac = biotac_frame(i + 500 * (position - 1))
        data.append(types["biotac_sensors/msg/BioTacData"](
            bt_serial=serial, bt_position=position, tdc_data=tdc, tac_data=tac,
            pdc_data=pdc, pac_data=np.array(pac, np.uint16),
            electrode_data=np.array(electrodes, np.uint16)))
    bt_time = types["biotac_sensors/msg/BioTacTime"](
        frame_start_time=stamp(types, end - 10_000_000), frame_end_time=stamp(types, end),
        tdc_ns_offset=42 * slot, tac_ns_offset=40 * slot, pdc_ns_offset=38 * slot,
        pac_ns_offset=np.array([(2 * k + 1) * slot for k in range(22)], np.uint32),
        electrode_ns_offset=np.array([2 * j * slot for j in range(19)], np.uint32))
    return end, types["biotac_sensors/msg/BioTacHand"](
        header=header(types, end, ""), hand_id="left_hand", bt_data=data, bt_time=bt_time)


def hand_messages(store):
    """The `biotac_hand` bags' messages in order: (topic, type, bag time in ns, message)."""
    return [("/biotac_pub", "biotac_sensors/msg/BioTacHand", *hand_frame(store, i))
            for i in range(200)]


def stamp(types, ns):
    return types["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000,
                                                nanosec=ns % 1_000_000_000)


def header(types, ns, frame):
    """A header; ROS 1's has a sequence number too."""
    fields = types["std_msgs/msg/Header"].__dataclass_fields__
    extra = {"seq": 0} if "seq" in fields else {}
    return types["std_msgs/msg/Header"](stamp=stamp(types, ns), frame_id=frame, **extra)


def open_writer(out, version, storage, compression):
    """A rosbag2 writer of `version` in `storage`, zstd-compressed by `compression` if any."""
    writer = Writer(out, version=version, storage_plugin=storage)
    if compression is not None:
        writer.set_compression(compression, CompressionFormat.ZSTD)
    return writer


def write_trial(store, trial, out, version, compression):
    types = store.types
    pose_rows = table(trial / "R_CartPos.dat")
    wrench_rows = table(trial / "R_Torques.dat")
    assert [r[0] for r in pose_rows] == [r[0] for r in wrench_rows], trial
    writer = open_writer(out, version, StoragePlugin.SQLITE3, compression)
    with writer:
        pose_topic = writer.add_connection("/pose", "geometry_msgs/msg/PoseStamped",
                                           typestore=store)
        wrench_topic = writer.add_connection("/wrench", "geometry_msgs/msg/WrenchStamped",
                                             typestore=store)
        for p, w in zip(pose_rows, wrench_rows):
            ns = round(p[0] * 1e9)
            qw, qx, qy, qz = quaternion(p[4], p[5], p[6])
            pose = types["geometry_msgs/msg/PoseStamped"](
                header=header(types, ns, "base"),
                pose=types["geometry_msgs/msg/Pose"](
                    position=types["geometry_msgs/msg/Point"](x=p[1], y=p[2], z=p[3]),
                    orientation=types["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw)))
            vector = types["geometry_msgs/msg/Vector3"]
            wrench = types["geometry_msgs/msg/WrenchStamped"](
                header=header(types, ns, "wrist"),
                wrench=types["geometry_msgs/msg/Wrench"](force=vector(x=w[1], y=w[2], z=w[3]),
                                                         torque=vector(x=w[4], y=w[5], z=w[6])))
            writer.write(pose_topic, ns,
                         store.serialize_cdr(pose, "geometry_msgs/msg/PoseStamped"))
            writer.write(wrench_topic, ns,
                         store.serialize_cdr(wrench, "geometry_msgs/msg/WrenchStamped"))


def transform(types, ns, parent, child, translation, rotation):
    vector, quat = types["geometry_msgs/msg/Vector3"], types["geometry_msgs/msg/Quaternion"]
    return types["geometry_msgs/msg/TransformStamped"](
        header=header(types, ns, parent), child_frame_id=child,
        transform=types["geometry_msgs/msg/Transform"](
            translation=vector(x=translation[0], y=translation[1], z=translation[2]),
            rotation=quat(x=rotation[0], y=rotation[1], z=rotation[2], w=rotation[3])))


def wrench_at(t):
    return [math.sin(t), 0.5 * t, -2.0, 0.0, 0.01 * t, 0.0]


def tf_messages(store, ros1):
    """The `tf/` bag's messages in order: (topic, type, bag time in ns, message)."""
    types = store.types
    tf_type, wrench_type = "tf2_msgs/msg/TFMessage", "geometry_msgs/msg/WrenchStamped"
    frame = (lambda name: "/" + name) if ros1 else (lambda name: name)
    h = math.sqrt(0.5)
    messages = [("/tf_static", tf_type, 1_000_000_000, types[tf_type](transforms=[
        transform(types, 1_000_000_000, frame("link2"), "tool", (0, 0, 0.1), (h, 0, 0, h)),
        transform(types, 1_000_000_000, frame("base"), "camera", (1, 0, 0.5), (0, 0, 1, 0))]))]
    vector = types["geometry_msgs/msg/Vector3"]
    for k in range(200):
        ns = 1_005_000_000 + k * 10_000_000
        t = ns * 1e-9
        bundle = [transform(types, ns, frame("link1"), "link2", (0.3 + 0.1 * (t - 1), 0, 0),
                            (0, 0, 0, 1))]
        if k % 2 == 0:
            for base_ns in ([ns - 5_000_000] + ([ns + 15_000_000] if k == 198 else [])):
                tau = base_ns * 1e-9 - 1
                angle = 0.5 * tau
                bundle.insert(0, transform(types, base_ns, frame("base"), "link1",
                                           (0, 0, 0.2 + 0.05 * tau),
                                           (0, 0, math.sin(angle / 2), math.cos(angle / 2))))
        messages.append(("/tf", tf_type, ns, types[tf_type](transforms=bundle)))
        w = wrench_at(t)
        messages.append(("/wrench", wrench_type, ns, types[wrench_type](
            header=header(types, ns, "tool"),
            wrench=types["geometry_msgs/msg/Wrench"](force=vector(x=w[0], y=w[1], z=w[2]),
                                                     torque=vector(x=w[3], y=w[4], z=w[5])))))
    return messages


ARM = [f"arm_joint_{j}" for j in range(1, 7)]
GRIPPER = ["finger_left", "finger_right"]


def arm_positions(k):
    return [0.1 * j + 0.001 * k for j in range(1, 7)]


def gripper_positions(k):
    return [0.02 + 0.0001 * k, -0.02 - 0.0001 * k]


def shared_topic_messages(store):
    """The `shared_topics` bags' messages in order: (topic, type, bag time in ns, message,
    publisher). On `/joint_states` three publishers, as a robot's drivers share the topic:
    the arm's six joints every 10 ms from 10 s (each 25th message, k = 7, 32, ..., naming them
    in reverse order, as after a driver's restart), the gripper's two every 20 ms from
    10.003 s, and an estimator's efforts of the arm's joints, without positions, every 10 ms
    from 10.005 s. On `/wrench` every 20 ms from 10.001 s (`wrench_at`), published by
    `/ft_driver` and, from the 51st message on, by `/ft_driver_restarted`."""
    types = store.types
    state = types["sensor_msgs/msg/JointState"]
    empty = np.array([], np.float64)
    out = []
    for k in range(200):
        ns = 10_000_000_000 + k * 10_000_000
        names, positions = ARM, arm_positions(k)
        if k % 25 == 7:
            names, positions = names[::-1], positions[::-1]
        out.append(("/joint_states", "sensor_msgs/msg/JointState", ns, state(
            header=header(types, ns, ""), name=names,
            position=np.array(positions, np.float64), velocity=empty, effort=empty),
            "/arm_driver"))
        if k % 2 == 0:
            g = k // 2
            out.append(("/joint_states", "sensor_msgs/msg/JointState", ns + 3_000_000, state(
                header=header(types, ns + 3_000_000, ""), name=GRIPPER,
                position=np.array(gripper_positions(g), np.float64), velocity=empty,
                effort=empty), "/gripper_driver"))
            w = wrench_at((ns + 1_000_000) * 1e-9)
            vector = types["geometry_msgs/msg/Vector3"]
            out.append(("/wrench", "geometry_msgs/msg/WrenchStamped", ns + 1_000_000,
                        types["geometry_msgs/msg/WrenchStamped"](
                            header=header(types, ns + 1_000_000, "tool"),
                            wrench=types["geometry_msgs/msg/Wrench"](
                                force=vector(x=w[0], y=w[1], z=w[2]),
                                torque=vector(x=w[3], y=w[4], z=w[5]))),
                        "/ft_driver" if g < 50 else "/ft_driver_restarted"))
        out.append(("/joint_states", "sensor_msgs/msg/JointState", ns + 5_000_000, state(
            header=header(types, ns + 5_000_000, ""), name=ARM, position=empty,
            velocity=empty, effort=np.array([-1.0 * j for j in range(6)], np.float64)),
            "/effort_estimator"))
    return out


def unstamped_messages(store):
    """The `unstamped` bags' messages in order: (topic, type, bag time in ns, message).
    `/tool_pose` every 20 ms from 3 s with its header stamps unset (zero), as a relay that
    does not fill them publishes; `/wrench` at the same bag times, stamped 2 ms before them
    (`wrench_at` of the stamp)."""
    types = store.types
    vector, quat = types["geometry_msgs/msg/Vector3"], types["geometry_msgs/msg/Quaternion"]
    out = []
    for k in range(100):
        ns = 3_000_000_000 + k * 20_000_000
        a = 0.02 * k
        out.append(("/tool_pose", "geometry_msgs/msg/PoseStamped", ns,
                    types["geometry_msgs/msg/PoseStamped"](
                        header=header(types, 0, "base"),
                        pose=types["geometry_msgs/msg/Pose"](
                            position=types["geometry_msgs/msg/Point"](x=0.4, y=0.01 * k, z=0.3),
                            orientation=quat(x=0.0, y=0.0, z=math.sin(a / 2),
                                             w=math.cos(a / 2))))))
        w = wrench_at((ns - 2_000_000) * 1e-9)
        out.append(("/wrench", "geometry_msgs/msg/WrenchStamped", ns,
                    types["geometry_msgs/msg/WrenchStamped"](
                        header=header(types, ns - 2_000_000, "tool"),
                        wrench=types["geometry_msgs/msg/Wrench"](
                            force=vector(x=w[0], y=w[1], z=w[2]),
                            torque=vector(x=w[3], y=w[4], z=w[5])))))
    return out


def write_shared_topics(writer, store, messages, serialize, ros1):
    """Writes (topic, type, bag time in ns, message, publisher) in order: in a ROS 1 bag a
    connection per topic and publisher, as `rosbag record` makes them; in a ROS 2 bag one
    per topic."""
    with writer:
        connections = {}
        for topic, msgtype, ns, message, publisher in messages:
            key = (topic, publisher) if ros1 else topic
            if key not in connections:
                extra = {"callerid": publisher} if ros1 else {}
                connections[key] = writer.add_connection(topic, msgtype, typestore=store,
                                                         **extra)
            writer.write(connections[key], ns, serialize(message, msgtype))


def write_messages(writer, store, messages, serialize):
    """Writes (topic, type, bag time in ns, message) in order, a connection per topic."""
    with writer:
        topics = {}
        for topic, msgtype, ns, message in messages:
            if topic not in topics:
                topics[topic] = writer.add_connection(topic, msgtype, typestore=store)
            writer.write(topics[topic], ns, serialize(message, msgtype))


def write_tf(store, out):
    write_messages(open_writer(out, 9, StoragePlugin.SQLITE3, None), store,
                   tf_messages(store, ros1=False), store.serialize_cdr)


def write_tf_ros1(store, out):
    write_messages(Ros1Writer(out), store, tf_messages(store, ros1=True), store.serialize_ros1)


def write_biotac(store, out, storage, compression):
    types = store.types
    writer = open_writer(out, 9, storage, compression)
    with writer:
        finger = writer.add_connection("/finger/biotac", "manigraph_msgs/msg/BioTac",
                                       typestore=store)
        joints = writer.add_connection("/gripper/joints", "sensor_msgs/msg/JointState",
                                       typestore=store)
        for i in range(300):
            ns = 1_000_000_000 + i * 10_000_000
            electrodes, pdc, tac, tdc, pac = biotac_frame(i)
            frame = types["manigraph_msgs/msg/BioTac"](
                header=header(types, ns, "finger"),
                electrodes=np.array(electrodes, np.uint16), pdc=pdc, tac=tac, tdc=tdc,
                pac=np.array(pac, np.uint16))
            writer.write(finger, ns, store.serialize_cdr(frame, "manigraph_msgs/msg/BioTac"))
            state = types["sensor_msgs/msg/JointState"](
                header=header(types, ns, ""), name=["finger_a", "finger_b"],
                position=np.array(joint_positions(i), np.float64),
                velocity=np.array([], np.float64), effort=np.array([], np.float64))
            writer.write(joints, ns, store.serialize_cdr(state, "sensor_msgs/msg/JointState"))


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    hiro, fixtures = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    out = fixtures / "rosbag2"
    out.mkdir(parents=True, exist_ok=True)
    store = get_typestore(Stores.ROS2_HUMBLE)
    store.register(get_types_from_msg(BIOTAC, "manigraph_msgs/msg/BioTac"))
    for name, compression, version in [("sqlite3", None, 8),
                                       ("sqlite3_file_zstd", CompressionMode.FILE, 9)]:
        shutil.rmtree(out / name, ignore_errors=True)
        write_trial(store, hiro / TRIALS[name], out / name, version, compression)
    for name, storage, compression in [
            ("sqlite3_message_zstd", StoragePlugin.SQLITE3, CompressionMode.MESSAGE),
            ("mcap_file_zstd", StoragePlugin.MCAP, CompressionMode.FILE)]:
        shutil.rmtree(out / name, ignore_errors=True)
        write_biotac(store, out / name, storage, compression)
    shutil.rmtree(out / "tf", ignore_errors=True)
    write_tf(store, out / "tf")
    ros1 = get_typestore(Stores.ROS1_NOETIC)
    ros1.register(get_types_from_msg(TF_MESSAGE, "tf2_msgs/msg/TFMessage"))
    (fixtures / "rosbag1").mkdir(exist_ok=True)
    (fixtures / "rosbag1/tf.bag").unlink(missing_ok=True)
    write_tf_ros1(ros1, fixtures / "rosbag1/tf.bag")
    register_biotac_sensors(store, ros1=False)
    shutil.rmtree(out / "biotac_hand", ignore_errors=True)
    write_messages(open_writer(out / "biotac_hand", 9, StoragePlugin.MCAP, None), store,
                   hand_messages(store), store.serialize_cdr)
    register_topic_types(store, ros1=False)
    for name, storage in [("topics_sqlite3", StoragePlugin.SQLITE3),
                          ("topics_mcap", StoragePlugin.MCAP)]:
        shutil.rmtree(out / name, ignore_errors=True)
        write_messages(open_writer(out / name, 9, storage, None), store, topic_messages(store),
                       store.serialize_cdr)
    register_topic_types(ros1, ros1=True)
    (fixtures / "rosbag1/topics.bag").unlink(missing_ok=True)
    write_messages(Ros1Writer(fixtures / "rosbag1/topics.bag"), ros1, topic_messages(ros1),
                   ros1.serialize_ros1)
    register_biotac_sensors(ros1, ros1=True)
    (fixtures / "rosbag1/biotac_hand.bag").unlink(missing_ok=True)
    write_messages(Ros1Writer(fixtures / "rosbag1/biotac_hand.bag"), ros1,
                   hand_messages(ros1), ros1.serialize_ros1)
    shutil.rmtree(out / "shared_topics", ignore_errors=True)
    write_shared_topics(open_writer(out / "shared_topics", 9, StoragePlugin.SQLITE3, None),
                        store, shared_topic_messages(store), store.serialize_cdr, ros1=False)
    (fixtures / "rosbag1/shared_topics.bag").unlink(missing_ok=True)
    write_shared_topics(Ros1Writer(fixtures / "rosbag1/shared_topics.bag"), ros1,
                        shared_topic_messages(ros1), ros1.serialize_ros1, ros1=True)
    shutil.rmtree(out / "unstamped", ignore_errors=True)
    write_messages(open_writer(out / "unstamped", 9, StoragePlugin.SQLITE3, None), store,
                   unstamped_messages(store), store.serialize_cdr)
    (fixtures / "rosbag1/unstamped.bag").unlink(missing_ok=True)
    write_messages(Ros1Writer(fixtures / "rosbag1/unstamped.bag"), ros1,
                   unstamped_messages(ros1), ros1.serialize_ros1)
    print(f"ten ROS 2 bags into {out}, five ROS 1 bags into {fixtures / 'rosbag1'}")


if __name__ == "__main__":
    main()
