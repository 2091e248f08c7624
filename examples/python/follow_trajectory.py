"""Send the arm a joint trajectory (the trajectory controller) and print how it ended.

    braco launch config/trajectory.launch.yaml
    python examples/python/follow_trajectory.py [--controller arm_controller] [--namespace arm_model]

The trajectory goes through two points (joint angles in rad, with velocities: cubic splines
between them) and ends at rest. The result says succeeded, aborted (a joint left its path
tolerance), timed_out or rejected, with the reason.
"""

import argparse
import json
import threading

import zenoh

from publish_json import connection_flags, session_config, wait_for_subscriber


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--namespace", default="arm_model")
    parser.add_argument("--controller", default="arm_controller")
    parser.add_argument("--timeout", type=float, default=30.0)
    connection_flags(parser)
    args = parser.parse_args()
    trajectory = {
        "joint_names": ["base_to_00", "00_to_01", "01_to_02"],
        "points": [
            {"positions": [0.4, 0.6, 0.4], "velocities": [0.2, 0.1, -0.1], "time_from_start": 1.5},
            {"positions": [0.8, 0.9, 0.2], "velocities": [0.0, 0.0, 0.0], "time_from_start": 3.0},
        ],
    }
    base = f"{args.namespace}/{args.controller}"
    done, found = threading.Event(), {}

    def on_result(sample):
        import pathlib
        import sys
        sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "msgs" / "python"))
        import braco_msgs
        found.update(braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding), "MotionResult"))
        done.set()

    with zenoh.open(session_config(args)) as session:
        session.declare_subscriber(f"{base}/result", on_result)
        publisher = session.declare_publisher(f"{base}/command", encoding=zenoh.Encoding.APPLICATION_JSON)
        if not wait_for_subscriber(publisher, args.timeout):
            raise SystemExit(f"nothing subscribes to {base}/command: is `braco launch config/trajectory.launch.yaml` running?")
        # The trajectory starts from where the arm was asked to be: wait until it is at rest
        # there (a launch that just started is still settling), as the joint states show.
        import pathlib
        import sys
        sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "msgs" / "python"))
        import braco_msgs
        still, resting = threading.Event(), [0]

        def on_state(sample):
            # Half a second of joint states (25 at 50 Hz) without motion.
            js = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding), "JointState")
            resting[0] = resting[0] + 1 if all(abs(v) < 0.01 for v in js["velocity"]) else 0
            if resting[0] >= 25:
                still.set()

        states = session.declare_subscriber(f"{args.namespace}/joint_states", on_state)
        if not still.wait(args.timeout):
            raise SystemExit(f"the arm did not come to rest within {args.timeout} s ({args.namespace}/joint_states)")
        states.undeclare()
        publisher.put(json.dumps(trajectory))
        print(f"sent a {len(trajectory['points'])}-point trajectory on {base}/command", flush=True)
        if not done.wait(args.timeout):
            raise SystemExit(f"no result on {base}/result within {args.timeout} s: is `braco launch config/trajectory.launch.yaml` running?")
    print(json.dumps(found), flush=True)
    if found["status"] != "succeeded":
        raise SystemExit(f"{found['status']}: {found['message']}")
    print(f"reached {found['measured']} at t = {found['stamp']:.2f} s: {found['message']}", flush=True)


if __name__ == "__main__":
    main()
