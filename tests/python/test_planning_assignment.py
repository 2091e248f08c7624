"""The planning assignment: `braco new node --kind planning` writes a student's planner, which
asks braco's kinematics node whether configurations and motions are free
(`P/collision/check`); `braco grade planning` gives the kinematics node each case's scene (a
box on the straight motion's way, or nothing), asks the planner for a path, and checks it on
the exact geometry, beside braco's own plan. A correct RRT-Connect scores 100 %; a straight
line, a path that checks only its waypoints, and one that stops short are caught under the
finding that names each."""

import json
import math
import subprocess
import sys

import pytest

from _common import BRACO, build_student_crate

PYTHON = sys.executable

# RRT-Connect (Kuffner and LaValle, 2000) as a course writes it: two trees, one from the
# start and one from the goal, each extended toward a random configuration in turn and the
# other connected toward it; then the path read back through both trees.
RRT_CONNECT = '''
    import math

    lower, upper = [-3.14, -1.57, -2.6], [3.14, 1.57, 2.6]
    step = 0.3

    def toward(a, b):
        d = math.dist(a, b)
        return list(b) if d <= step else [x + (y - x) * step / d for x, y in zip(a, b)]

    def nearest(tree, q):
        return min(range(len(tree)), key=lambda i: math.dist(tree[i][0], q))

    def extend(tree, q):
        i = nearest(tree, q)
        new = toward(tree[i][0], q)
        if CHECK_EDGES and not motion_is_free(tree[i][0], new):
            return None
        if not is_free(new):
            return None
        tree.append((new, i))
        return len(tree) - 1

    def branch(tree, i):
        out = []
        while i is not None:
            out.append(tree[i][0])
            i = tree[i][1]
        return out

    if motion_is_free(start, goal):
        return [start, goal]
    a, b = [(list(start), None)], [(list(goal), None)]
    for _ in range(2000):
        q = [rng.uniform(lo, hi) for lo, hi in zip(lower, upper)]
        i = extend(a, q)
        if i is not None:
            # Connect the other tree toward the new configuration, step by step.
            while True:
                j = extend(b, a[i][0])
                if j is None:
                    break
                if b[j][0] == a[i][0]:
                    path = branch(a, i)[::-1] + branch(b, j)[1:]
                    if path[0] != list(start):
                        path = path[::-1]
                    return PATH
        a, b = b, a
    raise Refused("no path within 2000 iterations")
'''


def rrt(check_edges=True, path="path"):
    return RRT_CONNECT.replace("CHECK_EDGES", str(check_edges)).replace("PATH", path)


def new_planner(tmp_path, body, name="my_planner"):
    out = subprocess.run([BRACO, "new", "node", name, "--kind", "planning", "--dir", str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    script = tmp_path / name / "planner_node.py"
    text = script.read_text()
    assert text.count("    raise NotImplementedError\n") == 1
    script.write_text(text.replace("    raise NotImplementedError\n", body))
    return script


def grade(script, cases=4, seed=3):
    args = [BRACO, "grade", "planning", "--json", "--cases", str(cases), "--seed", str(seed), "--timeout", "120", "--", PYTHON, str(script)]
    out = subprocess.run(args, capture_output=True, text=True, timeout=900)
    assert out.stdout.strip(), f"no report; stderr:\n{out.stderr[-4000:]}"
    return out.returncode, json.loads(out.stdout), out.stderr


def problems(report, category=None):
    return {f["problem"] for c in report["cases"] if category in (None, c["category"]) for f in c["findings"]}


def test_an_unfilled_planner_answers_not_implemented_yet(tmp_path):
    out = subprocess.run([BRACO, "new", "node", "empty", "--kind", "planning", "--dir", str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    readme = (tmp_path / "empty" / "README.md").read_text()
    assert "braco grade planning" in readme and "motion_is_free" in readme, readme
    rc, report, _ = grade(tmp_path / "empty" / "planner_node.py", cases=2)
    assert rc == 1 and all(problems({"cases": [c]}) == {"not_implemented"} for c in report["cases"]), report


def test_a_correct_planner_goes_around_the_box_free_on_the_exact_geometry_beside_braco(tmp_path):
    rc, report, stderr = grade(new_planner(tmp_path, rrt()))
    assert rc == 0, stderr[-3000:]
    assert all(c["passed"] for c in report["cases"]), [c for c in report["cases"] if not c["passed"]]
    assert {c["category"] for c in report["cases"]} == {"free", "around_box"}
    # Its length and planning time, beside braco's own plan of the same case.
    for c in report["cases"]:
        m = dict(c["measures"])
        assert m["path_length"] > 0 and m["braco_path_length"] > 0 and m["planning_time"] > 0 and m["braco_planning_time"] > 0, c
    # Around the box, both paths are longer than the straight motion, which the box blocks.
    around = [c for c in report["cases"] if c["category"] == "around_box"]
    assert around
    for c in around:
        m, p = dict(c["measures"]), c["goal"]["plan"]
        straight = math.sqrt(sum((a - b) ** 2 for a, b in zip(p["start"], p["goal"])))
        assert m["path_length"] > straight and m["braco_path_length"] > straight, (m, straight)


@pytest.mark.parametrize("body, category, problem, words", [
    # The straight motion, whatever is in the way.
    ("    return [start, goal]\n", "around_box", "collides", "touches obstacle `obstacle`"),
    # Waypoints checked, the motions between them not: a step passes through the box.
    (rrt(check_edges=False), "around_box", "collides", "check every motion between two waypoints"),
    # A path that stops one waypoint short of the goal.
    (rrt(path="path[:-1] if len(path) > 2 else path[:1] + [[v + 0.1 for v in path[-1]]]"), None, "misses_goal", "not at the goal"),
], ids=["straight_line", "edges_unchecked", "stops_short"])
def test_each_wrong_planner_is_caught_under_the_finding_that_names_its_bug(tmp_path, body, category, problem, words):
    rc, report, stderr = grade(new_planner(tmp_path, body))
    assert problem in problems(report, category), (problem, {c["id"]: [f["problem"] for f in c["findings"]] for c in report["cases"]}, stderr[-2000:])
    texts = [f["text"] for c in report["cases"] for f in c["findings"] if f["problem"] == problem]
    assert any(words in t for t in texts), texts


RUST_RRT_CONNECT = '''
    let (lower, upper, step) = ([-3.14, -1.57, -2.6], [3.14, 1.57, 2.6], 0.3);
    let dist = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt();
    let toward = |a: &[f64], b: &[f64]| -> Vec<f64> {
        let d = dist(a, b);
        if d <= step { b.to_vec() } else { a.iter().zip(b).map(|(x, y)| x + (y - x) * step / d).collect() }
    };
    // A tree: (configuration, parent).
    type Tree = Vec<(Vec<f64>, Option<usize>)>;
    let extend = |tree: &mut Tree, q: &[f64]| -> Result<Option<usize>, String> {
        let i = (0..tree.len()).min_by(|&a, &b| dist(&tree[a].0, q).total_cmp(&dist(&tree[b].0, q))).unwrap_or(0);
        let new = toward(&tree[i].0, q);
        if !checks.motion_is_free(&tree[i].0, &new)? {
            return Ok(None);
        }
        tree.push((new, Some(i)));
        Ok(Some(tree.len() - 1))
    };
    let branch = |tree: &Tree, mut i: Option<usize>| {
        let mut out = Vec::new();
        while let Some(k) = i {
            out.push(tree[k].0.clone());
            i = tree[k].1;
        }
        out
    };
    if checks.motion_is_free(start, goal)? {
        return Ok(vec![start.to_vec(), goal.to_vec()]);
    }
    let (mut a, mut b): (Tree, Tree) = (vec![(start.to_vec(), None)], vec![(goal.to_vec(), None)]);
    for _ in 0..2000 {
        let q: Vec<f64> = lower.iter().zip(&upper).map(|(lo, hi)| rng.random_range(*lo..*hi)).collect();
        if let Some(i) = extend(&mut a, &q)? {
            let target = a[i].0.clone();
            while let Some(j) = extend(&mut b, &target)? {
                if b[j].0 == target {
                    let mut path: Vec<Vec<f64>> = branch(&a, Some(i)).into_iter().rev().collect();
                    path.extend(branch(&b, Some(j)).into_iter().skip(1));
                    if path[0] != start {
                        path.reverse();
                    }
                    return Ok(path);
                }
            }
        }
        std::mem::swap(&mut a, &mut b);
    }
    Err("no path within 2000 iterations".into())
'''


def test_a_rust_planner_skeleton_builds_and_goes_around_the_box_when_filled_in(tmp_path):
    out = subprocess.run([BRACO, "new", "node", "rust_planner", "--kind", "planning", "--lang", "rust", "--dir", str(tmp_path)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    folder = tmp_path / "rust_planner"
    main = folder / "src" / "main.rs"
    text = main.read_text()
    stub = '    let _ = (start, goal, checks, rng.random::<f64>());\n    Err("not implemented yet: write plan in src/main.rs".into())\n'
    assert stub in text
    main.write_text(text.replace(stub, RUST_RRT_CONNECT))
    program = build_student_crate(folder)
    args = [BRACO, "grade", "planning", "--json", "--cases", "4", "--seed", "3", "--timeout", "120", "--", str(program)]
    r = subprocess.run(args, capture_output=True, text=True, timeout=900)
    report = json.loads(r.stdout)
    assert r.returncode == 0 and all(c["passed"] for c in report["cases"]), ([c for c in report["cases"] if not c["passed"]], r.stderr[-2000:])
