"""The Jacobian assignment (the paper's "cinemática jacobiana"): `braco new node --kind jacobian`
writes a student's Jacobian node, `braco grade jacobian` checks its Jacobian column by column
against braco's and the straight line the simulated arm's tip follows by its resolved rate. A
correct node scores 100 %; each deliberately wrong one is caught under the finding that names
its bug (a column's sign, the linear part about the base's origin, the angular rows first, a
wrong manipulability, a line at the wrong speed or the wrong way, no stop before the
singularity)."""

import json
import subprocess
import sys

import pytest

from _common import BRACO, build_student_crate

PYTHON = sys.executable

# arm_model's DH frames as test_assignment.py's FK derives them; joint k turns about the z
# axis of the frame before it, so its column is [z × (p_tip − o), z] with o that frame's origin.
JAC_BODY = '''
    import math

    def dh(theta, d, a, alpha):
        ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
        return [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]]

    def mul(a, b):
        return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]

    base = [[-1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    tool = [[0, 0, 1, 0], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 1]]
    frames = [base]
    frames.append(mul(frames[-1], dh(q[0], 1.4, 0.0, math.pi / 2)))
    frames.append(mul(frames[-1], dh(q[1] + math.pi / 2, 0.0, 1.0, 0.0)))
    tip = mul(mul(frames[-1], dh(q[2], 0.0, 0.8, 0.0)), tool)
    p = [tip[i][3] for i in range(3)]
    columns = []
    for k, f in enumerate(frames):  # joint k turns about the z axis of the frame before it
        z, o = [f[i][2] for i in range(3)], [f[i][3] for i in range(3)]
        r = [POINT]
        linear = [z[1] * r[2] - z[2] * r[1], z[2] * r[0] - z[0] * r[2], z[0] * r[1] - z[1] * r[0]]
        columns.append([SIGN(k) * v for v in linear + z])
    rows = [[columns[c][r] for c in range(3)] for r in range(6)]
    return ROWS
'''

MANIPULABILITY_BODY = '''
    import math

    jv = J[:3]
    a = [[sum(x * y for x, y in zip(jv[i], jv[j])) for j in range(3)] for i in range(3)]
    det = (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
           + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))
    return SCALE * math.sqrt(max(det, 0.0))
'''

RATE_BODY = '''
    m = manipulability(J)
    if STOPS and m < MIN_MANIPULABILITY:
        raise Refused(f"near a singularity: the manipulability {m:.2e} is below {MIN_MANIPULABILITY:.2e}")
    jv = J[:3]
    a = [[sum(x * y for x, y in zip(jv[i], jv[j])) for j in range(3)] for i in range(3)]
    det = (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
           + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))
    inv = [[(a[(j + 1) % 3][(i + 1) % 3] * a[(j + 2) % 3][(i + 2) % 3] - a[(j + 1) % 3][(i + 2) % 3] * a[(j + 2) % 3][(i + 1) % 3]) / det
            for j in range(3)] for i in range(3)]
    x = [sum(inv[i][j] * v[j] for j in range(3)) for i in range(3)]
    return [SPEED * sum(jv[i][k] * x[i] for i in range(3)) for k in range(len(jv[0]))]
'''


def jacobian_solution(point="p[i] - o[i] for i in range(3)", sign="1", rows="rows"):
    return JAC_BODY.replace("POINT", point).replace("SIGN(k)", sign).replace("ROWS", rows)


def manipulability_solution(scale="1.0"):
    return MANIPULABILITY_BODY.replace("SCALE", scale)


def rate_solution(stops=True, speed="1.0"):
    return RATE_BODY.replace("STOPS", str(stops)).replace("SPEED", speed)


def new_jacobian_node(tmp_path, jacobian=None, manipulability=None, rate=None, name="my_jacobian"):
    """`braco new node NAME --kind jacobian`, then each given body put in place of its stub."""
    out = subprocess.run([BRACO, "new", "node", name, "--kind", "jacobian", "--dir", str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    script = tmp_path / name / "jacobian_node.py"
    text = script.read_text()
    parts = text.split("    raise NotImplementedError\n")
    assert len(parts) == 4, "three functions to write"
    bodies = [b if b is not None else "    raise NotImplementedError\n" for b in (jacobian, manipulability, rate)]
    script.write_text(parts[0] + bodies[0] + parts[1] + bodies[1] + parts[2] + bodies[2] + parts[3])
    return script


def grade(script, cases=12, seed=3):
    """`braco grade jacobian` of a Python script (a .py) or a program."""
    command = [PYTHON, str(script)] if str(script).endswith(".py") else [str(script)]
    args = [BRACO, "grade", "jacobian", "--json", "--cases", str(cases), "--seed", str(seed), "--", *command]
    out = subprocess.run(args, capture_output=True, text=True, timeout=900)
    assert out.stdout.strip(), f"no report; stderr:\n{out.stderr[-4000:]}"
    return out.returncode, json.loads(out.stdout), out.stderr


def problems(report, category=None):
    return {f["problem"] for c in report["cases"] if category in (None, c["category"]) for f in c["findings"]}


CATEGORIES = {"zero", "random", "near_singular", "singular", "line", "into_singularity"}


def test_an_unfilled_jacobian_skeleton_runs_and_answers_not_implemented_yet(tmp_path):
    script = new_jacobian_node(tmp_path)
    readme = (script.parent / "README.md").read_text()
    assert "braco grade jacobian" in readme and "joint_velocities" in readme and "| `01_to_02` |" in readme, readme
    robot = json.loads((script.parent / "robot.json").read_text())
    assert robot["kind"] == "jacobian" and robot["min_manipulability"] > 0, robot
    rc, report, _ = grade(script, cases=8)
    assert rc == 1
    assert {c["category"] for c in report["cases"]} == CATEGORIES
    assert all(problems({"cases": [c]}) == {"not_implemented"} for c in report["cases"]), report
    texts = {f["text"] for c in report["cases"] for f in c["findings"]}
    assert any("write jacobian in jacobian_node.py" in t for t in texts), texts


def test_a_correct_jacobian_node_scores_100_on_every_category(tmp_path):
    script = new_jacobian_node(tmp_path, jacobian_solution(), manipulability_solution(), rate_solution())
    rc, report, stderr = grade(script, cases=16)
    assert rc == 0, stderr[-3000:]
    assert all(c["passed"] for c in report["cases"]), [c for c in report["cases"] if not c["passed"]]
    assert {c["category"] for c in report["cases"]} == CATEGORIES


@pytest.mark.parametrize("bodies, category, problem, words", [
    # A column's sign: the second joint's axis the wrong way.
    ((jacobian_solution(sign="(-1 if k == 1 else 1)"), manipulability_solution(), rate_solution()), "random", "column_sign", "`00_to_01`"),
    # z × p_tip: the joint's own position left out of the linear part.
    ((jacobian_solution(point="p[i] for i in range(3)"), manipulability_solution(), rate_solution()), "random", "wrong_point", "p_k is left out"),
    # The angular rows first.
    ((jacobian_solution(rows="rows[3:] + rows[:3]"), manipulability_solution(), rate_solution()), "random", "rows_swapped", "angular velocity first"),
    # The manipulability twice what it is.
    ((jacobian_solution(), manipulability_solution(scale="2.0"), rate_solution()), "random", "wrong_manipulability", "sqrt(det(Jv Jvᵀ))"),
    # Half the speed: the tip goes half the line.
    ((jacobian_solution(), manipulability_solution(), rate_solution(speed="0.5")), "line", "wrong_speed", "of the line's 50.0 mm"),
    # The velocity the wrong way round.
    ((jacobian_solution(), manipulability_solution(), rate_solution(speed="-1.0")), "line", "wrong_direction", "off the line's direction"),
    # No stop near the singularity.
    ((jacobian_solution(), manipulability_solution(), rate_solution(stops=False)), "into_singularity", "ran_into_singularity", "stop before the singularity"),
], ids=["column_sign", "point_left_out", "rows_swapped", "manipulability", "wrong_speed", "wrong_direction", "no_stop"])
def test_each_wrong_jacobian_node_is_caught_under_the_finding_that_names_its_bug(tmp_path, bodies, category, problem, words):
    script = new_jacobian_node(tmp_path, *bodies)
    rc, report, stderr = grade(script, cases=12)
    assert rc == 1 or problem in problems(report), stderr[-2000:]
    assert problem in problems(report, category), (problem, category, {c["id"]: [f["problem"] for f in c["findings"]] for c in report["cases"]})
    texts = [f["text"] for c in report["cases"] for f in c["findings"] if f["problem"] == problem]
    assert any(words in t for t in texts), texts


# A node that stalls: every fourth Jacobian takes 0.3 s, and the joint states it misses meanwhile
# (15 at 50 Hz) come as one step, as on a busy machine.
STALL = '''
    import time
    jacobian.calls = getattr(jacobian, "calls", 0) + 1
    if jacobian.calls % 4 == 0:
        time.sleep(0.3)
'''


def test_a_node_that_stalls_follows_the_line_and_stops_before_the_singularity_as_a_quick_one_does(tmp_path):
    script = new_jacobian_node(tmp_path, STALL + jacobian_solution(), manipulability_solution(), rate_solution())
    rc, report, stderr = grade(script, cases=8)
    assert {"line", "into_singularity"} <= {c["category"] for c in report["cases"]}
    assert rc == 0 and all(c["passed"] for c in report["cases"]), [(c["category"], c["findings"]) for c in report["cases"] if not c["passed"]]


RUST_JACOBIAN = '''
    use braco_assignment::student::Matrix4;
    let dh = |theta: f64, d: f64, a: f64, alpha: f64| {
        let (st, ct, sa, ca) = (theta.sin(), theta.cos(), alpha.sin(), alpha.cos());
        Matrix4::new(ct, -st * ca, st * sa, a * ct, st, ct * ca, -ct * sa, a * st, 0.0, sa, ca, d, 0.0, 0.0, 0.0, 1.0)
    };
    let base = Matrix4::new(-1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let tool = Matrix4::new(0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let half_pi = std::f64::consts::FRAC_PI_2;
    let f1 = base * dh(q[0], 1.4, 0.0, half_pi);
    let f2 = f1 * dh(q[1] + half_pi, 0.0, 1.0, 0.0);
    let tip = f2 * dh(q[2], 0.0, 0.8, 0.0) * tool;
    let p = Vector3::new(tip[(0, 3)], tip[(1, 3)], tip[(2, 3)]);
    let mut j = DMatrix::zeros(6, 3);
    // Joint k turns about the z axis of the frame before it.
    for (k, f) in [base, f1, f2].iter().enumerate() {
        let z = Vector3::new(f[(0, 2)], f[(1, 2)], f[(2, 2)]);
        let o = Vector3::new(f[(0, 3)], f[(1, 3)], f[(2, 3)]);
        let linear = z.cross(&(p - o));
        for r in 0..3 {
            j[(r, k)] = linear[r];
            j[(r + 3, k)] = z[r];
        }
    }
    Ok(j)
'''

RUST_MANIPULABILITY = '''
    let jv = j.rows(0, 3).into_owned();
    Ok((&jv * jv.transpose()).determinant().max(0.0).sqrt())
'''

RUST_RATE = '''
    let m = manipulability(j)?;
    if m < min_manipulability {
        return Err(format!("near a singularity: the manipulability {m:.2e} is below {min_manipulability:.2e}"));
    }
    let jv = j.rows(0, 3).into_owned();
    let inverse = (&jv * jv.transpose()).try_inverse().ok_or("Jv Jvᵀ has no inverse")?;
    let qdot = jv.transpose() * (inverse * DMatrix::from_column_slice(3, 1, v.as_slice()));
    Ok(qdot.iter().copied().collect())
'''


def test_a_rust_jacobian_skeleton_builds_and_passes_when_filled_in(tmp_path):
    out = subprocess.run([BRACO, "new", "node", "rust_jacobian", "--kind", "jacobian", "--lang", "rust", "--dir", str(tmp_path)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    folder = tmp_path / "rust_jacobian"
    main = folder / "src" / "main.rs"
    text = main.read_text()
    for name, body in (("jacobian", RUST_JACOBIAN), ("manipulability", RUST_MANIPULABILITY), ("joint_velocities", RUST_RATE)):
        stub = f'    Err("not implemented yet: write {name} in src/main.rs".into())\n'
        assert stub in text, name
        text = text.replace(stub, body, 1)
    text = text.replace("    let _ = q;\n", "").replace("    let _ = j;\n", "").replace("    let _ = (j, v, min_manipulability);\n", "")
    main.write_text(text)
    assert "joint_velocities(j, v, min_manipulability)" in (folder / "README.md").read_text()
    program = build_student_crate(folder)
    rc, report, stderr = grade(program, cases=10)
    assert rc == 0 and all(c["passed"] for c in report["cases"]), stderr[-3000:]
