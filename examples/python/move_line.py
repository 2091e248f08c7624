"""Move the arm's tip along a straight line at a speed (a Jacobian node's resolved rate):
publish a VelocityGoal as JSON, print the result.

    python examples/python/move_line.py 0.05 0 0 [--duration 1.0] [--namespace arm_model]

The tip's linear velocity in m/s, base frame, held for --duration s: here 5 cm along x.
"""

import argparse
import time

from _result import run_goal
from publish_json import connection_flags


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("vx", type=float)
    parser.add_argument("vy", type=float)
    parser.add_argument("vz", type=float)
    parser.add_argument("--duration", type=float, default=1.0, help="s to hold the velocity")
    parser.add_argument("--namespace", default="arm_model")
    parser.add_argument("--timeout", type=float, default=30.0)
    connection_flags(parser)
    args = parser.parse_args()
    goal = {"id": f"move_line-{time.time():.3f}", "linear": [args.vx, args.vy, args.vz], "duration": args.duration}
    run_goal(args, "velocity", goal, args.timeout + args.duration, lambda r: f"held {goal['linear']} m/s for {args.duration} s; "
             f"the joints ended at {r['measured']}")


if __name__ == "__main__":
    main()
