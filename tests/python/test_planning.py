"""`braco plan`: a path around a scene's obstacles, as a student's script reads it (JSON)."""

import json
import subprocess

from _common import BRACO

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
