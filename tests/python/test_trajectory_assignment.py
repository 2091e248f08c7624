"""The trajectory assignment (the paper's "planejamento de trajetória"): `braco new node --kind
trajectory` writes a student's trajectory node (cubic, quintic, trapezoidal velocity through
via points), `braco grade trajectory` judges its samples (at rest at the ends, each via point
at its time, velocities the positions' derivative, no jump in velocity, nor in acceleration
for a quintic, the trapezoid's limits and duration against the time-optimal one) and has the
simulated arm carry them out through its trajectory controller. A correct node scores 100 %;
each wrong one is caught under the finding that names its bug."""

import json
import subprocess
import sys

import pytest

from _common import BRACO

PYTHON = sys.executable

# Samples every dt of each segment, then the segments one after another: the helpers the three
# bodies share (written once here, as a student would put them at the top of the file).
HELPERS = '''
import math


def via_velocities(via, times):
    """Craig's heuristic: the mean of the neighbouring slopes where they agree in sign, else 0."""
    v = [[0.0] * len(via[0]) for _ in via]
    for i in range(1, len(via) - 1):
        for j in range(len(via[0])):
            a = (via[i][j] - via[i - 1][j]) / (times[i] - times[i - 1])
            b = (via[i + 1][j] - via[i][j]) / (times[i + 1] - times[i])
            v[i][j] = (a + b) / 2 if a * b > 0 else 0.0
    return v


def segments(via, times, dt, one):
    """`one(i, s)` gives (q, qd, qdd) at s s into segment i; sampled every dt, end included."""
    out = []
    for i in range(len(via) - 1):
        t0, t1 = times[i], times[i + 1]
        k = 0
        while t0 + k * dt < t1 - 1e-9:
            out.append((t0 + k * dt, *one(i, k * dt)))
            k += 1
    out.append((times[-1], *one(len(via) - 2, times[-1] - times[-2])))
    return out


def polynomial(c, s):
    q = sum(a * s ** n for n, a in enumerate(c))
    qd = sum(n * a * s ** (n - 1) for n, a in enumerate(c) if n >= 1)
    qdd = sum(n * (n - 1) * a * s ** (n - 2) for n, a in enumerate(c) if n >= 2)
    return q, qd, qdd
'''

CUBIC = '''
    v = via_velocities(via, times)

    def one(i, s):
        T = times[i + 1] - times[i]
        out = []
        for j in range(len(via[0])):
            q0, q1, v0, v1 = via[i][j], via[i + 1][j], v[i][j], v[i + 1][j]
            c = [q0, v0, (3 * (q1 - q0) - (2 * v0 + v1) * T) / T ** 2, (2 * (q0 - q1) + (v0 + v1) * T) / T ** 3]
            out.append(polynomial(c, s))
        return [x[0] for x in out], [SPEED * x[1] for x in out], [x[2] for x in out]

    return segments(via, times, dt, one)
'''

QUINTIC = '''
    v = via_velocities(via, times)

    def one(i, s):
        T = times[i + 1] - times[i]
        out = []
        for j in range(len(via[0])):
            q0, q1, v0, v1 = via[i][j], via[i + 1][j], v[i][j], v[i + 1][j]
            h = q1 - q0
            c = [q0, v0, 0.0, (20 * h - (8 * v1 + 12 * v0) * T) / (2 * T ** 3), (-30 * h + (14 * v1 + 16 * v0) * T) / (2 * T ** 4),
                 (12 * h - 6 * (v1 + v0) * T) / (2 * T ** 5)]
            out.append(polynomial(c, s))
        return [x[0] for x in out], [x[1] for x in out], [x[2] for x in out]

    return segments(via, times, dt, one)
'''

TRAPEZOIDAL = '''
    def rest_to_rest(d, v, a):
        d = abs(d)
        return d / v + v / a if d >= v * v / a else 2 * math.sqrt(d / a)

    times = [0.0]
    for p, q in zip(via, via[1:]):
        times.append(times[-1] + SLOW * max(rest_to_rest(b - a, v, acc) for a, b, v, acc in zip(p, q, max_velocity, max_acceleration)))

    def one(i, s):
        T = times[i + 1] - times[i]
        out = ([], [], [])
        for j in range(len(via[0])):
            d, a = via[i + 1][j] - via[i][j], max_acceleration[j]
            ta = (T - math.sqrt(max(T * T - 4 * abs(d) / a, 0.0))) / 2
            acc = d / (ta * (T - ta)) if ta > 0 else 0.0
            if s < ta:
                q, qd, qdd = via[i][j] + acc * s * s / 2, acc * s, acc
            elif s < T - ta:
                q, qd, qdd = via[i][j] + acc * ta * ta / 2 + acc * ta * (s - ta), acc * ta, 0.0
            else:
                r = T - s
                q, qd, qdd = via[i + 1][j] - acc * r * r / 2, acc * r, -acc
            for k, x in enumerate((q, qd, qdd)):
                out[k].append(x)
        return out

    return segments(via, times, dt, one)
'''


def new_trajectory_node(tmp_path, cubic=None, quintic=None, trapezoidal=None, name="my_trajectory", helpers=HELPERS):
    out = subprocess.run([BRACO, "new", "node", name, "--kind", "trajectory", "--dir", str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    script = tmp_path / name / "trajectory_node.py"
    parts = script.read_text().split("    raise NotImplementedError\n")
    assert len(parts) == 4, "three functions to write"
    bodies = [b if b is not None else "    raise NotImplementedError\n" for b in (cubic, quintic, trapezoidal)]
    text = parts[0] + bodies[0] + parts[1] + bodies[1] + parts[2] + bodies[2] + parts[3]
    marker = "# The joints, root to tip (rad), and their limits:"
    script.write_text(text.replace(marker, helpers + "\n" + marker, 1))
    return script


def right(speed="1.0", slow="1.0"):
    return CUBIC.replace("SPEED", speed), QUINTIC, TRAPEZOIDAL.replace("SLOW", slow)


def grade(script, cases=6, seed=2):
    args = [BRACO, "grade", "trajectory", "--json", "--cases", str(cases), "--seed", str(seed), "--", PYTHON, str(script)]
    out = subprocess.run(args, capture_output=True, text=True, timeout=900)
    assert out.stdout.strip(), f"no report; stderr:\n{out.stderr[-4000:]}"
    return out.returncode, json.loads(out.stdout), out.stderr


def problems(report, category=None):
    return {f["problem"] for c in report["cases"] if category in (None, c["category"]) for f in c["findings"]}


def test_an_unfilled_trajectory_skeleton_answers_not_implemented_yet(tmp_path):
    script = new_trajectory_node(tmp_path)
    readme = (script.parent / "README.md").read_text()
    assert "braco grade trajectory" in readme and "trapezoidal(via, max_velocity, max_acceleration, dt)" in readme, readme
    rc, report, _ = grade(script, cases=3)
    assert rc == 1 and {c["category"] for c in report["cases"]} == {"cubic", "quintic", "trapezoidal"}
    assert all(problems({"cases": [c]}) == {"not_implemented"} for c in report["cases"]), report


def test_a_correct_trajectory_node_scores_100_and_the_arm_follows_every_trajectory(tmp_path):
    script = new_trajectory_node(tmp_path, *right())
    rc, report, stderr = grade(script, cases=9)
    assert rc == 0, stderr[-3000:]
    assert all(c["passed"] for c in report["cases"]), [c for c in report["cases"] if not c["passed"]]


LINEAR = '''
    out = []
    for i in range(len(via) - 1):
        T = times[i + 1] - times[i]
        k = 0
        while times[i] + k * dt < times[i + 1] - 1e-9:
            s = k * dt
            out.append((times[i] + s, [a + (b - a) * s / T for a, b in zip(via[i], via[i + 1])], [(b - a) / T for a, b in zip(via[i], via[i + 1])],
                        [0.0] * len(via[0])))
            k += 1
    out.append((times[-1], via[-1], [0.0] * len(via[0]), [0.0] * len(via[0])))
    return out
'''

STRAIGHT = '''
    return cubic([via[0], via[-1]], [times[0], times[-1]], dt)
'''


@pytest.mark.parametrize("bodies, category, problem, words", [
    # Straight lines between the via points: the velocity jumps at each.
    ((LINEAR, QUINTIC, TRAPEZOIDAL.replace("SLOW", "1.0")), "cubic", "velocity_jump", "keep it continuous"),
    # A cubic where a quintic is asked: the acceleration jumps at a via point.
    ((CUBIC.replace("SPEED", "1.0"), CUBIC.replace("SPEED", "1.0"), TRAPEZOIDAL.replace("SLOW", "1.0")), "quintic", "acceleration_jump", "a quintic keeps it continuous"),
    # Velocities twice what the positions do.
    ((CUBIC.replace("SPEED", "2.0"), QUINTIC, TRAPEZOIDAL.replace("SLOW", "1.0")), "cubic", "wrong_derivative", "the positions' derivative"),
    # Half again as long as the limits allow.
    (right(slow="1.5"), "trapezoidal", "slower_than_optimal", "the time-optimal one"),
    # Faster than the limits allow.
    (right(slow="0.7"), "trapezoidal", "over_limits", "its limits are"),
    # Start to goal in one segment: the via points are missed.
    ((CUBIC.replace("SPEED", "1.0"), STRAIGHT, TRAPEZOIDAL.replace("SLOW", "1.0")), "quintic", "misses_via", "is missed by"),
], ids=["linear", "cubic_for_quintic", "wrong_derivative", "slow_trapezoid", "over_limits", "misses_via"])
def test_each_wrong_trajectory_node_is_caught_under_the_finding_that_names_its_bug(tmp_path, bodies, category, problem, words):
    script = new_trajectory_node(tmp_path, *bodies)
    rc, report, stderr = grade(script)
    assert problem in problems(report, category), (problem, {c["id"]: [f["problem"] for f in c["findings"]] for c in report["cases"]}, stderr[-2000:])
    texts = [f["text"] for c in report["cases"] for f in c["findings"] if f["problem"] == problem]
    assert any(words in t for t in texts), texts
