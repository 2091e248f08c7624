"""A classroom across Linux network namespaces: a router host and two student hosts on one
switch, each student running the simulator, the controllers and IK; the configurations
come from `braco classroom init`, the access rules are Zenoh's.

Needs root (CI runs as root) and iproute2; the namespaces are made and removed here.
"""

import os
import pathlib
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import pytest

from _common import BRACO, EXAMPLES  # noqa: E402
sys.path.insert(0, str(pathlib.Path(__file__).parent))

TAG = f"b{os.getpid() % 10000}"
HOSTS = {"router": "10.77.0.1", "alice": "10.77.0.2", "bob": "10.77.0.3"}
SWITCH = f"{TAG}-sw"
ROUTER = f"tcp/{HOSTS['router']}:7447"


def sh(*cmd, check=True):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if check and r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {r.stderr}")
    return r


def netns(host):
    return f"{TAG}-{host}"


def in_host(host, *cmd):
    return ["ip", "netns", "exec", netns(host), *cmd]


def make_network():
    sh("ip", "netns", "add", SWITCH)
    sh("ip", "netns", "exec", SWITCH, "ip", "link", "add", "br0", "type", "bridge")
    sh("ip", "netns", "exec", SWITCH, "ip", "link", "set", "br0", "up")
    for host, ip in HOSTS.items():
        ns, a, b = netns(host), f"{TAG}{host[0]}a", f"{TAG}{host[0]}b"
        sh("ip", "netns", "add", ns)
        sh("ip", "link", "add", a, "type", "veth", "peer", "name", b)
        sh("ip", "link", "set", a, "netns", ns)
        sh("ip", "link", "set", b, "netns", SWITCH)
        sh("ip", "netns", "exec", SWITCH, "ip", "link", "set", b, "master", "br0")
        sh("ip", "netns", "exec", SWITCH, "ip", "link", "set", b, "up")
        sh("ip", "netns", "exec", ns, "ip", "addr", "add", f"{ip}/24", "dev", a)
        sh("ip", "netns", "exec", ns, "ip", "link", "set", a, "up")
        sh("ip", "netns", "exec", ns, "ip", "link", "set", "lo", "up")


def remove_network():
    for host in HOSTS:
        sh("ip", "netns", "del", netns(host), check=False)
    sh("ip", "netns", "del", SWITCH, check=False)


class Lab:
    def __init__(self, configs):
        self.configs = configs
        self.procs = {}

    def start(self, name, host, *args):
        log = open(self.configs / f"{name}.log", "w")
        self.procs[name] = subprocess.Popen(in_host(host, BRACO, *args), stdout=log, stderr=subprocess.STDOUT, text=True)

    def stop(self, name):
        p = self.procs.pop(name)
        p.send_signal(signal.SIGINT)
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()

    def script(self, host, user, name, *args, timeout=60):
        cmd = in_host(host, sys.executable, str(EXAMPLES / name), *map(str, args), "--config", str(self.configs / f"{user}.json5"))
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)

    def braco(self, host, *args):
        return subprocess.run(in_host(host, BRACO, *args), capture_output=True, text=True, timeout=60)

    def joints(self, host, user, namespace):
        """One joint_states message of `namespace`, seen with `user`'s credentials."""
        r = self.script(host, user, "watch_joints.py", "--namespace", namespace, "--count", "1", "--json", timeout=30)
        assert r.returncode == 0, r.stdout + r.stderr
        import json
        return json.loads([l for l in r.stdout.splitlines() if l.startswith("{")][0])["position"]

    def log(self, name):
        return (self.configs / f"{name}.log").read_text()


@pytest.fixture(scope="module")
def lab():
    if os.geteuid() != 0 or shutil.which("ip") is None:
        pytest.fail("the classroom tests need root and iproute2 (`ip netns`); CI runs as root")
    configs = pathlib.Path(tempfile.mkdtemp())
    (configs / "roster.txt").write_text("# robotics lab 3, Tuesday\nalice\nbob\ncarol,her-own-password\n")
    r = subprocess.run([BRACO, "classroom", "init", "--roster", str(configs / "roster.txt"), "--out", str(configs),
                        "--router-host", HOSTS["router"]], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    make_network()
    lab = Lab(configs)
    try:
        lab.start("router", "router", "router", "--config", str(configs / "router.json5"))
        time.sleep(1.0)
        for s in ("alice", "bob"):
            lab.start(s, s, "launch", "--config", str(configs / f"{s}.json5"), "--prefix", f"lab/{s}")
        time.sleep(3.0)
        yield lab
    finally:
        for name in list(lab.procs):
            lab.stop(name)
        remove_network()
        shutil.rmtree(configs, ignore_errors=True)


def test_a_python_goal_from_alice_moves_alices_arm(lab):
    r = lab.script("alice", "alice", "move_joints.py", 0.3, 0.5, 0.2, "--namespace", "lab/alice/arm_model")
    assert r.returncode == 0, r.stdout + r.stderr + lab.log("alice")
    assert '"status": "succeeded"' in r.stdout


def test_alice_cannot_command_bobs_arm_and_it_does_not_move(lab):
    before = lab.joints("bob", "bob", "lab/bob/arm_model")
    r = lab.script("alice", "alice", "move_joints.py", 0.9, 0.9, 0.9, "--namespace", "lab/bob/arm_model", "--timeout", "4")
    assert r.returncode != 0, "alice got a result from bob's arm"
    assert "no result" in r.stdout + r.stderr
    # A raw command straight to bob's controller is dropped too.
    lab.script("alice", "alice", "publish_json.py", "--key", "lab/bob/arm_model/joint2_position_controller/command", "--value", "1.2")
    time.sleep(1.5)
    after = lab.joints("bob", "bob", "lab/bob/arm_model")
    assert all(abs(a - b) < 1e-3 for a, b in zip(before, after)), (before, after)


def test_alice_cannot_see_bobs_topics(lab):
    r = lab.script("alice", "alice", "watch_joints.py", "--namespace", "lab/bob/arm_model", "--count", "1", "--timeout", "3", timeout=30)
    assert r.returncode != 0 and "base_to_00" not in r.stdout


def test_a_wrong_password_and_a_stranger_are_refused_at_once(lab):
    bad = lab.configs / "mallory.json5"
    bad.write_text((lab.configs / "alice.json5").read_text().replace('"user": "alice"', '"user": "mallory"'))
    r = subprocess.run(in_host("alice", BRACO, "node", "list", "--config", str(bad)), capture_output=True, text=True, timeout=30)
    assert r.returncode != 0
    assert "refused" in r.stderr and "password" in r.stderr, r.stderr


def test_the_teachers_estop_holds_every_arm_and_release_lets_them_move(lab):
    r = lab.braco("router", "topic", "pub", "lab/estop", "true", "--type", "Bool", "--config", str(lab.configs / "teacher.json5"))
    assert r.returncode == 0, r.stderr
    time.sleep(0.5)
    r = lab.script("alice", "alice", "move_joints.py", 0.1, 0.2, 0.3, "--namespace", "lab/alice/arm_model", "--timeout", "8")
    assert r.returncode != 0, "alice's arm moved during the emergency stop"
    r = lab.braco("router", "topic", "pub", "lab/estop", "false", "--type", "Bool", "--config", str(lab.configs / "teacher.json5"))
    assert r.returncode == 0, r.stderr
    time.sleep(0.5)
    r = lab.script("alice", "alice", "move_joints.py", 0.1, 0.2, 0.3, "--namespace", "lab/alice/arm_model")
    assert r.returncode == 0, r.stdout + r.stderr


def test_the_router_restarted_the_nodes_reconnect_and_go_on(lab):
    lab.stop("router")
    time.sleep(1.0)
    lab.start("router", "router", "router", "--config", str(lab.configs / "router.json5"))
    # Back when alice's joint states come through the router again (within 30 s).
    lab.joints("alice", "alice", "lab/alice/arm_model")
    time.sleep(1.0)
    r = lab.script("alice", "alice", "move_joints.py", 0.2, 0.4, 0.4, "--namespace", "lab/alice/arm_model")
    assert r.returncode == 0, r.stdout + r.stderr + lab.log("alice")


def test_the_teachers_logger_sees_both_arms(lab):
    from test_logger import read_rrd

    rrd = lab.configs / "class.rrd"
    lab.start("logger", "router", "run", "logger", "--config", str(lab.configs / "teacher.json5"), "--namespace", "lab/teacher",
              "--params", '{"namespaces": ["lab/alice/arm_model", "lab/bob/arm_model"]}', "--save", str(rrd))
    time.sleep(4.0)
    lab.stop("logger")
    entities = read_rrd(rrd)
    for s in ("alice", "bob"):
        assert f"/lab/{s}/arm_model/joints/position/00_to_01" in entities, sorted(entities)[:20]
