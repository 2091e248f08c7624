"""ROS 2 bags both ways: `braco record` writes rosbag2 MCAP that two independent readers
(`rosbags` and Foxglove's `mcap-ros2-support`) decode to the values braco published, and
`braco replay` plays bags written by `rosbags`' own writer (MCAP and sqlite3) onto Zenoh."""

import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer as McapWriter
from mcap_ros2.reader import read_ros2_messages
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from _common import BRACO, EXAMPLES, Process, client_config, free_port, wait_for_subscriber  # noqa: E402
import braco_msgs  # noqa: E402
import zenoh  # noqa: E402

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def rosbags_messages(bag):
    """Every message of a bag as `rosbags` decodes it, by topic: [(msgtype, log time, msg)]."""
    out = {}
    with AnyReader([pathlib.Path(bag)], default_typestore=TYPESTORE) as reader:
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((conn.msgtype, t, reader.deserialize(raw, conn.msgtype)))
    return out


def stamp(header_stamp):
    return header_stamp.sec + header_stamp.nanosec * 1e-9


def listening_session():
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    conf = zenoh.Config()
    conf.insert_json5("listen/endpoints", json.dumps([endpoint]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    return endpoint, zenoh.open(conf)


class Collector:
    """A Zenoh subscriber that keeps every sample on `key`, decoded, with a condition to wait on."""

    def __init__(self, session, key):
        self.samples, self.arrived, self.cond = [], [], threading.Condition()
        self.sub = session.declare_subscriber(key, self._on)

    def _on(self, sample):
        msg = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding), None)
        with self.cond:
            self.samples.append((str(sample.key_expr), str(sample.encoding), msg))
            self.arrived.append(time.monotonic())
            self.cond.notify_all()

    def wait(self, pred, what, timeout=60):
        with self.cond:
            assert self.cond.wait_for(lambda: pred(self.samples), timeout), f"{what} did not come within {timeout} s; got {len(self.samples)} samples"

    def on(self, key):
        with self.cond:
            return [m for k, _, m in self.samples if k == key]

    def arrived_between(self, key, start, end):
        """The messages on `key` that arrived between two `time.monotonic()` instants."""
        with self.cond:
            return [m for (k, _, m), t in zip(self.samples, self.arrived) if k == key and start <= t <= end]


@pytest.fixture(scope="module")
def session(demo):
    with zenoh.open(client_config(demo[0])) as s:
        yield s


def test_a_recording_of_the_arm_opens_in_rosbags_and_in_foxglove_s_decoder_with_the_values_published(demo, session, tmp_path):
    endpoint = demo[0]
    flags = ["--connect", endpoint, "--no-multicast"]
    seen = Collector(session, "arm_model/joint_states")
    bag = tmp_path / "run1"
    with Process([BRACO, "record", "arm_model", "-o", bag, *flags], name="braco record") as rec:
        rec.wait_for("recording arm_model/**")
        # Its first progress line: five seconds of the arm recorded, so the launch, which the
        # script goes through as a client, knows the recorder's subscription. (Sent at once, a
        # CI run's goal reached the kinematics node but not the recorder.)
        rec.wait_for("messages on", timeout=30)
        # A student's script (plain JSON goal), and braco's own result, in the same bag.
        r = subprocess.run([sys.executable, EXAMPLES / "move_joints.py", "0.3", "0.2", "0.1", *flags, "--mode", "client"],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stdout + r.stderr
        assert rec.stop() == 0, rec.output
    assert "recorded" in rec.output and "metadata.yaml" not in rec.output, rec.output
    assert (bag / "metadata.yaml").exists() and (bag / "run1_0.mcap").exists()

    published = {round(m["stamp"], 9): m for m in seen.on("arm_model/joint_states")}
    by_topic = rosbags_messages(bag)
    states = by_topic["/arm_model/joint_states"]
    assert len(states) > 100, len(states)
    assert all(t == "sensor_msgs/msg/JointState" for t, _, _ in states)
    matched = 0
    for _, _, m in states:
        s = round(stamp(m.header.stamp), 9)
        assert s in published, f"the bag has a joint state at {s} s that was never published"
        want = published[s]
        assert list(m.name) == want["name"]
        assert [float(x) for x in m.position] == want["position"]
        assert [float(x) for x in m.velocity] == want["velocity"]
        matched += 1
    assert matched == len(states)
    for topic, msgtype in [("/arm_model/clock", "rosgraph_msgs/msg/Clock"), ("/arm_model/tf", "tf2_msgs/msg/TFMessage"),
                           ("/arm_model/ee_pose", "geometry_msgs/msg/PoseStamped"),
                           ("/arm_model/joint1_position_controller/state", "control_msgs/msg/JointControllerState"),
                           ("/arm_model/joint1_position_controller/command", "std_msgs/msg/Float64")]:
        assert topic in by_topic, f"{topic} missing; the bag has {sorted(by_topic)}"
        assert by_topic[topic][0][0] == msgtype
    assert by_topic["/arm_model/joint1_position_controller/command"][-1][2].data == pytest.approx(0.3)
    tf = by_topic["/arm_model/tf"][-1][2]
    assert all(t.header.frame_id == "world" for t in tf.transforms) and len(tf.transforms) >= 4

    # Foxglove's decoder, on the same file, finds the same joint states.
    fox = [m for m in read_ros2_messages(str(bag / "run1_0.mcap"), topics=["/arm_model/joint_states"])]
    assert len(fox) == len(states)
    for f, (_, _, r) in zip(fox, states):
        assert f.schema.name == "sensor_msgs/msg/JointState"
        assert list(f.ros_msg.position) == [float(x) for x in r.position]
        assert (f.ros_msg.header.stamp.sec, f.ros_msg.header.stamp.nanosec) == (r.header.stamp.sec, r.header.stamp.nanosec)

    # The goal the script sent as plain JSON, and braco's result, are braco's own types, which
    # both readers decode from the definitions in the bag.
    (goal_type, _, goal), = by_topic["/arm_model/fk/goal"]
    assert goal_type == "braco_msgs/msg/JointGoal" and list(goal.position) == [0.3, 0.2, 0.1]
    result_type, _, result = by_topic["/arm_model/fk/result"][-1]
    assert result_type == "braco_msgs/msg/MotionResult" and result.status == "succeeded" and result.position_error < 1e-3
    (fox_result,) = [m for m in read_ros2_messages(str(bag / "run1_0.mcap"), topics=["/arm_model/fk/result"])][-1:]
    assert fox_result.ros_msg.status == "succeeded" and list(fox_result.ros_msg.measured) == list(result.measured)


def test_every_braco_type_comes_back_from_the_bag_as_it_was_published(tmp_path):
    endpoint, session = listening_session()
    ns = "bagtypes"
    sent = {
        "joint_states": ("JointState", {"stamp": 1.5, "name": ["a", "b"], "position": [0.25, -1.0], "velocity": [0.0, 0.5], "effort": [1.0, 2.0]}),
        "j_controller/command": ("Float64", {"data": 0.75}),
        "estop": ("Bool", {"data": True}),
        "clock": ("Clock", {"clock": 2.000000001, "step": 2000}),
        "ee_pose": ("PoseStamped", {"stamp": 3.25, "frame_id": "base", "child_frame_id": "tool",
                                    "pose": {"position": {"x": 1.0, "y": 2.0, "z": 3.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.6, "w": 0.8}}}),
        "rosout": ("Log", {"stamp": 4.0, "level": "warn", "node": "sim", "key": "bagtypes/x", "msg": "a warning"}),
        "arm_controller/command": ("JointTrajectory", {"stamp": 0.0, "joint_names": ["a", "b"], "points": [
            {"positions": [0.1, 0.2], "velocities": [], "accelerations": [], "effort": [], "time_from_start": 1.5}]}),
        "j_controller/state": ("JointControllerState", {"stamp": 5.0, "joint": "a", "set_point": 1.0, "process_value": 0.9,
                                                        "process_value_dot": 0.1, "error": 0.1, "time_step": 0.001, "command": 3.0,
                                                        "p": 100.0, "i": 1.0, "d": 10.0, "i_clamp": 5.0, "antiwindup": True}),
        "fk/result": ("MotionResult", None),
    }
    bag = tmp_path / "types"
    try:
        with Process([BRACO, "record", ns, "-o", bag, "--connect", endpoint, "--no-multicast"], name="braco record") as rec:
            rec.wait_for(f"recording {ns}/**")
            for leaf, (type_name, msg) in sent.items():
                pub = session.declare_publisher(f"{ns}/{leaf}")
                wait_for_subscriber(pub, "braco record")
                if msg is None:
                    pub.put(json.dumps({"stamp": 1.0, "id": "g", "status": "rejected", "message": "no", "name": [], "commanded": [], "measured": [],
                                        "predicted": {"position": {"x": 0, "y": 0, "z": 0}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}},
                                        "reached": {"position": {"x": 0, "y": 0, "z": 0}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}},
                                        "position_error": 0.0, "time_to_settle": 0.0, "solutions": []}), encoding="application/json")
                else:
                    payload, encoding = braco_msgs.encode(type_name, msg)
                    pub.put(payload, encoding=encoding)
            mine = session.declare_publisher(f"{ns}/my/own")
            wait_for_subscriber(mine, "braco record")
            mine.put(b"\xff\x00 not json")
            rec.wait_for("10 messages on 10 topics", timeout=30)  # its progress line, every 5 s
            rec.stop()
    finally:
        session.close()
    assert f"{ns}/my/own: kept untyped" in rec.output, rec.output

    got = {topic[len(ns) + 2:]: msgs[0] for topic, msgs in rosbags_messages(bag).items()}
    t, _, js = got["joint_states"]
    assert t == "sensor_msgs/msg/JointState" and stamp(js.header.stamp) == 1.5 and list(js.position) == [0.25, -1.0] and list(js.effort) == [1.0, 2.0]
    assert got["j_controller/command"][2].data == 0.75
    assert got["estop"][2].data is True
    assert (got["clock"][2].clock.sec, got["clock"][2].clock.nanosec) == (2, 1)
    pose = got["ee_pose"][2]
    assert pose.header.frame_id == "base" and pose.pose.position.z == 3.0 and pose.pose.orientation.w == 0.8
    log = got["rosout"][2]
    assert (log.level, log.name, log.msg, log.file) == (30, "sim", "a warning", "bagtypes/x")
    traj = got["arm_controller/command"][2]
    assert list(traj.joint_names) == ["a", "b"] and list(traj.points[0].positions) == [0.1, 0.2]
    assert (traj.points[0].time_from_start.sec, traj.points[0].time_from_start.nanosec) == (1, 500000000)
    state = got["j_controller/state"]
    assert state[0] == "control_msgs/msg/JointControllerState" and state[2].command == 3.0 and state[2].antiwindup is True

    result = got["fk/result"]
    assert result[0] == "braco_msgs/msg/MotionResult" and (result[2].id, result[2].status, result[2].message) == ("g", "rejected", "no")
    # The untyped payload is kept, byte for byte, with its encoding.
    t, _, mine = got["my/own"]
    assert t == "braco_msgs/msg/Untyped" and bytes(mine.data) == b"\xff\x00 not json" and mine.encoding == "zenoh/bytes"


def write_ros_bag(path, plugin, with_bad=True):
    """A bag as a ROS 2 system would write it, with rosbags' writer and serializer: joint
    states, a Float64 command, a trajectory, a TF chain, the clock, an unmapped type and
    (with_bad) a payload that is not CDR."""
    ts = TYPESTORE
    JointState = ts.types["sensor_msgs/msg/JointState"]
    Header = ts.types["std_msgs/msg/Header"]
    Time = ts.types["builtin_interfaces/msg/Time"]
    Duration = ts.types["builtin_interfaces/msg/Duration"]
    Float64 = ts.types["std_msgs/msg/Float64"]
    Traj = ts.types["trajectory_msgs/msg/JointTrajectory"]
    Point = ts.types["trajectory_msgs/msg/JointTrajectoryPoint"]
    TF = ts.types["tf2_msgs/msg/TFMessage"]
    TS = ts.types["geometry_msgs/msg/TransformStamped"]
    Transform = ts.types["geometry_msgs/msg/Transform"]
    V3 = ts.types["geometry_msgs/msg/Vector3"]
    Q = ts.types["geometry_msgs/msg/Quaternion"]
    Clock = ts.types["rosgraph_msgs/msg/Clock"]
    Imu = ts.types["sensor_msgs/msg/Imu"]
    import numpy as np
    t0 = 1_700_000_000_000_000_000
    with Writer(path, version=9, storage_plugin=plugin) as w:
        c_js = w.add_connection("/joint_states", JointState.__msgtype__, typestore=ts)
        c_cmd = w.add_connection("/joint1_position_controller/command", Float64.__msgtype__, typestore=ts)
        c_traj = w.add_connection("/arm_controller/joint_trajectory", Traj.__msgtype__, typestore=ts)
        c_tf = w.add_connection("/tf", TF.__msgtype__, typestore=ts)
        c_clock = w.add_connection("/clock", Clock.__msgtype__, typestore=ts)
        c_imu = w.add_connection("/imu", Imu.__msgtype__, typestore=ts)
        for i in range(20):
            t = t0 + i * 20_000_000
            h = Header(stamp=Time(sec=100 + i // 50, nanosec=(i % 50) * 20_000_000), frame_id="")
            js = JointState(header=h, name=["j1", "j2"], position=np.array([0.01 * i, -0.02 * i]), velocity=np.array([0.5, -1.0]), effort=np.array([], dtype=np.float64))
            w.write(c_js, t, ts.serialize_cdr(js, JointState.__msgtype__))
            w.write(c_clock, t, ts.serialize_cdr(Clock(clock=h.stamp), Clock.__msgtype__))
            w.write(c_imu, t, b"\x00\x01\x00\x00" + bytes(300))
        w.write(c_cmd, t0 + 1, ts.serialize_cdr(Float64(data=0.42), Float64.__msgtype__))
        if with_bad:
            w.write(c_cmd, t0 + 2, b"\x00\x01\x00\x00\x01")
        traj = Traj(header=Header(stamp=Time(sec=0, nanosec=0), frame_id=""), joint_names=["j1", "j2"],
                    points=[Point(positions=np.array([0.5, 0.6]), velocities=np.array([], dtype=np.float64), accelerations=np.array([], dtype=np.float64),
                                  effort=np.array([], dtype=np.float64), time_from_start=Duration(sec=2, nanosec=0))])
        w.write(c_traj, t0 + 3, ts.serialize_cdr(traj, Traj.__msgtype__))
        rot90 = Q(x=0.0, y=0.0, z=math.sin(math.pi / 4), w=math.cos(math.pi / 4))
        ident = Q(x=0.0, y=0.0, z=0.0, w=1.0)
        hb = Header(stamp=Time(sec=100, nanosec=0), frame_id="base_link")
        hu = Header(stamp=Time(sec=100, nanosec=0), frame_id="upper")
        tf = TF(transforms=[TS(header=hb, child_frame_id="upper", transform=Transform(translation=V3(x=1.0, y=0.0, z=0.0), rotation=rot90)),
                            TS(header=hu, child_frame_id="tool", transform=Transform(translation=V3(x=1.0, y=0.0, z=0.0), rotation=ident))])
        w.write(c_tf, t0 + 4, ts.serialize_cdr(tf, TF.__msgtype__))


def recompress(bag, compression):
    """Rewrites a bag's MCAP file with chunks compressed as `compression`, as `ros2 bag record`
    with a zstd or lz4 storage preset writes them (rosbags' writer leaves them plain)."""
    (storage,) = bag.glob("*.mcap")
    with open(storage, "rb") as f:
        records = list(make_reader(f).iter_messages())
    with open(storage, "wb") as f:
        w = McapWriter(f, compression=compression)
        w.start(profile="ros2", library="test")
        schemas, channels = {}, {}
        for schema, channel, message in records:
            if schema.id not in schemas:
                schemas[schema.id] = w.register_schema(schema.name, schema.encoding, schema.data)
            if channel.id not in channels:
                channels[channel.id] = w.register_channel(channel.topic, channel.message_encoding, schemas[schema.id], channel.metadata)
            w.add_message(channels[channel.id], message.log_time, message.data, message.publish_time, message.sequence)
        w.finish()


def test_info_lists_each_topic_its_type_its_count_and_the_key_it_would_go_to(tmp_path):
    bag = tmp_path / "real_arm"
    write_ros_bag(bag, StoragePlugin.SQLITE3)
    r = subprocess.run([BRACO, "replay", bag, "--info", "--namespace", "real", "--map", "/joint_states=fk/goal"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    lines = {line.split()[0]: line for line in r.stdout.splitlines() if line.startswith("  /")}
    assert "rosbag2 sqlite3, 6 topics, 64 messages" in r.stdout, r.stdout
    assert "sensor_msgs/msg/JointState" in lines["/joint_states"] and "-> real/fk/goal (as FK goals)" in lines["/joint_states"], r.stdout
    assert " 20 " in lines["/joint_states"] and "-> real/tf" in lines["/tf"], r.stdout
    assert "not mapped: skipped" in lines["/imu"], r.stdout


@pytest.mark.parametrize("storage", ["mcap", "mcap-zstd", "mcap-lz4", "sqlite3"])
def test_a_bag_written_by_rosbags_replays_as_braco_messages(tmp_path, storage):
    bag = tmp_path / "real_arm"
    write_ros_bag(bag, StoragePlugin.SQLITE3 if storage == "sqlite3" else StoragePlugin.MCAP)
    if storage in ("mcap-zstd", "mcap-lz4"):
        recompress(bag, CompressionType.ZSTD if storage == "mcap-zstd" else CompressionType.LZ4)
    endpoint, session = listening_session()
    try:
        seen = Collector(session, "real/**")
        r = subprocess.run([BRACO, "replay", bag, "--namespace", "real", "--rate", "5",
                            "--map", "/arm_controller/joint_trajectory=arm_controller/command", "--connect", endpoint, "--no-multicast"],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        seen.wait(lambda s: any(k == "real/tf" for k, _, _ in s), "the replayed tf")
    finally:
        session.close()
    err = r.stderr
    # The unmapped type and the bad payload are reported once each, and counted; the rest replays.
    assert err.count("/imu: skipped: braco does not map sensor_msgs/msg/Imu") == 1, err
    assert "/imu: 20 messages not replayed" in err, err
    assert "/joint1_position_controller/command: a message that does not decode" in err, err
    assert "/joint1_position_controller/command: 1 messages not replayed" in err, err

    states = seen.on("real/joint_states")
    assert len(states) == 20, f"{len(states)} of 20 joint states came back"
    for m in states:
        i = round(m["position"][0] / 0.01)
        assert m["name"] == ["j1", "j2"] and m["position"] == pytest.approx([0.01 * i, -0.02 * i], abs=1e-15)
        assert m["stamp"] == pytest.approx(100 + i * 0.02)
    assert seen.on("real/joint1_position_controller/command")[-1]["data"] == 0.42
    (traj,) = seen.on("real/arm_controller/command")
    assert traj["joint_names"] == ["j1", "j2"] and traj["points"][0]["positions"] == [0.5, 0.6] and traj["points"][0]["time_from_start"] == 2.0
    assert seen.on("real/clock")[-1]["clock"] == pytest.approx(100.38)
    (tf,) = seen.on("real/tf")
    poses = dict(zip(tf["name"], tf["pose"]))
    assert set(poses) == {"base_link", "upper", "tool"}
    # tool is 1 m along upper's x, which is turned 90° about z: (1, 1, 0) in base_link.
    assert (poses["tool"]["position"]["x"], poses["tool"]["position"]["y"]) == (pytest.approx(1.0), pytest.approx(1.0))


def test_a_real_arm_s_joint_states_drive_the_simulated_arm_as_fk_goals(demo, session, tmp_path):
    endpoint = demo[0]
    ts = TYPESTORE
    JointState = ts.types["sensor_msgs/msg/JointState"]
    Header = ts.types["std_msgs/msg/Header"]
    Time = ts.types["builtin_interfaces/msg/Time"]
    import numpy as np
    names = ["base_to_00", "00_to_01", "01_to_02"]
    target = [0.2, 0.3, -0.2]
    bag = tmp_path / "real"
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        c = w.add_connection("/robot/joint_states", JointState.__msgtype__, typestore=ts)
        for i in range(1, 6):
            q = [x * i / 5 for x in target]
            js = JointState(header=Header(stamp=Time(sec=i, nanosec=0), frame_id=""), name=names, position=np.array(q),
                            velocity=np.array([], dtype=np.float64), effort=np.array([], dtype=np.float64))
            w.write(c, i * 200_000_000, ts.serialize_cdr(js, JointState.__msgtype__))
    results = Collector(session, "arm_model/fk/result")
    r = subprocess.run([BRACO, "replay", bag, "--namespace", "arm_model", "--map", "/robot/joint_states=fk/goal",
                        "--connect", endpoint, "--no-multicast"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    results.wait(lambda s: any(m["id"] == "replay-5" for _, _, m in s), "the result of the last joint state's goal", timeout=120)
    (last,) = [m for m in results.on("arm_model/fk/result") if m["id"] == "replay-5"]
    assert last["status"] == "succeeded", last
    assert last["measured"] == pytest.approx(target, abs=2e-3)


def test_a_truncated_bag_replays_what_comes_before_the_cut_and_says_where(tmp_path):
    bag = tmp_path / "cut"
    write_ros_bag(bag, StoragePlugin.MCAP, with_bad=False)
    (storage,) = bag.glob("*.mcap")
    data = storage.read_bytes()
    storage.write_bytes(data[: len(data) * 2 // 3])
    endpoint, session = listening_session()
    try:
        r = subprocess.run([BRACO, "replay", bag, "--rate", "100", "--connect", endpoint, "--no-multicast"],
                           capture_output=True, text=True, timeout=120)
    finally:
        session.close()
    assert r.returncode != 0
    assert "damaged or truncated after" in r.stderr and "the messages before it were replayed" in r.stderr, r.stderr
    replayed = int(r.stderr.split("replayed ")[1].split()[0])
    assert replayed > 0, r.stderr


def test_an_mcap_of_another_profile_and_a_file_that_is_no_bag_are_refused_by_name(tmp_path):
    ros1 = tmp_path / "old.mcap"
    with open(ros1, "wb") as f:
        w = McapWriter(f, compression=CompressionType.NONE)
        w.start(profile="ros1", library="test")
        w.finish()
    text = tmp_path / "notes.db3"
    text.write_text("not a database")
    for path, expected in [(ros1, "an MCAP of profile `ros1`"), (text, "neither an MCAP nor an sqlite3 file")]:
        r = subprocess.run([BRACO, "replay", path, "--connect", f"tcp/127.0.0.1:{free_port()}", "--no-multicast"],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode != 0 and expected in r.stderr, r.stderr


def recover(bag):
    """`braco record --recover BAG`, in place: its report."""
    r = subprocess.run([BRACO, "record", "--recover", bag], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return r.stderr


def assert_the_bag_holds_what_arrived_up_to(bag, seen, started, ended):
    """Every joint state the subscriber beside the recorder received from the bag's first one
    until one second before `ended` is in `bag`, as `rosbags` and Foxglove's decoder read it,
    and every one in the bag was published."""
    states = rosbags_messages(bag)["/arm_model/joint_states"]
    stamps = [round(stamp(m.header.stamp), 9) for _, _, m in states]
    published = {round(m["stamp"], 9): m for m in seen.arrived_between("arm_model/joint_states", started, ended)}
    assert all(s in published for s in stamps), "the bag has joint states that were never published"
    assert stamps == sorted(stamps)
    wanted = [s for s, m in published.items() if s >= stamps[0]]
    before = {round(m["stamp"], 9) for m in seen.arrived_between("arm_model/joint_states", started, ended - 1.0)}
    missing = sorted(s for s in wanted if s in before and s not in set(stamps))
    assert not missing, f"{len(missing)} joint states that arrived over a second before the end are not in the bag: {missing[:5]}…"
    for s in stamps:
        assert [float(x) for x in next(m for _, _, m in states if round(stamp(m.header.stamp), 9) == s).position] == published[s]["position"]
    (storage,) = pathlib.Path(bag).glob("*.mcap")
    fox = list(read_ros2_messages(str(storage), topics=["/arm_model/joint_states"]))
    assert [round(f.ros_msg.header.stamp.sec + f.ros_msg.header.stamp.nanosec * 1e-9, 9) for f in fox] == stamps
    return len(stamps)


def test_a_recorder_killed_mid_run_leaves_a_bag_that_recover_mends_up_to_its_last_second(demo, session, tmp_path):
    flags = ["--connect", demo[0], "--no-multicast"]
    seen = Collector(session, "arm_model/joint_states")
    started = time.monotonic()
    bag = tmp_path / "run"
    with Process([BRACO, "record", "arm_model", "-o", bag, *flags], name="braco record") as rec:
        rec.wait_for("messages on", timeout=30)
        # Three more seconds of the arm, then the recorder dies as a laptop's battery does.
        n = len(seen.on("arm_model/joint_states"))
        seen.wait(lambda s: len(s) >= n + 150, "150 more joint states")
        os.killpg(rec.proc.pid, signal.SIGKILL)
        killed = time.monotonic()
        rec.proc.wait(timeout=30)
    assert not (bag / "metadata.yaml").exists()

    # As it was left: a replay says what is wrong and what mends it.
    info = subprocess.run([BRACO, "replay", bag, "--info"], capture_output=True, text=True, timeout=120)
    assert "was not closed by its recorder" in info.stderr and f"braco record --recover {bag}" in info.stderr, info.stderr

    report = recover(bag)
    assert "mended" in report and "/arm_model/joint_states:" in report and "lost: what arrived after" in report and "the last whole message kept" in report, report
    assert "a killed recorder loses no more than its 8 KiB buffer held: at most about" in report, report
    assert (tmp_path / "run.broken" / "run_0.mcap").exists(), "the bag as it was is kept beside"
    assert (bag / "metadata.yaml").exists()
    kept = assert_the_bag_holds_what_arrived_up_to(bag, seen, started, killed)
    assert kept > 300, kept
    assert f"/arm_model/joint_states: {kept} (sensor_msgs/msg/JointState)" in report, report


def test_a_recorder_that_fills_its_disk_says_so_stops_and_leaves_a_bag_that_recover_mends(demo, session, tmp_path):
    """The recorder writes to a 3 MB tmpfs of its own (a mount namespace: nothing is left
    mounted), fills it, says so on stderr and on `rosout`, and stops; the launch goes on."""
    if os.geteuid() != 0:
        pytest.fail("this test mounts a small tmpfs in a mount namespace of its own: it needs root (CI runs as root)")
    flags = ["--connect", demo[0], "--no-multicast"]
    seen = Collector(session, "arm_model/joint_states")
    logs = Collector(session, "arm_model/rosout")
    started = time.monotonic()
    disk, kept_out = tmp_path / "disk", tmp_path / "out"
    disk.mkdir()
    kept_out.mkdir()
    script = 'mount -t tmpfs -o size=3m braco-full "$1" && "$2" record arm_model -o "$1/run" "${@:4}"; rc=$?; cp -a "$1/run" "$3/"; exit $rc'
    with Process(["unshare", "--mount", "--propagation", "private", "bash", "-c", script, "full", disk, BRACO, kept_out, *flags],
                 name="braco record on a full disk") as rec:
        rec.wait_for("recording arm_model/**", timeout=30)
        line = rec.wait_for("recording stopped: cannot write", timeout=120)
        logs.wait(lambda s: any(m.get("node") == "record" and "recording stopped" in m.get("msg", "") for _, _, m in s), "the recorder's rosout line")
        with logs.cond:
            failed = next(t for (_, _, m), t in zip(logs.samples, logs.arrived) if m.get("node") == "record")
        assert "No space left on device" in line and "--recover" in line, line
        assert rec.proc.wait(timeout=60) != 0
    assert not any(p.name == "run" for p in disk.iterdir()), "the tmpfs was the namespace's own"

    # The arm goes on after the recorder stopped.
    n = len(seen.on("arm_model/joint_states"))
    seen.wait(lambda s: len(s) >= n + 10, "joint states after the recorder stopped")

    bag = kept_out / "run"
    report = recover(bag)
    assert "mended" in report and "lost: what arrived after" in report and "the last whole message kept" in report, report
    kept = assert_the_bag_holds_what_arrived_up_to(bag, seen, started, failed)
    assert kept > 50, kept
