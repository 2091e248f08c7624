"""braco's time parameterization beside toppra's on the same paths.

Reads the paths `BRACO_MBM_PATHS=FILE cargo bench -p braco-planning --bench motion_bench_maker`
wrote (one JSON object a line: the waypoints, the joints' velocity and acceleration limits,
braco's duration), and times each again with toppra (Pham and Pham, "A New Approach to
Time-Optimal Path Parameterization Based on Reachability Analysis", IEEE T-RO 2018):

- on the same path, straight in joint space between the waypoints: each straight motion from
  rest to rest (a corner has no finite-speed crossing), toppra on a grid of 400 points;
- on a cubic spline through the waypoints (toppra's usual input): what rounding the corners
  would gain. That path is not the one braco checked for collisions.

Prints, per set, the median and worst ratio braco / toppra on the same path, and the median
ratio braco / toppra on the spline. Run by `benches/toppra_compare.sh`, which makes its venv.
"""
import json
import statistics
import sys
from collections import defaultdict

import numpy as np
import toppra as ta
import toppra.algorithm as algo
import toppra.constraint as constraint

ta.setup_logging("WARNING")
GRID = 400


def duration(path, v, a):
    cons = [constraint.JointVelocityConstraint(np.stack([-v, v], axis=1)),
            constraint.JointAccelerationConstraint(np.stack([-a, a], axis=1))]
    grid = np.linspace(0, path.duration, GRID)
    traj = algo.TOPPRA(cons, path, gridpoints=grid, parametrizer="ParametrizeConstAccel").compute_trajectory(0, 0)
    if traj is None:
        raise RuntimeError("toppra found no parameterization")
    return traj.duration


def straight(a, b):
    """The straight motion from a to b as a toppra path (a cubic through two points: a line)."""
    return ta.SplineInterpolator([0.0, 1.0], np.array([a, b]))


def main(file):
    rows = [json.loads(line) for line in open(file) if line.strip()]
    same, spline = defaultdict(list), defaultdict(list)
    for r in rows:
        q = np.array(r["path"], dtype=float)
        v, a = np.array(r["velocity"], dtype=float), np.array(r["acceleration"], dtype=float)
        t_same = sum(duration(straight(q[k], q[k + 1]), v, a) for k in range(len(q) - 1) if np.linalg.norm(q[k + 1] - q[k]) > 1e-12)
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
        t_spline = duration(ta.SplineInterpolator(s / s[-1], q), v, a) if len(q) > 2 else t_same
        for key in (r["set"], "all"):
            same[key].append(r["braco_duration"] / t_same)
            spline[key].append(r["braco_duration"] / t_spline)
    print(f"{len(rows)} paths from {file}")
    print(f"{'set':<18} {'paths':>5} {'braco/toppra, same path: median':>32} {'worst':>8} {'braco/toppra on a spline: median':>34}")
    for key in sorted(same, key=lambda k: (k == "all", k)):
        worst = max(same[key], key=lambda x: abs(x - 1.0))
        print(f"{key:<18} {len(same[key]):>5} {statistics.median(same[key]):>32.4f} {worst:>8.4f} {statistics.median(spline[key]):>34.3f}")


if __name__ == "__main__":
    main(sys.argv[1])
