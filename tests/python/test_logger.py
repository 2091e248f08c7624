"""The paper's stage 5: `braco launch --save FILE.rrd` records the arm, its path and its
plots; the file, read back with rerun-sdk, holds what was published on Zenoh."""

import math
import os
import pathlib
import subprocess
import sys
import tempfile
import threading
import time

import pyarrow as pa
import pytest
import zenoh
from rerun.experimental import RrdReader

from _common import BRACO, EXAMPLES, Process, client_config, free_port  # noqa: E402
from conftest import flags as conftest_flags, launched  # noqa: E402
import braco_msgs  # noqa: E402

NS = "arm_model"
JOINTS = ["base_to_00", "00_to_01", "01_to_02"]


def read_rrd(path):
    """{entity: [row, ...]}, each row a {column: value} dict; `sim_time` in seconds."""
    out = {}
    for chunk in RrdReader(str(path)).stream():
        rb = chunk.to_record_batch()
        cols = {}
        for name in rb.schema.names:
            if name in ("rerun.controls.RowId", "log_time", "log_tick"):
                continue
            col = rb.column(name)
            if name == "sim_time":
                col = col.cast(pa.int64())
                cols[name] = [None if v is None else v / 1e9 for v in col.to_pylist()]
            else:
                cols[name] = col.to_pylist()
        rows = [dict(zip(cols, values)) for values in zip(*cols.values())] if cols else []
        if chunk.is_static:
            for r in rows:
                r["static"] = True
        out.setdefault(chunk.entity_path, []).extend(rows)
    return out


class Recorder:
    """What the test sees on Zenoh while the logger records: joint_states and tf by stamp."""

    def __init__(self, flags_endpoint):
        self.session = zenoh.open(client_config(flags_endpoint))
        self.joint_states, self.tf, self.lock = {}, {}, threading.Lock()
        self.subs = [
            self.session.declare_subscriber(f"{NS}/joint_states", lambda s: self._keep(self.joint_states, s)),
            self.session.declare_subscriber(f"{NS}/tf", lambda s: self._keep(self.tf, s)),
        ]

    def _keep(self, into, sample):
        msg = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding))
        with self.lock:
            into[round(msg["stamp"], 6)] = msg

    def close(self):
        for s in self.subs:
            s.undeclare()
        self.session.close()


@pytest.fixture(scope="module")
def recording():
    tmp = pathlib.Path(tempfile.mkdtemp())
    rrd = tmp / "demo.rrd"
    with launched("--save", rrd) as (endpoint, launch):
        flags = conftest_flags(endpoint)
        seen = Recorder(endpoint)
        # A motion, so that the path and the plots have something to show.
        r = subprocess.run([sys.executable, str(EXAMPLES / "move_joints.py"), "0.4", "0.6", "0.3", *flags],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stdout + r.stderr
        # IK goals, one along a straight line: their results come from the kinematics node,
        # stamped with its own latest joint state.
        for goal in (["1.0", "-0.3", "2.0"], ["1.0", "0.3", "2.0", "--cartesian"]):
            r = subprocess.run([sys.executable, str(EXAMPLES / "move_to.py"), *goal, *flags], capture_output=True, text=True, timeout=60)
            assert r.returncode == 0, r.stdout + r.stderr
        # Garbage on a topic the logger reads: it must report it and go on.
        with zenoh.open(client_config(endpoint)) as s:
            s.put(f"{NS}/tf", b"\x00\xffnot a message", encoding="application/postcard;LinkPoses")
            launch.wait_for("logger: dropped a message on `arm_model/tf`")
        seen.close()
        code = launch.stop()
        out = launch.output
        assert code == 0, out
    yield read_rrd(rrd), seen, out, rrd
    os.remove(rrd)


def test_the_file_is_complete_after_ctrl_c_and_rerun_verifies_it(recording):
    _, _, out, rrd = recording
    assert "closing the recording" in out
    home = tempfile.mkdtemp()  # the rerun CLI writes analytics under $HOME on first run
    r = subprocess.run([sys.executable, "-m", "rerun", "rrd", "verify", str(rrd)], capture_output=True, text=True,
                       timeout=120, env={**os.environ, "HOME": home})
    assert r.returncode == 0, r.stdout + r.stderr


def test_the_robot_is_an_entity_tree_that_mirrors_the_urdf_with_its_meshes(recording):
    rrd, _, _, _ = recording
    links = [e for e in rrd if e.startswith(f"/{NS}/robot/") and "/visual_" not in e]
    # arm_model: world → base_link → link_00 → link_01 → link_02 (and its tip), nested.
    deepest = max(links, key=lambda e: e.count("/"))
    assert deepest.count("/") >= 6, links
    meshes = [e for e, rows in rrd.items() if "/visual_" in e and any("Mesh3D:vertex_positions" in r for r in rows)]
    assert len(meshes) >= 3, meshes
    boxes = [e for e, rows in rrd.items() if "/visual_" in e and any("Boxes3D:half_sizes" in r for r in rows)]
    assert boxes, "the base box is missing"
    assert all(r.get("static") for e in meshes for r in rrd[e] if "Mesh3D:vertex_positions" in r)


def test_link_transforms_match_the_published_tf(recording):
    rrd, seen, _, _ = recording
    # The tip link's transform relative to its parent, at a stamp the test saw on P/tf.
    tf = seen.tf
    assert tf, "the test saw no tf"
    stamp, msg = sorted(tf.items())[len(tf) // 2]
    poses = dict(zip(msg["name"], msg["pose"]))
    checked = 0
    for entity, rows in rrd.items():
        if not entity.startswith(f"/{NS}/robot/") or "/visual_" in entity:
            continue
        parts = entity.split("/")
        link, parent = parts[-1], parts[-2]
        if link not in poses or parent not in poses:
            continue
        at = [r for r in rows if r.get("sim_time") is not None and abs(r["sim_time"] - stamp) < 1e-6 and r.get("Transform3D:translation")]
        assert at, f"{entity}: no transform at sim_time {stamp}"
        got = at[-1]["Transform3D:translation"][0]
        want = relative(poses[parent], poses[link])
        assert all(abs(g - w) < 1e-5 for g, w in zip(got, want)), (entity, got, want)
        checked += 1
    assert checked >= 3


def relative(parent, child):
    """The child's position in the parent's frame (parent⁻¹ · child), from two Pose dicts."""
    q = parent["orientation"]
    d = [child["position"][k] - parent["position"][k] for k in "xyz"]
    # Rotate d by the conjugate of q.
    x, y, z, w = -q["x"], -q["y"], -q["z"], q["w"]
    t = [2 * (y * d[2] - z * d[1]), 2 * (z * d[0] - x * d[2]), 2 * (x * d[1] - y * d[0])]
    return [d[0] + w * t[0] + (y * t[2] - z * t[1]), d[1] + w * t[1] + (z * t[0] - x * t[2]), d[2] + w * t[2] + (x * t[1] - y * t[0])]


def test_joint_plots_hold_the_published_joint_states(recording):
    rrd, seen, _, _ = recording
    states = seen.joint_states
    assert len(states) > 50
    for i, joint in enumerate(JOINTS):
        rows = {round(r["sim_time"], 6): r["Scalars:scalars"][0] for r in rrd[f"/{NS}/joints/position/{joint}"]}
        common = [t for t in states if t in rows]
        assert len(common) > 50, f"{joint}: only {len(common)} common stamps"
        for t in common:
            assert abs(rows[t] - states[t]["position"][i]) < 1e-12, (joint, t)
    # The goal (0.4, 0.6, 0.3) shows in the setpoint plots.
    setpoints = [r["Scalars:scalars"][0] for r in rrd[f"/{NS}/joints/setpoint/00_to_01"]]
    assert any(abs(v - 0.6) < 1e-9 for v in setpoints)
    assert rrd[f"/{NS}/joints/effort/00_to_01"]


def test_the_end_effector_path_the_goal_and_the_result_are_drawn(recording):
    rrd, _, _, _ = recording
    strips = [r["LineStrips3D:strips"] for r in rrd[f"/{NS}/ee/path"] if r.get("LineStrips3D:strips")]
    assert strips and len(strips[-1][0]) > 10, "the path has too few points"
    assert any(r.get("Points3D:positions") for r in rrd[f"/{NS}/ee/goal"])
    assert any(r.get("Points3D:positions") for r in rrd[f"/{NS}/ee/reached"])
    texts = [t for r in rrd[f"/{NS}/log"] for t in (r.get("TextLog:text") or [])]
    assert any("FK result" in t and "Succeeded" in t for t in texts), texts
    assert any("step response of joint2_position_controller" in t for t in texts), texts


def test_the_log_is_in_order_on_the_timeline_and_rerun_does_not_warn(recording):
    rrd, _, out, _ = recording
    times = [r["sim_time"] for r in rrd[f"/{NS}/log"] if r.get("TextLog:text") and r.get("sim_time") is not None]
    assert len(times) >= 3, times
    assert times == sorted(times), times
    assert "out-of-order" not in out, out


def test_garbage_on_a_topic_is_reported_in_the_log_and_the_logger_goes_on(recording):
    rrd, _, _, _ = recording
    texts = [t for r in rrd[f"/{NS}/log"] for t in (r.get("TextLog:text") or [])]
    assert any("dropped a message on `arm_model/tf`" in t for t in texts), texts


def test_the_viewer_opens_with_the_braco_layout(recording):
    _, _, _, rrd = recording
    blueprints = RrdReader(str(rrd)).blueprints()
    assert blueprints, "no layout in the file"
    names = set()
    for chunk in RrdReader(str(rrd)).stream(store=blueprints[0]):
        rb = chunk.to_record_batch()
        for col in rb.schema.names:
            if col.endswith(":display_name") or col.endswith("name"):
                for v in rb.column(col).to_pylist():
                    names.update(v if isinstance(v, list) else [v])
    assert "arm" in names and "joint positions and setpoints (rad, m)" in names, names


def test_the_3d_view_shows_the_arm_its_path_the_scene_and_plans(recording):
    _, _, _, rrd = recording
    blueprint = RrdReader(str(rrd)).blueprints()[0]
    queries = set()
    for chunk in RrdReader(str(rrd)).stream(store=blueprint):
        rb = chunk.to_record_batch()
        for col in rb.schema.names:
            if col.endswith("ViewContents:query"):
                for v in rb.column(col).to_pylist():
                    queries.update(v if isinstance(v, list) else [v])
    want = {f"/{NS}/{what}/**" for what in ("robot", "ee", "scene", "plan")}
    assert want <= queries, f"the 3D view's contents: {sorted(queries)}"


def test_the_3d_view_opens_on_the_whole_arm_not_on_its_base(recording):
    """The layout sets the 3D view's eye: every link the test saw on P/tf before the arm moved
    is inside the view (the narrowest view framed: the teach page's, ±17.3° from its axis
    across), and the arm is not a speck in it."""
    _, seen, _, rrd = recording
    blueprint = RrdReader(str(rrd)).blueprints()[0]
    eye = {}
    for chunk in RrdReader(str(rrd)).stream(store=blueprint):
        if not chunk.entity_path.endswith("/EyeControls3D"):
            continue
        rb = chunk.to_record_batch()
        for col in rb.schema.names:
            for key in ("position", "look_target", "kind"):
                if col.endswith(f"EyeControls3D:{key}"):
                    eye[key] = rb.column(col).to_pylist()[-1]
    assert "position" in eye and "look_target" in eye, f"the 3D view has no eye in the layout: {eye}"
    position, target = eye["position"][0], eye["look_target"][0]
    stamp, msg = min(seen.tf.items())
    axis = unit([t - p for t, p in zip(target, position)])
    angles = {}
    for name, pose in zip(msg["name"], msg["pose"]):
        to = unit([pose["position"][k] - p for k, p in zip("xyz", position)])
        angles[name] = math.degrees(math.acos(max(-1.0, min(1.0, sum(a * b for a, b in zip(axis, to))))))
    half = math.degrees(math.atan(math.tan(math.radians(27.5)) * 0.6))
    assert max(angles.values()) < half, f"links outside the view (±{half:.1f}°) at sim_time {stamp}: {angles}"
    assert max(angles.values()) > half / 4, f"the arm is a speck in the view: {angles}"


def unit(v):
    n = math.sqrt(sum(x * x for x in v))
    return [x / n for x in v]


def test_a_viewer_that_is_not_there_yet_gets_the_robot_and_the_plots_once_it_comes():
    """`--connect rerun+http://…` with no viewer: the demo goes on, says so, and retries; a
    viewer started later (here rerun's own headless receiver, saving what it gets) receives
    the robot's meshes and the live plots."""
    zport, vport = free_port(), free_port()
    tmp = pathlib.Path(tempfile.mkdtemp())
    url = f"rerun+http://127.0.0.1:{vport}/proxy"
    endpoint = f"tcp/127.0.0.1:{zport}"
    with Process([BRACO, "launch", "--connect", url, "--listen", endpoint, "--no-multicast"], name="braco launch") as demo:
        demo.wait_for("no rerun viewer at")
        demo.wait_for("Ctrl-C stops.")
        env = {**os.environ, "HOME": str(tmp)}  # the rerun CLI writes analytics under $HOME
        with Process([sys.executable, "-m", "rerun", "--port", vport, "--save", tmp / "late.rrd"], env=env, name="rerun receiver") as viewer:
            demo.wait_for("connected to the viewer")
            # A second of live plots after the viewer came: 50 joint_states messages.
            count, enough = [0], threading.Event()

            def on_state(_sample):
                count[0] += 1
                if count[0] >= 50:
                    enough.set()

            with zenoh.open(client_config(endpoint)) as s:
                s.declare_subscriber(f"{NS}/joint_states", on_state)
                assert enough.wait(60), f"only {count[0]} joint_states after the viewer came"
            demo.stop()  # Ctrl-C: the logger flushes what it has to the viewer
            # The receiver writes its file as it stops; a loaded machine may take its time.
            viewer.stop(grace=60)
        out = demo.output
    assert "no rerun viewer at" in out and "connected to the viewer" in out, out
    rrd = read_rrd(tmp / "late.rrd")
    assert any(any("Mesh3D:vertex_positions" in r for r in rows) for e, rows in rrd.items()), sorted(rrd)
    assert rrd.get(f"/{NS}/joints/position/00_to_01"), sorted(rrd)


def test_spawn_without_the_viewer_installed_says_how_to_install_it_and_the_arm_runs_on():
    env = {**os.environ, "PATH": "/nonexistent"}  # no `rerun` program to start
    with launched("--spawn", env=env) as (endpoint, demo):
        count, enough = [0], threading.Event()

        def on_state(_sample):
            count[0] += 1
            if count[0] > 20:
                enough.set()

        with zenoh.open(client_config(endpoint)) as s:
            s.declare_subscriber(f"{NS}/joint_states", on_state)
            assert enough.wait(60), f"the arm did not run without a viewer: {count[0]} joint_states"
        code = demo.stop()
    out = demo.output
    assert code == 0, out
    assert "cannot start the rerun viewer" in out and "pip install rerun-sdk==0.36.3" in out, out
