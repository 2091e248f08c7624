"""A student's own arm, from nothing to driven, as robots/README.md tells it: a ROS-style
package with xacro macros and an STL mesh, the mesh's inertia from `braco robot inertia`,
`braco robot check`, a ROS controller YAML, `braco launch`, and the example scripts. The
mistakes a student makes get messages that name the file, the line and the fix."""

import json
import os
import re
import struct
import subprocess
import sys
import threading
import urllib.request

import pytest
import zenoh

from _common import BRACO, EXAMPLES, Process, client_config, free_port  # noqa: E402
import braco_msgs  # noqa: E402
from conftest import flags, launched as braco_launch  # noqa: E402

MACROS = """<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- A solid box link: the inertia of a uniform box about its centre. -->
  <xacro:macro name="box_link" params="name x y z mass">
    <link name="${name}">
      <visual><origin xyz="0 0 ${z/2}"/><geometry><box size="${x} ${y} ${z}"/></geometry></visual>
      <inertial>
        <origin xyz="0 0 ${z/2}"/>
        <mass value="${mass}"/>
        <inertia ixx="${mass*(y*y+z*z)/12}" ixy="0" ixz="0" iyy="${mass*(x*x+z*z)/12}" iyz="0" izz="${mass*(x*x+y*y)/12}"/>
      </inertial>
    </link>
  </xacro:macro>
  <xacro:macro name="revolute" params="name parent child axis z lower:=${-pi} upper:=${pi}">
    <joint name="${name}" type="revolute">
      <parent link="${parent}"/><child link="${child}"/>
      <origin xyz="0 0 ${z}"/><axis xyz="${axis}"/>
      <limit lower="${lower}" upper="${upper}" effort="100" velocity="2"/>
      <dynamics damping="0.1"/>
    </joint>
    <transmission name="${name}_trans">
      <type>transmission_interface/SimpleTransmission</type>
      <joint name="${name}"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
      <actuator name="${name}_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
    </transmission>
  </xacro:macro>
</robot>
"""

ARM = """<?xml version="1.0"?>
<robot name="student_arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:include filename="$(find student_arm)/urdf/macros.xacro"/>
  <xacro:property name="upper_arm" value="0.4"/>
  <xacro:box_link name="base_link" x="0.3" y="0.3" z="0.1" mass="20"/>
  <xacro:box_link name="turret" x="0.2" y="0.2" z="0.2" mass="5"/>
  <xacro:box_link name="upper_arm" x="0.05" y="0.05" z="${upper_arm}" mass="1.5"/>
  <link name="forearm">
    <visual><geometry><mesh filename="package://student_arm/meshes/forearm.stl" scale="0.001 0.001 0.001"/></geometry></visual>
    INERTIAL
  </link>
  <link name="tool"/>
  <xacro:revolute name="waist" parent="base_link" child="turret" axis="0 0 1" z="0.1"/>
  <xacro:revolute name="shoulder" parent="turret" child="upper_arm" axis="0 1 0" z="0.2" lower="-1.6" upper="1.6"/>
  <xacro:revolute name="elbow" parent="upper_arm" child="forearm" axis="0 1 0" z="${upper_arm}" lower="-2.5" upper="2.5"/>
  <joint name="tool_joint" type="fixed">
    <parent link="forearm"/><child link="tool"/><origin xyz="0 0 0.3"/>
  </joint>
</robot>
"""

# Gains for about 1.5 kg links on 0.3-0.4 m arms, with gravity compensation.
CONTROL = """student_arm:
  joint_state_controller:
    type: joint_state_controller/JointStateController
    publish_rate: 50
  waist_position_controller:
    type: effort_controllers/JointPositionController
    joint: waist
    pid: {p: 100.0, i: 0.0, d: 10.0}
    gravity_compensation: true
  shoulder_position_controller:
    type: effort_controllers/JointPositionController
    joint: shoulder
    pid: {p: 200.0, i: 0.0, d: 20.0}
    gravity_compensation: true
  elbow_position_controller:
    type: effort_controllers/JointPositionController
    joint: elbow
    pid: {p: 100.0, i: 0.0, d: 10.0}
    gravity_compensation: true
"""

LAUNCH = """robot: robots/student_arm/urdf/student_arm.urdf.xacro
nodes:
  - name: sim
    node: sim
    params: {mode: realtime, initial: [0.0, 0.3, 0.6]}
  - name: controller_manager
    node: controller_manager
    params: {controllers: CONTROLS}
  - name: kinematics
    node: kinematics
"""


def box_stl(lx, ly, lz):
    """A closed binary STL box, centred in x and y, from z = 0 to lz, outward normals."""
    corner = lambda i, j, k: ((i - 0.5) * lx, (j - 0.5) * ly, k * lz)  # noqa: E731
    quads = [((0, 0, 0), (0, 1, 0), (0, 1, 1), (0, 0, 1)), ((1, 0, 0), (1, 0, 1), (1, 1, 1), (1, 1, 0)),
             ((0, 0, 0), (0, 0, 1), (1, 0, 1), (1, 0, 0)), ((0, 1, 0), (1, 1, 0), (1, 1, 1), (0, 1, 1)),
             ((0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)), ((0, 0, 1), (0, 1, 1), (1, 1, 1), (1, 0, 1))]
    tris = []
    for q in quads:
        a, b, c, d = (corner(*k) for k in q)
        tris += [(a, b, c), (a, c, d)]
    out = bytearray(b"forearm".ljust(80, b" ")) + struct.pack("<I", len(tris))
    for t in tris:
        out += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *p) for p in t) + b"\0\0"
    return bytes(out)


def braco(*args, env, cwd, ok=True):
    r = subprocess.run([BRACO, *map(str, args)], capture_output=True, text=True, env=env, cwd=cwd, timeout=60)
    assert (r.returncode == 0) == ok, r.stdout + r.stderr
    return r


@pytest.fixture(scope="module")
def package(tmp_path_factory):
    """The student's folder: robots/student_arm (package.xml, urdf/, meshes/), the controller
    YAML and the launch file; and the environment that puts robots/ on the search path."""
    root = tmp_path_factory.mktemp("student")
    pkg = root / "robots" / "student_arm"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    (pkg / "package.xml").write_text("<package format=\"2\"><name>student_arm</name><version>0.1.0</version>"
                                     "<description>a student's arm</description><maintainer email=\"s@example.com\">s</maintainer>"
                                     "<license>MIT</license></package>\n")
    (pkg / "meshes" / "forearm.stl").write_bytes(box_stl(40, 40, 300))  # millimetres
    env = dict(os.environ, BRACO_ROBOT_PATH=str(root / "robots"))
    # The mesh link's inertia as the README says: aluminium, a mesh in millimetres.
    inertial = braco("robot", "inertia", pkg / "meshes" / "forearm.stl", "--density", 2700, "--scale", 0.001, env=env, cwd=root).stdout
    (pkg / "urdf" / "macros.xacro").write_text(MACROS)
    (pkg / "urdf" / "student_arm.urdf.xacro").write_text(ARM.replace("INERTIAL", inertial))
    (root / "student_arm_control.yaml").write_text(CONTROL)
    (root / "student_arm.launch.yaml").write_text(LAUNCH.replace("CONTROLS", "student_arm_control.yaml"))
    return root, env, inertial


def test_the_mesh_inertia_is_that_of_a_40_by_40_by_300_mm_aluminium_bar(package):
    _, _, inertial = package
    mass = float(re.search(r'<mass value="([^"]+)"', inertial).group(1))
    assert abs(mass - 2700 * 0.04 * 0.04 * 0.3) < 1e-6, inertial
    ixx = float(re.search(r'ixx="([^"]+)"', inertial).group(1))
    assert abs(ixx - mass * (0.04 ** 2 + 0.3 ** 2) / 12) < 1e-9, inertial
    assert 'xyz="-0.000000 -0.000000 0.150000"' in inertial or 'xyz="0.000000 0.000000 0.150000"' in inertial, inertial


def test_robot_check_accepts_the_package_and_info_lists_its_joints_in_chain_order(package):
    root, env, _ = package
    r = braco("robot", "check", "robots/student_arm/urdf/student_arm.urdf.xacro", env=env, cwd=root)
    assert "robot `student_arm`: 5 links, 4 joints (3 movable, 0 mimic)" in r.stdout, r.stdout
    assert "chain: base_link → tool (3 joints: waist, shoulder, elbow)" in r.stdout, r.stdout
    assert "warnings: 0" in r.stdout and "simulator: accepts it" in r.stdout, r.stdout
    info = braco("robot", "info", "robots/student_arm/urdf/student_arm.urdf.xacro", env=env, cwd=root).stdout
    order = [info.index(f"\n  {j} ") for j in ("waist", "shoulder", "elbow")]
    assert order == sorted(order), info


def test_a_double_dash_in_an_xml_comment_names_the_line(package, tmp_path):
    root, env, _ = package
    bad = tmp_path / "bad.urdf.xacro"
    text = ARM.replace("INERTIAL", "<!-- braco robot inertia --density 2700 -->")
    bad.write_text(text)
    r = braco("robot", "check", bad, env=env, cwd=root, ok=False)
    line = text.splitlines().index(next(l for l in text.splitlines() if "--density" in l)) + 1
    assert f"{line}:" in r.stderr and "bad.urdf.xacro" in r.stderr, r.stderr


@pytest.fixture(scope="module")
def launched(package):
    root, env, _ = package
    assert not (root.parent / "robots").exists()
    # From another folder: the launch file's paths are relative to the file.
    with braco_launch(root / "student_arm.launch.yaml", env=env, cwd=root.parent) as (endpoint, launch):
        yield launch.output, flags(endpoint)


def script(name, *args, flags):
    r = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args), "--namespace", "student_arm", *flags],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
    return [json.loads(line) for line in r.stdout.splitlines() if line.startswith("{")]


def test_launch_hints_name_this_arms_controllers_and_a_target_it_can_reach(launched):
    out, _ = launched
    assert "running 3 node(s) in namespace student_arm" in out, out
    assert "braco topic pub student_arm/waist_position_controller/command" in out, out
    assert "joint2_position_controller" not in out, out


def test_the_arm_follows_an_fk_goal_and_the_ik_goal_that_launch_suggests(launched):
    out, flags = launched
    [fk] = script("move_joints.py", 0.5, 0.3, -0.6, flags=flags)
    assert fk["status"] == "succeeded", fk
    assert all(abs(m - c) < 2e-3 for m, c in zip(fk["measured"], [0.5, 0.3, -0.6])), fk
    target = re.search(r"move_to\.py ([-\d.]+) ([-\d.]+) ([-\d.]+) --namespace student_arm", out).groups()
    [ik] = script("move_to.py", *target, flags=flags)
    assert ik["status"] == "succeeded", ik
    assert ik["position_error"] < 1e-3, ik
    reached = ik["reached"]["position"]
    assert all(abs(reached[k] - float(v)) < 2e-3 for k, v in zip("xyz", target)), (reached, target)


def test_a_misspelt_joint_in_the_controller_yaml_names_the_line_and_the_real_joints(package, tmp_path):
    root, env, _ = package
    (tmp_path / "typo_control.yaml").write_text(CONTROL.replace("joint: shoulder", "joint: sholder"))
    (tmp_path / "typo.launch.yaml").write_text(LAUNCH.replace("CONTROLS", "typo_control.yaml")
                                               .replace("robots/student_arm", str(root / "robots" / "student_arm")))
    r = braco("launch", "typo.launch.yaml", "--no-multicast", env=env, cwd=tmp_path, ok=False)
    line = CONTROL.splitlines().index("    joint: shoulder") + 1
    assert f"typo_control.yaml:{line}" in r.stderr, r.stderr
    assert "`sholder` is not a movable joint of robot `student_arm`; its joints are: waist, shoulder, elbow" in r.stderr, r.stderr
    assert "node `controller_manager` cannot start" in r.stderr, r.stderr
    assert "Zenoh" not in r.stderr, r.stderr


def test_a_controller_manager_without_a_yaml_takes_braco_s_defaults_and_says_how_to_give_one(package, tmp_path):
    root, env, _ = package
    (tmp_path / "bare.launch.yaml").write_text(
        f"robot: {root / 'robots/student_arm/urdf/student_arm.urdf.xacro'}\nnodes:\n  - name: controller_manager\n    node: controller_manager\n")
    with braco_launch("bare.launch.yaml", env=env, cwd=tmp_path) as (_, launch):
        out = launch.output
    assert "robot `student_arm` has no built-in controllers and none were given: braco's defaults" in out, out
    assert "params: {controllers: student_arm_control.yaml}" in out, out
    # One position controller per movable joint, and joint_states.
    assert re.search(r"controller_manager: 4 controller\(s\) from braco's defaults for `student_arm`", out), out


def test_braco_run_says_how_to_give_controllers_on_the_command_line(package):
    root, env, _ = package
    with Process([BRACO, "run", "controller_manager", "--robot", "robots/student_arm/urdf/student_arm.urdf.xacro", "--no-multicast",
                  "--listen", f"tcp/127.0.0.1:{free_port()}"], env=env, cwd=root, name="braco run") as bare:
        bare.wait_for("Ctrl-C stops.")
        assert "robot `student_arm` has no built-in controllers and none were given: braco's defaults" in bare.output, bare.output
        assert """--params '{"controllers": "student_arm_control.yaml"}'""" in bare.output, bare.output
    with Process([BRACO, "run", "controller_manager", "--robot", "robots/student_arm/urdf/student_arm.urdf.xacro", "--no-multicast",
                  "--params", '{"controllers": "student_arm_control.yaml"}'], env=env, cwd=root, name="braco run") as ok:
        ok.wait_for("Ctrl-C stops.")
        assert re.search(r"controller_manager: 4 controller\(s\) from \S*student_arm_control\.yaml", ok.output), ok.output


def test_without_position_controllers_launch_does_not_suggest_goals_nothing_would_carry_out(package, tmp_path):
    root, env, _ = package
    (tmp_path / "kinematics_only.launch.yaml").write_text(
        f"robot: {root / 'robots/student_arm/urdf/student_arm.urdf.xacro'}\nnodes:\n  - name: sim\n    node: sim\n  - name: kinematics\n    node: kinematics\n")
    with braco_launch("kinematics_only.launch.yaml", env=env, cwd=tmp_path) as (_, proc):
        out = proc.output
        assert "kinematics: no position controller for every joint, so fk/goal and ik/goal are off" in out, out
        assert "student_arm/fk/compute" in out, out
        assert "move_to.py" not in out and "move_joints.py" not in out and "/command" not in out, out


def test_teach_opens_a_description_with_no_controller_file_and_a_slider_moves_its_arm(package):
    """`braco teach` on the student's own xacro, with no controller file: braco's default
    position controllers drive every joint, and the page's slider (its POST /api/joint) moves
    the arm, as joint_states show."""
    root, env, _ = package
    zport, port = free_port(), free_port()
    xacro = root / "robots/student_arm/urdf/student_arm.urdf.xacro"
    with Process([BRACO, "teach", xacro, "--port", port, "--listen", f"tcp/127.0.0.1:{zport}", "--no-multicast", "--token", "t0"], env=env,
                 cwd=root, name="braco teach") as teach:
        teach.wait_for("Ctrl-C stops.")
        auth = {"Authorization": "token t0"}
        robot = json.loads(urllib.request.urlopen(urllib.request.Request(f"http://127.0.0.1:{port}/api/robot", headers=auth), timeout=30).read())
        assert [j["controller"] for j in robot["joints"]] == ["waist_position_controller", "shoulder_position_controller",
                                                             "elbow_position_controller"], robot["joints"]
        reached = threading.Event()
        with zenoh.open(client_config(f"tcp/127.0.0.1:{zport}")) as s:
            def on_state(sample):
                js = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding))
                if abs(js["position"][js["name"].index("shoulder")] - 0.4) < 0.01:
                    reached.set()
            sub = s.declare_subscriber("student_arm/joint_states", on_state)
            request = urllib.request.Request(f"http://127.0.0.1:{port}/api/joint", data=json.dumps({"name": "shoulder", "position": 0.4}).encode(),
                                             headers={"Content-Type": "application/json", **auth}, method="POST")
            assert urllib.request.urlopen(request, timeout=30).status == 200
            assert reached.wait(60), "the shoulder did not reach 0.4 rad within 60 s"
            sub.undeclare()
