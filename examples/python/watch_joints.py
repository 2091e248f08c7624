"""Print the arm's joint states as they come (JSON-decoded with the codec module).

    python examples/python/watch_joints.py [--count 10] [--namespace arm_model] [--json]
"""

import argparse
import json
import pathlib
import sys
import threading

import zenoh

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "msgs" / "python"))
import braco_msgs  # noqa: E402

from publish_json import connection_flags, session_config  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--namespace", default="arm_model")
    parser.add_argument("--count", type=int, default=10)
    parser.add_argument("--timeout", type=float, default=20.0)
    parser.add_argument("--json", action="store_true", help="print each message as one JSON line")
    connection_flags(parser)
    args = parser.parse_args()
    seen = [0]
    done = threading.Event()

    def on_sample(sample):
        m = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding), "JointState")
        if args.json:
            print(json.dumps(m), flush=True)
        else:
            q = ", ".join(f"{n} {p:+.4f}" for n, p in zip(m["name"], m["position"]))
            print(f"t {m['stamp']:8.3f} s  {q}", flush=True)
        seen[0] += 1
        if seen[0] >= args.count:
            done.set()

    with zenoh.open(session_config(args)) as session:
        session.declare_subscriber(f"{args.namespace}/joint_states", on_sample)
        if not done.wait(args.timeout):
            raise SystemExit(f"only {seen[0]} joint state(s) in {args.timeout} s: is `braco launch` running?")


if __name__ == "__main__":
    main()
