"""JointState latency from braco to an rclpy subscriber through Zenoh's ROS 2 bridge, beside
rclpy to rclpy over Fast DDS, in the same run; and what is lost, at 50 Hz and at 1 kHz.

    sudo python3 benches/ros2_latency.py [--seconds 60] [--rates 50,1000]   # or: sh benches/ros2_latency.sh

Run by benches/ros2_latency.sh, which sets up the ROS 2 side (tests/ros2/setup.sh --release)
and braco's venv. Everything runs in a network namespace of its own with only a loopback.

- braco's path: a publisher (eclipse-zenoh, braco's postcard JointState of 6 joints on
  `bench/joint_states`, stamped with the wall clock, position[0] its sequence number) →
  braco's ROS 2 face (`braco run ros2`, release) → the bridge → an rclpy subscriber of
  `/bench/joint_states`.
- the peer: an rclpy publisher of the same JointState → the same rclpy subscriber code, on
  `/peer/joint_states`, over Fast DDS alone.

Latency = the subscriber's wall clock on arrival less the stamp. Both sides run in Python,
so both carry Python's own cost at each end; the difference is the route.
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import threading
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
PEER = ROOT / "tests" / "ros2" / "peer.py"
sys.path.insert(0, str(ROOT / "msgs" / "python"))

PUBLISHER = r"""
import sys, threading, time, zenoh
sys.path.insert(0, sys.argv[1])
import braco_msgs
rate, count, endpoint = float(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
conf = zenoh.Config()
conf.insert_json5("connect/endpoints", f'["{endpoint}"]')
conf.insert_json5("scouting/multicast/enabled", "false")
names = ["j1", "j2", "j3", "j4", "j5", "j6"]
go = threading.Event()
threading.Thread(target=lambda: (sys.stdin.readline(), go.set()), daemon=True).start()
with zenoh.open(conf) as s:
    pub = s.declare_publisher("bench/joint_states")
    def send(seq):
        msg = {"stamp": time.time(), "name": names, "position": [float(seq), 0.0, 0.0, 0.0, 0.0, 0.0], "velocity": [], "effort": []}
        payload, encoding = braco_msgs.encode("JointState", msg)
        pub.put(payload, encoding=encoding)
    # Warm-up (sequence -1) until the listener has heard one: the routes are up.
    while not go.is_set():
        send(-1)
        time.sleep(1.0 / rate)
    period, start = 1.0 / rate, time.monotonic()
    for i in range(count):
        while time.monotonic() < start + i * period:
            pass
        send(i)
    print("sent", count, flush=True)
"""


def sh(*cmd, **kw):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw)


def percentile(xs, p):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(p / 100 * (len(xs) - 1))))]


def run(ns, env, ros_python, *cmd):
    return subprocess.Popen(["ip", "netns", "exec", ns, *map(str, cmd)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env=env, start_new_session=True)


def listen(ns, env, ros_python, topic, count, timeout):
    p = run(ns, env, ros_python, ros_python, PEER, "latency", "--topic", topic, "--count", count, "--timeout", timeout)
    ready = p.stdout.readline()
    assert "ready" in ready, ready
    return p


def result(p):
    out, _ = p.communicate()
    lines = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
    return lines[-1]


def summary(name, rate, sent, got):
    lat = [x * 1e3 for x in got["latencies"]]
    seqs = set(got["seqs"])
    lost = sent - len(seqs & set(range(sent)))
    return {"path": name, "rate_hz": rate, "sent": sent, "received": len(lat), "lost": lost,
            "p50_ms": round(statistics.median(lat), 3) if lat else None, "p99_ms": round(percentile(lat, 99), 3) if lat else None}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--rates", default="50,1000")
    ap.add_argument("--bridge", required=True)
    ap.add_argument("--ros-python", required=True)
    ap.add_argument("--braco", default=str(ROOT / "target" / "release" / "braco"))
    args = ap.parse_args()
    ns = f"braco-ros2-bench-{os.getpid()}"
    env = dict(os.environ, ROS_DISTRO="kilted", ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", RUST_LOG="z=warn")
    env.pop("ROS_DOMAIN_ID", None)
    sh("ip", "netns", "add", ns)
    procs = []
    try:
        sh("ip", "netns", "exec", ns, "ip", "link", "set", "lo", "up")
        sh("ip", "netns", "exec", ns, "ip", "route", "add", "224.0.0.0/4", "dev", "lo")
        config = tempfile.NamedTemporaryFile("w", suffix=".json5", delete=False)
        config.write(json.dumps({"mode": "peer", "listen": {"endpoints": ["tcp/127.0.0.1:7447"]},
                                 "scouting": {"multicast": {"enabled": False}},
                                 "plugins": {"ros2dds": {"namespace": "/ros2", "ros_automatic_discovery_range": "LOCALHOST"}}}))
        config.close()
        bridge = run(ns, env, args.ros_python, args.bridge, config.name)
        procs.append(bridge)
        while "running" not in bridge.stdout.readline():
            pass
        face = run(ns, env, args.ros_python, args.braco, "run", "ros2", "--robot", "ur5", "--namespace", "bench",
                   "--connect", "tcp/127.0.0.1:7447", "--listen", "tcp/127.0.0.1:7448", "--no-multicast")
        procs.append(face)
        while "Ctrl-C stops" not in face.stdout.readline():
            pass
        threading.Thread(target=lambda: [None for _ in bridge.stdout], daemon=True).start()
        threading.Thread(target=lambda: [None for _ in face.stdout], daemon=True).start()
        rows = []
        for rate in [float(r) for r in args.rates.split(",")]:
            count = int(rate * args.seconds)
            timeout = args.seconds + 60
            # braco → face → bridge → rclpy
            sub = listen(ns, env, args.ros_python, "/bench/joint_states", count, timeout)
            pub = run(ns, env, args.ros_python, sys.executable, "-c", PUBLISHER, ROOT / "msgs" / "python", rate, count, "tcp/127.0.0.1:7448")
            warm = sub.stdout.readline()
            assert "warm" in warm, warm
            pub.communicate("go\n")
            rows.append(summary("braco → ROS 2 face → zenoh-bridge-ros2dds → rclpy", rate, count, result(sub)))
            print(json.dumps(rows[-1]), flush=True)
            # rclpy → rclpy over Fast DDS
            sub = listen(ns, env, args.ros_python, "/peer/joint_states", count, timeout)
            pub = run(ns, env, args.ros_python, args.ros_python, PEER, "talker", "--topic", "/peer/joint_states", "--rate", rate,
                      "--count", count, "--timeout", 30)
            warm = sub.stdout.readline()
            assert "warm" in warm, warm
            pub.communicate("go\n")
            rows.append(summary("rclpy → rclpy (Fast DDS)", rate, count, result(sub)))
            print(json.dumps(rows[-1]), flush=True)
        print("\n| path | rate | sent | lost | p50 | p99 |\n|---|---|---|---|---|---|")
        for r in rows:
            print(f"| {r['path']} | {r['rate_hz']:.0f} Hz | {r['sent']} | {r['lost']} | {r['p50_ms']} ms | {r['p99_ms']} ms |")
    finally:
        for p in procs:
            try:
                os.killpg(p.pid, 2)
                p.wait(10)
            except Exception:
                os.killpg(p.pid, 9)
        sh("ip", "netns", "del", ns)


if __name__ == "__main__":
    main()
