"""Shared by the goal scripts: publish a JSON goal, wait for its result."""

import json
import threading
import time

import zenoh

from publish_json import session_config, wait_for_subscriber


def run_goal(args, kind, goal, timeout, on_success):
    """Sends `goal` to the namespace's `kind` node (`fk` or `ik`), prints its result as one JSON
    line, then `on_success(result)`'s words; exits with the status and the reason otherwise."""
    r = send_goal(args, f"{args.namespace}/{kind}/goal", f"{args.namespace}/{kind}/result", goal, timeout)
    print(json.dumps(r), flush=True)
    if r["status"] != "succeeded":
        raise SystemExit(f"{r['status']}: {r['message']}")
    print(on_success(r), flush=True)
    return r


def send_goal(args, goal_key, result_key, goal, timeout):
    """Publishes `goal` (a dict) as JSON on `goal_key`; returns the result dict with its id."""
    done = threading.Event()
    found = {}

    def on_result(sample):
        text = sample.payload.to_string() if "json" in str(sample.encoding) else None
        if text is None:
            import sys, pathlib
            sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "msgs" / "python"))
            import braco_msgs
            r = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding))
        else:
            r = json.loads(text)
        if r.get("id") == goal["id"]:
            found.update(r)
            done.set()

    with zenoh.open(session_config(args)) as session:
        session.declare_subscriber(result_key, on_result)
        publisher = session.declare_publisher(goal_key, encoding=zenoh.Encoding.APPLICATION_JSON)
        started = time.monotonic()
        if not wait_for_subscriber(publisher, timeout):
            raise SystemExit(f"nothing subscribes to {goal_key} within {timeout} s: is `braco launch` running, "
                             "and is the namespace yours? (a classroom's router hides the other students' nodes)")
        publisher.put(json.dumps(goal))
        print(f"sent {json.dumps(goal)} on {goal_key}", flush=True)
        if not done.wait(max(0.0, timeout - (time.monotonic() - started))):
            raise SystemExit(f"no result on {result_key} within {timeout} s: is `braco launch` running?")
    return found
