"""Draw a circle with the arm's tip: a sequence of straight-line (Cartesian) IK goals.

    python examples/python/draw_circle.py [--center 1.0 0.0 2.0] [--radius 0.3] [--points 12]

The circle lies in the vertical plane x = center x (metres, world frame). Each goal waits
for its result; the script prints how far the tip ended from each point.
"""

import argparse
import json
import math
import time

from _result import send_goal
from publish_json import connection_flags


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--center", type=float, nargs=3, default=[1.0, 0.0, 2.0])
    parser.add_argument("--radius", type=float, default=0.3)
    parser.add_argument("--points", type=int, default=12)
    parser.add_argument("--namespace", default="arm_model")
    parser.add_argument("--timeout", type=float, default=30.0)
    connection_flags(parser)
    args = parser.parse_args()
    cx, cy, cz = args.center
    worst = 0.0
    for k in range(args.points + 1):
        a = 2 * math.pi * k / args.points
        target = [cx, cy + args.radius * math.cos(a), cz + args.radius * math.sin(a)]
        goal = {"id": f"circle-{k}-{time.time():.3f}", "position": target, "cartesian": k > 0}
        r = send_goal(args, f"{args.namespace}/ik/goal", f"{args.namespace}/ik/result", goal, args.timeout)
        if r["status"] != "succeeded":
            raise SystemExit(f"point {k}: {r['status']}: {r['message']}")
        worst = max(worst, r["position_error"])
        print(json.dumps({"point": k, "target": target, "position_error": r["position_error"]}), flush=True)
    print(f"drew {args.points} arcs; the tip ended within {worst * 1000:.3f} mm of every point", flush=True)


if __name__ == "__main__":
    main()
