"""One student's grading, per kind: a correct node of each (the tests' bodies), `CASES` cases,
with `braco grade KIND --json`: the wall time of the run, and of it the grader's own work
(`grader_time`, summed) and the time the cases took (`time`, summed: the node's answer, the
arm's motion). Run by grading.sh, which builds braco in release; `grading.sh 50 fk,trajectory`
grades only those kinds."""

import json
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "tests" / "python"))

from _common import BRACO  # noqa: E402
from test_assignment import fk_solution, ik_solution, new_node  # noqa: E402
from test_jacobian_assignment import jacobian_solution, manipulability_solution, new_jacobian_node, rate_solution  # noqa: E402
from test_planning_assignment import new_planner, rrt  # noqa: E402
from test_trajectory_assignment import new_trajectory_node, right  # noqa: E402


def main(cases, kinds=None):
    work = pathlib.Path(tempfile.mkdtemp(prefix="braco-grading-"))
    nodes = {
        "fk": work / "my_fk" / "fk_node.py",
        "ik": work / "my_ik" / "ik_node.py",
        "jacobian": new_jacobian_node(work, jacobian_solution(), manipulability_solution(), rate_solution()),
        "trajectory": new_trajectory_node(work, *right()),
        "planning": new_planner(work, rrt()),
    }
    new_node(work, "fk", fk_solution())
    new_node(work, "ik", ik_solution())
    print(f"braco grade KIND --cases {cases}, one correct node each, release build ({BRACO})")
    print(f"{'kind':<11} {'score':>6} {'wall s':>8} {'cases s':>8} {'grader s':>9} {'per case ms':>12}")
    for kind, script in nodes.items():
        if kinds and kind not in kinds:
            continue
        began = time.monotonic()
        r = subprocess.run([BRACO, "grade", kind, "--json", "--cases", str(cases), "--timeout", "60", "--", sys.executable, str(script)],
                           capture_output=True, text=True, timeout=3600)
        wall = time.monotonic() - began
        report = json.loads(r.stdout)
        score = 100.0 * sum(c["passed"] for c in report["cases"]) / len(report["cases"])
        spent = sum(c["time"] for c in report["cases"])
        own = sum(c["grader_time"] for c in report["cases"])
        print(f"{kind:<11} {score:>5.0f}% {wall:>8.1f} {spent:>8.1f} {own:>9.3f} {1e3 * own / len(report['cases']):>12.2f}", flush=True)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 50, sys.argv[2].split(",") if len(sys.argv) > 2 else None)
