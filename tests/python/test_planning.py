"""Planning around obstacles: `braco plan` as a student's script reads it (JSON), and the
kinematics node's `plan`, `plan/goal` and scene services on a running UR5."""

import json
import subprocess
import threading

import pytest
import zenoh

from _common import BRACO, ROOT, client_config, run_example
from conftest import flags, launched  # noqa: E402
import braco_msgs  # noqa: E402

LEFT = [0.7, -1.57, 1.57, -1.57, -1.57, 0.0]
RIGHT = [-0.7, -1.57, 1.57, -1.57, -1.57, 0.0]
WALL = """# A wall in front of the UR5 (its arm reaches along -x at zero pan), as high as its wrist.
objects:
  - name: wall
    box: {size: [0.3, 0.04, 0.5]}
    xyz: [-0.45, 0.0, 0.25]
"""


def plan(*args):
    return subprocess.run([BRACO, "plan", *map(str, args)], capture_output=True, text=True, timeout=120)


def csv(q):
    return ",".join(map(str, q))


def test_a_plan_goes_around_the_wall_and_its_trajectory_keeps_the_urdf_speed_limit(tmp_path):
    scene = tmp_path / "wall.yaml"
    scene.write_text(WALL)
    r = plan("ur5", "--scene", scene, f"--from={csv(LEFT)}", f"--to={csv(RIGHT)}", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    path = out["path"]
    assert path[0] == LEFT and path[-1] == RIGHT
    assert len(path) >= 3, "the straight line goes through the wall: a path around has a waypoint"
    assert all(len(q) == 6 for q in path)
    points = out["trajectory"]["points"]
    assert points[0]["positions"] == LEFT and points[-1]["positions"] == RIGHT
    times = [p["time_from_start"] for p in points]
    assert times == sorted(times) and times[-1] == out["duration"] > 0
    # ur5.urdf: <limit velocity="3.15"/> on every joint.
    assert max(abs(v) for p in points for v in p["velocities"]) <= 3.15 + 1e-9
    assert out["joints"][0] == "shoulder_pan_joint" and out["verified_step"] == 0.002
    # The same seed, the same path.
    again = json.loads(plan("ur5", "--scene", scene, f"--from={csv(LEFT)}", f"--to={csv(RIGHT)}", "--json").stdout)
    assert again["path"] == path


def test_a_moveit_planning_scene_is_read_as_motionbenchmaker_writes_it(tmp_path):
    # MoveIt's PlanningScene YAML, in MotionBenchMaker's style: lists for positions and
    # quaternions, primitive types by name.
    scene = tmp_path / "scene0001.yaml"
    scene.write_text("""name: shelf
world:
  collision_objects:
    - id: board
      primitives:
        - type: box
          dimensions: [0.3, 0.8, 0.02]
      primitive_poses:
        - position: [0.55, 0.0, 0.45]
          orientation: [0, 0, 0, 1]
    - id: can
      primitives:
        - {type: cylinder, dimensions: [0.12, 0.03]}
      primitive_poses:
        - {position: [0.5, 0.2, 0.52], orientation: [0, 0, 0, 1]}
""")
    start = [0.0, -0.3, 0.0, -1.5, 0.0, 1.2, 0.8]
    r = plan("panda", "--scene", scene, f"--from={csv(start)}", "--to-pose", 0.5, -0.1, 0.3, "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["path"][0] == start and out["goal_branch"] is None


def test_a_start_in_collision_is_refused_naming_the_link_and_the_obstacle(tmp_path):
    scene = tmp_path / "wall.yaml"
    scene.write_text(WALL.replace("[-0.45, 0.0, 0.25]", "[-0.4, -0.1, 0.45]"))
    r = plan("ur5", "--scene", scene, f"--from={csv([0.0, -1.57, 1.57, -1.57, -1.57, 0.0])}", f"--to={csv(RIGHT)}")
    assert r.returncode != 0
    assert "the start is in collision" in r.stderr and "obstacle `wall`" in r.stderr and "link `" in r.stderr, r.stderr


def test_a_scene_with_a_typo_names_the_file_and_the_object(tmp_path):
    scene = tmp_path / "bad.yaml"
    scene.write_text("objects:\n  - name: post\n    cylinder: {radius: 0.05, lenght: 0.4}\n")
    r = plan("ur5", "--scene", scene, f"--from={csv(LEFT)}", f"--to={csv(RIGHT)}")
    assert r.returncode != 0
    assert "bad.yaml" in r.stderr and "lenght" in r.stderr, r.stderr
    scene.write_text("objects:\n  - name: post\n    cylinder: {radius: -0.05, length: 0.4}\n")
    r = plan("ur5", "--scene", scene, f"--from={csv(LEFT)}", f"--to={csv(RIGHT)}")
    assert r.returncode != 0
    assert "object 0 (`post`)" in r.stderr and "radius is -0.05" in r.stderr, r.stderr


def call(endpoint, key, request, timeout=60):
    """A service call with a JSON request: ("ok", reply) or ("err", text)."""
    with zenoh.open(client_config(endpoint)) as session:
        for reply in session.get(key, payload=json.dumps(request), encoding=zenoh.Encoding.APPLICATION_JSON, timeout=timeout):
            if reply.ok is not None:
                return "ok", json.loads(reply.ok.payload.to_string())
            return "err", reply.err.payload.to_string()
    raise AssertionError(f"no answer from {key}")


@pytest.fixture(scope="module")
def table():
    """The UR5 at its table with a box on it (config/ur5_plan.launch.yaml): the endpoint."""
    with launched(ROOT / "config" / "ur5_plan.launch.yaml") as (endpoint, _):
        yield endpoint


def test_a_students_script_moves_the_arm_around_a_crate_on_the_table(table):
    # Link frames during the motion, from the simulator's tf.
    frames, lock = [], threading.Lock()

    def on_tf(sample):
        msg = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding), "LinkPoses")
        with lock:
            frames.append({n: p["position"] for n, p in zip(msg["name"], msg["pose"])})

    with zenoh.open(client_config(table)) as session:
        session.declare_subscriber("ur5/tf", on_tf)
        r, [result] = run_example("plan_around.py", *flags(table), timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert result["status"] == "succeeded", result
    assert "the scene: ground, table, box, crate" in r.stdout
    path = result["path"]
    assert len(path) >= 3, "the straight motion crosses the crate: the plan goes around"
    assert max(abs(a - b) for a, b in zip(result["measured"], path[-1])) < 1e-3
    # No link frame ever inside the crate or the table (a frame inside is a collision for sure).
    crate = ((-0.6, -0.05, 0.2), (-0.3, 0.05, 0.54))
    table_top = ((-0.8, -0.5, 0.16), (-0.3, 0.5, 0.2))
    with lock:
        seen = list(frames)
    assert len(seen) > 50, "tf during the motion"
    for f in seen:
        for name, p in f.items():
            for lo, hi in (crate, table_top):
                inside = all(lo[k] < p[c] < hi[k] for k, c in enumerate("xyz"))
                assert not inside, f"{name} at {p} is inside an obstacle"


def test_the_plan_service_plans_without_moving_and_names_a_goal_in_collision(table):
    status, plan = call(table, "ur5/plan", {"start": [0.9, -1.2, 1.5, -1.87, -1.57, 0.0], "target": [-0.45, 0.3, 0.3], "seed": 3})
    assert status == "ok" and plan["status"] == "succeeded", plan
    assert plan["path"][0] == [0.9, -1.2, 1.5, -1.87, -1.57, 0.0] and plan["measured"] == []
    assert plan["trajectory"]["points"][-1]["positions"] == plan["path"][-1]
    status, again = call(table, "ur5/plan", {"start": [0.9, -1.2, 1.5, -1.87, -1.57, 0.0], "target": [-0.45, 0.3, 0.3], "seed": 3})
    assert again["path"] == plan["path"], "the same seed, the same path"
    # The box on the table: a tip inside it has no free IK answer.
    status, r = call(table, "ur5/plan", {"start": [0.9, -1.2, 1.5, -1.87, -1.57, 0.0], "target": [-0.5, 0.0, 0.33]})
    assert status == "ok" and r["status"] == "rejected" and "collides" in r["message"] and "`box`" in r["message"], r


def test_the_scene_services_say_what_is_wrong_by_name(table):
    status, text = call(table, "ur5/scene/add", {"name": "post", "shape": "cylinder", "size": [0.05]})
    assert status == "err" and "post" in text and "[radius, length]" in text, text
    status, text = call(table, "ur5/scene/remove", {"name": "nothing_here"})
    assert status == "err" and "nothing_here" in text and "table" in text, text
    status, scene = call(table, "ur5/scene/add", {"name": "ball", "shape": "sphere", "size": [0.05],
                                                  "pose": {"position": {"x": 0.5, "y": 0.5, "z": 0.5},
                                                           "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}}})
    assert status == "ok" and "ball" in [o["name"] for o in scene["objects"]]
    status, scene = call(table, "ur5/scene/remove", {"name": "ball"})
    assert status == "ok" and "ball" not in [o["name"] for o in scene["objects"]]


def test_the_ur5_at_rest_reaches_a_goal_whose_nearest_branch_drives_its_elbow_into_the_floor(tmp_path):
    # The UR5 at zero lies on the floor; the nearest IK branch of (0.4, 0.2, 0.3) has its elbow
    # 7 mm above it, where the simulator's ground stopped the forearm and the goal timed out
    # 36.6 mm short. Now the floor is in the scene: that branch is passed over.
    launch = tmp_path / "ur5.launch.yaml"
    launch.write_text("robot: ur5\nnodes:\n  - {name: sim, node: sim, params: {mode: realtime}}\n"
                      "  - {name: controller_manager, node: controller_manager}\n  - {name: kinematics, node: kinematics}\n")
    with launched(launch) as (endpoint, _):
        r, [result] = run_example("move_to.py", 0.4, 0.2, 0.3, "--namespace", "ur5", "--timeout", "60", *flags(endpoint))
    assert r.returncode == 0 and result["status"] == "succeeded", r.stdout + r.stderr
    assert result["position_error"] < 1e-3


def test_the_scene_and_the_plan_are_in_the_recording(tmp_path):
    from test_logger import read_rrd

    rrd_file = tmp_path / "plan.rrd"
    with launched(ROOT / "config" / "ur5_plan.launch.yaml", "--save", rrd_file) as (endpoint, launch):
        r, [result] = run_example("plan_around.py", *flags(endpoint), timeout=120)
        assert r.returncode == 0 and result["status"] == "succeeded", r.stdout + r.stderr
        assert launch.stop() == 0, launch.output
    rrd = read_rrd(rrd_file)
    for name, size in (("table", [0.25, 0.5, 0.02]), ("box", [0.06, 0.06, 0.125]), ("crate", [0.15, 0.05, 0.17])):
        halves = [row["Boxes3D:half_sizes"] for row in rrd.get(f"/ur5/scene/{name}", []) if row.get("Boxes3D:half_sizes")]
        assert halves, f"/ur5/scene/{name} is not drawn: {sorted(e for e in rrd if 'scene' in e)}"
        assert all(abs(a - b) < 1e-6 for a, b in zip(halves[-1][0], size)), halves[-1]
    texts = [t for row in rrd.get("/ur5/log", []) for t in (row.get("TextLog:text") or [])]
    # The goal came seconds before the motion ended (the result may still be on its way when
    # the launch stops).
    assert any(t.startswith(f"plan goal `{result['id']}`") for t in texts), texts[-5:]
