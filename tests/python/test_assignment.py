"""The course's assignment, from an empty file to a grade: `braco new node` writes a
student's FK or IK node, `braco grade` checks it against braco's kinematics. A correct
solution scores 100 %; each deliberately wrong one is caught under the problem that names
its bug (a flipped sign, degrees, a missing elbow branch, an unreachable target answered, a
node that hangs, garbage, a crash, the wrong namespace)."""

import json
import os
import pathlib
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from _common import BRACO, EXAMPLES, Process, build_student_crate, free_port

PYTHON = sys.executable

# arm_model's geometry as a student derives it (robots/descriptions/arm_model): the first joint turns
# about z at the floor, the shoulder is 1.4 m up, the links are 1.0 m and 0.8 m long, and at
# q = 0 the arm points straight up. braco's DH base and tool frames (`braco fk --steps`).
FK_BODY = '''
    import math

    def dh(theta, d, a, alpha):
        ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
        return [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]]

    def mul(a, b):
        return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]

    q = [SLIP(v) for v in q]
    base = [[-1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    tool = [[0, 0, 1, 0], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 1]]
    t = mul(base, dh(q[0], 1.4, 0.0, math.pi / 2))
    t = mul(t, dh(SIGN * q[1] + math.pi / 2, 0.0, 1.0, 0.0))
    return mul(mul(t, dh(q[2], 0.0, 0.8, 0.0)), tool)
'''

IK_BODY = '''
    import math

    L2, L3, SHOULDER = 1.0, 0.8, 1.4
    x, y, z = position
    h = z - SHOULDER
    lower, upper = [-3.14, -1.57, -2.6], [3.14, 1.57, 2.6]
    out = []
    for front in (True, False):
        q1 = math.atan2(y, x) if front else math.atan2(y, x) + math.pi
        q1 = math.atan2(math.sin(q1), math.cos(q1))
        r = math.hypot(x, y) if front else -math.hypot(x, y)
        c3 = (r * r + h * h - L2 * L2 - L3 * L3) / (2 * L2 * L3)
        if CLAMP:
            c3 = max(-1.0, min(1.0, c3))
        if abs(c3) > 1 + 1e-12:
            return []  # beyond the reach (or inside the hole at the shoulder)
        c3 = max(-1.0, min(1.0, c3))
        for elbow in ELBOWS:
            q3 = elbow * math.acos(c3)
            q2 = math.atan2(r, h) - math.atan2(L3 * math.sin(q3), L2 + L3 * math.cos(q3))
            q = [q1, q2, q3]
            if all(lo - 1e-9 <= v <= hi + 1e-9 for v, lo, hi in zip(q, lower, upper)):
                out.append(q)
    return out
'''


def fk_solution(sign=1, slip="float"):
    return FK_BODY.replace("SIGN", str(sign)).replace("SLIP", slip)


def ik_solution(elbows=(1, -1), clamp=False):
    return IK_BODY.replace("ELBOWS", repr(tuple(elbows))).replace("CLAMP", str(clamp))


def new_node(tmp_path, kind, body=None, name=None, lang="python"):
    """`braco new node`, then the student's function body put in place of the stub."""
    name = name or f"my_{kind}"
    out = subprocess.run([BRACO, "new", "node", name, "--kind", kind, "--lang", lang, "--dir", str(tmp_path)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    folder = tmp_path / name
    if body is not None:
        script = folder / f"{kind}_node.py"
        text = script.read_text()
        assert "    raise NotImplementedError\n" in text
        script.write_text(text.replace("    raise NotImplementedError\n", body))
    return folder


def grade(kind, command, *flags, cases=8, seed=3, timeout=600):
    """`braco grade KIND --json … -- COMMAND`: the exit code and the report."""
    args = [BRACO, "grade", kind, "--json", "--cases", str(cases), "--seed", str(seed), *flags, "--", *command]
    out = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
    assert out.stdout.strip(), f"no report; stderr:\n{out.stderr[-4000:]}"
    return out.returncode, json.loads(out.stdout), out.stderr


def problems(report, category=None):
    """Every problem found, of the cases in `category` (or all)."""
    return {f["problem"] for c in report["cases"] if category in (None, c["category"]) for f in c["findings"]}


def failed_categories(report):
    return {c["category"] for c in report["cases"] if not c["passed"]}


def test_an_unfilled_skeleton_runs_and_answers_every_goal_not_implemented_yet(tmp_path):
    folder = new_node(tmp_path, "fk")
    readme = (folder / "README.md").read_text()
    for joint, lower, upper in [("base_to_00", "-3.1400", "3.1400"), ("00_to_01", "-1.5700", "1.5700"), ("01_to_02", "-2.6000", "2.6000")]:
        assert f"| `{joint}` | {lower} | {upper} |" in readme, readme
    assert "braco grade fk" in readme and "forward_kinematics" in readme
    assert "01_to_02" in (folder / "fk_node.py").read_text()
    rc, report, _ = grade("fk", [PYTHON, str(folder / "fk_node.py")], cases=6)
    assert rc == 1
    answered = [c for c in report["cases"] if c["category"] != "out_of_limits"]
    assert answered and all(problems({"cases": [c]}) == {"not_implemented"} for c in answered), report
    texts = [f["text"] for c in answered for f in c["findings"]]
    assert all("not implemented yet: write forward_kinematics in fk_node.py" in t for t in texts), texts
    # Out-of-limit goals are refused by the skeleton itself, before the student's function.
    assert all(c["passed"] for c in report["cases"] if c["category"] == "out_of_limits")


def test_a_correct_fk_node_scores_100_and_writes_junit(tmp_path):
    folder = new_node(tmp_path, "fk", fk_solution())
    junit = tmp_path / "fk.xml"
    rc, report, stderr = grade("fk", [PYTHON, str(folder / "fk_node.py")], "--junit", str(junit), cases=10)
    assert rc == 0, stderr[-3000:]
    assert all(c["passed"] for c in report["cases"]), [c for c in report["cases"] if not c["passed"]]
    assert {c["category"] for c in report["cases"]} == {"zero", "random", "limits", "singular", "out_of_limits"}
    suites = ET.parse(junit).getroot()
    assert suites.get("tests") == "10" and suites.get("failures") == "0"
    assert {s.get("name") for s in suites} == {"fk.zero", "fk.random", "fk.limits", "fk.singular", "fk.out_of_limits"}


def test_a_correct_ik_node_scores_100(tmp_path):
    folder = new_node(tmp_path, "ik", ik_solution())
    rc, report, stderr = grade("ik", [PYTHON, str(folder / "ik_node.py")], cases=10)
    assert rc == 0, stderr[-3000:]
    assert all(c["passed"] for c in report["cases"]), [c for c in report["cases"] if not c["passed"]]
    assert {c["category"] for c in report["cases"]} >= {"zero", "random", "limits", "singular", "boundary", "unreachable"}


def test_a_move_longer_than_the_timeout_at_the_velocity_limit_is_not_timed_out(tmp_path):
    # Seed 3's third case turns the base 5.1 rad from the second's: 10.2 s at arm_model's
    # 0.5 rad/s, more than the 10 s a goal may take to settle.
    folder = new_node(tmp_path, "fk", fk_solution())
    rc, report, stderr = grade("fk", [PYTHON, str(folder / "fk_node.py")], cases=6, seed=3)
    (_, a), (_, b) = [(c["id"], c["goal"]["joints"]) for c in report["cases"][1:3]]
    assert abs(b[0] - a[0]) / 0.5 > 10.0, (a, b)
    assert rc == 0 and all(c["passed"] for c in report["cases"]), [c for c in report["cases"] if not c["passed"]]


def test_a_flipped_sign_on_one_joint_is_named(tmp_path):
    folder = new_node(tmp_path, "fk", fk_solution(sign=-1))
    rc, report, _ = grade("fk", [PYTHON, str(folder / "fk_node.py")], cases=8)
    assert rc == 1
    assert "wrong_sign" in problems(report, "random"), report
    texts = [f["text"] for c in report["cases"] for f in c["findings"] if f["problem"] == "wrong_sign"]
    assert any("`00_to_01`" in t for t in texts), texts


def test_degrees_taken_for_radians_are_named(tmp_path):
    folder = new_node(tmp_path, "fk", fk_solution(slip="math.radians"))
    rc, report, _ = grade("fk", [PYTHON, str(folder / "fk_node.py")], cases=8)
    assert rc == 1
    assert "degrees" in problems(report, "random"), report


def test_a_missing_elbow_branch_is_named(tmp_path):
    folder = new_node(tmp_path, "ik", ik_solution(elbows=(1,)))
    rc, report, _ = grade("ik", [PYTHON, str(folder / "ik_node.py")], cases=10)
    assert rc == 1
    assert "missing_branch" in problems(report, "random"), report
    # Only that: what it does answer is right.
    assert problems(report) <= {"missing_branch", "not_nearest", "refused_reachable"}, problems(report)


def test_an_unreachable_target_answered_is_named(tmp_path):
    folder = new_node(tmp_path, "ik", ik_solution(clamp=True))
    rc, report, _ = grade("ik", [PYTHON, str(folder / "ik_node.py")], "--passing", "100", cases=10)
    assert rc == 1
    assert failed_categories(report) == {"unreachable"}, report
    assert problems(report, "unreachable") == {"answered_unreachable"}


def test_a_node_that_hangs_is_timed_out_case_by_case_and_the_rest_not_run(tmp_path):
    folder = new_node(tmp_path, "fk", "    import threading\n    threading.Event().wait()  # a student's node that never returns\n")
    rc, report, _ = grade("fk", [PYTHON, str(folder / "fk_node.py")], "--timeout", "2", cases=6)
    assert rc == 1
    answered = [c for c in report["cases"] if c["category"] != "out_of_limits"]
    assert problems({"cases": answered}) <= {"no_answer", "not_run"}
    assert "no_answer" in problems(report) and "not_run" in problems(report), report
    texts = [f["text"] for c in report["cases"] for f in c["findings"] if f["problem"] == "not_run"]
    assert all("stopped answering" in t for t in texts), texts


def test_a_node_that_crashes_mid_run_is_reported_and_the_rest_not_run(tmp_path):
    body = fk_solution().replace("    import math\n", "    import math, os\n    if q[0] != 0.0:\n        os._exit(3)\n", 1)
    folder = new_node(tmp_path, "fk", body)
    rc, report, _ = grade("fk", [PYTHON, str(folder / "fk_node.py")], "--timeout", "5", cases=6)
    assert rc == 1
    assert report["cases"][0]["passed"], report["cases"][0]  # zero pose: q[0] == 0
    texts = [f["text"] for c in report["cases"] for f in c["findings"] if f["problem"] == "not_run"]
    assert texts and all("exit code 3" in t for t in texts), report


STRAY = '''
import json, os, sys, zenoh
conf = zenoh.Config()
conf.insert_json5("mode", '"peer"')
conf.insert_json5("connect/endpoints", json.dumps(os.environ["BRACO_CONNECT"].split(",")))
conf.insert_json5("scouting/multicast/enabled", "false")
ns = os.environ["BRACO_NAMESPACE"]
with zenoh.open(conf) as s:
    out = s.declare_publisher(sys.argv[1].replace("NS", ns))
    def on_goal(sample):
        goal = json.loads(sample.payload.to_string())
        if sys.argv[2] == "garbage":
            out.put(b"\\x01\\x02 this is not a MotionResult")
        else:
            out.put(json.dumps({"stamp": 0.0, "id": goal["id"], "status": "rejected", "message": "no", "name": [],
                                "commanded": [], "measured": [], "predicted": {"position": {"x": 0, "y": 0, "z": 0},
                                "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}}, "reached": {"position": {"x": 0, "y": 0,
                                "z": 0}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}}, "position_error": 0.0,
                                "time_to_settle": 0.0, "solutions": []}))
    s.declare_subscriber(f"{ns}/fk/goal", on_goal)
    print("ready", flush=True)
    __import__("threading").Event().wait()
'''


def test_garbage_and_answers_on_another_namespace_are_named(tmp_path):
    script = tmp_path / "stray.py"
    script.write_text(STRAY)
    rc, report, _ = grade("fk", [PYTHON, str(script), "NS/fk/result", "garbage"], "--timeout", "2", cases=3)
    assert rc == 1 and "garbage" in problems(report), report
    rc, report, _ = grade("fk", [PYTHON, str(script), "elsewhere/arm_model/fk/result", "answer"], "--timeout", "5", cases=3)
    assert rc == 1 and "wrong_namespace" in problems(report), report
    texts = [f["text"] for c in report["cases"] for f in c["findings"] if f["problem"] == "wrong_namespace"]
    assert all("elsewhere/arm_model/fk/result" in t for t in texts), texts


def test_the_same_seed_gives_the_same_cases(tmp_path):
    folder = new_node(tmp_path, "ik")
    cmd = [PYTHON, str(folder / "ik_node.py")]
    goals = [[(c["id"], c["goal"]) for c in grade("ik", cmd, cases=8, seed=seed)[1]["cases"]] for seed in (7, 7, 8)]
    assert goals[0] == goals[1]
    assert goals[0] != goals[2]


def test_the_examples_drive_a_students_node_as_they_drive_braco_s(tmp_path):
    folder = new_node(tmp_path, "fk", fk_solution())
    port = free_port()
    net = ["--listen", f"tcp/127.0.0.1:{port}", "--no-multicast"]
    env = dict(os.environ, BRACO_CONNECT=f"tcp/127.0.0.1:{port}", BRACO_NO_MULTICAST="1", BRACO_NAMESPACE="course/arm_model")
    with Process([BRACO, "launch", "--without", "kinematics", "--prefix", "course", *net], name="launch") as launch:
        launch.wait_for("Ctrl-C stops")
        assert "no kinematics node here: start your own" in launch.output
        with Process([PYTHON, str(folder / "fk_node.py")], env=env, name="student") as node:
            node.wait_for("fk node ready")
            out = subprocess.run([PYTHON, str(EXAMPLES / "move_joints.py"), "0.3", "0.5", "0.2", "--namespace", "course/arm_model",
                                  "--connect", f"tcp/127.0.0.1:{port}", "--no-multicast"], capture_output=True, text=True, timeout=120)
            assert out.returncode == 0, out.stdout + out.stderr
            result = json.loads(out.stdout.splitlines()[-2])
            assert result["status"] == "succeeded" and max(abs(m - c) for m, c in zip(result["measured"], [0.3, 0.5, 0.2])) < 2e-3


def test_launch_without_a_kind_it_does_not_have_says_which_it_has():
    out = subprocess.run([BRACO, "launch", "--without", "kinematic"], capture_output=True, text=True, timeout=60)
    assert out.returncode != 0
    assert "--without kinematic" in out.stderr and "kinematics (kinematics)" in out.stderr, out.stderr


RUST_FK = '''
    let dh = |theta: f64, d: f64, a: f64, alpha: f64| {
        let (st, ct, sa, ca) = (theta.sin(), theta.cos(), alpha.sin(), alpha.cos());
        Matrix4::new(ct, -st * ca, st * sa, a * ct, st, ct * ca, -ct * sa, a * st, 0.0, sa, ca, d, 0.0, 0.0, 0.0, 1.0)
    };
    let base = Matrix4::new(-1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let tool = Matrix4::new(0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let half_pi = std::f64::consts::FRAC_PI_2;
    Ok(base * dh(q[0], 1.4, 0.0, half_pi) * dh(q[1] + half_pi, 0.0, 1.0, 0.0) * dh(q[2], 0.0, 0.8, 0.0) * tool)
'''


def test_a_rust_skeleton_builds_and_passes_when_filled_in(tmp_path):
    folder = new_node(tmp_path, "fk", name="rust_fk", lang="rust")
    main = folder / "src" / "main.rs"
    stub = '    let _ = q;\n    Err("not implemented yet: write forward_kinematics in src/main.rs".into())\n'
    assert stub in main.read_text()
    main.write_text(main.read_text().replace(stub, RUST_FK))
    program = build_student_crate(folder)
    rc, report, stderr = grade("fk", [str(program)], cases=6)
    assert rc == 0 and all(c["passed"] for c in report["cases"]), stderr[-3000:]


def test_fk_steps_show_each_dh_transform_and_their_product_ends_at_braco_s_fk():
    q = [0.5, 0.3, -0.6]
    out = subprocess.run([BRACO, "fk", "arm_model", *map(str, q), "--steps", "--json"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    fk = subprocess.run([BRACO, "fk", "arm_model", *map(str, q), "--json"], capture_output=True, text=True, timeout=60)
    tip = json.loads(fk.stdout)["position"]
    mul = lambda a, b: [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]
    tables = json.loads(out.stdout)
    assert [t["convention"] for t in tables] == ["standard", "modified"]
    for t in tables:
        running = t["base"]
        for step, v in zip(t["steps"], q):
            assert step["q"] == v
            running = mul(running, step["transform"])
            assert max(abs(a - b) for ra, rb in zip(running, step["running"]) for a, b in zip(ra, rb)) < 1e-12
        end = mul(running, t["tool"])
        assert max(abs(end[i][3] - tip[i]) for i in range(3)) < 1e-9, (end, tip)
    text = subprocess.run([BRACO, "fk", "arm_model", *map(str, q), "--steps"], capture_output=True, text=True, timeout=60).stdout
    assert "A_2 `00_to_01`" in text and "base * A_1 ... A_3" in text and "modified (Craig)" in text
