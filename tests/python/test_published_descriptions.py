"""A description in the form ROS 2 publishes them (examples/descriptions/gripper_arm): xacro
with load_yaml, $(find) and args, COLLADA/OBJ/STL meshes, ros2_control, a ROS 2 controller
YAML, a mimic gripper. `braco robot check` accepts it and says what it found; braco's xacro
expands it as PyPI xacro does; FK matches the closed form; the simulator, the controllers,
the gripper script and the logger all run on it unchanged."""

import json
import math
import os
import pathlib
import subprocess
import sys
import tempfile
import threading

import pytest
import zenoh

from _common import BRACO, EXAMPLES, ROOT, client_config, free_port  # noqa: E402
from conftest import launched  # noqa: E402
import braco_msgs  # noqa: E402

PKG = ROOT / "examples" / "descriptions" / "gripper_arm"
XACRO = PKG / "urdf" / "gripper_arm.urdf.xacro"
NS = "gripper_arm"


def braco(*args, ok=True, **kw):
    r = subprocess.run([BRACO, *map(str, args)], capture_output=True, text=True, timeout=120, **kw)
    assert (r.returncode == 0) == ok, r.stdout + r.stderr
    return r


def test_robot_check_accepts_it_and_sums_up_what_it_found():
    out = braco("robot", "check", XACRO).stdout
    assert "warning:" in out and "forearm.stl` is not closed: 3 edge(s)" in out, out
    assert "break the triangle inequality by 8.0 %" in out and "balanceinertia" in out, out
    assert "robot `gripper_arm`: 8 links, 7 joints (4 movable, 1 mimic)" in out, out
    assert "chain: base_link → tool0 (3 joints: joint1, joint2, joint3)" in out, out
    assert "meshes: 1 COLLADA, 1 OBJ, 1 STL" in out, out
    assert "ros2_control `GripperArmSystem` (gazebo_ros2_control/GazeboSystem)" in out, out
    assert "simulator: accepts it" in out, out


def test_strict_check_fails_on_the_warnings_a_teacher_wants_fixed():
    r = braco("robot", "check", XACRO, "--strict", ok=False)
    assert "2 problem(s) with --strict" in r.stderr, r.stdout + r.stderr


def test_a_xacro_arg_on_the_command_line_takes_the_gripper_off():
    out = braco("robot", "check", XACRO, "hand:=false").stdout
    assert "(3 movable, 0 mimic)" in out, out
    info = braco("robot", "info", XACRO, "hand:=false").stdout
    assert "finger" not in info, info


AMENT_STAND_IN = '''"""Stand-in for ROS's package index: finds packages by package.xml under ROS_PACKAGE_PATH."""
import os, pathlib, re

class PackageNotFoundError(KeyError):
    pass

def get_package_share_directory(name):
    for root in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
        for xml in pathlib.Path(root).glob("*/package.xml"):
            if re.search(r"<name>\\s*" + re.escape(name) + r"\\s*</name>", xml.read_text()):
                return str(xml.parent)
    raise PackageNotFoundError(name)
'''


def same_tree(a, b, path=""):
    """Two parsed XML trees: same elements in order, same attributes (numbers to 1e-12)."""
    import xml.etree.ElementTree as ET  # noqa: F401

    def same_value(x, y):
        tx, ty = x.split(), y.split()
        if len(tx) != len(ty):
            return False
        for u, v in zip(tx, ty):
            try:
                fu, fv = float(u), float(v)
                if not (fu == fv or abs(fu - fv) <= 1e-12 * max(abs(fu), abs(fv))):
                    return False
            except ValueError:
                if u != v:
                    return False
        return True

    here = f"{path}/{a.tag}"
    assert a.tag == b.tag, f"{here}: <{a.tag}> vs <{b.tag}>"
    assert sorted(a.attrib) == sorted(b.attrib), f"{here}: {a.attrib} vs {b.attrib}"
    for k in a.attrib:
        assert same_value(a.attrib[k], b.attrib[k]), f"{here}@{k}: {a.attrib[k]} vs {b.attrib[k]}"
    assert same_value((a.text or "").strip(), (b.text or "").strip()), f"{here}: text {a.text!r} vs {b.text!r}"
    ca, cb = list(a), list(b)
    assert len(ca) == len(cb), f"{here}: {len(ca)} children vs {len(cb)}"
    for x, y in zip(ca, cb):
        same_tree(x, y, here)


@pytest.mark.parametrize("args", [[], ["hand:=false"]])
def test_braco_expands_the_xacro_as_pypi_xacro_does(tmp_path, args):
    import xml.etree.ElementTree as ET
    (tmp_path / "ament_index_python").mkdir()
    (tmp_path / "ament_index_python" / "__init__.py").write_text("")
    (tmp_path / "ament_index_python" / "packages.py").write_text(AMENT_STAND_IN)
    env = dict(os.environ, PYTHONPATH=str(tmp_path), ROS_PACKAGE_PATH=str(PKG.parent))
    xacro = pathlib.Path(sys.executable).parent / "xacro"  # PyPI xacro's console script, in the venv
    theirs = subprocess.run([str(xacro), str(XACRO), *args], capture_output=True, text=True, env=env, timeout=60)
    assert theirs.returncode == 0, theirs.stderr
    ours = braco("robot", "urdf", XACRO, *args).stdout
    same_tree(ET.fromstring(ours), ET.fromstring(theirs.stdout))


BEYOND_XACRO_RS = """<?xml version="1.0"?>
<robot name="s" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="prefix" default=""/>
  <xacro:property name="p" value="${'' if '$(arg prefix)' == '' else '$(arg prefix)' + '_'}"/>
  <link name="${p}base"/>
  <xacro:element xacro:name="link" name="${p}tool"/>
  <joint name="${p}fix" type="fixed"><parent link="${p}base"/><child link="${p}tool"/></joint>
</robot>
"""


def test_what_xacro_rs_cannot_expand_pypi_xacro_does_and_without_it_the_error_says_so(tmp_path):
    f = tmp_path / "prefixed.urdf.xacro"
    f.write_text(BEYOND_XACRO_RS)  # string arithmetic in an expression, and xacro:element
    with_xacro = dict(os.environ, PATH=f"{pathlib.Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    out = braco("robot", "check", f, "prefix:=left", env=with_xacro).stdout
    assert "expanded by PyPI xacro" in out and "chain: left_base → left_tool" in out, out
    without = dict(os.environ, PATH="/usr/bin:/bin", BRACO_XACRO=str(tmp_path / "no-such-xacro"))
    r = braco("robot", "check", f, "prefix:=left", env=without, ok=False)
    assert "prefixed.urdf.xacro" in r.stderr and "pip install xacro==2.1.1" in r.stderr, r.stderr


def test_fk_on_the_command_line_matches_the_closed_form():
    q = [0.4, -0.3, 0.9]
    out = json.loads(braco("fk", XACRO, *q, "--json").stdout)
    r = 0.25 * math.sin(q[1]) + 0.28 * math.sin(q[1] + q[2])
    want = [r * math.cos(q[0]), r * math.sin(q[0]), 0.4 + 0.25 * math.cos(q[1]) + 0.28 * math.cos(q[1] + q[2])]
    assert out["link"] == "tool0"
    assert all(abs(a - b) < 1e-12 for a, b in zip(out["position"], want)), (out, want)


def test_ik_finds_branches_that_fk_confirms():
    target = json.loads(braco("fk", XACRO, 0.4, -0.3, 0.9, "--json").stdout)["position"]
    out = json.loads(braco("ik", XACRO, *target, "--json").stdout)
    assert out["solver"] == "geometric" and len(out["solutions"]) >= 2, out
    assert max(out["position_error"]) < 1e-6, out


def test_sim_run_writes_every_driven_joint(tmp_path):
    csv = tmp_path / "fall.csv"
    braco("sim", "run", XACRO, "--duration", "0.2", "--init", "0,0.5,0.5,0.01", "--csv", csv)
    header, *rows = csv.read_text().splitlines()
    cols = header.split(",")
    assert cols[:5] == ["time", "joint1", "joint2", "joint3", "finger_left_joint"], header
    assert len(rows) == 201 and all(math.isfinite(float(v)) for v in rows[-1].split(",")), rows[-1]


@pytest.fixture(scope="module")
def gripper_arm_running():
    """The example launch file (ROS 2 controllers, gripper), recorded by the logger."""
    rrd = pathlib.Path(tempfile.mkdtemp()) / "gripper.rrd"
    with launched(PKG / "launch" / "gripper_arm.launch.yaml", "--save", rrd) as (endpoint, launch):
        yield launch, endpoint, rrd


def script(name, *args, endpoint):
    r = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args), "--namespace", NS, "--connect", endpoint, "--no-multicast"],
                       capture_output=True, text=True, timeout=90)
    assert r.returncode == 0, r.stdout + r.stderr
    return [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]


def test_launch_reads_the_ros2_controllers_and_the_ros2_control_initial_positions(gripper_arm_running):
    launch, _, _ = gripper_arm_running
    out = launch.output
    assert "controller_manager: 5 controller(s) from" in out and "controllers.yaml" in out, out
    assert "warning:" in out and "not closed" in out, out


def test_the_gripper_script_closes_the_gripper_and_the_mimic_finger_follows(gripper_arm_running):
    _, endpoint, _ = gripper_arm_running
    [result] = script("gripper.py", 0.02, endpoint=endpoint)
    assert result["status"] == "succeeded" and abs(result["measured"][0] - 0.02) < 1e-3, result
    # joint_states carries the mimic finger after the driven joints, at its leader's value.
    got, done = {}, threading.Event()

    def on_state(sample):
        msg = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding))
        got.update(dict(zip(msg["name"], msg["position"])))
        done.set()

    with zenoh.open(client_config(endpoint)) as s:
        s.declare_subscriber(f"{NS}/joint_states", on_state)
        assert done.wait(30), "no joint_states"
    assert list(got)[-2:] == ["finger_left_joint", "finger_right_joint"], got
    assert abs(got["finger_right_joint"] - got["finger_left_joint"]) < 1e-12, got
    [opened] = script("gripper.py", 0.0, endpoint=endpoint)
    assert opened["status"] == "succeeded", opened


def test_an_fk_goal_moves_the_arm_through_the_ros2_group_controller(gripper_arm_running):
    _, endpoint, _ = gripper_arm_running
    [fk] = script("move_joints.py", 0.5, 0.3, 0.4, endpoint=endpoint)
    assert fk["status"] == "succeeded", fk
    assert all(abs(m - c) < 2e-3 for m, c in zip(fk["measured"], [0.5, 0.3, 0.4])), fk


def test_the_recording_draws_the_collada_mesh_in_its_own_colours(gripper_arm_running):
    launch, _, rrd = gripper_arm_running
    launch.stop()
    from test_logger import read_rrd
    rows = read_rrd(rrd)
    base = [e for e in rows if e.endswith("/base_link/visual_0")]
    assert base, sorted(rows)
    mesh = next(r for r in rows[base[0]] if r.get("Mesh3D:vertex_positions"))
    colors = {c for c in mesh["Mesh3D:vertex_colors"]}
    # The plinth's blue and the cap's orange, from the .dae's materials (RGBA packed as u32).
    blue, orange = (38 << 24) | (89 << 16) | (204 << 8) | 255, (242 << 24) | (128 << 16) | (26 << 8) | 255
    assert {blue, orange} <= colors, colors
    zs = [v[2] for v in mesh["Mesh3D:vertex_positions"]]
    assert abs(min(zs)) < 1e-6 and abs(max(zs) - 0.1) < 1e-6, (min(zs), max(zs))


def test_launch_and_teach_take_xacro_arguments_after_the_robot_as_robot_does():
    """`NAME:=VALUE` after the launch file (or the robot, for teach) reaches xacro: without
    the hand, the launch file's gripper controller names a joint the arm no longer has."""
    launch_file = PKG / "launch" / "gripper_arm.launch.yaml"
    for args in (["launch", launch_file, "hand:=false"], ["teach", launch_file, "hand:=false", "--port", str(free_port())]):
        r = subprocess.run([BRACO, *map(str, args), "--no-multicast", "--listen", f"tcp/127.0.0.1:{free_port()}"],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode != 0, r.stdout + r.stderr
        assert "finger_left_joint" in r.stderr and "is not a movable joint" in r.stderr, r.stdout + r.stderr
    # A word that is not NAME:=VALUE is refused, saying how to write one.
    r = subprocess.run([BRACO, "launch", str(launch_file), "hand=false", "--no-multicast"], capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "NAME:=VALUE" in r.stderr, r.stderr
