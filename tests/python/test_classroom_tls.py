"""Classroom traffic that nobody else on the lab network can read or forge: a packet capture
in the router's namespace while alice sends a goal holds none of its text with the
configurations `braco classroom init` writes (TLS), and all of it with `--plain` (so the
check can fail); a configuration without the classroom's CA, or from another classroom, or
with plain TCP, is refused with a reason, and the router goes on serving everyone else.
Across Linux network namespaces, as test_classroom.py.
"""

import json
import pathlib
import subprocess
import tempfile

import pytest

from _common import BRACO
from _netns import classroom

HOSTS = {"router": "10.79.0.1", "alice": "10.79.0.2", "bob": "10.79.0.3"}
CAPTURE = pathlib.Path(__file__).parent / "_capture.py"
MARKER = "alices-goal-7f3a9c"


@pytest.mark.parametrize("plain", [False, True], ids=["tls", "plain"])
def test_a_capture_at_the_router_holds_a_students_goal_text_only_without_tls(plain, tmp_path):
    with classroom("p" if plain else "t", HOSTS, "alice\nbob\n", *(["--plain"] if plain else [])) as lab:
        lab.start("alice", "alice", "launch", "--config", lab.configs / "alice.json5", "--prefix", "lab/alice")
        lab.procs["alice"].wait_for("Ctrl-C stops.")
        frames = tmp_path / "router.frames"
        lab.python("router", CAPTURE, frames, name="capture").wait_for("capturing")
        # The goal crosses the router twice: from alice's script to it, and to her IK node.
        goal = {"id": MARKER, "position": [0.3, 0.5, 0.2], "duration": 1.0}
        r = lab.script("alice", "alice", "publish_json.py", "--key", "lab/alice/arm_model/fk/goal", "--value", json.dumps(goal))
        assert r.returncode == 0, r.stdout + r.stderr
        r = lab.script("alice", "alice", "move_joints.py", 0.1, 0.2, 0.3, "--namespace", "lab/alice/arm_model")
        assert r.returncode == 0 and '"status": "succeeded"' in r.stdout, r.stdout + r.stderr + lab.log("alice")
        lab.stop("capture")
    data = frames.read_bytes()
    assert len(data) > 2_000, f"the capture saw only {len(data)} bytes"
    if plain:
        assert MARKER.encode() in data, "the plain capture does not hold the goal: the capture is broken"
    else:
        assert MARKER.encode() not in data, "a student's goal crossed the network readable"
        assert b"lab/alice" not in data, "a key crossed the network readable"
        assert b"\x17\x03\x03" in data, "no TLS application data in the capture"


@pytest.fixture(scope="module")
def lab():
    with classroom("r", HOSTS, "alice\nbob\n") as lab:
        lab.start("alice", "alice", "launch", "--config", lab.configs / "alice.json5", "--prefix", "lab/alice")
        lab.procs["alice"].wait_for("Ctrl-C stops.")
        yield lab


def refused(lab, config):
    """`braco node list` and a Python script with `config`: both refused; braco's reason."""
    py = lab.script("bob", None, "watch_joints.py", "--namespace", "lab/alice/arm_model", "--count", "1", "--timeout", "5", config=config)
    assert py.returncode != 0 and "base_to_00" not in py.stdout, py.stdout
    b = lab.braco("bob", "node", "list", "--config", config)
    assert b.returncode != 0, b.stdout
    return b.stderr


def test_a_configuration_without_the_classroom_ca_is_refused(lab, tmp_path):
    conf = json.loads("\n".join(l for l in (lab.configs / "bob.json5").read_text().splitlines() if not l.startswith("//")))
    del conf["transport"]["link"]["tls"]["root_ca_certificate_base64"]
    bad = tmp_path / "no-ca.json5"
    bad.write_text(json.dumps(conf))
    assert "no CA to check the router" in refused(lab, bad)


def test_another_classrooms_configuration_is_refused(lab, tmp_path):
    (tmp_path / "roster.txt").write_text("alice\nbob\n")
    r = subprocess.run([BRACO, "classroom", "init", "--roster", tmp_path / "roster.txt", "--out", tmp_path / "other",
                        "--router-host", HOSTS["router"]], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "another classroom" in refused(lab, tmp_path / "other" / "bob.json5")


def test_a_plain_tcp_configuration_is_refused_and_told_the_router_speaks_tls(lab, tmp_path):
    plain = tmp_path / "plain.json5"
    plain.write_text(json.dumps({"mode": "client", "connect": {"endpoints": [f"tcp/{HOSTS['router']}:7447"]},
                                 "scouting": {"multicast": {"enabled": False}}}))
    assert "speaks TLS" in refused(lab, plain)


def test_after_the_refusals_the_router_still_serves_the_class(lab):
    assert len(lab.joint_states("bob", "teacher", "lab/alice/arm_model", count=3)) == 3
    r = lab.script("alice", "alice", "move_joints.py", 0.2, 0.2, 0.2, "--namespace", "lab/alice/arm_model")
    assert r.returncode == 0, r.stdout + r.stderr
