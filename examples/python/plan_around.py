"""Move the arm around an obstacle: add a box to the scene, plan to a point behind it, carry it out.

    braco launch config/ur5_plan.launch.yaml
    python examples/python/plan_around.py [-0.45 0.3 0.3] [--namespace ur5]

A box is put on the table with the `scene/add` service (or moved there, if it is already in the
scene); then a `plan/goal` asks for the tip at the point (m, world frame). The kinematics node
tries every IK branch, passes over the ones in collision, plans a path around the scene and
carries it out; `plan/result` says how it ended, with the path's waypoints.
"""

import argparse
import json
import time

import zenoh

from _result import send_goal
from publish_json import connection_flags, session_config


def call(session, key, request, timeout):
    """A braco service call with a JSON request: the JSON reply, or the node's error."""
    replies = session.get(key, payload=json.dumps(request), encoding=zenoh.Encoding.APPLICATION_JSON, timeout=timeout)
    for reply in replies:
        if reply.ok is not None:
            return json.loads(reply.ok.payload.to_string())
        raise SystemExit(f"{key}: {reply.err.payload.to_string()}")
    raise SystemExit(f"no answer from {key} within {timeout} s: is `braco launch config/ur5_plan.launch.yaml` running?")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("target", type=float, nargs="*", default=[-0.45, 0.3, 0.3], help="x y z, m")
    parser.add_argument("--namespace", default="ur5")
    parser.add_argument("--timeout", type=float, default=60.0)
    connection_flags(parser)
    args = parser.parse_args()
    if len(args.target) != 3:
        raise SystemExit(f"give the target as x y z (m); got {args.target}")
    # A crate on the table, between the arm (on the table's -y side) and the target (on its +y
    # side): sizes in m, pose in the robot's root frame.
    obstacle = {
        "name": "crate",
        "shape": "box",
        "size": [0.3, 0.1, 0.34],
        "pose": {"position": {"x": -0.45, "y": 0.0, "z": 0.37}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}},
    }
    with zenoh.open(session_config(args)) as session:
        scene = call(session, f"{args.namespace}/scene/add", obstacle, args.timeout)
    print(f"the scene: {', '.join(o['name'] for o in scene['objects'])}", flush=True)
    goal = {"id": f"plan_around-{time.time():.3f}", "target": args.target}
    r = send_goal(args, f"{args.namespace}/plan/goal", f"{args.namespace}/plan/result", goal, args.timeout)
    print(json.dumps(r), flush=True)
    if r["status"] != "succeeded":
        raise SystemExit(f"{r['status']}: {r['message']}")
    print(f"{r['message']}; planned in {r['planning_time'] * 1000:.1f} ms, reached {r['measured']}", flush=True)


if __name__ == "__main__":
    main()
