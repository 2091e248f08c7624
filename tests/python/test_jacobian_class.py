"""The Jacobian assignment graded across a classroom: each student runs the arm (braco's
kinematics node stays) and a Jacobian node of their own on their PC; the teacher grades the
class through the router with the teacher's credentials, which let it query each student's
`jacobian/compute` and send `velocity/goal`, and nothing else of theirs. Network namespaces
as in test_gradebook.py (root, iproute2)."""

import json
import subprocess
import sys

import pytest

from _common import BRACO, Process
from _netns import classroom
from test_jacobian_assignment import jacobian_solution, manipulability_solution, new_jacobian_node, rate_solution

HOSTS = {"router": "10.77.0.1", "alice": "10.77.0.2", "bob": "10.77.0.3"}


@pytest.fixture(scope="module")
def lab():
    with classroom("jc", HOSTS, "alice\nbob\n") as lab:
        configs = lab.configs
        # alice's node is right; bob's has the sign of his second column flipped.
        nodes = {
            "alice": new_jacobian_node(configs, jacobian_solution(), manipulability_solution(), rate_solution(), name="alice_jacobian"),
            "bob": new_jacobian_node(configs, jacobian_solution(sign="(-1 if k == 1 else 1)"), manipulability_solution(), rate_solution(),
                                     name="bob_jacobian"),
        }
        for s in nodes:
            lab.start(s, s, "launch", "--config", configs / f"{s}.json5", "--prefix", f"lab/{s}")
        for s, script in nodes.items():
            lab.procs[s].wait_for("Ctrl-C stops.")
            cmd = lab.net.run_in(s, sys.executable, str(script), "--config", str(configs / f"{s}.json5"), "--namespace", f"lab/{s}/arm_model")
            lab.procs[f"{s}_node"] = Process(cmd, name=f"{s}'s jacobian node")
            lab.procs[f"{s}_node"].wait_for("jacobian node ready")
        yield lab


def test_the_teacher_grades_every_students_jacobian_node_through_the_router(lab):
    r = subprocess.run(lab.net.run_in("router", BRACO, "grade", "jacobian", "--class", str(lab.configs), "--cases", "8", "--json",
                                      "--timeout", "30"), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-4000:] + lab.log("alice_node")
    rows = {row["student"]: row for row in json.loads(r.stdout)}
    alice, bob = rows["alice"], rows["bob"]
    assert alice["score"] == 100.0, [c for c in alice["report"]["cases"] if not c["passed"]]
    categories = {c["category"] for c in alice["report"]["cases"]}
    assert {"line", "into_singularity", "random"} <= categories, categories
    found = {f["problem"] for c in bob["report"]["cases"] for f in c["findings"]}
    assert "column_sign" in found and bob["score"] < 100.0, bob
    runs = (lab.configs / "history.jsonl").read_text().splitlines()
    assert json.loads(runs[-1])["kind"] == "jacobian"
