"""Open or close a gripper (a GripperActionController): publish a position, print the result.

    braco launch examples/descriptions/gripper_arm/launch/gripper_arm.launch.yaml
    python examples/python/gripper.py 0.02 [--controller gripper_controller] [--namespace gripper_arm]

The position is the finger joint's (m for a prismatic finger, rad for a revolute one); its
mimic twin follows it. The result says succeeded (the finger is there and stopped) or aborted
(it stalled short of it: something is in the way), with the joint's measured position.
"""

import argparse
import json
import pathlib
import sys
import threading
import time

import zenoh

from publish_json import connection_flags, session_config, wait_for_subscriber

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "msgs" / "python"))
import braco_msgs  # noqa: E402  (the codec, standard library only)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("position", type=float, help="the finger's position, m (or rad)")
    parser.add_argument("--namespace", default="gripper_arm")
    parser.add_argument("--controller", default="gripper_controller")
    parser.add_argument("--timeout", type=float, default=30.0)
    connection_flags(parser)
    args = parser.parse_args()
    base = f"{args.namespace}/{args.controller}"
    done, found = threading.Event(), {}

    def on_result(sample):
        found.update(braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding), "MotionResult"))
        done.set()

    with zenoh.open(session_config(args)) as session:
        session.declare_subscriber(f"{base}/result", on_result)
        publisher = session.declare_publisher(f"{base}/command", encoding=zenoh.Encoding.APPLICATION_JSON)
        deadline = time.monotonic() + args.timeout
        if not wait_for_subscriber(publisher, args.timeout):
            raise SystemExit(f"nothing subscribes to {base}/command: is `braco launch` running with a gripper controller?")
        publisher.put(json.dumps({"data": args.position}))
        print(f"sent {args.position} on {base}/command", flush=True)
        if not done.wait(max(0.0, deadline - time.monotonic())):
            raise SystemExit(f"no result on {base}/result within {args.timeout} s")
    print(json.dumps(found), flush=True)
    if found.get("status") != "succeeded":
        raise SystemExit(f"{found.get('status')}: {found.get('message')}")
    print(f"{found['name'][0]} at {found['measured'][0]:.4f}: {found['message']}", flush=True)


if __name__ == "__main__":
    main()
