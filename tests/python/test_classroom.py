"""A classroom across Linux network namespaces: a router host and two student hosts on one
switch, each student running the simulator, the controllers and IK; the configurations
come from `braco classroom init`, the access rules are Zenoh's.

Needs root (CI runs as root) and iproute2; the namespaces are made and removed here.
"""

import json
import pathlib
import subprocess
import sys

import pytest

from _netns import classroom  # noqa: E402
from _common import BRACO  # noqa: E402
sys.path.insert(0, str(pathlib.Path(__file__).parent))

HOSTS = {"router": "10.77.0.1", "alice": "10.77.0.2", "bob": "10.77.0.3"}


@pytest.fixture(scope="module")
def lab():
    with classroom("b", HOSTS, "# robotics lab 3, Tuesday\nalice\nbob\ncarol,her-own-password\n") as lab:
        for s in ("alice", "bob"):
            lab.start(s, s, "launch", "--config", lab.configs / f"{s}.json5", "--prefix", f"lab/{s}")
        for s in ("alice", "bob"):
            lab.procs[s].wait_for("Ctrl-C stops.")
        yield lab


def test_a_python_goal_from_alice_moves_alices_arm(lab):
    r = lab.script("alice", "alice", "move_joints.py", 0.3, 0.5, 0.2, "--namespace", "lab/alice/arm_model")
    assert r.returncode == 0, r.stdout + r.stderr + lab.log("alice")
    assert '"status": "succeeded"' in r.stdout


def test_alice_cannot_command_bobs_arm_and_it_does_not_move(lab):
    before = lab.joints_at_rest("bob", "bob", "lab/bob/arm_model")
    r = lab.script("alice", "alice", "move_joints.py", 0.9, 0.9, 0.9, "--namespace", "lab/bob/arm_model", "--timeout", "4")
    assert r.returncode != 0, "alice got a result from bob's arm"
    # The router hides bob's subscriptions from alice: her goal finds nobody to go to.
    assert "nothing subscribes to lab/bob/arm_model/fk/goal" in r.stdout + r.stderr, r.stdout + r.stderr
    # A raw command straight to bob's controller is dropped too: a second of bob's joint
    # states (50 messages) after it shows no move.
    r = lab.script("alice", "alice", "publish_json.py", "--key", "lab/bob/arm_model/joint2_position_controller/command", "--value", "1.2", "--wait", "1")
    after = lab.joint_states("bob", "bob", "lab/bob/arm_model", count=50)
    assert all(abs(a - b) < 1e-3 for q in after for a, b in zip(before, q)), (before, after[-1])


def test_alice_cannot_see_bobs_topics(lab):
    r = lab.script("alice", "alice", "watch_joints.py", "--namespace", "lab/bob/arm_model", "--count", "1", "--timeout", "3", timeout=30)
    assert r.returncode != 0 and "base_to_00" not in r.stdout


def test_a_wrong_password_and_a_stranger_are_refused_at_once(lab):
    bad = lab.configs / "mallory.json5"
    bad.write_text((lab.configs / "alice.json5").read_text().replace('"user": "alice"', '"user": "mallory"'))
    r = lab.braco("alice", "node", "list", "--config", bad)
    assert r.returncode != 0
    assert "refused" in r.stderr and "password" in r.stderr, r.stderr


def test_the_teachers_estop_holds_every_arm_and_release_lets_them_move(lab):
    mark = len(lab.procs["alice"].lines)
    r = lab.braco("router", "topic", "pub", "lab/estop", "true", "--type", "Bool", "--config", lab.configs / "teacher.json5")
    assert r.returncode == 0, r.stderr
    lab.procs["alice"].wait_for("emergency stop: every joint holds", start=mark)
    r = lab.script("alice", "alice", "move_joints.py", 0.1, 0.2, 0.3, "--namespace", "lab/alice/arm_model", "--timeout", "8")
    assert r.returncode != 0, "alice's arm moved during the emergency stop"
    r = lab.braco("router", "topic", "pub", "lab/estop", "false", "--type", "Bool", "--config", lab.configs / "teacher.json5")
    assert r.returncode == 0, r.stderr
    lab.procs["alice"].wait_for("emergency stop released", start=mark)
    r = lab.script("alice", "alice", "move_joints.py", 0.1, 0.2, 0.3, "--namespace", "lab/alice/arm_model")
    assert r.returncode == 0, r.stdout + r.stderr


def test_the_router_restarted_the_nodes_reconnect_and_go_on(lab):
    lab.stop("router")
    lab.start("router", "router", "router", "--config", lab.configs / "router.json5").wait_for("listening on")
    # Back when alice's joint states come through the router again.
    lab.joints("alice", "alice", "lab/alice/arm_model")
    r = lab.script("alice", "alice", "move_joints.py", 0.2, 0.4, 0.4, "--namespace", "lab/alice/arm_model")
    assert r.returncode == 0, r.stdout + r.stderr + lab.log("alice")


def test_the_teachers_logger_sees_both_arms(lab):
    from test_logger import read_rrd

    rrd = lab.configs / "class.rrd"
    logger = lab.start("logger", "router", "run", "logger", "--config", lab.configs / "teacher.json5", "--namespace", "lab/teacher",
                       "--params", '{"namespaces": ["lab/alice/arm_model", "lab/bob/arm_model"]}', "--save", rrd)
    for s in ("alice", "bob"):
        logger.wait_for(f"logger: lab/{s}/arm_model is here")
    # A second of both arms' joint states through the router, then the recording is closed.
    lab.joint_states("router", "teacher", "lab/bob/arm_model", count=50)
    lab.stop("logger")
    entities = read_rrd(rrd)
    for s in ("alice", "bob"):
        assert f"/lab/{s}/arm_model/joints/position/00_to_01" in entities, sorted(entities)[:20]


PLAN_AND_SCENE = """
import json, sys, zenoh
config, ns = sys.argv[1], sys.argv[2]
with zenoh.open(zenoh.Config.from_file(config)) as s:
    def call(key, request):
        for reply in s.get(key, payload=json.dumps(request), encoding=zenoh.Encoding.APPLICATION_JSON, timeout=5):
            return json.loads(reply.ok.payload.to_string()) if reply.ok is not None else {"error": reply.err.payload.to_string()}
        return None
    box = {"name": "crate", "shape": "box", "size": [0.1, 0.1, 0.1],
           "pose": {"position": {"x": 1.5, "y": 1.5, "z": 0.05}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}}}
    scene = call(f"{ns}/scene/add", box)
    plan = call(f"{ns}/plan", {"id": "acl", "position": [0.3, 0.2, 0.1]})
    print(json.dumps({"scene": scene and [o["name"] for o in scene["objects"]], "plan": plan and plan["status"]}))
"""


def test_alice_plans_and_changes_the_scene_of_her_arm_only(lab):
    """The planning keys (`plan`, `plan/goal`, `scene`, `scene/*`) are under each student's
    `lab/<s>/**`, which her rules cover: her own arm answers, bob's says nothing to her."""
    mine = lab.net.run_in("alice", sys.executable, "-c", PLAN_AND_SCENE, str(lab.configs / "alice.json5"), "lab/alice/arm_model")
    r = subprocess.run(mine, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout.splitlines()[-1]) == {"scene": ["ground", "crate"], "plan": "succeeded"}, r.stdout
    theirs = lab.net.run_in("alice", sys.executable, "-c", PLAN_AND_SCENE, str(lab.configs / "alice.json5"), "lab/bob/arm_model")
    r = subprocess.run(theirs, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout.splitlines()[-1]) == {"scene": None, "plan": None}, r.stdout
    # Bob's scene is as it was: only his floor.
    r = subprocess.run(lab.net.run_in("bob", sys.executable, "-c", PLAN_AND_SCENE.replace('"crate"', '"bobs"'),
                                      str(lab.configs / "bob.json5"), "lab/bob/arm_model"), capture_output=True, text=True, timeout=120)
    assert json.loads(r.stdout.splitlines()[-1])["scene"] == ["ground", "bobs"], r.stdout
