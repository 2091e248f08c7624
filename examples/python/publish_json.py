"""Publish a command as plain JSON with eclipse-zenoh: no braco code needed.

    python examples/python/publish_json.py --key arm_model/joint1_position_controller/command --value 0.5

Takes the same connection flags as braco (--connect, --listen, --mode, --no-multicast, and
--config FILE: a Zenoh JSON5 file such as a student's classroom configuration).
"""

import argparse
import json
import sys
import threading
import time

import zenoh


def session_config(args):
    conf = zenoh.Config.from_file(args.config) if args.config else zenoh.Config()
    if args.mode:
        conf.insert_json5("mode", json.dumps(args.mode))
    if args.connect:
        conf.insert_json5("connect/endpoints", json.dumps(args.connect))
    if args.listen:
        conf.insert_json5("listen/endpoints", json.dumps(args.listen))
    if args.no_multicast:
        conf.insert_json5("scouting/multicast/enabled", "false")
    return conf


def wait_for_subscriber(publisher, timeout):
    """Waits until something subscribes to the publisher's key (Zenoh's matching status).

    Zenoh drops what is published before it knows of a subscriber, so a script that
    publishes once waits for this event, not for a guessed time. True when one came.
    """
    heard = threading.Event()
    listener = publisher.declare_matching_listener(lambda status: status.matching and heard.set())
    if publisher.matching_status.matching:
        heard.set()
    found = heard.wait(timeout)
    listener.undeclare()
    return found


def connection_flags(parser):
    parser.add_argument("--connect", "-e", action="append", default=[], help="endpoint, e.g. tcp/192.168.0.10:7447")
    parser.add_argument("--listen", "-l", action="append", default=[])
    parser.add_argument("--mode", choices=["peer", "client"])
    parser.add_argument("--no-multicast", action="store_true")
    parser.add_argument("--config", "-c", help="a Zenoh JSON5 config file (a classroom's <student>.json5)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--key", default="arm_model/joint1_position_controller/command")
    parser.add_argument("--value", default="0.5", help="any JSON: a number, or an object")
    parser.add_argument("--count", type=int, default=1)
    parser.add_argument("--wait", type=float, default=5.0, help="s to wait for a subscriber before publishing anyway")
    connection_flags(parser)
    args = parser.parse_args()
    message = json.loads(args.value)
    with zenoh.open(session_config(args)) as session:
        publisher = session.declare_publisher(args.key, encoding=zenoh.Encoding.APPLICATION_JSON)
        if not wait_for_subscriber(publisher, args.wait):
            print(f"nothing subscribes to {args.key} (yet?); publishing anyway", file=sys.stderr, flush=True)
        for i in range(args.count):
            if i:
                time.sleep(0.1)
            publisher.put(json.dumps(message))
            print(f"published {json.dumps(message)} on {args.key}", flush=True)


if __name__ == "__main__":
    main()
