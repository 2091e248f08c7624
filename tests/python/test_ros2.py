"""ROS 2 nodes see braco's arm and drive it, live, through Zenoh's own ROS 2 bridge.

The ROS 2 side is real: rclpy from ROS 2 Kilted's PyPI wheels (Fast DDS), and the Python
cyclonedds wheel for TF (PyPI has no tf2_msgs); the bridge is zenoh-plugin-ros2dds 1.10.2. Both
come from `tests/ros2/setup.sh`, which `tests/run.sh` runs once and caches; without them these
tests skip, saying so.

Everything runs in a network namespace of its own with only a loopback interface: DDS discovery
(and Zenoh's) cannot reach any other machine, whatever the settings.
"""

import glob
import json
import math
import os
import pathlib
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import pytest

from _common import BRACO, EXAMPLES, ROOT, Process
from _netns import need_root, sh

PEER = ROOT / "tests" / "ros2" / "peer.py"
CACHE = pathlib.Path(os.environ.get("BRACO_CACHE_DIR", pathlib.Path.home() / ".cache" / "braco")) / "ros2"
BRIDGE_PORT = 7447
ENDPOINT = f"tcp/127.0.0.1:{BRIDGE_PORT}"
# Where the arm listens: the scripts on braco's side connect to it (a Zenoh peer does not
# route between two others).
ARM = "tcp/127.0.0.1:7448"
SECOND_ARM = "tcp/127.0.0.1:7449"
TRAJECTORY_JOINTS = ["base_to_00", "00_to_01", "01_to_02"]


def ros2_side():
    bridge = os.environ.get("BRACO_ROS2_BRIDGE") or next(iter(sorted(glob.glob(str(CACHE / "braco-ros2-bridge-*")), key=os.path.getmtime, reverse=True)), None)
    python = os.environ.get("BRACO_ROS2_PYTHON") or str(CACHE / "venv" / "bin" / "python")
    if not bridge or not os.path.exists(bridge) or not os.path.exists(python):
        pytest.skip("no ROS 2 side here: `bash tests/ros2/setup.sh` builds Zenoh's ROS 2 bridge and installs rclpy "
                    f"(tests/run.sh does; looked in {CACHE})")
    return bridge, python


class RosPc:
    """A PC of its own (a network namespace with only `lo`) running Zenoh's ROS 2 bridge."""

    def __init__(self, bridge, python):
        self.bridge, self.python = bridge, python
        self.ns = f"braco-ros2-{os.getpid() % 100000}"
        self.env = dict(os.environ, ROS_DISTRO="kilted", ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", RUST_LOG="z=info")
        self.env.pop("ROS_DOMAIN_ID", None)
        self.procs = []

    def run_in(self, *cmd):
        return ["ip", "netns", "exec", self.ns, *map(str, cmd)]

    def start(self, *cmd, name=None):
        p = Process(self.run_in(*cmd), env=self.env, cwd=ROOT, name=name)
        self.procs.append(p)
        return p

    def peer(self, *args, timeout=90):
        """`tests/ros2/peer.py ARGS` in ROS 2's Python: its JSON lines (it exits 1 saying why)."""
        r = subprocess.run(self.run_in(self.python, PEER, *args), capture_output=True, text=True, timeout=timeout, env=self.env)
        lines = [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]
        assert r.returncode == 0, f"peer.py {' '.join(map(str, args))}: {lines[-1:] or r.stderr[-2000:]}"
        return lines

    def zenoh_script(self, *args, timeout=90):
        """A Python script with the eclipse-zenoh client (braco's venv), on this PC."""
        return subprocess.run(self.run_in(sys.executable, *args), capture_output=True, text=True, timeout=timeout, env=self.env)

    def braco_joints(self, namespace="arm_model", count=1, endpoint=ARM):
        r = self.zenoh_script(EXAMPLES / "watch_joints.py", "--namespace", namespace, "--count", count, "--json", "--connect", endpoint,
                              "--no-multicast")
        assert r.returncode == 0, r.stdout + r.stderr
        return [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]

    def stop(self, proc):
        proc.stop()
        self.procs.remove(proc)

    def __enter__(self):
        try:
            sh("ip", "netns", "add", self.ns)
            sh("ip", "netns", "exec", self.ns, "ip", "link", "set", "lo", "up")
            # Multicast on the loopback, for a DDS that asks for it; nothing else to send it to.
            sh("ip", "netns", "exec", self.ns, "ip", "route", "add", "224.0.0.0/4", "dev", "lo")
            config = tempfile.NamedTemporaryFile("w", suffix=".json5", delete=False)
            config.write(json.dumps({
                "mode": "peer",
                "listen": {"endpoints": [ENDPOINT]},
                "scouting": {"multicast": {"enabled": False}},
                "plugins": {"ros2dds": {"namespace": "/ros2", "ros_automatic_discovery_range": "LOCALHOST"}},
            }))
            config.close()
            self.config = config.name
            self.start(self.bridge, self.config, name="bridge").wait_for("braco-ros2-bridge: running")
        except BaseException:
            self.__exit__()
            raise
        return self

    def __exit__(self, *exc):
        for p in reversed(self.procs):
            p.stop()
        self.procs.clear()
        sh("ip", "netns", "del", self.ns, check=False)
        if getattr(self, "config", None):
            os.unlink(self.config)
        return False


@pytest.fixture(scope="module")
def pc():
    bridge, python = ros2_side()
    need_root()
    with RosPc(bridge, python) as pc:
        links = sh("ip", "-n", pc.ns, "-o", "link", "show").stdout.split("\n")
        assert [line.split(":")[1].strip() for line in links if line.strip()] == ["lo"], links
        yield pc


@pytest.fixture(scope="module")
def arm(pc):
    """arm_model with its trajectory controller and the ROS 2 face, connected to the bridge."""
    p = pc.start(BRACO, "launch", "config/trajectory.launch.yaml", "--ros2", "--connect", ENDPOINT, "--listen", ARM, "--no-multicast",
                 name="braco")
    p.wait_for("Ctrl-C stops")
    yield p
    pc.stop(p)


def test_the_launch_says_which_ros2_topics_it_mirrors_and_how_to_start_the_bridge(arm):
    out = "\n".join(arm.lines)
    assert 'zenoh-bridge-ros2dds with `namespace: "/ros2"`' in out, out
    for line in ["/arm_model/joint_states (sensor_msgs/msg/JointState) <- arm_model/joint_states",
                 "/tf_static (tf2_msgs/msg/TFMessage)",
                 "/arm_model/arm_controller/joint_trajectory (trajectory_msgs/msg/JointTrajectory) -> arm_model/arm_controller/command"]:
        assert line in out, out


def test_ros2_topic_list_shows_the_arms_topics_with_their_types_before_any_ros2_node_uses_them(pc, arm):
    want = {
        "/arm_model/joint_states": "sensor_msgs/msg/JointState",
        "/tf": "tf2_msgs/msg/TFMessage",
        "/tf_static": "tf2_msgs/msg/TFMessage",
        "/arm_model/robot_description": "std_msgs/msg/String",
        "/clock": "rosgraph_msgs/msg/Clock",
        "/arm_model/ee_pose": "geometry_msgs/msg/PoseStamped",
        "/arm_model/arm_controller/joint_trajectory": "trajectory_msgs/msg/JointTrajectory",
    }
    listed = pc.peer("topics", "--topic", ",".join(want), "--timeout", "60")[-1]["topics"]
    for name, ros_type in want.items():
        assert listed.get(name) == [ros_type], (name, listed)
    # braco's own postcard keys do not leak into ROS 2 under braco's names.
    assert not any(n.startswith("/arm_model/hardware") for n in listed), listed


def test_a_ros2_subscriber_gets_the_arms_joint_states_at_its_rate_with_braco_s_names_and_values(pc, arm):
    braco_side = pc.start(sys.executable, EXAMPLES / "watch_joints.py", "--namespace", "arm_model", "--count", "100000", "--json",
                          "--timeout", "600", "--connect", ARM, "--no-multicast", name="watch")
    braco_side.wait_for('"stamp"')
    ros = pc.peer("joint-states", "--topic", "/arm_model/joint_states", "--count", "100", "--timeout", "90")
    pc.stop(braco_side)
    sent = {round(m["stamp"], 6): m for m in (json.loads(line) for line in braco_side.lines if line.startswith("{"))}
    assert len(ros) == 100
    for m in ros:
        # The header stamp carries whole nanoseconds: braco's stamps are whole milliseconds.
        s = round(m["stamp"], 6)
        assert s in sent, f"rclpy got a joint state stamped {s} s that braco never published"
        assert m["name"] == sent[s]["name"] == TRAJECTORY_JOINTS
        assert m["position"] == sent[s]["position"] and m["velocity"] == sent[s]["velocity"]
    # joint_state_controller's publish_rate (config/arm_model_trajectory.yaml): 50 Hz, none lost.
    steps = [round(b["stamp"] - a["stamp"], 6) for a, b in zip(ros, ros[1:])]
    assert all(abs(s - 0.02) < 1.5e-3 for s in steps), steps


def test_a_late_joiner_gets_the_robot_description_and_tf_as_rviz2_needs_them(pc, arm):
    # The face published both when it started; these subscribers come later.
    description = pc.peer("latched", "--topic", "/arm_model/robot_description", "--timeout", "60")[0]["data"]
    urdf = subprocess.run([BRACO, "robot", "urdf", "arm_model"], capture_output=True, text=True, check=True).stdout
    assert description.strip() == urdf.strip()
    robot = ET.fromstring(description)
    joints = {j.get("name"): (j.get("type"), j.find("parent").get("link"), j.find("child").get("link")) for j in robot.findall("joint")}
    tf = pc.peer("tf", "--count", "3", "--timeout", "60")
    static = {(t["parent"], t["child"]) for t in tf[0]["tf_static"]}
    assert static == {(p, c) for kind, p, c in joints.values() if kind == "fixed"}
    moving = [m["tf"] for m in tf[1:]]
    by_child = {(t["parent"], t["child"]): t for t in moving[-1]}
    assert set(by_child) == {(p, c) for kind, p, c in joints.values() if kind != "fixed"}
    # At rest where the launch put it (initial: [0.0, 0.3, 0.6]): each joint's rotation angle.
    for name, want in zip(TRAJECTORY_JOINTS, [0.0, 0.3, 0.6]):
        _, p, c = joints[name]
        q = by_child[(p, c)]["rotation"]
        assert abs(2 * math.atan2(math.hypot(*q[:3]), q[3]) - abs(want)) < 2e-3, (name, q)
    assert all(t["stamp"] > 0 for t in moving[-1])


def test_a_ros2_joint_trajectory_moves_the_simulated_arm_to_its_goal(pc, arm):
    goal = [0.4, 0.1, 0.5]
    # The ROS 2 script sends the trajectory and watches /arm_model/joint_states until it is there.
    done = pc.peer("trajectory", "--topic", "/arm_model/arm_controller/joint_trajectory", "--joints", ",".join(TRAJECTORY_JOINTS),
                   "--to", ",".join(map(str, goal)), "--duration", "2.0", "--watch", "/arm_model/joint_states", "--timeout", "90")[-1]
    assert done["reached"], done
    # braco's own joint states agree.
    q = pc.braco_joints()[0]["position"]
    assert max(abs(a - b) for a, b in zip(q, goal)) < 2e-3, f"the arm is at {q}, not at the trajectory's goal {goal}"


GARBAGE = """
import sys, threading, zenoh
sys.path.insert(0, sys.argv[2])
import braco_msgs
conf = zenoh.Config()
conf.insert_json5("connect/endpoints", '["%s"]')
conf.insert_json5("scouting/multicast/enabled", "false")
heard = threading.Event()
with zenoh.open(conf) as s:
    def on(sample):
        m = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding), "Log")
        if sys.argv[1] in m["key"]:
            print(m["msg"], flush=True)
            heard.set()
    s.declare_subscriber("arm_model/rosout", on)
    pub = s.declare_publisher(sys.argv[1])
    for _ in range(100):
        pub.put(b"\\x00\\x01\\x00\\x00garbage")
        if heard.wait(0.3):
            break
    sys.exit(0 if heard.is_set() else 1)
""" % ARM


def test_bytes_that_are_not_a_trajectory_are_reported_on_rosout_and_the_face_goes_on(pc, arm):
    key = "ros2/arm_model/arm_controller/joint_trajectory"
    r = pc.zenoh_script("-c", GARBAGE, key, ROOT / "msgs" / "python")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "not a trajectory_msgs/msg/JointTrajectory in CDR" in r.stdout, r.stdout
    # Still mirroring.
    assert len(pc.peer("joint-states", "--topic", "/arm_model/joint_states", "--count", "5")) == 5


def test_a_ros2_float64_command_moves_a_position_controllers_joint(pc, arm, tmp_path):
    # The demo's arm (a position controller per joint) in a namespace of its own, its face
    # asked for by the launch file's `ros2: true`.
    launch = tmp_path / "demo_ros2.launch.yaml"
    launch.write_text((ROOT / "config" / "demo.launch.yaml").read_text().replace("robot: arm_model", "robot: arm_model\nros2: true"))
    p = pc.start(BRACO, "launch", launch, "--prefix", "second", "--connect", ENDPOINT, "--listen", SECOND_ARM, "--no-multicast",
                 name="demo")
    try:
        p.wait_for("Ctrl-C stops")
        done = pc.peer("command", "--topic", "/second/arm_model/joint1_position_controller/command", "--joints", "base_to_00",
                       "--value", "0.7", "--watch", "/second/arm_model/joint_states", "--tolerance", "5e-3", "--timeout", "90")[-1]
        assert done["reached"], done
        q = pc.braco_joints("second/arm_model", endpoint=SECOND_ARM)[0]["position"]
        assert abs(q[0] - 0.7) < 5e-3, f"joint 1 is at {q[0]}, not at the commanded 0.7 rad"
    finally:
        pc.stop(p)
