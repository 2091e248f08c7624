"""The trajectory and planning assignments graded across a classroom: each student runs the
arm with its trajectory controller (`arm_controller`) and braco's kinematics node, and a
trajectory node and a planner of their own; the teacher grades the class through the router
with the teacher's credentials. The rules let the teacher query each student's
`trajectory/compute` and `planner/plan`, set the obstacle of each planning case in their
kinematics node's scene, and send trajectories to their `arm_controller`, nothing else of
theirs. Network namespaces as in test_gradebook.py (root, iproute2)."""

import json
import shutil
import subprocess
import sys

import pytest

from _common import BRACO, ROOT, Process
from _netns import classroom
from test_planning_assignment import new_planner, rrt
from test_trajectory_assignment import LINEAR, new_trajectory_node, right

HOSTS = {"router": "10.76.0.1", "alice": "10.76.0.2", "bob": "10.76.0.3"}

# What each student launches: the simulated arm, its trajectory controller, and braco's
# kinematics node (the scene, and the collision checks their planner asks).
LAUNCH = """robot: arm_model
nodes:
  - {name: sim, node: sim, params: {mode: realtime}}
  - {name: controller_manager, node: controller_manager, params: {controllers: arm_model_trajectory.yaml}}
  - {name: kinematics, node: kinematics}
"""


@pytest.fixture(scope="module")
def lab():
    with classroom("tp", HOSTS, "alice\nbob\n") as lab:
        configs = lab.configs
        shutil.copy(ROOT / "config" / "arm_model_trajectory.yaml", configs)
        (configs / "class.launch.yaml").write_text(LAUNCH)
        cubic, quintic, trapezoidal = right()
        # alice's nodes are right; bob's cubic is straight lines between the via points (its
        # velocity jumps at each), and his planner takes the straight motion whatever is in
        # the way.
        nodes = {
            "alice": [new_trajectory_node(configs, cubic, quintic, trapezoidal, name="alice_trajectory"),
                      new_planner(configs, rrt(), name="alice_planner")],
            "bob": [new_trajectory_node(configs, LINEAR, quintic, trapezoidal, name="bob_trajectory"),
                    new_planner(configs, "    return [start, goal]\n", name="bob_planner")],
        }
        for s in nodes:
            lab.start(s, s, "launch", configs / "class.launch.yaml", "--config", configs / f"{s}.json5", "--prefix", f"lab/{s}")
        for s, scripts in nodes.items():
            lab.procs[s].wait_for("Ctrl-C stops.")
            for script, ready in zip(scripts, ["trajectory node ready", "planning node ready"]):
                cmd = lab.net.run_in(s, sys.executable, str(script), "--config", str(configs / f"{s}.json5"),
                                     "--namespace", f"lab/{s}/arm_model")
                name = f"{s}_{script.stem}"
                lab.procs[name] = Process(cmd, name=f"{s}'s {script.stem}")
                lab.procs[name].wait_for(ready)
        yield lab


def grade_class(lab, kind, cases, *flags):
    r = subprocess.run(lab.net.run_in("router", BRACO, "grade", kind, "--class", str(lab.configs), "--cases", str(cases), "--json",
                                      "--timeout", "60", *flags), capture_output=True, text=True, timeout=900)
    assert r.stdout.strip(), r.stderr[-4000:]
    return r.returncode, {row["student"]: row for row in json.loads(r.stdout)}, r.stderr


def problems(row, category=None):
    return {f["problem"] for c in row["report"]["cases"] if category in (None, c["category"]) for f in c["findings"]}


def test_the_teacher_grades_every_students_trajectories_carried_out_on_their_own_arm(lab):
    rc, rows, stderr = grade_class(lab, "trajectory", 3)
    alice, bob = rows["alice"], rows["bob"]
    assert alice["score"] == 100.0, [c for c in alice["report"]["cases"] if not c["passed"]]
    assert {c["category"] for c in alice["report"]["cases"]} == {"cubic", "quintic", "trapezoidal"}
    # Carried out on alice's arm: her arm_controller said how each ended.
    assert "poor_tracking" not in problems(alice), alice
    assert "velocity_jump" in problems(bob, "cubic") and bob["score"] < 100.0, bob
    runs = (lab.configs / "history.jsonl").read_text().splitlines()
    assert json.loads(runs[-1])["kind"] == "trajectory"


def test_the_teacher_grades_every_students_planner_on_the_obstacles_it_puts_in_their_scene(lab):
    rc, rows, stderr = grade_class(lab, "planning", 4)
    alice, bob = rows["alice"], rows["bob"]
    assert alice["score"] == 100.0, [c for c in alice["report"]["cases"] if not c["passed"]]
    assert {c["category"] for c in alice["report"]["cases"]} == {"free", "around_box"}
    for c in alice["report"]["cases"]:
        m = dict(c["measures"])
        assert m["path_length"] > 0 and m["braco_path_length"] > 0, c
    # bob's straight motions pass through the box the teacher put in his scene.
    assert "collides" in problems(bob, "around_box") and bob["score"] < 100.0, bob
    assert all(c["passed"] for c in bob["report"]["cases"] if c["category"] == "free"), bob


def test_a_trajectory_controller_the_classroom_rules_do_not_cover_is_named_before_grading(lab, tmp_path):
    other = tmp_path / "other.yaml"
    other.write_text((ROOT / "config" / "arm_model_trajectory.yaml").read_text().replace("arm_controller:", "my_controller:"))
    r = subprocess.run([BRACO, "grade", "trajectory", "--class", str(lab.configs), "--controllers", str(other)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode != 0
    assert "my_controller" in r.stderr and "arm_controller" in r.stderr and str(other) in r.stderr, r.stderr
