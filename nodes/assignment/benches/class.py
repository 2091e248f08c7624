"""A whole class graded at once: `STUDENTS` students on one router, each running what a
student's PC runs (`braco launch --without kinematics`, the simulated arm in real time, and
a FK node of their own, the tests' correct body, every fifth one with a joint's sign
flipped), then `braco grade fk --class DIR --cases CASES` from the teacher's side. Prints how
long the class took, each student's score and time, and how far the arms' simulated time fell
behind the wall clock while they all ran on this machine. Run by class.sh, which builds braco
in release.

Everything is on loopback (the router at 127.0.0.1, multicast off in every configuration),
and every process started here is ended whatever happens."""

import contextlib
import json
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "tests" / "python"))

from _common import BRACO, Process, free_port  # noqa: E402
from test_assignment import fk_solution, new_node  # noqa: E402


def main(students, cases):
    work = pathlib.Path(tempfile.mkdtemp(prefix="braco-class-"))
    names = [f"s{i:02d}" for i in range(1, students + 1)]
    (work / "roster.txt").write_text("\n".join(names) + "\n")
    port = free_port()
    r = subprocess.run([BRACO, "classroom", "init", "--roster", str(work / "roster.txt"), "--out", str(work), "--plain",
                        "--router-host", "127.0.0.1", "--listen", f"tcp/127.0.0.1:{port}"], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"braco classroom init: {r.stderr}")
    print(f"{students} students x {cases} FK cases, one router, release build ({BRACO})", flush=True)
    with contextlib.ExitStack() as procs:
        def start(args, name):
            p = Process(args, name=name)
            procs.callback(p.stop)
            return p

        start([BRACO, "router", "--config", work / "router.json5"], "router").wait_for("listening on")
        began = time.monotonic()
        arms = {s: start([BRACO, "launch", "--without", "kinematics", "--config", work / f"{s}.json5", "--prefix", f"lab/{s}"], f"{s} arm")
                for s in names}
        for s, arm in arms.items():
            arm.wait_for("Ctrl-C stops.", timeout=300)
        nodes = {}
        for i, s in enumerate(names):
            # Every fifth student has the sign of their second joint flipped.
            folder = new_node(work, "fk", fk_solution(sign=-1 if i % 5 == 4 else 1), name=f"{s}_fk")
            nodes[s] = start([sys.executable, folder / "fk_node.py", "--config", work / f"{s}.json5", "--namespace", f"lab/{s}/arm_model"],
                             f"{s} fk")
        for s, node in nodes.items():
            node.wait_for("fk node ready", timeout=300)
        print(f"the class is up: {students} arms and nodes in {time.monotonic() - began:.0f} s", flush=True)
        began = time.monotonic()
        r = subprocess.run([BRACO, "grade", "fk", "--class", str(work), "--cases", str(cases), "--json", "--timeout", "60"],
                           capture_output=True, text=True, timeout=3600)
        took = time.monotonic() - began
        if not r.stdout.strip():
            sys.exit(f"no gradebook: {r.stderr[-4000:]}")
        rows = json.loads(r.stdout)
        behind = [line for arm in arms.values() for line in arm.lines if "behind" in line]
    print(f"the class graded in {took:.1f} s ({len(rows)} students, {cases} cases each)")
    for row in rows:
        print(f"  {row['student']:<6} {row['score']:>5.0f} %  {row['time']:>6.1f} s  {row.get('error', '')}")
    scores = sorted(row["score"] for row in rows)
    print(f"scores: {scores.count(100.0)} at 100 %, lowest {scores[0]:.0f} %; students' times: max {max(r['time'] for r in rows):.1f} s")
    print(f"arms that said they fell behind real time: {len(behind)} line(s)" + (f", e.g. {behind[0].strip()}" if behind else ""))


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 30, int(sys.argv[2]) if len(sys.argv) > 2 else 20)
