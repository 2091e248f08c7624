"""Two lab rooms, one teacher: `braco classroom init --room a=… --room b=…` writes a router per
room, linked; alice sits in room a, bob in room b, the teacher at room a's router. Across
Linux network namespaces, as test_classroom.py.
"""

import json
import os
import pathlib
import shutil
import subprocess
import tempfile

import pytest

from _netns import Lab, Network, need_root  # noqa: E402
from _common import BRACO  # noqa: E402

HOSTS = {"room_a": "10.78.0.1", "room_b": "10.78.0.2", "alice": "10.78.0.3", "bob": "10.78.0.4"}


@pytest.fixture(scope="module")
def lab():
    need_root()
    configs = pathlib.Path(tempfile.mkdtemp())
    (configs / "roster.txt").write_text("# two rooms\n[a]\nalice\n[b]\nbob\n")
    r = subprocess.run([BRACO, "classroom", "init", "--roster", configs / "roster.txt", "--out", configs,
                        "--room", f"a={HOSTS['room_a']}", "--room", f"b={HOSTS['room_b']}"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "room b's router" in r.stdout, r.stdout
    try:
        with Network(f"r{os.getpid() % 10000}", HOSTS) as net:
            lab = Lab(net, configs)
            try:
                for room in ("a", "b"):
                    lab.start(f"router_{room}", f"room_{room}", "router", "--config", configs / f"router-{room}.json5").wait_for("listening on")
                for s in ("alice", "bob"):
                    lab.start(s, s, "launch", "--config", configs / f"{s}.json5", "--prefix", f"lab/{s}")
                for s in ("alice", "bob"):
                    lab.procs[s].wait_for("Ctrl-C stops.")
                yield lab
            finally:
                lab.stop_all()
    finally:
        shutil.rmtree(configs, ignore_errors=True)


def test_each_student_drives_their_arm_through_their_rooms_router(lab):
    for s in ("alice", "bob"):
        r = lab.script(s, s, "move_joints.py", 0.3, 0.5, 0.2, "--namespace", f"lab/{s}/arm_model")
        assert r.returncode == 0, r.stdout + r.stderr + lab.log(s)
        assert '"status": "succeeded"' in r.stdout


def test_the_teacher_in_room_a_sees_both_rooms(lab):
    for s in ("alice", "bob"):
        assert len(lab.joint_states("room_a", "teacher", f"lab/{s}/arm_model", count=3)) == 3


def test_the_rules_hold_across_the_link_between_rooms(lab):
    before = lab.joints_at_rest("bob", "bob", "lab/bob/arm_model")
    r = lab.script("alice", "alice", "move_joints.py", 0.9, 0.9, 0.9, "--namespace", "lab/bob/arm_model", "--timeout", "4")
    assert r.returncode != 0, "alice got a result from bob's arm in the other room"
    lab.script("alice", "alice", "publish_json.py", "--key", "lab/bob/arm_model/joint2_position_controller/command", "--value", "1.2")
    after = lab.joint_states("bob", "bob", "lab/bob/arm_model", count=50)
    assert all(abs(a - b) < 1e-3 for q in after for a, b in zip(before, q)), (before, after[-1])
    r = lab.script("alice", "alice", "watch_joints.py", "--namespace", "lab/bob/arm_model", "--count", "1", "--timeout", "3", timeout=30)
    assert r.returncode != 0 and "base_to_00" not in r.stdout


def test_the_teachers_estop_reaches_the_other_room(lab):
    mark = len(lab.procs["bob"].lines)
    r = lab.braco("room_a", "topic", "pub", "lab/estop", "true", "--type", "Bool", "--config", lab.configs / "teacher.json5")
    assert r.returncode == 0, r.stderr
    lab.procs["bob"].wait_for("emergency stop: every joint holds", start=mark)
    r = lab.braco("room_a", "topic", "pub", "lab/estop", "false", "--type", "Bool", "--config", lab.configs / "teacher.json5")
    assert r.returncode == 0, r.stderr
    lab.procs["bob"].wait_for("emergency stop released", start=mark)


def test_the_teacher_in_room_a_grades_both_rooms(lab):
    # Both run braco's own kinematics node, which must score 100 % wherever it sits.
    r = subprocess.run(lab.net.run_in("room_a", BRACO, "grade", "fk", "--class", str(lab.configs), "--cases", "3", "--json",
                                      "--timeout", "30"), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-4000:]
    rows = {row["student"]: row for row in json.loads(r.stdout)}
    assert rows["alice"]["score"] == 100.0 and rows["bob"]["score"] == 100.0, rows


def test_a_student_whose_room_router_is_down_goes_through_the_other_room(lab):
    lab.stop("router_b")
    try:
        r = lab.script("bob", "bob", "move_joints.py", 0.1, 0.4, 0.3, "--namespace", "lab/bob/arm_model", timeout=120)
        assert r.returncode == 0, r.stdout + r.stderr + lab.log("bob")
    finally:
        lab.start("router_b", "room_b", "router", "--config", lab.configs / "router-b.json5").wait_for("listening on")
