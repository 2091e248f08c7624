"""Move the arm's joints (the FK node): publish a JointGoal as JSON, print the result.

    python examples/python/move_joints.py 0.3 0.5 0.2 [--namespace arm_model]

Joint values in rad, in the chain's order (`braco robot info arm_model`).
"""

import argparse
import time

from _result import run_goal
from publish_json import connection_flags


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("position", type=float, nargs="+", help="joint values, rad")
    parser.add_argument("--namespace", default="arm_model")
    parser.add_argument("--duration", type=float, help="take this many seconds (a smooth move) instead of a step")
    parser.add_argument("--timeout", type=float, default=30.0)
    connection_flags(parser)
    args = parser.parse_args()
    goal = {"id": f"move_joints-{time.time():.3f}", "position": args.position, "duration": args.duration}
    def words(r):
        p = r["reached"]["position"]
        return (f"reached ({p['x']:.4f}, {p['y']:.4f}, {p['z']:.4f}) m in {r['time_to_settle']:.2f} s; "
                f"FK predicted it within {r['position_error'] * 1000:.3f} mm")

    run_goal(args, "fk", goal, args.timeout, words)


if __name__ == "__main__":
    main()
