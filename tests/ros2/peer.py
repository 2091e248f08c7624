"""A ROS 2 peer of braco's arm, in ROS 2's own Python (rclpy from PyPI, Fast DDS), for the tests
and the benchmark of the ROS 2 face. Each command prints JSON lines and exits 0 when it got
what it waited for, 1 (saying what it saw) when its timeout passed.

    python peer.py joint-states --topic /arm_model/joint_states --count 100
    python peer.py topics --topic /tf,/clock         # as `ros2 topic list -t` lists them
    python peer.py latched --topic /arm_model/robot_description
    python peer.py tf --count 5                      # /tf_static and /tf, by Cyclone DDS
    python peer.py trajectory --topic /arm_model/arm_controller/joint_trajectory --joints a,b --to 0.1,0.2 --duration 2 \
        --watch /arm_model/joint_states                # until the joints are there
    python peer.py command --topic /arm_model/joint1_position_controller/command --joints a --value 0.4 \
        --watch /arm_model/joint_states
    python peer.py latency --topic /bench/joint_states --count 3000   # wall-clock stamps
    python peer.py talker --topic /bench/joint_states --rate 1000 --count 3000

Run with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (the tests do, in a network namespace of
their own). PyPI has no wheel of tf2_msgs, so `tf` reads TF with the Python `cyclonedds`
wheel and the TFMessage type written out below, as ROS 2 names it on the wire.
"""

import argparse
import json
import sys
import time


def out(obj):
    print(json.dumps(obj), flush=True)


def stamp(header):
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def spin_until(node, done, timeout):
    import rclpy

    deadline = time.monotonic() + timeout
    while not done() and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    return done()


def joint_states(args):
    import rclpy
    from sensor_msgs.msg import JointState

    rclpy.init()
    node = rclpy.create_node("braco_test_listener")
    got = []

    def on(m):
        got.append(m)
        out({"stamp": stamp(m.header), "name": list(m.name), "position": list(m.position), "velocity": list(m.velocity)})

    node.create_subscription(JointState, args.topic, on, 100)
    ok = spin_until(node, lambda: len(got) >= args.count, args.timeout)
    if not ok:
        out({"error": f"{len(got)} of {args.count} messages on {args.topic} in {args.timeout} s"})
    return ok


def topics(args):
    """What `ros2 topic list -t` lists (it asks rclpy's graph, as here), once `--topic`'s
    comma-separated names are all in it."""
    import rclpy

    rclpy.init()
    node = rclpy.create_node("braco_test_topic_list")
    want = set(args.topic.split(","))
    found = {}

    def listed():
        found.update(node.get_topic_names_and_types())
        return want <= set(found)

    ok = spin_until(node, listed, args.timeout)
    out({"topics": {name: types for name, types in sorted(found.items())}})
    return ok


def latched(args):
    import rclpy
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    rclpy.init()
    node = rclpy.create_node("braco_test_late_joiner")
    got = []
    qos = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL, reliability=ReliabilityPolicy.RELIABLE)
    node.create_subscription(String, args.topic, lambda m: got.append(m.data), qos)
    ok = spin_until(node, lambda: got, args.timeout)
    out({"data": got[0]} if ok else {"error": f"nothing on {args.topic} in {args.timeout} s"})
    return ok


def tf(args):
    """`/tf_static` (transient local, so a late joiner gets it) and `count` messages of `/tf`."""
    import os
    from dataclasses import dataclass

    # What the bridge sets for ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (and rmw_cyclonedds does):
    # the loopback interface, no multicast, localhost as the one peer.
    os.environ.setdefault("CYCLONEDDS_URI", "<CycloneDDS><Domain><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/>"
                          "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto"
                          "</ParticipantIndex><MaxAutoParticipantIndex>32</MaxAutoParticipantIndex><Peers><Peer address=\"localhost\"/>"
                          "</Peers></Discovery></Domain></CycloneDDS>")
    import cyclonedds.idl as idl
    import cyclonedds.idl.types as t
    from cyclonedds.core import Policy, Qos
    from cyclonedds.domain import DomainParticipant
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic

    @dataclass
    class Time(idl.IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
        sec: t.int32
        nanosec: t.uint32

    @dataclass
    class Header(idl.IdlStruct, typename="std_msgs::msg::dds_::Header_"):
        stamp: Time
        frame_id: str

    @dataclass
    class Vector3(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
        x: t.float64
        y: t.float64
        z: t.float64

    @dataclass
    class Quaternion(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
        x: t.float64
        y: t.float64
        z: t.float64
        w: t.float64

    @dataclass
    class Transform(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Transform_"):
        translation: Vector3
        rotation: Quaternion

    @dataclass
    class TransformStamped(idl.IdlStruct, typename="geometry_msgs::msg::dds_::TransformStamped_"):
        header: Header
        child_frame_id: str
        transform: Transform

    @dataclass
    class TFMessage(idl.IdlStruct, typename="tf2_msgs::msg::dds_::TFMessage_"):
        transforms: t.sequence[TransformStamped]

    def as_json(m):
        return [{"parent": x.header.frame_id, "child": x.child_frame_id, "stamp": x.header.stamp.sec + x.header.stamp.nanosec * 1e-9,
                 "translation": [x.transform.translation.x, x.transform.translation.y, x.transform.translation.z],
                 "rotation": [x.transform.rotation.x, x.transform.rotation.y, x.transform.rotation.z, x.transform.rotation.w]}
                for x in m.transforms]

    # Zenoh's bridge routes a topic to the DDS readers of ROS nodes: what a ROS 2 node is, it
    # learns from `ros_discovery_info` (rmw_dds_common's message, which every rmw publishes).
    # This peer says so of itself, as rmw_cyclonedds would: one node, its two readers.
    @dataclass
    class Gid(idl.IdlStruct, typename="rmw_dds_common::msg::dds_::Gid_"):
        data: t.array[t.uint8, 16]

    @dataclass
    class NodeEntitiesInfo(idl.IdlStruct, typename="rmw_dds_common::msg::dds_::NodeEntitiesInfo_"):
        node_namespace: str
        node_name: str
        reader_gid_seq: t.sequence[Gid]
        writer_gid_seq: t.sequence[Gid]

    @dataclass
    class ParticipantEntitiesInfo(idl.IdlStruct, typename="rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_"):
        gid: Gid
        node_entities_info_seq: t.sequence[NodeEntitiesInfo]

    dp = DomainParticipant(args.domain)
    latched_qos = Qos(Policy.Durability.TransientLocal, Policy.Reliability.Reliable(1_000_000_000), Policy.History.KeepLast(1))
    static = DataReader(dp, Topic(dp, "rt/tf_static", TFMessage), qos=latched_qos)
    moving = DataReader(dp, Topic(dp, "rt/tf", TFMessage), qos=Qos(Policy.Reliability.Reliable(1_000_000_000), Policy.History.KeepLast(10)))
    from cyclonedds.pub import DataWriter

    def gid(entity):
        return Gid(list(entity.guid.bytes))

    info = ParticipantEntitiesInfo(gid(dp), [NodeEntitiesInfo("/", "braco_test_tf_listener", [gid(static), gid(moving)], [])])
    DataWriter(dp, Topic(dp, "ros_discovery_info", ParticipantEntitiesInfo), qos=latched_qos).write(info)
    from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
    from cyclonedds.util import duration

    # Woken by what arrives on either reader, not by a clock.
    waitset = WaitSet(dp)
    for reader in (static, moving):
        waitset.attach(ReadCondition(reader, SampleState.NotRead | ViewState.Any | InstanceState.Any))
    got_static, got_moving = None, 0
    deadline = time.monotonic() + args.timeout
    while time.monotonic() < deadline and (got_static is None or got_moving < args.count):
        waitset.wait(duration(seconds=max(0.0, deadline - time.monotonic())))
        for m in static.take(N=4):
            if got_static is None:
                got_static = as_json(m)
                out({"tf_static": got_static})
        for m in moving.take(N=16):
            if got_moving < args.count:
                got_moving += 1
                out({"tf": as_json(m)})
    if got_static is None or got_moving < args.count:
        out({"error": f"tf_static {'seen' if got_static is not None else 'not seen'}, {got_moving} of {args.count} on /tf"})
        return False
    return True


def matched_publisher(name, msg_type, args):
    """A node `name` and its publisher on `--topic`, once a subscriber matches it (else None)."""
    import rclpy

    rclpy.init()
    node = rclpy.create_node(name)
    pub = node.create_publisher(msg_type, args.topic, 10)
    if not spin_until(node, lambda: pub.get_subscription_count() > 0, args.timeout):
        out({"error": f"no subscriber of {args.topic} in {args.timeout} s"})
        return node, None
    return node, pub


def send_until_reached(node, args, publish, joints, goal):
    """Publishes, then watches `--watch` (a JointState topic) until `joints` are at `goal`.

    The bridge forwards a ROS 2 publisher's messages once it has discovered the publisher's
    node, a moment after the DDS match that `matched_publisher` waits for: a goal published in
    that moment is lost, as a goal sent before its subscriber is there is in any ROS 2 system.
    So a goal that has not started the arm moving within 2 s is sent again.
    """
    from sensor_msgs.msg import JointState

    last, held = {}, [0]

    def on(m):
        last.update(zip(m.name, m.position))
        # Joint states in a row with the joints within the tolerance of the goal.
        there = all(j in last for j in joints) and max(abs(last[j] - g) for j, g in zip(joints, goal)) < args.tolerance
        held[0] = held[0] + 1 if there else 0

    node.create_subscription(JointState, args.watch, on, 10)
    if not spin_until(node, lambda: all(j in last for j in joints), args.timeout):
        out({"error": f"no joint state of {joints} on {args.watch} in {args.timeout} s"})
        return False
    start = [last[j] for j in joints]
    sent, deadline = 0, time.monotonic() + args.timeout
    while time.monotonic() < deadline:
        publish()
        sent += 1
        moved = spin_until(node, lambda: max(abs(last[j] - s) for j, s in zip(joints, start)) > 1e-3, 2.0)
        if moved:
            break
    # There, and staying there: 25 joint states in a row (0.5 s at 50 Hz).
    reached = spin_until(node, lambda: held[0] >= 25, max(0.0, deadline - time.monotonic()))
    out({"sent": sent, "position": [last[j] for j in joints], "reached": reached})
    return reached


def trajectory(args):
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    node, pub = matched_publisher("braco_test_trajectory_sender", JointTrajectory, args)
    if pub is None:
        return False
    msg = JointTrajectory()
    msg.joint_names = args.joints.split(",")
    point = JointTrajectoryPoint()
    point.positions = [float(x) for x in args.to.split(",")]
    point.velocities = [0.0] * len(point.positions)
    sec = int(args.duration)
    point.time_from_start = Duration(sec=sec, nanosec=int(round((args.duration - sec) * 1e9)))
    msg.points = [point]
    return send_until_reached(node, args, lambda: pub.publish(msg), msg.joint_names, list(point.positions))


def command(args):
    from std_msgs.msg import Float64

    node, pub = matched_publisher("braco_test_commander", Float64, args)
    if pub is None:
        return False
    return send_until_reached(node, args, lambda: pub.publish(Float64(data=args.value)), [args.joints], [args.value])


def latency(args):
    """Each JointState's latency: the wall clock on arrival less its header stamp (which the
    benchmark's publishers set to the wall clock when they send). Messages whose position[0]
    is negative are a warm-up: the first one is announced ({"warm": true}), none is counted."""
    import rclpy
    from sensor_msgs.msg import JointState

    rclpy.init()
    node = rclpy.create_node("braco_bench_listener")
    lat, seqs, warm = [], [], [False]

    def on(m):
        seq = int(m.position[0]) if m.position else -1
        if seq < 0:
            if not warm[0]:
                warm[0] = True
                out({"warm": True})
            return
        lat.append(time.time() - stamp(m.header))
        seqs.append(seq)

    node.create_subscription(JointState, args.topic, on, 1000)
    out({"ready": True})
    spin_until(node, lambda: len(lat) >= args.count or (lat and seqs[-1] >= args.count - 1), args.timeout)
    # What is still on its way.
    spin_until(node, lambda: len(lat) >= args.count, 1.0)
    out({"latencies": lat, "seqs": seqs})
    return True


def talker(args):
    """JointStates at `rate` Hz, each stamped with the wall clock, position[0] its sequence
    number; a warm-up (sequence -1) until a line comes on stdin."""
    import threading

    import rclpy
    from sensor_msgs.msg import JointState

    rclpy.init()
    node = rclpy.create_node("braco_bench_talker")
    pub = node.create_publisher(JointState, args.topic, 1000)
    go = threading.Event()
    threading.Thread(target=lambda: (sys.stdin.readline(), go.set()), daemon=True).start()

    def send(seq):
        m = JointState()
        now = time.time()
        m.header.stamp.sec, m.header.stamp.nanosec = int(now), int((now % 1) * 1e9)
        m.name = ["j1", "j2", "j3", "j4", "j5", "j6"]
        m.position = [float(seq), 0.0, 0.0, 0.0, 0.0, 0.0]
        pub.publish(m)

    while not go.is_set():
        send(-1)
        time.sleep(1.0 / args.rate)
    period, start = 1.0 / args.rate, time.monotonic()
    for i in range(args.count):
        while time.monotonic() < start + i * period:
            pass
        send(i)
    out({"sent": args.count})
    spin_until(node, lambda: False, 1.0)
    return True


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    for name in ["topics", "joint-states", "latched", "tf", "trajectory", "command", "latency", "talker"]:
        s = sub.add_parser(name)
        s.add_argument("--topic", default="")
        s.add_argument("--count", type=int, default=1)
        s.add_argument("--timeout", type=float, default=60.0)
        s.add_argument("--domain", type=int, default=0)
        s.add_argument("--joints", default="")
        s.add_argument("--to", default="")
        s.add_argument("--duration", type=float, default=2.0)
        s.add_argument("--value", type=float, default=0.0)
        s.add_argument("--rate", type=float, default=50.0)
        s.add_argument("--watch", default="", help="trajectory, command: the JointState topic to watch")
        s.add_argument("--tolerance", type=float, default=2e-3, help="rad")
    args = p.parse_args()
    run = {"topics": topics, "joint-states": joint_states, "latched": latched, "tf": tf, "trajectory": trajectory, "command": command,
           "latency": latency, "talker": talker}[args.cmd]
    sys.exit(0 if run(args) else 1)


if __name__ == "__main__":
    main()
