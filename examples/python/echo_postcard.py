"""Print messages on a key, decoding braco's postcard with the pure-Python codec.

    python examples/python/echo_postcard.py --key arm_model/joint_states --count 5

The codec is msgs/python/braco_msgs.py (standard library only); this script finds it in the
repository, or put it next to your script.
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
    parser.add_argument("--key", default="arm_model/joint_states")
    parser.add_argument("--count", type=int, default=0, help="stop after N messages (0: forever)")
    parser.add_argument("--timeout", type=float, default=0, help="give up after S seconds (0: never)")
    connection_flags(parser)
    args = parser.parse_args()
    done = threading.Event()
    seen = [0]

    def on_sample(sample):
        try:
            msg = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding))
        except braco_msgs.DecodeError as e:
            print(f"warning: {sample.key_expr}: {e}", file=sys.stderr, flush=True)
            return
        schema = str(sample.encoding).partition(";")[2] or "json"
        print(json.dumps({"key": str(sample.key_expr), "type": schema, "msg": msg}), flush=True)
        seen[0] += 1
        if args.count and seen[0] >= args.count:
            done.set()

    with zenoh.open(session_config(args)) as session:
        session.declare_subscriber(args.key, on_sample)
        if not done.wait(args.timeout or None):
            sys.exit(f"timed out after {seen[0]} message(s) on {args.key}")


if __name__ == "__main__":
    main()
