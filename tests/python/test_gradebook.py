"""The classroom gradebook across Linux network namespaces: a router host and two student
hosts, each student running the arm without braco's kinematics node and a FK node of their
own; the teacher grades the whole class through the router with the teacher's credentials.
The configurations come from `braco classroom init`, the access rules are Zenoh's.

Needs root (CI runs as root) and iproute2; the namespaces are made and removed here.
"""

import csv
import json
import subprocess
import sys

import pytest

from _common import BRACO, Process
from _netns import classroom
from test_assignment import fk_solution, new_node

HOSTS = {"router": "10.78.0.1", "alice": "10.78.0.2", "bob": "10.78.0.3"}


@pytest.fixture(scope="module")
def lab():
    with classroom("g", HOSTS, "alice\nbob\ncarol\n") as lab:
        configs = lab.configs
        # alice's FK is right; bob's has the sign of his second joint flipped; carol has no PC.
        nodes = {"alice": new_node(configs, "fk", fk_solution(), name="alice_fk"),
                 "bob": new_node(configs, "fk", fk_solution(sign=-1), name="bob_fk")}
        for s in nodes:
            lab.start(s, s, "launch", "--without", "kinematics", "--config", configs / f"{s}.json5", "--prefix", f"lab/{s}")
        for s, folder in nodes.items():
            lab.procs[s].wait_for("Ctrl-C stops.")
            cmd = lab.net.run_in(s, sys.executable, str(folder / "fk_node.py"), "--config", str(configs / f"{s}.json5"),
                                 "--namespace", f"lab/{s}/arm_model")
            lab.procs[f"{s}_fk"] = Process(cmd, name=f"{s}_fk")
            lab.procs[f"{s}_fk"].wait_for("fk node ready")
        yield lab


def test_the_teacher_grades_the_whole_class_through_the_router(lab):
    r = subprocess.run(lab.net.run_in("router", BRACO, "grade", "fk", "--class", str(lab.configs), "--cases", "4", "--json",
                                      "--timeout", "30"), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-4000:] + lab.log("alice_fk")
    rows = {row["student"]: row for row in json.loads(r.stdout)}
    assert set(rows) == {"alice", "bob", "carol"}
    assert rows["alice"]["score"] == 100.0, rows["alice"]
    assert 0 < rows["bob"]["score"] < 100.0
    bob = {f["problem"] for c in rows["bob"]["report"]["cases"] for f in c["findings"]}
    assert "wrong_sign" in bob, rows["bob"]
    assert rows["carol"]["score"] == 0.0 and "nothing subscribes to lab/carol/arm_model/fk/goal" in rows["carol"]["error"]
    with open(lab.configs / "grades-fk.csv") as f:
        table = {row["student"]: row for row in csv.DictReader(f)}
    assert float(table["alice"]["score"]) == 100.0 and float(table["bob"]["score"]) < 100.0
    assert table["carol"]["error"]


def test_a_student_cannot_grade_another_students_node(lab):
    # bob's credentials give him no way to send goals to alice's node: nothing subscribes,
    # as far as his session can tell.
    r = subprocess.run(lab.net.run_in("bob", BRACO, "grade", "fk", "--namespace", "lab/alice/arm_model", "--cases", "1",
                                      "--config", str(lab.configs / "bob.json5")), capture_output=True, text=True, timeout=120)
    assert r.returncode != 0
    assert "nothing subscribes to lab/alice/arm_model/fk/goal" in r.stderr + r.stdout, r.stderr
