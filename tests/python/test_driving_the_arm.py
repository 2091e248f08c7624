"""The paper's stage 4: plain eclipse-zenoh scripts drive the simulated arm of `braco launch`."""

import json
import os
import pathlib
import signal
import socket
import subprocess
import sys
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BRACO = os.environ.get("BRACO_BIN", str(ROOT / "target" / "debug" / "braco"))
EXAMPLES = ROOT / "examples" / "python"


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def demo():
    port = free_port()
    proc = subprocess.Popen([BRACO, "launch", "--listen", f"tcp/127.0.0.1:{port}", "--no-multicast"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.5)
    yield ["--connect", f"tcp/127.0.0.1:{port}", "--no-multicast"]
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=20)


def script(name, *args, flags, ok=True):
    r = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args), *flags], capture_output=True, text=True, timeout=60)
    assert (r.returncode == 0) == ok, r.stdout + r.stderr
    results = [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]
    return r, results


def test_watch_joints_prints_joint_states(demo):
    r, _ = script("watch_joints.py", "--count", "3", flags=demo)
    assert r.stdout.count("base_to_00") == 3


def test_an_fk_goal_reaches_the_pose_fk_predicts_within_a_millimetre(demo):
    r, [result] = script("move_joints.py", 0.3, 0.5, 0.2, flags=demo)
    assert result["status"] == "succeeded", result
    assert result["position_error"] < 1e-3
    assert all(abs(m - c) < 2e-3 for m, c in zip(result["measured"], [0.3, 0.5, 0.2]))


def test_an_ik_goal_brings_the_tip_within_a_millimetre(demo):
    r, [result] = script("move_to.py", 1.0, 0.5, 2.0, flags=demo)
    assert result["status"] == "succeeded", result
    assert result["position_error"] < 1e-3
    assert len(result["solutions"]) >= 1


def test_an_unreachable_target_says_why_and_nothing_moves(demo):
    _, [before] = script("move_joints.py", 0.0, 0.4, 0.4, flags=demo)
    r, [result] = script("move_to.py", 9.0, 0.0, 1.0, flags=demo, ok=False)
    assert result["status"] == "rejected"
    assert "outside the workspace" in result["message"]
    assert all(abs(a - b) < 2e-3 for a, b in zip(result["measured"], before["measured"]))


def test_a_goal_with_the_wrong_joint_count_is_rejected(demo):
    r, [result] = script("move_joints.py", 0.1, 0.2, flags=demo, ok=False)
    assert result["status"] == "rejected"
    assert "expected 3 positions" in result["message"]
