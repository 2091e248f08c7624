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

from _common import BRACO, build_student_crate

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


RUST_HELPERS = '''
/// Craig's via velocities: the mean of the neighbouring slopes where they agree in sign, else 0.
fn via_velocities(via: &[Vec<f64>], times: &[f64]) -> Vec<Vec<f64>> {
    let n = via[0].len();
    let mut v = vec![vec![0.0; n]; via.len()];
    for i in 1..via.len() - 1 {
        for j in 0..n {
            let a = (via[i][j] - via[i - 1][j]) / (times[i] - times[i - 1]);
            let b = (via[i + 1][j] - via[i][j]) / (times[i + 1] - times[i]);
            v[i][j] = if a * b > 0.0 { (a + b) / 2.0 } else { 0.0 };
        }
    }
    v
}

/// Every dt of each segment (`one(i, s)`: the joints, velocities, accelerations at s into segment i), the end included.
fn segments(times: &[f64], dt: f64, one: impl Fn(usize, f64) -> (Vec<f64>, Vec<f64>, Vec<f64>)) -> Vec<Sample> {
    let mut out = Vec::new();
    for i in 0..times.len() - 1 {
        let mut k = 0;
        while times[i] + k as f64 * dt < times[i + 1] - 1e-9 {
            let (q, qd, qdd) = one(i, k as f64 * dt);
            out.push((times[i] + k as f64 * dt, q, qd, qdd));
            k += 1;
        }
    }
    let last = times.len() - 2;
    let (q, qd, qdd) = one(last, times[last + 1] - times[last]);
    out.push((times[last + 1], q, qd, qdd));
    out
}

fn polynomial(c: &[f64], s: f64) -> (f64, f64, f64) {
    let mut out = (0.0, 0.0, 0.0);
    for (n, a) in c.iter().enumerate() {
        let k = n as i32;
        out.0 += a * s.powi(k);
        if k >= 1 {
            out.1 += k as f64 * a * s.powi(k - 1);
        }
        if k >= 2 {
            out.2 += (k * (k - 1)) as f64 * a * s.powi(k - 2);
        }
    }
    out
}

'''

RUST_POLYNOMIAL = '''
    let v = via_velocities(via, times);
    Ok(segments(times, dt, |i, s| {
        let t = times[i + 1] - times[i];
        let mut out = (vec![], vec![], vec![]);
        for j in 0..via[0].len() {
            let (q0, q1, v0, v1) = (via[i][j], via[i + 1][j], v[i][j], v[i + 1][j]);
            let h = q1 - q0;
            let c = COEFFICIENTS;
            let (q, qd, qdd) = polynomial(&c, s);
            out.0.push(q);
            out.1.push(qd);
            out.2.push(qdd);
        }
        out
    }))
'''

CUBIC_COEFFICIENTS = "[q0, v0, (3.0 * h - (2.0 * v0 + v1) * t) / (t * t), (-2.0 * h + (v0 + v1) * t) / (t * t * t)]"
QUINTIC_COEFFICIENTS = ("[q0, v0, 0.0, (20.0 * h - (8.0 * v1 + 12.0 * v0) * t) / (2.0 * t.powi(3)), "
                        "(-30.0 * h + (14.0 * v1 + 16.0 * v0) * t) / (2.0 * t.powi(4)), (12.0 * h - 6.0 * (v1 + v0) * t) / (2.0 * t.powi(5))]")

RUST_TRAPEZOIDAL = '''
    let rest_to_rest = |d: f64, v: f64, a: f64| if d.abs() >= v * v / a { d.abs() / v + v / a } else { 2.0 * (d.abs() / a).sqrt() };
    let mut times = vec![0.0];
    for w in via.windows(2) {
        let slowest = (0..w[0].len()).map(|j| rest_to_rest(w[1][j] - w[0][j], max_velocity[j], max_acceleration[j])).fold(0.0, f64::max);
        times.push(times[times.len() - 1] + slowest);
    }
    let times = times;
    Ok(segments(&times, dt, |i, s| {
        let t = times[i + 1] - times[i];
        let mut out = (vec![], vec![], vec![]);
        for j in 0..via[0].len() {
            let (d, a) = (via[i + 1][j] - via[i][j], max_acceleration[j]);
            let ta = (t - (t * t - 4.0 * d.abs() / a).max(0.0).sqrt()) / 2.0;
            let acc = if ta > 0.0 { d / (ta * (t - ta)) } else { 0.0 };
            let (q, qd, qdd) = if s < ta {
                (via[i][j] + acc * s * s / 2.0, acc * s, acc)
            } else if s < t - ta {
                (via[i][j] + acc * ta * ta / 2.0 + acc * ta * (s - ta), acc * ta, 0.0)
            } else {
                let r = t - s;
                (via[i + 1][j] - acc * r * r / 2.0, acc * r, -acc)
            };
            out.0.push(q);
            out.1.push(qd);
            out.2.push(qdd);
        }
        out
    }))
'''


def test_a_rust_trajectory_skeleton_builds_and_passes_when_filled_in(tmp_path):
    out = subprocess.run([BRACO, "new", "node", "rust_trajectory", "--kind", "trajectory", "--lang", "rust", "--dir", str(tmp_path)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    folder = tmp_path / "rust_trajectory"
    main = folder / "src" / "main.rs"
    text = main.read_text()
    bodies = {"cubic": RUST_POLYNOMIAL.replace("COEFFICIENTS", CUBIC_COEFFICIENTS),
              "quintic": RUST_POLYNOMIAL.replace("COEFFICIENTS", QUINTIC_COEFFICIENTS), "trapezoidal": RUST_TRAPEZOIDAL}
    for name, body in bodies.items():
        stub = f'    Err("not implemented yet: write {name} in src/main.rs".into())\n'
        assert stub in text, name
        text = text.replace(stub, body, 1)
    text = text.replace("    let _ = (via, times, dt);\n", "").replace("    let _ = (via, max_velocity, max_acceleration, dt);\n", "")
    text = text.replace("/// A cubic per segment", RUST_HELPERS + "/// A cubic per segment", 1)
    main.write_text(text)
    program = build_student_crate(folder)
    args = [BRACO, "grade", "trajectory", "--json", "--cases", "6", "--seed", "2", "--", str(program)]
    r = subprocess.run(args, capture_output=True, text=True, timeout=900)
    report = json.loads(r.stdout)
    assert r.returncode == 0 and all(c["passed"] for c in report["cases"]), [c for c in report["cases"] if not c["passed"]]
