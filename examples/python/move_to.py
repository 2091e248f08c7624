"""Move the arm's tip to a point (the IK node): publish a PoseGoal as JSON, print the result.

    python examples/python/move_to.py 1.0 0.5 2.0 [--namespace arm_model]

Coordinates in metres, world frame (z up).
"""

import argparse
import time

from _result import run_goal
from publish_json import connection_flags


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("x", type=float)
    parser.add_argument("y", type=float)
    parser.add_argument("z", type=float)
    parser.add_argument("--namespace", default="arm_model")
    parser.add_argument("--cartesian", action="store_true", help="move the tip along a straight line")
    parser.add_argument("--timeout", type=float, default=30.0)
    connection_flags(parser)
    args = parser.parse_args()
    goal = {"id": f"move_to-{time.time():.3f}", "position": [args.x, args.y, args.z], "cartesian": args.cartesian}
    run_goal(args, "ik", goal, args.timeout, lambda r: f"{len(r['solutions'])} IK solution(s); moved to {r['commanded']} and reached "
             f"the target within {r['position_error'] * 1000:.3f} mm in {r['time_to_settle']:.2f} s")


if __name__ == "__main__":
    main()
